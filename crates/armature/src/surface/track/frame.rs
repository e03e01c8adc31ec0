//! The track's frame: [`FrameOptions`], [`Frame`] and its derivative, and
//! the table of rotation-minimising frames (double reflection, Wang, Jüttler,
//! Zheng & Liu 2008) with the vertical's branches that a [`Track`] carries;
//! see the [module docs](super).

use crate::curve::CatmullRom;
use crate::error::SurfaceError;
use crate::limits::{LimitError, Limits};
use crate::validate;
use glam::{DMat3, DVec3};
use std::f64::consts::{PI, TAU};

/// How a [`Track`](super::Track) builds its frames. The defaults suit tracks whose control
/// points are metres apart; see the [module docs](super).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[non_exhaustive]
pub struct FrameOptions {
    /// Within this angle of the vertical (degrees, `0 < · < vertical_beyond_degrees`)
    /// the reference up is the rotation-minimising fallback alone (as it is
    /// at the steepest point of every steep stretch). Default 5.
    pub rmf_within_degrees: f64,
    /// Beyond this angle from the vertical (degrees, `< 90`) the reference up
    /// is the projected vertical alone and the bank angle is measured from
    /// it exactly. Default 20.
    pub vertical_beyond_degrees: f64,
    /// The most the tangent turns between two samples of the frame table
    /// (degrees, `(0, 10]`). Default 2.
    pub max_turn_degrees: f64,
    /// Samples per centre-line segment before refinement (`1..=1024`). Default 4.
    pub samples_per_segment: usize,
}

impl FrameOptions {
    /// The defaults: RMF within 5° of vertical, vertical beyond 20°, 2° of
    /// turn between samples, 4 samples per segment.
    pub const DEFAULT: Self = Self {
        rmf_within_degrees: 5.0,
        vertical_beyond_degrees: 20.0,
        max_turn_degrees: 2.0,
        samples_per_segment: 4,
    };

    /// With another [`rmf_within_degrees`](Self::rmf_within_degrees).
    #[must_use]
    pub const fn with_rmf_within_degrees(mut self, degrees: f64) -> Self {
        self.rmf_within_degrees = degrees;
        self
    }

    /// With another [`vertical_beyond_degrees`](Self::vertical_beyond_degrees).
    #[must_use]
    pub const fn with_vertical_beyond_degrees(mut self, degrees: f64) -> Self {
        self.vertical_beyond_degrees = degrees;
        self
    }

    /// With another [`max_turn_degrees`](Self::max_turn_degrees).
    #[must_use]
    pub const fn with_max_turn_degrees(mut self, degrees: f64) -> Self {
        self.max_turn_degrees = degrees;
        self
    }

    /// With another [`samples_per_segment`](Self::samples_per_segment).
    #[must_use]
    pub const fn with_samples_per_segment(mut self, samples: usize) -> Self {
        self.samples_per_segment = samples;
        self
    }

    pub(super) fn validate(&self) -> Result<(), SurfaceError> {
        let bad = validate::scalar::<(), SurfaceError>;
        let (lo, hi) = (self.rmf_within_degrees, self.vertical_beyond_degrees);
        if !(lo > 0.0 && lo < 90.0) {
            return bad("rmf_within_degrees", "in (0, 90)", lo);
        }
        if !(hi > lo && hi < 90.0) {
            return bad(
                "vertical_beyond_degrees",
                "greater than rmf_within_degrees and below 90",
                hi,
            );
        }
        if !(self.max_turn_degrees > 0.0 && self.max_turn_degrees <= 10.0) {
            return bad("max_turn_degrees", "in (0, 10]", self.max_turn_degrees);
        }
        validate::count_in(
            "samples_per_segment",
            "in 1..=1024",
            self.samples_per_segment,
            1..=1024,
        )?;
        Ok(())
    }
}

impl Default for FrameOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The track's frame at one parameter value; see the [module docs](super).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The centre-line point `C(u)`.
    pub position: DVec3,
    /// `T`, the unit tangent (direction of travel).
    pub tangent: DVec3,
    /// `N`, the unit track normal (up for the rider).
    pub normal: DVec3,
    /// `B = N × T`, the unit lateral vector, to the rider's left.
    pub binormal: DVec3,
}

impl Frame {
    /// The rotation with columns `(B, N, T)`: local x (left), y (up), z
    /// (forward) to world. Right-handed.
    #[must_use]
    pub fn matrix(&self) -> DMat3 {
        DMat3::from_cols(self.binormal, self.normal, self.tangent)
    }

    /// The world point at lateral offset `x` (along `B`) and height `y`
    /// (along `N`) in the cross-section plane.
    #[must_use]
    pub fn at(&self, x: f64, y: f64) -> DVec3 {
        self.position + self.binormal * x + self.normal * y
    }
}

/// The derivatives of a [`Frame`] with respect to the track parameter `u`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameDerivative {
    /// `C′(u)` (not unit: the centre line's velocity).
    pub position: DVec3,
    /// `T′(u)`.
    pub tangent: DVec3,
    /// `N′(u)`.
    pub normal: DVec3,
    /// `B′(u)`.
    pub binormal: DVec3,
}

/// One sample of the frame table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Sample {
    /// Table parameter (for a closed loop, possibly shifted by one period).
    pub(super) t: f64,
    /// Centre-line point.
    pub(super) x: DVec3,
    /// Unit tangent.
    pub(super) tan: DVec3,
    /// Rotation-minimising reference vector, ⟂ `tan`.
    pub(super) r: DVec3,
    /// Lower threshold of the blend weight around this sample (`sin θ`).
    pub(super) lo: f64,
    /// Weight of the projected vertical (1 = vertical, 0 = RMF).
    pub(super) w: f64,
    /// Angle of `±P̂` from `r` about `tan`, on the branch chosen for this
    /// sample (meaningful where `w > 0`).
    pub(super) phi: f64,
    /// `phi` minus the raw angle of `+P̂`, modulo 2π: 0 or ±π (upside down).
    pub(super) offset: f64,
    /// The bridge angle (reference up relative to `r` where `w < 1`).
    pub(super) beta: f64,
}

/// The precomputed frame table.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FrameTable {
    pub(super) samples: Vec<Sample>,
    /// `(period, shift start)` for a closed loop: parameters below the
    /// table's first `t` are looked up one period later.
    pub(super) period: Option<f64>,
    /// `sin` of the two thresholds.
    pub(super) s0: f64,
    pub(super) s1: f64,
}

/// The blend weight `w(s)`, `s = sin θ`, and `dw/ds`.
pub(super) fn weight(s: f64, s0: f64, s1: f64) -> (f64, f64) {
    if s <= s0 {
        (0.0, 0.0)
    } else if s >= s1 {
        (1.0, 0.0)
    } else {
        let x = (s - s0) / (s1 - s0);
        (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / (s1 - s0))
    }
}

/// `x` wrapped to `[−π, π]`.
pub(super) fn wrap(x: f64) -> f64 {
    x - TAU * (x / TAU).round()
}

/// The vertical projected perpendicular to the unit tangent `t`, unnormalised
/// (`|P| = s = sin θ`), with `s`.
pub(super) fn projected_vertical(t: DVec3) -> (DVec3, f64) {
    let s = (t.x * t.x + t.z * t.z).sqrt();
    (DVec3::new(-t.y * t.x, s * s, -t.y * t.z), s)
}

/// The double reflection (Wang et al. 2008, Algorithm 1) of the frame vector
/// `r0` at `(x0, t0)` to `(x1, t1)`, re-orthonormalised against `t1`.
pub(super) fn double_reflect(x0: DVec3, t0: DVec3, r0: DVec3, x1: DVec3, t1: DVec3) -> DVec3 {
    let v1 = x1 - x0;
    let c1 = v1.length_squared();
    let (rl, tl) = if c1 > 0.0 {
        (r0 - v1 * (2.0 * v1.dot(r0) / c1), t0 - v1 * (2.0 * v1.dot(t0) / c1))
    } else {
        (r0, t0)
    };
    let v2 = t1 - tl;
    let c2 = v2.length_squared();
    let r = if c2 > 0.0 { rl - v2 * (2.0 * v2.dot(rl) / c2) } else { rl };
    (r - t1 * r.dot(t1)).try_normalize().unwrap_or_else(|| t1.any_orthonormal_vector())
}

/// The reflection `H_v(a) = a − 2 (v·a)/(v·v) v` and its derivative, given
/// `v′` and `a′`.
pub(super) fn reflect_d(v: DVec3, dv: DVec3, a: DVec3, da: DVec3) -> (DVec3, DVec3) {
    let c = v.length_squared();
    let k = v.dot(a) / c;
    let dk = ((dv.dot(a) + v.dot(da)) * c - 2.0 * v.dot(a) * v.dot(dv)) / (c * c);
    (a - v * (2.0 * k), da - (v * dk + dv * k) * 2.0)
}

/// [`double_reflect`] with its derivative along the curve, given the
/// curve's velocity `dx1` and the tangent's derivative `dt1` at the far end.
/// At the sample itself (no step) the derivative is the RMF's, `−(r·T′) T`.
pub(super) fn double_reflect_d(
    x0: DVec3,
    t0: DVec3,
    r0: DVec3,
    (x1, t1): (DVec3, DVec3),
    (dx1, dt1): (DVec3, DVec3),
) -> (DVec3, DVec3) {
    let r = double_reflect(x0, t0, r0, x1, t1);
    let v1 = x1 - x0;
    let ode = -t1 * r.dot(dt1);
    if !(v1.length_squared() > 1e-24 * dx1.length_squared().max(f64::MIN_POSITIVE)) {
        return (r, ode);
    }
    let (rl, drl) = reflect_d(v1, dx1, r0, DVec3::ZERO);
    let (tl, dtl) = reflect_d(v1, dx1, t0, DVec3::ZERO);
    let v2 = t1 - tl;
    if !(v2.length_squared() > 0.0) {
        return (r, ode);
    }
    let (_, dr) = reflect_d(v2, dt1 - dtl, rl, drl);
    // Keep the derivative tangent to the unit circle ⟂ T that r lives on.
    (r, dr - r * r.dot(dr) - t1 * (t1.dot(dr) + r.dot(dt1)))
}

/// The signed angle `atan2(P·q, P·r)` of `p` in the basis `(r, q = T × r)`.
pub(super) fn angle_in(p: DVec3, r: DVec3, q: DVec3) -> f64 {
    p.dot(q).atan2(p.dot(r))
}

/// What the frame-sample limit counts, as [`LimitError::what`] names it.
pub(super) const FRAME_SAMPLES: &str =
    "frame samples of the track (its tangent's turn / frames.max_turn_degrees)";

/// A lower bound on the number of frame samples [`sample_centre`] takes,
/// computed from the Bezier form alone (no evaluation): per segment at
/// least `samples_per_segment` steps, and at least `θ / max_turn` where `θ`
/// is the angle between the segment's end tangents (steps of at most
/// `max_turn` each cannot turn by more), plus the start. Saturating.
pub(super) fn frame_sample_estimate(centre: &CatmullRom<DVec3>, opts: &FrameOptions) -> u64 {
    let max_turn = opts.max_turn_degrees.to_radians();
    let per_segment = opts.samples_per_segment as u64;
    let mut total = 1u64;
    for seg in centre.bezier_points().windows(4).step_by(3) {
        let (d0, d2) = (seg[1] - seg[0], seg[3] - seg[2]);
        let theta = d0.cross(d2).length().atan2(d0.dot(d2));
        // A zero end tangent (a cusp, refused while sampling) gives θ = 0;
        // `as` saturates beyond u64 and maps NaN to 0.
        let by_turn = (theta / max_turn).ceil() as u64;
        total = total.saturating_add(by_turn.max(per_segment));
    }
    total
}

/// Base samples and adaptive refinement of the centre line: `(t, x, T)`.
///
/// # Errors
/// [`SurfaceError::Limit`] (`max_track_frames`) when the samples would be
/// more than [`Limits::max_track_frames`]: first by
/// [`frame_sample_estimate`], before sampling, then while sampling;
/// [`SurfaceError::Cusp`].
pub(super) fn sample_centre(
    centre: &CatmullRom<DVec3>,
    opts: &FrameOptions,
) -> Result<Vec<(f64, DVec3, DVec3)>, SurfaceError> {
    const MAX_DEPTH: u32 = 40;
    let knots = centre.knots();
    let (t0, t1) = centre.domain();
    // A typical speed, for a scale-aware "vanishing tangent" test.
    let pts = centre.points();
    let chord: f64 = pts.windows(2).map(|w| (w[1] - w[0]).length()).sum::<f64>();
    let typical = (chord / (t1 - t0)).max(f64::MIN_POSITIVE);
    let tangent_at = |t: f64| -> Result<(DVec3, DVec3), SurfaceError> {
        let d = centre.derivative(t);
        let sp = d.length();
        if !(sp > 1e-12 * typical) || !sp.is_finite() {
            return Err(SurfaceError::Cusp { what: "centre line", parameter: t });
        }
        Ok((centre.point(t), d / sp))
    };
    let max_turn = opts.max_turn_degrees.to_radians();
    let turn = |a: DVec3, b: DVec3| a.cross(b).length().atan2(a.dot(b));
    let max_frames = Limits::current().max_track_frames;
    let too_many = |value: u64| {
        SurfaceError::Limit(LimitError {
            limit: "max_track_frames",
            what: FRAME_SAMPLES,
            value,
            max: max_frames as u64,
        })
    };
    let estimate = frame_sample_estimate(centre, opts);
    if estimate > max_frames as u64 {
        return Err(too_many(estimate));
    }
    let (x, tan) = tangent_at(t0)?;
    let mut out = vec![(t0, x, tan)];
    let n = opts.samples_per_segment;
    for seg in 0..centre.num_segments() {
        let (ka, kb) = (knots[seg], knots[seg + 1]);
        for k in 1..=n {
            let tb = if k == n { kb } else { ka + (kb - ka) * (k as f64 / n as f64) };
            let (xb, tanb) = tangent_at(tb)?;
            // Refine [last, tb] until every step turns by at most max_turn.
            let mut stack = vec![(tb, xb, tanb, 0u32)];
            while let Some(&(tr, xr, tanr, depth)) = stack.last() {
                let &(tl, _, tanl) = out.last().unwrap_or(&(t0, x, tan));
                if turn(tanl, tanr) <= max_turn {
                    if out.len() >= max_frames {
                        // The estimate is a lower bound; the table itself
                        // is what the limit bounds.
                        return Err(too_many(out.len() as u64 + 1));
                    }
                    out.push((tr, xr, tanr));
                    stack.pop();
                } else if depth >= MAX_DEPTH || !(tr - tl > 0.0) {
                    return Err(SurfaceError::Cusp {
                        what: "centre line",
                        parameter: 0.5 * (tl + tr),
                    });
                } else {
                    let tm = 0.5 * (tl + tr);
                    let (xm, tanm) = tangent_at(tm)?;
                    stack.push((tm, xm, tanm, depth + 1));
                    // The right half is refined when it is on top again.
                    let len = stack.len();
                    stack[len - 2].3 = depth + 1;
                }
            }
        }
    }
    Ok(out)
}

/// Bisection for the parameter in `[t_in, t_out]` where `s(t) = s1`, with
/// `s(t_in) ≥ s1 > s(t_out)`; answers the endpoint on the `≥` side.
pub(super) fn crossing(s_of: &impl Fn(f64) -> f64, s1: f64, mut t_in: f64, mut t_out: f64) -> f64 {
    for _ in 0..100 {
        let m = 0.5 * (t_in + t_out);
        if m == t_in || m == t_out {
            break;
        }
        if s_of(m) >= s1 {
            t_in = m;
        } else {
            t_out = m;
        }
    }
    t_in
}

/// Golden-section search for a minimum of `s` on `[a, b]`.
pub(super) fn argmin(s_of: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (s_of(c), s_of(d));
    for _ in 0..200 {
        if !(b - a > 1e-15 * (a.abs() + b.abs())) {
            break;
        }
        if fc < fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - g * (b - a);
            fc = s_of(c);
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + g * (b - a);
            fd = s_of(d);
        }
    }
    if fc < fd {
        c
    } else {
        d
    }
}

impl FrameTable {
    pub(super) fn build(
        centre: &CatmullRom<DVec3>,
        opts: &FrameOptions,
    ) -> Result<Self, SurfaceError> {
        let s0 = opts.rmf_within_degrees.to_radians().sin();
        let s1 = opts.vertical_beyond_degrees.to_radians().sin();
        let mut raw = sample_centre(centre, opts)?;
        let closed = centre.is_closed();
        let (d0, d1) = centre.domain();
        let period = d1 - d0;
        let strong = |tan: DVec3| projected_vertical(tan).1 >= s1;
        if closed {
            // Start the table at a sample where the vertical is in charge, so
            // that every steep stretch lies inside the table; the samples
            // before it follow one period later. A closed curve always has
            // horizontal tangents, and the 2°-refined table samples them.
            let f = raw.iter().position(|&(_, _, t)| strong(t)).unwrap_or(0);
            let last = raw.len() - 1;
            let mut rotated: Vec<_> = raw[f..last].to_vec();
            rotated.extend(raw[..=f].iter().map(|&(t, x, tan)| (t + period, x, tan)));
            raw = rotated;
        }
        // Table parameter -> curve point and unit tangent.
        let curve_t = |tm: f64| if tm > d1 { tm - period } else { tm };
        let at = |tm: f64| {
            let t = curve_t(tm);
            let tan = centre.derivative(t).try_normalize().unwrap_or(DVec3::X);
            (tm, centre.point(t), tan)
        };
        let s_of = |tm: f64| projected_vertical(at(tm).2).1;
        // Exact ends of every steep stretch: where sin θ crosses s1.
        let mut with_ends = Vec::with_capacity(raw.len() + 16);
        for k in 0..raw.len() {
            let cur = raw[k];
            if k > 0 {
                let prev = raw[k - 1];
                let (sp, sc) = (strong(prev.2), strong(cur.2));
                if sp != sc {
                    let tc = if sp {
                        crossing(&s_of, s1, prev.0, cur.0)
                    } else {
                        crossing(&s_of, s1, cur.0, prev.0)
                    };
                    if tc != prev.0 && tc != cur.0 {
                        with_ends.push(at(tc));
                    }
                }
            }
            with_ends.push(cur);
        }
        raw = with_ends;
        // Every steep stretch between two well-defined frames gets a sample
        // at its steepest point, where the blend weight is made to vanish:
        // the frame is free to take either sign of the vertical after it.
        let mut lo = vec![s0; raw.len()];
        let mut k = 0;
        let mut inserted = Vec::new();
        while k < raw.len() {
            if strong(raw[k].2) {
                k += 1;
                continue;
            }
            let start = k;
            while k < raw.len() && !strong(raw[k].2) {
                k += 1;
            }
            let end = k; // raw[start..end] is steep
            if start == 0 || end == raw.len() {
                continue; // an open track's leading or trailing stretch
            }
            let jm = (start..end)
                .min_by(|&x, &y| s_of(raw[x].0).total_cmp(&s_of(raw[y].0)))
                .unwrap_or(start);
            let tm = argmin(&s_of, raw[jm - 1].0, raw[jm + 1].0);
            let sm = s_of(tm).min(s_of(raw[jm].0));
            inserted.push((start, end, tm, sm.max(s0)));
        }
        // Insert the steepest points in one forward merge (each stretch's
        // samples get the stretch's threshold; an insertion lands inside
        // its own stretch or just before the strong sample ending it).
        if !inserted.is_empty() {
            let mut merged = Vec::with_capacity(raw.len() + inserted.len());
            let mut merged_lo = Vec::with_capacity(raw.len() + inserted.len());
            let mut k = 0;
            for &(start, end, tm, l) in &inserted {
                let pos = raw.partition_point(|r| r.0 < tm);
                let fresh = raw.get(pos).is_none_or(|r| r.0 != tm);
                let insert = fresh && pos >= start && pos <= end;
                merged.extend_from_slice(&raw[k..start]);
                merged_lo.extend_from_slice(&lo[k..start]);
                for idx in start..=end {
                    if insert && idx == pos {
                        merged.push(at(tm));
                        merged_lo.push(l);
                    }
                    if idx < end {
                        merged.push(raw[idx]);
                        merged_lo.push(l);
                    }
                }
                k = end;
            }
            merged.extend_from_slice(&raw[k..]);
            merged_lo.extend_from_slice(&lo[k..]);
            (raw, lo) = (merged, merged_lo);
        }
        let max_frames = Limits::current().max_track_frames;
        if raw.len() > max_frames {
            return Err(SurfaceError::Limit(LimitError {
                limit: "max_track_frames",
                what: FRAME_SAMPLES,
                value: raw.len() as u64,
                max: max_frames as u64,
            }));
        }
        let m = raw.len();
        // The RMF by double reflection, from the projected vertical at the
        // start (or a fixed perpendicular if the start is vertical).
        let (p0, s_start) = projected_vertical(raw[0].2);
        let mut r = if s_start > 1e-3 { p0 / s_start } else { raw[0].2.any_orthonormal_vector() };
        let mut samples = Vec::with_capacity(m);
        for (j, &(t, x, tan)) in raw.iter().enumerate() {
            if j > 0 {
                let (_, xp, tp) = raw[j - 1];
                r = double_reflect(xp, tp, r, x, tan);
            }
            let (p, s) = projected_vertical(tan);
            let w = if s >= s1 { 1.0 } else { weight(s, lo[j], s1).0 };
            let phi = if w > 0.0 { angle_in(p, r, tan.cross(r)) } else { 0.0 };
            samples.push(Sample { t, x, tan, r, lo: lo[j], w, phi, offset: 0.0, beta: 0.0 });
        }
        let raw_phi: Vec<f64> = samples.iter().map(|s| s.phi).collect();
        assign_branches(&mut samples, closed);
        for (s, raw) in samples.iter_mut().zip(raw_phi) {
            s.offset = if s.w > 0.0 { wrap(s.phi - raw) } else { 0.0 };
        }
        Ok(Self { samples, period: closed.then_some(period), s0, s1 })
    }

    /// The index `j` of the table interval `[t_j, t_{j+1}]` holding `tm`.
    pub(super) fn locate(&self, tm: f64) -> usize {
        let n = self.samples.len();
        let i = self.samples.partition_point(|s| s.t <= tm);
        i.clamp(1, n.max(2) - 1) - 1
    }
}

/// Unwrap the vertical's angle within each run of samples where it has any
/// weight (every steep stretch has a zero of the weight, so each run holds
/// at most one stretch of well-defined frames), choose `±P̂` per run — the
/// smallest twist from the previous well-defined frame —, fix the parity of
/// a closed loop, and lay the linear bridges across the steep stretches.
pub(super) fn assign_branches(samples: &mut [Sample], closed: bool) {
    let m = samples.len();
    let is_strong = |s: &Sample| s.w >= 1.0;
    // Runs of w > 0, unwrapped.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for j in 0..m {
        if samples[j].w > 0.0 {
            if j > 0 && samples[j - 1].w > 0.0 {
                let prev = samples[j - 1].phi;
                samples[j].phi = prev + wrap(samples[j].phi - prev);
                if let Some(run) = runs.last_mut() {
                    run.1 = j;
                }
            } else {
                runs.push((j, j));
            }
        }
    }
    let first_strong = |s: &[Sample], (a, b): (usize, usize)| (a..=b).find(|&j| is_strong(&s[j]));
    let last_strong =
        |s: &[Sample], (a, b): (usize, usize)| (a..=b).rev().find(|&j| is_strong(&s[j]));
    // Offsets (multiples of π) of the runs that hold well-defined frames, in
    // order; remember, per choice, the extra cost of the other choice.
    let mut prev_anchor: Option<f64> = None;
    let mut choices: Vec<(usize, f64, f64)> = Vec::new(); // (run, extra cost, alternative shift)
    let mut shifts = vec![0.0; runs.len()];
    for (k, &run) in runs.iter().enumerate() {
        let Some(first) = first_strong(samples, run) else { continue };
        let shift = match prev_anchor {
            None => 0.0,
            Some(prev) => {
                let d = prev - samples[first].phi;
                let best = PI * (d / PI).round();
                let alt = if d > best { best + PI } else { best - PI };
                choices.push((k, (d - alt).abs() - (d - best).abs(), alt - best));
                best
            }
        };
        shifts[k] = shift;
        let last = last_strong(samples, run).unwrap_or(first);
        prev_anchor = Some(samples[last].phi + shift);
    }
    let apply = |samples: &mut [Sample], shifts: &[f64]| {
        for (k, &(a, b)) in runs.iter().enumerate() {
            for s in &mut samples[a..=b] {
                s.phi += shifts[k];
            }
        }
    };
    apply(samples, &shifts);
    if closed && m > 1 {
        // The last sample is the first one, one period on: their reference
        // ups must agree, not be opposite.
        let up = |s: &Sample| s.r * s.phi.cos() + s.tan.cross(s.r) * s.phi.sin();
        if up(&samples[0]).dot(up(&samples[m - 1])) < 0.0 {
            if let Some(&(k0, _, alt)) = choices.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
                let mut extra = vec![0.0; runs.len()];
                for e in &mut extra[k0..] {
                    *e = alt;
                }
                apply(samples, &extra);
            }
        }
    }
    // Bridges: linear in t between consecutive well-defined samples.
    let strong: Vec<usize> = (0..m).filter(|&j| is_strong(&samples[j])).collect();
    if let (Some(&first), Some(&last)) = (strong.first(), strong.last()) {
        for j in 0..first {
            samples[j].beta = samples[first].phi;
        }
        for j in last..m {
            samples[j].beta = samples[last].phi;
        }
        for pair in strong.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (ta, tb) = (samples[a].t, samples[b].t);
            let (pa, pb) = (samples[a].phi, samples[b].phi);
            for j in a..=b {
                let f = (samples[j].t - ta) / (tb - ta);
                samples[j].beta = if j == b { pb } else { pa + (pb - pa) * f };
            }
        }
    }
    // Runs without a well-defined frame: the branch nearest the bridge.
    for &(a, b) in &runs {
        if first_strong(samples, (a, b)).is_some() {
            continue;
        }
        let j = (a..=b).max_by(|&x, &y| samples[x].w.total_cmp(&samples[y].w)).unwrap_or(a);
        let shift = PI * ((samples[j].beta - samples[j].phi) / PI).round();
        for s in &mut samples[a..=b] {
            s.phi += shift;
        }
    }
}
