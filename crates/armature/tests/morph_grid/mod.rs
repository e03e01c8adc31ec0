//! A rippling grid baked as a morph animation: vertices move by a known
//! function of time, so that every frame written can be checked against
//! the closed form. Shared by the morph-animation tests.

#![allow(dead_code, reason = "each test file that includes this module uses a part of it")]
use armature::io::MorphAnimation;
use armature::mesh::Mesh;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// Vertices along x and y.
pub(crate) const NX: usize = 9;
/// Vertices along y.
pub(crate) const NY: usize = 7;
/// Keyframes per second.
pub(crate) const FPS: f32 = 24.0;

/// The height of the grid at (x, y) at time t: a wave travelling along x,
/// shaped along y.
pub(crate) fn height(x: f32, y: f32, t: f32) -> f32 {
    0.25 * (2.0 * PI * (0.5 * x - t)).sin() * (0.8 * y).cos()
}

/// The unit normal of the height field at (x, y, t), from its gradient.
pub(crate) fn normal(x: f32, y: f32, t: f32) -> Vec3 {
    let dx = 0.25 * PI * (2.0 * PI * (0.5 * x - t)).cos() * (0.8 * y).cos();
    let dy = -0.2 * (2.0 * PI * (0.5 * x - t)).sin() * (0.8 * y).sin();
    Vec3::new(-dx, -dy, 1.0).normalize()
}

/// The grid at time `t`: positions, normals, texture coordinates, two
/// triangles per cell.
pub(crate) fn grid(t: f32) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..NY {
        for i in 0..NX {
            let (x, y) = (i as f32 * 0.5, j as f32 * 0.5);
            m.positions.push(Vec3::new(x, y, height(x, y, t)));
            m.normals.push(normal(x, y, t));
            m.uvs.push(Vec2::new(i as f32 / (NX - 1) as f32, j as f32 / (NY - 1) as f32));
        }
    }
    for j in 0..NY - 1 {
        for i in 0..NX - 1 {
            let a = (j * NX + i) as u32;
            let (b, c, d) = (a + 1, a + NX as u32, a + NX as u32 + 1);
            m.indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    m
}

/// The grid at its first keyframe and `frames` keyframes of it, at
/// `start + k / FPS` seconds, with normals (or without).
pub(crate) fn animated(
    name: &str,
    frames: usize,
    start: f32,
    normals: bool,
) -> (Mesh, MorphAnimation) {
    let mut anim = MorphAnimation::new(name);
    for k in 0..frames {
        let mut m = grid(start + k as f32 / FPS);
        if !normals {
            m.normals.clear();
        }
        anim.push_frame(start + k as f32 / FPS, &m);
    }
    let mut base = grid(start);
    if !normals {
        base.normals.clear();
    }
    (base, anim)
}

/// The largest |a − b| over two frames, divided by the largest coordinate
/// magnitude of `b` (at least 1): the relative error of a frame.
pub(crate) fn relative_error(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len(), "frame lengths differ");
    let scale = b.iter().fold(1.0f32, |s, p| s.max(p.abs().max_element()));
    a.iter().zip(b).map(|(p, q)| (*p - *q).abs().max_element()).fold(0.0, f32::max) / scale
}
