//! Skins and skeletal clips through `armature::io`: a six-joint skeleton
//! with a non-trivial rest pose, a mesh bound to it (some vertices with
//! more than four influences), custom inverse bind matrices and clips with
//! `STEP`, `LINEAR` and `CUBICSPLINE` tracks go to .glb and .gltf and come
//! back; hand-made files with joints listed children first import with the
//! right hierarchy; bad weights, joint indices and rotation keys give typed
//! errors.

#![cfg(feature = "io")]

mod skin_rig;

use armature::anim::{Clip, Joint, JointTracks, Skeleton, SkinWeights, Track, Wrap};
use armature::io::{self, MorphAnimation, Node, Scene, SkinBinding};
use armature::limits::Limits;
use armature::mesh::Mesh;
use armature::{MeshError, RigError};
use base64::Engine as _;
use glam::{Mat4, Quat, Vec3};
use serde_json::{json, Value};
use skin_rig::{mesh_and_weights, rig, skeleton};

const TOLERANCE: f32 = 1e-6;

fn assert_vec_close(a: &[f32], b: &[f32], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    let e = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(e <= TOLERANCE, "{what}: {a:?} vs {b:?} (differ by {e:e})");
}

fn assert_same_skin(got: &SkinBinding, want: &SkinBinding) {
    let (gs, ws) = (&got.skeleton, &want.skeleton);
    assert_eq!(gs.names(), ws.names());
    assert_eq!(gs.parents(), ws.parents());
    for (j, (a, b)) in gs.rest().iter().zip(ws.rest()).enumerate() {
        let what = format!("rest of joint {j}");
        assert_vec_close(&a.translation.to_array(), &b.translation.to_array(), &what);
        assert_vec_close(&a.rotation.to_array(), &b.rotation.to_array(), &what);
        assert_vec_close(&a.scale.to_array(), &b.scale.to_array(), &what);
    }
    assert_eq!(got.weights.len(), want.weights.len());
    for v in 0..want.weights.len() {
        let (gj, gw) = got.weights.top4(v);
        let (wj, ww) = want.weights.top4(v);
        let n = want.weights.influences(v).len().min(4);
        assert_eq!(gj[..n], wj[..n], "joints of vertex {v}");
        assert_vec_close(&gw, &ww, &format!("weights of vertex {v}"));
        assert!(got.weights.influences(v).len() <= 4);
    }
    assert_eq!(got.inverse_bind.len(), want.inverse_bind.len());
    for (a, b) in got.inverse_bind.iter().zip(&want.inverse_bind) {
        assert_vec_close(&a.to_cols_array(), &b.to_cols_array(), "inverse bind matrix");
    }
    assert_eq!(got.clips.len(), want.clips.len());
    for (gc, wc) in got.clips.iter().zip(&want.clips) {
        assert_eq!(gc.name, wc.name);
        assert_eq!(gc.duration(), wc.duration());
        assert_eq!(gc.tracks().len(), wc.tracks().len(), "clip {}", wc.name);
        for (a, b) in gc.tracks().iter().zip(wc.tracks()) {
            assert_eq!(a.joint, b.joint);
            let what = format!("clip {} joint {}", wc.name, b.joint);
            match (&a.translation, &b.translation) {
                (Some(x), Some(y)) => same_track(x, y, &what, |v| v.to_array().to_vec()),
                (None, None) => {}
                _ => panic!("{what}: translation track"),
            }
            match (&a.rotation, &b.rotation) {
                (Some(x), Some(y)) => same_track(x, y, &what, |v| v.to_array().to_vec()),
                (None, None) => {}
                _ => panic!("{what}: rotation track"),
            }
            match (&a.scale, &b.scale) {
                (Some(x), Some(y)) => same_track(x, y, &what, |v| v.to_array().to_vec()),
                (None, None) => {}
                _ => panic!("{what}: scale track"),
            }
        }
    }
}

fn same_track<T: armature::anim::TrackValue>(
    a: &Track<T>,
    b: &Track<T>,
    what: &str,
    flat: impl Fn(&T) -> Vec<f32>,
) {
    assert_eq!(a.times(), b.times(), "{what}: times are exact");
    assert_eq!(a.interpolation(), b.interpolation(), "{what}");
    assert_eq!(a.values().len(), b.values().len(), "{what}");
    for (x, y) in a.values().iter().zip(b.values()) {
        assert_vec_close(&flat(x), &flat(y), what);
    }
}

#[test]
fn skins_and_clips_round_trip_through_glb_and_gltf() {
    let (mesh, skin) = rig();
    let scene =
        Scene::new().with_node(Node::new("body", mesh.clone()).with_skin(skin.clone())).with_node(
            Node::new("still", mesh.clone()).with_transform(Mat4::from_translation(Vec3::X)),
        );
    let dir = tempfile::tempdir().unwrap();
    for name in ["body.glb", "body.gltf"] {
        let path = dir.path().join(name);
        io::save(&path, &scene).unwrap();
        let back = io::load_skinned(&path).unwrap();
        assert_eq!(back.len(), 1, "{name}: one skinned mesh");
        assert_eq!(back[0].name, "body");
        assert_eq!(back[0].mesh.positions, mesh.positions, "{name}");
        assert_eq!(back[0].mesh.indices, mesh.indices, "{name}");
        assert_same_skin(&back[0].skin, &skin);
        // The plain reader sees both meshes, the skinned one in its bind shape.
        let plain = io::load(&path).unwrap();
        assert_eq!(plain.len(), 2, "{name}");
        assert_eq!(plain[0].positions, mesh.positions, "{name}");
        // Sampled poses agree after the round trip.
        let (s, c) = (&back[0].skin.skeleton, &back[0].skin.clips[0]);
        for t in [0.0, 0.33, 1.1, 1.77, 2.5] {
            let got = s.model_matrices(&c.sample(s, t, Wrap::Clamp));
            let want =
                skin.skeleton.model_matrices(&skin.clips[0].sample(&skin.skeleton, t, Wrap::Clamp));
            for (a, b) in got.iter().zip(&want) {
                assert!(a.abs_diff_eq(*b, 1e-5), "{name} at {t}: {a} vs {b}");
            }
        }
    }
    // The rest-pose binding round-trips too, to the same value.
    let s = skeleton();
    let (mesh, weights) = mesh_and_weights(&s);
    let rest = SkinBinding::new(s, weights).unwrap();
    let mut glb = Vec::new();
    io::write_glb(
        &Scene::new().with_node(Node::new("rest", mesh).with_skin(rest.clone())),
        &mut glb,
    )
    .unwrap();
    let back = io::read_gltf_skinned(&glb, None).unwrap();
    assert_same_skin(&back[0].skin, &rest);
}

#[test]
fn written_files_hold_the_gltf_skin_layout() {
    let (mesh, skin) = rig();
    let mut bytes = Vec::new();
    io::write_gltf_embedded(
        &Scene::new().with_node(Node::new("body", mesh).with_skin(skin)),
        &mut bytes,
    )
    .unwrap();
    let v: Value = serde_json::from_slice(&bytes).unwrap();
    let nodes = v["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), 7, "six joints and the mesh node");
    let joints: Vec<u64> =
        v["skins"][0]["joints"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
    assert_eq!(joints, [0, 1, 2, 3, 4, 5]);
    assert_eq!(v["skins"][0]["skeleton"], 0);
    assert_eq!(v["scenes"][0]["nodes"], json!([0, 6]), "the skeleton root and the mesh node");
    assert_eq!(nodes[1]["children"], json!([2, 3]));
    let mesh_node = &nodes[6];
    assert_eq!(mesh_node["skin"], 0);
    assert!(mesh_node.get("translation").is_none() && mesh_node.get("matrix").is_none());
    let attrs = &v["meshes"][0]["primitives"][0]["attributes"];
    let joints_acc = &v["accessors"][attrs["JOINTS_0"].as_u64().unwrap() as usize];
    assert_eq!(joints_acc["componentType"], 5121, "UNSIGNED_BYTE for < 256 joints");
    assert_eq!(joints_acc["type"], "VEC4");
    let ibm = &v["accessors"][v["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize];
    assert_eq!(ibm["type"], "MAT4");
    let anims = v["animations"].as_array().unwrap();
    assert_eq!(anims.len(), 2);
    assert_eq!(anims[0]["name"], "wave");
    let interp: Vec<&str> = anims[0]["samplers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["interpolation"].as_str().unwrap())
        .collect();
    assert_eq!(
        interp,
        ["LINEAR", "CUBICSPLINE", "STEP", "LINEAR", "CUBICSPLINE", "STEP", "LINEAR"]
    );
    for s in anims[0]["samplers"].as_array().unwrap() {
        let input = &v["accessors"][s["input"].as_u64().unwrap() as usize];
        assert!(input.get("min").is_some() && input.get("max").is_some());
    }
}

#[test]
fn many_joints_use_unsigned_short_indices() {
    let joints: Vec<Joint> = (0..300usize)
        .map(|k| Joint::new(format!("j{k}"), k.checked_sub(1), Vec3::new(0.0, 0.01, 0.0)))
        .collect();
    let s = Skeleton::new(joints).unwrap();
    let mesh = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        indices: vec![0, 1, 2],
        ..Mesh::default()
    };
    let weights =
        SkinWeights::new(&[vec![(299, 1.0)], vec![(0, 0.5), (280, 0.5)], vec![(7, 1.0)]], 300)
            .unwrap();
    let skin = SkinBinding::new(s, weights).unwrap();
    let mut glb = Vec::new();
    io::write_glb(
        &Scene::new().with_node(Node::new("long", mesh).with_skin(skin.clone())),
        &mut glb,
    )
    .unwrap();
    let back = io::read_gltf_skinned(&glb, None).unwrap();
    assert_same_skin(&back[0].skin, &skin);
}

/// A hand-made .gltf: joint nodes "hand" (0) ⊂ "arm" (1) ⊂ "root" (2),
/// listed children first in the skin, no inverse bind matrices, a triangle
/// whose vertices follow hand, arm and root, and a rotation channel on the
/// hand.
fn crafted(joints: [[u8; 4]; 3], weights: [[f32; 4]; 3], keys: [[f32; 4]; 2]) -> Vec<u8> {
    let mut bin = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        p.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    joints.iter().for_each(|j| bin.extend(j));
    weights.iter().flatten().for_each(|x| bin.extend(x.to_le_bytes()));
    [0.0f32, 1.0].iter().for_each(|x| bin.extend(x.to_le_bytes()));
    keys.iter().flatten().for_each(|x| bin.extend(x.to_le_bytes()));
    assert_eq!(bin.len(), 136);
    let view = |offset: usize, length: usize| json!({"buffer": 0, "byteOffset": offset, "byteLength": length});
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [2, 3]}],
        "nodes": [
            {"name": "hand", "translation": [0.0, 0.5, 0.0]},
            {"name": "arm", "translation": [0.0, 1.0, 0.0], "children": [0]},
            {"name": "root", "rotation": [0.0, 0.0, 0.6, 0.8], "children": [1]},
            {"name": "skinned", "mesh": 0, "skin": 0, "translation": [9.0, 9.0, 9.0]}
        ],
        "skins": [{"joints": [0, 1, 2]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
        "animations": [{
            "name": "grab",
            "samplers": [{"input": 3, "output": 4, "interpolation": "LINEAR"}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}]
        }],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "VEC4"}
        ],
        "bufferViews": [view(0, 36), view(36, 12), view(48, 48), view(96, 8), view(104, 32)],
        "buffers": [{
            "byteLength": bin.len(),
            "uri": format!("data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(&bin))
        }]
    });
    serde_json::to_vec(&doc).unwrap()
}

const ONE: [f32; 4] = [1.0, 0.0, 0.0, 0.0];
const TURN: [[f32; 4]; 2] = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.6, 0.0, 0.8]];

#[test]
fn joints_listed_children_first_import_with_their_hierarchy() {
    let bytes = crafted(
        [[0, 0, 0, 0], [1, 0, 0, 0], [2, 1, 0, 0]],
        [ONE, ONE, [0.75, 0.25, 0.0, 0.0]],
        TURN,
    );
    let back = io::read_gltf_skinned(&bytes, None).unwrap();
    assert_eq!(back.len(), 1);
    let skin = &back[0].skin;
    let s = &skin.skeleton;
    assert_eq!(s.names(), ["root", "arm", "hand"]);
    assert_eq!(s.parents(), [None, Some(0), Some(1)]);
    assert_eq!(s.rest()[2].translation, Vec3::new(0.0, 0.5, 0.0));
    assert_eq!(s.rest()[0].rotation, Quat::from_xyzw(0.0, 0.0, 0.6, 0.8));
    // The weights follow the joints to their new places: file slot 0 (hand)
    // is joint 2, slot 2 (root) joint 0.
    assert_eq!(skin.weights.top4(0).0[0], 2);
    assert_eq!(skin.weights.top4(1).0[0], 1);
    let v2 = skin.weights.influences(2);
    assert_eq!((v2[0].joint, v2[0].weight, v2[1].joint, v2[1].weight), (0, 0.75, 1, 0.25));
    assert_eq!(skin.inverse_bind, vec![Mat4::IDENTITY; 3], "no inverseBindMatrices: identity");
    assert_eq!(back[0].mesh.positions[1], Vec3::X, "the skinned node's own transform is ignored");
    let clip = &skin.clips[0];
    assert_eq!(clip.name, "grab");
    assert_eq!(clip.tracks().len(), 1);
    assert_eq!(clip.tracks()[0].joint, 2, "the hand's channel is on joint 2");
    let hand = s.model_matrices(&clip.sample(s, 1.0, Wrap::Clamp))[2];
    let want = Mat4::from_quat(Quat::from_xyzw(0.0, 0.0, 0.6, 0.8))
        * Mat4::from_translation(Vec3::new(0.0, 1.5, 0.0))
        * Mat4::from_quat(Quat::from_xyzw(0.0, 0.6, 0.0, 0.8));
    assert!(hand.abs_diff_eq(want, 1e-6), "{hand} vs {want}");
}

#[test]
fn normalized_integer_weights_are_read() {
    let floats = crafted([[0; 4], [1, 0, 0, 0], [2, 1, 0, 0]], [[1.0; 4], ONE, ONE], TURN);
    let mut v: Value = serde_json::from_slice(&floats).unwrap();
    // Reinterpret the weights view as normalized bytes: 48 bytes are 12 VEC4s; take 3.
    v["accessors"][2] = json!({"bufferView": 2, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC4"});
    let back = io::read_gltf_skinned(&serde_json::to_vec(&v).unwrap(), None).unwrap();
    // f32 1.0 is the bytes 00 00 80 3F: normalized bytes [0, 0, 128/255, 63/255],
    // on joints 0 and 0 of vertex 0, which merge.
    assert_eq!(back[0].skin.weights.len(), 3);
    assert_eq!(back[0].skin.weights.influences(0).len(), 1);
}

#[test]
fn zero_weights_are_a_typed_error() {
    let bytes = crafted([[0; 4], [1, 0, 0, 0], [2, 0, 0, 0]], [ONE, [0.0; 4], ONE], TURN);
    match io::read_gltf_skinned(&bytes, None).unwrap_err() {
        MeshError::Rig(RigError::Weights { vertex: 1, .. }) => {}
        e => panic!("{e:?}"),
    }
}

#[test]
fn a_joint_index_past_the_skin_is_a_typed_error() {
    let bytes = crafted([[0; 4], [7, 0, 0, 0], [2, 0, 0, 0]], [ONE; 3], TURN);
    match io::read_gltf_skinned(&bytes, None).unwrap_err() {
        MeshError::Rig(RigError::JointIndex { index: 7, count: 3, field }) => {
            assert!(field.contains("JOINTS_0 of vertex 1"), "{field}");
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn non_unit_and_nan_rotation_keys_are_typed_errors_naming_the_key() {
    let bytes =
        crafted([[0; 4], [1, 0, 0, 0], [2, 0, 0, 0]], [ONE; 3], [TURN[0], [0.0, 0.9, 0.0, 0.8]]);
    let e = io::read_gltf_skinned(&bytes, None).unwrap_err();
    match &e {
        MeshError::Rig(RigError::NotUnit { field, .. }) => {
            assert!(field.contains("animation \"grab\" channel 0"), "{field}");
            assert!(field.contains("key 1"), "{field}");
            assert!(field.contains("\"hand\""), "{field}");
        }
        e => panic!("{e:?}"),
    }
    let bytes = crafted(
        [[0; 4], [1, 0, 0, 0], [2, 0, 0, 0]],
        [ONE; 3],
        [[f32::NAN, 0.0, 0.0, 1.0], TURN[1]],
    );
    match io::read_gltf_skinned(&bytes, None).unwrap_err() {
        MeshError::Rig(RigError::NotFinite { field, .. }) => {
            assert!(field.contains("key 0"), "{field}")
        }
        MeshError::Parse { what, .. } => assert!(what.contains("not finite"), "{what}"),
        e => panic!("{e:?}"),
    }
    // A slightly-off key (within 10⁻³) is normalised.
    let bytes =
        crafted([[0; 4], [1, 0, 0, 0], [2, 0, 0, 0]], [ONE; 3], [TURN[0], [0.0, 0.6003, 0.0, 0.8]]);
    let back = io::read_gltf_skinned(&bytes, None).unwrap();
    let r = back[0].skin.clips[0].tracks()[0].rotation.as_ref().unwrap().values()[1];
    assert!((r.length() - 1.0).abs() < 1e-6);
}

#[test]
fn limits_bound_what_a_skinned_file_can_ask() {
    let bytes = crafted([[0; 4], [1, 0, 0, 0], [2, 0, 0, 0]], [ONE; 3], TURN);
    let e = Limits { max_joints: 2, ..Limits::DEFAULT }
        .scope(|| io::read_gltf_skinned(&bytes, None))
        .unwrap_err();
    assert!(matches!(e, MeshError::Limit(ref l) if l.limit == "max_joints"), "{e:?}");
    let e = Limits { max_keys: 1, ..Limits::DEFAULT }
        .scope(|| io::read_gltf_skinned(&bytes, None))
        .unwrap_err();
    assert!(matches!(e, MeshError::Limit(ref l) if l.limit == "max_keys"), "{e:?}");
    let e = Limits { max_decoded_bytes: 100, ..Limits::DEFAULT }
        .scope(|| io::read_gltf_skinned(&bytes, None))
        .unwrap_err();
    assert!(matches!(e, MeshError::Limit(ref l) if l.limit == "max_decoded_bytes"), "{e:?}");
    // And what the writer stores.
    let (mesh, skin) = rig();
    let scene = Scene::new().with_node(Node::new("body", mesh).with_skin(skin));
    let e = Limits { max_decoded_bytes: 1000, ..Limits::DEFAULT }
        .scope(|| io::write_glb(&scene, Vec::new()))
        .unwrap_err();
    match e {
        MeshError::InvalidNode { source, .. } => {
            assert!(
                matches!(*source, MeshError::Limit(ref l) if l.limit == "max_decoded_bytes"),
                "{source:?}"
            )
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn invalid_skinned_nodes_are_refused_by_the_writer() {
    let (mesh, skin) = rig();
    let refused =
        |node: Node| match io::write_glb(&Scene::new().with_node(node), Vec::new()).unwrap_err() {
            MeshError::InvalidNode { index: 0, source, .. } => *source,
            e => panic!("{e:?}"),
        };
    let moved = Node::new("b", mesh.clone())
        .with_skin(skin.clone())
        .with_transform(Mat4::from_translation(Vec3::X));
    assert!(matches!(refused(moved), MeshError::Parameter(_)));
    let anim = MorphAnimation::new("m").with_frame(0.0, &mesh);
    let both = Node::new("b", mesh.clone()).with_skin(skin.clone()).with_morph_animation(anim);
    assert!(matches!(refused(both), MeshError::Unsupported { .. }));
    let mut fewer = mesh.clone();
    fewer.positions.push(Vec3::ZERO);
    assert!(matches!(
        refused(Node::new("b", fewer).with_skin(skin.clone())),
        MeshError::Rig(RigError::Count { .. })
    ));
    let mut singular = skin.clone();
    singular.inverse_bind[2] = Mat4::ZERO;
    assert!(matches!(
        refused(Node::new("b", mesh.clone()).with_skin(singular)),
        MeshError::Rig(RigError::NotFinite { .. })
    ));
    let other = Skeleton::new(vec![Joint::new("only", None, Vec3::ZERO)]).unwrap();
    let e = SkinBinding::new(other, skin.weights.clone()).unwrap_err();
    assert!(matches!(e, RigError::JointIndex { .. }), "{e:?}");
    let small = Skeleton::new(vec![Joint::new("only", None, Vec3::ZERO)]).unwrap();
    let mut tracks = JointTracks::new(0);
    tracks.rotation = Some(Track::constant(Quat::IDENTITY));
    let long =
        Clip::new("c", &skeleton(), vec![JointTracks { joint: 5, ..tracks.clone() }]).unwrap();
    let weights = SkinWeights::rigid(&[0, 0, 0], 1).unwrap();
    let e = SkinBinding::new(small, weights).unwrap().with_clip(long).unwrap_err();
    assert!(matches!(e, RigError::JointIndex { index: 5, .. }), "{e:?}");
}

#[test]
fn nodes_above_and_between_joints_are_checked() {
    let plain = crafted([[0; 4], [1, 0, 0, 0], [2, 0, 0, 0]], [ONE; 3], TURN);
    let patched = |edit: &dyn Fn(&mut Value)| {
        let mut v: Value = serde_json::from_slice(&plain).unwrap();
        edit(&mut v);
        io::read_gltf_skinned(&serde_json::to_vec(&v).unwrap(), None)
    };
    // An identity node above the skeleton root changes nothing.
    let back = patched(&|v| {
        v["nodes"].as_array_mut().unwrap().push(json!({"name": "Armature", "children": [2]}));
        v["scenes"][0]["nodes"] = json!([4, 3]);
    })
    .unwrap();
    assert_eq!(back[0].skin.skeleton.names(), ["root", "arm", "hand"]);
    // A moving one cannot be folded into the joints' transforms.
    let e = patched(&|v| {
        v["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!({"name": "Armature", "children": [2], "translation": [0.0, 1.0, 0.0]}));
        v["scenes"][0]["nodes"] = json!([4, 3]);
    })
    .unwrap_err();
    assert!(
        matches!(e, MeshError::Unsupported { ref what, .. } if what.contains("moved by its ancestor node 4")),
        "{e}"
    );
    // Nor a node between two joints.
    let e = patched(&|v| {
        v["nodes"].as_array_mut().unwrap().push(json!({"name": "between", "children": [0]}));
        v["nodes"][1]["children"] = json!([4]);
    })
    .unwrap_err();
    assert!(
        matches!(e, MeshError::Unsupported { ref what, .. } if what.contains("node 4, which is not a joint")),
        "{e}"
    );
}

#[test]
fn dangling_skin_references_are_errors_not_panics() {
    let plain = crafted([[0; 4], [1, 0, 0, 0], [2, 0, 0, 0]], [ONE; 3], TURN);
    type Edit = fn(&mut Value);
    let edits: [(&str, Edit); 11] = [
        ("joint node", |v| v["skins"][0]["joints"] = json!([0, 1, 9])),
        ("joint listed twice", |v| v["skins"][0]["joints"] = json!([0, 1, 1])),
        ("no joints", |v| v["skins"][0]["joints"] = json!([])),
        ("inverse bind accessor", |v| v["skins"][0]["inverseBindMatrices"] = json!(42)),
        ("inverse bind of the wrong type", |v| v["skins"][0]["inverseBindMatrices"] = json!(0)),
        ("channel node", |v| v["animations"][0]["channels"][0]["target"]["node"] = json!(99)),
        ("channel path", |v| v["animations"][0]["channels"][0]["target"]["path"] = json!("spin")),
        ("channel sampler", |v| v["animations"][0]["channels"][0]["sampler"] = json!(5)),
        ("interpolation", |v| v["animations"][0]["samplers"][0]["interpolation"] = json!("CUBIC")),
        ("node skin", |v| v["nodes"][3]["skin"] = json!(9)),
        ("JOINTS_0 accessor", |v| {
            v["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = json!(99)
        }),
    ];
    for (what, edit) in edits {
        let mut v: Value = serde_json::from_slice(&plain).unwrap();
        edit(&mut v);
        let bytes = serde_json::to_vec(&v).unwrap();
        let got = std::panic::catch_unwind(|| io::read_gltf_skinned(&bytes, None));
        match got {
            Ok(Err(e)) => println!("{what}: {e}"),
            Ok(Ok(_)) => panic!("{what}: accepted"),
            Err(_) => panic!("{what}: panicked"),
        }
    }
}
