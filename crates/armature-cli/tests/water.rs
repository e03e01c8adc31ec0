//! `armature sim` on water: every example of `examples/water/` bakes into
//! an animated glTF that loads back with the expected frames, finite and
//! moving; the report carries the model's figures; bad water files exit 2
//! naming the field.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_armature");

fn scratch(sub: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("water-tests").join(sub);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn example(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/water").join(name);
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

/// Every example at 0.5 s and 10 fps: 6 frames at k/10 s, every position
/// finite, one topology throughout, and the water moves.
#[test]
fn examples_bake_and_load_back() {
    let dir = scratch("examples");
    for name in [
        "pond.json",
        "rain.toml",
        "storm.json",
        "swell.json",
        "waves.json",
        "tide.json",
        "beach.json",
        "flume.json",
        "dam.json",
    ] {
        let stem = name.split('.').next().unwrap();
        let out = dir.join(format!("{stem}.glb"));
        let o =
            armature(&["sim", &example(name), "-o", s(&out), "--seconds", "0.5", "--fps", "10"]);
        assert!(o.status.success(), "{name}: exit {:?}: {}", o.status, stderr(&o));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("water ("), "{name}: {stdout}");
        let nodes = armature::io::load_animated(&out).expect("load back");
        let (mesh, anim) = &nodes[0];
        let anim = anim.as_ref().unwrap_or_else(|| panic!("{name}: no animation"));
        assert_eq!(anim.frame_count(), 6, "{name}: frames");
        for (k, t) in anim.times.iter().enumerate() {
            assert!((t - k as f32 / 10.0).abs() < 1e-6, "{name}: time {k} = {t}");
        }
        assert!(mesh.triangle_count() > 0, "{name}");
        for (k, frame) in anim.positions.iter().enumerate() {
            assert_eq!(frame.len(), mesh.vertex_count(), "{name}: frame {k}");
            assert!(frame.iter().all(|p| p.is_finite()), "{name}: frame {k} not finite");
        }
        let moved = anim.positions[5]
            .iter()
            .zip(&anim.positions[0])
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        assert!(moved > 1e-4, "{name}: the largest displacement is {moved} m");
    }
}

/// The report of the pond: the wave grid's volume and energy per frame;
/// the shallow flume's volume is conserved with walls.
#[test]
fn reports_carry_the_model_figures() {
    let dir = scratch("report");
    for (name, model) in [("pond.json", "ripples"), ("flume.json", "shallow")] {
        let (out, report, png) = (dir.join("w.glb"), dir.join("w.json"), dir.join("w.png"));
        let o = armature(&[
            "sim",
            &example(name),
            "-o",
            s(&out),
            "--seconds",
            "1",
            "--fps",
            "10",
            "--report",
            s(&report),
            "--png",
            s(&png),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        assert_eq!(r["kind"], "water");
        assert_eq!(r["model"], model);
        let volume: Vec<f64> =
            r["volume"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(volume.len(), 11);
        if model == "shallow" {
            let v0 = volume[0];
            for v in &volume {
                assert!((v - v0).abs() <= 1e-9 * v0, "flume volume {v} against {v0}");
            }
        }
        let png = std::fs::read(&png).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}

/// Bad water files exit 2 naming the field; they never run.
#[test]
fn bad_water_files_name_the_field() {
    let dir = scratch("bad");
    let cases = [
        (
            r#"{"kind": "water", "model": {"kind": "ripples", "grid": {"speed": -1.0}}}"#,
            "model.grid.speed",
        ),
        (
            r#"{"kind": "water", "model": {"kind": "ripples", "grid": {"cells": [0, 10]}}}"#,
            "model.grid",
        ),
        (r#"{"kind": "water", "model": {"kind": "ocean", "ocean": {"size": 100}}}"#, "model.ocean"),
        (
            r#"{"kind": "water", "model": {"kind": "gerstner", "waves": [{"direction": [1, 0], "wavelength": 2.0, "amplitude": 1.0, "steepness": 1.0}]}}"#,
            "model.waves",
        ),
        (
            r#"{"kind": "water", "model": {"kind": "waves", "parallel": [{"direction": [1, 0], "wavelength": -3.0, "amplitude": 0.1}]}}"#,
            "model.parallel[0]",
        ),
        (
            r#"{"kind": "water", "model": {"kind": "shallow", "shallow": {"cfl": 2.0}}}"#,
            "model.shallow",
        ),
        (r#"{"kind": "water", "model": {"kind": "harmonic", "map": "missing.png"}}"#, "model.map"),
        (r#"{"kind": "water", "model": {"kind": "ripples"}, "mesh": [1, 5]}"#, "mesh"),
        (r#"{"kind": "water", "model": {"kind": "lava"}}"#, "model"),
        (r#"{"kind": "water", "model": {"kind": "ripples"}, "colour": 1}"#, "colour"),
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

/// A run past the work budget is refused before it starts.
#[test]
fn work_is_bounded_before_it_runs() {
    let dir = scratch("budget");
    let file = dir.join("huge.json");
    std::fs::write(
        &file,
        r#"{"kind": "water", "model": {"kind": "ripples", "grid": {"cells": [2048, 2048], "spacing": 0.001, "speed": 5.0}}, "mesh": [64, 64]}"#,
    )
    .unwrap();
    let started = std::time::Instant::now();
    let o = armature(&["sim", s(&file), "-o", s(&dir.join("o.glb")), "--seconds", "60"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("work budget"), "{}", stderr(&o));
    assert!(started.elapsed().as_secs() < 30);
}
