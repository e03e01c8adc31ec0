//! Dual-quaternion skinning (Kavan, Collins, Žára and O'Sullivan,
//! "Geometric Skinning with Approximate Dual Quaternion Blending", ACM
//! Transactions on Graphics 27(4), 2008; first as "Skinning with Dual
//! Quaternions", I3D 2007).
//!
//! Each joint's rigid motion is a unit dual quaternion `q̂ = q_r + ε q_d`,
//! `q_d = ½ (t, 0) q_r`. A vertex blends its joints' dual quaternions
//! linearly (after flipping each to the hemisphere of its first
//! influence's real part, since `q̂` and `−q̂` are the same motion) and
//! normalises the result, which is again a rigid motion: unlike linear
//! blend skinning, a twisted joint does not collapse the skin.
//!
//! Scale: a palette matrix is split as `P = T · R · S` with `R` a rotation
//! (glam's scale/rotation/translation decomposition) and `S = Rᵀ · P₃ₓ₃`
//! its remaining 3×3 (scale and shear, exact: `T · R · S = P`). When some
//! joint used has `S ≠ I`, the vertex is first carried by the linearly
//! blended `Σ wᵢ Sᵢ` (normals by its cofactor matrix), then by the blended
//! dual quaternion: the two-phase "DQS with scale" of Kavan et al. 2008
//! §4.3. Without scale (the usual case) the first phase is skipped.

use super::skin::{check_skin_inputs, cofactor_normal, prepare_output, SkinWeights};
use crate::error::RigError;
use crate::mesh::Mesh;
use glam::{Mat3, Mat4, Quat, Vec3, Vec4};

/// A unit dual quaternion `real + ε dual`: a rotation `real` followed by a
/// translation `t`, with `dual = ½ (t, 0) · real`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualQuat {
    /// The rotation (x, y, z, w).
    pub real: Quat,
    /// Half the translation times the rotation.
    pub dual: Quat,
}

impl DualQuat {
    /// The identity motion.
    pub const IDENTITY: DualQuat =
        DualQuat { real: Quat::IDENTITY, dual: Quat::from_xyzw(0.0, 0.0, 0.0, 0.0) };

    /// The rigid motion `x ↦ rotation · x + translation`.
    #[must_use]
    pub fn from_rotation_translation(rotation: Quat, translation: Vec3) -> Self {
        let t = Quat::from_xyzw(translation.x, translation.y, translation.z, 0.0);
        let dual = t * rotation;
        Self { real: rotation, dual: Quat::from_vec4(Vec4::from(dual) * 0.5) }
    }

    /// The translation it applies after the rotation: `2 · dual · real*`.
    #[must_use]
    pub fn translation(&self) -> Vec3 {
        let t = self.dual * self.real.conjugate();
        Vec3::new(t.x, t.y, t.z) * 2.0
    }

    /// Carry a point.
    #[must_use]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        transform_point(Vec4::from(self.real), Vec4::from(self.dual), p)
    }
}

/// `p` carried by the unit dual quaternion `(r, d)` (as `Vec4`s, x y z w):
/// `p + 2 r⃗ × (r⃗ × p + r_w p) + 2 (r_w d⃗ − d_w r⃗ + r⃗ × d⃗)`.
#[inline]
fn transform_point(r: Vec4, d: Vec4, p: Vec3) -> Vec3 {
    let rv = r.truncate();
    let dv = d.truncate();
    let rotated = p + 2.0 * rv.cross(rv.cross(p) + r.w * p);
    rotated + 2.0 * (r.w * dv - d.w * rv + rv.cross(dv))
}

/// `n` rotated by the unit quaternion `r` (x y z w).
#[inline]
fn rotate(r: Vec4, n: Vec3) -> Vec3 {
    let rv = r.truncate();
    n + 2.0 * rv.cross(rv.cross(n) + r.w * n)
}

/// One joint of the palette, decomposed once per call.
#[derive(Debug, Clone, Copy)]
struct JointDq {
    real: Vec4,
    dual: Vec4,
    /// `S = Rᵀ · P₃ₓ₃` by columns.
    scale: [Vec3; 3],
}

fn decompose(p: &Mat4) -> (JointDq, bool) {
    let (_, rotation, translation) = p.to_scale_rotation_translation();
    let rotation = rotation.normalize();
    let rt = Mat3::from_quat(rotation).transpose();
    let s = rt * Mat3::from_mat4(*p);
    let scaled = (s - Mat3::IDENTITY).to_cols_array().iter().any(|x| x.abs() > 1e-6);
    let dq = DualQuat::from_rotation_translation(rotation, translation);
    (
        JointDq {
            real: Vec4::from(dq.real),
            dual: Vec4::from(dq.dual),
            scale: [s.x_axis, s.y_axis, s.z_axis],
        },
        scaled,
    )
}

/// Dual-quaternion skinning (Kavan, Collins, Žára and O'Sullivan 2008) of
/// positions and normals (and tangents when the mesh has them), any number
/// of influences per vertex. Same inputs, output and buffer reuse as
/// [`super::skin_lbs`]; normals come out unit length.
///
/// Each vertex blends its joints' unit dual quaternions, each flipped to
/// the hemisphere of the first (largest) influence's real part
/// (antipodality), divides by the real part's length and applies the
/// result to the position (and its rotation to the normal).
///
/// Scale: each palette matrix is split as `P = T · R · S`, `R` a rotation
/// and `S = Rᵀ · P₃ₓ₃` the rest (scale and shear, exactly). When a joint
/// used has `S ≠ I`, the vertex is first carried by the blended `Σ wᵢ Sᵢ`
/// (its normal by that matrix's cofactor), then by the blended dual
/// quaternion: the two-phase "DQS with scale" of Kavan et al. 2008. With
/// one influence this is `P` exactly.
///
/// The per-joint dual quaternions are computed once per call (one small
/// allocation of `palette.len()` entries); the per-vertex loop allocates
/// nothing.
///
/// # Errors
/// As [`super::skin_lbs`].
pub fn skin_dqs(
    rest: &Mesh,
    weights: &SkinWeights,
    palette: &[Mat4],
    out: &mut Mesh,
) -> Result<(), RigError> {
    check_skin_inputs(rest, weights, palette)?;
    prepare_output(rest, out);
    let mut any_scale = false;
    let joints: Vec<JointDq> = palette[..weights.joints_used()]
        .iter()
        .map(|m| {
            let (j, scaled) = decompose(m);
            any_scale |= scaled;
            j
        })
        .collect();
    let has_normals = !rest.normals.is_empty();
    let has_tangents = !rest.tangents.is_empty();
    for v in 0..rest.positions.len() {
        let inf = weights.influences(v);
        let Some(first) = inf.first() else { continue };
        let pivot = joints[first.joint as usize].real;
        let (mut r, mut d) = (Vec4::ZERO, Vec4::ZERO);
        for i in inf {
            let j = &joints[i.joint as usize];
            let w = if j.real.dot(pivot) < 0.0 { -i.weight } else { i.weight };
            r += j.real * w;
            d += j.dual * w;
        }
        // |r| ≥ the first weight > 0: every term lies in the pivot's hemisphere.
        let inv = 1.0 / r.length();
        let (r, d) = (r * inv, d * inv);
        // The dual part's component along `r` would make the blend
        // non-unit, but it drops out of the translation `2 (d · r*)⃗`, so
        // dividing both parts by |r| is the whole normalisation.
        let mut p = rest.positions[v];
        let mut n = if has_normals { rest.normals[v] } else { Vec3::ZERO };
        let mut t = if has_tangents { rest.tangents[v].truncate() } else { Vec3::ZERO };
        if any_scale {
            let (mut a, mut b, mut c) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
            for i in inf {
                let s = &joints[i.joint as usize].scale;
                a += s[0] * i.weight;
                b += s[1] * i.weight;
                c += s[2] * i.weight;
            }
            p = a * p.x + b * p.y + c * p.z;
            if has_normals {
                n = cofactor_normal(a, b, c, n);
            }
            if has_tangents {
                t = a * t.x + b * t.y + c * t.z;
            }
        }
        out.positions[v] = transform_point(r, d, p);
        if has_normals {
            out.normals[v] = rotate(r, n).normalize_or_zero();
        }
        if has_tangents {
            out.tangents[v] = rotate(r, t).normalize_or_zero().extend(rest.tangents[v].w);
        }
    }
    Ok(())
}
