//! The XPBD solver: substeps, coloured Gauss–Seidel projection of
//! compliant distance constraints, damping that cannot add energy, and
//! external forces.
//!
//! Each [`Solver::step`] of length `dt` takes `n` substeps of `h = dt / n`
//! (Macklin et al. 2019, "Small Steps in Physics Simulation": many substeps
//! of one iteration each converge faster than many iterations of one step).
//! A substep
//!
//! 1. evaluates the external force fields ([`ForceField`]: drag handles,
//!    wind) at the substep's start,
//! 2. predicts `v += h·(g + w·f)`, `x += h·v` for every free particle and
//!    moves pinned particles along their kinematic paths
//!    ([`Solver::move_pinned`]),
//! 3. projects every constraint once, colour by colour
//!    ([`colour`](super::colour)), with the XPBD update (Macklin, Müller and
//!    Chentanez 2016, "XPBD: Position-Based Simulation of Compliant
//!    Constrained Dynamics", eq. 18 with λ reset to 0 each substep):
//!    `Δλ = −(C + γ ∇C·(x − x₀)) / ((1 + γ) Σ wᵢ|∇Cᵢ|² + α̃)`,
//!    `α̃ = α / h²`, `γ = α β / h`, so that a compliance `α` means the same
//!    stiffness whatever the step and substep count,
//! 4. sets `v = (x − x₀) / h · e^{−k h}`: the exponential decay is exact for
//!    `dv/dt = −k v`, and a factor in `(0, 1]` can only remove kinetic
//!    energy.
//!
//! The solver is built once from validated particles and constraints
//! ([`Solver::new`]); the step then allocates nothing (the force and scratch
//! buffers are sized at construction) and never panics or makes NaN from a
//! valid state.

use super::collider::{resolve_all, Collider, RigidTransform};
use super::colour::{greedy_colouring, NONE};
use super::constraint::{Constraint, ConstraintKind, Constraints};
use super::particles::Particles;
use super::self_collision::SelfCollision;
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use crate::validate::{non_negative, positive};
use glam::Vec3;
use wide::f32x8;

/// The longest time step [`Solver::step`] accepts, in seconds. Longer steps
/// are refused ([`SimError::TimeStep`]): a quarter of a second is already
/// many frames of an interactive program, and a caller stepping further
/// calls `step` in a loop.
pub const MAX_TIME_STEP: f32 = 0.25;

/// Colours of at least this many constraints are projected in parallel
/// when [`SolverOptions::parallel`] is set (feature `rayon`).
pub const PARALLEL_MIN_COLOUR: usize = 2048;

/// The order in which the solver projects the kinds of constraint in each
/// substep. In Gauss–Seidel the constraints projected last are met most
/// closely at the end of the substep, so the soft families (attachments,
/// bending, bias) go first and the threads that must not stretch (warp,
/// weft, links) last; tethers go before them and bound the long-range
/// stretch the local links then refine.
pub const PROJECTION_ORDER: [ConstraintKind; 7] = [
    ConstraintKind::Attach,
    ConstraintKind::Bend,
    ConstraintKind::Bias,
    ConstraintKind::Tether,
    ConstraintKind::Stretch,
    ConstraintKind::Weft,
    ConstraintKind::Warp,
];

/// The settings of a [`Solver`]. Build from [`SolverOptions::DEFAULT`] with
/// the `with_*` methods.
///
/// ```
/// use armature::sim::SolverOptions;
/// use glam::Vec3;
/// let o = SolverOptions::DEFAULT.with_gravity(Vec3::ZERO).with_substeps(8).with_damping(0.5);
/// assert_eq!(o.substeps, 8);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SolverOptions {
    /// Acceleration of gravity (m/s²); default `(0, −9.81, 0)`.
    pub gravity: Vec3,
    /// The least number of substeps per step, at least 1; default 16 (the
    /// setting at which a 64 × 64 cotton cloth stepped at 60 Hz stretches
    /// its warp and weft by at most 5 %).
    pub substeps: u32,
    /// The longest substep (s), positive and at most [`MAX_TIME_STEP`];
    /// default 1/240 s. A step longer than `substeps · max_substep` takes
    /// more substeps, up to [`Limits::max_substeps`].
    pub max_substep: f32,
    /// Velocity damping rate `k` (1/s, ≥ 0): velocities decay as `e^{−k t}`;
    /// default 0.
    pub damping: f32,
    /// XPBD constraint damping `β` (s, ≥ 0): damps motion along each
    /// compliant constraint only (rigid constraints, `α = 0`, are not
    /// affected); default 0.
    pub constraint_damping: f32,
    /// Speeds are clamped to this (m/s, positive); default 1 000 m/s, far
    /// above what cloth or hair reaches, so that a hostile force field cannot
    /// send particles to infinity.
    pub max_speed: f32,
    /// The particles' radius against colliders (m, ≥ 0): each substep leaves
    /// every free particle at least this far from every collider
    /// ([`Solver::set_colliders`]); default 5 mm.
    pub collision_thickness: f32,
    /// Project large colours in parallel (feature `rayon`; without it the
    /// flag is ignored); default off: below about 10⁵ constraints the
    /// threads cost more than they save. The results are the same either way.
    pub parallel: bool,
}

impl SolverOptions {
    /// The defaults; see each field.
    pub const DEFAULT: Self = Self {
        gravity: Vec3::new(0.0, -9.81, 0.0),
        substeps: 16,
        max_substep: 1.0 / 240.0,
        damping: 0.0,
        constraint_damping: 0.0,
        max_speed: 1000.0,
        collision_thickness: 0.005,
        parallel: false,
    };

    /// With this gravity (m/s²).
    #[must_use]
    pub const fn with_gravity(mut self, gravity: Vec3) -> Self {
        self.gravity = gravity;
        self
    }

    /// With at least this many substeps per step.
    #[must_use]
    pub const fn with_substeps(mut self, substeps: u32) -> Self {
        self.substeps = substeps;
        self
    }

    /// With this longest substep (s).
    #[must_use]
    pub const fn with_max_substep(mut self, max_substep: f32) -> Self {
        self.max_substep = max_substep;
        self
    }

    /// With this velocity damping rate (1/s).
    #[must_use]
    pub const fn with_damping(mut self, damping: f32) -> Self {
        self.damping = damping;
        self
    }

    /// With this XPBD constraint damping β (s).
    #[must_use]
    pub const fn with_constraint_damping(mut self, beta: f32) -> Self {
        self.constraint_damping = beta;
        self
    }

    /// With this speed clamp (m/s).
    #[must_use]
    pub const fn with_max_speed(mut self, max_speed: f32) -> Self {
        self.max_speed = max_speed;
        self
    }

    /// With this collision thickness (m).
    #[must_use]
    pub const fn with_collision_thickness(mut self, thickness: f32) -> Self {
        self.collision_thickness = thickness;
        self
    }

    /// Parallel projection of large colours on or off.
    #[must_use]
    pub const fn with_parallel(mut self, parallel: bool) -> Self {
        self.parallel = parallel;
        self
    }

    /// Check every field.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming the field (`"gravity"`, `"substeps"`,
    /// `"max_substep"`, `"damping"`, `"constraint_damping"`, `"max_speed"`,
    /// `"collision_thickness"`)
    /// and [`SimError::Limit`] for more substeps than
    /// [`Limits::max_substeps`].
    pub fn validate(&self) -> Result<(), SimError> {
        if !self.gravity.is_finite() {
            let value = self.gravity.as_dvec3().to_array().to_vec();
            return Err(
                ParameterError::Vector { name: "gravity", expected: "finite", value }.into()
            );
        }
        if self.substeps == 0 {
            return Err(ParameterError::Count {
                name: "substeps",
                expected: "at least 1",
                value: 0,
            }
            .into());
        }
        let max = Limits::current().max_substeps;
        Limits::check("max_substeps", "substeps", self.substeps.into(), max as u64)?;
        let scalar = |name, expected, value: f32| -> Result<(), SimError> {
            Err(ParameterError::Scalar { name, expected, value: value.into() }.into())
        };
        if !(self.max_substep > 0.0 && self.max_substep <= MAX_TIME_STEP) {
            return scalar("max_substep", "positive and at most 0.25 s", self.max_substep);
        }
        non_negative("damping", self.damping.into())?;
        non_negative("constraint_damping", self.constraint_damping.into())?;
        positive("max_speed", self.max_speed.into())?;
        non_negative("collision_thickness", self.collision_thickness.into())?;
        Ok(())
    }
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What a force field sees at the start of a substep.
#[derive(Debug, Clone, Copy)]
pub struct ForceState<'a> {
    /// Simulated time at the substep's start (s).
    pub time: f64,
    /// The substep's length (s).
    pub substep: f32,
    /// Positions (m).
    pub positions: &'a [Vec3],
    /// Velocities (m/s).
    pub velocities: &'a [Vec3],
    /// Inverse masses (1/kg; 0 = pinned).
    pub inv_mass: &'a [f32],
}

/// An external force on the particles, evaluated at the start of every
/// substep ([`DragHandle`](super::DragHandle), [`Wind`](super::Wind), or a
/// caller's own).
pub trait ForceField {
    /// Add this field's forces (N) to `forces` (one per particle, as long as
    /// `state.positions`). Non-finite forces are ignored by the solver.
    fn accumulate(&mut self, state: &ForceState<'_>, forces: &mut [Vec3]);
}

/// The energy of the particle system (J), summed in `f64`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// `Σ ½ m |v|²` over free particles.
    pub kinetic: f64,
    /// `−Σ m g·x` over free particles (zero at the origin).
    pub gravitational: f64,
    /// The elastic energy of the constraints with `α > 0`: `Σ ½ α |f|²`,
    /// `f = λ / h²` the force each constraint applied in the last substep
    /// (its multiplier λ over the substep length squared), which is
    /// `Σ C² / (2α)` where the substep's projection converged (`C = −α f`).
    /// The force form is the one to watch for near-rigid fabrics: their
    /// small residual violations, divided by a tiny α, would count as
    /// joules that are not there. Before the first step (and after a
    /// recolouring, [`Solver::set_mass`]) it is `Σ C² / (2α)` of the
    /// positions; a tether counts only when stretched.
    pub elastic: f64,
}

impl Energy {
    /// Kinetic + gravitational + elastic.
    #[must_use]
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravitational + self.elastic
    }
}

/// What one [`Solver::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Substeps taken.
    pub substeps: u32,
    /// Their length (s).
    pub substep: f32,
    /// The largest `|C| / rest` over the two-particle constraints after the
    /// step (a tether counts only when stretched; attachments, whose rest is
    /// usually 0, are not counted).
    pub max_strain: f32,
    /// The energy after the step.
    pub energy: Energy,
    /// Particle–collider contacts resolved, summed over the substeps.
    pub contacts: usize,
    /// Particle pairs parted by self-collision, summed over the substeps.
    pub self_contacts: usize,
}

/// One constraint as the hot loop reads it.
#[derive(Debug, Clone, Copy)]
struct Packed {
    a: u32,
    b: u32,
    rest: f32,
    alpha: f32,
    /// `C = max(|d| − rest, lo)`: −∞ for an equality, 0 for a tether.
    lo: f32,
}

/// The factors of one constraint for the current substep length, so that
/// the hot loop reads neither masses nor compliances: `Δλ = −C · inv` and
/// the ends move by `∓ C · k / |d| · d`.
#[derive(Debug, Clone, Copy, Default)]
struct Factors {
    /// `1 / (w_a + w_b + α / h²)`, 0 when neither end moves.
    inv: f32,
    /// `inv · w_a`.
    ka: f32,
    /// `inv · w_b` (0 for an attachment).
    kb: f32,
}

/// A run of `packed` of one colour.
#[derive(Debug, Clone, Copy)]
struct Colour {
    start: usize,
    end: usize,
    attach: bool,
}

/// A pinned particle moving along a straight path over the next step.
#[derive(Debug, Clone, Copy)]
struct Move {
    i: u32,
    start: Vec3,
    end: Vec3,
}

/// Per-substep coefficients of the projection.
#[derive(Debug, Clone, Copy, Default)]
struct Coeffs {
    inv_h2: f32,
    /// `β / h`: `γ = α · beta_over_h`.
    beta_over_h: f32,
}

/// Particles, constraints and the settings to step them. See the
/// [module docs](self).
///
/// ```
/// use armature::sim::{Constraint, ConstraintKind, Constraints, Particles, Solver, SolverOptions};
/// use glam::Vec3;
/// // A pendulum: a pinned pivot and a 1 kg bob on a rigid 1 m link.
/// let particles = Particles::new(&[Vec3::ZERO, Vec3::X], &[0.0, 1.0])?;
/// let mut constraints = Constraints::new();
/// constraints.push(Constraint::distance(ConstraintKind::Stretch, 0, 1, 1.0, 0.0));
/// let mut solver = Solver::new(particles, constraints, &SolverOptions::DEFAULT)?;
/// for _ in 0..30 {
///     let report = solver.step(1.0 / 60.0)?;
///     assert!(report.max_strain < 1e-3);
/// }
/// assert!(solver.particles().positions()[1].y < -0.5);
/// # Ok::<(), armature::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Solver {
    particles: Particles,
    constraints: Vec<Constraint>,
    targets: Vec<Vec3>,
    packed: Vec<Packed>,
    /// The per-step factors of each packed constraint for the current
    /// substep length `factors_h` (0: not yet computed).
    factors: Vec<Factors>,
    factors_h: f32,
    /// Each packed constraint's multiplier in the last substep (N·s²).
    lambda: Vec<f32>,
    /// `1 / h²` of that substep; 0 before the first step.
    lambda_inv_h2: f32,
    colours: Vec<Colour>,
    recolour: bool,
    options: SolverOptions,
    forces: Vec<Vec3>,
    moves: Vec<Move>,
    scratch: Vec<[Vec3; 2]>,
    colliders: Vec<Collider>,
    poses: Vec<(RigidTransform, RigidTransform)>,
    self_collision: Option<SelfCollision>,
    time: f64,
}

impl Solver {
    /// Validate `constraints` against `particles` and `options`, colour the
    /// constraints and size every buffer the step uses.
    ///
    /// # Errors
    /// [`Constraints::validate`]'s and [`SolverOptions::validate`]'s errors.
    pub fn new(
        particles: Particles,
        constraints: Constraints,
        options: &SolverOptions,
    ) -> Result<Self, SimError> {
        options.validate()?;
        constraints.validate(particles.len())?;
        let n = particles.len();
        let mut solver = Self {
            particles,
            constraints: constraints.list,
            targets: constraints.targets,
            packed: Vec::new(),
            factors: Vec::new(),
            factors_h: 0.0,
            lambda: Vec::new(),
            lambda_inv_h2: 0.0,
            colours: Vec::new(),
            recolour: true,
            options: *options,
            forces: vec![Vec3::ZERO; n],
            moves: Vec::new(),
            scratch: Vec::new(),
            colliders: Vec::new(),
            poses: Vec::new(),
            self_collision: None,
            time: 0.0,
        };
        solver.build_colours();
        Ok(solver)
    }

    /// Colour the constraints (pinned particles do not separate them) and
    /// lay them out colour by colour, kind by kind in [`PROJECTION_ORDER`].
    fn build_colours(&mut self) {
        let inv_mass = &self.particles.inv_mass;
        let fixed = |p: u32| inv_mass[p as usize] == 0.0;
        self.packed.clear();
        self.colours.clear();
        let mut pairs = Vec::new();
        let mut idx = Vec::new();
        let mut colours = Vec::new();
        for kind in PROJECTION_ORDER {
            let attach = kind == ConstraintKind::Attach;
            idx.clear();
            pairs.clear();
            for (k, c) in self.constraints.iter().enumerate().filter(|(_, c)| c.kind == kind) {
                idx.push(k);
                pairs.push([c.i, if attach { NONE } else { c.j }]);
            }
            let count = greedy_colouring(&pairs, inv_mass.len(), fixed, &mut colours);
            // Counting sort by colour, stable in construction order.
            let mut starts = vec![0usize; count + 1];
            for &c in &colours {
                starts[c as usize + 1] += 1;
            }
            for c in 0..count {
                starts[c + 1] += starts[c];
            }
            let base = self.packed.len();
            let mut order = vec![0usize; idx.len()];
            let mut next = starts.clone();
            for (&k, &c) in idx.iter().zip(&colours) {
                order[next[c as usize]] = k;
                next[c as usize] += 1;
            }
            self.packed.extend(order.iter().map(|&k| {
                let c = self.constraints[k];
                let lo = if c.kind == ConstraintKind::Tether { 0.0 } else { f32::NEG_INFINITY };
                Packed { a: c.i, b: c.j, rest: c.rest, alpha: c.compliance, lo }
            }));
            for c in 0..count {
                let (start, end) = (base + starts[c], base + starts[c + 1]);
                if end > start {
                    self.colours.push(Colour { start, end, attach });
                }
            }
        }
        self.factors.resize(self.packed.len(), Factors::default());
        self.factors_h = 0.0;
        self.lambda.clear();
        self.lambda.resize(self.packed.len(), 0.0);
        self.lambda_inv_h2 = 0.0;
        let widest = self.colours.iter().map(|c| c.end - c.start).max().unwrap_or(0);
        self.scratch.resize(widest, [Vec3::ZERO; 2]);
        self.recolour = false;
    }

    /// The particles.
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The constraints, in the order they were given.
    #[must_use]
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// The target points of the attachments.
    #[must_use]
    pub fn targets(&self) -> &[Vec3] {
        &self.targets
    }

    /// The settings.
    #[must_use]
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Number of colours the constraints were split into.
    #[must_use]
    pub fn colour_count(&self) -> usize {
        self.colours.len()
    }

    /// Simulated time (s): the sum of the steps taken.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Replace the settings.
    ///
    /// # Errors
    /// [`SolverOptions::validate`]'s errors; the settings are unchanged then.
    pub fn set_options(&mut self, options: &SolverOptions) -> Result<(), SimError> {
        options.validate()?;
        self.options = *options;
        Ok(())
    }

    /// Set the position of particle `i` (velocity kept).
    ///
    /// # Errors
    /// [`Particles::set_position`]'s errors.
    pub fn set_position(&mut self, i: usize, p: Vec3) -> Result<(), SimError> {
        self.particles.set_position(i, p)
    }

    /// Set the velocity of particle `i`.
    ///
    /// # Errors
    /// [`Particles::set_velocity`]'s errors.
    pub fn set_velocity(&mut self, i: usize, v: Vec3) -> Result<(), SimError> {
        self.particles.set_velocity(i, v)
    }

    /// Set the mass of particle `i` (kg; 0 pins it). Freeing a pinned
    /// particle recolours the constraints at the next step (pinned particles
    /// do not separate colours), the one step that allocates.
    ///
    /// # Errors
    /// [`Particles::set_mass`]'s errors.
    pub fn set_mass(&mut self, i: usize, mass: f32) -> Result<(), SimError> {
        let was_pinned = self.particles.is_pinned(i);
        self.particles.set_mass(i, mass)?;
        self.factors_h = 0.0;
        if was_pinned && !self.particles.is_pinned(i) {
            self.recolour = true;
        }
        if mass == 0.0 {
            self.particles.velocities[i] = Vec3::ZERO;
        }
        Ok(())
    }

    /// Move pinned particle `i` to `target` over the next step, along a
    /// straight line in equal parts per substep (so that the constraints on
    /// it see a smooth motion, not a jump).
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`], [`SimError::NotFinite`], and
    /// [`SimError::Parameter`] when the particle is not pinned.
    pub fn move_pinned(&mut self, i: usize, target: Vec3) -> Result<(), SimError> {
        self.particles.check_index("particle", i)?;
        if !target.is_finite() {
            return Err(SimError::NotFinite {
                field: "pinned target",
                index: i,
                value: target.to_array(),
            });
        }
        if !self.particles.is_pinned(i) {
            return Err(ParameterError::Count {
                name: "particle",
                expected: "a pinned particle (mass 0)",
                value: i,
            }
            .into());
        }
        self.moves.push(Move { i: i as u32, start: Vec3::ZERO, end: target });
        Ok(())
    }

    /// Collide the particles with `colliders` (replacing any before) after
    /// each substep's constraint projection, at
    /// [`SolverOptions::collision_thickness`]. Move a collider between steps
    /// with [`Collider::set_transform`] through [`Solver::colliders_mut`],
    /// once per step: the solver sweeps it from its previous to its current
    /// pose in equal parts per substep, and leaves both poses equal at the
    /// end of the step (so a collider not moved again stays still).
    pub fn set_colliders(&mut self, colliders: Vec<Collider>) {
        self.poses = Vec::with_capacity(colliders.len());
        self.colliders = colliders;
    }

    /// The colliders.
    #[must_use]
    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }

    /// The colliders, to move them between steps.
    pub fn colliders_mut(&mut self) -> &mut [Collider] {
        &mut self.colliders
    }

    /// Keep particles at least `thickness` apart (pairs closer than that in
    /// the current positions, neighbours, are exempt), after the colliders
    /// in each substep ([`SelfCollision`]).
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a non-positive or non-finite thickness.
    pub fn enable_self_collision(&mut self, thickness: f32) -> Result<(), SimError> {
        self.self_collision = Some(SelfCollision::new(&self.particles.positions, thickness)?);
        Ok(())
    }

    /// Stop self-collision.
    pub fn disable_self_collision(&mut self) {
        self.self_collision = None;
    }

    /// Set target point `j` of the attachments.
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`], [`SimError::NotFinite`].
    pub fn set_target(&mut self, j: usize, p: Vec3) -> Result<(), SimError> {
        if j >= self.targets.len() {
            return Err(SimError::IndexOutOfRange {
                field: "target".to_owned(),
                index: j,
                count: self.targets.len(),
                what: "targets",
            });
        }
        if !p.is_finite() {
            return Err(SimError::NotFinite { field: "targets", index: j, value: p.to_array() });
        }
        self.targets[j] = p;
        Ok(())
    }

    /// Replace every target point (as many as there are).
    ///
    /// # Errors
    /// [`SimError::Count`], [`SimError::NotFinite`]; the targets are
    /// unchanged then.
    pub fn set_targets(&mut self, targets: &[Vec3]) -> Result<(), SimError> {
        if targets.len() != self.targets.len() {
            return Err(SimError::Count {
                field: "targets",
                expected: self.targets.len(),
                got: targets.len(),
            });
        }
        super::particles::check_positions("targets", targets)?;
        self.targets.copy_from_slice(targets);
        Ok(())
    }

    /// The number of substeps a step of `dt` takes: at least
    /// [`SolverOptions::substeps`], more where `dt` would make them longer
    /// than [`SolverOptions::max_substep`].
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a `dt` that is not finite, not positive or
    /// above [`MAX_TIME_STEP`]; [`SimError::Limit`] when it would take more
    /// than [`Limits::max_substeps`].
    pub fn substeps_for(&self, dt: f32) -> Result<u32, SimError> {
        if !(dt > 0.0 && dt <= MAX_TIME_STEP) {
            return Err(SimError::TimeStep { dt, max: MAX_TIME_STEP });
        }
        let needed = (dt / self.options.max_substep).ceil().max(1.0);
        let n = (self.options.substeps as f32).max(needed);
        let max = Limits::current().max_substeps;
        Limits::check("max_substeps", "substeps", n as u64, max as u64)?;
        Ok(n as u32)
    }

    /// Advance by `dt` seconds with gravity as the only external force.
    ///
    /// # Errors
    /// [`Solver::substeps_for`]'s errors; the state is unchanged then.
    pub fn step(&mut self, dt: f32) -> Result<StepReport, SimError> {
        self.step_with(dt, &mut [])
    }

    /// Advance by `dt` seconds under gravity and `fields`, each evaluated
    /// at the start of every substep.
    ///
    /// # Errors
    /// [`Solver::substeps_for`]'s errors; the state is unchanged then.
    pub fn step_with(
        &mut self,
        dt: f32,
        fields: &mut [&mut dyn ForceField],
    ) -> Result<StepReport, SimError> {
        let n = self.substeps_for(dt)?;
        if self.recolour {
            self.build_colours();
        }
        let h = dt / n as f32;
        if self.factors_h != h {
            self.set_denominators(h);
        }
        let mut moves = std::mem::take(&mut self.moves);
        for m in &mut moves {
            m.start = self.particles.positions[m.i as usize];
        }
        self.poses.clear();
        for c in &mut self.colliders {
            let (from, to) = (c.previous_transform(), c.transform());
            self.poses.push((from, to));
            c.set_transform(from);
        }
        let (mut contacts, mut self_contacts) = (0, 0);
        for k in 0..n {
            let s = (k + 1) as f32 / n as f32;
            for (c, (from, to)) in self.colliders.iter_mut().zip(&self.poses) {
                c.set_transform(from.lerp(to, s));
            }
            let (c, sc) = self.substep(h, fields, &moves, s);
            contacts += c;
            self_contacts += sc;
        }
        for (c, (_, to)) in self.colliders.iter_mut().zip(&self.poses) {
            c.set_transform(*to);
        }
        moves.clear();
        self.moves = moves;
        Ok(StepReport {
            substeps: n,
            substep: h,
            max_strain: self.max_strain(),
            energy: self.energy(),
            contacts,
            self_contacts,
        })
    }

    /// `factors` for substeps of length `h`.
    fn set_denominators(&mut self, h: f32) {
        let inv_h2 = 1.0 / (h * h);
        let w = &self.particles.inv_mass;
        for colour in &self.colours {
            let range = colour.start..colour.end;
            for (c, f) in self.packed[range.clone()].iter().zip(&mut self.factors[range]) {
                let wa = w[c.a as usize];
                let wb = if colour.attach { 0.0 } else { w[c.b as usize] };
                let wsum = wa + wb;
                let inv = if wsum > 0.0 { 1.0 / (wsum + c.alpha * inv_h2) } else { 0.0 };
                *f = Factors { inv, ka: inv * wa, kb: inv * wb };
            }
        }
        self.factors_h = h;
    }

    /// One substep; returns the collider and self-collision contacts.
    fn substep(
        &mut self,
        h: f32,
        fields: &mut [&mut dyn ForceField],
        moves: &[Move],
        s: f32,
    ) -> (usize, usize) {
        let has_forces = !fields.is_empty();
        if has_forces {
            self.forces.fill(Vec3::ZERO);
            let state = ForceState {
                time: self.time,
                substep: h,
                positions: &self.particles.positions,
                velocities: &self.particles.velocities,
                inv_mass: &self.particles.inv_mass,
            };
            for f in fields.iter_mut() {
                f.accumulate(&state, &mut self.forces);
            }
        }
        let g = self.options.gravity;
        let max_speed = self.options.max_speed;
        let p = &mut self.particles;
        for (((x, x0), v), (&w, &f)) in p
            .positions
            .iter_mut()
            .zip(p.previous.iter_mut())
            .zip(p.velocities.iter_mut())
            .zip(p.inv_mass.iter().zip(&self.forces))
        {
            *x0 = *x;
            if w == 0.0 {
                continue;
            }
            let mut a = g;
            if has_forces && f.is_finite() {
                a += f * w;
            }
            *v = (*v + a * h).clamp_length_max(max_speed);
            *x += *v * h;
        }
        for m in moves {
            p.positions[m.i as usize] = m.start.lerp(m.end, s);
        }
        let k = Coeffs { inv_h2: 1.0 / (h * h), beta_over_h: self.options.constraint_damping / h };
        let damp = self.options.constraint_damping > 0.0;
        let parallel = self.options.parallel;
        for colour in &self.colours {
            let range = colour.start..colour.end;
            let args = ProjectArgs {
                packed: &self.packed[range.clone()],
                factors: &self.factors[range.clone()],
                lambda: &mut self.lambda[range.clone()],
                x: &mut p.positions[..],
                x0: &p.previous[..],
                w: &p.inv_mass[..],
                targets: &self.targets[..],
                k,
                scratch: &mut self.scratch[..range.len()],
                parallel,
            };
            match (colour.attach, damp) {
                (false, false) => project::<false, false>(args),
                (false, true) => project::<false, true>(args),
                (true, false) => project::<true, false>(args),
                (true, true) => project::<true, true>(args),
            }
        }
        self.lambda_inv_h2 = k.inv_h2;
        let contacts = if self.colliders.is_empty() {
            0
        } else {
            let thickness = self.options.collision_thickness;
            resolve_all(&self.colliders, &p.previous, &mut p.positions, &p.inv_mass, thickness)
        };
        let self_contacts =
            self.self_collision.as_mut().map_or(0, |sc| sc.resolve(&mut p.positions, &p.inv_mass));
        let decay = (-self.options.damping * h).exp();
        let inv_h = 1.0 / h;
        for ((v, (x, x0)), &w) in
            p.velocities.iter_mut().zip(p.positions.iter().zip(&p.previous)).zip(&p.inv_mass)
        {
            let u = (*x - *x0) * inv_h;
            *v = if w == 0.0 { u } else { (u * decay).clamp_length_max(max_speed) };
        }
        self.time += f64::from(h);
        (contacts, self_contacts)
    }

    /// The energy of the current state.
    #[must_use]
    pub fn energy(&self) -> Energy {
        let p = &self.particles;
        let g = self.options.gravity;
        let mut e = Energy::default();
        for ((x, v), &w) in p.positions.iter().zip(&p.velocities).zip(&p.inv_mass) {
            if w > 0.0 {
                let m = 1.0 / f64::from(w);
                e.kinetic += 0.5 * m * f64::from(v.length_squared());
                e.gravitational -= m * f64::from(g.dot(*x));
            }
        }
        if self.lambda_inv_h2 > 0.0 {
            // ½ α |f|² with the force f = λ / h² the last substep applied.
            let inv_h2 = f64::from(self.lambda_inv_h2);
            for (c, &l) in self.packed.iter().zip(&self.lambda) {
                if c.alpha > 0.0 {
                    let f = f64::from(l) * inv_h2;
                    e.elastic += 0.5 * f64::from(c.alpha) * f * f;
                }
            }
        } else {
            for c in self.constraints.iter().filter(|c| c.compliance > 0.0) {
                let cv = f64::from(self.violation(c));
                e.elastic += cv * cv / (2.0 * f64::from(c.compliance));
            }
        }
        e
    }

    /// `C` of one constraint in the current state (a tether's is `≥ 0`).
    fn violation(&self, c: &Constraint) -> f32 {
        let x = &self.particles.positions;
        let other = if c.kind == ConstraintKind::Attach {
            self.targets[c.j as usize]
        } else {
            x[c.j as usize]
        };
        let d = x[c.i as usize].distance(other) - c.rest;
        if c.kind == ConstraintKind::Tether {
            d.max(0.0)
        } else {
            d
        }
    }

    /// The largest `|C| / rest` over the two-particle constraints (0 when
    /// there are none).
    #[must_use]
    pub fn max_strain(&self) -> f32 {
        self.constraints
            .iter()
            .filter(|c| c.kind != ConstraintKind::Attach)
            .map(|c| self.violation(c).abs() / c.rest)
            .fold(0.0, f32::max)
    }

    /// The largest `|x_i − x_j| / rest` over the constraints of `kind` (1
    /// is the rest length; `None` when there are none of that kind, or for
    /// attachments of zero rest length).
    #[must_use]
    pub fn max_stretch(&self, kind: ConstraintKind) -> Option<f32> {
        let x = &self.particles.positions;
        self.constraints.iter().filter(|c| c.kind == kind && c.rest > 0.0).fold(None, |m, c| {
            let other = if kind == ConstraintKind::Attach {
                self.targets[c.j as usize]
            } else {
                x[c.j as usize]
            };
            let r = x[c.i as usize].distance(other) / c.rest;
            Some(m.map_or(r, |m: f32| m.max(r)))
        })
    }
}

/// The slices and coefficients one colour's projection reads and writes.
struct ProjectArgs<'a> {
    packed: &'a [Packed],
    factors: &'a [Factors],
    /// The Lagrange multiplier each constraint took in this substep.
    lambda: &'a mut [f32],
    x: &'a mut [Vec3],
    x0: &'a [Vec3],
    w: &'a [f32],
    targets: &'a [Vec3],
    k: Coeffs,
    scratch: &'a mut [[Vec3; 2]],
    parallel: bool,
}

/// Constraints gathered, solved and scattered together, eight SIMD lanes
/// ([`wide::f32x8`]: two SSE registers on baseline x86-64, one AVX
/// register where the target has it), no lane depending on another.
const CHUNK: usize = 8;

/// Project one colour: the corrections are independent, so computing them
/// all first (in chunks, or in parallel) and applying them afterwards gives
/// the same result as applying each at once.
#[inline]
fn project<const ATTACH: bool, const DAMP: bool>(args: ProjectArgs<'_>) {
    let ProjectArgs { packed, factors, lambda, x, x0, w, targets, k, scratch, parallel } = args;
    #[cfg(feature = "rayon")]
    if parallel && packed.len() >= PARALLEL_MIN_COLOUR {
        use rayon::prelude::*;
        let xs: &[Vec3] = x;
        scratch
            .par_iter_mut()
            .zip(lambda.par_iter_mut())
            .zip(packed.par_iter().zip(factors.par_iter()))
            .with_min_len(512)
            .for_each(|((out, l), (c, f))| {
                let (dl, d) = correction::<ATTACH, DAMP>(c, f, xs, x0, w, targets, k);
                *l = dl;
                *out = d;
            });
        for (c, d) in packed.iter().zip(scratch.iter()) {
            x[c.a as usize] += d[0];
            if !ATTACH {
                x[c.b as usize] += d[1];
            }
        }
        return;
    }
    let _ = (scratch, parallel);
    let mut tail = (packed, factors, lambda);
    if !DAMP {
        tail = project_chunks::<ATTACH>(packed, factors, tail.2, x, targets);
    }
    let (packed, factors, lambda) = tail;
    for ((c, f), l) in packed.iter().zip(factors).zip(lambda.iter_mut()) {
        let (dl, d) = correction::<ATTACH, DAMP>(c, f, x, x0, w, targets, k);
        *l = dl;
        x[c.a as usize] += d[0];
        if !ATTACH {
            x[c.b as usize] += d[1];
        }
    }
}

/// The undamped projection of one colour, [`CHUNK`] constraints at a time:
/// gather both ends, compute the lanes in SIMD, scatter the new positions.
/// Each lane does exactly the IEEE operations of [`correction`] (no fused
/// multiply–add), so the result is the same to the bit. Returns the
/// constraints left over (fewer than a chunk).
#[inline]
fn project_chunks<'a, 'l, const ATTACH: bool>(
    packed: &'a [Packed],
    factors: &'a [Factors],
    lambda: &'l mut [f32],
    x: &mut [Vec3],
    targets: &[Vec3],
) -> (&'a [Packed], &'a [Factors], &'l mut [f32]) {
    let (cs, c_tail) = packed.as_chunks::<CHUNK>();
    let (fs, f_tail) = factors.as_chunks::<CHUNK>();
    let (ls, l_tail) = lambda.as_chunks_mut::<CHUNK>();
    for ((c, f), l) in cs.iter().zip(fs).zip(ls.iter_mut()) {
        let mut a = [[0.0f32; CHUNK]; 3];
        let mut b = [[0.0f32; CHUNK]; 3];
        let mut rest = [0.0f32; CHUNK];
        let mut lo = [0.0f32; CHUNK];
        let mut inv = [0.0f32; CHUNK];
        let mut ka = [0.0f32; CHUNK];
        let mut kb = [0.0f32; CHUNK];
        for (lane, (c, f)) in c.iter().zip(f).enumerate() {
            let xa = x[c.a as usize];
            let xb = if ATTACH { targets[c.b as usize] } else { x[c.b as usize] };
            (a[0][lane], a[1][lane], a[2][lane]) = (xa.x, xa.y, xa.z);
            (b[0][lane], b[1][lane], b[2][lane]) = (xb.x, xb.y, xb.z);
            (rest[lane], lo[lane]) = (c.rest, c.lo);
            (inv[lane], ka[lane], kb[lane]) = (f.inv, f.ka, f.kb);
        }
        let a = a.map(f32x8::new);
        let b = b.map(f32x8::new);
        let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let cv = (len - f32x8::new(rest)).max(f32x8::new(lo));
        let ok = len.simd_gt(f32x8::splat(1e-12));
        let zero = f32x8::ZERO;
        *l = ok.select(-cv * f32x8::new(inv), zero).to_array();
        let t = ok.select(-cv / len, zero);
        let (sa, sb) = (t * f32x8::new(ka), t * f32x8::new(kb));
        let na = [a[0] + d[0] * sa, a[1] + d[1] * sa, a[2] + d[2] * sa].map(f32x8::to_array);
        let nb = [b[0] - d[0] * sb, b[1] - d[1] * sb, b[2] - d[2] * sb].map(f32x8::to_array);
        // A pinned end (factor 0) is not written: many constraints of one
        // colour may share a pin (tethers do), and rewriting it would chain
        // every chunk's loads to the previous chunk's stores.
        for (lane, c) in c.iter().enumerate() {
            if ka[lane] != 0.0 {
                x[c.a as usize] = Vec3::new(na[0][lane], na[1][lane], na[2][lane]);
            }
            if !ATTACH && kb[lane] != 0.0 {
                x[c.b as usize] = Vec3::new(nb[0][lane], nb[1][lane], nb[2][lane]);
            }
        }
    }
    (c_tail, f_tail, l_tail)
}

/// The XPBD correction of one distance constraint (λ = 0 at the start of
/// the substep): its multiplier Δλ and the displacements of its two ends.
/// `x0` and `k` are read only when damping (`DAMP`).
#[inline(always)]
fn correction<const ATTACH: bool, const DAMP: bool>(
    c: &Packed,
    f: &Factors,
    x: &[Vec3],
    x0: &[Vec3],
    w: &[f32],
    targets: &[Vec3],
    k: Coeffs,
) -> (f32, [Vec3; 2]) {
    let (a, b) = (c.a as usize, c.b as usize);
    let xa = x[a];
    let xb = if ATTACH { targets[b] } else { x[b] };
    let d = xa - xb;
    let len = (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
    let cv = (len - c.rest).max(c.lo);
    if !(len > 1e-12) {
        return (0.0, [Vec3::ZERO; 2]);
    }
    if DAMP {
        let (wa, wb) = (w[a], if ATTACH { 0.0 } else { w[b] });
        let wsum = wa + wb;
        if wsum == 0.0 {
            return (0.0, [Vec3::ZERO; 2]);
        }
        let alpha = c.alpha * k.inv_h2;
        let gamma = c.alpha * k.beta_over_h;
        let rel = if ATTACH { xa - x0[a] } else { (xa - x0[a]) - (xb - x0[b]) };
        let dl = -(cv + gamma * d.dot(rel) / len) / ((1.0 + gamma) * wsum + alpha);
        // Δx = w·(d/|d|)·Δλ.
        let corr = d * (dl / len);
        return (dl, [corr * wa, -corr * wb]);
    }
    let t = -cv / len;
    (-cv * f.inv, [d * (t * f.ka), -(d * (t * f.kb))])
}
