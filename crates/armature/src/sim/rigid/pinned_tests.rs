use super::*;

fn two_rods(projection: Projection, gravity: DVec2) -> PinnedRods {
    // Figure 21.9: two bones joined end to end by one pin.
    let mut a = Body2::rod(1.0, 1.0, DVec2::ZERO, 0.0).unwrap();
    let mut b = Body2::rod(2.0, 1.0, DVec2::new(1.0, 0.0), 0.0).unwrap();
    a.velocity = DVec2::new(1.0, 0.5);
    a.angular_velocity = 2.0;
    b.velocity = DVec2::new(-0.3, 0.2);
    b.angular_velocity = -1.0;
    let pin =
        Pin2 { a: 0, local_a: DVec2::new(0.5, 0.0), b: Some(1), local_b: DVec2::new(-0.5, 0.0) };
    let mut rods =
        PinnedRods::new(vec![a, b], vec![pin], PinnedOptions { gravity, projection }).unwrap();
    rods.solve_velocities();
    rods
}

const RATTLE: Projection = Projection::Rattle { tolerance: 1e-13, max_iterations: 50 };

fn typical_speed(r: &PinnedRods) -> f64 {
    r.bodies()
        .iter()
        .map(|b| b.velocity.length() + b.angular_velocity.abs() * b.extent)
        .fold(0.0, f64::max)
}

#[test]
fn rod_geometry() {
    let r = Body2::rod(3.0, 2.0, DVec2::new(1.0, 1.0), std::f64::consts::FRAC_PI_2).unwrap();
    assert!((r.inertia - 1.0).abs() < 1e-15);
    assert_eq!(r.extent, 1.0);
    assert!((r.point(DVec2::new(1.0, 0.0)) - DVec2::new(1.0, 2.0)).length() < 1e-15);
    let mut s = r;
    s.velocity = DVec2::new(0.5, 0.0);
    s.angular_velocity = 2.0;
    // The tip at (1, 2): r = (0, 1), ω × r = (−2, 0).
    assert!((s.point_velocity(DVec2::new(1.0, 0.0)) - DVec2::new(-1.5, 0.0)).length() < 1e-15);
}

#[test]
fn two_rods_conserve_momenta_both_projections() {
    for projection in [Projection::None, RATTLE] {
        let mut rods = two_rods(projection, DVec2::ZERO);
        let speed = typical_speed(&rods);
        assert!(rods.pin_velocity_mismatch() < 1e-12 * speed);
        let p0 = rods.linear_momentum();
        let l0 = rods.angular_momentum(rods.center_of_mass());
        let (mut dp, mut dl, mut mismatch) = (0.0_f64, 0.0_f64, 0.0_f64);
        for _ in 0..10_000 {
            let report = rods.step(1e-3).unwrap();
            dp = dp.max((rods.linear_momentum() - p0).length() / p0.length());
            dl = dl.max((rods.angular_momentum(rods.center_of_mass()) - l0).abs() / l0.abs());
            // The velocity solve's own condition, checked on a copy.
            let mut copy = rods.clone();
            copy.solve_velocities();
            mismatch = mismatch.max(copy.pin_velocity_mismatch_at_midpoints() / speed);
            if matches!(projection, Projection::Rattle { .. }) {
                mismatch = mismatch.max(report.velocity_mismatch / speed);
            }
        }
        eprintln!(
            "two rods {projection:?}: |ΔP|/|P| {dp:.3e}, |ΔL_com|/|L| {dl:.3e}, pin velocity mismatch / speed {mismatch:.3e}, final gap {:.3e} m",
            rods.pin_separation()
        );
        assert!(dp < 1e-9 && dl < 1e-9);
        assert!(mismatch < 1e-12);
    }
}

#[test]
fn naive_drifts_rattle_does_not() {
    let mut naive = two_rods(Projection::None, DVec2::ZERO);
    let mut rattle = two_rods(RATTLE, DVec2::ZERO);
    let (mut worst, mut iters) = (0.0_f64, 0usize);
    for _ in 0..10_000 {
        naive.step(1e-3).unwrap();
        let r = rattle.step(1e-3).unwrap();
        worst = worst.max(r.separation);
        iters = iters.max(r.iterations);
    }
    let gap = naive.pin_separation();
    eprintln!(
        "drift after 10^4 steps of 1 ms: naive gap {gap:.3e} m, RATTLE max gap {worst:.3e} m (at most {iters} iterations)"
    );
    assert!(gap > 1e-4, "{gap}");
    assert!(worst < 1e-9, "{worst}");
}

fn pendulum_energy_error(dt: f64, t: f64) -> f64 {
    // A double pendulum: rod 0 hangs from a world pivot, rod 1 from rod 0's tip.
    let angle = -0.5_f64;
    let dir = DVec2::from_angle(angle);
    let a = Body2::rod(1.0, 1.0, dir * 0.5, angle).unwrap();
    let b = Body2::rod(1.0, 1.0, dir * 1.5, angle).unwrap();
    let pins = vec![
        Pin2 { a: 0, local_a: DVec2::new(-0.5, 0.0), b: None, local_b: DVec2::ZERO },
        Pin2 { a: 0, local_a: DVec2::new(0.5, 0.0), b: Some(1), local_b: DVec2::new(-0.5, 0.0) },
    ];
    let options = PinnedOptions { gravity: DVec2::new(0.0, -9.81), projection: RATTLE };
    let mut rods = PinnedRods::new(vec![a, b], pins, options).unwrap();
    let e0 = rods.energy();
    let scale = 2.0 * 9.81 * 2.0; // m g L of the whole pendulum
    let mut worst = 0.0_f64;
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a small positive step count"
    )]
    let steps = (t / dt).round() as usize;
    for _ in 0..steps {
        let r = rods.step(dt).unwrap();
        assert!(r.separation < 1e-12);
        worst = worst.max((r.energy - e0).abs() / scale);
    }
    worst
}

#[test]
fn rattle_energy_error_is_second_order() {
    let errs: Vec<f64> =
        [4e-3, 2e-3, 1e-3].iter().map(|&dt| pendulum_energy_error(dt, 2.0)).collect();
    let r1 = errs[0] / errs[1];
    let r2 = errs[1] / errs[2];
    eprintln!(
        "RATTLE double pendulum, 2 s: max |ΔE|/(m g L) = {:.3e} (dt 4 ms), {:.3e} (2 ms), {:.3e} (1 ms); ratios {r1:.3}, {r2:.3}",
        errs[0], errs[1], errs[2]
    );
    assert!(errs[0] < 1e-2);
    for r in [r1, r2] {
        assert!(r > 3.0 && r < 5.5, "{r}");
    }
}

#[test]
fn chain_of_five_stays_connected() {
    let len = 0.4;
    let bodies: Vec<Body2> = (0..5)
        .map(|i| Body2::rod(1.0, len, DVec2::new(len * (f64::from(i) + 0.5), 0.0), 0.0).unwrap())
        .collect();
    let mut pins =
        vec![Pin2 { a: 0, local_a: DVec2::new(-0.5 * len, 0.0), b: None, local_b: DVec2::ZERO }];
    for i in 0..4 {
        pins.push(Pin2 {
            a: i,
            local_a: DVec2::new(0.5 * len, 0.0),
            b: Some(i + 1),
            local_b: DVec2::new(-0.5 * len, 0.0),
        });
    }
    let options = PinnedOptions {
        gravity: DVec2::new(0.0, -9.81),
        projection: Projection::Rattle { tolerance: 1e-12, max_iterations: 100 },
    };
    let mut rods = PinnedRods::new(bodies, pins, options).unwrap();
    let e0 = rods.energy();
    let scale = 5.0 * 9.81 * 5.0 * len;
    let (mut gap, mut de, mut iters) = (0.0_f64, 0.0_f64, 0usize);
    for _ in 0..2000 {
        let r = rods.step(1e-3).unwrap();
        gap = gap.max(r.separation);
        de = de.max((r.energy - e0).abs() / scale);
        iters = iters.max(r.iterations);
        assert!(r.velocity_mismatch < 1e-8);
    }
    eprintln!(
        "chain of 5, 2 s at 1 ms: max gap {gap:.3e} m, max |ΔE|/(m g L) {de:.3e}, at most {iters} iterations, tip y {:.3}",
        rods.bodies()[4].point(DVec2::new(0.5 * len, 0.0)).y
    );
    assert!(gap < 1e-9);
    assert!(de < 1e-2);
    // It fell: the tip is well below the pivot.
    assert!(rods.bodies()[4].point(DVec2::new(0.5 * len, 0.0)).y < -0.5);
}

#[test]
fn rattle_non_convergence_is_an_error() {
    let mut rods =
        two_rods(Projection::Rattle { tolerance: 1e-300, max_iterations: 1 }, DVec2::ZERO);
    let before = rods.bodies().to_vec();
    match rods.step(1e-2) {
        Err(SimError::Field { field, .. }) => assert_eq!(field, "projection.max_iterations"),
        other => panic!("expected a convergence error, got {other:?}"),
    }
    assert_eq!(rods.bodies(), &before[..]);
}

#[test]
fn validation_errors() {
    let rod = Body2::rod(1.0, 1.0, DVec2::ZERO, 0.0).unwrap();
    let opts = PinnedOptions::DEFAULT;
    let pin =
        Pin2 { a: 0, local_a: DVec2::new(0.5, 0.0), b: Some(1), local_b: DVec2::new(-0.5, 0.0) };
    let field_of = |r: Result<PinnedRods, SimError>| match r {
        Err(SimError::Field { field, .. }) => field,
        other => panic!("expected a field error, got {other:?}"),
    };
    assert!(matches!(Body2::rod(0.0, 1.0, DVec2::ZERO, 0.0), Err(SimError::Parameter(_))));
    assert!(matches!(Body2::rod(1.0, -1.0, DVec2::ZERO, 0.0), Err(SimError::Parameter(_))));
    assert!(matches!(Body2::rod(1.0, 1.0, DVec2::NAN, 0.0), Err(SimError::Parameter(_))));
    assert!(matches!(Body2::rod(1.0, 1.0, DVec2::ZERO, f64::NAN), Err(SimError::Parameter(_))));
    for (name, edit) in [
        ("bodies[1].mass", (|b: &mut Body2| b.mass = 0.0) as fn(&mut Body2)),
        ("bodies[1].inertia", |b| b.inertia = f64::NAN),
        ("bodies[1].extent", |b| b.extent = -1.0),
        ("bodies[1].position", |b| b.position.x = f64::INFINITY),
        ("bodies[1].velocity", |b| b.velocity.y = f64::NAN),
        ("bodies[1].angle", |b| b.angle = f64::NAN),
        ("bodies[1].angular_velocity", |b| b.angular_velocity = f64::INFINITY),
    ] {
        let mut bad = rod;
        edit(&mut bad);
        assert_eq!(field_of(PinnedRods::new(vec![rod, bad], vec![pin], opts)), name);
    }
    let out = Pin2 { b: Some(2), ..pin };
    assert!(matches!(
        PinnedRods::new(vec![rod, rod], vec![out], opts),
        Err(SimError::IndexOutOfRange { index: 2, count: 2, .. })
    ));
    let out_a = Pin2 { a: 5, ..pin };
    assert!(matches!(
        PinnedRods::new(vec![rod, rod], vec![out_a], opts),
        Err(SimError::IndexOutOfRange { index: 5, .. })
    ));
    let same = Pin2 { b: Some(0), ..pin };
    assert_eq!(field_of(PinnedRods::new(vec![rod, rod], vec![same], opts)), "pins[0].b");
    let far = Pin2 { local_a: DVec2::new(0.6, 0.0), ..pin };
    assert_eq!(
        field_of(PinnedRods::new(vec![rod, rod], vec![pin, pin, far], opts)),
        "pins[2].local_a"
    );
    let far_b = Pin2 { local_b: DVec2::new(0.0, -0.51), ..pin };
    assert_eq!(field_of(PinnedRods::new(vec![rod, rod], vec![far_b], opts)), "pins[0].local_b");
    let world = Pin2 { b: None, local_b: DVec2::new(f64::NAN, 0.0), ..pin };
    assert_eq!(field_of(PinnedRods::new(vec![rod, rod], vec![world], opts)), "pins[0].local_b");
    // Exactly at the extent is inside.
    assert!(PinnedRods::new(vec![rod, rod], vec![pin], opts).is_ok());
    let bad_g = PinnedOptions { gravity: DVec2::new(f64::NAN, 0.0), ..opts };
    assert!(matches!(PinnedRods::new(vec![rod], vec![], bad_g), Err(SimError::Parameter(_))));
    for projection in [
        Projection::Rattle { tolerance: 0.0, max_iterations: 10 },
        Projection::Rattle { tolerance: f64::NAN, max_iterations: 10 },
        Projection::Rattle { tolerance: 1e-9, max_iterations: 0 },
        Projection::Rattle { tolerance: 1e-9, max_iterations: 5000 },
    ] {
        let o = PinnedOptions { projection, ..opts };
        assert!(matches!(PinnedRods::new(vec![rod], vec![], o), Err(SimError::Parameter(_))));
    }
    let many = vec![Pin2 { b: None, local_b: DVec2::ZERO, ..pin }; MAX_PINS + 1];
    assert!(matches!(PinnedRods::new(vec![rod], many, opts), Err(SimError::Parameter(_))));
    let small = Limits { max_particles: 1, max_constraints: 0, ..Limits::DEFAULT };
    small.scope(|| {
        assert!(matches!(PinnedRods::new(vec![rod, rod], vec![], opts), Err(SimError::Limit(_))));
        assert!(matches!(
            PinnedRods::new(vec![rod], vec![Pin2 { b: None, ..pin }], opts),
            Err(SimError::Limit(_))
        ));
    });
    // Step errors: bad dt, and state edited to NaN.
    let mut rods = PinnedRods::new(vec![rod, rod], vec![pin], opts).unwrap();
    assert!(matches!(rods.step(0.0), Err(SimError::TimeStep { .. })));
    assert!(matches!(rods.step(0.5), Err(SimError::TimeStep { .. })));
    rods.bodies_mut()[0].velocity = DVec2::NAN;
    assert_eq!(
        match rods.step(1e-3) {
            Err(SimError::Field { field, .. }) => field,
            other => panic!("{other:?}"),
        },
        "bodies[0].velocity"
    );
    // A velocity solve on a state that overflows leaves it unchanged.
    let mut huge = PinnedRods::new(vec![rod, rod], vec![pin], opts).unwrap();
    huge.bodies_mut()[0].angular_velocity = f64::MAX;
    let before = huge.bodies().to_vec();
    huge.solve_velocities();
    assert_eq!(huge.bodies(), &before[..]);
}

#[test]
fn world_pin_and_redundant_pins() {
    // A rod pinned to the world twice at the same point (redundant) behaves
    // like one pin: its pivot stays at rest.
    let mut rod = Body2::rod(1.0, 1.0, DVec2::new(0.5, 0.0), 0.0).unwrap();
    rod.velocity = DVec2::new(0.3, -1.0);
    rod.angular_velocity = 0.7;
    let pin = Pin2 { a: 0, local_a: DVec2::new(-0.5, 0.0), b: None, local_b: DVec2::ZERO };
    let mut rods = PinnedRods::new(
        vec![rod],
        vec![pin, pin],
        PinnedOptions { gravity: DVec2::ZERO, ..PinnedOptions::DEFAULT },
    )
    .unwrap();
    rods.solve_velocities();
    assert!(rods.pin_velocity_mismatch() < 1e-14);
    // The pivot's velocity is zero, so v = −ω × r: the rod turns about it.
    let b = rods.bodies()[0];
    assert!((b.velocity - DVec2::new(0.0, 0.5 * b.angular_velocity)).length() < 1e-14);
    for _ in 0..100 {
        let r = rods.step(1e-2).unwrap();
        assert!(r.separation < 1e-12);
    }
}
