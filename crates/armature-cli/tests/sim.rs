//! `armature sim`: the example scenes bake, load back with the expected
//! frames, render and report; bad arguments and files exit 2 naming the value.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_armature");

fn scratch(sub: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim-tests").join(sub);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn example(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sim").join(name);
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

/// Every example at 0.2 s and 20 fps: 5 frames (round(0.2 · 20) + 1) at
/// k/20 s, every position finite, the topology of frame 0 throughout.
#[test]
fn examples_bake_and_load_back() {
    let dir = scratch("examples");
    for name in ["drape", "flag", "rope", "hair"] {
        let out = dir.join(format!("{name}.glb"));
        let o = armature(&[
            "sim",
            &example(&format!("{name}.json")),
            "-o",
            s(&out),
            "--seconds",
            "0.2",
            "--fps",
            "20",
        ]);
        assert!(o.status.success(), "{name}: exit {:?}: {}", o.status, stderr(&o));
        let nodes = armature::io::load_animated(&out).expect("load back");
        let (mesh, anim) = &nodes[0];
        let anim = anim.as_ref().unwrap_or_else(|| panic!("{name}: no animation"));
        assert_eq!(anim.frame_count(), 5, "{name}: frames");
        for (k, t) in anim.times.iter().enumerate() {
            assert!((t - k as f32 / 20.0).abs() < 1e-6, "{name}: time {k} = {t}");
        }
        assert!(mesh.triangle_count() > 0, "{name}");
        for (k, frame) in anim.positions.iter().enumerate() {
            assert_eq!(frame.len(), mesh.vertex_count(), "{name}: frame {k}");
            assert!(frame.iter().all(|p| p.is_finite()), "{name}: frame {k} not finite");
        }
        // The body moves: the last frame is not the first.
        let moved = anim.positions[4]
            .iter()
            .zip(&anim.positions[0])
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        assert!(moved > 1e-3, "{name}: the largest displacement is {moved} m");
    }
}

/// `--png` writes a PNG of the last frame and `--report` a series per frame;
/// an .obj gets the last frame, still.
#[test]
fn png_report_and_still_formats() {
    let dir = scratch("report");
    let (out, png, report) = (dir.join("drape.glb"), dir.join("drape.png"), dir.join("drape.json"));
    let o = armature(&[
        "sim",
        &example("drape.json"),
        "-o",
        s(&out),
        "--seconds",
        "0.3",
        "--fps",
        "30",
        "--png",
        s(&png),
        "--report",
        s(&report),
    ]);
    assert!(o.status.success(), "exit {:?}: {}", o.status, stderr(&o));
    let bytes = std::fs::read(&png).expect("png written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    let r: Value = serde_json::from_slice(&std::fs::read(&report).expect("report")).unwrap();
    let frames = 10;
    for key in [
        "time",
        "peak_stretch",
        "peak_bias_stretch",
        "kinetic",
        "potential",
        "elastic",
        "total",
        "substeps",
        "contacts",
        "drag_force",
    ] {
        let series = r[key].as_array().unwrap_or_else(|| panic!("{key} missing: {r}"));
        assert_eq!(series.len(), frames, "{key}");
    }
    assert_eq!(r["kind"], "cloth");
    assert_eq!(r["particles"], 32 * 32);
    let substeps: Vec<u64> =
        r["substeps"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert_eq!(substeps[0], 0, "frame 0 is the initial state");
    assert!(substeps[1..].iter().all(|&n| n == 16), "{substeps:?}");
    // Energy bookkeeping: the total is the sum of its parts in every frame.
    for k in 0..frames {
        let part = |key: &str| r[key][k].as_f64().unwrap();
        let sum = part("kinetic") + part("potential") + part("elastic");
        assert!((sum - part("total")).abs() <= 1e-9 * sum.abs().max(1.0), "frame {k}");
    }
    // The cloth starts 0.15 m above the ball and falls at g: it touches
    // within 0.2 s, and not in the first frame.
    let contacts: Vec<u64> =
        r["contacts"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert_eq!(contacts[1], 0, "{contacts:?}");
    assert!(contacts[6..].iter().all(|&c| c > 0), "{contacts:?}");

    let obj = dir.join("drape.obj");
    let o = armature(&[
        "sim",
        &example("drape.json"),
        "-o",
        s(&obj),
        "--seconds",
        "0.2",
        "--fps",
        "10",
    ]);
    assert!(o.status.success(), "exit {:?}: {}", o.status, stderr(&o));
    let meshes = armature::io::load(&obj).expect("obj");
    let top = meshes[0].positions.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    assert!(top < 1.0 - 0.1, "the .obj should hold the last frame (fallen), top at {top}");
}

/// Bad arguments and bad files: exit 2, one line, naming the value.
#[test]
fn bad_arguments_exit_2_naming_the_value() {
    let dir = scratch("bad");
    let out = dir.join("out.glb");
    let drape = example("drape.json");
    let bad_nan = dir.join("nan.toml");
    std::fs::write(
        &bad_nan,
        "kind = \"rope\"\nendpoints = [[0, 0, 0], [1, 0, 0]]\ngravity = [0, nan, 0]\n",
    )
    .unwrap();
    let bad_field = dir.join("field.json");
    std::fs::write(&bad_field, r#"{"kind": "cloth", "rectangle": {"origin": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 1, 0]}, "fabric": "silk"}"#).unwrap();
    let unknown = dir.join("unknown.json");
    std::fs::write(
        &unknown,
        r#"{"kind": "rope", "endpoints": [[0, 0, 0], [1, 0, 0]], "lniks": 4}"#,
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["--seconds", "0"], vec!["--seconds", "0"]),
        (vec!["--seconds", "-1"], vec!["--seconds", "-1"]),
        (vec!["--seconds", "NaN"], vec!["--seconds", "NaN"]),
        (vec!["--fps", "0"], vec!["--fps", "0"]),
        (vec!["--fps", "2"], vec!["--fps", "2"]),
        (vec!["--fps", "1e9"], vec!["--fps", "1000000000"]),
        (vec!["--seconds", "1000", "--fps", "30"], vec!["max_morph_frames", "30001"]),
    ];
    for (extra, needles) in cases {
        let mut args = vec!["sim", drape.as_str(), "-o", s(&out)];
        args.extend(&extra);
        let o = armature(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{extra:?}: {err:?} lacks {n:?}");
        }
        assert_eq!(err.lines().count(), 1, "{extra:?}: {err}");
    }
    for (file, needles) in [
        (&bad_nan, vec!["gravity", "NaN"]),
        (&bad_field, vec!["fabric", "silk"]),
        (&unknown, vec!["lniks"]),
    ] {
        let o = armature(&["sim", s(file), "-o", s(&out), "--seconds", "0.1"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", file.display());
        for n in needles {
            assert!(err.contains(n), "{}: {err:?} lacks {n:?}", file.display());
        }
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    let o = armature(&["sim", &drape, "-o", s(&dir.join("out.ply")), "--seconds", "0.1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("ply"), "{}", stderr(&o));
}
