//! Reference arms for the solvers' tests and benchmarks: a 7-joint
//! redundant industrial arm and a planar chain of hinges.
//!
//! The 7-joint arm follows the KUKA LBR iiwa 14 R820 (KUKA Roboter GmbH,
//! "LBR iiwa 7 R800, LBR iiwa 14 R820 — Specification", data sheet): seven
//! revolute joints alternating about the link axis `z` and a transverse
//! axis `y` (z, y, z, y, z, y, z), the shoulder 0.36 m above the base, the
//! elbow 0.42 m above the shoulder, the wrist 0.40 m above the elbow and
//! the flange 0.126 m beyond the wrist; A1 turns at the base, and A2–A3,
//! A4–A5 and A6–A7 meet in pairs at the shoulder, elbow and wrist
//! (coincident joints, zero offset between them).
//! The axis ranges are the data sheet's: A1, A3, A5 ±170°, A2, A4, A6 ±120°,
//! A7 ±175°. Only the kinematics are modelled (no masses, speeds or
//! torques), and the zero pose stands straight up along `z`.

use super::linkage::{Dof, Effector, Frame, Link, Linkage, LinkagePose, Target};
use super::PlanarChain;
use crate::error::RigError;
use crate::validate;
use glam::DVec3;

/// The iiwa 14 R820's joint ranges in degrees, A1 to A7 (symmetric:
/// `±` each value).
pub const IIWA14_LIMITS_DEG: [f64; 7] = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0];

/// The distances along `z` from the base to the shoulder (A2), the
/// shoulder to the elbow (A4), the elbow to the wrist (A6) and the wrist
/// to the flange, in metres.
pub const IIWA14_OFFSETS: [f64; 4] = [0.36, 0.42, 0.40, 0.126];

/// The link the iiwa's flange rides on (A7, the last of the seven).
pub const IIWA14_FLANGE_LINK: usize = 6;

/// The flange point in the frame of [`IIWA14_FLANGE_LINK`].
pub const IIWA14_FLANGE: DVec3 = DVec3::new(0.0, 0.0, 0.126);

/// The KUKA LBR iiwa 14 R820-like arm (see the [module docs](self)):
/// seven hinges `a1` … `a7` about z, y, z, y, z, y, z with the data
/// sheet's ranges, its base at the origin; the flange is
/// [`IIWA14_FLANGE`] on link [`IIWA14_FLANGE_LINK`].
#[must_use]
pub fn iiwa14() -> Linkage {
    let [d1, d3, d5, _] = IIWA14_OFFSETS;
    let offsets = [0.0, d1, 0.0, d3, 0.0, d5, 0.0];
    let links = (0..7)
        .map(|j| {
            let axis = if j % 2 == 0 { DVec3::Z } else { DVec3::Y };
            let r = IIWA14_LIMITS_DEG[j].to_radians();
            let parent = if j == 0 { None } else { Some(j - 1) };
            Link::new(
                format!("a{}", j + 1),
                parent,
                DVec3::new(0.0, 0.0, offsets[j]),
                Dof::Hinge { axis, min: -r, max: r },
            )
        })
        .collect();
    Linkage::new(links, Frame::IDENTITY).expect("the iiwa's links are valid")
}

/// An effector at the iiwa's flange reaching for `target`.
#[must_use]
pub fn iiwa14_flange(target: Target) -> Effector {
    Effector::new(IIWA14_FLANGE_LINK, IIWA14_FLANGE, target)
}

/// A planar arm: `joints` hinges about `z`, each `length` metres along `x`
/// from the one before (the first at the origin), each limited to
/// `±limit` radians; the tip is `(length, 0, 0)` on the last link
/// ([`planar_tip`]): a [`PlanarChain`] of equal bones.
///
/// # Errors
/// [`RigError::Parameter`] for no joints, a length or limit that is not
/// positive and finite.
pub fn planar(joints: usize, length: f64, limit: f64) -> Result<Linkage, RigError> {
    validate::count_in("planar arm joints", "in 1..=65536", joints, 1..=MAX_PLANAR_JOINTS)?;
    let limit = validate::positive("planar arm joint limit", limit)?;
    Ok(PlanarChain::new(&vec![length; joints], -limit, limit)?.linkage().clone())
}

/// The most joints [`planar`] builds (the skeleton joint cap's default).
const MAX_PLANAR_JOINTS: usize = 1 << 16;

/// An effector at the tip of a [`planar`] arm of `joints` links of
/// `length` reaching for `target`.
#[must_use]
pub fn planar_tip(joints: usize, length: f64, target: Target) -> Effector {
    Effector::new(joints.saturating_sub(1), DVec3::X * length, target)
}

/// The iiwa's home pose for the benchmarks and tests: slightly bent at A2,
/// A4 and A6 (0.3, −0.6, 0.3 rad) so that it starts away from the
/// straight-up singularity, the other joints at zero.
#[must_use]
pub fn iiwa14_home() -> LinkagePose {
    let mut pose = LinkagePose::zero(7);
    pose.angles[1] = 0.3;
    pose.angles[3] = -0.6;
    pose.angles[5] = 0.3;
    pose
}
