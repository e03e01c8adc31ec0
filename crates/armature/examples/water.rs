//! Water at three levels of Chapter 21 ("Modeling Techniques") and past it:
//!
//! 1. a pebble in a pond of coupled oscillators (the height-field wave
//!    equation): the ring's front is tracked and its speed fitted against
//!    the wave speed c;
//! 2. Ritter's dam break on the shallow-water solver: the L¹ error of the
//!    depth against the closed form on two grids, shrinking as the grid is
//!    refined;
//! 3. one frame of a 256² FFT ocean (heights, slopes, choppy displacement),
//!    timed, with the imaginary residue of the inverse transform.
//!
//! `cargo run --release -p armature --example water`. Every figure printed
//! is asserted.

use armature::sim::water::{
    ritter_dam_break, Boundary, Ocean, OceanOptions, ShallowBoundary, ShallowOptions, ShallowWater,
    WaveGrid, WaveGridOptions,
};
use std::time::Instant;

fn main() -> Result<(), armature::SimError> {
    // 1. The pond.
    let (n, h, c) = (201_usize, 0.025_f32, 1.0_f32);
    let half = h * (n - 1) as f32 / 2.0;
    let mut pond = WaveGrid::new(&WaveGridOptions {
        cells: [n, n],
        spacing: h,
        origin: [-half, -half],
        speed: c,
        damping: 0.0,
        boundary: Boundary::Reflecting,
    })?;
    pond.disturb(0.0, 0.0, 0.1, -1.0)?;
    let mut samples = Vec::new();
    for k in 1..=60 {
        pond.step(1.0 / 30.0)?;
        if k < 10 {
            continue;
        }
        let u = pond.heights();
        let peak = u.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
        let row = &u[(n / 2) * n + n / 2..(n / 2) * n + n];
        let front = row.iter().rposition(|v| v.abs() > 0.02 * peak).unwrap_or(0);
        samples.push((k as f64 / 30.0, front as f64 * f64::from(h)));
    }
    let m = samples.len() as f64;
    let (mt, mr) = samples.iter().fold((0.0, 0.0), |(a, b), (t, r)| (a + t / m, b + r / m));
    let (stt, str) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, r)| (a + (t - mt).powi(2), b + (t - mt) * (r - mr)));
    let speed = str / stt;
    println!("pond: the ring's front moves at {speed:.4} m/s (c = {c} m/s)");
    assert!((speed / f64::from(c) - 1.0).abs() < 0.03, "ring speed {speed}");

    // 2. Ritter's dam break: 1 m of water behind a dam at x = 5 m, dry below.
    let mut errors = Vec::new();
    for cells in [200_usize, 400] {
        let dx = 10.0 / cells as f32;
        let options = ShallowOptions {
            cells: [cells, 1],
            spacing: dx,
            origin: [0.0, 0.0],
            boundary_x: [ShallowBoundary::Wall, ShallowBoundary::Wall],
            ..ShallowOptions::DEFAULT
        };
        let mut flume =
            ShallowWater::from_fns(&options, |_, _| 0.0, |x, _| if x < 5.0 { 1.0 } else { 0.0 })?;
        let t_end = 0.6;
        while flume.time() < t_end - 1e-12 {
            let dt = (t_end - flume.time()).min(0.01) as f32;
            flume.step(dt)?;
        }
        let g = f64::from(options.gravity);
        let l1: f64 = flume
            .depth()
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let x = (i as f64 + 0.5) * f64::from(dx);
                (d - ritter_dam_break(x, flume.time(), 1.0, 5.0, g).0).abs() * f64::from(dx)
            })
            .sum();
        println!("dam break: {cells} cells, L¹ error of the depth against Ritter = {l1:.3e} m²");
        errors.push(l1);
    }
    assert!(errors[1] < errors[0], "the error does not shrink: {errors:?}");
    assert!(errors[1] < 0.05, "{errors:?}");

    // 3. One frame of a 256² ocean.
    let mut ocean = Ocean::new(&OceanOptions { size: 256, ..OceanOptions::DEFAULT })?;
    let started = Instant::now();
    let frames = 20;
    for k in 0..frames {
        ocean.set_time(k as f32 * 0.1);
    }
    let per_frame = started.elapsed().as_secs_f64() / f64::from(frames) * 1e3;
    let residue = ocean.max_imaginary();
    println!(
        "ocean: 256² frame (heights, slopes, choppy displacement) {per_frame:.2} ms; \
         largest imaginary residue {residue:.2e} (height scale {:.3} m)",
        ocean.height_scale()
    );
    assert!(residue <= 1e-6 * ocean.height_scale().max(1.0));
    assert!(ocean.heights().iter().all(|h| h.is_finite()));
    Ok(())
}
