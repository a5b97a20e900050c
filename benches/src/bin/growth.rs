//! Growth benchmark: one cell to a colony of N cells (default 10,000) in the 1.8-thick slab
//! with the default physics of `cellsim run` (every term, pressure growth, division), reporting
//! the wall time, the steps and the node-steps per second, with progress on the way.
//!
//! `cargo run --release -p cellsim-benches --bin growth -- [CELLS] [THREADS] [--checkpoint DIR]
//! [--every SECONDS] [--steps N [--reorder]]`
//!
//! With `--checkpoint DIR` the state is saved into DIR every ten minutes (`--every`) of wall time together
//! with the wall time and node-steps so far, and a later invocation with the same DIR continues
//! from the newest checkpoint (bit for bit the run an uninterrupted invocation makes); the wall
//! time reported is then the sum over the segments, each of which is listed.
//!
//! With `--steps N` as well it times N steps from DIR's newest checkpoint and stops, writing
//! nothing: the cost of a step of a grown colony, for comparing two builds on the same state.
//! `--reorder` puts the restored colony's cells in spatial order first
//! (`Simulation::reorder_cells`), for comparing the order a checkpoint holds with the sorted one
//! on the same build.

use std::path::PathBuf;
use std::time::Instant;

use cellsim_io::checkpoint::{self, Checkpoint};
use cellsim_sim::{Config, Ended, Hooks, Runner, Simulation};

/// Wall time between checkpoints unless `--every` says otherwise.
const CHECKPOINT_EVERY_S: f64 = 600.0;

fn usage(msg: &str) -> ! {
    eprintln!(
        "{msg}\nusage: growth [CELLS >= 2] [THREADS] [--checkpoint DIR] [--every SECONDS] [--steps N [--reorder]]"
    );
    std::process::exit(2);
}

fn main() {
    cellsim_benches::kernels_from_environment();
    let mut positional = Vec::new();
    let mut dir: Option<PathBuf> = None;
    let mut every = CHECKPOINT_EVERY_S;
    let mut steps: Option<u64> = None;
    let mut reorder = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--steps" {
            let Some(n) = cellsim_benches::positive_value::<u64>(args.next()) else {
                usage("--steps needs a positive number of steps");
            };
            steps = Some(n);
        } else if a == "--reorder" {
            reorder = true;
        } else if a == "--every" {
            let Some(v) = cellsim_benches::positive_value::<f64>(args.next()) else {
                usage("--every needs a positive number of seconds");
            };
            every = v;
        } else if a == "--checkpoint" {
            let Some(d) = args.next() else {
                usage("--checkpoint needs a directory");
            };
            dir = Some(PathBuf::from(d));
        } else {
            positional.push(a);
        }
    }
    let target: usize = match positional.first().map(|s| s.parse()) {
        None => 10_000,
        Some(Ok(n)) if n >= 2 => n,
        Some(_) => usage(&format!(
            "CELLS must be an integer >= 2, not {:?}",
            positional[0]
        )),
    };
    if let Some(t) = positional.get(1) {
        let threads: usize = match t.parse() {
            Ok(n) if n > 0 => n,
            _ => usage(&format!("THREADS must be a positive integer, not {t:?}")),
        };
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .expect("the global thread pool is set once");
    }
    let mut config = Config::default();
    config.run.max_cells = std::num::NonZeroUsize::new(target);

    // Continue from DIR's newest checkpoint when there is one.
    let mut earlier_wall = 0.0;
    let mut node_steps = 0u64;
    let mut segments: Vec<String> = Vec::new();
    let mut sim = None;
    if let Some(d) = &dir {
        if let Err(e) = std::fs::create_dir_all(d) {
            usage(&format!("cannot create {}: {e}", d.display()));
        }
        if checkpoint::list(d).is_ok_and(|l| !l.is_empty()) {
            let (ckpt, path, rejected) = checkpoint::load_latest(d).unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(1);
            });
            for r in rejected {
                eprintln!("{r}");
            }
            let s = ckpt.restore("checkpoint").unwrap_or_else(|e| {
                eprintln!("{}: {e}", path.display());
                std::process::exit(1);
            });
            if s.config().run.max_cells != std::num::NonZeroUsize::new(target) {
                usage(&format!(
                    "{} holds a growth to {} cells, not {target}: use another directory",
                    d.display(),
                    s.config().run.max_cells.map_or(0, |n| n.get())
                ));
            }
            earlier_wall = ckpt
                .meta("growth_wall_seconds")
                .map_or(0.0, |v| v.parse().unwrap_or(0.0));
            node_steps = ckpt
                .meta("growth_node_steps")
                .map_or(0, |v| v.parse().unwrap_or(0));
            segments = ckpt
                .meta("growth_segments")
                .map(|v| v.split(';').map(String::from).collect())
                .unwrap_or_default();
            eprintln!(
                "continuing from {} (step {}, {} cells, {:.0} s of wall time before)",
                path.display(),
                s.step_count(),
                s.cells(),
                earlier_wall
            );
            sim = Some(s);
        }
    }
    if let Some(n) = steps {
        let Some(sim) = sim else {
            usage("--steps needs --checkpoint DIR holding a checkpoint to start from");
        };
        time_steps(sim, n, reorder);
        return;
    }
    if reorder {
        usage("--reorder goes with --steps");
    }
    let mut sim = sim.unwrap_or_else(|| Simulation::new(config));
    let threads = rayon::current_num_threads();
    eprintln!("growing one cell to {target} cells on {threads} threads");
    let started = Instant::now();
    let mut hooks = Growth {
        target,
        dir: dir.clone(),
        every,
        earlier_wall,
        segments: segments.clone(),
        segment_start_step: sim.step_count(),
        threads,
        started,
        last: Instant::now(),
        last_checkpoint: Instant::now(),
        last_jiffies: cellsim_benches::cpu_jiffies(),
    };
    let runner = Runner {
        until_step: u64::MAX,
        prior_node_steps: node_steps,
        ..Runner::until_step(u64::MAX)
    };
    let outcome = runner.run(&mut sim, &mut hooks);
    if outcome.ended != Ended::Completed {
        eprintln!(
            "the growth stopped at step {}: {:?}",
            sim.step_count(),
            outcome.ended
        );
        std::process::exit(1);
    }
    let node_steps = outcome.node_steps;
    let wall = earlier_wall + started.elapsed().as_secs_f64();
    segments.push(hooks.segment(&sim));
    hooks.save(&sim, wall, node_steps, &segments);
    if segments.len() > 1 {
        for s in &segments {
            println!("segment: {s}");
        }
    }
    println!(
        "{} cells after {} steps (t = {:.2}): {:.0} s wall, {:.3e} node-steps, {:.2} M node-steps/s, {} threads, {:.0} bytes per node, {} contact-list builds, {} in-place updates after divisions, {} around cells that moved too far",
        sim.cells(),
        sim.step_count(),
        sim.time(),
        wall,
        node_steps as f64,
        node_steps as f64 / wall / 1e6,
        threads,
        cellsim_benches::bytes_per_node(&sim),
        sim.field().list_builds(),
        sim.field().list_updates(),
        sim.field().list_motion_updates()
    );
}

/// Times `n` steps of `sim` (with its divisions and the blow-up check, as the growth takes
/// them) and prints what they did; writes nothing.
fn time_steps(mut sim: Simulation, n: u64, reorder: bool) {
    if reorder {
        let started = Instant::now();
        sim.reorder_cells();
        eprintln!(
            "reordered {} cells in {:.3} s",
            sim.cells(),
            started.elapsed().as_secs_f64()
        );
    }
    let (step, cells) = (sim.step_count(), sim.cells());
    let builds = sim.field().list_builds();
    let started = Instant::now();
    let outcome = Runner::until_step(step + n).run(&mut sim, &mut ());
    let wall = started.elapsed().as_secs_f64();
    if outcome.ended != Ended::Completed {
        eprintln!("stopped at step {}: {:?}", sim.step_count(), outcome.ended);
        std::process::exit(1);
    }
    println!(
        "{n} steps from step {step} ({cells} to {} cells) on {} threads: {wall:.2} s, {:.2} M node-steps/s, {} contact-list builds",
        sim.cells(),
        rayon::current_num_threads(),
        outcome.node_steps as f64 / wall / 1e6,
        sim.field().list_builds() - builds
    );
}

/// Progress lines every 30 s, checkpoints every `every` seconds of wall time, and the end at
/// `target` cells.
struct Growth {
    target: usize,
    dir: Option<PathBuf>,
    every: f64,
    earlier_wall: f64,
    segments: Vec<String>,
    segment_start_step: u64,
    threads: usize,
    started: Instant,
    last: Instant,
    last_checkpoint: Instant,
    /// Total and steal jiffies at the last progress line (`/proc/stat`, where there is one).
    last_jiffies: Option<(u64, u64)>,
}

impl Growth {
    fn segment(&self, sim: &Simulation) -> String {
        format!(
            "steps {}-{} on {} threads in {:.0} s",
            self.segment_start_step,
            sim.step_count(),
            self.threads,
            self.started.elapsed().as_secs_f64()
        )
    }

    fn save(&self, sim: &Simulation, wall: f64, node_steps: u64, segments: &[String]) {
        let Some(d) = &self.dir else { return };
        let mut ckpt = Checkpoint::of(sim);
        ckpt.set_meta("growth_wall_seconds", format!("{wall}"));
        ckpt.set_meta("growth_node_steps", node_steps.to_string());
        ckpt.set_meta("growth_segments", segments.join(";"));
        if let Err(e) = checkpoint::save(d, &ckpt, 2) {
            eprintln!("checkpoint not saved: {e}");
        }
    }
}

impl Hooks for Growth {
    fn progress(&mut self, sim: &Simulation, node_steps: u64) {
        let wall = self.earlier_wall + self.started.elapsed().as_secs_f64();
        if self.last.elapsed().as_secs_f64() >= 30.0 {
            self.last = Instant::now();
            // The hypervisor's share of the CPU time since the last line: a large one makes
            // the interval slow for reasons outside the run.
            let jiffies = cellsim_benches::cpu_jiffies();
            let steal = match (self.last_jiffies, jiffies) {
                (Some((t0, s0)), Some((t1, s1))) => format!(
                    "  steal {:.0} %",
                    100.0 * (s1 - s0) as f64 / (t1 - t0).max(1) as f64
                ),
                _ => String::new(),
            };
            self.last_jiffies = jiffies;
            eprintln!(
                "step {:>7}  t = {:6.2}  {:>6} cells  {:>7.0} s  {:.2} M node-steps/s{steal}",
                sim.step_count(),
                sim.time(),
                sim.cells(),
                wall,
                node_steps as f64 / wall / 1e6
            );
        }
        if self.dir.is_some() && self.last_checkpoint.elapsed().as_secs_f64() >= self.every {
            self.last_checkpoint = Instant::now();
            let mut all = self.segments.clone();
            all.push(self.segment(sim));
            self.save(sim, wall, node_steps, &all);
        }
    }

    fn done(&self, sim: &Simulation) -> bool {
        sim.cells() >= self.target
    }
}
