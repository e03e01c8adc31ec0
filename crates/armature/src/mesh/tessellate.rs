//! The one tessellator: any [`Surface`] into a [`Mesh`].
//!
//! Both modes produce a *conforming tensor grid* of parameter lines, so the
//! mesh is crack-free by construction — across knot spans, patch boundaries
//! and everywhere else: every edge is shared by exactly the two cells beside
//! it, there are no T-junctions.
//!
//! * **Uniform**: `u_segments × v_segments` cells.
//! * **Adaptive**: starting from the surface's [`Surface::parameter_breaks_into`]
//!   (knot lines, patch boundaries, the corners of a polyline profile), a u or
//!   v line is split where any cell beside it fails the chord-height
//!   (deflection) test — the distance between the surface and the triangles
//!   at edge midpoints and triangle centroids — or the angle test between
//!   corner normals. Splitting a whole line keeps the grid conforming.
//!
//! Closed directions ([`Surface::closure`]) are welded at the seam, and rows
//! or columns that collapse to one point (the poles of a sphere, the apex of a
//! cone) become one vertex, so closed surfaces give watertight meshes. Normals
//! come from the analytic partials ([`Surface::normal`]); triangles wind
//! counter-clockwise about them.
//!
//! # Budgets
//!
//! Every tessellation is bounded by a vertex budget, and adaptive ones also
//! by an evaluation budget ([`TessellationOptions::max_vertices`],
//! [`TessellationOptions::max_evaluations`], by default the [`Limits`] in
//! force). A uniform grid over the vertex budget is refused with
//! [`MeshError::Limit`] before anything is allocated.
//! Adaptive refinement stops before a round whose grid would pass either
//! budget, and then reports the deviation it reached with
//! [`Tessellation::converged`] `false`: a tolerance that cannot be met is
//! never reported as met.

use super::{stripify_grid, Mesh, Topology};
use crate::error::MeshError;
use crate::error::ParameterError;
use crate::limits::Limits;
use crate::surface::Surface;
use crate::validate;
use glam::{DVec3, Vec2};

mod uniform;

/// What the tessellator does; build with [`TessellationOptions::uniform`] or
/// [`TessellationOptions::adaptive`] and the `with_*` methods.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct TessellationOptions {
    /// Cells along u (uniform mode) or the minimum per break interval (adaptive).
    pub u_segments: usize,
    /// Cells along v (uniform mode) or the minimum per break interval (adaptive).
    pub v_segments: usize,
    /// Chord-height tolerance in model units; `None` means uniform.
    pub tolerance: Option<f64>,
    /// Largest angle between neighbouring vertex normals (radians) in adaptive mode.
    pub angle_tolerance: f64,
    /// Most parameter lines adaptive refinement *adds* in one direction,
    /// beyond the lines it starts from (every parameter break times the
    /// segments per interval, so that a polyline profile of N points keeps
    /// its N lines and can still be refined). A safety cap against one
    /// direction running away; the vertex budget is the real bound.
    pub max_lines: usize,
    /// The most grid vertices (`u lines × v lines`); `None`: the
    /// [`Limits::max_vertices`] in force. A value above that limit is
    /// lowered to it (raise the limit with [`Limits::scope`]).
    pub max_vertices: Option<usize>,
    /// The most surface evaluations of adaptive mode (grid points, deviation
    /// samples and crease normals over all rounds);
    /// `None`: the [`Limits::max_evaluations`] in force, which also caps a
    /// value given here.
    pub max_evaluations: Option<u64>,
    /// Weld the seam of closed directions and collapse poles (watertight). When
    /// off, seam vertices are duplicated so texture coordinates run 0 → 1.
    pub weld: bool,
    /// Output topology: a list, or strips in either form.
    pub topology: Topology,
    /// Which cells of a uniform grid have their chord deviation measured
    /// (adaptive mode measures every cell, and refuses anything else).
    pub deviation: DeviationMeasure,
}

/// How much of a uniform grid [`tessellate`] measures for
/// [`Tessellation::max_deviation`]. Each measured cell costs five surface
/// points (two edge midpoints, the diagonal's midpoint and two centroids),
/// which is most of a uniform tessellation's time when every cell is
/// measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DeviationMeasure {
    /// Every cell (the default): `max_deviation` is the largest over the grid.
    AllCells,
    /// The cell rows `0, n, 2n, …` only, for `1/n` of the cost: a sample,
    /// reported as such by [`Tessellation::measured_cells`]. It may miss the
    /// worst cell. `n` is between 1 and 65536.
    EveryNthRow(usize),
    /// None: [`Tessellation::max_deviation`] is NaN and
    /// [`Tessellation::measured_cells`] 0.
    Skip,
}

impl TessellationOptions {
    /// The defaults: a uniform 32 × 32 grid, welded, as a triangle list,
    /// within the [`Limits`] in force.
    pub const DEFAULT: Self = Self {
        u_segments: 32,
        v_segments: 32,
        tolerance: None,
        angle_tolerance: 0.35,
        max_lines: 4097,
        max_vertices: None,
        max_evaluations: None,
        weld: true,
        topology: Topology::TriangleList,
        deviation: DeviationMeasure::AllCells,
    };

    /// A uniform grid of `u × v` cells, evenly spaced over the domain. Unlike
    /// adaptive mode it does not put lines on [`Surface::parameter_breaks_into`]:
    /// a crease (a polyline corner) between two lines is cut.
    #[must_use]
    pub const fn uniform(u: usize, v: usize) -> Self {
        let mut o = Self::DEFAULT;
        o.u_segments = u;
        o.v_segments = v;
        o
    }

    /// Adaptive to a chord-height `tolerance` (model units).
    #[must_use]
    pub const fn adaptive(tolerance: f64) -> Self {
        let mut o = Self::DEFAULT;
        o.u_segments = 2;
        o.v_segments = 2;
        o.tolerance = Some(tolerance);
        o
    }

    /// Set the angle tolerance (radians) of adaptive mode.
    #[must_use]
    pub const fn with_angle_tolerance(mut self, radians: f64) -> Self {
        self.angle_tolerance = radians;
        self
    }

    /// Set welding.
    #[must_use]
    pub const fn with_weld(mut self, weld: bool) -> Self {
        self.weld = weld;
        self
    }

    /// Set the output topology.
    #[must_use]
    pub const fn with_topology(mut self, topology: Topology) -> Self {
        self.topology = topology;
        self
    }

    /// Set how much of a uniform grid's chord deviation is measured.
    #[must_use]
    pub const fn with_deviation(mut self, deviation: DeviationMeasure) -> Self {
        self.deviation = deviation;
        self
    }

    /// Set the vertex budget (at most the [`Limits::max_vertices`] in force).
    #[must_use]
    pub const fn with_max_vertices(mut self, vertices: usize) -> Self {
        self.max_vertices = Some(vertices);
        self
    }

    /// Set the evaluation budget (at most the [`Limits::max_evaluations`] in force).
    #[must_use]
    pub const fn with_max_evaluations(mut self, evaluations: u64) -> Self {
        self.max_evaluations = Some(evaluations);
        self
    }

    fn validate(&self) -> Result<(), MeshError> {
        let seg = |name, n: usize| {
            if n == 0 || n > 1 << 16 {
                Err(MeshError::from(ParameterError::Count {
                    name,
                    expected: "between 1 and 65536",
                    value: n,
                }))
            } else {
                Ok(())
            }
        };
        seg("u_segments", self.u_segments)?;
        seg("v_segments", self.v_segments)?;
        if let Some(t) = self.tolerance {
            validate::positive("tolerance", t)?;
            if self.deviation != DeviationMeasure::AllCells {
                return Err(ParameterError::Count {
                    name: "deviation row stride",
                    expected: "1 (DeviationMeasure::AllCells) in adaptive mode, which refines on \
                               every cell's deviation (Skip counts as 0)",
                    value: match self.deviation {
                        DeviationMeasure::EveryNthRow(n) => n,
                        _ => 0,
                    },
                }
                .into());
            }
        }
        if let DeviationMeasure::EveryNthRow(n) = self.deviation {
            seg("deviation row stride", n)?;
        }
        if !(self.angle_tolerance.is_finite() && self.angle_tolerance > 0.0) {
            return validate::scalar(
                "angle_tolerance",
                "positive and finite (radians)",
                self.angle_tolerance,
            );
        }
        if self.max_lines < 2 {
            return Err(ParameterError::Count {
                name: "max_lines",
                expected: "at least 2",
                value: self.max_lines,
            }
            .into());
        }
        Ok(())
    }
}

impl Default for TessellationOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What a tessellation produced, beside the mesh.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct Tessellation {
    /// The u parameter lines.
    pub us: Vec<f64>,
    /// The v parameter lines.
    pub vs: Vec<f64>,
    /// Vertex index of grid node `(a, b)` at `a * vs.len() + b`.
    pub vertex_map: Vec<u32>,
    /// The largest deviation between triangles and surface measured at edge
    /// midpoints and centroids of the [`measured_cells`](Self::measured_cells)
    /// of the final grid: every cell in adaptive mode and, by default, in
    /// uniform mode ([`TessellationOptions::deviation`]). NaN when nothing
    /// was measured ([`DeviationMeasure::Skip`]), so that no comparison with
    /// a tolerance passes.
    pub max_deviation: f64,
    /// The cells whose deviation `max_deviation` covers (of
    /// [`cells`](Self::cells)).
    pub measured_cells: u64,
    /// The chord-height tolerance asked for (`None`: uniform mode).
    pub tolerance: Option<f64>,
    /// Whether adaptive mode met its chord-height and angle tolerances within
    /// its budgets (always `true` in uniform mode, which asks for none). When
    /// `false`, `max_deviation` is the deviation reached, which may be above
    /// the tolerance.
    pub converged: bool,
    /// The surface evaluations spent (grid points, deviation samples and
    /// crease normals, over all refinement rounds).
    pub evaluations: u64,
}

impl Tessellation {
    /// The cells of the final grid, `(us.len() − 1)·(vs.len() − 1)`.
    #[must_use]
    pub fn cells(&self) -> u64 {
        (self.us.len().saturating_sub(1) * self.vs.len().saturating_sub(1)) as u64
    }
}

/// Tessellate `surface` into `mesh`, replacing what it held (its
/// allocations are kept; a mesh that already has the arrays of the same
/// uniform grid is overwritten in place). After an error `mesh` is empty.
///
/// ```
/// use armature::mesh::{tessellate, Mesh, TessellationOptions};
/// let sphere = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Y, 1.0)?;
/// let mut mesh = Mesh::new();
/// let t = tessellate(&sphere, &TessellationOptions::adaptive(1e-3), &mut mesh)?;
/// assert!(t.converged && t.max_deviation <= 1e-3);
/// assert_eq!(mesh.normals.len(), mesh.positions.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`MeshError::Parameter`] for out-of-range options;
/// [`MeshError::Limit`] for a uniform grid over the vertex budget, or a
/// starting grid of adaptive mode over the vertex or evaluation budget;
/// [`MeshError::SurfaceNotFinite`] if the surface evaluates to NaN or infinity;
/// [`MeshError::OutsideF32`] if it is finite but beyond the `f32` range of a
/// mesh; [`MeshError::ToleranceBelowPrecision`] for a tolerance finer than an
/// `f32` mesh of the surface can be; [`MeshError::IndexOverflow`] for more
/// vertices than 32-bit indices address (only where a program raised the
/// vertex limit that far).
pub fn tessellate<S: Surface + ?Sized>(
    surface: &S,
    options: &TessellationOptions,
    mesh: &mut Mesh,
) -> Result<Tessellation, MeshError> {
    let passes = Passes {
        grid: &|us, vs, p, n| surface.sample_grid(us, vs, p, n),
        measure: &|us, vs, g, k| measure(surface, us, vs, g, k),
        marks: &|us, vs, g, n, m| refine_marks(surface, us, vs, g, n, m),
        uniform: &|lines, k, weld, list, mesh| {
            uniform::uniform(surface, lines, k, weld, list, mesh)
        },
        par: false,
    };
    tessellate_with(surface, options, mesh, &passes)
}

/// [`tessellate`] on all threads of rayon's pool: the same mesh, bit for
/// bit. The grid samples (runs of u rows through [`Surface::sample_grid`]),
/// the refinement tests and the deviation measure (bands of rows) are
/// shared out; the refinement decisions, welding and indexing stay serial.
/// The budgets are the calling thread's [`Limits`].
///
/// # Errors
/// As [`tessellate`].
#[cfg(feature = "rayon")]
pub fn par_tessellate<S: Surface + Sync + ?Sized>(
    surface: &S,
    options: &TessellationOptions,
    mesh: &mut Mesh,
) -> Result<Tessellation, MeshError> {
    let passes = Passes {
        grid: &|us, vs, p, n| par_sample_grid(surface, us, vs, p, n),
        measure: &|us, vs, g, k| par_measure(surface, us, vs, g, k),
        marks: &|us, vs, g, n, m| par_refine_marks(surface, us, vs, g, n, m),
        uniform: &|lines, k, weld, list, mesh| {
            uniform::par_uniform(surface, lines, k, weld, list, mesh)
        },
        par: true,
    };
    tessellate_with(surface, options, mesh, &passes)
}

/// Most refinement rounds of adaptive mode (each splits lines in two, so
/// 64 rounds can shrink a cell by 2⁶⁴).
const MAX_ROUNDS: usize = 64;

/// Evaluations a refinement round spends per grid node: the point with its
/// partials, and about five deviation samples (two edge midpoints, the
/// diagonal midpoint and two centroids per cell).
const EVALS_PER_NODE: u64 = 6;

/// The budgets of one tessellation, from its options and the [`Limits`] in force.
#[derive(Debug, Clone, Copy)]
struct Budget {
    vertices: u64,
    evaluations: u64,
}

impl Budget {
    fn of(options: &TessellationOptions) -> Self {
        let limits = Limits::current();
        let vertices =
            options.max_vertices.map_or(limits.max_vertices, |n| n.min(limits.max_vertices));
        let evaluations = options
            .max_evaluations
            .map_or(limits.max_evaluations, |n| n.min(limits.max_evaluations));
        Self { vertices: vertices as u64, evaluations }
    }

    /// `Err` when a grid of `nodes` nodes is over a budget, or over what
    /// 32-bit indices address. The evaluation budget bounds adaptive
    /// refinement only: a uniform grid's cost is fixed by its vertices.
    fn admit(&self, nodes: u64, spent: u64, adaptive: bool) -> Result<(), MeshError> {
        Limits::check("max_vertices", "grid vertices (u lines × v lines)", nodes, self.vertices)?;
        if adaptive {
            Limits::check(
                "max_evaluations",
                "surface evaluations",
                spent.saturating_add(nodes.saturating_mul(EVALS_PER_NODE)),
                self.evaluations,
            )?;
        }
        if nodes > u64::from(u32::MAX) {
            return Err(MeshError::IndexOverflow { what: "vertices", count: nodes });
        }
        Ok(())
    }
}

/// The starting lines of one direction: `per` segments between consecutive
/// breaks (`breaks` ignored in uniform mode), counted with checked
/// arithmetic before they are allocated.
struct StartLines {
    knots: Vec<f64>,
    per: usize,
    count: u64,
}

impl StartLines {
    fn new((a, b): (f64, f64), breaks: &[f64], per: usize, uniform: bool) -> Self {
        let mut knots = vec![a];
        if !uniform {
            knots.extend(breaks.iter().copied().filter(|&x| x > a && x < b));
        }
        knots.push(b);
        let intervals = (knots.len() - 1) as u64;
        let count = intervals.saturating_mul(per as u64).saturating_add(1);
        Self { knots, per, count }
    }

    #[expect(clippy::cast_precision_loss, reason = "k < per ≤ 65536: exact in f64")]
    fn lines(&self) -> Vec<f64> {
        let per = self.per;
        let mut out = Vec::with_capacity((self.knots.len() - 1) * per + 1);
        for w in self.knots.windows(2) {
            for k in 0..per {
                out.push(w[0] + (w[1] - w[0]) * k as f64 / per as f64);
            }
        }
        out.push(self.knots[self.knots.len() - 1]);
        out
    }
}

/// The starting grid of a tessellation, admitted by the budget.
fn start_lines<S: Surface + ?Sized>(
    surface: &S,
    options: &TessellationOptions,
    budget: &Budget,
) -> Result<(Vec<f64>, Vec<f64>), MeshError> {
    let dom = surface.domain();
    let (mut ub, mut vb) = (Vec::new(), Vec::new());
    surface.parameter_breaks_into(&mut ub, &mut vb);
    let uniform = options.tolerance.is_none();
    let u = StartLines::new(dom.u, &ub, options.u_segments, uniform);
    let v = StartLines::new(dom.v, &vb, options.v_segments, uniform);
    budget.admit(u.count.saturating_mul(v.count), 0, !uniform)?;
    Ok((u.lines(), v.lines()))
}

/// The finest chord height an `f32` mesh of points up to `magnitude` can
/// meet: half a unit in the last place of `magnitude`, bounded by
/// `magnitude · 2⁻²⁴`.
fn f32_resolution(magnitude: f64) -> f64 {
    magnitude * f64::from(f32::EPSILON) * 0.5
}

/// The largest coordinate magnitude of `points`.
fn magnitude(points: &[DVec3]) -> f64 {
    points.iter().map(|p| p.abs().max_element()).fold(0.0, f64::max)
}

/// Refuse a tolerance finer than an `f32` mesh of `surface` can be, from
/// the grid the tessellation starts with (as [`tessellate`] does, before
/// any refinement): for an LOD chain to check its finest level first.
pub(crate) fn check_tolerance<S: Surface + ?Sized>(
    surface: &S,
    options: &TessellationOptions,
) -> Result<(), MeshError> {
    options.validate()?;
    let Some(tolerance) = options.tolerance else { return Ok(()) };
    let (us, vs) = start_lines(surface, options, &Budget::of(options))?;
    let mut points = Vec::new();
    surface.sample_points_grid(&us, &vs, &mut points);
    check_points(&us, &vs, &points, None)?;
    check_resolution(tolerance, &points)
}

/// `Err` for the first grid point (or normal) that is not finite, or not
/// finite as `f32`.
fn check_points(
    us: &[f64],
    vs: &[f64],
    points: &[DVec3],
    normals: Option<&[DVec3]>,
) -> Result<(), MeshError> {
    let normal_ok = |k: usize| normals.is_none_or(|n| n[k].is_finite());
    let bad = (0..points.len())
        .position(|k| !(points[k].is_finite() && normal_ok(k) && points[k].as_vec3().is_finite()));
    if let Some(k) = bad {
        let (u, v) = (us[k / vs.len()], vs[k % vs.len()]);
        let p = points[k];
        return Err(if p.is_finite() && normal_ok(k) {
            MeshError::OutsideF32 { u, v, point: p.to_array() }
        } else {
            MeshError::SurfaceNotFinite { u, v }
        });
    }
    Ok(())
}

fn check_resolution(tolerance: f64, points: &[DVec3]) -> Result<(), MeshError> {
    let magnitude = magnitude(points);
    let resolution = f32_resolution(magnitude);
    if tolerance < resolution {
        return Err(MeshError::ToleranceBelowPrecision { tolerance, resolution, magnitude });
    }
    Ok(())
}

/// [`tessellate`] with the given passes; `mesh` is left empty by an error.
fn tessellate_with<S: Surface + ?Sized>(
    surface: &S,
    options: &TessellationOptions,
    mesh: &mut Mesh,
    passes: &Passes<'_>,
) -> Result<Tessellation, MeshError> {
    let result = tessellate_grid(surface, options, mesh, passes);
    if result.is_err() {
        // Whatever was written before the error (over a reused mesh in
        // place, mixed with what it held) is not a mesh of the surface.
        mesh.clear();
    }
    result
}

/// The tessellation itself, which may leave `mesh` partly written on an error.
fn tessellate_grid<S: Surface + ?Sized>(
    surface: &S,
    options: &TessellationOptions,
    mesh: &mut Mesh,
    passes: &Passes<'_>,
) -> Result<Tessellation, MeshError> {
    options.validate()?;
    let budget = Budget::of(options);
    let (mut us, mut vs) = start_lines(surface, options, &budget)?;
    let stride = match options.deviation {
        DeviationMeasure::AllCells => 1,
        DeviationMeasure::EveryNthRow(k) => k,
        DeviationMeasure::Skip => 0,
    };
    let mut spent = 0u64;
    if options.tolerance.is_none() && uniform::applies(options.weld, surface.closure()) {
        let list = !matches!(options.topology, Topology::TriangleStrip(_));
        let scan = (passes.uniform)((&us, &vs), stride, options.weld, list, mesh)?;
        spent += scan.evaluations;
        if !scan.collapsed {
            return Ok(plain_uniform(us, vs, stride, scan, options, mesh));
        }
        // A row or column collapses: the general path welds it (and samples
        // the grid again, which `spent` counts).
    }
    let mut grid = Vec::new();
    let mut normals = Vec::new();
    // The starting grid's samples bound the surface: a surface beyond f32 or
    // a tolerance below f32 resolution is refused before any refinement.
    eval_grid(passes, &us, &vs, &mut grid, &mut normals, &mut spent)?;
    let mut measured_cells = ((us.len() - 1) * (vs.len() - 1)) as u64;
    let (max_deviation, converged) = match options.tolerance {
        None => {
            let mut deviation = 0.0;
            if stride > 0 {
                let evaluations;
                (deviation, evaluations) = (passes.measure)(&us, &vs, &grid, stride);
                spent += evaluations;
            }
            let report;
            (report, measured_cells) = uniform_report(us.len(), vs.len(), stride, deviation);
            (report, true)
        }
        Some(tol) => {
            check_resolution(tol, &grid)?;
            // The per-direction caps count from the starting lines.
            let cap_u = options.max_lines.saturating_add(us.len());
            let cap_v = options.max_lines.saturating_add(vs.len());
            let mut round = 0;
            loop {
                let mut marks = Marks::new(us.len(), vs.len(), tol, options.angle_tolerance);
                let (deviation, evaluations) =
                    (passes.marks)(&us, &vs, &grid, &normals, &mut marks);
                spent += evaluations;
                if !marks.any() {
                    break (deviation, true);
                }
                round += 1;
                if round >= MAX_ROUNDS {
                    break (deviation, false);
                }
                let nus = split(&us, &marks.su);
                let nvs = split(&vs, &marks.sv);
                let nodes = (nus.len() as u64).saturating_mul(nvs.len() as u64);
                if nus.len() > cap_u
                    || nvs.len() > cap_v
                    || budget.admit(nodes, spent, true).is_err()
                {
                    // The next round would pass a budget: report this grid honestly.
                    break (deviation, false);
                }
                us = nus;
                vs = nvs;
                eval_grid(passes, &us, &vs, &mut grid, &mut normals, &mut spent)?;
            }
        }
    };
    let vertex_map = build_mesh(surface, &us, &vs, &grid, &normals, options, passes.par, mesh)?;
    Ok(Tessellation {
        us,
        vs,
        vertex_map,
        max_deviation,
        measured_cells,
        tolerance: options.tolerance,
        converged,
        evaluations: spent,
    })
}

/// The deviation report of a uniform grid of `nu × nv` nodes measured on
/// every `stride`-th cell row ([`measured_bands`]) with the largest
/// `deviation` found: `(max_deviation, measured_cells)`, NaN and 0 when
/// nothing was measured (`stride` 0).
fn uniform_report(nu: usize, nv: usize, stride: usize, deviation: f64) -> (f64, u64) {
    if stride == 0 {
        return (f64::NAN, 0);
    }
    let cells = measured_bands(nu - 1, nv, stride).map(|(a0, a1)| ((a1 - a0) * (nv - 1)) as u64);
    (deviation, cells.sum())
}

/// The [`Tessellation`] of a uniform grid whose nodes are its vertices,
/// after [`uniform::uniform`] wrote the vertex arrays (and a triangle
/// list's indices) into `mesh`: the strips or fans of other topologies.
fn plain_uniform(
    us: Vec<f64>,
    vs: Vec<f64>,
    stride: usize,
    scan: uniform::Scan,
    options: &TessellationOptions,
    mesh: &mut Mesh,
) -> Tessellation {
    let (nu, nv) = (us.len(), vs.len());
    #[expect(
        clippy::cast_possible_truncation,
        reason = "nu · nv ≤ u32::MAX, admitted by `Budget::admit`"
    )]
    let vertex_map: Vec<u32> = (0..(nu * nv) as u32).collect();
    match options.topology {
        Topology::TriangleStrip(form) => {
            mesh.indices = stripify_grid(&vertex_map, nu, nv, form);
            mesh.topology = Topology::TriangleStrip(form);
        }
        Topology::TriangleFan => *mesh = mesh.to_triangle_fans(),
        Topology::TriangleList => {}
    }
    let (max_deviation, measured_cells) = uniform_report(nu, nv, stride, scan.deviation);
    Tessellation {
        us,
        vs,
        vertex_map,
        max_deviation,
        measured_cells,
        tolerance: None,
        converged: true,
        evaluations: scan.evaluations,
    }
}

/// Points and normals of the grid, row-major by u; every point finite and
/// within the `f32` range of a mesh.
fn eval_grid(
    passes: &Passes<'_>,
    us: &[f64],
    vs: &[f64],
    points: &mut Vec<DVec3>,
    normals: &mut Vec<DVec3>,
    spent: &mut u64,
) -> Result<(), MeshError> {
    (passes.grid)(us, vs, points, normals);
    *spent += points.len() as u64;
    check_points(us, vs, points, Some(normals))
}

fn split(lines: &[f64], marks: &[bool]) -> Vec<f64> {
    let mut out = Vec::with_capacity(lines.len() * 2);
    for (k, w) in lines.windows(2).enumerate() {
        out.push(w[0]);
        if marks[k] {
            out.push(0.5 * (w[0] + w[1]));
        }
    }
    out.push(lines[lines.len() - 1]);
    out
}

/// The deviations of one cell: (u-edges, v-edges, interior: diagonal and
/// centroids), point by point: the reference that the banded passes follow.
#[cfg(test)]
fn cell_errors<S: Surface + ?Sized>(
    s: &S,
    (ua, ub): (f64, f64),
    (va, vb): (f64, f64),
    [p00, p10, p01, p11]: [DVec3; 4],
) -> (f64, f64, f64) {
    let (um, vm) = (0.5 * (ua + ub), 0.5 * (va + vb));
    let d = |u: f64, v: f64, lin: DVec3| (s.point(u, v) - lin).length();
    let eu = d(um, va, (p00 + p10) * 0.5).max(d(um, vb, (p01 + p11) * 0.5));
    let ev = d(ua, vm, (p00 + p01) * 0.5).max(d(ub, vm, (p10 + p11) * 0.5));
    let (du, dv) = (ub - ua, vb - va);
    let ei = d(um, vm, (p10 + p01) * 0.5)
        .max(d(ua + du / 3.0, va + dv / 3.0, (p00 + p10 + p01) / 3.0))
        .max(d(ua + 2.0 * du / 3.0, va + 2.0 * dv / 3.0, (p01 + p10 + p11) / 3.0));
    (eu, ev, ei)
}

/// What a refinement round decides: which u and v intervals to split.
struct Marks {
    tol: f64,
    cos_max: f64,
    su: Vec<bool>,
    sv: Vec<bool>,
}

impl Marks {
    fn new(nu: usize, nv: usize, tol: f64, angle: f64) -> Self {
        Self { tol, cos_max: angle.cos(), su: vec![false; nu - 1], sv: vec![false; nv - 1] }
    }

    fn any(&self) -> bool {
        self.su.iter().any(|&x| x) || self.sv.iter().any(|&x| x)
    }
}

/// Rows of u per band in [`measure`] and [`refine_marks`]: at most
/// [`MEASURE_BAND`], fewer for long rows, so that a band's sample buffers
/// stay within about [`BAND_SAMPLES`] points.
fn band_rows(nv: usize) -> usize {
    (BAND_SAMPLES / nv.max(1)).clamp(1, MEASURE_BAND)
}

/// Rows of u per band at most: the sample buffers stay in cache and a
/// grid evaluator's per-call setup (the v basis) is shared by many rows.
const MEASURE_BAND: usize = 32;

/// About the most sample points of one band's buffer.
const BAND_SAMPLES: usize = 1 << 16;

/// The sample lines of [`cell_errors`] between consecutive parameter lines.
struct MeasureLines {
    um: Vec<f64>,
    vm: Vec<f64>,
    u1: Vec<f64>,
    v1: Vec<f64>,
    u2: Vec<f64>,
    v2: Vec<f64>,
}

impl MeasureLines {
    fn new(us: &[f64], vs: &[f64]) -> Self {
        let at = |l: &[f64], f: fn(f64, f64) -> f64| -> Vec<f64> {
            l.windows(2).map(|w| f(w[0], w[1])).collect()
        };
        let half = |a: f64, b: f64| 0.5 * (a + b);
        let third = |a: f64, b: f64| a + (b - a) / 3.0;
        let two_thirds = |a: f64, b: f64| a + 2.0 * (b - a) / 3.0;
        Self {
            um: at(us, half),
            vm: at(vs, half),
            u1: at(us, third),
            v1: at(vs, third),
            u2: at(us, two_thirds),
            v2: at(vs, two_thirds),
        }
    }
}

/// The largest deviation of [`cell_errors`] over all cells and the
/// evaluations spent, from the same sample points, taken as tensor grids
/// through [`Surface::sample_points_grid`] (every sample set of
/// `cell_errors` is one: u-edge midpoints `um × vs`, v-edge midpoints
/// `us × vm`, diagonal midpoints `um × vm` and the two centroids
/// `u⅓ × v⅓`, `u⅔ × v⅔`), in bands of [`band_rows`] cell rows; with a
/// `stride` above 1, only the cell rows `0, stride, 2·stride, …` (one band
/// each).
fn measure<S: Surface + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    g: &[DVec3],
    stride: usize,
) -> (f64, u64) {
    let lines = MeasureLines::new(us, vs);
    let mut buf = BandBuffers::default();
    measured_bands(us.len() - 1, vs.len(), stride).fold((0.0, 0), |(w, e), rows| {
        let (w1, e1) = band(s, us, vs, g, &lines, rows, &mut buf, None);
        (f64::max(w, w1), e + e1)
    })
}

/// The bands `(a0, a1)` of cell rows that [`measure`] samples among
/// `cell_rows` rows: all of them in bands of [`band_rows`], or with a
/// `stride` above 1 the single rows `0, stride, 2·stride, …`.
fn measured_bands(
    cell_rows: usize,
    nv: usize,
    stride: usize,
) -> impl Iterator<Item = (usize, usize)> + Clone {
    let step = if stride > 1 { stride } else { band_rows(nv) };
    let width = if stride > 1 { 1 } else { step };
    (0..cell_rows).step_by(step).map(move |a0| (a0, (a0 + width).min(cell_rows)))
}

/// [`measure`] with its bands shared out across rayon's pool.
#[cfg(feature = "rayon")]
fn par_measure<S: Surface + Sync + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    g: &[DVec3],
    stride: usize,
) -> (f64, u64) {
    use rayon::prelude::*;
    let lines = MeasureLines::new(us, vs);
    let bands: Vec<(usize, usize)> = measured_bands(us.len() - 1, vs.len(), stride).collect();
    bands
        .into_par_iter()
        .map_init(BandBuffers::default, |buf, rows| band(s, us, vs, g, &lines, rows, buf, None))
        .reduce(|| (0.0, 0), |(w0, e0), (w1, e1)| (f64::max(w0, w1), e0 + e1))
}

/// The refinement marks of one round on the grid `g` with its `normals`, the largest deviation measured and the evaluations spent.
///
/// A u interval is split where a u-edge beside it deviates by more than the
/// tolerance or the normals across it bend by more than the angle; a v
/// interval likewise; a cell whose edges pass but whose interior (diagonal
/// midpoint or centroids) fails splits both. The samples are those of
/// [`measure`], so the deviation of the round that converges is the
/// deviation of the final grid.
fn refine_marks<S: Surface + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    g: &[DVec3],
    normals: &[DVec3],
    m: &mut Marks,
) -> (f64, u64) {
    let lines = MeasureLines::new(us, vs);
    let rows = band_rows(vs.len());
    let mut buf = BandBuffers::default();
    let (mut worst, mut spent) = (0.0, 0);
    for a0 in (0..us.len() - 1).step_by(rows) {
        let a1 = (a0 + rows).min(us.len() - 1);
        let mut band_marks = BandMarks {
            tol: m.tol,
            cos_max: m.cos_max,
            normals,
            su: &mut m.su[a0..a1],
            sv: &mut m.sv,
        };
        let (w, e) = band(s, us, vs, g, &lines, (a0, a1), &mut buf, Some(&mut band_marks));
        worst = f64::max(worst, w);
        spent += e;
    }
    (worst, spent)
}

/// [`refine_marks`] with its bands shared out across rayon's pool: the same
/// marks (u marks per band, v marks or-ed together) and the same deviation.
#[cfg(feature = "rayon")]
fn par_refine_marks<S: Surface + Sync + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    g: &[DVec3],
    normals: &[DVec3],
    m: &mut Marks,
) -> (f64, u64) {
    use rayon::prelude::*;
    let lines = MeasureLines::new(us, vs);
    let rows = band_rows(vs.len());
    let (tol, cos_max, nv) = (m.tol, m.cos_max, vs.len());
    let (worst, spent, sv) =
        m.su.par_chunks_mut(rows)
            .enumerate()
            .map_init(BandBuffers::default, |buf, (k, su)| {
                let mut sv = vec![false; nv - 1];
                let mut band_marks = BandMarks { tol, cos_max, normals, su, sv: &mut sv };
                let a0 = k * rows;
                let a1 = (a0 + rows).min(us.len() - 1);
                let (w, e) = band(s, us, vs, g, &lines, (a0, a1), buf, Some(&mut band_marks));
                (w, e, sv)
            })
            .reduce(
                || (0.0, 0, vec![false; nv - 1]),
                |(w0, e0, mut s0), (w1, e1, s1)| {
                    s0.iter_mut().zip(&s1).for_each(|(a, &b)| *a |= b);
                    (f64::max(w0, w1), e0 + e1, s0)
                },
            );
    m.sv.iter_mut().zip(&sv).for_each(|(a, &b)| *a |= b);
    (worst, spent)
}

/// One band's view of the marks: its own rows of u marks, and v marks.
struct BandMarks<'a> {
    tol: f64,
    cos_max: f64,
    normals: &'a [DVec3],
    su: &'a mut [bool],
    sv: &'a mut [bool],
}

/// Scratch of one band: samples and the squared deviations ([`dist2`]) of
/// its edges and cells.
#[derive(Default)]
struct BandBuffers {
    points: Vec<DVec3>,
    /// u-edge `(a, b)`–`(a + 1, b)` at `r * nv + b`.
    eu: Vec<f64>,
    /// v-edge `(a, b)`–`(a, b + 1)` at `r * (nv - 1) + b`, rows `a0..=a1`.
    ev: Vec<f64>,
    /// Interior of cell `(a, b)` at `r * (nv - 1) + b`.
    ei: Vec<f64>,
    /// One row's linear interpolants, flat (x, y, z per sample).
    lin: Vec<f64>,
}

/// The squared deviations ([`dist2`]) of the samples `q` from their linear
/// interpolants, given flat (x, y, z per sample) in `lin`.
fn deviations2<'a>(q: &'a [DVec3], lin: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
    q.iter()
        .zip(lin.chunks_exact(3))
        .map(|(q, l)| dist2(DVec3::new(q.x - l[0], q.y - l[1], q.z - l[2])))
}

/// The squared deviation of a sample from its linear interpolant; NaN
/// counts as infinitely far (a sample that is not finite is never within
/// tolerance). The bands keep squares and take one square root per
/// comparison or maximum: the square root is monotone and correctly
/// rounded, so `√max(a, b) = max(√a, √b)` exactly, and the deviations are
/// those of `length`, bit for bit.
fn dist2(d: DVec3) -> f64 {
    let l = d.length_squared();
    if l.is_nan() {
        f64::INFINITY
    } else {
        l
    }
}

/// The largest deviation over the cells of rows `a0 .. a1`, the
/// evaluations spent, and, with `marks`, the refinement marks of those cells.
fn band<S: Surface + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    g: &[DVec3],
    l: &MeasureLines,
    (a0, a1): (usize, usize),
    buf: &mut BandBuffers,
    marks: Option<&mut BandMarks<'_>>,
) -> (f64, u64) {
    let nv = vs.len();
    let rows = a1 - a0;
    let mut spent = 0u64;
    let flat = |a: usize| -> &[f64] { bytemuck::cast_slice(&g[a * nv..(a + 1) * nv]) };
    // u-edge midpoints: (um[a], vs[b]) against the edge (a, b)–(a + 1, b).
    s.sample_points_grid(&l.um[a0..a1], vs, &mut buf.points);
    spent += buf.points.len() as u64;
    buf.eu.clear();
    for (r, a) in (a0..a1).enumerate() {
        let (g0, g1) = (flat(a), flat(a + 1));
        buf.lin.clear();
        buf.lin.extend(g0.iter().zip(g1).map(|(x0, x1)| (x0 + x1) * 0.5));
        let row = &buf.points[r * nv..(r + 1) * nv];
        buf.eu.extend(deviations2(row, &buf.lin));
    }
    // v-edge midpoints on the band's rows a0..=a1.
    s.sample_points_grid(&us[a0..=a1], &l.vm, &mut buf.points);
    spent += buf.points.len() as u64;
    buf.ev.clear();
    for (r, a) in (a0..=a1).enumerate() {
        let g0 = flat(a);
        buf.lin.clear();
        buf.lin.extend(g0.iter().zip(&g0[3..]).map(|(x0, x1)| (x0 + x1) * 0.5));
        let row = &buf.points[r * (nv - 1)..(r + 1) * (nv - 1)];
        buf.ev.extend(deviations2(row, &buf.lin));
    }
    // Interior: the diagonal's midpoint and the two centroids.
    buf.ei.clear();
    buf.ei.resize(rows * (nv - 1), 0.0);
    for (uu, vv, which) in [(&l.um, &l.vm, 0), (&l.u1, &l.v1, 1), (&l.u2, &l.v2, 2)] {
        s.sample_points_grid(&uu[a0..a1], vv, &mut buf.points);
        spent += buf.points.len() as u64;
        for (r, a) in (a0..a1).enumerate() {
            // Flat, x y z per node: node (a, b + 1) is three past (a, b).
            let (g0, g1) = (flat(a), flat(a + 1));
            let (p00, p10, p01, p11) = (g0, g1, &g0[3..], &g1[3..]);
            buf.lin.clear();
            match which {
                0 => buf.lin.extend(p10.iter().zip(p01).map(|(x10, x01)| (x10 + x01) * 0.5)),
                1 => buf.lin.extend(
                    p00.iter().zip(p10).zip(p01).map(|((x00, x10), x01)| (x00 + x10 + x01) / 3.0),
                ),
                _ => buf.lin.extend(
                    p01.iter().zip(p10).zip(p11).map(|((x01, x10), x11)| (x01 + x10 + x11) / 3.0),
                ),
            }
            let row = &buf.points[r * (nv - 1)..(r + 1) * (nv - 1)];
            let out = &mut buf.ei[r * (nv - 1)..(r + 1) * (nv - 1)];
            for (e, d) in out.iter_mut().zip(deviations2(row, &buf.lin)) {
                *e = e.max(d);
            }
        }
    }
    let worst = buf.eu.iter().chain(&buf.ev).chain(&buf.ei).copied().fold(0.0, f64::max).sqrt();
    if let Some(m) = marks {
        spent += band_marks(s, us, vs, a0, a1, buf, m);
    }
    (worst, spent)
}

/// Mark the cells of rows `a0..a1` from the band's deviations and the
/// normals; returns the normal evaluations of the crease test.
fn band_marks<S: Surface + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    a0: usize,
    a1: usize,
    buf: &BandBuffers,
    m: &mut BandMarks<'_>,
) -> u64 {
    let nv = vs.len();
    let normals = m.normals;
    let mut spent = 0u64;
    let idx = |i: usize, j: usize| i * nv + j;
    let bends = |n: [DVec3; 4]| {
        let [n00, n10, n01, n11] = n;
        (
            n00.dot(n10) < m.cos_max || n01.dot(n11) < m.cos_max,
            n00.dot(n01) < m.cos_max || n10.dot(n11) < m.cos_max,
        )
    };
    for (r, a) in (a0..a1).enumerate() {
        for b in 0..nv - 1 {
            let eu = buf.eu[r * nv + b].max(buf.eu[r * nv + b + 1]).sqrt();
            let ev = buf.ev[r * (nv - 1) + b].max(buf.ev[(r + 1) * (nv - 1) + b]).sqrt();
            let ei = buf.ei[r * (nv - 1) + b].sqrt();
            let corner = [idx(a, b), idx(a + 1, b), idx(a, b + 1), idx(a + 1, b + 1)];
            let (mut bend_u, mut bend_v) = bends(corner.map(|k| normals[k]));
            if bend_u || bend_v {
                // Confirm with normals just inside the cell's corners: at a
                // crease (a polyline corner, a C0 knot line) a grid vertex
                // carries one side's normal, and each cell must see its own.
                let (ua, ub, va, vb) = (us[a], us[a + 1], vs[b], vs[b + 1]);
                let (eu_, ev_) = (1e-7 * (ub - ua), 1e-7 * (vb - va));
                let inner = |(i, j): (usize, usize), k: usize| {
                    let u = if i == a { ua + eu_ } else { ub - eu_ };
                    let v = if j == b { va + ev_ } else { vb - ev_ };
                    let n = s.normal(u, v);
                    if n.is_finite() {
                        n
                    } else {
                        normals[k]
                    }
                };
                let cells = [(a, b), (a + 1, b), (a, b + 1), (a + 1, b + 1)];
                (bend_u, bend_v) = bends(std::array::from_fn(|c| inner(cells[c], corner[c])));
                spent += 4;
            }
            if eu > m.tol || bend_u {
                m.su[r] = true;
            }
            if ev > m.tol || bend_v {
                m.sv[b] = true;
            }
            if ei > m.tol && eu <= m.tol && ev <= m.tol {
                m.su[r] = true;
                m.sv[b] = true;
            }
        }
    }
    spent
}

/// [`Surface::sample_grid`] with runs of u rows shared out across rayon's pool.
#[cfg(feature = "rayon")]
fn par_sample_grid<S: Surface + Sync + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    points: &mut Vec<DVec3>,
    normals: &mut Vec<DVec3>,
) {
    use rayon::prelude::*;
    // A few runs per thread, so that an uneven share evens out.
    let rows = us.len().div_ceil(4 * rayon::current_num_threads()).max(1);
    let m = vs.len();
    points.resize(us.len() * m, DVec3::ZERO);
    normals.resize(us.len() * m, DVec3::ZERO);
    points
        .par_chunks_mut(rows * m)
        .zip(normals.par_chunks_mut(rows * m))
        .zip(us.par_chunks(rows))
        .for_each(|((po, no), u)| {
            let (mut p, mut n) = (Vec::new(), Vec::new());
            s.sample_grid(u, vs, &mut p, &mut n);
            po.copy_from_slice(&p);
            no.copy_from_slice(&n);
        });
}

/// Samples points and normals on `us × vs` (as [`Surface::sample_grid`]).
type GridPass<'a> = dyn Fn(&[f64], &[f64], &mut Vec<DVec3>, &mut Vec<DVec3>) + 'a;
/// The chord deviation of a sampled grid, on every `stride`-th cell row, and
/// the evaluations spent (as [`measure`]).
type MeasurePass<'a> = dyn Fn(&[f64], &[f64], &[DVec3], usize) -> (f64, u64) + 'a;
/// The refinement marks of a sampled grid (as [`refine_marks`]).
type MarksPass<'a> = dyn Fn(&[f64], &[f64], &[DVec3], &[DVec3], &mut Marks) -> (f64, u64) + 'a;

/// The fused uniform pass (as [`uniform::uniform`]): the lines, the
/// deviation stride, whether to weld, whether to index a triangle list.
type UniformPass<'a> =
    dyn Fn((&[f64], &[f64]), usize, bool, bool, &mut Mesh) -> Result<uniform::Scan, MeshError> + 'a;

/// The grid passes of a tessellation: serial, or across rayon's pool.
struct Passes<'a> {
    grid: &'a GridPass<'a>,
    measure: &'a MeasurePass<'a>,
    marks: &'a MarksPass<'a>,
    uniform: &'a UniformPass<'a>,
    /// Whether the mesh arrays of an unwelded grid are written across rayon's pool.
    par: bool,
}

/// The unwelded grid's mesh (every node its own vertex, in grid order) as a
/// triangle list, the arrays written in parallel runs of rows: the same mesh
/// as the serial path of [`build_mesh`].
#[cfg(feature = "rayon")]
fn par_plain_mesh(
    us: &[f64],
    vs: &[f64],
    g: &[DVec3],
    normals: &[DVec3],
    (u0, du): (f64, f64),
    tex_v: &[f32],
    count: u32,
    mesh: &mut Mesh,
) -> Vec<u32> {
    use rayon::prelude::*;
    let (nu, nv) = (us.len(), vs.len());
    let rows = nu.div_ceil(4 * rayon::current_num_threads()).max(1);
    mesh.positions.resize(nu * nv, glam::Vec3::ZERO);
    mesh.normals.resize(nu * nv, glam::Vec3::ZERO);
    mesh.uvs.resize(nu * nv, Vec2::ZERO);
    mesh.positions.par_chunks_mut(rows * nv).zip(g.par_chunks(rows * nv)).for_each(|(o, i)| {
        o.iter_mut().zip(i).for_each(|(o, i)| *o = i.as_vec3());
    });
    mesh.normals.par_chunks_mut(rows * nv).zip(normals.par_chunks(rows * nv)).for_each(|(o, i)| {
        o.iter_mut().zip(i).for_each(|(o, i)| *o = i.as_vec3());
    });
    mesh.uvs.par_chunks_mut(nv).zip(us.par_iter()).for_each(|(o, &u)| {
        let tu = tex((u - u0) / du);
        o.iter_mut().zip(tex_v).for_each(|(o, &tv)| *o = Vec2::new(tu, tv));
    });
    let per_row = 6 * (nv - 1);
    mesh.indices.resize((nu - 1) * per_row, 0);
    mesh.indices.par_chunks_mut(per_row).enumerate().for_each(|(a, out)| {
        #[expect(
            clippy::cast_possible_truncation,
            reason = "(a + 1) · nv ≤ nu · nv = count, a u32 (checked by build_mesh)"
        )]
        let (r0, r1) = ((a * nv) as u32, ((a + 1) * nv) as u32);
        for (b, t) in (0u32..).zip(out.chunks_exact_mut(6)) {
            let (v00, v01, v10, v11) = (r0 + b, r0 + b + 1, r1 + b, r1 + b + 1);
            t.copy_from_slice(&[v00, v10, v01, v01, v10, v11]);
        }
    });
    mesh.topology = Topology::TriangleList;
    (0..count).into_par_iter().collect()
}

/// A texture coordinate in `[0, 1]` as `f32`.
#[expect(
    clippy::cast_possible_truncation,
    reason = "a value in [0, 1]: f32 rounds it, no overflow"
)]
fn tex(x: f64) -> f32 {
    x as f32
}

fn build_mesh<S: Surface + ?Sized>(
    s: &S,
    us: &[f64],
    vs: &[f64],
    g: &[DVec3],
    normals: &[DVec3],
    opts: &TessellationOptions,
    par: bool,
    mesh: &mut Mesh,
) -> Result<Vec<u32>, MeshError> {
    mesh.clear();
    let (nu, nv) = (us.len(), vs.len());
    // Every vertex index is below the node count, so this one check covers
    // them all (and keeps them below the strip restart index u32::MAX).
    let count = u32::try_from(nu * nv)
        .map_err(|_| MeshError::IndexOverflow { what: "vertices", count: (nu * nv) as u64 })?;
    let dom = s.domain();
    let closure = s.closure();
    let scale = g.iter().map(|p| p.abs().max_element()).fold(1e-300, f64::max);
    let eps = 1e-12 * scale.max(1.0);
    let same = |p: DVec3, q: DVec3| (p - q).length() <= eps;
    // Which rows (fixed a, all b) and columns (fixed b, all a) collapse to a point.
    let row_collapsed: Vec<bool> =
        (0..nu).map(|a| (1..nv).all(|b| same(g[a * nv], g[a * nv + b]))).collect();
    let col_collapsed: Vec<bool> =
        (0..nv).map(|b| (1..nu).all(|a| same(g[b], g[a * nv + b]))).collect();
    let weld = opts.weld;
    // The seams, decided once (not per vertex of the last row or column).
    let seam_u = weld && closure.u && (0..nv).all(|j| same(g[j], g[(nu - 1) * nv + j]));
    let seam_v = weld && closure.v && (0..nu).all(|i| same(g[i * nv], g[i * nv + nv - 1]));
    let canonical = |a: usize, b: usize| -> (usize, usize) {
        let mut a = a;
        let mut b = b;
        if weld {
            if seam_u && a == nu - 1 {
                a = 0;
            }
            if seam_v && b == nv - 1 {
                b = 0;
            }
            if col_collapsed[b] {
                a = 0;
            }
            if row_collapsed[a] {
                b = 0;
            }
        }
        (a, b)
    };
    let (du, dv) = (dom.u.1 - dom.u.0, dom.v.1 - dom.v.0);
    let tex_v: Vec<f32> = vs.iter().map(|&v| tex((v - dom.v.0) / dv)).collect();
    let plain = !weld
        || (!seam_u
            && !seam_v
            && !row_collapsed.iter().any(|&x| x)
            && !col_collapsed.iter().any(|&x| x));
    #[cfg(feature = "rayon")]
    if plain && par && opts.topology == Topology::TriangleList {
        return Ok(par_plain_mesh(us, vs, g, normals, (dom.u.0, du), &tex_v, count, mesh));
    }
    #[cfg(not(feature = "rayon"))]
    let _ = par;
    let map: Vec<u32> = if plain {
        // Nothing welds: every node is its own vertex, in grid order.
        mesh.positions.extend(g.iter().map(|p| p.as_vec3()));
        mesh.normals.extend(normals.iter().map(|n| n.as_vec3()));
        mesh.uvs.reserve(nu * nv);
        for &u in us {
            let tu = tex((u - dom.u.0) / du);
            mesh.uvs.extend(tex_v.iter().map(|&tv| Vec2::new(tu, tv)));
        }
        (0..count).collect()
    } else {
        let mut map = vec![u32::MAX; nu * nv];
        for a in 0..nu {
            for b in 0..nv {
                let (ca, cb) = canonical(a, b);
                let k = ca * nv + cb;
                if map[k] == u32::MAX {
                    map[k] = u32::try_from(mesh.positions.len()).map_err(|_| {
                        MeshError::IndexOverflow { what: "vertices", count: u64::from(count) }
                    })?;
                    mesh.positions.push(g[k].as_vec3());
                    mesh.normals.push(normals[k].as_vec3());
                    mesh.uvs.push(Vec2::new(tex((us[ca] - dom.u.0) / du), tex_v[cb]));
                }
                map[a * nv + b] = map[k];
            }
        }
        map
    };
    match opts.topology {
        Topology::TriangleStrip(form) => {
            mesh.indices = stripify_grid(&map, nu, nv, form);
            mesh.topology = Topology::TriangleStrip(form);
        }
        _ => {
            mesh.indices.reserve((nu - 1) * (nv - 1) * 6);
            if plain {
                // No collapsed rows or columns: no degenerate triangles to drop.
                for (r0, r1) in map.chunks_exact(nv).zip(map.chunks_exact(nv).skip(1)) {
                    for ((a0, a1), (b0, b1)) in r0.iter().zip(&r0[1..]).zip(r1.iter().zip(&r1[1..]))
                    {
                        let (v00, v01, v10, v11) = (*a0, *a1, *b0, *b1);
                        mesh.indices.extend_from_slice(&[v00, v10, v01, v01, v10, v11]);
                    }
                }
            }
            for a in 0..if plain { 0 } else { nu - 1 } {
                for b in 0..nv - 1 {
                    let (v00, v10) = (map[a * nv + b], map[(a + 1) * nv + b]);
                    let (v01, v11) = (map[a * nv + b + 1], map[(a + 1) * nv + b + 1]);
                    for t in [[v00, v10, v01], [v01, v10, v11]] {
                        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                            mesh.indices.extend_from_slice(&t);
                        }
                    }
                }
            }
            if opts.topology == Topology::TriangleFan {
                *mesh = mesh.to_triangle_fans();
            }
        }
    }
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_support::{assert_watertight, signed_volume};
    use crate::mesh::StripForm;
    use crate::surface::{sphere, torus, NurbsSurface};
    use std::collections::HashMap;

    #[test]
    fn closed_surfaces_are_watertight_with_outward_winding() {
        let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        let t = torus(DVec3::ZERO, DVec3::Z, 2.0, 0.5).unwrap();
        for opts in [TessellationOptions::uniform(24, 12), TessellationOptions::adaptive(1e-3)] {
            for (name, surf, exact) in [
                ("sphere", &s, 4.0 / 3.0 * std::f64::consts::PI),
                ("torus", &t, 2.0 * std::f64::consts::PI.powi(2) * 2.0 * 0.25),
            ] {
                let mut m = Mesh::new();
                tessellate(surf, &opts, &mut m).unwrap();
                m.validate().unwrap();
                assert_watertight(&m);
                let vol = signed_volume(&m);
                assert!(
                    vol > 0.0 && (vol - exact).abs() < 0.1 * exact,
                    "{name}: volume {vol} vs {exact}"
                );
                // Triangle winding agrees with the vertex normals.
                for tri in m.triangles() {
                    let [a, b, c] = tri.map(|i| m.positions[i as usize]);
                    let n = (b - a).cross(c - a);
                    let avg = tri.iter().map(|&i| m.normals[i as usize]).sum::<glam::Vec3>();
                    assert!(n.dot(avg) > 0.0, "{name}: triangle {tri:?} winds against its normals");
                }
            }
        }
    }

    #[test]
    fn adaptive_honours_its_tolerance_and_refines() {
        let s = torus(DVec3::ZERO, DVec3::Z, 2.0, 0.5).unwrap();
        let mut prev = 0;
        for &tol in &[1e-1, 1e-2, 1e-3, 1e-4] {
            let mut m = Mesh::new();
            let t = tessellate(&s, &TessellationOptions::adaptive(tol), &mut m).unwrap();
            assert!(t.converged && t.max_deviation <= tol, "tol {tol}: {}", t.max_deviation);
            assert!(m.triangle_count() > prev);
            prev = m.triangle_count();
        }
    }

    #[test]
    fn strips_fans_and_lists_agree() {
        let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        let mut list = Mesh::new();
        tessellate(&s, &TessellationOptions::uniform(8, 6), &mut list).unwrap();
        for top in [
            Topology::TriangleStrip(StripForm::Restart),
            Topology::TriangleStrip(StripForm::Degenerate),
            Topology::TriangleFan,
        ] {
            let mut m = Mesh::new();
            tessellate(&s, &TessellationOptions::uniform(8, 6).with_topology(top), &mut m).unwrap();
            assert_eq!(m.triangles(), list.triangles(), "{top:?}");
        }
    }

    /// The grid-sampled [`measure`] gives the deviation of the cell-by-cell
    /// [`cell_errors`] (to rounding of the grid evaluator), across band
    /// boundaries, on a NURBS (grid evaluator) and an analytic surface
    /// (the pointwise default).
    #[test]
    fn measure_on_grids_matches_cell_by_cell() {
        let reference = |s: &dyn Surface, us: &[f64], vs: &[f64], g: &[DVec3]| {
            let nv = vs.len();
            let mut worst: f64 = 0.0;
            for a in 0..us.len() - 1 {
                for b in 0..nv - 1 {
                    let c = [
                        g[a * nv + b],
                        g[(a + 1) * nv + b],
                        g[a * nv + b + 1],
                        g[(a + 1) * nv + b + 1],
                    ];
                    let (eu, ev, ei) = cell_errors(s, (us[a], us[a + 1]), (vs[b], vs[b + 1]), c);
                    worst = worst.max(eu).max(ev).max(ei);
                }
            }
            worst
        };
        let cps: Vec<Vec<DVec3>> = (0..6)
            .map(|i| {
                (0..5).map(|j| DVec3::new(i as f64, ((i * j) % 3) as f64 * 0.5, j as f64)).collect()
            })
            .collect();
        let w: Vec<Vec<f64>> = (0..6)
            .map(|i| (0..5).map(|j| 0.5 + ((i + 2 * j) % 4) as f64 * 0.4).collect())
            .collect();
        let nurbs = NurbsSurface::new(
            3,
            2,
            vec![0., 0., 0., 0., 0.3, 0.6, 1., 1., 1., 1.],
            vec![0., 0., 0., 0.5, 0.5, 1., 1., 1.],
            cps,
            Some(w),
        )
        .unwrap();
        let ball = sphere(DVec3::ZERO, DVec3::Y, 2.0).unwrap();
        let surfaces: [&dyn Surface; 2] = [&nurbs, &ball];
        for s in surfaces {
            for (nu, nv) in [(1, 1), (3, 7), (MEASURE_BAND + 5, 9), (2 * MEASURE_BAND, 4)] {
                let d = s.domain();
                let lines = |(a, b): (f64, f64), n: usize| -> Vec<f64> {
                    (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
                };
                let (us, vs) = (lines(d.u, nu), lines(d.v, nv));
                let (mut g, mut n) = (Vec::new(), Vec::new());
                s.sample_grid(&us, &vs, &mut g, &mut n);
                let (got, want) = (measure(s, &us, &vs, &g, 1).0, reference(s, &us, &vs, &g));
                assert!((got - want).abs() <= 1e-12 * (1.0 + want), "{nu}x{nv}: {got} vs {want}");
                assert!(want > 0.0);
            }
        }
    }

    /// [`par_tessellate`] gives [`tessellate`]'s mesh and record, bit for bit:
    /// welded and unwelded grids, lists and strips, uniform and adaptive.
    #[cfg(feature = "rayon")]
    #[test]
    fn par_tessellate_is_tessellate() {
        let cps: Vec<Vec<DVec3>> = (0..6)
            .map(|i| {
                (0..5).map(|j| DVec3::new(i as f64, ((i * j) % 3) as f64 * 0.5, j as f64)).collect()
            })
            .collect();
        let nurbs = NurbsSurface::new(
            3,
            2,
            vec![0., 0., 0., 0., 0.3, 0.6, 1., 1., 1., 1.],
            vec![0., 0., 0., 0.5, 0.5, 1., 1., 1.],
            cps,
            None,
        )
        .unwrap();
        let ball = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        let ring = torus(DVec3::ZERO, DVec3::Z, 1.0, 0.3).unwrap();
        let surfaces: [&(dyn Surface + Sync); 3] = [&nurbs, &ball, &ring];
        let options = [
            TessellationOptions::uniform(70, 45),
            TessellationOptions::uniform(33, 9).with_weld(false),
            TessellationOptions::uniform(20, 20)
                .with_topology(Topology::TriangleStrip(StripForm::Restart)),
            TessellationOptions::adaptive(1e-3),
        ];
        for s in surfaces {
            for o in &options {
                let (mut m0, mut m1) = (Mesh::new(), Mesh::new());
                let t0 = tessellate(s, o, &mut m0).unwrap();
                let t1 = par_tessellate(s, o, &mut m1).unwrap();
                assert_eq!(t0, t1);
                assert_eq!(m0, m1);
            }
        }
    }

    #[test]
    fn no_cracks_across_knot_spans() {
        // Vertices on a shared knot line are the same vertex, hence coincide exactly.
        let cps: Vec<Vec<DVec3>> = (0..6)
            .map(|i| {
                (0..5).map(|j| DVec3::new(i as f64, ((i * j) % 3) as f64 * 0.5, j as f64)).collect()
            })
            .collect();
        let s = NurbsSurface::new(
            3,
            2,
            vec![0., 0., 0., 0., 0.3, 0.6, 1., 1., 1., 1.],
            vec![0., 0., 0., 0.5, 0.5, 1., 1., 1.],
            cps,
            None,
        )
        .unwrap();
        let mut m = Mesh::new();
        let t = tessellate(&s, &TessellationOptions::adaptive(1e-3), &mut m).unwrap();
        assert!(t.us.contains(&0.3) && t.us.contains(&0.6) && t.vs.contains(&0.5));
        // A conforming grid: every interior edge is shared by two triangles.
        let mut count: HashMap<(u32, u32), usize> = HashMap::new();
        for tri in m.triangles() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        assert!(count.values().all(|&c| c <= 2));
        let boundary = count.values().filter(|&&c| c == 1).count();
        assert_eq!(
            boundary,
            2 * (t.us.len() - 1) + 2 * (t.vs.len() - 1),
            "only the outer rim is open"
        );
    }

    #[test]
    fn adaptive_tolerance_holds_on_every_kind_of_surface() {
        use crate::curve::{Ends, Parameterization};
        use crate::surface::{
            catmull_rom_grid, HeightField, Lathe, LatheOptions, MountainOptions, Profile, Surface,
            TileGrid, Track,
        };
        let vase = Lathe::new(
            Profile::polynomial(vec![0.3, 0.5, -0.9, 0.45], 0.0, 1.5),
            LatheOptions::DEFAULT,
        )
        .unwrap();
        let cup = Lathe::new(
            Profile::polyline(vec![
                glam::DVec2::new(0.0, 0.0),
                glam::DVec2::new(0.0, 1.0),
                glam::DVec2::new(1.0, 1.2),
                glam::DVec2::new(1.5, 0.6),
            ]),
            LatheOptions::DEFAULT,
        )
        .unwrap();
        let track = Track::new(
            vec![
                DVec3::ZERO,
                DVec3::new(40.0, 0.0, 0.0),
                DVec3::new(60.0, 5.0, -20.0),
                DVec3::new(40.0, 10.0, -40.0),
                DVec3::new(0.0, 5.0, -40.0),
            ],
            vec![0.0, 0.0, -0.5, 0.0, 0.0],
            6.0,
            Parameterization::Centripetal,
            Ends::Closed,
        )
        .unwrap();
        let field = HeightField::mountains(&MountainOptions::new(7, 5, 100.0)).unwrap();
        let grid = TileGrid::new([0.0, 0.0], [500.0, 500.0]).unwrap();
        let tile = grid.tile(&field, 0, 0).unwrap();
        let pts: Vec<Vec<DVec3>> = (0..4)
            .map(|i| {
                (0..5)
                    .map(|j| DVec3::new(i as f64, ((i + 2 * j) % 3) as f64 * 0.4, j as f64))
                    .collect()
            })
            .collect();
        let cr = catmull_rom_grid(&pts, Ends::Open, Ends::Open).unwrap();
        let cases: Vec<(&str, &dyn Surface, f64)> = vec![
            ("vase", &vase, 1e-3),
            ("cup", &cup, 1e-3),
            ("track", &track, 1e-2),
            ("tile", &tile, 0.1),
            ("grid", &cr, 1e-3),
        ];
        for (name, s, tol) in cases {
            let mut m = Mesh::new();
            let t = tessellate(s, &TessellationOptions::adaptive(tol), &mut m).unwrap();
            assert!(t.converged, "{name} did not converge");
            assert!(t.max_deviation <= tol, "{name}: deviation {} > {tol}", t.max_deviation);
            m.validate().unwrap();
        }
    }

    /// The surface it wraps, claiming both directions closed: with welding
    /// on, a uniform tessellation then takes the general path, and on an
    /// open surface (whose seams do not meet) welds no more than the fused
    /// pass would.
    struct ClaimsClosed<'a>(&'a dyn Surface);

    impl Surface for ClaimsClosed<'_> {
        crate::surface::forward_surface!(self => self.0; domain partials point second_partials
            sample_grid sample_points_grid parameter_breaks_into normal);
        fn closure(&self) -> crate::surface::Closure {
            crate::surface::Closure { u: true, v: true }
        }
    }

    /// The surface it wraps, with its grid samples at `u > 0.5` replaced by
    /// `bad` (NaN, or beyond `f32`).
    struct Spoilt<'a>(&'a dyn Surface, DVec3);

    impl Surface for Spoilt<'_> {
        crate::surface::forward_surface!(self => self.0; domain partials point second_partials
            closure sample_points_grid parameter_breaks_into normal);
        fn sample_grid(&self, us: &[f64], vs: &[f64], p: &mut Vec<DVec3>, n: &mut Vec<DVec3>) {
            self.0.sample_grid(us, vs, p, n);
            for (a, &u) in us.iter().enumerate() {
                if u > 0.5 {
                    p[a * vs.len()..(a + 1) * vs.len()].fill(self.1);
                }
            }
        }
    }

    fn open_nurbs(pole: bool) -> NurbsSurface {
        let cps: Vec<Vec<DVec3>> = (0..6)
            .map(|i| {
                (0..5)
                    .map(|j| {
                        let j = if pole && i == 0 { 0 } else { j };
                        DVec3::new(i as f64, ((i * j) % 3) as f64 * 0.5, j as f64)
                    })
                    .collect()
            })
            .collect();
        net_nurbs(cps)
    }

    /// The (3, 2) surface of `open_nurbs` over the 6 × 5 net `cps`.
    fn net_nurbs(cps: Vec<Vec<DVec3>>) -> NurbsSurface {
        NurbsSurface::new(
            3,
            2,
            vec![0., 0., 0., 0., 0.3, 0.6, 1., 1., 1., 1.],
            vec![0., 0., 0., 0.5, 0.5, 1., 1., 1.],
            cps,
            None,
        )
        .unwrap()
    }

    /// `open_nurbs(false)` with its first column of control points (`v = 0`)
    /// one point: the grid column at `v = 0` collapses, where the pole of
    /// `open_nurbs(true)` collapses a row.
    fn v_pole_nurbs() -> NurbsSurface {
        let cps: Vec<Vec<DVec3>> = (0..6)
            .map(|i| {
                (0..5)
                    .map(|j| {
                        let i = if j == 0 { 0 } else { i };
                        DVec3::new(i as f64, ((i * j) % 3) as f64 * 0.5, j as f64)
                    })
                    .collect()
            })
            .collect();
        net_nurbs(cps)
    }

    #[test]
    fn the_fused_uniform_pass_is_the_general_path() {
        let field = crate::surface::HeightField::mountains(&crate::surface::MountainOptions::new(
            7, 5, 100.0,
        ))
        .unwrap();
        let tile = crate::surface::TileGrid::new([0.0, 0.0], [500.0, 500.0])
            .unwrap()
            .tile(&field, 0, 0)
            .unwrap();
        let (nurbs, pole, v_pole) = (open_nurbs(false), open_nurbs(true), v_pole_nurbs());
        let surfaces: [&dyn Surface; 4] = [&nurbs, &pole, &tile, &v_pole];
        let list = TessellationOptions::uniform(70, 45);
        let options = [
            list,
            TessellationOptions::uniform(3, 200),
            TessellationOptions::uniform(33, 9).with_deviation(DeviationMeasure::EveryNthRow(4)),
            TessellationOptions::uniform(40, 40).with_deviation(DeviationMeasure::Skip),
            list.with_topology(Topology::TriangleStrip(StripForm::Restart)),
            list.with_topology(Topology::TriangleFan),
        ];
        for (k, s) in surfaces.into_iter().enumerate() {
            for o in &options {
                let (mut m0, mut m1) = (Mesh::new(), Mesh::new());
                let t0 = tessellate(s, o, &mut m0).unwrap();
                let t1 = tessellate(&ClaimsClosed(s), o, &mut m1).unwrap();
                assert_eq!(m0, m1, "surface {k}, {o:?}");
                assert_eq!((&t0.us, &t0.vs, &t0.vertex_map), (&t1.us, &t1.vs, &t1.vertex_map));
                assert_eq!(t0.max_deviation.to_bits(), t1.max_deviation.to_bits());
                assert_eq!(t0.measured_cells, t1.measured_cells);
                let (nu, nv) = (t0.us.len(), t0.vs.len());
                // Each block but the last samples the next block's first
                // row when its own last cell row is measured.
                let rows = band_rows(nv);
                let stride = match o.deviation {
                    DeviationMeasure::AllCells => 1,
                    DeviationMeasure::EveryNthRow(k) => k,
                    DeviationMeasure::Skip => usize::MAX,
                };
                let ends = (1..nu.div_ceil(rows)).map(|b| b * rows - 1);
                let overlap = ends.filter(|e| e.is_multiple_of(stride)).count() * nv;
                if k == 1 || k == 3 {
                    // The pole makes the fused pass give way to the general
                    // path, which samples the grid (and the deviation) again.
                    let welded = if k == 1 { (nu - 1) * nv + 1 } else { nu * nv - (nu - 1) };
                    assert_eq!(m0.positions.len(), welded, "surface {k}, {o:?}");
                    assert_eq!(t0.evaluations, 2 * t1.evaluations + overlap as u64, "{o:?}");
                } else {
                    assert_eq!(m0.positions.len(), nu * nv);
                    assert_eq!(t0.evaluations, t1.evaluations + overlap as u64, "{o:?}");
                }
                m0.validate().unwrap();
            }
        }
        // Without welding the pole keeps every node.
        let mut m = Mesh::new();
        let t = tessellate(&pole, &list.with_weld(false), &mut m).unwrap();
        assert_eq!(m.positions.len(), t.us.len() * t.vs.len());
        // Bad samples are reported at the first bad node, as by the general path.
        for bad in [DVec3::new(0.0, f64::NAN, 0.0), DVec3::new(1e39, 0.0, 0.0)] {
            let spoilt = Spoilt(&nurbs, bad);
            let e0 = tessellate(&spoilt, &list, &mut m).unwrap_err();
            let e1 = tessellate(&ClaimsClosed(&spoilt), &list, &mut m).unwrap_err();
            assert_eq!(e0, e1);
            let u = (0..=70).map(|a| a as f64 / 70.0).find(|&u| u > 0.5).unwrap();
            match e0 {
                MeshError::SurfaceNotFinite { u: eu, v }
                | MeshError::OutsideF32 { u: eu, v, .. } => {
                    assert_eq!((eu, v), (u, 0.0), "{e0:?}");
                    assert_eq!(bad.is_finite(), matches!(e0, MeshError::OutsideF32 { .. }));
                }
                e => panic!("{e:?}"),
            }
        }
    }

    #[test]
    fn a_reused_mesh_is_overwritten_as_a_fresh_one() {
        // A mesh that already has the grid's arrays is overwritten in place
        // by the fused pass; what it held before must not show through.
        // `pole` collapses a row: the fused pass writes the mesh in place and
        // then gives way to the general path, which must start afresh.
        let (a, pole) = (open_nurbs(false), open_nurbs(true));
        let b = torus(DVec3::ZERO, DVec3::Z, 1.0, 0.3).unwrap();
        let list = TessellationOptions::uniform(41, 17);
        let options = [
            list,
            list.with_deviation(DeviationMeasure::Skip),
            list.with_deviation(DeviationMeasure::EveryNthRow(3)),
            list.with_topology(Topology::TriangleStrip(StripForm::Restart)),
            list.with_topology(Topology::TriangleFan),
        ];
        type Run = fn(&(dyn Surface + Sync), &TessellationOptions, &mut Mesh) -> Tessellation;
        let serial: Run = |s, o, m| tessellate(s, o, m).unwrap();
        #[cfg(feature = "rayon")]
        let par: Run = |s, o, m| par_tessellate(s, o, m).unwrap();
        let runs = [
            serial,
            #[cfg(feature = "rayon")]
            par,
        ];
        for (run, s) in runs.into_iter().flat_map(|r| [(r, &a), (r, &pole)]) {
            for o in &options {
                let mut fresh = Mesh::new();
                let t = run(s, o, &mut fresh);
                for before in &options {
                    // The same grid (so the same array lengths) of another
                    // surface, with tangents and another topology.
                    let mut reused = Mesh::new();
                    run(&b, &before.with_weld(false), &mut reused);
                    reused.tangents = vec![glam::Vec4::ONE; reused.positions.len()];
                    let t1 = run(s, o, &mut reused);
                    assert!(reused == fresh, "{o:?} after {before:?}: not the fresh mesh");
                    assert_eq!(t1.vertex_map, t.vertex_map);
                }
            }
        }
        // A reused mesh is emptied by an error, not left half overwritten,
        // on the fused path, the general one and for refused options.
        let spoilt = Spoilt(&a, DVec3::new(f64::NAN, 0.0, 0.0));
        let spoilt_closed = ClaimsClosed(&spoilt);
        let cases: [(&dyn Surface, TessellationOptions); 4] = [
            (&spoilt, list),
            (&spoilt_closed, list),
            (&spoilt, TessellationOptions::adaptive(1e-3)),
            (&a, TessellationOptions::uniform(0, 3)),
        ];
        for (k, (s, o)) in cases.into_iter().enumerate() {
            let mut m = Mesh::new();
            tessellate(&a, &list, &mut m).unwrap();
            assert!(tessellate(s, &o, &mut m).is_err(), "case {k}");
            assert!(m == Mesh::new(), "case {k}: the mesh is not empty");
        }
    }

    #[test]
    fn sampled_and_skipped_deviation_are_reported_as_such() {
        let ring = torus(DVec3::ZERO, DVec3::Z, 1.0, 0.3).unwrap();
        let base = TessellationOptions::uniform(37, 23);
        let mut full_mesh = Mesh::new();
        let full = tessellate(&ring, &base, &mut full_mesh).unwrap();
        assert_eq!((full.cells(), full.measured_cells), (37 * 23, 37 * 23));
        // Every row of a sample of stride 1 is every cell.
        let mut m = Mesh::new();
        let one = tessellate(&ring, &base.with_deviation(DeviationMeasure::EveryNthRow(1)), &mut m)
            .unwrap();
        assert_eq!(one, full);
        for stride in [2, 5, 16, 37, 100] {
            let o = base.with_deviation(DeviationMeasure::EveryNthRow(stride));
            let (mut m0, mut m1) = (Mesh::new(), Mesh::new());
            let t = tessellate(&ring, &o, &mut m0).unwrap();
            assert_eq!(m0, full_mesh, "the sample changes only the report");
            assert_eq!(t.measured_cells, 37_usize.div_ceil(stride) as u64 * 23, "stride {stride}");
            assert!(t.max_deviation <= full.max_deviation && t.max_deviation > 0.0);
            assert!(t.evaluations < full.evaluations);
            // Row 0 is always sampled; on a torus every row is alike, so the
            // sample finds close to the worst.
            assert!(t.max_deviation > 0.5 * full.max_deviation, "stride {stride}");
            let tp = par_tessellate(&ring, &o, &mut m1).unwrap();
            assert_eq!((tp, &m1), (t, &m0));
        }
        let t = tessellate(&ring, &base.with_deviation(DeviationMeasure::Skip), &mut m).unwrap();
        assert!(t.max_deviation.is_nan() && t.measured_cells == 0);
        assert_eq!(t.evaluations, 38 * 24);
        assert_eq!(m, full_mesh);
        // A NaN never passes a tolerance check.
        assert!(!(t.max_deviation <= 1.0));
    }

    #[test]
    fn deviation_options_that_cannot_hold_are_refused() {
        let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        let mut m = Mesh::new();
        for (o, value) in [
            (TessellationOptions::adaptive(1e-3).with_deviation(DeviationMeasure::Skip), 0),
            (
                TessellationOptions::adaptive(1e-3)
                    .with_deviation(DeviationMeasure::EveryNthRow(4)),
                4,
            ),
            (
                TessellationOptions::uniform(8, 8).with_deviation(DeviationMeasure::EveryNthRow(0)),
                0,
            ),
        ] {
            let e = tessellate(&s, &o, &mut m).unwrap_err();
            assert!(
                matches!(
                    e,
                    MeshError::Parameter(ParameterError::Count { name: "deviation row stride", value: v, .. }) if v == value
                ),
                "{e:?}"
            );
        }
    }

    #[test]
    fn invalid_options() {
        let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        let mut m = Mesh::new();
        let e = tessellate(&s, &TessellationOptions::uniform(0, 4), &mut m).unwrap_err();
        assert!(
            matches!(e, MeshError::Parameter(ParameterError::Count { name: "u_segments", .. })),
            "{e:?}"
        );
        let e = tessellate(&s, &TessellationOptions::adaptive(-1.0), &mut m).unwrap_err();
        assert!(
            matches!(e, MeshError::Parameter(ParameterError::Scalar { name: "tolerance", .. })),
            "{e:?}"
        );
        assert!(e.to_string().contains("-1"), "{e}");
    }
}
