//! What `cellsim run` and `cellsim resume DIR` do around a run's folder
//! ([`cellsim_io::run_dir::RunDir`], which writes the outputs, checkpoints and `run.json`): the
//! progress bar or lines, and what is printed when the run ends.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use cellsim_io::checkpoint::Checkpoint;
use cellsim_io::run_dir::{self, ErrorKind, Plan, RunDir, RunEnd, RunError};
use cellsim_sim::{Config, HookError, Hooks, Simulation};
use indicatif::{ProgressBar, ProgressStyle};

use crate::exit::{Exit, Failure};

impl From<RunError> for Failure {
    fn from(e: RunError) -> Failure {
        let exit = match e.kind {
            ErrorKind::Invalid => Exit::Invalid,
            ErrorKind::Failed => Exit::Failed,
            ErrorKind::BlowUp => Exit::BlowUp,
            ErrorKind::Interrupted => Exit::Interrupted,
        };
        Failure::new(exit, e.message)
    }
}

/// Writes `bytes` to `path` as a whole: the file has its name only when complete. An error is
/// a failure while running, naming the file.
pub(crate) fn write_whole(path: &Path, bytes: &[u8]) -> Result<PathBuf, Failure> {
    run_dir::write_whole(path, bytes).map_err(Failure::from)
}

/// How a run is started.
pub enum Start {
    /// A fresh run of a configuration.
    Fresh(Box<Config>, Plan),
    /// A continuation from a checkpoint (with the path it was loaded from).
    Resume(Box<Checkpoint>, PathBuf),
}

/// How often a progress line is printed where stderr is not a terminal (a batch job's log).
pub const PROGRESS_LINE_SECONDS: f64 = 60.0;

/// Runs (or continues) a simulation into `out`.
pub fn execute(
    out: &Path,
    start: Start,
    quiet: bool,
    stop: Arc<AtomicBool>,
) -> Result<(), Failure> {
    let (mut run, mut sim) = match start {
        Start::Fresh(config, plan) => RunDir::start(out, *config, plan)?,
        Start::Resume(ck, path) => RunDir::resume(out, &ck, &path, None)?,
    };
    let steps = run.plan().steps;
    // Without a terminal (a batch job's log) a plain line every PROGRESS_LINE_SECONDS instead.
    let lines = !quiet && !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let bar = if quiet || lines {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(steps);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps  {msg}  (ETA {eta})",
            )
            .expect("valid template"),
        );
        b.set_position(sim.step_count());
        b
    };
    let runner = run.runner(Some(&stop));
    let prior_node_steps = run.prior_node_steps();
    let mut hooks = Progress {
        run: &mut run,
        steps,
        prior_node_steps,
        started: Instant::now(),
        start_step: sim.step_count(),
        bar: &bar,
        lines,
        last_line: Instant::now(),
        last: (Instant::now(), prior_node_steps),
    };
    let outcome = runner.run(&mut sim, &mut hooks);
    bar.finish_and_clear();
    let checkpointed = run.plan().checkpoint_every > 0;
    let done = run.finish(&sim, outcome)?;
    let how = match done.end {
        RunEnd::Interrupted => "interrupted at",
        RunEnd::Completed => "finished",
    };
    eprintln!(
        "{how} step {} (t = {:.3}): {} cells after {} divisions, {:.1} s, {:.2}M node-steps/s on {} threads",
        sim.step_count(),
        sim.time(),
        sim.cells(),
        sim.events().len(),
        done.wall_seconds,
        done.node_steps as f64 / done.wall_seconds.max(1e-9) / 1e6,
        rayon::current_num_threads()
    );
    eprintln!("output in {}:", out.display());
    for p in &done.written {
        eprintln!("  {}", p.display());
    }
    if done.end == RunEnd::Interrupted {
        if checkpointed {
            eprintln!(
                "continue it with `cellsim resume {}` (from its last checkpoint)",
                out.display()
            );
        }
        return Err(Failure::new(Exit::Interrupted, ""));
    }
    Ok(())
}

/// Seconds as h:mm:ss.
fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// Arguments of `cellsim resume`.
#[derive(clap::Args, Debug)]
pub struct ResumeArgs {
    /// The output directory of a run started with `--checkpoint-every`.
    pub dir: PathBuf,
    /// Worker threads (default: all cores). Results are identical for any value.
    #[arg(long, short = 'j', value_parser = crate::exit::parse_threads)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The run folder's hooks with the progress bar or lines of `run` and `resume`.
struct Progress<'a> {
    run: &'a mut RunDir,
    steps: u64,
    prior_node_steps: u64,
    started: Instant,
    start_step: u64,
    bar: &'a ProgressBar,
    lines: bool,
    last_line: Instant,
    last: (Instant, u64),
}

impl Hooks for Progress<'_> {
    fn after_step(&mut self, sim: &Simulation) -> Result<(), HookError> {
        self.run.after_step(sim)
    }

    fn checkpoint(&mut self, sim: &Simulation, node_steps: u64) -> Result<(), HookError> {
        self.run.checkpoint(sim, node_steps)
    }

    fn progress(&mut self, sim: &Simulation, node_steps: u64) {
        let (s, steps) = (sim.step_count(), self.steps);
        if s % 50 != 0 && s != steps {
            return;
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last.0).as_secs_f64();
        if dt > 0.5 || s == steps {
            let rate = (node_steps - self.last.1) as f64 / dt.max(1e-9);
            self.bar.set_message(format!(
                "{} cells, {:.2}M node-steps/s",
                sim.cells(),
                rate / 1e6
            ));
            self.last = (now, node_steps);
        }
        self.bar.set_position(s);
        if self.lines
            && (self.last_line.elapsed().as_secs_f64() >= PROGRESS_LINE_SECONDS || s == steps)
        {
            let elapsed = self.started.elapsed().as_secs_f64();
            let done = (s - self.start_step) as f64;
            let left = elapsed / done.max(1.0) * (steps - s) as f64;
            eprintln!(
                "step {s}/{steps} ({:.1}%), t = {:.3}, {} cells, {:.2}M node-steps/s, {} left",
                100.0 * s as f64 / steps.max(1) as f64,
                sim.time(),
                sim.cells(),
                (node_steps - self.prior_node_steps) as f64 / elapsed.max(1e-9) / 1e6,
                clock(left)
            );
            self.last_line = Instant::now();
        }
    }
}

/// Runs `cellsim resume`.
pub fn resume(args: &ResumeArgs, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    run_dir::resumable(&args.dir)?;
    // Held until the run ends: no other run or resume may write here meanwhile.
    let _lock = crate::out_dir::lock_dir(&args.dir, true)?;
    let r = run_dir::load_for_resume(&args.dir)?;
    for w in &r.rejected {
        eprintln!("warning: {w}");
    }
    if !args.quiet {
        if r.at_end {
            eprintln!(
                "the run reached its last step (checkpoint {}, {} cells) but did not write all \
                 of its final outputs; writing them now",
                r.path.display(),
                r.checkpoint.cells()
            );
        } else {
            eprintln!(
                "resuming from {} (step {}, {} cells)",
                r.path.display(),
                r.checkpoint.state.step,
                r.checkpoint.cells()
            );
        }
    }
    execute(
        &args.dir,
        Start::Resume(Box::new(r.checkpoint), r.path),
        args.quiet,
        stop,
    )
}
