//! A frame's CPU work: surface → tessellation → GPU vertex and index data.
//!
//! [`build_scene`] is what the editor runs whenever the document or the view
//! options change (and what `benches/frame.rs` measures): it tessellates the
//! surface with the one tessellator ([`armature::mesh::tessellate`], normals
//! from the surface's partials) and packs the mesh and the line lists
//! (wireframe, iso-curves, normals, control net) for upload. It needs no GPU.

use super::doc::SurfaceDoc;
use armature::curve::KnotVector;
use armature::mesh::{tessellate, Mesh, TessellationOptions};
use armature::surface::NurbsSurface;
use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Vec3};

/// A mesh vertex as the shader reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MeshVertex {
    /// Position (model units).
    pub position: [f32; 3],
    /// Unit normal from the surface's partials.
    pub normal: [f32; 3],
}

/// A line-list vertex: position and an sRGB colour with alpha.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    /// Position (model units).
    pub position: [f32; 3],
    /// Colour, gamma-encoded RGBA.
    pub color: [u8; 4],
}

/// What the view draws and how finely.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewOptions {
    /// Tessellation cells per knot span in each direction (LOD).
    pub segments_per_span: usize,
    /// Draw vertex normals.
    pub normals: bool,
    /// Draw iso-curves at the knots.
    pub iso_curves: bool,
    /// Draw the triangle edges.
    pub wireframe: bool,
    /// Draw the control net's polygon lines.
    pub control_net: bool,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            segments_per_span: 6,
            normals: false,
            iso_curves: false,
            wireframe: false,
            control_net: true,
        }
    }
}

/// Largest LOD setting the slider offers.
pub const MAX_SEGMENTS_PER_SPAN: usize = 32;
/// Most cells per direction (keeps a frame interactive).
pub const MAX_SEGMENTS: usize = 1024;

/// One frame's data for the GPU.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneData {
    /// Bumped on every rebuild: the renderer uploads when it changes.
    pub generation: u64,
    /// Mesh vertices.
    pub vertices: Vec<MeshVertex>,
    /// Triangle-list indices into `vertices`.
    pub indices: Vec<u32>,
    /// Depth-tested line list (wireframe, iso-curves, normals).
    pub lines: Vec<LineVertex>,
    /// Line list drawn over the surface (the control net).
    pub overlay: Vec<LineVertex>,
}

impl SceneData {
    /// Triangles in the mesh.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

fn spans(k: &KnotVector) -> usize {
    let (a, b) = k.domain();
    k.distinct().filter(|(t, _)| *t >= a && *t <= b).count().saturating_sub(1).max(1)
}

/// The tessellation options of a LOD setting: a uniform grid of
/// `segments_per_span` cells per knot span (at least `8 × segments_per_span`
/// per direction, so that few-span surfaces like the sphere are smooth).
#[must_use]
pub fn tessellation_options(
    surface: &NurbsSurface,
    segments_per_span: usize,
) -> TessellationOptions {
    let s = segments_per_span.clamp(1, MAX_SEGMENTS_PER_SPAN);
    let per = |k: &KnotVector| (spans(k) * s).max(8 * s).min(MAX_SEGMENTS);
    TessellationOptions::uniform(per(surface.knots_u()), per(surface.knots_v()))
}

const WIRE: [u8; 4] = [20, 24, 30, 255];
const ISO_U: [u8; 4] = [200, 60, 40, 255];
const ISO_V: [u8; 4] = [40, 90, 200, 255];
const NORMAL: [u8; 4] = [30, 150, 60, 255];
const NET: [u8; 4] = [235, 170, 40, 150];

fn line(out: &mut Vec<LineVertex>, a: Vec3, b: Vec3, color: [u8; 4]) {
    out.push(LineVertex { position: a.to_array(), color });
    out.push(LineVertex { position: b.to_array(), color });
}

/// The centre and radius of a sphere around the control net.
#[must_use]
pub fn net_bounds(doc: &SurfaceDoc) -> (DVec3, f64) {
    let mut pts = doc.points().iter().flatten();
    let Some(&first) = pts.next() else { return (DVec3::ZERO, 1.0) };
    let (lo, hi) = pts.fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    ((lo + hi) * 0.5, ((hi - lo).length() * 0.5).max(1e-6))
}

/// The editor's rebuild after an edit: the document's surface through the
/// validating constructor, then [`build_scene`]. A drag frame is
/// [`SurfaceDoc::move_point`] followed by this (what `benches/frame.rs` times).
///
/// # Errors
/// The library's message.
pub fn rebuild_scene(
    doc: &SurfaceDoc,
    options: &ViewOptions,
    mesh: &mut Mesh,
    generation: u64,
) -> Result<SceneData, String> {
    let surface = doc.surface()?;
    build_scene(&surface, doc, options, mesh, generation)
}

/// Tessellates `surface` into `mesh` (reused) and packs the frame.
///
/// # Errors
/// The tessellator's message (options out of range, a non-finite surface).
pub fn build_scene(
    surface: &NurbsSurface,
    doc: &SurfaceDoc,
    options: &ViewOptions,
    mesh: &mut Mesh,
    generation: u64,
) -> Result<SceneData, String> {
    tessellate(surface, &tessellation_options(surface, options.segments_per_span), mesh)
        .map_err(|e| e.to_string())?;
    let vertices = mesh
        .positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| MeshVertex { position: p.to_array(), normal: n.to_array() })
        .collect();
    let indices = mesh.indices.clone();
    let mut lines = Vec::new();
    let (_, radius) = net_bounds(doc);
    if options.wireframe {
        lines.reserve(indices.len() * 2);
        for t in indices.chunks_exact(3) {
            let p = |k: usize| mesh.positions[t[k] as usize];
            line(&mut lines, p(0), p(1), WIRE);
            line(&mut lines, p(1), p(2), WIRE);
            line(&mut lines, p(2), p(0), WIRE);
        }
    }
    if options.iso_curves {
        const STEPS: usize = 96;
        for (k, color) in [(surface.knots_u(), ISO_U), (surface.knots_v(), ISO_V)] {
            let (a, b) = k.domain();
            for (t, _) in k.distinct().filter(|(t, _)| *t >= a && *t <= b) {
                let curve = if color == ISO_U { surface.iso_u(t) } else { surface.iso_v(t) };
                let (c0, c1) = curve.domain();
                let mut prev = curve.point(c0).as_vec3();
                for s in 1..=STEPS {
                    let next = curve.point(c0 + (c1 - c0) * s as f64 / STEPS as f64).as_vec3();
                    line(&mut lines, prev, next, color);
                    prev = next;
                }
            }
        }
    }
    if options.normals {
        let len = (radius * 0.06) as f32;
        let step = (mesh.positions.len() / 4000).max(1);
        for (p, n) in mesh.positions.iter().zip(&mesh.normals).step_by(step) {
            line(&mut lines, *p, *p + *n * len, NORMAL);
        }
    }
    let mut overlay = Vec::new();
    if options.control_net {
        let pts = doc.points();
        let (rows, cols) = doc.grid_size();
        for i in 0..rows {
            for j in 0..cols {
                let p = pts[i][j].as_vec3();
                if j + 1 < cols {
                    line(&mut overlay, p, pts[i][j + 1].as_vec3(), NET);
                }
                if i + 1 < rows {
                    line(&mut overlay, p, pts[i + 1][j].as_vec3(), NET);
                }
            }
        }
    }
    Ok(SceneData { generation, vertices, indices, lines, overlay })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::presets::Preset;

    #[test]
    fn the_lod_setting_scales_the_grid_and_the_lines_follow_the_toggles() {
        let doc = Preset::SplineGrid.doc().unwrap();
        let s = doc.surface().unwrap();
        let mut mesh = Mesh::new();
        let o = ViewOptions { control_net: false, ..ViewOptions::default() };
        let a = build_scene(&s, &doc, &o, &mut mesh, 1).unwrap();
        // 17 spans × 6 cells per direction, two triangles per cell.
        assert_eq!(a.triangle_count(), 2 * 102 * 102);
        assert_eq!(a.vertices.len(), 103 * 103);
        assert!(a.lines.is_empty() && a.overlay.is_empty());
        let o2 = ViewOptions { segments_per_span: 2, wireframe: true, control_net: true, ..o };
        let b = build_scene(&s, &doc, &o2, &mut mesh, 2).unwrap();
        assert_eq!(b.triangle_count(), 2 * 34 * 34);
        assert_eq!(b.lines.len(), b.indices.len() * 2);
        // 20 × 19 edges each way.
        assert_eq!(b.overlay.len(), 2 * 2 * 20 * 19);
        for v in &a.vertices {
            let n = Vec3::from_array(v.normal);
            assert!((n.length() - 1.0).abs() < 1e-4);
        }
    }
}
