//! The surface editor's drag frame, CPU side: move a control point of the
//! 20 × 20 spline-grid preset through the document (validated by
//! `NurbsSurface::new`), rebuild the surface, tessellate it at the default
//! LOD and pack the GPU vertex, index and line data — exactly what
//! `SurfaceEditor` does for each frame of a drag
//! (`SurfaceDoc::move_point` + `scene::rebuild_scene`).
//!
//! `cargo bench -p armature-studio --bench frame -- --sample-size 20`; the
//! budget is 16 ms per frame.

use armature::mesh::Mesh;
use armature_studio::surface::scene::{rebuild_scene, ViewOptions};
use armature_studio::surface::Preset;
use criterion::Criterion;
use glam::DVec3;
use std::hint::black_box;

fn drag_frame(c: &mut Criterion) {
    let mut doc = Preset::SplineGrid.doc().expect("the preset builds");
    let options = ViewOptions::default();
    let mut mesh = Mesh::new();
    let start = doc.point(10, 9).expect("the 20 × 20 net has (10, 9)");
    let mut k = 0u64;
    let mut g = c.benchmark_group("surface_editor");
    g.bench_function("drag_frame_20x20_default_lod", |b| {
        b.iter(|| {
            k += 1;
            let offset = DVec3::new(0.0, 0.01 * (k % 50) as f64, 0.002 * (k % 7) as f64);
            doc.move_point(10, 9, start + offset).expect("a finite move is accepted");
            let scene = rebuild_scene(&doc, &options, &mut mesh, k).expect("it tessellates");
            black_box(scene.triangle_count())
        });
    });
    g.finish();
}

// What `criterion_group!`/`criterion_main!` expand to, without their
// undocumented `pub fn`.
fn main() {
    let mut c = Criterion::default().configure_from_args();
    drag_frame(&mut c);
    c.final_summary();
}
