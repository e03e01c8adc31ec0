//! Morph-target animation through `armature::io`: a rippling grid whose
//! vertices move by a known function of time is baked into .glb, .gltf +
//! .bin and embedded .gltf, read back frame by frame; every invalid
//! `MorphAnimation` is refused with its typed error; hostile animated files
//! give typed errors, never a panic.

#![cfg(feature = "io")]

mod morph_grid;

use armature::io::{self, MorphAnimation, Node, Scene};
use armature::limits::Limits;
use armature::mesh::{Mesh, StripForm, Topology};
use armature::{AnimationError, MeshError};
use base64::Engine as _;
use glam::{Mat4, Quat, Vec3};
use morph_grid::{animated, grid, relative_error, FPS};
use serde_json::{json, Value};

const FRAMES: usize = 30;

/// Relative round-off allowed on a frame read back: the deltas are rounded
/// to f32 once when written and added to the base once when read.
const TOLERANCE: f32 = 1e-6;

fn rippling_scene() -> (Scene, MorphAnimation) {
    let (base, anim) = animated("ripple", FRAMES, 0.0, true);
    (Scene::new().with_node(Node::new("cloth", base).with_morph_animation(anim.clone())), anim)
}

/// Every frame of `read` within round-off of `written` (the same times and
/// name); answers the worst relative error.
fn assert_frames_match(read: &MorphAnimation, written: &MorphAnimation, what: &str) -> f32 {
    assert_eq!(read.name, written.name, "{what}");
    assert_eq!(read.times, written.times, "{what}: times are stored as f32 and read back exactly");
    assert_eq!(read.positions.len(), written.positions.len(), "{what}");
    assert_eq!(read.normals.len(), written.normals.len(), "{what}");
    let mut worst = 0.0f32;
    for (k, (a, b)) in read.positions.iter().zip(&written.positions).enumerate() {
        let e = relative_error(a, b);
        assert!(e <= TOLERANCE, "{what}: positions of frame {k}: relative error {e:e}");
        worst = worst.max(e);
    }
    for (k, (a, b)) in read.normals.iter().zip(&written.normals).enumerate() {
        let e = relative_error(a, b);
        assert!(e <= TOLERANCE, "{what}: normals of frame {k}: relative error {e:e}");
        worst = worst.max(e);
    }
    worst
}

fn glb(scene: &Scene) -> Vec<u8> {
    let mut out = Vec::new();
    io::write_glb(scene, &mut out).unwrap();
    out
}

fn embedded(scene: &Scene) -> Value {
    let mut out = Vec::new();
    io::write_gltf_embedded(scene, &mut out).unwrap();
    serde_json::from_slice(&out).unwrap()
}

#[test]
fn thirty_frames_round_trip_in_every_gltf_form() {
    let (scene, anim) = rippling_scene();
    let dir = tempfile::tempdir().unwrap();
    type Read = Vec<(Mesh, Option<MorphAnimation>)>;
    let mut forms: Vec<(&str, Read)> = Vec::new();
    forms.push(("glb", io::read_gltf_animated(&glb(&scene), None).unwrap()));
    let gltf = dir.path().join("ripple.gltf");
    io::save(&gltf, &scene).unwrap();
    assert!(dir.path().join("ripple.bin").is_file());
    forms.push((".gltf + .bin", io::load_animated(&gltf).unwrap()));
    let mut emb = Vec::new();
    io::write_gltf_embedded(&scene, &mut emb).unwrap();
    forms.push(("embedded", io::read_gltf_animated(&emb, None).unwrap()));
    let glb_path = dir.path().join("ripple.glb");
    io::save(&glb_path, &scene).unwrap();
    forms.push(("saved .glb", io::load_animated(&glb_path).unwrap()));
    for (what, back) in forms {
        assert_eq!(back.len(), 1, "{what}");
        let (mesh, read) = &back[0];
        assert_eq!(mesh, &scene.nodes[0].mesh, "{what}: the mesh is the base, exactly");
        let read = read.as_ref().unwrap_or_else(|| panic!("{what}: no animation read"));
        let worst = assert_frames_match(read, &anim, what);
        println!("{what}: worst relative error of a frame read back {worst:e}");
        // The frames follow the closed form they were made from.
        for (k, frame) in read.positions.iter().enumerate() {
            let want = grid(k as f32 / FPS).positions;
            let e = relative_error(frame, &want);
            assert!(e <= TOLERANCE, "{what}: frame {k} against the closed form: {e:e}");
        }
    }
    // read_gltf and load still answer the base meshes.
    assert_eq!(io::read_gltf(&glb(&scene), None).unwrap(), vec![scene.nodes[0].mesh.clone()]);
    assert_eq!(io::load(&gltf).unwrap(), vec![scene.nodes[0].mesh.clone()]);
}

#[test]
fn the_document_holds_deltas_one_hot_linear_weights_and_target_names() {
    let (scene, anim) = rippling_scene();
    let doc = embedded(&scene);
    let targets = doc["meshes"][0]["primitives"][0]["targets"].as_array().unwrap();
    assert_eq!(targets.len(), FRAMES - 1);
    assert_eq!(doc["meshes"][0]["weights"], json!(vec![0.0; FRAMES - 1]));
    let names: Vec<String> = (1..FRAMES).map(|k| format!("frame {k}")).collect();
    assert_eq!(doc["meshes"][0]["extras"]["targetNames"], json!(names));
    for t in targets {
        let a = &doc["accessors"][t["POSITION"].as_u64().unwrap() as usize];
        assert!(a["min"].is_array() && a["max"].is_array(), "POSITION deltas need min/max: {a}");
        assert!(t["NORMAL"].is_u64(), "{t}");
    }
    let animations = doc["animations"].as_array().unwrap();
    assert_eq!(animations.len(), 1);
    let a = &animations[0];
    assert_eq!(a["name"], "ripple");
    assert_eq!(a["channels"][0]["target"], json!({ "node": 0, "path": "weights" }));
    let sampler = &a["samplers"][0];
    assert_eq!(sampler["interpolation"], "LINEAR");
    let input = &doc["accessors"][sampler["input"].as_u64().unwrap() as usize];
    assert_eq!(input["count"], FRAMES);
    assert_eq!(input["min"], json!([anim.times[0]]));
    assert_eq!(input["max"], json!([anim.times[FRAMES - 1]]));
    // The weights themselves: one-hot for target k at keyframe k.
    let uri = doc["buffers"][0]["uri"].as_str().unwrap();
    let bin = base64::engine::general_purpose::STANDARD
        .decode(uri.split_once(";base64,").unwrap().1)
        .unwrap();
    let output = &doc["accessors"][sampler["output"].as_u64().unwrap() as usize];
    assert_eq!(output["count"], FRAMES * (FRAMES - 1));
    let view = &doc["bufferViews"][output["bufferView"].as_u64().unwrap() as usize];
    assert!(view.get("target").is_none(), "animation data has no buffer view target: {view}");
    let start = view["byteOffset"].as_u64().unwrap() as usize;
    let weights: Vec<f32> = bin[start..start + 4 * FRAMES * (FRAMES - 1)]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    for (k, row) in weights.chunks_exact(FRAMES - 1).enumerate() {
        for (i, &w) in row.iter().enumerate() {
            assert_eq!(
                w,
                if i + 1 == k { 1.0 } else { 0.0 },
                "weight of target {i} at keyframe {k}"
            );
        }
    }
}

#[test]
fn transformed_strips_without_normals_and_shared_clips() {
    // A strip mesh (written as a list), no normals, a rotated and scaled node,
    // and a second node in the same clip whose times start later.
    let (base, anim) = animated("wave", 12, 0.0, false);
    let strips = Mesh {
        indices: vec![0, 1, 9, 10, 11, u32::MAX, 2, 3, 11],
        topology: Topology::TriangleStrip(StripForm::Restart),
        ..base.clone()
    };
    strips.validate().unwrap();
    let t = Mat4::from_scale_rotation_translation(
        Vec3::new(2.0, 1.0, 0.5),
        Quat::from_rotation_z(0.7),
        Vec3::new(1.0, -2.0, 3.0),
    );
    let (base2, anim2) = animated("wave", 5, 0.5, true);
    let scene = Scene::new()
        .with_node(Node::new("strips", strips).with_transform(t).with_morph_animation(anim.clone()))
        .with_node(Node::new("late", base2).with_morph_animation(anim2.clone()));
    let doc = embedded(&scene);
    assert_eq!(doc["animations"].as_array().unwrap().len(), 1, "one clip per animation name");
    assert_eq!(doc["animations"][0]["channels"].as_array().unwrap().len(), 2);
    let back = io::read_gltf_animated(&glb(&scene), None).unwrap();
    assert_eq!(back.len(), 2);
    let read = back[0].1.as_ref().unwrap();
    let mut world = anim.clone();
    for f in &mut world.positions {
        f.iter_mut().for_each(|p| *p = t.transform_point3(*p));
    }
    assert_frames_match(read, &world, "transformed strips");
    let e = relative_error(&back[0].0.positions, &world.positions[0]);
    assert!(e <= TOLERANCE, "the mesh is frame 0 in world space: {e:e}");
    assert_eq!(back[0].0.positions, read.positions[0], "the mesh is the frame 0 read");
    assert_frames_match(back[1].1.as_ref().unwrap(), &anim2, "second node");
}

#[test]
fn one_frame_is_the_still_mesh_and_obj_stl_write_frame_zero() {
    let (base, anim) = animated("still", 1, 0.0, true);
    let scene = Scene::new().with_node(Node::new("still", base.clone()).with_morph_animation(anim));
    let doc = embedded(&scene);
    assert!(doc.get("animations").is_none(), "{}", doc["animations"]);
    assert!(doc["meshes"][0]["primitives"][0].get("targets").is_none());
    assert_eq!(io::read_gltf_animated(&glb(&scene), None).unwrap(), vec![(base.clone(), None)]);

    let (scene, _) = rippling_scene();
    let still = Scene::single("cloth", scene.nodes[0].mesh.clone());
    let (mut a, mut b) = (Vec::new(), Vec::new());
    io::write_obj(&scene, &mut a).unwrap();
    io::write_obj(&still, &mut b).unwrap();
    assert_eq!(a, b, "OBJ writes the mesh (frame 0)");
    let (mut a, mut b) = (Vec::new(), Vec::new());
    io::write_stl_binary(&scene, &mut a).unwrap();
    io::write_stl_binary(&still, &mut b).unwrap();
    assert_eq!(a, b, "STL writes the mesh (frame 0)");
    let dir = tempfile::tempdir().unwrap();
    for ext in ["obj", "stl"] {
        let path = dir.path().join(format!("cloth.{ext}"));
        io::save(&path, &scene).unwrap();
        let back = io::load_animated(&path).unwrap();
        assert!(back.iter().all(|(_, a)| a.is_none()), "{ext}");
        assert_eq!(back[0].0.positions.len(), scene.nodes[0].mesh.positions.len(), "{ext}");
    }
}

/// The error of writing `anim` on the grid `mesh`, checked to be the same
/// from `validate` and from the writer (wrapped in the node).
fn refused(mesh: &Mesh, anim: &MorphAnimation) -> MeshError {
    let direct = anim.validate(mesh).unwrap_err();
    let scene =
        Scene::new().with_node(Node::new("n", mesh.clone()).with_morph_animation(anim.clone()));
    let mut out = Vec::new();
    match io::write_glb(&scene, &mut out).unwrap_err() {
        MeshError::InvalidNode { index: 0, name, source } => {
            assert_eq!(name, "n");
            assert_eq!(format!("{source:?}"), format!("{direct:?}"));
        }
        other => panic!("expected InvalidNode, got {other:?}"),
    }
    assert!(out.is_empty(), "nothing is written");
    direct
}

#[test]
fn every_invalid_morph_animation_is_refused_naming_the_value() {
    let (mesh, good) = animated("a", 4, 0.0, true);
    good.validate(&mesh).unwrap();
    let n = mesh.positions.len();
    let a = || "a".to_owned();
    let with = |f: &dyn Fn(&mut MorphAnimation)| {
        let mut x = good.clone();
        f(&mut x);
        x
    };
    let anim = |e: AnimationError| MeshError::Animation(e);
    let cases: Vec<(&str, MorphAnimation, MeshError, &str)> = vec![
        (
            "no frames",
            MorphAnimation::new("a"),
            anim(AnimationError::NoFrames { animation: a() }),
            "at least one keyframe",
        ),
        (
            "NaN time",
            with(&|x| x.times[2] = f32::NAN),
            anim(AnimationError::TimeNotFinite { animation: a(), index: 2, value: f32::NAN }),
            "times[2] = NaN is not finite",
        ),
        (
            "infinite time",
            with(&|x| x.times[3] = f32::INFINITY),
            anim(AnimationError::TimeNotFinite { animation: a(), index: 3, value: f32::INFINITY }),
            "times[3] = inf",
        ),
        (
            "repeated time",
            with(&|x| x.times[2] = x.times[1]),
            anim(AnimationError::TimesNotIncreasing {
                animation: a(),
                index: 2,
                value: good.times[1],
                prev: good.times[1],
            }),
            "strictly increasing: times[2]",
        ),
        (
            "decreasing time",
            with(&|x| x.times[1] = -1.0),
            anim(AnimationError::TimesNotIncreasing {
                animation: a(),
                index: 1,
                value: -1.0,
                prev: 0.0,
            }),
            "times[1] = -1 <= times[0] = 0",
        ),
        (
            "a frame missing",
            with(&|x| {
                x.positions.pop();
            }),
            anim(AnimationError::FrameCount {
                animation: a(),
                attribute: "positions",
                expected: 4,
                got: 3,
            }),
            "positions has 3 frames but times has 4 keyframes",
        ),
        (
            "a normal frame missing",
            with(&|x| {
                x.normals.pop();
            }),
            anim(AnimationError::FrameCount {
                animation: a(),
                attribute: "normals",
                expected: 4,
                got: 3,
            }),
            "normals has 3 frames",
        ),
        (
            "a frame too short",
            with(&|x| {
                x.positions[2].pop();
            }),
            anim(AnimationError::FrameLength {
                animation: a(),
                attribute: "positions",
                frame: 2,
                expected: n,
                got: n - 1,
            }),
            "positions[2] has 62 vertices but the mesh has 63",
        ),
        (
            "a normal frame too long",
            with(&|x| x.normals[3].push(Vec3::Z)),
            anim(AnimationError::FrameLength {
                animation: a(),
                attribute: "normals",
                frame: 3,
                expected: n,
                got: n + 1,
            }),
            "normals[3] has 64 vertices",
        ),
        (
            "a NaN position",
            with(&|x| x.positions[1][5].y = f32::NAN),
            anim(AnimationError::NotFinite {
                animation: a(),
                attribute: "positions",
                frame: 1,
                vertex: 5,
                value: [good.positions[1][5].x, f32::NAN, good.positions[1][5].z],
            }),
            "positions[1][5] is not finite",
        ),
        (
            "an infinite normal",
            with(&|x| x.normals[2][7] = Vec3::INFINITY),
            anim(AnimationError::NotFinite {
                animation: a(),
                attribute: "normals",
                frame: 2,
                vertex: 7,
                value: [f32::INFINITY; 3],
            }),
            "normals[2][7] is not finite: [inf, inf, inf]",
        ),
        (
            "frame 0 is not the mesh",
            with(&|x| x.positions[0][4].z += 0.5),
            anim(AnimationError::FirstFrameNotMesh {
                animation: a(),
                attribute: "positions",
                vertex: 4,
                frame: (good.positions[0][4] + Vec3::new(0.0, 0.0, 0.5)).to_array(),
                mesh: mesh.positions[4].to_array(),
            }),
            "frame 0 must be the node's mesh, but positions[0][4]",
        ),
        (
            "frame 0 normals are not the mesh's",
            with(&|x| x.normals[0][6] = Vec3::X),
            anim(AnimationError::FirstFrameNotMesh {
                animation: a(),
                attribute: "normals",
                vertex: 6,
                frame: [1.0, 0.0, 0.0],
                mesh: mesh.normals[6].to_array(),
            }),
            "normals[0][6]",
        ),
    ];
    for (what, bad, want, text) in &cases {
        let e = refused(&mesh, bad);
        // Debug, not ==, so that the NaN cases compare too.
        assert_eq!(format!("{e:?}"), format!("{want:?}"), "{what}");
        assert!(e.to_string().contains(text), "{what}: {e}");
        assert!(e.to_string().starts_with("\"a\": "), "{what}: names the animation: {e}");
    }
    // Normals on a mesh without normals.
    let mut bare = mesh.clone();
    bare.normals.clear();
    let e = refused(&bare, &good);
    assert_eq!(
        e,
        anim(AnimationError::NormalsWithoutMeshNormals { animation: a(), frames: 4 }),
        "{e}"
    );
    // The limits: frames, and frames × vertices plus frames² weights in bytes.
    let e = Limits { max_morph_frames: 3, ..Limits::DEFAULT }.scope(|| refused(&mesh, &good));
    match &e {
        MeshError::Limit(l) => assert_eq!((l.limit, l.value, l.max), ("max_morph_frames", 4, 3)),
        other => panic!("expected the frame limit, got {other:?}"),
    }
    // 4 frames × 63 vertices × 12 bytes × 2 attributes + 4·3 weights + 4 times, 4 bytes each.
    let bytes = 4 * 63 * 24 + 48 + 16;
    assert!(Limits { max_decoded_bytes: bytes, ..Limits::DEFAULT }
        .scope(|| good.validate(&mesh))
        .is_ok());
    let e =
        Limits { max_decoded_bytes: bytes - 1, ..Limits::DEFAULT }.scope(|| refused(&mesh, &good));
    match &e {
        MeshError::Limit(l) => {
            assert_eq!((l.limit, l.value, l.max), ("max_decoded_bytes", bytes, bytes - 1));
        }
        other => panic!("expected the decoded-bytes limit, got {other:?}"),
    }
}

// ---------------------------------------------------------------- hostile files

/// An embedded .gltf of a 4-frame ripple, as JSON and its decoded buffer.
fn hostile_base() -> (Value, Vec<u8>) {
    let (base, anim) = animated("r", 4, 0.0, true);
    let doc = embedded(&Scene::new().with_node(Node::new("n", base).with_morph_animation(anim)));
    let uri = doc["buffers"][0]["uri"].as_str().unwrap();
    let bin = base64::engine::general_purpose::STANDARD
        .decode(uri.split_once(";base64,").unwrap().1)
        .unwrap();
    (doc, bin)
}

fn with_buffer(mut doc: Value, bin: &[u8]) -> Vec<u8> {
    let data = base64::engine::general_purpose::STANDARD.encode(bin);
    doc["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{data}"));
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    serde_json::to_vec(&doc).unwrap()
}

/// The byte offset of accessor `a`'s data in the buffer.
fn data_offset(doc: &Value, a: usize) -> usize {
    let acc = &doc["accessors"][a];
    let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    (view["byteOffset"].as_u64().unwrap_or(0) + acc["byteOffset"].as_u64().unwrap_or(0)) as usize
}

fn sampler_accessors(doc: &Value) -> (usize, usize) {
    let s = &doc["animations"][0]["samplers"][0];
    (s["input"].as_u64().unwrap() as usize, s["output"].as_u64().unwrap() as usize)
}

fn read_error(bytes: &[u8]) -> MeshError {
    let e = io::read_gltf_animated(bytes, None).expect_err("a hostile file must be refused");
    // The still meshes are read regardless: read_gltf does not look at animations.
    assert_eq!(io::read_gltf(bytes, None).map(|m| m.len()), Ok(1), "{e}");
    e
}

#[test]
fn hostile_animated_files_give_typed_errors() {
    let (doc, bin) = hostile_base();
    let (input, output) = sampler_accessors(&doc);
    io::read_gltf_animated(&with_buffer(doc.clone(), &bin), None).unwrap();

    // The weights output one short.
    let mut d = doc.clone();
    d["accessors"][output]["count"] = json!(11);
    let e = read_error(&with_buffer(d, &bin));
    assert!(
        matches!(&e, MeshError::Parse { what, .. } if what.contains("holds 11 weights, but 4 keyframes of 3 morph targets need 12")),
        "{e}"
    );

    // Times decreasing (and repeated).
    for (k, t, text) in
        [(2, 0.01f32, "times[2] = 0.01 <= times[1] = 0.041"), (3, 2.0 / FPS, "times[3] = 0.083")]
    {
        let mut b = bin.clone();
        let at = data_offset(&doc, input) + 4 * k;
        b[at..at + 4].copy_from_slice(&t.to_le_bytes());
        let mut d = doc.clone();
        d["accessors"][input]["max"] =
            json!([f32::from_le_bytes(b[at..at + 4].try_into().unwrap())]);
        let e = read_error(&with_buffer(d, &b));
        assert!(
            matches!(&e, MeshError::Parse { what, .. } if what.contains("strictly increasing") && what.contains(text)),
            "{e}"
        );
    }

    // A target removed: the weights no longer fit the target count.
    let mut d = doc.clone();
    d["meshes"][0]["primitives"][0]["targets"].as_array_mut().unwrap().pop();
    d["meshes"][0]["weights"].as_array_mut().unwrap().pop();
    let e = read_error(&with_buffer(d, &bin));
    assert!(
        matches!(&e, MeshError::Parse { what, .. } if what.contains("of 2 morph targets need 8")),
        "{e}"
    );

    // A target whose POSITION accessor has fewer elements than the base.
    let mut d = doc.clone();
    let t0 = d["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].as_u64().unwrap() as usize;
    d["accessors"][t0]["count"] = json!(62);
    let e = read_error(&with_buffer(d, &bin));
    assert!(
        matches!(&e, MeshError::Parse { what, .. } if what.contains("morph target 0 POSITION") && what.contains("62 elements, the base has 63")),
        "{e}"
    );

    // A large displacement and weight whose product is beyond f32.
    let mut b = bin.clone();
    let at = data_offset(&doc, output) + 4 * 3; // keyframe 1, target 0
    b[at..at + 4].copy_from_slice(&1e10f32.to_le_bytes());
    let at = data_offset(&doc, t0); // target 0, vertex 0, x
    b[at..at + 4].copy_from_slice(&1e30f32.to_le_bytes());
    let e = read_error(&with_buffer(doc.clone(), &b));
    assert!(
        matches!(&e, MeshError::Parse { what, .. } if what.contains("keyframe 1") && what.contains("not finite")),
        "{e}"
    );

    // STEP and CUBICSPLINE are not a MorphAnimation's linear blend.
    let mut d = doc.clone();
    d["animations"][0]["samplers"][0]["interpolation"] = json!("STEP");
    let e = read_error(&with_buffer(d, &bin));
    assert!(
        matches!(&e, MeshError::Unsupported { what, .. } if what.contains("Step interpolation")),
        "{e}"
    );

    // A weights channel on a mesh without morph targets.
    let mut d = doc.clone();
    d["meshes"][0]["primitives"][0].as_object_mut().unwrap().remove("targets");
    d["meshes"][0].as_object_mut().unwrap().remove("weights");
    let e = read_error(&with_buffer(d, &bin));
    assert!(
        matches!(&e, MeshError::Parse { what, .. } if what.contains("has no morph targets")),
        "{e}"
    );

    // The limits: keyframes, and the decoded bytes counted before decoding.
    let bytes = with_buffer(doc.clone(), &bin);
    let e = Limits { max_morph_frames: 3, ..Limits::DEFAULT }
        .scope(|| io::read_gltf_animated(&bytes, None))
        .unwrap_err();
    assert!(
        matches!(&e, MeshError::Limit(l) if l.limit == "max_morph_frames" && l.value == 4),
        "{e}"
    );
    let still =
        Limits { max_decoded_bytes: 8000, ..Limits::DEFAULT }.scope(|| io::read_gltf(&bytes, None));
    assert!(still.is_ok(), "the still mesh fits: {still:?}");
    let e = Limits { max_decoded_bytes: 8000, ..Limits::DEFAULT }
        .scope(|| io::read_gltf_animated(&bytes, None))
        .unwrap_err();
    assert!(matches!(&e, MeshError::Limit(l) if l.limit == "max_decoded_bytes"), "{e}");

    // A huge keyframe count without data: refused by the limit, not allocated.
    let mut d = doc.clone();
    d["accessors"][input]["count"] = json!(1u64 << 40);
    d["accessors"][output]["count"] = json!(3u64 << 40);
    let e = io::read_gltf_animated(&with_buffer(d, &bin), None).unwrap_err();
    assert!(matches!(&e, MeshError::Limit(l) if l.limit == "max_decoded_bytes"), "{e}");
}
