//! Curve descriptions: plain serde data (JSON, TOML, …) that turns into a
//! validated curve, and back.
//!
//! A [`CurveDescription`] is what a file holds. Loading is two checks, both
//! with the offending field named:
//!
//! 1. **Shape**, while deserialising: the `kind` is known, every field the
//!    kind needs is present, no field of another kind is present, every value
//!    has the right type. With `serde_path_to_error` the message carries the
//!    field path (`curve.knots[2]: invalid type: null, expected f64`).
//! 2. **Geometry**, in [`CurveDescription::to_curve`]: points all of one
//!    dimension (2 or 3), knots, degree, weights, radii and angles as the
//!    curve constructors demand. The answer is a [`DescError`] whose message
//!    starts with the field (`knots: knot vector must be non-decreasing:
//!    knots[4] = 0.3 < knots[3] = 0.5`).
//!
//! # The format
//!
//! One object; `kind` selects the curve and defaults to `"nurbs"`. Points
//! are arrays of 2 or 3 numbers (`[x, y]` or `[x, y, z]`), all of the same
//! dimension within one curve; the dimension of the points is the dimension
//! of the curve. Angles are in radians.
//!
//! | `kind` | fields (optional ones with their default) |
//! |---|---|
//! | `nurbs` (default) | `degree`, `knots` (all `n + p + 2` values for `n + 1` control points), `control_points`, `weights` (all 1) |
//! | `bezier` | `control_points` (degree = count − 1) |
//! | `catmull_rom` | `points` (interpolated), `parameterization`: `"uniform"`, `"centripetal"` or `"chordal"` (`"centripetal"`), `closed` (`false`) |
//! | `circle` | `center`, `radius`, `x_axis` (`[1, 0(, 0)]`), `y_axis` (`[0, 1(, 0)]`) |
//! | `arc` | `center`, `radius`, `start_angle_radians`, `end_angle_radians`, `x_axis`, `y_axis` |
//! | `ellipse` | `center`, `radii` (`[rx, ry]`), `x_axis`, `y_axis`, `start_angle_radians` (`0`), `end_angle_radians` (`start_angle_radians + 2π`) |
//!
//! The conics are the exact rational quadratic NURBS of
//! [`crate::curve::elliptical_arc`], on the domain `[0, 1]`, starting on
//! `x_axis`; the axes need not be unit or orthogonal (`x_axis` is normalised
//! and `y_axis` orthogonalised against it).
//!
//! ```
//! use armature::desc::{Curve, CurveDescription};
//! let json = r#"{
//!     "degree": 2,
//!     "knots": [0, 0, 0, 1, 2, 3, 4, 4, 5, 5, 5],
//!     "control_points": [[0,0],[1,1],[2,0],[3,1],[4,0],[5,1],[6,0],[7,1]]
//! }"#;
//! let desc: CurveDescription = serde_json::from_str(json)?;
//! let Curve::Dim2(curve) = desc.to_curve()? else { unreachable!() };
//! assert_eq!(curve.domain(), (0.0, 5.0));
//! // And back: a curve serialises to a `nurbs` description.
//! let again = CurveDescription::from(&curve);
//! assert_eq!(again.to_curve()?, Curve::Dim2(curve));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::curve::{
    elliptical_arc, BezierCurve, CatmullRom, Ends, NurbsCurve, NurbsCurve2, NurbsCurve3,
    Parameterization,
};
use crate::error::CurveError;
use crate::error::ParameterError;
use crate::math::ControlPoint;
use glam::{DVec2, DVec3, DVec4};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

use super::{check_fields, DescError, DescErrorReason, ShapeError};

/// A point as it appears in a description: 2 or 3 coordinates.
pub type PointDescription = Vec<f64>;

/// Any curve armature can describe, as plain data.
///
/// Deserialises from an object whose `kind` field (default `"nurbs"`) picks
/// the variant; serialises with an explicit `kind`. See the
/// [module docs](self) for the format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", try_from = "RawDescription")]
#[non_exhaustive]
pub enum CurveDescription {
    /// A B-spline or NURBS curve given by its data.
    Nurbs(NurbsDescription),
    /// A Bezier curve given by its control points.
    Bezier(BezierDescription),
    /// A Catmull-Rom spline through the given points.
    CatmullRom(CatmullRomDescription),
    /// A full circle.
    Circle(CircleDescription),
    /// A circular arc.
    Arc(ArcDescription),
    /// An ellipse or elliptical arc.
    Ellipse(EllipseDescription),
}

/// A NURBS curve: `{"degree": 2, "knots": [...], "control_points": [...], "weights": [...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NurbsDescription {
    /// Degree `p >= 1`.
    pub degree: usize,
    /// The full knot vector: `n + p + 2` non-decreasing values for `n + 1` control points.
    pub knots: Vec<f64>,
    /// Control points, 2 or 3 coordinates each, all the same.
    pub control_points: Vec<PointDescription>,
    /// Positive weights, one per control point; `None` means all 1 (a B-spline).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
}

/// A Bezier curve of degree `control_points.len() - 1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BezierDescription {
    /// Control points, 2 or 3 coordinates each, all the same.
    pub control_points: Vec<PointDescription>,
}

/// A Catmull-Rom spline through `points`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatmullRomDescription {
    /// The points the spline passes through, 2 or 3 coordinates each.
    pub points: Vec<PointDescription>,
    /// Parameter spacing; default centripetal.
    #[serde(default)]
    pub parameterization: Parameterization,
    /// Whether the spline closes back to its first point; default `false`.
    #[serde(default)]
    pub closed: bool,
}

/// A full circle around `center`, starting on `x_axis`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleDescription {
    /// Centre, 2 or 3 coordinates.
    pub center: PointDescription,
    /// Radius, positive.
    pub radius: f64,
    /// Direction of the start point; default `[1, 0]` / `[1, 0, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_axis: Option<PointDescription>,
    /// Second axis of the plane; default `[0, 1]` / `[0, 1, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_axis: Option<PointDescription>,
}

/// A circular arc from `start_angle_radians` to `end_angle_radians` (radians, measured from
/// `x_axis` towards `y_axis`, `0 < end - start <= 2π`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArcDescription {
    /// Centre, 2 or 3 coordinates.
    pub center: PointDescription,
    /// Radius, positive.
    pub radius: f64,
    /// Start angle in radians (files may also say `start_angle`).
    #[serde(alias = "start_angle")]
    pub start_angle_radians: f64,
    /// End angle in radians (files may also say `end_angle`).
    #[serde(alias = "end_angle")]
    pub end_angle_radians: f64,
    /// Direction of angle 0; default `[1, 0]` / `[1, 0, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_axis: Option<PointDescription>,
    /// Direction of angle π/2; default `[0, 1]` / `[0, 1, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_axis: Option<PointDescription>,
}

/// An ellipse `center + rx·cos θ·x_axis + ry·sin θ·y_axis`, in full or for
/// `θ` from `start_angle_radians` to `end_angle_radians` (radians).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EllipseDescription {
    /// Centre, 2 or 3 coordinates.
    pub center: PointDescription,
    /// Semi-axes `[rx, ry]` along `x_axis` and `y_axis`, positive.
    pub radii: [f64; 2],
    /// Direction of the `rx` semi-axis; default `[1, 0]` / `[1, 0, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_axis: Option<PointDescription>,
    /// Direction of the `ry` semi-axis; default `[0, 1]` / `[0, 1, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_axis: Option<PointDescription>,
    /// Start angle in radians; default 0 (files may also say `start_angle`).
    #[serde(default, skip_serializing_if = "Option::is_none", alias = "start_angle")]
    pub start_angle_radians: Option<f64>,
    /// End angle in radians; default `start_angle_radians + 2π` (the full
    /// ellipse; files may also say `end_angle`).
    #[serde(default, skip_serializing_if = "Option::is_none", alias = "end_angle")]
    pub end_angle_radians: Option<f64>,
}

/// A curve built from a description: every kind becomes a NURBS curve, of
/// the dimension of its points.
#[derive(Debug, Clone, PartialEq)]
pub enum Curve {
    /// From 2-D points.
    Dim2(NurbsCurve2),
    /// From 3-D points.
    Dim3(NurbsCurve3),
}

impl Curve {
    /// 2 or 3.
    #[must_use]
    pub fn dimension(&self) -> usize {
        match self {
            Curve::Dim2(_) => 2,
            Curve::Dim3(_) => 3,
        }
    }

    /// The parametric domain.
    #[must_use]
    pub fn domain(&self) -> (f64, f64) {
        match self {
            Curve::Dim2(c) => c.domain(),
            Curve::Dim3(c) => c.domain(),
        }
    }

    /// The point and first derivative at `u`, as coordinate vectors of the
    /// curve's dimension (`u` is clamped to the domain, as
    /// [`NurbsCurve::point_and_derivative`] does).
    #[must_use]
    pub fn point_and_derivative_coords(&self, u: f64) -> (Vec<f64>, Vec<f64>) {
        match self {
            Curve::Dim2(c) => {
                let (p, d) = c.point_and_derivative(u);
                (p.to_array().to_vec(), d.to_array().to_vec())
            }
            Curve::Dim3(c) => {
                let (p, d) = c.point_and_derivative(u);
                (p.to_array().to_vec(), d.to_array().to_vec())
            }
        }
    }

    /// The curve in 3-D: a 3-D curve as it is, a 2-D curve placed in the
    /// `z = 0` plane (same knots and weights, so exactly the same curve).
    #[must_use]
    pub fn to_3d(&self) -> NurbsCurve3 {
        match self {
            Curve::Dim2(c) => {
                let h = c.homogeneous_points().iter().map(|h| DVec4::new(h.x, h.y, 0.0, h.z));
                NurbsCurve::from_parts(c.knot_vector().clone(), h.collect())
            }
            Curve::Dim3(c) => c.clone(),
        }
    }

    /// The `nurbs` description of this curve.
    #[must_use]
    pub fn to_description(&self) -> CurveDescription {
        match self {
            Curve::Dim2(c) => c.into(),
            Curve::Dim3(c) => c.into(),
        }
    }
}

impl CurveDescription {
    /// The value of the `kind` field.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            CurveDescription::Nurbs(_) => "nurbs",
            CurveDescription::Bezier(_) => "bezier",
            CurveDescription::CatmullRom(_) => "catmull_rom",
            CurveDescription::Circle(_) => "circle",
            CurveDescription::Arc(_) => "arc",
            CurveDescription::Ellipse(_) => "ellipse",
        }
    }

    /// Build the curve, validating every field.
    ///
    /// # Errors
    /// A [`DescError`] naming the first invalid field: points of mixed or
    /// unsupported dimension, or any [`CurveError`] of the curve's
    /// constructor, attributed to the field it concerns.
    pub fn to_curve(&self) -> Result<Curve, DescError> {
        let dim = self.dimension()?;
        Ok(match dim {
            2 => Curve::Dim2(self.build::<DVec2>()?),
            _ => Curve::Dim3(self.build::<DVec3>()?),
        })
    }

    /// Build the curve in 3-D, as surfaces need it: 2-D points lie in the
    /// `z = 0` plane ([`Curve::to_3d`]).
    ///
    /// # Errors
    /// As [`CurveDescription::to_curve`].
    pub fn to_curve3(&self) -> Result<NurbsCurve3, DescError> {
        self.to_curve().map(|c| c.to_3d())
    }

    /// Check the description without keeping the curve.
    ///
    /// # Errors
    /// As [`CurveDescription::to_curve`].
    pub fn validate(&self) -> Result<(), DescError> {
        self.to_curve().map(drop)
    }

    /// The dimension of the points (2 or 3), checking that they agree.
    ///
    /// # Errors
    /// [`DescErrorReason::NoPoints`], [`DescErrorReason::PointDimension`] or
    /// [`DescErrorReason::MixedDimensions`].
    pub fn dimension(&self) -> Result<usize, DescError> {
        match self {
            CurveDescription::Nurbs(d) => list_dimension("control_points", &d.control_points),
            CurveDescription::Bezier(d) => list_dimension("control_points", &d.control_points),
            CurveDescription::CatmullRom(d) => list_dimension("points", &d.points),
            CurveDescription::Circle(d) => center_dimension(&d.center, &d.x_axis, &d.y_axis),
            CurveDescription::Arc(d) => center_dimension(&d.center, &d.x_axis, &d.y_axis),
            CurveDescription::Ellipse(d) => center_dimension(&d.center, &d.x_axis, &d.y_axis),
        }
    }

    fn build<P: ControlPoint>(&self) -> Result<NurbsCurve<P>, DescError> {
        let kind = self.kind();
        let at = |e: CurveError| DescError::new(field_of(kind, &e), e);
        match self {
            CurveDescription::Nurbs(d) => NurbsCurve::new(
                d.degree,
                d.knots.clone(),
                to_points(&d.control_points),
                d.weights.clone(),
            )
            .map_err(at),
            CurveDescription::Bezier(d) => {
                BezierCurve::new(to_points(&d.control_points)).map(|b| b.to_nurbs()).map_err(at)
            }
            CurveDescription::CatmullRom(d) => CatmullRom::new(
                to_points(&d.points),
                d.parameterization,
                Ends::from_closed(d.closed),
            )
            .map(|c| c.to_nurbs())
            .map_err(at),
            CurveDescription::Circle(d) => {
                let (x, y) = axes::<P>(&d.x_axis, &d.y_axis);
                crate::curve::circle(P::from_coords(&d.center), x, y, d.radius).map_err(at)
            }
            CurveDescription::Arc(d) => {
                let (x, y) = axes::<P>(&d.x_axis, &d.y_axis);
                crate::curve::arc(
                    P::from_coords(&d.center),
                    x,
                    y,
                    d.radius,
                    d.start_angle_radians,
                    d.end_angle_radians,
                )
                .map_err(at)
            }
            CurveDescription::Ellipse(d) => {
                let (x, y) = axes::<P>(&d.x_axis, &d.y_axis);
                let start = d.start_angle_radians.unwrap_or(0.0);
                let end = d.end_angle_radians.unwrap_or(start + TAU);
                let [rx, ry] = d.radii;
                elliptical_arc(P::from_coords(&d.center), x, y, rx, ry, start, end).map_err(at)
            }
        }
    }
}

/// The points of a description as `P` (dimensions already checked).
fn to_points<P: ControlPoint>(points: &[PointDescription]) -> Vec<P> {
    points.iter().map(|c| P::from_coords(c)).collect()
}

/// The plane axes, defaulting to the coordinate axes.
fn axes<P: ControlPoint>(x: &Option<PointDescription>, y: &Option<PointDescription>) -> (P, P) {
    let x = x.as_deref().map_or_else(|| P::from_coords(&[1.0]), P::from_coords);
    let y = y.as_deref().map_or_else(|| P::from_coords(&[0.0, 1.0]), P::from_coords);
    (x, y)
}

fn list_dimension(field: &'static str, points: &[PointDescription]) -> Result<usize, DescError> {
    let first = points.first().ok_or_else(|| DescError::new(field, DescErrorReason::NoPoints))?;
    let dim = first.len();
    if !(2..=3).contains(&dim) {
        return Err(DescError::new(
            field,
            DescErrorReason::PointDimension { field, index: 0, got: dim },
        ));
    }
    if let Some(index) = points.iter().position(|p| p.len() != dim) {
        let first = if field == "points" { "points[0]" } else { "control_points[0]" };
        return Err(DescError::new(
            field,
            DescErrorReason::MixedDimensions {
                field,
                index,
                got: points[index].len(),
                first,
                expected: dim,
            },
        ));
    }
    Ok(dim)
}

fn center_dimension(
    center: &PointDescription,
    x_axis: &Option<PointDescription>,
    y_axis: &Option<PointDescription>,
) -> Result<usize, DescError> {
    let dim = center.len();
    if !(2..=3).contains(&dim) {
        return Err(DescError::new(
            "center",
            DescErrorReason::PointDimension { field: "center", index: 0, got: dim },
        ));
    }
    for (field, axis) in [("x_axis", x_axis), ("y_axis", y_axis)] {
        if let Some(a) = axis {
            if a.len() != dim {
                return Err(DescError::new(
                    field,
                    DescErrorReason::MixedDimensions {
                        field,
                        index: 0,
                        got: a.len(),
                        first: "center",
                        expected: dim,
                    },
                ));
            }
        }
    }
    Ok(dim)
}

/// The description field a constructor error is about.
fn field_of(kind: &'static str, e: &CurveError) -> String {
    use CurveError as E;
    let points = if kind == "catmull_rom" { "points" } else { "control_points" };
    let name = match e {
        E::KnotNotFinite { .. }
        | E::KnotsDecreasing { .. }
        | E::KnotCount { .. }
        | E::MultiplicityTooHigh { .. }
        | E::EmptyDomain { .. } => "knots",
        E::DegreeTooHigh { .. } | E::DegreeZero => {
            if kind == "nurbs" {
                "degree"
            } else {
                points
            }
        }
        E::PointNotFinite { .. } | E::TooFewPoints { .. } | E::CoincidentPoints { .. } => points,
        E::WeightNotPositive { .. } | E::WeightCount { .. } | E::TransformWeight { .. } => {
            "weights"
        }
        // The points of a Bezier or Catmull-Rom spline are checked as the
        // control points of its NURBS form.
        E::Parameter(ParameterError::Vector { name: "control_points" | "points", .. }) => points,
        E::Parameter(p) => match p.name() {
            "rx" => "radii[0]",
            "ry" => "radii[1]",
            "start angle" => "start_angle_radians",
            "sweep (end - start)" => "end_angle_radians",
            other => other,
        },
        E::OutsideDomain { name, .. } => name,
        // A NURBS curve's degree is its own field; a Bezier curve's is its
        // number of control points less one. Every count limit is the
        // number of points given.
        E::Limit(l) if l.limit == "max_degree" && kind == "nurbs" => "degree",
        E::Limit(_) => points,
    };
    name.to_owned()
}

impl<P: ControlPoint> From<&NurbsCurve<P>> for NurbsDescription {
    /// The exact data of `curve`; weights are left out when all are 1.
    fn from(curve: &NurbsCurve<P>) -> Self {
        let control_points = curve
            .to_control_points()
            .iter()
            .map(|p| (0..P::DIM).map(|i| p.coord(i)).collect())
            .collect();
        Self {
            degree: curve.degree(),
            knots: curve.knots().to_vec(),
            control_points,
            weights: curve.is_rational().then(|| curve.to_weights()),
        }
    }
}

impl<P: ControlPoint> From<&NurbsCurve<P>> for CurveDescription {
    /// The `nurbs` description of `curve`.
    fn from(curve: &NurbsCurve<P>) -> Self {
        CurveDescription::Nurbs(curve.into())
    }
}

fn coords<P: ControlPoint>(points: &[P]) -> Vec<PointDescription> {
    points.iter().map(|p| (0..P::DIM).map(|i| p.coord(i)).collect()).collect()
}

impl<P: ControlPoint> From<&BezierCurve<P>> for CurveDescription {
    /// The `bezier` description of `curve`.
    fn from(curve: &BezierCurve<P>) -> Self {
        CurveDescription::Bezier(BezierDescription {
            control_points: coords(curve.control_points()),
        })
    }
}

impl<P: ControlPoint> From<&CatmullRom<P>> for CurveDescription {
    /// The `catmull_rom` description of `curve`.
    fn from(curve: &CatmullRom<P>) -> Self {
        CurveDescription::CatmullRom(CatmullRomDescription {
            points: coords(curve.points()),
            parameterization: curve.parameterization(),
            closed: curve.is_closed(),
        })
    }
}

impl From<&Curve> for CurveDescription {
    fn from(curve: &Curve) -> Self {
        curve.to_description()
    }
}

// ---------------------------------------------------------------------------
// Deserialisation: one flat object, checked per kind.
//
// serde's internally tagged enums cannot default the tag, and they buffer the
// object before deserialising the variant, which loses the field paths that
// serde_path_to_error reports. A flat struct of optional fields keeps both:
// type errors point at the field (`curve.knots[2]`), and the per-kind check
// below names the missing or foreign field.

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Kind {
    #[default]
    Nurbs,
    Bezier,
    CatmullRom,
    Circle,
    Arc,
    Ellipse,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Nurbs => "nurbs",
            Kind::Bezier => "bezier",
            Kind::CatmullRom => "catmull_rom",
            Kind::Circle => "circle",
            Kind::Arc => "arc",
            Kind::Ellipse => "ellipse",
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDescription {
    #[serde(default)]
    kind: Kind,
    degree: Option<usize>,
    knots: Option<Vec<f64>>,
    control_points: Option<Vec<PointDescription>>,
    weights: Option<Vec<f64>>,
    points: Option<Vec<PointDescription>>,
    parameterization: Option<Parameterization>,
    closed: Option<bool>,
    center: Option<PointDescription>,
    radius: Option<f64>,
    radii: Option<[f64; 2]>,
    x_axis: Option<PointDescription>,
    y_axis: Option<PointDescription>,
    #[serde(alias = "start_angle")]
    start_angle_radians: Option<f64>,
    #[serde(alias = "end_angle")]
    end_angle_radians: Option<f64>,
}

impl TryFrom<RawDescription> for CurveDescription {
    type Error = ShapeError;

    fn try_from(r: RawDescription) -> Result<Self, ShapeError> {
        let kind = r.kind;
        let present: [(&'static str, bool); 14] = [
            ("degree", r.degree.is_some()),
            ("knots", r.knots.is_some()),
            ("control_points", r.control_points.is_some()),
            ("weights", r.weights.is_some()),
            ("points", r.points.is_some()),
            ("parameterization", r.parameterization.is_some()),
            ("closed", r.closed.is_some()),
            ("center", r.center.is_some()),
            ("radius", r.radius.is_some()),
            ("radii", r.radii.is_some()),
            ("x_axis", r.x_axis.is_some()),
            ("y_axis", r.y_axis.is_some()),
            ("start_angle_radians", r.start_angle_radians.is_some()),
            ("end_angle_radians", r.end_angle_radians.is_some()),
        ];
        let allowed: &[&str] = match kind {
            Kind::Nurbs => &["degree", "knots", "control_points", "weights"],
            Kind::Bezier => &["control_points"],
            Kind::CatmullRom => &["points", "parameterization", "closed"],
            Kind::Circle => &["center", "radius", "x_axis", "y_axis"],
            Kind::Arc => &[
                "center",
                "radius",
                "x_axis",
                "y_axis",
                "start_angle_radians",
                "end_angle_radians",
            ],
            Kind::Ellipse => {
                &["center", "radii", "x_axis", "y_axis", "start_angle_radians", "end_angle_radians"]
            }
        };
        check_fields(kind.name(), &present, allowed)?;
        let need = |field: &'static str| ShapeError::missing(kind.name(), field);
        Ok(match kind {
            Kind::Nurbs => CurveDescription::Nurbs(NurbsDescription {
                degree: r.degree.ok_or_else(|| need("degree"))?,
                knots: r.knots.ok_or_else(|| need("knots"))?,
                control_points: r.control_points.ok_or_else(|| need("control_points"))?,
                weights: r.weights,
            }),
            Kind::Bezier => CurveDescription::Bezier(BezierDescription {
                control_points: r.control_points.ok_or_else(|| need("control_points"))?,
            }),
            Kind::CatmullRom => CurveDescription::CatmullRom(CatmullRomDescription {
                points: r.points.ok_or_else(|| need("points"))?,
                parameterization: r.parameterization.unwrap_or_default(),
                closed: r.closed.unwrap_or(false),
            }),
            Kind::Circle => CurveDescription::Circle(CircleDescription {
                center: r.center.ok_or_else(|| need("center"))?,
                radius: r.radius.ok_or_else(|| need("radius"))?,
                x_axis: r.x_axis,
                y_axis: r.y_axis,
            }),
            Kind::Arc => CurveDescription::Arc(ArcDescription {
                center: r.center.ok_or_else(|| need("center"))?,
                radius: r.radius.ok_or_else(|| need("radius"))?,
                start_angle_radians: r
                    .start_angle_radians
                    .ok_or_else(|| need("start_angle_radians"))?,
                end_angle_radians: r.end_angle_radians.ok_or_else(|| need("end_angle_radians"))?,
                x_axis: r.x_axis,
                y_axis: r.y_axis,
            }),
            Kind::Ellipse => CurveDescription::Ellipse(EllipseDescription {
                center: r.center.ok_or_else(|| need("center"))?,
                radii: r.radii.ok_or_else(|| need("radii"))?,
                x_axis: r.x_axis,
                y_axis: r.y_axis,
                start_angle_radians: r.start_angle_radians,
                end_angle_radians: r.end_angle_radians,
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(json: &str) -> Result<CurveDescription, String> {
        serde_json::from_str(json).map_err(|e| e.to_string())
    }

    const EX23: &str = r#"{"degree": 2, "knots": [0,0,0,1,2,3,4,4,5,5,5],
        "control_points": [[0,0,0],[1,2,0],[3,3,1],[4,1,0],[5,0,2],[6,2,0],[7,3,0],[8,0,1]]}"#;

    #[test]
    fn kind_defaults_to_nurbs() {
        let d = parse(EX23).unwrap();
        assert_eq!(d.kind(), "nurbs");
        let Curve::Dim3(c) = d.to_curve().unwrap() else { panic!("expected a 3-D curve") };
        assert_eq!(c.degree(), 2);
        assert_eq!(c.domain(), (0.0, 5.0));
        assert!(!c.is_rational());
    }

    #[test]
    fn nurbs_round_trips_through_json() {
        let weights = [1.0, 0.5, 2.0, 1.0, 0.1, 1.0, 3.0, 1.0];
        let pts: Vec<DVec3> =
            (0..8).map(|i| DVec3::new(i as f64 * 0.1, (i * i) as f64 / 3.0, 1.0 / 7.0)).collect();
        let c = NurbsCurve3::new(
            2,
            vec![0., 0., 0., 0.1, 0.2, 0.3, 0.4, 0.4, 0.7, 0.7, 0.7],
            pts,
            Some(weights.to_vec()),
        )
        .unwrap();
        let d = CurveDescription::from(&c);
        let json = serde_json::to_string(&d).unwrap();
        assert!(json.contains(r#""kind":"nurbs""#), "{json}");
        let back = parse(&json).unwrap();
        assert_eq!(back, d);
        let Curve::Dim3(c2) = back.to_curve().unwrap() else { panic!("expected a 3-D curve") };
        // Bit-exact: serde_json prints shortest round-trip representations.
        assert_eq!(c2.knots(), c.knots());
        assert_eq!(c2.to_weights(), c.to_weights());
        assert_eq!(c2.to_control_points(), c.to_control_points());
    }

    #[test]
    fn b_spline_round_trip_omits_weights() {
        let d = parse(EX23).unwrap();
        let c = d.to_curve().unwrap();
        let json = serde_json::to_string(&c.to_description()).unwrap();
        assert!(!json.contains("weights"), "{json}");
        assert_eq!(parse(&json).unwrap().to_curve().unwrap(), c);
    }

    #[test]
    fn two_d_points_make_a_2d_curve() {
        let d =
            parse(r#"{"degree": 1, "knots": [0,0,1,1], "control_points": [[0,0],[2,1]]}"#).unwrap();
        let c = d.to_curve().unwrap();
        assert_eq!(c.dimension(), 2);
        let (p, dp) = c.point_and_derivative_coords(0.5);
        assert_eq!(p, vec![1.0, 0.5]);
        assert_eq!(dp, vec![2.0, 1.0]);
    }

    #[test]
    fn every_kind_round_trips() {
        let cases = [
            r#"{"kind":"circle","center":[1,2],"radius":3}"#,
            r#"{"kind":"circle","center":[0,0,1],"radius":0.5,"x_axis":[1,1,0],"y_axis":[0,0,1]}"#,
            r#"{"kind":"arc","center":[0,0],"radius":2,"start_angle_radians":0,"end_angle_radians":4.71238898038469}"#,
            r#"{"kind":"ellipse","center":[0,0],"radii":[3,1]}"#,
            r#"{"kind":"ellipse","center":[0,0,0],"radii":[3,1],"start_angle_radians":0.5,"end_angle_radians":2}"#,
            r#"{"kind":"bezier","control_points":[[0,0],[1,2],[3,0]]}"#,
            r#"{"kind":"catmull_rom","points":[[0,0],[1,2],[3,0],[4,1]],"parameterization":"chordal","closed":true}"#,
        ];
        for json in cases {
            let d = parse(json).unwrap_or_else(|e| panic!("{json}: {e}"));
            let again = parse(&serde_json::to_string(&d).unwrap()).unwrap();
            assert_eq!(again, d, "{json}");
        }
    }

    #[test]
    fn circle_description_is_exact() {
        let d = parse(r#"{"kind":"circle","center":[1,2],"radius":3}"#).unwrap();
        let Curve::Dim2(c) = d.to_curve().unwrap() else { panic!("expected a 2-D curve") };
        for i in 0..=100 {
            let p = c.point(i as f64 / 100.0);
            assert!(((p - DVec2::new(1.0, 2.0)).length() - 3.0).abs() < 1e-14, "{p:?}");
        }
        assert_eq!(c.point(0.0), DVec2::new(4.0, 2.0));
    }

    #[test]
    fn catmull_rom_defaults() {
        let d = parse(r#"{"kind":"catmull_rom","points":[[0,0],[1,1]]}"#).unwrap();
        let CurveDescription::CatmullRom(c) = d else { panic!("expected catmull_rom") };
        assert_eq!(c.parameterization, Parameterization::Centripetal);
        assert!(!c.closed);
    }

    fn err(json: &str) -> String {
        match parse(json) {
            Err(e) => e,
            Ok(d) => match d.to_curve() {
                Err(e) => e.to_string(),
                Ok(c) => panic!("{json} should be rejected, got {c:?}"),
            },
        }
    }

    #[test]
    fn invalid_descriptions_name_field_and_value() {
        let cases = [
            (
                r#"{"degree":2,"knots":[0,0,0,0.5,0.3,1,1,1],"control_points":[[0,0],[1,1],[2,0],[3,1],[4,0]]}"#,
                "knots: knot vector must be non-decreasing: knots[4] = 0.3 < knots[3] = 0.5",
            ),
            (
                r#"{"degree":2,"knots":[0,0,0,1,1],"control_points":[[0,0],[1,1],[2,0]]}"#,
                "knots: knot vector has 5 values but 3 control points of degree 2 need n + p + 1 = 6",
            ),
            (
                r#"{"degree":3,"knots":[0,0,0,1,1,1],"control_points":[[0,0],[1,1],[2,0]]}"#,
                "degree: degree 3 needs at least 4 control points, got 3",
            ),
            (
                r#"{"degree":1,"knots":[0,0,1,1],"control_points":[[0,0],[1,1]],"weights":[1,0]}"#,
                "weights: weights must be positive and finite: weights[1] = 0",
            ),
            (
                r#"{"degree":1,"knots":[0,0,1,1],"control_points":[[0,0],[1,1]],"weights":[-2,1]}"#,
                "weights[0] = -2",
            ),
            (
                r#"{"degree":1,"knots":[0,0,0.5,1,1],"control_points":[[0,0,0],[1,1,0],[1,1]]}"#,
                "control_points: all points must have the same dimension: control_points[2] has 2 coordinates but control_points[0] has 3",
            ),
            (
                r#"{"degree":1,"knots":[0,0,1,1],"control_points":[[0,0,0,0],[1,1,1,1]]}"#,
                "control_points[0] has 4",
            ),
            (r#"{"degree":1,"knots":[0,0,1,1]}"#, "missing field `control_points`"),
            (
                r#"{"kind":"circle","center":[0,0],"radius":1,"degree":2}"#,
                "field `degree` does not belong to kind \"circle\"",
            ),
            (r#"{"kind":"circle","center":[0,0],"radius":-1}"#, "radius: radius must be positive"),
            (r#"{"kind":"ellipse","center":[0,0],"radii":[1,0]}"#, "radii[1]: ry must be"),
            (
                r#"{"kind":"arc","center":[0,0],"radius":1,"start_angle_radians":1,"end_angle_radians":0.5}"#,
                "end_angle_radians: sweep (end - start) must be in (0, 2π], got -0.5",
            ),
            (
                r#"{"kind":"circle","center":[0,0],"radius":1,"x_axis":[1,0,0]}"#,
                "x_axis: all points must have the same dimension",
            ),
            (
                // Regression: the message's `degree + 1` overflowed (a panic in debug builds).
                r#"{"degree":18446744073709551615,"knots":[0,1],"control_points":[[0,0]]}"#,
                "degree: degree 18446744073709551615 needs at least 18446744073709551616 control points, got 1",
            ),
            (r#"{"kind":"spline"}"#, "unknown variant `spline`"),
            (r#"{"degree":2,"knots":[0,null],"control_points":[]}"#, "invalid type: null"),
        ];
        for (json, want) in cases {
            let got = err(json);
            assert!(got.contains(want), "{json}\n  got:  {got}\n  want: {want}");
        }
    }

    #[test]
    fn bezier_and_catmull_rom_become_exact_nurbs() {
        let d = parse(r#"{"kind":"bezier","control_points":[[0,0],[1,2],[3,0]]}"#).unwrap();
        let Curve::Dim2(c) = d.to_curve().unwrap() else { panic!("expected a 2-D curve") };
        assert_eq!((c.degree(), c.domain()), (2, (0.0, 1.0)));
        assert_eq!(c.point(0.5), DVec2::new(1.25, 1.0));
        let d = parse(r#"{"kind":"catmull_rom","points":[[0,0],[1,1],[2,0],[3,1]],"parameterization":"uniform"}"#)
            .unwrap();
        let Curve::Dim2(c) = d.to_curve().unwrap() else { panic!("expected a 2-D curve") };
        assert_eq!(c.domain(), (0.0, 3.0));
        for (i, want) in [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]].iter().enumerate() {
            let p = c.point(i as f64);
            assert!((p - DVec2::from_array(*want)).length() < 1e-14, "point {i}: {p:?}");
        }
        let e = err(r#"{"kind":"catmull_rom","points":[[0,0],[0,0],[1,1]]}"#);
        assert!(e.starts_with("points: points[0] and points[1] coincide"), "{e}");
        let cr = CatmullRom::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::ONE],
            Parameterization::Chordal,
            Ends::Closed,
        )
        .unwrap();
        let d = CurveDescription::from(&cr);
        assert_eq!(parse(&serde_json::to_string(&d).unwrap()).unwrap(), d);
        assert_eq!(d.to_curve().unwrap(), Curve::Dim3(cr.to_nurbs()));
        let b = BezierCurve::new(vec![DVec2::ZERO, DVec2::X, DVec2::ONE]).unwrap();
        assert_eq!(CurveDescription::from(&b).to_curve().unwrap(), Curve::Dim2(b.to_nurbs()));
        let e = err(r#"{"kind":"bezier","control_points":[[0,0]]}"#);
        assert!(
            e.starts_with("control_points: a Bezier curve needs at least 2 points, got 1"),
            "{e}"
        );
    }

    #[test]
    fn limit_errors_name_the_field_that_asks_for_too_much() {
        use crate::limits::Limits;
        let pts = |n: usize| {
            let p: Vec<String> = (0..n).map(|i| format!("[{i},{}]", i % 3)).collect();
            format!("[{}]", p.join(","))
        };
        let clamped = |p: usize, n: usize| {
            let mut k = vec!["0".to_owned(); p + 1];
            k.extend((1..n - p).map(|i| format!("{}", i as f64 / (n - p) as f64)));
            k.extend(vec!["1".to_owned(); p + 1]);
            format!("[{}]", k.join(","))
        };
        let d = Limits::DEFAULT;
        let cases = [
            (
                d,
                format!(
                    r#"{{"degree":65,"knots":{},"control_points":{}}}"#,
                    clamped(65, 66),
                    pts(66)
                ),
                "degree",
                "max_degree",
                65,
            ),
            (
                Limits { max_curve_points: 4, ..d },
                format!(r#"{{"degree":2,"knots":{},"control_points":{}}}"#, clamped(2, 5), pts(5)),
                "control_points",
                "max_curve_points",
                5,
            ),
            (
                d,
                format!(r#"{{"kind":"bezier","control_points":{}}}"#, pts(66)),
                "control_points",
                "max_degree",
                65,
            ),
            (
                Limits { max_degree: 100, max_curve_points: 10, ..d },
                format!(r#"{{"kind":"bezier","control_points":{}}}"#, pts(11)),
                "control_points",
                "max_curve_points",
                11,
            ),
            (
                Limits { max_curve_points: 3, ..d },
                format!(r#"{{"kind":"catmull_rom","points":{}}}"#, pts(4)),
                "points",
                "max_curve_points",
                4,
            ),
        ];
        for (limits, json, field, limit, value) in cases {
            let desc = parse(&json).unwrap();
            let e = limits.scope(|| desc.to_curve()).unwrap_err();
            let DescErrorReason::Curve(CurveError::Limit(l)) = e.reason else {
                panic!("{json}: not a limit error: {e:?}")
            };
            assert_eq!((e.field.as_str(), l.limit, l.value), (field, limit, value), "{json}");
            assert!(e.to_string().starts_with(&format!("{field}: ")), "{e}");
        }
    }
}
