//! A ragdoll: a [`Skeleton`]'s joints as the links of an
//! [`ArticulatedBody`], with limb shapes for mass and contact, switched on
//! from an animated pose without a pop and written back into the
//! skeleton's [`Pose`] every frame.
//!
//! Chapter 21, "Modeling Techniques", describes a ragdoll as bones under
//! gravity joined at their pivots, with the better formulation — a root
//! bone with every other bone slaved to it by its rotation about the pivot
//! with its parent — left unexplored. That formulation is this one: the
//! skeleton's root rides on the free base of an articulated body in
//! reduced coordinates (Featherstone, "Rigid Body Dynamics Algorithms",
//! 2008), so joints cannot come apart.
//!
//! # Conventions
//! * The body's links are the skeleton's joints in the skeleton's order,
//!   built by [`Linkage::from_skeleton`] with the joint limits
//!   ([`JointLimit::Free`] on a non-root joint: a ball without limits;
//!   [`JointLimit::Fixed`]: welded). The root joint (joint 0, the only
//!   root) is a welded link at the origin of the free base
//!   ([`RootJoint::Free`]), so the base frame *is* the root joint's model
//!   frame: position and rotation of the root's local transform.
//! * Joint translations are the skeleton's rest offsets (joint scales are
//!   not modelled); [`Ragdoll::write_pose`] writes the root's translation
//!   and every joint's rotation and leaves the other translations and the
//!   scales as they are.
//! * A [`Limb`] holds the joint's mass (kg) and colliders in the joint's
//!   frame (the model frame of the joint: origin at the joint, axes turned
//!   by its model rotation). Its [`MassProperties`] are the colliders'
//!   solids of uniform density scaled to the limb's mass.
//! * Rates follow [`ArticulatedState`]: a hinge's angle rate; a ball's
//!   angular velocity of the child relative to its parent in the child's
//!   frame; the base's world linear velocity and world angular velocity.

use super::articulated::{
    ArticulatedBody, ArticulatedOptions, ArticulatedReport, ArticulatedState, RigidLink, RootJoint,
};
use super::body::MassProperties;
use super::contact::{Collider, Obstacle, Shape};
use crate::anim::ik::{Dof, Frame, Linkage, LinkagePose};
use crate::anim::{Clip, JointLimit, Pose, Skeleton, SkinWeights, Wrap};
use crate::error::SimError;
use crate::limits::Limits;
use crate::mesh::Mesh;
use crate::validate;
use glam::{DQuat, DVec3, Quat, Vec3};

/// The mass and shapes of one joint's limb.
#[derive(Debug, Clone, PartialEq)]
pub struct Limb {
    /// The limb's mass, kg (> 0).
    pub mass: f64,
    /// Its shapes, placed in the joint's frame (at least one).
    pub colliders: Vec<Collider>,
}

/// How a ragdoll is built and stepped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RagdollOptions {
    /// Density of the limbs sized from a skin, kg/m³ (water: 1000).
    pub density: f64,
    /// The smallest limb radius from a skin, metres.
    pub min_radius: f64,
    /// Joint damping on every joint's rates, N·m·s/rad.
    pub damping: f64,
    /// The articulated body's options (gravity, limits, contacts, substeps).
    pub articulated: ArticulatedOptions,
}

impl RagdollOptions {
    /// Water density, 2 cm minimum radius, light damping, the articulated
    /// body's defaults.
    pub const DEFAULT: Self = Self {
        density: 1000.0,
        min_radius: 0.02,
        damping: 0.05,
        articulated: ArticulatedOptions::DEFAULT,
    };
}

impl Default for RagdollOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A ragdoll of a skeleton (see the module docs).
#[derive(Debug, Clone)]
pub struct Ragdoll {
    body: ArticulatedBody,
    skeleton: Skeleton,
    /// The skeleton's linkage with the root welded to the base.
    linkage: Linkage,
}

/// A limit excess up to this (radians) is clamped when a ragdoll starts;
/// beyond it the start is refused.
pub const START_LIMIT_TOLERANCE: f64 = 1e-6;

/// The half-width of the central difference [`Ragdoll::start_from_clip`]
/// takes its rates from, seconds.
pub const CLIP_DIFFERENCE_STEP: f32 = 1.0 / 240.0;

fn field(field: String, expected: &'static str, value: impl std::fmt::Debug) -> SimError {
    SimError::Field { field, expected, value: format!("{value:?}") }
}

/// The skeleton's linkage for a ragdoll: the root welded at the base
/// origin. Errors for a skeleton with a second root.
fn ragdoll_linkage(skeleton: &Skeleton, limits: &[JointLimit]) -> Result<Linkage, SimError> {
    let linkage = Linkage::from_skeleton(skeleton, limits)?;
    let mut links = linkage.links().to_vec();
    for (j, l) in links.iter().enumerate().skip(1) {
        if l.parent.is_none() {
            return Err(field(
                format!("skeleton joint {j} ({:?}) parent", l.name),
                "a parent: a ragdoll has one root, joint 0",
                l.parent,
            ));
        }
    }
    links[0].offset = DVec3::ZERO;
    links[0].rest = DQuat::IDENTITY;
    links[0].dof = Dof::Fixed;
    Ok(Linkage::new(links, Frame::IDENTITY)?)
}

/// The rest model frames of the skeleton's joints, f64.
fn rest_frames(skeleton: &Skeleton) -> Vec<Frame> {
    let rest = skeleton.rest();
    let mut out: Vec<Frame> = Vec::with_capacity(skeleton.len());
    for (j, t) in rest.iter().enumerate() {
        let local = Frame {
            position: t.translation.as_dvec3(),
            rotation: t.rotation.as_dquat().normalize(),
        };
        let f = match skeleton.parent(j) {
            Some(p) => Frame {
                position: out[p].point(local.position),
                rotation: (out[p].rotation * local.rotation).normalize(),
            },
            None => local,
        };
        out.push(f);
    }
    out
}

/// Distance from `x` to the segment `a`–`b`.
fn segment_distance(x: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 { ((x - a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (x - (a + d * t)).length()
}

/// The `q`-quantile (nearest rank) of `values`, sorted in place; 0 for none.
fn quantile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "a rank in 0..len"
    )]
    let k = ((q * (values.len() - 1) as f64).round() as usize).min(values.len() - 1);
    values[k]
}

/// The quantile of the vertex distances taken as a limb's radius.
pub const SKIN_RADIUS_QUANTILE: f64 = 0.5;

/// The rotation taking `+y` onto the unit vector `d`.
fn y_to(d: DVec3) -> DQuat {
    DQuat::from_rotation_arc(DVec3::Y, d).normalize()
}

/// Unit-density mass properties of a collider's solid, in the collider's
/// frame.
fn unit_mass(collider: &Collider, which: &str) -> Result<MassProperties, SimError> {
    match &collider.shape {
        Shape::Sphere { radius } => MassProperties::sphere(*radius, 1.0),
        Shape::Capsule { radius, half_length } => {
            MassProperties::capsule(*radius, *half_length, 1.0)
        }
        Shape::Cuboid { half_extents } => MassProperties::cuboid(*half_extents, 1.0),
        // A lathe's solid is approximated by its bounding sphere about the
        // collider's origin.
        Shape::Lathe(_) => {
            let r = collider.bounding_radius();
            if !(r.is_finite() && r > 0.0) {
                return Err(field(format!("{which}.shape"), "a lathe of positive size", r));
            }
            MassProperties::sphere(r, 1.0)
        }
        // A mesh's solid is approximated by its bounding box.
        Shape::Mesh(bvh) => {
            let b = bvh
                .bounds()
                .ok_or_else(|| field(format!("{which}.shape"), "a mesh with triangles", "none"))?;
            let half = ((b.max - b.min) * 0.5).as_dvec3().max(DVec3::splat(1e-6));
            let centre = ((b.max + b.min) * 0.5).as_dvec3();
            Ok(MassProperties::cuboid(half, 1.0)?.transformed(DQuat::IDENTITY, centre))
        }
    }
}

/// Rotation vector (axis × angle) of a unit quaternion, on the short path.
fn log(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    q.normalize().to_scaled_axis()
}

/// `x` wrapped into `(−π, π]`.
fn wrap_angle(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let y = (x + PI).rem_euclid(TAU) - PI;
    if y <= -PI {
        y + TAU
    } else {
        y
    }
}

fn check_pose(skeleton: &Skeleton, pose: &Pose, what: &'static str) -> Result<(), SimError> {
    let n = skeleton.len();
    for (name, got) in [
        ("translations", pose.translations.len()),
        ("rotations", pose.rotations.len()),
        ("scales", pose.scales.len()),
    ] {
        if got != n {
            return Err(field(format!("{what}.{name} count"), "one entry per joint", got));
        }
    }
    for j in 0..n {
        let (t, q) = (pose.translations[j], pose.rotations[j]);
        if !t.is_finite() || !q.is_finite() || (q.length() - 1.0).abs() > 1e-3 {
            return Err(field(
                format!("{what} joint {j} ({:?})", skeleton.name(j)),
                "a finite translation and unit rotation",
                (t, q),
            ));
        }
    }
    Ok(())
}

/// The base frame of a pose: the root joint's local transform.
fn base_of(pose: &Pose) -> Frame {
    Frame {
        position: pose.translations[0].as_dvec3(),
        rotation: pose.rotations[0].as_dquat().normalize(),
    }
}

impl Ragdoll {
    /// A ragdoll whose limbs are sized from a skinned mesh
    /// ([`Ragdoll::limbs_from_skin`]), then built by [`Ragdoll::from_limbs`].
    ///
    /// # Errors
    /// As [`Ragdoll::limbs_from_skin`] and [`Ragdoll::from_limbs`].
    pub fn from_skin(
        skeleton: &Skeleton,
        limits: &[JointLimit],
        mesh: &Mesh,
        weights: &SkinWeights,
        options: &RagdollOptions,
    ) -> Result<Self, SimError> {
        let limbs = Self::limbs_from_skin(skeleton, mesh, weights, options)?;
        Self::from_limbs(skeleton, limits, limbs, options)
    }

    /// One capsule limb per joint sized from a skin bound in the rest pose.
    ///
    /// For joint `j`, its vertices are those whose largest weight is `j`.
    /// Its bone runs from the joint to a child's rest position (of several
    /// children, the one whose bone fits the vertices best: the smallest
    /// radius below); a leaf's bone continues its parent's bone direction
    /// as a stub as long as the [`SKIN_RADIUS_QUANTILE`] of its vertices'
    /// projections on that direction. The radius is the
    /// [`SKIN_RADIUS_QUANTILE`] of the vertices' distances to the bone
    /// segment (robust against the few vertices of a joint's blend region
    /// or a cap), at least `options.min_radius`. The capsule is centred on
    /// the segment and its caps end at the segment's ends (its cylinder is
    /// the segment shortened by the radius at each end); its mass is `options.density` × its volume
    /// `π r² (2h) + 4/3 π r³`. A joint with no vertices (or a bone of no
    /// length) gets a sphere of radius `min_radius` at the joint.
    ///
    /// # Errors
    /// [`SimError::Field`] for a non-positive or non-finite density or
    /// minimum radius, weights or vertices that are not one per mesh
    /// vertex or name a joint past the skeleton, or a non-finite vertex.
    pub fn limbs_from_skin(
        skeleton: &Skeleton,
        mesh: &Mesh,
        weights: &SkinWeights,
        options: &RagdollOptions,
    ) -> Result<Vec<Limb>, SimError> {
        let density = validate::positive("options.density", options.density)?;
        let min_radius = validate::positive("options.min_radius", options.min_radius)?;
        if weights.len() != mesh.positions.len() {
            return Err(field(
                "weights count".into(),
                "one weight list per mesh vertex",
                weights.len(),
            ));
        }
        let n = skeleton.len();
        let mut owned: Vec<Vec<DVec3>> = vec![Vec::new(); n];
        for (v, p) in mesh.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(field(format!("mesh.positions[{v}]"), "finite", p));
            }
            let Some(top) = weights.influences(v).first() else { continue };
            let j = top.joint as usize;
            if j >= n {
                return Err(SimError::IndexOutOfRange {
                    field: format!("weights of vertex {v}: joint"),
                    index: j,
                    count: n,
                    what: "joints",
                });
            }
            owned[j].push(p.as_dvec3());
        }
        let frames = rest_frames(skeleton);
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        for j in 0..n {
            if let Some(p) = skeleton.parent(j) {
                children[p].push(j);
            }
        }
        let radius_about = |pts: &[DVec3], a: DVec3, b: DVec3| {
            let mut d: Vec<f64> = pts.iter().map(|&x| segment_distance(x, a, b)).collect();
            quantile(&mut d, SKIN_RADIUS_QUANTILE).max(min_radius)
        };
        let mut limbs = Vec::with_capacity(n);
        for j in 0..n {
            let a = frames[j].position;
            let pts = &owned[j];
            // (segment end, radius) of the best-fitting bone.
            let mut best: Option<(DVec3, f64)> = None;
            if !pts.is_empty() {
                for &c in &children[j] {
                    let b = frames[c].position;
                    if (b - a).length() <= 1e-9 {
                        continue;
                    }
                    let r = radius_about(pts, a, b);
                    if best.is_none_or(|(_, rb)| r < rb) {
                        best = Some((b, r));
                    }
                }
                if children[j].is_empty() {
                    if let Some(p) = skeleton.parent(j) {
                        let d = a - frames[p].position;
                        if d.length() > 1e-9 {
                            let d = d.normalize();
                            let mut proj: Vec<f64> =
                                pts.iter().map(|&x| (x - a).dot(d).max(0.0)).collect();
                            let len = quantile(&mut proj, SKIN_RADIUS_QUANTILE);
                            if len > 1e-9 {
                                let b = a + d * len;
                                best = Some((b, radius_about(pts, a, b)));
                            }
                        }
                    }
                }
            }
            let inv = frames[j].rotation.conjugate();
            let (shape, frame) = match best {
                Some((b, radius)) => {
                    let (la, lb) = (inv * (a - frames[j].position), inv * (b - frames[j].position));
                    let axis = lb - la;
                    // The caps end at the joints, so neighbouring limbs do not
                    // double their overlap.
                    let half_length = (axis.length() * 0.5 - radius).max(0.0);
                    (
                        Shape::Capsule { radius, half_length },
                        Frame { position: (la + lb) * 0.5, rotation: y_to(axis / axis.length()) },
                    )
                }
                None => (Shape::Sphere { radius: min_radius }, Frame::IDENTITY),
            };
            let volume = shape_volume(&shape);
            limbs.push(Limb { mass: density * volume, colliders: vec![Collider { shape, frame }] });
        }
        Ok(limbs)
    }

    /// A ragdoll of `skeleton` with one limb per joint (see the module
    /// docs): each link's mass properties are its colliders' solids at a
    /// uniform density, combined in the joint's frame and scaled to the
    /// limb's mass ([`MassProperties::capsule`], `sphere`, `cuboid`; a
    /// lathe collider counts as its bounding sphere, a mesh collider as its
    /// bounding box); joint damping `options.damping`.
    ///
    /// # Errors
    /// [`SimError::Field`] for limbs not one per joint (`"limbs"`), a mass
    /// that is not positive and finite (`"limbs[3].mass"`), a limb with no
    /// colliders, a negative or non-finite damping, or a second root;
    /// [`SimError::Rig`] for limits not one per joint; the errors of the
    /// mass properties and of [`ArticulatedBody::new`].
    pub fn from_limbs(
        skeleton: &Skeleton,
        limits: &[JointLimit],
        limbs: Vec<Limb>,
        options: &RagdollOptions,
    ) -> Result<Self, SimError> {
        if limbs.len() != skeleton.len() {
            return Err(field("limbs".into(), "one limb per skeleton joint", limbs.len()));
        }
        let damping = validate::non_negative("options.damping", options.damping)?;
        let linkage = ragdoll_linkage(skeleton, limits)?;
        for (i, limb) in limbs.iter().enumerate() {
            if !(limb.mass.is_finite() && limb.mass > 0.0) {
                return Err(field(format!("limbs[{i}].mass"), "positive and finite", limb.mass));
            }
            if limb.colliders.is_empty() {
                return Err(field(format!("limbs[{i}].colliders"), "at least one collider", 0));
            }
        }
        let mut links = Vec::with_capacity(limbs.len());
        for (i, (limb, link)) in limbs.into_iter().zip(linkage.links()).enumerate() {
            let mut parts = Vec::with_capacity(limb.colliders.len());
            for (k, c) in limb.colliders.iter().enumerate() {
                let which = format!("limbs[{i}].colliders[{k}]");
                let m = unit_mass(c, &which)?;
                parts.push(m.transformed(c.frame.rotation, c.frame.position));
            }
            let mass = MassProperties::combine(&parts)?.with_mass(limb.mass);
            links.push(RigidLink { link: link.clone(), mass, damping, colliders: limb.colliders });
        }
        let body = ArticulatedBody::new(links, RootJoint::Free, options.articulated)?;
        Ok(Self { body, skeleton: skeleton.clone(), linkage })
    }

    /// The articulated body.
    #[must_use]
    pub fn body(&self) -> &ArticulatedBody {
        &self.body
    }

    /// The articulated body, to change its state or obstacles directly.
    pub fn body_mut(&mut self) -> &mut ArticulatedBody {
        &mut self.body
    }

    /// The skeleton the ragdoll was built from.
    #[must_use]
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The linkage of the skeleton with its root welded to the free base
    /// (the body's tree).
    #[must_use]
    pub fn linkage(&self) -> &Linkage {
        &self.linkage
    }

    /// What the limbs collide with.
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) {
        self.body.set_obstacles(obstacles);
    }

    /// Switch from a clip at `time` to the ragdoll: the pose is the clip's
    /// at `time`, the rates the central difference of its poses at
    /// `time ∓ h`, `h` = [`CLIP_DIFFERENCE_STEP`] with both ends clamped
    /// into `[0, duration]` (a one-sided difference at the ends; zero rates
    /// for a clip of no duration). The clip is sampled with
    /// [`Wrap::Clamp`]; its root motion (the root's translation track)
    /// gives the base's velocity.
    ///
    /// # Errors
    /// [`SimError::Field`] for a time that is not finite or outside the
    /// clip; as [`Ragdoll::start_from_poses`].
    pub fn start_from_clip(&mut self, clip: &Clip, time: f32) -> Result<(), SimError> {
        let duration = clip.duration();
        if !(time.is_finite() && (0.0..=duration).contains(&time)) {
            return Err(field("clip time".into(), "finite and within the clip", time));
        }
        let t0 = (time - CLIP_DIFFERENCE_STEP).max(0.0);
        let t1 = (time + CLIP_DIFFERENCE_STEP).min(duration);
        let previous = clip.sample(&self.skeleton, t0, Wrap::Clamp);
        let current = clip.sample(&self.skeleton, time, Wrap::Clamp);
        let next = clip.sample(&self.skeleton, t1, Wrap::Clamp);
        let span = f64::from(t1) - f64::from(t0);
        self.start(&previous, &current, &next, span, false).map(|_| ())
    }

    /// Switch from animation to the ragdoll with no pop: the state's pose
    /// is `current` (the root's local transform is the base frame, the
    /// joints' rotations their coordinates by [`Linkage::read_pose`]), and
    /// the rates the backward difference `previous → current` over `dt`:
    /// a hinge's angle difference (wrapped into `(−π, π]`) over `dt`; a
    /// ball's relative rotation `r_prev⁻¹ r_cur` (in the child's frame) as
    /// a rotation vector over `dt`; the base's translation difference and
    /// the rotation vector of `R_cur R_prev⁻¹` (world) over `dt`. This is
    /// first-order accurate in `dt`; [`Ragdoll::start_from_clip`] takes a
    /// central difference, second-order.
    ///
    /// Limits are not clamped silently: `current` may lie outside a joint
    /// limit by at most [`START_LIMIT_TOLERANCE`] (then it is clamped);
    /// further out, the start is refused naming the joint
    /// ([`Ragdoll::start_from_poses_clamped`] clamps and reports instead).
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a `dt` refused by
    /// [`super::check_step`]; [`SimError::Field`] for poses not of the
    /// skeleton (counts, non-finite values) or a joint outside its limit;
    /// as [`ArticulatedBody::set_state`].
    pub fn start_from_poses(
        &mut self,
        previous: &Pose,
        current: &Pose,
        dt: f64,
    ) -> Result<(), SimError> {
        let dt = super::check_step(dt)?;
        self.start(previous, current, current, dt, false).map(|_| ())
    }

    /// [`Ragdoll::start_from_poses`] clamping `current` into the joint
    /// limits however far out it is; returns the largest excess clamped
    /// (radians, 0 when inside).
    ///
    /// # Errors
    /// As [`Ragdoll::start_from_poses`], less the limit error.
    pub fn start_from_poses_clamped(
        &mut self,
        previous: &Pose,
        current: &Pose,
        dt: f64,
    ) -> Result<f64, SimError> {
        let dt = super::check_step(dt)?;
        self.start(previous, current, current, dt, true)
    }

    /// The state of pose `at` with the rates of `before → after` over
    /// `span` seconds.
    fn state_from(
        skeleton: &Skeleton,
        linkage: &Linkage,
        before: &Pose,
        at: &Pose,
        after: &Pose,
        span: f64,
    ) -> Result<ArticulatedState, SimError> {
        for (p, what) in [(before, "previous pose"), (at, "current pose"), (after, "next pose")] {
            check_pose(skeleton, p, what)?;
        }
        let pose = linkage.read_pose(at)?;
        let mut rates = vec![0.0; linkage.coordinate_count()];
        let (base, mut base_velocity, mut base_angular_velocity) =
            (base_of(at), DVec3::ZERO, DVec3::ZERO);
        if span > 0.0 {
            let (b0, b1) = (base_of(before), base_of(after));
            base_velocity = (b1.position - b0.position) / span;
            base_angular_velocity = log(b1.rotation * b0.rotation.conjugate()) / span;
            let (p0, p1) = (linkage.read_pose(before)?, linkage.read_pose(after)?);
            for (i, l) in linkage.links().iter().enumerate() {
                let s = linkage.coordinate_start(i);
                match l.dof {
                    Dof::Fixed => {}
                    Dof::Hinge { .. } => rates[s] = wrap_angle(p1.angles[i] - p0.angles[i]) / span,
                    Dof::Ball(_) => {
                        let w = log(p0.rotations[i].conjugate() * p1.rotations[i]) / span;
                        rates[s..s + 3].copy_from_slice(&w.to_array());
                    }
                }
            }
        }
        if !(rates.iter().all(|r| r.is_finite())
            && base_velocity.is_finite()
            && base_angular_velocity.is_finite())
        {
            return Err(field("start rates".into(), "finite", (base_velocity, rates.len())));
        }
        Ok(ArticulatedState { base, base_velocity, base_angular_velocity, pose, rates })
    }

    /// The largest limit excess of `pose` (radians) and the joint where
    /// it is, as [`Linkage::limit_violation`] measures it per joint.
    fn worst_excess(linkage: &Linkage, pose: &LinkagePose) -> (f64, usize) {
        let mut worst = (0.0, 0);
        for (i, l) in linkage.links().iter().enumerate() {
            let e = match l.dof {
                Dof::Fixed | Dof::Ball(None) => 0.0,
                Dof::Hinge { min, max, .. } => (min - pose.angles[i]).max(pose.angles[i] - max),
                Dof::Ball(Some(b)) => {
                    let q = pose.rotations[i].normalize().as_quat();
                    if b.allows(q, 1e-6) {
                        0.0
                    } else {
                        f64::from(q.angle_between(b.project(q)))
                    }
                }
            };
            if e > worst.0 {
                worst = (e, i);
            }
        }
        worst
    }

    fn start(
        &mut self,
        before: &Pose,
        at: &Pose,
        after: &Pose,
        span: f64,
        clamp_any: bool,
    ) -> Result<f64, SimError> {
        let mut state = Self::state_from(&self.skeleton, &self.linkage, before, at, after, span)?;
        let (excess, joint) = Self::worst_excess(&self.linkage, &state.pose);
        if excess > START_LIMIT_TOLERANCE && !clamp_any {
            return Err(field(
                format!("current pose joint {joint} ({:?})", self.skeleton.name(joint)),
                "within its joint limit (radians outside)",
                excess,
            ));
        }
        self.linkage.clamp(&mut state.pose);
        self.body.set_state(state)?;
        Ok(excess)
    }

    /// Step the ragdoll by `dt` seconds (the body sub-steps within it).
    ///
    /// # Errors
    /// As [`ArticulatedBody::step`].
    pub fn step(&mut self, dt: f64) -> Result<ArticulatedReport, SimError> {
        self.body.step(dt)
    }

    /// Write the ragdoll's pose into a pose of its skeleton: the root's
    /// translation and rotation from the base frame, every other joint's
    /// rotation from its coordinates ([`Linkage::write_pose`]); other
    /// translations and all scales are left as they are.
    ///
    /// # Errors
    /// [`SimError::Field`] for a pose without one entry per joint.
    pub fn write_pose(&self, pose: &mut Pose) -> Result<(), SimError> {
        let n = self.skeleton.len();
        if pose.translations.len() != n || pose.rotations.len() != n {
            return Err(field("pose count".into(), "one entry per joint", pose.rotations.len()));
        }
        let state = self.body.state();
        self.linkage.write_pose(&state.pose, pose)?;
        #[allow(clippy::cast_possible_truncation, reason = "a pose is f32")]
        {
            let b = state.base;
            pose.translations[0] =
                Vec3::new(b.position.x as f32, b.position.y as f32, b.position.z as f32);
            let q = b.rotation.normalize();
            pose.rotations[0] =
                Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32).normalize();
        }
        Ok(())
    }

    /// Step `frames` times by `dt` and record the fall as a clip named
    /// `name`: `frames + 1` poses at times `k·dt`, frame 0 the current
    /// (start) pose, starting from the skeleton's rest pose for the
    /// channels the ragdoll does not drive ([`Clip::from_poses`]).
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a bad `dt`; [`SimError::Limit`] when
    /// the keys would pass [`Limits::max_keys`]; as [`Ragdoll::step`].
    pub fn bake(&mut self, dt: f64, frames: usize, name: &str) -> Result<Clip, SimError> {
        let dt = super::check_step(dt)?;
        let keys = (frames as u64 + 1).saturating_mul(self.skeleton.len() as u64);
        Limits::check("max_keys", "baked ragdoll keys", keys, Limits::current().max_keys as u64)?;
        let mut poses = Vec::with_capacity(frames + 1);
        let mut times = Vec::with_capacity(frames + 1);
        let mut pose = Pose::rest(&self.skeleton);
        self.write_pose(&mut pose)?;
        poses.push(pose.clone());
        times.push(0.0_f32);
        for k in 1..=frames {
            self.step(dt)?;
            self.write_pose(&mut pose)?;
            poses.push(pose.clone());
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_precision_loss,
                reason = "clip times are f32"
            )]
            times.push((k as f64 * dt) as f32);
        }
        Clip::from_poses(name, &self.skeleton, &times, &poses).map_err(SimError::from)
    }
}

/// The volume of a sphere or capsule (others: 0; limbs from a skin are
/// only these).
fn shape_volume(shape: &Shape) -> f64 {
    use std::f64::consts::PI;
    match shape {
        Shape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
        Shape::Capsule { radius, half_length } => {
            PI * radius * radius * 2.0 * half_length + 4.0 / 3.0 * PI * radius.powi(3)
        }
        _ => 0.0,
    }
}

#[cfg(test)]
#[path = "ragdoll_tests.rs"]
mod tests;
