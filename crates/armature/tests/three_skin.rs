//! A differential test of the skins and skeletal clips `armature::io`
//! writes: three.js (npm `three`, its GLTFLoader and AnimationMixer, run by
//! `tests/gltf/three_skin.mjs`) plays each clip of the .glb, and every
//! joint's world matrix (`bone.matrixWorld`) must be our forward kinematics
//! of the sampled pose, and every vertex three.js skins
//! (`SkinnedMesh.applyBoneTransform`) the linear blend `Σ wᵢ · Mᵢ · IBMᵢ · p`
//! computed here by hand. The skeleton has six joints with a non-trivial
//! rest pose (rotations, a non-uniform scale), the mesh was bound in
//! another pose than the rest, and the clip has `LINEAR`, `STEP` and
//! `CUBICSPLINE` tracks of translation, rotation and scale. Never skipped:
//! without Node.js or the package it fails with the install command.

#![cfg(feature = "io")]

mod skin_rig;

use armature::anim::Wrap;
use armature::io::{self, Node, Scene, SkinBinding};
use armature::mesh::Mesh;
use glam::{Mat4, Vec3};
use serde_json::Value;
use skin_rig::rig;
use std::path::{Path, PathBuf};
use std::process::Command;

const INSTALL_HINT: &str = "npm ci --prefix tests/gltf";

/// three.js composes in f64 from the f32 file, we in f32: round-off only,
/// relative to the largest coordinate (at least 1).
const TOLERANCE: f32 = 1e-5;

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Run three.js over `file` at `times`: the script's JSON.
fn three(file: &Path, times: &[f32]) -> Value {
    let root = repo_root();
    assert!(
        root.join("tests/gltf/node_modules/three").is_dir(),
        "the npm package three is not installed; run `{INSTALL_HINT}` in the repository root \
         (scripts/test-deps.sh does it)"
    );
    let out = Command::new("node")
        .arg(root.join("tests/gltf/three_skin.mjs"))
        .arg(file)
        .args(times.iter().map(f32::to_string))
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `node` ({e}): install Node.js, then `{INSTALL_HINT}`")
        });
    assert!(
        out.status.success(),
        "three_skin.mjs failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("three_skin.mjs prints JSON")
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect()
}

/// The largest |a − b| relative to the largest |b| (at least 1).
fn relative(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f32, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max) / scale
}

/// Linear blend skinning by hand: Σ wᵢ · Mᵢ · IBMᵢ · p over the top four
/// influences (what the file holds).
fn blend(skin: &SkinBinding, model: &[Mat4], mesh: &Mesh) -> Vec<f32> {
    let mut out = Vec::new();
    for (v, p) in mesh.positions.iter().enumerate() {
        let (joints, weights) = skin.weights.top4(v);
        let mut q = Vec3::ZERO;
        for (j, w) in joints.iter().zip(weights) {
            if w != 0.0 {
                let j = *j as usize;
                q += w * (model[j] * skin.inverse_bind[j]).transform_point3(*p);
            }
        }
        out.extend(q.to_array());
    }
    out
}

#[test]
fn three_js_poses_the_joints_and_skins_the_vertices_as_we_do() {
    let (mesh, skin) = rig();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("body.glb");
    io::save(
        &path,
        &Scene::new().with_node(Node::new("body", mesh.clone()).with_skin(skin.clone())),
    )
    .unwrap();
    // Ten times between, never on, the STEP keys; one before the start and one past the end.
    let times = [-0.5, 0.13, 0.37, 0.61, 0.88, 1.04, 1.29, 1.55, 1.83, 2.4];
    let report = three(&path, &times);
    println!("three.js r{}", report["three"]);
    let clips = report["clips"].as_array().unwrap();
    let names: Vec<&str> = clips.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["wave", "idle"], "one three.js clip per clip");
    let tracks: Vec<&str> =
        clips[0]["tracks"].as_array().unwrap().iter().map(|t| t.as_str().unwrap()).collect();
    // three.js: 2300 discrete, 2301 linear, and the loader's cubic-spline interpolant (custom).
    assert!(tracks.iter().any(|t| t.ends_with(" 2300")), "a STEP track: {tracks:?}");
    assert!(tracks.iter().any(|t| t.ends_with(" 2301")), "a LINEAR track: {tracks:?}");
    assert!(
        tracks.iter().any(|t| !t.ends_with(" 2300") && !t.ends_with(" 2301")),
        "a CUBICSPLINE track: {tracks:?}"
    );
    let s = &skin.skeleton;
    let (mut worst_bone, mut worst_vertex, mut compared) = (0.0f32, 0.0f32, 0usize);
    for (clip, ours) in clips.iter().zip(&skin.clips) {
        assert!((clip["duration"].as_f64().unwrap() as f32 - ours.duration()).abs() < 1e-6);
        let samples = clip["samples"].as_array().unwrap();
        assert_eq!(samples.len(), times.len());
        for sample in samples {
            let t = sample["time"].as_f64().unwrap() as f32;
            let model = s.model_matrices(&ours.sample(s, t, Wrap::Clamp));
            let m = &sample["meshes"][0];
            assert_eq!(m["name"], "body");
            let bones = m["bones"].as_array().unwrap();
            assert_eq!(bones.len(), s.len());
            for (j, bone) in bones.iter().enumerate() {
                let want = model[j].to_cols_array();
                let got = floats(&bone["matrixWorld"]);
                let e = relative(&got, &want);
                assert!(
                    e <= TOLERANCE,
                    "clip {} at t = {t}: joint {j} ({}) world matrix differs by {e:e}:\n three {got:?}\n ours  {want:?}",
                    ours.name,
                    s.name(j)
                );
                worst_bone = worst_bone.max(e);
            }
            let want = blend(&skin, &model, &mesh);
            let got = floats(&m["positions"]);
            let e = relative(&got, &want);
            assert!(
                e <= TOLERANCE,
                "clip {} at t = {t}: skinned vertices differ by {e:e}",
                ours.name
            );
            worst_vertex = worst_vertex.max(e);
            compared += 1;
        }
    }
    assert_eq!(compared, 2 * times.len());
    // The clip moves the joints: the check is not of the rest pose against itself.
    let rest = s.rest_matrices();
    let moved = s.model_matrices(&skin.clips[0].sample(s, 0.88, Wrap::Clamp));
    assert!(moved.iter().zip(&rest).all(|(a, b)| !a.abs_diff_eq(*b, 1e-3)), "every joint moves");
    println!(
        "three.js against ours: worst relative error {worst_bone:e} (joint world matrices), \
         {worst_vertex:e} (skinned vertices) over {} times × 2 clips",
        times.len()
    );
}
