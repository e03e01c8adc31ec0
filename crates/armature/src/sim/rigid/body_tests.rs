use super::*;
use crate::surface::lathe::{Lathe, LatheOptions, Profile};

fn mat_close(a: DMat3, b: DMat3, tol: f64) -> bool {
    let scale = b.to_cols_array().iter().fold(0.0_f64, |m, e| m.max(e.abs())).max(1e-300);
    a.to_cols_array().iter().zip(b.to_cols_array()).all(|(x, y)| (x - y).abs() <= tol * scale)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn sphere_closed_form() {
    let m = MassProperties::sphere(0.5, 1000.0).unwrap();
    let mass = 4.0 / 3.0 * PI * 0.125 * 1000.0;
    assert!(rel(m.mass, mass) < 1e-15);
    let i = 0.4 * mass * 0.25;
    assert!(mat_close(m.inertia, DMat3::from_diagonal(DVec3::splat(i)), 1e-15));
    assert_eq!(m.center, DVec3::ZERO);
}

#[test]
fn cuboid_closed_form() {
    let m = MassProperties::cuboid(DVec3::new(0.5, 1.0, 1.5), 2.0).unwrap();
    // Full sides 1, 2, 3: mass 12, I_x = m (4 + 9)/12.
    assert!(rel(m.mass, 12.0) < 1e-15);
    let expect = DVec3::new(13.0, 10.0, 5.0);
    assert!(mat_close(m.inertia, DMat3::from_diagonal(expect), 1e-15));
}

#[test]
fn capsule_closed_form_and_limits() {
    // Published form (e.g. the capsule tensor in "Game Physics Pearls"-style
    // derivations): I_y = m_c r²/2 + 8/15 ... checked here term by term
    // against an independent composition: cylinder + two hemispheres.
    let (r, h, rho) = (0.3, 0.7, 1100.0);
    let m = MassProperties::capsule(r, h, rho).unwrap();
    let vol = PI * r * r * 2.0 * h + 4.0 / 3.0 * PI * r.powi(3);
    assert!(rel(m.mass, vol * rho) < 1e-15);
    // Independent: cylinder + (sphere split into two halves moved apart).
    let mc = PI * r * r * 2.0 * h * rho;
    let cyl_x = mc * (3.0 * r * r + 4.0 * h * h) / 12.0;
    let ms = 4.0 / 3.0 * PI * r.powi(3) * rho; // both hemispheres
    let com_off = 3.0 * r / 8.0;
    let hemi_com_perp = 0.4 * ms * r * r - ms * com_off * com_off; // both together
    let hemis_x = hemi_com_perp + ms * (h + com_off).powi(2);
    let ix = cyl_x + hemis_x;
    let iy = 0.5 * mc * r * r + 0.4 * ms * r * r;
    assert!(mat_close(m.inertia, DMat3::from_diagonal(DVec3::new(ix, iy, ix)), 1e-14));
    // Zero length is a sphere.
    let s = MassProperties::capsule(r, 0.0, rho).unwrap();
    let sp = MassProperties::sphere(r, rho).unwrap();
    assert!(rel(s.mass, sp.mass) < 1e-15);
    assert!(mat_close(s.inertia, sp.inertia, 1e-14));
}

#[test]
fn capsule_matches_lathe() {
    let (r, h, rho) = (0.25, 0.6, 950.0);
    let f = move |x: f64| {
        let d = (x.abs() - h).max(0.0);
        (r * r - d * d).max(0.0).sqrt()
    };
    let df = move |x: f64| {
        let d = (x.abs() - h).max(0.0);
        if d == 0.0 {
            0.0
        } else {
            let rr = (r * r - d * d).max(1e-300).sqrt();
            -d * x.signum() / rr
        }
    };
    let profile = Profile::function_with_derivative(f, df, -h - r, h + r);
    let options = LatheOptions::DEFAULT.with_axis(DVec3::ZERO, DVec3::Y);
    let lathe = Lathe::new(profile, options).unwrap();
    let tol = 1e-10;
    let lm = lathe.solid(rho, tol).unwrap();
    let from = MassProperties::from_lathe(&lm, DVec3::Y).unwrap();
    let closed = MassProperties::capsule(r, h, rho).unwrap();
    let bound = 10.0 * tol.max(lm.tolerance_achieved);
    eprintln!(
        "capsule vs lathe: mass rel {:.3e}, inertia diff {:.3e}, lathe tolerance_achieved {:.3e}",
        rel(from.mass, closed.mass),
        (from.inertia - closed.inertia)
            .abs()
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |m, e| m.max(*e))
            / closed.inertia.x_axis.x,
        lm.tolerance_achieved
    );
    assert!(rel(from.mass, closed.mass) < bound);
    assert!(from.center.length() < bound * (h + r));
    assert!(mat_close(from.inertia, closed.inertia, bound));
    // A tilted axis gives the rotated tensor.
    let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
    let tilted = MassProperties::from_lathe(&lm, axis).unwrap();
    let rot = DQuat::from_rotation_arc(DVec3::Y, axis);
    let expect = from.transformed(rot, DVec3::ZERO);
    assert!(mat_close(tilted.inertia, expect.inertia, 1e-12));
}

#[test]
fn parallel_axis_and_combine_two_spheres() {
    let s = MassProperties::sphere(0.1, 1000.0).unwrap();
    let m = s.mass;
    let i0 = 0.4 * m * 0.01;
    let d = 0.5;
    let a = s.transformed(DQuat::IDENTITY, DVec3::new(d, 0.0, 0.0));
    let b = s.transformed(DQuat::IDENTITY, DVec3::new(-d, 0.0, 0.0));
    let c = MassProperties::combine(&[a, b]).unwrap();
    assert!(rel(c.mass, 2.0 * m) < 1e-15);
    assert!(c.center.length() < 1e-15);
    let expect = DMat3::from_diagonal(DVec3::new(
        2.0 * i0,
        2.0 * i0 + 2.0 * m * d * d,
        2.0 * i0 + 2.0 * m * d * d,
    ));
    assert!(mat_close(c.inertia, expect, 1e-14));
    // inertia_about: a sphere about a point on its surface.
    let about = s.inertia_about(DVec3::new(0.0, 0.0, 0.1));
    let e = DMat3::from_diagonal(DVec3::new(i0 + m * 0.01, i0 + m * 0.01, i0));
    assert!(mat_close(about, e, 1e-14));
    // Combining one part is the identity; combining is order-independent.
    let one = MassProperties::combine(&[a]).unwrap();
    assert!(mat_close(one.inertia, a.inertia, 1e-15));
    let box_part = MassProperties::cuboid(DVec3::new(0.1, 0.2, 0.3), 500.0)
        .unwrap()
        .transformed(DQuat::from_rotation_z(0.4), DVec3::new(0.2, -0.3, 0.1));
    let x = MassProperties::combine(&[a, box_part, b]).unwrap();
    let y = MassProperties::combine(&[b, a, box_part]).unwrap();
    assert!(mat_close(x.inertia, y.inertia, 1e-14));
    // The combination's inertia about the origin is the sum of the parts'.
    let sum = a.inertia_about(DVec3::ZERO)
        + b.inertia_about(DVec3::ZERO)
        + box_part.inertia_about(DVec3::ZERO);
    assert!(mat_close(x.inertia_about(DVec3::ZERO), sum, 1e-14));
}

#[test]
fn transformed_keeps_invariants() {
    let m = MassProperties::cuboid(DVec3::new(0.1, 0.25, 0.4), 700.0).unwrap();
    let q = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0);
    let t = m.transformed(q, DVec3::new(1.0, 2.0, 3.0));
    let trace = |a: DMat3| a.x_axis.x + a.y_axis.y + a.z_axis.z;
    assert!(rel(trace(t.inertia), trace(m.inertia)) < 1e-14);
    assert!(rel(t.inertia.determinant(), m.inertia.determinant()) < 1e-13);
    let (a, _) = m.principal();
    let (b, _) = t.principal();
    assert!((a - b).abs().max_element() < 1e-14 * a.max_element());
    assert!((t.center - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-15);
    // with_mass scales the tensor.
    let h = m.with_mass(2.0 * m.mass);
    assert!(mat_close(h.inertia, m.inertia * 2.0, 1e-15));
    assert_eq!(m.with_mass(-1.0), m);
    assert!(m.try_with_mass(f64::NAN).is_err());
    assert!(m.try_transformed(DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0), DVec3::ZERO).is_err());
    assert!(m.try_transformed(q, DVec3::new(f64::INFINITY, 0.0, 0.0)).is_err());
    assert_eq!(m.transformed(DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0), DVec3::ZERO), m);
}

#[test]
fn principal_recovers_rotated_diagonal() {
    let d = DVec3::new(1.0, 2.5, 3.0);
    let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, 0.2, -1.3);
    let r = DMat3::from_quat(q);
    let inertia = r * DMat3::from_diagonal(d) * r.transpose();
    let m = MassProperties::new(3.0, DVec3::ZERO, inertia).unwrap();
    let (moments, axes) = m.principal();
    let err = (moments - d).abs().max_element();
    eprintln!("principal: moment error {err:.3e}");
    assert!(err < 1e-12 * d.max_element());
    let ra = DMat3::from_quat(axes);
    let back = ra * DMat3::from_diagonal(moments) * ra.transpose();
    assert!(mat_close(back, inertia, 1e-12));
    // Each axis is the original one up to sign.
    for k in 0..3 {
        assert!((ra.col(k).dot(r.col(k)).abs() - 1.0).abs() < 1e-12);
    }
    // Diagonal input and repeated moments.
    let s = MassProperties::sphere(1.0, 1.0).unwrap();
    let (mo, ax) = s.principal();
    assert!((mo - DVec3::splat(mo.x)).abs().max_element() < 1e-15 * mo.x);
    assert!((ax.length() - 1.0).abs() < 1e-15);
}

#[test]
fn mass_properties_errors() {
    let i = DMat3::from_diagonal(DVec3::new(1.0, 1.0, 1.0));
    let field = |r: Result<MassProperties, SimError>| match r {
        Err(SimError::Field { field, value, .. }) => (field, value),
        other => panic!("expected a field error, got {other:?}"),
    };
    assert_eq!(field(MassProperties::new(0.0, DVec3::ZERO, i)).0, "mass");
    assert_eq!(field(MassProperties::new(f64::NAN, DVec3::ZERO, i)).0, "mass");
    assert_eq!(field(MassProperties::new(-2.0, DVec3::ZERO, i)).0, "mass");
    assert_eq!(field(MassProperties::new(1.0, DVec3::new(f64::NAN, 0.0, 0.0), i)).0, "center");
    let mut bad = i;
    bad.x_axis.y = f64::INFINITY;
    assert_eq!(field(MassProperties::new(1.0, DVec3::ZERO, bad)).0, "inertia");
    let mut asym = i;
    asym.y_axis.x = 0.1; // I[0][1]
    let (f, v) = field(MassProperties::new(1.0, DVec3::ZERO, asym));
    assert_eq!(f, "inertia");
    assert!(v.contains("0.1"), "{v}");
    // Tiny asymmetry (within 1e-9 relative) is accepted and symmetrised.
    let mut tiny = i;
    tiny.y_axis.x = 1e-12;
    let ok = MassProperties::new(1.0, DVec3::ZERO, tiny).unwrap();
    assert_eq!(ok.inertia.y_axis.x, ok.inertia.x_axis.y);
    // Indefinite: eigenvalues 2, 1, -0.5 (triangle would also fail).
    let neg = DMat3::from_diagonal(DVec3::new(2.0, 1.0, -0.5));
    let (f, v) = field(MassProperties::new(1.0, DVec3::ZERO, neg));
    assert_eq!(f, "inertia");
    assert!(v.contains("-0.5"), "{v}");
    // Positive definite but not realisable: 1 + 1 < 3.
    let tri = DMat3::from_diagonal(DVec3::new(1.0, 1.0, 3.0));
    let (f, v) = field(MassProperties::new(1.0, DVec3::ZERO, tri));
    assert_eq!(f, "inertia");
    assert!(v.contains('3'), "{v}");
    // A thin rod (1 + 1 ≥ 2 exactly, and 0 + 1 ≥ 1 just broken within tolerance) passes.
    assert!(MassProperties::new(1.0, DVec3::ZERO, DMat3::from_diagonal(DVec3::new(1.0, 1.0, 2.0)))
        .is_ok());
    // Shape constructors.
    assert!(matches!(MassProperties::sphere(0.0, 1.0), Err(SimError::Parameter(_))));
    assert!(matches!(MassProperties::sphere(1.0, f64::NAN), Err(SimError::Parameter(_))));
    assert!(matches!(MassProperties::capsule(1.0, -0.1, 1.0), Err(SimError::Parameter(_))));
    assert!(matches!(MassProperties::capsule(-1.0, 0.1, 1.0), Err(SimError::Parameter(_))));
    assert!(matches!(MassProperties::capsule(1.0, 0.1, 0.0), Err(SimError::Parameter(_))));
    assert!(matches!(
        MassProperties::cuboid(DVec3::new(1.0, 0.0, 1.0), 1.0),
        Err(SimError::Parameter(_))
    ));
    assert!(matches!(MassProperties::combine(&[]), Err(SimError::Parameter(_))));
    let s = MassProperties::sphere(1.0, 1.0).unwrap();
    let lm = LatheMassProperties {
        volume: 1.0,
        area: 1.0,
        mass: 1.0,
        center_of_mass: DVec3::ZERO,
        inertia_axis: 1.0,
        inertia_perpendicular_com: 1.0,
        tolerance_achieved: 0.0,
    };
    assert!(matches!(MassProperties::from_lathe(&lm, DVec3::ZERO), Err(SimError::Parameter(_))));
    // A lathe with I∥ > 2 I⊥ is not realisable.
    let lm_bad = LatheMassProperties { inertia_axis: 3.0, ..lm };
    assert!(matches!(MassProperties::from_lathe(&lm_bad, DVec3::Y), Err(SimError::Field { .. })));
    // Body errors.
    let field_b = |r: Result<RigidBody, SimError>| match r {
        Err(SimError::Field { field, .. }) => field,
        other => panic!("expected a field error, got {other:?}"),
    };
    assert_eq!(field_b(RigidBody::new(s, DVec3::splat(f64::NAN), DQuat::IDENTITY)), "position");
    assert_eq!(
        field_b(RigidBody::new(s, DVec3::ZERO, DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0))),
        "rotation"
    );
    let mut bad_mass = s;
    bad_mass.mass = -1.0;
    assert_eq!(field_b(RigidBody::new(bad_mass, DVec3::ZERO, DQuat::IDENTITY)), "mass");
    let mut b = RigidBody::new(s, DVec3::ZERO, DQuat::IDENTITY).unwrap();
    assert!(matches!(b.step(0.0, DVec3::ZERO), Err(SimError::TimeStep { .. })));
    assert!(matches!(b.step(0.2, DVec3::ZERO), Err(SimError::TimeStep { .. })));
    assert!(matches!(b.step(f64::NAN, DVec3::ZERO), Err(SimError::TimeStep { .. })));
    assert!(matches!(b.step(0.01, DVec3::splat(f64::NAN)), Err(SimError::Parameter(_))));
    b.angular_velocity = DVec3::new(f64::NAN, 0.0, 0.0);
    let before = b.clone();
    assert!(matches!(b.step(0.01, DVec3::ZERO), Err(SimError::Field { .. })));
    assert_eq!(format!("{before:?}"), format!("{b:?}"));
    // Overflow during the step is an error, not a stored infinity.
    let mut fast = RigidBody::new(s, DVec3::ZERO, DQuat::IDENTITY).unwrap();
    fast.velocity = DVec3::new(f64::MAX, 0.0, 0.0);
    assert!(fast.step(0.1, DVec3::new(f64::MAX, 0.0, 0.0)).is_err());
    assert_eq!(fast.velocity.x, f64::MAX);
}

#[test]
fn free_fall_is_exact() {
    let s = MassProperties::sphere(0.1, 1000.0).unwrap();
    let mut b = RigidBody::new(s, DVec3::new(0.0, 10.0, 0.0), DQuat::IDENTITY).unwrap();
    b.velocity = DVec3::new(1.0, 2.0, -0.5);
    let g = crate::sim::rigid::GRAVITY;
    let dt = 1.0 / 64.0; // exact in binary
    let mut worst = 0.0_f64;
    for _ in 0..1000 {
        let v0 = b.velocity;
        b.step(dt, g).unwrap();
        let dv = b.velocity - v0;
        // The increment is g·dt up to the rounding of v0 + g·dt (half an ulp of |v|).
        let err = (dv - g * dt).length() / (g * dt).length();
        worst = worst.max(err);
        assert!((dv - g * dt).length() <= 2.0 * f64::EPSILON * b.velocity.length());
    }
    eprintln!("free fall: worst relative velocity-increment error {worst:.3e}");
    assert!(worst < 1e-12);
    // With binary-exact data every increment is exactly g·dt.
    let mut e = RigidBody::new(s, DVec3::ZERO, DQuat::IDENTITY).unwrap();
    e.velocity = DVec3::new(0.5, 1.0, -0.25);
    let g8 = DVec3::new(0.0, -8.0, 0.0);
    for _ in 0..100 {
        let v0 = e.velocity;
        e.step(dt, g8).unwrap();
        let dv = e.velocity - v0;
        assert!(((dv - g8 * dt).length() / (g8 * dt).length()) <= 1e-15);
    }
    // The velocity after n steps is v0 + n g dt; the position follows the
    // symplectic Euler sum x0 + n v0 dt + n(n+1)/2 g dt².
    let n = 1000.0;
    let x = DVec3::new(0.0, 10.0, 0.0)
        + DVec3::new(1.0, 2.0, -0.5) * n * dt
        + g * (n * (n + 1.0) / 2.0 * dt * dt);
    assert!((b.position - x).length() < 1e-11 * x.length());
}

fn tumbling(dt: f64, steps: usize) -> (f64, f64, f64) {
    // An asymmetric box spun mostly about its intermediate axis (y), with a
    // small perturbation: it flips (Dzhanibekov).
    let m = MassProperties::cuboid(DVec3::new(0.05, 0.2, 0.4), 800.0).unwrap();
    let q0 = DQuat::from_euler(glam::EulerRot::XYZ, 0.2, 0.4, -0.3);
    let mut b = RigidBody::new(m, DVec3::ZERO, q0).unwrap();
    b.angular_velocity = q0 * DVec3::new(0.01, 10.0, 0.02);
    b.velocity = DVec3::new(0.3, 0.0, 0.0);
    let l0 = b.angular_momentum(b.position);
    let e0 = b.kinetic_energy();
    let (mut max_dl, mut max_dir, mut max_de) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut flipped = false;
    let y0 = (b.rotation * DVec3::Y).dot(l0.normalize());
    for _ in 0..steps {
        b.step(dt, DVec3::ZERO).unwrap();
        let l = b.angular_momentum(b.position);
        max_dl = max_dl.max((l.length() - l0.length()).abs() / l0.length());
        max_dir = max_dir.max(l.normalize().cross(l0.normalize()).length());
        max_de = max_de.max((b.kinetic_energy() - e0).abs() / e0);
        assert!((b.rotation.length() - 1.0).abs() < 1e-14);
        if (b.rotation * DVec3::Y).dot(l0.normalize()) * y0 < 0.0 {
            flipped = true;
        }
    }
    assert!(flipped, "the intermediate axis must flip");
    (max_dl, max_dir, max_de)
}

#[test]
fn torque_free_tumbling_conserves_momentum() {
    let t = 10.0_f64;
    let mut prev: Option<f64> = None;
    for &dt in &[1e-3, 5e-4] {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a small positive step count"
        )]
        let steps = (t / dt).round() as usize;
        let (dl, dir, de) = tumbling(dt, steps);
        eprintln!(
            "tumbling dt = {dt:e}, {steps} steps: |L| rel {dl:.3e}, direction {dir:.3e}, energy rel {de:.3e}"
        );
        // Rounding of the ω ↔ L conversions each step random-walks |L| to
        // ~5e-12 over 10⁴ steps; the direction stays within 1e-12.
        assert!(dl < 2e-11 && dir < 1e-12);
        assert!(de < 1e-3);
        if let Some(p) = prev {
            let ratio = p / de;
            eprintln!("tumbling energy error ratio at dt/2: {ratio:.3} (order 2 gives 4)");
            assert!(ratio > 3.2 && ratio < 5.0, "{ratio}");
        }
        prev = Some(de);
    }
}
