//! Grid evaluation of a [`NurbsSurface`]: the basis functions of every
//! parameter once, each row collapsed to its iso-curve's control points.

use super::NurbsSurface;
use crate::curve::{basis_funs_d1, with_width};
use crate::simd::{self, Kernel, Madd};
use crate::surface::Surface;
use glam::{DVec3, DVec4};

/// The rows `us` of a grid, run by [`simd::dispatch_at`].
struct Rows<'a> {
    s: &'a NurbsSurface,
    us: &'a [f64],
    vs: &'a [f64],
    grid: &'a GridBasis,
    points: &'a mut [DVec3],
    normals: Option<&'a mut [DVec3]>,
}

impl Kernel for Rows<'_> {
    type Output = ();

    #[inline(always)]
    fn run<M: Madd>(self) {
        self.s.grid_rows::<M>(self.us, self.vs, self.grid, self.points, self.normals);
    }
}

impl NurbsSurface {
    /// The points of the grid `us × vs` into a caller-owned buffer:
    /// `points[a·|vs| + b] = S(us[a], vs[b])`. The buffer is resized; its
    /// allocation is reused across calls. [`Surface::sample_points_grid`] for
    /// NURBS.
    ///
    /// Faster than point-by-point evaluation: the basis functions of every
    /// parameter are computed once, and each row first collapses the net to
    /// the iso-curve's control points.
    pub fn sample_points_grid(&self, us: &[f64], vs: &[f64], points: &mut Vec<DVec3>) {
        self.grid_into(us, vs, points, None);
    }

    /// The points and unit normals of the grid `us × vs` into caller-owned
    /// buffers, laid out as [`NurbsSurface::sample_points_grid`]'s, the
    /// normals with the exact limit at degenerate points
    /// ([`Surface::normal`]). [`Surface::sample_grid`] for NURBS.
    pub fn sample_grid(
        &self,
        us: &[f64],
        vs: &[f64],
        points: &mut Vec<DVec3>,
        normals: &mut Vec<DVec3>,
    ) {
        self.grid_into(us, vs, points, Some(normals));
    }

    /// [`NurbsSurface::sample_points_grid`] on all threads of rayon's pool:
    /// the same results, bit for bit, in the same layout.
    #[cfg(feature = "rayon")]
    pub fn par_sample_points_grid(&self, us: &[f64], vs: &[f64], points: &mut Vec<DVec3>) {
        self.par_grid_into(us, vs, points, None);
    }

    /// [`NurbsSurface::sample_grid`] on all threads of rayon's pool: the same
    /// results, bit for bit, in the same layout. Rows are shared out in
    /// contiguous runs; the v basis functions are computed once for all.
    #[cfg(feature = "rayon")]
    pub fn par_sample_grid(
        &self,
        us: &[f64],
        vs: &[f64],
        points: &mut Vec<DVec3>,
        normals: &mut Vec<DVec3>,
    ) {
        self.par_grid_into(us, vs, points, Some(normals));
    }

    /// The grid's points (and normals, when given) on one thread.
    fn grid_into(
        &self,
        us: &[f64],
        vs: &[f64],
        points: &mut Vec<DVec3>,
        normals: Option<&mut Vec<DVec3>>,
    ) {
        let total = us.len() * vs.len();
        // Every element is overwritten below: keep what is there rather than
        // clearing (a pass over the whole buffer) and fill only new elements.
        points.resize(total, DVec3::ZERO);
        let normals = normals.map(|n| {
            n.resize(total, DVec3::ZERO);
            n.as_mut_slice()
        });
        if total == 0 {
            return;
        }
        let grid = GridBasis::new(self, vs);
        let rows = Rows { s: self, us, vs, grid: &grid, points, normals };
        simd::dispatch_at(simd::level(), rows);
    }

    /// The grid's points (and normals, when given) on rayon's pool.
    #[cfg(feature = "rayon")]
    fn par_grid_into(
        &self,
        us: &[f64],
        vs: &[f64],
        points: &mut Vec<DVec3>,
        normals: Option<&mut Vec<DVec3>>,
    ) {
        use rayon::prelude::*;
        let m = vs.len();
        let total = us.len() * m;
        points.resize(total, DVec3::ZERO);
        let normals = normals.map(|n| {
            n.resize(total, DVec3::ZERO);
            n.as_mut_slice()
        });
        if total == 0 {
            return;
        }
        let grid = GridBasis::new(self, vs);
        // The calling thread's level for every task, so that the result is
        // that of the serial path.
        let level: simd::SimdLevel = simd::level();
        let run = |us: &[f64], points: &mut [DVec3], normals: Option<&mut [DVec3]>| {
            simd::dispatch_at(level, Rows { s: self, us, vs, grid: &grid, points, normals });
        };
        // A few runs per thread, so that an uneven share evens out.
        let rows = us.len().div_ceil(4 * rayon::current_num_threads()).max(1);
        let runs = points.par_chunks_mut(rows * m).zip(us.par_chunks(rows));
        match normals {
            None => runs.for_each(|(p, u)| run(u, p, None)),
            Some(n) => {
                runs.zip(n.par_chunks_mut(rows * m)).for_each(|((p, u), n)| run(u, p, Some(n)));
            }
        }
    }

    /// The grid rows of `us` into `points` (and `normals`), each `|us|·|vs|`
    /// long, row-major, with the multiply–adds of `M`.
    #[inline(always)]
    fn grid_rows<M: Madd>(
        &self,
        us: &[f64],
        vs: &[f64],
        grid: &GridBasis,
        points: &mut [DVec3],
        normals: Option<&mut [DVec3]>,
    ) {
        let q = self.degree_v();
        match normals {
            None => with_width!(
                q,
                [1, 2, 3],
                WV => self.grid_rows_fixed::<M, WV, false>(us, vs, grid, points, &mut []),
                _ => self.grid_rows_general::<M>(us, vs, grid, points, None),
            ),
            Some(n) => with_width!(
                q,
                [1, 2, 3],
                WV => self.grid_rows_fixed::<M, WV, true>(us, vs, grid, points, n),
                _ => self.grid_rows_general::<M>(us, vs, grid, points, Some(n)),
            ),
        }
    }

    /// Collapse the net at `u` (clamped) to the homogeneous control points
    /// `c0[j]` of the iso-curve in v and, when `c1` is not empty, their
    /// u-derivatives `c1[j]`; `nu0`, `nu1` are scratch of `p + 1`. Returns the
    /// clamped `u`.
    #[inline(always)]
    fn collapse_row<M: Madd>(
        &self,
        u: f64,
        nu0: &mut [f64],
        nu1: &mut [f64],
        c0: &mut [DVec4],
        c1: &mut [DVec4],
    ) -> f64 {
        let p = self.degree_u();
        let u = self.ku.clamp_param(u);
        let su = self.ku.find_span(u);
        basis_funs_d1(su, u, p, self.ku.knots(), nu0, nu1);
        let rows = &self.points[(su - p) * self.nv..(su + 1) * self.nv];
        if c1.is_empty() {
            for (j, x) in c0.iter_mut().enumerate() {
                let mut x0 = [0.0; 4];
                for k in 0..=p {
                    M::madd4(&mut x0, rows[k * self.nv + j].to_array(), nu0[k]);
                }
                *x = DVec4::from_array(x0);
            }
        } else {
            for (j, (y0, y1)) in c0.iter_mut().zip(c1.iter_mut()).enumerate() {
                let (mut x0, mut x1) = ([0.0; 4], [0.0; 4]);
                for k in 0..=p {
                    let h = rows[k * self.nv + j].to_array();
                    M::madd4(&mut x0, h, nu0[k]);
                    M::madd4(&mut x1, h, nu1[k]);
                }
                (*y0, *y1) = (DVec4::from_array(x0), DVec4::from_array(x1));
            }
        }
        u
    }

    /// [`NurbsSurface::grid_rows`] for degree `WV - 1` in v, with normals when
    /// `NORMALS` (`normals` as long as `points`; otherwise unused).
    ///
    /// A row goes in blocks of [`GRID_BLOCK`] samples and each block in
    /// passes: the homogeneous sums of every sample, then the divisions and
    /// square roots of all of them (independent, so they pipeline and pair up
    /// in SIMD lanes instead of forming one long chain per sample), then the
    /// results.
    #[inline(always)]
    fn grid_rows_fixed<M: Madd, const WV: usize, const NORMALS: bool>(
        &self,
        us: &[f64],
        vs: &[f64],
        grid: &GridBasis,
        points: &mut [DVec3],
        normals: &mut [DVec3],
    ) {
        const B: usize = GRID_BLOCK;
        let p = self.degree_u();
        let m = vs.len();
        debug_assert_eq!(grid.width, WV);
        let mut c0 = vec![DVec4::ZERO; self.nv];
        let mut c1 = vec![DVec4::ZERO; if NORMALS { self.nv } else { 0 }];
        let (mut nu0, mut nu1) = (vec![0.0; p + 1], vec![0.0; p + 1]);
        // Per block: the homogeneous point, the scaled partials `w²·S_u`,
        // `w²·S_v` (as `S_u × S_v`, up to a positive factor), the reciprocal
        // weight and the normal's reciprocal length.
        // The sums go through `[f64; 4]` buffers, which keeps the compiler's
        // vectors four wide (x, y, z, w in one register).
        // Weight 1 in the lanes no row has written yet, so that the
        // whole-block loops below see finite values there.
        let mut hs = [[0.0, 0.0, 0.0, 1.0]; B];
        let mut hus = [[0.0; 4]; B];
        let mut hvs = [[0.0; 4]; B];
        let mut w = [0.0; B];
        let mut cross = [DVec3::ZERO; B];
        let mut len2 = [1.0; B];
        let mut ok = [true; B];
        for (a, (&u, row)) in us.iter().zip(points.chunks_exact_mut(m)).enumerate() {
            let u = self.collapse_row::<M>(u, &mut nu0, &mut nu1, &mut c0, &mut c1);
            for (blk, out) in row.chunks_mut(B).enumerate() {
                let b0 = blk * B;
                let len = out.len();
                let first = &grid.first[b0..b0 + len];
                let n0s = &grid.n0[b0 * WV..(b0 + len) * WV];
                let n1s = &grid.n1[b0 * WV..(b0 + len) * WV];
                for i in 0..len {
                    let f = first[i];
                    let n0: &[f64; WV] = n0s[i * WV..(i + 1) * WV].try_into().expect("WV");
                    let x0: &[DVec4; WV] = c0[f..f + WV].try_into().expect("slice of WV");
                    // `[f64; 4]` lanes, as in `point_fixed`.
                    let mut h = [0.0; 4];
                    if !NORMALS {
                        for l in 0..WV {
                            M::madd4(&mut h, x0[l].to_array(), n0[l]);
                        }
                        hs[i] = h;
                        continue;
                    }
                    let n1: &[f64; WV] = n1s[i * WV..(i + 1) * WV].try_into().expect("WV");
                    let x1: &[DVec4; WV] = c1[f..f + WV].try_into().expect("slice of WV");
                    let (mut hu, mut hv) = ([0.0; 4], [0.0; 4]);
                    for l in 0..WV {
                        let (p0, p1) = (x0[l].to_array(), x1[l].to_array());
                        M::madd4(&mut h, p0, n0[l]);
                        M::madd4(&mut hu, p1, n0[l]);
                        M::madd4(&mut hv, p0, n1[l]);
                    }
                    (hs[i], hus[i], hvs[i]) = (h, hu, hv);
                }
                if NORMALS {
                    for i in 0..len {
                        let (h, hu, hv) = (
                            DVec4::from_array(hs[i]),
                            DVec4::from_array(hus[i]),
                            DVec4::from_array(hvs[i]),
                        );
                        // `S_u = (hu - S·hu.w) / w = (w·hu - h·hu.w) / w²`, and so for `S_v`.
                        let su = hu.truncate() * h.w - h.truncate() * hu.w;
                        let sv = hv.truncate() * h.w - h.truncate() * hv.w;
                        let (c, good) = cross_if_regular(su, sv);
                        (cross[i], len2[i], ok[i]) =
                            (c, if good { c.length_squared() } else { 1.0 }, good);
                    }
                }
                for (w, h) in w.iter_mut().zip(&hs) {
                    *w = h[3];
                }
                // Whole blocks, so that these loops vectorise; stale lanes past
                // `len` are finite and unused.
                for x in &mut w {
                    *x = 1.0 / *x;
                }
                for (o, (h, inv)) in out.iter_mut().zip(hs.iter().zip(&w)) {
                    *o = DVec3::new(h[0], h[1], h[2]) * *inv;
                }
                if NORMALS {
                    for x in &mut len2 {
                        *x = 1.0 / x.sqrt();
                    }
                    let nrow = &mut normals[a * m + b0..a * m + b0 + len];
                    for (i, n) in nrow.iter_mut().enumerate() {
                        *n = if ok[i] {
                            cross[i] * len2[i]
                        } else {
                            self.grid_normal(u, vs[b0 + i])
                        };
                    }
                }
            }
        }
    }

    /// The normal at a grid point where [`cross_if_regular`] declined:
    /// [`Surface::normal`], which decides a degenerate point exactly.
    #[cold]
    #[inline(never)]
    fn grid_normal(&self, u: f64, v: f64) -> DVec3 {
        Surface::normal(self, u, v)
    }

    /// The normal of a grid point from its partials as [`Surface::normal`]
    /// decides it.
    fn grid_normal_from(&self, u: f64, v: f64, du: DVec3, dv: DVec3) -> DVec3 {
        match crate::surface::unit_cross(du, dv) {
            Some(n) => n,
            None => Surface::normal(self, u, v),
        }
    }

    /// [`NurbsSurface::grid_rows`] for any degree in v.
    #[inline(always)]
    fn grid_rows_general<M: Madd>(
        &self,
        us: &[f64],
        vs: &[f64],
        grid: &GridBasis,
        points: &mut [DVec3],
        mut normals: Option<&mut [DVec3]>,
    ) {
        let p = self.degree_u();
        let w = grid.width;
        let m = vs.len();
        let mut c0 = vec![DVec4::ZERO; self.nv];
        let mut c1 = vec![DVec4::ZERO; self.nv];
        let (mut nu0, mut nu1) = (vec![0.0; p + 1], vec![0.0; p + 1]);
        for (a, &u) in us.iter().enumerate() {
            let u = self.collapse_row::<M>(u, &mut nu0, &mut nu1, &mut c0, &mut c1);
            let row = a * m;
            for b in 0..m {
                let first = grid.first[b];
                let (n0, n1) = (&grid.n0[b * w..(b + 1) * w], &grid.n1[b * w..(b + 1) * w]);
                let (mut h, mut hu, mut hv) = ([0.0; 4], [0.0; 4], [0.0; 4]);
                for l in 0..w {
                    let (x0, x1) = (c0[first + l].to_array(), c1[first + l].to_array());
                    M::madd4(&mut h, x0, n0[l]);
                    M::madd4(&mut hu, x1, n0[l]);
                    M::madd4(&mut hv, x0, n1[l]);
                }
                let (h, hu, hv) =
                    (DVec4::from_array(h), DVec4::from_array(hu), DVec4::from_array(hv));
                let inv = 1.0 / h.w;
                let pt = h.truncate() * inv;
                points[row + b] = pt;
                if let Some(normals) = normals.as_deref_mut() {
                    let du = (hu.truncate() - pt * hu.w) * inv;
                    let dv = (hv.truncate() - pt * hv.w) * inv;
                    normals[row + b] = self.grid_normal_from(u, vs[b], du, dv);
                }
            }
        }
    }
}

/// The v basis functions (and first derivatives) of every grid parameter.
struct GridBasis {
    /// `q + 1`.
    width: usize,
    /// Index of the first control point in v that parameter `b` weights,
    /// `span - q`.
    first: Vec<usize>,
    /// `N_{first+l,q}(v_b)` at `b·width + l`.
    n0: Vec<f64>,
    /// Their first derivatives, likewise.
    n1: Vec<f64>,
}

impl GridBasis {
    fn new(s: &NurbsSurface, vs: &[f64]) -> Self {
        let q = s.degree_v();
        let w = q + 1;
        let mut first = Vec::with_capacity(vs.len());
        let mut n0 = vec![0.0; vs.len() * w];
        let mut n1 = vec![0.0; vs.len() * w];
        for ((&v, b0), b1) in vs.iter().zip(n0.chunks_exact_mut(w)).zip(n1.chunks_exact_mut(w)) {
            let v = s.kv.clamp_param(v);
            let sv = s.kv.find_span(v);
            first.push(sv - q);
            basis_funs_d1(sv, v, q, s.kv.knots(), b0, b1);
        }
        Self { width: w, first, n0, n1 }
    }
}

/// Samples per block of a grid row ([`NurbsSurface::grid_rows_fixed`]).
const GRID_BLOCK: usize = 32;

/// `(a × b, true)` where [`crate::surface::unit_cross`] certainly returns
/// `Some` — its tests, squared, with a margin of 2 in each ratio so that
/// rounding cannot flip them, and invariant under scaling `a` and `b` by one
/// positive factor — and `(a × b, false)` otherwise, where the caller asks
/// for the exact decision. The unit normal is then `a × b / |a × b|` without
/// the three square roots of `unit_cross`.
#[inline(always)]
fn cross_if_regular(a: DVec3, b: DVec3) -> (DVec3, bool) {
    let (la2, lb2) = (a.length_squared(), b.length_squared());
    let c = a.cross(b);
    let l2 = c.length_squared();
    (c, la2 > 4e-20 * lb2 && lb2 > 4e-20 * la2 && l2 > 4e-24 * (la2 * lb2))
}
