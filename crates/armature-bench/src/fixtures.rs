//! Deterministic inputs shared by the side-by-side run, the criterion benches
//! and the tests: the same curve and the same parameters, in armature's and
//! the peers' representations.

use armature::curve::NurbsCurve3;
use armature::rng::SplitMix64 as Rng;
use armature::surface::NurbsSurface;
use glam::DVec3;

/// The data of a rational curve, independent of any library: degree, full
/// knot vector (`n + p + 2` values), control points and weights.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveData {
    /// Degree `p`.
    pub degree: usize,
    /// The full knot vector, The NURBS Book convention.
    pub knots: Vec<f64>,
    /// Control points in the ambient space (not weighted).
    pub points: Vec<DVec3>,
    /// One weight per control point.
    pub weights: Vec<f64>,
}

impl CurveData {
    /// A degree-`degree` rational curve with `count` control points on a
    /// clamped, non-uniform knot vector on `[0, 1]`: interior spans of random
    /// relative length in `[0.2, 1.8)`, one interior knot doubled; points in
    /// `[-10, 10)³`, weights in `[0.5, 2)`.
    ///
    /// # Panics
    /// If `count < degree + 2` (there must be interior knots).
    #[must_use]
    pub fn rational(degree: usize, count: usize, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let knots = clamped_knots(&mut rng, degree, count);
        let points = (0..count)
            .map(|_| {
                DVec3::new(
                    rng.f64_in(-10.0, 10.0),
                    rng.f64_in(-10.0, 10.0),
                    rng.f64_in(-10.0, 10.0),
                )
            })
            .collect();
        let weights = (0..count).map(|_| rng.f64_in(0.5, 2.0)).collect();
        Self { degree, knots, points, weights }
    }

    /// The same curve with its knots mapped affinely onto `[lo, hi]`.
    ///
    /// # Panics
    /// If `lo >= hi`.
    #[must_use]
    pub fn on_domain(mut self, lo: f64, hi: f64) -> Self {
        assert!(lo < hi, "empty domain");
        let (a, b) = self.domain();
        for k in &mut self.knots {
            *k = lo + (*k - a) / (b - a) * (hi - lo);
        }
        self
    }

    /// The benchmark curve of the curve cases: degree 3, 50 control points.
    #[must_use]
    pub fn cubic50() -> Self {
        Self::rational(3, 50, 0x00A2_3A70_2E00)
    }

    /// The curve as an armature [`NurbsCurve3`].
    ///
    /// # Panics
    /// If armature rejects the data (it is valid by construction).
    #[must_use]
    pub fn armature(&self) -> NurbsCurve3 {
        NurbsCurve3::new(
            self.degree,
            self.knots.clone(),
            self.points.clone(),
            Some(self.weights.clone()),
        )
        .expect("fixture curve is valid")
    }

    /// The curve as a curvo `NurbsCurve3D<f64>`. Curvo stores homogeneous
    /// control points `(w·x, w·y, w·z, w)` and the same full knot vector.
    ///
    /// # Panics
    /// If curvo rejects the data (it is valid by construction).
    #[must_use]
    pub fn curvo(&self) -> curvo::prelude::NurbsCurve3D<f64> {
        let hp = self
            .points
            .iter()
            .zip(&self.weights)
            .map(|(p, &w)| nalgebra::Point4::new(p.x * w, p.y * w, p.z * w, w))
            .collect();
        curvo::prelude::NurbsCurve3D::try_new(self.degree, hp, self.knots.clone())
            .expect("fixture curve is valid for curvo")
    }

    /// The parametric domain `(u_p, u_{n+1})`.
    #[must_use]
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.knots.len() - self.degree - 1])
    }
}

/// A clamped knot vector on `[0, 1]` for `count` control points of degree
/// `degree` (`count + degree + 1` values): interior spans of random relative
/// length in `[0.2, 1.8)`, the middle interior knot doubled.
///
/// # Panics
/// If `count < degree + 2` (there must be interior knots).
fn clamped_knots(rng: &mut Rng, degree: usize, count: usize) -> Vec<f64> {
    assert!(count >= degree + 2, "need interior knots: {count} points at degree {degree}");
    let interior = count - degree - 1;
    // One knot is doubled, so there are `interior - 1` distinct interior values
    // and `interior` spans between 0 and 1.
    let distinct = interior - 1;
    let lengths: Vec<f64> = (0..=distinct).map(|_| rng.f64_in(0.2, 1.8)).collect();
    let total: f64 = lengths.iter().sum();
    let mut values = Vec::with_capacity(distinct);
    let mut acc = 0.0;
    for l in &lengths[..distinct] {
        acc += l;
        values.push(acc / total);
    }
    let mut knots = vec![0.0; degree + 1];
    for (i, &v) in values.iter().enumerate() {
        knots.push(v);
        if i == distinct / 2 {
            knots.push(v);
        }
    }
    knots.extend(std::iter::repeat_n(1.0, degree + 1));
    debug_assert_eq!(knots.len(), count + degree + 1);
    knots
}

/// The data of a rational tensor-product surface, independent of any
/// library: degrees, full knot vectors, the control net `[i][j]` (`i` along
/// u) and its weights.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceData {
    /// Degree in u.
    pub degree_u: usize,
    /// Degree in v.
    pub degree_v: usize,
    /// The full knot vector in u.
    pub knots_u: Vec<f64>,
    /// The full knot vector in v.
    pub knots_v: Vec<f64>,
    /// Control points in the ambient space (not weighted), `[i][j]`.
    pub points: Vec<Vec<DVec3>>,
    /// One weight per control point, `[i][j]`.
    pub weights: Vec<Vec<f64>>,
}

impl SurfaceData {
    /// A rational surface of degrees `(degree_u, degree_v)` with an
    /// `count_u × count_v` net on clamped non-uniform knot vectors on
    /// `[0, 1]²` (as [`CurveData::rational`]: spans of random relative length
    /// in `[0.2, 1.8)`, the middle interior knot doubled). The net is a
    /// rough terrain over `[-10, 10]²`: `x` grows with `i` and `z` with `j`
    /// (each jittered by up to a fifth of the spacing), heights `y` in
    /// `[-4, 4)`; weights in `[0.5, 2)`. `S_u` and `S_v` therefore never
    /// vanish or become parallel, so the unit normal is well conditioned
    /// everywhere.
    ///
    /// # Panics
    /// If a direction has no interior knots (`count < degree + 2`).
    #[must_use]
    pub fn rational(
        degree_u: usize,
        degree_v: usize,
        count_u: usize,
        count_v: usize,
        seed: u64,
    ) -> Self {
        let mut rng = Rng::new(seed);
        let knots_u = clamped_knots(&mut rng, degree_u, count_u);
        let knots_v = clamped_knots(&mut rng, degree_v, count_v);
        let (du, dv) = (20.0 / (count_u - 1) as f64, 20.0 / (count_v - 1) as f64);
        let points = (0..count_u)
            .map(|i| {
                (0..count_v)
                    .map(|j| {
                        let x = -10.0 + du * (i as f64 + rng.f64_in(-0.2, 0.2));
                        let y = rng.f64_in(-4.0, 4.0);
                        let z = -10.0 + dv * (j as f64 + rng.f64_in(-0.2, 0.2));
                        DVec3::new(x, y, z)
                    })
                    .collect()
            })
            .collect();
        let weights =
            (0..count_u).map(|_| (0..count_v).map(|_| rng.f64_in(0.5, 2.0)).collect()).collect();
        Self { degree_u, degree_v, knots_u, knots_v, points, weights }
    }

    /// The benchmark surface of the surface cases: bicubic, 12 × 12 control
    /// points.
    #[must_use]
    pub fn bicubic12() -> Self {
        Self::rational(3, 3, 12, 12, 0x5A2F_ACE0_0012)
    }

    /// The surface as an armature [`NurbsSurface`].
    ///
    /// # Panics
    /// If armature rejects the data (it is valid by construction).
    #[must_use]
    pub fn armature(&self) -> NurbsSurface {
        NurbsSurface::new(
            self.degree_u,
            self.degree_v,
            self.knots_u.clone(),
            self.knots_v.clone(),
            self.points.clone(),
            Some(self.weights.clone()),
        )
        .expect("fixture surface is valid")
    }

    /// The surface as a curvo `NurbsSurface3D<f64>`: homogeneous control
    /// points `(w·x, w·y, w·z, w)` in curvo's `[i][j]` layout (`i` along u,
    /// as curvo's evaluator indexes them) and the same full knot vectors.
    #[must_use]
    pub fn curvo(&self) -> curvo::prelude::NurbsSurface3D<f64> {
        let hp = self
            .points
            .iter()
            .zip(&self.weights)
            .map(|(row, ws)| {
                row.iter()
                    .zip(ws)
                    .map(|(p, &w)| nalgebra::Point4::new(p.x * w, p.y * w, p.z * w, w))
                    .collect()
            })
            .collect();
        curvo::prelude::NurbsSurface3D::new(
            self.degree_u,
            self.degree_v,
            self.knots_u.clone(),
            self.knots_v.clone(),
            hp,
        )
    }

    /// The parametric domain `((u_p, u_{n+1}), (v_q, v_{m+1}))`.
    #[must_use]
    pub fn domain(&self) -> ((f64, f64), (f64, f64)) {
        let d = |k: &[f64], p: usize| (k[p], k[k.len() - p - 1]);
        (d(&self.knots_u, self.degree_u), d(&self.knots_v, self.degree_v))
    }
}

/// The `divs + 1` parameters curvo's `regular_sample_*` functions evaluate
/// at, bit for bit: `start`, then `divs` times `+= (end - start) / divs`
/// (accumulated, so the last one may miss `end` by rounding; both libraries
/// clamp or snap it to the last span alike).
#[must_use]
pub fn regular_params((start, end): (f64, f64), divs: usize) -> Vec<f64> {
    let step = (end - start) / divs as f64;
    let mut u = start;
    (0..=divs)
        .map(|_| {
            let x = u;
            u += step;
            x
        })
        .collect()
}

/// `n` parameters drawn uniformly from `[lo, hi)`, in random order.
#[must_use]
pub fn random_params(n: usize, (lo, hi): (f64, f64), seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    (0..n).map(|_| rng.f64_in(lo, hi)).collect()
}

/// The same values in increasing order.
#[must_use]
pub fn sorted(params: &[f64]) -> Vec<f64> {
    let mut v = params.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixture_is_a_valid_nonuniform_clamped_cubic() {
        let d = CurveData::cubic50();
        assert_eq!(d.points.len(), 50);
        assert_eq!(d.knots.len(), 54);
        let c = d.armature();
        assert!(c.is_rational() && c.knot_vector().is_clamped());
        assert_eq!(c.domain(), (0.0, 1.0));
        assert!(d.weights.iter().all(|w| (0.5..2.0).contains(w)));
        let spans: Vec<f64> =
            d.knots.windows(2).map(|w| w[1] - w[0]).filter(|&s| s > 0.0).collect();
        let (min, max) = spans.iter().fold((f64::MAX, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
        assert!(max > 2.0 * min, "knots should be non-uniform: {min} .. {max}");
        assert!(c.knot_vector().distinct().any(|(_, m)| m == 2), "one doubled knot");
        let _ = d.curvo();
    }

    #[test]
    fn surface_fixture_is_a_valid_nonuniform_clamped_rational_bicubic() {
        use armature::surface::Surface;
        let d = SurfaceData::bicubic12();
        assert_eq!((d.points.len(), d.points[0].len()), (12, 12));
        assert_eq!((d.knots_u.len(), d.knots_v.len()), (16, 16));
        assert!(d.weights.iter().flatten().all(|w| (0.5..2.0).contains(w)));
        let s = d.armature();
        assert!(s.is_rational() && s.knots_u().is_clamped() && s.knots_v().is_clamped());
        assert_eq!((s.degree_u(), s.degree_v()), (3, 3));
        assert_eq!(s.domain().u, (0.0, 1.0));
        assert_eq!(d.domain(), (s.domain().u, s.domain().v));
        for kv in [s.knots_u(), s.knots_v()] {
            let spans: Vec<f64> =
                kv.knots().windows(2).map(|w| w[1] - w[0]).filter(|&x| x > 0.0).collect();
            let (min, max) =
                spans.iter().fold((f64::MAX, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            assert!(max > 1.5 * min, "knots should be non-uniform: {min} .. {max}");
            assert!(kv.distinct().any(|(_, m)| m == 2), "one doubled knot");
        }
        // The terrain net keeps S_u and S_v far from parallel: the normal is
        // well conditioned everywhere (the agreement check needs it).
        for i in 0..=20 {
            for j in 0..=20 {
                let p = s.partials(i as f64 / 20.0, j as f64 / 20.0);
                let sin = p.du.cross(p.dv).length() / (p.du.length() * p.dv.length());
                assert!(sin > 0.1, "at ({i}, {j}): sin = {sin}");
            }
        }
        let c = d.curvo();
        let q = c.point_at(0.3, 0.7);
        assert!((DVec3::new(q.x, q.y, q.z) - s.point(0.3, 0.7)).length() < 1e-12);
    }

    #[test]
    fn regular_params_are_curvos_sampling_parameters() {
        let (u, divs) = ((0.25, 1.75), 7);
        let p = regular_params(u, divs);
        assert_eq!(p.len(), divs + 1);
        assert_eq!(p[0], 0.25);
        let step = (u.1 - u.0) / divs as f64;
        let mut x = u.0;
        for &v in &p {
            assert_eq!(v, x);
            x += step;
        }
        assert!((p[divs] - 1.75).abs() < 1e-15);
    }

    #[test]
    fn params_are_reproducible_and_in_domain() {
        let a = random_params(1000, (0.0, 1.0), 3);
        assert_eq!(a, random_params(1000, (0.0, 1.0), 3));
        assert!(a.iter().all(|u| (0.0..1.0).contains(u)));
        let s = sorted(&a);
        assert!(s.windows(2).all(|w| w[0] <= w[1]));
    }
}
