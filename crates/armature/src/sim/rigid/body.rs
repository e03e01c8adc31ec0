//! Mass properties and one free rigid body.
//!
//! [`MassProperties`] holds a body's mass, its centre of mass and its inertia
//! tensor about that centre, in the body's own frame, with closed forms for
//! the limb shapes of a ragdoll (sphere, capsule, box), the mass properties
//! of a lathe ([`LatheMassProperties`]), the parallel-axis theorem
//! ([`MassProperties::inertia_about`], [`MassProperties::combine`]) and the
//! principal axes (a cyclic Jacobi eigen-solver in `f64`).
//!
//! [`RigidBody`] is one free body under uniform gravity. Its rotation is
//! stepped by the symmetric splitting of the free rigid body's Hamiltonian
//! into its three principal terms, each an exact rotation about a principal
//! axis (Dullweber, Leimkuhler and McLachlan 1997, "Symplectic splitting
//! methods for rigid body molecular dynamics"; Hairer–Lubich–Wanner,
//! "Geometric Numerical Integration", VII.5): the world angular momentum is
//! conserved exactly (to rounding) in the torque-free case, the method is
//! symplectic and of order 2, so the energy error stays bounded and scales
//! as `dt²`.

use crate::error::{ParameterError, SimError};
use crate::surface::lathe::LatheMassProperties;
use crate::validate;
use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::PI;

/// Relative tolerance of the symmetry and realisability checks of an
/// inertia tensor.
pub const INERTIA_TOLERANCE: f64 = 1e-9;

/// Mass, centre of mass and inertia tensor (about the centre, in the body's frame).
///
/// Units: kg, m, kg·m².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Mass, kg (finite, positive).
    pub mass: f64,
    /// Centre of mass in the body's frame, m.
    pub center: DVec3,
    /// Inertia tensor about the centre of mass, in the body's frame, kg·m²
    /// (symmetric, positive definite, principal moments obeying the
    /// triangle inequality).
    pub inertia: DMat3,
}

fn field_error(field: &str, expected: &'static str, value: String) -> SimError {
    SimError::Field { field: field.to_string(), expected, value }
}

fn vec_str(v: DVec3) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

/// `|d|² 1 − d dᵀ`: the parallel-axis term per unit mass.
fn parallel_axis(d: DVec3) -> DMat3 {
    DMat3::from_diagonal(DVec3::splat(d.length_squared())) - outer(d, d)
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

fn to_rows(m: DMat3) -> [[f64; 3]; 3] {
    // glam is column-major: m.col(j)[i] is row i, column j.
    let mut a = [[0.0; 3]; 3];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            *e = m.col(j)[i];
        }
    }
    a
}

/// Eigen-decomposition of a symmetric 3 × 3 matrix by the cyclic Jacobi
/// method (Golub & Van Loan, "Matrix Computations", 8.5; Numerical Recipes
/// 11.1): eigenvalues ascending, and the matrix whose columns are the unit
/// eigenvectors, right-handed (determinant +1).
pub fn symmetric_eigen(m: DMat3) -> (DVec3, DMat3) {
    let mut a = to_rows(m);
    // Symmetrise (the checks elsewhere bound the asymmetry).
    for i in 0..3 {
        for j in (i + 1)..3 {
            let s = 0.5 * (a[i][j] + a[j][i]);
            a[i][j] = s;
            a[j][i] = s;
        }
    }
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..64 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off == 0.0 || off <= 1e-36 * diag {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let apq = a[p][q];
            if apq == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
            let t = if theta.abs() > 1e150 {
                0.5 / theta
            } else {
                theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
            };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A ← Pᵀ A P with P the rotation in the (p, q) plane.
            for row in &mut a {
                let (x, y) = (row[p], row[q]);
                row[p] = c * x - s * y;
                row[q] = s * x + c * y;
            }
            for k in 0..3 {
                let (x, y) = (a[p][k], a[q][k]);
                a[p][k] = c * x - s * y;
                a[q][k] = s * x + c * y;
            }
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            for row in &mut v {
                let (x, y) = (row[p], row[q]);
                row[p] = c * x - s * y;
                row[q] = s * x + c * y;
            }
        }
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let values = DVec3::new(a[order[0]][order[0]], a[order[1]][order[1]], a[order[2]][order[2]]);
    let col = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]);
    let (c0, c1) = (col(order[0]), col(order[1]));
    let mut c2 = col(order[2]);
    if c0.cross(c1).dot(c2) < 0.0 {
        c2 = -c2;
    }
    (values, DMat3::from_cols(c0, c1, c2))
}

impl MassProperties {
    /// Checked mass properties.
    ///
    /// The stored inertia is the symmetric part of `inertia`.
    ///
    /// # Errors
    /// [`SimError::Field`] naming `"mass"` (not finite or not positive),
    /// `"center"` (not finite) or `"inertia"`: not finite, not symmetric
    /// to [`INERTIA_TOLERANCE`] of its largest entry (the value names the
    /// entries), not positive definite (the value names the smallest
    /// eigenvalue), or not physically realisable (principal moments
    /// breaking `I1 + I2 ≥ I3` by more than [`INERTIA_TOLERANCE`] relative).
    pub fn new(mass: f64, center: DVec3, inertia: DMat3) -> Result<Self, SimError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(field_error("mass", "positive and finite", mass.to_string()));
        }
        if !center.is_finite() {
            return Err(field_error("center", "finite", vec_str(center)));
        }
        let a = to_rows(inertia);
        if !inertia.is_finite() {
            return Err(field_error("inertia", "finite", format!("{a:?}")));
        }
        let scale = a.iter().flatten().fold(0.0_f64, |m, e| m.max(e.abs()));
        for i in 0..3 {
            for j in (i + 1)..3 {
                if (a[i][j] - a[j][i]).abs() > INERTIA_TOLERANCE * scale {
                    return Err(field_error(
                        "inertia",
                        "symmetric",
                        format!("I[{i}][{j}] = {} but I[{j}][{i}] = {}", a[i][j], a[j][i]),
                    ));
                }
            }
        }
        let sym = (inertia + inertia.transpose()) * 0.5;
        let (moments, _) = symmetric_eigen(sym);
        if !(moments.x > 0.0) {
            return Err(field_error(
                "inertia",
                "positive definite",
                format!("smallest eigenvalue {}", moments.x),
            ));
        }
        if moments.x + moments.y < moments.z * (1.0 - INERTIA_TOLERANCE) {
            return Err(field_error(
                "inertia",
                "physically realisable (principal moments with I1 + I2 >= I3)",
                format!("principal moments {}", vec_str(moments)),
            ));
        }
        Ok(Self { mass, center, inertia: sym })
    }

    /// A solid uniform sphere of `radius` (m) and `density` (kg/m³) centred
    /// at the origin: `m = 4/3 π r³ ρ`, `I = 2/5 m r²` about every axis.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a radius or density that is not positive
    /// and finite.
    pub fn sphere(radius: f64, density: f64) -> Result<Self, SimError> {
        let r = validate::positive("radius", radius)?;
        let rho = validate::positive("density", density)?;
        let m = 4.0 / 3.0 * PI * r.powi(3) * rho;
        Self::new(m, DVec3::ZERO, DMat3::from_diagonal(DVec3::splat(0.4 * m * r * r)))
    }

    /// A solid uniform capsule centred at the origin with its axis along
    /// local `+y`: a cylinder of `radius` and length `2·half_length` closed
    /// by two hemispheres.
    ///
    /// With `H = 2·half_length`, cylinder mass `m_c = π r² H ρ` and
    /// hemisphere mass `m_h = 2/3 π r³ ρ` (each):
    /// `I_y = m_c r²/2 + 2·(2/5 m_h r²)` and
    /// `I_x = I_z = m_c (H²/12 + r²/4) + 2 m_h (2r²/5 + H²/4 + 3Hr/8)`,
    /// the hemispheres' term being the parallel-axis theorem applied from
    /// their centres of mass, `3r/8` from their flat faces.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a radius or density that is not positive
    /// and finite, or a half-length that is negative or not finite (zero is
    /// a sphere).
    pub fn capsule(radius: f64, half_length: f64, density: f64) -> Result<Self, SimError> {
        let r = validate::positive("radius", radius)?;
        let h = validate::non_negative("half_length", half_length)?;
        let rho = validate::positive("density", density)?;
        let big_h = 2.0 * h;
        let mc = PI * r * r * big_h * rho;
        let mh = 2.0 / 3.0 * PI * r.powi(3) * rho;
        let iy = 0.5 * mc * r * r + 2.0 * (0.4 * mh * r * r);
        let ix = mc * (big_h * big_h / 12.0 + 0.25 * r * r)
            + 2.0 * mh * (0.4 * r * r + 0.25 * big_h * big_h + 0.375 * big_h * r);
        Self::new(mc + 2.0 * mh, DVec3::ZERO, DMat3::from_diagonal(DVec3::new(ix, iy, ix)))
    }

    /// A solid uniform box centred at the origin with the given half-extents
    /// (m) along local `x`, `y`, `z`: `m = 8abc ρ`,
    /// `I_x = m (b² + c²)/3` and cyclically.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a half-extent or density that is not
    /// positive and finite.
    pub fn cuboid(half_extents: DVec3, density: f64) -> Result<Self, SimError> {
        let a = validate::positive("half_extents.x", half_extents.x)?;
        let b = validate::positive("half_extents.y", half_extents.y)?;
        let c = validate::positive("half_extents.z", half_extents.z)?;
        let rho = validate::positive("density", density)?;
        let m = 8.0 * a * b * c * rho;
        let i = DVec3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 3.0);
        Self::new(m, DVec3::ZERO, DMat3::from_diagonal(i))
    }

    /// The mass properties of a lathe ([`crate::surface::lathe::Lathe::solid`]
    /// or [`crate::surface::lathe::Lathe::shell`]), in the lathe's frame, with
    /// `axis` the lathe's axis direction (any length; normalised):
    /// `I = I⊥ (1 − a aᵀ) + I∥ a aᵀ`.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for an axis that is zero or not finite;
    /// otherwise as [`MassProperties::new`].
    pub fn from_lathe(lathe: &LatheMassProperties, axis: DVec3) -> Result<Self, SimError> {
        let a = validate::direction("axis", axis)?;
        let aa = outer(a, a);
        let inertia =
            (DMat3::IDENTITY - aa) * lathe.inertia_perpendicular_com + aa * lathe.inertia_axis;
        Self::new(lathe.mass, lathe.center_of_mass, inertia)
    }

    /// The same shape with the mass scaled to `mass` (the inertia scales
    /// with it). A `mass` that is not positive and finite leaves `self`
    /// unchanged; [`MassProperties::try_with_mass`] reports it instead.
    #[must_use]
    pub fn with_mass(&self, mass: f64) -> Self {
        self.try_with_mass(mass).unwrap_or(*self)
    }

    /// The same shape with the mass scaled to `mass`.
    ///
    /// # Errors
    /// [`SimError::Field`] naming `"mass"` when it is not positive and finite.
    pub fn try_with_mass(&self, mass: f64) -> Result<Self, SimError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(field_error("mass", "positive and finite", mass.to_string()));
        }
        let k = mass / self.mass;
        Ok(Self { mass, center: self.center, inertia: self.inertia * k })
    }

    /// The same body expressed in a parent frame: the body frame is rotated
    /// by `rotation` (normalised) and moved by `translation`, so the centre
    /// becomes `R c + t` and the inertia `R I Rᵀ`. A rotation that cannot be
    /// normalised (zero, not finite) counts as the identity and a non-finite
    /// translation as zero; [`MassProperties::try_transformed`] reports them
    /// instead.
    #[must_use]
    pub fn transformed(&self, rotation: DQuat, translation: DVec3) -> Self {
        let q = unit_quat(rotation).unwrap_or(DQuat::IDENTITY);
        let t = if translation.is_finite() { translation } else { DVec3::ZERO };
        self.transform_unchecked(q, t)
    }

    /// As [`MassProperties::transformed`], reporting a bad rotation or
    /// translation.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `"rotation"` (zero or not finite) or
    /// `"translation"` (not finite).
    pub fn try_transformed(&self, rotation: DQuat, translation: DVec3) -> Result<Self, SimError> {
        let q = unit_quat(rotation).ok_or_else(|| {
            SimError::Parameter(ParameterError::Vector {
                name: "rotation",
                expected: "a finite non-zero quaternion",
                value: rotation.to_array().to_vec(),
            })
        })?;
        let t = validate::finite_vec("translation", translation)?;
        Ok(self.transform_unchecked(q, t))
    }

    fn transform_unchecked(&self, q: DQuat, t: DVec3) -> Self {
        let r = DMat3::from_quat(q);
        let inertia = r * self.inertia * r.transpose();
        Self { mass: self.mass, center: r * self.center + t, inertia: symmetrised(inertia) }
    }

    /// The union of rigidly attached parts (all in one frame): masses add,
    /// the centre is the mass-weighted mean and the inertias add with the
    /// parallel-axis theorem `I_i + m_i (|d_i|² 1 − d_i d_iᵀ)`,
    /// `d_i = c_i − c`.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `"parts"` for an empty slice; as
    /// [`MassProperties::new`] should the sum be invalid (parts built with
    /// public fields out of range).
    pub fn combine(parts: &[Self]) -> Result<Self, SimError> {
        if parts.is_empty() {
            return Err(SimError::Parameter(ParameterError::Count {
                name: "parts",
                expected: "at least 1",
                value: 0,
            }));
        }
        let mass: f64 = parts.iter().map(|p| p.mass).sum();
        let center = parts.iter().fold(DVec3::ZERO, |s, p| s + p.center * p.mass) / mass;
        let inertia = parts
            .iter()
            .fold(DMat3::ZERO, |s, p| s + p.inertia + parallel_axis(p.center - center) * p.mass);
        Self::new(mass, center, symmetrised(inertia))
    }

    /// The inertia tensor about `point` (body frame), by the parallel-axis
    /// theorem: `I + m (|d|² 1 − d dᵀ)`, `d = center − point`.
    #[must_use]
    pub fn inertia_about(&self, point: DVec3) -> DMat3 {
        self.inertia + parallel_axis(self.center - point) * self.mass
    }

    /// Principal moments, ascending, and the rotation whose matrix columns
    /// are the principal axes (body frame): `I = R diag(moments) Rᵀ`.
    #[must_use]
    pub fn principal(&self) -> (DVec3, DQuat) {
        let (moments, axes) = symmetric_eigen(self.inertia);
        (moments, DQuat::from_mat3(&axes).normalize())
    }
}

fn symmetrised(m: DMat3) -> DMat3 {
    (m + m.transpose()) * 0.5
}

fn unit_quat(q: DQuat) -> Option<DQuat> {
    let len = q.length();
    (q.is_finite() && len > 0.0 && len.is_finite()).then(|| q / len)
}

/// One free rigid body.
///
/// `position` is the world position of the centre of mass; `rotation` maps
/// the body frame of [`MassProperties`] to the world (the body frame's
/// origin sits at `position − rotation · mass.center`); `velocity` and
/// `angular_velocity` are in the world frame (m/s, rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// Mass properties in the body frame.
    pub mass: MassProperties,
    /// World position of the centre of mass, m.
    pub position: DVec3,
    /// Body-to-world rotation (unit).
    pub rotation: DQuat,
    /// Velocity of the centre of mass, world, m/s.
    pub velocity: DVec3,
    /// Angular velocity, world, rad/s.
    pub angular_velocity: DVec3,
}

impl RigidBody {
    /// A body at rest with its centre of mass at `position` and orientation
    /// `rotation` (normalised).
    ///
    /// # Errors
    /// As [`MassProperties::new`] for the mass properties (re-checked);
    /// [`SimError::Field`] naming `"position"` (not finite) or `"rotation"`
    /// (zero or not finite).
    pub fn new(mass: MassProperties, position: DVec3, rotation: DQuat) -> Result<Self, SimError> {
        let mass = MassProperties::new(mass.mass, mass.center, mass.inertia)?;
        if !position.is_finite() {
            return Err(field_error("position", "finite", vec_str(position)));
        }
        let rotation = unit_quat(rotation).ok_or_else(|| {
            field_error("rotation", "a finite non-zero quaternion", format!("{rotation:?}"))
        })?;
        Ok(Self { mass, position, rotation, velocity: DVec3::ZERO, angular_velocity: DVec3::ZERO })
    }

    /// The world inertia tensor about the centre of mass, `R I Rᵀ`.
    #[must_use]
    pub fn world_inertia(&self) -> DMat3 {
        let r = DMat3::from_quat(self.rotation);
        r * self.mass.inertia * r.transpose()
    }

    fn check_state(&self) -> Result<(), SimError> {
        MassProperties::new(self.mass.mass, self.mass.center, self.mass.inertia)?;
        let checks = [
            ("position", self.position),
            ("velocity", self.velocity),
            ("angular_velocity", self.angular_velocity),
        ];
        for (name, v) in checks {
            if !v.is_finite() {
                return Err(field_error(name, "finite", vec_str(v)));
            }
        }
        if unit_quat(self.rotation).is_none() {
            return Err(field_error(
                "rotation",
                "a finite non-zero quaternion",
                format!("{:?}", self.rotation),
            ));
        }
        Ok(())
    }

    /// One step of `dt` seconds under uniform `gravity` (m/s²).
    ///
    /// Translation: symplectic Euler, `v += g dt; x += v dt`, so the centre
    /// accelerates at exactly `g`. Rotation: the world angular momentum
    /// `L = R I Rᵀ ω` is carried through the symmetric splitting
    /// `1(dt/2) 2(dt/2) 3(dt) 2(dt/2) 1(dt/2)` of the free rigid body's
    /// Hamiltonian `Σ Π_k²/(2 I_k)` (body-frame momentum `Π`, principal
    /// moments ascending); each sub-flow is an exact rotation of the body
    /// about one principal axis, which turns `Π` back by the same angle, so
    /// `L = R Π` is unchanged to rounding, the quaternion stays unit (it is
    /// renormalised) and the kinetic energy error is `O(dt²)` and bounded
    /// (the method is symplectic and time-reversible; Dullweber, Leimkuhler
    /// and McLachlan 1997). `ω` is then `I_world⁻¹ L`.
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a bad `dt`; [`SimError::Parameter`] naming
    /// `"gravity"` when not finite; [`SimError::Field`] for non-finite
    /// state (before or after the step: the body is then left unchanged).
    pub fn step(&mut self, dt: f64, gravity: DVec3) -> Result<(), SimError> {
        let dt = super::check_step(dt)?;
        validate::finite_vec("gravity", gravity)?;
        self.check_state()?;
        let velocity = self.velocity + gravity * dt;
        let position = self.position + velocity * dt;

        let rotation = unit_quat(self.rotation).unwrap_or(DQuat::IDENTITY);
        let (moments, axes) = self.mass.principal();
        // World-from-principal rotation and the body-frame momentum.
        let mut q = (rotation * axes).normalize();
        let world_l = {
            let r = DMat3::from_quat(rotation);
            r * self.mass.inertia * r.transpose() * self.angular_velocity
        };
        let mut pi = q.inverse() * world_l;
        let half = 0.5 * dt;
        for (k, tau) in [(0, half), (1, half), (2, dt), (1, half), (0, half)] {
            let axis = DVec3::AXES[k];
            let phi = pi[k] / moments[k] * tau;
            q = (q * DQuat::from_axis_angle(axis, phi)).normalize();
            pi = DQuat::from_axis_angle(axis, -phi) * pi;
        }
        let new_rotation = (q * axes.inverse()).normalize();
        let angular_velocity = q * (pi / moments);
        let next =
            Self { mass: self.mass, position, rotation: new_rotation, velocity, angular_velocity };
        next.check_state()?;
        *self = next;
        Ok(())
    }

    /// World position of the centre of mass, m.
    #[must_use]
    pub fn center_of_mass(&self) -> DVec3 {
        self.position
    }

    /// Linear momentum `m v`, kg·m/s.
    #[must_use]
    pub fn linear_momentum(&self) -> DVec3 {
        self.velocity * self.mass.mass
    }

    /// Angular momentum about the world point `about`: the spin
    /// `R I Rᵀ ω` plus `(x − about) × m v`, kg·m²/s.
    #[must_use]
    pub fn angular_momentum(&self, about: DVec3) -> DVec3 {
        self.world_inertia() * self.angular_velocity
            + (self.position - about).cross(self.linear_momentum())
    }

    /// Kinetic energy `½ m |v|² + ½ ωᵀ I_world ω`, J.
    #[must_use]
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass.mass * self.velocity.length_squared()
            + 0.5 * self.angular_velocity.dot(self.world_inertia() * self.angular_velocity)
    }
}

#[cfg(test)]
#[path = "body_tests.rs"]
mod tests;
