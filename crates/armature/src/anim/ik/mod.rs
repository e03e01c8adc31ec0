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
//! * [`ik_approach`] — the chapter's `IKapproach(chain, target)` (Exercise
//!   21.2): one call moves the chain a little toward the target, in
//!   proportion to the distance left; [`approach_until`] repeats it and
//!   returns the distances; [`PlanarChain`] is a 2-D chain of bones to try
//!   it on.
//! * [`Ccd`] — cyclic coordinate descent (Wang & Chen 1991, Welman 1993),
//!   one joint at a time from the tip back, limits clamped per turn.
//! * [`Fabrik`] — forward and backward reaching IK (Aristidou & Lasenby
//!   2011) on one chain, turned back into joint rotations within the limits.

mod approach;
mod ccd;
mod fabrik;
mod linkage;

pub use approach::{
    approach_until, ik_approach, ApproachOptions, ApproachRun, ApproachStep, PlanarChain,
};
pub use ccd::Ccd;
pub use fabrik::Fabrik;
pub use linkage::{
    check_effectors, check_pose, Dof, Effector, Frame, IkReport, Link, Linkage, LinkagePose,
    SolveOptions, Solver, Target,
};

#[cfg(test)]
mod chain_tests;
#[cfg(test)]
mod tests;
