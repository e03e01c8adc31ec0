//! Tests of the analytic two-bone solver and the motion paths.

use super::*;
use crate::anim::{humanoid, Pose};
use crate::error::RigError;
use crate::rng::SplitMix64;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

const N: usize = 100_000;

fn unit3(rng: &mut SplitMix64) -> DVec3 {
    loop {
        let v = DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

fn dir2(a: f64) -> DVec2 {
    DVec2::new(a.cos(), a.sin())
}

/// A distance strictly inside the reachable annulus.
fn reachable(rng: &mut SplitMix64, c: &TwoBoneChain) -> f64 {
    let near = (c.l1() - c.l2()).abs();
    let far = c.reach();
    rng.f64_in(near + 1e-6 * far, far - 1e-6 * far)
}

#[test]
fn planar_solutions_match_the_cosine_rule() {
    let mut rng = SplitMix64::new(21);
    let mut worst_tip = 0.0_f64;
    let mut worst_len = 0.0_f64;
    let mut worst_closed = 0.0_f64;
    let mut worst_nearer = 0.0_f64;
    for _ in 0..N {
        let c = TwoBoneChain::new(rng.f64_in(0.2, 2.0), rng.f64_in(0.2, 2.0)).unwrap();
        let root = DVec2::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
        let cur = Angles2::new(rng.f64_in(-PI, PI), rng.f64_in(-PI, PI));
        let d = reachable(&mut rng, &c);
        let u = dir2(rng.f64_in(-PI, PI));
        let target = root + d * u;
        let s = c.solve_2d(root, cur, target, None, 0.0).unwrap();
        let scale = c.reach() + root.length();
        assert!(s.report.reached && s.report.case == Reach::Exact, "{:?}", s.report);
        // The independent closed form: elbow at a along u, ±h across.
        let (l1, l2) = (c.l1(), c.l2());
        let a = (d * d + l1 * l1 - l2 * l2) / (2.0 * d);
        let h = (l1 * l1 - a * a).max(0.0).sqrt();
        let perp = u.perp();
        let closed = [root + a * u + h * perp, root + a * u - h * perp];
        for (k, sol) in s.solutions.iter().enumerate() {
            let (e, t) = sol.positions(&c, root);
            worst_tip = worst_tip.max((t - target).length() / scale);
            worst_len = worst_len
                .max(((e - root).length() - l1).abs() / scale)
                .max(((t - e).length() - l2).abs() / scale);
            // Positive bend puts the elbow clockwise of the line: −perp.
            worst_closed = worst_closed.max((e - closed[1 - k]).length() / scale);
        }
        let (a0, a1) = (cur.distance(&s.solutions[0]), cur.distance(&s.solutions[1]));
        let other = s.solutions[1 - s.chosen];
        worst_nearer = worst_nearer.max(cur.distance(&s.angles) - cur.distance(&other));
        assert_eq!(s.chosen, usize::from(a1 < a0));
        assert!((s.solutions[0].elbow - cur.elbow).abs() <= PI + 1e-12);
        let (e_ang, t_ang) = s.angles.positions(&c, root);
        assert!(
            (s.tip - t_ang).length() <= 1e-12 * scale
                && (s.elbow - e_ang).length() <= 1e-11 * scale
        );
        // A preferred sign wins over minimal motion.
        let neg = c.solve_2d(root, cur, target, Some(Bend::Negative), 0.0).unwrap();
        assert_eq!(neg.chosen, 1);
        assert!(two_bone_wrap(neg.angles.elbow) <= 0.0);
    }
    assert!(worst_tip <= 1e-12, "tip error {worst_tip}");
    assert!(worst_len <= 1e-12, "length error {worst_len}");
    assert!(worst_closed <= 1e-9, "elbow vs closed form {worst_closed}");
    assert!(worst_nearer <= 0.0, "chosen farther by {worst_nearer}");
}

fn two_bone_wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

#[test]
fn planar_targets_out_of_reach_are_reported() {
    let mut rng = SplitMix64::new(22);
    for _ in 0..10_000 {
        let c = TwoBoneChain::new(rng.f64_in(0.2, 2.0), rng.f64_in(0.2, 2.0)).unwrap();
        let root = DVec2::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
        let cur = Angles2::new(rng.f64_in(-PI, PI), rng.f64_in(-PI, PI));
        let u = dir2(rng.f64_in(-PI, PI));
        let far = root + c.reach() * rng.f64_in(1.001, 3.0) * u;
        let s = c.solve_2d(root, cur, far, None, 0.0).unwrap();
        assert_eq!(s.report.case, Reach::TooFar);
        assert!(!s.report.reached && s.report.clamped);
        assert!((s.tip - (root + c.reach() * u)).length() < 1e-12 * c.reach() * 4.0);
        assert!((s.elbow - (root + c.l1() * u)).length() < 1e-12 * c.reach() * 4.0);
        assert!((s.report.reach - c.reach()).abs() < 1e-12 * 4.0 * c.reach());
        let near = (c.l1() - c.l2()).abs();
        if near > 1e-3 {
            let t = root + near * rng.f64_in(0.01, 0.99) * u;
            let s = c.solve_2d(root, cur, t, None, 0.0).unwrap();
            assert_eq!(s.report.case, Reach::TooNear);
            assert!((s.tip - (root + near * u)).length() < 1e-11 * c.reach());
            assert!((two_bone_wrap(s.angles.elbow).abs() - PI).abs() < 1e-12);
        }
        // At the root: the first bone keeps its direction.
        let s = c.solve_2d(root, cur, root, None, 0.0).unwrap();
        assert_eq!(s.report.case, Reach::AtRoot);
        assert_eq!(s.angles.shoulder, cur.shoulder);
    }
}

#[test]
fn spatial_solutions_keep_lengths_and_the_pole_plane() {
    let mut rng = SplitMix64::new(23);
    let (mut tip_err, mut len_err, mut plane_err, mut rot_err) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut minimal = 0.0_f64;
    for i in 0..N {
        let root = DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
        let (l1, l2) = (rng.f64_in(0.2, 2.0), rng.f64_in(0.2, 2.0));
        let elbow = root + l1 * unit3(&mut rng);
        let tip = elbow + l2 * unit3(&mut rng);
        let c = TwoBoneChain::from_points(root, elbow, tip).unwrap();
        let u = unit3(&mut rng);
        let target = root + reachable(&mut rng, &c) * u;
        let pole = (i % 2 == 0).then(|| root + 2.0 * unit3(&mut rng));
        let o = TwoBoneOptions { pole, ..TwoBoneOptions::default() };
        let s = solve_two_bone_3d(root, elbow, tip, target, &o).unwrap();
        let scale = c.reach() + root.length();
        assert!(s.report.reached, "{:?}", s.report);
        tip_err = tip_err.max((s.tip - target).length() / scale);
        len_err = len_err
            .max(((s.elbow - root).length() - c.l1()).abs() / scale)
            .max(((s.tip - s.elbow).length() - c.l2()).abs() / scale);
        // The rotations carry the old bones onto the new ones.
        let d1 = (elbow - root).normalize();
        let d2 = (tip - elbow).normalize();
        rot_err = rot_err
            .max((s.first * d1 - (s.elbow - root) / c.l1()).length())
            .max(((s.second * s.first) * d2 - (s.tip - s.elbow).normalize()).length());
        let e = s.elbow - root;
        if let Some(p) = pole {
            let n = (target - root).cross(p - root).normalize();
            plane_err = plane_err.max(e.dot(n).abs() / scale);
            let w = (p - root).reject_from(u);
            assert!(e.dot(w) >= -1e-12, "elbow on the far side of the pole");
        } else {
            // Nearest point of the circle of solutions to the current elbow:
            // no other point of the circle is nearer.
            let a = e.dot(u);
            let h = e.reject_from(u).length();
            let basis = u.any_orthonormal_pair();
            let here = (s.elbow - elbow).length();
            for k in 0..16 {
                let phi = k as f64 * PI / 8.0;
                let q = root + a * u + h * (phi.cos() * basis.0 + phi.sin() * basis.1);
                minimal = minimal.max(here - (q - elbow).length());
            }
        }
    }
    assert!(tip_err <= 1e-12, "tip error {tip_err}");
    assert!(len_err <= 1e-12, "length error {len_err}");
    assert!(plane_err <= 1e-12, "pole plane error {plane_err}");
    assert!(rot_err <= 1e-12, "rotation error {rot_err}");
    assert!(minimal <= 1e-12, "a circle point nearer by {minimal}");
}

#[test]
fn spatial_targets_out_of_reach_give_the_straight_chain() {
    let mut rng = SplitMix64::new(24);
    for _ in 0..10_000 {
        let root = DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
        let elbow = root + rng.f64_in(0.2, 2.0) * unit3(&mut rng);
        let tip = elbow + rng.f64_in(0.2, 2.0) * unit3(&mut rng);
        let c = TwoBoneChain::from_points(root, elbow, tip).unwrap();
        let u = unit3(&mut rng);
        let target = root + c.reach() * rng.f64_in(1.001, 5.0) * u;
        let s = c.solve_3d(root, elbow, tip, target, &TwoBoneOptions::default()).unwrap();
        let tol = 1e-12 * 4.0 * (c.reach() + root.length());
        assert_eq!(s.report.case, Reach::TooFar);
        assert!(!s.report.reached && s.report.clamped);
        assert!((s.tip - (root + c.reach() * u)).length() <= tol);
        assert!((s.elbow - (root + c.l1() * u)).length() <= tol);
        assert!((s.report.reach - c.reach()).abs() <= tol);
        assert!((s.report.error - (target - s.tip).length()).abs() <= tol);
        // At the root: the first bone keeps its direction, the chain folds.
        let s = c.solve_3d(root, elbow, tip, root, &TwoBoneOptions::default()).unwrap();
        assert_eq!(s.report.case, Reach::AtRoot);
        assert!(((s.elbow - root) / c.l1() - (elbow - root).normalize()).length() < 1e-12);
        assert!(((s.tip - root).length() - (c.l1() - c.l2()).abs()).abs() < tol);
    }
}

#[test]
fn soft_reach_eases_the_last_stretch() {
    let c = TwoBoneChain::new(1.0, 0.8).unwrap();
    let (root, elbow, tip) = (DVec3::ZERO, DVec3::new(0.5, 0.5, 0.0), DVec3::new(1.0, -0.1, 0.0));
    let soft = 0.1;
    let mut prev = 0.0;
    for k in 0..=400 {
        let d = 1.0 + k as f64 * 0.005; // 1.0 .. 3.0
        let o = TwoBoneOptions { softness: soft, ..TwoBoneOptions::default() };
        let s = c.solve_3d(root, elbow, tip, DVec3::new(d, 0.0, 0.0), &o).unwrap();
        let r = s.report.reach;
        assert!(r < c.reach() + 1e-15, "never past full extension: {r}");
        assert!(r >= prev, "reach grows with the distance");
        if d < c.reach() - soft - 1e-9 {
            assert_eq!(s.report.case, Reach::Exact);
            assert!((r - d).abs() < 1e-12);
        } else if d > c.reach() - soft + 1e-9 {
            assert!(r < d, "eased: {r} for {d}");
            assert!(!s.report.reached);
        }
        // Softness 0 is exact up to full extension.
        let e = c.solve_3d(root, elbow, tip, DVec3::new(d, 0.0, 0.0), &TwoBoneOptions::default());
        let e = e.unwrap();
        assert!((e.report.reach - d.min(c.reach())).abs() < 1e-12);
        prev = r;
    }
    // Continuous at the start of the soft zone, and close to L far away.
    let o = TwoBoneOptions { softness: soft, ..TwoBoneOptions::default() };
    let at = |d: f64| c.solve_3d(root, elbow, tip, DVec3::X * d, &o).unwrap().report.reach;
    assert!((at(1.7 + 1e-9) - (1.7 + 1e-9)).abs() < 1e-8);
    assert!((at(5.0) - c.reach()).abs() < 1e-6);
}

#[test]
fn the_humanoid_limbs_reach_in_f32() {
    let skeleton = humanoid::skeleton();
    let mut rng = SplitMix64::new(25);
    let limbs = [
        (["upper_arm_l", "forearm_l", "hand_l"], DVec3::new(0.0, 0.0, -1.0)),
        (["upper_arm_r", "forearm_r", "hand_r"], DVec3::new(0.0, 0.0, -1.0)),
        (["thigh_l", "shin_l", "foot_l"], DVec3::new(0.0, 0.0, 1.0)),
    ];
    let mut worst = 0.0_f64;
    for (names, pole_dir) in limbs {
        let j = names.map(|n| skeleton.find(n).unwrap());
        let rest = Pose::rest(&skeleton);
        let m = skeleton.model_matrices(&rest);
        let p = |k: usize| m[j[k]].w_axis.truncate().as_dvec3();
        let c = TwoBoneChain::from_points(p(0), p(1), p(2)).unwrap();
        for _ in 0..200 {
            let mut pose = rest.clone();
            let d = rng.f64_in(0.3, 0.95) * c.reach();
            let target = p(0) + d * unit3(&mut rng);
            let o = TwoBoneOptions { pole: Some(p(1) + pole_dir), ..TwoBoneOptions::default() };
            let r = solve_two_bone_skeleton(&skeleton, &mut pose, j, target, &o).unwrap();
            assert!(r.reached, "{r:?}");
            let m2 = skeleton.model_matrices(&pose);
            let tip = m2[j[2]].w_axis.truncate().as_dvec3();
            worst = worst.max((tip - target).length());
            // The root of the limb has not moved, the lengths are kept.
            let root = m2[j[0]].w_axis.truncate().as_dvec3();
            assert!((root - p(0)).length() < 1e-6);
            let elbow = m2[j[1]].w_axis.truncate().as_dvec3();
            assert!(((elbow - root).length() - c.l1()).abs() < 1e-5);
        }
    }
    assert!(worst < 1e-5, "tip error {worst}");
    // Not a chain: the right forearm does not descend from the left arm.
    let bad = ["upper_arm_l", "forearm_r", "hand_r"].map(|n| skeleton.find(n).unwrap());
    let mut pose = Pose::rest(&skeleton);
    let e = solve_two_bone_skeleton(&skeleton, &mut pose, bad, DVec3::ZERO, &Default::default());
    assert!(matches!(e, Err(RigError::NotAChain { .. })));
    // A bend limit that forbids the target is reported, and respected.
    let j = ["upper_arm_l", "forearm_l", "hand_l"].map(|n| skeleton.find(n).unwrap());
    let m = skeleton.model_matrices(&pose);
    let shoulder = m[j[0]].w_axis.truncate().as_dvec3();
    let o = TwoBoneOptions {
        pole: Some(shoulder + DVec3::new(0.0, -0.3, -1.0)),
        bend: Some((0.0, 90f64.to_radians())),
        ..TwoBoneOptions::default()
    };
    let target = shoulder + DVec3::new(0.0, -0.1, 0.0);
    let r = solve_two_bone_skeleton(&skeleton, &mut pose, j, target, &o).unwrap();
    assert_eq!(r.case, Reach::Limited);
    assert!(!r.reached);
    let m2 = skeleton.model_matrices(&pose);
    let q = |k: usize| m2[j[k]].w_axis.truncate().as_dvec3();
    let bend = (q(1) - q(0)).normalize().dot((q(2) - q(1)).normalize()).acos();
    assert!((bend - 90f64.to_radians()).abs() < 1e-4, "bend {bend}");
}

fn line_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let u = (b - a).normalize();
    (p - a).perp_dot(u).abs()
}

#[test]
fn a_straight_path_completes_on_the_line_without_flipping() {
    let c = TwoBoneChain::new(1.0, 0.8).unwrap();
    let root = DVec2::ZERO;
    let start = Angles2::new(-0.3, 1.2);
    let (_, from) = start.positions(&c, root);
    let to = DVec2::new(-0.4, 1.3);
    let o = PathOptions { step: 0.01, max_steps: 10_000 };
    let path = straight_path_2d(&c, root, start, to, &Limits2::default(), &o).unwrap();
    assert!(path.report.completed, "{:?}", path.report);
    assert_eq!(path.report.stop, PathStop::Completed);
    assert_eq!(path.report.steps, path.steps.len());
    let expected = ((to - from).length() / o.step).ceil() as usize + 1;
    assert_eq!(path.steps.len(), expected);
    assert!((path.steps.last().unwrap().tip - to).length() < 1e-12);
    for w in path.steps.windows(2) {
        let chord = (w[1].tip - w[0].tip).length();
        assert!(chord <= o.step * (1.0 + 1e-9), "chord {chord}");
        assert!(w[1].angles.elbow > 0.0, "the elbow stays on its branch");
        assert!((w[1].angles.elbow - w[0].angles.elbow).abs() < 0.1);
        assert!((w[1].angles.shoulder - w[0].angles.shoulder).abs() < 0.1);
    }
    for s in &path.steps {
        assert!(line_distance(s.tip, from, to) < 1e-12, "off the line");
    }
    // The wasteful route: the other branch, interpolated in joint space.
    let route = joint_space_route_2d(&c, root, start, to, path.steps.len() - 1).unwrap();
    let (good, bad) = (wasted_motion(&path.steps), wasted_motion(&route));
    assert!((route.last().unwrap().tip - to).length() < 1e-12);
    assert!(route.last().unwrap().angles.elbow < 0.0, "the far branch");
    assert!((good.straight - bad.straight).abs() < 1e-12);
    assert!(good.ratio() < 1.0 + 1e-9, "{}", good.ratio());
    assert!(bad.ratio() > 1.3 * good.ratio(), "{} vs {}", bad.ratio(), good.ratio());
    assert!(bad.joint_travel > 1.5 * good.joint_travel, "{bad:?} vs {good:?}");
}

#[test]
fn a_curved_path_stays_on_the_curve_in_2d_and_3d() {
    let c = TwoBoneChain::new(1.0, 1.0).unwrap();
    let root = DVec2::ZERO;
    let start = Angles2::new(0.2, 1.0);
    let (_, from) = start.positions(&c, root);
    let centre = DVec2::new(0.9, 0.2);
    let r = (from - centre).length();
    let a0 = (from - centre).to_angle();
    let arc = |t: f64| centre + r * dir2(a0 + 1.5 * t);
    let o = PathOptions { step: 0.005, max_steps: 100_000 };
    let path = motion_path_2d(&c, root, start, arc, &Limits2::default(), &o).unwrap();
    assert!(path.report.completed, "{:?}", path.report);
    for s in &path.steps {
        assert!(((s.tip - centre).length() - r).abs() < 1e-12);
        assert!(s.angles.elbow > 0.0);
    }
    for w in path.steps.windows(2) {
        let chord = (w[1].tip - w[0].tip).length();
        assert!(chord <= o.step * (1.0 + 1e-9));
    }
    // 3-D: a helix-like curve in front of the root, minimal motion.
    let root = DVec3::ZERO;
    let (elbow, tip) = (DVec3::new(0.0, -0.7, 0.7), DVec3::new(0.0, -1.4, 0.0));
    let c3 = TwoBoneChain::from_points(root, elbow, tip).unwrap();
    let curve = |t: f64| tip.lerp(DVec3::new(0.5, 0.2, 0.6), t) + 0.1 * (4.0 * t).sin() * DVec3::X;
    let p = motion_path_3d(&c3, root, elbow, tip, curve, &TwoBoneOptions::default(), &o).unwrap();
    assert!(p.report.completed, "{:?}", p.report);
    let mut t_prev = -1.0;
    for w in p.steps.windows(2) {
        assert!(w[1].parameter > t_prev);
        t_prev = w[1].parameter;
        assert!((w[1].tip - curve(w[1].parameter)).length() < 1e-12);
        assert!((w[1].tip - w[0].tip).length() <= o.step * (1.0 + 1e-9));
        // Minimal motion: the elbow moves about as much as the tip, never
        // across the circle.
        assert!((w[1].elbow - w[0].elbow).length() < 5.0 * o.step);
    }
}

#[test]
fn paths_stop_where_reach_or_a_limit_forbids() {
    let c = TwoBoneChain::new(1.0, 0.8).unwrap();
    let root = DVec2::ZERO;
    let start = Angles2::new(0.0, 1.0);
    let o = PathOptions { step: 0.01, max_steps: 10_000 };
    // Towards the root: the elbow must bend past its limit.
    let limits = Limits2 { shoulder: None, elbow: Some((0.0, 2.0)) };
    let path = straight_path_2d(&c, root, start, DVec2::new(0.15, 0.05), &limits, &o).unwrap();
    assert!(!path.report.completed);
    assert_eq!(path.report.stop, PathStop::JointLimit);
    let k = path.report.failed_step.unwrap();
    assert_eq!(k, path.steps.len());
    assert!(k > 10);
    for s in &path.steps {
        assert!(limits.allows(&s.angles));
    }
    let last = path.steps.last().unwrap().angles;
    let failed = path.report.failed_point.unwrap().truncate();
    let s = c.solve_2d(root, last, failed, None, 0.0).unwrap();
    assert!(s.angles.elbow > 2.0, "the refused point needs {}", s.angles.elbow);
    assert!(path.report.failed_parameter.unwrap() > 0.0);
    // A shoulder range stops it too.
    let limits = Limits2 { shoulder: Some((-0.5, 0.6)), elbow: None };
    let path = straight_path_2d(&c, root, start, DVec2::new(-1.0, 1.0), &limits, &o).unwrap();
    assert_eq!(path.report.stop, PathStop::JointLimit);
    assert!(path.steps.iter().all(|s| s.angles.shoulder <= 0.6));
    // Out of reach: the line leaves the annulus.
    let path =
        straight_path_2d(&c, root, start, DVec2::new(3.0, 0.0), &Limits2::default(), &o).unwrap();
    assert_eq!(path.report.stop, PathStop::OutOfReach(Reach::TooFar));
    let p = path.report.failed_point.unwrap();
    assert!(p.length() > c.reach());
    assert!(path.steps.last().unwrap().tip.length() <= c.reach());
    // 3-D: a bend limit refuses the points near the root.
    let (elbow, tip) = (DVec3::new(0.0, -0.7, 0.7), DVec3::new(0.0, -1.4, 0.0));
    let c3 = TwoBoneChain::from_points(elbow * 0.0, elbow, tip).unwrap();
    let tb = TwoBoneOptions { bend: Some((0.0, 2.0)), ..TwoBoneOptions::default() };
    let p = straight_path_3d(&c3, DVec3::ZERO, elbow, tip, DVec3::new(0.0, -0.1, 0.0), &tb, &o)
        .unwrap();
    assert_eq!(p.report.stop, PathStop::JointLimit);
    assert!(p.steps.iter().all(|s| s.bend <= 2.0 + 1e-12));
    assert!(!p.steps.is_empty());
}

#[test]
fn bad_input_is_refused() {
    assert!(matches!(TwoBoneChain::new(0.0, 1.0), Err(RigError::ZeroLengthBone { .. })));
    assert!(matches!(TwoBoneChain::new(1.0, 0.0), Err(RigError::ZeroLengthBone { .. })));
    assert!(matches!(TwoBoneChain::new(f64::NAN, 1.0), Err(RigError::Parameter(_))));
    assert!(matches!(TwoBoneChain::new(1.0, -2.0), Err(RigError::Parameter(_))));
    assert!(matches!(TwoBoneChain::new(f64::INFINITY, 1.0), Err(RigError::Parameter(_))));
    let (r, e, t) = (DVec3::ZERO, DVec3::X, DVec3::new(2.0, 0.0, 0.0));
    assert!(matches!(
        solve_two_bone_3d(r, r, t, DVec3::Y, &TwoBoneOptions::default()),
        Err(RigError::ZeroLengthBone { .. })
    ));
    let nan = DVec3::new(f64::NAN, 0.0, 0.0);
    let o = TwoBoneOptions::default();
    assert!(matches!(solve_two_bone_3d(r, e, t, nan, &o), Err(RigError::NotFinite { .. })));
    let pole = TwoBoneOptions { pole: Some(nan), ..o };
    assert!(matches!(solve_two_bone_3d(r, e, t, DVec3::Y, &pole), Err(RigError::NotFinite { .. })));
    let soft = TwoBoneOptions { softness: -0.1, ..o };
    assert!(matches!(solve_two_bone_3d(r, e, t, DVec3::Y, &soft), Err(RigError::Parameter(_))));
    let bend = TwoBoneOptions { bend: Some((1.0, 0.5)), ..o };
    assert!(matches!(solve_two_bone_3d(r, e, t, DVec3::Y, &bend), Err(RigError::Parameter(_))));
    let a = Angles2::new(0.0, 0.5);
    let nan2 = DVec2::new(0.0, f64::NAN);
    assert!(matches!(
        solve_two_bone_2d(1.0, 1.0, DVec2::ZERO, a, nan2, None, 0.0),
        Err(RigError::NotFinite { .. })
    ));
    let c = TwoBoneChain::new(1.0, 1.0).unwrap();
    let free = Limits2::default();
    for step in [0.0, -0.01, f64::NAN] {
        let o = PathOptions { step, max_steps: 100 };
        let p = straight_path_2d(&c, DVec2::ZERO, a, DVec2::new(1.0, 0.5), &free, &o);
        assert!(matches!(p, Err(RigError::Parameter(_))), "step {step}");
    }
    let o = PathOptions { step: 0.01, max_steps: MAX_PATH_STEPS + 1 };
    let p = straight_path_2d(&c, DVec2::ZERO, a, DVec2::new(1.0, 0.5), &free, &o);
    assert!(matches!(p, Err(RigError::Parameter(_))));
    // A path needing more steps than the cap.
    let o = PathOptions { step: 1e-9, max_steps: MAX_PATH_STEPS };
    let p = straight_path_2d(&c, DVec2::ZERO, a, DVec2::new(1.0, 0.5), &free, &o);
    assert!(matches!(p, Err(RigError::Parameter(_))));
    let o = PathOptions::default();
    let p = motion_path_2d(&c, DVec2::ZERO, a, |_| nan2, &free, &o);
    assert!(matches!(p, Err(RigError::NotFinite { .. })));
    assert!(joint_space_route_2d(&c, DVec2::ZERO, a, DVec2::X, 0).is_err());
}
