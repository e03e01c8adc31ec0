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
//! * [`Dls`] — damped least squares (Wampler 1986, Nakamura & Hanafusa
//!   1986) with Levenberg–Marquardt damping, joint limits and seeded
//!   restarts: whole trees, several effectors, position or frame targets.
//! * [`arms`] — reference arms: the KUKA LBR iiwa 14 R820-like 7-joint arm
//!   ([`arms::iiwa14`]) and planar chains of hinges ([`arms::planar`]).

pub mod arms;
mod dls;
mod linkage;

pub use dls::{Dls, DlsWorkspace};
pub use linkage::{
    check_effectors, check_pose, Dof, Effector, Frame, IkReport, Link, Linkage, LinkagePose,
    SolveOptions, Solver, Target,
};

#[cfg(test)]
mod dls_tests;
#[cfg(test)]
mod tests;
