//! Gerstner (trochoidal) waves: past Chapter 21, "Modeling Techniques",
//! whose wave models lack sharp crests. Each water particle moves on a
//! circle, so the points crowd towards the crests and spread in the
//! troughs (Tessendorf, "Simulating Ocean Water", 2001; Finch, "Effective
//! Water Simulation from Physical Models", GPU Gems 1, ch. 1, 2004).
//!
//! For waves of unit direction `Dᵢ`, wave number `kᵢ = 2π/λᵢ`, amplitude
//! `Aᵢ`, steepness `Qᵢ ∈ [0, 1]`, angular frequency `ωᵢ = kᵢ cᵢ` (deep water
//! `ωᵢ² = g kᵢ` when no speed is given) and phase `φᵢ`, with
//! `θᵢ = kᵢ Dᵢ·(x, z) − ωᵢ t + φᵢ`, the ground point `(x, z)` moves to
//!
//! `P = (x − Σ Qᵢ Aᵢ Dxᵢ sin θᵢ,  Σ Aᵢ cos θᵢ,  z − Σ Qᵢ Aᵢ Dzᵢ sin θᵢ)`.
//!
//! The crest (`θ = 0`) is where the horizontal map compresses: its Jacobian
//! is `I − Σ Qᵢ kᵢ Aᵢ cos θᵢ DᵢDᵢᵀ`, whose eigenvalues are at least
//! `1 − Σ Qᵢ kᵢ Aᵢ`; so `Σ Qᵢ kᵢ Aᵢ ≤ 1` guarantees the surface never loops
//! over itself. [`Gerstner::new`] refuses a steeper set or scales every
//! `Qᵢ` down ([`Steepness`]). For one wave the curvature at the crest is
//! `A k² / (1 − Q k A)²` and at the trough `A k² / (1 + Q k A)²`.
//!
//! ```
//! use armature::sim::water::{Extent, Gerstner, GerstnerWave, Steepness, WaterField};
//! let w = GerstnerWave::new([1.0, 0.0], 10.0, 1.0, 1.0);
//! let sea = Gerstner::new(Extent::centered(20.0)?, &[w, w], Steepness::Clamp)?;
//! assert!(sea.clamped().is_some());
//! assert!(sea.steepness_sum() <= 1.0);
//! assert!(sea.height(3.0, 1.0, 0.5).abs() <= sea.height_bound());
//! # Ok::<(), armature::SimError>(())
//! ```

use super::waves::{check, sin_cos, time_phase, unit_direction};
use super::{Extent, WaterField, WaterSample, GRAVITY};
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use glam::Vec3;
use std::f64::consts::TAU;

/// One Gerstner wave; see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct GerstnerWave {
    /// Direction of travel `(x, z)`, finite and non-zero (normalised by
    /// [`Gerstner::new`]).
    pub direction: [f32; 2],
    /// Wavelength `λ` (m), positive.
    pub wavelength: f32,
    /// Amplitude `A` (m), non-negative.
    pub amplitude: f32,
    /// Steepness `Q ∈ [0, 1]` (0: a plain cosine wave).
    pub steepness: f32,
    /// Phase speed (m/s), non-negative; `None` for deep-water dispersion
    /// `c = √(g/k)`. Default `None`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub speed: Option<f32>,
    /// Phase `φ` (radians). Default 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub phase: f32,
}

impl GerstnerWave {
    /// A deep-water wave with phase 0 (checked by [`Gerstner::new`]).
    #[must_use]
    pub const fn new(direction: [f32; 2], wavelength: f32, amplitude: f32, steepness: f32) -> Self {
        Self { direction, wavelength, amplitude, steepness, speed: None, phase: 0.0 }
    }

    /// The wave number `k = 2π/λ`.
    #[must_use]
    pub fn k(&self) -> f32 {
        (TAU / f64::from(self.wavelength)) as f32
    }

    /// The angular frequency: `k c`, or `√(g k)` without a speed.
    #[must_use]
    pub fn omega(&self) -> f32 {
        let k = TAU / f64::from(self.wavelength);
        match self.speed {
            Some(c) => (k * f64::from(c)) as f32,
            None => (f64::from(GRAVITY) * k).sqrt() as f32,
        }
    }
}

/// What [`Gerstner::new`] does with a set whose `Σ Qᵢ kᵢ Aᵢ` exceeds 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Steepness {
    /// Refuse it with an error. The default.
    #[default]
    Refuse,
    /// Scale every `Qᵢ` by `1/Σ` (and record the factor).
    Clamp,
}

/// A precomputed wave: normalised direction, `k`, `ω`, `Q A`, `Q A k`, `A k`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Term {
    d: [f32; 2],
    k: f32,
    omega: f32,
    phase: f32,
    a: f32,
    qa: f32,
    qak: f32,
    ak: f32,
}

/// A sum of Gerstner waves over an [`Extent`]; see the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct Gerstner {
    extent: Extent,
    waves: Vec<GerstnerWave>,
    terms: Vec<Term>,
    sum: f32,
    clamped: Option<f32>,
    bound: f32,
}

/// `Σ Qᵢ kᵢ Aᵢ` in f64.
fn steepness_sum(waves: &[GerstnerWave]) -> f64 {
    waves
        .iter()
        .map(|w| f64::from(w.steepness) * (TAU / f64::from(w.wavelength)) * f64::from(w.amplitude))
        .sum()
}

impl Gerstner {
    /// The waves over `extent`, each checked (direction normalised), with
    /// `Σ Qᵢ kᵢ Aᵢ ≤ 1` enforced by `policy`.
    ///
    /// # Errors
    /// [`SimError::Limit`] past [`Limits::max_waves`];
    /// [`SimError::Field`] naming `waves[i].direction`, `.wavelength`,
    /// `.amplitude`, `.steepness`, `.speed` or `.phase`;
    /// with [`Steepness::Refuse`], [`SimError::Parameter`] naming
    /// `sum of steepness·k·amplitude` when it exceeds 1.
    pub fn new(
        extent: Extent,
        waves: &[GerstnerWave],
        policy: Steepness,
    ) -> Result<Self, SimError> {
        extent.validate()?;
        let max = Limits::current().max_waves;
        Limits::check("max_waves", "waves", waves.len() as u64, max as u64)?;
        let mut checked = Vec::with_capacity(waves.len());
        for (i, w) in waves.iter().enumerate() {
            let at = Some(("waves", i));
            let mut w = *w;
            w.direction = unit_direction(at, w.direction)?;
            let l = w.wavelength;
            check(at, "wavelength", "positive and finite", l, l.is_finite() && l > 0.0)?;
            let a = w.amplitude;
            check(at, "amplitude", "non-negative and finite", a, a.is_finite() && a >= 0.0)?;
            let q = w.steepness;
            check(at, "steepness", "in [0, 1]", q, (0.0..=1.0).contains(&q))?;
            if let Some(c) = w.speed {
                check(at, "speed", "non-negative and finite", c, c.is_finite() && c >= 0.0)?;
            }
            check(at, "phase", "finite", w.phase, w.phase.is_finite())?;
            let (k, om) = (w.k(), w.omega());
            check(
                at,
                "wavelength",
                "long enough that k, ω and k·amplitude are finite f32",
                l,
                k.is_finite() && om.is_finite() && (k * a).is_finite(),
            )?;
            checked.push(w);
        }
        let sum = steepness_sum(&checked);
        let mut clamped = None;
        if sum > 1.0 {
            match policy {
                Steepness::Refuse => {
                    return Err(ParameterError::Scalar {
                        name: "sum of steepness·k·amplitude",
                        expected: "at most 1 (the surface would loop over itself)",
                        value: sum,
                    }
                    .into())
                }
                Steepness::Clamp => {
                    let mut f = (1.0 / sum) as f32;
                    let scaled = |f: f32| {
                        let mut v = checked.clone();
                        for w in &mut v {
                            w.steepness *= f;
                        }
                        v
                    };
                    let mut v = scaled(f);
                    let mut guard = 0;
                    while steepness_sum(&v) > 1.0 && guard < 64 {
                        f *= 1.0 - f32::EPSILON;
                        v = scaled(f);
                        guard += 1;
                    }
                    checked = v;
                    clamped = Some(f);
                }
            }
        }
        Ok(Self::build(extent, checked, clamped))
    }

    /// Build from checked waves without enforcing the steepness sum (the
    /// tests use it to show an over-steep set loops).
    fn build(extent: Extent, waves: Vec<GerstnerWave>, clamped: Option<f32>) -> Self {
        let terms: Vec<Term> = waves
            .iter()
            .map(|w| {
                let k = w.k();
                Term {
                    d: w.direction,
                    k,
                    omega: w.omega(),
                    phase: w.phase,
                    a: w.amplitude,
                    qa: w.steepness * w.amplitude,
                    qak: w.steepness * w.amplitude * k,
                    ak: w.amplitude * k,
                }
            })
            .collect();
        let sum = steepness_sum(&waves) as f32;
        let mut bound = 0.0f32;
        for t in &terms {
            bound += t.a;
        }
        Self { extent, waves, terms, sum, clamped, bound }
    }

    /// Without the steepness check (tests only).
    #[cfg(test)]
    pub(crate) fn unchecked(extent: Extent, waves: &[GerstnerWave]) -> Self {
        let mut v = waves.to_vec();
        for w in &mut v {
            w.direction = unit_direction(None, w.direction).unwrap();
        }
        Self::build(extent, v, None)
    }

    /// `Σ Qᵢ kᵢ Aᵢ` of the waves as kept (after any clamping): at most 1.
    #[must_use]
    pub fn steepness_sum(&self) -> f32 {
        self.sum
    }

    /// The factor every `Qᵢ` was scaled by under [`Steepness::Clamp`], or
    /// `None` when the set was steep enough as given.
    #[must_use]
    pub fn clamped(&self) -> Option<f32> {
        self.clamped
    }

    /// The waves as kept (directions normalised, steepness clamped).
    #[must_use]
    pub fn waves(&self) -> &[GerstnerWave] {
        &self.waves
    }
}

impl WaterField for Gerstner {
    fn extent(&self) -> Extent {
        self.extent
    }

    fn sample(&self, x: f32, z: f32, t: f32) -> WaterSample {
        let (mut px, mut py, mut pz) = (0.0f32, 0.0f32, 0.0f32);
        // Sums of Q A k cos θ D Dᵀ and of A k sin θ D.
        let (mut jxx, mut jxz, mut jzz) = (0.0f32, 0.0f32, 0.0f32);
        let (mut yx, mut yz) = (0.0f32, 0.0f32);
        for w in &self.terms {
            let theta = w.k * (w.d[0] * x + w.d[1] * z) + w.phase - time_phase(w.omega, t);
            let (s, c) = sin_cos(theta);
            py += w.a * c;
            let qs = w.qa * s;
            px += qs * w.d[0];
            pz += qs * w.d[1];
            let qc = w.qak * c;
            jxx += qc * w.d[0] * w.d[0];
            jxz += qc * w.d[0] * w.d[1];
            jzz += qc * w.d[1] * w.d[1];
            let as_ = w.ak * s;
            yx += as_ * w.d[0];
            yz += as_ * w.d[1];
        }
        let s = WaterSample {
            position: Vec3::new(x - px, py, z - pz),
            d_x: Vec3::new(1.0 - jxx, -yx, -jxz),
            d_z: Vec3::new(-jxz, -yz, 1.0 - jzz),
        };
        if s.position.is_finite() && s.d_x.is_finite() && s.d_z.is_finite() {
            s
        } else {
            WaterSample::height(x, z, 0.0, 0.0, 0.0)
        }
    }

    fn height(&self, x: f32, z: f32, t: f32) -> f32 {
        let mut py = 0.0f32;
        for w in &self.terms {
            let theta = w.k * (w.d[0] * x + w.d[1] * z) + w.phase - time_phase(w.omega, t);
            py += w.a * sin_cos(theta).1;
        }
        py
    }

    /// `Σ Aᵢ`, summed in `f32` in the order the heights are: exact.
    fn height_bound(&self) -> f32 {
        self.bound
    }
}

#[cfg(test)]
#[path = "gerstner_tests.rs"]
mod tests;
