//! The tessellator's budgets and honesty: vertex and evaluation budgets,
//! convergence that is reported as it is, checked 32-bit index arithmetic,
//! surfaces beyond `f32`, and the LOD chain's and terrain's totals.

use armature::collide::PointQuery;
use armature::limits::{LimitError, Limits};
use armature::mesh::{
    tessellate, LodChain, LodOptions, Mesh, MeshBvh, TerrainChunks, TerrainOptions,
    TessellationOptions,
};
use armature::rng::SplitMix64;
use armature::surface::{
    sphere, uniform_bspline_grid, Clamping, HeightField, Lathe, LatheOptions, MountainOptions,
    Partials, Profile, Surface, SurfaceDomain, TileGrid,
};
use armature::MeshError;
use armature::ParameterError;
use glam::{DVec2, DVec3};
use std::cell::Cell;

/// `Limits::DEFAULT` with some fields changed (`Limits` is
/// `#[non_exhaustive]`: no struct expressions outside the crate).
fn limits(f: impl FnOnce(&mut Limits)) -> Limits {
    let mut l = Limits::DEFAULT;
    f(&mut l);
    l
}

fn limit(e: &MeshError) -> LimitError {
    match e {
        MeshError::Limit(l) => *l,
        other => panic!("expected a limit error, got {other:?}"),
    }
}

#[test]
fn uniform_grid_over_the_vertex_budget_is_refused_before_allocating() {
    let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
    let mut m = Mesh::new();
    // 65537² nodes would be 100 GB of grid: refused with the count, not allocated.
    let e = tessellate(&s, &TessellationOptions::uniform(65536, 65536), &mut m).unwrap_err();
    let l = limit(&e);
    assert_eq!((l.limit, l.value, l.max), ("max_vertices", 65537 * 65537, 1 << 24));
    assert!(
        e.to_string().contains("= 4295098369 exceeds the limit max_vertices = 16777216"),
        "{e}"
    );
    assert!(m.positions.capacity() < 1 << 20);
    // The options' own budget: 10 × 10 cells are 121 nodes, 9 × 9 are 100.
    let o = |n| TessellationOptions::uniform(n, n).with_max_vertices(100);
    assert_eq!(limit(&tessellate(&s, &o(10), &mut m).unwrap_err()).value, 121);
    assert!(tessellate(&s, &o(9), &mut m).is_ok());
    // An option cannot raise the limit in force; Limits::scope can.
    let low = limits(|l| l.max_vertices = 50);
    let big = TessellationOptions::uniform(10, 10).with_max_vertices(usize::MAX);
    let e = low.scope(|| tessellate(&s, &big, &mut Mesh::new())).unwrap_err();
    assert_eq!((limit(&e).value, limit(&e).max), (121, 50));
    let high = limits(|l| l.max_vertices = 200);
    assert!(high.scope(|| tessellate(&s, &big, &mut Mesh::new())).is_ok());
}

/// The deviation of a mesh of the unit sphere measured without the
/// tessellator: `1 − |p|` at every triangle's centroid and edge midpoints.
fn sphere_deviation(m: &Mesh) -> f64 {
    let mut worst: f64 = 0.0;
    for t in m.triangles() {
        let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
        for p in [(a + b + c) / 3.0, (a + b) * 0.5, (b + c) * 0.5, (a + c) * 0.5] {
            worst = worst.max(1.0 - p.length());
        }
    }
    worst
}

#[test]
fn adaptive_refinement_stops_at_its_budget_and_says_so() {
    let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
    let mut m = Mesh::new();
    let o = TessellationOptions::adaptive(1e-6).with_max_vertices(2000);
    let t = tessellate(&s, &o, &mut m).unwrap();
    assert!(!t.converged, "1e-6 on a unit sphere needs millions of vertices");
    assert_eq!(t.tolerance, Some(1e-6));
    assert!(t.us.len() * t.vs.len() <= 2000 && m.vertex_count() <= 2000);
    // The deviation reached is reported as it is: far above the tolerance,
    // and at least what an independent measure finds on the mesh.
    let measured = sphere_deviation(&m);
    assert!(t.max_deviation > 1e-4, "{}", t.max_deviation);
    assert!(measured <= t.max_deviation * 1.01 + 1e-7, "{measured} vs {}", t.max_deviation);
    assert!(measured > 0.5 * t.max_deviation, "{measured} vs {}", t.max_deviation);
    // Given room, the same tolerance class converges and says so.
    let t = tessellate(&s, &TessellationOptions::adaptive(1e-3), &mut m).unwrap();
    assert!(t.converged && t.max_deviation <= 1e-3);
    assert!(sphere_deviation(&m) <= 1e-3 + 1e-6);
}

/// A wavy profile `r(x) = 0.5 + 0.3 sin(3x)` on `[0, 2]` as an `n`-point polyline.
fn wavy_polyline(n: usize) -> Vec<DVec2> {
    (0..n)
        .map(|i| {
            let x = 2.0 * i as f64 / (n - 1) as f64;
            DVec2::new(x, 0.5 + 0.3 * (3.0 * x).sin())
        })
        .collect()
}

/// A lathe of a long polyline profile used to stop refining at the line cap
/// and came out as a flat strip (3 u lines) with deviation ~0.8 against a
/// tolerance of 3e-3, reported as success. Now it meshes to its tolerance,
/// measured independently in both directions: surface points at random
/// (u, v) to the mesh (through the BVH), and mesh points (centroids) to the
/// surface (radial distance about the axis, which is at least the true
/// distance).
#[test]
fn lathe_of_a_long_polyline_profile_meshes_within_tolerance() {
    for n in [5000, 3000] {
        let profile = wavy_polyline(n);
        let lathe = Lathe::new(Profile::polyline(profile.clone()), LatheOptions::DEFAULT).unwrap();
        let tol = 3e-3;
        let mut m = Mesh::new();
        let t = tessellate(&lathe, &TessellationOptions::adaptive(tol), &mut m).unwrap();
        assert!(t.converged, "{n} points: not converged, deviation {}", t.max_deviation);
        assert!(t.max_deviation <= tol, "{n}: {}", t.max_deviation);
        assert!(t.vs.len() >= n, "{n}: every profile point is a v line, got {}", t.vs.len());
        assert!(t.us.len() > 16, "{n}: a round solid, not a strip: {} u lines", t.us.len());
        let b = m.bounds().unwrap();
        assert!((b.size().x - b.size().z).abs() < 0.01 && b.size().z > 1.5, "{:?}", b.size());
        // Surface → mesh.
        let bvh = MeshBvh::new(&m).unwrap();
        let d = lathe.domain();
        let mut rng = SplitMix64::new(7);
        let mut worst: f64 = 0.0;
        for _ in 0..2000 {
            let (u, v) = d.lerp(rng.next_f64(), rng.next_f64());
            let p = lathe.point(u, v);
            let hit = bvh.closest_point(p.as_vec3()).unwrap();
            worst = worst.max(f64::from(hit.distance));
        }
        assert!(worst <= tol + 1e-5, "{n}: surface to mesh {worst}");
        // Mesh → surface: the radius at the centroid's height against the profile.
        let radius = |x: f64| {
            let k = profile.partition_point(|q| q.x <= x).clamp(1, n - 1);
            let (a, b) = (profile[k - 1], profile[k]);
            a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)
        };
        let mut worst: f64 = 0.0;
        for tri in m.triangles() {
            let c = tri.iter().map(|&i| m.positions[i as usize].as_dvec3()).sum::<DVec3>() / 3.0;
            worst = worst.max((c.x.hypot(c.z) - radius(c.y)).abs());
        }
        assert!(worst <= tol + 1e-5, "{n}: mesh to surface {worst}");
    }
}

#[test]
fn index_arithmetic_is_checked_past_32_bits() {
    // A program that raised the vertex limit past u32 gets a typed error,
    // before the 4.3 · 10⁹ nodes are allocated.
    let raised = limits(|l| {
        l.max_vertices = 1 << 33;
        l.max_evaluations = u64::MAX;
    });
    let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
    let e = raised
        .scope(|| tessellate(&s, &TessellationOptions::uniform(65536, 65536), &mut Mesh::new()))
        .unwrap_err();
    assert_eq!(e, MeshError::IndexOverflow { what: "vertices", count: 65537 * 65537 });
    assert!(e.to_string().contains("4295098369 vertices do not fit 32-bit indices"), "{e}");
}

#[test]
fn surface_beyond_f32_is_an_input_error_before_refinement() {
    let s = sphere(DVec3::ZERO, DVec3::Y, 1e39).unwrap();
    for o in [TessellationOptions::uniform(8, 8), TessellationOptions::adaptive(1e-3)] {
        let e = tessellate(&s, &o, &mut Mesh::new()).unwrap_err();
        let MeshError::OutsideF32 { point, .. } = e else { panic!("{e:?}") };
        assert!(point.iter().any(|c| c.abs() > f64::from(f32::MAX)), "{point:?}");
        assert!(e.to_string().contains("exceed the f32 range"), "{e}");
    }
    // The LOD chain checks before its first level.
    let e = LodChain::build(&s, &LodOptions::new(3, 1e36, 0.25)).unwrap_err();
    assert!(matches!(e, MeshError::OutsideF32 { .. }), "{e:?}");
}

#[test]
fn tolerance_below_f32_resolution_is_refused() {
    let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
    let e = tessellate(&s, &TessellationOptions::adaptive(1e-300), &mut Mesh::new()).unwrap_err();
    let MeshError::ToleranceBelowPrecision { tolerance, resolution, magnitude } = e else {
        panic!("{e:?}")
    };
    assert_eq!((tolerance, magnitude), (1e-300, 1.0));
    assert_eq!(resolution, f64::from(f32::EPSILON) / 2.0);
    // Twelve levels down to 1e-300: the finest level is refused first, by its own tolerance.
    let o = LodOptions::new(12, 1e-300 * 4f64.powi(11), 0.25);
    let e = LodChain::build(&s, &o).unwrap_err();
    assert!(
        matches!(e, MeshError::ToleranceBelowPrecision { tolerance, .. } if (tolerance - 1e-300).abs() < 1e-310),
        "{e:?}"
    );
    // Just above the resolution is accepted (and bounded by the budget).
    let small = TessellationOptions::adaptive(1e-7).with_max_vertices(5000);
    assert!(!tessellate(&s, &small, &mut Mesh::new()).unwrap().converged);
}

#[test]
fn lod_chain_total_is_bounded_by_max_scene_vertices() {
    let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
    let o = LodOptions::new(4, 0.01, 0.25);
    let full = LodChain::build(&s, &o).unwrap();
    let counts: Vec<usize> = full.levels().iter().map(|l| l.vertex_count()).collect();
    let total: usize = counts.iter().sum();
    // A scene budget one vertex short of the first three levels stops at the third.
    let max = counts[0] + counts[1] + counts[2] - 1;
    let low = limits(|l| l.max_scene_vertices = max);
    let e = low.scope(|| LodChain::build(&s, &o)).unwrap_err();
    let l = limit(&e);
    assert_eq!((l.limit, l.value, l.max), ("max_scene_vertices", (max + 1) as u64, max as u64));
    let exact = limits(|l| l.max_scene_vertices = total);
    assert_eq!(exact.scope(|| LodChain::build(&s, &o)).unwrap(), full);
    // A caller's check sees each level as it is made, and stops the build.
    let mut seen = Vec::new();
    let e = LodChain::build_checked(&s, &o, &mut |l| {
        seen.push(l.vertex_count());
        if seen.len() == 2 {
            Err(MeshError::Parameter(ParameterError::Scalar {
                name: "test",
                expected: "stop",
                value: 2.0,
            }))
        } else {
            Ok(())
        }
    })
    .unwrap_err();
    assert_eq!(seen, counts[..2]);
    assert!(matches!(e, MeshError::Parameter(ParameterError::Scalar { name: "test", .. })));
}

/// A surface that counts its evaluations: every point, partials and normal,
/// one per node of a sampled grid.
struct Counting<'a, S> {
    inner: &'a S,
    evaluations: Cell<u64>,
}

impl<S: Surface> Counting<'_, S> {
    fn add(&self, n: usize) {
        self.evaluations.set(self.evaluations.get() + n as u64);
    }
}

impl<S: Surface> Surface for Counting<'_, S> {
    fn domain(&self) -> SurfaceDomain {
        self.inner.domain()
    }
    fn partials(&self, u: f64, v: f64) -> Partials {
        self.add(1);
        self.inner.partials(u, v)
    }
    fn point(&self, u: f64, v: f64) -> DVec3 {
        self.add(1);
        self.inner.point(u, v)
    }
    fn sample_grid(
        &self,
        us: &[f64],
        vs: &[f64],
        points: &mut Vec<DVec3>,
        normals: &mut Vec<DVec3>,
    ) {
        self.add(us.len() * vs.len());
        self.inner.sample_grid(us, vs, points, normals);
    }
    fn sample_points_grid(&self, us: &[f64], vs: &[f64], points: &mut Vec<DVec3>) {
        self.add(us.len() * vs.len());
        self.inner.sample_points_grid(us, vs, points);
    }
    fn parameter_breaks_into(&self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
        self.inner.parameter_breaks_into(u, v)
    }
    fn normal(&self, u: f64, v: f64) -> DVec3 {
        self.add(1);
        self.inner.normal(u, v)
    }
    fn closure(&self) -> armature::surface::Closure {
        self.inner.closure()
    }
}

/// A degree-64 B-spline grid (the largest degree the limits allow) costs
/// about a microsecond per grid evaluation; its refinement is bounded by the
/// evaluation budget, counting grid points, every round's deviation samples
/// and crease normals, not only the output vertices.
#[test]
fn evaluation_budget_bounds_a_degree_64_grid() {
    let net: Vec<Vec<DVec3>> = (0..65)
        .map(|i| {
            (0..65)
                .map(|j| {
                    let (x, z) = (f64::from(i) / 64.0, f64::from(j) / 64.0);
                    DVec3::new(x, 0.2 * (40.0 * x).sin() * (30.0 * z).cos(), z)
                })
                .collect()
        })
        .collect();
    let grid = uniform_bspline_grid(&net, 64, 64, Clamping::Clamped).unwrap();
    // 1e-9 on coordinates up to 1: below what f32 holds, refused at once.
    let e = tessellate(&grid, &TessellationOptions::adaptive(1e-9), &mut Mesh::new()).unwrap_err();
    assert!(matches!(e, MeshError::ToleranceBelowPrecision { .. }), "{e:?}");
    // 1e-7 is representable; the evaluation budget stops it, counted honestly.
    let counting = Counting { inner: &grid, evaluations: Cell::new(0) };
    let budget = 400_000;
    let o = TessellationOptions::adaptive(1e-7).with_max_evaluations(budget);
    let t = tessellate(&counting, &o, &mut Mesh::new()).unwrap();
    assert!(!t.converged);
    assert_eq!(t.evaluations, counting.evaluations.get());
    assert!(t.evaluations <= budget, "{} > {budget}", t.evaluations);
    assert!(t.evaluations > budget / 8, "the budget was used: {}", t.evaluations);
    // The same through the Limits in force.
    let low = limits(|l| l.max_evaluations = budget);
    let t2 =
        low.scope(|| tessellate(&grid, &TessellationOptions::adaptive(1e-7), &mut Mesh::new()));
    assert_eq!(t2.unwrap().evaluations, t.evaluations);
    // A starting grid over the budget is refused with the limit's name.
    let tiny = TessellationOptions::adaptive(0.1).with_max_evaluations(10);
    let e = tessellate(&grid, &tiny, &mut Mesh::new()).unwrap_err();
    assert_eq!(limit(&e).limit, "max_evaluations");
}

#[test]
fn terrain_finest_level_and_loaded_total_are_bounded() {
    let field = HeightField::mountains(&MountainOptions::new(7, 5, 100.0)).unwrap();
    let grid = TileGrid::new([0.0, 0.0], [500.0, 500.0]).unwrap();
    // 4096 · 2⁴ = 65536 segments per side at the finest level: 4.3 · 10⁹ vertices.
    let o = TerrainOptions::new(grid, 1000.0).with_levels(4096, 5);
    let e = TerrainChunks::new(field.clone(), o).unwrap_err();
    let l = limit(&e);
    assert_eq!((l.limit, l.value), ("max_vertices", 65537 * 65537 + 4 * 65537));
    // The loaded chunks together stay within max_scene_vertices.
    let o = TerrainOptions::new(grid, 1000.0).with_levels(4, 2);
    let mut t = TerrainChunks::new(field.clone(), o).unwrap();
    t.update(DVec3::new(250.0, 50.0, 250.0)).unwrap();
    let loaded: usize = t.chunks().map(|c| c.mesh.vertex_count()).sum();
    assert!(t.len() > 4 && loaded > 100);
    let low = limits(|l| l.max_scene_vertices = loaded - 1);
    let mut t = TerrainChunks::new(field, o).unwrap();
    let e = low.scope(|| t.update(DVec3::new(250.0, 50.0, 250.0))).unwrap_err();
    assert_eq!(limit(&e).limit, "max_scene_vertices");
}
