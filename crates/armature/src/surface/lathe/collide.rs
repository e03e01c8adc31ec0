//! A collision proxy for a lathe: a stack of conical frusta (the surface of
//! revolution of the profile's chords) with a bound on how far it departs
//! from the true surface, and ray, sphere and point-inside queries.
//!
//! ## The deviation bound
//!
//! Each frustum is the revolution of the chord `P(s0) → P(s1)` of the
//! profile. Revolution preserves distances within a meridian half-plane, so
//! a bound `δ` on the two-sided (Hausdorff) distance between the profile
//! arc and its chord in the `(x, r)` plane bounds the distance between the
//! frustum and the true surface both ways: every point of either lies
//! within `δ` of the other. [`FrustumStack::max_deviation`] is the largest
//! `δ` over the slices; how it is obtained depends on the profile
//! ([`BoundKind`]):
//!
//! - **polyline** — the frusta are the segments: `δ = 0` ([`BoundKind::Exact`]).
//! - **polynomial** — the chord error of `r = f(x)` on a slice of width `h`
//!   is at most `h²/8 · max|f''|` (linear interpolation error), and
//!   `max|f''|` over the slice is bounded by the Taylor expansion of `f''`
//!   about the slice's midpoint, `Σ k(k−1)|d_k|(h/2)^(k−2)`. The vertical
//!   distance bounds the Euclidean one both ways ([`BoundKind::Certified`]).
//! - **curve** — the sub-curve of the slice lies in the convex hull of its
//!   control points (weights are positive), so the largest distance of those
//!   points from the chord bounds the curve's distance from it; the
//!   projection of the sub-curve onto the chord covers the chord, which
//!   gives the other direction ([`BoundKind::Certified`]).
//! - **closure** — nothing can bound an arbitrary closure from samples. The
//!   estimate is the largest chord error at 33 points per slice plus a
//!   quarter of the largest second difference there (twice the
//!   interpolation error between samples if `|f''|` does not exceed what
//!   the samples show) ([`BoundKind::Estimated`]).
//!
//! Certified bounds add `8·ε·size` for the rounding of the frustum ends.
//!
//! ## Queries
//!
//! The queries speak the one vocabulary of [`crate::collide`]: the stack
//! implements [`RayCast`], [`SphereContact`] and [`PointQuery`], and so does
//! the [`Lathe`] for rays ([`RayCast`] on the lathe is the exact ray query,
//! by root finding on the true surface), each in `f64` (`DVec3` queries)
//! and in `f32` (`Vec3` queries, computed in `f64` and rounded). The stack's
//! queries work on the frusta (and the enabled caps), not on the true
//! surface. A hit's outward normal ([`RayHit::outward_normal`]) is that of
//! the frustum (`(x'·R − r'·A)` of the chord) or, for the exact ray, of the
//! surface; [`RayHit::normal`] is it turned towards the ray. The stack is a
//! solid (for [`SphereContact::sphere_contact`])
//! when [`FrustumStack::is_closed`]: a full sweep whose profile is closed or
//! whose ends each lie on the axis or carry a cap; otherwise it is a
//! two-sided thin surface. [`FrustumStack::contains`] always answers for the
//! region between the profile, the axis and the end discs (within the sweep).

use super::{find_roots, grid, Caps, Frame, Lathe, Meridian, Profile, Sweep};
use crate::collide::{
    ClosestPoint, Contact, Feature, PointQuery, Ray, RayCast, RayHit, SphereContact,
};
use crate::curve::{KnotVector, NurbsCurve2};
use crate::error::ParameterError;
use crate::error::SurfaceError;
use crate::surface::Surface;
use glam::{DVec2, DVec3, Vec3};

/// Which part of a lathe a query hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LathePart {
    /// The swept profile.
    Side,
    /// The disc at the profile's first point.
    StartCap,
    /// The disc at the profile's last point.
    EndCap,
}

/// How [`FrustumStack::max_deviation`] was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BoundKind {
    /// The frusta are the surface (polyline profiles): the deviation is 0.
    Exact,
    /// A proven upper bound (polynomial and curve profiles).
    Certified,
    /// An estimate from dense samples (closure profiles); see the module docs.
    Estimated,
}

/// One frustum: the revolution of the chord `p0 → p1` (meridian `(x, r)`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Band {
    p0: DVec2,
    p1: DVec2,
    s0: f64,
    s1: f64,
    dev: f64,
}

/// A hit at `point`, `t` along `dir`, on a surface with outward normal
/// `outward`: the normal turned towards the ray.
fn lathe_hit(
    t: f64,
    point: DVec3,
    outward: DVec3,
    dir: DVec3,
    part: LathePart,
    uv: (f64, f64),
) -> RayHit<DVec3> {
    let front_face = outward.dot(dir) < 0.0;
    RayHit {
        t,
        point,
        normal: if front_face { outward } else { -outward },
        front_face,
        feature: Feature::Lathe { part, uv: DVec2::new(uv.0, uv.1) },
    }
}

/// A cap disc: meridian segment `(x, 0) → (x, r)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CapDisc {
    pub x: f64,
    pub r: f64,
    pub part: LathePart,
}

/// The enabled caps of a profile with ends `p0`, `p1`.
pub(crate) fn cap_discs(caps: Caps, p0: DVec2, p1: DVec2, closed: bool) -> Vec<CapDisc> {
    let mut v = Vec::new();
    if closed {
        return v;
    }
    if caps.start && p0.y > 0.0 {
        v.push(CapDisc { x: p0.x, r: p0.y, part: LathePart::StartCap });
    }
    if caps.end && p1.y > 0.0 {
        v.push(CapDisc { x: p1.x, r: p1.y, part: LathePart::EndCap });
    }
    v
}

/// The first hit of a ray with the cap discs.
pub(crate) fn ray_caps(
    frame: &Frame,
    sweep: &Sweep,
    caps: &[CapDisc],
    origin: DVec3,
    dir: DVec3,
    max_t: f64,
) -> Option<RayHit<DVec3>> {
    let o = frame.local_point(origin);
    let d = frame.local_vec(dir);
    let mut best: Option<RayHit<DVec3>> = None;
    if d.x == 0.0 {
        return None;
    }
    for c in caps {
        let t = (c.x - o.x) / d.x;
        if !(t >= 0.0 && t <= max_t) || best.as_ref().is_some_and(|b| b.t <= t) {
            continue;
        }
        let (y, z) = (o.y + t * d.y, o.z + t * d.z);
        let rho = y.hypot(z);
        let theta = z.atan2(y);
        if rho <= c.r && sweep.contains(theta) {
            let normal = if c.part == LathePart::StartCap { -frame.axis } else { frame.axis };
            best = Some(lathe_hit(
                t,
                origin + dir * t,
                normal,
                dir,
                c.part,
                (sweep.nearest(theta), rho),
            ));
        }
    }
    best
}

/// The closest point of the segment `a → b` to `p`, and its fraction along it.
fn closest_on_segment(a: DVec2, b: DVec2, p: DVec2) -> (DVec2, f64) {
    let e = b - a;
    let l2 = e.length_squared();
    let t = if l2 > 0.0 { ((p - a).dot(e) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (a + e * t, t)
}

/// The largest number of frusta an adaptive build may use.
pub const MAX_FRUSTA: usize = 1 << 16;

/// A stack of conical frusta approximating a [`Lathe`] (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FrustumStack {
    frame: Frame,
    sweep: Sweep,
    bands: Vec<Band>,
    caps: Vec<CapDisc>,
    max_dev: f64,
    kind: BoundKind,
    closed: bool,
    scale: f64,
}

impl FrustumStack {
    /// `slices` frusta evenly spaced in the profile parameter (polylines: one
    /// per segment, `slices` is ignored).
    ///
    /// # Errors
    /// [`SurfaceError::Parameter`] for `slices = 0` or more than [`MAX_FRUSTA`].
    pub fn new(lathe: &Lathe, slices: usize) -> Result<Self, SurfaceError> {
        if slices == 0 || slices > MAX_FRUSTA {
            return Err(ParameterError::Count {
                name: "slices",
                expected: "between 1 and 65536",
                value: slices,
            }
            .into());
        }
        let params: Vec<f64> = match lathe.profile() {
            Profile::Polyline(_) => lathe.breaks(),
            _ => {
                let (a, b) = lathe.profile_domain();
                super::grid(a, b, slices).collect()
            }
        };
        let bands = params.windows(2).map(|w| band(lathe, w[0], w[1])).collect();
        Ok(Self::assemble(lathe, bands))
    }

    /// The fewest bisections of the profile's natural pieces (8 even slices for
    /// closures and polynomials, the knot spans of a curve, a polyline's
    /// segments) whose deviation bound is at most `tolerance` (length units).
    ///
    /// # Errors
    /// [`SurfaceError::Parameter`] for a non-positive tolerance, or one
    /// that needs more than [`MAX_FRUSTA`] frusta (or slices narrower than
    /// `2⁻⁴⁸` of the domain: a closure profile with an unbounded slope).
    pub fn with_tolerance(lathe: &Lathe, tolerance: f64) -> Result<Self, SurfaceError> {
        crate::validate::positive("tolerance", tolerance)?;
        let starts: Vec<f64> = match lathe.profile() {
            Profile::Function { .. } | Profile::Polynomial(_) => {
                let (a, b) = lathe.profile_domain();
                super::grid(a, b, 8).collect()
            }
            _ => lathe.breaks(),
        };
        let unreachable = SurfaceError::Parameter(ParameterError::Scalar {
            name: "tolerance",
            expected: "reachable with at most 65536 frusta",
            value: tolerance,
        });
        let mut bands = Vec::new();
        for w in starts.windows(2) {
            // Depth-first, left to right: the output stays in profile order.
            let mut todo = vec![(w[0], w[1], 0u32)];
            while let Some((s0, s1, depth)) = todo.pop() {
                let b = band(lathe, s0, s1);
                if b.dev <= tolerance {
                    bands.push(b);
                    if bands.len() > MAX_FRUSTA {
                        return Err(unreachable);
                    }
                    continue;
                }
                let mid = 0.5 * (s0 + s1);
                if depth >= 48 || !(mid > s0 && mid < s1) {
                    return Err(unreachable);
                }
                todo.push((mid, s1, depth + 1));
                todo.push((s0, mid, depth + 1));
            }
        }
        Ok(Self::assemble(lathe, bands))
    }

    fn assemble(lathe: &Lathe, bands: Vec<Band>) -> Self {
        let kind = match lathe.profile() {
            Profile::Polyline(_) => BoundKind::Exact,
            Profile::Function { .. } => BoundKind::Estimated,
            _ => BoundKind::Certified,
        };
        let max_dev = bands.iter().map(|b| b.dev).fold(0.0, f64::max);
        let (p0, p1) = lathe.profile_ends();
        let pclosed = lathe.is_profile_closed();
        let caps = cap_discs(lathe.caps(), p0, p1, pclosed);
        let tiny = 1e-12 * lathe.size();
        let end_closed = |p: DVec2, cap: bool| p.y <= tiny || cap;
        let closed = lathe.is_full_sweep()
            && (pclosed
                || (end_closed(p0, lathe.caps().start) && end_closed(p1, lathe.caps().end)));
        Self {
            frame: lathe.frame(),
            sweep: lathe.sweep_data(),
            bands,
            caps,
            max_dev,
            kind,
            closed,
            scale: lathe.size(),
        }
    }

    /// The number of frusta.
    #[must_use]
    pub fn len(&self) -> usize {
        self.bands.len()
    }

    /// Whether the stack has no frusta (never, for a validated lathe).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.bands.is_empty()
    }

    /// The largest distance between the frusta and the true surface, in
    /// length units (see [`FrustumStack::bound_kind`] for how sure it is).
    #[must_use]
    pub fn max_deviation(&self) -> f64 {
        self.max_dev
    }

    /// How [`FrustumStack::max_deviation`] was obtained.
    #[must_use]
    pub fn bound_kind(&self) -> BoundKind {
        self.kind
    }

    /// Whether the stack bounds a solid (see the module docs).
    #[must_use]
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The lathe's axis frame and sweep, which place the chords' `(x, r)`
    /// in space (for the rigid-body contacts of a lathe limb).
    pub(crate) fn placement(&self) -> (super::Frame, super::Sweep) {
        (self.frame, self.sweep)
    }

    /// The meridian chords `(x, r) → (x, r)` of the frusta, in profile order.
    pub fn chords(&self) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
        self.bands.iter().map(|b| (b.p0, b.p1))
    }

    /// The first hit of the ray `origin + t·dir`, `0 ≤ t ≤ max_t`, with the
    /// frusta and the enabled caps ([`RayCast::cast_ray`]).
    fn first_hit(&self, origin: DVec3, dir: DVec3, max_t: f64) -> Option<RayHit<DVec3>> {
        if !(origin.is_finite() && dir.is_finite() && max_t >= 0.0) || dir == DVec3::ZERO {
            return None;
        }
        let o = self.frame.local_point(origin);
        let d = self.frame.local_vec(dir);
        let (q, v) = (DVec2::new(o.y, o.z), DVec2::new(d.y, d.z));
        let (qq, qv, vv) = (q.dot(q), q.dot(v), v.dot(v));
        let mut best: Option<RayHit<DVec3>> = None;
        for band in &self.bands {
            let e = band.p1 - band.p0;
            let len2 = e.length_squared();
            if len2 == 0.0 {
                continue;
            }
            let mut try_t = |t: f64| {
                if !(t >= 0.0 && t <= max_t) || best.as_ref().is_some_and(|b| b.t <= t) {
                    return;
                }
                let x = o.x + t * d.x;
                let yz = q + v * t;
                let rho = yz.length();
                let m = DVec2::new(x, rho);
                let f = (m - band.p0).dot(e) / len2;
                let slack = 1e-12;
                if !(f >= -slack && f <= 1.0 + slack) {
                    return;
                }
                // Reject the mirror cone (negative radius on the chord's line).
                let on_line = band.p0 + e * f;
                if (on_line - m).length() > 1e-9 * (self.scale + e.length()) {
                    return;
                }
                let theta = yz.y.atan2(yz.x);
                if !self.sweep.contains(theta) {
                    return;
                }
                let r_dir = if rho > 0.0 {
                    self.frame.e1 * (yz.x / rho) + self.frame.e2 * (yz.y / rho)
                } else {
                    self.frame.e1
                };
                let n = (r_dir * e.x - self.frame.axis * e.y) / len2.sqrt();
                best = Some(lathe_hit(
                    t,
                    origin + dir * t,
                    n,
                    dir,
                    LathePart::Side,
                    (self.sweep.nearest(theta), band.s0 + (band.s1 - band.s0) * f.clamp(0.0, 1.0)),
                ));
            };
            if e.x.abs() <= 1e-12 * e.length() {
                // An annulus in the plane x = x0.
                if d.x != 0.0 {
                    try_t((band.p0.x - o.x) / d.x);
                }
                continue;
            }
            // e_x·ρ(t) = A + B·t, squared: a t² + 2b t + c = 0.
            let a_lin = e.x * band.p0.y + e.y * (o.x - band.p0.x);
            let b_lin = e.y * d.x;
            let ex2 = e.x * e.x;
            let a = ex2 * vv - b_lin * b_lin;
            let b = ex2 * qv - a_lin * b_lin;
            let c = ex2 * qq - a_lin * a_lin;
            for t in solve_quadratic(a, b, c) {
                try_t(t);
            }
        }
        if let Some(h) = ray_caps(&self.frame, &self.sweep, &self.caps, origin, dir, max_t) {
            if best.as_ref().is_none_or(|b| h.t < b.t) {
                best = Some(h);
            }
        }
        best
    }

    /// The point of the frusta (and enabled caps) nearest to `p`, with the
    /// feature it lies on and the outward normal of that part there.
    fn nearest(&self, p: DVec3) -> Option<(DVec3, Feature, DVec3)> {
        let l = self.frame.local_point(p);
        let rho = l.y.hypot(l.z);
        let theta = l.z.atan2(l.y);
        let th = self.sweep.nearest(theta);
        // Distance² = |m − (x, ρ cos Δ)|² + (ρ sin Δ)², Δ = θ − θ*.
        let target = DVec2::new(l.x, rho * (theta - th).cos());
        // (distance², meridian point, part, tangent, s or r)
        let mut best: Option<(f64, DVec2, LathePart, DVec2, f64)> = None;
        let mut offer = |a: DVec2, b: DVec2, part: LathePart, tangent: DVec2, s: (f64, f64)| {
            let (m, f) = closest_on_segment(a, b, target);
            let d2 = (m - target).length_squared();
            if best.as_ref().is_none_or(|b| d2 < b.0) {
                let v = if part == LathePart::Side { s.0 + (s.1 - s.0) * f } else { m.y };
                best = Some((d2, m, part, tangent, v));
            }
        };
        for b in &self.bands {
            offer(b.p0, b.p1, LathePart::Side, b.p1 - b.p0, (b.s0, b.s1));
        }
        for c in &self.caps {
            let (a, b, t) = if c.part == LathePart::StartCap {
                (DVec2::new(c.x, 0.0), DVec2::new(c.x, c.r), DVec2::Y)
            } else {
                (DVec2::new(c.x, c.r), DVec2::new(c.x, 0.0), -DVec2::Y)
            };
            offer(a, b, c.part, t, (0.0, 0.0));
        }
        let (_, m, part, t, v) = best?;
        let r_dir = self.frame.radial(th);
        let point = self.frame.origin + self.frame.axis * m.x + r_dir * m.y;
        let t = t.try_normalize().unwrap_or(DVec2::X);
        let feature = Feature::Lathe { part, uv: DVec2::new(th, v) };
        Some((point, feature, r_dir * t.x - self.frame.axis * t.y))
    }

    /// The deepest contact of the sphere `(center, radius)` with the stack
    /// ([`SphereContact::sphere_contact`]). For a closed stack a centre
    /// inside the solid is in contact at any radius (depth = radius +
    /// distance to the surface).
    fn deepest_contact(&self, center: DVec3, radius: f64) -> Option<Contact<DVec3>> {
        if !(center.is_finite() && radius >= 0.0 && radius.is_finite()) {
            return None;
        }
        let (point, feature, surface_normal) = self.nearest(center)?;
        let delta = center - point;
        let dist = delta.length();
        let inside = self.closed && self.contains(center);
        if inside {
            let normal = if dist > 0.0 { -delta / dist } else { surface_normal };
            return Some(Contact { point, normal, depth: radius + dist, feature });
        }
        if dist >= radius {
            return None;
        }
        let normal = if dist > 0.0 { delta / dist } else { surface_normal };
        Some(Contact { point, normal, depth: radius - dist, feature })
    }

    /// The distance from `p` to the frusta and enabled caps (length units).
    #[must_use]
    pub fn distance(&self, p: DVec3) -> f64 {
        self.nearest(p).map_or(f64::INFINITY, |(q, _, _)| (q - p).length())
    }

    /// Whether `p` lies inside the region bounded by the frusta, the axis and
    /// the end discs, within the sweep (points on the boundary may go either way).
    #[must_use]
    pub fn contains(&self, p: DVec3) -> bool {
        if !p.is_finite() {
            return false;
        }
        let l = self.frame.local_point(p);
        let rho = l.y.hypot(l.z);
        if rho > 0.0 && !self.sweep.contains(l.z.atan2(l.y)) {
            return false;
        }
        let (Some(first), Some(last)) = (self.bands.first(), self.bands.last()) else {
            return false;
        };
        // Even-odd test of (x, ρ) against the chords closed along the axis.
        let m = DVec2::new(l.x, rho);
        let mut inside = false;
        let mut edge = |a: DVec2, b: DVec2| {
            if (a.y > m.y) != (b.y > m.y) {
                let x = a.x + (m.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if m.x < x {
                    inside = !inside;
                }
            }
        };
        for b in &self.bands {
            edge(b.p0, b.p1);
        }
        let (p_end, p_start) = (last.p1, first.p0);
        let (e0, e1) = (DVec2::new(p_end.x, 0.0), DVec2::new(p_start.x, 0.0));
        edge(p_end, e0);
        edge(e0, e1);
        edge(e1, p_start);
        inside
    }
}

/// Real roots of `a t² + 2b t + c = 0` (numerically stable form).
fn solve_quadratic(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 || !scale.is_finite() {
        return Vec::new();
    }
    let (a, b, c) = (a / scale, b / scale, c / scale);
    if a.abs() <= 1e-14 {
        return if b != 0.0 { vec![-c / (2.0 * b)] } else { Vec::new() };
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return if disc > -1e-15 { vec![-b / a] } else { Vec::new() };
    }
    let q = -(b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return vec![0.0];
    }
    vec![q / a, c / q]
}

/// The part of `c` that defines it on `[s0, s1]`: the spans from the last
/// one starting before `s0` (the first span when `s0` is the domain start)
/// to the first one ending after `s1` (the last when `s1` is the end), with
/// their control points and knots. It is the same curve there, and
/// splitting it at `s0` and `s1` (strictly inside its domain unless they are
/// the curve's ends) runs the same knot insertions (A5.1, local to `p + 1`
/// control points) as splitting the whole curve.
pub(super) fn curve_window(c: &NurbsCurve2, s0: f64, s1: f64) -> NurbsCurve2 {
    let p = c.degree();
    let k = c.knots();
    let n = c.num_control_points() - 1;
    let first = k.partition_point(|&x| x < s0).saturating_sub(1).clamp(p, n);
    let last = k.partition_point(|&x| x <= s1).saturating_sub(1).clamp(first, n);
    let knots = k[first - p..=last + p + 1].to_vec();
    let points = c.homogeneous_points()[first - p..=last].to_vec();
    NurbsCurve2::from_parts(KnotVector::from_trusted(p, knots), points)
}

/// One frustum of `lathe` over `[s0, s1]` with its deviation bound.
fn band(lathe: &Lathe, s0: f64, s1: f64) -> Band {
    let p0 = lathe.profile_point(s0);
    let p1 = lathe.profile_point(s1);
    let round = 8.0 * f64::EPSILON * lathe.size();
    let dev = match lathe.profile() {
        Profile::Polyline(_) => 0.0,
        Profile::Polynomial(poly) => {
            let h = s1 - s0;
            let d = poly.taylor(0.5 * (s0 + s1));
            let half = 0.5 * h;
            let mut bound = 0.0;
            let mut pow = 1.0;
            for k in 2..d.len() {
                bound += (k * (k - 1)) as f64 * d[k].abs() * pow;
                pow *= half;
            }
            h * h / 8.0 * bound * (1.0 + 1e-12) + round
        }
        Profile::Curve(c) => {
            let (a, b) = c.domain();
            // Only the spans around [s0, s1] matter: splitting the whole
            // curve per slice would cost O(control points) per slice,
            // quadratic over a long profile.
            let mut sub = curve_window(c, s0, s1);
            if s0 > a {
                if let Ok((_, right)) = sub.split_at(s0) {
                    sub = right;
                }
            }
            if s1 < b {
                if let Ok((left, _)) = sub.split_at(s1) {
                    sub = left;
                }
            }
            let dev = sub
                .homogeneous_points()
                .iter()
                .map(|&h| <DVec2 as crate::math::ControlPoint>::project(h))
                .map(|q| (closest_on_segment(p0, p1, q).0 - q).length())
                .fold(0.0, f64::max);
            dev * (1.0 + 1e-12) + round
        }
        Profile::Function { .. } => {
            const K: usize = 32;
            let r: Vec<f64> = super::grid(s0, s1, K).map(|s| lathe.profile_point(s).y).collect();
            let mut emax: f64 = 0.0;
            let mut d2max: f64 = 0.0;
            for j in 0..=K {
                let chord = p0.y + (p1.y - p0.y) * (j as f64 / K as f64);
                emax = emax.max((r[j] - chord).abs());
                if j > 0 && j < K {
                    d2max = d2max.max((r[j - 1] - 2.0 * r[j] + r[j + 1]).abs());
                }
            }
            emax + 0.25 * d2max
        }
    };
    Band { p0, p1, s0, s1, dev }
}

impl Lathe {
    /// The exact ray query (the `f64` [`RayCast`] of a [`Lathe`], documented there).
    fn exact_hit(&self, origin: DVec3, dir: DVec3, max_t: f64) -> Option<RayHit<DVec3>> {
        if !(origin.is_finite() && dir.is_finite() && max_t >= 0.0) || dir == DVec3::ZERO {
            return None;
        }
        let o = self.frame.local_point(origin);
        let d = self.frame.local_vec(dir);
        let dn = d.length();
        let dp = d.y.hypot(d.z);
        let mut best: Option<RayHit<DVec3>> = None;
        let mut offer = |t: f64, s: f64| {
            if !(t >= 0.0 && t <= max_t) || best.as_ref().is_some_and(|b| b.t <= t) {
                return;
            }
            let p = origin + dir * t;
            let c = self.to_cylindrical(p);
            let m = self.meridian(s);
            let err = (c.x - m.x).abs().max((c.y - m.r).abs());
            if err > 1e-7 * self.scale.max(dn * t) || !self.sweep.contains(c.z) {
                return;
            }
            let u = self.sweep.nearest(c.z);
            best = Some(lathe_hit(t, p, self.normal(u, s), dir, LathePart::Side, (u, s)));
        };
        let grid = self.root_grid();
        let mut roots = Vec::new();
        if dp <= 1e-14 * dn {
            let beta = o.y.hypot(o.z);
            find_roots(|s| self.meridian(s).r - beta, &grid, &mut roots);
            // A ray along the axis touches the poles without a sign change.
            for s in [self.param.0, self.param.1] {
                if (self.meridian(s).r - beta).abs() <= 1e-12 * self.scale {
                    roots.push(s);
                }
            }
            for &s in &roots {
                offer((self.meridian(s).x - o.x) / d.x, s);
            }
        } else {
            let (hy, hz) = (d.y / dp, d.z / dp);
            let alpha = o.y * hy + o.z * hz;
            let beta = o.z * hy - o.y * hz;
            for sigma in [-1.0, 1.0] {
                roots.clear();
                let w = |m: &Meridian| (m.r * m.r - beta * beta).max(0.0).sqrt();
                let k = |s: f64| {
                    let m = self.meridian(s);
                    dp * (m.x - o.x) - d.x * (-alpha + sigma * w(&m))
                };
                find_roots(k, &grid, &mut roots);
                for &s in &roots {
                    let m = self.meridian(s);
                    if m.r < beta.abs() * (1.0 - 1e-9) - 1e-12 * self.scale {
                        continue; // in the clamped region: not a real crossing
                    }
                    let t = if d.x.abs() > dp {
                        (m.x - o.x) / d.x
                    } else {
                        (-alpha + sigma * w(&m)) / dp
                    };
                    offer(t, s);
                }
            }
        }
        let (p0, p1) = self.profile_ends();
        let caps = cap_discs(self.caps, p0, p1, self.is_profile_closed());
        if let Some(h) = ray_caps(&self.frame, &self.sweep, &caps, origin, dir, max_t) {
            if best.as_ref().is_none_or(|b| h.t < b.t) {
                best = Some(h);
            }
        }
        best
    }

    /// The bracketing grid for the exact ray ([`RayCast`] on [`Lathe`]): 1024 intervals plus the breakpoints.
    fn root_grid(&self) -> Vec<f64> {
        let (a, b) = self.param;
        let mut g: Vec<f64> = grid(a, b, 1024).collect();
        g.extend(self.breaks());
        g.sort_by(f64::total_cmp);
        g.dedup();
        g
    }
}

impl RayCast<DVec3> for FrustumStack {
    /// The first hit with the frusta and the enabled caps (`f64`).
    fn cast_ray(&self, ray: Ray<DVec3>, max_t: f64) -> Option<RayHit<DVec3>> {
        self.first_hit(ray.origin, ray.dir, max_t)
    }
}

impl RayCast for FrustumStack {
    /// The first hit with the frusta and the enabled caps, computed in `f64`.
    fn cast_ray(&self, ray: Ray, max_t: f32) -> Option<RayHit> {
        let ray = ray.as_f64();
        self.first_hit(ray.origin, ray.dir, f64::from(max_t)).map(RayHit::as_f32)
    }
}

impl SphereContact<DVec3> for FrustumStack {
    /// The deepest contact with the frusta and caps; for a closed stack a
    /// centre inside the solid is in contact at any radius (`f64`).
    fn sphere_contact(&self, center: DVec3, radius: f64) -> Option<Contact<DVec3>> {
        self.deepest_contact(center, radius)
    }
}

impl SphereContact for FrustumStack {
    /// As the `f64` query, computed in `f64`.
    fn sphere_contact(&self, center: Vec3, radius: f32) -> Option<Contact> {
        self.deepest_contact(center.as_dvec3(), f64::from(radius)).map(Contact::as_f32)
    }
}

impl PointQuery<DVec3> for FrustumStack {
    /// The point of the frusta and enabled caps nearest `p` (`f64`).
    fn closest_point(&self, p: DVec3) -> Option<ClosestPoint<DVec3>> {
        if !p.is_finite() {
            return None;
        }
        let (point, feature, _) = self.nearest(p)?;
        Some(ClosestPoint { point, distance: (point - p).length(), feature })
    }
}

impl PointQuery for FrustumStack {
    /// As the `f64` query, computed in `f64`.
    fn closest_point(&self, p: Vec3) -> Option<ClosestPoint> {
        PointQuery::<DVec3>::closest_point(self, p.as_dvec3()).map(ClosestPoint::as_f32)
    }
}

impl RayCast<DVec3> for Lathe {
    /// The first intersection of the ray `origin + t·dir`, `0 ≤ t ≤ max_t`,
    /// with the exact surface (and its enabled caps), by root finding — the
    /// reference the [`FrustumStack`] is compared against.
    ///
    /// Along the ray, `g = dist(ray, axis) − r` vanishes at a hit. Written in
    /// the profile parameter `s` with `w = √(r(s)² − β²)` (`β` the distance
    /// of the ray's line from the axis, seen along the axis), a hit on the
    /// entering (−) or leaving (+) side is a root of
    /// `K±(s) = |d⊥|·(x(s) − o_x) − d_x·(−α ± w(s))`, which needs no division
    /// by `d_x` (rays perpendicular to the axis) and covers profiles that are
    /// not functions of `x` (curves, polylines). Rays parallel to the axis
    /// solve `r(s) = β`. Roots are bracketed on a grid of 1024 intervals plus
    /// the profile's breakpoints and refined by bisection to full precision,
    /// so the search never diverges; two hits closer than one grid interval
    /// on the same side, and tangential touches, can be missed.
    ///
    /// `t` is in units of `dir` (which need not be unit length). Returns
    /// `None` for a miss, a zero or non-finite `dir`, or a non-finite origin.
    fn cast_ray(&self, ray: Ray<DVec3>, max_t: f64) -> Option<RayHit<DVec3>> {
        self.exact_hit(ray.origin, ray.dir, max_t)
    }
}

impl RayCast for Lathe {
    /// The exact ray query, computed in `f64`.
    fn cast_ray(&self, ray: Ray, max_t: f32) -> Option<RayHit> {
        let ray = ray.as_f64();
        self.exact_hit(ray.origin, ray.dir, f64::from(max_t)).map(RayHit::as_f32)
    }
}
