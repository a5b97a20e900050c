//! One full time step of a confluent monolayer in the slab (every term of the model on), for
//! 100, 1,000 and 10,000 cells; throughput in node-steps per second.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use cellsim_benches::{bytes_per_node, settled_monolayer};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn step(c: &mut Criterion) {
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

criterion_group!(benches, step);
criterion_main!(benches);
