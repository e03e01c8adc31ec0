//! Blending poses: weighted blends (a blend tree's node: walk and run mixed
//! by speed), layers on top of a base (an upper-body wave over a walk,
//! masked per joint), additive layers relative to a reference pose (a lean
//! or a breath added to any motion), and an [`Animator`] that plays clips
//! and crossfades between them.

use super::clip::{Clip, ClipCursor, Wrap};
use super::skeleton::{Pose, Skeleton};
use crate::error::RigError;
use crate::validate;
use glam::{Quat, Vec3, Vec4};

/// Below this total weight a joint falls back to the rest pose.
pub const MIN_WEIGHT: f32 = 1e-6;

/// Weighted blend of poses, the weights normalised per joint: `out` is
/// `Σ wᵢ·poseᵢ / Σ wᵢ` — translations and scales averaged, rotations by the
/// normalised weighted sum of quaternions each turned into the first
/// pose's hemisphere (the weighted "nlerp", exact for two poses up to the
/// speed along the arc, and order-independent). A joint whose weights sum
/// below [`MIN_WEIGHT`] takes the rest pose.
///
/// `masks`, when given, hold one factor per joint for each pose (the pose's
/// weight at joint `j` is `weight · mask[j]`).
///
/// # Errors
/// [`RigError::Count`] for a pose or mask of another length;
/// [`RigError::Parameter`] for a negative or non-finite weight or mask.
pub fn blend_weighted(
    skeleton: &Skeleton,
    poses: &[(&Pose, f32)],
    masks: Option<&[&[f32]]>,
    out: &mut Pose,
) -> Result<(), RigError> {
    let n = skeleton.len();
    for (k, (p, w)) in poses.iter().enumerate() {
        if p.len() != n || p.translations.len() != n || p.scales.len() != n {
            return Err(RigError::Count {
                field: format!("blend pose {k}"),
                expected: n,
                got: p.len(),
            });
        }
        if !(w.is_finite() && *w >= 0.0) {
            return validate::scalar("blend weight", "non-negative and finite", f64::from(*w));
        }
    }
    if let Some(m) = masks {
        if m.len() != poses.len() {
            return Err(RigError::Count {
                field: "blend masks".into(),
                expected: poses.len(),
                got: m.len(),
            });
        }
        for (k, mask) in m.iter().enumerate() {
            check_mask(&format!("blend mask {k}"), mask, n)?;
        }
    }
    out.set_rest(skeleton);
    for j in 0..n {
        let mut total = 0.0f32;
        let mut t = Vec3::ZERO;
        let mut s = Vec3::ZERO;
        let mut q = Vec4::ZERO;
        let mut first: Option<Vec4> = None;
        for (k, (p, w)) in poses.iter().enumerate() {
            let w = *w * masks.map_or(1.0, |m| m[k][j]);
            if w <= 0.0 {
                continue;
            }
            total += w;
            t += p.translations[j] * w;
            s += p.scales[j] * w;
            let r = Vec4::from(p.rotations[j]);
            let f = *first.get_or_insert(r);
            q += if r.dot(f) < 0.0 { -r } else { r } * w;
        }
        if total < MIN_WEIGHT {
            continue;
        }
        out.translations[j] = t / total;
        out.scales[j] = s / total;
        let len = q.length();
        out.rotations[j] = if len > 1e-12 { Quat::from_vec4(q / len) } else { out.rotations[j] };
    }
    Ok(())
}

fn check_mask(field: &str, mask: &[f32], n: usize) -> Result<(), RigError> {
    if mask.len() != n {
        return Err(RigError::Count { field: field.into(), expected: n, got: mask.len() });
    }
    if let Some(&m) = mask.iter().find(|m| !(m.is_finite() && **m >= 0.0 && **m <= 1.0)) {
        return validate::scalar("mask entry", "in [0, 1]", f64::from(m));
    }
    Ok(())
}

/// How a [`Layer`] combines with what is below it.
#[derive(Debug, Clone, Copy)]
pub enum LayerMode<'a> {
    /// Move towards the layer's pose by the weight: translations and
    /// scales lerped, rotations slerped.
    Override,
    /// Add the layer's difference from `reference`: rotation
    /// `below · slerp(1, referenceᵢ⁻¹ · poseᵢ, w)`, translation
    /// `below + w·(pose − reference)`, scale `below · lerp(1, pose / reference, w)`.
    /// A layer whose pose is its reference changes nothing.
    Additive {
        /// The pose the layer's differences are taken from.
        reference: &'a Pose,
    },
}

/// One layer over a base pose: a pose, a weight in `[0, 1]`, a mode and an
/// optional per-joint mask in `[0, 1]` (0 leaves a joint as below).
#[derive(Debug, Clone, Copy)]
pub struct Layer<'a> {
    /// The layer's pose.
    pub pose: &'a Pose,
    /// Its weight.
    pub weight: f32,
    /// How it combines.
    pub mode: LayerMode<'a>,
    /// One factor per joint, or `None` for all joints.
    pub mask: Option<&'a [f32]>,
}

impl<'a> Layer<'a> {
    /// An override layer on every joint.
    #[must_use]
    pub fn new(pose: &'a Pose, weight: f32) -> Self {
        Self { pose, weight, mode: LayerMode::Override, mask: None }
    }

    /// An additive layer relative to `reference`.
    #[must_use]
    pub fn additive(pose: &'a Pose, reference: &'a Pose, weight: f32) -> Self {
        Self { pose, weight, mode: LayerMode::Additive { reference }, mask: None }
    }

    /// Restrict the layer to the joints of `mask` (one factor per joint).
    #[must_use]
    pub fn with_mask(mut self, mask: &'a [f32]) -> Self {
        self.mask = Some(mask);
        self
    }
}

/// Apply `layers` in order over `base` (in place).
///
/// # Errors
/// [`RigError::Count`] for a pose, reference or mask of another length;
/// [`RigError::Parameter`] for a weight outside `[0, 1]`.
pub fn apply_layers(base: &mut Pose, layers: &[Layer<'_>]) -> Result<(), RigError> {
    let n = base.len();
    for (k, layer) in layers.iter().enumerate() {
        if layer.pose.len() != n {
            return Err(RigError::Count {
                field: format!("layer {k} pose"),
                expected: n,
                got: layer.pose.len(),
            });
        }
        if let LayerMode::Additive { reference } = layer.mode {
            if reference.len() != n {
                return Err(RigError::Count {
                    field: format!("layer {k} reference"),
                    expected: n,
                    got: reference.len(),
                });
            }
        }
        if !(layer.weight.is_finite() && (0.0..=1.0).contains(&layer.weight)) {
            return validate::scalar("layer weight", "in [0, 1]", f64::from(layer.weight));
        }
        if let Some(mask) = layer.mask {
            check_mask(&format!("layer {k} mask"), mask, n)?;
        }
    }
    for layer in layers {
        for j in 0..n {
            let w = layer.weight * layer.mask.map_or(1.0, |m| m[j]);
            if w <= 0.0 {
                continue;
            }
            let p = layer.pose;
            match layer.mode {
                LayerMode::Override => {
                    base.translations[j] = base.translations[j].lerp(p.translations[j], w);
                    base.scales[j] = base.scales[j].lerp(p.scales[j], w);
                    base.rotations[j] = base.rotations[j].slerp(p.rotations[j], w).normalize();
                }
                LayerMode::Additive { reference } => {
                    let delta = reference.rotations[j].conjugate() * p.rotations[j];
                    let delta = Quat::IDENTITY.slerp(delta, w);
                    base.rotations[j] = (base.rotations[j] * delta).normalize();
                    base.translations[j] += (p.translations[j] - reference.translations[j]) * w;
                    let ratio = p.scales[j] / reference.scales[j];
                    let ratio = if ratio.is_finite() { ratio } else { Vec3::ONE };
                    base.scales[j] *= Vec3::ONE.lerp(ratio, w);
                }
            }
        }
    }
    Ok(())
}

/// A mask of one factor per joint: 1 for `root` and every joint below it,
/// 0 elsewhere (an upper-body mask from the chest).
#[must_use]
pub fn subtree_mask(skeleton: &Skeleton, root: usize) -> Vec<f32> {
    let mut mask = vec![0.0; skeleton.len()];
    if root < mask.len() {
        mask[root] = 1.0;
        for j in root + 1..skeleton.len() {
            if let Some(p) = skeleton.parent(j) {
                if mask[p] > 0.0 {
                    mask[j] = 1.0;
                }
            }
        }
    }
    mask
}

/// A phase-aligned blend of cyclic clips (a one-dimensional blend space:
/// a jog from a walk and a run): the clips are stretched to a common
/// period `Σ wᵢ Tᵢ / Σ wᵢ`, sampled at the same phase, blended with
/// [`blend_weighted`] and baked into a clip of `keys + 1` keys (the last
/// equal to the first phase), so feet strike together whatever the
/// clips' lengths. The root's travel blends too: the result travels the
/// weighted mean of the clips' displacements per cycle.
///
/// # Errors
/// [`RigError::Count`] for no clips or `keys` outside `2..=4096`;
/// [`RigError::Parameter`] for a negative weight, all weights zero, or a
/// clip of zero duration; as [`Clip::from_poses`].
pub fn blend_cycles(
    name: &str,
    skeleton: &Skeleton,
    clips: &[(&Clip, f32)],
    keys: usize,
) -> Result<Clip, RigError> {
    if clips.is_empty() {
        return Err(RigError::Count {
            field: format!("blend {name:?} clips"),
            expected: 1,
            got: 0,
        });
    }
    if !(2..=4096).contains(&keys) {
        return validate::count("blend keys", "in 2..=4096", keys);
    }
    let mut total = 0.0f32;
    for (c, w) in clips {
        if !(w.is_finite() && *w >= 0.0) {
            return validate::scalar("blend weight", "non-negative and finite", f64::from(*w));
        }
        if c.duration() <= 0.0 {
            return validate::scalar("blended clip duration", "positive", f64::from(c.duration()));
        }
        total += w;
    }
    if total <= MIN_WEIGHT {
        return validate::scalar("sum of blend weights", "positive", f64::from(total));
    }
    let period = clips.iter().map(|(c, w)| c.duration() * w).sum::<f32>() / total;
    let mut times = Vec::with_capacity(keys + 1);
    let mut poses = Vec::with_capacity(keys + 1);
    let mut sampled: Vec<Pose> = vec![Pose::rest(skeleton); clips.len()];
    let mut cursors: Vec<ClipCursor> = vec![ClipCursor::default(); clips.len()];
    for k in 0..=keys {
        let phase = k as f32 / keys as f32;
        for (i, (c, _)) in clips.iter().enumerate() {
            c.sample_into(phase * c.duration(), Wrap::Clamp, &mut cursors[i], &mut sampled[i]);
        }
        let weighted: Vec<(&Pose, f32)> =
            sampled.iter().zip(clips).map(|(p, (_, w))| (p, *w)).collect();
        let mut out = Pose::rest(skeleton);
        blend_weighted(skeleton, &weighted, None, &mut out)?;
        times.push(phase * period);
        poses.push(out);
    }
    Clip::from_poses(name, skeleton, &times, &poses)
}

/// The smooth crossfade weight of the incoming clip `elapsed` seconds into
/// a fade of `duration`: `3s² − 2s³` of `s = elapsed / duration` clamped to
/// `[0, 1]` (1 for a zero duration).
#[must_use]
pub fn crossfade_weight(elapsed: f32, duration: f32) -> f32 {
    if duration <= 0.0 || !duration.is_finite() {
        return 1.0;
    }
    let s = (elapsed / duration).clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

#[derive(Debug, Clone)]
struct Playing {
    clip: usize,
    time: f32,
    cursor: ClipCursor,
}

/// Plays clips of one skeleton and crossfades between them.
///
/// ```
/// use armature::anim::{humanoid, Animator, Pose, Wrap};
/// let body = humanoid::skeleton();
/// let clips = vec![humanoid::walk(&body, &Default::default())?, humanoid::run(&body, &Default::default())?];
/// let mut animator = Animator::new(clips, Wrap::Loop);
/// animator.advance(0.5)?;
/// animator.crossfade_to(1, 0.3)?;
/// animator.advance(0.15)?;
/// let mut pose = Pose::rest(&body);
/// animator.pose_into(&body, &mut pose)?;
/// assert!(pose.rotations.iter().all(|q| (q.length() - 1.0).abs() < 1e-5));
/// # Ok::<(), armature::RigError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Animator {
    clips: Vec<Clip>,
    wrap: Wrap,
    speed: f32,
    current: Playing,
    fading: Option<(Playing, f32, f32)>,
    scratch: Pose,
    incoming: Pose,
}

impl Animator {
    /// An animator playing clip 0 from time 0 (no clips: the rest pose).
    #[must_use]
    pub fn new(clips: Vec<Clip>, wrap: Wrap) -> Self {
        Self {
            clips,
            wrap,
            speed: 1.0,
            current: Playing { clip: 0, time: 0.0, cursor: ClipCursor::default() },
            fading: None,
            scratch: Pose::default(),
            incoming: Pose::default(),
        }
    }

    /// The clips.
    #[must_use]
    pub fn clips(&self) -> &[Clip] {
        &self.clips
    }

    /// The clip playing (the incoming one during a crossfade).
    #[must_use]
    pub fn current(&self) -> usize {
        self.current.clip
    }

    /// The playing clip's local time.
    #[must_use]
    pub fn time(&self) -> f32 {
        self.current.time
    }

    /// Set the playback speed (1 is real time; 0 pauses).
    ///
    /// # Errors
    /// [`RigError::Parameter`] for a negative or non-finite speed.
    pub fn set_speed(&mut self, speed: f32) -> Result<(), RigError> {
        if !(speed.is_finite() && speed >= 0.0) {
            return validate::scalar("playback speed", "non-negative and finite", f64::from(speed));
        }
        self.speed = speed;
        Ok(())
    }

    fn check_clip(&self, clip: usize) -> Result<(), RigError> {
        if clip >= self.clips.len() {
            return Err(RigError::JointIndex {
                field: "animator clip".into(),
                index: clip,
                count: self.clips.len(),
            });
        }
        Ok(())
    }

    /// Switch to `clip` at once, from its start.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] (naming the clip index) when out of range.
    pub fn play(&mut self, clip: usize) -> Result<(), RigError> {
        self.check_clip(clip)?;
        self.current = Playing { clip, time: 0.0, cursor: ClipCursor::default() };
        self.fading = None;
        Ok(())
    }

    /// Fade from what plays now to `clip` (from its start) over `duration`
    /// seconds.
    ///
    /// # Errors
    /// As [`play`](Self::play), and [`RigError::Parameter`] for a negative
    /// or non-finite duration.
    pub fn crossfade_to(&mut self, clip: usize, duration: f32) -> Result<(), RigError> {
        self.check_clip(clip)?;
        if !(duration.is_finite() && duration >= 0.0) {
            return validate::scalar(
                "crossfade duration",
                "non-negative and finite",
                f64::from(duration),
            );
        }
        let next = Playing { clip, time: 0.0, cursor: ClipCursor::default() };
        let previous = std::mem::replace(&mut self.current, next);
        self.fading = Some((previous, 0.0, duration));
        Ok(())
    }

    /// Advance time by `dt` seconds (times the speed).
    ///
    /// # Errors
    /// [`RigError::Parameter`] for a negative or non-finite `dt`.
    pub fn advance(&mut self, dt: f32) -> Result<(), RigError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return validate::scalar("dt", "non-negative and finite", f64::from(dt));
        }
        let step = dt * self.speed;
        let wrap = self.wrap;
        let advance = |p: &mut Playing, clips: &[Clip]| {
            p.time += step;
            if let (Wrap::Loop, Some(c)) = (wrap, clips.get(p.clip)) {
                if c.duration() > 0.0 && p.time >= c.duration() {
                    p.time = p.time.rem_euclid(c.duration());
                }
            }
        };
        advance(&mut self.current, &self.clips);
        if let Some((prev, elapsed, duration)) = &mut self.fading {
            advance(prev, &self.clips);
            *elapsed += step;
            if *elapsed >= *duration {
                self.fading = None;
            }
        }
        Ok(())
    }

    /// The pose now: the current clip, blended with the outgoing one by
    /// [`crossfade_weight`] during a crossfade.
    ///
    /// # Errors
    /// [`RigError::Count`] when `out` is not a pose of `skeleton`.
    pub fn pose_into(&mut self, skeleton: &Skeleton, out: &mut Pose) -> Result<(), RigError> {
        if out.len() != skeleton.len() {
            return Err(RigError::Count {
                field: "animator pose".into(),
                expected: skeleton.len(),
                got: out.len(),
            });
        }
        out.set_rest(skeleton);
        let Some(clip) = self.clips.get(self.current.clip) else { return Ok(()) };
        clip.sample_into(self.current.time, self.wrap, &mut self.current.cursor, out);
        if let Some((prev, elapsed, duration)) = &mut self.fading {
            let w = crossfade_weight(*elapsed, *duration);
            self.scratch.set_rest(skeleton);
            self.clips[prev.clip].sample_into(
                prev.time,
                self.wrap,
                &mut prev.cursor,
                &mut self.scratch,
            );
            self.incoming.clone_from(out);
            blend_weighted(skeleton, &[(&self.scratch, 1.0 - w), (&self.incoming, w)], None, out)?;
        }
        Ok(())
    }
}
