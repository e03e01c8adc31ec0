//! Cyclic coordinate descent (Wang & Chen 1991; Welman 1993): turn one
//! joint at a time, from the last link of the chain back to its root, so
//! that the joint-to-effector direction points at the target.
//!
//! A hinge turns about its axis only: both directions are projected onto
//! the plane normal to the axis and the angle between them is added to the
//! hinge's angle, then clamped to its range. A ball turns by the shortest
//! rotation taking the one direction onto the other, then is projected
//! into its [`crate::anim::BallSocket`] if it has one. Each turn is applied
//! to the effector's position at once, so one sweep costs one forward
//! kinematics pass. CCD needs no bone directions, so coincident joints (a
//! zero-length bone, such as three hinges at one point) are fine; a joint
//! on which the effector or the target sits is skipped for that turn.

use super::{check_effectors, check_pose, Dof, Effector, Frame, IkReport, Linkage, LinkagePose};
use super::{SolveOptions, Solver};
use crate::error::RigError;
use crate::rng::SplitMix64;
use glam::{DQuat, DVec3};

/// The links from the root down to `link`, root first.
pub(super) fn ancestors(linkage: &Linkage, link: usize) -> Vec<usize> {
    let mut out = vec![link];
    let mut j = link;
    while let Some(p) = linkage.links()[j].parent {
        out.push(p);
        j = p;
    }
    out.reverse();
    out
}

/// Link `i`'s coordinates clamped into its limit, by the rule of
/// [`Linkage::clamp`].
pub(super) fn clamp_link(linkage: &Linkage, pose: &mut LinkagePose, i: usize) {
    match linkage.links()[i].dof {
        Dof::Fixed => {}
        Dof::Hinge { min, max, .. } => pose.angles[i] = pose.angles[i].clamp(min, max),
        Dof::Ball(None) => pose.rotations[i] = pose.rotations[i].normalize(),
        Dof::Ball(Some(b)) => {
            let q = pose.rotations[i].normalize();
            if b.allows(q.as_quat(), 1e-6) {
                pose.rotations[i] = q;
            } else {
                let p = b.project(q.as_quat()).as_dquat().normalize();
                pose.rotations[i] = if p.dot(q) < 0.0 { -p } else { p };
            }
        }
    }
}

/// Below this length (metres) a joint-to-effector or joint-to-target
/// direction is taken as undefined and the joint is skipped for the turn.
const TINY: f64 = 1e-12;

/// Cyclic coordinate descent (Wang & Chen 1991, Welman 1993); the turns
/// are under *Method* below.
///
/// One iteration is one sweep per effector, in the order given, over the
/// links from the root to the effector's link, last link first (several
/// effectors are served one after another, so they compete where their
/// chains share links). Only target positions are used: for a
/// [`super::Target::Frame`] the orientation is not aligned, and the report
/// ([`IkReport::measure`]) says how far it is off, so such a target is
/// reached only if the orientation happens to fit. An attempt stops when
/// the report says reached, after `options.max_iterations` sweeps, when a
/// sweep no longer changes the largest position error, or when 20 sweeps
/// have not brought it below 95 % of what it was (stalled: CCD with limits
/// can curl the chain's end against them); up to `options.restarts`
/// further attempts then start from the best pose so far, perturbed
/// (seeded by `options.seed`), and the best pose found is kept. An
/// unreachable target leaves the chain stretched toward it,
/// `reached: false`.
///
/// # Method
///
/// A hinge turns about its axis only: both directions are projected onto
/// the plane normal to the axis and the angle between them is added to the
/// hinge's angle, then clamped to its range. A ball turns by the shortest
/// rotation taking the one direction onto the other, then is projected
/// into its [`crate::anim::BallSocket`] if it has one. Each turn is applied
/// to the effector's position at once, so one sweep costs one forward
/// kinematics pass. CCD needs no bone directions, so coincident joints (a
/// zero-length bone, such as three hinges at one point) are fine; a joint
/// on which the effector or the target sits is skipped for that turn.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Ccd;

impl Ccd {
    /// One sweep over the chain of `effector`.
    fn sweep(
        linkage: &Linkage,
        effector: &Effector,
        chain: &[usize],
        pose: &mut LinkagePose,
        frames: &mut Vec<Frame>,
    ) {
        linkage.frames_into(pose, frames);
        let mut p = effector.frame(frames).position;
        let t = effector.target.position();
        for &i in chain.iter().rev() {
            let f = frames[i];
            let o = f.position;
            match linkage.links()[i].dof {
                Dof::Fixed => {}
                Dof::Hinge { axis, .. } => {
                    let a = f.rotation * axis;
                    let u = p - o;
                    let v = t - o;
                    let u = u - a * a.dot(u);
                    let v = v - a * a.dot(v);
                    if u.length() < TINY || v.length() < TINY {
                        continue;
                    }
                    let phi = a.dot(u.cross(v)).atan2(u.dot(v));
                    let old = pose.angles[i];
                    pose.angles[i] = old + phi;
                    clamp_link(linkage, pose, i);
                    let turn = DQuat::from_axis_angle(a, pose.angles[i] - old);
                    p = o + turn * (p - o);
                }
                Dof::Ball(_) => {
                    let u = p - o;
                    let v = t - o;
                    if u.length() < TINY || v.length() < TINY {
                        continue;
                    }
                    let q = DQuat::from_rotation_arc(u.normalize(), v.normalize());
                    let r = pose.rotations[i];
                    let m = f.rotation * r.conjugate();
                    pose.rotations[i] = (m.conjugate() * q * m * r).normalize();
                    clamp_link(linkage, pose, i);
                    let actual =
                        (m * pose.rotations[i] * r.conjugate() * m.conjugate()).normalize();
                    p = o + actual * (p - o);
                }
            }
        }
    }
}

/// Sweeps an attempt makes between stall checks, and the improvement of
/// the largest position error over that many sweeps below which the
/// attempt counts as stalled: the error must shrink to 95 % of what it
/// was `STALL_WINDOW` sweeps before.
const STALL_WINDOW: usize = 20;
const STALL_RATIO: f64 = 0.95;

/// Run `iterate` (one iteration of a solver, in place) in attempts of at
/// most `options.max_iterations` iterations; an attempt ends when the
/// report says reached, when an iteration leaves the error unchanged, or
/// when it has stalled (see [`STALL_WINDOW`]; not checked when a target is
/// out of reach, whose error only tends to a floor). Up to
/// `options.restarts` further attempts (none for a target out of reach) start from the best pose so far with every coordinate
/// perturbed (hinges by up to a quarter of their range, balls by up to 0.5
/// rad, then clamped; seeded by `options.seed`). The pose left is the best
/// found; the report counts the iterations of all attempts.
pub(super) fn attempts(
    linkage: &Linkage,
    effectors: &[Effector],
    pose: &mut LinkagePose,
    options: &SolveOptions,
    mut iterate: impl FnMut(&mut LinkagePose),
) -> IkReport {
    // Beyond reach the error only tends to its floor: no stall, no restart.
    let reachable = effectors.iter().all(|e| within_reach(linkage, e));
    let restarts = if reachable { options.restarts } else { 0 };
    let mut frames = Vec::with_capacity(linkage.len());
    let mut report = IkReport::measure_into(linkage, effectors, pose, options, &mut frames, 0, 0);
    let mut best = pose.clone();
    let mut best_report = report;
    let mut rng = SplitMix64::new(options.seed);
    let mut total = 0;
    for attempt in 0..=restarts {
        if attempt > 0 {
            pose.clone_from(&best);
            perturb(linkage, pose, &mut rng);
            report = IkReport::measure_into(
                linkage,
                effectors,
                pose,
                options,
                &mut frames,
                total,
                attempt,
            );
        }
        let mut history = vec![report.position_error];
        let mut iterations = 0;
        while !report.reached && iterations < options.max_iterations {
            iterate(pose);
            iterations += 1;
            total += 1;
            let before = report.position_error;
            report = IkReport::measure_into(
                linkage,
                effectors,
                pose,
                options,
                &mut frames,
                total,
                attempt,
            );
            history.push(report.position_error);
            if report.position_error == before {
                break;
            }
            if reachable
                && iterations >= STALL_WINDOW
                && report.position_error > STALL_RATIO * history[iterations - STALL_WINDOW]
            {
                break;
            }
        }
        if report.position_error < best_report.position_error || report.reached {
            best.clone_from(pose);
            best_report = report;
        }
        if best_report.reached {
            break;
        }
    }
    pose.clone_from(&best);
    IkReport { iterations: total, ..best_report }
}

/// Whether the effector's target is no farther from its chain's root joint
/// (which no coordinate moves) than the bones' total length.
fn within_reach(linkage: &Linkage, e: &Effector) -> bool {
    let chain = ancestors(linkage, e.link);
    let links = linkage.links();
    let root = linkage.base().point(links[chain[0]].offset);
    let reach: f64 =
        chain[1..].iter().map(|&i| links[i].offset.length()).sum::<f64>() + e.point.length();
    (e.target.position() - root).length() <= reach
}

fn perturb(linkage: &Linkage, pose: &mut LinkagePose, rng: &mut SplitMix64) {
    for (i, l) in linkage.links().iter().enumerate() {
        match l.dof {
            Dof::Fixed => {}
            Dof::Hinge { min, max, .. } => {
                let half = 0.25 * (max - min).min(2.0 * std::f64::consts::PI);
                pose.angles[i] += rng.f64_in(-half, half);
            }
            Dof::Ball(_) => {
                let axis =
                    DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0))
                        .normalize_or(DVec3::Y);
                pose.rotations[i] =
                    DQuat::from_axis_angle(axis, rng.f64_in(0.0, 0.5)) * pose.rotations[i];
            }
        }
        clamp_link(linkage, pose, i);
    }
}

impl Solver for Ccd {
    fn solve(
        &self,
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &mut LinkagePose,
        options: &SolveOptions,
    ) -> Result<IkReport, RigError> {
        check_effectors(linkage, effectors)?;
        check_pose(linkage, pose)?;
        let chains: Vec<Vec<usize>> =
            effectors.iter().map(|e| ancestors(linkage, e.link)).collect();
        let mut frames = Vec::with_capacity(linkage.len());
        Ok(attempts(linkage, effectors, pose, options, |pose| {
            for (e, chain) in effectors.iter().zip(&chains) {
                Self::sweep(linkage, e, chain, pose, &mut frames);
            }
        }))
    }
}
