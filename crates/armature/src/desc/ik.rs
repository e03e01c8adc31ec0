//! Inverse-kinematics scenes: a model (the built-in humanoid, or a chain of
//! bones with their joints), end effectors with their targets, and the
//! solver, as plain data (JSON or TOML) that builds an [`IkScene`] —
//! Chapter 21's "which bones should I move to pick up a cup?".
//!
//! ```
//! use armature::desc::IkDescription;
//! let json = r#"{
//!     "model": {"kind": "chain", "bones": [
//!         {"length": 1.0, "joint": {"kind": "hinge", "min_degrees": -150, "max_degrees": 150}},
//!         {"length": 0.8},
//!         {"length": 0.5}
//!     ]},
//!     "effectors": [{"joint": "end", "target": [1.2, 1.1, 0.0]}],
//!     "solver": "ccd"
//! }"#;
//! let desc: IkDescription = serde_json::from_str(json)?;
//! let scene = desc.build()?;
//! let reach = scene.solve()?;
//! assert!(reach.report.reached);
//! assert!(reach.report.position_error < 1e-4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The format
//!
//! Every object refuses unknown fields.
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `model` | `{"kind": "humanoid", "segments": 12, "free_root": false}` (the built-in 26-joint humanoid and its joint limits, a body of lathes with `segments` around each limb; the hips stay put unless `free_root`) or `{"kind": "chain", "bones": […], "base": [x, y, z]}` (below) | the humanoid |
//! | `effectors` | a list of `{"joint", "point", "target", "orientation", "weight"}`: the joint (by name) the effector rides on, the point in its frame (default the origin), the target position, an optional target orientation as a unit quaternion `[x, y, z, w]` (world frame), and a weight (default 1) | the humanoid's right hand reaching for a cup at `[-0.25, 1.1, 0.35]` |
//! | `solver` | `dls` (damped least squares, any tree, position and orientation), `ccd`, `fabrik`, or `approach` (Chapter 21's `IKapproach`, one small step per frame) | `dls` |
//! | `tolerance` | position tolerance, metres | 1e-4 |
//! | `rotation_tolerance` | orientation tolerance, radians | 1e-3 |
//! | `max_iterations` | iteration cap per solve; `(frames + restarts) × max_iterations × joints` may be at most 2²⁸, so a scene's time is bounded before it runs | 200 |
//! | `restarts` | further attempts from perturbed starts when a solve stalls (the last frame only: a restart mid-reach would jump) | 8 |
//! | `frames` | frames of the reach: each effector's target moves from where the effector starts to its target along a straight line (smoothstep in time), each frame solved from the last — Chapter 21's motion path; 1 solves once | 48 |
//! | `fps` | frames per second of the baked clip | 30 |
//!
//! A chain's bones, from the base out; joint `k` sits at the start of bone
//! `k` and a fixed joint `end` at the tip of the last bone:
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `name` | the joint's name | `bone{k}` |
//! | `length` | the bone's length (positive) | — |
//! | `direction` | the bone's direction in its joint's frame | `[1, 0, 0]` |
//! | `joint` | `{"kind": "hinge", "axis": [x, y, z], "min_degrees", "max_degrees"}` (the range may pass ±180°), `{"kind": "ball", "swing_degrees", "twist_degrees": [min, max]}` (a cone about the bone), or `{"kind": "fixed"}` | a hinge about `z`, ±180°: a 2-D chain in the `xy` plane |

use super::value_error as value;
use super::{DescError, DescErrorReason};
use crate::anim::ik::{
    ik_approach, ApproachOptions, Ccd, Dls, Dof, Effector, Fabrik, Frame, IkReport, Link, Linkage,
    LinkagePose, SolveOptions, Solver, Target,
};
use crate::anim::{humanoid, BallSocket, Joint, JointLimit, Pose, Skeleton, SkinWeights};
use crate::error::RigError;
use crate::mesh::Mesh;
use glam::{DQuat, DVec3, Vec3};
use serde::{Deserialize, Serialize};

/// An inverse-kinematics scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkDescription {
    /// The model.
    #[serde(default)]
    pub model: ModelDescription,
    /// The end effectors.
    #[serde(default = "default_effectors")]
    pub effectors: Vec<EffectorDescription>,
    /// The solver.
    #[serde(default)]
    pub solver: SolverName,
    /// Position tolerance (metres).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Orientation tolerance (radians).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation_tolerance: Option<f64>,
    /// Iteration cap per solve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<usize>,
    /// Restarts when a solve stalls.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restarts: Option<usize>,
    /// Frames of the reach.
    #[serde(default = "default_frames")]
    pub frames: usize,
    /// Frames per second of the baked clip.
    #[serde(default = "default_fps")]
    pub fps: f32,
}

impl Default for IkDescription {
    fn default() -> Self {
        Self {
            model: ModelDescription::default(),
            effectors: default_effectors(),
            solver: SolverName::default(),
            tolerance: None,
            rotation_tolerance: None,
            max_iterations: None,
            restarts: None,
            frames: default_frames(),
            fps: default_fps(),
        }
    }
}

fn default_frames() -> usize {
    48
}

fn default_fps() -> f32 {
    30.0
}

fn default_segments() -> usize {
    12
}

/// Where the default scene's cup stands: in front of the humanoid's right
/// shoulder, at table height.
pub const CUP: [f64; 3] = [-0.25, 1.1, 0.35];

fn default_effectors() -> Vec<EffectorDescription> {
    vec![EffectorDescription {
        joint: "hand_end_r".into(),
        point: None,
        target: CUP,
        orientation: None,
        weight: None,
    }]
}

/// The model of an [`IkDescription`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelDescription {
    /// The built-in humanoid ([`humanoid::skeleton`], [`humanoid::limits`]).
    Humanoid {
        /// The body's lathe resolution around each limb.
        #[serde(default = "default_segments")]
        segments: usize,
        /// Let the solver turn the hips (the root) too: the whole body
        /// leans. Off, the hips stay as they are and the feet on the ground.
        #[serde(default)]
        free_root: bool,
    },
    /// A chain of bones.
    Chain {
        /// The bones, from the base out.
        bones: Vec<BoneDescription>,
        /// Where the chain starts.
        #[serde(default)]
        base: [f64; 3],
    },
}

impl Default for ModelDescription {
    fn default() -> Self {
        Self::Humanoid { segments: default_segments(), free_root: false }
    }
}

/// One bone of a chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoneDescription {
    /// The joint's name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The bone's length.
    pub length: f64,
    /// Its direction in the joint's frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// The joint at its start.
    #[serde(default)]
    pub joint: JointDescription,
}

/// A chain joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum JointDescription {
    /// A hinge.
    Hinge {
        /// Its axis (default `z`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        axis: Option<[f64; 3]>,
        /// Lowest angle, degrees (default −180).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min_degrees: Option<f64>,
        /// Highest angle, degrees (default 180).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_degrees: Option<f64>,
    },
    /// A ball and socket: a cone about the bone and a twist range.
    Ball {
        /// The cone's half-angle, degrees (absent: free).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        swing_degrees: Option<f32>,
        /// The twist range, degrees (default ±180).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        twist_degrees: Option<[f32; 2]>,
    },
    /// No motion.
    Fixed,
}

impl Default for JointDescription {
    fn default() -> Self {
        Self::Hinge { axis: None, min_degrees: None, max_degrees: None }
    }
}

/// One end effector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffectorDescription {
    /// The joint it rides on.
    pub joint: String,
    /// The point in that joint's frame (default the joint itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 3]>,
    /// The target position.
    pub target: [f64; 3],
    /// The target orientation, a unit quaternion `[x, y, z, w]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<[f64; 4]>,
    /// Its weight.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
}

/// Which solver an [`IkDescription`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverName {
    /// Damped least squares.
    #[default]
    Dls,
    /// Cyclic coordinate descent.
    Ccd,
    /// Forward and backward reaching.
    Fabrik,
    /// Chapter 21's `IKapproach`: one small step per frame.
    Approach,
}

/// A built scene: the skeleton and body for export, the linkage the
/// solvers work on (link `i` is joint `i`), the effectors and the options.
#[derive(Debug, Clone)]
pub struct IkScene {
    /// The skeleton (joint translations of the model, rest rotations).
    pub skeleton: Skeleton,
    /// The linkage.
    pub linkage: Linkage,
    /// A body bound to the skeleton (the humanoid's lathes, or a lathe per
    /// bone of a chain).
    pub mesh: Mesh,
    /// Its skin weights.
    pub weights: SkinWeights,
    /// The effectors.
    pub effectors: Vec<Effector>,
    /// The solver.
    pub solver: SolverName,
    /// Its options.
    pub options: SolveOptions,
    /// Frames of the reach.
    pub frames: usize,
    /// Frames per second.
    pub fps: f32,
}

/// A solved scene: one pose per frame of the reach, the report of each
/// frame's solve, and the last frame's report.
#[derive(Debug, Clone)]
pub struct IkSolution {
    /// Linkage coordinates per frame.
    pub coordinates: Vec<LinkagePose>,
    /// Skeleton poses per frame.
    pub poses: Vec<Pose>,
    /// Times of the frames (seconds).
    pub times: Vec<f32>,
    /// Each frame's report.
    pub frame_reports: Vec<IkReport>,
    /// The last frame's report: the targets themselves.
    pub report: IkReport,
}

fn rig(field: impl Into<String>) -> impl FnOnce(RigError) -> DescError {
    let field = field.into();
    move |e| DescError::new(field, DescErrorReason::Rig(e))
}

/// A chain's skeleton and linkage.
fn chain(bones: &[BoneDescription], base: [f64; 3]) -> Result<(Skeleton, Linkage), DescError> {
    if bones.is_empty() {
        return Err(value("model.bones", "at least one bone", "[]"));
    }
    crate::limits::Limits::check(
        "max_joints",
        "chain bones",
        bones.len() as u64 + 1,
        crate::limits::Limits::current().max_joints as u64,
    )
    .map_err(|e| rig("model.bones")(RigError::Limit(e)))?;
    let mut joints = Vec::with_capacity(bones.len() + 1);
    let mut links = Vec::with_capacity(bones.len() + 1);
    let mut offset = DVec3::ZERO;
    for (k, b) in bones.iter().enumerate() {
        let at = |f: &str| format!("model.bones[{k}]{f}");
        if !(b.length.is_finite() && b.length > 0.0) {
            return Err(value(at(".length"), "positive and finite", b.length));
        }
        let dir = DVec3::from_array(b.direction.unwrap_or([1.0, 0.0, 0.0]));
        let dir = crate::validate::direction("bone direction", dir)
            .map_err(|e| rig(at(".direction"))(RigError::Parameter(e)))?;
        let name = b.name.clone().unwrap_or_else(|| format!("bone{k}"));
        let dof = match &b.joint {
            JointDescription::Hinge { axis, min_degrees, max_degrees } => Dof::hinge(
                DVec3::from_array(axis.unwrap_or([0.0, 0.0, 1.0])),
                min_degrees.unwrap_or(-180.0).to_radians(),
                max_degrees.unwrap_or(180.0).to_radians(),
            )
            .map_err(rig(at(".joint")))?,
            JointDescription::Ball { swing_degrees, twist_degrees } => match swing_degrees {
                None if twist_degrees.is_none() => Dof::Ball(None),
                _ => {
                    let [t0, t1] = twist_degrees.unwrap_or([-180.0, 180.0]);
                    let b = BallSocket::cone(
                        dir.as_vec3(),
                        swing_degrees.unwrap_or(180.0).to_radians(),
                        t0.to_radians(),
                        t1.to_radians(),
                    )
                    .map_err(rig(at(".joint")))?;
                    Dof::Ball(Some(b))
                }
            },
            JointDescription::Fixed => Dof::Fixed,
        };
        let parent = k.checked_sub(1);
        let at_offset = if k == 0 { DVec3::from_array(base) } else { offset };
        joints.push(Joint::new(name.clone(), parent, at_offset.as_vec3()));
        links.push(Link::new(name, parent, at_offset, dof));
        offset = dir * b.length;
    }
    let n = bones.len();
    joints.push(Joint::new("end", Some(n - 1), offset.as_vec3()));
    links.push(Link::new("end", Some(n - 1), offset, Dof::Fixed));
    let skeleton = Skeleton::new(joints).map_err(rig("model.bones"))?;
    let linkage = Linkage::new(links, Frame::IDENTITY).map_err(rig("model.bones"))?;
    Ok((skeleton, linkage))
}

impl IkDescription {
    /// Build the scene.
    ///
    /// # Errors
    /// A [`DescError`] naming the field (`model.bones[2].length`,
    /// `effectors[0].joint`, `fps`) with what is wrong.
    pub fn build(&self) -> Result<IkScene, DescError> {
        let (skeleton, linkage, mesh, weights) = match &self.model {
            ModelDescription::Humanoid { segments, free_root } => {
                let skeleton = humanoid::skeleton();
                let mut limits = humanoid::limits();
                if !free_root {
                    limits[0] = JointLimit::Fixed;
                }
                let linkage = Linkage::from_skeleton(&skeleton, &limits).map_err(rig("model"))?;
                let (mesh, weights) =
                    humanoid::body(&skeleton, *segments).map_err(rig("model.segments"))?;
                (skeleton, linkage, mesh, weights)
            }
            ModelDescription::Chain { bones, base } => {
                let (skeleton, linkage) = chain(bones, *base)?;
                let shortest = bones.iter().map(|b| b.length).fold(f64::INFINITY, f64::min);
                let (mesh, weights) = humanoid::bone_body(&skeleton, 12, (0.06 * shortest) as f32)
                    .map_err(rig("model.bones"))?;
                (skeleton, linkage, mesh, weights)
            }
        };
        let mut effectors = Vec::with_capacity(self.effectors.len());
        for (k, e) in self.effectors.iter().enumerate() {
            let at = |f: &str| format!("effectors[{k}]{f}");
            let link = linkage.find(&e.joint).map_err(rig(at(".joint")))?;
            let position = DVec3::from_array(e.target);
            let target = match e.orientation {
                None => Target::Position(position),
                Some(q) => {
                    let q = DQuat::from_array(q);
                    let len = q.length();
                    if !(len.is_finite() && (len - 1.0).abs() <= 1e-3) {
                        return Err(value(at(".orientation"), "a unit quaternion [x, y, z, w]", q));
                    }
                    Target::Frame(Frame { position, rotation: q / len })
                }
            };
            let mut eff =
                Effector::new(link, DVec3::from_array(e.point.unwrap_or_default()), target);
            eff.weight = e.weight.unwrap_or(1.0);
            effectors.push(eff);
        }
        crate::anim::ik::check_effectors(&linkage, &effectors).map_err(rig("effectors"))?;
        let d = SolveOptions::default();
        let positive = |name: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(x)
            } else {
                Err(value(name, "positive and finite", x))
            }
        };
        let options = SolveOptions {
            position_tolerance: positive("tolerance", self.tolerance.unwrap_or(1e-4))?,
            rotation_tolerance: positive(
                "rotation_tolerance",
                self.rotation_tolerance.unwrap_or(1e-3),
            )?,
            max_iterations: self.max_iterations.unwrap_or(200),
            restarts: self.restarts.unwrap_or(d.restarts),
            seed: d.seed,
        };
        if !(1..=100_000).contains(&options.max_iterations) {
            return Err(value("max_iterations", "in 1..=100000", options.max_iterations));
        }
        if options.restarts > 1000 {
            return Err(value("restarts", "at most 1000", options.restarts));
        }
        if !(1..=10_000).contains(&self.frames) {
            return Err(value("frames", "in 1..=10000", self.frames));
        }
        // The work a reach may ask for: every frame may run its full
        // iteration cap (the last frame once per restart too), each
        // iteration touching every link.
        let work = (self.frames as u64 + options.restarts as u64)
            * options.max_iterations as u64
            * linkage.len() as u64;
        if work > MAX_WORK {
            return Err(value(
                "max_iterations",
                "small enough that (frames + restarts) × max_iterations × joints ≤ 2^28",
                work,
            ));
        }
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 1000.0) {
            return Err(value("fps", "in (0, 1000]", self.fps));
        }
        Ok(IkScene {
            skeleton,
            linkage,
            mesh,
            weights,
            effectors,
            solver: self.solver,
            options,
            frames: self.frames,
            fps: self.fps,
        })
    }
}

/// The most link-iterations a scene may ask for: `(frames + restarts) ×
/// max_iterations × joints`.
const MAX_WORK: u64 = 1 << 28;

/// `smoothstep(s) = 3s² − 2s³`.
fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

impl IkScene {
    /// The skeleton's rest pose as linkage coordinates.
    #[must_use]
    pub fn rest(&self) -> LinkagePose {
        LinkagePose::zero(self.linkage.len())
    }

    /// Solve the reach: each frame moves every effector's target a step
    /// further along the straight line from where the effector starts to
    /// its target (smoothstep in time; orientations by slerp) and solves
    /// from the frame before; with [`SolverName::Approach`] each frame is
    /// one call of Chapter 21's `IKapproach` toward the final targets.
    ///
    /// # Errors
    /// The solver's [`RigError`] (bad effectors). An unreachable target is
    /// not an error: the report says `reached: false`.
    pub fn solve(&self) -> Result<IkSolution, RigError> {
        let mut pose = self.rest();
        let start = self.linkage.frames(&pose);
        let starts: Vec<Frame> = self.effectors.iter().map(|e| e.frame(&start)).collect();
        let mut coordinates = Vec::with_capacity(self.frames);
        let mut frame_reports = Vec::with_capacity(self.frames);
        let mut effectors = self.effectors.clone();
        for k in 0..self.frames {
            let s = if self.frames == 1 { 1.0 } else { k as f64 / (self.frames - 1) as f64 };
            let s = smoothstep(s);
            for (e, (goal, from)) in effectors.iter_mut().zip(self.effectors.iter().zip(&starts)) {
                e.target = match goal.target {
                    Target::Position(p) => Target::Position(from.position.lerp(p, s)),
                    Target::Frame(f) => Target::Frame(Frame {
                        position: from.position.lerp(f.position, s),
                        rotation: from.rotation.slerp(f.rotation, s).normalize(),
                    }),
                };
            }
            // Restarts jump to a random pose: in the middle of a reach that
            // would be a pop, so only the last frame may use them.
            let restarts = if k + 1 == self.frames { self.options.restarts } else { 0 };
            let report = self.step(&effectors, &mut pose, restarts)?;
            coordinates.push(pose.clone());
            frame_reports.push(report);
        }
        let report = IkReport::measure(
            &self.linkage,
            &self.effectors,
            &pose,
            &self.options,
            frame_reports.iter().map(|r| r.iterations).sum(),
            frame_reports.iter().map(|r| r.restarts).sum(),
        );
        let mut poses = Vec::with_capacity(coordinates.len());
        for c in &coordinates {
            let mut p = Pose::rest(&self.skeleton);
            self.linkage.write_pose(c, &mut p)?;
            poses.push(p);
        }
        let times = (0..poses.len()).map(|k| k as f32 / self.fps).collect();
        Ok(IkSolution { coordinates, poses, times, frame_reports, report })
    }

    /// One frame's solve toward `effectors` from `pose`.
    fn step(
        &self,
        effectors: &[Effector],
        pose: &mut LinkagePose,
        restarts: usize,
    ) -> Result<IkReport, RigError> {
        let linkage = &self.linkage;
        let options = &SolveOptions { restarts, ..self.options };
        match self.solver {
            SolverName::Dls => Dls::default().solve(linkage, effectors, pose, options),
            SolverName::Ccd => Ccd.solve(linkage, effectors, pose, options),
            SolverName::Fabrik => Fabrik.solve(linkage, effectors, pose, options),
            SolverName::Approach => {
                // One call per frame toward the final targets themselves.
                for e in &self.effectors {
                    ik_approach(linkage, e, pose, &ApproachOptions::default())?;
                }
                Ok(IkReport::measure(linkage, &self.effectors, pose, options, 1, 0))
            }
        }
    }

    /// The effectors' world positions in a pose.
    #[must_use]
    pub fn effector_positions(&self, pose: &LinkagePose) -> Vec<Vec3> {
        let frames = self.linkage.frames(pose);
        self.effectors.iter().map(|e| e.frame(&frames).position.as_vec3()).collect()
    }
}
