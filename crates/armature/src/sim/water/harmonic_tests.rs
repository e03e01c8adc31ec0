use super::*;
use crate::rng::SplitMix64;

fn random_map(seed: u64, w: usize, h: usize) -> (Vec<f32>, Vec<f32>, HarmonicMap) {
    let mut rng = SplitMix64::new(seed);
    let a: Vec<f32> = (0..w * h).map(|_| rng.f32_in(0.0, 1.0)).collect();
    let p: Vec<f32> = (0..w * h).map(|_| rng.f32_in(0.0, std::f32::consts::TAU)).collect();
    let m = HarmonicMap::from_texels(w, h, &a, &p).unwrap();
    (a, p, m)
}

fn extent() -> Extent {
    Extent::new([-4.0, 12.0], [1.0, 9.0]).unwrap()
}

/// Circular distance between two phases.
fn phase_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

#[test]
fn every_vertex_has_the_period_two_pi_over_omega() {
    let (_, _, map) = random_map(1, 8, 8);
    let omega = 2.3f32;
    let sea = Harmonic::from_map(extent(), omega, map).unwrap();
    let p = sea.period();
    assert!((f64::from(p) - TAU / 2.3f64).abs() < 1e-6);
    let mut worst_ratio = 0.0f64;
    let mut worst = 0.0f64;
    for t in [0.0f32, 0.37, 5.0, 123.4, 4567.8, 1.0e5] {
        let t2 = t + p;
        // The f32 sum is not exactly t + 2π/ω: that drift, times ω, is the
        // rounding of the phase argument; plus the two f32 roundings of the
        // reduced phase and of sin/cos.
        let drift = (f64::from(t2) - f64::from(t) - TAU / f64::from(omega)).abs();
        for i in 0..33 {
            for j in 0..33 {
                let (x, z) = extent().world(i as f64 / 32.0, j as f64 / 32.0);
                let (a, b) = (sea.height(x, z, t), sea.height(x, z, t2));
                let amp = f64::from(sea.amplitude(x, z).0[0].hypot(sea.amplitude(x, z).0[1]));
                let tol = amp * (f64::from(omega) * drift + 1.2e-6) + 2.4e-7;
                let err = f64::from(a - b).abs();
                worst = worst.max(err);
                worst_ratio = worst_ratio.max(err / tol);
                assert!(err <= tol, "t = {t}, ({x}, {z}): {a} vs {b}, tol {tol:.2e}");
            }
        }
    }
    eprintln!("h(t + 2π/ω) − h(t): worst {worst:.2e} (at t = 1e5, where t + P drifts by an f32 ulp), at most {:.2}% of the rounding tolerance", 100.0 * worst_ratio);
}

#[test]
fn the_map_interpolates_complex_amplitudes_without_a_phase_seam() {
    // Phases just either side of 2π: the blend is phase ≈ 0, not π.
    let m =
        HarmonicMap::from_texels(2, 1, &[1.0, 1.0], &[0.05, std::f32::consts::TAU - 0.05]).unwrap();
    let (a, p) = m.lookup(0.5, 0.5);
    eprintln!(
        "midpoint of phases 0.05 and 2π − 0.05: amplitude {a} (cos 0.05 = {}), phase {p}",
        0.05f32.cos()
    );
    assert!((a - 0.05f32.cos()).abs() < 1e-6);
    assert!(phase_gap(f64::from(p), 0.0) < 1e-6);
    // Texel centres read back exactly (to f32), and the border is clamped.
    let (amp, ph, m) = random_map(2, 5, 3);
    let mut worst = 0.0f64;
    for j in 0..3 {
        for i in 0..5 {
            let (s, t) = ((i as f32 + 0.5) / 5.0, (j as f32 + 0.5) / 3.0);
            let (a, p) = m.lookup(s, t);
            let k = j * 5 + i;
            worst = worst.max(f64::from(a - amp[k]).abs());
            assert!((a - amp[k]).abs() < 1e-5);
            assert!(phase_gap(f64::from(p), f64::from(ph[k])) < 2e-5 / f64::from(amp[k]).max(1e-3));
        }
    }
    eprintln!("texel-centre amplitudes: worst {worst:.1e}");
    assert_eq!(m.lookup(-1.0, 0.0), m.lookup(0.0, 0.1));
    assert_eq!(m.lookup(2.0, 2.0), m.lookup(0.95, 0.9));
    assert_eq!(m.size(), (5, 3));
}

#[test]
fn analytic_slope_matches_differences() {
    let (_, _, map) = random_map(3, 6, 4);
    let sea = Harmonic::from_map(extent(), 1.1, map).unwrap();
    let e = extent();
    let mut rng = SplitMix64::new(4);
    let d = 1e-3f32;
    let (mut worst, mut n) = (0.0f64, 0);
    for _ in 0..4000 {
        let (u, v) = (rng.f64_in(0.0, 1.0), rng.f64_in(0.0, 1.0));
        let (x, z) = e.world(u, v);
        let t = rng.f32_in(0.0, 10.0);
        // The bilinear slope jumps across texel-centre lines: stay off them.
        let sx = (x - e.x[0]) / e.width() * 6.0 - 0.5;
        let sz = (z - e.z[0]) / e.depth() * 4.0 - 0.5;
        let off = |s: f32, n: f32| (s - s.round()).abs() > 0.01 && s > 0.01 && s < n - 1.01;
        if !(off(sx, 6.0) && off(sz, 4.0)) {
            continue;
        }
        let s = sea.sample(x, z, t);
        let fx = f64::from(sea.height(x + d, z, t) - sea.height(x - d, z, t)) / f64::from(2.0 * d);
        let fz = f64::from(sea.height(x, z + d, t) - sea.height(x, z - d, t)) / f64::from(2.0 * d);
        worst = worst.max((f64::from(s.d_x.y) - fx).abs()).max((f64::from(s.d_z.y) - fz).abs());
        n += 1;
    }
    eprintln!("{n} samples: slope vs central differences worst {worst:.2e}");
    assert!(n > 1000);
    assert!(worst < 2e-3, "{worst}");
    // The function source: y = A(x) cos(ωt + φ(x)) with A = 0.2 + 0.01 x, φ = 0.3 z.
    let f = Harmonic::from_fn(extent(), 1.5, 1.0, |x, z| (0.2 + 0.01 * x, 0.3 * z)).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        let (x, z, t) = (rng.f32_in(-3.0, 11.0), rng.f32_in(1.5, 8.5), rng.f32_in(0.0, 10.0));
        let s = f.sample(x, z, t);
        let (a, ph) = (0.2 + 0.01 * f64::from(x), 0.3 * f64::from(z));
        let arg = 1.5 * f64::from(t) + ph;
        let want = [a * arg.cos(), 0.01 * arg.cos(), -0.3 * a * arg.sin()];
        let got = [s.position.y, s.d_x.y, s.d_z.y].map(f64::from);
        for (g, w) in got.iter().zip(want) {
            worst = worst.max((g - w).abs());
        }
    }
    eprintln!("from_fn against the closed form (height, slopes): worst {worst:.2e}");
    assert!(worst < 1e-3);
}

#[test]
fn from_fn_clamps_amplitudes_and_zeroes_non_finite_values() {
    let f = Harmonic::from_fn(extent(), 1.0, 0.5, |x, _| {
        if x < 0.0 {
            (f32::NAN, 0.0)
        } else if x < 4.0 {
            (3.0, 0.0)
        } else {
            (-1.0, f32::INFINITY)
        }
    })
    .unwrap();
    assert_eq!(f.height(-2.0, 3.0, 0.0), 0.0);
    assert_eq!(f.height(2.0, 3.0, 0.0), 0.5);
    assert_eq!(f.height(8.0, 3.0, 0.0), 0.0);
    assert_eq!(f.height_bound(), 0.5);
    let mut rng = SplitMix64::new(6);
    let (_, _, map) = random_map(5, 7, 7);
    let sea = Harmonic::from_map(extent(), 3.0, map.clone()).unwrap();
    assert_eq!(sea.height_bound(), map.max_amplitude());
    for _ in 0..20_000 {
        let s =
            sea.sample(rng.f32_in(-10.0, 20.0), rng.f32_in(-5.0, 15.0), rng.f32_in(-100.0, 100.0));
        assert!(s.position.y.abs() <= sea.height_bound() && s.d_x.is_finite());
    }
}

#[test]
fn bad_parameters_are_named() {
    let (_, _, map) = random_map(1, 2, 2);
    for omega in [0.0f32, -1.0, f32::NAN, f32::INFINITY, 1e-45] {
        let e = Harmonic::from_map(extent(), omega, map.clone()).unwrap_err();
        assert!(matches!(e, SimError::Parameter(p) if p.name() == "omega"), "{omega}");
    }
    let e = HarmonicMap::from_texels(2, 1, &[0.1, f32::NAN], &[0.0, 0.0]).unwrap_err();
    assert_eq!(e.to_string(), "texels[1].amplitude must be non-negative and finite, got NaN");
    let e = HarmonicMap::from_texels(2, 1, &[0.1, 0.1], &[0.0, f32::INFINITY]).unwrap_err();
    assert!(matches!(e, SimError::Field { ref field, .. } if field == "texels[1].phase"));
    assert!(HarmonicMap::from_texels(2, 2, &[0.1; 3], &[0.0; 4]).is_err());
    assert!(HarmonicMap::from_texels(0, 2, &[], &[]).is_err());
    let e = Limits { max_vertices: 3, ..Limits::DEFAULT }
        .scope(|| HarmonicMap::from_texels(2, 2, &[0.1; 4], &[0.0; 4]).unwrap_err());
    assert!(matches!(e, SimError::Limit(_)));
    assert!(Harmonic::from_fn(extent(), 1.0, -1.0, |_, _| (0.0, 0.0)).is_err());
}

#[cfg(feature = "io")]
mod png_maps {
    use super::*;

    fn encode(w: u32, h: u32, color: png::ColorType, depth: png::BitDepth, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(color);
            enc.set_depth(depth);
            if color == png::ColorType::Indexed {
                enc.set_palette(vec![0u8, 0, 0, 255, 255, 255]);
            }
            let mut wr = enc.write_header().unwrap();
            wr.write_image_data(data).unwrap();
        }
        out
    }

    fn texture(e: SimError) -> String {
        match e {
            SimError::Texture { what } => what,
            other => panic!("expected a texture error, got {other:?}"),
        }
    }

    #[test]
    fn amplitudes_and_phases_read_back_from_a_png_at_texel_centres() {
        let (amp, ph, m) = random_map(7, 9, 6);
        let bytes = m.to_png(1.0);
        let back = HarmonicMap::from_png(&bytes, 1.0).unwrap();
        assert_eq!(back.size(), (9, 6));
        let (mut wa, mut wp) = (0.0f64, 0.0f64);
        for j in 0..6 {
            for i in 0..9 {
                let (a, p) = back.lookup((i as f32 + 0.5) / 9.0, (j as f32 + 0.5) / 6.0);
                let k = j * 9 + i;
                wa = wa.max(f64::from(a - amp[k]).abs());
                if amp[k] > 0.05 {
                    wp = wp.max(phase_gap(f64::from(p), f64::from(ph[k])));
                }
            }
        }
        eprintln!(
            "8-bit round trip: amplitude error {wa:.2e} (≤ 1/510), phase error {wp:.2e} (≤ π/256)"
        );
        assert!(wa <= 1.0 / 510.0 + 1e-5);
        assert!(wp <= std::f64::consts::PI / 256.0 + 1e-4);
        // A 16-bit RGBA file with known samples reads exactly.
        let vals: [(u16, u16); 4] = [(0, 0), (65535, 16384), (32768, 32768), (1000, 65535)];
        let mut data = Vec::new();
        for &(r, g) in &vals {
            for s in [r, g, 7, 65535] {
                data.extend_from_slice(&s.to_be_bytes());
            }
        }
        let bytes = encode(2, 2, png::ColorType::Rgba, png::BitDepth::Sixteen, &data);
        let m = HarmonicMap::from_png_sized(&bytes, 2.0, 2, 2).unwrap();
        for (k, &(r, g)) in vals.iter().enumerate() {
            let (i, j) = (k % 2, k / 2);
            let (a, p) = m.lookup((i as f32 + 0.5) / 2.0, (j as f32 + 0.5) / 2.0);
            let wa = 2.0 * f64::from(r) / 65535.0;
            let wp = TAU * f64::from(g) / 65536.0;
            assert!((f64::from(a) - wa).abs() < 1e-6, "{a} vs {wa}");
            if wa > 0.0 {
                assert!(phase_gap(f64::from(p), wp) < 1e-5, "{p} vs {wp}");
            }
        }
        // Gray: amplitude only, phase 0.
        let bytes = encode(3, 1, png::ColorType::Grayscale, png::BitDepth::Eight, &[0, 51, 255]);
        let m = HarmonicMap::from_png(&bytes, 1.0).unwrap();
        let (a, p) = m.lookup(0.5, 0.5);
        assert!((a - 0.2).abs() < 1e-6 && p == 0.0);
        let bytes = encode(1, 1, png::ColorType::GrayscaleAlpha, png::BitDepth::Eight, &[255, 0]);
        assert_eq!(HarmonicMap::from_png(&bytes, 0.5).unwrap().lookup(0.5, 0.5).0, 0.5);
    }

    #[test]
    fn wrong_format_size_or_corrupt_pngs_are_texture_errors() {
        let bytes = encode(2, 1, png::ColorType::Indexed, png::BitDepth::Eight, &[0, 1]);
        let e = texture(HarmonicMap::from_png(&bytes, 1.0).unwrap_err());
        eprintln!("{e}");
        assert!(e.contains("palette"));
        let bytes = encode(2, 1, png::ColorType::Grayscale, png::BitDepth::Four, &[0x1f]);
        let e = texture(HarmonicMap::from_png(&bytes, 1.0).unwrap_err());
        eprintln!("{e}");
        assert!(e.contains("Four"));
        let (_, _, m) = random_map(8, 4, 4);
        let good = m.to_png(1.0);
        let e = texture(HarmonicMap::from_png_sized(&good, 1.0, 8, 4).unwrap_err());
        eprintln!("{e}");
        assert_eq!(e, "expected 8 × 4 texels, got 4 × 4");
        assert!(HarmonicMap::from_png_sized(&good, 1.0, 4, 4).is_ok());
        // Corrupt: not a PNG, truncated, a flipped byte in the data.
        texture(HarmonicMap::from_png(b"not a png at all", 1.0).unwrap_err());
        texture(HarmonicMap::from_png(&good[..good.len() / 2], 1.0).unwrap_err());
        texture(HarmonicMap::from_png(&[], 1.0).unwrap_err());
        let mut bad = good.clone();
        let n = bad.len();
        bad[n - 20] ^= 0xff;
        texture(HarmonicMap::from_png(&bad, 1.0).unwrap_err());
        // Limits: texels and decoded bytes.
        let e = Limits { max_vertices: 15, ..Limits::DEFAULT }
            .scope(|| texture(HarmonicMap::from_png(&good, 1.0).unwrap_err()));
        eprintln!("{e}");
        assert!(e.contains("max_vertices"));
        let e = Limits { max_decoded_bytes: 40, ..Limits::DEFAULT }
            .scope(|| HarmonicMap::from_png(&good, 1.0).unwrap_err());
        texture(e);
        assert!(HarmonicMap::from_png(&good, f32::NAN).is_err());
    }
}
