//! The one skeleton: joints with names and parents, stored parents first,
//! a rest pose of local transforms, and forward kinematics from a [`Pose`]
//! of local transforms to model-space matrices (Chapter 21, Modeling
//! Techniques: each bone is rotated relative to its parent).

use crate::error::RigError;
use crate::limits::Limits;
use glam::{Mat4, Quat, Vec3};

/// A local transform: scale, then rotation, then translation, as glTF 2.0
/// §3.5.3 composes a node's `translation`, `rotation` and `scale`
/// (`T · R · S`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Transform {
    /// Translation, in the parent's frame.
    pub translation: Vec3,
    /// Rotation (unit quaternion).
    pub rotation: Quat,
    /// Scale along the joint's own axes.
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// No translation, no rotation, unit scale.
    pub const IDENTITY: Transform =
        Transform { translation: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3::ONE };

    /// A translation only.
    #[must_use]
    pub fn from_translation(translation: Vec3) -> Self {
        Self { translation, ..Self::IDENTITY }
    }

    /// A translation and a rotation, unit scale.
    #[must_use]
    pub fn from_translation_rotation(translation: Vec3, rotation: Quat) -> Self {
        Self { translation, rotation, scale: Vec3::ONE }
    }

    /// The matrix `T · R · S`.
    #[must_use]
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// One joint as given to [`Skeleton::new`]: a name, the index of its parent
/// (`None` for a root) and its rest transform relative to the parent.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name (unique in the skeleton).
    pub name: String,
    /// The parent's index, which must be smaller than this joint's own.
    pub parent: Option<usize>,
    /// The rest (bind) transform relative to the parent.
    pub rest: Transform,
}

impl Joint {
    /// A joint at `translation` from its parent, not rotated.
    #[must_use]
    pub fn new(name: impl Into<String>, parent: Option<usize>, translation: Vec3) -> Self {
        Self { name: name.into(), parent, rest: Transform::from_translation(translation) }
    }

    /// Set the rest rotation.
    #[must_use]
    pub fn with_rotation(mut self, rotation: Quat) -> Self {
        self.rest.rotation = rotation;
        self
    }
}

/// A hierarchy of joints stored parents first (every parent index is
/// smaller than its child's), with a rest pose. One root or a forest of
/// several; no cycles (parents first rules them out).
///
/// A bone is the segment from a joint to one of its children; the joint
/// rotates it. Joint `j`'s model matrix is its parent's model matrix times
/// its local transform ([`Skeleton::model_matrices`]).
///
/// ```
/// use armature::anim::{Joint, Pose, Skeleton};
/// use glam::{Quat, Vec3};
/// let skeleton = Skeleton::new(vec![
///     Joint::new("shoulder", None, Vec3::ZERO),
///     Joint::new("elbow", Some(0), Vec3::new(0.3, 0.0, 0.0)),
///     Joint::new("wrist", Some(1), Vec3::new(0.25, 0.0, 0.0)),
/// ])?;
/// let mut pose = Pose::rest(&skeleton);
/// pose.rotations[1] = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
/// let world = skeleton.model_matrices(&pose);
/// let wrist = world[2].w_axis.truncate();
/// assert!((wrist - Vec3::new(0.3, 0.25, 0.0)).length() < 1e-6);
/// # Ok::<(), armature::RigError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    rest: Vec<Transform>,
}

/// Within this of 1, a quaternion's length is taken as a unit rotation (and
/// normalised); further off, it is refused.
pub const UNIT_TOLERANCE: f32 = 1e-3;

/// Check that `q` is finite and of unit length within [`UNIT_TOLERANCE`],
/// and return it normalised.
///
/// # Errors
/// [`RigError::NotFinite`] or [`RigError::NotUnit`], naming `field`.
pub fn unit_rotation(field: impl FnOnce() -> String, q: Quat) -> Result<Quat, RigError> {
    if !q.is_finite() {
        return Err(RigError::NotFinite { field: field(), value: q.to_array().to_vec() });
    }
    let length = q.length();
    if (length - 1.0).abs() > UNIT_TOLERANCE {
        return Err(RigError::NotUnit { field: field(), value: q.to_array(), length });
    }
    Ok(q / length)
}

/// At least one joint and at most [`Limits::max_joints`].
pub(crate) fn check_joint_count(count: usize) -> Result<(), RigError> {
    if count == 0 {
        return Err(RigError::NoJoints);
    }
    Limits::check(
        "max_joints",
        "skeleton joints",
        count as u64,
        Limits::current().max_joints as u64,
    )?;
    Ok(())
}

/// Check that a vector is finite.
pub(crate) fn finite_vec3(field: impl FnOnce() -> String, v: Vec3) -> Result<Vec3, RigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RigError::NotFinite { field: field(), value: v.to_array().to_vec() })
    }
}

/// Check a transform: finite translation and scale, unit rotation
/// (normalised).
pub(crate) fn check_transform(what: &str, t: Transform) -> Result<Transform, RigError> {
    Ok(Transform {
        translation: finite_vec3(|| format!("{what} translation"), t.translation)?,
        rotation: unit_rotation(|| format!("{what} rotation"), t.rotation)?,
        scale: finite_vec3(|| format!("{what} scale"), t.scale)?,
    })
}

impl Skeleton {
    /// A skeleton from joints stored parents first.
    ///
    /// # Errors
    /// [`RigError::NoJoints`]; [`RigError::Limit`] past
    /// [`Limits::max_joints`]; [`RigError::ParentOutOfRange`],
    /// [`RigError::ParentAfterChild`] (which also rules out a joint that is
    /// its own parent, and so every cycle), [`RigError::DuplicateName`];
    /// [`RigError::NotFinite`] or [`RigError::NotUnit`] for a rest
    /// transform, naming the joint.
    pub fn new(joints: Vec<Joint>) -> Result<Self, RigError> {
        check_joint_count(joints.len())?;
        let count = joints.len();
        let mut by_name = std::collections::HashMap::with_capacity(count);
        let mut names = Vec::with_capacity(count);
        let mut parents = Vec::with_capacity(count);
        let mut rest = Vec::with_capacity(count);
        for (index, joint) in joints.into_iter().enumerate() {
            if let Some(first) = by_name.insert(joint.name.clone(), index) {
                return Err(RigError::DuplicateName { name: joint.name, first, second: index });
            }
            if let Some(parent) = joint.parent {
                if parent >= count {
                    return Err(RigError::ParentOutOfRange {
                        joint: joint.name,
                        index,
                        parent,
                        count,
                    });
                }
                if parent >= index {
                    return Err(RigError::ParentAfterChild { joint: joint.name, index, parent });
                }
            }
            rest.push(check_transform(&format!("joint {:?} rest", joint.name), joint.rest)?);
            parents.push(joint.parent);
            names.push(joint.name);
        }
        Ok(Self { names, parents, rest })
    }

    /// A skeleton from joints in any order, each naming its parent (`None`
    /// for a root), sorted parents first (a stable depth-first order from
    /// the roots in the order given). Returns the skeleton and, for each
    /// joint given, its index in the skeleton.
    ///
    /// ```
    /// use armature::anim::{Skeleton, Transform};
    /// let (s, order) = Skeleton::from_unordered(vec![
    ///     ("hand".into(), Some("arm".into()), Transform::IDENTITY),
    ///     ("arm".into(), None, Transform::IDENTITY),
    /// ])?;
    /// assert_eq!(s.name(0), "arm");
    /// assert_eq!(order, vec![1, 0]);
    /// # Ok::<(), armature::RigError>(())
    /// ```
    ///
    /// # Errors
    /// As [`Skeleton::new`], and [`RigError::UnknownParent`] for a parent
    /// name no joint has, [`RigError::Cycle`] naming a joint on a cycle.
    pub fn from_unordered(
        joints: Vec<(String, Option<String>, Transform)>,
    ) -> Result<(Self, Vec<usize>), RigError> {
        check_joint_count(joints.len())?;
        let mut by_name = std::collections::HashMap::with_capacity(joints.len());
        for (index, (name, _, _)) in joints.iter().enumerate() {
            if let Some(first) = by_name.insert(name.as_str(), index) {
                return Err(RigError::DuplicateName { name: name.clone(), first, second: index });
            }
        }
        let mut parent_of = Vec::with_capacity(joints.len());
        for (name, parent, _) in &joints {
            parent_of.push(match parent {
                None => None,
                Some(p) => Some(*by_name.get(p.as_str()).ok_or_else(|| {
                    RigError::UnknownParent { joint: name.clone(), parent: p.clone() }
                })?),
            });
        }
        let indices: Vec<usize> = (0..joints.len()).collect();
        let parents_by_index = |k: usize| parent_of[k];
        let (order, new_index) = parents_first(&indices, parents_by_index)
            .map_err(|k| RigError::Cycle { joint: joints[k].0.clone() })?;
        let mut sorted = Vec::with_capacity(joints.len());
        let mut slots: Vec<Option<(String, Option<String>, Transform)>> =
            joints.into_iter().map(Some).collect();
        for &old in &order {
            let (name, _, rest) = slots[old].take().expect("each joint is placed once");
            let parent = parent_of[old].map(|p| new_index[p]);
            sorted.push(Joint { name, parent, rest });
        }
        Ok((Self::new(sorted)?, new_index))
    }

    /// How many joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Never true: a skeleton has at least one joint.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Joint `j`'s name.
    ///
    /// # Panics
    /// If `j` is out of range.
    #[must_use]
    pub fn name(&self, j: usize) -> &str {
        &self.names[j]
    }

    /// Every joint's name, in order.
    #[must_use]
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Joint `j`'s parent (`None` for a root).
    ///
    /// # Panics
    /// If `j` is out of range.
    #[must_use]
    pub fn parent(&self, j: usize) -> Option<usize> {
        self.parents[j]
    }

    /// Every joint's parent, in order.
    #[must_use]
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// The rest (bind) pose's local transforms.
    #[must_use]
    pub fn rest(&self) -> &[Transform] {
        &self.rest
    }

    /// The joint named `name`.
    ///
    /// # Errors
    /// [`RigError::UnknownJoint`].
    pub fn find(&self, name: &str) -> Result<usize, RigError> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| RigError::UnknownJoint { name: name.to_owned() })
    }

    /// The children of joint `j`, in order.
    pub fn children(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        self.parents.iter().enumerate().filter(move |(_, p)| **p == Some(j)).map(|(k, _)| k)
    }

    /// The joints from a root down to `j` (both included).
    #[must_use]
    pub fn chain_to(&self, j: usize) -> Vec<usize> {
        let mut chain = vec![j];
        let mut k = j;
        while let Some(p) = self.parents[k] {
            chain.push(p);
            k = p;
        }
        chain.reverse();
        chain
    }

    /// Forward kinematics: the model-space matrix of every joint for `pose`
    /// (parent's model matrix times the joint's local `T · R · S`).
    ///
    /// # Panics
    /// If `pose` is for a different number of joints.
    #[must_use]
    pub fn model_matrices(&self, pose: &Pose) -> Vec<Mat4> {
        let mut out = Vec::new();
        self.model_matrices_into(pose, &mut out);
        out
    }

    /// [`model_matrices`](Self::model_matrices) into a reused buffer.
    ///
    /// # Panics
    /// If `pose` is for a different number of joints.
    pub fn model_matrices_into(&self, pose: &Pose, out: &mut Vec<Mat4>) {
        assert_eq!(pose.len(), self.len(), "the pose is for another skeleton");
        out.clear();
        out.reserve(self.len());
        for j in 0..self.len() {
            let local = Mat4::from_scale_rotation_translation(
                pose.scales[j],
                pose.rotations[j],
                pose.translations[j],
            );
            let m = match self.parents[j] {
                Some(p) => out[p] * local,
                None => local,
            };
            out.push(m);
        }
    }

    /// Forward kinematics for many poses of this skeleton: `out` holds
    /// `poses.len() × len()` matrices, pose after pose, each block equal bit
    /// for bit to [`model_matrices`](Self::model_matrices) of that pose;
    /// with the `rayon` feature the poses are spread over threads.
    ///
    /// # Panics
    /// If a pose is for a different number of joints.
    pub fn model_matrices_batch(&self, poses: &[Pose], out: &mut Vec<Mat4>) {
        let n = self.len();
        out.clear();
        out.resize(poses.len() * n, Mat4::IDENTITY);
        let one = |pose: &Pose, block: &mut [Mat4]| {
            assert_eq!(pose.len(), n, "the pose is for another skeleton");
            for j in 0..n {
                let local = Mat4::from_scale_rotation_translation(
                    pose.scales[j],
                    pose.rotations[j],
                    pose.translations[j],
                );
                block[j] = match self.parents[j] {
                    Some(p) => block[p] * local,
                    None => local,
                };
            }
        };
        #[cfg(feature = "rayon")]
        {
            use rayon::prelude::*;
            if poses.len() >= 64 {
                out.par_chunks_mut(n).zip(poses.par_iter()).for_each(|(b, p)| one(p, b));
                return;
            }
        }
        for (block, pose) in out.chunks_mut(n).zip(poses) {
            one(pose, block);
        }
    }

    /// The rest pose's model matrices.
    #[must_use]
    pub fn rest_matrices(&self) -> Vec<Mat4> {
        self.model_matrices(&Pose::rest(self))
    }

    /// The inverse bind matrices of the rest pose (the inverse of each
    /// joint's rest model matrix), as a glTF skin stores them.
    #[must_use]
    pub fn inverse_bind_matrices(&self) -> Vec<Mat4> {
        self.rest_matrices().iter().map(Mat4::inverse).collect()
    }

    /// The length of the bone from joint `j`'s parent to `j` in the rest
    /// pose (0 for a root), in model space.
    #[must_use]
    pub fn bone_length(&self, j: usize) -> f32 {
        let m = self.rest_matrices();
        match self.parents[j] {
            Some(p) => (m[j].w_axis - m[p].w_axis).truncate().length(),
            None => 0.0,
        }
    }

    /// The unit direction of the bone from `j`'s parent to `j` in the model
    /// space of `pose`.
    ///
    /// # Errors
    /// [`RigError::ZeroLengthBone`] when `j` sits on its parent (or is a
    /// root, which has no bone).
    pub fn bone_direction(&self, pose: &Pose, j: usize) -> Result<Vec3, RigError> {
        let m = self.model_matrices(pose);
        let zero = || RigError::ZeroLengthBone { joint: self.names[j].clone() };
        let p = self.parents[j].ok_or_else(zero)?;
        let d = (m[j].w_axis - m[p].w_axis).truncate();
        let len = d.length();
        if len <= 1e-9 || !len.is_finite() {
            return Err(zero());
        }
        Ok(d / len)
    }
}

/// A parents-first order of `nodes` under `parent`: `(order, new_index)`
/// with `order[k]` the old index placed k-th and `new_index[old]` its place;
/// `Err(node)` names a node on a cycle.
pub(crate) fn parents_first(
    nodes: &[usize],
    parent: impl Fn(usize) -> Option<usize>,
) -> Result<(Vec<usize>, Vec<usize>), usize> {
    let n = nodes.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for &k in nodes {
        match parent(k) {
            Some(p) => children[p].push(k),
            None => roots.push(k),
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<usize> = roots.into_iter().rev().collect();
    while let Some(k) = stack.pop() {
        order.push(k);
        stack.extend(children[k].iter().rev());
    }
    if order.len() < n {
        let mut placed = vec![false; n];
        for &k in &order {
            placed[k] = true;
        }
        let k = (0..n).find(|&k| !placed[k]).expect("some node is unplaced");
        return Err(k);
    }
    let mut new_index = vec![0; n];
    for (place, &old) in order.iter().enumerate() {
        new_index[old] = place;
    }
    Ok((order, new_index))
}

/// The local transforms of every joint of a skeleton, stored as three
/// arrays (structure of arrays), in the skeleton's joint order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pose {
    /// Local translations.
    pub translations: Vec<Vec3>,
    /// Local rotations (unit quaternions).
    pub rotations: Vec<Quat>,
    /// Local scales.
    pub scales: Vec<Vec3>,
}

impl Pose {
    /// The skeleton's rest pose.
    #[must_use]
    pub fn rest(skeleton: &Skeleton) -> Self {
        let r = skeleton.rest();
        Self {
            translations: r.iter().map(|t| t.translation).collect(),
            rotations: r.iter().map(|t| t.rotation).collect(),
            scales: r.iter().map(|t| t.scale).collect(),
        }
    }

    /// Make this the skeleton's rest pose, reusing the buffers.
    pub fn set_rest(&mut self, skeleton: &Skeleton) {
        let r = skeleton.rest();
        self.translations.clear();
        self.translations.extend(r.iter().map(|t| t.translation));
        self.rotations.clear();
        self.rotations.extend(r.iter().map(|t| t.rotation));
        self.scales.clear();
        self.scales.extend(r.iter().map(|t| t.scale));
    }

    /// How many joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    /// True for a pose of no joints.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// Joint `j`'s local transform.
    ///
    /// # Panics
    /// If `j` is out of range.
    #[must_use]
    pub fn local(&self, j: usize) -> Transform {
        Transform {
            translation: self.translations[j],
            rotation: self.rotations[j],
            scale: self.scales[j],
        }
    }

    /// Set joint `j`'s local transform.
    ///
    /// # Panics
    /// If `j` is out of range.
    pub fn set_local(&mut self, j: usize, t: Transform) {
        self.translations[j] = t.translation;
        self.rotations[j] = t.rotation;
        self.scales[j] = t.scale;
    }

    /// Check a pose given from outside: one entry per joint of `skeleton`,
    /// finite, unit rotations (normalised in place).
    ///
    /// # Errors
    /// [`RigError::Count`], [`RigError::NotFinite`], [`RigError::NotUnit`]
    /// naming the joint.
    pub fn validate(&mut self, skeleton: &Skeleton) -> Result<(), RigError> {
        let n = skeleton.len();
        for (field, got) in [
            ("pose translations", self.translations.len()),
            ("pose rotations", self.rotations.len()),
            ("pose scales", self.scales.len()),
        ] {
            if got != n {
                return Err(RigError::Count { field: field.into(), expected: n, got });
            }
        }
        for j in 0..n {
            let t = check_transform(&format!("pose joint {:?}", skeleton.name(j)), self.local(j))?;
            self.set_local(j, t);
        }
        Ok(())
    }
}
