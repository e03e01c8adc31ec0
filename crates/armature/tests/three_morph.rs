//! A differential test of the morph-target animations `armature::io` bakes:
//! three.js (npm `three`, its GLTFLoader and AnimationMixer, run by
//! `tests/gltf/three_morph.mjs`) plays the .glb at the keyframes and halfway
//! between them, and the vertices it morphs must be the frames written and
//! their linear blends. Never skipped: without Node.js or the package it
//! fails with the install command.

#![cfg(feature = "io")]

mod morph_grid;

use armature::io::{self, MorphAnimation, Node, Scene};
use glam::{Mat3, Mat4, Quat, Vec3};
use morph_grid::{animated, FPS};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const INSTALL_HINT: &str = "npm ci --prefix tests/gltf";

/// three.js sums in f64 from the f32 file; we blend in f32: round-off only.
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
        .arg(root.join("tests/gltf/three_morph.mjs"))
        .arg(file)
        .args(times.iter().map(f32::to_string))
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `node` ({e}): install Node.js, then `{INSTALL_HINT}`")
        });
    assert!(
        out.status.success(),
        "three_morph.mjs failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("three_morph.mjs prints JSON")
}

fn vec3s(v: &Value) -> Vec<Vec3> {
    let xs: Vec<f32> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect();
    xs.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
}

/// The largest |a − b| over the vertices, relative to the largest
/// coordinate of `b` (at least 1).
fn error(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len());
    morph_grid::relative_error(a, b)
}

/// One animated node: its name, transform and animation.
struct Animated {
    name: &'static str,
    transform: Mat4,
    anim: MorphAnimation,
}

#[test]
fn three_js_plays_the_frames_and_their_linear_blends() {
    let (cloth, cloth_anim) = animated("ripple", 30, 0.0, true);
    let (bare, bare_anim) = animated("bare", 12, 0.0, false);
    let cloth_t =
        Mat4::from_rotation_translation(Quat::from_rotation_x(-0.9), Vec3::new(0.5, 1.0, -2.0));
    let bare_t = Mat4::from_scale_rotation_translation(
        Vec3::new(1.5, 0.5, 2.0),
        Quat::from_rotation_z(0.4),
        Vec3::new(-3.0, 0.0, 0.0),
    );
    let nodes = [
        Animated { name: "cloth", transform: cloth_t, anim: cloth_anim },
        Animated { name: "bare", transform: bare_t, anim: bare_anim },
    ];
    let scene = Scene::new()
        .with_node(
            Node::new("cloth", cloth)
                .with_transform(cloth_t)
                .with_morph_animation(nodes[0].anim.clone()),
        )
        .with_node(
            Node::new("bare", bare)
                .with_transform(bare_t)
                .with_morph_animation(nodes[1].anim.clone()),
        );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ripple.glb");
    io::save(&path, &scene).unwrap();

    // Every keyframe of the longer clip, halfway and a quarter of the way
    // between keyframes, before the start and past the end (clamped).
    let mut times: Vec<f32> = (0..30).map(|k| k as f32 / FPS).collect();
    times.extend((0..29).map(|k| (k as f32 + 0.5) / FPS));
    times.extend((0..29).step_by(4).map(|k| (k as f32 + 0.25) / FPS));
    times.extend([-1.0, 5.0]);
    let report = three(&path, &times);
    let clips = report["clips"].as_array().unwrap();
    let names: Vec<&str> = clips.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["ripple", "bare"], "one clip per animation");

    let (mut worst_p, mut worst_n, mut checked) = (0.0f32, 0.0f32, 0usize);
    for (clip, playing) in clips.iter().zip(&nodes) {
        let duration = clip["duration"].as_f64().unwrap() as f32;
        assert!(
            (duration - playing.anim.duration()).abs() < 1e-6,
            "clip {}: duration {duration} for {}",
            playing.anim.name,
            playing.anim.duration()
        );
        for sample in clip["samples"].as_array().unwrap() {
            let t = sample["time"].as_f64().unwrap() as f32;
            for m in sample["meshes"].as_array().unwrap() {
                let name = m["name"].as_str().unwrap();
                let node =
                    nodes.iter().find(|n| n.name == name).unwrap_or_else(|| panic!("{name}"));
                let targets = node.anim.frame_count() - 1;
                let want_names: Vec<String> = (1..=targets).map(|k| format!("frame {k}")).collect();
                assert_eq!(m["targetNames"], serde_json::json!(want_names), "{name}");
                // The other clip's mesh rests at frame 0.
                let at = if std::ptr::eq(node, playing) { t } else { f32::NEG_INFINITY };
                let influences: Vec<f64> = m["influences"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|w| w.as_f64().unwrap())
                    .collect();
                assert_eq!(influences.len(), targets, "{name}");
                let sum: f64 = influences.iter().sum();
                assert!(sum <= 1.0 + 1e-6, "{name} at {t}: influences sum to {sum}");

                let mut want = Vec::new();
                node.anim.sample_positions(at, &mut want);
                want.iter_mut().for_each(|p| *p = node.transform.transform_point3(*p));
                let got = vec3s(&m["positions"]);
                let e = error(&got, &want);
                assert!(e <= TOLERANCE, "{name} at t = {at}: positions differ by {e:e} (relative)");
                worst_p = worst_p.max(e);

                let mut want = Vec::new();
                node.anim.sample_normals(at, &mut want);
                let got = vec3s(&m["normals"]);
                if want.is_empty() {
                    // The mesh has no normals: three.js computes none either.
                    assert!(got.is_empty(), "{name}: {} normals", got.len());
                } else {
                    let nm = Mat3::from_mat4(node.transform).inverse().transpose();
                    want.iter_mut().for_each(|v| *v = (nm * *v).normalize());
                    let e = error(&got, &want);
                    assert!(e <= TOLERANCE, "{name} at t = {at}: normals differ by {e:e}");
                    worst_n = worst_n.max(e);
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 2 * 2 * times.len(), "two clips × two meshes × every time");
    println!(
        "three.js against the baked frames: worst relative error {worst_p:e} (positions), \
         {worst_n:e} (normals) over {} times",
        times.len()
    );
}
