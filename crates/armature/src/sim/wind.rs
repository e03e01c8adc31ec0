//! Wind: a per-triangle aerodynamic force from the velocity of the surface
//! relative to the air.
//!
//! Each triangle of area `A`, unit normal `n̂` and relative velocity
//! `v = v_triangle − v_wind` (the mean of its corners' velocities minus the
//! wind at the substep's time), with `û = v/|v|` and `cos θ = |n̂·û|`,
//! feels the drag `F_D = −½ ρ C_D A |v|² cos θ · n̂'` along its normal (`n̂'`
//! the normal turned to face `v`) and the lift `F_L = −½ ρ C_L A |v|² cos θ
//! · (n̂' − cos θ û)`, perpendicular to the flow; a third of the sum goes to
//! each corner. Both grow with `A·|v|²`, as pressure forces do, and vanish
//! for a triangle edge-on to the flow (drag) or face-on (lift). This is the
//! per-face model of cloth aerodynamics used in games and film (e.g. Wilson,
//! Lam and Hoelzl, "Aerodynamic Forces on Cloth", Cloth Simulation in
//! Computer Graphics, 2014).

use super::solver::{ForceField, ForceState};
use crate::error::{ParameterError, SimError};
use crate::rng::SplitMix64;
use glam::Vec3;

/// The air's velocity over time (uniform in space).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum WindField {
    /// A steady wind (m/s).
    Constant(Vec3),
    /// A mean wind with seeded gusts, smooth in time.
    Gusting(Gusts),
}

/// Gusts: `mean + gust ⊙ n(t)`, where each component of `n` is seeded value
/// noise in `[−1, 1]`: random values at times `k·period` blended with
/// `smoothstep`, so the wind is continuous with a continuous derivative
/// (C¹), and equal seeds give equal winds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gusts {
    /// The mean wind (m/s).
    pub mean: Vec3,
    /// The largest deviation from the mean per axis (m/s, each ≥ 0).
    pub gust: Vec3,
    /// The time between independent gust values (s, positive).
    pub period: f32,
    /// Seed of the SplitMix64 generator that draws the gust values.
    pub seed: u64,
}

impl WindField {
    /// The wind velocity at time `t` (s).
    #[must_use]
    pub fn velocity(&self, t: f64) -> Vec3 {
        match self {
            Self::Constant(v) => *v,
            Self::Gusting(g) => {
                let s = t / f64::from(g.period);
                let s = if s.is_finite() { s } else { 0.0 };
                let k = s.floor();
                let f = (s - k) as f32;
                let blend = f * f * (3.0 - 2.0 * f);
                let key = k as i64 as u64;
                let noise = |axis: u64| {
                    let at = |knot: u64| {
                        let mut r =
                            SplitMix64::new(g.seed ^ knot.wrapping_mul(3).wrapping_add(axis));
                        r.f32_in(-1.0, 1.0)
                    };
                    let (a, b) = (at(key), at(key.wrapping_add(1)));
                    a + (b - a) * blend
                };
                g.mean + g.gust * Vec3::new(noise(0), noise(1), noise(2))
            }
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        let bad = |name, expected, v: Vec3| -> Result<(), SimError> {
            let value = v.as_dvec3().to_array().to_vec();
            Err(ParameterError::Vector { name, expected, value }.into())
        };
        match self {
            Self::Constant(v) if !v.is_finite() => bad("wind", "finite", *v),
            Self::Gusting(g) if !g.mean.is_finite() => bad("gusts.mean", "finite", g.mean),
            Self::Gusting(g) if !(g.gust.is_finite() && g.gust.min_element() >= 0.0) => {
                bad("gusts.gust", "finite and non-negative", g.gust)
            }
            Self::Gusting(g) if !(g.period.is_finite() && g.period > 0.0) => {
                Err(ParameterError::Scalar {
                    name: "gusts.period",
                    expected: "positive and finite",
                    value: g.period.into(),
                }
                .into())
            }
            _ => Ok(()),
        }
    }
}

/// The air and the surface's aerodynamic coefficients. Build from
/// [`WindOptions::DEFAULT`] with the `with_*` methods.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct WindOptions {
    /// Air density ρ (kg/m³, ≥ 0); default 1.225 (sea level, 15 °C).
    pub air_density: f32,
    /// Drag coefficient `C_D` (≥ 0); default 1.0.
    pub drag: f32,
    /// Lift coefficient `C_L` (≥ 0); default 0.25.
    pub lift: f32,
}

impl WindOptions {
    /// The defaults; see each field.
    pub const DEFAULT: Self = Self { air_density: 1.225, drag: 1.0, lift: 0.25 };

    /// With this air density (kg/m³).
    #[must_use]
    pub const fn with_air_density(mut self, rho: f32) -> Self {
        self.air_density = rho;
        self
    }

    /// With this drag coefficient.
    #[must_use]
    pub const fn with_drag(mut self, drag: f32) -> Self {
        self.drag = drag;
        self
    }

    /// With this lift coefficient.
    #[must_use]
    pub const fn with_lift(mut self, lift: f32) -> Self {
        self.lift = lift;
        self
    }
}

impl Default for WindOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Wind acting on the triangles of a surface of particles; a
/// [`ForceField`]. See the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    field: WindField,
    options: WindOptions,
    triangles: Vec<[u32; 3]>,
}

impl Wind {
    /// Wind `field` on the triangle list `indices` over `particles`
    /// particles (e.g. [`Cloth::triangles`](super::Cloth::triangles)).
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a non-finite field, a negative
    /// coefficient or an index count that is not a multiple of 3;
    /// [`SimError::IndexOutOfRange`] for an index past the particles.
    pub fn new(
        indices: &[u32],
        particles: usize,
        field: WindField,
        options: &WindOptions,
    ) -> Result<Self, SimError> {
        field.validate()?;
        for (name, value) in
            [("air_density", options.air_density), ("drag", options.drag), ("lift", options.lift)]
        {
            crate::validate::non_negative(name, value.into())?;
        }
        if !indices.len().is_multiple_of(3) {
            return Err(ParameterError::Count {
                name: "indices",
                expected: "a multiple of 3",
                value: indices.len(),
            }
            .into());
        }
        if let Some(k) = indices.iter().position(|&i| i as usize >= particles) {
            return Err(SimError::IndexOutOfRange {
                field: format!("indices[{k}]"),
                index: indices[k] as usize,
                count: particles,
                what: "particles",
            });
        }
        let triangles = indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        Ok(Self { field, options: *options, triangles })
    }

    /// The wind field.
    #[must_use]
    pub fn field(&self) -> &WindField {
        &self.field
    }

    /// Replace the wind field.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a non-finite field; unchanged then.
    pub fn set_field(&mut self, field: WindField) -> Result<(), SimError> {
        field.validate()?;
        self.field = field;
        Ok(())
    }

    /// The force on one triangle with corners `x` moving at `v` in wind `air` (N).
    #[must_use]
    pub fn triangle_force(&self, x: [Vec3; 3], v: [Vec3; 3], air: Vec3) -> Vec3 {
        let cross = (x[1] - x[0]).cross(x[2] - x[0]);
        let double_area = cross.length();
        let rel = (v[0] + v[1] + v[2]) / 3.0 - air;
        let speed2 = rel.length_squared();
        if !(double_area > 0.0 && speed2 > 0.0 && double_area.is_finite() && speed2.is_finite()) {
            return Vec3::ZERO;
        }
        let mut n = cross / double_area;
        let u = rel / speed2.sqrt();
        let mut cos = n.dot(u);
        if cos < 0.0 {
            n = -n;
            cos = -cos;
        }
        let o = &self.options;
        let q = 0.5 * o.air_density * 0.5 * double_area * speed2 * cos;
        -(n * (q * o.drag) + (n - u * cos) * (q * o.lift))
    }
}

impl ForceField for Wind {
    fn accumulate(&mut self, state: &ForceState<'_>, forces: &mut [Vec3]) {
        let air = self.field.velocity(state.time);
        let (x, v) = (state.positions, state.velocities);
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| i as usize);
            let (Some(&xa), Some(&xb), Some(&xc)) = (x.get(a), x.get(b), x.get(c)) else {
                continue;
            };
            let (Some(&va), Some(&vb), Some(&vc)) = (v.get(a), v.get(b), v.get(c)) else {
                continue;
            };
            let f = self.triangle_force([xa, xb, xc], [va, vb, vc], air) / 3.0;
            for i in [a, b, c] {
                if let Some(fi) = forces.get_mut(i) {
                    *fi += f;
                }
            }
        }
    }
}
