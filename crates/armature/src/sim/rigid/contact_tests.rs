use super::*;
use crate::mesh::Mesh;
use crate::surface::lathe::PolynomialProfile;
use crate::surface::{Lathe, LatheOptions, Profile};
use glam::DVec2;
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, FRAC_PI_6};

/// A rigid motion of the whole scene, so that planes get arbitrary normals.
fn motion() -> (DQuat, DVec3) {
    (DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7), DVec3::new(0.3, -0.2, 0.5))
}

/// The scene's ground `y ≤ 0` moved by `motion()`.
fn moved_ground() -> Obstacle {
    let (q, t) = motion();
    let n = q * DVec3::Y;
    Obstacle::plane(n, n.dot(t)).unwrap()
}

fn moved_frame(f: Frame) -> Frame {
    let (q, t) = motion();
    Frame { position: t + q * f.position, rotation: q * f.rotation }
}

fn moved_point(p: DVec3) -> DVec3 {
    let (q, t) = motion();
    t + q * p
}

fn at(position: DVec3) -> Frame {
    Frame { position, rotation: DQuat::IDENTITY }
}

fn framed(position: DVec3, rotation: DQuat) -> Frame {
    Frame { position, rotation }
}

fn sphere(radius: f64) -> Collider {
    Collider::new(Shape::Sphere { radius }, Frame::IDENTITY).unwrap()
}

fn capsule(radius: f64, half_length: f64) -> Collider {
    Collider::new(Shape::Capsule { radius, half_length }, Frame::IDENTITY).unwrap()
}

fn contacts(c: &Collider, f: &Frame, o: &Obstacle, margin: f64) -> Vec<ContactPoint> {
    let mut out = Vec::new();
    collide(7, c, f, o, margin, &mut out);
    for p in &out {
        assert_eq!((p.link, p.other), (7, None));
        assert!(p.point.is_finite() && p.normal.is_finite() && p.depth.is_finite(), "{p:?}");
        assert!((p.normal.length() - 1.0).abs() < 1e-9, "{p:?}");
        assert!(p.depth > -margin.max(0.0) || p.depth == 0.0, "{p:?}");
    }
    assert!(out.len() <= MAX_CONTACTS);
    out
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol
}

/// Sorts contact points by a key for comparison.
fn sorted(mut v: Vec<ContactPoint>, key: DVec3) -> Vec<ContactPoint> {
    v.sort_by(|a, b| a.point.dot(key).total_cmp(&b.point.dot(key)));
    v
}

#[test]
fn sphere_on_a_tilted_plane_is_exact() {
    let n = DVec3::new(1.0, 2.0, 2.0) / 3.0;
    let plane = Obstacle::plane(DVec3::new(1.0, 2.0, 2.0), 1.5).unwrap(); // n·x ≤ 0.5
    assert_eq!(plane, Obstacle::Plane { normal: n, offset: 0.5 });
    // The centre 0.3 above the plane, placed through a turned link and an offset collider.
    let tangent = DVec3::new(2.0, -1.0, 0.0) / 5f64.sqrt();
    let center = n * 0.8 + tangent * 0.7;
    let link_rot = DQuat::from_rotation_z(0.4);
    let local = DVec3::new(0.1, 0.2, -0.3);
    let link = framed(center - link_rot * local, link_rot);
    let c = Collider::new(Shape::Sphere { radius: 0.4 }, at(local)).unwrap();
    let out = contacts(&c, &link, &plane, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.1).abs() < 1e-12);
    assert!(close(out[0].normal, n, 1e-12));
    assert!(close(out[0].point, center - n * 0.4, 1e-12));
    // A near contact within the margin, and none beyond it.
    let out = contacts(&c, &link, &plane, 0.2);
    assert_eq!(out.len(), 1);
    let far = framed(link.position + n * 0.15, link_rot);
    let out = contacts(&c, &far, &plane, 0.1);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth + 0.05).abs() < 1e-12);
    assert!(contacts(&c, &far, &plane, 0.04).is_empty());
}

#[test]
fn upright_capsule_touches_with_its_lower_end() {
    let c = capsule(0.1, 0.5);
    let ground = moved_ground();
    let f = moved_frame(at(DVec3::new(0.2, 0.55, -0.1)));
    let out = contacts(&c, &f, &ground, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.05).abs() < 1e-12);
    assert!(close(out[0].point, moved_point(DVec3::new(0.2, -0.05, -0.1)), 1e-12));
    assert!(close(out[0].normal, motion().0 * DVec3::Y, 1e-12));
}

#[test]
fn lying_capsule_rests_on_two_points() {
    let c = capsule(0.1, 0.5);
    let ground = moved_ground();
    // Lying along x, its core 0.08 above the ground: both ends 0.02 deep.
    let f = moved_frame(framed(DVec3::new(0.0, 0.08, 0.3), DQuat::from_rotation_z(FRAC_PI_2)));
    let out = sorted(contacts(&c, &f, &ground, 0.01), motion().0 * DVec3::X);
    assert_eq!(out.len(), 2);
    for (p, x) in out.iter().zip([-0.5, 0.5]) {
        assert!((p.depth - 0.02).abs() < 1e-12, "{p:?}");
        assert!(close(p.point, moved_point(DVec3::new(x, -0.02, 0.3)), 1e-12), "{p:?}");
    }
    // Tilted: the ends at heights 0.08 ∓ 0.5·sin(0.1), each with its own depth.
    let tilt = FRAC_PI_2 - 0.1;
    let f = moved_frame(framed(DVec3::new(0.0, 0.08, 0.3), DQuat::from_rotation_z(tilt)));
    let dy = 0.5 * 0.1f64.sin();
    let out = contacts(&c, &f, &ground, 0.1);
    assert_eq!(out.len(), 2);
    let mut depths: Vec<f64> = out.iter().map(|p| p.depth).collect();
    depths.sort_by(f64::total_cmp);
    assert!((depths[0] - (0.1 - 0.08 - dy)).abs() < 1e-12);
    assert!((depths[1] - (0.1 - 0.08 + dy)).abs() < 1e-12);
    // With a small margin only the lower end is reported.
    assert_eq!(contacts(&c, &f, &ground, 0.01).len(), 1);
}

#[test]
fn tilted_box_on_a_plane_touches_with_its_right_corners() {
    let h = DVec3::new(0.5, 0.25, 0.1);
    let c = Collider::new(Shape::Cuboid { half_extents: h }, Frame::IDENTITY).unwrap();
    let ground = moved_ground();
    // Turned 30° about z: world y of corner (x, y) is 0.3 + x·sin30° + y·cos30°.
    let f = moved_frame(framed(DVec3::new(0.0, 0.3, 0.0), DQuat::from_rotation_z(FRAC_PI_6)));
    let out = sorted(contacts(&c, &f, &ground, 0.01), motion().0 * DVec3::Z);
    assert_eq!(out.len(), 2);
    let depth = 0.25 + 0.25 * 3f64.sqrt() / 2.0 - 0.3;
    let r = DQuat::from_rotation_z(FRAC_PI_6);
    for (p, z) in out.iter().zip([-0.1, 0.1]) {
        assert!((p.depth - depth).abs() < 1e-12, "{p:?}");
        let corner = DVec3::new(0.0, 0.3, 0.0) + r * DVec3::new(-0.5, -0.25, z);
        assert!(close(p.point, moved_point(corner), 1e-12), "{p:?}");
    }
    // Sunk flat: the 4 deepest of 8 corners in contact are the bottom ones.
    let f = moved_frame(at(DVec3::new(0.0, 0.05, 0.0)));
    let out = contacts(&c, &f, &ground, 1.0);
    assert_eq!(out.len(), 4);
    assert!(out.iter().all(|p| (p.depth - 0.2).abs() < 1e-12));
}

#[test]
fn sphere_against_a_box_face_edge_and_inside() {
    let b = Obstacle::cuboid(
        framed(DVec3::new(1.0, 0.0, 0.0), DQuat::from_rotation_y(0.3)),
        DVec3::ONE,
    )
    .unwrap();
    let Obstacle::Cuboid { frame, .. } = &b else { unreachable!() };
    let up = frame.rotation * DVec3::Y;
    let s = sphere(0.2);
    // Above the top face.
    let c = frame.point(DVec3::new(0.3, 1.15, -0.2));
    let out = contacts(&s, &at(c), &b, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.05).abs() < 1e-12 && close(out[0].normal, up, 1e-12));
    assert!(close(out[0].point, c - up * 0.2, 1e-12));
    // Off a corner: along the diagonal.
    let diag = DVec3::ONE.normalize();
    let c = frame.point(DVec3::ONE + diag * 0.1);
    let out = contacts(&s, &at(c), &b, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.1).abs() < 1e-12);
    assert!(close(out[0].normal, frame.rotation * diag, 1e-12));
    // Centre inside, nearest the +x face.
    let c = frame.point(DVec3::new(0.9, 0.1, 0.0));
    let out = contacts(&s, &at(c), &b, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.3).abs() < 1e-12);
    assert!(close(out[0].normal, frame.rotation * DVec3::X, 1e-12));
}

#[test]
fn capsule_across_a_box_edge_touches_at_the_edge() {
    let b = Obstacle::cuboid(Frame::IDENTITY, DVec3::ONE).unwrap();
    let n = DVec3::new(1.0, 1.0, 0.0) * FRAC_1_SQRT_2;
    // The core crosses the edge x = y = 1 at distance 0.08, along (1, −1, 0)/√2.
    let center = DVec3::new(1.0, 1.0, 0.2) + n * 0.08;
    let f = framed(center, DQuat::from_rotation_z(-FRAC_PI_2 / 2.0)); // ŷ → (1, 1, 0)/√2 turned −45°
    let f = Frame {
        rotation: DQuat::from_rotation_arc(DVec3::Y, DVec3::new(1.0, -1.0, 0.0) * FRAC_1_SQRT_2),
        ..f
    };
    let out = contacts(&capsule(0.1, 0.5), &f, &b, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.02).abs() < 1e-12, "{:?}", out[0]);
    // The deepest segment point is found by golden-section search.
    assert!(close(out[0].normal, n, 1e-6));
    assert!(close(out[0].point, center - n * 0.1, 1e-6));
    // Lying flat on the top face: both ends.
    let f = framed(DVec3::new(0.0, 1.09, 0.0), DQuat::from_rotation_z(FRAC_PI_2));
    let out = contacts(&capsule(0.1, 0.5), &f, &b, 0.005);
    assert_eq!(out.len(), 2);
    assert!(out.iter().all(|p| (p.depth - 0.01).abs() < 1e-12 && close(p.normal, DVec3::Y, 1e-12)));
}

#[test]
fn stairs_have_their_top_faces_at_the_right_heights() {
    let origin = DVec3::new(1.0, 2.0, -1.0);
    let d = DVec3::new(0.6, 0.0, 0.8);
    let stairs = Obstacle::stairs(origin, d * 2.0, 4, 0.2, 0.3, 1.0).unwrap();
    assert_eq!(stairs.len(), 4);
    for (k, s) in stairs.iter().enumerate() {
        let Obstacle::Cuboid { frame, half_extents: h } = s else { panic!("a box") };
        let kf = k as f64;
        assert!(close(frame.rotation * DVec3::X, d, 1e-12));
        assert!(close(frame.rotation * DVec3::Y, DVec3::Y, 1e-12));
        assert!((frame.position.y + h.y - (2.0 - 0.2 * kf)).abs() < 1e-12, "top of step {k}");
        assert!((frame.position.y - h.y - 1.2).abs() < 1e-12, "foot of step {k}");
        let along = (frame.position - origin).dot(d);
        assert!(
            (along - h.x - 0.3 * kf).abs() < 1e-12
                && (along + h.x - 0.3 * (kf + 1.0)).abs() < 1e-12
        );
        assert!((h.z - 0.5).abs() < 1e-12);
        assert!((frame.position - origin - d * along).with_y(0.0).length() < 1e-12);
    }
}

#[test]
fn capsule_on_the_stairs_touches_the_right_step() {
    let origin = DVec3::new(0.0, 2.0, 0.0);
    let stairs = Obstacle::stairs(origin, DVec3::X, 4, 0.2, 0.3, 1.0).unwrap();
    // Lying across the flight on step 1 (x in [0.3, 0.6], top at 1.8).
    let f = framed(DVec3::new(0.45, 1.89, 0.0), DQuat::from_rotation_x(FRAC_PI_2));
    let c = capsule(0.1, 0.3);
    for (k, s) in stairs.iter().enumerate() {
        let out = contacts(&c, &f, s, 0.01);
        if k == 1 {
            assert_eq!(out.len(), 2);
            for p in &out {
                assert!((p.depth - 0.01).abs() < 1e-12 && close(p.normal, DVec3::Y, 1e-12));
                assert!((p.point.y - 1.79).abs() < 1e-12 && (p.point.x - 0.45).abs() < 1e-12);
                assert!((p.point.z.abs() - 0.3).abs() < 1e-12);
            }
        } else {
            assert!(out.is_empty(), "step {k}: {out:?}");
        }
    }
    // A sphere on step 2's tread.
    let s = sphere(0.1);
    let all: Vec<(usize, ContactPoint)> = stairs
        .iter()
        .enumerate()
        .flat_map(|(k, o)| {
            contacts(&s, &at(DVec3::new(0.75, 1.69, 0.1)), o, 0.01).into_iter().map(move |p| (k, p))
        })
        .collect();
    assert_eq!(all.len(), 1);
    assert_eq!(all[0].0, 2);
    assert!((all[0].1.depth - 0.01).abs() < 1e-12 && (all[0].1.point.y - 1.59).abs() < 1e-12);
}

fn cylinder_lathe(axis: DVec3, origin: DVec3) -> Arc<FrustumStack> {
    let profile = Profile::Polyline(vec![
        DVec2::new(-0.5, 0.0),
        DVec2::new(-0.5, 0.2),
        DVec2::new(0.5, 0.2),
        DVec2::new(0.5, 0.0),
    ]);
    let lathe = Lathe::new(profile, LatheOptions::DEFAULT.with_axis(origin, axis)).unwrap();
    Arc::new(FrustumStack::new(&lathe, 1).unwrap())
}

#[test]
fn lying_cylinder_lathe_on_a_plane_is_exact() {
    let stack = cylinder_lathe(DVec3::X, DVec3::new(0.0, 0.0, 0.1));
    let c = Collider::new(Shape::Lathe(stack), Frame::IDENTITY).unwrap();
    assert!((c.bounding_radius() - (0.25f64 + 0.04 + 0.01 + 2.0 * 0.2 * 0.1).sqrt()).abs() < 1e-12);
    let ground = moved_ground();
    let f = moved_frame(framed(DVec3::new(0.0, 0.19, 0.0), DQuat::from_rotation_y(0.4)));
    let out = contacts(&c, &f, &ground, 0.005);
    assert_eq!(out.len(), 2);
    let r = DQuat::from_rotation_y(0.4);
    for p in &out {
        assert!((p.depth - 0.01).abs() < 1e-9, "{p:?}");
        let local = motion().0.inverse() * (p.point - motion().1);
        assert!((local.y + 0.01).abs() < 1e-9, "{p:?}");
        let along = (r.inverse() * (local - DVec3::new(0.0, 0.19, 0.0))).x;
        assert!((along.abs() - 0.5).abs() < 1e-9, "{p:?}");
    }
}

#[test]
fn barrel_lathe_on_a_plane_matches_its_profile_radius() {
    let profile = Profile::Polynomial(PolynomialProfile {
        coefficients: vec![0.3, 0.0, -0.1],
        a: -1.0,
        b: 1.0,
    });
    let lathe = Lathe::new(profile, LatheOptions::DEFAULT).unwrap(); // axis +y
    let stack = Arc::new(FrustumStack::new(&lathe, 8).unwrap());
    let c = Collider::new(Shape::Lathe(stack), Frame::IDENTITY).unwrap();
    // Lying along x (ŷ turned to x̂), its axis 0.29 above the ground.
    let f = framed(DVec3::new(0.0, 0.29, 0.0), DQuat::from_rotation_z(-FRAC_PI_2));
    let out = contacts(&c, &f, &Obstacle::plane(DVec3::Y, 0.0).unwrap(), 0.01);
    // Rims at x = 0, ±0.25 reach below the margin: r(x) = 0.3 − 0.1x².
    assert_eq!(out.len(), 3);
    for p in &out {
        let x = p.point.x;
        let r = 0.3 - 0.1 * x * x;
        assert!((p.depth - (r - 0.29)).abs() < 1e-12, "{p:?}");
        assert!([0.0, 0.25, -0.25].iter().any(|k| (x - k).abs() < 1e-12), "{p:?}");
    }
    // Against a box: the same rims.
    let b = Obstacle::cuboid(at(DVec3::new(0.0, -1.0, 0.0)), DVec3::ONE).unwrap();
    let out2 = contacts(&c, &f, &b, 0.01);
    assert_eq!(out2.len(), 3);
    for p in &out2 {
        let r = 0.3 - 0.1 * p.point.x * p.point.x;
        assert!((p.depth - (r - 0.29)).abs() < 1e-12 && close(p.normal, DVec3::Y, 1e-12), "{p:?}");
    }
}

/// A square grid on `y = 0` over `[−2, 2]²`, `n × n` quads.
fn grid_mesh(n: u32) -> Arc<MeshBvh> {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push(Vec3::new(
                -2.0 + 4.0 * i as f32 / n as f32,
                0.0,
                -2.0 + 4.0 * j as f32 / n as f32,
            ));
        }
    }
    let mut indices = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            indices.extend([a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2]);
        }
    }
    Arc::new(MeshBvh::new(&Mesh { positions, indices, ..Mesh::default() }).unwrap())
}

/// The surface of `[−1, 1]³`, each face `n × n` quads.
fn box_mesh(n: u32) -> Arc<MeshBvh> {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for side in [-1.0f32, 1.0] {
            let base = positions.len() as u32;
            for j in 0..=n {
                for i in 0..=n {
                    let (u, v) =
                        (-1.0 + 2.0 * i as f32 / n as f32, -1.0 + 2.0 * j as f32 / n as f32);
                    let mut p = Vec3::ZERO;
                    p[axis] = side;
                    p[(axis + 1) % 3] = u;
                    p[(axis + 2) % 3] = v;
                    positions.push(p);
                }
            }
            for j in 0..n {
                for i in 0..n {
                    let a = base + j * (n + 1) + i;
                    indices.extend([a, a + 1, a + n + 1, a + 1, a + n + 2, a + n + 1]);
                }
            }
        }
    }
    Arc::new(MeshBvh::new(&Mesh { positions, indices, ..Mesh::default() }).unwrap())
}

/// The points of `a` and `b` agree, matched by nearest point.
fn agree(a: &[ContactPoint], b: &[ContactPoint], tol: f64) {
    assert_eq!(a.len(), b.len(), "{a:?}\n{b:?}");
    for p in a {
        let q = b
            .iter()
            .min_by(|x, y| (x.point - p.point).length().total_cmp(&(y.point - p.point).length()))
            .unwrap();
        assert!(
            close(p.point, q.point, tol)
                && close(p.normal, q.normal, tol)
                && (p.depth - q.depth).abs() < tol,
            "{p:?} vs {q:?}"
        );
    }
}

#[test]
fn mesh_plane_agrees_with_the_plane() {
    let mesh = Obstacle::Mesh(grid_mesh(10));
    let plane = Obstacle::plane(DVec3::Y, 0.0).unwrap();
    let cases: Vec<(Collider, Frame)> = vec![
        (sphere(0.1), at(DVec3::new(0.13, 0.09, 0.27))),
        (sphere(0.1), at(DVec3::new(0.13, 0.105, 0.27))),
        (capsule(0.1, 0.5), framed(DVec3::new(0.1, 0.08, -0.3), DQuat::from_rotation_z(FRAC_PI_2))),
        (capsule(0.1, 0.5), framed(DVec3::new(0.1, 0.55, -0.3), DQuat::IDENTITY)),
        (
            capsule(0.1, 0.5),
            framed(DVec3::new(0.1, 0.12, -0.3), DQuat::from_rotation_z(FRAC_PI_2 - 0.1)),
        ),
        (
            Collider::new(
                Shape::Cuboid { half_extents: DVec3::new(0.5, 0.25, 0.1) },
                Frame::IDENTITY,
            )
            .unwrap(),
            framed(DVec3::new(0.0, 0.3, 0.0), DQuat::from_rotation_z(FRAC_PI_6)),
        ),
    ];
    for (c, f) in &cases {
        let a = contacts(c, f, &plane, 0.01);
        let b = contacts(c, f, &mesh, 0.01);
        assert!(!a.is_empty());
        agree(&a, &b, 2e-6);
    }
}

#[test]
fn mesh_box_agrees_with_the_box() {
    let mesh = Obstacle::Mesh(box_mesh(4));
    let solid = Obstacle::cuboid(Frame::IDENTITY, DVec3::ONE).unwrap();
    let n = DVec3::new(1.0, 1.0, 0.0) * FRAC_1_SQRT_2;
    let across = DQuat::from_rotation_arc(DVec3::Y, DVec3::new(1.0, -1.0, 0.0) * FRAC_1_SQRT_2);
    let cases: Vec<(Collider, Frame)> = vec![
        (sphere(0.2), at(DVec3::new(0.3, 1.15, -0.2))),
        (sphere(0.2), at(DVec3::ONE + DVec3::ONE.normalize() * 0.1)),
        (capsule(0.1, 0.5), framed(DVec3::new(1.0, 1.0, 0.2) + n * 0.08, across)),
        (capsule(0.1, 0.5), framed(DVec3::new(0.0, 1.09, 0.0), DQuat::from_rotation_z(FRAC_PI_2))),
    ];
    for (c, f) in &cases {
        let a = contacts(c, f, &solid, 0.005);
        let b = contacts(c, f, &mesh, 0.005);
        assert!(!a.is_empty());
        agree(&a, &b, 2e-6);
    }
}

#[test]
fn points_past_a_mesh_surface_push_back_to_the_centre_side() {
    let mesh = Obstacle::Mesh(grid_mesh(8));
    let c =
        Collider::new(Shape::Cuboid { half_extents: DVec3::new(0.2, 0.2, 0.2) }, Frame::IDENTITY)
            .unwrap();
    // Centre above the surface, bottom corners 0.05 below it.
    let out = contacts(&c, &at(DVec3::new(0.1, 0.15, 0.1)), &mesh, 0.01);
    assert_eq!(out.len(), 4);
    for p in &out {
        assert!((p.depth - 0.05).abs() < 1e-6 && close(p.normal, DVec3::Y, 1e-6), "{p:?}");
    }
    // The same box below the surface is pushed down.
    let out = contacts(&c, &at(DVec3::new(0.1, -0.15, 0.1)), &mesh, 0.01);
    assert_eq!(out.len(), 4);
    assert!(out.iter().all(|p| (p.depth - 0.05).abs() < 1e-6 && close(p.normal, -DVec3::Y, 1e-6)));
}

#[test]
fn mesh_limb_on_a_plane_uses_its_vertices() {
    let limb = Collider::new(Shape::Mesh(box_mesh(1)), Frame::IDENTITY).unwrap();
    assert!((limb.bounding_radius() - 3f64.sqrt()).abs() < 1e-6);
    // Turned 30° about z: the two lowest corners (z = ±1), and no vertex
    // shared by several triangles twice.
    let f = framed(DVec3::new(0.0, 1.3, 0.0), DQuat::from_rotation_z(FRAC_PI_6));
    let out = contacts(&limb, &f, &Obstacle::plane(DVec3::Y, 0.0).unwrap(), 0.01);
    let depth = 0.5 + 3f64.sqrt() / 2.0 - 1.3;
    assert_eq!(out.len(), 2, "{out:?}");
    assert!(out.iter().all(|p| (p.depth - depth).abs() < 1e-6));
    let box_out = contacts(
        &Collider::new(Shape::Cuboid { half_extents: DVec3::ONE }, Frame::IDENTITY).unwrap(),
        &f,
        &Obstacle::plane(DVec3::Y, 0.0).unwrap(),
        0.01,
    );
    agree(&out, &box_out, 1e-6);
    // Against a box obstacle below: the same corners.
    let b = Obstacle::cuboid(at(DVec3::new(0.0, -2.0, 0.0)), DVec3::new(3.0, 2.0, 3.0)).unwrap();
    agree(&contacts(&limb, &f, &b, 0.01), &box_out, 1e-6);
}

fn pair(a: &Collider, fa: &Frame, b: &Collider, fb: &Frame, margin: f64) -> Vec<ContactPoint> {
    let mut out = Vec::new();
    collide_pair(1, a, fa, 2, b, fb, margin, &mut out);
    for p in &out {
        assert_eq!((p.link, p.other), (1, Some(2)));
        assert!(p.point.is_finite() && p.normal.is_finite() && p.depth.is_finite(), "{p:?}");
        assert!((p.normal.length() - 1.0).abs() < 1e-9);
    }
    out
}

#[test]
fn crossing_capsules_meet_at_their_closest_points() {
    let c = capsule(0.1, 0.5);
    let fa = framed(DVec3::new(0.0, 0.0, 0.0), DQuat::from_rotation_z(FRAC_PI_2)); // along x
    let fb = framed(DVec3::new(0.2, 0.15, -0.1), DQuat::from_rotation_x(FRAC_PI_2)); // along z
    let out = pair(&c, &fa, &c, &fb, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.05).abs() < 1e-12);
    assert!(close(out[0].normal, -DVec3::Y, 1e-12));
    assert!(close(out[0].point, DVec3::new(0.2, 0.1, 0.0), 1e-12));
    // Beyond the margin: nothing.
    let fb = framed(DVec3::new(0.2, 0.35, -0.1), DQuat::from_rotation_x(FRAC_PI_2));
    assert!(pair(&c, &fa, &c, &fb, 0.1).is_empty());
    assert_eq!(pair(&c, &fa, &c, &fb, 0.2).len(), 1);
}

#[test]
fn parallel_capsules_meet_along_their_overlap() {
    let c = capsule(0.1, 0.5);
    let along_x = DQuat::from_rotation_z(FRAC_PI_2);
    let fa = framed(DVec3::ZERO, along_x);
    let fb = framed(DVec3::new(0.5, 0.15, 0.0), along_x);
    let out = sorted(pair(&c, &fa, &c, &fb, 0.01), DVec3::X);
    assert_eq!(out.len(), 2);
    for (p, x) in out.iter().zip([0.0, 0.5]) {
        assert!((p.depth - 0.05).abs() < 1e-12 && close(p.normal, -DVec3::Y, 1e-12), "{p:?}");
        assert!(close(p.point, DVec3::new(x, 0.1, 0.0), 1e-12), "{p:?}");
    }
    // End to end along one line.
    let fb = framed(DVec3::new(1.15, 0.0, 0.0), along_x);
    let out = pair(&c, &fa, &c, &fb, 0.01);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.05).abs() < 1e-12 && close(out[0].normal, -DVec3::X, 1e-12));
    assert!(close(out[0].point, DVec3::new(0.6, 0.0, 0.0), 1e-12));
}

#[test]
fn degenerate_pairs_give_no_nan() {
    let c = capsule(0.1, 0.5);
    // Coincident segments.
    let out = pair(&c, &Frame::IDENTITY, &c, &Frame::IDENTITY, 0.0);
    assert!(!out.is_empty());
    assert!(out.iter().all(|p| (p.depth - 0.2).abs() < 1e-12));
    // Concentric spheres, zero-length capsules.
    let z =
        Collider::new(Shape::Capsule { radius: 0.1, half_length: 0.0 }, Frame::IDENTITY).unwrap();
    let out = pair(&z, &Frame::IDENTITY, &sphere(0.2), &Frame::IDENTITY, 0.0);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.3).abs() < 1e-12);
    // A zero-length capsule on a plane, a box and a mesh.
    let f = at(DVec3::new(0.0, 0.05, 0.0));
    assert_eq!(contacts(&z, &f, &Obstacle::plane(DVec3::Y, 0.0).unwrap(), 0.0).len(), 1);
    let b = Obstacle::cuboid(at(DVec3::new(0.0, -1.0, 0.0)), DVec3::ONE).unwrap();
    assert_eq!(contacts(&z, &f, &b, 0.0).len(), 1);
    assert_eq!(contacts(&z, &f, &Obstacle::Mesh(grid_mesh(2)), 0.0).len(), 1);
    // A centre exactly at a box's centre.
    let out = contacts(&sphere(0.1), &at(DVec3::new(0.0, -1.0, 0.0)), &b, 0.0);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 1.1).abs() < 1e-12);
    // Non-finite frames and margins give nothing or count as 0.
    let nan = at(DVec3::new(f64::NAN, 0.0, 0.0));
    assert!(contacts(&z, &nan, &b, 0.0).is_empty());
    assert!(pair(&c, &nan, &c, &Frame::IDENTITY, 0.0).is_empty());
    assert_eq!(contacts(&z, &f, &b, f64::NAN).len(), 1);
    // A collider with bad fields set directly gives nothing.
    let bad = Collider { shape: Shape::Sphere { radius: f64::NAN }, frame: Frame::IDENTITY };
    assert!(contacts(&bad, &f, &b, 0.0).is_empty());
}

#[test]
fn boxes_and_lathes_pair_through_bounding_capsules() {
    let bx =
        Collider::new(Shape::Cuboid { half_extents: DVec3::new(0.1, 0.5, 0.2) }, Frame::IDENTITY)
            .unwrap();
    let s = sphere(0.1);
    // The box's bounding capsule: along y, radius √(0.1² + 0.2²).
    let r = 0.05f64.sqrt();
    let out = pair(&bx, &Frame::IDENTITY, &s, &at(DVec3::new(r + 0.05, 0.2, 0.0)), 0.0);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.05).abs() < 1e-12 && close(out[0].normal, -DVec3::X, 1e-12));
    let lathe = Collider::new(Shape::Lathe(cylinder_lathe(DVec3::X, DVec3::ZERO)), Frame::IDENTITY)
        .unwrap();
    let out = pair(&lathe, &Frame::IDENTITY, &s, &at(DVec3::new(0.3, 0.25, 0.0)), 0.0);
    assert_eq!(out.len(), 1);
    assert!((out[0].depth - 0.05).abs() < 1e-12 && close(out[0].normal, -DVec3::Y, 1e-12));
}

#[test]
fn bounding_radii_enclose_the_shapes() {
    assert_eq!(sphere(0.3).bounding_radius(), 0.3);
    assert!((capsule(0.1, 0.5).bounding_radius() - 0.6).abs() < 1e-15);
    let b =
        Collider::new(Shape::Cuboid { half_extents: DVec3::new(1.0, 2.0, 2.0) }, Frame::IDENTITY)
            .unwrap();
    assert!((b.bounding_radius() - 3.0).abs() < 1e-15);
}

fn name_of(e: SimError) -> &'static str {
    match e {
        SimError::Parameter(p) => p.name(),
        other => panic!("expected a parameter error, got {other:?}"),
    }
}

#[test]
fn every_bad_value_is_named() {
    let f = Frame::IDENTITY;
    let cases: Vec<(Result<Collider, SimError>, &str)> = vec![
        (Collider::new(Shape::Sphere { radius: 0.0 }, f), "radius"),
        (Collider::new(Shape::Sphere { radius: f64::NAN }, f), "radius"),
        (Collider::new(Shape::Capsule { radius: -1.0, half_length: 1.0 }, f), "radius"),
        (Collider::new(Shape::Capsule { radius: 1.0, half_length: -0.1 }, f), "half_length"),
        (
            Collider::new(Shape::Capsule { radius: 1.0, half_length: f64::INFINITY }, f),
            "half_length",
        ),
        (
            Collider::new(Shape::Cuboid { half_extents: DVec3::new(1.0, 0.0, 1.0) }, f),
            "half_extents",
        ),
        (
            Collider::new(Shape::Cuboid { half_extents: DVec3::new(1.0, 1.0, f64::NAN) }, f),
            "half_extents",
        ),
        (
            Collider::new(Shape::Sphere { radius: 1.0 }, at(DVec3::new(0.0, f64::NAN, 0.0))),
            "frame.position",
        ),
        (
            Collider::new(
                Shape::Sphere { radius: 1.0 },
                framed(DVec3::ZERO, DQuat::from_xyzw(0.0, 0.0, 0.0, 2.0)),
            ),
            "frame.rotation",
        ),
        (
            Collider::new(Shape::Mesh(Arc::new(MeshBvh::new(&Mesh::default()).unwrap())), f),
            "triangles",
        ),
    ];
    for (r, name) in cases {
        assert_eq!(name_of(r.unwrap_err()), name);
    }
    let obstacles: Vec<(Result<Obstacle, SimError>, &str)> = vec![
        (Obstacle::plane(DVec3::ZERO, 0.0), "normal"),
        (Obstacle::plane(DVec3::new(f64::NAN, 1.0, 0.0), 0.0), "normal"),
        (Obstacle::plane(DVec3::Y, f64::INFINITY), "offset"),
        (Obstacle::cuboid(f, DVec3::new(-1.0, 1.0, 1.0)), "half_extents"),
        (
            Obstacle::cuboid(framed(DVec3::ZERO, DQuat::from_xyzw(0.1, 0.0, 0.0, 0.5)), DVec3::ONE),
            "frame.rotation",
        ),
        (Obstacle::cuboid(at(DVec3::INFINITY), DVec3::ONE), "frame.position"),
    ];
    for (r, name) in obstacles {
        assert_eq!(name_of(r.unwrap_err()), name);
    }
    let o = DVec3::ZERO;
    let stairs: Vec<(Result<Vec<Obstacle>, SimError>, &str)> = vec![
        (Obstacle::stairs(DVec3::NAN, DVec3::X, 3, 0.2, 0.3, 1.0), "origin"),
        (Obstacle::stairs(o, DVec3::ZERO, 3, 0.2, 0.3, 1.0), "direction"),
        (Obstacle::stairs(o, DVec3::new(1.0, 0.1, 0.0), 3, 0.2, 0.3, 1.0), "direction"),
        (Obstacle::stairs(o, DVec3::X, 0, 0.2, 0.3, 1.0), "steps"),
        (Obstacle::stairs(o, DVec3::X, MAX_STAIR_STEPS + 1, 0.2, 0.3, 1.0), "steps"),
        (Obstacle::stairs(o, DVec3::X, 3, 0.0, 0.3, 1.0), "rise"),
        (Obstacle::stairs(o, DVec3::X, 3, 0.2, -0.3, 1.0), "run"),
        (Obstacle::stairs(o, DVec3::X, 3, 0.2, 0.3, f64::NAN), "width"),
    ];
    for (r, name) in stairs {
        assert_eq!(name_of(r.unwrap_err()), name);
    }
}
