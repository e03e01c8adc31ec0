//! Two bones in closed form, ours only (no Rust crate has an analytic
//! two-bone solver to compare): [`TwoBoneChain::solve_2d`] and
//! [`TwoBoneChain::solve_3d`] over 100 000 random targets (10 000 quick),
//! most reachable, some too far or too near; ns per solve, one core.
//!
//! Setup checks every reachable solve: the tip on the target and the bone
//! lengths kept to `1e-12` of the chain's size.
//!
//! Hand count per solve (a square root, a division and a transcendental
//! call each counted as one flop, though they cost 10–40 cycles):
//!
//! * 3-D, no pole (minimal motion): the input checks are compares; the
//!   current bone directions 2 × (3 sub + 5 dot + sqrt + 3 div) = 24; the
//!   target direction 3 + 5 + sqrt + 3 = 12; the reach clamps are compares;
//!   the elbow's side (reject the current elbow from the line and
//!   normalise) 5 + 6 + 9 = 20; Heron's product and the elbow's distance
//!   along the line and height 10 + 6 + 3 = 19; the new elbow and tip
//!   12 + 6 = 18; the two shortest arcs (dot, cross, quaternion
//!   normalisation) 2 × 25 = 50 and their inputs (the new directions 6 + 9,
//!   the first rotation applied to the old forearm 30 + 9) = 54; the error
//!   9. About 205 flops, 7 square roots, no trigonometry.
//! * 2-D: the target's length and heading 4 + atan2; Heron's product 10 +
//!   sqrt; the bend and its offset angle 2 atan2 + 8; both solutions with
//!   their wrapped differences and joint-space distances 2 × 12 = 24; the
//!   chosen elbow and tip without trigonometry 16; the error 5. About 70
//!   flops and three `atan2`, which dominate.

use crate::harness::{BenchError, Case, Config};
use armature::anim::ik::{Angles2, TwoBoneChain, TwoBoneOptions};
use armature::rng::SplitMix64;
use glam::{DVec2, DVec3};
use std::hint::black_box;

fn unit3(rng: &mut SplitMix64) -> DVec3 {
    loop {
        let v = DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

struct Input3 {
    chain: TwoBoneChain,
    root: DVec3,
    elbow: DVec3,
    tip: DVec3,
    target: DVec3,
}

struct Input2 {
    chain: TwoBoneChain,
    root: DVec2,
    current: Angles2,
    target: DVec2,
}

/// The 2-D and 3-D analytic two-bone cases.
///
/// # Errors
/// [`BenchError::Setup`] when an input cannot be built or a reachable
/// solve misses its target.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let setup =
        |what: &str, e: armature::RigError| BenchError::Setup(format!("ik-analytic {what}: {e}"));
    let n = if cfg.quick { 10_000 } else { 100_000 };
    let mut rng = SplitMix64::new(0x2B0E);
    let mut in3 = Vec::with_capacity(n);
    let mut in2 = Vec::with_capacity(n);
    for _ in 0..n {
        let (l1, l2) = (rng.f64_in(0.2, 1.0), rng.f64_in(0.2, 1.0));
        let chain = TwoBoneChain::new(l1, l2).map_err(|e| setup("chain", e))?;
        let root = DVec3::new(rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
        let elbow = root + l1 * unit3(&mut rng);
        let tip = elbow + l2 * unit3(&mut rng);
        // Distances from 0.9 |l1 − l2| to 1.1 (l1 + l2): most reachable.
        let d = rng.f64_in(0.9 * (l1 - l2).abs(), 1.1 * (l1 + l2));
        let target = root + d * unit3(&mut rng);
        in3.push(Input3 { chain, root, elbow, tip, target });
        let root2 = root.truncate();
        let current = Angles2::new(rng.f64_in(-3.0, 3.0), rng.f64_in(-3.0, 3.0));
        let a = rng.f64_in(-3.0, 3.0);
        in2.push(Input2 { chain, root: root2, current, target: root2 + d * DVec2::from_angle(a) });
    }
    let opts = TwoBoneOptions::default();
    for (k, i) in in3.iter().enumerate() {
        let s = i
            .chain
            .solve_3d(i.root, i.elbow, i.tip, i.target, &opts)
            .map_err(|e| setup("3-D", e))?;
        let tol = 1e-12 * (i.chain.reach() + i.root.length());
        let lengths = ((s.elbow - i.root).length() - i.chain.l1()).abs()
            + ((s.tip - s.elbow).length() - i.chain.l2()).abs();
        if lengths > 2.0 * tol || (s.report.reached && s.report.error > tol) {
            return Err(BenchError::Setup(format!(
                "ik-analytic 3-D solve {k}: length error {lengths}, tip error {}",
                s.report.error
            )));
        }
    }
    for (k, i) in in2.iter().enumerate() {
        let s = i
            .chain
            .solve_2d(i.root, i.current, i.target, None, 0.0)
            .map_err(|e| setup("2-D", e))?;
        let tol = 1e-12 * (i.chain.reach() + i.root.length());
        if s.report.case == armature::anim::ik::Reach::Exact && s.report.error > tol {
            return Err(BenchError::Setup(format!(
                "ik-analytic 2-D solve {k}: tip error {}",
                s.report.error
            )));
        }
    }
    let label = if cfg.quick { "10k" } else { "100k" };
    Ok(vec![
        Case {
            name: format!("ik-analytic/two-bone 3d {label}"),
            note: format!(
                "{n} random targets (chains of 0.2–1 m bones, current pose random), \
                 TwoBoneChain::solve_3d without a pole (minimal motion); ns per solve"
            ),
            evals: n,
            ours: Box::new(move || {
                for i in &in3 {
                    let s = i.chain.solve_3d(i.root, i.elbow, i.tip, i.target, &opts);
                    black_box(s.ok());
                }
            }),
            peer: None,
            flops: Some(205.0),
            measured: None,
        },
        Case {
            name: format!("ik-analytic/two-bone 2d {label}"),
            note: format!(
                "{n} random targets, TwoBoneChain::solve_2d, both branches and the one \
                 nearest the current angles; ns per solve"
            ),
            evals: n,
            ours: Box::new(move || {
                for i in &in2 {
                    let s = i.chain.solve_2d(i.root, i.current, i.target, None, 0.0);
                    black_box(s.ok());
                }
            }),
            peer: None,
            flops: Some(70.0),
            measured: None,
        },
    ])
}
