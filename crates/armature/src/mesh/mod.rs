//! The one mesh type, and the one tessellator that turns any [`Surface`]
//! into it.
//!
//! Meshes are `f32` (glam `Vec3`/`Vec2`, tightly packed for GPU buffers and
//! file export); the surfaces they come from are `f64`.
//!
//! On top of the tessellator, [`lod`] builds chains of levels of detail
//! (screen-error selection, hysteresis, geomorphs) and [`terrain`] chunked,
//! crack-free terrain of height fields around a moving camera.
//!
//! [`Surface`]: crate::surface::Surface

// Index arithmetic is u32 (GPU index buffers): every narrowing conversion is
// checked, or carries the reason it is in range.
#![warn(clippy::cast_possible_truncation)]

use crate::error::MeshError;
use glam::{Vec2, Vec3, Vec4};

pub mod bvh;
pub mod lod;
mod strip;
pub mod terrain;
mod tessellate;

/// Mesh checks shared by the unit tests of the tessellator and the lathe.
#[cfg(test)]
pub(crate) mod test_support {
    use super::Mesh;
    use std::collections::HashMap;

    /// Every undirected edge is used by exactly two triangles, once in each direction.
    pub(crate) fn assert_watertight(m: &Mesh) {
        let mut edges: HashMap<(u32, u32), (usize, i32)> = HashMap::new();
        for t in m.triangles() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let e = edges.entry((a.min(b), a.max(b))).or_default();
                e.0 += 1;
                e.1 += if a < b { 1 } else { -1 };
            }
        }
        for (e, (count, balance)) in &edges {
            assert_eq!(*count, 2, "edge {e:?} used {count} times");
            assert_eq!(
                *balance, 0,
                "edge {e:?} not traversed once each way (inconsistent winding)"
            );
        }
    }

    /// The signed volume enclosed by a closed mesh (positive when wound outward).
    pub(crate) fn signed_volume(m: &Mesh) -> f64 {
        m.triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }
}

pub use bvh::{BvhBuild, MeshBvh};
pub use lod::{
    geomorph, mesh_bytes, projected_error, switch_distance, Geomorph, LodChain, LodLevel,
    LodLevelReport, LodOptions, LodReport, LodSelector,
};
pub use strip::{stripify_grid, StripForm};
pub use terrain::{Chunk, ChunkKey, TerrainChunks, TerrainOptions, TerrainUpdate};
#[cfg(feature = "rayon")]
pub use tessellate::par_tessellate;
pub use tessellate::{tessellate, DeviationMeasure, Tessellation, TessellationOptions};

/// The reserved index that restarts a strip or fan (`0xFFFF_FFFF`, as
/// Vulkan, D3D and WebGL 2 use for 32-bit indices).
pub const RESTART: u32 = u32::MAX;

/// How the index buffer is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Topology {
    /// Every three indices are a triangle.
    #[default]
    TriangleList,
    /// Each index after the first two makes a triangle with the two before it;
    /// the winding alternates. Strips are separated as [`StripForm`] says.
    TriangleStrip(StripForm),
    /// Each index after the first two makes a triangle with the first of its
    /// fan and the one before it; fans are separated by [`RESTART`].
    TriangleFan,
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box around `points`, or `None` for no points.
    #[must_use]
    pub fn from_points(points: &[Vec3]) -> Option<Self> {
        let first = *points.first()?;
        let (min, max) = points.iter().fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        Some(Self { min, max })
    }
    /// Centre point.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// Edge lengths.
    #[must_use]
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }
}

/// The unit winding normal of triangle `[a, b, c]`, `(b − a) × (c − a)`
/// normalised, or zero for a degenerate triangle (one whose cross product
/// glam cannot normalise: a length of zero, one so small its reciprocal
/// overflows, or a non-finite one).
///
/// The STL writers store the zero normal for degenerate facets; [`MeshBvh`]
/// skips exactly the triangles this function maps to zero, so the normals
/// it reports are unit length.
#[inline]
pub(crate) fn face_normal([a, b, c]: [Vec3; 3]) -> Vec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// An indexed triangle mesh with per-vertex attributes.
///
/// `normals`, `uvs` and `tangents` are either empty or one per position.
/// Counter-clockwise triangles (seen from outside) are front faces, as glTF,
/// OpenGL and Vulkan-by-convention expect; the tessellator winds them so that
/// they agree with the surface normal.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals (from the surface's analytic partials).
    pub normals: Vec<Vec3>,
    /// Texture coordinates (the surface parameter scaled to `[0, 1]²`).
    pub uvs: Vec<Vec2>,
    /// Optional tangents `(t, w)` with handedness `w = ±1`.
    pub tangents: Vec<Vec4>,
    /// The index buffer.
    pub indices: Vec<u32>,
    /// How `indices` is read.
    pub topology: Topology,
}

impl Mesh {
    /// An empty triangle-list mesh.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Empty every array but keep their allocations (for re-tessellation).
    pub fn clear(&mut self) {
        self.positions.clear();
        self.normals.clear();
        self.uvs.clear();
        self.tangents.clear();
        self.indices.clear();
        self.topology = Topology::TriangleList;
    }

    /// Number of vertices.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The bounding box of the positions (`None` for an empty mesh).
    #[must_use]
    pub fn bounds(&self) -> Option<Aabb> {
        Aabb::from_points(&self.positions)
    }

    /// Every non-degenerate triangle, decoded from any topology, with the
    /// winding the topology implies. Triangles with a repeated index (strip
    /// stitching, collapsed poles) are skipped.
    #[must_use]
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        let mut out = Vec::with_capacity(self.indices.len() / 3 + 1);
        let keep = |t: [u32; 3]| t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
        match self.topology {
            Topology::TriangleList => {
                for c in self.indices.chunks_exact(3) {
                    let t = [c[0], c[1], c[2]];
                    if keep(t) {
                        out.push(t);
                    }
                }
            }
            Topology::TriangleStrip(_) => {
                for run in self.indices.split(|&i| i == RESTART) {
                    for k in 2..run.len() {
                        let t = if k % 2 == 0 {
                            [run[k - 2], run[k - 1], run[k]]
                        } else {
                            [run[k - 1], run[k - 2], run[k]]
                        };
                        if keep(t) {
                            out.push(t);
                        }
                    }
                }
            }
            Topology::TriangleFan => {
                for run in self.indices.split(|&i| i == RESTART) {
                    for k in 2..run.len() {
                        let t = [run[0], run[k - 1], run[k]];
                        if keep(t) {
                            out.push(t);
                        }
                    }
                }
            }
        }
        out
    }

    /// Number of non-degenerate triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        match self.topology {
            Topology::TriangleList => self.indices.len() / 3,
            _ => self.triangles().len(),
        }
    }

    /// The same mesh as an indexed triangle list.
    #[must_use]
    pub fn to_triangle_list(&self) -> Mesh {
        let mut m = self.clone();
        m.indices = self.triangles().into_iter().flatten().collect();
        m.topology = Topology::TriangleList;
        m
    }

    /// The same triangles as fans: each triangle its own fan, separated by
    /// [`RESTART`] (any list can be written so; grids from the tessellator
    /// can be stripified instead, see [`stripify_grid`]).
    #[must_use]
    pub fn to_triangle_fans(&self) -> Mesh {
        let mut m = self.clone();
        let tris = self.triangles();
        m.indices = Vec::with_capacity(tris.len() * 4);
        for (k, t) in tris.iter().enumerate() {
            if k > 0 {
                m.indices.push(RESTART);
            }
            m.indices.extend_from_slice(t);
        }
        m.topology = Topology::TriangleFan;
        m
    }

    /// Check the invariants: attribute counts, finite values, indices in range,
    /// list length a multiple of three.
    ///
    /// # Errors
    /// The first [`MeshError`] found.
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        for (attribute, got) in [
            ("normals", self.normals.len()),
            ("uvs", self.uvs.len()),
            ("tangents", self.tangents.len()),
        ] {
            if got != 0 && got != n {
                return Err(MeshError::AttributeCount { attribute, expected: n, got });
            }
        }
        let bad3 = |attribute, v: &[Vec3]| {
            v.iter().position(|p| !p.is_finite()).map(|index| MeshError::NotFinite {
                attribute,
                index,
                value: v[index].to_array().to_vec(),
            })
        };
        if let Some(e) =
            bad3("positions", &self.positions).or_else(|| bad3("normals", &self.normals))
        {
            return Err(e);
        }
        if let Some(index) = self.uvs.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NotFinite {
                attribute: "uvs",
                index,
                value: self.uvs[index].to_array().to_vec(),
            });
        }
        if let Some(index) = self.tangents.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NotFinite {
                attribute: "tangents",
                index,
                value: self.tangents[index].to_array().to_vec(),
            });
        }
        if self.topology == Topology::TriangleList && !self.indices.len().is_multiple_of(3) {
            return Err(MeshError::IndexCount(self.indices.len()));
        }
        let restart_ok = self.topology != Topology::TriangleList;
        for (index, &value) in self.indices.iter().enumerate() {
            if value as usize >= n && !(restart_ok && value == RESTART) {
                return Err(MeshError::IndexOutOfRange { index, value, vertices: n });
            }
        }
        Ok(())
    }

    /// Append `other`'s vertices and triangles (both converted to lists).
    ///
    /// # Errors
    /// [`MeshError::IndexOverflow`] (and `self` unchanged) if the two
    /// together have more vertices than 32-bit indices address.
    pub fn append(&mut self, other: &Mesh) -> Result<(), MeshError> {
        let total = self.positions.len() as u64 + other.positions.len() as u64;
        let base = u32::try_from(self.positions.len())
            .ok()
            .filter(|_| total <= u64::from(u32::MAX))
            .ok_or(MeshError::IndexOverflow { what: "vertices", count: total })?;
        if self.topology != Topology::TriangleList {
            *self = self.to_triangle_list();
        }
        let has = |a: usize, b: usize| a == self.positions.len() && b == other.positions.len();
        let keep_n = has(self.normals.len(), other.normals.len());
        let keep_uv = has(self.uvs.len(), other.uvs.len());
        self.positions.extend_from_slice(&other.positions);
        if keep_n {
            self.normals.extend_from_slice(&other.normals);
        } else {
            self.normals.clear();
        }
        if keep_uv {
            self.uvs.extend_from_slice(&other.uvs);
        } else {
            self.uvs.clear();
        }
        self.tangents.clear();
        self.indices.extend(other.triangles().into_iter().flatten().map(|i| i + base));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> Mesh {
        Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            indices: vec![0, 1, 2, 0, 2, 3],
            ..Mesh::default()
        }
    }

    #[test]
    fn fans_and_lists_decode_to_the_same_triangles() {
        let m = quad();
        assert_eq!(m.to_triangle_fans().triangles(), m.triangles());
        assert_eq!(m.to_triangle_fans().to_triangle_list().indices, m.indices);
        let fan = Mesh { indices: vec![0, 1, 2, 3], topology: Topology::TriangleFan, ..quad() };
        assert_eq!(fan.triangles(), vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn validation_names_the_problem() {
        let mut m = quad();
        m.indices[4] = 9;
        assert_eq!(
            m.validate(),
            Err(MeshError::IndexOutOfRange { index: 4, value: 9, vertices: 4 })
        );
        let mut m = quad();
        m.positions[2].y = f32::NAN;
        let e = m.validate().unwrap_err();
        assert!(e.to_string().starts_with("positions[2] is not finite"), "{e}");
        let mut m = quad();
        m.normals = vec![Vec3::Z; 3];
        assert!(matches!(
            m.validate(),
            Err(MeshError::AttributeCount { attribute: "normals", got: 3, .. })
        ));
        let mut m = quad();
        m.indices.push(0);
        assert_eq!(m.validate(), Err(MeshError::IndexCount(7)));
        assert!(quad().validate().is_ok());
    }

    #[test]
    fn bounds_and_append() {
        let mut m = quad();
        let b = m.bounds().unwrap();
        assert_eq!((b.min, b.max), (Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)));
        let other = quad();
        m.append(&other).unwrap();
        assert_eq!(m.vertex_count(), 8);
        assert_eq!(m.triangles()[3], [4, 6, 7]);
        assert!(Mesh::new().bounds().is_none());
    }
}
