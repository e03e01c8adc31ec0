//! Animation clips: per-joint tracks of translation, rotation and scale,
//! sampled exactly as glTF 2.0 §3.11 "Animations" and its Appendix C
//! ("Animation Sampler Interpolation Modes") specify — `STEP`, `LINEAR`
//! (spherical linear interpolation on the short path for rotations) and
//! `CUBICSPLINE` (cubic Hermite with in- and out-tangents scaled by the key
//! interval; rotations normalised). Clips play looped or clamped, with a
//! cursor that makes forward playback constant time per sample, and root
//! motion can be taken out of a clip and reported.

use super::skeleton::{finite_vec3, unit_rotation, Pose, Skeleton};
use crate::error::RigError;
use crate::limits::Limits;
use glam::{Quat, Vec3};

/// How a track's values change between two keys (glTF's sampler
/// `interpolation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Interpolation {
    /// The value of the key before, held until the next key.
    Step,
    /// Linear interpolation; spherical (slerp, short path) for rotations.
    #[default]
    Linear,
    /// Cubic Hermite spline through the keys with an in- and an
    /// out-tangent per key (values stored in-tangent, value, out-tangent).
    CubicSpline,
}

/// The value types a track can hold.
pub trait TrackValue: Copy + std::fmt::Debug + PartialEq {
    /// Linear blend (slerp for rotations).
    fn lerp_value(a: Self, b: Self, s: f32) -> Self;
    /// `a·x + b·y` (the Hermite basis combination).
    fn combine(terms: [(f32, Self); 4]) -> Self;
    /// Post-process a sampled value (normalise rotations).
    fn finish(self) -> Self;
    /// Check a value read from outside; `tangent` for a cubic tangent,
    /// which need not be a unit quaternion.
    ///
    /// # Errors
    /// [`RigError::NotFinite`] or [`RigError::NotUnit`], naming `field`.
    fn check(self, field: impl FnOnce() -> String, tangent: bool) -> Result<Self, RigError>;
}

impl TrackValue for Vec3 {
    fn lerp_value(a: Self, b: Self, s: f32) -> Self {
        a.lerp(b, s)
    }
    fn combine(t: [(f32, Self); 4]) -> Self {
        t[0].1 * t[0].0 + t[1].1 * t[1].0 + t[2].1 * t[2].0 + t[3].1 * t[3].0
    }
    fn finish(self) -> Self {
        self
    }
    fn check(self, field: impl FnOnce() -> String, _tangent: bool) -> Result<Self, RigError> {
        finite_vec3(field, self)
    }
}

impl TrackValue for Quat {
    fn lerp_value(a: Self, b: Self, s: f32) -> Self {
        a.slerp(b, s)
    }
    fn combine(t: [(f32, Self); 4]) -> Self {
        let v = glam::Vec4::from(t[0].1) * t[0].0
            + glam::Vec4::from(t[1].1) * t[1].0
            + glam::Vec4::from(t[2].1) * t[2].0
            + glam::Vec4::from(t[3].1) * t[3].0;
        Quat::from_vec4(v)
    }
    fn finish(self) -> Self {
        let len = self.length();
        if len > 1e-12 && len.is_finite() {
            self / len
        } else {
            Quat::IDENTITY
        }
    }
    fn check(self, field: impl FnOnce() -> String, tangent: bool) -> Result<Self, RigError> {
        if tangent {
            if self.is_finite() {
                Ok(self)
            } else {
                Err(RigError::NotFinite { field: field(), value: self.to_array().to_vec() })
            }
        } else {
            unit_rotation(field, self)
        }
    }
}

/// One channel's keys: times and values (for
/// [`Interpolation::CubicSpline`], three values per key: in-tangent,
/// value, out-tangent, as glTF stores them).
#[derive(Debug, Clone, PartialEq)]
pub struct Track<T> {
    times: Vec<f32>,
    values: Vec<T>,
    interpolation: Interpolation,
}

impl<T: TrackValue> Track<T> {
    /// A track; `name` is used in error messages (e.g. `"joint \"hips\"
    /// rotation"`).
    ///
    /// # Errors
    /// [`RigError::Count`] for no keys or a value count that is not one
    /// (or, cubic, three) per key; [`RigError::KeyTimes`] for a time that is
    /// not finite or not after the one before; [`RigError::NotFinite`] and,
    /// for rotation values, [`RigError::NotUnit`], naming the key; the key
    /// count against [`Limits::max_keys`].
    pub fn new(
        name: &str,
        times: Vec<f32>,
        values: Vec<T>,
        interpolation: Interpolation,
    ) -> Result<Self, RigError> {
        Limits::check(
            "max_keys",
            "track keys",
            times.len() as u64,
            Limits::current().max_keys as u64,
        )?;
        if times.is_empty() {
            return Err(RigError::Count {
                field: format!("{name} key times"),
                expected: 1,
                got: 0,
            });
        }
        let per = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        let expected = times.len().saturating_mul(per);
        if values.len() != expected {
            return Err(RigError::Count {
                field: format!("{name} values"),
                expected,
                got: values.len(),
            });
        }
        let mut prev = f32::NAN;
        for (index, &t) in times.iter().enumerate() {
            if !t.is_finite() || (index > 0 && t <= prev) {
                return Err(RigError::KeyTimes { track: name.to_owned(), index, value: t, prev });
            }
            prev = t;
        }
        let mut checked = Vec::with_capacity(values.len());
        for (k, v) in values.into_iter().enumerate() {
            let tangent = per == 3 && k % 3 != 1;
            let what =
                if per == 3 { ["in-tangent", "value", "out-tangent"][k % 3] } else { "value" };
            checked.push(v.check(|| format!("{name} key {} {what}", k / per), tangent)?);
        }
        Ok(Self { times, values: checked, interpolation })
    }

    /// A track holding one value.
    #[must_use]
    pub fn constant(value: T) -> Self {
        Self { times: vec![0.0], values: vec![value], interpolation: Interpolation::Step }
    }

    /// The key times.
    #[must_use]
    pub fn times(&self) -> &[f32] {
        &self.times
    }

    /// The values (three per key for cubic splines).
    #[must_use]
    pub fn values(&self) -> &[T] {
        &self.values
    }

    /// The interpolation.
    #[must_use]
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Key `k`'s value.
    fn value(&self, k: usize) -> T {
        match self.interpolation {
            Interpolation::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        }
    }

    /// The key interval holding `t`: the last key at or before `t`, found
    /// from `cursor` forward when it is still at or before `t` (forward
    /// playback), else by bisection. The cursor is updated.
    fn locate(&self, t: f32, cursor: &mut usize) -> usize {
        let n = self.times.len();
        let mut k = (*cursor).min(n - 1);
        if self.times[k] > t {
            k = self.times.partition_point(|&x| x <= t).saturating_sub(1);
        } else {
            // Step forward a few keys; bisect if far.
            let mut steps = 0;
            while k + 1 < n && self.times[k + 1] <= t {
                k += 1;
                steps += 1;
                if steps == 4 {
                    k = self.times.partition_point(|&x| x <= t).saturating_sub(1);
                    break;
                }
            }
        }
        *cursor = k;
        k
    }

    /// The value at time `t` (clamped to the first and last keys, as glTF
    /// holds the end values outside the keys).
    #[must_use]
    pub fn sample(&self, t: f32) -> T {
        let mut cursor = 0;
        self.sample_with(t, &mut cursor)
    }

    /// [`sample`](Self::sample) with a cursor kept between calls.
    pub fn sample_with(&self, t: f32, cursor: &mut usize) -> T {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] || t.is_nan() {
            return self.value(0);
        }
        if t >= self.times[n - 1] {
            return self.value(n - 1);
        }
        let k = self.locate(t, cursor);
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let dt = t1 - t0;
        let s = (t - t0) / dt;
        match self.interpolation {
            Interpolation::Step => self.values[k],
            Interpolation::Linear => T::lerp_value(self.values[k], self.values[k + 1], s),
            Interpolation::CubicSpline => {
                let (s2, s3) = (s * s, s * s * s);
                let v0 = self.values[3 * k + 1];
                let b0 = self.values[3 * k + 2];
                let a1 = self.values[3 * (k + 1)];
                let v1 = self.values[3 * (k + 1) + 1];
                T::combine([
                    (2.0 * s3 - 3.0 * s2 + 1.0, v0),
                    (dt * (s3 - 2.0 * s2 + s), b0),
                    (-2.0 * s3 + 3.0 * s2, v1),
                    (dt * (s3 - s2), a1),
                ])
                .finish()
            }
        }
    }

    /// The time of the last key.
    #[must_use]
    pub fn end(&self) -> f32 {
        self.times[self.times.len() - 1]
    }

    /// Apply `f` to every value (and tangent).
    pub(crate) fn map_values(&mut self, mut f: impl FnMut(usize, T) -> T) {
        for (k, v) in self.values.iter_mut().enumerate() {
            *v = f(k, *v);
        }
    }
}

/// The tracks of one joint; a channel without a track keeps the pose's
/// value (the rest pose for [`Clip::sample`]).
#[derive(Debug, Clone, PartialEq)]
pub struct JointTracks {
    /// The joint's index in the skeleton.
    pub joint: usize,
    /// Translation keys.
    pub translation: Option<Track<Vec3>>,
    /// Rotation keys.
    pub rotation: Option<Track<Quat>>,
    /// Scale keys.
    pub scale: Option<Track<Vec3>>,
}

impl JointTracks {
    /// No tracks for `joint` yet.
    #[must_use]
    pub fn new(joint: usize) -> Self {
        Self { joint, translation: None, rotation: None, scale: None }
    }
}

/// What a clip does past its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Wrap {
    /// Start again from the beginning (time modulo the duration).
    #[default]
    Loop,
    /// Hold the first and last values.
    Clamp,
}

/// A named clip: tracks for some joints of one skeleton, and a duration.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// The clip's name (`"walk"`).
    pub name: String,
    duration: f32,
    tracks: Vec<JointTracks>,
}

/// Cursors of forward playback, one per track channel of a clip.
#[derive(Debug, Clone, Default)]
pub struct ClipCursor {
    keys: Vec<[usize; 3]>,
}

impl Clip {
    /// A clip for `skeleton`; its duration is the latest key time.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] for a joint past the skeleton's end,
    /// [`RigError::Count`] for a joint with two track sets, and the total
    /// key count against [`Limits::max_keys`].
    pub fn new(
        name: impl Into<String>,
        skeleton: &Skeleton,
        mut tracks: Vec<JointTracks>,
    ) -> Result<Self, RigError> {
        let name = name.into();
        let mut seen = vec![false; skeleton.len()];
        let mut keys = 0u64;
        let mut duration = 0.0f32;
        for (k, t) in tracks.iter().enumerate() {
            if t.joint >= skeleton.len() {
                return Err(RigError::JointIndex {
                    field: format!("clip {name:?} tracks[{k}].joint"),
                    index: t.joint,
                    count: skeleton.len(),
                });
            }
            if std::mem::replace(&mut seen[t.joint], true) {
                return Err(RigError::Count {
                    field: format!(
                        "clip {name:?} track sets of joint {:?}",
                        skeleton.name(t.joint)
                    ),
                    expected: 1,
                    got: 2,
                });
            }
            for (n, end) in [
                t.translation.as_ref().map(|x| (x.times.len(), x.end())),
                t.rotation.as_ref().map(|x| (x.times.len(), x.end())),
                t.scale.as_ref().map(|x| (x.times.len(), x.end())),
            ]
            .into_iter()
            .flatten()
            {
                keys += n as u64;
                duration = duration.max(end);
            }
        }
        Limits::check("max_keys", "clip keys", keys, Limits::current().max_keys as u64)?;
        tracks.sort_by_key(|t| t.joint);
        Ok(Self { name, duration, tracks })
    }

    /// Bake poses into a clip: `poses[k]` at `times[k]`, `LINEAR` keys
    /// (short-path slerp for rotations), a rotation track for every joint
    /// and translation and scale tracks for the joints whose values vary
    /// (or differ from the rest pose). The way to record a ragdoll, an IK
    /// solve or a blend as a clip.
    ///
    /// # Errors
    /// [`RigError::Count`] when `times` and `poses` differ in length or a
    /// pose is for another skeleton; as [`Track::new`] for the times and
    /// values.
    pub fn from_poses(
        name: impl Into<String>,
        skeleton: &Skeleton,
        times: &[f32],
        poses: &[Pose],
    ) -> Result<Self, RigError> {
        let name = name.into();
        if times.len() != poses.len() {
            return Err(RigError::Count {
                field: format!("clip {name:?} poses"),
                expected: times.len(),
                got: poses.len(),
            });
        }
        Limits::check(
            "max_keys",
            "clip keys",
            (times.len() as u64).saturating_mul(skeleton.len() as u64),
            Limits::current().max_keys as u64,
        )?;
        for (k, p) in poses.iter().enumerate() {
            if p.len() != skeleton.len()
                || p.translations.len() != p.len()
                || p.scales.len() != p.len()
            {
                return Err(RigError::Count {
                    field: format!("clip {name:?} pose {k} joints"),
                    expected: skeleton.len(),
                    got: p.len(),
                });
            }
        }
        let rest = skeleton.rest();
        let mut tracks = Vec::with_capacity(skeleton.len());
        for j in 0..skeleton.len() {
            let label = |what: &str| format!("clip {name:?} joint {:?} {what}", skeleton.name(j));
            let mut rotations: Vec<Quat> = poses.iter().map(|p| p.rotations[j]).collect();
            for k in 1..rotations.len() {
                if rotations[k].dot(rotations[k - 1]) < 0.0 {
                    rotations[k] = -rotations[k];
                }
            }
            let mut jt = JointTracks::new(j);
            jt.rotation = Some(Track::new(
                &label("rotation"),
                times.to_vec(),
                rotations,
                Interpolation::Linear,
            )?);
            let translations: Vec<Vec3> = poses.iter().map(|p| p.translations[j]).collect();
            if translations.iter().any(|t| *t != rest[j].translation) {
                jt.translation = Some(Track::new(
                    &label("translation"),
                    times.to_vec(),
                    translations,
                    Interpolation::Linear,
                )?);
            }
            let scales: Vec<Vec3> = poses.iter().map(|p| p.scales[j]).collect();
            if scales.iter().any(|s| *s != rest[j].scale) {
                jt.scale = Some(Track::new(
                    &label("scale"),
                    times.to_vec(),
                    scales,
                    Interpolation::Linear,
                )?);
            }
            tracks.push(jt);
        }
        Self::new(name, skeleton, tracks)
    }

    /// The clip's length in seconds (its last key time).
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// The tracks, ordered by joint.
    #[must_use]
    pub fn tracks(&self) -> &[JointTracks] {
        &self.tracks
    }

    /// The tracks of `joint`, if it has any.
    #[must_use]
    pub fn joint_tracks(&self, joint: usize) -> Option<&JointTracks> {
        self.tracks.iter().find(|t| t.joint == joint)
    }

    /// The local time of `t` under `wrap`.
    #[must_use]
    pub fn local_time(&self, t: f32, wrap: Wrap) -> f32 {
        if !t.is_finite() {
            return 0.0;
        }
        match wrap {
            Wrap::Clamp => t.clamp(0.0, self.duration),
            Wrap::Loop if self.duration > 0.0 => t.rem_euclid(self.duration),
            Wrap::Loop => 0.0,
        }
    }

    /// The pose at time `t`: the skeleton's rest pose with every tracked
    /// channel replaced by its sampled value.
    #[must_use]
    pub fn sample(&self, skeleton: &Skeleton, t: f32, wrap: Wrap) -> Pose {
        let mut pose = Pose::rest(skeleton);
        let mut cursor = ClipCursor::default();
        self.sample_into(t, wrap, &mut cursor, &mut pose);
        pose
    }

    /// Write the tracked channels at time `t` into `pose` (the others are
    /// left as they are), advancing `cursor` for the next call; a time
    /// before the cursor's is found by bisection.
    ///
    /// # Panics
    /// If `pose` has fewer joints than a track's joint index.
    pub fn sample_into(&self, t: f32, wrap: Wrap, cursor: &mut ClipCursor, pose: &mut Pose) {
        let t = self.local_time(t, wrap);
        cursor.keys.resize(self.tracks.len(), [0; 3]);
        for (track, c) in self.tracks.iter().zip(cursor.keys.iter_mut()) {
            let j = track.joint;
            if let Some(x) = &track.translation {
                pose.translations[j] = x.sample_with(t, &mut c[0]);
            }
            if let Some(x) = &track.rotation {
                pose.rotations[j] = x.sample_with(t, &mut c[1]);
            }
            if let Some(x) = &track.scale {
                pose.scales[j] = x.sample_with(t, &mut c[2]);
            }
        }
    }

    /// Take the root's horizontal travel out of a cyclic clip: the root
    /// translation track of `root` loses the straight line from its first
    /// to its last value along the `axes` (1 for an axis that travels, 0
    /// for one kept, e.g. `Vec3::new(1.0, 0.0, 1.0)` for a Y-up walk), so
    /// the clip loops in place; the displacement removed per cycle is
    /// returned (Bevy, Unity and Unreal call it root motion: the game moves
    /// the character by it each cycle).
    ///
    /// A clip without a translation track on `root` moves nowhere: `Ok(0)`.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] when `root` is not a joint of the clip's
    /// skeleton (`joints` joints).
    pub fn extract_root_motion(
        &mut self,
        root: usize,
        joints: usize,
        axes: Vec3,
    ) -> Result<RootMotion, RigError> {
        if root >= joints {
            return Err(RigError::JointIndex {
                field: format!("clip {:?} root", self.name),
                index: root,
                count: joints,
            });
        }
        let Some(track) = self.tracks.iter_mut().find(|t| t.joint == root) else {
            return Ok(RootMotion { displacement: Vec3::ZERO, duration: self.duration });
        };
        let Some(tr) = track.translation.as_mut() else {
            return Ok(RootMotion { displacement: Vec3::ZERO, duration: self.duration });
        };
        let n = tr.times.len();
        let first = tr.value(0);
        let last = tr.value(n - 1);
        let (t0, t1) = (tr.times[0], tr.times[n - 1]);
        let displacement = (last - first) * axes;
        let span = t1 - t0;
        let per = if tr.interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        let times = tr.times.clone();
        tr.map_values(|k, v| {
            let key = k / per;
            if per == 3 && k % 3 != 1 {
                // Tangents are rates: remove the constant velocity.
                if span > 0.0 {
                    v - displacement / span
                } else {
                    v
                }
            } else if span > 0.0 {
                v - displacement * ((times[key] - t0) / span)
            } else {
                v
            }
        });
        Ok(RootMotion { displacement, duration: self.duration })
    }
}

/// The travel taken out of a clip by [`Clip::extract_root_motion`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootMotion {
    /// The root's displacement over one cycle.
    pub displacement: Vec3,
    /// The cycle's duration, in seconds.
    pub duration: f32,
}

impl RootMotion {
    /// The mean velocity (displacement / duration; zero for an empty clip).
    #[must_use]
    pub fn velocity(&self) -> Vec3 {
        if self.duration > 0.0 {
            self.displacement / self.duration
        } else {
            Vec3::ZERO
        }
    }
}
