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
pub use knots::{DistinctKnots, KnotVector};
pub use nearest::ClosestPoint;
pub use nurbs::{CurveWorkspace, NurbsCurve, NurbsCurve2, NurbsCurve3};
pub(crate) use segment::extraction_operator;
pub(crate) use span_table::{span_of, SpanTable};
