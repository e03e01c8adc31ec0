//! Waves modelled directly (level 3 of Chapter 21, "Modeling Techniques"):
//! parallel wave trains and circular waves from point sources, summed over
//! the ground plane, with strengths that change over time and splashes a game
//! spawns.
//!
//! * A **parallel wave** of unit direction `D`, wave number `k = 2π/λ`,
//!   amplitude `A`, speed `c` (angular frequency `ω = k c`), phase `φ` and an
//!   [`Envelope`] `e(t) ∈ [0, 1]`:
//!
//!   `h = A · e(t) · sin(k D·(x, z) − ω t + φ)`.
//!
//!   [`ParallelWave::deep_water`] takes `ω² = g k`, [`ParallelWave::finite_depth`]
//!   `ω² = g k tanh(k d)` (the linear dispersion relation of Airy wave
//!   theory; Tessendorf, "Simulating Ocean Water", 2001).
//! * A **circular wave** from `center`, started at time `start` (`τ = t − start`,
//!   `r` the distance to the centre):
//!
//!   `h = S · e^{−τ/T} / (1 + r/R) · sin(k (c τ − r))` for `r < c τ`,
//!
//!   and exactly `0` ahead of its front (`r ≥ c τ`) and before it starts.
//!   [`WaveTrains::spawn_circular`] adds one with the trains' default ripple
//!   and [`WaveTrains::retire`] drops the ones that have died away.
//!
//! **Exact bound.** Every factor multiplying an amplitude (envelope, sine,
//! decay) is clamped to `[−1, 1]`, so each term's magnitude rounds to at most
//! `|Aᵢ|` (rounding is monotone and `|Aᵢ|` is representable); the terms are
//! summed in the same order, in `f32`, as [`WaterField::height_bound`] sums
//! `Σ|Aᵢ| + Σ|Sⱼ|`, and rounding of a sum is monotone in its operands, so no
//! rounded height can pass the bound — the argument of
//! [`HeightField`].
//!
//! **Time.** `ω t` is reduced modulo `2π` in `f64` before it meets the `f32`
//! phase, so a wave keeps its period at large `t`.
//!
//! ```
//! use armature::sim::water::{Extent, ParallelWave, WaterField, WaveTrains};
//! let mut sea = WaveTrains::new(Extent::centered(50.0)?);
//! sea.add_parallel(ParallelWave::deep_water([1.0, 1.0], 8.0, 0.3)?)?;
//! sea.spawn_circular([2.0, -3.0], 1.0, 0.1)?;
//! assert_eq!(sea.height_bound(), 0.4);
//! // Before the splash starts it adds nothing.
//! let w = sea.parallel()[0];
//! let h = sea.height(2.0, -3.0, 0.5);
//! assert!((h - w.height(2.0, -3.0, 0.5)).abs() < 1e-6);
//! # Ok::<(), armature::SimError>(())
//! ```

use super::{Extent, WaterField, WaterSample, GRAVITY};
use crate::error::{ParameterError, SimError, SurfaceError};
use crate::limits::Limits;
use crate::surface::{HeightField, Wave};
use std::f64::consts::TAU;

/// `(ω t) mod 2π` in `[0, 2π)`, reduced in `f64` (exact product of two
/// `f32`s), as `f32`: the time part of every analytic wave's phase.
#[inline]
pub(crate) fn time_phase(omega: f32, t: f32) -> f32 {
    let x = f64::from(omega) * f64::from(t);
    if !x.is_finite() {
        return 0.0;
    }
    let r = if x.abs() < 1e15 {
        // Truncation is one instruction; the product n·2π is exact enough
        // in f64 for |x| < 1e15 (n < 2^48).
        let n = (x * (1.0 / TAU)) as i64 as f64;
        let r = x - n * TAU;
        if r < 0.0 {
            r + TAU
        } else if r >= TAU {
            r - TAU
        } else {
            r
        }
    } else {
        x.rem_euclid(TAU)
    };
    // Rounding may give exactly 2π as f32; sin and cos do not mind.
    r as f32
}

/// `(sin θ, cos θ)` clamped to `[−1, 1]`; a non-finite `θ` gives `(0, 0)`.
#[inline]
pub(crate) fn sin_cos(theta: f32) -> (f32, f32) {
    if !theta.is_finite() {
        return (0.0, 0.0);
    }
    let (s, c) = theta.sin_cos();
    (s.clamp(-1.0, 1.0), c.clamp(-1.0, 1.0))
}

/// A named field: a [`ParameterError`] when `index` is `None`, otherwise a
/// [`SimError::Field`] named `group[index].field`.
pub(crate) fn bad_field(
    index: Option<(&str, usize)>,
    field: &'static str,
    expected: &'static str,
    value: String,
    scalar: Option<f64>,
    vector: Option<[f32; 2]>,
) -> SimError {
    match index {
        Some((group, i)) => {
            SimError::Field { field: format!("{group}[{i}].{field}"), expected, value }
        }
        None => match (scalar, vector) {
            (_, Some(v)) => ParameterError::Vector {
                name: field,
                expected,
                value: vec![f64::from(v[0]), f64::from(v[1])],
            }
            .into(),
            (s, None) => {
                ParameterError::Scalar { name: field, expected, value: s.unwrap_or(f64::NAN) }
                    .into()
            }
        },
    }
}

/// Check a scalar with `ok`, naming it.
pub(crate) fn check(
    index: Option<(&str, usize)>,
    field: &'static str,
    expected: &'static str,
    value: f32,
    ok: bool,
) -> Result<(), SimError> {
    if ok {
        Ok(())
    } else {
        Err(bad_field(index, field, expected, value.to_string(), Some(f64::from(value)), None))
    }
}

/// A finite, non-zero 2-D direction, normalised.
pub(crate) fn unit_direction(
    index: Option<(&str, usize)>,
    d: [f32; 2],
) -> Result<[f32; 2], SimError> {
    let (x, z) = (f64::from(d[0]), f64::from(d[1]));
    let len = x.hypot(z);
    if !(len.is_finite() && len > 0.0) {
        return Err(bad_field(
            index,
            "direction",
            "finite and non-zero",
            format!("{d:?}"),
            None,
            Some(d),
        ));
    }
    Ok([(x / len) as f32, (z / len) as f32])
}

/// A wave strength factor over time, always in `[0, 1]` (so bounds stay
/// exact).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum Envelope {
    /// Always 1. The default.
    #[default]
    Constant,
    /// `from` until `start`, `to` from `end`, a smoothstep
    /// `from + (to − from)·(3s² − 2s³)`, `s = (t − start)/(end − start)`,
    /// between; `from, to ∈ [0, 1]`, `start ≤ end` (equal: a step at `start`).
    Ramp {
        /// When the ramp begins (s).
        start: f32,
        /// When it ends (s).
        end: f32,
        /// The factor before `start`, in `[0, 1]`.
        from: f32,
        /// The factor after `end`, in `[0, 1]`.
        to: f32,
    },
}

impl Envelope {
    /// The factor at time `t`, in `[0, 1]` (a NaN `t` gives `to`).
    #[must_use]
    pub fn factor(&self, t: f32) -> f32 {
        match *self {
            Self::Constant => 1.0,
            Self::Ramp { start, end, from, to } => {
                let f = if t < start {
                    from
                } else if t >= end || !(t >= start) {
                    to
                } else {
                    let s = ((t - start) / (end - start)).clamp(0.0, 1.0);
                    from + (to - from) * (s * s * (3.0 - 2.0 * s))
                };
                f.clamp(0.0, 1.0)
            }
        }
    }

    fn validate(&self, index: Option<(&str, usize)>) -> Result<(), SimError> {
        if let Self::Ramp { start, end, from, to } = *self {
            check(index, "envelope.start", "finite", start, start.is_finite())?;
            check(
                index,
                "envelope.end",
                "finite and at least start",
                end,
                end.is_finite() && end >= start,
            )?;
            check(index, "envelope.from", "in [0, 1]", from, (0.0..=1.0).contains(&from))?;
            check(index, "envelope.to", "in [0, 1]", to, (0.0..=1.0).contains(&to))?;
        }
        Ok(())
    }
}

/// A parallel wave train `A · e(t) · sin(k D·(x, z) − ω t + φ)`; see the
/// [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ParallelWave {
    /// Direction of travel on the ground plane `(x, z)`; normalised by the
    /// constructors and by [`WaveTrains::add_parallel`].
    pub direction: [f32; 2],
    /// Wavelength `λ` (m), positive.
    pub wavelength: f32,
    /// Amplitude `A` (m), finite (the sign flips the wave).
    pub amplitude: f32,
    /// Phase speed `c` (m/s), finite and non-negative.
    pub speed: f32,
    /// Phase `φ` (radians), finite. Default 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub phase: f32,
    /// Strength over time. Default [`Envelope::Constant`].
    #[cfg_attr(feature = "serde", serde(default))]
    pub envelope: Envelope,
}

impl ParallelWave {
    /// A wave of the given direction, wavelength, amplitude and speed, phase
    /// 0 and a constant envelope.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `direction` (zero or not finite),
    /// `wavelength` (not positive), `amplitude` (not finite) or `speed`
    /// (negative or not finite).
    pub fn new(
        direction: [f32; 2],
        wavelength: f32,
        amplitude: f32,
        speed: f32,
    ) -> Result<Self, SimError> {
        Self { direction, wavelength, amplitude, speed, phase: 0.0, envelope: Envelope::Constant }
            .validated(None)
    }

    /// A deep-water wave: `ω² = g k`, so `c = √(g/k)`.
    ///
    /// ```
    /// use armature::sim::water::ParallelWave;
    /// let w = ParallelWave::deep_water([1.0, 0.0], 10.0, 0.5)?;
    /// assert!((w.speed - (9.81f32 * 10.0 / std::f32::consts::TAU).sqrt()).abs() < 1e-5);
    /// # Ok::<(), armature::SimError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ParallelWave::new`].
    pub fn deep_water(
        direction: [f32; 2],
        wavelength: f32,
        amplitude: f32,
    ) -> Result<Self, SimError> {
        check(
            None,
            "wavelength",
            "positive and finite",
            wavelength,
            wavelength.is_finite() && wavelength > 0.0,
        )?;
        let k = TAU / f64::from(wavelength);
        let c = (f64::from(GRAVITY) / k).sqrt() as f32;
        Self::new(direction, wavelength, amplitude, c)
    }

    /// A wave over water of depth `d`: `ω² = g k tanh(k d)`, so
    /// `c = √(g tanh(k d) / k)` (→ `√(g d)` in shallow water, `√(g/k)` in
    /// deep).
    ///
    /// # Errors
    /// As [`ParallelWave::new`], and `depth` when it is not positive and
    /// finite.
    pub fn finite_depth(
        direction: [f32; 2],
        wavelength: f32,
        amplitude: f32,
        depth: f32,
    ) -> Result<Self, SimError> {
        check(
            None,
            "wavelength",
            "positive and finite",
            wavelength,
            wavelength.is_finite() && wavelength > 0.0,
        )?;
        check(None, "depth", "positive and finite", depth, depth.is_finite() && depth > 0.0)?;
        let k = TAU / f64::from(wavelength);
        let kd = k * f64::from(depth);
        let c = (f64::from(GRAVITY) * kd.tanh() / k).sqrt() as f32;
        Self::new(direction, wavelength, amplitude, c)
    }

    /// With another envelope.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `envelope.start`, `envelope.end`,
    /// `envelope.from` or `envelope.to`.
    pub fn with_envelope(mut self, e: Envelope) -> Result<Self, SimError> {
        e.validate(None)?;
        self.envelope = e;
        Ok(self)
    }

    /// With another phase (radians).
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `phase` when it is not finite.
    pub fn with_phase(mut self, phase: f32) -> Result<Self, SimError> {
        check(None, "phase", "finite", phase, phase.is_finite())?;
        self.phase = phase;
        Ok(self)
    }

    /// The wave number `k = 2π/λ` (rad/m).
    #[must_use]
    pub fn k(&self) -> f32 {
        (TAU / f64::from(self.wavelength)) as f32
    }

    /// The angular frequency `ω = k c` (rad/s).
    #[must_use]
    pub fn omega(&self) -> f32 {
        (TAU / f64::from(self.wavelength) * f64::from(self.speed)) as f32
    }

    /// The height of this wave alone at `(x, z)` and time `t`.
    #[must_use]
    pub fn height(&self, x: f32, z: f32, t: f32) -> f32 {
        let theta = self.k() * (self.direction[0] * x + self.direction[1] * z) + self.phase
            - time_phase(self.omega(), t);
        let (s, _) = sin_cos(theta);
        self.amplitude * (self.envelope.factor(t) * s)
    }

    /// Check every field (names prefixed with `group[index].` when given)
    /// and normalise the direction.
    fn validated(mut self, index: Option<(&str, usize)>) -> Result<Self, SimError> {
        self.direction = unit_direction(index, self.direction)?;
        let w = self.wavelength;
        check(index, "wavelength", "positive and finite", w, w.is_finite() && w > 0.0)?;
        check(index, "amplitude", "finite", self.amplitude, self.amplitude.is_finite())?;
        let c = self.speed;
        check(index, "speed", "non-negative and finite", c, c.is_finite() && c >= 0.0)?;
        check(index, "phase", "finite", self.phase, self.phase.is_finite())?;
        self.envelope.validate(index)?;
        let k = TAU / f64::from(w);
        check(
            index,
            "wavelength",
            "long enough that k = 2π/λ and ω = k c are finite f32",
            w,
            (k as f32).is_finite() && ((k * f64::from(c)) as f32).is_finite(),
        )?;
        Ok(self)
    }
}

/// A circular wave from a point source; see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CircularWave {
    /// The source on the ground plane `(x, z)`, finite.
    pub center: [f32; 2],
    /// When it starts (s), finite.
    pub start: f32,
    /// Strength `S` (m), finite: the amplitude at the source.
    pub strength: f32,
    /// Wavelength `λ` (m), positive.
    pub wavelength: f32,
    /// Speed `c` of the front and of the crests (m/s), positive.
    pub speed: f32,
    /// Decay time `T` (s), positive: `e^{−τ/T}`.
    pub decay_time: f32,
    /// Decay distance `R` (m), positive: `1/(1 + r/R)`.
    pub decay_distance: f32,
}

impl CircularWave {
    /// The height of this wave alone at `(x, z)` and time `t`.
    #[must_use]
    pub fn height(&self, x: f32, z: f32, t: f32) -> f32 {
        self.eval::<false>(x, z, t).0
    }

    /// `e^{−τ/T}` at time `t` (1 before the start).
    #[must_use]
    pub fn decay(&self, t: f32) -> f32 {
        let tau = t - self.start;
        if tau > 0.0 {
            (-tau / self.decay_time).exp().clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// `(h, h_x, h_z)`; the slope only when `SLOPE`.
    #[inline]
    fn eval<const SLOPE: bool>(&self, x: f32, z: f32, t: f32) -> (f32, f32, f32) {
        let tau = t - self.start;
        if !(tau > 0.0) {
            return (0.0, 0.0, 0.0);
        }
        let (dx, dz) = (x - self.center[0], z - self.center[1]);
        let r = (dx * dx + dz * dz).sqrt();
        let front = self.speed * tau;
        if !(r < front) {
            return (0.0, 0.0, 0.0);
        }
        let k = (TAU / f64::from(self.wavelength)) as f32;
        let e = (-tau / self.decay_time).exp();
        let g = 1.0 / (1.0 + r / self.decay_distance);
        let f = (e * g).clamp(0.0, 1.0);
        let (s, c) = sin_cos(k * (front - r));
        let h = self.strength * (f * s);
        if !SLOPE || !(r > 0.0) {
            return (h, 0.0, 0.0);
        }
        // dh/dr = S e (g′ sin − g k cos), g′ = −g²/R.
        let dhdr = self.strength * e * (-g * g / self.decay_distance * s - g * k * c);
        let (hx, hz) = (dhdr * dx / r, dhdr * dz / r);
        if hx.is_finite() && hz.is_finite() {
            (h, hx, hz)
        } else {
            (h, 0.0, 0.0)
        }
    }

    fn validate(&self, index: Option<(&str, usize)>) -> Result<(), SimError> {
        let c = self.center;
        if !(c[0].is_finite() && c[1].is_finite()) {
            return Err(bad_field(index, "center", "finite", format!("{c:?}"), None, Some(c)));
        }
        check(index, "start", "finite", self.start, self.start.is_finite())?;
        check(index, "strength", "finite", self.strength, self.strength.is_finite())?;
        for (name, v) in [
            ("wavelength", self.wavelength),
            ("speed", self.speed),
            ("decay_time", self.decay_time),
            ("decay_distance", self.decay_distance),
        ] {
            check(index, name, "positive and finite", v, v.is_finite() && v > 0.0)?;
        }
        let k = (TAU / f64::from(self.wavelength)) as f32;
        check(
            index,
            "wavelength",
            "long enough that k = 2π/λ is a finite f32",
            self.wavelength,
            k.is_finite(),
        )?;
        Ok(())
    }
}

/// The ripple [`WaveTrains::spawn_circular`] gives a splash: wavelength,
/// speed, decay time and decay distance of a [`CircularWave`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Ripple {
    /// Wavelength (m), positive. Default 0.5.
    pub wavelength: f32,
    /// Speed (m/s), positive. Default 0.88 (deep water at 0.5 m).
    pub speed: f32,
    /// Decay time (s), positive. Default 2.
    pub decay_time: f32,
    /// Decay distance (m), positive. Default 1.
    pub decay_distance: f32,
}

impl Ripple {
    /// A 0.5 m ripple at 0.88 m/s decaying over 2 s and 1 m.
    pub const DEFAULT: Self =
        Self { wavelength: 0.5, speed: 0.88, decay_time: 2.0, decay_distance: 1.0 };
}

impl Default for Ripple {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Parallel and circular waves over an [`Extent`], summed; see the
/// [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct WaveTrains {
    extent: Extent,
    parallel: Vec<ParallelWave>,
    /// `(k, ω)` of each parallel wave.
    parallel_k: Vec<(f32, f32)>,
    circular: Vec<CircularWave>,
    ripple: Ripple,
    bound: f32,
}

impl WaveTrains {
    /// Calm water over `extent`, with the default [`Ripple`].
    #[must_use]
    pub fn new(extent: Extent) -> Self {
        Self {
            extent,
            parallel: Vec::new(),
            parallel_k: Vec::new(),
            circular: Vec::new(),
            ripple: Ripple::DEFAULT,
            bound: 0.0,
        }
    }

    fn check_count(&self) -> Result<(), SimError> {
        let n = self.parallel.len() + self.circular.len() + 1;
        let max = Limits::current().max_waves;
        Limits::check("max_waves", "waves", n as u64, max as u64)?;
        Ok(())
    }

    /// The bound summed in the order [`WaterField::height`] sums.
    fn recompute_bound(&mut self) {
        let mut b = 0.0f32;
        for w in &self.parallel {
            b += w.amplitude.abs();
        }
        for w in &self.circular {
            b += w.strength.abs();
        }
        self.bound = b;
    }

    /// Add a parallel wave (direction normalised).
    ///
    /// # Errors
    /// [`SimError::Limit`] past [`Limits::max_waves`] waves in all;
    /// [`SimError::Field`] naming `parallel[i].field` for a bad field;
    /// [`SimError::Parameter`] naming `height_bound` when the sum of
    /// amplitudes overflows.
    pub fn add_parallel(&mut self, w: ParallelWave) -> Result<(), SimError> {
        self.check_count()?;
        let w = w.validated(Some(("parallel", self.parallel.len())))?;
        self.check_bound(w.amplitude)?;
        self.parallel_k.push((w.k(), w.omega()));
        self.parallel.push(w);
        self.recompute_bound();
        Ok(())
    }

    fn check_bound(&self, extra: f32) -> Result<(), SimError> {
        let b = self.bound + extra.abs();
        check(None, "height_bound", "finite (sum of |amplitude| and |strength|)", b, b.is_finite())
    }

    /// Add a circular wave.
    ///
    /// # Errors
    /// [`SimError::Limit`] past [`Limits::max_waves`] waves in all;
    /// [`SimError::Field`] naming `circular[i].field` for a bad field.
    pub fn add_circular(&mut self, w: CircularWave) -> Result<(), SimError> {
        self.check_count()?;
        w.validate(Some(("circular", self.circular.len())))?;
        self.check_bound(w.strength)?;
        self.circular.push(w);
        self.recompute_bound();
        Ok(())
    }

    /// A splash: a circular wave at `point` starting at `time` with
    /// `strength`, and the trains' [`Ripple`].
    ///
    /// # Errors
    /// As [`WaveTrains::add_circular`].
    pub fn spawn_circular(
        &mut self,
        point: [f32; 2],
        time: f32,
        strength: f32,
    ) -> Result<(), SimError> {
        let r = self.ripple;
        self.add_circular(CircularWave {
            center: point,
            start: time,
            strength,
            wavelength: r.wavelength,
            speed: r.speed,
            decay_time: r.decay_time,
            decay_distance: r.decay_distance,
        })
    }

    /// Set the ripple of [`WaveTrains::spawn_circular`].
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `wavelength`, `speed`, `decay_time` or
    /// `decay_distance` when not positive and finite.
    pub fn set_ripple(
        &mut self,
        wavelength: f32,
        speed: f32,
        decay_time: f32,
        decay_distance: f32,
    ) -> Result<(), SimError> {
        let probe = CircularWave {
            center: [0.0, 0.0],
            start: 0.0,
            strength: 0.0,
            wavelength,
            speed,
            decay_time,
            decay_distance,
        };
        probe.validate(None)?;
        self.ripple = Ripple { wavelength, speed, decay_time, decay_distance };
        Ok(())
    }

    /// The ripple of [`WaveTrains::spawn_circular`].
    #[must_use]
    pub fn ripple(&self) -> Ripple {
        self.ripple
    }

    /// Drop the circular waves whose decay `e^{−τ/T}` at time `t` is below
    /// `1e-4` (of their strength); returns how many were dropped.
    pub fn retire(&mut self, t: f32) -> usize {
        let before = self.circular.len();
        self.circular.retain(|w| !(w.decay(t) < 1e-4));
        let n = before - self.circular.len();
        if n > 0 {
            self.recompute_bound();
        }
        n
    }

    /// The parallel waves (directions normalised).
    #[must_use]
    pub fn parallel(&self) -> &[ParallelWave] {
        &self.parallel
    }

    /// The circular waves.
    #[must_use]
    pub fn circular(&self) -> &[CircularWave] {
        &self.circular
    }

    /// The parallel trains at time `t` as the library's trigonometric height
    /// map (Chapter 21's Figure 21.3): one sine per wave, amplitude
    /// `A · e(t)`, wave vector `k D`, phase `φ − ω t` (reduced modulo 2π),
    /// so its [`bounds`](HeightField::bounds) are exact. The circular waves
    /// are not part of it.
    ///
    /// # Errors
    /// [`SurfaceError`] from [`HeightField::new`] (past
    /// [`Limits::max_waves`]).
    pub fn height_field(&self, t: f32) -> Result<HeightField, SurfaceError> {
        let waves = self
            .parallel
            .iter()
            .zip(&self.parallel_k)
            .map(|(w, &(k, omega))| {
                let k = f64::from(k);
                Wave::sin(
                    f64::from(w.amplitude * w.envelope.factor(t)),
                    k * f64::from(w.direction[0]),
                    k * f64::from(w.direction[1]),
                    f64::from(w.phase) - f64::from(time_phase(omega, t)),
                )
            })
            .collect();
        HeightField::new(waves, 0.0)
    }

    #[inline]
    fn eval<const SLOPE: bool>(&self, x: f32, z: f32, t: f32) -> (f32, f32, f32) {
        let (mut h, mut hx, mut hz) = (0.0f32, 0.0f32, 0.0f32);
        for (w, &(k, omega)) in self.parallel.iter().zip(&self.parallel_k) {
            let theta =
                k * (w.direction[0] * x + w.direction[1] * z) + w.phase - time_phase(omega, t);
            let (s, c) = sin_cos(theta);
            let e = w.envelope.factor(t);
            h += w.amplitude * (e * s);
            if SLOPE {
                let g = w.amplitude * e * k * c;
                hx += g * w.direction[0];
                hz += g * w.direction[1];
            }
        }
        for w in &self.circular {
            let (a, b, c) = w.eval::<SLOPE>(x, z, t);
            h += a;
            hx += b;
            hz += c;
        }
        (h, hx, hz)
    }
}

impl WaterField for WaveTrains {
    fn extent(&self) -> Extent {
        self.extent
    }

    fn sample(&self, x: f32, z: f32, t: f32) -> WaterSample {
        let (h, hx, hz) = self.eval::<true>(x, z, t);
        let (hx, hz) = if hx.is_finite() && hz.is_finite() { (hx, hz) } else { (0.0, 0.0) };
        WaterSample::height(x, z, h, hx, hz)
    }

    fn height(&self, x: f32, z: f32, t: f32) -> f32 {
        self.eval::<false>(x, z, t).0
    }

    /// `Σ|Aᵢ| + Σ|Sⱼ|`, summed in `f32` in the order the heights are.
    fn height_bound(&self) -> f32 {
        self.bound
    }
}

#[cfg(test)]
#[path = "waves_tests.rs"]
mod tests;
