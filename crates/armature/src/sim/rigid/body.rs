//! Mass properties and one free rigid body. PLACEHOLDER: replaced by the real module.
#![allow(missing_docs, unused_variables, reason = "placeholder")]

use crate::error::SimError;
use crate::surface::lathe::LatheMassProperties;
use glam::{DMat3, DQuat, DVec3};

/// Mass, centre of mass and inertia tensor (about the centre, in the body's frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    pub center: DVec3,
    pub inertia: DMat3,
}

impl MassProperties {
    pub fn new(mass: f64, center: DVec3, inertia: DMat3) -> Result<Self, SimError> {
        todo!()
    }
    pub fn sphere(radius: f64, density: f64) -> Result<Self, SimError> {
        todo!()
    }
    pub fn capsule(radius: f64, half_length: f64, density: f64) -> Result<Self, SimError> {
        todo!()
    }
    pub fn cuboid(half_extents: DVec3, density: f64) -> Result<Self, SimError> {
        todo!()
    }
    pub fn from_lathe(lathe: &LatheMassProperties, axis: DVec3) -> Result<Self, SimError> {
        todo!()
    }
    #[must_use]
    pub fn with_mass(&self, mass: f64) -> Self {
        todo!()
    }
    #[must_use]
    pub fn transformed(&self, rotation: DQuat, translation: DVec3) -> Self {
        todo!()
    }
    pub fn combine(parts: &[Self]) -> Result<Self, SimError> {
        todo!()
    }
    #[must_use]
    pub fn inertia_about(&self, point: DVec3) -> DMat3 {
        todo!()
    }
    #[must_use]
    pub fn principal(&self) -> (DVec3, DQuat) {
        todo!()
    }
}

/// One free rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    pub mass: MassProperties,
    pub position: DVec3,
    pub rotation: DQuat,
    pub velocity: DVec3,
    pub angular_velocity: DVec3,
}

impl RigidBody {
    pub fn new(mass: MassProperties, position: DVec3, rotation: DQuat) -> Result<Self, SimError> {
        todo!()
    }
    pub fn step(&mut self, dt: f64, gravity: DVec3) -> Result<(), SimError> {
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
    pub fn kinetic_energy(&self) -> f64 {
        todo!()
    }
}
