//! Tests across the two formulations: Chapter 21's pinned rods in maximal
//! coordinates against the same chain in reduced coordinates.

use super::*;
use crate::anim::ik::Frame;
use glam::{DQuat, DVec2, DVec3};

/// The direction of a rod at absolute angle `phi` from `+x`.
fn dir(phi: f64) -> DVec2 {
    DVec2::new(phi.cos(), phi.sin())
}

/// A 3-rod pendulum pinned to the world, released at rest from the same
/// angles, in both formulations: the tips agree within 2e-4 m over 1 s
/// (both integrators are second order at 0.5 ms), and the maximal one's
/// pins stay closed to 1e-9 m while the reduced one has no pins to open.
#[test]
fn reduced_and_maximal_pendulums_agree() {
    let lengths = [0.5, 0.4, 0.3];
    let masses = [1.0, 0.8, 0.5];
    let angles = [0.6, -0.3, 0.2];
    let pivot = DVec3::new(0.0, 2.0, 0.0);
    let dt = 5e-4;
    let options = ArticulatedOptions {
        integrator: Integrator::Midpoint,
        max_substep: dt,
        ..ArticulatedOptions::DEFAULT
    };
    let root = RootJoint::Fixed(Frame { position: pivot, rotation: DQuat::IDENTITY });
    let mut reduced = ArticulatedBody::planar_chain(&lengths, &masses, root, options).unwrap();
    let mut state = reduced.state().clone();
    state.pose.angles[..3].copy_from_slice(&angles);
    reduced.set_state(state).unwrap();

    // The same rods as free bodies, with the reduced model's inertia about
    // each centre (rods of radius 1 % of their length).
    let mut bodies = Vec::new();
    let mut top = pivot.truncate();
    let mut phi = -std::f64::consts::FRAC_PI_2;
    for i in 0..3 {
        phi += angles[i];
        let l = lengths[i];
        let mut rod = Body2::rod(masses[i], l, top + 0.5 * l * dir(phi), phi).unwrap();
        let r = 0.01 * l;
        rod.inertia = masses[i] * (3.0 * r * r + l * l) / 12.0;
        bodies.push(rod);
        top += l * dir(phi);
    }
    let mut pins = vec![Pin2 {
        a: 0,
        local_a: DVec2::new(-0.5 * lengths[0], 0.0),
        b: None,
        local_b: pivot.truncate(),
    }];
    for i in 1..3 {
        pins.push(Pin2 {
            a: i,
            local_a: DVec2::new(-0.5 * lengths[i], 0.0),
            b: Some(i - 1),
            local_b: DVec2::new(0.5 * lengths[i - 1], 0.0),
        });
    }
    let projection = Projection::Rattle { tolerance: 1e-13, max_iterations: 100 };
    let mut maximal =
        PinnedRods::new(bodies, pins, PinnedOptions { gravity: GRAVITY.truncate(), projection })
            .unwrap();

    let tip = |reduced: &ArticulatedBody, maximal: &PinnedRods| {
        let frames = reduced.frames();
        let a = frames[2].point(DVec3::new(0.0, -lengths[2], 0.0));
        let b = maximal.bodies()[2].point(DVec2::new(0.5 * lengths[2], 0.0));
        (a, b)
    };
    let (a, b) = tip(&reduced, &maximal);
    assert!((a.truncate() - b).length() < 1e-12, "the starts differ: {a} {b}");
    let mut worst: f64 = 0.0;
    let mut gap: f64 = 0.0;
    for _ in 0..2000 {
        reduced.step(dt).unwrap();
        let r = maximal.step(dt).unwrap();
        gap = gap.max(r.separation);
        let (a, b) = tip(&reduced, &maximal);
        assert!(a.z.abs() < 1e-12, "the chain left its plane: z = {}", a.z);
        worst = worst.max((a.truncate() - b).length());
    }
    eprintln!("3-rod pendulum over 1 s: tips apart by at most {worst:.2e} m; pin gap {gap:.1e} m");
    assert!(worst < 2e-4, "the formulations disagree by {worst} m");
    assert!(gap < 1e-9, "RATTLE let a pin open by {gap} m");
    assert!(reduced.joint_drift() < 1e-12);
}
