//! Pointwise evaluation of a [`NurbsSurface`]: `S(u, v)` (A4.3), the first
//! partials in one pass, all partials up to an order (A3.6 + A4.4), and the
//! [`Surface`] impl.

use super::{project, NurbsSurface, STACK};
use crate::curve::{
    basis_funs, basis_funs_d1, ders_basis_funs_into, span_of, with_width, BasisWorkspace,
    KnotVector,
};
use crate::math::binomial;
use crate::surface::{Closure, Partials, SecondPartials, Surface, SurfaceDomain};
use glam::{DVec3, DVec4};

impl NurbsSurface {
    /// `S(u, v)` (A4.3); parameters are clamped to the domain.
    #[inline]
    #[must_use]
    pub fn point(&self, u: f64, v: f64) -> DVec3 {
        let (u, v) = (self.ku.clamp_param(u), self.kv.clamp_param(v));
        with_width!(self.degree_u(), [1, 2, 3], WU => with_width!(
            self.degree_v(),
            [1, 2, 3],
            WV => self.point_fixed::<WU, WV>(u, v),
            _ => self.point_general(u, v),
        ), _ => self.point_general(u, v))
    }

    /// [`NurbsSurface::point`] at clamped `(u, v)` for degrees `(WU - 1, WV - 1)`:
    /// fixed-size, unrolled, and the basis functions without a division
    /// (`curve::SpanTable`).
    #[inline(always)]
    fn point_fixed<const WU: usize, const WV: usize>(&self, u: f64, v: f64) -> DVec3 {
        let (su, sv) = (span_of(&self.ku, u), span_of(&self.kv, v));
        let nu = self.tu.basis::<WU>(su, u, self.ku.knots());
        let nv = self.tv.basis::<WV>(sv, v, self.kv.knots());
        // The sums in `[f64; 4]` lanes, not `DVec4` (the same operations in the
        // same order): with `DVec4` the compiler pairs x with y in SIMD but
        // leaves z and w scalar, a fifth more instructions.
        let mut h = [0.0; 4];
        for (k, row) in self.patch_rows::<WU, WV>(su, sv).into_iter().enumerate() {
            let mut t = [0.0; 4];
            for l in 0..WV {
                let p = row[l].to_array();
                for c in 0..4 {
                    t[c] += p[c] * nv[l];
                }
            }
            for c in 0..4 {
                h[c] += t[c] * nu[k];
            }
        }
        let h = DVec4::from_array(h);
        // A select, not a branch, so that the compiler keeps all four lanes
        // of the sums in SIMD pairs; `x * (1 / 1) == x` exactly, so a
        // polynomial surface still gets `h.truncate()` bit for bit.
        let w = if self.rational { h.w } else { 1.0 };
        h.truncate() * (1.0 / w)
    }

    /// The `WU` rows of `WV` control points that span `(su, sv)` weights.
    #[inline(always)]
    fn patch_rows<const WU: usize, const WV: usize>(
        &self,
        su: usize,
        sv: usize,
    ) -> [&[DVec4; WV]; WU] {
        let first = (su + 1 - WU) * self.nv + sv + 1 - WV;
        std::array::from_fn(|k| {
            let at = first + k * self.nv;
            self.points[at..at + WV].try_into().expect("slice of length WV")
        })
    }

    /// [`NurbsSurface::point`] for any degrees, at clamped `(u, v)`.
    fn point_general(&self, u: f64, v: f64) -> DVec3 {
        let (p, q) = (self.degree_u(), self.degree_v());
        let (su, sv) = (self.ku.find_span(u), self.kv.find_span(v));
        let mut nu = [0.0; STACK];
        let mut nv = [0.0; STACK];
        if p >= STACK || q >= STACK {
            return self.derivatives(u, v, 0)[0][0];
        }
        basis_funs(su, u, p, self.ku.knots(), &mut nu);
        basis_funs(sv, v, q, self.kv.knots(), &mut nv);
        let mut h = DVec4::ZERO;
        for k in 0..=p {
            let row = &self.points[(su - p + k) * self.nv + sv - q..][..=q];
            let mut t = DVec4::ZERO;
            for (l, pt) in row.iter().enumerate() {
                t += *pt * nv[l];
            }
            h += t * nu[k];
        }
        if self.rational {
            project(h)
        } else {
            h.truncate()
        }
    }

    /// The point and first partials `(S, S_u, S_v)` in one pass without
    /// allocation; parameters are clamped to the domain.
    #[inline]
    #[must_use]
    pub fn partials(&self, u: f64, v: f64) -> Partials {
        let (u, v) = (self.ku.clamp_param(u), self.kv.clamp_param(v));
        with_width!(self.degree_u(), [1, 2, 3], WU => with_width!(
            self.degree_v(),
            [1, 2, 3],
            WV => self.partials_fixed::<WU, WV>(u, v),
            _ => self.partials_general(u, v),
        ), _ => self.partials_general(u, v))
    }

    /// [`NurbsSurface::partials`] at clamped `(u, v)` for degrees
    /// `(WU - 1, WV - 1)`, as [`NurbsSurface::point_fixed`].
    #[inline(always)]
    fn partials_fixed<const WU: usize, const WV: usize>(&self, u: f64, v: f64) -> Partials {
        let (su, sv) = (span_of(&self.ku, u), span_of(&self.kv, v));
        let (nu0, nu1) = self.tu.basis_d1::<WU>(su, u, self.ku.knots());
        let (nv0, nv1) = self.tv.basis_d1::<WV>(sv, v, self.kv.knots());
        // `[f64; 4]` lanes rather than `DVec4` (same operations, same order):
        // the compiler then keeps all four in SIMD pairs (see `point_fixed`).
        let rows = self.patch_rows::<WU, WV>(su, sv);
        let (mut t0, mut t1) = ([[0.0; 4]; WU], [[0.0; 4]; WU]);
        for k in 0..WU {
            for l in 0..WV {
                let p = rows[k][l].to_array();
                for c in 0..4 {
                    t0[k][c] += p[c] * nv0[l];
                }
            }
            for l in 0..WV {
                let p = rows[k][l].to_array();
                for c in 0..4 {
                    t1[k][c] += p[c] * nv1[l];
                }
            }
        }
        let (mut a, mut au, mut av) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for k in 0..WU {
            for c in 0..4 {
                a[c] += t0[k][c] * nu0[k];
                au[c] += t0[k][c] * nu1[k];
                av[c] += t1[k][c] * nu0[k];
            }
        }
        self.finish_partials(DVec4::from_array(a), DVec4::from_array(au), DVec4::from_array(av))
    }

    /// The quotient rule on the homogeneous point and partials.
    #[inline(always)]
    fn finish_partials(&self, a: DVec4, au: DVec4, av: DVec4) -> Partials {
        if self.rational {
            let inv = 1.0 / a.w;
            let s = a.truncate() * inv;
            Partials {
                point: s,
                du: (au.truncate() - s * au.w) * inv,
                dv: (av.truncate() - s * av.w) * inv,
            }
        } else {
            Partials { point: a.truncate(), du: au.truncate(), dv: av.truncate() }
        }
    }

    /// [`NurbsSurface::partials`] for any degrees, at clamped `(u, v)`.
    fn partials_general(&self, u: f64, v: f64) -> Partials {
        let (p, q) = (self.degree_u(), self.degree_v());
        if p >= STACK || q >= STACK {
            let d = self.derivatives(u, v, 1);
            return Partials { point: d[0][0], du: d[1][0], dv: d[0][1] };
        }
        let (su, sv) = (self.ku.find_span(u), self.kv.find_span(v));
        let (mut nu0, mut nu1, mut nv0, mut nv1) =
            ([0.0; STACK], [0.0; STACK], [0.0; STACK], [0.0; STACK]);
        basis_funs_d1(su, u, p, self.ku.knots(), &mut nu0, &mut nu1);
        basis_funs_d1(sv, v, q, self.kv.knots(), &mut nv0, &mut nv1);
        let (mut a, mut au, mut av) = (DVec4::ZERO, DVec4::ZERO, DVec4::ZERO);
        for k in 0..=p {
            let row = &self.points[(su - p + k) * self.nv + sv - q..][..=q];
            let (mut t0, mut t1) = (DVec4::ZERO, DVec4::ZERO);
            for (l, pt) in row.iter().enumerate() {
                t0 += *pt * nv0[l];
                t1 += *pt * nv1[l];
            }
            a += t0 * nu0[k];
            au += t0 * nu1[k];
            av += t1 * nu0[k];
        }
        self.finish_partials(a, au, av)
    }

    /// All partial derivatives `S_{u^k v^l}` with `k + l <= d`:
    /// `out[k][l]` (A3.6 on the homogeneous surface, then A4.4).
    #[must_use]
    pub fn derivatives(&self, u: f64, v: f64, d: usize) -> Vec<Vec<DVec3>> {
        let (u, v) = (self.ku.clamp_param(u), self.kv.clamp_param(v));
        let (p, q) = (self.degree_u(), self.degree_v());
        let (su, sv) = (self.ku.find_span(u), self.kv.find_span(v));
        let (du, dv) = (d.min(p), d.min(q));
        let mut ws = BasisWorkspace::default();
        let mut bu = vec![0.0; (du + 1) * (p + 1)];
        let mut bv = vec![0.0; (dv + 1) * (q + 1)];
        ders_basis_funs_into(su, u, p, du, self.ku.knots(), &mut ws, &mut bu);
        ders_basis_funs_into(sv, v, q, dv, self.kv.knots(), &mut ws, &mut bv);
        // Homogeneous derivatives A[k][l] (zero beyond the degrees).
        let mut a = vec![vec![DVec4::ZERO; d + 1]; d + 1];
        let mut temp = vec![DVec4::ZERO; q + 1];
        for k in 0..=du {
            for (s, t) in temp.iter_mut().enumerate() {
                *t = DVec4::ZERO;
                for r in 0..=p {
                    *t += self.points[(su - p + r) * self.nv + sv - q + s] * bu[k * (p + 1) + r];
                }
            }
            for l in 0..=dv.min(d - k) {
                let mut h = DVec4::ZERO;
                for s in 0..=q {
                    h += temp[s] * bv[l * (q + 1) + s];
                }
                a[k][l] = h;
            }
        }
        let mut skl = vec![vec![DVec3::ZERO; d + 1]; d + 1];
        let w00 = a[0][0].w;
        for k in 0..=d {
            for l in 0..=(d - k) {
                let mut v = a[k][l].truncate();
                for j in 1..=l {
                    v -= skl[k][l - j] * (binomial(l, j) * a[0][j].w);
                }
                for i in 1..=k {
                    v -= skl[k - i][l] * (binomial(k, i) * a[i][0].w);
                    let mut v2 = DVec3::ZERO;
                    for j in 1..=l {
                        v2 += skl[k - i][l - j] * (binomial(l, j) * a[i][j].w);
                    }
                    v -= v2 * binomial(k, i);
                }
                skl[k][l] = v / w00;
            }
        }
        skl
    }
}

impl Surface for NurbsSurface {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::new(self.ku.domain(), self.kv.domain())
    }
    fn partials(&self, u: f64, v: f64) -> Partials {
        NurbsSurface::partials(self, u, v)
    }
    fn point(&self, u: f64, v: f64) -> DVec3 {
        NurbsSurface::point(self, u, v)
    }
    fn second_partials(&self, u: f64, v: f64) -> Option<SecondPartials> {
        let d = self.derivatives(u, v, 2);
        Some(SecondPartials { duu: d[2][0], duv: d[1][1], dvv: d[0][2] })
    }
    fn closure(&self) -> Closure {
        self.detect_closure()
    }
    fn sample_grid(
        &self,
        us: &[f64],
        vs: &[f64],
        points: &mut Vec<DVec3>,
        normals: &mut Vec<DVec3>,
    ) {
        NurbsSurface::sample_grid(self, us, vs, points, normals);
    }
    fn sample_points_grid(&self, us: &[f64], vs: &[f64], points: &mut Vec<DVec3>) {
        NurbsSurface::sample_points_grid(self, us, vs, points);
    }
    fn parameter_breaks_into(&self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
        let inner = |k: &KnotVector, out: &mut Vec<f64>| {
            let (a, b) = k.domain();
            out.clear();
            out.extend(k.distinct().map(|(x, _)| x).filter(|&x| x > a && x < b));
        };
        inner(&self.ku, u);
        inner(&self.kv, v);
    }
    /// As the trait's default, but at a degenerate point where one partial
    /// vanishes (a pole, a collapsed edge) the limit normal comes exactly from
    /// the mixed partial: near `v0`, `S_u ≈ S_uv·(v − v0)`, so the normal is
    /// `S_uv × S_v` (and symmetrically in u), oriented as approached from inside.
    fn normal(&self, u: f64, v: f64) -> DVec3 {
        let (u, v) = self.domain().clamp(u, v);
        let p = NurbsSurface::partials(self, u, v);
        if let Some(n) = crate::surface::unit_cross(p.du, p.dv) {
            return n;
        }
        let d = self.derivatives(u, v, 2);
        let (su, sv, suv) = (d[1][0], d[0][1], d[1][1]);
        let dom = self.domain();
        let limit = if su.length() <= sv.length() {
            // S_u ≈ S_uv·δv with δv > 0 at the start of v, < 0 at its end.
            let sign = if v >= 0.5 * (dom.v.0 + dom.v.1) { -1.0 } else { 1.0 };
            crate::surface::unit_cross(suv * sign, sv)
        } else {
            let sign = if u >= 0.5 * (dom.u.0 + dom.u.1) { -1.0 } else { 1.0 };
            crate::surface::unit_cross(su, suv * sign)
        };
        limit.unwrap_or_else(|| crate::surface::degenerate_normal(self, u, v))
    }
}
