//! Motion paths for two bones (Chapter 21, Modeling Techniques, Figures
//! 21.10–21.12: the direct solution jumps to the answer, interpolating the
//! joint angles towards it can swing the arm a long way round, while a
//! motion path moves the effector along a chosen route, solving at each
//! step from the pose before).
//!
//! The effector walks a straight line or any curve `c(t)`, `t ∈ [0, 1]`, in
//! steps of a chosen chord length; each step is the analytic two-bone
//! solve from the previous pose with minimal motion, so the elbow never
//! switches branch. A point out of reach, or a joint limit that forbids it,
//! stops the walk with a report of where; the steps up to there are kept.
//! [`joint_space_route_2d`] is the wasteful alternative for comparison and
//! [`wasted_motion`] measures any route.
//!
//! A [`crate::curve::NurbsCurve3`] `c` with domain `[a, b]` walks as
//! `|t| c.point(a + t * (b - a))`.

use super::two_bone::{wrap, Angles2, Reach, TwoBoneChain, TwoBoneOptions};
use crate::error::RigError;
use crate::validate;
use glam::{DQuat, DVec2, DVec3};

/// The most steps a path may take.
pub const MAX_PATH_STEPS: usize = 1_000_000;

/// How a path is walked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathOptions {
    /// The chord length between consecutive effector positions (positive).
    pub step: f64,
    /// The most steps, at most [`MAX_PATH_STEPS`].
    pub max_steps: usize,
}

impl Default for PathOptions {
    /// Steps of 1 cm, at most 100 000 of them.
    fn default() -> Self {
        Self { step: 0.01, max_steps: 100_000 }
    }
}

/// Joint ranges of a planar chain (radians): the first bone's absolute
/// angle and the elbow's signed bend ([`Angles2`]); `None`: free.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Limits2 {
    /// `(min, max)` of [`Angles2::shoulder`].
    pub shoulder: Option<(f64, f64)>,
    /// `(min, max)` of [`Angles2::elbow`].
    pub elbow: Option<(f64, f64)>,
}

impl Limits2 {
    /// Whether `a` lies inside both ranges.
    #[must_use]
    pub fn allows(&self, a: &Angles2) -> bool {
        let inside = |r: Option<(f64, f64)>, x: f64| r.is_none_or(|(lo, hi)| x >= lo && x <= hi);
        inside(self.shoulder, a.shoulder) && inside(self.elbow, a.elbow)
    }

    fn check(&self) -> Result<(), RigError> {
        for (name, r) in [("shoulder range", self.shoulder), ("elbow range", self.elbow)] {
            if let Some((lo, hi)) = r {
                validate::finite(name, lo)?;
                validate::finite(name, hi)?;
                if lo > hi {
                    return validate::scalar(name, "a range with min ≤ max", hi);
                }
            }
        }
        Ok(())
    }
}

/// Why a path stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathStop {
    /// It reached the end of the path.
    Completed,
    /// The next point is out of the chain's reach (the case says how).
    OutOfReach(Reach),
    /// A joint limit forbids the next point on the current branch.
    JointLimit,
    /// The step cap was hit before the end.
    StepCap,
}

/// How far a path got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathReport {
    /// The whole path was walked.
    pub completed: bool,
    /// Steps taken (poses kept).
    pub steps: usize,
    /// Why it stopped.
    pub stop: PathStop,
    /// The index the first refused point would have had, if one was refused.
    pub failed_step: Option<usize>,
    /// Its curve parameter.
    pub failed_parameter: Option<f64>,
    /// The refused point.
    pub failed_point: Option<DVec3>,
}

/// One pose of a planar path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathStep2 {
    /// The curve parameter.
    pub parameter: f64,
    /// The joint angles.
    pub angles: Angles2,
    /// The elbow.
    pub elbow: DVec2,
    /// The tip (on the path).
    pub tip: DVec2,
}

/// One pose of a 3-D path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathStep3 {
    /// The curve parameter.
    pub parameter: f64,
    /// The elbow.
    pub elbow: DVec3,
    /// The tip (on the path).
    pub tip: DVec3,
    /// The first bone's world rotation from the previous pose (shortest arc).
    pub first: DQuat,
    /// The second bone's further rotation from the previous pose, after
    /// `first` (see [`super::Solution3::second`]).
    pub second: DQuat,
    /// The elbow's bend (0 = straight), radians.
    pub bend: f64,
}

/// A walked planar path.
#[derive(Debug, Clone, PartialEq)]
pub struct Path2 {
    /// The poses, one per step, the first at the path's start.
    pub steps: Vec<PathStep2>,
    /// How far it got.
    pub report: PathReport,
}

/// A walked 3-D path.
#[derive(Debug, Clone, PartialEq)]
pub struct Path3 {
    /// The poses, one per step, the first at the path's start.
    pub steps: Vec<PathStep3>,
    /// How far it got.
    pub report: PathReport,
}

fn check_options(o: &PathOptions) -> Result<(), RigError> {
    validate::positive("path step", o.step)?;
    validate::count_in("path max steps", "in 1..=1000000", o.max_steps, 1..=MAX_PATH_STEPS)?;
    Ok(())
}

fn point(curve: &impl Fn(f64) -> DVec3, t: f64) -> Result<DVec3, RigError> {
    let p = curve(t);
    if p.is_finite() {
        Ok(p)
    } else {
        Err(RigError::NotFinite {
            field: format!("path point at t = {t}"),
            value: p.to_array().iter().map(|&x| x as f32).collect(),
        })
    }
}

/// Refuse a path whose estimated length (64 chords) needs more steps than
/// allowed.
fn check_length(curve: &impl Fn(f64) -> DVec3, o: &PathOptions) -> Result<(), RigError> {
    let mut length = 0.0;
    let mut prev = point(curve, 0.0)?;
    for k in 1..=64 {
        let p = point(curve, f64::from(k) / 64.0)?;
        length += (p - prev).length();
        prev = p;
    }
    let needed = (length / o.step).ceil();
    if needed > o.max_steps as f64 {
        return validate::count(
            "path steps needed",
            "at most the path's max steps",
            needed.min(usize::MAX as f64) as usize,
        );
    }
    Ok(())
}

/// The next parameter after `t` (at `p`): the end if it is within a step,
/// else a parameter whose point is `step` from `p` (by bisection, to
/// `1e-12` of a step).
fn next(
    curve: &impl Fn(f64) -> DVec3,
    t: f64,
    p: DVec3,
    step: f64,
    guess: f64,
) -> Result<(f64, DVec3), RigError> {
    let end = point(curve, 1.0)?;
    if (end - p).length() <= step {
        return Ok((1.0, end));
    }
    let (mut lo, mut hi) = (t, (t + guess).min(1.0));
    loop {
        let q = point(curve, hi)?;
        if (q - p).length() >= step || hi >= 1.0 {
            break;
        }
        lo = hi;
        hi = (t + 2.0 * (hi - t)).min(1.0);
    }
    let mut best = (hi, point(curve, hi)?);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        let q = point(curve, mid)?;
        let c = (q - p).length();
        best = (mid, q);
        if (c - step).abs() <= 1e-12 * step || mid <= lo || mid >= hi {
            break;
        }
        if c < step {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(best)
}

/// Walk `curve` with steps from `start` and a solve for each point;
/// `solve(k, t, point)` returns `Ok(None)` to go on or `Ok(Some(stop))`.
fn walk(
    curve: &impl Fn(f64) -> DVec3,
    options: &PathOptions,
    mut solve: impl FnMut(usize, f64, DVec3) -> Result<Option<PathStop>, RigError>,
) -> Result<PathReport, RigError> {
    check_options(options)?;
    check_length(curve, options)?;
    let (mut t, mut p) = (0.0, point(curve, 0.0)?);
    let mut guess = 1.0 / 64.0;
    let mut k = 0;
    loop {
        if let Some(stop) = solve(k, t, p)? {
            return Ok(PathReport {
                completed: false,
                steps: k,
                stop,
                failed_step: Some(k),
                failed_parameter: Some(t),
                failed_point: Some(p),
            });
        }
        k += 1;
        if t >= 1.0 {
            return Ok(PathReport {
                completed: true,
                steps: k,
                stop: PathStop::Completed,
                failed_step: None,
                failed_parameter: None,
                failed_point: None,
            });
        }
        if k >= options.max_steps {
            return Ok(PathReport {
                completed: false,
                steps: k,
                stop: PathStop::StepCap,
                failed_step: None,
                failed_parameter: Some(t),
                failed_point: None,
            });
        }
        let (nt, np) = next(curve, t, p, options.step, guess)?;
        guess = (nt - t).max(1e-12);
        t = nt;
        p = np;
    }
}

/// Walk the planar chain rooted at `root`, starting at angles `start`, with
/// its tip along `curve(t)`, `t ∈ [0, 1]` (the plane is `z = 0` of the
/// closure's points; `z` is ignored). Each step is the minimal-motion
/// solve from the step before; it stops where a point is out of reach or
/// the chosen solution leaves `limits`.
///
/// # Errors
/// [`RigError::Parameter`] for a step that is not positive, a step cap
/// past [`MAX_PATH_STEPS`] or a path needing more steps than the cap, a
/// bad range in `limits`; [`RigError::NotFinite`] for a curve point, root
/// or angle that is not a number.
pub fn motion_path_2d(
    chain: &TwoBoneChain,
    root: DVec2,
    start: Angles2,
    curve: impl Fn(f64) -> DVec2,
    limits: &Limits2,
    options: &PathOptions,
) -> Result<Path2, RigError> {
    limits.check()?;
    let c3 = |t: f64| curve(t).extend(0.0);
    let mut current = start;
    let mut steps = Vec::new();
    let report = walk(&c3, options, |_, t, p| {
        let s = chain.solve_2d(root, current, p.truncate(), None, 0.0)?;
        if s.report.case != Reach::Exact {
            return Ok(Some(PathStop::OutOfReach(s.report.case)));
        }
        if !limits.allows(&s.angles) {
            return Ok(Some(PathStop::JointLimit));
        }
        current = s.angles;
        steps.push(PathStep2 { parameter: t, angles: s.angles, elbow: s.elbow, tip: s.tip });
        Ok(None)
    })?;
    Ok(Path2 { steps, report })
}

/// [`motion_path_2d`] along the straight line from the current tip to
/// `target`.
///
/// # Errors
/// Those of [`motion_path_2d`].
pub fn straight_path_2d(
    chain: &TwoBoneChain,
    root: DVec2,
    start: Angles2,
    target: DVec2,
    limits: &Limits2,
    options: &PathOptions,
) -> Result<Path2, RigError> {
    let (_, from) = start.positions(chain, root);
    motion_path_2d(chain, root, start, |t| from.lerp(target, t), limits, options)
}

/// Walk the 3-D chain rooted at `root` with its elbow and tip now at
/// `elbow`, `tip` along `curve(t)`, `t ∈ [0, 1]`: each step is
/// [`TwoBoneChain::solve_3d`] from the pose before (minimal motion unless
/// `two_bone.pole` is given; `two_bone.bend` is the elbow's range, a point
/// it forbids stops the walk as [`PathStop::JointLimit`]). Softness is not
/// used.
///
/// # Errors
/// Those of [`motion_path_2d`] and [`TwoBoneChain::solve_3d`].
pub fn motion_path_3d(
    chain: &TwoBoneChain,
    root: DVec3,
    elbow: DVec3,
    tip: DVec3,
    curve: impl Fn(f64) -> DVec3,
    two_bone: &TwoBoneOptions,
    options: &PathOptions,
) -> Result<Path3, RigError> {
    let opts = TwoBoneOptions { softness: 0.0, ..*two_bone };
    let (mut e, mut p) = (elbow, tip);
    let mut steps = Vec::new();
    let report = walk(&curve, options, |_, t, target| {
        let s = chain.solve_3d(root, e, p, target, &opts)?;
        match s.report.case {
            Reach::Exact => {}
            Reach::Limited => return Ok(Some(PathStop::JointLimit)),
            other => return Ok(Some(PathStop::OutOfReach(other))),
        }
        e = s.elbow;
        p = s.tip;
        let cos = ((s.elbow - root) / chain.l1()).dot((s.tip - s.elbow) / chain.l2());
        steps.push(PathStep3 {
            parameter: t,
            elbow: s.elbow,
            tip: s.tip,
            first: s.first,
            second: s.second,
            bend: cos.clamp(-1.0, 1.0).acos(),
        });
        Ok(None)
    })?;
    Ok(Path3 { steps, report })
}

/// [`motion_path_3d`] along the straight line from `tip` to `target`.
///
/// # Errors
/// Those of [`motion_path_3d`].
pub fn straight_path_3d(
    chain: &TwoBoneChain,
    root: DVec3,
    elbow: DVec3,
    tip: DVec3,
    target: DVec3,
    two_bone: &TwoBoneOptions,
    options: &PathOptions,
) -> Result<Path3, RigError> {
    motion_path_3d(chain, root, elbow, tip, |t| tip.lerp(target, t), two_bone, options)
}

/// The wasteful route of Figure 21.11: the joint angles interpolated
/// linearly (each by its wrapped difference) from `start` to the solution
/// for `target` on the *other* branch than minimal motion picks, in
/// `steps` equal steps (`steps + 1` poses). The elbow swings across.
///
/// # Errors
/// Those of [`TwoBoneChain::solve_2d`]; [`RigError::Parameter`] for 0
/// steps or more than [`MAX_PATH_STEPS`].
pub fn joint_space_route_2d(
    chain: &TwoBoneChain,
    root: DVec2,
    start: Angles2,
    target: DVec2,
    steps: usize,
) -> Result<Vec<PathStep2>, RigError> {
    validate::count_in("route steps", "in 1..=1000000", steps, 1..=MAX_PATH_STEPS)?;
    let s = chain.solve_2d(root, start, target, None, 0.0)?;
    let far = s.solutions[1 - s.chosen];
    let ds = wrap(far.shoulder - start.shoulder);
    let de = wrap(far.elbow - start.elbow);
    Ok((0..=steps)
        .map(|k| {
            let f = k as f64 / steps as f64;
            let angles = Angles2::new(start.shoulder + f * ds, start.elbow + f * de);
            let (elbow, tip) = angles.positions(chain, root);
            PathStep2 { parameter: f, angles, elbow, tip }
        })
        .collect())
}

/// How much a route moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionCost {
    /// Total joint-angle travel: `Σ |Δshoulder| + |Δelbow|` (radians).
    pub joint_travel: f64,
    /// The effector's path length.
    pub effector_length: f64,
    /// The straight distance from the first tip to the last.
    pub straight: f64,
}

impl MotionCost {
    /// Effector path length over the straight distance (1 = no waste;
    /// infinite for a route that returns to its start).
    #[must_use]
    pub fn ratio(&self) -> f64 {
        self.effector_length / self.straight
    }
}

/// The wasted motion of a planar route: joint travel, effector path length
/// and the straight distance it could have taken.
#[must_use]
pub fn wasted_motion(route: &[PathStep2]) -> MotionCost {
    let mut cost = MotionCost { joint_travel: 0.0, effector_length: 0.0, straight: 0.0 };
    for w in route.windows(2) {
        let (a, b) = (w[0], w[1]);
        cost.joint_travel +=
            (b.angles.shoulder - a.angles.shoulder).abs() + (b.angles.elbow - a.angles.elbow).abs();
        cost.effector_length += (b.tip - a.tip).length();
    }
    if let (Some(a), Some(b)) = (route.first(), route.last()) {
        cost.straight = (b.tip - a.tip).length();
    }
    cost
}
