//! Tests of particle self-collision: the pair correction, its mass
//! weighting, exclusions, the hash against brute force, and convergence on
//! 10 000 particles.

use super::*;
use crate::rng::SplitMix64;

const H: f32 = 0.01;

fn random_points(rng: &mut SplitMix64, n: usize, side: f32) -> Vec<Vec3> {
    (0..n)
        .map(|_| {
            Vec3::new(rng.f32_in(0.0, side), rng.f32_in(0.0, side), rng.f32_in(0.0, side))
                - Vec3::splat(side / 2.0)
        })
        .collect()
}

/// All non-excluded pairs closer than the thickness, by testing every pair.
fn brute_pairs(hash: &SelfCollision, x: &[Vec3]) -> Vec<[u32; 2]> {
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            if !hash.is_excluded(i, j) && x[i].distance(x[j]) < hash.thickness() {
                out.push([i as u32, j as u32]);
            }
        }
    }
    out
}

/// The closest non-excluded pair that is not pinned at both ends (sort and
/// sweep along x): its distance.
fn closest_pair(hash: &SelfCollision, x: &[Vec3], inv_mass: &[f32]) -> f32 {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].x.total_cmp(&x[b].x));
    let mut best = f32::INFINITY;
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if x[j].x - x[i].x >= best.min(hash.thickness()) {
                break;
            }
            if !hash.is_excluded(i, j) && (inv_mass[i] > 0.0 || inv_mass[j] > 0.0) {
                best = best.min(x[i].distance(x[j]));
            }
        }
    }
    best
}

#[test]
fn two_crossing_particles_part_to_the_thickness_by_their_masses() {
    let rest = [Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)];
    let mut hash = SelfCollision::new(&rest, H).unwrap();
    // Equal masses: equal and opposite moves, the middle stays.
    let (a, b) = (Vec3::new(0.3, 0.2, 0.1), Vec3::new(0.302, 0.201, 0.1));
    let mut x = [a, b];
    assert_eq!(hash.resolve(&mut x, &[1.0, 1.0]), 1);
    assert!((x[0].distance(x[1]) - H).abs() < 1e-6, "{x:?}");
    assert!(((x[0] + x[1]) - (a + b)).length() < 1e-6, "{x:?}");
    assert!(((x[0] - a).length() - (x[1] - b).length()).abs() < 1e-7);
    // Along their join, away from each other.
    assert!((x[1] - x[0]).normalize().distance((b - a).normalize()) < 1e-5);
    // Masses 3 and 1 (inverse 1/3 and 1): momentum kept, m·Δx equal and opposite.
    let mut x = [a, b];
    hash.resolve(&mut x, &[1.0 / 3.0, 1.0]);
    let (da, db) = (x[0] - a, x[1] - b);
    assert!((3.0 * da + db).length() < 1e-7, "{da} {db}");
    assert!((x[0].distance(x[1]) - H).abs() < 1e-6);
    // A pinned particle does not move; the other takes the whole correction.
    let mut x = [a, b];
    hash.resolve(&mut x, &[0.0, 1.0]);
    assert_eq!(x[0], a);
    assert!((x[0].distance(x[1]) - H).abs() < 1e-6);
    // Two pinned particles are left alone.
    let mut x = [a, b];
    assert_eq!(hash.resolve(&mut x, &[0.0, 0.0]), 0);
    assert_eq!(x, [a, b]);
    // Coincident particles part along their rest join.
    let mut x = [a, a];
    hash.resolve(&mut x, &[1.0, 1.0]);
    assert!((x[1] - x[0] - Vec3::new(H, 0.0, 0.0)).length() < 1e-6, "{x:?}");
    // Already apart: nothing to do.
    let mut x = [a, a + Vec3::new(0.0, H * 1.01, 0.0)];
    assert_eq!(hash.resolve(&mut x, &[1.0, 1.0]), 0);
}

#[test]
fn pairs_close_at_rest_are_excluded() {
    // A row of particles at half the thickness: neighbours and next-but-one
    // neighbours are excluded, the rest collide.
    let rest: Vec<Vec3> = (0..6).map(|i| Vec3::new(i as f32 * 0.4 * H, 0.0, 0.0)).collect();
    let mut hash = SelfCollision::new(&rest, H).unwrap();
    assert!(hash.is_excluded(0, 1) && hash.is_excluded(0, 2) && hash.is_excluded(3, 3));
    assert!(!hash.is_excluded(0, 3) && !hash.is_excluded(2, 5));
    assert!(hash.is_excluded(0, 99), "out of range");
    // Squeezed to 0.15 of the thickness apart: only pairs three or more apart collide.
    let x: Vec<Vec3> = rest.iter().map(|p| *p * 0.375).collect();
    let mut pairs = Vec::new();
    hash.find_pairs(&x, &mut pairs);
    assert_eq!(pairs, vec![[0, 3], [0, 4], [0, 5], [1, 4], [1, 5], [2, 5]]);
    // Three particles all close at rest: squeezed, nothing moves.
    let mut trio = SelfCollision::new(&rest[..3], H).unwrap();
    let mut x: Vec<Vec3> = rest[..3].iter().map(|p| *p * 0.1).collect();
    let before = x.clone();
    assert_eq!(trio.resolve(&mut x, &[1.0; 3]), 0);
    assert_eq!(x, before);
}

#[test]
fn the_hash_finds_the_same_pairs_as_brute_force() {
    let mut rng = SplitMix64::new(1);
    for (n, side, seed_rest) in [(500, 0.08, true), (500, 0.2, false), (64, 0.02, true)] {
        let x = random_points(&mut rng, n, side);
        // Rest positions: a jittered copy (some pairs excluded) or far apart (none).
        let rest: Vec<Vec3> = if seed_rest {
            x.iter().map(|p| *p + Vec3::new(rng.f32_in(-H, H), 0.0, 0.0)).collect()
        } else {
            (0..n).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect()
        };
        let mut hash = SelfCollision::new(&rest, H).unwrap();
        let mut pairs = Vec::new();
        hash.find_pairs(&x, &mut pairs);
        let want = brute_pairs(&hash, &x);
        assert!(want.len() > 20, "{} pairs: a test with something to find", want.len());
        assert_eq!(pairs, want, "n = {n}, side = {side}");
        // Far from the origin and across negative cells the same holds.
        let shifted: Vec<Vec3> = x.iter().map(|p| *p + Vec3::new(-1234.5, 77.0, -0.003)).collect();
        hash.find_pairs(&shifted, &mut pairs);
        assert_eq!(pairs, brute_pairs(&hash, &shifted));
    }
}

#[test]
fn ten_thousand_particles_in_a_box_end_apart() {
    let mut rng = SplitMix64::new(4);
    let n = 10_000;
    let mut x = random_points(&mut rng, n, 0.5);
    let rest = random_points(&mut rng, n, 0.5);
    let inv_mass: Vec<f32> = (0..n).map(|i| if i % 50 == 0 { 0.0 } else { 1.0 }).collect();
    let mut hash = SelfCollision::new(&rest, H).unwrap();
    let before = closest_pair(&hash, &x, &inv_mass);
    assert!(before < 0.2 * H, "the random box starts with overlaps: {before}");
    let pinned: Vec<Vec3> = x.iter().step_by(50).copied().collect();
    let mut passes = Vec::new();
    for _ in 0..8 {
        let c = hash.resolve(&mut x, &inv_mass);
        passes.push(c);
        if closest_pair(&hash, &x, &inv_mass) >= H * (1.0 - 1e-3) {
            break;
        }
    }
    let after = closest_pair(&hash, &x, &inv_mass);
    assert!(after >= H * (1.0 - 1e-3), "closest pair {after} after passes {passes:?}");
    assert!(passes[0] > 1000, "first pass corrected {passes:?}");
    let still: Vec<Vec3> = x.iter().step_by(50).copied().collect();
    assert_eq!(pinned, still, "pinned particles moved");
}

#[test]
fn bad_input_is_a_typed_error_naming_the_field() {
    let rest = [Vec3::ZERO];
    for t in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let e = SelfCollision::new(&rest, t).unwrap_err();
        assert_eq!(e.name(), "thickness", "{t}");
        assert!(matches!(e, ParameterError::Scalar { .. }));
    }
    assert_eq!(
        SelfCollision::new(&rest, -1.0).unwrap_err().to_string(),
        "thickness must be positive and finite, got -1"
    );
    assert_eq!(SelfCollision::new(&rest, 1e-45).unwrap_err().name(), "thickness");
    let e = SelfCollision::new(&[Vec3::ZERO, Vec3::new(0.0, f32::NAN, 0.0)], H).unwrap_err();
    assert_eq!(e.name(), "rest_positions");
    // Mismatched lengths and non-finite positions: no panic, no NaN spread.
    let mut hash = SelfCollision::new(&[Vec3::ZERO, Vec3::X, Vec3::Y], H).unwrap();
    let mut x = [Vec3::ZERO, Vec3::NAN];
    assert_eq!(hash.resolve(&mut x, &[1.0, 1.0, 1.0, 1.0]), 0);
    assert_eq!(x[0], Vec3::ZERO);
    let mut x = [Vec3::ZERO, Vec3::splat(f32::MAX), Vec3::new(0.001, 0.0, 0.0)];
    // NaN and negative inverse masses read as pinned: only particle 0 moves.
    assert_eq!(hash.resolve(&mut x, &[1.0, f32::NAN, -1.0]), 1);
    assert_eq!(x[2], Vec3::new(0.001, 0.0, 0.0));
    assert!((x[0].distance(x[2]) - H).abs() < 1e-6, "{x:?}");
    let empty = SelfCollision::new(&[], H).unwrap();
    assert!(empty.is_empty());
    assert_eq!(empty.len(), 0);
}
