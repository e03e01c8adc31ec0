//! Levels of detail: a chain of meshes from one surface, each with its
//! measured error bound; selection by camera distance or by projected
//! screen-space error, with hysteresis; and geomorphs between levels.
//!
//! * **Build** ([`LodChain::build`]): level `k` (0 = coarsest) is an
//!   adaptive tessellation by the one [`tessellate`] at the chord-height
//!   tolerance `τ_k = base_tolerance · ratio^k`, and stores the deviation the
//!   tessellator *measured* on it ([`Tessellation::max_deviation`]) as its
//!   error bound. Each level starts from the previous level's parameter
//!   lines and only adds lines, so the grids are **nested**: every coarse
//!   `u` and `v` line is a fine line too, bit for bit.
//! * **Select**: the projected error of a level seen from `distance` is
//!   `bound · viewport_h / (2 · distance · tan(fov_y / 2))` pixels
//!   ([`projected_error`]); [`LodChain::select_by_screen_error`] picks the
//!   *coarsest* level within a pixel target, [`LodChain::select_by_distance`]
//!   the coarsest level whose switch distance has been reached (and
//!   [`LodChain::switch_distances`] turns a pixel target into those
//!   distances). Both are monotone: farther never selects a finer level.
//! * **Hysteresis** ([`LodSelector`]): switch to a finer level at once when
//!   the current one exceeds the target, but back to a coarser one only when
//!   that level's error is below `target · (1 − h)`, so a camera jittering
//!   around a switch distance does not flicker between two levels.
//! * **Geomorph** ([`Geomorph`], [`geomorph`]): blend a fine level's vertex
//!   positions towards where the coarse level shows the same parameter, so
//!   that a switch can be spread over a few frames: `t = 0` gives the coarse
//!   shape, `t = 1` the fine mesh exactly.
//! * **Report** ([`LodChain::report`]): vertices, triangles, bytes and error
//!   bound per level, for `armature info`.
//!
//! ```
//! use armature::mesh::{LodChain, LodOptions, LodSelector};
//! let sphere = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Y, 1.0)?;
//! let chain = LodChain::build(&sphere, &LodOptions { levels: 4, base_tolerance: 0.05, ratio: 0.25 })?;
//! assert_eq!(chain.len(), 4);
//! // Coarse to fine: tighter bounds, more triangles.
//! let l = chain.levels();
//! assert!(l[3].error_bound < l[0].error_bound);
//! assert!(l[3].triangle_count() > l[0].triangle_count());
//! // A 1080-pixel-high viewport with a 60° field of view, at most one pixel of error.
//! let fov = 60f64.to_radians();
//! let near = chain.select_by_screen_error(2.0, fov, 1080.0, 1.0);
//! let far = chain.select_by_screen_error(200.0, fov, 1080.0, 1.0);
//! assert!(far <= near);
//! // With hysteresis: the level only changes when it has to.
//! let mut selector = LodSelector::new(1.0, 0.2);
//! let k = selector.update(&chain, 20.0, fov, 1080.0);
//! assert_eq!(selector.update(&chain, 20.01, fov, 1080.0), k);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::{tessellate, Mesh, Tessellation, TessellationOptions};
use crate::error::MeshError;
use crate::surface::{forward_surface, Surface};
use crate::validate;
use glam::Vec3;
use std::fmt;

/// How [`LodChain::build`] spaces its levels: `levels` tolerances from
/// `base_tolerance` (the coarsest, model units) down by `ratio` per level,
/// `τ_k = base_tolerance · ratio^k`.
///
/// The levels are adaptive tessellations driven by chord height alone (the
/// tessellator's angle test is switched off, so a coarse level can be as
/// coarse as its tolerance allows; normals are analytic at every level).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LodOptions {
    /// Number of levels, `1..=32`.
    pub levels: usize,
    /// Chord-height tolerance of level 0 (the coarsest), positive and finite.
    pub base_tolerance: f64,
    /// Tolerance ratio between consecutive levels, in `(0, 1)` (e.g. 0.25:
    /// each level is four times as accurate as the one before).
    pub ratio: f64,
}

impl LodOptions {
    /// `levels` levels from `base_tolerance` down by `ratio` per level.
    #[must_use]
    pub const fn new(levels: usize, base_tolerance: f64, ratio: f64) -> Self {
        Self { levels, base_tolerance, ratio }
    }

    /// The tolerance of level `k`, `base_tolerance · ratio^k`.
    #[must_use]
    pub fn tolerance(&self, k: usize) -> f64 {
        // Past i32::MAX levels the power is 0 (ratio < 1) or ∞, as it tends to.
        self.base_tolerance * self.ratio.powi(i32::try_from(k).unwrap_or(i32::MAX))
    }

    fn validate(&self) -> Result<(), MeshError> {
        validate::count_in("levels", "between 1 and 32", self.levels, 1..=32)?;
        if !(self.base_tolerance.is_finite() && self.base_tolerance > 0.0) {
            return validate::scalar("base_tolerance", "positive and finite", self.base_tolerance);
        }
        if !(self.ratio > 0.0 && self.ratio < 1.0) {
            return validate::scalar("ratio", "in (0, 1)", self.ratio);
        }
        let finest = self.tolerance(self.levels - 1);
        if !(finest.is_normal()) {
            return validate::scalar(
                "base_tolerance · ratio^(levels − 1)",
                "a positive normal number",
                finest,
            );
        }
        Ok(())
    }
}

impl Default for LodOptions {
    /// Four levels from 0.01 down by 0.25 (0.01, 0.0025, 6.25e-4, 1.5625e-4).
    fn default() -> Self {
        Self::new(4, 0.01, 0.25)
    }
}

/// One level of a [`LodChain`].
#[derive(Debug, Clone, PartialEq)]
pub struct LodLevel {
    /// The tolerance it was tessellated to.
    pub tolerance: f64,
    /// Its error bound: the largest deviation between its triangles and the
    /// surface, as the tessellator measured it (edge midpoints, diagonals and
    /// centroids of every cell). At most `tolerance` when the tessellation
    /// [converged](Tessellation::converged).
    pub error_bound: f64,
    /// The mesh (an indexed triangle list with normals and uvs).
    pub mesh: Mesh,
    /// The grid behind it: parameter lines and the node → vertex map.
    pub tessellation: Tessellation,
}

impl LodLevel {
    /// Number of vertices.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }

    /// Number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.mesh.triangle_count()
    }

    /// Bytes of its mesh buffers, see [`mesh_bytes`].
    #[must_use]
    pub fn bytes(&self) -> usize {
        mesh_bytes(&self.mesh)
    }
}

/// Bytes of a mesh's buffers as a GPU would hold them: 12 per position and
/// normal, 8 per uv, 16 per tangent (when present) and 4 per index.
///
/// ```
/// use armature::mesh::{mesh_bytes, tessellate, Mesh, TessellationOptions};
/// let s = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Y, 1.0)?;
/// let mut m = Mesh::new();
/// tessellate(&s, &TessellationOptions::uniform(8, 4), &mut m)?;
/// assert_eq!(mesh_bytes(&m), m.vertex_count() * (12 + 12 + 8) + m.indices.len() * 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[must_use]
pub fn mesh_bytes(mesh: &Mesh) -> usize {
    mesh.positions.len() * 12
        + mesh.normals.len() * 12
        + mesh.uvs.len() * 8
        + mesh.tangents.len() * 16
        + mesh.indices.len() * 4
}

/// The error `error` (model units) seen from `distance`, in pixels, for a
/// perspective camera with vertical field of view `fov_y` (radians) and a
/// viewport `viewport_height_px` pixels high:
/// `error · viewport_height_px / (2 · distance · tan(fov_y / 2))`.
///
/// A zero error projects to zero; otherwise a distance that is zero,
/// negative or NaN (the camera at or inside the object) projects to infinity.
///
/// ```
/// use armature::mesh::projected_error;
/// // 1 cm at 10 m, 90° field of view, 1000 pixels: half a pixel.
/// let px = projected_error(0.01, 10.0, std::f64::consts::FRAC_PI_2, 1000.0);
/// assert!((px - 0.5).abs() < 1e-12);
/// ```
#[must_use]
pub fn projected_error(error: f64, distance: f64, fov_y: f64, viewport_height_px: f64) -> f64 {
    if error <= 0.0 {
        return 0.0;
    }
    if !(distance > 0.0) {
        return f64::INFINITY;
    }
    error * viewport_height_px / (2.0 * distance * (0.5 * fov_y).tan())
}

/// The distance from which an error of `error` model units projects to at
/// most `max_pixel_error` pixels: the inverse of [`projected_error`].
#[must_use]
pub fn switch_distance(
    error: f64,
    fov_y: f64,
    viewport_height_px: f64,
    max_pixel_error: f64,
) -> f64 {
    if error <= 0.0 {
        return 0.0;
    }
    error * viewport_height_px / (2.0 * max_pixel_error * (0.5 * fov_y).tan())
}

/// The core of every selection: the coarsest level `k < n` with
/// `err(k) ≤ target` (the finest when none is), then hysteresis against
/// `current`. `err` is only asked for the levels the decision needs, coarse
/// to fine, so that callers may measure lazily.
pub(crate) fn choose_level<E>(
    n: usize,
    current: Option<usize>,
    target: f64,
    hysteresis: f64,
    mut err: impl FnMut(usize) -> Result<f64, E>,
) -> Result<usize, E> {
    fn coarsest_within<E>(
        err: &mut impl FnMut(usize) -> Result<f64, E>,
        limit: f64,
        below: usize,
    ) -> Result<Option<usize>, E> {
        for k in 0..below {
            if err(k)? <= limit {
                return Ok(Some(k));
            }
        }
        Ok(None)
    }
    let Some(c) = current.map(|c| c.min(n - 1)) else {
        return Ok(coarsest_within(&mut err, target, n)?.unwrap_or(n - 1));
    };
    if !(err(c)? <= target) {
        // Too coarse (or a non-finite error): switch at once.
        return Ok(coarsest_within(&mut err, target, n)?.unwrap_or(n - 1));
    }
    // Good enough; go coarser only with a margin.
    Ok(coarsest_within(&mut err, target * (1.0 - hysteresis), c)?.unwrap_or(c))
}

/// A chain of levels of detail of one surface, coarse (level 0) to fine;
/// see the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct LodChain {
    levels: Vec<LodLevel>,
}

/// A surface whose parameter breaks are a given set of lines, so that an
/// adaptive tessellation with one segment per interval starts from exactly
/// those lines and can only add to them. Everything else is the inner
/// surface's, so points and normals are bit for bit the same.
struct Seeded<'a, S: ?Sized> {
    inner: &'a S,
    us: Vec<f64>,
    vs: Vec<f64>,
}

impl<S: Surface + ?Sized> Surface for Seeded<'_, S> {
    forward_surface!(self => self.inner;
        domain partials point second_partials closure sample_grid sample_points_grid normal);
    fn parameter_breaks_into(&self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
        u.clone_from(&self.us);
        v.clone_from(&self.vs);
    }
}

/// The interior values of a line set (what [`Surface::parameter_breaks_into`] gives).
fn interior(lines: &[f64]) -> Vec<f64> {
    match lines {
        [_, mid @ .., _] => mid.to_vec(),
        _ => Vec::new(),
    }
}

impl LodChain {
    /// Tessellate `surface` into `options.levels` nested levels, coarse to
    /// fine (see the [module docs](self)). A level whose tolerance the
    /// previous level already meets repeats that level's grid.
    ///
    /// Each level is bounded by the tessellator's budgets (a level that
    /// reaches them is kept with [`Tessellation::converged`] `false` and the
    /// deviation it reached), and the vertices of all levels together by
    /// [`Limits::max_scene_vertices`](crate::limits::Limits::max_scene_vertices).
    ///
    /// # Errors
    /// [`MeshError::Parameter`] for options out of range;
    /// [`MeshError::ToleranceBelowPrecision`] when the finest level's
    /// tolerance is (checked before any level is built);
    /// [`MeshError::Limit`] naming `max_scene_vertices` at the first level
    /// that takes the chain past it; the errors of [`tessellate`].
    pub fn build<S: Surface + ?Sized>(
        surface: &S,
        options: &LodOptions,
    ) -> Result<Self, MeshError> {
        let max = crate::limits::Limits::current().max_scene_vertices as u64;
        let mut total = 0u64;
        Self::build_checked(surface, options, &mut |level| {
            total = total.saturating_add(level.vertex_count() as u64);
            crate::limits::Limits::check("max_scene_vertices", "scene vertices", total, max)
                .map_err(MeshError::from)
        })
    }

    /// [`build`](Self::build) with `check` called on every level as soon as
    /// it is built, coarse to fine; the first error it returns stops the
    /// build (a caller's budget over several chains, such as a scene's total
    /// vertices). Unlike `build`, the chain's own total is not bounded here:
    /// `check` decides.
    ///
    /// # Errors
    /// As [`build`](Self::build), and the first error of `check`.
    pub fn build_checked<S: Surface + ?Sized>(
        surface: &S,
        options: &LodOptions,
        check: &mut dyn FnMut(&LodLevel) -> Result<(), MeshError>,
    ) -> Result<Self, MeshError> {
        options.validate()?;
        // Chord height only: the angle test never fires at π.
        let base = TessellationOptions::adaptive(options.base_tolerance)
            .with_angle_tolerance(std::f64::consts::PI);
        // The finest level decides whether an f32 mesh can hold the chain at
        // all: refuse before the coarse levels are spent.
        let mut finest = base;
        finest.tolerance = Some(options.tolerance(options.levels - 1));
        super::tessellate::check_tolerance(surface, &finest)?;
        let mut levels: Vec<LodLevel> = Vec::with_capacity(options.levels);
        for k in 0..options.levels {
            let tolerance = options.tolerance(k);
            let mut opts = base;
            opts.tolerance = Some(tolerance);
            let mut mesh = Mesh::new();
            let tessellation = match levels.last() {
                None => tessellate(surface, &opts, &mut mesh)?,
                Some(prev) => {
                    let seeded = Seeded {
                        inner: surface,
                        us: interior(&prev.tessellation.us),
                        vs: interior(&prev.tessellation.vs),
                    };
                    opts.u_segments = 1;
                    opts.v_segments = 1;
                    tessellate(&seeded, &opts, &mut mesh)?
                }
            };
            let level =
                LodLevel { tolerance, error_bound: tessellation.max_deviation, mesh, tessellation };
            check(&level)?;
            levels.push(level);
        }
        Ok(Self { levels })
    }

    /// The levels, coarse to fine.
    #[must_use]
    pub fn levels(&self) -> &[LodLevel] {
        &self.levels
    }

    /// Level `k` (0 = coarsest).
    #[must_use]
    pub fn level(&self, k: usize) -> Option<&LodLevel> {
        self.levels.get(k)
    }

    /// Number of levels (at least one).
    #[must_use]
    pub fn len(&self) -> usize {
        self.levels.len()
    }

    /// Always `false`: a chain has at least one level.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.levels.is_empty()
    }

    /// The error bounds, coarse to fine.
    #[must_use]
    pub fn error_bounds(&self) -> Vec<f64> {
        self.levels.iter().map(|l| l.error_bound).collect()
    }

    /// The coarsest level `k` with `distance ≥ thresholds[k]`, or the finest
    /// level when there is none. `thresholds[k]` is the distance from which
    /// level `k` may be shown (so typically decreasing with `k`: coarse
    /// levels far away); entries past the last level are ignored, and a level
    /// without an entry is only chosen as the finest fallback. Monotone:
    /// a larger distance never gives a finer level.
    ///
    /// ```
    /// # use armature::mesh::{LodChain, LodOptions};
    /// # let s = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Y, 1.0)?;
    /// let chain = LodChain::build(&s, &LodOptions::new(4, 0.05, 0.25))?;
    /// // Level 0 beyond 100, level 1 from 50, level 2 from 20, level 3 closer.
    /// let th = [100.0, 50.0, 20.0];
    /// assert_eq!(chain.select_by_distance(150.0, &th), 0);
    /// assert_eq!(chain.select_by_distance(60.0, &th), 1);
    /// assert_eq!(chain.select_by_distance(10.0, &th), 3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn select_by_distance(&self, distance: f64, thresholds: &[f64]) -> usize {
        let n = self.levels.len();
        thresholds.iter().take(n).position(|&t| distance >= t).unwrap_or(n - 1)
    }

    /// The coarsest level whose error bound, seen from `distance` by a camera
    /// with vertical field of view `fov_y` (radians) on a viewport
    /// `viewport_height_px` pixels high, projects to at most
    /// `max_pixel_error` pixels ([`projected_error`]); the finest level when
    /// none does. Monotone in `distance`.
    #[must_use]
    pub fn select_by_screen_error(
        &self,
        distance: f64,
        fov_y: f64,
        viewport_height_px: f64,
        max_pixel_error: f64,
    ) -> usize {
        let err = |k: usize| {
            Ok::<_, ()>(projected_error(
                self.levels[k].error_bound,
                distance,
                fov_y,
                viewport_height_px,
            ))
        };
        choose_level(self.levels.len(), None, max_pixel_error, 0.0, err).unwrap_or(0)
    }

    /// Per level, the distance from which its error bound projects to at most
    /// `max_pixel_error` pixels ([`switch_distance`]): thresholds for
    /// [`select_by_distance`](Self::select_by_distance) that reproduce
    /// [`select_by_screen_error`](Self::select_by_screen_error).
    #[must_use]
    pub fn switch_distances(
        &self,
        fov_y: f64,
        viewport_height_px: f64,
        max_pixel_error: f64,
    ) -> Vec<f64> {
        self.levels
            .iter()
            .map(|l| switch_distance(l.error_bound, fov_y, viewport_height_px, max_pixel_error))
            .collect()
    }

    /// A geomorph from level `coarse` to level `fine` (`coarse < fine`, both
    /// in range); see [`Geomorph`]. `None` for indices out of order or range.
    #[must_use]
    pub fn geomorph(&self, coarse: usize, fine: usize) -> Option<Geomorph> {
        if coarse >= fine {
            return None;
        }
        Geomorph::new(self.levels.get(coarse)?, self.levels.get(fine)?)
    }

    /// Per level: vertices, triangles, bytes and error bound (for `armature
    /// info`). Its [`Display`](fmt::Display) is a table.
    ///
    /// ```
    /// # use armature::mesh::{LodChain, LodOptions};
    /// # let s = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Y, 1.0)?;
    /// let chain = LodChain::build(&s, &LodOptions::new(3, 0.05, 0.25))?;
    /// let report = chain.report();
    /// assert_eq!(report.levels.len(), 3);
    /// assert_eq!(report.total_bytes, report.levels.iter().map(|l| l.bytes).sum::<usize>());
    /// println!("{report}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn report(&self) -> LodReport {
        let levels: Vec<LodLevelReport> = self
            .levels
            .iter()
            .enumerate()
            .map(|(level, l)| LodLevelReport {
                level,
                tolerance: l.tolerance,
                error_bound: l.error_bound,
                converged: l.tessellation.converged,
                vertices: l.vertex_count(),
                triangles: l.triangle_count(),
                bytes: l.bytes(),
            })
            .collect();
        let total_bytes = levels.iter().map(|l| l.bytes).sum();
        LodReport { levels, total_bytes }
    }
}

/// Storage and accuracy of one level, see [`LodChain::report`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LodLevelReport {
    /// Level index (0 = coarsest).
    pub level: usize,
    /// Tolerance asked for.
    pub tolerance: f64,
    /// Measured error bound.
    pub error_bound: f64,
    /// Whether the tessellation met its tolerance.
    pub converged: bool,
    /// Vertices.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// Bytes of positions, normals, uvs (tangents) and indices ([`mesh_bytes`]).
    pub bytes: usize,
}

/// Storage and accuracy of a whole chain, see [`LodChain::report`].
#[derive(Debug, Clone, PartialEq)]
pub struct LodReport {
    /// Per level, coarse to fine.
    pub levels: Vec<LodLevelReport>,
    /// Bytes of all levels together.
    pub total_bytes: usize,
}

impl fmt::Display for LodReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:>5} {:>10} {:>11} {:>9} {:>10} {:>11}",
            "level", "tolerance", "error", "vertices", "triangles", "bytes"
        )?;
        for l in &self.levels {
            writeln!(
                f,
                "{:>5} {:>10.3e} {:>11.3e}{} {:>9} {:>10} {:>11}",
                l.level,
                l.tolerance,
                l.error_bound,
                if l.converged { ' ' } else { '*' },
                l.vertices,
                l.triangles,
                l.bytes
            )?;
        }
        write!(f, "total {} bytes", self.total_bytes)?;
        if self.levels.iter().any(|l| !l.converged) {
            write!(f, " (* did not meet its tolerance)")?;
        }
        Ok(())
    }
}

/// A stateful level chooser with hysteresis, one per drawn object.
///
/// Each [`update`](Self::update) takes the coarsest level whose projected
/// error is within `max_pixel_error` — but relative to the level it showed
/// last:
///
/// * when the current level's projected error exceeds the target, it
///   switches **at once** to the coarsest level within the target (finer);
/// * when the current level is within the target, it goes **coarser** only
///   to a level whose projected error is at most
///   `max_pixel_error · (1 − hysteresis)`, and otherwise stays.
///
/// So around the distance `d*` where a level reaches the target exactly, the
/// finer level is taken below `d*` and kept until `d*/(1 − hysteresis)`: a
/// camera jittering by less than that factor never flickers. The pixel
/// target is always honoured (up to the finest level).
///
/// ```
/// use armature::mesh::{LodChain, LodOptions, LodSelector};
/// let s = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Y, 1.0)?;
/// let chain = LodChain::build(&s, &LodOptions::new(4, 0.05, 0.25))?;
/// let (fov, h) = (1.0, 720.0);
/// let d = chain.switch_distances(fov, h, 1.0)[1]; // level 1 just meets 1 px here
/// let mut sel = LodSelector::new(1.0, 0.25);
/// let k = sel.update(&chain, d * 0.99, fov, h);
/// assert!(k >= 1);
/// for jitter in [1.01, 0.99, 1.05, 0.98, 1.1] {
///     assert_eq!(sel.update(&chain, d * jitter, fov, h), k);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LodSelector {
    /// Largest projected error allowed, pixels.
    pub max_pixel_error: f64,
    /// Relative margin before going coarser, in `[0, 1)`.
    pub hysteresis: f64,
    current: Option<usize>,
}

impl LodSelector {
    /// A selector with no level yet. `hysteresis` is clamped to `[0, 0.99]`.
    #[must_use]
    pub fn new(max_pixel_error: f64, hysteresis: f64) -> Self {
        let hysteresis = if hysteresis.is_nan() { 0.0 } else { hysteresis.clamp(0.0, 0.99) };
        Self { max_pixel_error, hysteresis, current: None }
    }

    /// The level chosen last, if any.
    #[must_use]
    pub fn current(&self) -> Option<usize> {
        self.current
    }

    /// Forget the current level (the next update chooses afresh).
    pub fn reset(&mut self) {
        self.current = None;
    }

    /// Choose the level of `chain` for an object `distance` away, with
    /// hysteresis (see the type docs), and remember it.
    pub fn update(
        &mut self,
        chain: &LodChain,
        distance: f64,
        fov_y: f64,
        viewport_height_px: f64,
    ) -> usize {
        self.choose(
            chain.len(),
            |k| chain.levels[k].error_bound,
            distance,
            fov_y,
            viewport_height_px,
        )
    }

    fn choose(
        &mut self,
        n: usize,
        bound: impl Fn(usize) -> f64,
        distance: f64,
        fov_y: f64,
        viewport_height_px: f64,
    ) -> usize {
        let err =
            |k: usize| Ok::<_, ()>(projected_error(bound(k), distance, fov_y, viewport_height_px));
        let k =
            choose_level(n, self.current, self.max_pixel_error, self.hysteresis, err).unwrap_or(0);
        self.current = Some(k);
        k
    }

    /// [`update`](Self::update) for any list of error bounds, coarse to fine
    /// (at least one).
    ///
    /// # Panics
    /// If `error_bounds` is empty.
    pub fn update_bounds(
        &mut self,
        error_bounds: &[f64],
        distance: f64,
        fov_y: f64,
        viewport_height_px: f64,
    ) -> usize {
        assert!(!error_bounds.is_empty(), "LodSelector needs at least one level");
        self.choose(error_bounds.len(), |k| error_bounds[k], distance, fov_y, viewport_height_px)
    }
}

/// Per-vertex morph targets from a coarse level to a finer, nested one.
///
/// Every vertex of the fine level sits at a grid node `(u, v)`; its *parent
/// position* is where the coarse mesh shows that parameter: the coarse cell
/// containing `(u, v)`, interpolated linearly on the one of its two triangles
/// that contains it (the tessellator splits cells along the `(1,0)–(0,1)`
/// diagonal). On a coarse edge this is the linear interpolation along the
/// edge, at a coarse node the coarse vertex itself, bit for bit. (Bilinear
/// interpolation over the cell would leave vertices off the coarse triangles
/// wherever the cell is not planar; interpolating on the triangles puts every
/// vertex *on* the coarse mesh.)
///
/// [`positions`](Self::positions) blends `(1 − t)·parent + t·fine`: `t = 0`
/// puts every fine vertex exactly on the coarse mesh, `t = 1` gives the fine
/// positions exactly. A renderer can instead upload
/// [`parents`](Self::parents) as a second position stream and blend in the
/// vertex shader.
///
/// Where a fine cell straddles a coarse cell's diagonal (refinement that is
/// uneven between u and v) the fine triangles at `t = 0` fold slightly across
/// that diagonal — their vertices are still on the coarse mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Geomorph {
    parents: Vec<Vec3>,
    fine: Vec<Vec3>,
}

/// Index of the cell `[lines[i], lines[i+1]]` containing `x` (clamped).
fn cell_of(lines: &[f64], x: f64) -> usize {
    let i = lines.partition_point(|&l| l <= x);
    i.saturating_sub(1).min(lines.len() - 2)
}

fn is_subset(coarse: &[f64], fine: &[f64]) -> bool {
    coarse.iter().all(|c| fine.binary_search_by(|f| f.total_cmp(c)).is_ok())
}

impl Geomorph {
    /// The morph from `coarse` to `fine`: `None` unless `fine`'s parameter
    /// lines contain all of `coarse`'s (levels of one [`LodChain`] always
    /// do) and both grids are complete.
    #[must_use]
    pub fn new(coarse: &LodLevel, fine: &LodLevel) -> Option<Self> {
        let (cu, cv) = (&coarse.tessellation.us, &coarse.tessellation.vs);
        let (fu, fv) = (&fine.tessellation.us, &fine.tessellation.vs);
        if cu.len() < 2
            || cv.len() < 2
            || !is_subset(cu, fu)
            || !is_subset(cv, fv)
            || coarse.tessellation.vertex_map.len() != cu.len() * cv.len()
            || fine.tessellation.vertex_map.len() != fu.len() * fv.len()
        {
            return None;
        }
        let cpos = &coarse.mesh.positions;
        let cmap = &coarse.tessellation.vertex_map;
        let node = |a: usize, b: usize| cpos[cmap[a * cv.len() + b] as usize].as_dvec3();
        let fine_pos = fine.mesh.positions.clone();
        let mut parents = vec![Vec3::NAN; fine_pos.len()];
        let mut done = vec![false; fine_pos.len()];
        for (a, &u) in fu.iter().enumerate() {
            let i = cell_of(cu, u);
            let s = (u - cu[i]) / (cu[i + 1] - cu[i]);
            for (b, &v) in fv.iter().enumerate() {
                let vi = fine.tessellation.vertex_map[a * fv.len() + b] as usize;
                if vi >= done.len() || done[vi] {
                    continue;
                }
                let j = cell_of(cv, v);
                let r = (v - cv[j]) / (cv[j + 1] - cv[j]);
                let corner = |x: f64| {
                    if x == 0.0 {
                        Some(0)
                    } else if x == 1.0 {
                        Some(1)
                    } else {
                        None
                    }
                };
                let p = match (corner(s), corner(r)) {
                    (Some(da), Some(db)) => cpos[cmap[(i + da) * cv.len() + j + db] as usize],
                    _ => {
                        let (c00, c10, c01, c11) =
                            (node(i, j), node(i + 1, j), node(i, j + 1), node(i + 1, j + 1));
                        let q = if s + r <= 1.0 {
                            c00 + (c10 - c00) * s + (c01 - c00) * r
                        } else {
                            c11 + (c01 - c11) * (1.0 - s) + (c10 - c11) * (1.0 - r)
                        };
                        q.as_vec3()
                    }
                };
                parents[vi] = p;
                done[vi] = true;
            }
        }
        if done.iter().any(|d| !d) {
            return None;
        }
        Some(Self { parents, fine: fine_pos })
    }

    /// The parent (coarse) position of every fine vertex.
    #[must_use]
    pub fn parents(&self) -> &[Vec3] {
        &self.parents
    }

    /// The fine positions.
    #[must_use]
    pub fn fine(&self) -> &[Vec3] {
        &self.fine
    }

    /// The blended positions `(1 − t)·parent + t·fine`, `t` clamped to
    /// `[0, 1]` (NaN counts as 0).
    #[must_use]
    pub fn positions(&self, t: f32) -> Vec<Vec3> {
        let mut out = Vec::new();
        self.blend_into(t, &mut out);
        out
    }

    /// [`positions`](Self::positions) into a caller-owned buffer (cleared first).
    pub fn blend_into(&self, t: f32, out: &mut Vec<Vec3>) {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        out.clear();
        out.extend(self.parents.iter().zip(&self.fine).map(|(&c, &f)| c * (1.0 - t) + f * t));
    }
}

/// Positions of `fine`'s vertices blended towards `coarse` by `t`: exactly
/// the coarse shape at `t = 0`, exactly `fine` at `t = 1`; `None` when the
/// levels are not nested. See [`Geomorph`] (build one to blend repeatedly).
///
/// ```
/// use armature::mesh::{geomorph, LodChain, LodOptions};
/// let s = armature::surface::sphere(glam::DVec3::ZERO, glam::DVec3::Y, 1.0)?;
/// let chain = LodChain::build(&s, &LodOptions::new(2, 0.05, 0.1))?;
/// let (coarse, fine) = (&chain.levels()[0], &chain.levels()[1]);
/// let done = geomorph(coarse, fine, 1.0).unwrap();
/// assert_eq!(done, fine.mesh.positions);
/// let start = geomorph(coarse, fine, 0.0).unwrap();
/// assert_eq!(start.len(), fine.mesh.positions.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[must_use]
pub fn geomorph(coarse: &LodLevel, fine: &LodLevel, t: f32) -> Option<Vec<Vec3>> {
    Geomorph::new(coarse, fine).map(|g| g.positions(t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ParameterError;
    use crate::surface::{sphere, HeightField, MountainOptions, TileGrid};
    use glam::DVec3;

    fn sphere_chain() -> LodChain {
        let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        LodChain::build(&s, &LodOptions::new(5, 0.05, 0.25)).unwrap()
    }

    #[test]
    fn levels_are_nested_and_refine() {
        let chain = sphere_chain();
        println!("NURBS unit sphere:\n{}", chain.report());
        let l = chain.levels();
        for k in 0..l.len() {
            assert!(l[k].tessellation.converged, "level {k}");
            assert!(l[k].error_bound <= l[k].tolerance, "level {k}");
            l[k].mesh.validate().unwrap();
            if k > 0 {
                assert!(is_subset(&l[k - 1].tessellation.us, &l[k].tessellation.us));
                assert!(is_subset(&l[k - 1].tessellation.vs, &l[k].tessellation.vs));
                assert!(l[k].triangle_count() >= l[k - 1].triangle_count());
                assert!(l[k].error_bound < l[k - 1].error_bound);
            }
        }
        assert!(l[4].triangle_count() > 10 * l[0].triangle_count());
        // A height-field tile.
        let field =
            HeightField::mountains(&MountainOptions::new(7, 6, 120.0).with_wavelength(400.0))
                .unwrap();
        let tile = TileGrid::new([0.0, 0.0], [100.0, 100.0]).unwrap().tile(&field, 0, 0).unwrap();
        let chain = LodChain::build(&tile, &LodOptions::new(4, 2.0, 0.25)).unwrap();
        println!("height-field tile 100 × 100, heights 0..120:\n{}", chain.report());
        let b = chain.error_bounds();
        assert!(b.windows(2).all(|w| w[1] < w[0]), "{b:?}");
    }

    #[test]
    fn report_counts_bytes() {
        let chain = sphere_chain();
        let r = chain.report();
        for (lr, l) in r.levels.iter().zip(chain.levels()) {
            assert_eq!(lr.vertices, l.mesh.positions.len());
            assert_eq!(lr.triangles * 3, l.mesh.indices.len());
            assert_eq!(lr.bytes, lr.vertices * 32 + lr.triangles * 12);
            assert_eq!(lr.error_bound, l.error_bound);
        }
        let text = r.to_string();
        assert!(text.starts_with("level") && text.contains("total"), "{text}");
    }

    #[test]
    fn screen_error_selection_is_monotone_and_meets_its_target() {
        let chain = sphere_chain();
        let (fov, h) = (60f64.to_radians(), 1080.0);
        for &px in &[0.5, 1.0, 4.0] {
            let mut prev = usize::MAX;
            let mut seen = std::collections::BTreeSet::new();
            let th = chain.switch_distances(fov, h, px);
            for step in 0..500 {
                let d = 0.01 * 1.03f64.powi(step);
                let k = chain.select_by_screen_error(d, fov, h, px);
                seen.insert(k);
                assert!(k <= prev, "finer level {k} farther away at {d}");
                prev = k;
                let e = projected_error(chain.levels()[k].error_bound, d, fov, h);
                assert!(e <= px || k == chain.len() - 1, "{e} px at {d}");
                if k > 0 {
                    // The coarsest such level: the next coarser one fails.
                    let e = projected_error(chain.levels()[k - 1].error_bound, d, fov, h);
                    assert!(e > px);
                }
                assert_eq!(chain.select_by_distance(d, &th), k, "distance thresholds at {d}");
            }
            assert_eq!(seen.len(), chain.len(), "every level used at {px} px");
        }
        // Degenerate distances pick the finest level.
        for d in [0.0, -1.0, f64::NAN] {
            assert_eq!(chain.select_by_screen_error(d, fov, h, 1.0), chain.len() - 1);
        }
    }

    #[test]
    fn distance_selection_is_monotone() {
        let chain = sphere_chain();
        let th = [40.0, 20.0, 10.0, 5.0];
        let mut prev = usize::MAX;
        for step in 0..200 {
            let d = step as f64 * 0.3;
            let k = chain.select_by_distance(d, &th);
            assert!(k <= prev);
            prev = k;
        }
        assert_eq!(chain.select_by_distance(100.0, &th), 0);
        assert_eq!(chain.select_by_distance(1.0, &th), 4);
        assert_eq!(chain.select_by_distance(1.0, &[]), 4);
    }

    #[test]
    fn hysteresis_holds_under_jitter() {
        let chain = sphere_chain();
        let (fov, h, px, hyst) = (1.0, 900.0, 1.0, 0.2);
        let th = chain.switch_distances(fov, h, px);
        let mut rng = 12345u64;
        let mut rand = || {
            rng =
                rng.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 1..chain.len() {
            // Around the distance where level k − 1 just meets the target.
            let d = th[k - 1];
            let mut sel = LodSelector::new(px, hyst);
            let mut switches = 0;
            let mut last = sel.update(&chain, d, fov, h);
            for _ in 0..500 {
                let j = d * (1.0 + 0.15 * (2.0 * rand() - 1.0)); // ±15 % < 20 %
                let got = sel.update(&chain, j, fov, h);
                let e = projected_error(chain.levels()[got].error_bound, j, fov, h);
                assert!(e <= px, "target violated: {e} px");
                if got != last {
                    switches += 1;
                }
                last = got;
            }
            assert!(switches <= 1, "{switches} switches around level {k}");
            // Without hysteresis the same jitter flickers.
            let mut flicker = LodSelector::new(px, 0.0);
            let mut changes = 0;
            let mut last = flicker.update(&chain, d, fov, h);
            for _ in 0..500 {
                let got = flicker.update(&chain, d * (1.0 + 0.15 * (2.0 * rand() - 1.0)), fov, h);
                changes += usize::from(got != last);
                last = got;
            }
            assert!(changes > 10, "{changes}");
        }
        // Finer at once when moving in; coarser only past d / (1 − h) moving out.
        let d = th[1];
        let mut sel = LodSelector::new(px, hyst);
        assert_eq!(sel.update(&chain, d * 1.01, fov, h), 1);
        assert_eq!(sel.update(&chain, d * 0.99, fov, h), 2);
        assert_eq!(sel.update(&chain, d * 1.2, fov, h), 2);
        assert_eq!(sel.update(&chain, d / (1.0 - hyst) * 1.01, fov, h), 1);
        sel.reset();
        assert_eq!(sel.current(), None);
    }

    /// Whether `p` lies on some triangle of `m` (within `tol`).
    fn on_mesh(m: &Mesh, p: Vec3, tol: f64) -> bool {
        let p = p.as_dvec3();
        m.triangles().iter().any(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
            let n = (b - a).cross(c - a);
            let area2 = n.length();
            if area2 == 0.0 {
                return false;
            }
            let n = n / area2;
            if (p - a).dot(n).abs() > tol {
                return false;
            }
            let inside =
                |x: DVec3, y: DVec3| (y - x).cross(p - x).dot(n) >= -tol * (y - x).length();
            inside(a, b) && inside(b, c) && inside(c, a)
        })
    }

    #[test]
    fn geomorph_runs_from_the_coarse_shape_to_the_fine_mesh() {
        let chain = sphere_chain();
        let (coarse, fine) = (&chain.levels()[1], &chain.levels()[2]);
        let g = chain.geomorph(1, 2).unwrap();
        assert_eq!(g.positions(1.0), fine.mesh.positions);
        let start = g.positions(0.0);
        assert_eq!(start, g.parents());
        // Every vertex at t = 0 lies on the coarse mesh; coarse nodes exactly.
        for p in &start {
            assert!(on_mesh(&coarse.mesh, *p, 1e-6), "{p:?} off the coarse mesh");
        }
        let coarse_set: std::collections::HashSet<[u32; 3]> =
            coarse.mesh.positions.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
        let start_set: std::collections::HashSet<[u32; 3]> =
            start.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
        assert!(coarse_set.is_subset(&start_set), "coarse vertices are morph targets exactly");
        // Halfway is between, and the morph distance is within the coarse error.
        let mid = g.positions(0.5);
        for ((m, c), f) in mid.iter().zip(&start).zip(&fine.mesh.positions) {
            assert!((*m - (*c + *f) * 0.5).length() < 1e-6);
            assert!(f64::from((*c - *f).length()) <= coarse.error_bound * 1.5 + 1e-6);
        }
        assert_eq!(g.positions(f32::NAN), start);
        assert_eq!(geomorph(coarse, fine, 2.0).unwrap(), fine.mesh.positions);
        // Not nested, or the wrong way round: no geomorph.
        assert!(chain.geomorph(2, 1).is_none());
        assert!(Geomorph::new(fine, coarse).is_none());
        assert!(chain.geomorph(0, 9).is_none());
    }

    #[test]
    fn invalid_options() {
        let s = sphere(DVec3::ZERO, DVec3::Y, 1.0).unwrap();
        for (name, o) in [
            ("levels", LodOptions::new(0, 0.1, 0.5)),
            ("levels", LodOptions::new(33, 0.1, 0.5)),
            ("base_tolerance", LodOptions::new(2, 0.0, 0.5)),
            ("base_tolerance", LodOptions::new(2, f64::NAN, 0.5)),
            ("ratio", LodOptions::new(2, 0.1, 1.0)),
            ("ratio", LodOptions::new(2, 0.1, 0.0)),
        ] {
            let e = LodChain::build(&s, &o).unwrap_err();
            assert!(
                // Counts are integers (`Count`); every other option is a `Scalar`.
                match &e {
                    MeshError::Parameter(p @ ParameterError::Count { .. }) => {
                        p.name() == name && ["levels"].contains(&name)
                    }
                    MeshError::Parameter(p @ ParameterError::Scalar { .. }) => {
                        p.name() == name && !["levels"].contains(&name)
                    }
                    _ => false,
                },
                "{e:?}"
            );
        }
        let c = LodChain::build(&s, &LodOptions::new(1, 0.1, 0.5)).unwrap();
        assert_eq!(c.len(), 1);
        assert!(!c.is_empty());
        assert_eq!(c.select_by_screen_error(1e-9, 1.0, 100.0, 1.0), 0);
    }
}
