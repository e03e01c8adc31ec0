//! Tests of the lathe: closed forms, an independent quadrature, analytic
//! ray–sphere hits, brute-force queries and one test per invalid input.

use super::*;
use crate::collide::{Ray, RayCast, SphereContact};
use crate::curve::{arc, circle, NurbsCurve2};
use crate::error::CurveError;
use crate::error::ParameterError;
use crate::rng::SplitMix64;
use std::f64::consts::{FRAC_PI_2, PI};

fn rel(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

macro_rules! assert_rel {
    ($got:expr, $want:expr, $tol:expr, $what:expr) => {{
        let (g, w) = ($got, $want);
        assert!(rel(g, w) <= $tol, "{}: got {g:.17e}, want {w:.17e}, rel {:.3e}", $what, rel(g, w));
    }};
}

/// The shared seeded generator, with the random unit vectors these tests need.
struct Rng(SplitMix64);
impl Rng {
    fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed))
    }
    fn next(&mut self) -> f64 {
        self.0.next_f64()
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        self.0.f64_in(a, b)
    }
    fn unit(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.range(-1., 1.), self.range(-1., 1.), self.range(-1., 1.));
            if v.length() > 0.1 && v.length() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

fn sphere_fn(r: f64) -> Profile {
    Profile::function_with_derivative(
        move |x| (r * r - x * x).max(0.0).sqrt(),
        move |x| -x / (r * r - x * x).max(0.0).sqrt(),
        -r,
        r,
    )
}

/// The upper semicircle from (−r, 0) to (r, 0) as a rational quadratic NURBS.
fn sphere_curve(r: f64) -> Profile {
    Profile::Curve(arc(DVec2::ZERO, -DVec2::X, DVec2::Y, r, 0.0, PI).unwrap())
}

const VASE: [f64; 4] = [0.30, 0.50, -0.90, 0.45];

fn vase_f(x: f64) -> f64 {
    0.30 + 0.50 * x - 0.90 * x * x + 0.45 * x * x * x
}
fn vase_df(x: f64) -> f64 {
    0.50 - 1.80 * x + 1.35 * x * x
}

fn tilted() -> LatheOptions {
    LatheOptions::DEFAULT.with_axis(DVec3::new(1.0, -2.0, 0.5), DVec3::new(1.0, 2.0, 2.0))
}

/// The analytic first hit of a ray with a sphere (t ≥ 0).
fn ray_sphere(c: DVec3, r: f64, o: DVec3, d: DVec3) -> Option<f64> {
    let oc = o - c;
    let (a, b, cc) = (d.dot(d), oc.dot(d), oc.dot(oc) - r * r);
    let disc = b * b - a * cc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let q = -(b + b.signum() * sq);
    let (t1, t2) = (q / a, cc / q);
    let (lo, hi) = (t1.min(t2), t1.max(t2));
    if lo >= 0.0 {
        Some(lo)
    } else if hi >= 0.0 {
        Some(hi)
    } else {
        None
    }
}

// ---------------------------------------------------------------- physics

#[test]
fn solid_sphere_matches_closed_forms() {
    let r = 1.3;
    let rho = 2.5;
    for (name, profile) in [("closure", sphere_fn(r)), ("curve", sphere_curve(r))] {
        let l = Lathe::new(profile, tilted()).unwrap();
        let m = l.solid(rho, 1e-12).unwrap();
        let v = 4.0 / 3.0 * PI * r.powi(3);
        assert_rel!(m.volume, v, 1e-9, format!("{name} volume"));
        assert_rel!(m.mass, rho * v, 1e-9, format!("{name} mass"));
        assert_rel!(m.inertia_axis, 0.4 * m.mass * r * r, 1e-9, format!("{name} I axis"));
        assert_rel!(
            m.inertia_perpendicular_com,
            0.4 * m.mass * r * r,
            1e-9,
            format!("{name} I perp")
        );
        assert!(
            (m.center_of_mass - l.origin()).length() < 1e-9 * r,
            "{name} com {:?}",
            m.center_of_mass
        );
        assert!(m.tolerance_achieved < 1e-11, "{name} {}", m.tolerance_achieved);
    }
}

#[test]
fn solid_cylinder_matches_closed_forms() {
    let (r, h, rho) = (0.4, 2.0, 7.0);
    let poly = Profile::polynomial([r], 0.0, h);
    let line = Profile::polyline([DVec2::new(0.0, r), DVec2::new(h, r)]);
    let closed = Profile::polyline([
        DVec2::new(0.0, 0.0),
        DVec2::new(0.0, r),
        DVec2::new(h, r),
        DVec2::new(h, 0.0),
    ]);
    for (name, p) in [("polynomial", poly), ("polyline", line), ("closed polyline", closed)] {
        let l = Lathe::new(p, tilted()).unwrap();
        let m = l.solid(rho, 1e-12).unwrap();
        let mass = rho * PI * r * r * h;
        assert_rel!(m.mass, mass, 1e-12, name);
        assert_rel!(m.inertia_axis, 0.5 * mass * r * r, 1e-12, name);
        assert_rel!(m.inertia_perpendicular_com, mass * (r * r / 4.0 + h * h / 12.0), 1e-12, name);
        let com = l.origin() + l.axis() * (h / 2.0);
        assert!((m.center_of_mass - com).length() < 1e-12, "{name}");
        assert_rel!(m.area, 2.0 * PI * r * h + 2.0 * PI * r * r, 1e-12, name);
    }
}

#[test]
fn solid_cone_matches_closed_forms() {
    let (r, h, rho) = (0.7, 1.6, 3.0);
    let l = Lathe::new(Profile::polynomial([r, -r / h], 0.0, h), tilted()).unwrap();
    let m = l.solid(rho, 1e-12).unwrap();
    let mass = rho * PI * r * r * h / 3.0;
    assert_rel!(m.mass, mass, 1e-9, "mass");
    assert_rel!(m.inertia_axis, 0.3 * mass * r * r, 1e-9, "I axis");
    assert_rel!(
        m.inertia_perpendicular_com,
        3.0 / 20.0 * mass * r * r + 3.0 / 80.0 * mass * h * h,
        1e-9,
        "I perp"
    );
    assert!((m.center_of_mass - (l.origin() + l.axis() * h / 4.0)).length() < 1e-9);
}

#[test]
fn torus_matches_pappus() {
    let (big, a) = (2.0, 0.5);
    // The meridian circle about (x, r) = (0, R), counter-clockwise: reversed.
    let c = circle(DVec2::new(0.0, big), DVec2::X, DVec2::Y, a).unwrap();
    let l = Lathe::new(Profile::Curve(c), tilted()).unwrap();
    assert!(l.is_reversed(), "a counter-clockwise meridian must be reversed");
    assert!(l.closure().u && l.closure().v);
    let m = l.solid(1.0, 1e-12).unwrap();
    let v = 2.0 * PI * big * PI * a * a; // Pappus: centroid path × area
    assert_rel!(m.volume, v, 1e-9, "volume");
    assert_rel!(m.inertia_axis, v * (big * big + 0.75 * a * a), 1e-9, "I axis");
    assert_rel!(
        m.inertia_perpendicular_com,
        v * (big * big / 2.0 + 5.0 / 8.0 * a * a),
        1e-9,
        "I perp"
    );
    assert_rel!(m.area, 4.0 * PI * PI * big * a, 1e-9, "area (Pappus)");
    let s = l.shell(1.0, 1e-12).unwrap();
    assert_rel!(s.mass, 4.0 * PI * PI * big * a, 1e-9, "shell mass");
    assert_rel!(s.inertia_axis, s.mass * (big * big + 1.5 * a * a), 1e-9, "shell I axis");
    assert_rel!(
        s.inertia_perpendicular_com,
        s.mass * (big * big / 2.0 + 1.25 * a * a),
        1e-9,
        "shell I perp"
    );
    // Outward normals after the reversal: away from the tube's centre circle.
    for &(u, v) in &[(0.3, 0.1), (2.0, 0.45), (4.0, 0.8)] {
        let p = l.point(u, v);
        let c = l.to_cylindrical(p);
        let centre = l.from_cylindrical(DVec3::new(0.0, big, c.z));
        let n = l.normal(u, v);
        assert!(((p - centre).normalize() - n).length() < 1e-12, "{n:?}");
    }
}

#[test]
fn thin_spherical_shell_matches_closed_forms() {
    let (r, sigma) = (0.9, 1.7);
    for (name, p) in [("closure", sphere_fn(r)), ("curve", sphere_curve(r))] {
        let l = Lathe::new(p, tilted()).unwrap();
        let m = l.shell(sigma, 1e-12).unwrap();
        let mass = sigma * 4.0 * PI * r * r;
        assert_rel!(m.mass, mass, 1e-9, format!("{name} mass"));
        assert_rel!(m.inertia_axis, 2.0 / 3.0 * mass * r * r, 1e-9, format!("{name} I axis"));
        assert_rel!(
            m.inertia_perpendicular_com,
            2.0 / 3.0 * mass * r * r,
            1e-9,
            format!("{name} I perp")
        );
        assert!((m.center_of_mass - l.origin()).length() < 1e-9 * r);
    }
}

#[test]
fn closed_cylinder_shell_counts_enabled_caps() {
    let (r, h, s) = (0.5, 3.0, 2.0);
    let o = LatheOptions::DEFAULT.with_caps(Caps::BOTH);
    let l = Lathe::new(Profile::polynomial([r], 0.0, h), o).unwrap();
    let m = l.shell(s, 1e-12).unwrap();
    let (ml, mc) = (s * 2.0 * PI * r * h, s * PI * r * r);
    assert_rel!(m.mass, ml + 2.0 * mc, 1e-12, "mass");
    assert_rel!(m.inertia_axis, ml * r * r + 2.0 * mc * r * r / 2.0, 1e-12, "I axis");
    let ip = ml * (r * r / 2.0 + h * h / 12.0) + 2.0 * mc * (r * r / 4.0 + h * h / 4.0);
    assert_rel!(m.inertia_perpendicular_com, ip, 1e-12, "I perp");
    // Only the start cap: the centre of mass moves down.
    let o = LatheOptions::DEFAULT.with_caps(Caps { start: true, end: false });
    let m1 = Lathe::new(Profile::polynomial([r], 0.0, h), o).unwrap().shell(s, 1e-12).unwrap();
    assert_rel!(m1.mass, ml + mc, 1e-12, "one cap");
    assert_rel!(m1.center_of_mass.y, ml * h / 2.0 / (ml + mc), 1e-12, "one cap com");
}

/// Composite Simpson with `n` (even) panels, compensated summation: the
/// independent reference (not the crate's integrator).
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let (mut sum, mut comp) = (0.0f64, 0.0f64);
    for i in 0..=n {
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let y = w * f(a + h * i as f64) - comp;
        let t = sum + y;
        comp = (t - sum) - y;
        sum = t;
    }
    sum * h / 3.0
}

#[test]
fn cubic_vase_matches_simpson_reference() {
    let (a, b, n) = (0.0, 1.5, 1_000_000);
    let v = PI * simpson(|x| vase_f(x).powi(2), a, b, n);
    let xc = PI * simpson(|x| vase_f(x).powi(2) * x, a, b, n) / v;
    let iax = 0.5 * PI * simpson(|x| vase_f(x).powi(4), a, b, n);
    let ip =
        PI * simpson(|x| vase_f(x).powi(2) * (vase_f(x).powi(2) / 4.0 + (x - xc).powi(2)), a, b, n);
    let ell = |x: f64| (1.0 + vase_df(x).powi(2)).sqrt();
    let area = 2.0 * PI * simpson(|x| vase_f(x) * ell(x), a, b, n);
    let sxc = 2.0 * PI * simpson(|x| vase_f(x) * ell(x) * x, a, b, n) / area;
    let siax = 2.0 * PI * simpson(|x| vase_f(x).powi(3) * ell(x), a, b, n);
    let sip = 2.0
        * PI
        * simpson(|x| vase_f(x) * ell(x) * (vase_f(x).powi(2) / 2.0 + (x - sxc).powi(2)), a, b, n);
    let rho = 2400.0;
    for (name, p) in [
        ("polynomial", Profile::polynomial(VASE, a, b)),
        ("closure+df", Profile::function_with_derivative(vase_f, vase_df, a, b)),
        ("closure", Profile::function(vase_f, a, b)),
    ] {
        let l = Lathe::new(p, LatheOptions::DEFAULT).unwrap();
        let m = l.solid(rho, 1e-12).unwrap();
        assert_rel!(m.mass, rho * v, 1e-9, format!("{name} mass"));
        assert_rel!(m.center_of_mass.y, xc, 1e-9, format!("{name} com"));
        assert_rel!(m.inertia_axis, rho * iax, 1e-9, format!("{name} I axis"));
        assert_rel!(m.inertia_perpendicular_com, rho * ip, 1e-9, format!("{name} I perp"));
        let s = l.shell(1.0, 1e-12).unwrap();
        assert_rel!(s.mass, area, 1e-9, format!("{name} shell area"));
        assert_rel!(s.center_of_mass.y, sxc, 1e-9, format!("{name} shell com"));
        assert_rel!(s.inertia_axis, siax, 1e-9, format!("{name} shell I axis"));
        assert_rel!(s.inertia_perpendicular_com, sip, 1e-9, format!("{name} shell I perp"));
        eprintln!(
            "vase {name}: rel errors mass {:.1e}, I axis {:.1e}, I perp {:.1e}, shell I perp {:.1e}; estimate {:.1e}",
            rel(m.mass, rho * v),
            rel(m.inertia_axis, rho * iax),
            rel(m.inertia_perpendicular_com, rho * ip),
            rel(s.inertia_perpendicular_com, sip),
            m.tolerance_achieved
        );
    }
}

#[test]
fn looser_tolerance_is_honoured_and_reported() {
    let l = Lathe::new(
        Profile::function(|x: f64| 1.0 + 0.5 * (3.0 * x).sin(), 0.0, 4.0),
        LatheOptions::DEFAULT,
    )
    .unwrap();
    let fine = l.solid(1.0, 1e-13).unwrap();
    let coarse = l.solid(1.0, 1e-4).unwrap();
    assert!(rel(coarse.inertia_axis, fine.inertia_axis) < 1e-4);
    assert!(coarse.tolerance_achieved <= 1e-4, "{}", coarse.tolerance_achieved);
}

#[test]
fn partial_sweep_mass_properties_are_a_typed_error() {
    let o = LatheOptions::DEFAULT.with_sweep_radians(0.0, PI);
    let l = Lathe::new(Profile::polynomial([1.0], 0.0, 1.0), o).unwrap();
    assert!(matches!(
        l.solid(1.0, 1e-9),
        Err(SurfaceError::Parameter(ParameterError::Scalar { name: "sweep angle", .. }))
    ));
    assert!(matches!(
        l.shell(1.0, 1e-9),
        Err(SurfaceError::Parameter(ParameterError::Scalar { name: "sweep angle", .. }))
    ));
}

#[test]
fn non_positive_density_or_tolerance_is_rejected() {
    let l = Lathe::new(Profile::polynomial([1.0], 0.0, 1.0), LatheOptions::DEFAULT).unwrap();
    for d in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            l.solid(d, 1e-9),
            Err(SurfaceError::Parameter(ParameterError::Scalar { name: "density", .. }))
        ));
    }
    assert!(matches!(
        l.shell(1.0, 0.0),
        Err(SurfaceError::Parameter(ParameterError::Scalar { name: "tolerance", .. }))
    ));
}

// ---------------------------------------------------------------- surface

#[test]
fn sphere_normals_are_radial_and_poles_give_the_axis() {
    let r = 1.1;
    for (name, p) in [("closure", sphere_fn(r)), ("curve", sphere_curve(r))] {
        let l = Lathe::new(p, tilted()).unwrap();
        let d = l.domain();
        for i in 0..=8 {
            for j in 1..8 {
                let (u, v) = d.lerp(i as f64 / 8.0, j as f64 / 8.0);
                let p = l.point(u, v);
                let radial = (p - l.origin()).normalize();
                assert!((l.normal(u, v) - radial).length() < 1e-12, "{name} at {u},{v}");
                assert!(((p - l.origin()).length() - r).abs() < 1e-14);
            }
        }
        for u in [0.0, 1.0, 4.0] {
            let south = l.normal(u, d.v.0);
            let north = l.normal(u, d.v.1);
            assert!((south + l.axis()).length() < 1e-12, "{name} south pole {south:?}");
            assert!((north - l.axis()).length() < 1e-12, "{name} north pole {north:?}");
            // The trait's generic limit agrees (to its step size).
            let g = crate::surface::degenerate_normal(&l, u, d.v.0);
            assert!((g + l.axis()).length() < 1e-3, "{name} generic limit {g:?}");
        }
    }
}

#[test]
fn vase_partials_and_normals_match_finite_differences() {
    let l = Lathe::new(Profile::polynomial(VASE, 0.0, 1.5), tilted()).unwrap();
    let h = 1e-6;
    for &(u, v) in &[(0.2, 0.3), (1.7, 0.9), (3.3, 1.2), (5.9, 0.05)] {
        let p = l.partials(u, v);
        let fu = (l.point(u + h, v) - l.point(u - h, v)) / (2.0 * h);
        let fv = (l.point(u, v + h) - l.point(u, v - h)) / (2.0 * h);
        assert!((p.du - fu).length() < 1e-8, "du {:?} vs {fu:?}", p.du);
        assert!((p.dv - fv).length() < 1e-8, "dv {:?} vs {fv:?}", p.dv);
        let n = fu.cross(fv).normalize();
        assert!((l.normal(u, v) - n).length() < 1e-8);
        // Outward: away from the axis, tilted against the slope.
        let c = l.to_cylindrical(p.point);
        let out = l.from_cylindrical(DVec3::new(c.x, c.y + 1.0, c.z)) - p.point;
        assert!(l.normal(u, v).dot(out) > 0.0);
        let s2 = l.second_partials(u, v).unwrap();
        let fuu = (l.partials(u + h, v).du - l.partials(u - h, v).du) / (2.0 * h);
        let fuv = (l.partials(u, v + h).du - l.partials(u, v - h).du) / (2.0 * h);
        let fvv = (l.partials(u, v + h).dv - l.partials(u, v - h).dv) / (2.0 * h);
        assert!((s2.duu - fuu).length() < 1e-8 && (s2.duv - fuv).length() < 1e-8);
        assert!((s2.dvv - fvv).length() < 1e-8);
    }
}

#[test]
fn frame_conventions() {
    let o = LatheOptions::DEFAULT
        .with_axis(DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, 2.0))
        .with_reference(DVec3::new(1.0, 0.0, 5.0));
    let l = Lathe::new(Profile::polynomial([1.0, 0.5], 0.0, 2.0), o).unwrap();
    assert_eq!(l.axis(), DVec3::Z);
    assert!((l.reference() - DVec3::X).length() < 1e-15);
    assert!((l.binormal() - DVec3::Y).length() < 1e-15);
    // θ = 0 on the reference, θ = π/2 on A × E1, x measured from the origin.
    assert!((l.point(0.0, 1.0) - DVec3::new(1.5, 0.0, 2.0)).length() < 1e-15);
    assert!((l.point(FRAC_PI_2, 1.0) - DVec3::new(0.0, 1.5, 2.0)).length() < 1e-15);
    // Default references: X for y and z axes, Y for an x axis.
    let y = Lathe::new(Profile::polynomial([1.0], 0.0, 1.0), LatheOptions::DEFAULT).unwrap();
    assert_eq!((y.reference(), y.binormal()), (DVec3::X, DVec3::NEG_Z));
    let x = Lathe::new(
        Profile::polynomial([1.0], 0.0, 1.0),
        LatheOptions::DEFAULT.with_axis(DVec3::ZERO, DVec3::X),
    )
    .unwrap();
    assert_eq!(x.reference(), DVec3::Y);
    let c = l.to_cylindrical(l.point(2.0, 0.5));
    assert!((c - DVec3::new(0.5, 1.25, 2.0)).length() < 1e-14);
}

#[test]
fn closure_and_partial_sweeps() {
    let p = || Profile::polynomial([1.0], 0.0, 1.0);
    assert_eq!(
        Lathe::new(p(), LatheOptions::DEFAULT).unwrap().closure(),
        Closure { u: true, v: false }
    );
    let half = Lathe::new(p(), LatheOptions::DEFAULT.with_sweep_radians(-1.0, 1.0)).unwrap();
    assert_eq!(half.closure(), Closure::default());
    assert_eq!(half.domain().u, (-1.0, 1.0));
    let full = Lathe::new(p(), LatheOptions::DEFAULT.with_sweep_radians(1.0, 1.0 + TAU)).unwrap();
    assert!(full.is_full_sweep());
}

#[test]
fn evaluation_never_returns_nan() {
    let l = Lathe::new(sphere_fn(1.0), LatheOptions::DEFAULT).unwrap();
    let nd = Lathe::new(
        Profile::function(|x: f64| (1.0 - x * x).max(0.0).sqrt(), -1.0, 1.0),
        LatheOptions::DEFAULT,
    )
    .unwrap();
    for s in [&l, &nd] {
        for &(u, v) in &[
            (f64::NAN, f64::NAN),
            (f64::INFINITY, -f64::INFINITY),
            (0.0, -1.0),
            (1.0, 1.0),
            (7.0, 3.0),
        ] {
            let p = s.partials(u, v);
            assert!(p.point.is_finite() && p.du.is_finite() && p.dv.is_finite(), "{p:?}");
            assert!(s.normal(u, v).is_finite());
            assert!((s.normal(u, v).length() - 1.0).abs() < 1e-12);
        }
    }
    // A closure that misbehaves between validation samples evaluates as radius 0.
    let sneaky = Lathe::new(
        Profile::function(|x: f64| if (x - 0.3).abs() < 1e-6 { f64::NAN } else { 1.0 }, 0.0, 1.0),
        LatheOptions::DEFAULT,
    )
    .unwrap();
    assert!(sneaky.point(0.0, 0.3).is_finite() && sneaky.normal(0.0, 0.3).is_finite());
}

#[test]
fn caps_are_surfaces_with_outward_normals() {
    let o = LatheOptions::DEFAULT.with_caps(Caps::BOTH);
    let l = Lathe::new(Profile::polynomial([0.5, 0.25], 1.0, 3.0), o).unwrap();
    let start = l.cap(LathePart::StartCap).unwrap();
    let end = l.cap(LathePart::EndCap).unwrap();
    assert_eq!((start.radius(), end.radius()), (0.75, 1.25));
    for (cap, n) in [(start, -DVec3::Y), (end, DVec3::Y)] {
        let p = cap.partials(1.0, 0.4);
        assert!((p.du.cross(p.dv).normalize() - n).length() < 1e-14);
        assert_eq!(cap.normal(0.0, 0.0), n);
    }
    assert!(
        (start.point(0.0, 1.0) - l.point(0.0, 1.0)).length() < 1e-15,
        "start rim on the profile"
    );
    assert!((end.point(2.0, 0.0) - l.point(2.0, 3.0)).length() < 1e-15, "end rim on the profile");
    assert!(l.cap(LathePart::Side).is_none());
    let none = Lathe::new(Profile::polynomial([0.5], 0.0, 1.0), LatheOptions::DEFAULT).unwrap();
    assert!(none.cap(LathePart::StartCap).is_none());
}

#[test]
fn reversed_polyline_keeps_outward_normals() {
    let down =
        Profile::polyline([DVec2::new(2.0, 1.0), DVec2::new(1.0, 1.5), DVec2::new(0.0, 1.0)]);
    let l = Lathe::new(down, LatheOptions::DEFAULT).unwrap();
    assert!(l.is_reversed());
    for v in [0.2, 0.7, 1.5] {
        let p = l.point(0.5, v);
        let radial = DVec3::new(p.x, 0.0, p.z).normalize();
        assert!(l.normal(0.5, v).dot(radial) > 0.5);
    }
}

#[cfg(feature = "serde")]
#[test]
fn description_round_trips_through_json() {
    let json = r#"{
        "profile": { "polynomial": { "coefficients": [0.30, 0.50, -0.90, 0.45], "a": 0.0, "b": 1.5 } },
        "axis": { "origin": [0, 0, 0], "direction": [0, 1, 0] },
        "caps": { "start": true }
    }"#;
    let desc: LatheDescription = serde_json::from_str(json).unwrap();
    let l = desc.build().unwrap();
    assert!(l.is_full_sweep() && l.caps().start && !l.caps().end);
    let back = LatheDescription::from_lathe(&l).unwrap();
    let again: LatheDescription =
        serde_json::from_str(&serde_json::to_string(&back).unwrap()).unwrap();
    assert_eq!(again, back);
    let l2 = again.build().unwrap();
    assert_eq!(l2.point(0.7, 0.4), l.point(0.7, 0.4));
    let poly: LatheDescription =
        serde_json::from_str(r#"{"profile": {"polyline": [[0, 1], [1, 1]]}, "sweep": [0, 3]}"#)
            .unwrap();
    assert!(!poly.build().unwrap().is_full_sweep());
}

/// A misspelt field anywhere in a lathe description is refused, naming it,
/// rather than silently taking the default.
#[cfg(feature = "serde")]
#[test]
fn description_typos_are_refused_at_every_level() {
    let ok = r#"{"profile": {"polynomial": {"coefficients": [1.0], "a": 0, "b": 1}},
                 "axis": {"direction": [1, 0, 0]}, "caps": {"start": true}}"#;
    let d: LatheDescription = serde_json::from_str(ok).unwrap();
    assert_eq!(d.build().unwrap().axis(), DVec3::X);
    for (json, typo) in [
        (
            r#"{"profile": {"polyline": [[0, 1], [1, 1]]}, "axis": {"directon": [1, 0, 0]}}"#,
            "directon",
        ),
        (r#"{"profile": {"polyline": [[0, 1], [1, 1]]}, "caps": {"strat": true}}"#, "strat"),
        (r#"{"profile": {"polynomial": {"coefficients": [1], "a": 0, "b": 1, "c": 2}}}"#, "`c`"),
        (r#"{"profile": {"polyline": [[0, 1], [1, 1]]}, "sweeep": [0, 1]}"#, "sweeep"),
        (r#"{"profile": {"polyline": [[0, 1], [1, 1]], "polynomial": {}}}"#, ""),
    ] {
        let e = serde_json::from_str::<LatheDescription>(json).unwrap_err().to_string();
        assert!(e.contains(typo), "{json}: {e}");
        if !typo.is_empty() {
            assert!(e.contains("unknown field"), "{json}: {e}");
        }
    }
}

/// Polyline points are bounded by `max_curve_points`, polynomial degrees
/// by `max_degree`, and the interval's width must be finite.
#[test]
fn profile_sizes_and_interval_width_are_bounded() {
    let tight = crate::limits::Limits {
        max_curve_points: 3,
        max_degree: 2,
        ..crate::limits::Limits::DEFAULT
    };
    let line: Vec<DVec2> = (0..4).map(|i| DVec2::new(i as f64, 1.0)).collect();
    let e = tight.scope(|| Lathe::new(Profile::polyline(line.clone()), opts())).unwrap_err();
    let SurfaceError::Limit(l) = e else { panic!("{e:?}") };
    assert_eq!((l.limit, l.value, l.max), ("max_curve_points", 4, 3));
    assert!(tight.scope(|| Lathe::new(Profile::polyline(&line[..3]), opts())).is_ok());
    let e = tight
        .scope(|| Lathe::new(Profile::polynomial([1.0, 0.0, 0.0, 0.1], 0.0, 1.0), opts()))
        .unwrap_err();
    let SurfaceError::Limit(l) = e else { panic!("{e:?}") };
    assert_eq!((l.limit, l.value, l.max), ("max_degree", 3, 2));
    assert!(l.to_string().contains("polynomial profile degree"), "{l}");
    let many = vec![0.0; 66];
    let mut c = many;
    c[0] = 1.0;
    let e = Lathe::new(Profile::polynomial(c, 0.0, 1.0), opts()).unwrap_err();
    assert!(matches!(e, SurfaceError::Limit(l) if l.value == 65 && l.max == 64), "{e:?}");
    let e = Lathe::new(Profile::polynomial([1.0], -1e308, 1e308), opts()).unwrap_err();
    assert!(
        matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: "profile interval", value, .. }) if value == f64::INFINITY),
        "{e:?}"
    );
}

/// The frustum bound of a curve profile splits only the spans around each
/// slice: the same control points, bit for bit, as splitting the whole
/// curve, at knots, between them and at the ends.
#[test]
fn curve_window_splits_like_the_whole_curve() {
    let pts: Vec<DVec2> =
        (0..40).map(|i| DVec2::new(i as f64 * 0.25, 1.0 + 0.3 * (i as f64 * 0.7).sin())).collect();
    let c = NurbsCurve2::clamped_uniform(3, pts).unwrap();
    let (a, b) = c.domain();
    let split = |c: &NurbsCurve2, s0: f64, s1: f64| {
        let mut sub = c.clone();
        if s0 > a {
            sub = sub.split_at(s0).unwrap().1;
        }
        if s1 < b {
            sub = sub.split_at(s1).unwrap().0;
        }
        sub.homogeneous_points().to_vec()
    };
    let k = c.knots().to_vec();
    let knot = |i: usize| k[3 + i];
    for (s0, s1) in [
        (a, b),
        (a, 0.3),
        (0.7, b),
        (0.2, 0.21),
        (knot(5), knot(6)),
        (knot(5), 0.5),
        (0.05, knot(30)),
        (knot(1), knot(36)),
    ] {
        let w = collide::curve_window(&c, s0, s1);
        assert!(w.num_control_points() <= c.num_control_points());
        assert_eq!(split(&w, s0, s1), split(&c, s0, s1), "[{s0}, {s1}]");
    }
    assert!(collide::curve_window(&c, knot(5), knot(6)).num_control_points() <= 6);
}

// ---------------------------------------------------------------- invalid input

fn opts() -> LatheOptions {
    LatheOptions::DEFAULT
}

#[test]
fn invalid_negative_radius() {
    let e = Lathe::new(Profile::function(|x| 0.5 - x, 0.0, 1.0), opts()).unwrap_err();
    assert_eq!(e, SurfaceError::ProfileNegative { x: 0.5009765625, value: 0.5 - 0.5009765625 });
    assert!(e.to_string().contains("x = 0.5009765625"), "{e}");
}

#[test]
fn invalid_nan_from_profile_names_x() {
    let e = Lathe::new(
        Profile::function(|x: f64| if x > 0.25 { f64::NAN } else { 1.0 }, 0.0, 1.0),
        opts(),
    )
    .unwrap_err();
    match e {
        SurfaceError::ProfileNotFinite { x, value } => {
            assert_eq!(x, 257.0 / 1024.0);
            assert!(value.is_nan());
        }
        other => panic!("wrong error {other:?}"),
    }
    let e = Lathe::new(Profile::function(|x: f64| 1.0 / (x - 1.0), 0.0, 1.0), opts()).unwrap_err();
    assert!(
        matches!(e, SurfaceError::ProfileNotFinite { x, value } if x == 1.0 && value.is_infinite())
    );
}

#[test]
fn invalid_inverted_domain() {
    for (a, b) in [(1.0, 1.0), (2.0, 1.0)] {
        let e = Lathe::new(Profile::polynomial([1.0], a, b), opts()).unwrap_err();
        assert_eq!(e, SurfaceError::InvertedDomain { name: "profile interval", start: a, end: b });
        let e = Lathe::new(Profile::function(|_| 1.0, a, b), opts()).unwrap_err();
        assert!(matches!(e, SurfaceError::InvertedDomain { .. }));
    }
}

#[test]
fn invalid_too_few_control_points() {
    let e = Profile::spline(3, vec![DVec2::new(0.0, 1.0), DVec2::new(1.0, 1.0)]).unwrap_err();
    assert_eq!(
        e,
        SurfaceError::Curve {
            what: "profile".into(),
            source: CurveError::DegreeTooHigh { degree: 3, control_points: 2 }
        }
    );
    let e = Lathe::new(Profile::polyline([DVec2::new(0.0, 1.0)]), opts()).unwrap_err();
    assert!(matches!(e, SurfaceError::TooFewPoints { min: 2, got: 1, .. }));
    let e = Lathe::new(Profile::polynomial(Vec::new(), 0.0, 1.0), opts()).unwrap_err();
    assert!(matches!(e, SurfaceError::TooFewPoints { min: 1, got: 0, .. }));
}

#[test]
fn invalid_zero_axis_and_parallel_reference() {
    let e = Lathe::new(
        Profile::polynomial([1.0], 0.0, 1.0),
        opts().with_axis(DVec3::ZERO, DVec3::ZERO),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        SurfaceError::Parameter(ParameterError::Vector { name: "axis direction", .. })
    ));
    let e = Lathe::new(Profile::polynomial([1.0], 0.0, 1.0), opts().with_reference(DVec3::Y * 3.0))
        .unwrap_err();
    assert!(matches!(e, SurfaceError::Parameter(ParameterError::Vector { name: "reference", .. })));
    let e =
        Lathe::new(Profile::polynomial([1.0], 0.0, 1.0), opts().with_axis(DVec3::NAN, DVec3::Y))
            .unwrap_err();
    assert!(matches!(
        e,
        SurfaceError::Parameter(ParameterError::Vector { name: "axis origin", .. })
    ));
}

#[test]
fn invalid_sweeps() {
    let p = || Profile::polynomial([1.0], 0.0, 1.0);
    let e = Lathe::new(p(), opts().with_sweep_radians(1.0, 0.5)).unwrap_err();
    assert_eq!(e, SurfaceError::InvertedDomain { name: "sweep", start: 1.0, end: 0.5 });
    let e = Lathe::new(p(), opts().with_sweep_radians(0.0, 7.0)).unwrap_err();
    assert!(matches!(
        e,
        SurfaceError::Parameter(ParameterError::Scalar { name: "sweep angle", .. })
    ));
    let e = Lathe::new(p(), opts().with_sweep_radians(0.0, f64::NAN)).unwrap_err();
    assert!(matches!(e, SurfaceError::Parameter(ParameterError::Scalar { name: "sweep", .. })));
}

#[test]
fn invalid_polynomial_coefficient_and_polyline_point() {
    let e = Lathe::new(Profile::polynomial([1.0, f64::INFINITY], 0.0, 1.0), opts()).unwrap_err();
    assert!(matches!(
        e,
        SurfaceError::Parameter(ParameterError::Scalar { name: "polynomial coefficient", .. })
    ));
    let e =
        Lathe::new(Profile::polyline([DVec2::new(0.0, 1.0), DVec2::new(1.0, f64::NAN)]), opts())
            .unwrap_err();
    assert!(matches!(e, SurfaceError::ProfileNotFinite { x, value } if x == 1.0 && value.is_nan()));
    let e = Lathe::new(Profile::polyline([DVec2::new(0.0, 1.0), DVec2::new(0.5, -0.2)]), opts())
        .unwrap_err();
    assert_eq!(e, SurfaceError::ProfileNegative { x: 0.5, value: -0.2 });
    let e = Lathe::new(Profile::polyline([DVec2::ONE, DVec2::ONE]), opts()).unwrap_err();
    assert!(matches!(e, SurfaceError::TooFewPoints { .. }));
}

#[test]
fn invalid_curve_profile_below_the_axis() {
    let c =
        Profile::spline(2, vec![DVec2::new(0.0, 1.0), DVec2::new(1.0, -2.0), DVec2::new(2.0, 1.0)])
            .unwrap();
    let e = Lathe::new(c, opts()).unwrap_err();
    assert!(
        matches!(e, SurfaceError::ProfileNegative { x, value } if value < 0.0 && x > 0.0 && x < 2.0),
        "{e:?}"
    );
}

#[test]
fn invalid_frustum_arguments() {
    let l = Lathe::new(Profile::polynomial([1.0], 0.0, 1.0), opts()).unwrap();
    assert!(matches!(
        FrustumStack::new(&l, 0),
        Err(SurfaceError::Parameter(ParameterError::Count { name: "slices", .. }))
    ));
    assert!(matches!(
        FrustumStack::with_tolerance(&l, -1.0),
        Err(SurfaceError::Parameter(ParameterError::Scalar { name: "tolerance", .. }))
    ));
    // A closure with an unbounded slope cannot reach a tiny tolerance.
    let s = Lathe::new(sphere_fn(1.0), opts()).unwrap();
    assert!(matches!(
        FrustumStack::with_tolerance(&s, 1e-13),
        Err(SurfaceError::Parameter(ParameterError::Scalar { name: "tolerance", .. }))
    ));
}

// ---------------------------------------------------------------- collision

/// Random rays aimed near a sphere of radius `r` about `c`.
fn rays(rng: &mut Rng, c: DVec3, r: f64, n: usize) -> Vec<(DVec3, DVec3)> {
    (0..n)
        .map(|_| {
            let o = c + rng.unit() * (3.0 * r);
            let target = c + rng.unit() * (rng.next() * 1.1 * r);
            (o, (target - o) * rng.range(0.5, 2.0))
        })
        .collect()
}

#[test]
fn exact_ray_matches_analytic_sphere() {
    let r = 1.25;
    let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
    let o = tilted();
    for (name, p) in [("closure", sphere_fn(r)), ("curve", sphere_curve(r))] {
        let l = Lathe::new(p, o).unwrap();
        let c = l.origin();
        let mut worst: f64 = 0.0;
        let mut list = rays(&mut rng, c, r, 300);
        // Perpendicular to and along the axis, through and off the centre.
        let (a, e1) = (l.axis(), l.reference());
        list.push((c + e1 * 5.0 + a * 0.3, -e1));
        list.push((c + a * 5.0 + e1 * 0.2, -a));
        list.push((c - a * 5.0, a));
        for (orig, dir) in list {
            let want = ray_sphere(c, r, orig, dir);
            let got = l.cast_ray(Ray::new(orig, dir), f64::INFINITY);
            match (want, got) {
                (Some(t), Some(h)) => {
                    let err = (h.t - t).abs() * dir.length();
                    worst = worst.max(err);
                    assert!(err < 1e-10, "{name}: t {} vs {t}", h.t);
                    let radial = (h.point - c).normalize();
                    assert!((h.outward_normal() - radial).length() < 1e-8, "{name}: normal");
                }
                (None, None) => {}
                (w, g) => {
                    // Only grazing rays may disagree.
                    let d = (c - orig).cross(dir.normalize()).length();
                    assert!((d - r).abs() < 1e-6 * r, "{name}: {w:?} vs {g:?}, miss distance {d}");
                }
            }
        }
        eprintln!("ray_exact {name} sphere: worst |Δt|·|d| = {worst:.2e}");
    }
}

#[test]
fn frustum_rays_match_sphere_to_the_bound_and_converge() {
    let r = 1.0;
    let l = Lathe::new(sphere_curve(r), tilted()).unwrap();
    let c = l.origin();
    let mut rng = Rng::new(12345);
    let list = rays(&mut rng, c, r, 400);
    let mut prev: Option<(f64, f64)> = None;
    let mut orders = Vec::new();
    for n in [8usize, 16, 32, 64, 128, 256] {
        let stack = FrustumStack::new(&l, n).unwrap();
        assert_eq!(stack.bound_kind(), BoundKind::Certified);
        let bound = stack.max_deviation();
        let mut worst: f64 = 0.0;
        for &(o, d) in &list {
            let miss = (c - o).cross(d.normalize()).length();
            match stack.cast_ray(Ray::new(o, d), f64::INFINITY) {
                Some(h) => {
                    let e = ((h.point - c).length() - r).abs();
                    worst = worst.max(e);
                    assert!(e <= bound, "n = {n}: hit {e:e} off the sphere, bound {bound:e}");
                    assert!(miss <= r + bound, "n = {n}: hit a ray that misses by {miss}");
                    let t = ray_sphere(c, r, o, d);
                    assert!(t.is_some() || miss > r - bound);
                }
                None => assert!(miss >= r - bound, "n = {n}: missed a ray {miss} from the centre"),
            }
        }
        eprintln!("frusta n = {n:4}: bound {bound:.3e}, worst hit error {worst:.3e}");
        if let Some((pb, _)) = prev {
            orders.push((pb / bound).log2());
        }
        prev = Some((bound, worst));
    }
    eprintln!("observed bound orders: {orders:.3?}");
    for o in &orders {
        assert!((1.9..2.1).contains(o), "bound order {o}");
    }
}

#[test]
fn vase_frusta_bound_the_true_deviation() {
    let l = Lathe::new(Profile::polynomial(VASE, 0.0, 1.5), tilted()).unwrap();
    for n in [4usize, 16, 64] {
        let stack = FrustumStack::new(&l, n).unwrap();
        let bound = stack.max_deviation();
        let mut truth: f64 = 0.0;
        for (p0, p1) in stack.chords() {
            for k in 0..=200 {
                let t = k as f64 / 200.0;
                let x = p0.x + (p1.x - p0.x) * t;
                truth = truth.max((vase_f(x) - (p0.y + (p1.y - p0.y) * t)).abs());
            }
        }
        assert!(truth <= bound, "n = {n}: true {truth:e} > bound {bound:e}");
        assert!(bound < 4.0 * truth, "n = {n}: bound {bound:e} too loose against {truth:e}");
        eprintln!("vase n = {n}: bound {bound:.3e}, sampled true deviation {truth:.3e}");
        // Stack hits lie within the bound (vertically) of the true profile.
        let mut rng = Rng::new(99 + n as u64);
        let mut hits = 0;
        for _ in 0..100 {
            let y = rng.range(0.0, 1.5);
            let o = l.from_cylindrical(DVec3::new(y, 3.0, rng.range(-PI, PI)));
            let target = l.from_cylindrical(DVec3::new(rng.range(0.0, 1.5), 0.0, 0.0));
            if let Some(h) = stack.cast_ray(Ray::new(o, target - o), 10.0) {
                hits += 1;
                let cyl = l.to_cylindrical(h.point);
                assert!((cyl.y - vase_f(cyl.x)).abs() <= bound, "hit off the vase");
                let e = l.cast_ray(Ray::new(o, target - o), 10.0).expect("exact hit too");
                let cos = e.outward_normal().dot((target - o).normalize()).abs();
                if cos > 0.2 {
                    assert!(
                        (e.point - h.point).length() <= 2.0 * bound / cos,
                        "stack vs exact hit"
                    );
                }
            }
        }
        // Every ray runs from outside to a point on the axis between the rims.
        assert!(hits >= 90, "n = {n}: only {hits} of 100 rays hit the vase");
    }
}

#[test]
fn adaptive_stack_reaches_its_tolerance() {
    let sphere = Lathe::new(sphere_curve(2.0), opts()).unwrap();
    let vase = Lathe::new(Profile::polynomial(VASE, 0.0, 1.5), opts()).unwrap();
    let estimated = Lathe::new(sphere_fn(2.0), opts()).unwrap();
    for l in [&sphere, &vase, &estimated] {
        let mut counts = Vec::new();
        for tol in [1e-2, 1e-4, 1e-6] {
            let s = FrustumStack::with_tolerance(l, tol).unwrap();
            assert!(s.max_deviation() <= tol);
            counts.push(s.len());
        }
        assert!(counts[0] < counts[1] && counts[1] < counts[2], "{counts:?}");
    }
    let s = FrustumStack::with_tolerance(&estimated, 1e-4).unwrap();
    assert_eq!(s.bound_kind(), BoundKind::Estimated);
    // The estimate holds for the sphere: hits within it of the true sphere.
    let mut rng = Rng::new(7);
    let mut hits = 0;
    for (o, d) in rays(&mut rng, DVec3::ZERO, 2.0, 200) {
        let miss = o.cross(d.normalize()).length();
        match s.cast_ray(Ray::new(o, d), f64::INFINITY) {
            Some(h) => {
                hits += 1;
                assert!((h.point.length() - 2.0).abs() <= s.max_deviation());
            }
            None => assert!(miss >= 2.0 - s.max_deviation(), "missed a ray {miss} from the centre"),
        }
    }
    // Targets lie within 1.1 radii of the centre, radially uniform: most rays hit.
    assert!(hits >= 150, "only {hits} of 200 rays hit the sphere");
}

#[test]
fn polyline_stack_is_exact_and_matches_ray_exact() {
    let cup = Profile::polyline([
        DVec2::new(0.0, 0.0),
        DVec2::new(0.0, 1.0),
        DVec2::new(2.0, 1.3),
        DVec2::new(2.0, 1.1),
        DVec2::new(0.3, 0.8),
        DVec2::new(0.3, 0.0),
    ]);
    let l = Lathe::new(cup, tilted()).unwrap();
    let s = FrustumStack::new(&l, 1).unwrap();
    assert_eq!((s.len(), s.max_deviation(), s.bound_kind()), (5, 0.0, BoundKind::Exact));
    let mut rng = Rng::new(4242);
    let mut hits = 0;
    for (o, d) in rays(&mut rng, l.origin() + l.axis(), 1.5, 300) {
        let a = s.cast_ray(Ray::new(o, d), f64::INFINITY);
        let b = l.cast_ray(Ray::new(o, d), f64::INFINITY);
        match (a, b) {
            (Some(a), Some(b)) => {
                hits += 1;
                assert!((a.t - b.t).abs() * d.length() < 1e-9, "{} vs {}", a.t, b.t);
                assert!((a.outward_normal() - b.outward_normal()).length() < 1e-9);
                assert_eq!(a.feature.lathe_part().unwrap(), b.feature.lathe_part().unwrap());
            }
            (None, None) => {}
            (a, b) => panic!("stack {a:?} vs exact {b:?}"),
        }
    }
    assert!(hits > 100, "{hits}");
}

#[test]
fn caps_take_part_in_ray_queries() {
    let (r, h) = (0.5, 2.0);
    let open = Lathe::new(Profile::polynomial([r], 0.0, h), opts()).unwrap();
    let capped =
        Lathe::new(Profile::polynomial([r], 0.0, h), opts().with_caps(Caps::BOTH)).unwrap();
    let (o, d) = (DVec3::new(0.1, -3.0, 0.0), DVec3::Y);
    for l in [&open, &capped] {
        let s = FrustumStack::new(l, 4).unwrap();
        let a = s.cast_ray(Ray::new(o, d), 100.0);
        let b = l.cast_ray(Ray::new(o, d), 100.0);
        if l.caps() == Caps::BOTH {
            let (a, b) = (a.unwrap(), b.unwrap());
            assert_eq!(
                (a.feature.lathe_part().unwrap(), b.feature.lathe_part().unwrap()),
                (LathePart::StartCap, LathePart::StartCap)
            );
            assert!((a.t - 3.0).abs() < 1e-15 && (b.t - 3.0).abs() < 1e-15);
            assert_eq!(a.outward_normal(), -DVec3::Y);
            // From inside, the end cap.
            let inner = s.cast_ray(Ray::new(DVec3::new(0.0, 1.0, 0.1), DVec3::Y), 100.0).unwrap();
            assert_eq!(inner.feature.lathe_part().unwrap(), LathePart::EndCap);
            assert!((inner.t - 1.0).abs() < 1e-15);
        } else {
            assert!(a.is_none() && b.is_none(), "an open tube along its axis");
        }
    }
    // max_t cuts hits off.
    let s = FrustumStack::new(&capped, 4).unwrap();
    assert!(
        s.cast_ray(Ray::new(o, d), 2.9).is_none() && capped.cast_ray(Ray::new(o, d), 2.9).is_none()
    );
}

#[test]
fn partial_sweep_leaves_a_wedge_open() {
    // Half a cylinder, θ ∈ [0, π] about +y: the side towards −z (θ = π/2) is
    // present, the side towards +z is missing.
    let o = opts().with_sweep_radians(0.0, PI);
    let l = Lathe::new(Profile::polynomial([1.0], 0.0, 1.0), o).unwrap();
    assert_eq!(l.binormal(), DVec3::NEG_Z);
    let s = FrustumStack::new(&l, 2).unwrap();
    assert!(!s.is_closed());
    let from_plus_z = s.cast_ray(Ray::new(DVec3::new(0.0, 0.5, 3.0), -DVec3::Z), 10.0).unwrap();
    assert!((from_plus_z.point.z + 1.0).abs() < 1e-12, "passes the gap, hits the far wall");
    let exact = l.cast_ray(Ray::new(DVec3::new(0.0, 0.5, 3.0), -DVec3::Z), 10.0).unwrap();
    assert!((exact.point.z + 1.0).abs() < 1e-12);
    assert!(s.contains(DVec3::new(0.1, 0.5, -0.5)) && !s.contains(DVec3::new(0.1, 0.5, 0.5)));
}

/// Brute-force distance from `p` to the frusta (and enabled caps) by dense sampling.
fn brute_distance(l: &Lathe, s: &FrustumStack, p: DVec3) -> f64 {
    let mut best = f64::INFINITY;
    let (t0, t1) = l.sweep();
    let nth = 360;
    let mut segs: Vec<(DVec2, DVec2)> = s.chords().collect();
    let (p0, p1) = l.profile_ends();
    if l.caps().start {
        segs.push((DVec2::new(p0.x, 0.0), p0));
    }
    if l.caps().end {
        segs.push((DVec2::new(p1.x, 0.0), p1));
    }
    for (a, b) in segs {
        for i in 0..=40 {
            let m = a.lerp(b, i as f64 / 40.0);
            for j in 0..=nth {
                let th = t0 + (t1 - t0) * j as f64 / nth as f64;
                let q = l.from_cylindrical(DVec3::new(m.x, m.y, th));
                best = best.min((q - p).length());
            }
        }
    }
    best
}

#[test]
fn sphere_queries_match_brute_force() {
    let l =
        Lathe::new(Profile::polynomial(VASE, 0.0, 1.5), tilted().with_caps(Caps::BOTH)).unwrap();
    let s = FrustumStack::new(&l, 12).unwrap();
    assert!(s.is_closed());
    let mut rng = Rng::new(2718);
    let spacing = 2.0 * PI * 0.6 / 360.0 + 0.15 / 40.0; // sample spacing on the largest band
    for _ in 0..25 {
        let c = l.from_cylindrical(DVec3::new(
            rng.range(-0.3, 1.8),
            rng.range(0.0, 0.9),
            rng.range(-PI, PI),
        ));
        let radius = rng.range(0.05, 0.4);
        let brute = brute_distance(&l, &s, c);
        let d = s.distance(c);
        assert!(d <= brute + 1e-12, "query {d} above brute force {brute}");
        assert!(brute - d <= spacing, "query {d} vs brute {brute}");
        let inside = s.contains(c);
        match s.sphere_contact(c, radius) {
            Some(k) => {
                assert!(inside || d < radius);
                let want = if inside { radius + d } else { radius - d };
                assert!((k.depth - want).abs() < 1e-12);
                assert!(((k.point - c).length() - d).abs() < 1e-12);
                // Moving the sphere by depth along the normal takes its centre out,
                // and away from the surface.
                let moved = c + k.normal * (k.depth + 1e-9);
                assert!(!s.contains(moved), "not separated");
                if !inside {
                    assert!(s.distance(c + k.normal * 1e-6) > d);
                }
            }
            None => assert!(!inside && d >= radius),
        }
    }
}

#[test]
fn contains_matches_the_true_solid_away_from_the_surface() {
    let mut rng = Rng::new(31415);
    let sphere = Lathe::new(sphere_curve(1.0), tilted()).unwrap();
    let s = FrustumStack::new(&sphere, 32).unwrap();
    let vase = Lathe::new(Profile::polynomial(VASE, 0.0, 1.5), tilted()).unwrap();
    let v = FrustumStack::new(&vase, 32).unwrap();
    let (mut n_in, mut n_out) = (0, 0);
    for _ in 0..2000 {
        let p = sphere.origin() + rng.unit() * rng.range(0.0, 1.5);
        let d = (p - sphere.origin()).length();
        if (d - 1.0).abs() > s.max_deviation() {
            assert_eq!(s.contains(p), d < 1.0, "sphere at {d}");
        }
        let c = DVec3::new(rng.range(-0.2, 1.7), rng.range(0.0, 1.0), rng.range(-PI, PI));
        let q = vase.from_cylindrical(c);
        let gap = (c.y - vase_f(c.x.clamp(0.0, 1.5))).abs();
        let end_gap = c.x.abs().min((c.x - 1.5).abs());
        if gap > v.max_deviation() && end_gap > 1e-9 {
            let want = c.x > 0.0 && c.x < 1.5 && c.y < vase_f(c.x);
            assert_eq!(v.contains(q), want, "vase at {c:?}");
            if want {
                n_in += 1;
            } else {
                n_out += 1;
            }
        }
    }
    assert!(n_in > 200 && n_out > 200, "{n_in} {n_out}");
}

#[test]
fn frustum_normals_approach_the_true_normals() {
    let l = Lathe::new(sphere_curve(1.0), opts()).unwrap();
    let mut prev = f64::INFINITY;
    for n in [16usize, 64, 256] {
        let s = FrustumStack::new(&l, n).unwrap();
        let mut worst: f64 = 0.0;
        let mut rng = Rng::new(5);
        for (o, d) in rays(&mut rng, DVec3::ZERO, 0.9, 100) {
            if let Some(h) = s.cast_ray(Ray::new(o, d), f64::INFINITY) {
                worst = worst.max((h.outward_normal() - h.point.normalize()).length());
            }
        }
        assert!(worst < prev / 3.0, "n = {n}: {worst} vs {prev}");
        prev = worst;
    }
}
