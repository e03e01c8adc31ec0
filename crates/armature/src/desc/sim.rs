//! Simulation descriptions: one file describes one simulation (a cloth, a
//! skin, a rope or a patch of hair, what it collides with, the wind and the
//! drags on it), validated into a [`Simulation`] that steps and meshes it.
//!
//! ```
//! use armature::desc::SimDescription;
//! let json = r#"{
//!     "kind": "cloth",
//!     "rectangle": {"origin": [-0.5, 1, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]},
//!     "grid": [12, 12],
//!     "fabric": "cotton",
//!     "colliders": [{"kind": "sphere", "center": [0, 0.5, 0.5], "radius": 0.3}]
//! }"#;
//! let desc: SimDescription = serde_json::from_str(json)?;
//! let mut sim = desc.build()?;
//! let frame = sim.step(1.0 / 30.0)?;
//! assert!(frame.energy.total().is_finite());
//! // And back: a description serialises to the same data.
//! let again: SimDescription = serde_json::from_str(&serde_json::to_string(&desc)?)?;
//! assert_eq!(again, desc);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The format
//!
//! Every object refuses unknown fields. `kind` picks the simulation; each
//! kind uses some of the fields below, and a field of another kind is an
//! error naming it (`tethers: does not belong to kind "rope"`). Lengths are
//! metres, times seconds, masses kilograms; numbers are read as `f64` and
//! simulated in `f32` (a value beyond `f32` is refused, naming the field).
//!
//! ## `kind = "cloth"` and `kind = "skin"`
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `surface` | any surface description ([`SurfaceDescription`]) the lattice is sampled from | — |
//! | `rectangle` | cloth only, instead of `surface`: `{origin, edge_u, edge_v}`, the parallelogram `origin + s·edge_u + t·edge_v` | — |
//! | `grid` | `[nu, nv]` particles, each at least 2 | `[32, 32]` |
//! | `fabric` | `"cotton"`, `"trellis"`, `"rubber"` ([`Fabric`]'s presets) or `{warp, weft, bias, bend}` compliances per metre (1/N, ≥ 0) | `"cotton"` |
//! | `mass` | `{"total": kg}` or `{"density": kg/m²}` | `{"density": 0.15}` |
//! | `pins` | cloth only: grid points `[u, v]`, particle indices, or the sets `"top_corners"`, `"top_edge"`, `"bottom_edge"`, `"left_edge"`, `"right_edge"`, `"corners"` (top is `v = nv − 1`) | none |
//! | `tethers` | cloth only: tether each free particle to this many nearest pins | 0 |
//! | `attach_compliance` | skin only: compliance of the zero-length springs to the surface (m/N) | [`SkinOptions::DEFAULT`] |
//! | `motion` | skin only: the surface sways, see below | none |
//!
//! ## `kind = "rope"`
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `curve` | any curve description ([`CurveDescription`]; 2-D points lie in `z = 0`), sampled at equal arc length | — |
//! | `endpoints` | instead of `curve`: `[[x, y, z], [x, y, z]]`, a straight rope | — |
//! | `links` | links (particles − 1), at least 1 | 32 |
//! | `pins` | particle indices or `"start"`, `"end"` | `["start"]` |
//! | `mass` | `{"total": kg}` | `{"total": 0.1}` |
//! | `stretch`, `bend` | compliances per metre of the links and of the skip-one bending braces (1/N, ≥ 0) | 0, 1 |
//!
//! ## `kind = "hair"`
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `surface` | the surface the strands grow from, along its normals | — |
//! | `roots` | `[[u, v], …]` inside the surface's domain | — |
//! | `root_grid` | instead of `roots`: `[nu, nv]` roots at the centres of an even grid of cells of the domain | — |
//! | `length` | strand length (positive) | 0.1 |
//! | `segments` | links per strand, at least 2 | 8 |
//! | `mass` | `{"total": kg}` per strand | `{"total": 0.0005}` |
//! | `stretch`, `bend` | as for rope | 0, 1 |
//! | `motion` | the surface sways and the roots follow it | none |
//!
//! ## Every kind
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `gravity` | `[x, y, z]` m/s² | `[0, −9.81, 0]` |
//! | `solver` | `{substeps, max_substep, damping, constraint_damping}` ([`SolverOptions`]) | the kind's defaults: 16 substeps of at most 1/240 s; damping 1/s for cloth and skin, 0 for rope and hair |
//! | `thickness` | collision margin (m, ≥ 0): particles keep this far from colliders, and twice it from each other with self-collision; rope and hair tubes are drawn with this radius | 0.01 (hair 0.002) |
//! | `colliders` | a list, each `{"kind": …, "friction": μ}`: `plane {point, normal}`, `sphere {center, radius}`, `capsule {a, b, radius}`, `lathe {lathe, slices}` (a [`LatheDescription`] and its frustum stack of `slices` frusta, default 64), `mesh {surface, segments}` (any surface, tessellated uniformly at `[u, v]` cells, default `[32, 32]`, through a [`MeshBvh`]) | none |
//! | `friction` | the friction of colliders that give none | 0 |
//! | `wind` | cloth and skin: `{velocity, gust, period, seed, air_density, drag, lift}`; without `gust` a constant wind, with it gusts of that amplitude per axis every `period` s (default 1) from `seed` (default 0) ([`WindField`]) | none |
//! | `drags` | a list of `{particle, keys, stiffness, max_force, release}`: the particle (index, or `[u, v]` on a cloth's grid) is pulled toward a cursor moving through `keys` (`[{time, point}, …]`, times increasing; linear between keys, held before the first and after the last) by a spring of `stiffness` N/m (default 50) capped at `max_force` N, from the first key's time until `release` (default: never) ([`DragHandle`]) | none |
//! | `self_collision` | cloth and skin: particles keep apart ([`SelfCollision`]) | false |
//!
//! `motion` is `{amplitude: [x, y, z], period}`: the surface is translated by
//! `amplitude · sin(2π t / period)`.
//!
//! [`Fabric`]: crate::sim::Fabric
//! [`SkinOptions::DEFAULT`]: crate::sim::SkinOptions::DEFAULT
//! [`SolverOptions`]: crate::sim::SolverOptions
//! [`LatheDescription`]: crate::surface::lathe::LatheDescription
//! [`MeshBvh`]: crate::mesh::MeshBvh
//! [`WindField`]: crate::sim::WindField
//! [`DragHandle`]: crate::sim::DragHandle
//! [`SelfCollision`]: crate::sim::self_collision::SelfCollision

mod build;
mod run;

pub use run::{FrameReport, Simulation, TUBE_SIDES};

use super::{CurveDescription, Point3Description, SurfaceDescription};
use crate::surface::lathe::LatheDescription;
use serde::{Deserialize, Serialize};

/// Which simulation a [`SimDescription`] describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimKind {
    /// A lattice cloth ([`crate::sim::Cloth`]).
    Cloth,
    /// A skin held to a surface by zero-length springs ([`crate::sim::Skin`]).
    Skin,
    /// One chain ([`crate::sim::Rope`]).
    Rope,
    /// Strands grown from a surface ([`crate::sim::Hair`]).
    Hair,
}

impl SimKind {
    /// The kind as written in files.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Cloth => "cloth",
            Self::Skin => "skin",
            Self::Rope => "rope",
            Self::Hair => "hair",
        }
    }
}

/// One simulation as plain data; see the [module docs](self) for every
/// field and its default. Build it with [`SimDescription::build`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct SimDescription {
    /// Cloth, skin, rope or hair.
    pub kind: SimKind,
    /// Cloth, skin, hair: the surface.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceDescription>,
    /// Cloth: a flat parallelogram instead of a surface.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rectangle: Option<RectangleDescription>,
    /// Cloth, skin: `[nu, nv]` particles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<[usize; 2]>,
    /// Cloth, skin: a preset name or explicit compliances.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fabric: Option<FabricDescription>,
    /// The mass (total, or areal density for cloth and skin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<MassDescription>,
    /// Cloth, rope: pinned particles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pins: Option<Vec<PinDescription>>,
    /// Cloth: tethers per free particle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tethers: Option<usize>,
    /// Skin: compliance of the attachments (m/N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attach_compliance: Option<f64>,
    /// Rope: the curve it is sampled from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curve: Option<CurveDescription>,
    /// Rope: a straight rope between two points instead of a curve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub endpoints: Option<[Point3Description; 2]>,
    /// Rope: links.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub links: Option<usize>,
    /// Rope, hair: stretch compliance per metre (1/N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stretch: Option<f64>,
    /// Rope, hair: bending compliance per metre (1/N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend: Option<f64>,
    /// Hair: root parameters `(u, v)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roots: Option<Vec<[f64; 2]>>,
    /// Hair: an even grid of roots instead of a list.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root_grid: Option<[usize; 2]>,
    /// Hair: strand length (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Hair: links per strand.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segments: Option<usize>,
    /// Skin, hair: the surface's sway.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionDescription>,
    /// Gravity (m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<Point3Description>,
    /// Solver settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverDescription>,
    /// Collision margin (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thickness: Option<f64>,
    /// Default friction of the colliders.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// What the particles collide with.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub colliders: Vec<ColliderDescription>,
    /// Cloth, skin: wind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindDescription>,
    /// Drags over time.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub drags: Vec<DragDescription>,
    /// Cloth, skin: particle–particle collision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub self_collision: Option<bool>,
}

/// A flat parallelogram `origin + s·edge_u + t·edge_v`, `s, t ∈ [0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleDescription {
    /// The corner at `s = t = 0`.
    pub origin: Point3Description,
    /// The edge along u (the warp).
    pub edge_u: Point3Description,
    /// The edge along v (the weft).
    pub edge_v: Point3Description,
}

/// A fabric: a preset name or four compliances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FabricDescription {
    /// `"cotton"`, `"trellis"` or `"rubber"`.
    Preset(String),
    /// Explicit compliances per metre (1/N).
    Compliances(FabricCompliances),
}

/// A fabric's four compliances per metre of rest length (1/N, ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FabricCompliances {
    /// Along u.
    pub warp: f64,
    /// Along v.
    pub weft: f64,
    /// The diagonals.
    pub bias: f64,
    /// The skip-one bending braces.
    pub bend: f64,
}

/// A mass: exactly one of the two.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassDescription {
    /// Total mass (kg; per strand for hair).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub total: Option<f64>,
    /// Areal density (kg/m²; cloth and skin only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
}

/// A pinned particle or a named set of them.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PinDescription {
    /// A particle index.
    Index(usize),
    /// A grid point `[u, v]` of a cloth.
    Grid([usize; 2]),
    /// A named set (`"top_edge"`, `"start"`, …).
    Named(String),
}

/// A particle: its index, or its grid point on a cloth or skin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParticleDescription {
    /// A particle index.
    Index(usize),
    /// A grid point `[u, v]`.
    Grid([usize; 2]),
}

/// The surface's sway: translated by `amplitude · sin(2π t / period)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionDescription {
    /// The largest offset (m).
    pub amplitude: Point3Description,
    /// The period (s, positive).
    pub period: f64,
}

/// Solver settings; absent fields keep the kind's defaults.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverDescription {
    /// Least substeps per step (≥ 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substeps: Option<u32>,
    /// Longest substep (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_substep: Option<f64>,
    /// Velocity damping rate (1/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// XPBD constraint damping (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraint_damping: Option<f64>,
}

/// A collider, by `kind`, with an optional friction coefficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum ColliderDescription {
    /// The half-space below a plane.
    Plane {
        /// A point of the plane.
        point: Point3Description,
        /// Its normal, out of the solid.
        normal: Point3Description,
        /// Coulomb friction μ.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<f64>,
    },
    /// A ball.
    Sphere {
        /// Centre.
        center: Point3Description,
        /// Radius (≥ 0).
        radius: f64,
        /// Coulomb friction μ.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<f64>,
    },
    /// A capsule around the segment `a → b`.
    Capsule {
        /// One end.
        a: Point3Description,
        /// The other end.
        b: Point3Description,
        /// Radius (≥ 0).
        radius: f64,
        /// Coulomb friction μ.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<f64>,
    },
    /// A lathe through its frustum stack.
    Lathe {
        /// The lathe.
        lathe: LatheDescription,
        /// Frusta in the stack (default 64).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        slices: Option<usize>,
        /// Coulomb friction μ.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<f64>,
    },
    /// Any surface, tessellated into a mesh.
    Mesh {
        /// The surface.
        surface: SurfaceDescription,
        /// Uniform `[u, v]` cells (default `[32, 32]`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        segments: Option<[usize; 2]>,
        /// Coulomb friction μ.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<f64>,
    },
}

/// Wind: constant, or gusting when `gust` is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindDescription {
    /// The (mean) wind velocity (m/s).
    pub velocity: Point3Description,
    /// Gust amplitude per axis (m/s, ≥ 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gust: Option<Point3Description>,
    /// Time between gust values (s; default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// Gust seed (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Air density (kg/m³).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air_density: Option<f64>,
    /// Drag coefficient.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag: Option<f64>,
    /// Lift coefficient.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lift: Option<f64>,
}

/// A drag on one particle toward a moving cursor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragDescription {
    /// The particle dragged.
    pub particle: ParticleDescription,
    /// The cursor's path, times strictly increasing.
    pub keys: Vec<DragKey>,
    /// Spring stiffness (N/m, ≥ 0; default 50).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// The force cap (N, ≥ 0).
    pub max_force: f64,
    /// When the drag lets go (s; default never).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub release: Option<f64>,
}

/// The cursor at one time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragKey {
    /// Time (s).
    pub time: f64,
    /// Cursor point.
    pub point: Point3Description,
}
