//! Inverse kinematics (Chapter 21, Modeling Techniques: "which bones should
//! I move to pick up a cup?").
//!
//! * [`Linkage`] — the model the solvers share: a tree of links in `f64`,
//!   each joint [`Dof::Hinge`] (a range, wider than `±π` if need be),
//!   [`Dof::Ball`] (optionally limited by a [`crate::anim::BallSocket`]) or
//!   [`Dof::Fixed`]; built by hand or from a [`crate::anim::Skeleton`] and
//!   its [`crate::anim::JointLimit`]s; [`LinkagePose`] holds the joint
//!   coordinates, [`Linkage::frames`] is forward kinematics.
//! * [`Effector`] and [`Target`] — a point on a link that should reach a
//!   position, or a position and an orientation, with a weight.
//! * [`Solver`] — the trait of the iterative solvers; each returns an
//!   [`IkReport`] (reached or not, remaining error, iterations). An
//!   unreachable target is a reported result, never an error.
//! * [`TwoBoneChain`] — two bones in closed form by the cosine rule, in 2-D
//!   (both branches, the nearer one or a preferred bend sign) and 3-D (pole
//!   vector or minimal motion, shortest-arc bone rotations), soft reach,
//!   [`solve_two_bone_skeleton`] on a skeleton's limb; [`motion_path_2d`] /
//!   [`motion_path_3d`] walk the effector along a line or curve step by step
//!   without the elbow flipping, and [`joint_space_route_2d`] with
//!   [`wasted_motion`] measures the wasteful alternative (Figures
//!   21.10–21.12).
//! * [`ik_approach`] — the chapter's `IKapproach(chain, target)` (Exercise
//!   21.2): one call moves the chain a little toward the target, in
//!   proportion to the distance left; [`approach_until`] repeats it and
//!   returns the distances; [`PlanarChain`] is a 2-D chain of bones to try
//!   it on.
//! * [`Ccd`] — cyclic coordinate descent (Wang & Chen 1991, Welman 1993),
//!   one joint at a time from the tip back, limits clamped per turn.
//! * [`Fabrik`] — forward and backward reaching IK (Aristidou & Lasenby
//!   2011) on one chain, turned back into joint rotations within the limits.
//! * [`Dls`] — damped least squares (Wampler 1986, Nakamura & Hanafusa
//!   1986) with Levenberg–Marquardt damping, joint limits and seeded
//!   restarts: whole trees, several effectors, position or frame targets.
//! * [`arms`] — reference arms: the KUKA LBR iiwa 14 R820-like 7-joint arm
//!   ([`arms::iiwa14`]) and planar chains of hinges ([`arms::planar`]).

mod approach;
pub mod arms;
mod ccd;
mod dls;
mod fabrik;
mod linkage;
mod path;
mod two_bone;

pub use approach::{
    approach_until, ik_approach, ApproachOptions, ApproachRun, ApproachStep, PlanarChain,
};
pub use ccd::Ccd;
pub use dls::{Dls, DlsWorkspace};
pub use fabrik::Fabrik;
pub use linkage::{
    check_effectors, check_pose, Dof, Effector, Frame, IkReport, Link, Linkage, LinkagePose,
    SolveOptions, Solver, Target,
};
pub use path::{
    joint_space_route_2d, motion_path_2d, motion_path_3d, straight_path_2d, straight_path_3d,
    wasted_motion, Limits2, MotionCost, Path2, Path3, PathOptions, PathReport, PathStep2,
    PathStep3, PathStop, MAX_PATH_STEPS,
};
pub use two_bone::{
    solve_two_bone_2d, solve_two_bone_3d, solve_two_bone_skeleton, Angles2, Bend, Reach, Solution2,
    Solution3, TwoBoneChain, TwoBoneOptions, TwoBoneReport,
};

#[cfg(test)]
mod chain_tests;
#[cfg(test)]
mod dls_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod two_bone_tests;
