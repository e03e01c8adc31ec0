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

mod linkage;

pub use linkage::{
    check_effectors, check_pose, Dof, Effector, Frame, IkReport, Link, Linkage, LinkagePose,
    SolveOptions, Solver, Target,
};

#[cfg(test)]
mod tests;
