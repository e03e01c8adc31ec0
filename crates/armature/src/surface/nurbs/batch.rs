//! Batches of scattered points on a [`NurbsSurface`]: Bézier patches.
//!
//! On every non-empty knot-span rectangle `[u_s, u_{s+1}) × [v_t, v_{t+1})`
//! a tensor-product B-spline of degrees `(p, q)` is one polynomial piece, a
//! rational Bézier patch. Its homogeneous control points are
//! `B = C_s · P · D_tᵀ`, where `P` is the rectangle's `(p + 1) × (q + 1)`
//! block of the net and `C_s`, `D_t` are the extraction operators of the
//! two spans (Bézier extraction: The NURBS Book §5.3, A5.7
//! `DecomposeSurface`; Borden, Scott, Evans & Hughes 2011), whose entries
//! are non-negative and whose rows sum to one. A point is then the
//! Bernstein sum `Σ_k Σ_l B_{k,p}(s) B_{l,q}(t) B_{kl}` of the local
//! parameters `s = (u − u_s)/(u_{s+1} − u_s)`, `t` likewise: no basis
//! triangle and no division but the projection. The binomial factors
//! `C(p, k) C(q, l)` of the Bernstein polynomials are folded into the
//! patch points, so the basis is `sᵏ(1 − s)^{p−k}`.
//!
//! The patches cost `(p + 1)(q + 1)(p + q + 2)` homogeneous multiply–adds
//! each and `(p + 1)(q + 1)` homogeneous points of memory, so
//! [`NurbsSurface::points_into`] builds them only for a batch of at least
//! [`PER_PATCH`] points per span rectangle, empty ones included (their
//! memory, 32 bytes a point for bicubic patches, then stays below the
//! batch's own 40) and evaluates shorter batches point by point.

use super::{NurbsSurface, FIXED_DEGREE};
use crate::curve::{extraction_operator, table_bucket, with_width, KnotVector};
use crate::simd::{self, Kernel, Madd};
use glam::{DVec2, DVec3};

/// Points per span rectangle from which a batch builds every Bézier patch.
const PER_PATCH: usize = 16;

/// A batch of scattered points, run by [`simd::dispatch`].
struct Points<'a> {
    s: &'a NurbsSurface,
    uv: &'a [DVec2],
    out: &'a mut [DVec3],
}

impl Kernel for Points<'_> {
    type Output = ();

    #[inline(always)]
    fn run<M: Madd>(self) {
        let s = self.s;
        with_width!(s.degree_u(), [1, 2, 3], WU => with_width!(
            s.degree_v(),
            [1, 2, 3],
            WV => s.points_bezier::<M, WU, WV>(self.uv, self.out),
            // `points_into` dispatches only the degrees above.
            _ => s.points_pointwise(self.uv, self.out),
        ), _ => s.points_pointwise(self.uv, self.out));
    }
}

/// The knot spans of one direction and a bucket table that finds them.
///
/// The buckets are those of [`KnotVector::find_span`]'s table for long knot
/// vectors (the same monotone `bucket(u) = min(⌊(u − a)·scale⌋, M − 1)`),
/// but each holds the answer rather than a count to finish: `lo`, the last
/// non-empty span that starts in a bucket below it (at most the span of
/// every `u` in the bucket), and, when exactly one non-empty span starts
/// inside it, that span `hi` and its start `split`. The span of `u` is
/// then `hi` if `u >= split`, else `lo`, without a branch or a loop; a
/// bucket where several spans start walks forward over the span ends from
/// `lo`. Either way the answer is the span `s` with `u_s <= u < u_{s+1}`,
/// `find_span`'s (the last non-empty span at the domain end). With four
/// buckets per span on evenly spread knots no bucket walks.
struct Locator {
    /// The domain `[a, b]`.
    a: f64,
    b: f64,
    scale: f64,
    buckets: Vec<Bucket>,
    /// Spans `p ..= n`, indexed from 0.
    spans: Vec<SpanInfo>,
    /// The last non-empty span.
    last: usize,
}

/// `u_s`, `u_{s+1}` and `1 / (u_{s+1} − u_s)` (zero for an empty span).
#[derive(Clone, Copy)]
struct SpanInfo {
    start: f64,
    end: f64,
    inv_len: f64,
}

/// One bucket of a [`Locator`].
#[derive(Clone, Copy)]
struct Bucket {
    /// Where span `hi` starts: +∞ when no span starts in the bucket, NaN
    /// when several do (the walk).
    split: f64,
    lo: u32,
    hi: u32,
}

impl Locator {
    /// Buckets per non-empty span.
    const PER_SPAN: usize = 4;

    fn new(kv: &KnotVector) -> Self {
        let (k, p) = (kv.knots(), kv.degree());
        let spans = p..kv.num_control_points();
        let spans: Vec<SpanInfo> = spans
            .map(|s| {
                let (start, end) = (k[s], k[s + 1]);
                SpanInfo {
                    start,
                    end,
                    inv_len: if start < end { 1.0 / (end - start) } else { 0.0 },
                }
            })
            .collect();
        let nonempty: Vec<usize> = (0..spans.len()).filter(|&i| spans[i].inv_len > 0.0).collect();
        let (a, b) = kv.domain();
        let m = (Self::PER_SPAN * nonempty.len()).max(1);
        let mut loc = Self {
            a,
            b,
            scale: m as f64 / (b - a),
            buckets: Vec::new(),
            spans,
            last: *nonempty.last().expect("a knot vector has a non-empty span"),
        };
        let index = |i: usize| u32::try_from(i).expect("spans fit u32");
        // How many non-empty spans start in each bucket, and the last one.
        let mut starts_in = vec![(0usize, 0usize); m];
        for &i in &nonempty[1..] {
            let at = &mut starts_in[table_bucket(a, loc.scale, m, loc.spans[i].start)];
            *at = (at.0 + 1, i);
        }
        let mut below = nonempty[0];
        loc.buckets = starts_in
            .iter()
            .map(|&(count, i)| {
                let lo = index(below);
                let bucket = match count {
                    0 => return Bucket { split: f64::INFINITY, lo, hi: lo },
                    1 => Bucket { split: loc.spans[i].start, lo, hi: index(i) },
                    _ => Bucket { split: f64::NAN, lo, hi: lo },
                };
                below = i;
                bucket
            })
            .collect();
        loc
    }

    /// `u` clamped to the domain (NaN to its start).
    #[inline(always)]
    fn clamp(&self, u: f64) -> f64 {
        // Comparisons in this order are one max and one min, and send NaN
        // to `a`.
        let u = if u > self.a { u } else { self.a };
        if u < self.b {
            u
        } else {
            self.b
        }
    }

    /// The bucket of a clamped `u`.
    #[inline(always)]
    fn bucket(&self, u: f64) -> usize {
        table_bucket(self.a, self.scale, self.buckets.len(), u)
    }

    /// The span of a clamped `u`, from 0 (span `p`).
    #[inline(always)]
    fn span(&self, u: f64) -> usize {
        let b = self.buckets[self.bucket(u)];
        if b.split.is_nan() {
            let mut i = b.lo as usize;
            while i < self.last && u >= self.spans[i].end {
                i += 1;
            }
            return i;
        }
        (if u >= b.split { b.hi } else { b.lo }) as usize
    }

    /// The local parameter of a clamped `u` in span `i`: 0 exactly at the
    /// start, and 1 exactly at the end (where the product might round
    /// below it), so that a clamped surface's corners are its corner
    /// control points.
    #[inline(always)]
    fn local(&self, i: usize, u: f64) -> f64 {
        let s = self.spans[i];
        let t = (u - s.start) * s.inv_len;
        let t = if t < 1.0 { t } else { 1.0 };
        if u < s.end {
            t
        } else {
            1.0
        }
    }
}

/// `[tᵏ (1 − t)^{p−k}]`, `p = W - 1`: the Bernstein polynomials without
/// their binomial factors.
#[inline(always)]
fn bernstein<const W: usize>(t: f64) -> [f64; W] {
    let s = 1.0 - t;
    let (mut tp, mut sp) = ([1.0; W], [1.0; W]);
    for i in 1..W {
        tp[i] = tp[i - 1] * t;
        sp[i] = sp[i - 1] * s;
    }
    std::array::from_fn(|k| tp[k] * sp[W - 1 - k])
}

/// The extraction operator of span `s` with row `k` scaled by `C(p, k)`.
fn scaled_operator<const W: usize>(kv: &KnotVector, s: usize) -> [[f64; W]; W] {
    let mut c = extraction_operator::<W>(kv.knots(), s);
    let mut binom = 1.0;
    for (k, row) in c.iter_mut().enumerate() {
        for x in row.iter_mut() {
            *x *= binom;
        }
        binom = binom * (W - 1 - k) as f64 / (k + 1) as f64;
    }
    c
}

/// The [`scaled_operator`] of every non-empty span of `kv` (an empty one
/// has none).
fn operators<const W: usize>(loc: &Locator, kv: &KnotVector) -> Vec<Option<[[f64; W]; W]>> {
    (0..loc.spans.len())
        .map(|i| (loc.spans[i].inv_len > 0.0).then(|| scaled_operator(kv, i + W - 1)))
        .collect()
}

/// Every Bézier patch of a surface of degrees `(WU - 1, WV - 1)`, the
/// binomials folded in (see the [module docs](self)).
struct Patches<const WU: usize, const WV: usize> {
    /// Patch `(su - p)·|v| + (sv - q)`: its `WU × WV` homogeneous points as
    /// lanes `[x, y, z, w]`; zeros for an empty span.
    b: Vec<[[[f64; 4]; WV]; WU]>,
    u: Locator,
    v: Locator,
}

impl<const WU: usize, const WV: usize> Patches<WU, WV> {
    /// The patches of `s`.
    fn new(s: &NurbsSurface) -> Self {
        let (u, v) = (Locator::new(&s.ku), Locator::new(&s.kv));
        let (nu, nv) = (u.spans.len(), v.spans.len());
        let (cu, cv) = (operators::<WU>(&u, &s.ku), operators::<WV>(&v, &s.kv));
        let mut b = vec![[[[0.0; 4]; WV]; WU]; nu * nv];
        for (i, cu) in cu.iter().enumerate() {
            let Some(cu) = cu else { continue };
            for (j, cv) in cv.iter().enumerate() {
                let Some(cv) = cv else { continue };
                // The net's block of the span rectangle: rows i ..= i + p,
                // columns j ..= j + q (spans i + p and j + q).
                let block = |a: usize, c: usize| s.points[(i + a) * s.nv + j + c].to_array();
                // Q = P · Dᵀ, then B = C · Q.
                let mut qm = [[[0.0; 4]; WV]; WU];
                for (a, row) in qm.iter_mut().enumerate() {
                    for (l, out) in row.iter_mut().enumerate() {
                        for (c, &d) in cv[l].iter().enumerate() {
                            let x = block(a, c);
                            for lane in 0..4 {
                                out[lane] += d * x[lane];
                            }
                        }
                    }
                }
                let patch = &mut b[i * nv + j];
                for (k, row) in patch.iter_mut().enumerate() {
                    for (a, &c) in cu[k].iter().enumerate() {
                        for (out, x) in row.iter_mut().zip(&qm[a]) {
                            for lane in 0..4 {
                                out[lane] += c * x[lane];
                            }
                        }
                    }
                }
            }
        }
        Self { b, u, v }
    }
}

impl NurbsSurface {
    /// Evaluate many parameter pairs `(u, v)` into `out` (same length as
    /// `uv`), at the [`simd::level`] in force; parameters are clamped to
    /// the domain, as in [`NurbsSurface::point`].
    ///
    /// For degrees up to 3 in each direction and a batch of at least 16
    /// points per knot-span rectangle (empty ones counted), the surface is first cut into its
    /// rational Bézier patches (The NURBS Book §5.3 / A5.7; the extraction
    /// operators of Borden, Scott, Evans & Hughes 2011), and every point is
    /// the Bernstein sum of its patch: no basis triangle and no division but
    /// the projection, with fused multiply–adds under AVX2 + FMA (see
    /// [`crate::simd`]). The patches take `(p + 1)(q + 1)` homogeneous
    /// points each, less memory than the batch's parameters and points
    /// (32 bytes a point for bicubic patches, against 40). Other batches and
    /// degrees are evaluated point by point with [`NurbsSurface::point`].
    ///
    /// The points may differ from [`NurbsSurface::point`] by rounding: each
    /// is a convex combination of the span rectangle's control points, and
    /// the property tests bound the difference per coordinate by
    /// `64 ε (p + 1)(q + 1) ρ (|S(u, v)| + s)`, `ε = 2⁻⁵²`, `s` the largest
    /// control-point coordinate and `ρ` the ratio of the largest to the
    /// smallest weight (1 for a B-spline surface). At the corners of a
    /// clamped surface the patch points are the corner control points.
    ///
    /// ```
    /// use armature::surface::{uniform_bspline_grid, Clamping};
    /// use glam::{DVec2, DVec3};
    /// let net: Vec<Vec<DVec3>> = (0..6)
    ///     .map(|i| (0..5).map(|j| DVec3::new(i as f64, j as f64, ((i * j) % 3) as f64)).collect())
    ///     .collect();
    /// let s = uniform_bspline_grid(&net, 3, 3, Clamping::Clamped)?;
    /// let uv: Vec<DVec2> = (0..1000)
    ///     .map(|k| DVec2::new(k as f64 / 999.0, (k * 7 % 1000) as f64 / 999.0))
    ///     .collect();
    /// let mut out = vec![DVec3::ZERO; uv.len()];
    /// s.points_into(&uv, &mut out);
    /// for (p, q) in uv.iter().zip(&out) {
    ///     assert!((s.point(p.x, p.y) - *q).length() < 1e-12);
    /// }
    /// # Ok::<(), armature::SurfaceError>(())
    /// ```
    ///
    /// # Panics
    /// If `out.len() != uv.len()`.
    pub fn points_into(&self, uv: &[DVec2], out: &mut [DVec3]) {
        assert_eq!(uv.len(), out.len(), "points_into: uv and out differ in length");
        let fixed = 1..=FIXED_DEGREE;
        let patched = fixed.contains(&self.degree_u())
            && fixed.contains(&self.degree_v())
            && uv.len() >= PER_PATCH * self.patch_count();
        if patched {
            simd::dispatch(Points { s: self, uv, out });
        } else {
            // Not inside the dispatch: `point` is not a kernel of its own,
            // and compiled into the AVX2 + FMA function it runs slower.
            self.points_pointwise(uv, out);
        }
    }

    /// The number of knot-span rectangles, empty ones included: the
    /// patches a batch stores.
    fn patch_count(&self) -> usize {
        let spans = |kv: &KnotVector| kv.num_control_points() - kv.degree();
        spans(&self.ku) * spans(&self.kv)
    }

    /// [`NurbsSurface::points_into`] point by point: short batches, and
    /// degrees without patches.
    fn points_pointwise(&self, uv: &[DVec2], out: &mut [DVec3]) {
        for (o, p) in out.iter_mut().zip(uv) {
            *o = self.point(p.x, p.y);
        }
    }

    /// [`NurbsSurface::points_into`] by Bézier patches for degrees
    /// `(WU - 1, WV - 1)`, for a batch long enough to build them.
    #[inline(always)]
    fn points_bezier<M: Madd, const WU: usize, const WV: usize>(
        &self,
        uv: &[DVec2],
        out: &mut [DVec3],
    ) {
        let patches = Patches::<WU, WV>::new(self);
        let cols = patches.v.spans.len();
        // A block at a time, in passes, so that the work that is the same
        // for every point runs four points to a vector: the local
        // parameters (span lookups, one point at a time), the Bernstein
        // polynomials of all of them (stored by degree, then point), the
        // sums (one point to a vector: the lanes are x, y, z, w; written to
        // a buffer four lanes at a time, which keeps the compiler's vectors
        // four wide), and the projections.
        const BLOCK: usize = 32;
        let mut patch = [0usize; BLOCK];
        let (mut tu, mut tv) = ([0.0; BLOCK], [0.0; BLOCK]);
        let (mut bu, mut bv) = ([[0.0; BLOCK]; WU], [[0.0; BLOCK]; WV]);
        let mut hs = [[0.0; 4]; BLOCK];
        let mut inv = [0.0; BLOCK];
        for (out, uv) in out.chunks_mut(BLOCK).zip(uv.chunks(BLOCK)) {
            let n = uv.len();
            for (k, pt) in uv.iter().enumerate() {
                let (u, v) = (patches.u.clamp(pt.x), patches.v.clamp(pt.y));
                let (i, j) = (patches.u.span(u), patches.v.span(v));
                patch[k] = i * cols + j;
                tu[k] = patches.u.local(i, u);
                tv[k] = patches.v.local(j, v);
            }
            for k in 0..n {
                let b = bernstein::<WU>(tu[k]);
                for (m, x) in b.into_iter().enumerate() {
                    bu[m][k] = x;
                }
                let b = bernstein::<WV>(tv[k]);
                for (m, x) in b.into_iter().enumerate() {
                    bv[m][k] = x;
                }
            }
            for k in 0..n {
                let patch = &patches.b[patch[k]];
                let mut acc = [0.0; 4];
                for (row, bu) in patch.iter().zip(&bu) {
                    let mut t = [0.0; 4];
                    for (x, bv) in row.iter().zip(&bv) {
                        M::madd4(&mut t, *x, bv[k]);
                    }
                    M::madd4(&mut acc, t, bu[k]);
                }
                hs[k] = acc;
            }
            // A select, as in `point`: `x · (1 / 1) == x` exactly.
            for (inv, h) in inv.iter_mut().zip(&hs[..n]) {
                *inv = 1.0 / if self.rational { h[3] } else { 1.0 };
            }
            for ((o, h), &inv) in out.iter_mut().zip(&hs).zip(&inv) {
                *o = DVec3::new(h[0], h[1], h[2]) * inv;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! [`NurbsSurface::points_into`] (Bézier patches, the pointwise path)
    //! against A2.2 + A4.3 evaluated here with `basis_funs`, and the
    //! [`Locator`] against [`KnotVector::find_span`].
    use super::*;
    use crate::curve::basis_funs;
    use crate::curve::test_support::{clamped_knots, knot_edges};
    use crate::rng::SplitMix64;
    use crate::simd::{with_level, SimdLevel};
    use glam::DVec4;
    use proptest::prelude::*;

    /// A2.2 (dividing) + A4.3 at `(u, v)`, projected.
    fn reference(s: &NurbsSurface, u: f64, v: f64) -> DVec3 {
        let (ku, kv) = (s.knots_u(), s.knots_v());
        let (p, q) = (s.degree_u(), s.degree_v());
        let (u, v) = (ku.clamp_param(u), kv.clamp_param(v));
        let (su, sv) = (ku.find_span(u), kv.find_span(v));
        let (mut nu, mut nv) = (vec![0.0; p + 1], vec![0.0; q + 1]);
        basis_funs(su, u, p, ku.knots(), &mut nu);
        basis_funs(sv, v, q, kv.knots(), &mut nv);
        let mut h = DVec4::ZERO;
        for (k, &a) in nu.iter().enumerate() {
            for (l, &b) in nv.iter().enumerate() {
                h += s.homogeneous(su - p + k, sv - q + l) * (a * b);
            }
        }
        h.truncate() / h.w
    }

    /// The stated bound: `64 ε (p + 1)(q + 1) ρ (|S| + s)` per coordinate.
    fn check(s: &NurbsSurface, uv: DVec2, got: DVec3) -> Result<(), TestCaseError> {
        let want = reference(s, uv.x, uv.y);
        let w = s.to_weights().concat();
        let rho =
            w.iter().copied().fold(0.0, f64::max) / w.iter().copied().fold(f64::MAX, f64::min);
        let scale =
            s.to_control_points().concat().iter().fold(0.0f64, |m, p| m.max(p.abs().max_element()));
        let terms = ((s.degree_u() + 1) * (s.degree_v() + 1)) as f64;
        let tol = 64.0 * f64::EPSILON * terms * rho * (want.abs().max_element() + scale);
        let err = (got - want).abs().max_element();
        prop_assert!(
            err <= tol,
            "degrees ({}, {}), uv = {uv}: {got} vs {want} (error {err:e}, bound {tol:e})",
            s.degree_u(),
            s.degree_v()
        );
        Ok(())
    }

    fn gaps() -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(prop_oneof![0.001f64..0.01, 0.1f64..1.0], 1..8)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn batches_match_a22_a43(
            p in 1usize..=4,
            q in 1usize..=4,
            gu in gaps(),
            gv in gaps(),
            mults in proptest::collection::vec(1usize..=4, 8),
            rational in any::<bool>(),
            lo in -1e3f64..1e3,
            width in prop_oneof![1e-3f64..1.0, 1.0f64..1e4],
            seed in any::<u64>(),
        ) {
            let ku = clamped_knots(p, &gu, &mults, lo, width);
            let kv = clamped_knots(q, &gv, &mults, -lo, width * 0.5);
            let (nu, nv) = (ku.len() - p - 1, kv.len() - q - 1);
            let mut rng = SplitMix64::new(seed);
            let mut point = || DVec3::new(rng.f64_in(-100.0, 100.0), rng.f64_in(-100.0, 100.0), rng.f64_in(-1.0, 1.0));
            let net: Vec<Vec<DVec3>> = (0..nu).map(|_| (0..nv).map(|_| point()).collect()).collect();
            let w = rational.then(|| (0..nu).map(|_| (0..nv).map(|_| rng.f64_in(0.2, 5.0)).collect()).collect());
            let s = NurbsSurface::new(p, q, ku.clone(), kv.clone(), net, w).unwrap();
            // The knots' edges paired with each other and with random
            // parameters, then random pairs: enough for the patches (16
            // per span rectangle) and a short batch for the pointwise path.
            let (du, dv) = (s.knots_u().domain(), s.knots_v().domain());
            let (eu, ev) = (knot_edges(&ku), knot_edges(&kv));
            let mut uv: Vec<DVec2> = Vec::new();
            for &u in &eu {
                uv.push(DVec2::new(u, ev[rng.usize_below(ev.len())]));
                uv.push(DVec2::new(u, rng.f64_in(dv.0, dv.1)));
            }
            for &v in &ev {
                uv.push(DVec2::new(eu[rng.usize_below(eu.len())], v));
                uv.push(DVec2::new(rng.f64_in(du.0, du.1), v));
            }
            while uv.len() < PER_PATCH * s.patch_count() + 40 {
                uv.push(DVec2::new(rng.f64_in(du.0, du.1), rng.f64_in(dv.0, dv.1)));
            }
            for i in (1..uv.len()).rev() {
                uv.swap(i, rng.usize_below(i + 1));
            }
            let short = &uv[..uv.len().min(4 * s.patch_count()).max(3)];
            for level in [SimdLevel::Scalar, SimdLevel::Avx2Fma] {
                for batch in [&uv[..], short] {
                    let mut out = vec![DVec3::ZERO; batch.len()];
                    with_level(level, || s.points_into(batch, &mut out));
                    for (&at, &got) in batch.iter().zip(&out) {
                        check(&s, at, got)?;
                    }
                }
            }
        }

        /// The bucket table's span is `find_span`'s, at every knot, beside
        /// it and between, for spans varying 1000 : 1 (buckets where
        /// several spans start, and buckets where none does).
        #[test]
        fn the_locator_finds_find_spans_span(
            p in 1usize..=3,
            g in proptest::collection::vec(prop_oneof![0.001f64..0.002, 0.1f64..1.0], 1..24),
            mults in proptest::collection::vec(1usize..=3, 24),
            lo in -1e3f64..1e3,
            width in prop_oneof![1e-3f64..1.0, 1.0f64..1e4],
            seed in any::<u64>(),
        ) {
            let kv = KnotVector::new(p, clamped_knots(p, &g, &mults, lo, width)).unwrap();
            let loc = Locator::new(&kv);
            let (a, b) = kv.domain();
            let mut rng = SplitMix64::new(seed);
            let mut us = knot_edges(kv.knots());
            us.extend((0..200).map(|_| rng.f64_in(a, b)));
            for u in us {
                let c = loc.clamp(u);
                prop_assert_eq!(c, kv.clamp_param(u));
                prop_assert_eq!(loc.span(c) + p, kv.find_span(c), "u = {}", u);
            }
        }
    }

    /// A clamped surface's corners are its corner control points, and the
    /// patch path is taken (the batch is long enough).
    #[test]
    fn clamped_corners_are_exact() {
        let net: Vec<Vec<DVec3>> = (0..7)
            .map(|i| {
                (0..6)
                    .map(|j| DVec3::new(f64::from(i), f64::from(j), f64::from((i * j) % 4)))
                    .collect()
            })
            .collect();
        for (p, q) in [(1, 1), (2, 3), (3, 3), (3, 2)] {
            let s =
                crate::surface::uniform_bspline_grid(&net, p, q, crate::surface::Clamping::Clamped)
                    .unwrap();
            let corners = [
                (DVec2::new(0.0, 0.0), net[0][0]),
                (DVec2::new(0.0, 1.0), net[0][5]),
                (DVec2::new(1.0, 0.0), net[6][0]),
                (DVec2::new(1.0, 1.0), net[6][5]),
            ];
            let uv: Vec<DVec2> = corners.iter().map(|c| c.0).cycle().take(2000).collect();
            assert!(uv.len() >= PER_PATCH * s.patch_count());
            let mut out = vec![DVec3::ZERO; uv.len()];
            s.points_into(&uv, &mut out);
            for (k, o) in out.iter().enumerate() {
                assert_eq!(*o, corners[k % 4].1, "degrees ({p}, {q}), corner {}", k % 4);
            }
        }
    }
}
