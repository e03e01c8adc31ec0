//! Morph-target animation: the frames of a mesh whose vertices move while its
//! topology stays fixed (cloth, rope, water baked from a simulation).

use crate::error::{AnimationError, MeshError};
use crate::limits::Limits;
use crate::mesh::Mesh;
use glam::Vec3;

/// A baked vertex animation of one [`Node`](super::Node)'s mesh: frame `k`
/// is the mesh's vertex positions (and, optionally, normals) at
/// `times[k]`, and between two keyframes the vertices move linearly from
/// one frame to the next.
///
/// The node's mesh is frame 0: `positions[0]` (and `normals[0]` when
/// normals are given) must be the mesh's own, value for value; the mesh also
/// gives the topology, the texture coordinates and the material, which do
/// not change.
///
/// # In glTF
///
/// The glTF writers ([`write_glb`](super::write_glb),
/// [`write_gltf`](super::write_gltf),
/// [`write_gltf_embedded`](super::write_gltf_embedded)) bake it as morph
/// targets (glTF 2.0 §3.7.2.2 "Morph Targets", §3.11 "Animations"):
///
/// * the mesh is the base and each later frame `k ≥ 1` one morph target,
///   `POSITION` (and `NORMAL`) holding that frame minus the base, with the
///   `min`/`max` the specification requires on position displacements; the
///   targets are named `frame 1`, `frame 2`, … in the mesh's
///   `extras.targetNames` (which three.js and Blender read), and the mesh's
///   default `weights` are zero;
/// * one animation channel targets the node's `weights` with a `LINEAR`
///   sampler whose input is `times` and whose output, at `times[k]`, is the
///   one-hot weight vector of target `k` (all zero at frame 0). Linear
///   interpolation of those weights blends two consecutive frames
///   linearly, and nothing else: at `s` of the way from `times[k]` to
///   `times[k + 1]` the mesh is `(1 − s)·frame k + s·frame k+1`.
///   Nodes whose animations have the same [`name`](Self::name) share one
///   glTF animation (one clip in three.js and Blender).
///
/// The targets are dense: a cloth or water surface moves every vertex in
/// every frame, so a sparse accessor (glTF 2.0 §3.6.2.3) would store an
/// index beside every value and save nothing. The cost is the weights
/// output: `frames × (frames − 1)` floats, which grows as frames² and
/// overtakes the targets' `frames × vertices × 12` bytes once there are
/// more frames than three times the vertices. Sparse accessors would make
/// the weights linear in the file (one non-zero per keyframe), but every
/// reader expands them to the same frames² floats in memory, and they are
/// the least supported corner of the format, so the weights are written
/// dense as well; [`Limits::max_morph_frames`] bounds the frame count
/// (default 4 096: 64 MiB of weights), and the frames' bytes plus the
/// weights' are checked against [`Limits::max_decoded_bytes`] before
/// anything is written. A one-frame animation is the mesh itself: it is
/// written without targets or animation (and so is the animation of a node
/// whose mesh has no triangles, which is written without a mesh).
///
/// OBJ and STL have no animation: their writers write the mesh, which is
/// frame 0.
///
/// [`Limits::max_morph_frames`]: crate::limits::Limits::max_morph_frames
/// [`Limits::max_decoded_bytes`]: crate::limits::Limits::max_decoded_bytes
///
/// ```
/// use armature::io::{self, MorphAnimation, Node, Scene};
/// use armature::mesh::Mesh;
/// use glam::Vec3;
/// let mut mesh = Mesh {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
///     indices: vec![0, 1, 2],
///     ..Mesh::default()
/// };
/// let rest = mesh.clone();
/// // A simulation writes each frame into the same mesh …
/// let mut anim = MorphAnimation::new("lift");
/// for k in 0..4 {
///     mesh.positions[2].z = 0.25 * k as f32;
///     anim.push_frame(k as f32 / 30.0, &mesh);
/// }
/// // … and the first frame is the node's mesh.
/// let scene = Scene::new().with_node(Node::new("sheet", rest).with_morph_animation(anim.clone()));
/// let mut glb = Vec::new();
/// io::write_glb(&scene, &mut glb)?;
/// let back = io::read_gltf_animated(&glb, None)?;
/// let (_, read) = &back[0];
/// assert_eq!(read.as_ref().map(|a| a.times.clone()), Some(anim.times.clone()));
/// let mut halfway = Vec::new();
/// anim.sample_positions(1.5 / 30.0, &mut halfway);
/// assert!((halfway[2].z - 0.375).abs() < 1e-6);
/// # Ok::<(), armature::MeshError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MorphAnimation {
    /// The animation's name (the glTF animation's, a clip's in three.js);
    /// nodes whose animations share a name are one glTF animation.
    pub name: String,
    /// Keyframe times in seconds, finite and strictly increasing.
    pub times: Vec<f32>,
    /// The vertex positions of each keyframe: one frame per time, each with
    /// one position per vertex of the mesh; frame 0 is the mesh's.
    pub positions: Vec<Vec<Vec3>>,
    /// The vertex normals of each keyframe: empty (the mesh's normals stay
    /// as they are), or one frame per time like
    /// [`positions`](Self::positions), frame 0 the mesh's normals.
    pub normals: Vec<Vec<Vec3>>,
}

impl MorphAnimation {
    /// An animation without frames; add them with [`push_frame`](Self::push_frame).
    #[must_use]
    pub fn new(name: impl Into<String>) -> Self {
        Self { name: name.into(), ..Self::default() }
    }

    /// Record `mesh` as the keyframe at `time`: its positions, and its
    /// normals when it has any. Nothing is checked here;
    /// [`validate`](Self::validate) and the writers check the whole.
    pub fn push_frame(&mut self, time: f32, mesh: &Mesh) {
        self.times.push(time);
        self.positions.push(mesh.positions.clone());
        if !mesh.normals.is_empty() {
            self.normals.push(mesh.normals.clone());
        }
    }

    /// [`push_frame`](Self::push_frame), by value.
    #[must_use]
    pub fn with_frame(mut self, time: f32, mesh: &Mesh) -> Self {
        self.push_frame(time, mesh);
        self
    }

    /// The number of keyframes (`times.len()`).
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.times.len()
    }

    /// The time of the last keyframe minus the first's (0 without frames).
    #[must_use]
    pub fn duration(&self) -> f32 {
        match (self.times.first(), self.times.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Check the animation against the mesh it animates: at least one
    /// keyframe and at most [`Limits::max_morph_frames`], times finite and
    /// strictly increasing, one frame of positions (and of normals, when
    /// given) per time, each with one finite value per vertex of `mesh`,
    /// normals only where the mesh has normals, frame 0 equal to the mesh,
    /// and the bytes the glTF writer stores (`frames × vertices × 12` per
    /// attribute and `frames²` weights of 4 bytes) within
    /// [`Limits::max_decoded_bytes`].
    ///
    /// [`Limits::max_morph_frames`]: crate::limits::Limits::max_morph_frames
    /// [`Limits::max_decoded_bytes`]: crate::limits::Limits::max_decoded_bytes
    ///
    /// # Errors
    /// [`MeshError::Animation`] naming the field, frame, vertex and value
    /// ([`AnimationError`]), or [`MeshError::Limit`] naming the limit.
    pub fn validate(&self, mesh: &Mesh) -> Result<(), MeshError> {
        let animation = || self.name.clone();
        let frames = self.times.len();
        if frames == 0 {
            return Err(AnimationError::NoFrames { animation: animation() }.into());
        }
        let limits = Limits::current();
        Limits::check(
            "max_morph_frames",
            "morph animation keyframes",
            super::bytes_of(frames, 1),
            super::bytes_of(limits.max_morph_frames, 1),
        )?;
        for (index, &value) in self.times.iter().enumerate() {
            if !value.is_finite() {
                return Err(
                    AnimationError::TimeNotFinite { animation: animation(), index, value }.into()
                );
            }
            if index > 0 && value <= self.times[index - 1] {
                return Err(AnimationError::TimesNotIncreasing {
                    animation: animation(),
                    index,
                    value,
                    prev: self.times[index - 1],
                }
                .into());
            }
        }
        let count = |attribute, got| {
            Err(AnimationError::FrameCount {
                animation: animation(),
                attribute,
                expected: frames,
                got,
            }
            .into())
        };
        if self.positions.len() != frames {
            return count("positions", self.positions.len());
        }
        if !self.normals.is_empty() {
            if self.normals.len() != frames {
                return count("normals", self.normals.len());
            }
            if mesh.normals.is_empty() {
                return Err(AnimationError::NormalsWithoutMeshNormals {
                    animation: animation(),
                    frames: self.normals.len(),
                }
                .into());
            }
        }
        let n = mesh.positions.len();
        let attributes = if self.normals.is_empty() { 1 } else { 2 };
        let bytes = morph_bytes(frames, n, attributes);
        Limits::check(
            "max_decoded_bytes",
            "morph animation bytes (frames and frames² weights)",
            bytes,
            limits.max_decoded_bytes,
        )?;
        for (attribute, all, base) in [
            ("positions", &self.positions, &mesh.positions),
            ("normals", &self.normals, &mesh.normals),
        ] {
            for (frame, values) in all.iter().enumerate() {
                if values.len() != n {
                    return Err(AnimationError::FrameLength {
                        animation: animation(),
                        attribute,
                        frame,
                        expected: n,
                        got: values.len(),
                    }
                    .into());
                }
                if let Some(vertex) = values.iter().position(|v| !v.is_finite()) {
                    return Err(AnimationError::NotFinite {
                        animation: animation(),
                        attribute,
                        frame,
                        vertex,
                        value: values[vertex].to_array(),
                    }
                    .into());
                }
            }
            if let Some(first) = all.first() {
                if let Some(vertex) = first.iter().zip(base).position(|(a, b)| a != b) {
                    return Err(AnimationError::FirstFrameNotMesh {
                        animation: animation(),
                        attribute,
                        vertex,
                        frame: first[vertex].to_array(),
                        mesh: base[vertex].to_array(),
                    }
                    .into());
                }
            }
        }
        Ok(())
    }

    /// The positions at `time` into `out` (replacing what it held): the
    /// linear blend of the two keyframes around it, the first frame before
    /// the first time (and for NaN), the last after the last. Empty without
    /// frames. For a [validated](Self::validate) animation this is what a
    /// glTF player shows.
    pub fn sample_positions(&self, time: f32, out: &mut Vec<Vec3>) {
        blend(&self.times, &self.positions, time, out);
    }

    /// The normals at `time` into `out`, as [`sample_positions`](Self::sample_positions)
    /// (not renormalised; empty when the animation has no normals).
    pub fn sample_normals(&self, time: f32, out: &mut Vec<Vec3>) {
        blend(&self.times, &self.normals, time, out);
    }
}

/// The bytes a morph animation of `frames` keyframes over `vertices`
/// vertices stores or decodes: `attributes` Vec3 values per vertex per
/// frame, the times and the `frames × (frames − 1)` weights (saturating).
pub(crate) fn morph_bytes(frames: usize, vertices: usize, attributes: u64) -> u64 {
    let f = super::bytes_of(frames, 1);
    super::bytes_of(vertices, 12)
        .saturating_mul(attributes)
        .saturating_mul(f)
        .saturating_add(f.saturating_mul(f.saturating_sub(1)).saturating_mul(4))
        .saturating_add(f.saturating_mul(4))
}

/// The linear blend of `frames` at `time` (keyframe times `times`) into `out`.
fn blend(times: &[f32], frames: &[Vec<Vec3>], time: f32, out: &mut Vec<Vec3>) {
    out.clear();
    let last = times.len().min(frames.len());
    if last == 0 {
        return;
    }
    let times = &times[..last];
    // The first keyframe after `time` (NaN compares false: the first frame).
    let after = times.partition_point(|&t| t <= time);
    if after == 0 {
        out.extend_from_slice(&frames[0]);
        return;
    }
    if after == last {
        out.extend_from_slice(&frames[last - 1]);
        return;
    }
    let (t0, t1) = (times[after - 1], times[after]);
    let s = ((time - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let (a, b) = (&frames[after - 1], &frames[after]);
    out.extend(a.iter().zip(b).map(|(&p, &q)| p + (q - p) * s));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(x: f32) -> Vec<Vec3> {
        vec![Vec3::new(x, 0.0, 0.0), Vec3::new(x, 1.0, 0.0)]
    }

    #[test]
    fn sampling_blends_consecutive_frames_and_clamps() {
        let anim = MorphAnimation {
            name: "a".into(),
            times: vec![0.0, 1.0, 3.0],
            positions: vec![line(0.0), line(2.0), line(10.0)],
            normals: Vec::new(),
        };
        let mut out = Vec::new();
        for (t, x) in
            [(-1.0, 0.0), (0.0, 0.0), (0.25, 0.5), (1.0, 2.0), (2.0, 6.0), (3.0, 10.0), (9.0, 10.0)]
        {
            anim.sample_positions(t, &mut out);
            assert_eq!(out, line(x), "t = {t}");
        }
        anim.sample_positions(f32::NAN, &mut out);
        assert_eq!(out, line(0.0), "NaN gives the first frame");
        anim.sample_normals(0.5, &mut out);
        assert!(out.is_empty());
        assert_eq!(anim.duration(), 3.0);
        assert_eq!(MorphAnimation::new("x").duration(), 0.0);
    }

    #[test]
    fn morph_bytes_counts_frames_and_square_weights() {
        // 3 frames × 10 vertices × 12 bytes × 2 attributes + 3·2 weights + 3 times, 4 bytes each.
        assert_eq!(morph_bytes(3, 10, 2), 720 + 24 + 12);
        assert_eq!(morph_bytes(usize::MAX, usize::MAX, 2), u64::MAX);
        assert_eq!(morph_bytes(1, 0, 1), 4);
    }
}
