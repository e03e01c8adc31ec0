use super::*;
use crate::limits::Limits;
use crate::sim::water::WaterMesh;

fn opts(nx: usize, nz: usize, dx: f32) -> ShallowOptions {
    ShallowOptions { cells: [nx, nz], spacing: dx, ..ShallowOptions::DEFAULT }
}

fn eta(s: &ShallowWater) -> Vec<f64> {
    s.depth().iter().zip(s.bed()).map(|(h, b)| h + b).collect()
}

fn check_positive(s: &ShallowWater) {
    for (k, &h) in s.depth().iter().enumerate() {
        assert!(h >= 0.0 && h.is_finite(), "h[{k}] = {h}");
    }
    let (hu, hw) = s.momentum();
    assert!(hu.iter().chain(hw).all(|m| m.is_finite()), "non-finite momentum");
}

#[test]
fn lake_at_rest_over_a_bumpy_bed_with_islands_stays_at_rest() {
    let o = opts(48, 36, 0.1);
    let bed = |x: f64, z: f64| {
        0.15 * (1.7 * x).sin() * (2.3 * z).cos()
            + 0.35 * (-((x - 1.5).powi(2) + (z - 2.0).powi(2)) / 0.2).exp()
            + 0.05 * (x + z).cos()
    };
    let mut s = ShallowWater::from_fns(&o, bed, |_, _| 0.2).unwrap();
    let dry = s.depth().iter().filter(|&&h| h < 1e-6).count();
    eprintln!("lake at rest: {dry} dry cells of {}", 48 * 36);
    assert!(dry > 10 && dry < 48 * 36 / 2, "want islands, got {dry} dry cells");
    let e0 = eta(&s);
    let mut substeps = 0;
    for _ in 0..20 {
        substeps += s.step(0.05).unwrap().substeps;
    }
    let (hu, hw) = s.momentum();
    let m = hu.iter().chain(hw).fold(0.0_f64, |a, &m| a.max(m.abs()));
    let de = eta(&s).iter().zip(&e0).fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
    eprintln!(
        "lake at rest after {substeps} substeps (1 s): max |hu|,|hw| = {m:e}, max |Δη| = {de:e}"
    );
    assert!(substeps >= 50);
    assert!(m <= 1e-10, "momentum {m:e}");
    assert!(de <= 1e-12, "surface moved {de:e}");
}

fn ritter_l1(nx: usize, t_end: f64) -> f64 {
    let length = 10.0;
    let dx = length / nx as f64;
    let o = opts(nx, 1, dx as f32);
    let mut s =
        ShallowWater::from_fns(&o, |_, _| 0.0, |x, _| if x < 5.0 { 1.0 } else { 0.0 }).unwrap();
    let n = (t_end / 0.2).round() as usize;
    for _ in 0..n {
        s.step(0.2).unwrap();
    }
    assert!((s.time() - t_end).abs() < 1e-6, "time {}", s.time());
    let t_end = s.time();
    let g = f64::from(o.gravity);
    let dx = f64::from(o.spacing);
    s.depth()
        .iter()
        .enumerate()
        .map(|(i, &h)| {
            (h - ritter_dam_break((i as f64 + 0.5) * dx, t_end, 1.0, 5.0, g).0).abs() * dx
        })
        .sum()
}

#[test]
fn ritter_dam_break_error_shrinks_with_refinement() {
    let e: Vec<f64> = [100, 200, 400].iter().map(|&n| ritter_l1(n, 0.6)).collect();
    let p1 = (e[0] / e[1]).log2();
    let p2 = (e[1] / e[2]).log2();
    eprintln!("Ritter L1 errors at t = 0.6 s: {:?}; observed orders {p1:.3}, {p2:.3}", e);
    assert!(e[1] < e[0] && e[2] < e[1]);
    assert!(p1 > 0.5 && p2 > 0.5, "orders {p1}, {p2}");
    assert!(e[2] < 0.05, "error on 400 cells {}", e[2]);
}

#[test]
fn ritter_solution_is_continuous_and_conserves_mass() {
    let g = 9.81;
    let c0 = (g * 1.0_f64).sqrt();
    let t = 0.5;
    // Continuity at the two edges of the rarefaction.
    let a = ritter_dam_break(5.0 - c0 * t + 1e-9, t, 1.0, 5.0, g).0;
    let b = ritter_dam_break(5.0 + 2.0 * c0 * t - 1e-9, t, 1.0, 5.0, g).0;
    // The volume between x = 0 and 10 is the initial 5 m³ per metre.
    let n = 100_000;
    let v: f64 =
        (0..n).map(|i| ritter_dam_break((i as f64 + 0.5) * 1e-4, t, 1.0, 5.0, g).0 * 1e-4).sum();
    eprintln!("Ritter: h at the rarefaction's back {a}, at the front {b:e}, volume {v}");
    assert!((a - 1.0).abs() < 1e-8 && b < 1e-8);
    assert!((v - 5.0).abs() < 1e-6, "volume {v}");
    assert_eq!(ritter_dam_break(4.0, 0.0, 1.0, 5.0, g), (1.0, 0.0));
}

#[test]
fn volume_is_conserved_to_round_off_while_a_dam_break_reflects() {
    // A 1-D flume: the front runs over the dry bed, hits the far wall and
    // comes back; then a 2-D box with a bumpy bed.
    let o = opts(200, 1, 0.05);
    let mut s =
        ShallowWater::from_fns(&o, |x, _| 0.02 * x, |x, _| if x < 3.0 { 0.8 } else { -1.0 })
            .unwrap();
    let v0 = s.volume();
    let mut worst = 0.0_f64;
    let (mut at_wall, mut back) = (0.0_f64, 0.0_f64);
    for _ in 0..120 {
        let r = s.step(0.05).unwrap();
        worst = worst.max(((r.volume - v0) / v0).abs());
        check_positive(&s);
        at_wall = at_wall.max(s.depth()[199]);
        back = back.min(s.momentum().0.iter().sum::<f64>());
    }
    eprintln!(
        "flume: worst relative volume change {worst:e}; deepest at the far wall {at_wall:.3} m, \
         most negative total momentum {back:.3} m³/s"
    );
    assert!(at_wall > 0.1 && back < -0.01, "the flow did not reflect");
    assert!(worst <= 1e-12, "{worst:e}");

    let o = opts(40, 30, 0.1);
    let mut s = ShallowWater::from_fns(
        &o,
        |x, z| 0.1 * (2.0 * x).sin() * (1.5 * z).sin(),
        |x, z| if x < 1.0 && z < 1.0 { 1.0 } else { -1.0 },
    )
    .unwrap();
    let v0 = s.volume();
    let mut worst = 0.0_f64;
    let mut last =
        ShallowStep { substeps: 0, volume: 0.0, max_speed: 0.0, wet_cells: 0, breaking: 0 };
    for _ in 0..60 {
        last = s.step(0.05).unwrap();
        worst = worst.max(((last.volume - v0) / v0).abs());
        check_positive(&s);
    }
    eprintln!("box: worst relative volume change {worst:e}, wet {} of 1200", last.wet_cells);
    assert!(worst <= 1e-12, "{worst:e}");
    assert!(last.wet_cells > 600);
}

#[test]
fn a_wave_steepens_up_a_slope_and_travels_at_the_long_wave_speed() {
    // Depth 0.5 m flat for x < 20, then a 1:30 beach to the shore at 35 m.
    let (h, a, x0) = (0.5, 0.05, 10.0);
    let g = 9.81;
    let dx = 0.05;
    let o = ShallowOptions {
        boundary_x: [ShallowBoundary::Wall, ShallowBoundary::Open],
        ..opts(760, 1, dx as f32)
    };
    let bed = |x: f64| if x < 20.0 { -h } else { -h + (x - 20.0) / 30.0 };
    let k = (3.0 * a / (4.0 * h * h * h)).sqrt();
    let hump = |x: f64| a / (k * (x - x0)).cosh().powi(2);
    let mut s = ShallowWater::from_fns(&o, |x, _| bed(x), |x, _| hump(x)).unwrap();
    // A right-going simple wave: u = 2(√(g(h + η)) − √(g h)).
    for i in 0..400 {
        let d = s.h[i];
        if d > 0.0 {
            s.hu[i] = d * 2.0 * ((g * d).sqrt() - (g * h).sqrt());
        }
    }
    let centre = |s: &ShallowWater| {
        let (mut m, mut mx) = (0.0, 0.0);
        for i in 0..400 {
            let x = (i as f64 + 0.5) * dx;
            let e = s.h[i] + s.b[i];
            m += e;
            mx += e * x;
        }
        mx / m
    };
    let front_slope = |s: &ShallowWater| {
        let mut best = 0.0_f64;
        for i in 1..759 {
            if s.h[i] > 0.1 && s.h[i + 1] > 0.1 {
                let e1 = s.h[i + 1] + s.b[i + 1];
                let e0 = s.h[i] + s.b[i];
                best = best.max(-(e1 - e0) / dx);
            }
        }
        best
    };
    let crest = |s: &ShallowWater| {
        (0..760)
            .filter(|&i| s.h[i] > 0.1)
            .max_by(|&i, &j| (s.h[i] + s.b[i]).total_cmp(&(s.h[j] + s.b[j])))
            .unwrap()
    };
    let slope0 = front_slope(&s);
    let (c_start, t_start) = (centre(&s), s.time());
    let crest0 = crest(&s);
    for _ in 0..5 {
        s.step(0.2).unwrap();
    }
    let speed = (centre(&s) - c_start) / (s.time() - t_start);
    let crest_speed = (crest(&s) as f64 - crest0 as f64) * dx / s.time();
    let expected = (g * (h + a)).sqrt();
    let simple = 3.0 * (g * (h + a)).sqrt() - 2.0 * (g * h).sqrt();
    eprintln!(
        "wave on the flat: centroid speed {speed:.4} m/s vs √(g(h+a)) = {expected:.4} ({:.2} %); \
         crest {crest_speed:.4} m/s (simple-wave crest {simple:.4}, √(gh) = {:.4})",
        100.0 * (speed / expected - 1.0),
        (g * h).sqrt()
    );
    assert!((speed / expected - 1.0).abs() < 0.01, "speed {speed}");
    assert!(crest_speed > (g * h).sqrt() && crest_speed < simple * 1.02, "crest {crest_speed}");
    let mut steepest = slope0;
    let mut breaking = 0;
    for _ in 0..40 {
        let r = s.step(0.2).unwrap();
        breaking = breaking.max(r.breaking);
        check_positive(&s);
        steepest = steepest.max(front_slope(&s));
    }
    eprintln!("front slope: initial {slope0:.4}, steepest before the shore {steepest:.4}; most breaking cells {breaking}");
    assert!(steepest > 4.0 * slope0, "{steepest} vs {slope0}");
}

#[test]
fn the_wave_maker_makes_waves_of_its_period() {
    let (h, amp, period) = (0.5, 0.01, 2.0);
    let o = ShallowOptions {
        boundary_x: [ShallowBoundary::Wall, ShallowBoundary::Open],
        ..opts(400, 1, 0.05)
    };
    let mut s = ShallowWater::from_fns(&o, |_, _| -h, |_, _| 0.0).unwrap();
    s.set_wave_maker(Some(Box::new(move |t| amp * (std::f64::consts::TAU * t / period).sin())));
    let probe = 100; // x = 5.025 m
    let mut series = Vec::new();
    for _ in 0..240 {
        s.step(0.05).unwrap();
        series.push((s.time(), s.h[probe] + s.b[probe]));
    }
    let window: Vec<(f64, f64)> = series.into_iter().filter(|&(t, _)| t >= 4.0).collect();
    let mean = window.iter().map(|p| p.1).sum::<f64>() / window.len() as f64;
    let mut ups = Vec::new();
    for w in window.windows(2) {
        let (a, b) = (w[0].1 - mean, w[1].1 - mean);
        if a < 0.0 && b >= 0.0 {
            ups.push(w[0].0 + (w[1].0 - w[0].0) * (-a) / (b - a));
        }
    }
    let measured = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    let range = window.iter().fold((f64::MAX, f64::MIN), |r, p| (r.0.min(p.1), r.1.max(p.1)));
    eprintln!(
        "wave maker: {} up-crossings, period {measured:.4} s (expected {period}), wave height {:.4} m (paddle {})",
        ups.len(),
        range.1 - range.0,
        2.0 * amp
    );
    assert!(ups.len() >= 3);
    assert!((measured / period - 1.0).abs() < 0.02, "{measured}");
    assert!(range.1 - range.0 > amp, "no wave reached the probe");
}

#[test]
fn a_wall_of_water_onto_a_dry_bed_stays_finite_and_positive() {
    let o = opts(64, 64, 0.05);
    let mut s = ShallowWater::from_fns(
        &o,
        |x, z| 0.05 * (5.0 * x).sin() * (4.0 * z).cos() + 0.1 * x,
        |x, z| if x < 0.8 && z < 1.6 { 2.0 } else { -10.0 },
    )
    .unwrap();
    let v0 = s.volume();
    let mut most_breaking = 0;
    let mut worst = 0.0_f64;
    for _ in 0..40 {
        let r = s.step(1.0 / 30.0).unwrap();
        most_breaking = most_breaking.max(r.breaking);
        worst = worst.max(((r.volume - v0) / v0).abs());
        assert!(r.max_speed.is_finite());
        check_positive(&s);
    }
    let mut mesh = WaterMesh::new(65, 65).unwrap();
    mesh.update(&s);
    assert!(mesh.mesh().positions.iter().all(|p| p.is_finite()));
    assert!(mesh.mesh().normals.iter().all(|n| n.is_finite() && n.y > 0.0));
    eprintln!("violent run: most breaking cells {most_breaking}, worst volume change {worst:e}");
    assert!(most_breaking > 0);
    assert!(worst <= 1e-12);
}

#[test]
fn the_surface_interpolates_the_cells_and_faces_up() {
    let o = ShallowOptions { origin: [1.0, -2.0], ..opts(5, 4, 0.5) };
    let s = ShallowWater::from_fns(
        &o,
        |x, z| 0.1 * x - 0.2 * z - 1.0,
        |x, _| if x < 2.5 { 0.3 } else { -5.0 },
    )
    .unwrap();
    let e = s.extent();
    assert_eq!(e, Extent { x: [1.25, 3.25], z: [-1.75, -0.25] });
    // Corners are cell centres: η where wet, the bed where dry.
    let p = s.point(0.0, 0.0);
    assert!((p - DVec3::new(1.25, 0.3, -1.75)).length() < 1e-6, "{p}");
    let q = s.point(1.0, 1.0);
    let bed = 0.1 * 3.25 + 0.2 * 0.25 - 1.0;
    assert!((q - DVec3::new(3.25, bed, -0.25)).length() < 1e-6, "{q}");
    // Bilinear midway between two centres; partials by finite differences.
    let m = s.point(0.0, 0.125);
    assert!((m.y - 0.5 * (s.surface_height(0, 0) + s.surface_height(1, 0))).abs() < 1e-12);
    let pa = s.partials(0.4, 0.7);
    let eps = 1e-6;
    let du = (s.point(0.4 + eps, 0.7) - s.point(0.4 - eps, 0.7)) / (2.0 * eps);
    let dv = (s.point(0.4, 0.7 + eps) - s.point(0.4, 0.7 - eps)) / (2.0 * eps);
    eprintln!("partials {pa:?}, finite differences {du} {dv}");
    assert!((pa.du - du).length() < 1e-4 && (pa.dv - dv).length() < 1e-4);
    let n = s.normal(0.4, 0.7);
    assert!((n - pa.du.cross(pa.dv).normalize()).length() < 1e-9);
    // The fast grid matches point and normal.
    let (us, vs) = ([0.0, 0.3, 1.0], [0.0, 0.55, 0.9, 1.0]);
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    s.sample_grid(&us, &vs, &mut pts, &mut nrm);
    for (a, &u) in us.iter().enumerate() {
        for (b, &v) in vs.iter().enumerate() {
            assert!((pts[a * 4 + b] - s.point(u, v)).length() < 1e-12);
            assert!((nrm[a * 4 + b] - s.normal(u, v)).length() < 1e-12);
        }
    }
    // A flume (nz = 1) spans its one cell across z.
    let f = ShallowWater::from_fns(&opts(10, 1, 0.1), |_, _| 0.0, |_, _| 1.0).unwrap();
    assert_eq!(f.extent().z, [0.0, 0.1]);
    assert!((f.normal(0.5, 0.5) - DVec3::Y).length() < 1e-12);
}

#[test]
fn runs_are_deterministic_and_periodic_edges_conserve() {
    let o = ShallowOptions {
        boundary_x: [ShallowBoundary::Periodic; 2],
        boundary_z: [ShallowBoundary::Periodic; 2],
        friction: 0.02,
        ..opts(24, 20, 0.1)
    };
    let make = || {
        ShallowWater::from_fns(
            &o,
            |x, _| 0.05 * x.sin(),
            |x, z| 0.5 + 0.1 * (-(x - 1.0).powi(2) - (z - 1.0).powi(2)).exp(),
        )
        .unwrap()
    };
    let (mut a, mut b) = (make(), make());
    let v0 = a.volume();
    for _ in 0..10 {
        a.step(0.1).unwrap();
        b.step(0.1).unwrap();
    }
    assert_eq!(a.depth(), b.depth());
    assert_eq!(a.momentum(), b.momentum());
    let dv = ((a.volume() - v0) / v0).abs();
    eprintln!("periodic with friction: relative volume change {dv:e}");
    assert!(dv < 1e-12);
}

fn name_of(e: SimError) -> &'static str {
    match e {
        SimError::Parameter(p) => p.name(),
        other => panic!("expected a parameter error, got {other:?}"),
    }
}

#[test]
fn bad_input_is_refused_naming_the_field() {
    let o = opts(4, 2, 0.1);
    let bed = vec![0.0; 8];
    let depth = vec![1.0; 8];
    let err = |o: ShallowOptions| name_of(ShallowWater::new(&o, &bed, &depth).unwrap_err());
    assert_eq!(err(ShallowOptions { cells: [0, 2], ..o }), "cells");
    assert_eq!(err(ShallowOptions { cfl: 0.0, ..o }), "cfl");
    assert_eq!(err(ShallowOptions { cfl: 1.5, ..o }), "cfl");
    assert_eq!(err(ShallowOptions { cfl: f32::NAN, ..o }), "cfl");
    assert_eq!(err(ShallowOptions { spacing: -1.0, ..o }), "spacing");
    assert_eq!(err(ShallowOptions { gravity: 0.0, ..o }), "gravity");
    assert_eq!(err(ShallowOptions { dry_depth: f32::NAN, ..o }), "dry_depth");
    assert_eq!(err(ShallowOptions { friction: -0.1, ..o }), "friction");
    assert_eq!(err(ShallowOptions { origin: [f32::INFINITY, 0.0], ..o }), "origin");
    assert_eq!(
        err(ShallowOptions { boundary_x: [ShallowBoundary::Periodic, ShallowBoundary::Wall], ..o }),
        "boundary_x"
    );
    let mut nan_bed = bed.clone();
    nan_bed[3] = f64::NAN;
    assert_eq!(name_of(ShallowWater::new(&o, &nan_bed, &depth).unwrap_err()), "bed");
    let mut neg = depth.clone();
    neg[5] = -0.1;
    assert_eq!(name_of(ShallowWater::new(&o, &bed, &neg).unwrap_err()), "depth");
    assert_eq!(name_of(ShallowWater::new(&o, &bed[..7], &depth).unwrap_err()), "bed");
    assert_eq!(name_of(ShallowWater::new(&o, &bed, &depth[..3]).unwrap_err()), "depth");
    assert_eq!(
        name_of(ShallowWater::from_fns(&o, |_, _| 0.0, |_, _| f64::NAN).unwrap_err()),
        "surface"
    );
    let e = ShallowWater::new(&ShallowOptions { cells: [1 << 16, 1 << 16], ..o }, &[], &[])
        .unwrap_err();
    assert!(matches!(e, SimError::Limit(_)), "{e:?}");
    let mut s = ShallowWater::new(&o, &bed, &depth).unwrap();
    for dt in [0.0, -0.1, f32::NAN, f32::INFINITY, 1.0] {
        assert!(matches!(s.step(dt), Err(SimError::TimeStep { .. })), "dt {dt}");
    }
    // Too many substeps: refused before any is taken.
    let before = s.depth().to_vec();
    let r = Limits { max_substeps: 2, ..Limits::DEFAULT }.scope(|| s.step(0.25));
    eprintln!("substep limit: {r:?}");
    assert!(matches!(r, Err(SimError::Limit(_))));
    assert_eq!(s.depth(), &before[..]);
    assert_eq!(s.time(), 0.0);
}
