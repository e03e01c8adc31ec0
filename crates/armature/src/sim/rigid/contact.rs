//! Limb shapes and obstacles. PLACEHOLDER: replaced by the real module.
#![allow(missing_docs, unused_variables, reason = "placeholder")]

use crate::anim::ik::Frame;
use crate::mesh::MeshBvh;
use crate::surface::FrustumStack;
use glam::DVec3;
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Sphere { radius: f64 },
    Capsule { radius: f64, half_length: f64 },
    Cuboid { half_extents: DVec3 },
    Lathe(Arc<FrustumStack>),
    Mesh(Arc<MeshBvh>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Collider {
    pub shape: Shape,
    pub frame: Frame,
}

impl Collider {
    pub fn new(shape: Shape, frame: Frame) -> Result<Self, crate::error::SimError> {
        todo!()
    }
    #[must_use]
    pub fn bounding_radius(&self) -> f64 {
        todo!()
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    Plane { normal: DVec3, offset: f64 },
    Cuboid { frame: Frame, half_extents: DVec3 },
    Mesh(Arc<MeshBvh>),
}

impl Obstacle {
    pub fn plane(normal: DVec3, offset: f64) -> Result<Self, crate::error::SimError> {
        todo!()
    }
    pub fn cuboid(frame: Frame, half_extents: DVec3) -> Result<Self, crate::error::SimError> {
        todo!()
    }
    pub fn stairs(
        origin: DVec3,
        direction: DVec3,
        steps: usize,
        rise: f64,
        run: f64,
        width: f64,
    ) -> Result<Vec<Self>, crate::error::SimError> {
        todo!()
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    pub link: usize,
    pub other: Option<usize>,
    pub point: DVec3,
    pub normal: DVec3,
    pub depth: f64,
}

pub fn collide(
    link: usize,
    collider: &Collider,
    link_frame: &Frame,
    obstacle: &Obstacle,
    margin: f64,
    out: &mut Vec<ContactPoint>,
) {
    todo!()
}

pub fn collide_pair(
    a: usize,
    collider_a: &Collider,
    frame_a: &Frame,
    b: usize,
    collider_b: &Collider,
    frame_b: &Frame,
    margin: f64,
    out: &mut Vec<ContactPoint>,
) {
    todo!()
}
