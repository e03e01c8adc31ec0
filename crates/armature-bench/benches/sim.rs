//! Criterion benches of the simulation's hot path, the coloured XPBD
//! constraint sweep: one 1/60 s frame (16 substeps) of a 64 × 64 cloth
//! pinned at two corners (the `sim/cloth 64x64 frame` case of the
//! side-by-side run), and one frame of a 1000-link rope:
//! `cargo bench -p armature-bench --bench sim`.
//!
//! Criterion's throughput figure is constraint solves (constraints ×
//! substeps) per second: compare it with the ~1.5–2.6 × 10⁸ per core that
//! streaming each constraint's two particles through memory allows.

use armature::sim::{Cloth, ClothOptions, GridIndex, Rope, RopeOptions};
use criterion::{Criterion, Throughput};
use glam::Vec3;
use std::hint::black_box;

const DT: f32 = 1.0 / 60.0;

fn sim(c: &mut Criterion) {
    let n = 64;
    let options = ClothOptions::DEFAULT
        .with_grid(n, n)
        .with_pins([GridIndex::new(0, 0), GridIndex::new(n - 1, 0)])
        .with_tethers(2);
    let mut cloth = Cloth::rectangle(Vec3::ZERO, Vec3::X, Vec3::Z, &options).expect("cloth");
    let substeps = u64::from(options.solver.substeps);
    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(cloth.solver().constraints().len() as u64 * substeps));
    g.bench_function("cloth 64x64 frame", |b| {
        b.iter(|| black_box(cloth.step(black_box(DT)).ok()));
    });

    let links = 1000;
    let points: Vec<Vec3> =
        (0..=links).map(|k| Vec3::new(k as f32 / links as f32, 0.0, 0.0)).collect();
    let mut rope = Rope::from_points(&points, &RopeOptions::DEFAULT).expect("rope");
    g.throughput(Throughput::Elements(rope.solver().constraints().len() as u64 * substeps));
    g.bench_function("rope 1000 links frame", |b| {
        b.iter(|| black_box(rope.step(black_box(DT)).ok()));
    });
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    sim(&mut c);
    c.final_summary();
}
