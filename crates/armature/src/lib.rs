//! # armature
//!
//! The modeling techniques of real-time 3-D graphics in one library: exact
//! curves and surfaces, the one tessellator that turns any surface into a
//! mesh, levels of detail and terrain chunks on top of it, collision queries
//! on the mesh, and mesh files.
//!
//! ## Modules
//!
//! * [`curve`] — knot vectors, B-spline basis functions (The NURBS Book A2.2,
//!   A2.3), NURBS curves in 2-D and 3-D ([`curve::NurbsCurve2`],
//!   [`curve::NurbsCurve3`]) with derivatives, knot insertion, refinement,
//!   splitting and degree elevation (A5.1, A5.4, A5.9), exact conics, Bezier
//!   curves and Catmull-Rom splines (both convertible exactly to NURBS), arc
//!   length and closest points.
//! * [`surface`] — the one [`surface::Surface`] trait (domain, point,
//!   partials, normal), NURBS surfaces and the exact primitives built as
//!   them (revolve, sphere, torus, cylinder, cone, frustum, extrude, ruled,
//!   loft), spline patch grids, lathes with mass properties and a collision
//!   proxy, banked tracks and trigonometric height maps.
//! * [`mesh`] — the one [`mesh::Mesh`] and [`mesh::tessellate`] (uniform or
//!   adaptive to a chord tolerance, seams and poles welded), triangle
//!   strips, LOD chains, terrain chunks, and [`mesh::MeshBvh`], the
//!   hierarchy over a mesh's triangles.
//! * [`collide`] — one collision vocabulary ([`collide::Ray`],
//!   [`collide::RayHit`], [`collide::Contact`], [`collide::ClosestPoint`])
//!   and the query traits [`collide::RayCast`], [`collide::SphereContact`]
//!   and [`collide::PointQuery`], answered by the mesh BVH, a lathe's
//!   frustum stack and the lathe itself.
//! * [`io`] (feature `io`, on by default) — glTF 2.0 (`.glb`, `.gltf`), OBJ
//!   and STL export of scenes of meshes, and bounds-checked import.
//! * [`desc`] (feature `serde`, on by default) — curves and surfaces as
//!   plain data (JSON, TOML) that validate into the objects above, and back.
//! * [`sim`] — particles and the XPBD solver (Macklin et al. 2016, 2019):
//!   coloured distance constraints, substeps, compliance and damping; cloth
//!   from any surface, skin on a moving surface, rope and hair, a drag
//!   handle with a capped force, and wind.
//! * [`anim`] — bones (Chapter 21): the one skeleton, poses and forward
//!   kinematics, clips sampled as glTF specifies, blending and crossfades,
//!   linear blend and dual-quaternion skinning with automatic weights,
//!   hinge and swing–twist joint limits, twist bones, BVH motion capture,
//!   and a built-in humanoid with procedural walk, run, jump and fall-over
//!   clips; skins and skeletal clips export through [`io`].
//! * [`limits`] — [`Limits`], the resource policy every constructor, loader
//!   and the tessellator check before they allocate, and [`LimitError`].
//! * [`error`] — the error families of curves, surfaces, meshes and
//!   simulations.
//! * [`math`] — the [`Vector`] and [`ControlPoint`] traits that make curves
//!   generic over 2-D and 3-D points and their homogeneous forms.
//! * [`rng`] — [`rng::SplitMix64`], the one seeded generator (height-map
//!   mountains, and the random inputs of the tests and benchmarks).
//!
//! ## Precision
//!
//! Curves, surfaces and knot vectors are `f64` (CAD-grade agreement with
//! OpenNURBS, checked by differential tests). Meshes, which go to GPUs and
//! real-time loops, are `f32` (glam's `Vec3`, tightly packed); so are the
//! collision queries on them (the lathe's also answer in `f64`, chosen by
//! the vector type of the query).
//!
//! ## Errors and limits
//!
//! Constructors validate their input once and answer a typed,
//! `#[non_exhaustive]` error whose message names the field and value:
//! [`CurveError`] for curves, [`SurfaceError`] for surfaces, [`MeshError`]
//! for tessellation and mesh files (wrapping an [`AnimationError`] for an
//! animation given to the exporter), [`SimError`] for simulations and
//! their time steps, [`RigError`] for skeletons, clips, skins, joint
//! limits and motion-capture files, and [`desc::DescError`] for
//! descriptions (the field path, wrapping the curve or surface error). Each
//! of the first three has a `Limit` variant carrying a [`LimitError`] when
//! the input asks for more than [`Limits::current`] allows (degree, control
//! points, sections, track frames, vertices, file and decoded bytes,
//! nesting, morph-animation frames, joints, clip keys); a program raises a limit for its own work with
//! [`Limits::scope`], a file never can. Evaluation on a validated object
//! never panics and never returns NaN for finite input.
//!
//! ```
//! use armature::curve::NurbsCurve3;
//! let circle = armature::curve::circle(glam::DVec3::ZERO, glam::DVec3::X, glam::DVec3::Y, 2.0)?;
//! let p = circle.point(0.3);
//! assert!((p.length() - 2.0).abs() < 1e-14);
//! # let _: &NurbsCurve3 = &circle;
//! # Ok::<(), armature::CurveError>(())
//! ```
//!
//! Runnable programs: `crates/armature/examples/` (`cargo run --release -p
//! armature --example curve`, `lathe_inertia`, `sphere_glb`, `bvh_ray`, `cloth`, `walk`).

pub mod anim;
pub mod collide;
pub mod curve;
#[cfg(feature = "serde")]
pub mod desc;
pub mod error;
#[cfg(feature = "io")]
pub mod io;
pub mod limits;
pub mod math;
pub mod mesh;
pub mod rng;
pub mod sim;
pub mod simd;
pub mod surface;
pub(crate) mod validate;

pub use error::{
    AnimationError, CurveError, MeshError, ParameterError, RigError, SimError, SurfaceError,
};
pub use limits::{LimitError, Limits};
pub use math::{ControlPoint, Vector};
