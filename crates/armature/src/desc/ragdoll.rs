//! Ragdoll descriptions: a body of rigid limbs under gravity, as plain data
//! (JSON or TOML) that builds a [`RagdollScene`] — stepped frame by frame
//! and written as a skeleton's [`Pose`], so a fall bakes into a clip of the
//! one glTF exporter ([`crate::io::SkinBinding`]).
//!
//! Three models (Chapter 21, "Modeling Techniques"):
//!
//! * `humanoid` — the built-in 26-joint character
//!   ([`crate::anim::humanoid`]) as a [`Ragdoll`] in reduced coordinates,
//!   its limbs sized from its skin, its joint limits enforced, switched on
//!   from one of its clips (walk, run, jump, fall over) with the clip's
//!   velocities, falling onto the ground, down stairs or onto boxes.
//! * `chain` — rods hinged about `z` in reduced coordinates
//!   ([`ArticulatedBody::planar_chain`]): a pendulum (a fixed pivot) or a
//!   free chain.
//! * `pinned_rods` — the chapter's 2-D rods joined by pins in maximal
//!   coordinates ([`PinnedRods`]), with or without the SHAKE/RATTLE
//!   projection that removes the drift the chapter warns of.
//!
//! ```
//! use armature::desc::ragdoll::RagdollDescription;
//! let json = r#"{
//!     "kind": "ragdoll",
//!     "model": {"kind": "chain", "lengths": [1, 1], "masses": [1, 1],
//!               "angles": [1.5, 0], "pivot": [0, 3, 0]},
//!     "ground": {"kind": "none"}
//! }"#;
//! let desc: RagdollDescription = serde_json::from_str(json)?;
//! let mut scene = desc.build()?;
//! let e0 = scene.last().kinetic + scene.last().potential;
//! for _ in 0..60 {
//!     scene.step(1.0 / 60.0)?;
//! }
//! let e1 = scene.last().kinetic + scene.last().potential;
//! assert!((e1 - e0).abs() < 0.05 * e0.abs().max(1.0));
//! assert_eq!(scene.pose().len(), scene.skeleton().len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The format
//!
//! Every object refuses unknown fields. Lengths in metres, masses in kg,
//! angles in radians, `y` up.
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `kind` | `"ragdoll"` | — |
//! | `model` | `{"kind": "humanoid" \| "chain" \| "pinned_rods", …}` (below) | — |
//! | `ground` | `{"kind": "plane", "height"}`, `{"kind": "stairs", "origin", "direction", "steps", "rise", "run", "width"}` or `{"kind": "none"}` | a plane at `y = 0` |
//! | `obstacles` | boxes `{"center", "half_extents", "yaw"}` (yaw about `y`, radians) | none |
//! | `gravity` | `[x, y, z]` m/s² | `[0, -9.81, 0]` |
//! | `solver` | `integrator` (`"symplectic_euler"` \| `"midpoint"`), `substep` (s), `iterations`, `friction`, `restitution`, `limits`, `self_collision` | [`ArticulatedOptions::DEFAULT`] |
//!
//! Models:
//!
//! | kind | fields | default |
//! |---|---|---|
//! | `humanoid` | `start` `{"clip": "walk" \| "run" \| "jump" \| "fall_over", "time"}`, `offset` `[x,y,z]` (moves the body), `push` `[x,y,z]` (added velocity, m/s), `spin` `[x,y,z]` (added angular velocity, rad/s), `density` kg/m³, `damping` N·m·s/rad | the rest pose at rest, `[0,0,0]`, `[0,0,0]`, `[0,0,0]`, 1000, 0.05 |
//! | `chain` | `lengths`, `masses` (one per rod), `angles`, `rates` (one per hinge; optional), `pivot` `[x,y,z]` (a fixed pivot; without it the chain is free, its top at `top`), `top`, `radius` (drawing) | —, —, zeros, zeros, none, `[0, 2, 0]`, 4 % of the longest rod |
//! | `pinned_rods` | `rods` `[{"length", "mass", "center" [x,y], "angle", "velocity" [x,y], "angular_velocity"}]`, `pins` `[{"a", "at_a" [x,y], "b", "at_b" [x,y]}]` (`at_*` in the rod's frame, `x` along it; without `b`, `at_b` is a fixed world point), `projection` (`"none"` \| `"rattle"`), `tolerance` | —, —, `"rattle"`, 1e-12 |

use super::DescError;
use super::{sim_error as sim, value_error as value};
use crate::anim::ik::Frame;
use crate::anim::{
    humanoid, skin_lbs, skinning_palette, Clip, Joint, JointLimit, Pose, Skeleton, SkinWeights,
};
use crate::error::SimError;
use crate::mesh::Mesh;
use crate::sim::rigid::{
    ArticulatedBody, ArticulatedOptions, Body2, Integrator, Obstacle, Pin2, PinnedOptions,
    PinnedRods, Projection, Ragdoll, RagdollOptions, RootJoint,
};
use glam::{DQuat, DVec2, DVec3, Quat, Vec2, Vec3};
use serde::{Deserialize, Serialize};

type Res<T> = Result<T, DescError>;

/// The tag every ragdoll description carries: `"kind": "ragdoll"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RagdollKind {
    /// A ragdoll scene.
    Ragdoll,
}

/// One ragdoll scene as plain data; see the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RagdollDescription {
    /// Always `"ragdoll"`.
    pub kind: RagdollKind,
    /// The body.
    pub model: RagdollModelDescription,
    /// What the body lands on.
    #[serde(default)]
    pub ground: GroundDescription,
    /// Boxes in the scene.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<BoxDescription>,
    /// Gravity, m/s².
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// The articulated body's solver.
    #[serde(default)]
    pub solver: SolverDescription,
}

fn default_gravity() -> [f64; 3] {
    [0.0, -9.81, 0.0]
}
fn default_density() -> f64 {
    1000.0
}
fn default_damping() -> f64 {
    0.05
}
fn default_top() -> [f64; 3] {
    [0.0, 2.0, 0.0]
}
fn default_tolerance() -> f64 {
    1e-12
}

/// The body of a [`RagdollDescription`], tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RagdollModelDescription {
    /// The built-in humanoid as a ragdoll.
    Humanoid {
        /// The clip and time it goes limp at (the rest pose, still, without).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        start: Option<StartDescription>,
        /// Moves the whole body, m.
        #[serde(default)]
        offset: [f64; 3],
        /// Velocity added to the whole body, m/s.
        #[serde(default)]
        push: [f64; 3],
        /// Angular velocity added to the whole body about its root, rad/s.
        #[serde(default)]
        spin: [f64; 3],
        /// The limbs' density, kg/m³.
        #[serde(default = "default_density")]
        density: f64,
        /// Joint damping, N·m·s/rad.
        #[serde(default = "default_damping")]
        damping: f64,
    },
    /// Rods hinged about `z` in reduced coordinates.
    Chain {
        /// Rod lengths, m.
        lengths: Vec<f64>,
        /// Rod masses, kg.
        masses: Vec<f64>,
        /// Initial hinge angles, rad (zeros when empty).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        angles: Vec<f64>,
        /// Initial hinge rates, rad/s (zeros when empty).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        rates: Vec<f64>,
        /// A fixed pivot; the chain is free without it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pivot: Option<[f64; 3]>,
        /// Where a free chain's top starts.
        #[serde(default = "default_top")]
        top: [f64; 3],
        /// The drawn rods' radius, m.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        radius: Option<f64>,
    },
    /// Chapter 21's 2-D rods and pins in maximal coordinates.
    PinnedRods {
        /// The rods.
        rods: Vec<RodDescription>,
        /// The pins.
        pins: Vec<PinDescription>,
        /// The position projection.
        #[serde(default)]
        projection: ProjectionDescription,
        /// RATTLE's tolerance on the pins' separation, m.
        #[serde(default = "default_tolerance")]
        tolerance: f64,
    },
}

/// Which clip of the humanoid, and when, it goes limp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartDescription {
    /// `walk`, `run`, `jump` or `fall_over` (the humanoid's procedural clips).
    pub clip: String,
    /// Seconds into the clip.
    #[serde(default)]
    pub time: f32,
}

/// One rod of a `pinned_rods` model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RodDescription {
    /// Length, m.
    pub length: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Centre `[x, y]`, m.
    pub center: [f64; 2],
    /// Angle from `+x`, rad.
    #[serde(default)]
    pub angle: f64,
    /// Velocity of the centre, m/s.
    #[serde(default)]
    pub velocity: [f64; 2],
    /// Angular velocity, rad/s.
    #[serde(default)]
    pub angular_velocity: f64,
}

/// One pin of a `pinned_rods` model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PinDescription {
    /// The first rod.
    pub a: usize,
    /// The pin in `a`'s frame (`x` along the rod, from its centre).
    pub at_a: [f64; 2],
    /// The second rod; without it the pin holds `a` to a world point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<usize>,
    /// The pin in `b`'s frame, or the world point.
    pub at_b: [f64; 2],
}

/// How `pinned_rods` keep their pins together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionDescription {
    /// The chapter's velocity solve only: the pins drift apart.
    None,
    /// SHAKE/RATTLE: positions projected back onto the pins each step.
    #[default]
    Rattle,
}

/// What the body lands on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GroundDescription {
    /// The half-space below `y = height`.
    Plane {
        /// Height of the ground, m.
        #[serde(default)]
        height: f64,
    },
    /// A flight of steps going down along `direction` from `origin` (the
    /// top step's top face), and a floor (a plane) at the foot of the flight.
    Stairs {
        /// The top of the flight.
        #[serde(default)]
        origin: [f64; 3],
        /// Horizontal direction the steps go down along.
        #[serde(default = "default_direction")]
        direction: [f64; 3],
        /// How many steps.
        steps: usize,
        /// Height of one step, m.
        rise: f64,
        /// Depth of one step, m.
        run: f64,
        /// Width of the flight, m.
        #[serde(default = "default_width")]
        width: f64,
    },
    /// Nothing: the body falls forever (pendulums, free flight).
    None,
}

fn default_direction() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
fn default_width() -> f64 {
    2.0
}

impl Default for GroundDescription {
    fn default() -> Self {
        Self::Plane { height: 0.0 }
    }
}

/// A box obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDescription {
    /// Centre, m.
    pub center: [f64; 3],
    /// Half the box's size along each axis, m.
    pub half_extents: [f64; 3],
    /// Turn about `y`, rad.
    #[serde(default)]
    pub yaw: f64,
}

/// The articulated body's solver ([`ArticulatedOptions`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverDescription {
    /// `symplectic_euler` or `midpoint`.
    pub integrator: IntegratorDescription,
    /// The largest substep, s.
    pub substep: f64,
    /// Gauss–Seidel iterations per substep.
    pub iterations: usize,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Restitution of contacts.
    pub restitution: f64,
    /// Whether joint limits are enforced.
    pub limits: bool,
    /// Whether limbs of the body collide with each other.
    pub self_collision: bool,
}

/// The integrator of [`SolverDescription`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorDescription {
    /// [`Integrator::SymplecticEuler`].
    #[default]
    SymplecticEuler,
    /// [`Integrator::Midpoint`].
    Midpoint,
}

impl Default for SolverDescription {
    fn default() -> Self {
        let d = ArticulatedOptions::DEFAULT;
        Self {
            integrator: IntegratorDescription::SymplecticEuler,
            substep: d.max_substep,
            iterations: d.iterations,
            friction: d.friction,
            restitution: d.restitution,
            limits: d.limits,
            self_collision: d.self_collision,
        }
    }
}

/// The figures of one frame of a [`RagdollScene`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct RagdollFrame {
    /// Time, s.
    pub time: f64,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy under gravity, J.
    pub potential: f64,
    /// Linear momentum, kg·m/s.
    pub linear_momentum: [f64; 3],
    /// Angular momentum about the centre of mass, kg·m²/s.
    pub angular_momentum: [f64; 3],
    /// Centre of mass, m.
    pub center_of_mass: [f64; 3],
    /// Largest distance between the two sides of a joint or pin, m (zero
    /// by construction in reduced coordinates).
    pub drift: f64,
    /// Largest joint angle past its limit, rad.
    pub limit_violation: f64,
    /// Deepest contact penetration, m.
    pub penetration: f64,
    /// Contact points in the last substep.
    pub contacts: usize,
    /// Substeps of the last step.
    pub substeps: usize,
}

enum Model {
    Humanoid(Box<Ragdoll>),
    Chain { body: Box<ArticulatedBody>, links: usize },
    Pinned { rods: PinnedRods, lengths: Vec<f64> },
}

/// A built ragdoll scene: the body, its skeleton and skinned mesh, and the
/// obstacles as meshes to draw.
pub struct RagdollScene {
    model: Model,
    skeleton: Skeleton,
    mesh: Mesh,
    weights: SkinWeights,
    pose: Pose,
    obstacles: Vec<Mesh>,
    time: f64,
    last: RagdollFrame,
}

impl std::fmt::Debug for RagdollScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RagdollScene")
            .field("model", &self.model_name())
            .field("joints", &self.skeleton.len())
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

fn finite3(field: &str, v: [f64; 3]) -> Res<DVec3> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(DVec3::from_array(v))
    } else {
        Err(value(field, "finite", v))
    }
}

fn finite2(field: String, v: [f64; 2]) -> Res<DVec2> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(DVec2::from_array(v))
    } else {
        Err(value(field, "finite", v))
    }
}

impl RagdollDescription {
    /// Build the scene.
    ///
    /// # Errors
    /// [`DescError`] naming the field: a value out of range, counts that
    /// differ, an unknown clip, or the body's own error.
    pub fn build(&self) -> Res<RagdollScene> {
        let gravity = finite3("gravity", self.gravity)?;
        let options = self.solver.options(gravity)?;
        let obstacles = self.obstacles()?;
        let (model, skeleton, mesh, weights) = match &self.model {
            RagdollModelDescription::Humanoid { start, offset, push, spin, density, damping } => {
                let skeleton = humanoid::skeleton();
                let (mesh, weights) =
                    humanoid::body(&skeleton, 12).map_err(|e| sim("model")(e.into()))?;
                let ragdoll_options = RagdollOptions {
                    density: *density,
                    damping: *damping,
                    articulated: options,
                    ..RagdollOptions::DEFAULT
                };
                let mut ragdoll = Ragdoll::from_skin(
                    &skeleton,
                    &humanoid::limits(),
                    &mesh,
                    &weights,
                    &ragdoll_options,
                )
                .map_err(sim("model"))?;
                match start {
                    Some(s) => {
                        let clip = humanoid_clip(&skeleton, &s.clip)?;
                        if !(s.time.is_finite() && (0.0..=clip.duration()).contains(&s.time)) {
                            return Err(value(
                                "model.start.time",
                                "within the clip's duration",
                                s.time,
                            ));
                        }
                        ragdoll.start_from_clip(&clip, s.time).map_err(sim("model.start"))?;
                    }
                    None => {
                        let rest = Pose::rest(&skeleton);
                        ragdoll
                            .start_from_poses(&rest, &rest, 1.0 / 60.0)
                            .map_err(sim("model.start"))?;
                    }
                }
                let offset = finite3("model.offset", *offset)?;
                let push = finite3("model.push", *push)?;
                let spin = finite3("model.spin", *spin)?;
                let mut state = ragdoll.body().state().clone();
                state.base.position += offset;
                state.base_velocity += push;
                state.base_angular_velocity += spin;
                ragdoll.body_mut().set_state(state).map_err(sim("model"))?;
                ragdoll.set_obstacles(obstacles.clone());
                (Model::Humanoid(Box::new(ragdoll)), skeleton, mesh, weights)
            }
            RagdollModelDescription::Chain {
                lengths,
                masses,
                angles,
                rates,
                pivot,
                top,
                radius,
            } => {
                let n = lengths.len();
                if n == 0 {
                    return Err(value("model.lengths", "at least one rod", lengths));
                }
                for (field, list) in
                    [("model.masses", masses), ("model.angles", angles), ("model.rates", rates)]
                {
                    if !(list.len() == n || (list.is_empty() && field != "model.masses")) {
                        return Err(value(field, "one entry per rod", list.len()));
                    }
                }
                let root = match pivot {
                    Some(p) => RootJoint::Fixed(Frame {
                        position: finite3("model.pivot", *p)?,
                        rotation: DQuat::IDENTITY,
                    }),
                    None => RootJoint::Free,
                };
                let mut body = ArticulatedBody::planar_chain(lengths, masses, root, options)
                    .map_err(sim("model"))?;
                let mut state = body.state().clone();
                if pivot.is_none() {
                    // The first rod rides on the free base: its angle turns the base.
                    state.base.position = finite3("model.top", *top)?;
                    let a0 = angles.first().copied().unwrap_or(0.0);
                    state.base.rotation = DQuat::from_rotation_z(a0);
                    state.base_angular_velocity = DVec3::Z * rates.first().copied().unwrap_or(0.0);
                }
                for i in usize::from(pivot.is_none())..n {
                    let c = body.linkage().coordinate_start(i);
                    if let Some(a) = angles.get(i) {
                        state.pose.angles[i] = *a;
                    }
                    if let Some(r) = rates.get(i) {
                        state.rates[c] = *r;
                    }
                }
                body.set_state(state).map_err(sim("model"))?;
                body.set_obstacles(obstacles.clone());
                let longest = lengths.iter().copied().fold(0.0, f64::max);
                let r = radius
                    .unwrap_or(crate::sim::rigid::articulated::CHAIN_COLLIDER_RADIUS * longest);
                if !(r.is_finite() && r > 0.0) {
                    return Err(value("model.radius", "positive and finite", r));
                }
                let skeleton = chain_skeleton(lengths).map_err(|e| sim("model")(e.into()))?;
                let (mesh, weights) =
                    rod_body(&skeleton, r as f32).map_err(|e| sim("model")(e.into()))?;
                (Model::Chain { body: Box::new(body), links: n }, skeleton, mesh, weights)
            }
            RagdollModelDescription::PinnedRods { rods, pins, projection, tolerance } => {
                let mut bodies = Vec::with_capacity(rods.len());
                for (i, r) in rods.iter().enumerate() {
                    let at = format!("model.rods[{i}]");
                    let mut b = Body2::rod(
                        r.mass,
                        r.length,
                        finite2(format!("{at}.center"), r.center)?,
                        r.angle,
                    )
                    .map_err(sim(&at))?;
                    b.velocity = finite2(format!("{at}.velocity"), r.velocity)?;
                    b.angular_velocity = r.angular_velocity;
                    bodies.push(b);
                }
                let mut list = Vec::with_capacity(pins.len());
                for (i, p) in pins.iter().enumerate() {
                    list.push(Pin2 {
                        a: p.a,
                        local_a: finite2(format!("model.pins[{i}].at_a"), p.at_a)?,
                        b: p.b,
                        local_b: finite2(format!("model.pins[{i}].at_b"), p.at_b)?,
                    });
                }
                let projection = match projection {
                    ProjectionDescription::None => Projection::None,
                    ProjectionDescription::Rattle => {
                        if !(tolerance.is_finite() && *tolerance > 0.0) {
                            return Err(value("model.tolerance", "positive and finite", tolerance));
                        }
                        Projection::Rattle { tolerance: *tolerance, max_iterations: 100 }
                    }
                };
                let system = PinnedRods::new(
                    bodies,
                    list,
                    PinnedOptions { gravity: gravity.truncate(), projection },
                )
                .map_err(sim("model"))?;
                let lengths: Vec<f64> = rods.iter().map(|r| r.length).collect();
                let skeleton = rods_skeleton(&lengths).map_err(|e| sim("model")(e.into()))?;
                let longest = lengths.iter().copied().fold(0.0, f64::max);
                let (mesh, weights) = rod_body(&skeleton, (0.04 * longest) as f32)
                    .map_err(|e| sim("model")(e.into()))?;
                (Model::Pinned { rods: system, lengths }, skeleton, mesh, weights)
            }
        };
        let pose = Pose::rest(&skeleton);
        let mut scene = RagdollScene {
            model,
            skeleton,
            mesh,
            weights,
            pose,
            obstacles: obstacle_meshes(&self.ground, &self.obstacles),
            time: 0.0,
            last: RagdollFrame::default(),
        };
        scene.write_pose().map_err(sim("model"))?;
        scene.last = scene.measure(0, 0);
        Ok(scene)
    }

    fn obstacles(&self) -> Res<Vec<Obstacle>> {
        let mut out = Vec::new();
        match &self.ground {
            GroundDescription::Plane { height } => {
                if !height.is_finite() {
                    return Err(value("ground.height", "finite", height));
                }
                out.push(Obstacle::plane(DVec3::Y, *height).map_err(sim("ground"))?);
            }
            GroundDescription::Stairs { origin, direction, steps, rise, run, width } => {
                let origin = finite3("ground.origin", *origin)?;
                let direction = finite3("ground.direction", *direction)?;
                out.extend(
                    Obstacle::stairs(origin, direction, *steps, *rise, *run, *width)
                        .map_err(sim("ground"))?,
                );
                // The floor at the foot of the flight.
                let floor = origin.y - *steps as f64 * rise;
                out.push(Obstacle::plane(DVec3::Y, floor).map_err(sim("ground"))?);
            }
            GroundDescription::None => {}
        }
        for (i, b) in self.obstacles.iter().enumerate() {
            let at = format!("obstacles[{i}]");
            let center = finite3(&format!("{at}.center"), b.center)?;
            let half = finite3(&format!("{at}.half_extents"), b.half_extents)?;
            if !b.yaw.is_finite() {
                return Err(value(format!("{at}.yaw"), "finite", b.yaw));
            }
            let frame = Frame { position: center, rotation: DQuat::from_rotation_y(b.yaw) };
            out.push(Obstacle::cuboid(frame, half).map_err(sim(&at))?);
        }
        Ok(out)
    }
}

impl SolverDescription {
    fn options(&self, gravity: DVec3) -> Res<ArticulatedOptions> {
        let d = ArticulatedOptions::DEFAULT;
        if !(self.substep.is_finite() && (MIN_SUBSTEP..=0.05).contains(&self.substep)) {
            return Err(value("solver.substep", "in [1e-4, 0.05] s", self.substep));
        }
        if !(1..=1000).contains(&self.iterations) {
            return Err(value("solver.iterations", "in 1..=1000", self.iterations));
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(value("solver.friction", "non-negative and finite", self.friction));
        }
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(value("solver.restitution", "in [0, 1]", self.restitution));
        }
        Ok(ArticulatedOptions {
            gravity,
            integrator: match self.integrator {
                IntegratorDescription::SymplecticEuler => Integrator::SymplecticEuler,
                IntegratorDescription::Midpoint => Integrator::Midpoint,
            },
            limits: self.limits,
            self_collision: self.self_collision,
            restitution: self.restitution,
            friction: self.friction,
            iterations: self.iterations,
            max_substep: self.substep,
            max_substeps: d.max_substeps.max((MAX_FRAME_STEP / self.substep).ceil() as usize),
        })
    }
}

/// The finest substep a description may ask for, s: finer than any
/// ragdoll needs, and it bounds the work of one frame.
pub const MIN_SUBSTEP: f64 = 1e-4;

/// The longest frame [`RagdollScene::step`] takes, s (a frame of 4 fps).
pub const MAX_FRAME_STEP: f64 = 0.25;

/// The humanoid's procedural clip named `name`.
fn humanoid_clip(skeleton: &Skeleton, name: &str) -> Res<Clip> {
    let clip = match name {
        "walk" => humanoid::walk(skeleton, &humanoid::Gait::default()),
        "run" => humanoid::run(skeleton, &humanoid::Gait::run()),
        "jump" => humanoid::jump(skeleton, &humanoid::JumpParams::default()),
        "fall_over" => humanoid::fall_over(skeleton, &humanoid::FallParams::default()),
        _ => return Err(value("model.start.clip", "walk, run, jump or fall_over", name)),
    };
    clip.map_err(|e| sim("model.start.clip")(e.into()))
}

/// A chain's skeleton: joint `i` at the top of rod `i`, hanging along
/// `−y`, and a tip joint at the end of the last rod.
fn chain_skeleton(lengths: &[f64]) -> Result<Skeleton, crate::error::RigError> {
    let mut joints = Vec::with_capacity(lengths.len() + 1);
    joints.push(Joint::new("rod_0", None, Vec3::ZERO));
    for i in 1..lengths.len() {
        joints.push(Joint::new(
            format!("rod_{i}"),
            Some(i - 1),
            Vec3::new(0.0, -(lengths[i - 1] as f32), 0.0),
        ));
    }
    let n = lengths.len();
    joints.push(Joint::new("tip", Some(n - 1), Vec3::new(0.0, -(lengths[n - 1] as f32), 0.0)));
    Skeleton::new(joints)
}

/// Free rods' skeleton: per rod a root joint at its start (`−x` end) and a
/// tip joint at its end.
fn rods_skeleton(lengths: &[f64]) -> Result<Skeleton, crate::error::RigError> {
    let mut joints = Vec::with_capacity(2 * lengths.len());
    for (i, l) in lengths.iter().enumerate() {
        joints.push(Joint::new(format!("rod_{i}"), None, Vec3::ZERO));
        joints.push(Joint::new(
            format!("rod_{i}_end"),
            Some(2 * i),
            Vec3::new(*l as f32, 0.0, 0.0),
        ));
    }
    Skeleton::new(joints)
}

/// A body of round rods along every bone of `skeleton`, radius `r`.
fn rod_body(skeleton: &Skeleton, r: f32) -> Result<(Mesh, SkinWeights), crate::error::RigError> {
    let parts: Vec<humanoid::LimbPart> = (0..skeleton.len())
        .filter_map(|c| {
            skeleton.parent(c).map(|j| humanoid::LimbPart {
                joint: j,
                tip: c,
                radii: (r, r),
                extend: 0.0,
            })
        })
        .collect();
    humanoid::lathe_body(skeleton, &parts, 12)
}

impl RagdollScene {
    /// The model's name: `"humanoid"`, `"chain"` or `"pinned_rods"`.
    #[must_use]
    pub fn model_name(&self) -> &'static str {
        match self.model {
            Model::Humanoid(_) => "humanoid",
            Model::Chain { .. } => "chain",
            Model::Pinned { .. } => "pinned_rods",
        }
    }

    /// How many substeps a frame of `dt` seconds takes (for work budgets):
    /// the articulated models' `⌈dt / substep⌉`, one per call for pinned rods.
    #[must_use]
    pub fn substeps_for(&self, dt: f64) -> u64 {
        let substep = match &self.model {
            Model::Humanoid(r) => r.body().options().max_substep,
            Model::Chain { body, .. } => body.options().max_substep,
            Model::Pinned { .. } => crate::sim::rigid::MAX_RIGID_STEP,
        };
        (dt / substep).ceil().max(1.0) as u64
    }

    /// How many rigid bodies are simulated.
    #[must_use]
    pub fn bodies(&self) -> usize {
        match &self.model {
            Model::Humanoid(r) => r.body().links().len(),
            Model::Chain { links, .. } => *links,
            Model::Pinned { rods, .. } => rods.bodies().len(),
        }
    }

    /// Step the scene by `dt` seconds (the body sub-steps inside) and write
    /// the skeleton's pose.
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a `dt` that is not finite, positive and at
    /// most [`MAX_FRAME_STEP`]; the body's own error (the state is then left
    /// as before the step).
    pub fn step(&mut self, dt: f64) -> Result<RagdollFrame, SimError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= MAX_FRAME_STEP) {
            #[allow(
                clippy::cast_possible_truncation,
                reason = "the error reports the step in f32"
            )]
            return Err(SimError::TimeStep { dt: dt as f32, max: MAX_FRAME_STEP as f32 });
        }
        // The rigid-body models take at most MAX_RIGID_STEP per call.
        let n = (dt / crate::sim::rigid::MAX_RIGID_STEP).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        let mut contacts = 0;
        let mut substeps = 0;
        for _ in 0..n {
            match &mut self.model {
                Model::Humanoid(r) => {
                    let rep = r.step(h)?;
                    contacts = rep.contacts;
                    substeps += rep.substeps;
                }
                Model::Chain { body, .. } => {
                    let rep = body.step(h)?;
                    contacts = rep.contacts;
                    substeps += rep.substeps;
                }
                Model::Pinned { rods, .. } => {
                    rods.step(h)?;
                    substeps += 1;
                }
            }
        }
        self.time += dt;
        self.write_pose()?;
        self.last = self.measure(contacts, substeps);
        Ok(self.last)
    }

    fn measure(&self, contacts: usize, substeps: usize) -> RagdollFrame {
        let mut f = RagdollFrame { time: self.time, contacts, substeps, ..RagdollFrame::default() };
        match &self.model {
            Model::Humanoid(r) => articulated_figures(r.body(), &mut f),
            Model::Chain { body, .. } => articulated_figures(body, &mut f),
            Model::Pinned { rods, .. } => {
                let c = rods.center_of_mass();
                f.kinetic = rods
                    .bodies()
                    .iter()
                    .map(|b| {
                        0.5 * (b.mass * b.velocity.length_squared()
                            + b.inertia * b.angular_velocity * b.angular_velocity)
                    })
                    .sum();
                f.potential = rods.energy() - f.kinetic;
                let p = rods.linear_momentum();
                f.linear_momentum = [p.x, p.y, 0.0];
                f.angular_momentum = [0.0, 0.0, rods.angular_momentum(c)];
                f.center_of_mass = [c.x, c.y, 0.0];
                f.drift = rods.pin_separation();
            }
        }
        f
    }

    /// Write the body's state into the skeleton's pose.
    fn write_pose(&mut self) -> Result<(), SimError> {
        match &self.model {
            Model::Humanoid(r) => r.write_pose(&mut self.pose),
            Model::Chain { body, links } => {
                let frames = body.frames();
                self.pose.set_rest(&self.skeleton);
                for i in 0..*links {
                    let local = match self.skeleton.parent(i) {
                        Some(p) => relative(&frames[p], &frames[i]),
                        None => frames[i],
                    };
                    self.pose.translations[i] = local.position.as_vec3();
                    self.pose.rotations[i] = to_quat(local.rotation);
                }
                Ok(())
            }
            Model::Pinned { rods, lengths } => {
                self.pose.set_rest(&self.skeleton);
                for (i, (b, l)) in rods.bodies().iter().zip(lengths).enumerate() {
                    let start = b.point(DVec2::new(-0.5 * l, 0.0));
                    self.pose.translations[2 * i] = Vec3::new(start.x as f32, start.y as f32, 0.0);
                    self.pose.rotations[2 * i] = Quat::from_rotation_z(b.angle as f32);
                }
                Ok(())
            }
        }
    }

    /// The skeleton the pose is written for.
    #[must_use]
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The current pose.
    #[must_use]
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// The body's mesh in the skeleton's rest pose.
    #[must_use]
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The mesh's skin weights.
    #[must_use]
    pub fn weights(&self) -> &SkinWeights {
        &self.weights
    }

    /// The ground and boxes, as meshes to draw.
    #[must_use]
    pub fn obstacle_meshes(&self) -> &[Mesh] {
        &self.obstacles
    }

    /// The figures of the last frame.
    #[must_use]
    pub fn last(&self) -> &RagdollFrame {
        &self.last
    }

    /// The simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The body's mesh skinned into the current pose (linear blend).
    ///
    /// # Errors
    /// [`SimError::Rig`] if skinning fails.
    pub fn skinned(&self, out: &mut Mesh) -> Result<(), SimError> {
        let mut palette = Vec::new();
        skinning_palette(
            &self.skeleton,
            &self.pose,
            &self.skeleton.inverse_bind_matrices(),
            &mut palette,
        )?;
        skin_lbs(&self.mesh, &self.weights, &palette, out)?;
        Ok(())
    }

    /// The joint limits of the humanoid (empty for the other models), for
    /// callers that check poses.
    #[must_use]
    pub fn limits(&self) -> Vec<JointLimit> {
        match self.model {
            Model::Humanoid(_) => humanoid::limits(),
            _ => Vec::new(),
        }
    }
}

fn articulated_figures(body: &ArticulatedBody, f: &mut RagdollFrame) {
    f.kinetic = body.kinetic_energy();
    f.potential = body.potential_energy();
    let c = body.center_of_mass();
    f.linear_momentum = body.linear_momentum().to_array();
    f.angular_momentum = body.angular_momentum(c).to_array();
    f.center_of_mass = c.to_array();
    f.drift = body.joint_drift();
    f.limit_violation = body.limit_violation();
    f.penetration = body.contacts().iter().map(|c| c.depth).fold(0.0, f64::max);
}

/// `child` in `parent`'s frame.
fn relative(parent: &Frame, child: &Frame) -> Frame {
    let inv = parent.rotation.conjugate();
    Frame {
        position: inv * (child.position - parent.position),
        rotation: (inv * child.rotation).normalize(),
    }
}

fn to_quat(q: DQuat) -> Quat {
    Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32).normalize()
}

/// The ground and boxes as meshes: a 12 m square for a plane, a box per
/// step and obstacle.
fn obstacle_meshes(ground: &GroundDescription, boxes: &[BoxDescription]) -> Vec<Mesh> {
    let mut out = Vec::new();
    match ground {
        GroundDescription::Plane { height } => {
            out.push(cuboid_mesh(
                Vec3::new(0.0, *height as f32 - 0.01, 0.0),
                Vec3::new(6.0, 0.01, 6.0),
                Quat::IDENTITY,
            ));
        }
        GroundDescription::Stairs { origin, direction, steps, rise, run, width } => {
            let d = DVec3::new(direction[0], 0.0, direction[2]).normalize_or(DVec3::X);
            let yaw = (-d.z).atan2(d.x) as f32;
            let o = DVec3::from_array(*origin);
            let depth = *steps as f64 * rise;
            for k in 0..*steps {
                let top = o.y - k as f64 * rise;
                let h = top - (o.y - depth) + 0.05;
                let c = o + d * (k as f64 + 0.5) * run;
                out.push(cuboid_mesh(
                    Vec3::new(c.x as f32, (top - 0.5 * h) as f32, c.z as f32),
                    Vec3::new(0.5 * *run as f32, 0.5 * h as f32, 0.5 * *width as f32),
                    Quat::from_rotation_y(yaw),
                ));
            }
            // The floor (a plane in the simulation), drawn 12 m square
            // around the foot of the flight.
            let c = o + d * (*steps as f64 * run);
            out.push(cuboid_mesh(
                Vec3::new(c.x as f32, (o.y - depth) as f32 - 0.01, c.z as f32),
                Vec3::new(6.0, 0.01, 6.0),
                Quat::from_rotation_y(yaw),
            ));
        }
        GroundDescription::None => {}
    }
    for b in boxes {
        out.push(cuboid_mesh(
            DVec3::from_array(b.center).as_vec3(),
            DVec3::from_array(b.half_extents).as_vec3(),
            Quat::from_rotation_y(b.yaw as f32),
        ));
    }
    out
}

/// A box as 24 vertices (flat normals) and 12 triangles.
fn cuboid_mesh(center: Vec3, half: Vec3, rotation: Quat) -> Mesh {
    let mut m = Mesh::new();
    let faces = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    for n in faces {
        let (u, v) = if n.x != 0.0 {
            (Vec3::Y, Vec3::Z)
        } else if n.y != 0.0 {
            (Vec3::Z, Vec3::X)
        } else {
            (Vec3::X, Vec3::Y)
        };
        let (u, v) = if n.dot(u.cross(v)) > 0.0 { (u, v) } else { (v, u) };
        let base = m.positions.len() as u32;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = (n + u * a + v * b) * half;
            m.positions.push(center + rotation * p);
            m.normals.push(rotation * n);
            m.uvs.push(Vec2::new(0.5 * (a + 1.0), 0.5 * (b + 1.0)));
        }
        m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

/// Bake `frames` frames of `scene` at `fps` into a clip (frame 0 the start
/// pose), calling `progress` after each step.
///
/// # Errors
/// As [`RagdollScene::step`]; [`SimError::Rig`] if the poses do not make a
/// clip.
pub fn bake(
    scene: &mut RagdollScene,
    frames: usize,
    fps: f64,
    name: &str,
    progress: &mut dyn FnMut(&RagdollFrame),
) -> Result<(Clip, Vec<RagdollFrame>), SimError> {
    let mut times = Vec::with_capacity(frames);
    let mut poses = Vec::with_capacity(frames);
    let mut figures = Vec::with_capacity(frames);
    times.push(0.0);
    poses.push(scene.pose().clone());
    figures.push(*scene.last());
    for k in 1..frames {
        let f = scene.step(1.0 / fps)?;
        times.push((k as f64 / fps) as f32);
        poses.push(scene.pose().clone());
        figures.push(f);
        progress(&f);
    }
    let clip = Clip::from_poses(name, scene.skeleton(), &times, &poses)?;
    Ok((clip, figures))
}
