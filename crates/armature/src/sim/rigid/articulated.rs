//! Reduced coordinates: Featherstone's articulated-body algorithm. PLACEHOLDER: replaced by the real module.
#![allow(missing_docs, unused_variables, reason = "placeholder")]

use super::body::MassProperties;
use super::contact::{Collider, ContactPoint, Obstacle};
use crate::anim::ik::{Frame, Link, Linkage, LinkagePose};
use crate::error::SimError;
use glam::DVec3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RootJoint {
    Fixed(Frame),
    Free,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RigidLink {
    pub link: Link,
    pub mass: MassProperties,
    pub damping: f64,
    pub colliders: Vec<Collider>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    SymplecticEuler,
    Midpoint,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArticulatedOptions {
    pub gravity: DVec3,
    pub integrator: Integrator,
    pub limits: bool,
    pub self_collision: bool,
    pub restitution: f64,
    pub friction: f64,
    pub iterations: usize,
    pub max_substep: f64,
    pub max_substeps: usize,
}

impl ArticulatedOptions {
    pub const DEFAULT: Self = Self {
        gravity: super::GRAVITY,
        integrator: Integrator::SymplecticEuler,
        limits: true,
        self_collision: false,
        restitution: 0.0,
        friction: 0.8,
        iterations: 20,
        max_substep: 1.0 / 240.0,
        max_substeps: 64,
    };
}

impl Default for ArticulatedOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ArticulatedState {
    pub base: Frame,
    pub base_velocity: DVec3,
    pub base_angular_velocity: DVec3,
    pub pose: LinkagePose,
    pub rates: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArticulatedReport {
    pub substeps: usize,
    pub contacts: usize,
    pub limit_violation: f64,
    pub penetration: f64,
    pub kinetic: f64,
    pub potential: f64,
}

#[derive(Debug, Clone)]
pub struct ArticulatedBody {
    linkage: Linkage,
}

impl ArticulatedBody {
    pub fn new(
        links: Vec<RigidLink>,
        root: RootJoint,
        options: ArticulatedOptions,
    ) -> Result<Self, SimError> {
        todo!()
    }
    pub fn planar_chain(
        lengths: &[f64],
        masses: &[f64],
        root: RootJoint,
        options: ArticulatedOptions,
    ) -> Result<Self, SimError> {
        todo!()
    }
    #[must_use]
    pub fn linkage(&self) -> &Linkage {
        &self.linkage
    }
    #[must_use]
    pub fn links(&self) -> &[RigidLink] {
        todo!()
    }
    #[must_use]
    pub fn options(&self) -> &ArticulatedOptions {
        todo!()
    }
    #[must_use]
    pub fn state(&self) -> &ArticulatedState {
        todo!()
    }
    pub fn set_state(&mut self, state: ArticulatedState) -> Result<(), SimError> {
        todo!()
    }
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) {
        todo!()
    }
    pub fn step(&mut self, dt: f64) -> Result<ArticulatedReport, SimError> {
        todo!()
    }
    #[must_use]
    pub fn frames(&self) -> Vec<Frame> {
        todo!()
    }
    pub fn frames_into(&self, out: &mut Vec<Frame>) {
        todo!()
    }
    #[must_use]
    pub fn accelerations(&self) -> Vec<f64> {
        todo!()
    }
    #[must_use]
    pub fn kinetic_energy(&self) -> f64 {
        todo!()
    }
    #[must_use]
    pub fn potential_energy(&self) -> f64 {
        todo!()
    }
    #[must_use]
    pub fn center_of_mass(&self) -> DVec3 {
        todo!()
    }
    #[must_use]
    pub fn linear_momentum(&self) -> DVec3 {
        todo!()
    }
    #[must_use]
    pub fn angular_momentum(&self, about: DVec3) -> DVec3 {
        todo!()
    }
    #[must_use]
    pub fn link_velocity(&self, link: usize) -> (DVec3, DVec3) {
        todo!()
    }
    #[must_use]
    pub fn limit_violation(&self) -> f64 {
        todo!()
    }
    #[must_use]
    pub fn joint_drift(&self) -> f64 {
        todo!()
    }
    #[must_use]
    pub fn contacts(&self) -> &[ContactPoint] {
        todo!()
    }
}
