//! Skins and skeletal animation in glTF 2.0 (§3.7.3 "Skins", §3.11
//! "Animations"): the skeleton, skin weights, inverse bind matrices and
//! clips a [`Node`](super::Node) carries, how they are written, and how
//! they are read back from a file ([`read_gltf_skinned`]).

use super::gltf::{
    accessor, f32_bytes, parse, push_view, read_floats, read_primitive, topology_of, unsupported,
    with_document,
};
use super::{bytes_of, Decoded};
use crate::anim::{Clip, Interpolation, JointTracks, Skeleton, SkinWeights, Track, Transform};
use crate::error::{MeshError, RigError};
use crate::limits::Limits;
use crate::mesh::Mesh;
use glam::{Mat4, Quat, Vec3, Vec4};
use gltf_json as json;
use json::validation::Checked::Valid;
use std::collections::HashMap;
use std::path::Path;

/// A mesh bound to a skeleton: what a skinned [`Node`](super::Node)
/// carries, and what [`read_gltf_skinned`] answers with each mesh.
///
/// A vertex `p` of the mesh (in the bind space of the skin) is moved by
/// linear blend skinning, `Σᵢ wᵢ · Mᵢ · IBMᵢ · p`, where `Mᵢ` is joint
/// `i`'s model matrix in the current pose
/// ([`Skeleton::model_matrices`]) and `IBMᵢ` its inverse bind matrix
/// (glTF 2.0 §3.7.3.3 "Joint Hierarchy", §3.7.3.2 "Skinned Mesh
/// Attributes"). When the mesh was bound in the skeleton's rest pose the
/// inverse bind matrices are [`Skeleton::inverse_bind_matrices`], and the
/// rest pose leaves the mesh where it is.
///
/// # In glTF
///
/// The glTF writers write the skeleton as a hierarchy of joint nodes (each
/// with its rest transform as `translation`, `rotation`, `scale`, and its
/// children), the skeleton's roots as roots of the scene, the mesh node (at
/// the identity and a root of the scene, as the specification ignores a
/// skinned mesh node's transform) with its `skin`, the skin's `joints` in
/// skeleton order, its `inverseBindMatrices` (a `MAT4` float accessor, each
/// matrix's last row written exactly `0 0 0 1` as the specification requires
/// of an affine matrix) and,
/// for a skeleton of one root, its `skeleton`. The mesh gets `JOINTS_0`
/// (`UNSIGNED_BYTE` for fewer than 256 joints, else `UNSIGNED_SHORT`) and
/// `WEIGHTS_0` (`FLOAT`): each vertex's four largest influences
/// ([`SkinWeights::top4`]), renormalised in `f32` so that they sum to 1.
/// Each [`Clip`] is one glTF animation of the clip's name with a
/// `translation`, `rotation` or `scale` channel per track, its sampler's
/// interpolation `STEP`, `LINEAR` or `CUBICSPLINE` as the track's, its
/// input the key times (with the `min` and `max` the specification
/// requires) and its output the values (in-tangent, value, out-tangent per
/// key for `CUBICSPLINE`).
///
/// A node cannot have both a skin and a [`MorphAnimation`](super::MorphAnimation)
/// (the scene is refused with [`MeshError::InvalidNode`]). OBJ and STL
/// writers write the mesh in its bind pose.
///
/// ```
/// use armature::anim::{Clip, Interpolation, Joint, JointTracks, Skeleton, SkinWeights, Track};
/// use armature::io::{self, Node, Scene, SkinBinding};
/// use armature::mesh::Mesh;
/// use glam::{Quat, Vec3};
/// let skeleton = Skeleton::new(vec![
///     Joint::new("root", None, Vec3::ZERO),
///     Joint::new("tip", Some(0), Vec3::Y),
/// ])?;
/// let mesh = Mesh {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
///     indices: vec![0, 1, 2],
///     ..Mesh::default()
/// };
/// let weights = SkinWeights::new(&[vec![(0, 1.0)], vec![(0, 1.0)], vec![(0, 0.5), (1, 0.5)]], 2)?;
/// let mut bend = JointTracks::new(1);
/// bend.rotation = Some(Track::new(
///     "bend",
///     vec![0.0, 1.0],
///     vec![Quat::IDENTITY, Quat::from_rotation_z(1.0)],
///     Interpolation::Linear,
/// )?);
/// let clip = Clip::new("bend", &skeleton, vec![bend])?;
/// let skin = SkinBinding::new(skeleton, weights)?.with_clip(clip)?;
/// let scene = Scene::new().with_node(Node::new("finger", mesh).with_skin(skin.clone()));
/// let mut glb = Vec::new();
/// io::write_glb(&scene, &mut glb)?;
/// let back = io::read_gltf_skinned(&glb, None)?;
/// assert_eq!(back[0].skin.skeleton, skin.skeleton);
/// assert_eq!(back[0].skin.clips, skin.clips);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SkinBinding {
    /// The skeleton (its rest pose is written as the joint nodes' transforms).
    pub skeleton: Skeleton,
    /// One weight set per vertex of the node's mesh.
    pub weights: SkinWeights,
    /// One inverse bind matrix per joint, in skeleton order: the inverse of
    /// the joint's model matrix when the mesh was bound (affine, invertible).
    pub inverse_bind: Vec<Mat4>,
    /// The skeleton's clips, one glTF animation each.
    pub clips: Vec<Clip>,
}

/// A skinned mesh read from a glTF file by [`read_gltf_skinned`]: the mesh
/// in the bind space of its skin (the skinned node's own transform is
/// ignored, as glTF 2.0 §3.7.3 specifies) and its skin.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinnedMesh {
    /// The name of the node that instances the mesh (empty when it has none).
    pub name: String,
    /// The geometry, as the file stores it (the bind shape).
    pub mesh: Mesh,
    /// The skeleton, weights, inverse bind matrices and clips.
    pub skin: SkinBinding,
}

/// Most |det| below which an inverse bind matrix is taken as singular.
const SINGULAR: f32 = 1e-12;

impl SkinBinding {
    /// A skin bound in the skeleton's rest pose
    /// ([`Skeleton::inverse_bind_matrices`]), without clips.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] when a weight names a joint past the
    /// skeleton's end; [`RigError::NotFinite`] when the rest pose has no
    /// finite, invertible model matrices.
    pub fn new(skeleton: Skeleton, weights: SkinWeights) -> Result<Self, RigError> {
        let inverse_bind = skeleton.inverse_bind_matrices();
        let skin = Self { skeleton, weights, inverse_bind, clips: Vec::new() };
        skin.check_weights()?;
        skin.check_inverse_bind()?;
        Ok(skin)
    }

    /// Replace the inverse bind matrices (a mesh bound in another pose than
    /// the rest pose).
    ///
    /// # Errors
    /// [`RigError::Count`] unless there is one per joint;
    /// [`RigError::NotFinite`] for a matrix that is not finite, not affine
    /// (last row `0 0 0 1`) or not invertible, naming the joint.
    pub fn with_inverse_bind(mut self, inverse_bind: Vec<Mat4>) -> Result<Self, RigError> {
        self.inverse_bind = inverse_bind;
        self.check_inverse_bind()?;
        Ok(self)
    }

    /// Add a clip of the skeleton.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] when a track is for a joint past the
    /// skeleton's end (a clip of another skeleton).
    pub fn with_clip(mut self, clip: Clip) -> Result<Self, RigError> {
        check_clip(&self.skeleton, &clip)?;
        self.clips.push(clip);
        Ok(self)
    }

    fn check_weights(&self) -> Result<(), RigError> {
        let count = self.skeleton.len();
        for v in 0..self.weights.len() {
            if let Some(i) = self.weights.influences(v).iter().find(|i| i.joint as usize >= count) {
                return Err(RigError::JointIndex {
                    field: format!("skin weights of vertex {v}"),
                    index: i.joint as usize,
                    count,
                });
            }
        }
        Ok(())
    }

    fn check_inverse_bind(&self) -> Result<(), RigError> {
        let n = self.skeleton.len();
        if self.inverse_bind.len() != n {
            return Err(RigError::Count {
                field: "inverse bind matrices".into(),
                expected: n,
                got: self.inverse_bind.len(),
            });
        }
        for (j, m) in self.inverse_bind.iter().enumerate() {
            let affine = (m.row(3) - Vec4::W).abs().max_element() <= 1e-6;
            let det = m.determinant();
            if !(m.is_finite() && affine && det.abs() > SINGULAR && det.is_finite()) {
                return Err(RigError::NotFinite {
                    field: format!(
                        "inverse bind matrix of joint {:?} (finite, affine and invertible)",
                        self.skeleton.name(j)
                    ),
                    value: m.to_cols_array().to_vec(),
                });
            }
        }
        Ok(())
    }

    /// Check the skin against the mesh of `vertices` vertices it is bound to:
    /// one weight set per vertex, weights naming joints of the skeleton,
    /// inverse bind matrices as [`with_inverse_bind`](Self::with_inverse_bind)
    /// wants, clips of the skeleton, and the bytes the glTF writer stores
    /// within [`Limits::max_decoded_bytes`].
    ///
    /// # Errors
    /// [`MeshError::Rig`] naming what is wrong, [`MeshError::Limit`].
    pub fn validate(&self, vertices: usize) -> Result<(), MeshError> {
        if self.weights.len() != vertices {
            return Err(RigError::Count {
                field: "skin weight sets (one per vertex)".into(),
                expected: vertices,
                got: self.weights.len(),
            }
            .into());
        }
        self.check_weights()?;
        self.check_inverse_bind()?;
        for clip in &self.clips {
            check_clip(&self.skeleton, clip)?;
        }
        Limits::check(
            "max_decoded_bytes",
            "skin bytes (joints, weights, inverse bind matrices and clip keys)",
            self.bytes(),
            Limits::current().max_decoded_bytes,
        )?;
        Ok(())
    }

    /// The bytes the glTF writer stores for this skin: `JOINTS_0` and
    /// `WEIGHTS_0`, the inverse bind matrices, each track's times and values
    /// (saturating).
    fn bytes(&self) -> u64 {
        let per_joint = if self.skeleton.len() < 256 { 4 } else { 8 };
        let mut total = bytes_of(self.weights.len(), per_joint + 16)
            .saturating_add(bytes_of(self.skeleton.len(), 64));
        for clip in &self.clips {
            for t in clip.tracks() {
                let mut add = |times: usize, values: usize, size: u64| {
                    total = total
                        .saturating_add(bytes_of(times, 4))
                        .saturating_add(bytes_of(values, size));
                };
                if let Some(x) = &t.translation {
                    add(x.times().len(), x.values().len(), 12);
                }
                if let Some(x) = &t.rotation {
                    add(x.times().len(), x.values().len(), 16);
                }
                if let Some(x) = &t.scale {
                    add(x.times().len(), x.values().len(), 12);
                }
            }
        }
        total
    }
}

fn check_clip(skeleton: &Skeleton, clip: &Clip) -> Result<(), RigError> {
    for (k, t) in clip.tracks().iter().enumerate() {
        if t.joint >= skeleton.len() {
            return Err(RigError::JointIndex {
                field: format!("clip {:?} tracks[{k}].joint", clip.name),
                index: t.joint,
                count: skeleton.len(),
            });
        }
    }
    Ok(())
}

// ---------------------------------------------------------------- export

/// `w` renormalised in `f32` to sum to 1 as a reader sums it (in order):
/// the largest weight takes what the others leave.
fn renormalised(w: [f32; 4]) -> [f32; 4] {
    let sum: f32 = w.iter().sum();
    if !(sum > 0.0) {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let mut out = w.map(|x| x / sum);
    out[0] = 1.0 - (out[1] + out[2] + out[3]);
    out
}

/// Write the joint nodes of `skin` (returning the roots, for the scene, and
/// every joint's node), in skeleton order.
pub(super) fn push_joints(
    root: &mut json::Root,
    skin: &SkinBinding,
) -> (Vec<json::Index<json::Node>>, Vec<json::Index<json::Node>>) {
    let s = &skin.skeleton;
    let base = u32::try_from(root.nodes.len()).unwrap_or(u32::MAX);
    let index = |j: usize| json::Index::new(base.saturating_add(u32::try_from(j).unwrap_or(0)));
    let mut roots = Vec::new();
    let mut joints = Vec::with_capacity(s.len());
    for (j, rest) in s.rest().iter().enumerate() {
        let children: Vec<_> = s.children(j).map(index).collect();
        let n = root.push(json::Node {
            name: Some(s.name(j).to_owned()),
            translation: (rest.translation != Vec3::ZERO).then(|| rest.translation.to_array()),
            rotation: (rest.rotation != Quat::IDENTITY)
                .then(|| json::scene::UnitQuaternion(rest.rotation.to_array())),
            scale: (rest.scale != Vec3::ONE).then(|| rest.scale.to_array()),
            children: (!children.is_empty()).then_some(children),
            ..Default::default()
        });
        if s.parent(j).is_none() {
            roots.push(n);
        }
        joints.push(n);
    }
    (roots, joints)
}

/// The `JOINTS_0` and `WEIGHTS_0` attributes of `skin`.
pub(super) fn push_attributes(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    skin: &SkinBinding,
) -> [(json::mesh::Semantic, json::Index<json::Accessor>); 2] {
    use json::accessor::{ComponentType, Type};
    use json::buffer::Target::ArrayBuffer;
    let n = skin.weights.len();
    let wide = skin.skeleton.len() >= 256;
    let mut joints = Vec::with_capacity(n * if wide { 8 } else { 4 });
    let mut weights = Vec::with_capacity(n * 16);
    for v in 0..n {
        let (j, w) = skin.weights.top4(v);
        for x in j {
            // Joint indices are below the skeleton's length (validated), at most 2¹⁶.
            if wide {
                joints.extend_from_slice(&u16::try_from(x).unwrap_or(u16::MAX).to_le_bytes());
            } else {
                joints.push(u8::try_from(x).unwrap_or(u8::MAX));
            }
        }
        for x in renormalised(w) {
            weights.extend_from_slice(&x.to_le_bytes());
        }
    }
    let view = push_view(root, bin, &joints, Some(ArrayBuffer));
    let component = if wide { ComponentType::U16 } else { ComponentType::U8 };
    let ja = root.push(accessor(view, n, component, Type::Vec4, None));
    let view = push_view(root, bin, &weights, Some(ArrayBuffer));
    let wa = root.push(accessor(view, n, ComponentType::F32, Type::Vec4, None));
    [(json::mesh::Semantic::Joints(0), ja), (json::mesh::Semantic::Weights(0), wa)]
}

/// The skin object: joints, inverse bind matrices (last row written exactly
/// `0 0 0 1`), and the skeleton root when there is one.
pub(super) fn push_skin(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    skin: &SkinBinding,
    roots: &[json::Index<json::Node>],
    joints: Vec<json::Index<json::Node>>,
) -> json::Index<json::Skin> {
    use json::accessor::{ComponentType, Type};
    let bytes = f32_bytes(skin.inverse_bind.iter().map(|m| {
        let mut a = m.to_cols_array();
        (a[3], a[7], a[11], a[15]) = (0.0, 0.0, 0.0, 1.0);
        a
    }));
    let view = push_view(root, bin, &bytes, None);
    let ibm = root.push(accessor(view, skin.skeleton.len(), ComponentType::F32, Type::Mat4, None));
    root.push(json::Skin {
        extensions: None,
        extras: Default::default(),
        inverse_bind_matrices: Some(ibm),
        joints,
        name: None,
        skeleton: (roots.len() == 1).then(|| roots[0]),
    })
}

/// One glTF animation per clip of `skin`, channels on the joint nodes.
pub(super) fn push_clips(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    skin: &SkinBinding,
    joints: &[json::Index<json::Node>],
) -> Result<(), MeshError> {
    use json::accessor::{ComponentType, Type};
    use json::animation::Property;
    for clip in &skin.clips {
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        for t in clip.tracks() {
            let node = joints[t.joint];
            let mut channel = |root: &mut json::Root,
                               bin: &mut Vec<u8>,
                               times: &[f32],
                               interpolation: Interpolation,
                               values: Vec<u8>,
                               count: usize,
                               type_: Type,
                               path: Property|
             -> Result<(), MeshError> {
                let view = push_view(root, bin, &f32_bytes(times.iter().map(|&t| [t])), None);
                let (first, last) = (times[0], times[times.len() - 1]);
                let input = root.push(accessor(
                    view,
                    times.len(),
                    ComponentType::F32,
                    Type::Scalar,
                    Some((vec![first], vec![last])),
                ));
                let view = push_view(root, bin, &values, None);
                let output = root.push(accessor(view, count, ComponentType::F32, type_, None));
                let sampler = u32::try_from(samplers.len())
                    .map_err(|_| unsupported("more than 2³² animation samplers"))?;
                samplers.push(json::animation::Sampler {
                    extensions: None,
                    extras: Default::default(),
                    input,
                    interpolation: Valid(match interpolation {
                        Interpolation::Step => json::animation::Interpolation::Step,
                        Interpolation::Linear => json::animation::Interpolation::Linear,
                        Interpolation::CubicSpline => json::animation::Interpolation::CubicSpline,
                    }),
                    output,
                });
                channels.push(json::animation::Channel {
                    sampler: json::Index::new(sampler),
                    target: json::animation::Target {
                        extensions: None,
                        extras: Default::default(),
                        node,
                        path: Valid(path),
                    },
                    extensions: None,
                    extras: Default::default(),
                });
                Ok(())
            };
            if let Some(x) = &t.translation {
                let v = f32_bytes(x.values().iter().map(|v| v.to_array()));
                let c = x.values().len();
                channel(
                    root,
                    bin,
                    x.times(),
                    x.interpolation(),
                    v,
                    c,
                    Type::Vec3,
                    Property::Translation,
                )?;
            }
            if let Some(x) = &t.rotation {
                let v = f32_bytes(x.values().iter().map(|v| v.to_array()));
                let c = x.values().len();
                channel(
                    root,
                    bin,
                    x.times(),
                    x.interpolation(),
                    v,
                    c,
                    Type::Vec4,
                    Property::Rotation,
                )?;
            }
            if let Some(x) = &t.scale {
                let v = f32_bytes(x.values().iter().map(|v| v.to_array()));
                let c = x.values().len();
                channel(
                    root,
                    bin,
                    x.times(),
                    x.interpolation(),
                    v,
                    c,
                    Type::Vec3,
                    Property::Scale,
                )?;
            }
        }
        if channels.is_empty() {
            continue;
        }
        root.animations.push(json::Animation {
            extensions: None,
            extras: Default::default(),
            channels,
            name: (!clip.name.is_empty()).then(|| clip.name.clone()),
            samplers,
        });
    }
    Ok(())
}

// ---------------------------------------------------------------- import

/// Read the skinned meshes of a `.glb` or `.gltf` file: one
/// [`SkinnedMesh`] per triangle primitive (triangles, strips or fans) of
/// every node that has both a mesh and a skin, in the file's node order
/// (glTF 2.0 §3.7.3 "Skins"). Buffers are read as [`read_gltf`](super::read_gltf)
/// reads them (the model's folder `base` only), and the same limits hold.
///
/// What is returned:
///
/// * the mesh as the file stores it, in the skin's bind space: the skinned
///   node's own transform is ignored, as the specification says;
/// * the [`Skeleton`] of the skin's joints, with each joint node's name
///   (`"node 7"` for a node without one; a name two joints share gets
///   ` (node 7)` appended), its parent the nearest joint above it in the
///   node hierarchy, its rest pose the node's `translation`, `rotation` and
///   `scale`, sorted parents first ([`Skeleton::from_unordered`]), so joints
///   listed children first import with the right hierarchy; the weights, the
///   inverse bind matrices and the clips are remapped to that order;
/// * the inverse bind matrices as the file gives them (the identity where
///   `inverseBindMatrices` is absent), whether or not the mesh was bound in
///   the rest pose: the bind shape is folded in, so that the linear blend
///   `Σᵢ wᵢ · Mᵢ · IBMᵢ · p` with the skeleton's model matrices `Mᵢ` moves
///   the vertices as the file specifies;
/// * the weights of every `JOINTS_n` / `WEIGHTS_n` set (`UNSIGNED_BYTE` or
///   `UNSIGNED_SHORT` joints; `FLOAT` or normalized `UNSIGNED_BYTE` /
///   `UNSIGNED_SHORT` weights), zero weights dropped, normalised
///   ([`SkinWeights::new`]);
/// * one [`Clip`] per animation with a `translation`, `rotation` or `scale`
///   channel on a joint of the skin, named as the animation (`"animation 2"`
///   without a name), with the channels' interpolations; channels on other
///   nodes and morph-weight channels are left out. Rotation keys are
///   normalised; a key further than 10⁻³ from unit length is an error.
///
/// A skeleton root whose ancestors (nodes above it that are not joints)
/// move it, or a joint whose parent node is not a joint while a joint lies
/// above it, is [`MeshError::Unsupported`]: the rest pose cannot be
/// represented by the joints' own transforms.
///
/// ```
/// use armature::anim::{Joint, Skeleton, SkinWeights};
/// use armature::io::{self, Node, Scene, SkinBinding};
/// use armature::mesh::Mesh;
/// use glam::Vec3;
/// let skeleton = Skeleton::new(vec![Joint::new("hips", None, Vec3::Y)])?;
/// let mesh = Mesh {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
///     indices: vec![0, 1, 2],
///     ..Mesh::default()
/// };
/// let weights = SkinWeights::rigid(&[0, 0, 0], 1)?;
/// let skin = SkinBinding::new(skeleton, weights)?;
/// let mut glb = Vec::new();
/// io::write_glb(&Scene::new().with_node(Node::new("body", mesh.clone()).with_skin(skin.clone())), &mut glb)?;
/// let back = io::read_gltf_skinned(&glb, None)?;
/// assert_eq!(back.len(), 1);
/// assert_eq!(back[0].name, "body");
/// assert_eq!(back[0].mesh.positions, mesh.positions);
/// assert_eq!(back[0].skin, skin);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// As [`read_gltf`](super::read_gltf); [`MeshError::Rig`] for a skeleton,
/// weights or keys that [`crate::anim`] refuses (a vertex whose weights sum
/// to 0, a `JOINTS_n` index past the skin's joints, a non-unit or NaN
/// rotation key naming the animation, channel and key, key times not
/// increasing, more joints than [`Limits::max_joints`] or keys than
/// [`Limits::max_keys`]); [`MeshError::Parse`] for accessor counts and
/// types that do not fit.
pub fn read_gltf_skinned(bytes: &[u8], base: Option<&Path>) -> Result<Vec<SkinnedMesh>, MeshError> {
    with_document(bytes, base, |doc, buffers| {
        let mut decoded = Decoded::new();
        let tree = Tree::new(doc)?;
        let mut skins: HashMap<usize, ReadSkin> = HashMap::new();
        let mut primitives = 0usize;
        let mut out = Vec::new();
        for node in doc.nodes() {
            let (Some(mesh), Some(skin)) = (node.mesh(), node.skin()) else { continue };
            let binding = match skins.entry(skin.index()) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(read_skin(doc, &skin, &tree, buffers, &mut decoded)?)
                }
            };
            for prim in mesh.primitives() {
                let Some(topology) = topology_of(prim.mode()) else { continue };
                primitives += 1;
                if primitives > super::gltf::MAX_INSTANCES {
                    return Err(unsupported(format!(
                        "more than {} skinned mesh instances",
                        super::gltf::MAX_INSTANCES
                    )));
                }
                // Every instance holds its own copy of the skeleton and clips.
                decoded.take(binding.binding.bytes())?;
                decoded.take(super::gltf::primitive_bytes(&prim, topology))?;
                let m = read_primitive(&mesh, &prim, topology, buffers)?;
                let weights =
                    read_weights(&mesh, &prim, m.positions.len(), binding, buffers, &mut decoded)?;
                let skin = SkinBinding { weights, ..binding.binding.clone() };
                out.push(SkinnedMesh {
                    name: node.name().unwrap_or_default().to_owned(),
                    mesh: m,
                    skin,
                });
            }
        }
        Ok(out)
    })
}

/// The remap from file joint slot to skeleton index, kept beside the binding.
struct ReadSkin {
    binding: SkinBinding,
    /// Skeleton index of each joint slot of the file's skin.
    new_index: Vec<usize>,
}

/// The node hierarchy, computed once per file: each node's parent, its
/// depth-first interval (entry and exit times; `None` for a node on a cycle
/// that no root reaches) and whether it or a node above it has a transform.
struct Tree {
    parent: HashMap<usize, usize>,
    interval: Vec<Option<(usize, usize)>>,
    moved: Vec<bool>,
}

impl Tree {
    fn new(doc: &::gltf::Document) -> Result<Self, MeshError> {
        let n = doc.nodes().len();
        let mut parent = HashMap::new();
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut local_moved = vec![false; n];
        for node in doc.nodes() {
            local_moved[node.index()] =
                Mat4::from_cols_array_2d(&node.transform().matrix()) != Mat4::IDENTITY;
            for c in node.children() {
                if parent.insert(c.index(), node.index()).is_some() {
                    return Err(parse(format!("node {} is the child of two nodes", c.index())));
                }
                children[node.index()].push(c.index());
            }
        }
        let mut interval = vec![None; n];
        let mut moved = vec![false; n];
        let mut clock = 0usize;
        // (node, whether it is being left)
        let mut stack: Vec<(usize, bool)> =
            (0..n).rev().filter(|k| !parent.contains_key(k)).map(|k| (k, false)).collect();
        while let Some((k, leaving)) = stack.pop() {
            if leaving {
                if let Some((tin, _)) = interval[k] {
                    interval[k] = Some((tin, clock));
                }
                continue;
            }
            moved[k] = local_moved[k] || parent.get(&k).is_some_and(|&p| moved[p]);
            interval[k] = Some((clock, clock));
            clock += 1;
            stack.push((k, true));
            stack.extend(children[k].iter().rev().map(|&c| (c, false)));
        }
        Ok(Self { parent, interval, moved })
    }
}

fn read_skin(
    doc: &::gltf::Document,
    skin: &::gltf::Skin<'_>,
    tree: &Tree,
    buffers: &[&[u8]],
    decoded: &mut Decoded,
) -> Result<ReadSkin, MeshError> {
    let here = format!("skin {}", skin.index());
    let joints: Vec<::gltf::Node<'_>> = skin.joints().collect();
    Limits::check(
        "max_joints",
        "skin joints",
        bytes_of(joints.len(), 1),
        bytes_of(Limits::current().max_joints, 1),
    )?;
    if joints.is_empty() {
        return Err(RigError::NoJoints.into());
    }
    let mut slot_of: HashMap<usize, usize> = HashMap::with_capacity(joints.len());
    for (k, j) in joints.iter().enumerate() {
        if let Some(first) = slot_of.insert(j.index(), k) {
            return Err(parse(format!(
                "{here}: node {} is listed twice in joints (slots {first} and {k})",
                j.index()
            )));
        }
    }
    // Names: the node's, made unique.
    let mut uses: HashMap<&str, usize> = HashMap::new();
    for j in &joints {
        if let Some(n) = j.name() {
            *uses.entry(n).or_default() += 1;
        }
    }
    let names: Vec<String> = joints
        .iter()
        .map(|j| match j.name() {
            None => format!("node {}", j.index()),
            Some(n) if uses.get(n).copied().unwrap_or(0) > 1 => format!("{n} (node {})", j.index()),
            Some(n) => n.to_owned(),
        })
        .collect();
    // The nearest joint above each joint, from the nesting of the node
    // hierarchy's depth-first intervals (joints sorted by entry time).
    let interval = |n: usize| tree.interval.get(n).copied().flatten();
    let mut by_entry: Vec<(usize, usize, usize)> = Vec::with_capacity(joints.len());
    for (k, j) in joints.iter().enumerate() {
        let (tin, tout) = interval(j.index()).ok_or_else(|| {
            parse(format!("{here}: joint node {} lies on a cycle of the node hierarchy", j.index()))
        })?;
        by_entry.push((tin, tout, k));
    }
    by_entry.sort_unstable();
    let mut above: Vec<Option<usize>> = vec![None; joints.len()];
    let mut open: Vec<(usize, usize)> = Vec::new();
    for &(tin, tout, k) in &by_entry {
        while open.last().is_some_and(|&(end, _)| end <= tin) {
            open.pop();
        }
        above[k] = open.last().map(|&(_, slot)| slot);
        open.push((tout, k));
    }
    let mut list = Vec::with_capacity(joints.len());
    for (k, j) in joints.iter().enumerate() {
        let parent_of = tree.parent.get(&j.index()).copied();
        let parent = match (parent_of, above[k]) {
            (Some(p), Some(a)) if joints[a].index() == p => Some(a),
            (Some(p), Some(_)) => {
                return Err(unsupported(format!(
                    "{here}: joint node {} has the node {p}, which is not a joint, between it and its parent joint",
                    j.index()
                )))
            }
            (Some(p), None) if tree.moved.get(p).copied().unwrap_or(false) => {
                return Err(unsupported(format!(
                    "{here}: skeleton root node {} is moved by its ancestor node {p} (or one above it), which is not a joint",
                    j.index()
                )))
            }
            _ => None,
        };
        let (t, r, s) = j.transform().decomposed();
        let rest = Transform {
            translation: Vec3::from(t),
            rotation: Quat::from_array(r),
            scale: Vec3::from(s),
        };
        list.push((names[k].clone(), parent.map(|s| names[s].clone()), rest));
    }
    let (skeleton, new_index) = Skeleton::from_unordered(list)?;
    let n = joints.len();
    decoded.take(bytes_of(n, 64 * 2))?;
    let mut inverse_bind = vec![Mat4::IDENTITY; n];
    if let Some(acc) = skin.inverse_bind_matrices() {
        if acc.count() != n {
            return Err(parse(format!(
                "{here}: inverseBindMatrices accessor {} has {} matrices for {n} joints",
                acc.index(),
                acc.count()
            )));
        }
        let read = read_floats::<16>(&acc, buffers, "inverseBindMatrices", false)?;
        for (k, a) in read.iter().enumerate() {
            inverse_bind[new_index[k]] = Mat4::from_cols_array(a);
        }
    }
    let binding = SkinBinding {
        skeleton,
        weights: SkinWeights::new(&[], n)?,
        inverse_bind,
        clips: Vec::new(),
    };
    binding.check_inverse_bind()?;
    let clips = read_clips(doc, &binding.skeleton, &slot_of, &new_index, buffers, decoded)?;
    Ok(ReadSkin { binding: SkinBinding { clips, ..binding }, new_index })
}

fn read_clips(
    doc: &::gltf::Document,
    skeleton: &Skeleton,
    slot_of: &HashMap<usize, usize>,
    new_index: &[usize],
    buffers: &[&[u8]],
    decoded: &mut Decoded,
) -> Result<Vec<Clip>, MeshError> {
    use ::gltf::animation::Property;
    let max_keys = bytes_of(Limits::current().max_keys, 1);
    let mut clips = Vec::new();
    for anim in doc.animations() {
        let name = anim.name().map_or_else(|| format!("animation {}", anim.index()), str::to_owned);
        let mut tracks: Vec<JointTracks> = Vec::new();
        for channel in anim.channels() {
            let target = channel.target();
            let Some(&slot) = slot_of.get(&target.node().index()) else { continue };
            let property = target.property();
            if property == Property::MorphTargetWeights {
                continue;
            }
            let joint = new_index[slot];
            let sampler = channel.sampler();
            let (input, output) = (sampler.input(), sampler.output());
            Limits::check("max_keys", "animation keys", bytes_of(input.count(), 1), max_keys)?;
            Limits::check(
                "max_keys",
                "animation values",
                bytes_of(output.count(), 1),
                max_keys.saturating_mul(3),
            )?;
            decoded
                .take(bytes_of(input.count(), 4).saturating_add(bytes_of(output.count(), 16)))?;
            let interpolation = match sampler.interpolation() {
                ::gltf::animation::Interpolation::Step => Interpolation::Step,
                ::gltf::animation::Interpolation::Linear => Interpolation::Linear,
                ::gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
            };
            let what = format!(
                "animation {name:?} channel {} (joint {:?}) {}",
                channel.index(),
                skeleton.name(joint),
                match property {
                    Property::Translation => "translation",
                    Property::Rotation => "rotation",
                    _ => "scale",
                }
            );
            let times: Vec<f32> = read_floats::<1>(&input, buffers, "animation input", false)?
                .into_iter()
                .map(|[t]| t)
                .collect();
            let k = match tracks.iter().position(|t| t.joint == joint) {
                Some(k) => k,
                None => {
                    tracks.push(JointTracks::new(joint));
                    tracks.len() - 1
                }
            };
            let tr = &mut tracks[k];
            let twice = || parse(format!("{what}: a second channel for the same joint and path"));
            match property {
                Property::Rotation => {
                    let v =
                        read_floats::<4>(&output, buffers, "animation output (rotation)", true)?;
                    let v = v.into_iter().map(Quat::from_array).collect();
                    if tr.rotation.is_some() {
                        return Err(twice());
                    }
                    tr.rotation = Some(Track::new(&what, times, v, interpolation)?);
                }
                _ => {
                    let v = read_floats::<3>(&output, buffers, "animation output", false)?;
                    let v = v.into_iter().map(Vec3::from).collect();
                    let slot = if property == Property::Translation {
                        &mut tr.translation
                    } else {
                        &mut tr.scale
                    };
                    if slot.is_some() {
                        return Err(twice());
                    }
                    *slot = Some(Track::new(&what, times, v, interpolation)?);
                }
            }
        }
        if !tracks.is_empty() {
            clips.push(Clip::new(name, skeleton, tracks)?);
        }
    }
    Ok(clips)
}

/// Read an unsigned-integer `VEC4` attribute (`JOINTS_n`).
fn read_joint_indices(
    acc: &::gltf::Accessor<'_>,
    buffers: &[&[u8]],
    role: &str,
) -> Result<Vec<[u32; 4]>, MeshError> {
    use ::gltf::accessor::{DataType, Dimensions};
    let i = acc.index();
    if acc.dimensions() != Dimensions::Vec4 || acc.sparse().is_some() || acc.normalized() {
        return Err(parse(format!(
            "accessor {i} ({role}) must be a dense VEC4 of unsigned integers"
        )));
    }
    let dt = acc.data_type();
    if !matches!(dt, DataType::U8 | DataType::U16) {
        return Err(parse(format!(
            "accessor {i} ({role}) has component type {dt:?}, expected UNSIGNED_BYTE or UNSIGNED_SHORT"
        )));
    }
    let Some((data, stride)) = super::gltf::accessor_bytes(acc, buffers, role)? else {
        return Ok(vec![[0; 4]; acc.count()]);
    };
    Ok((0..acc.count())
        .map(|k| {
            let b = &data[k * stride..];
            std::array::from_fn(|c| match dt {
                DataType::U8 => u32::from(b[c]),
                _ => u32::from(u16::from_le_bytes([b[2 * c], b[2 * c + 1]])),
            })
        })
        .collect())
}

fn read_weights(
    mesh: &::gltf::Mesh<'_>,
    prim: &::gltf::Primitive<'_>,
    vertices: usize,
    skin: &ReadSkin,
    buffers: &[&[u8]],
    decoded: &mut Decoded,
) -> Result<SkinWeights, MeshError> {
    use ::gltf::Semantic;
    let here = format!("mesh {} primitive {}", mesh.index(), prim.index());
    let count = skin.new_index.len();
    let mut lists: Vec<Vec<(u32, f32)>> = vec![Vec::new(); vertices];
    let mut set = 0u32;
    loop {
        let (j, w) = (prim.get(&Semantic::Joints(set)), prim.get(&Semantic::Weights(set)));
        let (j, w) = match (j, w) {
            (None, None) => break,
            (Some(j), Some(w)) => (j, w),
            _ => {
                return Err(parse(format!(
                    "{here}: JOINTS_{set} and WEIGHTS_{set} must come together"
                )))
            }
        };
        for a in [&j, &w] {
            if a.count() != vertices {
                return Err(parse(format!(
                    "{here}: accessor {} has {} elements for {vertices} vertices",
                    a.index(),
                    a.count()
                )));
            }
        }
        decoded.take(bytes_of(vertices, 64))?;
        let js = read_joint_indices(&j, buffers, &format!("JOINTS_{set}"))?;
        let ws = read_floats::<4>(&w, buffers, &format!("WEIGHTS_{set}"), true)?;
        for (v, (jv, wv)) in js.iter().zip(&ws).enumerate() {
            for (&joint, &weight) in jv.iter().zip(wv) {
                if weight == 0.0 {
                    continue;
                }
                let slot = usize::try_from(joint).unwrap_or(usize::MAX);
                let Some(&new) = skin.new_index.get(slot) else {
                    return Err(RigError::JointIndex {
                        field: format!("{here} JOINTS_{set} of vertex {v}"),
                        index: slot,
                        count,
                    }
                    .into());
                };
                lists[v].push((u32::try_from(new).unwrap_or(u32::MAX), weight));
            }
        }
        set += 1;
    }
    if set == 0 {
        return Err(parse(format!("{here}: a skinned mesh needs JOINTS_0 and WEIGHTS_0")));
    }
    Ok(SkinWeights::new(&lists, count)?)
}

#[cfg(test)]
mod tests {
    use super::renormalised;

    #[test]
    fn renormalised_weights_sum_to_one_in_f32() {
        for w in
            [[0.5, 0.3, 0.1, 0.1], [0.7, 0.2, 0.1, 0.0], [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0]]
        {
            let r = renormalised(w);
            assert_eq!(r.iter().sum::<f32>(), 1.0, "{r:?}");
        }
    }
}
