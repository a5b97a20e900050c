//! Cost of a step against colony size and thread count: the confluent monolayer of the `engine`
//! benchmark at every side given (cells = side²), timed on 1 thread and on all threads, with the
//! heap bytes per node. For sizes criterion would take too long over (100,000 cells).
//!
//! `cargo run --release -p cellsim-benches --bin step_cost -- [SIDE...]` (default 10 32 100 316)
//!
//! On Linux it also reports the share of CPU time the hypervisor took away while it ran (steal
//! time from `/proc/stat`): on a shared virtual machine a large share makes the figures low.

use std::time::Instant;

use cellsim_benches::{bytes_per_node, settled_monolayer};

/// Steps before timing (the monolayer settles into contact).
const SETTLE: u64 = 20;
/// Node-steps per timed batch (about a second at the engine's speed).
const BATCH_NODE_STEPS: usize = 8_000_000;
const BATCHES: usize = 4;

/// Seconds per node-step of each batch.
fn time(pool: &rayon::ThreadPool, side: usize) -> (Vec<f64>, f64) {
    pool.install(|| {
        let mut sim = settled_monolayer(side, SETTLE);
        let nodes = sim.nodes().len();
        let steps = (BATCH_NODE_STEPS / nodes).max(1);
        let per = (0..BATCHES)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..steps {
                    sim.step();
                }
                t.elapsed().as_secs_f64() / (steps * nodes) as f64
            })
            .collect();
        (per, bytes_per_node(&sim))
    })
}

/// Total and steal jiffies of all CPUs so far (`/proc/stat`), where the system reports them.
fn cpu_jiffies() -> Option<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let fields: Vec<u64> = stat
        .lines()
        .next()?
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().ok())
        .collect::<Option<_>>()?;
    Some((fields.iter().sum(), *fields.get(7)?))
}

fn main() {
    let jiffies_before = cpu_jiffies();
    let sides: Vec<usize> = {
        let given: Vec<usize> = std::env::args()
            .skip(1)
            .map(|a| {
                a.parse().unwrap_or_else(|_| {
                    eprintln!("usage: step_cost [SIDE...] (positive integers, cells = SIDE^2)");
                    std::process::exit(2);
                })
            })
            .collect();
        if given.is_empty() {
            vec![10, 32, 100, 316]
        } else {
            given
        }
    };
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("a thread pool")
    };
    let (one, many) = (pool(1), pool(all));
    println!(
        "| cells | nodes | bytes/node | 1 thread: ns per node-step (best, mean) | M node-steps/s | {all} threads: ns per node-step (best, mean) | M node-steps/s | speed-up (means) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut means = Vec::new();
    for &side in &sides {
        let stats = |v: &[f64]| {
            let best = v.iter().copied().fold(f64::INFINITY, f64::min);
            (best, v.iter().sum::<f64>() / v.len() as f64)
        };
        let (t1, bytes) = time(&one, side);
        let (tn, _) = time(&many, side);
        let ((b1, m1), (bn, mn)) = (stats(&t1), stats(&tn));
        means.push(mn);
        println!(
            "| {} | {} | {:.0} | {:.1}, {:.1} | {:.2} | {:.1}, {:.1} | {:.2} | {:.2} |",
            side * side,
            side * side * cellsim_mesh::NODES,
            bytes,
            b1 * 1e9,
            m1 * 1e9,
            1e-6 / m1,
            bn * 1e9,
            mn * 1e9,
            1e-6 / mn,
            m1 / mn
        );
    }
    let (lo, hi) = means.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &m| {
        (lo.min(m), hi.max(m))
    });
    println!(
        "largest / smallest mean cost per node-step on {all} threads: {:.2}",
        hi / lo
    );
    if let (Some((t0, s0)), Some((t1, s1))) = (jiffies_before, cpu_jiffies()) {
        let share = (s1 - s0) as f64 / (t1 - t0).max(1) as f64;
        println!(
            "CPU time stolen by the hypervisor meanwhile: {:.0} %",
            100.0 * share
        );
    }
}
