//! Growth benchmark: one cell to a colony of N cells (default 10,000) in the 1.8-thick slab
//! with the default physics of `cellsim run` (every term, pressure growth, division), reporting
//! the wall time, the steps and the node-steps per second, with progress on the way.
//!
//! `cargo run --release -p cellsim-benches --bin growth -- [CELLS] [THREADS]`

use std::time::Instant;

use cellsim_sim::{Config, Simulation};

fn main() {
    let mut args = std::env::args().skip(1);
    let target: usize = match args.next().map(|s| s.parse()) {
        None => 10_000,
        Some(Ok(n)) if n >= 2 => n,
        Some(_) => {
            eprintln!("usage: growth [CELLS >= 2] [THREADS]");
            std::process::exit(2);
        }
    };
    if let Some(t) = args.next() {
        let threads: usize = t.parse().unwrap_or_else(|_| {
            eprintln!("THREADS must be a positive integer, not {t:?}");
            std::process::exit(2);
        });
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .expect("the global thread pool is set once");
    }
    let mut config = Config::default();
    config.run.max_cells = target;
    let mut sim = Simulation::new(config);
    let started = Instant::now();
    let mut node_steps = 0u64;
    let mut last = Instant::now();
    eprintln!(
        "growing one cell to {target} cells on {} threads",
        rayon::current_num_threads()
    );
    while sim.cells() < target {
        node_steps += sim.dynamics.nodes.len() as u64;
        sim.step();
        if last.elapsed().as_secs_f64() >= 30.0 {
            last = Instant::now();
            let wall = started.elapsed().as_secs_f64();
            eprintln!(
                "step {:>7}  t = {:6.2}  {:>6} cells  {:>7.0} s  {:.2} M node-steps/s",
                sim.step_count(),
                sim.time(),
                sim.cells(),
                wall,
                node_steps as f64 / wall / 1e6
            );
        }
    }
    let wall = started.elapsed().as_secs_f64();
    println!(
        "{} cells after {} steps (t = {:.2}): {:.0} s wall, {:.3e} node-steps, {:.2} M node-steps/s, {} threads",
        sim.cells(),
        sim.step_count(),
        sim.time(),
        wall,
        node_steps as f64,
        node_steps as f64 / wall / 1e6,
        rayon::current_num_threads()
    );
}
