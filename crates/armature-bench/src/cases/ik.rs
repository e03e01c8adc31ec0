//! Inverse kinematics of the 7-joint arm, ours ([`Dls`], damped least
//! squares with Levenberg–Marquardt damping and restarts) against the `k`
//! crate's [`k::JacobianIkSolver`] on the same arm.
//!
//! The arm is [`arms::iiwa14`] (KUKA LBR iiwa 14 R820 kinematics and joint
//! ranges); [`k_arm`] builds the same chain in `k` from our links, and the
//! setup checks that both give the same flange frame (to 1e-9) for random
//! joint vectors. Targets are flange frames (position and orientation) from
//! forward kinematics of random joint vectors within the limits (seeded),
//! so every one is reachable. A solve succeeds when the flange is within
//! 1e-4 m and 1e-3 rad of its target, measured by our forward kinematics
//! on the joint vector each solver returns; `k` also counts as failed when
//! it returns an error (it does when it has not converged, and puts the
//! joints back where they started).
//!
//! * `ik/dls iiwa cold 1000`: 1000 targets (100 quick), every solve from
//!   the same bent home pose ([`arms::iiwa14_home`]); ours with tolerances
//!   1e-4 m / 1e-3 rad, at most 100 iterations per attempt and 8 restarts,
//!   reusing one [`DlsWorkspace`]; `k` with its default settings (1e-3 m,
//!   5e-3 rad, 10 iterations, step multiplier 0.5). ns per solve.
//! * `ik/dls iiwa cold 1000 k-tol`: the same, `k` given our tolerances and
//!   100 iterations (its step multiplier stays 0.5).
//! * `ik/dls iiwa tracking 1000`: targets along a smooth joint-space path
//!   (every joint moves 0.05 rad per step, turning back at its limits),
//!   each solve warm-started from the previous solution; `k` with its
//!   defaults. ns per solve.
//!
//! Success rates and iteration counts go into each case's `measured`.

use crate::harness::{BenchError, Case, Config, Peer};
use armature::anim::ik::{
    arms, Dls, DlsWorkspace, Dof, Frame, Linkage, LinkagePose, SolveOptions, Target,
};
use armature::rng::SplitMix64;
use glam::{DQuat, DVec3};
use k::nalgebra as na;
use k::InverseKinematicsSolver;
use std::cell::RefCell;
use std::hint::black_box;
use std::rc::Rc;

const K: &str = "k 0.32.0";
const POSITION_OK: f64 = 1e-4;
const ROTATION_OK: f64 = 1e-3;

/// The serial hinge chain of `linkage` ending at `point` on link `tip`, as
/// a `k` chain: one rotational node per hinge (its offset and rest rotation
/// as the node's origin, its range as the node's limits) and a fixed node
/// at the tip, whose frame is `k`'s end transform.
///
/// # Errors
/// [`BenchError::Setup`] when a link is not a hinge or not the child of the
/// link before it.
pub fn k_arm(
    linkage: &Linkage,
    tip: usize,
    point: DVec3,
) -> Result<k::SerialChain<f64>, BenchError> {
    let mut nodes: Vec<k::Node<f64>> = Vec::new();
    for (i, l) in linkage.links().iter().enumerate().take(tip + 1) {
        if l.parent != i.checked_sub(1) {
            return Err(BenchError::Setup(format!("ik: link {} is not serial", l.name)));
        }
        let Dof::Hinge { axis, min, max } = l.dof else {
            return Err(BenchError::Setup(format!("ik: link {} is not a hinge", l.name)));
        };
        let rest = l.rest;
        let node: k::Node<f64> = k::NodeBuilder::new()
            .name(&l.name)
            .joint_type(k::JointType::Rotational {
                axis: na::Unit::new_normalize(na::Vector3::new(axis.x, axis.y, axis.z)),
            })
            .translation(na::Translation3::new(l.offset.x, l.offset.y, l.offset.z))
            .rotation(na::UnitQuaternion::from_quaternion(na::Quaternion::new(
                rest.w, rest.x, rest.y, rest.z,
            )))
            .limits(Some(k::joint::Range::new(min, max)))
            .into_node();
        if let Some(prev) = nodes.last() {
            node.set_parent(prev);
        }
        nodes.push(node);
    }
    let flange: k::Node<f64> = k::NodeBuilder::new()
        .name("tip")
        .joint_type(k::JointType::Fixed)
        .translation(na::Translation3::new(point.x, point.y, point.z))
        .into_node();
    flange.set_parent(nodes.last().ok_or_else(|| BenchError::Setup("ik: no links".into()))?);
    Ok(k::SerialChain::from_end(&flange))
}

fn isometry(f: &Frame) -> na::Isometry3<f64> {
    let q = f.rotation;
    na::Isometry3::from_parts(
        na::Translation3::new(f.position.x, f.position.y, f.position.z),
        na::UnitQuaternion::from_quaternion(na::Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

fn random_angles(linkage: &Linkage, rng: &mut SplitMix64) -> Vec<f64> {
    linkage
        .links()
        .iter()
        .map(|l| match l.dof {
            Dof::Hinge { min, max, .. } => rng.f64_in(min, max),
            _ => 0.0,
        })
        .collect()
}

fn pose_of(angles: &[f64]) -> LinkagePose {
    let mut p = LinkagePose::zero(angles.len());
    p.angles.copy_from_slice(angles);
    p
}

fn flange(linkage: &Linkage, angles: &[f64]) -> Frame {
    arms::iiwa14_flange(Target::Position(DVec3::ZERO)).frame(&linkage.frames(&pose_of(angles)))
}

/// Whether the flange at `angles` is within the success tolerances of `t`.
fn success(linkage: &Linkage, angles: &[f64], t: &Frame) -> bool {
    let (p, r) = arms::iiwa14_flange(Target::Frame(*t)).error(&linkage.frames(&pose_of(angles)));
    p < POSITION_OK && r < ROTATION_OK
}

fn options() -> SolveOptions {
    SolveOptions {
        position_tolerance: POSITION_OK,
        rotation_tolerance: ROTATION_OK,
        max_iterations: 100,
        restarts: 8,
        ..SolveOptions::default()
    }
}

/// Our solves of `targets` (warm: each from the last solution; cold: each
/// from `home`) into `out` (7 angles per solve); returns the iterations
/// and restarts.
fn ours_run(
    linkage: &Linkage,
    ws: &mut DlsWorkspace,
    targets: &[Frame],
    home: &LinkagePose,
    warm: bool,
    out: &mut Vec<f64>,
) -> (usize, usize) {
    let solver = Dls::default();
    let opts = options();
    let mut pose = home.clone();
    let (mut iterations, mut restarts) = (0, 0);
    out.clear();
    for t in targets {
        if !warm {
            pose.angles.copy_from_slice(&home.angles);
        }
        let e = [arms::iiwa14_flange(Target::Frame(*t))];
        if let Ok(r) = solver.solve_in(ws, linkage, &e, &mut pose, &opts) {
            iterations += r.iterations;
            restarts += r.restarts;
        }
        out.extend_from_slice(&pose.angles);
    }
    (iterations, restarts)
}

/// `k`'s solves of `targets` into `out` (7 angles per solve); returns how
/// many it called converged.
fn k_run(
    arm: &k::SerialChain<f64>,
    solver: &k::JacobianIkSolver<f64>,
    targets: &[na::Isometry3<f64>],
    home: &[f64],
    warm: bool,
    out: &mut Vec<f64>,
) -> usize {
    arm.set_joint_positions_unchecked(home);
    let mut ok = 0;
    out.clear();
    for t in targets {
        if !warm {
            arm.set_joint_positions_unchecked(home);
        }
        if solver.solve(arm, t).is_ok() {
            ok += 1;
        }
        out.extend_from_slice(&arm.joint_positions());
    }
    ok
}

/// The ik cases; see the [module docs](self).
///
/// # Errors
/// [`BenchError::Setup`] when the arm cannot be built in `k` or the two
/// forward kinematics disagree.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let linkage = arms::iiwa14();
    let arm = k_arm(&linkage, arms::IIWA14_FLANGE_LINK, arms::IIWA14_FLANGE)?;
    let mut rng = SplitMix64::new(0x1C_11A4);
    // Agreement: the flange frame in both, for random joint vectors.
    for _ in 0..100 {
        let q = random_angles(&linkage, &mut rng);
        arm.set_joint_positions(&q)
            .map_err(|e| BenchError::Setup(format!("ik: k refuses a joint vector: {e}")))?;
        let ko = arm.end_transform();
        let ours = flange(&linkage, &q);
        let kp = ko.translation.vector;
        let dp = (DVec3::new(kp.x, kp.y, kp.z) - ours.position).length();
        let kq = ko.rotation.quaternion();
        let kq = DQuat::from_xyzw(kq.i, kq.j, kq.k, kq.w);
        let dr = kq.dot(ours.rotation).abs();
        if dp > 1e-9 || (1.0 - dr) > 1e-12 {
            return Err(BenchError::Setup(format!(
                "ik: forward kinematics disagree with k at {q:?}: {dp} m, |q·q'| = {dr}"
            )));
        }
    }
    let n = if cfg.quick { 100 } else { 1000 };
    let home = arms::iiwa14_home();
    let cold: Vec<Frame> =
        (0..n).map(|_| flange(&linkage, &random_angles(&linkage, &mut rng))).collect();
    // The tracking path: each joint 0.05 rad per step, turning back at its limits.
    let mut q = home.angles.clone();
    let mut dir: Vec<f64> = (0..7).map(|_| if rng.next_f64() < 0.5 { -1.0 } else { 1.0 }).collect();
    let mut path = Vec::with_capacity(n);
    for _ in 0..n {
        path.push(flange(&linkage, &q));
        for (j, l) in linkage.links().iter().enumerate() {
            if let Dof::Hinge { min, max, .. } = l.dof {
                let next = q[j] + 0.05 * dir[j];
                if next < min || next > max {
                    dir[j] = -dir[j];
                }
                q[j] += 0.05 * dir[j];
            }
        }
    }
    let k_default = k::JacobianIkSolver::<f64>::default();
    let k_tol = k::JacobianIkSolver::<f64>::new(POSITION_OK, ROTATION_OK, 0.5, 100);

    let mut out = Vec::new();
    for (name, targets, warm, k_solver, k_label) in [
        (
            "ik/dls iiwa cold 1000",
            &cold,
            false,
            &k_default,
            "k defaults (1e-3 m, 5e-3 rad, 10 iterations)",
        ),
        (
            "ik/dls iiwa cold 1000 k-tol",
            &cold,
            false,
            &k_tol,
            "k with 1e-4 m, 1e-3 rad, 100 iterations",
        ),
        ("ik/dls iiwa tracking 1000", &path, true, &k_default, "k defaults, warm"),
    ] {
        let k_targets: Vec<na::Isometry3<f64>> = targets.iter().map(isometry).collect();
        // Untimed: the success rates.
        let mut ws = DlsWorkspace::new();
        let mut sols = Vec::new();
        let (iterations, restarts) = ours_run(&linkage, &mut ws, targets, &home, warm, &mut sols);
        let ours_ok =
            sols.chunks(7).zip(targets.iter()).filter(|(a, t)| success(&linkage, a, t)).count();
        let violation =
            sols.chunks(7).map(|a| linkage.limit_violation(&pose_of(a))).fold(0.0, f64::max);
        if violation > 0.0 {
            return Err(BenchError::Setup(format!(
                "ik: our solution leaves the limits by {violation}"
            )));
        }
        let k_converged = k_run(&arm, k_solver, &k_targets, &home.angles, warm, &mut sols);
        let k_ok =
            sols.chunks(7).zip(targets.iter()).filter(|(a, t)| success(&linkage, a, t)).count();
        let measured = format!(
            "ours: {ours_ok}/{n} within 1e-4 m and 1e-3 rad ({:.1} %), {:.1} iterations and {:.2} \
             restarts per solve; {K} ({k_label}): {k_ok}/{n} within 1e-4 m and 1e-3 rad ({:.1} %), \
             {k_converged}/{n} converged by its own tolerance",
            100.0 * ours_ok as f64 / n as f64,
            iterations as f64 / n as f64,
            restarts as f64 / n as f64,
            100.0 * k_ok as f64 / n as f64,
        );
        eprintln!("{name}: {measured}");
        let ours_state = Rc::new(RefCell::new((ws, Vec::new())));
        let ours_targets = targets.clone();
        let ours_linkage = linkage.clone();
        let ours_home = home.clone();
        let k_arm_clone = arm.clone();
        let k_solver = k::JacobianIkSolver::new(
            k_solver.allowable_target_distance,
            k_solver.allowable_target_angle,
            k_solver.jacobian_multiplier,
            k_solver.num_max_try,
        );
        let k_home = home.angles.clone();
        let mut k_out = Vec::new();
        out.push(Case {
            name: name.into(),
            note: format!(
                "{n} iiwa 14 flange frame targets, {}; ours Dls::solve_in (reused workspace), \
                 {K} JacobianIkSolver::solve ({k_label}); ns per solve",
                if warm { "tracking, warm start from the last solution" } else { "cold from home" }
            ),
            evals: n,
            ours: Box::new(move || {
                let mut s = ours_state.borrow_mut();
                let (ws, sols) = &mut *s;
                black_box(ours_run(&ours_linkage, ws, &ours_targets, &ours_home, warm, sols));
                black_box(sols.last().copied());
            }),
            peer: Some(Peer {
                name: K,
                batch: Box::new(move || {
                    black_box(k_run(
                        &k_arm_clone,
                        &k_solver,
                        &k_targets,
                        &k_home,
                        warm,
                        &mut k_out,
                    ));
                    black_box(k_out.last().copied());
                }),
            }),
            flops: None,
            measured: Some(measured),
        });
    }
    Ok(out)
}
