//! Shape-preserving operations on NURBS curves (The NURBS Book ch. 5):
//! knot insertion (A5.1), knot refinement (A5.4), splitting, clamping,
//! degree elevation (A5.9), reversal, and affine/projective transforms.
//!
//! All work on the homogeneous control points, so rational curves are
//! handled exactly.

use super::knots::KnotVector;
use super::nurbs::NurbsCurve;
use crate::error::CurveError;
use crate::error::ParameterError;
use crate::math::{binomial, ControlPoint, Vector};
use glam::{DMat3, DMat4, DVec2, DVec3};

impl<P: ControlPoint> NurbsCurve<P> {
    /// Insert the knot `u` `times` times (The NURBS Book A5.1). The curve is
    /// unchanged; it gains `times` control points.
    ///
    /// ```
    /// use armature::curve::NurbsCurve2;
    /// use glam::DVec2;
    /// let c = NurbsCurve2::clamped_uniform(3, (0..6).map(|i| DVec2::new(i as f64, (i % 2) as f64)).collect())?;
    /// let d = c.insert_knot(0.4, 2)?;
    /// assert_eq!(d.num_control_points(), 8);
    /// assert!((d.point(0.7) - c.point(0.7)).length() < 1e-14);
    /// # Ok::<(), armature::CurveError>(())
    /// ```
    ///
    /// # Errors
    /// [`CurveError::OutsideDomain`] unless `u_min <= u < u_max`;
    /// [`CurveError::Parameter`] when the multiplicity would exceed `p`;
    /// [`CurveError::Limit`] when the curve would have more control points
    /// than [`Limits::max_curve_points`](crate::limits::Limits::max_curve_points).
    pub fn insert_knot(&self, u: f64, times: usize) -> Result<Self, CurveError> {
        let (a, b) = self.domain();
        if !(u >= a && u < b) {
            return Err(CurveError::OutsideDomain { name: "u", value: u, min: a, max: b });
        }
        if times == 0 {
            return Ok(self.clone());
        }
        let p = self.degree();
        let s = self.knot_vector().multiplicity(u);
        if s.saturating_add(times) > p {
            return Err(ParameterError::Count {
                name: "times",
                expected: "at most p minus the knot's current multiplicity",
                value: times,
            }
            .into());
        }
        crate::limits::Limits::current().check_curve_points(
            "control points after knot insertion",
            self.num_control_points() + times,
        )?;
        let (kv, pts) = insert_raw::<P>(self.knot_vector(), self.homogeneous_points(), u, times);
        Ok(Self::from_parts(kv, pts))
    }

    /// Insert all of `new_knots` (sorted, non-decreasing, inside
    /// `[u_min, u_max)`) at once (The NURBS Book A5.4). The curve is unchanged.
    ///
    /// # Errors
    /// [`CurveError::KnotNotFinite`], [`CurveError::KnotsDecreasing`],
    /// [`CurveError::OutsideDomain`], or [`CurveError::MultiplicityTooHigh`] for the
    /// refined vector; [`CurveError::Limit`] when the refined curve would have
    /// more control points than
    /// [`Limits::max_curve_points`](crate::limits::Limits::max_curve_points)
    /// (checked before anything is allocated).
    pub fn refine(&self, new_knots: &[f64]) -> Result<Self, CurveError> {
        if new_knots.is_empty() {
            return Ok(self.clone());
        }
        crate::limits::Limits::current().check_curve_points(
            "control points after refinement",
            self.num_control_points().saturating_add(new_knots.len()),
        )?;
        let (lo, hi) = self.domain();
        for (index, &x) in new_knots.iter().enumerate() {
            if !x.is_finite() {
                return Err(CurveError::KnotNotFinite { index, value: x });
            }
            if index > 0 && x < new_knots[index - 1] {
                return Err(CurveError::KnotsDecreasing {
                    index,
                    value: x,
                    prev: new_knots[index - 1],
                });
            }
            if !(x >= lo && x < hi) {
                return Err(CurveError::OutsideDomain {
                    name: "new knot",
                    value: x,
                    min: lo,
                    max: hi,
                });
            }
        }
        let p = self.degree();
        let u = self.knots();
        let pw = self.homogeneous_points();
        let n = pw.len() - 1;
        let m = n + p + 1;
        let r = new_knots.len() - 1;
        // Validate the merged vector first (multiplicities).
        let mut merged: Vec<f64> = u.iter().chain(new_knots).copied().collect();
        merged.sort_by(f64::total_cmp);
        KnotVector::new(p, merged)?;

        let kv = self.knot_vector();
        let a = kv.find_span(new_knots[0]);
        let b = kv.find_span(new_knots[r]) + 1;
        let mut q = vec![<P::Homogeneous as Vector>::ZERO; n + r + 2];
        let mut ub = vec![0.0; m + r + 2];
        q[..=(a - p)].copy_from_slice(&pw[..=(a - p)]);
        for j in (b - 1)..=n {
            q[j + r + 1] = pw[j];
        }
        ub[..=a].copy_from_slice(&u[..=a]);
        for j in (b + p)..=m {
            ub[j + r + 1] = u[j];
        }
        let mut i = b + p - 1;
        let mut k = b + p + r;
        for j in (0..=r).rev() {
            while new_knots[j] <= u[i] && i > a {
                q[k - p - 1] = pw[i - p - 1];
                ub[k] = u[i];
                k -= 1;
                i -= 1;
            }
            q[k - p - 1] = q[k - p];
            for l in 1..=p {
                let ind = k - p + l;
                let alfa = ub[k + l] - new_knots[j];
                if alfa == 0.0 {
                    q[ind - 1] = q[ind];
                } else {
                    let alfa = alfa / (ub[k + l] - u[i - p + l]);
                    q[ind - 1] = q[ind - 1] * alfa + q[ind] * (1.0 - alfa);
                }
            }
            ub[k] = new_knots[j];
            k = k.saturating_sub(1);
        }
        Ok(Self::from_parts(KnotVector::from_trusted(p, ub), q))
    }

    /// Split at `u` into the curves on `[u_min, u]` and `[u, u_max]`; each
    /// piece is clamped at the cut and keeps the original parameterisation.
    ///
    /// # Errors
    /// [`CurveError::OutsideDomain`] unless `u_min < u < u_max`.
    pub fn split_at(&self, u: f64) -> Result<(Self, Self), CurveError> {
        let (a, b) = self.domain();
        if !(u > a && u < b) {
            return Err(CurveError::OutsideDomain { name: "u", value: u, min: a, max: b });
        }
        let p = self.degree();
        let s = self.knot_vector().multiplicity(u);
        let (kv, q) = insert_raw::<P>(self.knot_vector(), self.homogeneous_points(), u, p - s);
        let k = kv.knots();
        let idx = k.partition_point(|&x| x < u);
        let mut lk = k[..idx + p].to_vec();
        lk.push(u);
        let left = Self::from_parts(KnotVector::from_trusted(p, lk), q[..idx].to_vec());
        let mut rk = vec![u];
        rk.extend_from_slice(&k[idx..]);
        let right = Self::from_parts(KnotVector::from_trusted(p, rk), q[idx - 1..].to_vec());
        Ok((left, right))
    }

    /// The same curve with its knot vector clamped (end multiplicity `p + 1`) so
    /// that it interpolates its end control points. Clamped curves are returned
    /// unchanged.
    #[must_use]
    pub fn clamped(&self) -> Self {
        if self.knot_vector().is_clamped() {
            return self.clone();
        }
        let c = self.clamp_start().reversed().clamp_start().reversed();
        // Reversal rounds interior knots (a + b - x); the clamped vector is
        // known exactly: [a; p+1], the original interior knots, [b; p+1].
        let p = self.degree();
        let (a, b) = self.domain();
        let mut k = vec![a; p + 1];
        k.extend(self.knots().iter().copied().filter(|&x| x > a && x < b));
        k.extend(std::iter::repeat_n(b, p + 1));
        debug_assert_eq!(k.len(), c.knots().len());
        if k.len() != c.knots().len() {
            return c;
        }
        Self::from_parts(KnotVector::from_trusted(p, k), c.homogeneous_points().to_vec())
    }

    fn clamp_start(&self) -> Self {
        let p = self.degree();
        let (a, _) = self.domain();
        let k = self.knots();
        if k[0] == a && k[p] == a {
            return self.clone();
        }
        let s = self.knot_vector().multiplicity(a);
        let (kv, q) = insert_raw::<P>(self.knot_vector(), self.homogeneous_points(), a, p - s);
        let k = kv.knots();
        let idx = k.partition_point(|&x| x < a);
        let mut nk = vec![a];
        nk.extend_from_slice(&k[idx..]);
        Self::from_parts(KnotVector::from_trusted(p, nk), q[idx - 1..].to_vec())
    }

    /// The curve traversed backwards on the same domain: `C'(u) = C(a + b − u)`.
    #[must_use]
    pub fn reversed(&self) -> Self {
        let (a, b) = self.domain();
        let k: Vec<f64> = self.knots().iter().rev().map(|&x| a + b - x).collect();
        let q: Vec<P::Homogeneous> = self.homogeneous_points().iter().rev().copied().collect();
        let mut kv = KnotVector::from_trusted(self.degree(), k);
        // Keep the domain ends bit-exact.
        let p = self.degree();
        let len = kv.len();
        let mut raw = kv.into_knots();
        for (i, x) in raw.iter_mut().enumerate() {
            let orig = self.knots()[len - 1 - i];
            if orig == a {
                *x = b;
            } else if orig == b {
                *x = a;
            }
        }
        kv = KnotVector::from_trusted(p, raw);
        Self::from_parts(kv, q)
    }

    /// The same curve with degree raised by `t` (The NURBS Book A5.9, on the
    /// clamped form). Each distinct interior knot gains `t` in multiplicity,
    /// so continuity is preserved.
    ///
    /// # Errors
    /// [`CurveError::Limit`] when `p + t` is above
    /// [`Limits::max_degree`](crate::limits::Limits::max_degree) or the
    /// elevated curve's control points (`n + 1 + t` per distinct knot span)
    /// are more than
    /// [`Limits::max_curve_points`](crate::limits::Limits::max_curve_points);
    /// both are checked before anything is allocated.
    pub fn elevate_degree(&self, t: usize) -> Result<Self, CurveError> {
        if t == 0 {
            return Ok(self.clone());
        }
        let limits = crate::limits::Limits::current();
        limits.check_degree("degree after elevation", self.degree().saturating_add(t))?;
        // A5.9 adds t control points per Bezier segment of the clamped curve.
        let segments = self.knot_vector().distinct().count().saturating_sub(1);
        let count = self.num_control_points().saturating_add(t.saturating_mul(segments));
        limits.check_curve_points("control points after elevation", count)?;
        let c = self.clamped();
        let (kv, q) = elevate_raw::<P>(c.knot_vector(), c.homogeneous_points(), t);
        Ok(Self::from_parts(kv, q))
    }
}

/// A5.1 on raw data; the caller guarantees `a <= u < b` and `s + r <= p`.
pub(crate) fn insert_raw<P: ControlPoint>(
    kv: &KnotVector,
    pw: &[P::Homogeneous],
    u: f64,
    r: usize,
) -> (KnotVector, Vec<P::Homogeneous>) {
    let p = kv.degree();
    let up = kv.knots();
    if r == 0 {
        return (kv.clone(), pw.to_vec());
    }
    let np = pw.len() - 1;
    let mp = np + p + 1;
    let k = kv.find_span(u);
    let s = kv.multiplicity(u);
    let mut uq = Vec::with_capacity(mp + r + 1);
    uq.extend_from_slice(&up[..=k]);
    uq.extend(std::iter::repeat_n(u, r));
    uq.extend_from_slice(&up[k + 1..]);
    let mut qw = vec![<P::Homogeneous as Vector>::ZERO; np + r + 1];
    qw[..=(k - p)].copy_from_slice(&pw[..=(k - p)]);
    qw[(k - s + r)..=(np + r)].copy_from_slice(&pw[(k - s)..=np]);
    let mut rw: Vec<P::Homogeneous> = (0..=(p - s)).map(|i| pw[k - p + i]).collect();
    let mut l = k - p;
    for j in 1..=r {
        l = k - p + j;
        for i in 0..=(p - j - s) {
            let alpha = (u - up[l + i]) / (up[i + k + 1] - up[l + i]);
            rw[i] = rw[i + 1] * alpha + rw[i] * (1.0 - alpha);
        }
        qw[l] = rw[0];
        qw[k + r - j - s] = rw[p - j - s];
    }
    if l + 1 < k - s {
        qw[(l + 1)..(k - s)].copy_from_slice(&rw[1..(k - s - l)]);
    }
    (KnotVector::from_trusted(p, uq), qw)
}

/// A5.9 on a clamped curve.
#[allow(clippy::explicit_counter_loop, reason = "kept in the notation of The NURBS Book's A5.9")]
fn elevate_raw<P: ControlPoint>(
    kv: &KnotVector,
    pw: &[P::Homogeneous],
    t: usize,
) -> (KnotVector, Vec<P::Homogeneous>) {
    type H<P> = <P as ControlPoint>::Homogeneous;
    let zero = <H<P> as Vector>::ZERO;
    let p = kv.degree();
    let u = kv.knots();
    let n = pw.len() - 1;
    let m = n + p + 1;
    let ph = p + t;
    let ph2 = ph / 2;
    // Bezier degree-elevation coefficients.
    let mut bezalfs = vec![vec![0.0; p + 1]; ph + 1];
    bezalfs[0][0] = 1.0;
    bezalfs[ph][p] = 1.0;
    for i in 1..=ph2 {
        let inv = 1.0 / binomial(ph, i);
        let mpi = p.min(i);
        for j in i.saturating_sub(t)..=mpi {
            bezalfs[i][j] = inv * binomial(p, j) * binomial(t, i - j);
        }
    }
    for i in (ph2 + 1)..ph {
        let mpi = p.min(i);
        for j in i.saturating_sub(t)..=mpi {
            bezalfs[i][j] = bezalfs[ph - i][p - j];
        }
    }
    // Upper bounds on output sizes: each distinct interior knot gains t.
    let distinct = kv.distinct().count();
    let cap_pts = n + 1 + t * (distinct - 1) + 1;
    let mut qw = vec![zero; cap_pts + ph + 1];
    let mut uh = vec![0.0; cap_pts + 2 * ph + 2];
    let mut bpts = vec![zero; p + 1];
    let mut ebpts = vec![zero; ph + 1];
    let mut next_bpts = vec![zero; p.saturating_sub(1).max(1)];
    let mut alfs = vec![0.0; p.saturating_sub(1).max(1)];

    let mut mh = ph;
    let mut kind = ph + 1;
    let mut r: isize = -1;
    let mut a = p;
    let mut b = p + 1;
    let mut cind = 1;
    let mut ua = u[0];
    qw[0] = pw[0];
    for x in uh.iter_mut().take(ph + 1) {
        *x = ua;
    }
    bpts[..=p].copy_from_slice(&pw[..=p]);
    while b < m {
        let i0 = b;
        while b < m && u[b] == u[b + 1] {
            b += 1;
        }
        let mul = b - i0 + 1;
        mh += mul + t;
        let ub = u[b];
        let oldr = r;
        r = p as isize - mul as isize;
        let lbz = if oldr > 0 { ((oldr + 2) / 2) as usize } else { 1 };
        let rbz = if r > 0 { ph - ((r + 1) / 2) as usize } else { ph };
        if r > 0 {
            // Insert knot ub r times to get the Bezier segment.
            let numer = ub - ua;
            let mut k = p;
            while k > mul {
                alfs[k - mul - 1] = numer / (u[a + k] - ua);
                k -= 1;
            }
            for j in 1..=(r as usize) {
                let save = r as usize - j;
                let s = mul + j;
                let mut k = p;
                while k >= s {
                    bpts[k] = bpts[k] * alfs[k - s] + bpts[k - 1] * (1.0 - alfs[k - s]);
                    k -= 1;
                }
                next_bpts[save] = bpts[p];
            }
        }
        // Degree-elevate the Bezier segment.
        for i in lbz..=ph {
            ebpts[i] = zero;
            let mpi = p.min(i);
            for j in i.saturating_sub(t)..=mpi {
                ebpts[i] += bpts[j] * bezalfs[i][j];
            }
        }
        if oldr > 1 {
            // Remove knot ua oldr - 1 times.
            let oldr = oldr as usize;
            let mut first = kind - 2;
            let mut last = kind;
            let den = ub - ua;
            let bet = (ub - uh[kind - 1]) / den;
            for tr in 1..oldr {
                let mut i = first;
                let mut j = last;
                let mut kj = j - kind + 1;
                while j - i > tr {
                    if i < cind {
                        let alf = (ub - uh[i]) / (ua - uh[i]);
                        qw[i] = qw[i] * alf + qw[i - 1] * (1.0 - alf);
                    }
                    if j >= lbz {
                        if j - tr <= kind - ph + oldr {
                            let gam = (ub - uh[j - tr]) / den;
                            ebpts[kj] = ebpts[kj] * gam + ebpts[kj + 1] * (1.0 - gam);
                        } else {
                            ebpts[kj] = ebpts[kj] * bet + ebpts[kj + 1] * (1.0 - bet);
                        }
                    }
                    i += 1;
                    j -= 1;
                    kj = kj.wrapping_sub(1);
                }
                first -= 1;
                last += 1;
            }
        }
        if a != p {
            // Load the knot ua.
            let reps = ph as isize - oldr;
            for _ in 0..reps.max(0) {
                uh[kind] = ua;
                kind += 1;
            }
        }
        for j in lbz..=rbz {
            qw[cind] = ebpts[j];
            cind += 1;
        }
        if b < m {
            // Set up for the next pass.
            let rr = r.max(0) as usize;
            bpts[..rr].copy_from_slice(&next_bpts[..rr]);
            for j in rr..=p {
                bpts[j] = pw[b - p + j];
            }
            a = b;
            b += 1;
            ua = ub;
        } else {
            for i in 0..=ph {
                uh[kind + i] = ub;
            }
        }
    }
    let nh = mh - ph - 1;
    qw.truncate(nh + 1);
    uh.truncate(mh + 1);
    (KnotVector::from_trusted(ph, uh), qw)
}

impl NurbsCurve<DVec3> {
    /// Transform by a 4×4 matrix acting on the homogeneous control points.
    ///
    /// For an affine matrix this is the affine image of the curve (the
    /// weights are unchanged); for a projective one (last row not
    /// `(0, 0, 0, 1)`) it is the exact perspective image of the rational curve.
    ///
    /// # Errors
    /// [`CurveError::TransformWeight`] when a weight becomes non-positive (the
    /// image passes through infinity), [`CurveError::PointNotFinite`] for a
    /// non-finite matrix.
    pub fn transform(&self, m: &DMat4) -> Result<Self, CurveError> {
        let q: Vec<_> = self.homogeneous_points().iter().map(|h| *m * *h).collect();
        check_transformed::<DVec3>(&q)?;
        Self::from_homogeneous(self.knot_vector().clone(), q)
    }
}

impl NurbsCurve<DVec2> {
    /// Transform by a 3×3 matrix acting on the homogeneous control points
    /// (affine or projective), as [`NurbsCurve::<DVec3>::transform`] does in 3-D.
    ///
    /// # Errors
    /// [`CurveError::TransformWeight`] or [`CurveError::PointNotFinite`].
    pub fn transform(&self, m: &DMat3) -> Result<Self, CurveError> {
        let q: Vec<_> = self.homogeneous_points().iter().map(|h| *m * *h).collect();
        check_transformed::<DVec2>(&q)?;
        Self::from_homogeneous(self.knot_vector().clone(), q)
    }
}

fn check_transformed<P: ControlPoint>(q: &[P::Homogeneous]) -> Result<(), CurveError> {
    for (index, h) in q.iter().enumerate() {
        let w = P::weight_of(*h);
        if w.is_finite() && w <= 0.0 {
            return Err(CurveError::TransformWeight { index, value: w });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{circle, NurbsCurve3};

    fn sample() -> NurbsCurve3 {
        let pts = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 2.0, 0.5),
            DVec3::new(2.0, -1.0, 1.0),
            DVec3::new(3.0, 3.0, -1.0),
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(5.0, 1.0, 2.0),
            DVec3::new(6.0, -2.0, 0.0),
        ];
        let w = vec![1.0, 0.5, 2.0, 1.0, 3.0, 0.7, 1.0];
        NurbsCurve3::new(3, vec![0., 0., 0., 0., 0.2, 0.5, 0.5, 1., 1., 1., 1.], pts, Some(w))
            .unwrap()
    }

    fn assert_same(a: &NurbsCurve3, b: &NurbsCurve3, what: &str) {
        let (u0, u1) = a.domain();
        for i in 0..=400 {
            let u = u0 + (u1 - u0) * i as f64 / 400.0;
            let d = (a.point(u) - b.point(u)).length();
            assert!(d < 1e-12, "{what}: differs by {d:e} at u={u}");
        }
    }

    #[test]
    fn insertion_refinement_and_elevation_preserve_the_curve() {
        let c = sample();
        assert_same(&c, &c.insert_knot(0.3, 2).unwrap(), "insert 0.3 x2");
        assert_same(&c, &c.insert_knot(0.5, 1).unwrap(), "insert at double knot");
        assert_same(&c, &c.insert_knot(0.0, 1).unwrap_or_else(|_| c.clone()), "insert at start");
        assert_same(&c, &c.refine(&[0.1, 0.1, 0.3, 0.5, 0.9]).unwrap(), "refine");
        for t in 1..=3 {
            let e = c.elevate_degree(t).unwrap();
            assert_eq!(e.degree(), 3 + t, "{:?}", e.knots());
            // Distinct interior knots 0.2 (1) and 0.5 (2) each gain t.
            assert_eq!(e.knot_vector().multiplicity(0.2), 1 + t);
            assert_eq!(e.knot_vector().multiplicity(0.5), 2 + t);
            assert_same(&c, &e, &format!("elevate by {t}"));
        }
    }

    #[test]
    fn split_halves_reproduce_the_curve() {
        let c = sample();
        for &u in &[0.1, 0.2, 0.5, 0.77] {
            let (l, r) = c.split_at(u).unwrap();
            assert_eq!(l.domain(), (0.0, u));
            assert_eq!(r.domain(), (u, 1.0));
            for i in 0..=100 {
                let s = i as f64 / 100.0;
                let (ul, ur) = (u * s, u + (1.0 - u) * s);
                assert!((l.point(ul) - c.point(ul)).length() < 1e-12, "left at {ul}");
                assert!((r.point(ur) - c.point(ur)).length() < 1e-12, "right at {ur}");
            }
        }
        assert!(matches!(c.split_at(0.0), Err(CurveError::OutsideDomain { .. })));
    }

    #[test]
    fn reversal_and_clamping() {
        let c = sample();
        let r = c.reversed();
        for i in 0..=100 {
            let u = i as f64 / 100.0;
            assert!((r.point(u) - c.point(1.0 - u)).length() < 1e-12);
        }
        let un = NurbsCurve3::new(
            2,
            vec![0.0, 0.5, 1.0, 2.0, 2.5, 3.0, 4.0],
            vec![DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE],
            Some(vec![1.0, 2.0, 0.5, 1.0]),
        )
        .unwrap();
        let cl = un.clamped();
        assert!(cl.knot_vector().is_clamped(), "{:?}", cl.knots());
        assert_eq!(cl.domain(), un.domain());
        assert_same(&un, &cl, "clamped");
        assert!((cl.to_control_points()[0] - un.point(1.0)).length() < 1e-14);
        assert_same(&un, &un.elevate_degree(2).unwrap(), "elevate unclamped");
    }

    #[test]
    fn projective_transform_maps_the_rational_curve() {
        let c = circle(DVec3::ZERO, DVec3::X, DVec3::Y, 1.0).unwrap();
        let m = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.2, 0.0, 0.0, 1.0, 0.0, 0.5, 0.0, 0.0, 1.0,
        ]);
        let t = c.transform(&m).unwrap();
        for i in 0..=100 {
            let u = i as f64 / 100.0;
            let p = c.point(u);
            let expect = m.project_point3(p);
            assert!((t.point(u) - expect).length() < 1e-13, "at {u}");
        }
        let affine = DMat4::from_scale_rotation_translation(
            DVec3::splat(2.0),
            glam::DQuat::from_rotation_z(0.3),
            DVec3::new(1.0, 2.0, 3.0),
        );
        let a = c.transform(&affine).unwrap();
        assert_eq!(a.to_weights(), c.to_weights());
        assert!((a.point(0.3) - affine.transform_point3(c.point(0.3))).length() < 1e-13);
        let bad = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, -5.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        assert!(matches!(c.transform(&bad), Err(CurveError::TransformWeight { .. })));
    }

    #[test]
    fn invalid_operation_inputs() {
        let c = sample();
        let e = c.insert_knot(0.5, 2).unwrap_err();
        assert!(
            matches!(e, CurveError::Parameter(ParameterError::Count { name: "times", .. })),
            "{e:?}"
        );
        let e = c.insert_knot(1.5, 1).unwrap_err();
        assert!(e.to_string().contains("1.5"), "{e}");
        let e = c.refine(&[0.4, 0.3]).unwrap_err();
        assert!(matches!(e, CurveError::KnotsDecreasing { index: 1, .. }), "{e:?}");
        let e = c.refine(&[0.5, 0.5]).unwrap_err();
        assert!(matches!(e, CurveError::MultiplicityTooHigh { .. }), "{e:?}");
        let e = c.refine(&[f64::NAN]).unwrap_err();
        assert!(matches!(e, CurveError::KnotNotFinite { .. }), "{e:?}");
    }
}
