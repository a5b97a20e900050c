//! A fixed amount of work to count instructions over: the confluent monolayer of the `engine`
//! benchmark (cells = SIDE²), SETTLE steps, then STEPS more, on one thread. Run under
//! `valgrind --tool=cachegrind` twice with different STEPS (`benches/instructions.sh` does it):
//! the difference of the two counts divided by the node-steps between them is the cost of a
//! step without the set-up, exact and repeatable where timings on a shared machine are not.
//!
//! `cargo run --release -p cellsim-benches --bin counted_steps -- SIDE SETTLE STEPS`

use cellsim_benches::settled_monolayer;

fn main() {
    cellsim_benches::kernels_from_environment();
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().ok())
        .collect::<Option<_>>()
        .filter(|a: &Vec<u64>| a.len() == 3 && a[0] > 0)
        .unwrap_or_else(|| {
            eprintln!("usage: counted_steps SIDE SETTLE STEPS (non-negative integers, SIDE > 0)");
            std::process::exit(2);
        });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let (side, settle, steps) = (args[0] as usize, args[1], args[2]);
    let nodes = pool.install(|| {
        let mut sim = settled_monolayer(side, settle);
        for _ in 0..steps {
            sim.step();
        }
        sim.nodes().len()
    });
    println!("{nodes} nodes, {settle} + {steps} steps");
}
