//! One full time step of a confluent monolayer in the slab (every term of the model on), for
//! 100, 1,024 and 10,000 cells; throughput in node-steps per second. And the step's random
//! force alone (one thread): the Gaussian draws of 1,000 cells, in nodes per second.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use cellsim_benches::{bytes_per_node, settled_monolayer};
use cellsim_integrator::{CounterNoise, NoiseSource};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn step(c: &mut Criterion) {
    cellsim_benches::kernels_from_environment();
    let mut g = c.benchmark_group("monolayer_step");
    g.sample_size(10);
    for side in [10usize, 32, 100] {
        let mut sim = settled_monolayer(side, 50);
        let nodes = sim.nodes().len() as u64;
        let pairs: usize = sim.field().pairs().iter().map(|p| p.len()).sum();
        eprintln!(
            "{} cells, {} nodes: {:.0} bytes per node, {:.2} contact pairs per node, {} threads",
            side * side,
            nodes,
            bytes_per_node(&sim),
            pairs as f64 / nodes as f64,
            rayon::current_num_threads()
        );
        g.throughput(Throughput::Elements(nodes));
        g.bench_function(format!("{}_cells", side * side), |b| b.iter(|| sim.step()));
    }
    g.finish();
}

fn noise(c: &mut Criterion) {
    cellsim_benches::kernels_from_environment();
    const CELLS: u64 = 1000;
    const NODES: usize = 180;
    let noise = CounterNoise {
        sigma: 1e-3,
        seed: 7,
    };
    let mut f = [[0.0; NODES]; 3];
    let mut g = c.benchmark_group("node_noise");
    g.throughput(Throughput::Elements(CELLS * NODES as u64));
    let mut step = 0;
    g.bench_function(format!("{CELLS}_cells"), |b| {
        b.iter(|| {
            step += 1;
            for id in 0..CELLS {
                let [fx, fy, fz] = &mut f;
                noise.fill(step, id, fx, fy, fz);
                black_box(&f);
            }
        })
    });
    g.finish();
}

criterion_group!(benches, step, noise);
criterion_main!(benches);
