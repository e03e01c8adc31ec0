//! Shallow water, ours only: the finite-volume solver
//! ([`ShallowWater`]: hydrostatic reconstruction of Audusse et al. 2004,
//! HLL fluxes, first order) on a 256 × 256 grid (64 × 64 quick) of 5 cm
//! cells, walls all round, a bed rising gently along x under 0.5 m of
//! water and a 0.1 m Gaussian hump released at the start, so the grid is
//! wet and a wave is moving.
//!
//! * `water-shallow/step 256²`: one CFL substep ([`ShallowWater::step_cfl`])
//!   per batch, single-threaded; ns per cell. Hand count per cell (2-D, two
//!   faces per cell, each face's flux once): a face is about 70 flops
//!   (reconstruction 15, wave speeds 10 including 2 √, the two physical
//!   fluxes 12, the HLL combination 26 including 1 ÷, the speed maximum 4,
//!   the side corrections 2), the velocities 4 (1 ÷), the update 19: **163
//!   flops per cell**. The bound at the build's peak is printed beside the
//!   measurement; the divisions and square roots (3 per cell) issue at a
//!   fraction of that rate and the HLL branches stop full vectorisation,
//!   so the distance to the bound is the headroom for a SIMD rewrite.
//! * `water-shallow/mesh 256²`: [`WaterMesh::update`] of a 256 × 256
//!   vertex mesh from the solver's bilinear surface (its fast
//!   `sample_grid`); ns per vertex.
//!
//! Measured (shared 2-core machine, 5 runs, medians): step 225 ns per cell
//! against the 15.7 ns bound (14× off: about 4.5 M cell-updates per second
//! on one thread), spread 82 %; mesh 105 ns per vertex.
//!
//! The setup runs 20 substeps and refuses to time a run whose volume moved
//! by more than 1e-12 relative or whose state is not finite and
//! non-negative.

use crate::harness::{BenchError, Case, Config};
use armature::sim::water::{ShallowOptions, ShallowWater, WaterMesh};
use std::hint::black_box;

/// Hand-counted flops per cell of one 2-D substep (see the module docs).
pub const FLOPS_PER_CELL: f64 = 163.0;

fn wave(n: usize) -> Result<ShallowWater, BenchError> {
    let options = ShallowOptions { cells: [n, n], spacing: 0.05, ..ShallowOptions::DEFAULT };
    let side = 0.05 * n as f64;
    let (cx, cz) = (0.3 * side, 0.5 * side);
    ShallowWater::from_fns(
        &options,
        |x, _| -0.5 + 0.2 * x / side,
        |x, z| 0.1 * (-((x - cx).powi(2) + (z - cz).powi(2)) / (0.02 * side * side)).exp(),
    )
    .map_err(|e| BenchError::Setup(format!("water-shallow grid: {e}")))
}

/// The substep and mesh cases.
///
/// # Errors
/// [`BenchError::Setup`] when the grid cannot be built or the check run
/// loses volume or positivity.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let n = if cfg.quick { 64 } else { 256 };
    let mut water = wave(n)?;
    let v0 = water.volume();
    let mut elapsed = 0.0;
    for _ in 0..20 {
        elapsed += water.step_cfl();
    }
    let report = water.report();
    let drift = ((water.volume() - v0) / v0).abs();
    let ok = water.depth().iter().all(|h| h.is_finite() && *h >= 0.0);
    if drift > 1e-12 || !ok || report.wet_cells != n * n || report.max_speed <= 0.0 {
        return Err(BenchError::Setup(format!(
            "water-shallow check: volume drift {drift:e}, finite and positive {ok}, \
             wet {} of {}, max speed {}",
            report.wet_cells,
            n * n,
            report.max_speed
        )));
    }
    let measured = format!(
        "20 check substeps covered {elapsed:.4} s; volume drift {drift:.1e}; \
         max speed {:.3} m/s; {FLOPS_PER_CELL} flops per cell counted by hand",
        report.max_speed
    );
    let mut stepper = wave(n)?;
    let mut out = vec![Case {
        name: format!("water-shallow/step {n}²"),
        note: format!(
            "ShallowWater::step_cfl on {n} × {n} wet cells with a moving wave, one thread; \
             ns per cell"
        ),
        evals: n * n,
        ours: Box::new(move || {
            black_box(stepper.step_cfl());
            black_box(stepper.depth());
        }),
        peer: None,
        flops: Some(FLOPS_PER_CELL),
        measured: Some(measured),
    }];
    let mut mesh = WaterMesh::new(n, n).map_err(|e| BenchError::Setup(format!("{e}")))?;
    mesh.update(&water);
    if !mesh.mesh().positions.iter().all(|p| p.is_finite()) {
        return Err(BenchError::Setup("water-shallow mesh: non-finite vertex".into()));
    }
    out.push(Case {
        name: format!("water-shallow/mesh {n}²"),
        note: format!(
            "WaterMesh::update of {n} × {n} vertices from the ShallowWater surface \
             (bilinear sample_grid); ns per vertex"
        ),
        evals: n * n,
        ours: Box::new(move || {
            mesh.update(&water);
            black_box(mesh.mesh());
        }),
        peer: None,
        flops: None,
        measured: None,
    });
    Ok(out)
}
