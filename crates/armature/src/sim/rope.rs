//! Rope and hair: chains of particles with stretch and skip-one bending
//! constraints.
//!
//! Chapter 21 ("Modeling Techniques") of the game-mathematics book makes
//! hair and rope from a chain of springs. A [`Rope`] is one chain, sampled
//! from any curve at equal arc length ([`Rope::from_curve`]) or given as
//! points; [`Hair`] is many short chains grown from points of a surface
//! along its normals, whose roots follow the surface as it moves.
//!
//! Links are [`ConstraintKind::Stretch`] constraints of the sampled
//! length; bending braces ([`ConstraintKind::Bend`]) join particles two
//! apart with the length of the two links between them, so the chain's rest
//! state is straight. Compliances are per metre of rest length, as for
//! [`Fabric`](super::Fabric). The mass is lumped: each link's mass goes half
//! to each end.

use super::constraint::{Constraint, ConstraintKind, Constraints};
use super::particles::Particles;
use super::solver::{ForceField, Solver, SolverOptions, StepReport};
use crate::curve::{ArcLengthParam, NurbsCurve3};
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use crate::surface::Surface;
use crate::validate::{non_negative, positive};
use glam::Vec3;

/// How to build a [`Rope`]. Build from [`RopeOptions::DEFAULT`] with the
/// `with_*` methods.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RopeOptions {
    /// Links of a rope sampled from a curve (≥ 1); default 32.
    pub segments: usize,
    /// Total mass (kg, positive); default 0.1.
    pub mass: f32,
    /// Stretch compliance per metre of rest length (1/N, ≥ 0); default 0
    /// (inextensible).
    pub stretch: f32,
    /// Bending compliance per metre (1/N, ≥ 0), or `None` for a chain that
    /// bends freely; default `Some(1.0)`.
    pub bend: Option<f32>,
    /// Pin the first particle; default true.
    pub pin_start: bool,
    /// Pin the last particle; default false.
    pub pin_end: bool,
    /// The solver's settings; default [`SolverOptions::DEFAULT`].
    pub solver: SolverOptions,
}

impl RopeOptions {
    /// The defaults; see each field.
    pub const DEFAULT: Self = Self {
        segments: 32,
        mass: 0.1,
        stretch: 0.0,
        bend: Some(1.0),
        pin_start: true,
        pin_end: false,
        solver: SolverOptions::DEFAULT,
    };

    /// With this many links.
    #[must_use]
    pub const fn with_segments(mut self, segments: usize) -> Self {
        self.segments = segments;
        self
    }

    /// With this total mass (kg).
    #[must_use]
    pub const fn with_mass(mut self, mass: f32) -> Self {
        self.mass = mass;
        self
    }

    /// With this stretch compliance per metre.
    #[must_use]
    pub const fn with_stretch(mut self, stretch: f32) -> Self {
        self.stretch = stretch;
        self
    }

    /// With this bending compliance per metre, or none.
    #[must_use]
    pub const fn with_bend(mut self, bend: Option<f32>) -> Self {
        self.bend = bend;
        self
    }

    /// Pin the ends or not.
    #[must_use]
    pub const fn with_pins(mut self, start: bool, end: bool) -> Self {
        self.pin_start = start;
        self.pin_end = end;
        self
    }

    /// With these solver settings.
    #[must_use]
    pub const fn with_solver(mut self, solver: SolverOptions) -> Self {
        self.solver = solver;
        self
    }

    fn validate_material(&self) -> Result<(), SimError> {
        check_material(self.mass, self.stretch, self.bend)
    }
}

impl Default for RopeOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

fn check_material(mass: f32, stretch: f32, bend: Option<f32>) -> Result<(), SimError> {
    positive("mass", mass.into())?;
    non_negative("stretch", stretch.into())?;
    if let Some(b) = bend {
        non_negative("bend", b.into())?;
    }
    Ok(())
}

/// Append one chain through `points` (first particle index `base`) to
/// `constraints` and its lumped masses to `masses`.
fn chain(
    points: &[Vec3],
    base: u32,
    mass: f32,
    stretch: f32,
    bend: Option<f32>,
    constraints: &mut Constraints,
    masses: &mut Vec<f32>,
) -> Result<(), SimError> {
    let lengths: Vec<f32> = points.windows(2).map(|w| w[0].distance(w[1])).collect();
    let total: f32 = lengths.iter().sum();
    if let Some(k) = lengths.iter().position(|&l| !(l > 0.0 && l.is_finite())) {
        return Err(SimError::RestLength {
            constraint: constraints.len() + k,
            expected: "positive and finite (consecutive points must differ)",
            value: lengths[k],
        });
    }
    let start = masses.len();
    masses.resize(start + points.len(), 0.0);
    for (k, &l) in lengths.iter().enumerate() {
        let m = mass * l / total;
        masses[start + k] += 0.5 * m;
        masses[start + k + 1] += 0.5 * m;
        let (i, j) = (base + k as u32, base + k as u32 + 1);
        constraints.push(Constraint::distance(ConstraintKind::Stretch, i, j, l, l * stretch));
    }
    if let Some(b) = bend {
        for k in 0..lengths.len().saturating_sub(1) {
            let rest = lengths[k] + lengths[k + 1];
            let (i, j) = (base + k as u32, base + k as u32 + 2);
            constraints.push(Constraint::distance(ConstraintKind::Bend, i, j, rest, rest * b));
        }
    }
    Ok(())
}

/// A rope or chain. See the [module docs](self).
///
/// ```
/// use armature::sim::{ConstraintKind, Rope, RopeOptions};
/// use glam::Vec3;
/// let points: Vec<Vec3> = (0..=10).map(|k| Vec3::new(k as f32 * 0.1, 0.0, 0.0)).collect();
/// let mut rope = Rope::from_points(&points, &RopeOptions::DEFAULT)?;
/// for _ in 0..120 {
///     rope.step(1.0 / 60.0)?;
/// }
/// let tip = rope.positions()[10];
/// assert!(tip.y < 0.0 && tip.length() < 1.0 + 1e-3); // fallen, and no longer than 1 m
/// assert!(rope.solver().max_stretch(ConstraintKind::Stretch).unwrap() < 1.001);
/// # Ok::<(), armature::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Rope {
    solver: Solver,
}

impl Rope {
    /// A rope along `curve` with `options.segments` links of equal arc
    /// length ([`ArcLengthParam`]); the links' rest lengths are the chords
    /// between the samples. Any curve of [`crate::curve`] converts exactly:
    /// `BezierCurve::to_nurbs`, `CatmullRom::to_nurbs`, the conics.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for no segments or a bad material,
    /// [`SimError::Limit`] above [`Limits::max_particles`],
    /// [`SimError::NotFinite`] for a curve point beyond `f32`,
    /// [`SimError::RestLength`] for a curve of zero length.
    pub fn from_curve(curve: &NurbsCurve3, options: &RopeOptions) -> Result<Self, SimError> {
        let n = options.segments;
        if n == 0 {
            return Err(ParameterError::Count {
                name: "segments",
                expected: "at least 1",
                value: 0,
            }
            .into());
        }
        let max = Limits::current().max_particles as u64;
        Limits::check("max_particles", "particles", n as u64 + 1, max)?;
        options.validate_material()?;
        let length = curve.length();
        let tolerance = (length * 1e-9).max(f64::MIN_POSITIVE);
        let param = ArcLengthParam::new(curve.clone(), tolerance)
            .map_err(|e| SimError::Sample { what: format!("rope curve: {e}") })?;
        let points: Vec<Vec3> =
            param.uniform_params(n + 1).iter().map(|&u| curve.point(u).as_vec3()).collect();
        Self::from_points(&points, options)
    }

    /// A rope through `points` (one particle each; `options.segments` is
    /// not used).
    ///
    /// # Errors
    /// [`SimError::Parameter`] for fewer than 2 points or a bad material,
    /// [`SimError::NotFinite`], [`SimError::RestLength`] for two equal
    /// consecutive points, [`SimError::Limit`].
    pub fn from_points(points: &[Vec3], options: &RopeOptions) -> Result<Self, SimError> {
        if points.len() < 2 {
            return Err(ParameterError::Count {
                name: "points",
                expected: "at least 2",
                value: points.len(),
            }
            .into());
        }
        options.validate_material()?;
        super::particles::check_positions("points", points)?;
        let mut constraints = Constraints::new();
        let mut masses = Vec::with_capacity(points.len());
        chain(
            points,
            0,
            options.mass,
            options.stretch,
            options.bend,
            &mut constraints,
            &mut masses,
        )?;
        if options.pin_start {
            masses[0] = 0.0;
        }
        if options.pin_end {
            masses[points.len() - 1] = 0.0;
        }
        let particles = Particles::new(points, &masses)?;
        Ok(Self { solver: Solver::new(particles, constraints, &options.solver)? })
    }

    /// The particle positions, start to end (m).
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        self.solver.particles().positions()
    }

    /// The solver.
    #[must_use]
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The solver, to move pins, change masses or settings.
    pub fn solver_mut(&mut self) -> &mut Solver {
        &mut self.solver
    }

    /// Advance by `dt` seconds.
    ///
    /// # Errors
    /// [`Solver::step`]'s errors.
    pub fn step(&mut self, dt: f32) -> Result<StepReport, SimError> {
        self.solver.step(dt)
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
        self.solver.step_with(dt, fields)
    }
}

/// How to grow [`Hair`]. Build from [`HairOptions::DEFAULT`] with the
/// `with_*` methods.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct HairOptions {
    /// Strand length (m, positive); default 0.1.
    pub length: f32,
    /// Links per strand (≥ 2); default 8.
    pub segments: usize,
    /// Mass of one strand (kg, positive); default 1e-4.
    pub mass: f32,
    /// Stretch compliance per metre (1/N, ≥ 0); default 0.
    pub stretch: f32,
    /// Bending compliance per metre (1/N, ≥ 0); default `Some(50.0)`: hair
    /// that bends under its own weight. Stiffer skip-one braces fight the
    /// links where a strand curls (a compressed brace pushes its ends apart):
    /// at `Some(0.05)` a drooping 8-link strand stretches its links by up to
    /// 9 %, at `Some(50.0)` by about 2 %, freely bending ones by 1 %
    /// (measured, 16 substeps).
    pub bend: Option<f32>,
    /// The solver's settings; default [`SolverOptions::DEFAULT`] with
    /// damping 1/s.
    pub solver: SolverOptions,
}

impl HairOptions {
    /// The defaults; see each field.
    pub const DEFAULT: Self = Self {
        length: 0.1,
        segments: 8,
        mass: 1e-4,
        stretch: 0.0,
        bend: Some(50.0),
        solver: SolverOptions::DEFAULT.with_damping(1.0),
    };

    /// With this strand length (m).
    #[must_use]
    pub const fn with_length(mut self, length: f32) -> Self {
        self.length = length;
        self
    }

    /// With this many links per strand.
    #[must_use]
    pub const fn with_segments(mut self, segments: usize) -> Self {
        self.segments = segments;
        self
    }

    /// With this bending compliance per metre, or none.
    #[must_use]
    pub const fn with_bend(mut self, bend: Option<f32>) -> Self {
        self.bend = bend;
        self
    }

    /// With these solver settings.
    #[must_use]
    pub const fn with_solver(mut self, solver: SolverOptions) -> Self {
        self.solver = solver;
        self
    }
}

impl Default for HairOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Strands grown from points of a surface along its normals. The first two
/// particles of each strand are pinned and follow the surface
/// ([`Hair::follow`]): the root at `S(u, v)`, the next one link out along
/// the normal, so a strand leaves the surface in the normal's direction and
/// bends from there. Particles are stored strand by strand.
///
/// ```
/// use armature::sim::{Hair, HairOptions};
/// use armature::surface::sphere;
/// use glam::DVec3;
/// let head = sphere(DVec3::ZERO, DVec3::Z, 0.1)?;
/// let roots = [[0.1, 0.5], [0.4, 0.5], [0.7, 0.5]];
/// let mut hair = Hair::grow(&head, &roots, &HairOptions::DEFAULT)?;
/// for _ in 0..60 {
///     hair.step(1.0 / 60.0)?;
/// }
/// assert_eq!(hair.strand_count(), 3);
/// assert_eq!(hair.strand(0).len(), 9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Hair {
    solver: Solver,
    roots: Vec<[f64; 2]>,
    per_strand: usize,
    link: f32,
}

impl Hair {
    /// Grow one strand from each `(u, v)` of `roots` on `surface`.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a non-positive length, fewer than 2
    /// segments, a bad material or a root outside the surface's domain
    /// (naming `roots`); [`SimError::NotFinite`] for a non-finite surface
    /// point or normal; [`SimError::Limit`].
    pub fn grow(
        surface: &(impl Surface + ?Sized),
        roots: &[[f64; 2]],
        options: &HairOptions,
    ) -> Result<Self, SimError> {
        if !(options.length.is_finite() && options.length > 0.0) {
            return Err(ParameterError::Scalar {
                name: "length",
                expected: "positive and finite",
                value: options.length.into(),
            }
            .into());
        }
        if options.segments < 2 {
            return Err(ParameterError::Count {
                name: "segments",
                expected: "at least 2",
                value: options.segments,
            }
            .into());
        }
        check_material(options.mass, options.stretch, options.bend)?;
        let per_strand = options.segments + 1;
        let count = (roots.len() as u64).saturating_mul(per_strand as u64);
        Limits::check("max_particles", "particles", count, Limits::current().max_particles as u64)?;
        let domain = surface.domain();
        if let Some(r) = roots.iter().find(|r| !domain.contains(r[0], r[1])) {
            return Err(ParameterError::Vector {
                name: "roots",
                expected: "(u, v) inside the surface's domain",
                value: r.to_vec(),
            }
            .into());
        }
        let link = options.length / options.segments as f32;
        let mut points = Vec::with_capacity(count as usize);
        let mut constraints = Constraints::new();
        let mut masses = Vec::with_capacity(count as usize);
        for (k, r) in roots.iter().enumerate() {
            let (p, n) = root_frame(surface, *r, k)?;
            let strand: Vec<Vec3> = (0..per_strand).map(|s| p + n * (link * s as f32)).collect();
            let base = points.len() as u32;
            chain(
                &strand,
                base,
                options.mass,
                options.stretch,
                options.bend,
                &mut constraints,
                &mut masses,
            )?;
            masses[base as usize] = 0.0;
            masses[base as usize + 1] = 0.0;
            points.extend_from_slice(&strand);
        }
        let particles = Particles::new(&points, &masses)?;
        let solver = Solver::new(particles, constraints, &options.solver)?;
        Ok(Self { solver, roots: roots.to_vec(), per_strand, link })
    }

    /// Move the roots to `surface` (the surface grown on, moved or
    /// deformed): over the next step each root glides to `S(u, v)` and its
    /// neighbour to one link along the normal there.
    ///
    /// # Errors
    /// [`SimError::NotFinite`] for a non-finite point or normal; no root
    /// moves then.
    pub fn follow(&mut self, surface: &(impl Surface + ?Sized)) -> Result<(), SimError> {
        for (k, r) in self.roots.iter().enumerate() {
            root_frame(surface, *r, k)?;
        }
        for (k, r) in self.roots.iter().enumerate() {
            let (p, n) = root_frame(surface, *r, k)?;
            let base = k * self.per_strand;
            self.solver.move_pinned(base, p)?;
            self.solver.move_pinned(base + 1, p + n * self.link)?;
        }
        Ok(())
    }

    /// Number of strands.
    #[must_use]
    pub fn strand_count(&self) -> usize {
        self.roots.len()
    }

    /// The particles of strand `k`, root first (empty past the end).
    #[must_use]
    pub fn strand(&self, k: usize) -> &[Vec3] {
        let x = self.solver.particles().positions();
        x.get(k * self.per_strand..(k + 1) * self.per_strand).unwrap_or(&[])
    }

    /// The solver.
    #[must_use]
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The solver, mutably.
    pub fn solver_mut(&mut self) -> &mut Solver {
        &mut self.solver
    }

    /// Advance by `dt` seconds.
    ///
    /// # Errors
    /// [`Solver::step`]'s errors.
    pub fn step(&mut self, dt: f32) -> Result<StepReport, SimError> {
        self.solver.step(dt)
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
        self.solver.step_with(dt, fields)
    }
}

/// The root point and unit normal of strand `k`, in `f32`.
fn root_frame(
    surface: &(impl Surface + ?Sized),
    [u, v]: [f64; 2],
    k: usize,
) -> Result<(Vec3, Vec3), SimError> {
    let p = surface.point(u, v).as_vec3();
    let n = surface.normal(u, v).as_vec3();
    for (field, q) in [("root point", p), ("root normal", n)] {
        if !q.is_finite() {
            return Err(SimError::NotFinite { field, index: k, value: q.to_array() });
        }
    }
    Ok((p, n.normalize_or(Vec3::Y)))
}
