//! Surface constructors under the resource policy (`armature::limits`):
//! every constructor refuses, with a typed [`SurfaceError::Limit`] naming
//! the limit and the value, what would exceed the limits in force — before
//! allocating it — and builds the same surface as before within them; the
//! loft's banded solve and the linear knot merging give correct surfaces at
//! sizes the dense solve and the quadratic merge could not reach.

use armature::curve::{BezierCurve, CatmullRom, Ends, KnotVector, NurbsCurve3, Parameterization};
use armature::limits::{LimitError, Limits};
use armature::surface::{
    bezier_patch_grid, catmull_rom_grid, extrude, loft, loft_params, make_compatible, revolve,
    ruled, uniform_bspline_grid, Clamping, NurbsSurface,
};
use armature::SurfaceError;
use glam::{DVec3, DVec4};

/// The default limits with one change (`Limits` is `#[non_exhaustive]`:
/// other crates set its public fields on a copy).
fn limits(change: impl FnOnce(&mut Limits)) -> Limits {
    let mut l = Limits::DEFAULT;
    change(&mut l);
    l
}

fn limit(e: &SurfaceError) -> LimitError {
    match e {
        SurfaceError::Limit(l) => *l,
        other => panic!("expected SurfaceError::Limit, got {other:?}"),
    }
}

fn net(rows: usize, cols: usize) -> Vec<Vec<DVec3>> {
    (0..rows)
        .map(|i| {
            (0..cols)
                .map(|j| DVec3::new(i as f64, ((i * 7 + j * 3) % 5) as f64, j as f64))
                .collect()
        })
        .collect()
}

/// A wavy 3-D polyline of `n` points at height `y`, for profiles and sections.
fn wavy(n: usize, y: f64, phase: f64) -> Vec<DVec3> {
    (0..n)
        .map(|i| {
            let t = i as f64;
            DVec3::new(
                t + 0.3 * (t + phase).sin(),
                y + 0.2 * (0.1 * t).sin(),
                0.5 * (0.05 * t).cos(),
            )
        })
        .collect()
}

#[test]
fn bspline_grid_of_degree_40000_is_refused_naming_the_degree() {
    // 40 001 × 2 control points: enough for degree 40 000 in u, which
    // asked for gigabytes of basis-function triangles at the first
    // evaluation.
    let e = uniform_bspline_grid(&net(40_001, 2), 40_000, 1, Clamping::Unclamped).unwrap_err();
    let l = limit(&e);
    assert_eq!((l.limit, l.what, l.value, l.max), ("max_degree", "degree_u", 40_000, 64));
    assert!(e.to_string().contains("degree_u = 40000 exceeds the limit max_degree = 64"), "{e}");
    let e = uniform_bspline_grid(&net(4, 70), 3, 65, Clamping::Clamped).unwrap_err();
    assert_eq!(limit(&e).what, "degree_v");
    // Raised, the same grid is a valid surface.
    let raised = limits(|l| l.max_degree = 70);
    let s = raised.scope(|| uniform_bspline_grid(&net(4, 70), 3, 65, Clamping::Clamped)).unwrap();
    assert_eq!((s.degree_u(), s.degree_v()), (3, 65));
}

#[test]
fn grids_count_rows_times_columns_before_building() {
    let tight = limits(|l| l.max_surface_points = 100);
    // 10 × 11 = 110 points.
    for e in [
        tight.scope(|| uniform_bspline_grid(&net(10, 11), 3, 3, Clamping::Unclamped)).unwrap_err(),
        tight
            .scope(|| {
                NurbsSurface::new(
                    1,
                    1,
                    KnotVector::clamped_uniform(1, 10).unwrap().knots().to_vec(),
                    KnotVector::clamped_uniform(1, 11).unwrap().knots().to_vec(),
                    net(10, 11),
                    None,
                )
            })
            .unwrap_err(),
    ] {
        let l = limit(&e);
        assert_eq!((l.limit, l.value, l.max), ("max_surface_points", 110, 100));
    }
    assert!(tight.scope(|| uniform_bspline_grid(&net(10, 10), 3, 3, Clamping::Unclamped)).is_ok());
    // A Bezier patch grid of 13 × 10 = 130.
    let e = tight.scope(|| bezier_patch_grid(&net(13, 10))).unwrap_err();
    assert_eq!(limit(&e).value, 130);
    // A Catmull-Rom grid builds 2n (open) or 2n + 2 (closed) control points
    // per direction: 5 × 6 points give 10 × 12 = 120 open, 12 × 12 = 144
    // closed in u; the input itself (30) is well within.
    let e = tight.scope(|| catmull_rom_grid(&net(5, 6), Ends::Open, Ends::Open)).unwrap_err();
    assert_eq!(limit(&e).value, 120);
    let e = tight.scope(|| catmull_rom_grid(&net(5, 6), Ends::Closed, Ends::Open)).unwrap_err();
    assert_eq!(limit(&e).value, 144);
    let fits = limits(|l| l.max_surface_points = 120);
    let s = fits.scope(|| catmull_rom_grid(&net(5, 6), Ends::Open, Ends::Open)).unwrap();
    assert_eq!(s.grid_size(), (10, 12));
}

#[test]
fn from_homogeneous_and_knot_insertion_respect_the_net_limit() {
    let s = uniform_bspline_grid(&net(6, 5), 3, 2, Clamping::Clamped).unwrap();
    let rows: Vec<Vec<DVec4>> =
        (0..6).map(|i| (0..5).map(|j| s.homogeneous(i, j)).collect()).collect();
    let tight = limits(|l| l.max_surface_points = 29);
    let e = tight
        .scope(|| {
            NurbsSurface::from_homogeneous(s.knots_u().clone(), s.knots_v().clone(), rows.clone())
        })
        .unwrap_err();
    assert_eq!(limit(&e).value, 30);
    let same =
        NurbsSurface::from_homogeneous(s.knots_u().clone(), s.knots_v().clone(), rows).unwrap();
    assert_eq!(same, s);
    // Inserting a knot twice in u grows 6 × 5 to 8 × 5 = 40.
    let room = limits(|l| l.max_surface_points = 39);
    let e = room.scope(|| s.insert_knot_u(0.5, 2)).unwrap_err();
    assert_eq!(limit(&e).value, 40);
    assert_eq!(s.insert_knot_u(0.5, 2).unwrap().grid_size(), (8, 5));
}

#[test]
fn revolution_and_extrusion_count_the_net_they_build() {
    let profile = NurbsCurve3::clamped_uniform(2, wavy(20, 0.0, 0.0)).unwrap();
    // A full turn has 9 control points around: 9 × 20 = 180.
    let tight = limits(|l| l.max_surface_points = 179);
    let e = tight.scope(|| revolve(&profile, DVec3::ZERO, DVec3::Y, std::f64::consts::TAU));
    let l = limit(&e.unwrap_err());
    assert_eq!((l.limit, l.value, l.max), ("max_surface_points", 180, 179));
    // An extrusion has 2 × 20 = 40.
    let narrow = limits(|l| l.max_surface_points = 39);
    let e = narrow.scope(|| extrude(&profile, DVec3::Z)).unwrap_err();
    assert_eq!(limit(&e).value, 40);
    let s = tight.scope(|| extrude(&profile, DVec3::Z)).unwrap();
    assert!((s.point(0.3, 1.0) - (profile.point(0.3) + DVec3::Z)).length() < 1e-13);
    // A Bezier profile of degree 40 000 never gets this far: the curve
    // constructor refuses it.
    let pts: Vec<DVec3> =
        (0..=40_000).map(|i| DVec3::new(1.0 + (i % 3) as f64, i as f64, 0.0)).collect();
    assert!(BezierCurve::new(pts).is_err());
    // A profile of degree 64 is fine; raised limits of the surface are
    // checked against the profile's degree too.
    let high = NurbsCurve3::clamped_uniform(64, wavy(70, 0.0, 1.0)).unwrap();
    let low = limits(|l| l.max_degree = 63);
    let e = low.scope(|| revolve(&high, DVec3::ZERO, DVec3::Y, 1.0)).unwrap_err();
    assert_eq!((limit(&e).limit, limit(&e).value), ("max_degree", 64));
}

#[test]
fn loft_bounds_sections_degree_and_net() {
    let sections: Vec<NurbsCurve3> = (0..12)
        .map(|k| NurbsCurve3::clamped_uniform(3, wavy(6, k as f64, k as f64)).unwrap())
        .collect();
    let few = limits(|l| l.max_sections = 11);
    let e = few.scope(|| loft(&sections, 3)).unwrap_err();
    let l = limit(&e);
    assert_eq!((l.limit, l.what, l.value, l.max), ("max_sections", "sections", 12, 11));
    let e = few.scope(|| make_compatible(&sections)).unwrap_err();
    assert_eq!(limit(&e).limit, "max_sections");
    // The degree in v actually used, min(degree_v, sections − 1), is checked.
    let low = limits(|l| l.max_degree = 5);
    let e = low.scope(|| loft(&sections, 9)).unwrap_err();
    let l = limit(&e);
    assert_eq!((l.limit, l.what, l.value), ("max_degree", "degree_v", 9));
    assert!(low.scope(|| loft(&sections[..4], 9)).is_ok(), "uses degree 3 of 4 sections");
    // 12 compatible sections of 6 control points: 72.
    let small = limits(|l| l.max_surface_points = 71);
    let e = small.scope(|| loft(&sections, 3)).unwrap_err();
    assert_eq!((limit(&e).limit, limit(&e).value), ("max_surface_points", 72));
    assert_eq!(loft(&sections, 3).unwrap().grid_size(), (6, 12));
}

#[test]
fn degree_elevation_is_counted_before_it_allocates() {
    // A degree-1 polyline of 1000 points raised to degree 5 by a quintic
    // partner gains 4 control points per span: 1000 + 4 · 999 = 4996.
    let line = NurbsCurve3::new(
        1,
        KnotVector::clamped_uniform(1, 1000).unwrap().knots().to_vec(),
        wavy(1000, 0.0, 0.0),
        None,
    )
    .unwrap();
    let quintic = NurbsCurve3::clamped_uniform(5, wavy(6, 1.0, 0.0)).unwrap();
    let tight = limits(|l| l.max_curve_points = 4995);
    let e = tight.scope(|| ruled(&line, &quintic)).unwrap_err();
    let l = limit(&e);
    assert_eq!((l.limit, l.value, l.max), ("max_curve_points", 4996, 4995));
    assert!(l.what.contains("common degree"), "{l:?}");
    let s = limits(|l| l.max_curve_points = 4996).scope(|| ruled(&line, &quintic)).unwrap();
    assert_eq!(s.degree_u(), 5);
    for k in 0..=40 {
        let u = k as f64 / 40.0;
        assert!((s.point(u, 0.0) - line.point(u)).length() < 1e-10, "at {u}");
    }
}

/// 30 000 sections: the dense solve asked for 7.2 GB; the banded one
/// interpolates every section.
#[test]
fn loft_of_30000_sections_interpolates_every_section() {
    let n = 30_000;
    let sections: Vec<NurbsCurve3> = (0..n)
        .map(|k| {
            let y = k as f64 * 0.01;
            let r = 1.0 + 0.5 * (k as f64 * 0.003).sin();
            let pts =
                vec![DVec3::new(-r, y, 0.0), DVec3::new(0.0, y, 0.3 * r), DVec3::new(r, y, 0.0)];
            NurbsCurve3::clamped_uniform(2, pts).unwrap()
        })
        .collect();
    let s = loft(&sections, 3).unwrap();
    assert_eq!(s.grid_size(), (3, n));
    let vk = loft_params(&sections).unwrap();
    for k in [0, 1, 2, 777, 15_000, 29_998, 29_999] {
        for m in 0..=8 {
            let u = m as f64 / 8.0;
            let d = (s.point(u, vk[k]) - sections[k].point(u)).length();
            assert!(d < 1e-9, "section {k} at u = {u}: {d:e}");
        }
    }
}

/// Two Catmull-Rom sections of 20 000 points each (different centripetal
/// knots, so the union has about 40 000 distinct interior knots): the
/// merge is linear and the ruled surface and the loft pass through both.
#[test]
fn ruled_and_loft_between_long_catmull_rom_sections_are_exact() {
    let n = 20_000;
    let cr = |phase: f64, z: f64| {
        let pts = wavy(n, 0.0, phase).into_iter().map(|p| p + DVec3::Z * z).collect();
        CatmullRom::new(pts, Parameterization::Centripetal, Ends::Open).unwrap().to_nurbs()
    };
    let (c0, c1) = (cr(0.0, 0.0), cr(1.3, 2.0));
    let r = ruled(&c0, &c1).unwrap();
    let cs = make_compatible(&[c0.clone(), c1.clone()]).unwrap();
    assert_eq!(cs[0].knots(), cs[1].knots());
    // Double interior knots in both: the union has every distinct knot of
    // both vectors, each twice.
    let distinct = |c: &NurbsCurve3| {
        let k = c.knot_vector().reparameterized(0.0, 1.0).unwrap();
        k.distinct().count() - 2
    };
    let union = cs[0].knot_vector().distinct().count() - 2;
    assert!(union > distinct(&c0) && union <= distinct(&c0) + distinct(&c1), "{union}");
    assert_eq!(r.grid_size(), (cs[0].num_control_points(), 2));
    let lofted = loft(&[c0.clone(), c1.clone()], 3).unwrap();
    let (a0, b0) = c0.domain();
    let (a1, b1) = c1.domain();
    for m in 0..=50 {
        let u = m as f64 / 50.0;
        let p0 = c0.point(a0 + (b0 - a0) * u);
        let p1 = c1.point(a1 + (b1 - a1) * u);
        assert!((r.point(u, 0.0) - p0).length() < 1e-9, "ruled at {u}");
        assert!((r.point(u, 1.0) - p1).length() < 1e-9, "ruled at {u}");
        assert!((lofted.point(u, 0.0) - p0).length() < 1e-9, "loft at {u}");
        assert!((lofted.point(u, 1.0) - p1).length() < 1e-9, "loft at {u}");
    }
}
