//! Skin: a lattice held to an underlying surface by zero-length springs.
//!
//! Chapter 21 ("Modeling Techniques") of the game-mathematics book makes
//! skin from a particle lattice whose particles are tied by zero-length
//! springs (dashpots) to their rest points on an underlying surface: the
//! surface moves (a muscle flexes, a body turns), the springs drag the skin
//! along, and the skin's own springs smooth the motion. Here each particle
//! has an [`ConstraintKind::Attach`](super::ConstraintKind::Attach)
//! constraint of rest length 0 to its target `S(u, v)`, with one
//! compliance; the targets move with [`Skin::update_targets`] (a new or
//! deformed surface) or [`Skin::transform_targets`] (a rigid or affine
//! motion). Pushed off the surface and let go, the skin slides back.

use super::cloth::{lattice, Cloth, ClothOptions, Fabric, Mass};
use super::solver::{ForceField, Solver, SolverOptions, StepReport};
use crate::error::SimError;
use crate::mesh::Mesh;
use crate::surface::Surface;
use glam::{Affine3A, DVec3, Vec3};

/// How to build a [`Skin`]. Build from [`SkinOptions::DEFAULT`] with the
/// `with_*` methods.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SkinOptions {
    /// Particles along u (≥ 2); default 24.
    pub nu: usize,
    /// Particles along v (≥ 2); default 24.
    pub nv: usize,
    /// The skin's own springs; default [`Fabric::RUBBER`].
    pub fabric: Fabric,
    /// The mass; default 1 kg/m².
    pub mass: Mass,
    /// Compliance of each zero-length spring to the surface (m/N, ≥ 0);
    /// default 1e-3 (a 1 kN/m spring).
    pub attach_compliance: f32,
    /// The solver's settings; default [`SolverOptions::DEFAULT`] with
    /// damping 2/s, so that a released skin settles.
    pub solver: SolverOptions,
}

impl SkinOptions {
    /// The defaults; see each field.
    pub const DEFAULT: Self = Self {
        nu: 24,
        nv: 24,
        fabric: Fabric::RUBBER,
        mass: Mass::Density(1.0),
        attach_compliance: 1e-3,
        solver: SolverOptions::DEFAULT.with_damping(2.0),
    };

    /// With a `nu × nv` grid.
    #[must_use]
    pub const fn with_grid(mut self, nu: usize, nv: usize) -> Self {
        self.nu = nu;
        self.nv = nv;
        self
    }

    /// With this fabric.
    #[must_use]
    pub const fn with_fabric(mut self, fabric: Fabric) -> Self {
        self.fabric = fabric;
        self
    }

    /// With this mass.
    #[must_use]
    pub const fn with_mass(mut self, mass: Mass) -> Self {
        self.mass = mass;
        self
    }

    /// With this spring compliance (m/N).
    #[must_use]
    pub const fn with_attach_compliance(mut self, compliance: f32) -> Self {
        self.attach_compliance = compliance;
        self
    }

    /// With these solver settings.
    #[must_use]
    pub const fn with_solver(mut self, solver: SolverOptions) -> Self {
        self.solver = solver;
        self
    }
}

impl Default for SkinOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Skin on a surface. See the [module docs](self).
///
/// ```
/// use armature::sim::{Skin, SkinOptions};
/// use armature::surface::sphere;
/// use glam::{Affine3A, DVec3, Vec3};
/// let ball = sphere(DVec3::ZERO, DVec3::Z, 1.0)?;
/// let options = SkinOptions::DEFAULT.with_grid(12, 12).with_solver(
///     SkinOptions::DEFAULT.solver.with_gravity(Vec3::ZERO));
/// let mut skin = Skin::from_surface(&ball, &options)?;
/// skin.transform_targets(&Affine3A::from_translation(Vec3::X * 0.1));
/// for _ in 0..360 {
///     skin.step(1.0 / 60.0)?;
/// }
/// assert!(skin.max_distance_to_targets() < 5e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Skin {
    cloth: Cloth,
    us: Vec<f64>,
    vs: Vec<f64>,
    rest_targets: Vec<Vec3>,
    targets: Vec<Vec3>,
    samples: Vec<DVec3>,
}

impl Skin {
    /// A skin over `surface`, each particle at rest on its target.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a negative or non-finite
    /// `attach_compliance`, and [`Cloth::from_surface`]'s errors.
    pub fn from_surface(
        surface: &(impl Surface + ?Sized),
        options: &SkinOptions,
    ) -> Result<Self, SimError> {
        let c = options.attach_compliance;
        crate::validate::non_negative("attach_compliance", c.into())?;
        let lattice = lattice(surface, options.nu, options.nv, &options.fabric, options.mass)?;
        let (us, vs) = (lattice.us.clone(), lattice.vs.clone());
        let rest_targets = lattice.positions.clone();
        let cloth_options = ClothOptions::DEFAULT
            .with_grid(options.nu, options.nv)
            .with_fabric(options.fabric)
            .with_mass(options.mass)
            .with_solver(options.solver);
        let cloth = Cloth::from_lattice(lattice, &cloth_options, Some(c))?;
        let targets = rest_targets.clone();
        Ok(Self { cloth, us, vs, rest_targets, targets, samples: Vec::new() })
    }

    /// Move the targets to `surface` at the same parameters (a deformed or
    /// moved copy of the surface the skin was built on).
    ///
    /// # Errors
    /// [`SimError::NotFinite`] for a non-finite point; the targets are
    /// unchanged then.
    pub fn update_targets(&mut self, surface: &(impl Surface + ?Sized)) -> Result<(), SimError> {
        surface.sample_points_grid(&self.us, &self.vs, &mut self.samples);
        if self.samples.len() != self.targets.len() {
            return Err(SimError::Count {
                field: "surface samples",
                expected: self.targets.len(),
                got: self.samples.len(),
            });
        }
        for (k, p) in self.samples.iter().enumerate() {
            let q = p.as_vec3();
            if !q.is_finite() {
                return Err(SimError::NotFinite {
                    field: "surface point",
                    index: k,
                    value: q.to_array(),
                });
            }
        }
        for (t, p) in self.targets.iter_mut().zip(&self.samples) {
            *t = p.as_vec3();
        }
        self.cloth.solver_mut().set_targets(&self.targets)
    }

    /// Move the targets to `transform` applied to the rest surface's points.
    /// A transform with non-finite entries leaves them unchanged.
    pub fn transform_targets(&mut self, transform: &Affine3A) {
        for (t, r) in self.targets.iter_mut().zip(&self.rest_targets) {
            *t = transform.transform_point3(*r);
        }
        if self.cloth.solver_mut().set_targets(&self.targets).is_err() {
            self.targets.copy_from_slice(self.cloth.solver().targets());
        }
    }

    /// The largest distance from a particle to its target (m).
    #[must_use]
    pub fn max_distance_to_targets(&self) -> f32 {
        let s = self.cloth.solver();
        s.particles()
            .positions()
            .iter()
            .zip(s.targets())
            .map(|(x, t)| x.distance(*t))
            .fold(0.0, f32::max)
    }

    /// The lattice (grid, pins, solver, triangles).
    #[must_use]
    pub fn cloth(&self) -> &Cloth {
        &self.cloth
    }

    /// The lattice, mutably.
    pub fn cloth_mut(&mut self) -> &mut Cloth {
        &mut self.cloth
    }

    /// The solver.
    #[must_use]
    pub fn solver(&self) -> &Solver {
        self.cloth.solver()
    }

    /// Advance by `dt` seconds.
    ///
    /// # Errors
    /// [`Solver::step`]'s errors.
    pub fn step(&mut self, dt: f32) -> Result<StepReport, SimError> {
        self.cloth.step(dt)
    }

    /// Advance by `dt` seconds under `fields`.
    ///
    /// # Errors
    /// [`Solver::step_with`]'s errors.
    pub fn step_with(
        &mut self,
        dt: f32,
        fields: &mut [&mut dyn ForceField],
    ) -> Result<StepReport, SimError> {
        self.cloth.step_with(dt, fields)
    }

    /// Write the skin into `mesh` ([`Cloth::write_mesh`]).
    pub fn write_mesh(&self, mesh: &mut Mesh) {
        self.cloth.write_mesh(mesh);
    }
}
