//! `armature anim`: the built-in character, a description and a BVH file
//! export skinned glTF that loads back with its skeleton and clips, the
//! film strip renders, BVH goes out and back in; bad files and arguments
//! exit 2 naming the field, joint or line.

use armature::anim::Wrap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_armature");

fn scratch(sub: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("anim-tests").join(sub);
    // Fresh each run: a `.bin` left by the last run is (rightly) not replaced without --force.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn example(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/anim").join(name);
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

#[test]
fn the_default_character_exports_its_skin_and_five_clips() {
    let dir = scratch("defaults");
    let (glb, png, bvh) = (dir.join("humanoid.glb"), dir.join("walk.png"), dir.join("walk.bvh"));
    let o = armature(&["anim", "-o", s(&glb), "--png", s(&png), "--bvh-out", s(&bvh)]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "exit {:?}: {err}", o.status);
    assert!(out.contains("26 joints") && out.contains("clip \"jog\""), "{out}");
    let skinned = armature::io::load_skinned(&glb).expect("load back");
    assert_eq!(skinned.len(), 1);
    let skin = &skinned[0].skin;
    assert_eq!(skin.skeleton, armature::anim::humanoid::skeleton());
    let names: Vec<&str> = skin.clips.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["walk", "run", "jump", "fall_over", "jog"]);
    // The clips read back sample to the poses the library makes.
    let body = armature::anim::humanoid::skeleton();
    let walk = armature::anim::humanoid::walk(&body, &Default::default()).unwrap();
    for k in 0..=10 {
        let t = k as f32 * 0.1;
        let (a, b) =
            (walk.sample(&body, t, Wrap::Clamp), skin.clips[0].sample(&body, t, Wrap::Clamp));
        for j in 0..body.len() {
            assert!((a.translations[j] - b.translations[j]).length() < 1e-5);
            let d = a.rotations[j].dot(b.rotations[j]).abs();
            assert!(d > 1.0 - 1e-6, "joint {j} at {t}: {d}");
        }
    }
    let picture = std::fs::read(&png).unwrap();
    assert_eq!(&picture[1..4], b"PNG");
    // The BVH written reads back with the same skeleton shape and 32 frames.
    let o = armature(&["anim", "--bvh", s(&bvh), "-o", s(&dir.join("back.glb"))]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("26 joints"), "{out}");
    let text = std::fs::read_to_string(&bvh).unwrap();
    assert!(text.contains("Frames: 32"), "{}", &text[text.len().saturating_sub(300)..]);
}

#[test]
fn a_description_and_a_bvh_file_build_characters() {
    let dir = scratch("files");
    let glb = dir.join("character.glb");
    let o = armature(&[
        "anim",
        &example("character.json"),
        "-o",
        s(&glb),
        "--clip",
        "jump",
        "--png",
        s(&dir.join("jump.png")),
        "--skinning",
        "lbs",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("clip \"jump\"") && out.contains("clip \"fall_over\""), "{out}");
    let wave = dir.join("wave.gltf");
    let o = armature(&["anim", "--bvh", &example("wave.bvh"), "-o", s(&wave)]);
    let (_, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let skinned = armature::io::load_skinned(&wave).unwrap();
    assert_eq!(skinned[0].skin.clips.len(), 1);
    // The rest pose in a format without skins.
    let o = armature(&["anim", "-o", s(&dir.join("rest.obj"))]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("rest pose"), "{out}");
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let dir = scratch("bad");
    let write = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let cases: Vec<(PathBuf, bool, &str)> = vec![
        (write("speed.json", r#"{"clips": [{"kind": "walk", "speed": -2}]}"#), false, "clips[0]"),
        (write("unknown.json", r#"{"clips": [{"kind": "moonwalk"}]}"#), false, "moonwalk"),
        (write("blend.json", r#"{"clips": [{"kind": "blend", "name": "b", "of": ["walk"]}]}"#), false, "clips[0].of[0]"),
        (write("channels.bvh", "HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 7 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n"), true, "line"),
        (write("truncated.bvh", "HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 3\nFrame Time: 0.1\n0 0 0\n1 1 1\n"), true, "line"),
    ];
    for (path, bvh, needle) in &cases {
        let out = dir.join("out.glb");
        let o = if *bvh {
            armature(&["anim", "--bvh", s(path), "-o", s(&out)])
        } else {
            armature(&["anim", s(path), "-o", s(&out)])
        };
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", path.display());
        assert!(err.contains(needle), "{}: {err}", path.display());
    }
    let o = armature(&["anim", "-o", s(&dir.join("x.glb")), "--clip", "tango"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("tango") && err.contains("\"walk\""), "{err}");
    let o = armature(&["anim", "-o", s(&dir.join("x.fbx"))]);
    assert_eq!(o.status.code(), Some(2));
}
