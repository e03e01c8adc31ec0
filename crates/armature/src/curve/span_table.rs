//! Per-span reciprocal knot differences for the fixed-degree evaluation
//! paths of [`NurbsCurve`](super::NurbsCurve) (degrees 1 to 5) and
//! [`NurbsSurface`](crate::surface::NurbsSurface) (1 to 3 in each
//! direction), and the inline span search they share.

use super::knots::{KnotVector, LINEAR_SPAN_SEARCH};

/// [`KnotVector::find_span`] of a clamped (not NaN) `u`, inline: for the
/// short knot vectors that `find_span` counts, the same branch-free count
/// of interior knots `<= u`, which spares the fixed-size paths a call (and
/// the spills around it); longer ones (`find_span`'s bucket lookup), and
/// the domain end, go to `find_span`.
#[inline(always)]
pub(crate) fn span_of(kv: &KnotVector, u: f64) -> usize {
    let (k, p) = (kv.knots(), kv.degree());
    let n = k.len() - p - 2;
    let interior = &k[p + 1..=n];
    if interior.len() > LINEAR_SPAN_SEARCH || !(u < k[n + 1]) {
        return kv.find_span(u);
    }
    p + interior.iter().map(|&x| usize::from(x <= u)).sum::<usize>()
}

/// The largest degree with fixed-size evaluation code (and a [`SpanTable`]).
pub(crate) const MAX_FIXED_DEGREE: usize = 5;

/// The reciprocal knot differences that The NURBS Book's A2.2 divides by,
/// per knot span, so that the basis functions of a point need no division.
///
/// In span `s` (`p <= s <= n`), triangle row `j` (`1..=p`) divides by
/// `right[r + 1] + left[j - r] = u_{s+r+1} - u_{s+1-j+r}` for `r` in `0..j`;
/// the reciprocal is at `(s - p)·T + j(j - 1)/2 + r`, `T = p(p + 1)/2`. It
/// depends on the knots alone, and is positive in every non-empty span (the
/// only ones [`KnotVector::find_span`] returns); empty spans hold zeros. The
/// first-derivative factors `p / (u_{i+p+1} - u_{i+1})`, `i = s - p + r`,
/// are `p` times row `p`'s. Built only up to a degree its owner names
/// (at most [`MAX_FIXED_DEGREE`]), the degrees whose fixed-size code reads
/// it; empty otherwise. So it holds at most `T ≤ 3p` values per span: its
/// memory is bounded by `3p` times the number of control points.
#[derive(Clone, PartialEq)]
pub(crate) struct SpanTable {
    inv: Vec<f64>,
}

impl std::fmt::Debug for SpanTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SpanTable({} reciprocals)", self.inv.len())
    }
}

impl SpanTable {
    /// The table of `kv` if its degree is at most `max_degree` (itself at
    /// most [`MAX_FIXED_DEGREE`]), else an empty one.
    pub(crate) fn new(kv: &KnotVector, max_degree: usize) -> Self {
        let p = kv.degree();
        if p > max_degree.min(MAX_FIXED_DEGREE) {
            return Self { inv: Vec::new() };
        }
        let k = kv.knots();
        let n = kv.num_control_points() - 1;
        let mut inv = Vec::with_capacity((n + 1 - p) * p * (p + 1) / 2);
        for s in p..=n {
            for j in 1..=p {
                for r in 0..j {
                    let d = k[s + r + 1] - k[s + 1 + r - j];
                    inv.push(if d > 0.0 { 1.0 / d } else { 0.0 });
                }
            }
        }
        Self { inv }
    }

    /// The reciprocals of span `s` for degree `W - 1`.
    #[inline(always)]
    fn span<const W: usize>(&self, s: usize) -> &[f64] {
        let t = W * (W - 1) / 2;
        let at = (s + 1 - W) * t;
        &self.inv[at..at + t]
    }

    /// The A2.2 triangle up to row `rows`, as [`crate::curve::basis_funs`]
    /// computes it but multiplying by the stored reciprocals.
    #[inline(always)]
    fn triangle<const W: usize>(
        inv: &[f64],
        left: &[f64; W],
        right: &[f64; W],
        n: &mut [f64; W],
        rows: std::ops::Range<usize>,
    ) {
        for j in rows {
            let row = &inv[j * (j - 1) / 2..][..j];
            let mut saved = 0.0;
            for r in 0..j {
                let temp = n[r] * row[r];
                n[r] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            n[j] = saved;
        }
    }

    /// `left[j] = u - u_{s+1-j}`, `right[j] = u_{s+j} - u` (A2.2), `j` in `1..W`.
    #[inline(always)]
    fn left_right<const W: usize>(s: usize, u: f64, knots: &[f64]) -> ([f64; W], [f64; W]) {
        let p = W - 1;
        let win = &knots[s + 1 - p..=s + p];
        let (mut left, mut right) = ([0.0; W], [0.0; W]);
        for j in 1..W {
            left[j] = u - win[p - j];
            right[j] = win[p - 1 + j] - u;
        }
        (left, right)
    }

    /// The `W` non-zero basis functions of degree `W - 1` at `u` in span `s`.
    #[inline(always)]
    pub(crate) fn basis<const W: usize>(&self, s: usize, u: f64, knots: &[f64]) -> [f64; W] {
        let inv = self.span::<W>(s);
        let (left, right) = Self::left_right::<W>(s, u, knots);
        let mut n = [0.0; W];
        n[0] = 1.0;
        Self::triangle(inv, &left, &right, &mut n, 1..W);
        n
    }

    /// The basis functions and their first derivatives (The NURBS Book eq.
    /// 2.7 on the degree `W - 2` row of the same triangle).
    #[inline(always)]
    pub(crate) fn basis_d1<const W: usize>(
        &self,
        s: usize,
        u: f64,
        knots: &[f64],
    ) -> ([f64; W], [f64; W]) {
        let p = W - 1;
        let inv = self.span::<W>(s);
        let (left, right) = Self::left_right::<W>(s, u, knots);
        let mut n = [0.0; W];
        n[0] = 1.0;
        Self::triangle(inv, &left, &right, &mut n, 1..p);
        let lower = n;
        Self::triangle(inv, &left, &right, &mut n, p..W);
        let last = &inv[p * (p - 1) / 2..][..p];
        let pf = p as f64;
        let mut d1 = [0.0; W];
        let mut prev = 0.0;
        for j in 0..p {
            let term = pf * lower[j] * last[j];
            d1[j] = prev - term;
            prev = term;
        }
        d1[p] = prev;
        (n, d1)
    }
}
