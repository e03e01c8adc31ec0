//! Bézier extraction: one knot span of a B-spline as a Bézier segment, for
//! the curve batches ([`NurbsCurve::points_into`](super::NurbsCurve::points_into)).
//!
//! On a non-empty span `[u_s, u_{s+1})` a degree-`p` B-spline is one
//! polynomial piece, a Bézier curve whose control points are what knot
//! insertion gives when `u_s` and `u_{s+1}` are raised to multiplicity `p`
//! (The NURBS Book §5.3, A5.6 `DecomposeCurve`; Borden, Scott, Evans &
//! Hughes 2011 write the same map as a per-span extraction operator). Here
//! they are the blossoms (polar forms) `b_i = f(u_s^{p-i}, u_{s+1}^i)`,
//! each one de Boor triangle (The NURBS Book eq. 5.10 with the inserted
//! parameter taking the values `u_s` or `u_{s+1}`). Every coefficient of that
//! triangle, `α = (t − u_i)/(u_{i+p+1−r} − u_i)` with `t ∈ {u_s, u_{s+1}}`, lies
//! in `[0, 1]`, so each `b_i` is a convex combination of the span's `p + 1`
//! homogeneous control points.
//!
//! A point is then `Σ B_{i,p}(t) b_i` with `t = (u − u_s)/(u_{s+1} − u_s)`
//! and the Bernstein polynomials `B_{i,p}(t) = C(p, i) tⁱ (1 − t)^{p−i}`:
//! no division, `p + 1` non-negative terms, each sum a multiply–add of the
//! [`Madd`] in force. The result agrees with A2.2 + A4.1 up to rounding (the
//! bound is stated and tested at
//! [`NurbsCurve::points_into`](super::NurbsCurve::points_into)).

use crate::math::Vector;
use crate::simd::Madd;
use glam::DVec4;

/// Span `s` of a curve of degree `W - 1` as a Bézier segment.
#[derive(Clone, Copy)]
pub(super) struct Segment<H, const W: usize> {
    /// The homogeneous Bézier control points `b_0 ..= b_p`.
    b: [H; W],
    /// `u_s`.
    start: f64,
    /// `u_{s+1}`.
    end: f64,
    /// `1 / (u_{s+1} − u_s)`.
    inv_len: f64,
}

impl<H: Vector, const W: usize> Segment<H, W> {
    /// The segment of the non-empty span `s` (`u_s < u_{s+1}`, as
    /// [`KnotVector::find_span`](super::KnotVector::find_span) answers) of
    /// the curve with knots `k` and homogeneous control points `pts`.
    #[inline(always)]
    pub(super) fn extract(k: &[f64], pts: &[H], s: usize) -> Self {
        let p = W - 1;
        let (a, b) = (k[s], k[s + 1]);
        let local: [H; W] = pts[s - p..=s].try_into().expect("slice of length W");
        Self { b: blossoms(k, local, s), start: a, end: b, inv_len: 1.0 / (b - a) }
    }

    /// A segment that no parameter reaches (for an empty span).
    pub(super) fn empty(start: f64) -> Self {
        Self { b: [H::ZERO; W], start, end: start, inv_len: 0.0 }
    }

    /// The homogeneous point at `u` in `[u_s, u_{s+1}]`: the Bernstein sum.
    #[inline(always)]
    pub(super) fn eval<M: Madd>(&self, u: f64) -> H {
        let p = W - 1;
        // t = 0 exactly at u_s; the product rounds, so u_{s+1} is set to 1
        // (and the point there is b_p exactly).
        let t = if u < self.end { ((u - self.start) * self.inv_len).min(1.0) } else { 1.0 };
        let s = 1.0 - t;
        let (mut tp, mut sp) = ([1.0; W], [1.0; W]);
        for i in 1..W {
            tp[i] = tp[i - 1] * t;
            sp[i] = sp[i - 1] * s;
        }
        // C(p, i), exact in f64 for these degrees.
        let mut c = 1.0;
        let mut h = H::ZERO;
        for i in 0..W {
            h = M::vmadd(self.b[i], c * tp[i] * sp[p - i], h);
            c = c * (p - i) as f64 / (i + 1) as f64;
        }
        h
    }
}

/// The Bézier control points `b_i = f(u_{s+1}^i, u_s^{p-i})` of the
/// non-empty span `s` of degree `W - 1` with knots `k`, from the span's
/// `W` control points `local` (`P_{s-p} ..= P_s`): de Boor triangles
/// (The NURBS Book eq. 5.10), every coefficient in `[0, 1]`.
#[inline(always)]
fn blossoms<H: Vector, const W: usize>(k: &[f64], local: [H; W], s: usize) -> [H; W] {
    let p = W - 1;
    let (a, b) = (k[s], k[s + 1]);
    // The knots u_{s-p+1} ..= u_{s+p}; `win[p - 1 + i]` is u_{s+i}.
    let win = &k[s + 1 - p..=s + p];
    // Level r of the triangle, row j (r <= j <= p) blends point j - 1 and
    // j of level r - 1 with α = (t − u_{s−p+j}) / (u_{s+1+j−r} − u_{s−p+j})
    // (eq. 5.10). Both α for t = u_s and t = u_{s+1}, computed once.
    let mut alpha_a = [[0.0; W]; W];
    let mut alpha_b = [[0.0; W]; W];
    for r in 1..W {
        for j in r..W {
            let lo = win[j - 1];
            let hi = win[p + j - r];
            // Divisions, not a reciprocal: at a clamped end `hi` is
            // `u_{s+1}`, and α is then exactly 1.
            alpha_a[r][j] = (a - lo) / (hi - lo);
            alpha_b[r][j] = (b - lo) / (hi - lo);
        }
    }
    let mut out = [H::ZERO; W];
    for (i, o) in out.iter_mut().enumerate() {
        // b_i = f(u_{s+1}^i, u_s^{p-i}): the blossom is symmetric, so
        // the i values u_{s+1} come first.
        let mut d = local;
        for r in 1..W {
            let alpha = if r <= i { &alpha_b[r] } else { &alpha_a[r] };
            for j in (r..W).rev() {
                d[j] = d[j - 1] * (1.0 - alpha[j]) + d[j] * alpha[j];
            }
        }
        *o = d[p];
    }
    out
}

/// The extraction operator of the non-empty span `s` of degree `W - 1`
/// (`W <= 4`) with knots `k` (Borden, Scott, Evans & Hughes 2011): the
/// matrix `C` with `b_i = Σ_j C[i][j] P_{s-p+j}` for the Bézier control
/// points of [`blossoms`]. Its entries are non-negative and its rows sum
/// to one (up to rounding): each `b_i` is a convex combination. It is the
/// triangle of [`blossoms`] run on the unit vectors, so one `DVec4` lane
/// per column.
pub(crate) fn extraction_operator<const W: usize>(k: &[f64], s: usize) -> [[f64; W]; W] {
    const AXES: [DVec4; 4] = [DVec4::X, DVec4::Y, DVec4::Z, DVec4::W];
    const { assert!(W <= 4, "extraction_operator: degree above 3") };
    let b = blossoms::<DVec4, W>(k, std::array::from_fn(|j| AXES[j]), s);
    std::array::from_fn(|i| std::array::from_fn(|j| b[i][j]))
}

#[cfg(test)]
mod tests {
    //! [`NurbsCurve::points_into`](super::super::NurbsCurve::points_into)
    //! (Bézier segments, the pointwise fallback) and
    //! [`NurbsCurve::point`](super::super::NurbsCurve::point) (reciprocal
    //! table) against A2.2 + A4.1 evaluated here with `basis_funs`.
    use crate::curve::test_support::{clamped_knots, knot_edges};
    use crate::curve::{basis_funs, NurbsCurve3};
    use crate::rng::SplitMix64;
    use crate::simd::{with_level, SimdLevel};
    use glam::DVec3;
    use proptest::prelude::*;

    /// A2.2 (dividing) + A4.1 at `u`, projected.
    fn reference(c: &NurbsCurve3, u: f64) -> DVec3 {
        let kv = c.knot_vector();
        let p = c.degree();
        let u = kv.clamp_param(u);
        let s = kv.find_span(u);
        let mut n = vec![0.0; p + 1];
        basis_funs(s, u, p, kv.knots(), &mut n);
        let h = c.homogeneous_points()[s - p..=s]
            .iter()
            .zip(&n)
            .fold(glam::DVec4::ZERO, |acc, (q, b)| acc + *q * *b);
        h.truncate() / h.w
    }

    /// The bound of `points_into`: `64 ε (p + 1) ρ (|C| + s)` per coordinate.
    fn check(c: &NurbsCurve3, u: f64, got: DVec3) -> Result<(), TestCaseError> {
        let want = reference(c, u);
        let w = c.to_weights();
        let rho =
            w.iter().copied().fold(0.0, f64::max) / w.iter().copied().fold(f64::MAX, f64::min);
        let tol = 64.0
            * f64::EPSILON
            * (c.degree() + 1) as f64
            * rho
            * (want.abs().max_element() + c.scale());
        let err = (got - want).abs().max_element();
        prop_assert!(
            err <= tol,
            "p = {}, u = {u}: {got} vs {want} (error {err:e}, bound {tol:e})",
            c.degree()
        );
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        #[test]
        fn batches_and_points_match_a22_a41(
            p in 1usize..=7,
            gaps in proptest::collection::vec(prop_oneof![0.001f64..0.01, 0.1f64..1.0], 0..12),
            mults in proptest::collection::vec(1usize..=7, 12),
            rational in any::<bool>(),
            lo in -1e3f64..1e3,
            width in prop_oneof![1e-3f64..1.0, 1.0f64..1e4],
            seed in any::<u64>(),
        ) {
            let gaps = if gaps.is_empty() { vec![1.0] } else { gaps };
            let kv = clamped_knots(p, &gaps, &mults, lo, width);
            let n = kv.len() - p - 1;
            let mut rng = SplitMix64::new(seed);
            let pts: Vec<DVec3> = (0..n)
                .map(|_| DVec3::new(rng.f64_in(-100.0, 100.0), rng.f64_in(-100.0, 100.0), rng.f64_in(-1.0, 1.0)))
                .collect();
            let w = rational.then(|| (0..n).map(|_| rng.f64_in(0.2, 5.0)).collect());
            let c = NurbsCurve3::new(p, kv.clone(), pts, w).unwrap();
            let (a, b) = c.domain();
            let spans = n - p;
            // Every knot, its neighbours, outside the domain, NaN, and
            // parameters between: enough for the whole-curve extraction
            // (16 per span), and a short batch for the pointwise path.
            let mut random = knot_edges(&kv);
            while random.len() < 16 * spans + 40 {
                random.push(rng.f64_in(a, b));
            }
            for i in (1..random.len()).rev() {
                random.swap(i, rng.usize_below(i + 1));
            }
            let short: Vec<f64> = random[..random.len().min(8 * spans).max(3)].to_vec();
            let mut sorted = random.clone();
            sorted.sort_by(f64::total_cmp);
            for level in [SimdLevel::Scalar, SimdLevel::Avx2Fma] {
                for us in [&random, &short, &sorted] {
                    let mut out = vec![DVec3::ZERO; us.len()];
                    with_level(level, || c.points_into(us, &mut out));
                    for (&u, &got) in us.iter().zip(&out) {
                        check(&c, u, got)?;
                    }
                }
            }
            for &u in &random {
                check(&c, u, c.point(u))?;
            }
        }
    }

    /// The domain ends of a clamped curve are its end control points,
    /// exactly, in every batch path, and sorted and unsorted batches agree
    /// with each other where they take the same segments.
    #[test]
    fn clamped_ends_are_exact() {
        let pts: Vec<DVec3> = (0..9)
            .map(|i| DVec3::new(f64::from(i), f64::from(i * i % 5), f64::from(i % 3)))
            .collect();
        for p in 1..=5 {
            let w: Vec<f64> = (0..9).map(|i| 0.5 + f64::from(i % 4) * 0.5).collect();
            let c = NurbsCurve3::clamped_uniform(p, pts.clone()).unwrap();
            let r = NurbsCurve3::new(p, c.knots().to_vec(), pts.clone(), Some(w)).unwrap();
            for c in [c, r] {
                let (a, b) = c.domain();
                let sorted = [a, a, b, b];
                let mut us: Vec<f64> = [b, a].repeat(200);
                us.push(0.5);
                for params in [&sorted[..], &us[..]] {
                    let mut out = vec![DVec3::ZERO; params.len()];
                    c.points_into(params, &mut out);
                    for (&u, &o) in params.iter().zip(&out) {
                        let end = if u == a {
                            pts[0]
                        } else if u == b {
                            pts[8]
                        } else {
                            continue;
                        };
                        // A B-spline exactly; a NURBS up to the rounding of w·P / w.
                        let tol = if c.is_rational() { 2.0 * f64::EPSILON * 8.0 } else { 0.0 };
                        assert!(
                            (o - end).abs().max_element() <= tol,
                            "p = {p}, u = {u}: {o} vs {end}"
                        );
                    }
                }
            }
        }
    }
}
