//! Tests of skinning (LBS, DQS) and automatic weights.

use super::*;
use crate::error::RigError;
use crate::mesh::Mesh;
use crate::rng::SplitMix64;
use glam::{Mat4, Quat, Vec2, Vec3};
use std::f32::consts::{FRAC_PI_2, PI};

const RADIUS: f32 = 0.1;
/// Rings from y = 0 to y = 2; ring `RINGS / 2` is at the joint, y = 1.
const RINGS: usize = 41;
const SEGMENTS: usize = 32;

/// An open cylinder along +Y, radius 0.1, y from 0 to 2, with a uv seam:
/// each ring has `SEGMENTS + 1` vertices, the last on top of the first.
fn cylinder() -> Mesh {
    let mut m = Mesh::new();
    let per = SEGMENTS + 1;
    for r in 0..RINGS {
        let y = 2.0 * r as f32 / (RINGS - 1) as f32;
        for s in 0..per {
            let a = 2.0 * PI * (s % SEGMENTS) as f32 / SEGMENTS as f32;
            let n = Vec3::new(a.cos(), 0.0, a.sin());
            m.positions.push(n * RADIUS + Vec3::new(0.0, y, 0.0));
            m.normals.push(n);
            m.uvs.push(Vec2::new(s as f32 / SEGMENTS as f32, y / 2.0));
        }
    }
    for r in 0..RINGS - 1 {
        for s in 0..SEGMENTS {
            let i = |r: usize, s: usize| (r * per + s) as u32;
            let (a, b, c, d) = (i(r, s), i(r, s + 1), i(r + 1, s + 1), i(r + 1, s));
            m.indices.extend_from_slice(&[a, c, b, a, d, c]);
        }
    }
    m
}

/// Root at the origin, the joint at y = 1, the tip at y = 2: two bones.
fn two_bones() -> Skeleton {
    Skeleton::new(vec![
        Joint::new("upper", None, Vec3::ZERO),
        Joint::new("lower", Some(0), Vec3::new(0.0, 1.0, 0.0)),
        Joint::new("tip", Some(1), Vec3::new(0.0, 1.0, 0.0)),
    ])
    .unwrap()
}

/// A linear ramp from the upper to the lower bone over y ∈ [0.8, 1.2]:
/// half and half at the joint ring.
fn ramp_weights(mesh: &Mesh) -> SkinWeights {
    let lists: Vec<Vec<(u32, f32)>> = mesh
        .positions
        .iter()
        .map(|p| {
            let w1 = ((p.y - 0.8) / 0.4).clamp(0.0, 1.0);
            vec![(0, 1.0 - w1), (1, w1)]
        })
        .collect();
    SkinWeights::new(&lists, 3).unwrap()
}

fn palette_of(s: &Skeleton, pose: &Pose) -> Vec<Mat4> {
    let mut out = Vec::new();
    skinning_palette(s, pose, &s.inverse_bind_matrices(), &mut out).unwrap();
    out
}

/// The smallest distance to the Y axis of the joint ring's vertices.
fn joint_ring_radius(m: &Mesh) -> f32 {
    let per = SEGMENTS + 1;
    let ring = RINGS / 2;
    (0..per)
        .map(|s| {
            let p = m.positions[ring * per + s];
            Vec2::new(p.x, p.z).length()
        })
        .fold(f32::INFINITY, f32::min)
}

fn twisted(angle: f32, dqs: bool) -> f32 {
    let (mesh, s) = (cylinder(), two_bones());
    let w = ramp_weights(&mesh);
    let mut pose = Pose::rest(&s);
    pose.rotations[1] = Quat::from_rotation_y(angle);
    let palette = palette_of(&s, &pose);
    let mut out = Mesh::new();
    if dqs {
        skin_dqs(&mesh, &w, &palette, &mut out).unwrap();
    } else {
        skin_lbs(&mesh, &w, &palette, &mut out).unwrap();
    }
    assert_eq!(out.indices, mesh.indices);
    assert_eq!(out.uvs, mesh.uvs);
    joint_ring_radius(&out) / RADIUS
}

#[test]
fn lbs_collapses_a_half_twist_and_dqs_keeps_the_radius() {
    let lbs = twisted(PI, false);
    let dqs = twisted(PI, true);
    println!("180° twist: joint ring radius / rest radius: LBS {lbs:.4}, DQS {dqs:.4}");
    assert!(lbs < 0.2, "LBS ratio {lbs}");
    assert!(dqs > 0.9, "DQS ratio {dqs}");
    let lbs90 = twisted(FRAC_PI_2, false);
    let dqs90 = twisted(FRAC_PI_2, true);
    println!("90° twist: LBS {lbs90:.4} (cos 45° = 0.7071), DQS {dqs90:.4}");
    assert!((lbs90 - std::f32::consts::FRAC_1_SQRT_2).abs() < 0.01, "LBS 90° {lbs90}");
    assert!(dqs90 > 0.99, "DQS 90° {dqs90}");
}

/// An arm with rest rotations, and random weights of three or four joints
/// per vertex.
fn arm_and_weights(mesh: &Mesh, rng: &mut SplitMix64) -> (Skeleton, SkinWeights) {
    let s = Skeleton::new(vec![
        Joint::new("root", None, Vec3::new(0.1, -0.2, 0.3))
            .with_rotation(Quat::from_rotation_x(0.3)),
        Joint::new("a", Some(0), Vec3::new(0.0, 0.7, 0.0))
            .with_rotation(Quat::from_rotation_z(-0.4)),
        Joint::new("b", Some(1), Vec3::new(0.0, 0.6, 0.1)),
        Joint::new("c", Some(2), Vec3::new(0.05, 0.5, 0.0))
            .with_rotation(Quat::from_rotation_y(1.1)),
    ])
    .unwrap();
    let lists: Vec<Vec<(u32, f32)>> = (0..mesh.positions.len())
        .map(|v| {
            let k = 3 + v % 2;
            (0..k as u32).map(|j| (j, rng.f32_in(0.1, 1.0))).collect()
        })
        .collect();
    let w = SkinWeights::new(&lists, 4).unwrap();
    assert!(w.max_influences() >= 3);
    (s, w)
}

fn random_pose(s: &Skeleton, rng: &mut SplitMix64, scale: bool) -> Pose {
    let mut p = Pose::rest(s);
    for j in 0..s.len() {
        let axis = Vec3::new(rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0))
            .normalize_or(Vec3::Y);
        p.rotations[j] = Quat::from_axis_angle(axis, rng.f32_in(-PI, PI));
        p.translations[j] += Vec3::new(rng.f32_in(-0.1, 0.1), rng.f32_in(-0.1, 0.1), 0.0);
        if scale {
            p.scales[j] =
                Vec3::new(rng.f32_in(0.5, 2.0), rng.f32_in(0.5, 2.0), rng.f32_in(0.5, 2.0));
        }
    }
    p
}

#[test]
fn the_bind_pose_reproduces_the_mesh() {
    let mesh = cylinder();
    let mut rng = SplitMix64::new(11);
    let (s, w) = arm_and_weights(&mesh, &mut rng);
    let palette = palette_of(&s, &Pose::rest(&s));
    let mut out = Mesh::new();
    for dqs in [false, true] {
        if dqs {
            skin_dqs(&mesh, &w, &palette, &mut out).unwrap();
        } else {
            skin_lbs(&mesh, &w, &palette, &mut out).unwrap();
        }
        for v in 0..mesh.positions.len() {
            let e = (out.positions[v] - mesh.positions[v]).abs().max_element();
            assert!(e < 1e-6, "dqs {dqs} vertex {v}: {e}");
            let e = (out.normals[v] - mesh.normals[v]).abs().max_element();
            assert!(e < 1e-6, "dqs {dqs} normal {v}: {e}");
        }
    }
}

#[test]
fn normals_stay_unit_under_random_poses() {
    let mesh = cylinder();
    let mut rng = SplitMix64::new(5);
    let (s, w) = arm_and_weights(&mesh, &mut rng);
    let mut out = Mesh::new();
    for trial in 0..20 {
        let pose = random_pose(&s, &mut rng, trial % 2 == 1);
        let palette = palette_of(&s, &pose);
        for dqs in [false, true] {
            if dqs {
                skin_dqs(&mesh, &w, &palette, &mut out).unwrap();
            } else {
                skin_lbs(&mesh, &w, &palette, &mut out).unwrap();
            }
            for (v, n) in out.normals.iter().enumerate() {
                assert!(
                    (n.length() - 1.0).abs() < 1e-5,
                    "trial {trial} dqs {dqs} vertex {v}: |n| = {}",
                    n.length()
                );
            }
        }
    }
}

#[test]
fn one_influence_is_the_rigid_transform_in_both() {
    let mesh = cylinder();
    let mut rng = SplitMix64::new(9);
    let (s, _) = arm_and_weights(&mesh, &mut rng);
    let joint_of: Vec<u32> = (0..mesh.positions.len()).map(|_| rng.usize_below(4) as u32).collect();
    let w = SkinWeights::rigid(&joint_of, 4).unwrap();
    let (mut lbs, mut dqs) = (Mesh::new(), Mesh::new());
    for _ in 0..10 {
        let pose = random_pose(&s, &mut rng, false);
        let palette = palette_of(&s, &pose);
        skin_lbs(&mesh, &w, &palette, &mut lbs).unwrap();
        skin_dqs(&mesh, &w, &palette, &mut dqs).unwrap();
        for v in 0..mesh.positions.len() {
            let m = palette[joint_of[v] as usize];
            let p = m.transform_point3(mesh.positions[v]);
            let n = m.transform_vector3(mesh.normals[v]);
            assert!((dqs.positions[v] - p).length() < 1e-5, "vertex {v}");
            assert!((dqs.normals[v] - n).length() < 1e-5, "normal {v}");
            assert!((lbs.positions[v] - dqs.positions[v]).length() < 1e-5, "vertex {v}");
            assert!((lbs.normals[v] - dqs.normals[v]).length() < 1e-5, "normal {v}");
        }
    }
    // With scale, one influence is still the palette matrix exactly.
    let pose = random_pose(&s, &mut rng, true);
    let palette = palette_of(&s, &pose);
    skin_dqs(&mesh, &w, &palette, &mut dqs).unwrap();
    for v in 0..mesh.positions.len() {
        let p = palette[joint_of[v] as usize].transform_point3(mesh.positions[v]);
        assert!((dqs.positions[v] - p).length() < 1e-4, "scaled vertex {v}");
    }
}

#[test]
fn skinning_refuses_mismatched_inputs() {
    let mesh = cylinder();
    let s = two_bones();
    let w = ramp_weights(&mesh);
    let palette = palette_of(&s, &Pose::rest(&s));
    let mut out = Mesh::new();
    let mut short = mesh.clone();
    short.positions.pop();
    short.normals.pop();
    assert!(matches!(skin_lbs(&short, &w, &palette, &mut out), Err(RigError::Count { .. })));
    assert!(matches!(skin_dqs(&short, &w, &palette, &mut out), Err(RigError::Count { .. })));
    assert!(matches!(
        skin_lbs(&mesh, &w, &palette[..1], &mut out),
        Err(RigError::JointIndex { .. })
    ));
    assert!(matches!(
        skin_dqs(&mesh, &w, &palette[..1], &mut out),
        Err(RigError::JointIndex { .. })
    ));
    let mut bad = palette.clone();
    bad[1].x_axis.x = f32::NAN;
    assert!(matches!(skin_lbs(&mesh, &w, &bad, &mut out), Err(RigError::NotFinite { .. })));
    let mut pose = Pose::rest(&s);
    pose.rotations.pop();
    let mut p = Vec::new();
    assert!(matches!(
        skinning_palette(&s, &pose, &s.inverse_bind_matrices(), &mut p),
        Err(RigError::Count { .. })
    ));
}

fn weight_of(w: &SkinWeights, v: usize, joint: u32) -> f32 {
    w.influences(v).iter().filter(|i| i.joint == joint).map(|i| i.weight).sum()
}

#[test]
fn auto_weights_follow_the_bones() {
    let mesh = cylinder();
    let s = two_bones();
    let w = auto_weights(&mesh, &s, &AutoWeightOptions::DEFAULT).unwrap();
    assert_eq!(w.len(), mesh.positions.len());
    let per = SEGMENTS + 1;
    for v in 0..w.len() {
        let sum: f32 = w.influences(v).iter().map(|i| i.weight).sum();
        assert!((sum - 1.0).abs() < 1e-5, "vertex {v}: {sum}");
        assert!(w.influences(v).len() <= 4);
    }
    // Ring 10 is y = 0.5, the upper bone's middle; ring 36 is y = 1.8.
    for s_ in 0..per {
        let mid = 10 * per + s_;
        assert!(weight_of(&w, mid, 0) > 0.9, "mid vertex {mid}: {:?}", w.influences(mid));
        let far = 36 * per + s_;
        assert!(weight_of(&w, far, 1) > 0.9, "far vertex {far}: {:?}", w.influences(far));
        // The seam column carries the same weights as the first column.
        for r in 0..RINGS {
            assert_eq!(w.influences(r * per + SEGMENTS), w.influences(r * per), "ring {r} seam");
        }
    }
    // The joint ring is shared between the two bones.
    let j = (RINGS / 2) * per;
    assert!(weight_of(&w, j, 0) > 0.2 && weight_of(&w, j, 1) > 0.2, "{:?}", w.influences(j));
    // A leaf segment of half the parent bone also works.
    let o = AutoWeightOptions { leaf_length: 0.5, max_influences: 2, ..AutoWeightOptions::DEFAULT };
    let w = auto_weights(&mesh, &s, &o).unwrap();
    assert!(w.max_influences() <= 2);
    // Skinning with the automatic weights at a half twist keeps DQS's radius.
    let mut pose = Pose::rest(&s);
    pose.rotations[1] = Quat::from_rotation_y(PI);
    let mut out = Mesh::new();
    skin_dqs(&mesh, &w, &palette_of(&s, &pose), &mut out).unwrap();
    assert!(joint_ring_radius(&out) > 0.9 * RADIUS);
}

#[test]
fn auto_weights_refuse_bad_options_and_directionless_leaves() {
    let mesh = cylinder();
    let s = two_bones();
    let d = AutoWeightOptions::DEFAULT;
    for bad in [
        AutoWeightOptions { max_influences: 0, ..d },
        AutoWeightOptions { max_influences: 9, candidates: 9, ..d },
        AutoWeightOptions { candidates: 2, ..d },
        AutoWeightOptions { candidates: 17, ..d },
        AutoWeightOptions { smoothing_iterations: 65, ..d },
        AutoWeightOptions { falloff: 0.0, ..d },
        AutoWeightOptions { falloff: f32::NAN, ..d },
        AutoWeightOptions { smoothing: 1.5, ..d },
        AutoWeightOptions { leaf_length: -1.0, ..d },
        AutoWeightOptions { weld_tolerance: 0.0, ..d },
    ] {
        assert!(matches!(auto_weights(&mesh, &s, &bad), Err(RigError::Parameter(_))), "{bad:?}");
    }
    // Every joint on one spot: a leaf has no direction to extend along.
    let flat = Skeleton::new(vec![
        Joint::new("a", None, Vec3::ZERO),
        Joint::new("b", Some(0), Vec3::ZERO),
    ])
    .unwrap();
    let o = AutoWeightOptions { leaf_length: 0.5, ..d };
    assert!(matches!(auto_weights(&mesh, &flat, &o), Err(RigError::ZeroLengthBone { .. })));
    let single = Skeleton::new(vec![Joint::new("a", None, Vec3::ZERO)]).unwrap();
    assert!(matches!(auto_weights(&mesh, &single, &o), Err(RigError::ZeroLengthBone { .. })));
    // As points they are fine.
    let w = auto_weights(&mesh, &flat, &d).unwrap();
    assert_eq!(w.len(), mesh.positions.len());
    let mut nan = mesh.clone();
    nan.positions[3].x = f32::NAN;
    assert!(matches!(auto_weights(&nan, &s, &d), Err(RigError::NotFinite { .. })));
}
