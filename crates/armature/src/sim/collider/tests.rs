//! Tests of the particle colliders: closed-form distances, exact push-out,
//! no tunnelling at 50 m/s, random paths through a sphere and a torus,
//! Coulomb friction, moving colliders, the broad phase and bad input.

use super::*;
use crate::collide::{PointQuery, Ray, RayCast};
use crate::mesh::{tessellate, Mesh, TessellationOptions};
use crate::rng::SplitMix64;
use crate::surface::lathe::Caps;
use crate::surface::{Lathe, LatheOptions, Profile};
use glam::{DVec2, DVec3};

const H: f32 = 0.01;

fn vec_in(rng: &mut SplitMix64, lo: f32, hi: f32) -> Vec3 {
    Vec3::new(rng.f32_in(lo, hi), rng.f32_in(lo, hi), rng.f32_in(lo, hi))
}

fn unit(rng: &mut SplitMix64) -> Vec3 {
    loop {
        let v = vec_in(rng, -1.0, 1.0);
        if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

/// The axis-aligned box `[-half, half]`, 12 outward-wound triangles.
fn box_mesh(half: Vec3) -> Mesh {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { -half.x } else { half.x },
            if i & 2 == 0 { -half.y } else { half.y },
            if i & 4 == 0 { -half.z } else { half.z },
        )
    };
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let mut indices = Vec::new();
    for [a, b, c, d] in quads {
        indices.extend_from_slice(&[a, b, c, a, c, d]);
    }
    Mesh { positions: (0..8).map(c).collect(), indices, ..Mesh::default() }
}

/// Signed distance of the box `[-half, half]` (closed form).
fn box_sdf(p: Vec3, half: Vec3) -> f32 {
    let q = p.abs() - half;
    q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
}

fn box_collider(half: Vec3) -> Collider {
    let m = box_mesh(half);
    assert!(crate::mesh::test_support::signed_volume(&m) > 0.0, "the box is wound outward");
    Collider::mesh(Arc::new(MeshBvh::new(&m).unwrap()))
}

/// The capped unit cylinder about +y, y ∈ [0, 1], as a frustum stack (exact).
fn cylinder_stack() -> Arc<FrustumStack> {
    let profile = Profile::polyline(vec![DVec2::new(0.0, 1.0), DVec2::new(1.0, 1.0)]);
    let lathe = Lathe::new(profile, LatheOptions::DEFAULT.with_caps(Caps::BOTH)).unwrap();
    Arc::new(FrustumStack::new(&lathe, 1).unwrap())
}

fn torus_bvh(segments: (usize, usize)) -> MeshBvh {
    let s = crate::surface::torus(DVec3::ZERO, DVec3::Y, 1.0, 0.3).unwrap();
    let mut m = Mesh::new();
    tessellate(&s, &TessellationOptions::uniform(segments.0, segments.1), &mut m).unwrap();
    MeshBvh::new(&m).unwrap()
}

/// The torus about +y through the origin, radii 1 and 0.3 (closed form).
fn torus_sdf(p: Vec3) -> f32 {
    let q = Vec2Like(p.x.hypot(p.z) - 1.0, p.y);
    q.0.hypot(q.1) - 0.3
}
struct Vec2Like(f32, f32);

/// Each shape with a point `q` on its surface and the outward normal there.
fn shapes() -> Vec<(&'static str, Collider, Vec3, Vec3)> {
    let n = Vec3::new(1.0, 2.0, -0.5).normalize();
    let half = Vec3::new(0.5, 0.3, 0.2);
    vec![
        (
            "plane",
            Collider::plane(Vec3::new(0.3, -0.2, 0.1), n).unwrap(),
            Vec3::new(0.3, -0.2, 0.1),
            n,
        ),
        (
            "sphere",
            Collider::sphere(Vec3::new(0.2, 0.1, 0.0), 0.7).unwrap(),
            Vec3::new(0.2, 0.1, 0.0) + n * 0.7,
            n,
        ),
        (
            "capsule side",
            Collider::capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0.4).unwrap(),
            Vec3::new(0.3, 0.4 * 0.6, 0.4 * 0.8),
            Vec3::new(0.0, 0.6, 0.8),
        ),
        (
            "capsule end",
            Collider::capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0.4).unwrap(),
            Vec3::new(1.0, 0.0, 0.0) + n * 0.4,
            n,
        ),
        ("box mesh +y face", box_collider(half), Vec3::new(0.1, 0.3, -0.05), Vec3::Y),
        ("box mesh -x face", box_collider(half), Vec3::new(-0.5, 0.1, 0.05), -Vec3::X),
        (
            "lathe side",
            Collider::lathe(cylinder_stack()),
            Vec3::new(0.6, 0.4, 0.8),
            Vec3::new(0.6, 0.0, 0.8),
        ),
        ("lathe cap", Collider::lathe(cylinder_stack()), Vec3::new(0.2, 1.0, -0.3), Vec3::Y),
    ]
}

#[test]
fn a_point_outside_stays_put() {
    for (name, c, q, n) in shapes() {
        // Moving along the surface, a thickness and more away from it.
        let tangent = n.any_orthonormal_vector();
        let start = q + n * (2.0 * H);
        let mut x = start + tangent * 0.01 + n * 0.05;
        let before = x;
        assert_eq!(c.resolve(start, &mut x, H), None, "{name}");
        assert_eq!(x, before, "{name}");
        // And at rest.
        let mut x = start;
        assert_eq!(c.resolve(start, &mut x, H), None, "{name}: at rest");
        assert_eq!(x, start, "{name}");
    }
}

/// Random paths that never come within the thickness of the shape (checked
/// at 400 points along each) are left exactly alone, though many cross a
/// plane tangent to the shape below their start.
#[test]
fn paths_that_pass_by_are_left_alone() {
    let mut rng = SplitMix64::new(21);
    let torus = torus_bvh((64, 24));
    let colliders = [
        (
            "sphere",
            Collider::sphere(Vec3::new(0.1, 0.0, -0.1), 0.6).unwrap().with_friction(1.0).unwrap(),
        ),
        (
            "capsule",
            Collider::capsule(Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.2, 0.0), 0.3).unwrap(),
        ),
        ("torus mesh", Collider::mesh(Arc::new(torus))),
        ("lathe", Collider::lathe(cylinder_stack()).with_friction(1.0).unwrap()),
    ];
    for (name, c) in &colliders {
        let mut tried = 0;
        while tried < 300 {
            let start = vec_in(&mut rng, -1.6, 1.6);
            let end = start + unit(&mut rng) * rng.f32_in(0.0, 1.0);
            let clear = (0..=400)
                .all(|k| c.signed_distance(start.lerp(end, k as f32 / 400.0)).abs() > H * 1.01);
            if !clear || c.signed_distance(start) < 0.0 {
                continue;
            }
            tried += 1;
            let mut x = end;
            assert_eq!(c.resolve(start, &mut x, H), None, "{name}: {start} → {end} became {x}");
            assert_eq!(x, end, "{name}");
        }
    }
}

#[test]
fn a_point_pushed_inside_comes_out_at_the_thickness_along_the_normal() {
    for (name, c, q, n) in shapes() {
        for depth in [0.0, 0.005, 0.05] {
            let start = q + n * 0.2;
            let mut x = q - n * depth;
            let got = c.resolve(start, &mut x, H);
            let want = q + n * H;
            assert!((x - want).length() < 1e-5, "{name} depth {depth}: {x} want {want}");
            let normal = got.unwrap_or_else(|| panic!("{name}: no contact"));
            assert!((normal - n).length() < 1e-5, "{name}: normal {normal} want {n}");
            assert!(
                (c.signed_distance(x) - H).abs() < 1e-5,
                "{name}: distance {}",
                c.signed_distance(x)
            );
        }
    }
}

#[test]
fn signed_distance_matches_closed_forms() {
    let mut rng = SplitMix64::new(7);
    let plane = Collider::plane(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 2.0, 0.0)).unwrap();
    let sphere = Collider::sphere(Vec3::new(0.5, 0.0, 0.0), 0.75).unwrap();
    let (a, b) = (Vec3::new(-0.5, -0.5, 0.0), Vec3::new(0.5, 0.5, 0.2));
    let capsule = Collider::capsule(a, b, 0.25).unwrap();
    let half = Vec3::new(0.5, 0.3, 0.2);
    let boxm = box_collider(half);
    let lathe = Collider::lathe(cylinder_stack());
    let cylinder_sdf = |p: Vec3| {
        let d = Vec3::new(p.x.hypot(p.z) - 1.0, (p.y - 0.5).abs() - 0.5, 0.0);
        d.x.max(d.y).min(0.0) + d.max(Vec3::ZERO).length()
    };
    for _ in 0..2000 {
        let p = vec_in(&mut rng, -2.0, 2.0);
        let seg = {
            let e = b - a;
            a + e * ((p - a).dot(e) / e.length_squared()).clamp(0.0, 1.0)
        };
        let cases = [
            ("plane", plane.signed_distance(p), p.y - 1.0),
            ("sphere", sphere.signed_distance(p), (p - Vec3::new(0.5, 0.0, 0.0)).length() - 0.75),
            ("capsule", capsule.signed_distance(p), (p - seg).length() - 0.25),
            ("box mesh", boxm.signed_distance(p), box_sdf(p, half)),
            ("lathe", lathe.signed_distance(p), cylinder_sdf(p)),
        ];
        for (name, got, want) in cases {
            assert!((got - want).abs() < 2e-6, "{name} at {p}: {got} want {want}");
        }
    }
    // Placed by a transform: the distance of the point taken back.
    let t = RigidTransform::new(Quat::from_rotation_z(0.7), Vec3::new(1.0, 2.0, 3.0)).unwrap();
    let moved = sphere.clone().with_transform(t);
    let p = Vec3::new(0.3, -0.4, 2.0);
    let want = sphere.signed_distance(t.inverse_transform_point(p));
    assert!((moved.signed_distance(p) - want).abs() < 1e-6);
}

/// A particle at 50 m/s with substeps of 1/600 s (8.3 cm per substep) at a
/// 1 cm plate, from 1000 random directions: it ends on the near side.
#[test]
fn a_fast_particle_does_not_tunnel_through_a_thin_plate() {
    let speed = 50.0f32;
    let dt = 1.0f32 / 600.0;
    let step = speed * dt;
    let plate = box_collider(Vec3::new(1.0, 0.005, 1.0));
    let top = Collider::plane(Vec3::new(0.0, 0.005, 0.0), Vec3::Y).unwrap();
    // A 1 cm rod along z (a capsule of radius 5 mm).
    let rod =
        Collider::capsule(Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 1.0), 0.005).unwrap();
    let mut rng = SplitMix64::new(50);
    let mut through = [0usize; 3];
    for _ in 0..1000 {
        // Incidence from the normal up to 80°, any azimuth.
        let theta = rng.f32_in(0.0, 80f32.to_radians());
        let phi = rng.f32_in(0.0, std::f32::consts::TAU);
        let v = -Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
        // Start between one thickness and one step above the top face.
        let start = Vec3::new(rng.f32_in(-0.3, 0.3), 0.005 + H + rng.f32_in(0.0, 0.5) * step, 0.0);
        let end = start + v * step;
        for (k, c) in [&plate, &top].into_iter().enumerate() {
            through[k] += usize::from(end.y < -0.005);
            let mut x = end;
            c.resolve(start, &mut x, H);
            assert!(x.y >= 0.005 + H - 1e-5, "collider {k}: from {start} to {end} ended at {x}");
            assert!(x.is_finite());
        }
        // The rod: aimed at a random point near its core, from outside the thickness.
        // The same incidences, squeezed along the rod so that every path
        // crosses it; the start lies a thickness and more outside it.
        let v = (v * Vec3::new(1.0, 1.0, 0.3)).normalize();
        let across = v.truncate().length();
        let aim = Vec3::new(0.0, rng.f32_in(-0.004, 0.004), rng.f32_in(-0.5, 0.5));
        let start = aim - v * ((0.004 + 0.005 + H) / across + rng.f32_in(0.0, 0.3) * step);
        assert!(rod.signed_distance(start) >= H);
        let end = start + v * step;
        let crosses = |to: Vec3| {
            (0..=200).any(|k| rod.signed_distance(start.lerp(to, k as f32 / 200.0)) < 0.0)
        };
        through[2] += usize::from(crosses(end) && rod.signed_distance(end) > 0.0);
        let mut x = end;
        rod.resolve(start, &mut x, H);
        assert!(rod.signed_distance(x) >= H - 1e-5, "rod: {start} → {end} ended at {x}");
        assert!(!crosses(x), "rod: {start} → {x} passes through the rod");
    }
    // Most paths would have crossed the plate without the sweep.
    assert!(through[0] > 500 && through[2] > 500, "paths through: {through:?}");
}

#[test]
fn random_paths_through_a_sphere_and_a_torus_end_outside() {
    let mut rng = SplitMix64::new(11);
    let sphere = Collider::sphere(Vec3::new(0.1, -0.2, 0.3), 0.8).unwrap();
    for _ in 0..2000 {
        let c = Vec3::new(0.1, -0.2, 0.3);
        let start = c + unit(&mut rng) * rng.f32_in(0.8 + H, 1.2);
        // Through the ball: to a random point inside or past it.
        let end = c + unit(&mut rng) * rng.f32_in(0.0, 1.5);
        let mut x = end;
        sphere.resolve(start, &mut x, H);
        let d = sphere.signed_distance(x);
        assert!(d >= H - 1e-4, "sphere: {start} → {end} ended {d} from the surface at {x}");
    }
    let bvh = Arc::new(torus_bvh((128, 48)));
    let torus = Collider::mesh(bvh.clone());
    let mut crossed = 0;
    for _ in 0..600 {
        let start = loop {
            let p = vec_in(&mut rng, -1.5, 1.5) * Vec3::new(1.0, 0.4, 1.0);
            if torus_sdf(p) > 2.0 * H {
                break p;
            }
        };
        // Half the paths aim through the tube (a point inside it, then up to
        // twice as far); the others end anywhere within 0.8.
        let end = if rng.chance(0.5) {
            let phi = rng.f32_in(0.0, std::f32::consts::TAU);
            let core = Vec3::new(phi.cos(), 0.0, phi.sin());
            let inside = core + unit(&mut rng) * rng.f32_in(0.0, 0.25);
            start + (inside - start) * rng.f32_in(1.0, 2.0)
        } else {
            start + unit(&mut rng) * rng.f32_in(0.0, 0.8)
        };
        crossed += usize::from(bvh.cast_ray(Ray::new(start, end - start), 1.0).is_some());
        let mut x = end;
        torus.resolve(start, &mut x, H);
        let near = bvh.closest_point(x).unwrap();
        assert!(
            near.distance >= H - 1e-4 && torus_sdf(x) > 0.0,
            "torus: {start} → {end} ended at {x}, {} from the mesh (closed form {})",
            near.distance,
            torus_sdf(x)
        );
        assert!(
            bvh.cast_ray(Ray::new(start, x - start), 1.0).is_none(),
            "torus: {start} → {x} crosses the surface"
        );
    }
    assert!(crossed > 250, "{crossed} of 600 paths crossed the torus");
}

#[test]
fn friction_keeps_sticks_or_reduces_by_mu_times_the_penetration() {
    let floor = Collider::plane(Vec3::ZERO, Vec3::Y).unwrap();
    let start = Vec3::new(0.0, H, 0.0);
    let pen = 0.02;
    // μ = 0: the tangential step is kept.
    let mut x = Vec3::new(0.3, H - pen, 0.1);
    assert_eq!(floor.resolve(start, &mut x, H), Some(Vec3::Y));
    assert!((x - Vec3::new(0.3, H, 0.1)).length() < 1e-6, "{x}");
    // Large μ, small step: it sticks.
    let sticky = floor.clone().with_friction(10.0).unwrap();
    let mut x = Vec3::new(0.01, H - pen, -0.01);
    sticky.resolve(start, &mut x, H);
    assert!((x - start).length() < 1e-6, "{x}");
    // μ = 0.5 and a step longer than μ·d: shortened by exactly μ·d = 0.01.
    let mu = 0.5;
    let rough = floor.clone().with_friction(mu).unwrap();
    let dir = Vec3::new(0.6, 0.0, 0.8);
    let mut x = start + dir * 0.3 - Vec3::Y * pen;
    rough.resolve(start, &mut x, H);
    let kept = x - start;
    assert!(kept.y.abs() < 1e-6, "{x}");
    let reduction = 0.3 - kept.length();
    assert!((reduction - mu * pen).abs() < 1e-6, "reduction {reduction} want {}", mu * pen);
    assert!((kept.normalize() - dir).length() < 1e-5, "direction kept: {kept}");
    // The static/kinetic threshold: a step of exactly μ·d sticks, just over it slides.
    let mut x = start + dir * (mu * pen * 0.999) - Vec3::Y * pen;
    rough.resolve(start, &mut x, H);
    assert!((x - start).length() < 1e-6, "{x}");
    // A sphere: the same rule on its tangent plane.
    let ball = Collider::sphere(Vec3::ZERO, 1.0).unwrap().with_friction(mu).unwrap();
    let start = Vec3::new(0.0, 1.0 + H, 0.0);
    let mut x = start + Vec3::new(0.2, -pen, 0.0);
    ball.resolve(start, &mut x, H);
    assert!((x.y - start.y).abs() < 1e-6 && (x.x - (0.2 - mu * pen)).abs() < 1e-6, "{x}");
}

#[test]
fn a_moving_collider_pushes_and_carries_particles() {
    // A ball moving into a resting particle pushes it out to the thickness.
    let mut ball = Collider::sphere(Vec3::ZERO, 0.5).unwrap();
    let rest = Vec3::new(0.52, 0.0, 0.0);
    let mut x = rest;
    assert_eq!(ball.resolve(rest, &mut x, H), None, "at rest: nothing to do");
    ball.set_transform(RigidTransform::from_translation(Vec3::new(0.2, 0.0, 0.0)).unwrap());
    let n = ball.resolve(rest, &mut x, H).unwrap();
    assert!((x - Vec3::new(0.71, 0.0, 0.0)).length() < 1e-5, "{x}");
    assert!((n - Vec3::X).length() < 1e-6);
    assert!((ball.signed_distance(x) - H).abs() < 1e-5);
    // A particle beside its path is left alone.
    let mut y = Vec3::new(0.0, 2.0, 0.0);
    assert_eq!(ball.resolve(y, &mut y, H), None);
    // A rough floor sliding along x carries a resting particle with it;
    // a frictionless one does not.
    for (mu, carried) in [(1.0, true), (0.0, false)] {
        let mut floor = Collider::plane(Vec3::ZERO, Vec3::Y).unwrap().with_friction(mu).unwrap();
        let start = Vec3::new(0.0, H, 0.0);
        let mut x = start - Vec3::Y * 0.001; // pressed down a little by gravity
        floor.set_transform(RigidTransform::from_translation(Vec3::new(0.0005, 0.0, 0.0)).unwrap());
        floor.resolve(start, &mut x, H);
        let want = if carried { 0.0005 } else { 0.0 };
        assert!((x.x - want).abs() < 1e-7 && (x.y - H).abs() < 1e-6, "μ = {mu}: {x}");
    }
    // A turning, moving mesh: the particle ends outside it, a thickness off.
    let mut boxm = box_collider(Vec3::splat(0.5));
    let start = Vec3::new(0.0, 0.5 + H, 0.0);
    let mut x = start;
    boxm.set_transform(
        RigidTransform::new(Quat::from_rotation_x(0.1), Vec3::new(0.0, 0.05, 0.0)).unwrap(),
    );
    assert!(boxm.resolve(start, &mut x, H).is_some());
    assert!(boxm.signed_distance(x) >= H - 1e-5, "{x}: {}", boxm.signed_distance(x));
}

#[test]
fn resolve_all_skips_pinned_particles_and_culls_far_ones() {
    let floor = Collider::plane(Vec3::ZERO, Vec3::Y).unwrap();
    let ball = Collider::sphere(Vec3::new(5.0, 0.0, 0.0), 1.0).unwrap();
    let start = [Vec3::new(0.0, 0.1, 0.0), Vec3::new(1.0, 0.1, 0.0), Vec3::new(5.0, 1.5, 0.0)];
    let mut x = [Vec3::new(0.0, -0.1, 0.0), Vec3::new(1.0, -0.1, 0.0), Vec3::new(5.0, 0.5, 0.0)];
    let n = resolve_all(&[floor, ball], &start, &mut x, &[1.0, 0.0, 2.0], H);
    assert_eq!(n, 2, "the first particle touches the floor, the third the ball");
    assert_eq!(x[1], Vec3::new(1.0, -0.1, 0.0), "pinned: not moved");
    assert!((x[0].y - H).abs() < 1e-6 && (x[2].y - (1.0 + H)).abs() < 1e-6, "{x:?}");
    // 4096 particles far from a torus: the broad phase answers every one.
    let torus = Collider::mesh(Arc::new(torus_bvh((64, 24))));
    let lathe = Collider::lathe(cylinder_stack());
    let mut rng = SplitMix64::new(3);
    let start: Vec<Vec3> =
        (0..4096).map(|_| vec_in(&mut rng, -1.0, 1.0) + Vec3::new(0.0, 5.0, 0.0)).collect();
    let mut x: Vec<Vec3> = start.iter().map(|p| *p - Vec3::Y * 0.01).collect();
    let before = x.clone();
    assert_eq!(resolve_all(&[torus, lathe], &start, &mut x, &vec![1.0; 4096], H), 0);
    assert_eq!(x, before);
}

#[test]
fn the_lathe_bound_holds_the_whole_stack() {
    // A tilted, offset, tapered lathe: every probe point on it lies in the box.
    let profile =
        Profile::polyline(vec![DVec2::new(0.0, 0.2), DVec2::new(0.5, 0.9), DVec2::new(2.0, 0.3)]);
    let options = LatheOptions::DEFAULT
        .with_caps(Caps::BOTH)
        .with_axis(DVec3::new(3.0, -1.0, 2.0), DVec3::new(1.0, 1.0, 0.2));
    let lathe = Lathe::new(profile, options).unwrap();
    let stack = FrustumStack::new(&lathe, 1).unwrap();
    let b = lathe_bounds(&stack).unwrap();
    let mut rng = SplitMix64::new(5);
    for _ in 0..500 {
        let p = vec_in(&mut rng, -10.0, 10.0);
        let q = PointQuery::<Vec3>::closest_point(&stack, p).unwrap().point;
        assert!(q.cmpge(b.min).all() && q.cmple(b.max).all(), "{q} outside {b:?}");
    }
    // And a particle moving into it from far is stopped all the same.
    let c = Collider::lathe(Arc::new(stack));
    let target = lathe.from_cylindrical(DVec3::new(0.9, 0.74, 0.5)).as_vec3();
    let out = (target - lathe.origin().as_vec3()).normalize();
    let start = target + out * 3.0;
    let mut x = target - out * 0.1;
    assert!(c.resolve(start, &mut x, H).is_some());
    assert!(c.signed_distance(x) >= H - 1e-5, "{x}: {}", c.signed_distance(x));
}

#[test]
fn bad_input_is_a_typed_error_naming_the_field() {
    let name = |r: Result<Collider, ParameterError>| r.unwrap_err().name();
    assert_eq!(name(Collider::sphere(Vec3::ZERO, f32::NAN)), "radius");
    assert_eq!(name(Collider::sphere(Vec3::ZERO, -1.0)), "radius");
    assert_eq!(name(Collider::sphere(Vec3::splat(f32::INFINITY), 1.0)), "center");
    assert_eq!(name(Collider::capsule(Vec3::ZERO, Vec3::X, -0.1)), "radius");
    assert_eq!(name(Collider::capsule(Vec3::NAN, Vec3::X, 0.1)), "a");
    assert_eq!(name(Collider::capsule(Vec3::ZERO, Vec3::NAN, 0.1)), "b");
    assert_eq!(name(Collider::plane(Vec3::ZERO, Vec3::ZERO)), "normal");
    assert_eq!(name(Collider::plane(Vec3::ZERO, Vec3::new(f32::NAN, 1.0, 0.0))), "normal");
    assert_eq!(name(Collider::plane(Vec3::NAN, Vec3::Y)), "point");
    let ball = Collider::sphere(Vec3::ZERO, 1.0).unwrap();
    assert_eq!(name(ball.clone().with_friction(f32::NAN)), "friction");
    let e = ball.clone().with_friction(-0.5).unwrap_err();
    assert_eq!(e.to_string(), "friction must be non-negative and finite, got -0.5");
    let e = Collider::sphere(Vec3::ZERO, -2.0).unwrap_err();
    assert_eq!(e.to_string(), "radius must be non-negative and finite, got -2");
    assert!(matches!(Collider::plane(Vec3::ZERO, Vec3::ZERO), Err(ParameterError::Vector { .. })));
    assert_eq!(
        RigidTransform::new(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), Vec3::ZERO).unwrap_err().name(),
        "rotation"
    );
    assert_eq!(RigidTransform::from_translation(Vec3::NAN).unwrap_err().name(), "translation");
    // Non-finite particles are left alone; a bad thickness reads as 0.
    let mut x = Vec3::NAN;
    assert_eq!(ball.resolve(Vec3::new(2.0, 0.0, 0.0), &mut x, H), None);
    assert!(x.x.is_nan());
    let mut x = Vec3::new(0.5, 0.0, 0.0);
    assert!(ball.resolve(Vec3::new(2.0, 0.0, 0.0), &mut x, f32::NAN).is_some());
    assert!((x - Vec3::X).length() < 1e-6, "{x}");
}

#[test]
fn finite_input_never_gives_nan() {
    let torus = Collider::mesh(Arc::new(torus_bvh((32, 12))));
    let colliders = [
        Collider::plane(Vec3::ZERO, Vec3::Y).unwrap().with_friction(1.0).unwrap(),
        Collider::sphere(Vec3::ZERO, 0.0).unwrap().with_friction(0.3).unwrap(),
        Collider::capsule(Vec3::ZERO, Vec3::ZERO, 1.0).unwrap(),
        Collider::capsule(Vec3::ZERO, Vec3::X, 0.0).unwrap(),
        Collider::lathe(cylinder_stack()).with_friction(0.5).unwrap(),
        torus.with_friction(0.5).unwrap(),
    ];
    let mut rng = SplitMix64::new(9);
    let specials = [0.0, 1e-30, -1e-30, 1e30, -1e30, f32::MAX, f32::MIN, 1.0];
    for i in 0..3000 {
        let pick = |rng: &mut SplitMix64| {
            if i % 3 == 0 {
                specials[rng.usize_below(specials.len())]
            } else {
                rng.f32_in(-2.0, 2.0)
            }
        };
        let start = Vec3::new(pick(&mut rng), pick(&mut rng), pick(&mut rng));
        let end = Vec3::new(pick(&mut rng), pick(&mut rng), pick(&mut rng));
        let h = [0.0, H, 1.0, 1e30][i % 4];
        for c in &colliders {
            let mut x = end;
            let n = c.resolve(start, &mut x, h);
            assert!(x.is_finite(), "{:?}: {start} → {end} gave {x}", c.shape());
            assert!(n.is_none_or(|n| n.is_finite()), "{n:?}");
        }
    }
}
