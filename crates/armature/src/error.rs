//! Typed errors. Every constructor that takes user data validates it once and
//! answers with one of these; evaluation on a validated object never fails.
//!
//! Messages name the offending field, index and value, so a CLI can print
//! them as they are.

use crate::limits::LimitError;
use thiserror::Error;

/// An argument out of its range: a scalar (radius, angle, tolerance), a
/// vector (axis, direction, origin) or a count (segments, levels, slices).
/// One type for every family, so that a message reads the same wherever the
/// check runs and a caller finds the argument's name in one place
/// ([`ParameterError::name`]); the families wrap it as their `Parameter`
/// variant.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ParameterError {
    /// A scalar out of range.
    #[error("{name} must be {expected}, got {value}")]
    Scalar {
        /// Argument name.
        name: &'static str,
        /// What it must be.
        expected: &'static str,
        /// Value given.
        value: f64,
    },
    /// A vector that is zero, not finite or degenerate.
    #[error("{name} must be {expected}, got {value:?}")]
    Vector {
        /// Argument name.
        name: &'static str,
        /// What it must be.
        expected: &'static str,
        /// Coordinates given.
        value: Vec<f64>,
    },
    /// A count out of range.
    #[error("{name} must be {expected}, got {value}")]
    Count {
        /// Argument name.
        name: &'static str,
        /// What it must be.
        expected: &'static str,
        /// Count given.
        value: usize,
    },
}

impl ParameterError {
    /// The argument's name.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Scalar { name, .. } | Self::Vector { name, .. } | Self::Count { name, .. } => {
                name
            }
        }
    }

    /// What the argument must be.
    #[must_use]
    pub fn expected(&self) -> &'static str {
        match self {
            Self::Scalar { expected, .. }
            | Self::Vector { expected, .. }
            | Self::Count { expected, .. } => expected,
        }
    }
}

/// What was wrong with the data given to a curve, knot vector or basis constructor.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CurveError {
    /// A knot is NaN or infinite.
    #[error("knot vector must be finite: knots[{index}] = {value}")]
    KnotNotFinite {
        /// Index into the full knot vector.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A knot is smaller than its predecessor.
    #[error("knot vector must be non-decreasing: knots[{index}] = {value} < knots[{prev_index}] = {prev}", prev_index = index - 1)]
    KnotsDecreasing {
        /// Index of the knot that is too small.
        index: usize,
        /// Its value.
        value: f64,
        /// The value before it.
        prev: f64,
    },
    /// The knot vector does not have `n + p + 1` entries.
    #[error("knot vector has {got} values but {control_points} control points of degree {degree} need n + p + 1 = {expected}")]
    KnotCount {
        /// Number of knots given.
        got: usize,
        /// `control_points + degree + 1`.
        expected: usize,
        /// Number of control points.
        control_points: usize,
        /// Degree.
        degree: usize,
    },
    /// A knot value occurs more often than the degree allows.
    #[error("knot {value} at knots[{index}] has multiplicity {multiplicity}, more than the {max} allowed for degree {degree} ({where_})")]
    MultiplicityTooHigh {
        /// Index of its first occurrence.
        index: usize,
        /// The knot value.
        value: f64,
        /// How often it occurs.
        multiplicity: usize,
        /// The most allowed (`p + 1` at the ends, `p` inside).
        max: usize,
        /// Degree.
        degree: usize,
        /// "at an end" or "interior".
        where_: &'static str,
    },
    /// The parametric domain `[u_p, u_{n+1}]` has zero length.
    #[error("knot vector has an empty domain: knots[{lo}] = knots[{hi}] = {value}")]
    EmptyDomain {
        /// Index `p`.
        lo: usize,
        /// Index `n + 1`.
        hi: usize,
        /// The common value.
        value: f64,
    },
    /// There are too few control points for the degree.
    #[error("degree {degree} needs at least {} control points, got {control_points}", *degree as u128 + 1)]
    DegreeTooHigh {
        /// Degree asked for.
        degree: usize,
        /// Number of control points given.
        control_points: usize,
    },
    /// Degree zero where a curve needs at least degree one.
    #[error("degree must be at least 1, got 0")]
    DegreeZero,
    /// A control point has a NaN or infinite coordinate.
    #[error(
        "control point must be finite: control_points[{index}] has coordinate {coord} = {value}"
    )]
    PointNotFinite {
        /// Control point index.
        index: usize,
        /// Coordinate index (0 = x).
        coord: usize,
        /// The offending value.
        value: f64,
    },
    /// A weight is zero, negative or not finite.
    #[error("weights must be positive and finite: weights[{index}] = {value}")]
    WeightNotPositive {
        /// Weight index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The number of weights differs from the number of control points.
    #[error("got {got} weights for {expected} control points")]
    WeightCount {
        /// Weights given.
        got: usize,
        /// Control points given.
        expected: usize,
    },
    /// Too few points to define the curve kind.
    #[error("{what} needs at least {min} points, got {got}")]
    TooFewPoints {
        /// The curve kind.
        what: &'static str,
        /// Minimum count.
        min: usize,
        /// Count given.
        got: usize,
    },
    /// Two consecutive points coincide where the parameterisation divides by their distance.
    #[error("points[{index}] and points[{next}] coincide at {point:?}; centripetal and chordal parameterisations need distinct consecutive points")]
    CoincidentPoints {
        /// First index.
        index: usize,
        /// Second index.
        next: usize,
        /// The common point's coordinates.
        point: Vec<f64>,
    },
    /// A scalar, vector or count argument is out of its range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// A parameter lies outside the curve's domain where the operation needs it inside.
    #[error("parameter {name} = {value} lies outside the domain [{min}, {max}]")]
    OutsideDomain {
        /// Argument name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Domain start.
        min: f64,
        /// Domain end.
        max: f64,
    },
    /// A projective transform sent a weight to zero or below (the curve would pass through infinity).
    #[error("projective transform makes weights[{index}] = {value}; the image would pass through infinity")]
    TransformWeight {
        /// Control point index.
        index: usize,
        /// The new weight.
        value: f64,
    },
    /// The input asks for more than the [`crate::limits::Limits`] in force allow.
    #[error(transparent)]
    Limit(#[from] LimitError),
}

/// What was wrong with the data given to a surface constructor.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SurfaceError {
    /// A curve-level problem in one direction or part of the surface
    /// (`what` says which: "u direction", "profile", "section 2", ...).
    #[error("{what}: {source}")]
    Curve {
        /// Which part of the surface.
        what: String,
        /// The curve error.
        #[source]
        source: CurveError,
    },
    /// The control grid has no rows or no columns.
    #[error("control grid is empty ({rows} × {cols})")]
    EmptyGrid {
        /// Rows given.
        rows: usize,
        /// Columns in the first row.
        cols: usize,
    },
    /// A row of a grid has the wrong length.
    #[error("{what}[{row}] has {got} entries, expected {expected} like the first row")]
    GridShape {
        /// Which grid ("control_points", "weights").
        what: &'static str,
        /// Row index.
        row: usize,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// The number of rows or columns does not match what the knots or degree need.
    #[error("{what}: expected {expected}, got {got}")]
    Count {
        /// What was counted.
        what: &'static str,
        /// Expected count.
        expected: usize,
        /// Given count.
        got: usize,
    },
    /// A control point has a NaN or infinite coordinate.
    #[error(
        "control point must be finite: control_points[{i}][{j}] has coordinate {coord} = {value}"
    )]
    PointNotFinite {
        /// Index along u.
        i: usize,
        /// Index along v.
        j: usize,
        /// Coordinate (0 = x).
        coord: usize,
        /// The offending value.
        value: f64,
    },
    /// A weight is zero, negative or not finite.
    #[error("weights must be positive and finite: weights[{i}][{j}] = {value}")]
    WeightNotPositive {
        /// Index along u.
        i: usize,
        /// Index along v.
        j: usize,
        /// The offending value.
        value: f64,
    },
    /// A scalar, vector or count argument is out of its range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// An interval is empty or reversed.
    #[error("{name} must satisfy start < end, got [{start}, {end}]")]
    InvertedDomain {
        /// Interval name.
        name: &'static str,
        /// Start given.
        start: f64,
        /// End given.
        end: f64,
    },
    /// A profile function returned NaN or infinity.
    #[error("profile is not finite at x = {x}: f(x) = {value}")]
    ProfileNotFinite {
        /// Where it happened.
        x: f64,
        /// What it returned.
        value: f64,
    },
    /// A profile radius is negative.
    #[error("profile radius must be non-negative: f(x) = {value} at x = {x}")]
    ProfileNegative {
        /// Where it happened.
        x: f64,
        /// What it returned.
        value: f64,
    },
    /// Too few points or parts to define the surface.
    #[error("{what} needs at least {min}, got {got}")]
    TooFewPoints {
        /// The surface kind and what is counted.
        what: &'static str,
        /// Minimum count.
        min: usize,
        /// Count given.
        got: usize,
    },
    /// Parts that must be compatible are not (e.g. loft sections of different dimension).
    #[error("{0}")]
    Incompatible(String),
    /// A curve the surface follows has a cusp: its tangent vanishes or
    /// reverses, so no frame can follow it continuously.
    #[error(
        "{what} has a cusp near parameter {parameter}: its tangent vanishes or reverses direction"
    )]
    Cusp {
        /// Which curve ("centre line").
        what: &'static str,
        /// Where (the curve's own parameter).
        parameter: f64,
    },
    /// A bank angle of a track is NaN or infinite.
    #[error("bank angle must be finite: bank_angles[{index}] = {value}")]
    BankAngleNotFinite {
        /// Index of the angle (one per centre-line point).
        index: usize,
        /// The offending value (radians).
        value: f64,
    },
    /// A wave of a height field has a NaN or infinite field.
    #[error("waves[{index}].{field} must be finite, got {value}")]
    WaveNotFinite {
        /// Index of the wave.
        index: usize,
        /// "amplitude", "kx", "kz" or "phase".
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The input asks for more than the [`crate::limits::Limits`] in force allow.
    #[error(transparent)]
    Limit(#[from] LimitError),
}

impl SurfaceError {
    /// Wrap a curve error with the part of the surface it concerns.
    #[must_use]
    pub fn curve(what: impl Into<String>, source: CurveError) -> Self {
        Self::Curve { what: what.into(), source }
    }
}

/// What was wrong with a mesh, a tessellation request or a mesh file.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MeshError {
    /// An index refers past the end of the vertex arrays.
    #[error("indices[{index}] = {value} is out of range for {vertices} vertices")]
    IndexOutOfRange {
        /// Position in the index buffer.
        index: usize,
        /// The offending vertex index.
        value: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// A vertex attribute holds NaN or infinity.
    #[error("{attribute}[{index}] is not finite: {value:?}")]
    NotFinite {
        /// "positions", "normals", "uvs" or "tangents".
        attribute: &'static str,
        /// Vertex index.
        index: usize,
        /// The coordinates.
        value: Vec<f32>,
    },
    /// A vertex attribute array has the wrong length.
    #[error("{attribute} has {got} entries but there are {expected} vertices")]
    AttributeCount {
        /// The attribute.
        attribute: &'static str,
        /// Entries expected (the number of positions).
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A triangle list whose index count is not a multiple of three.
    #[error("a triangle list needs a multiple of 3 indices, got {0}")]
    IndexCount(usize),
    /// A tessellation option (or another argument) is out of its range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The surface produced a non-finite point while tessellating.
    #[error("the surface is not finite at (u, v) = ({u}, {v})")]
    SurfaceNotFinite {
        /// Parameter u.
        u: f64,
        /// Parameter v.
        v: f64,
    },
    /// A mesh file could not be parsed; `what` says where and why.
    #[error("{format}: {what}")]
    Parse {
        /// "OBJ", "STL" or "glTF".
        format: &'static str,
        /// What was wrong, and where (line, byte offset, accessor, …).
        what: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {message}")]
    Io {
        /// The file (`"<writer>"` for a caller's writer).
        path: String,
        /// The operating system's kind of error (`NotFound`,
        /// `PermissionDenied`, …; `InvalidInput` for a path that is not a
        /// regular file), for callers that act on it.
        kind: std::io::ErrorKind,
        /// The operating system's message.
        message: String,
    },
    /// A node of a scene to export is invalid: its mesh
    /// ([`Mesh::validate`](crate::mesh::Mesh::validate)'s error), its
    /// transform or its material ([`MeshError::Parameter`] naming the field).
    #[error("node {index} ({name:?}): {source}")]
    InvalidNode {
        /// Node index in the scene.
        index: usize,
        /// Node name.
        name: String,
        /// What is wrong.
        #[source]
        source: Box<MeshError>,
    },
    /// A file (or a scene) uses something the format or importer does not support.
    #[error("{format}: unsupported: {what}")]
    Unsupported {
        /// "OBJ", "STL", "glTF" or "file".
        format: &'static str,
        /// What, and where.
        what: String,
    },
    /// The input asks for more than the [`crate::limits::Limits`] in force allow.
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// A mesh would have more vertices (or a BVH more triangles) than
    /// 32-bit indices can address (`u32::MAX` itself is the strip restart
    /// index).
    #[error("{count} {what} do not fit 32-bit indices (at most 4294967295)")]
    IndexOverflow {
        /// What was counted: `"vertices"` or `"triangles"`.
        what: &'static str,
        /// How many were asked for.
        count: u64,
    },
    /// The surface is finite in `f64` at `(u, v)` but a coordinate is beyond
    /// the `f32` range of a mesh (±3.4028235e38).
    #[error("the surface at (u, v) = ({u}, {v}) is {point:?}: its coordinates exceed the f32 range of a mesh (±3.4028235e38)")]
    OutsideF32 {
        /// Parameter u.
        u: f64,
        /// Parameter v.
        v: f64,
        /// The point, in `f64`.
        point: [f64; 3],
    },
    /// An adaptive tolerance finer than an `f32` mesh of this surface can
    /// hold: its coordinates, up to `magnitude`, are stored to about
    /// `resolution` (`magnitude · 2⁻²⁴`).
    #[error("tolerance = {tolerance:e} is below the f32 resolution {resolution:.3e} of a mesh whose coordinates reach {magnitude:.3e}: no f32 mesh is that close to the surface")]
    ToleranceBelowPrecision {
        /// The tolerance asked for.
        tolerance: f64,
        /// The finest tolerance an `f32` mesh of the surface can meet.
        resolution: f64,
        /// The largest coordinate magnitude of the surface's samples.
        magnitude: f64,
    },
    /// An animation of a scene to export does not fit its node's mesh, or
    /// its times or frames are invalid (wrapped in [`MeshError::InvalidNode`]
    /// naming the node).
    #[error(transparent)]
    Animation(#[from] AnimationError),
    /// A skin or skeletal animation of a scene to export, or one read from a
    /// glTF file, is invalid: a skeleton, a clip's keys (a non-unit
    /// rotation, naming the animation, channel and key), skin weights or a
    /// joint index ([`crate::io::SkinBinding`], [`crate::io::read_gltf_skinned`]).
    #[error(transparent)]
    Rig(#[from] RigError),
}

/// What was wrong with an animation given to the exporter
/// ([`crate::io::MorphAnimation`]). Messages name the field, the frame and
/// vertex, and the value.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AnimationError {
    /// No keyframes at all.
    #[error("{animation:?}: an animation needs at least one keyframe, times is empty")]
    NoFrames {
        /// The animation's name.
        animation: String,
    },
    /// A keyframe time is NaN or infinite.
    #[error("{animation:?}: times[{index}] = {value} is not finite")]
    TimeNotFinite {
        /// The animation's name.
        animation: String,
        /// The keyframe.
        index: usize,
        /// The time given.
        value: f32,
    },
    /// A keyframe time is not after the one before it.
    #[error("{animation:?}: times must be strictly increasing: times[{index}] = {value} <= times[{prev_index}] = {prev}", prev_index = index - 1)]
    TimesNotIncreasing {
        /// The animation's name.
        animation: String,
        /// The keyframe whose time is too small (at least 1).
        index: usize,
        /// Its time.
        value: f32,
        /// The time before it.
        prev: f32,
    },
    /// Frames given for an attribute do not match the keyframes: one per time.
    #[error("{animation:?}: {attribute} has {got} frames but times has {expected} keyframes")]
    FrameCount {
        /// The animation's name.
        animation: String,
        /// `"positions"` or `"normals"`.
        attribute: &'static str,
        /// The number of keyframes (`times.len()`).
        expected: usize,
        /// The number of frames given.
        got: usize,
    },
    /// A frame does not hold one value per vertex of the mesh.
    #[error("{animation:?}: {attribute}[{frame}] has {got} vertices but the mesh has {expected}")]
    FrameLength {
        /// The animation's name.
        animation: String,
        /// `"positions"` or `"normals"`.
        attribute: &'static str,
        /// The frame.
        frame: usize,
        /// The mesh's vertex count.
        expected: usize,
        /// The frame's length.
        got: usize,
    },
    /// A frame holds NaN or infinity.
    #[error("{animation:?}: {attribute}[{frame}][{vertex}] is not finite: {value:?}")]
    NotFinite {
        /// The animation's name.
        animation: String,
        /// `"positions"` or `"normals"`.
        attribute: &'static str,
        /// The frame.
        frame: usize,
        /// The vertex.
        vertex: usize,
        /// The value given.
        value: [f32; 3],
    },
    /// Frame 0 is not the mesh it animates: the mesh is the first frame.
    #[error("{animation:?}: frame 0 must be the node's mesh, but {attribute}[0][{vertex}] = {frame:?} differs from the mesh's {mesh:?}")]
    FirstFrameNotMesh {
        /// The animation's name.
        animation: String,
        /// `"positions"` or `"normals"`.
        attribute: &'static str,
        /// The first vertex that differs.
        vertex: usize,
        /// Its value in frame 0.
        frame: [f32; 3],
        /// Its value in the mesh.
        mesh: [f32; 3],
    },
    /// Normals are animated but the mesh has none to start from.
    #[error("{animation:?}: normals has {frames} frames but the mesh has no normals")]
    NormalsWithoutMeshNormals {
        /// The animation's name.
        animation: String,
        /// The number of normal frames given.
        frames: usize,
    },
}

/// What was wrong with the data given to a simulation (particles,
/// constraints, cloth, skin, rope and hair builders, drag handles, wind) or
/// with a time step.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// An option or argument (compliance, stiffness, density, grid size, …)
    /// is out of its range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The input asks for more than the [`crate::limits::Limits`] in force
    /// allow (particles, constraints, substeps).
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// A time step that is NaN, infinite, zero, negative or above the
    /// largest step the solver takes ([`crate::sim::MAX_TIME_STEP`]).
    #[error("time step dt = {dt} s must be finite, positive and at most {max} s")]
    TimeStep {
        /// The step given, in seconds.
        dt: f32,
        /// The largest step allowed, in seconds.
        max: f32,
    },
    /// An index (particle, constraint end, pin, grid cell, triangle corner)
    /// past the end of what it indexes.
    #[error("{field} = {index} is out of range for {count} {what}")]
    IndexOutOfRange {
        /// The argument or field holding the index (`"pins[2].u"`,
        /// `"constraints[7].j"`, `"particle"`).
        field: String,
        /// The index given.
        index: usize,
        /// How many there are.
        count: usize,
        /// What is counted (`"particles"`, `"grid columns"`).
        what: &'static str,
    },
    /// A position, velocity or target point with a NaN or infinite coordinate.
    #[error("{field}[{index}] must be finite, got {value:?}")]
    NotFinite {
        /// `"positions"`, `"velocities"`, `"targets"`, `"surface point"`, ….
        field: &'static str,
        /// Index into that array.
        index: usize,
        /// The coordinates given.
        value: [f32; 3],
    },
    /// A mass that is negative, NaN or infinite (zero pins the particle).
    #[error("masses[{index}] must be non-negative and finite (0 pins the particle), got {value}")]
    Mass {
        /// Particle index.
        index: usize,
        /// The mass given, in kg.
        value: f32,
    },
    /// Two arrays that must have one entry per particle differ in length.
    #[error("{field} has {got} entries but there are {expected} particles")]
    Count {
        /// The array (`"masses"`).
        field: &'static str,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A constraint that joins a particle to itself.
    #[error("constraints[{constraint}] joins particle {particle} to itself")]
    SameParticle {
        /// Constraint index.
        constraint: usize,
        /// The particle.
        particle: usize,
    },
    /// A rest length that is zero (for a two-particle constraint), negative
    /// or not finite.
    #[error("constraints[{constraint}].rest must be {expected}, got {value}")]
    RestLength {
        /// Constraint index.
        constraint: usize,
        /// What it must be (`"positive and finite"`, or `"non-negative and
        /// finite"` for an attachment).
        expected: &'static str,
        /// The rest length given, in metres.
        value: f32,
    },
    /// A compliance that is negative or not finite.
    #[error("constraints[{constraint}].compliance must be non-negative and finite, got {value}")]
    Compliance {
        /// Constraint index.
        constraint: usize,
        /// The compliance given, in m/N.
        value: f32,
    },
    /// A field of one entry of a list (a wave of a set, a texel of a map)
    /// out of its range; the field is named with its index
    /// (`"waves[2].wavelength"`).
    #[error("{field} must be {expected}, got {value}")]
    Field {
        /// The field, with the entry's index (`"waves[2].wavelength"`).
        field: String,
        /// What it must be.
        expected: &'static str,
        /// The value given, formatted.
        value: String,
    },
    /// A texture map (a PNG of amplitudes and phases for harmonic water)
    /// that cannot be decoded, has the wrong size or channel layout, or is
    /// larger than the limits allow.
    #[error("texture map: {what}")]
    Texture {
        /// What was wrong (`"expected 64 × 64 texels, got 32 × 32"`).
        what: String,
    },
    /// A skeleton, pose, clip or joint limit a ragdoll is built from or
    /// started with was rejected by [`crate::anim`].
    #[error(transparent)]
    Rig(#[from] RigError),
    /// A surface or curve the simulation samples produced a non-finite point
    /// or could not be sampled.
    #[error("{what}")]
    Sample {
        /// What went wrong, and where.
        what: String,
    },
}

/// What was wrong with a skeleton, pose, clip, skin, joint constraint or
/// motion file given to [`crate::anim`]. Messages name the joint (by name
/// where it has one), the track and key, the vertex, or the file's line.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RigError {
    /// An option or argument (a limit angle, a duration, a weight) is out
    /// of its range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The input asks for more than the [`crate::limits::Limits`] in force
    /// allow (joints, keys).
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// A skeleton without joints.
    #[error("a skeleton needs at least one joint")]
    NoJoints,
    /// A joint's parent index is past the end of the joints.
    #[error("joint {index} ({joint:?}) has parent {parent}, but there are {count} joints")]
    ParentOutOfRange {
        /// The joint's name.
        joint: String,
        /// The joint's index.
        index: usize,
        /// The parent index given.
        parent: usize,
        /// How many joints there are.
        count: usize,
    },
    /// A joint names a parent that no joint has.
    #[error("joint {joint:?} names the parent {parent:?}, which is not a joint")]
    UnknownParent {
        /// The joint's name.
        joint: String,
        /// The parent's name given.
        parent: String,
    },
    /// A joint stored before its parent (the skeleton is stored parents
    /// first; [`crate::anim::Skeleton::from_unordered`] sorts).
    #[error("joint {index} ({joint:?}) comes before its parent {parent}: joints are stored parents first")]
    ParentAfterChild {
        /// The joint's name.
        joint: String,
        /// The joint's index.
        index: usize,
        /// The parent's index.
        parent: usize,
    },
    /// The parent links run in a circle.
    #[error("joint {joint:?} is its own ancestor: the parent links form a cycle")]
    Cycle {
        /// A joint on the cycle.
        joint: String,
    },
    /// Two joints with the same name.
    #[error("joints {first} and {second} are both named {name:?}")]
    DuplicateName {
        /// The name.
        name: String,
        /// The first joint with it.
        first: usize,
        /// The second.
        second: usize,
    },
    /// A joint, track or attribute named where none of that name exists.
    #[error("no joint named {name:?}")]
    UnknownJoint {
        /// The name given.
        name: String,
    },
    /// A joint index past the end of the skeleton (or of a skin's joints).
    #[error("{field} = {index} is out of range for {count} joints")]
    JointIndex {
        /// Where the index was found (`"tracks[3].joint"`, `"vertex 17"`).
        field: String,
        /// The index given.
        index: usize,
        /// How many joints there are.
        count: usize,
    },
    /// A NaN or infinite number.
    #[error("{field} must be finite, got {value:?}")]
    NotFinite {
        /// Where (`"joint \"knee\" rest rotation"`, `"track 2 key 5"`).
        field: String,
        /// The numbers given.
        value: Vec<f32>,
    },
    /// A rotation quaternion whose length is not 1 (within 10⁻³).
    #[error("{field} must be a unit quaternion, got {value:?} of length {length}")]
    NotUnit {
        /// Where.
        field: String,
        /// The quaternion given (x, y, z, w).
        value: [f32; 4],
        /// Its length.
        length: f32,
    },
    /// A bone whose direction is needed has zero length (the joint sits on
    /// its parent).
    #[error("bone {joint:?} has zero length: its direction is undefined")]
    ZeroLengthBone {
        /// The child joint of the bone.
        joint: String,
    },
    /// Key times that are not finite or not strictly increasing.
    #[error("{track}: key times must be finite and strictly increasing, key {index} is {value} after {prev}")]
    KeyTimes {
        /// The track (`"clip \"walk\" joint \"hips\" rotation"`).
        track: String,
        /// The key.
        index: usize,
        /// Its time.
        value: f32,
        /// The time of the key before (NaN for the first key).
        prev: f32,
    },
    /// An array whose length does not match what it goes with (values per
    /// key, one pose entry per joint, one weight set per vertex).
    #[error("{field} has {got} entries, expected {expected}")]
    Count {
        /// The array.
        field: String,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A vertex whose skin weights sum to zero (or are negative).
    #[error(
        "vertex {vertex}: skin weights must be non-negative with a positive sum, got {weights:?}"
    )]
    Weights {
        /// The vertex.
        vertex: usize,
        /// The weights given.
        weights: Vec<f32>,
    },
    /// A part of a body (a limb's lathe) could not be built or tessellated.
    #[error("body part {part:?}: {message}")]
    Geometry {
        /// The joint the part belongs to.
        part: String,
        /// The surface or mesh error.
        message: String,
    },
    /// Two joints asked to form a chain where the second does not descend
    /// from the first (inverse kinematics).
    #[error("joint {tip:?} does not descend from joint {root:?}: they are not a chain")]
    NotAChain {
        /// The chain's first joint.
        root: String,
        /// The joint given as its end.
        tip: String,
    },
    /// An inverse-kinematics solve given no end effectors.
    #[error("an inverse-kinematics solve needs at least one end effector")]
    NoEffectors,
    /// A motion-capture (BVH) or other text file that does not parse.
    #[error("line {line}: {message}")]
    Parse {
        /// One-based line number.
        line: usize,
        /// What was expected and what was found.
        message: String,
    },
}
