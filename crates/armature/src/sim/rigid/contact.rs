//! Limb shapes, the obstacles they hit, and the contact points between them.
//!
//! Chapter 21, "Modeling Techniques", builds a ragdoll from rods; to let it
//! fall onto a floor, down a flight of stairs or onto a scanned mesh, each
//! link carries a [`Collider`] — a [`Shape`] placed in the link's frame —
//! and [`collide`] turns one collider and one [`Obstacle`] into a few
//! [`ContactPoint`]s; [`collide_pair`] does the same for two links.
//!
//! ## Conventions
//!
//! * **Shapes** are given in the collider's own frame:
//!   [`Shape::Sphere`] is centred at the origin; [`Shape::Capsule`] is the
//!   set of points within `radius` of the segment from `−half_length·ŷ` to
//!   `+half_length·ŷ`; [`Shape::Cuboid`] is centred, with its edges along
//!   the axes; [`Shape::Lathe`] is a lathe's conservative [`FrustumStack`]
//!   whose lathe frame (axis, origin and reference directions, taken from
//!   the [`Lathe`](crate::surface::Lathe) it was built from) is read in
//!   coordinates of the collider's frame; [`Shape::Mesh`] is a mesh limb, whose triangles' corners
//!   ([`MeshBvh::corners`], `f32`, widened to `f64`) are in the collider's
//!   frame.
//! * A **collider** is placed in its link by [`Collider::frame`]; a link
//!   placed in the world by `link_frame` puts the shape at
//!   `link_frame ∘ collider.frame` (position `p_L + R_L·p_C`, rotation
//!   `R_L·R_C`).
//! * **Obstacles** are in world coordinates: [`Obstacle::Plane`] is the
//!   solid half-space `n·x ≤ offset`; [`Obstacle::Cuboid`] a solid box;
//!   [`Obstacle::Mesh`] a static two-sided triangle surface, whose contacts
//!   are reported on the side of the surface the shape's centre (its
//!   collider frame's origin) is on.
//! * A **contact point** ([`ContactPoint`]) gives the deepest point of the
//!   link's shape (world), the unit `normal` the link must move along to
//!   separate, and the penetration `depth`: `> 0` overlapping, in
//!   `(−margin, 0]` a near (speculative) contact, which is reported so that
//!   a solver can stop an approach before it overlaps.
//! * Each [`collide`] call appends at most [`MAX_CONTACTS`] points, each
//!   [`collide_pair`] call at most 2; no point carries a NaN, and inputs that
//!   are not finite (or a collider whose fields were set out of range
//!   without [`Collider::new`]) give no points. A margin that is negative
//!   or not finite counts as 0.
//!
//! ## The closed forms
//!
//! | shape ↓ obstacle → | plane | box | mesh |
//! |---|---|---|---|
//! | sphere | exact | exact (closest point on the box, or the face of least penetration inside) | deepest [`SphereContact`] of the BVH |
//! | capsule | exact, both segment ends (a lying capsule rests on two points) | the segment ends and the segment point of least signed distance to the box | spheres along the segment: the ends and the interior local maxima of depth |
//! | box | exact, the ≤ 4 deepest corners | corners inside (within margin of) the box, face of least penetration | corners, by closest point |
//! | lathe | the lowest point of each rim circle of the frusta | each rim's extreme points along the box's six face normals | rim points, by closest point |
//! | mesh | the deepest vertices | vertices inside the box | vertices, by closest point |
//!
//! The signed distance of a point to a box is convex, so its minimum along
//! a capsule's segment is found by golden-section search (Kiefer 1953); the
//! closest points of two segments follow Ericson, "Real-Time Collision
//! Detection" (2005), §5.1.9. Sample points against a mesh obstacle are
//! classified by a ray from the shape's centre to the point: a point the ray
//! reaches only through the surface has crossed it, and its depth is its
//! distance to the surface.
//!
//! ## Link against link
//!
//! [`collide_pair`] treats spheres and capsules exactly (a sphere is a
//! capsule of zero length; near-parallel segments give the two ends of
//! their overlap, so two lying limbs rest on each other stably). Other
//! shapes are replaced by a bounding capsule: a box by the capsule along
//! its longest axis with radius the length of the other two half extents,
//! a lathe by the capsule along its axis over its chords' axial range with
//! the largest chord radius, a mesh by the capsule along the longest axis of
//! its corners' bounding box through the box's centre, with radius the
//! largest distance of a corner from that axis. These enclose the shapes,
//! so contacts between them are conservative.

use crate::anim::ik::Frame;
use crate::collide::{PointQuery, Ray, RayCast, SphereContact};
use crate::error::SimError;
use crate::mesh::MeshBvh;
use crate::surface::FrustumStack;
use crate::validate;
use glam::{DQuat, DVec3, Vec3};
use std::sync::Arc;

/// The most contact points one [`collide`] call appends.
pub const MAX_CONTACTS: usize = 8;

/// The most corners of a box against a plane.
const MAX_BOX_PLANE: usize = 4;

/// The most steps [`Obstacle::stairs`] builds.
pub const MAX_STAIR_STEPS: usize = 4096;

/// How far a rotation's length may be from 1 for [`Collider::new`] and
/// [`Obstacle::cuboid`].
const UNIT_TOLERANCE: f64 = 1e-6;

/// Iterations of the golden-section search along a capsule's segment
/// (`0.618⁸⁰ ≈ 2·10⁻¹⁷` of the segment).
const GOLDEN_ITERATIONS: usize = 80;

/// How much deeper than its neighbours an interior sample of a capsule
/// against a mesh obstacle must be to count as a contact point of its own,
/// m (above the f32 rounding of the mesh queries).
pub const MESH_DEPTH_TOLERANCE: f64 = 1e-5;

/// The most sphere samples along a capsule against a mesh obstacle.
const MAX_CAPSULE_SAMPLES: usize = 9;

/// The shape of a link's collider, in the collider's own frame (see the
/// [module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A ball of `radius` about the origin.
    Sphere {
        /// Radius (> 0).
        radius: f64,
    },
    /// The points within `radius` of the segment `±half_length·ŷ`.
    Capsule {
        /// Radius (> 0).
        radius: f64,
        /// Half the length of the core segment (≥ 0; 0 is a sphere).
        half_length: f64,
    },
    /// A box centred at the origin with its edges along the axes.
    Cuboid {
        /// Half the edge lengths (each > 0).
        half_extents: DVec3,
    },
    /// A lathe's frustum stack, its axis and origin given in the collider's frame.
    Lathe(Arc<FrustumStack>),
    /// A mesh limb, its vertices in the collider's frame.
    Mesh(Arc<MeshBvh>),
}

/// A [`Shape`] placed in a link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Collider {
    /// The shape, in its own frame.
    pub shape: Shape,
    /// Where the shape's frame lies in the link's frame.
    pub frame: Frame,
}

/// A capsule `(centre, unit axis, half length, radius)` in some frame.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CapsuleProxy {
    center: DVec3,
    axis: DVec3,
    half_length: f64,
    radius: f64,
}

fn check_frame(frame: &Frame) -> Result<(), SimError> {
    validate::finite_vec("frame.position", frame.position)?;
    let q = frame.rotation;
    if !(q.is_finite() && (q.length() - 1.0).abs() <= UNIT_TOLERANCE) {
        return validate::vector("frame.rotation", "a finite unit quaternion", &q.to_array());
    }
    Ok(())
}

fn check_half_extents(half_extents: DVec3) -> Result<(), SimError> {
    if half_extents.is_finite() && half_extents.min_element() > 0.0 {
        Ok(())
    } else {
        validate::vector("half_extents", "positive and finite", &half_extents.to_array())
    }
}

impl Collider {
    /// A collider after checking its shape and frame.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming the value: `radius` not positive and
    /// finite, `half_length` negative or not finite, `half_extents` with a
    /// component not positive and finite, `frame.position` not finite,
    /// `frame.rotation` not a finite unit quaternion (within 10⁻⁶), a lathe
    /// stack without frusta (`frusta`), a mesh without non-degenerate
    /// triangles (`triangles`).
    pub fn new(shape: Shape, frame: Frame) -> Result<Self, SimError> {
        match &shape {
            Shape::Sphere { radius } => {
                validate::positive("radius", *radius)?;
            }
            Shape::Capsule { radius, half_length } => {
                validate::positive("radius", *radius)?;
                validate::non_negative("half_length", *half_length)?;
            }
            Shape::Cuboid { half_extents } => check_half_extents(*half_extents)?,
            Shape::Lathe(stack) => {
                if stack.is_empty() {
                    return validate::count("frusta", "at least 1", 0);
                }
            }
            Shape::Mesh(bvh) => {
                if bvh.triangle_count() == 0 {
                    return validate::count("triangles", "at least 1 non-degenerate", 0);
                }
            }
        }
        check_frame(&frame)?;
        Ok(Self { shape, frame })
    }

    /// The radius of a sphere about [`Collider::frame`]'s position that
    /// encloses the shape (for a broad phase): exact for every shape (for a
    /// lathe, of its frusta; for a mesh, of its corners).
    #[must_use]
    pub fn bounding_radius(&self) -> f64 {
        match &self.shape {
            Shape::Sphere { radius } => *radius,
            Shape::Capsule { radius, half_length } => radius + half_length,
            Shape::Cuboid { half_extents } => half_extents.length(),
            Shape::Lathe(stack) => {
                let s = LatheAxes::of(stack);
                let mut best = 0.0_f64;
                for (x, r) in rims(stack) {
                    // |C + r·u|² over unit u ⊥ A is largest at u along C⊥.
                    let c = s.frame.origin + s.frame.axis * x;
                    let perp = (c - s.frame.axis * c.dot(s.frame.axis)).length();
                    best = best.max((c.length_squared() + r * r + 2.0 * r * perp).sqrt());
                }
                best
            }
            Shape::Mesh(bvh) => {
                bvh.corners().iter().flatten().map(|v| v.as_dvec3().length()).fold(0.0, f64::max)
            }
        }
    }

    /// The shape's world frame for a link at `link_frame`.
    #[must_use]
    pub fn world_frame(&self, link_frame: &Frame) -> Frame {
        compose(link_frame, &self.frame)
    }

    /// A capsule enclosing the shape, in the collider's own frame (see the
    /// [module docs](self)); `None` for a shape with nothing to enclose.
    fn bounding_capsule(&self) -> Option<CapsuleProxy> {
        match &self.shape {
            Shape::Sphere { radius } => Some(CapsuleProxy {
                center: DVec3::ZERO,
                axis: DVec3::Y,
                half_length: 0.0,
                radius: *radius,
            }),
            Shape::Capsule { radius, half_length } => Some(CapsuleProxy {
                center: DVec3::ZERO,
                axis: DVec3::Y,
                half_length: *half_length,
                radius: *radius,
            }),
            Shape::Cuboid { half_extents: h } => {
                let (axis, long, a, b) = if h.x >= h.y && h.x >= h.z {
                    (DVec3::X, h.x, h.y, h.z)
                } else if h.y >= h.z {
                    (DVec3::Y, h.y, h.x, h.z)
                } else {
                    (DVec3::Z, h.z, h.x, h.y)
                };
                Some(CapsuleProxy {
                    center: DVec3::ZERO,
                    axis,
                    half_length: long,
                    radius: a.hypot(b),
                })
            }
            Shape::Lathe(stack) => {
                let s = LatheAxes::of(stack);
                let (mut lo, mut hi, mut r) = (f64::INFINITY, f64::NEG_INFINITY, 0.0_f64);
                for (x, rr) in rims(stack) {
                    lo = lo.min(x);
                    hi = hi.max(x);
                    r = r.max(rr);
                }
                (lo <= hi).then(|| CapsuleProxy {
                    center: s.frame.origin + s.frame.axis * (0.5 * (lo + hi)),
                    axis: s.frame.axis,
                    half_length: 0.5 * (hi - lo),
                    radius: r,
                })
            }
            Shape::Mesh(bvh) => {
                let mut lo = DVec3::INFINITY;
                let mut hi = DVec3::NEG_INFINITY;
                for v in bvh.corners().iter().flatten() {
                    lo = lo.min(v.as_dvec3());
                    hi = hi.max(v.as_dvec3());
                }
                if !(lo.is_finite() && hi.is_finite()) {
                    return None;
                }
                let size = hi - lo;
                let axis = if size.x >= size.y && size.x >= size.z {
                    DVec3::X
                } else if size.y >= size.z {
                    DVec3::Y
                } else {
                    DVec3::Z
                };
                let center = 0.5 * (lo + hi);
                let mut radius = 0.0_f64;
                for v in bvh.corners().iter().flatten() {
                    let d = v.as_dvec3() - center;
                    radius = radius.max((d - axis * d.dot(axis)).length());
                }
                Some(CapsuleProxy {
                    center,
                    axis,
                    half_length: 0.5 * size.dot(axis),
                    radius: radius.max(f64::MIN_POSITIVE),
                })
            }
        }
    }

    /// Whether the shape's numbers are usable (a collider built with literal
    /// syntax may hold anything).
    fn is_valid(&self) -> bool {
        let shape_ok = match &self.shape {
            Shape::Sphere { radius } => radius.is_finite() && *radius > 0.0,
            Shape::Capsule { radius, half_length } => {
                radius.is_finite()
                    && *radius > 0.0
                    && half_length.is_finite()
                    && *half_length >= 0.0
            }
            Shape::Cuboid { half_extents } => {
                half_extents.is_finite() && half_extents.min_element() > 0.0
            }
            Shape::Lathe(stack) => !stack.is_empty(),
            Shape::Mesh(bvh) => bvh.triangle_count() > 0,
        };
        shape_ok && frame_ok(&self.frame)
    }
}

fn frame_ok(f: &Frame) -> bool {
    f.position.is_finite() && f.rotation.is_finite() && f.rotation.length_squared() > 0.5
}

/// `a ∘ b`: the frame `b`, given in `a`, in `a`'s parent.
fn compose(a: &Frame, b: &Frame) -> Frame {
    Frame { position: a.position + a.rotation * b.position, rotation: a.rotation * b.rotation }
}

/// Something a link's collider can hit, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// The solid half-space `normal·x ≤ offset`.
    Plane {
        /// Outward unit normal.
        normal: DVec3,
        /// The plane's signed distance from the origin along `normal`.
        offset: f64,
    },
    /// A solid box.
    Cuboid {
        /// The box's centre and orientation.
        frame: Frame,
        /// Half the edge lengths along the frame's axes (each > 0).
        half_extents: DVec3,
    },
    /// A static two-sided triangle surface.
    Mesh(Arc<MeshBvh>),
}

impl Obstacle {
    /// The half-space `normal·x ≤ offset`; a normal of any non-zero length
    /// is normalised with the offset scaled to match (the same half-space).
    ///
    /// # Errors
    /// [`SimError::Parameter`]: `normal` zero or not finite, `offset` not finite.
    pub fn plane(normal: DVec3, offset: f64) -> Result<Self, SimError> {
        let n = validate::direction("normal", normal)?;
        let offset = validate::finite("offset", offset)?;
        let scaled = offset / normal.length();
        if !scaled.is_finite() {
            return validate::scalar("offset", "finite after normalising the normal", offset);
        }
        Ok(Self::Plane { normal: n, offset: scaled })
    }

    /// A solid box centred at `frame.position`, turned by `frame.rotation`.
    ///
    /// # Errors
    /// [`SimError::Parameter`]: `half_extents` with a component not positive
    /// and finite, `frame.position` not finite, `frame.rotation` not a finite
    /// unit quaternion (within 10⁻⁶).
    pub fn cuboid(frame: Frame, half_extents: DVec3) -> Result<Self, SimError> {
        check_half_extents(half_extents)?;
        check_frame(&frame)?;
        Ok(Self::Cuboid { frame, half_extents })
    }

    /// A flight of `steps` steps going down along the horizontal `direction`
    /// from `origin`, `+y` up: step `k` (0 the top) covers `k·run ..
    /// (k+1)·run` along `direction` from `origin` and `width` across it
    /// (centred on the line through `origin`), its top face at
    /// `origin.y − k·rise`. Each step is one box reaching down to
    /// `origin.y − steps·rise`, the floor level at the foot of the flight
    /// (where a [`Obstacle::Plane`] may continue it).
    ///
    /// # Errors
    /// [`SimError::Parameter`]: `origin` not finite; `direction` not finite,
    /// zero or not horizontal (a `y` component above 10⁻⁹ of its length; it
    /// is normalised); `steps` 0 or above [`MAX_STAIR_STEPS`]; `rise`, `run`
    /// or `width` not positive and finite.
    pub fn stairs(
        origin: DVec3,
        direction: DVec3,
        steps: usize,
        rise: f64,
        run: f64,
        width: f64,
    ) -> Result<Vec<Self>, SimError> {
        validate::finite_vec("origin", origin)?;
        let d = validate::direction("direction", direction)?;
        if d.y.abs() > 1e-9 {
            return validate::vector("direction", "horizontal (y = 0)", &direction.to_array());
        }
        let d = DVec3::new(d.x, 0.0, d.z).normalize();
        validate::count_in("steps", "between 1 and 4096", steps, 1..=MAX_STAIR_STEPS)?;
        validate::positive("rise", rise)?;
        validate::positive("run", run)?;
        validate::positive("width", width)?;
        // The rotation about +y taking +x to `d`.
        let rotation = DQuat::from_rotation_y((-d.z).atan2(d.x));
        #[allow(clippy::cast_precision_loss, reason = "steps ≤ 4096 is exact in f64")]
        let total = steps as f64 * rise;
        let floor = origin.y - total;
        let mut out = Vec::with_capacity(steps);
        for k in 0..steps {
            #[allow(clippy::cast_precision_loss, reason = "k < 4096 is exact in f64")]
            let kf = k as f64;
            let top = origin.y - kf * rise;
            let mut position = origin + d * ((kf + 0.5) * run);
            position.y = 0.5 * (top + floor);
            let half_extents = DVec3::new(0.5 * run, 0.5 * (top - floor), 0.5 * width);
            out.push(Self::cuboid(Frame { position, rotation }, half_extents)?);
        }
        Ok(out)
    }
}

/// One contact point of a link's shape (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// The link whose shape this point lies on.
    pub link: usize,
    /// The other link for a link-vs-link contact; `None` for an obstacle.
    pub other: Option<usize>,
    /// The deepest point of the link's shape, in world coordinates.
    pub point: DVec3,
    /// The unit direction the link must move to separate.
    pub normal: DVec3,
    /// Penetration: `> 0` overlapping, in `(−margin, 0]` a near contact.
    pub depth: f64,
}

/// A candidate contact: `(point, normal, depth)`.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    point: DVec3,
    normal: DVec3,
    depth: f64,
}

/// Keeps the `cap` deepest of `cands` with depth `> −margin`, distinct
/// points only, and appends them.
fn emit(
    link: usize,
    other: Option<usize>,
    mut cands: Vec<Candidate>,
    margin: f64,
    cap: usize,
    out: &mut Vec<ContactPoint>,
) {
    cands.retain(|c| {
        c.depth > -margin && c.depth.is_finite() && c.point.is_finite() && c.normal.is_finite()
    });
    cands.sort_by(|a, b| b.depth.total_cmp(&a.depth));
    let mut kept: Vec<Candidate> = Vec::with_capacity(cap.min(cands.len()));
    for c in cands {
        if kept.len() >= cap {
            break;
        }
        let scale = 1.0 + c.point.abs().max_element();
        if kept.iter().any(|k| (k.point - c.point).length() <= 1e-12 * scale) {
            continue;
        }
        kept.push(c);
    }
    out.extend(kept.into_iter().map(|c| ContactPoint {
        link,
        other,
        point: c.point,
        normal: c.normal,
        depth: c.depth,
    }));
}

/// The margin in force: negative or non-finite counts as 0.
fn clean_margin(margin: f64) -> f64 {
    if margin.is_finite() && margin > 0.0 {
        margin
    } else {
        0.0
    }
}

/// Appends the contact points of one collider, on a link placed at
/// `link_frame`, against one obstacle: at most [`MAX_CONTACTS`] points with
/// depth `> −margin` (see the [module docs](self) for each pair's closed form).
pub fn collide(
    link: usize,
    collider: &Collider,
    link_frame: &Frame,
    obstacle: &Obstacle,
    margin: f64,
    out: &mut Vec<ContactPoint>,
) {
    if !(collider.is_valid() && frame_ok(link_frame)) {
        return;
    }
    let margin = clean_margin(margin);
    let w = collider.world_frame(link_frame);
    let cands = match obstacle {
        Obstacle::Plane { normal, offset } => {
            if !(normal.is_finite() && offset.is_finite()) {
                return;
            }
            let Some(n) = normal.try_normalize() else { return };
            let d = offset / normal.length();
            vs_plane(&collider.shape, &w, n, d)
        }
        Obstacle::Cuboid { frame, half_extents } => {
            if !(frame_ok(frame) && half_extents.is_finite() && half_extents.min_element() > 0.0) {
                return;
            }
            let b = BoxObstacle { frame: *frame, h: *half_extents };
            vs_box(&collider.shape, &w, &b, margin)
        }
        Obstacle::Mesh(bvh) => {
            let r = collider.bounding_radius();
            vs_mesh(&collider.shape, &w, bvh, margin, r)
        }
    };
    let cap = match (&collider.shape, obstacle) {
        (Shape::Cuboid { .. }, Obstacle::Plane { .. }) => MAX_BOX_PLANE,
        _ => MAX_CONTACTS,
    };
    emit(link, None, cands, margin, cap, out);
}

/// The world segment ends of a sphere or capsule, and its radius.
fn segment_of(shape: &Shape, w: &Frame) -> Option<(DVec3, DVec3, f64)> {
    match shape {
        Shape::Sphere { radius } => Some((w.position, w.position, *radius)),
        Shape::Capsule { radius, half_length } => {
            let e = w.rotation * DVec3::new(0.0, *half_length, 0.0);
            Some((w.position - e, w.position + e, *radius))
        }
        _ => None,
    }
}

/// The axes of a lathe's frustum stack, in the collider's frame: the
/// lathe's own axis frame and sweep.
struct LatheAxes {
    frame: crate::surface::lathe::Frame,
    sweep: crate::surface::lathe::Sweep,
}

impl LatheAxes {
    fn of(stack: &FrustumStack) -> Self {
        let (frame, sweep) = stack.placement();
        Self { frame, sweep }
    }

    /// The points of the rim `(x, r)` (within the sweep) least along `f`
    /// (a direction in the collider's frame): one, or four spread over the
    /// sweep when `f` is along the axis (the whole rim is then extreme).
    fn extreme(&self, x: f64, r: f64, f: DVec3, pts: &mut Vec<DVec3>) {
        let (frame, sweep) = (&self.frame, &self.sweep);
        if r <= 0.0 {
            pts.push(frame.origin + frame.axis * x);
            return;
        }
        let (a, b) = (f.dot(frame.e1), f.dot(frame.e2));
        if a.hypot(b) <= 1e-12 * f.length() {
            let (t0, t1) = (sweep.start, sweep.end);
            let n = if sweep.full { 4 } else { 3 };
            for k in 0..n {
                #[allow(clippy::cast_precision_loss, reason = "k < 4")]
                let t = if sweep.full {
                    t0 + (t1 - t0) * (k as f64) / 4.0
                } else {
                    t0 + (t1 - t0) * (k as f64) / 2.0
                };
                pts.push(frame.point(x, r, t));
            }
            return;
        }
        let theta = (-b).atan2(-a);
        if sweep.contains(theta) {
            pts.push(frame.point(x, r, theta));
        } else {
            let p0 = frame.point(x, r, sweep.start);
            let p1 = frame.point(x, r, sweep.end);
            pts.push(if p0.dot(f) <= p1.dot(f) { p0 } else { p1 });
        }
    }
}

/// The distinct rim circles `(x, r)` of a stack's frusta, in profile order.
fn rims(stack: &FrustumStack) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = Vec::with_capacity(stack.len() + 1);
    for (p0, p1) in stack.chords() {
        for p in [p0, p1] {
            if v.last() != Some(&(p.x, p.y)) {
                v.push((p.x, p.y));
            }
        }
    }
    v
}

/// Sample points of a shape, in world coordinates: a sphere's centre, a
/// capsule's segment ends, a box's corners, a mesh's distinct corners, and
/// for a lathe each rim circle's points furthest along each of `dirs`
/// (world unit vectors pointing into what the shape may hit).
fn sample_points(shape: &Shape, w: &Frame, dirs: &[DVec3]) -> Vec<DVec3> {
    match shape {
        Shape::Sphere { .. } => vec![w.position],
        Shape::Capsule { .. } => {
            segment_of(shape, w).map(|(a, b, _)| vec![a, b]).unwrap_or_default()
        }
        Shape::Cuboid { half_extents: h } => (0..8)
            .map(|i| {
                let s = DVec3::new(
                    if i & 1 == 0 { -h.x } else { h.x },
                    if i & 2 == 0 { -h.y } else { h.y },
                    if i & 4 == 0 { -h.z } else { h.z },
                );
                w.point(s)
            })
            .collect(),
        Shape::Lathe(stack) => {
            let s = LatheAxes::of(stack);
            let inv = w.rotation.inverse();
            let mut local = Vec::new();
            for (x, r) in rims(stack) {
                for &d in dirs {
                    // Most along `d` is least along `−d`.
                    s.extreme(x, r, -(inv * d), &mut local);
                }
            }
            local.into_iter().map(|p| w.point(p)).collect()
        }
        Shape::Mesh(bvh) => {
            let mut v: Vec<[u32; 3]> = bvh
                .corners()
                .iter()
                .flatten()
                .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .collect();
            v.sort_unstable();
            v.dedup();
            v.into_iter()
                .map(|b| {
                    let p =
                        Vec3::new(f32::from_bits(b[0]), f32::from_bits(b[1]), f32::from_bits(b[2]));
                    w.point(p.as_dvec3())
                })
                .collect()
        }
    }
}

fn vs_plane(shape: &Shape, w: &Frame, n: DVec3, d: f64) -> Vec<Candidate> {
    if let Some((a, b, r)) = segment_of(shape, w) {
        let ends: &[DVec3] = if a == b { &[a] } else { &[a, b] };
        return ends
            .iter()
            .map(|&c| Candidate { point: c - n * r, normal: n, depth: r - (n.dot(c) - d) })
            .collect();
    }
    sample_points(shape, w, &[-n])
        .into_iter()
        .map(|p| Candidate { point: p, normal: n, depth: d - n.dot(p) })
        .collect()
}

/// A box obstacle.
struct BoxObstacle {
    frame: Frame,
    h: DVec3,
}

impl BoxObstacle {
    /// The signed distance of world point `p` (negative inside), the
    /// outward unit normal at the nearest boundary feature, and the nearest
    /// boundary point.
    fn signed(&self, p: DVec3) -> (f64, DVec3, DVec3) {
        let inv = self.frame.rotation.inverse();
        let l = inv * (p - self.frame.position);
        let h = self.h;
        let q = l.clamp(-h, h);
        let out = l - q;
        let dist = out.length();
        if dist > 0.0 {
            let n_local = out / dist;
            return (dist, (self.frame.rotation * n_local).normalize(), self.frame.point(q));
        }
        // Inside (or on the boundary): the face of least penetration.
        let gaps = h - l.abs();
        let i = if gaps.x <= gaps.y && gaps.x <= gaps.z {
            0
        } else if gaps.y <= gaps.z {
            1
        } else {
            2
        };
        let mut n_local = DVec3::ZERO;
        n_local[i] = if l[i] >= 0.0 { 1.0 } else { -1.0 };
        let mut face = l;
        face[i] = n_local[i] * h[i];
        (-gaps[i], (self.frame.rotation * n_local).normalize(), self.frame.point(face))
    }

    /// The outward face normals, world.
    fn face_normals(&self) -> [DVec3; 6] {
        let r = self.frame.rotation;
        let (x, y, z) = (r * DVec3::X, r * DVec3::Y, r * DVec3::Z);
        [x, -x, y, -y, z, -z]
    }
}

/// A sphere of radius `r` about `c` against a box.
fn sphere_box(c: DVec3, r: f64, b: &BoxObstacle) -> Candidate {
    let (s, n, _) = b.signed(c);
    Candidate { point: c - n * r, normal: n, depth: r - s }
}

/// The parameter `t ∈ [0, 1]` minimising the convex `f(a + t·(b − a))`.
fn golden_min(f: impl Fn(f64) -> f64) -> f64 {
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..GOLDEN_ITERATIONS {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    0.5 * (lo + hi)
}

fn vs_box(shape: &Shape, w: &Frame, b: &BoxObstacle, margin: f64) -> Vec<Candidate> {
    if let Some((a, e, r)) = segment_of(shape, w) {
        let mut v = vec![sphere_box(a, r, b)];
        if a != e {
            v.push(sphere_box(e, r, b));
            let t = golden_min(|t| b.signed(a + (e - a) * t).0);
            let mid = sphere_box(a + (e - a) * t, r, b);
            let ends = v[0].depth.max(v[1].depth);
            let tol = 1e-12 * (1.0 + (e - a).length() + r);
            if mid.depth > ends + tol {
                v.push(mid);
            }
        }
        return v;
    }
    // The shape's points most along each inward face normal.
    let inward: Vec<DVec3> = b.face_normals().iter().map(|n| -*n).collect();
    sample_points(shape, w, &inward)
        .into_iter()
        .filter_map(|p| {
            let (s, n, _) = b.signed(p);
            (s < margin).then_some(Candidate { point: p, normal: n, depth: -s })
        })
        .collect()
}

/// A world point against a thin mesh surface, on the side of `center`:
/// `None` beyond `bound` of the surface.
fn point_mesh(p: DVec3, center: DVec3, bvh: &MeshBvh, bound: f64) -> Option<Candidate> {
    #[allow(clippy::cast_possible_truncation, reason = "the mesh queries are f32")]
    let contact = bvh.sphere_contact(p.as_vec3(), bound as f32)?;
    let q = contact.point.as_dvec3();
    let dist = (p - q).length();
    let dir = p - center;
    let crossed = dir.length() > 0.0
        && RayCast::cast_ray(bvh, Ray::new(center.as_vec3(), dir.as_vec3()), 1.0).is_some();
    if crossed {
        // Past the surface: push back towards the centre's side.
        let n = if dist > 0.0 { (q - p) / dist } else { -contact.normal.as_dvec3() };
        Some(Candidate { point: p, normal: n, depth: dist })
    } else {
        Some(Candidate { point: p, normal: contact.normal.as_dvec3(), depth: -dist })
    }
}

fn vs_mesh(shape: &Shape, w: &Frame, bvh: &MeshBvh, margin: f64, bound_r: f64) -> Vec<Candidate> {
    if let Some((a, e, r)) = segment_of(shape, w) {
        let len = (e - a).length();
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a small positive count, clamped"
        )]
        let n = if len > 0.0 {
            ((len / r).ceil() as usize + 1).clamp(2, MAX_CAPSULE_SAMPLES)
        } else {
            1
        };
        let query = r + margin;
        let samples: Vec<Option<Candidate>> = (0..n)
            .map(|k| {
                #[allow(clippy::cast_precision_loss, reason = "k, n ≤ 9")]
                let t = if n == 1 { 0.0 } else { k as f64 / (n - 1) as f64 };
                let c = a + (e - a) * t;
                #[allow(clippy::cast_possible_truncation, reason = "the mesh queries are f32")]
                let hit = bvh.sphere_contact(c.as_vec3(), query as f32)?;
                let normal = hit.normal.as_dvec3().normalize_or(DVec3::Y);
                let depth = r - (c - hit.point.as_dvec3()).length();
                Some(Candidate { point: c - normal * r, normal, depth })
            })
            .collect();
        let depth = |k: usize| samples[k].map_or(f64::NEG_INFINITY, |c| c.depth);
        let mut v = Vec::new();
        for k in 0..n {
            let Some(c) = samples[k] else { continue };
            let end = k == 0 || k + 1 == n;
            // An interior sample counts only where it is deeper than both
            // neighbours by more than the f32 mesh queries' rounding: on a
            // flat stretch the ends carry the contact.
            if end
                || (c.depth > depth(k - 1) + MESH_DEPTH_TOLERANCE
                    && c.depth > depth(k + 1) + MESH_DEPTH_TOLERANCE)
            {
                v.push(c);
            }
        }
        return v;
    }
    // Other shapes: their sample points, on the side of the shape's centre.
    let center = w.position;
    let bound = 2.0 * bound_r + margin;
    let towards = bvh
        .closest_point(center.as_vec3())
        .map(|c| c.point.as_dvec3() - center)
        .and_then(DVec3::try_normalize)
        .unwrap_or(-DVec3::Y);
    sample_points(shape, w, &[towards])
        .into_iter()
        .filter_map(|p| point_mesh(p, center, bvh, bound))
        .collect()
}

/// The closest points `(s, t)` of the segments `p1 + s·(q1 − p1)` and
/// `p2 + t·(q2 − p2)`, `s, t ∈ [0, 1]` (Ericson 2005, §5.1.9).
fn closest_segments(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> (f64, f64) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let tiny = 1e-30;
    if a <= tiny && e <= tiny {
        return (0.0, 0.0);
    }
    if a <= tiny {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(r);
    if e <= tiny {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-12 * a * e { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// A unit vector perpendicular to `d` (any, when `d` is zero).
fn any_perpendicular(d: DVec3) -> DVec3 {
    d.try_normalize().map_or(DVec3::Y, |v| v.any_orthonormal_vector())
}

/// Appends the contact points of link `a`'s collider against link `b`'s:
/// at most 2 points on `a`'s shape, `other = Some(b)`, the normal the
/// direction `a` must move to separate from `b`. Spheres and capsules are
/// exact; other shapes are replaced by a bounding capsule (see the
/// [module docs](self)).
#[allow(clippy::too_many_arguments, reason = "two links, each an index, a collider and a frame")]
pub fn collide_pair(
    a: usize,
    collider_a: &Collider,
    frame_a: &Frame,
    b: usize,
    collider_b: &Collider,
    frame_b: &Frame,
    margin: f64,
    out: &mut Vec<ContactPoint>,
) {
    if !(collider_a.is_valid() && collider_b.is_valid() && frame_ok(frame_a) && frame_ok(frame_b)) {
        return;
    }
    let margin = clean_margin(margin);
    let (Some(ca), Some(cb)) = (collider_a.bounding_capsule(), collider_b.bounding_capsule())
    else {
        return;
    };
    let seg = |c: &CapsuleProxy, w: &Frame| {
        let center = w.point(c.center);
        let e = w.rotation * (c.axis * c.half_length);
        (center - e, center + e)
    };
    let wa = collider_a.world_frame(frame_a);
    let wb = collider_b.world_frame(frame_b);
    let (p1, q1) = seg(&ca, &wa);
    let (p2, q2) = seg(&cb, &wb);
    let (ra, rb) = (ca.radius, cb.radius);
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    // The separating direction when the cores meet: across `a`'s segment,
    // away from `b`'s centre where that is defined.
    let fallback = || {
        let away = wa.position - wb.position;
        let across = away - d1 * (away.dot(d1) / d1.length_squared().max(f64::MIN_POSITIVE));
        across
            .try_normalize()
            .or_else(|| d1.cross(d2).try_normalize())
            .unwrap_or_else(|| any_perpendicular(d1))
    };
    let point = |pa: DVec3, pb: DVec3| {
        let delta = pa - pb;
        let dist = delta.length();
        let n =
            if dist > 1e-14 * (1.0 + pa.abs().max_element()) { delta / dist } else { fallback() };
        Candidate { point: pa - n * ra, normal: n, depth: ra + rb - dist }
    };
    let mut cands = Vec::with_capacity(2);
    let (la, lb) = (d1.length(), d2.length());
    let parallel = la > 0.0 && lb > 0.0 && d1.cross(d2).length() <= 1e-9 * la * lb;
    if parallel {
        // The overlap of the two segments' projections on `a`'s axis.
        let u = d1 / la;
        let (s0, s1) = {
            let x0 = (p2 - p1).dot(u);
            let x1 = (q2 - p1).dot(u);
            (x0.min(x1).max(0.0), x0.max(x1).min(la))
        };
        if s1 - s0 > 1e-9 * la {
            for s in [s0, s1] {
                let pa = p1 + u * s;
                let (_, t) = closest_segments(pa, pa, p2, q2);
                cands.push(point(pa, p2 + d2 * t));
            }
        }
    }
    if cands.is_empty() {
        let (s, t) = closest_segments(p1, q1, p2, q2);
        cands.push(point(p1 + d1 * s, p2 + d2 * t));
    }
    emit(a, Some(b), cands, margin, 2, out);
}

#[cfg(test)]
#[path = "contact_tests.rs"]
mod tests;
