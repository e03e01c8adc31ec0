//! Tests of the chain solvers: the chapter's `IKapproach`, CCD and FABRIK.

use super::*;
use crate::anim::BallSocket;
use crate::error::RigError;
use crate::rng::SplitMix64;
use glam::{DQuat, DVec2, DVec3, Vec3};

fn random_axis(rng: &mut SplitMix64) -> DVec3 {
    DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0))
        .normalize_or(DVec3::Y)
}

fn target_of(linkage: &Linkage, e: &Effector, pose: &LinkagePose) -> DVec3 {
    e.frame(&linkage.frames(pose)).position
}

fn at(e: &Effector, t: DVec3) -> Effector {
    Effector { target: Target::Position(t), ..*e }
}

/// The largest hinge excess over its range (radians).
fn hinge_violation(linkage: &Linkage, pose: &LinkagePose) -> f64 {
    let mut worst = 0.0_f64;
    for (i, l) in linkage.links().iter().enumerate() {
        if let Dof::Hinge { min, max, .. } = l.dof {
            worst = worst.max(min - pose.angles[i]).max(pose.angles[i] - max);
        }
    }
    worst
}

fn at_a_limit(linkage: &Linkage, pose: &LinkagePose) -> bool {
    linkage.links().iter().enumerate().any(|(i, l)| match l.dof {
        Dof::Hinge { min, max, .. } => pose.angles[i] == min || pose.angles[i] == max,
        _ => false,
    })
}

/// A 3-D chain of six links: balls (one in a cone) and hinges about
/// different axes, hinge ranges that bite.
fn six_links() -> (Linkage, Effector) {
    let cone = BallSocket::cone(Vec3::X, 0.8, -0.5, 0.5).unwrap();
    let links = vec![
        Link::new("shoulder", None, DVec3::ZERO, Dof::Ball(None)),
        Link::new(
            "elbow",
            Some(0),
            DVec3::new(0.4, 0.0, 0.0),
            Dof::hinge(DVec3::Y, -0.7, 0.7).unwrap(),
        ),
        Link::new("forearm", Some(1), DVec3::new(0.35, 0.05, 0.0), Dof::Ball(Some(cone))),
        Link::new(
            "wrist",
            Some(2),
            DVec3::new(0.3, 0.0, 0.0),
            Dof::hinge(DVec3::Z, -0.7, 0.7).unwrap(),
        ),
        Link::new(
            "hand",
            Some(3),
            DVec3::new(0.2, 0.0, 0.05),
            Dof::hinge(DVec3::X, -0.7, 0.7).unwrap(),
        ),
        Link::new("finger", Some(4), DVec3::new(0.15, 0.0, 0.0), Dof::Ball(None)),
    ];
    let linkage = Linkage::new(links, Frame::IDENTITY).unwrap();
    let e = Effector::new(5, DVec3::new(0.1, 0.0, 0.0), Target::Position(DVec3::ZERO));
    (linkage, e)
}

/// Twenty balls, bones 0.05–0.1 long in random directions near `x`.
fn twenty_balls(rng: &mut SplitMix64) -> (Linkage, Effector) {
    let links = (0..20_usize)
        .map(|k| {
            let offset = if k == 0 {
                DVec3::ZERO
            } else {
                (DVec3::X + 0.2 * random_axis(rng)).normalize() * rng.f64_in(0.05, 0.1)
            };
            Link::new(format!("b{k}"), k.checked_sub(1), offset, Dof::Ball(None))
        })
        .collect();
    let linkage = Linkage::new(links, Frame::IDENTITY).unwrap();
    let e = Effector::new(19, DVec3::X * 0.08, Target::Position(DVec3::ZERO));
    (linkage, e)
}

fn twenty_hinges(rng: &mut SplitMix64) -> PlanarChain {
    let lengths: Vec<f64> = (0..20).map(|_| rng.f64_in(0.05, 0.1)).collect();
    PlanarChain::new(&lengths, -1.2, 1.2).unwrap()
}

/// Every hinge at one end of its range, alternately the top and the bottom.
fn at_the_limits(linkage: &Linkage) -> LinkagePose {
    let mut pose = LinkagePose::zero(linkage.len());
    for (i, l) in linkage.links().iter().enumerate() {
        if let Dof::Hinge { min, max, .. } = l.dof {
            pose.angles[i] = if i % 2 == 0 { max } else { min };
        }
    }
    pose
}

/// Calls of `ik_approach` from every hinge at a limit until the distance
/// is below 1e-6; every call must make it smaller and keep the limits.
/// Returns the calls needed and whether the solution found has a hinge at
/// a limit (the limit stopped it there).
fn approach_from_limits(linkage: &Linkage, e: &Effector, cap: usize) -> (usize, bool) {
    let options = ApproachOptions { rate: 0.5, max_turn: 0.5 };
    let mut pose = at_the_limits(linkage);
    let mut d = (e.target.position() - target_of(linkage, e, &pose)).length();
    for call in 1..=cap {
        let step = ik_approach(linkage, e, &mut pose, &options).unwrap();
        assert!(step.moved, "call {call}: no move at distance {d:e}");
        assert_eq!(step.before, d);
        assert!(step.after < step.before, "call {call}: {} → {}", step.before, step.after);
        assert!(hinge_violation(linkage, &pose) <= 1e-9);
        assert!(linkage.limit_violation(&pose) <= 1e-9, "{}", linkage.limit_violation(&pose));
        d = step.after;
        let actual = (e.target.position() - target_of(linkage, e, &pose)).length();
        assert_eq!(actual, d);
        if d < 1e-6 {
            return (call, at_a_limit(linkage, &pose));
        }
    }
    panic!("distance {d:e} after {cap} calls");
}

/// 40 random reachable targets (the fingertip at random angles within the
/// ±1 rad ranges), from every hinge at a limit, rate 0.5: below 1e-6 within
/// 200 calls (measured: mean 30, max 156; 38 of the 40 solutions keep a
/// hinge at its limit).
#[test]
fn approach_decreases_every_call_and_converges_in_2d() {
    let mut rng = SplitMix64::new(21);
    let lengths: Vec<f64> = (0..10).map(|_| rng.f64_in(0.3, 0.6)).collect();
    let chain = PlanarChain::new(&lengths, -1.0, 1.0).unwrap();
    let linkage = chain.linkage();
    let (mut worst, mut total, mut bites) = (0, 0, 0);
    for _ in 0..40 {
        let goal = LinkagePose::random(linkage, &mut rng, 1.0);
        let e = chain.effector(DVec2::ZERO);
        let e = at(&e, target_of(linkage, &e, &goal));
        let (calls, bit) = approach_from_limits(linkage, &e, 200);
        worst = worst.max(calls);
        total += calls;
        bites += usize::from(bit);
    }
    eprintln!(
        "2-D 10 bones, rate 0.5: calls to 1e-6 mean {} max {worst}; limit met in {bites}/40",
        total as f64 / 40.0
    );
    assert!(bites > 0, "the hinge ranges never bit");
}

/// 40 random reachable targets of the six-link chain (hinges in ±0.7,
/// balls turned up to 1 rad), from every hinge at a limit, rate 0.5: below
/// 1e-6 within 50 calls (measured: mean 21, max 24; 38 of 40 solutions
/// keep a hinge at its limit).
#[test]
fn approach_decreases_every_call_and_converges_in_3d() {
    let (linkage, e0) = six_links();
    let mut rng = SplitMix64::new(6);
    let (mut worst, mut total, mut bites) = (0, 0, 0);
    for _ in 0..40 {
        let goal = LinkagePose::random(&linkage, &mut rng, 1.0);
        let e = at(&e0, target_of(&linkage, &e0, &goal));
        let (calls, bit) = approach_from_limits(&linkage, &e, 50);
        worst = worst.max(calls);
        total += calls;
        bites += usize::from(bit);
    }
    eprintln!(
        "3-D 6 links, rate 0.5: calls to 1e-6 mean {} max {worst}; limit met in {bites}/40",
        total as f64 / 40.0
    );
    assert!(bites > 0, "the hinge ranges never bit");
}

#[test]
fn approach_toward_an_unreachable_target_stretches_the_chain() {
    let chain = PlanarChain::new(&[0.5, 0.4, 0.3, 0.45, 0.35], -1.5, 1.5).unwrap();
    let linkage = chain.linkage();
    let t = DVec2::new(0.7f64.cos(), 0.7f64.sin()) * chain.reach() * 1.5;
    let e = chain.effector(t);
    let mut pose = LinkagePose::zero(linkage.len());
    pose.angles.copy_from_slice(&[-0.5, 0.8, -0.6, 0.4, 0.9]);
    let solve =
        SolveOptions { max_iterations: 400, position_tolerance: 1e-6, ..SolveOptions::default() };
    let run = approach_until(linkage, &e, &mut pose, &ApproachOptions::default(), &solve).unwrap();
    for w in run.distances.windows(2) {
        assert!(w[1] <= w[0], "{} → {}", w[0], w[1]);
    }
    let floor = t.length() - chain.reach();
    let last = *run.distances.last().unwrap();
    eprintln!("unreachable: {} calls, distance − floor {:e}", run.report.iterations, last - floor);
    assert!(last - floor < 1e-6 && last >= floor - 1e-12, "{last} vs {floor}");
    assert!(!run.report.reached);
    assert_eq!(run.report.position_error, last);
}

/// 200 random reachable targets from the straight chain; returns the
/// iteration counts of the solves that reached 1e-4.
fn solve_many(
    solver: &dyn Solver,
    linkage: &Linkage,
    e0: &Effector,
    rng: &mut SplitMix64,
    spread: f64,
    fabrik: bool,
) -> Vec<usize> {
    let options =
        SolveOptions { position_tolerance: 1e-4, max_iterations: 500, ..SolveOptions::default() };
    let mut reached = Vec::new();
    let rest = linkage.frames(&LinkagePose::zero(linkage.len()));
    for _ in 0..200 {
        let goal = LinkagePose::random(linkage, rng, spread);
        let e = at(e0, target_of(linkage, e0, &goal));
        let mut pose = LinkagePose::zero(linkage.len());
        let report = solver.solve(linkage, &[e], &mut pose, &options).unwrap();
        assert!(report.iterations <= (options.restarts + 1) * options.max_iterations);
        assert!(hinge_violation(linkage, &pose) <= 1e-9);
        assert!(linkage.limit_violation(&pose) <= 1e-9);
        let f = linkage.frames(&pose);
        assert_eq!(report.reached, e.error(&f).0 <= 1e-4);
        if fabrik {
            for (i, l) in linkage.links().iter().enumerate().skip(1) {
                let p = l.parent.unwrap();
                let then = (rest[i].position - rest[p].position).length();
                let now = (f[i].position - f[p].position).length();
                assert!((now - then).abs() <= 1e-9, "bone {i}: {then} → {now}");
            }
        }
        if report.reached {
            reached.push(report.iterations);
        } else {
            eprintln!(
                "  missed: error {:e} after {} iterations",
                report.position_error, report.iterations
            );
        }
    }
    reached
}

fn stats(name: &str, its: &[usize]) {
    let mean = its.iter().sum::<usize>() as f64 / its.len().max(1) as f64;
    let max = its.iter().max().copied().unwrap_or(0);
    eprintln!("{name}: reached {}/200, iterations mean {mean:.1} max {max}", its.len());
}

#[test]
fn ccd_and_fabrik_reach_random_targets_with_twenty_balls() {
    let mut rng = SplitMix64::new(20);
    let (linkage, e) = twenty_balls(&mut rng);
    for (name, solver, fabrik) in [("ccd", &Ccd as &dyn Solver, false), ("fabrik", &Fabrik, true)] {
        let its = solve_many(solver, &linkage, &e, &mut rng, 0.5, fabrik);
        stats(&format!("{name}, 20 balls"), &its);
        assert!(its.len() >= 198, "{name}: {} of 200", its.len());
    }
}

#[test]
fn ccd_and_fabrik_reach_random_targets_with_twenty_limited_hinges() {
    let mut rng = SplitMix64::new(2020);
    let chain = twenty_hinges(&mut rng);
    let e = chain.effector(DVec2::ZERO);
    for (name, solver, fabrik) in [("ccd", &Ccd as &dyn Solver, false), ("fabrik", &Fabrik, true)] {
        let its = solve_many(solver, chain.linkage(), &e, &mut rng, 0.6, fabrik);
        stats(&format!("{name}, 20 hinges in ±1.2"), &its);
        assert!(its.len() >= 198, "{name}: {} of 200", its.len());
    }
}

/// Every joint and the effector on the ray from the root toward `t`, at
/// its cumulative bone length; the largest deviation.
fn straightness(linkage: &Linkage, e: &Effector, pose: &LinkagePose, t: DVec3) -> f64 {
    let f = linkage.frames(pose);
    let root = f[0].position;
    let dir = (t - root).normalize();
    let mut along = 0.0;
    let mut worst = 0.0_f64;
    let mut points: Vec<DVec3> = f.iter().map(|x| x.position).collect();
    points.push(e.frame(&f).position);
    for k in 1..points.len() {
        along += if k < f.len() { linkage.links()[k].offset.length() } else { e.point.length() };
        worst = worst.max((points[k] - (root + dir * along)).length());
    }
    worst
}

#[test]
fn unreachable_targets_straighten_the_chain() {
    let mut rng = SplitMix64::new(99);
    let (balls, eb) = twenty_balls(&mut rng);
    let chain = twenty_hinges(&mut rng);
    let eh = chain.effector(DVec2::ZERO);
    let options =
        SolveOptions { position_tolerance: 1e-4, max_iterations: 500, ..SolveOptions::default() };
    for (name, solver) in [("ccd", &Ccd as &dyn Solver), ("fabrik", &Fabrik)] {
        for (linkage, e, t, spread) in [
            (&balls, &eb, DVec3::new(1.0, 2.0, -1.5), 0.5),
            (chain.linkage(), &eh, DVec3::new(2.0, 1.0, 0.0), 0.3),
        ] {
            let e = at(e, t);
            let mut pose = LinkagePose::random(linkage, &mut rng, spread);
            let report = solver.solve(linkage, &[e], &mut pose, &options).unwrap();
            let s = straightness(linkage, &e, &pose, t);
            let reach: f64 = linkage.links().iter().skip(1).map(|l| l.offset.length()).sum::<f64>()
                + e.point.length();
            eprintln!(
                "{name} unreachable: {} iterations, off the ray by {s:e}, error {} floor {}",
                report.iterations,
                report.position_error,
                t.length() - reach
            );
            assert!(!report.reached);
            assert!(s < 1e-3, "{name}: {s}");
            assert!(report.position_error - (t.length() - reach) < 1e-6);
            assert!(hinge_violation(linkage, &pose) <= 1e-9);
        }
    }
}

#[test]
fn solvers_are_deterministic() {
    let (linkage, e0) = six_links();
    let mut rng = SplitMix64::new(3);
    let goal = LinkagePose::random(&linkage, &mut rng, 1.0);
    let e = at(&e0, target_of(&linkage, &e0, &goal));
    let start = LinkagePose::random(&linkage, &mut rng, 0.3);
    let bits = |p: &LinkagePose| -> Vec<u64> {
        p.angles
            .iter()
            .copied()
            .chain(p.rotations.iter().flat_map(|q| q.to_array()))
            .map(f64::to_bits)
            .collect()
    };
    let options = SolveOptions::default();
    for solver in [&Ccd as &dyn Solver, &Fabrik] {
        let (mut a, mut b) = (start.clone(), start.clone());
        let ra = solver.solve(&linkage, &[e], &mut a, &options).unwrap();
        let rb = solver.solve(&linkage, &[e], &mut b, &options).unwrap();
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(ra, rb);
        assert_ne!(bits(&a), bits(&start));
    }
    let (mut a, mut b) = (start.clone(), start.clone());
    let ra = approach_until(&linkage, &e, &mut a, &ApproachOptions::default(), &options).unwrap();
    let rb = approach_until(&linkage, &e, &mut b, &ApproachOptions::default(), &options).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(ra, rb);
}

#[test]
fn bad_input_is_refused() {
    let (linkage, e) = six_links();
    let mut pose = LinkagePose::zero(linkage.len());
    let options = SolveOptions::default();
    let nan = at(&e, DVec3::new(f64::NAN, 0.0, 0.0));
    for solver in [&Ccd as &dyn Solver, &Fabrik] {
        assert!(matches!(
            solver.solve(&linkage, &[], &mut pose, &options),
            Err(RigError::NoEffectors)
        ));
        assert!(matches!(
            solver.solve(&linkage, &[nan], &mut pose, &options),
            Err(RigError::NotFinite { .. })
        ));
        let mut short = LinkagePose::zero(2);
        assert!(matches!(
            solver.solve(&linkage, &[e], &mut short, &options),
            Err(RigError::Count { .. })
        ));
    }
    let approach = ApproachOptions::default();
    assert!(matches!(
        ik_approach(&linkage, &nan, &mut pose, &approach),
        Err(RigError::NotFinite { .. })
    ));
    for rate in [0.0, 1.5, f64::NAN] {
        let bad = ApproachOptions { rate, ..approach };
        assert!(matches!(ik_approach(&linkage, &e, &mut pose, &bad), Err(RigError::Parameter(_))));
    }
    assert!(matches!(
        approach_until(&linkage, &nan, &mut pose, &approach, &options),
        Err(RigError::NotFinite { .. })
    ));
    assert_eq!(pose, LinkagePose::zero(linkage.len()));
    // FABRIK takes one chain.
    assert!(matches!(
        Fabrik.solve(&linkage, &[e, e], &mut pose, &options),
        Err(RigError::Count { .. })
    ));
    assert!(matches!(PlanarChain::new(&[1.0, 0.0], -1.0, 1.0), Err(RigError::Parameter(_))));
    assert!(matches!(PlanarChain::new(&[], -1.0, 1.0), Err(RigError::Parameter(_))));
}

#[test]
fn zero_length_bones() {
    // Three hinges at one point (a wrist): FABRIK needs each bone's
    // direction and refuses; CCD turns them one by one and reaches.
    let z = DVec3::Z;
    let links = vec![
        Link::new("a", None, DVec3::ZERO, Dof::hinge(z, -3.0, 3.0).unwrap()),
        Link::new("b", Some(0), DVec3::X, Dof::hinge(z, -3.0, 3.0).unwrap()),
        Link::new("c", Some(1), DVec3::ZERO, Dof::hinge(DVec3::Y, -3.0, 3.0).unwrap()),
        Link::new("d", Some(2), DVec3::X * 0.5, Dof::hinge(z, -3.0, 3.0).unwrap()),
    ];
    let linkage = Linkage::new(links, Frame::IDENTITY).unwrap();
    let e = Effector::new(3, DVec3::X * 0.5, Target::Position(DVec3::new(0.8, 0.9, 0.3)));
    let options =
        SolveOptions { position_tolerance: 1e-6, max_iterations: 500, ..SolveOptions::default() };
    let mut pose = LinkagePose::zero(linkage.len());
    match Fabrik.solve(&linkage, &[e], &mut pose, &options) {
        Err(RigError::ZeroLengthBone { joint }) => assert_eq!(joint, "c"),
        other => panic!("{other:?}"),
    }
    assert_eq!(pose, LinkagePose::zero(linkage.len()));
    let at_joint = Effector { point: DVec3::ZERO, ..e };
    assert!(matches!(
        Fabrik.solve(&linkage, &[at_joint], &mut pose, &options),
        Err(RigError::ZeroLengthBone { .. })
    ));
    let report = Ccd.solve(&linkage, &[e], &mut pose, &options).unwrap();
    assert!(report.reached, "{report:?}");
    let approach = approach_until(
        &linkage,
        &e,
        &mut LinkagePose::zero(4),
        &ApproachOptions::default(),
        &options,
    )
    .unwrap();
    assert!(approach.report.reached, "{:?}", approach.report);
}

#[test]
fn a_frame_target_reports_its_orientation_error() {
    let chain = PlanarChain::new(&[1.0, 1.0, 1.0], -3.0, 3.0).unwrap();
    let linkage = chain.linkage();
    let turned = DQuat::from_rotation_x(1.0);
    let e = Effector::new(
        2,
        DVec3::X,
        Target::Frame(Frame { position: DVec3::new(1.5, 1.5, 0.0), rotation: turned }),
    );
    let options = SolveOptions::default();
    for solver in [&Ccd as &dyn Solver, &Fabrik] {
        let mut pose = LinkagePose::zero(3);
        let report = solver.solve(linkage, &[e], &mut pose, &options).unwrap();
        assert!(report.position_error <= options.position_tolerance, "{report:?}");
        assert!(report.rotation_error > 0.5, "{report:?}");
        assert!(!report.reached);
    }
}
