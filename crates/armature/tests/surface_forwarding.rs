//! Wrappers forward every [`Surface`] method: `AnySurface` of every kind,
//! `TrackSurface` (ribbon and sweep) and the blanket `&S`, `Box<S>` and
//! `Arc<S>` impls answer exactly what the inner surface answers — its own
//! `point`, `normal`, `second_partials`, `closure`, `parameter_breaks_into` and
//! grid samplers, not the trait's defaults.
#![cfg(feature = "serde")]

use armature::desc::SurfaceDescription;
use armature::surface::{AnySurface, Surface, TrackSurface};
use glam::DVec3;
use std::sync::Arc;

const DESCRIPTIONS: &[(&str, &str)] = &[
    ("sphere", r#"{"kind": "sphere", "center": [1, 2, 3], "radius": 2}"#),
    ("lathe", r#"{"kind": "lathe", "profile": {"polyline": [[0, 1], [1, 1.5], [2, 0.5]]}}"#),
    (
        "track ribbon",
        r#"{"kind": "track", "points": [[0,0,0],[40,0,0],[60,5,-20],[40,10,-40],[0,5,-40]],
            "width": 6, "closed": true, "bank_degrees": [0, 0, -30, 0, 0]}"#,
    ),
    (
        "track sweep",
        r#"{"kind": "track", "points": [[0,0,0],[10,0,0],[20,2,5],[30,0,0]], "width": 4,
            "profile": [[-2, 0], [0, 1], [2, 0]]}"#,
    ),
    (
        "heightmap",
        r#"{"kind": "heightmap",
            "field": {"waves": [{"amplitude": 2, "kx": 0.5, "kz": 0, "phase": 0.1, "kind": "cos"}], "offset": 1},
            "x_range": [0, 10], "z_range": [-5, 5]}"#,
    ),
];

fn build(json: &str) -> AnySurface {
    let d: SurfaceDescription = serde_json::from_str(json).unwrap();
    d.to_surface().unwrap()
}

/// Parameters across the domain, its corners and edges, and one outside.
fn params(s: &dyn Surface) -> Vec<(f64, f64)> {
    let d = s.domain();
    let mut out = Vec::new();
    for i in 0..=6 {
        for j in 0..=6 {
            out.push(d.lerp(f64::from(i) / 6.0, f64::from(j) / 6.0));
        }
    }
    out.push((d.u.1 + 1.0, f64::NAN));
    out
}

/// Every trait method of `outer` against `inner`'s, bit for bit.
fn assert_forwards(what: &str, outer: &dyn Surface, inner: &dyn Surface) {
    assert_eq!(outer.domain(), inner.domain(), "{what}: domain");
    assert_eq!(outer.closure(), inner.closure(), "{what}: closure");
    let breaks = |s: &dyn Surface| {
        // Stale contents must be cleared, not appended to.
        let (mut u, mut v) = (vec![f64::NAN], vec![f64::NAN]);
        s.parameter_breaks_into(&mut u, &mut v);
        (u, v)
    };
    assert_eq!(breaks(outer), breaks(inner), "{what}: parameter_breaks_into");
    for (u, v) in params(inner) {
        let at = format!("{what} at ({u}, {v})");
        assert_eq!(outer.partials(u, v), inner.partials(u, v), "{at}: partials");
        assert_eq!(outer.point(u, v), inner.point(u, v), "{at}: point");
        assert_eq!(outer.normal(u, v), inner.normal(u, v), "{at}: normal");
        assert_eq!(outer.second_partials(u, v), inner.second_partials(u, v), "{at}: second");
    }
    let d = inner.domain();
    let us = [d.u.0, 0.3 * d.u.0 + 0.7 * d.u.1, d.u.1];
    let vs = [d.v.0, 0.5 * (d.v.0 + d.v.1), d.v.1];
    let (mut p0, mut n0, mut p1, mut n1) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    outer.sample_grid(&us, &vs, &mut p0, &mut n0);
    inner.sample_grid(&us, &vs, &mut p1, &mut n1);
    assert_eq!((p0, n0), (p1, n1), "{what}: sample_grid");
    let (mut q0, mut q1) = (Vec::<DVec3>::new(), Vec::new());
    outer.sample_points_grid(&us, &vs, &mut q0);
    inner.sample_points_grid(&us, &vs, &mut q1);
    assert_eq!(q0, q1, "{what}: sample_points_grid");
}

#[test]
fn any_surface_of_every_kind_forwards_every_method() {
    for (what, json) in DESCRIPTIONS {
        let s = build(json);
        let inner: &dyn Surface = match &s {
            AnySurface::Nurbs(n) => n,
            AnySurface::Lathe(l) => l,
            AnySurface::Track(t) => t,
            AnySurface::HeightField(h) => h,
            _ => unreachable!("{what}: a new kind needs a case here"),
        };
        assert_forwards(what, &s, inner);
        if let AnySurface::HeightField(h) = &s {
            assert_forwards("heightmap tile", h, &h.tile());
        }
    }
}

/// `TrackSurface` used to forward only `domain`, `partials`, `closure` and
/// `parameter_breaks_into`, so `point` and `normal` fell back to the trait's
/// defaults and `second_partials` to `None`.
#[test]
fn track_surface_forwards_point_normal_and_second_partials_to_its_track() {
    for (what, json) in DESCRIPTIONS.iter().filter(|(w, _)| w.starts_with("track")) {
        let AnySurface::Track(t) = build(json) else { panic!("{what}: a track") };
        let inner: &dyn Surface = match &t {
            TrackSurface::Ribbon(r) => r,
            TrackSurface::Swept(s) => s,
        };
        assert_forwards(what, &t, inner);
    }
}

#[test]
fn references_boxes_and_arcs_are_the_surface() {
    for (what, json) in DESCRIPTIONS {
        let s = build(json);
        assert_forwards(&format!("&{what}"), &&s, &s);
        let boxed: Box<dyn Surface> = Box::new(s.clone());
        assert_forwards(&format!("Box<{what}>"), &boxed, &s);
        let shared: Arc<dyn Surface + Send + Sync> = Arc::new(s.clone());
        assert_forwards(&format!("Arc<{what}>"), &shared, &s);
    }
}
