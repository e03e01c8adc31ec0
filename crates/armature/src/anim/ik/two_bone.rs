//! Two bones solved in closed form (Chapter 21, Modeling Techniques: the
//! cosine rule gives the elbow of a two-link arm directly, no iteration).
//!
//! A chain root → elbow → tip with bone lengths `l1`, `l2` reaches a target
//! at distance `d` from the root when `|l1 − l2| ≤ d ≤ l1 + l2`. The elbow's
//! bend `β` (0 = straight) follows from `d² = l1² + l2² + 2·l1·l2·cos β`;
//! there are two solutions, elbow up and elbow down (`±β`) in the plane, a
//! circle of them in space. The solvers here pick the one nearest the
//! current pose (minimal motion) unless told otherwise: a preferred bend
//! sign in 2-D, a pole vector in 3-D.
//!
//! A target out of reach is a reported result: too far, the chain lies
//! straight towards it; too near, it folds; at the root (no direction), it
//! keeps its current direction and folds. An optional softness eases the
//! last stretch of reach (the "soft IK" curve: past `L − s` the reach is
//! `L − s + s·(1 − e^{−(d − L + s)/s})`, `L = l1 + l2`), so a knee does not
//! snap straight as the target passes full extension.

use crate::anim::{Pose, Skeleton};
use crate::error::RigError;
use crate::validate;
use glam::{DQuat, DVec2, DVec3, Quat};
use std::f64::consts::{PI, TAU};

/// The two bone lengths of a chain, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBoneChain {
    l1: f64,
    l2: f64,
    inv1: f64,
    inv2: f64,
}

/// How the tip came to where it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reach {
    /// The target is reached exactly.
    Exact,
    /// Inside the soft zone: the tip eases towards the target and stops
    /// short of it.
    Softened,
    /// Farther than `l1 + l2`: the chain lies straight towards the target.
    TooFar,
    /// Nearer than `|l1 − l2|`: the chain is folded, tip towards the target.
    TooNear,
    /// At the root: the direction is undefined, the first bone keeps its
    /// current direction and the chain folds.
    AtRoot,
    /// The elbow's bend range forbids the distance: the bend is clamped to
    /// the nearer end of its range.
    Limited,
}

/// What a two-bone solve achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBoneReport {
    /// The tip is on the target (to `1e-9` of the chain's length).
    pub reached: bool,
    /// The distance from the root to the target.
    pub distance: f64,
    /// The distance from the root to the solved tip (the reach used).
    pub reach: f64,
    /// The distance from the solved tip to the target.
    pub error: f64,
    /// Whether the reach was clamped (out of range, softened or limited).
    pub clamped: bool,
    /// Which case applied.
    pub case: Reach,
}

/// The preferred sign of the elbow's bend in the plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bend {
    /// Counter-clockwise bend: elbow angle `≥ 0`.
    Positive,
    /// Clockwise bend: elbow angle `≤ 0`.
    Negative,
}

/// The joint angles of a planar two-bone chain: the first bone's angle from
/// `+x`, and the elbow's bend relative to the first bone (0 = straight,
/// positive counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angles2 {
    /// The first bone's absolute angle (radians).
    pub shoulder: f64,
    /// The second bone's angle relative to the first (radians).
    pub elbow: f64,
}

impl Angles2 {
    /// Angles `shoulder`, `elbow`.
    #[must_use]
    pub const fn new(shoulder: f64, elbow: f64) -> Self {
        Self { shoulder, elbow }
    }

    /// Forward kinematics: the elbow and tip for a chain rooted at `root`.
    #[must_use]
    pub fn positions(&self, chain: &TwoBoneChain, root: DVec2) -> (DVec2, DVec2) {
        let (s1, c1) = self.shoulder.sin_cos();
        let (s12, c12) = (self.shoulder + self.elbow).sin_cos();
        let elbow = root + chain.l1 * DVec2::new(c1, s1);
        (elbow, elbow + chain.l2 * DVec2::new(c12, s12))
    }

    /// The joint-space distance to `other`: the Euclidean norm of the two
    /// angle differences, each wrapped to `(−π, π]`.
    #[must_use]
    pub fn distance(&self, other: &Self) -> f64 {
        wrap(other.shoulder - self.shoulder).hypot(wrap(other.elbow - self.elbow))
    }
}

/// `a` wrapped to `(−π, π]`.
pub(crate) fn wrap(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    // One turn off, the common case for differences of wrapped angles.
    let b = if a > PI { a - TAU } else { a + TAU };
    if b > -PI && b <= PI {
        return b;
    }
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r <= -PI {
        r + TAU
    } else {
        r
    }
}

/// A planar two-bone solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution2 {
    /// Both solutions, elbow bend `≥ 0` first, each written nearest the
    /// current angles (no jump of `2π`). Equal when the chain is straight or
    /// folded.
    pub solutions: [Angles2; 2],
    /// The index of the solution chosen.
    pub chosen: usize,
    /// The chosen angles.
    pub angles: Angles2,
    /// The chosen elbow position.
    pub elbow: DVec2,
    /// The chosen tip position.
    pub tip: DVec2,
    /// What was achieved.
    pub report: TwoBoneReport,
}

/// A 3-D two-bone solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution3 {
    /// The new elbow position.
    pub elbow: DVec3,
    /// The new tip position.
    pub tip: DVec3,
    /// The world rotation of the first bone about the root: the shortest
    /// arc from its current direction to its new one.
    pub first: DQuat,
    /// The further world rotation of the second bone about the new elbow,
    /// applied after [`Solution3::first`]: the shortest arc from the second
    /// bone's direction once `first` has turned it to its new direction.
    /// The second bone's whole world rotation is `second * first`.
    pub second: DQuat,
    /// What was achieved.
    pub report: TwoBoneReport,
}

/// Options of a 3-D solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TwoBoneOptions {
    /// A point the elbow should point towards: the elbow lies in the plane
    /// of root, target and pole, on the pole's side. `None`: the solution
    /// nearest the current elbow.
    pub pole: Option<DVec3>,
    /// Soft-reach distance (0 = exact); at most `l1 + l2`.
    pub softness: f64,
    /// The elbow's allowed bend range `(min, max)` in radians, `0 ≤ min ≤
    /// max ≤ π` (0 = straight); `None`: any.
    pub bend: Option<(f64, f64)>,
}

fn finite2(field: &str, v: DVec2) -> Result<DVec2, RigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RigError::NotFinite { field: field.into(), value: vec![v.x as f32, v.y as f32] })
    }
}

fn finite3(field: &str, v: DVec3) -> Result<DVec3, RigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RigError::NotFinite {
            field: field.into(),
            value: v.to_array().iter().map(|&x| x as f32).collect(),
        })
    }
}

/// The reach actually used and its case, before the bend limit.
struct Distance {
    reach: f64,
    case: Reach,
    /// The bend, where the reach was clamped to an end of a range (so the
    /// straight and folded chains come out exact).
    bend: Option<f64>,
}

impl TwoBoneChain {
    /// A chain with bones `l1` (root → elbow) and `l2` (elbow → tip).
    ///
    /// # Errors
    /// [`RigError::ZeroLengthBone`] for a length that is zero;
    /// [`RigError::Parameter`] for one that is negative or not finite.
    pub fn new(l1: f64, l2: f64) -> Result<Self, RigError> {
        for (name, l) in [("first bone", l1), ("second bone", l2)] {
            if l == 0.0 {
                return Err(RigError::ZeroLengthBone { joint: name.into() });
            }
        }
        let l1 = validate::positive("first bone length", l1)?;
        let l2 = validate::positive("second bone length", l2)?;
        Ok(Self { l1, l2, inv1: 1.0 / l1, inv2: 1.0 / l2 })
    }

    /// The chain of the points `root`, `elbow`, `tip`.
    ///
    /// # Errors
    /// [`RigError::NotFinite`] for a point that is not a number;
    /// [`RigError::ZeroLengthBone`] for coincident points.
    pub fn from_points(root: DVec3, elbow: DVec3, tip: DVec3) -> Result<Self, RigError> {
        finite3("two-bone root", root)?;
        finite3("two-bone elbow", elbow)?;
        finite3("two-bone tip", tip)?;
        Self::new((elbow - root).length(), (tip - elbow).length())
    }

    /// The first bone's length.
    #[must_use]
    pub fn l1(&self) -> f64 {
        self.l1
    }

    /// The second bone's length.
    #[must_use]
    pub fn l2(&self) -> f64 {
        self.l2
    }

    /// Full extension, `l1 + l2`.
    #[must_use]
    pub fn reach(&self) -> f64 {
        self.l1 + self.l2
    }

    /// The root-to-tip distance at bend `beta` (0 = straight).
    #[must_use]
    pub fn distance_at_bend(&self, beta: f64) -> f64 {
        let (l1, l2) = (self.l1, self.l2);
        (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * beta.cos()).max(0.0).sqrt()
    }

    /// Four times the area of the triangle of sides `l1`, `l2`, `r`
    /// (Heron's formula in its product form, accurate near full extension
    /// where `l1² − a²` would cancel): the elbow's height over the line is
    /// `q / 2r`, the sine of its bend `q / 2·l1·l2`.
    fn heron(&self, r: f64) -> f64 {
        let (l1, l2) = (self.l1, self.l2);
        let p = (l1 + l2 - r) * (r + l2 - l1) * (r + l1 - l2) * (r + l1 + l2);
        p.max(0.0).sqrt()
    }

    fn check_soft(&self, softness: f64) -> Result<f64, RigError> {
        let s = validate::non_negative("two-bone softness", softness)?;
        if s > self.reach() {
            return validate::scalar("two-bone softness", "at most l1 + l2", s);
        }
        Ok(s)
    }

    fn check_bend(bend: Option<(f64, f64)>) -> Result<Option<(f64, f64)>, RigError> {
        let Some((lo, hi)) = bend else { return Ok(None) };
        let lo = validate::finite("elbow bend min", lo)?;
        let hi = validate::finite("elbow bend max", hi)?;
        if !(0.0..=PI).contains(&lo) {
            return validate::scalar("elbow bend min", "in [0, π]", lo);
        }
        if !(lo..=PI).contains(&hi) {
            return validate::scalar("elbow bend max", "in [min, π]", hi);
        }
        Ok(Some((lo, hi)))
    }

    /// The reach for a target at distance `d` (`d > 0`): softened, then
    /// clamped to the chain's range, then to the bend range.
    fn distance(&self, d: f64, softness: f64, bend: Option<(f64, f64)>) -> Distance {
        let full = self.reach();
        let near = (self.l1 - self.l2).abs();
        let (mut reach, mut case, mut bend_at) = if d > full {
            (full, Reach::TooFar, Some(0.0))
        } else if d < near {
            (near, Reach::TooNear, Some(PI))
        } else {
            (d, Reach::Exact, None)
        };
        if softness > 0.0 {
            let start = full - softness;
            if d > start {
                reach = start + softness * (1.0 - (-(d - start) / softness).exp());
                bend_at = None;
                if case == Reach::Exact {
                    case = Reach::Softened;
                }
            }
        }
        if let Some((lo, hi)) = bend {
            // Bend grows as the reach shrinks.
            let far = self.distance_at_bend(lo);
            let close = self.distance_at_bend(hi);
            if reach > far {
                (reach, case, bend_at) = (far, Reach::Limited, Some(lo));
            } else if reach < close {
                (reach, case, bend_at) = (close, Reach::Limited, Some(hi));
            }
        }
        Distance { reach, case, bend: bend_at }
    }

    /// Four times the triangle's area and the cosine of the bend for `dist`.
    fn shape(&self, dist: &Distance) -> (f64, f64) {
        let (l1, l2, r) = (self.l1, self.l2, dist.reach);
        match dist.bend {
            Some(b) => {
                if b == 0.0 {
                    (0.0, 1.0)
                } else if b == PI {
                    (0.0, -1.0)
                } else {
                    let (sin, cos) = b.sin_cos();
                    (2.0 * l1 * l2 * sin, cos)
                }
            }
            None => {
                let cos = ((r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
                (self.heron(r), cos)
            }
        }
    }

    fn report(&self, distance: f64, reach: f64, error: f64, case: Reach) -> TwoBoneReport {
        let tol = 1e-9 * self.reach();
        TwoBoneReport {
            reached: error <= tol,
            distance,
            reach,
            error,
            clamped: case != Reach::Exact,
            case,
        }
    }

    /// Solve the planar chain rooted at `root`, now at angles `current`,
    /// for `target`: both solutions, and the chosen one — the bend sign
    /// `bend` if given, else the one nearest `current` in joint space
    /// ([`Angles2::distance`]; a tie goes to the positive bend).
    /// `softness` as in [`TwoBoneOptions::softness`].
    ///
    /// # Errors
    /// [`RigError::NotFinite`] for a root, target or current angle that is
    /// not a number; [`RigError::Parameter`] for a negative, non-finite or
    /// too large softness.
    pub fn solve_2d(
        &self,
        root: DVec2,
        current: Angles2,
        target: DVec2,
        bend: Option<Bend>,
        softness: f64,
    ) -> Result<Solution2, RigError> {
        self.solve_2d_limited(root, current, target, bend, softness, None)
    }

    /// [`TwoBoneChain::solve_2d`] with the elbow's bend magnitude kept in
    /// `limit = (min, max)` (see [`TwoBoneOptions::bend`]).
    ///
    /// # Errors
    /// Those of [`TwoBoneChain::solve_2d`]; [`RigError::Parameter`] for a
    /// bend range outside `[0, π]` or reversed.
    pub fn solve_2d_limited(
        &self,
        root: DVec2,
        current: Angles2,
        target: DVec2,
        bend: Option<Bend>,
        softness: f64,
        limit: Option<(f64, f64)>,
    ) -> Result<Solution2, RigError> {
        finite2("two-bone root", root)?;
        finite2("two-bone target", target)?;
        finite2("two-bone current angles", DVec2::new(current.shoulder, current.elbow))?;
        let softness = self.check_soft(softness)?;
        let limit = Self::check_bend(limit)?;
        let t = target - root;
        let d = t.length();
        let (l1, l2) = (self.l1, self.l2);
        let (heading, dist) = if d <= 1e-12 * self.reach() {
            // No direction: keep the first bone, fold as far as allowed.
            let (reach, bend) =
                limit.map_or(((l1 - l2).abs(), PI), |(_, hi)| (self.distance_at_bend(hi), hi));
            (None, Distance { reach, case: Reach::AtRoot, bend: Some(bend) })
        } else {
            (Some(t.y.atan2(t.x)), self.distance(d, softness, limit))
        };
        let r = dist.reach;
        let (q, cos_b) = self.shape(&dist);
        let sin_b = (q / (2.0 * l1 * l2)).min(1.0);
        let beta = sin_b.atan2(cos_b);
        // The angle between the first bone and the line to the target.
        let off = (l2 * sin_b).atan2(l1 + l2 * cos_b);
        let solve = |sign: f64| {
            let shoulder = heading.map_or(current.shoulder, |h| h - sign * off);
            Angles2 {
                shoulder: current.shoulder + wrap(shoulder - current.shoulder),
                elbow: current.elbow + wrap(sign * beta - current.elbow),
            }
        };
        let solutions = [solve(1.0), solve(-1.0)];
        let chosen = match bend {
            Some(Bend::Positive) => 0,
            Some(Bend::Negative) => 1,
            None => {
                // Compare squared joint-space distances (no square root).
                let sq = |s: &Angles2| {
                    let (x, y) = (s.shoulder - current.shoulder, s.elbow - current.elbow);
                    x * x + y * y
                };
                usize::from(sq(&solutions[1]) < sq(&solutions[0]))
            }
        };
        let angles = solutions[chosen];
        let (elbow, tip) = match heading {
            Some(_) if r > 0.0 => {
                // Without trigonometry: the elbow a along the line, h across
                // (a positive bend turns the first bone clockwise of it).
                let u = t / d;
                let a = (r * r + (l1 - l2) * (l1 + l2)) / (2.0 * r);
                let h = q / (2.0 * r);
                let side = if chosen == 0 { -h } else { h };
                (root + a * u + side * u.perp(), root + r * u)
            }
            _ => angles.positions(self, root),
        };
        let error = (tip - target).length();
        let reach = if heading.is_some() { r } else { (tip - root).length() };
        let report = self.report(d, reach, error, dist.case);
        Ok(Solution2 { solutions, chosen, angles, elbow, tip, report })
    }

    /// Solve the chain rooted at `root` whose elbow and tip are now at
    /// `elbow` and `tip` (their distances need not match the chain's
    /// lengths: only their directions are used) for `target`.
    ///
    /// The elbow goes on the circle of solutions: towards the pole if one is
    /// given (in the plane of root, target and pole, on the pole's side),
    /// else to the point of the circle nearest the current elbow (minimal
    /// motion). When that is undefined (the pole or the elbow on the line
    /// to the target), the current tip's side, then a fixed perpendicular.
    ///
    /// # Errors
    /// [`RigError::NotFinite`] for a point, target or pole that is not a
    /// number; [`RigError::Parameter`] for a bad softness or bend range.
    pub fn solve_3d(
        &self,
        root: DVec3,
        elbow: DVec3,
        tip: DVec3,
        target: DVec3,
        options: &TwoBoneOptions,
    ) -> Result<Solution3, RigError> {
        finite3("two-bone root", root)?;
        finite3("two-bone elbow", elbow)?;
        finite3("two-bone tip", tip)?;
        finite3("two-bone target", target)?;
        if let Some(p) = options.pole {
            finite3("two-bone pole", p)?;
        }
        let softness = self.check_soft(options.softness)?;
        let limit = Self::check_bend(options.bend)?;
        Ok(self.solve_3d_unchecked(root, elbow, tip, target, options.pole, softness, limit))
    }

    /// The solve of [`TwoBoneChain::solve_3d`] on checked inputs: no
    /// allocation, one square root per length and no trigonometry (the
    /// exponential of the soft curve aside).
    #[allow(clippy::too_many_arguments, reason = "the checked arguments of solve_3d, passed on")]
    fn solve_3d_unchecked(
        &self,
        root: DVec3,
        elbow: DVec3,
        tip: DVec3,
        target: DVec3,
        pole: Option<DVec3>,
        softness: f64,
        limit: Option<(f64, f64)>,
    ) -> Solution3 {
        let (l1, l2) = (self.l1, self.l2);
        let e0 = elbow - root;
        let u1 = e0.try_normalize().unwrap_or(DVec3::Y);
        let v2 = (tip - elbow).try_normalize().unwrap_or(u1);
        let t = target - root;
        let d = t.length();
        let (u, dist) = if d <= 1e-12 * self.reach() {
            let (reach, bend) =
                limit.map_or(((l1 - l2).abs(), PI), |(_, hi)| (self.distance_at_bend(hi), hi));
            let u = if l1 >= l2 || limit.is_some() { u1 } else { -u1 };
            (u, Distance { reach, case: Reach::AtRoot, bend: Some(bend) })
        } else {
            (t / d, self.distance(d, softness, limit))
        };
        // The side of the line the elbow goes to.
        let perp = |v: DVec3| (v - v.dot(u) * u).try_normalize();
        let w = pole
            .and_then(|p| perp(p - root))
            .or_else(|| perp(e0))
            .or_else(|| perp(tip - root))
            .unwrap_or_else(|| u.any_orthonormal_vector());
        let r = dist.reach;
        let (new_elbow, new_tip) = if r > 0.0 {
            // Elbow at distance a along u, h off the line.
            let (q, _) = self.shape(&dist);
            let a = (r * r + (l1 - l2) * (l1 + l2)) / (2.0 * r);
            let h = q / (2.0 * r);
            (root + a * u + h * w, root + r * u)
        } else {
            // l1 = l2 folded onto the root.
            (root + l1 * u, root)
        };
        // Both new directions are unit by construction, and a rotation keeps
        // the old forearm's length: no normalisation.
        let n1 = (new_elbow - root) * self.inv1;
        let first = DQuat::from_rotation_arc(u1, n1);
        let n2 = (new_tip - new_elbow) * self.inv2;
        let second = DQuat::from_rotation_arc(first * v2, n2);
        let error = (new_tip - target).length();
        let report = self.report(d, r, error, dist.case);
        Solution3 { elbow: new_elbow, tip: new_tip, first, second, report }
    }
}

/// [`TwoBoneChain::solve_2d`] for bones `l1`, `l2` rooted at `root`.
///
/// # Errors
/// Those of [`TwoBoneChain::new`] and [`TwoBoneChain::solve_2d`].
pub fn solve_two_bone_2d(
    l1: f64,
    l2: f64,
    root: DVec2,
    current: Angles2,
    target: DVec2,
    bend: Option<Bend>,
    softness: f64,
) -> Result<Solution2, RigError> {
    TwoBoneChain::new(l1, l2)?.solve_2d(root, current, target, bend, softness)
}

/// [`TwoBoneChain::solve_3d`] for the chain `root` → `elbow` → `tip` (the
/// bone lengths are the distances between them).
///
/// # Errors
/// Those of [`TwoBoneChain::from_points`] and [`TwoBoneChain::solve_3d`].
pub fn solve_two_bone_3d(
    root: DVec3,
    elbow: DVec3,
    tip: DVec3,
    target: DVec3,
    options: &TwoBoneOptions,
) -> Result<Solution3, RigError> {
    TwoBoneChain::from_points(root, elbow, tip)?.solve_3d(root, elbow, tip, target, options)
}

/// Solve three joints of a skeleton as two bones in place: `joints =
/// [upper, lower, end]` (upper arm, forearm, hand; or thigh, shin, foot),
/// each descending from the one before (not necessarily a direct child: a
/// twist bone may sit between). New local rotations of `upper` and `lower`
/// bring `end` to `target` (model space); `options` as for
/// [`TwoBoneChain::solve_3d`], its pole in model space, its bend range
/// the angle between the two bones (e.g. an elbow hinge's range).
/// Joint scales are taken as they are in the model matrices.
///
/// # Errors
/// [`RigError::JointIndex`] for an index out of range, [`RigError::Count`]
/// for a pose of another skeleton, [`RigError::NotAChain`] when the joints
/// do not descend from one another, [`RigError::ZeroLengthBone`] when two of
/// them coincide, and those of [`TwoBoneChain::solve_3d`].
pub fn solve_two_bone_skeleton(
    skeleton: &Skeleton,
    pose: &mut Pose,
    joints: [usize; 3],
    target: DVec3,
    options: &TwoBoneOptions,
) -> Result<TwoBoneReport, RigError> {
    for (k, &j) in joints.iter().enumerate() {
        if j >= skeleton.len() {
            return Err(RigError::JointIndex {
                field: format!("two-bone joint {k}"),
                index: j,
                count: skeleton.len(),
            });
        }
    }
    if pose.len() != skeleton.len()
        || pose.translations.len() != skeleton.len()
        || pose.scales.len() != skeleton.len()
    {
        return Err(RigError::Count {
            field: "pose rotations".into(),
            expected: skeleton.len(),
            got: pose.len(),
        });
    }
    for w in joints.windows(2) {
        let (up, down) = (w[0], w[1]);
        let mut j = down;
        loop {
            match skeleton.parent(j) {
                Some(p) if p == up => break,
                Some(p) => j = p,
                None => {
                    return Err(RigError::NotAChain {
                        root: skeleton.name(up).to_owned(),
                        tip: skeleton.name(down).to_owned(),
                    })
                }
            }
        }
    }
    let m = skeleton.model_matrices(pose);
    let pos = |j: usize| m[j].w_axis.truncate().as_dvec3();
    let [a, b, c] = joints;
    let (pa, pb, pc) = (pos(a), pos(b), pos(c));
    for (j, p, q) in [(b, pa, pb), (c, pb, pc)] {
        if (q - p).length() <= 1e-9 {
            return Err(RigError::ZeroLengthBone { joint: skeleton.name(j).to_owned() });
        }
    }
    let chain = TwoBoneChain::from_points(pa, pb, pc)?;
    let sol = chain.solve_3d(pa, pb, pc, target, options)?;
    let parent_rot = |j: usize| {
        skeleton.parent(j).map_or(DQuat::IDENTITY, |p| {
            let (_, r, _) = m[p].to_scale_rotation_translation();
            r.as_dquat().normalize()
        })
    };
    let (qa, qb) = (parent_rot(a), parent_rot(b));
    let (r1, r2) = (sol.first, sol.second);
    let la = pose.rotations[a].as_dquat();
    let lb = pose.rotations[b].as_dquat();
    let new_a = qa.conjugate() * r1 * qa * la;
    let new_b = qb.conjugate() * r1.conjugate() * r2 * r1 * qb * lb;
    let to32 = |q: DQuat| -> Quat { q.normalize().as_quat().normalize() };
    pose.rotations[a] = to32(new_a);
    pose.rotations[b] = to32(new_b);
    Ok(sol.report)
}
