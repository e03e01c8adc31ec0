//! `armature::io` against hostile files: buffer URIs that reach outside the
//! model's folder, files that are not regular files, size and decoding
//! bombs, malformed GLB headers, and property tests that every reader gives
//! a typed error or a valid mesh on arbitrary and mutated bytes.

#![cfg(feature = "io")]

use armature::io::{self, Scene};
use armature::limits::{LimitError, Limits};
use armature::mesh::{tessellate, Mesh, TessellationOptions};
use armature::MeshError;
use glam::{DVec3, Vec3};
use proptest::prelude::*;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn triangle() -> Mesh {
    Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        indices: vec![0, 1, 2],
        ..Mesh::default()
    }
}

fn sphere(n: usize) -> Mesh {
    let s = armature::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let mut m = Mesh::new();
    tessellate(&s, &TessellationOptions::uniform(2 * n, n), &mut m).unwrap();
    m
}

/// `folder/model.gltf` + `folder/model.bin` of one triangle, written by our
/// exporter; returns the document and the buffer's bytes.
fn triangle_gltf(folder: &Path) -> (Value, Vec<u8>) {
    let path = folder.join("model.gltf");
    let bin = io::write_gltf(&Scene::single("tri", triangle()), &path).unwrap();
    assert_eq!(bin.as_deref(), Some(folder.join("model.bin").as_path()));
    let doc: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!(doc["buffers"][0]["uri"], "model.bin");
    (doc, std::fs::read(folder.join("model.bin")).unwrap())
}

/// The document with its one buffer's URI replaced, read with `folder` as base.
fn read_with_uri(doc: &Value, uri: &str, folder: &Path) -> Result<Vec<Mesh>, MeshError> {
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = Value::from(uri);
    io::read_gltf(&serde_json::to_vec(&d).unwrap(), Some(folder))
}

/// A temporary folder holding `model/` (the model's folder) and a secret
/// file beside it, outside the model's folder.
struct Layout {
    _tmp: tempfile::TempDir,
    model: PathBuf,
    secret: PathBuf,
}

fn layout() -> Layout {
    let tmp = tempfile::tempdir().unwrap();
    let model = tmp.path().join("model");
    std::fs::create_dir(&model).unwrap();
    let secret = tmp.path().join("secret.bin");
    Layout { _tmp: tmp, model, secret }
}

/// The default limits with one changed (`Limits` is non-exhaustive: built
/// from the defaults).
fn with_limit(set: impl FnOnce(&mut Limits)) -> Limits {
    let mut l = Limits::DEFAULT;
    set(&mut l);
    l
}

fn refused(r: Result<Vec<Mesh>, MeshError>) -> String {
    match r {
        Err(e @ MeshError::Unsupported { format: "glTF", .. }) => e.to_string(),
        other => panic!("expected MeshError::Unsupported, got {other:?}"),
    }
}

fn limit(r: Result<Vec<Mesh>, MeshError>) -> LimitError {
    match r {
        Err(MeshError::Limit(e)) => e,
        other => panic!("expected MeshError::Limit, got {other:?}"),
    }
}

#[test]
fn buffer_uris_outside_the_model_folder_are_refused_naming_the_uri() {
    let l = layout();
    let (doc, bin) = triangle_gltf(&l.model);
    // The secret holds a valid buffer: a reader that followed the URI would succeed.
    std::fs::write(&l.secret, &bin).unwrap();
    assert_eq!(read_with_uri(&doc, "model.bin", &l.model).unwrap(), vec![triangle()]);
    let secret = l.secret.to_str().unwrap().to_owned();
    for (uri, why) in [
        ("../secret.bin", "\"..\" component"),
        ("%2E%2E/secret.bin", "\"..\" component"),
        ("%2e%2e%2fsecret.bin", "\"..\" component"),
        ("sub/../../secret.bin", "\"..\" component"),
        ("..\\secret.bin", "\"..\" component"),
        (secret.as_str(), "absolute path"),
        ("/etc/hostname", "absolute path"),
        ("%2Fetc%2Fhostname", "absolute path"),
        ("/dev/zero", "absolute path"),
        ("file:///etc/hostname", "not a relative file reference"),
    ] {
        let e = refused(read_with_uri(&doc, uri, &l.model));
        assert!(e.contains(&format!("buffer 0: URI {uri:?}")) && e.contains(why), "{uri}: {e}");
    }
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_of_the_folder_and_special_files_are_refused() {
    use std::os::unix::fs::symlink;
    let l = layout();
    let (doc, bin) = triangle_gltf(&l.model);
    std::fs::write(&l.secret, &bin).unwrap();
    symlink(&l.secret, l.model.join("link.bin")).unwrap();
    let e = refused(read_with_uri(&doc, "link.bin", &l.model));
    assert!(e.contains("URI \"link.bin\" resolves outside the model's folder"), "{e}");
    symlink("/dev/zero", l.model.join("zero.bin")).unwrap();
    let e = refused(read_with_uri(&doc, "zero.bin", &l.model));
    assert!(e.contains("URI \"zero.bin\" resolves outside"), "{e}");
    // A directory and a FIFO inside the folder: not regular files. (Opening
    // the FIFO would block until a writer came.)
    std::fs::create_dir(l.model.join("dir.bin")).unwrap();
    let e = refused(read_with_uri(&doc, "dir.bin", &l.model));
    assert!(e.contains("URI \"dir.bin\" is not a regular file (a directory)"), "{e}");
    let fifo = l.model.join("fifo.bin");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let e = refused(read_with_uri(&doc, "fifo.bin", &l.model));
        assert!(e.contains("URI \"fifo.bin\" is not a regular file (a FIFO)"), "{e}");
        let e = io::read_file(&fifo).unwrap_err();
        assert!(e.to_string().contains("not a regular file (a FIFO)"), "{e}");
    }
    // A link that stays inside the folder is followed.
    std::fs::create_dir(l.model.join("sub")).unwrap();
    std::fs::write(l.model.join("sub/real.bin"), &bin).unwrap();
    symlink("sub/real.bin", l.model.join("inside.bin")).unwrap();
    assert_eq!(read_with_uri(&doc, "inside.bin", &l.model).unwrap(), vec![triangle()]);
}

#[test]
fn a_buffer_in_a_subfolder_still_loads() {
    let l = layout();
    let (doc, bin) = triangle_gltf(&l.model);
    std::fs::create_dir(l.model.join("sub dir")).unwrap();
    std::fs::write(l.model.join("sub dir/buffer.bin"), &bin).unwrap();
    for uri in ["sub%20dir/buffer.bin", "./sub%20dir/buffer.bin", "sub%20dir/./buffer.bin"] {
        assert_eq!(read_with_uri(&doc, uri, &l.model).unwrap(), vec![triangle()], "{uri}");
    }
    // Through `load`, the folder is the model file's.
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = Value::from("sub%20dir/buffer.bin");
    let path = l.model.join("moved.gltf");
    std::fs::write(&path, serde_json::to_vec(&d).unwrap()).unwrap();
    assert_eq!(io::load(&path).unwrap(), vec![triangle()]);
}

#[test]
fn external_buffers_and_data_uris_are_size_capped() {
    let l = layout();
    let (doc, bin) = triangle_gltf(&l.model);
    assert_eq!(bin.len(), 42, "36 bytes of positions, 6 of u16 indices");
    let small = with_limit(|l| l.max_file_bytes = 40);
    let e = limit(small.scope(|| read_with_uri(&doc, "model.bin", &l.model)));
    assert_eq!((e.limit, e.value, e.max), ("max_file_bytes", 42, 40));
    let data = format!(
        "data:application/octet-stream;base64,{}",
        base64_of(&[0u8; 300]) // 400 characters: 300 bytes
    );
    let e = limit(small.scope(|| read_with_uri(&doc, &data, &l.model)));
    assert_eq!((e.limit, e.what, e.value), ("max_file_bytes", "bytes of a data URI buffer", 300));
    // The model file itself.
    let e = small.scope(|| io::load(l.model.join("model.gltf"))).unwrap_err();
    let MeshError::Limit(e) = e else { panic!("{e:?}") };
    assert_eq!((e.limit, e.what), ("max_file_bytes", "file bytes"));
}

fn base64_of(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let w = u32::from(c[0]) << 16
            | u32::from(*c.get(1).unwrap_or(&0)) << 8
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(char::from(A[(w >> (18 - 6 * k)) as usize & 63]));
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[test]
fn load_reads_regular_files_only() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("folder.glb");
    std::fs::create_dir(&folder).unwrap();
    let e = io::load(&folder).unwrap_err();
    assert!(
        matches!(&e, MeshError::Io { message, .. } if message.contains("not a regular file (a directory)")),
        "{e:?}"
    );
    #[cfg(unix)]
    {
        let zero = dir.path().join("zero.stl");
        std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
        let e = io::load(&zero).unwrap_err();
        assert!(e.to_string().contains("not a regular file (a character device)"), "{e}");
    }
}

/// A GLB of `header` words and the rest of a valid file after them.
fn glb_words(magic: u32, version: u32, length: u32, rest: &[u8]) -> Vec<u8> {
    let mut b = Vec::new();
    for w in [magic, version, length] {
        b.extend_from_slice(&w.to_le_bytes());
    }
    b.extend_from_slice(rest);
    b
}

#[test]
fn glb_headers_and_chunks_are_validated() {
    let mut glb = Vec::new();
    io::write_glb(&Scene::single("tri", triangle()), &mut glb).unwrap();
    let n = u32::try_from(glb.len()).unwrap();
    let magic = 0x4654_6C67;
    let parse = |bytes: &[u8]| match io::read_gltf(bytes, None) {
        Err(MeshError::Parse { format: "glTF", what }) => what,
        other => panic!("expected a glTF parse error, got {other:?}"),
    };
    for length in [0, 8, 11] {
        let e = parse(&glb_words(magic, 2, length, &glb[12..]));
        assert_eq!(e, format!("GLB header: total length {length} is less than the 12-byte header"));
    }
    let e = parse(&glb_words(magic, 2, n + 1, &glb[12..]));
    assert!(
        e.contains(&format!("total length {} is more than the file's {n} bytes", n + 1)),
        "{e}"
    );
    let e = parse(&glb[..10]);
    assert_eq!(e, "a GLB header needs 12 bytes, the file has 10");
    assert!(matches!(
        io::read_gltf(&glb_words(magic, 1, n, &glb[12..]), None),
        Err(MeshError::Unsupported { .. })
    ));
    // A chunk longer than the file, and a BIN chunk first.
    let mut long = glb.clone();
    long[12..16].copy_from_slice(&(n * 2).to_le_bytes());
    assert!(parse(&long).contains("GLB chunk 0 at byte 12: length"), "{}", parse(&long));
    let mut bin_first = glb.clone();
    bin_first[16..20].copy_from_slice(&0x004E_4942u32.to_le_bytes());
    assert!(parse(&bin_first).contains("expected JSON"), "{}", parse(&bin_first));
    // Only the header's length counts: trailing bytes are not read as chunks.
    let mut trailing = glb.clone();
    trailing.extend_from_slice(&[0xFF; 7]);
    assert_eq!(io::read_gltf(&trailing, None).unwrap(), vec![triangle()]);
    // A header with 12 bytes and nothing else has no JSON chunk.
    assert_eq!(parse(&glb_words(magic, 2, 12, &[])), "the GLB file has no JSON chunk");
}

/// A GLB of `doc` and `bin` (padded).
fn pack_glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut js = serde_json::to_vec(doc).unwrap();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = u32::try_from(28 + js.len() + bin.len()).unwrap();
    let mut out = glb_words(0x4654_6C67, 2, total, &[]);
    out.extend_from_slice(&u32::try_from(js.len()).unwrap().to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&js);
    out.extend_from_slice(&u32::try_from(bin.len()).unwrap().to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&bin);
    out
}

/// The JSON and BIN chunks of a GLB we wrote.
fn split_glb(glb: &[u8]) -> (Value, Vec<u8>) {
    let jlen = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&glb[20..20 + jlen]).unwrap();
    (json, glb[28 + jlen..].to_vec())
}

#[test]
fn buffers_share_the_bin_chunk() {
    // 20 000 buffers naming one 4 MiB BIN chunk: a reader that copies the
    // chunk per buffer needs 80 GiB.
    let mut glb = Vec::new();
    io::write_glb(&Scene::single("tri", triangle()), &mut glb).unwrap();
    let (mut doc, mut bin) = split_glb(&glb);
    bin.resize(4 << 20, 0);
    let one = json!({"byteLength": bin.len()});
    doc["buffers"] = Value::Array(vec![one; 20_000]);
    let meshes = io::read_gltf(&pack_glb(&doc, &bin), None).unwrap();
    assert_eq!(meshes, vec![triangle()]);
}

/// A GLB of one mesh of `mesh` instanced by `nodes` nodes.
fn instanced(mesh: Mesh, nodes: usize) -> Vec<u8> {
    let mut glb = Vec::new();
    io::write_glb(&Scene::single("m", mesh), &mut glb).unwrap();
    let (mut doc, bin) = split_glb(&glb);
    doc["nodes"] = Value::Array(vec![json!({"mesh": 0}); nodes]);
    doc["scenes"] = json!([{"nodes": (0..nodes).collect::<Vec<_>>()}]);
    pack_glb(&doc, &bin)
}

#[test]
fn instanced_size_is_bounded_before_decoding() {
    let mesh = sphere(16); // 32 × 16 cells: 482 vertices, 2 880 indices
    let (v, i) = (mesh.positions.len() as u64, mesh.indices.len() as u64);
    let per_instance = v * (12 + 12 + 8) + 4 * i;
    let glb = instanced(mesh.clone(), 1000);
    // Under the default limits 1000 instances load …
    assert_eq!(io::read_gltf(&glb, None).unwrap().len(), 1000);
    // … and past max_decoded_bytes the reader refuses the file from the
    // sum over every instance, before decoding any.
    let tight = with_limit(|l| l.max_decoded_bytes = 10 * per_instance + 5);
    let e = limit(tight.scope(|| io::read_gltf(&glb, None)));
    assert_eq!((e.limit, e.value, e.max), ("max_decoded_bytes", 1000 * per_instance, e.max));
    // A node whose many children share one node cannot grow the traversal.
    let (mut doc, bin) = split_glb(&instanced(triangle(), 1));
    doc["nodes"] = json!([{"children": vec![1; 70_000]}, {"mesh": 0}]);
    doc["scenes"] = json!([{"nodes": [0]}]);
    let e = io::read_gltf(&pack_glb(&doc, &bin), None).unwrap_err();
    assert!(e.to_string().contains("node 0 is reached through a cycle or too often"), "{e}");
}

#[test]
fn stl_and_obj_decoding_is_bounded() {
    // A binary header that declares 2³² − 1 triangles in 84 bytes.
    let mut stl = vec![0u8; 84];
    stl[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = io::read_stl(&stl).unwrap_err();
    assert!(e.to_string().contains("declares 4294967295 triangles, which needs 214748364834 bytes, but the file has 84 bytes"), "{e}");
    // Within max_decoded_bytes: 100 triangles are 1 200 bytes of indices.
    let mut stl = Vec::new();
    io::write_stl_binary(&Scene::single("s", sphere(8)), &mut stl).unwrap();
    let tris = (stl.len() as u64 - 84) / 50;
    let tight = with_limit(|l| l.max_decoded_bytes = 12 * tris - 1);
    let e = limit(tight.scope(|| io::read_stl(&stl)));
    assert_eq!((e.limit, e.value), ("max_decoded_bytes", 12 * tris));
    // OBJ: one face line of many corners is 12 bytes a fan triangle.
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf");
    for k in 0..10_000 {
        obj.push_str([" 1", " 2", " 3"][k % 3]);
    }
    let e =
        limit(with_limit(|l| l.max_decoded_bytes = 100_000).scope(|| io::read_obj(obj.as_bytes())));
    assert_eq!(e.limit, "max_decoded_bytes");
    assert!(e.value > 100_000, "{e}");
    assert_eq!(io::read_obj(obj.as_bytes()).unwrap()[0].indices.len(), 3 * 9_998);
}

#[cfg(unix)]
#[test]
fn write_file_replaces_a_symbolic_link_instead_of_following_it() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.txt");
    std::fs::write(&target, b"keep me").unwrap();
    let link = dir.path().join("out.glb");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    io::save(&link, &Scene::single("tri", triangle())).unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"keep me");
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_file());
    assert_eq!(io::load(&link).unwrap(), vec![triangle()]);
}

#[cfg(unix)]
#[test]
fn gltf_names_that_are_not_utf8_keep_their_bytes() {
    use std::os::unix::ffi::OsStrExt as _;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(std::ffi::OsStr::from_bytes(b"m\xFF.gltf"));
    let bin = io::write_gltf(&Scene::single("tri", triangle()), &path).unwrap().unwrap();
    assert_eq!(bin.file_name().unwrap().as_bytes(), b"m\xFF.bin");
    let doc: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!(doc["buffers"][0]["uri"], "m%FF.bin");
    assert_eq!(io::load(&path).unwrap(), vec![triangle()]);
}

// ------------------------------------------------------------ properties

/// What every reader must answer: a typed error, or meshes that are valid
/// (finite positions, indices in range, consistent attributes).
fn check(result: Result<Vec<Mesh>, MeshError>) -> Result<(), TestCaseError> {
    if let Ok(meshes) = result {
        for m in meshes {
            prop_assert!(m.positions.iter().all(|p| p.is_finite()), "non-finite position");
            let n = m.positions.len();
            prop_assert!(m.indices.iter().all(|&i| (i as usize) < n), "index out of range");
            prop_assert!(m.validate().is_ok(), "{:?}", m.validate());
        }
    }
    Ok(())
}

fn all_readers(bytes: &[u8], base: Option<&Path>) -> Result<(), TestCaseError> {
    check(io::read_gltf(bytes, base))?;
    check(io::read_obj(bytes))?;
    check(io::read_stl(bytes))
}

/// Valid files written by our exporters: GLB, embedded glTF, OBJ, binary
/// and ASCII STL.
fn seeds() -> Vec<Vec<u8>> {
    let scene = Scene::single("s", sphere(3)).with_node(io::Node::new("t", triangle()));
    let mut out = vec![Vec::new(); 5];
    io::write_glb(&scene, &mut out[0]).unwrap();
    io::write_gltf_embedded(&scene, &mut out[1]).unwrap();
    io::write_obj(&scene, &mut out[2]).unwrap();
    io::write_stl_binary(&scene, &mut out[3]).unwrap();
    io::write_stl_ascii(&scene, &mut out[4]).unwrap();
    out
}

#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Truncate(usize),
    Word(usize, u32),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1u8..=255).prop_map(|(i, b)| Edit::Flip(i, b)),
        any::<usize>().prop_map(Edit::Truncate),
        // A little-endian word: GLB lengths and STL counts live in these.
        (any::<usize>(), prop_oneof![Just(0u32), Just(11), Just(u32::MAX), any::<u32>()])
            .prop_map(|(i, w)| Edit::Word(i, w)),
    ]
}

fn apply(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let n = bytes.len();
        if n == 0 {
            break;
        }
        match *e {
            Edit::Flip(i, b) => bytes[i % n] ^= b,
            Edit::Truncate(i) => bytes.truncate(i % n),
            Edit::Word(i, w) => {
                // Header words are 4-aligned in GLB (and STL's count is at 80).
                let at = (i % n) & !3;
                for (k, b) in w.to_le_bytes().into_iter().enumerate() {
                    if let Some(x) = bytes.get_mut(at + k) {
                        *x = b;
                    }
                }
            }
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_give_a_typed_error_or_a_valid_mesh(
        bytes in proptest::collection::vec(any::<u8>(), 0..400),
        length in prop_oneof![0u32..40, any::<u32>()],
    ) {
        all_readers(&bytes, None)?;
        // Behind a GLB header with an arbitrary length, and behind an STL header.
        let mut glb = glb_words(0x4654_6C67, 2, length, &[]);
        glb.extend_from_slice(&bytes);
        all_readers(&glb, None)?;
        let mut stl = vec![b' '; 80];
        stl.extend_from_slice(&length.to_le_bytes());
        stl.extend_from_slice(&bytes);
        all_readers(&stl, None)?;
    }

    #[test]
    fn mutated_exporter_files_give_a_typed_error_or_a_valid_mesh(
        which in 0usize..5,
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let seed = seeds().swap_remove(which);
        all_readers(&apply(seed, &edits), None)?;
    }

    #[test]
    fn no_buffer_uri_reaches_the_secret_outside_the_folder(
        absolute in any::<bool>(),
        parts in proptest::collection::vec(
            (prop_oneof![Just(".."), Just("%2E%2E"), Just("%2e."), Just("."), Just("sub"), Just("%2E")],
             prop_oneof![Just("/"), Just("%2F"), Just("\\"), Just("%5C"), Just("//")]),
            0..5,
        ),
    ) {
        let l = layout();
        let (doc, bin) = triangle_gltf(&l.model);
        std::fs::create_dir(l.model.join("sub")).unwrap();
        // Only the file outside the folder is called secret.bin: any success read it.
        std::fs::write(&l.secret, &bin).unwrap();
        let mut uri = String::from(if absolute { "/" } else { "" });
        for (part, sep) in &parts {
            uri.push_str(part);
            uri.push_str(sep);
        }
        uri.push_str("secret.bin");
        let read = read_with_uri(&doc, &uri, &l.model);
        prop_assert!(read.is_err(), "{uri} read the secret");
    }
}
