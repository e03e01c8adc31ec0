//! `armature sim RAGDOLL.json -o OUT`: the ragdoll half of `armature sim`.
//!
//! A description whose `kind` is `"ragdoll"` ([`armature::desc::ragdoll`])
//! is baked here: the body is stepped once per frame (`1/F` s; it
//! sub-steps inside) and each frame's pose of its skeleton is recorded, so
//! the fall becomes one clip of a skinned node ([`SkinBinding`]) in the one
//! glTF exporter; the ground, stairs and boxes are still nodes beside it.
//! `.obj` and `.stl` get the last frame, skinned.
//!
//! The work is bounded before anything runs: `bodies × substeps per frame ×
//! frames × 1000` (a substep's cost per body, in rough flops) at most
//! [`WORK_BUDGET`] and the frames within [`Limits::max_morph_frames`].

use crate::anim_cmd::BODY_COLOR;
use crate::error::CliError;
use crate::export::{self, Named};
use crate::render::{self, Part, RenderOptions};
use crate::sim_cmd::{SimArgs, WORK_BUDGET};
use armature::anim::Clip;
use armature::desc::ragdoll::{self, RagdollDescription, RagdollFrame, RagdollScene};
use armature::io::{Material, Node, Scene, SkinBinding};
use armature::limits::{LimitError, Limits};
use armature::mesh::Mesh;
use serde::Serialize;
use std::path::Path;

/// The obstacles' colour (linear RGB).
const GROUND_COLOR: [f32; 3] = [0.55, 0.55, 0.52];

/// Per-frame figures of a baked ragdoll.
#[derive(Debug, Default, Serialize)]
pub(crate) struct RagdollReport {
    /// `"ragdoll"`.
    pub kind: &'static str,
    /// The model (`"humanoid"`, `"chain"`, `"pinned_rods"`).
    pub model: &'static str,
    /// Rigid bodies.
    pub bodies: usize,
    /// Frames per second.
    pub fps: f64,
    /// One entry per frame (frame 0 the start).
    pub frames: Vec<RagdollFrame>,
}

/// A baked ragdoll.
pub(crate) struct RagdollBaked {
    /// The scene after the last frame.
    pub scene: RagdollScene,
    /// The fall as a clip of the scene's skeleton.
    pub clip: Clip,
    /// The body skinned into the last frame's pose.
    pub last: Mesh,
    /// Per-frame figures.
    pub report: RagdollReport,
}

/// Load and build a ragdoll description.
///
/// # Errors
/// [`CliError::Parse`] for the shape, [`CliError::SimFile`] for a value out of range.
pub(crate) fn load(path: &Path) -> Result<RagdollScene, CliError> {
    let d: RagdollDescription = crate::eval::load(path)?;
    d.build()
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
    mut scene: RagdollScene,
    frames: usize,
    fps: f64,
    tick: &mut dyn FnMut(),
) -> Result<RagdollBaked, CliError> {
    let limit = |source: LimitError| CliError::Limit { path: path.to_owned(), source };
    let step_error =
        |e: armature::SimError| CliError::Sim { path: path.to_owned(), message: e.to_string() };
    Limits::check(
        "armature sim's work budget",
        "bodies × substeps per frame × frames × 1000",
        (scene.bodies() as u64)
            .saturating_mul(scene.substeps_for(1.0 / fps))
            .saturating_mul(frames as u64)
            .saturating_mul(1000),
        WORK_BUDGET,
    )
    .map_err(limit)?;
    Limits::check(
        "max_morph_frames",
        "frames",
        frames as u64,
        Limits::current().max_morph_frames as u64,
    )
    .map_err(limit)?;
    let (clip, figures) =
        ragdoll::bake(&mut scene, frames, fps, name, &mut |_| tick()).map_err(step_error)?;
    let mut last = Mesh::default();
    scene.skinned(&mut last).map_err(step_error)?;
    let report = RagdollReport {
        kind: "ragdoll",
        model: scene.model_name(),
        bodies: scene.bodies(),
        fps,
        frames: figures,
    };
    Ok(RagdollBaked { scene, clip, last, report })
}

/// The scene of a baked ragdoll: the skinned body with its clip (or the
/// last frame, skinned, for formats without animation) and the obstacles.
///
/// # Errors
/// [`CliError::Rig`] when the skin binding refuses the clip.
pub(crate) fn scene(
    path: &Path,
    name: &str,
    baked: &RagdollBaked,
    animated: bool,
) -> Result<Scene, CliError> {
    let obstacle_names: Vec<String> =
        (0..baked.scene.obstacle_meshes().len()).map(|i| format!("{name}-ground-{i}")).collect();
    let named: Vec<Named<'_>> = baked
        .scene
        .obstacle_meshes()
        .iter()
        .zip(&obstacle_names)
        .map(|(mesh, n)| Named { name: n, mesh, color: GROUND_COLOR })
        .collect();
    let mut scene = export::scene(&named);
    if animated {
        let bad = crate::anim_cmd::rig_error(path);
        let binding =
            SkinBinding::new(baked.scene.skeleton().clone(), baked.scene.weights().clone())
                .map_err(&bad)?
                .with_clip(baked.clip.clone())
                .map_err(&bad)?;
        let material = Material {
            name: "body".into(),
            base_color: [BODY_COLOR[0], BODY_COLOR[1], BODY_COLOR[2], 1.0],
            ..Material::default()
        };
        scene.nodes.insert(
            0,
            Node::new(name, baked.scene.mesh().clone()).with_material(material).with_skin(binding),
        );
    } else {
        let mut body = export::scene(&[Named { name, mesh: &baked.last, color: BODY_COLOR }]);
        scene.nodes.insert(0, body.nodes.remove(0));
    }
    Ok(scene)
}

/// Render the last frame with the obstacles.
pub(crate) fn picture(baked: &RagdollBaked) -> render::Image {
    let mut parts = vec![Part { mesh: &baked.last, color: BODY_COLOR }];
    parts.extend(
        baked.scene.obstacle_meshes().iter().map(|m| Part { mesh: m, color: GROUND_COLOR }),
    );
    render::render(&parts, &RenderOptions::default())
}

/// `armature sim` on a ragdoll description.
pub(crate) fn run(args: &SimArgs, frames: usize, ext: &str) -> Result<(), CliError> {
    let scene = load(&args.file)?;
    let name = args.file.file_stem().and_then(|s| s.to_str()).unwrap_or("ragdoll").to_owned();
    let bar = crate::progress::bar(frames as u64 - 1, "simulating");
    bar.set_message(name.clone());
    let baked = bake(&args.file, &name, scene, frames, args.fps, &mut || bar.inc(1));
    bar.finish_and_clear();
    let baked = baked?;
    let animated = ext == "glb" || ext == "gltf";
    let out = self::scene(&args.file, &name, &baked, animated)?;
    let files = export::save_scene(&args.out, &out, args.force)?;
    for (path, bytes) in &files {
        println!("{}: {bytes} bytes", path.display());
    }
    let last = baked.scene.last();
    println!(
        "{}: ragdoll ({}) {}, {} bodies, {frames} frames at {} fps, drift {:.1e} m, limits {:.1e} rad{}",
        args.out.display(),
        baked.report.model,
        name,
        baked.report.bodies,
        args.fps,
        last.drift,
        last.limit_violation,
        if animated { "" } else { " (the last frame: no animation in this format)" }
    );
    crate::sim_cmd::write_extras(args, || picture(&baked), &baked.report)
}
