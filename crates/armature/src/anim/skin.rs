//! Skin weights (which joints move each vertex of a mesh, and how much),
//! the skinning palette, linear blend skinning ([`skin_lbs`]) and automatic
//! weights from bone segments ([`auto_weights`]). Dual-quaternion skinning
//! is in [`super::dqs`].

use super::skeleton::{Pose, Skeleton};
use crate::error::RigError;
use crate::limits::Limits;
use crate::mesh::Mesh;
use glam::{Mat4, Vec3, Vec3A, Vec4};

/// One joint's share of a vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Influence {
    /// The joint's index in the skeleton.
    pub joint: u32,
    /// The weight (after [`SkinWeights::new`], the weights of a vertex
    /// are positive and sum to 1).
    pub weight: f32,
}

/// Skin weights of a mesh: any number of influences per vertex, stored
/// compressed (one offset per vertex into one array of influences),
/// normalised so each vertex's weights sum to 1, each vertex's influences
/// sorted by decreasing weight.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinWeights {
    offsets: Vec<u32>,
    influences: Vec<Influence>,
    /// One past the largest joint index any vertex uses (0 for no vertices).
    joints_used: usize,
}

impl SkinWeights {
    /// Weights from one list of `(joint, weight)` per vertex, for a skeleton
    /// of `joints` joints. Zero weights are dropped, the rest normalised;
    /// a joint listed twice for a vertex has its weights summed.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] naming the vertex for a joint past `joints`;
    /// [`RigError::Weights`] for a negative or non-finite weight, or a
    /// vertex whose weights sum to 0; [`RigError::Limit`] for more than
    /// [`Limits::max_vertices`] vertices.
    pub fn new(per_vertex: &[Vec<(u32, f32)>], joints: usize) -> Result<Self, RigError> {
        Limits::current().check_vertices("skinned vertices", per_vertex.len() as u64)?;
        let mut offsets = Vec::with_capacity(per_vertex.len() + 1);
        let mut influences = Vec::new();
        offsets.push(0u32);
        let mut merged: Vec<Influence> = Vec::new();
        for (vertex, list) in per_vertex.iter().enumerate() {
            merged.clear();
            let bad =
                || RigError::Weights { vertex, weights: list.iter().map(|&(_, w)| w).collect() };
            for &(joint, weight) in list {
                if joint as usize >= joints {
                    return Err(RigError::JointIndex {
                        field: format!("vertex {vertex} influence"),
                        index: joint as usize,
                        count: joints,
                    });
                }
                if !weight.is_finite() || weight < 0.0 {
                    return Err(bad());
                }
                if weight == 0.0 {
                    continue;
                }
                match merged.iter_mut().find(|i| i.joint == joint) {
                    Some(i) => i.weight += weight,
                    None => merged.push(Influence { joint, weight }),
                }
            }
            let sum: f32 = merged.iter().map(|i| i.weight).sum();
            if !(sum > 0.0 && sum.is_finite()) {
                return Err(bad());
            }
            merged.sort_by(|a, b| b.weight.total_cmp(&a.weight).then(a.joint.cmp(&b.joint)));
            influences.extend(
                merged.iter().map(|i| Influence { joint: i.joint, weight: i.weight / sum }),
            );
            let end = u32::try_from(influences.len()).map_err(|_| crate::limits::LimitError {
                limit: "max_vertices",
                what: "skin influences",
                value: influences.len() as u64,
                max: u64::from(u32::MAX),
            })?;
            offsets.push(end);
        }
        let joints_used = influences.iter().map(|i| i.joint as usize + 1).max().unwrap_or(0);
        Ok(Self { offsets, influences, joints_used })
    }

    /// Every vertex bound rigidly to one joint.
    ///
    /// # Errors
    /// As [`SkinWeights::new`].
    pub fn rigid(joint_of_vertex: &[u32], joints: usize) -> Result<Self, RigError> {
        let lists: Vec<Vec<(u32, f32)>> = joint_of_vertex.iter().map(|&j| vec![(j, 1.0)]).collect();
        Self::new(&lists, joints)
    }

    /// How many vertices.
    #[must_use]
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// True when there are no vertices.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Vertex `v`'s influences, by decreasing weight, summing to 1.
    ///
    /// # Panics
    /// If `v` is out of range.
    #[must_use]
    pub fn influences(&self, v: usize) -> &[Influence] {
        &self.influences[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }

    /// One past the largest joint index any vertex uses: the shortest
    /// palette that can skin these weights.
    #[must_use]
    pub fn joints_used(&self) -> usize {
        self.joints_used
    }

    /// The most influences any vertex has.
    #[must_use]
    pub fn max_influences(&self) -> usize {
        self.offsets.windows(2).map(|w| (w[1] - w[0]) as usize).max().unwrap_or(0)
    }

    /// Vertex `v`'s four largest influences renormalised to sum to 1, as
    /// glTF's `JOINTS_0` / `WEIGHTS_0` hold them (unused slots joint 0,
    /// weight 0).
    ///
    /// # Panics
    /// If `v` is out of range.
    #[must_use]
    pub fn top4(&self, v: usize) -> ([u32; 4], [f32; 4]) {
        let inf = self.influences(v);
        let mut joints = [0u32; 4];
        let mut weights = [0f32; 4];
        let n = inf.len().min(4);
        let sum: f32 = inf[..n].iter().map(|i| i.weight).sum();
        for k in 0..n {
            joints[k] = inf[k].joint;
            weights[k] = inf[k].weight / sum;
        }
        (joints, weights)
    }
}

/// The skinning palette of `pose`: `out[j] = model_matrix[j] · inverse_bind[j]`,
/// the matrix that carries a rest-pose (bind-pose) vertex bound to joint
/// `j` to where joint `j` puts it in `pose` (glTF 2.0 §3.7.3 "Skins").
/// `out` is reused.
///
/// # Errors
/// [`RigError::Count`] when `pose` or `inverse_bind` does not have one entry
/// per joint of `skeleton`.
pub fn skinning_palette(
    skeleton: &Skeleton,
    pose: &Pose,
    inverse_bind: &[Mat4],
    out: &mut Vec<Mat4>,
) -> Result<(), RigError> {
    let n = skeleton.len();
    for (field, got) in [
        ("pose translations", pose.translations.len()),
        ("pose rotations", pose.rotations.len()),
        ("pose scales", pose.scales.len()),
        ("inverse bind matrices", inverse_bind.len()),
    ] {
        if got != n {
            return Err(RigError::Count { field: field.into(), expected: n, got });
        }
    }
    skeleton.model_matrices_into(pose, out);
    for (m, ib) in out.iter_mut().zip(inverse_bind) {
        *m *= *ib;
    }
    Ok(())
}

/// The checks both skinning functions share: one weight set per vertex,
/// normals none or one per vertex, a palette covering every joint used,
/// finite matrices.
pub(crate) fn check_skin_inputs(
    rest: &Mesh,
    weights: &SkinWeights,
    palette: &[Mat4],
) -> Result<(), RigError> {
    let n = rest.positions.len();
    if weights.len() != n {
        return Err(RigError::Count {
            field: "skin weight sets (one per vertex)".into(),
            expected: n,
            got: weights.len(),
        });
    }
    if !rest.normals.is_empty() && rest.normals.len() != n {
        return Err(RigError::Count {
            field: "rest mesh normals".into(),
            expected: n,
            got: rest.normals.len(),
        });
    }
    if !rest.tangents.is_empty() && rest.tangents.len() != n {
        return Err(RigError::Count {
            field: "rest mesh tangents".into(),
            expected: n,
            got: rest.tangents.len(),
        });
    }
    if palette.len() < weights.joints_used() {
        return Err(RigError::JointIndex {
            field: "skin influence (palette too short)".into(),
            index: weights.joints_used() - 1,
            count: palette.len(),
        });
    }
    for (j, m) in palette[..weights.joints_used()].iter().enumerate() {
        if !m.is_finite() {
            return Err(RigError::NotFinite {
                field: format!("skinning palette[{j}]"),
                value: m.to_cols_array().to_vec(),
            });
        }
    }
    Ok(())
}

/// Make `out` a copy of `rest`'s attributes that skinning does not change
/// (uvs, indices, topology), reusing its buffers, and size its positions,
/// normals and tangents.
pub(crate) fn prepare_output(rest: &Mesh, out: &mut Mesh) {
    out.uvs.clone_from(&rest.uvs);
    out.indices.clone_from(&rest.indices);
    out.topology = rest.topology;
    out.positions.resize(rest.positions.len(), Vec3::ZERO);
    out.normals.resize(rest.normals.len(), Vec3::ZERO);
    out.tangents.resize(rest.tangents.len(), Vec4::ZERO);
}

/// `M⁻ᵀ · n` up to a positive factor for the 3×3 part of `M` given by its
/// columns: the cofactor matrix (columns `b×c`, `c×a`, `a×b`, equal to
/// `det M · M⁻ᵀ`) times `n`, with the sign of `det M` so that a mirroring
/// matrix keeps normals pointing out; then normalised (zero if degenerate).
#[inline]
pub(crate) fn cofactor_normal(a: Vec3, b: Vec3, c: Vec3, n: Vec3) -> Vec3 {
    let bc = b.cross(c);
    let m = bc * n.x + c.cross(a) * n.y + a.cross(b) * n.z;
    let m = if a.dot(bc) < 0.0 { -m } else { m };
    m.normalize_or_zero()
}

/// Linear blend skinning (Magnenat-Thalmann et al. 1988; "skeleton
/// subspace deformation"): each vertex is carried by the weighted sum of
/// its joints' palette matrices, `v' = (Σ wᵢ Pᵢ) v`, for any number of
/// influences per vertex.
///
/// Normals are carried by the inverse transpose of the blended matrix's
/// 3×3 part, computed as its cofactor matrix (exact under non-uniform
/// scale and shear, three cross products), and renormalised to unit length;
/// tangents, when the mesh has them, by the blended 3×3 itself, renormalised,
/// handedness kept. `out` receives the skinned positions, normals and
/// tangents and a copy of `rest`'s uvs, indices and topology; its buffers
/// are reused, so skinning every frame into the same `out` allocates nothing.
///
/// The palette is [`skinning_palette`]'s: `palette[j] = model[j] · inverse_bind[j]`.
///
/// # Errors
/// [`RigError::Count`] when `weights` does not have one set per vertex of
/// `rest` (or the normals or tangents are neither empty nor one per vertex);
/// [`RigError::JointIndex`] when `palette` is shorter than the joints the
/// weights use; [`RigError::NotFinite`] for a palette matrix with a NaN or
/// infinity.
pub fn skin_lbs(
    rest: &Mesh,
    weights: &SkinWeights,
    palette: &[Mat4],
    out: &mut Mesh,
) -> Result<(), RigError> {
    check_skin_inputs(rest, weights, palette)?;
    prepare_output(rest, out);
    let palette = &palette[..weights.joints_used()];
    let spans = weights.offsets.windows(2);
    if rest.normals.is_empty() {
        for ((span, p), dst) in spans.zip(&rest.positions).zip(&mut out.positions) {
            let m = blend_matrix(&weights.influences[span[0] as usize..span[1] as usize], palette);
            *dst = (m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3]).truncate();
        }
    } else {
        let items = spans.zip(&rest.positions).zip(&rest.normals);
        for (((span, p), n), (dst, dn)) in
            items.zip(out.positions.iter_mut().zip(out.normals.iter_mut()))
        {
            let m = blend_matrix(&weights.influences[span[0] as usize..span[1] as usize], palette);
            *dst = (m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3]).truncate();
            *dn = cofactor_normal_a(
                Vec3A::from_vec4(m[0]),
                Vec3A::from_vec4(m[1]),
                Vec3A::from_vec4(m[2]),
                (*n).into(),
            );
        }
    }
    if !rest.tangents.is_empty() {
        for (v, t) in rest.tangents.iter().enumerate() {
            let span = &weights.offsets[v..v + 2];
            let m = blend_matrix(&weights.influences[span[0] as usize..span[1] as usize], palette);
            let d = (m[0] * t.x + m[1] * t.y + m[2] * t.z).truncate().normalize_or_zero();
            out.tangents[v] = d.extend(t.w);
        }
    }
    Ok(())
}

/// `Σ wᵢ Pᵢ` by columns.
#[inline(always)]
fn blend_matrix(inf: &[Influence], palette: &[Mat4]) -> [Vec4; 4] {
    let (mut c0, mut c1, mut c2, mut c3) = (Vec4::ZERO, Vec4::ZERO, Vec4::ZERO, Vec4::ZERO);
    for i in inf {
        if let Some(m) = palette.get(i.joint as usize) {
            c0 += m.x_axis * i.weight;
            c1 += m.y_axis * i.weight;
            c2 += m.z_axis * i.weight;
            c3 += m.w_axis * i.weight;
        }
    }
    [c0, c1, c2, c3]
}

/// [`cofactor_normal`] in SIMD lanes.
#[inline(always)]
fn cofactor_normal_a(a: Vec3A, b: Vec3A, c: Vec3A, n: Vec3A) -> Vec3 {
    let bc = b.cross(c);
    let m = bc * n.x + c.cross(a) * n.y + a.cross(b) * n.z;
    let m = if a.dot(bc) < 0.0 { -m } else { m };
    m.normalize_or_zero().into()
}

/// Options of [`auto_weights`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutoWeightOptions {
    /// Influences kept per vertex, 1 to 8 (default 4, glTF's `JOINTS_0`).
    pub max_influences: usize,
    /// Bones considered per vertex before smoothing: the nearest ones,
    /// `max_influences` to 16 (default 4).
    pub candidates: usize,
    /// The exponent `k` of the weight `1 / dᵏ`, in `(0, 16]` (default 4).
    pub falloff: f32,
    /// Jacobi smoothing iterations over the welded surface, 0 to 64
    /// (default 4).
    pub smoothing_iterations: usize,
    /// How far each iteration moves a vertex's weights toward its
    /// neighbours' mean, in `[0, 1]` (default 0.5).
    pub smoothing: f32,
    /// Leaf joints (no children) own a segment from the joint along their
    /// parent bone's direction, this fraction of the parent bone's length;
    /// 0 makes a leaf a point (default 0). In `[0, 4]`.
    pub leaf_length: f32,
    /// Positions closer than this (per coordinate, on a grid of this
    /// spacing) are welded for the smoothing, so that seams (uv or normal
    /// splits) do not split the weights; positive (default 1e-6).
    pub weld_tolerance: f32,
}

impl AutoWeightOptions {
    /// The defaults.
    pub const DEFAULT: AutoWeightOptions = AutoWeightOptions {
        max_influences: 4,
        candidates: 4,
        falloff: 4.0,
        smoothing_iterations: 4,
        smoothing: 0.5,
        leaf_length: 0.0,
        weld_tolerance: 1e-6,
    };

    fn validate(&self) -> Result<(), RigError> {
        use crate::validate::{count, scalar};
        if !(1..=8).contains(&self.max_influences) {
            return count("max_influences", "1 to 8", self.max_influences);
        }
        if !(self.max_influences..=16).contains(&self.candidates) {
            return count("candidates", "max_influences to 16", self.candidates);
        }
        if self.smoothing_iterations > 64 {
            return count("smoothing_iterations", "0 to 64", self.smoothing_iterations);
        }
        let f = self.falloff;
        if !(f.is_finite() && f > 0.0 && f <= 16.0) {
            return scalar("falloff", "in (0, 16]", f64::from(f));
        }
        let s = self.smoothing;
        if !(s.is_finite() && (0.0..=1.0).contains(&s)) {
            return scalar("smoothing", "in [0, 1]", f64::from(s));
        }
        let l = self.leaf_length;
        if !(l.is_finite() && (0.0..=4.0).contains(&l)) {
            return scalar("leaf_length", "in [0, 4]", f64::from(l));
        }
        let w = self.weld_tolerance;
        if !(w.is_finite() && w > 0.0) {
            return scalar("weld_tolerance", "positive and finite", f64::from(w));
        }
        Ok(())
    }
}

impl Default for AutoWeightOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Distance from `p` to the segment `a`–`b` (a point when `a == b`).
fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// Automatic skin weights from bone segments: distance-based with
/// smoothing across the surface.
///
/// 1. Each joint owns the segments from itself to each of its children in
///    the rest pose (the bones it rotates); a joint without children owns a
///    segment from itself along its parent bone's direction,
///    [`leaf_length`](AutoWeightOptions::leaf_length) times that bone's
///    length (a point when 0).
/// 2. Each vertex takes the [`candidates`](AutoWeightOptions::candidates)
///    nearest joints by segment distance `d`, weighted `1 / dᵏ`
///    ([`falloff`](AutoWeightOptions::falloff) `k`; a vertex on a segment
///    belongs to it alone).
/// 3. The weights are smoothed across the surface by
///    [`smoothing_iterations`](AutoWeightOptions::smoothing_iterations)
///    Jacobi steps over the edge adjacency of the mesh's triangles, with
///    coincident positions welded first so that uv and normal seams do not
///    split the weights: `w ← (1 − λ) w + λ · mean(neighbours' w)`.
/// 4. Each vertex keeps its top
///    [`max_influences`](AutoWeightOptions::max_influences) weights,
///    normalised to sum to 1.
///
/// Time is `O(V · J)` for the distances plus `O(iterations · E · candidates)`
/// for the smoothing, both bounded by the validated options and by
/// [`Limits::max_vertices`].
///
/// # Errors
/// [`RigError::Parameter`] for options out of range;
/// [`RigError::ZeroLengthBone`] when a leaf needs its parent bone's
/// direction (`leaf_length > 0`) and that bone has zero length or the leaf
/// is a root; [`RigError::NotFinite`] for a non-finite vertex position;
/// [`RigError::Limit`] past [`Limits::max_vertices`].
pub fn auto_weights(
    mesh: &Mesh,
    skeleton: &Skeleton,
    options: &AutoWeightOptions,
) -> Result<SkinWeights, RigError> {
    options.validate()?;
    let n = mesh.positions.len();
    Limits::current().check_vertices("auto-weighted vertices", n as u64)?;
    for (v, p) in mesh.positions.iter().enumerate() {
        if !p.is_finite() {
            return Err(RigError::NotFinite {
                field: format!("mesh position {v}"),
                value: p.to_array().to_vec(),
            });
        }
    }
    // 1. Segments, each owned by a joint.
    let rest = skeleton.rest_matrices();
    let at = |j: usize| rest[j].w_axis.truncate();
    let joints = skeleton.len();
    let mut has_child = vec![false; joints];
    let mut segments: Vec<(u32, Vec3, Vec3)> = Vec::with_capacity(joints);
    for j in 0..joints {
        if let Some(p) = skeleton.parent(j) {
            has_child[p] = true;
            segments.push((p as u32, at(p), at(j)));
        }
    }
    for j in 0..joints {
        if has_child[j] {
            continue;
        }
        if options.leaf_length > 0.0 {
            let zero = || RigError::ZeroLengthBone { joint: skeleton.name(j).to_owned() };
            let p = skeleton.parent(j).ok_or_else(zero)?;
            let d = at(j) - at(p);
            if d.length() <= 1e-9 {
                return Err(zero());
            }
            segments.push((j as u32, at(j), at(j) + d * options.leaf_length));
        } else {
            segments.push((j as u32, at(j), at(j)));
        }
    }
    // Weld coincident positions.
    let inv = 1.0 / options.weld_tolerance;
    let mut weld_of = Vec::with_capacity(n);
    let mut welded_pos: Vec<Vec3> = Vec::new();
    let mut cells: std::collections::HashMap<[i64; 3], u32> =
        std::collections::HashMap::with_capacity(n);
    for p in &mesh.positions {
        let key = (*p * inv).round().to_array().map(|x| x as i64);
        let id = *cells.entry(key).or_insert_with(|| {
            welded_pos.push(*p);
            (welded_pos.len() - 1) as u32
        });
        weld_of.push(id);
    }
    let w = welded_pos.len();
    // 2. Nearest candidates by distance (per joint: its nearest segment).
    let c = options.candidates;
    let mut lists: Vec<Vec<(u32, f32)>> = Vec::with_capacity(w);
    let mut best: Vec<(f32, u32)> = Vec::with_capacity(joints);
    let mut per_joint = vec![f32::INFINITY; joints];
    for p in &welded_pos {
        per_joint.fill(f32::INFINITY);
        for &(j, a, b) in &segments {
            let d = segment_distance(*p, a, b);
            let slot = &mut per_joint[j as usize];
            if d < *slot {
                *slot = d;
            }
        }
        best.clear();
        best.extend(
            per_joint
                .iter()
                .enumerate()
                .filter(|(_, d)| d.is_finite())
                .map(|(j, &d)| (d, j as u32)),
        );
        best.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        best.truncate(c);
        let list: Vec<(u32, f32)> = if best[0].0 <= 1e-12 {
            vec![(best[0].1, 1.0)]
        } else {
            let raw: Vec<(u32, f32)> =
                best.iter().map(|&(d, j)| (j, d.powf(-options.falloff))).collect();
            let sum: f32 = raw.iter().map(|x| x.1).sum();
            if sum.is_finite() && sum > 0.0 {
                raw.into_iter().map(|(j, x)| (j, x / sum)).collect()
            } else {
                vec![(best[0].1, 1.0)]
            }
        };
        lists.push(list);
    }
    // 3. Jacobi smoothing over the welded edge adjacency.
    if options.smoothing_iterations > 0 && options.smoothing > 0.0 {
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); w];
        for t in mesh.triangles() {
            for k in 0..3 {
                let (Some(&a), Some(&b)) =
                    (weld_of.get(t[k] as usize), weld_of.get(t[(k + 1) % 3] as usize))
                else {
                    continue;
                };
                if a != b {
                    adj[a as usize].push(b);
                    adj[b as usize].push(a);
                }
            }
        }
        for a in &mut adj {
            a.sort_unstable();
            a.dedup();
        }
        let lambda = options.smoothing;
        let mut next: Vec<Vec<(u32, f32)>> = Vec::with_capacity(w);
        let mut acc: Vec<(u32, f32)> = Vec::new();
        for _ in 0..options.smoothing_iterations {
            next.clear();
            for (v, nbrs) in adj.iter().enumerate() {
                acc.clear();
                let mut add = |j: u32, x: f32| match acc.iter_mut().find(|e| e.0 == j) {
                    Some(e) => e.1 += x,
                    None => acc.push((j, x)),
                };
                if nbrs.is_empty() {
                    for &(j, x) in &lists[v] {
                        add(j, x);
                    }
                } else {
                    for &(j, x) in &lists[v] {
                        add(j, (1.0 - lambda) * x);
                    }
                    let share = lambda / nbrs.len() as f32;
                    for &u in nbrs {
                        for &(j, x) in &lists[u as usize] {
                            add(j, share * x);
                        }
                    }
                }
                acc.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
                acc.truncate(c);
                let sum: f32 = acc.iter().map(|e| e.1).sum();
                next.push(acc.iter().map(|&(j, x)| (j, x / sum)).collect());
            }
            std::mem::swap(&mut lists, &mut next);
        }
    }
    // 4. Top max_influences per vertex; SkinWeights::new normalises.
    let per_vertex: Vec<Vec<(u32, f32)>> = weld_of
        .iter()
        .map(|&id| {
            let mut l = lists[id as usize].clone();
            l.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
            l.truncate(options.max_influences);
            l
        })
        .collect();
    SkinWeights::new(&per_vertex, joints)
}
