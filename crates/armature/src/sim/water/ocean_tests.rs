// Bins are indexed across parallel arrays (spectra, amplitudes, sums).
#![allow(clippy::needless_range_loop, reason = "the index addresses several parallel bin arrays")]

use super::*;
use rustfft::num_complex::Complex64;

fn opts(size: usize) -> OceanOptions {
    OceanOptions { size, ..OceanOptions::DEFAULT }
}

/// Forward 2-D DFT (f64) of a real node field `f[j·N + i]`, into bins
/// `[b·N + a]`: `F = Σ f e^{−i k·x}`.
fn forward(f: &[f32], n: usize) -> Vec<Complex64> {
    let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(n);
    let mut a: Vec<Complex64> = f.iter().map(|&x| Complex64::new(f64::from(x), 0.0)).collect();
    fft.process(&mut a);
    let mut t = vec![Complex64::new(0.0, 0.0); n * n];
    for r in 0..n {
        for c in 0..n {
            t[c * n + r] = a[r * n + c];
        }
    }
    fft.process(&mut t);
    let mut out = vec![Complex64::new(0.0, 0.0); n * n];
    for r in 0..n {
        for c in 0..n {
            out[c * n + r] = t[r * n + c];
        }
    }
    out
}

/// `|k|` of bin `idx` in f64, from its indices.
fn k_of(idx: usize, n: usize, l: f32) -> f64 {
    let m = |a: usize| if a < n / 2 { a as f64 } else { a as f64 - n as f64 };
    let dk = std::f64::consts::TAU / f64::from(l);
    (m(idx % n) * dk).hypot(m(idx / n) * dk)
}

fn c64(c: Complex32) -> Complex64 {
    Complex64::new(f64::from(c.re), f64::from(c.im))
}

#[test]
fn inverse_transforms_are_real() {
    for spectrum in [Spectrum::Phillips, Spectrum::Jonswap { gamma: 3.3, fetch: 50_000.0 }] {
        for size in [4, 16, 64] {
            let mut sea =
                Ocean::new(&OceanOptions { size, spectrum, ..OceanOptions::DEFAULT }).unwrap();
            for t in [0.0, 1.7, 123.4] {
                sea.set_time(t);
                let (im, scale) = (sea.max_imaginary(), sea.height_scale());
                eprintln!("{spectrum:?} N={size} t={t}: max |Im h| = {im:e} m, Hs = {scale}");
                assert!(scale > 0.0);
                assert!(im <= 1e-6 * scale, "{im} vs {scale}");
            }
        }
    }
}

#[test]
fn phillips_spectrum_matches_its_formula_and_zeroes_dc_and_nyquist() {
    let o = OceanOptions { wind: [6.0, 8.0], ..opts(16) };
    let sea = Ocean::new(&o).unwrap();
    let (lw, l) = (100.0 / 9.81f64, 0.05f64);
    let mut worst = 0.0f64;
    for &(kx, kz) in &[(0.1f64, 0.2f64), (-0.3, 0.05), (1.0, 1.0), (0.02, -0.07), (3.0, 0.4)] {
        let k2 = kx * kx + kz * kz;
        let cos = (kx * 0.6 + kz * 0.8) / k2.sqrt();
        let p = 1e-7 * (-1.0 / (k2 * lw * lw)).exp() / (k2 * k2) * cos * cos * (-k2 * l * l).exp();
        let got = f64::from(sea.spectrum(kx as f32, kz as f32));
        worst = worst.max((got - p).abs() / p);
    }
    eprintln!("Phillips: worst relative error against the formula {worst:e}");
    assert!(worst < 1e-5);
    assert_eq!(sea.spectrum(0.0, 0.0), 0.0);
    let n = 16;
    let h0 = sea.amplitude0();
    for b in 0..n {
        for a in 0..n {
            if a == n / 2 || b == n / 2 || a + b == 0 {
                assert_eq!(h0[b * n + a], Complex32::new(0.0, 0.0), "bin ({a}, {b})");
            }
        }
    }
}

#[test]
fn each_bin_advances_at_omega() {
    let o = OceanOptions { depth: Some(3.0), ..opts(32) };
    let sea = Ocean::new(&o).unwrap();
    let n = 32;
    let h0 = sea.amplitude0();
    let (mut worst, mut big) = (0.0f64, 0.0f64);
    let mut out = Vec::new();
    for t in [0.0f32, 0.37, 2.0, 55.5] {
        sea.spectrum_at_time(t, &mut out);
        for b in 0..n {
            for a in 0..n {
                let idx = b * n + a;
                let m = ((n - b) % n) * n + (n - a) % n;
                let k = k_of(idx, n, 100.0);
                let g = f64::from(9.81f32);
                let w = if k == 0.0 { 0.0 } else { (g * k * (k * 3.0).tanh()).sqrt() };
                let e = Complex64::from_polar(1.0, w * f64::from(t));
                let want = c64(h0[idx]) * e + c64(h0[m]).conj() * e.conj();
                worst = worst.max((c64(out[idx]) - want).norm());
                big = big.max(want.norm());
            }
        }
    }
    eprintln!("phase: worst |h̃(k,t) − analytic| = {worst:e} of max |h̃| {big:e}");
    assert!(big > 0.0 && worst <= 1e-5 * big);
}

#[test]
fn every_field_is_the_transform_of_its_spectral_multiplier() {
    let n = 32;
    let mut sea = Ocean::new(&OceanOptions { choppiness: 0.8, ..opts(n) }).unwrap();
    sea.set_time(3.25);
    let mut spec = Vec::new();
    sea.spectrum_at_time(3.25, &mut spec);
    type Mult = fn(f64, f64, f64) -> Complex64;
    let fields: [(&str, Vec<f32>, Mult); 8] = [
        ("h", sea.heights().to_vec(), |_, _, _| Complex64::new(1.0, 0.0)),
        ("h_x", sea.slopes().iter().map(|s| s.x).collect(), |kx, _, _| Complex64::new(0.0, kx)),
        ("h_z", sea.slopes().iter().map(|s| s.y).collect(), |_, kz, _| Complex64::new(0.0, kz)),
        ("D_x", sea.displacements().iter().map(|s| s.x).collect(), |kx, _, k| {
            Complex64::new(0.0, -0.8 * kx / k)
        }),
        ("D_z", sea.displacements().iter().map(|s| s.y).collect(), |_, kz, k| {
            Complex64::new(0.0, -0.8 * kz / k)
        }),
        ("D_xx", sea.displacement_gradients().iter().map(|s| s.x).collect(), |kx, _, k| {
            Complex64::new(0.8 * kx * kx / k, 0.0)
        }),
        ("D_zz", sea.displacement_gradients().iter().map(|s| s.y).collect(), |_, kz, k| {
            Complex64::new(0.8 * kz * kz / k, 0.0)
        }),
        ("D_xz", sea.displacement_gradients().iter().map(|s| s.z).collect(), |kx, kz, k| {
            Complex64::new(0.8 * kx * kz / k, 0.0)
        }),
    ];
    let nn = (n * n) as f64;
    for (name, f, mult) in fields {
        let got = forward(&f, n);
        let (mut err, mut big) = (0.0f64, 0.0f64);
        for idx in 0..n * n {
            let kv = sea.wave_vector(idx);
            let (kx, kz) = (f64::from(kv.x), f64::from(kv.y));
            let k = kx.hypot(kz);
            let want = if k == 0.0 {
                Complex64::new(0.0, 0.0)
            } else {
                mult(kx, kz, k) * c64(spec[idx]) * nn
            };
            err = err.max((got[idx] - want).norm());
            big = big.max(want.norm());
        }
        eprintln!("{name}: max |FFT(field) − N² m(k) h̃| = {err:e} of {big:e}");
        assert!(big > 0.0 && err <= 2e-5 * big, "{name}");
    }
}

#[test]
fn mean_power_over_seeds_follows_the_phillips_spectrum() {
    // |h̃₀|²/P is Exp(1) per bin: the mean of M seeds has mean 1 and
    // variance 1/M, so Σ_bins M (mean/P − 1)² is χ² with one degree per bin.
    let (n, seeds) = (16usize, 400u64);
    let mut sum = vec![0.0f64; n * n];
    let mut p = vec![0.0f64; n * n];
    for seed in 0..seeds {
        let sea =
            Ocean::new(&OceanOptions { seed, wind: [4.0, 3.0], length: 20.0, ..opts(n) }).unwrap();
        for (idx, c) in sea.amplitude0().iter().enumerate() {
            sum[idx] += f64::from(c.norm_sqr());
            let k = sea.wave_vector(idx);
            p[idx] = f64::from(sea.spectrum(k.x, k.y));
        }
    }
    let (mut chi2, mut dof, mut total, mut total_p) = (0.0f64, 0usize, 0.0, 0.0);
    for idx in 0..n * n {
        if p[idx] > 1e-30 {
            let mean = sum[idx] / seeds as f64;
            chi2 += seeds as f64 * (mean / p[idx] - 1.0).powi(2);
            dof += 1;
            total += mean / p[idx];
            total_p += 1.0;
        }
    }
    let z = (chi2 - dof as f64) / (2.0 * dof as f64).sqrt();
    let rel = total / total_p - 1.0;
    let sigma = 1.0 / (seeds as f64 * total_p).sqrt();
    eprintln!(
        "{seeds} seeds, {dof} bins: χ² = {chi2:.1} (z = {z:.2}); mean ratio − 1 = {rel:.2e} \
         (σ = {sigma:.2e})"
    );
    assert!(dof > 100);
    assert!(z.abs() < 5.0, "χ² z-score {z}");
    assert!(rel.abs() < 5.0 * sigma, "{rel}");
}

#[test]
fn dispersion_in_deep_and_shallow_water() {
    let deep = Ocean::new(&opts(4)).unwrap();
    let shallow = Ocean::new(&OceanOptions { depth: Some(0.01), ..opts(4) }).unwrap();
    let mut ratios = Vec::new();
    let deepish = Ocean::new(&OceanOptions { depth: Some(500.0), ..opts(4) }).unwrap();
    let (mut e_deep, mut e_shallow, mut e_deepish) = (0.0f64, 0.0f64, 0.0f64);
    for k in [0.05f32, 0.1, 0.5, 1.0, 3.0] {
        let kd = f64::from(k);
        e_deep = e_deep.max((f64::from(deep.omega(k)) / (9.81 * kd).sqrt() - 1.0).abs());
        // k d ≤ 0.03: tanh(kd)/kd = 1 − (kd)²/3 + …, ω/(k√(gd)) − 1 ≈ −(kd)²/6.
        // In f64 (the f32 `omega` rounds away a 1e-8 correction).
        let g = f64::from(9.81f32);
        let c = shallow.omega_f64(kd) / (kd * (g * f64::from(0.01f32)).sqrt());
        let ratio = (1.0 - c) / (kd * f64::from(0.01f32)).powi(2);
        ratios.push(ratio);
        e_shallow = e_shallow.max(ratio);
        if k >= 0.1 {
            e_deepish =
                e_deepish.max((f64::from(deepish.omega(k)) / (9.81 * kd).sqrt() - 1.0).abs());
        }
    }
    eprintln!(
        "dispersion: deep rel err {e_deep:e}; shallow (1 − ω/(k√gd))/(kd)² = {ratios:.5?} ≤ {e_shallow:.5} \
         (theory 1/6); d = 500 m vs deep {e_deepish:e}"
    );
    assert!(e_deep < 1e-6);
    assert!(ratios.iter().all(|r| (r - 1.0 / 6.0).abs() < 0.005), "{ratios:?}");
    assert!(e_deepish < 1e-6);
    assert_eq!(deep.omega(0.0), 0.0);
    assert_eq!(deep.omega(f32::NAN), 0.0);
}

#[test]
fn patches_tile_seamlessly() {
    let mut sea = Ocean::new(&OceanOptions { choppiness: 1.5, ..opts(32) }).unwrap();
    sea.set_time(4.0);
    let l = f64::from(sea.options().length);
    let (mut worst, mut worst_d, mut worst_field) = (0.0f64, 0.0f64, 0.0f64);
    for s in 0..=40 {
        let s = f64::from(s) / 40.0;
        // u = 1 of this patch against u = 0 of the patch one L further along z.
        let a = sea.partials(1.0, s);
        let b = sea.partials(0.0, s);
        // Height and the across-seam coordinate agree to the bit.
        worst_field =
            worst_field.max((a.point.y - b.point.y).abs().max((a.point.x - b.point.x).abs()));
        worst = worst.max((a.point - (b.point + DVec3::new(0.0, 0.0, l))).length());
        worst_d = worst_d.max((a.du - b.du).length().max((a.dv - b.dv).length()));
        let a = sea.partials(s, 1.0);
        let b = sea.partials(s, 0.0);
        worst_field =
            worst_field.max((a.point.y - b.point.y).abs().max((a.point.z - b.point.z).abs()));
        worst = worst.max((a.point - (b.point + DVec3::new(l, 0.0, 0.0))).length());
        worst_d = worst_d.max((a.du - b.du).length().max((a.dv - b.dv).length()));
    }
    eprintln!(
        "tiling: height/cross coordinate gap {worst_field:e} m, shifted point gap {worst:e} m, \
         partials {worst_d:e}"
    );
    assert!(worst_field <= 1e-6, "{worst_field}");
    // The point is an f32 near L = 100 m: its spacing is 7.6e-6.
    assert!(worst <= 1e-6 * l, "{worst}");
    assert!(worst_d <= 1e-6 * l, "{worst_d}");
    // Nodes are the fields themselves.
    let n = 32;
    let p = sea.point(3.0 / 32.0, 5.0 / 32.0);
    let k = 3 * n + 5;
    let d = sea.displacements()[k];
    let want = DVec3::new(
        5.0 * l / 32.0 + f64::from(d.x),
        f64::from(sea.heights()[k]),
        3.0 * l / 32.0 + f64::from(d.y),
    );
    eprintln!("node point error {:e}", (p - want).length());
    assert!((p - want).length() < 1e-5);
}

#[test]
fn grid_fast_path_matches_point_and_normal_and_faces_up() {
    let mut sea = Ocean::new(&OceanOptions { choppiness: 0.5, ..opts(16) }).unwrap();
    sea.set_time(1.0);
    let us: Vec<f64> = (0..23).map(|a| f64::from(a) / 22.0).collect();
    let vs: Vec<f64> = (0..19).map(|b| f64::from(b) / 18.0).collect();
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    sea.sample_grid(&us, &vs, &mut pts, &mut nrm);
    let mut worst = 0.0f64;
    for (a, &u) in us.iter().enumerate() {
        for (b, &v) in vs.iter().enumerate() {
            let k = a * vs.len() + b;
            worst = worst.max((pts[k] - sea.point(u, v)).length());
            worst = worst.max((nrm[k] - sea.normal(u, v)).length());
            let p = sea.partials(u, v);
            let cross = p.du.cross(p.dv).normalize();
            assert!(nrm[k].y > 0.0);
            assert!((cross - nrm[k]).length() < 1e-5);
        }
    }
    eprintln!("grid vs point: {worst:e}");
    assert!(worst < 1e-9);
    let mut mesh = super::super::WaterMesh::new(9, 9).unwrap();
    mesh.update(&sea);
    assert!(mesh.mesh().positions.iter().all(|p| p.is_finite()));
}

#[test]
fn set_wind_rescales_the_same_draws_and_the_power_follows_the_spectrum() {
    let n = 64;
    let mut sea = Ocean::new(&OceanOptions { wind: [6.0, 0.0], ..opts(n) }).unwrap();
    let before = sea.amplitude0().to_vec();
    sea.set_wind([0.0, 12.0]).unwrap();
    let fresh = Ocean::new(&OceanOptions { wind: [0.0, 12.0], ..opts(n) }).unwrap();
    assert_eq!(sea.amplitude0(), fresh.amplitude0(), "same draws as a fresh sea");
    // Per bin: h̃₀ scales by √(P_new/P_old) (same phase).
    let old = Ocean::new(&OceanOptions { wind: [6.0, 0.0], ..opts(n) }).unwrap();
    let (mut worst, mut sum_h, mut sum_p, mut sum_p2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for idx in 0..n * n {
        let k = sea.wave_vector(idx);
        let (p0, p1) = (old.spectrum(k.x, k.y), sea.spectrum(k.x, k.y));
        if p0 > 1e-30 && p1 > 1e-30 {
            let want = before[idx] * (p1 / p0).sqrt();
            let got = sea.amplitude0()[idx];
            worst = worst.max(f64::from((got - want).norm() / want.norm().max(1e-30)));
        }
        sum_h += f64::from(sea.amplitude0()[idx].norm_sqr());
        sum_p += f64::from(p1);
        sum_p2 += f64::from(p1) * f64::from(p1);
    }
    // Σ|h̃₀|² = Σ P·Exp(1): relative standard deviation √ΣP²/ΣP.
    let sigma = sum_p2.sqrt() / sum_p;
    let rel = sum_h / sum_p - 1.0;
    eprintln!("set_wind: per-bin rescale err {worst:e}; Σ|h̃₀|²/ΣP − 1 = {rel:.3} (σ = {sigma:.3})");
    assert!(worst < 1e-5);
    assert!(rel.abs() < 4.0 * sigma);
    // Parseval: mean h² over the nodes = Σ |h̃(k, t)|².
    sea.set_time(7.0);
    let mut spec = Vec::new();
    sea.spectrum_at_time(7.0, &mut spec);
    let power: f64 = spec.iter().map(|c| f64::from(c.norm_sqr())).sum();
    let ms = sea.heights().iter().map(|&h| f64::from(h).powi(2)).sum::<f64>() / (n * n) as f64;
    eprintln!("Parseval: mean h² {ms:e} vs Σ|h̃|² {power:e}");
    assert!((ms / power - 1.0).abs() < 1e-4);
    // The storm grows the sea: Hs rises with the wind.
    let mut calm = Ocean::new(&OceanOptions { wind: [0.0, 6.0], ..opts(n) }).unwrap();
    calm.set_time(7.0);
    eprintln!("Hs at 6 m/s {} m, at 12 m/s {} m", calm.height_scale(), sea.height_scale());
    assert!(sea.height_scale() > 2.0 * calm.height_scale());
}

#[test]
fn resolved_phillips_power_grows_as_the_fourth_power_of_wind() {
    // ΣP over the grid ≈ (L/2π)² ∫ P d²k = A L_w² L² / (8π) when the grid
    // resolves the spectrum (k_min L_w ≪ 1 ≪ k_max L_w): ∝ V⁴.
    let (n, l) = (256usize, 1000.0f32);
    let mut sums = Vec::new();
    for v in [12.0f32, 24.0] {
        let sea = Ocean::new(&OceanOptions {
            size: n,
            length: l,
            wind: [v, 0.0],
            small_wave: 0.0,
            ..OceanOptions::DEFAULT
        })
        .unwrap();
        let sum: f64 = (0..n * n)
            .map(|idx| {
                let k = sea.wave_vector(idx);
                f64::from(sea.spectrum(k.x, k.y))
            })
            .sum();
        let lw = f64::from(v * v) / 9.81;
        let want = 1e-7 * lw * lw * f64::from(l).powi(2) / (8.0 * std::f64::consts::PI);
        eprintln!("V = {v}: ΣP = {sum:e}, A L_w² L²/(8π) = {want:e}, ratio {}", sum / want);
        assert!((sum / want - 1.0).abs() < 0.03);
        sums.push(sum);
    }
    let ratio = sums[1] / sums[0];
    eprintln!("ΣP(24 m/s)/ΣP(12 m/s) = {ratio} (V⁴: 16)");
    assert!((ratio / 16.0 - 1.0).abs() < 0.03);
}

#[test]
fn jonswap_with_gamma_one_has_the_pierson_moskowitz_variance() {
    // γ = 1: m₀ = ∫ α g² ω⁻⁵ e^{−5/4 (ω_p/ω)⁴} dω = α g² / (5 ω_p⁴); the
    // ensemble mean square height on the grid is 2ΣP. The grid (10 bins to
    // the peak, k_max/k_p ≈ 12.8) misses ≈ 0.8 % in the tail.
    let (v, fetch, g) = (10.0f64, 100_000.0f64, 9.81f64);
    let n = 256;
    let sea = Ocean::new(&OceanOptions {
        size: n,
        length: 600.0,
        wind: [v as f32, 0.0],
        small_wave: 0.0,
        spectrum: Spectrum::Jonswap { gamma: 1.0, fetch: fetch as f32 },
        ..OceanOptions::DEFAULT
    })
    .unwrap();
    let sum: f64 = (0..n * n)
        .map(|idx| {
            let k = sea.wave_vector(idx);
            f64::from(sea.spectrum(k.x, k.y))
        })
        .sum();
    let alpha = 0.076 * (v * v / (fetch * g)).powf(0.22);
    let wp = 22.0 * (g * g / (v * fetch)).cbrt();
    let m0 = alpha * g * g / (5.0 * wp.powi(4));
    eprintln!("JONSWAP γ=1: 2ΣP = {:e} m², m₀ = {m0:e} m², ratio {}", 2.0 * sum, 2.0 * sum / m0);
    assert!((2.0 * sum / m0 - 1.0).abs() < 0.03);
    let peaked = Ocean::new(&OceanOptions {
        spectrum: Spectrum::Jonswap { gamma: 3.3, fetch: fetch as f32 },
        ..*sea.options()
    })
    .unwrap();
    let sum33: f64 = (0..n * n)
        .map(|idx| {
            let k = peaked.wave_vector(idx);
            f64::from(peaked.spectrum(k.x, k.y))
        })
        .sum();
    eprintln!("γ = 3.3: m₀ ratio to γ = 1: {}", sum33 / sum);
    assert!(sum33 / sum > 1.2 && sum33 / sum < 2.5);
}

#[test]
fn jacobian_averages_to_one_and_is_one_without_chop() {
    let mut sea =
        Ocean::new(&OceanOptions { choppiness: 1.0, amplitude: 4e-7, ..opts(64) }).unwrap();
    sea.set_time(9.0);
    let j = sea.jacobian();
    let mean = j.iter().map(|&x| f64::from(x)).sum::<f64>() / j.len() as f64;
    let min = j.iter().fold(f32::INFINITY, |m, &x| m.min(x));
    eprintln!("mean J − 1 = {:e}, min J = {min}", mean - 1.0);
    assert!((mean - 1.0).abs() < 1e-5);
    assert!(min < 0.9, "the choppy sea compresses somewhere");
    let mut flat = Ocean::new(&OceanOptions { choppiness: 0.0, ..opts(16) }).unwrap();
    flat.set_time(9.0);
    assert!(flat.jacobian().iter().all(|&x| x == 1.0));
    assert!(flat.displacements().iter().all(|&d| d == Vec2::ZERO));
}

#[test]
fn bad_input_names_the_field() {
    let cases: Vec<(&str, OceanOptions)> = vec![
        ("size", OceanOptions { size: 48, ..opts(16) }),
        ("size", OceanOptions { size: 2, ..opts(16) }),
        ("size", OceanOptions { size: 2048, ..opts(16) }),
        ("length", OceanOptions { length: f32::NAN, ..opts(16) }),
        ("length", OceanOptions { length: -1.0, ..opts(16) }),
        ("wind", OceanOptions { wind: [0.0, 0.0], ..opts(16) }),
        ("wind", OceanOptions { wind: [f32::INFINITY, 0.0], ..opts(16) }),
        ("amplitude", OceanOptions { amplitude: -1.0, ..opts(16) }),
        ("small_wave", OceanOptions { small_wave: -0.1, ..opts(16) }),
        ("depth", OceanOptions { depth: Some(-2.0), ..opts(16) }),
        ("depth", OceanOptions { depth: Some(0.0), ..opts(16) }),
        ("choppiness", OceanOptions { choppiness: f32::NAN, ..opts(16) }),
        ("gravity", OceanOptions { gravity: 0.0, ..opts(16) }),
        (
            "spectrum.gamma",
            OceanOptions { spectrum: Spectrum::Jonswap { gamma: 0.5, fetch: 1e4 }, ..opts(16) },
        ),
        (
            "spectrum.fetch",
            OceanOptions { spectrum: Spectrum::Jonswap { gamma: 3.3, fetch: 0.0 }, ..opts(16) },
        ),
    ];
    for (name, o) in cases {
        match Ocean::new(&o) {
            Err(SimError::Parameter(e)) => {
                eprintln!("{name}: {e}");
                assert_eq!(e.name(), name);
            }
            other => panic!("{name}: expected a parameter error, got {other:?}"),
        }
    }
    // Within the power-of-two range but past a lowered vertex limit.
    let small = Limits { max_vertices: 1000, ..Limits::DEFAULT };
    let e = small.scope(|| Ocean::new(&opts(64))).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(e, SimError::Limit(_)));
    let mut sea = Ocean::new(&opts(8)).unwrap();
    assert!(
        matches!(sea.set_wind([0.0, 0.0]), Err(SimError::Parameter(ref e)) if e.name() == "wind")
    );
    assert!(sea.set_wind([f32::NAN, 1.0]).is_err());
    assert_eq!(sea.options().wind, [12.0, 0.0]);
}

#[test]
fn a_day_old_sea_is_finite_and_accurate() {
    let mut sea = Ocean::new(&OceanOptions { depth: Some(20.0), ..opts(32) }).unwrap();
    let t = 1e5f32;
    sea.set_time(t);
    let finite = sea.heights().iter().all(|h| h.is_finite())
        && sea.slopes().iter().all(|s| s.is_finite())
        && sea.displacements().iter().all(|s| s.is_finite())
        && sea.displacement_gradients().iter().all(|s| s.is_finite())
        && sea.jacobian().iter().all(|s| s.is_finite());
    assert!(finite);
    // The phase against f64 from scratch.
    let mut out = Vec::new();
    sea.spectrum_at_time(t, &mut out);
    let n = 32;
    let (mut worst, mut big) = (0.0f64, 0.0f64);
    for idx in 0..n * n {
        let m = ((n - idx / n) % n) * n + (n - idx % n) % n;
        let k = k_of(idx, n, 100.0);
        let w = (f64::from(9.81f32) * k * (k * 20.0).tanh()).sqrt();
        let e = Complex64::from_polar(1.0, w * 1e5);
        let want = c64(sea.amplitude0()[idx]) * e + c64(sea.amplitude0()[m]).conj() * e.conj();
        worst = worst.max((c64(out[idx]) - want).norm());
        big = big.max(want.norm());
    }
    // ω in f64 on both sides: ω t at t = 1e5 s amplifies its rounding only
    // to ~1e-10 rad.
    eprintln!("t = 1e5 s: phase error {worst:e} of {big:e}; Hs {}", sea.height_scale());
    assert!(worst <= 1e-5 * big);
    assert!(sea.max_imaginary() <= 1e-6 * sea.height_scale());
    sea.set_time(f32::NAN);
    assert_eq!(sea.time(), 0.0);
}

#[test]
fn same_options_give_bit_identical_seas() {
    let mut a = Ocean::new(&opts(32)).unwrap();
    let mut b = Ocean::new(&opts(32)).unwrap();
    a.set_time(12.5);
    b.set_time(12.5);
    assert_eq!(a.heights(), b.heights());
    assert_eq!(a.jacobian(), b.jacobian());
    let c = Ocean::new(&OceanOptions { seed: 2, ..opts(32) }).unwrap();
    assert_ne!(a.amplitude0(), c.amplitude0());
    // The default sea: a few decimetres.
    let d = Ocean::new(&OceanOptions::DEFAULT).unwrap();
    eprintln!("default sea: Hs = {} m at t = 0", d.height_scale());
    assert!(d.height_scale() > 0.1 && d.height_scale() < 1.0);
    assert_eq!(d.extent(), Extent { x: [0.0, 100.0], z: [0.0, 100.0] });
}
