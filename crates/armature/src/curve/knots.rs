//! Validated knot vectors (The NURBS Book §2.2).
//!
//! A knot vector of degree `p` for `n + 1` control points holds the full
//! `m + 1 = n + p + 2` non-decreasing values `u_0 ..= u_m`, as The NURBS Book
//! writes it. The curve is defined on the domain `[u_p, u_{n+1}]`.

use crate::error::CurveError;
use crate::error::ParameterError;

/// Up to this many interior knots, [`KnotVector::find_span`] counts them
/// (branch-free, vectorised); above it, it looks the parameter up in a
/// [`SpanBuckets`].
pub(crate) const LINEAR_SPAN_SEARCH: usize = 16;

/// Above this many knots in one table bucket, the bucket is bisected
/// instead of counted.
const BUCKET_LINEAR: usize = 16;

/// The most buckets of a [`SpanBuckets`] (4 bytes each).
const MAX_BUCKETS: usize = 1 << 16;

/// A lookup table for the span search of long knot vectors: the domain cut
/// into equal buckets, each holding the number of interior knots that fall
/// into earlier buckets.
///
/// With `bucket(x) = min(⌊(x − a)·scale⌋, B − 1)`, which is monotone in `x`
/// in floating point as well, every interior knot in an earlier bucket than
/// `u`'s is below `u` and every knot in a later one is above it. So the
/// count of knots `≤ u` is `start[bucket(u)]` plus a count over the knots of
/// that one bucket, exact whatever the rounding of the bucket formula. With
/// about two buckets per interior knot a bucket holds 0–2 knots on typical
/// vectors (spans varying 20 : 1 included); a bucket that a cluster of knots
/// fills is bisected, so no knot count falls off a cliff.
#[derive(Debug, Clone, PartialEq)]
struct SpanBuckets {
    /// The domain start `a`.
    lo: f64,
    /// `B / (b − a)`.
    scale: f64,
    /// `start[k]`: the number of interior knots in buckets before `k`;
    /// `B + 1` entries, the last one the interior count.
    start: Box<[u32]>,
}

impl SpanBuckets {
    /// The table for the interior knots `interior` of a domain `[a, b]`.
    fn new(interior: &[f64], a: f64, b: f64) -> Self {
        let buckets = (2 * interior.len()).clamp(1, MAX_BUCKETS);
        let scale = buckets as f64 / (b - a);
        let mut table = Self { lo: a, scale, start: vec![0; buckets + 1].into_boxed_slice() };
        let mut k = 0;
        for (bucket, slot) in table.start.iter_mut().enumerate() {
            while k < interior.len() && table_bucket(a, scale, buckets, interior[k]) < bucket {
                k += 1;
            }
            *slot = u32::try_from(k).unwrap_or(u32::MAX);
        }
        table
    }

    /// The bucket of `u`.
    #[inline(always)]
    fn bucket(&self, u: f64) -> usize {
        table_bucket(self.lo, self.scale, self.start.len() - 1, u)
    }

    /// The number of interior knots `≤ u` (`u` not NaN).
    #[inline(always)]
    fn count_le(&self, interior: &[f64], u: f64) -> usize {
        let b = self.bucket(u);
        let (first, last) = (self.start[b] as usize, self.start[b + 1] as usize);
        let knots = &interior[first..last];
        first
            + if knots.len() <= BUCKET_LINEAR {
                knots.iter().map(|&k| usize::from(k <= u)).sum::<usize>()
            } else {
                knots.partition_point(|&k| k <= u)
            }
    }
}

/// `min(⌊(x − a)·scale⌋, buckets − 1)`, with values below `a` in bucket 0
/// (`as` saturates), for at most `u32::MAX` buckets: the conversion to
/// `u32` is a few instructions shorter than to `usize`, which matters where
/// it runs once per point.
#[inline(always)]
#[expect(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    reason = "`as` saturates: negative values go to bucket 0, large ones to the last"
)]
pub(crate) fn table_bucket(a: f64, scale: f64, buckets: usize, x: f64) -> usize {
    let top = u32::try_from(buckets - 1).unwrap_or(u32::MAX);
    (((x - a) * scale) as u32).min(top) as usize
}

/// A validated, non-decreasing knot vector together with its degree.
///
/// Invariants established by every constructor:
/// all knots finite, non-decreasing, `len >= 2p + 2`, the first and last
/// knot values occur at most `p + 1` times, every other value at most `p`
/// times, and the domain `[u_p, u_{n+1}]` is not empty.
///
/// ```
/// use armature::curve::KnotVector;
/// let kv = KnotVector::new(2, vec![0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.])?;
/// assert_eq!(kv.num_control_points(), 8);
/// assert_eq!(kv.domain(), (0.0, 5.0));
/// assert_eq!(kv.find_span(2.5), 4); // u_4 = 2 <= 2.5 < u_5 = 3
/// assert_eq!(kv.find_span(5.0), 7); // the domain end belongs to the last span
/// assert_eq!(kv.multiplicity(4.0), 2);
/// # Ok::<(), armature::CurveError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct KnotVector {
    degree: usize,
    knots: Vec<f64>,
    #[cfg_attr(feature = "serde", serde(skip))]
    last_span: usize,
    /// The span lookup of long vectors (derived from `knots`).
    #[cfg_attr(feature = "serde", serde(skip))]
    buckets: Option<SpanBuckets>,
}

impl KnotVector {
    /// Validate a full knot vector of the given degree.
    ///
    /// # Errors
    /// [`CurveError::DegreeZero`], [`CurveError::KnotNotFinite`],
    /// [`CurveError::KnotsDecreasing`], [`CurveError::DegreeTooHigh`] (fewer than
    /// `2p + 2` knots), [`CurveError::MultiplicityTooHigh`] and
    /// [`CurveError::EmptyDomain`]; [`CurveError::Limit`] when the degree
    /// or the number of control points the knots serve is above the
    /// [`Limits`](crate::limits::Limits) in force.
    pub fn new(degree: usize, knots: Vec<f64>) -> Result<Self, CurveError> {
        if degree == 0 {
            return Err(CurveError::DegreeZero);
        }
        Self::check_limits(degree, knots.len().saturating_sub(degree.saturating_add(1)))?;
        let last_span = Self::validate(degree, &knots)?;
        Ok(Self::assemble(degree, knots, last_span))
    }

    /// The checks of [`KnotVector::new`] but the limits, on borrowed knots;
    /// the last non-empty span on success.
    fn validate(degree: usize, knots: &[f64]) -> Result<usize, CurveError> {
        if degree == 0 {
            return Err(CurveError::DegreeZero);
        }
        for (index, &value) in knots.iter().enumerate() {
            if !value.is_finite() {
                return Err(CurveError::KnotNotFinite { index, value });
            }
            if index > 0 && value < knots[index - 1] {
                return Err(CurveError::KnotsDecreasing { index, value, prev: knots[index - 1] });
            }
        }
        let p = degree;
        if knots.len() < p.saturating_mul(2).saturating_add(2) {
            let control_points = knots.len().saturating_sub(p.saturating_add(1));
            return Err(CurveError::DegreeTooHigh { degree, control_points });
        }
        // Multiplicities: ends at most p + 1, interior at most p.
        let mut i = 0;
        while i < knots.len() {
            let mut j = i + 1;
            while j < knots.len() && knots[j] == knots[i] {
                j += 1;
            }
            let mult = j - i;
            let at_end = i == 0 || j == knots.len();
            let max = if at_end { p + 1 } else { p };
            if mult > max {
                return Err(CurveError::MultiplicityTooHigh {
                    index: i,
                    value: knots[i],
                    multiplicity: mult,
                    max,
                    degree,
                    where_: if at_end { "at an end" } else { "interior" },
                });
            }
            i = j;
        }
        let n = knots.len() - p - 2;
        if knots[p] >= knots[n + 1] {
            return Err(CurveError::EmptyDomain { lo: p, hi: n + 1, value: knots[p] });
        }
        Ok((p..=n).rev().find(|&s| knots[s] < knots[n + 1]).unwrap_or(p))
    }

    /// The limits on a knot vector of `degree` for `control_points`
    /// control points, checked before anything of that size is allocated.
    pub(super) fn check_limits(degree: usize, control_points: usize) -> Result<(), CurveError> {
        let limits = crate::limits::Limits::current();
        limits.check_degree("degree", degree)?;
        limits.check_curve_points("control points", control_points)?;
        Ok(())
    }

    /// Validate a knot vector that must serve `control_points` control points.
    ///
    /// # Errors
    /// As [`KnotVector::new`], plus [`CurveError::DegreeTooHigh`] when
    /// `control_points <= degree` and [`CurveError::KnotCount`] when the length
    /// is not `control_points + degree + 1`.
    pub fn for_control_points(
        degree: usize,
        knots: Vec<f64>,
        control_points: usize,
    ) -> Result<Self, CurveError> {
        if degree == 0 {
            return Err(CurveError::DegreeZero);
        }
        if control_points <= degree {
            return Err(CurveError::DegreeTooHigh { degree, control_points });
        }
        let expected = control_points + degree + 1;
        if knots.len() != expected {
            return Err(CurveError::KnotCount {
                got: knots.len(),
                expected,
                control_points,
                degree,
            });
        }
        Self::new(degree, knots)
    }

    /// The clamped (open) uniform knot vector on `[0, 1]`: `p + 1` zeros,
    /// evenly spaced interior knots, `p + 1` ones. The curve interpolates its
    /// end control points.
    ///
    /// # Errors
    /// [`CurveError::DegreeZero`], [`CurveError::DegreeTooHigh`] when
    /// `control_points <= degree`, or [`CurveError::Limit`] when the degree
    /// or the count is above the [`Limits`](crate::limits::Limits) in force
    /// (checked before the knots are allocated).
    pub fn clamped_uniform(degree: usize, control_points: usize) -> Result<Self, CurveError> {
        if degree == 0 {
            return Err(CurveError::DegreeZero);
        }
        Self::check_limits(degree, control_points)?;
        if control_points <= degree {
            return Err(CurveError::DegreeTooHigh { degree, control_points });
        }
        let segments = control_points - degree;
        let mut knots = Vec::with_capacity(control_points + degree + 1);
        knots.extend(std::iter::repeat_n(0.0, degree + 1));
        for i in 1..segments {
            knots.push(i as f64 / segments as f64);
        }
        knots.extend(std::iter::repeat_n(1.0, degree + 1));
        Self::new(degree, knots)
    }

    /// The unclamped (periodic-style) uniform knot vector, evenly spaced
    /// throughout, scaled so that the domain `[u_p, u_{n+1}]` is `[0, 1]`.
    ///
    /// # Errors
    /// [`CurveError::DegreeZero`], [`CurveError::DegreeTooHigh`] when
    /// `control_points <= degree`, or [`CurveError::Limit`] when the degree
    /// or the count is above the [`Limits`](crate::limits::Limits) in force
    /// (checked before the knots are allocated).
    pub fn unclamped_uniform(degree: usize, control_points: usize) -> Result<Self, CurveError> {
        if degree == 0 {
            return Err(CurveError::DegreeZero);
        }
        Self::check_limits(degree, control_points)?;
        if control_points <= degree {
            return Err(CurveError::DegreeTooHigh { degree, control_points });
        }
        let spans = (control_points - degree) as f64;
        let knots =
            (0..control_points + degree + 1).map(|i| (i as f64 - degree as f64) / spans).collect();
        Self::new(degree, knots)
    }

    /// Degree `p`.
    #[inline]
    #[must_use]
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// All `n + p + 2` knots.
    #[inline]
    #[must_use]
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Consume into the raw knots.
    #[must_use]
    pub fn into_knots(self) -> Vec<f64> {
        self.knots
    }

    /// Number of knots, `m + 1`.
    #[inline]
    #[must_use]
    #[allow(
        clippy::len_without_is_empty,
        reason = "a valid knot vector holds at least 2(p + 1) knots"
    )]
    pub fn len(&self) -> usize {
        self.knots.len()
    }

    /// Number of control points `n + 1 = len - p - 1` this vector serves.
    #[inline]
    #[must_use]
    pub fn num_control_points(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// The parametric domain `(u_p, u_{n+1})`.
    #[inline]
    #[must_use]
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.knots.len() - self.degree - 1])
    }

    /// Whether the first and last knots have multiplicity `p + 1`
    /// (the curve then interpolates its end control points).
    #[must_use]
    pub fn is_clamped(&self) -> bool {
        let p = self.degree;
        let k = &self.knots;
        let m = k.len() - 1;
        k[0] == k[p] && k[m] == k[m - p]
    }

    /// The knot span index `i` in `p ..= n` with `u_i <= u < u_{i+1}`
    /// (The NURBS Book A2.1 answers the same by binary search). Short vectors
    /// count their interior knots; long ones look `u` up in a table of equal
    /// buckets over the domain, built once, and count (or bisect) the few
    /// knots of its bucket, so the cost does not grow with the knot count.
    ///
    /// `u` is clamped to the domain; `u = u_max` belongs to the last non-empty
    /// span, so the domain end evaluates like every other point.
    /// A NaN `u` is treated as the domain start.
    #[inline]
    #[must_use]
    pub fn find_span(&self, u: f64) -> usize {
        let p = self.degree;
        let n = self.knots.len() - p - 2;
        if u >= self.knots[n + 1] {
            return self.last_span;
        }
        // NaN searches as the domain start, which lies below u_{n+1}.
        let u = if u.is_nan() { self.knots[p] } else { u };
        // Count interior knots u_{p+1} ..= u_n that are <= u.
        let interior = &self.knots[p + 1..=n];
        match &self.buckets {
            Some(buckets) => p + buckets.count_le(interior, u),
            // Short vectors: a branch-free count, which vectorises and has no
            // chain of dependent loads (the knots are sorted, so the count is
            // the partition point).
            None => p + interior.iter().map(|&k| usize::from(k <= u)).sum::<usize>(),
        }
    }

    /// Clamp a parameter into the domain (NaN maps to the domain start).
    #[inline]
    #[must_use]
    pub fn clamp_param(&self, u: f64) -> f64 {
        let (a, b) = self.domain();
        if u.is_nan() {
            a
        } else {
            u.clamp(a, b)
        }
    }

    /// How many knots equal `u` exactly.
    #[must_use]
    pub fn multiplicity(&self, u: f64) -> usize {
        let lo = self.knots.partition_point(|&k| k < u);
        let hi = self.knots.partition_point(|&k| k <= u);
        hi - lo
    }

    /// The distinct knot values with their multiplicities, in order: an
    /// iterator over the stored knots (no allocation; `.collect()` when a
    /// `Vec` is wanted).
    pub fn distinct(&self) -> DistinctKnots<'_> {
        DistinctKnots { rest: &self.knots }
    }

    /// The knot vector mapped affinely so that the domain becomes `[a, b]`.
    ///
    /// # Errors
    /// [`CurveError::Parameter`] unless `a < b` and both are finite.
    pub fn reparameterized(&self, a: f64, b: f64) -> Result<Self, CurveError> {
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(CurveError::Parameter(ParameterError::Scalar {
                name: "domain end b",
                expected: "finite and greater than the domain start a",
                value: b,
            }));
        }
        let (u0, u1) = self.domain();
        let s = (b - a) / (u1 - u0);
        let mut knots: Vec<f64> = self.knots.iter().map(|&k| a + (k - u0) * s).collect();
        // Keep the domain ends exact despite rounding.
        let p = self.degree;
        let n1 = knots.len() - p - 1;
        for (i, k) in knots.iter_mut().enumerate() {
            if self.knots[i] == u0 {
                *k = a;
            } else if self.knots[i] == u1 {
                *k = b;
            }
        }
        debug_assert!(knots[p] == a && knots[n1] == b);
        Self::new(self.degree, knots)
    }

    /// The knot vector normalised so that the domain is `[0, 1]`.
    #[must_use]
    pub fn normalized(&self) -> Self {
        // Cannot fail: [0, 1] is a valid non-empty domain and an increasing
        // affine map preserves order and multiplicities.
        match self.reparameterized(0.0, 1.0) {
            Ok(k) => k,
            Err(_) => self.clone(),
        }
    }

    /// Build without the limits and, in release builds, without validation;
    /// only for algorithms that provably preserve the invariants (knot
    /// insertion A5.1, refinement A5.4, degree elevation A5.9, the exact
    /// Bezier and Catmull-Rom forms). Debug builds validate and panic on a
    /// broken invariant, so that a test catches an algorithm that breaks it;
    /// data from a user goes through [`KnotVector::new`].
    pub(crate) fn from_trusted(degree: usize, knots: Vec<f64>) -> Self {
        debug_assert!(
            Self::validate(degree, &knots).is_ok(),
            "from_trusted: invalid knot vector of degree {degree}: {:?} ({:?})",
            knots,
            Self::validate(degree, &knots)
        );
        let p = degree;
        let n = knots.len() - p - 2;
        let last_span = (p..=n).rev().find(|&s| knots[s] < knots[n + 1]).unwrap_or(p);
        Self::assemble(degree, knots, last_span)
    }

    /// The vector with its span table (for more than
    /// [`LINEAR_SPAN_SEARCH`] interior knots).
    fn assemble(degree: usize, knots: Vec<f64>, last_span: usize) -> Self {
        let p = degree;
        let n = knots.len() - p - 2;
        let interior = &knots[p + 1..=n];
        let buckets = (interior.len() > LINEAR_SPAN_SEARCH)
            .then(|| SpanBuckets::new(interior, knots[p], knots[n + 1]));
        Self { degree, knots, last_span, buckets }
    }
}

/// The distinct values of a knot vector with their multiplicities, in
/// order ([`KnotVector::distinct`]).
#[derive(Debug, Clone)]
pub struct DistinctKnots<'a> {
    rest: &'a [f64],
}

impl Iterator for DistinctKnots<'_> {
    type Item = (f64, usize);

    fn next(&mut self) -> Option<(f64, usize)> {
        let &first = self.rest.first()?;
        let run = self.rest.iter().take_while(|&&k| k == first).count();
        self.rest = &self.rest[run..];
        Some((first, run))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (usize::from(!self.rest.is_empty()), Some(self.rest.len()))
    }
}

impl std::iter::FusedIterator for DistinctKnots<'_> {}

#[cfg(test)]
mod tests {
    use super::*;

    fn ex23() -> KnotVector {
        KnotVector::new(2, vec![0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.]).unwrap()
    }

    #[test]
    fn span_search_matches_linear_scan() {
        let kv = ex23();
        let k = kv.knots();
        for i in 0..=500 {
            let u = 5.0 * i as f64 / 500.0;
            let s = kv.find_span(u);
            if u < 5.0 {
                assert!(k[s] <= u && u < k[s + 1], "u={u} span={s}");
            } else {
                assert_eq!(s, 7);
            }
        }
        assert_eq!(kv.find_span(-1.0), 2);
        assert_eq!(kv.find_span(99.0), 7);
        assert_eq!(kv.find_span(f64::NAN), 2);
    }

    /// The span by its definition: the `i` in `p ..= n` with
    /// `u_i <= u < u_{i+1}`, the last non-empty span at or past the end, `p`
    /// before the start.
    fn span_by_definition(kv: &KnotVector, u: f64) -> usize {
        let (p, k) = (kv.degree(), kv.knots());
        let n = k.len() - p - 2;
        if u >= k[n + 1] {
            return (p..=n).rev().find(|&s| k[s] < k[n + 1]).unwrap();
        }
        (p..=n).rev().find(|&i| k[i] <= u).unwrap_or(p)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// Long and short vectors, spans varying up to 1000 : 1, clusters,
        /// interior knots of multiplicity up to `p`, any domain: the table
        /// lookup answers what the definition does, at every knot, at its
        /// floating-point neighbours and between knots.
        #[test]
        fn span_table_matches_the_definition(
            degree in 1usize..=5,
            gaps in proptest::collection::vec((0.001f64..1.0, 0usize..4, proptest::bool::weighted(0.1)), 0..400),
            offset in -1.0e3f64..1.0e3,
            width in 1.0e-3f64..1.0e3,
            clamped in proptest::bool::ANY,
            probes in proptest::collection::vec(-0.1f64..1.1, 64),
        ) {
            let p = degree;
            let mut interior = Vec::new();
            let mut at = 0.0;
            for &(gap, mult, cluster) in &gaps {
                at += if cluster { gap * 1.0e-3 } else { gap };
                for _ in 0..=mult.min(p - 1) {
                    interior.push(at);
                }
            }
            let total = at + 1.0;
            let mut knots = Vec::new();
            if clamped {
                knots.extend(std::iter::repeat_n(0.0, p + 1));
                knots.extend(&interior);
                knots.extend(std::iter::repeat_n(total, p + 1));
            } else {
                knots.extend((0..=p).map(|i| (i as f64 - p as f64) * 0.5));
                knots.extend(&interior);
                knots.extend((0..=p).map(|i| total + i as f64 * 0.5));
            }
            for k in &mut knots {
                *k = offset + *k / total * width;
            }
            // The affine map can merge close knots; skip what it made invalid.
            let Ok(kv) = KnotVector::new(p, knots) else { return Ok(()) };
            let (a, b) = kv.domain();
            let mut us: Vec<f64> = probes.iter().map(|t| a + t * (b - a)).collect();
            for &k in kv.knots() {
                us.extend([k, k.next_down(), k.next_up()]);
            }
            for u in us {
                proptest::prop_assert_eq!(kv.find_span(u), span_by_definition(&kv, u), "u = {}", u);
            }
        }
    }

    #[test]
    fn long_vectors_use_the_table() {
        let kv = KnotVector::clamped_uniform(3, 300).unwrap();
        assert!(kv.buckets.is_some());
        let short = KnotVector::clamped_uniform(3, 10).unwrap();
        assert!(short.buckets.is_none());
        // A cluster of 200 knots inside one bucket is bisected.
        let mut knots = vec![0.0; 4];
        knots.extend((1..=40).map(|i| f64::from(i) / 41.0));
        knots.extend((1..=200).map(|i| 0.5 + f64::from(i) * 1e-9));
        knots.sort_by(f64::total_cmp);
        knots.extend([1.0; 4]);
        let kv = KnotVector::new(3, knots).unwrap();
        for u in [0.5, 0.5 + 1e-7, 0.5 + 3.3e-8, 0.2, 0.9999] {
            assert_eq!(kv.find_span(u), span_by_definition(&kv, u), "u = {u}");
        }
    }

    #[test]
    fn domain_end_with_repeated_interior_end_knot() {
        // Unclamped, degree 2, domain [2, 3], u_3 = u_4 = 3.
        let kv = KnotVector::new(2, vec![0., 1., 2., 3., 3., 4., 5.]).unwrap();
        assert_eq!(kv.domain(), (2.0, 3.0));
        assert_eq!(kv.find_span(3.0), 2);
    }

    #[test]
    fn uniform_constructors() {
        let c = KnotVector::clamped_uniform(3, 6).unwrap();
        assert_eq!(c.knots(), &[0., 0., 0., 0., 1. / 3., 2. / 3., 1., 1., 1., 1.]);
        assert!(c.is_clamped());
        let u = KnotVector::unclamped_uniform(3, 6).unwrap();
        assert_eq!(u.domain(), (0.0, 1.0));
        assert!(!u.is_clamped());
        assert_eq!(u.len(), 10);
    }

    #[test]
    fn normalization_maps_domain() {
        let kv = ex23().normalized();
        assert_eq!(kv.domain(), (0.0, 1.0));
        assert_eq!(kv.knots()[3], 0.2);
        assert_eq!(kv.multiplicity(0.8), 2);
    }

    #[test]
    fn distinct_and_multiplicity() {
        let kv = ex23();
        assert_eq!(
            kv.distinct().collect::<Vec<_>>(),
            vec![(0.0, 3), (1.0, 1), (2.0, 1), (3.0, 1), (4.0, 2), (5.0, 3)]
        );
        assert_eq!(kv.multiplicity(0.5), 0);
        assert_eq!(kv.multiplicity(5.0), 3);
    }

    #[test]
    fn rejects_decreasing_with_values() {
        let e = KnotVector::new(2, vec![0., 0., 0., 0.5, 0.3, 1., 1., 1.]).unwrap_err();
        assert!(matches!(e, CurveError::KnotsDecreasing { index: 4, .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains("knots[4] = 0.3") && msg.contains("knots[3] = 0.5"), "{msg}");
    }

    #[test]
    fn rejects_nan_knot() {
        let e = KnotVector::new(2, vec![0., 0., 0., f64::NAN, 1., 1., 1.]).unwrap_err();
        assert!(matches!(e, CurveError::KnotNotFinite { index: 3, .. }), "{e:?}");
        assert!(e.to_string().contains("knots[3] = NaN"), "{e}");
        let e = KnotVector::new(1, vec![0., 0., f64::INFINITY, 1.]).unwrap_err();
        assert!(e.to_string().contains("inf"), "{e}");
    }

    #[test]
    fn rejects_wrong_count() {
        let e = KnotVector::for_control_points(2, vec![0., 0., 0., 1., 1., 1.], 4).unwrap_err();
        assert!(
            matches!(
                e,
                CurveError::KnotCount { got: 6, expected: 7, control_points: 4, degree: 2 }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("6 values") && e.to_string().contains("= 7"), "{e}");
    }

    #[test]
    fn rejects_high_multiplicity() {
        let e = KnotVector::new(2, vec![0., 0., 0., 0.5, 0.5, 0.5, 1., 1., 1.]).unwrap_err();
        assert!(
            matches!(e, CurveError::MultiplicityTooHigh { value, multiplicity: 3, max: 2, .. } if value == 0.5),
            "{e:?}"
        );
        assert!(e.to_string().contains("knot 0.5"), "{e}");
        let e = KnotVector::new(2, vec![0., 0., 0., 0., 1., 1., 1.]).unwrap_err();
        assert!(matches!(e, CurveError::MultiplicityTooHigh { multiplicity: 4, max: 3, .. }));
    }

    #[test]
    fn rejects_degree_too_high_and_zero() {
        let e = KnotVector::clamped_uniform(4, 3).unwrap_err();
        assert!(matches!(e, CurveError::DegreeTooHigh { degree: 4, control_points: 3 }));
        assert!(e.to_string().contains("degree 4") && e.to_string().contains("got 3"), "{e}");
        assert_eq!(KnotVector::clamped_uniform(0, 3).unwrap_err(), CurveError::DegreeZero);
        assert!(matches!(
            KnotVector::new(3, vec![0., 0., 1., 1.]).unwrap_err(),
            CurveError::DegreeTooHigh { .. }
        ));
    }

    #[test]
    fn rejects_empty_domain() {
        let e = KnotVector::new(2, vec![0., 0.5, 1., 1., 1.5, 2.]).unwrap_err();
        assert!(matches!(e, CurveError::EmptyDomain { lo: 2, hi: 3, .. }), "{e:?}");
    }
}
