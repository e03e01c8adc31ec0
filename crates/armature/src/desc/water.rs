//! Water scenes: one file describes one water model of [`crate::sim::water`]
//! and what happens to it (pebbles dropped, rain, bodies pushing through, a
//! storm building, a paddle making waves), validated into a [`WaterScene`]
//! that steps it and writes it into a mesh — what `armature sim` bakes into
//! an animated glTF.
//!
//! ```
//! use armature::desc::WaterDescription;
//! let json = r#"{
//!     "kind": "water",
//!     "model": {
//!         "kind": "ripples",
//!         "grid": {"cells": [64, 64], "spacing": 0.1, "origin": [-3.15, -3.15], "speed": 1.5},
//!         "drops": [{"time": 0.0, "point": [0.0, 0.0], "radius": 0.3, "impulse": -0.5}]
//!     }
//! }"#;
//! let desc: WaterDescription = serde_json::from_str(json)?;
//! let mut scene = desc.build()?;
//! let mut mesh = scene.mesh()?;
//! for _ in 0..10 {
//!     let frame = scene.step(1.0 / 30.0)?;
//!     assert!(frame.max_height.is_finite());
//! }
//! scene.write_mesh(&mut mesh);
//! assert_eq!(mesh.mesh().positions.len(), 64 * 64);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The format
//!
//! Every object refuses unknown fields. Lengths are metres, times seconds;
//! y is up and the water lies over the ground plane (x, z). The top level:
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `kind` | `"water"` (what tells `armature sim` this is water, not cloth) | — |
//! | `model` | one of the models below, `{"kind": …, …}` | — |
//! | `mesh` | `[nx, nz]` vertices of the baked mesh, each 2..=4096 | the model's own grid for `ripples`, `ocean` and `shallow`; `[97, 97]` otherwise |
//!
//! ## `kind = "ripples"`: coupled oscillators ([`WaveGrid`])
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `grid` | [`WaveGridOptions`]: `cells` `[nx, nz]`, `spacing`, `origin` `[x0, z0]`, `speed` c, `damping` (1/s), `boundary` `{"kind": "reflecting" \| "periodic" \| "absorbing", "width"}` | [`WaveGridOptions::DEFAULT`] |
//! | `drops` | `[{time, point: [x, z], radius, impulse}]`: pebbles, each a push of `impulse` m/s (negative: down) over `radius`, applied in the step that reaches `time` | none |
//! | `rain` | [`Rain`]: `{rate, radius, impulse, seed}` drops per m² per second | none |
//! | `bodies` | `[{pusher, velocity}]`: a [`Pusher`] (`{"kind": "sphere", center, radius}` or `{"kind": "capsule", a, b, radius}`) moving at `velocity` `[x, y, z]` m/s, displacing the water under it | none |
//!
//! ## `kind = "harmonic"`: per-vertex simple harmonic motion ([`Harmonic`])
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `extent` | `{x: [x0, x1], z: [z0, z1]}` | `[-10, 10]²` |
//! | `omega` | the one angular frequency (rad/s) | 2 |
//! | `map` | a PNG texture map beside the file (red: amplitude, green: phase; [`HarmonicMap::from_png`]); needs [`WaterDescription::build_in`] | none |
//! | `max_amplitude` | the amplitude of a full red channel (m) | 0.2 |
//! | `wavelength` | without `map`: amplitude `max_amplitude` everywhere, the phase advancing `2π` every `wavelength` along `direction` | 8 |
//! | `direction` | without `map`: `[x, z]` | `[1, 0]` |
//!
//! ## `kind = "waves"`: wave trains and circular waves ([`WaveTrains`])
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `extent` | as above | `[-10, 10]²` |
//! | `parallel` | `[{direction, wavelength, amplitude, speed, depth, phase, envelope}]`: without `speed` the speed follows the dispersion relation ω² = g·k·tanh(k·d) (deep water without `depth`); `envelope` `{"kind": "ramp", start, end, from, to}` scales the amplitude over time | none |
//! | `circular` | [`CircularWave`]s `{center, start, strength, wavelength, speed, decay_time, decay_distance}` | none |
//! | `splashes` | `[{point: [x, z], time, strength}]`: [`WaveTrains::spawn_circular`], with the trains' default ripple | none |
//!
//! ## `kind = "gerstner"`: trochoidal waves ([`Gerstner`])
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `extent` | as above | `[-10, 10]²` |
//! | `waves` | [`GerstnerWave`]s `{direction, wavelength, amplitude, steepness, speed, phase}` | — |
//! | `steepness` | `"refuse"` (a set with Σ Qᵢ·kᵢ·Aᵢ > 1, which would loop, is an error) or `"clamp"` (every Q scaled down, reported) | `"refuse"` |
//!
//! ## `kind = "ocean"`: the FFT ocean ([`Ocean`])
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `ocean` | [`OceanOptions`]: `size` N (a power of two), `length` L, `wind` `[x, z]` m/s, `amplitude`, `small_wave`, `depth`, `choppiness`, `gravity`, `seed`, `spectrum` | [`OceanOptions::DEFAULT`] |
//! | `storm` | `{wind: [x, z], start, end}`: the wind grows linearly from `ocean.wind` to `wind` between the two times (the same sea, its spectrum rescaled) | none |
//!
//! ## `kind = "shallow"`: shallow water over a bed ([`ShallowWater`])
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `shallow` | [`ShallowOptions`]: `cells` `[nx, nz]` (nz = 1: a flume), `spacing`, `origin`, `gravity`, `dry_depth`, `cfl`, `boundary_x`, `boundary_z` (`"wall"`, `"open"`, `"periodic"` per side), `friction` | [`ShallowOptions::DEFAULT`] |
//! | `bed` | `{"kind": "flat", height}` or `{"kind": "beach", height, toe, slope}`: flat at `height` up to x = `toe`, then rising at `slope` | flat at 0 |
//! | `level` | the still water's surface height | 1 |
//! | `dam` | `{x, level}`: upstream of x (x < `x`) the surface stands at `level` instead (a dam that breaks at t = 0) | none |
//! | `hump` | `{x, amplitude, width}`: a solitary hump `amplitude·sech²((x − x₀)/width)` on the surface, moving toward +x | none |
//! | `wave_maker` | `{amplitude, period}`: the x-low boundary rises and falls sinusoidally (a paddle) | none |
//!
//! [`WaveGrid`]: crate::sim::water::WaveGrid
//! [`WaveGridOptions`]: crate::sim::water::WaveGridOptions
//! [`WaveGridOptions::DEFAULT`]: crate::sim::water::WaveGridOptions::DEFAULT
//! [`Rain`]: crate::sim::water::Rain
//! [`Pusher`]: crate::sim::water::Pusher
//! [`Harmonic`]: crate::sim::water::Harmonic
//! [`HarmonicMap::from_png`]: crate::sim::water::HarmonicMap::from_png
//! [`WaveTrains`]: crate::sim::water::WaveTrains
//! [`WaveTrains::spawn_circular`]: crate::sim::water::WaveTrains::spawn_circular
//! [`CircularWave`]: crate::sim::water::CircularWave
//! [`Gerstner`]: crate::sim::water::Gerstner
//! [`GerstnerWave`]: crate::sim::water::GerstnerWave
//! [`Ocean`]: crate::sim::water::Ocean
//! [`OceanOptions`]: crate::sim::water::OceanOptions
//! [`OceanOptions::DEFAULT`]: crate::sim::water::OceanOptions::DEFAULT
//! [`ShallowWater`]: crate::sim::water::ShallowWater
//! [`ShallowOptions`]: crate::sim::water::ShallowOptions
//! [`ShallowOptions::DEFAULT`]: crate::sim::water::ShallowOptions::DEFAULT

use super::{sim_error as sim, value_error as value};
use super::{DescError, DescErrorReason};
use crate::error::SimError;
use crate::limits::Limits;
use crate::mesh::Mesh;
use crate::sim::water::{
    CircularWave, Envelope, Extent, Gerstner, GerstnerWave, Harmonic, HarmonicMap, Ocean,
    OceanOptions, ParallelWave, Pusher, Rain, ShallowOptions, ShallowWater, Steepness, WaterField,
    WaterMesh, WaveGrid, WaveGridOptions, WaveTrains,
};
use crate::surface::Surface;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The tag every water description carries: `"kind": "water"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaterKind {
    /// Water.
    Water,
}

/// One water scene as plain data; see the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterDescription {
    /// Always `"water"`.
    pub kind: WaterKind,
    /// The model and its events.
    pub model: WaterModelDescription,
    /// Vertices of the baked mesh `[nx, nz]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<[usize; 2]>,
}

fn default_extent() -> Extent {
    Extent { x: [-10.0, 10.0], z: [-10.0, 10.0] }
}
fn default_omega() -> f32 {
    2.0
}
fn default_max_amplitude() -> f32 {
    0.2
}
fn default_wavelength() -> f32 {
    8.0
}
fn default_direction() -> [f32; 2] {
    [1.0, 0.0]
}
fn default_level() -> f64 {
    1.0
}

/// The model of a [`WaterDescription`], tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WaterModelDescription {
    /// Coupled oscillators: the height-field wave equation.
    Ripples {
        /// The grid.
        #[serde(default)]
        grid: WaveGridOptions,
        /// Pebbles.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        drops: Vec<DropDescription>,
        /// Rain.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rain: Option<Rain>,
        /// Moving bodies.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        bodies: Vec<BodyDescription>,
    },
    /// Per-vertex simple harmonic motion.
    Harmonic {
        /// The rectangle.
        #[serde(default = "default_extent")]
        extent: Extent,
        /// Angular frequency (rad/s).
        #[serde(default = "default_omega")]
        omega: f32,
        /// A PNG beside the description.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        map: Option<String>,
        /// Amplitude of a full channel (m).
        #[serde(default = "default_max_amplitude")]
        max_amplitude: f32,
        /// Without a map: the phase's wavelength (m).
        #[serde(default = "default_wavelength")]
        wavelength: f32,
        /// Without a map: the phase's direction.
        #[serde(default = "default_direction")]
        direction: [f32; 2],
    },
    /// Parallel and circular waves.
    Waves {
        /// The rectangle.
        #[serde(default = "default_extent")]
        extent: Extent,
        /// Parallel wave trains.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        parallel: Vec<ParallelDescription>,
        /// Circular waves.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        circular: Vec<CircularWave>,
        /// Splashes with the default ripple.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        splashes: Vec<SplashDescription>,
    },
    /// Gerstner waves.
    Gerstner {
        /// The rectangle.
        #[serde(default = "default_extent")]
        extent: Extent,
        /// The waves.
        waves: Vec<GerstnerWave>,
        /// What to do with an over-steep set.
        #[serde(default = "default_steepness")]
        steepness: Steepness,
    },
    /// The FFT ocean.
    Ocean {
        /// The ocean.
        #[serde(default)]
        ocean: OceanOptions,
        /// A storm building.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        storm: Option<StormDescription>,
    },
    /// Shallow water over a bed.
    Shallow {
        /// The solver.
        #[serde(default)]
        shallow: ShallowOptions,
        /// The bed.
        #[serde(default)]
        bed: BedDescription,
        /// The still surface's height.
        #[serde(default = "default_level")]
        level: f64,
        /// A dam that breaks at t = 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        dam: Option<DamDescription>,
        /// A solitary hump.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        hump: Option<HumpDescription>,
        /// A paddle on the x-low side.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wave_maker: Option<WaveMakerDescription>,
    },
}

fn default_steepness() -> Steepness {
    Steepness::Refuse
}

/// A pebble dropped into a [`WaveGrid`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropDescription {
    /// When (s).
    #[serde(default)]
    pub time: f32,
    /// Where, `[x, z]`.
    pub point: [f32; 2],
    /// Radius of the push (m).
    pub radius: f32,
    /// Velocity given (m/s; negative pushes down).
    pub impulse: f32,
}

/// A body moving through a [`WaveGrid`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDescription {
    /// Its shape at t = 0.
    pub pusher: Pusher,
    /// Its velocity (m/s).
    #[serde(default)]
    pub velocity: [f32; 3],
}

/// A parallel wave train; the speed follows dispersion unless given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParallelDescription {
    /// Direction of travel `[x, z]`.
    pub direction: [f32; 2],
    /// Wavelength (m).
    pub wavelength: f32,
    /// Amplitude (m).
    pub amplitude: f32,
    /// Phase speed (m/s); from dispersion when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f32>,
    /// Water depth for the dispersion relation (m); deep when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<f32>,
    /// Phase (rad).
    #[serde(default)]
    pub phase: f32,
    /// Time envelope of the amplitude.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<Envelope>,
}

/// A splash: [`WaveTrains::spawn_circular`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplashDescription {
    /// Where `[x, z]`.
    pub point: [f32; 2],
    /// When (s).
    pub time: f32,
    /// Strength (m).
    pub strength: f32,
}

/// A storm building on an [`Ocean`]: the wind ramps to `wind`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StormDescription {
    /// The wind at the end (m/s, `[x, z]`).
    pub wind: [f32; 2],
    /// When the wind starts to grow (s).
    #[serde(default)]
    pub start: f32,
    /// When it reaches `wind` (s).
    pub end: f32,
}

/// The bed under shallow water.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BedDescription {
    /// Flat at `height`.
    Flat {
        /// Bed height (m).
        #[serde(default)]
        height: f64,
    },
    /// Flat at `height` up to `toe`, then rising at `slope`.
    Beach {
        /// Bed height offshore (m).
        #[serde(default)]
        height: f64,
        /// Where the slope starts (x, m).
        toe: f64,
        /// Rise per metre.
        slope: f64,
    },
}

impl Default for BedDescription {
    fn default() -> Self {
        Self::Flat { height: 0.0 }
    }
}

impl BedDescription {
    /// The bed height at `x`.
    #[must_use]
    pub fn height(&self, x: f64) -> f64 {
        match *self {
            Self::Flat { height } => height,
            Self::Beach { height, toe, slope } => height + slope * (x - toe).max(0.0),
        }
    }
}

/// A dam at `x` holding the surface at `level` upstream.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamDescription {
    /// The dam's place (m).
    pub x: f64,
    /// Upstream surface height (m).
    pub level: f64,
}

/// A solitary hump on the surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumpDescription {
    /// Its centre (m).
    pub x: f64,
    /// Its height above the still level (m).
    pub amplitude: f64,
    /// Its half-width (m).
    pub width: f64,
}

/// A paddle on the x-low boundary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaveMakerDescription {
    /// Surface amplitude at the paddle (m).
    pub amplitude: f64,
    /// Period (s).
    pub period: f64,
}

/// The figures of one frame of a [`WaterScene`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct WaterFrame {
    /// Time (s).
    pub time: f64,
    /// Substeps the last step took (0 for the analytic models).
    pub substeps: u32,
    /// Water volume above the rest level (`ripples`) or in total
    /// (`shallow`), m³; `None` for the analytic models.
    pub volume: Option<f64>,
    /// The discrete energy (`ripples`), where the model has one.
    pub energy: Option<f64>,
    /// The largest |height| on the baked mesh's grid (m).
    pub max_height: f32,
    /// Cells whose wave is breaking (`shallow`).
    pub breaking: Option<usize>,
}

enum Model {
    Ripples {
        grid: Box<WaveGrid>,
        drops: Vec<DropDescription>,
        next: usize,
        bodies: Vec<BodyDescription>,
    },
    Harmonic(Box<Harmonic>),
    Waves(Box<WaveTrains>),
    Gerstner(Box<Gerstner>),
    Ocean {
        ocean: Box<Ocean>,
        calm: [f32; 2],
        storm: Option<StormDescription>,
    },
    Shallow(Box<ShallowWater>),
}

/// A built water scene: step it, write it into a mesh.
pub struct WaterScene {
    model: Model,
    mesh: [usize; 2],
    time: f64,
    last: WaterFrame,
}

impl std::fmt::Debug for WaterScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WaterScene")
            .field("model", &self.model_name())
            .field("mesh", &self.mesh)
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

type Res<T> = Result<T, DescError>;

impl WaterDescription {
    /// Build the scene. A `harmonic` model with a `map` needs the folder the
    /// map lies in: use [`WaterDescription::build_in`].
    ///
    /// # Errors
    /// [`DescError`] naming the field: a value out of range, a grid past
    /// the [`Limits`] in force, or the model's own error.
    pub fn build(&self) -> Res<WaterScene> {
        self.build_with(None)
    }

    /// Build the scene, reading a `harmonic` model's `map` from `dir` (the
    /// description's folder), within [`Limits::max_file_bytes`].
    ///
    /// # Errors
    /// As [`WaterDescription::build`], and `model.map` when the file cannot
    /// be read or decoded.
    pub fn build_in(&self, dir: &Path) -> Res<WaterScene> {
        self.build_with(Some(dir))
    }

    fn build_with(&self, dir: Option<&Path>) -> Res<WaterScene> {
        let model = build_model(&self.model, dir)?;
        let mesh = match self.mesh {
            Some(m) => m,
            None => default_mesh(&model),
        };
        // Check the mesh size now, so that a bad size is a description error.
        WaterMesh::new(mesh[1], mesh[0]).map_err(sim("mesh"))?;
        let mut scene = WaterScene { model, mesh, time: 0.0, last: WaterFrame::default() };
        scene.last = scene.measure(0);
        Ok(scene)
    }
}

fn default_mesh(model: &Model) -> [usize; 2] {
    let clamp = |n: usize| n.clamp(2, crate::sim::water::MAX_MESH_SIDE);
    match model {
        Model::Ripples { grid, .. } => grid.cells().map(clamp),
        Model::Ocean { ocean, .. } => [clamp(ocean.options().size + 1); 2],
        Model::Shallow(s) => s.cells().map(clamp),
        _ => [97, 97],
    }
}

fn build_model(d: &WaterModelDescription, dir: Option<&Path>) -> Res<Model> {
    Ok(match d {
        WaterModelDescription::Ripples { grid, drops, rain, bodies } => {
            let mut w = WaveGrid::new(grid).map_err(sim("model.grid"))?;
            let mut probe = WaveGrid::new(&WaveGridOptions { cells: [2, 2], ..*grid })
                .map_err(sim("model.grid"))?;
            for (k, p) in drops.iter().enumerate() {
                if !(p.time.is_finite() && p.time >= 0.0) {
                    return Err(value(
                        format!("model.drops[{k}].time"),
                        "non-negative and finite",
                        p.time,
                    ));
                }
                // Check the drop's values now (the grid's own check, on a
                // scratch grid); it is applied when its time comes.
                probe
                    .disturb(p.point[0], p.point[1], p.radius, p.impulse)
                    .map_err(|e| sim(&format!("model.drops[{k}]"))(e))?;
            }
            w.set_rain(*rain).map_err(sim("model.rain"))?;
            for (k, b) in bodies.iter().enumerate() {
                if !b.velocity.iter().all(|v| v.is_finite()) {
                    return Err(value(
                        format!("model.bodies[{k}].velocity"),
                        "three finite numbers",
                        b.velocity,
                    ));
                }
            }
            let pushers: Vec<Pusher> = bodies.iter().map(|b| b.pusher).collect();
            w.set_pushers(&pushers).map_err(sim("model.bodies"))?;
            let mut drops = drops.clone();
            drops.sort_by(|a, b| a.time.total_cmp(&b.time));
            Model::Ripples { grid: Box::new(w), drops, next: 0, bodies: bodies.clone() }
        }
        WaterModelDescription::Harmonic {
            extent,
            omega,
            map,
            max_amplitude,
            wavelength,
            direction,
        } => {
            extent.validate().map_err(sim("model"))?;
            let h = match map {
                Some(file) => {
                    let Some(dir) = dir else {
                        return Err(value(
                            "model.map",
                            "read through build_in (the description's folder)",
                            file,
                        ));
                    };
                    let path = dir.join(file);
                    let bytes = read_bounded(&path)
                        .map_err(|e| value("model.map", "a readable PNG file", e))?;
                    let map =
                        HarmonicMap::from_png(&bytes, *max_amplitude).map_err(sim("model.map"))?;
                    Harmonic::from_map(*extent, *omega, map).map_err(sim("model"))?
                }
                None => {
                    if !(wavelength.is_finite() && *wavelength > 0.0) {
                        return Err(value("model.wavelength", "positive and finite", wavelength));
                    }
                    let len = (direction[0] * direction[0] + direction[1] * direction[1]).sqrt();
                    if !(len.is_finite() && len > 0.0) {
                        return Err(value(
                            "model.direction",
                            "a non-zero finite [x, z]",
                            direction,
                        ));
                    }
                    let (dx, dz) = (direction[0] / len, direction[1] / len);
                    let (a, k) = (*max_amplitude, std::f32::consts::TAU / wavelength);
                    Harmonic::from_fn(*extent, *omega, a, move |x, z| (a, k * (dx * x + dz * z)))
                        .map_err(sim("model"))?
                }
            };
            Model::Harmonic(Box::new(h))
        }
        WaterModelDescription::Waves { extent, parallel, circular, splashes } => {
            extent.validate().map_err(sim("model"))?;
            let mut w = WaveTrains::new(*extent);
            for (k, p) in parallel.iter().enumerate() {
                let at = format!("model.parallel[{k}]");
                let wave = match (p.speed, p.depth) {
                    (Some(_), Some(_)) => {
                        return Err(DescError::new(
                            format!("{at}.speed"),
                            DescErrorReason::Exclusive { other: "depth" },
                        ))
                    }
                    (Some(c), None) => ParallelWave::new(p.direction, p.wavelength, p.amplitude, c),
                    (None, Some(d)) => {
                        ParallelWave::finite_depth(p.direction, p.wavelength, p.amplitude, d)
                    }
                    (None, None) => {
                        ParallelWave::deep_water(p.direction, p.wavelength, p.amplitude)
                    }
                }
                .map_err(sim(&at))?;
                let mut wave = ParallelWave { phase: p.phase, ..wave };
                if let Some(e) = p.envelope {
                    wave = wave.with_envelope(e).map_err(sim(&at))?;
                }
                w.add_parallel(wave).map_err(sim(&at))?;
            }
            for (k, c) in circular.iter().enumerate() {
                w.add_circular(*c).map_err(sim(&format!("model.circular[{k}]")))?;
            }
            for (k, s) in splashes.iter().enumerate() {
                w.spawn_circular(s.point, s.time, s.strength)
                    .map_err(sim(&format!("model.splashes[{k}]")))?;
            }
            Model::Waves(Box::new(w))
        }
        WaterModelDescription::Gerstner { extent, waves, steepness } => {
            extent.validate().map_err(sim("model"))?;
            Model::Gerstner(Box::new(
                Gerstner::new(*extent, waves, *steepness).map_err(sim("model.waves"))?,
            ))
        }
        WaterModelDescription::Ocean { ocean, storm } => {
            let o = Ocean::new(ocean).map_err(sim("model.ocean"))?;
            if let Some(s) = storm {
                if !(s.start.is_finite() && s.end.is_finite() && s.start >= 0.0 && s.end > s.start)
                {
                    return Err(value(
                        "model.storm.end",
                        "finite and after start (≥ 0)",
                        (s.start, s.end),
                    ));
                }
                // The storm's wind must itself make a valid ocean.
                Ocean::new(&OceanOptions { wind: s.wind, size: 4, ..*ocean })
                    .map_err(sim("model.storm"))?;
            }
            Model::Ocean { ocean: Box::new(o), calm: ocean.wind, storm: *storm }
        }
        WaterModelDescription::Shallow { shallow, bed, level, dam, hump, wave_maker } => {
            check_bed(bed)?;
            if !level.is_finite() {
                return Err(value("model.level", "finite", level));
            }
            if let Some(d) = dam {
                if !(d.x.is_finite() && d.level.is_finite()) {
                    return Err(value("model.dam", "finite x and level", (d.x, d.level)));
                }
            }
            if let Some(h) = hump {
                if !(h.x.is_finite()
                    && h.amplitude.is_finite()
                    && h.width.is_finite()
                    && h.width > 0.0)
                {
                    return Err(value(
                        "model.hump",
                        "finite x and amplitude and a positive width",
                        (h.x, h.amplitude, h.width),
                    ));
                }
            }
            let (bed, level, dam, hump) = (*bed, *level, *dam, *hump);
            let surface = move |x: f64, _z: f64| {
                let mut eta = match dam {
                    Some(d) if x < d.x => d.level,
                    _ => level,
                };
                if let Some(h) = hump {
                    let s = 1.0 / ((x - h.x) / h.width).cosh();
                    eta += h.amplitude * s * s;
                }
                eta
            };
            let mut s = ShallowWater::from_fns(shallow, move |x, _| bed.height(x), surface)
                .map_err(sim("model.shallow"))?;
            if let Some(h) = hump {
                set_hump_momentum(&mut s, shallow, h, level, bed);
            }
            if let Some(m) = wave_maker {
                if !(m.amplitude.is_finite() && m.period.is_finite() && m.period > 0.0) {
                    return Err(value(
                        "model.wave_maker",
                        "a finite amplitude and a positive period",
                        (m.amplitude, m.period),
                    ));
                }
                let (a, w) = (m.amplitude, std::f64::consts::TAU / m.period);
                s.set_wave_maker(Some(Box::new(move |t| a * (w * t).sin())));
            }
            Model::Shallow(Box::new(s))
        }
    })
}

/// A hump moving toward +x: momentum `hu = c·η'` with `c = √(g(h + a))`,
/// the long-wave relation, so it travels as one wave instead of splitting.
fn set_hump_momentum(
    s: &mut ShallowWater,
    o: &ShallowOptions,
    h: HumpDescription,
    level: f64,
    bed: BedDescription,
) {
    let g = f64::from(o.gravity);
    let [nx, nz] = s.cells();
    let dx = f64::from(o.spacing);
    let mut hu = vec![0.0; nx * nz];
    for j in 0..nz {
        for i in 0..nx {
            let x = f64::from(o.origin[0]) + (i as f64 + 0.5) * dx;
            let depth = (level - bed.height(x)).max(0.0);
            if depth <= 0.0 {
                continue;
            }
            let sech = 1.0 / ((x - h.x) / h.width).cosh();
            let eta = h.amplitude * sech * sech;
            hu[j * nx + i] = eta * (g * (depth + h.amplitude)).sqrt();
        }
    }
    let hw = vec![0.0; nx * nz];
    // Both slices have one entry per cell and are finite: this cannot fail.
    let _ = s.set_momentum(&hu, &hw);
}

fn check_bed(bed: &BedDescription) -> Res<()> {
    match *bed {
        BedDescription::Flat { height } if !height.is_finite() => {
            Err(value("model.bed.height", "finite", height))
        }
        BedDescription::Beach { height, toe, slope }
            if !(height.is_finite() && toe.is_finite() && slope.is_finite() && slope >= 0.0) =>
        {
            Err(value(
                "model.bed",
                "finite height and toe and a non-negative slope",
                (height, toe, slope),
            ))
        }
        _ => Ok(()),
    }
}

fn read_bounded(path: &Path) -> Result<Vec<u8>, String> {
    let max = Limits::current().max_file_bytes;
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if meta.len() > max {
        return Err(format!(
            "{}: {} bytes, above max_file_bytes = {max}",
            path.display(),
            meta.len()
        ));
    }
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

impl WaterScene {
    /// The model's kind as written in files (`"ripples"`, `"ocean"`, …).
    #[must_use]
    pub fn model_name(&self) -> &'static str {
        match &self.model {
            Model::Ripples { .. } => "ripples",
            Model::Harmonic(_) => "harmonic",
            Model::Waves(_) => "waves",
            Model::Gerstner(_) => "gerstner",
            Model::Ocean { .. } => "ocean",
            Model::Shallow(_) => "shallow",
        }
    }

    /// The scene's time (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Vertices of the baked mesh `[nx, nz]`.
    #[must_use]
    pub fn mesh_size(&self) -> [usize; 2] {
        self.mesh
    }

    /// Cells (stepped models) or mesh vertices (analytic models): what one
    /// step's work is proportional to.
    #[must_use]
    pub fn cells(&self) -> usize {
        match &self.model {
            Model::Ripples { grid, .. } => grid.cells().iter().product(),
            Model::Shallow(s) => s.cells().iter().product(),
            Model::Ocean { ocean, .. } => ocean.options().size.pow(2),
            _ => self.mesh.iter().product(),
        }
    }

    /// An estimate of the substeps a step of `dt` takes (1 for the analytic
    /// models and the ocean), for budgets checked before a run.
    #[must_use]
    pub fn substeps_for(&self, dt: f32) -> u64 {
        match &self.model {
            Model::Ripples { grid, .. } => {
                (f64::from(dt) / f64::from(grid.max_stable_step())).ceil().max(1.0) as u64
            }
            Model::Shallow(s) => s.estimate_substeps(dt),
            _ => 1,
        }
    }

    /// An empty mesh of the scene's size, for [`WaterScene::write_mesh`].
    ///
    /// # Errors
    /// [`SimError::Parameter`] or [`SimError::Limit`] for the size (checked
    /// when the scene was built, so only if the limits changed since).
    pub fn mesh(&self) -> Result<WaterMesh, SimError> {
        let mut m = WaterMesh::new(self.mesh[1], self.mesh[0])?;
        self.write_mesh(&mut m);
        Ok(m)
    }

    /// The water now, as a [`Surface`].
    #[must_use]
    pub fn surface(&self) -> Box<dyn Surface + '_> {
        let t = self.time as f32;
        match &self.model {
            Model::Ripples { grid, .. } => Box::new(&**grid),
            Model::Harmonic(h) => Box::new(h.at(t)),
            Model::Waves(w) => Box::new(w.at(t)),
            Model::Gerstner(g) => Box::new(g.at(t)),
            Model::Ocean { ocean, .. } => Box::new(&**ocean),
            Model::Shallow(s) => Box::new(&**s),
        }
    }

    /// Write the water now into `mesh`.
    pub fn write_mesh(&self, mesh: &mut WaterMesh) {
        let t = self.time as f32;
        match &self.model {
            Model::Ripples { grid, .. } => mesh.update(&**grid),
            Model::Harmonic(h) => mesh.update(&h.at(t)),
            Model::Waves(w) => mesh.update(&w.at(t)),
            Model::Gerstner(g) => mesh.update(&g.at(t)),
            Model::Ocean { ocean, .. } => mesh.update(&**ocean),
            Model::Shallow(s) => mesh.update(&**s),
        }
    }

    /// Shallow water's bed as a still mesh through the cell centres, 2 mm
    /// above the bed, so that where the water mesh lies on a dry beach (it
    /// shows the bed there) the sand is drawn, and where water stands
    /// deeper than that, the water; `None` for the other models.
    #[must_use]
    pub fn bed_mesh(&self) -> Option<Mesh> {
        let Model::Shallow(s) = &self.model else { return None };
        let [nx, nz] = s.cells();
        let (nu, nv) = (nz.max(2), nx.max(2));
        let mut grid = WaterMesh::new(nu, nv).ok()?;
        grid.update(&**s);
        let mut mesh = grid.mesh().clone();
        let e = s.extent();
        let bed = s.bed();
        let at = |a: usize, b: usize| bed[a.min(nz - 1) * nx + b.min(nx - 1)] as f32;
        let (dx, dz) = (e.width() / (nv - 1) as f32, e.depth() / (nu - 1) as f32);
        for a in 0..nu {
            for b in 0..nv {
                let k = a * nv + b;
                let x = e.x[0] + b as f32 * dx;
                let z = e.z[0] + a as f32 * dz;
                mesh.positions[k] = Vec3::new(x, at(a, b) + 0.002, z);
                let hx = (at(a, b + 1) - at(a, b.saturating_sub(1))) / (2.0 * dx);
                let hz = if nz > 1 {
                    (at(a + 1, b) - at(a.saturating_sub(1), b)) / (2.0 * dz)
                } else {
                    0.0
                };
                mesh.normals[k] = Vec3::new(-hx, 1.0, -hz).normalize();
            }
        }
        Some(mesh)
    }

    /// The figures of the frame last stepped to (or of the start).
    #[must_use]
    pub fn report(&self) -> WaterFrame {
        self.last
    }

    /// Advance by `dt` seconds: the stepped models step (sub-stepping as
    /// they document), events whose time has come are applied, the analytic
    /// models move to the new time.
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a `dt` that is not finite, positive and
    /// at most [`crate::sim::MAX_TIME_STEP`]; the model's step errors
    /// (a step that would need more substeps than the limits allow).
    pub fn step(&mut self, dt: f32) -> Result<WaterFrame, SimError> {
        crate::sim::water::check_dt(dt)?;
        let end = self.time + f64::from(dt);
        let mut substeps = 0;
        match &mut self.model {
            Model::Ripples { grid, drops, next, bodies } => {
                if !bodies.is_empty() {
                    let t = end as f32;
                    let moved: Vec<Pusher> = bodies.iter().map(|b| moved(b, t)).collect();
                    grid.set_pushers(&moved)?;
                }
                let r = grid.step(dt)?;
                substeps = r.substeps;
                while *next < drops.len() && f64::from(drops[*next].time) <= end {
                    let p = drops[*next];
                    grid.disturb(p.point[0], p.point[1], p.radius, p.impulse)?;
                    *next += 1;
                }
            }
            Model::Ocean { ocean, calm, storm } => {
                if let Some(s) = storm {
                    let t = end as f32;
                    let f = ((t - s.start) / (s.end - s.start)).clamp(0.0, 1.0);
                    let wind =
                        [calm[0] + f * (s.wind[0] - calm[0]), calm[1] + f * (s.wind[1] - calm[1])];
                    ocean.set_wind(wind)?;
                }
                ocean.set_time(end as f32);
                substeps = 1;
            }
            Model::Shallow(s) => {
                let r = s.step(dt)?;
                substeps = r.substeps;
            }
            Model::Harmonic(_) | Model::Waves(_) | Model::Gerstner(_) => {}
        }
        self.time = end;
        self.last = self.measure(substeps);
        Ok(self.last)
    }

    fn measure(&self, substeps: u32) -> WaterFrame {
        let (volume, energy, breaking) = match &self.model {
            Model::Ripples { grid, .. } => (Some(grid.volume()), Some(grid.energy()), None),
            Model::Shallow(s) => (Some(s.volume()), None, Some(s.report().breaking)),
            _ => (None, None, None),
        };
        let max_height = self.max_height();
        WaterFrame { time: self.time, substeps, volume, energy, max_height, breaking }
    }

    /// The largest |y| on a coarse grid of the surface (33 × 33).
    fn max_height(&self) -> f32 {
        let s = self.surface();
        let us: Vec<f64> = (0..33).map(|i| f64::from(i) / 32.0).collect();
        let mut points = Vec::new();
        s.sample_points_grid(&us, &us, &mut points);
        points.iter().map(|p| p.y.abs() as f32).fold(0.0, f32::max)
    }
}

fn moved(b: &BodyDescription, t: f32) -> Pusher {
    let d = Vec3::from_array(b.velocity) * t;
    match b.pusher {
        Pusher::Sphere { center, radius } => Pusher::Sphere { center: center + d, radius },
        Pusher::Capsule { a, b: e, radius } => Pusher::Capsule { a: a + d, b: e + d, radius },
    }
}
