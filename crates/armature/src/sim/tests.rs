//! Tests of the simulation against closed forms, conservation laws and
//! invariants.

use super::*;
use crate::curve::arc;
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use crate::mesh::Mesh;
use crate::rng::SplitMix64;
use crate::surface::sphere;
use glam::{Affine3A, DVec3, Vec3};

const G: f32 = 9.81;

/// `c` with `2c·sinh(a/c) = s` (rope of length `s` between pins `2a` apart).
fn catenary_parameter(a: f64, s: f64) -> f64 {
    let (mut lo, mut hi) = (1e-3 * a, 1e3 * a);
    for _ in 0..200 {
        let c = 0.5 * (lo + hi);
        if 2.0 * c * (a / c).sinh() > s {
            lo = c;
        } else {
            hi = c;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn a_rope_between_two_pins_hangs_as_a_catenary() {
    // 100 inextensible links along a semicircle of radius a below two pins
    // 2a apart: the rope is π·a long and settles into y = c·cosh(x/c).
    let a = 0.5;
    let half_circle =
        arc(DVec3::ZERO, DVec3::X, DVec3::Y, a, std::f64::consts::PI, 2.0 * std::f64::consts::PI)
            .unwrap();
    let solver = SolverOptions::DEFAULT.with_substeps(100).with_damping(3.0);
    let options = RopeOptions::DEFAULT
        .with_segments(100)
        .with_bend(None)
        .with_pins(true, true)
        .with_solver(solver);
    let mut rope = Rope::from_curve(&half_circle, &options).unwrap();
    let x = rope.positions();
    assert!((x[0] - Vec3::new(-0.5, 0.0, 0.0)).length() < 1e-6, "{:?}", x[0]);
    assert!((x[100] - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-6, "{:?}", x[100]);
    let link = rope.solver().constraints()[0].rest;
    let length: f32 = rope.solver().constraints().iter().map(|c| c.rest).sum();
    assert!((f64::from(length) - std::f64::consts::PI * a).abs() < 1e-3, "{length}");
    for c in rope.solver().constraints() {
        assert!((c.rest - link).abs() < 1e-5 * link, "arc-length sampling: {} vs {link}", c.rest);
    }
    for _ in 0..360 {
        rope.step(1.0 / 60.0).unwrap();
    }
    let c = catenary_parameter(a, f64::from(length));
    let sag = c * ((a / c).cosh() - 1.0);
    let x = rope.positions();
    let measured = -f64::from(x[50].y);
    assert!(
        (measured - sag).abs() < 0.01 * sag,
        "sag {measured} vs catenary {sag} (c = {c}), strain {}",
        rope.solver().max_strain()
    );
    // The whole shape, not just the middle.
    for p in x {
        let y = c * ((f64::from(p.x) / c).cosh() - (a / c).cosh());
        // Near the pins the curve is steep, and a link's chord shows.
        assert!((f64::from(p.y) - y).abs() < 0.02 * sag, "at x = {}: {} vs {y}", p.x, p.y);
    }
}

/// Times of upward zero crossings of `signal`, sampled every `dt`.
fn upward_crossings(signal: &[f64], dt: f64) -> Vec<f64> {
    signal
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] < 0.0 && w[1] >= 0.0)
        .map(|(k, w)| (k as f64 + w[0] / (w[0] - w[1])) * dt)
        .collect()
}

/// The mean period from the first to the last crossing.
fn period(crossings: &[f64]) -> f64 {
    assert!(crossings.len() >= 3, "{crossings:?}");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

#[test]
fn a_pendulum_swings_with_period_two_pi_root_l_over_g() {
    let (l, theta) = (1.0f32, 0.05f32);
    let bob = Vec3::new(l * theta.sin(), -l * theta.cos(), 0.0);
    let particles = Particles::new(&[Vec3::ZERO, bob], &[0.0, 1.0]).unwrap();
    let mut constraints = Constraints::new();
    constraints.push(Constraint::distance(ConstraintKind::Stretch, 0, 1, l, 0.0));
    let mut solver = Solver::new(particles, constraints, &SolverOptions::DEFAULT).unwrap();
    let dt = 1.0 / 60.0;
    let mut xs = Vec::new();
    for _ in 0..(10.0 / dt) as usize {
        solver.step(dt).unwrap();
        xs.push(f64::from(solver.particles().positions()[1].x));
    }
    let t = period(&upward_crossings(&xs, f64::from(dt)));
    let expected = 2.0 * std::f64::consts::PI * (f64::from(l) / f64::from(G)).sqrt();
    assert!((t - expected).abs() < 0.02 * expected, "period {t} vs {expected}");
}

/// Bessel J0 by its power series (|x| < 4 here).
fn j0(x: f64) -> f64 {
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..40 {
        term *= -(x * x / 4.0) / (k * k) as f64;
        sum += term;
    }
    sum
}

#[test]
fn a_hanging_chain_swings_in_its_first_mode_with_period_5_226_root_l_over_g() {
    // Top pinned, released straight from a small tilt; the first mode's shape
    // is J0(2.4048·√(z/L)), z measured up from the free end.
    let (n, l, tilt) = (60usize, 1.0f64, 0.02f64);
    let points: Vec<Vec3> = (0..=n)
        .map(|k| {
            let s = l * k as f64 / n as f64;
            Vec3::new((s * tilt.sin()) as f32, (-s * tilt.cos()) as f32, 0.0)
        })
        .collect();
    let options = RopeOptions::DEFAULT.with_bend(None).with_solver(SolverOptions::DEFAULT);
    let mut rope = Rope::from_points(&points, &options).unwrap();
    let dt = 1.0 / 60.0;
    let shape: Vec<f64> =
        (0..=n).map(|k| j0(2.404_825_6 * ((l - l * k as f64 / n as f64) / l).sqrt())).collect();
    let mut q = Vec::new();
    for _ in 0..(12.0 / dt) as usize {
        rope.step(dt).unwrap();
        let p = rope.solver().particles();
        let modal: f64 = (1..=n)
            .map(|k| f64::from(p.positions()[k].x) * shape[k] / f64::from(p.inv_mass()[k]))
            .sum();
        q.push(modal);
    }
    let t = period(&upward_crossings(&q, f64::from(dt)));
    let expected = 4.0 * std::f64::consts::PI / 2.404_825_6 * (l / f64::from(G)).sqrt();
    assert!((t - expected).abs() < 0.02 * expected, "first-mode period {t} vs {expected}");
}

/// Peak warp/weft stretch, peak bias stretch and the ms per frame of a
/// 1 m × 1 m cloth hung by its two top corners for 3 s at 60 Hz.
fn hang(n: usize, fabric: Fabric, solver: SolverOptions, tethers: usize) -> (f32, f32, f64) {
    let options = ClothOptions::DEFAULT
        .with_grid(n, n)
        .with_fabric(fabric)
        .with_pins([GridIndex::new(0, 0), GridIndex::new(n - 1, 0)])
        .with_tethers(tethers)
        .with_solver(solver);
    // Horizontal at the start, pinned along its v = 0 edge's corners.
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Z, &options).unwrap();
    let (mut threads, mut bias) = (0.0f32, 0.0f32);
    let start = std::time::Instant::now();
    for _ in 0..180 {
        cloth.step(1.0 / 60.0).unwrap();
        let s = cloth.solver();
        threads = threads
            .max(s.max_stretch(ConstraintKind::Warp).unwrap())
            .max(s.max_stretch(ConstraintKind::Weft).unwrap());
        bias = bias.max(s.max_stretch(ConstraintKind::Bias).unwrap());
        assert!(cloth.positions().iter().all(|p| p.is_finite()));
    }
    (threads, bias, start.elapsed().as_secs_f64() * 1e3 / 180.0)
}

#[test]
fn a_64_by_64_cotton_cloth_stretches_its_threads_at_most_5_percent_at_the_default_substeps() {
    let (threads, bias, ms) = hang(64, Fabric::COTTON, ClothOptions::DEFAULT.solver, 2);
    println!(
        "64×64 cotton, {} substeps, tethers to both pins: peak warp/weft stretch {threads:.4}, bias {bias:.4}, {ms:.2} ms/frame (test profile, stretch measured every frame)",
        ClothOptions::DEFAULT.solver.substeps
    );
    assert!(threads <= 1.05, "peak warp/weft stretch {threads}");
}

#[test]
fn a_trellis_shears_along_its_bias_more_than_it_stretches_along_its_threads() {
    let (threads, bias, _) = hang(24, Fabric::TRELLIS, ClothOptions::DEFAULT.solver, 0);
    assert!(bias > threads, "bias {bias} vs warp/weft {threads}");
    let (threads_c, bias_c, _) = hang(24, Fabric::COTTON, ClothOptions::DEFAULT.solver, 0);
    assert!(bias - 1.0 > 2.0 * (bias_c - 1.0), "trellis bias {bias} vs cotton {bias_c}");
    println!(
        "24×24 trellis: threads {threads}, bias {bias}; cotton: threads {threads_c}, bias {bias_c}"
    );
}

/// A closed chain of 32 particles spinning at 1 rev/s with random kicks, its
/// links and skip-one braces of compliance `alpha` and `10·alpha`, no gravity.
fn spinning_ring(alpha: f32, kick: f32, damping: f32) -> Solver {
    let n = 32;
    let mut rng = SplitMix64::new(9);
    let points: Vec<Vec3> = (0..n)
        .map(|k| {
            let t = k as f32 / n as f32 * std::f32::consts::TAU;
            Vec3::new(0.5 * t.cos(), 0.5 * t.sin(), 0.0)
        })
        .collect();
    let particles = Particles::uniform(&points, 0.01).unwrap();
    let mut cs = Constraints::new();
    for k in 0..n {
        let j = (k + 1) % n;
        let rest = points[k].distance(points[j]);
        cs.push(Constraint::distance(ConstraintKind::Stretch, k as u32, j as u32, rest, alpha));
        let j2 = (k + 2) % n;
        cs.push(Constraint::distance(
            ConstraintKind::Bend,
            k as u32,
            j2 as u32,
            points[k].distance(points[j2]),
            alpha * 10.0,
        ));
    }
    let mut s = Solver::new(
        particles,
        cs,
        &SolverOptions::DEFAULT.with_gravity(Vec3::ZERO).with_damping(damping),
    )
    .unwrap();
    for k in 0..n {
        let v = Vec3::Z.cross(points[k]) * std::f32::consts::TAU
            + Vec3::new(rng.f32_in(-kick, kick), rng.f32_in(-kick, kick), rng.f32_in(-kick, kick));
        s.set_velocity(k, v).unwrap();
    }
    s
}

#[test]
fn without_gravity_damping_or_forces_energy_never_grows() {
    for alpha in [0.0, 1e-3, 1e-1] {
        let mut ring = spinning_ring(alpha, 0.3, 0.0);
        let e0 = ring.energy().total();
        let mut last = e0;
        for k in 0..600 {
            let e = ring.step(1.0 / 60.0).unwrap().energy.total();
            assert!(e <= last * (1.0 + 1e-7), "alpha {alpha}, step {k}: energy {e} after {last}");
            last = e;
        }
        assert!(last > 0.3 * e0, "alpha {alpha}: {last} of {e0}");
        println!("spinning ring, α = {alpha}: energy {e0:.4} J → {last:.4} J over 10 s (numerical dissipation of one-iteration substeps)");
    }
}

#[test]
fn with_damping_energy_decreases_every_step() {
    let mut ring = spinning_ring(1e-3, 0.3, 0.5);
    let mut last = ring.energy().total();
    for k in 0..600 {
        let e = ring.step(1.0 / 60.0).unwrap().energy.total();
        assert!(e < last, "step {k}: energy {e} after {last}");
        last = e;
    }
}

#[test]
fn skin_pushed_off_its_surface_slides_back_and_follows_it() {
    let ball = sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let solver = SkinOptions::DEFAULT.solver.with_gravity(Vec3::ZERO);
    let options = SkinOptions::DEFAULT.with_grid(16, 16).with_solver(solver);
    let mut skin = Skin::from_surface(&ball, &options).unwrap();
    assert!(skin.max_distance_to_targets() < 1e-6);
    let mut rng = SplitMix64::new(11);
    let n = skin.solver().particles().len();
    for i in 0..n {
        let p = skin.solver().particles().positions()[i];
        let push = p.normalize_or_zero() * rng.f32_in(0.0, 0.3);
        skin.cloth_mut().solver_mut().set_position(i, p + push).unwrap();
    }
    assert!(skin.max_distance_to_targets() > 0.2);
    for _ in 0..360 {
        skin.step(1.0 / 60.0).unwrap();
    }
    let d = skin.max_distance_to_targets();
    assert!(d < 1e-3, "after 6 s the skin is {d} m from its surface");
    // The surface moves: the skin follows.
    skin.transform_targets(&Affine3A::from_translation(Vec3::new(0.0, 0.5, 0.0)));
    for _ in 0..360 {
        skin.step(1.0 / 60.0).unwrap();
    }
    let d = skin.max_distance_to_targets();
    assert!(d < 1e-3, "after following, {d} m");
    let moved = sphere(DVec3::new(0.0, 0.0, 0.25), DVec3::Z, 1.0).unwrap();
    skin.update_targets(&moved).unwrap();
    assert!(skin.max_distance_to_targets() > 0.25);
    for _ in 0..360 {
        skin.step(1.0 / 60.0).unwrap();
    }
    assert!(skin.max_distance_to_targets() < 1e-3);
}

#[test]
fn a_drag_never_exceeds_its_force_cap_and_cannot_tear_the_cloth() {
    let options = ClothOptions::DEFAULT
        .with_grid(16, 16)
        .with_mass(Mass::Density(0.2))
        .with_pins([GridIndex::new(0, 15), GridIndex::new(15, 15)])
        .with_tethers(2);
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X * 0.5, Vec3::Y * 0.5, &options).unwrap();
    let corner = cloth.index(GridIndex::new(15, 0)).unwrap();
    let f_max = 0.5;
    let mut drag = DragHandle::new(corner, Vec3::new(0.5, 0.0, 0.0), 200.0, f_max).unwrap();
    let mut peak_threads = 0.0f32;
    for frame in 0..240 {
        // The cursor runs out to 10 m away over the first second, then stays.
        let s = (frame as f32 / 60.0).min(1.0);
        drag.move_to(Vec3::new(0.5, 0.0, 10.0 * s)).unwrap();
        let report = cloth.step_with(1.0 / 60.0, &mut [&mut drag]).unwrap();
        assert!(report.energy.total().is_finite());
        assert!(cloth.positions().iter().all(|p| p.is_finite()), "NaN at frame {frame}");
        let s = cloth.solver();
        peak_threads = peak_threads
            .max(s.max_stretch(ConstraintKind::Warp).unwrap())
            .max(s.max_stretch(ConstraintKind::Weft).unwrap());
    }
    assert!(drag.applications() >= 240 * 16);
    assert!(drag.peak_force() <= f_max * (1.0 + 1e-6), "peak {} > {f_max}", drag.peak_force());
    assert!(drag.peak_force() >= f_max * 0.999, "the cap was reached: {}", drag.peak_force());
    assert!(peak_threads <= 1.10, "warp/weft stretched to {peak_threads}");
    drag.release();
    let before = cloth.positions()[corner];
    cloth.step_with(1.0 / 60.0, &mut [&mut drag]).unwrap();
    assert_eq!(drag.last_force(), Vec3::ZERO);
    assert!(cloth.positions()[corner].is_finite() && before.is_finite());
}

#[test]
fn a_hundred_thousand_random_steps_stay_finite() {
    let options = ClothOptions::DEFAULT
        .with_grid(4, 4)
        .with_pins([GridIndex::new(0, 3)])
        .with_solver(SolverOptions::DEFAULT.with_substeps(1));
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X * 0.3, Vec3::Y * 0.3, &options).unwrap();
    let mut wind = cloth.wind(WindField::Constant(Vec3::ZERO), &WindOptions::DEFAULT).unwrap();
    let mut drag = DragHandle::new(0, Vec3::ZERO, 10.0, 1.0).unwrap();
    let mut rng = SplitMix64::new(2024);
    let mut substeps = 0u64;
    for step in 0..100_000 {
        if rng.chance(0.01) {
            let (p, cursor) = (rng.usize_below(16), rng.f32_in(-20.0, 20.0));
            drag =
                DragHandle::new(p, Vec3::splat(cursor), rng.f32_in(0.0, 1e4), rng.f32_in(0.0, 5.0))
                    .unwrap();
            if rng.chance(0.3) {
                drag.release();
            }
        }
        if rng.chance(0.01) {
            let mean =
                Vec3::new(rng.f32_in(-30.0, 30.0), rng.f32_in(-5.0, 5.0), rng.f32_in(-30.0, 30.0));
            let field = if rng.chance(0.5) {
                WindField::Constant(mean)
            } else {
                WindField::Gusting(Gusts {
                    mean,
                    gust: Vec3::splat(rng.f32_in(0.0, 20.0)),
                    period: rng.f32_in(0.05, 2.0),
                    seed: rng.next_u64(),
                })
            };
            wind.set_field(field).unwrap();
        }
        let dt = if rng.chance(0.05) {
            rng.f32_in(1e-6, MAX_TIME_STEP)
        } else {
            rng.f32_in(1e-4, 1.0 / 60.0)
        };
        let report = cloth.step_with(dt, &mut [&mut drag, &mut wind]).unwrap();
        substeps += u64::from(report.substeps);
        assert!(
            cloth.positions().iter().all(|p| p.is_finite()) && report.energy.total().is_finite(),
            "step {step}: dt {dt}"
        );
    }
    assert!(substeps > 100_000);
}

#[test]
fn bad_input_gives_typed_errors_naming_the_value() {
    let two = [Vec3::ZERO, Vec3::X];
    // Particles.
    assert_eq!(
        Particles::new(&two, &[1.0, -1.0]).unwrap_err(),
        SimError::Mass { index: 1, value: -1.0 }
    );
    assert!(matches!(Particles::new(&two, &[f32::NAN, 1.0]), Err(SimError::Mass { index: 0, .. })));
    assert!(matches!(
        Particles::new(&two, &[1.0, f32::INFINITY]),
        Err(SimError::Mass { index: 1, .. })
    ));
    let nan = [Vec3::ZERO, Vec3::new(0.0, f32::NAN, 0.0)];
    let e = Particles::new(&nan, &[1.0, 1.0]).unwrap_err();
    assert!(matches!(e, SimError::NotFinite { field: "positions", index: 1, .. }), "{e}");
    assert_eq!(
        Particles::new(&two, &[1.0]).unwrap_err(),
        SimError::Count { field: "masses", expected: 2, got: 1 }
    );
    let e = Limits { max_particles: 1, ..Limits::DEFAULT }.scope(|| Particles::uniform(&two, 1.0));
    assert!(matches!(e, Err(SimError::Limit(l)) if l.limit == "max_particles"));
    // Constraints.
    let p = || Particles::uniform(&two, 1.0).unwrap();
    let with = |c: Constraint| {
        let mut cs = Constraints::new();
        cs.push(c);
        Solver::new(p(), cs, &SolverOptions::DEFAULT).map(|_| ())
    };
    use ConstraintKind::{Stretch, Tether};
    assert_eq!(
        with(Constraint::distance(Stretch, 0, 1, 0.0, 0.0)).unwrap_err(),
        SimError::RestLength { constraint: 0, expected: "positive and finite", value: 0.0 }
    );
    assert!(matches!(
        with(Constraint::distance(Stretch, 0, 1, f32::NAN, 0.0)),
        Err(SimError::RestLength { .. })
    ));
    assert_eq!(
        with(Constraint::distance(Tether, 0, 1, 1.0, -1.0)).unwrap_err(),
        SimError::Compliance { constraint: 0, value: -1.0 }
    );
    assert_eq!(
        with(Constraint::distance(Stretch, 1, 1, 1.0, 0.0)).unwrap_err(),
        SimError::SameParticle { constraint: 0, particle: 1 }
    );
    let e = with(Constraint::distance(Stretch, 0, 5, 1.0, 0.0)).unwrap_err();
    assert_eq!(e.to_string(), "constraints[0].j = 5 is out of range for 2 particles");
    let mut cs = Constraints::new();
    cs.attach(0, Vec3::INFINITY, 0.0, 0.0);
    let e = Solver::new(p(), cs, &SolverOptions::DEFAULT).unwrap_err();
    assert!(matches!(e, SimError::NotFinite { field: "targets", index: 0, .. }), "{e}");
    let mut cs = Constraints::new();
    cs.push(Constraint::distance(ConstraintKind::Attach, 0, 3, 0.0, 0.0));
    let e = Solver::new(p(), cs, &SolverOptions::DEFAULT).unwrap_err();
    assert_eq!(e.to_string(), "constraints[0].j = 3 is out of range for 0 targets");
    // Zero-length attachments are fine.
    let mut cs = Constraints::new();
    cs.attach(0, Vec3::ONE, 0.0, 0.0);
    let mut solver = Solver::new(p(), cs, &SolverOptions::DEFAULT).unwrap();
    // Time steps.
    for dt in [f32::NAN, f32::INFINITY, 0.0, -0.01, 0.26] {
        let e = solver.step(dt).unwrap_err();
        assert!(
            matches!(e, SimError::TimeStep { dt: d, max } if d.to_bits() == dt.to_bits() && max == MAX_TIME_STEP),
            "{e}"
        );
    }
    assert!(solver.step(0.25).is_ok());
    let e = Limits { max_substeps: 10, ..Limits::DEFAULT }.scope(|| solver.step(0.2));
    assert!(matches!(e, Err(SimError::Limit(l)) if l.limit == "max_substeps" && l.value == 48));
    // Solver options.
    let bad = |o: SolverOptions| o.validate().unwrap_err().to_string();
    assert_eq!(bad(SolverOptions::DEFAULT.with_substeps(0)), "substeps must be at least 1, got 0");
    assert!(bad(SolverOptions::DEFAULT.with_damping(-1.0)).starts_with("damping must be"));
    assert!(bad(SolverOptions::DEFAULT.with_max_substep(0.0)).starts_with("max_substep"));
    assert!(bad(SolverOptions::DEFAULT.with_constraint_damping(f32::NAN))
        .starts_with("constraint_damping"));
    assert!(bad(SolverOptions::DEFAULT.with_max_speed(0.0)).starts_with("max_speed"));
    assert!(bad(SolverOptions::DEFAULT.with_gravity(Vec3::NAN)).starts_with("gravity"));
    // Setters.
    assert!(matches!(
        solver.set_position(2, Vec3::ZERO),
        Err(SimError::IndexOutOfRange { index: 2, count: 2, .. })
    ));
    assert!(matches!(
        solver.set_velocity(0, Vec3::NAN),
        Err(SimError::NotFinite { field: "velocities", .. })
    ));
    assert_eq!(solver.set_mass(1, -2.0).unwrap_err(), SimError::Mass { index: 1, value: -2.0 });
    assert!(matches!(
        solver.move_pinned(0, Vec3::ONE),
        Err(SimError::Parameter(ParameterError::Count { name: "particle", .. }))
    ));
    assert!(matches!(solver.set_targets(&[]), Err(SimError::Count { field: "targets", .. })));
    // Cloth.
    let pins = ClothOptions::DEFAULT
        .with_grid(4, 3)
        .with_pins([GridIndex::new(1, 1), GridIndex::new(2, 3)]);
    let e = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Y, &pins).unwrap_err();
    assert_eq!(e.to_string(), "pins[1].v = 3 is out of range for 3 grid rows (nv)");
    let e = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Y, &ClothOptions::DEFAULT.with_grid(1, 5))
        .unwrap_err();
    assert_eq!(e.to_string(), "nu must be at least 2, got 1");
    let e =
        Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::X * 2.0, &ClothOptions::DEFAULT).unwrap_err();
    assert!(e.to_string().starts_with("edge_v must be non-zero and not parallel to edge_u"), "{e}");
    let e = Cloth::rectangle(
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        &ClothOptions::DEFAULT.with_fabric(Fabric::new(0.0, -1.0, 0.0, 0.0)),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "fabric.weft must be non-negative and finite, got -1");
    let e = Cloth::rectangle(
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        &ClothOptions::DEFAULT.with_mass(Mass::Total(0.0)),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "mass.total must be positive and finite, got 0");
    let e = Limits { max_particles: 100, ..Limits::DEFAULT }
        .scope(|| Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Y, &ClothOptions::DEFAULT));
    assert!(matches!(e, Err(SimError::Limit(l)) if l.limit == "max_particles" && l.value == 1024));
    let mut cloth =
        Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Y, &ClothOptions::DEFAULT.with_grid(3, 3))
            .unwrap();
    assert!(matches!(
        cloth.pin(GridIndex::new(3, 0)),
        Err(SimError::IndexOutOfRange { index: 3, count: 3, .. })
    ));
    // Skin, rope, hair.
    let ball = sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let e =
        Skin::from_surface(&ball, &SkinOptions::DEFAULT.with_attach_compliance(-1.0)).unwrap_err();
    assert_eq!(e.to_string(), "attach_compliance must be non-negative and finite, got -1");
    let e = Rope::from_points(&[Vec3::ZERO, Vec3::ZERO], &RopeOptions::DEFAULT).unwrap_err();
    assert!(matches!(e, SimError::RestLength { constraint: 0, value: 0.0, .. }), "{e}");
    let e = Rope::from_points(&[Vec3::ZERO], &RopeOptions::DEFAULT).unwrap_err();
    assert_eq!(e.to_string(), "points must be at least 2, got 1");
    let e = Rope::from_points(&two, &RopeOptions::DEFAULT.with_mass(f32::NAN)).unwrap_err();
    assert_eq!(e.to_string(), "mass must be positive and finite, got NaN");
    let e = Rope::from_points(&two, &RopeOptions::DEFAULT.with_stretch(-1.0)).unwrap_err();
    assert_eq!(e.to_string(), "stretch must be non-negative and finite, got -1");
    let e = Hair::grow(&ball, &[[2.0, 0.5]], &HairOptions::DEFAULT).unwrap_err();
    assert!(e.to_string().starts_with("roots must be (u, v) inside the surface's domain"), "{e}");
    let e = Hair::grow(&ball, &[[0.5, 0.5]], &HairOptions::DEFAULT.with_length(0.0)).unwrap_err();
    assert_eq!(e.to_string(), "length must be positive and finite, got 0");
    // Drag and wind.
    let e = DragHandle::new(0, Vec3::ZERO, 1.0, -1.0).unwrap_err();
    assert_eq!(e.to_string(), "max_force must be non-negative and finite, got -1");
    assert!(matches!(
        DragHandle::new(0, Vec3::NAN, 1.0, 1.0),
        Err(SimError::NotFinite { field: "cursor", .. })
    ));
    let e =
        Wind::new(&[0, 1, 7], 3, WindField::Constant(Vec3::X), &WindOptions::DEFAULT).unwrap_err();
    assert_eq!(e.to_string(), "indices[2] = 7 is out of range for 3 particles");
    let e = Wind::new(&[0, 1], 3, WindField::Constant(Vec3::X), &WindOptions::DEFAULT).unwrap_err();
    assert_eq!(e.to_string(), "indices must be a multiple of 3, got 2");
    let e = Wind::new(&[], 3, WindField::Constant(Vec3::NAN), &WindOptions::DEFAULT).unwrap_err();
    assert!(e.to_string().starts_with("wind must be finite"), "{e}");
    let gust = Gusts { mean: Vec3::ZERO, gust: Vec3::ONE, period: 0.0, seed: 1 };
    let e = Wind::new(&[], 3, WindField::Gusting(gust), &WindOptions::DEFAULT).unwrap_err();
    assert_eq!(e.to_string(), "gusts.period must be positive and finite, got 0");
    let e = Wind::new(&[], 3, WindField::Constant(Vec3::X), &WindOptions::DEFAULT.with_drag(-1.0))
        .unwrap_err();
    assert_eq!(e.to_string(), "drag must be non-negative and finite, got -1");
}

#[test]
fn wind_pushes_along_the_normal_with_area_times_speed_squared_and_gusts_are_smooth_and_seeded() {
    let wind = Wind::new(
        &[0, 1, 2],
        3,
        WindField::Constant(Vec3::ZERO),
        &WindOptions::DEFAULT.with_lift(0.0),
    )
    .unwrap();
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y]; // area 1/2, normal +z
    let still = [Vec3::ZERO; 3];
    // Air blowing at −z onto the face: drag ½ρ·C_D·A·|v|² along −z.
    let f = wind.triangle_force(tri, still, Vec3::new(0.0, 0.0, -4.0));
    let expected = 0.5 * 1.225 * 1.0 * 0.5 * 16.0;
    assert!((f - Vec3::new(0.0, 0.0, -expected)).length() < 1e-5 * expected, "{f}");
    // Twice the area, twice the speed: 8× the force; edge-on flow: none.
    let big = tri.map(|p| p * 2.0_f32.sqrt());
    let f2 = wind.triangle_force(big, still, Vec3::new(0.0, 0.0, -8.0));
    assert!((f2.length() / f.length() - 8.0).abs() < 1e-4, "{f2} vs {f}");
    assert!(wind.triangle_force(tri, still, Vec3::new(3.0, 0.0, 0.0)).length() < 1e-6);
    // A plate moving with the air feels nothing.
    let moving = [Vec3::ONE; 3];
    assert_eq!(wind.triangle_force(tri, moving, Vec3::ONE), Vec3::ZERO);
    // Gusts: seeded, continuous, within mean ± gust.
    let g = |seed| {
        WindField::Gusting(Gusts {
            mean: Vec3::X * 5.0,
            gust: Vec3::new(3.0, 1.0, 2.0),
            period: 0.5,
            seed,
        })
    };
    let (a, b) = (g(1), g(2));
    assert_eq!(a.velocity(1.234), g(1).velocity(1.234));
    assert_ne!(a.velocity(1.234), b.velocity(1.234));
    let mut max_jump = 0.0f32;
    for k in 0..4000 {
        let t = k as f64 * 1e-3;
        let v = a.velocity(t);
        assert!(
            (v - Vec3::X * 5.0).abs().cmple(Vec3::new(3.0, 1.0, 2.0) + 1e-5).all(),
            "{v} at {t}"
        );
        max_jump = max_jump.max((a.velocity(t + 1e-3) - v).length());
    }
    // C¹ value noise: |dv/dt| ≤ 1.5·(2·gust)/period, so a 1 ms step moves < 0.02 m/s.
    assert!(max_jump < 0.022, "largest change over 1 ms: {max_jump}");
}

#[test]
fn write_mesh_keeps_topology_and_allocations_and_gives_unit_normals() {
    let options = ClothOptions::DEFAULT.with_grid(6, 5).with_pins([GridIndex::new(0, 4)]);
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Y, &options).unwrap();
    let mut mesh = Mesh::new();
    cloth.write_mesh(&mut mesh);
    mesh.validate().unwrap();
    assert_eq!((mesh.vertex_count(), mesh.indices.len()), (30, 5 * 4 * 6));
    // The flat rectangle's normals are +z, as X × Y.
    assert!(mesh.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    assert_eq!(mesh.uvs[29], glam::Vec2::ONE);
    let pointers =
        (mesh.positions.as_ptr(), mesh.normals.as_ptr(), mesh.indices.as_ptr(), mesh.uvs.as_ptr());
    let indices = mesh.indices.clone();
    for _ in 0..20 {
        cloth.step(1.0 / 60.0).unwrap();
        cloth.write_mesh(&mut mesh);
    }
    assert_eq!(
        pointers,
        (mesh.positions.as_ptr(), mesh.normals.as_ptr(), mesh.indices.as_ptr(), mesh.uvs.as_ptr())
    );
    assert_eq!(mesh.indices, indices);
    assert_eq!(mesh.positions, cloth.positions());
    assert!(mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
}

#[test]
fn parallel_and_serial_colours_give_the_same_cloth() {
    let run = |parallel: bool| {
        let solver = ClothOptions::DEFAULT.solver.with_parallel(parallel);
        let options = ClothOptions::DEFAULT
            .with_grid(48, 48)
            .with_pins([GridIndex::new(0, 0), GridIndex::new(47, 0)])
            .with_solver(solver);
        let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Z, &options).unwrap();
        for _ in 0..10 {
            cloth.step(1.0 / 60.0).unwrap();
        }
        cloth.positions().to_vec()
    };
    assert_eq!(run(false), run(true));
}

#[test]
fn hair_roots_follow_their_surface_and_pinned_moves_are_smooth() {
    let head = sphere(DVec3::ZERO, DVec3::Z, 0.1).unwrap();
    let roots = [[0.0, 0.5], [0.25, 0.5], [0.5, 0.5], [0.75, 0.5]];
    let mut hair = Hair::grow(&head, &roots, &HairOptions::DEFAULT).unwrap();
    let tip_before = hair.strand(0)[8];
    assert!((hair.strand(0)[0].length() - 0.1).abs() < 1e-6);
    assert!((tip_before.length() - 0.2).abs() < 1e-5, "grown along the normal: {tip_before}");
    // The head glides 0.3 m along x over one second, then rests.
    let head_at = |frame: usize| {
        let x = 0.3 * (frame as f64 / 60.0).min(1.0);
        sphere(DVec3::new(x, 0.0, 0.0), DVec3::Z, 0.1).unwrap()
    };
    for frame in 1..=120 {
        hair.follow(&head_at(frame)).unwrap();
        hair.step(1.0 / 60.0).unwrap();
        let links = hair.solver().max_stretch(ConstraintKind::Stretch).unwrap();
        assert!(links < 1.05, "frame {frame}: links stretched to {links}");
    }
    let moved = head_at(120);
    for (k, r) in roots.iter().enumerate() {
        let root = hair.strand(k)[0];
        let want = moved.point(r[0], r[1]).as_vec3();
        assert!(root.distance(want) < 1e-6, "strand {k}: {root} vs {want}");
    }
    assert!(hair.strand(0)[8].x > 0.2, "the strand came along: {}", hair.strand(0)[8]);
    assert!(hair.strand(9).is_empty());
}

/// Drop a horizontal `n × n` cloth of side `size` at height `y` onto
/// `collider` for 2 s; the closest any particle came to it at the end of any
/// frame.
fn drape(
    collider: collider::Collider,
    size: f32,
    y: f32,
    n: usize,
    thickness: f32,
) -> (f32, usize) {
    let solver = ClothOptions::DEFAULT.solver.with_collision_thickness(thickness);
    let options = ClothOptions::DEFAULT.with_grid(n, n).with_solver(solver);
    let origin = Vec3::new(-0.5 * size, y, 0.5 * size);
    let mut cloth = Cloth::rectangle(origin, Vec3::X * size, Vec3::NEG_Z * size, &options).unwrap();
    cloth.solver_mut().set_colliders(vec![collider]);
    let (mut closest, mut contacts) = (f32::INFINITY, 0);
    for _ in 0..120 {
        let report = cloth.step(1.0 / 60.0).unwrap();
        contacts += report.contacts;
        let c = &cloth.solver().colliders()[0];
        for p in cloth.positions() {
            assert!(p.is_finite());
            closest = closest.min(c.signed_distance(*p));
        }
    }
    (closest, contacts)
}

#[test]
fn cloth_drapes_over_a_sphere_and_a_tessellated_torus_without_coming_closer_than_its_thickness() {
    let thickness = 0.01;
    let ball = collider::Collider::sphere(Vec3::ZERO, 0.5).unwrap();
    let (closest, contacts) = drape(ball, 1.6, 0.6, 24, thickness);
    assert!(contacts > 1000, "the cloth lay on the ball: {contacts} contacts");
    assert!(closest >= thickness - 1e-4, "a particle came within {closest} of the sphere");
    let torus = crate::surface::torus(DVec3::ZERO, DVec3::Y, 1.0, 0.3).unwrap();
    let mut mesh = Mesh::new();
    crate::mesh::tessellate(&torus, &crate::mesh::TessellationOptions::uniform(48, 24), &mut mesh)
        .unwrap();
    let bvh = std::sync::Arc::new(crate::mesh::MeshBvh::new(&mesh).unwrap());
    let (closest, contacts) = drape(collider::Collider::mesh(bvh), 3.0, 0.4, 24, thickness);
    assert!(contacts > 1000, "the cloth lay on the torus: {contacts} contacts");
    assert!(closest >= thickness - 1e-4, "a particle came within {closest} of the torus mesh");
    println!("drapes: closest approach {closest} m at thickness {thickness} m");
}

/// The box `[-half, half]` as 12 outward-wound triangles.
fn box_mesh(half: Vec3) -> Mesh {
    let corner = |i: u32| {
        let s = |bit: u32| if i & bit != 0 { 1.0 } else { -1.0 };
        half * Vec3::new(s(1), s(2), s(4))
    };
    let mut mesh = Mesh::new();
    mesh.positions = (0..8).map(corner).collect();
    for [a, b, c, d] in
        [[0, 2, 6, 4], [1, 3, 7, 5], [0, 1, 5, 4], [2, 3, 7, 6], [0, 1, 3, 2], [4, 5, 7, 6]]
    {
        for t in [[a, b, c], [a, c, d]] {
            let [p, q, r] = t.map(corner);
            let outward = (q - p).cross(r - p).dot(p + q + r) > 0.0;
            mesh.indices.extend(if outward { t } else { [t[0], t[2], t[1]] });
        }
    }
    mesh
}

#[test]
fn a_particle_at_50_m_per_s_does_not_pass_a_1_cm_plate() {
    let plate = box_mesh(Vec3::new(0.5, 0.005, 0.5));
    let bvh = std::sync::Arc::new(crate::mesh::MeshBvh::new(&plate).unwrap());
    let solver_options =
        SolverOptions::DEFAULT.with_gravity(Vec3::ZERO).with_collision_thickness(0.002);
    for (start, v) in [(0.5f32, -50.0f32), (-0.5, 50.0)] {
        let particles = Particles::uniform(&[Vec3::new(0.1, start, -0.2)], 0.01).unwrap();
        let mut solver = Solver::new(particles, Constraints::new(), &solver_options).unwrap();
        solver.set_colliders(vec![collider::Collider::mesh(bvh.clone())]);
        solver.set_velocity(0, Vec3::new(0.0, v, 0.0)).unwrap();
        let substep_travel =
            50.0 * solver.substeps_for(1.0 / 60.0).map(|n| 1.0 / (60.0 * n as f32)).unwrap();
        assert!(
            substep_travel > 0.01,
            "each substep moves {substep_travel} m, more than the plate"
        );
        for _ in 0..30 {
            solver.step(1.0 / 60.0).unwrap();
            let y = solver.particles().positions()[0].y;
            assert!(y * start.signum() >= 0.005 + 0.002 - 1e-4, "from {start}: passed to y = {y}");
        }
    }
}

#[test]
fn a_hanging_cotton_cloth_stores_less_elastic_energy_than_gravity_released() {
    // A near-rigid cloth falling from horizontal and swinging down: the
    // elastic energy its constraints report (½ α |f|² of the forces they
    // applied) is bounded by the gravitational energy released, and for
    // cotton (warp and weft α = 10⁻⁶ m/N) a small part of it. The position
    // form Σ C² / (2α) of the same state counts the one-iteration residual
    // as energy and is many times larger.
    let options = ClothOptions::DEFAULT
        .with_grid(24, 24)
        .with_pins([GridIndex::new(0, 0), GridIndex::new(23, 0)]);
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Z, &options).unwrap();
    let e0 = cloth.solver().energy();
    let mut worst = 0.0f64;
    for frame in 0..120 {
        let e = cloth.step(1.0 / 60.0).unwrap().energy;
        let released = e0.gravitational - e.gravitational;
        if frame >= 30 {
            assert!(released > 0.0, "frame {frame}: {released} J released");
            assert!(e.elastic >= 0.0 && e.elastic < 0.05 * released, "frame {frame}: {e:?}");
            worst = worst.max(e.elastic / released);
        }
    }
    let s = cloth.solver();
    let residual: f64 = s
        .constraints()
        .iter()
        .filter(|c| c.compliance > 0.0)
        .map(|c| {
            let x = s.particles().positions();
            let cv = f64::from(x[c.i as usize].distance(x[c.j as usize]) - c.rest);
            let cv = if c.kind == ConstraintKind::Tether { cv.max(0.0) } else { cv };
            cv * cv / (2.0 * f64::from(c.compliance))
        })
        .sum();
    let e = s.energy();
    println!(
        "hanging cotton: elastic {:.4} J (at most {:.2} % of the gravitational energy released); Σ C²/(2α) of the same state {residual:.2} J",
        e.elastic,
        100.0 * worst
    );
    assert!(residual > 10.0 * e.elastic, "{residual} vs {}", e.elastic);
}

#[test]
fn a_free_rubber_cloth_without_gravity_or_damping_never_gains_energy() {
    // Unpinned rubber, no gravity, no damping, every particle kicked at
    // random: a conservative system that the implicit substeps can only
    // dissipate, so the total never rises above its start.
    let solver = SolverOptions::DEFAULT.with_gravity(Vec3::ZERO);
    let options =
        ClothOptions::DEFAULT.with_grid(16, 16).with_fabric(Fabric::RUBBER).with_solver(solver);
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Z, &options).unwrap();
    let mut rng = SplitMix64::new(7);
    for i in 0..cloth.positions().len() {
        let v = Vec3::new(rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0));
        cloth.solver_mut().set_velocity(i, v).unwrap();
    }
    // Random kicks put most of the energy in the highest modes, which the
    // implicit substeps damp fastest. The measured total is not an exact
    // invariant of the discrete system (the elastic part is that of the
    // forces the last substep applied, not converged ones), so from step to
    // step it may trade a little back and forth; it never rises above the
    // energy the cloth started with.
    let e0 = cloth.solver().energy().total();
    let (mut last, mut peak, mut rise) = (e0, e0, 0.0f64);
    for _ in 0..300 {
        let e = cloth.step(1.0 / 60.0).unwrap().energy.total();
        rise = rise.max(e / last - 1.0);
        peak = peak.max(e);
        last = e;
    }
    println!(
        "free rubber: {e0:.5} J → {last:.5} J over 5 s, never above the start; largest rise from one step to the next {:.2} %",
        100.0 * rise
    );
    assert!(peak <= e0 * (1.0 + 1e-6), "energy rose from {e0} to {peak}");
    assert!(last > 0.0 && last < e0);
}
