//! The small amount of math armature adds on top of [`glam`].
//!
//! Curves and surfaces are generic over a [`ControlPoint`]: a point of the
//! ambient space (`DVec2` or `DVec3`) that knows its homogeneous form
//! (`DVec3` or `DVec4`, the weight last). Everything geometric is `f64`.

use glam::{DVec2, DVec3, DVec4};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A vector-space element: what both points and homogeneous points support.
pub trait Vector:
    Copy
    + Debug
    + PartialEq
    + Default
    + Add<Output = Self>
    + AddAssign
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
    + 'static
{
    /// The zero vector.
    const ZERO: Self;
    /// Number of coordinates.
    const DIM: usize;
    /// Euclidean dot product.
    fn dot(self, other: Self) -> f64;
    /// Coordinate `i` (`0..DIM`).
    fn coord(self, i: usize) -> f64;
    /// Build from coordinates; missing ones are zero.
    fn from_coords(c: &[f64]) -> Self;
    /// Whether every coordinate is finite.
    fn is_finite_all(self) -> bool;
    /// Euclidean length.
    #[inline]
    fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// Componentwise linear interpolation `self + (other - self) * t`.
    #[inline]
    fn lerp_to(self, other: Self, t: f64) -> Self {
        self + (other - self) * t
    }
    /// `acc + self·s`, each coordinate with one rounding (`f64::mul_add`)
    /// where the type provides it (the glam vectors do). Fast only in code
    /// compiled with FMA ([`crate::simd`]); elsewhere `mul_add` is a library
    /// call. The default rounds twice.
    #[inline(always)]
    fn mul_add_fused(self, s: f64, acc: Self) -> Self {
        acc + self * s
    }
}

/// A control point of a (possibly rational) curve or surface.
///
/// Implemented for [`DVec2`] (2-D, homogeneous [`DVec3`]) and [`DVec3`]
/// (3-D, homogeneous [`DVec4`]).
pub trait ControlPoint: Vector {
    /// The homogeneous form `(w·x, w·y, [w·z,] w)`.
    type Homogeneous: Vector;
    /// Lift to homogeneous coordinates with weight `w`.
    fn lift(self, w: f64) -> Self::Homogeneous;
    /// The weight (last coordinate) of a homogeneous point.
    fn weight_of(h: Self::Homogeneous) -> f64;
    /// The weighted coordinates of a homogeneous point, without division.
    fn numerator_of(h: Self::Homogeneous) -> Self;
    /// Project a homogeneous point to the ambient space (divide by weight).
    #[inline]
    fn project(h: Self::Homogeneous) -> Self {
        Self::numerator_of(h) * (1.0 / Self::weight_of(h))
    }
}

impl Vector for DVec2 {
    const ZERO: Self = DVec2::ZERO;
    #[inline(always)]
    fn mul_add_fused(self, s: f64, acc: Self) -> Self {
        DVec2::new(self.x.mul_add(s, acc.x), self.y.mul_add(s, acc.y))
    }
    const DIM: usize = 2;
    #[inline]
    fn dot(self, o: Self) -> f64 {
        DVec2::dot(self, o)
    }
    #[inline]
    fn coord(self, i: usize) -> f64 {
        self[i]
    }
    fn from_coords(c: &[f64]) -> Self {
        DVec2::new(c.first().copied().unwrap_or(0.0), c.get(1).copied().unwrap_or(0.0))
    }
    #[inline]
    fn is_finite_all(self) -> bool {
        self.is_finite()
    }
}

impl Vector for DVec3 {
    const ZERO: Self = DVec3::ZERO;
    #[inline(always)]
    fn mul_add_fused(self, s: f64, acc: Self) -> Self {
        DVec3::new(self.x.mul_add(s, acc.x), self.y.mul_add(s, acc.y), self.z.mul_add(s, acc.z))
    }
    const DIM: usize = 3;
    #[inline]
    fn dot(self, o: Self) -> f64 {
        DVec3::dot(self, o)
    }
    #[inline]
    fn coord(self, i: usize) -> f64 {
        self[i]
    }
    fn from_coords(c: &[f64]) -> Self {
        let g = |i: usize| c.get(i).copied().unwrap_or(0.0);
        DVec3::new(g(0), g(1), g(2))
    }
    #[inline]
    fn is_finite_all(self) -> bool {
        self.is_finite()
    }
}

impl Vector for DVec4 {
    const ZERO: Self = DVec4::ZERO;
    #[inline(always)]
    fn mul_add_fused(self, s: f64, acc: Self) -> Self {
        DVec4::new(
            self.x.mul_add(s, acc.x),
            self.y.mul_add(s, acc.y),
            self.z.mul_add(s, acc.z),
            self.w.mul_add(s, acc.w),
        )
    }
    const DIM: usize = 4;
    #[inline]
    fn dot(self, o: Self) -> f64 {
        DVec4::dot(self, o)
    }
    #[inline]
    fn coord(self, i: usize) -> f64 {
        self[i]
    }
    fn from_coords(c: &[f64]) -> Self {
        let g = |i: usize| c.get(i).copied().unwrap_or(0.0);
        DVec4::new(g(0), g(1), g(2), g(3))
    }
    #[inline]
    fn is_finite_all(self) -> bool {
        self.is_finite()
    }
}

impl ControlPoint for DVec2 {
    type Homogeneous = DVec3;
    #[inline]
    fn lift(self, w: f64) -> DVec3 {
        DVec3::new(self.x * w, self.y * w, w)
    }
    #[inline]
    fn weight_of(h: DVec3) -> f64 {
        h.z
    }
    #[inline]
    fn numerator_of(h: DVec3) -> DVec2 {
        DVec2::new(h.x, h.y)
    }
}

impl ControlPoint for DVec3 {
    type Homogeneous = DVec4;
    #[inline]
    fn lift(self, w: f64) -> DVec4 {
        DVec4::new(self.x * w, self.y * w, self.z * w, w)
    }
    #[inline]
    fn weight_of(h: DVec4) -> f64 {
        h.w
    }
    #[inline]
    fn numerator_of(h: DVec4) -> DVec3 {
        DVec3::new(h.x, h.y, h.z)
    }
}

/// Binomial coefficient `C(n, k)` as `f64` (exact for the small `n` used by splines).
#[must_use]
pub fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    let mut r = 1.0;
    for i in 0..k {
        r = r * (n - i) as f64 / (i + 1) as f64;
    }
    r.round()
}

/// Solve `A x = b` in place for a dense `n × n` row-major `a` by Gaussian
/// elimination with partial pivoting; `b` holds vectors (one right-hand side
/// per coordinate) and receives `x`.
///
/// # Errors
/// `Err(column)` when the matrix is singular to working precision.
// Kept as the reference the banded loft solve is tested against
// (`surface::primitives` tests); no library path needs a dense solve.
#[cfg_attr(not(test), allow(dead_code, reason = "the tests' reference for the banded loft solve"))]
pub(crate) fn solve_dense<V: Vector>(a: &mut [f64], b: &mut [V], n: usize) -> Result<(), usize> {
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&x, &y| a[x * n + col].abs().total_cmp(&a[y * n + col].abs()))
            .unwrap_or(col);
        let pv = a[piv * n + col];
        if !(pv.abs() > 1e-300) {
            return Err(col);
        }
        if piv != col {
            for k in 0..n {
                a.swap(col * n + k, piv * n + k);
            }
            b.swap(col, piv);
        }
        for r in (col + 1)..n {
            let f = a[r * n + col] / a[col * n + col];
            if f != 0.0 {
                for k in col..n {
                    a[r * n + k] -= f * a[col * n + k];
                }
                let bc = b[col];
                b[r] = b[r] - bc * f;
            }
        }
    }
    for col in (0..n).rev() {
        let mut acc = b[col];
        for k in (col + 1)..n {
            acc = acc - b[k] * a[col * n + k];
        }
        b[col] = acc * (1.0 / a[col * n + col]);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binomials_match_pascal() {
        assert_eq!(binomial(5, 2), 10.0);
        assert_eq!(binomial(10, 0), 1.0);
        assert_eq!(binomial(10, 10), 1.0);
        assert_eq!(binomial(3, 4), 0.0);
        for n in 1..20 {
            for k in 1..n {
                assert_eq!(
                    binomial(n, k),
                    binomial(n - 1, k - 1) + binomial(n - 1, k),
                    "C({n},{k})"
                );
            }
        }
    }

    #[test]
    fn dense_solve_with_pivoting() {
        // The first pivot is zero: partial pivoting must swap rows.
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0];
        let x = [DVec2::new(1.0, -1.0), DVec2::new(2.0, 0.5), DVec2::new(-3.0, 4.0)];
        let mut b: Vec<DVec2> =
            (0..3).map(|r| x[0] * a[r * 3] + x[1] * a[r * 3 + 1] + x[2] * a[r * 3 + 2]).collect();
        solve_dense(&mut a, &mut b, 3).unwrap();
        for (got, want) in b.iter().zip(&x) {
            assert!((*got - *want).length() < 1e-14, "{got:?} vs {want:?}");
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        let mut rhs = vec![DVec2::ONE, DVec2::ONE];
        assert!(solve_dense(&mut singular, &mut rhs, 2).is_err());
    }

    #[test]
    fn homogeneous_round_trip() {
        let p = DVec3::new(1.0, -2.0, 3.0);
        let h = p.lift(0.5);
        assert_eq!(h, DVec4::new(0.5, -1.0, 1.5, 0.5));
        assert_eq!(DVec3::project(h), p);
        let q = DVec2::new(4.0, 5.0);
        assert_eq!(DVec2::project(q.lift(2.0)), q);
    }
}
