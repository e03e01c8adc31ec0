//! Criterion benches of the rigid-body models: one 1/60 s step (4 substeps
//! of 1/240 s) of the 15-body humanoid ragdoll of the `ragdoll/humanoid 15
//! fall` case and of the 60-body stack of four, each falling onto a plane
//! from the case's launch and started over every 120 steps (2 s), and one
//! step of Chapter 21's 2-D pinned rods (a chain of four, RATTLE-projected):
//! `cargo bench -p armature-bench --bench rigid`.
//!
//! Criterion's throughput figure is bodies stepped per second.

use armature::sim::rigid::{Body2, Pin2, PinnedOptions, PinnedRods, Projection};
use armature_bench::cases::ragdoll::{self, DT, FALL_STEPS};
use criterion::{Criterion, Throughput};
use glam::DVec2;
use std::hint::black_box;

fn rigid(c: &mut Criterion) {
    let mut g = c.benchmark_group("rigid");
    for (label, spec) in
        [("humanoid 15 step", ragdoll::humanoid()), ("stack 60 step", ragdoll::humanoid_stack(4))]
    {
        let (mut body, initial) = ragdoll::ours(&spec).expect("ragdoll");
        g.throughput(Throughput::Elements(spec.len() as u64));
        let mut steps = 0;
        g.bench_function(label, |b| {
            b.iter(|| {
                if steps == FALL_STEPS {
                    body.set_state(initial.clone()).expect("state");
                    steps = 0;
                }
                steps += 1;
                black_box(body.step(black_box(DT)).ok())
            });
        });
    }

    // Four 0.5 m, 1 kg rods end to end along +x, the first pinned to the
    // world at the origin.
    let rods = 4;
    let length = 0.5;
    let bodies: Vec<Body2> = (0..rods)
        .map(|k| {
            let center = DVec2::new((k as f64 + 0.5) * length, 0.0);
            Body2::rod(1.0, length, center, 0.0).expect("rod")
        })
        .collect();
    let half = DVec2::new(0.5 * length, 0.0);
    let mut pins = vec![Pin2 { a: 0, local_a: -half, b: None, local_b: DVec2::ZERO }];
    pins.extend((1..rods).map(|k| Pin2 { a: k - 1, local_a: half, b: Some(k), local_b: -half }));
    let options = PinnedOptions {
        gravity: DVec2::new(0.0, -9.81),
        projection: Projection::Rattle { tolerance: 1e-10, max_iterations: 50 },
    };
    let initial = PinnedRods::new(bodies, pins, options).expect("pinned rods");
    let mut chain = initial.clone();
    let mut steps = 0;
    g.throughput(Throughput::Elements(rods as u64));
    g.bench_function("pinned rods 4 step", |b| {
        b.iter(|| {
            if steps == FALL_STEPS {
                chain = initial.clone();
                steps = 0;
            }
            steps += 1;
            black_box(chain.step(black_box(DT)).ok())
        });
    });
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    rigid(&mut c);
    c.final_summary();
}
