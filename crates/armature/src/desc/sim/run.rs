//! [`Simulation`]: a built description, stepped frame by frame and written
//! into a mesh of fixed topology.

use super::SimKind;
use crate::error::SimError;
use crate::mesh::{Mesh, Topology};
use crate::sim::collider::{Collider, RigidTransform};
use crate::sim::{
    Cloth, ConstraintKind, DragHandle, Energy, ForceField, Hair, Rope, Skin, Solver, StepReport,
};
use crate::surface::{AnySurface, Partials, Surface, SurfaceDomain};
use glam::{Affine3A, DVec3, Vec3};

/// Sides of the tube drawn around each rope or hair strand.
pub const TUBE_SIDES: usize = 6;

/// The body a description built.
#[derive(Debug, Clone)]
pub(super) enum Body {
    Cloth(Cloth),
    Skin(Skin),
    Rope(Rope),
    Hair { hair: Hair, surface: AnySurface },
}

impl Body {
    pub(super) fn solver(&self) -> &Solver {
        match self {
            Body::Cloth(c) => c.solver(),
            Body::Skin(s) => s.solver(),
            Body::Rope(r) => r.solver(),
            Body::Hair { hair, .. } => hair.solver(),
        }
    }

    pub(super) fn solver_mut(&mut self) -> &mut Solver {
        match self {
            Body::Cloth(c) => c.solver_mut(),
            Body::Skin(s) => s.cloth_mut().solver_mut(),
            Body::Rope(r) => r.solver_mut(),
            Body::Hair { hair, .. } => hair.solver_mut(),
        }
    }
}

/// A drag handle and the cursor's keys.
#[derive(Debug, Clone)]
pub(super) struct Drag {
    pub(super) handle: DragHandle,
    pub(super) keys: Vec<(f64, Vec3)>,
    pub(super) release: f64,
}

impl Drag {
    /// The cursor at `t`: linear between keys, held outside them.
    fn cursor(&self, t: f64) -> Vec3 {
        let k = self.keys.partition_point(|&(time, _)| time <= t);
        match (k.checked_sub(1).map(|i| self.keys[i]), self.keys.get(k)) {
            (Some((t0, p0)), Some(&(t1, p1))) => p0.lerp(p1, ((t - t0) / (t1 - t0)) as f32),
            (Some((_, p)), None) | (None, Some(&(_, p))) => p,
            (None, None) => self.handle.cursor(),
        }
    }

    fn update(&mut self, t: f64) {
        let active = t >= self.keys[0].0 && t < self.release;
        if active {
            // The cursor is finite: keys are checked when built.
            let _ = self.handle.move_to(self.cursor(t));
            if !self.handle.is_active() {
                self.handle.grab(self.handle.particle());
            }
        } else {
            self.handle.release();
        }
    }
}

/// The surface's sway.
#[derive(Debug, Clone, Copy)]
pub(super) struct Motion {
    pub(super) amplitude: Vec3,
    pub(super) period: f64,
}

impl Motion {
    fn offset(&self, t: f64) -> Vec3 {
        self.amplitude * (std::f64::consts::TAU * t / self.period).sin() as f32
    }
}

/// A surface translated by `offset`.
struct Moved<'a> {
    surface: &'a dyn Surface,
    offset: DVec3,
}

impl Surface for Moved<'_> {
    fn domain(&self) -> SurfaceDomain {
        self.surface.domain()
    }
    fn partials(&self, u: f64, v: f64) -> Partials {
        let p = self.surface.partials(u, v);
        Partials { point: p.point + self.offset, ..p }
    }
    fn normal(&self, u: f64, v: f64) -> DVec3 {
        self.surface.normal(u, v)
    }
}

/// What one [`Simulation::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct FrameReport {
    /// Simulated time at the end of the step (s).
    pub time: f64,
    /// Substeps taken.
    pub substeps: u32,
    /// The largest `length / rest − 1` over the warp and weft (cloth, skin)
    /// or link (rope, hair) constraints after the step.
    pub peak_stretch: f32,
    /// The largest `length / rest − 1` over the bias braces (cloth, skin;
    /// `None` for rope and hair).
    pub peak_bias_stretch: Option<f32>,
    /// The energy after the step.
    pub energy: Energy,
    /// Particle–collider contacts over the step's substeps (a particle
    /// touching in three substeps counts three times), and particle pairs
    /// pushed apart by self-collision.
    pub contacts: usize,
    /// The largest force any drag applied during the step (N).
    pub drag_force: f32,
}

/// A simulation built from a [`SimDescription`](super::SimDescription):
/// the body (cloth, skin, rope or hair), its colliders, wind, drags, the
/// surface's motion and self-collision.
///
/// Each [`step`](Self::step) moves the surface (skin targets, hair roots)
/// and the colliders with it to the step's end, and the drag cursors to
/// the step's middle, then takes one [`Solver::step_with`] under the wind
/// and the drags; the solver resolves the colliders and self-collision
/// after every substep's projection ([`Solver::set_colliders`]).
///
/// [`write_mesh`](Self::write_mesh) writes the current state with fixed
/// topology: cloth and skin as their lattice triangles; rope and hair as an
/// open tube of [`TUBE_SIDES`] sides per strand around the chain (radius:
/// the thickness, or 2 mm when it is 0), framed by parallel transport
/// along the strand so that it does not twist between frames.
#[derive(Debug, Clone)]
pub struct Simulation {
    kind: SimKind,
    body: Body,
    wind: Option<crate::sim::Wind>,
    drags: Vec<Drag>,
    motion: Option<Motion>,
    thickness: f32,
}

impl Simulation {
    /// The parts of a built description; the colliders and self-collision
    /// are the solver's already.
    pub(super) fn new(
        kind: SimKind,
        body: Body,
        wind: Option<crate::sim::Wind>,
        drags: Vec<Drag>,
        motion: Option<Motion>,
        thickness: f32,
    ) -> Self {
        Self { kind, body, wind, drags, motion, thickness }
    }

    /// The kind.
    #[must_use]
    pub fn kind(&self) -> SimKind {
        self.kind
    }

    /// The solver (particles, constraints, options, time).
    #[must_use]
    pub fn solver(&self) -> &Solver {
        self.body.solver()
    }

    /// The number of particles.
    #[must_use]
    pub fn particle_count(&self) -> usize {
        self.solver().particles().len()
    }

    /// Simulated time (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.solver().time()
    }

    /// The colliders.
    #[must_use]
    pub fn colliders(&self) -> &[Collider] {
        self.solver().colliders()
    }

    /// The collision margin (m).
    #[must_use]
    pub fn thickness(&self) -> f32 {
        self.thickness
    }

    /// Whether the surface (and the colliders with it) sways (`motion`).
    #[must_use]
    pub fn has_motion(&self) -> bool {
        self.motion.is_some()
    }

    /// The surface hair grows from and its current offset (the motion's
    /// translation at the current time; zero without motion), to draw it;
    /// `None` for the other kinds.
    #[must_use]
    pub fn root_surface(&self) -> Option<(&AnySurface, Vec3)> {
        match &self.body {
            Body::Hair { surface, .. } => {
                Some((surface, self.motion.map_or(Vec3::ZERO, |m| m.offset(self.time()))))
            }
            _ => None,
        }
    }

    /// The substeps a step of `dt` takes ([`Solver::substeps_for`]).
    ///
    /// # Errors
    /// [`Solver::substeps_for`]'s errors.
    pub fn substeps_for(&self, dt: f32) -> Result<u32, SimError> {
        self.solver().substeps_for(dt)
    }

    /// Advance by `dt` seconds (at most [`MAX_TIME_STEP`](crate::sim::MAX_TIME_STEP)); see the
    /// [type docs](Self).
    ///
    /// # Errors
    /// [`Solver::substeps_for`]'s errors (the state is unchanged then), and
    /// [`SimError::NotFinite`] when the moved surface has a non-finite point.
    pub fn step(&mut self, dt: f32) -> Result<FrameReport, SimError> {
        self.substeps_for(dt)?;
        let t0 = self.time();
        for d in &mut self.drags {
            d.handle.reset_record();
            d.update(t0 + 0.5 * f64::from(dt));
        }
        self.move_surface(t0 + f64::from(dt))?;
        let step = self.advance(dt)?;
        let (n, contacts) = (step.substeps, step.contacts + step.self_contacts);
        let drag_force = self.drags.iter().map(|d| d.handle.peak_force()).fold(0.0, f32::max);
        Ok(FrameReport { substeps: n, contacts, drag_force, ..self.report() })
    }

    /// The current state's figures: time, stretch and energy (the step's
    /// counts — substeps, contacts, drag force — are zero).
    #[must_use]
    pub fn report(&self) -> FrameReport {
        let s = self.solver();
        let stretch = |kinds: &[ConstraintKind]| {
            kinds
                .iter()
                .filter_map(|&k| s.max_stretch(k))
                .fold(None, |m: Option<f32>, r| Some(m.map_or(r, |m| m.max(r))))
        };
        let peak_stretch =
            stretch(&[ConstraintKind::Warp, ConstraintKind::Weft, ConstraintKind::Stretch])
                .map_or(0.0, |r| r - 1.0);
        let peak_bias_stretch = match self.kind {
            SimKind::Cloth | SimKind::Skin => stretch(&[ConstraintKind::Bias]).map(|r| r - 1.0),
            SimKind::Rope | SimKind::Hair => None,
        };
        FrameReport {
            time: s.time(),
            substeps: 0,
            peak_stretch,
            peak_bias_stretch,
            energy: s.energy(),
            contacts: 0,
            drag_force: 0.0,
        }
    }

    /// Move the skin's targets or the hair's roots to the surface at `t`.
    fn move_surface(&mut self, t: f64) -> Result<(), SimError> {
        let Some(m) = self.motion else {
            return Ok(());
        };
        let offset = m.offset(t);
        let pose = RigidTransform::from_translation(offset)?;
        for c in self.body.solver_mut().colliders_mut() {
            c.set_transform(pose);
        }
        match &mut self.body {
            Body::Skin(skin) => skin.transform_targets(&Affine3A::from_translation(offset)),
            Body::Hair { hair, surface } => {
                hair.follow(&Moved { surface: surface.as_dyn(), offset: offset.as_dvec3() })?;
            }
            Body::Cloth(_) | Body::Rope(_) => {}
        }
        Ok(())
    }

    /// One solver step of `dt` under the wind and the drags.
    fn advance(&mut self, dt: f32) -> Result<StepReport, SimError> {
        let mut fields: Vec<&mut dyn ForceField> = Vec::with_capacity(self.drags.len() + 1);
        if let Some(w) = &mut self.wind {
            fields.push(w);
        }
        for d in &mut self.drags {
            fields.push(&mut d.handle);
        }
        self.body.solver_mut().step_with(dt, &mut fields)
    }

    /// Write the current state into `mesh`, in place: see the
    /// [type docs](Self) for the topology.
    pub fn write_mesh(&self, mesh: &mut Mesh) {
        match &self.body {
            Body::Cloth(c) => c.write_mesh(mesh),
            Body::Skin(s) => s.write_mesh(mesh),
            Body::Rope(r) => write_tubes(std::iter::once(r.positions()), self.radius(), mesh),
            Body::Hair { hair, .. } => {
                write_tubes((0..hair.strand_count()).map(|k| hair.strand(k)), self.radius(), mesh);
            }
        }
    }

    fn radius(&self) -> f32 {
        if self.thickness > 0.0 {
            self.thickness
        } else {
            0.002
        }
    }
}

/// Open tubes of [`TUBE_SIDES`] sides and `radius` around each strand,
/// framed by parallel transport; the topology depends only on the strand
/// lengths.
pub(crate) fn write_tubes<'a>(
    strands: impl Iterator<Item = &'a [Vec3]>,
    radius: f32,
    mesh: &mut Mesh,
) {
    mesh.topology = Topology::TriangleList;
    mesh.positions.clear();
    mesh.normals.clear();
    mesh.uvs.clear();
    mesh.tangents.clear();
    mesh.indices.clear();
    let sides = TUBE_SIDES;
    let ring: Vec<(f32, f32)> =
        (0..sides).map(|j| (std::f32::consts::TAU * j as f32 / sides as f32).sin_cos()).collect();
    for strand in strands {
        let n = strand.len();
        if n < 2 {
            continue;
        }
        let base = mesh.positions.len() as u32;
        let tangent = |k: usize| {
            let (a, b) = (strand[k.saturating_sub(1)], strand[(k + 1).min(n - 1)]);
            (b - a).normalize_or(Vec3::Y)
        };
        let t0 = tangent(0);
        let mut normal = t0.any_orthonormal_vector();
        for k in 0..n {
            let t = tangent(k);
            normal = (normal - t * t.dot(normal)).normalize_or(t.any_orthonormal_vector());
            let binormal = t.cross(normal);
            for &(s, c) in &ring {
                let out = (normal * c + binormal * s).normalize_or(normal);
                mesh.positions.push(strand[k] + out * radius);
                mesh.normals.push(out);
            }
        }
        let s = sides as u32;
        for k in 0..(n - 1) as u32 {
            for j in 0..s {
                let a = base + k * s + j;
                let b = base + k * s + (j + 1) % s;
                let c = a + s;
                let d = b + s;
                mesh.indices.extend_from_slice(&[a, b, c, b, d, c]);
            }
        }
    }
}
