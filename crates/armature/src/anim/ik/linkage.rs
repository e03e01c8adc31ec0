//! The model every inverse-kinematics solver works on: a tree of links in
//! `f64`, each turning relative to its parent by one joint with its
//! degrees of freedom and limits, and the end effectors with their targets.
//!
//! A [`Linkage`] is built by hand (a robot arm, a 2-D chain of hinges about
//! `z`) or from a [`Skeleton`] and its [`JointLimit`]s; a [`LinkagePose`]
//! holds the joint coordinates; [`Linkage::frames`] is forward kinematics.
//! Poses go back to the skeleton's [`Pose`] with [`Linkage::write_pose`].

use crate::anim::skeleton::check_joint_count;
use crate::anim::{swing_twist, twist_angle, BallSocket, JointLimit, Pose, Skeleton};
use crate::error::RigError;
use crate::rng::SplitMix64;
use crate::validate;
use glam::{DQuat, DVec3, Quat, Vec3};

/// The degrees of freedom of one joint, in the joint's frame after its rest
/// rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dof {
    /// No motion (a welded joint).
    Fixed,
    /// One rotation about `axis` by an angle in `[min, max]`. The range may
    /// be wider than `±π` (a continuous robot joint turning `[−2π, 2π]`):
    /// the angle, not the rotation, is the coordinate, so nothing wraps.
    Hinge {
        /// The unit axis.
        axis: DVec3,
        /// Lowest angle (radians).
        min: f64,
        /// Highest angle (radians).
        max: f64,
    },
    /// Any rotation, limited by a swing cone and twist range if given
    /// ([`BallSocket`], in the joint's frame after its rest rotation).
    Ball(Option<BallSocket>),
}

impl Dof {
    /// How many coordinates the joint has: 0, 1 or 3.
    #[must_use]
    pub fn count(&self) -> usize {
        match self {
            Self::Fixed => 0,
            Self::Hinge { .. } => 1,
            Self::Ball(_) => 3,
        }
    }

    /// A hinge about `axis` from `min` to `max`.
    ///
    /// # Errors
    /// [`RigError::Parameter`] for a zero or non-finite axis, a non-finite
    /// bound or `min > max`.
    pub fn hinge(axis: DVec3, min: f64, max: f64) -> Result<Self, RigError> {
        let axis = validate::direction("hinge axis", axis)?;
        let min = validate::finite("hinge min", min)?;
        let max = validate::finite("hinge max", max)?;
        if min > max {
            return validate::scalar("hinge max", "at least the hinge min", max);
        }
        Ok(Self::Hinge { axis, min, max })
    }
}

/// One link: a joint at `offset` in its parent's frame, its rest rotation,
/// and its degrees of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// A name for errors and output.
    pub name: String,
    /// The parent link, `None` for a root.
    pub parent: Option<usize>,
    /// Where the joint sits in its parent's frame (for a root: in the
    /// linkage's base frame).
    pub offset: DVec3,
    /// The joint's rotation at zero coordinates.
    pub rest: DQuat,
    /// What it may do.
    pub dof: Dof,
}

impl Link {
    /// A link named `name` at `offset` with no rest rotation.
    pub fn new(name: impl Into<String>, parent: Option<usize>, offset: DVec3, dof: Dof) -> Self {
        Self { name: name.into(), parent, offset, rest: DQuat::IDENTITY, dof }
    }

    /// The same link with rest rotation `rest`.
    #[must_use]
    pub fn with_rest(mut self, rest: DQuat) -> Self {
        self.rest = rest;
        self
    }
}

/// The world position and orientation of a link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Where the joint is.
    pub position: DVec3,
    /// How its frame is turned.
    pub rotation: DQuat,
}

impl Frame {
    /// The identity frame at the origin.
    pub const IDENTITY: Self = Self { position: DVec3::ZERO, rotation: DQuat::IDENTITY };

    /// A point given in this frame, in world coordinates.
    #[must_use]
    pub fn point(&self, local: DVec3) -> DVec3 {
        self.position + self.rotation * local
    }
}

/// A tree of links stored parents first, placed by a base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Linkage {
    links: Vec<Link>,
    base: Frame,
    /// First coordinate of each link in a coordinate vector.
    coord_start: Vec<usize>,
    coords: usize,
}

/// The joint coordinates of a [`Linkage`]: an angle per hinge and a
/// rotation per ball (relative to the rest rotation); fixed joints have
/// neither (their entries stay 0 and identity).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkagePose {
    /// Hinge angles (radians), one entry per link.
    pub angles: Vec<f64>,
    /// Ball rotations, one entry per link.
    pub rotations: Vec<DQuat>,
}

impl LinkagePose {
    /// All coordinates zero: every joint at its rest rotation.
    #[must_use]
    pub fn zero(links: usize) -> Self {
        Self { angles: vec![0.0; links], rotations: vec![DQuat::IDENTITY; links] }
    }

    /// A random pose inside `linkage`'s limits (seeded, so reproducible):
    /// hinge angles uniform within `spread` of zero and their range, balls
    /// turned about a random axis by less than `spread`, then clamped. The
    /// way to make reachable targets (forward kinematics of a random pose)
    /// for tests and benchmarks.
    #[must_use]
    pub fn random(linkage: &Linkage, rng: &mut SplitMix64, spread: f64) -> Self {
        let mut pose = Self::zero(linkage.len());
        for (i, l) in linkage.links().iter().enumerate() {
            match l.dof {
                Dof::Fixed => {}
                Dof::Hinge { min, max, .. } => {
                    pose.angles[i] = rng.f64_in(min.max(-spread), max.min(spread));
                }
                Dof::Ball(_) => {
                    let axis = DVec3::new(
                        rng.f64_in(-1.0, 1.0),
                        rng.f64_in(-1.0, 1.0),
                        rng.f64_in(-1.0, 1.0),
                    )
                    .normalize_or(DVec3::Y);
                    pose.rotations[i] = DQuat::from_axis_angle(axis, rng.f64_in(0.0, spread));
                }
            }
        }
        linkage.clamp(&mut pose);
        pose
    }
}

fn unit_quat(field: impl FnOnce() -> String, q: DQuat) -> Result<DQuat, RigError> {
    let len = q.length();
    if !q.is_finite() {
        return Err(RigError::NotFinite {
            field: field(),
            value: q.to_array().iter().map(|&x| x as f32).collect(),
        });
    }
    if (len - 1.0).abs() > 1e-6 {
        let v = q.to_array();
        return Err(RigError::NotUnit {
            field: field(),
            value: [v[0] as f32, v[1] as f32, v[2] as f32, v[3] as f32],
            length: len as f32,
        });
    }
    Ok(q / len)
}

impl Linkage {
    /// A linkage from links stored parents first, its root(s) placed in the
    /// world by `base`.
    ///
    /// # Errors
    /// [`RigError::NoJoints`] for no links; [`RigError::ParentOutOfRange`],
    /// [`RigError::ParentAfterChild`] for a parent that is not a link
    /// before; [`RigError::NotFinite`], [`RigError::NotUnit`] for an offset
    /// or rotation that is not a number or not a unit quaternion;
    /// [`RigError::Parameter`] for a hinge with a bad axis or `min > max`;
    /// [`RigError::Limit`] past [`crate::limits::Limits::max_joints`].
    pub fn new(links: Vec<Link>, base: Frame) -> Result<Self, RigError> {
        check_joint_count(links.len())?;
        let count = links.len();
        let mut links = links;
        for (i, l) in links.iter_mut().enumerate() {
            if let Some(p) = l.parent {
                if p >= count {
                    return Err(RigError::ParentOutOfRange {
                        joint: l.name.clone(),
                        index: i,
                        parent: p,
                        count,
                    });
                }
                if p >= i {
                    return Err(RigError::ParentAfterChild {
                        joint: l.name.clone(),
                        index: i,
                        parent: p,
                    });
                }
            }
            if !l.offset.is_finite() {
                return Err(RigError::NotFinite {
                    field: format!("link {:?} offset", l.name),
                    value: l.offset.to_array().iter().map(|&x| x as f32).collect(),
                });
            }
            l.rest = unit_quat(|| format!("link {:?} rest rotation", l.name), l.rest)?;
            if let Dof::Hinge { axis, min, max } = l.dof {
                l.dof = Dof::hinge(axis, min, max)?;
            }
        }
        let base_rotation = unit_quat(|| "linkage base rotation".into(), base.rotation)?;
        if !base.position.is_finite() {
            return Err(RigError::NotFinite {
                field: "linkage base position".into(),
                value: base.position.to_array().iter().map(|&x| x as f32).collect(),
            });
        }
        let mut coord_start = Vec::with_capacity(count);
        let mut coords = 0;
        for l in &links {
            coord_start.push(coords);
            coords += l.dof.count();
        }
        Ok(Self {
            links,
            base: Frame { position: base.position, rotation: base_rotation },
            coord_start,
            coords,
        })
    }

    /// The linkage of a skeleton's joints with their limits (one per joint:
    /// [`JointLimit::Free`] and [`JointLimit::BallSocket`] become
    /// [`Dof::Ball`], a [`JointLimit::Hinge`] a [`Dof::Hinge`], and
    /// [`JointLimit::Fixed`] a [`Dof::Fixed`]). Offsets are the rest
    /// translations; joint scales are not modelled (a skeleton that scales
    /// its joints solves as if unscaled).
    ///
    /// # Errors
    /// [`RigError::Count`] when `limits` does not have one entry per joint;
    /// the errors of [`Linkage::new`].
    pub fn from_skeleton(skeleton: &Skeleton, limits: &[JointLimit]) -> Result<Self, RigError> {
        if limits.len() != skeleton.len() {
            return Err(RigError::Count {
                field: "joint limits".into(),
                expected: skeleton.len(),
                got: limits.len(),
            });
        }
        let links = (0..skeleton.len())
            .map(|j| {
                let rest = &skeleton.rest()[j];
                let dof = match limits[j] {
                    JointLimit::Free => Dof::Ball(None),
                    JointLimit::Fixed => Dof::Fixed,
                    JointLimit::Hinge(h) => {
                        let (lo, hi) = h.range();
                        Dof::Hinge { axis: h.axis().as_dvec3(), min: lo.into(), max: hi.into() }
                    }
                    JointLimit::BallSocket(b) => Dof::Ball(Some(b)),
                };
                Link {
                    name: skeleton.name(j).to_owned(),
                    parent: skeleton.parent(j),
                    offset: rest.translation.as_dvec3(),
                    rest: rest.rotation.as_dquat().normalize(),
                    dof,
                }
            })
            .collect();
        Self::new(links, Frame::IDENTITY)
    }

    /// The links, parents first.
    #[must_use]
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// How many links.
    #[must_use]
    pub fn len(&self) -> usize {
        self.links.len()
    }

    /// Always false: a linkage has at least one link.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.links.is_empty()
    }

    /// The frame the roots are placed in.
    #[must_use]
    pub fn base(&self) -> Frame {
        self.base
    }

    /// The total number of joint coordinates (1 per hinge, 3 per ball).
    #[must_use]
    pub fn coordinate_count(&self) -> usize {
        self.coords
    }

    /// The index of link `i`'s first coordinate in a coordinate vector.
    #[must_use]
    pub fn coordinate_start(&self, i: usize) -> usize {
        self.coord_start[i]
    }

    /// The link named `name`.
    ///
    /// # Errors
    /// [`RigError::UnknownJoint`].
    pub fn find(&self, name: &str) -> Result<usize, RigError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| RigError::UnknownJoint { name: name.to_owned() })
    }

    /// The links from `root` down to `tip`, both included.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] for an index out of range;
    /// [`RigError::NotAChain`] when `tip` does not descend from `root`.
    pub fn chain(&self, root: usize, tip: usize) -> Result<Vec<usize>, RigError> {
        for (field, i) in [("chain root", root), ("chain tip", tip)] {
            if i >= self.len() {
                return Err(RigError::JointIndex {
                    field: field.into(),
                    index: i,
                    count: self.len(),
                });
            }
        }
        let mut out = vec![tip];
        let mut j = tip;
        while j != root {
            match self.links[j].parent {
                Some(p) => {
                    out.push(p);
                    j = p;
                }
                None => {
                    return Err(RigError::NotAChain {
                        root: self.links[root].name.clone(),
                        tip: self.links[tip].name.clone(),
                    })
                }
            }
        }
        out.reverse();
        Ok(out)
    }

    /// The rotation of link `i`'s joint relative to its parent frame.
    #[must_use]
    pub fn local_rotation(&self, pose: &LinkagePose, i: usize) -> DQuat {
        let l = &self.links[i];
        match l.dof {
            Dof::Fixed => l.rest,
            Dof::Hinge { axis, .. } => l.rest * DQuat::from_axis_angle(axis, pose.angles[i]),
            Dof::Ball(_) => l.rest * pose.rotations[i],
        }
    }

    /// Forward kinematics: the world frame of every link, parents first.
    #[must_use]
    pub fn frames(&self, pose: &LinkagePose) -> Vec<Frame> {
        let mut out = Vec::with_capacity(self.len());
        self.frames_into(pose, &mut out);
        out
    }

    /// [`Linkage::frames`] into a reused buffer.
    pub fn frames_into(&self, pose: &LinkagePose, out: &mut Vec<Frame>) {
        out.clear();
        for (i, l) in self.links.iter().enumerate() {
            let parent = l.parent.map_or(self.base, |p| out[p]);
            let position = parent.point(l.offset);
            let rotation = (parent.rotation * self.local_rotation(pose, i)).normalize();
            out.push(Frame { position, rotation });
        }
    }

    /// The pose with every coordinate inside its limit: hinge angles
    /// clamped, ball rotations projected by [`BallSocket::project`] (the
    /// nearest allowed rotation in the swing–twist chart). Returns whether
    /// anything changed.
    pub fn clamp(&self, pose: &mut LinkagePose) -> bool {
        let mut changed = false;
        for (i, l) in self.links.iter().enumerate() {
            match l.dof {
                Dof::Fixed => {}
                Dof::Hinge { min, max, .. } => {
                    let a = pose.angles[i].clamp(min, max);
                    changed |= a != pose.angles[i];
                    pose.angles[i] = a;
                }
                Dof::Ball(None) => pose.rotations[i] = pose.rotations[i].normalize(),
                Dof::Ball(Some(b)) => {
                    let q = pose.rotations[i].normalize();
                    if !b.allows(q.as_quat(), 1e-6) {
                        let p = b.project(q.as_quat()).as_dquat().normalize();
                        // Keep the hemisphere of the input.
                        pose.rotations[i] = if p.dot(q) < 0.0 { -p } else { p };
                        changed = true;
                    } else {
                        pose.rotations[i] = q;
                    }
                }
            }
        }
        changed
    }

    /// How far the pose is outside its limits: the largest hinge excess
    /// (radians) or ball chart excess over all links; 0 inside.
    #[must_use]
    pub fn limit_violation(&self, pose: &LinkagePose) -> f64 {
        let mut worst = 0.0_f64;
        for (i, l) in self.links.iter().enumerate() {
            match l.dof {
                Dof::Fixed | Dof::Ball(None) => {}
                Dof::Hinge { min, max, .. } => {
                    let a = pose.angles[i];
                    worst = worst.max(min - a).max(a - max);
                }
                Dof::Ball(Some(b)) => {
                    let q = pose.rotations[i].normalize().as_quat();
                    if !b.allows(q, 1e-6) {
                        let p = b.project(q);
                        worst = worst.max(f64::from(q.angle_between(p)));
                    }
                }
            }
        }
        worst
    }

    /// The linkage coordinates of a skeleton pose (its joint rotations
    /// relative to the rest rotations): a hinge's angle is the twist about
    /// its axis, a ball's the whole relative rotation.
    ///
    /// # Errors
    /// [`RigError::Count`] when the pose does not have one rotation per link.
    pub fn read_pose(&self, pose: &Pose) -> Result<LinkagePose, RigError> {
        if pose.rotations.len() != self.len() {
            return Err(RigError::Count {
                field: "pose rotations".into(),
                expected: self.len(),
                got: pose.rotations.len(),
            });
        }
        let mut out = LinkagePose::zero(self.len());
        for (i, l) in self.links.iter().enumerate() {
            let rel = (l.rest.conjugate() * pose.rotations[i].as_dquat()).normalize();
            match l.dof {
                Dof::Fixed => {}
                Dof::Hinge { axis, .. } => {
                    let axis32: Vec3 = axis.as_vec3();
                    let (_, twist) = swing_twist(rel.as_quat(), axis32);
                    out.angles[i] = f64::from(twist_angle(twist, axis32));
                }
                Dof::Ball(_) => out.rotations[i] = rel,
            }
        }
        Ok(out)
    }

    /// Write the linkage pose's joint rotations into a skeleton pose (its
    /// translations and scales are left as they are).
    ///
    /// # Errors
    /// [`RigError::Count`] when the pose does not have one rotation per link.
    pub fn write_pose(&self, ik: &LinkagePose, pose: &mut Pose) -> Result<(), RigError> {
        if pose.rotations.len() != self.len() {
            return Err(RigError::Count {
                field: "pose rotations".into(),
                expected: self.len(),
                got: pose.rotations.len(),
            });
        }
        for i in 0..self.len() {
            let q: Quat = self.local_rotation(ik, i).as_quat();
            pose.rotations[i] = q.normalize();
        }
        Ok(())
    }
}

/// What an end effector should reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// A point.
    Position(DVec3),
    /// A point and an orientation of the effector's frame.
    Frame(Frame),
}

impl Target {
    /// The target point.
    #[must_use]
    pub fn position(&self) -> DVec3 {
        match self {
            Self::Position(p) => *p,
            Self::Frame(f) => f.position,
        }
    }
}

/// A point fixed in a link's frame that should reach a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effector {
    /// The link it rides on.
    pub link: usize,
    /// The point in that link's frame (the fingertip beyond the last joint).
    pub point: DVec3,
    /// Where it should go.
    pub target: Target,
    /// Its weight among several effectors (positive).
    pub weight: f64,
}

impl Effector {
    /// An effector at `point` on `link` reaching for `target`, weight 1.
    #[must_use]
    pub fn new(link: usize, point: DVec3, target: Target) -> Self {
        Self { link, point, target, weight: 1.0 }
    }

    /// Where the effector is and how its frame is turned in `frames`.
    #[must_use]
    pub fn frame(&self, frames: &[Frame]) -> Frame {
        let f = frames[self.link];
        Frame { position: f.point(self.point), rotation: f.rotation }
    }

    /// The effector's position error (metres) and rotation error (radians,
    /// 0 for a position target) in `frames`.
    #[must_use]
    pub fn error(&self, frames: &[Frame]) -> (f64, f64) {
        let f = self.frame(frames);
        match self.target {
            Target::Position(p) => ((p - f.position).length(), 0.0),
            Target::Frame(t) => {
                let d = (t.rotation * f.rotation.conjugate()).normalize();
                let angle = 2.0 * d.xyz().length().atan2(d.w.abs());
                ((t.position - f.position).length(), angle)
            }
        }
    }
}

/// Refuse an empty effector set, an effector on a link that does not
/// exist, a non-finite point or target, a non-unit target rotation, or a
/// weight that is not positive.
///
/// # Errors
/// [`RigError::NoEffectors`], [`RigError::JointIndex`],
/// [`RigError::NotFinite`], [`RigError::NotUnit`], [`RigError::Parameter`].
pub fn check_effectors(linkage: &Linkage, effectors: &[Effector]) -> Result<(), RigError> {
    if effectors.is_empty() {
        return Err(RigError::NoEffectors);
    }
    for (k, e) in effectors.iter().enumerate() {
        if e.link >= linkage.len() {
            return Err(RigError::JointIndex {
                field: format!("effector {k} link"),
                index: e.link,
                count: linkage.len(),
            });
        }
        let p = e.target.position();
        for (what, v) in [("point", e.point), ("target position", p)] {
            if !v.is_finite() {
                return Err(RigError::NotFinite {
                    field: format!("effector {k} {what}"),
                    value: v.to_array().iter().map(|&x| x as f32).collect(),
                });
            }
        }
        if let Target::Frame(f) = e.target {
            unit_quat(|| format!("effector {k} target rotation"), f.rotation)?;
        }
        validate::positive("effector weight", e.weight)?;
    }
    Ok(())
}

/// How an iterative solve stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Reached when every effector is this close to its target (metres).
    pub position_tolerance: f64,
    /// …and turned this close to its target orientation (radians).
    pub rotation_tolerance: f64,
    /// Iteration cap per attempt.
    pub max_iterations: usize,
    /// Further attempts from perturbed starts when an attempt stalls
    /// (0: none). Restarts are seeded deterministically.
    pub restarts: usize,
    /// Seed of the restart perturbations.
    pub seed: u64,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-5,
            rotation_tolerance: 1e-4,
            max_iterations: 100,
            restarts: 8,
            seed: 0x01c0_ffee,
        }
    }
}

/// What a solve achieved. An unreachable target is not an error: the
/// solver returns its best pose and says `reached: false`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    /// Every effector within tolerance.
    pub reached: bool,
    /// The largest remaining position error over the effectors (metres).
    pub position_error: f64,
    /// The largest remaining rotation error (radians).
    pub rotation_error: f64,
    /// Iterations used, all attempts together.
    pub iterations: usize,
    /// Restarts used.
    pub restarts: usize,
}

impl IkReport {
    /// The report of `pose` as it stands.
    #[must_use]
    pub fn measure(
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &LinkagePose,
        options: &SolveOptions,
        iterations: usize,
        restarts: usize,
    ) -> Self {
        let mut frames = Vec::with_capacity(linkage.len());
        Self::measure_into(linkage, effectors, pose, options, &mut frames, iterations, restarts)
    }

    /// [`IkReport::measure`] with a reused forward-kinematics buffer (the
    /// solvers' inner loops).
    #[must_use]
    pub fn measure_into(
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &LinkagePose,
        options: &SolveOptions,
        frames: &mut Vec<Frame>,
        iterations: usize,
        restarts: usize,
    ) -> Self {
        linkage.frames_into(pose, frames);
        let (mut pe, mut re) = (0.0_f64, 0.0_f64);
        for e in effectors {
            let (p, r) = e.error(frames);
            pe = pe.max(p);
            re = re.max(r);
        }
        Self {
            reached: pe <= options.position_tolerance && re <= options.rotation_tolerance,
            position_error: pe,
            rotation_error: re,
            iterations,
            restarts,
        }
    }
}

/// An iterative inverse-kinematics solver: moves `pose` so the effectors
/// reach their targets, never leaving the joint limits, and reports how
/// close it came. Implementations are deterministic: the same inputs give
/// bit-identical poses.
pub trait Solver {
    /// Solve in place, starting from `pose`.
    ///
    /// # Errors
    /// The errors of [`check_effectors`], and [`RigError::Count`] for a pose
    /// that does not fit the linkage. Not reaching a target is not an error.
    fn solve(
        &self,
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &mut LinkagePose,
        options: &SolveOptions,
    ) -> Result<IkReport, RigError>;
}

/// Refuse a pose whose arrays do not have one entry per link.
///
/// # Errors
/// [`RigError::Count`].
pub fn check_pose(linkage: &Linkage, pose: &LinkagePose) -> Result<(), RigError> {
    for (field, n) in [("pose angles", pose.angles.len()), ("pose rotations", pose.rotations.len())]
    {
        if n != linkage.len() {
            return Err(RigError::Count { field: field.into(), expected: linkage.len(), got: n });
        }
    }
    Ok(())
}
