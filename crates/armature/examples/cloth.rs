//! The cloth benchmark: a 64 × 64 cotton cloth, 1 m × 1 m, pinned at two
//! corners and tethered to them, falling from horizontal under gravity for
//! 3 s of 1/60 s frames at the default settings (16 substeps, damping 1/s).
//! Prints the single-threaded time per frame and asserts the peak warp/weft
//! stretch over all constraints and frames (≤ 1.05).
//!
//! `cargo run --release -p armature --example cloth` (add `-- parallel` to
//! project large colours on rayon's pool, `-- substeps=N` to try another
//! count, `-- tethers=N` to tether each particle to its N nearest pins; the
//! stretch bound is asserted whatever the settings).

use armature::sim::{Cloth, ClothOptions, ConstraintKind, GridIndex};
use glam::Vec3;
use std::time::Instant;

fn main() -> Result<(), armature::SimError> {
    let parallel = std::env::args().any(|a| a == "parallel");
    let n = 64;
    let substeps = std::env::args()
        .find_map(|a| a.strip_prefix("substeps=").and_then(|n| n.parse().ok()))
        .unwrap_or(ClothOptions::DEFAULT.solver.substeps);
    let tethers = std::env::args()
        .find_map(|a| a.strip_prefix("tethers=").and_then(|n| n.parse().ok()))
        .unwrap_or(2);
    let solver = ClothOptions::DEFAULT.solver.with_parallel(parallel).with_substeps(substeps);
    let options = ClothOptions::DEFAULT
        .with_grid(n, n)
        .with_pins([GridIndex::new(0, 0), GridIndex::new(n - 1, 0)])
        .with_tethers(tethers)
        .with_solver(solver);
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Z, &options)?;
    let s = cloth.solver();
    println!(
        "{n}×{n} cloth: {} particles, {} constraints in {} colours, {} substeps per 1/60 s frame{}",
        s.particles().len(),
        s.constraints().len(),
        s.colour_count(),
        s.options().substeps,
        if parallel { ", parallel colours" } else { ", single-threaded" }
    );
    let frames = 180;
    let mut stepping = 0.0f64;
    let mut peak = 0.0f32;
    for _ in 0..frames {
        let t = Instant::now();
        cloth.step(1.0 / 60.0)?;
        stepping += t.elapsed().as_secs_f64();
        let s = cloth.solver();
        for kind in [ConstraintKind::Warp, ConstraintKind::Weft] {
            peak = peak.max(s.max_stretch(kind).unwrap_or(1.0));
        }
    }
    let ms = stepping * 1e3 / f64::from(frames);
    println!("{ms:.3} ms per frame; peak warp/weft stretch {peak:.4}");
    assert!(peak <= 1.05, "peak warp/weft stretch {peak} > 1.05");
    Ok(())
}
