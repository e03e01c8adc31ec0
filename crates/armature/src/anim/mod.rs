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
//! * [`SkinWeights`] — any number of normalised influences per vertex.
//!
//! All of it is `f32` (glam), like the meshes it deforms.

mod clip;
mod skeleton;
mod skin;

pub use clip::{Clip, ClipCursor, Interpolation, JointTracks, RootMotion, Track, TrackValue, Wrap};
pub use skeleton::{unit_rotation, Joint, Pose, Skeleton, Transform, UNIT_TOLERANCE};
pub use skin::{Influence, SkinWeights};

#[cfg(test)]
mod tests;
