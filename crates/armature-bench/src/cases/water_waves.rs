//! The analytic water models (`armature::sim::water`): per-point sample
//! cost of Chapter 21's directly modelled waves ([`WaveTrains`]: 8 parallel
//! trains and 16 circular waves), of 8 Gerstner waves ([`Gerstner`]) and of
//! per-vertex harmonic motion from a 64 × 64 map ([`Harmonic`]), and a
//! 256 × 256 [`WaterMesh`] update (64 × 64 quick) of each. Ours only: no
//! peer crate has these models.
//!
//! Setup checks, before timing, that every sampled height lies within the
//! model's `height_bound`, that every mesh vertex is finite and within the
//! bound, and that the Gerstner set satisfies `Σ Qᵢ kᵢ Aᵢ ≤ 1`.
//!
//! Hand-counted flops per point (`f32` unless noted; `sin_cos` counted as
//! 20, `exp` as 15, a division or square root as 1):
//!
//! * a parallel wave, sample with slopes: phase argument 5, the time phase
//!   reduced in `f64` 4, `sin_cos` 20, clamps 4, height 3, slope 7: **43**;
//! * a circular wave behind its front: distance 6, front 2, wave number 1,
//!   `exp` 15, decay 4, `sin_cos` 20, height 3, slope 12: **63** (ahead of
//!   the front: 8);
//! * a Gerstner wave: phase 9, `sin_cos` 20, clamps 4, position 6,
//!   Jacobian 10, slope 5: **54**;
//! * a harmonic point: bilinear blend of 4 complex texels with its two
//!   derivatives 30, time phase 4, `sin_cos` 20, height and slopes 9: **63**;
//! * a mesh vertex adds the surface's partials scaled to the extent (6), a
//!   cross product and normalisation (15) and the f64 round trip: **+21**.

use crate::harness::{BenchError, Case, Config};
use armature::rng::SplitMix64;
use armature::sim::water::{
    CircularWave, Extent, Gerstner, GerstnerWave, Harmonic, HarmonicMap, ParallelWave, Steepness,
    WaterField, WaterMesh, WaveTrains,
};
use std::hint::black_box;

const FLOPS_PARALLEL: f64 = 43.0;
const FLOPS_CIRCULAR: f64 = 63.0;
const FLOPS_GERSTNER: f64 = 54.0;
const FLOPS_HARMONIC: f64 = 63.0;
const FLOPS_MESH: f64 = 21.0;
/// The time the cases sample at: every circular wave has started and its
/// front covers most of the 100 m square.
const T: f32 = 30.0;

fn setup<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> BenchError + '_ {
    move |e| BenchError::Setup(format!("water-waves/{what}: {e}"))
}

fn trains(rng: &mut SplitMix64) -> Result<WaveTrains, BenchError> {
    let e = Extent::centered(50.0).map_err(setup("extent"))?;
    let mut sea = WaveTrains::new(e);
    for _ in 0..8 {
        let a = rng.f32_in(0.0, std::f32::consts::TAU);
        let w = ParallelWave::deep_water(
            [a.cos(), a.sin()],
            rng.f32_in(2.0, 30.0),
            rng.f32_in(0.05, 0.4),
        )
        .and_then(|w| w.with_phase(rng.f32_in(0.0, 6.0)))
        .map_err(setup("trains"))?;
        sea.add_parallel(w).map_err(setup("trains"))?;
    }
    for _ in 0..16 {
        sea.add_circular(CircularWave {
            center: [rng.f32_in(-50.0, 50.0), rng.f32_in(-50.0, 50.0)],
            start: rng.f32_in(0.0, 10.0),
            strength: rng.f32_in(0.05, 0.3),
            wavelength: rng.f32_in(0.5, 3.0),
            speed: rng.f32_in(3.0, 6.0),
            decay_time: 60.0,
            decay_distance: 10.0,
        })
        .map_err(setup("trains"))?;
    }
    Ok(sea)
}

fn gerstner(rng: &mut SplitMix64) -> Result<Gerstner, BenchError> {
    let e = Extent::centered(50.0).map_err(setup("extent"))?;
    let waves: Vec<GerstnerWave> = (0..8)
        .map(|_| {
            let a = rng.f32_in(-0.8, 0.8);
            GerstnerWave::new(
                [a.cos(), a.sin()],
                rng.f32_in(4.0, 40.0),
                rng.f32_in(0.1, 0.6),
                rng.f32_in(0.3, 1.0),
            )
        })
        .collect();
    let g = Gerstner::new(e, &waves, Steepness::Clamp).map_err(setup("gerstner"))?;
    if g.steepness_sum() > 1.0 {
        return Err(BenchError::Setup(format!(
            "water-waves/gerstner: Σ QkA = {} > 1",
            g.steepness_sum()
        )));
    }
    Ok(g)
}

fn harmonic(rng: &mut SplitMix64) -> Result<Harmonic, BenchError> {
    let n = 64;
    let amp: Vec<f32> = (0..n * n).map(|_| rng.f32_in(0.0, 0.5)).collect();
    let phase: Vec<f32> = (0..n * n).map(|_| rng.f32_in(0.0, std::f32::consts::TAU)).collect();
    let map = HarmonicMap::from_texels(n, n, &amp, &phase).map_err(setup("harmonic"))?;
    let e = Extent::centered(50.0).map_err(setup("extent"))?;
    Harmonic::from_map(e, 1.3, map).map_err(setup("harmonic"))
}

/// Every height within the bound at the points, and every vertex of a mesh
/// update finite and within it.
fn check<F: WaterField>(
    name: &str,
    f: &F,
    points: &[(f32, f32)],
    side: usize,
) -> Result<(), BenchError> {
    let b = f.height_bound();
    for &(x, z) in points {
        let s = f.sample(x, z, T);
        if !(s.position.is_finite() && s.position.y.abs() <= b) {
            return Err(BenchError::Setup(format!(
                "water-waves/{name}: sample {s:?} at ({x}, {z}) past the bound {b}"
            )));
        }
    }
    let mut mesh = WaterMesh::new(side, side).map_err(setup(name))?;
    mesh.update(&f.at(T));
    if let Some(p) = mesh.mesh().positions.iter().find(|p| !(p.is_finite() && p.y.abs() <= b)) {
        return Err(BenchError::Setup(format!(
            "water-waves/{name}: mesh vertex {p} past the bound {b}"
        )));
    }
    Ok(())
}

fn sample_case<F: WaterField + 'static>(
    name: &str,
    note: String,
    f: F,
    points: Vec<(f32, f32)>,
    flops: f64,
) -> Case {
    let n = points.len();
    Case {
        name: format!("water-waves/{name} sample"),
        note,
        evals: n,
        ours: Box::new(move || {
            let mut acc = 0.0f32;
            for &(x, z) in &points {
                let s = f.sample(x, z, T);
                acc += s.position.y + s.d_x.y;
            }
            black_box(acc);
        }),
        peer: None,
        flops: Some(flops),
        measured: None,
    }
}

fn mesh_case<F: WaterField + 'static>(
    name: &str,
    f: F,
    side: usize,
    flops: f64,
) -> Result<Case, BenchError> {
    let mut mesh = WaterMesh::new(side, side).map_err(setup(name))?;
    Ok(Case {
        name: format!("water-waves/{name} mesh 256x256"),
        note: format!(
            "WaterMesh::update of {side}×{side} vertices from {name}.at(t): ns per vertex"
        ),
        evals: side * side,
        ours: Box::new(move || {
            mesh.update(&f.at(T));
            black_box(mesh.mesh().positions[side * side / 2]);
        }),
        peer: None,
        flops: Some(flops + FLOPS_MESH),
        measured: None,
    })
}

/// The sample and mesh cases of the three analytic models.
///
/// # Errors
/// [`BenchError::Setup`] when a model cannot be built or breaks its bound.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let mut rng = SplitMix64::new(2001);
    let n = cfg.n() / 10;
    let side = if cfg.quick { 64 } else { 256 };
    let points: Vec<(f32, f32)> =
        (0..n).map(|_| (rng.f32_in(-50.0, 50.0), rng.f32_in(-50.0, 50.0))).collect();
    let sea = trains(&mut rng)?;
    let g = gerstner(&mut rng)?;
    let h = harmonic(&mut rng)?;
    check("trains", &sea, &points, side)?;
    check("gerstner", &g, &points, side)?;
    check("harmonic", &h, &points, side)?;
    // The circular waves' share behind their fronts at T, for the flop count.
    let behind = sea
        .circular()
        .iter()
        .map(|w| {
            points
                .iter()
                .filter(|&&(x, z)| {
                    (x - w.center[0]).hypot(z - w.center[1]) < w.speed * (T - w.start)
                })
                .count() as f64
                / n as f64
        })
        .sum::<f64>();
    let trains_flops = 8.0 * FLOPS_PARALLEL + behind * FLOPS_CIRCULAR + (16.0 - behind) * 8.0;
    let mut out = vec![
        sample_case(
            "trains 8+16",
            format!(
                "WaveTrains::sample (8 parallel + 16 circular, {behind:.1} of them behind their \
                 front on average) at {n} random points of a 100 m square: ns per point"
            ),
            sea.clone(),
            points.clone(),
            trains_flops,
        ),
        sample_case(
            "gerstner 8",
            format!("Gerstner::sample (8 waves, Σ QkA ≤ 1) at {n} random points: ns per point"),
            g.clone(),
            points.clone(),
            8.0 * FLOPS_GERSTNER,
        ),
        sample_case(
            "harmonic 64x64",
            format!("Harmonic::sample from a 64×64 complex-amplitude map at {n} random points: ns per point"),
            h.clone(),
            points,
            FLOPS_HARMONIC,
        ),
    ];
    out.push(mesh_case("trains", sea, side, trains_flops)?);
    out.push(mesh_case("gerstner", g, side, 8.0 * FLOPS_GERSTNER)?);
    out.push(mesh_case("harmonic", h, side, FLOPS_HARMONIC)?);
    Ok(out)
}
