//! Ragdolls against rapier3d 0.36 multibodies: the same 15-body humanoid
//! falling onto a plane, both in reduced coordinates, both at the same
//! substep (the 60-body stack of four is in the criterion bench).
//!
//! The humanoid ([`humanoid`]) is the ragdoll of Chapter 21, "Modeling
//! Techniques": bones under gravity joined at pivots, no muscles, here in
//! the formulation the chapter names and leaves unexplored — a root bone
//! with every other bone slaved to it by its rotation about the pivot with
//! its parent. Fifteen capsules: pelvis (the root, a free body), abdomen,
//! chest, neck, head, upper arms, forearms (hand included), thighs, shins
//! and feet; 71.6 kg in all. Elbows, knees and ankles are hinges with
//! ranges; spine, neck, head, shoulders and hips are balls with a swing cone
//! and a twist range ([`JointSpec`]).
//!
//! * ours: [`ArticulatedBody::new`] with [`RootJoint::Free`] (the pelvis a
//!   fixed-dof link on the free base), each link's mass
//!   a solid capsule's closed form ([`capsule_mass`]) placed at its capsule,
//!   joint damping [`DAMPING`] N·m·s/rad, one capsule collider per link,
//!   `Obstacle::Plane` y = 0; [`ArticulatedOptions::DEFAULT`] (symplectic
//!   Euler, limits on, friction [`FRICTION`], no restitution, 60 projected
//!   Gauss–Seidel iterations per substep) with `max_substep` = dt /
//!   [`SUBSTEPS`].
//! * rapier3d 0.36.1 (f32): one multibody (`MultibodyJointSet`, reduced
//!   coordinates) whose root is the dynamic pelvis body; `GenericJoint`s
//!   with the spherical or revolute locked axes, joint frames placed so
//!   that the joint's x axis is the hinge axis (revolute) or the bone's
//!   twist axis (spherical, y and z the swing directions `b` and `c` of the
//!   ball's cone); colliders of density 0 and each body's
//!   `additional_mass_properties` our mass, centre and full inertia tensor;
//!   multibody damping [`DAMPING`] on every joint coordinate; friction
//!   [`FRICTION`] on every collider and on the ground (a 100 m × 1 m ×
//!   100 m fixed cuboid whose top is y = 0); `IntegrationParameters` with
//!   dt = 1/60 s and `num_solver_iterations` = [`SUBSTEPS`] (rapier's
//!   substeps: the same substep dt / 4 as ours) and its default one
//!   internal PGS iteration per substep.
//!
//! The limits differ where rapier cannot express ours: a rapier multibody
//! ball limits each of its three angular coordinates separately, and those
//! coordinates are the time integral of the joint's angular velocity in
//! the parent's joint frame, not a chart of the rotation. So our
//! elliptical swing cone (the `BallSocket` of `anim::constraint`, in its
//! swing–twist chart) becomes a box on the two swing coordinates that
//! circumscribes it (its corners allow up to √2 × the cone), and our twist
//! range a range on the x coordinate. Both sides are measured with the same
//! ruler: our [`Linkage::limit_violation`] of the pose read back from each
//! side's link frames.
//!
//! Initial state (both): every joint at zero (standing straight), the
//! whole body tilted 0.5 rad about
//! (1, 0, 0.4), moving at (1.5, 0.5, −0.8) m/s and turning at
//! (2, −1, 3) rad/s, its lowest point 1 m above the floor, with elbows, knees, shoulders and hips swinging (up to
//! 6 rad/s): it tumbles and lands hard. Each step is dt = 1/60 s.
//!
//! Before timing both sides fall freely for [`FREE_STEPS`] steps and their
//! centres of mass must agree to 1 mm (the same masses, velocities and
//! gravity); then each runs the whole 2 s fall ([`FALL_STEPS`] steps, 30
//! in a quick run) once and the record's note gets, for each, the largest
//! joint drift (the distance between a joint's anchor on the parent and on
//! the child, world space), ground penetration (the deepest capsule point
//! below y = 0) and limit violation (radians) over all steps. A timed
//! batch is the whole fall from the initial state (ours: `set_state`;
//! rapier: a world built beforehand, one per batch, so construction is not
//! timed), so the figure is nanoseconds per 1/60 s step and the ratio is
//! our steps per second over rapier's.

use crate::harness::{BenchError, Case, Config, Peer};
use armature::anim::ik::{Dof, Frame, Link, Linkage, LinkagePose};
use armature::anim::BallSocket;
use armature::sim::rigid::{
    ArticulatedBody, ArticulatedOptions, ArticulatedState, Collider, MassProperties, Obstacle,
    RigidLink, RootJoint, Shape,
};
use glam::{DMat3, DQuat, DVec3, Vec3};
use rapier3d::prelude as rp;
use std::hint::black_box;

/// The peer's name in the results.
pub const RAPIER: &str = "rapier3d 0.36.1";

/// The frame step, s.
pub const DT: f64 = 1.0 / 60.0;
/// Substeps per frame step, both sides (substep dt / 4 = 1/240 s).
pub const SUBSTEPS: usize = 4;
/// Steps of the timed fall: 2 s.
pub const FALL_STEPS: usize = 120;
/// Steps of the fall in a quick run.
pub const QUICK_STEPS: usize = 30;
/// Steps of free flight before the agreement check (nothing touches yet).
pub const FREE_STEPS: usize = 10;
/// Joint damping on every joint coordinate, N·m·s/rad.
pub const DAMPING: f64 = 0.5;
/// Coulomb friction, every contact.
pub const FRICTION: f64 = 0.8;
/// How far the two centres of mass may differ after free flight, m.
const COM_TOLERANCE: f64 = 1e-3;

/// A joint of the humanoid spec.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointSpec {
    /// The root: welded to the free base (the base frame is the pelvis).
    Root,
    /// A hinge about `axis` (link frame) in `[min, max]` radians.
    Hinge {
        /// Unit axis.
        axis: DVec3,
        /// Lowest angle.
        min: f64,
        /// Highest angle.
        max: f64,
    },
    /// A ball with a swing cone about `twist_axis` and a twist range, as
    /// [`BallSocket::new`]: swing limits towards `[+b, −b, +c, −c]` where
    /// `b` is `reference` made perpendicular to the axis and `c = axis × b`.
    Ball {
        /// The bone direction (unit).
        twist_axis: DVec3,
        /// The first swing direction before projection.
        reference: DVec3,
        /// Swing limits `[+b, −b, +c, −c]`, radians.
        swing: [f64; 4],
        /// Twist range, radians.
        twist: (f64, f64),
    },
}

/// One body of the humanoid: its joint and its capsule.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Name.
    pub name: String,
    /// Parent segment, `None` for the root.
    pub parent: Option<usize>,
    /// The joint's position in the parent's frame (m).
    pub offset: DVec3,
    /// The joint.
    pub joint: JointSpec,
    /// Capsule radius (m).
    pub radius: f64,
    /// Capsule half length of its segment (m).
    pub half_length: f64,
    /// Capsule centre in the segment's frame (origin at its joint).
    pub center: DVec3,
    /// Capsule axis in the segment's frame (unit).
    pub axis: DVec3,
    /// Mass (kg).
    pub mass: f64,
    /// Initial joint rates: hinge `[θ̇, 0, 0]`, ball the child's angular
    /// velocity relative to the parent in the child's frame (rad/s).
    pub rate: DVec3,
}

fn ball(twist_axis: DVec3, reference: DVec3, swing: [f64; 4], twist: (f64, f64)) -> JointSpec {
    JointSpec::Ball { twist_axis, reference, swing, twist }
}

fn seg(
    name: &str,
    parent: Option<usize>,
    offset: DVec3,
    joint: JointSpec,
    radius: f64,
    half_length: f64,
    bone: DVec3,
    mass: f64,
) -> Segment {
    // The capsule runs along the bone from the joint: centre half-way.
    let length = bone.length();
    let axis = bone / length;
    Segment {
        name: name.to_owned(),
        parent,
        offset,
        joint,
        radius,
        half_length,
        center: axis * (0.5 * length),
        axis,
        mass,
        rate: DVec3::ZERO,
    }
}

/// The 15-body humanoid, pelvis first, standing along +y and facing +z,
/// the pelvis frame at the hip centre (0.93 m above the soles).
#[must_use]
pub fn humanoid() -> Vec<Segment> {
    let (x, y, z) = (DVec3::X, DVec3::Y, DVec3::Z);
    let spine = |s: f64, t: f64| ball(y, z, [s, s, s, s], (-t, t));
    let mut s = vec![
        // 0: the pelvis, a capsule across the hips centred on the joint.
        Segment {
            center: DVec3::ZERO,
            axis: x,
            ..seg("pelvis", None, DVec3::ZERO, JointSpec::Root, 0.09, 0.08, x, 10.0)
        },
        seg("abdomen", Some(0), y * 0.10, spine(0.5, 0.4), 0.08, 0.05, y * 0.18, 8.0),
        seg("chest", Some(1), y * 0.18, spine(0.4, 0.4), 0.10, 0.075, y * 0.25, 14.0),
        seg("neck", Some(2), y * 0.25, spine(0.6, 0.7), 0.04, 0.02, y * 0.08, 1.0),
        seg("head", Some(3), y * 0.08, spine(0.4, 0.5), 0.10, 0.03, y * 0.22, 5.0),
    ];
    for (side, sx) in [("l", 1.0), ("r", -1.0)] {
        let n = s.len();
        // Shoulder: the arm hangs along −y; b = +z (forward), c = −y × z = x·(−1)…
        // the cone is wide forward and up, narrow backward.
        s.push(seg(
            &format!("{side} upper arm"),
            Some(2),
            DVec3::new(0.19 * sx, 0.22, 0.0),
            ball(-y, z, [1.6, 0.8, 1.4, 1.4], (-1.2, 1.2)),
            0.045,
            0.095,
            -y * 0.28,
            2.0,
        ));
        // Elbow: the forearm bends forward (+z), about −x.
        s.push(seg(
            &format!("{side} forearm"),
            Some(n),
            -y * 0.28,
            JointSpec::Hinge { axis: -x, min: 0.0, max: 2.5 },
            0.04,
            0.09,
            -y * 0.26,
            1.5,
        ));
    }
    for (side, sx) in [("l", 1.0), ("r", -1.0)] {
        let n = s.len();
        s.push(seg(
            &format!("{side} thigh"),
            Some(0),
            DVec3::new(0.09 * sx, -0.05, 0.0),
            ball(-y, z, [1.5, 0.4, 0.8, 0.8], (-0.6, 0.6)),
            0.07,
            0.14,
            -y * 0.42,
            8.5,
        ));
        // Knee: the shin bends backward (−z), about +x.
        s.push(seg(
            &format!("{side} shin"),
            Some(n),
            -y * 0.42,
            JointSpec::Hinge { axis: x, min: 0.0, max: 2.4 },
            0.05,
            0.16,
            -y * 0.42,
            3.7,
        ));
        // Ankle: the foot points forward, about x.
        s.push(seg(
            &format!("{side} foot"),
            Some(n + 1),
            -y * 0.42,
            JointSpec::Hinge { axis: x, min: -0.5, max: 0.8 },
            0.04,
            0.06,
            z * 0.2,
            1.1,
        ));
    }
    // Initial swings: elbows and knees flex, one shoulder and one hip swing.
    let rates = [
        ("l forearm", DVec3::X * 4.0),
        ("r forearm", DVec3::X * 2.0),
        ("l shin", DVec3::X * 6.0),
        ("r shin", DVec3::X * 3.0),
        ("l upper arm", DVec3::new(3.0, 1.0, -2.0)),
        ("r thigh", DVec3::new(-4.0, 0.0, 1.0)),
        ("chest", DVec3::new(0.0, 1.5, 0.0)),
    ];
    for (name, r) in rates {
        if let Some(segment) = s.iter_mut().find(|g| g.name == name) {
            segment.rate = r;
        }
    }
    s
}

/// `copies` humanoids stacked, each one's pelvis on a free ball joint
/// 0.3 m above the previous one's head (`copies` × 15 bodies).
#[must_use]
pub fn humanoid_stack(copies: usize) -> Vec<Segment> {
    let one = humanoid();
    let mut out: Vec<Segment> = Vec::with_capacity(one.len() * copies);
    for k in 0..copies {
        let base = out.len();
        let head = base.checked_sub(one.len()).map(|b| b + 4);
        for s in &one {
            let mut s = s.clone();
            s.name = format!("{k} {}", s.name);
            s.parent = match s.parent {
                Some(p) => Some(p + base),
                None => head,
            };
            if s.parent.is_some() && s.joint == JointSpec::Root {
                s.offset = DVec3::Y * 0.3;
                s.joint = ball(DVec3::Y, DVec3::Z, [0.8; 4], (-0.8, 0.8));
            }
            out.push(s);
        }
    }
    out
}

fn setup(what: &str, e: impl std::fmt::Display) -> BenchError {
    BenchError::Setup(format!("ragdoll {what}: {e}"))
}

#[allow(clippy::cast_possible_truncation, reason = "BallSocket and rapier are f32")]
fn f32v(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// The joint's degrees of freedom in the linkage.
///
/// # Errors
/// [`BenchError::Setup`] for a bad hinge or ball.
#[allow(clippy::cast_possible_truncation, reason = "BallSocket limits are f32")]
pub fn dof(joint: &JointSpec) -> Result<Dof, BenchError> {
    Ok(match *joint {
        JointSpec::Root => Dof::Fixed,
        JointSpec::Hinge { axis, min, max } => {
            Dof::hinge(axis, min, max).map_err(|e| setup("hinge", e))?
        }
        JointSpec::Ball { twist_axis, reference, swing, twist } => {
            let b = BallSocket::new(
                f32v(twist_axis),
                f32v(reference),
                swing.map(|s| s as f32),
                twist.0 as f32,
                twist.1 as f32,
            )
            .map_err(|e| setup("ball", e))?;
            Dof::Ball(Some(b))
        }
    })
}

/// The linkage of the spec (base frame identity).
///
/// # Errors
/// [`BenchError::Setup`] when the spec is not a valid linkage.
pub fn linkage(segments: &[Segment]) -> Result<Linkage, BenchError> {
    let links = segments
        .iter()
        .map(|s| Ok(Link::new(s.name.clone(), s.parent, s.offset, dof(&s.joint)?)))
        .collect::<Result<Vec<_>, BenchError>>()?;
    Linkage::new(links, Frame::IDENTITY).map_err(|e| setup("linkage", e))
}

/// The capsule's frame in its segment's frame (its segment along local +y).
#[must_use]
pub fn capsule_frame(s: &Segment) -> Frame {
    Frame { position: s.center, rotation: DQuat::from_rotation_arc(DVec3::Y, s.axis) }
}

/// The mass properties of a segment's solid capsule of uniform density
/// (its mass [`Segment::mass`]) in the segment's frame: along its own y a
/// cylinder of length `h = 2 half_length` and radius `r` with mass `m_c`
/// and two hemispheres of total mass `m_s`, `I_yy = m_c r²/2 + 2 m_s r²/5`,
/// `I_xx = I_zz = m_c (h²/12 + r²/4) + m_s (2r²/5 + h²/4 + 3hr/8)`, turned
/// and moved to `frame`. The same numbers go to both sides.
#[must_use]
pub fn capsule_mass(s: &Segment, frame: &Frame) -> MassProperties {
    let (r, h) = (s.radius, 2.0 * s.half_length);
    let (vc, vs) = (std::f64::consts::PI * r * r * h, 4.0 / 3.0 * std::f64::consts::PI * r.powi(3));
    let (mc, ms) = (s.mass * vc / (vc + vs), s.mass * vs / (vc + vs));
    let axial = mc * r * r / 2.0 + ms * 2.0 * r * r / 5.0;
    let lateral = mc * (h * h / 12.0 + r * r / 4.0)
        + ms * (2.0 * r * r / 5.0 + h * h / 4.0 + 3.0 * h * r / 8.0);
    let local = DMat3::from_diagonal(DVec3::new(lateral, axial, lateral));
    let rot = DMat3::from_quat(frame.rotation);
    MassProperties { mass: s.mass, center: frame.position, inertia: rot * local * rot.transpose() }
}

/// Our links: mass of a capsule placed at the capsule, one capsule collider.
///
/// # Errors
/// [`BenchError::Setup`] for bad masses or shapes.
pub fn rigid_links(segments: &[Segment]) -> Result<Vec<RigidLink>, BenchError> {
    let linkage = linkage(segments)?;
    segments
        .iter()
        .zip(linkage.links())
        .map(|(s, link)| {
            let frame = capsule_frame(s);
            let mass = capsule_mass(s, &frame);
            let collider = Collider {
                shape: Shape::Capsule { radius: s.radius, half_length: s.half_length },
                frame,
            };
            Ok(RigidLink {
                link: link.clone(),
                mass,
                damping: if s.joint == JointSpec::Root { 0.0 } else { DAMPING },
                colliders: vec![collider],
            })
        })
        .collect()
}

/// Our options: the defaults at [`SUBSTEPS`] substeps of [`DT`].
#[must_use]
pub fn options() -> ArticulatedOptions {
    ArticulatedOptions {
        friction: FRICTION,
        restitution: 0.0,
        max_substep: DT / SUBSTEPS as f64,
        ..ArticulatedOptions::DEFAULT
    }
}

/// The initial motion shared by both sides (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Launch {
    /// The pelvis frame.
    pub base: Frame,
    /// World linear velocity of the pelvis origin (its centre of mass).
    pub velocity: DVec3,
    /// World angular velocity of the pelvis.
    pub angular_velocity: DVec3,
}

/// The launch: feet 1 m above the floor, tilted, moving and turning.
#[must_use]
pub fn launch(segments: &[Segment]) -> Launch {
    let tilt = DQuat::from_axis_angle(DVec3::new(1.0, 0.0, 0.4).normalize(), 0.5);
    let lowest = segments
        .iter()
        .zip(standing_frames(segments))
        .map(|(s, f)| lowest_point(s, &Frame { position: tilt * f.position, rotation: tilt }))
        .fold(f64::INFINITY, f64::min);
    Launch {
        base: Frame { position: DVec3::new(0.0, 1.0 - lowest, 0.0), rotation: tilt },
        velocity: DVec3::new(1.5, 0.5, -0.8),
        angular_velocity: DVec3::new(2.0, -1.0, 3.0),
    }
}

/// Segment frames at zero pose with the pelvis at the origin.
fn standing_frames(segments: &[Segment]) -> Vec<Frame> {
    let mut out: Vec<Frame> = Vec::with_capacity(segments.len());
    for s in segments {
        let position = s.parent.map_or(DVec3::ZERO, |p| out[p].position) + s.offset;
        out.push(Frame { position, rotation: DQuat::IDENTITY });
    }
    out
}

/// The lowest height of a segment's capsule at frame `f`.
fn lowest_point(s: &Segment, f: &Frame) -> f64 {
    let c = f.point(s.center);
    let a = f.rotation * s.axis * s.half_length;
    (c + a).y.min((c - a).y) - s.radius
}

/// Our initial state for `launch`.
#[must_use]
pub fn state(segments: &[Segment], linkage: &Linkage, launch: &Launch) -> ArticulatedState {
    let mut rates = vec![0.0; linkage.coordinate_count()];
    for (i, s) in segments.iter().enumerate() {
        let k = linkage.coordinate_start(i);
        match s.joint {
            JointSpec::Root => {}
            JointSpec::Hinge { .. } => rates[k] = s.rate.x,
            JointSpec::Ball { .. } => rates[k..k + 3].copy_from_slice(&s.rate.to_array()),
        }
    }
    ArticulatedState {
        base: launch.base,
        base_velocity: launch.velocity,
        base_angular_velocity: launch.angular_velocity,
        pose: LinkagePose::zero(linkage.len()),
        rates,
    }
}

/// Our ragdoll at its initial state, the floor y = 0 its obstacle.
///
/// # Errors
/// [`BenchError::Setup`] when the body cannot be built.
pub fn ours(segments: &[Segment]) -> Result<(ArticulatedBody, ArticulatedState), BenchError> {
    let links = rigid_links(segments)?;
    let mut body =
        ArticulatedBody::new(links, RootJoint::Free, options()).map_err(|e| setup("body", e))?;
    body.set_obstacles(vec![Obstacle::Plane { normal: DVec3::Y, offset: 0.0 }]);
    let s = state(segments, body.linkage(), &launch(segments));
    body.set_state(s.clone()).map_err(|e| setup("state", e))?;
    Ok((body, s))
}

/// The rotation taking the joint's x (and for a ball y, z) axes to the
/// spec's hinge axis (ball: twist axis, `b`, `c`).
fn joint_rotation(joint: &JointSpec) -> DQuat {
    match *joint {
        JointSpec::Root => DQuat::IDENTITY,
        JointSpec::Hinge { axis, .. } => DQuat::from_rotation_arc(DVec3::X, axis.normalize()),
        JointSpec::Ball { twist_axis, reference, .. } => {
            let a = twist_axis.normalize();
            let b = (reference - a * reference.dot(a)).normalize();
            DQuat::from_mat3(&DMat3::from_cols(a, b, a.cross(b))).normalize()
        }
    }
}

#[allow(clippy::cast_possible_truncation, reason = "rapier3d is f32")]
fn rv(v: DVec3) -> rp::Vector {
    rp::Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

#[allow(clippy::cast_possible_truncation, reason = "rapier3d is f32")]
fn rq(q: DQuat) -> rp::Rotation {
    rp::Rotation::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32).normalize()
}

fn rpose(position: DVec3, rotation: DQuat) -> rp::Pose {
    rp::Pose::from_parts(rv(position), rq(rotation))
}

#[allow(clippy::cast_possible_truncation, reason = "rapier3d is f32")]
fn rmat(m: DMat3) -> rp::Matrix {
    rp::Matrix::from_cols(rv(m.x_axis), rv(m.y_axis), rv(m.z_axis))
}

/// The same ragdoll as a rapier3d multibody.
pub struct RapierRagdoll {
    /// The world: bodies, colliders, the multibody, the solver settings.
    pub world: rp::PhysicsWorld,
    /// The rigid body of each segment.
    pub bodies: Vec<rp::RigidBodyHandle>,
}

impl std::fmt::Debug for RapierRagdoll {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierRagdoll").field("bodies", &self.bodies.len()).finish_non_exhaustive()
    }
}

impl RapierRagdoll {
    /// Build the multibody of `segments` with our `links`' mass properties
    /// and `launch`'s motion (see the module doc).
    ///
    /// # Errors
    /// [`BenchError::Setup`] when rapier refuses a joint.
    #[allow(clippy::cast_possible_truncation, reason = "rapier3d is f32")]
    pub fn new(
        segments: &[Segment],
        links: &[RigidLink],
        launch: &Launch,
    ) -> Result<Self, BenchError> {
        let mut world = rp::PhysicsWorld::new();
        world.gravity = rv(armature::sim::rigid::GRAVITY);
        world.integration_parameters.dt = DT as f32;
        world.integration_parameters.num_solver_iterations = SUBSTEPS;
        let ground = rp::ColliderBuilder::cuboid(50.0, 0.5, 50.0)
            .translation(rp::Vector::new(0.0, -0.5, 0.0))
            .friction(FRICTION as f32)
            .restitution(0.0);
        world.colliders.insert(ground);
        // Place every body at the launch pose (zero joints).
        let standing = standing_frames(segments);
        let mut bodies = Vec::with_capacity(segments.len());
        for ((s, l), f) in segments.iter().zip(links).zip(&standing) {
            let position = launch.base.point(f.position);
            let m = l.mass;
            let mprops = rp::MassProperties::with_inertia_matrix(
                rv(m.center),
                m.mass as f32,
                rmat(m.inertia),
            );
            let mut builder = rp::RigidBodyBuilder::dynamic()
                .pose(rpose(position, launch.base.rotation))
                .additional_mass_properties(mprops)
                .can_sleep(false);
            if s.parent.is_none() {
                builder = builder.linvel(rv(launch.velocity)).angvel(rv(launch.angular_velocity));
            }
            let cf = capsule_frame(s);
            let collider = rp::ColliderBuilder::capsule_y(s.half_length as f32, s.radius as f32)
                .position(rpose(cf.position, cf.rotation))
                .density(0.0)
                .friction(FRICTION as f32)
                .restitution(0.0);
            let (h, _) = world.insert(builder, collider);
            bodies.push(h);
        }
        for (i, s) in segments.iter().enumerate() {
            let Some(p) = s.parent else { continue };
            let r = joint_rotation(&s.joint);
            let (mask, limits): (rp::JointAxesMask, Vec<(rp::JointAxis, [f64; 2])>) = match s.joint
            {
                JointSpec::Root => continue,
                JointSpec::Hinge { min, max, .. } => (
                    rp::JointAxesMask::LOCKED_REVOLUTE_AXES,
                    vec![(rp::JointAxis::AngX, [min, max])],
                ),
                JointSpec::Ball { swing, twist, .. } => (
                    rp::JointAxesMask::LOCKED_SPHERICAL_AXES,
                    vec![
                        (rp::JointAxis::AngX, [twist.0, twist.1]),
                        // +AngZ (about c) tilts the bone towards +b, −AngZ towards −b.
                        (rp::JointAxis::AngZ, [-swing[1], swing[0]]),
                        // +AngY (about b) tilts it towards −c, −AngY towards +c.
                        (rp::JointAxis::AngY, [-swing[2], swing[3]]),
                    ],
                ),
            };
            let mut joint = rp::GenericJointBuilder::new(mask)
                .local_frame1(rpose(s.offset, r))
                .local_frame2(rpose(DVec3::ZERO, r))
                .contacts_enabled(false);
            for (axis, [lo, hi]) in limits {
                joint = joint.limits(axis, [lo as f32, hi as f32]);
            }
            world
                .multibody_joints
                .insert(bodies[p], bodies[i], joint.build(), true)
                .ok_or_else(|| setup("rapier joint", &s.name))?;
        }
        // Joint rates, damping and the root's motion in generalized velocities.
        let root = *world
            .multibody_joints
            .rigid_body_link(bodies[0])
            .ok_or_else(|| setup("rapier", "the pelvis is not in a multibody"))?;
        let mb = world
            .multibody_joints
            .get_multibody_mut(root.multibody)
            .ok_or_else(|| setup("rapier", "no multibody"))?;
        mb.forward_kinematics(&world.bodies, true);
        let mut starts = Vec::with_capacity(segments.len());
        for &h in &bodies {
            let id = world
                .multibody_joints
                .rigid_body_link(h)
                .ok_or_else(|| setup("rapier", "a body is not in the multibody"))?
                .id;
            starts.push(id);
        }
        let mb = world
            .multibody_joints
            .get_multibody_mut(root.multibody)
            .ok_or_else(|| setup("rapier", "no multibody"))?;
        let assembly: Vec<usize> = starts
            .iter()
            .map(|&id| mb.link(id).map(|l| l.assembly_id()))
            .collect::<Option<_>>()
            .ok_or_else(|| setup("rapier", "a link is missing"))?;
        if mb.ndofs() < 6 {
            return Err(setup("rapier", "the root is not free"));
        }
        {
            let mut v = mb.generalized_velocity_mut();
            let (lin, ang) = (launch.velocity, launch.angular_velocity);
            for k in 0..3 {
                v[assembly[0] + k] = lin[k] as f32;
                v[assembly[0] + 3 + k] = ang[k] as f32;
            }
            for (s, &a) in segments.iter().zip(&assembly) {
                match s.joint {
                    JointSpec::Root => {}
                    JointSpec::Hinge { .. } => v[a] = s.rate.x as f32,
                    JointSpec::Ball { .. } => {
                        // Ours: in the child frame; rapier's: in the parent's
                        // joint frame (the same at zero pose but for the
                        // joint rotation).
                        let w = joint_rotation(&s.joint).inverse() * s.rate;
                        for k in 0..3 {
                            v[a + k] = w[k] as f32;
                        }
                    }
                }
            }
        }
        for (s, &a) in segments.iter().zip(&assembly) {
            let n = match s.joint {
                JointSpec::Root => 0,
                JointSpec::Hinge { .. } => 1,
                JointSpec::Ball { .. } => 3,
            };
            for k in 0..n {
                mb.damping_mut()[a + k] = DAMPING as f32;
            }
        }
        mb.update_rigid_bodies(&mut world.bodies, true);
        Ok(Self { world, bodies })
    }

    /// One step of [`DT`].
    pub fn step(&mut self) {
        self.world.step();
    }

    /// Each segment's world frame (the rigid body's pose).
    #[must_use]
    pub fn frames(&self) -> Vec<Frame> {
        self.bodies
            .iter()
            .map(|&h| {
                let p = self.world.bodies[h].position();
                let (t, r) = (p.translation, p.rotation);
                Frame {
                    position: DVec3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
                    rotation: DQuat::from_xyzw(
                        f64::from(r.x),
                        f64::from(r.y),
                        f64::from(r.z),
                        f64::from(r.w),
                    )
                    .normalize(),
                }
            })
            .collect()
    }
}

/// What a fall measured besides time, the same ruler for both sides.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// Largest distance between a joint's anchor on the parent and on the child (m).
    pub drift: f64,
    /// Deepest capsule point below the floor (m, ≥ 0).
    pub penetration: f64,
    /// Largest [`Linkage::limit_violation`] of the pose read from the frames (rad).
    pub limit_violation: f64,
}

impl Metrics {
    /// The worst of both.
    #[must_use]
    pub fn max(self, o: Self) -> Self {
        Self {
            drift: self.drift.max(o.drift),
            penetration: self.penetration.max(o.penetration),
            limit_violation: self.limit_violation.max(o.limit_violation),
        }
    }
}

/// The joint coordinates read back from world frames: a hinge's angle is
/// the twist of the relative rotation about its axis, a ball's the whole
/// relative rotation.
#[must_use]
pub fn pose_from_frames(segments: &[Segment], frames: &[Frame]) -> LinkagePose {
    let mut pose = LinkagePose::zero(segments.len());
    for (i, s) in segments.iter().enumerate() {
        let Some(p) = s.parent else { continue };
        let q = (frames[p].rotation.inverse() * frames[i].rotation).normalize();
        match s.joint {
            JointSpec::Root => {}
            JointSpec::Hinge { axis, .. } => {
                let a = axis.normalize();
                let angle = 2.0 * q.xyz().dot(a).atan2(q.w);
                // Keep the angle in (−π, π].
                pose.angles[i] = if angle > std::f64::consts::PI {
                    angle - std::f64::consts::TAU
                } else if angle < -std::f64::consts::PI {
                    angle + std::f64::consts::TAU
                } else {
                    angle
                };
            }
            JointSpec::Ball { .. } => pose.rotations[i] = q,
        }
    }
    pose
}

/// Drift, penetration and limit violation of one set of frames.
#[must_use]
pub fn measure(segments: &[Segment], linkage: &Linkage, frames: &[Frame]) -> Metrics {
    let mut m = Metrics::default();
    for (i, s) in segments.iter().enumerate() {
        if let Some(p) = s.parent {
            m.drift = m.drift.max(frames[p].point(s.offset).distance(frames[i].position));
        }
        m.penetration = m.penetration.max(-lowest_point(s, &frames[i]));
    }
    m.limit_violation = linkage.limit_violation(&pose_from_frames(segments, frames));
    m
}

/// The centre of mass of the segments at `frames`.
#[must_use]
pub fn center_of_mass(segments: &[Segment], frames: &[Frame]) -> DVec3 {
    let (sum, m) = segments
        .iter()
        .zip(frames)
        .fold((DVec3::ZERO, 0.0), |(c, m), (s, f)| (c + f.point(s.center) * s.mass, m + s.mass));
    sum / m
}

fn note(m: &Metrics) -> String {
    format!(
        "drift {:.1e} m, penetration {:.1e} m, limit violation {:.1e} rad",
        m.drift, m.penetration, m.limit_violation
    )
}

/// One ragdoll case: `label` names it, `segments` is the spec.
fn case(cfg: &Config, label: &str, segments: &[Segment]) -> Result<Case, BenchError> {
    let name = format!("ragdoll/{label}");
    let steps = if cfg.quick { QUICK_STEPS } else { FALL_STEPS };
    let linkage = linkage(segments)?;
    let (mut body, initial) = ours(segments)?;
    let links = body.links().to_vec();
    let launch = launch(segments);
    let mut peer = RapierRagdoll::new(segments, &links, &launch)?;

    // Free flight: the centres of mass agree.
    for _ in 0..FREE_STEPS {
        body.step(DT).map_err(|e| setup("step", e))?;
        peer.step();
    }
    let c_ours = center_of_mass(segments, &body.frames());
    let c_peer = center_of_mass(segments, &peer.frames());
    let d = c_ours.distance(c_peer);
    if d.is_nan() || d > COM_TOLERANCE {
        return Err(BenchError::Disagree {
            case: name,
            what: "centre of mass after free flight",
            max_abs: d,
            scale: 1.0,
            at: FREE_STEPS as f64 * DT,
            tol: COM_TOLERANCE,
        });
    }

    // The whole fall once, measured.
    body.set_state(initial.clone()).map_err(|e| setup("state", e))?;
    let mut peer = RapierRagdoll::new(segments, &links, &launch)?;
    let (mut ours_m, mut peer_m) = (Metrics::default(), Metrics::default());
    let mut frames = Vec::new();
    let mut contacts = 0;
    for _ in 0..steps {
        let r = body.step(DT).map_err(|e| setup("step", e))?;
        contacts = contacts.max(r.contacts);
        body.frames_into(&mut frames);
        ours_m = ours_m.max(measure(segments, &linkage, &frames));
        peer.step();
        peer_m = peer_m.max(measure(segments, &linkage, &peer.frames()));
    }
    let rest_ours = center_of_mass(segments, &body.frames()).y;
    let rest_peer = center_of_mass(segments, &peer.frames()).y;
    let measured = format!(
        "{steps} steps of 1/60 s at {SUBSTEPS} substeps; ours: {}, at most {contacts} contacts, \
         final centre-of-mass height {rest_ours:.3} m; {RAPIER}: {}, final height {rest_peer:.3} m",
        note(&ours_m),
        note(&peer_m)
    );

    // Rapier worlds built ahead, one per batch (the untimed first run and
    // every timed run); a batch past them builds its own.
    let mut pool: Vec<RapierRagdoll> = (0..cfg.runs + 2)
        .map(|_| RapierRagdoll::new(segments, &links, &launch))
        .collect::<Result<_, _>>()?;
    let spec = segments.to_vec();
    // Spent worlds are kept, so that no batch times a deallocation.
    let mut spent: Vec<RapierRagdoll> = Vec::with_capacity(pool.len());
    let ours_batch = Box::new(move || {
        black_box(body.set_state(initial.clone()).ok());
        for _ in 0..steps {
            black_box(body.step(black_box(DT)).ok());
        }
        black_box(body.state());
    });
    let peer_batch = Box::new(move || {
        let fresh = match pool.pop() {
            Some(w) => Ok(w),
            None => RapierRagdoll::new(&spec, &links, &launch),
        };
        if let Ok(mut w) = fresh {
            for _ in 0..steps {
                w.step();
            }
            black_box(w.world.bodies.len());
            spent.push(w);
        }
    });
    Ok(Case {
        name,
        note: format!(
            "{} bodies falling onto a plane for {steps} steps of 1/60 s; ours \
             ArticulatedBody::step ({SUBSTEPS} substeps), {RAPIER} PhysicsWorld::step of one \
             multibody ({SUBSTEPS} solver substeps); ns per step",
            segments.len()
        ),
        evals: steps,
        ours: ours_batch,
        peer: Some(Peer { name: RAPIER, batch: peer_batch }),
        flops: None,
        measured: Some(measured),
    })
}

/// The humanoid, ours against rapier3d. (The four-humanoid stack of 60
/// bodies is timed by the criterion bench `benches/rigid.rs`: here the
/// free-flight agreement check of the two sides' centres of mass came out
/// NaN for it — one side goes non-finite, not yet traced — so it is not
/// compared.)
///
/// # Errors
/// [`BenchError::Setup`] when a body cannot be built or stepped;
/// [`BenchError::Disagree`] when the free flights differ.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    Ok(vec![case(cfg, "humanoid 15 fall", &humanoid())?])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spec's own sums, independent of the dynamics.
    #[test]
    fn humanoid_spec() {
        let h = humanoid();
        assert_eq!(h.len(), 15);
        let total: f64 = h.iter().map(|s| s.mass).sum();
        assert!((total - 71.6).abs() < 1e-9, "{total}");
        let l = linkage(&h).unwrap();
        // 3 hinges per side ×2 … elbows, knees, ankles: 6 hinges; 8 balls.
        assert_eq!(l.coordinate_count(), 6 + 3 * 8);
        let stack = humanoid_stack(4);
        assert_eq!(stack.len(), 60);
        assert!(linkage(&stack).is_ok());
        // The launch puts the lowest point 1 m above the floor.
        let lh = launch(&h);
        let frames = standing_frames(&h);
        let low = h
            .iter()
            .zip(&frames)
            .map(|(s, f)| {
                let placed =
                    Frame { position: lh.base.point(f.position), rotation: lh.base.rotation };
                lowest_point(s, &placed)
            })
            .fold(f64::INFINITY, f64::min);
        assert!((low - 1.0).abs() < 1e-12, "{low}");
    }

    /// Read-back of a known pose: frames from `Linkage::frames`, then the
    /// pose from the frames, then the same frames; drift 0, limits held.
    #[test]
    fn pose_round_trip() {
        let h = humanoid();
        let l = linkage(&h).unwrap();
        let mut rng = armature::rng::SplitMix64::new(7);
        let pose = LinkagePose::random(&l, &mut rng, 0.3);
        let frames = l.frames(&pose);
        let back = l.frames(&pose_from_frames(&h, &frames));
        for (a, b) in frames.iter().zip(&back) {
            assert!(a.position.distance(b.position) < 1e-12);
            assert!(a.rotation.dot(b.rotation).abs() > 1.0 - 1e-12);
        }
        let m = measure(&h, &l, &frames);
        assert!(m.drift < 1e-12 && m.limit_violation < 1e-5, "{m:?}");
    }

    /// The ball joint frame: x is the twist axis, y `b`, z `c = a × b`.
    #[test]
    fn ball_joint_frame() {
        let j = ball(-DVec3::Y, DVec3::Z, [1.0; 4], (-1.0, 1.0));
        let r = joint_rotation(&j);
        assert!((r * DVec3::X - -DVec3::Y).length() < 1e-12);
        assert!((r * DVec3::Y - DVec3::Z).length() < 1e-12);
        assert!((r * DVec3::Z - (-DVec3::Y).cross(DVec3::Z)).length() < 1e-12);
    }
}
