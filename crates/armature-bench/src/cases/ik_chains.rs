//! Inverse kinematics of long chains, ours only: cyclic coordinate descent
//! ([`Ccd`], Wang & Chen 1991, Welman 1993) and FABRIK ([`Fabrik`],
//! Aristidou & Lasenby 2011) on 20-bone chains, 1000 random reachable
//! targets (100 quick; each the fingertip of a random pose), every solve a
//! cold start from the straight chain, to a position tolerance of 1e-4
//! with at most 500 iterations per attempt and the default restarts; ns
//! per solve. The setup solves every target once and refuses to time a
//! solver that reaches fewer than 95 % of them; the mean iterations and the
//! success rate go into each case's measured note.
//!
//! * `ik-chains/ccd 20 balls`, `ik-chains/fabrik 20 balls`: twenty ball
//!   joints without limits, bones 0.05–0.1 long, targets from every ball
//!   turned by up to 0.5 rad.
//! * `ik-chains/ccd 20 hinges`, `ik-chains/fabrik 20 hinges`: a planar
//!   chain ([`PlanarChain`]) of twenty hinges in ±1.2 rad, targets from
//!   angles within ±0.6 rad.

use crate::harness::{BenchError, Case, Config};
use armature::anim::ik::{
    Ccd, Dof, Effector, Fabrik, Frame, Link, Linkage, LinkagePose, PlanarChain, SolveOptions,
    Solver, Target,
};
use armature::rng::SplitMix64;
use glam::{DQuat, DVec2, DVec3};
use std::hint::black_box;

fn random_axis(rng: &mut SplitMix64) -> DVec3 {
    DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0))
        .normalize_or(DVec3::Y)
}

fn twenty_balls(rng: &mut SplitMix64) -> Result<(Linkage, Effector), armature::RigError> {
    let links = (0..20_usize)
        .map(|k| {
            let offset = if k == 0 {
                DVec3::ZERO
            } else {
                (DVec3::X + 0.2 * random_axis(rng)).normalize() * rng.f64_in(0.05, 0.1)
            };
            Link::new(format!("b{k}"), k.checked_sub(1), offset, Dof::Ball(None))
        })
        .collect();
    let linkage = Linkage::new(links, Frame::IDENTITY)?;
    Ok((linkage, Effector::new(19, DVec3::X * 0.08, Target::Position(DVec3::ZERO))))
}

/// The CCD and FABRIK cases on the two chains.
///
/// # Errors
/// [`BenchError::Setup`] when a chain cannot be built or a solver reaches
/// fewer than 95 % of the targets.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let setup =
        |what: &str, e: armature::RigError| BenchError::Setup(format!("ik-chains {what}: {e}"));
    let mut rng = SplitMix64::new(0x1c_c4a1);
    let targets = if cfg.quick { 100 } else { 1000 };
    let (balls, ball_tip) = twenty_balls(&mut rng).map_err(|e| setup("balls", e))?;
    let lengths: Vec<f64> = (0..20).map(|_| rng.f64_in(0.05, 0.1)).collect();
    let planar = PlanarChain::new(&lengths, -1.2, 1.2).map_err(|e| setup("hinges", e))?;
    let hinge_tip = planar.effector(DVec2::ZERO);
    let options =
        SolveOptions { position_tolerance: 1e-4, max_iterations: 500, ..SolveOptions::default() };
    let mut out = Vec::new();
    for (chain, linkage, tip, spread) in
        [("balls", balls, ball_tip, 0.5), ("hinges", planar.linkage().clone(), hinge_tip, 0.6)]
    {
        let effectors: Vec<Effector> = (0..targets)
            .map(|_| {
                let goal = LinkagePose::random(&linkage, &mut rng, spread);
                let t = tip.frame(&linkage.frames(&goal)).position;
                Effector { target: Target::Position(t), ..tip }
            })
            .collect();
        for (name, solver) in
            [("ccd", Box::new(Ccd) as Box<dyn Solver>), ("fabrik", Box::new(Fabrik))]
        {
            let (mut reached, mut iterations, mut restarts) = (0, 0, 0);
            for e in &effectors {
                let mut pose = LinkagePose::zero(linkage.len());
                let r = solver
                    .solve(&linkage, std::slice::from_ref(e), &mut pose, &options)
                    .map_err(|e| setup(name, e))?;
                reached += usize::from(r.reached);
                iterations += r.iterations;
                restarts += r.restarts;
            }
            let rate = reached as f64 / targets as f64;
            if rate < 0.95 {
                return Err(BenchError::Setup(format!(
                    "ik-chains {name} 20 {chain}: reached only {reached} of {targets} targets"
                )));
            }
            let measured = format!(
                "reached {reached}/{targets} ({:.1} %), mean iterations {:.1}, mean restarts {:.2}",
                100.0 * rate,
                iterations as f64 / targets as f64,
                restarts as f64 / targets as f64
            );
            let linkage = linkage.clone();
            let effectors = effectors.clone();
            let mut pose = LinkagePose::zero(linkage.len());
            out.push(Case {
                name: format!("ik-chains/{name} 20 {chain}"),
                note: format!(
                    "{targets} random reachable targets, 20-bone chain of {chain}, \
                     {name} from the straight chain to 1e-4 (≤ 500 iterations per attempt); \
                     ns per solve"
                ),
                evals: targets,
                ours: Box::new(move || {
                    for e in &effectors {
                        pose.angles.fill(0.0);
                        pose.rotations.fill(DQuat::IDENTITY);
                        let r =
                            solver.solve(&linkage, std::slice::from_ref(e), &mut pose, &options);
                        black_box(r.ok());
                    }
                    black_box(&pose);
                }),
                peer: None,
                flops: None,
                measured: Some(measured),
            });
        }
    }
    Ok(out)
}
