//! `cellsim ensemble`: replicates of one configuration with seeds derived from a master seed,
//! run in parallel, skipping finished ones; one combined `run,t,x,y` file of cell centres; a
//! batch-scheduler (Slurm) job-array script for clusters.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::exit::Failure;
use crate::resume::write_whole;
use crate::run::RunOverrides;
use cellsim_io::lock::DirLock;
use cellsim_sim::Config;

/// Arguments of `cellsim ensemble`.
#[derive(clap::Args, Debug, Clone)]
pub struct EnsembleArgs {
    /// Configuration file (TOML); its `run.seed` is the master seed. Or use --preset.
    pub config: Option<PathBuf>,
    /// A named preset instead of a CONFIG (`cellsim presets` lists them).
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// Run only replicate K (0-based), for example as one task of a job array.
    #[arg(long)]
    pub only_run: Option<u64>,
    /// The replicates, where they go and how they run.
    #[command(flatten)]
    pub replicates: ReplicatesArgs,
}

/// The arguments `cellsim ensemble` and `cellsim study` share: the replicates, where they go
/// and how they run.
#[derive(clap::Args, Debug, Clone)]
pub struct ReplicatesArgs {
    /// Number of replicates.
    #[arg(long, default_value_t = 10)]
    pub runs: u64,
    /// Output directory: DIR/run-000, DIR/run-001, ..., DIR/centres.csv.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Write a Slurm job-array script to FILE (one replicate per array task, then a dependent
    /// analysis job) instead of running.
    #[arg(long)]
    pub emit_slurm: Option<PathBuf>,
    /// Total worker threads (default: all cores).
    #[arg(long, short = 'j', value_parser = crate::exit::parse_threads)]
    pub threads: Option<usize>,
    /// Replicates run at the same time (default: one per thread, the fastest split measured on
    /// 2 cores); the threads are shared out between them. Results never depend on it.
    #[arg(long, value_parser = crate::exit::parse_threads)]
    pub parallel: Option<usize>,
    /// Overrides of the configuration's `[run]` section.
    #[command(flatten)]
    pub overrides: RunOverrides,
    /// Also write every node's position (`run,t,x,y`, readable by `cellsim analyze`) at the
    /// times of the replicate pictures, as DIR/run-K/nodes-stepNNNNNNNNN.csv: fronts from the
    /// cells' outlines beside those from their centres.
    #[arg(long)]
    pub node_snapshots: bool,
    /// Print nothing but errors (and, for `study`, the table).
    #[arg(long, short)]
    pub quiet: bool,
}

use cellsim_io::run_dir::replicates::{self, ReplicateEvent};
use cellsim_io::run_dir::{ensemble as ensemble_dir, slurm};

/// Runs the replicates `todo` of `master` ([`replicates::run_replicates`]), printing their
/// warnings and, unless `quiet`, each one's wall time. Every replicate that does not complete is
/// reported; the command exits with the worst of their kinds
/// ([`replicates::ReplicatesOutcome::error`]).
pub fn run_replicates(
    master: &Config,
    todo: &[u64],
    out: &Path,
    (threads, parallel): (usize, usize),
    node_snapshots: bool,
    quiet: bool,
    stop: &AtomicBool,
) -> Result<(), Failure> {
    let report = |e: ReplicateEvent<'_>| match e {
        ReplicateEvent::StartedOver { k, why } => {
            eprintln!("replicate {k}: cannot continue ({why}); starting it over")
        }
        ReplicateEvent::NoLock { warning, .. } => eprintln!("{warning}"),
        ReplicateEvent::Finished { k, wall, threads } if !quiet => {
            eprintln!("replicate {k} finished in {wall:.1} s on {threads} thread(s)")
        }
        ReplicateEvent::Finished { .. } => {}
    };
    let outcome = replicates::run_replicates(
        master,
        todo,
        out,
        threads,
        parallel,
        node_snapshots,
        stop,
        &report,
    );
    if outcome.errors.is_empty() && outcome.started < todo.len() {
        return Err(Failure::interrupted(
            "stopped before every replicate ran; run the same command again to run the rest",
        ));
    }
    outcome.error().map_or(Ok(()), |e| Err(e.into()))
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
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the cellsim executable: {e}"))?;
    let text = slurm::script(file, &exe, master_path, out, runs, master, study);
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
    let all = ensemble_dir::selection(args.replicates.runs, args.only_run, "--runs")?;
    let threads = args
        .replicates
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let parallel = args.replicates.parallel.unwrap_or(threads);
    let master = crate::run::prepare(
        cellsim_io::build::config_or_preset(args.preset.as_deref(), args.config.as_deref())?,
        &args.replicates.overrides,
    )?;
    crate::out_dir::create_out_dir(&args.replicates.out, "--out")?;
    if let Some(file) = &args.replicates.emit_slurm {
        let master_path = ensemble_dir::claim(&args.replicates.out, &master)?;
        emit_slurm(
            file,
            &master_path,
            &args.replicates.out,
            args.replicates.runs,
            &master,
            study,
        )?;
        if !args.replicates.quiet {
            eprintln!(
                "wrote {}: submit it with `bash {}` ({} array tasks, then the analysis)",
                file.display(),
                file.display(),
                args.replicates.runs
            );
        }
        return Ok((master, None, None));
    }
    let lock = crate::out_dir::lock_dir(&args.replicates.out, args.only_run.is_none())?;
    ensemble_dir::claim(&args.replicates.out, &master)?;
    let todo = ensemble_dir::unfinished(&args.replicates.out, &master, &all);
    if !args.replicates.quiet && todo.len() < all.len() {
        eprintln!(
            "{} replicate(s) already finished, skipped",
            all.len() - todo.len()
        );
    }
    if !todo.is_empty() {
        run_replicates(
            &master,
            &todo,
            &args.replicates.out,
            (threads, parallel),
            args.replicates.node_snapshots,
            args.replicates.quiet,
            &stop,
        )?;
    }
    if args.only_run.is_some() {
        return Ok((master, None, lock));
    }
    let centres = ensemble_dir::combine(&args.replicates.out, args.replicates.runs)?;
    if !args.replicates.quiet {
        eprintln!("combined cell centres: {}", centres.display());
    }
    Ok((master, Some(centres), lock))
}

/// Runs `cellsim ensemble`.
pub fn run(args: &EnsembleArgs, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    run_ensemble(args, stop, false).map(|_| ())
}
