//! `armature ik`: the default scene and every example solve and report;
//! the solution JSON holds what reaches the targets; a `.glb` bake loads
//! back with its skeleton and the reach clip; bad files exit 2 naming the
//! field; an unreachable target is a reported result, exit 0.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_armature");

fn scratch(sub: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ik-tests").join(sub);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn example(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ik").join(name);
    p.to_str().expect("utf-8 path").to_owned()
}

fn armature(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run armature")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn solution(o: &Output) -> serde_json::Value {
    let (out, err) = text(o);
    assert!(o.status.success(), "exit {:?}: {err}", o.status);
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

#[test]
fn the_default_scene_reaches_the_cup_and_bakes_a_skinned_reach() {
    let v = solution(&armature(&["ik"]));
    assert_eq!(v["reached"], true, "{v}");
    assert!(v["position_error"].as_f64().unwrap() < 1e-4);
    assert!(v["limit_violation"].as_f64().unwrap() <= 1e-6, "{v}");
    let e = &v["effectors"][0];
    assert_eq!(e["joint"], "hand_end_r");
    let p: Vec<f64> =
        e["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let cup = armature::desc::ik::CUP;
    let d = ((p[0] - cup[0]).powi(2) + (p[1] - cup[1]).powi(2) + (p[2] - cup[2]).powi(2)).sqrt();
    assert!(d < 1e-4, "hand at {p:?}, cup at {cup:?}");
    // The bake: a skinned body with one clip whose last pose holds the hand at the cup.
    let dir = scratch("default");
    let (glb, png) = (dir.join("reach.glb"), dir.join("reach.png"));
    let o = armature(&["ik", "-o", s(&glb), "--png", s(&png)]);
    let (_, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("reached"), "{err}");
    assert!(png.is_file());
    let skinned = armature::io::load_skinned(&glb).expect("load back");
    assert_eq!(skinned.len(), 1);
    let skin = &skinned[0].skin;
    assert_eq!(skin.clips.len(), 1);
    let clip = &skin.clips[0];
    let last = clip.sample(&skin.skeleton, clip.duration(), armature::anim::Wrap::Clamp);
    let m = skin.skeleton.model_matrices(&last);
    let hand = m[skin.skeleton.find("hand_end_r").unwrap()].w_axis.truncate();
    let off = (hand.as_dvec3() - glam::DVec3::from_array(cup)).length();
    assert!(off < 1e-3, "the baked clip ends {off} m from the cup");
}

#[test]
fn every_example_solves() {
    for name in ["reach.json", "two_hands.json", "chain2d.json", "arm3d.toml"] {
        let v = solution(&armature(&["ik", &example(name)]));
        assert_eq!(v["reached"], true, "{name}: {v}");
        assert!(v["limit_violation"].as_f64().unwrap() <= 1e-6, "{name}: {v}");
    }
}

#[test]
fn an_unreachable_target_is_reported_not_refused() {
    let v = solution(&armature(&["ik", &example("unreachable.json")]));
    assert_eq!(v["reached"], false, "{v}");
    // Two unit bones toward (3, 1): the tip stops at reach 2 on the line to the target.
    let e = &v["effectors"][0];
    let p: Vec<f64> =
        e["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
    assert!((r - 2.0).abs() < 1e-6, "tip at {p:?}");
    assert!((p[1] / p[0] - 1.0 / 3.0).abs() < 1e-4, "tip at {p:?}");
    let err = e["position_error"].as_f64().unwrap();
    assert!((err - (10f64.sqrt() - 2.0)).abs() < 1e-6, "{err}");
}

#[test]
fn bad_scenes_exit_2_naming_the_field() {
    let dir = scratch("bad");
    let cases = [
        (r#"{"effectors": [{"joint": "nose", "target": [0, 1, 0]}]}"#, "effectors[0].joint"),
        (r#"{"effectors": [{"joint": "hand_r", "target": [0, 1, 0]}], "fps": -1}"#, "fps"),
        (
            r#"{"model": {"kind": "chain", "bones": [{"length": 0}]}, "effectors": [{"joint": "end", "target": [1, 0, 0]}]}"#,
            "model.bones[0].length",
        ),
        (
            r#"{"model": {"kind": "chain", "bones": [{"length": 1, "joint": {"kind": "hinge", "min_degrees": 10, "max_degrees": -10}}]}, "effectors": [{"joint": "end", "target": [1, 0, 0]}]}"#,
            "model.bones[0].joint",
        ),
        (r#"{"effectors": []}"#, "effectors"),
        (r#"{"effectors": [{"joint": "hand_r", "target": [0, 1, 0], "weight": 0}]}"#, "effectors"),
        (r#"{"solver": "newton"}"#, "solver"),
        (r#"{"frames": 0}"#, "frames"),
        (r#"{"frames": 10000, "max_iterations": 100000}"#, "max_iterations"),
    ];
    for (k, (json, field)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{k}.json"));
        std::fs::write(&path, json).unwrap();
        let o = armature(&["ik", s(&path)]);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{json}: {err}");
        assert!(err.contains(field), "{json}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let o = armature(&["ik", "-o", s(&dir.join("out.obj"))]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o).1);
}
