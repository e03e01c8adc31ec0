//! Descriptions: plain serde data (JSON, TOML, …) that turns into validated
//! curves and surfaces, and back.
//!
//! A description is what a file holds: one object whose `kind` field picks
//! the curve ([`CurveDescription`], formats in [`curve`]) or surface
//! ([`SurfaceDescription`], formats in [`surface`]); `kind` defaults to
//! `"nurbs"` for both. Surfaces embed curve descriptions wherever they are
//! built from curves (a revolution's profile, a loft's sections).
//!
//! Loading is two checks, both with the offending field named:
//!
//! 1. **Shape**, while deserialising: the `kind` is known, every field the
//!    kind needs is present, no field of another kind is present, no field
//!    is unknown (every description struct, nested ones included, refuses a
//!    misspelt `directon` by name instead of applying the default of
//!    `direction`), every value has the right type. With `serde_path_to_error` the message carries the
//!    field path (`curve.knots[2]: invalid type: null, expected f64`,
//!    `surface.control_points[1][0]: invalid length 2, expected an array of
//!    length 3`).
//! 2. **Geometry**, in [`CurveDescription::to_curve`] and
//!    [`SurfaceDescription::to_surface`]: knots, degrees, weights, grids,
//!    radii, axes and angles as the constructors demand. The answer is a
//!    [`DescError`] whose message starts with the field path
//!    (`knots: knot vector must be non-decreasing: knots[4] = 0.3 < knots[3] =
//!    0.5`, `profile.radius: radius must be positive and finite, got -1`,
//!    `weights: weights must be positive and finite: weights[1][2] = 0`).
//!
//! Both steps reject every invalid input with an error, never a panic.

pub mod anim;
pub mod curve;
pub mod ik;
pub mod ragdoll;
pub mod sim;
pub mod surface;
pub mod water;

pub use anim::{CharacterDescription, ClipDescription, GaitDescription, Rig};
pub use curve::{
    ArcDescription, BezierDescription, CatmullRomDescription, CircleDescription, Curve,
    CurveDescription, EllipseDescription, NurbsDescription, PointDescription,
};
pub use ik::{IkDescription, IkScene, IkSolution};
pub use ragdoll::{RagdollDescription, RagdollScene};
pub use sim::{SimDescription, SimKind, Simulation};
pub use surface::{
    BezierGridDescription, BsplineGridDescription, CatmullRomGridDescription, ConeDescription,
    CylinderDescription, ExtrusionDescription, FrustumDescription, HeightFieldTileDescription,
    LoftDescription, NurbsSurfaceDescription, Point3Description, RevolutionDescription,
    RuledDescription, SphereDescription, SurfaceDescription, TileArea, TorusDescription,
};
pub use water::{WaterDescription, WaterScene};

use crate::error::{CurveError, ParameterError, RigError, SimError, SurfaceError};
use crate::limits::LimitError;
use std::fmt;
use thiserror::Error;

/// A description that does not make a valid curve or surface: which field,
/// and why.
///
/// Displays as `field: reason`, e.g. `knots: knot vector must be
/// non-decreasing: knots[4] = 0.3 < knots[3] = 0.5`; a caller that nests the
/// description prefixes its own path (`curve.knots: …`). A curve inside a
/// surface already carries the surface's field (`profile.knots`,
/// `sections[2].weights`).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field}: {reason}")]
pub struct DescError {
    /// The field of the description at fault (`knots`, `control_points`,
    /// `radii[0]`, `profile.knots`, `sections[1]`, …).
    pub field: String,
    /// What is wrong with it.
    pub reason: DescErrorReason,
}

/// Why a [`DescError`] rejected a field.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DescErrorReason {
    /// The curve constructor rejected the data.
    #[error(transparent)]
    Curve(#[from] CurveError),
    /// The surface constructor rejected the data.
    #[error(transparent)]
    Surface(#[from] SurfaceError),
    /// A point does not have 2 or 3 coordinates.
    #[error("a point needs 2 or 3 coordinates: {field}[{index}] has {got}")]
    PointDimension {
        /// The list (`control_points`, `points`) or point field (`center`).
        field: &'static str,
        /// Index of the point; 0 for a single-point field.
        index: usize,
        /// Number of coordinates it has.
        got: usize,
    },
    /// A point's dimension differs from the first point's.
    #[error("all points must have the same dimension: {field}[{index}] has {got} coordinates but {first} has {expected}")]
    MixedDimensions {
        /// The list holding the point.
        field: &'static str,
        /// Index of the first point whose dimension differs.
        index: usize,
        /// Its number of coordinates.
        got: usize,
        /// Where the expected dimension came from (`control_points[0]`, `center`).
        first: &'static str,
        /// The expected number of coordinates.
        expected: usize,
    },
    /// A list of points is empty.
    #[error("needs at least one point")]
    NoPoints,
    /// A value out of its range (simulation descriptions).
    #[error("must be {expected}, got {value}")]
    Value {
        /// What it must be (`"positive and finite"`, `"one of cotton, trellis, rubber"`).
        expected: &'static str,
        /// The value given, as written back (`-1`, `"silk"`, `[0, NaN, 0]`).
        value: String,
    },
    /// A field the description's kind needs is absent.
    #[error("required for kind \"{kind}\"")]
    Missing {
        /// The kind (`"cloth"`, `"rope"`).
        kind: &'static str,
    },
    /// A field given that the description's kind does not use.
    #[error("does not belong to kind \"{kind}\"")]
    Foreign {
        /// The kind.
        kind: &'static str,
    },
    /// Two fields that are alternatives were both given.
    #[error("excludes `{other}`; give one of them")]
    Exclusive {
        /// The other field.
        other: &'static str,
    },
    /// A simulation builder rejected the data.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A skeleton, clip or motion builder rejected the data.
    #[error(transparent)]
    Rig(#[from] RigError),
    /// A collider or other argument out of its range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The description asks for more than the [`crate::limits::Limits`] in force allow.
    #[error(transparent)]
    Limit(#[from] LimitError),
}

impl DescError {
    pub(crate) fn new(field: impl Into<String>, reason: impl Into<DescErrorReason>) -> Self {
        Self { field: field.into(), reason: reason.into() }
    }

    /// The same error one level down: `knots` inside `profile` becomes `profile.knots`.
    #[must_use]
    pub(crate) fn within(mut self, parent: &str) -> Self {
        self.field = format!("{parent}.{}", self.field);
        self
    }
}

// ---------------------------------------------------------------------------
// Shape checks shared by the curve and surface deserialisers.
//
// serde's internally tagged enums cannot default the tag, and they buffer the
// object before deserialising the variant, which loses the field paths that
// serde_path_to_error reports. Each description therefore deserialises as one
// flat struct of optional fields (type errors point at the field:
// `curve.knots[2]`), and a per-kind check names the missing or foreign field.

/// A field missing for, or foreign to, the description's kind.
#[derive(Debug)]
pub(crate) struct ShapeError {
    kind: &'static str,
    field: &'static str,
    problem: ShapeProblem,
}

#[derive(Debug)]
enum ShapeProblem {
    Missing,
    Foreign,
    /// The field has the form of another kind's field of the same name.
    Form(&'static str),
    /// The field and another one (named) exclude each other.
    Exclusive(&'static str),
    /// The kind needs one of several groups of fields (described), none given.
    Needs(&'static str),
}

impl ShapeError {
    /// `field` is required for `kind` but absent.
    pub(crate) fn missing(kind: &'static str, field: &'static str) -> Self {
        Self { kind, field, problem: ShapeProblem::Missing }
    }

    /// `field` of `kind` must be `expected`, not what another kind means by it.
    pub(crate) fn form(kind: &'static str, field: &'static str, expected: &'static str) -> Self {
        Self { kind, field, problem: ShapeProblem::Form(expected) }
    }

    /// `first` and `second` of `kind` are alternatives, both given.
    pub(crate) fn exclusive(kind: &'static str, first: &'static str, second: &'static str) -> Self {
        Self { kind, field: second, problem: ShapeProblem::Exclusive(first) }
    }

    /// `kind` needs one of the field groups `alternatives`, none given.
    pub(crate) fn needs(kind: &'static str, alternatives: &'static str) -> Self {
        Self { kind, field: "", problem: ShapeProblem::Needs(alternatives) }
    }
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (kind, field) = (self.kind, self.field);
        match self.problem {
            ShapeProblem::Missing => {
                write!(f, "missing field `{field}` (required for kind \"{kind}\")")
            }
            ShapeProblem::Foreign => {
                write!(f, "field `{field}` does not belong to kind \"{kind}\"")
            }
            ShapeProblem::Form(expected) => {
                write!(f, "field `{field}` of kind \"{kind}\" must be {expected}")
            }
            ShapeProblem::Exclusive(first) => write!(
                f,
                "fields `{first}` and `{field}` of kind \"{kind}\" exclude each other; give one"
            ),
            ShapeProblem::Needs(alternatives) => {
                write!(f, "kind \"{kind}\" needs {alternatives}")
            }
        }
    }
}

/// A value out of its range, named by its field, with the value given.
pub(crate) fn value_error(
    field: impl Into<String>,
    expected: &'static str,
    v: impl std::fmt::Debug,
) -> DescError {
    DescError::new(field.into(), DescErrorReason::Value { expected, value: format!("{v:?}") })
}

/// The [`SimError`] of building the object at `at`, as a [`DescError`]: a
/// parameter error names its parameter under `at` (`model.grid.speed`).
pub(crate) fn sim_error(at: &str) -> impl Fn(SimError) -> DescError + '_ {
    move |e| {
        let field = match &e {
            SimError::Parameter(p) => format!("{at}.{}", p.name()),
            _ => at.to_owned(),
        };
        DescError::new(field, DescErrorReason::Sim(e))
    }
}

/// The first field that is `present` but not `allowed` for `kind`, as an error.
pub(crate) fn check_fields(
    kind: &'static str,
    present: &[(&'static str, bool)],
    allowed: &[&str],
) -> Result<(), ShapeError> {
    match present.iter().find(|(f, p)| *p && !allowed.contains(f)) {
        Some(&(field, _)) => Err(ShapeError { kind, field, problem: ShapeProblem::Foreign }),
        None => Ok(()),
    }
}
