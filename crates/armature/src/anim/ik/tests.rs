//! Tests of the linkage model shared by the solvers.

use super::*;
use crate::anim::{humanoid, JointLimit, Pose};
use crate::error::RigError;
use glam::{DQuat, DVec3, Quat};

#[test]
fn forward_kinematics_matches_the_skeleton() {
    let skeleton = humanoid::skeleton();
    let limits = humanoid::limits();
    let linkage = Linkage::from_skeleton(&skeleton, &limits).unwrap();
    let mut pose = Pose::rest(&skeleton);
    for (j, q) in pose.rotations.iter_mut().enumerate() {
        let a = 0.1 + 0.05 * j as f32;
        *q = (*q * Quat::from_euler(glam::EulerRot::XYZ, a, -0.5 * a, 0.3 * a)).normalize();
    }
    let ik = linkage.read_pose(&pose).unwrap();
    // Hinges keep only the twist about their axis: write back, then compare
    // the skeleton's forward kinematics of that pose with the linkage's.
    let mut back = pose.clone();
    linkage.write_pose(&ik, &mut back).unwrap();
    let m = skeleton.model_matrices(&back);
    let f = linkage.frames(&ik);
    for j in 0..skeleton.len() {
        let p = m[j].w_axis.truncate().as_dvec3();
        assert!((p - f[j].position).length() < 1e-5, "joint {j}: {p} vs {}", f[j].position);
    }
    // Ball joints come back exactly.
    let again = linkage.read_pose(&back).unwrap();
    for (j, l) in linkage.links().iter().enumerate() {
        if let Dof::Ball(_) = l.dof {
            assert!(again.rotations[j].angle_between(ik.rotations[j]) < 1e-6, "joint {j}");
        }
        if let Dof::Hinge { .. } = l.dof {
            assert!((again.angles[j] - ik.angles[j]).abs() < 1e-6, "joint {j}");
        }
    }
}

#[test]
fn hinge_chain_in_the_plane() {
    let z = DVec3::Z;
    let links = vec![
        Link::new("a", None, DVec3::ZERO, Dof::hinge(z, -3.0, 3.0).unwrap()),
        Link::new("b", Some(0), DVec3::X, Dof::hinge(z, -3.0, 3.0).unwrap()),
        Link::new("c", Some(1), DVec3::X * 2.0, Dof::Fixed),
    ];
    let base = Frame { position: DVec3::new(0.0, 1.0, 0.0), rotation: DQuat::IDENTITY };
    let linkage = Linkage::new(links, base).unwrap();
    assert_eq!(linkage.coordinate_count(), 2);
    let mut pose = LinkagePose::zero(3);
    pose.angles[0] = std::f64::consts::FRAC_PI_2;
    pose.angles[1] = -std::f64::consts::FRAC_PI_2;
    let f = linkage.frames(&pose);
    assert!((f[1].position - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-15);
    assert!((f[2].position - DVec3::new(2.0, 2.0, 0.0)).length() < 1e-15);
    let e = Effector::new(2, DVec3::X * 0.5, Target::Position(DVec3::new(2.5, 2.0, 0.0)));
    assert!(e.error(&f).0 < 1e-15);
    assert_eq!(linkage.chain(0, 2).unwrap(), vec![0, 1, 2]);
}

#[test]
fn bad_linkages_and_effectors_are_refused() {
    let z = DVec3::Z;
    assert!(matches!(Dof::hinge(z, 1.0, 0.0), Err(RigError::Parameter(_))));
    assert!(matches!(Dof::hinge(DVec3::ZERO, 0.0, 1.0), Err(RigError::Parameter(_))));
    assert!(matches!(Linkage::new(vec![], Frame::IDENTITY), Err(RigError::NoJoints)));
    let bad_parent = vec![
        Link::new("a", Some(1), DVec3::ZERO, Dof::Fixed),
        Link::new("b", None, DVec3::X, Dof::Fixed),
    ];
    assert!(matches!(
        Linkage::new(bad_parent, Frame::IDENTITY),
        Err(RigError::ParentAfterChild { .. })
    ));
    let nan = vec![Link::new("a", None, DVec3::new(f64::NAN, 0.0, 0.0), Dof::Fixed)];
    assert!(matches!(Linkage::new(nan, Frame::IDENTITY), Err(RigError::NotFinite { .. })));
    let two = vec![
        Link::new("a", None, DVec3::ZERO, Dof::Ball(None)),
        Link::new("b", None, DVec3::X, Dof::Ball(None)),
    ];
    let linkage = Linkage::new(two, Frame::IDENTITY).unwrap();
    assert!(matches!(linkage.chain(0, 1), Err(RigError::NotAChain { .. })));
    assert!(matches!(check_effectors(&linkage, &[]), Err(RigError::NoEffectors)));
    let nan_target = Effector::new(1, DVec3::ZERO, Target::Position(DVec3::splat(f64::NAN)));
    assert!(matches!(check_effectors(&linkage, &[nan_target]), Err(RigError::NotFinite { .. })));
    let mut heavy = Effector::new(1, DVec3::ZERO, Target::Position(DVec3::ONE));
    heavy.weight = 0.0;
    assert!(matches!(check_effectors(&linkage, &[heavy]), Err(RigError::Parameter(_))));
    let off = Effector::new(7, DVec3::ZERO, Target::Position(DVec3::ONE));
    assert!(matches!(check_effectors(&linkage, &[off]), Err(RigError::JointIndex { .. })));
}

#[test]
fn clamp_brings_every_joint_inside_its_limit() {
    let skeleton = humanoid::skeleton();
    let limits = humanoid::limits();
    let linkage = Linkage::from_skeleton(&skeleton, &limits).unwrap();
    let mut pose = LinkagePose::zero(linkage.len());
    for j in 0..linkage.len() {
        pose.angles[j] = 4.0 * (j as f64 - 12.0);
        pose.rotations[j] = DQuat::from_euler(glam::EulerRot::XYZ, 2.0, -1.5, 2.5);
    }
    assert!(linkage.limit_violation(&pose) > 0.1);
    assert!(linkage.clamp(&mut pose));
    assert!(linkage.limit_violation(&pose) < 1e-5, "{}", linkage.limit_violation(&pose));
    // Limits: a welded joint stays at rest, whatever the pose says.
    let fixed = limits.iter().position(|l| matches!(l, JointLimit::Fixed));
    if let Some(j) = fixed {
        assert_eq!(linkage.local_rotation(&pose, j), linkage.links()[j].rest);
    }
}
