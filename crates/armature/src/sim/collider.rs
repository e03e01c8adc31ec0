//! What particles collide with: planes, spheres, capsules, a lathe's
//! frustum stack and any triangle mesh through [`MeshBvh`], each placed by a
//! rigid [`RigidTransform`] that may move from one substep to the next.
//!
//! ## The contact model
//!
//! A particle is a sphere of radius `thickness` (the solver's collision
//! margin). The solver calls [`Collider::resolve`] once per substep per
//! particle, after projecting its constraints, with the position `start`
//! the particle had at the beginning of the substep (outside the collider,
//! at least `thickness` from it) and its predicted position `x`. The
//! collider finds the first contact of the motion `start → x` and moves `x`
//! onto the contact plane `n·(x − q) = 0`, `q` the point at `thickness` from
//! the surface where the motion first came that close — the position-level
//! contact constraint of Müller et al. 2007 "Position Based Dynamics"
//! (collision constraints) and of Macklin et al. 2014 "Unified Particle
//! Physics for Real-Time Applications" §6. Because the motion is swept (a ray against the shape
//! inflated by `thickness`, or a ray against the surface for meshes), a
//! particle that would pass through a thin shape within one substep is
//! stopped on the side it came from: a particle at 50 m/s meets a 1 cm plate
//! in substeps of 1/600 s (8 cm per substep) and stays on the near side.
//!
//! For the convex solids (plane, sphere, capsule) the contact plane is a
//! supporting plane of the inflated shape, so the answer is always at least
//! `thickness` from it; moving straight in, it is exactly at `thickness`.
//! Meshes and frustum stacks are resolved iteratively (at most
//! [`SURFACE_ITERATIONS`] rounds of "undo a crossing, then push out of the
//! deepest sphere contact"); if that does not settle, the particle stays at
//! `start`, which is known to be valid, so it never tunnels. Meshes need a
//! positive thickness: at 0 a particle is left on the surface itself, and
//! the next substep's sweep starts there.
//!
//! ## Friction
//!
//! Coulomb friction on the displacement relative to the collider (Macklin et
//! al. 2014 §6.1): with `d` the penetration the contact removed and `Δx⊥`
//! the tangential part of the substep's displacement (in the collider's
//! frame, so a moving collider carries what sticks to it), the particle
//! sticks (`Δx⊥` is removed) when `|Δx⊥| ≤ μ·d`, and otherwise `Δx⊥` is
//! shortened by `μ·d`. One coefficient `μ` serves as static and kinetic.
//!
//! ## Moving colliders
//!
//! A collider holds two poses: [`Collider::transform`] (where it is at the
//! end of the substep) and [`Collider::previous_transform`] (at its start).
//! [`Collider::resolve`] reads `start` in the previous pose's frame and `x`
//! in the current one, so the collider's motion during the substep is part
//! of the relative motion that is swept and rubbed. [`Collider::set_transform`]
//! moves the current pose to the previous one and takes the new pose: call
//! it once per substep, with poses interpolated across the frame
//! ([`RigidTransform::lerp`]); a collider that has stopped needs one more
//! call with its last pose so that both poses agree again.
//!
//! ```
//! use armature::sim::collider::Collider;
//! use glam::Vec3;
//! let floor = Collider::plane(Vec3::ZERO, Vec3::Y)?.with_friction(0.5)?;
//! // A particle falling through the floor in one substep lands on it, a
//! // thickness above; friction removes μ·d of its sideways step.
//! let mut x = Vec3::new(0.1, -0.05, 0.0);
//! let n = floor.resolve(Vec3::new(0.0, 0.02, 0.0), &mut x, 0.01).unwrap();
//! assert_eq!(n, Vec3::Y);
//! assert!((x.y - 0.01).abs() < 1e-6);
//! assert!((x.x - (0.1 - 0.5 * 0.06)).abs() < 1e-6);
//! # Ok::<(), armature::ParameterError>(())
//! ```

use crate::collide::{PointQuery, Ray, RayCast, SphereContact};
use crate::error::ParameterError;
use crate::mesh::{Aabb, MeshBvh};
use crate::surface::FrustumStack;
use crate::validate;
use glam::{DVec3, Quat, Vec3, Vec4};
use std::sync::Arc;

#[cfg(test)]
mod tests;

/// The most rounds of "undo a crossing, push out of the nearest triangle"
/// a mesh or frustum-stack contact takes before it gives up and leaves the
/// particle at its start.
pub const SURFACE_ITERATIONS: usize = 8;

/// A push smaller than this fraction of the thickness ends the rounds of a
/// mesh or frustum-stack contact.
const SETTLED: f32 = 1e-4;

/// A rigid placement: rotate about the origin, then translate
/// (`p ↦ rotation·p + translation`). Both parts are validated: the rotation
/// is a unit quaternion, the translation finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidTransform {
    rotation: Quat,
    translation: Vec3,
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl RigidTransform {
    /// No rotation, no translation.
    pub const IDENTITY: Self = Self { rotation: Quat::IDENTITY, translation: Vec3::ZERO };

    /// The placement rotating by `rotation` (normalised here) and then
    /// translating by `translation`.
    ///
    /// # Errors
    /// [`ParameterError::Vector`] naming `rotation` for a zero or non-finite
    /// quaternion, or `translation` for a non-finite translation.
    pub fn new(rotation: Quat, translation: Vec3) -> Result<Self, ParameterError> {
        let q = Vec4::from(rotation);
        let Some(unit) = q.try_normalize().filter(|_| q.is_finite()) else {
            return validate::vector(
                "rotation",
                "a finite, non-zero quaternion",
                &q.as_dvec4().to_array(),
            );
        };
        check_point("translation", translation)?;
        Ok(Self { rotation: Quat::from_vec4(unit), translation })
    }

    /// A pure translation.
    ///
    /// # Errors
    /// [`ParameterError::Vector`] naming `translation` when it is not finite.
    pub fn from_translation(translation: Vec3) -> Result<Self, ParameterError> {
        Self::new(Quat::IDENTITY, translation)
    }

    /// The unit rotation.
    #[must_use]
    pub fn rotation(&self) -> Quat {
        self.rotation
    }

    /// The translation.
    #[must_use]
    pub fn translation(&self) -> Vec3 {
        self.translation
    }

    /// `rotation·p + translation`: a collider-space point in the world.
    #[must_use]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// The inverse: a world point in collider space.
    #[must_use]
    pub fn inverse_transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation.conjugate() * (p - self.translation)
    }

    /// `rotation·v`: a collider-space direction in the world.
    #[must_use]
    pub fn transform_vector(&self, v: Vec3) -> Vec3 {
        self.rotation * v
    }

    /// The placement a fraction `s` of the way from `self` to `other`
    /// (translation linear, rotation along the shorter arc); `s` is clamped
    /// to `[0, 1]`, NaN reads as 0. For the poses of the substeps of a frame.
    #[must_use]
    pub fn lerp(&self, other: &Self, s: f32) -> Self {
        let s = if s > 0.0 { s.min(1.0) } else { 0.0 };
        let rotation = self.rotation.slerp(other.rotation, s).normalize();
        let rotation = if rotation.is_finite() { rotation } else { self.rotation };
        Self { rotation, translation: self.translation.lerp(other.translation, s) }
    }
}

/// What a particle collides with, in collider space (placed in the world by
/// the [`Collider`]'s transform).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum Shape {
    /// A half-space: the solid is below the plane (the `−normal` side).
    Plane {
        /// A point of the plane.
        point: Vec3,
        /// The unit normal, pointing out of the solid.
        normal: Vec3,
    },
    /// A solid ball.
    Sphere {
        /// Its centre.
        center: Vec3,
        /// Its radius (`≥ 0`).
        radius: f32,
    },
    /// A solid capsule: the points within `radius` of the segment `a → b`.
    Capsule {
        /// One end of the core segment.
        a: Vec3,
        /// The other end.
        b: Vec3,
        /// Its radius (`≥ 0`).
        radius: f32,
    },
    /// A lathe's collision proxy: a solid when
    /// [`FrustumStack::is_closed`], else a two-sided thin surface.
    Lathe(Arc<FrustumStack>),
    /// Any triangle mesh, as a two-sided thin surface.
    Mesh(Arc<MeshBvh>),
}

/// A shape with friction and a rigid, possibly moving, placement; see the
/// [module docs](self).
#[derive(Debug, Clone)]
pub struct Collider {
    shape: Shape,
    friction: f32,
    transform: RigidTransform,
    previous: RigidTransform,
    /// Collider-space box of a mesh or lathe for the broad phase.
    bounds: Option<Aabb>,
}

fn check_point(name: &'static str, p: Vec3) -> Result<Vec3, ParameterError> {
    if p.is_finite() {
        Ok(p)
    } else {
        validate::vector(name, "finite", &p.as_dvec3().to_array())
    }
}

fn check_radius(radius: f32) -> Result<f32, ParameterError> {
    validate::non_negative("radius", f64::from(radius))?;
    Ok(radius)
}

impl Collider {
    fn from_shape(shape: Shape, bounds: Option<Aabb>) -> Self {
        Self {
            shape,
            friction: 0.0,
            transform: RigidTransform::IDENTITY,
            previous: RigidTransform::IDENTITY,
            bounds,
        }
    }

    /// The half-space below the plane through `point` with `normal`
    /// (normalised here), frictionless, unmoved.
    ///
    /// # Errors
    /// [`ParameterError::Vector`] naming `point` (not finite) or `normal`
    /// (zero or not finite).
    pub fn plane(point: Vec3, normal: Vec3) -> Result<Self, ParameterError> {
        check_point("point", point)?;
        let normal = validate::direction("normal", normal.as_dvec3())?.as_vec3();
        Ok(Self::from_shape(Shape::Plane { point, normal }, None))
    }

    /// The ball of `radius` about `center`.
    ///
    /// # Errors
    /// [`ParameterError::Vector`] naming `center`, [`ParameterError::Scalar`]
    /// naming `radius` (negative or not finite).
    pub fn sphere(center: Vec3, radius: f32) -> Result<Self, ParameterError> {
        check_point("center", center)?;
        let radius = check_radius(radius)?;
        Ok(Self::from_shape(Shape::Sphere { center, radius }, None))
    }

    /// The capsule of `radius` around the segment `a → b` (`a = b` is a ball).
    ///
    /// # Errors
    /// [`ParameterError::Vector`] naming `a` or `b`,
    /// [`ParameterError::Scalar`] naming `radius` (negative or not finite).
    pub fn capsule(a: Vec3, b: Vec3, radius: f32) -> Result<Self, ParameterError> {
        check_point("a", a)?;
        check_point("b", b)?;
        let radius = check_radius(radius)?;
        Ok(Self::from_shape(Shape::Capsule { a, b, radius }, None))
    }

    /// A lathe's frustum stack (validated when it was built).
    #[must_use]
    pub fn lathe(stack: Arc<FrustumStack>) -> Self {
        let bounds = lathe_bounds(&stack);
        Self::from_shape(Shape::Lathe(stack), bounds)
    }

    /// A triangle mesh through its hierarchy (validated when it was built).
    #[must_use]
    pub fn mesh(bvh: Arc<MeshBvh>) -> Self {
        // No triangles: a box that nothing overlaps.
        let bounds = bvh.bounds().unwrap_or(Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY });
        Self::from_shape(Shape::Mesh(bvh), Some(bounds))
    }

    /// The same collider with Coulomb friction coefficient `mu`.
    ///
    /// # Errors
    /// [`ParameterError::Scalar`] naming `friction` (negative or not finite).
    pub fn with_friction(mut self, mu: f32) -> Result<Self, ParameterError> {
        validate::non_negative("friction", f64::from(mu))?;
        self.friction = mu;
        Ok(self)
    }

    /// The same collider placed by `transform`, at rest (both poses equal).
    #[must_use]
    pub fn with_transform(mut self, transform: RigidTransform) -> Self {
        self.transform = transform;
        self.previous = transform;
        self
    }

    /// Move the collider: the current pose becomes the previous one and
    /// `transform` the current one (call once per substep; see the
    /// [module docs](self#moving-colliders)).
    pub fn set_transform(&mut self, transform: RigidTransform) {
        self.previous = self.transform;
        self.transform = transform;
    }

    /// The shape, in collider space.
    #[must_use]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The Coulomb friction coefficient μ (`≥ 0`).
    #[must_use]
    pub fn friction(&self) -> f32 {
        self.friction
    }

    /// The pose at the end of the substep.
    #[must_use]
    pub fn transform(&self) -> RigidTransform {
        self.transform
    }

    /// The pose at the start of the substep.
    #[must_use]
    pub fn previous_transform(&self) -> RigidTransform {
        self.previous
    }

    /// Signed distance from `p` (world space, current pose) to the surface:
    /// negative inside the solid for planes, spheres, capsules and closed
    /// frustum stacks; unsigned for open frustum stacks. For a mesh the
    /// distance to the nearest triangle, signed by the winding of the
    /// triangle a ray from `p` to that point hits (negative behind its
    /// counter-clockwise side): inside a closed, outward-wound mesh it is
    /// negative, but where the nearest point is an edge or corner whose
    /// triangles meet at more than 90° the sign may be either. `+∞` for a
    /// mesh without triangles, NaN for a non-finite `p`.
    #[must_use]
    pub fn signed_distance(&self, p: Vec3) -> f32 {
        if !p.is_finite() {
            return f32::NAN;
        }
        let p = self.transform.inverse_transform_point(p);
        match &self.shape {
            Shape::Plane { .. } | Shape::Sphere { .. } | Shape::Capsule { .. } => {
                convex_sdf(&self.shape, p).0
            }
            Shape::Lathe(stack) => {
                let q = p.as_dvec3();
                let d = stack.distance(q) as f32;
                if stack.is_closed() && stack.contains(q) {
                    -d
                } else {
                    d
                }
            }
            Shape::Mesh(bvh) => mesh_signed_distance(bvh, p),
        }
    }

    /// Resolve one particle for one substep: it moved from `start` to `*x`
    /// (world space). Afterwards `*x` is at least `thickness` from the
    /// surface on the side `start` was on (for the convex solids: outside),
    /// with the motion swept so that it cannot tunnel, and with Coulomb
    /// friction on the tangential displacement relative to the collider
    /// (see the [module docs](self)). Returns the unit contact normal
    /// (world space, pointing to the particle's side) when the collider
    /// acted, `None` when it left `*x` alone.
    ///
    /// A negative or non-finite `thickness` reads as 0. A non-finite
    /// `start` or `*x` is left alone (`None`); for finite input the answer
    /// is finite (if the arithmetic overflows, the particle stays at `start`).
    pub fn resolve(&self, start: Vec3, x: &mut Vec3, thickness: f32) -> Option<Vec3> {
        if !(start.is_finite() && x.is_finite()) {
            return None;
        }
        let h = if thickness.is_finite() && thickness > 0.0 { thickness } else { 0.0 };
        let s = self.previous.inverse_transform_point(start);
        let p = self.transform.inverse_transform_point(*x);
        if let Some(b) = &self.bounds {
            let (lo, hi) = (s.min(p) - Vec3::splat(h), s.max(p) + Vec3::splat(h));
            if lo.cmpgt(b.max).any() || hi.cmplt(b.min).any() {
                return None;
            }
        }
        let (local, n) = match &self.shape {
            Shape::Plane { .. } | Shape::Sphere { .. } | Shape::Capsule { .. } => {
                let (n, d) = convex_contact(&self.shape, s, p, h)?;
                let on_plane = p + n * d;
                (friction(on_plane, s, n, d, self.friction), n)
            }
            Shape::Lathe(stack) => {
                let inside = stack.is_closed() && stack.contains(s.as_dvec3());
                surface_contact(&**stack, (!inside).then_some(s), p, h, self.friction)?
            }
            Shape::Mesh(bvh) => surface_contact(&**bvh, Some(s), p, h, self.friction)?,
        };
        let world = self.transform.transform_point(local);
        let n = self.transform.transform_vector(n);
        *x = if world.is_finite() { world } else { start };
        Some(if n.is_finite() { n } else { Vec3::Y })
    }
}

/// Resolve every particle against every collider, in order: particle `i`
/// moved from `start[i]` to `x[i]`; pinned particles (`inv_mass[i]` zero,
/// negative or NaN) are skipped. Returns the number of contacts (a particle
/// touching two colliders counts twice). The slices are read up to the
/// shortest of the three.
pub fn resolve_all(
    colliders: &[Collider],
    start: &[Vec3],
    x: &mut [Vec3],
    inv_mass: &[f32],
    thickness: f32,
) -> usize {
    let mut contacts = 0;
    for ((s, xi), &w) in start.iter().zip(x.iter_mut()).zip(inv_mass) {
        if !(w > 0.0) {
            continue;
        }
        for c in colliders {
            if c.resolve(*s, xi, thickness).is_some() {
                contacts += 1;
            }
        }
    }
    contacts
}

/// Coulomb friction on the contact plane: `x` is the projected position,
/// `s` the start, `n` the normal, `d` the penetration removed.
fn friction(x: Vec3, s: Vec3, n: Vec3, d: f32, mu: f32) -> Vec3 {
    let limit = mu * d;
    if !(limit > 0.0) {
        return x;
    }
    let step = x - s;
    let tangential = step - n * n.dot(step);
    let len = tangential.length();
    if len <= limit {
        x - tangential
    } else {
        x - tangential * (limit / len)
    }
}

/// Signed distance and outward unit gradient of a plane, sphere or capsule
/// at `p` (collider space). Where the gradient is undefined (a sphere's
/// centre, a capsule's core) it is `+y`.
fn convex_sdf(shape: &Shape, p: Vec3) -> (f32, Vec3) {
    let radial = |v: Vec3, r: f32| {
        let l = v.length();
        (l - r, v.try_normalize().unwrap_or(Vec3::Y))
    };
    match *shape {
        Shape::Plane { point, normal } => (normal.dot(p - point), normal),
        Shape::Sphere { center, radius } => radial(p - center, radius),
        Shape::Capsule { a, b, radius } => radial(p - closest_on_segment(a, b, p), radius),
        Shape::Lathe(_) | Shape::Mesh(_) => (f32::INFINITY, Vec3::Y),
    }
}

/// The point of the segment `a → b` nearest `p`.
fn closest_on_segment(a: Vec3, b: Vec3, p: Vec3) -> Vec3 {
    let e = b - a;
    let l2 = e.length_squared();
    let t = if l2 > 0.0 { ((p - a).dot(e) / l2).clamp(0.0, 1.0) } else { 0.0 };
    a + e * t
}

/// The contact of the motion `s → p` with a convex solid inflated by `h`:
/// the unit normal and the penetration `d` of `p` behind the contact plane
/// (`p + d·n` lies on it), or `None` when the motion stays clear.
fn convex_contact(shape: &Shape, s: Vec3, p: Vec3, h: f32) -> Option<(Vec3, f32)> {
    let (phi_s, n_s) = convex_sdf(shape, s);
    let (n, q) = if let Shape::Plane { normal, .. } = *shape {
        // Every contact plane of a half-space is the inflated plane itself.
        (normal, s + normal * (h - phi_s))
    } else if phi_s >= h {
        // Outside the inflated solid: the first entry of the segment.
        let e = p - s;
        let t = match *shape {
            Shape::Sphere { center, radius } => enter_sphere(s, e, center, radius + h),
            Shape::Capsule { a, b, radius } => {
                let r = radius + h;
                [enter_sphere(s, e, a, r), enter_sphere(s, e, b, r), enter_cylinder(s, e, a, b, r)]
                    .into_iter()
                    .flatten()
                    .reduce(f32::min)
            }
            _ => None,
        }?;
        let q = s + e * t;
        (convex_sdf(shape, q).1, q)
    } else {
        // Starting within the thickness (rounding, a resting contact, or the
        // collider moved into the particle): the plane through the inflated
        // surface's point nearest `s`, on `s`'s side.
        (n_s, s + n_s * (h - phi_s))
    };
    let d = n.dot(q - p);
    (d > 0.0 && d.is_finite()).then_some((n, d))
}

/// The smallest `t ∈ [0, 1]` where `o + t·e` enters the ball `(c, r)`
/// from outside, if any.
fn enter_sphere(o: Vec3, e: Vec3, c: Vec3, r: f32) -> Option<f32> {
    let w = o - c;
    let a = e.length_squared();
    let b = w.dot(e);
    let cc = w.length_squared() - r * r;
    if !(a > 0.0) || b >= 0.0 || cc < 0.0 {
        return None;
    }
    let disc = b * b - a * cc;
    if !(disc >= 0.0) {
        return None;
    }
    // The smaller root, in the form without cancellation.
    let t = cc / (disc.sqrt() - b);
    (t <= 1.0).then_some(t)
}

/// The smallest `t ∈ [0, 1]` where `o + t·e` enters the lateral surface of
/// the cylinder of radius `r` about `a → b`, between its ends, from outside.
fn enter_cylinder(o: Vec3, e: Vec3, a: Vec3, b: Vec3, r: f32) -> Option<f32> {
    let u = b - a;
    let l2 = u.length_squared();
    if !(l2 > 0.0) {
        return None;
    }
    let w = o - a;
    let wp = w - u * (w.dot(u) / l2);
    let ep = e - u * (e.dot(u) / l2);
    let qa = ep.length_squared();
    let qb = wp.dot(ep);
    let qc = wp.length_squared() - r * r;
    if !(qa > 0.0) || qb >= 0.0 || qc < 0.0 {
        return None;
    }
    let disc = qb * qb - qa * qc;
    if !(disc >= 0.0) {
        return None;
    }
    let t = qc / (disc.sqrt() - qb);
    let y = (w + e * t).dot(u) / l2;
    (t <= 1.0 && (0.0..=1.0).contains(&y)).then_some(t)
}

/// One round-based resolution against a mesh or frustum stack: undo the
/// first crossing of `origin → x` (moving `x` to `h` in front of the hit,
/// on the origin's side), else push `x` out of the deepest contact of the
/// sphere `(x, h)`; until neither acts. Returns the position, the first
/// contact normal, and whether it settled within [`SURFACE_ITERATIONS`].
fn settle<Q: RayCast + SphereContact + ?Sized>(
    q: &Q,
    origin: Option<Vec3>,
    mut x: Vec3,
    h: f32,
) -> (Vec3, Option<Vec3>, bool) {
    let mut normal = None;
    for _ in 0..SURFACE_ITERATIONS {
        if let Some(o) = origin {
            let e = x - o;
            if let Some(hit) = q.cast_ray(Ray::new(o, e), 1.0) {
                // `hit.normal` faces the origin.
                let d = hit.normal.dot(hit.point - x) + h;
                x += hit.normal * d.max(0.0);
                normal.get_or_insert(hit.normal);
                continue;
            }
        }
        if !(h > 0.0) {
            return (x, normal, true);
        }
        match q.sphere_contact(x, h) {
            Some(c) => {
                x += c.normal * c.depth;
                normal.get_or_insert(c.normal);
                if c.depth <= h * SETTLED {
                    return (x, normal, true);
                }
            }
            None => return (x, normal, true),
        }
    }
    (x, normal, false)
}

/// The contact of the motion `s → p` with a mesh or frustum stack (see
/// [`settle`]), with friction; `origin` is `s`, or `None` when `s` is
/// inside a solid stack (nothing to sweep from: push out). Answers the
/// position and the first contact normal.
fn surface_contact<Q: RayCast + SphereContact + ?Sized>(
    q: &Q,
    origin: Option<Vec3>,
    p: Vec3,
    h: f32,
    mu: f32,
) -> Option<(Vec3, Vec3)> {
    let (x, n, settled) = settle(q, origin, p, h);
    let n = n?;
    let fallback = origin.unwrap_or(p);
    let x = if settled { x } else { fallback };
    let d = n.dot(x - p);
    let s = origin.unwrap_or(p);
    let rubbed = friction(x, s, n, d, mu);
    if rubbed == x {
        return Some((x, n));
    }
    // Friction moved it along the contact plane; on a curved surface that
    // may touch again, so settle once more (keeping the frictionless answer
    // if that fails).
    let (y, _, ok) = settle(q, origin, rubbed, h);
    Some((if ok { y } else { x }, n))
}

/// The distance to the nearest triangle, signed by the winding of the
/// triangle a ray towards it hits (see [`Collider::signed_distance`]).
fn mesh_signed_distance(bvh: &MeshBvh, p: Vec3) -> f32 {
    let Some(c) = bvh.closest_point(p) else {
        return f32::INFINITY;
    };
    if c.distance == 0.0 {
        return 0.0;
    }
    match bvh.cast_ray(Ray::new(p, c.point - p), 1.0 + 1e-3) {
        Some(hit) if !hit.front_face => -c.distance,
        _ => c.distance,
    }
}

/// A box around a frustum stack: every point of it lies in the cylinder
/// `x ∈ [x_min, x_max]`, `ρ ≤ r_max` of its frame, whose diameter is
/// `√(Δx² + 4·r_max²)`, so the ball of that radius about any of its points
/// (the one nearest the origin) holds it.
fn lathe_bounds(stack: &FrustumStack) -> Option<Aabb> {
    let (mut x0, mut x1, mut r) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (a, b) in stack.chords() {
        x0 = x0.min(a.x).min(b.x);
        x1 = x1.max(a.x).max(b.x);
        r = r.max(a.y.abs()).max(b.y.abs());
    }
    let c = PointQuery::<DVec3>::closest_point(stack, DVec3::ZERO)?.point;
    let reach = ((x1 - x0).powi(2) + 4.0 * r * r).sqrt() * (1.0 + 1e-6) + 1e-6 * c.length();
    let (min, max) = ((c - reach).as_vec3(), (c + reach).as_vec3());
    (min.is_finite() && max.is_finite()).then_some(Aabb { min, max })
}
