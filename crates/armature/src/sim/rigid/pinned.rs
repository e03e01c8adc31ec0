//! Chapter 21's 2-D pinned rods. PLACEHOLDER: replaced by the real module.
#![allow(missing_docs, unused_variables, reason = "placeholder")]

use crate::error::SimError;
use glam::DVec2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body2 {
    pub mass: f64,
    pub inertia: f64,
    pub extent: f64,
    pub position: DVec2,
    pub angle: f64,
    pub velocity: DVec2,
    pub angular_velocity: f64,
}

impl Body2 {
    pub fn rod(mass: f64, length: f64, center: DVec2, angle: f64) -> Result<Self, SimError> {
        todo!()
    }
    #[must_use]
    pub fn point(&self, local: DVec2) -> DVec2 {
        todo!()
    }
    #[must_use]
    pub fn point_velocity(&self, local: DVec2) -> DVec2 {
        todo!()
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin2 {
    pub a: usize,
    pub local_a: DVec2,
    pub b: Option<usize>,
    pub local_b: DVec2,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    None,
    Rattle { tolerance: f64, max_iterations: usize },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinnedOptions {
    pub gravity: DVec2,
    pub projection: Projection,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinnedReport {
    pub separation: f64,
    pub velocity_mismatch: f64,
    pub iterations: usize,
    pub energy: f64,
}

#[derive(Debug, Clone)]
pub struct PinnedRods {
    bodies: Vec<Body2>,
}

impl PinnedRods {
    pub fn new(
        bodies: Vec<Body2>,
        pins: Vec<Pin2>,
        options: PinnedOptions,
    ) -> Result<Self, SimError> {
        todo!()
    }
    #[must_use]
    pub fn bodies(&self) -> &[Body2] {
        &self.bodies
    }
    #[must_use]
    pub fn pins(&self) -> &[Pin2] {
        todo!()
    }
    pub fn step(&mut self, dt: f64) -> Result<PinnedReport, SimError> {
        todo!()
    }
    pub fn solve_velocities(&mut self) {
        todo!()
    }
    #[must_use]
    pub fn pin_separation(&self) -> f64 {
        todo!()
    }
    #[must_use]
    pub fn pin_velocity_mismatch(&self) -> f64 {
        todo!()
    }
    #[must_use]
    pub fn center_of_mass(&self) -> DVec2 {
        todo!()
    }
    #[must_use]
    pub fn linear_momentum(&self) -> DVec2 {
        todo!()
    }
    #[must_use]
    pub fn angular_momentum(&self, about: DVec2) -> f64 {
        todo!()
    }
    #[must_use]
    pub fn energy(&self) -> f64 {
        todo!()
    }
}
