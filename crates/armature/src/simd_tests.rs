//! The dispatched paths against the scalar path: curves and surface grids
//! of degrees 1–7, rational and not, on clamped knot vectors with repeated
//! interior knots, at every knot and between knots.

use super::{detected, level, with_level, SimdLevel};
use crate::curve::NurbsCurve3;
use crate::surface::NurbsSurface;
use glam::DVec3;
use proptest::prelude::*;

/// The agreement bound of the module docs: `64 ε (|a| + scale)` per
/// coordinate.
fn close(a: DVec3, b: DVec3, scale: f64) -> bool {
    let tol = 64.0 * f64::EPSILON * (a.abs().max_element() + scale);
    (a - b).abs().max_element() <= tol
}

/// A clamped knot vector of degree `p` for `n` control points from the
/// positive gaps `gaps`, every third interior knot doubled where the
/// degree allows, on `[lo, lo + width]`.
fn knots(p: usize, n: usize, gaps: &[f64], lo: f64, width: f64) -> Vec<f64> {
    let interior = n - p - 1;
    let mut inner = Vec::with_capacity(interior);
    let mut at = 0.0;
    let mut k = 0;
    while inner.len() < interior {
        at += gaps[k % gaps.len()];
        inner.push(at);
        if p > 1 && k % 3 == 2 && inner.len() < interior {
            inner.push(at);
        }
        k += 1;
    }
    let total = at + gaps[k % gaps.len()];
    let mut out = vec![lo; p + 1];
    out.extend(inner.iter().map(|x| lo + x / total * width));
    out.extend(std::iter::repeat_n(lo + width, p + 1));
    out
}

/// Parameters: every knot of the domain, and `extra` between them.
fn params(knots: &[f64], p: usize, extra: &[f64]) -> Vec<f64> {
    let (a, b) = (knots[p], knots[knots.len() - p - 1]);
    let mut us: Vec<f64> = knots[p..knots.len() - p].to_vec();
    us.extend(extra.iter().map(|t| a + t * (b - a)));
    us
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn curve_points_agree_between_paths(
        p in 1usize..=7,
        extra_points in 0usize..12,
        gaps in proptest::collection::vec(0.05f64..1.0, 1..8),
        coords in proptest::collection::vec(-100.0f64..100.0, 3 * 20),
        weights in proptest::collection::vec(0.2f64..5.0, 20),
        rational in any::<bool>(),
        lo in -50.0f64..50.0,
        width in 0.01f64..100.0,
        extra in proptest::collection::vec(0.0f64..1.0, 32),
    ) {
        let n = p + 1 + extra_points;
        let pts: Vec<DVec3> =
            (0..n).map(|i| DVec3::new(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2])).collect();
        let kv = knots(p, n, &gaps, lo, width);
        let w = rational.then(|| weights[..n].to_vec());
        let c = NurbsCurve3::new(p, kv.clone(), pts, w).unwrap();
        let mut us = params(&kv, p, &extra);
        let mut sorted = us.clone();
        sorted.sort_by(f64::total_cmp);
        us.extend(sorted);
        let mut scalar = vec![DVec3::ZERO; us.len()];
        let mut best = scalar.clone();
        with_level(SimdLevel::Scalar, || c.points_into(&us, &mut scalar));
        with_level(SimdLevel::Avx2Fma, || c.points_into(&us, &mut best));
        for (k, (a, b)) in scalar.iter().zip(&best).enumerate() {
            // (The batch against the pointwise evaluation: the tests of
            // `curve::segment`.)
            prop_assert!(close(*a, *b, c.scale()), "u = {}: {} vs {}", us[k], a, b);
        }
    }

    #[test]
    fn surface_grids_agree_between_paths(
        p in 1usize..=7,
        q in 1usize..=7,
        extra in (0usize..5, 0usize..5),
        gaps in proptest::collection::vec(0.05f64..1.0, 1..6),
        coords in proptest::collection::vec(-10.0f64..10.0, 3 * 144),
        weights in proptest::collection::vec(0.2f64..5.0, 144),
        rational in any::<bool>(),
        between in proptest::collection::vec(0.0f64..1.0, 6),
    ) {
        let (nu, nv) = (p + 1 + extra.0, q + 1 + extra.1);
        let net: Vec<Vec<DVec3>> = (0..nu)
            .map(|i| {
                (0..nv)
                    .map(|j| {
                        let k = 3 * (i * nv + j);
                        // A terrain-like net (x with i, z with j) so that
                        // normals are mostly well defined.
                        DVec3::new(i as f64 * 3.0 + coords[k] * 0.1, coords[k + 1], j as f64 * 3.0 + coords[k + 2] * 0.1)
                    })
                    .collect()
            })
            .collect();
        let w = rational.then(|| (0..nu).map(|i| weights[i * nv..(i + 1) * nv].to_vec()).collect());
        let (ku, kv) = (knots(p, nu, &gaps, 0.0, 1.0), knots(q, nv, &gaps, -2.0, 5.0));
        let s = NurbsSurface::new(p, q, ku.clone(), kv.clone(), net, w).unwrap();
        let (us, vs) = (params(&ku, p, &between), params(&kv, q, &between));
        let scale = 40.0;
        let (mut p0, mut n0, mut p1, mut n1) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        with_level(SimdLevel::Scalar, || s.sample_grid(&us, &vs, &mut p0, &mut n0));
        with_level(SimdLevel::Avx2Fma, || s.sample_grid(&us, &vs, &mut p1, &mut n1));
        for k in 0..p0.len() {
            prop_assert!(close(p0[k], p1[k], scale), "point {}: {} vs {}", k, p0[k], p1[k]);
            // Unit normals: the fused sums move the partials by a few ulps
            // of their size; where the partials nearly cancel the normal can
            // turn further, so compare where both paths agree the surface
            // is regular (the normals' length is 1 either way).
            let dot = n0[k].dot(n1[k]);
            prop_assert!(dot > 1.0 - 1e-9 || !(n0[k].length() > 0.5), "normal {}: {} vs {}", k, n0[k], n1[k]);
        }
        let (mut q0, mut q1) = (Vec::new(), Vec::new());
        with_level(SimdLevel::Scalar, || s.sample_points_grid(&us, &vs, &mut q0));
        with_level(SimdLevel::Avx2Fma, || s.sample_points_grid(&us, &vs, &mut q1));
        prop_assert_eq!(&q0, &p0);
        for k in 0..q0.len() {
            prop_assert!(close(q0[k], q1[k], scale));
        }
    }
}

/// On a processor with AVX2 + FMA the dispatched path is taken: the fused
/// sums differ from the scalar ones somewhere (else the test above would
/// compare a path with itself).
#[test]
fn the_fused_path_runs_where_the_processor_has_it() {
    let pts: Vec<DVec3> = (0..40)
        .map(|i| {
            let t = f64::from(i) * 0.37;
            DVec3::new(t.sin() * 7.1, t.cos() * 3.3 + t, (t * 1.7).sin())
        })
        .collect();
    let weights = (0..40).map(|i| 0.5 + f64::from(i % 7) * 0.3).collect();
    let c =
        NurbsCurve3::new(3, knots(3, 40, &[0.3, 0.7, 0.1], 0.0, 1.0), pts, Some(weights)).unwrap();
    let us: Vec<f64> = (0..2000).map(|i| f64::from(i) / 1999.0).collect();
    let (mut a, mut b) = (vec![DVec3::ZERO; us.len()], vec![DVec3::ZERO; us.len()]);
    with_level(SimdLevel::Scalar, || c.points_into(&us, &mut a));
    with_level(SimdLevel::Avx2Fma, || c.points_into(&us, &mut b));
    let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    if detected() == SimdLevel::Avx2Fma {
        assert!(differ > 0, "no point differs: the fused path did not run");
    } else {
        assert_eq!(differ, 0);
    }
    assert_eq!(with_level(SimdLevel::Scalar, level), SimdLevel::Scalar);
}
