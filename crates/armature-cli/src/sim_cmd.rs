//! `armature sim FILE -o OUT --seconds S --fps F [--png P] [--report R]`:
//! bake a simulation description ([`armature::desc::sim`]) into an animated
//! mesh file.
//!
//! The simulation is stepped once per frame (`1/F` s; the solver's
//! substeps inside), and every frame is written into one mesh of fixed
//! topology ([`Simulation::write_mesh`]: the lattice triangles of a cloth
//! or skin, a six-sided open tube per rope or hair strand) and recorded in
//! a [`MorphAnimation`]: `round(S·F) + 1` frames at `k/F` s, frame 0 the
//! state the file describes. `.glb` and `.gltf` files hold the animation
//! (morph targets and a weights clip); `.obj` and `.stl` have no animation
//! and get the last frame. Sphere colliders are written beside it as still
//! meshes (other collider shapes are not drawn, nor colliders that move
//! with a `motion`), and so is the surface hair grows from, animated with
//! its motion.
//!
//! The work is bounded before anything is simulated: at most
//! [`Limits::max_morph_frames`] frames, their vertex data within
//! [`Limits::max_decoded_bytes`], and `particles × substeps per frame ×
//! frames` at most [`WORK_BUDGET`].

use crate::error::CliError;
use crate::export::{self, Named};
use crate::render::{self, Part, RenderOptions};
use armature::desc::{SimDescription, Simulation};
use armature::io::MorphAnimation;
use armature::limits::{LimitError, Limits};
use armature::mesh::{tessellate, Mesh, TessellationOptions};
use armature::sim::collider::Shape;
use armature::sim::MAX_TIME_STEP;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The most particle-substeps (`particles × substeps per frame × frames`)
/// one `armature sim` run may take: 2³⁰, about a minute of one core
/// (a 64 × 64 cloth at 16 substeps runs about 16 000 frames).
pub(crate) const WORK_BUDGET: u64 = 1 << 30;

/// The highest frame rate `armature sim` takes (frames per second).
pub(crate) const MAX_FPS: f64 = 1000.0;

/// The colour of the simulated mesh and of the colliders drawn beside it.
const BODY_COLOR: [f32; 3] = [0.80, 0.25, 0.22];
const COLLIDER_COLOR: [f32; 3] = [0.62, 0.64, 0.68];

/// The command's arguments.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct SimArgs {
    /// The simulation description (`.json` or `.toml`).
    pub file: PathBuf,
    /// The animated mesh to write: `.glb`, `.gltf` (+ `.bin`), or `.obj` /
    /// `.stl` (the last frame).
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    pub out: PathBuf,
    /// Seconds to simulate (positive).
    #[arg(long, value_name = "S", default_value_t = 3.0, allow_negative_numbers = true)]
    pub seconds: f64,
    /// Frames per second (4 to 1000: a frame is one solver step of at most 0.25 s).
    #[arg(long, value_name = "F", default_value_t = 30.0, allow_negative_numbers = true)]
    pub fps: f64,
    /// Also render the last frame to this PNG picture (800 × 600).
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
    /// Also write per-frame figures (stretch, energy, substeps, contacts,
    /// drag force) to this JSON file.
    #[arg(long, value_name = "JSON")]
    pub report: Option<PathBuf>,
    /// Replace an existing `.bin` beside a `.gltf` OUT.
    #[arg(long)]
    pub force: bool,
}

/// Per-frame figures, one entry per frame (frame 0 the initial state).
#[derive(Debug, Default, Serialize)]
pub(crate) struct Report {
    /// The description's kind.
    pub kind: &'static str,
    /// Particles simulated.
    pub particles: usize,
    /// Frames per second.
    pub fps: f64,
    /// Frame times (s).
    pub time: Vec<f64>,
    /// Largest `length / rest − 1` of the warp and weft (or links).
    pub peak_stretch: Vec<f32>,
    /// Largest `length / rest − 1` of the bias braces (`null` for rope and hair).
    pub peak_bias_stretch: Vec<Option<f32>>,
    /// Kinetic energy (J).
    pub kinetic: Vec<f64>,
    /// Gravitational potential energy (J, zero at the origin).
    pub potential: Vec<f64>,
    /// Elastic energy of the compliant constraints (J).
    pub elastic: Vec<f64>,
    /// Their sum (J).
    pub total: Vec<f64>,
    /// Solver substeps of the frame's step.
    pub substeps: Vec<u32>,
    /// Particle–collider contacts over the frame's substeps.
    pub contacts: Vec<usize>,
    /// The largest drag force of the frame (N).
    pub drag_force: Vec<f32>,
}

impl Report {
    fn push(&mut self, r: &armature::desc::sim::FrameReport) {
        self.time.push(r.time);
        self.peak_stretch.push(r.peak_stretch);
        self.peak_bias_stretch.push(r.peak_bias_stretch);
        self.kinetic.push(r.energy.kinetic);
        self.potential.push(r.energy.gravitational);
        self.elastic.push(r.energy.elastic);
        self.total.push(r.energy.total());
        self.substeps.push(r.substeps);
        self.contacts.push(r.contacts);
        self.drag_force.push(r.drag_force);
    }
}

/// A baked simulation: the mesh (frame 0), its animation, the last frame,
/// the colliders drawn, and the report.
#[derive(Debug)]
pub(crate) struct Baked {
    /// Frame 0.
    pub first: Mesh,
    /// The last frame.
    pub last: Mesh,
    /// Every frame.
    pub animation: MorphAnimation,
    /// Still meshes of the sphere colliders (none when they move).
    pub colliders: Vec<Mesh>,
    /// The surface hair grows from: frame 0, the last frame and its frames.
    pub surface: Option<(Mesh, Mesh, MorphAnimation)>,
    /// Per-frame figures.
    pub report: Report,
}

fn usage(option: &str, message: String) -> CliError {
    CliError::Usage { option: option.to_owned(), message }
}

/// The frame count `round(seconds · fps) + 1`, checked.
///
/// # Errors
/// [`CliError::Usage`] naming `--seconds` or `--fps`.
pub(crate) fn frames(seconds: f64, fps: f64) -> Result<usize, CliError> {
    if !(fps.is_finite() && fps >= 1.0 / f64::from(MAX_TIME_STEP) && fps <= MAX_FPS) {
        return Err(usage(
            "--fps",
            format!("must be between 4 and {MAX_FPS} frames per second, got {fps:?}"),
        ));
    }
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(usage("--seconds", format!("must be positive and finite, got {seconds:?}")));
    }
    let max = Limits::current().max_morph_frames;
    let steps = (seconds * fps).round();
    if steps < 1.0 {
        return Err(usage(
            "--seconds",
            format!("{seconds} s at {fps} frames per second is no frame; give at least 1/fps"),
        ));
    }
    if steps + 1.0 > max as f64 {
        return Err(usage(
            "--seconds",
            format!("{seconds} s at {fps} frames per second is {} frames, above max_morph_frames = {max}", steps + 1.0),
        ));
    }
    Ok(steps as usize + 1)
}

/// Bake `sim` for `frames` frames at `fps`, refusing work beyond the
/// budgets first; `tick` is called after every frame.
///
/// # Errors
/// [`CliError::Limit`] for the budgets, [`CliError::Sim`] when a step fails.
pub(crate) fn bake(
    path: &Path,
    name: &str,
    mut sim: Simulation,
    frames: usize,
    fps: f64,
    tick: &mut dyn FnMut(),
) -> Result<Baked, CliError> {
    let dt = (1.0 / fps) as f32;
    let step_error =
        |e: armature::SimError| CliError::Sim { path: path.to_owned(), message: e.to_string() };
    let substeps = sim.substeps_for(dt).map_err(step_error)?;
    let limit = |source: LimitError| CliError::Limit { path: path.to_owned(), source };
    let work = (sim.particle_count() as u64)
        .saturating_mul(u64::from(substeps))
        .saturating_mul(frames as u64 - 1);
    Limits::check(
        "armature sim's work budget",
        "particles × substeps per frame × frames",
        work,
        WORK_BUDGET,
    )
    .map_err(limit)?;
    let mut mesh = Mesh::new();
    sim.write_mesh(&mut mesh);
    let bytes_per_frame = (mesh.vertex_count() as u64).saturating_mul(24);
    let limits = Limits::current();
    Limits::check(
        "max_decoded_bytes",
        "bytes of frames (frames × vertices × 24)",
        bytes_per_frame.saturating_mul(frames as u64),
        limits.max_decoded_bytes,
    )
    .map_err(limit)?;
    let first = mesh.clone();
    let mut animation = MorphAnimation::new(name);
    animation.push_frame(0.0, &mesh);
    let mut surface = root_surface(&sim).map(|m| {
        let mut a = MorphAnimation::new(name);
        a.push_frame(0.0, &m);
        (m.clone(), m, a)
    });
    let mut report = Report {
        kind: sim.kind().name(),
        particles: sim.particle_count(),
        fps,
        ..Report::default()
    };
    report.push(&sim.report());
    for k in 1..frames {
        let r = sim.step(dt).map_err(step_error)?;
        report.push(&r);
        sim.write_mesh(&mut mesh);
        if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
            return Err(CliError::Sim {
                path: path.to_owned(),
                message: format!("vertex {i} is not finite at frame {k}"),
            });
        }
        let time = (k as f64 / fps) as f32;
        animation.push_frame(time, &mesh);
        if let (Some((first, last, a)), Some((_, offset))) = (&mut surface, sim.root_surface()) {
            for (p, q) in last.positions.iter_mut().zip(&first.positions) {
                *p = *q + offset;
            }
            a.push_frame(time, last);
        }
        tick();
    }
    let colliders = if sim.has_motion() { Vec::new() } else { collider_meshes(&sim) };
    Ok(Baked { first, last: mesh, animation, colliders, surface, report })
}

/// The hair's root surface, tessellated where it starts.
fn root_surface(sim: &Simulation) -> Option<Mesh> {
    let (surface, offset) = sim.root_surface()?;
    let mut mesh = Mesh::new();
    tessellate(surface.as_dyn(), &TessellationOptions::uniform(48, 24), &mut mesh).ok()?;
    for p in &mut mesh.positions {
        *p += offset;
    }
    Some(mesh)
}

/// Still meshes of the sphere colliders.
fn collider_meshes(sim: &Simulation) -> Vec<Mesh> {
    let mut out = Vec::new();
    for c in sim.colliders() {
        let Shape::Sphere { center, radius } = c.shape() else { continue };
        let center = c.transform().transform_point(*center).as_dvec3();
        let Ok(ball) = armature::surface::sphere(center, glam::DVec3::Y, f64::from(*radius)) else {
            continue;
        };
        let mut mesh = Mesh::new();
        if tessellate(&ball, &TessellationOptions::uniform(48, 24), &mut mesh).is_ok() {
            out.push(mesh);
        }
    }
    out
}

/// Load and build a description.
///
/// # Errors
/// [`CliError::Parse`] for the shape, [`CliError::SimFile`] for a field out of range.
pub(crate) fn load(path: &Path) -> Result<Simulation, CliError> {
    let d: SimDescription = crate::eval::load(path)?;
    d.build()
        .map_err(|source| CliError::SimFile { path: path.to_owned(), source: Box::new(source) })
}

/// The scene of a baked simulation: the animated body and the colliders.
pub(crate) fn scene(name: &str, baked: &Baked, animated: bool) -> armature::io::Scene {
    let collider_names: Vec<String> =
        (0..baked.colliders.len()).map(|k| format!("collider-{k}")).collect();
    let surface_name = format!("{name}-surface");
    let body = if animated { &baked.first } else { &baked.last };
    let mut named = vec![Named { name, mesh: body, color: BODY_COLOR }];
    named.extend(baked.colliders.iter().zip(&collider_names).map(|(m, n)| Named {
        name: n,
        mesh: m,
        color: COLLIDER_COLOR,
    }));
    if let Some((first, last, _)) = &baked.surface {
        let mesh = if animated { first } else { last };
        named.push(Named { name: &surface_name, mesh, color: COLLIDER_COLOR });
    }
    let mut scene = export::scene(&named);
    if animated && baked.animation.frame_count() > 1 {
        let node = scene.nodes.remove(0).with_morph_animation(baked.animation.clone());
        scene.nodes.insert(0, node);
        if let Some((_, _, a)) = &baked.surface {
            let node = scene.nodes.pop().map(|n| n.with_morph_animation(a.clone()));
            scene.nodes.extend(node);
        }
    }
    scene
}

/// Render the last frame (and the sphere colliders).
pub(crate) fn picture(baked: &Baked) -> render::Image {
    let mut parts = vec![Part { mesh: &baked.last, color: BODY_COLOR }];
    parts.extend(baked.colliders.iter().map(|m| Part { mesh: m, color: COLLIDER_COLOR }));
    parts.extend(baked.surface.iter().map(|(_, m, _)| Part { mesh: m, color: COLLIDER_COLOR }));
    render::render(&parts, &RenderOptions::default())
}

/// `armature sim`.
pub(crate) fn run(args: &SimArgs) -> Result<(), CliError> {
    let frames = frames(args.seconds, args.fps)?;
    let ext = export::format_of(&args.out)?;
    export::check_neighbours(std::slice::from_ref(&args.out), args.force)?;
    match crate::sim_water::kind_of(&args.file)?.as_deref() {
        Some("water") => return crate::sim_water::run(args, frames, &ext),
        Some("ragdoll") => return crate::sim_ragdoll::run(args, frames, &ext),
        _ => {}
    }
    let sim = load(&args.file)?;
    let name = args.file.file_stem().and_then(|s| s.to_str()).unwrap_or("simulation").to_owned();
    let bar = crate::progress::bar(frames as u64 - 1, "simulating");
    bar.set_message(name.clone());
    let baked = bake(&args.file, &name, sim, frames, args.fps, &mut || bar.inc(1));
    bar.finish_and_clear();
    let baked = baked?;
    let animated = ext == "glb" || ext == "gltf";
    let files = export::save_scene(&args.out, &scene(&name, &baked, animated), args.force)?;
    let (v, t) = (baked.last.vertex_count(), baked.last.triangle_count());
    for (path, bytes) in &files {
        println!("{}: {bytes} bytes", path.display());
    }
    println!(
        "{}: {} {}, {} particles, {frames} frames at {} fps, {v} vertices, {t} triangles{}",
        args.out.display(),
        baked.report.kind,
        name,
        baked.report.particles,
        args.fps,
        if animated { "" } else { " (the last frame: no animation in this format)" }
    );
    write_extras(args, || picture(&baked), &baked.report)
}

/// The optional outputs of `armature sim`, cloth or water: `--png` (the
/// picture `render` makes) and `--report` (`report` as one line of JSON).
///
/// # Errors
/// [`CliError::Write`] when a file cannot be written.
pub(crate) fn write_extras(
    args: &SimArgs,
    render: impl FnOnce() -> render::Image,
    report: &impl Serialize,
) -> Result<(), CliError> {
    if let Some(png) = &args.png {
        render()
            .save_png(png)
            .map_err(|source| CliError::Write { what: png.display().to_string(), source })?;
        println!("{}", png.display());
    }
    if let Some(path) = &args.report {
        let json = serde_json::to_string(report)
            .map_err(|e| CliError::Write { what: path.display().to_string(), source: e.into() })?;
        export::write_file(path, (json + "\n").as_bytes())?;
        println!("{}", path.display());
    }
    Ok(())
}
