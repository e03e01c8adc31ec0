//! `armature anim [CHARACTER] -o OUT [--bvh FILE] [--png P] [--bvh-out B]`:
//! build a skinned character and its clips, and export them.
//!
//! Without `--bvh` the character is the built-in humanoid with a body of
//! lathes, described by CHARACTER ([`armature::desc::anim`], `.json` or
//! `.toml`) or, without one, by the defaults: walk, run, jump, fall over
//! and a jog blended from the walk and the run. With `--bvh` it is the
//! motion-capture file's skeleton, a stick body of lathes along its bones
//! and the file's motion. A `.glb` or `.gltf` OUT holds the skinned mesh,
//! its joints, inverse bind matrices and one animation per clip; `.obj`
//! and `.stl` get the rest pose. `--png` draws a film strip of a clip
//! (skinned on the CPU, linear blend or dual quaternion), `--bvh-out`
//! writes a clip as BVH.

use crate::error::CliError;
use crate::export;
use crate::render::{self, Part, RenderOptions};
use armature::anim::{
    humanoid, parse_bvh, skin_dqs, skin_lbs, skinning_palette, write_bvh, Clip, RootMotion,
    Skeleton, SkinWeights, Wrap,
};
use armature::desc::CharacterDescription;
use armature::io::{Material, Node, Scene, SkinBinding};
use armature::mesh::Mesh;
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The body's colour.
pub(crate) const BODY_COLOR: [f32; 3] = [0.30, 0.52, 0.78];

/// How the film strip is skinned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Skinning {
    /// Linear blend skinning.
    Lbs,
    /// Dual-quaternion skinning (Kavan et al. 2008).
    Dqs,
}

/// The command's arguments.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct AnimArgs {
    /// A character description (`.json` or `.toml`); the built-in defaults
    /// without one.
    pub character: Option<PathBuf>,
    /// The file to write: `.glb`, `.gltf` (+ `.bin`) with skin and clips,
    /// or `.obj` / `.stl` (the rest pose).
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    pub out: PathBuf,
    /// Import this BVH motion-capture file instead of the humanoid.
    #[arg(long, value_name = "FILE", conflicts_with = "character")]
    pub bvh: Option<PathBuf>,
    /// Also draw a film strip of a clip to this PNG picture.
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
    /// The clip of the film strip and of `--bvh-out` (default: the first).
    #[arg(long, value_name = "NAME")]
    pub clip: Option<String>,
    /// Poses in the film strip (2 to 12).
    #[arg(long, value_name = "N", default_value_t = 6, value_parser = clap::value_parser!(u32).range(2..=12))]
    pub poses: u32,
    /// How the film strip is skinned.
    #[arg(long, value_enum, default_value_t = Skinning::Dqs)]
    pub skinning: Skinning,
    /// Also write the clip as BVH (sampled at 30 frames per second).
    #[arg(long, value_name = "BVH")]
    pub bvh_out: Option<PathBuf>,
    /// Replace an existing `.bin` beside a `.gltf` OUT.
    #[arg(long)]
    pub force: bool,
}

/// A built character.
pub(crate) struct Character {
    /// Its name (the file stem, or `humanoid`).
    pub name: String,
    /// The skeleton.
    pub skeleton: Skeleton,
    /// The body in the rest pose.
    pub mesh: Mesh,
    /// Its skin weights.
    pub weights: SkinWeights,
    /// The clips.
    pub clips: Vec<Clip>,
    /// Root motion taken out per clip.
    pub root_motion: Vec<Option<RootMotion>>,
}

pub(crate) fn rig_error(path: &Path) -> impl Fn(armature::RigError) -> CliError + '_ {
    move |e| CliError::Rig { path: path.to_owned(), message: e.to_string() }
}

/// The character of `args`: the BVH file's, the description's, or the
/// built-in defaults.
///
/// # Errors
/// [`CliError::Parse`] / [`CliError::SimFile`] for a bad description,
/// [`CliError::Rig`] for a bad BVH file.
pub(crate) fn character(args: &AnimArgs) -> Result<Character, CliError> {
    if let Some(path) = &args.bvh {
        return bvh_character(path);
    }
    let (name, desc) = match &args.character {
        Some(path) => {
            let desc: CharacterDescription = crate::eval::load(path)?;
            let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("character").to_owned();
            (name, desc)
        }
        None => ("humanoid".to_owned(), CharacterDescription::default()),
    };
    let rig = desc.build().map_err(|source| CliError::SimFile {
        path: args.character.clone().unwrap_or_else(|| PathBuf::from("<defaults>")),
        source: Box::new(source),
    })?;
    Ok(Character {
        name,
        skeleton: rig.skeleton,
        mesh: rig.mesh,
        weights: rig.weights,
        clips: rig.clips,
        root_motion: rig.root_motion,
    })
}

/// A BVH file's skeleton, a stick body along its bones, and its motion.
fn bvh_character(path: &Path) -> Result<Character, CliError> {
    let text = crate::eval::read_text(path)?;
    let bad = rig_error(path);
    let bvh = parse_bvh(&text).map_err(&bad)?;
    let rest = bvh.skeleton.rest_matrices();
    let points: Vec<Vec3> = rest.iter().map(|m| m.w_axis.truncate()).collect();
    let size = armature::mesh::Aabb::from_points(&points).map_or(1.0, |b| b.size().max_element());
    let (mesh, weights) =
        humanoid::bone_body(&bvh.skeleton, 12, (0.01 * size).max(1e-4)).map_err(&bad)?;
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("motion").to_owned();
    let mut clip = bvh.clip;
    clip.name.clone_from(&name);
    Ok(Character {
        name,
        skeleton: bvh.skeleton,
        mesh,
        weights,
        clips: vec![clip],
        root_motion: vec![None],
    })
}

/// The scene of a character: one skinned node with its clips.
///
/// # Errors
/// [`CliError::Rig`] when the skin binding refuses a clip.
pub(crate) fn scene(c: &Character, source: &Path) -> Result<Scene, CliError> {
    let bad = rig_error(source);
    let mut binding = SkinBinding::new(c.skeleton.clone(), c.weights.clone()).map_err(&bad)?;
    for clip in &c.clips {
        binding = binding.with_clip(clip.clone()).map_err(&bad)?;
    }
    let material = Material {
        name: "body".into(),
        base_color: [BODY_COLOR[0], BODY_COLOR[1], BODY_COLOR[2], 1.0],
        ..Material::default()
    };
    Ok(Scene::new()
        .with_node(Node::new(&c.name, c.mesh.clone()).with_material(material).with_skin(binding)))
}

/// The mesh skinned into the pose of `clip` at `t`.
///
/// # Errors
/// [`CliError::Rig`] when skinning fails.
pub(crate) fn posed(
    c: &Character,
    clip: &Clip,
    t: f32,
    method: Skinning,
    source: &Path,
) -> Result<Mesh, CliError> {
    let bad = rig_error(source);
    let pose = clip.sample(&c.skeleton, t, Wrap::Clamp);
    let mut palette = Vec::new();
    skinning_palette(&c.skeleton, &pose, &c.skeleton.inverse_bind_matrices(), &mut palette)
        .map_err(&bad)?;
    let mut out = Mesh::default();
    match method {
        Skinning::Lbs => skin_lbs(&c.mesh, &c.weights, &palette, &mut out),
        Skinning::Dqs => skin_dqs(&c.mesh, &c.weights, &palette, &mut out),
    }
    .map_err(&bad)?;
    Ok(out)
}

/// A film strip: `n` poses of `clip` at even times over its duration,
/// side by side along X (each moved back to the origin in X and Z so the
/// root's travel does not overlap them).
///
/// # Errors
/// As [`posed`].
pub(crate) fn film_strip(
    c: &Character,
    clip: &Clip,
    n: usize,
    method: Skinning,
    source: &Path,
) -> Result<render::Image, CliError> {
    let rest = c.mesh.bounds().map_or(Vec3::ONE, |b| b.size());
    let spacing = 1.1 * rest.x.max(rest.z).max(0.3 * rest.y);
    let mut meshes = Vec::with_capacity(n);
    for k in 0..n {
        let t = clip.duration() * k as f32 / (n - 1).max(1) as f32;
        let mut m = posed(c, clip, t, method, source)?;
        let root = clip.sample(&c.skeleton, t, Wrap::Clamp).translations[0];
        let shift = Vec3::new(spacing * k as f32 - root.x, 0.0, -root.z);
        for p in &mut m.positions {
            *p += shift;
        }
        meshes.push(m);
    }
    let parts: Vec<Part<'_>> = meshes.iter().map(|m| Part { mesh: m, color: BODY_COLOR }).collect();
    let opts = RenderOptions { width: 1200, height: 500, ..RenderOptions::default() };
    Ok(render::render(&parts, &opts))
}

fn pick<'a>(c: &'a Character, name: Option<&str>) -> Result<&'a Clip, CliError> {
    match name {
        None => c.clips.first().ok_or_else(|| CliError::Usage {
            option: "--clip".into(),
            message: "the character has no clips".into(),
        }),
        Some(n) => c.clips.iter().find(|k| k.name == n).ok_or_else(|| CliError::Usage {
            option: "--clip".into(),
            message: format!(
                "no clip named {n:?}; the clips are {}",
                c.clips.iter().map(|k| format!("{:?}", k.name)).collect::<Vec<_>>().join(", ")
            ),
        }),
    }
}

/// `armature anim`.
pub(crate) fn run(args: &AnimArgs) -> Result<(), CliError> {
    let ext = export::format_of(&args.out)?;
    export::check_neighbours(std::slice::from_ref(&args.out), args.force)?;
    let c = character(args)?;
    let source = args
        .bvh
        .clone()
        .or_else(|| args.character.clone())
        .unwrap_or_else(|| PathBuf::from("<defaults>"));
    let chosen = pick(&c, args.clip.as_deref())?;
    let scene = scene(&c, &source)?;
    let files = export::save_scene(&args.out, &scene, args.force)?;
    for (path, bytes) in &files {
        println!("{}: {bytes} bytes", path.display());
    }
    let animated = ext == "glb" || ext == "gltf";
    println!(
        "{}: {} with {} joints, {} vertices, {} triangles{}",
        args.out.display(),
        c.name,
        c.skeleton.len(),
        c.mesh.vertex_count(),
        c.mesh.triangle_count(),
        if animated { "" } else { " (the rest pose: no skin or animation in this format)" }
    );
    for (clip, rm) in c.clips.iter().zip(&c.root_motion) {
        let keys: usize = clip
            .tracks()
            .iter()
            .map(|t| {
                t.translation.as_ref().map_or(0, |x| x.times().len())
                    + t.rotation.as_ref().map_or(0, |x| x.times().len())
                    + t.scale.as_ref().map_or(0, |x| x.times().len())
            })
            .sum();
        let motion = match rm {
            Some(r) => format!(
                ", root motion {:.3} m per cycle ({:.2} m/s) taken out",
                r.displacement.length(),
                r.velocity().length()
            ),
            None => String::new(),
        };
        println!(
            "  clip {:?}: {:.3} s, {} tracks, {keys} keys{motion}",
            clip.name,
            clip.duration(),
            clip.tracks().len()
        );
    }
    if let Some(png) = &args.png {
        film_strip(&c, chosen, args.poses as usize, args.skinning, &source)?
            .save_png(png)
            .map_err(|source| CliError::Write { what: png.display().to_string(), source })?;
        println!("{}", png.display());
    }
    if let Some(path) = &args.bvh_out {
        let fps = 30.0f32;
        let frames = (chosen.duration() * fps).round() as usize + 1;
        let text = write_bvh(&c.skeleton, chosen, 1.0 / fps, frames).map_err(rig_error(path))?;
        export::write_file(path, text.as_bytes())?;
        println!("{}: clip {:?}, {frames} frames", path.display(), chosen.name);
    }
    Ok(())
}
