use super::*;
use crate::rng::SplitMix64;

fn extent() -> Extent {
    Extent::centered(100.0).unwrap()
}

/// `n` random waves with `Σ Qᵢ kᵢ Aᵢ = target` (before any checking),
/// directions within `spread` radians of +x.
fn random_set_n(seed: u64, target: f64, n: usize, spread: f32) -> Vec<GerstnerWave> {
    let mut rng = SplitMix64::new(seed);
    let mut v: Vec<GerstnerWave> = (0..n)
        .map(|_| {
            let a = rng.f32_in(-spread, spread);
            GerstnerWave {
                direction: [a.cos(), a.sin()],
                wavelength: rng.f32_in(3.0, 30.0),
                amplitude: rng.f32_in(0.05, 0.5),
                steepness: rng.f32_in(0.2, 1.0),
                speed: None,
                phase: rng.f32_in(0.0, 6.0),
            }
        })
        .collect();
    let s = steepness_sum(&v);
    for w in &mut v {
        w.amplitude = (f64::from(w.amplitude) * target / s) as f32;
    }
    v
}

fn random_set(seed: u64, target: f64) -> Vec<GerstnerWave> {
    random_set_n(seed, target, 8, std::f32::consts::PI)
}

/// det of the horizontal map's Jacobian `∂(x', z')/∂(x, z)`.
fn det(s: &WaterSample) -> f32 {
    s.d_x.x * s.d_z.z - s.d_x.z * s.d_z.x
}

fn min_det(g: &Gerstner, seed: u64, n: usize) -> f32 {
    let mut rng = SplitMix64::new(seed);
    let mut m = f32::INFINITY;
    for _ in 0..n {
        let s =
            g.sample(rng.f32_in(-100.0, 100.0), rng.f32_in(-100.0, 100.0), rng.f32_in(0.0, 100.0));
        m = m.min(det(&s));
    }
    m
}

#[test]
fn no_loops_while_the_steepness_sum_is_at_most_one_and_loops_past_it() {
    for seed in 0..4 {
        let g = Gerstner::new(extent(), &random_set(seed, 0.95), Steepness::Refuse).unwrap();
        assert!(g.clamped().is_none());
        assert!((g.steepness_sum() - 0.95).abs() < 1e-5);
        let m = min_det(&g, seed + 100, 100_000);
        // det(I − M) ≥ (1 − Σ)² = 0.0025 for M's eigenvalues in [−Σ, Σ].
        eprintln!("seed {seed}: Σ QkA = 0.95, min det over 10⁵ samples {m:.4} (bound 0.0025)");
        assert!(m >= 0.0025 - 1e-4, "{m}");
    }
    // Exactly one (clamped from above): det ≥ 0 up to rounding.
    let g = Gerstner::new(extent(), &random_set(9, 1.3), Steepness::Clamp).unwrap();
    assert!(g.steepness_sum() <= 1.0 && g.steepness_sum() > 1.0 - 1e-5);
    let m = min_det(&g, 7, 100_000);
    eprintln!("Σ QkA = {}: min det {m:.2e}", g.steepness_sum());
    assert!(m >= -1e-5, "{m}");
    // One wave at Q k A = 1: det = 1 − cos θ touches 0 at every crest.
    let w = GerstnerWave::new([0.6, 0.8], TAU as f32, 1.0, 1.0);
    let g = Gerstner::new(extent(), &[w, GerstnerWave { amplitude: 0.0, ..w }], Steepness::Refuse)
        .unwrap();
    let m = min_det(&g, 3, 100_000);
    eprintln!("one wave at Σ QkA = {}: min det {m:.2e}", g.steepness_sum());
    assert!((-1e-6..1e-3).contains(&m), "{m}");
    // Over-steep, built without the check: the surface folds over somewhere.
    let g = Gerstner::unchecked(extent(), &random_set_n(9, 1.6, 2, 0.2));
    let m = min_det(&g, 7, 100_000);
    eprintln!("Σ QkA = 1.6 unchecked: min det {m:.3}");
    assert!(m < -0.05, "{m}");
    // One wave at its crest: 1 − Q k A exactly.
    let w = GerstnerWave::new([1.0, 0.0], TAU as f32, 1.5, 1.0);
    let one = Gerstner::unchecked(extent(), &[w]);
    assert!((det(&one.sample(0.0, 0.0, 0.0)) + 0.5).abs() < 1e-6);
}

#[test]
fn refuse_errs_and_clamp_clamps_and_reports() {
    let v = random_set(2, 1.25);
    let e = Gerstner::new(extent(), &v, Steepness::Refuse).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(&e, SimError::Parameter(p) if p.name() == "sum of steepness·k·amplitude"));
    assert!(
        matches!(&e, SimError::Parameter(ParameterError::Scalar { value, .. }) if (value - 1.25).abs() < 1e-5)
    );
    let g = Gerstner::new(extent(), &v, Steepness::Clamp).unwrap();
    let f = g.clamped().unwrap();
    eprintln!("clamp factor {f} (1/1.25 = 0.8), sum {}", g.steepness_sum());
    assert!((f - 0.8).abs() < 1e-5);
    for (a, b) in g.waves().iter().zip(&v) {
        assert!((a.steepness - b.steepness * f).abs() < 1e-6);
        assert_eq!(a.amplitude, b.amplitude);
    }
    assert!(steepness_sum(g.waves()) <= 1.0);
    // Under the threshold nothing changes.
    let g = Gerstner::new(extent(), &random_set(2, 0.5), Steepness::Clamp).unwrap();
    assert_eq!(g.clamped(), None);
}

#[test]
fn analytic_derivatives_match_differences_and_heights_stay_bounded() {
    let g = Gerstner::new(extent(), &random_set(4, 0.8), Steepness::Refuse).unwrap();
    let b = g.height_bound();
    let want: f32 = g.waves().iter().map(|w| w.amplitude).sum();
    assert!((b - want).abs() < 1e-5);
    let mut rng = SplitMix64::new(8);
    let d = 1e-2f32;
    let mut worst = 0.0f32;
    for _ in 0..5000 {
        let (x, z, t) = (rng.f32_in(-50.0, 50.0), rng.f32_in(-50.0, 50.0), rng.f32_in(0.0, 30.0));
        let s = g.sample(x, z, t);
        assert!(s.position.y.abs() <= b);
        assert_eq!(s.position.y, g.height(x, z, t));
        let fx = (g.sample(x + d, z, t).position - g.sample(x - d, z, t).position) / (2.0 * d);
        let fz = (g.sample(x, z + d, t).position - g.sample(x, z - d, t).position) / (2.0 * d);
        worst = worst.max((fx - s.d_x).abs().max_element()).max((fz - s.d_z).abs().max_element());
    }
    eprintln!("d_x, d_z vs central differences: worst {worst:.2e}");
    assert!(worst < 5e-3, "{worst}");
}

/// Curvature of the section curve `x ↦ (x', y)` of a wave along x.
fn curvature(g: &Gerstner, x: f32) -> f64 {
    let h = 1e-3f32;
    let s = g.sample(x, 0.0, 0.0);
    let (p, m) = (g.sample(x + h, 0.0, 0.0), g.sample(x - h, 0.0, 0.0));
    let (x1, y1) = (f64::from(s.d_x.x), f64::from(s.d_x.y));
    let x2 = f64::from(p.d_x.x - m.d_x.x) / f64::from(2.0 * h);
    let y2 = f64::from(p.d_x.y - m.d_x.y) / f64::from(2.0 * h);
    (x1 * y2 - y1 * x2).abs() / (x1 * x1 + y1 * y1).powf(1.5)
}

#[test]
fn the_crest_is_sharper_than_the_trough() {
    let lambda = 8.0f32;
    let k = TAU / f64::from(lambda);
    for q in [0.0f32, 0.5, 1.0] {
        let a = 0.6f32;
        let w = GerstnerWave::new([1.0, 0.0], lambda, a, q);
        let g = Gerstner::new(extent(), &[w], Steepness::Refuse).unwrap();
        let qka = f64::from(q) * k * f64::from(a);
        // θ = k x: crest at x = 0, trough at x = λ/2.
        let (crest, trough) = (curvature(&g, 0.0), curvature(&g, 0.5 * lambda));
        let ak2 = f64::from(a) * k * k;
        let (want_c, want_t) = (ak2 / (1.0 - qka).powi(2), ak2 / (1.0 + qka).powi(2));
        let ratio = crest / trough;
        let want = ((1.0 + qka) / (1.0 - qka)).powi(2);
        eprintln!("Q = {q}: crest κ {crest:.4} ({want_c:.4}), trough κ {trough:.4} ({want_t:.4}), ratio {ratio:.3} ({want:.3})");
        assert!((crest / want_c - 1.0).abs() < 2e-3);
        assert!((trough / want_t - 1.0).abs() < 2e-3);
        assert!((ratio / want - 1.0).abs() < 4e-3);
        if q > 0.0 {
            assert!(ratio > 1.5);
        }
    }
}

#[test]
fn bad_waves_are_named_and_counts_limited() {
    let good = GerstnerWave::new([1.0, 0.0], 10.0, 0.1, 0.5);
    let name = |e: SimError| match e {
        SimError::Field { field, .. } => field,
        other => panic!("unexpected {other:?}"),
    };
    let set = |w: GerstnerWave| vec![good, good, w];
    let e = |w| name(Gerstner::new(extent(), &set(w), Steepness::Clamp).unwrap_err());
    assert_eq!(e(GerstnerWave { wavelength: 0.0, ..good }), "waves[2].wavelength");
    assert_eq!(e(GerstnerWave { direction: [0.0, 0.0], ..good }), "waves[2].direction");
    assert_eq!(e(GerstnerWave { amplitude: -1.0, ..good }), "waves[2].amplitude");
    assert_eq!(e(GerstnerWave { steepness: 1.5, ..good }), "waves[2].steepness");
    assert_eq!(e(GerstnerWave { steepness: f32::NAN, ..good }), "waves[2].steepness");
    assert_eq!(e(GerstnerWave { speed: Some(f32::NAN), ..good }), "waves[2].speed");
    assert_eq!(e(GerstnerWave { phase: f32::INFINITY, ..good }), "waves[2].phase");
    assert_eq!(e(GerstnerWave { wavelength: 1e-40, ..good }), "waves[2].wavelength");
    Limits { max_waves: 2, ..Limits::DEFAULT }.scope(|| {
        let err = Gerstner::new(extent(), &set(good), Steepness::Clamp).unwrap_err();
        assert!(matches!(err, SimError::Limit(l) if l.limit == "max_waves"));
    });
    // A given speed sets ω = k c; none is deep water.
    let g = Gerstner::new(
        extent(),
        &[GerstnerWave { speed: Some(2.0), ..good }, good],
        Steepness::Refuse,
    )
    .unwrap();
    let k = g.waves()[0].k();
    assert!((g.waves()[0].omega() - 2.0 * k).abs() < 1e-6);
    assert!((g.waves()[1].omega() - (GRAVITY * k).sqrt()).abs() < 1e-6);
}
