//! [`Track`]: the banked ribbon along a Catmull-Rom centre line.

use super::frame::{double_reflect_d, projected_vertical, weight, wrap, FrameTable};
use super::{Frame, FrameDerivative, FrameOptions, TrackDescription};
use crate::curve::{CatmullRom, Ends, Parameterization};
use crate::error::ParameterError;
use crate::error::SurfaceError;
use crate::limits::Limits;
use crate::surface::{Closure, Partials, Surface, SurfaceDomain};
use glam::{DVec2, DVec3};

/// A banked track: a Catmull-Rom centre line, bank angles interpolated on
/// its parameter, and a ribbon of constant width.
///
/// As a [`Surface`] the track is the ribbon
/// `S(u, v) = C(u) + v·w·B(u)`, `u` the centre line's parameter, `v ∈ [−½, ½]`
/// across (`v = ½` on the left edge, `B` pointing left), `w` the width. Then
/// `S_u × S_v = w |C′| N` on the centre line (`v = 0`): the normal is the
/// frame normal `N`, up for the rider. Off the centre line the exact normal
/// of the ribbon leans by the rate at which the frame twists; use
/// [`Track::frame`] for `N` itself.
///
/// ```
/// use armature::curve::{Ends, Parameterization};
/// use armature::surface::{Surface, Track};
/// use glam::DVec3;
/// // A flat oval, banked 20° into its (left-hand) turns.
/// let points = vec![
///     DVec3::new(0.0, 0.0, 0.0), DVec3::new(50.0, 0.0, 0.0),
///     DVec3::new(70.0, 0.0, -20.0), DVec3::new(50.0, 0.0, -40.0),
///     DVec3::new(0.0, 0.0, -40.0), DVec3::new(-20.0, 0.0, -20.0),
/// ];
/// let bank = [0.0, 0.0, -20.0, 0.0, 0.0, -20.0].map(f64::to_radians).to_vec();
/// let track = Track::new(points, bank, 8.0, Parameterization::Centripetal, Ends::Closed)?;
/// let (u0, u1) = track.domain().u;
/// let f = track.frame(0.5 * (u0 + u1));
/// assert!((f.normal.length() - 1.0).abs() < 1e-12);
/// assert!(f.normal.dot(f.tangent).abs() < 1e-12);
/// // The ribbon's normal on the centre line is the frame normal.
/// assert!((track.normal(1.0, 0.0) - track.frame(1.0).normal).length() < 1e-12);
/// assert!(track.closure().u);
/// # Ok::<(), armature::SurfaceError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub(super) centre: CatmullRom<DVec3>,
    /// The bank angles (radians) as `(angle, 0)` points on the centre line's knots.
    pub(super) bank: CatmullRom<DVec2>,
    pub(super) width: f64,
    pub(super) options: FrameOptions,
    pub(super) table: FrameTable,
}

impl Track {
    /// A track through `points` with one bank angle per point (radians, see
    /// the [module docs](super) for the sign), a ribbon `width` (positive,
    /// in the units of the points), and the default [`FrameOptions`].
    ///
    /// # Errors
    /// [`SurfaceError::TooFewPoints`] (2 points open, 3 closed);
    /// [`SurfaceError::Curve`] for a non-finite point or coincident
    /// consecutive points under centripetal or chordal parameterisation
    /// (`what` = "centre line"); [`SurfaceError::BankAngleNotFinite`] for
    /// a non-finite bank angle; [`SurfaceError::Count`] when the bank angles are not
    /// one per point; [`SurfaceError::Parameter`] for a width that is
    /// not positive and finite; [`SurfaceError::Cusp`] when the centre
    /// line's tangent vanishes or reverses; [`SurfaceError::Limit`] for more
    /// centre-line points than [`Limits::max_curve_points`] or more frame
    /// samples than [`Limits::max_track_frames`] (a small
    /// [`FrameOptions::max_turn_degrees`] on a winding track; estimated
    /// from the centre line's Bezier form before sampling).
    pub fn new(
        points: Vec<DVec3>,
        bank_angles: Vec<f64>,
        width: f64,
        parameterization: Parameterization,
        ends: Ends,
    ) -> Result<Self, SurfaceError> {
        Self::with_options(
            points,
            bank_angles,
            width,
            parameterization,
            ends,
            FrameOptions::DEFAULT,
        )
    }

    /// [`Track::new`] with explicit [`FrameOptions`].
    ///
    /// # Errors
    /// As [`Track::new`], and [`SurfaceError::Parameter`] for options
    /// out of their documented ranges.
    pub fn with_options(
        points: Vec<DVec3>,
        bank_angles: Vec<f64>,
        width: f64,
        parameterization: Parameterization,
        ends: Ends,
        options: FrameOptions,
    ) -> Result<Self, SurfaceError> {
        let closed = ends.is_closed();
        options.validate()?;
        if !(width.is_finite() && width > 0.0) {
            return Err(SurfaceError::Parameter(ParameterError::Scalar {
                name: "width",
                expected: "positive and finite",
                value: width,
            }));
        }
        let min = if closed { 3 } else { 2 };
        if points.len() < min {
            let what = if closed { "a closed track's points" } else { "a track's points" };
            return Err(SurfaceError::TooFewPoints { what, min, got: points.len() });
        }
        Limits::current().check_curve_points("points of the track's centre line", points.len())?;
        if bank_angles.len() != points.len() {
            return Err(SurfaceError::Count {
                what: "bank angles (one per point)",
                expected: points.len(),
                got: bank_angles.len(),
            });
        }
        if let Some((index, &value)) = bank_angles.iter().enumerate().find(|(_, a)| !a.is_finite())
        {
            return Err(SurfaceError::BankAngleNotFinite { index, value });
        }
        let centre = CatmullRom::new(points, parameterization, ends)
            .map_err(|e| SurfaceError::curve("centre line", e))?;
        let bank_points = bank_angles.iter().map(|&a| DVec2::new(a, 0.0)).collect();
        let bank = CatmullRom::with_knots(bank_points, parameterization, ends, centre.knots())
            .map_err(|e| SurfaceError::curve("bank_angles", e))?;
        let table = FrameTable::build(&centre, &options)?;
        Ok(Self { centre, bank, width, options, table })
    }

    /// The centre line.
    #[must_use]
    pub fn centre_line(&self) -> &CatmullRom<DVec3> {
        &self.centre
    }

    /// The ribbon's width.
    #[must_use]
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Whether the track is a closed loop.
    #[must_use]
    pub fn is_closed(&self) -> bool {
        self.centre.is_closed()
    }

    /// [`Ends::Closed`] for a closed loop, [`Ends::Open`] otherwise (as
    /// given to [`Track::new`]).
    #[must_use]
    pub fn ends(&self) -> Ends {
        self.centre.ends()
    }

    /// The frame options it was built with.
    #[must_use]
    pub fn options(&self) -> &FrameOptions {
        &self.options
    }

    /// The bank angles at the control points (radians).
    #[must_use]
    pub fn bank_angles(&self) -> Vec<f64> {
        self.bank.points().iter().map(|p| p.x).collect()
    }

    /// Number of samples in the precomputed frame table.
    #[must_use]
    pub fn frame_samples(&self) -> usize {
        self.table.samples.len()
    }

    /// The parameter clamped to the domain (NaN to its start); a closed
    /// loop's end evaluates as its start, so the seam matches bit for bit.
    pub(super) fn param(&self, u: f64) -> f64 {
        let (a, b) = self.centre.domain();
        let u = if u.is_nan() { a } else { u.clamp(a, b) };
        if self.is_closed() && u >= b {
            a
        } else {
            u
        }
    }

    /// The interpolated bank angle at `u` (radians).
    #[must_use]
    pub fn bank_angle(&self, u: f64) -> f64 {
        self.bank.point(self.param(u)).x
    }

    /// How much the projected vertical is in charge of the frame at `u`: 1
    /// where the bank is measured from the vertical exactly, 0 where the
    /// frame is rotation-minimising, in between in the blend.
    #[must_use]
    pub fn vertical_weight(&self, u: f64) -> f64 {
        let t = self.param(u);
        let d = self.centre.derivative(t);
        let tan = d.try_normalize().unwrap_or(DVec3::X);
        self.weight_at(t, tan).0
    }

    /// The frame at `u` (clamped to the domain).
    #[must_use]
    pub fn frame(&self, u: f64) -> Frame {
        self.frame_derivative(u).0
    }

    /// The frame at `u` and its derivative with respect to `u`.
    #[must_use]
    pub fn frame_derivative(&self, u: f64) -> (Frame, FrameDerivative) {
        let t = self.param(u);
        self.eval(t)
    }

    /// The table parameter for curve parameter `t`, and its interval.
    pub(super) fn table_param(&self, t: f64) -> (f64, usize) {
        let tm = match self.table.period {
            Some(p) if t < self.table.samples[0].t => t + p,
            _ => t,
        };
        (tm, self.table.locate(tm))
    }

    /// The weight of the projected vertical and `dw/ds`.
    pub(super) fn weight_at(&self, t: f64, tan: DVec3) -> (f64, f64) {
        let (_, j) = self.table_param(t);
        let s = &self.table.samples;
        let (a, b) = (s[j], s.get(j + 1).copied().unwrap_or(s[j]));
        let sin_theta = projected_vertical(tan).1;
        if sin_theta >= self.table.s1 {
            return (1.0, 0.0);
        }
        if a.w == 0.0 && b.w == 0.0 {
            return (0.0, 0.0);
        }
        weight(sin_theta, a.lo.max(b.lo).max(self.table.s0), self.table.s1)
    }

    pub(super) fn eval(&self, t: f64) -> (Frame, FrameDerivative) {
        let samples = &self.table.samples;
        let pos = self.centre.point(t);
        let d1 = self.centre.derivative(t);
        let d2 = self.centre.second_derivative(t);
        let (tm, j) = self.table_param(t);
        let sj = samples[j];
        let sk = samples.get(j + 1).copied().unwrap_or(sj);
        let sp = d1.length();
        let (tan, dtan) = if sp > 0.0 && sp.is_finite() {
            let tan = d1 / sp;
            (tan, (d2 - tan * d2.dot(tan)) / sp)
        } else {
            // Cusps are refused at construction; this only guards rounding.
            ((sj.tan + sk.tan).try_normalize().unwrap_or(sj.tan), DVec3::ZERO)
        };
        // The RMF vector carried from sample j, and its derivative.
        let (r, dr) = double_reflect_d(sj.x, sj.tan, sj.r, (pos, tan), (d1, dtan));
        let q = tan.cross(r);
        let dq = dtan.cross(r) + tan.cross(dr);
        // The bridge.
        let span = sk.t - sj.t;
        let (beta, dbeta) = if span > 0.0 {
            let f = ((tm - sj.t) / span).clamp(0.0, 1.0);
            (sj.beta + (sk.beta - sj.beta) * f, (sk.beta - sj.beta) / span)
        } else {
            (sj.beta, 0.0)
        };
        // The projected vertical and its weight.
        let (w, dw_ds) = self.weight_at(t, tan);
        let (psi, dpsi) = if w > 0.0 {
            let (p, s) = projected_vertical(tan);
            let ds = if s > 0.0 { (tan.x * dtan.x + tan.z * dtan.z) / s } else { 0.0 };
            let dp = DVec3::new(
                -(dtan.y * tan.x + tan.y * dtan.x),
                2.0 * s * ds,
                -(dtan.y * tan.z + tan.y * dtan.z),
            );
            let (x, z) = (p.dot(r), p.dot(q));
            let (dx, dz) = (dp.dot(r) + p.dot(dr), dp.dot(q) + p.dot(dq));
            let phi_raw = z.atan2(x);
            let dphi = (x * dz - z * dx) / (x * x + z * z);
            // The branch of the nearer sample that has one.
            let near = if sj.w > 0.0 && (sk.w == 0.0 || tm - sj.t <= sk.t - tm) { sj } else { sk };
            let phi = near.phi + wrap(phi_raw + near.offset - near.phi);
            let dw = dw_ds * ds;
            (w * phi + (1.0 - w) * beta, dw * (phi - beta) + w * dphi + (1.0 - w) * dbeta)
        } else {
            (beta, dbeta)
        };
        let (sin_psi, cos_psi) = psi.sin_cos();
        let up = r * cos_psi + q * sin_psi;
        let tu = tan.cross(up);
        let dup = tu * dpsi + dr * cos_psi + dq * sin_psi;
        let dtu = dtan.cross(up) + tan.cross(dup);
        // The bank.
        let a = self.bank.point(t).x;
        let da = self.bank.derivative(t).x;
        let (sin_a, cos_a) = a.sin_cos();
        let normal = up * cos_a + tu * sin_a;
        let dnormal = (tu * cos_a - up * sin_a) * da + dup * cos_a + dtu * sin_a;
        let binormal = normal.cross(tan);
        let dbinormal = dnormal.cross(tan) + normal.cross(dtan);
        (
            Frame { position: pos, tangent: tan, normal, binormal },
            FrameDerivative { position: d1, tangent: dtan, normal: dnormal, binormal: dbinormal },
        )
    }

    /// A description of this track (bank angles in degrees).
    #[must_use]
    pub fn to_description(&self) -> TrackDescription {
        TrackDescription {
            points: self.centre.points().iter().map(|p| p.to_array()).collect(),
            bank_degrees: self.bank.points().iter().map(|p| p.x.to_degrees()).collect(),
            width: self.width,
            closed: self.is_closed(),
            parameterization: self.centre.parameterization(),
            profile: None,
            profile_closed: false,
            frames: self.options,
        }
    }
}

impl Surface for Track {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::new(self.centre.domain(), (-0.5, 0.5))
    }

    fn partials(&self, u: f64, v: f64) -> Partials {
        let v = if v.is_nan() { -0.5 } else { v.clamp(-0.5, 0.5) };
        let (f, d) = self.frame_derivative(u);
        let lateral = v * self.width;
        Partials {
            point: f.position + f.binormal * lateral,
            du: d.position + d.binormal * lateral,
            dv: f.binormal * self.width,
        }
    }

    fn closure(&self) -> Closure {
        Closure { u: self.is_closed(), v: false }
    }

    /// The centre line's knots (its segments join there with C¹ continuity).
    fn parameter_breaks_into(&self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
        interior(self.centre.knots(), u);
        v.clear();
    }
}

/// The values of `knots` strictly between the first and the last, into `out`
/// (cleared first).
pub(super) fn interior(knots: &[f64], out: &mut Vec<f64>) {
    out.clear();
    if let [_, inner @ .., _] = knots {
        out.extend_from_slice(inner);
    }
}
