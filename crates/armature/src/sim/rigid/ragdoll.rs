//! A ragdoll from a skeleton. PLACEHOLDER: replaced by the real module.
#![allow(missing_docs, unused_variables, reason = "placeholder")]

use super::articulated::{ArticulatedBody, ArticulatedOptions, ArticulatedReport};
use super::contact::{Collider, Obstacle};
use crate::anim::{Clip, JointLimit, Pose, Skeleton, SkinWeights};
use crate::error::SimError;
use crate::mesh::Mesh;

#[derive(Debug, Clone, PartialEq)]
pub struct Limb {
    pub mass: f64,
    pub colliders: Vec<Collider>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RagdollOptions {
    pub density: f64,
    pub min_radius: f64,
    pub damping: f64,
    pub articulated: ArticulatedOptions,
}

impl RagdollOptions {
    pub const DEFAULT: Self = Self {
        density: 1000.0,
        min_radius: 0.02,
        damping: 0.05,
        articulated: ArticulatedOptions::DEFAULT,
    };
}

impl Default for RagdollOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[derive(Debug, Clone)]
pub struct Ragdoll {
    body: ArticulatedBody,
}

impl Ragdoll {
    pub fn from_skin(
        skeleton: &Skeleton,
        limits: &[JointLimit],
        mesh: &Mesh,
        weights: &SkinWeights,
        options: &RagdollOptions,
    ) -> Result<Self, SimError> {
        todo!()
    }
    pub fn from_limbs(
        skeleton: &Skeleton,
        limits: &[JointLimit],
        limbs: Vec<Limb>,
        options: &RagdollOptions,
    ) -> Result<Self, SimError> {
        todo!()
    }
    #[must_use]
    pub fn body(&self) -> &ArticulatedBody {
        &self.body
    }
    pub fn body_mut(&mut self) -> &mut ArticulatedBody {
        &mut self.body
    }
    #[must_use]
    pub fn skeleton(&self) -> &Skeleton {
        todo!()
    }
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) {
        todo!()
    }
    pub fn start_from_clip(&mut self, clip: &Clip, time: f32) -> Result<(), SimError> {
        todo!()
    }
    pub fn start_from_poses(
        &mut self,
        previous: &Pose,
        current: &Pose,
        dt: f64,
    ) -> Result<(), SimError> {
        todo!()
    }
    pub fn step(&mut self, dt: f64) -> Result<ArticulatedReport, SimError> {
        todo!()
    }
    pub fn write_pose(&self, pose: &mut Pose) -> Result<(), SimError> {
        todo!()
    }
    pub fn bake(&mut self, dt: f64, frames: usize, name: &str) -> Result<Clip, SimError> {
        todo!()
    }
}
