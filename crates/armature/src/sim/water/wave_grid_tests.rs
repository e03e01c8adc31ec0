use super::*;
use crate::error::ParameterError;

fn grid(cells: [usize; 2], spacing: f32, damping: f32, boundary: Boundary) -> WaveGrid {
    let half = 0.5 * spacing * (cells[0] - 1) as f32;
    let halfz = 0.5 * spacing * (cells[1] - 1) as f32;
    WaveGrid::new(&WaveGridOptions {
        cells,
        spacing,
        origin: [-half, -halfz],
        speed: 2.0,
        damping,
        boundary,
    })
    .unwrap()
}

fn name_of(e: SimError) -> &'static str {
    match e {
        SimError::Parameter(p) => p.name(),
        SimError::NotFinite { field, .. } | SimError::Count { field, .. } => field,
        other => panic!("unexpected {other:?}"),
    }
}

/// Least-squares slope of `y` against `x`.
fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (num, den) = pts
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + (p.0 - mx) * (p.1 - my), a.1 + (p.0 - mx).powi(2)));
    num / den
}

#[test]
fn a_ring_grows_at_the_wave_speed() {
    let mut g = grid([257, 257], 0.05, 0.0, Boundary::Reflecting);
    g.disturb(0.0, 0.0, 0.3, 1.0).unwrap();
    let mut pts = Vec::new();
    let dt = g.max_stable_step();
    let [nx, _] = g.cells();
    let h = g.options().spacing;
    let mut t = 0.0f64;
    while t < 2.4 {
        g.step(dt).unwrap();
        t += f64::from(dt);
        if t > 0.6 {
            // The front: the outermost node along the +x axis, and the
            // diagonals, where |u| exceeds 2 % of the current peak.
            let peak = g.heights().iter().fold(0.0f32, |m, u| m.max(u.abs()));
            let row = &g.heights()[128 * nx..129 * nx];
            let front = (128..nx).rev().find(|&i| row[i].abs() > 0.02 * peak).unwrap() - 128;
            pts.push((t, front as f64 * f64::from(h)));
        }
    }
    let c = slope(&pts);
    let err = (c - 2.0).abs() / 2.0;
    eprintln!(
        "ring front speed {c:.4} m/s against c = 2 (relative error {err:.2e}), {} samples",
        pts.len()
    );
    assert!(err < 0.02);
}

#[test]
fn reflecting_conserves_volume_and_energy() {
    let mut g = grid([64, 48], 0.1, 0.0, Boundary::Reflecting);
    let n = 64 * 48;
    // A smooth random surface: a level of 5 cm and eight random modes
    // of up to 2 cm.
    let mut rng = SplitMix64::new(3);
    let modes: Vec<[f32; 4]> = (0..8)
        .map(|_| {
            [
                rng.f32_in(0.2, 2.0),
                rng.f32_in(0.2, 2.0),
                rng.f32_in(0.0, 6.3),
                rng.f32_in(-0.02, 0.02),
            ]
        })
        .collect();
    let heights: Vec<f32> = (0..n)
        .map(|k| {
            let (x, z) = ((k % 64) as f32 * 0.1, (k / 64) as f32 * 0.1);
            0.05 + modes.iter().map(|m| m[3] * (m[0] * x + m[1] * z + m[2]).sin()).sum::<f32>()
                / 4.0
        })
        .collect();
    g.set_state(&heights, &vec![0.0; n]).unwrap();
    let dt = g.max_stable_step();
    let (v0, e0) = (g.volume(), g.step(dt).unwrap().energy);
    let (mut worst_v, mut worst_e) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let r = g.step(dt).unwrap();
        worst_v = worst_v.max((r.volume - v0).abs() / v0);
        worst_e = worst_e.max((r.energy - e0).abs() / e0);
    }
    eprintln!(
        "2000 steps: volume drift {worst_v:.2e} relative, modified energy drift {worst_e:.2e}"
    );
    assert!(worst_v < 1e-5);
    // The modified energy is conserved exactly in exact arithmetic; the
    // bound allowed for f32 round-off is 1e-3.
    assert!(worst_e < 1e-3);
}

/// The amplitude of `cos(kx·x + kz·z)` in the heights.
fn projection(g: &WaveGrid, kx: f64, kz: f64) -> f64 {
    let [nx, _] = g.cells();
    let h = f64::from(g.options().spacing);
    g.heights()
        .iter()
        .enumerate()
        .map(|(k, &u)| {
            let (i, j) = ((k % nx) as f64, (k / nx) as f64);
            f64::from(u) * (kx * i * h + kz * j * h).cos()
        })
        .sum()
}

#[test]
fn plane_waves_obey_the_discrete_dispersion_relation() {
    for (mx, mz) in [(4usize, 0usize), (3, 2)] {
        let (nx, nz) = (64usize, 48usize);
        let h = 0.1f64;
        let mut g = grid([nx, nz], h as f32, 0.0, Boundary::Periodic);
        let kx = 2.0 * std::f64::consts::PI * mx as f64 / (nx as f64 * h);
        let kz = 2.0 * std::f64::consts::PI * mz as f64 / (nz as f64 * h);
        let heights: Vec<f32> = (0..nx * nz)
            .map(|k| (0.01 * (kx * (k % nx) as f64 * h + kz * (k / nx) as f64 * h).cos()) as f32)
            .collect();
        g.set_state(&heights, &vec![0.0; nx * nz]).unwrap();
        let dt = g.max_stable_step();
        let mut prev = projection(&g, kx, kz);
        let mut crossings = Vec::new();
        for n in 1..=1200 {
            g.step(dt).unwrap();
            let a = projection(&g, kx, kz);
            if prev.signum() != a.signum() {
                // Linear interpolation of the crossing time (in steps).
                crossings.push((n - 1) as f64 + prev / (prev - a));
            }
            prev = a;
        }
        let (first, last) = (crossings[0], crossings[crossings.len() - 1]);
        let half_periods = (crossings.len() - 1) as f64;
        let omega = std::f64::consts::PI * half_periods / ((last - first) * f64::from(dt));
        let dtf = f64::from(dt);
        let c = 2.0;
        let rhs = c / h * ((kx * h / 2.0).sin().powi(2) + (kz * h / 2.0).sin().powi(2)).sqrt();
        let expected = 2.0 * (rhs * dtf).asin() / dtf;
        let err = (omega - expected).abs() / expected;
        let continuum = c * (kx * kx + kz * kz).sqrt();
        eprintln!(
            "mode ({mx}, {mz}): ω measured {omega:.6}, discrete relation {expected:.6} \
             (relative error {err:.2e}), continuum c|k| {continuum:.6} ({:.2e} away)",
            (continuum - expected).abs() / expected
        );
        assert!(err < 1e-3);
    }
}

#[test]
fn long_steps_are_sub_stepped_and_stay_stable_or_are_refused() {
    let mut g = grid([128, 128], 0.1, 0.0, Boundary::Reflecting);
    g.disturb(0.0, 0.0, 0.5, 1.0).unwrap();
    let first = g.step(0.25).unwrap();
    let expected = (0.25 / g.max_stable_step()).ceil() as u32;
    eprintln!(
        "dt 0.25 s: {} substeps of {:.5} s (max stable {:.5} s), energy {:.4e}",
        first.substeps,
        first.substep,
        g.max_stable_step(),
        first.energy
    );
    assert!(first.substeps > 1);
    assert_eq!(first.substeps, expected);
    assert!(first.substep <= g.max_stable_step());
    let mut peak = first.energy;
    for _ in 0..80 {
        peak = peak.max(g.step(0.25).unwrap().energy);
    }
    eprintln!(
        "20 s later: peak modified energy {peak:.4e}, {:.2e} above the first",
        peak / first.energy - 1.0
    );
    assert!(peak <= first.energy * (1.0 + 1e-3));
    assert!(g.heights().iter().all(|u| u.is_finite() && u.abs() < 1.0));
    let refused = Limits { max_substeps: 4, ..Limits::DEFAULT }.scope(|| g.step(0.25));
    assert!(
        matches!(refused, Err(SimError::Limit(l)) if l.limit == "max_substeps" && l.value == u64::from(expected))
    );
    assert!(matches!(g.step(0.3), Err(SimError::TimeStep { .. })));
    assert!(matches!(g.step(f32::NAN), Err(SimError::TimeStep { .. })));
    assert!(matches!(g.step(0.0), Err(SimError::TimeStep { .. })));
}

fn ring_energy_left(boundary: Boundary) -> f64 {
    let mut g = grid([128, 128], 0.1, 0.0, boundary);
    g.disturb(0.0, 0.0, 0.5, 1.0).unwrap();
    let dt = g.max_stable_step();
    let mut peak = 0.0f64;
    let mut t = 0.0;
    // The ring needs 6.35 / 2 ≈ 3.2 s to reach the edges; give it 9 s.
    while t < 9.0 {
        let r = g.step(dt).unwrap();
        peak = peak.max(r.energy);
        t += f64::from(dt);
    }
    g.energy() / peak
}

#[test]
fn absorbing_edges_swallow_an_outgoing_ring() {
    let absorbed = ring_energy_left(Boundary::Absorbing { width: 1.5 });
    let reflected = ring_energy_left(Boundary::Reflecting);
    eprintln!(
        "energy left after 9 s: absorbing (1.5 m sponge) {:.2} %, reflecting {:.2} %",
        100.0 * absorbed,
        100.0 * reflected
    );
    assert!(absorbed < 0.05);
    assert!(reflected > 0.99);
}

#[test]
fn rain_is_deterministic_and_falls_at_its_rate() {
    let rain = Rain { rate: 3.0, radius: 0.2, impulse: -0.3, seed: 11 };
    let run = |seed: u64| {
        let mut g = grid([64, 64], 0.1, 0.05, Boundary::Reflecting);
        g.set_rain(Some(Rain { seed, ..rain })).unwrap();
        let mut drops = 0u64;
        for _ in 0..600 {
            drops += u64::from(g.step(1.0 / 60.0).unwrap().drops);
        }
        (drops, g.heights().to_vec(), g.extent())
    };
    let (drops, a, e) = run(11);
    let (drops_again, b, _) = run(11);
    let (_, c, _) = run(12);
    assert_eq!(drops, drops_again);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a != c);
    let expected = f64::from(rain.rate) * f64::from(e.width()) * f64::from(e.depth()) * 10.0;
    let sigmas = (drops as f64 - expected) / expected.sqrt();
    eprintln!("rain: {drops} drops in 10 s, {expected:.1} expected ({sigmas:+.2} σ)");
    assert!(sigmas.abs() < 4.0);
    assert!(drops > 0);
}

#[test]
fn pushers_conserve_volume() {
    let mut g = grid([128, 96], 0.1, 0.05, Boundary::Reflecting);
    let dt = 1.0 / 60.0;
    let mut worst = 0.0f64;
    let mut peak_disp = 0.0f32;
    let r = 0.6f32;
    // A sphere half under water, crossing the pool; a capsule rolling
    // through at an angle, then both lifted out.
    let body_volume = f64::from(2.0 / 3.0 * std::f32::consts::PI * r * r * r);
    for n in 0..300 {
        let t = n as f32 * dt;
        // In from above over the first half second, out after three.
        let lift = if n > 180 { (n - 180) as f32 * 0.02 } else { (0.6 - 1.2 * t).max(0.0) };
        let pushers = [
            Pusher::Sphere { center: Vec3::new(-4.0 + 2.0 * t, lift, 0.5), radius: r },
            Pusher::Capsule {
                a: Vec3::new(-2.0, -0.2 + lift, -2.0 + t),
                b: Vec3::new(1.0, 0.1 + lift, -2.5 + t),
                radius: 0.3,
            },
        ];
        g.set_pushers(&pushers).unwrap();
        let s = g.step(dt).unwrap();
        worst = worst.max(s.volume.abs() / body_volume);
        peak_disp = peak_disp.max(g.heights().iter().fold(0.0f32, |m, u| m.max(u.abs())));
    }
    g.set_pushers(&[]).unwrap();
    g.step(dt).unwrap();
    worst = worst.max(g.volume().abs() / body_volume);
    eprintln!(
        "pushers: |volume| ≤ {worst:.2e} of the sphere's submerged volume \
         ({body_volume:.4} m³), peak |u| {peak_disp:.3} m"
    );
    assert!(peak_disp > 0.01, "the bodies moved water");
    assert!(worst < 1e-5);
    assert!(g.heights().iter().all(|u| u.is_finite()));
}

#[test]
fn capsule_chords_match_the_sphere_for_a_degenerate_axis() {
    let c = Vec3::new(0.3, -0.2, 0.1);
    let cap = Pusher::Capsule { a: c, b: c + Vec3::new(0.0, 0.0, 1e-3), radius: 0.5 };
    let sph = Pusher::Sphere { center: c, radius: 0.5 };
    let (a, b) = (cap.chord(0.5, 0.1).unwrap(), sph.chord(0.5, 0.1).unwrap());
    assert!((a.0 - b.0).abs() < 1e-4 && (a.1 - b.1).abs() < 1e-4, "{a:?} {b:?}");
    // A horizontal capsule along x: the chord is the cylinder's.
    let cap = Pusher::Capsule { a: Vec3::new(-1.0, 0.0, 0.0), b: Vec3::X, radius: 0.5 };
    let (y0, y1) = cap.chord(0.2, 0.3).unwrap();
    let half = (0.25f32 - 0.09).sqrt();
    assert!((y0 + half).abs() < 1e-6 && (y1 - half).abs() < 1e-6);
    // A vertical capsule: the whole axis plus the caps.
    let cap = Pusher::Capsule { a: Vec3::new(0.0, -1.0, 0.0), b: Vec3::Y, radius: 0.5 };
    let (y0, y1) = cap.chord(0.0, 0.0).unwrap();
    assert!((y0 + 1.5).abs() < 1e-6 && (y1 - 1.5).abs() < 1e-6);
    assert!(cap.chord(0.6, 0.0).is_none());
    assert!((cap.depth(0.0, 0.0) - 1.5).abs() < 1e-6);
}

#[test]
fn bad_input_is_refused_naming_the_field() {
    let d = WaveGridOptions::DEFAULT;
    let bad = |o: WaveGridOptions| name_of(WaveGrid::new(&o).unwrap_err());
    assert_eq!(bad(WaveGridOptions { cells: [0, 8], ..d }), "cells[0]");
    assert_eq!(bad(WaveGridOptions { cells: [8, 1], ..d }), "cells[1]");
    assert_eq!(bad(WaveGridOptions { spacing: f32::NAN, ..d }), "spacing");
    assert_eq!(bad(WaveGridOptions { spacing: -0.1, ..d }), "spacing");
    assert_eq!(bad(WaveGridOptions { speed: f32::NAN, ..d }), "speed");
    assert_eq!(bad(WaveGridOptions { speed: -1.0, ..d }), "speed");
    assert_eq!(bad(WaveGridOptions { damping: -0.1, ..d }), "damping");
    assert_eq!(bad(WaveGridOptions { origin: [f32::INFINITY, 0.0], ..d }), "origin");
    assert_eq!(
        bad(WaveGridOptions { boundary: Boundary::Absorbing { width: 0.0 }, ..d }),
        "boundary.width"
    );
    let big = WaveGrid::new(&WaveGridOptions { cells: [1 << 13, 1 << 12], ..d });
    assert!(matches!(big, Err(SimError::Limit(l)) if l.limit == "max_vertices"), "{big:?}");
    let huge = WaveGrid::new(&WaveGridOptions { cells: [usize::MAX, usize::MAX], ..d });
    assert!(matches!(huge, Err(SimError::Limit(_))));

    let mut g = WaveGrid::new(&d).unwrap();
    assert_eq!(name_of(g.disturb(0.0, 0.0, 0.0, 1.0).unwrap_err()), "radius");
    assert_eq!(name_of(g.disturb(0.0, 0.0, -1.0, 1.0).unwrap_err()), "radius");
    assert_eq!(name_of(g.disturb(f32::NAN, 0.0, 1.0, 1.0).unwrap_err()), "x");
    assert_eq!(name_of(g.disturb(0.0, 0.0, 1.0, f32::INFINITY).unwrap_err()), "impulse");
    let rain = Rain::DEFAULT;
    assert_eq!(name_of(g.set_rain(Some(Rain { radius: 0.0, ..rain })).unwrap_err()), "rain.radius");
    assert_eq!(name_of(g.set_rain(Some(Rain { rate: -1.0, ..rain })).unwrap_err()), "rain.rate");
    assert!(matches!(g.set_rain(Some(Rain { rate: 1e9, ..rain })), Err(SimError::Limit(_))));
    let nan = Pusher::Sphere { center: Vec3::new(f32::NAN, 0.0, 0.0), radius: 1.0 };
    assert_eq!(name_of(g.set_pushers(&[nan]).unwrap_err()), "pushers");
    let flat = Pusher::Capsule { a: Vec3::ZERO, b: Vec3::X, radius: 0.0 };
    assert_eq!(name_of(g.set_pushers(&[flat]).unwrap_err()), "pushers[].radius");
    let n = 128 * 128;
    assert_eq!(name_of(g.set_state(&[0.0; 3], &vec![0.0; n]).unwrap_err()), "heights");
    let mut h = vec![0.0; n];
    h[5] = f32::NAN;
    assert_eq!(name_of(g.set_state(&vec![0.0; n], &h).unwrap_err()), "velocities");
    assert!(matches!(ParameterError::Scalar { name: "x", expected: "", value: 0.0 }.name(), "x"));
}

#[test]
fn a_violent_run_stays_finite() {
    let mut g = grid([96, 96], 0.1, 0.0, Boundary::Absorbing { width: 0.5 });
    g.set_rain(Some(Rain { rate: 50.0, radius: 0.3, impulse: -MAX_IMPULSE, seed: 5 })).unwrap();
    for k in 0..60 {
        let t = k as f32 * 0.25;
        g.disturb(t.sin() * 3.0, t.cos() * 3.0, 2.0, MAX_IMPULSE).unwrap();
        g.set_pushers(&[
            Pusher::Sphere { center: Vec3::new(20.0 * t.sin(), -0.5, 0.0), radius: 2.0 },
            Pusher::Capsule {
                a: Vec3::new(-5.0, -3.0, -5.0),
                b: Vec3::new(5.0 * t.cos(), 1.0, 5.0),
                radius: 1.0,
            },
        ])
        .unwrap();
        let r = g.step(0.25).unwrap();
        assert!(r.volume.is_finite() && r.energy.is_finite());
    }
    assert!(g.heights().iter().chain(g.velocities()).all(|x| x.is_finite()));
    let mut m = super::super::WaterMesh::new(33, 33).unwrap();
    m.update(&g);
    assert!(m.mesh().positions.iter().all(|p| p.is_finite()));
    assert!(m.mesh().normals.iter().all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-4));
    eprintln!(
        "violent run: max |u| {:.3e}",
        g.heights().iter().fold(0.0f32, |a, u| a.max(u.abs()))
    );
}

#[test]
fn the_surface_interpolates_and_its_fast_grid_matches_the_pointwise_one() {
    let mut g = grid([40, 30], 0.1, 0.0, Boundary::Reflecting);
    let (a, b) = (0.3f32, -0.2f32);
    // A plane u = a·x + b·z + 1: bilinear interpolation is exact, and so are
    // central slopes away from the edges.
    let [nx, nz] = g.cells();
    let [x0, z0] = g.options().origin;
    let heights: Vec<f32> = (0..nx * nz)
        .map(|k| a * (x0 + (k % nx) as f32 * 0.1) + b * (z0 + (k / nx) as f32 * 0.1) + 1.0)
        .collect();
    g.set_state(&heights, &vec![0.0; nx * nz]).unwrap();
    let e = g.extent();
    let (x, z) = e.world(0.43, 0.61);
    let s = g.sample(x, z);
    let err = (s.position.y - (a * x + b * z + 1.0)).abs();
    let n_err = (s.normal() - Vec3::new(-a, 1.0, -b).normalize()).length();
    eprintln!("plane: height error {err:.2e}, normal error {n_err:.2e}");
    assert!(err < 1e-5 && n_err < 1e-5);
    // Partials agree with the tile convention (du × dv up).
    let p = g.partials(0.43, 0.61);
    assert!(p.du.cross(p.dv).y > 0.0);
    let us: Vec<f64> = (0..7).map(|k| f64::from(k) / 6.0).collect();
    let vs: Vec<f64> = (0..9).map(|k| f64::from(k) / 8.0).collect();
    g.disturb(0.3, 0.2, 0.6, 1.0).unwrap();
    g.step(0.1).unwrap();
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    g.sample_grid(&us, &vs, &mut pts, &mut nrm);
    let mut worst = 0.0f64;
    for (k, (&u, &v)) in us.iter().flat_map(|u| vs.iter().map(move |v| (u, v))).enumerate() {
        worst = worst.max((pts[k] - g.point(u, v)).length());
        worst = worst.max((nrm[k] - g.normal(u, v)).length());
    }
    eprintln!("sample_grid against point/normal: {worst:.2e}");
    assert!(worst < 1e-6);
}
