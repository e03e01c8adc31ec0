//! Tests of blending, joint constraints and the built-in humanoid's motions.

use super::*;
use crate::rng::SplitMix64;
use glam::{Quat, Vec3};
use std::f32::consts::FRAC_PI_2;

/// The rotation angle between two unit quaternions, accurate near zero
/// (glam's `angle_between` takes an `acos` of a dot product near 1, whose
/// f32 round-off is about 1e-3 rad).
fn angle(a: Quat, b: Quat) -> f32 {
    let d = a.conjugate() * b;
    2.0 * glam::Vec3::new(d.x, d.y, d.z).length().atan2(d.w.abs())
}

fn random_quat(rng: &mut SplitMix64) -> Quat {
    let v = glam::Vec4::new(
        rng.f32_in(-1.0, 1.0),
        rng.f32_in(-1.0, 1.0),
        rng.f32_in(-1.0, 1.0),
        rng.f32_in(-1.0, 1.0),
    );
    Quat::from_vec4(v.normalize())
}

fn random_pose(s: &Skeleton, rng: &mut SplitMix64) -> Pose {
    let mut p = Pose::rest(s);
    for j in 0..s.len() {
        p.rotations[j] = random_quat(rng);
        p.translations[j] += Vec3::new(rng.f32_in(-0.1, 0.1), rng.f32_in(-0.1, 0.1), 0.0);
        p.scales[j] = Vec3::splat(rng.f32_in(0.5, 1.5));
    }
    p
}

#[test]
fn blend_weights_normalise_and_fall_back_to_rest() {
    let s = humanoid::skeleton();
    let mut rng = SplitMix64::new(3);
    let (a, b) = (random_pose(&s, &mut rng), random_pose(&s, &mut rng));
    let mut one = Pose::default();
    let mut two = Pose::default();
    blend_weighted(&s, &[(&a, 0.25), (&b, 0.75)], None, &mut one).unwrap();
    blend_weighted(&s, &[(&a, 1.0), (&b, 3.0)], None, &mut two).unwrap();
    for j in 0..s.len() {
        assert!((one.translations[j] - two.translations[j]).length() < 1e-6);
        assert!(angle(one.rotations[j], two.rotations[j]) < 1e-3);
        assert!((one.rotations[j].length() - 1.0).abs() < 1e-5);
        let t = a.translations[j] * 0.25 + b.translations[j] * 0.75;
        assert!((one.translations[j] - t).length() < 1e-6);
    }
    // A pose of weight 1 alone is itself (rotations up to sign).
    blend_weighted(&s, &[(&a, 1.0), (&b, 0.0)], None, &mut one).unwrap();
    for j in 0..s.len() {
        assert!(angle(one.rotations[j], a.rotations[j]) < 1e-3);
    }
    // Vanishing weights: the rest pose.
    blend_weighted(&s, &[(&a, 0.0), (&b, 0.0)], None, &mut one).unwrap();
    assert_eq!(one, Pose::rest(&s));
    // Two rotations about one axis blend to the weighted angle.
    let mut p0 = Pose::rest(&s);
    let mut p1 = Pose::rest(&s);
    p0.rotations[7] = Quat::from_rotation_x(0.2);
    p1.rotations[7] = -Quat::from_rotation_x(0.6); // other hemisphere, same rotation
    blend_weighted(&s, &[(&p0, 0.5), (&p1, 0.5)], None, &mut one).unwrap();
    assert!(angle(one.rotations[7], Quat::from_rotation_x(0.4)) < 1e-5);
    assert!(blend_weighted(&s, &[(&a, -1.0)], None, &mut one).is_err());
}

#[test]
fn additive_reference_is_identity_and_masks_keep_the_base() {
    let s = humanoid::skeleton();
    let mut rng = SplitMix64::new(11);
    let base = random_pose(&s, &mut rng);
    let reference = random_pose(&s, &mut rng);
    let mut out = base.clone();
    apply_layers(&mut out, &[Layer::additive(&reference, &reference, 1.0)]).unwrap();
    for j in 0..s.len() {
        assert!(angle(out.rotations[j], base.rotations[j]) < 1e-3, "joint {j}");
        assert!((out.translations[j] - base.translations[j]).length() < 1e-6);
        assert!((out.scales[j] - base.scales[j]).length() < 1e-6);
    }
    // An additive layer of reference·Δ adds Δ.
    let mut lean = reference.clone();
    let delta = Quat::from_rotation_x(0.3);
    lean.rotations[2] = reference.rotations[2] * delta;
    let mut out = base.clone();
    apply_layers(&mut out, &[Layer::additive(&lean, &reference, 1.0)]).unwrap();
    assert!(angle(out.rotations[2], base.rotations[2] * delta) < 1e-3);
    // A masked layer: the upper body takes the wave, the legs keep the base.
    let wave = random_pose(&s, &mut rng);
    let mask = subtree_mask(&s, s.find("chest").unwrap());
    let mut out = base.clone();
    apply_layers(&mut out, &[Layer::new(&wave, 1.0).with_mask(&mask)]).unwrap();
    for j in 0..s.len() {
        let want = if mask[j] > 0.0 { &wave } else { &base };
        assert!(angle(out.rotations[j], want.rotations[j]) < 1e-3, "joint {}", s.name(j));
        assert_eq!(out.translations[j], want.translations[j], "joint {}", s.name(j));
    }
    assert_eq!(mask[s.find("hand_l").unwrap()], 1.0);
    assert_eq!(mask[s.find("shin_r").unwrap()], 0.0);
    assert!(apply_layers(&mut out, &[Layer::new(&wave, 1.5)]).is_err());
}

#[test]
fn crossfades_are_smooth_and_end_in_the_new_clip() {
    let s = humanoid::skeleton();
    let walk = humanoid::walk(&s, &humanoid::Gait::default()).unwrap();
    let run = humanoid::run(&s, &humanoid::Gait::run()).unwrap();
    let mut animator = Animator::new(vec![walk.clone(), run.clone()], Wrap::Loop);
    let mut pose = Pose::rest(&s);
    animator.advance(0.3).unwrap();
    animator.pose_into(&s, &mut pose).unwrap();
    assert_eq!(pose, walk.sample(&s, 0.3, Wrap::Loop));
    animator.crossfade_to(1, 0.4).unwrap();
    let mut prev = pose.clone();
    for _ in 0..20 {
        animator.advance(0.01).unwrap();
        animator.pose_into(&s, &mut pose).unwrap();
        for j in 0..s.len() {
            assert!(angle(pose.rotations[j], prev.rotations[j]) < 0.2, "a jump in the fade");
        }
        prev = pose.clone();
    }
    animator.advance(0.3).unwrap();
    animator.pose_into(&s, &mut pose).unwrap();
    assert_eq!(animator.current(), 1);
    assert_eq!(pose, run.sample(&s, animator.time(), Wrap::Loop));
    assert!((crossfade_weight(0.2, 0.4) - 0.5).abs() < 1e-6);
    assert!(animator.advance(f32::NAN).is_err());
    assert!(animator.crossfade_to(7, 0.1).is_err());
}

#[test]
fn hinge_projection_is_the_nearest_allowed_rotation() {
    let h = Hinge::new(Vec3::X, -0.5, 1.5).unwrap();
    let mut rng = SplitMix64::new(5);
    for _ in 0..300 {
        let q = random_quat(&mut rng);
        let p = h.project(q);
        let (_, twist) = swing_twist(p, Vec3::X);
        let a = twist_angle(twist, Vec3::X);
        assert!((-0.5 - 1e-5..=1.5 + 1e-5).contains(&a), "{a}");
        assert!(angle(p, h.rotation(a)) < 1e-3);
        // Nearer than every sampled allowed rotation.
        let d = angle(p, q);
        for k in 0..=200 {
            let b = -0.5 + 2.0 * k as f32 / 200.0;
            assert!(d <= angle(h.rotation(b), q) + 2e-3, "{d} > at {b}");
        }
    }
    assert!(Hinge::new(Vec3::ZERO, 0.0, 1.0).is_err());
    assert!(Hinge::new(Vec3::X, 1.0, 0.0).is_err());
}

#[test]
fn ball_socket_projection_lies_inside_and_is_nearest_in_the_chart() {
    let cone = BallSocket::new(Vec3::new(0.0, -1.0, 0.0), Vec3::Z, [2.6, 0.8, 0.5, 1.9], -0.7, 1.2)
        .unwrap();
    let mut rng = SplitMix64::new(9);
    // Allowed chart points, sampled densely.
    let mut allowed = Vec::new();
    for i in 0..=60 {
        for k in 0..=60 {
            let (x, y) = (-0.8 + 3.4 * i as f32 / 60.0, -1.9 + 2.4 * k as f32 / 60.0);
            if cone.allows_chart([x, y], 0.0, 0.0) {
                allowed.push([x, y]);
            }
        }
    }
    for _ in 0..300 {
        let q = random_quat(&mut rng);
        let p = cone.project(q);
        assert!((p.length() - 1.0).abs() < 1e-5);
        assert!(cone.allows(p, 1e-3), "projection outside: {:?}", cone.chart(p));
        let ((tq, thq), (tp, thp)) = (cone.chart(q), cone.chart(p));
        if cone.allows(q, 0.0) {
            assert!(angle(p, q) < 1e-3);
            continue;
        }
        let d2 = |a: [f32; 2], b: [f32; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
        let dp = d2(tq, tp);
        for a in &allowed {
            assert!(dp <= d2(tq, *a) + 1e-4, "a sampled allowed point is nearer");
        }
        let theta = thq.clamp(-0.7, 1.2);
        assert!((thp - theta).abs() < 1e-3 || (thq.abs() > 2.5), "twist {thp} vs {theta}");
    }
    // The chart inverts.
    let q = cone.from_chart([0.3, -0.4], 0.5);
    let (t, th) = cone.chart(q);
    assert!((t[0] - 0.3).abs() < 1e-5 && (t[1] + 0.4).abs() < 1e-5 && (th - 0.5).abs() < 1e-5);
    assert!(BallSocket::new(Vec3::Y, Vec3::Z, [0.0, 1.0, 1.0, 1.0], 0.0, 0.0).is_err());
    assert!(BallSocket::new(Vec3::Y, Vec3::Z, [1.0; 4], 0.5, -0.5).is_err());
}

#[test]
fn a_twist_spread_over_two_bones_gives_each_half() {
    let chain = TwistChain::new(-Vec3::Y, 2).unwrap();
    let swing = Quat::from_rotation_x(0.4);
    let twist = Quat::from_axis_angle(-Vec3::Y, 2.0);
    let (s, per) = chain.spread(swing * twist);
    assert!(angle(s, swing) < 1e-5);
    assert!((twist_angle(per, -Vec3::Y) - 1.0).abs() < 1e-5);
    assert!(angle(s * per * per, swing * twist) < 1e-5);
    let three = TwistChain::new(Vec3::Z, 3).unwrap();
    let (_, per) = three.spread(Quat::from_rotation_z(-1.5));
    assert!((twist_angle(per, Vec3::Z) + 0.5).abs() < 1e-5);
    assert!(TwistChain::new(Vec3::Z, 0).is_err());
}

#[test]
fn humanoid_limits_hold_its_rest_pose_and_refuse_hyperextension() {
    let s = humanoid::skeleton();
    let limits = humanoid::limits();
    assert_eq!(limits.len(), s.len());
    let rest = Pose::rest(&s);
    for j in 0..s.len() {
        let p = limits[j].project(Quat::IDENTITY, rest.rotations[j]);
        assert!(angle(p, rest.rotations[j]) < 1e-4, "{}", s.name(j));
    }
    // A knee bent forwards (hyperextended) is projected to straight.
    let knee = s.find("shin_l").unwrap();
    let bad = Quat::from_rotation_x(-0.5);
    let p = limits[knee].project(Quat::IDENTITY, bad);
    assert!(angle(p, Quat::IDENTITY) < 1e-4);
    // An arm raised forward 100° is allowed; backward 100° is not.
    let shoulder = s.find("upper_arm_l").unwrap();
    let fwd = Quat::from_rotation_x(-100f32.to_radians());
    assert!(angle(limits[shoulder].project(Quat::IDENTITY, fwd), fwd) < 1e-3);
    let back = Quat::from_rotation_x(100f32.to_radians());
    let p = limits[shoulder].project(Quat::IDENTITY, back);
    assert!((angle(p, Quat::IDENTITY) - 50f32.to_radians()).abs() < 1e-2);
}

#[test]
fn gaits_loop_and_carry_root_motion() {
    let s = humanoid::skeleton();
    for (gait, mut clip) in [
        (humanoid::Gait::default(), humanoid::walk(&s, &humanoid::Gait::default()).unwrap()),
        (humanoid::Gait::run(), humanoid::run(&s, &humanoid::Gait::run()).unwrap()),
    ] {
        assert!((clip.duration() - gait.period).abs() < 1e-6);
        let a = clip.sample(&s, 0.0, Wrap::Clamp);
        let b = clip.sample(&s, gait.period, Wrap::Clamp);
        // Rotations loop; the root travels speed × period.
        for j in 0..s.len() {
            assert!(angle(a.rotations[j], b.rotations[j]) < 1e-4, "{}", s.name(j));
        }
        let travel = b.translations[0] - a.translations[0];
        assert!((travel.z - gait.speed * gait.period).abs() < 1e-4, "{travel}");
        let rm = clip.extract_root_motion(0, s.len(), Vec3::new(1.0, 0.0, 1.0)).unwrap();
        assert!((rm.displacement.z - gait.speed * gait.period).abs() < 1e-4);
        assert!((rm.velocity().z - gait.speed).abs() < 1e-4);
        // In place now: no jump across the loop, and no travel mid-cycle
        // beyond the sway.
        let (a, b) = (clip.sample(&s, 0.0, Wrap::Clamp), clip.sample(&s, gait.period, Wrap::Clamp));
        assert!((a.translations[0] - b.translations[0]).length() < 1e-4);
        let mut prev = a.clone();
        for k in 1..=100 {
            let t = gait.period * k as f32 / 100.0;
            let p = clip.sample(&s, t, Wrap::Loop);
            assert!(p.translations[0].z.abs() < 0.02, "{}", p.translations[0]);
            for j in 0..s.len() {
                assert!(angle(p.rotations[j], prev.rotations[j]) < 0.25, "{} at {t}", s.name(j));
            }
            prev = p;
        }
    }
    assert!(humanoid::walk(&s, &humanoid::Gait { period: 0.0, ..Default::default() }).is_err());
    let other = Skeleton::new(vec![Joint::new("x", None, Vec3::ZERO)]).unwrap();
    assert!(humanoid::walk(&other, &humanoid::Gait::default()).is_err());
}

#[test]
fn the_jump_flight_is_ballistic_to_its_height() {
    let s = humanoid::skeleton();
    let params = humanoid::JumpParams { height: 0.5, distance: 0.3, rate: 60.0 };
    let clip = humanoid::jump(&s, &params).unwrap();
    let [crouch, push, flight, _, _] = humanoid::jump_phases(&params);
    let t_off = crouch + push;
    // Flight time 2√(2h/g) and apex h above take-off.
    assert!((flight - 2.0 * (2.0 * 0.5 / humanoid::GRAVITY).sqrt()).abs() < 1e-6);
    let y0 = clip.sample(&s, t_off, Wrap::Clamp).translations[0].y;
    let apex = clip.sample(&s, t_off + 0.5 * flight, Wrap::Clamp).translations[0].y;
    assert!((apex - y0 - 0.5).abs() < 2e-3, "apex {}", apex - y0);
    let v = (2.0 * humanoid::GRAVITY * 0.5).sqrt();
    for k in 0..=20 {
        let tf = flight * k as f32 / 20.0;
        let y = clip.sample(&s, t_off + tf, Wrap::Clamp).translations[0].y;
        let exact = y0 + v * tf - 0.5 * humanoid::GRAVITY * tf * tf;
        assert!((y - exact).abs() < 2e-3, "{tf}: {y} vs {exact}");
    }
    let end = clip.sample(&s, clip.duration(), Wrap::Clamp);
    assert!((end.translations[0] - Vec3::new(0.0, humanoid::HIP_HEIGHT, 0.3)).length() < 1e-4);
    assert!(
        humanoid::jump(&s, &humanoid::JumpParams { height: -1.0, ..Default::default() }).is_err()
    );
}

#[test]
fn falling_over_takes_the_rigid_rod_time_and_ends_lying_down() {
    let s = humanoid::skeleton();
    let params = humanoid::FallParams::default();
    let clip = humanoid::fall_over(&s, &params).unwrap();
    // Energy: t = ∫ dθ / √((3g/L)(cos θ₀ − cos θ)), by an independent
    // quadrature (substitution-free midpoint rule on a fine grid, the
    // endpoint singularity integrated analytically near θ₀).
    let l = 2.0 * f64::from(humanoid::HIP_HEIGHT - humanoid::ANKLE_HEIGHT);
    let k = 3.0 * f64::from(humanoid::GRAVITY) / l;
    let th0 = f64::from(params.lean);
    let n = 200_000;
    let (a, b) = (th0, std::f64::consts::FRAC_PI_2);
    // Near θ₀: cos θ₀ − cos θ ≈ sin θ₀ (θ − θ₀), ∫ dθ/√(k sin θ₀ (θ−θ₀)) = 2√(δ/(k sin θ₀)).
    let delta = 1e-6;
    let mut t = 2.0 * (delta / (k * th0.sin())).sqrt();
    let h = (b - a - delta) / f64::from(n);
    for i in 0..n {
        let th = a + delta + (f64::from(i) + 0.5) * h;
        t += h / (k * (th0.cos() - th.cos())).sqrt();
    }
    let rel = (f64::from(clip.duration()) - t).abs() / t;
    assert!(rel < 5e-3, "fall time {} vs {t}", clip.duration());
    let end = clip.sample(&s, clip.duration(), Wrap::Clamp);
    let m = s.model_matrices(&end);
    let head = m[s.find("head_end").unwrap()].w_axis.truncate();
    assert!(head.y < 0.3 && head.z > 1.4, "lying face down: head at {head}");
    let hips = m[0].w_axis.truncate();
    assert!((hips.y - humanoid::ANKLE_HEIGHT).abs() < 1e-3, "{hips}");
    assert!(angle(end.rotations[0], Quat::from_rotation_x(FRAC_PI_2)) < 1e-4);
}

#[test]
fn the_body_binds_every_vertex_and_moves_with_its_bones() {
    let s = humanoid::skeleton();
    let (mesh, weights) = humanoid::body(&s, 12).unwrap();
    assert_eq!(weights.len(), mesh.positions.len());
    mesh.validate().unwrap();
    let b = mesh.bounds().unwrap();
    let size = b.size();
    assert!((1.6..1.9).contains(&size.y), "height {size}");
    assert!(b.min.y > -0.05 && b.min.y < 0.05, "feet at the ground: {}", b.min.y);
    assert!(humanoid::body(&s, 2).is_err());
}

#[test]
fn a_jog_blended_from_walk_and_run_is_phase_aligned() {
    let s = humanoid::skeleton();
    let walk = humanoid::walk(&s, &humanoid::Gait::default()).unwrap();
    let run = humanoid::run(&s, &humanoid::Gait::run()).unwrap();
    let jog = blend_cycles("jog", &s, &[(&walk, 1.0), (&run, 1.0)], 24).unwrap();
    let period = 0.5 * (walk.duration() + run.duration());
    assert!((jog.duration() - period).abs() < 1e-5);
    // Halfway through the cycle both clips are at mid-phase: the jog's thigh
    // is the blend of theirs there.
    let thigh = s.find("thigh_l").unwrap();
    let (w, r) = (
        walk.sample(&s, 0.5 * walk.duration(), Wrap::Clamp),
        run.sample(&s, 0.5 * run.duration(), Wrap::Clamp),
    );
    let j = jog.sample(&s, 0.5 * period, Wrap::Clamp);
    let mut expect = Pose::default();
    blend_weighted(&s, &[(&w, 1.0), (&r, 1.0)], None, &mut expect).unwrap();
    assert!(angle(j.rotations[thigh], expect.rotations[thigh]) < 1e-4);
    // The travel per cycle is the mean of the two.
    let travel = jog.sample(&s, period, Wrap::Clamp).translations[0].z
        - jog.sample(&s, 0.0, Wrap::Clamp).translations[0].z;
    let want = 0.5 * (1.4 * 1.05 + 3.6 * 0.72);
    assert!((travel - want).abs() < 1e-4, "{travel} vs {want}");
    assert!(blend_cycles("x", &s, &[(&walk, 0.0)], 24).is_err());
    assert!(blend_cycles("x", &s, &[], 24).is_err());
}

#[test]
fn poses_bake_into_a_clip_that_replays_them() {
    let s = humanoid::skeleton();
    let mut rng = SplitMix64::new(21);
    let poses: Vec<Pose> = (0..5).map(|_| random_pose(&s, &mut rng)).collect();
    let times = [0.0, 0.1, 0.3, 0.35, 1.0];
    let clip = Clip::from_poses("baked", &s, &times, &poses).unwrap();
    for (t, p) in times.iter().zip(&poses) {
        let q = clip.sample(&s, *t, Wrap::Clamp);
        for j in 0..s.len() {
            assert!(angle(q.rotations[j], p.rotations[j]) < 1e-5);
            assert_eq!(q.translations[j], p.translations[j]);
            assert_eq!(q.scales[j], p.scales[j]);
        }
    }
    assert!(Clip::from_poses("bad", &s, &times[..2], &poses).is_err());
}

#[test]
fn any_skeleton_gets_a_stick_body() {
    let s = Skeleton::new(vec![
        Joint::new("a", None, Vec3::ZERO),
        Joint::new("b", Some(0), Vec3::new(0.0, 1.0, 0.0)),
        Joint::new("c", Some(1), Vec3::new(0.5, 0.0, 0.0)),
        Joint::new("d", Some(1), Vec3::ZERO),
    ])
    .unwrap();
    let (mesh, weights) = humanoid::bone_body(&s, 8, 0.01).unwrap();
    assert_eq!(weights.len(), mesh.positions.len());
    let used: std::collections::BTreeSet<u32> =
        (0..weights.len()).map(|v| weights.influences(v)[0].joint).collect();
    assert_eq!(used.into_iter().collect::<Vec<_>>(), vec![0, 1]);
    let lonely = Skeleton::new(vec![Joint::new("a", None, Vec3::ZERO)]).unwrap();
    assert!(humanoid::bone_body(&lonely, 8, 0.01).is_err());
}
