//! Differential test of NURBS curve evaluation against two independent
//! implementations: OpenNURBS (the `rhino3dm` Python package) and `geomdl`.
//!
//! The test generates random rational curves with a seeded splitmix64
//! generator, writes them to a temporary JSON file, runs
//! `tests/oracle/curves.py IN OUT` (interpreter `python3`, or `$ARMATURE_PYTHON`)
//! and compares armature's [`NurbsCurve::point`],
//! [`NurbsCurve::point_and_derivative`] and [`NurbsCurve::derivatives`] (order
//! 1) with both peers at every parameter.
//!
//! It never skips: without Python or its packages it fails, telling how to
//! install them (`pip install -r tests/oracle/requirements.txt`). The seed is
//! fixed; `ARMATURE_ORACLE_SEED=<decimal>` draws other curves for local fuzzing.
//! The generator, the subprocess and the error tally are shared with the
//! surface test `oracle_surfaces.rs` (`tests/common/mod.rs`).
//!
//! # Conventions
//!
//! * **Knots.** armature and geomdl (`NURBS.Curve(normalize_kv=False)`) take
//!   the full knot vector of The NURBS Book, `n + p + 2` values; OpenNURBS
//!   stores `n + p`: the script drops the first and the last knot. All three
//!   define the domain as `[u_p, u_{n+1}]`.
//! * **Rational points.** The JSON carries Euclidean control points and
//!   weights. Both peers take homogeneous points `(w·x, w·y, [w·z,] w)`:
//!   rhino3dm through `NurbsCurve.Points[i] = Point4d(w·x, w·y, w·z, w)`,
//!   geomdl through `ctrlptsw`. The script checks that convention on an exact
//!   rational quarter circle at every run. 2-D curves are sent to rhino3dm
//!   with z = 0.
//! * **Derivatives.** rhino3dm's `DerivativeAt(t, 1, side)` and geomdl's
//!   `derivatives(u, order=1)` both answer `[C(u), C'(u)]` of the rational
//!   curve. At an interior knot all three take the right-hand limit (span
//!   `u_i <= u < u_{i+1}`; rhino3dm is asked for `CurveEvaluationSide.Above`),
//!   at the domain end the left-hand one. This matters at knots of
//!   multiplicity `p`, where `C'` jumps.
//!
//! # The curves
//!
//! 66 curves, degrees 1 to 5 (13 or 14 each), 2-D and 3-D, 4 to 14 control
//! points in `[-10, 10]^d`, weights in `[0.2, 5]`, knot vectors with random
//! increments (non-uniform, random offset and scale, so the domain is never
//! `[0, 1]`) and random interior multiplicities from 2 to `p`. Most are
//! clamped (end multiplicity `p + 1`); 11 are unclamped, every one of their
//! first and last `p + 1` knots distinct — both peers evaluate those. Each
//! curve is evaluated at 50 parameters: both domain ends, every interior knot
//! exactly, the double just below each interior knot, and uniform random ones.
//!
//! # Tolerance
//!
//! For armature's value `a` and a peer's value `b` the error is
//! `|a - b| / max(|b|, s)` (Euclidean norms), and it must not exceed `1e-12`.
//! The scale `s` is per curve: for points the largest control-point
//! coordinate magnitude, for first derivatives the largest `|C'|` the peer
//! reports on that curve. Run with `--nocapture` to see the worst errors.
//!
//! [`NurbsCurve::point`]: armature::curve::NurbsCurve::point
//! [`NurbsCurve::point_and_derivative`]: armature::curve::NurbsCurve::point_and_derivative
//! [`NurbsCurve::derivatives`]: armature::curve::NurbsCurve::derivatives

mod common;

use armature::curve::NurbsCurve;
use armature::{ControlPoint, Vector};
use common::{
    interior_knots, max_norm, next_down, peer_rows, random_knots, run_oracle, seed, Cmp,
    SplitMix64, Tally, PEERS,
};
use glam::{DVec2, DVec3};
use serde_json::{json, Value};

/// The generator's default seed (see [`common::seed`]).
const SEED: u64 = 0x5EED_0A7C_1E5C_0DE5;
const NUM_CURVES: usize = 66;
const PARAMS_PER_CURVE: usize = 50;

/// One random test curve and its parameters.
#[derive(Debug)]
struct Case {
    id: usize,
    dim: usize,
    degree: usize,
    knots: Vec<f64>,
    /// Euclidean, `dim` coordinates each.
    points: Vec<Vec<f64>>,
    weights: Vec<f64>,
    params: Vec<f64>,
    clamped: bool,
    /// Largest multiplicity of a knot inside the domain (1 if none repeats).
    max_interior_mult: usize,
}

fn random_case(rng: &mut SplitMix64, id: usize) -> Case {
    let degree = 1 + id % 5;
    let dim = if id % 4 == 1 { 2 } else { 3 };
    let clamped = id % 6 != 4;
    // Every other curve of degree >= 2 gets a knot of multiplicity p, with
    // enough control points to hold it.
    let full_mult = (id / 5).is_multiple_of(2);
    let min_count = if full_mult { 2 * degree + 1 } else { degree + 1 };
    let count = rng.usize_in(4.max(min_count), 14);
    let knots = random_knots(rng, degree, count, clamped, full_mult);
    let points = (0..count).map(|_| (0..dim).map(|_| rng.f64_in(-10.0, 10.0)).collect()).collect();
    let weights = (0..count).map(|_| rng.f64_in(0.2, 5.0)).collect();
    let (a, b) = (knots[degree], knots[count]);
    let mut params = vec![a, b];
    let mut max_interior_mult = 1;
    for (u, mult) in interior_knots(&knots, degree, count) {
        max_interior_mult = max_interior_mult.max(mult);
        params.push(u);
        params.push(next_down(u));
    }
    while params.len() < PARAMS_PER_CURVE {
        params.push(rng.f64_in(a, b));
    }
    Case { id, dim, degree, knots, points, weights, params, clamped, max_interior_mult }
}

/// armature's answers at every parameter of a case.
#[derive(Debug, Default)]
struct Evals {
    /// `point(u)`.
    point: Vec<Vec<f64>>,
    /// `point_and_derivative(u)`.
    pd_point: Vec<Vec<f64>>,
    pd_deriv: Vec<Vec<f64>>,
    /// `derivatives(u, 1)`.
    ders_point: Vec<Vec<f64>>,
    ders_deriv: Vec<Vec<f64>>,
}

fn coords<P: Vector>(p: P) -> Vec<f64> {
    (0..P::DIM).map(|i| p.coord(i)).collect()
}

fn eval_armature<P: ControlPoint>(case: &Case) -> Evals {
    let points: Vec<P> = case.points.iter().map(|c| P::from_coords(c)).collect();
    let curve =
        NurbsCurve::<P>::new(case.degree, case.knots.clone(), points, Some(case.weights.clone()))
            .unwrap_or_else(|e| {
                panic!("curve {}: armature rejects a valid curve: {e}\n{case:?}", case.id)
            });
    let n1 = case.points.len();
    assert_eq!(curve.domain(), (case.knots[case.degree], case.knots[n1]), "curve {}", case.id);
    let mut ev = Evals::default();
    for &u in &case.params {
        ev.point.push(coords(curve.point(u)));
        let (c, d) = curve.point_and_derivative(u);
        ev.pd_point.push(coords(c));
        ev.pd_deriv.push(coords(d));
        let ders = curve.derivatives(u, 1);
        ev.ders_point.push(coords(ders[0]));
        ev.ders_deriv.push(coords(ders[1]));
    }
    ev
}

/// A peer's answers for one curve: `(points, derivatives)`.
type PeerValues = (Vec<Vec<f64>>, Vec<Vec<f64>>);

fn peer_values(result: &Value, peer: &str, case: &Case) -> PeerValues {
    let (n, what) = (case.params.len(), format!("curve {}", case.id));
    let get = |key: &str| peer_rows(result, peer, key, n, case.dim, &what);
    (get("points"), get("derivs"))
}

#[test]
fn nurbs_curves_agree_with_opennurbs_and_geomdl() {
    let start = std::time::Instant::now();
    let seed = seed(SEED);
    let mut rng = SplitMix64::new(seed);
    let cases: Vec<Case> = (0..NUM_CURVES).map(|id| random_case(&mut rng, id)).collect();

    // The generator must deliver the coverage this test promises (module docs).
    for p in 1..=5 {
        let n = cases.iter().filter(|c| c.degree == p).count();
        assert!(n >= 10, "only {n} curves of degree {p}");
        if p >= 2 {
            let full = cases.iter().filter(|c| c.degree == p && c.max_interior_mult == p).count();
            assert!(full >= 2, "only {full} curves of degree {p} with an interior knot of mult p");
        }
    }
    let repeated = cases.iter().filter(|c| c.max_interior_mult >= 2).count();
    let unclamped = cases.iter().filter(|c| !c.clamped).count();
    let planar = cases.iter().filter(|c| c.dim == 2).count();
    assert!(repeated >= 25, "only {repeated} curves with interior multiplicities");
    assert!(unclamped >= 10 && planar >= 10, "{unclamped} unclamped, {planar} 2-D curves");
    assert!(cases.iter().all(|c| c.knots[c.degree] != 0.0 || c.knots[c.points.len()] != 1.0));

    let input = json!({
        "curves": cases.iter().map(|c| json!({
            "id": c.id,
            "dim": c.dim,
            "degree": c.degree,
            "knots": c.knots,
            "points": c.points,
            "weights": c.weights,
            "params": c.params,
        })).collect::<Vec<_>>()
    });
    let oracle = run_oracle("curves.py", &input);
    let results = oracle.output["curves"].as_array().expect("oracle output has no `curves` array");
    assert_eq!(results.len(), cases.len(), "oracle answered a different number of curves");

    let mut tallies: Vec<Tally> = PEERS.iter().map(|_| Tally::new("curve")).collect();
    let mut between_peers = Tally::new("curve");
    for (case, result) in cases.iter().zip(results) {
        assert_eq!(result["id"].as_u64(), Some(case.id as u64), "oracle output out of order");
        let ev =
            if case.dim == 2 { eval_armature::<DVec2>(case) } else { eval_armature::<DVec3>(case) };
        let point_scale =
            case.points.iter().flatten().fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
        let peers: Vec<PeerValues> = PEERS.iter().map(|p| peer_values(result, p, case)).collect();
        for ((points, derivs), tally) in peers.iter().zip(&mut tallies) {
            let deriv_scale = max_norm(derivs);
            for (i, &u) in case.params.iter().enumerate() {
                let checks = [
                    ("point", "point()", &ev.point[i], &points[i], point_scale),
                    ("point", "point_and_derivative().0", &ev.pd_point[i], &points[i], point_scale),
                    ("point", "derivatives()[0]", &ev.ders_point[i], &points[i], point_scale),
                    ("C'", "point_and_derivative().1", &ev.pd_deriv[i], &derivs[i], deriv_scale),
                    ("C'", "derivatives()[1]", &ev.ders_deriv[i], &derivs[i], deriv_scale),
                ];
                for (quantity, api, ours, theirs, scale) in checks {
                    tally.add(quantity, Cmp::new(case.id, i, &[u], api, ours, theirs, scale));
                }
            }
        }
        // The peers against each other, for context (not asserted).
        let ((rp, rd), (gp, gd)) = (&peers[0], &peers[1]);
        let deriv_scale = max_norm(gd);
        for (i, &u) in case.params.iter().enumerate() {
            for (quantity, ours, theirs, scale) in
                [("point", &rp[i], &gp[i], point_scale), ("C'", &rd[i], &gd[i], deriv_scale)]
            {
                let api = "rhino3dm vs geomdl";
                between_peers.add(quantity, Cmp::new(case.id, i, &[u], api, ours, theirs, scale));
            }
        }
    }

    let num_params: usize = cases.iter().map(|c| c.params.len()).sum();
    eprintln!(
        "oracle: seed {seed}, {} curves ({planar} 2-D, {unclamped} unclamped, {repeated} with repeated \
         interior knots), {num_params} parameters; peers {}",
        cases.len(),
        oracle.output["versions"]
    );
    for (peer, t) in PEERS.iter().zip(&tallies) {
        t.print_worst(peer);
    }
    eprintln!("oracle: rhino3dm vs geomdl (not asserted): {}", between_peers.summary());
    eprintln!("oracle: took {:.2?}", start.elapsed());

    // On failure: each failing curve once, with its first few failing comparisons.
    let describe = |id: usize| {
        let case = &cases[id];
        format!(
            "dim {}, degree {}, {}\n  knots   {:?}\n  weights {:?}\n  points  {:?}",
            case.dim,
            case.degree,
            if case.clamped { "clamped" } else { "unclamped" },
            case.knots,
            case.weights,
            case.points
        )
    };
    let report: String =
        PEERS.iter().zip(&tallies).map(|(peer, t)| t.failure_report(peer, describe)).collect();
    oracle.finish(&report);
}
