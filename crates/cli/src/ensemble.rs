//! `cellsim ensemble`: replicates of one configuration with seeds derived from a master seed,
//! run in parallel, skipping finished ones; one combined `run,t,x,y` file of cell centres; a
//! batch-scheduler (Slurm) job-array script for clusters.

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use crate::exit::{Exit, Failure};
use crate::resume::{
    CHECKPOINTS, blow_up_records, describe, describe_differences, describe_io, reopen, write_json,
    write_whole,
};
use crate::run::RunOverrides;
use cellsim_io::checkpoint::{self, Checkpoint};
use cellsim_io::lock::DirLock;
use cellsim_io::output::AppendFile;
use cellsim_io::output::{
    AtomicFile, Outline, TIMESERIES_HEADER, convex_hull, render_top_view, save_png,
    write_timeseries_rows,
};
use cellsim_sim::ensemble::replicate_config;
use cellsim_sim::{Config, Ended, HookError, Hooks, Runner, Simulation, presets};

/// Arguments shared by `cellsim ensemble` and `cellsim study`.
#[derive(clap::Args, Debug, Clone)]
pub struct EnsembleArgs {
    /// Configuration file (TOML); its `run.seed` is the master seed. Or use --preset.
    pub config: Option<PathBuf>,
    /// A named preset instead of a CONFIG (`cellsim presets` lists them).
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// Number of replicates.
    #[arg(long, default_value_t = 10)]
    pub runs: u64,
    /// Output directory: DIR/run-000, DIR/run-001, ..., DIR/centres.csv.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Run only replicate K (0-based), for example as one task of a job array.
    #[arg(long)]
    pub only_run: Option<u64>,
    /// Write a Slurm job-array script to FILE (one replicate per array task, then a dependent
    /// analysis job) instead of running.
    #[arg(long)]
    pub emit_slurm: Option<PathBuf>,
    /// Total worker threads (default: all cores).
    #[arg(long, short = 'j')]
    pub threads: Option<usize>,
    /// Replicates run at the same time (default: one per thread, the fastest split measured on
    /// 2 cores); the threads are shared out between them. Results never depend on it.
    #[arg(long)]
    pub parallel: Option<usize>,
    /// Overrides of the configuration's `[run]` section.
    #[command(flatten)]
    pub overrides: RunOverrides,
    /// Also write every node's position (`run,t,x,y`, readable by `cellsim analyze`) at the
    /// times of the replicate pictures, as DIR/run-K/nodes-stepNNNNNNNNN.csv: fronts from the
    /// cells' outlines beside those from their centres.
    #[arg(long)]
    pub node_snapshots: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Name of the master configuration written into the ensemble directory.
pub const MASTER_CONFIG: &str = "ensemble.toml";
/// Name of the combined cell-centre file.
pub const CENTRES: &str = "centres.csv";
/// Most replicates an ensemble may have: each is a folder of its own, and a campaign of more is
/// better split into several ensembles.
pub const MAX_RUNS: u64 = 100_000;

/// Fractions of the run at which replicate pictures are drawn.
pub const PICTURE_FRACTIONS: [(u64, u64); 4] = [(1, 4), (1, 2), (3, 4), (1, 1)];

/// The master configuration from a file or a preset, with the command-line overrides applied.
pub fn master_config(args: &EnsembleArgs) -> Result<(Config, String), String> {
    let (mut config, source) =
        crate::run::config_or_preset(args.preset.as_deref(), args.config.as_deref())?;
    args.overrides.apply(&mut config);
    config.validate(&source).map_err(|e| e.to_string())?;
    crate::run::preflight(&config, &source)?;
    Ok((config, source))
}

/// Directory of replicate `k`.
pub fn replicate_dir(out: &Path, k: u64) -> PathBuf {
    out.join(format!("run-{k:03}"))
}

/// A whole-file write error: a failure while running, naming the file.
fn err(e: cellsim_io::output::OutputError) -> Failure {
    Failure::failed(describe(e))
}

/// A write error of `p`: a failure while running, naming the file.
fn ioerr(p: &Path) -> impl Fn(std::io::Error) -> Failure + '_ {
    move |e| Failure::failed(describe_io(p, &e))
}

/// Whether replicate `k` finished with exactly this configuration.
fn finished(dir: &Path, config: &Config) -> bool {
    let done = std::fs::read_to_string(dir.join("run.json"))
        .map(|s| s.contains("\"ended\": \"completed\""))
        .unwrap_or(false);
    done && same_config(&dir.join("config.toml"), config)
}

/// Whether the TOML file at `path` holds exactly `config` (compared as configurations, so that
/// a file written by another version of the program, with keys in another order or defaults
/// written out, still matches).
fn same_config(path: &Path, config: &Config) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|s| Config::from_toml(&s, &path.display().to_string()).ok())
        .is_some_and(|c| &c == config)
}

/// Writes the master configuration, refusing a directory that holds another ensemble (naming
/// the keys that differ).
fn claim_dir(out: &Path, master: &Config) -> Result<PathBuf, Failure> {
    let path = out.join(MASTER_CONFIG);
    let theirs = |path: PathBuf| -> Result<PathBuf, Failure> {
        if same_config(&path, master) {
            return Ok(path);
        }
        let shown = path.display().to_string();
        let why = match std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|t| Config::from_toml(&t, &shown).map_err(|e| e.to_string()))
        {
            Ok(c) => describe_differences(&c.differences(master), MASTER_CONFIG, "this command"),
            Err(e) => format!("{shown} cannot be read as a configuration: {e}"),
        };
        Err(format!(
            "{} holds an ensemble of another configuration ({why}); use another --out, or the \
             ensemble's own configuration and options",
            out.display()
        )
        .into())
    };
    if path.exists() {
        return theirs(path);
    }
    let mut f = AtomicFile::create(&path).map_err(err)?;
    f.write_all(master.to_toml().as_bytes()).map_err(err)?;
    // Tasks of a job array start at once: the first to finish names the ensemble; the others
    // then check that it is theirs.
    if f.finish_new().map_err(err)? {
        Ok(path)
    } else {
        theirs(path)
    }
}

/// Outlines of the cells (red) and pins (blue) of a simulation, seen from above.
pub fn outlines_with_pins(sim: &Simulation) -> Vec<Outline> {
    let mut out = Vec::new();
    if let Some(pins) = sim.pins() {
        let mut shape: Vec<[f64; 2]> = pins.shape().iter().map(|o| [o[0], o[1]]).collect();
        let hull = convex_hull(&mut shape);
        for c in pins.centres() {
            out.push(Outline {
                hull: hull.iter().map(|h| [c[0] + h[0], c[1] + h[1]]).collect(),
                colour: [70, 110, 230],
            });
        }
    }
    let n = sim.nodes();
    for c in 0..n.cells() {
        let mut pts: Vec<[f64; 2]> = cellsim_forces_range(c).map(|i| [n.x[i], n.y[i]]).collect();
        out.push(Outline {
            hull: convex_hull(&mut pts),
            colour: [225, 60, 50],
        });
    }
    out
}

fn cellsim_forces_range(c: usize) -> std::ops::Range<usize> {
    c * 180..(c + 1) * 180
}

fn save_picture(sim: &Simulation, path: &Path) -> Result<(), Failure> {
    let (w, h, img) = render_top_view(&outlines_with_pins(sim), 900);
    save_png(path, w, h, &img).map_err(err)?;
    Ok(())
}

/// File name of the node snapshot at step `s` (`--node-snapshots`).
pub fn node_snapshot_name(s: u64) -> String {
    format!("nodes-step{s:09}.csv")
}

/// Name of the divisions file of a replicate.
pub const DIVISIONS: &str = "divisions.csv";

fn save_node_snapshot(sim: &Simulation, k: u64, path: &Path) -> Result<(), Failure> {
    let mut f = AtomicFile::create(path).map_err(err)?;
    let w = f.writer();
    let n = sim.nodes();
    let t = sim.time();
    writeln!(w, "run,t,x,y").map_err(ioerr(path))?;
    for i in 0..n.len() {
        writeln!(w, "{k},{t},{},{}", n.x[i], n.y[i]).map_err(ioerr(path))?;
    }
    f.finish().map_err(err)?;
    Ok(())
}

/// Cell cycles of a replicate from its divisions file: the mean time from a cell's birth (its
/// mother's division) to its own division, and how many cells were both born and divided
/// within the run. Cells still growing at the end are not counted, so long cycles are
/// under-represented in a short run.
pub fn mean_cycle(dir: &Path) -> Option<(f64, usize)> {
    let text = std::fs::read_to_string(dir.join(DIVISIONS)).ok()?;
    let mut born = std::collections::HashMap::new();
    let (mut sum, mut n) = (0.0, 0usize);
    for line in text.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        if v.len() < 5 {
            continue;
        }
        let (Ok(t), Ok(m)) = (v[1].parse::<f64>(), v[2].parse::<u64>()) else {
            continue;
        };
        if let Some(b) = born.remove(&m) {
            sum += t - b;
            n += 1;
        }
        for d in &v[3..5] {
            if let Ok(d) = d.parse::<u64>() {
                born.insert(d, t);
            }
        }
    }
    (n > 0).then(|| (sum / n as f64, n))
}

/// Writes every division of a run: `step,t,mother,daughter1,daughter2`.
fn save_divisions(sim: &Simulation, path: &Path) -> Result<(), Failure> {
    let mut f = AtomicFile::create(path).map_err(err)?;
    let w = f.writer();
    let dt = sim.config().run.dt;
    writeln!(w, "step,t,mother,daughter1,daughter2").map_err(ioerr(path))?;
    for e in sim.events() {
        writeln!(
            w,
            "{},{},{},{},{}",
            e.step,
            e.step as f64 * dt,
            e.mother,
            e.daughters[0],
            e.daughters[1]
        )
        .map_err(ioerr(path))?;
    }
    f.finish().map_err(err)?;
    Ok(())
}

/// Picture file name of replicate pictures at step `s`.
pub fn picture_name(s: u64) -> String {
    format!("colony-step{s:09}.png")
}

/// Steps between the checkpoints of a replicate: about 20 per run, on output steps.
fn checkpoint_every(steps: u64, output_every: u64) -> u64 {
    let every = output_every.max(1);
    every * (steps / every / 20).max(1)
}

/// The newest good checkpoint of replicate `k` if it belongs to exactly `config` and records
/// its time-series length; anything else means starting over: `Err(None)` when there is no
/// checkpoint at all, `Err(Some(why))` when there are checkpoints that cannot be used.
fn resumable(dir: &Path, config: &Config) -> Result<(Checkpoint, u64), Option<String>> {
    let ckdir = dir.join(CHECKPOINTS);
    if checkpoint::list(&ckdir).map_or(true, |l| l.is_empty()) {
        return Err(None);
    }
    let (ck, path, _) = checkpoint::load_latest(&ckdir).map_err(|e| Some(e.to_string()))?;
    let shown = path.display();
    let len = ck
        .meta("len.timeseries")
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| Some(format!("{shown} does not record the time-series length")))?;
    match Config::from_toml(&ck.state.config_toml, &shown.to_string()) {
        Ok(c) if &c == config => Ok((ck, len)),
        Ok(c) => Err(Some(format!(
            "{shown} belongs to another configuration: {}",
            describe_differences(&c.differences(config), "the checkpoint", "this ensemble")
        ))),
        Err(e) => Err(Some(e.to_string())),
    }
}

/// What a replicate writes at the points of the run loop: time-series rows, pictures and node
/// snapshots at their fractions of the run, checkpoints.
struct ReplicateHooks<'a> {
    k: u64,
    dir: &'a Path,
    ts: &'a mut AppendFile,
    tpath: &'a Path,
    every: u64,
    steps: u64,
    pictures: &'a [u64],
    node_snapshots: bool,
    ckdir: &'a Path,
    prior_wall: f64,
    started: Instant,
}

impl Hooks for ReplicateHooks<'_> {
    fn after_step(&mut self, sim: &Simulation) -> Result<(), HookError> {
        let s = sim.step_count();
        let message = |f: Failure| HookError::Output(f.message);
        if s.is_multiple_of(self.every) || s == self.steps {
            write_timeseries_rows(&mut *self.ts, self.k, sim)
                .map_err(ioerr(self.tpath))
                .map_err(message)?;
        }
        if self.pictures.contains(&s) {
            save_picture(sim, &self.dir.join(picture_name(s))).map_err(message)?;
            if self.node_snapshots {
                save_node_snapshot(sim, self.k, &self.dir.join(node_snapshot_name(s)))
                    .map_err(message)?;
            }
        }
        Ok(())
    }

    fn checkpoint(&mut self, sim: &Simulation, _node_steps: u64) -> Result<(), HookError> {
        let mut ck = Checkpoint::of(sim);
        ck.set_meta(
            "len.timeseries",
            self.ts
                .sync()
                .map_err(|e| HookError::Checkpoint(describe(e)))?
                .to_string(),
        );
        let wall = self.prior_wall + self.started.elapsed().as_secs_f64();
        ck.set_meta("wall_seconds", format!("{wall:?}"));
        checkpoint::save(self.ckdir, &ck, 2)
            .map(|_| ())
            .map_err(|e| HookError::Checkpoint(e.to_string()))
    }
}

/// Runs replicate `k` of `master` into its directory. A replicate interrupted earlier continues
/// from its newest checkpoint (saved about 20 times per run; the result is bit-identical to an
/// uninterrupted run); otherwise it starts from the beginning, replacing partial files. Returns
/// the wall time of this attempt. However it ends, its `run.json` says how (completed,
/// interrupted, blow-up or error) and its time series is whole; a blow-up also leaves the state
/// in `blowup-snapshot.csv`.
pub fn run_replicate(
    master: &Config,
    k: u64,
    out: &Path,
    node_snapshots: bool,
    stop: &AtomicBool,
) -> Result<f64, Failure> {
    let config = replicate_config(master, k);
    let dir = replicate_dir(out, k);
    std::fs::create_dir_all(&dir)
        .map_err(|e| Failure::failed(format!("cannot create {}: {e}", dir.display())))?;
    // Held while the replicate runs: two tasks given the same replicate cannot both write it.
    let _lock = crate::out_dir::lock_dir(&dir, true)?;
    let _ = std::fs::remove_file(dir.join("run.json"));
    let ckdir = dir.join(CHECKPOINTS);
    checkpoint::remove_stale_temporaries(&ckdir);
    AtomicFile::remove_stale(&dir, |_| true);
    let started = Instant::now();
    let steps = config.run.steps;
    let every = config.run.output_every;
    let ck_every = checkpoint_every(steps, every);
    let tpath = dir.join("timeseries.csv");
    let (mut sim, mut ts, prior_wall) = match resumable(&dir, &config) {
        Ok((ck, len)) => {
            let sim =
                cellsim_io::build::simulation_from_checkpoint(&ck).map_err(|e| e.to_string())?;
            let ts = reopen(&tpath, len)?;
            let wall = ck.meta("wall_seconds").and_then(|v| v.parse().ok());
            (sim, ts, wall.unwrap_or(0.0))
        }
        Err(why) => {
            if let Some(why) = why {
                eprintln!("replicate {k}: cannot continue ({why}); starting it over");
            }
            let _ = std::fs::remove_dir_all(&ckdir);
            write_whole(&dir.join("config.toml"), config.to_toml().as_bytes())?;
            let sim = cellsim_io::build::new_simulation(config).map_err(|e| e.to_string())?;
            let ppath = dir.join("pins.csv");
            let mut pins = String::from("pin,x,y,z\n");
            for (i, c) in sim.pin_centres().iter().enumerate() {
                pins.push_str(&format!("{i},{},{},{}\n", c[0], c[1], c[2]));
            }
            write_whole(&ppath, pins.as_bytes())?;
            let mut ts = AppendFile::create(&tpath).map_err(err)?;
            writeln!(ts, "{TIMESERIES_HEADER}").map_err(ioerr(&tpath))?;
            write_timeseries_rows(&mut ts, k, &sim).map_err(ioerr(&tpath))?;
            save_picture(&sim, &dir.join(picture_name(0)))?;
            if node_snapshots {
                save_node_snapshot(&sim, k, &dir.join(node_snapshot_name(0)))?;
            }
            (sim, ts, 0.0)
        }
    };
    std::fs::create_dir_all(&ckdir)
        .map_err(|e| Failure::failed(format!("cannot create {}: {e}", ckdir.display())))?;
    let pictures: Vec<u64> = PICTURE_FRACTIONS
        .iter()
        .map(|(a, b)| steps * a / b)
        .collect();
    let mut hooks = ReplicateHooks {
        k,
        dir: &dir,
        ts: &mut ts,
        tpath: &tpath,
        every,
        steps,
        pictures: &pictures,
        node_snapshots,
        ckdir: &ckdir,
        prior_wall,
        started,
    };
    let runner = Runner {
        until_step: steps,
        max_speed: cellsim_sim::runner::max_speed_for(sim.config()),
        check_blow_up: true,
        checkpoint_every: ck_every,
        checkpoint_at_end: false,
        stop: Some(stop),
        prior_node_steps: 0,
    };
    let ended = runner.run(&mut sim, &mut hooks).ended;
    let wall = prior_wall + started.elapsed().as_secs_f64();
    let rpath = dir.join("run.json");
    let summary = |sim: &Simulation, ended: &str, message: &str| {
        serde_json::json!({
            "replicate": k,
            "seed": sim.config().run.seed,
            "master_seed": master.run.seed,
            "steps_requested": steps,
            "steps_done": sim.step_count(),
            "time": sim.time(),
            "cells": sim.cells(),
            "pins": sim.pin_centres().len(),
            "divisions": sim.events().len(),
            "wall_seconds": wall,
            "threads": rayon::current_num_threads(),
            "ended": ended,
            "message": message,
        })
    };
    // The run.json of a replicate that did not complete, and the failure to report; the time
    // series is renamed whole where it could be written to its end.
    let not_completed = |ts: AppendFile, ended: &str, failure: Failure| -> Failure {
        let mut message = failure.message;
        if ended != "error"
            && let Err(e) = ts.finish()
        {
            message.push_str(&format!("; {}", describe(e)));
        }
        if let Err(e) = write_json(&rpath, &summary(&sim, ended, &message)) {
            message.push_str(&format!("; {}", e.message));
        }
        Failure::new(failure.exit, message)
    };
    match ended {
        Ended::Completed => {}
        Ended::Stopped => {
            let f = Failure::interrupted(format!(
                "replicate {k} stopped at step {} of {steps}; run the same command again to \
                 continue it from its last checkpoint",
                sim.step_count()
            ));
            return Err(not_completed(ts, "interrupted", f));
        }
        Ended::BlowUp { cell, node, what } => {
            let f = Failure::new(
                Exit::BlowUp,
                format!(
                    "replicate {k}: numerical blow-up at step {}: cell {} (index {cell}), node \
                     {node}: {what}{}",
                    sim.step_count(),
                    sim.ids()[cell],
                    blow_up_records(&sim, &dir, &ckdir)
                ),
            );
            return Err(not_completed(ts, "blow-up", f));
        }
        Ended::Failed(e) => {
            let f = Failure::failed(format!(
                "replicate {k}: {e}; run the same command again, once there is room, to continue \
                 it from its last checkpoint"
            ));
            return Err(not_completed(ts, "error", f));
        }
    }
    ts.finish().map_err(err)?;
    save_divisions(&sim, &dir.join(DIVISIONS))?;
    write_json(&rpath, &summary(&sim, "completed", ""))?;
    let _ = std::fs::remove_dir_all(&ckdir);
    Ok(wall)
}

/// Runs the replicates `todo` of `master`, `parallel` at a time with `threads` threads shared
/// out between them. Every replicate that does not complete is reported; the command exits
/// with the worst of their kinds ([`Exit::worst`]).
pub fn run_replicates(
    master: &Config,
    todo: &[u64],
    out: &Path,
    threads: usize,
    parallel: usize,
    node_snapshots: bool,
    quiet: bool,
    stop: &AtomicBool,
) -> Result<(), Failure> {
    let parallel = parallel.clamp(1, todo.len().max(1));
    let per = (threads / parallel).max(1);
    let next = AtomicUsize::new(0);
    let ran = AtomicUsize::new(0);
    let errors: Mutex<Vec<Failure>> = Mutex::new(Vec::new());
    let push = |f: Failure| errors.lock().unwrap_or_else(|p| p.into_inner()).push(f);
    std::thread::scope(|scope| {
        for _ in 0..parallel {
            scope.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new().num_threads(per).build() {
                    Ok(p) => p,
                    Err(e) => {
                        push(Failure::failed(format!("cannot start {per} threads: {e}")));
                        return;
                    }
                };
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= todo.len() || stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let k = todo[i];
                    ran.fetch_add(1, Ordering::SeqCst);
                    match pool.install(|| run_replicate(master, k, out, node_snapshots, stop)) {
                        Ok(wall) => {
                            if !quiet {
                                eprintln!(
                                    "replicate {k} finished in {wall:.1} s on {per} thread(s)"
                                );
                            }
                        }
                        Err(e) => push(e),
                    }
                }
            });
        }
    });
    let errors = errors.into_inner().unwrap_or_else(|p| p.into_inner());
    if errors.is_empty() && ran.load(Ordering::SeqCst) < todo.len() {
        return Err(Failure::interrupted(
            "stopped before every replicate ran; run the same command again to run the rest",
        ));
    }
    match Exit::worst(errors.iter().map(|f| f.exit)) {
        None => Ok(()),
        Some(exit) => {
            let text: Vec<String> = errors.into_iter().map(|f| f.message).collect();
            Err(Failure::new(exit, text.join("\n")))
        }
    }
}

/// Writes DIR/centres.csv (`run,t,x,y`, cell centres of every replicate at every output time)
/// from the replicates' time series.
pub fn combine(out: &Path, runs: u64) -> Result<PathBuf, Failure> {
    let path = out.join(CENTRES);
    let mut f = AtomicFile::create(&path).map_err(err)?;
    writeln!(f.writer(), "run,t,x,y").map_err(ioerr(&path))?;
    for k in 0..runs {
        let tpath = replicate_dir(out, k).join("timeseries.csv");
        let read =
            |e: std::io::Error| Failure::failed(format!("cannot read {}: {e}", tpath.display()));
        let file = std::fs::File::open(&tpath).map_err(read)?;
        let mut lines = std::io::BufReader::new(file).lines();
        let header = lines.next().transpose().map_err(read)?.unwrap_or_default();
        let cols: Vec<&str> = header.split(',').collect();
        let idx = |name: &str| {
            cols.iter().position(|c| *c == name).ok_or_else(|| {
                Failure::failed(format!(
                    "{}: no column '{name}' in the header '{header}'",
                    tpath.display()
                ))
            })
        };
        let (ir, it, ix, iy) = (idx("run")?, idx("t")?, idx("x")?, idx("y")?);
        for line in lines {
            let line = line.map_err(read)?;
            let v: Vec<&str> = line.split(',').collect();
            if v.len() < cols.len() {
                continue;
            }
            writeln!(f.writer(), "{},{},{},{}", v[ir], v[it], v[ix], v[iy])
                .map_err(ioerr(&path))?;
        }
    }
    f.finish().map_err(err)
}

fn shell_quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', "'\\''"))
}

/// Writes a Slurm job-array script: `bash FILE` submits the array (one replicate per task) and a
/// dependent analysis job; Slurm runs the same file with `task` or `analyse`.
pub fn emit_slurm(
    file: &Path,
    master_path: &Path,
    out: &Path,
    runs: u64,
    master: &Config,
    study: bool,
) -> Result<(), Failure> {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the cellsim executable: {e}"))?;
    let est =
        presets::estimate_node_steps(master, 1.8) / presets::NODE_STEPS_PER_CORE_SECOND / 3600.0;
    // 4 cores per task; a 3x margin, since 4 threads on one replicate do less per core than the
    // one-thread replicates the speed was measured with.
    let hours = ((est / 4.0) * 3.0 + 1.0).ceil() as u64;
    let analysis = if study {
        format!(
            "\"$CELLSIM\" study \"$CONFIG\" --runs {runs} --out \"$OUT\" -j \"${{SLURM_CPUS_PER_TASK:-1}}\""
        )
    } else {
        // The extraction `cellsim study` uses: columns of the initial line's spacing over the
        // box for a linear colony (periodic or open as the box), angular bins of that arc
        // length for a radial one.
        let extraction = match presets::Geometry::of(master) {
            presets::Geometry::Linear => format!(
                " --dx {} --x-range {}:{}{}",
                master.layout.spacing.max(0.5),
                master.domain.x.lo,
                master.domain.x.hi,
                if master.domain.x.boundary == cellsim_sim::config::Boundary::Periodic {
                    ""
                } else {
                    " --open"
                }
            ),
            presets::Geometry::Radial => {
                format!(" --arc-length {}", master.layout.spacing.max(0.5))
            }
        };
        format!(
            "\"$CELLSIM\" ensemble \"$CONFIG\" --runs {runs} --out \"$OUT\" -j \"${{SLURM_CPUS_PER_TASK:-1}}\" && \"$CELLSIM\" analyze \"$OUT/{CENTRES}\" --geometry {}{extraction} --out \"$OUT/analysis\"",
            presets::Geometry::of(master).name()
        )
    };
    let text = format!(
        r#"#!/bin/bash
# cellsim ensemble of {runs} replicates as a Slurm job array, then a dependent analysis job.
# Submit with:  bash {file}
# Slurm runs this same file as `{file} task` (one replicate per array task, replicate =
# SLURM_ARRAY_TASK_ID) and `{file} analyse` once every task has finished.
#SBATCH --job-name=cellsim
#SBATCH --cpus-per-task=4
#SBATCH --time={hours}:00:00
#SBATCH --output={out}/slurm-%x-%A_%a.out
set -euo pipefail
CELLSIM=${{CELLSIM:-{exe}}}
CONFIG={config}
OUT={outq}
case "${{1:-submit}}" in
  task)
    exec "$CELLSIM" ensemble "$CONFIG" --runs {runs} --out "$OUT" --only-run "${{SLURM_ARRAY_TASK_ID:?not inside a job array}}" -j "${{SLURM_CPUS_PER_TASK:-1}}"
    ;;
  analyse)
    {analysis}
    ;;
  submit)
    mkdir -p "$OUT"
    jid=$(sbatch --parsable --array=0-{last} "$0" task)
    sbatch --dependency=afterok:"${{jid%%;*}}" --job-name=cellsim-analysis "$0" analyse
    ;;
  *)
    echo "usage: $0 [submit|task|analyse]" >&2
    exit 2
    ;;
esac
"#,
        file = file.display(),
        out = abs(out).display(),
        exe = shell_quote(&exe),
        config = shell_quote(&abs(master_path)),
        outq = shell_quote(&abs(out)),
        last = runs.saturating_sub(1),
    );
    write_whole(file, text.as_bytes())?;
    Ok(())
}

/// Runs an ensemble (every replicate, or `--only-run`), then writes the combined centres.
/// Returns the master configuration and, when all replicates are done, the combined file. A
/// whole ensemble holds its folder's lock alone; the tasks of a job array (`--only-run`) share
/// it, and each locks its replicate's folder.
pub fn run_ensemble(
    args: &EnsembleArgs,
    stop: Arc<AtomicBool>,
    study: bool,
) -> Result<(Config, Option<PathBuf>, Option<DirLock>), Failure> {
    if args.runs == 0 {
        return Err("--runs must be at least 1".into());
    }
    if args.runs > MAX_RUNS {
        return Err(format!(
            "--runs {}: at most {MAX_RUNS} replicates in one ensemble (split a larger campaign \
             into several ensembles, each with its own --out and seed)",
            args.runs
        )
        .into());
    }
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    crate::exit::check_threads("-j/--threads", threads)?;
    let parallel = args.parallel.unwrap_or(threads);
    crate::exit::check_threads("--parallel", parallel)?;
    let (master, _source) = master_config(args)?;
    crate::out_dir::create_out_dir(&args.out, "--out")?;
    if let Some(file) = &args.emit_slurm {
        let master_path = claim_dir(&args.out, &master)?;
        emit_slurm(file, &master_path, &args.out, args.runs, &master, study)?;
        if !args.quiet {
            eprintln!(
                "wrote {}: submit it with `bash {}` ({} array tasks, then the analysis)",
                file.display(),
                file.display(),
                args.runs
            );
        }
        return Ok((master, None, None));
    }
    let lock = crate::out_dir::lock_dir(&args.out, args.only_run.is_none())?;
    claim_dir(&args.out, &master)?;
    let all: Vec<u64> = match args.only_run {
        Some(k) if k >= args.runs => {
            return Err(format!(
                "--only-run {k} is not a replicate; expected 0..{}",
                args.runs - 1
            )
            .into());
        }
        Some(k) => vec![k],
        None => (0..args.runs).collect(),
    };
    let todo: Vec<u64> = all
        .iter()
        .copied()
        .filter(|&k| !finished(&replicate_dir(&args.out, k), &replicate_config(&master, k)))
        .collect();
    if !args.quiet && todo.len() < all.len() {
        eprintln!(
            "{} replicate(s) already finished, skipped",
            all.len() - todo.len()
        );
    }
    if !todo.is_empty() {
        run_replicates(
            &master,
            &todo,
            &args.out,
            threads,
            parallel,
            args.node_snapshots,
            args.quiet,
            &stop,
        )?;
    }
    if args.only_run.is_some() {
        return Ok((master, None, lock));
    }
    let centres = combine(&args.out, args.runs)?;
    if !args.quiet {
        eprintln!("combined cell centres: {}", centres.display());
    }
    Ok((master, Some(centres), lock))
}

/// Runs `cellsim ensemble`.
pub fn run(args: &EnsembleArgs, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    run_ensemble(args, stop, false).map(|_| ())
}
