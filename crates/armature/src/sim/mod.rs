//! Simulation: particles and the XPBD solver, cloth, skin, rope and hair,
//! a drag handle with a capped force, and wind.
//!
//! Everything here is `f32` with glam's [`Vec3`](glam::Vec3): simulations
//! go to real-time loops and GPUs. Surfaces and curves (f64) are sampled
//! once, when a simulation is built.
//!
//! ## Shape of the module
//!
//! Validate once, then run fast (as ozz-animation's jobs do):
//!
//! * [`Particles`] — positions, velocities and inverse masses as a
//!   structure of arrays; mass 0 pins.
//! * [`Constraints`] — distance constraints `(i, j, rest, compliance)` with
//!   a [`ConstraintKind`]: warp, weft, bias, bend, stretch, the tether's
//!   inequality and the attachment to a moving target point.
//! * [`Solver`] — built once from both ([`Solver::new`] validates, colours
//!   the constraints ([`colour`]) and sizes every buffer); then
//!   [`Solver::step`] runs XPBD substeps without allocating, under gravity
//!   and any [`ForceField`]s ([`DragHandle`], [`Wind`]), and reports the
//!   substeps, strain and energy ([`StepReport`]).
//! * [`collider`] — what particles collide with (plane, sphere, capsule, a
//!   lathe's frustum stack, any mesh through its BVH), swept so that fast
//!   particles do not tunnel, with friction; [`self_collision`] — particle
//!   pairs closer than a thickness, by a spatial hash. The solver resolves
//!   both after each substep's constraint projection
//!   ([`Solver::set_colliders`], [`Solver::enable_self_collision`]).
//! * Builders that own a solver: [`Cloth`] (from any
//!   [`Surface`](crate::surface::Surface) or a rectangle; writes a
//!   [`Mesh`](crate::mesh::Mesh) in place), [`Skin`] (zero-length springs to
//!   a moving surface), [`Rope`] (from any curve, by arc length) and
//!   [`Hair`] (strands grown along a surface's normals).
//!
//! The method follows Macklin, Müller and Chentanez 2016, "XPBD:
//! Position-Based Simulation of Compliant Constrained Dynamics", and
//! Macklin et al. 2019, "Small Steps in Physics Simulation" (substeps of one
//! iteration each), on Müller et al. 2007, "Position Based Dynamics"; the
//! models (lattice cloth with cross-braces, zero-length springs for skin,
//! chains for hair and rope, the capped drag force) are those of Chapter 21,
//! "Modeling Techniques", of the game-mathematics book.
//!
//! ```
//! use armature::sim::{Cloth, ClothOptions, DragHandle, GridIndex};
//! use glam::Vec3;
//! let options = ClothOptions::DEFAULT.with_grid(8, 8).with_pins([GridIndex::new(0, 7)]);
//! let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Y, &options)?;
//! let corner = cloth.index(GridIndex::new(7, 0))?;
//! let mut drag = DragHandle::new(corner, Vec3::new(2.0, 0.0, 1.0), 20.0, 0.5)?;
//! for _ in 0..60 {
//!     let report = cloth.step_with(1.0 / 60.0, &mut [&mut drag])?;
//!     assert!(report.energy.total().is_finite());
//! }
//! assert!(drag.peak_force() <= 0.5 * (1.0 + 1e-6));
//! # Ok::<(), armature::SimError>(())
//! ```

pub mod cloth;
pub mod collider;
pub mod colour;
pub mod constraint;
pub mod drag;
pub mod particles;
pub mod rigid;
pub mod rope;
pub mod self_collision;
pub mod skin;
pub mod solver;
pub mod water;
pub mod wind;

pub use cloth::{Cloth, ClothOptions, Fabric, GridIndex, Mass};
pub use constraint::{Constraint, ConstraintKind, Constraints};
pub use drag::DragHandle;
pub use particles::Particles;
pub use rope::{Hair, HairOptions, Rope, RopeOptions};
pub use skin::{Skin, SkinOptions};
pub use solver::{
    Energy, ForceField, ForceState, Solver, SolverOptions, StepReport, MAX_TIME_STEP,
    PARALLEL_MIN_COLOUR, PROJECTION_ORDER,
};
pub use wind::{Gusts, Wind, WindField, WindOptions};

#[cfg(test)]
mod tests;
