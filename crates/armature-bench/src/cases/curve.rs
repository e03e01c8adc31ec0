//! Curve evaluation against curvo 0.3.3.
//!
//! The main cases use [`CurveData::cubic50`] (degree 3, 50 control points,
//! non-uniform clamped knots with one double knot, weights in `[0.5, 2)`),
//! built once in each library from the same numbers, and the same parameters:
//! `n` values uniform in the domain, in random order (`random-u`: the honest
//! case for span search, whose branches cannot be predicted) and the same
//! values sorted (`sorted-u`: sampling order, where curvo's span-caching
//! evaluator applies).
//!
//! Three more curves, mapped onto the domain `[-3, 17]`, get the `point`
//! and `points_into` cases with their shape in the name: `p3 256-knots`
//! (260 control points), `p5` (degree 5, 50 control points) and
//! `p3 8-knots` (12 control points).
//!
//! Before any timing, each pair of batches is checked to agree to
//! [`AGREEMENT_TOL`](crate::harness::AGREEMENT_TOL) relative on every
//! parameter.

use crate::fixtures::{random_params, sorted, CurveData};
use crate::harness::{check_agree, BenchError, Case, Config, Peer};
use armature::curve::{basis_funs, basis_funs_d1, NurbsCurve3};
use glam::DVec3;
use nalgebra::{Point3, Vector3};
use std::hint::black_box;
use std::rc::Rc;

type Curvo = curvo::prelude::NurbsCurve3D<f64>;

/// The peer's name in the results.
pub const CURVO: &str = "curvo 0.3.3";

/// Seed of the parameter sequence.
const PARAM_SEED: u64 = 0x5EED_0001;

/// Shared inputs of the curve cases.
struct Inputs {
    /// Inserted into the case names (empty for the main curve).
    label: &'static str,
    ours: Rc<NurbsCurve3>,
    peer: Rc<Curvo>,
    random: Rc<[f64]>,
    sorted: Rc<[f64]>,
}

/// The curve cases for this run.
///
/// # Errors
/// [`BenchError::Disagree`] when armature and curvo give different points or
/// derivatives on the benchmark inputs.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let data = CurveData::cubic50();
    let random: Rc<[f64]> = random_params(cfg.n(), data.domain(), PARAM_SEED).into();
    let inputs = Inputs {
        label: "",
        ours: Rc::new(data.armature()),
        peer: Rc::new(data.curvo()),
        sorted: sorted(&random).into(),
        random,
    };
    let mut out = vec![
        point(&inputs, false)?,
        point(&inputs, true)?,
        points_into(&inputs, false)?,
        points_into(&inputs, true)?,
        point_d1(&inputs, false)?,
        point_d1(&inputs, true)?,
        basis(&inputs, false),
        basis(&inputs, true),
    ];
    // More shapes of knot vector: many knots (where a bisecting span search
    // would be deep), a higher degree, a short vector, on a domain that is
    // not [0, 1].
    for (label, degree, count, seed) in [
        (" p3 256-knots", 3, 260, 0x00A2_3A70_2E01_u64),
        (" p5", 5, 50, 0x00A2_3A70_2E02),
        (" p3 8-knots", 3, 12, 0x00A2_3A70_2E03),
    ] {
        let data = CurveData::rational(degree, count, seed).on_domain(-3.0, 17.0);
        let random: Rc<[f64]> = random_params(cfg.n(), data.domain(), PARAM_SEED).into();
        let inputs = Inputs {
            label,
            ours: Rc::new(data.armature()),
            peer: Rc::new(data.curvo()),
            sorted: sorted(&random).into(),
            random,
        };
        out.push(point(&inputs, false)?);
        out.push(points_into(&inputs, false)?);
        out.push(points_into(&inputs, true)?);
    }
    Ok(out)
}

fn order(sorted: bool) -> &'static str {
    if sorted {
        "sorted-u"
    } else {
        "random-u"
    }
}

fn a3(v: DVec3) -> [f64; 3] {
    v.to_array()
}

fn p3(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// `C(u)`: armature `NurbsCurve::point` against curvo `NurbsCurve::point_at`,
/// one call per parameter.
fn point(inp: &Inputs, is_sorted: bool) -> Result<Case, BenchError> {
    let name = format!("curve/point{} {}", inp.label, order(is_sorted));
    let params = if is_sorted { inp.sorted.clone() } else { inp.random.clone() };
    let ours_pts: Vec<[f64; 3]> = params.iter().map(|&u| a3(inp.ours.point(u))).collect();
    let peer_pts: Vec<[f64; 3]> = params.iter().map(|&u| p3(&inp.peer.point_at(u))).collect();
    check_agree(&name, "points", &params, &ours_pts, &peer_pts)?;

    let n = params.len();
    let (c, us) = (inp.ours.clone(), params.clone());
    let mut out = vec![DVec3::ZERO; n];
    let ours = Box::new(move || {
        let c = black_box(&*c);
        for (o, &u) in out.iter_mut().zip(black_box(&*us)) {
            *o = c.point(u);
        }
        black_box(&mut out);
    });
    let (c, us) = (inp.peer.clone(), params);
    let mut out = vec![Point3::origin(); n];
    let peer = Box::new(move || {
        let c = black_box(&*c);
        for (o, &u) in out.iter_mut().zip(black_box(&*us)) {
            *o = c.point_at(u);
        }
        black_box(&mut out);
    });
    Ok(Case {
        name,
        note: "NurbsCurve::point(u) vs curvo NurbsCurve::point_at(u), one call per parameter"
            .into(),
        evals: n,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: None,
        measured: None,
    })
}

/// A batch through each library's batch path: armature `points_into`
/// against, for sorted parameters, curvo's span-caching
/// `CurveEvaluator::point_at`, and for random ones curvo's plain `point_at`
/// (the evaluator's cache cannot help there).
fn points_into(inp: &Inputs, is_sorted: bool) -> Result<Case, BenchError> {
    let name = format!("curve/points_into{} {}", inp.label, order(is_sorted));
    let params = if is_sorted { inp.sorted.clone() } else { inp.random.clone() };
    let n = params.len();
    let mut ours_pts = vec![DVec3::ZERO; n];
    inp.ours.points_into(&params, &mut ours_pts);
    let ours_pts: Vec<[f64; 3]> = ours_pts.into_iter().map(a3).collect();
    let mut ev = inp.peer.evaluator();
    let peer_pts: Vec<[f64; 3]> = params.iter().map(|&u| p3(&ev.point_at(u))).collect();
    check_agree(&name, "points", &params, &ours_pts, &peer_pts)?;

    let (c, us) = (inp.ours.clone(), params.clone());
    let mut out = vec![DVec3::ZERO; n];
    let ours = Box::new(move || {
        black_box(&*c).points_into(black_box(&us), &mut out);
        black_box(&mut out);
    });
    let (c, us) = (inp.peer.clone(), params);
    let mut out = vec![Point3::origin(); n];
    let peer: Box<dyn FnMut()> = if is_sorted {
        Box::new(move || {
            let mut ev = black_box(&*c).evaluator();
            for (o, &u) in out.iter_mut().zip(black_box(&*us)) {
                *o = ev.point_at(u);
            }
            black_box(&mut out);
        })
    } else {
        Box::new(move || {
            let c = black_box(&*c);
            for (o, &u) in out.iter_mut().zip(black_box(&*us)) {
                *o = c.point_at(u);
            }
            black_box(&mut out);
        })
    };
    let note = if is_sorted {
        "NurbsCurve::points_into(params, out) vs curvo CurveEvaluator::point_at(u) \
         (remembers the last span)"
    } else {
        "NurbsCurve::points_into(params, out) vs curvo NurbsCurve::point_at(u)"
    };
    Ok(Case {
        name,
        note: note.into(),
        evals: n,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: None,
        measured: None,
    })
}

/// `(C(u), C'(u))`: armature `point_and_derivative` against curvo
/// `rational_derivatives(u, 1)`.
fn point_d1(inp: &Inputs, is_sorted: bool) -> Result<Case, BenchError> {
    let name = format!("curve/point+d1 {}", order(is_sorted));
    let params = if is_sorted { inp.sorted.clone() } else { inp.random.clone() };
    let (mut op, mut od, mut pp, mut pd) = (vec![], vec![], vec![], vec![]);
    for &u in params.iter() {
        let (p, d) = inp.ours.point_and_derivative(u);
        op.push(a3(p));
        od.push(a3(d));
        let r = inp.peer.rational_derivatives(u, 1);
        pp.push(v3(&r[0]));
        pd.push(v3(&r[1]));
    }
    check_agree(&name, "points", &params, &op, &pp)?;
    check_agree(&name, "first derivatives", &params, &od, &pd)?;

    let n = params.len();
    let (c, us) = (inp.ours.clone(), params.clone());
    let mut out = vec![(DVec3::ZERO, DVec3::ZERO); n];
    let ours = Box::new(move || {
        let c = black_box(&*c);
        for (o, &u) in out.iter_mut().zip(black_box(&*us)) {
            *o = c.point_and_derivative(u);
        }
        black_box(&mut out);
    });
    let (c, us) = (inp.peer.clone(), params);
    let mut out = vec![(Vector3::zeros(), Vector3::zeros()); n];
    let peer = Box::new(move || {
        let c = black_box(&*c);
        for (o, &u) in out.iter_mut().zip(black_box(&*us)) {
            let r = c.rational_derivatives(u, 1);
            *o = (r[0], r[1]);
        }
        black_box(&mut out);
    });
    Ok(Case {
        name,
        note: "NurbsCurve::point_and_derivative(u) vs curvo NurbsCurve::rational_derivatives(u, 1)"
            .into(),
        evals: n,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: None,
        measured: None,
    })
}

/// The `p + 1 = 4` basis functions of a span (`d1`: and their first
/// derivatives), spans found beforehand, random-order parameters. No peer:
/// curvo's only public equivalent, `KnotVector::basis_functions`, returns a
/// fresh `Vec` (three allocations per call), which would time the allocator.
fn basis(inp: &Inputs, d1: bool) -> Case {
    let kv = inp.ours.knot_vector();
    let p = kv.degree();
    assert_eq!(p, 3);
    let work: Vec<(usize, f64)> = inp.random.iter().map(|&u| (kv.find_span(u), u)).collect();
    let n = work.len();
    let c = inp.ours.clone();
    let (name, note, ours): (_, _, Box<dyn FnMut()>) = if d1 {
        let mut out = vec![([0.0; 4], [0.0; 4]); n];
        (
            "curve/basis_funs_d1 p=3",
            "basis_funs_d1(span, u, 3, ..): N and N' of one span, per call; span given",
            Box::new(move || {
                let k = black_box(c.knots());
                for (o, &(s, u)) in out.iter_mut().zip(black_box(&work)) {
                    basis_funs_d1(s, u, 3, k, &mut o.0, &mut o.1);
                }
                black_box(&mut out);
            }),
        )
    } else {
        let mut out = vec![[0.0; 4]; n];
        (
            "curve/basis_funs p=3",
            "basis_funs(span, u, 3, ..): the 4 non-zero N of one span, per call; span given",
            Box::new(move || {
                let k = black_box(c.knots());
                for (o, &(s, u)) in out.iter_mut().zip(black_box(&work)) {
                    basis_funs(s, u, 3, k, o);
                }
                black_box(&mut out);
            }),
        )
    };
    Case {
        name: name.into(),
        note: note.into(),
        evals: n,
        ours,
        peer: None,
        flops: None,
        measured: None,
    }
}
