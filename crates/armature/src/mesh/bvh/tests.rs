//! Tests of the mesh BVH: every query against brute force over the same
//! triangles, on tessellated surfaces, random soups and hand-made cases.

use super::*;
use crate::collide::{PointQuery, Ray, RayCast, SphereContact};
use crate::mesh::{tessellate, StripForm, TessellationOptions};
use crate::rng::SplitMix64;
use glam::DVec3;

/// The shared seeded generator (the same values as before: the top 24 bits
/// of each SplitMix64 output), with the random points and directions these
/// tests need.
struct Rng(SplitMix64);
impl Rng {
    fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed))
    }
    fn unit(&mut self) -> f32 {
        self.0.next_f32()
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        self.0.f32_in(lo, hi)
    }
    fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.vec(-1.0, 1.0);
            if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

fn quad() -> Mesh {
    Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Mesh::default()
    }
}

fn sphere_mesh(u: usize, v: usize) -> Mesh {
    let s = crate::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let mut m = Mesh::new();
    tessellate(&s, &TessellationOptions::uniform(u, v), &mut m).unwrap();
    m
}

fn torus_mesh() -> Mesh {
    let s = crate::surface::torus(DVec3::new(0.1, -0.2, 0.3), DVec3::new(0.2, 1.0, 0.4), 1.0, 0.3)
        .unwrap();
    let mut m = Mesh::new();
    tessellate(&s, &TessellationOptions::adaptive(2e-3), &mut m).unwrap();
    m
}

/// Random triangles of every size and orientation, some degenerate.
fn soup(n: usize, seed: u64) -> Mesh {
    let mut rng = Rng::new(seed);
    let mut m = Mesh::new();
    for k in 0..n {
        let c = rng.vec(-3.0, 3.0);
        let s = rng.range(0.01, 0.8);
        let a = c + rng.vec(-s, s);
        let b = c + rng.vec(-s, s);
        let cc = if k % 50 == 0 { a + (b - a) * 0.5 } else { c + rng.vec(-s, s) };
        let base = m.positions.len() as u32;
        m.positions.extend([a, b, cc]);
        m.indices.extend([base, base + 1, base + 2]);
    }
    m
}

/// Test meshes and the offset their queries are generated around.
fn meshes() -> Vec<(&'static str, Mesh, Vec3)> {
    // A soup far from the origin, where rounding is 1000 times coarser.
    let off = Vec3::new(1000.0, -500.0, 250.0);
    let mut far = soup(1000, 13);
    far.positions.iter_mut().for_each(|p| *p += off);
    vec![
        ("sphere", sphere_mesh(48, 24), Vec3::ZERO),
        ("torus", torus_mesh(), Vec3::ZERO),
        ("soup", soup(3000, 11), Vec3::ZERO),
        ("far soup", far, off),
    ]
}

/// Both builds.
const BUILDS: [BvhBuild; 2] = [BvhBuild::Sah, BvhBuild::Morton];

/// [`meshes`] with each built both ways.
fn built() -> Vec<(String, Mesh, Vec3, MeshBvh)> {
    let mut out = Vec::new();
    for (name, mesh, off) in meshes() {
        for build in BUILDS {
            let bvh = MeshBvh::with_build(&mesh, build).unwrap();
            out.push((format!("{name} ({build:?})"), mesh.clone(), off, bvh));
        }
    }
    out
}

fn rel_eq(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn rays_agree_with_brute_force() {
    for (name, mesh, off, bvh) in built() {
        let tris = brute::tris(&bvh);
        let mut rng = Rng::new(1);
        let (mut hits, mut misses) = (0, 0);
        for k in 0..2000 {
            let o = rng.vec(-4.0, 4.0) + off;
            // Half aimed at the mesh, half anywhere; some short.
            let d = if k % 2 == 0 {
                (rng.vec(-1.0, 1.0) + off - o) * rng.range(0.1, 2.0)
            } else {
                rng.dir()
            };
            let max_t = if k % 5 == 0 { rng.range(0.0, 3.0) } else { f32::INFINITY };
            let got = bvh.cast_ray(Ray::new(o, d), max_t);
            let want = brute::ray(&tris, o, d, max_t);
            match (got, want) {
                (None, None) => misses += 1,
                (Some(h), Some((t, id))) => {
                    hits += 1;
                    assert!(rel_eq(h.t, t, 1e-5), "{name} ray {k}: t {} vs {t}", h.t);
                    assert_eq!(h.feature.triangle().unwrap(), id as usize, "{name} ray {k}");
                    assert!(h.normal.dot(d) <= 0.0);
                    assert!((h.normal.length() - 1.0).abs() < 1e-5);
                    let w = h.feature.barycentric().unwrap();
                    assert!(w.min_element() >= -1e-6 && (w.element_sum() - 1.0).abs() < 1e-5);
                    let [a, b, c] = bvh.triangles()[h.feature.triangle().unwrap()]
                        .map(|i| mesh.positions[i as usize]);
                    let p = a * w.x + b * w.y + c * w.z;
                    let scale = 1.0 + h.t * d.length() + o.abs().max_element();
                    assert!((p - h.point).length() < 1e-4 * scale);
                    assert_eq!(h.point, o + d * h.t);
                }
                (g, w) => panic!("{name} ray {k} from {o} along {d}: {g:?} vs {w:?}"),
            }
        }
        assert!(hits > 400 && misses > 200, "{name}: {hits} hits, {misses} misses");
    }
}

#[test]
fn closest_points_agree_with_brute_force() {
    for (name, mesh, off, bvh) in built() {
        let tris = brute::tris(&bvh);
        let mut rng = Rng::new(2);
        for k in 0..1500 {
            let p = off + if k % 3 == 0 { rng.vec(-10.0, 10.0) } else { rng.vec(-2.0, 2.0) };
            let got = bvh.closest_point(p).unwrap();
            let (d, _) = brute::closest(&tris, p).unwrap();
            assert!((got.distance - d).abs() <= 1e-6, "{name} {k}: {} vs {d}", got.distance);
            assert!(((got.point - p).length() - got.distance).abs() <= 1e-5);
            let [a, b, c] = bvh.triangles()[got.feature.triangle().unwrap()]
                .map(|i| mesh.positions[i as usize]);
            let w = got.feature.barycentric().unwrap();
            let scale = 1.0 + p.abs().max_element();
            assert!((a * w.x + b * w.y + c * w.z - got.point).length() < 1e-5 * scale);
        }
    }
}

#[test]
fn spheres_agree_with_brute_force() {
    for (name, mesh, off, bvh) in built() {
        let tris = brute::tris(&bvh);
        let mut rng = Rng::new(3);
        let mut touched = 0;
        let mut buf = Vec::new();
        for k in 0..1500 {
            // Mostly near the surface, some anywhere.
            let c = if k % 3 == 0 {
                rng.vec(-2.5, 2.5) + off
            } else {
                let v = (rng.unit() * mesh.positions.len() as f32) as usize;
                mesh.positions[v.min(mesh.positions.len() - 1)] + rng.vec(-0.3, 0.3)
            };
            let r = if k % 4 == 0 { rng.range(0.0, 1.5) } else { rng.range(0.0, 0.3) };
            if k % 5 == 0 {
                // A reused buffer holding more (and other) contacts: none
                // of them may show through.
                let stale = Contact {
                    point: Vec3::ONE,
                    normal: Vec3::X,
                    depth: 7.0,
                    feature: Feature::Lathe {
                        part: crate::surface::lathe::LathePart::Side,
                        uv: glam::DVec2::ONE,
                    },
                };
                buf = vec![stale; 3000];
            }
            bvh.sphere_contacts_into(c, r, &mut buf);
            assert_eq!(
                buf,
                bvh.sphere_contacts(c, r),
                "{name} sphere {k}: the buffer is overwritten"
            );
            let want = brute::sphere(&tris, c, r);
            let mut got: Vec<(u32, f32)> =
                buf.iter().map(|x| (x.feature.triangle().unwrap() as u32, x.depth)).collect();
            got.sort_unstable_by_key(|x| x.0);
            assert_eq!(got, want, "{name} sphere {k} at {c} r {r}");
            for x in &buf {
                assert!(x.depth > 0.0 && x.depth <= r);
                assert!((x.normal.length() - 1.0).abs() < 1e-5);
                let d = (c - x.point).length();
                assert!(d < 1e-6 || (c - x.point).normalize().dot(x.normal) > 0.9999);
                // The four-lane normals are the scalar `contact`'s, bit for bit.
                if let Some(n) = ((c - x.point) / d).try_normalize().filter(|_| d > 0.0) {
                    assert_eq!(x.normal, n, "{name} sphere {k}");
                }
            }
            let deepest = bvh.sphere_contact(c, r);
            match want.iter().map(|x| x.1).reduce(f32::max) {
                None => assert!(deepest.is_none()),
                Some(m) => {
                    let d = deepest.unwrap();
                    assert!((d.depth - m).abs() <= 1e-6, "{name} {k}: {} vs {m}", d.depth);
                    touched += 1;
                }
            }
        }
        assert!(touched > 300, "{name}: {touched}");
    }
}

#[test]
fn every_topology_gives_the_same_answers() {
    let s = crate::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let mut list = Mesh::new();
    tessellate(&s, &TessellationOptions::uniform(16, 8), &mut list).unwrap();
    let mut strips = Mesh::new();
    let opts = TessellationOptions::uniform(16, 8)
        .with_topology(Topology::TriangleStrip(StripForm::Restart));
    tessellate(&s, &opts, &mut strips).unwrap();
    let fans = list.to_triangle_fans();
    let a = MeshBvh::new(&list).unwrap();
    for m in [&strips, &fans] {
        let b = MeshBvh::new(m).unwrap();
        assert_eq!(a.triangle_count(), b.triangle_count());
        let mut rng = Rng::new(4);
        for _ in 0..200 {
            let o = rng.vec(-3.0, 3.0);
            let d = -o + rng.vec(-0.5, 0.5);
            let (ha, hb) = (
                a.cast_ray(Ray::new(o, d), f32::INFINITY),
                b.cast_ray(Ray::new(o, d), f32::INFINITY),
            );
            assert_eq!(ha.map(|h| h.t), hb.map(|h| h.t));
            let p = rng.vec(-2.0, 2.0);
            assert_eq!(a.closest_point(p).unwrap().distance, b.closest_point(p).unwrap().distance);
        }
    }
}

#[test]
fn ray_edge_cases() {
    let bvh = MeshBvh::new(&quad()).unwrap();
    // Parallel to the face, above it and within its plane: no hit.
    assert!(bvh.cast_ray(Ray::new(Vec3::new(-1.0, 0.5, 1.0), Vec3::X), 10.0).is_none());
    assert!(bvh.cast_ray(Ray::new(Vec3::new(-1.0, 0.5, 0.0), Vec3::X), 10.0).is_none());
    assert!(bvh
        .cast_ray(Ray::new(Vec3::new(-1.0, 0.25, 0.0), Vec3::new(1.0, 0.5, 0.0)), 10.0)
        .is_none());
    // Exactly through the shared diagonal: the lower triangle index wins.
    let h = bvh.cast_ray(Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z), 10.0).unwrap();
    assert_eq!(
        (h.t, h.feature.triangle().unwrap(), h.normal, h.front_face),
        (1.0, 0, Vec3::Z, true)
    );
    assert_eq!(h.feature.barycentric().unwrap(), Vec3::new(0.5, 0.0, 0.5));
    // Exactly through a corner shared by both, and the boundary edge x = 1.
    let h = bvh.cast_ray(Ray::new(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z), 10.0).unwrap();
    assert_eq!(
        (h.t, h.feature.triangle().unwrap(), h.feature.barycentric().unwrap()),
        (2.0, 0, Vec3::X)
    );
    let h = bvh.cast_ray(Ray::new(Vec3::new(1.0, 1.0, -2.0), Vec3::Z), 10.0).unwrap();
    assert_eq!((h.t, h.feature.triangle().unwrap()), (2.0, 0));
    let h = bvh.cast_ray(Ray::new(Vec3::new(1.0, 0.25, 3.0), -Vec3::Z), 10.0).unwrap();
    assert_eq!(
        (h.t, h.feature.triangle().unwrap(), h.feature.barycentric().unwrap()),
        (3.0, 0, Vec3::new(0.0, 0.75, 0.25))
    );
    assert!(bvh.cast_ray(Ray::new(Vec3::new(1.0 + 1e-6, 0.25, 3.0), -Vec3::Z), 10.0).is_none());
    // The origin on the surface: t = 0. Behind the origin, past max_t: none.
    let h =
        bvh.cast_ray(Ray::new(Vec3::new(0.75, 0.25, 0.0), Vec3::new(0.0, 1.0, 1.0)), 10.0).unwrap();
    assert_eq!(h.t, 0.0);
    assert!(bvh.cast_ray(Ray::new(Vec3::new(0.5, 0.5, 1.0), Vec3::Z), 10.0).is_none());
    assert!(bvh.cast_ray(Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z), 0.999).is_none());
    assert!(bvh.cast_ray(Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z), 1.0).is_some());
    // Bad rays: None, never NaN.
    for (o, d, t) in [
        (Vec3::ZERO, Vec3::ZERO, 1.0),
        (Vec3::new(0.5, 0.5, 1.0), Vec3::new(0.0, 0.0, f32::NAN), 1.0),
        (Vec3::new(0.5, f32::INFINITY, 1.0), -Vec3::Z, 1.0),
        (Vec3::new(0.5, 0.5, 1.0), -Vec3::Z, -1.0),
        (Vec3::new(0.5, 0.5, 1.0), -Vec3::Z, f32::NAN),
    ] {
        assert!(bvh.cast_ray(Ray::new(o, d), t).is_none(), "{o} {d} {t}");
    }
    // A tiny direction still works, t in its units.
    let h = bvh
        .cast_ray(Ray::new(Vec3::new(0.5, 0.25, 1.0), Vec3::new(0.0, 0.0, -1e-20)), f32::MAX)
        .unwrap();
    assert!(rel_eq(h.t, 1e20, 1e-6));
}

#[test]
fn rays_from_inside_face_inwards() {
    let mesh = sphere_mesh(32, 16);
    let bvh = MeshBvh::new(&mesh).unwrap();
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let o = rng.vec(-0.5, 0.5);
        let d = rng.dir();
        let h = bvh
            .cast_ray(Ray::new(o, d), f32::INFINITY)
            .expect("a ray from inside a closed mesh hits");
        assert!(!h.front_face);
        // The inward normal points back towards the inside (the origin's side).
        assert!(h.normal.dot(h.point) < 0.0 && h.normal.dot(d) < 0.0);
        assert!((h.point.length() - 1.0).abs() < 0.01);
        let out = bvh.cast_ray(Ray::new(h.point * 2.0, -h.point), f32::INFINITY).unwrap();
        assert!(out.front_face && out.normal.dot(out.point) > 0.0);
    }
}

#[test]
fn closest_point_and_sphere_edge_cases() {
    let bvh = MeshBvh::new(&quad()).unwrap();
    // On the surface: distance 0; on the shared edge: the lower index.
    let c = bvh.closest_point(Vec3::new(0.5, 0.5, 0.0)).unwrap();
    assert_eq!((c.distance, c.feature.triangle().unwrap()), (0.0, 0));
    // Beyond an edge and a corner.
    let c = bvh.closest_point(Vec3::new(2.0, 0.5, 1.0)).unwrap();
    assert_eq!(c.point, Vec3::new(1.0, 0.5, 0.0));
    assert!((c.distance - 2f32.sqrt()).abs() < 1e-6);
    assert!(bvh.closest_point(Vec3::new(f32::NAN, 0.0, 0.0)).is_none());
    // A centre on the surface: the normal is the face normal.
    let k = bvh.sphere_contacts(Vec3::new(0.75, 0.25, 0.0), 0.1);
    assert_eq!(k.len(), 1);
    assert_eq!((k[0].normal, k[0].depth, k[0].feature.triangle().unwrap()), (Vec3::Z, 0.1, 0));
    // Exactly touching is not a contact; radius 0 touches nothing.
    assert!(bvh.sphere_contacts(Vec3::new(0.5, 0.5, 1.0), 1.0).is_empty());
    assert!(bvh.sphere_contacts(Vec3::new(0.5, 0.5, 0.0), 0.0).is_empty());
    assert!(bvh.sphere_contacts(Vec3::new(0.5, 0.5, 0.0), -1.0).is_empty());
    assert!(bvh.sphere_contacts(Vec3::new(0.5, 0.5, 0.0), f32::NAN).is_empty());
    assert!(bvh.sphere_contact(Vec3::new(0.5, 0.5, 0.0), f32::INFINITY).is_none());
    // A big sphere touches both; the deepest is the one nearest the centre.
    let k = bvh.sphere_contacts(Vec3::new(0.9, 0.1, 0.2), 5.0);
    let mut touched: Vec<_> = k.iter().map(|c| c.feature.triangle().unwrap()).collect();
    touched.sort_unstable();
    assert_eq!(touched, [0, 1]);
    let d = bvh.sphere_contact(Vec3::new(0.9, 0.1, 0.2), 5.0).unwrap();
    assert_eq!(d.feature.triangle().unwrap(), 0);
    assert!((d.depth - 4.8).abs() < 1e-6);
}

#[test]
fn degenerate_triangles_are_skipped_and_empty_meshes_answer_nothing() {
    let mut m = quad();
    // A collinear triangle (0, 1, 4) with 4 on the x axis, and one whose
    // corners coincide in space but not in index.
    m.positions.push(Vec3::new(2.0, 0.0, 0.0));
    m.positions.push(Vec3::ZERO);
    m.indices.extend([0, 1, 4, 5, 0, 0, 0, 5, 4]);
    let bvh = MeshBvh::new(&m).unwrap();
    assert_eq!(bvh.triangles().len(), 4); // (5, 0, 0) has a repeated index
    assert_eq!(bvh.triangle_count(), 2);
    let h = bvh.cast_ray(Ray::new(Vec3::new(1.5, 0.0, 1.0), -Vec3::Z), 10.0);
    assert!(h.is_none());
    let c = bvh.closest_point(Vec3::new(1.5, 0.0, 0.0)).unwrap();
    assert!(c.feature.triangle().unwrap() < 2 && (c.distance - 0.5).abs() < 1e-6);
    assert!(bvh.sphere_contacts(Vec3::new(1.9, 0.0, 0.0), 0.5).is_empty());

    for empty in [Mesh::new(), Mesh { indices: vec![0, 1, 4], ..m.clone() }] {
        let bvh = MeshBvh::new(&empty).unwrap();
        assert_eq!((bvh.triangle_count(), bvh.node_count()), (0, 0));
        assert!(bvh.bounds().is_none());
        assert!(bvh.cast_ray(Ray::new(Vec3::Z, -Vec3::Z), 10.0).is_none());
        assert!(bvh.closest_point(Vec3::ZERO).is_none());
        assert!(bvh.sphere_contacts(Vec3::ZERO, 10.0).is_empty());
        assert!(bvh.sphere_contact(Vec3::ZERO, 10.0).is_none());
    }
}

#[test]
fn large_and_small_scales_work() {
    for scale in [1e-6f32, 1e6] {
        let mut m = quad();
        m.positions.iter_mut().for_each(|p| *p *= scale);
        let bvh = MeshBvh::new(&m).unwrap();
        assert_eq!(bvh.triangle_count(), 2);
        let o = Vec3::new(0.25, 0.5, 2.0) * scale;
        let h = bvh.cast_ray(Ray::new(o, -Vec3::Z * scale), f32::INFINITY).unwrap();
        assert_eq!((h.t, h.feature.triangle().unwrap(), h.normal), (2.0, 1, Vec3::Z));
        let c = bvh.closest_point(o).unwrap();
        assert!((c.distance / scale - 2.0).abs() < 1e-6);
        let k = bvh.sphere_contact(o, 2.5 * scale).unwrap();
        let (depth, normal) = (k.depth / scale, k.normal);
        assert!((depth - 0.5).abs() < 1e-5 && (normal - Vec3::Z).length() < 1e-5, "{k:?}");
    }
}

#[test]
fn invalid_meshes_are_rejected() {
    let mut m = quad();
    m.positions[2].y = f32::INFINITY;
    assert_eq!(
        MeshBvh::new(&m),
        Err(MeshError::NotFinite {
            attribute: "positions",
            index: 2,
            value: vec![1.0, f32::INFINITY, 0.0]
        })
    );
    let mut m = quad();
    m.positions[1].x = f32::NAN;
    assert!(matches!(
        MeshBvh::new(&m),
        Err(MeshError::NotFinite { attribute: "positions", index: 1, .. })
    ));
    let mut m = quad();
    m.indices[5] = 4;
    assert_eq!(
        MeshBvh::new(&m),
        Err(MeshError::IndexOutOfRange { index: 5, value: 4, vertices: 4 })
    );
    let mut m = quad();
    m.indices.pop();
    assert_eq!(MeshBvh::new(&m), Err(MeshError::IndexCount(5)));
    // RESTART is an error in a list, a separator in a fan.
    let mut m = quad();
    m.indices[3] = RESTART;
    assert!(matches!(MeshBvh::new(&m), Err(MeshError::IndexOutOfRange { index: 3, .. })));
    let fan = Mesh {
        indices: vec![0, 1, 2, RESTART, 0, 2, 3],
        topology: Topology::TriangleFan,
        ..quad()
    };
    assert_eq!(MeshBvh::new(&fan).unwrap().triangle_count(), 2);
    // Attributes the queries do not read are not checked.
    let mut m = quad();
    m.normals = vec![Vec3::NAN; 4];
    assert!(MeshBvh::new(&m).is_ok());
}

/// The padded box of lane `l` of a 4-wide node.
fn lane_box(w: &Wide, l: usize) -> (Vec3, Vec3) {
    let b = &w.bounds;
    (Vec3::new(b[0][l], b[1][l], b[2][l]), Vec3::new(b[3][l], b[4][l], b[5][l]))
}

/// Every triangle reached once, boxes nested, leaves small, lanes used
/// from the first, empty lanes empty; returns the depth of the 4-wide tree.
fn check_tree(bvh: &MeshBvh) -> usize {
    let mut seen = vec![false; bvh.triangle_count()];
    let mut visited = vec![false; bvh.nodes.len()];
    let mut max_depth = 0;
    let root = bvh.bounds().unwrap();
    let mut stack = vec![(0usize, 0usize, root.min, root.max)];
    while let Some((k, depth, pmin, pmax)) = stack.pop() {
        assert!(!visited[k]);
        visited[k] = true;
        max_depth = max_depth.max(depth);
        let w = bvh.nodes[k];
        let used = (0..4).take_while(|&l| w.bounds[0][l] <= w.bounds[3][l]).count();
        assert!(used >= 1);
        // Only a root over a single leaf has one lane.
        assert!(used >= 2 || (k == 0 && w.count[0] > 0));
        for l in used..4 {
            let (min, max) = lane_box(&w, l);
            assert_eq!((min, max), (Vec3::INFINITY, Vec3::NEG_INFINITY));
            assert_eq!((w.child[l], w.count[l]), (0, 0));
        }
        for l in 0..used {
            let (min, max) = lane_box(&w, l);
            assert!(min.cmpge(pmin - 1e-3).all() && max.cmple(pmax + 1e-3).all());
            if w.count[l] > 0 {
                assert!(w.count[l] as usize <= MAX_LEAF);
                for s in w.child[l] as usize..(w.child[l] + w.count[l]) as usize {
                    assert!(!seen[s]);
                    seen[s] = true;
                    for p in bvh.corners[s] {
                        // Strictly inside: the padding.
                        assert!(p.cmpgt(min).all() && p.cmplt(max).all());
                    }
                }
            } else {
                stack.push((w.child[l] as usize, depth + 1, min, max));
            }
        }
    }
    assert!(seen.iter().all(|&s| s));
    assert!(visited.iter().all(|&s| s));
    max_depth
}

#[test]
fn tree_is_well_formed() {
    let mesh = soup(5000, 12);
    let bvh = MeshBvh::new(&mesh).unwrap();
    let depth = check_tree(&bvh);
    assert!(depth < 20, "{depth}");
    for (name, mesh, _) in meshes() {
        let bvh = MeshBvh::new(&mesh).unwrap();
        let depth = check_tree(&bvh);
        assert!(depth < 20, "{name}: {depth}");
        // Collapsed: fewer than `n − 1` binary inner nodes, mostly three to
        // a 4-wide node (a soup of overlapping triangles has many leaves of
        // one triangle).
        assert!(bvh.node_count() * 2 <= bvh.triangle_count(), "{name}: {}", bvh.node_count());
    }
    // Coincident triangles (identical centroids) still split into small leaves.
    let mut m = Mesh::new();
    for k in 0..100u32 {
        m.positions.extend([Vec3::ZERO, Vec3::X, Vec3::Y]);
        m.indices.extend([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    let bvh = MeshBvh::new(&m).unwrap();
    check_tree(&bvh);
    assert!(bvh.nodes.iter().all(|n| n.count.iter().all(|&c| c as usize <= MAX_LEAF)));
    assert_eq!(
        bvh.cast_ray(Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z), 2.0)
            .unwrap()
            .feature
            .triangle()
            .unwrap(),
        0
    );
    assert_eq!(bvh.sphere_contacts(Vec3::new(0.2, 0.2, 0.1), 0.2).len(), 100);
}

/// The triangles per four-lane group the SAH leaves of `bvh` fill, on
/// average (4 at best).
fn group_fill(bvh: &MeshBvh) -> f64 {
    let (mut tris, mut groups) = (0, 0);
    for w in &bvh.nodes {
        for &c in &w.count {
            tris += c as usize;
            groups += (c as usize).div_ceil(4);
        }
    }
    tris as f64 / groups as f64
}

/// The SAH costs a leaf by its four-triangle groups, so on smooth meshes
/// the leaves fill them (costed per triangle, the sphere's held 2.0 a
/// group).
#[test]
fn sah_leaves_fill_their_simd_groups() {
    for (name, mesh) in [("sphere", sphere_mesh(96, 48)), ("torus", torus_mesh())] {
        let fill = group_fill(&MeshBvh::new(&mesh).unwrap());
        assert!(fill >= 3.0, "{name}: {fill} triangles per group");
    }
}

/// The same hierarchy whatever the number of threads that build it.
#[cfg(feature = "rayon")]
#[test]
fn tree_does_not_depend_on_threads() {
    let mesh = soup(3 * PARALLEL, 21);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let four = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap();
    for build in BUILDS {
        let a = one.install(|| MeshBvh::with_build(&mesh, build).unwrap());
        let b = four.install(|| MeshBvh::with_build(&mesh, build).unwrap());
        assert!(a.node_count() > 1000);
        assert!(a == b, "{build:?}");
        check_tree(&a);
    }
}

/// The Morton build: deterministic, shallow, and its leaves small, also
/// for coincident centroids (all codes equal) and a flat mesh (a zero
/// centroid extent on one axis).
#[test]
fn morton_tree_is_well_formed() {
    let mesh = soup(5000, 13);
    let a = MeshBvh::with_build(&mesh, BvhBuild::Morton).unwrap();
    let b = MeshBvh::with_build(&mesh, BvhBuild::Morton).unwrap();
    assert!(a == b);
    assert!(check_tree(&a) < 20);
    assert!(a.nodes.iter().all(|n| n.count.iter().all(|&c| c as usize <= MORTON_LEAF)));
    // The same triangles, in another order than the SAH build's.
    let sah = MeshBvh::new(&mesh).unwrap();
    assert_eq!(brute::tris(&a), brute::tris(&sah));
    assert_ne!(a.ids, sah.ids);
    let mut m = Mesh::new();
    for k in 0..100u32 {
        m.positions.extend([Vec3::ZERO, Vec3::X, Vec3::Y]);
        m.indices.extend([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    let bvh = MeshBvh::with_build(&m, BvhBuild::Morton).unwrap();
    check_tree(&bvh);
    assert!(bvh.nodes.iter().all(|n| n.count.iter().all(|&c| c as usize <= MORTON_LEAF)));
    assert_eq!(bvh.sphere_contacts(Vec3::new(0.2, 0.2, 0.1), 0.2).len(), 100);
    let mut flat = soup(400, 5);
    for p in &mut flat.positions {
        p.z = 0.0;
    }
    let bvh = MeshBvh::with_build(&flat, BvhBuild::Morton).unwrap();
    check_tree(&bvh);
    let tris = brute::tris(&bvh);
    assert!(tris.len() > 300);
    let p = Vec3::new(0.3, 0.2, 1.0);
    assert_eq!(bvh.closest_point(p).unwrap().distance, brute::closest(&tris, p).unwrap().0);
}

/// The radix sort orders by code, ties in the original order.
#[test]
fn morton_order_sorts_stably() {
    let mut rng = Rng::new(77);
    let items: Vec<Item> = (0..3000)
        .map(|k| {
            // Few distinct centroids, so many equal codes.
            let c = Vec3A::from((rng.vec(0.0, 4.0) * 2.0).floor() * 0.5);
            Item { min: c, max: c, triangle: k }
        })
        .collect();
    let (sorted, codes) = morton_order(&items, &Bounds::of(&items));
    assert_eq!(sorted.len(), items.len());
    assert!(codes.windows(2).all(|w| w[0] <= w[1]));
    for (w, c) in sorted.windows(2).zip(codes.windows(2)) {
        if c[0] == c[1] {
            assert!(w[0].triangle < w[1].triangle);
            assert_eq!(w[0].min, w[1].min);
        }
    }
    let mut ids: Vec<u32> = sorted.iter().map(|it| it.triangle).collect();
    ids.sort_unstable();
    assert!(ids.iter().enumerate().all(|(k, &i)| k as u32 == i));
    assert_eq!(spread(0x1f_ffff), 0x1249_2492_4924_9249);
    assert_eq!(spread(0b101), 0b1_000_001);
}

/// Every query against brute force, exactly (the same per-triangle
/// arithmetic gives the same numbers, and ties go to the lower index):
/// random rays (some along axes, so with zero direction components),
/// `rays`, random points and spheres, all around `lo .. hi`.
fn agree_exactly(name: &str, mesh: &Mesh, rays: &[(Vec3, Vec3)], seed: u64) {
    for build in BUILDS {
        let bvh = MeshBvh::with_build(mesh, build).unwrap();
        agree_exactly_with(&format!("{name} ({build:?})"), mesh, &bvh, rays, seed);
    }
}

fn agree_exactly_with(name: &str, mesh: &Mesh, bvh: &MeshBvh, rays: &[(Vec3, Vec3)], seed: u64) {
    check_tree(bvh);
    let tris = brute::tris(bvh);
    let b = bvh.bounds().unwrap();
    let (lo, hi) = (b.min - (b.max - b.min) * 0.5 - 0.1, b.max + (b.max - b.min) * 0.5 + 0.1);
    let mut rng = Rng::new(seed);
    let point = |rng: &mut Rng| {
        Vec3::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y), rng.range(lo.z, hi.z))
    };
    let axes = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z];
    let mut all: Vec<(Vec3, Vec3, f32)> =
        rays.iter().map(|&(o, d)| (o, d, f32::INFINITY)).collect();
    for k in 0..600 {
        let o = point(&mut rng);
        let d = match k % 3 {
            0 => point(&mut rng) - o,
            1 => axes[k % 6],
            _ => rng.dir(),
        };
        all.push((o, d, if k % 7 == 0 { rng.range(0.0, 1.0) } else { f32::INFINITY }));
    }
    let mut hits = 0;
    for (k, &(o, d, max_t)) in all.iter().enumerate() {
        let got = bvh.cast_ray(Ray::new(o, d), max_t);
        let want = brute::ray(&tris, o, d, max_t);
        let got_tid = got.map(|h| (h.t, h.feature.triangle().unwrap() as u32));
        assert_eq!(got_tid, want, "{name} ray {k} from {o} along {d}");
        if let Some(h) = got {
            hits += 1;
            // Barycentrics as the per-triangle test gives them.
            let [a, b, c] =
                bvh.triangles()[h.feature.triangle().unwrap()].map(|i| mesh.positions[i as usize]);
            let (t, u, v) = ray_triangle(o, d, a, b, c).unwrap();
            assert_eq!(t, h.t);
            assert_eq!(h.feature.barycentric(), Some(Vec3::new(1.0 - u - v, u, v)));
        }
    }
    assert!(hits > 0 || tris.is_empty(), "{name}: no ray hit");
    for k in 0..400 {
        let p = if k % 4 == 0 {
            let (_, [a, b, c]) = tris[k % tris.len()];
            // On a corner, an edge or the face of a triangle.
            [a, (a + b) * 0.5, (a + b + c) / 3.0, b][k / 4 % 4]
        } else {
            point(&mut rng)
        };
        let got = bvh.closest_point(p).unwrap();
        let (d, _) = brute::closest(&tris, p).unwrap();
        assert_eq!(got.distance, d, "{name} point {k} at {p}");
        let id = got.feature.triangle().unwrap();
        let &(_, [a, b, c]) = tris.iter().find(|t| t.0 as usize == id).unwrap();
        assert_eq!(
            closest_on_triangle(p, a, b, c),
            (got.point, got.feature.barycentric().unwrap())
        );
        let r = d * rng.range(0.5, 2.0) + if k % 5 == 0 { 0.0 } else { 0.05 };
        let want = brute::sphere(&tris, p, r);
        let mut got: Vec<(u32, f32)> = bvh
            .sphere_contacts(p, r)
            .iter()
            .map(|x| (x.feature.triangle().unwrap() as u32, x.depth))
            .collect();
        got.sort_unstable_by_key(|x| x.0);
        assert_eq!(got, want, "{name} sphere {k} at {p} r {r}");
        // The deepest: the lowest index of the deepest ones.
        let deepest = want.iter().fold(None, |m: Option<(u32, f32)>, &x| match m {
            Some(m) if m.1 >= x.1 => Some(m),
            _ => Some(x),
        });
        let got = bvh.sphere_contact(p, r).map(|c| (c.feature.triangle().unwrap() as u32, c.depth));
        assert_eq!(got.map(|g| g.1), deepest.map(|g| g.1), "{name} deepest {k}");
    }
}

/// Rays lying in the face planes of every node box and of every
/// triangle's own box, moving within the plane (a zero direction
/// component), across the box.
fn face_rays(mesh: &Mesh) -> Vec<(Vec3, Vec3)> {
    let bvh = MeshBvh::new(mesh).unwrap();
    let morton = MeshBvh::with_build(mesh, BvhBuild::Morton).unwrap();
    let mut boxes: Vec<(Vec3, Vec3)> = Vec::new();
    for w in bvh.nodes.iter().zip(&morton.nodes).flat_map(|(a, b)| [a, b]) {
        for l in 0..4 {
            let (min, max) = lane_box(w, l);
            if min.x <= max.x {
                boxes.push((min, max));
            }
        }
    }
    for c in bvh.corners().iter().take(300) {
        boxes.push((c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2])));
    }
    let mut rays = Vec::new();
    for (k, &(min, max)) in boxes.iter().enumerate().take(600) {
        let mid = (min + max) * 0.5;
        for axis in 0..3 {
            // In the plane `x[axis] = min` or `max`, from outside the box to its far side.
            let mut o = min - (max - min);
            o[axis] = if k % 2 == 0 { min[axis] } else { max[axis] };
            let mut d = mid - o;
            d[axis] = 0.0;
            rays.push((o, d));
            let mut d2 = d;
            d2[(axis + 1) % 3] = 0.0;
            rays.push((o, d2));
        }
    }
    rays
}

#[test]
fn wide_tree_agrees_with_brute_force_on_random_meshes() {
    let mut rng = Rng::new(31);
    for seed in 0..4 {
        let mut m = soup(700 + 500 * seed as usize, 40 + seed);
        // More degenerate triangles: repeated corners and collinear ones.
        for k in 0..60u32 {
            let a = rng.vec(-3.0, 3.0);
            let b = rng.vec(-3.0, 3.0);
            let base = m.positions.len() as u32;
            m.positions.extend([a, if k % 2 == 0 { a } else { b }, a + (b - a) * 2.0]);
            m.indices.extend([base, base + 1, base + 2]);
        }
        let rays = face_rays(&m);
        agree_exactly(&format!("soup {seed}"), &m, &rays, seed);
    }
}

#[test]
fn wide_tree_agrees_with_brute_force_on_special_meshes() {
    // A single triangle.
    let one = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(0.3, 0.8, 0.2)],
        indices: vec![0, 1, 2],
        ..Mesh::default()
    };
    agree_exactly("one", &one, &face_rays(&one), 1);
    // Coincident centroids: triangles turned about one centre, and copies.
    let mut spin = Mesh::new();
    let mut rng = Rng::new(8);
    for k in 0..300u32 {
        let (c, s) = (k as f32 * 0.37).sin_cos();
        let a = Vec3::new(c, s, 0.1 * (k % 7) as f32);
        let b = Vec3::new(-s, c * 0.5, rng.range(-1.0, 1.0));
        let base = spin.positions.len() as u32;
        // The three corners sum to zero: every centroid is the origin.
        spin.positions.extend([a, b, -a - b]);
        spin.indices.extend([base, base + 1, base + 2]);
        if k % 10 == 0 {
            spin.indices.extend([base, base + 1, base + 2]);
        }
    }
    agree_exactly("spin", &spin, &face_rays(&spin), 2);
    // A flat mesh (all z = 0): a jittered grid, with rays in its plane.
    let mut flat = Mesh::new();
    let n = 40u32;
    for j in 0..=n {
        for i in 0..=n {
            let jit = if i % 3 == 0 { rng.range(-0.2, 0.2) } else { 0.0 };
            flat.positions.push(Vec3::new(i as f32 + jit, j as f32 * 0.5, 0.0));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let v = j * (n + 1) + i;
            flat.indices.extend([v, v + 1, v + n + 2, v, v + n + 2, v + n + 1]);
        }
    }
    let mut rays = face_rays(&flat);
    for k in 0..200 {
        let o = Vec3::new(rng.range(-5.0, 45.0), rng.range(-5.0, 25.0), 0.0);
        // In the plane (never a hit), and through it.
        rays.push((o, Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0)));
        rays.push((o + Vec3::Z * (k as f32 * 0.01), Vec3::new(0.0, 0.0, -1.0)));
        rays.push((o + Vec3::Z, rng.vec(-1.0, 1.0) - Vec3::Z));
    }
    agree_exactly("flat", &flat, &rays, 3);
}

/// The per-triangle primitives against independent f64 computations.
#[test]
fn primitives_match_f64_references() {
    let mut rng = Rng::new(6);
    for _ in 0..3000 {
        let [a, b, c] = [rng.vec(-1.0, 1.0), rng.vec(-1.0, 1.0), rng.vec(-1.0, 1.0)];
        let p = rng.vec(-2.0, 2.0);
        let (q, w) = closest_on_triangle(p, a, b, c);
        // Reference: the best of the plane projection (if inside) and the
        // three edges, in f64.
        let (a64, b64, c64, p64) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3(), p.as_dvec3());
        let seg = |x: DVec3, y: DVec3| {
            let t = ((p64 - x).dot(y - x) / (y - x).length_squared()).clamp(0.0, 1.0);
            (x + (y - x) * t - p64).length()
        };
        let mut best = seg(a64, b64).min(seg(b64, c64)).min(seg(c64, a64));
        let n = (b64 - a64).cross(c64 - a64);
        let proj = p64 - n * ((p64 - a64).dot(n) / n.length_squared());
        let inside = [(a64, b64), (b64, c64), (c64, a64)]
            .iter()
            .all(|&(x, y)| (y - x).cross(proj - x).dot(n) >= 0.0);
        if inside {
            best = best.min((proj - p64).length());
        }
        let d = (q - p).length() as f64;
        assert!((d - best).abs() < 2e-6, "{d} vs {best}");
        assert!((a * w.x + b * w.y + c * w.z - q).length() < 1e-5);
        assert!(w.min_element() >= 0.0 && (w.element_sum() - 1.0).abs() < 1e-5);

        let d = rng.dir();
        let plane_t = (a64 - p64).dot(n) / d.as_dvec3().dot(n);
        let x = p64 + d.as_dvec3() * plane_t;
        let lam = [(b64, c64), (c64, a64), (a64, b64)]
            .map(|(y, z)| (z - y).cross(x - y).dot(n) / n.length_squared());
        let margin = lam.iter().copied().fold(f64::INFINITY, f64::min);
        match ray_triangle(p, d, a, b, c) {
            Some((t, u, v)) => {
                assert!(margin > -1e-5, "{margin}");
                assert!((t as f64 - plane_t).abs() < 1e-4 * plane_t.abs().max(1.0));
                assert!((u as f64 - lam[1]).abs() < 1e-4 && (v as f64 - lam[2]).abs() < 1e-4);
            }
            None => assert!(margin < 1e-5, "{margin}"),
        }
    }
}
