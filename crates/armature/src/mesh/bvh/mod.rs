//! Mesh collision: a bounding volume hierarchy over a [`Mesh`]'s triangles,
//! with the closest ray hit, the closest point, and sphere contacts.
//!
//! The queries are exact per triangle (polygon by polygon): the hierarchy
//! only prunes, so every answer is the one a loop over all triangles would
//! give with the same arithmetic (the tests check this against brute force).
//!
//! ## The hierarchy
//!
//! [`MeshBvh::new`] first builds a binary tree top-down with the surface
//! area heuristic over 16 centroid bins per axis, all three axes binned in
//! one pass (Wald 2007, "On fast construction of SAH-based bounding volume
//! hierarchies"), stopping where a leaf is no more expensive than the best
//! split (at most 8 triangles, at most 60 levels). A leaf is costed by the
//! four-triangle groups its SIMD tests take (counts rounded up to multiples
//! of four, as Embree's builders do), so leaves fill their groups: costed
//! per triangle they held two or three, and about 40 % of the lanes of each
//! test were idle. Each node is partitioned in place once, from both ends,
//! and that pass also gathers both children's boxes and centroid boxes, so
//! no node rescans its triangles for bounds.
//! With the `rayon` feature, the two halves of a node over 8192 triangles or
//! more are built on two threads, the right one into its own array that is
//! then appended after the left one: the nodes come out in the same
//! depth-first order, so the tree is the same whatever the thread count.
//!
//! [`MeshBvh::with_build`] with [`BvhBuild::Morton`] builds the binary tree
//! as a linear BVH instead, several times faster and with somewhat slower
//! queries: each triangle's centroid gets a 63-bit Morton code (21 bits
//! per axis over the centroid box), an LSD radix sort orders them (8 bits a
//! pass, skipping the digits all codes share; ties keep the mesh's order),
//! and each node splits its range where the highest bit in which its first
//! and last codes differ changes, found by binary search (Lauterbach et
//! al. 2009, "Fast BVH construction on GPUs"; Karras 2012, "Maximizing
//! parallelism in the construction of BVHs, octrees and k-d trees"), in
//! the middle where all its codes are equal, down to leaves of at most 4
//! triangles; the boxes are gathered on the way back up. Large nodes build
//! their halves on two threads, spliced as in the SAH build.
//!
//! The binary tree is then collapsed into a 4-wide one (Wald, Benthin and
//! Boulos 2008, "Getting rid of packets: efficient SIMD single-ray traversal
//! using multi-branching BVHs"): a 4-wide node takes a binary node's two
//! children and replaces the inner child of largest surface area by its
//! own two until it has four. Each 4-wide node keeps its children's boxes
//! lane by lane (128 bytes, one [`wide::f32x4`] per bound and axis), so a
//! query tests all four children at once: the ray slab (with each axis's
//! near and far bound picked once per ray by the direction's sign), the
//! point–box distance, the sphere–box overlap. The ray and closest-point
//! queries visit the children nearest first and skip any whose entry
//! parameter or distance is already beyond the best answer. The nodes are
//! stored depth-first, and the triangles' corners are copied into leaf
//! order, so a query walks memory that is mostly contiguous. The
//! closest-point and sphere queries test a leaf's triangles four at a
//! time: the corners are gathered lane by lane into [`wide::f32x4`]s and
//! the nearest point of each is found by computing every Voronoi region's
//! answer and selecting the first that holds, with the operations of the
//! scalar test in the same order, so the points, weights and distances are
//! bit for bit those of a loop over the triangles. Node boxes are
//! padded by a relative `2⁻²⁰` so that rays lying exactly in a box face,
//! and rounding in the box tests, never lose a hit.
//!
//! ## Why our own and not parry3d
//!
//! parry3d's `TriMesh` answers the same queries; `armature-bench`'s
//! `collide` area times both on the same tessellated sphere and torus of
//! about 100 000 triangles and a sphere of 10⁶, and ours is 2.3–2.7×
//! faster per ray, 2.2–2.6× per closest point, 2.3–2.5× per
//! sphere-contacts query, 40–170× for the deepest contact, and builds
//! 1.3–1.9× as fast with the SAH and 2.8–3.3× as fast with
//! [`BvhBuild::Morton`] (1.9–3.3× on 10⁶ triangles; a build is mostly
//! allocation and page faults and moves with the machine's state; the
//! measured medians of several runs on a 2-core machine:
//! `crates/armature-bench/README.md`).
//!
//! Beyond speed: parry's ray cast missed a true first hit (confirmed by an
//! `f64` reference) on 1 of 100 000 torus rays in a larger run, it gives no
//! barycentrics, and it would bring nalgebra, simba and a second glam into
//! the library. So the library has its own hierarchy, and parry3d is a
//! dependency of the bench crate only.
//!
//! ## Conventions
//!
//! * Everything is `f32`, like [`Mesh`].
//! * The mesh is a two-sided surface: rays hit triangles from either side,
//!   and a sphere touches a triangle from either side. Nothing here decides
//!   whether a point is inside a closed mesh.
//! * Answers use the one vocabulary of [`crate::collide`] ([`RayCast`],
//!   [`PointQuery`], [`SphereContact`]; [`Ray`], [`RayHit`], [`Contact`],
//!   [`ClosestPoint`]); their [`Feature::Triangle`] `index` indexes
//!   [`MeshBvh::triangles`], which is
//!   [`Mesh::triangles`] of the mesh the hierarchy was built from (so it
//!   works for any topology); `barycentric` weights its three corners in
//!   that order, `point = w.x·a + w.y·b + w.z·c`, so vertex attributes can be
//!   interpolated with it.
//! * Triangles of zero area (collinear or coincident corners) are skipped by
//!   every query; their indices are never answered.
//! * The `f32` arithmetic is meant for meshes whose edges are between about
//!   10⁻⁸ and 10⁸ units long (the closest-point test multiplies four
//!   lengths); far outside that, products underflow or overflow.
//! * Ties are broken towards the lower triangle index, so answers do not
//!   depend on the shape of the tree.
//! * Ray–triangle tests are Möller–Trumbore with inclusive edges: a ray
//!   through an edge or corner hits, but, as in any floating-point
//!   non-watertight test, a ray through a shared edge can in rare rounding
//!   cases slip between the two triangles.

use super::{face_normal, Aabb, Mesh, Topology, RESTART};
use crate::collide::{
    ClosestPoint, Contact, Feature, PointQuery, Ray, RayCast, RayHit, SphereContact,
};
use crate::error::MeshError;
use glam::{Vec3, Vec3A};
use wide::f32x4;

/// One flattened node: a leaf when `count > 0` (triangles
/// `index .. index + count` in leaf order), else an inner node whose left
/// child is the next node and whose right child is `index`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    min: Vec3,
    index: u32,
    max: Vec3,
    count: u32,
}

/// A bounding volume hierarchy over the triangles of a [`Mesh`], for ray,
/// closest-point and sphere queries. See the [module docs](self) for the
/// conventions.
///
/// ```
/// use armature::collide::{PointQuery, Ray, RayCast, SphereContact};
/// use armature::mesh::{tessellate, Mesh, MeshBvh, TessellationOptions};
/// use glam::{DVec3, Vec3};
///
/// let sphere = armature::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0)?;
/// let mut mesh = Mesh::new();
/// tessellate(&sphere, &TessellationOptions::uniform(64, 32), &mut mesh)?;
/// let bvh = MeshBvh::new(&mesh)?;
///
/// // A ray from outside along -x hits the sphere near x = 1, facing +x.
/// let hit = bvh.cast_ray(Ray::new(Vec3::new(5.0, 0.01, 0.02), -Vec3::X), f32::INFINITY).unwrap();
/// assert!((hit.point.x - 1.0).abs() < 2e-3 && hit.front_face);
/// assert!(hit.normal.x > 0.99);
///
/// // The nearest point to a point outside, and a sphere pressing into it.
/// let near = bvh.closest_point(Vec3::new(0.0, 0.0, 3.0)).unwrap();
/// assert!((near.distance - 2.0).abs() < 1e-3);
/// let contacts = bvh.sphere_contacts(Vec3::new(1.2, 0.0, 0.0), 0.3);
/// assert!(!contacts.is_empty());
/// let deepest = bvh.sphere_contact(Vec3::new(1.2, 0.0, 0.0), 0.3).unwrap();
/// assert!((deepest.depth - 0.1).abs() < 2e-3 && deepest.normal.x > 0.99);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MeshBvh {
    /// The 4-wide tree, root first.
    nodes: Vec<Wide>,
    /// The root's padded box.
    bounds: Option<Aabb>,
    /// Corners of the non-degenerate triangles, in leaf order.
    corners: Vec<[Vec3; 3]>,
    /// For each entry of `corners`, its index into `triangles`.
    ids: Vec<u32>,
    /// The mesh's triangles, as [`Mesh::triangles`] decodes them.
    triangles: Vec<[u32; 3]>,
}

/// How [`MeshBvh::with_build`] builds the binary tree that is then
/// collapsed into the 4-wide one (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BvhBuild {
    /// Top-down binned surface area heuristic ([`MeshBvh::new`]): the
    /// faster queries.
    #[default]
    Sah,
    /// Morton codes of the triangle centroids, radix-sorted and split at
    /// their highest differing bit (a linear BVH): several times faster to
    /// build, for meshes that are rebuilt often, at some cost per query.
    Morton,
}

/// Bins per axis of the SAH sweep.
const BINS: usize = 16;
/// The most triangles in a leaf unless no split separates them.
const MAX_LEAF: usize = 8;
/// The deepest level of the binary tree (and so of the 4-wide one).
const MAX_DEPTH: usize = 60;
/// Relative padding of node boxes.
const PAD: f32 = 1.0 / (1u32 << 20) as f32;
/// Relative slack of the pruning tests (ray parameters, squared
/// distances), so that rounding in a box test never prunes a triangle that
/// the exact per-triangle test would accept or tie with.
const SLACK: f32 = 1.0 + 1e-5;

impl MeshBvh {
    /// Build the hierarchy over `mesh`'s triangles (any topology; only
    /// positions and indices are read).
    ///
    /// # Errors
    /// [`MeshError::NotFinite`] for a NaN or infinite position,
    /// [`MeshError::IndexCount`] for a triangle list whose length is not a
    /// multiple of three, [`MeshError::IndexOutOfRange`] for an index past
    /// the positions (strips and fans may use [`RESTART`]),
    /// [`MeshError::IndexOverflow`] for more than `u32::MAX / 2` triangles
    /// (the node and triangle indices are 32-bit).
    pub fn new(mesh: &Mesh) -> Result<Self, MeshError> {
        Self::with_build(mesh, BvhBuild::Sah)
    }

    /// [`MeshBvh::new`] with a choice of how the binary tree is built
    /// ([`BvhBuild`]); the queries, their answers and the 4-wide layout are
    /// the same for both, only the tree's shape (and so the query speed)
    /// differs.
    ///
    /// # Errors
    /// As [`MeshBvh::new`].
    pub fn with_build(mesh: &Mesh, build: BvhBuild) -> Result<Self, MeshError> {
        check(mesh)?;
        let triangles = mesh.triangles();
        // At most 2n − 1 nodes over n triangles: every index below fits u32.
        if triangles.len() > MAX_TRIANGLES {
            return Err(MeshError::IndexOverflow {
                what: "triangles",
                count: triangles.len() as u64,
            });
        }
        let p = &mesh.positions;
        let mut items = Vec::with_capacity(triangles.len());
        for (i, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(|k| p[k as usize]);
            // Degenerate: `face_normal` is zero exactly when this skips.
            if (b - a).cross(c - a).try_normalize().is_none() {
                continue;
            }
            let min = Vec3A::from(a.min(b).min(c));
            let max = Vec3A::from(a.max(b).max(c));
            items.push(Item { min, max, triangle: index(i) });
        }
        let mut nodes = Vec::with_capacity(items.len() / 2 + 1);
        if !items.is_empty() {
            let bounds = Bounds::of(&items);
            match build {
                BvhBuild::Sah => {
                    sah(&mut nodes, &mut items, 0, 0, &bounds, &mut Vec::new());
                }
                BvhBuild::Morton => {
                    let codes;
                    (items, codes) = morton_order(&items, &bounds);
                    morton(&mut nodes, &items, &codes, 0, 0);
                }
            }
        }
        let bounds = nodes.first().map(|n: &Node| Aabb { min: n.min, max: n.max });
        let nodes = widen(&nodes);
        let ids: Vec<u32> = items.iter().map(|it| it.triangle).collect();
        let corners = ids.iter().map(|&t| triangles[t as usize].map(|k| p[k as usize])).collect();
        Ok(Self { nodes, bounds, corners, ids, triangles })
    }

    /// The mesh's triangles as [`Mesh::triangles`] decoded them; every
    /// [`Feature::Triangle`]'s `index` in an answer indexes this.
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The corners of the non-degenerate triangles, three per triangle, in
    /// the hierarchy's leaf order (a vertex shared by several triangles
    /// appears once per triangle): the mesh's vertices as the queries see
    /// them, for sampling a mesh as a shape.
    #[must_use]
    pub fn corners(&self) -> &[[Vec3; 3]] {
        &self.corners
    }

    /// Number of triangles in the hierarchy (the non-degenerate ones).
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.corners.len()
    }

    /// Number of 4-wide nodes (`0` for a mesh without non-degenerate
    /// triangles).
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The box around the non-degenerate triangles (padded slightly, as
    /// the nodes are), or `None` when there are none.
    #[must_use]
    pub fn bounds(&self) -> Option<Aabb> {
        self.bounds
    }

    /// The groups `(first, n)` of at most four triangles that the leaf
    /// `(child, count)` is tested in.
    #[inline(always)]
    fn groups(child: u32, count: u32) -> impl Iterator<Item = (usize, usize)> {
        let end = (child + count) as usize;
        (child as usize..end).step_by(4).map(move |first| (first, (end - first).min(4)))
    }

    /// The nearest points `q` of the group `(first, n)` to `ps`, their
    /// barycentrics `w` and squared distances.
    #[inline(always)]
    fn closest_in(
        &self,
        ps: &[f32x4; 3],
        (first, n): (usize, usize),
    ) -> ([f32x4; 3], [f32x4; 3], f32x4) {
        let (q, w) = closest_on_triangles(ps, &self.gather(first, n));
        let d = [ps[0] - q[0], ps[1] - q[1], ps[2] - q[2]];
        (q, w, d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    }

    /// The corners of the `n` (1 to 4) triangles from `first` in leaf
    /// order, lane by lane (`[corner][axis]`); lanes past `n` repeat the
    /// last triangle.
    #[inline(always)]
    fn gather(&self, first: usize, n: usize) -> [[f32x4; 3]; 3] {
        // Each triangle's nine coordinates as two four-wide loads and one
        // scalar, transposed into lanes: fewer instructions than assembling
        // the lanes on the stack one coordinate at a time and reloading them
        // (which measured no slower, the stalls hidden behind the tests).
        let t = |l: usize| &self.corners[first + l.min(n - 1)];
        let (t0, t1, t2, t3) = (t(0), t(1), t(2), t(3));
        let lo = |[a, b, _]: &[Vec3; 3]| f32x4::new([a.x, a.y, a.z, b.x]);
        let hi = |[_, b, c]: &[Vec3; 3]| f32x4::new([b.y, b.z, c.x, c.y]);
        let [ax, ay, az, bx] = f32x4::transpose([lo(t0), lo(t1), lo(t2), lo(t3)]);
        let [by, bz, cx, cy] = f32x4::transpose([hi(t0), hi(t1), hi(t2), hi(t3)]);
        let cz = f32x4::new([t0[2].z, t1[2].z, t2[2].z, t3[2].z]);
        [[ax, ay, az], [bx, by, bz], [cx, cy, cz]]
    }

    fn ray_hit(&self, slot: usize, origin: Vec3, dir: Vec3, t: f32, u: f32, v: f32) -> RayHit {
        let n = face_normal(self.corners[slot]);
        let front_face = n.dot(dir) < 0.0;
        RayHit {
            t,
            point: origin + dir * t,
            normal: if front_face { n } else { -n },
            front_face,
            feature: Feature::Triangle {
                index: self.ids[slot] as usize,
                barycentric: Vec3::new(1.0 - u - v, u, v),
            },
        }
    }

    /// The nearest triangle point with squared distance `≤ bound`:
    /// `(slot, point, barycentric, squared distance)`.
    fn nearest(&self, p: Vec3, bound: f32) -> Option<(usize, Vec3, Vec3, f32)> {
        if self.nodes.is_empty() {
            return None;
        }
        let ps = [f32x4::splat(p.x), f32x4::splat(p.y), f32x4::splat(p.z)];
        let mut best: Option<(usize, Vec3, Vec3, f32)> = None;
        let mut best_d2 = bound;
        let mut best_id = u32::MAX;
        let mut stack: [Entry; WIDE_STACK] = [(0, 0, 0.0); WIDE_STACK];
        let mut sp = 0usize;
        let (mut child, mut count) = (0u32, 0u32);
        loop {
            if count > 0 {
                for (first, n) in Self::groups(child, count) {
                    let (q, w, d2) = self.closest_in(&ps, (first, n));
                    let mut mask = d2.simd_le(f32x4::splat(best_d2)).to_bitmask() & ((1 << n) - 1);
                    if mask != 0 {
                        let (q, w, d2) = (lanes(q), lanes(w), d2.to_array());
                        while mask != 0 {
                            let l = mask.trailing_zeros() as usize;
                            mask &= mask - 1;
                            let (slot, d2) = (first + l, d2[l]);
                            let id = self.ids[slot];
                            if d2 < best_d2 || (d2 == best_d2 && id < best_id) {
                                best = Some((slot, q[l], w[l], d2));
                                best_d2 = d2;
                                best_id = id;
                            }
                        }
                    }
                }
            } else {
                let w = &self.nodes[child as usize];
                let (d2, used) = w.d2(&ps);
                let mask = (d2.simd_le(f32x4::splat(best_d2 * SLACK)) & used).to_bitmask();
                if mask != 0 {
                    (child, count) = push_sorted(w, mask, d2.to_array(), &mut stack, &mut sp);
                    continue;
                }
            }
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                let (c, n, d) = stack[sp];
                if d <= best_d2 * SLACK {
                    (child, count) = (c, n);
                    break;
                }
            }
        }
    }

    /// Every triangle that the sphere `(center, radius)` overlaps (whose
    /// nearest point is closer than `radius` to `center`), with its
    /// penetration depth. Empty for non-finite input or a negative radius.
    ///
    /// The contacts come in the order the hierarchy is walked, which is the
    /// same for the same mesh and query but not sorted (sorting hundreds of
    /// contacts costs a third of the query; sort by [`Feature::triangle`] if needed).
    ///
    /// ```
    /// # use armature::mesh::{Mesh, MeshBvh};
    /// # use glam::Vec3;
    /// let quad = Mesh {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
    ///     indices: vec![0, 1, 2, 0, 2, 3],
    ///     ..Mesh::default()
    /// };
    /// let bvh = MeshBvh::new(&quad)?;
    /// let c = bvh.sphere_contacts(Vec3::new(0.75, 0.25, 0.5), 0.75);
    /// assert_eq!(c.len(), 2);
    /// let first = c.iter().find(|k| k.feature.triangle() == Some(0)).unwrap();
    /// assert_eq!((first.depth, first.normal), (0.25, Vec3::Z));
    /// let second = c.iter().find(|k| k.feature.triangle() == Some(1)).unwrap();
    /// assert!(second.depth < first.depth);
    /// # Ok::<(), armature::MeshError>(())
    /// ```
    #[must_use]
    pub fn sphere_contacts(&self, center: Vec3, radius: f32) -> Vec<Contact> {
        let mut out = Vec::new();
        self.sphere_contacts_into(center, radius, &mut out);
        out
    }

    /// [`MeshBvh::sphere_contacts`] into a reused buffer: `out` holds the
    /// contacts and nothing else, and keeps its allocation from call to
    /// call (its slots are overwritten in place).
    pub fn sphere_contacts_into(&self, center: Vec3, radius: f32, out: &mut Vec<Contact>) {
        if !(center.is_finite() && radius.is_finite() && radius >= 0.0) || self.nodes.is_empty() {
            out.clear();
            return;
        }
        // The contacts overwrite `out`'s slots in order, every field of
        // each (a reused buffer's contacts of an earlier call are neither
        // read nor kept), and `out` is cut to the `k` written. Where it has
        // no slot left, template contacts are appended first.
        let mut k = 0;
        // A slightly generous bound for the boxes; the exact test is per triangle.
        let bound = f32x4::splat(radius * radius * SLACK);
        let r4 = f32x4::splat(radius);
        let ps = [f32x4::splat(center.x), f32x4::splat(center.y), f32x4::splat(center.z)];
        let mut stack: [Entry; WIDE_STACK] = [(0, 0, 0.0); WIDE_STACK];
        let mut sp = 0usize;
        let (mut child, mut count) = (0u32, 0u32);
        loop {
            if count > 0 {
                for (first, n) in Self::groups(child, count) {
                    let (q, w, d2) = self.closest_in(&ps, (first, n));
                    let dist = d2.sqrt();
                    let mut mask = dist.simd_lt(r4).to_bitmask() & ((1 << n) - 1);
                    if mask != 0 {
                        let (normal, unit) = unit_normals(&ps, &q, dist);
                        let (normal, unit) = (lanes(normal), unit.to_bitmask());
                        let (q, w, dist) = (lanes(q), lanes(w), dist.to_array());
                        // Slots filled in place field by field. Pushing
                        // whole `Contact`s built the `Feature` enum in a
                        // temporary and copied it with wider loads that
                        // stalled on its narrower stores (store
                        // forwarding); so did copying in templates for
                        // every group (a fifth of the query).
                        while out.len() < k + 4 {
                            out.push(*std::hint::black_box(&TEMPLATE));
                        }
                        while mask != 0 {
                            let l = mask.trailing_zeros() as usize;
                            mask &= mask - 1;
                            let slot = first + l;
                            if unit & (1 << l) != 0 {
                                let c = &mut out[k];
                                c.point = q[l];
                                c.normal = normal[l];
                                c.depth = radius - dist[l];
                                let index = self.ids[slot] as usize;
                                if let Feature::Triangle { index: i, barycentric } = &mut c.feature
                                {
                                    (*i, *barycentric) = (index, w[l]);
                                } else {
                                    c.feature = Feature::Triangle { index, barycentric: w[l] };
                                }
                            } else {
                                out[k] = self.contact(slot, center, radius, (q[l], w[l]), dist[l]);
                            }
                            k += 1;
                        }
                    }
                }
            } else {
                let w = &self.nodes[child as usize];
                let (d2, used) = w.d2(&ps);
                let mut mask = (d2.simd_le(bound) & used).to_bitmask();
                if mask != 0 {
                    // Visit the lowest lane now, push the others.
                    let first = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    while mask != 0 {
                        let k = 31 - mask.leading_zeros() as usize;
                        let (c, n) = w.lane(k);
                        stack[sp] = (c, n, 0.0);
                        sp += 1;
                        mask &= !(1 << k);
                    }
                    (child, count) = w.lane(first);
                    continue;
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            (child, count, _) = stack[sp];
        }
        out.truncate(k);
    }

    /// The contact of the triangle in `slot` whose nearest point `q` is at
    /// `dist` from the sphere's `center` (the operations that
    /// [`unit_normals`] does four lanes at a time, and the face normal where
    /// the direction to the centre has no length).
    fn contact(
        &self,
        slot: usize,
        center: Vec3,
        radius: f32,
        (q, barycentric): (Vec3, Vec3),
        dist: f32,
    ) -> Contact {
        let normal = if dist > 0.0 { (center - q) / dist } else { face_normal(self.corners[slot]) };
        // `(center - q) / dist` can miss unit length by an ulp; renormalise
        // only when it is usable.
        let normal = normal.try_normalize().unwrap_or_else(|| face_normal(self.corners[slot]));
        Contact {
            point: q,
            normal,
            depth: radius - dist,
            feature: Feature::Triangle { index: self.ids[slot] as usize, barycentric },
        }
    }
}

impl RayCast for MeshBvh {
    /// The first hit of the ray `origin + t·dir`, `0 ≤ t ≤ max_t`, with the
    /// mesh (either side of any triangle). `t` is in units of `dir`, which
    /// need not be normalised.
    ///
    /// `None` for a miss, and for a zero-length or non-finite `dir`, a
    /// non-finite `origin`, or a negative or NaN `max_t` (never NaN fields).
    /// A ray lying in a triangle's plane does not hit that triangle.
    ///
    /// ```
    /// # use armature::collide::{Ray, RayCast};
    /// # use armature::mesh::{Mesh, MeshBvh};
    /// # use glam::Vec3;
    /// let quad = Mesh {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
    ///     indices: vec![0, 1, 2, 0, 2, 3],
    ///     ..Mesh::default()
    /// };
    /// let bvh = MeshBvh::new(&quad)?;
    /// let hit = bvh.cast_ray(Ray::new(Vec3::new(0.25, 0.5, -2.0), Vec3::Z), 10.0).unwrap();
    /// assert_eq!((hit.t, hit.feature.triangle()), (2.0, Some(1)));
    /// assert_eq!(hit.normal, -Vec3::Z); // faces the ray, which came from below
    /// assert!(!hit.front_face);
    /// assert_eq!(hit.feature.barycentric(), Some(Vec3::new(0.5, 0.25, 0.25)));
    /// assert!(bvh.cast_ray(Ray::new(Vec3::ZERO, Vec3::ZERO), 10.0).is_none());
    /// # Ok::<(), armature::MeshError>(())
    /// ```
    fn cast_ray(&self, ray: Ray, max_t: f32) -> Option<RayHit> {
        let Ray { origin, dir } = ray;
        if !(origin.is_finite() && dir.is_finite() && max_t >= 0.0)
            || dir == Vec3::ZERO
            || self.nodes.is_empty()
        {
            return None;
        }
        let inv = dir.recip();
        let neg = inv.cmplt(Vec3::ZERO);
        let side = |axis: usize, far: bool| axis + if neg.test(axis) != far { 3 } else { 0 };
        let r = WideRay {
            o: [f32x4::splat(origin.x), f32x4::splat(origin.y), f32x4::splat(origin.z)],
            inv: [f32x4::splat(inv.x), f32x4::splat(inv.y), f32x4::splat(inv.z)],
            near: [side(0, false), side(1, false), side(2, false)],
            far: [side(0, true), side(1, true), side(2, true)],
        };
        let ds = [f32x4::splat(dir.x), f32x4::splat(dir.y), f32x4::splat(dir.z)];
        // (slot in leaf order, t, u, v)
        let mut best: Option<(usize, f32, f32, f32)> = None;
        let mut best_t = max_t;
        let mut best_id = u32::MAX;
        let mut stack: [Entry; WIDE_STACK] = [(0, 0, 0.0); WIDE_STACK];
        let mut sp = 0usize;
        let (mut child, mut count) = (0u32, 0u32);
        loop {
            if count > 0 {
                for (first, n) in Self::groups(child, count) {
                    let (t, u, v, hit) = ray_triangles(&r.o, &ds, &self.gather(first, n));
                    let near = t.simd_ge(f32x4::ZERO) & t.simd_le(f32x4::splat(best_t));
                    let mut mask = hit & near.to_bitmask() & ((1 << n) - 1);
                    if mask != 0 {
                        let (t, u, v) = (t.to_array(), u.to_array(), v.to_array());
                        while mask != 0 {
                            let l = mask.trailing_zeros() as usize;
                            mask &= mask - 1;
                            let (slot, t) = (first + l, t[l]);
                            let id = self.ids[slot];
                            if t < best_t || (t == best_t && id < best_id) {
                                best = Some((slot, t, u[l], v[l]));
                                best_t = t;
                                best_id = id;
                            }
                        }
                    }
                }
            } else {
                let w = &self.nodes[child as usize];
                let (enter, mask) = w.slab(&r, best_t);
                if mask != 0 {
                    (child, count) = push_sorted(w, mask, enter.to_array(), &mut stack, &mut sp);
                    continue;
                }
            }
            // Pop the next node still worth visiting.
            loop {
                if sp == 0 {
                    return best.map(|(slot, t, u, v)| self.ray_hit(slot, origin, dir, t, u, v));
                }
                sp -= 1;
                let (c, n, t_entry) = stack[sp];
                if t_entry <= best_t * SLACK {
                    (child, count) = (c, n);
                    break;
                }
            }
        }
    }
}

impl PointQuery for MeshBvh {
    /// The point of the mesh nearest to `p`, or `None` for a non-finite `p`
    /// or a mesh without non-degenerate triangles.
    ///
    /// ```
    /// # use armature::collide::PointQuery;
    /// # use armature::mesh::{Mesh, MeshBvh};
    /// # use glam::Vec3;
    /// let tri = Mesh {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
    ///     indices: vec![0, 1, 2],
    ///     ..Mesh::default()
    /// };
    /// let bvh = MeshBvh::new(&tri)?;
    /// let c = bvh.closest_point(Vec3::new(0.25, 0.25, 3.0)).unwrap();
    /// assert_eq!((c.point, c.distance), (Vec3::new(0.25, 0.25, 0.0), 3.0));
    /// assert_eq!(c.feature.barycentric(), Some(Vec3::new(0.5, 0.25, 0.25)));
    /// let corner = bvh.closest_point(Vec3::new(-1.0, -1.0, 0.0)).unwrap();
    /// assert_eq!((corner.point, corner.feature.barycentric()), (Vec3::ZERO, Some(Vec3::X)));
    /// # Ok::<(), armature::MeshError>(())
    /// ```
    fn closest_point(&self, p: Vec3) -> Option<ClosestPoint> {
        if !p.is_finite() {
            return None;
        }
        self.nearest(p, f32::INFINITY).map(|(slot, q, w, d2)| ClosestPoint {
            point: q,
            distance: d2.sqrt(),
            feature: Feature::Triangle { index: self.ids[slot] as usize, barycentric: w },
        })
    }
}

impl SphereContact for MeshBvh {
    /// The deepest of [`MeshBvh::sphere_contacts`] (the triangle nearest the
    /// centre; ties to the lower triangle index), found without collecting
    /// the others; `None` when the sphere touches nothing.
    ///
    /// ```
    /// # use armature::collide::SphereContact;
    /// # use armature::mesh::{Mesh, MeshBvh};
    /// # use glam::Vec3;
    /// # let quad = Mesh {
    /// #     positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
    /// #     indices: vec![0, 1, 2, 0, 2, 3],
    /// #     ..Mesh::default()
    /// # };
    /// let bvh = MeshBvh::new(&quad)?;
    /// let c = bvh.sphere_contact(Vec3::new(0.5, 0.5, -0.25), 0.5).unwrap();
    /// assert_eq!((c.depth, c.normal), (0.25, -Vec3::Z));
    /// assert!(bvh.sphere_contact(Vec3::new(0.5, 0.5, 2.0), 0.5).is_none());
    /// # Ok::<(), armature::MeshError>(())
    /// ```
    fn sphere_contact(&self, center: Vec3, radius: f32) -> Option<Contact> {
        if !(center.is_finite() && radius.is_finite() && radius >= 0.0) {
            return None;
        }
        let bound = radius * radius * SLACK;
        let (slot, q, w, d2) = self.nearest(center, bound)?;
        let dist = d2.sqrt();
        (dist < radius).then(|| self.contact(slot, center, radius, (q, w), dist))
    }
}

/// Per-triangle data used while building (SIMD-width boxes).
#[derive(Clone, Copy)]
struct Item {
    min: Vec3A,
    max: Vec3A,
    /// Index into the mesh's triangles.
    triangle: u32,
}

impl Item {
    /// Twice the box centre (the factor is the same everywhere, so it is
    /// never divided out).
    #[inline(always)]
    fn centroid2(&self) -> Vec3A {
        self.min + self.max
    }
}

/// The box of a node's items and the box of their (doubled) centroids.
#[derive(Clone, Copy)]
struct Bounds {
    min: Vec3A,
    max: Vec3A,
    cmin: Vec3A,
    cmax: Vec3A,
}

const EMPTY_BOUNDS: Bounds = Bounds {
    min: Vec3A::INFINITY,
    max: Vec3A::NEG_INFINITY,
    cmin: Vec3A::INFINITY,
    cmax: Vec3A::NEG_INFINITY,
};

impl Bounds {
    #[inline(always)]
    fn add(&mut self, it: &Item) {
        self.min = self.min.min(it.min);
        self.max = self.max.max(it.max);
        let c = it.centroid2();
        self.cmin = self.cmin.min(c);
        self.cmax = self.cmax.max(c);
    }

    fn of(items: &[Item]) -> Self {
        let mut b = EMPTY_BOUNDS;
        items.iter().for_each(|it| b.add(it));
        b
    }
}

#[derive(Clone, Copy)]
struct Bin {
    min: Vec3A,
    max: Vec3A,
    count: u32,
}

const EMPTY_BIN: Bin = Bin { min: Vec3A::INFINITY, max: Vec3A::NEG_INFINITY, count: 0 };

impl Bin {
    #[inline(always)]
    fn add(&mut self, min: Vec3A, max: Vec3A, count: u32) {
        self.min = self.min.min(min);
        self.max = self.max.max(max);
        self.count += count;
    }
}

/// Half the surface area of a box (0 for an empty one).
fn half_area(min: Vec3A, max: Vec3A) -> f32 {
    let d = (max - min).max(Vec3A::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Centroid bins of a node: `bin = ⌊(c − c0)·scale⌋`, clamped to the bins.
#[derive(Clone, Copy)]
struct Binning {
    c0: Vec3A,
    scale: Vec3A,
    bins: u32,
}

impl Binning {
    #[inline(always)]
    fn of(&self, c: Vec3A) -> glam::UVec3 {
        // `as` saturates, and maps NaN to 0.
        ((c - self.c0) * self.scale).as_uvec3().min(glam::UVec3::splat(self.bins - 1))
    }

    /// Whether [`Binning::of`] puts `c` below bin `k` (`1 ≤ k < bins`) on
    /// `axis`, without the conversion: with `x = (c − c0)·scale` (the same
    /// arithmetic), `min(x as u32, bins − 1) < k` exactly when `x < k`, since
    /// `k ≤ bins − 1` and `⌊x⌋ < k ⟺ x < k` for an integer `k`; a negative
    /// or NaN `x` (which `as` maps to 0) is below too, as `!(x ≥ k)` is.
    /// The partitions run this on every item of every node (5 % of a build).
    #[inline(always)]
    fn below(&self, c: Vec3A, axis: usize, k: f32) -> bool {
        !((c[axis] - self.c0[axis]) * self.scale[axis] >= k)
    }
}

/// The most triangles of a hierarchy: its nodes (at most `2n − 1`) and
/// triangles are indexed by `u32`.
const MAX_TRIANGLES: usize = (u32::MAX / 2) as usize;

/// A triangle, node, item or bin index as `u32`. Every caller passes a value
/// below `2 · MAX_TRIANGLES` (node counts) or [`BINS`], which
/// [`MeshBvh::new`] checked.
#[expect(
    clippy::cast_possible_truncation,
    reason = "MeshBvh::new refuses more than MAX_TRIANGLES triangles, so every index is below u32::MAX"
)]
fn index(k: usize) -> u32 {
    debug_assert!(k <= u32::MAX as usize);
    k as u32
}

/// Subtrees over at least this many triangles build their two halves on
/// two threads (with the `rayon` feature).
#[cfg(feature = "rayon")]
const PARALLEL: usize = 8192;

/// Build the subtree over `items` (which start at `offset` in leaf order,
/// and are reordered into it; `bounds` are theirs) and return its node
/// index. The nodes are appended to `nodes` depth-first, so the result
/// does not depend on how many threads build it.
fn sah(
    nodes: &mut Vec<Node>,
    items: &mut [Item],
    offset: usize,
    depth: usize,
    bounds: &Bounds,
    scratch: &mut Vec<Bin>,
) -> usize {
    let Bounds { min, max, cmin, cmax } = *bounds;
    let me = nodes.len();
    let n = items.len();
    nodes.push(padded(min, max, offset, n));
    // A split costs at least one traversal step (`1 +` a non-negative sum,
    // or not a number), so it never beats a leaf that costs at most that
    // (one SIMD group): such a node is a leaf without binning (3 in 10
    // nodes of a 100k-triangle sphere).
    if n == 1 || (leaf_cost(n) <= 1.0 && n <= MAX_LEAF) || depth >= MAX_DEPTH {
        return me;
    }
    // Fewer bins for small nodes, where the sweep would cost more than the items.
    let bins = index(n.min(BINS)).max(4);
    let extent = cmax - cmin;
    let scale = Vec3A::select(extent.cmpgt(Vec3A::ZERO), bins as f32 / extent, Vec3A::ZERO);
    let binning = Binning { c0: cmin, scale, bins };
    let (mid, lb, rb) = match best_split(items, &binning, extent, half_area(min, max), scratch) {
        Some((axis, k, cost)) if cost < leaf_cost(n) || n > MAX_LEAF => {
            #[expect(clippy::cast_precision_loss, reason = "k < BINS")]
            let k = k as f32;
            partition(items, |it| binning.below(it.centroid2(), axis, k))
        }
        None if n > MAX_LEAF => (0, EMPTY_BOUNDS, EMPTY_BOUNDS), // coincident centroids
        _ => return me,
    };
    // Coincident centroids, or (through rounding) an empty side: any halves.
    let (mid, lb, rb) = if mid == 0 || mid == n {
        let mid = n / 2;
        (mid, Bounds::of(&items[..mid]), Bounds::of(&items[mid..]))
    } else {
        (mid, lb, rb)
    };
    let (left, right) = items.split_at_mut(mid);
    let r = build_children(nodes, (left, &lb), (right, &rb), offset, mid, depth + 1, scratch);
    nodes[me].index = index(r);
    nodes[me].count = 0;
    me
}

/// A leaf node over items `offset .. offset + n` with the box `min ..
/// max` padded by [`PAD`] (relative to its largest coordinate).
fn padded(min: Vec3A, max: Vec3A, offset: usize, n: usize) -> Node {
    let pad = min.abs().max(max.abs()).max_element() * PAD + f32::MIN_POSITIVE;
    Node {
        min: Vec3::from(min - pad),
        max: Vec3::from(max + pad),
        index: index(offset),
        count: index(n),
    }
}

/// Bits of each axis in a Morton code (63 bits in all).
const MORTON_BITS: u32 = 21;
/// The most triangles in a leaf of the Morton build.
const MORTON_LEAF: usize = 4;

/// Spread the low 21 bits of `x` to every third bit of the result.
fn spread(x: u32) -> u64 {
    let mut x = u64::from(x) & 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    (x | x << 2) & 0x1249_2492_4924_9249
}

/// The items sorted by the Morton code of their centroids on a
/// `2²¹`-cell grid over the centroid box, with their codes in a second
/// array in the same order (ties keep the mesh's triangle order, so the
/// order is deterministic). An LSD radix sort, 8 bits a pass, skipping
/// the digits that all codes share.
fn morton_order(items: &[Item], bounds: &Bounds) -> (Vec<Item>, Vec<u64>) {
    let top = ((1u32 << MORTON_BITS) - 1) as f32;
    let extent = bounds.cmax - bounds.cmin;
    let scale = Vec3A::select(extent.cmpgt(Vec3A::ZERO), top / extent, Vec3A::ZERO);
    let cell = glam::UVec3::splat((1 << MORTON_BITS) - 1);
    let code = |it: &Item| {
        // `as` saturates, and maps NaN to 0.
        let k = ((it.centroid2() - bounds.cmin) * scale).as_uvec3().min(cell);
        spread(k.x) | spread(k.y) << 1 | spread(k.z) << 2
    };
    let mut keys: Vec<(u64, u32)> =
        items.iter().enumerate().map(|(i, it)| (code(it), index(i))).collect();
    let mut hist = [[0usize; 256]; 8];
    for &(c, _) in &keys {
        for (d, h) in hist.iter_mut().enumerate() {
            h[usize::from(c.to_le_bytes()[d])] += 1;
        }
    }
    let mut tmp = vec![(0u64, 0u32); keys.len()];
    for (d, h) in hist.iter_mut().enumerate() {
        if h.contains(&keys.len()) {
            continue;
        }
        let mut sum = 0;
        for c in h.iter_mut() {
            (*c, sum) = (sum, sum + *c);
        }
        for &k in &keys {
            let b = &mut h[usize::from(k.0.to_le_bytes()[d])];
            tmp[*b] = k;
            *b += 1;
        }
        std::mem::swap(&mut keys, &mut tmp);
    }
    keys.iter().map(|&(c, i)| (items[i as usize], c)).unzip()
}

/// Build the subtree of the Morton build over `items` (sorted by
/// [`morton_order`], starting at `offset` in leaf order) and return its
/// node index and unpadded box. Each node splits its range where the
/// highest bit in which its first and last codes differ changes (Lauterbach
/// et al. 2009, "Fast BVH construction on GPUs"; Karras 2012, "Maximizing
/// parallelism in the construction of BVHs, octrees and k-d trees"), or in
/// the middle where all codes are equal; the boxes are gathered on the way
/// back up. Depth-first like [`sah`], and with the `rayon` feature the two
/// halves of a large node are built on two threads, the same array either
/// way.
fn morton(
    nodes: &mut Vec<Node>,
    items: &[Item],
    codes: &[u64],
    offset: usize,
    depth: usize,
) -> (usize, Vec3A, Vec3A) {
    let me = nodes.len();
    let n = items.len();
    if n <= MORTON_LEAF || depth >= MAX_DEPTH {
        let (mut min, mut max) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        for it in items {
            min = min.min(it.min);
            max = max.max(it.max);
        }
        nodes.push(padded(min, max, offset, n));
        return (me, min, max);
    }
    let (first, last) = (codes[0], codes[n - 1]);
    let mid = if first == last {
        n / 2
    } else {
        let bit = 1u64 << (63 - (first ^ last).leading_zeros());
        codes.partition_point(|c| c & bit == 0)
    };
    nodes.push(EMPTY_NODE);
    let (left, right) = items.split_at(mid);
    let (lc, rc) = codes.split_at(mid);
    #[cfg(feature = "rayon")]
    let ((_, lmin, lmax), (r, rmin, rmax)) = if n >= PARALLEL {
        let mut rn = Vec::with_capacity(right.len() / 2 + 1);
        let (l, (_, rmin, rmax)) = rayon::join(
            || morton(nodes, left, lc, offset, depth + 1),
            || morton(&mut rn, right, rc, offset + mid, depth + 1),
        );
        (l, (splice(nodes, rn), rmin, rmax))
    } else {
        let l = morton(nodes, left, lc, offset, depth + 1);
        (l, morton(nodes, right, rc, offset + mid, depth + 1))
    };
    #[cfg(not(feature = "rayon"))]
    let ((_, lmin, lmax), (r, rmin, rmax)) = {
        let l = morton(nodes, left, lc, offset, depth + 1);
        (l, morton(nodes, right, rc, offset + mid, depth + 1))
    };
    let (min, max) = (lmin.min(rmin), lmax.max(rmax));
    nodes[me] = Node { index: index(r), count: 0, ..padded(min, max, offset, n) };
    (me, min, max)
}

const EMPTY_NODE: Node = Node { min: Vec3::ZERO, index: 0, max: Vec3::ZERO, count: 0 };

/// The two children of a node: the left one appended first, then the right
/// one, whose index is returned. With the `rayon` feature, large nodes build
/// their two subtrees at once.
fn build_children(
    nodes: &mut Vec<Node>,
    (left, lb): (&mut [Item], &Bounds),
    (right, rb): (&mut [Item], &Bounds),
    offset: usize,
    mid: usize,
    depth: usize,
    scratch: &mut Vec<Bin>,
) -> usize {
    #[cfg(feature = "rayon")]
    if left.len() + right.len() >= PARALLEL {
        // The right subtree into its own array, spliced in after the left
        // one with its inner nodes' child indices shifted: the same array as
        // the serial build gives.
        let mut rn = Vec::with_capacity(right.len() / 2 + 1);
        rayon::join(
            || sah(nodes, left, offset, depth, lb, scratch),
            || sah(&mut rn, right, offset + mid, depth, rb, &mut Vec::new()),
        );
        return splice(nodes, rn);
    }
    sah(nodes, left, offset, depth, lb, scratch);
    sah(nodes, right, offset + mid, depth, rb, scratch)
}

/// Append a subtree built into its own array (`right`, root first) after
/// `nodes`, shifting its inner nodes' child indices, and return the index
/// of its root: the array the serial, depth-first build gives.
#[cfg(feature = "rayon")]
fn splice(nodes: &mut Vec<Node>, right: Vec<Node>) -> usize {
    let base = nodes.len();
    let shift = index(base);
    nodes.extend(right.into_iter().map(|mut n| {
        if n.count == 0 {
            n.index += shift;
        }
        n
    }));
    base
}

/// Reorder `items` so that those where `left` holds come first (in place,
/// from both ends, each item classified once), and return their number with
/// the bounds of both sides.
fn partition(items: &mut [Item], left: impl Fn(&Item) -> bool) -> (usize, Bounds, Bounds) {
    let (mut lb, mut rb) = (EMPTY_BOUNDS, EMPTY_BOUNDS);
    let (mut i, mut j) = (0, items.len());
    while i < j {
        if left(&items[i]) {
            lb.add(&items[i]);
            i += 1;
        } else {
            loop {
                j -= 1;
                if j == i {
                    rb.add(&items[i]);
                    break;
                }
                if left(&items[j]) {
                    items.swap(i, j);
                    lb.add(&items[i]);
                    rb.add(&items[j]);
                    i += 1;
                    break;
                }
                rb.add(&items[j]);
            }
        }
    }
    (i, lb, rb)
}

/// What testing a leaf of `n` triangles costs, in units of one traversal
/// step: the queries test a leaf's triangles in groups of four, one SIMD
/// test per group, so the cost is that of `⌈n / 4⌉` groups (the surface
/// area heuristic with counts rounded up to the SIMD width, as Embree's
/// builders use). Without the rounding the leaves come out with two or
/// three triangles and about 40 % of each four-wide test is idle.
#[inline(always)]
fn leaf_cost(n: usize) -> f32 {
    GROUP_COST * n.div_ceil(4) as f32
}

/// The cost of one four-triangle SIMD test against one traversal step
/// (one four-wide box test).
const GROUP_COST: f32 = 1.0;

/// The cheapest binned split `(axis, first bin on the right, cost)`, with
/// the cost in units of one traversal step ([`leaf_cost`] for the leaves); all
/// three axes are binned in one pass (Wald 2007, "On fast construction of
/// SAH-based bounding volume hierarchies").
fn best_split(
    items: &[Item],
    binning: &Binning,
    extent: Vec3A,
    area: f32,
    scratch: &mut Vec<Bin>,
) -> Option<(usize, u32, f32)> {
    let nb = binning.bins as usize;
    // One reused buffer of `3 × nb` bins, axis-major (small nodes clear
    // only the few bins they use).
    scratch.clear();
    scratch.resize(3 * nb, EMPTY_BIN);
    let bins = &mut scratch[..];
    for it in items {
        let k = binning.of(it.centroid2());
        bins[k.x as usize].add(it.min, it.max, 1);
        bins[nb + k.y as usize].add(it.min, it.max, 1);
        bins[2 * nb + k.z as usize].add(it.min, it.max, 1);
    }
    let total = index(items.len());
    let mut best: Option<(usize, u32, f32)> = None;
    for (axis, bins) in bins.chunks_exact(nb).enumerate() {
        if !(extent[axis] > 0.0) {
            continue;
        }
        // Right-to-left sweep: area·count of bins k.. for each k.
        let mut right_cost = [0f32; BINS];
        let mut acc = EMPTY_BIN;
        for k in (1..nb).rev() {
            acc.add(bins[k].min, bins[k].max, bins[k].count);
            right_cost[k] = half_area(acc.min, acc.max) * leaf_cost(acc.count as usize);
        }
        let mut acc = EMPTY_BIN;
        for k in 1..nb {
            let b = bins[k - 1];
            acc.add(b.min, b.max, b.count);
            if acc.count == 0 || acc.count == total {
                continue;
            }
            let left = half_area(acc.min, acc.max) * leaf_cost(acc.count as usize);
            let cost = if area > 0.0 {
                1.0 + (left + right_cost[k]) / area
            } else {
                1.0 + leaf_cost(total as usize)
            };
            if best.is_none_or(|b| cost < b.2) {
                best = Some((axis, index(k), cost));
            }
        }
    }
    best
}

/// One node of the 4-wide tree: the padded boxes of up to four children,
/// lane by lane (`bounds[axis]` the lower and `bounds[3 + axis]` the upper
/// bound on that axis). Lane `i` is a leaf of triangles
/// `child[i] .. child[i] + count[i]` in leaf order when `count[i] > 0`,
/// else the 4-wide node `child[i]`; unused lanes have the empty box
/// (`+∞` below, `−∞` above), which no query enters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
struct Wide {
    bounds: [[f32; 4]; 6],
    child: [u32; 4],
    count: [u32; 4],
}

const EMPTY_WIDE: Wide = Wide {
    bounds: [
        [f32::INFINITY; 4],
        [f32::INFINITY; 4],
        [f32::INFINITY; 4],
        [f32::NEG_INFINITY; 4],
        [f32::NEG_INFINITY; 4],
        [f32::NEG_INFINITY; 4],
    ],
    child: [0; 4],
    count: [0; 4],
};

impl Wide {
    #[inline(always)]
    fn lane(&self, k: usize) -> (u32, u32) {
        (self.child[k], self.count[k])
    }

    /// Squared distances from `p` (splat per axis) to the four boxes (0
    /// inside), and the mask of the used lanes.
    #[inline(always)]
    fn d2(&self, p: &[f32x4; 3]) -> (f32x4, f32x4) {
        let b = &self.bounds;
        let lo = [f32x4::new(b[0]), f32x4::new(b[1]), f32x4::new(b[2])];
        let hi = [f32x4::new(b[3]), f32x4::new(b[4]), f32x4::new(b[5])];
        let zero = f32x4::ZERO;
        let dx = (lo[0] - p[0]).fast_max(p[0] - hi[0]).fast_max(zero);
        let dy = (lo[1] - p[1]).fast_max(p[1] - hi[1]).fast_max(zero);
        let dz = (lo[2] - p[2]).fast_max(p[2] - hi[2]).fast_max(zero);
        (dx * dx + dy * dy + dz * dz, lo[0].simd_le(hi[0]))
    }

    /// The four slab tests of a ray: the entry parameters, and the mask of
    /// the boxes entered within `[0, t_max]` (with [`SLACK`]). `near[axis]`
    /// indexes the bound a ray meets first on that axis, `far[axis]` the
    /// other. A NaN slab value (a ray lying in a face plane of a padded box,
    /// which then cannot reach the triangles inside) may count either way.
    #[inline(always)]
    fn slab(&self, r: &WideRay, t_max: f32) -> (f32x4, u32) {
        let b = &self.bounds;
        let t = |k: usize, axis: usize| (f32x4::new(b[k]) - r.o[axis]) * r.inv[axis];
        let enter = t(r.near[0], 0)
            .fast_max(t(r.near[1], 1))
            .fast_max(t(r.near[2], 2).fast_max(f32x4::ZERO));
        let exit = t(r.far[0], 0)
            .fast_min(t(r.far[1], 1))
            .fast_min(t(r.far[2], 2).fast_min(f32x4::splat(t_max)))
            * f32x4::splat(SLACK);
        (enter, enter.simd_le(exit).to_bitmask())
    }
}

/// A ray's splat origin and inverse direction, and the bound it meets
/// first on each axis (the lower one where the direction is positive).
struct WideRay {
    o: [f32x4; 3],
    inv: [f32x4; 3],
    near: [usize; 3],
    far: [usize; 3],
}

/// Stack entries of the 4-wide traversals: `(child, count, key)` as in a
/// [`Wide`] lane, with the entry parameter or squared distance it was
/// pushed with.
type Entry = (u32, u32, f32);

/// Push the lanes of `mask` but the one with the least `key` onto the
/// stack, the greatest first (ties: the lower lane is visited first), and
/// return the least one.
#[inline(always)]
fn push_sorted(
    w: &Wide,
    mask: u32,
    key: [f32; 4],
    stack: &mut [Entry; WIDE_STACK],
    sp: &mut usize,
) -> (u32, u32) {
    let mut lanes = [0usize; 4];
    let mut n = 0;
    for (k, lane) in (0..4).filter(|k| (mask >> k) & 1 != 0).enumerate() {
        // Insertion sort, descending by key.
        let mut i = k;
        while i > 0 && key[lanes[i - 1]] < key[lane] {
            lanes[i] = lanes[i - 1];
            i -= 1;
        }
        lanes[i] = lane;
        n = k + 1;
    }
    for &lane in &lanes[..n - 1] {
        let (c, m) = w.lane(lane);
        stack[*sp] = (c, m, key[lane]);
        *sp += 1;
    }
    w.lane(lanes[n - 1])
}

/// Stack size of the 4-wide traversals: a node pushes at most three lanes,
/// and the 4-wide tree is no deeper than the binary one.
const WIDE_STACK: usize = 3 * (MAX_DEPTH + 1) + 1;

/// Collapse the binary tree into the 4-wide one, depth-first: each 4-wide
/// node takes a binary node's children and opens the inner child of
/// largest surface area until it has four (the collapse of Wald, Benthin
/// and Boulos 2008, "Getting rid of packets: efficient SIMD single-ray
/// traversal using multi-branching BVHs").
fn widen(bin: &[Node]) -> Vec<Wide> {
    let mut out = Vec::with_capacity(bin.len() / 3 + 1);
    if !bin.is_empty() {
        widen_node(bin, 0, &mut out);
    }
    out
}

fn widen_node(bin: &[Node], b: usize, out: &mut Vec<Wide>) -> usize {
    let area = |n: &Node| half_area(Vec3A::from(n.min), Vec3A::from(n.max));
    let mut kids = [b, 0, 0, 0];
    let mut k = 1;
    if bin[b].count == 0 {
        kids[..2].copy_from_slice(&[b + 1, bin[b].index as usize]);
        k = 2;
        while k < 4 {
            let mut open: Option<(usize, f32)> = None;
            for (i, &c) in kids[..k].iter().enumerate() {
                if bin[c].count == 0 && open.is_none_or(|o| area(&bin[c]) > o.1) {
                    open = Some((i, area(&bin[c])));
                }
            }
            let Some((i, _)) = open else { break };
            let c = kids[i];
            kids[i] = c + 1;
            kids[k] = bin[c].index as usize;
            k += 1;
        }
    }
    let me = out.len();
    out.push(EMPTY_WIDE);
    let mut w = EMPTY_WIDE;
    for (lane, &c) in kids[..k].iter().enumerate() {
        let n = bin[c];
        for axis in 0..3 {
            w.bounds[axis][lane] = n.min[axis];
            w.bounds[3 + axis][lane] = n.max[axis];
        }
        (w.child[lane], w.count[lane]) =
            if n.count > 0 { (n.index, n.count) } else { (index(widen_node(bin, c, out)), 0) };
    }
    out[me] = w;
    me
}

/// `ray_triangle` on four triangles at once (`t[corner][axis]`, lane by
/// lane), with the same operations in the same order on each lane: the
/// crossings' `(t, u, v)` and the mask of the lanes where the scalar test
/// gives `Some`, so each hit is bit for bit the scalar one.
#[inline(always)]
fn ray_triangles(
    o: &[f32x4; 3],
    d: &[f32x4; 3],
    t: &[[f32x4; 3]; 3],
) -> (f32x4, f32x4, f32x4, u32) {
    let sub = |u: &[f32x4; 3], v: &[f32x4; 3]| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
    let dot = |u: &[f32x4; 3], v: &[f32x4; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    // As `Vec3::cross`.
    let cross = |u: &[f32x4; 3], v: &[f32x4; 3]| {
        [u[1] * v[2] - v[1] * u[2], u[2] * v[0] - v[2] * u[0], u[0] * v[1] - v[0] * u[1]]
    };
    let [a, b, c] = t;
    let (zero, one) = (f32x4::ZERO, f32x4::ONE);
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let p = cross(d, &e2);
    let det = dot(&e1, &p);
    let inv = one / det;
    let s = sub(o, a);
    let u = dot(&s, &p) * inv;
    let q = cross(&s, &e1);
    let v = dot(d, &q) * inv;
    let t = dot(&e2, &q) * inv;
    let hit = det.simd_ne(zero)
        & u.simd_ge(zero)
        & u.simd_le(one)
        & v.simd_ge(zero)
        & (u + v).simd_le(one)
        & t.abs().simd_lt(f32x4::splat(f32::INFINITY));
    (t, u, v, hit.to_bitmask())
}

/// Möller–Trumbore: `(t, u, v)` of the ray's crossing of the triangle's
/// plane when it lies in the triangle (edges inclusive); `None` when it
/// does not or the ray is parallel to the plane. `t` may be negative. The
/// queries run it four triangles at a time (`ray_triangles`); this scalar
/// form is the brute-force reference of the tests.
#[cfg(test)]
fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<(f32, f32, f32)> {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if !(v >= 0.0 && u + v <= 1.0) {
        return None;
    }
    let t = e2.dot(q) * inv;
    t.is_finite().then_some((t, u, v))
}

/// The point of triangle `abc` nearest to `p`, and its barycentric weights
/// (Ericson, *Real-Time Collision Detection*, 5.1.5: Voronoi regions of
/// the corners, then the edges, then the face). The queries run it four
/// triangles at a time (`closest_on_triangles`); this scalar form is the
/// brute-force reference of the tests.
#[cfg(test)]
fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, Vec3) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Vec3::X);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Vec3::Y);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, Vec3::new(1.0 - v, v, 0.0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Vec3::Z);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, Vec3::new(1.0 - w, 0.0, w));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, Vec3::new(0.0, 1.0 - w, w));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Vec3::new(1.0 - v - w, v, w))
}

/// `closest_on_triangle` on four triangles at once (`t[corner][axis]`,
/// lane by lane): the same operations in the same order on each lane, every
/// region's answer computed and the first region that holds (in the scalar
/// test's order) selected, so each lane's point and weights are bit for bit
/// those of the scalar test (no fused multiply-adds, IEEE division and
/// square root on both sides).
#[inline(always)]
fn closest_on_triangles(p: &[f32x4; 3], t: &[[f32x4; 3]; 3]) -> ([f32x4; 3], [f32x4; 3]) {
    let sub = |u: &[f32x4; 3], v: &[f32x4; 3]| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
    let dot = |u: &[f32x4; 3], v: &[f32x4; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    // `o + e·s` per axis, as `Vec3 + Vec3 * f32`.
    let along = |o: &[f32x4; 3], e: &[f32x4; 3], s: f32x4| {
        [o[0] + e[0] * s, o[1] + e[1] * s, o[2] + e[2] * s]
    };
    let [a, b, c] = t;
    let (zero, one) = (f32x4::ZERO, f32x4::ONE);
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(&ab, &ap);
    let d2 = dot(&ac, &ap);
    let bp = sub(p, b);
    let d3 = dot(&ab, &bp);
    let d4 = dot(&ac, &bp);
    let vc = d1 * d4 - d3 * d2;
    let cp = sub(p, c);
    let d5 = dot(&ab, &cp);
    let d6 = dot(&ac, &cp);
    let vb = d5 * d2 - d1 * d6;
    let va = d3 * d6 - d5 * d4;
    let (e43, e56) = (d4 - d3, d5 - d6);
    // The face, then the regions from last to first, each overriding.
    let denom = one / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    let face = along(a, &ab, v);
    let mut q = [face[0] + ac[0] * w, face[1] + ac[1] * w, face[2] + ac[2] * w];
    let mut bw = [one - v - w, v, w];
    let mut pick = |m: f32x4, qr: [f32x4; 3], br: [f32x4; 3]| {
        for k in 0..3 {
            q[k] = m.select(qr[k], q[k]);
            bw[k] = m.select(br[k], bw[k]);
        }
    };
    let w_bc = e43 / (e43 + e56);
    let in_bc = va.simd_le(zero) & e43.simd_ge(zero) & e56.simd_ge(zero);
    pick(in_bc, along(b, &sub(c, b), w_bc), [zero, one - w_bc, w_bc]);
    let w_ac = d2 / (d2 - d6);
    let in_ac = vb.simd_le(zero) & d2.simd_ge(zero) & d6.simd_le(zero);
    pick(in_ac, along(a, &ac, w_ac), [one - w_ac, zero, w_ac]);
    pick(d6.simd_ge(zero) & d5.simd_le(d6), *c, [zero, zero, one]);
    let v_ab = d1 / (d1 - d3);
    let in_ab = vc.simd_le(zero) & d1.simd_ge(zero) & d3.simd_le(zero);
    pick(in_ab, along(a, &ab, v_ab), [one - v_ab, v_ab, zero]);
    pick(d3.simd_ge(zero) & d4.simd_le(d3), *b, [zero, one, zero]);
    pick(d1.simd_le(zero) & d2.simd_le(zero), *a, [one, zero, zero]);
    (q, bw)
}

/// The contact that [`MeshBvh::sphere_contacts_into`] appends where its
/// buffer has no slot left, and then fills in place: copied from memory
/// (`black_box` keeps the compiler from folding the zeros in and
/// assembling them on the stack, with the same stall as a push).
const TEMPLATE: Contact = Contact {
    point: Vec3::ZERO,
    normal: Vec3::ZERO,
    depth: 0.0,
    feature: Feature::Triangle { index: 0, barycentric: Vec3::ZERO },
};

/// The unit directions from the nearest points `q` to `p` at distances
/// `dist`, four lanes at once, as [`MeshBvh::contact`] forms them
/// (`(p - q) / dist`, then scaled by the reciprocal of its length, as
/// `Vec3::try_normalize` does, the same operations in the same order), and
/// the mask of the lanes where that is a usable unit vector (`dist > 0`, a
/// finite positive reciprocal length); the others need the face normal.
#[inline(always)]
fn unit_normals(p: &[f32x4; 3], q: &[f32x4; 3], dist: f32x4) -> ([f32x4; 3], f32x4) {
    let n = [(p[0] - q[0]) / dist, (p[1] - q[1]) / dist, (p[2] - q[2]) / dist];
    let rcp = f32x4::ONE / (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let ok = dist.simd_gt(f32x4::ZERO)
        & rcp.simd_gt(f32x4::ZERO)
        & rcp.simd_lt(f32x4::splat(f32::INFINITY));
    ([n[0] * rcp, n[1] * rcp, n[2] * rcp], ok)
}

/// Four lanes of a `[axis]` vector as `Vec3`s.
#[inline(always)]
fn lanes(v: [f32x4; 3]) -> [Vec3; 4] {
    let (x, y, z) = (v[0].to_array(), v[1].to_array(), v[2].to_array());
    let l = |l: usize| Vec3::new(x[l], y[l], z[l]);
    [l(0), l(1), l(2), l(3)]
}

/// The checks [`MeshBvh::new`] needs: finite positions and valid indices
/// (other attributes are not read, so not checked).
fn check(mesh: &Mesh) -> Result<(), MeshError> {
    if let Some(index) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(MeshError::NotFinite {
            attribute: "positions",
            index,
            value: mesh.positions[index].to_array().to_vec(),
        });
    }
    if mesh.topology == Topology::TriangleList && !mesh.indices.len().is_multiple_of(3) {
        return Err(MeshError::IndexCount(mesh.indices.len()));
    }
    let n = mesh.positions.len();
    let restart_ok = mesh.topology != Topology::TriangleList;
    for (index, &value) in mesh.indices.iter().enumerate() {
        if value as usize >= n && !(restart_ok && value == RESTART) {
            return Err(MeshError::IndexOutOfRange { index, value, vertices: n });
        }
    }
    Ok(())
}

/// Brute-force references over every triangle, for the tests (the same
/// per-triangle arithmetic, no hierarchy).
#[cfg(test)]
#[allow(clippy::cast_possible_truncation, reason = "test data: small counts and coordinates")]
pub(crate) mod brute {
    use super::*;

    /// All non-degenerate triangles with their indices.
    pub(crate) fn tris(bvh: &MeshBvh) -> Vec<(u32, [Vec3; 3])> {
        let mut v: Vec<_> = bvh.ids.iter().copied().zip(bvh.corners.iter().copied()).collect();
        v.sort_unstable_by_key(|x| x.0);
        v
    }

    pub(crate) fn ray(
        tris: &[(u32, [Vec3; 3])],
        o: Vec3,
        d: Vec3,
        max_t: f32,
    ) -> Option<(f32, u32)> {
        let mut best: Option<(f32, u32)> = None;
        for &(id, [a, b, c]) in tris {
            if let Some((t, _, _)) = ray_triangle(o, d, a, b, c) {
                if t >= 0.0 && t <= max_t && best.is_none_or(|b| t < b.0) {
                    best = Some((t, id));
                }
            }
        }
        best
    }

    pub(crate) fn closest(tris: &[(u32, [Vec3; 3])], p: Vec3) -> Option<(f32, u32)> {
        let mut best: Option<(f32, u32)> = None;
        for &(id, [a, b, c]) in tris {
            let (q, _) = closest_on_triangle(p, a, b, c);
            let d = (p - q).length();
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, id));
            }
        }
        best
    }

    pub(crate) fn sphere(tris: &[(u32, [Vec3; 3])], center: Vec3, r: f32) -> Vec<(u32, f32)> {
        let mut out = Vec::new();
        for &(id, [a, b, c]) in tris {
            let (q, _) = closest_on_triangle(center, a, b, c);
            let d = (center - q).length();
            if d < r {
                out.push((id, r - d));
            }
        }
        out
    }
}

#[cfg(test)]
#[allow(clippy::cast_possible_truncation, reason = "test data: small counts and coordinates")]
mod tests;
