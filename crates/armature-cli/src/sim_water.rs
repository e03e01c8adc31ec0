//! `armature sim WATER.json -o OUT`: the water half of `armature sim`.
//!
//! A description whose `kind` is `"water"` ([`armature::desc::water`]) is
//! baked here: the scene is stepped once per frame (`1/F` s; the models
//! sub-step inside as they document) and written into one grid mesh of
//! fixed topology ([`WaterScene::write_mesh`]), recorded as a
//! [`MorphAnimation`] exactly as cloth is. Shallow water over a beach also
//! gets its bed as a still mesh beside it.
//!
//! The work is bounded before anything runs: `cells × substeps per frame ×
//! frames` at most [`WORK_BUDGET`], the frames within
//! [`Limits::max_morph_frames`] and their vertex data within
//! [`Limits::max_decoded_bytes`].

use crate::error::CliError;
use crate::export::{self, Named};
use crate::render::{self, Part, RenderOptions};
use crate::sim_cmd::{SimArgs, WORK_BUDGET};
use armature::desc::water::{WaterDescription, WaterFrame, WaterScene};
use armature::io::MorphAnimation;
use armature::limits::{LimitError, Limits};
use armature::mesh::Mesh;
use serde::Serialize;
use std::path::Path;

/// The water's colour (linear RGB) and the bed's.
const WATER_COLOR: [f32; 3] = [0.10, 0.32, 0.62];
const BED_COLOR: [f32; 3] = [0.76, 0.66, 0.46];

/// The top-level `kind` of the description at `path` (`"water"`,
/// `"ragdoll"`, `"cloth"`, …), `None` when the file does not parse or has
/// none (the cloth loader then reports its error with the field).
///
/// # Errors
/// [`CliError::Read`] or [`CliError::Limit`] when the file cannot be read.
pub(crate) fn kind_of(path: &Path) -> Result<Option<String>, CliError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "json" && ext != "toml" {
        return Ok(None);
    }
    let text = crate::eval::read_text(path)?;
    crate::eval::check_nesting(path, &text, ext == "toml")?;
    let kind = if ext == "json" {
        serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(str::to_owned))
    } else {
        toml::from_str::<toml::Table>(&text)
            .ok()
            .and_then(|t| t.get("kind").and_then(|k| k.as_str()).map(str::to_owned))
    };
    Ok(kind)
}

/// Per-frame figures of a baked water scene.
#[derive(Debug, Default, Serialize)]
pub(crate) struct WaterReport {
    /// `"water"`.
    pub kind: &'static str,
    /// The model (`"ripples"`, `"ocean"`, …).
    pub model: &'static str,
    /// Cells (stepped models) or mesh vertices.
    pub cells: usize,
    /// Frames per second.
    pub fps: f64,
    /// Frame times (s).
    pub time: Vec<f64>,
    /// Substeps per frame.
    pub substeps: Vec<u32>,
    /// Volume (m³) where the model has one.
    pub volume: Vec<Option<f64>>,
    /// Discrete energy where the model has one.
    pub energy: Vec<Option<f64>>,
    /// Largest |height| (m).
    pub max_height: Vec<f32>,
    /// Breaking cells (shallow water).
    pub breaking: Vec<Option<usize>>,
}

impl WaterReport {
    fn push(&mut self, f: &WaterFrame) {
        self.time.push(f.time);
        self.substeps.push(f.substeps);
        self.volume.push(f.volume);
        self.energy.push(f.energy);
        self.max_height.push(f.max_height);
        self.breaking.push(f.breaking);
    }
}

/// A baked water scene.
#[derive(Debug)]
pub(crate) struct WaterBaked {
    /// Frame 0.
    pub first: Mesh,
    /// The last frame.
    pub last: Mesh,
    /// Every frame.
    pub animation: MorphAnimation,
    /// The bed under shallow water, still.
    pub bed: Option<Mesh>,
    /// Per-frame figures.
    pub report: WaterReport,
}

/// Load and build a water description (a `map` is read beside the file).
///
/// # Errors
/// [`CliError::Parse`] for the shape, [`CliError::SimFile`] for a value out of range.
pub(crate) fn load(path: &Path) -> Result<WaterScene, CliError> {
    let d: WaterDescription = crate::eval::load(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    d.build_in(dir)
        .map_err(|source| CliError::SimFile { path: path.to_owned(), source: Box::new(source) })
}

/// Bake `scene` for `frames` frames at `fps`, refusing work beyond the
/// budgets first; `tick` is called after every frame.
///
/// # Errors
/// [`CliError::Limit`] for the budgets, [`CliError::Sim`] when a step fails.
pub(crate) fn bake(
    path: &Path,
    name: &str,
    mut scene: WaterScene,
    frames: usize,
    fps: f64,
    tick: &mut dyn FnMut(),
) -> Result<WaterBaked, CliError> {
    let dt = (1.0 / fps) as f32;
    let limit = |source: LimitError| CliError::Limit { path: path.to_owned(), source };
    let step_error =
        |e: armature::SimError| CliError::Sim { path: path.to_owned(), message: e.to_string() };
    let work = (scene.cells() as u64)
        .saturating_mul(scene.substeps_for(dt))
        .saturating_mul(frames as u64 - 1);
    Limits::check(
        "armature sim's work budget",
        "cells × substeps per frame × frames",
        work,
        WORK_BUDGET,
    )
    .map_err(limit)?;
    let [nx, nz] = scene.mesh_size();
    Limits::check(
        "max_decoded_bytes",
        "bytes of frames (frames × vertices × 24)",
        ((nx * nz) as u64).saturating_mul(24).saturating_mul(frames as u64),
        Limits::current().max_decoded_bytes,
    )
    .map_err(limit)?;
    let mut grid = scene.mesh().map_err(step_error)?;
    let first = grid.mesh().clone();
    let mut animation = MorphAnimation::new(name);
    animation.push_frame(0.0, &first);
    let mut report = WaterReport {
        kind: "water",
        model: scene.model_name(),
        cells: scene.cells(),
        fps,
        ..WaterReport::default()
    };
    report.push(&scene.report());
    for k in 1..frames {
        let f = scene.step(dt).map_err(step_error)?;
        report.push(&f);
        scene.write_mesh(&mut grid);
        animation.push_frame((k as f64 / fps) as f32, grid.mesh());
        tick();
    }
    let bed = scene.bed_mesh();
    Ok(WaterBaked { first, last: grid.mesh().clone(), animation, bed, report })
}

/// The scene of a baked water: the animated surface and the bed.
pub(crate) fn scene(name: &str, baked: &WaterBaked, animated: bool) -> armature::io::Scene {
    let body = if animated { &baked.first } else { &baked.last };
    let bed_name = format!("{name}-bed");
    let mut named = vec![Named { name, mesh: body, color: WATER_COLOR }];
    if let Some(bed) = &baked.bed {
        named.push(Named { name: &bed_name, mesh: bed, color: BED_COLOR });
    }
    let mut scene = export::scene(&named);
    if animated && baked.animation.frame_count() > 1 {
        let node = scene.nodes.remove(0).with_morph_animation(baked.animation.clone());
        scene.nodes.insert(0, node);
    }
    scene
}

/// Render the last frame (and the bed).
pub(crate) fn picture(baked: &WaterBaked) -> render::Image {
    let mut parts = vec![Part { mesh: &baked.last, color: WATER_COLOR }];
    parts.extend(baked.bed.iter().map(|m| Part { mesh: m, color: BED_COLOR }));
    render::render(&parts, &RenderOptions::default())
}

/// `armature sim` on a water description.
pub(crate) fn run(args: &SimArgs, frames: usize, ext: &str) -> Result<(), CliError> {
    let scene = load(&args.file)?;
    let name = args.file.file_stem().and_then(|s| s.to_str()).unwrap_or("water").to_owned();
    let bar = crate::progress::bar(frames as u64 - 1, "simulating");
    bar.set_message(name.clone());
    let baked = bake(&args.file, &name, scene, frames, args.fps, &mut || bar.inc(1));
    bar.finish_and_clear();
    let baked = baked?;
    let animated = ext == "glb" || ext == "gltf";
    let files = export::save_scene(&args.out, &self::scene(&name, &baked, animated), args.force)?;
    for (path, bytes) in &files {
        println!("{}: {bytes} bytes", path.display());
    }
    let (v, t) = (baked.last.vertex_count(), baked.last.triangle_count());
    println!(
        "{}: water ({}) {}, {} cells, {frames} frames at {} fps, {v} vertices, {t} triangles{}",
        args.out.display(),
        baked.report.model,
        name,
        baked.report.cells,
        args.fps,
        if animated { "" } else { " (the last frame: no animation in this format)" }
    );
    crate::sim_cmd::write_extras(args, || picture(&baked), &baked.report)
}
