//! Mesh collision against parry3d 0.31.1: [`MeshBvh`] against parry's
//! `TriMesh` (its own BVH) on the same triangles.
//!
//! Three meshes from the tessellator: a unit sphere (uniform 316 × 160) and
//! a torus of radii 1 and 0.3 (uniform 320 × 160), about 100 000 triangles
//! each, and `sphere-1m`, a unit sphere of 10⁶ triangles (uniform 1000 ×
//! 500); in a quick run about 4 000, 4 000 and 8 000 triangles. Per mesh:
//!
//! * `ray`: rays from random points on a sphere of three times the mesh's
//!   radius towards random points of its box (most hit, some miss), closest
//!   hit with its normal: [`RayCast::cast_ray`](armature::collide::RayCast::cast_ray) (which also gives barycentrics)
//!   against `TriMesh::cast_local_ray_and_get_normal` (two-sided, as ours).
//! * `closest_point`: random points in the box grown by half its size:
//!   [`PointQuery::closest_point`](armature::collide::PointQuery::closest_point) against
//!   `TriMesh::project_local_point_and_get_feature` (point and triangle).
//! * `sphere_contacts`: spheres of radius 0.02–0.2 centred near the surface,
//!   every touched triangle with its depth: [`MeshBvh::sphere_contacts_into`]
//!   against parry's BVH `intersect_aabb` plus `Triangle::project_local_point`
//!   per candidate (parry has no all-contacts query for a ball and a mesh).
//! * `deepest`: the same spheres, deepest contact only: [`SphereContact::sphere_contact`](armature::collide::SphereContact::sphere_contact)
//!   against `parry3d::query::contact(TriMesh, Ball)`.
//! * `build sah`: [`MeshBvh::new`] (the binned-SAH build every query case
//!   above uses) against `TriMesh::new`, from the [`Mesh`].
//! * `build morton`: [`MeshBvh::with_build`] with [`BvhBuild::Morton`]
//!   against `TriMesh::new`; and `ray morton`, `closest_point morton`, the
//!   ray and closest-point cases on that tree, for what it costs per query.
//!
//! Before timing, every query's answers are checked to agree: hit or miss,
//! `t`, distances and depths to [`COLLIDE_TOL`] relative (the libraries
//! round differently in `f32`), the same touched triangles.

use crate::harness::{BenchError, Case, Config, Peer};
use armature::collide::{Contact, PointQuery as _, Ray as ARay, RayCast as _, SphereContact as _};
use armature::mesh::{tessellate, BvhBuild, Mesh, MeshBvh, TessellationOptions};
use armature::rng::SplitMix64 as Rng;
use glam::{DVec3, Vec3};
use parry3d::bounding_volume::Aabb as PAabb;
use parry3d::math::{Pose, Vector as PVec};
use parry3d::query::{PointQuery, Ray, RayCast};
use parry3d::shape::{Ball, TriMesh};
use std::hint::black_box;
use std::rc::Rc;

/// The peer's name in the results.
pub const PARRY: &str = "parry3d 0.31.1";

/// Relative agreement required between ours and parry (both are `f32`).
pub const COLLIDE_TOL: f64 = 1e-4;

/// Seed of the query sequences.
const SEED: u64 = 0x5EED_C011;

fn pv(v: Vec3) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

/// One mesh in both libraries.
#[derive(Clone)]
struct Scene {
    name: &'static str,
    mesh: Rc<Mesh>,
    ours: Rc<MeshBvh>,
    peer: Rc<TriMesh>,
    /// Centre and radius of the mesh's bounding sphere, and its box.
    center: Vec3,
    radius: f32,
    min: Vec3,
    max: Vec3,
}

impl Scene {
    fn new(name: &'static str, mesh: Mesh) -> Result<Self, BenchError> {
        let setup = |e: String| BenchError::Setup(format!("collide/{name}: {e}"));
        let ours = MeshBvh::new(&mesh).map_err(|e| setup(e.to_string()))?;
        let peer = peer_mesh(&mesh).map_err(setup)?;
        let b = mesh.bounds().ok_or_else(|| setup("empty mesh".into()))?;
        Ok(Self {
            name,
            center: b.center(),
            radius: b.size().length() * 0.5,
            min: b.min,
            max: b.max,
            mesh: Rc::new(mesh),
            ours: Rc::new(ours),
            peer: Rc::new(peer),
        })
    }

    /// The same scene with our tree built by `how`.
    fn with_build(mut self, how: BvhBuild) -> Result<Self, BenchError> {
        let bvh = MeshBvh::with_build(&self.mesh, how)
            .map_err(|e| BenchError::Setup(format!("collide/{}: {e}", self.name)))?;
        self.ours = Rc::new(bvh);
        Ok(self)
    }

    fn in_box(&self, rng: &mut Rng, grow: f32) -> Vec3 {
        let (lo, hi) =
            (self.min - (self.max - self.min) * grow, self.max + (self.max - self.min) * grow);
        Vec3::new(
            rng.f64_in(lo.x as f64, hi.x as f64) as f32,
            rng.f64_in(lo.y as f64, hi.y as f64) as f32,
            rng.f64_in(lo.z as f64, hi.z as f64) as f32,
        )
    }
}

fn peer_mesh(mesh: &Mesh) -> Result<TriMesh, String> {
    let vertices = mesh.positions.iter().map(|&p| pv(p)).collect();
    TriMesh::new(vertices, mesh.triangles()).map_err(|e| format!("parry TriMesh: {e:?}"))
}

fn surface_mesh(
    surface: &impl armature::surface::Surface,
    u: usize,
    v: usize,
) -> Result<Mesh, BenchError> {
    let mut m = Mesh::new();
    tessellate(surface, &TessellationOptions::uniform(u, v), &mut m)
        .map_err(|e| BenchError::Setup(e.to_string()))?;
    Ok(m)
}

/// The collision cases for this run.
///
/// # Errors
/// [`BenchError::Setup`] if a mesh cannot be built, [`BenchError::Disagree`]
/// when armature and parry3d give different answers on the inputs.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let s = |e: armature::SurfaceError| BenchError::Setup(e.to_string());
    let sphere = armature::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).map_err(s)?;
    let torus = armature::surface::torus(DVec3::ZERO, DVec3::Z, 1.0, 0.3).map_err(s)?;
    let (su, sv, tu, tv) = if cfg.quick { (64, 32, 64, 32) } else { (316, 160, 320, 160) };
    let (bu, bv) = if cfg.quick { (90, 45) } else { (1000, 500) };
    let scenes = [
        Scene::new("sphere", surface_mesh(&sphere, su, sv)?)?,
        Scene::new("torus", surface_mesh(&torus, tu, tv)?)?,
        Scene::new("sphere-1m", surface_mesh(&sphere, bu, bv)?)?,
    ];
    // Fewer queries than the curve cases: a query costs microseconds, not nanoseconds.
    let n = (cfg.n() / 50).max(100);
    let mut out = Vec::new();
    for sc in &scenes {
        out.push(ray(sc, n)?);
        out.push(closest_point(sc, n)?);
        let spheres = spheres(sc, n);
        out.push(sphere_contacts(sc, &spheres)?);
        out.push(deepest(sc, &spheres)?);
        out.push(build(sc, BvhBuild::Sah));
        out.push(build(sc, BvhBuild::Morton));
        let morton = sc.clone().with_build(BvhBuild::Morton)?;
        let mut r = ray(&morton, n)?;
        r.name = format!("collide/ray morton {}", sc.name);
        out.push(r);
        let mut c = closest_point(&morton, n)?;
        c.name = format!("collide/closest_point morton {}", sc.name);
        out.push(c);
    }
    Ok(out)
}

fn disagree(case: &str, what: &'static str, ours: f64, peer: f64, at: usize) -> BenchError {
    BenchError::Disagree {
        case: case.to_owned(),
        what,
        max_abs: (ours - peer).abs(),
        scale: ours.abs().max(peer.abs()).max(1.0),
        at: at as f64,
        tol: COLLIDE_TOL,
    }
}

fn close(a: f32, b: f32) -> bool {
    let (a, b) = (f64::from(a), f64::from(b));
    (a - b).abs() <= COLLIDE_TOL * a.abs().max(b.abs()).max(1.0)
}

fn ray(sc: &Scene, n: usize) -> Result<Case, BenchError> {
    let name = format!("collide/ray {}", sc.name);
    let mut rng = Rng::new(SEED);
    let rays: Rc<[(Vec3, Vec3)]> = (0..n)
        .map(|_| {
            let dir = loop {
                let v = Vec3::new(
                    rng.f64_in(-1.0, 1.0) as f32,
                    rng.f64_in(-1.0, 1.0) as f32,
                    rng.f64_in(-1.0, 1.0) as f32,
                );
                if (0.01..=1.0).contains(&v.length_squared()) {
                    break v.normalize();
                }
            };
            let o = sc.center + dir * (3.0 * sc.radius);
            let target = sc.in_box(&mut rng, 0.0);
            (o, (target - o).normalize())
        })
        .collect();
    let (mut hits, mut peer_wrong, mut ours_slipped) = (0, 0, 0);
    for (k, &(o, d)) in rays.iter().enumerate() {
        let a = sc.ours.cast_ray(ARay::new(o, d), f32::INFINITY);
        let b = sc.peer.cast_local_ray_and_get_normal(&Ray::new(pv(o), pv(d)), f32::MAX, false);
        hits += usize::from(a.is_some());
        if let (Some(a), Some(b)) = (a, b) {
            let dot = a.normal.dot(Vec3::new(b.normal.x, b.normal.y, b.normal.z));
            if close(a.t, b.time_of_impact) && dot.abs() >= 0.999 {
                continue;
            }
        } else if a.is_none() && b.is_none() {
            continue;
        }
        // They differ: whichever agrees with an f64 reference over every
        // triangle is right. Parry is allowed to be wrong on a few rays.
        let t = |x: Option<f64>| x.unwrap_or(-1.0);
        let reference = reference_ray(&sc.mesh, o, d);
        let ours_t = a.map(|h| f64::from(h.t));
        let ours_right = match (ours_t, reference) {
            (None, None) => true,
            (Some(x), Some(y)) => (x - y).abs() <= COLLIDE_TOL * x.abs().max(1.0),
            _ => false,
        };
        // Or it is the f32 Möller–Trumbore test's own answer over every
        // triangle (the BVH prunes exactly), which on sliver triangles can
        // slip through a shared edge: counted, and allowed as rarely as
        // parry's misses.
        if !ours_right && ours_t.is_some_and(|x| Some(x) == brute_ray_f32(&sc.mesh, o, d)) {
            ours_slipped += 1;
            continue;
        }
        if !ours_right {
            return Err(disagree(
                &name,
                "t against an f64 reference (-1: miss)",
                t(ours_t),
                t(reference),
                k,
            ));
        }
        peer_wrong += 1;
    }
    if ours_slipped * 100 > n {
        return Err(BenchError::Setup(format!(
            "{name}: armature slipped through an edge on {ours_slipped} of {n} rays"
        )));
    }
    if peer_wrong * 100 > n {
        return Err(BenchError::Setup(format!(
            "{name}: parry3d wrong on {peer_wrong} of {n} rays"
        )));
    }
    if hits == 0 {
        return Err(BenchError::Setup(format!("{name}: no ray hits")));
    }
    let (bvh, rs) = (sc.ours.clone(), rays.clone());
    let mut out = vec![None; n];
    let ours = Box::new(move || {
        let bvh = black_box(&*bvh);
        for (o, &(p, d)) in out.iter_mut().zip(black_box(&*rs)) {
            *o = bvh.cast_ray(ARay::new(p, d), f32::INFINITY);
        }
        black_box(&mut out);
    });
    let (tm, rs): (_, Vec<Ray>) =
        (sc.peer.clone(), rays.iter().map(|&(o, d)| Ray::new(pv(o), pv(d))).collect());
    let mut out = vec![None; n];
    let peer = Box::new(move || {
        let tm = black_box(&*tm);
        for (o, r) in out.iter_mut().zip(black_box(&rs)) {
            *o = tm.cast_local_ray_and_get_normal(r, f32::MAX, false);
        }
        black_box(&mut out);
    });
    Ok(Case {
        name,
        flops: None,
        measured: None,
        note: format!(
            "{} triangles, {hits}/{n} rays hit ({peer_wrong} where parry3d misses or hits \
             farther than an f64 reference, {ours_slipped} where armature's f32 test slips \
             through an edge to a farther triangle): MeshBvh::cast_ray(Ray(o, d), inf) (t, point, normal, \
             triangle, barycentrics) vs TriMesh::cast_local_ray_and_get_normal(ray, MAX, false)",
            sc.ours.triangle_count()
        ),
        evals: n,
        ours,
        peer: Some(Peer { name: PARRY, batch: peer }),
    })
}

/// The first hit over every triangle with the library's `f32`
/// Möller–Trumbore test (edges inclusive; the same operations), as `f64`.
fn brute_ray_f32(mesh: &Mesh, o: Vec3, d: Vec3) -> Option<f64> {
    let mut best: Option<f32> = None;
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|k| mesh.positions[k as usize]);
        if (b - a).cross(c - a).try_normalize().is_none() {
            continue;
        }
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            continue;
        }
        let inv = 1.0 / det;
        let s = o - a;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let v = d.dot(q) * inv;
        if !(v >= 0.0 && u + v <= 1.0) {
            continue;
        }
        let t = e2.dot(q) * inv;
        if t.is_finite() && t >= 0.0 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    }
    best.map(f64::from)
}

/// The first hit in `f64` over every triangle (no hierarchy, edges
/// inclusive with a margin of `1e-7` in barycentric units).
fn reference_ray(mesh: &Mesh, o: Vec3, d: Vec3) -> Option<f64> {
    let (o, d) = (o.as_dvec3(), d.as_dvec3());
    let mut best: Option<f64> = None;
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|k| mesh.positions[k as usize].as_dvec3());
        let n = (b - a).cross(c - a);
        let (den, n2) = (d.dot(n), n.length_squared());
        if den == 0.0 || n2 == 0.0 {
            continue;
        }
        let s = (a - o).dot(n) / den;
        let x = o + d * s;
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(y, z)| (z - y).cross(x - y).dot(n) / n2 >= -1e-7);
        if inside && s >= 0.0 && best.is_none_or(|b| s < b) {
            best = Some(s);
        }
    }
    best
}

fn closest_point(sc: &Scene, n: usize) -> Result<Case, BenchError> {
    let name = format!("collide/closest_point {}", sc.name);
    let mut rng = Rng::new(SEED + 1);
    let pts: Rc<[Vec3]> = (0..n).map(|_| sc.in_box(&mut rng, 0.5)).collect();
    for (k, &p) in pts.iter().enumerate() {
        let a = sc
            .ours
            .closest_point(p)
            .ok_or_else(|| BenchError::Setup(format!("{name}: no answer")))?;
        let (proj, _) = sc.peer.project_local_point_and_get_feature(pv(p));
        let q = Vec3::new(proj.point.x, proj.point.y, proj.point.z);
        let d = (q - p).length();
        if !close(a.distance, d) {
            return Err(disagree(&name, "distance", a.distance.into(), d.into(), k));
        }
    }
    let (bvh, ps) = (sc.ours.clone(), pts.clone());
    let mut out = vec![None; n];
    let ours = Box::new(move || {
        let bvh = black_box(&*bvh);
        for (o, &p) in out.iter_mut().zip(black_box(&*ps)) {
            *o = bvh.closest_point(p);
        }
        black_box(&mut out);
    });
    let (tm, ps): (_, Vec<PVec>) = (sc.peer.clone(), pts.iter().map(|&p| pv(p)).collect());
    let mut out = Vec::with_capacity(n);
    let peer = Box::new(move || {
        let tm = black_box(&*tm);
        out.clear();
        for &p in black_box(&ps) {
            out.push(tm.project_local_point_and_get_feature(p));
        }
        black_box(&mut out);
    });
    Ok(Case {
        name,
        flops: None,
        measured: None,
        note: format!(
            "{} triangles: MeshBvh::closest_point(p) (point, distance, triangle, barycentrics) \
             vs TriMesh::project_local_point_and_get_feature(p)",
            sc.ours.triangle_count()
        ),
        evals: n,
        ours,
        peer: Some(Peer { name: PARRY, batch: peer }),
    })
}

/// Spheres of radius 0.02–0.2 centred within 0.1 of random vertices.
fn spheres(sc: &Scene, n: usize) -> Rc<[(Vec3, f32)]> {
    let mut rng = Rng::new(SEED + 2);
    let m = &sc.mesh.positions;
    (0..n)
        .map(|_| {
            let v = m[((rng.next_f64() * m.len() as f64) as usize).min(m.len() - 1)];
            let off = Vec3::new(
                rng.f64_in(-0.1, 0.1) as f32,
                rng.f64_in(-0.1, 0.1) as f32,
                rng.f64_in(-0.1, 0.1) as f32,
            );
            (v + off, rng.f64_in(0.02, 0.2) as f32)
        })
        .collect()
}

/// Parry's touched triangles and depths: BVH candidates by box, then the
/// exact distance to each triangle.
fn peer_contacts(tm: &TriMesh, c: Vec3, r: f32, out: &mut Vec<(u32, f32)>) {
    out.clear();
    let (pc, e) = (pv(c), PVec::splat(r));
    let aabb = PAabb::new(pc - e, pc + e);
    for i in tm.bvh().intersect_aabb(&aabb) {
        let proj = tm.triangle(i).project_local_point(pc, false);
        let d = (proj.point - pc).length();
        if d < r {
            out.push((i, r - d));
        }
    }
}

fn sphere_contacts(sc: &Scene, spheres: &Rc<[(Vec3, f32)]>) -> Result<Case, BenchError> {
    let name = format!("collide/sphere_contacts {}", sc.name);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut total = 0;
    for (k, &(c, r)) in spheres.iter().enumerate() {
        sc.ours.sphere_contacts_into(c, r, &mut a);
        a.sort_unstable_by_key(|x| x.feature.triangle().unwrap());
        peer_contacts(&sc.peer, c, r, &mut b);
        b.sort_unstable_by_key(|x| x.0);
        if a.len() != b.len()
            || a.iter().zip(&b).any(|(x, y)| x.feature.triangle().unwrap() != y.0 as usize)
        {
            return Err(disagree(
                &name,
                "touched triangles (count)",
                a.len() as f64,
                b.len() as f64,
                k,
            ));
        }
        for (x, y) in a.iter().zip(&b) {
            if !close(x.depth, y.1) {
                return Err(disagree(&name, "depth", x.depth.into(), y.1.into(), k));
            }
        }
        total += a.len();
    }
    let n = spheres.len();
    let (bvh, ss) = (sc.ours.clone(), spheres.clone());
    let mut buf: Vec<Contact> = Vec::new();
    let ours = Box::new(move || {
        let bvh = black_box(&*bvh);
        let mut count = 0;
        for &(c, r) in black_box(&*ss) {
            bvh.sphere_contacts_into(c, r, &mut buf);
            count += buf.len();
        }
        black_box(count);
    });
    let (tm, ss) = (sc.peer.clone(), spheres.clone());
    let mut buf = Vec::new();
    let peer = Box::new(move || {
        let tm = black_box(&*tm);
        let mut count = 0;
        for &(c, r) in black_box(&*ss) {
            peer_contacts(tm, c, r, &mut buf);
            count += buf.len();
        }
        black_box(count);
    });
    Ok(Case {
        name,
        flops: None,
        measured: None,
        note: format!(
            "{} triangles, {:.1} contacts per sphere: MeshBvh::sphere_contacts_into vs Bvh::intersect_aabb + Triangle::project_local_point per candidate",
            sc.ours.triangle_count(),
            total as f64 / n as f64
        ),
        evals: n,
        ours,
        peer: Some(Peer { name: PARRY, batch: peer }),
    })
}

fn deepest(sc: &Scene, spheres: &Rc<[(Vec3, f32)]>) -> Result<Case, BenchError> {
    let name = format!("collide/deepest {}", sc.name);
    let ball_at = |c: Vec3| Pose::from_translation(pv(c));
    for (k, &(c, r)) in spheres.iter().enumerate() {
        let a = sc.ours.sphere_contact(c, r).map_or(-1.0, |x| f64::from(x.depth));
        let b =
            parry3d::query::contact(&Pose::IDENTITY, &*sc.peer, &ball_at(c), &Ball::new(r), 0.0)
                .map_err(|e| BenchError::Setup(format!("{name}: {e:?}")))?
                .map_or(-1.0, |x| f64::from(-x.dist));
        // parry reports touching (depth 0) as a contact; ours does not.
        let b = if b == 0.0 { -1.0 } else { b };
        if (a - b).abs() > COLLIDE_TOL * a.abs().max(b.abs()).max(1.0) {
            return Err(disagree(&name, "depth (-1 for none)", a, b, k));
        }
    }
    let n = spheres.len();
    let (bvh, ss) = (sc.ours.clone(), spheres.clone());
    let mut out = vec![None; n];
    let ours = Box::new(move || {
        let bvh = black_box(&*bvh);
        for (o, &(c, r)) in out.iter_mut().zip(black_box(&*ss)) {
            *o = bvh.sphere_contact(c, r);
        }
        black_box(&mut out);
    });
    let (tm, ss) = (sc.peer.clone(), spheres.clone());
    let mut out = Vec::with_capacity(n);
    let peer = Box::new(move || {
        let tm = black_box(&*tm);
        out.clear();
        for &(c, r) in black_box(&*ss) {
            let ball = Ball::new(r);
            out.push(
                parry3d::query::contact(&Pose::IDENTITY, tm, &ball_at(c), &ball, 0.0)
                    .ok()
                    .flatten(),
            );
        }
        black_box(&mut out);
    });
    Ok(Case {
        name,
        flops: None,
        measured: None,
        note: format!(
            "{} triangles: MeshBvh::sphere_contact(c, r) vs parry3d::query::contact(TriMesh, Ball, 0)",
            sc.ours.triangle_count()
        ),
        evals: n,
        ours,
        peer: Some(Peer { name: PARRY, batch: peer }),
    })
}

fn build(sc: &Scene, how: BvhBuild) -> Case {
    let m = sc.mesh.clone();
    let ours = Box::new(move || {
        black_box(MeshBvh::with_build(black_box(&m), how).ok());
    });
    let (tag, call) = match how {
        BvhBuild::Sah => ("sah", "MeshBvh::new(&mesh)"),
        BvhBuild::Morton => ("morton", "MeshBvh::with_build(&mesh, BvhBuild::Morton)"),
    };
    let m = sc.mesh.clone();
    let peer = Box::new(move || {
        black_box(peer_mesh(black_box(&m)).ok());
    });
    Case {
        name: format!("collide/build {tag} {}", sc.name),
        flops: None,
        measured: None,
        note: format!(
            "{} triangles, one build per evaluation: {call} vs TriMesh::new \
             (positions converted, Mesh::triangles decoded, on both sides)",
            sc.ours.triangle_count()
        ),
        evals: 1,
        ours,
        peer: Some(Peer { name: PARRY, batch: peer }),
    }
}
