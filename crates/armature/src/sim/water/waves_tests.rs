use super::*;
use crate::rng::SplitMix64;

fn extent() -> Extent {
    Extent::centered(50.0).unwrap()
}

/// The x of the crest nearest `guess` of a wave along +x at time `t`, by a
/// fine scan and a parabola through the three best samples.
fn crest(w: &ParallelWave, guess: f32, t: f32) -> f64 {
    let lambda = w.wavelength;
    let n = 4000;
    let (mut best, mut bi) = (f32::MIN, 0);
    let xs: Vec<f32> =
        (0..=n).map(|i| guess - 0.5 * lambda + lambda * i as f32 / n as f32).collect();
    for (i, &x) in xs.iter().enumerate() {
        let h = w.height(x, 0.0, t);
        if h > best {
            best = h;
            bi = i;
        }
    }
    let bi = bi.clamp(1, n - 1);
    let (a, b, c) = (
        f64::from(w.height(xs[bi - 1], 0.0, t)),
        f64::from(w.height(xs[bi], 0.0, t)),
        f64::from(w.height(xs[bi + 1], 0.0, t)),
    );
    let step = f64::from(lambda) / f64::from(n as u32);
    f64::from(xs[bi]) + 0.5 * step * (a - c) / (a - 2.0 * b + c)
}

#[test]
fn a_parallel_crest_travels_at_omega_over_k() {
    for (lambda, speed) in [(4.0f32, 2.5f32), (10.0, 0.7)] {
        let w = ParallelWave::new([3.0, 0.0], lambda, 0.3, speed).unwrap();
        assert_eq!(w.direction, [1.0, 0.0]);
        let expected = f64::from(w.omega()) / f64::from(w.k());
        // sin(kx − ωt) peaks at kx − ωt = π/2.
        let mut x = f64::from(lambda) / 4.0;
        let mut worst = 0.0f64;
        for i in 1..=10 {
            let t = 0.1 * i as f32;
            let guess = x + expected * 0.1;
            x = crest(&w, guess as f32, t);
            let predicted = f64::from(lambda) / 4.0 + expected * f64::from(t);
            worst = worst.max((x - predicted).abs());
        }
        eprintln!("λ = {lambda}, c = {speed}: crest off its ω/k path by at most {worst:.2e} m");
        assert!((expected - f64::from(speed)).abs() < 1e-5);
        assert!(worst < 1e-3 * f64::from(lambda), "{worst}");
    }
}

#[test]
fn dispersion_deep_and_shallow_limits() {
    let g = f64::from(GRAVITY);
    for lambda in [0.5f32, 4.0, 60.0] {
        let w = ParallelWave::deep_water([0.0, 1.0], lambda, 0.1).unwrap();
        let k = f64::from(w.k());
        let rel = (f64::from(w.speed) / (g / k).sqrt() - 1.0).abs();
        // ω² = g k.
        let disp = (f64::from(w.omega()).powi(2) / (g * k) - 1.0).abs();
        eprintln!("deep λ = {lambda}: c vs √(g/k) rel {rel:.1e}, ω²/(gk) − 1 = {disp:.1e}");
        assert!(rel < 1e-6 && disp < 1e-5);
        // Very deep finite-depth water is deep water.
        let d = ParallelWave::finite_depth([0.0, 1.0], lambda, 0.1, 10.0 * lambda).unwrap();
        assert!((d.speed / w.speed - 1.0).abs() < 1e-6, "{} vs {}", d.speed, w.speed);
    }
    // Shallow: c → √(g d) as k d → 0, with c/√(gd) = √(tanh(kd)/kd) ≈ 1 − (kd)²/6.
    let mut last = f64::INFINITY;
    for depth in [1.0f32, 0.1, 0.01] {
        let w = ParallelWave::finite_depth([1.0, 0.0], 100.0, 0.1, depth).unwrap();
        let kd = f64::from(w.k()) * f64::from(depth);
        let err = (f64::from(w.speed) / (g * f64::from(depth)).sqrt() - 1.0).abs();
        eprintln!(
            "depth {depth}: kd = {kd:.1e}, |c/√(gd) − 1| = {err:.2e} (predicted {:.2e})",
            kd * kd / 6.0
        );
        assert!((err - kd * kd / 6.0).abs() < 1e-6 + 0.05 * kd * kd);
        assert!(err < last || err < 1e-6);
        last = err;
    }
}

fn ring() -> CircularWave {
    CircularWave {
        center: [1.0, -2.0],
        start: 0.5,
        strength: 0.4,
        wavelength: 0.7,
        speed: 1.5,
        decay_time: 3.0,
        decay_distance: 2.0,
    }
}

#[test]
fn a_circular_wave_is_exactly_zero_ahead_of_its_front_and_before_its_start() {
    let w = ring();
    let mut rng = SplitMix64::new(3);
    let (mut behind, mut nonzero) = (0, 0);
    for _ in 0..20_000 {
        let (x, z, t) = (rng.f32_in(-20.0, 20.0), rng.f32_in(-20.0, 20.0), rng.f32_in(-2.0, 8.0));
        let h = w.height(x, z, t);
        let r = (x - 1.0).hypot(z + 2.0);
        if t <= w.start || r >= w.speed * (t - w.start) {
            assert_eq!(h, 0.0, "at ({x}, {z}, {t}) r = {r}");
            assert_eq!(w.eval::<true>(x, z, t), (0.0, 0.0, 0.0));
        } else {
            behind += 1;
            // The closed form, evaluated separately in f64.
            let tau = f64::from(t - w.start);
            let k = TAU / 0.7;
            let want = 0.4 * (-tau / 3.0).exp() / (1.0 + f64::from(r) / 2.0)
                * (k * (1.5 * tau - f64::from(r))).sin();
            assert!((f64::from(h) - want).abs() < 2e-5, "{h} vs {want}");
            if h != 0.0 {
                nonzero += 1;
            }
        }
    }
    eprintln!("{behind} samples behind the front, {nonzero} non-zero");
    assert!(behind > 1000 && nonzero > behind / 2);
}

#[test]
fn heights_never_exceed_the_bound() {
    let mut sea = WaveTrains::new(extent());
    let mut rng = SplitMix64::new(11);
    for i in 0..8 {
        let a = rng.f32_in(0.05, 0.6);
        let w = ParallelWave::deep_water(
            [rng.f32_in(-1.0, 1.0), rng.f32_in(0.1, 1.0)],
            rng.f32_in(1.0, 20.0),
            if i % 2 == 0 { a } else { -a },
        )
        .unwrap()
        .with_phase(rng.f32_in(0.0, 6.3))
        .unwrap();
        sea.add_parallel(w).unwrap();
    }
    for _ in 0..16 {
        let p = [rng.f32_in(-40.0, 40.0), rng.f32_in(-40.0, 40.0)];
        sea.spawn_circular(p, rng.f32_in(-5.0, 5.0), rng.f32_in(0.1, 0.5)).unwrap();
    }
    let b = sea.height_bound();
    let want: f64 = sea.parallel().iter().map(|w| f64::from(w.amplitude.abs())).sum::<f64>()
        + sea.circular().iter().map(|w| f64::from(w.strength.abs())).sum::<f64>();
    assert!((f64::from(b) - want).abs() < 1e-5);
    let mut worst = 0.0f32;
    for _ in 0..1_000_000 {
        let (x, z, t) =
            (rng.f32_in(-50.0, 50.0), rng.f32_in(-50.0, 50.0), rng.f32_in(-10.0, 1000.0));
        let h = sea.height(x, z, t);
        worst = worst.max(h.abs());
        assert!(h.abs() <= b, "|{h}| > {b} at ({x}, {z}, {t})");
    }
    eprintln!("max |h| over 10⁶ samples {worst} ≤ bound {b} ({:.1}%)", 100.0 * worst / b);
    assert!(worst > 0.1 * b);
    // The bound is reached when every term peaks: one wave alone.
    let mut one = WaveTrains::new(extent());
    one.add_parallel(ParallelWave::new([1.0, 0.0], 4.0, 0.3, 0.0).unwrap()).unwrap();
    assert_eq!(one.height(1.0, 0.0, 0.0), 0.3);
    assert_eq!(one.height_bound(), 0.3);
}

#[test]
fn envelopes_ramp_as_stated() {
    let e = Envelope::Ramp { start: 1.0, end: 3.0, from: 0.2, to: 0.9 };
    assert_eq!(e.factor(0.0), 0.2);
    assert_eq!(e.factor(1.0), 0.2);
    assert_eq!(e.factor(3.0), 0.9);
    assert_eq!(e.factor(1e9), 0.9);
    let mid = e.factor(2.0);
    eprintln!("ramp midpoint {mid} (smoothstep: 0.55)");
    assert!((mid - 0.55).abs() < 1e-6);
    // smoothstep(1/4) = 5/32.
    assert!((e.factor(1.5) - (0.2 + 0.7 * 5.0 / 32.0)).abs() < 1e-6);
    let mut last = 0.0;
    for i in 0..=100 {
        let f = e.factor(i as f32 * 0.04);
        assert!(f >= last && (0.0..=1.0).contains(&f));
        last = f;
    }
    // The wave's height scales with it.
    let w = ParallelWave::new([1.0, 0.0], 5.0, 1.0, 1.0).unwrap();
    let r = w.with_envelope(e).unwrap();
    let (h, hr) = (w.height(0.7, 0.0, 2.0), r.height(0.7, 0.0, 2.0));
    assert!((hr - 0.55 * h).abs() < 1e-6, "{hr} vs {h}");
    assert_eq!(Envelope::Constant.factor(f32::NAN), 1.0);
    assert!(w.with_envelope(Envelope::Ramp { start: 0.0, end: 1.0, from: 1.5, to: 0.0 }).is_err());
    assert!(w.with_envelope(Envelope::Ramp { start: 2.0, end: 1.0, from: 0.0, to: 1.0 }).is_err());
}

#[test]
fn wave_count_is_bounded_by_the_limits() {
    Limits { max_waves: 3, ..Limits::DEFAULT }.scope(|| {
        let mut sea = WaveTrains::new(extent());
        sea.add_parallel(ParallelWave::deep_water([1.0, 0.0], 4.0, 0.1).unwrap()).unwrap();
        sea.spawn_circular([0.0, 0.0], 0.0, 0.1).unwrap();
        sea.add_circular(ring()).unwrap();
        let e = sea.spawn_circular([0.0, 0.0], 0.0, 0.1).unwrap_err();
        eprintln!("{e}");
        assert!(
            matches!(e, SimError::Limit(l) if l.limit == "max_waves" && l.value == 4 && l.max == 3)
        );
        assert!(sea.add_parallel(ParallelWave::deep_water([1.0, 0.0], 4.0, 0.1).unwrap()).is_err());
        assert_eq!(sea.parallel().len() + sea.circular().len(), 3);
    });
}

#[test]
fn bad_input_gives_typed_errors_naming_the_field() {
    let name = |e: SimError| match e {
        SimError::Parameter(p) => p.name().to_string(),
        SimError::Field { field, .. } => field,
        other => panic!("unexpected {other:?}"),
    };
    assert_eq!(name(ParallelWave::new([0.0, 0.0], 1.0, 1.0, 1.0).unwrap_err()), "direction");
    assert_eq!(name(ParallelWave::new([f32::NAN, 1.0], 1.0, 1.0, 1.0).unwrap_err()), "direction");
    assert_eq!(name(ParallelWave::new([1.0, 0.0], 0.0, 1.0, 1.0).unwrap_err()), "wavelength");
    assert_eq!(name(ParallelWave::new([1.0, 0.0], -2.0, 1.0, 1.0).unwrap_err()), "wavelength");
    assert_eq!(name(ParallelWave::new([1.0, 0.0], 1.0, f32::NAN, 1.0).unwrap_err()), "amplitude");
    assert_eq!(name(ParallelWave::new([1.0, 0.0], 1.0, 1.0, f32::INFINITY).unwrap_err()), "speed");
    assert_eq!(
        name(ParallelWave::deep_water([1.0, 0.0], f32::NAN, 1.0).unwrap_err()),
        "wavelength"
    );
    assert_eq!(name(ParallelWave::finite_depth([1.0, 0.0], 1.0, 1.0, -1.0).unwrap_err()), "depth");
    assert_eq!(name(ParallelWave::finite_depth([1.0, 0.0], 1.0, 1.0, 0.0).unwrap_err()), "depth");
    let mut sea = WaveTrains::new(extent());
    let good = ParallelWave::deep_water([1.0, 0.0], 4.0, 0.1).unwrap();
    sea.add_parallel(good).unwrap();
    sea.add_parallel(good).unwrap();
    let e = sea.add_parallel(ParallelWave { wavelength: -1.0, ..good }).unwrap_err();
    eprintln!("{e}");
    assert_eq!(e.to_string(), "parallel[2].wavelength must be positive and finite, got -1");
    assert_eq!(
        name(sea.add_parallel(ParallelWave { direction: [0.0, 0.0], ..good }).unwrap_err()),
        "parallel[2].direction"
    );
    assert_eq!(
        name(sea.add_parallel(ParallelWave { phase: f32::NAN, ..good }).unwrap_err()),
        "parallel[2].phase"
    );
    let mut c = ring();
    c.decay_time = 0.0;
    assert_eq!(name(sea.add_circular(c).unwrap_err()), "circular[0].decay_time");
    c = ring();
    c.center = [f32::NAN, 0.0];
    assert_eq!(name(sea.add_circular(c).unwrap_err()), "circular[0].center");
    assert_eq!(
        name(sea.spawn_circular([0.0, 0.0], f32::NAN, 1.0).unwrap_err()),
        "circular[0].start"
    );
    assert_eq!(name(sea.set_ripple(1.0, -1.0, 1.0, 1.0).unwrap_err()), "speed");
    assert_eq!(sea.parallel().len(), 2);
    assert!(sea.circular().is_empty());
    let e = sea.add_parallel(ParallelWave { amplitude: f32::MAX, ..good });
    assert!(e.is_ok());
    assert_eq!(
        name(sea.add_parallel(ParallelWave { amplitude: f32::MAX, ..good }).unwrap_err()),
        "height_bound"
    );
}

#[test]
fn the_height_field_is_the_parallel_sum_with_exact_bounds_and_slopes_match_differences() {
    let mut sea = WaveTrains::new(extent());
    let mut rng = SplitMix64::new(5);
    for _ in 0..6 {
        let w = ParallelWave::deep_water(
            [rng.f32_in(-1.0, 1.0), rng.f32_in(-1.0, 1.0)],
            rng.f32_in(2.0, 15.0),
            rng.f32_in(0.05, 0.4),
        )
        .unwrap()
        .with_envelope(Envelope::Ramp { start: 0.0, end: 4.0, from: 0.3, to: 1.0 })
        .unwrap();
        sea.add_parallel(w).unwrap();
    }
    sea.set_ripple(1.3, 1.1, 4.0, 3.0).unwrap();
    sea.spawn_circular([3.0, 4.0], 0.0, 0.3).unwrap();
    let t = 2.5;
    let hf = sea.height_field(t).unwrap();
    let amp: f64 =
        sea.parallel().iter().map(|w| f64::from(w.amplitude * w.envelope.factor(t))).sum();
    assert!((hf.bounds().1 - amp).abs() < 1e-6);
    let mut parallel_only = sea.clone();
    parallel_only.retire(1e9);
    assert!(parallel_only.circular().is_empty());
    let (mut worst_h, mut worst_s) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let (x, z) = (rng.f32_in(-40.0, 40.0), rng.f32_in(-40.0, 40.0));
        let a = f64::from(parallel_only.height(x, z, t));
        worst_h = worst_h.max((a - hf.height(f64::from(x), f64::from(z))).abs());
        // Analytic slope against central differences (in f64 of the f32 model).
        let s = sea.sample(x, z, t);
        let d = 1e-2f32;
        let fx = (f64::from(sea.height(x + d, z, t)) - f64::from(sea.height(x - d, z, t)))
            / f64::from(2.0 * d);
        let fz = (f64::from(sea.height(x, z + d, t)) - f64::from(sea.height(x, z - d, t)))
            / f64::from(2.0 * d);
        let r = (x - 3.0).hypot(z - 4.0);
        if (r - 1.1 * t).abs() > 0.05 && r > 0.05 {
            worst_s =
                worst_s.max((f64::from(s.d_x.y) - fx).abs()).max((f64::from(s.d_z.y) - fz).abs());
        }
    }
    eprintln!("height field vs trains {worst_h:.1e}; slope vs differences {worst_s:.1e}");
    assert!(worst_h < 2e-5);
    assert!(worst_s < 5e-3);
}

#[test]
fn retire_drops_waves_that_died_away() {
    let mut sea = WaveTrains::new(extent());
    sea.add_circular(CircularWave { decay_time: 1.0, start: 0.0, ..ring() }).unwrap();
    sea.add_circular(CircularWave { decay_time: 10.0, start: 0.0, ..ring() }).unwrap();
    sea.add_circular(CircularWave { decay_time: 1.0, start: 100.0, ..ring() }).unwrap();
    let b = sea.height_bound();
    // e^{-τ/T} < 1e-4 once τ > T ln 1e4 ≈ 9.21 T.
    assert_eq!(sea.retire(9.0), 0);
    assert_eq!(sea.retire(9.3), 1);
    assert_eq!(sea.circular().len(), 2);
    assert!(sea.height_bound() < b);
    assert_eq!(sea.retire(93.0), 1);
    assert_eq!(sea.circular()[0].start, 100.0);
}

#[test]
fn time_phase_keeps_the_period_at_large_times() {
    let omega = 1.7f32;
    for t in [0.0f32, 3.0, 1e4, 1e6] {
        let p = time_phase(omega, t);
        let want = (f64::from(omega) * f64::from(t)).rem_euclid(TAU);
        assert!((0.0..=std::f32::consts::TAU).contains(&p));
        assert!((f64::from(p) - want).abs() < 1e-6, "{p} vs {want}");
    }
    assert_eq!(time_phase(1.0, f32::INFINITY), 0.0);
}
