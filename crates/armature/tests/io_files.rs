//! `armature::io`: round trips through every format, malformed files that
//! must be refused with a message naming the problem, and a property test
//! that no reader panics on random or mutated bytes.

#![cfg(feature = "io")]

use armature::io::{self, Material, Node, Scene};
use armature::mesh::{tessellate, Mesh, StripForm, TessellationOptions, Topology};
use armature::MeshError;
use glam::{DVec3, Mat4, Quat, Vec2, Vec3};
use proptest::prelude::*;
use serde_json::Value;

fn sphere(n: usize) -> Mesh {
    let s = armature::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let mut m = Mesh::new();
    tessellate(&s, &TessellationOptions::uniform(2 * n, n), &mut m).unwrap();
    m
}

fn torus(n: usize, topology: Topology) -> Mesh {
    let s = armature::surface::torus(DVec3::new(0.5, 0.0, 0.0), DVec3::Y, 2.0, 0.5).unwrap();
    let mut m = Mesh::new();
    tessellate(&s, &TessellationOptions::uniform(2 * n, n).with_topology(topology), &mut m)
        .unwrap();
    m
}

/// A sphere, a stripified torus on a transformed node, and a lone textured quad.
fn multi_scene() -> Scene {
    let quad = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Mesh::default()
    };
    Scene::single("sphere", sphere(8))
        .with_node(
            Node::new("torus", torus(8, Topology::TriangleStrip(StripForm::Restart)))
                .with_transform(Mat4::from_scale_rotation_translation(
                    Vec3::splat(0.5),
                    Quat::from_rotation_x(0.3),
                    Vec3::new(3.0, 0.0, -1.0),
                ))
                .with_material(Material {
                    name: "brass".into(),
                    base_color: [0.8, 0.6, 0.2, 1.0],
                    metallic: 1.0,
                    roughness: 0.3,
                    double_sided: false,
                }),
        )
        .with_node(Node::new("quad", quad).with_transform(Mat4::from_translation(Vec3::Y * 4.0)))
}

/// Triangles as corner tuples (position, uv, normal), for comparing meshes
/// whose vertex order differs.
/// One triangle corner: position, texture coordinate, normal.
type Corner = (Vec3, Option<Vec2>, Option<Vec3>);

fn corners(m: &Mesh) -> Vec<[Corner; 3]> {
    m.triangles()
        .into_iter()
        .map(|t| {
            t.map(|i| {
                let i = i as usize;
                (m.positions[i], m.uvs.get(i).copied(), m.normals.get(i).copied())
            })
        })
        .collect()
}

fn positions_only(m: &Mesh) -> Vec<[Vec3; 3]> {
    m.triangles().into_iter().map(|t| t.map(|i| m.positions[i as usize])).collect()
}

#[test]
fn glb_round_trip_is_exact() {
    let mesh = sphere(12);
    let mut glb = Vec::new();
    io::write_glb(&Scene::single("s", mesh.clone()), &mut glb).unwrap();
    assert_eq!(glb.len() % 4, 0);
    assert_eq!(&glb[..4], b"glTF");
    assert_eq!(u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize, glb.len());
    let back = io::read_gltf(&glb, None).unwrap();
    assert_eq!(back, vec![mesh]);
}

#[test]
fn gltf_multi_node_round_trip_applies_transforms() {
    let scene = multi_scene();
    let dir = tempfile::tempdir().unwrap();
    for file in ["multi.glb", "multi.gltf", "multi embedded.gltf"] {
        let path = dir.path().join(file);
        if file.contains("embedded") {
            let mut out = Vec::new();
            io::write_gltf_embedded(&scene, &mut out).unwrap();
            std::fs::write(&path, out).unwrap();
        } else {
            io::save(&path, &scene).unwrap();
        }
        let back = io::load(&path).unwrap();
        assert_eq!(back.len(), 3, "{file}");
        // Node 0 is untransformed: exact.
        assert_eq!(back[0], scene.nodes[0].mesh, "{file}");
        // Node 1: the strip came back as a list, transformed to world space.
        let want = scene.nodes[1].world_mesh();
        assert_eq!(back[1].indices, want.indices, "{file}");
        for (a, b) in back[1].positions.iter().zip(&want.positions) {
            assert!(a.abs_diff_eq(*b, 1e-5), "{file}: {a} vs {b}");
        }
        assert_eq!(back[2].uvs, scene.nodes[2].mesh.uvs, "{file}");
        assert_eq!(back[2].positions[2], Vec3::new(1.0, 5.0, 0.0), "{file}");
    }
}

#[test]
fn obj_round_trip_is_exact() {
    for mesh in [sphere(10), torus(6, Topology::TriangleList), multi_scene().nodes[2].mesh.clone()]
    {
        let mut obj = Vec::new();
        io::write_obj(&Scene::single("m", mesh.clone()), &mut obj).unwrap();
        let back = io::read_obj(&obj).unwrap();
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].positions.len(), mesh.positions.len());
        assert_eq!(back[0].uvs.is_empty(), mesh.uvs.is_empty());
        assert_eq!(back[0].normals.is_empty(), mesh.normals.is_empty());
        assert_eq!(corners(&back[0]), corners(&mesh));
    }
    // Several objects stay several meshes, in world space.
    let scene = multi_scene();
    let mut obj = Vec::new();
    io::write_obj(&scene, &mut obj).unwrap();
    let back = io::read_obj(&obj).unwrap();
    assert_eq!(back.len(), 3);
    for (b, node) in back.iter().zip(&scene.nodes) {
        assert_eq!(corners(b), corners(&node.world_mesh()));
    }
}

#[test]
fn stl_round_trips_are_exact() {
    let scene = multi_scene();
    let mut bin = Vec::new();
    io::write_stl_binary(&scene, &mut bin).unwrap();
    let tris: usize = scene.nodes.iter().map(|n| n.mesh.triangle_count()).sum();
    assert_eq!(bin.len(), 84 + 50 * tris);
    let back = io::read_stl(&bin).unwrap();
    assert_eq!(back.len(), 1);
    let want: Vec<_> = scene.nodes.iter().flat_map(|n| positions_only(&n.world_mesh())).collect();
    assert_eq!(positions_only(&back[0]), want);

    let mut ascii = Vec::new();
    io::write_stl_ascii(&scene, &mut ascii).unwrap();
    let back = io::read_stl(&ascii).unwrap();
    assert_eq!(back.len(), 3);
    for (b, node) in back.iter().zip(&scene.nodes) {
        assert_eq!(positions_only(b), positions_only(&node.world_mesh()));
    }
    // Welding gives the closed sphere back with its own vertex count.
    let s = sphere(8);
    let mut bin = Vec::new();
    io::write_stl_binary(&Scene::single("s", s.clone()), &mut bin).unwrap();
    assert_eq!(io::read_stl(&bin).unwrap()[0].positions.len(), s.positions.len());
}

#[test]
fn obj_reads_every_face_form() {
    let obj = b"# a quad and a triangle\n\
        v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
        vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
        vn 0 0 1\n\
        o a\nf 1/1/1 2/2/1 3/3/1 4/4/1\n\
        o b\nf -4//-1 -3//-1 -2//-1\n\
        o c\nf 1/1 2/2 3/3\n\
        o d\nf 1 2 3\n";
    let m = io::read_obj(obj).unwrap();
    assert_eq!(m.len(), 4);
    assert_eq!(m[0].indices, [0, 1, 2, 0, 2, 3]);
    assert_eq!((m[0].uvs.len(), m[0].normals.len()), (4, 4));
    assert_eq!((m[1].uvs.len(), m[1].normals.len()), (0, 3));
    assert_eq!((m[2].uvs.len(), m[2].normals.len()), (3, 0));
    assert_eq!((m[3].uvs.len(), m[3].normals.len()), (0, 0));
    assert_eq!(m[1].positions, m[3].positions);
}

fn parse_msg(r: Result<Vec<Mesh>, MeshError>) -> String {
    match r {
        Err(e) => e.to_string(),
        Ok(m) => panic!("expected an error, got {} meshes", m.len()),
    }
}

#[test]
fn malformed_obj_names_the_line() {
    let e = parse_msg(io::read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n"));
    assert_eq!(e, "OBJ: line 4: vertex index 0 (OBJ indices start at 1)");
    let e = parse_msg(io::read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n"));
    assert_eq!(e, "OBJ: line 5: vertex index 4 is out of range: 3 defined so far");
    let e = parse_msg(io::read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n"));
    assert!(e.contains("line 4: vertex index -4 is out of range"), "{e}");
    let e = parse_msg(io::read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/2 2/1 3/1\n"));
    assert!(e.contains("line 5: texture coordinate index 2 is out of range: 1"), "{e}");
    let e = parse_msg(io::read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n"));
    assert!(e.contains("line 4: normal index 1 is out of range: 0"), "{e}");
    let e = parse_msg(io::read_obj(b"v 0 zero 0\n"));
    assert!(e.contains("line 1: v: bad number \"zero\""), "{e}");
    let e = parse_msg(io::read_obj(b"v 0 nan 0\n"));
    assert!(e.contains("not finite"), "{e}");
    let e = parse_msg(io::read_obj(b"v 0 0 0\nv 1 0 0\nf 1 2\n"));
    assert!(e.contains("line 3: a face needs at least 3 corners, got 2"), "{e}");
}

#[test]
fn truncated_binary_stl_names_the_sizes() {
    let mut bin = Vec::new();
    io::write_stl_binary(&Scene::single("s", sphere(4)), &mut bin).unwrap();
    let n = u32::from_le_bytes(bin[80..84].try_into().unwrap());
    let cut = &bin[..bin.len() - 7];
    let e = parse_msg(io::read_stl(cut));
    let want = format!(
        "STL: binary STL declares {n} triangles, which needs {} bytes, but the file has {} bytes",
        84 + 50 * n as usize,
        cut.len()
    );
    assert!(e.starts_with(&want), "{e}\nwant {want}");
    // Also when the header starts with "solid", as many binary writers' do.
    let mut solid = bin.clone();
    solid[..5].copy_from_slice(b"solid");
    assert_eq!(io::read_stl(&solid).unwrap().len(), 1);
    let e = parse_msg(io::read_stl(&solid[..solid.len() - 50]));
    assert!(e.starts_with("STL: binary STL declares"), "{e}");
    let e = parse_msg(io::read_stl(&bin[..40]));
    assert!(e.contains("40 bytes"), "{e}");
    // ASCII errors name the line.
    let e = parse_msg(io::read_stl(
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n",
    ));
    assert_eq!(e, "STL: line 5: vertex needs 3 coordinates");
    let e = parse_msg(io::read_stl(
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n",
    ));
    assert_eq!(e, "STL: line 6: a facet needs 3 vertices, got 2");
    let e = parse_msg(io::read_stl(b"solid x\n"));
    assert!(e.contains("missing \"endsolid\""), "{e}");
}

/// Split a GLB into its JSON document and BIN chunk.
fn split_glb(glb: &[u8]) -> (Value, Vec<u8>) {
    let jlen = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&glb[20..20 + jlen]).unwrap();
    let bin = glb.get(28 + jlen..).map(<[u8]>::to_vec).unwrap_or_default();
    (json, bin)
}

/// Pack a JSON document and BIN chunk into a GLB (the inverse of `split_glb`).
fn pack_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut js = serde_json::to_vec(json).unwrap();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::new();
    for w in [0x4654_6C67u32, 2, total as u32, js.len() as u32, 0x4E4F_534A] {
        out.extend_from_slice(&w.to_le_bytes());
    }
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&bin);
    out
}

fn sphere_glb() -> Vec<u8> {
    let mut glb = Vec::new();
    io::write_glb(&Scene::single("s", sphere(6)), &mut glb).unwrap();
    glb
}

#[test]
fn gltf_bad_accessor_or_buffer_is_named() {
    let (json, bin) = split_glb(&sphere_glb());
    // The pack helpers are faithful.
    assert_eq!(io::read_gltf(&pack_glb(&json, &bin), None).unwrap().len(), 1);

    let mut j = json.clone();
    j["accessors"][0]["count"] = Value::from(100_000);
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), None));
    assert!(e.contains("accessor 0 (POSITION)") && e.contains("overrun buffer view 0"), "{e}");

    let mut j = json.clone();
    j["accessors"][1]["bufferView"] = Value::from(99);
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), None));
    assert!(e.contains("accessors[1].bufferView"), "{e}");

    let mut j = json.clone();
    j["accessors"][0]["type"] = Value::from("VEC2");
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), None));
    assert!(e.contains("accessor 0 (POSITION) has type Vec2"), "{e}");

    let mut j = json.clone();
    j["bufferViews"][0]["byteLength"] = Value::from(10_000_000);
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), None));
    assert!(e.contains("buffer view 0") && e.contains("outside buffer 0"), "{e}");

    let mut j = json.clone();
    j["buffers"][0]["byteLength"] = Value::from(bin.len() * 2);
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), None));
    assert!(e.contains("buffer 0 declares byteLength"), "{e}");

    let mut j = json.clone();
    j["buffers"][0]["uri"] = Value::from("missing.bin");
    let dir = tempfile::tempdir().unwrap();
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), Some(dir.path())));
    assert!(e.contains("missing.bin"), "{e}");
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), None));
    assert!(e.contains("buffer 0: external file \"missing.bin\""), "{e}");

    let mut j = json;
    j["meshes"][0]["primitives"][0]["indices"] = Value::from(0);
    let e = parse_msg(io::read_gltf(&pack_glb(&j, &bin), None));
    assert!(e.contains("accessor 0 (indices)"), "{e}");

    let glb = sphere_glb();
    let e = parse_msg(io::read_gltf(&glb[..glb.len() / 2], None));
    assert!(e.starts_with("glTF: "), "{e}");
}

#[test]
fn exporters_refuse_invalid_scenes() {
    let mut bad = sphere(4);
    bad.indices[5] = 9999;
    let e = io::write_glb(&Scene::single("bad", bad.clone()), Vec::new()).unwrap_err();
    assert!(e.to_string().starts_with("node 0 (\"bad\"): indices[5] = 9999"), "{e}");
    assert!(io::write_obj(&Scene::single("bad", bad.clone()), Vec::new()).is_err());
    assert!(io::write_stl_binary(&Scene::single("bad", bad), Vec::new()).is_err());
    let shear = Mat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ]);
    let scene = Scene::new().with_node(Node::new("sheared", sphere(4)).with_transform(shear));
    let e = io::write_glb(&scene, Vec::new()).unwrap_err();
    assert!(e.to_string().contains("cannot shear"), "{e}");
    let scene = Scene::new().with_node(
        Node::new("m", sphere(4)).with_material(Material { metallic: 2.0, ..Material::default() }),
    );
    let e = io::write_glb(&scene, Vec::new()).unwrap_err().to_string();
    assert!(e.contains("material.metallic must be in [0, 1], got 2"), "{e}");
    let e = io::save("x.ply", &Scene::new()).unwrap_err();
    assert!(e.to_string().contains("unknown extension .ply"), "{e}");
}

/// Valid files of every format, to be mutated.
fn seeds() -> Vec<Vec<u8>> {
    let scene = multi_scene();
    let mut glb = Vec::new();
    io::write_glb(&Scene::single("s", sphere(3)), &mut glb).unwrap();
    let mut embedded = Vec::new();
    io::write_gltf_embedded(&Scene::single("t", torus(3, Topology::TriangleList)), &mut embedded)
        .unwrap();
    let mut obj = Vec::new();
    io::write_obj(&scene, &mut obj).unwrap();
    let mut stl = Vec::new();
    io::write_stl_binary(&Scene::single("s", sphere(3)), &mut stl).unwrap();
    let mut ascii = Vec::new();
    io::write_stl_ascii(&Scene::single("s", sphere(2)), &mut ascii).unwrap();
    vec![glb, embedded, obj, stl, ascii]
}

/// Every reader on the same bytes: none may panic.
fn read_all(bytes: &[u8]) {
    let _ = io::read_gltf(bytes, None);
    let _ = io::read_obj(bytes);
    let _ = io::read_stl(bytes);
}

#[derive(Debug, Clone)]
enum Mutation {
    Set(usize, u8),
    Truncate(usize),
    Insert(usize, u8),
    Remove(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        any::<usize>().prop_map(Mutation::Remove),
    ]
}

fn mutate(mut bytes: Vec<u8>, muts: &[Mutation]) -> Vec<u8> {
    for m in muts {
        let n = bytes.len().max(1);
        match *m {
            Mutation::Set(i, b) if !bytes.is_empty() => bytes[i % n] = b,
            Mutation::Truncate(i) => bytes.truncate(i % n),
            Mutation::Insert(i, b) => bytes.insert(i % (bytes.len() + 1), b),
            Mutation::Remove(i) if !bytes.is_empty() => {
                bytes.remove(i % n);
            }
            _ => {}
        }
    }
    bytes
}

/// Replace a random number in a glTF document with a random value (the
/// structured mutation byte flips rarely reach past the JSON parser).
fn mutate_json(v: &mut Value, pick: &mut u64, value: i64) -> bool {
    match v {
        Value::Number(_) => {
            if *pick == 0 {
                *v = Value::from(value);
                return true;
            }
            *pick -= 1;
            false
        }
        Value::Array(a) => a.iter_mut().any(|x| mutate_json(x, pick, value)),
        Value::Object(o) => o.values_mut().any(|x| mutate_json(x, pick, value)),
        _ => false,
    }
}

fn count_numbers(v: &Value) -> u64 {
    match v {
        Value::Number(_) => 1,
        Value::Array(a) => a.iter().map(count_numbers).sum(),
        Value::Object(o) => o.values().map(count_numbers).sum(),
        _ => 0,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn readers_never_panic_on_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        read_all(&bytes);
        // Random bytes behind each format's magic.
        for prefix in [&b"glTF\x02\x00\x00\x00"[..], b"solid ", b"v 1 2 3\nf ", b"{\"asset\":{\"version\":\"2.0\"},"] {
            let mut b = prefix.to_vec();
            b.extend_from_slice(&bytes);
            read_all(&b);
        }
    }

    #[test]
    fn readers_never_panic_on_mutated_files(
        which in 0usize..5,
        muts in proptest::collection::vec(mutation(), 1..8),
    ) {
        let seed = seeds().swap_remove(which);
        read_all(&mutate(seed, &muts));
    }

    #[test]
    fn gltf_reader_never_panics_on_mutated_documents(
        picks in proptest::collection::vec((any::<u64>(), prop_oneof![
            -2i64..70, Just(i64::from(u32::MAX)), Just(i64::MAX), 0i64..100_000
        ]), 1..4),
    ) {
        let (mut json, bin) = split_glb(&sphere_glb());
        let numbers = count_numbers(&json);
        for (pick, value) in picks {
            let mut pick = pick % numbers;
            mutate_json(&mut json, &mut pick, value);
        }
        let _ = io::read_gltf(&pack_glb(&json, &bin), None);
        let _ = io::read_gltf(&serde_json::to_vec(&json).unwrap(), None);
    }
}

/// The signed volume enclosed by a closed triangle mesh (positive when wound outward).
fn signed_volume(m: &Mesh) -> f64 {
    m.triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

#[test]
fn mirroring_transforms_keep_outward_winding() {
    let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 2.0));
    let scene = Scene::new().with_node(Node::new("mirrored", sphere(12)).with_transform(mirror));
    let world = scene.nodes[0].world_mesh();
    assert!(signed_volume(&sphere(12)) > 4.0, "{}", signed_volume(&sphere(12)));
    let v = signed_volume(&world);
    assert!((v - 2.0 * signed_volume(&sphere(12))).abs() < 1e-3, "{v}");
    // The glTF importer flips winding for mirrored nodes the way renderers do.
    let mut glb = Vec::new();
    io::write_glb(&scene, &mut glb).unwrap();
    let back = io::read_gltf(&glb, None).unwrap();
    assert!((signed_volume(&back[0]) - v).abs() < 1e-3);
    let mut obj = Vec::new();
    io::write_obj(&scene, &mut obj).unwrap();
    assert!((signed_volume(&io::read_obj(&obj).unwrap()[0]) - v).abs() < 1e-9);
}
