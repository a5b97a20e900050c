//! `cellsim run`: grow a colony from a configuration file or the built-in scenario.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use cellsim_sim::Config;

use crate::out_dir::{lock_dir, prepare_out_dir};

/// Arguments of `cellsim run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Configuration file (TOML). Without it, the built-in scenario runs: one cell grown into a
    /// colony in the 1.8-thick epithelial slab (`cellsim config` prints it).
    pub config: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, short, default_value = "cellsim-out")]
    pub out: PathBuf,
    /// Overrides of the configuration's `[run]` section.
    #[command(flatten)]
    pub overrides: RunOverrides,
    /// Worker threads (default: all cores). Results are identical for any value.
    #[arg(long, short = 'j', value_parser = crate::exit::parse_threads)]
    pub threads: Option<usize>,
    /// Replicate number written in the `run` column of the time series.
    #[arg(long, default_value_t = 0)]
    pub run_id: u64,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Write a checkpoint every N steps into OUT/checkpoints (0: none); `cellsim resume OUT`
    /// continues the run bit for bit.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub checkpoint_every: u64,
    /// Write a ParaView frame (OUT/frames/*.vtp, listed in OUT/colony.pvd) every N steps.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub vtp_every: u64,
    /// Append a frame to the extended XYZ file OUT/colony.xyz (ASE, OVITO) every N steps.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub xyz_every: u64,
    /// The XYZ file holds every node instead of the cell centres.
    #[arg(long)]
    pub xyz_nodes: bool,
    /// Append a frame to the CellSim3D binary trajectory OUT/trajectory.cellsim3d.bin every N
    /// steps.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub traj_every: u64,
    /// Stop as blown up when a node is faster than this (default: half the repulsion range per
    /// time step).
    #[arg(long, value_name = "SPEED")]
    pub max_speed: Option<f64>,
    /// Allow an --out directory that holds an earlier run's outputs: cellsim's own files there
    /// are removed first (nothing else is touched). Without it such a directory is refused.
    #[arg(long)]
    pub overwrite: bool,
}

/// `--steps`, `--seed` and `--output-every`: overrides of a configuration's `[run]` section,
/// shared by `run`, `ensemble` and `study`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RunOverrides {
    /// Number of time steps (overrides `run.steps`).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Master seed (overrides `run.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Steps between rows of the time series (overrides `run.output_every`).
    #[arg(long)]
    pub output_every: Option<u64>,
}

impl RunOverrides {
    /// Writes the given overrides into `config`.
    pub fn apply(&self, config: &mut Config) {
        if let Some(s) = self.steps {
            config.run.steps = s;
        }
        if let Some(s) = self.seed {
            config.run.seed = s;
        }
        if let Some(e) = self.output_every {
            config.run.output_every = e;
        }
    }
}

/// `config` read from `source`, with the command-line overrides applied and validated, and
/// checked before a run starts ([`cellsim_io::build::preflight`]): prints the warnings,
/// refuses a run that would not fit in memory.
pub fn prepare(
    (mut config, source): (Config, String),
    overrides: &RunOverrides,
) -> Result<Config, String> {
    overrides.apply(&mut config);
    config.validate(&source).map_err(|e| e.to_string())?;
    for w in cellsim_io::build::preflight(&config, &source)? {
        eprintln!("warning: {w}");
    }
    Ok(config)
}

/// Runs `cellsim run`.
pub fn run(args: &RunArgs, stop: Arc<AtomicBool>) -> Result<(), crate::exit::Failure> {
    let config = match &args.config {
        Some(p) => (cellsim_io::build::read_config(p)?, p.display().to_string()),
        None => (Config::default(), "the command line".to_string()),
    };
    let config = prepare(config, &args.overrides)?;
    let max_speed = args
        .max_speed
        .unwrap_or_else(|| cellsim_sim::runner::max_speed_for(&config));
    if !(max_speed.is_finite() && max_speed > 0.0) {
        return Err(format!(
            "--max-speed {max_speed}: must be a finite number greater than 0 (a speed in length \
             per time; leave it out for half the repulsion range per time step)"
        )
        .into());
    }
    prepare_out_dir(&args.out)?;
    // Held until the run ends: a second run (even with --overwrite) or a resume of this
    // directory is refused meanwhile.
    let _lock = lock_dir(&args.out, true)?;
    cellsim_io::run_dir::claim(&args.out, args.overwrite)?;
    let plan = cellsim_io::run_dir::Plan {
        steps: config.run.steps,
        run_id: args.run_id,
        checkpoint_every: args.checkpoint_every,
        vtp_every: args.vtp_every,
        xyz_every: args.xyz_every,
        xyz_nodes: args.xyz_nodes,
        traj_every: args.traj_every,
        max_speed,
        replicate: None,
    };
    crate::resume::execute(
        &args.out,
        crate::resume::Start::Fresh(Box::new(config), plan),
        args.quiet,
        stop,
    )
}
