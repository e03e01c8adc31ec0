//! The height-field wave grid (`armature::sim::water::WaveGrid`), ours
//! only: no peer crate has the model.
//!
//! * `water-grid/substep 512x512`: one wave substep
//!   ([`WaveGrid::advance`] at [`WaveGrid::max_stable_step`]) of a
//!   512 × 512 grid (128 × 128 quick), single-threaded, reflecting edges,
//!   after a disturbance so the state is not zero; nanoseconds per column.
//!   Hand count per column: the kick `v ← f·v + k·(w + e + n + s − 4c)` is
//!   4 adds, 1 subtract and 3 multiplies; the drift `u ← u + Δt·v` 1 add and
//!   1 multiply: **10 flops**. Memory: the kick streams `u` (4 bytes, its
//!   neighbours rows come from cache) and reads and writes `v` (8 bytes);
//!   the drift reads `u` and `v` and writes `u` (12 bytes): **24 bytes** per
//!   column in two passes (12 each; a fused pass could reach 16). The two
//!   1 MiB arrays of a 512² grid stay in L2/L3, so the bound is the compute
//!   one the table prints (10 flops at 16 single-precision lanes × 2 FMA
//!   ports) or about 24 bytes / (~50 GB/s of L3) ≈ 0.5 ns per column:
//!   130 µs for 512², against a goal of 0.5 ms.
//! * `water-grid/mesh 256x256`: a 256 × 256 [`WaterMesh`] written from the
//!   512² grid (bilinear heights and central-difference normals through
//!   the grid's own `sample_grid`); nanoseconds per vertex.

use crate::harness::{BenchError, Case, Config};
use armature::sim::water::{Boundary, WaterMesh, WaveGrid, WaveGridOptions};
use std::hint::black_box;

/// Hand-counted flops per column of one substep (module docs).
pub const FLOPS_PER_COLUMN: f64 = 10.0;

fn setup(e: impl std::fmt::Display) -> BenchError {
    BenchError::Setup(format!("water-grid: {e}"))
}

/// The substep and mesh cases.
///
/// # Errors
/// [`BenchError::Setup`] when the grid cannot be built, or when its volume
/// drifts by more than 1e-5 over the check run (reflecting, no damping).
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let n = if cfg.quick { 128 } else { 512 };
    let mut grid = WaveGrid::new(&WaveGridOptions {
        cells: [n, n],
        spacing: 0.05,
        origin: [-0.025 * (n - 1) as f32, -0.025 * (n - 1) as f32],
        damping: 0.0,
        boundary: Boundary::Reflecting,
        ..WaveGridOptions::DEFAULT
    })
    .map_err(setup)?;
    grid.disturb(0.3, -0.2, 1.0, 1.0).map_err(setup)?;
    let dt = grid.max_stable_step();
    grid.advance(dt).map_err(setup)?;
    // The kick sums to zero (Σ∇²u = 0 at reflecting edges), so with no
    // damping the volume changes by exactly Δt·Σv·h² per substep.
    let h2 = f64::from(grid.options().spacing).powi(2);
    let before = grid.volume();
    let rate: f64 = grid.velocities().iter().map(|&v| f64::from(v)).sum::<f64>() * h2;
    for _ in 0..20 {
        grid.advance(dt).map_err(setup)?;
    }
    let predicted = before + 20.0 * f64::from(dt) * rate;
    let drift = (grid.volume() - predicted).abs() / predicted.abs().max(1e-12);
    if drift > 1e-5 {
        return Err(setup(format!("volume drift {drift:e} over 20 substeps")));
    }
    let measured = format!(
        "{n}×{n}: volume against Δt·Σv·h² per substep over 20 substeps: {drift:.2e} relative; \
         substep {dt:.5} s"
    );
    println!("water-grid/substep: {measured}");
    let mut out = Vec::new();
    let mut mesh = WaterMesh::new(256, 256).map_err(setup)?;
    let mesh_grid = grid.clone();
    out.push(Case {
        name: "water-grid/substep 512x512".into(),
        note: format!(
            "{n}×{n} columns, ns per column of one WaveGrid::advance(max_stable_step) \
             (one substep), single thread; 10 flops and 24 bytes per column"
        ),
        evals: n * n,
        ours: Box::new(move || {
            black_box(grid.advance(dt).ok());
            black_box(grid.heights()[n * n / 2]);
        }),
        peer: None,
        flops: Some(FLOPS_PER_COLUMN),
        measured: Some(measured),
    });
    out.push(Case {
        name: "water-grid/mesh 256x256".into(),
        note: format!(
            "WaterMesh::update (256×256 vertices, positions + normals) from the {n}×{n} grid; \
             ns per vertex"
        ),
        evals: 256 * 256,
        ours: Box::new(move || {
            mesh.update(&mesh_grid);
            black_box(mesh.mesh().positions[1000]);
        }),
        peer: None,
        flops: None,
        measured: None,
    });
    Ok(out)
}
