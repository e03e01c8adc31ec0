//! A built-in humanoid: a 26-joint skeleton (Y up, facing +Z, metres, arms
//! down), the limits of its joints, a body of lathes bound to it, and
//! procedural clips for it — walk and run (cyclic, with root motion), jump
//! (a ballistic flight of the height asked for) and fall over (a rigid body
//! toppling about its ankles).
//!
//! The motions are parametrised closed forms sampled into keys (cubic
//! splines whose tangents are central differences of the keys, as glTF's
//! `CUBICSPLINE` stores them), so they export, blend and play like any
//! captured clip.

use super::clip::{Clip, Interpolation, JointTracks, Track};
use super::constraint::{BallSocket, Hinge, JointLimit};
use super::skeleton::{Joint, Skeleton};
use super::skin::SkinWeights;
use crate::error::RigError;
use crate::mesh::{Mesh, TessellationOptions};
use crate::surface::lathe::{Lathe, LatheOptions, Profile};
use crate::validate;
use glam::{DVec2, Quat, Vec3};
use std::f32::consts::{FRAC_PI_2, PI, TAU};

/// Standard gravity, m/s².
pub const GRAVITY: f32 = 9.806_65;

/// The height of the hips joint above the ground in the rest pose, metres.
pub const HIP_HEIGHT: f32 = 0.95;

/// The ankle's height above the ground in the rest pose, metres.
pub const ANKLE_HEIGHT: f32 = 0.08;

/// The joints: name, parent name, offset from the parent.
const JOINTS: [(&str, &str, [f32; 3]); 26] = [
    ("hips", "", [0.0, HIP_HEIGHT, 0.0]),
    ("spine", "hips", [0.0, 0.10, 0.0]),
    ("chest", "spine", [0.0, 0.15, 0.0]),
    ("neck", "chest", [0.0, 0.22, 0.0]),
    ("head", "neck", [0.0, 0.08, 0.0]),
    ("head_end", "head", [0.0, 0.20, 0.0]),
    ("upper_arm_l", "chest", [0.17, 0.18, 0.0]),
    ("forearm_l", "upper_arm_l", [0.0, -0.28, 0.0]),
    ("forearm_twist_l", "forearm_l", [0.0, -0.125, 0.0]),
    ("hand_l", "forearm_twist_l", [0.0, -0.125, 0.0]),
    ("hand_end_l", "hand_l", [0.0, -0.09, 0.0]),
    ("upper_arm_r", "chest", [-0.17, 0.18, 0.0]),
    ("forearm_r", "upper_arm_r", [0.0, -0.28, 0.0]),
    ("forearm_twist_r", "forearm_r", [0.0, -0.125, 0.0]),
    ("hand_r", "forearm_twist_r", [0.0, -0.125, 0.0]),
    ("hand_end_r", "hand_r", [0.0, -0.09, 0.0]),
    ("thigh_l", "hips", [0.09, -0.05, 0.0]),
    ("shin_l", "thigh_l", [0.0, -0.42, 0.0]),
    ("foot_l", "shin_l", [0.0, -0.40, 0.0]),
    ("toes_l", "foot_l", [0.0, -0.06, 0.12]),
    ("toes_end_l", "toes_l", [0.0, -0.02, 0.06]),
    ("thigh_r", "hips", [-0.09, -0.05, 0.0]),
    ("shin_r", "thigh_r", [0.0, -0.42, 0.0]),
    ("foot_r", "shin_r", [0.0, -0.40, 0.0]),
    ("toes_r", "foot_r", [0.0, -0.06, 0.12]),
    ("toes_end_r", "toes_r", [0.0, -0.02, 0.06]),
];

/// The humanoid skeleton: hips (the root), spine, chest, neck, head; per
/// side (`_l` on +X, `_r` on −X) upper arm, forearm, a forearm twist bone,
/// hand; thigh, shin, foot, toes; and an `_end` joint at every tip.
#[must_use]
pub fn skeleton() -> Skeleton {
    let joints: Vec<Joint> = JOINTS
        .iter()
        .map(|(name, parent, o)| {
            let parent = JOINTS.iter().position(|(n, _, _)| n == parent);
            Joint::new(*name, parent, Vec3::from_array(*o))
        })
        .collect();
    Skeleton::new(joints).expect("the built-in humanoid is a valid skeleton")
}

fn index(name: &str) -> usize {
    JOINTS.iter().position(|(n, _, _)| *n == name).expect("a humanoid joint")
}

/// The limits of the humanoid's joints, one per joint (radians): ball and
/// sockets at the spine, neck, shoulders, wrists, hips and ankles
/// (asymmetric cones: an arm lifts forward far more than back), hinges at
/// the elbows, knees and toes, the forearm twist bones hinged about the
/// forearm, tips fixed, the root free.
#[must_use]
pub fn limits() -> Vec<JointLimit> {
    let d = |deg: f32| deg.to_radians();
    let ball = |axis: Vec3, swing: [f32; 4], t0: f32, t1: f32| {
        JointLimit::BallSocket(
            BallSocket::new(axis, Vec3::Z, swing.map(d), d(t0), d(t1)).expect("valid limits"),
        )
    };
    let hinge = |axis: Vec3, lo: f32, hi: f32| {
        JointLimit::Hinge(Hinge::new(axis, d(lo), d(hi)).expect("valid hinge"))
    };
    JOINTS
        .iter()
        .map(|(name, _, _)| {
            let side = if name.ends_with("_l") { 1.0 } else { -1.0 };
            let base = name.trim_end_matches("_l").trim_end_matches("_r");
            match base {
                "hips" => JointLimit::Free,
                "spine" | "chest" => ball(Vec3::Y, [25.0, 20.0, 15.0, 15.0], -30.0, 30.0),
                "neck" => ball(Vec3::Y, [40.0, 50.0, 35.0, 35.0], -60.0, 60.0),
                "head" => ball(Vec3::Y, [30.0, 30.0, 20.0, 20.0], -40.0, 40.0),
                // Tilt basis b = +Z (forward), c = a × b. For a bone along −Y,
                // c = −Y × Z = −X: outward for the right side, inward for the left.
                "upper_arm" => {
                    let (out, inward) = (160.0, 30.0);
                    let (pc, nc) = if side > 0.0 { (inward, out) } else { (out, inward) };
                    ball(-Vec3::Y, [170.0, 50.0, pc, nc], -90.0, 90.0)
                }
                "forearm" => hinge(-Vec3::X, 0.0, 150.0),
                "forearm_twist" => hinge(-Vec3::Y, -90.0, 90.0),
                "hand" => ball(-Vec3::Y, [70.0, 70.0, 30.0, 30.0], -10.0, 10.0),
                "thigh" => {
                    let (out, inward) = (45.0, 30.0);
                    let (pc, nc) = if side > 0.0 { (inward, out) } else { (out, inward) };
                    ball(-Vec3::Y, [120.0, 30.0, pc, nc], -40.0, 40.0)
                }
                "shin" => hinge(Vec3::X, 0.0, 150.0),
                "foot" => ball(-Vec3::Y, [40.0, 20.0, 20.0, 20.0], -15.0, 15.0),
                "toes" => hinge(Vec3::X, -40.0, 40.0),
                _ => JointLimit::Fixed,
            }
        })
        .collect()
}

/// Parameters of a cyclic gait.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct Gait {
    /// Forward speed, m/s (the root travels `speed × period` per cycle).
    pub speed: f32,
    /// One cycle (two steps), seconds.
    pub period: f32,
    /// Keys per cycle.
    pub keys: usize,
}

impl Default for Gait {
    /// A walk: 1.4 m/s, a 1.05 s cycle, 24 keys.
    fn default() -> Self {
        Self { speed: 1.4, period: 1.05, keys: 24 }
    }
}

impl Gait {
    /// A run: 3.6 m/s, a 0.72 s cycle, 24 keys.
    #[must_use]
    pub fn run() -> Self {
        Self { speed: 3.6, period: 0.72, keys: 24 }
    }

    fn check(&self) -> Result<(), RigError> {
        validate::positive("gait speed", f64::from(self.speed))?;
        if !(self.period.is_finite() && (0.05..=60.0).contains(&self.period)) {
            return validate::scalar("gait period", "in [0.05, 60] s", f64::from(self.period));
        }
        if !(4..=4096).contains(&self.keys) {
            return validate::count("gait keys", "in 4..=4096", self.keys);
        }
        if self.speed > 20.0 {
            return validate::scalar("gait speed", "at most 20 m/s", f64::from(self.speed));
        }
        Ok(())
    }
}

/// The amplitudes (degrees, metres) of one gait style.
struct Style {
    hip: f32,
    knee_swing: f32,
    knee_stance: f32,
    arm: f32,
    elbow: f32,
    lean: f32,
    bob: f32,
    crouch: f32,
    twist: f32,
}

const WALK: Style = Style {
    hip: 24.0,
    knee_swing: 62.0,
    knee_stance: 12.0,
    arm: 18.0,
    elbow: 18.0,
    lean: 3.0,
    bob: 0.025,
    crouch: 0.02,
    twist: 6.0,
};

const RUN: Style = Style {
    hip: 42.0,
    knee_swing: 110.0,
    knee_stance: 35.0,
    arm: 40.0,
    elbow: 85.0,
    lean: 10.0,
    bob: 0.05,
    crouch: 0.07,
    twist: 10.0,
};

/// Rotation about X that swings a bone along −Y forward (towards +Z) by
/// `deg` degrees.
fn forward(deg: f32) -> Quat {
    Quat::from_rotation_x(-deg.to_radians())
}

/// A gait pose at phase `p` (radians; the left foot strikes at p = 0):
/// per joint a rotation, and the root translation.
fn gait_pose(style: &Style, gait: &Gait, t: f32) -> (Vec<Quat>, Vec3) {
    let p = TAU * t / gait.period;
    let mut r = vec![Quat::IDENTITY; JOINTS.len()];
    for (side, phase) in [("l", p), ("r", p + PI)] {
        // Thigh forward at strike (phase 0), back at push-off.
        let hip = style.hip * phase.cos();
        // The knee flexes most in mid swing (thigh passing forward, sin < 0)
        // and a little after strike (loading response).
        let swing = (-phase.sin()).max(0.0);
        let load = (phase.sin()).max(0.0) * (1.0 - (phase - FRAC_PI_2).abs() / PI).max(0.0);
        let knee = style.knee_swing * swing.powf(1.5) + style.knee_stance * load;
        let ankle = -0.6 * (hip - knee) * 0.5;
        r[index(&format!("thigh_{side}"))] = forward(hip);
        r[index(&format!("shin_{side}"))] = Quat::from_rotation_x(knee.to_radians());
        r[index(&format!("foot_{side}"))] = forward(ankle);
        r[index(&format!("toes_{side}"))] = Quat::from_rotation_x((-15.0 * swing).to_radians());
        // Arms swing against the leg of their side.
        let arm = -style.arm * phase.cos();
        r[index(&format!("upper_arm_{side}"))] = forward(arm);
        r[index(&format!("forearm_{side}"))] =
            forward(style.elbow + 0.3 * style.elbow * (-phase.cos()).max(0.0));
    }
    let twist = style.twist.to_radians() * p.cos();
    r[index("hips")] =
        Quat::from_rotation_y(twist) * Quat::from_rotation_x(style.lean.to_radians() * 0.5);
    r[index("spine")] =
        Quat::from_rotation_y(-0.6 * twist) * Quat::from_rotation_x(style.lean.to_radians() * 0.5);
    r[index("chest")] = Quat::from_rotation_y(-0.6 * twist);
    r[index("neck")] = Quat::from_rotation_x(-style.lean.to_radians() * 0.7);
    // Two bobs per cycle: lowest at each foot strike.
    let y = HIP_HEIGHT - style.crouch - style.bob * (2.0 * p).cos();
    let sway = 0.015 * p.sin();
    (r, Vec3::new(sway, y, gait.speed * t))
}

/// Keys of a sampled motion: the poses (rotation per joint, root
/// translation) at `times`, written as cubic splines whose tangents are
/// central differences (one-sided at the ends; periodic when `cyclic`).
fn keyed_clip(
    name: &str,
    skeleton: &Skeleton,
    times: &[f32],
    poses: &[(Vec<Quat>, Vec3)],
    cyclic: bool,
) -> Result<Clip, RigError> {
    let n = times.len();
    let tangent = |k: usize, value: &dyn Fn(usize) -> glam::Vec4| -> glam::Vec4 {
        let (a, b) = if cyclic {
            (if k == 0 { n - 2 } else { k - 1 }, if k == n - 1 { 1 } else { k + 1 })
        } else {
            (k.saturating_sub(1), (k + 1).min(n - 1))
        };
        let dt = if cyclic && (k == 0 || k == n - 1) {
            2.0 * (times[1] - times[0])
        } else {
            times[b] - times[a]
        };
        (value(b) - value(a)) / dt
    };
    let mut tracks = Vec::new();
    for j in 0..JOINTS.len() {
        let mut q: Vec<Quat> = poses.iter().map(|p| p.0[j]).collect();
        for k in 1..n {
            if q[k].dot(q[k - 1]) < 0.0 {
                q[k] = -q[k];
            }
        }
        if q.iter().all(|x| x.abs_diff_eq(Quat::IDENTITY, 1e-7)) && j != 0 {
            continue;
        }
        let v = |k: usize| glam::Vec4::from(q[k]);
        let mut values = Vec::with_capacity(3 * n);
        for k in 0..n {
            let t = Quat::from_vec4(tangent(k, &v));
            values.extend([t, q[k], t]);
        }
        let mut jt = JointTracks::new(j);
        jt.rotation = Some(Track::new(
            &format!("clip {name:?} joint {:?} rotation", JOINTS[j].0),
            times.to_vec(),
            values,
            Interpolation::CubicSpline,
        )?);
        if j == 0 {
            let p = |k: usize| poses[k].1.extend(0.0);
            let mut values = Vec::with_capacity(3 * n);
            for k in 0..n {
                let mut t = tangent(k, &p).truncate();
                if cyclic {
                    // The travel wraps: the difference across the seam
                    // includes one cycle's displacement.
                    if k == 0 || k == n - 1 {
                        let travel = poses[n - 1].1 - poses[0].1;
                        let d =
                            (poses[1].1 - poses[n - 2].1 + travel) / (2.0 * (times[1] - times[0]));
                        t = d;
                    }
                }
                values.extend([t, poses[k].1, t]);
            }
            jt.translation = Some(Track::new(
                &format!("clip {name:?} joint \"hips\" translation"),
                times.to_vec(),
                values,
                Interpolation::CubicSpline,
            )?);
        }
        tracks.push(jt);
    }
    Clip::new(name, skeleton, tracks)
}

fn check_humanoid(skeleton: &Skeleton) -> Result<(), RigError> {
    if skeleton.len() != JOINTS.len()
        || skeleton.names().iter().zip(JOINTS.iter()).any(|(a, b)| a != b.0)
    {
        return Err(RigError::Count {
            field: "humanoid skeleton joints (use humanoid::skeleton())".into(),
            expected: JOINTS.len(),
            got: skeleton.len(),
        });
    }
    Ok(())
}

fn gait_clip(
    name: &str,
    skeleton: &Skeleton,
    style: &Style,
    gait: &Gait,
) -> Result<Clip, RigError> {
    check_humanoid(skeleton)?;
    gait.check()?;
    let times: Vec<f32> =
        (0..=gait.keys).map(|k| gait.period * k as f32 / gait.keys as f32).collect();
    let poses: Vec<_> = times.iter().map(|&t| gait_pose(style, gait, t)).collect();
    keyed_clip(name, skeleton, &times, &poses, true)
}

/// A walk cycle for [`skeleton`]: the left foot strikes at time 0, the
/// right half a cycle later; the hips travel `gait.speed × gait.period`
/// along +Z per cycle (take it out with
/// [`Clip::extract_root_motion`](super::Clip::extract_root_motion) to walk
/// in place) and bob twice per cycle.
///
/// # Errors
/// [`RigError::Parameter`] for a speed, period or key count out of range;
/// [`RigError::Count`] when `skeleton` is not the built-in humanoid.
pub fn walk(skeleton: &Skeleton, gait: &Gait) -> Result<Clip, RigError> {
    gait_clip("walk", skeleton, &WALK, gait)
}

/// A run cycle (as [`walk`], with a flight phase's larger knee and hip
/// swing, bent elbows and a forward lean). `Gait::run()` is a 3.6 m/s run.
///
/// # Errors
/// As [`walk`].
pub fn run(skeleton: &Skeleton, gait: &Gait) -> Result<Clip, RigError> {
    gait_clip("run", skeleton, &RUN, gait)
}

/// Parameters of a standing jump.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct JumpParams {
    /// The hips' rise above their take-off height at the apex, metres.
    pub height: f32,
    /// Forward travel during the flight, metres.
    pub distance: f32,
    /// Keys per second.
    pub rate: f32,
}

impl Default for JumpParams {
    /// A 0.4 m jump in place, 60 keys per second.
    fn default() -> Self {
        Self { height: 0.4, distance: 0.0, rate: 60.0 }
    }
}

/// The phases of [`jump`], seconds: crouch, push, flight, landing,
/// recovery.
#[must_use]
pub fn jump_phases(params: &JumpParams) -> [f32; 5] {
    let flight = 2.0 * (2.0 * params.height / GRAVITY).sqrt();
    [0.4, 0.15, flight, 0.2, 0.35]
}

/// A standing jump: crouch, push off, a ballistic flight whose hips rise
/// `params.height` (take-off speed `√(2 g h)`, flight time `2√(2h/g)`,
/// the hips' height `y₀ + v t − g t²/2` exactly at every key of the
/// flight), a landing that absorbs the fall in the knees, and recovery.
/// Not cyclic: play it clamped.
///
/// # Errors
/// [`RigError::Parameter`] for a height outside `(0, 3]` m, a distance
/// outside `[0, 5]` m or a rate outside `[10, 1000]` keys/s;
/// [`RigError::Count`] when `skeleton` is not the built-in humanoid.
pub fn jump(skeleton: &Skeleton, params: &JumpParams) -> Result<Clip, RigError> {
    check_humanoid(skeleton)?;
    if !(params.height.is_finite() && params.height > 0.0 && params.height <= 3.0) {
        return validate::scalar("jump height", "in (0, 3] m", f64::from(params.height));
    }
    if !(params.distance.is_finite() && (0.0..=5.0).contains(&params.distance)) {
        return validate::scalar("jump distance", "in [0, 5] m", f64::from(params.distance));
    }
    if !(params.rate.is_finite() && (10.0..=1000.0).contains(&params.rate)) {
        return validate::scalar("jump rate", "in [10, 1000] keys/s", f64::from(params.rate));
    }
    let [crouch, push, flight, land, recover] = jump_phases(params);
    let total = crouch + push + flight + land + recover;
    let v = (2.0 * GRAVITY * params.height).sqrt();
    let depth = 0.22;
    // Crouch amount c in [0, 1] → hips down by depth·c, knees 2·70°·c.
    let crouched = |c: f32| {
        let mut r = vec![Quat::IDENTITY; JOINTS.len()];
        for side in ["l", "r"] {
            r[index(&format!("thigh_{side}"))] = forward(70.0 * c);
            r[index(&format!("shin_{side}"))] = Quat::from_rotation_x((120.0 * c).to_radians());
            r[index(&format!("foot_{side}"))] = forward(-50.0 * c);
            r[index(&format!("upper_arm_{side}"))] = forward(-40.0 * c);
        }
        r[index("spine")] = forward(-25.0 * c).conjugate();
        r
    };
    let smooth = |s: f32| {
        let s = s.clamp(0.0, 1.0);
        s * s * (3.0 - 2.0 * s)
    };
    let key_count = (total * params.rate).ceil().max(2.0);
    let n = key_count as usize;
    let mut times: Vec<f32> = Vec::with_capacity(n + 1);
    for k in 0..=n {
        times.push(total * k as f32 / n as f32);
    }
    // Make sure take-off and touch-down are keys, so the flight keys are exact.
    let (t_off, t_down) = (crouch + push, crouch + push + flight);
    for t in [t_off, t_down] {
        if let Some(k) = times.iter().position(|&x| (x - t).abs() < 0.5 / params.rate) {
            times[k] = t;
        }
    }
    times.dedup_by(|a, b| *a <= *b);
    let poses: Vec<_> = times
        .iter()
        .map(|&t| {
            let base = HIP_HEIGHT;
            if t < crouch {
                let c = smooth(t / crouch);
                (crouched(c), Vec3::new(0.0, base - depth * c, 0.0))
            } else if t < t_off {
                let s = smooth((t - crouch) / push);
                let mut r = crouched(1.0 - s);
                for side in ["l", "r"] {
                    r[index(&format!("upper_arm_{side}"))] = forward(-40.0 + 190.0 * s);
                }
                (r, Vec3::new(0.0, base - depth * (1.0 - s), 0.0))
            } else if t <= t_down {
                let tf = t - t_off;
                let y = base + v * tf - 0.5 * GRAVITY * tf * tf;
                let tuck = (PI * tf / flight).sin();
                let mut r = crouched(0.35 * tuck);
                for side in ["l", "r"] {
                    r[index(&format!("upper_arm_{side}"))] = forward(150.0 - 60.0 * tf / flight);
                }
                (r, Vec3::new(0.0, y, params.distance * tf / flight))
            } else if t < t_down + land {
                let c = 0.8 * smooth((t - t_down) / land);
                let mut r = crouched(c);
                for side in ["l", "r"] {
                    r[index(&format!("upper_arm_{side}"))] = forward(90.0 - 60.0 * c);
                }
                (r, Vec3::new(0.0, base - depth * c, params.distance))
            } else {
                let c = 0.8 * (1.0 - smooth((t - t_down - land) / recover));
                let mut r = crouched(c);
                for side in ["l", "r"] {
                    r[index(&format!("upper_arm_{side}"))] = forward(42.0 * c);
                }
                (r, Vec3::new(0.0, base - depth * c, params.distance))
            }
        })
        .collect();
    // The flight is ballistic: linear keys there would be chords, cubic
    // keys with central-difference tangents are exact for a parabola.
    keyed_clip("jump", skeleton, &times, &poses, false)
}

/// Parameters of a fall.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct FallParams {
    /// The initial forward lean, radians (the smaller, the longer the
    /// body balances before it topples).
    pub lean: f32,
    /// Keys per second.
    pub rate: f32,
}

impl Default for FallParams {
    /// A 3° lean, 60 keys per second.
    fn default() -> Self {
        Self { lean: 3f32.to_radians(), rate: 60.0 }
    }
}

/// The time a rigid body of uniform rod mass, standing on pivots at its
/// feet with its centre of mass at height `hip_height`'s rod length `L`,
/// takes to topple from `lean` to lying flat: `θ'' = (3g / 2L) sin θ`,
/// integrated with fourth-order Runge–Kutta at 1/2000 s steps; returns the
/// angle samples `(t, θ)` at `rate` per second, the last at 90°.
fn topple(lean: f32, rate: f32) -> Vec<(f32, f32)> {
    let length = f64::from(HIP_HEIGHT - ANKLE_HEIGHT) * 2.0;
    let k = 3.0 * f64::from(GRAVITY) / (2.0 * length);
    let f = |th: f64| k * th.sin();
    let h = 1.0 / 2000.0;
    let (mut t, mut th, mut w) = (0.0f64, f64::from(lean), 0.0f64);
    let mut out = vec![(0.0f32, lean)];
    let every = 1.0 / f64::from(rate);
    let mut next = every;
    while th < std::f64::consts::FRAC_PI_2 && t < 30.0 {
        let (k1t, k1w) = (w, f(th));
        let (k2t, k2w) = (w + 0.5 * h * k1w, f(th + 0.5 * h * k1t));
        let (k3t, k3w) = (w + 0.5 * h * k2w, f(th + 0.5 * h * k2t));
        let (k4t, k4w) = (w + h * k3w, f(th + h * k3t));
        th += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
        w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
        t += h;
        if t >= next - 1e-12 && th < std::f64::consts::FRAC_PI_2 {
            out.push((t as f32, th as f32));
            next += every;
        }
    }
    out.push((t as f32, FRAC_PI_2));
    out
}

/// Falling over forwards: the body stiffens and topples about its ankles
/// as a rigid rod (`θ'' = (3g / 2L) sin θ` from `params.lean`, the hips'
/// path the arc of radius hips-to-ankle), the arms come forward to brace,
/// and it lies face down at the end. Not cyclic: play it clamped.
///
/// # Errors
/// [`RigError::Parameter`] for a lean outside `[0.5°, 45°]` or a rate
/// outside `[10, 1000]` keys/s; [`RigError::Count`] when `skeleton` is not
/// the built-in humanoid.
pub fn fall_over(skeleton: &Skeleton, params: &FallParams) -> Result<Clip, RigError> {
    check_humanoid(skeleton)?;
    if !(params.lean.is_finite() && (0.5f32.to_radians()..=FRAC_PI_2 / 2.0).contains(&params.lean))
    {
        return validate::scalar("fall lean", "in [0.5°, 45°] (radians)", f64::from(params.lean));
    }
    if !(params.rate.is_finite() && (10.0..=1000.0).contains(&params.rate)) {
        return validate::scalar("fall rate", "in [10, 1000] keys/s", f64::from(params.rate));
    }
    let samples = topple(params.lean, params.rate);
    let radius = HIP_HEIGHT - ANKLE_HEIGHT;
    let pivot = Vec3::new(0.0, ANKLE_HEIGHT, 0.0);
    let times: Vec<f32> = samples.iter().map(|s| s.0).collect();
    let poses: Vec<_> = samples
        .iter()
        .map(|&(_, th)| {
            let s = th / FRAC_PI_2;
            let mut r = vec![Quat::IDENTITY; JOINTS.len()];
            r[0] = Quat::from_rotation_x(th);
            for side in ["l", "r"] {
                r[index(&format!("upper_arm_{side}"))] = forward(120.0 * s);
                r[index(&format!("forearm_{side}"))] = forward(30.0 * s);
                r[index(&format!("foot_{side}"))] = forward(-th.to_degrees());
            }
            r[index("neck")] = forward(-30.0 * s).conjugate();
            (r, pivot + Vec3::new(0.0, th.cos(), th.sin()) * radius)
        })
        .collect();
    keyed_clip("fall_over", skeleton, &times, &poses, false)
}

/// The body of the humanoid: one closed lathe per bone (a capsule-like
/// profile of revolution along the bone, slightly bulging), the head an
/// ellipsoid, every part tessellated by the one tessellator and bound
/// rigidly to the joint that moves it ([`lathe_body`]). `segments` sets
/// the lathes' resolution (at least 6; 16 is smooth).
///
/// # Errors
/// [`RigError::Count`] when `skeleton` is not the built-in humanoid; as
/// [`lathe_body`].
pub fn body(skeleton: &Skeleton, segments: usize) -> Result<(Mesh, SkinWeights), RigError> {
    check_humanoid(skeleton)?;
    // (joint that moves the part, tip joint, radius at start, at end)
    const PARTS: [(&str, &str, f32, f32); 21] = [
        ("hips", "spine", 0.15, 0.14),
        ("spine", "chest", 0.14, 0.15),
        ("chest", "neck", 0.17, 0.12),
        ("neck", "head", 0.05, 0.05),
        ("head", "head_end", 0.11, 0.10),
        ("upper_arm_l", "forearm_l", 0.055, 0.045),
        ("forearm_l", "forearm_twist_l", 0.045, 0.04),
        ("forearm_twist_l", "hand_l", 0.04, 0.033),
        ("hand_l", "hand_end_l", 0.04, 0.03),
        ("upper_arm_r", "forearm_r", 0.055, 0.045),
        ("forearm_r", "forearm_twist_r", 0.045, 0.04),
        ("forearm_twist_r", "hand_r", 0.04, 0.033),
        ("hand_r", "hand_end_r", 0.04, 0.03),
        ("thigh_l", "shin_l", 0.085, 0.06),
        ("shin_l", "foot_l", 0.06, 0.042),
        ("foot_l", "toes_l", 0.045, 0.04),
        ("toes_l", "toes_end_l", 0.035, 0.025),
        ("thigh_r", "shin_r", 0.085, 0.06),
        ("shin_r", "foot_r", 0.06, 0.042),
        ("foot_r", "toes_r", 0.045, 0.04),
        ("toes_r", "toes_end_r", 0.035, 0.025),
    ];
    let parts: Vec<LimbPart> = PARTS
        .iter()
        .map(|&(joint, tip, r0, r1)| LimbPart {
            joint: index(joint),
            tip: index(tip),
            radii: (r0, r1),
            // The hips' part reaches down to the thighs.
            extend: if joint == "hips" { 0.08 } else { 0.0 },
        })
        .collect();
    lathe_body(skeleton, &parts, segments)
}

/// One limb of a [`lathe_body`]: a lathe from joint `joint` to joint `tip`
/// in the rest pose, moved by `joint`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbPart {
    /// The joint that moves the part (its start).
    pub joint: usize,
    /// The joint the part reaches (its end).
    pub tip: usize,
    /// Radius at the start and at the end, metres.
    pub radii: (f32, f32),
    /// How far the part reaches back past its start, metres.
    pub extend: f32,
}

/// A body of closed lathes, one per [`LimbPart`]: the profile runs from
/// `0.6 r₀` behind the start to `0.6 r₁` past the end, closed on the axis
/// at both ends, a cubic B-spline through a taper with a 12 % bulge; each
/// part is tessellated (`segments` around, `max(segments, 8)` along) and
/// its vertices bound rigidly to its joint. Returns the mesh (a triangle
/// list) and its skin weights.
///
/// # Errors
/// [`RigError::Parameter`] for `segments` outside `6..=256`, a radius that
/// is not positive and finite or an `extend` that is negative;
/// [`RigError::JointIndex`] for a part's joint out of range;
/// [`RigError::ZeroLengthBone`] for a part whose ends coincide;
/// [`RigError::Geometry`] if a part cannot be built or tessellated within
/// the limits in force.
pub fn lathe_body(
    skeleton: &Skeleton,
    parts: &[LimbPart],
    segments: usize,
) -> Result<(Mesh, SkinWeights), RigError> {
    if !(6..=256).contains(&segments) {
        return validate::count("body segments", "in 6..=256", segments);
    }
    let rest = skeleton.rest_matrices();
    let mut mesh = Mesh::default();
    let mut owner: Vec<u32> = Vec::new();
    let options = TessellationOptions::uniform(segments, segments.max(8));
    for (k, part) in parts.iter().enumerate() {
        for (field, j) in [("joint", part.joint), ("tip", part.tip)] {
            if j >= skeleton.len() {
                return Err(RigError::JointIndex {
                    field: format!("parts[{k}].{field}"),
                    index: j,
                    count: skeleton.len(),
                });
            }
        }
        for r in [part.radii.0, part.radii.1] {
            validate::positive("part radius", f64::from(r))?;
        }
        validate::non_negative("part extend", f64::from(part.extend))?;
        let name = skeleton.name(part.joint);
        let geometry = |e: &dyn std::fmt::Display| RigError::Geometry {
            part: name.into(),
            message: e.to_string(),
        };
        let (a, b) = (rest[part.joint].w_axis.truncate(), rest[part.tip].w_axis.truncate());
        let len = (b - a).length();
        if !(len > 1e-6) {
            return Err(RigError::ZeroLengthBone { joint: skeleton.name(part.tip).into() });
        }
        let axis = (b - a) / len;
        let a = a - axis * part.extend;
        let (r0, r1, l) =
            (f64::from(part.radii.0), f64::from(part.radii.1), f64::from(len + part.extend));
        let radius = |x: f64| r0 + (r1 - r0) * (x / l).clamp(0.0, 1.0);
        let mut pts = vec![DVec2::new(-0.6 * r0, 0.0)];
        for i in 0..=8 {
            let x = l * f64::from(i) / 8.0;
            let bulge = 1.0 + 0.12 * (std::f64::consts::PI * (x / l)).sin();
            pts.push(DVec2::new(x, radius(x) * bulge));
        }
        pts.push(DVec2::new(l + 0.6 * r1, 0.0));
        let profile = Profile::spline(3, pts).map_err(|e| geometry(&e))?;
        let lathe =
            Lathe::new(profile, LatheOptions::DEFAULT.with_axis(a.as_dvec3(), axis.as_dvec3()))
                .map_err(|e| geometry(&e))?;
        let mut piece = Mesh::default();
        lathe.tessellate(&options, &mut piece).map_err(|e| geometry(&e))?;
        let piece = piece.to_triangle_list();
        let joint = u32::try_from(part.joint).unwrap_or(u32::MAX);
        owner.extend(std::iter::repeat_n(joint, piece.positions.len()));
        mesh.append(&piece).map_err(|e| geometry(&e))?;
    }
    let weights = SkinWeights::rigid(&owner, skeleton.len())?;
    Ok((mesh, weights))
}

/// A body for any skeleton: one [`lathe_body`] part per bone (from every
/// joint to each child), radii a tenth of the bone's length at the start
/// and a fifteenth at the end, at least `min_radius` — a stick figure for
/// skeletons read from motion-capture files.
///
/// # Errors
/// As [`lathe_body`] (bones of zero length are skipped, not refused);
/// [`RigError::Count`] when the skeleton has no bone at all.
pub fn bone_body(
    skeleton: &Skeleton,
    segments: usize,
    min_radius: f32,
) -> Result<(Mesh, SkinWeights), RigError> {
    validate::positive("body min radius", f64::from(min_radius))?;
    let rest = skeleton.rest_matrices();
    let mut parts = Vec::new();
    for c in 0..skeleton.len() {
        let Some(j) = skeleton.parent(c) else { continue };
        let len = (rest[c].w_axis - rest[j].w_axis).truncate().length();
        if len <= 1e-6 {
            continue;
        }
        parts.push(LimbPart {
            joint: j,
            tip: c,
            radii: ((0.1 * len).max(min_radius), (len / 15.0).max(min_radius)),
            extend: 0.0,
        });
    }
    if parts.is_empty() {
        return Err(RigError::Count {
            field: "bones of non-zero length".into(),
            expected: 1,
            got: 0,
        });
    }
    lathe_body(skeleton, &parts, segments)
}
