//! `armature sim` on ragdolls: every example of `examples/ragdoll/` bakes
//! into a skinned glTF whose one clip has the expected keys and moves the
//! joints; the report carries the conservation and drift figures; bad
//! ragdoll files exit 2 naming the field.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_armature");

fn scratch(sub: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ragdoll-tests").join(sub);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn example(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ragdoll").join(name);
    p.to_str().expect("utf-8 path").to_owned()
}

fn armature(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run armature")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Every example at 1 s and 10 fps: a skinned node with one clip of 11
/// keys, the skeleton's joints moving, and the obstacles beside it.
#[test]
fn examples_bake_into_skinned_gltf() {
    let dir = scratch("examples");
    for name in
        ["pendulum.json", "chapter21.json", "drift.json", "fall.json", "stairs.json", "chain.toml"]
    {
        let stem = name.split('.').next().unwrap();
        let out = dir.join(format!("{stem}.glb"));
        let o = armature(&["sim", &example(name), "-o", s(&out), "--seconds", "1", "--fps", "10"]);
        assert!(o.status.success(), "{name}: exit {:?}: {}", o.status, stderr(&o));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("ragdoll ("), "{name}: {stdout}");
        let bytes = std::fs::read(&out).unwrap();
        let skinned = armature::io::read_gltf_skinned(&bytes, None).expect("read back");
        assert_eq!(skinned.len(), 1, "{name}: one skinned node");
        let skin = &skinned[0].skin;
        assert_eq!(skin.clips.len(), 1, "{name}: one clip");
        let clip = &skin.clips[0];
        assert!((clip.duration() - 1.0).abs() < 1e-4, "{name}: duration {}", clip.duration());
        let first = clip.sample(&skin.skeleton, 0.0, armature::anim::Wrap::Clamp);
        let last = clip.sample(&skin.skeleton, 1.0, armature::anim::Wrap::Clamp);
        let m0 = skin.skeleton.model_matrices(&first);
        let m1 = skin.skeleton.model_matrices(&last);
        let moved = m0
            .iter()
            .zip(&m1)
            .map(|(a, b)| (a.w_axis - b.w_axis).truncate().length())
            .fold(0.0f32, f32::max);
        assert!(moved > 1e-3, "{name}: the joints moved at most {moved} m");
        assert!(m1.iter().all(|m| m.is_finite()), "{name}: non-finite joint");
    }
}

/// The report of Chapter 21's rods with gravity off: momentum kept to
/// 1e-9 relative frame by frame, and the pin's gap below 1e-9 m with RATTLE
/// but growing without it.
#[test]
fn reports_carry_momentum_and_drift() {
    let dir = scratch("report");
    let mut ends = Vec::new();
    for name in ["chapter21.json", "drift.json"] {
        let (out, report, png) = (dir.join("r.glb"), dir.join("r.json"), dir.join("r.png"));
        let o = armature(&[
            "sim",
            &example(name),
            "-o",
            s(&out),
            "--seconds",
            "5",
            "--fps",
            "30",
            "--report",
            s(&report),
            "--png",
            s(&png),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        assert_eq!(r["kind"], "ragdoll");
        assert_eq!(r["model"], "pinned_rods");
        let frames = r["frames"].as_array().unwrap();
        assert_eq!(frames.len(), 151);
        let p = |f: &Value, k: &str, i: usize| f[k][i].as_f64().unwrap();
        let (px, py, l) = (
            p(&frames[0], "linear_momentum", 0),
            p(&frames[0], "linear_momentum", 1),
            p(&frames[0], "angular_momentum", 2),
        );
        for f in frames {
            let scale = px.hypot(py);
            assert!((p(f, "linear_momentum", 0) - px).abs() <= 1e-9 * scale, "{name}");
            assert!((p(f, "linear_momentum", 1) - py).abs() <= 1e-9 * scale, "{name}");
            assert!((p(f, "angular_momentum", 2) - l).abs() <= 1e-9 * l.abs(), "{name}");
        }
        ends.push(frames.last().unwrap()["drift"].as_f64().unwrap());
        let png = std::fs::read(&png).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
    assert!(ends[0] < 1e-9, "RATTLE gap {}", ends[0]);
    assert!(ends[1] > 1e-5, "naive gap {}", ends[1]);
}

/// Bad ragdoll files exit 2 naming the field; they never run.
#[test]
fn bad_ragdoll_files_name_the_field() {
    let dir = scratch("bad");
    let cases = [
        (
            r#"{"kind": "ragdoll", "model": {"kind": "chain", "lengths": [1, 1], "masses": [1, -1]}}"#,
            "model",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "chain", "lengths": [1, 1], "masses": [1]}}"#,
            "model.masses",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "chain", "lengths": [], "masses": []}}"#,
            "model.lengths",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "humanoid", "start": {"clip": "dance"}}}"#,
            "model.start.clip",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "humanoid", "start": {"clip": "walk", "time": 99}}}"#,
            "model.start.time",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "pinned_rods", "rods": [{"length": 1, "mass": 1, "center": [0, 0]}], "pins": [{"a": 0, "at_a": [3, 0], "at_b": [0, 0]}]}}"#,
            "model",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "pinned_rods", "rods": [{"length": 1, "mass": 1, "center": [0, 0]}], "pins": [{"a": 4, "at_a": [0.5, 0], "at_b": [0, 0]}]}}"#,
            "model",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "humanoid"}, "solver": {"substep": 0}}"#,
            "solver.substep",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "humanoid"}, "solver": {"restitution": 2}}"#,
            "solver.restitution",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "humanoid"}, "ground": {"kind": "stairs", "steps": 0, "rise": 0.2, "run": 0.3}}"#,
            "ground",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "humanoid"}, "obstacles": [{"center": [0, 0, 0], "half_extents": [0, 1, 1]}]}"#,
            "obstacles[0]",
        ),
        (
            r#"{"kind": "ragdoll", "model": {"kind": "humanoid"}, "solver": {"substep": 1e-9}}"#,
            "solver.substep",
        ),
        (r#"{"kind": "ragdoll", "model": {"kind": "octopus"}}"#, "model"),
        (r#"{"kind": "ragdoll", "model": {"kind": "humanoid"}, "colour": 1}"#, "colour"),
    ];
    for (k, (text, field)) in cases.iter().enumerate() {
        let file = dir.join(format!("bad{k}.json"));
        std::fs::write(&file, text).unwrap();
        let o = armature(&["sim", s(&file), "-o", s(&dir.join("out.glb")), "--seconds", "0.2"]);
        assert_eq!(o.status.code(), Some(2), "{text}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(field), "{text}: the message does not name {field}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
