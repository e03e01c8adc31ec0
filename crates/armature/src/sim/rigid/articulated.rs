//! Reduced coordinates: an articulated body stepped by Featherstone's
//! articulated-body algorithm.
//!
//! Chapter 21, "Modeling Techniques", names the formulation in which a
//! root bone moves freely and the other bones are slaved to it by their
//! rotation about the pivot with the parent; this module is that
//! formulation. The joints cannot drift apart: the link frames are computed
//! from the joint coordinates, so the joints are not variables.
//!
//! # Conventions
//!
//! * The tree is an inverse-kinematics [`Linkage`] built from each
//!   [`RigidLink::link`] with the base frame [`Frame::IDENTITY`]; the world
//!   frame of link `i` is `state.base ∘ linkage frame i` (the linkage's
//!   [`Linkage::frames`] placed by [`ArticulatedState::base`]). Links are
//!   stored parents first.
//! * [`RigidLink::mass`] is given in the link's frame (origin at its
//!   joint). [`RigidLink::damping`] (N·m·s/rad) acts on the joint's
//!   rate(s); it is applied implicitly (as a joint-space "armature" term
//!   `h·d` in the articulated-body algorithm), so any value is stable.
//! * [`RootJoint::Fixed`] holds the base frame at a given frame (a
//!   pendulum's pivot); [`RootJoint::Free`] makes the base a free 6-DOF
//!   body: [`ArticulatedState::base_velocity`] is the world linear velocity
//!   of the base origin and [`ArticulatedState::base_angular_velocity`] the
//!   world angular velocity. The base itself has no mass, so a free root
//!   needs a root link with a [`Dof::Fixed`] joint (a ragdoll's pelvis)
//!   that carries the base's mass.
//! * [`ArticulatedState::rates`] has [`Linkage::coordinate_count`] entries
//!   in the linkage's coordinate order ([`Linkage::coordinate_start`]): a
//!   hinge's `dθ/dt`; a ball's angular velocity of the child relative to
//!   its parent, expressed in the child link's frame (3 entries). Ball
//!   rotations integrate on the unit quaternion by the exponential map
//!   (`q ← q · exp(h ω)`), renormalised.
//! * Internally the generalized velocity is `ν = (ω_base, v_base, rates)`
//!   for a free root (`rates` alone for a fixed one) and every spatial
//!   quantity is in world axes about the world origin (Featherstone,
//!   "Rigid Body Dynamics Algorithms", 2008, Chapter 2), so no coordinate
//!   transforms are needed between links.
//! * Contact normals point from the obstacle (or from the other link) to
//!   the link; a positive depth is a penetration.
//!
//! # Dynamics
//!
//! The unconstrained accelerations come from the articulated-body
//! algorithm (Featherstone 2008, Table 7.1; the floating base as in Section
//! 9.3: the base's articulated inertia solves for its acceleration), O(n).
//! When constraints are active the joint-space mass matrix `M(q)` (with the
//! free base's 6 DOF) comes from the composite-rigid-body algorithm (Table
//! 6.2) and is factored by Cholesky.
//!
//! Each substep of [`ArticulatedBody::step`]:
//!
//! 1. the unconstrained velocity update: [`Integrator::SymplecticEuler`]
//!    (`ν ← ν + h·a(q, ν)` with implicit damping, then `q ← q ⊕ h·ν`) or
//!    [`Integrator::Midpoint`], the implicit midpoint rule solved by
//!    fixed-point iteration (`ν_m = ν + (h/2)·a(q ⊕ (h/2)ν_m, ν_m)`,
//!    `q ← q ⊕ h·ν_m`, `ν ← 2ν_m − ν`; symmetric, second order, so the
//!    energy error stays O(h²): Hairer–Lubich–Wanner, "Geometric Numerical
//!    Integration", Chapters V and XI);
//! 2. constraints: joint limits that the predicted step would cross
//!    (hinge ranges; ball swing–twist limits of the [`BallSocket`]
//!    linearised along the direction of the overshoot) and contacts (the
//!    built-in gatherer runs [`contact::collide`] for every collider
//!    against every obstacle, and [`contact::collide_pair`] for
//!    non-adjacent link pairs when [`ArticulatedOptions::self_collision`]),
//!    with Coulomb friction on a four-sided pyramid and restitution above
//!    [`RESTITUTION_SPEED`], solved at velocity level by projected
//!    Gauss–Seidel on the Delassus operator `J M⁻¹ Jᵀ`; the velocity used
//!    for the position update (and the end velocity) receive `M⁻¹ Jᵀ λ`;
//! 3. positions are integrated, then projected: penetrations deeper than
//!    [`CONTACT_SLOP`] are removed by a mass-weighted position correction
//!    (post-stabilisation, positions only, no velocity added), and joints
//!    outside their limits are clamped (hinges in `f64`, balls by
//!    [`BallSocket::project`]) with the rate pushing outward removed.
//!
//! The state is checked finite after every substep; a step that produces a
//! non-finite state is undone and reported as an error.

#[path = "spatial.rs"]
mod spatial;

use self::spatial::{cholesky, cholesky_solve, Mat6, SVec};
use super::body::MassProperties;
use super::contact::{self, Collider, ContactPoint, Obstacle, Shape};
use crate::anim::ik::{Dof, Frame, Link, Linkage, LinkagePose};
use crate::anim::BallSocket;
use crate::error::SimError;
use crate::limits::LimitError;
use crate::limits::Limits;
use glam::{DMat3, DQuat, DVec3};

/// Contacts within this distance (m) of touching are gathered
/// (speculatively: a separated contact only forbids closing the gap faster
/// than it can be closed in one substep).
pub const CONTACT_MARGIN: f64 = 0.02;

/// Penetration (m) the position correction leaves in place so resting
/// contacts stay detected.
pub const CONTACT_SLOP: f64 = 1e-4;

/// Approach speed (m/s) below which restitution is not applied.
pub const RESTITUTION_SPEED: f64 = 0.05;

/// The radius of a [`ArticulatedBody::planar_chain`] rod's collision
/// capsule, as a fraction of its length.
pub const CHAIN_COLLIDER_RADIUS: f64 = 0.04;

/// How the articulated body is attached to the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RootJoint {
    /// The base frame is held at this frame (a pendulum's pivot).
    Fixed(Frame),
    /// The base frame is a free 6-DOF body.
    Free,
}

/// One link of an articulated body: its joint, mass and colliders.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidLink {
    /// The joint and its place in the tree.
    pub link: Link,
    /// Mass properties in the link's frame (origin at its joint).
    pub mass: MassProperties,
    /// Viscous damping on the joint's rate(s), N·m·s/rad (0 for none).
    pub damping: f64,
    /// Collision shapes placed in the link's frame.
    pub colliders: Vec<Collider>,
}

/// The time integrator of the unconstrained dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: velocity first, then position.
    SymplecticEuler,
    /// The implicit midpoint rule, by fixed-point iteration (second order,
    /// symmetric).
    Midpoint,
}

/// Options of an [`ArticulatedBody`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArticulatedOptions {
    /// Gravity, m/s².
    pub gravity: DVec3,
    /// The time integrator.
    pub integrator: Integrator,
    /// Whether joint limits are enforced.
    pub limits: bool,
    /// Whether non-adjacent links collide with each other.
    pub self_collision: bool,
    /// Coefficient of restitution of contacts, in `[0, 1]`.
    pub restitution: f64,
    /// Coulomb friction coefficient of contacts (≥ 0).
    pub friction: f64,
    /// Projected Gauss–Seidel sweeps per constraint solve (≥ 1).
    pub iterations: usize,
    /// The longest substep, s.
    pub max_substep: f64,
    /// The most substeps one call of [`ArticulatedBody::step`] may take.
    pub max_substeps: usize,
}

impl ArticulatedOptions {
    /// Earth gravity, symplectic Euler, limits on, no self-collision, no
    /// restitution, friction 0.8, 20 sweeps, substeps of at most 1/240 s,
    /// at most 64 of them.
    pub const DEFAULT: Self = Self {
        gravity: super::GRAVITY,
        integrator: Integrator::SymplecticEuler,
        limits: true,
        self_collision: false,
        restitution: 0.0,
        friction: 0.8,
        iterations: 60,
        max_substep: 1.0 / 240.0,
        max_substeps: 64,
    };
}

impl Default for ArticulatedOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The state of an articulated body (see the module doc for the layout).
#[derive(Debug, Clone, PartialEq)]
pub struct ArticulatedState {
    /// The base frame in the world.
    pub base: Frame,
    /// World linear velocity of the base origin (zero for a fixed root).
    pub base_velocity: DVec3,
    /// World angular velocity of the base (zero for a fixed root).
    pub base_angular_velocity: DVec3,
    /// The joint coordinates.
    pub pose: LinkagePose,
    /// The joint rates, in the linkage's coordinate order.
    pub rates: Vec<f64>,
}

/// What one call of [`ArticulatedBody::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArticulatedReport {
    /// Substeps taken.
    pub substeps: usize,
    /// Contact points in the last substep.
    pub contacts: usize,
    /// How far outside the joint limits the final state is, radians.
    pub limit_violation: f64,
    /// The deepest penetration met during the step (m), before correction.
    pub penetration: f64,
    /// Kinetic energy after the step, J.
    pub kinetic: f64,
    /// Potential energy after the step, J.
    pub potential: f64,
}

/// What a joint is, resolved once.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Joint {
    Fixed,
    Hinge { axis: DVec3, min: f64, max: f64 },
    Ball(Option<BallSocket>),
}

/// Per-link constants.
#[derive(Debug, Clone, Copy)]
struct LinkData {
    parent: Option<usize>,
    joint: Joint,
    /// Number of coordinates (0, 1, 3).
    dof: usize,
    /// Index of the first coordinate in the generalized velocity.
    gen: usize,
    mass: f64,
    center: DVec3,
    inertia: DMat3,
    damping: f64,
}

/// Per-link kinematic and articulated-body buffers.
#[derive(Debug, Clone, Default)]
struct Kin {
    local: Vec<Frame>,
    frames: Vec<Frame>,
    s: Vec<[SVec; 3]>,
    v: Vec<SVec>,
    c: Vec<SVec>,
    inertia: Vec<Mat6>,
    ia: Vec<Mat6>,
    pa: Vec<SVec>,
    u_cols: Vec<[SVec; 3]>,
    dinv: Vec<DMat3>,
    u: Vec<DVec3>,
    acc: Vec<SVec>,
    /// Base origin, angular velocity, linear velocity of the origin.
    base_pos: DVec3,
    omega: DVec3,
    vb: DVec3,
    v0: SVec,
    c0: SVec,
}

/// A constraint row `J ν ≥ b` (normal, limit) or a friction row bounded by
/// `μ λ_normal`.
#[derive(Debug, Clone, Copy)]
struct Row {
    friction: Option<(usize, f64)>,
    b: f64,
    diag: f64,
}

/// Buffers of one step, kept between steps.
#[derive(Debug, Clone, Default)]
struct Work {
    kin: Kin,
    nu: Vec<f64>,
    nu_pos: Vec<f64>,
    nu_new: Vec<f64>,
    nu_mid: Vec<f64>,
    qdd: Vec<f64>,
    mass: Vec<f64>,
    jac: Vec<f64>,
    wm: Vec<f64>,
    rows: Vec<Row>,
    lambda: Vec<f64>,
    pose_tmp: Option<LinkagePose>,
    contacts: Vec<ContactPoint>,
    prev: Option<ArticulatedState>,
}

/// The colliders and obstacles of the built-in contact gatherer.
#[derive(Debug, Clone, Default)]
struct Environment {
    colliders: Vec<(usize, Collider)>,
    obstacles: Vec<Obstacle>,
    self_collision: bool,
    parents: Vec<Option<usize>>,
}

impl Environment {
    fn gather(&self, frames: &[Frame], out: &mut Vec<ContactPoint>) {
        if !self.obstacles.is_empty() {
            for (link, collider) in &self.colliders {
                for obstacle in &self.obstacles {
                    contact::collide(
                        *link,
                        collider,
                        &frames[*link],
                        obstacle,
                        CONTACT_MARGIN,
                        out,
                    );
                }
            }
        }
        if self.self_collision {
            for (ia, (a, ca)) in self.colliders.iter().enumerate() {
                for (b, cb) in &self.colliders[ia + 1..] {
                    let adjacent =
                        a == b || self.parents[*a] == Some(*b) || self.parents[*b] == Some(*a);
                    if !adjacent {
                        contact::collide_pair(
                            *a,
                            ca,
                            &frames[*a],
                            *b,
                            cb,
                            &frames[*b],
                            CONTACT_MARGIN,
                            out,
                        );
                    }
                }
            }
        }
    }
}

/// A tree of rigid links in reduced coordinates (see the module doc).
#[derive(Debug, Clone)]
pub struct ArticulatedBody {
    linkage: Linkage,
    links: Vec<RigidLink>,
    data: Vec<LinkData>,
    root: RootJoint,
    options: ArticulatedOptions,
    state: ArticulatedState,
    env: Environment,
    contacts: Vec<ContactPoint>,
    /// Size of the generalized velocity.
    nv: usize,
    /// 6 for a free root, 0 for a fixed one.
    nb: usize,
    work: Work,
}

fn field_err(field: String, expected: &'static str, value: impl std::fmt::Debug) -> SimError {
    SimError::Field { field, expected, value: format!("{value:?}") }
}

fn check_frame(field: &str, f: &Frame) -> Result<Frame, SimError> {
    if !f.position.is_finite() {
        return Err(field_err(format!("{field}.position"), "finite", f.position));
    }
    let len = f.rotation.length();
    if !f.rotation.is_finite() || (len - 1.0).abs() > 1e-6 {
        return Err(field_err(format!("{field}.rotation"), "a finite unit quaternion", f.rotation));
    }
    Ok(Frame { position: f.position, rotation: f.rotation / len })
}

/// Checks mass properties: positive finite mass, finite centre, symmetric
/// positive-definite inertia obeying the triangle inequality.
fn check_mass(i: usize, m: &MassProperties) -> Result<(), SimError> {
    if !(m.mass.is_finite() && m.mass > 0.0) {
        return Err(field_err(format!("links[{i}].mass.mass"), "positive and finite", m.mass));
    }
    if !m.center.is_finite() {
        return Err(field_err(format!("links[{i}].mass.center"), "finite", m.center));
    }
    let t = m.inertia;
    let scale = t.x_axis.x.abs() + t.y_axis.y.abs() + t.z_axis.z.abs();
    let sym = (t - t.transpose()).to_cols_array().iter().fold(0.0_f64, |a, &x| a.max(x.abs()));
    let mut dense = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            dense[r * 3 + c] = t.col(c)[r];
        }
    }
    let spd = t.is_finite() && scale > 0.0 && sym <= 1e-9 * scale && cholesky(&mut dense, 3);
    if !spd {
        return Err(field_err(
            format!("links[{i}].mass.inertia"),
            "a finite symmetric positive-definite 3 × 3 matrix",
            t,
        ));
    }
    Ok(())
}

fn check_options(o: &ArticulatedOptions) -> Result<(), SimError> {
    if !o.gravity.is_finite() {
        return Err(field_err("options.gravity".into(), "finite", o.gravity));
    }
    if !(o.restitution.is_finite() && (0.0..=1.0).contains(&o.restitution)) {
        return Err(field_err("options.restitution".into(), "in [0, 1]", o.restitution));
    }
    if !(o.friction.is_finite() && o.friction >= 0.0) {
        return Err(field_err("options.friction".into(), "non-negative and finite", o.friction));
    }
    if o.iterations == 0 || o.iterations > 10_000 {
        return Err(field_err("options.iterations".into(), "in 1..=10000", o.iterations));
    }
    if !(o.max_substep.is_finite() && o.max_substep > 0.0) {
        return Err(field_err("options.max_substep".into(), "positive and finite", o.max_substep));
    }
    if o.max_substeps == 0 {
        return Err(field_err("options.max_substeps".into(), "at least 1", o.max_substeps));
    }
    if o.max_substeps > Limits::current().max_substeps {
        return Err(SimError::Limit(LimitError {
            limit: "max_substeps",
            what: "options.max_substeps",
            value: o.max_substeps as u64,
            max: Limits::current().max_substeps as u64,
        }));
    }
    Ok(())
}

/// The spatial motion of the base's six coordinates `(ω, v_base)`.
fn base_column(k: usize, base_pos: DVec3) -> SVec {
    if k < 3 {
        let e = DVec3::AXES[k];
        SVec::new(e, base_pos.cross(e))
    } else {
        SVec::new(DVec3::ZERO, DVec3::AXES[k - 3])
    }
}

impl ArticulatedBody {
    /// An articulated body from its links (parents first) and its root.
    ///
    /// # Errors
    /// [`SimError::Rig`] for no links, a bad parent, a bad offset, rest
    /// rotation or hinge (from [`Linkage::new`]); [`SimError::Field`] for a
    /// mass that is not positive and finite, an inertia that is not
    /// symmetric positive definite, a negative or non-finite damping, a
    /// fixed root frame that is not finite with a unit rotation, a free
    /// root without a fixed-joint root link, or a bad option;
    /// [`SimError::Limit`] for `options.max_substeps` past the limits.
    pub fn new(
        links: Vec<RigidLink>,
        root: RootJoint,
        options: ArticulatedOptions,
    ) -> Result<Self, SimError> {
        check_options(&options)?;
        let linkage =
            Linkage::new(links.iter().map(|l| l.link.clone()).collect(), Frame::IDENTITY)?;
        let root = match root {
            RootJoint::Fixed(f) => RootJoint::Fixed(check_frame("root", &f)?),
            RootJoint::Free => RootJoint::Free,
        };
        let nb = if root == RootJoint::Free { 6 } else { 0 };
        let mut data = Vec::with_capacity(links.len());
        for (i, (rl, l)) in links.iter().zip(linkage.links()).enumerate() {
            check_mass(i, &rl.mass)?;
            if !(rl.damping.is_finite() && rl.damping >= 0.0) {
                return Err(field_err(
                    format!("links[{i}].damping"),
                    "non-negative and finite",
                    rl.damping,
                ));
            }
            let joint = match l.dof {
                Dof::Fixed => Joint::Fixed,
                Dof::Hinge { axis, min, max } => Joint::Hinge { axis, min, max },
                Dof::Ball(b) => Joint::Ball(b),
            };
            data.push(LinkData {
                parent: l.parent,
                joint,
                dof: l.dof.count(),
                gen: nb + linkage.coordinate_start(i),
                mass: rl.mass.mass,
                center: rl.mass.center,
                inertia: rl.mass.inertia,
                damping: rl.damping,
            });
        }
        if nb == 6 && !data.iter().any(|d| d.parent.is_none() && d.joint == Joint::Fixed) {
            return Err(field_err(
                "links".into(),
                "a root link (parent None) with a Fixed joint to carry the free base",
                linkage
                    .links()
                    .iter()
                    .map(|l| (&l.name, l.parent, l.dof.count()))
                    .collect::<Vec<_>>(),
            ));
        }
        let n = links.len();
        let nv = nb + linkage.coordinate_count();
        let base = match root {
            RootJoint::Fixed(f) => f,
            RootJoint::Free => Frame::IDENTITY,
        };
        let state = ArticulatedState {
            base,
            base_velocity: DVec3::ZERO,
            base_angular_velocity: DVec3::ZERO,
            pose: LinkagePose::zero(n),
            rates: vec![0.0; linkage.coordinate_count()],
        };
        let env = Environment {
            colliders: links
                .iter()
                .enumerate()
                .flat_map(|(i, l)| l.colliders.iter().map(move |c| (i, c.clone())))
                .collect(),
            obstacles: Vec::new(),
            self_collision: options.self_collision,
            parents: data.iter().map(|d| d.parent).collect(),
        };
        let mut body = Self {
            linkage,
            links,
            data,
            root,
            options,
            state,
            env,
            contacts: Vec::new(),
            nv,
            nb,
            work: Work::default(),
        };
        body.work = body.new_work();
        Ok(body)
    }

    fn new_work(&self) -> Work {
        let n = self.links.len();
        let nv = self.nv;
        let kin = Kin {
            local: Vec::with_capacity(n),
            frames: Vec::with_capacity(n),
            s: vec![[SVec::ZERO; 3]; n],
            v: vec![SVec::ZERO; n],
            c: vec![SVec::ZERO; n],
            inertia: vec![Mat6::ZERO; n],
            ia: vec![Mat6::ZERO; n],
            pa: vec![SVec::ZERO; n],
            u_cols: vec![[SVec::ZERO; 3]; n],
            dinv: vec![DMat3::ZERO; n],
            u: vec![DVec3::ZERO; n],
            acc: vec![SVec::ZERO; n],
            ..Kin::default()
        };
        Work {
            kin,
            nu: vec![0.0; nv],
            nu_pos: vec![0.0; nv],
            nu_new: vec![0.0; nv],
            nu_mid: vec![0.0; nv],
            qdd: vec![0.0; nv],
            mass: vec![0.0; nv * nv],
            pose_tmp: Some(self.state.pose.clone()),
            prev: Some(self.state.clone()),
            ..Work::default()
        }
    }

    /// The planar chain: rods hanging along `−y` from the root, each a
    /// hinge about `+z` with a range of ±1000 rad (limits in effect off),
    /// thin uniform rods (the inertia of a solid cylinder of radius 1 % of
    /// its length), each joint at the end of the previous rod, colliding
    /// as capsules of radius [`CHAIN_COLLIDER_RADIUS`] × its length. With a
    /// free root the first rod is welded to the free base (which carries
    /// its orientation); with a fixed one it swings on its hinge. Motion
    /// stays in the plane `z = 0`.
    ///
    /// # Errors
    /// [`SimError::Field`] for lengths and masses of different counts or
    /// that are not positive and finite; the errors of
    /// [`ArticulatedBody::new`].
    pub fn planar_chain(
        lengths: &[f64],
        masses: &[f64],
        root: RootJoint,
        options: ArticulatedOptions,
    ) -> Result<Self, SimError> {
        if lengths.len() != masses.len() {
            return Err(field_err(
                "masses".into(),
                "one entry per rod length",
                (lengths.len(), masses.len()),
            ));
        }
        let mut links = Vec::with_capacity(lengths.len());
        for (i, (&l, &m)) in lengths.iter().zip(masses).enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(field_err(format!("lengths[{i}]"), "positive and finite", l));
            }
            if !(m.is_finite() && m > 0.0) {
                return Err(field_err(format!("masses[{i}]"), "positive and finite", m));
            }
            let r = 0.01 * l;
            let across = m * (3.0 * r * r + l * l) / 12.0;
            let along = 0.5 * m * r * r;
            let offset = if i == 0 { DVec3::ZERO } else { DVec3::new(0.0, -lengths[i - 1], 0.0) };
            // A free chain's first rod rides on the free base, which
            // carries its orientation.
            let dof = if i == 0 && matches!(root, RootJoint::Free) {
                Dof::Fixed
            } else {
                Dof::hinge(DVec3::Z, -1000.0, 1000.0)?
            };
            let capsule = Collider {
                shape: Shape::Capsule { radius: CHAIN_COLLIDER_RADIUS * l, half_length: 0.5 * l },
                frame: Frame {
                    position: DVec3::new(0.0, -0.5 * l, 0.0),
                    rotation: DQuat::IDENTITY,
                },
            };
            links.push(RigidLink {
                link: Link::new(format!("rod{i}"), i.checked_sub(1), offset, dof),
                mass: MassProperties {
                    mass: m,
                    center: DVec3::new(0.0, -0.5 * l, 0.0),
                    inertia: DMat3::from_diagonal(DVec3::new(across, along, across)),
                },
                damping: 0.0,
                colliders: vec![capsule],
            });
        }
        Self::new(links, root, options)
    }

    /// The linkage the body is built on.
    #[must_use]
    pub fn linkage(&self) -> &Linkage {
        &self.linkage
    }

    /// The links as given.
    #[must_use]
    pub fn links(&self) -> &[RigidLink] {
        &self.links
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &ArticulatedOptions {
        &self.options
    }

    /// The root joint.
    #[must_use]
    pub fn root(&self) -> RootJoint {
        self.root
    }

    /// The current state.
    #[must_use]
    pub fn state(&self) -> &ArticulatedState {
        &self.state
    }

    /// Replaces the state.
    ///
    /// # Errors
    /// [`SimError::Field`] for arrays of the wrong length, non-finite
    /// values, rotations that are not unit quaternions, a fixed root whose
    /// base or base velocities differ from the root's, or (with
    /// `options.limits`) a joint outside its limits by more than 1e-6 rad,
    /// naming the joint.
    pub fn set_state(&mut self, state: ArticulatedState) -> Result<(), SimError> {
        let n = self.links.len();
        let nc = self.linkage.coordinate_count();
        for (field, got, want) in [
            ("state.pose.angles", state.pose.angles.len(), n),
            ("state.pose.rotations", state.pose.rotations.len(), n),
            ("state.rates", state.rates.len(), nc),
        ] {
            if got != want {
                return Err(field_err(
                    field.into(),
                    "one entry per link (rates: per coordinate)",
                    got,
                ));
            }
        }
        let base = check_frame("state.base", &state.base)?;
        for (field, v) in [
            ("state.base_velocity", state.base_velocity),
            ("state.base_angular_velocity", state.base_angular_velocity),
        ] {
            if !v.is_finite() {
                return Err(field_err(field.into(), "finite", v));
            }
        }
        if let RootJoint::Fixed(f) = self.root {
            if base.position != f.position
                || base.rotation.dot(f.rotation).abs() < 1.0 - 1e-12
                || state.base_velocity != DVec3::ZERO
                || state.base_angular_velocity != DVec3::ZERO
            {
                return Err(field_err(
                    "state.base".into(),
                    "the fixed root's frame, at rest",
                    (base, state.base_velocity, state.base_angular_velocity),
                ));
            }
        }
        for (i, &a) in state.pose.angles.iter().enumerate() {
            if !a.is_finite() {
                return Err(field_err(format!("state.pose.angles[{i}]"), "finite", a));
            }
        }
        let mut state = state;
        for (i, q) in state.pose.rotations.iter_mut().enumerate() {
            let len = q.length();
            if !q.is_finite() || (len - 1.0).abs() > 1e-6 {
                return Err(field_err(
                    format!("state.pose.rotations[{i}]"),
                    "a finite unit quaternion",
                    *q,
                ));
            }
            *q /= len;
        }
        for (i, &r) in state.rates.iter().enumerate() {
            if !r.is_finite() {
                return Err(field_err(format!("state.rates[{i}]"), "finite", r));
            }
        }
        if self.options.limits {
            for (i, l) in self.linkage.links().iter().enumerate() {
                let excess = joint_excess(&self.data[i].joint, &state.pose, i);
                if excess > 1e-6 {
                    return Err(SimError::Field {
                        field: format!("state.pose (joint {:?})", l.name),
                        expected: "inside the joint's limits (to 1e-6 rad)",
                        value: format!("{excess} rad outside"),
                    });
                }
            }
        }
        state.base = base;
        self.state = state;
        Ok(())
    }

    /// Replaces the obstacles the built-in contact gatherer tests.
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) {
        self.env.obstacles = obstacles;
    }

    /// The obstacles.
    #[must_use]
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.env.obstacles
    }

    /// Advances by `dt` with the built-in contacts (every collider against
    /// every obstacle, and link pairs with `self_collision`).
    ///
    /// # Errors
    /// See [`ArticulatedBody::step_with_contacts`].
    pub fn step(&mut self, dt: f64) -> Result<ArticulatedReport, SimError> {
        let env = std::mem::take(&mut self.env);
        let result =
            if env.colliders.is_empty() || (env.obstacles.is_empty() && !env.self_collision) {
                self.step_with_contacts(dt, &mut |_, _| {})
            } else {
                self.step_with_contacts(dt, &mut |frames, out| env.gather(frames, out))
            };
        self.env = env;
        result
    }

    /// Advances by `dt`, the contact points supplied by `gather` (given the
    /// world frames of the links, it appends the contacts; normals from the
    /// obstacle or other link to the link, depth positive in penetration).
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a bad `dt`; [`SimError::Limit`] when `dt`
    /// needs more than `options.max_substeps` substeps, or the contacts more
    /// constraint rows than [`Limits::max_constraints`];
    /// [`SimError::Field`] for a non-finite contact;
    /// [`SimError::NotFinite`] when a substep produced a non-finite state
    /// (the state before that substep is kept).
    pub fn step_with_contacts(
        &mut self,
        dt: f64,
        gather: &mut dyn FnMut(&[Frame], &mut Vec<ContactPoint>),
    ) -> Result<ArticulatedReport, SimError> {
        let dt = super::check_step(dt)?;
        let ratio = (dt / self.options.max_substep).ceil();
        let max = self.options.max_substeps.min(Limits::current().max_substeps);
        if !(ratio <= max as f64) {
            return Err(SimError::Limit(LimitError {
                limit: "max_substeps",
                what: "articulated substeps",
                value: if ratio.is_finite() { ratio as u64 } else { u64::MAX },
                max: max as u64,
            }));
        }
        let n = (ratio as usize).max(1);
        let h = dt / n as f64;
        let mut work = std::mem::take(&mut self.work);
        let mut report = ArticulatedReport { substeps: n, ..ArticulatedReport::default() };
        let mut result = Ok(());
        for k in 0..n {
            if let Some(prev) = work.prev.as_mut() {
                prev.clone_from(&self.state);
            }
            let r = self.substep(h, &mut work, gather, &mut report);
            let bad = r.is_err() || !self.state_is_finite();
            if bad {
                if let Some(prev) = work.prev.as_ref() {
                    self.state.clone_from(prev);
                }
                result = match r {
                    Err(e) => Err(e),
                    Ok(()) => Err(SimError::NotFinite {
                        field: "articulated state after a substep",
                        index: k,
                        value: [f32::NAN; 3],
                    }),
                };
                break;
            }
        }
        self.contacts.clone_from(&work.contacts);
        self.work = work;
        result?;
        report.contacts = self.contacts.len();
        report.limit_violation = self.limit_violation();
        report.kinetic = self.kinetic_energy();
        report.potential = self.potential_energy();
        Ok(report)
    }

    fn state_is_finite(&self) -> bool {
        let s = &self.state;
        s.base.position.is_finite()
            && s.base.rotation.is_finite()
            && s.base_velocity.is_finite()
            && s.base_angular_velocity.is_finite()
            && s.pose.angles.iter().all(|a| a.is_finite())
            && s.pose.rotations.iter().all(|q| q.is_finite())
            && s.rates.iter().all(|r| r.is_finite())
    }

    /// Reads the generalized velocity of `state` into `nu`.
    fn read_nu(&self, state: &ArticulatedState, nu: &mut [f64]) {
        if self.nb == 6 {
            nu[0..3].copy_from_slice(&state.base_angular_velocity.to_array());
            nu[3..6].copy_from_slice(&state.base_velocity.to_array());
        }
        nu[self.nb..].copy_from_slice(&state.rates);
    }

    fn advance(&self, base: &mut Frame, pose: &mut LinkagePose, nu: &[f64], h: f64) {
        advance(&self.data, self.nb, base, pose, nu, h);
    }
}

/// Writes the generalized velocity `nu` into `state`.
fn write_nu(nb: usize, nu: &[f64], state: &mut ArticulatedState) {
    if nb == 6 {
        state.base_angular_velocity = DVec3::new(nu[0], nu[1], nu[2]);
        state.base_velocity = DVec3::new(nu[3], nu[4], nu[5]);
    }
    state.rates.copy_from_slice(&nu[nb..]);
}

/// `q ← q ⊕ h ν`.
fn advance(
    data: &[LinkData],
    nb: usize,
    base: &mut Frame,
    pose: &mut LinkagePose,
    nu: &[f64],
    h: f64,
) {
    if nb == 6 {
        let w = DVec3::new(nu[0], nu[1], nu[2]);
        let v = DVec3::new(nu[3], nu[4], nu[5]);
        base.position += v * h;
        base.rotation = (DQuat::from_scaled_axis(w * h) * base.rotation).normalize();
    }
    for (i, d) in data.iter().enumerate() {
        match d.joint {
            Joint::Fixed => {}
            Joint::Hinge { .. } => pose.angles[i] += h * nu[d.gen],
            Joint::Ball(_) => {
                let w = DVec3::new(nu[d.gen], nu[d.gen + 1], nu[d.gen + 2]);
                pose.rotations[i] =
                    (pose.rotations[i] * DQuat::from_scaled_axis(w * h)).normalize();
            }
        }
    }
}

impl ArticulatedBody {
    /// Forward kinematics with velocities: world frames, motion subspaces,
    /// spatial velocities, velocity-product accelerations and world
    /// inertias (Featherstone Table 7.1, first pass, in world axes).
    fn kinematics(&self, base: &Frame, pose: &LinkagePose, nu: &[f64], k: &mut Kin) {
        self.linkage.frames_into(pose, &mut k.local);
        k.frames.clear();
        for f in &k.local {
            k.frames.push(Frame {
                position: base.point(f.position),
                rotation: (base.rotation * f.rotation).normalize(),
            });
        }
        if self.nb == 6 {
            k.base_pos = base.position;
            k.omega = DVec3::new(nu[0], nu[1], nu[2]);
            k.vb = DVec3::new(nu[3], nu[4], nu[5]);
            k.v0 = SVec::new(k.omega, k.vb + base.position.cross(k.omega));
            k.c0 = SVec::new(DVec3::ZERO, -k.omega.cross(k.vb));
        } else {
            k.base_pos = base.position;
            k.omega = DVec3::ZERO;
            k.vb = DVec3::ZERO;
            k.v0 = SVec::ZERO;
            k.c0 = SVec::ZERO;
        }
        for (i, d) in self.data.iter().enumerate() {
            let f = k.frames[i];
            let mut vj = SVec::ZERO;
            match d.joint {
                Joint::Fixed => {}
                Joint::Hinge { axis, .. } => {
                    let w = f.rotation * axis;
                    let s = SVec::new(w, f.position.cross(w));
                    k.s[i][0] = s;
                    vj = s * nu[d.gen];
                }
                Joint::Ball(_) => {
                    for a in 0..3 {
                        let w = f.rotation * DVec3::AXES[a];
                        let s = SVec::new(w, f.position.cross(w));
                        k.s[i][a] = s;
                        vj += s * nu[d.gen + a];
                    }
                }
            }
            let vp = d.parent.map_or(k.v0, |p| k.v[p]);
            let v = vp + vj;
            k.v[i] = v;
            k.c[i] = v.cross_motion(vj);
            let r = DMat3::from_quat(f.rotation);
            let ic = r * d.inertia * r.transpose();
            k.inertia[i] = Mat6::rigid(d.mass, f.point(d.center), ic);
        }
    }

    /// The articulated-body algorithm (Featherstone Table 7.1; floating base
    /// Section 9.3) on the kinematics in `k`: joint torques `−d·ν_damp`,
    /// a joint-space armature `arm·d` on each joint's diagonal (the implicit
    /// damping term), gravity as a body force. Writes the generalized
    /// accelerations into `qdd`. False when an articulated inertia is not
    /// positive definite.
    fn aba(&self, k: &mut Kin, damp_nu: &[f64], arm: f64, qdd: &mut [f64]) -> bool {
        let g = SVec::new(DVec3::ZERO, self.options.gravity);
        for i in 0..self.data.len() {
            k.ia[i] = k.inertia[i];
            let iv = k.inertia[i].mul(k.v[i]);
            k.pa[i] = k.v[i].cross_force(iv) - k.inertia[i].mul(g);
        }
        let mut i0 = Mat6::ZERO;
        let mut p0 = SVec::ZERO;
        for i in (0..self.data.len()).rev() {
            let d = self.data[i];
            let mut ia = k.ia[i];
            let mut pa = k.pa[i];
            if d.dof > 0 {
                let mut dm = DMat3::IDENTITY;
                let mut u = DVec3::ZERO;
                for a in 0..d.dof {
                    let ua = k.ia[i].mul(k.s[i][a]);
                    k.u_cols[i][a] = ua;
                    u[a] = -d.damping * damp_nu[d.gen + a] - k.s[i][a].dot(k.pa[i]);
                }
                for a in 0..d.dof {
                    for b in 0..d.dof {
                        let mut x = k.s[i][a].dot(k.u_cols[i][b]);
                        if a == b {
                            x += arm * d.damping;
                        }
                        dm.col_mut(b)[a] = x;
                    }
                }
                let dinv = if d.dof == 1 {
                    if !(dm.x_axis.x > 0.0) {
                        return false;
                    }
                    DMat3::from_diagonal(DVec3::new(1.0 / dm.x_axis.x, 0.0, 0.0))
                } else {
                    let det = dm.determinant();
                    if !(det > 0.0) || !det.is_finite() {
                        return false;
                    }
                    dm.inverse()
                };
                k.dinv[i] = dinv;
                k.u[i] = u;
                let du = dinv * u;
                for a in 0..d.dof {
                    for b in 0..d.dof {
                        ia.sub_outer(k.u_cols[i][a], k.u_cols[i][b], dinv.col(b)[a]);
                    }
                }
                // The two symmetric blocks stay symmetric in exact arithmetic;
                // keep them so in floating point, where a stiff subtree's
                // U·D⁻¹·Uᵀ can leave rounding of either sign.
                ia.a = 0.5 * (ia.a + ia.a.transpose());
                ia.c = 0.5 * (ia.c + ia.c.transpose());
                pa += ia.mul(k.c[i]);
                for a in 0..d.dof {
                    pa += k.u_cols[i][a] * du[a];
                }
            } else {
                pa += ia.mul(k.c[i]);
            }
            match d.parent {
                Some(p) => {
                    k.ia[p].add_assign(&ia);
                    k.pa[p] += pa;
                }
                None => {
                    i0.add_assign(&ia);
                    p0 += pa;
                }
            }
        }
        let a0 = if self.nb == 6 {
            let mut dense = [0.0; 36];
            i0.to_dense(&mut dense);
            if !cholesky(&mut dense, 6) {
                return false;
            }
            let mut rhs = [-p0.ang.x, -p0.ang.y, -p0.ang.z, -p0.lin.x, -p0.lin.y, -p0.lin.z];
            cholesky_solve(&dense, 6, &mut rhs);
            let a0 =
                SVec::new(DVec3::new(rhs[0], rhs[1], rhs[2]), DVec3::new(rhs[3], rhs[4], rhs[5]));
            let wd = a0.ang;
            let vd = a0.lin + wd.cross(k.base_pos) + k.omega.cross(k.vb);
            qdd[0..3].copy_from_slice(&wd.to_array());
            qdd[3..6].copy_from_slice(&vd.to_array());
            a0
        } else {
            SVec::ZERO
        };
        for i in 0..self.data.len() {
            let d = self.data[i];
            let ap = d.parent.map_or(a0, |p| k.acc[p]) + k.c[i];
            let mut a = ap;
            if d.dof > 0 {
                let mut r = k.u[i];
                for b in 0..d.dof {
                    r[b] -= k.u_cols[i][b].dot(ap);
                }
                let x = k.dinv[i] * r;
                for b in 0..d.dof {
                    qdd[d.gen + b] = x[b];
                    a += k.s[i][b] * x[b];
                }
            }
            k.acc[i] = a;
        }
        true
    }

    /// The composite-rigid-body algorithm (Featherstone Table 6.2) in world
    /// axes: the joint-space mass matrix (row-major `nv × nv`) plus
    /// `arm·d` on the joints' diagonal.
    fn crba(&self, k: &mut Kin, arm: f64, h: &mut [f64]) {
        let nv = self.nv;
        h.fill(0.0);
        let mut itot = Mat6::ZERO;
        for i in 0..self.data.len() {
            k.ia[i] = k.inertia[i];
        }
        for i in (0..self.data.len()).rev() {
            let ic = k.ia[i];
            match self.data[i].parent {
                Some(p) => k.ia[p].add_assign(&ic),
                None => itot.add_assign(&ic),
            }
        }
        for i in 0..self.data.len() {
            let d = self.data[i];
            for a in 0..d.dof {
                let f = k.ia[i].mul(k.s[i][a]);
                let gi = d.gen + a;
                for b in 0..d.dof {
                    let mut x = f.dot(k.s[i][b]);
                    if a == b {
                        x += arm * d.damping;
                    }
                    h[gi * nv + d.gen + b] = x;
                }
                let mut j = d.parent;
                while let Some(p) = j {
                    let dp = self.data[p];
                    for b in 0..dp.dof {
                        let x = f.dot(k.s[p][b]);
                        h[gi * nv + dp.gen + b] = x;
                        h[(dp.gen + b) * nv + gi] = x;
                    }
                    j = dp.parent;
                }
                if self.nb == 6 {
                    for b in 0..6 {
                        let x = f.dot(base_column(b, k.base_pos));
                        h[gi * nv + b] = x;
                        h[b * nv + gi] = x;
                    }
                }
            }
        }
        if self.nb == 6 {
            for a in 0..6 {
                let f = itot.mul(base_column(a, k.base_pos));
                for b in 0..6 {
                    h[a * nv + b] = f.dot(base_column(b, k.base_pos));
                }
            }
        }
    }

    /// Adds `sign · Sᵀ f` along the chain from `link` to the base to the
    /// Jacobian row `row` (the generalized force of a world spatial force
    /// `f` applied to `link`).
    fn add_force_row(&self, k: &Kin, link: usize, f: SVec, sign: f64, row: &mut [f64]) {
        let mut j = Some(link);
        while let Some(i) = j {
            let d = self.data[i];
            for a in 0..d.dof {
                row[d.gen + a] += sign * k.s[i][a].dot(f);
            }
            j = d.parent;
        }
        if self.nb == 6 {
            for b in 0..6 {
                row[b] += sign * base_column(b, k.base_pos).dot(f);
            }
        }
    }

    /// One substep (see the module doc).
    fn substep(
        &mut self,
        h: f64,
        w: &mut Work,
        gather: &mut dyn FnMut(&[Frame], &mut Vec<ContactPoint>),
        report: &mut ArticulatedReport,
    ) -> Result<(), SimError> {
        let nv = self.nv;
        let mut nu = std::mem::take(&mut w.nu);
        self.read_nu(&self.state, &mut nu);
        // 1. Unconstrained velocity update.
        match self.options.integrator {
            Integrator::SymplecticEuler => {
                self.kinematics(&self.state.base, &self.state.pose, &nu, &mut w.kin);
                if !self.aba(&mut w.kin, &nu, h, &mut w.qdd) {
                    w.nu = nu;
                    return Err(self.singular());
                }
                for j in 0..nv {
                    w.nu_new[j] = nu[j] + h * w.qdd[j];
                }
                w.nu_pos.copy_from_slice(&w.nu_new);
            }
            Integrator::Midpoint => {
                let mut pose = w.pose_tmp.take().unwrap_or_else(|| self.state.pose.clone());
                w.nu_mid.copy_from_slice(&nu);
                let scale = 1.0 + nu.iter().fold(0.0_f64, |a, &x| a.max(x.abs()));
                let mut ok = true;
                for _ in 0..50 {
                    pose.clone_from(&self.state.pose);
                    let mut base = self.state.base;
                    self.advance(&mut base, &mut pose, &w.nu_mid, 0.5 * h);
                    self.kinematics(&base, &pose, &w.nu_mid, &mut w.kin);
                    if !self.aba(&mut w.kin, &nu, 0.5 * h, &mut w.qdd) {
                        ok = false;
                        break;
                    }
                    let mut change = 0.0_f64;
                    for j in 0..nv {
                        let x = nu[j] + 0.5 * h * w.qdd[j];
                        change = change.max((x - w.nu_mid[j]).abs());
                        w.nu_mid[j] = x;
                    }
                    if change <= 1e-14 * scale {
                        break;
                    }
                }
                w.pose_tmp = Some(pose);
                if !ok {
                    w.nu = nu;
                    return Err(self.singular());
                }
                for j in 0..nv {
                    w.nu_pos[j] = w.nu_mid[j];
                    w.nu_new[j] = 2.0 * w.nu_mid[j] - nu[j];
                }
                self.kinematics(&self.state.base, &self.state.pose, &nu, &mut w.kin);
            }
        }
        // 2. Constraints at the start-of-substep configuration.
        w.contacts.clear();
        gather(&w.kin.frames, &mut w.contacts);
        self.check_contacts(&w.contacts)?;
        for c in &w.contacts {
            report.penetration = report.penetration.max(c.depth);
        }
        w.rows.clear();
        w.jac.clear();
        let arm = match self.options.integrator {
            Integrator::SymplecticEuler => h,
            Integrator::Midpoint => 0.5 * h,
        };
        self.contact_rows(w, &nu, h);
        if self.options.limits {
            self.limit_rows(w, h);
        }
        if !w.rows.is_empty() {
            let m = w.rows.len();
            Limits::check(
                "max_constraints",
                "articulated constraint rows",
                m as u64,
                Limits::current().max_constraints as u64,
            )?;
            self.crba(&mut w.kin, arm, &mut w.mass);
            if !cholesky(&mut w.mass, nv) {
                w.nu = nu;
                return Err(self.singular());
            }
            let mut v = std::mem::take(&mut w.nu_pos);
            w.nu_mid.copy_from_slice(&v);
            solve_pgs(w, nv, &mut v, self.options.iterations);
            for j in 0..nv {
                w.nu_new[j] += v[j] - w.nu_mid[j];
            }
            w.nu_pos = v;
        }
        // 3. Positions, then projection.
        advance(&self.data, self.nb, &mut self.state.base, &mut self.state.pose, &w.nu_pos, h);
        write_nu(self.nb, &w.nu_new, &mut self.state);
        w.nu = nu;
        self.correct_penetration(w, gather)?;
        if self.options.limits {
            self.project_limits();
        }
        Ok(())
    }

    fn singular(&self) -> SimError {
        SimError::Sample {
            what: "articulated body: an articulated inertia is not positive definite \
                   (a link without mass beyond a joint)"
                .into(),
        }
    }

    fn check_contacts(&self, contacts: &[ContactPoint]) -> Result<(), SimError> {
        for (i, c) in contacts.iter().enumerate() {
            let ok = c.link < self.links.len()
                && c.other.is_none_or(|o| o < self.links.len() && o != c.link)
                && c.point.is_finite()
                && c.normal.is_finite()
                && (c.normal.length() - 1.0).abs() < 1e-6
                && c.depth.is_finite();
            if !ok {
                return Err(field_err(
                    format!("contacts[{i}]"),
                    "a link in range, finite point and depth, unit normal",
                    c,
                ));
            }
        }
        Ok(())
    }

    /// Contact rows: a normal row and two friction rows per point.
    fn contact_rows(&self, w: &mut Work, nu: &[f64], h: f64) {
        let nv = self.nv;
        let mu = self.options.friction;
        for ci in 0..w.contacts.len() {
            let c = w.contacts[ci];
            let (t1, t2) = c.normal.any_orthonormal_pair();
            let base_row = w.rows.len();
            for (dir, kind) in [(c.normal, 0), (t1, 1), (t2, 2)] {
                if kind > 0 && mu == 0.0 {
                    continue;
                }
                let start = w.jac.len();
                w.jac.resize(start + nv, 0.0);
                let f = SVec::new(c.point.cross(dir), dir);
                {
                    let row = &mut w.jac[start..start + nv];
                    self.add_force_row(&w.kin, c.link, f, 1.0, row);
                    if let Some(o) = c.other {
                        self.add_force_row(&w.kin, o, f, -1.0, row);
                    }
                }
                if kind == 0 {
                    let vn: f64 = w.jac[start..start + nv].iter().zip(nu).map(|(a, b)| a * b).sum();
                    // Restitution when the approach would close the gap
                    // within the substep; otherwise a separated contact only
                    // limits the approach to the gap (speculative contact).
                    let e = self.options.restitution;
                    let closes = c.depth >= 0.0 || -vn * h >= -c.depth;
                    let b = if e > 0.0 && vn < -RESTITUTION_SPEED && closes {
                        -e * vn
                    } else if c.depth < 0.0 {
                        c.depth / h
                    } else {
                        0.0
                    };
                    w.rows.push(Row { friction: None, b, diag: 0.0 });
                } else {
                    w.rows.push(Row { friction: Some((base_row, mu)), b: 0.0, diag: 0.0 });
                }
            }
        }
    }

    /// Joint-limit rows for the joints the predicted step would take past
    /// their limits (the bound linearised along the overshoot).
    fn limit_rows(&self, w: &mut Work, h: f64) {
        let nv = self.nv;
        for (i, d) in self.data.iter().enumerate() {
            match d.joint {
                Joint::Fixed | Joint::Ball(None) => {}
                Joint::Hinge { min, max, .. } => {
                    let th = self.state.pose.angles[i];
                    let pred = th + h * w.nu_pos[d.gen];
                    for (sign, bound) in [(-1.0, max), (1.0, min)] {
                        let over = if sign < 0.0 { pred > bound } else { pred < bound };
                        if over {
                            let start = w.jac.len();
                            w.jac.resize(start + nv, 0.0);
                            w.jac[start + d.gen] = sign;
                            // sign·θ̇' ≥ sign·(bound − θ)/h
                            w.rows.push(Row {
                                friction: None,
                                b: sign * (bound - th) / h,
                                diag: 0.0,
                            });
                        }
                    }
                }
                Joint::Ball(Some(b)) => {
                    let q = self.state.pose.rotations[i];
                    let wv = DVec3::new(w.nu_pos[d.gen], w.nu_pos[d.gen + 1], w.nu_pos[d.gen + 2]);
                    let pred = (q * DQuat::from_scaled_axis(wv * h)).normalize();
                    if b.allows(pred.as_quat(), 1e-6) {
                        continue;
                    }
                    let p = b.project(pred.as_quat()).as_dquat().normalize();
                    let mut r = p.inverse() * pred;
                    if r.w < 0.0 {
                        r = -r;
                    }
                    let axis = r.to_scaled_axis();
                    let delta = axis.length();
                    if delta < 1e-12 {
                        continue;
                    }
                    let dir = axis / delta;
                    let start = w.jac.len();
                    w.jac.resize(start + nv, 0.0);
                    for a in 0..3 {
                        w.jac[start + d.gen + a] = -dir[a];
                    }
                    // dir·ω' ≤ dir·ω − δ/h
                    w.rows.push(Row { friction: None, b: delta / h - dir.dot(wv), diag: 0.0 });
                }
            }
        }
    }

    /// Removes penetrations deeper than [`CONTACT_SLOP`] by a mass-weighted
    /// position correction (positions only).
    fn correct_penetration(
        &mut self,
        w: &mut Work,
        gather: &mut dyn FnMut(&[Frame], &mut Vec<ContactPoint>),
    ) -> Result<(), SimError> {
        let nv = self.nv;
        if nv == 0 {
            return Ok(());
        }
        w.qdd.fill(0.0);
        let zero = std::mem::take(&mut w.qdd);
        self.kinematics(&self.state.base, &self.state.pose, &zero, &mut w.kin);
        w.qdd = zero;
        w.contacts.clear();
        gather(&w.kin.frames, &mut w.contacts);
        self.check_contacts(&w.contacts)?;
        if !w.contacts.iter().any(|c| c.depth > CONTACT_SLOP) {
            return Ok(());
        }
        w.rows.clear();
        w.jac.clear();
        for ci in 0..w.contacts.len() {
            let c = w.contacts[ci];
            if c.depth <= CONTACT_SLOP {
                continue;
            }
            let start = w.jac.len();
            w.jac.resize(start + nv, 0.0);
            let f = SVec::new(c.point.cross(c.normal), c.normal);
            let row = &mut w.jac[start..start + nv];
            self.add_force_row(&w.kin, c.link, f, 1.0, row);
            if let Some(o) = c.other {
                self.add_force_row(&w.kin, o, f, -1.0, row);
            }
            w.rows.push(Row { friction: None, b: c.depth - CONTACT_SLOP, diag: 0.0 });
        }
        self.crba(&mut w.kin, 0.0, &mut w.mass);
        if !cholesky(&mut w.mass, nv) {
            return Err(self.singular());
        }
        let mut dq = std::mem::take(&mut w.qdd);
        dq.fill(0.0);
        solve_pgs(w, nv, &mut dq, self.options.iterations);
        advance(&self.data, self.nb, &mut self.state.base, &mut self.state.pose, &dq, 1.0);
        w.qdd = dq;
        Ok(())
    }

    /// Clamps the joints into their limits and removes the rates pushing
    /// outward.
    fn project_limits(&mut self) {
        for (i, d) in self.data.iter().enumerate() {
            match d.joint {
                Joint::Fixed | Joint::Ball(None) => {}
                Joint::Hinge { min, max, .. } => {
                    let th = self.state.pose.angles[i];
                    let r = &mut self.state.rates[d.gen - self.nb];
                    if th >= max {
                        self.state.pose.angles[i] = max;
                        *r = r.min(0.0);
                    } else if th <= min {
                        self.state.pose.angles[i] = min;
                        *r = r.max(0.0);
                    }
                }
                Joint::Ball(Some(b)) => {
                    let q = self.state.pose.rotations[i];
                    if b.allows(q.as_quat(), 1e-7) {
                        continue;
                    }
                    let mut p = b.project(q.as_quat()).as_dquat().normalize();
                    if p.dot(q) < 0.0 {
                        p = -p;
                    }
                    let mut r = p.inverse() * q;
                    if r.w < 0.0 {
                        r = -r;
                    }
                    let axis = r.to_scaled_axis();
                    self.state.pose.rotations[i] = p;
                    let len = axis.length();
                    if len > 1e-15 {
                        let dir = axis / len;
                        let g = d.gen - self.nb;
                        let wv = DVec3::new(
                            self.state.rates[g],
                            self.state.rates[g + 1],
                            self.state.rates[g + 2],
                        );
                        let out = wv.dot(dir);
                        if out > 0.0 {
                            let wv = wv - dir * out;
                            self.state.rates[g..g + 3].copy_from_slice(&wv.to_array());
                        }
                    }
                }
            }
        }
    }

    /// The kinematics of the current state in fresh buffers.
    fn current_kin(&self) -> Kin {
        let mut w = self.new_work();
        let mut nu = vec![0.0; self.nv];
        self.read_nu(&self.state, &mut nu);
        self.kinematics(&self.state.base, &self.state.pose, &nu, &mut w.kin);
        w.kin
    }

    /// World frames of the links, parents first.
    #[must_use]
    pub fn frames(&self) -> Vec<Frame> {
        let mut out = Vec::with_capacity(self.links.len());
        self.frames_into(&mut out);
        out
    }

    /// [`ArticulatedBody::frames`] into a reused buffer.
    pub fn frames_into(&self, out: &mut Vec<Frame>) {
        self.linkage.frames_into(&self.state.pose, out);
        let base = self.state.base;
        for f in out.iter_mut() {
            *f = Frame {
                position: base.point(f.position),
                rotation: (base.rotation * f.rotation).normalize(),
            };
        }
    }

    /// The unconstrained joint accelerations at the current state (the
    /// layout of [`ArticulatedState::rates`]; damping as an explicit joint
    /// torque). Empty when an articulated inertia is singular.
    #[must_use]
    pub fn accelerations(&self) -> Vec<f64> {
        let all = self.generalized_accelerations();
        if all.is_empty() {
            return all;
        }
        all[self.nb..].to_vec()
    }

    /// The unconstrained acceleration of a free base: (world linear
    /// acceleration of the base origin, world angular acceleration); zero
    /// for a fixed root.
    #[must_use]
    pub fn base_acceleration(&self) -> (DVec3, DVec3) {
        if self.nb == 0 {
            return (DVec3::ZERO, DVec3::ZERO);
        }
        let all = self.generalized_accelerations();
        if all.is_empty() {
            return (DVec3::ZERO, DVec3::ZERO);
        }
        (DVec3::new(all[3], all[4], all[5]), DVec3::new(all[0], all[1], all[2]))
    }

    fn generalized_accelerations(&self) -> Vec<f64> {
        let mut k = self.current_kin();
        let mut nu = vec![0.0; self.nv];
        self.read_nu(&self.state, &mut nu);
        let mut qdd = vec![0.0; self.nv];
        if self.aba(&mut k, &nu, 0.0, &mut qdd) {
            qdd
        } else {
            Vec::new()
        }
    }

    /// Kinetic energy, J.
    #[must_use]
    pub fn kinetic_energy(&self) -> f64 {
        let k = self.current_kin();
        (0..self.links.len()).map(|i| 0.5 * k.v[i].dot(k.inertia[i].mul(k.v[i]))).sum()
    }

    /// Gravitational potential energy `−Σ m g·c`, J.
    #[must_use]
    pub fn potential_energy(&self) -> f64 {
        let frames = self.frames();
        self.data
            .iter()
            .zip(&frames)
            .map(|(d, f)| -d.mass * self.options.gravity.dot(f.point(d.center)))
            .sum()
    }

    /// The total mass, kg.
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.data.iter().map(|d| d.mass).sum()
    }

    /// The centre of mass in the world.
    #[must_use]
    pub fn center_of_mass(&self) -> DVec3 {
        let frames = self.frames();
        let m = self.mass();
        self.data.iter().zip(&frames).map(|(d, f)| f.point(d.center) * d.mass).sum::<DVec3>() / m
    }

    /// Linear momentum, kg·m/s.
    #[must_use]
    pub fn linear_momentum(&self) -> DVec3 {
        let k = self.current_kin();
        (0..self.links.len()).map(|i| k.inertia[i].mul(k.v[i]).lin).sum()
    }

    /// Angular momentum about the world point `about`, kg·m²/s.
    #[must_use]
    pub fn angular_momentum(&self, about: DVec3) -> DVec3 {
        let k = self.current_kin();
        let mut h = SVec::ZERO;
        for i in 0..self.links.len() {
            h += k.inertia[i].mul(k.v[i]);
        }
        h.ang - about.cross(h.lin)
    }

    /// The world linear velocity of link `link`'s origin and its world
    /// angular velocity; zeros for an index out of range.
    #[must_use]
    pub fn link_velocity(&self, link: usize) -> (DVec3, DVec3) {
        if link >= self.links.len() {
            return (DVec3::ZERO, DVec3::ZERO);
        }
        let k = self.current_kin();
        let v = k.v[link];
        (v.lin + v.ang.cross(k.frames[link].position), v.ang)
    }

    /// How far the state is outside the joint limits, radians (0 inside).
    #[must_use]
    pub fn limit_violation(&self) -> f64 {
        (0..self.links.len())
            .map(|i| joint_excess(&self.data[i].joint, &self.state.pose, i))
            .fold(0.0, f64::max)
    }

    /// The largest distance between a child's joint placed from its
    /// parent's frame and offset and the child frame's origin (zero in
    /// reduced coordinates, up to round-off).
    #[must_use]
    pub fn joint_drift(&self) -> f64 {
        let frames = self.frames();
        let mut worst = 0.0_f64;
        for (i, l) in self.linkage.links().iter().enumerate() {
            let parent = l.parent.map_or(self.state.base, |p| frames[p]);
            worst = worst.max((parent.point(l.offset) - frames[i].position).length());
        }
        worst
    }

    /// The contact points of the last substep.
    #[must_use]
    pub fn contacts(&self) -> &[ContactPoint] {
        &self.contacts
    }
}

/// How far joint `i` is outside its limit, radians.
fn joint_excess(joint: &Joint, pose: &LinkagePose, i: usize) -> f64 {
    match *joint {
        Joint::Fixed | Joint::Ball(None) => 0.0,
        Joint::Hinge { min, max, .. } => (min - pose.angles[i]).max(pose.angles[i] - max).max(0.0),
        Joint::Ball(Some(b)) => {
            let q = pose.rotations[i].normalize();
            let p = b.project(q.as_quat()).as_dquat().normalize();
            let d = q.dot(p).abs().min(1.0);
            let angle = 2.0 * d.acos();
            if angle > 1e-6 {
                angle
            } else {
                0.0
            }
        }
    }
}

/// Projected Gauss–Seidel on the rows in `w` (Jacobian `w.jac`, mass
/// factor `w.mass`): updates `v` by `M⁻¹ Jᵀ λ`.
fn solve_pgs(w: &mut Work, nv: usize, v: &mut [f64], iterations: usize) {
    let m = w.rows.len();
    w.wm.clear();
    w.wm.extend_from_slice(&w.jac);
    for r in 0..m {
        cholesky_solve(&w.mass, nv, &mut w.wm[r * nv..(r + 1) * nv]);
        let d: f64 = (0..nv).map(|j| w.jac[r * nv + j] * w.wm[r * nv + j]).sum();
        w.rows[r].diag = d;
    }
    w.lambda.clear();
    w.lambda.resize(m, 0.0);
    for _ in 0..iterations {
        for r in 0..m {
            let row = w.rows[r];
            if !(row.diag > 1e-300) {
                continue;
            }
            let jr = &w.jac[r * nv..(r + 1) * nv];
            let jv: f64 = jr.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
            let old = w.lambda[r];
            let new = match row.friction {
                None => (old + (row.b - jv) / row.diag).max(0.0),
                Some((n, mu)) => {
                    let lim = mu * w.lambda[n];
                    (old - jv / row.diag).clamp(-lim, lim)
                }
            };
            let dl = new - old;
            if dl != 0.0 {
                w.lambda[r] = new;
                let wr = &w.wm[r * nv..(r + 1) * nv];
                for (x, y) in v.iter_mut().zip(wr) {
                    *x += y * dl;
                }
            }
        }
    }
}

#[cfg(test)]
#[path = "articulated_tests.rs"]
mod tests;
