//! Tensor-product NURBS surfaces (The NURBS Book ch. 3–4, A3.5/A3.6, A4.3/A4.4).
//!
//! Control points `P_{i,j}` run along u with `i` and along v with `j`
//! (`control_points[i][j]`), stored homogeneous `(w·P, w)` row-major by `i`.
//!
//! Method names follow the curves' and the [`Surface`] trait's: `point`,
//! `partials`, `derivatives` at one parameter pair; `points_into` for many
//! scattered pairs; `sample_points_grid` and
//! `sample_grid` (points and normals) over a grid, `par_` for the rayon
//! versions; plain nouns borrow what is stored (`homogeneous_points`,
//! `knots_u`), `to_*` returns a computed copy (`to_control_points`,
//! `to_weights`).
//!
//! The type, its constructors and accessors live here; evaluation in
//! `eval.rs` (point, partials, derivatives, the [`Surface`] impl), grid
//! evaluation in `grid.rs`, scattered batches by Bézier patches in
//! `batch.rs`, and the exact operations (iso-curves,
//! knot insertion, transposition, transformation) in `ops.rs`.

use crate::curve::{KnotVector, SpanTable};
use crate::error::SurfaceError;
use crate::limits::Limits;
use glam::{DVec3, DVec4};

mod batch;
mod eval;
mod grid;
mod ops;
#[cfg(test)]
mod tests;

/// Degrees below this use stack buffers in the general evaluation paths.
const STACK: usize = 32;

/// The largest degree (in each direction) with fixed-size evaluation code,
/// as the `with_width!` lists of `eval.rs` and `grid.rs` name them.
const FIXED_DEGREE: usize = 3;

/// Check a control grid is non-empty, within [`Limits::max_surface_points`]
/// (`rows × columns`, the first row's length), rectangular and finite;
/// returns `(rows, cols)`.
pub(crate) fn check_grid(points: &[Vec<DVec3>]) -> Result<(usize, usize), SurfaceError> {
    let rows = points.len();
    let cols = points.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 {
        return Err(SurfaceError::EmptyGrid { rows, cols });
    }
    Limits::current().check_surface_points("control points (rows × columns)", rows, cols)?;
    for (row, r) in points.iter().enumerate() {
        if r.len() != cols {
            return Err(SurfaceError::GridShape {
                what: "control_points",
                row,
                expected: cols,
                got: r.len(),
            });
        }
        for (j, p) in r.iter().enumerate() {
            if !p.is_finite() {
                let coord = (0..3).find(|&c| !p[c].is_finite()).unwrap_or(0);
                return Err(SurfaceError::PointNotFinite { i: row, j, coord, value: p[coord] });
            }
        }
    }
    Ok((rows, cols))
}

/// A validated rational tensor-product B-spline surface.
///
/// ```
/// use armature::surface::{NurbsSurface, Surface};
/// use glam::DVec3;
/// // A bilinear patch as a degree (1, 1) surface.
/// let s = NurbsSurface::new(1, 1, vec![0., 0., 1., 1.], vec![0., 0., 1., 1.],
///     vec![vec![DVec3::ZERO, DVec3::Y], vec![DVec3::X, DVec3::new(1.0, 1.0, 1.0)]], None)?;
/// assert_eq!(s.point(0.5, 0.5), DVec3::new(0.5, 0.5, 0.25));
/// # Ok::<(), armature::SurfaceError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct NurbsSurface {
    ku: KnotVector,
    kv: KnotVector,
    nu: usize,
    nv: usize,
    points: Vec<DVec4>,
    rational: bool,
    /// Per-span reciprocal knot differences of each direction for the
    /// fixed-degree paths (degrees up to `FIXED_DEGREE`; derived from `ku`
    /// and `kv`; see `curve::SpanTable`).
    tu: SpanTable,
    tv: SpanTable,
}

impl NurbsSurface {
    /// A surface from degrees, full knot vectors (`n + p + 2` values each),
    /// the control grid `control_points[i][j]` (i along u) and optional weights
    /// of the same shape (default 1).
    ///
    /// # Errors
    /// [`SurfaceError::EmptyGrid`], [`SurfaceError::GridShape`] for ragged rows,
    /// [`SurfaceError::Curve`] wrapping the knot-vector errors of either
    /// direction, [`SurfaceError::PointNotFinite`], [`SurfaceError::WeightNotPositive`],
    /// [`SurfaceError::Limit`] for a degree above [`Limits::max_degree`] or
    /// a grid above [`Limits::max_surface_points`].
    pub fn new(
        degree_u: usize,
        degree_v: usize,
        knots_u: Vec<f64>,
        knots_v: Vec<f64>,
        control_points: Vec<Vec<DVec3>>,
        weights: Option<Vec<Vec<f64>>>,
    ) -> Result<Self, SurfaceError> {
        let (nu, nv) = check_grid(&control_points)?;
        let limits = Limits::current();
        limits.check_degree("degree_u", degree_u)?;
        limits.check_degree("degree_v", degree_v)?;
        if let Some(w) = &weights {
            if w.len() != nu {
                return Err(SurfaceError::Count {
                    what: "weights rows",
                    expected: nu,
                    got: w.len(),
                });
            }
            for (row, r) in w.iter().enumerate() {
                if r.len() != nv {
                    return Err(SurfaceError::GridShape {
                        what: "weights",
                        row,
                        expected: nv,
                        got: r.len(),
                    });
                }
            }
        }
        let ku = KnotVector::for_control_points(degree_u, knots_u, nu)
            .map_err(|e| SurfaceError::curve("u direction (knots_u, degree_u)", e))?;
        let kv = KnotVector::for_control_points(degree_v, knots_v, nv)
            .map_err(|e| SurfaceError::curve("v direction (knots_v, degree_v)", e))?;
        let mut points = Vec::with_capacity(nu * nv);
        for (i, row) in control_points.iter().enumerate() {
            for (j, p) in row.iter().enumerate() {
                let w = weights.as_ref().map_or(1.0, |w| w[i][j]);
                if !(w.is_finite() && w > 0.0) {
                    return Err(SurfaceError::WeightNotPositive { i, j, value: w });
                }
                points.push((*p * w).extend(w));
            }
        }
        Ok(Self::from_parts(ku, kv, nu, nv, points))
    }

    /// Build from validated knot vectors and homogeneous points (row-major by i).
    pub(crate) fn from_parts(
        ku: KnotVector,
        kv: KnotVector,
        nu: usize,
        nv: usize,
        points: Vec<DVec4>,
    ) -> Self {
        debug_assert_eq!(points.len(), nu * nv);
        let rational = points.iter().any(|h| h.w != 1.0);
        let (tu, tv) = (SpanTable::new(&ku, FIXED_DEGREE), SpanTable::new(&kv, FIXED_DEGREE));
        Self { ku, kv, nu, nv, points, rational, tu, tv }
    }

    /// A surface from validated knot vectors and homogeneous points.
    ///
    /// # Errors
    /// [`SurfaceError::Count`] when the grid does not match the knot vectors,
    /// [`SurfaceError::WeightNotPositive`] / [`SurfaceError::PointNotFinite`],
    /// [`SurfaceError::Limit`] for a degree or grid above [`Limits::current`].
    pub fn from_homogeneous(
        ku: KnotVector,
        kv: KnotVector,
        points: Vec<Vec<DVec4>>,
    ) -> Result<Self, SurfaceError> {
        let (nu, nv) = (ku.num_control_points(), kv.num_control_points());
        let limits = Limits::current();
        limits.check_degree("degree_u", ku.degree())?;
        limits.check_degree("degree_v", kv.degree())?;
        limits.check_surface_points("control points (rows × columns)", nu, nv)?;
        if points.len() != nu {
            return Err(SurfaceError::Count {
                what: "control rows (u)",
                expected: nu,
                got: points.len(),
            });
        }
        let mut flat = Vec::with_capacity(nu * nv);
        for (i, row) in points.iter().enumerate() {
            if row.len() != nv {
                return Err(SurfaceError::GridShape {
                    what: "control_points",
                    row: i,
                    expected: nv,
                    got: row.len(),
                });
            }
            for (j, h) in row.iter().enumerate() {
                if !(h.w.is_finite() && h.w > 0.0) {
                    return Err(SurfaceError::WeightNotPositive { i, j, value: h.w });
                }
                if !h.is_finite() {
                    let coord = (0..3).find(|&c| !h[c].is_finite()).unwrap_or(0);
                    return Err(SurfaceError::PointNotFinite { i, j, coord, value: h[coord] });
                }
                flat.push(*h);
            }
        }
        Ok(Self::from_parts(ku, kv, nu, nv, flat))
    }

    /// Degree in u.
    #[must_use]
    pub fn degree_u(&self) -> usize {
        self.ku.degree()
    }
    /// Degree in v.
    #[must_use]
    pub fn degree_v(&self) -> usize {
        self.kv.degree()
    }
    /// Knot vector in u.
    #[must_use]
    pub fn knots_u(&self) -> &KnotVector {
        &self.ku
    }
    /// Knot vector in v.
    #[must_use]
    pub fn knots_v(&self) -> &KnotVector {
        &self.kv
    }
    /// Grid size `(n_u, n_v)`.
    #[must_use]
    pub fn grid_size(&self) -> (usize, usize) {
        (self.nu, self.nv)
    }
    /// Whether any weight differs from one.
    #[must_use]
    pub fn is_rational(&self) -> bool {
        self.rational
    }
    /// Homogeneous control point `(w·P, w)` at `(i, j)`.
    ///
    /// # Panics
    /// If `i` or `j` is out of range.
    #[must_use]
    pub fn homogeneous(&self, i: usize, j: usize) -> DVec4 {
        self.points[i * self.nv + j]
    }
    /// The homogeneous control points `(w·P, w)` as stored, row-major by
    /// `i`: `(i, j)` is at `i·n_v + j`.
    #[must_use]
    pub fn homogeneous_points(&self) -> &[DVec4] {
        &self.points
    }
    /// A copy of the control grid in the ambient space, `[i][j]` (each
    /// point divided by its weight), in the shape [`NurbsSurface::new`] takes.
    #[must_use]
    pub fn to_control_points(&self) -> Vec<Vec<DVec3>> {
        (0..self.nu)
            .map(|i| (0..self.nv).map(|j| project(self.homogeneous(i, j))).collect())
            .collect()
    }
    /// A copy of the weights, `[i][j]`, in the shape [`NurbsSurface::new`] takes.
    #[must_use]
    pub fn to_weights(&self) -> Vec<Vec<f64>> {
        (0..self.nu).map(|i| (0..self.nv).map(|j| self.homogeneous(i, j).w).collect()).collect()
    }
}

#[inline]
fn project(h: DVec4) -> DVec3 {
    h.truncate() / h.w
}
