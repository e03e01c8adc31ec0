//! Animation, ours only (no Rust skinning or forward-kinematics crate is
//! compared): skinning, forward kinematics of many skeletons and clip
//! sampling for many instances.
//!
//! * `anim/skin lbs` and `anim/skin dqs`: 100 000 vertices (10 000 quick)
//!   with four influences each among the 60 joints of a random skeleton,
//!   positions and normals, [`skin_lbs`] and [`skin_dqs`] into a reused
//!   mesh; ns per vertex. Hand count per vertex, LBS: blending four 3×4
//!   palette matrices 4 × 24 = 96, the position 18, the normal by the
//!   cofactor matrix (three cross products 27, their combination 15, the
//!   determinant's sign 5) and its normalisation 10, about 170 flops; DQS:
//!   four 8-float blends with the hemisphere test 4 × 23 = 92, the
//!   normalisation 12, the point transform 40, the normal's rotation 30,
//!   about 175. The bound the table prints counts `f64` lanes; these loops
//!   are `f32`, which has twice the lanes.
//! * `anim/fk 1000x60`: [`Skeleton::model_matrices_batch`] of 1000 poses
//!   (100 quick) of a 60-joint skeleton, ns per skeleton (rayon spreads
//!   the poses over the cores).
//! * `anim/clip sample 60 joints x1000`: one 60-joint clip (rotation track
//!   on every joint, translation on the root, 2 s at 30 keys/s) sampled for
//!   1000 instances (100 quick) at staggered times with a cursor each, ns
//!   per instance.
//! * `anim/blend 2 layers 60 joints x1000`: for 1000 instances (100 quick),
//!   two sampled poses blended with [`blend_weighted`] (weights 0.3 and 0.7:
//!   translations and scales averaged, rotations by the hemisphere-aligned
//!   normalised weighted sum) and an upper-body override layer applied on
//!   top with [`apply_layers`] (a per-joint mask, slerp); ns per instance.

use crate::harness::{BenchError, Case, Config};
use armature::anim::{
    apply_layers, blend_weighted, skin_dqs, skin_lbs, skinning_palette, Clip, ClipCursor,
    Interpolation, Joint, JointTracks, Layer, Pose, Skeleton, SkinWeights, Track, Wrap,
};
use armature::mesh::Mesh;
use armature::rng::SplitMix64;
use glam::{Mat4, Quat, Vec3};
use std::hint::black_box;

const JOINTS: usize = 60;

fn random_axis(rng: &mut SplitMix64) -> Vec3 {
    Vec3::new(rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0))
        .normalize_or(Vec3::Y)
}

/// A 60-joint tree: each joint hangs off a random earlier one.
fn skeleton(rng: &mut SplitMix64) -> Result<Skeleton, BenchError> {
    let joints = (0..JOINTS)
        .map(|j| {
            let parent = if j == 0 { None } else { Some(rng.usize_below(j)) };
            Joint::new(format!("j{j}"), parent, random_axis(rng) * 0.1)
        })
        .collect();
    Skeleton::new(joints).map_err(|e| BenchError::Setup(format!("anim skeleton: {e}")))
}

fn random_pose(s: &Skeleton, rng: &mut SplitMix64) -> Pose {
    let mut p = Pose::rest(s);
    for r in &mut p.rotations {
        *r = Quat::from_axis_angle(random_axis(rng), rng.f32_in(-1.0, 1.0));
    }
    p
}

/// The skinning, forward-kinematics and clip-sampling cases.
///
/// # Errors
/// [`BenchError::Setup`] when an input cannot be built, or when skinning
/// the bind pose does not reproduce the mesh.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let setup = |what: &str, e: armature::RigError| BenchError::Setup(format!("anim {what}: {e}"));
    let mut rng = SplitMix64::new(0x5EED);
    let s = skeleton(&mut rng)?;
    let vertices = if cfg.quick { 10_000 } else { 100_000 };
    let mut rest = Mesh::new();
    for _ in 0..vertices {
        rest.positions.push(Vec3::new(
            rng.f32_in(-1.0, 1.0),
            rng.f32_in(-1.0, 1.0),
            rng.f32_in(-1.0, 1.0),
        ));
        rest.normals.push(random_axis(&mut rng));
    }
    let lists: Vec<Vec<(u32, f32)>> = (0..vertices)
        .map(|_| (0..4).map(|_| (rng.usize_below(JOINTS) as u32, rng.f32_in(0.1, 1.0))).collect())
        .collect();
    let weights = SkinWeights::new(&lists, JOINTS).map_err(|e| setup("weights", e))?;
    let inverse_bind = s.inverse_bind_matrices();
    let mut palette: Vec<Mat4> = Vec::new();
    // Check: the bind pose reproduces the mesh in both.
    skinning_palette(&s, &Pose::rest(&s), &inverse_bind, &mut palette)
        .map_err(|e| setup("palette", e))?;
    for dqs in [false, true] {
        let mut out = Mesh::new();
        if dqs {
            skin_dqs(&rest, &weights, &palette, &mut out).map_err(|e| setup("dqs", e))?;
        } else {
            skin_lbs(&rest, &weights, &palette, &mut out).map_err(|e| setup("lbs", e))?;
        }
        let worst = out
            .positions
            .iter()
            .zip(&rest.positions)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0f32, f32::max);
        if worst > 1e-4 {
            return Err(BenchError::Setup(format!(
                "anim skin (dqs {dqs}): the bind pose moves a vertex by {worst}"
            )));
        }
    }
    let pose = random_pose(&s, &mut rng);
    skinning_palette(&s, &pose, &inverse_bind, &mut palette).map_err(|e| setup("palette", e))?;

    let mut out = Vec::new();
    for (name, dqs, flops) in [("lbs", false, 170.0), ("dqs", true, 175.0)] {
        let rest = rest.clone();
        let weights = weights.clone();
        let palette = palette.clone();
        let mut skinned = Mesh::new();
        out.push(Case {
            name: format!("anim/skin {name} 100k x4"),
            note: format!(
                "{vertices} vertices × 4 influences of 60 joints, positions + normals, \
                 skin_{name} into a reused mesh; ns per vertex"
            ),
            evals: vertices,
            ours: Box::new(move || {
                let r = if dqs {
                    skin_dqs(&rest, &weights, &palette, &mut skinned)
                } else {
                    skin_lbs(&rest, &weights, &palette, &mut skinned)
                };
                black_box(r.ok());
                black_box(skinned.positions[0]);
            }),
            peer: None,
            flops: Some(flops),
            measured: None,
        });
    }

    let instances = if cfg.quick { 100 } else { 1000 };
    let poses: Vec<Pose> = (0..instances).map(|_| random_pose(&s, &mut rng)).collect();
    let fk_skeleton = s.clone();
    let mut matrices = Vec::new();
    out.push(Case {
        name: "anim/fk 1000x60".into(),
        note: format!(
            "{instances} poses of a 60-joint skeleton, Skeleton::model_matrices_batch \
             (rayon over poses); ns per skeleton"
        ),
        evals: instances,
        ours: Box::new(move || {
            fk_skeleton.model_matrices_batch(&poses, &mut matrices);
            black_box(matrices[matrices.len() - 1]);
        }),
        peer: None,
        flops: None,
        measured: None,
    });

    let keys = 61;
    let times: Vec<f32> = (0..keys).map(|k| k as f32 / 30.0).collect();
    let mut tracks = Vec::with_capacity(JOINTS);
    for j in 0..JOINTS {
        let mut t = JointTracks::new(j);
        let rotations = times
            .iter()
            .map(|_| Quat::from_axis_angle(random_axis(&mut rng), rng.f32_in(-1.0, 1.0)))
            .collect();
        t.rotation = Some(
            Track::new("rotation", times.clone(), rotations, Interpolation::Linear)
                .map_err(|e| setup("track", e))?,
        );
        if j == 0 {
            let moves = times.iter().map(|&x| Vec3::new(x, 0.0, 0.5 * x)).collect();
            t.translation = Some(
                Track::new("translation", times.clone(), moves, Interpolation::Linear)
                    .map_err(|e| setup("track", e))?,
            );
        }
        tracks.push(t);
    }
    let clip = Clip::new("bench", &s, tracks).map_err(|e| setup("clip", e))?;
    let mut states: Vec<(f32, ClipCursor, Pose)> =
        (0..instances).map(|k| (k as f32 * 0.013, ClipCursor::default(), Pose::rest(&s))).collect();
    out.push(Case {
        name: "anim/clip sample 60 joints x1000".into(),
        note: format!(
            "one 60-joint clip (61 linear keys per track) sampled for {instances} instances at \
             staggered times, one cursor each, advancing 1/60 s per batch; ns per instance"
        ),
        evals: instances,
        ours: Box::new(move || {
            for (t, cursor, pose) in &mut states {
                *t += 1.0 / 60.0;
                clip.sample_into(*t, Wrap::Loop, cursor, pose);
            }
            black_box(states[0].2.rotations[JOINTS - 1]);
        }),
        peer: None,
        flops: None,
        measured: None,
    });

    let blend_skeleton = s.clone();
    let pairs: Vec<(Pose, Pose, Pose)> = (0..instances)
        .map(|_| (random_pose(&s, &mut rng), random_pose(&s, &mut rng), random_pose(&s, &mut rng)))
        .collect();
    let mask: Vec<f32> = (0..JOINTS).map(|j| if j >= JOINTS / 2 { 1.0 } else { 0.0 }).collect();
    let mut blended: Vec<Pose> = vec![Pose::default(); instances];
    out.push(Case {
        name: "anim/blend 2 layers 60 joints x1000".into(),
        note: format!(
            "{instances} instances: blend_weighted of two poses (0.3, 0.7), then one masked \
             override layer (half the joints, weight 0.6) by apply_layers; ns per instance"
        ),
        evals: instances,
        ours: Box::new(move || {
            for ((a, b, c), out) in pairs.iter().zip(&mut blended) {
                let _ = blend_weighted(&blend_skeleton, &[(a, 0.3), (b, 0.7)], None, out);
                let _ = apply_layers(out, &[Layer::new(c, 0.6).with_mask(&mask)]);
            }
            black_box(blended[0].rotations[JOINTS - 1]);
        }),
        peer: None,
        flops: None,
        measured: None,
    });
    Ok(out)
}
