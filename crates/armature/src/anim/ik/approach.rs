//! Chapter 21's `IKapproach(chain, target)` (Modeling Techniques, Exercise
//! 21.2): one call moves every joint of a chain a small amount toward the
//! target, in proportion to how far the end still is; called once a frame,
//! the chain glides onto the target instead of snapping to it.
//!
//! The step is the damped minimum-norm step of the chain's position
//! Jacobian, `Δθ = rate · Jᵀ (J Jᵀ + μ I)⁻¹ e` with `e` the error from the
//! effector to the target and the damping `μ = |e|² + 10⁻⁹ tr(J Jᵀ)` (the
//! Levenberg–Marquardt choice of Yamashita & Fukushima 2001: it vanishes
//! at a reachable target, so the step becomes Gauss–Newton's, and stays
//! large toward an unreachable one, where it tames the steps of a nearly
//! straight chain; the trace term keeps a planar chain invertible),
//! capped so that no joint turns more than
//! [`ApproachOptions::max_turn`] in one call. Joints pressed against a
//! limit by the step are taken out of the Jacobian first (the active set of
//! a projected gradient method). The step is then tried at its full length
//! and halved until the clamped pose is closer to the target than before
//! (a backtracking line search): a call never makes the distance larger,
//! and whenever the chain is not at a stationary point of the distance
//! (reachable targets, away from limits that block every direction) it
//! makes it strictly smaller. At `rate = 1` near a solution this is Newton's
//! method and the distance falls quadratically; at `rate = r` it falls by
//! about the factor `1 − r` per call.

use super::ccd::{ancestors, clamp_link};
use super::{check_effectors, check_pose, Dof, Effector, Frame, IkReport, Link, Linkage};
use super::{LinkagePose, SolveOptions, Target};
use crate::error::RigError;
use crate::validate;
use glam::{DMat3, DQuat, DVec2, DVec3};

/// How far one [`ik_approach`] call moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproachOptions {
    /// The fraction of the full (Gauss–Newton) step taken per call, in
    /// `(0, 1]`: 1 jumps as far as the linearisation allows, 0.1 glides.
    pub rate: f64,
    /// The most any joint turns in one call (radians, positive): the step
    /// is scaled down as a whole when one joint would turn more.
    pub max_turn: f64,
}

impl Default for ApproachOptions {
    fn default() -> Self {
        Self { rate: 0.5, max_turn: 0.5 }
    }
}

/// What one [`ik_approach`] call did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproachStep {
    /// The effector's distance to the target before the call.
    pub before: f64,
    /// …and after it (equal to `before` when nothing moved).
    pub after: f64,
    /// Whether the pose changed: false when no step shorter than 2⁻⁴⁰ of
    /// the full one brings the effector closer (the target is reached, or
    /// the chain is at the closest point it can find, such as stretched
    /// toward an unreachable target or stopped by its limits).
    pub moved: bool,
    /// The fraction of the capped step accepted by the line search (1, ½,
    /// ¼, …; 0 when nothing moved).
    pub step: f64,
}

/// The distances and the report of an [`approach_until`] run.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachRun {
    /// The distance to the target before the first call, then after each
    /// call (a convergence plot's data).
    pub distances: Vec<f64>,
    /// The final state: iterations are the calls made.
    pub report: IkReport,
}

fn check_options(options: &ApproachOptions) -> Result<(), RigError> {
    if !(options.rate > 0.0 && options.rate <= 1.0) {
        return validate::scalar("approach rate", "in (0, 1]", options.rate);
    }
    validate::positive("approach max_turn", options.max_turn)?;
    Ok(())
}

/// One Jacobian column: which coordinate it moves and how the effector
/// moves per radian.
#[derive(Debug, Clone, Copy)]
struct Column {
    link: usize,
    /// 0 for a hinge; 0, 1, 2 for a ball's world x, y, z axis.
    axis: usize,
    velocity: DVec3,
}

/// Chapter 21's `IKapproach(chain, target)`: one call moves each joint of
/// the chain from the linkage root to `effector.link` a small amount toward
/// `effector.target`, in proportion to the remaining distance (the step
/// and the line search are under *Method* below). Only the target
/// position is used (a [`Target::Frame`]'s orientation is ignored). Joint
/// limits hold after every call: hinge angles are clamped exactly, balls
/// projected with [`Linkage::clamp`]'s rule.
///
/// # Method
///
/// The step is the damped minimum-norm step of the chain's position
/// Jacobian, `Δθ = rate · Jᵀ (J Jᵀ + μ I)⁻¹ e` with `e` the error from the
/// effector to the target and the damping `μ = |e|² + 10⁻⁹ tr(J Jᵀ)` (the
/// Levenberg–Marquardt choice of Yamashita & Fukushima 2001: it vanishes
/// at a reachable target, so the step becomes Gauss–Newton's, and stays
/// large toward an unreachable one, where it tames the steps of a nearly
/// straight chain; the trace term keeps a planar chain invertible),
/// capped so that no joint turns more than
/// [`ApproachOptions::max_turn`] in one call. Joints pressed against a
/// limit by the step are taken out of the Jacobian first (the active set of
/// a projected gradient method). The step is then tried at its full length
/// and halved until the clamped pose is closer to the target than before
/// (a backtracking line search): a call never makes the distance larger,
/// and whenever the chain is not at a stationary point of the distance
/// (reachable targets, away from limits that block every direction) it
/// makes it strictly smaller. At `rate = 1` near a solution this is Newton's
/// method and the distance falls quadratically; at `rate = r` it falls by
/// about the factor `1 − r` per call.
///
/// # Errors
/// The errors of [`check_effectors`] and [`check_pose`];
/// [`RigError::Parameter`] for a rate outside `(0, 1]` or a `max_turn` that
/// is not positive. An unreachable target is not an error: the calls
/// stretch the chain toward it and then report `moved: false`.
pub fn ik_approach(
    linkage: &Linkage,
    effector: &Effector,
    pose: &mut LinkagePose,
    options: &ApproachOptions,
) -> Result<ApproachStep, RigError> {
    check_effectors(linkage, std::slice::from_ref(effector))?;
    check_pose(linkage, pose)?;
    check_options(options)?;
    let chain = ancestors(linkage, effector.link);
    Ok(approach_step(linkage, effector, &chain, pose, options))
}

fn distance(linkage: &Linkage, effector: &Effector, pose: &LinkagePose) -> f64 {
    let frames = linkage.frames(pose);
    (effector.target.position() - effector.frame(&frames).position).length()
}

fn approach_step(
    linkage: &Linkage,
    effector: &Effector,
    chain: &[usize],
    pose: &mut LinkagePose,
    options: &ApproachOptions,
) -> ApproachStep {
    let frames = linkage.frames(pose);
    let p = effector.frame(&frames).position;
    let error = effector.target.position() - p;
    let before = error.length();
    let still = ApproachStep { before, after: before, moved: false, step: 0.0 };
    if before == 0.0 {
        return still;
    }
    let mut columns = Vec::with_capacity(3 * chain.len());
    for &i in chain {
        let f = frames[i];
        let r = p - f.position;
        match linkage.links()[i].dof {
            Dof::Fixed => {}
            Dof::Hinge { axis, min, max } => {
                let velocity = (f.rotation * axis).cross(r);
                let g = velocity.dot(error);
                let a = pose.angles[i];
                // Active set: a joint at its limit that the step would push
                // further out does not take part.
                if (a >= max && g > 0.0) || (a <= min && g < 0.0) {
                    continue;
                }
                columns.push(Column { link: i, axis: 0, velocity });
            }
            Dof::Ball(_) => {
                for (k, w) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                    columns.push(Column { link: i, axis: k, velocity: w.cross(r) });
                }
            }
        }
    }
    let mut jjt = DMat3::ZERO;
    for c in &columns {
        let v = c.velocity;
        jjt += DMat3::from_cols(v * v.x, v * v.y, v * v.z);
    }
    let trace = jjt.x_axis.x + jjt.y_axis.y + jjt.z_axis.z;
    if !(trace > 0.0) {
        return still;
    }
    let damping = before * before + 1e-9 * trace;
    let y = (jjt + DMat3::from_diagonal(DVec3::splat(damping))).inverse() * error;
    let mut deltas: Vec<f64> = columns.iter().map(|c| options.rate * c.velocity.dot(y)).collect();
    let largest = deltas.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    if !(largest > 0.0) || !largest.is_finite() {
        return still;
    }
    if largest > options.max_turn {
        let s = options.max_turn / largest;
        for d in &mut deltas {
            *d *= s;
        }
    }
    let mut trial = pose.clone();
    let mut s = 1.0;
    for _ in 0..=40 {
        trial.clone_from(pose);
        apply(linkage, &frames, &columns, &deltas, s, &mut trial);
        let after = distance(linkage, effector, &trial);
        if after < before {
            *pose = trial;
            return ApproachStep { before, after, moved: true, step: s };
        }
        s *= 0.5;
    }
    still
}

/// The pose moved by `s · deltas` along the columns, then clamped.
fn apply(
    linkage: &Linkage,
    frames: &[Frame],
    columns: &[Column],
    deltas: &[f64],
    s: f64,
    pose: &mut LinkagePose,
) {
    let mut k = 0;
    while k < columns.len() {
        let i = columns[k].link;
        match linkage.links()[i].dof {
            Dof::Hinge { .. } => {
                pose.angles[i] += s * deltas[k];
                k += 1;
            }
            Dof::Ball(_) => {
                let mut w = DVec3::ZERO;
                while k < columns.len() && columns[k].link == i {
                    w[columns[k].axis] = s * deltas[k];
                    k += 1;
                }
                let r = pose.rotations[i];
                // The joint frame before the ball's own rotation.
                let m = frames[i].rotation * r.conjugate();
                let turn = DQuat::from_scaled_axis(w);
                pose.rotations[i] = (m.conjugate() * turn * m * r).normalize();
            }
            Dof::Fixed => k += 1,
        }
        clamp_link(linkage, pose, i);
    }
}

/// Call [`ik_approach`] until the effector is within
/// `solve.position_tolerance` of its target, a call no longer moves the
/// chain, or `solve.max_iterations` calls have been made; the distances
/// after every call and the [`IkReport`] of the result (iterations: the
/// calls made; restarts are not used). For a [`Target::Frame`] the report
/// also measures the orientation the approach does not try to reach.
///
/// # Errors
/// As [`ik_approach`].
pub fn approach_until(
    linkage: &Linkage,
    effector: &Effector,
    pose: &mut LinkagePose,
    approach: &ApproachOptions,
    solve: &SolveOptions,
) -> Result<ApproachRun, RigError> {
    check_effectors(linkage, std::slice::from_ref(effector))?;
    check_pose(linkage, pose)?;
    check_options(approach)?;
    let chain = ancestors(linkage, effector.link);
    let mut distances = vec![distance(linkage, effector, pose)];
    let mut calls = 0;
    while calls < solve.max_iterations && distances[calls] > solve.position_tolerance {
        let step = approach_step(linkage, effector, &chain, pose, approach);
        calls += 1;
        distances.push(step.after);
        if !step.moved {
            break;
        }
    }
    let report = IkReport::measure(linkage, std::slice::from_ref(effector), pose, solve, calls, 0);
    Ok(ApproachRun { distances, report })
}

/// A 2-D chain for readers of the chapter: bones of given lengths joined
/// by hinges about `z`, the first at the origin, all along `x` at zero
/// angles, every angle limited to the same range; the fingertip is the end
/// of the last bone. It is an ordinary [`Linkage`] underneath (its link `k`
/// turns by `pose.angles[k]`), so every solver works on it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarChain {
    linkage: Linkage,
    lengths: Vec<f64>,
}

impl PlanarChain {
    /// Bones of `lengths`, each hinge turning in `[min, max]` (radians).
    ///
    /// # Errors
    /// [`RigError::Parameter`] for no bones, a length that is not positive
    /// and finite, or a bad range (as [`Dof::hinge`]); the errors of
    /// [`Linkage::new`] (too many bones).
    pub fn new(lengths: &[f64], min: f64, max: f64) -> Result<Self, RigError> {
        if lengths.is_empty() {
            return validate::scalar("planar chain bones", "at least one", 0.0);
        }
        for &l in lengths {
            validate::positive("planar chain bone length", l)?;
            validate::finite("planar chain bone length", l)?;
        }
        let dof = Dof::hinge(DVec3::Z, min, max)?;
        let links = (0..lengths.len())
            .map(|k| {
                let offset = if k == 0 { DVec3::ZERO } else { DVec3::X * lengths[k - 1] };
                Link::new(format!("bone {k}"), k.checked_sub(1), offset, dof)
            })
            .collect();
        let linkage = Linkage::new(links, Frame::IDENTITY)?;
        Ok(Self { linkage, lengths: lengths.to_vec() })
    }

    /// The linkage (one z hinge per bone).
    #[must_use]
    pub fn linkage(&self) -> &Linkage {
        &self.linkage
    }

    /// The sum of the bone lengths: targets farther from the origin are
    /// out of reach.
    #[must_use]
    pub fn reach(&self) -> f64 {
        self.lengths.iter().sum()
    }

    /// The fingertip effector reaching for `(x, y)` in the plane.
    #[must_use]
    pub fn effector(&self, target: DVec2) -> Effector {
        let n = self.lengths.len();
        Effector::new(n - 1, DVec3::X * self.lengths[n - 1], Target::Position(target.extend(0.0)))
    }

    /// The joints and the fingertip in the plane, base first (for drawing).
    ///
    /// # Errors
    /// [`RigError::Count`] for a pose that does not fit the chain.
    pub fn points(&self, pose: &LinkagePose) -> Result<Vec<DVec2>, RigError> {
        check_pose(&self.linkage, pose)?;
        let frames = self.linkage.frames(pose);
        let mut out: Vec<DVec2> = frames.iter().map(|f| f.position.truncate()).collect();
        let e = self.effector(DVec2::ZERO);
        out.push(e.frame(&frames).position.truncate());
        Ok(out)
    }
}
