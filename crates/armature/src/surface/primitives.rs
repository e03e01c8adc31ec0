//! Exact NURBS primitives and constructions (The NURBS Book ch. 8 and §10.3):
//! surfaces of revolution of any profile (A8.1), sphere, torus, cylinder,
//! cone, extrusion, ruled surfaces and lofts (skinning).
//!
//! Orientation: revolved surfaces take **u around the axis** (counter-clockwise
//! seen from the axis tip) and **v along the profile**. With the profile running
//! towards `+axis` on its outer side — as every primitive here does — `S_u × S_v`
//! points outward.

use super::nurbs::NurbsSurface;
use crate::curve::{arc, KnotVector, NurbsCurve3};
use crate::error::ParameterError;
use crate::error::{CurveError, SurfaceError};
use crate::limits::Limits;
use crate::math::ControlPoint;
use crate::validate;
use glam::{DVec2, DVec3, DVec4};
use std::f64::consts::{FRAC_PI_2, TAU};

/// The degrees and the `rows × columns` net a construction will build,
/// against [`Limits::current`], before it allocates.
fn check_net(
    degree_u: usize,
    degree_v: usize,
    rows: usize,
    cols: usize,
) -> Result<(), SurfaceError> {
    let limits = Limits::current();
    limits.check_degree("degree_u", degree_u)?;
    limits.check_degree("degree_v", degree_v)?;
    limits.check_surface_points("control points (rows × columns)", rows, cols)?;
    Ok(())
}

/// A unit vector perpendicular to `a` (deterministic).
fn perpendicular(a: DVec3) -> DVec3 {
    a.any_orthonormal_vector()
}

/// The exact surface of revolution of `profile` about the axis through
/// `axis_origin` along `axis_dir`, swept by `angle` radians (0 < angle ≤ 2π)
/// counter-clockwise (The NURBS Book A8.1). u runs around the axis on
/// `[0, 1]`, v along the profile on the profile's domain.
///
/// ```
/// use armature::curve::NurbsCurve3;
/// use armature::surface::{revolve, Surface};
/// use glam::DVec3;
/// // A vase-like profile revolved about +y.
/// let profile = NurbsCurve3::clamped_uniform(3, vec![
///     DVec3::new(1.0, 0.0, 0.0), DVec3::new(2.0, 1.0, 0.0),
///     DVec3::new(0.5, 2.0, 0.0), DVec3::new(1.0, 3.0, 0.0)])?;
/// let s = revolve(&profile, DVec3::ZERO, DVec3::Y, std::f64::consts::TAU)?;
/// let p = s.point(0.3, 0.5);
/// let c = profile.point(0.5);
/// assert!((p.y - c.y).abs() < 1e-14);
/// assert!((DVec3::new(p.x, 0.0, p.z).length() - c.x).abs() < 1e-14);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`SurfaceError::Parameter`] for a zero or non-finite axis or origin,
/// [`SurfaceError::Curve`] for an angle outside `(0, 2π]`,
/// [`SurfaceError::Limit`] when the profile's degree or the net (up to 9 ×
/// the profile's control points) exceeds [`Limits::current`].
pub fn revolve(
    profile: &NurbsCurve3,
    axis_origin: DVec3,
    axis_dir: DVec3,
    angle: f64,
) -> Result<NurbsSurface, SurfaceError> {
    validate::finite_vec("axis_origin", axis_origin)?;
    let a = validate::direction("axis_dir", axis_dir)?;
    // The unit arc gives the u knots, the weights and the (cos, sin) pattern.
    let unit = arc(DVec2::ZERO, DVec2::X, DVec2::Y, 1.0, 0.0, angle)
        .map_err(|e| SurfaceError::curve("revolution angle", e))?;
    let arc_h = unit.homogeneous_points();
    let reference = perpendicular(a);
    let prof = profile.homogeneous_points();
    let (nu, nv) = (arc_h.len(), prof.len());
    check_net(unit.degree(), profile.degree(), nu, nv)?;
    let mut pts = vec![DVec4::ZERO; nu * nv];
    for (j, h) in prof.iter().enumerate() {
        let wj = h.w;
        let p = h.truncate() / wj;
        let o = axis_origin + a * (p - axis_origin).dot(a);
        let radial = p - o;
        let r = radial.length();
        let x = if r > 0.0 { radial / r } else { reference };
        let y = a.cross(x);
        for (i, c) in arc_h.iter().enumerate() {
            let wa = c.z;
            let (cx, cy) = (c.x / wa, c.y / wa);
            let q = o + (x * cx + y * cy) * r;
            let w = wa * wj;
            pts[i * nv + j] = (q * w).extend(w);
        }
    }
    Ok(NurbsSurface::from_parts(
        unit.knot_vector().clone(),
        profile.knot_vector().clone(),
        nu,
        nv,
        pts,
    ))
}

/// An exact sphere about `center` with its poles on `axis` (9 × 5 control points).
///
/// # Errors
/// [`SurfaceError::Parameter`] for a non-positive radius,
/// [`SurfaceError::Parameter`] for a bad centre or axis.
pub fn sphere(center: DVec3, axis: DVec3, radius: f64) -> Result<NurbsSurface, SurfaceError> {
    validate::positive("radius", radius)?;
    validate::finite_vec("center", center)?;
    let a = validate::direction("axis", axis)?;
    let e1 = perpendicular(a);
    let profile = arc(center, e1, a, radius, -FRAC_PI_2, FRAC_PI_2)
        .map_err(|e| SurfaceError::curve("sphere profile", e))?;
    revolve(&profile, center, a, TAU)
}

/// An exact torus: a tube of radius `minor` whose centre circle has radius
/// `major` about `axis` through `center`. `major > minor` is not required
/// (spindle tori are valid surfaces).
///
/// # Errors
/// [`SurfaceError::Parameter`] for non-positive radii,
/// [`SurfaceError::Parameter`] for a bad centre or axis.
pub fn torus(
    center: DVec3,
    axis: DVec3,
    major: f64,
    minor: f64,
) -> Result<NurbsSurface, SurfaceError> {
    validate::positive("major radius", major)?;
    validate::positive("minor radius", minor)?;
    validate::finite_vec("center", center)?;
    let a = validate::direction("axis", axis)?;
    let e1 = perpendicular(a);
    let profile = crate::curve::circle(center + e1 * major, e1, a, minor)
        .map_err(|e| SurfaceError::curve("torus profile", e))?;
    revolve(&profile, center, a, TAU)
}

/// An exact open cylinder of `radius` from `base` along `axis` for `height`.
///
/// # Errors
/// As [`frustum`].
pub fn cylinder(
    base: DVec3,
    axis: DVec3,
    radius: f64,
    height: f64,
) -> Result<NurbsSurface, SurfaceError> {
    validate::positive("radius", radius)?;
    frustum(base, axis, radius, radius, height)
}

/// An exact open cone with base circle of `radius` at `base` and apex at
/// `base + axis·height`.
///
/// # Errors
/// As [`frustum`].
pub fn cone(
    base: DVec3,
    axis: DVec3,
    radius: f64,
    height: f64,
) -> Result<NurbsSurface, SurfaceError> {
    validate::positive("radius", radius)?;
    frustum(base, axis, radius, 0.0, height)
}

/// An exact open conical frustum: radius `bottom` at `base`, radius `top` at
/// `base + axis·height` (either may be zero, not both).
///
/// # Errors
/// [`SurfaceError::Parameter`] for a negative radius, both radii zero, or
/// a non-positive height; [`SurfaceError::Parameter`] for a bad base or axis.
pub fn frustum(
    base: DVec3,
    axis: DVec3,
    bottom: f64,
    top: f64,
    height: f64,
) -> Result<NurbsSurface, SurfaceError> {
    validate::non_negative("radius", bottom)?;
    validate::non_negative("top radius", top)?;
    if bottom == 0.0 && top == 0.0 {
        return Err(SurfaceError::Parameter(ParameterError::Scalar {
            name: "radius",
            expected: "positive for at least one end",
            value: 0.0,
        }));
    }
    validate::positive("height", height)?;
    validate::finite_vec("base", base)?;
    let a = validate::direction("axis", axis)?;
    let e1 = perpendicular(a);
    let profile = line(base + e1 * bottom, base + a * height + e1 * top)?;
    revolve(&profile, base, a, TAU)
}

fn line(a: DVec3, b: DVec3) -> Result<NurbsCurve3, SurfaceError> {
    NurbsCurve3::new(1, vec![0.0, 0.0, 1.0, 1.0], vec![a, b], None)
        .map_err(|e| SurfaceError::curve("line", e))
}

/// The extrusion of `curve` along `direction`: `S(u, v) = C(u) + v·d`, `v ∈ [0, 1]`.
///
/// # Errors
/// [`SurfaceError::Parameter`] for a zero or non-finite direction,
/// [`SurfaceError::Limit`] when the curve's degree or the net (2 × the
/// curve's control points) exceeds [`Limits::current`].
pub fn extrude(curve: &NurbsCurve3, direction: DVec3) -> Result<NurbsSurface, SurfaceError> {
    validate::direction("direction", direction)?;
    let h = curve.homogeneous_points();
    check_net(curve.degree(), 1, h.len(), 2)?;
    let mut pts = Vec::with_capacity(2 * h.len());
    for p in h {
        pts.push(*p);
        pts.push(*p + (direction * p.w).extend(0.0));
    }
    let kv = KnotVector::from_trusted(1, vec![0.0, 0.0, 1.0, 1.0]);
    Ok(NurbsSurface::from_parts(curve.knot_vector().clone(), kv, h.len(), 2, pts))
}

/// Knots of different curves closer than this are merged by [`make_compatible`].
const MERGE_TOLERANCE: f64 = 1e-12;

/// Bring curves to a common degree, domain `[0, 1]`, clamped knot vector
/// and knot vector (degree elevation A5.9, reparameterisation, refinement
/// A5.4: The NURBS Book §10.3, "making the curves compatible").
///
/// The union of the interior knots is one linear merge of the sorted knot
/// vectors with multiplicities: interior knots of different curves closer
/// than `1e-12` form one cluster, represented by its smallest value; each
/// curve's knots are snapped onto the representatives and every curve is
/// refined once, by A5.4, with the knots it lacks. The work is
/// `O(N log N)` in the total number of knots.
///
/// Before allocating, the degree and the size of every elevated curve
/// (control points ≤ [`Limits::max_curve_points`]), the number of curves
/// (≤ [`Limits::max_sections`]) and their combined size
/// (curves × control points ≤ [`Limits::max_surface_points`]) are checked
/// against [`Limits::current`].
///
/// # Errors
/// [`SurfaceError::TooFewPoints`] for an empty list; [`SurfaceError::Limit`]
/// when a limit is exceeded; curve errors wrapped with the index of the curve.
pub fn make_compatible(curves: &[NurbsCurve3]) -> Result<Vec<NurbsCurve3>, SurfaceError> {
    if curves.is_empty() {
        return Err(SurfaceError::TooFewPoints { what: "compatible curves", min: 1, got: 0 });
    }
    let limits = Limits::current();
    Limits::check("max_sections", "sections", curves.len() as u64, limits.max_sections as u64)?;
    let p = curves.iter().map(NurbsCurve3::degree).max().unwrap_or(1);
    limits.check_degree("degree of the sections", p)?;
    let mut cs = Vec::with_capacity(curves.len());
    for (k, c) in curves.iter().enumerate() {
        let wrap = |e: CurveError| SurfaceError::curve(format!("section {k}"), e);
        // Elevation by t adds t control points per distinct interior knot
        // and t for the first span (A5.9 on the clamped form).
        let t = p - c.degree();
        let (a, b) = c.domain();
        let spans = c.knot_vector().distinct().filter(|&(x, _)| x > a && x < b).count() + 1;
        let elevated =
            (c.num_control_points() as u64).saturating_add((t as u64).saturating_mul(spans as u64));
        Limits::check(
            "max_curve_points",
            "control points of a section raised to the common degree",
            elevated,
            limits.max_curve_points as u64,
        )?;
        let c = c.clamped().elevate_degree(t).map_err(wrap)?;
        let kv = c.knot_vector().reparameterized(0.0, 1.0).map_err(wrap)?;
        cs.push(NurbsCurve3::from_homogeneous(kv, c.homogeneous_points().to_vec()).map_err(wrap)?);
    }
    // The cluster representatives: every curve's distinct interior knots,
    // sorted once; a cluster starts where a knot lies more than the
    // tolerance above the cluster's first (smallest) value.
    let mut all: Vec<f64> = cs
        .iter()
        .flat_map(|c| c.knot_vector().distinct().map(|(x, _)| x))
        .filter(|&x| x > 0.0 && x < 1.0)
        .collect();
    all.sort_by(f64::total_cmp);
    let mut reps: Vec<f64> = Vec::new();
    for x in all {
        if reps.last().is_none_or(|&r| x - r > MERGE_TOLERANCE) {
            reps.push(x);
        }
    }
    // Snap each curve's interior knots onto the representatives (a merge
    // walk: both lists are sorted) and take, per representative, the
    // largest multiplicity any curve has there.
    let mut union_m = vec![0usize; reps.len()];
    let mut snapped_all = Vec::with_capacity(cs.len());
    for c in &cs {
        let mut j = 0;
        let mut snapped = Vec::with_capacity(c.knots().len());
        for &x in c.knots() {
            if !(x > 0.0 && x < 1.0) {
                snapped.push(x);
                continue;
            }
            while j < reps.len() && reps[j] < x - MERGE_TOLERANCE {
                j += 1;
            }
            snapped.push(match reps.get(j) {
                Some(&r) if (x - r).abs() <= MERGE_TOLERANCE => r,
                _ => x,
            });
        }
        for_each_multiplicity(&snapped, &reps, |j, m| union_m[j] = union_m[j].max(m));
        snapped_all.push(snapped);
    }
    // The size of every refined curve, and of all of them together, before
    // refining: `p + 1` plus the interior multiplicities.
    let ncp = union_m.iter().fold(p as u64 + 1, |acc, &m| acc.saturating_add(m as u64));
    Limits::check(
        "max_curve_points",
        "control points of the compatible sections",
        ncp,
        limits.max_curve_points as u64,
    )?;
    Limits::check(
        "max_surface_points",
        "control points of the compatible sections (sections × points)",
        ncp.saturating_mul(cs.len() as u64),
        limits.max_surface_points as u64,
    )?;
    let mut out = Vec::with_capacity(cs.len());
    for (k, (c, snapped)) in cs.into_iter().zip(snapped_all).enumerate() {
        let wrap = |e: CurveError| SurfaceError::curve(format!("section {k}"), e);
        let mut have = vec![0usize; reps.len()];
        for_each_multiplicity(&snapped, &reps, |j, m| have[j] = m);
        let kv = KnotVector::new(p, snapped).map_err(wrap)?;
        let c = NurbsCurve3::from_homogeneous(kv, c.homogeneous_points().to_vec()).map_err(wrap)?;
        let mut add = Vec::new();
        for (j, &x) in reps.iter().enumerate() {
            add.extend(std::iter::repeat_n(x, union_m[j].saturating_sub(have[j])));
        }
        out.push(c.refine(&add).map_err(wrap)?);
    }
    Ok(out)
}

/// For every representative `reps[j]` that occurs in the sorted `knots`,
/// `f(j, multiplicity)` (one merge walk over both sorted lists).
fn for_each_multiplicity(knots: &[f64], reps: &[f64], mut f: impl FnMut(usize, usize)) {
    let mut j = 0;
    let mut i = 0;
    while i < knots.len() && j < reps.len() {
        let x = knots[i];
        if x < reps[j] {
            i += 1;
        } else if x > reps[j] {
            j += 1;
        } else {
            let start = i;
            while i < knots.len() && knots[i] == x {
                i += 1;
            }
            f(j, i - start);
            j += 1;
        }
    }
}

/// The ruled surface between two curves: `S(u, v) = (1 − v)·C₀(u) + v·C₁(u)`
/// on the homogeneous forms, after [`make_compatible`]; u on `[0, 1]`.
///
/// # Errors
/// As [`make_compatible`].
pub fn ruled(c0: &NurbsCurve3, c1: &NurbsCurve3) -> Result<NurbsSurface, SurfaceError> {
    let cs = make_compatible(&[c0.clone(), c1.clone()])?;
    let (a, b) = (cs[0].homogeneous_points(), cs[1].homogeneous_points());
    let mut pts = Vec::with_capacity(2 * a.len());
    for (p, q) in a.iter().zip(b) {
        pts.push(*p);
        pts.push(*q);
    }
    let kv = KnotVector::from_trusted(1, vec![0.0, 0.0, 1.0, 1.0]);
    Ok(NurbsSurface::from_parts(cs[0].knot_vector().clone(), kv, a.len(), 2, pts))
}

/// A lofted (skinned) surface through `sections` (The NURBS Book §10.3): the
/// sections are made compatible, then every column of homogeneous control
/// points is interpolated in v by a B-spline of degree
/// `q = min(degree_v, sections − 1)` at chord-length-averaged parameters with
/// averaged knots (eq. 9.8). The surface passes exactly through every
/// section: `S(u, v_k) = C_k(u)` with `v_k` from [`loft_params`].
///
/// The collocation matrix `N_{j,q}(v_k)` is banded (at most `q + 1`
/// non-zeros per row around the diagonal, §9.2.1) and totally positive, so
/// it is factored once by banded Gaussian elimination without pivoting
/// (de Boor, *A Practical Guide to Splines*, ch. XIII) and every column of
/// the net is back-substituted against the factors: `O(sections · q²)` to
/// factor and `O(sections · q)` per column, memory `O(sections · q)`.
///
/// The number of sections is bounded by [`Limits::max_sections`], `q` by
/// [`Limits::max_degree`], and the net by [`Limits::max_surface_points`]
/// (see [`make_compatible`]), all checked before allocating.
///
/// # Errors
/// [`SurfaceError::TooFewPoints`] for fewer than two sections,
/// [`SurfaceError::Parameter`] for `degree_v == 0`,
/// [`SurfaceError::Limit`] when a limit is exceeded, and the errors of
/// [`make_compatible`]; [`SurfaceError::Incompatible`] when two sections coincide.
pub fn loft(sections: &[NurbsCurve3], degree_v: usize) -> Result<NurbsSurface, SurfaceError> {
    if sections.len() < 2 {
        return Err(SurfaceError::TooFewPoints {
            what: "a loft (sections)",
            min: 2,
            got: sections.len(),
        });
    }
    if degree_v == 0 {
        return Err(SurfaceError::Parameter(ParameterError::Scalar {
            name: "degree_v",
            expected: "at least 1",
            value: 0.0,
        }));
    }
    let limits = Limits::current();
    Limits::check("max_sections", "sections", sections.len() as u64, limits.max_sections as u64)?;
    let q = degree_v.min(sections.len() - 1);
    limits.check_degree("degree_v", q)?;
    let cs = make_compatible(sections)?;
    let vk = params_of(&cs)?;
    let n = cs.len();
    // Averaged knots.
    let mut knots = vec![0.0; q + 1];
    for j in 1..(n - q) {
        knots.push(vk[j..j + q].iter().sum::<f64>() / q as f64);
    }
    knots.extend(std::iter::repeat_n(1.0, q + 1));
    let kv = KnotVector::new(q, knots).map_err(|e| SurfaceError::curve("loft v knots", e))?;
    let degenerate =
        || SurfaceError::Incompatible("loft: the sections' parameters are degenerate".into());
    let lu = BandLu::collocation(&kv, &vk).ok_or_else(degenerate)?;
    let nu = cs[0].num_control_points();
    let mut pts = vec![DVec4::ZERO; nu * n];
    let mut rhs = vec![DVec4::ZERO; n];
    for i in 0..nu {
        for (r, c) in rhs.iter_mut().zip(&cs) {
            *r = c.homogeneous_points()[i];
        }
        lu.solve(&mut rhs);
        for (j, &h) in rhs.iter().enumerate() {
            if !(h.w.is_finite() && h.w > 0.0) {
                return Err(SurfaceError::WeightNotPositive { i, j, value: h.w });
            }
            pts[i * n + j] = h;
        }
    }
    Ok(NurbsSurface::from_parts(cs[0].knot_vector().clone(), kv, nu, n, pts))
}

/// The LU factors of a banded square matrix, in band storage: row `r` holds
/// columns `r − kl ..= r + ku` at `a[r·w + (c + kl − r)]`, `w = kl + ku + 1`
/// (`L` below the diagonal, unit diagonal implied; `U` on and above it).
/// Without pivoting the factors keep the band (Golub & Van Loan, *Matrix
/// Computations*, §4.3).
#[derive(Debug)]
struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    a: Vec<f64>,
}

impl BandLu {
    /// The factored collocation matrix `A[k][j] = N_{j,q}(v_k)` of the
    /// interpolation at `params` with the knot vector `kv` (The NURBS Book
    /// A9.1 sets it up; eq. 9.8 and the Schoenberg–Whitney condition make
    /// it non-singular, its total positivity makes pivoting unnecessary).
    /// `None` when a pivot vanishes (degenerate parameters).
    fn collocation(kv: &KnotVector, params: &[f64]) -> Option<Self> {
        let q = kv.degree();
        let n = params.len();
        let spans: Vec<usize> = params.iter().map(|&v| kv.find_span(v)).collect();
        // Row k has its non-zeros in columns span_k − q ..= span_k.
        let kl = spans.iter().enumerate().map(|(k, &s)| k.saturating_sub(s - q)).max()?;
        let ku = spans.iter().enumerate().map(|(k, &s)| s.saturating_sub(k)).max()?;
        let w = kl + ku + 1;
        let mut a = vec![0.0; n * w];
        let mut nb = vec![0.0; q + 1];
        for (k, (&v, &span)) in params.iter().zip(&spans).enumerate() {
            crate::curve::basis_funs(span, v, q, kv.knots(), &mut nb);
            for (r, &b) in nb.iter().enumerate() {
                let col = span - q + r;
                a[k * w + col + kl - k] = b;
            }
        }
        let mut lu = Self { n, kl, ku, a };
        lu.factor().then_some(lu)
    }

    #[inline]
    fn at(&self, r: usize, c: usize) -> usize {
        r * (self.kl + self.ku + 1) + c + self.kl - r
    }

    /// Gaussian elimination in place; `false` at a pivot that vanishes
    /// (below `1e-300` in magnitude, as `math::solve_dense` decides).
    fn factor(&mut self) -> bool {
        let n = self.n;
        for col in 0..n {
            let pivot = self.a[self.at(col, col)];
            if !(pivot.abs() > 1e-300) {
                return false;
            }
            let last_row = (col + self.kl).min(n - 1);
            let last_col = (col + self.ku).min(n - 1);
            for r in col + 1..=last_row {
                let at = self.at(r, col);
                let f = self.a[at] / pivot;
                self.a[at] = f;
                if f != 0.0 {
                    for c in col + 1..=last_col {
                        let (rc, pc) = (self.at(r, c), self.at(col, c));
                        self.a[rc] -= f * self.a[pc];
                    }
                }
            }
        }
        true
    }

    /// Solve `A x = b` in place with the factors (forward, then back
    /// substitution).
    fn solve(&self, b: &mut [DVec4]) {
        let n = self.n;
        for r in 0..n {
            let mut acc = b[r];
            for c in r.saturating_sub(self.kl)..r {
                acc -= b[c] * self.a[self.at(r, c)];
            }
            b[r] = acc;
        }
        for r in (0..n).rev() {
            let mut acc = b[r];
            for c in r + 1..=(r + self.ku).min(n - 1) {
                acc -= b[c] * self.a[self.at(r, c)];
            }
            b[r] = acc * (1.0 / self.a[self.at(r, r)]);
        }
    }
}

/// The v parameters at which [`loft`] places its sections (chord length of
/// the compatible control polygons, averaged over the columns, on `[0, 1]`).
///
/// # Errors
/// As [`loft`].
pub fn loft_params(sections: &[NurbsCurve3]) -> Result<Vec<f64>, SurfaceError> {
    params_of(&make_compatible(sections)?)
}

fn params_of(cs: &[NurbsCurve3]) -> Result<Vec<f64>, SurfaceError> {
    let n = cs.len();
    let nu = cs[0].num_control_points();
    let point = |k: usize, i: usize| DVec3::project(cs[k].homogeneous_points()[i]);
    let mut v = vec![0.0; n];
    let mut steps = vec![0.0; n];
    for i in 0..nu {
        let mut total = 0.0;
        for k in 1..n {
            steps[k] = (point(k, i) - point(k - 1, i)).length();
            total += steps[k];
        }
        if total <= 0.0 {
            return Err(SurfaceError::Incompatible(format!(
                "loft: control point {i} is the same in every section"
            )));
        }
        let mut acc = 0.0;
        for k in 1..n {
            acc += steps[k];
            v[k] += acc / total / nu as f64;
        }
    }
    v[n - 1] = 1.0;
    for k in 1..n {
        if v[k] <= v[k - 1] {
            return Err(SurfaceError::Incompatible(format!(
                "loft: sections {} and {k} coincide",
                k - 1
            )));
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::Surface;

    fn grid(n: usize) -> impl Iterator<Item = (f64, f64)> {
        (0..n).flat_map(move |i| {
            (0..n).map(move |j| (i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64))
        })
    }

    #[test]
    fn sphere_is_exact_and_normals_are_radial() {
        let c = DVec3::new(1.0, -2.0, 0.5);
        for &r in &[1.0, 0.25, 3.0] {
            let s = sphere(c, DVec3::new(0.0, 1.0, 0.2), r).unwrap();
            assert!(s.closure().u, "a full revolution closes in u");
            let mut worst: f64 = 0.0;
            for (u, v) in grid(100) {
                let p = s.point(u, v);
                worst = worst.max(((p - c).length() - r).abs());
                let n = s.normal(u, v);
                let radial = (p - c) / r;
                assert!((n - radial).length() < 1e-12, "r={r} ({u},{v}): {n:?} vs {radial:?}");
            }
            assert!(worst <= 1e-14 * r.max(1.0), "r={r}: distance error {worst:e}");
        }
    }

    #[test]
    fn torus_is_exact_and_normals_match() {
        let (big, small) = (2.0, 0.5);
        let s = torus(DVec3::ZERO, DVec3::Z, big, small).unwrap();
        assert!(s.closure().u && s.closure().v);
        for (u, v) in grid(100) {
            let p = s.point(u, v);
            let planar = DVec3::new(p.x, p.y, 0.0);
            let core = planar.normalize() * big;
            let d = (p - core).length();
            assert!((d - small).abs() <= 1e-14, "({u},{v}): {d}");
            let n = s.normal(u, v);
            assert!((n - (p - core) / small).length() < 1e-12, "({u},{v}) normal");
        }
    }

    #[test]
    fn cylinder_and_cone() {
        let cy = cylinder(DVec3::ZERO, DVec3::Y, 2.0, 3.0).unwrap();
        let co = cone(DVec3::ZERO, DVec3::Y, 2.0, 4.0).unwrap();
        for (u, v) in grid(30) {
            let p = cy.point(u, v);
            assert!((DVec3::new(p.x, 0.0, p.z).length() - 2.0).abs() < 1e-14);
            assert!((p.y - 3.0 * v).abs() < 1e-14);
            let n = cy.normal(u, v);
            assert!((n - DVec3::new(p.x, 0.0, p.z) / 2.0).length() < 1e-12);
            let q = co.point(u, v);
            let r = DVec3::new(q.x, 0.0, q.z).length();
            assert!((r - 2.0 * (1.0 - q.y / 4.0)).abs() < 1e-14);
            // At the apex (v = 1) the normal is the limit along the generator at angle u.
            let radial = (co.point(u, 0.0) - DVec3::ZERO) / 2.0;
            let n = co.normal(u, v);
            let expect = (radial * 4.0 + DVec3::Y * 2.0).normalize();
            assert!((n - expect).length() < 1e-12, "cone normal at ({u},{v}): {n:?} vs {expect:?}");
        }
    }

    #[test]
    fn extrude_ruled_and_loft_interpolate_their_curves() {
        let c0 = crate::curve::circle(DVec3::ZERO, DVec3::X, DVec3::Z, 1.0).unwrap();
        let c1 = NurbsCurve3::clamped_uniform(
            3,
            vec![
                DVec3::new(1.0, 2.0, 0.0),
                DVec3::new(0.0, 2.0, 2.0),
                DVec3::new(-2.0, 2.5, 0.0),
                DVec3::new(0.0, 2.0, -1.0),
                DVec3::new(1.0, 2.0, 0.0),
            ],
        )
        .unwrap();
        let c2 = crate::curve::circle(DVec3::new(0.0, 4.0, 0.0), DVec3::X, DVec3::Z, 0.5).unwrap();
        let e = extrude(&c1, DVec3::new(0.0, 0.0, 2.0)).unwrap();
        let r = ruled(&c0, &c1).unwrap();
        let l = loft(&[c0.clone(), c1.clone(), c2.clone()], 2).unwrap();
        let vk = loft_params(&[c0.clone(), c1.clone(), c2.clone()]).unwrap();
        for k in 0..=50 {
            let u = k as f64 / 50.0;
            assert!((e.point(u, 1.0) - (c1.point(u) + DVec3::new(0.0, 0.0, 2.0))).length() < 1e-13);
            assert!((r.point(u, 0.0) - c0.point(u)).length() < 1e-13);
            assert!((r.point(u, 1.0) - c1.point(u)).length() < 1e-13);
            for (s, c) in [&c0, &c1, &c2].iter().enumerate() {
                let d = (l.point(u, vk[s]) - c.point(u)).length();
                assert!(d < 1e-12, "loft misses section {s} at u={u}: {d:e}");
            }
        }
    }

    /// The loft's net by the dense solve it replaced (partial pivoting on
    /// the full `n × n` collocation matrix, `math::solve_dense`).
    fn dense_loft_net(sections: &[NurbsCurve3], degree_v: usize) -> Vec<DVec4> {
        let cs = make_compatible(sections).unwrap();
        let n = cs.len();
        let q = degree_v.min(n - 1);
        let vk = params_of(&cs).unwrap();
        let mut knots = vec![0.0; q + 1];
        for j in 1..(n - q) {
            knots.push(vk[j..j + q].iter().sum::<f64>() / q as f64);
        }
        knots.extend(std::iter::repeat_n(1.0, q + 1));
        let kv = KnotVector::new(q, knots).unwrap();
        let mut a = vec![0.0; n * n];
        let mut nb = vec![0.0; q + 1];
        for (k, &v) in vk.iter().enumerate() {
            let span = kv.find_span(v);
            crate::curve::basis_funs(span, v, q, kv.knots(), &mut nb);
            for (r, &b) in nb.iter().enumerate() {
                a[k * n + span - q + r] = b;
            }
        }
        let nu = cs[0].num_control_points();
        let mut pts = vec![DVec4::ZERO; nu * n];
        for i in 0..nu {
            let mut rhs: Vec<DVec4> = cs.iter().map(|c| c.homogeneous_points()[i]).collect();
            crate::math::solve_dense(&mut a.clone(), &mut rhs, n).unwrap();
            pts[i * n..(i + 1) * n].copy_from_slice(&rhs);
        }
        pts
    }

    /// Sections for the loft comparisons at uneven heights: circles of
    /// varying radius (rational, equal weights), or polynomial sections of
    /// degrees 1 and 3 with different knots (merged and elevated).
    fn loft_sections(count: usize, rational: bool) -> Vec<NurbsCurve3> {
        (0..count)
            .map(|k| {
                let y = k as f64 * (1.0 + 0.37 * (k % 3) as f64);
                let r = 1.0 + 0.3 * ((k * 5 % 7) as f64);
                if rational {
                    return crate::curve::circle(
                        DVec3::new(0.1 * k as f64, y, 0.0),
                        DVec3::X,
                        DVec3::Z,
                        r,
                    )
                    .unwrap();
                }
                if k % 3 == 2 {
                    let (a, b) = (DVec3::new(-r, y, 0.5), DVec3::new(r, y, -0.5));
                    return NurbsCurve3::new(1, vec![0.0, 0.0, 1.0, 1.0], vec![a, b], None)
                        .unwrap();
                }
                let m = 5 + k % 4;
                let pts = (0..m)
                    .map(|i| {
                        DVec3::new(
                            r * (i as f64 / (m - 1) as f64 * 2.0 - 1.0),
                            y + 0.2 * (i % 2) as f64,
                            (i * 7 % 5) as f64 * 0.3,
                        )
                    })
                    .collect();
                NurbsCurve3::clamped_uniform(3, pts).unwrap()
            })
            .collect()
    }

    #[test]
    fn banded_loft_solve_matches_the_dense_solve() {
        let cases = [(2, 3), (3, 2), (5, 3), (9, 3), (12, 5), (7, 1), (16, 6), (40, 3)];
        for (count, degree, rational) in
            cases.iter().flat_map(|&(c, d)| [(c, d, false), (c, d, true)])
        {
            let sections = loft_sections(count, rational);
            let l = loft(&sections, degree).unwrap();
            let dense = dense_loft_net(&sections, degree);
            let (nu, nv) = l.grid_size();
            assert_eq!(nu * nv, dense.len());
            for i in 0..nu {
                for j in 0..nv {
                    let (a, b) = (l.homogeneous(i, j), dense[i * nv + j]);
                    assert!(
                        (a - b).abs().max_element() <= 1e-12 * b.abs().max_element().max(1.0),
                        "{count} sections, degree {degree}, rational {rational}: [{i}][{j}] {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn band_lu_solves_a_known_system() {
        // Interpolating v ↦ v³ at the averaged-knot parameters of a cubic
        // reproduces it exactly: the control values are the Greville-form
        // polar values, and the spline agrees with v³ everywhere.
        let vk: Vec<f64> = (0..8).map(|k| (k as f64 / 7.0).powf(1.3)).collect();
        let q = 3;
        let mut knots = vec![0.0; q + 1];
        for j in 1..(vk.len() - q) {
            knots.push(vk[j..j + q].iter().sum::<f64>() / q as f64);
        }
        knots.extend([1.0; 4]);
        let kv = KnotVector::new(q, knots).unwrap();
        let lu = BandLu::collocation(&kv, &vk).unwrap();
        assert!(lu.kl <= q && lu.ku <= q, "band ({}, {})", lu.kl, lu.ku);
        let mut b: Vec<DVec4> = vk.iter().map(|&v| DVec4::new(v * v * v, 1.0, v, 0.0)).collect();
        lu.solve(&mut b);
        let c = crate::curve::NurbsCurve::<DVec2>::new(
            q,
            kv.knots().to_vec(),
            b.iter().map(|h| DVec2::new(h.x, h.z)).collect(),
            None,
        )
        .unwrap();
        for k in 0..=20 {
            let v = k as f64 / 20.0;
            let p = c.point(v);
            assert!((p.x - v * v * v).abs() < 1e-14 && (p.y - v).abs() < 1e-14, "at {v}: {p}");
        }
        assert!(b.iter().all(|h| (h.y - 1.0).abs() < 1e-14), "partition of unity");
    }

    #[test]
    fn make_compatible_merges_near_duplicate_knots_once() {
        // Two cubics whose interior knots agree to 1e-13 (merged) or differ
        // by 1e-6 (kept apart).
        let pts: Vec<DVec3> = (0..6).map(|i| DVec3::new(i as f64, (i % 2) as f64, 0.0)).collect();
        let kn = |a: f64, b: f64| vec![0.0, 0.0, 0.0, 0.0, a, b, 1.0, 1.0, 1.0, 1.0];
        let c0 = NurbsCurve3::new(3, kn(0.3, 0.6), pts.clone(), None).unwrap();
        let c1 = NurbsCurve3::new(3, kn(0.3 + 1e-13, 0.6 + 1e-6), pts, None).unwrap();
        let cs = make_compatible(&[c0.clone(), c1.clone()]).unwrap();
        let expected = [0.0, 0.0, 0.0, 0.0, 0.3, 0.6, 0.6 + 1e-6, 1.0, 1.0, 1.0, 1.0];
        for (c, orig) in cs.iter().zip([&c0, &c1]) {
            assert_eq!(c.knots(), expected);
            for k in 0..=20 {
                let u = k as f64 / 20.0;
                assert!((c.point(u) - orig.point(u)).length() < 1e-11, "at {u}");
            }
        }
    }

    #[test]
    fn invalid_primitive_inputs() {
        let e = sphere(DVec3::ZERO, DVec3::Y, -1.0).unwrap_err();
        assert!(
            matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: "radius", .. })),
            "{e:?}"
        );
        assert!(e.to_string().contains("-1"), "{e}");
        let e = torus(DVec3::ZERO, DVec3::ZERO, 2.0, 1.0).unwrap_err();
        assert!(
            matches!(e, SurfaceError::Parameter(ParameterError::Vector { name: "axis", .. })),
            "{e:?}"
        );
        let e = cylinder(DVec3::new(f64::NAN, 0.0, 0.0), DVec3::Y, 1.0, 1.0).unwrap_err();
        assert!(
            matches!(e, SurfaceError::Parameter(ParameterError::Vector { name: "base", .. })),
            "{e:?}"
        );
        let e = cone(DVec3::ZERO, DVec3::Y, 1.0, 0.0).unwrap_err();
        assert!(
            matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: "height", .. })),
            "{e:?}"
        );
        let c = crate::curve::circle(DVec3::ZERO, DVec3::X, DVec3::Z, 1.0).unwrap();
        let e = revolve(&c, DVec3::ZERO, DVec3::Y, 0.0).unwrap_err();
        assert!(matches!(e, SurfaceError::Curve { .. }), "{e:?}");
        let e = loft(std::slice::from_ref(&c), 2).unwrap_err();
        assert!(matches!(e, SurfaceError::TooFewPoints { min: 2, got: 1, .. }), "{e:?}");
        let e = loft(&[c.clone(), c.clone()], 1).unwrap_err();
        assert!(matches!(e, SurfaceError::Incompatible(_)), "{e:?}");
        assert!(matches!(
            extrude(&c, DVec3::ZERO),
            Err(SurfaceError::Parameter(ParameterError::Vector { .. }))
        ));
    }
}
