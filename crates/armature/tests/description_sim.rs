//! Simulation descriptions: the example files build and run, descriptions
//! round-trip through JSON, invalid inputs name their field, and the built
//! simulations keep the invariants their fields promise.

use armature::desc::{SimDescription, SimKind, Simulation};
use armature::mesh::Mesh;
use glam::Vec3;
use std::path::PathBuf;

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/sim").join(name)
}

fn load(name: &str) -> SimDescription {
    let text = std::fs::read_to_string(example(name)).unwrap();
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn parse(json: &str) -> SimDescription {
    serde_json::from_str(json).unwrap_or_else(|e| panic!("{json}: {e}"))
}

#[test]
fn every_example_builds_steps_and_meshes() {
    // (file, kind, vertices of the mesh: cloth nu·nv, tubes particles · 6 sides)
    let cases = [
        ("drape.json", SimKind::Cloth, 32 * 32),
        ("flag.json", SimKind::Cloth, 30 * 20),
        ("rope.json", SimKind::Rope, 41 * armature::desc::sim::TUBE_SIDES),
        ("hair.json", SimKind::Hair, 64 * 9 * armature::desc::sim::TUBE_SIDES),
    ];
    for (name, kind, vertices) in cases {
        let mut sim = load(name).build().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(sim.kind(), kind, "{name}");
        let mut mesh = Mesh::new();
        sim.write_mesh(&mut mesh);
        let (indices, v0) = (mesh.indices.clone(), mesh.vertex_count());
        assert_eq!(v0, vertices, "{name}: vertices");
        for k in 1..=4 {
            let r = sim.step(1.0 / 30.0).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!((r.time - k as f64 / 30.0).abs() < 1e-6, "{name}: time {}", r.time);
            assert!(r.substeps >= 8, "{name}: {} substeps", r.substeps);
            assert!(r.energy.total().is_finite() && r.peak_stretch.is_finite(), "{name}: {r:?}");
            sim.write_mesh(&mut mesh);
            mesh.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(mesh.indices, indices, "{name}: the topology changed at frame {k}");
            assert!(mesh.positions.iter().all(|p| p.is_finite()), "{name}");
            let unit = mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4);
            assert!(unit, "{name}: a normal is not unit length at frame {k}");
        }
    }
}

#[test]
fn descriptions_round_trip_through_json() {
    for name in ["drape.json", "flag.json", "rope.json", "hair.json"] {
        let d = load(name);
        let json = serde_json::to_string(&d).unwrap();
        let back: SimDescription = serde_json::from_str(&json).unwrap();
        assert_eq!(back, d, "{name}: {json}");
        // Defaults stay implicit: nothing the file did not give is written.
        let value: serde_json::Value = serde_json::from_str(&json).unwrap();
        let original: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(example(name)).unwrap()).unwrap();
        let keys = |v: &serde_json::Value| {
            let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
            k.sort();
            k
        };
        assert_eq!(keys(&value), keys(&original), "{name}");
    }
}

/// Every invalid input, with the field path its error names.
#[test]
fn invalid_inputs_name_their_field() {
    let cloth = r#""kind": "cloth", "rectangle": {"origin": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 1, 0]}, "grid": [4, 4]"#;
    let rope = r#""kind": "rope", "endpoints": [[0, 0, 0], [1, 0, 0]], "links": 4"#;
    let cases: Vec<(String, &str, &str)> = vec![
        (format!("{{{cloth}, \"mass\": {{\"total\": -1}}}}"), "mass.total", "-1"),
        (format!("{{{cloth}, \"mass\": {{\"total\": 1, \"density\": 1}}}}"), "mass.density", "total"),
        (format!("{{{cloth}, \"pins\": [[1, 4]]}}"), "pins[0]", "[1, 4]"),
        (format!("{{{cloth}, \"pins\": [[0, 0], 16]}}"), "pins[1]", "16"),
        (format!("{{{cloth}, \"pins\": [\"top\"]}}"), "pins[0]", "\"top\""),
        (format!("{{{cloth}, \"fabric\": \"silk\"}}"), "fabric", "\"silk\""),
        (format!("{{{cloth}, \"fabric\": {{\"warp\": 0, \"weft\": -1, \"bias\": 0, \"bend\": 0}}}}"), "fabric.weft", "-1"),
        (format!("{{{cloth}, \"thickness\": -0.01}}"), "thickness", "-0.01"),
        (format!("{{{cloth}, \"gravity\": [0, 1e300, 0]}}"), "gravity", "1e300"),
        (format!("{{{cloth}, \"links\": 3}}"), "links", "cloth"),
        (format!("{{{cloth}, \"surface\": {{\"kind\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 1}}}}"), "rectangle", "surface"),
        (r#"{"kind": "cloth", "rectangle": {"origin": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 1, 0]}, "grid": [1, 4]}"#.to_owned(), "grid", "[1, 4]"),
        (r#"{"kind": "cloth", "rectangle": {"origin": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 1, 0]}, "grid": [4096, 4096]}"#.to_owned(), "grid", "max_particles"),
        (format!("{{{cloth}, \"solver\": {{\"substeps\": 0}}}}"), "solver.substeps", "0"),
        (format!("{{{cloth}, \"solver\": {{\"substeps\": 100000}}}}"), "solver.substeps", "100000"),
        (format!("{{{cloth}, \"colliders\": [{{\"kind\": \"sphere\", \"center\": [0, 0, 0], \"radius\": -2}}]}}"), "colliders[0].radius", "-2"),
        (format!("{{{cloth}, \"colliders\": [{{\"kind\": \"plane\", \"point\": [0, 0, 0], \"normal\": [0, 0, 0]}}]}}"), "colliders[0].normal", "0"),
        (format!("{{{cloth}, \"colliders\": [{{\"kind\": \"mesh\", \"surface\": {{\"kind\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 0}}}}]}}"), "colliders[0].surface.radius", "0"),
        (format!("{{{cloth}, \"friction\": -0.5, \"colliders\": [{{\"kind\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 1}}]}}"), "friction", "-0.5"),
        (format!("{{{cloth}, \"wind\": {{\"velocity\": [1, 0, 0], \"gust\": [1, -1, 0]}}}}"), "wind.gust", "-1"),
        (format!("{{{cloth}, \"wind\": {{\"velocity\": [1, 0, 0], \"gust\": [1, 1, 0], \"period\": 0}}}}"), "wind.period", "0"),
        (
            format!("{{{cloth}, \"drags\": [{{\"particle\": [3, 3], \"max_force\": 1, \"keys\": [{{\"time\": 1, \"point\": [0, 0, 0]}}, {{\"time\": 0.5, \"point\": [1, 0, 0]}}]}}]}}"),
            "drags[0].keys[1].time",
            "0.5 after 1",
        ),
        (format!("{{{cloth}, \"drags\": [{{\"particle\": [4, 0], \"max_force\": 1, \"keys\": [{{\"time\": 0, \"point\": [0, 0, 0]}}]}}]}}"), "drags[0].particle", "[4, 0]"),
        (format!("{{{cloth}, \"drags\": [{{\"particle\": 0, \"max_force\": -1, \"keys\": [{{\"time\": 0, \"point\": [0, 0, 0]}}]}}]}}"), "drags[0].max_force", "-1"),
        (format!("{{{cloth}, \"drags\": [{{\"particle\": 0, \"max_force\": 1, \"keys\": []}}]}}"), "drags[0].keys", "[]"),
        (r#"{"kind": "rope", "endpoints": [[0, 0, 0], [1, 0, 0]], "links": 0}"#.to_owned(), "links", "0"),
        (format!("{{{rope}, \"pins\": [5]}}"), "pins[0]", "5"),
        (format!("{{{rope}, \"mass\": {{\"density\": 1}}}}"), "mass.density", "rope"),
        (format!("{{{rope}, \"wind\": {{\"velocity\": [1, 0, 0]}}}}"), "wind", "rope"),
        (format!("{{{rope}, \"curve\": {{\"kind\": \"circle\", \"center\": [0, 0], \"radius\": 1}}}}"), "endpoints", "curve"),
        (r#"{"kind": "rope", "endpoints": [[0, 0, 0], [0, 0, 0]]}"#.to_owned(), "endpoints", "different"),
        (r#"{"kind": "rope", "curve": {"kind": "circle", "center": [0, 0], "radius": -1}}"#.to_owned(), "curve.radius", "-1"),
        (r#"{"kind": "hair", "surface": {"kind": "sphere", "center": [0, 0, 0], "radius": 1}, "roots": [[0.5, 2]]}"#.to_owned(), "roots[0]", "[0.5, 2]"),
        (r#"{"kind": "hair", "surface": {"kind": "sphere", "center": [0, 0, 0], "radius": 1}, "root_grid": [2, 2], "segments": 1}"#.to_owned(), "segments", "1"),
        (r#"{"kind": "hair", "surface": {"kind": "sphere", "center": [0, 0, 0], "radius": 1}, "root_grid": [2, 2], "length": 0}"#.to_owned(), "length", "0"),
        (r#"{"kind": "hair", "surface": {"kind": "sphere", "center": [0, 0, 0], "radius": 1}}"#.to_owned(), "roots", "hair"),
        (r#"{"kind": "skin", "grid": [4, 4]}"#.to_owned(), "surface", "skin"),
        (r#"{"kind": "skin", "surface": {"kind": "sphere", "center": [0, 0, 0], "radius": 1}, "motion": {"amplitude": [0, 0, 0], "period": -1}}"#.to_owned(), "motion.period", "-1"),
    ];
    for (json, field, value) in &cases {
        let err = parse(json).build().map(drop).expect_err(json);
        assert_eq!(err.field, *field, "{json}: {err}");
        let message = err.to_string();
        assert!(message.contains(value), "{json}: {message:?} does not name {value:?}");
    }
    // Shape errors while deserialising: the unknown field is named.
    let err =
        serde_json::from_str::<SimDescription>(&format!("{{{cloth}, \"gravty\": [0, 0, 0]}}"))
            .expect_err("unknown field");
    assert!(err.to_string().contains("gravty"), "{err}");
    let err = serde_json::from_str::<SimDescription>(r#"{"kind": "jelly"}"#).expect_err("kind");
    assert!(err.to_string().contains("jelly"), "{err}");
}

/// NaN has no JSON spelling; a description built in code reaches the same checks.
#[test]
fn non_finite_values_name_their_field() {
    let mut d = parse(
        r#"{"kind": "cloth", "rectangle": {"origin": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 1, 0]}, "grid": [4, 4]}"#,
    );
    d.gravity = Some([0.0, f64::NAN, 0.0]);
    let err = d.build().map(drop).unwrap_err();
    assert_eq!(err.field, "gravity", "{err}");
    assert!(err.to_string().contains("NaN"), "{err}");
    d.gravity = None;
    d.thickness = Some(f64::INFINITY);
    assert_eq!(d.build().map(drop).unwrap_err().field, "thickness");
}

/// The drape: after a second the cloth lies on the ball, every free
/// particle at least the thickness (less 1 mm of solver slack) outside it,
/// and the particle over the pole rests a thickness above the pole.
#[test]
fn drape_rests_on_the_sphere() {
    let mut sim: Simulation = load("drape.json").build().unwrap();
    let (center, radius, thickness) = (Vec3::new(0.0, 0.5, 0.0), 0.35, 0.01);
    let mut contacts = 0;
    for _ in 0..30 {
        contacts += sim.step(1.0 / 30.0).unwrap().contacts;
    }
    assert!(contacts > 0, "no contacts in a second of draping");
    let x = sim.solver().particles().positions();
    let worst = x.iter().map(|p| p.distance(center) - radius).fold(f32::MAX, f32::min);
    assert!(worst > thickness - 1e-3, "a particle is {worst} m from the ball");
    let top = x.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    let expected = center.y + radius + thickness;
    assert!((top - expected).abs() < 5e-3, "top of the drape at {top}, expected {expected}");
    assert!(x.iter().all(|p| p.y > -1e-3), "a particle passed the floor");
}

/// A drag pulls no harder than its cap while it holds, and not at all before
/// its first key or after its release.
#[test]
fn drags_hold_their_cap_and_window() {
    let d = parse(
        r#"{"kind": "rope", "endpoints": [[0, 1, 0], [1, 1, 0]], "links": 10, "pins": ["start"],
            "drags": [{"particle": 10, "max_force": 0.25, "stiffness": 100, "release": 0.5,
                       "keys": [{"time": 0.2, "point": [1, 2, 0]}, {"time": 0.4, "point": [2, 2, 0]}]}]}"#,
    );
    let mut sim = d.build().unwrap();
    for k in 1..=24 {
        let r = sim.step(1.0 / 30.0).unwrap();
        let mid = (k as f64 - 0.5) / 30.0;
        if (0.2..0.5).contains(&mid) {
            assert!(r.drag_force > 0.2, "frame {k}: {} N while holding", r.drag_force);
            assert!(
                r.drag_force <= 0.25 * (1.0 + 1e-6),
                "frame {k}: {} N above the cap",
                r.drag_force
            );
        } else {
            assert_eq!(r.drag_force, 0.0, "frame {k}: pulled outside the window");
        }
    }
}

/// Hair roots follow the swaying surface: the root of every strand ends each
/// step at `S(u, v) + amplitude·sin(2πt/T)`.
#[test]
fn hair_roots_follow_the_motion() {
    let d = load("hair.json");
    let mut sim = d.build().unwrap();
    let surface = d.surface.as_ref().unwrap().to_surface().unwrap();
    let roots = d.roots.clone().unwrap();
    let per = d.segments.unwrap() + 1;
    for _ in 0..10 {
        let r = sim.step(1.0 / 30.0).unwrap();
        let s = (std::f64::consts::TAU * r.time / 1.5).sin();
        for (k, &[u, v]) in roots.iter().enumerate() {
            let want =
                surface.as_dyn().point(u, v).as_vec3() + Vec3::new(0.06, 0.0, 0.0) * s as f32;
            let got = sim.solver().particles().positions()[k * per];
            assert!(got.distance(want) < 1e-5, "root {k} at {got}, surface at {want}");
        }
    }
}
