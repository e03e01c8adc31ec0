//! Surfaces of revolution ("lathe"): a profile `r = f(x)` (a closure, a
//! polynomial, a polyline or any 2-D curve of the curve core) swept about an
//! axis, with its mass properties ([`Lathe::solid`], [`Lathe::shell`]) and a
//! collision proxy ([`FrustumStack`]).
//!
//! ## Frame conventions
//!
//! The axis passes through `origin` along the unit vector `A`. The reference
//! direction `E1` (perpendicular to `A`) marks angle 0, and `E2 = A × E1`
//! completes a right-handed frame `(A, E1, E2)`; angles grow from `E1`
//! towards `E2`, counter-clockwise seen from the tip of `A`. A profile point
//! `(x, r)` — `x` along the axis, `r ≥ 0` the distance from it — sweeps the
//! circle
//!
//! ```text
//! S(θ, s) = origin + x(s)·A + r(s)·(cos θ·E1 + sin θ·E2)
//! ```
//!
//! Lengths are in the caller's units (metres in the physics docs), angles in
//! radians.
//!
//! ## Parameterisation and orientation
//!
//! `u = θ` runs around the axis over the sweep `[θ0, θ1]`, `v = s` along the
//! profile, the same convention as [`revolve`](crate::surface::revolve). Then
//! `S_u × S_v = r·(x'·R − r'·A)` with `R = cos θ·E1 + sin θ·E2`, which points
//! **outward** when the region between the profile and the axis lies on the
//! right of the profile's direction of travel in the `(x, r)` half-plane (an
//! open profile running towards `+x`, a closed one clockwise). The
//! constructor checks the sign of `∫ r² dx` along the profile and reverses
//! polylines and curves that run the other way ([`Lathe::is_reversed`]), so
//! normals always point out of the solid. Where `r = 0` (the profile touches
//! the axis: sphere poles, cone apex) [`Surface::normal`] returns the exact
//! limit `x'·R − r'·A` normalised, e.g. `∓A` at the poles of a sphere.
//!
//! What `s` means per profile kind:
//!
//! | profile | `s` | domain |
//! |---|---|---|
//! | [`Profile::Function`], [`Profile::Polynomial`] | the axial coordinate `x` | `[a, b]` |
//! | [`Profile::Polyline`] | segment index + fraction (`s = 2.5`: half-way along segment 2) | `[0, n − 1]` |
//! | [`Profile::Curve`] | the curve parameter | the curve's domain |
//!
//! ## Example: a vase (Chapter 21, "Modeling Techniques")
//!
//! ```
//! use armature::collide::{Ray, RayCast};
//! use armature::surface::lathe::{Caps, FrustumStack, Lathe, LatheOptions, Profile};
//! use armature::surface::Surface;
//! use glam::DVec3;
//!
//! // r(x) = 0.30 + 0.50x − 0.90x² + 0.45x³ on [0, 1.5] m, standing on +y, with a base.
//! let profile = Profile::polynomial([0.30, 0.50, -0.90, 0.45], 0.0, 1.5);
//! let options = LatheOptions::DEFAULT
//!     .with_axis(DVec3::ZERO, DVec3::Y)
//!     .with_caps(Caps { start: true, end: false });
//! let vase = Lathe::new(profile, options)?;
//!
//! // A point on the rim and its outward normal.
//! let p = vase.point(0.0, 1.5);
//! assert!((p.y - 1.5).abs() < 1e-15);
//! assert!(vase.normal(0.0, 1.5).x > 0.0);
//!
//! // Ceramic, 2400 kg/m³, solid, to a relative tolerance of 1e-12.
//! let m = vase.solid(2400.0, 1e-12)?;
//! assert!(m.mass > 0.0 && m.center_of_mass.y > 0.0 && m.center_of_mass.y < 1.5);
//!
//! // A collision proxy within 1e-4 m of the surface, and a ray down the throat.
//! let stack = FrustumStack::with_tolerance(&vase, 1e-4)?;
//! assert!(stack.max_deviation() <= 1e-4);
//! let down = Ray::new(DVec3::new(0.0, 3.0, 0.0), -DVec3::Y);
//! let hit = stack.cast_ray(down, 10.0).expect("hits the base");
//! assert!((hit.point.y - 0.0).abs() < 1e-12); // the base cap at y = 0
//! # Ok::<(), armature::SurfaceError>(())
//! ```

mod cap;
mod collide;
mod desc;
mod mesh;
mod physics;
mod profile;
#[cfg(test)]
mod tests;

pub use cap::{Caps, LatheCap};
pub use collide::{BoundKind, FrustumStack, LathePart, MAX_FRUSTA};
pub use desc::{AxisDescription, LatheDescription, ProfileDescription};
pub use physics::{LatheMassProperties, MIN_RELATIVE_TOLERANCE};
pub use profile::{PolynomialProfile, Profile, ProfileFn, VALIDATION_INTERVALS};

use super::{degenerate_normal, Closure, Partials, SecondPartials, Surface, SurfaceDomain};
use crate::error::ParameterError;
use crate::error::SurfaceError;
use crate::limits::Limits;
use crate::validate;
use glam::{DVec2, DVec3};
use std::f64::consts::TAU;

/// Axis, reference direction, sweep and caps of a [`Lathe`].
///
/// Defaults ([`LatheOptions::DEFAULT`]): the axis through the origin along
/// `+y`, reference chosen automatically (see [`LatheOptions::reference`]),
/// a full turn, no caps.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct LatheOptions {
    /// A point on the axis, where the profile's `x = 0` lies.
    pub origin: DVec3,
    /// The axis direction (any length; normalised).
    pub axis: DVec3,
    /// The direction of angle 0 (projected perpendicular to the axis). `None`:
    /// the world axis `X`, `Y` or `Z` least aligned with the axis (ties to the
    /// first), projected — `X` for a `y` or `z` axis.
    pub reference: Option<DVec3>,
    /// The sweep `(θ0, θ1)` in radians, `θ0 < θ1 ≤ θ0 + 2π`.
    pub sweep: (f64, f64),
    /// End caps.
    pub caps: Caps,
}

impl Default for LatheOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl LatheOptions {
    /// Axis `+y` through the origin, automatic reference, full turn, no caps.
    pub const DEFAULT: Self = Self {
        origin: DVec3::ZERO,
        axis: DVec3::Y,
        reference: None,
        sweep: (0.0, TAU),
        caps: Caps::NONE,
    };

    /// The axis through `origin` along `axis`.
    #[must_use]
    pub const fn with_axis(mut self, origin: DVec3, axis: DVec3) -> Self {
        self.origin = origin;
        self.axis = axis;
        self
    }

    /// The direction of angle 0.
    #[must_use]
    pub const fn with_reference(mut self, reference: DVec3) -> Self {
        self.reference = Some(reference);
        self
    }

    /// A partial (or full) sweep from `start` to `end` radians.
    #[must_use]
    pub const fn with_sweep_radians(mut self, start: f64, end: f64) -> Self {
        self.sweep = (start, end);
        self
    }

    /// End caps.
    #[must_use]
    pub const fn with_caps(mut self, caps: Caps) -> Self {
        self.caps = caps;
        self
    }
}

/// The orthonormal frame of the axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub origin: DVec3,
    pub axis: DVec3,
    pub e1: DVec3,
    pub e2: DVec3,
}

impl Frame {
    #[inline]
    pub(crate) fn radial(&self, theta: f64) -> DVec3 {
        let (s, c) = theta.sin_cos();
        self.e1 * c + self.e2 * s
    }

    #[inline]
    pub(crate) fn tangential(&self, theta: f64) -> DVec3 {
        let (s, c) = theta.sin_cos();
        self.e2 * c - self.e1 * s
    }

    /// World point to local `(x, y, z)` = components along `(A, E1, E2)`.
    #[inline]
    pub(crate) fn local_point(&self, p: DVec3) -> DVec3 {
        self.local_vec(p - self.origin)
    }

    #[inline]
    pub(crate) fn local_vec(&self, d: DVec3) -> DVec3 {
        DVec3::new(d.dot(self.axis), d.dot(self.e1), d.dot(self.e2))
    }

    /// World point of axial `x`, radius `r`, angle `theta`.
    #[inline]
    pub(crate) fn point(&self, x: f64, r: f64, theta: f64) -> DVec3 {
        self.origin + self.axis * x + self.radial(theta) * r
    }
}

/// The sweep interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sweep {
    pub start: f64,
    pub end: f64,
    pub full: bool,
}

impl Sweep {
    /// Whether angle `theta` (any branch) lies in the sweep.
    #[inline]
    pub(crate) fn contains(&self, theta: f64) -> bool {
        if self.full {
            return true;
        }
        let d = (theta - self.start).rem_euclid(TAU);
        d <= self.end - self.start + 1e-12 || d >= TAU - 1e-12
    }

    /// The angle of the sweep nearest to `theta` (itself when inside),
    /// expressed in `[start, end]`.
    #[inline]
    pub(crate) fn nearest(&self, theta: f64) -> f64 {
        let d = (theta - self.start).rem_euclid(TAU);
        let span = self.end - self.start;
        if self.full || d <= span {
            self.start + d.min(span)
        } else if d - span <= TAU - d {
            self.end
        } else {
            self.start
        }
    }
}

/// A profile point with its first derivatives in the parameter `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Meridian {
    /// Axial coordinate.
    pub x: f64,
    /// Radius (clamped to `≥ 0`).
    pub r: f64,
    /// `dx/ds` (finite).
    pub dx: f64,
    /// `dr/ds` (finite).
    pub dr: f64,
}

impl Meridian {
    #[inline]
    pub(crate) fn pos(&self) -> DVec2 {
        DVec2::new(self.x, self.r)
    }
}

/// A validated surface of revolution. See the [module docs](self) for the
/// frame, the parameterisation and the orientation.
#[derive(Debug, Clone)]
pub struct Lathe {
    profile: Profile,
    frame: Frame,
    sweep: Sweep,
    caps: Caps,
    /// Parameter domain of `s`.
    param: (f64, f64),
    /// Size of the meridian section (for tolerances).
    scale: f64,
    reversed: bool,
}

fn make_frame(o: &LatheOptions) -> Result<Frame, SurfaceError> {
    validate::finite_vec("axis origin", o.origin)?;
    let axis = o.axis.try_normalize().filter(|_| o.axis.is_finite()).ok_or_else(|| {
        SurfaceError::Parameter(ParameterError::Vector {
            name: "axis direction",
            expected: "finite and non-zero",
            value: o.axis.to_array().to_vec(),
        })
    })?;
    let reference = match o.reference {
        Some(r) => r,
        None => {
            let c = axis.abs();
            if c.x <= c.y && c.x <= c.z {
                DVec3::X
            } else if c.y <= c.z {
                DVec3::Y
            } else {
                DVec3::Z
            }
        }
    };
    let perp = reference - axis * axis.dot(reference);
    let l = perp.length();
    if !(reference.is_finite() && l > 1e-9 * reference.length() && l > 0.0) {
        return Err(SurfaceError::Parameter(ParameterError::Vector {
            name: "reference",
            expected: "finite, non-zero and not parallel to the axis",
            value: reference.to_array().to_vec(),
        }));
    }
    let e1 = perp / l;
    Ok(Frame { origin: o.origin, axis, e1, e2: axis.cross(e1) })
}

fn make_sweep((start, end): (f64, f64)) -> Result<Sweep, SurfaceError> {
    for v in [start, end] {
        if !v.is_finite() {
            return validate::scalar("sweep", "finite angles in radians", v);
        }
    }
    if !(start < end) {
        return Err(SurfaceError::InvertedDomain { name: "sweep", start, end });
    }
    let span = end - start;
    if span > TAU * (1.0 + 1e-12) {
        return validate::scalar("sweep angle", "at most 2π", span);
    }
    let full = span >= TAU * (1.0 - 1e-12);
    Ok(Sweep { start, end: if full { start + TAU } else { end }, full })
}

/// The sampling grid `a + (b − a)·i/N`, `i = 0..=N`, with both ends exact.
pub(crate) fn grid(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| if i == n { b } else { a + (b - a) * (i as f64 / n as f64) })
}

/// Check samples `(x, r)` in order: first every value finite, then none negative
/// beyond rounding. Returns the largest `|x|, r` seen.
fn check_samples(samples: &[(f64, f64)]) -> Result<f64, SurfaceError> {
    if let Some(&(x, value)) = samples.iter().find(|(x, r)| !(x.is_finite() && r.is_finite())) {
        return Err(SurfaceError::ProfileNotFinite { x, value });
    }
    let scale = samples.iter().fold(0.0f64, |m, &(x, r)| m.max(x.abs()).max(r.abs()));
    let tol = 1e-12 * scale;
    if let Some(&(x, value)) = samples.iter().find(|(_, r)| *r < -tol) {
        return Err(SurfaceError::ProfileNegative { x, value });
    }
    Ok(scale)
}

fn check_interval(a: f64, b: f64) -> Result<(), SurfaceError> {
    for v in [a, b] {
        if !v.is_finite() {
            return validate::scalar("profile interval", "finite", v);
        }
    }
    if !(a < b) {
        return Err(SurfaceError::InvertedDomain { name: "profile interval", start: a, end: b });
    }
    if !(b - a).is_finite() {
        // The validation grid `a + (b − a)·i/N` would be NaN at i = 0.
        return validate::scalar("profile interval", "of finite width b − a", b - a);
    }
    Ok(())
}

/// `∮ r² dx` over a sampled polygon (trapezoidal in `r²`): the sign of the orientation.
fn orientation(samples: &[(f64, f64)]) -> f64 {
    samples.windows(2).map(|w| 0.5 * (w[0].1 * w[0].1 + w[1].1 * w[1].1) * (w[1].0 - w[0].0)).sum()
}

impl Lathe {
    /// Validate `profile` and `options` and build the surface.
    ///
    /// The profile is sampled at [`VALIDATION_INTERVALS`]` + 1` evenly spaced
    /// points (curves: parameters, plus every knot) including both ends; the
    /// first non-finite value, then the first radius below `−1e-12 × size`,
    /// is reported with its `x`. Radii within that rounding band evaluate as 0.
    /// Sampling cannot see a closure misbehaving strictly between samples;
    /// evaluation there maps a non-finite radius to 0 rather than NaN.
    ///
    /// # Errors
    /// - [`SurfaceError::Parameter`]: non-finite origin, zero or non-finite
    ///   axis, reference parallel to the axis;
    /// - [`SurfaceError::InvertedDomain`]: `a ≥ b`, or a sweep with `θ0 ≥ θ1`;
    /// - [`SurfaceError::Parameter`]: non-finite interval ends, angles
    ///   or polynomial coefficients, a sweep wider than 2π;
    /// - [`SurfaceError::ProfileNotFinite`] `{ x, value }`: the profile returned
    ///   NaN or ±∞ at `x` (a polyline point with a non-finite coordinate);
    /// - [`SurfaceError::ProfileNegative`] `{ x, value }`: a negative radius;
    /// - [`SurfaceError::TooFewPoints`]: a polyline with fewer than 2 points (or
    ///   fewer than 2 distinct ones), a polynomial without coefficients;
    /// - [`SurfaceError::Limit`]: a polyline of more points than
    ///   [`Limits::max_curve_points`], a polynomial of degree (coefficients
    ///   − 1) above [`Limits::max_degree`].
    pub fn new(profile: Profile, options: LatheOptions) -> Result<Self, SurfaceError> {
        let frame = make_frame(&options)?;
        let sweep = make_sweep(options.sweep)?;
        let mut reversed = false;
        let (profile, param, scale) = match profile {
            Profile::Function { f, df, a, b } => {
                check_interval(a, b)?;
                let s: Vec<(f64, f64)> =
                    grid(a, b, VALIDATION_INTERVALS).map(|x| (x, f(x))).collect();
                let scale = check_samples(&s)?.max(b - a);
                (Profile::Function { f, df, a, b }, (a, b), scale)
            }
            Profile::Polynomial(p) => {
                // The Taylor expansions of the collision proxy cost
                // `O(degree²)` per slice: a polynomial's degree is bounded
                // like a curve's.
                let degree = p.coefficients.len().saturating_sub(1);
                Limits::current()
                    .check_degree("polynomial profile degree (coefficients − 1)", degree)?;
                if p.coefficients.is_empty() {
                    return Err(SurfaceError::TooFewPoints {
                        what: "a polynomial profile's coefficients",
                        min: 1,
                        got: 0,
                    });
                }
                if let Some(&c) = p.coefficients.iter().find(|c| !c.is_finite()) {
                    return validate::scalar("polynomial coefficient", "finite", c);
                }
                check_interval(p.a, p.b)?;
                let s: Vec<(f64, f64)> =
                    grid(p.a, p.b, VALIDATION_INTERVALS).map(|x| (x, p.value(x))).collect();
                let scale = check_samples(&s)?.max(p.b - p.a);
                let param = (p.a, p.b);
                (Profile::Polynomial(p), param, scale)
            }
            Profile::Polyline(mut pts) => {
                Limits::current().check_curve_points("polyline profile points", pts.len())?;
                if pts.len() < 2 {
                    return Err(SurfaceError::TooFewPoints {
                        what: "a polyline profile's points",
                        min: 2,
                        got: pts.len(),
                    });
                }
                // A non-finite x is reported as the value when r is finite.
                if let Some(p) = pts.iter().find(|p| !p.is_finite()) {
                    let value = if p.y.is_finite() { p.x } else { p.y };
                    return Err(SurfaceError::ProfileNotFinite { x: p.x, value });
                }
                let s: Vec<(f64, f64)> = pts.iter().map(|p| (p.x, p.y)).collect();
                let scale = check_samples(&s)?;
                if pts.iter().all(|p| *p == pts[0]) {
                    return Err(SurfaceError::TooFewPoints {
                        what: "a polyline profile's distinct points",
                        min: 2,
                        got: 1,
                    });
                }
                let orient: f64 = pts
                    .windows(2)
                    .map(|w| {
                        (w[0].y * w[0].y + w[0].y * w[1].y + w[1].y * w[1].y) * (w[1].x - w[0].x)
                    })
                    .sum();
                if orient < 0.0 {
                    pts.reverse();
                    reversed = true;
                }
                let n = pts.len();
                (Profile::Polyline(pts), (0.0, (n - 1) as f64), scale)
            }
            Profile::Curve(c) => {
                let (a, b) = c.domain();
                let mut params: Vec<f64> = grid(a, b, VALIDATION_INTERVALS).collect();
                params.extend(c.knot_vector().distinct().map(|k| k.0));
                params.retain(|&t| t >= a && t <= b);
                params.sort_by(f64::total_cmp);
                params.dedup();
                let s: Vec<(f64, f64)> = params
                    .iter()
                    .map(|&t| {
                        let p = c.point(t);
                        (p.x, p.y)
                    })
                    .collect();
                let scale = check_samples(&s)?.max(c.scale());
                let c = if orientation(&s) < 0.0 {
                    reversed = true;
                    c.reversed()
                } else {
                    c
                };
                (Profile::Curve(c), (a, b), scale)
            }
        };
        Ok(Self { profile, frame, sweep, caps: options.caps, param, scale, reversed })
    }

    /// The profile as stored (reversed when [`Lathe::is_reversed`]).
    #[must_use]
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Whether the constructor reversed a polyline or curve profile so that
    /// normals point outward (see the [module docs](self)).
    #[must_use]
    pub fn is_reversed(&self) -> bool {
        self.reversed
    }

    /// A point on the axis (where the profile's `x = 0` lies).
    #[must_use]
    pub fn origin(&self) -> DVec3 {
        self.frame.origin
    }

    /// The unit axis direction `A`.
    #[must_use]
    pub fn axis(&self) -> DVec3 {
        self.frame.axis
    }

    /// The unit direction of angle 0, `E1`.
    #[must_use]
    pub fn reference(&self) -> DVec3 {
        self.frame.e1
    }

    /// `E2 = A × E1`, the direction of angle π/2.
    #[must_use]
    pub fn binormal(&self) -> DVec3 {
        self.frame.e2
    }

    /// The sweep `(θ0, θ1)` in radians (`θ1 = θ0 + 2π` exactly for a full turn).
    #[must_use]
    pub fn sweep(&self) -> (f64, f64) {
        (self.sweep.start, self.sweep.end)
    }

    /// Whether the sweep is a full turn.
    #[must_use]
    pub fn is_full_sweep(&self) -> bool {
        self.sweep.full
    }

    /// The caps.
    #[must_use]
    pub fn caps(&self) -> Caps {
        self.caps
    }

    /// The profile parameter domain `(s0, s1)` (see the table in the [module docs](self)).
    #[must_use]
    pub fn profile_domain(&self) -> (f64, f64) {
        self.param
    }

    /// A size of the meridian section (largest `|x|`, `r` or interval length
    /// seen while validating), the scale of the crate's relative tolerances.
    #[must_use]
    pub fn size(&self) -> f64 {
        self.scale
    }

    /// The profile point `(x, r)` at parameter `s` (clamped to the domain).
    #[must_use]
    pub fn profile_point(&self, s: f64) -> DVec2 {
        self.meridian(s).pos()
    }

    /// World point to cylindrical coordinates `(x, ρ, θ)`: axial coordinate,
    /// distance from the axis, angle in `(−π, π]` (0 on the axis).
    #[must_use]
    pub fn to_cylindrical(&self, p: DVec3) -> DVec3 {
        let l = self.frame.local_point(p);
        DVec3::new(l.x, l.y.hypot(l.z), l.z.atan2(l.y))
    }

    /// Cylindrical `(x, ρ, θ)` to a world point.
    #[must_use]
    pub fn from_cylindrical(&self, c: DVec3) -> DVec3 {
        self.frame.point(c.x, c.y, c.z)
    }

    pub(crate) fn frame(&self) -> Frame {
        self.frame
    }

    pub(crate) fn sweep_data(&self) -> Sweep {
        self.sweep
    }

    /// Clamp a profile parameter (NaN → start).
    #[inline]
    fn clamp_s(&self, s: f64) -> f64 {
        if s.is_nan() {
            self.param.0
        } else {
            s.clamp(self.param.0, self.param.1)
        }
    }

    /// The raw slope `dr/ds` of a function profile: `df` when given (may be
    /// infinite), NaN meaning "use the finite difference".
    fn raw_slope(&self, s: f64) -> Option<f64> {
        match &self.profile {
            Profile::Function { df: Some(df), .. } => {
                let d = df(s);
                (!d.is_nan()).then_some(d)
            }
            _ => None,
        }
    }

    /// The profile point and finite first derivatives at `s` (clamped).
    pub(crate) fn meridian(&self, s: f64) -> Meridian {
        let s = self.clamp_s(s);
        match &self.profile {
            Profile::Function { f, a, b, .. } => {
                let r = sanitize(f(s));
                let dr = match self.raw_slope(s) {
                    Some(d) if d.is_finite() => d,
                    _ => finite_difference(f.as_ref(), s, *a, *b),
                };
                Meridian { x: s, r, dx: 1.0, dr }
            }
            Profile::Polynomial(p) => {
                let (r, dr, _) = p.value_d2(s);
                Meridian { x: s, r: r.max(0.0), dx: 1.0, dr }
            }
            Profile::Polyline(pts) => {
                let (i, t) = polyline_segment(pts.len(), s);
                let (p0, p1) = (pts[i], pts[i + 1]);
                let d = p1 - p0;
                let p = p0 + d * t;
                Meridian { x: p.x, r: p.y.max(0.0), dx: d.x, dr: d.y }
            }
            Profile::Curve(c) => {
                let (p, d) = c.point_and_derivative(s);
                Meridian { x: p.x, r: p.y.max(0.0), dx: d.x, dr: d.y }
            }
        }
    }

    /// The unit tangent of the profile at `s` in the `(x, r)` plane, honouring
    /// an infinite `df` exactly; `None` where the tangent vanishes.
    fn unit_tangent(&self, s: f64) -> Option<DVec2> {
        let s = self.clamp_s(s);
        if let Some(d) = self.raw_slope(s) {
            if d.is_infinite() {
                return Some(DVec2::new(0.0, d.signum()));
            }
        }
        let m = self.meridian(s);
        DVec2::new(m.dx, m.dr).try_normalize()
    }

    /// Second derivatives `(x'', r'')`, where cheap.
    fn meridian_d2(&self, s: f64) -> Option<DVec2> {
        let s = self.clamp_s(s);
        match &self.profile {
            Profile::Function { .. } => None,
            Profile::Polynomial(p) => Some(DVec2::new(0.0, p.value_d2(s).2)),
            Profile::Polyline(_) => Some(DVec2::ZERO),
            Profile::Curve(c) => c.derivatives(s, 2).get(2).copied(),
        }
    }

    /// Breakpoints of the parameter domain where the profile may be
    /// non-smooth: the ends, plus polyline vertices and curve knots.
    pub(crate) fn breaks(&self) -> Vec<f64> {
        let (a, b) = self.param;
        match &self.profile {
            Profile::Polyline(pts) => (0..pts.len()).map(|i| i as f64).collect(),
            Profile::Curve(c) => c.span_breaks(a, b),
            _ => vec![a, b],
        }
    }

    /// Whether the profile is closed (its two ends coincide).
    #[must_use]
    pub fn is_profile_closed(&self) -> bool {
        let (p, q) = (self.profile_point(self.param.0), self.profile_point(self.param.1));
        (p - q).length() <= 1e-12 * self.scale
    }

    /// The profile's first and last points `(x, r)`.
    #[must_use]
    pub fn profile_ends(&self) -> (DVec2, DVec2) {
        (self.profile_point(self.param.0), self.profile_point(self.param.1))
    }
}

/// Non-finite radii (a closure misbehaving between validation samples) and
/// rounding-level negatives evaluate as 0.
#[inline]
fn sanitize(r: f64) -> f64 {
    if r.is_finite() {
        r.max(0.0)
    } else {
        0.0
    }
}

/// Segment index and fraction of a polyline parameter (already clamped).
#[inline]
fn polyline_segment(n: usize, s: f64) -> (usize, f64) {
    let i = (s.floor().max(0.0) as usize).min(n - 2);
    (i, s - i as f64)
}

/// Five-point finite difference of `f` at `x`, staying inside `[a, b]`.
fn finite_difference(f: &(dyn Fn(f64) -> f64 + Send + Sync), x: f64, a: f64, b: f64) -> f64 {
    let h = 1e-3 * (b - a);
    let g = |k: f64| sanitize(f(x + k * h));
    let d = if x - 2.0 * h >= a && x + 2.0 * h <= b {
        (g(-2.0) - 8.0 * g(-1.0) + 8.0 * g(1.0) - g(2.0)) / (12.0 * h)
    } else if x - 2.0 * h < a {
        (-25.0 * g(0.0) + 48.0 * g(1.0) - 36.0 * g(2.0) + 16.0 * g(3.0) - 3.0 * g(4.0)) / (12.0 * h)
    } else {
        (25.0 * g(0.0) - 48.0 * g(-1.0) + 36.0 * g(-2.0) - 16.0 * g(-3.0) + 3.0 * g(-4.0))
            / (12.0 * h)
    };
    if d.is_finite() {
        d
    } else {
        0.0
    }
}

/// Roots of a continuous `g` on `grid`: every grid value that is exactly 0
/// and one root per sign change, refined by bisection to full precision.
pub(crate) fn find_roots(g: impl Fn(f64) -> f64, grid: &[f64], out: &mut Vec<f64>) {
    let mut prev: Option<(f64, f64)> = None;
    for &s in grid {
        let v = g(s);
        if !v.is_finite() {
            prev = None;
            continue;
        }
        if v == 0.0 {
            out.push(s);
        } else if let Some((s0, v0)) = prev {
            if v0 != 0.0 && (v0 < 0.0) != (v < 0.0) {
                let (mut lo, mut hi, mut vlo) = (s0, s, v0);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    let vm = g(mid);
                    if vm == 0.0 {
                        lo = mid;
                        hi = mid;
                        break;
                    }
                    if (vm < 0.0) == (vlo < 0.0) {
                        lo = mid;
                        vlo = vm;
                    } else {
                        hi = mid;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
        }
        prev = Some((s, v));
    }
}

impl Surface for Lathe {
    /// `u = θ ∈ [θ0, θ1]`, `v = s` over the profile domain.
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::new((self.sweep.start, self.sweep.end), self.param)
    }

    /// `S = O + x·A + r·R(θ)`, `S_u = r·T(θ)`, `S_v = x'·A + r'·R(θ)`.
    fn partials(&self, u: f64, v: f64) -> Partials {
        let (u, v) = self.domain().clamp(u, v);
        let m = self.meridian(v);
        let (r_dir, t_dir) = (self.frame.radial(u), self.frame.tangential(u));
        Partials {
            point: self.frame.origin + self.frame.axis * m.x + r_dir * m.r,
            du: t_dir * m.r,
            dv: self.frame.axis * m.dx + r_dir * m.dr,
        }
    }

    fn point(&self, u: f64, v: f64) -> DVec3 {
        let (u, v) = self.domain().clamp(u, v);
        let m = self.meridian(v);
        self.frame.point(m.x, m.r, u)
    }

    /// Exact for polynomial, polyline and curve profiles; `None` for closures.
    fn second_partials(&self, u: f64, v: f64) -> Option<SecondPartials> {
        let (u, v) = self.domain().clamp(u, v);
        let d2 = self.meridian_d2(v)?;
        let m = self.meridian(v);
        let (r_dir, t_dir) = (self.frame.radial(u), self.frame.tangential(u));
        Some(SecondPartials {
            duu: -r_dir * m.r,
            duv: t_dir * m.dr,
            dvv: self.frame.axis * d2.x + r_dir * d2.y,
        })
    }

    /// `u` closes for a full sweep, `v` for a closed profile (a torus).
    fn closure(&self) -> Closure {
        Closure { u: self.sweep.full, v: self.is_profile_closed() }
    }

    /// The polyline's corners or the profile curve's interior knots, in v.
    fn parameter_breaks_into(&self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
        u.clear();
        v.clear();
        match &self.profile {
            Profile::Polyline(pts) => v.extend((1..pts.len().saturating_sub(1)).map(|i| i as f64)),
            Profile::Curve(c) => {
                let (a, b) = c.domain();
                v.extend(c.knot_vector().distinct().map(|(k, _)| k).filter(|&k| k > a && k < b));
            }
            _ => {}
        }
    }

    /// `x'·R − r'·A` normalised: the outward normal, exact at `r = 0` too
    /// (sphere poles give `∓A`). Falls back to the trait's limit only where
    /// the profile's tangent vanishes.
    fn normal(&self, u: f64, v: f64) -> DVec3 {
        let (u, v) = self.domain().clamp(u, v);
        match self.unit_tangent(v) {
            Some(t) => self.frame.radial(u) * t.x - self.frame.axis * t.y,
            None => degenerate_normal(self, u, v),
        }
    }
}
