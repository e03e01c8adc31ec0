//! Tests of the ragdoll: limbs sized from the humanoid's skin, the rates
//! of the switch from animation, the pose round trip, and falls.

use super::*;
use crate::anim::humanoid;
use crate::error::RigError;
use glam::DQuat;

fn humanoid_limbs(options: &RagdollOptions) -> (Skeleton, Vec<Limb>) {
    let sk = humanoid::skeleton();
    let (mesh, weights) = humanoid::body(&sk, 12).expect("humanoid body");
    let limbs = Ragdoll::limbs_from_skin(&sk, &mesh, &weights, options).expect("limbs");
    (sk, limbs)
}

fn capsule_of(limb: &Limb) -> Option<(f64, f64)> {
    match limb.colliders[0].shape {
        Shape::Capsule { radius, half_length } => Some((radius, half_length)),
        _ => None,
    }
}

#[test]
fn skin_sizes_one_capsule_per_bone() {
    let options = RagdollOptions::DEFAULT;
    let (sk, limbs) = humanoid_limbs(&options);
    assert_eq!(limbs.len(), sk.len());
    // The lathe radii of the humanoid's body (start, end) for some parts.
    let expected = [
        ("hips", 0.14, 0.15),
        ("chest", 0.12, 0.17),
        ("head", 0.10, 0.11),
        ("upper_arm_l", 0.045, 0.055),
        ("forearm_l", 0.04, 0.045),
        ("thigh_r", 0.06, 0.085),
        ("shin_l", 0.042, 0.06),
    ];
    for (name, lo, hi) in expected {
        let j = sk.find(name).expect("joint");
        let (r, h) = capsule_of(&limbs[j]).expect("a capsule");
        eprintln!("{name}: radius {r:.4} m (lathe {lo}..{hi}), half length {h:.4} m");
        assert!(r >= 0.7 * lo && r <= 1.2 * hi, "{name} radius {r}");
    }
    let mut capsules = 0;
    for (j, limb) in limbs.iter().enumerate() {
        let tip = sk.name(j).ends_with("_end") || sk.name(j).contains("_end_");
        match (capsule_of(limb), tip) {
            (Some(_), false) => capsules += 1,
            (None, true) => {
                assert_eq!(limb.colliders[0].shape, Shape::Sphere { radius: options.min_radius });
            }
            (c, _) => panic!("joint {} got {c:?}", sk.name(j)),
        }
    }
    assert_eq!(capsules, 21, "every bone of the body gets a capsule");
    let thigh = capsule_of(&limbs[sk.find("thigh_l").expect("thigh")]).expect("capsule");
    let forearm = capsule_of(&limbs[sk.find("forearm_l").expect("forearm")]).expect("capsule");
    assert!(thigh.0 > 1.5 * forearm.0, "thigh {thigh:?} forearm {forearm:?}");
    // The thigh's capsule runs down its 0.42 m bone, centred half way, its
    // caps ending at the hip and the knee.
    assert!((thigh.1 + thigh.0 - 0.21).abs() < 1e-6, "thigh half length {}", thigh.1);
    let f = limbs[sk.find("thigh_l").expect("thigh")].colliders[0].frame;
    assert!((f.position - DVec3::new(0.0, -0.21, 0.0)).length() < 1e-6);
    assert!((f.rotation * DVec3::Y + DVec3::Y).length() < 1e-9, "axis along -y");
    // Mass = density × volume.
    let volume: f64 = limbs.iter().map(|l| shape_volume(&l.colliders[0].shape)).sum();
    let mass: f64 = limbs.iter().map(|l| l.mass).sum();
    let closed: f64 = limbs
        .iter()
        .map(|l| match l.colliders[0].shape {
            Shape::Capsule { radius: r, half_length: h } => {
                std::f64::consts::PI * r * r * (2.0 * h + 4.0 / 3.0 * r)
            }
            Shape::Sphere { radius: r } => 4.0 / 3.0 * std::f64::consts::PI * r * r * r,
            _ => f64::NAN,
        })
        .sum();
    eprintln!("total mass {mass:.2} kg, volume {volume:.5} m³");
    assert!((mass - options.density * closed).abs() <= 1e-12 * mass);
    assert!((40.0..120.0).contains(&mass), "a human's mass, got {mass}");
}

#[test]
fn skin_and_limb_errors() {
    let sk = humanoid::skeleton();
    let (mesh, weights) = humanoid::body(&sk, 12).expect("body");
    for (density, min_radius) in [(0.0, 0.02), (-1.0, 0.02), (f64::NAN, 0.02), (1000.0, 0.0)] {
        let o = RagdollOptions { density, min_radius, ..RagdollOptions::DEFAULT };
        let e = Ragdoll::limbs_from_skin(&sk, &mesh, &weights, &o).expect_err("refused");
        assert!(matches!(e, SimError::Parameter(_)), "{e}");
    }
    let (other, _) = humanoid::body(&sk, 8).expect("body");
    let e = Ragdoll::limbs_from_skin(&sk, &other, &weights, &RagdollOptions::DEFAULT)
        .expect_err("weights of another mesh");
    assert!(matches!(e, SimError::Field { ref field, .. } if field == "weights count"), "{e}");
    let (_, limbs) = humanoid_limbs(&RagdollOptions::DEFAULT);
    let limits = humanoid::limits();
    let o = RagdollOptions::DEFAULT;
    let e = Ragdoll::from_limbs(&sk, &limits, limbs[..25].to_vec(), &o).expect_err("count");
    assert!(matches!(e, SimError::Field { ref field, .. } if field == "limbs"), "{e}");
    let e = Ragdoll::from_limbs(&sk, &limits[..3], limbs.clone(), &o).expect_err("limits");
    assert!(matches!(e, SimError::Rig(RigError::Count { .. })), "{e}");
    for bad in [0.0, -2.0, f64::INFINITY] {
        let mut l = limbs.clone();
        l[3].mass = bad;
        let e = Ragdoll::from_limbs(&sk, &limits, l, &o).expect_err("mass");
        assert!(matches!(e, SimError::Field { ref field, .. } if field == "limbs[3].mass"), "{e}");
    }
    let mut l = limbs.clone();
    l[5].colliders.clear();
    let e = Ragdoll::from_limbs(&sk, &limits, l, &o).expect_err("no colliders");
    assert!(matches!(e, SimError::Field { ref field, .. } if field == "limbs[5].colliders"));
    let o = RagdollOptions { damping: -1.0, ..RagdollOptions::DEFAULT };
    assert!(Ragdoll::from_limbs(&sk, &limits, limbs, &o).is_err());
}

/// A child's angular velocity relative to its parent in the child's frame
/// from the quaternion derivative, `ω = 2 Im(r⁻¹ ṙ)` (ṙ by a central
/// difference of the components).
fn omega_from_derivative(r0: DQuat, r: DQuat, r1: DQuat, span: f64) -> DVec3 {
    let align = |q: DQuat| if q.dot(r) < 0.0 { -q } else { q };
    let (r0, r1) = (align(r0), align(r1));
    let rdot = (r1 - r0) * (1.0 / span);
    let w = r.conjugate() * rdot;
    DVec3::new(w.x, w.y, w.z) * 2.0
}

#[test]
fn clip_rates_match_the_animation() {
    let sk = humanoid::skeleton();
    let limits = humanoid::limits();
    let linkage = ragdoll_linkage(&sk, &limits).expect("linkage");
    let clip = humanoid::walk(&sk, &humanoid::Gait::default()).expect("walk");
    let h = f64::from(CLIP_DIFFERENCE_STEP);
    let mut worst = (0.0_f64, 0.0_f64, 0.0_f64);
    for &t in &[0.2_f32, 0.45, 0.7] {
        let s = |t: f32| clip.sample(&sk, t, Wrap::Clamp);
        let (p0, p, p1) = (s(t - CLIP_DIFFERENCE_STEP), s(t), s(t + CLIP_DIFFERENCE_STEP));
        let st = Ragdoll::state_from(&sk, &linkage, &p0, &p, &p1, 2.0 * h).expect("state");
        // A finer, independent reference: the quaternion derivative over
        // h/4 (f32 sampling limits how fine).
        let hf = CLIP_DIFFERENCE_STEP / 4.0;
        let (f0, f1) = (
            linkage.read_pose(&s(t - hf)).expect("pose"),
            linkage.read_pose(&s(t + hf)).expect("pose"),
        );
        let span = 2.0 * f64::from(hf);
        let mut scale = 0.0_f64;
        for (i, l) in linkage.links().iter().enumerate() {
            let c = linkage.coordinate_start(i);
            let (got, want) = match l.dof {
                Dof::Fixed => continue,
                Dof::Hinge { .. } => (
                    DVec3::new(st.rates[c], 0.0, 0.0),
                    DVec3::new((f1.angles[i] - f0.angles[i]) / span, 0.0, 0.0),
                ),
                Dof::Ball(_) => (
                    DVec3::from_slice(&st.rates[c..c + 3]),
                    omega_from_derivative(
                        f0.rotations[i],
                        st.pose.rotations[i],
                        f1.rotations[i],
                        span,
                    ),
                ),
            };
            scale = scale.max(want.length());
            worst.0 = worst.0.max((got - want).length());
        }
        let b0 = base_of(&s(t - hf));
        let b1 = base_of(&s(t + hf));
        let v = (b1.position - b0.position) / span;
        worst.1 = worst.1.max((st.base_velocity - v).length());
        worst.2 = worst.2.max(scale);
        assert!(st.base_velocity.z > 0.5, "walking forward: {:?}", st.base_velocity);
    }
    eprintln!(
        "walk: joint rate error {:.2e} rad/s (largest rate {:.3} rad/s), base velocity error {:.2e} m/s",
        worst.0, worst.2, worst.1
    );
    assert!(worst.2 > 0.5, "the walk moves its joints");
    assert!(worst.0 <= 0.01 * worst.2 + 1e-3, "rates off by {}", worst.0);
    assert!(worst.1 <= 1e-2, "base velocity off by {}", worst.1);
}

#[test]
fn backward_difference_rates_of_a_known_motion() {
    // One joint turning at a known rate: the ball rate is exact.
    let sk = humanoid::skeleton();
    let limits = humanoid::limits();
    let linkage = ragdoll_linkage(&sk, &limits).expect("linkage");
    let j = sk.find("thigh_l").expect("thigh");
    let w = DVec3::new(0.8, 0.1, -0.3);
    let dt = 0.01;
    let mut p0 = Pose::rest(&sk);
    let r0 = DQuat::from_rotation_x(0.3);
    p0.rotations[j] = r0.as_quat();
    let mut p1 = p0.clone();
    p1.rotations[j] = (r0 * DQuat::from_scaled_axis(w * dt)).as_quat();
    p1.translations[0] += Vec3::new(0.0, 0.0, 0.02);
    let st = Ragdoll::state_from(&sk, &linkage, &p0, &p1, &p1, dt).expect("state");
    let c = linkage.coordinate_start(j);
    let got = DVec3::from_slice(&st.rates[c..c + 3]);
    eprintln!("ball rate {got:?} for {w:?}");
    assert!((got - w).length() < 1e-4, "{got:?}");
    assert!((st.base_velocity - DVec3::new(0.0, 0.0, 2.0)).length() < 1e-4);
    let count = st.rates.iter().filter(|r| **r != 0.0).count();
    assert_eq!(count, 3, "only the thigh moves");
}

#[test]
fn wrong_poses_are_refused() {
    let sk = humanoid::skeleton();
    let linkage = ragdoll_linkage(&sk, &humanoid::limits()).expect("linkage");
    let p = Pose::rest(&sk);
    let mut short = p.clone();
    short.rotations.pop();
    assert!(Ragdoll::state_from(&sk, &linkage, &p, &short, &p, 0.01).is_err());
    let mut nan = p.clone();
    nan.translations[0].x = f32::NAN;
    assert!(Ragdoll::state_from(&sk, &linkage, &nan, &p, &p, 0.01).is_err());
    let mut bent = linkage.read_pose(&p).expect("pose");
    let knee = sk.find("shin_l").expect("knee");
    bent.angles[knee] = -0.2;
    let (e, at) = Ragdoll::worst_excess(&linkage, &bent);
    assert_eq!(at, knee);
    assert!((e - 0.2).abs() < 1e-12, "{e}");
}

// ---- with the articulated body, mass properties and contacts ----

fn humanoid_ragdoll() -> Ragdoll {
    let sk = humanoid::skeleton();
    let (mesh, weights) = humanoid::body(&sk, 12).expect("body");
    Ragdoll::from_skin(&sk, &humanoid::limits(), &mesh, &weights, &RagdollOptions::DEFAULT)
        .expect("ragdoll")
}

#[test]
fn write_pose_round_trip() {
    let mut rd = humanoid_ragdoll();
    let sk = rd.skeleton().clone();
    let clip = humanoid::walk(&sk, &humanoid::Gait::default()).expect("walk");
    let p = clip.sample(&sk, 0.3, Wrap::Clamp);
    rd.start_from_poses(&p, &p, 1.0 / 60.0).expect("start");
    assert!(rd.body().state().rates.iter().all(|r| *r == 0.0));
    let mut out = Pose::rest(&sk);
    rd.write_pose(&mut out).expect("write");
    let mut worst = 0.0_f32;
    for j in 0..sk.len() {
        let q = if out.rotations[j].dot(p.rotations[j]) < 0.0 {
            -out.rotations[j]
        } else {
            out.rotations[j]
        };
        worst = worst.max((q - p.rotations[j]).length());
        worst = worst.max((out.translations[j] - p.translations[j]).length());
    }
    eprintln!("round trip error {worst:.2e}");
    assert!(worst < 1e-5, "{worst}");
}

#[test]
fn switch_from_walk_has_no_pop() {
    let mut rd = humanoid_ragdoll();
    let sk = rd.skeleton().clone();
    let clip = humanoid::walk(&sk, &humanoid::Gait::default()).expect("walk");
    let t = 0.45_f32;
    rd.start_from_clip(&clip, t).expect("start");
    let before = rd.body().state().clone();
    let dt = 1e-3;
    rd.step(dt).expect("step");
    let after = rd.body().state().clone();
    let anim = rd.linkage().read_pose(&clip.sample(&sk, t + 1e-3, Wrap::Clamp)).expect("pose");
    let (mut jump, mut anim_change, mut rate_err) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (i, l) in rd.linkage().links().iter().enumerate() {
        let c = rd.linkage().coordinate_start(i);
        let (moved, animated, predicted) = match l.dof {
            Dof::Fixed => continue,
            Dof::Hinge { .. } => (
                DVec3::X * (after.pose.angles[i] - before.pose.angles[i]),
                DVec3::X * (anim.angles[i] - before.pose.angles[i]),
                DVec3::X * before.rates[c] * dt,
            ),
            Dof::Ball(_) => (
                log(before.pose.rotations[i].conjugate() * after.pose.rotations[i]),
                log(before.pose.rotations[i].conjugate() * anim.rotations[i]),
                DVec3::from_slice(&before.rates[c..c + 3]) * dt,
            ),
        };
        jump = jump.max((moved - animated).length());
        rate_err = rate_err.max((moved - predicted).length());
        anim_change = anim_change.max(animated.length());
    }
    eprintln!(
        "one step of {dt} s: change vs rate·dt {rate_err:.2e} rad, vs the animation {jump:.2e} rad (its own change {anim_change:.2e} rad)"
    );
    assert!(anim_change > 1e-4, "the walk moves in a millisecond");
    assert!(rate_err < 5e-4, "the step moves by rate·dt + O(dt²): {rate_err}");
    assert!(jump < 0.2 * anim_change + 1e-4, "no pop: {jump}");
}

fn lowest_point(rd: &Ragdoll) -> f64 {
    let frames = rd.body().frames();
    let mut low = f64::INFINITY;
    for (link, f) in rd.body().links().iter().zip(&frames) {
        for c in &link.colliders {
            let centre = f.point(c.frame.position);
            let rot = f.rotation * c.frame.rotation;
            let y = match c.shape {
                Shape::Sphere { radius } => centre.y - radius,
                Shape::Capsule { radius, half_length } => {
                    centre.y - (rot * DVec3::Y).y.abs() * half_length - radius
                }
                _ => centre.y,
            };
            low = low.min(y);
        }
    }
    low
}

fn drop_on(rd: &mut Ragdoll, obstacles: Vec<Obstacle>, seconds: f64) -> (f64, f64, f64) {
    let sk = rd.skeleton().clone();
    let mut p = Pose::rest(&sk);
    p.translations[0].y += 0.3;
    let mut tilt = p.clone();
    tilt.rotations[0] = Quat::from_rotation_x(-0.02);
    rd.start_from_poses(&tilt, &p, 0.01).expect("start");
    rd.set_obstacles(obstacles);
    let dt = 1.0 / 60.0;
    let (mut worst_limit, mut worst_depth) = (0.0_f64, 0.0_f64);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "a step count")]
    let steps = (seconds / dt).round() as usize;
    for _ in 0..steps {
        let report = rd.step(dt).expect("step");
        worst_limit = worst_limit.max(rd.body().limit_violation()).max(report.limit_violation);
        // How far below the ground the body is after the step (what is
        // drawn), not the depth the contact solve started from.
        worst_depth = worst_depth.max(-lowest_point(rd));
    }
    (worst_limit, worst_depth, rd.body().kinetic_energy())
}

#[test]
fn dropped_on_a_plane_comes_to_rest() {
    let mut rd = humanoid_ragdoll();
    let plane = Obstacle::Plane { normal: DVec3::Y, offset: 0.0 };
    let (limit, depth, kinetic) = drop_on(&mut rd, vec![plane], 3.0);
    let low = lowest_point(&rd);
    eprintln!(
        "plane: limit excess {limit:.2e} rad, deepest {depth:.2e} m, lowest point {low:.3e} m, kinetic {kinetic:.3e} J"
    );
    assert!(limit <= 1e-6, "{limit}");
    // At rest nothing is more than 2 cm below the ground. During the fall
    // the light hands, trapped under the torso, sink up to 10.5 cm at the
    // worst step (measured, 60 Gauss–Seidel iterations): projected
    // Gauss–Seidel converges slowly across such mass ratios. This bounds it.
    assert!(depth <= 0.12 && low >= -0.02, "{depth} {low}");
    assert!(kinetic < 0.5, "at rest: {kinetic} J");
    let mut pose = Pose::rest(rd.skeleton());
    rd.write_pose(&mut pose).expect("write");
    assert!(pose.translations[0].y < 0.5, "fell down: hips at {}", pose.translations[0].y);
}

#[test]
fn bake_records_the_fall() {
    let mut rd = humanoid_ragdoll();
    let sk = rd.skeleton().clone();
    let p = Pose::rest(&sk);
    rd.start_from_poses(&p, &p, 0.01).expect("start");
    let clip = rd.bake(1.0 / 30.0, 10, "fall").expect("bake");
    assert!((clip.duration() - 10.0 / 30.0).abs() < 1e-6);
    let first = clip.sample(&sk, 0.0, Wrap::Clamp);
    assert!((first.translations[0] - p.translations[0]).length() < 1e-6);
    let last = clip.sample(&sk, clip.duration(), Wrap::Clamp);
    let fall = f64::from(p.translations[0].y - last.translations[0].y);
    let free = 0.5 * 9.81 * (10.0_f64 / 30.0).powi(2);
    eprintln!("baked fall {fall:.4} m, free fall {free:.4} m");
    assert!((fall - free).abs() < 0.02 * free, "{fall} vs {free}");
    assert!(rd.bake(0.0, 3, "x").is_err());
}
