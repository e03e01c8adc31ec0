//! The `armature` command: curve and surface descriptions in; evaluations and pictures out.
//!
//! ```text
//! armature eval FILE.json|FILE.toml   evaluate a curve or surface at parameters, JSON to stdout
//! armature mesh SCENE -o OUT.glb      tessellate a scene file (--tolerance T | --segments U,V, --lod N, --png P,
//!                                     --force to replace an existing .bin beside a .gltf)
//! armature info SCENE                 storage report: description bytes against mesh bytes per level
//! armature info MODEL                 a mesh file (.glb, .gltf, .obj, .stl): meshes, vertices, triangles, bounds
//! armature sim FILE -o OUT.glb       bake a cloth, skin, rope or hair description into an animated mesh
//!                                     (--seconds S, --fps F, --png P, --report R.json)
//! armature anim [CHAR] -o OUT.glb   build a skinned character and its clips (--bvh F, --png P, --bvh-out B)
//! armature ik [SCENE] [-o OUT]        solve an IK scene: joint rotations as JSON, or the reach baked to .glb
//! armature gallery [-o DIR]           write the gallery: curve SVGs, surface meshes and PNG pictures,
//!                                     and glTF/OBJ/STL models of tessellated surfaces (DIR/models)
//! ```
//!
//! Exit codes: 0 on success, 2 for invalid input (unreadable or malformed
//! file, invalid curve or surface, parameter outside the domain, bad command line), 1 when
//! output cannot be written. Errors go to stderr as one line naming the file,
//! the field path and the offending value.
//!
//! Every input is bounded by `armature::limits::Limits`: files are read
//! only when they are regular files of at most 1 GiB, scene and eval files
//! nest arrays and tables at most 128 deep, and mesh files decode at most
//! 1 GiB of vertex and index data; a glTF file's buffers are read from its
//! own folder only. Outputs are written to a temporary file renamed over
//! the name, so a symbolic link at an output name is replaced, not followed.

mod anim_cmd;
mod error;
mod eval;
mod export;
mod gallery;
mod gallery_anim;
mod gallery_ik;
mod gallery_ragdoll;
mod gallery_sim;
mod gallery_surfaces;
mod gallery_water;
mod ik_cmd;
mod inspect;
mod mesh_cmd;
mod models;
mod nesting;
mod progress;
mod render;
mod scene;
mod sim_cmd;
mod sim_ragdoll;
mod sim_water;

/// The SVG plot builder, shared with the studio.
use armature_plot::plot;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Real-time 3-D modeling techniques, from the command line.
#[derive(Debug, Parser)]
#[command(name = "armature", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate a curve or a surface at parameters.
    ///
    /// The input file (`.json` or `.toml`) holds either `{"curve": DESCRIPTION,
    /// "params": [u0, u1, ...]}` or `{"surface": DESCRIPTION, "params": [[u0, v0],
    /// ...]}`; every parameter must lie in the domain. For a curve it prints
    /// `{"points": [...], "d1": [...]}`: the points C(u) and first derivatives
    /// C'(u), each as `[x, y, z]` for a 3-D curve and `[x, y]` for a 2-D one.
    /// For a surface it prints `{"points": [...], "du": [...], "dv": [...],
    /// "normals": [...]}`: S(u, v), the partials and the unit normal. Numbers
    /// are in full (round-trip) precision.
    ///
    /// Curve kinds (the `kind` field): `nurbs` (the default: `degree`, `knots`,
    /// `control_points`, optional `weights`), `bezier`, `catmull_rom`, `circle`,
    /// `arc`, `ellipse`. Surface kinds: `nurbs` (the default: `degree_u`,
    /// `degree_v`, `knots_u`, `knots_v`, `control_points[i][j]` with i along u,
    /// optional `weights[i][j]`), `sphere`, `torus`, `cylinder`, `cone`, `frustum`,
    /// `revolution`, `extrusion`, `ruled`, `loft`, `bezier_grid`,
    /// `catmull_rom_grid`, `bspline_grid`, `lathe`, `track`, `heightmap`. The formats are documented in the
    /// library's `armature::desc`. Invalid input exits with code 2 and one line
    /// on stderr naming the field and value.
    Eval {
        /// The input file; its extension (`.json` or `.toml`) selects the format.
        file: PathBuf,
    },
    /// Tessellate a scene file and write the mesh, its levels of detail and a picture.
    ///
    /// SCENE (`.json` or `.toml`) is a surface description (`{"kind": "sphere", …}`),
    /// an `armature eval` file `{"surface": …}` (its `params` are ignored), or
    /// `{"surfaces": [{"name": …, "surface": …, "tolerance"|"segments": …}, …]}`.
    /// The output format follows OUT's extension (`.glb`, `.gltf` + `.bin`,
    /// `.obj`, `.stl`), written by `armature::io`: one node per surface. With
    /// `--lod N`, level k (coarser by 4^k in tolerance, 2^k in cells per
    /// direction) goes to `OUT.lodK.EXT` (the bytes of OUT kept as given). A
    /// `.gltf` file's buffer goes to the same name with the extension `.bin`,
    /// reported on stdout; as the command line does not name that file, an
    /// existing one is refused (exit 2) unless `--force`. Every file is
    /// replaced whole (a symbolic link at the name is replaced, not followed).
    /// Invalid input exits with code 2 and names the field.
    Mesh {
        /// The scene file.
        scene: PathBuf,
        /// The mesh file to write; its extension picks the format.
        #[arg(short = 'o', long = "out", value_name = "OUT")]
        out: PathBuf,
        #[command(flatten)]
        resolution: mesh_cmd::ResolutionArgs,
        /// Levels of detail to write (level 0 is the finest).
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=12))]
        lod: u32,
        /// Also render level 0 to this PNG picture (800 × 600).
        #[arg(long, value_name = "PNG")]
        png: Option<PathBuf>,
        /// Replace existing files that OUT brings with it (a `.gltf`'s `.bin`).
        #[arg(long)]
        force: bool,
    },
    /// Storage report of a scene file, or what a mesh file holds.
    ///
    /// For a scene file (`.json`, `.toml`): the description's size as given
    /// and as minified JSON, then for each level of detail its vertices,
    /// triangles, mesh bytes (32 per vertex: position, normal and uv as f32;
    /// 4 per index), measured error bound and the ratio of mesh to
    /// (minified) description bytes.
    ///
    /// For a mesh file (`.glb`, `.gltf`, `.obj`, `.stl`), read by
    /// `armature::io::load`: the format, and per mesh (a glTF primitive
    /// instance, an OBJ object, an STL solid) its vertices, triangles and
    /// bounding box, with the totals. `--tolerance`, `--segments` and `--lod`
    /// do not apply. A malformed or hostile file (a buffer URI outside the
    /// model's folder, more than 1 GiB of decoded data, …) exits with code 2
    /// and the loader's message.
    Info {
        /// The scene file (as for `armature mesh`) or mesh file.
        scene: PathBuf,
        #[command(flatten)]
        resolution: mesh_cmd::ResolutionArgs,
        /// Levels of detail to report.
        #[arg(long, value_name = "N", default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=12))]
        lod: u32,
        /// Print the report as one line of JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Bake a simulation description into an animated mesh file.
    ///
    /// FILE (`.json` or `.toml`) describes one simulation: `kind` = `cloth`
    /// (a surface or rectangle, grid, fabric, mass, pins, tethers), `skin`,
    /// `rope` (a curve or endpoints, links, pins) or `hair` (a surface and
    /// roots, length, segments), with gravity, solver settings, thickness,
    /// colliders (plane, sphere, capsule, lathe, mesh), friction, wind,
    /// drags over time and self-collision; the format is documented in the
    /// library's `armature::desc::sim`. Or `kind` = `water` with a `model`:
    /// `ripples` (the height-field wave equation with pebbles, rain and
    /// moving bodies), `harmonic` (per-vertex oscillation, from a PNG map),
    /// `waves` (parallel and circular), `gerstner`, `ocean` (the FFT ocean,
    /// a storm building) or `shallow` (shallow water over a bed: dam breaks,
    /// beaches), documented in `armature::desc::water`. The simulation is stepped once per
    /// frame of 1/F s (the solver's substeps inside) for round(S·F) + 1
    /// frames, frame 0 the initial state. A `.glb` or `.gltf` OUT holds
    /// the frames as morph targets and a weights animation (cloth and skin
    /// as their lattice triangles, rope and hair as a six-sided tube per
    /// strand), with sphere colliders as still meshes; `.obj` and `.stl`
    /// get the last frame. Inputs are bounded before any work: frames at
    /// most max_morph_frames (4096), particles × substeps per frame ×
    /// frames at most 2^30. A bad file exits with code 2 naming the field.
    Sim(sim_cmd::SimArgs),
    /// Build a skinned character and its clips, and export them.
    ///
    /// Without CHARACTER or --bvh: the built-in humanoid (26 joints, a body
    /// of lathes bound to them) with walk, run, jump, fall-over and a jog
    /// blended from the walk and the run. CHARACTER (`.json` or `.toml`)
    /// describes the body's resolution and the clips (the format is
    /// documented in the library's `armature::desc::anim`); --bvh imports a
    /// BVH motion-capture file instead (its skeleton, a stick body along
    /// its bones, its motion). A `.glb` or `.gltf` OUT holds the skinned
    /// mesh, its joints, inverse bind matrices and one animation per clip
    /// (three.js and Blender play them); `.obj` and `.stl` get the rest
    /// pose. --png draws a film strip of a clip, --bvh-out writes it as
    /// BVH. A bad file exits with code 2 naming the field, joint or line.
    Anim(anim_cmd::AnimArgs),
    /// Solve an inverse-kinematics scene: print the joint rotations as
    /// JSON, or bake the reach to an animated mesh.
    ///
    /// Without SCENE: the built-in humanoid reaches for a cup with its
    /// right hand. SCENE (`.json` or `.toml`, documented in the library's
    /// `armature::desc::ik`) names the model (the humanoid, or a chain of
    /// bones with hinge, ball or fixed joints and their limits), the end
    /// effectors with position or position-and-orientation targets, the
    /// solver (dls, ccd, fabrik, or approach — Chapter 21's IKapproach)
    /// and the number of frames of the reach: each effector's target moves
    /// from where it starts along a straight line, each frame solved from
    /// the last. The solution (joint rotations, hinge angles, the report:
    /// reached or not, remaining errors, iterations) goes to stdout or to a
    /// `.json` OUT; a `.glb` or `.gltf` OUT holds the skinned body with the
    /// reach as a clip and a cup at each target. An unreachable target is
    /// reported, not an error; a bad file exits with code 2 naming the
    /// field.
    Ik(ik_cmd::IkArgs),
    /// Write the gallery: an SVG plot and JSON description of every curve
    /// technique, a `.glb`, PNG picture and scene file of every surface
    /// technique, the simulations of examples/sim (an animated `.glb`, a PNG
    /// of the last frame, the description; an SVG plot of the drape's
    /// stretch and energy), glTF/OBJ/STL models under `models/`, and an index.html
    /// showing them all.
    Gallery {
        /// Output directory (created if missing).
        #[arg(short = 'o', long = "out", default_value = "gallery")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Eval { file } => eval::run(&file),
        Command::Mesh { scene, out, resolution, lod, png, force } => {
            mesh_cmd::run_mesh(&scene, &out, resolution, lod as usize, png.as_deref(), force)
        }
        Command::Info { scene, json, .. } if inspect::is_model(&scene) => {
            inspect::run(&scene, json)
        }
        Command::Info { scene, resolution, lod, json } => {
            mesh_cmd::run_info(&scene, resolution, lod as usize, json)
        }
        Command::Sim(args) => sim_cmd::run(&args),
        Command::Anim(args) => anim_cmd::run(&args),
        Command::Ik(args) => ik_cmd::run(&args),
        Command::Gallery { out } => gallery::run(&out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("armature: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
