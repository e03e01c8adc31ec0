//! Six-dimensional spatial algebra in `f64` (Featherstone, "Rigid Body
//! Dynamics Algorithms", 2008, Chapter 2): motion and force vectors in
//! Plücker coordinates, angular part first, all expressed in the world frame
//! about the world origin, and symmetric 6 × 6 inertias stored as 3 × 3
//! blocks.

use glam::{DMat3, DVec3};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A spatial motion or force vector: `(angular, linear)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct SVec {
    /// Angular part (ω, or the moment n about the origin).
    pub(super) ang: DVec3,
    /// Linear part (the velocity of the body point at the origin, or the force).
    pub(super) lin: DVec3,
}

impl SVec {
    pub(super) const ZERO: Self = Self { ang: DVec3::ZERO, lin: DVec3::ZERO };

    pub(super) fn new(ang: DVec3, lin: DVec3) -> Self {
        Self { ang, lin }
    }

    /// The pairing of a motion and a force vector (power), or the plain
    /// 6-D dot product.
    pub(super) fn dot(self, o: Self) -> f64 {
        self.ang.dot(o.ang) + self.lin.dot(o.lin)
    }

    /// The motion cross product `self ×ₘ m` (Featherstone eq. 2.31).
    pub(super) fn cross_motion(self, m: Self) -> Self {
        Self { ang: self.ang.cross(m.ang), lin: self.ang.cross(m.lin) + self.lin.cross(m.ang) }
    }

    /// The force cross product `self ×* f` (Featherstone eq. 2.32).
    pub(super) fn cross_force(self, f: Self) -> Self {
        Self { ang: self.ang.cross(f.ang) + self.lin.cross(f.lin), lin: self.ang.cross(f.lin) }
    }
}

impl Add for SVec {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }
}

impl Sub for SVec {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self { ang: self.ang - o.ang, lin: self.lin - o.lin }
    }
}

impl Neg for SVec {
    type Output = Self;
    fn neg(self) -> Self {
        Self { ang: -self.ang, lin: -self.lin }
    }
}

impl Mul<f64> for SVec {
    type Output = Self;
    fn mul(self, s: f64) -> Self {
        Self { ang: self.ang * s, lin: self.lin * s }
    }
}

impl AddAssign for SVec {
    fn add_assign(&mut self, o: Self) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

impl SubAssign for SVec {
    fn sub_assign(&mut self, o: Self) {
        self.ang -= o.ang;
        self.lin -= o.lin;
    }
}

/// The matrix of `c × ·`.
pub(super) fn skew(c: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, c.z, -c.y),
        DVec3::new(-c.z, 0.0, c.x),
        DVec3::new(c.y, -c.x, 0.0),
    )
}

/// `x yᵀ`.
fn outer(x: DVec3, y: DVec3) -> DMat3 {
    DMat3::from_cols(x * y.x, x * y.y, x * y.z)
}

/// A symmetric 6 × 6 matrix `[[a, b], [bᵀ, c]]` (a rigid-body or
/// articulated-body inertia).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Mat6 {
    pub(super) a: DMat3,
    pub(super) b: DMat3,
    pub(super) c: DMat3,
}

impl Default for Mat6 {
    fn default() -> Self {
        Self::ZERO
    }
}

impl Mat6 {
    pub(super) const ZERO: Self = Self { a: DMat3::ZERO, b: DMat3::ZERO, c: DMat3::ZERO };

    /// The spatial inertia about the world origin of a body of mass `m`
    /// with centre of mass `c` and rotational inertia `ic` about the centre,
    /// both in world axes (Featherstone eq. 2.63).
    pub(super) fn rigid(m: f64, c: DVec3, ic: DMat3) -> Self {
        let cx = skew(c);
        Self { a: ic - cx * cx * m, b: cx * m, c: DMat3::from_diagonal(DVec3::splat(m)) }
    }

    pub(super) fn mul(&self, v: SVec) -> SVec {
        SVec {
            ang: self.a * v.ang + self.b * v.lin,
            lin: self.b.transpose() * v.ang + self.c * v.lin,
        }
    }

    /// `self −= s · x yᵀ` on the stored blocks (the caller keeps the sum
    /// symmetric).
    pub(super) fn sub_outer(&mut self, x: SVec, y: SVec, s: f64) {
        self.a -= outer(x.ang, y.ang) * s;
        self.b -= outer(x.ang, y.lin) * s;
        self.c -= outer(x.lin, y.lin) * s;
    }

    pub(super) fn add_assign(&mut self, o: &Self) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }

    /// Row-major dense copy.
    pub(super) fn to_dense(self, out: &mut [f64; 36]) {
        let bt = self.b.transpose();
        for r in 0..3 {
            for q in 0..3 {
                out[r * 6 + q] = self.a.col(q)[r];
                out[r * 6 + 3 + q] = self.b.col(q)[r];
                out[(r + 3) * 6 + q] = bt.col(q)[r];
                out[(r + 3) * 6 + 3 + q] = self.c.col(q)[r];
            }
        }
    }
}

/// In-place Cholesky factorisation `A = L Lᵀ` of a row-major `n × n`
/// symmetric matrix (the lower triangle receives `L`). False when the
/// matrix is not positive definite.
pub(super) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place with the factor from [`cholesky`].
pub(super) fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}
