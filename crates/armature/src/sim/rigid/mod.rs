//! Rigid bodies and ragdolls, in `f64`.
//!
//! Chapter 21, "Modeling Techniques", of the game-mathematics book models a
//! ragdoll as rods under gravity joined by pins, with no muscles. Its 2-D
//! example solves for the velocities that make both bones' pin velocities
//! equal while linear and angular momentum are kept, and warns that the
//! bones then drift apart; the better formulation it names — a root bone
//! with the others slaved to it by their rotation about the pivot with the
//! parent — it leaves unexplored. Both are here:
//!
//! * [`body`] — [`MassProperties`] (mass, centre of mass, inertia tensor:
//!   closed forms for spheres, capsules and boxes, from a lathe's mass
//!   properties, or given and checked) and [`RigidBody`], one free body
//!   with its gyroscopic term.
//! * [`pinned`] — the chapter's 2-D pinned rods in maximal coordinates:
//!   [`PinnedRods`] with the velocity solve for any number of bodies and
//!   pins, and the drift it shows, removed by a SHAKE/RATTLE projection.
//! * [`articulated`] — reduced coordinates: an [`ArticulatedBody`] on the
//!   inverse-kinematics [`Linkage`](crate::anim::ik::Linkage) (a free or
//!   fixed root, hinge, ball and fixed joints) stepped by Featherstone's
//!   articulated-body algorithm, with joint limits as unilateral
//!   constraints, joint damping, and contacts with friction and
//!   restitution. The joints cannot drift apart: they are not variables.
//! * [`contact`] — the limb shapes ([`Shape`]: sphere, capsule, box, a
//!   lathe's frustum stack, a mesh) and what they hit ([`Obstacle`]: a
//!   plane, a box, any mesh through its BVH), giving [`ContactPoint`]s.
//! * [`ragdoll`] — a [`Ragdoll`] from a [`Skeleton`](crate::anim::Skeleton)
//!   and its skinned body, switched on from an animated pose without a pop,
//!   writing the skeleton's [`Pose`](crate::anim::Pose) each frame.

pub mod articulated;
pub mod body;
pub mod contact;
pub mod pinned;
pub mod ragdoll;

pub use articulated::{
    ArticulatedBody, ArticulatedOptions, ArticulatedReport, ArticulatedState, Integrator,
    RigidLink, RootJoint,
};
pub use body::{MassProperties, RigidBody};
pub use contact::{Collider, ContactPoint, Obstacle, Shape};
pub use pinned::{Body2, Pin2, PinnedOptions, PinnedReport, PinnedRods, Projection};
pub use ragdoll::{Limb, Ragdoll, RagdollOptions};

#[cfg(test)]
mod tests;

use crate::error::SimError;
use glam::DVec3;

/// Gravity the rigid-body models use unless told otherwise, m/s² (`−y` up
/// is `+y`).
pub const GRAVITY: DVec3 = DVec3::new(0.0, -9.81, 0.0);

/// The largest time step a rigid-body model takes in one call, in seconds;
/// models sub-step within it where their own stability asks for less.
pub const MAX_RIGID_STEP: f64 = 0.1;

/// Checks a rigid-body time step: finite, positive and at most
/// [`MAX_RIGID_STEP`].
///
/// # Errors
/// [`SimError::TimeStep`] naming the step.
pub fn check_step(dt: f64) -> Result<f64, SimError> {
    if dt.is_finite() && dt > 0.0 && dt <= MAX_RIGID_STEP {
        Ok(dt)
    } else {
        #[allow(clippy::cast_possible_truncation, reason = "the error reports the step in f32")]
        Err(SimError::TimeStep { dt: dt as f32, max: MAX_RIGID_STEP as f32 })
    }
}
