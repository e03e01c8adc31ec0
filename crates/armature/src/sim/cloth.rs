//! Cloth: a lattice of particles sampled from a surface, joined by warp,
//! weft, bias and bending constraints.
//!
//! Chapter 21 ("Modeling Techniques") of the game-mathematics book builds
//! cloth as a lattice of particles joined by springs, and observes that real
//! cloth barely stretches along its threads (warp and weft) but stretches
//! easily along the bias, the diagonal; that stiff springs in a coupled
//! lattice "spiral out of control" under explicit integration, and damping
//! makes it worse; and that the fix is rubber-like material with
//! cross-braces whose rest lengths are the flat lengths. Here the springs
//! are XPBD constraints ([`Solver`]): a compliance of zero is an
//! inextensible thread and stays stable at any step, and each family has its
//! own compliance ([`Fabric`]).
//!
//! ## The lattice
//!
//! [`Cloth::from_surface`] samples the surface on a `nu × nv` grid, evenly in
//! each parameter (particle `a·nv + b` at `(u_a, v_b)`, row-major by u like
//! [`Surface::sample_grid`]). Each cell gets
//!
//! * **warp** constraints along u (`(a, b)–(a+1, b)`) and **weft** along v
//!   (`(a, b)–(a, b+1)`),
//! * both **bias** cross-braces (`(a, b)–(a+1, b+1)` and `(a+1, b)–(a, b+1)`),
//! * **bending** by skip-one flexion braces (`(a, b)–(a+2, b)` and
//!   `(a, b)–(a, b+2)`).
//!
//! Rest lengths come from the sampled layout: the chord between neighbours,
//! and for a bending brace the sum of its two links, i.e. the length of the
//! brace when the fabric lies flat, so that the cloth's natural state is
//! flat, as fabric is. Skip-one braces were chosen over isometric bending
//! (Bergou et al. 2006) because they are distance constraints like the
//! others — one projection kernel, one colouring, a few nanoseconds each —
//! and because a flat rest state is exactly what isometric bending assumes
//! too; their cost is a weak coupling of bending to stretch, which the stiff
//! warp and weft hide.
//!
//! Compliances are given per metre of rest length ([`Fabric`]): a constraint
//! of rest `L` gets `α = L · fabric`, the compliance of a rod whose
//! stiffness `EA` is `1 / fabric`, so a finer lattice of the same fabric is
//! as stiff, not stiffer.
//!
//! Closed or degenerate directions are not welded: a sphere's seam and poles
//! give coincident particles, and constraints between coincident samples are
//! left out.

use super::constraint::{Constraint, ConstraintKind, Constraints};
use super::particles::Particles;
use super::solver::{ForceField, Solver, SolverOptions, StepReport};
use super::wind::{Wind, WindField, WindOptions};
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use crate::mesh::{Mesh, Topology};
use crate::surface::{Partials, Surface, SurfaceDomain};
use glam::{DVec3, Vec2, Vec3};

/// The compliances of a fabric's constraint families, per metre of rest
/// length (1/N: a constraint of rest `L` gets compliance `L · value` m/N).
/// Zero is inextensible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fabric {
    /// Along u, the warp threads.
    pub warp: f32,
    /// Along v, the weft threads.
    pub weft: f32,
    /// The diagonal cross-braces (shear).
    pub bias: f32,
    /// The skip-one bending braces.
    pub bend: f32,
}

impl Fabric {
    /// Woven cotton: nearly inextensible threads, a stiffer bias than a
    /// trellis, soft bending.
    pub const COTTON: Self = Self { warp: 1e-6, weft: 1e-6, bias: 1e-3, bend: 0.5 };
    /// A trellis (a lattice of stiff bars pinned at the crossings): rigid
    /// warp and weft, and a bias that gives easily, so cells shear into
    /// diamonds — the behaviour the chapter describes for real cloth,
    /// exaggerated.
    pub const TRELLIS: Self = Self { warp: 0.0, weft: 0.0, bias: 2.0, bend: 2.0 };
    /// Rubber: the same moderate compliance along threads and bias (the
    /// chapter's cross-braced rubber sheet), soft bending.
    pub const RUBBER: Self = Self { warp: 5e-3, weft: 5e-3, bias: 5e-3, bend: 0.5 };

    /// A fabric from its four compliances per metre.
    #[must_use]
    pub const fn new(warp: f32, weft: f32, bias: f32, bend: f32) -> Self {
        Self { warp, weft, bias, bend }
    }

    fn validate(&self) -> Result<(), SimError> {
        for (name, value) in [
            ("fabric.warp", self.warp),
            ("fabric.weft", self.weft),
            ("fabric.bias", self.bias),
            ("fabric.bend", self.bend),
        ] {
            crate::validate::non_negative(name, value.into())?;
        }
        Ok(())
    }
}

/// How heavy a cloth or skin is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mass {
    /// Total mass (kg), spread by area.
    Total(f32),
    /// Areal density (kg/m²): cotton shirting is about 0.1–0.2.
    Density(f32),
}

impl Mass {
    /// The areal density for a cloth of `area` m².
    fn density(self, area: f64) -> Result<f64, SimError> {
        let (name, value) = match self {
            Self::Total(m) => ("mass.total", m),
            Self::Density(d) => ("mass.density", d),
        };
        if !(value.is_finite() && value > 0.0) {
            return Err(ParameterError::Scalar {
                name,
                expected: "positive and finite",
                value: value.into(),
            }
            .into());
        }
        match self {
            Self::Total(m) => Ok(f64::from(m) / area),
            Self::Density(d) => Ok(f64::from(d)),
        }
    }
}

/// A particle of the lattice by its grid position: column `u` (along the
/// warp, `0..nu`) and row `v` (along the weft, `0..nv`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct GridIndex {
    /// Index along u.
    pub u: usize,
    /// Index along v.
    pub v: usize,
}

impl GridIndex {
    /// `(u, v)`.
    #[must_use]
    pub const fn new(u: usize, v: usize) -> Self {
        Self { u, v }
    }
}

/// How to build a [`Cloth`]. Build from [`ClothOptions::DEFAULT`] with the
/// `with_*` methods.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ClothOptions {
    /// Particles along u (≥ 2); default 32.
    pub nu: usize,
    /// Particles along v (≥ 2); default 32.
    pub nv: usize,
    /// The compliances; default [`Fabric::COTTON`].
    pub fabric: Fabric,
    /// The mass; default 0.15 kg/m².
    pub mass: Mass,
    /// Pinned particles; default none.
    pub pins: Vec<GridIndex>,
    /// Tether every free particle to this many of its nearest pins (0 = no
    /// tethers; default 0). A tether (compliance 0) keeps the particle within
    /// its rest distance of the pin — the chord in the sampled layout, exact
    /// for a flat cloth; for a curved one it is shorter than the distance
    /// along the fabric, so leave tethers off there.
    pub tethers: usize,
    /// The solver's settings; default [`SolverOptions::DEFAULT`] with
    /// velocity damping 1/s (air and the fabric's internal friction: without
    /// it the free edges of a nearly inextensible cloth crack like a whip,
    /// faster than one iteration per substep can hold their links).
    pub solver: SolverOptions,
}

impl ClothOptions {
    /// The defaults; see each field.
    pub const DEFAULT: Self = Self {
        nu: 32,
        nv: 32,
        fabric: Fabric::COTTON,
        mass: Mass::Density(0.15),
        pins: Vec::new(),
        tethers: 0,
        solver: SolverOptions::DEFAULT.with_damping(1.0),
    };

    /// With a `nu × nv` grid of particles.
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

    /// With these pins.
    #[must_use]
    pub fn with_pins(mut self, pins: impl Into<Vec<GridIndex>>) -> Self {
        self.pins = pins.into();
        self
    }

    /// With tethers to this many nearest pins.
    #[must_use]
    pub const fn with_tethers(mut self, tethers: usize) -> Self {
        self.tethers = tethers;
        self
    }

    /// With these solver settings.
    #[must_use]
    pub const fn with_solver(mut self, solver: SolverOptions) -> Self {
        self.solver = solver;
        self
    }
}

impl Default for ClothOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A flat parallelogram `origin + u·edge_u + v·edge_v` over the unit square.
#[derive(Debug, Clone, Copy)]
struct Parallelogram {
    origin: DVec3,
    edge_u: DVec3,
    edge_v: DVec3,
}

impl Surface for Parallelogram {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::UNIT
    }
    fn partials(&self, u: f64, v: f64) -> Partials {
        let (u, v) = SurfaceDomain::UNIT.clamp(u, v);
        Partials {
            point: self.origin + self.edge_u * u + self.edge_v * v,
            du: self.edge_u,
            dv: self.edge_v,
        }
    }
}

/// The sampled lattice shared by cloth and skin.
#[derive(Debug)]
pub(crate) struct Lattice {
    pub(crate) nu: usize,
    pub(crate) nv: usize,
    pub(crate) us: Vec<f64>,
    pub(crate) vs: Vec<f64>,
    pub(crate) positions: Vec<Vec3>,
    pub(crate) uvs: Vec<Vec2>,
    pub(crate) masses: Vec<f32>,
    pub(crate) constraints: Constraints,
    pub(crate) indices: Vec<u32>,
}

/// Sample `surface` on `nu × nv` and build the lattice's constraints,
/// masses and triangles.
pub(crate) fn lattice(
    surface: &(impl Surface + ?Sized),
    nu: usize,
    nv: usize,
    fabric: &Fabric,
    mass: Mass,
) -> Result<Lattice, SimError> {
    for (name, n) in [("nu", nu), ("nv", nv)] {
        if n < 2 {
            return Err(ParameterError::Count { name, expected: "at least 2", value: n }.into());
        }
    }
    let count = (nu as u64).saturating_mul(nv as u64);
    Limits::check("max_particles", "particles", count, Limits::current().max_particles as u64)?;
    let constraints_needed = count.saturating_mul(6);
    let max_c = Limits::current().max_constraints as u64;
    Limits::check("max_constraints", "constraints", constraints_needed, max_c)?;
    fabric.validate()?;
    let d = surface.domain();
    let lin = |n: usize, (a, b): (f64, f64)| -> Vec<f64> {
        (0..n)
            .map(|k| if k + 1 == n { b } else { a + (b - a) * k as f64 / (n - 1) as f64 })
            .collect()
    };
    let (us, vs) = (lin(nu, d.u), lin(nv, d.v));
    let mut points = Vec::new();
    surface.sample_points_grid(&us, &vs, &mut points);
    let mut positions = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let q = p.as_vec3();
        if !q.is_finite() || points.len() != nu * nv {
            return Err(SimError::NotFinite {
                field: "surface point",
                index: k,
                value: q.to_array(),
            });
        }
        positions.push(q);
    }
    let id = |a: usize, b: usize| (a * nv + b) as u32;
    let mut indices = Vec::with_capacity((nu - 1) * (nv - 1) * 6);
    let mut area = vec![0.0f64; nu * nv];
    let mut total_area = 0.0;
    for a in 0..nu - 1 {
        for b in 0..nv - 1 {
            let (p00, p10, p11, p01) = (id(a, b), id(a + 1, b), id(a + 1, b + 1), id(a, b + 1));
            for t in [[p00, p10, p11], [p00, p11, p01]] {
                indices.extend_from_slice(&t);
                let [x0, x1, x2] = t.map(|i| points[i as usize]);
                let ar = 0.5 * (x1 - x0).cross(x2 - x0).length();
                total_area += ar;
                for i in t {
                    area[i as usize] += ar / 3.0;
                }
            }
        }
    }
    if !(total_area > 0.0 && total_area.is_finite()) {
        return Err(SimError::Sample {
            what: format!("the surface's sampled area is {total_area} m²; cloth needs a positive, finite area"),
        });
    }
    let density = mass.density(total_area)?;
    let masses: Vec<f32> = area.iter().map(|a| (a * density) as f32).collect();
    let dist = |i: u32, j: u32| points[i as usize].distance(points[j as usize]);
    let mut constraints = Constraints::new();
    // Rest lengths below this are coincident samples (poles, collapsed edges).
    let tiny = 1e-9 * (total_area.sqrt()).max(1e-30);
    let mut add = |kind, i: u32, j: u32, rest: f64, per_metre: f32| {
        if rest > tiny && rest.is_finite() {
            let rest = rest as f32;
            constraints.push(Constraint::distance(kind, i, j, rest, rest * per_metre));
        }
    };
    use ConstraintKind::{Bend, Bias, Warp, Weft};
    for a in 0..nu - 1 {
        for b in 0..nv {
            add(Warp, id(a, b), id(a + 1, b), dist(id(a, b), id(a + 1, b)), fabric.warp);
        }
    }
    for a in 0..nu {
        for b in 0..nv - 1 {
            add(Weft, id(a, b), id(a, b + 1), dist(id(a, b), id(a, b + 1)), fabric.weft);
        }
    }
    for a in 0..nu - 1 {
        for b in 0..nv - 1 {
            add(Bias, id(a, b), id(a + 1, b + 1), dist(id(a, b), id(a + 1, b + 1)), fabric.bias);
        }
    }
    for a in 0..nu - 1 {
        for b in 0..nv - 1 {
            add(Bias, id(a + 1, b), id(a, b + 1), dist(id(a + 1, b), id(a, b + 1)), fabric.bias);
        }
    }
    for a in 0..nu.saturating_sub(2) {
        for b in 0..nv {
            let flat = dist(id(a, b), id(a + 1, b)) + dist(id(a + 1, b), id(a + 2, b));
            add(Bend, id(a, b), id(a + 2, b), flat, fabric.bend);
        }
    }
    for a in 0..nu {
        for b in 0..nv.saturating_sub(2) {
            let flat = dist(id(a, b), id(a, b + 1)) + dist(id(a, b + 1), id(a, b + 2));
            add(Bend, id(a, b), id(a, b + 2), flat, fabric.bend);
        }
    }
    let span = |x: f64, (a, b): (f64, f64)| ((x - a) / (b - a)) as f32;
    let mut uvs = Vec::with_capacity(nu * nv);
    for &u in &us {
        for &v in &vs {
            uvs.push(Vec2::new(span(u, d.u), span(v, d.v)));
        }
    }
    Ok(Lattice { nu, nv, us, vs, positions, uvs, masses, constraints, indices })
}

/// A cloth: a [`Solver`] over a lattice sampled from a surface, with the
/// mesh topology to draw it. See the [module docs](self).
///
/// ```
/// use armature::sim::{Cloth, ClothOptions, GridIndex};
/// use armature::mesh::Mesh;
/// use glam::Vec3;
/// let options = ClothOptions::DEFAULT
///     .with_grid(16, 16)
///     .with_pins([GridIndex::new(0, 15), GridIndex::new(15, 15)]);
/// // A 1 m square hanging in the x–y plane, pinned at its two top corners.
/// let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Y, &options)?;
/// for _ in 0..30 {
///     cloth.step(1.0 / 60.0)?;
/// }
/// let mut mesh = Mesh::new();
/// cloth.write_mesh(&mut mesh);
/// assert_eq!(mesh.vertex_count(), 256);
/// assert!(mesh.validate().is_ok());
/// # Ok::<(), armature::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Cloth {
    solver: Solver,
    nu: usize,
    nv: usize,
    uvs: Vec<Vec2>,
    indices: Vec<u32>,
    masses: Vec<f32>,
}

impl Cloth {
    /// Sample `surface` into a cloth as `options` say.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a grid below 2 × 2, a negative or
    /// non-finite fabric compliance or a non-positive mass;
    /// [`SimError::IndexOutOfRange`] for a pin off the grid (naming
    /// `pins[k].u` or `pins[k].v`); [`SimError::NotFinite`] for a non-finite
    /// surface point; [`SimError::Sample`] for a surface of zero area;
    /// [`SimError::Limit`] above [`Limits::max_particles`] or
    /// [`Limits::max_constraints`]; and [`Solver::new`]'s errors.
    pub fn from_surface(
        surface: &(impl Surface + ?Sized),
        options: &ClothOptions,
    ) -> Result<Self, SimError> {
        let lattice = lattice(surface, options.nu, options.nv, &options.fabric, options.mass)?;
        Self::from_lattice(lattice, options, None)
    }

    /// A flat parallelogram cloth `origin + s·edge_u + t·edge_v`, `s, t ∈
    /// [0, 1]` (m): `Cloth::rectangle(o, width·X, height·Y, …)` is a
    /// `width × height` rectangle in the x–y plane, u along x.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a non-finite or degenerate (parallel or
    /// zero) pair of edges, and [`Cloth::from_surface`]'s errors.
    pub fn rectangle(
        origin: Vec3,
        edge_u: Vec3,
        edge_v: Vec3,
        options: &ClothOptions,
    ) -> Result<Self, SimError> {
        for (name, v) in [("origin", origin), ("edge_u", edge_u), ("edge_v", edge_v)] {
            if !v.is_finite() {
                let value = v.as_dvec3().to_array().to_vec();
                return Err(ParameterError::Vector { name, expected: "finite", value }.into());
            }
        }
        if edge_u.cross(edge_v).length_squared() <= 0.0 {
            let value = edge_v.as_dvec3().to_array().to_vec();
            return Err(ParameterError::Vector {
                name: "edge_v",
                expected: "non-zero and not parallel to edge_u",
                value,
            }
            .into());
        }
        let surface = Parallelogram {
            origin: origin.as_dvec3(),
            edge_u: edge_u.as_dvec3(),
            edge_v: edge_v.as_dvec3(),
        };
        Self::from_surface(&surface, options)
    }

    /// Finish a lattice: pins, tethers, attachments (for skin), the solver.
    pub(crate) fn from_lattice(
        mut lattice: Lattice,
        options: &ClothOptions,
        attach: Option<f32>,
    ) -> Result<Self, SimError> {
        let (nu, nv) = (lattice.nu, lattice.nv);
        let mut pinned = Vec::with_capacity(options.pins.len());
        for (k, g) in options.pins.iter().enumerate() {
            pinned.push(grid_index(nu, nv, &format!("pins[{k}]"), *g)?);
        }
        let mut masses = lattice.masses.clone();
        for &p in &pinned {
            masses[p] = 0.0;
        }
        if options.tethers > 0 && !pinned.is_empty() {
            let x = &lattice.positions;
            let mut near: Vec<(f32, usize)> = Vec::with_capacity(pinned.len());
            for i in 0..x.len() {
                if masses[i] == 0.0 {
                    continue;
                }
                near.clear();
                near.extend(pinned.iter().map(|&p| (x[i].distance(x[p]), p)));
                near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                near.dedup_by_key(|e| e.1);
                for &(rest, p) in near.iter().take(options.tethers) {
                    if rest > 0.0 {
                        lattice.constraints.push(Constraint::distance(
                            ConstraintKind::Tether,
                            i as u32,
                            p as u32,
                            rest,
                            0.0,
                        ));
                    }
                }
            }
        }
        if let Some(compliance) = attach {
            for (i, &x) in lattice.positions.iter().enumerate() {
                lattice.constraints.attach(i as u32, x, 0.0, compliance);
            }
        }
        let particles = Particles::new(&lattice.positions, &masses)?;
        let solver = Solver::new(particles, lattice.constraints, &options.solver)?;
        Ok(Self {
            solver,
            nu,
            nv,
            uvs: lattice.uvs,
            indices: lattice.indices,
            masses: lattice.masses,
        })
    }

    /// The grid size `(nu, nv)`.
    #[must_use]
    pub fn grid(&self) -> (usize, usize) {
        (self.nu, self.nv)
    }

    /// The particle index of a grid position.
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`] off the grid.
    pub fn index(&self, g: GridIndex) -> Result<usize, SimError> {
        grid_index(self.nu, self.nv, "grid", g)
    }

    /// The solver (particles, constraints, energy, stretch).
    #[must_use]
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The solver, to change settings, positions, masses or targets.
    pub fn solver_mut(&mut self) -> &mut Solver {
        &mut self.solver
    }

    /// The particle positions (m).
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        self.solver.particles().positions()
    }

    /// The triangle list (indices into the particles), fixed for the cloth's life.
    #[must_use]
    pub fn triangles(&self) -> &[u32] {
        &self.indices
    }

    /// Pin the particle at `g` (mass 0).
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`] off the grid.
    pub fn pin(&mut self, g: GridIndex) -> Result<(), SimError> {
        let i = self.index(g)?;
        self.solver.set_mass(i, 0.0)
    }

    /// Free the particle at `g`, giving it back its mass from the layout.
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`] off the grid.
    pub fn unpin(&mut self, g: GridIndex) -> Result<(), SimError> {
        let i = self.index(g)?;
        self.solver.set_mass(i, self.masses[i])
    }

    /// Wind on this cloth's triangles.
    ///
    /// # Errors
    /// [`Wind::new`]'s errors.
    pub fn wind(&self, field: WindField, options: &WindOptions) -> Result<Wind, SimError> {
        Wind::new(&self.indices, self.positions().len(), field, options)
    }

    /// Advance by `dt` seconds ([`Solver::step`]).
    ///
    /// # Errors
    /// [`Solver::step`]'s errors.
    pub fn step(&mut self, dt: f32) -> Result<StepReport, SimError> {
        self.solver.step(dt)
    }

    /// Advance by `dt` seconds under `fields` ([`Solver::step_with`]).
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

    /// Write the cloth into `mesh` as a triangle list: positions, unit
    /// area-weighted vertex normals recomputed from the current positions
    /// (the sum of the adjacent triangles' cross products, normalised; zero
    /// for a vertex whose triangles have all collapsed), the
    /// layout's uvs, and the fixed indices. Tangents are cleared. After the
    /// first call into the same mesh nothing is reallocated: the arrays are
    /// rewritten in place.
    pub fn write_mesh(&self, mesh: &mut Mesh) {
        write_lattice_mesh(self.positions(), &self.uvs, &self.indices, mesh);
    }
}

/// The particle index of `g` on an `nu × nv` grid.
fn grid_index(nu: usize, nv: usize, field: &str, g: GridIndex) -> Result<usize, SimError> {
    if g.u >= nu {
        return Err(SimError::IndexOutOfRange {
            field: format!("{field}.u"),
            index: g.u,
            count: nu,
            what: "grid columns (nu)",
        });
    }
    if g.v >= nv {
        return Err(SimError::IndexOutOfRange {
            field: format!("{field}.v"),
            index: g.v,
            count: nv,
            what: "grid rows (nv)",
        });
    }
    Ok(g.u * nv + g.v)
}

/// Positions, area-weighted normals, uvs and indices into `mesh`, in place.
pub(crate) fn write_lattice_mesh(x: &[Vec3], uvs: &[Vec2], indices: &[u32], mesh: &mut Mesh) {
    mesh.topology = Topology::TriangleList;
    if mesh.indices != indices {
        mesh.indices.clear();
        mesh.indices.extend_from_slice(indices);
    }
    if mesh.uvs != uvs {
        mesh.uvs.clear();
        mesh.uvs.extend_from_slice(uvs);
    }
    mesh.tangents.clear();
    mesh.positions.clear();
    mesh.positions.extend_from_slice(x);
    mesh.normals.clear();
    mesh.normals.resize(x.len(), Vec3::ZERO);
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
        let n = (x[b] - x[a]).cross(x[c] - x[a]);
        if n.is_finite() {
            mesh.normals[a] += n;
            mesh.normals[b] += n;
            mesh.normals[c] += n;
        }
    }
    for n in &mut mesh.normals {
        *n = n.normalize_or_zero();
    }
}
