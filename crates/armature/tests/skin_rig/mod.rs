//! The skinned rig the skin tests share (`io_skin.rs`, `three_skin.rs`):
//! a six-joint skeleton with a non-trivial rest pose (rotations, a scale),
//! a mesh bound to it with one to six influences per vertex, clips with
//! `STEP`, `LINEAR` and `CUBICSPLINE` tracks, and inverse bind matrices of
//! a pose other than the rest pose.

#![allow(dead_code, reason = "each test file uses part of the rig")]

use armature::anim::{
    Clip, Interpolation, Joint, JointTracks, Pose, Skeleton, SkinWeights, Track, Transform,
};
use armature::io::SkinBinding;
use armature::mesh::Mesh;
use glam::{Mat4, Quat, Vec3};

pub(crate) fn joint(name: &str, parent: Option<usize>, t: [f32; 3], r: Quat, s: f32) -> Joint {
    Joint {
        name: name.into(),
        parent,
        rest: Transform { translation: Vec3::from(t), rotation: r, scale: Vec3::splat(s) },
    }
}

pub(crate) fn skeleton() -> Skeleton {
    Skeleton::new(vec![
        Joint {
            name: "hips".into(),
            parent: None,
            rest: Transform {
                translation: Vec3::new(0.1, 1.0, -0.2),
                rotation: Quat::from_rotation_y(0.3),
                scale: Vec3::new(1.0, 1.1, 0.9),
            },
        },
        joint("spine", Some(0), [0.0, 0.4, 0.0], Quat::from_rotation_x(0.2), 1.0),
        joint("head", Some(1), [0.0, 0.5, 0.05], Quat::from_rotation_z(0.1), 1.0),
        joint("arm.L", Some(1), [0.3, 0.3, 0.0], Quat::from_rotation_z(-0.8), 1.0),
        joint("hand.L", Some(3), [0.45, 0.0, 0.0], Quat::from_rotation_x(0.4), 0.8),
        joint("leg.R", Some(0), [-0.15, -0.1, 0.0], Quat::from_rotation_z(3.0), 1.0),
    ])
    .unwrap()
}

/// A strip of quads up the body; each vertex weighted by inverse squared
/// distance to the five nearest joints (so top-4 drops one).
pub(crate) fn mesh_and_weights(s: &Skeleton) -> (Mesh, SkinWeights) {
    let rest = s.rest_matrices();
    let mut positions = Vec::new();
    for i in 0..8 {
        for x in [-0.3, 0.0, 0.35] {
            positions.push(Vec3::new(x, 0.5 + 0.25 * i as f32, 0.05 * i as f32));
        }
    }
    let mut indices = Vec::new();
    for i in 0..7u32 {
        for c in 0..2u32 {
            let a = 3 * i + c;
            indices.extend([a, a + 1, a + 3, a + 1, a + 4, a + 3]);
        }
    }
    let lists: Vec<Vec<(u32, f32)>> = positions
        .iter()
        .enumerate()
        .map(|(v, p)| {
            let mut w: Vec<(u32, f32)> = rest
                .iter()
                .enumerate()
                .map(|(j, m)| (j as u32, 1.0 / (0.05 + m.w_axis.truncate().distance_squared(*p))))
                .collect();
            w.sort_by(|a, b| b.1.total_cmp(&a.1));
            w.truncate(if v % 3 == 0 { 5 } else { 1 + v % 4 });
            w
        })
        .collect();
    let weights = SkinWeights::new(&lists, s.len()).unwrap();
    assert_eq!(weights.max_influences(), 5);
    (Mesh { positions, indices, ..Mesh::default() }, weights)
}

pub(crate) fn q(axis: Vec3, angle: f32) -> Quat {
    Quat::from_axis_angle(axis.normalize(), angle)
}

pub(crate) fn clips(s: &Skeleton) -> Vec<Clip> {
    let mut hips = JointTracks::new(0);
    hips.translation = Some(
        Track::new(
            "hips translation",
            vec![0.0, 0.5, 1.2, 2.0],
            vec![
                Vec3::new(0.1, 1.0, -0.2),
                Vec3::new(0.2, 1.1, -0.1),
                Vec3::new(0.0, 0.9, 0.1),
                Vec3::new(0.1, 1.0, -0.2),
            ],
            Interpolation::Linear,
        )
        .unwrap(),
    );
    let mut spine = JointTracks::new(1);
    let tangent = |x: f32| Quat::from_xyzw(0.1 * x, -0.2, 0.05 * x, 0.3);
    spine.rotation = Some(
        Track::new(
            "spine rotation",
            vec![0.0, 0.7, 1.5, 2.0],
            vec![
                tangent(1.0),
                q(Vec3::X, 0.2),
                tangent(-1.0),
                tangent(0.5),
                q(Vec3::new(1.0, 1.0, 0.0), 0.6),
                tangent(2.0),
                tangent(0.0),
                q(Vec3::new(0.0, 1.0, 1.0), -0.4),
                tangent(-0.5),
                tangent(1.5),
                q(Vec3::X, 0.2),
                tangent(1.0),
            ],
            Interpolation::CubicSpline,
        )
        .unwrap(),
    );
    let mut head = JointTracks::new(2);
    head.rotation = Some(
        Track::new(
            "head rotation",
            vec![0.25, 0.9, 1.6],
            vec![q(Vec3::Z, 0.1), q(Vec3::Y, 0.8), q(Vec3::Y, -0.5)],
            Interpolation::Step,
        )
        .unwrap(),
    );
    let mut arm = JointTracks::new(3);
    arm.rotation = Some(
        Track::new(
            "arm rotation",
            vec![0.0, 1.0, 2.0],
            vec![q(Vec3::Z, -0.8), q(Vec3::new(1.0, 0.0, 1.0), 2.5), q(Vec3::Z, -0.8)],
            Interpolation::Linear,
        )
        .unwrap(),
    );
    let mut hand = JointTracks::new(4);
    hand.scale = Some(
        Track::new(
            "hand scale",
            vec![0.0, 0.6, 1.3],
            vec![Vec3::splat(0.8), Vec3::new(1.2, 0.7, 1.0), Vec3::splat(0.5)],
            Interpolation::Step,
        )
        .unwrap(),
    );
    hand.translation = Some(
        Track::new(
            "hand translation",
            vec![0.0, 1.0, 1.8],
            vec![
                Vec3::new(0.0, 0.1, 0.0),
                Vec3::new(0.45, 0.0, 0.0),
                Vec3::new(0.0, 0.3, 0.0),
                Vec3::new(0.1, 0.0, -0.2),
                Vec3::new(0.5, 0.1, 0.1),
                Vec3::new(-0.3, 0.0, 0.0),
                Vec3::new(0.0, 0.0, 0.4),
                Vec3::new(0.4, -0.1, 0.0),
                Vec3::new(0.2, 0.2, 0.2),
            ],
            Interpolation::CubicSpline,
        )
        .unwrap(),
    );
    let mut leg = JointTracks::new(5);
    leg.rotation = Some(
        Track::new(
            "leg rotation",
            vec![0.0, 2.0],
            vec![q(Vec3::Z, 3.0), q(Vec3::new(1.0, 0.0, 0.2), 2.0)],
            Interpolation::Linear,
        )
        .unwrap(),
    );
    let wave = Clip::new("wave", s, vec![hips, spine, head, arm, hand, leg]).unwrap();
    let mut sway = JointTracks::new(0);
    sway.rotation = Some(
        Track::new(
            "sway",
            vec![0.0, 0.5, 1.0],
            vec![q(Vec3::Y, 0.3), q(Vec3::Y, 0.6), q(Vec3::Y, 0.3)],
            Interpolation::Linear,
        )
        .unwrap(),
    );
    vec![wave, Clip::new("idle", s, vec![sway]).unwrap()]
}

/// The rig with inverse bind matrices of a pose other than the rest pose
/// (the mesh was bound with the spine bent).
pub(crate) fn rig() -> (Mesh, SkinBinding) {
    let s = skeleton();
    let (mesh, weights) = mesh_and_weights(&s);
    let mut bind = Pose::rest(&s);
    bind.rotations[1] = q(Vec3::X, 0.35);
    let ibm: Vec<Mat4> = s.model_matrices(&bind).iter().map(Mat4::inverse).collect();
    let mut skin = SkinBinding::new(s.clone(), weights).unwrap().with_inverse_bind(ibm).unwrap();
    for c in clips(&s) {
        skin = skin.with_clip(c).unwrap();
    }
    (mesh, skin)
}
