//! B-spline and NURBS curves (The NURBS Book ch. 3–4).
//!
//! One type, [`NurbsCurve`], serves both: a B-spline is a NURBS curve whose
//! weights are all one (and evaluation skips the division). Control points
//! are stored in homogeneous form `(w·P, w)`, as every algorithm of the book
//! works on them.

use super::basis::{
    basis_fixed_d1, basis_funs, basis_funs_d1, ders_basis_funs_in, ders_basis_funs_into,
    with_width, BasisBuffers, BasisWorkspace,
};
use super::knots::KnotVector;
use super::segment::Segment;
use super::span_table::{span_of, SpanTable, MAX_FIXED_DEGREE};
use crate::error::CurveError;
use crate::error::ParameterError;
use crate::math::{binomial, ControlPoint, Vector};
use crate::simd::{self, Kernel, Madd, Plain};
use glam::{DVec2, DVec3};

/// [`NurbsCurve::points_into`] as a [`simd::dispatch`] kernel.
struct Points<'a, P: ControlPoint> {
    curve: &'a NurbsCurve<P>,
    params: &'a [f64],
    out: &'a mut [P],
}

impl<P: ControlPoint> Kernel for Points<'_, P> {
    type Output = ();

    #[inline(always)]
    fn run<M: Madd>(self) {
        self.curve.points_into_with::<M>(self.params, self.out);
    }
}

const STACK: usize = 32;

/// A 2-D NURBS curve.
pub type NurbsCurve2 = NurbsCurve<DVec2>;
/// A 3-D NURBS curve.
pub type NurbsCurve3 = NurbsCurve<DVec3>;

/// A validated non-uniform rational B-spline curve of any degree, in 2-D or 3-D.
///
/// ```
/// use armature::curve::NurbsCurve3;
/// use glam::DVec3;
/// // The NURBS Book Example 2.3 knot vector with 8 control points.
/// let pts: Vec<DVec3> = (0..8).map(|i| DVec3::new(i as f64, (i * i) as f64, 0.0)).collect();
/// let c = NurbsCurve3::new(2, vec![0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.], pts.clone(), None)?;
/// let p = c.point(2.5);
/// let expect = pts[2] * 0.125 + pts[3] * 0.75 + pts[4] * 0.125;
/// assert!((p - expect).length() < 1e-14);
/// # Ok::<(), armature::CurveError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct NurbsCurve<P: ControlPoint> {
    knots: KnotVector,
    points: Vec<P::Homogeneous>,
    rational: bool,
    /// The reciprocal knot differences of the fixed-degree paths (degrees 1
    /// to 5; derived from `knots`, at most `3p` values per control point).
    table: SpanTable,
}

/// The largest coordinate magnitude of a control point, and of a weighted
/// control point `w·P`: `10³⁰⁰`. A point of a curve is a convex combination
/// of its control points (The NURBS Book eq. 4.2 with non-negative basis
/// functions), but the sums that compute it round, and near `f64::MAX` a
/// rounding up is an overflow to infinity; below `10³⁰⁰` there are eight
/// orders of magnitude of headroom.
pub(crate) const MAX_COORDINATE: f64 = 1e300;

/// The smallest weight, `10⁻³⁰⁰`: projecting a homogeneous point divides by
/// its weight, and `1/w` overflows for subnormal `w`.
pub(crate) const MIN_WEIGHT: f64 = 1e-300;

fn too_large<V: crate::math::Vector>(v: V, dim: usize) -> Option<usize> {
    (0..dim).find(|&c| v.coord(c).abs() > MAX_COORDINATE)
}

/// `knots` fits `n` control points: `n + degree + 1` knots.
fn check_knot_count(knots: &KnotVector, n: usize) -> Result<(), CurveError> {
    if knots.num_control_points() == n {
        return Ok(());
    }
    Err(CurveError::KnotCount {
        got: knots.len(),
        expected: n + knots.degree() + 1,
        control_points: n,
        degree: knots.degree(),
    })
}

/// Check user points and weights, returning homogeneous points.
pub(crate) fn validate_points<P: ControlPoint>(
    points: &[P],
    weights: Option<&[f64]>,
) -> Result<(Vec<P::Homogeneous>, bool), CurveError> {
    for (index, p) in points.iter().enumerate() {
        if !p.is_finite_all() {
            let coord = (0..P::DIM).find(|&c| !p.coord(c).is_finite()).unwrap_or(0);
            return Err(CurveError::PointNotFinite { index, coord, value: p.coord(coord) });
        }
        if too_large(*p, P::DIM).is_some() {
            return Err(CurveError::Parameter(ParameterError::Vector {
                name: "control_points",
                expected: "of coordinates at most 1e300 in magnitude (curve points are sums of \
                           them, which must not overflow f64)",
                value: (0..P::DIM).map(|c| p.coord(c)).collect(),
            }));
        }
    }
    match weights {
        None => Ok((points.iter().map(|p| p.lift(1.0)).collect(), false)),
        Some(w) => {
            if w.len() != points.len() {
                return Err(CurveError::WeightCount { got: w.len(), expected: points.len() });
            }
            for (index, &value) in w.iter().enumerate() {
                if !(value.is_finite() && value > 0.0) {
                    return Err(CurveError::WeightNotPositive { index, value });
                }
                if value < MIN_WEIGHT {
                    return Err(CurveError::Parameter(ParameterError::Scalar {
                        name: "weights",
                        expected: "at least 1e-300 (a point divides by its weight)",
                        value,
                    }));
                }
                if too_large(points[index].lift(value), P::DIM + 1).is_some() {
                    return Err(CurveError::Parameter(ParameterError::Scalar {
                        name: "weights",
                        expected: "small enough that weight × coordinate is at most 1e300 in \
                                   magnitude",
                        value,
                    }));
                }
            }
            let rational = w.iter().any(|&x| x != 1.0);
            Ok((points.iter().zip(w).map(|(p, &wi)| p.lift(wi)).collect(), rational))
        }
    }
}

impl<P: ControlPoint> NurbsCurve<P> {
    /// A curve from its degree, full knot vector (`n + p + 2` values, The NURBS
    /// Book convention), control points and optional weights (default 1).
    ///
    /// # Errors
    /// Any [`CurveError`] of [`KnotVector::for_control_points`], plus
    /// [`CurveError::PointNotFinite`], [`CurveError::Parameter`]
    /// (`control_points`) for a coordinate above `1e300` in magnitude,
    /// [`CurveError::Parameter`] (`weights`) where `w·P` would be or
    /// a weight is below `1e-300`,
    /// [`CurveError::WeightCount`] and [`CurveError::WeightNotPositive`]; [`CurveError::Limit`] when the
    /// degree or the number of control points is above the
    /// [`Limits`](crate::limits::Limits) in force (the count is checked
    /// first, before the points are copied).
    pub fn new(
        degree: usize,
        knots: Vec<f64>,
        points: Vec<P>,
        weights: Option<Vec<f64>>,
    ) -> Result<Self, CurveError> {
        crate::limits::Limits::current().check_curve_points("control points", points.len())?;
        let (hp, rational) = validate_points(&points, weights.as_deref())?;
        let kv = KnotVector::for_control_points(degree, knots, points.len())?;
        Ok(Self::assemble(kv, hp, rational))
    }

    /// A curve on an already validated knot vector.
    ///
    /// # Errors
    /// [`CurveError::KnotCount`] when the counts disagree, and the point and
    /// weight errors of [`NurbsCurve::new`].
    pub fn with_knot_vector(
        knots: KnotVector,
        points: Vec<P>,
        weights: Option<Vec<f64>>,
    ) -> Result<Self, CurveError> {
        check_knot_count(&knots, points.len())?;
        let (hp, rational) = validate_points(&points, weights.as_deref())?;
        Ok(Self::assemble(knots, hp, rational))
    }

    /// A clamped uniform B-spline (non-rational) through `points` as control polygon.
    ///
    /// # Errors
    /// [`CurveError::DegreeTooHigh`], [`CurveError::DegreeZero`], [`CurveError::PointNotFinite`].
    pub fn clamped_uniform(degree: usize, points: Vec<P>) -> Result<Self, CurveError> {
        let kv = KnotVector::clamped_uniform(degree, points.len())?;
        Self::with_knot_vector(kv, points, None)
    }

    /// A curve from homogeneous control points `(w·P, w)`.
    ///
    /// # Errors
    /// [`CurveError::KnotCount`], [`CurveError::PointNotFinite`] and
    /// [`CurveError::WeightNotPositive`].
    pub fn from_homogeneous(
        knots: KnotVector,
        points: Vec<P::Homogeneous>,
    ) -> Result<Self, CurveError> {
        check_knot_count(&knots, points.len())?;
        let mut rational = false;
        for (index, h) in points.iter().enumerate() {
            let w = P::weight_of(*h);
            if !(w.is_finite() && w > 0.0) {
                return Err(CurveError::WeightNotPositive { index, value: w });
            }
            if !h.is_finite_all() {
                let coord = (0..P::DIM).find(|&c| !h.coord(c).is_finite()).unwrap_or(0);
                return Err(CurveError::PointNotFinite { index, coord, value: h.coord(coord) });
            }
            if w < MIN_WEIGHT {
                return Err(CurveError::Parameter(ParameterError::Scalar {
                    name: "weights",
                    expected: "at least 1e-300 (a point divides by its weight)",
                    value: w,
                }));
            }
            if let Some(coord) = too_large(*h, P::DIM + 1) {
                return Err(CurveError::Parameter(ParameterError::Scalar {
                    name: "homogeneous control point coordinate",
                    expected: "at most 1e300 in magnitude",
                    value: h.coord(coord),
                }));
            }
            rational |= w != 1.0;
        }
        Ok(Self::assemble(knots, points, rational))
    }

    /// Internal constructor for algorithms that preserve validity.
    pub(crate) fn from_parts(knots: KnotVector, points: Vec<P::Homogeneous>) -> Self {
        let rational = points.iter().any(|h| P::weight_of(*h) != 1.0);
        Self::assemble(knots, points, rational)
    }

    /// The curve with its reciprocal table.
    fn assemble(knots: KnotVector, points: Vec<P::Homogeneous>, rational: bool) -> Self {
        let table = SpanTable::new(&knots, MAX_FIXED_DEGREE);
        Self { knots, points, rational, table }
    }

    /// Degree `p`.
    #[inline]
    #[must_use]
    pub fn degree(&self) -> usize {
        self.knots.degree()
    }

    /// The knot vector.
    #[inline]
    #[must_use]
    pub fn knot_vector(&self) -> &KnotVector {
        &self.knots
    }

    /// The full knot vector's values.
    #[inline]
    #[must_use]
    pub fn knots(&self) -> &[f64] {
        self.knots.knots()
    }

    /// The parametric domain `(u_p, u_{n+1})`.
    #[inline]
    #[must_use]
    pub fn domain(&self) -> (f64, f64) {
        self.knots.domain()
    }

    /// Number of control points `n + 1`.
    #[inline]
    #[must_use]
    pub fn num_control_points(&self) -> usize {
        self.points.len()
    }

    /// Whether any weight differs from one.
    #[inline]
    #[must_use]
    pub fn is_rational(&self) -> bool {
        self.rational
    }

    /// The homogeneous control points `(w·P, w)`.
    #[inline]
    #[must_use]
    pub fn homogeneous_points(&self) -> &[P::Homogeneous] {
        &self.points
    }

    /// A copy of the control points in the ambient space (each homogeneous
    /// point divided by its weight), as [`NurbsCurve::new`] takes them.
    #[must_use]
    pub fn to_control_points(&self) -> Vec<P> {
        self.points.iter().map(|h| P::project(*h)).collect()
    }

    /// A copy of the weights, as [`NurbsCurve::new`] takes them.
    #[must_use]
    pub fn to_weights(&self) -> Vec<f64> {
        self.points.iter().map(|h| P::weight_of(*h)).collect()
    }

    /// The point `C(u)` (The NURBS Book A2.2 + A4.1). `u` is clamped to the
    /// domain. Degrees 1 to 5 run fixed-size, unrolled code that multiplies
    /// by stored reciprocal knot differences where A2.2 divides (so they may
    /// differ from [`basis_funs`] in the last bits).
    #[inline]
    #[must_use]
    pub fn point(&self, u: f64) -> P {
        let u = self.knots.clamp_param(u);
        let (a, b) = self.domain();
        if (u == a || u == b) && self.knots.is_clamped() {
            // A clamped curve interpolates its end control points (The NURBS
            // Book P3.4 / P4.3): exactly, as A2.2's divisions give them and
            // the stored reciprocals need not.
            return self.finish(self.points[if u == a { 0 } else { self.points.len() - 1 }]);
        }
        let span = span_of(&self.knots, u);
        self.point_in_span::<Plain>(span, u)
    }

    /// `C(u)` for a clamped `u` whose span is `span`.
    #[inline(always)]
    fn point_in_span<M: Madd>(&self, span: usize, u: f64) -> P {
        let p = self.degree();
        let k = self.knots.knots();
        let base = span - p;
        with_width!(p, [1, 2, 3, 4, 5], W => self.combine_fixed::<M, W>(base, &self.table.basis::<W>(span, u, k)), _ => {
            if p < STACK {
                let mut n = [0.0; STACK];
                basis_funs(span, u, p, k, &mut n);
                self.combine::<M>(base, &n[..=p])
            } else {
                let mut n = vec![0.0; p + 1];
                basis_funs(span, u, p, k, &mut n);
                self.combine::<M>(base, &n)
            }
        })
    }

    #[inline(always)]
    fn combine_fixed<M: Madd, const W: usize>(&self, base: usize, n: &[f64; W]) -> P {
        let pts: &[P::Homogeneous; W] =
            self.points[base..base + W].try_into().expect("slice of length W");
        let mut h = <P::Homogeneous as Vector>::ZERO;
        for j in 0..W {
            h = M::vmadd(pts[j], n[j], h);
        }
        self.finish(h)
    }

    #[inline(always)]
    fn combine<M: Madd>(&self, base: usize, n: &[f64]) -> P {
        let pts = &self.points[base..base + n.len()];
        let mut h = <P::Homogeneous as Vector>::ZERO;
        for (b, q) in n.iter().zip(pts) {
            h = M::vmadd(*q, *b, h);
        }
        self.finish(h)
    }

    /// Project the homogeneous sum of a point evaluation.
    #[inline(always)]
    fn finish(&self, h: P::Homogeneous) -> P {
        if self.rational {
            P::project(h)
        } else {
            P::numerator_of(h)
        }
    }

    /// The point and first derivative `(C(u), C'(u))` in one pass, without
    /// allocation (the hot path for tessellation and tracks).
    #[inline]
    #[must_use]
    pub fn point_and_derivative(&self, u: f64) -> (P, P) {
        let u = self.knots.clamp_param(u);
        let p = self.degree();
        let span = self.knots.find_span(u);
        let k = self.knots.knots();
        let base = span - p;
        with_width!(p, [1, 2, 3, 4, 5], W => self.combine_d1_fixed(base, basis_fixed_d1::<W>(span, u, k)), _ => {
            if p < STACK {
                let mut n0 = [0.0; STACK];
                let mut n1 = [0.0; STACK];
                basis_funs_d1(span, u, p, k, &mut n0, &mut n1);
                self.combine_d1(base, &n0[..=p], &n1[..=p])
            } else {
                let mut n0 = vec![0.0; p + 1];
                let mut n1 = vec![0.0; p + 1];
                basis_funs_d1(span, u, p, k, &mut n0, &mut n1);
                self.combine_d1(base, &n0, &n1)
            }
        })
    }

    #[inline(always)]
    fn combine_d1_fixed<const W: usize>(
        &self,
        base: usize,
        (n0, n1): ([f64; W], [f64; W]),
    ) -> (P, P) {
        let pts: &[P::Homogeneous; W] =
            self.points[base..base + W].try_into().expect("slice of length W");
        let mut h0 = <P::Homogeneous as Vector>::ZERO;
        let mut h1 = <P::Homogeneous as Vector>::ZERO;
        for j in 0..W {
            h0 += pts[j] * n0[j];
            h1 += pts[j] * n1[j];
        }
        self.finish_d1(h0, h1)
    }

    #[inline(always)]
    fn combine_d1(&self, base: usize, n0: &[f64], n1: &[f64]) -> (P, P) {
        let pts = &self.points[base..base + n0.len()];
        let mut h0 = <P::Homogeneous as Vector>::ZERO;
        let mut h1 = <P::Homogeneous as Vector>::ZERO;
        for ((a, b), q) in n0.iter().zip(n1).zip(pts) {
            h0 += *q * *a;
            h1 += *q * *b;
        }
        self.finish_d1(h0, h1)
    }

    /// The quotient rule on the homogeneous point and derivative.
    #[inline(always)]
    fn finish_d1(&self, h0: P::Homogeneous, h1: P::Homogeneous) -> (P, P) {
        if self.rational {
            let w = P::weight_of(h0);
            let inv = 1.0 / w;
            let c = P::numerator_of(h0) * inv;
            let d = (P::numerator_of(h1) - c * P::weight_of(h1)) * inv;
            (c, d)
        } else {
            (P::numerator_of(h0), P::numerator_of(h1))
        }
    }

    /// `C(u)` and its derivatives up to order `d`: `out[k] = C^{(k)}(u)`
    /// (The NURBS Book A3.2 on the homogeneous curve, then A4.2 for the
    /// rational quotient).
    #[must_use]
    pub fn derivatives(&self, u: f64, d: usize) -> Vec<P> {
        let mut ws = CurveWorkspace::default();
        let mut out = vec![P::ZERO; d + 1];
        self.derivatives_into(u, d, &mut ws, &mut out);
        out
    }

    /// As [`NurbsCurve::derivatives`], into caller-owned `out` (length `d + 1`)
    /// reusing the buffers in `ws`.
    ///
    /// # Panics
    /// If `out.len() < d + 1`.
    pub fn derivatives_into(
        &self,
        u: f64,
        d: usize,
        ws: &mut CurveWorkspace<P::Homogeneous>,
        out: &mut [P],
    ) {
        let u = self.knots.clamp_param(u);
        let p = self.degree();
        let span = self.knots.find_span(u);
        let w = p + 1;
        ws.ders.clear();
        ws.ders.resize((d + 1) * w, 0.0);
        ders_basis_funs_into(span, u, p, d, self.knots.knots(), &mut ws.basis, &mut ws.ders);
        // Homogeneous derivatives A^{(k)} and w^{(k)}.
        ws.hders.clear();
        ws.hders.resize(d + 1, <P::Homogeneous as Vector>::ZERO);
        for k in 0..=d.min(p) {
            let mut h = <P::Homogeneous as Vector>::ZERO;
            for j in 0..=p {
                h += self.points[span - p + j] * ws.ders[k * w + j];
            }
            ws.hders[k] = h;
        }
        rational_derivatives::<P>(&ws.hders, &mut out[..=d]);
    }

    /// The unit tangent at `u`. Where `C'(u)` vanishes (a cusp from coincident
    /// control points) the first non-vanishing higher derivative gives the
    /// direction; a curve collapsed to a point answers the zero vector.
    #[must_use]
    pub fn tangent(&self, u: f64) -> P {
        let (_, d1) = self.point_and_derivative(u);
        // The size scale of the p + 1 control points that shape the curve at
        // u (local support): O(p) per call, not O(n).
        let span = self.knots.find_span(self.knots.clamp_param(u));
        let p = self.degree();
        let mut scale: f64 = 1.0;
        for h in &self.points[span - p..=span] {
            let c = P::project(*h);
            for i in 0..P::DIM {
                scale = scale.max(c.coord(i).abs());
            }
        }
        let len = d1.norm();
        if len > 1e-12 * scale {
            return d1 * (1.0 / len);
        }
        let ders = self.derivatives(u, self.degree());
        for d in ders.iter().skip(2) {
            let l = d.norm();
            if l > 1e-12 * scale {
                return *d * (1.0 / l);
            }
        }
        P::ZERO
    }

    /// The curvature `κ(u) = |C' × C''| / |C'|³` (unsigned, any dimension).
    /// Zero where the speed vanishes. Without allocation for degree < 32
    /// (A2.3 to order 2 on stack buffers); the same values as
    /// [`NurbsCurve::derivatives`] gives, bit for bit.
    #[must_use]
    pub fn curvature(&self, u: f64) -> f64 {
        let [_, d1, d2] = self.derivatives2(u);
        let s2 = d1.dot(d1);
        if s2 <= 0.0 {
            return 0.0;
        }
        let cross2 = (s2 * d2.dot(d2) - d1.dot(d2).powi(2)).max(0.0);
        cross2.sqrt() / (s2 * s2.sqrt())
    }

    /// `[C(u), C'(u), C''(u)]`: [`NurbsCurve::derivatives_into`] to order 2,
    /// with the A2.3 buffers on the stack for degree < 32 (two sizes, so that
    /// low degrees clear little) and a workspace above.
    fn derivatives2(&self, u: f64) -> [P; 3] {
        let p = self.degree();
        if p < 8 {
            self.derivatives2_on_stack::<8>(u)
        } else if p < STACK {
            self.derivatives2_on_stack::<STACK>(u)
        } else {
            let d = self.derivatives(u, 2);
            [d[0], d[1], d[2]]
        }
    }

    /// [`NurbsCurve::derivatives2`] for degree `p < W`: the same operations,
    /// in the same order, as [`NurbsCurve::derivatives_into`].
    fn derivatives2_on_stack<const W: usize>(&self, u: f64) -> [P; 3] {
        let u = self.knots.clamp_param(u);
        let p = self.degree();
        let span = self.knots.find_span(u);
        let w = p + 1;
        let mut ndu = [[0.0; W]; W];
        let mut a = [[0.0; W]; 2];
        let (mut left, mut right) = ([0.0; W], [0.0; W]);
        let mut ders = [[0.0; W]; 3];
        ders_basis_funs_in(
            span,
            u,
            p,
            2,
            self.knots.knots(),
            BasisBuffers {
                ndu: ndu.as_flattened_mut(),
                a: a.as_flattened_mut(),
                left: &mut left,
                right: &mut right,
            },
            ders.as_flattened_mut(),
        );
        let ders = ders.as_flattened();
        let mut h = [<P::Homogeneous as Vector>::ZERO; 3];
        for (k, hk) in h.iter_mut().enumerate().take(2.min(p) + 1) {
            let mut sum = <P::Homogeneous as Vector>::ZERO;
            for j in 0..=p {
                sum += self.points[span - p + j] * ders[k * w + j];
            }
            *hk = sum;
        }
        let mut out = [P::ZERO; 3];
        rational_derivatives::<P>(&h, &mut out);
        out
    }

    /// Evaluate many parameters into `out` (same length as `params`), at the
    /// [`simd::level`] in force.
    ///
    /// Degrees 1 to 5 evaluate each span as a Bézier segment (Bézier
    /// extraction: The NURBS Book §5.3 and A5.6; Borden, Scott, Evans &
    /// Hughes 2011), its homogeneous control points computed by knot
    /// insertion and then summed with the Bernstein polynomials of the local
    /// parameter `t = (u − u_s)/(u_{s+1} − u_s)`: no division but the final
    /// projection. A run of sorted parameters extracts each span on entering
    /// it; unsorted parameters extract the whole curve once when the batch
    /// holds at least 16 parameters per span, and otherwise take the
    /// pointwise path of [`NurbsCurve::point`]. Spans are those of
    /// [`KnotVector::find_span`], and `u` is clamped, as in `point`. Higher
    /// degrees take the pointwise path.
    ///
    /// With AVX2 + FMA the sums are fused multiply–adds (see
    /// [`crate::simd`]). Either way the points may differ from
    /// [`NurbsCurve::point`] by rounding: every Bézier point is a convex
    /// combination of `p + 1` control points and every point a convex
    /// combination of `p + 1` Bézier points, and the property tests bound the
    /// difference per coordinate by `64 ε (p + 1) ρ (|C(u)| + s)`, `ε = 2⁻⁵²`,
    /// `s` the curve's [`scale`](NurbsCurve::scale) and `ρ` the ratio of its
    /// largest to its smallest weight (1 for a B-spline), for degrees 1 to 7,
    /// rational and not, at knots and between, spans varying 1000 : 1.
    ///
    /// # Panics
    /// If `out.len() != params.len()`.
    pub fn points_into(&self, params: &[f64], out: &mut [P]) {
        assert_eq!(params.len(), out.len(), "points_into: params and out differ in length");
        simd::dispatch(Points { curve: self, params, out });
    }

    /// [`NurbsCurve::points_into`] with the multiply–adds of `M`.
    #[inline(always)]
    fn points_into_with<M: Madd>(&self, params: &[f64], out: &mut [P]) {
        with_width!(
            self.degree(),
            [1, 2, 3, 4, 5],
            W => self.points_bezier::<M, W>(params, out),
            _ => self.points_pointwise::<M>(params, out),
        );
    }

    /// Whether `params` is sorted (a NaN anywhere makes it unsorted).
    #[inline(always)]
    fn is_sorted(params: &[f64]) -> bool {
        params.windows(2).all(|w| w[0] <= w[1])
    }

    /// [`NurbsCurve::points_into`] for degree `W - 1` by Bézier segments.
    #[inline(always)]
    fn points_bezier<M: Madd, const W: usize>(&self, params: &[f64], out: &mut [P]) {
        // Sorted runs (sampling in order) keep the segment of the previous
        // parameter while it holds: for a clamped `u`, a span `s` with
        // `u_s <= u < u_{s+1}` is exactly what `find_span` answers.
        const RUN: usize = 256;
        // Unsorted parameters per span above which extracting every span
        // once costs less than the pointwise path.
        const WHOLE: usize = 16;
        let k = self.knots.knots();
        let p = W - 1;
        let spans = self.points.len() - p;
        let use_whole = params.len() >= WHOLE * spans;
        let mut whole: Option<Vec<Segment<P::Homogeneous, W>>> = None;
        let mut span = usize::MAX;
        let mut seg = Segment::<P::Homogeneous, W>::empty(0.0);
        for (out, params) in out.chunks_mut(RUN).zip(params.chunks(RUN)) {
            if Self::is_sorted(params) {
                for (o, &u) in out.iter_mut().zip(params) {
                    let u = self.knots.clamp_param(u);
                    if span == usize::MAX || !(k[span] <= u && u < k[span + 1]) {
                        let s = span_of(&self.knots, u);
                        if s != span {
                            span = s;
                            seg = Segment::extract(k, &self.points, s);
                        }
                    }
                    *o = self.finish(seg.eval::<M>(u));
                }
            } else if use_whole {
                let segs = whole.get_or_insert_with(|| {
                    (p..p + spans)
                        .map(|s| {
                            if k[s] < k[s + 1] {
                                Segment::extract(k, &self.points, s)
                            } else {
                                Segment::empty(k[s])
                            }
                        })
                        .collect()
                });
                for (o, &u) in out.iter_mut().zip(params) {
                    let u = self.knots.clamp_param(u);
                    *o = self.finish(segs[span_of(&self.knots, u) - p].eval::<M>(u));
                }
            } else {
                self.points_unsorted::<M>(params, out);
            }
        }
    }

    /// [`NurbsCurve::points_into`] point by point, as [`NurbsCurve::point`]
    /// evaluates (the degrees without Bézier segments).
    #[inline(always)]
    fn points_pointwise<M: Madd>(&self, params: &[f64], out: &mut [P]) {
        // As in `points_bezier`, sorted runs try the previous span first.
        const RUN: usize = 256;
        let k = self.knots.knots();
        let mut span = self.degree();
        for (out, params) in out.chunks_mut(RUN).zip(params.chunks(RUN)) {
            if Self::is_sorted(params) {
                for (o, &u) in out.iter_mut().zip(params) {
                    let u = self.knots.clamp_param(u);
                    if !(k[span] <= u && u < k[span + 1]) {
                        span = self.knots.find_span(u);
                    }
                    *o = self.point_in_span::<M>(span, u);
                }
            } else {
                self.points_unsorted::<M>(params, out);
            }
        }
    }

    /// Unsorted parameters point by point. The span hint of sorted runs
    /// would chain every search to the one before, so there is none; two
    /// parameters at a time, so that their independent work overlaps.
    #[inline(always)]
    fn points_unsorted<M: Madd>(&self, params: &[f64], out: &mut [P]) {
        let mut oc = out.chunks_exact_mut(2);
        let mut pc = params.chunks_exact(2);
        for (o, u) in (&mut oc).zip(&mut pc) {
            let u0 = self.knots.clamp_param(u[0]);
            let u1 = self.knots.clamp_param(u[1]);
            let s0 = span_of(&self.knots, u0);
            let s1 = span_of(&self.knots, u1);
            o[0] = self.point_in_span::<M>(s0, u0);
            o[1] = self.point_in_span::<M>(s1, u1);
        }
        for (o, &u) in oc.into_remainder().iter_mut().zip(pc.remainder()) {
            let u = self.knots.clamp_param(u);
            *o = self.point_in_span::<M>(span_of(&self.knots, u), u);
        }
    }
    /// A size scale of the control polygon (largest coordinate magnitude, at least 1),
    /// used to make tolerances relative.
    #[must_use]
    pub fn scale(&self) -> f64 {
        let mut s: f64 = 1.0;
        for h in &self.points {
            let c = P::project(*h);
            for i in 0..P::DIM {
                s = s.max(c.coord(i).abs());
            }
        }
        s
    }

    /// Map the control points by `f`. For an affine map this maps the curve
    /// exactly (affine invariance); weights are kept.
    ///
    /// # Errors
    /// [`CurveError::PointNotFinite`] when `f` produces a non-finite point.
    pub fn map_points(&self, f: impl Fn(P) -> P) -> Result<Self, CurveError> {
        let pts: Vec<P> = self.points.iter().map(|h| f(P::project(*h))).collect();
        Self::with_knot_vector(self.knots.clone(), pts, Some(self.to_weights()))
    }
}

/// Rational derivatives from homogeneous ones (The NURBS Book A4.2):
/// `C^{(k)} = (A^{(k)} - Σ_{i=1..k} C(k,i) w^{(i)} C^{(k-i)}) / w`.
pub(crate) fn rational_derivatives<P: ControlPoint>(h: &[P::Homogeneous], out: &mut [P]) {
    let w0 = P::weight_of(h[0]);
    for k in 0..h.len() {
        let mut v = P::numerator_of(h[k]);
        for i in 1..=k {
            v = v - out[k - i] * (binomial(k, i) * P::weight_of(h[i]));
        }
        out[k] = v * (1.0 / w0);
    }
}

/// Reusable buffers for [`NurbsCurve::derivatives_into`]; `H` is the
/// homogeneous point type (`DVec3` for 2-D curves, `DVec4` for 3-D).
#[derive(Debug, Clone)]
pub struct CurveWorkspace<H> {
    basis: BasisWorkspace,
    ders: Vec<f64>,
    hders: Vec<H>,
}

impl<H> Default for CurveWorkspace<H> {
    fn default() -> Self {
        Self { basis: BasisWorkspace::default(), ders: Vec::new(), hders: Vec::new() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{circle, ellipse};

    #[test]
    fn nurbs_book_example_2_3_curve_point() {
        let pts: Vec<DVec3> =
            (0..8).map(|i| DVec3::new(i as f64, (i * i) as f64 * 0.5, (i % 3) as f64)).collect();
        let c = NurbsCurve3::new(
            2,
            vec![0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.],
            pts.clone(),
            None,
        )
        .unwrap();
        let expect = pts[2] * (1.0 / 8.0) + pts[3] * (6.0 / 8.0) + pts[4] * (1.0 / 8.0);
        assert!((c.point(2.5) - expect).length() < 1e-14, "{:?} vs {expect:?}", c.point(2.5));
        // Example 2.4: derivatives of the span's basis at 5/2 are -1/2, 0, 1/2.
        let (_, d) = c.point_and_derivative(2.5);
        let expect_d = pts[2] * -0.5 + pts[4] * 0.5;
        assert!((d - expect_d).length() < 1e-14, "{d:?} vs {expect_d:?}");
        // The domain end evaluates to the last control point (clamped).
        assert!((c.point(5.0) - pts[7]).length() < 1e-15);
    }

    #[test]
    fn circle_curvature_is_inverse_radius() {
        for &r in &[0.5, 2.0, 10.0] {
            let c = circle(DVec2::ZERO, DVec2::X, DVec2::Y, r).unwrap();
            for i in 0..=100 {
                let u = i as f64 / 100.0;
                let k = c.curvature(u);
                assert!((k - 1.0 / r).abs() < 1e-12 / r, "r={r} u={u}: κ={k}");
                // The tangent is perpendicular to the radius.
                assert!(c.tangent(u).dot(c.point(u)).abs() < 1e-12 * r);
            }
        }
    }

    #[test]
    fn ellipse_curvature_at_the_vertices() {
        let (a, b) = (3.0, 1.5);
        let e = ellipse(DVec2::ZERO, DVec2::X, DVec2::Y, a, b).unwrap();
        // u = 0 is (a, 0); u = 0.25 is (0, b) (four equal 90° segments).
        assert!((e.curvature(0.0) - a / (b * b)).abs() < 1e-12);
        assert!((e.curvature(0.25) - b / (a * a)).abs() < 1e-12);
    }

    #[test]
    fn higher_derivatives_match_finite_differences() {
        let c = NurbsCurve3::new(
            4,
            vec![0., 0., 0., 0., 0., 0.3, 0.6, 0.6, 1., 1., 1., 1., 1.],
            (0..8)
                .map(|i| DVec3::new(i as f64, ((i * 7) % 5) as f64, ((i * 3) % 4) as f64))
                .collect(),
            Some(vec![1.0, 2.0, 0.5, 1.5, 1.0, 3.0, 0.8, 1.0]),
        )
        .unwrap();
        let h = 1e-5;
        for &u in &[0.1, 0.45, 0.8] {
            let d = c.derivatives(u, 4);
            let dp = c.derivatives(u + h, 3);
            let dm = c.derivatives(u - h, 3);
            for k in 1..=4 {
                let fd = (dp[k - 1] - dm[k - 1]) / (2.0 * h);
                let rel = (fd - d[k]).length() / d[k].length().max(1.0);
                assert!(rel < 1e-5, "order {k} at u={u}: fd {fd:?} vs {:?}", d[k]);
            }
            let (p, d1) = c.point_and_derivative(u);
            assert!((p - d[0]).length() < 1e-13 && (d1 - d[1]).length() < 1e-11);
        }
    }

    #[test]
    fn tangent_at_a_cusp_uses_higher_derivatives() {
        // This cubic Bezier has C'(0.5) = 0 and C''(0.5) = (0, -12): a cusp.
        let c = NurbsCurve2::clamped_uniform(
            3,
            vec![DVec2::ZERO, DVec2::new(2.0, 2.0), DVec2::new(0.0, 2.0), DVec2::new(2.0, 0.0)],
        )
        .unwrap();
        assert!(c.point_and_derivative(0.5).1.length() < 1e-14);
        let t = c.tangent(0.5);
        assert!((t - DVec2::new(0.0, -1.0)).length() < 1e-12, "{t:?}");
        let collapsed = NurbsCurve2::clamped_uniform(1, vec![DVec2::ONE, DVec2::ONE]).unwrap();
        assert_eq!(collapsed.tangent(0.3), DVec2::ZERO);
        assert_eq!(collapsed.curvature(0.3), 0.0);
    }

    /// `curvature` (stack A2.3 below degree 32) and `tangent` (the span's
    /// `p + 1` points as scale) against the allocating
    /// [`NurbsCurve::derivatives`] on random rational curves of degrees 1 to
    /// 9 and 31 to 33 (both stack sizes and the workspace fallback).
    #[test]
    fn tangent_and_curvature_match_the_allocating_derivatives() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for p in (1..=9).chain(31..=33) {
            let n = p + 1 + (next() * 6.0) as usize;
            let pts: Vec<DVec3> = (0..n)
                .map(|_| DVec3::new(next() * 10.0 - 5.0, next() * 10.0 - 5.0, next() * 10.0 - 5.0))
                .collect();
            let w: Vec<f64> = (0..n).map(|_| 0.5 + next() * 1.5).collect();
            let mut knots = vec![0.0; p + 1];
            let mut t = 0.0;
            for _ in 0..n - p - 1 {
                t += 0.1 + next();
                knots.push(t);
            }
            knots.extend(std::iter::repeat_n(t + 0.1 + next(), p + 1));
            let c = NurbsCurve3::new(p, knots, pts, Some(w)).unwrap();
            let (a, b) = c.domain();
            for i in 0..=40 {
                let u = a + (b - a) * (i as f64 / 40.0);
                let d = c.derivatives(u, 2);
                let s2 = d[1].dot(d[1]);
                let cross2 = (s2 * d[2].dot(d[2]) - d[1].dot(d[2]).powi(2)).max(0.0);
                let kappa = cross2.sqrt() / (s2 * s2.sqrt());
                let got = c.curvature(u);
                assert!(
                    (got - kappa).abs() <= 1e-12 * kappa.max(1.0),
                    "p={p} u={u}: curvature {got} vs {kappa}"
                );
                let t = c.tangent(u);
                let expect = d[1] / d[1].length();
                assert!((t - expect).length() < 1e-12, "p={p} u={u}: tangent {t} vs {expect}");
            }
        }
    }
}
