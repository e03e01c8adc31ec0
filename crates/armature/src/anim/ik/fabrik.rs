//! FABRIK, forward and backward reaching inverse kinematics (Aristidou &
//! Lasenby 2011), on one chain of a [`Linkage`], with the result turned back
//! into joint rotations.
//!
//! The chain is the path from the linkage root to the effector's link; its
//! points are the joint positions and, last, the effector point; the bone
//! lengths are the distances between consecutive points (the links'
//! offsets and the effector's point), which a pose cannot change. One
//! iteration:
//!
//! 1. **Positions.** An unreachable target (farther from the root joint than
//!    the bones' total length) straightens the chain toward it. Otherwise
//!    the forward pass puts the end on the target and walks to the root,
//!    each point moved along the line to its successor to the bone's length
//!    from it; the backward pass puts the root joint back and walks to the
//!    end the same way.
//! 2. **Joint rotations.** From the root down, each joint turns so that the
//!    next point of the chain, where the joints above put it, points at
//!    the position FABRIK gave it: a ball by the shortest rotation, then
//!    projected into its [`crate::anim::BallSocket`]; a hinge about its
//!    axis only (both directions projected onto its plane), then clamped to
//!    its range; a fixed joint not at all. The pose is thus always a valid
//!    [`LinkagePose`] inside the limits.
//! 3. **Iterate.** The points for the next iteration are those of the pose
//!    found (forward kinematics), so a limit, a hinge that could not follow
//!    a point off its plane or a fixed joint is corrected by the next
//!    passes. An attempt stops when the effector is within tolerance, after
//!    `max_iterations` iterations, when an iteration no longer changes the
//!    effector's error, or when it has stalled (20 iterations without
//!    bringing the error below 95 % of what it was); up to `restarts`
//!    further attempts start from the best pose so far, perturbed (seeded
//!    by `seed`), as for [`super::Ccd`].
//!
//! Trees (several effectors sharing a sub-base, the paper's centroid
//! scheme) are not supported: a solve takes exactly one effector.

use super::ccd::{ancestors, attempts, clamp_link};
use super::{check_effectors, check_pose, Dof, Effector, Frame, IkReport, Linkage, LinkagePose};
use super::{SolveOptions, Solver};
use crate::error::RigError;
use glam::{DQuat, DVec3};

/// FABRIK (Aristidou & Lasenby 2011) on a single chain; the passes, the
/// conversion to joint rotations and how limits are applied are under
/// *Method* below.
///
/// Only the target position is used: for a [`super::Target::Frame`] the
/// orientation is not aligned and the report ([`IkReport::measure`]) says
/// how far it is off. An unreachable target
/// leaves the chain straight toward it (as far as the limits allow),
/// `reached: false`.
///
/// # Method
///
/// The chain is the path from the linkage root to the effector's link; its
/// points are the joint positions and, last, the effector point; the bone
/// lengths are the distances between consecutive points (the links'
/// offsets and the effector's point), which a pose cannot change. One
/// iteration:
///
/// 1. **Positions.** An unreachable target (farther from the root joint than
///    the bones' total length) straightens the chain toward it. Otherwise
///    the forward pass puts the end on the target and walks to the root,
///    each point moved along the line to its successor to the bone's length
///    from it; the backward pass puts the root joint back and walks to the
///    end the same way.
/// 2. **Joint rotations.** From the root down, each joint turns so that the
///    next point of the chain, where the joints above put it, points at
///    the position FABRIK gave it: a ball by the shortest rotation, then
///    projected into its [`crate::anim::BallSocket`]; a hinge about its
///    axis only (both directions projected onto its plane), then clamped to
///    its range; a fixed joint not at all. The pose is thus always a valid
///    [`LinkagePose`] inside the limits.
/// 3. **Iterate.** The points for the next iteration are those of the pose
///    found (forward kinematics), so a limit, a hinge that could not follow
///    a point off its plane or a fixed joint is corrected by the next
///    passes. An attempt stops when the effector is within tolerance, after
///    `max_iterations` iterations, when an iteration no longer changes the
///    effector's error, or when it has stalled (20 iterations without
///    bringing the error below 95 % of what it was); up to `restarts`
///    further attempts start from the best pose so far, perturbed (seeded
///    by `seed`), as for [`super::Ccd`].
///
/// Trees (several effectors sharing a sub-base, the paper's centroid
/// scheme) are not supported: a solve takes exactly one effector.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Fabrik;

/// Put `pts[k]` at `length` from `pts[from]` on the line toward its old place.
fn place(pts: &mut [DVec3], k: usize, from: usize, length: f64) {
    let d = pts[k] - pts[from];
    let len = d.length();
    // Coincident points (only after a degenerate pass): keep the old side.
    if len > 0.0 {
        pts[k] = pts[from] + d * (length / len);
    }
}

/// Turn the chain's joints, root first, toward the FABRIK points `goal`;
/// write the points the pose actually has into `pts`.
fn convert(
    linkage: &Linkage,
    effector: &Effector,
    chain: &[usize],
    goal: &[DVec3],
    pose: &mut LinkagePose,
    pts: &mut [DVec3],
) {
    let links = linkage.links();
    let mut parent: Frame = linkage.base();
    for (k, &i) in chain.iter().enumerate() {
        let l = &links[i];
        let o = parent.point(l.offset);
        pts[k] = o;
        let next = if k + 1 < chain.len() { links[chain[k + 1]].offset } else { effector.point };
        let m = (parent.rotation * l.rest).normalize();
        let v = goal[k + 1] - o;
        match l.dof {
            Dof::Fixed => {}
            Dof::Hinge { axis, .. } => {
                let a = m * axis;
                let u = m * (DQuat::from_axis_angle(axis, pose.angles[i]) * next);
                let u = u - a * a.dot(u);
                let v = v - a * a.dot(v);
                if u.length() > 0.0 && v.length() > 0.0 {
                    pose.angles[i] += a.dot(u.cross(v)).atan2(u.dot(v));
                    clamp_link(linkage, pose, i);
                }
            }
            Dof::Ball(_) => {
                let u = m * (pose.rotations[i] * next);
                if u.length() > 0.0 && v.length() > 0.0 {
                    let q = DQuat::from_rotation_arc(u.normalize(), v.normalize());
                    pose.rotations[i] = (m.conjugate() * q * m * pose.rotations[i]).normalize();
                    clamp_link(linkage, pose, i);
                }
            }
        }
        parent = Frame {
            position: o,
            rotation: (parent.rotation * linkage.local_rotation(pose, i)).normalize(),
        };
    }
    let n = chain.len();
    pts[n] = parent.point(effector.point);
}

impl Solver for Fabrik {
    /// # Errors
    /// Besides those of [`check_effectors`] and [`check_pose`]:
    /// [`RigError::Count`] for more than one effector (trees are not
    /// supported); [`RigError::ZeroLengthBone`] when two consecutive points
    /// of the chain coincide (a link at offset zero from its parent; an
    /// effector point at its link's joint is taken as the point of the
    /// link's parent instead): FABRIK needs every bone's direction.
    fn solve(
        &self,
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &mut LinkagePose,
        options: &SolveOptions,
    ) -> Result<IkReport, RigError> {
        check_effectors(linkage, effectors)?;
        check_pose(linkage, pose)?;
        if effectors.len() != 1 {
            return Err(RigError::Count {
                field: "FABRIK effectors (one chain per solve)".into(),
                expected: 1,
                got: effectors.len(),
            });
        }
        let links = linkage.links();
        // An effector at its link's joint (a chain's tip joint) is the point
        // `offset` of that link in its parent's frame: the same position
        // whatever the link's own rotation, so the chain ends one link
        // earlier instead of in a bone of zero length.
        let mut reduced = effectors[0];
        while reduced.point == DVec3::ZERO {
            match links[reduced.link].parent {
                Some(p) => {
                    reduced.point = links[reduced.link].offset;
                    reduced.link = p;
                }
                None => break,
            }
        }
        let e = &reduced;
        let chain = ancestors(linkage, e.link);
        let n = chain.len();
        let mut lengths: Vec<f64> = chain[1..].iter().map(|&i| links[i].offset.length()).collect();
        lengths.push(e.point.length());
        let total: f64 = lengths.iter().sum();
        for (k, &d) in lengths.iter().enumerate() {
            if !(d > 1e-12 * total) {
                let joint = if k + 1 < n {
                    links[chain[k + 1]].name.clone()
                } else {
                    format!("{} (effector point)", links[chain[k]].name)
                };
                return Err(RigError::ZeroLengthBone { joint });
            }
        }
        let t = e.target.position();
        let mut pts = vec![DVec3::ZERO; n + 1];
        let mut goal = vec![DVec3::ZERO; n + 1];
        Ok(attempts(linkage, effectors, pose, options, |pose| {
            let frames = linkage.frames(pose);
            for (k, &i) in chain.iter().enumerate() {
                pts[k] = frames[i].position;
            }
            pts[n] = e.frame(&frames).position;
            goal.copy_from_slice(&pts);
            let root = goal[0];
            if (t - root).length() >= total {
                for k in 0..n {
                    let dir = (t - goal[k]).normalize_or_zero();
                    goal[k + 1] = goal[k] + dir * lengths[k];
                }
            } else {
                goal[n] = t;
                for k in (0..n).rev() {
                    place(&mut goal, k, k + 1, lengths[k]);
                }
                goal[0] = root;
                for k in 0..n {
                    place(&mut goal, k + 1, k, lengths[k]);
                }
            }
            convert(linkage, e, &chain, &goal, pose, &mut pts);
        }))
    }
}
