//! Tessellation against curvo 0.3.3, on the same 12 × 12 rational bicubic
//! (clamped non-uniform knots with a doubled interior knot, weights in
//! `[0.5, 2)`, a rough terrain over `[-10, 10]²`) in both libraries.
//!
//! * `tess/uniform NxN`: a uniform grid of `N × N` vertices with normals
//!   (`N = 1000`, quick runs 100): [`tessellate`] with
//!   `TessellationOptions::uniform(N − 1, N − 1)` into a reused [`Mesh`]
//!   (positions, unit normals, uvs, a triangle list; it also measures the
//!   chord deviation) against curvo's `NurbsSurface::regular_tessellate(N − 1,
//!   N − 1)` (points, *unnormalised* normals, uvs, faces; a new
//!   `SurfaceTessellation` each call, as curvo has no reusable buffers).
//!   Per vertex. The two grids are checked to agree before timing.
//! * `tess/uniform NxN rayon`: the same with `par_tessellate` on rayon's pool
//!   (all cores; checked to give the same mesh), against the same
//!   single-threaded curvo call.
//! * `tess/adaptive`: curvo's `tessellate(Some(AdaptiveTessellationOptions::
//!   default()))` (its normal-deviation criterion), whose chord deviation
//!   (the largest distance between its triangles and the surface at edge
//!   midpoints and centroids) is measured first; ours is
//!   `TessellationOptions::adaptive(that deviation)`, so both meet the same
//!   chord tolerance. Per call; the triangle counts are in the note.
//!
//! # Flop counts
//!
//! The uniform cases count, per vertex, the grid sample with its normal
//! (152, as the `surface/grid` cases count it) and, per measured cell, the
//! five deviation samples (5 × 36, grid points without normals) and their
//! interpolants and squared distances: the three midpoints 14 each (3 adds
//! and 3 products for the interpolant, 3 differences, 5 for the squared
//! length), the two centroids 17 each (the interpolant is 6 adds and 3
//! divisions): 256 a measured cell. The checks, the `f32` conversion and
//! the indices are not flops and are not counted. So **408** a vertex with
//! every cell measured, `152 + 256 · measured / vertices` otherwise. The
//! rayon case has no bound (it is a one-core bound).
//!
//! Strip index counts on the uniform grid (the list, our restart and
//! degenerate strips, meshopt's `stripify` of our list) are in the uniform
//! case's note: they are counts, not timings.

use super::surface::{FLOPS_GRID_NORMAL, FLOPS_GRID_POINT};
use crate::fixtures::SurfaceData;
use crate::harness::{BenchError, Case, Config, Peer};
use armature::mesh::{
    par_tessellate, stripify_grid, tessellate, DeviationMeasure, Mesh, StripForm,
    TessellationOptions,
};
use armature::surface::NurbsSurface;
use curvo::prelude::{AdaptiveTessellationOptions, NurbsSurface3D, Tessellation as _};
use glam::DVec3;
use std::hint::black_box;

/// The peer's name in the results.
pub const CURVO: &str = "curvo 0.3.3";

/// Relative agreement required between the two uniform grids.
pub const TESS_TOL: f64 = 1e-9;

/// The benchmark surface in both libraries.
struct Fixture {
    ours: NurbsSurface,
    peer: NurbsSurface3D<f64>,
}

/// The shared benchmark surface ([`SurfaceData::bicubic12`]), the same the
/// `surface` cases evaluate.
fn fixture() -> Result<Fixture, BenchError> {
    let data = SurfaceData::bicubic12();
    Ok(Fixture { ours: data.armature(), peer: data.curvo() })
}

/// The largest distance between the triangles `faces` (vertex parameters
/// `uvs`, positions `pts`) and the surface, at edge midpoints and centroids.
fn chord_deviation(
    s: &NurbsSurface,
    pts: &[DVec3],
    uvs: &[(f64, f64)],
    faces: &[[usize; 3]],
) -> f64 {
    let mut worst: f64 = 0.0;
    for f in faces {
        let at = |ws: [f64; 3]| {
            let (mut u, mut v, mut lin) = (0.0, 0.0, DVec3::ZERO);
            for (k, &w) in f.iter().zip(&ws) {
                u += uvs[*k].0 * w;
                v += uvs[*k].1 * w;
                lin += pts[*k] * w;
            }
            (s.point(u, v) - lin).length()
        };
        let t = 1.0 / 3.0;
        for ws in [[0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [t, t, t]] {
            worst = worst.max(at(ws));
        }
    }
    worst
}

fn setup(e: impl std::fmt::Display) -> BenchError {
    BenchError::Setup(format!("tess: {e}"))
}

/// The tessellation cases for this run.
///
/// # Errors
/// [`BenchError::Setup`] if a tessellation fails, [`BenchError::Disagree`]
/// when the two uniform grids differ.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let fx = fixture()?;
    let n = if cfg.quick { 100 } else { 1000 };
    let mut out = vec![
        uniform(&fx, n, DeviationMeasure::AllCells)?,
        uniform(&fx, n, DeviationMeasure::EveryNthRow(SAMPLED_ROWS))?,
        uniform(&fx, n, DeviationMeasure::Skip)?,
        uniform_par(&fx, n)?,
    ];
    out.push(adaptive(fx)?);
    Ok(out)
}

/// Flops of one measured cell's deviation (see the module docs).
const FLOPS_MEASURED_CELL: f64 = 5.0 * FLOPS_GRID_POINT + 3.0 * 14.0 + 2.0 * 17.0;

/// The row stride of the `deviation 1/16 rows` case.
const SAMPLED_ROWS: usize = 16;

fn uniform(fx: &Fixture, n: usize, deviation: DeviationMeasure) -> Result<Case, BenchError> {
    let opts = TessellationOptions::uniform(n - 1, n - 1).with_deviation(deviation);
    let (suffix, measured) = match deviation {
        DeviationMeasure::EveryNthRow(k) => (format!(", deviation 1/{k} rows"), "every"),
        DeviationMeasure::Skip => (", no deviation".to_owned(), "no"),
        _ => (String::new(), "all"),
    };
    let mut mesh = Mesh::new();
    let t = tessellate(&fx.ours, &opts, &mut mesh).map_err(setup)?;
    let ct = fx.peer.regular_tessellate(n - 1, n - 1);
    if ct.points().len() != mesh.positions.len() {
        return Err(setup(format!(
            "vertex counts {} (ours) and {} (curvo)",
            mesh.positions.len(),
            ct.points().len()
        )));
    }
    let (mut max_abs, mut scale, mut at) = (0.0_f64, 0.0_f64, 0.0);
    for (k, (p, q)) in mesh.positions.iter().zip(ct.points()).enumerate() {
        let d = (p.as_dvec3() - DVec3::new(q.x, q.y, q.z)).length();
        scale = scale.max(q.coords.norm());
        if d > max_abs {
            max_abs = d;
            at = k as f64;
        }
    }
    // Positions are f32 in our Mesh.
    let tol = TESS_TOL.max(f64::from(f32::EPSILON) * 4.0);
    if max_abs > tol * scale {
        return Err(BenchError::Disagree {
            case: format!("tess/uniform {n}x{n}{suffix}"),
            what: "grid points",
            max_abs,
            scale,
            at,
            tol,
        });
    }
    // The strip counts are the same for every deviation setting: they are
    // reported once, with the case that measures every cell.
    let index_counts = if deviation == DeviationMeasure::AllCells {
        let list = mesh.indices.len();
        let restart = stripify_grid(&t.vertex_map, n, n, StripForm::Restart).len();
        let degenerate = stripify_grid(&t.vertex_map, n, n, StripForm::Degenerate).len();
        let meshopt = meshopt::stripify(&mesh.indices, mesh.positions.len(), u32::MAX)
            .map_err(|e| setup(format!("meshopt: {e:?}")))?
            .len();
        let meshopt_deg = meshopt::stripify(&mesh.indices, mesh.positions.len(), 0)
            .map_err(|e| setup(format!("meshopt: {e:?}")))?
            .len();
        format!(
            " Index counts: list {list} (6 per cell), our restart strip {restart} ({:.3} of the \
             list), our degenerate strip {degenerate} ({:.3}), meshopt::stripify of our list \
             {meshopt} with restart ({:.3}), {meshopt_deg} without ({:.3})",
            restart as f64 / list as f64,
            degenerate as f64 / list as f64,
            meshopt as f64 / list as f64,
            meshopt_deg as f64 / list as f64,
        )
    } else {
        String::new()
    };
    let note = format!(
        "tessellate(uniform({m}, {m})) into a reused Mesh, chord deviation measured on {measured} \
         cell rows{suffix} ({mc} of {cells} cells, max {dev:.3e}) vs regular_tessellate({m}, {m}); \
         per vertex.{index_counts}",
        mc = t.measured_cells,
        cells = t.cells(),
        dev = t.max_deviation,
        m = n - 1,
    );
    let flops = FLOPS_GRID_NORMAL + FLOPS_MEASURED_CELL * t.measured_cells as f64 / (n * n) as f64;
    let s = fx.ours.clone();
    let p = fx.peer.clone();
    Ok(Case {
        name: format!("tess/uniform {n}x{n}{suffix}"),
        note,
        evals: n * n,
        flops: Some(flops),
        measured: None,
        ours: Box::new(move || {
            let t = tessellate(&s, &opts, &mut mesh).expect("valid options");
            black_box((&mesh, t));
        }),
        peer: Some(Peer {
            name: CURVO,
            batch: Box::new(move || {
                black_box(p.regular_tessellate(n - 1, n - 1));
            }),
        }),
    })
}

/// The uniform case with [`par_tessellate`] on rayon's pool (all cores),
/// against the same single-threaded curvo call.
fn uniform_par(fx: &Fixture, n: usize) -> Result<Case, BenchError> {
    let opts = TessellationOptions::uniform(n - 1, n - 1);
    let (mut serial, mut mesh) = (Mesh::new(), Mesh::new());
    tessellate(&fx.ours, &opts, &mut serial).map_err(setup)?;
    par_tessellate(&fx.ours, &opts, &mut mesh).map_err(setup)?;
    if serial != mesh {
        return Err(setup("par_tessellate differs from tessellate"));
    }
    let s = fx.ours.clone();
    let p = fx.peer.clone();
    Ok(Case {
        name: format!("tess/uniform {n}x{n} rayon"),
        note: format!(
            "par_tessellate(uniform({m}, {m})) on {} rayon threads (the same mesh as \
             tessellate, checked) vs single-threaded regular_tessellate({m}, {m}); per vertex",
            rayon::current_num_threads(),
            m = n - 1,
        ),
        evals: n * n,
        flops: None,
        measured: None,
        ours: Box::new(move || {
            let t = par_tessellate(&s, &opts, &mut mesh).expect("valid options");
            black_box((&mesh, t));
        }),
        peer: Some(Peer {
            name: CURVO,
            batch: Box::new(move || {
                black_box(p.regular_tessellate(n - 1, n - 1));
            }),
        }),
    })
}

fn adaptive(fx: Fixture) -> Result<Case, BenchError> {
    let copts = || Some(AdaptiveTessellationOptions::<f64>::default());
    let ct = fx.peer.tessellate(copts());
    let cpts: Vec<DVec3> = ct.points().iter().map(|q| DVec3::new(q.x, q.y, q.z)).collect();
    let cuvs: Vec<(f64, f64)> = ct.uvs().iter().map(|q| (q.x, q.y)).collect();
    let tol = chord_deviation(&fx.ours, &cpts, &cuvs, ct.faces());
    let opts = TessellationOptions::adaptive(tol);
    let mut mesh = Mesh::new();
    let t = tessellate(&fx.ours, &opts, &mut mesh).map_err(setup)?;
    if !(t.converged && t.max_deviation <= tol) {
        return Err(setup(format!("adaptive({tol:e}) reached {:e}", t.max_deviation)));
    }
    let ours_tris = mesh.indices.len() / 3;
    let peer_tris = ct.faces().len();
    let note = format!(
        "tessellate(adaptive({tol:.3e})) vs tessellate(Some(AdaptiveTessellationOptions::default())); \
         the tolerance is curvo's measured chord deviation; ours reaches {:.3e}. \
         Triangles: ours {ours_tris} ({} vertices), curvo {peer_tris} ({} vertices); ours/curvo {:.3}",
        t.max_deviation,
        mesh.positions.len(),
        cpts.len(),
        ours_tris as f64 / peer_tris as f64,
    );
    let Fixture { ours: s, peer: p } = fx;
    Ok(Case {
        name: "tess/adaptive".into(),
        note,
        evals: 1,
        flops: None,
        measured: None,
        ours: Box::new(move || {
            let t = tessellate(&s, &opts, &mut mesh).expect("valid options");
            black_box((&mesh, t));
        }),
        peer: Some(Peer {
            name: CURVO,
            batch: Box::new(move || {
                black_box(p.tessellate(copts()));
            }),
        }),
    })
}
