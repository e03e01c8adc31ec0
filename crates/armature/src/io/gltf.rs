//! glTF 2.0: export with `gltf-json` (`.glb` and `.gltf` + `.bin` or an
//! embedded data URI), import with the `gltf` crate's validated document and
//! our own bounds-checked accessor reader.

use super::{
    bytes_of, file_kind, io_error, read_capped, transform_mesh, transform_normals,
    transform_points, write_error, Decoded, MorphAnimation, ReadError, Scene,
};
use crate::error::{MeshError, ParameterError};
use crate::limits::Limits;
use crate::mesh::{Mesh, StripForm, Topology};
use base64::Engine as _;
use glam::{Mat4, Quat, Vec2, Vec3};
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};
use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::{Path, PathBuf};

const FORMAT: &str = "glTF";
const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

pub(super) fn parse(what: impl Into<String>) -> MeshError {
    MeshError::Parse { format: FORMAT, what: what.into() }
}

pub(super) fn unsupported(what: impl Into<String>) -> MeshError {
    MeshError::Unsupported { format: FORMAT, what: what.into() }
}

// ---------------------------------------------------------------- export

/// The glTF document and its one binary buffer (unpadded).
struct Built {
    root: json::Root,
    bin: Vec<u8>,
}

/// Append `bytes` as a new buffer view, 4-byte aligned.
pub(super) fn push_view(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    bytes: &[u8],
    target: Option<json::buffer::Target>,
) -> json::Index<json::buffer::View> {
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let offset = bin.len();
    bin.extend_from_slice(bytes);
    root.push(json::buffer::View {
        buffer: json::Index::new(0),
        byte_length: USize64::from(bytes.len()),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        name: None,
        target: target.map(Valid),
        extensions: None,
        extras: Default::default(),
    })
}

pub(super) fn accessor(
    view: json::Index<json::buffer::View>,
    count: usize,
    component: json::accessor::ComponentType,
    type_: json::accessor::Type,
    min_max: Option<(Vec<f32>, Vec<f32>)>,
) -> json::Accessor {
    let (min, max) = match min_max {
        Some((lo, hi)) => (Some(json::Value::from(lo)), Some(json::Value::from(hi))),
        None => (None, None),
    };
    json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    }
}

pub(super) fn f32_bytes<const N: usize>(items: impl Iterator<Item = [f32; N]>) -> Vec<u8> {
    items.flat_map(|a| a.into_iter().flat_map(f32::to_le_bytes)).collect()
}

/// A unit normal for glTF (which rejects non-unit normals): unit input is kept
/// bit for bit, other input renormalised, zero replaced by +Z.
fn unit_normal(n: Vec3) -> Vec3 {
    if (n.length_squared() - 1.0).abs() <= 1e-6 {
        n
    } else {
        n.try_normalize().unwrap_or(Vec3::Z)
    }
}

/// The node's transform as glTF TRS, or an error for shear.
fn trs(index: usize, name: &str, t: &Mat4) -> Result<(Vec3, Quat, Vec3), MeshError> {
    let (s, r, tr) = t.to_scale_rotation_translation();
    let back = Mat4::from_scale_rotation_translation(s, r, tr);
    let scale = t.to_cols_array().iter().fold(1.0f32, |m, x| m.max(x.abs()));
    if !(back.abs_diff_eq(*t, 1e-5 * scale) && s.is_finite() && r.is_finite()) {
        return Err(MeshError::InvalidNode {
            index,
            name: name.into(),
            source: Box::new(
                ParameterError::Vector {
                    name: "transform",
                    expected: "translation · rotation · scale (glTF nodes cannot shear)",
                    value: t.to_cols_array().map(f64::from).to_vec(),
                }
                .into(),
            ),
        });
    }
    Ok((s, r.normalize(), tr))
}

fn build(scene: &Scene) -> Result<Built, MeshError> {
    scene.validate()?;
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("armature {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut bin = Vec::new();
    let mut scene_nodes = Vec::with_capacity(scene.nodes.len());
    // The glTF animation of each animation name, in order of first use.
    let mut animations: HashMap<&str, usize> = HashMap::new();
    for (k, node) in scene.nodes.iter().enumerate() {
        let m = &node.material;
        let unit = |x: f32| (0.0..=1.0).contains(&x);
        let factor = if !m.base_color.iter().all(|&c| unit(c)) {
            Some(ParameterError::Vector {
                name: "material.base_color",
                expected: "in [0, 1] in every channel",
                value: m.base_color.map(f64::from).to_vec(),
            })
        } else if !unit(m.metallic) {
            Some(ParameterError::Scalar {
                name: "material.metallic",
                expected: "in [0, 1]",
                value: m.metallic.into(),
            })
        } else if !unit(m.roughness) {
            Some(ParameterError::Scalar {
                name: "material.roughness",
                expected: "in [0, 1]",
                value: m.roughness.into(),
            })
        } else {
            None
        };
        if let Some(e) = factor {
            return Err(MeshError::InvalidNode {
                index: k,
                name: node.name.clone(),
                source: Box::new(e.into()),
            });
        }
        let (s, r, t) = trs(k, &node.name, &node.transform)?;
        let list = node.mesh.to_triangle_list();
        let skin = node.skin.as_ref();
        // The skeleton's joints, before the mesh node that binds them.
        let joints = skin.map(|skin| {
            let (roots, joints) = super::skin::push_joints(&mut root, skin);
            scene_nodes.extend(roots.iter().copied());
            (roots, joints)
        });
        // One frame is the still mesh; without triangles there is no mesh to animate.
        let anim = node
            .morph_animation
            .as_ref()
            .filter(|a| a.frame_count() > 1 && !list.indices.is_empty());
        let mesh_index = if list.indices.is_empty() {
            None
        } else {
            Some(push_mesh(&mut root, &mut bin, node, &list, anim, skin))
        };
        let skin_index = match (skin, joints) {
            (Some(skin), Some((roots, joints))) if mesh_index.is_some() => {
                super::skin::push_clips(&mut root, &mut bin, skin, &joints)?;
                Some(super::skin::push_skin(&mut root, &mut bin, skin, &roots, joints))
            }
            _ => None,
        };
        let name = |s: &str| (!s.is_empty()).then(|| s.to_owned());
        let node_index = root.push(json::Node {
            mesh: mesh_index,
            name: name(&node.name),
            translation: (t != Vec3::ZERO).then(|| t.to_array()),
            rotation: (r != Quat::IDENTITY).then(|| json::scene::UnitQuaternion(r.to_array())),
            scale: (s != Vec3::ONE).then(|| s.to_array()),
            skin: skin_index,
            ..Default::default()
        });
        if let Some(anim) = anim {
            push_animation(&mut root, &mut bin, &mut animations, node_index, anim)?;
        }
        scene_nodes.push(node_index);
    }
    if !scene_nodes.is_empty() {
        let s = root.push(json::Scene {
            extensions: None,
            extras: Default::default(),
            name: None,
            nodes: scene_nodes,
        });
        root.scene = Some(s);
    }
    if !bin.is_empty() {
        root.push(json::Buffer {
            byte_length: USize64::from(bin.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
    }
    Ok(Built { root, bin })
}

fn push_mesh(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    node: &super::Node,
    list: &Mesh,
    anim: Option<&MorphAnimation>,
    skin: Option<&super::SkinBinding>,
) -> json::Index<json::Mesh> {
    use json::accessor::{ComponentType, Type};
    use json::buffer::Target::{ArrayBuffer, ElementArrayBuffer};
    use json::mesh::Semantic;
    let n = list.positions.len();
    let mut attributes = BTreeMap::new();
    let bounds = list.bounds().unwrap_or(crate::mesh::Aabb { min: Vec3::ZERO, max: Vec3::ZERO });
    let view = push_view(
        root,
        bin,
        &f32_bytes(list.positions.iter().map(|p| p.to_array())),
        Some(ArrayBuffer),
    );
    let pos = root.push(accessor(
        view,
        n,
        ComponentType::F32,
        Type::Vec3,
        Some((bounds.min.to_array().to_vec(), bounds.max.to_array().to_vec())),
    ));
    attributes.insert(Valid(Semantic::Positions), pos);
    if list.normals.len() == n {
        let bytes = f32_bytes(list.normals.iter().map(|v| unit_normal(*v).to_array()));
        let view = push_view(root, bin, &bytes, Some(ArrayBuffer));
        let a = root.push(accessor(view, n, ComponentType::F32, Type::Vec3, None));
        attributes.insert(Valid(Semantic::Normals), a);
    }
    if list.uvs.len() == n {
        let view = push_view(
            root,
            bin,
            &f32_bytes(list.uvs.iter().map(|v| v.to_array())),
            Some(ArrayBuffer),
        );
        let a = root.push(accessor(view, n, ComponentType::F32, Type::Vec2, None));
        attributes.insert(Valid(Semantic::TexCoords(0)), a);
    }
    if let Some(skin) = skin {
        attributes.extend(
            super::skin::push_attributes(root, bin, skin).map(|(semantic, a)| (Valid(semantic), a)),
        );
    }
    // u16 when every index fits below 65535 (the u16 restart value glTF forbids).
    // Every index is below n (the mesh is validated), so the u16 conversion never saturates.
    let (bytes, component) = if n <= 0xFFFF {
        (
            list.indices
                .iter()
                .flat_map(|&i| u16::try_from(i).unwrap_or(u16::MAX).to_le_bytes())
                .collect(),
            ComponentType::U16,
        )
    } else {
        (
            list.indices.iter().flat_map(|&i| i.to_le_bytes()).collect::<Vec<u8>>(),
            ComponentType::U32,
        )
    };
    let view = push_view(root, bin, &bytes, Some(ElementArrayBuffer));
    let indices = root.push(accessor(view, list.indices.len(), component, Type::Scalar, None));
    let m = &node.material;
    let material = root.push(json::Material {
        name: (!m.name.is_empty()).then(|| m.name.clone()),
        double_sided: m.double_sided,
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(m.base_color),
            metallic_factor: json::material::StrengthFactor(m.metallic),
            roughness_factor: json::material::StrengthFactor(m.roughness),
            ..Default::default()
        },
        ..Default::default()
    });
    let (targets, weights, extras) = match anim {
        Some(anim) => {
            let targets = push_targets(root, bin, list, anim);
            let names: Vec<String> = (1..=targets.len()).map(|k| format!("frame {k}")).collect();
            let extras =
                serde_json::value::to_raw_value(&serde_json::json!({ "targetNames": names })).ok();
            let weights = vec![0.0; targets.len()];
            (Some(targets), Some(weights), extras)
        }
        None => (None, None, None),
    };
    root.push(json::Mesh {
        extensions: None,
        extras,
        name: (!node.name.is_empty()).then(|| node.name.clone()),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets,
        }],
        weights,
    })
}

/// One morph target per frame after the first: `POSITION` (with the
/// min/max glTF requires) and, when the animation has normals, `NORMAL`,
/// each the frame minus the base `list` (which is frame 0). Normals are
/// made unit first, as the base's are.
fn push_targets(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    list: &Mesh,
    anim: &MorphAnimation,
) -> Vec<json::mesh::MorphTarget> {
    use json::accessor::{ComponentType, Type};
    use json::buffer::Target::ArrayBuffer;
    let n = list.positions.len();
    let mut targets = Vec::with_capacity(anim.positions.len().saturating_sub(1));
    for k in 1..anim.positions.len() {
        let delta: Vec<Vec3> =
            anim.positions[k].iter().zip(&list.positions).map(|(&p, &b)| p - b).collect();
        let (lo, hi) = delta
            .iter()
            .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &d| {
                (lo.min(d), hi.max(d))
            });
        let view =
            push_view(root, bin, &f32_bytes(delta.iter().map(|d| d.to_array())), Some(ArrayBuffer));
        let positions = root.push(accessor(
            view,
            n,
            ComponentType::F32,
            Type::Vec3,
            Some((lo.to_array().to_vec(), hi.to_array().to_vec())),
        ));
        let normals = anim.normals.get(k).map(|frame| {
            let bytes = f32_bytes(
                frame
                    .iter()
                    .zip(&list.normals)
                    .map(|(&v, &b)| (unit_normal(v) - unit_normal(b)).to_array()),
            );
            let view = push_view(root, bin, &bytes, Some(ArrayBuffer));
            root.push(accessor(view, n, ComponentType::F32, Type::Vec3, None))
        });
        targets.push(json::mesh::MorphTarget {
            positions: Some(positions),
            normals,
            tangents: None,
        });
    }
    targets
}

/// The sampler and channel that play `anim` on `node`'s morph weights,
/// added to the glTF animation of `anim`'s name: input the times (with
/// min/max), output the one-hot weights of each keyframe, `LINEAR`.
fn push_animation<'a>(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    animations: &mut HashMap<&'a str, usize>,
    node: json::Index<json::Node>,
    anim: &'a MorphAnimation,
) -> Result<(), MeshError> {
    use json::accessor::{ComponentType, Type};
    let frames = anim.times.len();
    let targets = frames - 1;
    let view = push_view(root, bin, &f32_bytes(anim.times.iter().map(|&t| [t])), None);
    let (first, last) = (anim.times[0], anim.times[targets]);
    let input = root.push(accessor(
        view,
        frames,
        ComponentType::F32,
        Type::Scalar,
        Some((vec![first], vec![last])),
    ));
    let mut weights = Vec::with_capacity(frames * targets * 4);
    for k in 0..frames {
        for i in 0..targets {
            let w: f32 = if i + 1 == k { 1.0 } else { 0.0 };
            weights.extend_from_slice(&w.to_le_bytes());
        }
    }
    let view = push_view(root, bin, &weights, None);
    let output =
        root.push(accessor(view, frames * targets, ComponentType::F32, Type::Scalar, None));
    let a = *animations.entry(anim.name.as_str()).or_insert_with(|| {
        root.animations.push(json::Animation {
            extensions: None,
            extras: Default::default(),
            channels: Vec::new(),
            name: (!anim.name.is_empty()).then(|| anim.name.clone()),
            samplers: Vec::new(),
        });
        root.animations.len() - 1
    });
    let animation = &mut root.animations[a];
    let sampler = u32::try_from(animation.samplers.len())
        .map_err(|_| unsupported("more than 2³² animation samplers"))?;
    animation.samplers.push(json::animation::Sampler {
        extensions: None,
        extras: Default::default(),
        input,
        interpolation: Valid(json::animation::Interpolation::Linear),
        output,
    });
    animation.channels.push(json::animation::Channel {
        sampler: json::Index::new(sampler),
        target: json::animation::Target {
            extensions: None,
            extras: Default::default(),
            node,
            path: Valid(json::animation::Property::MorphTargetWeights),
        },
        extensions: None,
        extras: Default::default(),
    });
    Ok(())
}

fn to_json(root: &json::Root) -> Result<Vec<u8>, MeshError> {
    serde_json::to_vec(root).map_err(|e| parse(format!("serialising the document: {e}")))
}

/// Write `scene` as a binary glTF (`.glb`): the 12-byte header, the JSON
/// chunk padded with spaces and the BIN chunk padded with zeros, each 4-byte
/// aligned. Strips and fans are written as triangle lists (glTF forbids
/// primitive restart); indices are `u16` for up to 65 535 vertices, else `u32`.
/// A node's [`MorphAnimation`] is written as morph targets and a weights
/// animation, a node's [`SkinBinding`](super::SkinBinding) as joint nodes,
/// a skin and one animation per clip (see there).
///
/// # Errors
/// [`MeshError::InvalidNode`] for an invalid mesh, a sheared transform,
/// material factors outside `[0, 1]`, an invalid morph animation
/// ([`MorphAnimation::validate`]) or skin
/// ([`SkinBinding::validate`](super::SkinBinding::validate)), a skinned
/// node whose transform is not the identity or that has a morph animation too; [`MeshError::Io`] if the writer fails;
/// [`MeshError::Unsupported`] past glTF's 4 GiB limit.
pub fn write_glb(scene: &Scene, mut writer: impl Write) -> Result<(), MeshError> {
    let Built { root, mut bin } = build(scene)?;
    let mut js = to_json(&root)?;
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + js.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let too_big =
        || unsupported(format!("a GLB file is at most 4 GiB, this one would be {total} bytes"));
    // Both chunks are shorter than the total, so they fit in a u32 when it does.
    let (total32, js32, bin32) = (
        u32::try_from(total).map_err(|_| too_big())?,
        u32::try_from(js.len()).map_err(|_| too_big())?,
        u32::try_from(bin.len()).map_err(|_| too_big())?,
    );
    let mut out = Vec::with_capacity(total);
    for word in [GLB_MAGIC, 2, total32, js32, CHUNK_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&js);
    if !bin.is_empty() {
        out.extend_from_slice(&bin32.to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&bin);
    }
    writer.write_all(&out).map_err(|e| write_error(&e))
}

/// Percent-encode a file name (its bytes, UTF-8 or not) for a glTF URI.
fn uri_encode(name: &[u8]) -> String {
    let mut s = String::with_capacity(name.len());
    for &b in name {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            s.push(char::from(b));
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

/// Undo percent-encoding (RFC 3986 §2.1); a `%` not followed by two hex
/// digits stays as it is.
fn uri_decode(uri: &str) -> Vec<u8> {
    let hex = |c: u8| char::from(c).to_digit(16).and_then(|d| u8::try_from(d).ok());
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push(h * 16 + l);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

/// The bytes of a file name, for its URI.
#[cfg(unix)]
fn name_bytes(name: &std::ffi::OsStr) -> Option<&[u8]> {
    use std::os::unix::ffi::OsStrExt as _;
    Some(name.as_bytes())
}

#[cfg(not(unix))]
fn name_bytes(name: &std::ffi::OsStr) -> Option<&[u8]> {
    name.to_str().map(str::as_bytes)
}

/// The buffer file [`write_gltf`] writes beside a `.gltf` file: the same
/// folder and stem with the extension `bin` (`model.lod1.gltf` →
/// `model.lod1.bin`), built from the path's bytes, so that a name that is
/// not UTF-8 keeps its bytes.
#[must_use]
pub fn gltf_buffer_path(path: &Path) -> PathBuf {
    path.with_extension("bin")
}

/// Write `scene` as a `.gltf` JSON file at `path` with its binary buffer in
/// [`gltf_buffer_path`] beside it (referenced by its percent-encoded file
/// name), both written through [`super::write_file`]. Returns the buffer
/// file's path, or `None` when the scene has no triangles (no buffer).
///
/// # Errors
/// As [`write_glb`], and [`MeshError::Io`] naming the file that could not be written.
pub fn write_gltf(scene: &Scene, path: impl AsRef<Path>) -> Result<Option<PathBuf>, MeshError> {
    let path = path.as_ref();
    let Built { mut root, bin } = build(scene)?;
    let mut written = None;
    if !bin.is_empty() {
        let bin_path = gltf_buffer_path(path);
        let file = bin_path.file_name().and_then(name_bytes).ok_or_else(|| {
            unsupported(format!("{}: the file name must be UTF-8", path.display()))
        })?;
        root.buffers[0].uri = Some(uri_encode(file));
        super::write_file(&bin_path, &bin).map_err(|e| io_error(&bin_path, &e))?;
        written = Some(bin_path);
    }
    super::write_file(path, &to_json(&root)?).map_err(|e| io_error(path, &e))?;
    Ok(written)
}

/// Write `scene` as one self-contained `.gltf` JSON document whose buffer is
/// an embedded base64 data URI (about a third larger than [`write_glb`]).
///
/// # Errors
/// As [`write_glb`].
pub fn write_gltf_embedded(scene: &Scene, mut writer: impl Write) -> Result<(), MeshError> {
    let Built { mut root, bin } = build(scene)?;
    if !bin.is_empty() {
        let data = base64::engine::general_purpose::STANDARD.encode(&bin);
        root.buffers[0].uri = Some(format!("data:application/octet-stream;base64,{data}"));
    }
    writer.write_all(&to_json(&root)?).map_err(|e| write_error(&e))
}

// ---------------------------------------------------------------- import

/// Most meshes one file may instantiate through its node hierarchy.
pub(super) const MAX_INSTANCES: usize = 1 << 16;
/// Most elements of an accessor without a buffer view (all zeros).
const MAX_ZERO_ELEMENTS: usize = 1 << 20;

/// The little-endian `u32` at byte `at`, if the bytes are there.
fn word(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

fn to_usize(x: u32) -> usize {
    usize::try_from(x).unwrap_or(usize::MAX)
}

/// Split a binary glTF into its JSON chunk and BIN chunk (glTF 2.0 §4.4
/// "Binary glTF Layout"), checking the 12-byte header (magic, version 2, a
/// total length of at least 12 bytes and at most the file's) and every
/// chunk header (each chunk inside the total length, JSON first, BIN only
/// second) before anything else looks at the bytes. Chunks of other types
/// are skipped, as the specification asks.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), MeshError> {
    let n = bytes.len();
    let (Some(GLB_MAGIC), Some(version), Some(length)) =
        (word(bytes, 0), word(bytes, 4), word(bytes, 8))
    else {
        return Err(parse(format!("a GLB header needs 12 bytes, the file has {n}")));
    };
    if version != 2 {
        return Err(unsupported(format!("GLB version {version} (only version 2 is read)")));
    }
    let length = to_usize(length);
    if length < 12 {
        return Err(parse(format!(
            "GLB header: total length {length} is less than the 12-byte header"
        )));
    }
    if length > n {
        return Err(parse(format!(
            "GLB header: total length {length} is more than the file's {n} bytes (truncated?)"
        )));
    }
    let body = &bytes[..length];
    let (mut json, mut bin) = (None, None);
    let (mut at, mut k) = (12usize, 0usize);
    while at < length {
        let (Some(len), Some(ty)) = (word(body, at), word(body, at + 4)) else {
            return Err(parse(format!(
                "GLB chunk {k} at byte {at}: its 8-byte header runs past the total length {length}"
            )));
        };
        let start = at + 8;
        let end = start.checked_add(to_usize(len)).filter(|&e| e <= length).ok_or_else(|| {
            parse(format!(
                "GLB chunk {k} at byte {at}: length {len} runs past the total length {length}"
            ))
        })?;
        let data = &body[start..end];
        match (k, ty) {
            (0, CHUNK_JSON) => json = Some(data),
            (0, _) => {
                return Err(parse(format!(
                    "GLB chunk 0 has type {ty:#010x}, expected JSON ({CHUNK_JSON:#010x})"
                )))
            }
            (1, CHUNK_BIN) => bin = Some(data),
            (_, CHUNK_JSON) => return Err(parse(format!("GLB chunk {k}: a second JSON chunk"))),
            (_, CHUNK_BIN) => {
                return Err(parse(format!("GLB chunk {k}: a BIN chunk must be chunk 1")))
            }
            _ => {}
        }
        at = end;
        k += 1;
    }
    let json = json.ok_or_else(|| parse("the GLB file has no JSON chunk"))?;
    Ok((json, bin))
}

/// Read the meshes of a `.glb` or `.gltf` file: one [`Mesh`] per triangle
/// primitive (triangles, strips or fans) of each mesh node of the default
/// scene (else the first scene), in world space. With no scene at all, every
/// mesh once, untransformed. Point and line primitives are skipped. A
/// skinned mesh is read as it is stored, in its bind shape, placed by its
/// node like any other mesh; [`read_gltf_skinned`](super::read_gltf_skinned)
/// reads it with its skin and clips.
///
/// External buffers (`uri` a relative path) are read from the folder `base`
/// and only from there: a URI with a scheme, an absolute path, a `..`
/// component (also percent-encoded, `%2E%2E/`), or one that resolves
/// outside `base` (through a symbolic link) is refused, and so is anything
/// but a regular file; each file is read once however many buffers name it,
/// at most [`Limits::max_file_bytes`] of it. With `base = None` only GLB and
/// data-URI buffers can be read. Images are never read. The GLB BIN chunk is
/// shared by every buffer that refers to it, not copied, and the vertex and
/// index data of every primitive instance, summed over the whole node
/// hierarchy, is checked against [`Limits::max_decoded_bytes`] before
/// anything is decoded.
///
/// [`Limits::max_file_bytes`]: crate::limits::Limits::max_file_bytes
/// [`Limits::max_decoded_bytes`]: crate::limits::Limits::max_decoded_bytes
///
/// ```
/// # use armature::io::{read_gltf, write_glb, Scene};
/// # use armature::mesh::Mesh;
/// let tri = Mesh { positions: vec![glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y],
///                  indices: vec![0, 1, 2], ..Mesh::default() };
/// let mut glb = Vec::new();
/// write_glb(&Scene::single("tri", tri.clone()), &mut glb)?;
/// assert_eq!(read_gltf(&glb, None)?, vec![tri]);
/// let e = read_gltf(&glb[..glb.len() - 8], None).unwrap_err();
/// assert!(e.to_string().starts_with("glTF"), "{e}");
/// # Ok::<(), armature::MeshError>(())
/// ```
///
/// # Errors
/// [`MeshError::Parse`] naming the GLB chunk, accessor, buffer view, buffer
/// or mesh at fault (or the `gltf` crate's own message for malformed JSON);
/// [`MeshError::Unsupported`] for required extensions, sparse accessors,
/// quantized attributes and refused buffer URIs (naming the URI);
/// [`MeshError::Io`] for an unreadable external buffer;
/// [`MeshError::Limit`] for a buffer file or decoded data over the limits.
pub fn read_gltf(bytes: &[u8], base: Option<&Path>) -> Result<Vec<Mesh>, MeshError> {
    Ok(read_document(bytes, base, false)?.into_iter().map(|(m, _)| m).collect())
}

/// Read the meshes of a `.glb` or `.gltf` file as [`read_gltf`] does, each
/// with the morph animation that plays on it: the first `weights` channel
/// (in file order of animations and channels) targeting the node that
/// instances the mesh, evaluated at every keyframe time into the frames
/// `base + Σᵢ wᵢ·targetᵢ` (positions, and normals when the targets have
/// them), in world space like the mesh. A mesh with an animation is its
/// frame 0 (for files [`write_glb`] writes, whose frame-0 weights are zero,
/// the base mesh itself), so that each pair is a valid
/// [`Node`](super::Node) again ([`MorphAnimation::validate`]); a mesh
/// without one is `None`. A [`MorphAnimation`] of one frame is written
/// without animation and reads back as `None`.
///
/// Only `LINEAR` weights samplers are read (as a [`MorphAnimation`] blends
/// its frames); `STEP` and `CUBICSPLINE` are [`MeshError::Unsupported`].
/// Nothing from the file is trusted: the keyframe count is checked against
/// [`Limits::max_morph_frames`], and the targets, times, weights and frames
/// of every animated instance are counted into
/// [`Limits::max_decoded_bytes`] before anything is decoded, and so is the
/// blending work (12 bytes per vertex per non-zero weight and attribute)
/// before the frames are summed.
///
/// [`Limits::max_morph_frames`]: crate::limits::Limits::max_morph_frames
/// [`Limits::max_decoded_bytes`]: crate::limits::Limits::max_decoded_bytes
///
/// # Errors
/// As [`read_gltf`], and [`MeshError::Parse`] naming the animation,
/// accessor or mesh at fault when times are not finite and strictly
/// increasing, the weights output does not hold one weight per target per
/// keyframe, a target's accessor does not match the base's vertex count,
/// or a frame is not finite.
pub fn read_gltf_animated(
    bytes: &[u8],
    base: Option<&Path>,
) -> Result<Vec<(Mesh, Option<MorphAnimation>)>, MeshError> {
    read_document(bytes, base, true)
}

/// Parse and check a `.glb` or `.gltf` file and read its buffers (GLB BIN
/// chunk, data URIs, files in `base`), then answer `f` of the document and
/// the buffers' bytes.
pub(super) fn with_document<R>(
    bytes: &[u8],
    base: Option<&Path>,
    f: impl FnOnce(&::gltf::Document, &[&[u8]]) -> Result<R, MeshError>,
) -> Result<R, MeshError> {
    let (json_bytes, blob) =
        if bytes.starts_with(b"glTF") { split_glb(bytes)? } else { (bytes, None) };
    // serde_json's recursion limit (128) stays on: deep JSON is an error.
    let json = json::Root::from_slice(json_bytes).map_err(|e| parse(e.to_string()))?;
    // gltf-json 1.4's validation indexes `accessors` with a primitive's
    // POSITION index unchecked (a panic on a bad index): check it first.
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(a) = prim.attributes.get(&Valid(json::mesh::Semantic::Positions)) {
                if a.value() >= json.accessors.len() {
                    return Err(parse(format!(
                        "mesh {m} primitive {p}: POSITION accessor {} does not exist ({} accessors)",
                        a.value(),
                        json.accessors.len()
                    )));
                }
            }
        }
    }
    // Nor does it check an animation channel's target (node index and path),
    // which the `gltf` crate then unwraps.
    for (a, anim) in json.animations.iter().enumerate() {
        for (c, channel) in anim.channels.iter().enumerate() {
            let node = channel.target.node.value();
            if node >= json.nodes.len() {
                return Err(parse(format!(
                    "animation {a} channel {c}: target node {node} does not exist ({} nodes)",
                    json.nodes.len()
                )));
            }
            if !matches!(channel.target.path, Valid(_)) {
                return Err(parse(format!(
                    "animation {a} channel {c}: the target path is not translation, rotation, scale or weights"
                )));
            }
        }
    }
    let document = ::gltf::Document::from_json(json).map_err(|e| parse(e.to_string()))?;
    let doc = &document;
    let required: Vec<&str> = doc.extensions_required().collect();
    if !required.is_empty() {
        return Err(unsupported(format!("required extensions {required:?}")));
    }
    let mut files = BufferFiles::new(base);
    let sources = doc.buffers().map(|b| files.source(&b, blob)).collect::<Result<Vec<_>, _>>()?;
    let buffers: Vec<&[u8]> = sources
        .iter()
        .map(|s| match *s {
            Source::Bin => blob.unwrap_or_default(),
            Source::Owned(k) => files.data[k].as_slice(),
        })
        .collect();
    f(doc, &buffers)
}

/// [`read_gltf_animated`], with the animations read only when `animated`.
fn read_document(
    bytes: &[u8],
    base: Option<&Path>,
    animated: bool,
) -> Result<Vec<(Mesh, Option<MorphAnimation>)>, MeshError> {
    with_document(bytes, base, |doc, buffers| read_instances(doc, buffers, animated))
}

/// The meshes (and, when `animated`, morph animations) of a parsed document.
fn read_instances(
    doc: &::gltf::Document,
    buffers: &[&[u8]],
    animated: bool,
) -> Result<Vec<(Mesh, Option<MorphAnimation>)>, MeshError> {
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    // First the instances (mesh, world transform) and what decoding them all
    // would allocate, checked against the limits before anything is decoded.
    let mut instances: Vec<(Option<usize>, ::gltf::Mesh<'_>, Mat4)> = Vec::new();
    match scene {
        Some(scene) => {
            let node_count = doc.nodes().len();
            let too_many = |node: usize| {
                parse(format!(
                    "node {node} is reached through a cycle or too often in the node hierarchy \
                     (more than {MAX_INSTANCES} node visits)"
                ))
            };
            let mut stack: Vec<(::gltf::Node<'_>, Mat4, usize)> =
                scene.nodes().map(|n| (n, Mat4::IDENTITY, 0)).collect();
            // Pushed in reverse so that depth-first pops come out in file order.
            stack.reverse();
            // Every node ever pushed, so that shared children cannot grow the
            // stack past the bound before they are visited.
            let mut reached = stack.len();
            if reached > MAX_INSTANCES {
                return Err(too_many(stack[0].0.index()));
            }
            while let Some((node, parent, depth)) = stack.pop() {
                if depth > node_count {
                    return Err(too_many(node.index()));
                }
                let local = Mat4::from_cols_array_2d(&node.transform().matrix());
                let world = if local == Mat4::IDENTITY { parent } else { parent * local };
                if !world.is_finite() {
                    return Err(parse(format!("node {}: transform is not finite", node.index())));
                }
                if let Some(mesh) = node.mesh() {
                    instances.push((Some(node.index()), mesh, world));
                }
                reached = reached.saturating_add(node.children().len());
                if reached > MAX_INSTANCES {
                    return Err(too_many(node.index()));
                }
                let first_child = stack.len();
                stack.extend(node.children().map(|c| (c, world, depth + 1)));
                stack[first_child..].reverse();
            }
        }
        None => instances.extend(doc.meshes().map(|m| (None, m, Mat4::IDENTITY))),
    }
    // The first morph-weights channel of each node, when animations are read.
    let mut channels: HashMap<usize, ::gltf::animation::Channel<'_>> = HashMap::new();
    if animated {
        for anim in doc.animations() {
            for channel in anim.channels() {
                if channel.target().property() == ::gltf::animation::Property::MorphTargetWeights {
                    channels.entry(channel.target().node().index()).or_insert(channel);
                }
            }
        }
    }
    let channel_of = |node: Option<usize>| node.and_then(|n| channels.get(&n));
    let (mut primitives, mut total) = (0usize, 0u64);
    for (node, mesh, _) in &instances {
        for prim in mesh.primitives() {
            if let Some(topology) = topology_of(prim.mode()) {
                primitives += 1;
                total = total.saturating_add(primitive_bytes(&prim, topology));
                if let Some(channel) = channel_of(*node) {
                    total = total.saturating_add(morph_read_bytes(&prim, channel));
                }
            }
        }
    }
    // The whole file's total in the error, not where the sum first passed.
    let mut decoded = Decoded::new();
    decoded.take(total)?;
    if primitives > MAX_INSTANCES {
        return Err(unsupported(format!(
            "{primitives} mesh instances (at most {MAX_INSTANCES} are read)"
        )));
    }
    let mut out = Vec::with_capacity(primitives);
    for (node, mesh, world) in &instances {
        for prim in mesh.primitives() {
            let Some(topology) = topology_of(prim.mode()) else { continue };
            let mut m = read_primitive(mesh, &prim, topology, buffers)?;
            let mut anim = match channel_of(*node) {
                Some(channel) => {
                    let a = read_morph(mesh, &prim, &m, channel, buffers, &mut decoded)?;
                    // The mesh is frame 0 (the base itself where frame 0's weights are zero).
                    m.positions.clone_from(&a.positions[0]);
                    if let Some(normals) = a.normals.first() {
                        m.normals.clone_from(normals);
                    }
                    Some(a)
                }
                None => None,
            };
            transform_mesh(&mut m, world);
            m.validate()
                .map_err(|e| parse(format!("mesh {} in world space: {e}", mesh.index())))?;
            if let Some(a) = &mut anim {
                if *world != Mat4::IDENTITY {
                    a.positions.iter_mut().for_each(|f| transform_points(f, world));
                    a.normals.iter_mut().for_each(|f| transform_normals(f, world));
                }
                a.validate(&m).map_err(|e| {
                    parse(format!(
                        "animation {:?} of mesh {} primitive {} in world space: {e}",
                        a.name,
                        mesh.index(),
                        prim.index()
                    ))
                })?;
            }
            out.push((m, anim));
        }
    }
    Ok(out)
}

/// The most bytes reading `channel`'s animation on one instance of `prim`
/// decodes to (before the blending work, counted once the weights are
/// known): the targets, the times and weights, and the frames. Counted from
/// the accessors, before anything is read.
fn morph_read_bytes(prim: &::gltf::Primitive<'_>, channel: &::gltf::animation::Channel<'_>) -> u64 {
    let count = |a: Option<::gltf::Accessor<'_>>| a.map_or(0, |a| a.count());
    let vertices = count(prim.get(&::gltf::Semantic::Positions));
    let mut targets = 0u64;
    let mut normals = false;
    for t in prim.morph_targets() {
        normals |= t.normals().is_some();
        targets = targets
            .saturating_add(bytes_of(count(t.positions()), 12))
            .saturating_add(bytes_of(count(t.normals()), 12));
    }
    let sampler = channel.sampler();
    let frames = sampler.input().count();
    targets
        .saturating_add(bytes_of(frames, 4))
        .saturating_add(bytes_of(sampler.output().count(), 4))
        .saturating_add(
            bytes_of(vertices, 12)
                .saturating_mul(if normals { 2 } else { 1 })
                .saturating_mul(bytes_of(frames, 1)),
        )
}

/// Evaluate the weights animation `channel` on `prim` (whose base is `m`,
/// in the mesh's frame) at every keyframe: frame k = base + Σᵢ wₖᵢ·targetᵢ.
fn read_morph(
    mesh: &::gltf::Mesh<'_>,
    prim: &::gltf::Primitive<'_>,
    m: &Mesh,
    channel: &::gltf::animation::Channel<'_>,
    buffers: &[&[u8]],
    decoded: &mut Decoded,
) -> Result<MorphAnimation, MeshError> {
    use ::gltf::animation::Interpolation;
    let anim = channel.animation();
    let sampler = channel.sampler();
    let here = format!(
        "animation {} channel {} (node {}, mesh {} primitive {})",
        anim.index(),
        channel.index(),
        channel.target().node().index(),
        mesh.index(),
        prim.index()
    );
    if sampler.interpolation() != Interpolation::Linear {
        return Err(unsupported(format!(
            "{here}: {:?} interpolation of morph weights (only LINEAR is read)",
            sampler.interpolation()
        )));
    }
    let input = sampler.input();
    let frames = input.count();
    if frames == 0 {
        return Err(parse(format!("{here}: input accessor {} has no keyframes", input.index())));
    }
    Limits::check(
        "max_morph_frames",
        "morph animation keyframes",
        bytes_of(frames, 1),
        bytes_of(Limits::current().max_morph_frames, 1),
    )?;
    let n = m.positions.len();
    let targets: Vec<_> = prim.morph_targets().collect();
    if targets.is_empty() {
        return Err(parse(format!(
            "{here}: the channel animates morph weights but the primitive has no morph targets"
        )));
    }
    let output = sampler.output();
    let want = frames.checked_mul(targets.len());
    if want != Some(output.count()) {
        return Err(parse(format!(
            "{here}: output accessor {} holds {} weights, but {frames} keyframes of {} morph targets need {}",
            output.index(),
            output.count(),
            targets.len(),
            want.map_or_else(|| "more than 2⁶⁴".to_owned(), |w| w.to_string())
        )));
    }
    let times: Vec<f32> = read_floats::<1>(&input, buffers, "animation input", false)?
        .into_iter()
        .map(|[t]| t)
        .collect();
    if let Some(k) = (1..frames).find(|&k| times[k] <= times[k - 1]) {
        return Err(parse(format!(
            "{here}: input accessor {}: times must be strictly increasing, times[{k}] = {} <= times[{}] = {}",
            input.index(),
            times[k],
            k - 1,
            times[k - 1]
        )));
    }
    let weights = read_floats::<1>(&output, buffers, "animation output (weights)", true)?;
    let normals = !m.normals.is_empty() && targets.iter().any(|t| t.normals().is_some());
    let mut position_deltas = Vec::with_capacity(targets.len());
    let mut normal_deltas = Vec::with_capacity(targets.len());
    for (k, t) in targets.iter().enumerate() {
        let read = |a: Option<::gltf::Accessor<'_>>, role: &str| -> Result<Vec<Vec3>, MeshError> {
            let Some(a) = a else { return Ok(Vec::new()) };
            if a.count() != n {
                return Err(parse(format!(
                    "{here}: morph target {k} {role} accessor {} has {} elements, the base has {n} vertices",
                    a.index(),
                    a.count()
                )));
            }
            Ok(read_floats::<3>(&a, buffers, role, false)?.into_iter().map(Vec3::from).collect())
        };
        position_deltas.push(read(t.positions(), "POSITION")?);
        normal_deltas.push(if normals { read(t.normals(), "NORMAL")? } else { Vec::new() });
    }
    let nonzero = weights.iter().filter(|[w]| *w != 0.0).count();
    let per_weight = bytes_of(n, 12).saturating_mul(if normals { 2 } else { 1 });
    decoded.take(bytes_of(nonzero, 1).saturating_mul(per_weight))?;
    // A target without the attribute (an empty delta) leaves it as it is.
    let evaluate = |base: &[Vec3], deltas: &[Vec<Vec3>]| {
        let mut all = Vec::with_capacity(frames);
        for row in weights.chunks_exact(targets.len()) {
            let mut frame = base.to_vec();
            for (&[w], d) in row.iter().zip(deltas) {
                if w != 0.0 && !d.is_empty() {
                    frame.iter_mut().zip(d).for_each(|(p, &d)| *p += w * d);
                }
            }
            all.push(frame);
        }
        all
    };
    let positions = evaluate(&m.positions, &position_deltas);
    let normals = if normals { evaluate(&m.normals, &normal_deltas) } else { Vec::new() };
    for (attribute, all) in [("positions", &positions), ("normals", &normals)] {
        for (k, frame) in all.iter().enumerate() {
            if let Some(v) = frame.iter().position(|p| !p.is_finite()) {
                return Err(parse(format!(
                    "{here}: {attribute} of keyframe {k} at vertex {v} is not finite: {:?}",
                    frame[v]
                )));
            }
        }
    }
    Ok(MorphAnimation {
        name: anim.name().unwrap_or_default().to_owned(),
        times,
        positions,
        normals,
    })
}

/// Where a buffer's bytes are: the GLB BIN chunk (shared, never copied) or
/// an owned copy of a file or data URI in [`BufferFiles::data`].
#[derive(Debug, Clone, Copy)]
enum Source {
    Bin,
    Owned(usize),
}

/// A file, by identity: its canonical path and, on Unix, device and inode
/// (so that hard links are one file).
type FileKey = (PathBuf, u64, u64);

#[cfg(unix)]
fn file_key(_real: &Path, meta: &std::fs::Metadata) -> FileKey {
    use std::os::unix::fs::MetadataExt as _;
    (PathBuf::new(), meta.dev(), meta.ino())
}

#[cfg(not(unix))]
fn file_key(real: &Path, _meta: &std::fs::Metadata) -> FileKey {
    (real.to_owned(), 0, 0)
}

/// The bytes a percent-decoded URI names, as a path.
#[cfg(unix)]
fn path_of(decoded: &[u8]) -> Option<PathBuf> {
    use std::os::unix::ffi::OsStrExt as _;
    Some(PathBuf::from(std::ffi::OsStr::from_bytes(decoded)))
}

#[cfg(not(unix))]
fn path_of(decoded: &[u8]) -> Option<PathBuf> {
    std::str::from_utf8(decoded).ok().map(PathBuf::from)
}

/// The external and data-URI buffers of one file, each file read once.
struct BufferFiles<'p> {
    /// The folder external files must lie in.
    base: Option<&'p Path>,
    /// `base`, canonical, once needed.
    root: Option<PathBuf>,
    data: Vec<Vec<u8>>,
    seen: HashMap<FileKey, usize>,
    max_file: u64,
}

impl<'p> BufferFiles<'p> {
    fn new(base: Option<&'p Path>) -> Self {
        Self {
            base,
            root: None,
            data: Vec::new(),
            seen: HashMap::new(),
            max_file: Limits::current().max_file_bytes,
        }
    }

    fn source(&mut self, b: &::gltf::Buffer<'_>, blob: Option<&[u8]>) -> Result<Source, MeshError> {
        let i = b.index();
        let (source, len) = match b.source() {
            ::gltf::buffer::Source::Bin => {
                let blob = blob.ok_or_else(|| {
                    parse(format!("buffer {i} refers to the GLB BIN chunk, but the file has none"))
                })?;
                (Source::Bin, blob.len())
            }
            ::gltf::buffer::Source::Uri(uri) => {
                let k = match uri.strip_prefix("data:") {
                    Some(rest) => self.data_uri(i, rest)?,
                    None => self.external(i, uri)?,
                };
                (Source::Owned(k), self.data[k].len())
            }
        };
        if len < b.length() {
            return Err(parse(format!(
                "buffer {i} declares byteLength {} but holds only {len} bytes",
                b.length()
            )));
        }
        Ok(source)
    }

    fn data_uri(&mut self, i: usize, rest: &str) -> Result<usize, MeshError> {
        let (_, payload) = rest
            .split_once(";base64,")
            .ok_or_else(|| unsupported(format!("buffer {i}: data URI without base64 encoding")))?;
        let size = bytes_of(payload.len() / 4, 3);
        Limits::check("max_file_bytes", "bytes of a data URI buffer", size, self.max_file)?;
        let data = base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| parse(format!("buffer {i}: bad base64 data URI: {e}")))?;
        self.data.push(data);
        Ok(self.data.len() - 1)
    }

    /// Read the file a relative URI names, confined to the model's folder.
    fn external(&mut self, i: usize, uri: &str) -> Result<usize, MeshError> {
        let refuse = |why: &str| unsupported(format!("buffer {i}: URI {uri:?} {why}"));
        if uri.contains(':') {
            return Err(refuse("is not a relative file reference (it has a scheme or a drive)"));
        }
        let decoded = uri_decode(uri);
        if decoded.contains(&0) {
            return Err(refuse("holds a NUL byte"));
        }
        if decoded.first().is_some_and(|&c| c == b'/' || c == b'\\') {
            return Err(refuse(
                "is an absolute path; buffers are read from the model's folder only",
            ));
        }
        if decoded.split(|&c| c == b'/' || c == b'\\').any(|part| part == b"..") {
            return Err(refuse("leaves the model's folder through a \"..\" component"));
        }
        let rel = path_of(&decoded)
            .ok_or_else(|| parse(format!("buffer {i}: URI {uri:?} is not UTF-8")))?;
        if rel.has_root() || rel.is_absolute() {
            return Err(refuse(
                "is an absolute path; buffers are read from the model's folder only",
            ));
        }
        let base = self.base.ok_or_else(|| {
            unsupported(format!(
                "buffer {i}: external file {uri:?} but no base directory to read it from"
            ))
        })?;
        let root = match &self.root {
            Some(r) => r.clone(),
            None => {
                let r = base.canonicalize().map_err(|e| io_error(base, &e))?;
                self.root = Some(r.clone());
                r
            }
        };
        let full = root.join(&rel);
        let io = |path: &Path, e: std::io::Error| MeshError::Io {
            path: path.display().to_string(),
            kind: e.kind(),
            message: format!("buffer {i} (URI {uri:?}): {e}"),
        };
        let real = full.canonicalize().map_err(|e| io(&full, e))?;
        if !real.starts_with(&root) {
            return Err(refuse(&format!(
                "resolves outside the model's folder {} (through a symbolic link)",
                root.display()
            )));
        }
        let meta = std::fs::metadata(&real).map_err(|e| io(&real, e))?;
        if !meta.is_file() {
            return Err(refuse(&format!("is not a regular file ({})", file_kind(&meta))));
        }
        let key = file_key(&real, &meta);
        if let Some(&k) = self.seen.get(&key) {
            return Ok(k);
        }
        let data = read_capped(&real, self.max_file, "bytes of a glTF buffer file").map_err(
            |e| match e {
                ReadError::NotRegular(kind) => refuse(&format!("is not a regular file ({kind})")),
                ReadError::Io(e) => io(&real, e),
                ReadError::Limit(l) => MeshError::Limit(l),
            },
        )?;
        self.data.push(data);
        self.seen.insert(key, self.data.len() - 1);
        Ok(self.data.len() - 1)
    }
}

pub(super) fn topology_of(mode: ::gltf::mesh::Mode) -> Option<Topology> {
    use ::gltf::mesh::Mode;
    match mode {
        Mode::Triangles => Some(Topology::TriangleList),
        Mode::TriangleStrip => Some(Topology::TriangleStrip(StripForm::Degenerate)),
        Mode::TriangleFan => Some(Topology::TriangleFan),
        _ => None,
    }
}

/// The most bytes one instance of `prim` decodes to: 12 per position and
/// normal, 8 per texture coordinate, 4 per index — three times as many
/// indices for strips and fans, which a mirroring transform turns into
/// triangle lists. Counted from the accessors, before anything is read.
pub(super) fn primitive_bytes(prim: &::gltf::Primitive<'_>, topology: Topology) -> u64 {
    use ::gltf::Semantic;
    let count = |s: Semantic| prim.get(&s).map_or(0, |a| a.count());
    let vertices = count(Semantic::Positions);
    let indices = prim.indices().map_or(vertices, |a| a.count());
    let per_index = if topology == Topology::TriangleList { 4 } else { 12 };
    bytes_of(vertices, 12)
        .saturating_add(bytes_of(count(Semantic::Normals), 12))
        .saturating_add(bytes_of(count(Semantic::TexCoords(0)), 8))
        .saturating_add(bytes_of(indices, per_index))
}

/// The bytes an accessor reads: `(data, stride)` where element `k` starts at
/// `k * stride`, every element bounds-checked; `None` for an accessor without
/// a buffer view (all zeros).
pub(super) fn accessor_bytes<'b>(
    acc: &::gltf::Accessor<'_>,
    buffers: &[&'b [u8]],
    role: &str,
) -> Result<Option<(&'b [u8], usize)>, MeshError> {
    let i = acc.index();
    let elem = acc.size();
    let count = acc.count();
    let Some(view) = acc.view() else {
        if count > MAX_ZERO_ELEMENTS {
            return Err(parse(format!(
                "accessor {i} ({role}): {count} elements without a buffer view"
            )));
        }
        return Ok(None);
    };
    let v = view.index();
    let b = view.buffer().index();
    let buf: &'b [u8] =
        buffers.get(b).ok_or_else(|| parse(format!("buffer view {v}: no buffer {b}")))?;
    let vstart = view.offset();
    let vend = vstart.checked_add(view.length()).filter(|&e| e <= buf.len()).ok_or_else(|| {
        parse(format!(
            "buffer view {v} (bytes {vstart}, length {}) lies outside buffer {b} ({} bytes)",
            view.length(),
            buf.len()
        ))
    })?;
    let data = &buf[vstart..vend];
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        return Err(parse(format!(
            "accessor {i} ({role}): byteStride {stride} of buffer view {v} is less than the element size {elem}"
        )));
    }
    if count == 0 {
        return Ok(Some((&data[..0], stride)));
    }
    let need = (count - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(elem))
        .and_then(|x| x.checked_add(acc.offset()));
    match need {
        Some(need) if need <= data.len() => Ok(Some((&data[acc.offset()..need], stride))),
        _ => Err(parse(format!(
            "accessor {i} ({role}): {count} elements of {elem} bytes (stride {stride}) from byte {} overrun buffer view {v} ({} bytes)",
            acc.offset(),
            data.len()
        ))),
    }
}

/// Read a float attribute of `N` components (f32, or normalized integers
/// where `allow_normalized`).
pub(super) fn read_floats<const N: usize>(
    acc: &::gltf::Accessor<'_>,
    buffers: &[&[u8]],
    role: &str,
    allow_normalized: bool,
) -> Result<Vec<[f32; N]>, MeshError> {
    use ::gltf::accessor::DataType;
    let i = acc.index();
    if acc.dimensions().multiplicity() != N {
        return Err(parse(format!(
            "accessor {i} ({role}) has type {:?}, expected {N} components",
            acc.dimensions()
        )));
    }
    if acc.sparse().is_some() {
        return Err(unsupported(format!("accessor {i} ({role}) is sparse")));
    }
    let dt = acc.data_type();
    let ok = dt == DataType::F32 || (allow_normalized && acc.normalized() && dt != DataType::U32);
    if !ok {
        return Err(unsupported(format!(
            "accessor {i} ({role}) has component type {dt:?}{} (quantized attributes are not supported)",
            if acc.normalized() { ", normalized" } else { "" }
        )));
    }
    let Some((data, stride)) = accessor_bytes(acc, buffers, role)? else {
        return Ok(vec![[0.0; N]; acc.count()]);
    };
    let cs = dt.size();
    let comp = |b: &[u8]| -> f32 {
        match dt {
            DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            DataType::U8 => f32::from(b[0]) / 255.0,
            DataType::I8 => (f32::from(i8::from_le_bytes([b[0]])) / 127.0).max(-1.0),
            DataType::U16 => f32::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0,
            DataType::I16 => (f32::from(i16::from_le_bytes([b[0], b[1]])) / 32767.0).max(-1.0),
            DataType::U32 => 0.0,
        }
    };
    let mut out = Vec::with_capacity(acc.count());
    for k in 0..acc.count() {
        let e = &data[k * stride..];
        out.push(std::array::from_fn(|c| comp(&e[c * cs..])));
    }
    if let Some(k) = out.iter().position(|a| !a.iter().all(|x| x.is_finite())) {
        return Err(parse(format!(
            "accessor {i} ({role}) element {k} is not finite: {:?}",
            out[k]
        )));
    }
    Ok(out)
}

fn read_indices(acc: &::gltf::Accessor<'_>, buffers: &[&[u8]]) -> Result<Vec<u32>, MeshError> {
    use ::gltf::accessor::{DataType, Dimensions};
    let i = acc.index();
    if acc.dimensions() != Dimensions::Scalar || acc.sparse().is_some() {
        return Err(parse(format!("accessor {i} (indices) must be a dense SCALAR accessor")));
    }
    let dt = acc.data_type();
    if !matches!(dt, DataType::U8 | DataType::U16 | DataType::U32) {
        return Err(parse(format!(
            "accessor {i} (indices) has component type {dt:?}, expected an unsigned integer"
        )));
    }
    let Some((data, stride)) = accessor_bytes(acc, buffers, "indices")? else {
        return Ok(vec![0; acc.count()]);
    };
    Ok((0..acc.count())
        .map(|k| {
            let b = &data[k * stride..];
            match dt {
                DataType::U8 => u32::from(b[0]),
                DataType::U16 => u32::from(u16::from_le_bytes([b[0], b[1]])),
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            }
        })
        .collect())
}

pub(super) fn read_primitive(
    mesh: &::gltf::Mesh<'_>,
    prim: &::gltf::Primitive<'_>,
    topology: Topology,
    buffers: &[&[u8]],
) -> Result<Mesh, MeshError> {
    use ::gltf::Semantic;
    let here = format!("mesh {} primitive {}", mesh.index(), prim.index());
    let pos = prim
        .get(&Semantic::Positions)
        .ok_or_else(|| parse(format!("{here} has no POSITION attribute")))?;
    let positions: Vec<Vec3> =
        read_floats::<3>(&pos, buffers, "POSITION", false)?.into_iter().map(Vec3::from).collect();
    let normals = match prim.get(&Semantic::Normals) {
        Some(a) => {
            read_floats::<3>(&a, buffers, "NORMAL", false)?.into_iter().map(Vec3::from).collect()
        }
        None => Vec::new(),
    };
    let uvs = match prim.get(&Semantic::TexCoords(0)) {
        Some(a) => {
            read_floats::<2>(&a, buffers, "TEXCOORD_0", true)?.into_iter().map(Vec2::from).collect()
        }
        None => Vec::new(),
    };
    let indices = match prim.indices() {
        Some(a) => read_indices(&a, buffers)?,
        None => {
            let n = u32::try_from(positions.len()).map_err(|_| {
                unsupported(format!(
                    "{here}: {} vertices without indices (at most 2³² − 1)",
                    positions.len()
                ))
            })?;
            (0..n).collect()
        }
    };
    let m = Mesh { positions, normals, uvs, tangents: Vec::new(), indices, topology };
    m.validate().map_err(|e| parse(format!("{here}: {e}")))?;
    Ok(m)
}
