//! Simulation against rapier-cloth-core 0.3.0 (an XPBD cloth crate): the
//! same cloth, grid, mass, gravity and damping in both, each at settings
//! that hold the peak warp/weft stretch to at most 5 %.
//!
//! The cloth is Chapter 21's test piece: a 1 m × 1 m lattice (64 × 64
//! particles in a full run, 16 × 16 in a quick one), horizontal at the
//! start, pinned at the two corners of one edge, falling and swinging under
//! gravity `(0, −9.81, 0)` at 60 frames per second; areal density
//! 0.2 kg/m², velocity damping 1/s in both.
//!
//! * ours: [`Cloth::rectangle`] with [`ClothOptions::DEFAULT`] (cotton,
//!   warp/weft, both bias braces and skip-one bending braces, two tethers
//!   per particle to the pins, 16 substeps of one coloured Gauss–Seidel
//!   iteration each).
//! * rapier-cloth-core: `GridBuilder` + `Cloth` + `Solver::step` with its
//!   default material (inextensible edges, dihedral bending) at 16 substeps
//!   × 8 iterations per frame: at its own default (one substep of 8
//!   iterations) it stretches its threads about 2×, and at one iteration per
//!   substep its row-order Gauss–Seidel diverges (measured: stretch ~190 at
//!   16 × 1); 16 × 8 is the cheapest setting found that reaches ≤ 1.05.
//!
//! Before timing, both run the whole 3 s (1 s in a quick run) once and
//! their peak warp/weft stretch over every frame goes into the record's
//! note; a case fails to build if ours exceeds 1.05 (a full run). A batch
//! then steps `FRAMES` further frames of the same simulation, so the figure
//! is nanoseconds per 1/60 s frame.
//!
//! Also timed, ours only: a 256 × 256 cloth (64 × 64 quick) one frame per
//! batch serial and with the rayon colour sweep, and a 1000-link rope (100
//! quick) pinned at one end, released horizontal. The notes give the
//! constraint solves per second, to compare with the ~1.5–2.6 × 10⁸ per
//! core that streaming each constraint's two particles (2 × 24 bytes
//! read and written) through memory allows at 10–20 GB/s.

use crate::harness::{BenchError, Case, Config, Peer};
use armature::sim::{Cloth, ClothOptions, ConstraintKind, GridIndex, Mass, Rope, RopeOptions};
use glam::Vec3;
use rapier_cloth_core as rc;
use std::cell::RefCell;
use std::hint::black_box;
use std::rc::Rc;

/// The peer's name in the results.
pub const RAPIER_CLOTH: &str = "rapier-cloth-core 0.3.0";

const DT: f32 = 1.0 / 60.0;
const DENSITY: f32 = 0.2;
const DAMPING: f32 = 1.0;
/// Frames per timed batch of the 64 × 64 comparison.
const FRAMES: usize = 6;
/// rapier-cloth-core's substeps per frame and iterations per substep.
const PEER_SUBSTEPS: usize = 16;
const PEER_ITERATIONS: usize = 8;

fn our_cloth(n: usize, parallel: bool) -> Result<Cloth, BenchError> {
    let d = ClothOptions::DEFAULT;
    let options = d
        .clone()
        .with_grid(n, n)
        .with_mass(Mass::Density(DENSITY))
        .with_pins([GridIndex::new(0, 0), GridIndex::new(n - 1, 0)])
        .with_tethers(2)
        .with_solver(d.solver.with_damping(DAMPING).with_parallel(parallel));
    Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Z, &options)
        .map_err(|e| BenchError::Setup(format!("cloth {n}×{n}: {e}")))
}

/// Peak warp/weft stretch of ours after the frame just stepped.
fn our_stretch(cloth: &Cloth) -> f32 {
    let s = cloth.solver();
    let w = s.max_stretch(ConstraintKind::Warp).unwrap_or(1.0);
    w.max(s.max_stretch(ConstraintKind::Weft).unwrap_or(1.0))
}

/// The peer's cloth and solver, and its warp/weft edges `(a, b, rest)`.
struct PeerCloth {
    cloth: rc::Cloth,
    solver: rc::Solver,
    settings: rc::SolverSettings,
    threads: Vec<(usize, usize, f32)>,
}

impl PeerCloth {
    fn new(n: usize) -> Result<Self, BenchError> {
        let setup = |e: rc::ClothError| BenchError::Setup(format!("{RAPIER_CLOTH}: {e}"));
        let mesh = rc::GridBuilder::new(n, n)
            .size(1.0, 1.0)
            .axes(rc::Vec3::X, rc::Vec3::Z)
            .build()
            .map_err(setup)?;
        let material =
            rc::ClothMaterial { surface_density: DENSITY, damping: DAMPING, ..Default::default() };
        let mut cloth = rc::Cloth::new(mesh, material).map_err(setup)?;
        for i in [0, n - 1] {
            let p = cloth.positions()[i];
            cloth.pin(i as u32, p).map_err(setup)?;
        }
        let rest = cloth.positions().to_vec();
        let threads = cloth
            .mesh()
            .edges()
            .iter()
            .map(|e| (e.vertices[0] as usize, e.vertices[1] as usize))
            .filter(|&(a, b)| {
                let d = rest[a] - rest[b];
                d.x.abs() < 1e-6 || d.z.abs() < 1e-6
            })
            .map(|(a, b)| (a, b, (rest[a] - rest[b]).length()))
            .collect();
        let settings =
            rc::SolverSettings { iterations: PEER_ITERATIONS, ..rc::SolverSettings::default() };
        Ok(Self { cloth, solver: rc::Solver::new(), settings, threads })
    }

    fn frame(&mut self) {
        let h = DT / PEER_SUBSTEPS as f32;
        for _ in 0..PEER_SUBSTEPS {
            // Inputs were validated once; a failure here is a peer bug the
            // figures must not hide.
            self.solver
                .step(&mut self.cloth, h, rc::Vec3::new(0.0, -9.81, 0.0), &self.settings)
                .expect("rapier-cloth-core step");
        }
    }

    fn stretch(&self) -> f32 {
        let p = self.cloth.positions();
        self.threads.iter().fold(1.0f32, |m, &(a, b, r)| m.max((p[a] - p[b]).length() / r))
    }
}

/// The cloth comparison and the scaling cases.
///
/// # Errors
/// [`BenchError::Setup`] when a simulation cannot be built, or when ours
/// stretches its threads by more than 5 % in a full run.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let n = if cfg.quick { 16 } else { 64 };
    let seconds = if cfg.quick { 1 } else { 3 };
    let frames = 60 * seconds;

    // The stretch each side reaches over the whole run, at the settings timed.
    let mut ours = our_cloth(n, false)?;
    let mut ours_peak = 1.0f32;
    for _ in 0..frames {
        ours.step(DT).map_err(|e| BenchError::Setup(format!("cloth step: {e}")))?;
        ours_peak = ours_peak.max(our_stretch(&ours));
    }
    let mut peer = PeerCloth::new(n)?;
    let mut peer_peak = 1.0f32;
    for _ in 0..frames {
        peer.frame();
        peer_peak = peer_peak.max(peer.stretch());
    }
    if !cfg.quick && ours_peak > 1.05 {
        return Err(BenchError::Setup(format!(
            "sim/cloth: our peak warp/weft stretch {ours_peak} exceeds 1.05"
        )));
    }
    let constraints = ours.solver().constraints().len();
    let substeps = ClothOptions::DEFAULT.solver.substeps as usize;
    let measured = format!(
        "{n}×{n}, {seconds} s at 60 Hz: peak warp/weft stretch ours {ours_peak:.4} \
         ({substeps} substeps × 1 iteration, {constraints} constraints), {RAPIER_CLOTH} \
         {peer_peak:.4} ({PEER_SUBSTEPS} substeps × {PEER_ITERATIONS} iterations)"
    );
    println!("sim/cloth: {measured}");

    let mut out = Vec::new();
    let ours = Rc::new(RefCell::new(ours));
    let peer = Rc::new(RefCell::new(peer));
    out.push(Case {
        name: "sim/cloth 64x64 frame".into(),
        note: format!(
            "{n}×{n} cloth pinned at two corners, ns per 1/60 s frame: Cloth::step (16 substeps) \
             vs rapier-cloth-core Solver::step ×{PEER_SUBSTEPS} ({PEER_ITERATIONS} iterations)"
        ),
        evals: FRAMES,
        ours: {
            let c = Rc::clone(&ours);
            Box::new(move || {
                let mut c = c.borrow_mut();
                for _ in 0..FRAMES {
                    black_box(c.step(DT).ok());
                }
                black_box(c.positions()[n * n - 1]);
            })
        },
        peer: Some(Peer {
            name: RAPIER_CLOTH,
            batch: {
                let p = Rc::clone(&peer);
                Box::new(move || {
                    let mut p = p.borrow_mut();
                    for _ in 0..FRAMES {
                        p.frame();
                    }
                    black_box(p.cloth.positions()[n * n - 1]);
                })
            },
        }),
        flops: None,
        measured: Some(measured),
    });

    // Scaling: a large cloth, serial and parallel; a long rope.
    let big = if cfg.quick { 64 } else { 256 };
    for parallel in [false, true] {
        let mut cloth = our_cloth(big, parallel)?;
        // Let it fall for a moment so the timed frames do real work.
        for _ in 0..10 {
            cloth.step(DT).map_err(|e| BenchError::Setup(format!("cloth step: {e}")))?;
        }
        let solves = cloth.solver().constraints().len() * substeps;
        let how = if parallel { "rayon" } else { "serial" };
        out.push(Case {
            name: format!("sim/cloth 256x256 frame {how}"),
            note: format!(
                "{big}×{big} cloth ({} constraints × {substeps} substeps = {solves} constraint \
                 solves per frame), ns per 1/60 s frame, colour sweep {how}",
                cloth.solver().constraints().len()
            ),
            evals: 1,
            ours: Box::new(move || {
                black_box(cloth.step(DT).ok());
            }),
            peer: None,
            flops: None,
            measured: Some(format!(
                "{solves} constraint solves per frame; solves per second = {solves} / frame time"
            )),
        });
    }
    let links = if cfg.quick { 100 } else { 1000 };
    let points: Vec<Vec3> =
        (0..=links).map(|k| Vec3::new(k as f32 / links as f32, 0.0, 0.0)).collect();
    let mut rope = Rope::from_points(&points, &RopeOptions::DEFAULT)
        .map_err(|e| BenchError::Setup(format!("rope: {e}")))?;
    let rope_constraints = rope.solver().constraints().len();
    out.push(Case {
        name: "sim/rope 1000 links frame".into(),
        note: format!(
            "a {links}-link inextensible rope with bending braces ({rope_constraints} \
             constraints), pinned at one end, released horizontal; ns per 1/60 s frame"
        ),
        evals: 1,
        ours: Box::new(move || {
            black_box(rope.step(DT).ok());
        }),
        peer: None,
        flops: None,
        measured: None,
    });
    Ok(out)
}
