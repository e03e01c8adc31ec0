//! Biovision Hierarchy (BVH) motion capture: the text format of a skeleton
//! (`HIERARCHY`) and its per-frame channels (`MOTION`), as Biovision
//! defined it and as the CMU, Mixamo and Blender exporters write it.
//!
//! ```text
//! HIERARCHY
//! ROOT hips
//! {
//!   OFFSET 0 0 0
//!   CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//!   JOINT spine
//!   {
//!     OFFSET 0 10 0
//!     CHANNELS 3 Zrotation Xrotation Yrotation
//!     End Site
//!     {
//!       OFFSET 0 10 0
//!     }
//!   }
//! }
//! MOTION
//! Frames: 2
//! Frame Time: 0.0333333
//! 0 90 0  0 0 0  0 0 0
//! 0 90 0  10 0 0  0 90 0
//! ```
//!
//! Conventions (the usual ones):
//!
//! * A joint's `OFFSET` is its rest translation from its parent. Position
//!   channels, where a joint has them, replace the offset's coordinates for
//!   that frame (files that give every joint six channels repeat the
//!   offsets there).
//! * Rotations are in degrees, composed in the order the channels list
//!   them, intrinsic: `Zrotation Xrotation Yrotation` is `R = Rz · Rx · Ry`.
//! * An `End Site` becomes a leaf joint named `<parent>_end` with its
//!   offset as rest translation and no channels.
//! * Frame `k` is at time `k · Frame Time`; tracks are [`Interpolation::Linear`]
//!   (slerp for rotations).

use super::clip::{Clip, Interpolation, JointTracks, Track, Wrap};
use super::skeleton::{Joint, Pose, Skeleton};
use crate::error::RigError;
use crate::limits::Limits;
use glam::{DMat3, DQuat, Quat, Vec3};

/// One channel of a BVH joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BvhChannel {
    /// `Xposition`.
    XPosition,
    /// `Yposition`.
    YPosition,
    /// `Zposition`.
    ZPosition,
    /// `Xrotation` (degrees).
    XRotation,
    /// `Yrotation` (degrees).
    YRotation,
    /// `Zrotation` (degrees).
    ZRotation,
}

impl BvhChannel {
    /// The channel's name in a file (`"Zrotation"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::XPosition => "Xposition",
            Self::YPosition => "Yposition",
            Self::ZPosition => "Zposition",
            Self::XRotation => "Xrotation",
            Self::YRotation => "Yrotation",
            Self::ZRotation => "Zrotation",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "Xposition" => Self::XPosition,
            "Yposition" => Self::YPosition,
            "Zposition" => Self::ZPosition,
            "Xrotation" => Self::XRotation,
            "Yrotation" => Self::YRotation,
            "Zrotation" => Self::ZRotation,
            _ => return None,
        })
    }

    fn is_position(self) -> bool {
        matches!(self, Self::XPosition | Self::YPosition | Self::ZPosition)
    }
}

/// A parsed BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// The joints, in the file's order (which is parents first), End Sites
    /// included as `<parent>_end` leaves.
    pub skeleton: Skeleton,
    /// The motion: per joint with channels a rotation track and, with
    /// position channels, a translation track; one key per frame.
    pub clip: Clip,
    /// Seconds per frame (`Frame Time:`).
    pub frame_time: f32,
    /// How many frames (`Frames:`).
    pub frames: usize,
    /// Each joint's channels in file order (empty for End Sites).
    pub channels: Vec<Vec<BvhChannel>>,
}

/// Words of the hierarchy with their one-based line numbers; braces are
/// words of their own even when written against a name.
struct Words<'a> {
    words: Vec<(&'a str, usize)>,
    at: usize,
    /// The line after the last word (for errors at the end).
    end_line: usize,
}

impl<'a> Words<'a> {
    fn next(&mut self) -> Option<(&'a str, usize)> {
        let w = self.words.get(self.at).copied();
        self.at += usize::from(w.is_some());
        w
    }

    fn peek(&self) -> Option<(&'a str, usize)> {
        self.words.get(self.at).copied()
    }

    fn expect(&mut self, what: &str) -> Result<usize, RigError> {
        match self.next() {
            Some((w, line)) if w == what => Ok(line),
            Some((w, line)) => Err(parse(line, format!("expected {what:?}, found {w:?}"))),
            None => {
                Err(parse(self.end_line, format!("expected {what:?}, found the end of the file")))
            }
        }
    }

    fn word(&mut self, what: &str) -> Result<(&'a str, usize), RigError> {
        self.next().ok_or_else(|| {
            parse(self.end_line, format!("expected {what}, found the end of the file"))
        })
    }

    fn number(&mut self, what: &str) -> Result<f32, RigError> {
        let (w, line) = self.word(what)?;
        number(w, line, what)
    }
}

fn parse(line: usize, message: String) -> RigError {
    RigError::Parse { line, message }
}

fn number(w: &str, line: usize, what: &str) -> Result<f32, RigError> {
    match w.parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(parse(line, format!("{what} must be finite, found {w:?}"))),
        Err(_) => Err(parse(line, format!("expected {what} (a number), found {w:?}"))),
    }
}

const KEYWORDS: [&str; 7] = ["ROOT", "JOINT", "End", "OFFSET", "CHANNELS", "{", "}"];

/// One joint being read.
struct Pending {
    name: String,
    parent: Option<usize>,
    offset: Vec3,
    channels: Vec<BvhChannel>,
}

/// Parse a BVH file.
///
/// # Errors
/// [`RigError::Parse`] naming the one-based line for: a missing
/// `HIERARCHY`, `MOTION`, `Frames:` or `Frame Time:`; a missing or stray
/// brace; a `CHANNELS` count that is not 0 to 6 or does not match the names
/// that follow; an unknown channel name or a channel listed twice; a
/// non-numeric, NaN or infinite number; a frame line with the wrong count
/// of numbers; fewer frame lines than `Frames:` (named at the line after
/// the last); nesting deeper than [`Limits::max_nesting`]. [`RigError::Limit`]
/// for input longer than [`Limits::max_file_bytes`], more joints than
/// [`Limits::max_joints`], frames × joints over [`Limits::max_keys`].
/// Skeleton errors (two joints of one name) as [`Skeleton::new`].
pub fn parse_bvh(text: &str) -> Result<Bvh, RigError> {
    let limits = Limits::current();
    Limits::check("max_file_bytes", "BVH text bytes", text.len() as u64, limits.max_file_bytes)?;
    let lines: Vec<&str> = text.lines().collect();
    // The hierarchy runs up to the line starting with MOTION.
    let motion_line =
        lines.iter().position(|l| l.split_whitespace().next() == Some("MOTION")).ok_or_else(
            || parse(lines.len() + 1, "expected \"MOTION\", found the end of the file".into()),
        )?;
    let mut words = Vec::new();
    for (k, l) in lines[..motion_line].iter().enumerate() {
        for w in l.split_whitespace() {
            // Split braces written against other characters.
            let mut rest = w;
            while !rest.is_empty() {
                match rest.find(['{', '}']) {
                    Some(0) => {
                        words.push((&rest[..1], k + 1));
                        rest = &rest[1..];
                    }
                    Some(i) => {
                        words.push((&rest[..i], k + 1));
                        rest = &rest[i..];
                    }
                    None => {
                        words.push((rest, k + 1));
                        rest = "";
                    }
                }
            }
        }
    }
    let mut words = Words { words, at: 0, end_line: motion_line + 1 };
    words.expect("HIERARCHY")?;
    let mut joints: Vec<Pending> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let max_joints = limits.max_joints;
    let push_joint = |joints: &mut Vec<Pending>, p: Pending| -> Result<usize, RigError> {
        Limits::check("max_joints", "BVH joints", joints.len() as u64 + 1, max_joints as u64)?;
        joints.push(p);
        Ok(joints.len() - 1)
    };
    loop {
        let Some((w, line)) = words.next() else {
            if let Some(&j) = stack.last() {
                return Err(parse(
                    motion_line + 1,
                    format!("expected \"}}\" closing joint {:?} before MOTION", joints[j].name),
                ));
            }
            break;
        };
        match w {
            "ROOT" | "JOINT" => {
                if (w == "ROOT") != stack.is_empty() {
                    let m = if w == "ROOT" {
                        format!(
                            "ROOT inside joint {:?}; expected JOINT",
                            joints[stack[stack.len() - 1]].name
                        )
                    } else {
                        "JOINT outside any ROOT".to_owned()
                    };
                    return Err(parse(line, m));
                }
                let (name, name_line) = words.word("a joint name")?;
                if KEYWORDS.contains(&name) {
                    return Err(parse(
                        name_line,
                        format!("expected a joint name after {w}, found {name:?}"),
                    ));
                }
                words.expect("{")?;
                if stack.len() >= limits.max_nesting {
                    return Err(parse(
                        line,
                        format!("joints nested deeper than max_nesting = {}", limits.max_nesting),
                    ));
                }
                let j = push_joint(
                    &mut joints,
                    Pending {
                        name: name.to_owned(),
                        parent: stack.last().copied(),
                        offset: Vec3::ZERO,
                        channels: Vec::new(),
                    },
                )?;
                stack.push(j);
            }
            "End" => {
                let Some(&parent) = stack.last() else {
                    return Err(parse(line, "End Site outside any joint".into()));
                };
                words.expect("Site")?;
                words.expect("{")?;
                words.expect("OFFSET")?;
                let mut o = [0.0; 3];
                for x in &mut o {
                    *x = words.number("an OFFSET coordinate")?;
                }
                words.expect("}")?;
                let name = format!("{}_end", joints[parent].name);
                push_joint(
                    &mut joints,
                    Pending {
                        name,
                        parent: Some(parent),
                        offset: Vec3::from_array(o),
                        channels: Vec::new(),
                    },
                )?;
            }
            "OFFSET" => {
                let Some(&j) = stack.last() else {
                    return Err(parse(line, "OFFSET outside any joint".into()));
                };
                let mut o = [0.0; 3];
                for x in &mut o {
                    *x = words.number("an OFFSET coordinate")?;
                }
                joints[j].offset = Vec3::from_array(o);
            }
            "CHANNELS" => {
                let Some(&j) = stack.last() else {
                    return Err(parse(line, "CHANNELS outside any joint".into()));
                };
                let (c, _) = words.word("a channel count")?;
                let n = match c.parse::<usize>() {
                    Ok(n) if n <= 6 => n,
                    _ => {
                        return Err(parse(
                            line,
                            format!("expected a channel count of 0 to 6, found {c:?}"),
                        ))
                    }
                };
                let mut channels = Vec::with_capacity(n);
                for k in 0..n {
                    let next = words.peek();
                    match next {
                        Some((name, l)) if !KEYWORDS.contains(&name) => {
                            words.next();
                            let ch = BvhChannel::parse(name).ok_or_else(|| {
                                parse(l, format!("unknown channel {name:?} (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)"))
                            })?;
                            if channels.contains(&ch) {
                                return Err(parse(l, format!("channel {name} listed twice")));
                            }
                            channels.push(ch);
                        }
                        _ => {
                            return Err(parse(
                                line,
                                format!("CHANNELS {n} lists {k} channel names"),
                            ))
                        }
                    }
                }
                if let Some((name, l)) = words.peek() {
                    if l == line && !KEYWORDS.contains(&name) {
                        return Err(parse(
                            line,
                            format!("CHANNELS {n} lists more than {n} channel names"),
                        ));
                    }
                }
                joints[j].channels = channels;
            }
            "}" => {
                if stack.pop().is_none() {
                    return Err(parse(line, "\"}\" without an open joint".into()));
                }
            }
            other => return Err(parse(line, format!("unexpected {other:?} in the hierarchy"))),
        }
    }
    if joints.is_empty() {
        return Err(parse(motion_line + 1, "no ROOT before MOTION".into()));
    }

    // MOTION: Frames, Frame Time, then the frame lines (blank lines skipped).
    let mut rest =
        lines.iter().enumerate().skip(motion_line + 1).filter(|(_, l)| !l.trim().is_empty());
    let end = lines.len() + 1;
    let after_motion = lines[motion_line].split_whitespace().nth(1);
    if let Some(w) = after_motion {
        return Err(parse(motion_line + 1, format!("unexpected {w:?} after MOTION")));
    }
    let (k, l) = rest
        .next()
        .ok_or_else(|| parse(end, "expected \"Frames:\", found the end of the file".into()))?;
    let frames = match l.trim().strip_prefix("Frames:").map(str::trim) {
        Some(n) => n
            .parse::<usize>()
            .map_err(|_| parse(k + 1, format!("expected a frame count, found {n:?}")))?,
        None => return Err(parse(k + 1, format!("expected \"Frames: N\", found {:?}", l.trim()))),
    };
    let (k, l) = rest
        .next()
        .ok_or_else(|| parse(end, "expected \"Frame Time:\", found the end of the file".into()))?;
    let frame_time = match l.trim().strip_prefix("Frame Time:").map(str::trim) {
        Some(t) => {
            let dt = number(t, k + 1, "the frame time")?;
            if dt <= 0.0 {
                return Err(parse(k + 1, format!("the frame time must be positive, found {t:?}")));
            }
            dt
        }
        None => {
            return Err(parse(k + 1, format!("expected \"Frame Time: dt\", found {:?}", l.trim())))
        }
    };
    let animated: Vec<usize> =
        (0..joints.len()).filter(|&j| !joints[j].channels.is_empty()).collect();
    Limits::check(
        "max_keys",
        "BVH frames × animated joints",
        (frames as u64).saturating_mul(animated.len().max(1) as u64),
        limits.max_keys as u64,
    )?;
    let width: usize = joints.iter().map(|j| j.channels.len()).sum();
    let mut values: Vec<f32> = Vec::with_capacity(frames.saturating_mul(width).min(1 << 24));
    let mut read = 0;
    let mut last_line = motion_line + 1;
    for (k, l) in rest.by_ref() {
        if read == frames {
            return Err(parse(k + 1, format!("more frame lines than Frames: {frames}")));
        }
        let before = values.len();
        for w in l.split_whitespace() {
            if values.len() - before == width {
                return Err(parse(k + 1, format!("frame {read} has more than {width} numbers")));
            }
            values.push(number(w, k + 1, "a channel value")?);
        }
        if values.len() - before != width {
            return Err(parse(
                k + 1,
                format!("frame {read} has {} numbers, expected {width}", values.len() - before),
            ));
        }
        read += 1;
        last_line = k + 1;
    }
    if read < frames {
        return Err(parse(last_line + 1, format!("expected {frames} frames, found {read}")));
    }

    let channels: Vec<Vec<BvhChannel>> = joints.iter().map(|j| j.channels.clone()).collect();
    let skeleton = Skeleton::new(
        joints.into_iter().map(|p| Joint::new(p.name, p.parent, p.offset)).collect(),
    )?;
    let times: Vec<f32> = (0..frames).map(|k| (k as f64 * f64::from(frame_time)) as f32).collect();
    let mut tracks = Vec::new();
    if frames > 0 {
        let mut column = 0;
        for (j, chans) in channels.iter().enumerate() {
            if chans.is_empty() {
                continue;
            }
            let offset = skeleton.rest()[j].translation;
            let has_position = chans.iter().any(|c| c.is_position());
            let mut translations = Vec::with_capacity(if has_position { frames } else { 0 });
            let mut rotations = Vec::with_capacity(frames);
            for f in 0..frames {
                let row = &values[f * width + column..f * width + column + chans.len()];
                let mut t = offset;
                let mut q = DQuat::IDENTITY;
                for (&c, &x) in chans.iter().zip(row) {
                    let a = f64::from(x).to_radians();
                    match c {
                        BvhChannel::XPosition => t.x = x,
                        BvhChannel::YPosition => t.y = x,
                        BvhChannel::ZPosition => t.z = x,
                        BvhChannel::XRotation => q *= DQuat::from_rotation_x(a),
                        BvhChannel::YRotation => q *= DQuat::from_rotation_y(a),
                        BvhChannel::ZRotation => q *= DQuat::from_rotation_z(a),
                    }
                }
                if has_position {
                    translations.push(t);
                }
                rotations.push(q.normalize().as_quat().normalize());
            }
            column += chans.len();
            let name = skeleton.name(j);
            let mut jt = JointTracks::new(j);
            if has_position {
                jt.translation = Some(Track::new(
                    &format!("BVH joint {name:?} position"),
                    times.clone(),
                    translations,
                    Interpolation::Linear,
                )?);
            }
            jt.rotation = Some(Track::new(
                &format!("BVH joint {name:?} rotation"),
                times.clone(),
                rotations,
                Interpolation::Linear,
            )?);
            tracks.push(jt);
        }
    }
    let clip = Clip::new("bvh", &skeleton, tracks)?;
    Ok(Bvh { skeleton, clip, frame_time, frames, channels })
}

/// Euler angles `(z, x, y)` in degrees with `R = Rz(z) · Rx(x) · Ry(y)`,
/// computed in `f64` from the rotation matrix: `x = asin(m₂₁)`,
/// `z = atan2(−m₀₁, m₁₁)`, `y = atan2(−m₂₀, m₂₂)`; at gimbal lock
/// (`|m₂₁| ≈ 1`) `y = 0` and `z` takes the whole turn about the shared axis.
#[must_use]
pub fn euler_zxy_degrees(q: Quat) -> [f64; 3] {
    let q = q.as_dquat().normalize();
    let m = DMat3::from_quat(q);
    // m.col(c)[r] is row r, column c.
    let e = |r: usize, c: usize| m.col(c)[r];
    let s = e(2, 1).clamp(-1.0, 1.0);
    let x = s.asin();
    let (z, y) = if s.abs() < 1.0 - 1e-12 {
        ((-e(0, 1)).atan2(e(1, 1)), (-e(2, 0)).atan2(e(2, 2)))
    } else {
        // Rz·Rx(±90°): the first column is (cos z, sin z, 0).
        (e(1, 0).atan2(e(0, 0)), 0.0)
    };
    [z.to_degrees(), x.to_degrees(), y.to_degrees()]
}

/// Write `clip` on `skeleton` as BVH: `frames` frames sampled at
/// `k · frame_time` (clamped at the clip's end).
///
/// Every joint that is not written as an End Site gets
/// `Zrotation Xrotation Yrotation` channels (rotations from
/// [`euler_zxy_degrees`]), preceded by `Xposition Yposition Zposition` for
/// roots and for joints with a translation track. A leaf joint without
/// tracks is written as an `End Site` (it reads back as `<parent>_end`).
/// Joints are written depth first, so a skeleton whose order is not depth
/// first reads back in another order (find joints by name). BVH has no
/// scale and no rest rotation: scale tracks are dropped, and rest
/// rotations are written into every frame's rotation channels. Numbers are
/// written with the shortest representation that reads back to the same
/// `f32`.
///
/// # Errors
/// [`RigError::Parameter`] for a frame time that is not positive and finite
/// or no frames; [`RigError::Limit`] for frames × joints past
/// [`Limits::max_keys`].
pub fn write_bvh(
    skeleton: &Skeleton,
    clip: &Clip,
    frame_time: f32,
    frames: usize,
) -> Result<String, RigError> {
    use std::fmt::Write as _;
    crate::validate::positive("frame_time", f64::from(frame_time))?;
    if frames == 0 {
        return crate::validate::count("frames", "at least 1", 0);
    }
    Limits::check(
        "max_keys",
        "BVH frames × joints",
        (frames as u64).saturating_mul(skeleton.len() as u64),
        Limits::current().max_keys as u64,
    )?;
    let n = skeleton.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for j in 0..n {
        if let Some(p) = skeleton.parent(j) {
            children[p].push(j);
        }
    }
    let tracked = |j: usize| {
        clip.joint_tracks(j).is_some_and(|t| t.translation.is_some() || t.rotation.is_some())
    };
    let end_site = |j: usize| skeleton.parent(j).is_some() && children[j].is_empty() && !tracked(j);
    let positioned = |j: usize| {
        skeleton.parent(j).is_none()
            || clip.joint_tracks(j).is_some_and(|t| t.translation.is_some())
    };
    let mut out = String::from("HIERARCHY\n");
    let mut order = Vec::with_capacity(n);
    // Depth-first, iterative: (joint, depth, opening) entries; a closing
    // entry writes the brace.
    let mut stack: Vec<(usize, usize, bool)> =
        (0..n).filter(|&j| skeleton.parent(j).is_none()).rev().map(|j| (j, 0, true)).collect();
    while let Some((j, depth, open)) = stack.pop() {
        let pad = "  ".repeat(depth);
        if !open {
            let _ = writeln!(out, "{pad}}}");
            continue;
        }
        let o = skeleton.rest()[j].translation;
        if end_site(j) {
            let _ = writeln!(
                out,
                "{pad}End Site\n{pad}{{\n{pad}  OFFSET {} {} {}\n{pad}}}",
                o.x, o.y, o.z
            );
            continue;
        }
        let kind = if skeleton.parent(j).is_none() { "ROOT" } else { "JOINT" };
        let _ = writeln!(
            out,
            "{pad}{kind} {}\n{pad}{{\n{pad}  OFFSET {} {} {}",
            skeleton.name(j),
            o.x,
            o.y,
            o.z
        );
        if positioned(j) {
            let _ = writeln!(
                out,
                "{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
            );
        } else {
            let _ = writeln!(out, "{pad}  CHANNELS 3 Zrotation Xrotation Yrotation");
        }
        order.push(j);
        stack.push((j, depth, false));
        for &c in children[j].iter().rev() {
            stack.push((c, depth + 1, true));
        }
    }
    let _ = writeln!(out, "MOTION\nFrames: {frames}\nFrame Time: {frame_time}");
    let mut pose = Pose::rest(skeleton);
    let mut cursor = super::clip::ClipCursor::default();
    for k in 0..frames {
        let t = (k as f64 * f64::from(frame_time)) as f32;
        clip.sample_into(t, Wrap::Clamp, &mut cursor, &mut pose);
        let mut first = true;
        for &j in &order {
            let mut put = |x: f32| {
                if !first {
                    out.push(' ');
                }
                first = false;
                let _ = write!(out, "{x}");
            };
            if positioned(j) {
                let p = pose.translations[j];
                put(p.x);
                put(p.y);
                put(p.z);
            }
            for a in euler_zxy_degrees(pose.rotations[j]) {
                put(a as f32);
            }
        }
        out.push('\n');
    }
    Ok(out)
}
