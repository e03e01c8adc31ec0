//! Bones: skeletons, poses, clips, blending, skinning and joint constraints
//! (Chapter 21, Modeling Techniques: a character is a hierarchy of bones,
//! each rotated relative to its parent; its motion comes from pre-set clips
//! or from animating each bone directly; its joints are constrained).
//!
//! * [`Skeleton`] — joints with names and parents, stored parents first,
//!   a rest pose; forward kinematics of a [`Pose`] (local transforms,
//!   structure of arrays) to model-space matrices, one pose or a batch.
//! * [`Clip`] — per-joint [`Track`]s sampled as glTF 2.0 specifies (`STEP`,
//!   `LINEAR` with short-path slerp, `CUBICSPLINE` Hermite with tangents
//!   scaled by the key interval), looped or clamped, with a forward cursor;
//!   root-motion extraction.
//! * [`SkinWeights`] — any number of normalised influences per vertex;
//!   [`auto_weights`] computes them from bone segments (distance-based,
//!   `1 / dᵏ`, with Jacobi smoothing across the welded surface).
//! * Skinning: [`skinning_palette`] (`model · inverse bind`), linear blend
//!   skinning [`skin_lbs`] (normals by the blended matrix's cofactor, i.e.
//!   inverse transpose) and dual-quaternion skinning [`skin_dqs`] (Kavan,
//!   Collins, Žára and O'Sullivan 2008, with their two-phase handling of
//!   scale), any number of influences.
//! * [`blend_weighted`], [`apply_layers`] — weighted blends, override and
//!   additive layers with per-joint masks; [`Animator`] plays clips and
//!   crossfades between them; [`blend_cycles`] blends cyclic clips in phase.
//! * [`Hinge`], [`BallSocket`] (asymmetric elliptical swing cone and a
//!   twist range, by swing–twist decomposition), [`TwistChain`] (a twist
//!   spread over n bones), [`JointLimit`]: each projects a rotation to the
//!   nearest allowed one; the ragdoll and the IK solvers use them.
//! * [`parse_bvh`] / [`write_bvh`] — Biovision Hierarchy motion capture to
//!   and from a skeleton and a clip.
//! * [`ik`] — inverse kinematics: the two-bone cosine rule, motion paths,
//!   Chapter 21's `IKapproach`, and CCD, FABRIK and damped-least-squares
//!   solvers for chains and trees with joint limits (in `f64`).
//! * [`humanoid`] — a built-in 26-joint skeleton with its joint limits, a
//!   body of lathes, and procedural walk, run, jump and fall-over clips.
//!
//! All of it but [`ik`] is `f32` (glam), like the meshes it deforms.

mod blend;
mod bvh;
mod clip;
mod constraint;
mod dqs;
pub mod humanoid;
pub mod ik;
mod skeleton;
mod skin;

pub use blend::{
    apply_layers, blend_cycles, blend_weighted, crossfade_weight, subtree_mask, Animator, Layer,
    LayerMode, MIN_WEIGHT,
};
pub use bvh::{euler_zxy_degrees, parse_bvh, write_bvh, Bvh, BvhChannel};
pub use clip::{Clip, ClipCursor, Interpolation, JointTracks, RootMotion, Track, TrackValue, Wrap};
pub use constraint::{swing_twist, twist_angle, BallSocket, Hinge, JointLimit, TwistChain};
pub use dqs::{skin_dqs, DualQuat};
pub use skeleton::{unit_rotation, Joint, Pose, Skeleton, Transform, UNIT_TOLERANCE};
pub use skin::{
    auto_weights, skin_lbs, skinning_palette, AutoWeightOptions, Influence, SkinWeights,
};

#[cfg(test)]
mod bvh_tests;
#[cfg(test)]
mod motion_tests;
#[cfg(test)]
mod skin_tests;
#[cfg(test)]
mod tests;
