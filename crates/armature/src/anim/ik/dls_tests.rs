//! Tests of the damped least-squares solver and the reference arms.

use super::arms::{self, iiwa14, iiwa14_flange, iiwa14_home, planar, planar_tip};
use super::*;
use crate::anim::humanoid;
use crate::error::RigError;
use crate::rng::SplitMix64;
use glam::{DQuat, DVec3};

/// A random joint vector within the limits: hinges uniform in their
/// range, balls a random rotation of up to `ball` radians, clamped.
fn random_pose(linkage: &Linkage, rng: &mut SplitMix64, ball: f64) -> LinkagePose {
    let mut pose = LinkagePose::zero(linkage.len());
    for (i, l) in linkage.links().iter().enumerate() {
        match l.dof {
            Dof::Fixed => {}
            Dof::Hinge { min, max, .. } => pose.angles[i] = rng.f64_in(min, max),
            Dof::Ball(_) => {
                let axis =
                    DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0))
                        .normalize_or(DVec3::Y);
                pose.rotations[i] = DQuat::from_axis_angle(axis, rng.f64_in(0.0, ball));
            }
        }
    }
    linkage.clamp(&mut pose);
    pose
}

/// The flange frame of `pose`.
fn flange_frame(linkage: &Linkage, pose: &LinkagePose) -> Frame {
    let e = iiwa14_flange(Target::Position(DVec3::ZERO));
    e.frame(&linkage.frames(pose))
}

/// `n` reachable 6-D targets of the iiwa from FK of random limited joint
/// vectors.
fn iiwa_targets(n: usize, seed: u64) -> Vec<Frame> {
    let arm = iiwa14();
    let mut rng = SplitMix64::new(seed);
    (0..n).map(|_| flange_frame(&arm, &random_pose(&arm, &mut rng, 0.0))).collect()
}

fn bits(pose: &LinkagePose) -> Vec<u64> {
    pose.angles
        .iter()
        .map(|a| a.to_bits())
        .chain(pose.rotations.iter().flat_map(|q| q.to_array().map(f64::to_bits)))
        .collect()
}

#[test]
fn iiwa_fk_matches_the_data_sheet_geometry() {
    let arm = iiwa14();
    assert_eq!(arm.coordinate_count(), 7);
    // Straight up: the flange at 0.36 + 0.42 + 0.40 + 0.126 = 1.306 m.
    let f = flange_frame(&arm, &LinkagePose::zero(7));
    assert!((f.position - DVec3::new(0.0, 0.0, 1.306)).length() < 1e-12, "{}", f.position);
    // A2 at +90°: everything above the shoulder lies along +x (y × z = x).
    let mut pose = LinkagePose::zero(7);
    pose.angles[1] = std::f64::consts::FRAC_PI_2;
    let f = flange_frame(&arm, &pose);
    assert!((f.position - DVec3::new(0.946, 0.0, 0.36)).length() < 1e-12, "{}", f.position);
    // Limits are the data sheet's.
    for (l, deg) in arm.links().iter().zip(arms::IIWA14_LIMITS_DEG) {
        let Dof::Hinge { min, max, .. } = l.dof else { panic!("a hinge") };
        assert_eq!((min, max), (-deg.to_radians(), deg.to_radians()));
    }
}

/// The cold-start test: 1000 reachable frame targets of the 7-joint arm
/// from the bent home pose.
#[test]
fn iiwa_reaches_random_frame_targets_from_home() {
    let arm = iiwa14();
    let targets = iiwa_targets(1000, 0x11A4);
    let options = SolveOptions::default();
    let solver = Dls::default();
    let mut ws = DlsWorkspace::new();
    let (mut ok, mut iterations, mut worst_iterations, mut restarts) = (0, 0, 0, 0);
    for (t, target) in targets.iter().enumerate() {
        let mut pose = iiwa14_home();
        let effector = [iiwa14_flange(Target::Frame(*target))];
        let report = solver.solve_in(&mut ws, &arm, &effector, &mut pose, &options).unwrap();
        assert_eq!(arm.limit_violation(&pose), 0.0, "target {t}");
        // Check the pose itself, not only the report.
        let (pe, re) = effector[0].error(&arm.frames(&pose));
        assert_eq!((pe, re), (report.position_error, report.rotation_error), "target {t}");
        assert!(pe.is_finite() && re.is_finite());
        if pe < 1e-4 && re < 1e-3 {
            ok += 1;
        }
        assert_eq!(report.reached, pe <= 1e-5 && re <= 1e-4, "target {t}");
        iterations += report.iterations;
        worst_iterations = worst_iterations.max(report.iterations);
        restarts += report.restarts;
    }
    let rate = ok as f64 / targets.len() as f64;
    eprintln!(
        "iiwa cold start: {ok}/{} reached ({:.1} %), {:.1} iterations per solve (max \
         {worst_iterations}), {restarts} restarts in all",
        targets.len(),
        100.0 * rate,
        iterations as f64 / targets.len() as f64,
    );
    assert!(rate >= 0.995, "success rate {rate}");
}

#[test]
fn humanoid_reaches_with_both_hands() {
    let skeleton = humanoid::skeleton();
    let linkage = Linkage::from_skeleton(&skeleton, &humanoid::limits()).unwrap();
    let hands = [linkage.find("hand_l").unwrap(), linkage.find("hand_r").unwrap()];
    let point = DVec3::new(0.0, -0.09, 0.0);
    let mut rng = SplitMix64::new(0xB0D1);
    let options = SolveOptions::default();
    let mut reached = 0;
    let trials = 40;
    for trial in 0..trials {
        let mut goal = random_pose(&linkage, &mut rng, 1.5);
        goal.rotations[0] = DQuat::IDENTITY;
        let frames = linkage.frames(&goal);
        // One hand a full frame, the other a point.
        let effectors = [
            Effector::new(
                hands[0],
                point,
                Target::Frame(
                    Effector::new(hands[0], point, Target::Position(DVec3::ZERO)).frame(&frames),
                ),
            ),
            Effector::new(hands[1], point, Target::Position(frames[hands[1]].point(point))),
        ];
        let mut pose = LinkagePose::zero(linkage.len());
        let report = Dls::default().solve(&linkage, &effectors, &mut pose, &options).unwrap();
        let violation = linkage.limit_violation(&pose);
        assert!(violation <= 1e-6, "trial {trial}: violation {violation}");
        let f = linkage.frames(&pose);
        let (p0, r0) = effectors[0].error(&f);
        let (p1, _) = effectors[1].error(&f);
        if report.reached {
            assert!(p0 <= 1e-5 && r0 <= 1e-4 && p1 <= 1e-5, "trial {trial}: {p0} {r0} {p1}");
            reached += 1;
        }
    }
    eprintln!("humanoid, two hands: {reached}/{trials} reached");
    assert_eq!(reached, trials);
}

#[test]
fn unreachable_targets_are_reported_not_refused() {
    let skeleton = humanoid::skeleton();
    let linkage = Linkage::from_skeleton(&skeleton, &humanoid::limits()).unwrap();
    let hand = linkage.find("hand_l").unwrap();
    let far = DVec3::new(10.0, 1.0, 0.0);
    let effectors = [Effector::new(hand, DVec3::ZERO, Target::Position(far))];
    let mut pose = LinkagePose::zero(linkage.len());
    let options = SolveOptions { restarts: 2, ..SolveOptions::default() };
    let report = Dls::default().solve(&linkage, &effectors, &mut pose, &options).unwrap();
    assert!(!report.reached);
    assert!(report.position_error.is_finite() && report.position_error > 8.0);
    assert!(pose.angles.iter().all(|a| a.is_finite()));
    assert!(pose.rotations.iter().all(|q| q.is_finite()));
    assert!(linkage.limit_violation(&pose) <= 1e-6);
    // Stretched towards it: the hand is as far out as the shoulder allows
    // (the chest is 0.17 m out, the arm 0.53 m, spine and hips add a bit).
    let p = effectors[0].frame(&linkage.frames(&pose)).position;
    assert!((far - p).length() < 10.0 - 0.5, "hand at {p}");
    assert!(report.restarts == 2);

    // The 7-joint arm: a frame target out of reach.
    let arm = iiwa14();
    let target = Frame { position: DVec3::new(2.0, 0.0, 0.5), rotation: DQuat::IDENTITY };
    let mut pose = iiwa14_home();
    let report =
        Dls::default().solve(&arm, &[iiwa14_flange(Target::Frame(target))], &mut pose, &options);
    let report = report.unwrap();
    assert!(!report.reached && report.position_error > 0.69);
    assert_eq!(arm.limit_violation(&pose), 0.0);
}

#[test]
fn heavier_effector_wins_a_conflict() {
    // Both ends of one planar arm's tip pulled to two points it cannot
    // reach at once: the weights decide which it gets closer to.
    let arm = planar(3, 1.0, 2.5).unwrap();
    let a = DVec3::new(2.5, 0.5, 0.0);
    let b = DVec3::new(-1.0, 2.0, 0.0);
    let run = |wa: f64, wb: f64| {
        let mut ea = planar_tip(3, 1.0, Target::Position(a));
        let mut eb = planar_tip(3, 1.0, Target::Position(b));
        ea.weight = wa;
        eb.weight = wb;
        let mut pose = LinkagePose::zero(3);
        let options = SolveOptions { restarts: 0, ..SolveOptions::default() };
        let r = Dls::default().solve(&arm, &[ea, eb], &mut pose, &options).unwrap();
        assert!(!r.reached);
        let p = ea.frame(&arm.frames(&pose)).position;
        ((p - a).length(), (p - b).length())
    };
    let (da, db) = run(10.0, 1.0);
    let (ea, eb) = run(1.0, 10.0);
    assert!(da < ea && db > eb, "{da} {db} / {ea} {eb}");
    // With weight ratio 10 the tip sits near the weighted mean of the goals.
    assert!(da < db && eb < ea);
}

#[test]
fn hinge_limits_hold_and_locked_joints_let_the_others_work() {
    // A 4-joint planar arm with ±0.6 rad joints; goals from FK of poses
    // with some joints on their bounds.
    let arm = planar(4, 0.5, 0.6).unwrap();
    let mut rng = SplitMix64::new(7);
    let options = SolveOptions::default();
    for trial in 0..50 {
        let mut goal = random_pose(&arm, &mut rng, 0.0);
        goal.angles[trial % 4] = if trial % 2 == 0 { 0.6 } else { -0.6 };
        let tip = planar_tip(4, 0.5, Target::Position(DVec3::ZERO));
        let p = tip.frame(&arm.frames(&goal)).position;
        let e = planar_tip(4, 0.5, Target::Position(p));
        let mut pose = LinkagePose::zero(4);
        let r = Dls::default().solve(&arm, &[e], &mut pose, &options).unwrap();
        assert!(r.reached, "trial {trial}: {r:?}");
        for a in &pose.angles {
            assert!(a.abs() <= 0.6, "trial {trial}: {a}");
        }
    }
    // Straight along y needs the first joint at 90°: out of its range. The
    // best pose leans on the bounds and stays within them.
    let far = planar_tip(4, 0.5, Target::Position(DVec3::new(0.0, 2.0, 0.0)));
    let mut pose = LinkagePose::zero(4);
    let r = Dls::default().solve(&arm, &[far], &mut pose, &options).unwrap();
    assert!(!r.reached);
    assert_eq!(arm.limit_violation(&pose), 0.0);
    assert_eq!(pose.angles[0], 0.6, "{:?}", pose.angles);
}

#[test]
fn ball_joints_turn_in_their_parent_frame() {
    // Two unlimited balls with rest rotations on a turned base: the
    // exponential-map update must be carried into each joint's frame, or
    // the Gauss–Newton step points the wrong way and convergence is lost.
    let base = Frame {
        position: DVec3::new(0.1, 0.2, 0.3),
        rotation: DQuat::from_euler(glam::EulerRot::XYZ, 0.4, -0.7, 1.1),
    };
    let links = vec![
        Link::new("a", None, DVec3::ZERO, Dof::Ball(None)).with_rest(DQuat::from_euler(
            glam::EulerRot::ZYX,
            0.9,
            0.3,
            -0.5,
        )),
        Link::new("b", Some(0), DVec3::new(0.0, 0.5, 0.1), Dof::Ball(None))
            .with_rest(DQuat::from_euler(glam::EulerRot::ZYX, -1.2, 0.6, 0.2)),
        Link::new("c", Some(1), DVec3::new(0.2, 0.4, 0.0), Dof::Fixed),
    ];
    let linkage = Linkage::new(links, base).unwrap();
    let mut rng = SplitMix64::new(99);
    let options = SolveOptions { restarts: 0, ..SolveOptions::default() };
    for trial in 0..50 {
        let goal = random_pose(&linkage, &mut rng, 1.0);
        let f = linkage.frames(&goal);
        let point = DVec3::new(0.1, 0.1, 0.0);
        let frame = Effector::new(2, point, Target::Position(DVec3::ZERO)).frame(&f);
        let e = Effector::new(2, point, Target::Frame(frame));
        let mut pose = LinkagePose::zero(3);
        let r = Dls::default().solve(&linkage, &[e], &mut pose, &options).unwrap();
        assert!(r.reached, "trial {trial}: {r:?}");
        assert!(r.iterations <= 15, "trial {trial}: {} iterations", r.iterations);
    }
}

#[test]
fn limited_ball_stays_in_its_cone() {
    let cone = crate::anim::BallSocket::cone(glam::Vec3::Y, 0.5, -0.3, 0.3).unwrap();
    let links = vec![
        Link::new("a", None, DVec3::ZERO, Dof::Ball(Some(cone))),
        Link::new("b", Some(0), DVec3::Y, Dof::Fixed),
    ];
    let linkage = Linkage::new(links, Frame::IDENTITY).unwrap();
    // Straight out along x is 90° off the axis: beyond the 0.5 rad cone.
    let e = Effector::new(1, DVec3::ZERO, Target::Position(DVec3::X));
    let mut pose = LinkagePose::zero(2);
    let r = Dls::default().solve(&linkage, &[e], &mut pose, &SolveOptions::default()).unwrap();
    assert!(!r.reached);
    assert!(linkage.limit_violation(&pose) <= 1e-6, "{}", linkage.limit_violation(&pose));
    // On the cone's rim, towards the goal.
    let p = linkage.frames(&pose)[1].position;
    assert!((p.angle_between(DVec3::Y) - 0.5).abs() < 1e-3, "{p}");
    assert!(p.x > 0.4, "{p}");
}

#[test]
fn two_joint_planar_arm_uses_the_column_system() {
    // Two columns, three rows: the (JᵀJ + λ²I) branch.
    let arm = planar(2, 1.0, 3.0).unwrap();
    let goal = DVec3::new(0.8, 1.1, 0.0);
    let e = planar_tip(2, 1.0, Target::Position(goal));
    let mut pose = LinkagePose::zero(2);
    pose.angles[1] = 0.2;
    let r = Dls::default().solve(&arm, &[e], &mut pose, &SolveOptions::default()).unwrap();
    assert!(r.reached, "{r:?}");
    assert!(r.position_error <= 1e-5);
}

#[test]
fn solves_are_bit_identical_on_repeat() {
    let arm = iiwa14();
    let targets = iiwa_targets(20, 5);
    let run = || {
        let mut out = Vec::new();
        for t in &targets {
            let mut pose = iiwa14_home();
            let e = [iiwa14_flange(Target::Frame(*t))];
            let options =
                SolveOptions { max_iterations: 6, restarts: 3, ..SolveOptions::default() };
            let r = Dls::default().solve(&arm, &e, &mut pose, &options).unwrap();
            out.push((bits(&pose), r.iterations, r.restarts, r.position_error.to_bits()));
        }
        out
    };
    let a = run();
    assert_eq!(a, run());
    // The restarts did run (6 iterations are too few for some), and a
    // reused workspace gives the same bits as a fresh one.
    assert!(a.iter().any(|x| x.2 > 0));
    let mut ws = DlsWorkspace::new();
    for (t, expect) in targets.iter().zip(&a) {
        let mut pose = iiwa14_home();
        let e = [iiwa14_flange(Target::Frame(*t))];
        let options = SolveOptions { max_iterations: 6, restarts: 3, ..SolveOptions::default() };
        Dls::default().solve_in(&mut ws, &arm, &e, &mut pose, &options).unwrap();
        assert_eq!(&bits(&pose), &expect.0);
    }
}

#[test]
fn bad_input_is_refused() {
    let arm = iiwa14();
    let options = SolveOptions::default();
    let mut pose = iiwa14_home();
    let dls = Dls::default();
    assert!(matches!(dls.solve(&arm, &[], &mut pose, &options), Err(RigError::NoEffectors)));
    let nan = iiwa14_flange(Target::Position(DVec3::new(f64::NAN, 0.0, 0.0)));
    assert!(matches!(
        dls.solve(&arm, &[nan], &mut pose, &options),
        Err(RigError::NotFinite { .. })
    ));
    let good = iiwa14_flange(Target::Position(DVec3::new(0.5, 0.0, 0.5)));
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut e = good;
        e.weight = w;
        assert!(
            matches!(dls.solve(&arm, &[e], &mut pose, &options), Err(RigError::Parameter(_))),
            "weight {w}"
        );
    }
    let turned = Frame { position: DVec3::ONE, rotation: DQuat::from_xyzw(1.0, 1.0, 0.0, 0.0) };
    let bad_rotation = iiwa14_flange(Target::Frame(turned));
    assert!(matches!(
        dls.solve(&arm, &[bad_rotation], &mut pose, &options),
        Err(RigError::NotUnit { .. })
    ));
    let mut short = LinkagePose::zero(3);
    assert!(matches!(dls.solve(&arm, &[good], &mut short, &options), Err(RigError::Count { .. })));
    let mut nan_pose = iiwa14_home();
    nan_pose.angles[2] = f64::NAN;
    assert!(matches!(
        dls.solve(&arm, &[good], &mut nan_pose, &options),
        Err(RigError::NotFinite { .. })
    ));
    let zero_damping = Dls { damping: 0.0, ..Dls::default() };
    assert!(matches!(
        zero_damping.solve(&arm, &[good], &mut pose, &options),
        Err(RigError::Parameter(_))
    ));
    let bad_tolerance = SolveOptions { position_tolerance: -1.0, ..options };
    assert!(matches!(
        dls.solve(&arm, &[good], &mut pose, &bad_tolerance),
        Err(RigError::Parameter(_))
    ));
    // The pose is untouched by a refused solve.
    assert_eq!(pose, iiwa14_home());
    assert!(matches!(planar(0, 1.0, 1.0), Err(RigError::Parameter(_))));
    assert!(matches!(planar(2, -1.0, 1.0), Err(RigError::Parameter(_))));
}
