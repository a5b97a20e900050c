//! One time step of the LAMMPS-equivalent field (benches/lammps/README.md) on 100, 1,024 and
//! 10,000 relaxed cells, throughput in node-steps per second. LAMMPS's side of the comparison is
//! run by benches/lammps/side-by-side.sh.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::sync::Arc;

use cellsim_benches::lammps;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn step(c: &mut Criterion) {
    cellsim_benches::kernels_from_environment();
    let mesh = Arc::new(lammps::mesh());
    let (block, _) = lammps::relax_block(&mesh, lammps::RELAX_DRAG, lammps::RELAX_STEPS);
    let sp = lammps::step_params();
    let mut g = c.benchmark_group("lammps_equivalent_step");
    g.sample_size(10);
    for side in [10usize, 32, 100] {
        let nodes = lammps::tile(&block, side / lammps::BLOCK);
        let mut field = lammps::field(mesh.clone(), lammps::params(), side);
        let mut d = lammps::dynamics(&nodes);
        d.initialise(&mut field, &sp);
        g.throughput(Throughput::Elements(nodes.len() as u64));
        g.bench_function(format!("{}_cells", side * side), |b| {
            b.iter(|| d.step(&mut field, &sp))
        });
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
