//! Curves: knot vectors, basis functions, B-spline/NURBS, Bezier and
//! Catmull-Rom curves, exact conics, and the operations on them.
//!
//! Everything here is `f64`: curves are exact geometry and must agree with
//! CAD kernels (OpenNURBS) to machine precision.
//!
//! ## Names
//!
//! Every curve kind, and [`NurbsSurface`](crate::surface::NurbsSurface), uses
//! the same words: `point` at one parameter, `point_and_derivative` /
//! `partials` for the first derivatives in one pass, `derivatives` for all up
//! to an order, `points_into` / `sample_points_grid` for many parameters into
//! caller-owned buffers; `split_at(t)` and `elevate_degree(t)` for
//! subdivision and degree elevation (a `Result` where the input or the
//! [`Limits`](crate::limits::Limits) can refuse it). A getter named by a plain
//! noun borrows what is stored (`knots`, `homogeneous_points`,
//! [`BezierCurve::control_points`]); `to_*` returns a computed copy
//! ([`NurbsCurve::to_control_points`], [`NurbsCurve::to_weights`]), as
//! control points are stored homogeneous.

mod arclen;
mod basis;
mod bezier;
mod catmull_rom;
mod conic;
mod knot_averaging;
mod knots;
mod nearest;
mod nurbs;
mod ops;
mod segment;
mod span_table;

pub(crate) use arclen::integrate;
pub use arclen::ArcLengthParam;
pub(crate) use basis::with_width;
pub use basis::{
    basis_funs, basis_funs_d1, basis_recursive, ders_basis_funs, ders_basis_funs_into,
    BasisWorkspace,
};
pub use bezier::BezierCurve;
pub use catmull_rom::{CatmullRom, Ends, Parameterization};
pub use conic::{arc, circle, ellipse, elliptical_arc};
pub(crate) use knots::table_bucket;
pub use knots::{DistinctKnots, KnotVector};
pub use nearest::ClosestPoint;
pub use nurbs::{CurveWorkspace, NurbsCurve, NurbsCurve2, NurbsCurve3};
pub(crate) use segment::extraction_operator;
pub(crate) use span_table::{span_of, SpanTable};

/// Knot vectors and parameters shared by the property tests of the curve
/// and surface batches.
#[cfg(test)]
pub(crate) mod test_support {
    /// A clamped knot vector of degree `p` on `[lo, lo + width]` from gaps
    /// between knots, the last one closing the domain (their ratio up to
    /// 1000 : 1), and multiplicities (`1 ..= p`), for as many control
    /// points as that makes.
    pub(crate) fn clamped_knots(
        p: usize,
        gaps: &[f64],
        mults: &[usize],
        lo: f64,
        width: f64,
    ) -> Vec<f64> {
        let mut inner = Vec::new();
        let mut at = 0.0;
        let (last, gaps) = gaps.split_last().expect("a gap");
        for (g, &m) in gaps.iter().zip(mults) {
            at += g;
            inner.extend(std::iter::repeat_n(at, m.clamp(1, p)));
        }
        let total = at + last;
        let mut out = vec![lo; p + 1];
        out.extend(inner.iter().map(|x| lo + x / total * width));
        out.extend(std::iter::repeat_n(lo + width, p + 1));
        out
    }

    /// Every knot and the floats beside it, the outside of the domain,
    /// NaN and ±∞.
    pub(crate) fn knot_edges(kv: &[f64]) -> Vec<f64> {
        let (a, b) = (kv[0], kv[kv.len() - 1]);
        let mut out: Vec<f64> = kv.iter().flat_map(|&x| [x, x.next_down(), x.next_up()]).collect();
        out.extend([a - 1.0, b + 1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        out
    }
}
