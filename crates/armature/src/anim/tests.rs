//! Tests of the skeleton, clips and skin weights.

use super::*;
use crate::error::RigError;
use glam::{Quat, Vec3};
use std::f32::consts::{FRAC_PI_2, PI};

fn arm() -> Skeleton {
    Skeleton::new(vec![
        Joint::new("root", None, Vec3::new(0.0, 1.0, 0.0)),
        Joint::new("shoulder", Some(0), Vec3::new(0.2, 0.0, 0.0)),
        Joint::new("elbow", Some(1), Vec3::new(0.3, 0.0, 0.0)),
        Joint::new("wrist", Some(2), Vec3::new(0.25, 0.0, 0.0)),
    ])
    .unwrap()
}

#[test]
fn forward_kinematics_of_a_hand_computed_chain() {
    let s = arm();
    let mut pose = Pose::rest(&s);
    // Shoulder up 90° about z, elbow 90° about z again, wrist about x (no move).
    pose.rotations[1] = Quat::from_rotation_z(FRAC_PI_2);
    pose.rotations[2] = Quat::from_rotation_z(FRAC_PI_2);
    pose.rotations[3] = Quat::from_rotation_x(0.7);
    let m = s.model_matrices(&pose);
    let p = |j: usize| m[j].w_axis.truncate();
    // root (0,1,0); shoulder (0.2,1,0); elbow: 0.3 along +y from shoulder;
    // wrist: 0.25 along −x from elbow.
    let expect = [
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.2, 1.0, 0.0),
        Vec3::new(0.2, 1.3, 0.0),
        Vec3::new(-0.05, 1.3, 0.0),
    ];
    for (j, e) in expect.iter().enumerate() {
        assert!((p(j) - *e).length() < 1e-6, "joint {j}: {} vs {e}", p(j));
    }
    // Scale on the root scales the whole chain.
    pose.scales[0] = Vec3::splat(2.0);
    let m = s.model_matrices(&pose);
    assert!((m[3].w_axis.truncate() - Vec3::new(-0.1, 1.6, 0.0)).length() < 1e-6);
}

#[test]
fn a_batch_equals_single_poses_bit_for_bit() {
    let s = arm();
    let mut rng = crate::rng::SplitMix64::new(7);
    let poses: Vec<Pose> = (0..100)
        .map(|_| {
            let mut p = Pose::rest(&s);
            for r in &mut p.rotations {
                let axis = Vec3::new(rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0), 0.5).normalize();
                *r = Quat::from_axis_angle(axis, rng.f32_in(-3.0, 3.0));
            }
            p
        })
        .collect();
    let mut batch = Vec::new();
    s.model_matrices_batch(&poses, &mut batch);
    for (k, p) in poses.iter().enumerate() {
        let one = s.model_matrices(p);
        assert_eq!(&batch[k * s.len()..(k + 1) * s.len()], one.as_slice(), "pose {k}");
    }
}

#[test]
fn bad_skeletons_are_refused_with_the_joint_named() {
    let e = Skeleton::new(vec![]).unwrap_err();
    assert_eq!(e, RigError::NoJoints);
    let e =
        Skeleton::new(vec![Joint::new("a", None, Vec3::ZERO), Joint::new("b", Some(5), Vec3::X)])
            .unwrap_err();
    assert!(
        matches!(e, RigError::ParentOutOfRange { ref joint, parent: 5, .. } if joint == "b"),
        "{e}"
    );
    let e = Skeleton::new(vec![Joint::new("a", Some(0), Vec3::ZERO)]).unwrap_err();
    assert!(matches!(e, RigError::ParentAfterChild { .. }), "{e}");
    let e =
        Skeleton::new(vec![Joint::new("a", None, Vec3::ZERO), Joint::new("a", Some(0), Vec3::X)])
            .unwrap_err();
    assert!(e.to_string().contains("\"a\""), "{e}");
    let e = Skeleton::new(vec![
        Joint::new("a", None, Vec3::ZERO).with_rotation(Quat::from_xyzw(0.0, 0.0, 0.0, 2.0))
    ])
    .unwrap_err();
    assert!(matches!(e, RigError::NotUnit { .. }) && e.to_string().contains("\"a\""), "{e}");
    let e = Skeleton::new(vec![Joint::new("a", None, Vec3::new(f32::NAN, 0.0, 0.0))]).unwrap_err();
    assert!(matches!(e, RigError::NotFinite { .. }), "{e}");
    // Cycles and orphans through the unordered constructor.
    let t = Transform::IDENTITY;
    let e = Skeleton::from_unordered(vec![
        ("a".into(), Some("b".into()), t),
        ("b".into(), Some("a".into()), t),
        ("c".into(), None, t),
    ])
    .unwrap_err();
    assert!(matches!(e, RigError::Cycle { .. }), "{e}");
    let e = Skeleton::from_unordered(vec![("a".into(), Some("ghost".into()), t)]).unwrap_err();
    assert!(matches!(e, RigError::UnknownParent { ref parent, .. } if parent == "ghost"), "{e}");
    // Zero-length bones where a direction is needed.
    let s = Skeleton::new(vec![
        Joint::new("a", None, Vec3::ZERO),
        Joint::new("b", Some(0), Vec3::ZERO),
    ])
    .unwrap();
    let e = s.bone_direction(&Pose::rest(&s), 1).unwrap_err();
    assert!(matches!(e, RigError::ZeroLengthBone { ref joint } if joint == "b"), "{e}");
    // The joint limit.
    let e = crate::Limits { max_joints: 1, ..crate::Limits::DEFAULT }
        .scope(|| {
            Skeleton::new(vec![
                Joint::new("a", None, Vec3::ZERO),
                Joint::new("b", Some(0), Vec3::X),
            ])
        })
        .unwrap_err();
    assert!(matches!(e, RigError::Limit(_)), "{e}");
}

#[test]
fn unordered_joints_sort_parents_first() {
    let t = |x: f32| Transform::from_translation(Vec3::new(x, 0.0, 0.0));
    let (s, order) = Skeleton::from_unordered(vec![
        ("c".into(), Some("b".into()), t(3.0)),
        ("b".into(), Some("a".into()), t(2.0)),
        ("a".into(), None, t(1.0)),
    ])
    .unwrap();
    assert_eq!(s.names(), &["a", "b", "c"]);
    assert_eq!(order, vec![2, 1, 0]);
    assert_eq!(s.rest_matrices()[2].w_axis.x, 6.0);
    assert!((s.bone_length(2) - 3.0).abs() < 1e-6);
    assert_eq!(s.chain_to(2), vec![0, 1, 2]);
}

fn linear_track(times: &[f32], v: &[Vec3], i: Interpolation) -> Track<Vec3> {
    Track::new("t", times.to_vec(), v.to_vec(), i).unwrap()
}

#[test]
fn sampling_returns_keys_exactly_and_the_closed_forms_between() {
    let times = [0.0, 0.5, 1.25, 2.0];
    let vals = [Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0), Vec3::new(-1.0, 0.5, 0.0), Vec3::ONE];
    for i in [Interpolation::Step, Interpolation::Linear] {
        let tr = linear_track(&times, &vals, i);
        for (k, &t) in times.iter().enumerate() {
            assert_eq!(tr.sample(t), vals[k], "{i:?} key {k}");
        }
    }
    let lin = linear_track(&times, &vals, Interpolation::Linear);
    let t = 0.5 + 0.3 * 0.75;
    let expect = vals[1] + (vals[2] - vals[1]) * 0.3;
    assert!((lin.sample(t) - expect).length() < 1e-6);
    let step = linear_track(&times, &vals, Interpolation::Step);
    assert_eq!(step.sample(1.2), vals[1]);
    // Clamped outside the keys.
    assert_eq!(lin.sample(-1.0), vals[0]);
    assert_eq!(lin.sample(9.0), vals[3]);

    // Cubic: in, value, out per key; Hermite with tangents × interval.
    let a = [Vec3::X, Vec3::Y, Vec3::Z];
    let b = [Vec3::new(0.0, 1.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)];
    let cubic = Track::new(
        "c",
        vec![1.0, 3.0],
        vec![a[0], a[1], a[2], b[0], b[1], b[2]],
        Interpolation::CubicSpline,
    )
    .unwrap();
    assert_eq!(cubic.sample(1.0), a[1]);
    assert_eq!(cubic.sample(3.0), b[1]);
    let (dt, s) = (2.0f32, 0.35f32);
    let h = |s: f32| {
        let (s2, s3) = (s * s, s * s * s);
        a[1] * (2.0 * s3 - 3.0 * s2 + 1.0)
            + a[2] * dt * (s3 - 2.0 * s2 + s)
            + b[1] * (-2.0 * s3 + 3.0 * s2)
            + b[0] * dt * (s3 - s2)
    };
    assert!((cubic.sample(1.0 + s * dt) - h(s)).length() < 1e-6);

    // Rotations: LINEAR is the short-path slerp, and comes out unit.
    let q0 = Quat::from_rotation_y(0.2);
    let q1 = -Quat::from_rotation_y(1.4); // the same rotation, other hemisphere
    let rot = Track::new("r", vec![0.0, 1.0], vec![q0, q1], Interpolation::Linear).unwrap();
    let mid = rot.sample(0.5);
    assert!((mid.length() - 1.0).abs() < 1e-6);
    assert!(mid.angle_between(Quat::from_rotation_y(0.8)) < 1e-5, "{mid}");
    let cub = Track::new(
        "rc",
        vec![0.0, 1.0],
        vec![
            Quat::from_xyzw(0.1, 0.0, 0.0, 0.0),
            q0,
            Quat::from_xyzw(0.0, 0.3, 0.0, 0.1),
            Quat::from_xyzw(0.0, 0.2, 0.0, 0.0),
            Quat::from_rotation_y(1.4),
            Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        ],
        Interpolation::CubicSpline,
    )
    .unwrap();
    for k in 0..=10 {
        let q = cub.sample(k as f32 / 10.0);
        assert!((q.length() - 1.0).abs() < 1e-6);
    }
}

#[test]
fn bad_tracks_name_the_key() {
    let e = Track::new("hips rotation", vec![0.0, 0.0], vec![Vec3::ZERO; 2], Interpolation::Linear)
        .unwrap_err();
    assert!(
        matches!(e, RigError::KeyTimes { index: 1, .. }) && e.to_string().contains("hips"),
        "{e}"
    );
    let e = Track::new("t", vec![0.0, f32::NAN], vec![Vec3::ZERO; 2], Interpolation::Linear)
        .unwrap_err();
    assert!(matches!(e, RigError::KeyTimes { .. }), "{e}");
    let e = Track::new("t", vec![0.0, 1.0], vec![Vec3::ZERO; 2], Interpolation::CubicSpline)
        .unwrap_err();
    assert!(matches!(e, RigError::Count { expected: 6, got: 2, .. }), "{e}");
    let e = Track::new(
        "r",
        vec![0.0],
        vec![Quat::from_xyzw(0.0, 0.0, 0.0, 0.5)],
        Interpolation::Linear,
    )
    .unwrap_err();
    assert!(matches!(e, RigError::NotUnit { .. }) && e.to_string().contains("key 0"), "{e}");
    let e = Track::new(
        "r",
        vec![0.0],
        vec![Quat::from_xyzw(0.0, f32::NAN, 0.0, 1.0)],
        Interpolation::Linear,
    )
    .unwrap_err();
    assert!(matches!(e, RigError::NotFinite { .. }), "{e}");
}

#[test]
fn forward_cursor_agrees_with_fresh_sampling_and_loops() {
    let s = arm();
    let times: Vec<f32> = (0..50).map(|k| k as f32 * 0.04).collect();
    let rots: Vec<Quat> = times.iter().map(|&t| Quat::from_rotation_z(t * 3.0)).collect();
    let mut jt = JointTracks::new(2);
    jt.rotation = Some(Track::new("r", times, rots, Interpolation::Linear).unwrap());
    let clip = Clip::new("wave", &s, vec![jt]).unwrap();
    assert!((clip.duration() - 1.96).abs() < 1e-6);
    let mut cursor = ClipCursor::default();
    let mut pose = Pose::rest(&s);
    for k in 0..600 {
        let t = k as f32 * 0.013;
        clip.sample_into(t, Wrap::Loop, &mut cursor, &mut pose);
        let fresh = clip.sample(&s, t, Wrap::Loop);
        assert_eq!(pose, fresh, "t = {t}");
    }
    let end = clip.sample(&s, 100.0, Wrap::Clamp);
    assert!(end.rotations[2].angle_between(Quat::from_rotation_z(1.96 * 3.0)) < 1e-5);
    let e = Clip::new("x", &s, vec![JointTracks::new(9)]).unwrap_err();
    assert!(matches!(e, RigError::JointIndex { index: 9, count: 4, .. }), "{e}");
}

#[test]
fn root_motion_removed_loops_without_a_jump_and_reports_the_travel() {
    let s = arm();
    // A root that walks 1.6 m forward in 1.2 s while bobbing.
    let times: Vec<f32> = (0..=24).map(|k| k as f32 * 0.05).collect();
    let pos: Vec<Vec3> = times
        .iter()
        .map(|&t| {
            Vec3::new(
                0.1 * (2.0 * PI * t / 1.2).sin(),
                1.0 + 0.05 * (4.0 * PI * t / 1.2).cos(),
                1.6 * t / 1.2,
            )
        })
        .collect();
    let mut jt = JointTracks::new(0);
    jt.translation = Some(Track::new("root", times, pos.clone(), Interpolation::Linear).unwrap());
    let mut clip = Clip::new("walk", &s, vec![jt]).unwrap();
    let before_first = clip.sample(&s, 0.0, Wrap::Clamp).translations[0];
    let before_last = clip.sample(&s, 1.2, Wrap::Clamp).translations[0];
    let rm = clip.extract_root_motion(0, s.len(), Vec3::new(1.0, 0.0, 1.0)).unwrap();
    let original = (before_last - before_first) * Vec3::new(1.0, 0.0, 1.0);
    assert!((rm.displacement - original).length() < 1e-6, "{}", rm.displacement);
    assert!((rm.displacement.z - 1.6).abs() < 1e-5);
    let first = clip.sample(&s, 0.0, Wrap::Clamp).translations[0];
    let last = clip.sample(&s, 1.2, Wrap::Clamp).translations[0];
    assert!((first - last).length() < 1e-5, "jump at the loop: {first} vs {last}");
    // The bob (y) is kept.
    let mid = clip.sample(&s, 0.3, Wrap::Clamp).translations[0];
    assert!((mid.y - (1.0 + 0.05 * (PI).cos())).abs() < 1e-5, "{mid}");
    assert!((rm.velocity().z - 1.6 / 1.2).abs() < 1e-5);
}

#[test]
fn skin_weights_normalise_and_refuse_bad_sets() {
    let w = SkinWeights::new(&[vec![(0, 2.0), (1, 6.0)], vec![(2, 1.0), (2, 1.0), (0, 0.0)]], 3)
        .unwrap();
    assert_eq!(w.influences(0)[0], Influence { joint: 1, weight: 0.75 });
    assert_eq!(w.influences(1), &[Influence { joint: 2, weight: 1.0 }]);
    let many: Vec<(u32, f32)> = (0..6).map(|j| (j, 1.0 + j as f32)).collect();
    let w = SkinWeights::new(&[many], 6).unwrap();
    let (j, wt) = w.top4(0);
    assert_eq!(j, [5, 4, 3, 2]);
    assert!((wt.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    let e = SkinWeights::new(&[vec![(0, 0.0)]], 1).unwrap_err();
    assert!(matches!(e, RigError::Weights { vertex: 0, .. }), "{e}");
    let e = SkinWeights::new(&[vec![(0, 1.0)], vec![(4, 1.0)]], 2).unwrap_err();
    assert!(
        matches!(e, RigError::JointIndex { index: 4, .. }) && e.to_string().contains("vertex 1"),
        "{e}"
    );
    let e = SkinWeights::new(&[vec![(0, -1.0), (1, 2.0)]], 2).unwrap_err();
    assert!(matches!(e, RigError::Weights { .. }), "{e}");
}
