//! Mesh export and import: glTF 2.0 (`.glb`, `.gltf` + `.bin`), Wavefront
//! OBJ and STL (binary and ASCII) — the one exporter and importer per format.
//!
//! Exporters take a [`Scene`]: named [`Node`]s, each a [`Mesh`], a transform,
//! a basic PBR [`Material`] and, optionally, a [`MorphAnimation`] (the mesh's
//! vertices baked frame by frame, written to glTF as morph targets) or a
//! [`SkinBinding`] (a [`Skeleton`](crate::anim::Skeleton), skin weights,
//! inverse bind matrices and [`Clip`](crate::anim::Clip)s, written to glTF
//! as joint nodes, a skin and skeletal animations, glTF 2.0 §3.7.3 and
//! §3.11).
//! Importers answer plain [`Mesh`]es (one per OBJ object, STL solid or glTF
//! primitive instance), so that external models can be collided with;
//! [`read_gltf_animated`] answers each glTF mesh with its morph animation,
//! [`read_gltf_skinned`] ([`load_skinned`]) each skinned glTF mesh with its
//! skeleton, weights, inverse bind matrices and clips ([`SkinnedMesh`]).
//! Every reader takes untrusted bytes: it answers a
//! [`MeshError::Parse`] naming the line, accessor or buffer at fault, and
//! never panics.
//!
//! | format | writes | reads |
//! | --- | --- | --- |
//! | glTF 2.0 | positions (with min/max), unit normals, `TEXCOORD_0`, `u16`/`u32` indices, a metallic-roughness material per node, node names and TRS transforms; morph animations as position (and normal) morph targets with a `LINEAR` weights animation; skins as joint nodes, a skin with inverse bind matrices, `JOINTS_0`/`WEIGHTS_0` (top four influences) and one animation per clip | triangle, strip and fan primitives of the default scene with their world transforms; `f32` or normalized-integer texture coordinates; with [`read_gltf_animated`], `LINEAR` morph-weights animations evaluated into frames; with [`read_gltf_skinned`], skins (joints, inverse bind matrices, `JOINTS_n`/`WEIGHTS_n` of every allowed component type) and their `STEP`/`LINEAR`/`CUBICSPLINE` translation, rotation and scale clips |
//! | OBJ | `o` per node, `v`/`vt`/`vn`, `f v/vt/vn`, in world space (an animated node's mesh, its frame 0) | `v`, `vt`, `vn`, `f` in all four forms, negative indices, polygons fan-triangulated, one mesh per `o` |
//! | STL | binary or ASCII facets with face normals, in world space (an animated node's mesh, its frame 0) | binary (detected by its size, `84 + 50·n`) and ASCII; identical corners welded |
//!
//! Strips and fans are written as triangle lists ([`Mesh::to_triangle_list`]):
//! glTF has no primitive restart, OBJ and STL have no strips. Texture
//! coordinates are written as they are (no V flip) in every format.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so OBJ and
//! ASCII STL files read back to the very same `f32`s, as binary STL and glTF do.
//!
//! ```
//! use armature::io::{self, Scene};
//! use armature::mesh::{tessellate, Mesh, TessellationOptions};
//! let sphere = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Z, 1.0)?;
//! let mut mesh = Mesh::new();
//! tessellate(&sphere, &TessellationOptions::uniform(16, 8), &mut mesh)?;
//! let scene = Scene::single("sphere", mesh.clone());
//!
//! let mut glb = Vec::new();
//! io::write_glb(&scene, &mut glb)?;
//! let back = io::read_gltf(&glb, None)?;
//! assert_eq!(back[0].positions, mesh.positions);
//!
//! let mut obj = Vec::new();
//! io::write_obj(&scene, &mut obj)?;
//! assert_eq!(io::read_obj(&obj)?[0].positions.len(), mesh.positions.len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Untrusted files
//!
//! Every reader bounds what a file can make it do by the
//! [`Limits`] in force:
//!
//! * [`load`] and [`read_file`] read regular files only (not a FIFO, a
//!   device or a directory), at most [`Limits::max_file_bytes`] of them;
//! * the vertex and index data a reader decodes, summed over every mesh and
//!   instance, is checked against [`Limits::max_decoded_bytes`] before it is
//!   allocated ([`MeshError::Limit`]);
//! * [`read_gltf_skinned`] checks a skin's joint count against
//!   [`Limits::max_joints`] and every channel's key count against
//!   [`Limits::max_keys`] before reading them, and counts the inverse bind
//!   matrices, weights and keys into the same decoded bytes;
//! * [`read_gltf_animated`] checks a morph animation's keyframe count
//!   against [`Limits::max_morph_frames`] and counts its targets, times,
//!   weights, frames and blending work into the same decoded bytes;
//! * a glTF file's external buffers are read from the model's folder only:
//!   absolute paths, `..` components (also percent-encoded) and anything
//!   that resolves outside the folder, through symbolic links too, are
//!   refused with an error naming the URI. Images are never read.
//!
//! [`save`] writes through [`write_file`], which replaces the file by
//! renaming a finished temporary file over it, so that a symbolic link
//! planted at the name is replaced, never followed.
//!
//! [`Limits::max_file_bytes`]: crate::limits::Limits::max_file_bytes
//! [`Limits::max_decoded_bytes`]: crate::limits::Limits::max_decoded_bytes
//! [`Limits::max_morph_frames`]: crate::limits::Limits::max_morph_frames
//! [`Limits::max_joints`]: crate::limits::Limits::max_joints
//! [`Limits::max_keys`]: crate::limits::Limits::max_keys

// Sizes and counts come from untrusted files: convert them with checks.
#![warn(clippy::cast_possible_truncation)]

use crate::error::{MeshError, ParameterError};
use crate::limits::{LimitError, Limits};
use crate::mesh::Mesh;
use glam::{Mat3, Mat4, Vec3};
use std::io::{Read as _, Write as _};
use std::path::Path;

mod gltf;
mod morph;
mod obj;
mod skin;
mod stl;

pub use self::gltf::{
    gltf_buffer_path, read_gltf, read_gltf_animated, write_glb, write_gltf, write_gltf_embedded,
};
pub use morph::MorphAnimation;
pub use obj::{read_obj, write_obj};
pub use skin::{read_gltf_skinned, SkinBinding, SkinnedMesh};
pub use stl::{read_stl, write_stl_ascii, write_stl_binary};

/// A basic metallic-roughness material (glTF's core PBR model).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name written to glTF (empty: none).
    pub name: String,
    /// Linear RGBA base colour, each in `[0, 1]`.
    pub base_color: [f32; 4],
    /// Metalness in `[0, 1]`.
    pub metallic: f32,
    /// Perceptual roughness in `[0, 1]`.
    pub roughness: f32,
    /// Whether back faces are shaded too (glTF `doubleSided`).
    pub double_sided: bool,
}

impl Default for Material {
    /// A light grey dielectric: base colour 0.8, metallic 0, roughness 0.5, single-sided.
    fn default() -> Self {
        Self {
            name: String::new(),
            base_color: [0.8, 0.8, 0.8, 1.0],
            metallic: 0.0,
            roughness: 0.5,
            double_sided: false,
        }
    }
}

/// One named mesh placed in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Node (and mesh, OBJ object, STL solid) name.
    pub name: String,
    /// The geometry, in the node's local frame.
    pub mesh: Mesh,
    /// Local-to-world transform. It must be translation · rotation · scale
    /// (no shear), as glTF requires.
    pub transform: Mat4,
    /// The material.
    pub material: Material,
    /// The mesh's vertices baked over time (frame 0 is [`mesh`](Self::mesh)),
    /// written to glTF as morph targets; `None` for a still mesh.
    pub morph_animation: Option<MorphAnimation>,
    /// The skeleton that deforms the mesh, with its weights, inverse bind
    /// matrices and clips (glTF 2.0 §3.7.3 "Skins"); `None` for a mesh
    /// without a skin. A skinned node's transform must be the identity (glTF
    /// ignores it) and it cannot have a morph animation too.
    pub skin: Option<SkinBinding>,
}

impl Node {
    /// A node with the identity transform and the default material.
    #[must_use]
    pub fn new(name: impl Into<String>, mesh: Mesh) -> Self {
        Self {
            name: name.into(),
            mesh,
            transform: Mat4::IDENTITY,
            material: Material::default(),
            morph_animation: None,
            skin: None,
        }
    }

    /// Set the transform.
    #[must_use]
    pub fn with_transform(mut self, transform: Mat4) -> Self {
        self.transform = transform;
        self
    }

    /// Set the material.
    #[must_use]
    pub fn with_material(mut self, material: Material) -> Self {
        self.material = material;
        self
    }

    /// Animate the mesh: `animation`'s frame 0 must be the node's mesh
    /// (checked when the scene is written, [`MorphAnimation::validate`]).
    #[must_use]
    pub fn with_morph_animation(mut self, animation: MorphAnimation) -> Self {
        self.morph_animation = Some(animation);
        self
    }

    /// Bind the mesh to a skeleton: `skin`'s weights must be one set per
    /// vertex of the node's mesh (checked when the scene is written,
    /// [`SkinBinding::validate`]). The glTF writers write the skeleton's
    /// joints, the skin and its clips (see [`SkinBinding`]).
    #[must_use]
    pub fn with_skin(mut self, skin: SkinBinding) -> Self {
        self.skin = Some(skin);
        self
    }

    /// The mesh as a triangle list in world space (positions exact when the
    /// transform is the identity; normals by the inverse transpose).
    #[must_use]
    pub fn world_mesh(&self) -> Mesh {
        let mut m = self.mesh.to_triangle_list();
        transform_mesh(&mut m, &self.transform);
        m
    }
}

/// What the exporters write: several meshes on named nodes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// The nodes, in file order.
    pub nodes: Vec<Node>,
}

impl Scene {
    /// An empty scene.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// A scene of one mesh with the identity transform and the default material.
    #[must_use]
    pub fn single(name: impl Into<String>, mesh: Mesh) -> Self {
        Self { nodes: vec![Node::new(name, mesh)] }
    }

    /// Add a node.
    #[must_use]
    pub fn with_node(mut self, node: Node) -> Self {
        self.nodes.push(node);
        self
    }

    /// Check every mesh ([`Mesh::validate`]), transform (finite) and morph
    /// animation ([`MorphAnimation::validate`]).
    pub(crate) fn validate(&self) -> Result<(), MeshError> {
        for (k, node) in self.nodes.iter().enumerate() {
            let bad = |source: MeshError| MeshError::InvalidNode {
                index: k,
                name: node.name.clone(),
                source: Box::new(source),
            };
            node.mesh.validate().map_err(bad)?;
            if !node.transform.is_finite() {
                let value = node.transform.to_cols_array().map(f64::from);
                return Err(bad(ParameterError::Vector {
                    name: "transform",
                    expected: "finite",
                    value: value.to_vec(),
                }
                .into()));
            }
            if let Some(anim) = &node.morph_animation {
                anim.validate(&node.mesh).map_err(bad)?;
            }
            if let Some(skin) = &node.skin {
                if node.morph_animation.is_some() {
                    return Err(bad(MeshError::Unsupported {
                        format: "scene",
                        what: "a node with both a skin and a morph animation".into(),
                    }));
                }
                if node.transform != Mat4::IDENTITY {
                    return Err(bad(ParameterError::Vector {
                        name: "transform",
                        expected: "the identity for a skinned node (glTF ignores its transform; \
                                   move the skeleton's roots instead)",
                        value: node.transform.to_cols_array().map(f64::from).to_vec(),
                    }
                    .into()));
                }
                skin.validate(node.mesh.positions.len()).map_err(bad)?;
            }
        }
        Ok(())
    }
}

/// Apply `t` to a mesh in place: points, and normals by the inverse
/// transpose (renormalised). The identity leaves it untouched, bit for bit.
pub(crate) fn transform_mesh(m: &mut Mesh, t: &Mat4) {
    if *t == Mat4::IDENTITY {
        return;
    }
    transform_points(&mut m.positions, t);
    transform_normals(&mut m.normals, t);
    for v in &mut m.tangents {
        let xyz = (Mat3::from_mat4(*t) * v.truncate()).normalize_or_zero();
        *v = xyz.extend(v.w);
    }
    if t.determinant() < 0.0 {
        if m.topology != crate::mesh::Topology::TriangleList {
            *m = m.to_triangle_list();
        }
        for tri in m.indices.chunks_exact_mut(3) {
            tri.swap(1, 2);
        }
    }
}

/// Apply `t` to points in place.
pub(crate) fn transform_points(points: &mut [Vec3], t: &Mat4) {
    for p in points {
        *p = t.transform_point3(*p);
    }
}

/// Apply `t` to normals in place: by the inverse transpose, renormalised
/// (as [`transform_mesh`] does).
pub(crate) fn transform_normals(normals: &mut [Vec3], t: &Mat4) {
    let n = Mat3::from_mat4(*t).inverse().transpose();
    for v in normals {
        *v = (n * *v).normalize_or_zero();
    }
}

/// The error of reading or writing `path`, keeping the operating system's kind.
pub(crate) fn io_error(path: &Path, e: &std::io::Error) -> MeshError {
    MeshError::Io { path: path.display().to_string(), kind: e.kind(), message: e.to_string() }
}

/// The error for a write to a caller's writer.
pub(crate) fn write_error(e: &std::io::Error) -> MeshError {
    MeshError::Io { path: "<writer>".into(), kind: e.kind(), message: e.to_string() }
}

/// The running total of the bytes a reader decodes (vertex attributes and
/// indices, over every mesh and instance), checked against
/// [`Limits::max_decoded_bytes`] before each allocation.
#[derive(Debug)]
pub(crate) struct Decoded {
    used: u64,
    max: u64,
}

impl Decoded {
    /// A budget of the calling thread's [`Limits::max_decoded_bytes`].
    pub(crate) fn new() -> Self {
        Self { used: 0, max: Limits::current().max_decoded_bytes }
    }

    /// Count `bytes` more (saturating); `Err` once the total passes the limit.
    pub(crate) fn take(&mut self, bytes: u64) -> Result<(), LimitError> {
        self.used = self.used.saturating_add(bytes);
        Limits::check("max_decoded_bytes", "decoded vertex and index bytes", self.used, self.max)
    }
}

/// Bytes of `n` items of `size` bytes, saturating.
pub(crate) fn bytes_of(n: usize, size: u64) -> u64 {
    u64::try_from(n).unwrap_or(u64::MAX).saturating_mul(size)
}

/// What a file that is not a regular file is, for messages.
fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Why [`read_capped`] refused a file.
#[derive(Debug)]
pub(crate) enum ReadError {
    /// The file system's error.
    Io(std::io::Error),
    /// Not a regular file: what it is.
    NotRegular(&'static str),
    /// Longer than the limit.
    Limit(LimitError),
}

impl ReadError {
    /// The error of reading `path` (named in the message).
    pub(crate) fn into_mesh_error(self, path: &Path) -> MeshError {
        match self {
            ReadError::Io(e) => io_error(path, &e),
            ReadError::NotRegular(kind) => MeshError::Io {
                path: path.display().to_string(),
                kind: std::io::ErrorKind::InvalidInput,
                message: format!("not a regular file ({kind}); only regular files are read"),
            },
            ReadError::Limit(e) => MeshError::Limit(e),
        }
    }
}

/// Read the regular file at `path`, at most `max` bytes (`what` names them
/// in the [`LimitError`]). The size is checked before reading, and the read
/// stops at `max + 1` bytes, so that a file whose size the file system does
/// not know cannot run on; FIFOs, devices and directories are refused before
/// they are opened, and the opened file is checked again.
pub(crate) fn read_capped(path: &Path, max: u64, what: &'static str) -> Result<Vec<u8>, ReadError> {
    let meta = std::fs::metadata(path).map_err(ReadError::Io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular(file_kind(&meta)));
    }
    Limits::check("max_file_bytes", what, meta.len(), max).map_err(ReadError::Limit)?;
    let file = std::fs::File::open(path).map_err(ReadError::Io)?;
    let opened = file.metadata().map_err(ReadError::Io)?;
    if !opened.is_file() {
        return Err(ReadError::NotRegular(file_kind(&opened)));
    }
    let mut bytes = Vec::with_capacity(usize::try_from(opened.len().min(max)).unwrap_or(0));
    file.take(max.saturating_add(1)).read_to_end(&mut bytes).map_err(ReadError::Io)?;
    Limits::check("max_file_bytes", what, bytes_of(bytes.len(), 1), max)
        .map_err(ReadError::Limit)?;
    Ok(bytes)
}

/// Read the regular file at `path` whole, at most
/// [`Limits::max_file_bytes`](crate::limits::Limits::max_file_bytes) bytes:
/// what [`load`] reads a model with, for programs that read their own
/// inputs under the same policy.
///
/// ```
/// use armature::limits::Limits;
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("ten.bin");
/// std::fs::write(&path, [7u8; 10])?;
/// assert_eq!(armature::io::read_file(&path)?.len(), 10);
/// let mut small = Limits::DEFAULT;
/// small.max_file_bytes = 4;
/// let e = small.scope(|| armature::io::read_file(&path)).unwrap_err();
/// assert!(e.to_string().contains("max_file_bytes = 4"), "{e}");
/// let e = armature::io::read_file(dir.path()).unwrap_err();
/// assert!(e.to_string().contains("not a regular file (a directory)"), "{e}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`MeshError::Io`] naming the file when it cannot be read or is not a
/// regular file, [`MeshError::Limit`] when it is longer than the limit.
pub fn read_file(path: impl AsRef<Path>) -> Result<Vec<u8>, MeshError> {
    let path = path.as_ref();
    read_capped(path, Limits::current().max_file_bytes, "file bytes")
        .map_err(|e| e.into_mesh_error(path))
}

/// Write `bytes` to `path` by writing a temporary file in the same folder
/// and renaming it over `path`. Readers see the old file or the new one,
/// never half of one, and a symbolic link at `path` is replaced by the new
/// file rather than followed (the link's target is left as it was).
///
/// ```
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("a.txt");
/// armature::io::write_file(&path, b"one")?;
/// armature::io::write_file(&path, b"two")?;
/// assert_eq!(std::fs::read(&path)?, b"two");
/// assert_eq!(std::fs::read_dir(dir.path())?.count(), 1, "no temporary file is left");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// The file system's error when the temporary file cannot be created or
/// written, or the rename fails (the temporary file is then removed);
/// [`std::io::ErrorKind::InvalidInput`] when `path` has no file name.
pub fn write_file(path: impl AsRef<Path>, bytes: &[u8]) -> std::io::Result<()> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let path = path.as_ref();
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "the path names no file")
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tries = 0;
    let (tmp, mut file) = loop {
        tries += 1;
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".{}-{n}.tmp", std::process::id()));
        let tmp = dir.join(tmp_name);
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => break (tmp, f),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && tries < 1000 => {}
            Err(e) => return Err(e),
        }
    };
    let written = file
        .write_all(bytes)
        .and_then(|()| file.flush())
        .and_then(|()| std::fs::rename(&tmp, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

fn extension(path: &Path) -> Result<String, MeshError> {
    path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).ok_or_else(|| {
        MeshError::Unsupported {
            format: "file",
            what: format!("{}: no extension (expected .glb, .gltf, .obj or .stl)", path.display()),
        }
    })
}

/// Write `scene` to `path`, the format chosen by its extension: `.glb`,
/// `.gltf` (with its buffer in [`gltf_buffer_path`] beside it), `.obj` or
/// `.stl` (binary). Each file is replaced whole through [`write_file`].
///
/// ```
/// let dir = tempfile::tempdir()?;
/// let mesh = armature::mesh::Mesh {
///     positions: vec![glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y],
///     indices: vec![0, 1, 2],
///     ..Default::default()
/// };
/// let path = dir.path().join("triangle.stl");
/// armature::io::save(&path, &armature::io::Scene::single("triangle", mesh.clone()))?;
/// assert_eq!(armature::io::load(&path)?[0].positions, mesh.positions);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`MeshError::Unsupported`] for another extension, [`MeshError::Io`] when
/// the file cannot be written, and the errors of the format's writer.
pub fn save(path: impl AsRef<Path>, scene: &Scene) -> Result<(), MeshError> {
    let path = path.as_ref();
    let ext = extension(path)?;
    if ext == "gltf" {
        return write_gltf(scene, path).map(|_| ());
    }
    let mut bytes = Vec::new();
    match ext.as_str() {
        "glb" => write_glb(scene, &mut bytes)?,
        "obj" => write_obj(scene, &mut bytes)?,
        "stl" => write_stl_binary(scene, &mut bytes)?,
        _ => {
            return Err(MeshError::Unsupported {
                format: "file",
                what: format!(
                    "{}: unknown extension .{ext} (expected .glb, .gltf, .obj or .stl)",
                    path.display()
                ),
            })
        }
    }
    write_file(path, &bytes).map_err(|e| io_error(path, &e))
}

/// Read the meshes of the file at `path`, the format chosen by its extension
/// (`.glb`, `.gltf`, `.obj`, `.stl`). The file is read by [`read_file`]
/// (a regular file of at most `max_file_bytes`). A glTF file's external
/// buffers are read from its folder, and only from there (see
/// [`read_gltf`]).
///
/// # Errors
/// [`MeshError::Unsupported`] for another extension or a refused buffer
/// URI, [`MeshError::Io`] when the file cannot be read or is not a regular
/// file, [`MeshError::Parse`] for malformed content, [`MeshError::Limit`]
/// for a file or decoded data over the limits in force.
pub fn load(path: impl AsRef<Path>) -> Result<Vec<Mesh>, MeshError> {
    let path = path.as_ref();
    let ext = extension(path)?;
    let read = || read_file(path);
    match ext.as_str() {
        "glb" | "gltf" => {
            let folder = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            read_gltf(&read()?, Some(folder))
        }
        "obj" => read_obj(&read()?),
        "stl" => read_stl(&read()?),
        _ => Err(MeshError::Unsupported {
            format: "file",
            what: format!(
                "{}: unknown extension .{ext} (expected .glb, .gltf, .obj or .stl)",
                path.display()
            ),
        }),
    }
}

/// Read the meshes of the file at `path` as [`load`] does, each with its
/// morph animation: for `.glb` and `.gltf` files those
/// [`read_gltf_animated`] reads, for OBJ and STL (which have no animation)
/// every mesh with `None`.
///
/// ```
/// use armature::io::{self, MorphAnimation, Node, Scene};
/// let dir = tempfile::tempdir()?;
/// let mesh = armature::mesh::Mesh {
///     positions: vec![glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y],
///     indices: vec![0, 1, 2],
///     ..Default::default()
/// };
/// let mut moved = mesh.clone();
/// moved.positions[0].z = 1.0;
/// let anim = MorphAnimation::new("rise").with_frame(0.0, &mesh).with_frame(0.5, &moved);
/// let scene = Scene::new().with_node(Node::new("t", mesh).with_morph_animation(anim.clone()));
/// let path = dir.path().join("rise.gltf");
/// io::save(&path, &scene)?;
/// let back = io::load_animated(&path)?;
/// assert_eq!(back[0].1.as_ref(), Some(&anim));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// As [`load`] and [`read_gltf_animated`].
pub fn load_animated(
    path: impl AsRef<Path>,
) -> Result<Vec<(Mesh, Option<MorphAnimation>)>, MeshError> {
    let path = path.as_ref();
    match extension(path)?.as_str() {
        "glb" | "gltf" => {
            let folder = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            read_gltf_animated(&read_file(path)?, Some(folder))
        }
        _ => Ok(load(path)?.into_iter().map(|m| (m, None)).collect()),
    }
}

/// Read the skinned meshes of the `.glb` or `.gltf` file at `path` with
/// [`read_gltf_skinned`] (its external buffers from its folder only); other
/// formats have no skins: [`MeshError::Unsupported`].
///
/// ```
/// use armature::anim::{Joint, Skeleton, SkinWeights};
/// use armature::io::{self, Node, Scene, SkinBinding};
/// let dir = tempfile::tempdir()?;
/// let mesh = armature::mesh::Mesh {
///     positions: vec![glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y],
///     indices: vec![0, 1, 2],
///     ..Default::default()
/// };
/// let skeleton = Skeleton::new(vec![Joint::new("root", None, glam::Vec3::Z)])?;
/// let skin = SkinBinding::new(skeleton, SkinWeights::rigid(&[0, 0, 0], 1)?)?;
/// let path = dir.path().join("rigid.gltf");
/// io::save(&path, &Scene::new().with_node(Node::new("t", mesh).with_skin(skin.clone())))?;
/// assert_eq!(io::load_skinned(&path)?[0].skin, skin);
/// assert!(io::load_skinned(dir.path().join("rigid.obj")).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// As [`load`] and [`read_gltf_skinned`].
pub fn load_skinned(path: impl AsRef<Path>) -> Result<Vec<SkinnedMesh>, MeshError> {
    let path = path.as_ref();
    match extension(path)?.as_str() {
        "glb" | "gltf" => {
            let folder = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            read_gltf_skinned(&read_file(path)?, Some(folder))
        }
        ext => Err(MeshError::Unsupported {
            format: "file",
            what: format!("{}: .{ext} files have no skins (only glTF has)", path.display()),
        }),
    }
}
