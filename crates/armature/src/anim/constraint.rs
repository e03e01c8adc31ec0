//! Joint constraints (Chapter 21, Modeling Techniques: a shoulder is a ball
//! and socket that swivels freely in two directions with limited twist; a
//! knee is a hinge; a forearm's twist is done by two bones rather than in
//! the elbow).
//!
//! Every limit works on the joint's local rotation split into swing and
//! twist about the bone's axis `a` ([`swing_twist`]): `q = swing · twist`,
//! `twist` a rotation about `a` and `swing` a rotation about an axis
//! perpendicular to `a`. The swing is charted by its *tilt vector*
//! `τ = φ · u`, where `φ` is the swing angle and `u` the unit direction
//! (perpendicular to `a`) the bone tilts towards, written in a basis
//! `(b, c)` of the plane perpendicular to `a`; the twist by its angle `θ`
//! in `(−π, π]`. [`BallSocket::project`] returns the allowed rotation
//! nearest to the given one in that chart — `|τ − τ'|² + (θ − θ')²` — the
//! metric the swing–twist limits of PhysX, Jolt and Godot clamp in;
//! [`Hinge::project`] returns the allowed rotation nearest in the geodesic
//! angle on the rotation group.
//!
//! These are the constraint types the ragdoll and the inverse-kinematics
//! solvers use ([`JointLimit`]).

use crate::error::RigError;
use crate::validate;
use glam::{Quat, Vec3};
use std::f32::consts::PI;

/// Split `q` into `(swing, twist)` with `q = swing · twist`, `twist` a
/// rotation about the unit `axis` and `swing` about an axis perpendicular
/// to it (the swing–twist decomposition). A rotation that turns `axis`
/// exactly around (a half turn about a perpendicular axis) has no unique
/// twist: the twist is then the identity.
#[must_use]
pub fn swing_twist(q: Quat, axis: Vec3) -> (Quat, Quat) {
    let v = Vec3::new(q.x, q.y, q.z);
    let p = axis * v.dot(axis);
    let t = Quat::from_xyzw(p.x, p.y, p.z, q.w);
    let len = t.length();
    let twist = if len < 1e-9 { Quat::IDENTITY } else { t / len };
    let swing = q * twist.conjugate();
    (swing, twist)
}

/// The signed angle of a rotation about `axis`, in `(−π, π]`.
#[must_use]
pub fn twist_angle(twist: Quat, axis: Vec3) -> f32 {
    let s = Vec3::new(twist.x, twist.y, twist.z).dot(axis);
    let a = 2.0 * s.atan2(twist.w);
    wrap_angle(a)
}

/// `a` wrapped into `(−π, π]`.
fn wrap_angle(a: f32) -> f32 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

/// Two unit vectors `(b, c)` with `(a, b, c)` right-handed and
/// orthonormal, `b` the projection of `reference` (or of the world axis
/// least aligned with `a`).
fn basis(a: Vec3, reference: Vec3) -> (Vec3, Vec3) {
    let mut b = reference - a * reference.dot(a);
    if b.length_squared() < 1e-12 {
        let r = if a.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        b = r - a * r.dot(a);
    }
    let b = b.normalize();
    (b, a.cross(b))
}

fn unit_axis(name: &'static str, v: Vec3) -> Result<Vec3, RigError> {
    let len = v.length();
    if !(len.is_finite() && len > 1e-6) {
        let d = [f64::from(v.x), f64::from(v.y), f64::from(v.z)];
        return validate::vector(name, "finite and non-zero", &d);
    }
    Ok(v / len)
}

fn angle_in(
    name: &'static str,
    x: f32,
    lo: f32,
    hi: f32,
    expected: &'static str,
) -> Result<f32, RigError> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(x)
    } else {
        validate::scalar(name, expected, f64::from(x))
    }
}

/// A hinge: rotation about one axis only, between two angles (a knee, an
/// elbow, a finger joint).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Hinge {
    axis: Vec3,
    min: f32,
    max: f32,
}

impl Hinge {
    /// A hinge about `axis` (the joint's local frame) from `min` to `max`
    /// radians, `−π ≤ min ≤ max ≤ π`.
    ///
    /// # Errors
    /// [`RigError::Parameter`] for a zero or non-finite axis or angles out
    /// of order or range.
    pub fn new(axis: Vec3, min: f32, max: f32) -> Result<Self, RigError> {
        let axis = unit_axis("hinge axis", axis)?;
        let min = angle_in("hinge min", min, -PI, PI, "in [-π, π]")?;
        let max = angle_in("hinge max", max, min, PI, "in [min, π]")?;
        Ok(Self { axis, min, max })
    }

    /// The hinge axis (unit).
    #[must_use]
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The angle range `(min, max)`.
    #[must_use]
    pub fn range(&self) -> (f32, f32) {
        (self.min, self.max)
    }

    /// The rotation by `angle` about the axis.
    #[must_use]
    pub fn rotation(&self, angle: f32) -> Quat {
        Quat::from_axis_angle(self.axis, angle)
    }

    /// Whether `q` is a rotation about the axis within the range (to
    /// `tolerance` radians).
    #[must_use]
    pub fn allows(&self, q: Quat, tolerance: f32) -> bool {
        let p = self.project(q);
        p.angle_between(q) <= tolerance
    }

    /// The allowed rotation nearest to `q` (geodesic angle): the twist of
    /// `q` about the axis (the rotation about the axis nearest to `q`),
    /// its angle clamped to the range, to the nearer end when outside.
    #[must_use]
    pub fn project(&self, q: Quat) -> Quat {
        let (_, twist) = swing_twist(q, self.axis);
        let a = twist_angle(twist, self.axis);
        self.rotation(clamp_angle(a, self.min, self.max))
    }
}

/// `a` clamped to `[lo, hi]` on the circle: outside, the end nearer along
/// the circle.
fn clamp_angle(a: f32, lo: f32, hi: f32) -> f32 {
    if a >= lo && a <= hi {
        return a;
    }
    let d = |x: f32, y: f32| wrap_angle(x - y).abs();
    if d(a, lo) <= d(a, hi) {
        lo
    } else {
        hi
    }
}

/// A ball and socket with an asymmetric elliptical swing cone and a twist
/// range (a shoulder, a hip): the bone along `twist_axis` may tilt towards
/// `+b` by up to `swing[0]`, towards `−b` by `swing[1]`, towards `+c` by
/// `swing[2]` and towards `−c` by `swing[3]` (radians, each in `(0, π]`),
/// with an ellipse joining the four in each quadrant of the tilt plane; it
/// may twist about its axis from `twist_min` to `twist_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BallSocket {
    axis: Vec3,
    b: Vec3,
    c: Vec3,
    swing: [f32; 4],
    twist: (f32, f32),
}

impl BallSocket {
    /// A ball and socket about the bone axis `twist_axis`, the tilt plane's
    /// first direction `b` from `reference` (projected), the four swing
    /// limits `[+b, −b, +c, −c]` and the twist range.
    ///
    /// # Errors
    /// [`RigError::Parameter`] for a zero or non-finite axis, a swing limit
    /// outside `(0, π]`, or a twist range out of order or outside `[−π, π]`.
    pub fn new(
        twist_axis: Vec3,
        reference: Vec3,
        swing: [f32; 4],
        twist_min: f32,
        twist_max: f32,
    ) -> Result<Self, RigError> {
        let axis = unit_axis("ball-socket twist axis", twist_axis)?;
        if !reference.is_finite() {
            let d = [f64::from(reference.x), f64::from(reference.y), f64::from(reference.z)];
            return validate::vector("ball-socket reference", "finite", &d);
        }
        const NAMES: [&str; 4] = [
            "ball-socket swing +b",
            "ball-socket swing -b",
            "ball-socket swing +c",
            "ball-socket swing -c",
        ];
        for (k, &s) in swing.iter().enumerate() {
            if !(s.is_finite() && s > 0.0 && s <= PI) {
                return validate::scalar(NAMES[k], "in (0, π]", f64::from(s));
            }
        }
        let lo = angle_in("ball-socket twist min", twist_min, -PI, PI, "in [-π, π]")?;
        let hi = angle_in("ball-socket twist max", twist_max, lo, PI, "in [twist min, π]")?;
        let (b, c) = basis(axis, reference);
        Ok(Self { axis, b, c, swing, twist: (lo, hi) })
    }

    /// A symmetric cone of half-angle `swing` and a twist range.
    ///
    /// # Errors
    /// As [`BallSocket::new`].
    pub fn cone(
        twist_axis: Vec3,
        swing: f32,
        twist_min: f32,
        twist_max: f32,
    ) -> Result<Self, RigError> {
        Self::new(twist_axis, Vec3::X, [swing; 4], twist_min, twist_max)
    }

    /// The twist axis (the bone's direction in the joint's frame).
    #[must_use]
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The tilt plane's basis `(b, c)`.
    #[must_use]
    pub fn tilt_basis(&self) -> (Vec3, Vec3) {
        (self.b, self.c)
    }

    /// The swing limits `[+b, −b, +c, −c]`.
    #[must_use]
    pub fn swing_limits(&self) -> [f32; 4] {
        self.swing
    }

    /// The twist range.
    #[must_use]
    pub fn twist_range(&self) -> (f32, f32) {
        self.twist
    }

    /// `q` in the chart: the tilt vector `(τ·b, τ·c)` and the twist angle.
    #[must_use]
    pub fn chart(&self, q: Quat) -> ([f32; 2], f32) {
        let (swing, twist) = swing_twist(q, self.axis);
        let theta = twist_angle(twist, self.axis);
        // swing = rotation by φ about n ⊥ a; the bone tilts towards u = n × a.
        let s = if swing.w < 0.0 { -swing } else { swing };
        let v = Vec3::new(s.x, s.y, s.z);
        let sin_half = v.length();
        let tau = if sin_half < 1e-9 {
            Vec3::ZERO
        } else {
            let phi = 2.0 * sin_half.atan2(s.w);
            let n = v / sin_half;
            n.cross(self.axis) * phi
        };
        ([tau.dot(self.b), tau.dot(self.c)], theta)
    }

    /// The rotation of chart point `(tau, theta)`.
    #[must_use]
    pub fn from_chart(&self, tau: [f32; 2], theta: f32) -> Quat {
        let t = self.b * tau[0] + self.c * tau[1];
        let phi = t.length();
        let swing = if phi < 1e-12 {
            Quat::IDENTITY
        } else {
            let u = t / phi;
            Quat::from_axis_angle(self.axis.cross(u), phi)
        };
        swing * Quat::from_axis_angle(self.axis, theta)
    }

    /// The semi-axes of the ellipse quadrant holding `tau`.
    fn semi_axes(&self, tau: [f32; 2]) -> (f32, f32) {
        let a = if tau[0] >= 0.0 { self.swing[0] } else { self.swing[1] };
        let b = if tau[1] >= 0.0 { self.swing[2] } else { self.swing[3] };
        (a, b)
    }

    fn inside_cone(&self, tau: [f32; 2]) -> bool {
        let (a, b) = self.semi_axes(tau);
        (tau[0] / a).powi(2) + (tau[1] / b).powi(2) <= 1.0
    }

    /// Whether the chart point lies inside the limits (to `tolerance`).
    #[must_use]
    pub fn allows_chart(&self, tau: [f32; 2], theta: f32, tolerance: f32) -> bool {
        let (a, b) = self.semi_axes(tau);
        let e = (tau[0] / a).powi(2) + (tau[1] / b).powi(2);
        e <= 1.0 + tolerance
            && theta >= self.twist.0 - tolerance
            && theta <= self.twist.1 + tolerance
    }

    /// Whether `q` lies inside the limits (to `tolerance`).
    #[must_use]
    pub fn allows(&self, q: Quat, tolerance: f32) -> bool {
        let (tau, theta) = self.chart(q);
        self.allows_chart(tau, theta, tolerance)
    }

    /// The allowed rotation nearest to `q` in the swing–twist chart (see
    /// the module doc): the twist angle clamped to its range, the tilt
    /// vector moved to the nearest point of the elliptical cone (the
    /// nearest point on each quadrant's quarter ellipse, found by sampling
    /// and Newton refinement in `f64`, the nearest of the four).
    #[must_use]
    pub fn project(&self, q: Quat) -> Quat {
        let (tau, theta) = self.chart(q);
        let theta = clamp_angle(theta, self.twist.0, self.twist.1);
        let tau = if self.inside_cone(tau) { tau } else { self.nearest_on_cone(tau) };
        self.from_chart(tau, theta)
    }

    /// The nearest point of the cone's boundary to `p`.
    fn nearest_on_cone(&self, p: [f32; 2]) -> [f32; 2] {
        let p = [f64::from(p[0]), f64::from(p[1])];
        let mut best = (f64::INFINITY, [0.0f64; 2]);
        for (sx, sy, a, b) in [
            (1.0, 1.0, self.swing[0], self.swing[2]),
            (-1.0, 1.0, self.swing[1], self.swing[2]),
            (-1.0, -1.0, self.swing[1], self.swing[3]),
            (1.0, -1.0, self.swing[0], self.swing[3]),
        ] {
            let (a, b) = (f64::from(a) * sx, f64::from(b) * sy);
            let point = |t: f64| [a * t.cos(), b * t.sin()];
            let f = |t: f64| {
                let e = point(t);
                (e[0] - p[0]).powi(2) + (e[1] - p[1]).powi(2)
            };
            let n = 64;
            let h = std::f64::consts::FRAC_PI_2 / f64::from(n);
            let mut k_best = 0;
            for k in 1..=n {
                if f(f64::from(k) * h) < f(f64::from(k_best) * h) {
                    k_best = k;
                }
            }
            // Golden-section search in the bracket around the best sample.
            let (mut lo, mut hi) = (
                (f64::from(k_best) - 1.0).max(0.0) * h,
                (f64::from(k_best) + 1.0).min(f64::from(n)) * h,
            );
            let g = 0.618_033_988_749_894_9;
            for _ in 0..80 {
                let x1 = hi - g * (hi - lo);
                let x2 = lo + g * (hi - lo);
                if f(x1) <= f(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            let t = 0.5 * (lo + hi);
            let d = f(t);
            if d < best.0 {
                best = (d, point(t));
            }
        }
        [best.1[0] as f32, best.1[1] as f32]
    }
}

/// The limit of one joint, as the ragdoll and the IK solvers read it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum JointLimit {
    /// Any rotation.
    Free,
    /// No rotation away from the rest (a welded joint).
    Fixed,
    /// A hinge.
    Hinge(Hinge),
    /// A ball and socket.
    BallSocket(BallSocket),
}

impl JointLimit {
    /// The allowed rotation nearest to `q` (relative to the joint's rest
    /// rotation `rest`: the limit applies to `rest⁻¹ · q`).
    #[must_use]
    pub fn project(&self, rest: Quat, q: Quat) -> Quat {
        let local = rest.conjugate() * q;
        let allowed = match self {
            Self::Free => return q,
            Self::Fixed => Quat::IDENTITY,
            Self::Hinge(h) => h.project(local),
            Self::BallSocket(b) => b.project(local),
        };
        (rest * allowed).normalize()
    }
}

/// Twist bones: a twist about a bone's axis spread evenly over `n` bones
/// (Chapter 21: the forearm twists in two bones rather than in the elbow,
/// so the skin between elbow and wrist turns gradually).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwistChain {
    axis: Vec3,
    bones: usize,
}

impl TwistChain {
    /// A twist about `axis` spread over `bones` bones (at least 1, at most
    /// 64).
    ///
    /// # Errors
    /// [`RigError::Parameter`] for a bad axis or count.
    pub fn new(axis: Vec3, bones: usize) -> Result<Self, RigError> {
        let axis = unit_axis("twist chain axis", axis)?;
        if !(1..=64).contains(&bones) {
            return validate::count("twist chain bones", "in 1..=64", bones);
        }
        Ok(Self { axis, bones })
    }

    /// Split `q` (the rotation of the end bone relative to the chain's
    /// start, e.g. the hand relative to the upper arm's end) into the swing
    /// the end keeps and the twist each of the `n` bones takes: returns
    /// `(swing, per_bone)` with `swing · per_boneⁿ = q`.
    #[must_use]
    pub fn spread(&self, q: Quat) -> (Quat, Quat) {
        let (swing, twist) = swing_twist(q, self.axis);
        let angle = twist_angle(twist, self.axis);
        let per = Quat::from_axis_angle(self.axis, angle / self.bones as f32);
        (swing, per)
    }
}
