//! Trigonometric height maps (Figure 21.3 of Chapter 21, "Modeling Techniques"): terrain as a sum of
//! sine and cosine waves over the ground plane,
//!
//! `h(x, z) = offset + Σᵢ Aᵢ · f(kxᵢ·x + kzᵢ·z + φᵢ)`, `f = sin` or `cos`,
//!
//! with amplitude `Aᵢ` (length units), wave vector `(kxᵢ, kzᵢ)` (radians per
//! length unit; the wavelength is `2π/|k|`) and phase `φᵢ` (radians). y is up.
//!
//! * **No storage**: the field evaluates anywhere from its few waves.
//! * **Exact bounds**: [`HeightField::bounds`] is `offset ∓ Σ|Aᵢ|`, and every
//!   height [`HeightField::height`] returns lies within it *in floating point*:
//!   the sum is accumulated in the same order as the bound and rounding is
//!   monotone, so no rounding can carry a height past it.
//! * **Analytic derivatives**: gradient, Hessian and the unit normal
//!   `normalize(−h_x, 1, −h_z)`.
//! * **Seamless tiles**: a [`Tile`] is a rectangle of the field as a
//!   [`Surface`]; tiles of a [`TileGrid`] meet bit for bit along shared edges.
//! * **Mountains**: [`HeightField::mountains`] draws a fractal sum of waves
//!   from a seed, with `bounds()` exactly `(0, max_height)`.
//!
//! ```
//! use armature::surface::{HeightField, MountainOptions, Surface, TileGrid};
//! let field = HeightField::mountains(&MountainOptions::new(7, 6, 1200.0))?;
//! assert_eq!(field.bounds(), (0.0, 1200.0));
//! let h = field.height(350.0, -80.0);
//! assert!((0.0..=1200.0).contains(&h));
//! // Two neighbouring 100 m tiles agree exactly along their shared edge.
//! let grid = TileGrid::new([0.0, 0.0], [100.0, 100.0])?;
//! let (a, b) = (grid.tile(&field, 0, 0)?, grid.tile(&field, 1, 0)?);
//! assert_eq!(a.point(0.3, 1.0), b.point(0.3, 0.0));
//! # Ok::<(), armature::SurfaceError>(())
//! ```

use super::{Partials, SecondPartials, Surface, SurfaceDomain};
use crate::error::ParameterError;
use crate::error::SurfaceError;
use crate::rng::SplitMix64;
use crate::validate;
use glam::{DVec2, DVec3};
use std::f64::consts::TAU;

/// Whether a wave is a sine or a cosine of its phase argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum WaveKind {
    /// `A · sin(k·x + φ)`. The default.
    #[default]
    Sin,
    /// `A · cos(k·x + φ)`.
    Cos,
}

/// One wave `A · f(kx·x + kz·z + phase)` of a [`HeightField`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Wave {
    /// Amplitude `A` (length units; the sign flips the wave).
    pub amplitude: f64,
    /// Wave-vector component along x (radians per length unit).
    pub kx: f64,
    /// Wave-vector component along z (radians per length unit).
    pub kz: f64,
    /// Phase (radians). Default 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub phase: f64,
    /// Sine or cosine. Default sine.
    #[cfg_attr(feature = "serde", serde(default))]
    pub kind: WaveKind,
}

impl Wave {
    /// `amplitude · sin(kx·x + kz·z + phase)`.
    #[must_use]
    pub const fn sin(amplitude: f64, kx: f64, kz: f64, phase: f64) -> Self {
        Self { amplitude, kx, kz, phase, kind: WaveKind::Sin }
    }

    /// `amplitude · cos(kx·x + kz·z + phase)`.
    #[must_use]
    pub const fn cos(amplitude: f64, kx: f64, kz: f64, phase: f64) -> Self {
        Self { amplitude, kx, kz, phase, kind: WaveKind::Cos }
    }

    /// `(f(a), f′(a))` at the phase argument `a`, clamped to `[−1, 1]`; a
    /// non-finite argument (coordinates so large that `k·x` overflows, or
    /// NaN) gives `(0, 0)`: that wave contributes nothing there.
    #[inline]
    fn shape(&self, x: f64, z: f64) -> (f64, f64) {
        let a = self.kx * x + self.kz * z + self.phase;
        if !a.is_finite() {
            return (0.0, 0.0);
        }
        let (s, c) = a.sin_cos();
        let (s, c) = (s.clamp(-1.0, 1.0), c.clamp(-1.0, 1.0));
        match self.kind {
            WaveKind::Sin => (s, c),
            WaveKind::Cos => (c, -s),
        }
    }
}

/// Options of [`HeightField::mountains`]: a fractal sum of `octaves` groups
/// of waves, each octave `lacunarity` times the frequency and `gain` times
/// the amplitude of the one before, in random directions and phases drawn
/// from `seed`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[non_exhaustive]
pub struct MountainOptions {
    /// Seed of the generator (splitmix64); the same seed gives the same terrain.
    pub seed: u64,
    /// Number of octaves, `1..=24`.
    pub octaves: u32,
    /// The maximum height: `bounds()` is exactly `(0, max_height)`. Positive, finite.
    pub max_height: f64,
    /// Wavelength of the first octave (length units, positive). Default 2000.
    #[cfg_attr(feature = "serde", serde(default = "MountainOptions::default_wavelength"))]
    pub wavelength: f64,
    /// Waves per octave, `1..=64`. Default 3.
    #[cfg_attr(feature = "serde", serde(default = "MountainOptions::default_waves_per_octave"))]
    pub waves_per_octave: u32,
    /// Frequency ratio between octaves, `(1, 16]`. Default 2.
    #[cfg_attr(feature = "serde", serde(default = "MountainOptions::default_lacunarity"))]
    pub lacunarity: f64,
    /// Amplitude ratio between octaves, `(0, 1]`. Default 0.5.
    #[cfg_attr(feature = "serde", serde(default = "MountainOptions::default_gain"))]
    pub gain: f64,
}

impl MountainOptions {
    /// `octaves` octaves up to `max_height` from `seed`, with the defaults:
    /// wavelength 2000, 3 waves per octave, lacunarity 2, gain 0.5.
    #[must_use]
    pub const fn new(seed: u64, octaves: u32, max_height: f64) -> Self {
        Self {
            seed,
            octaves,
            max_height,
            wavelength: 2000.0,
            waves_per_octave: 3,
            lacunarity: 2.0,
            gain: 0.5,
        }
    }

    /// With another first-octave [`wavelength`](Self::wavelength).
    #[must_use]
    pub const fn with_wavelength(mut self, wavelength: f64) -> Self {
        self.wavelength = wavelength;
        self
    }

    /// With another [`waves_per_octave`](Self::waves_per_octave).
    #[must_use]
    pub const fn with_waves_per_octave(mut self, waves: u32) -> Self {
        self.waves_per_octave = waves;
        self
    }

    /// With another [`lacunarity`](Self::lacunarity).
    #[must_use]
    pub const fn with_lacunarity(mut self, lacunarity: f64) -> Self {
        self.lacunarity = lacunarity;
        self
    }

    /// With another [`gain`](Self::gain).
    #[must_use]
    pub const fn with_gain(mut self, gain: f64) -> Self {
        self.gain = gain;
        self
    }

    #[cfg(feature = "serde")]
    fn default_wavelength() -> f64 {
        2000.0
    }
    #[cfg(feature = "serde")]
    fn default_waves_per_octave() -> u32 {
        3
    }
    #[cfg(feature = "serde")]
    fn default_lacunarity() -> f64 {
        2.0
    }
    #[cfg(feature = "serde")]
    fn default_gain() -> f64 {
        0.5
    }

    fn validate(&self) -> Result<(), SurfaceError> {
        let bad = |name, expected, value| {
            Err(SurfaceError::Parameter(ParameterError::Scalar { name, expected, value }))
        };
        if !(1..=24).contains(&self.octaves) {
            return bad("octaves", "in 1..=24", f64::from(self.octaves));
        }
        if !(self.max_height.is_finite() && self.max_height > 0.0) {
            return bad("max_height", "positive and finite", self.max_height);
        }
        if !(self.wavelength.is_finite() && self.wavelength > 0.0) {
            return bad("wavelength", "positive and finite", self.wavelength);
        }
        if !(1..=64).contains(&self.waves_per_octave) {
            return bad("waves_per_octave", "in 1..=64", f64::from(self.waves_per_octave));
        }
        if !(self.lacunarity > 1.0 && self.lacunarity <= 16.0) {
            return bad("lacunarity", "in (1, 16]", self.lacunarity);
        }
        if !(self.gain > 0.0 && self.gain <= 1.0) {
            return bad("gain", "in (0, 1]", self.gain);
        }
        // The last octave's wave number, as `mountains` computes it (the
        // smallest jitter, 0.8): an underflowing wavelength would make it
        // infinite.
        let mut lambda = self.wavelength;
        for _ in 1..self.octaves {
            lambda /= self.lacunarity;
        }
        let k = TAU / (lambda * 0.8);
        if !(lambda > 0.0 && k.is_finite() && (k * self.max_height).is_finite()) {
            return bad(
                "wavelength",
                "large enough that the last octave's wavelength / lacunarity^(octaves − 1) \
                 keeps its wave number and slope finite",
                self.wavelength,
            );
        }
        Ok(())
    }
}

/// A sum of sine and cosine waves over x and z; see the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightField {
    waves: Vec<Wave>,
    offset: f64,
    /// `Σ|Aᵢ|`, summed in wave order.
    amplitude_sum: f64,
    /// `Σ|Aᵢ|·|kᵢ|`.
    slope_bound: f64,
    /// `Σ|Aᵢ|·|kᵢ|²`, a bound on every second derivative (may be infinite;
    /// [`HeightField::tile`] refuses tiles whose second partials it would
    /// carry past `f64`).
    curvature_bound: f64,
}

impl HeightField {
    /// A field of `waves` around `offset` (length units). No waves is a flat
    /// plane at `offset`.
    ///
    /// ```
    /// use armature::surface::{HeightField, Wave};
    /// let f = HeightField::new(vec![Wave::sin(2.0, 0.1, 0.0, 0.0), Wave::cos(0.5, 0.0, 0.3, 1.0)], 10.0)?;
    /// assert_eq!(f.bounds(), (7.5, 12.5));
    /// assert!((f.height(0.0, 0.0) - (10.0 + 0.5 * 1f64.cos())).abs() < 1e-15);
    /// # Ok::<(), armature::SurfaceError>(())
    /// ```
    ///
    /// # Errors
    /// [`SurfaceError::Limit`] for more waves than
    /// [`Limits::max_waves`](crate::limits::Limits::max_waves);
    /// [`SurfaceError::WaveNotFinite`] for a NaN or infinite amplitude, wave
    /// vector or phase; [`SurfaceError::Parameter`] for a non-finite
    /// offset, or when `offset ± Σ|A|` or the slope bound `Σ|A|·|k|`
    /// overflows.
    pub fn new(waves: Vec<Wave>, offset: f64) -> Result<Self, SurfaceError> {
        let max = crate::limits::Limits::current().max_waves;
        crate::limits::Limits::check("max_waves", "waves", waves.len() as u64, max as u64)?;
        validate::finite("offset", offset)?;
        for (index, w) in waves.iter().enumerate() {
            for (field, value) in
                [("amplitude", w.amplitude), ("kx", w.kx), ("kz", w.kz), ("phase", w.phase)]
            {
                if !value.is_finite() {
                    return Err(SurfaceError::WaveNotFinite { index, field, value });
                }
            }
        }
        let amplitude_sum = waves.iter().fold(0.0, |acc, w| acc + w.amplitude.abs());
        if !(amplitude_sum.is_finite()
            && (offset + amplitude_sum).is_finite()
            && (offset - amplitude_sum).is_finite())
        {
            return Err(SurfaceError::Parameter(ParameterError::Scalar {
                name: "offset ± sum of |amplitude|",
                expected: "finite",
                value: amplitude_sum,
            }));
        }
        let slope_bound =
            waves.iter().fold(0.0, |acc, w| acc + w.amplitude.abs() * w.kx.hypot(w.kz));
        if !slope_bound.is_finite() {
            return Err(SurfaceError::Parameter(ParameterError::Scalar {
                name: "sum of |amplitude|·|k|",
                expected: "finite",
                value: slope_bound,
            }));
        }
        let curvature_bound = waves.iter().fold(0.0, |acc, w| {
            let k = w.kx.hypot(w.kz);
            acc + w.amplitude.abs() * k * k
        });
        Ok(Self { waves, offset, amplitude_sum, slope_bound, curvature_bound })
    }

    /// Seeded mountainous terrain: see [`MountainOptions`]. Octave `o` has
    /// wavelengths around `wavelength / lacunarity^o` (each wave jittered by
    /// a factor in `[0.8, 1.25)`), amplitudes around `gain^o`, uniformly
    /// random directions and phases and a random sine or cosine; the
    /// amplitudes are then scaled to sum to exactly `max_height / 2` (the
    /// last, smallest one absorbing the rounding) and the offset is
    /// `max_height / 2`, so that `bounds()` is exactly `(0, max_height)`.
    ///
    /// ```
    /// use armature::surface::{HeightField, MountainOptions};
    /// let alps = HeightField::mountains(&MountainOptions::new(42, 8, 4808.0).with_wavelength(20_000.0))?;
    /// assert_eq!(alps.bounds().1, 4808.0);
    /// assert_eq!(alps.waves().len(), 8 * 3);
    /// # Ok::<(), armature::SurfaceError>(())
    /// ```
    ///
    /// # Errors
    /// [`SurfaceError::Parameter`] for options out of their ranges.
    pub fn mountains(options: &MountainOptions) -> Result<Self, SurfaceError> {
        options.validate()?;
        let mut rng = SplitMix64::new(options.seed);
        let per = options.waves_per_octave;
        let mut waves = Vec::with_capacity((options.octaves * per) as usize);
        let (mut amp, mut lambda) = (1.0f64, options.wavelength);
        for _ in 0..options.octaves {
            for _ in 0..per {
                let angle = TAU * rng.next_f64();
                let k = TAU / (lambda * (0.8 + 0.45 * rng.next_f64()));
                let phase = TAU * rng.next_f64();
                let a = amp * (0.5 + rng.next_f64()) / f64::from(per);
                let kind = if rng.next_u64() & 1 == 0 { WaveKind::Sin } else { WaveKind::Cos };
                let (s, c) = angle.sin_cos();
                waves.push(Wave { amplitude: a, kx: k * c, kz: k * s, phase, kind });
            }
            amp *= options.gain;
            lambda /= options.lacunarity;
        }
        let half = 0.5 * options.max_height;
        let raw: f64 = waves.iter().map(|w| w.amplitude).sum();
        let scale = half / raw;
        let n = waves.len();
        for w in &mut waves[..n - 1] {
            w.amplitude *= scale;
        }
        // The last amplitude makes the in-order sum exactly `half`: the
        // partial sum is within a factor 2 of `half`, so the difference is
        // exact (Sterbenz) and adding it back rounds to `half` itself.
        let partial = waves[..n - 1].iter().fold(0.0, |acc, w| acc + w.amplitude.abs());
        let mut last = half - partial;
        for _ in 0..64 {
            let sum = partial + last;
            if sum == half {
                break;
            }
            last = if sum < half { next_up(last) } else { next_down(last) };
        }
        waves[n - 1].amplitude = last;
        let field = Self::new(waves, half)?;
        if field.bounds() != (0.0, options.max_height) {
            return Err(SurfaceError::Parameter(ParameterError::Scalar {
                name: "max_height",
                expected: "a positive normal number (half of it must be exact)",
                value: options.max_height,
            }));
        }
        Ok(field)
    }

    /// The waves.
    #[must_use]
    pub fn waves(&self) -> &[Wave] {
        &self.waves
    }

    /// The offset (the mean height).
    #[must_use]
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// `(offset − Σ|Aᵢ|, offset + Σ|Aᵢ|)`: every height lies within, exactly.
    #[must_use]
    pub fn bounds(&self) -> (f64, f64) {
        (self.offset - self.amplitude_sum, self.offset + self.amplitude_sum)
    }

    /// `Σ|Aᵢ|·|kᵢ|`: no gradient is longer (a Lipschitz constant of `h`, for
    /// ray marching and collision margins).
    #[must_use]
    pub fn slope_bound(&self) -> f64 {
        self.slope_bound
    }

    /// The height at `(x, z)`; finite and within [`bounds`](Self::bounds)
    /// for every input (a wave whose phase argument overflows or is NaN
    /// contributes nothing).
    #[must_use]
    pub fn height(&self, x: f64, z: f64) -> f64 {
        let sum = self.waves.iter().fold(0.0, |acc, w| acc + w.amplitude * w.shape(x, z).0);
        self.offset + sum
    }

    /// The gradient `(∂h/∂x, ∂h/∂z)`.
    #[must_use]
    pub fn gradient(&self, x: f64, z: f64) -> DVec2 {
        self.waves.iter().fold(DVec2::ZERO, |acc, w| {
            let d = w.amplitude * w.shape(x, z).1;
            acc + DVec2::new(w.kx * d, w.kz * d)
        })
    }

    /// The second derivatives `(h_xx, h_xz, h_zz)`.
    #[must_use]
    pub fn hessian(&self, x: f64, z: f64) -> (f64, f64, f64) {
        self.waves.iter().fold((0.0, 0.0, 0.0), |(xx, xz, zz), w| {
            let f = -w.amplitude * w.shape(x, z).0;
            (xx + w.kx * w.kx * f, xz + w.kx * w.kz * f, zz + w.kz * w.kz * f)
        })
    }

    /// The unit upward normal `normalize(−h_x, 1, −h_z)` (scaled first, so
    /// steep slopes cannot overflow).
    #[must_use]
    pub fn normal(&self, x: f64, z: f64) -> DVec3 {
        let g = self.gradient(x, z);
        let m = g.x.abs().max(g.y.abs()).max(1.0);
        DVec3::new(-g.x / m, 1.0 / m, -g.y / m).normalize()
    }

    /// The tile over `x ∈ [x0, x1]`, `z ∈ [z0, z1]` as a [`Surface`]. For
    /// tiles that meet seamlessly use a [`TileGrid`], or pass bit-identical
    /// edge coordinates.
    ///
    /// # Errors
    /// [`SurfaceError::InvertedDomain`] unless `x0 < x1` and `z0 < z1`, all
    /// finite; [`SurfaceError::Parameter`] (named `tile x range
    /// width (x1 − x0)` or `tile z range width (z1 − z0)`) when a width is
    /// not finite (`[−1e308, 1e308]` is wider than `f64` holds), or so
    /// large that the tile's partials (`width × slope`) or second partials
    /// (`width² × curvature`, bounded by [`HeightField::slope_bound`] and
    /// `Σ|Aᵢ|·|kᵢ|²`) would overflow to infinity or NaN.
    pub fn tile(&self, x: (f64, f64), z: (f64, f64)) -> Result<Tile<'_>, SurfaceError> {
        for (name, width_name, (a, b)) in [
            ("tile x range", "tile x range width (x1 − x0)", x),
            ("tile z range", "tile z range width (z1 − z0)", z),
        ] {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(SurfaceError::InvertedDomain { name, start: a, end: b });
            }
            let width = b - a;
            if !width.is_finite() {
                return Err(SurfaceError::Parameter(ParameterError::Scalar {
                    name: width_name,
                    expected: "finite (the range is wider than f64 can hold)",
                    value: width,
                }));
            }
            let (first, second) = (self.slope_bound * width, self.curvature_bound * width * width);
            if !(first.is_finite() && second.is_finite()) {
                return Err(SurfaceError::Parameter(ParameterError::Scalar {
                    name: width_name,
                    expected: "small enough that width × the field's slope and width² × its \
                               curvature stay finite",
                    value: width,
                }));
            }
        }
        Ok(Tile { field: self, x, z })
    }

    /// The tile over ranges the caller has checked as [`HeightField::tile`] does.
    pub(crate) fn tile_trusted(&self, x: (f64, f64), z: (f64, f64)) -> Tile<'_> {
        Tile { field: self, x, z }
    }

    /// A description of this field (its waves and offset).
    #[must_use]
    pub fn to_description(&self) -> HeightFieldDescription {
        HeightFieldDescription { waves: self.waves.clone(), offset: self.offset, mountains: None }
    }
}

fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        x
    } else if x == 0.0 {
        f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// `(1 − s)·a + s·b`: exactly `a` at `s = 0` and exactly `b` at `s = 1`.
#[inline]
fn lerp_exact(a: f64, b: f64, s: f64) -> f64 {
    (1.0 - s) * a + s * b
}

/// A rectangle of a [`HeightField`] as a [`Surface`] on the unit square.
///
/// **Orientation**: `u` runs along **z** and `v` along **x**,
/// `S(u, v) = (x(v), h(x, z), z(u))` with `z(u) = (1 − u)·z0 + u·z1` and
/// `x(v) = (1 − v)·x0 + v·x1`. This order makes `S_u × S_v` point up (+y)
/// — with u along x it would point down — and [`Surface::normal`] is the
/// field's [`HeightField::normal`].
///
/// **Seams**: the parameter-to-world maps are exact at both ends, so the
/// point at `v = 1` of one tile and at `v = 0` of its neighbour along x are
/// the same `(x, z)` — and so the same height and normal, bit for bit —
/// whenever the two tiles share the edge coordinate bit for bit, as the
/// tiles of a [`TileGrid`] do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tile<'a> {
    field: &'a HeightField,
    x: (f64, f64),
    z: (f64, f64),
}

impl Tile<'_> {
    /// The field it shows.
    #[must_use]
    pub fn field(&self) -> &HeightField {
        self.field
    }

    /// `(x0, x1)`.
    #[must_use]
    pub fn x_range(&self) -> (f64, f64) {
        self.x
    }

    /// `(z0, z1)`.
    #[must_use]
    pub fn z_range(&self) -> (f64, f64) {
        self.z
    }

    /// The world `(x, z)` at parameters `(u, v)` (clamped to the unit square).
    #[must_use]
    pub fn world(&self, u: f64, v: f64) -> (f64, f64) {
        let (u, v) = SurfaceDomain::UNIT.clamp(u, v);
        (lerp_exact(self.x.0, self.x.1, v), lerp_exact(self.z.0, self.z.1, u))
    }
}

impl Surface for Tile<'_> {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::UNIT
    }

    fn partials(&self, u: f64, v: f64) -> Partials {
        let (x, z) = self.world(u, v);
        let (sx, sz) = (self.x.1 - self.x.0, self.z.1 - self.z.0);
        let g = self.field.gradient(x, z);
        Partials {
            point: DVec3::new(x, self.field.height(x, z), z),
            du: DVec3::new(0.0, g.y * sz, sz),
            dv: DVec3::new(sx, g.x * sx, 0.0),
        }
    }

    fn point(&self, u: f64, v: f64) -> DVec3 {
        let (x, z) = self.world(u, v);
        DVec3::new(x, self.field.height(x, z), z)
    }

    fn second_partials(&self, u: f64, v: f64) -> Option<SecondPartials> {
        let (x, z) = self.world(u, v);
        let (sx, sz) = (self.x.1 - self.x.0, self.z.1 - self.z.0);
        let (hxx, hxz, hzz) = self.field.hessian(x, z);
        Some(SecondPartials {
            duu: DVec3::new(0.0, hzz * sz * sz, 0.0),
            duv: DVec3::new(0.0, hxz * sz * sx, 0.0),
            dvv: DVec3::new(0.0, hxx * sx * sx, 0.0),
        })
    }

    fn normal(&self, u: f64, v: f64) -> DVec3 {
        let (x, z) = self.world(u, v);
        self.field.normal(x, z)
    }
}

/// A regular grid of tiles addressed by integer index: tile `(i, j)` covers
/// `x ∈ [ox + i·sx, ox + (i+1)·sx]`, `z ∈ [oz + j·sz, oz + (j+1)·sz]`, each
/// edge coordinate computed by the one expression `o + n·s` for its integer
/// `n`, so neighbouring tiles share it bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct TileGrid {
    /// `[ox, oz]`: the corner of tile `(0, 0)` with the smallest x and z.
    pub origin: [f64; 2],
    /// `[sx, sz]`: tile size along x and z, positive.
    pub spacing: [f64; 2],
}

impl TileGrid {
    /// A grid with corner `origin` = `[ox, oz]` and tile size `spacing` = `[sx, sz]`.
    ///
    /// # Errors
    /// [`SurfaceError::Parameter`] for a non-finite origin or a
    /// spacing that is not positive and finite.
    pub fn new(origin: [f64; 2], spacing: [f64; 2]) -> Result<Self, SurfaceError> {
        let grid = Self { origin, spacing };
        grid.validate()?;
        Ok(grid)
    }

    fn validate(&self) -> Result<(), SurfaceError> {
        validate::finite("grid origin x", self.origin[0])?;
        validate::finite("grid origin z", self.origin[1])?;
        validate::positive("grid spacing x", self.spacing[0])?;
        validate::positive("grid spacing z", self.spacing[1])?;
        Ok(())
    }

    /// The edge coordinate `o + n·s` along x (`axis` 0) or z (`axis` 1).
    fn edge(&self, axis: usize, n: i64) -> f64 {
        self.origin[axis] + n as f64 * self.spacing[axis]
    }

    /// Tile `(i, j)` of `field`.
    ///
    /// # Errors
    /// [`SurfaceError::Parameter`] for an invalid grid (its fields
    /// are public), [`SurfaceError::InvertedDomain`] when the index is so
    /// far out that the tile's edges round together.
    pub fn tile<'a>(
        &self,
        field: &'a HeightField,
        i: i32,
        j: i32,
    ) -> Result<Tile<'a>, SurfaceError> {
        self.validate()?;
        let (i, j) = (i64::from(i), i64::from(j));
        field.tile((self.edge(0, i), self.edge(0, i + 1)), (self.edge(1, j), self.edge(1, j + 1)))
    }
}

/// A height field as plain data, for JSON/TOML files (with the `serde`
/// feature). Either explicit waves:
///
/// ```json
/// { "waves": [ { "amplitude": 40, "kx": 0.002, "kz": 0.001, "phase": 0.5, "kind": "sin" },
///              { "amplitude": 12, "kx": -0.004, "kz": 0.009, "kind": "cos" } ],
///   "offset": 100 }
/// ```
///
/// (`phase` defaults to 0, `kind` to `"sin"`, `offset` to 0), or seeded mountains:
///
/// ```json
/// { "mountains": { "seed": 7, "octaves": 8, "max_height": 1200,
///                  "wavelength": 5000, "waves_per_octave": 3, "lacunarity": 2, "gain": 0.5 } }
/// ```
///
/// (`seed`, `octaves` and `max_height` required, the rest as in
/// [`MountainOptions::new`]).
///
/// ```
/// # #[cfg(feature = "serde")] {
/// use armature::surface::HeightFieldDescription;
/// let d: HeightFieldDescription =
///     serde_json::from_str(r#"{"mountains": {"seed": 7, "octaves": 5, "max_height": 300}}"#).unwrap();
/// assert_eq!(d.build()?.bounds(), (0.0, 300.0));
/// # }
/// # Ok::<(), armature::SurfaceError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct HeightFieldDescription {
    /// Explicit waves.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Vec::is_empty"))]
    pub waves: Vec<Wave>,
    /// Offset (mean height) of explicit waves.
    #[cfg_attr(feature = "serde", serde(default))]
    pub offset: f64,
    /// Seeded mountains instead of explicit waves.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub mountains: Option<MountainOptions>,
}

impl HeightFieldDescription {
    /// Validate and build the field.
    ///
    /// # Errors
    /// [`SurfaceError::Incompatible`] when both `mountains` and
    /// `waves`/`offset` are given; the errors of [`HeightField::new`] and
    /// [`HeightField::mountains`].
    pub fn build(&self) -> Result<HeightField, SurfaceError> {
        match &self.mountains {
            Some(m) if self.waves.is_empty() && self.offset == 0.0 => HeightField::mountains(m),
            Some(_) => Err(SurfaceError::Incompatible(
                "height field: give either `mountains` or `waves`/`offset`, not both".into(),
            )),
            None => HeightField::new(self.waves.clone(), self.offset),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn custom() -> HeightField {
        HeightField::new(
            vec![
                Wave::sin(3.0, 0.05, 0.02, 0.3),
                Wave::cos(-1.25, -0.11, 0.07, 2.0),
                Wave::sin(0.4, 0.9, -1.3, -1.0),
                Wave::cos(0.1, 3.0, 2.0, 0.0),
            ],
            -7.5,
        )
        .unwrap()
    }

    #[test]
    fn a_million_random_samples_stay_within_bounds() {
        let fields = [
            custom(),
            HeightField::mountains(&MountainOptions::new(1, 10, 1000.0)).unwrap(),
            HeightField::mountains(&MountainOptions::new(2, 3, 0.1).with_gain(1.0)).unwrap(),
            // Amplitudes that do not add up exactly in binary.
            HeightField::new(
                (1..40).map(|i| Wave::sin(0.1 * i as f64, 0.37 * i as f64, 0.0, 0.0)).collect(),
                0.3,
            )
            .unwrap(),
        ];
        let mut rng = SplitMix64::new(99);
        for (k, f) in fields.iter().enumerate() {
            let (lo, hi) = f.bounds();
            let (mut seen_lo, mut seen_hi) = (f64::INFINITY, f64::NEG_INFINITY);
            let count = 1_000_000 / fields.len() + 1;
            for n in 0..count {
                // Mostly within a few wavelengths, sometimes far out.
                let scale = [1e2, 1e4, 1e7, 1e15][n % 4];
                let x = scale * (2.0 * rng.next_f64() - 1.0);
                let z = scale * (2.0 * rng.next_f64() - 1.0);
                let h = f.height(x, z);
                assert!(h >= lo && h <= hi, "field {k}: h({x}, {z}) = {h} outside [{lo}, {hi}]");
                seen_lo = seen_lo.min(h);
                seen_hi = seen_hi.max(h);
            }
            println!("field {k}: bounds [{lo}, {hi}], samples in [{seen_lo}, {seen_hi}]");
        }
        // A thousand waves at their peak together (k = 0, cos 0 = 1): the
        // rounded sum reaches the rounded bound exactly and never passes it.
        let mut rng = SplitMix64::new(5);
        let peak: Vec<Wave> =
            (0..1000).map(|_| Wave::cos(rng.next_f64() * 1e3 - 500.0, 0.0, 0.0, 0.0)).collect();
        let mixed: Vec<Wave> =
            peak.iter().map(|w| Wave::cos(w.amplitude.abs(), 0.0, 0.0, 0.0)).collect();
        let f = HeightField::new(mixed, 0.1).unwrap();
        assert_eq!(f.height(3.0, 4.0), f.bounds().1);
        let f = HeightField::new(mixed_neg(&peak), -0.1).unwrap();
        assert_eq!(f.height(3.0, 4.0), f.bounds().0);
        fn mixed_neg(w: &[Wave]) -> Vec<Wave> {
            w.iter().map(|w| Wave::cos(-w.amplitude.abs(), 0.0, 0.0, 0.0)).collect()
        }
        // Waves at their peak together: the bound is reached, not exceeded.
        let f = HeightField::new(
            vec![Wave::cos(0.1, 1.0, 0.0, 0.0), Wave::cos(0.2, 0.0, 1.0, 0.0)],
            0.7,
        )
        .unwrap();
        assert_eq!(f.height(0.0, 0.0), 0.7 + (0.1 + 0.2));
        assert!(f.height(0.0, 0.0) <= f.bounds().1);
    }

    #[test]
    fn non_finite_coordinates_give_finite_heights() {
        let f = custom();
        for (x, z) in
            [(f64::NAN, 0.0), (f64::INFINITY, 1.0), (1e308, 1e308), (0.0, f64::NEG_INFINITY)]
        {
            let h = f.height(x, z);
            assert!(h.is_finite() && h >= f.bounds().0 && h <= f.bounds().1, "{x} {z}: {h}");
            assert!(f.normal(x, z).is_finite() && f.gradient(x, z).is_finite());
        }
        assert_eq!(f.height(f64::NAN, f64::NAN), f.offset());
    }

    #[test]
    fn gradient_hessian_and_normal_match_finite_differences() {
        let mountains =
            HeightField::mountains(&MountainOptions::new(5, 8, 900.0).with_wavelength(3000.0))
                .unwrap();
        let mut rng = SplitMix64::new(3);
        for (f, h, scale) in [(custom(), 1e-5, 100.0), (mountains, 1e-3, 5000.0)] {
            let mut worst = 0.0f64;
            for _ in 0..2000 {
                let (x, z) = (scale * (rng.next_f64() - 0.5), scale * (rng.next_f64() - 0.5));
                let g = f.gradient(x, z);
                let fd = DVec2::new(
                    (f.height(x + h, z) - f.height(x - h, z)) / (2.0 * h),
                    (f.height(x, z + h) - f.height(x, z - h)) / (2.0 * h),
                );
                let e = (g - fd).length() / g.length().max(1.0);
                worst = worst.max(e);
                assert!(e < 1e-6, "gradient at ({x}, {z}): {g:?} vs {fd:?}");
                let n = f.normal(x, z);
                let nfd = DVec3::new(-fd.x, 1.0, -fd.y).normalize();
                assert!((n - nfd).length() < 1e-6 && n.y > 0.0, "normal at ({x}, {z})");
                assert!(g.length() <= f.slope_bound());
                let (hxx, hxz, hzz) = f.hessian(x, z);
                let gx = (f.gradient(x + h, z) - f.gradient(x - h, z)) / (2.0 * h);
                let gz = (f.gradient(x, z + h) - f.gradient(x, z - h)) / (2.0 * h);
                let hs = hxx.abs().max(hzz.abs()).max(1.0);
                assert!((hxx - gx.x).abs() < 1e-6 * hs && (hzz - gz.y).abs() < 1e-6 * hs);
                assert!((hxz - gx.y).abs() < 1e-6 * hs && (hxz - gz.x).abs() < 1e-6 * hs);
            }
            println!("gradient vs central differences: {worst:e}");
        }
    }

    #[test]
    fn neighbouring_tiles_share_edge_heights_exactly() {
        let f = HeightField::mountains(&MountainOptions::new(11, 9, 700.0).with_wavelength(900.0))
            .unwrap();
        // Awkward spacing and origin, negative and far-out indices.
        let grid = TileGrid::new([-1000.1, 55.55], [37.3, 21.7]).unwrap();
        let us: Vec<f64> =
            (0..=64).map(|k| k as f64 / 64.0).chain([0.1, 0.3, 1.0 / 3.0, 0.7]).collect();
        let mut compared = 0;
        for i in [-7, -1, 0, 1, 5, 100_000, 2_000_000] {
            for j in [-3, 0, 2, -400_000] {
                let t = grid.tile(&f, i, j).unwrap();
                let right = grid.tile(&f, i + 1, j).unwrap();
                let up = grid.tile(&f, i, j + 1).unwrap();
                let diag = grid.tile(&f, i + 1, j + 1).unwrap();
                for &s in &us {
                    // v runs along x: v = 1 here is v = 0 on the right.
                    let (a, b) = (t.point(s, 1.0), right.point(s, 0.0));
                    assert_eq!(
                        a.to_array().map(f64::to_bits),
                        b.to_array().map(f64::to_bits),
                        "x edge {i},{j} at {s}"
                    );
                    assert_eq!(t.normal(s, 1.0), right.normal(s, 0.0));
                    // u runs along z: u = 1 here is u = 0 above.
                    let (a, b) = (t.point(1.0, s), up.point(0.0, s));
                    assert_eq!(
                        a.to_array().map(f64::to_bits),
                        b.to_array().map(f64::to_bits),
                        "z edge {i},{j} at {s}"
                    );
                    compared += 2;
                }
                assert_eq!(t.point(1.0, 1.0), diag.point(0.0, 0.0));
                assert_eq!(t.point(1.0, 1.0).y, f.height(t.x_range().1, t.z_range().1));
            }
        }
        assert!(compared > 1000);
    }

    #[test]
    fn tiles_are_surfaces_facing_up() {
        let f = custom();
        let t = f.tile((-20.0, 30.0), (5.0, 12.5)).unwrap();
        assert_eq!(t.domain(), SurfaceDomain::UNIT);
        assert_eq!(t.point(0.0, 0.0), DVec3::new(-20.0, f.height(-20.0, 5.0), 5.0));
        assert_eq!(t.point(1.0, 1.0), DVec3::new(30.0, f.height(30.0, 12.5), 12.5));
        let h = 1e-6;
        for k in 0..200 {
            let (u, v) = (
                (k as f64 * 0.618).fract() * 0.98 + 0.01,
                (k as f64 * 0.377).fract() * 0.98 + 0.01,
            );
            let p = t.partials(u, v);
            let n = p.du.cross(p.dv).normalize();
            assert!(n.y > 0.0 && (n - t.normal(u, v)).length() < 1e-12, "{n:?}");
            let fu = (t.point(u + h, v) - t.point(u - h, v)) / (2.0 * h);
            let fv = (t.point(u, v + h) - t.point(u, v - h)) / (2.0 * h);
            assert!(
                (fu - p.du).length() < 1e-6 * p.du.length()
                    && (fv - p.dv).length() < 1e-6 * p.dv.length()
            );
            let sp = t.second_partials(u, v).unwrap();
            let duu = (t.partials(u + h, v).du - t.partials(u - h, v).du) / (2.0 * h);
            let duv = (t.partials(u, v + h).du - t.partials(u, v - h).du) / (2.0 * h);
            let dvv = (t.partials(u, v + h).dv - t.partials(u, v - h).dv) / (2.0 * h);
            for (a, b) in [(sp.duu, duu), (sp.duv, duv), (sp.dvv, dvv)] {
                assert!((a - b).length() < 1e-5 * a.length().max(1.0), "{a:?} vs {b:?}");
            }
        }
        // Clamped and NaN parameters stay on the tile.
        assert_eq!(t.point(f64::NAN, 2.0), t.point(0.0, 1.0));
    }

    #[test]
    fn mountains_hit_their_maximum_exactly() {
        for (seed, octaves, h) in [
            (0, 1, 1.0),
            (1, 2, 0.1),
            (2, 6, 1234.5),
            (3, 8, 8848.86),
            (4, 12, 1e-3),
            (5, 24, 3e5),
            (6, 7, 0.3),
        ] {
            for per in [1, 3, 7] {
                let o = MountainOptions::new(seed, octaves, h).with_waves_per_octave(per);
                let f = HeightField::mountains(&o).unwrap();
                assert_eq!(
                    f.bounds(),
                    (0.0, h),
                    "seed {seed}, octaves {octaves}, {per} per octave"
                );
                assert_eq!(f.waves().len(), (octaves * per) as usize);
            }
        }
        let a = HeightField::mountains(&MountainOptions::new(9, 6, 500.0)).unwrap();
        let b = HeightField::mountains(&MountainOptions::new(9, 6, 500.0)).unwrap();
        let c = HeightField::mountains(&MountainOptions::new(10, 6, 500.0)).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.height(123.0, 456.0), c.height(123.0, 456.0));
        // Octaves double in frequency and halve in amplitude (on average).
        let k = |w: &Wave| w.kx.hypot(w.kz);
        let w = a.waves();
        assert!(k(&w[15]) > 4.0 * k(&w[0]) && w[15].amplitude < w[0].amplitude);
    }

    #[test]
    fn invalid_height_field_inputs() {
        let ok = Wave::sin(1.0, 0.1, 0.2, 0.0);
        for (field, wave) in [
            ("amplitude", Wave { amplitude: f64::NAN, ..ok }),
            ("kx", Wave { kx: f64::INFINITY, ..ok }),
            ("kz", Wave { kz: f64::NEG_INFINITY, ..ok }),
            ("phase", Wave { phase: f64::NAN, ..ok }),
        ] {
            let e = HeightField::new(vec![ok, wave], 0.0).unwrap_err();
            assert!(
                matches!(e, SurfaceError::WaveNotFinite { index: 1, field: f, .. } if f == field),
                "{e:?}"
            );
            assert!(e.to_string().contains(&format!("waves[1].{field}")), "{e}");
        }
        let e = HeightField::new(vec![ok], f64::NAN).unwrap_err();
        assert!(
            matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: "offset", .. })),
            "{e:?}"
        );
        let big = Wave::sin(1e308, 0.0, 0.0, 0.0);
        let e = HeightField::new(vec![big, big], 0.0).unwrap_err();
        assert!(matches!(e, SurfaceError::Parameter(ParameterError::Scalar { .. })), "{e:?}");
        let e = HeightField::new(vec![big], 1e308).unwrap_err();
        assert!(matches!(e, SurfaceError::Parameter(ParameterError::Scalar { .. })), "{e:?}");
        let e = HeightField::new(vec![Wave::sin(1e200, 1e200, 0.0, 0.0)], 0.0).unwrap_err();
        assert!(e.to_string().contains("|k|"), "{e}");
        let m = MountainOptions::new(1, 4, 100.0);
        for (name, o) in [
            ("octaves", MountainOptions::new(1, 0, 100.0)),
            ("octaves", MountainOptions::new(1, 25, 100.0)),
            ("max_height", MountainOptions::new(1, 4, 0.0)),
            ("max_height", MountainOptions::new(1, 4, f64::NAN)),
            ("max_height", MountainOptions::new(1, 4, f64::INFINITY)),
            ("wavelength", m.with_wavelength(-1.0)),
            ("waves_per_octave", m.with_waves_per_octave(0)),
            ("lacunarity", m.with_lacunarity(1.0)),
            ("gain", m.with_gain(0.0)),
            ("gain", m.with_gain(1.5)),
        ] {
            let e = HeightField::mountains(&o).unwrap_err();
            assert!(
                matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: n, .. }) if n == name),
                "{name}: {e:?}"
            );
        }
        let f = custom();
        for (x, z) in
            [((1.0, 1.0), (0.0, 1.0)), ((2.0, 1.0), (0.0, 1.0)), ((0.0, 1.0), (f64::NAN, 1.0))]
        {
            let e = f.tile(x, z).unwrap_err();
            assert!(matches!(e, SurfaceError::InvertedDomain { .. }), "{e:?}");
        }
        for (o, s) in
            [([f64::NAN, 0.0], [1.0, 1.0]), ([0.0, 0.0], [0.0, 1.0]), ([0.0, 0.0], [1.0, -2.0])]
        {
            let e = TileGrid::new(o, s).unwrap_err();
            assert!(matches!(e, SurfaceError::Parameter(ParameterError::Scalar { .. })), "{e:?}");
        }
        // Ranges wider than f64 holds, and widths that would carry the
        // partials (slope bound 0.96 here) or second partials past it.
        for (x, z, name) in [
            ((-1e308, 1e308), (0.0, 1.0), "tile x range width (x1 − x0)"),
            ((0.0, 1.0), (-f64::MAX, f64::MAX), "tile z range width (z1 − z0)"),
            ((0.0, 1.0), (0.0, 1e200), "tile z range width (z1 − z0)"),
        ] {
            let e = f.tile(x, z).unwrap_err();
            assert!(
                matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: n, .. }) if n == name),
                "{x:?} × {z:?}: {e:?}"
            );
        }
        let e = f.tile((-1e308, 1e308), (0.0, 1.0)).unwrap_err();
        assert!(e.to_string().contains("got inf"), "{e}");
        assert!(f.tile((0.0, 1e150), (-1e150, 0.0)).is_ok());
        let wide = TileGrid::new([0.0, 0.0], [1e308, 1.0]).unwrap();
        let e = wide.tile(&f, 1, 0).unwrap_err();
        assert!(matches!(e, SurfaceError::InvertedDomain { name: "tile x range", .. }), "{e:?}");
        // An octave stack whose last wavelength underflows.
        let e =
            HeightField::mountains(&m.with_wavelength(1e-307).with_lacunarity(16.0)).unwrap_err();
        assert!(
            matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: "wavelength", .. })),
            "{e:?}"
        );
        // Tiles so far out that their edges round together.
        let grid = TileGrid::new([1e18, 0.0], [1.0, 1.0]).unwrap();
        assert!(matches!(grid.tile(&f, 0, 0).unwrap_err(), SurfaceError::InvertedDomain { .. }));
    }

    #[cfg(feature = "serde")]
    #[test]
    fn descriptions() {
        let d: HeightFieldDescription = serde_json::from_str(
            r#"{"waves": [{"amplitude": 40, "kx": 0.002, "kz": 0.001, "phase": 0.5, "kind": "sin"},
                          {"amplitude": 12, "kx": -0.004, "kz": 0.009, "kind": "cos"}],
                "offset": 100}"#,
        )
        .unwrap();
        let f = d.build().unwrap();
        assert_eq!(f.bounds(), (48.0, 152.0));
        assert_eq!(f.waves()[1].phase, 0.0);
        let back: HeightFieldDescription =
            serde_json::from_str(&serde_json::to_string(&f.to_description()).unwrap()).unwrap();
        assert_eq!(back.build().unwrap(), f);
        let m: HeightFieldDescription = serde_json::from_str(
            r#"{"mountains": {"seed": 7, "octaves": 8, "max_height": 1200, "wavelength": 5000}}"#,
        )
        .unwrap();
        let mf = m.build().unwrap();
        assert_eq!(mf.bounds(), (0.0, 1200.0));
        assert_eq!(
            mf,
            HeightField::mountains(&MountainOptions::new(7, 8, 1200.0).with_wavelength(5000.0))
                .unwrap()
        );
        let both = HeightFieldDescription { offset: 1.0, ..m };
        assert!(matches!(both.build().unwrap_err(), SurfaceError::Incompatible(_)));
        let e = serde_json::from_str::<HeightFieldDescription>(
            r#"{"mountains": {"seed": 1, "octaves": 2}}"#,
        );
        assert!(e.unwrap_err().to_string().contains("max_height"));
        let e = serde_json::from_str::<HeightFieldDescription>(r#"{"wave": []}"#);
        assert!(e.unwrap_err().to_string().contains("wave"));
        let g: TileGrid =
            serde_json::from_str(r#"{"origin": [0, 0], "spacing": [64, 64]}"#).unwrap();
        assert!(g.tile(&mf, 3, -2).is_ok());
    }

    #[test]
    fn wave_count_is_bounded_by_max_waves() {
        let w = Wave::sin(1.0, 1.0, 0.0, 0.0);
        let max = crate::limits::Limits::DEFAULT.max_waves;
        assert!(HeightField::new(vec![w; max], 0.0).is_ok());
        match HeightField::new(vec![w; max + 1], 0.0) {
            Err(SurfaceError::Limit(l)) => {
                assert_eq!((l.limit, l.value, l.max), ("max_waves", max as u64 + 1, max as u64));
            }
            other => panic!("expected the max_waves limit, got {other:?}"),
        }
    }
}
