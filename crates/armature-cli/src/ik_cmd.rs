//! `armature ik [SCENE] [-o OUT] [--png P]`: solve an inverse-kinematics
//! scene and print, or bake, the result.
//!
//! SCENE ([`armature::desc::ik`], `.json` or `.toml`; without one the
//! built-in humanoid reaches for a cup with its right hand) names a model,
//! end effectors with targets and a solver. The command prints the solved
//! joint rotations and the solver's report as JSON (to OUT when it ends in
//! `.json`); a `.glb` or `.gltf` OUT holds the skinned body with the reach
//! as a clip and a cup at each target; `--png` draws a film strip of the
//! reach.

use crate::anim_cmd::{self, rig_error, Character, Skinning};
use crate::error::CliError;
use crate::export;
use crate::render::{self, Part, RenderOptions};
use armature::anim::ik::Dof;
use armature::anim::Clip;
use armature::desc::ik::{IkScene, IkSolution};
use armature::desc::IkDescription;
use armature::io::{Material, Node, Scene};
use armature::mesh::{Mesh, TessellationOptions};
use armature::surface::lathe::{Lathe, LatheOptions, Profile};
use glam::{DVec2, DVec3, Vec3};
use std::path::{Path, PathBuf};

/// The cups' colour.
const CUP_COLOR: [f32; 3] = [0.93, 0.68, 0.29];

/// The command's arguments.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct IkArgs {
    /// An IK scene (`.json` or `.toml`); without one the humanoid reaches
    /// for a cup.
    pub scene: Option<PathBuf>,
    /// Where to write: `.json` (the solution), `.glb` / `.gltf` (the body
    /// and the reach as a clip); without it the solution goes to stdout.
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    pub out: Option<PathBuf>,
    /// Also draw a film strip of the reach to this PNG picture.
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
    /// Poses in the film strip (2 to 12).
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = clap::value_parser!(u32).range(2..=12))]
    pub poses: u32,
    /// Replace an existing `.bin` beside a `.gltf` OUT.
    #[arg(long)]
    pub force: bool,
}

/// The scene of `args` and the name of its source.
///
/// # Errors
/// [`CliError::Parse`] / [`CliError::SimFile`] for a bad description.
pub(crate) fn load(scene: Option<&Path>) -> Result<(IkScene, PathBuf, String), CliError> {
    let (source, name, desc) = match scene {
        Some(path) => {
            let desc: IkDescription = crate::eval::load(path)?;
            let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("ik").to_owned();
            (path.to_owned(), name, desc)
        }
        None => (PathBuf::from("<defaults>"), "reach".to_owned(), IkDescription::default()),
    };
    let built = desc.build().map_err(|source_err| CliError::SimFile {
        path: source.clone(),
        source: Box::new(source_err),
    })?;
    Ok((built, source, name))
}

/// The solution as JSON: the report, the joints' rotations (hinges with
/// their angle) and each effector's position and error.
pub(crate) fn solution_json(scene: &IkScene, reach: &IkSolution) -> serde_json::Value {
    let last = reach.coordinates.last().cloned().unwrap_or_else(|| scene.rest());
    let frames = scene.linkage.frames(&last);
    let joints: Vec<serde_json::Value> = scene
        .linkage
        .links()
        .iter()
        .enumerate()
        .filter(|(_, l)| !matches!(l.dof, Dof::Fixed))
        .map(|(i, l)| {
            let q = scene.linkage.local_rotation(&last, i);
            let mut j = serde_json::json!({
                "name": l.name,
                "rotation": q.to_array(),
            });
            if let Dof::Hinge { .. } = l.dof {
                j["angle_degrees"] = serde_json::json!(last.angles[i].to_degrees());
            }
            j
        })
        .collect();
    let effectors: Vec<serde_json::Value> = scene
        .effectors
        .iter()
        .map(|e| {
            let (p, r) = e.error(&frames);
            serde_json::json!({
                "joint": scene.linkage.links()[e.link].name,
                "position": e.frame(&frames).position.to_array(),
                "target": e.target.position().to_array(),
                "position_error": p,
                "rotation_error": r,
            })
        })
        .collect();
    let r = &reach.report;
    serde_json::json!({
        "solver": format!("{:?}", scene.solver).to_lowercase(),
        "reached": r.reached,
        "position_error": r.position_error,
        "rotation_error": r.rotation_error,
        "iterations": r.iterations,
        "restarts": r.restarts,
        "frames": reach.poses.len(),
        "limit_violation": scene.linkage.limit_violation(&last),
        "joints": joints,
        "effectors": effectors,
    })
}

/// A cup standing at `at` (its rim a little above): a lathe of an open
/// beaker, radius `size`.
pub(crate) fn cup(at: Vec3, size: f32) -> Result<Mesh, String> {
    let r = f64::from(size);
    let pts = vec![
        DVec2::new(-1.1 * r, 0.0),
        DVec2::new(-1.1 * r, 0.75 * r),
        DVec2::new(-0.2 * r, 0.8 * r),
        DVec2::new(1.2 * r, 1.0 * r),
        DVec2::new(1.25 * r, 0.9 * r),
    ];
    let base = at.as_dvec3() - DVec3::Y * 1.1 * r;
    let lathe = Lathe::new(Profile::polyline(pts), LatheOptions::DEFAULT.with_axis(base, DVec3::Y))
        .map_err(|e| e.to_string())?;
    let mut mesh = Mesh::new();
    lathe.tessellate(&TessellationOptions::uniform(32, 8), &mut mesh).map_err(|e| e.to_string())?;
    Ok(mesh.to_triangle_list())
}

/// The scene's character with the reach as its one clip.
pub(crate) fn character(
    scene: &IkScene,
    reach: &IkSolution,
    name: &str,
    source: &Path,
) -> Result<Character, CliError> {
    let clip = Clip::from_poses(name, &scene.skeleton, &reach.times, &reach.poses)
        .map_err(rig_error(source))?;
    Ok(Character {
        name: name.to_owned(),
        skeleton: scene.skeleton.clone(),
        mesh: scene.mesh.clone(),
        weights: scene.weights.clone(),
        clips: vec![clip],
        root_motion: vec![None],
    })
}

/// One cup per effector target, sized to the body.
pub(crate) fn cups(scene: &IkScene, source: &Path) -> Result<Vec<Mesh>, CliError> {
    let size = scene.mesh.bounds().map_or(1.0, |b| b.size().max_element());
    scene
        .effectors
        .iter()
        .map(|e| {
            cup(e.target.position().as_vec3(), 0.025 * size.max(0.5)).map_err(|message| {
                CliError::Rig { path: source.to_owned(), message: format!("cup: {message}") }
            })
        })
        .collect()
}

/// The glTF scene: the skinned body with the reach, and the cups.
///
/// # Errors
/// [`CliError::Rig`] when the skin binding refuses the clip.
pub(crate) fn gltf_scene(c: &Character, cups: &[Mesh], source: &Path) -> Result<Scene, CliError> {
    let mut s = anim_cmd::scene(c, source)?;
    let material = Material {
        name: "cup".into(),
        base_color: [CUP_COLOR[0], CUP_COLOR[1], CUP_COLOR[2], 1.0],
        ..Material::default()
    };
    for (k, m) in cups.iter().enumerate() {
        s = s.with_node(Node::new(format!("cup {k}"), m.clone()).with_material(material.clone()));
    }
    Ok(s)
}

/// A film strip of the reach: `n` poses side by side, each with its cups.
///
/// # Errors
/// As [`anim_cmd::posed`].
pub(crate) fn film_strip(
    c: &Character,
    cups: &[Mesh],
    n: usize,
    source: &Path,
) -> Result<render::Image, CliError> {
    let clip = &c.clips[0];
    let rest = c.mesh.bounds().map_or(Vec3::ONE, |b| b.size());
    let spacing = 1.1 * rest.x.max(rest.z).max(0.45 * rest.y);
    let mut meshes = Vec::with_capacity(2 * n);
    let mut colors = Vec::with_capacity(2 * n);
    for k in 0..n {
        let t = clip.duration() * k as f32 / (n - 1).max(1) as f32;
        let shift = Vec3::new(spacing * k as f32, 0.0, 0.0);
        let mut m = anim_cmd::posed(c, clip, t, Skinning::Dqs, source)?;
        for p in &mut m.positions {
            *p += shift;
        }
        meshes.push(m);
        colors.push(anim_cmd::BODY_COLOR);
        for cup in cups {
            let mut m = cup.clone();
            for p in &mut m.positions {
                *p += shift;
            }
            meshes.push(m);
            colors.push(CUP_COLOR);
        }
    }
    let parts: Vec<Part<'_>> =
        meshes.iter().zip(&colors).map(|(m, &color)| Part { mesh: m, color }).collect();
    let opts = RenderOptions { width: 1200, height: 500, ..RenderOptions::default() };
    Ok(render::render(&parts, &opts))
}

/// `armature ik`.
///
/// # Errors
/// A bad scene file, an unwritable output.
pub(crate) fn run(args: &IkArgs) -> Result<(), CliError> {
    let ext = match &args.out {
        Some(out) => {
            let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
            if ext != "json" {
                let ext = export::format_of(out)?;
                if ext != "glb" && ext != "gltf" {
                    return Err(CliError::Usage {
                        option: "--out".into(),
                        message: format!(
                            "{}: an IK solution is written as .json, or baked as .glb or .gltf",
                            out.display()
                        ),
                    });
                }
                export::check_neighbours(std::slice::from_ref(out), args.force)?;
            }
            ext
        }
        None => String::new(),
    };
    let (scene, source, name) = load(args.scene.as_deref())?;
    let reach = scene.solve().map_err(rig_error(&source))?;
    let json = solution_json(&scene, &reach);
    let text = serde_json::to_string_pretty(&json).map_err(|e| CliError::Rig {
        path: source.clone(),
        message: format!("cannot write the solution as JSON: {e}"),
    })?;
    let r = &reach.report;
    let summary = format!(
        "{}: {} solver, {} frames, {} (position error {:.3e} m, rotation error {:.3e} rad, {} iterations, {} restarts)",
        name,
        json["solver"].as_str().unwrap_or("?"),
        reach.poses.len(),
        if r.reached { "reached" } else { "NOT reached" },
        r.position_error,
        r.rotation_error,
        r.iterations,
        r.restarts,
    );
    let needs_character = ext == "glb" || ext == "gltf" || args.png.is_some();
    let character =
        if needs_character { Some(character(&scene, &reach, &name, &source)?) } else { None };
    let cup_meshes = if needs_character { cups(&scene, &source)? } else { Vec::new() };
    match (&args.out, ext.as_str()) {
        (None, _) => println!("{text}"),
        (Some(out), "json") => {
            export::write_file(out, format!("{text}\n").as_bytes())?;
            println!("{}", out.display());
        }
        (Some(out), _) => {
            let c = character.as_ref().ok_or_else(|| CliError::Usage {
                option: "--out".into(),
                message: "no character to bake".into(),
            })?;
            let files = export::save_scene(out, &gltf_scene(c, &cup_meshes, &source)?, args.force)?;
            for (path, bytes) in &files {
                println!("{}: {bytes} bytes", path.display());
            }
        }
    }
    if let (Some(png), Some(c)) = (&args.png, &character) {
        film_strip(c, &cup_meshes, args.poses as usize, &source)?
            .save_png(png)
            .map_err(|source| CliError::Write { what: png.display().to_string(), source })?;
        println!("{}", png.display());
    }
    eprintln!("{summary}");
    Ok(())
}
