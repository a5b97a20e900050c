//! Cost of a step against colony size and thread count: the confluent monolayer of the `engine`
//! benchmark at every side given (cells = side²), timed on 1 thread and on all threads, with the
//! heap bytes per node. For sizes criterion would take too long over (100,000 cells).
//!
//! `cargo run --release -p cellsim-benches --bin step_cost -- [--rounds R] [SIDE...]` (default
//! 10 32 100 316)
//!
//! Each size is timed in its own minute unless `--rounds R` is given: then every size's
//! monolayer is settled first and kept, and R rounds each time one batch of every size, on 1
//! thread and on all threads, one after the other. A drift of the machine's speed over minutes
//! then reaches every size alike, and the ratio of the costs is taken within each round (the
//! median over the rounds is reported beside the ratios of the medians and of the bests).
//!
//! On Linux it also reports the share of CPU time the hypervisor took away while it ran (steal
//! time from `/proc/stat`): on a shared virtual machine a large share makes the figures low.

use std::time::Instant;

use cellsim_benches::{bytes_per_node, cpu_jiffies, settled_monolayer};
use cellsim_sim::Simulation;

/// Steps before timing (the monolayer settles into contact).
const SETTLE: u64 = 20;
/// Node-steps per timed batch (about a second at the engine's speed).
const BATCH_NODE_STEPS: usize = 8_000_000;
const BATCHES: usize = 4;

/// Seconds per node-step of each batch.
fn time(pool: &rayon::ThreadPool, side: usize) -> (Vec<f64>, f64) {
    pool.install(|| {
        let mut sim = settled_monolayer(side, SETTLE);
        let per = (0..BATCHES).map(|_| batch(&mut sim)).collect();
        (per, bytes_per_node(&sim))
    })
}

/// Seconds per node-step of one batch of steps of `sim`, in the thread pool it is called in.
fn batch(sim: &mut Simulation) -> f64 {
    let nodes = sim.nodes().len();
    let steps = (BATCH_NODE_STEPS / nodes).max(1);
    let t = Instant::now();
    for _ in 0..steps {
        sim.step();
    }
    t.elapsed().as_secs_f64() / (steps * nodes) as f64
}

/// The median of `v` (the mean of the middle two for an even count).
fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// `rounds` rounds of one batch per size and thread pool, the sizes' monolayers settled first;
/// prints the best and median cost per size and thread count and three ratios of the largest
/// cost to the smallest: of the medians, of the bests, and the median over rounds of each
/// round's own ratio.
fn interleaved(sides: &[usize], rounds: usize, pools: [&rayon::ThreadPool; 2]) {
    let mut sims: Vec<Simulation> = sides
        .iter()
        .map(|&side| pools[1].install(|| settled_monolayer(side, SETTLE)))
        .collect();
    // per[pool][size][round]
    let mut per = vec![vec![Vec::with_capacity(rounds); sides.len()]; 2];
    for r in 0..rounds {
        for (i, sim) in sims.iter_mut().enumerate() {
            for (p, pool) in pools.iter().enumerate() {
                per[p][i].push(pool.install(|| batch(sim)));
            }
        }
        eprintln!("round {} of {rounds} done", r + 1);
    }
    let threads = pools.map(|p| p.current_num_threads());
    println!(
        "| cells | nodes | bytes/node | threads | ns per node-step: best, median | M node-steps/s (median) |"
    );
    println!("|---|---|---|---|---|---|");
    for (p, &threads) in threads.iter().enumerate() {
        for (i, sim) in sims.iter().enumerate() {
            let v = &per[p][i];
            let best = v.iter().copied().fold(f64::INFINITY, f64::min);
            let med = median(v);
            println!(
                "| {} | {} | {:.0} | {threads} | {:.1}, {:.1} | {:.2} |",
                sides[i] * sides[i],
                sim.nodes().len(),
                bytes_per_node(sim),
                best * 1e9,
                med * 1e9,
                1e-6 / med
            );
        }
    }
    let spread = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, 0.0f64), |(lo, hi), m| {
            (lo.min(m), hi.max(m))
        });
        hi / lo
    };
    for (p, &threads) in threads.iter().enumerate() {
        let by_median = spread(&mut per[p].iter().map(|v| median(v)));
        let by_best = spread(
            &mut per[p]
                .iter()
                .map(|v| v.iter().copied().fold(f64::INFINITY, f64::min)),
        );
        let within: Vec<f64> = (0..rounds)
            .map(|r| spread(&mut per[p].iter().map(|v| v[r])))
            .collect();
        println!(
            "largest / smallest cost per node-step on {threads} thread(s): {by_median:.2} of the medians, {by_best:.2} of the bests, {:.2} the median of the {rounds} rounds' own ratios",
            median(&within)
        );
    }
}

fn main() {
    cellsim_benches::kernels_from_environment();
    let jiffies_before = cpu_jiffies();
    let usage = |msg: &str| -> ! {
        eprintln!(
            "{msg}\nusage: step_cost [--rounds R] [SIDE...] (positive integers, cells = SIDE^2)"
        );
        std::process::exit(2);
    };
    let mut rounds = None;
    let mut given = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--rounds" {
            let Some(r) = cellsim_benches::positive_value::<usize>(args.next()) else {
                usage("--rounds needs a positive integer");
            };
            rounds = Some(r);
        } else {
            match a.parse::<usize>() {
                Ok(side) if side > 0 => given.push(side),
                _ => usage(&format!("SIDE must be a positive integer, not {a:?}")),
            }
        }
    }
    let sides = if given.is_empty() {
        vec![10, 32, 100, 316]
    } else {
        given
    };
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("a thread pool")
    };
    let (one, many) = (pool(1), pool(all));
    if let Some(rounds) = rounds {
        interleaved(&sides, rounds, [&one, &many]);
        report_steal(jiffies_before);
        return;
    }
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
    report_steal(jiffies_before);
}

/// The hypervisor's share of the CPU time since `before`, where the system reports it.
fn report_steal(before: Option<(u64, u64)>) {
    if let (Some((t0, s0)), Some((t1, s1))) = (before, cpu_jiffies()) {
        let share = (s1 - s0) as f64 / (t1 - t0).max(1) as f64;
        println!(
            "CPU time stolen by the hypervisor meanwhile: {:.0} %",
            100.0 * share
        );
    }
}
