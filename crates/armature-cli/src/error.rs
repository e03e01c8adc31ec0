//! What can go wrong in a command, and the exit code for it.

use armature::desc::DescError;
use armature::surface::SurfaceDomain;
use std::io;
use std::path::PathBuf;
use thiserror::Error;

/// A command's failure; the message is printed to stderr as it is.
#[derive(Debug, Error)]
pub(crate) enum CliError {
    /// The input file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// The input file's extension names no format we read.
    #[error("{}: unknown input format {ext:?}; use a .json or .toml file", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// Its extension (empty if none).
        ext: String,
    },
    /// The input file is not valid JSON/TOML or does not have the expected shape.
    #[error("{}: {}{message}", path.display(), field_prefix(field))]
    Parse {
        /// The file.
        path: PathBuf,
        /// Path of the field where parsing failed (`curve.knots[2]`), empty at the top level.
        field: String,
        /// The parser's message.
        message: String,
    },
    /// The curve description is well-formed but not a valid curve.
    #[error("{}: curve.{source}", path.display())]
    Curve {
        /// The file.
        path: PathBuf,
        /// The field and reason (boxed: keeps every `Result<_, CliError>` small).
        source: Box<DescError>,
    },
    /// A parameter is not a finite number.
    #[error("{}: params[{index}] = {value} is not a finite number", path.display())]
    ParamNotFinite {
        /// The file.
        path: PathBuf,
        /// Index into `params`.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A curve parameter lies outside the curve's domain.
    #[error("{}: params[{index}] = {value} lies outside the curve's domain [{min}, {max}]", path.display())]
    OutsideDomain {
        /// The file.
        path: PathBuf,
        /// Index into `params`.
        index: usize,
        /// The value.
        value: f64,
        /// Domain start.
        min: f64,
        /// Domain end.
        max: f64,
    },
    /// The surface description is well-formed but not a valid surface.
    #[error("{}: surface.{source}", path.display())]
    Surface {
        /// The file.
        path: PathBuf,
        /// The field and reason (boxed: keeps every `Result<_, CliError>` small).
        source: Box<DescError>,
    },
    /// A surface parameter pair has a coordinate that is not a finite number.
    #[error("{}: params[{index}] = [{u}, {v}] is not a pair of finite numbers", path.display())]
    SurfaceParamNotFinite {
        /// The file.
        path: PathBuf,
        /// Index into `params`.
        index: usize,
        /// The u value.
        u: f64,
        /// The v value.
        v: f64,
    },
    /// A surface parameter pair lies outside the surface's domain.
    #[error(
        "{}: params[{index}] = [{u}, {v}] lies outside the surface's domain [{}, {}] × [{}, {}]",
        path.display(), domain.u.0, domain.u.1, domain.v.0, domain.v.1
    )]
    OutsideSurfaceDomain {
        /// The file.
        path: PathBuf,
        /// Index into `params`.
        index: usize,
        /// The u value.
        u: f64,
        /// The v value.
        v: f64,
        /// The surface's domain.
        domain: SurfaceDomain,
    },
    /// The curve or surface evaluates to a NaN or infinite coordinate (its data is too
    /// close to the limits of `f64`); reported instead of printing `null`.
    #[error("{}: the {object} evaluates to a non-finite {what} at params[{index}] = {param}; its coordinates are too large for f64 arithmetic", path.display())]
    NotFiniteResult {
        /// The file.
        path: PathBuf,
        /// `curve` or `surface`.
        object: &'static str,
        /// `point`, `derivative`, `du`, `dv` or `normal`.
        what: &'static str,
        /// Index into `params`.
        index: usize,
        /// The parameter (`0.5`, `[0.5, 1]`).
        param: String,
    },
    /// Output could not be written.
    #[error("cannot write {what}: {source}")]
    Write {
        /// The file or stream.
        what: String,
        /// Why.
        source: io::Error,
    },
    /// A surface of a scene file is well-formed but not a valid surface.
    #[error("{}: {at}{source}", path.display())]
    SceneSurface {
        /// The file.
        path: PathBuf,
        /// Where the description sits in the file (`surface.`, `surfaces[2].surface.`, empty).
        at: String,
        /// The field and reason.
        source: Box<DescError>,
    },
    /// The tessellator could not mesh a surface.
    #[error("{}: cannot tessellate {name}: {message}", path.display())]
    Mesh {
        /// The file.
        path: PathBuf,
        /// The surface's name in the scene.
        name: String,
        /// Why.
        message: String,
    },
    /// An adaptive tessellation could not meet its tolerance within the
    /// tessellation budget (`armature mesh` and `info` without `--best-effort`).
    #[error("{}: {name}: level {level} did not converge: tolerance {tolerance:e} asked, deviation {deviation:.3e} reached within the tessellation budget (vertices, surface evaluations, lines per direction); pass --best-effort to keep it", path.display())]
    NotConverged {
        /// The file.
        path: PathBuf,
        /// The surface's name in the scene.
        name: String,
        /// The level of detail (0 the finest).
        level: usize,
        /// The chord-height tolerance asked for.
        tolerance: f64,
        /// The deviation the tessellation reached.
        deviation: f64,
    },
    /// A command-line value is out of range or the output's format is unknown.
    #[error("{option}: {message}")]
    Usage {
        /// The option (`--segments`, `-o`).
        option: String,
        /// What is wrong.
        message: String,
    },
    /// A mesh file (`armature info MODEL`) is malformed, refused or unreadable.
    #[error("{}: {source}", path.display())]
    Model {
        /// The file.
        path: PathBuf,
        /// The loader's error (boxed: keeps every `Result<_, CliError>` small).
        source: Box<armature::MeshError>,
    },
    /// An input asks for more than an `armature::limits::Limits` field allows.
    #[error("{}: {source}", path.display())]
    Limit {
        /// The file.
        path: PathBuf,
        /// The limit, the value and the limit's setting.
        source: armature::limits::LimitError,
    },
    /// An output would replace an existing file that the command line did not name.
    #[error("{}: {why}; pass --force to replace it", path.display())]
    WouldReplace {
        /// The existing file.
        path: PathBuf,
        /// What it is and why the command would write it.
        why: String,
    },
    /// A simulation description is well-formed but a field is out of range.
    #[error("{}: {source}", path.display())]
    SimFile {
        /// The file.
        path: PathBuf,
        /// The field and reason (boxed: keeps every `Result<_, CliError>` small).
        source: Box<DescError>,
    },
    /// A simulation step failed.
    #[error("{}: simulation: {message}", path.display())]
    Sim {
        /// The description file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A character, clip, skin or motion-capture file was refused.
    #[error("{}: {message}", path.display())]
    Rig {
        /// The description or motion file (`<defaults>` for the built-in character).
        path: PathBuf,
        /// The field, joint, key or line, and why.
        message: String,
    },
    /// A built-in gallery curve failed to build (a bug, not a user error).
    #[error("gallery figure {name}: {message}")]
    Gallery {
        /// The figure.
        name: String,
        /// What failed.
        message: String,
    },
}

fn field_prefix(field: &str) -> String {
    // `?` is serde_path_to_error's "somewhere unknown" (a syntax error at the end).
    if field.is_empty() || field == "." || field == "?" {
        String::new()
    } else {
        format!("{field}: ")
    }
}

impl CliError {
    /// 2 for bad input, 1 for failures to write output or internal errors.
    #[must_use]
    pub(crate) fn exit_code(&self) -> u8 {
        match self {
            CliError::Read { .. }
            | CliError::Format { .. }
            | CliError::Parse { .. }
            | CliError::Curve { .. }
            | CliError::Surface { .. }
            | CliError::ParamNotFinite { .. }
            | CliError::OutsideDomain { .. }
            | CliError::SurfaceParamNotFinite { .. }
            | CliError::OutsideSurfaceDomain { .. }
            | CliError::NotFiniteResult { .. }
            | CliError::SceneSurface { .. }
            | CliError::Mesh { .. }
            | CliError::NotConverged { .. }
            | CliError::Usage { .. }
            | CliError::Model { .. }
            | CliError::Limit { .. }
            | CliError::WouldReplace { .. }
            | CliError::SimFile { .. }
            | CliError::Sim { .. }
            | CliError::Rig { .. } => 2,
            CliError::Write { .. } | CliError::Gallery { .. } => 1,
        }
    }
}
