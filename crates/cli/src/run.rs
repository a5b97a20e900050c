//! `cellsim run`: grow a colony from a configuration file or the built-in scenario.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use cellsim_sim::Config;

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
    #[arg(long, short = 'j')]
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

/// The files `cellsim run` writes into its output directory (each also under a temporary
/// `.partial` name while it is written).
pub const RUN_FILES: &[&str] = &[
    "timeseries.csv",
    "snapshot.csv",
    "colony.png",
    "config.toml",
    "run.json",
    "colony.xyz",
    "colony.pvd",
    "trajectory.cellsim3d.bin",
    "blowup-snapshot.csv",
];

/// The folders of `cellsim run`'s output directory, with the ending of the files it writes there.
pub const RUN_FOLDERS: &[(&str, &str)] = &[("frames", ".vtp"), ("checkpoints", ".ckpt")];

/// The entries of `dir` that a run writes: its files, their temporary `.partial` forms, and the
/// frames and checkpoints in its folders.
pub fn run_outputs_in(dir: &Path) -> Vec<PathBuf> {
    use cellsim_io::output::AtomicFile;
    let names = |d: &Path| -> Vec<(String, PathBuf)> {
        std::fs::read_dir(d)
            .map(|rd| {
                rd.filter_map(Result::ok)
                    .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut found = Vec::new();
    for (name, path) in names(dir) {
        if RUN_FILES
            .iter()
            .any(|f| name == *f || AtomicFile::is_partial_of(&name, f))
        {
            found.push(path);
        }
    }
    for (folder, ending) in RUN_FOLDERS {
        for (name, path) in names(&dir.join(folder)) {
            let base = name.find(ending).map(|i| &name[..i + ending.len()]);
            if name.ends_with(ending) || base.is_some_and(|b| AtomicFile::is_partial_of(&name, b)) {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Refuses an output directory that holds an earlier run's outputs, or with `overwrite` removes
/// them (and the run's folders, where they are left empty); nothing else is touched.
pub fn claim_run_dir(dir: &Path, overwrite: bool) -> Result<(), String> {
    let found = run_outputs_in(dir);
    if found.is_empty() {
        return Ok(());
    }
    if !overwrite {
        let earlier = std::fs::read_to_string(dir.join("run.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|v| {
                format!(
                    " (run.json: seed {}, configuration hash {}, {}, step {})",
                    v["seed"], v["config_hash_fnv1a64"], v["ended"], v["steps_done"]
                )
            })
            .unwrap_or_default();
        let shown: Vec<String> = found
            .iter()
            .take(4)
            .map(|p| p.display().to_string())
            .collect();
        let more = found.len().saturating_sub(4);
        return Err(format!(
            "the output directory {} holds an earlier run's outputs{earlier}: {}{}. Choose \
             another --out, continue that run with `cellsim resume {}` if it was checkpointed, \
             or add --overwrite to remove cellsim's files there first",
            dir.display(),
            shown.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            },
            dir.display()
        ));
    }
    for p in &found {
        std::fs::remove_file(p)
            .map_err(|e| format!("--overwrite: cannot remove {}: {e}", p.display()))?;
    }
    for (folder, _) in RUN_FOLDERS {
        // Only when empty: a folder holding someone else's files stays.
        let _ = std::fs::remove_dir(dir.join(folder));
    }
    Ok(())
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

/// Memory this machine has available (Linux's MemAvailable), in bytes; `None` where unknown.
fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// What is checked before a run starts, once its configuration is valid: prints the
/// configuration's warnings (`Config::warnings`) naming `source`, refuses initial cells that
/// would not fit in the memory available before any is built, and warns when `run.max_cells`
/// allows a colony that would not.
pub fn preflight(config: &Config, source: &str) -> Result<(), String> {
    for w in config.warnings() {
        eprintln!("warning: {source}: {w}");
    }
    check_memory(config).map_err(|e| format!("{source}: {e}"))
}

fn check_memory(config: &Config) -> Result<(), String> {
    use cellsim_sim::config::BYTES_PER_CELL;
    let Some(available) = available_memory() else {
        return Ok(());
    };
    let gb = |b: u64| b as f64 / 1e9;
    let cells = config.initial_cell_count();
    let need = cells.saturating_mul(BYTES_PER_CELL);
    if need > available {
        return Err(format!(
            "the layout's {cells} initial cells need about {:.1} GB ({} kB per cell), more than the \
             {:.1} GB this machine has available: lay out fewer cells (layout.count, or layout.nx \
             x layout.ny)",
            gb(need),
            BYTES_PER_CELL / 1000,
            gb(available)
        ));
    }
    let cap = config.run.max_cells.map_or(0, |n| n.get() as u64);
    if cap > 0 && cap.saturating_mul(BYTES_PER_CELL) > available {
        eprintln!(
            "warning: run.max_cells = {cap} allows a colony of about {:.1} GB, more than the {:.1} GB \
             available; the run may be killed for memory before it reaches it",
            gb(cap.saturating_mul(BYTES_PER_CELL)),
            gb(available)
        );
    }
    Ok(())
}

/// Reads and validates a configuration, or returns the built-in one.
pub fn load_config(path: Option<&Path>) -> Result<Config, String> {
    match path {
        None => Ok(Config::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read the configuration file {}: {e}", p.display()))?;
            Config::from_toml(&text, &p.display().to_string()).map_err(|e| e.to_string())
        }
    }
}

fn prepare_out_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create the output directory {}: {e}", dir.display()))?;
    let probe = dir.join(".cellsim-write-test");
    std::fs::write(&probe, b"")
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            format!(
                "the output directory {} is not writable: {e}",
                dir.display()
            )
        })
}

/// Runs `cellsim run`.
pub fn run(args: &RunArgs, stop: Arc<AtomicBool>) -> Result<(), crate::exit::Failure> {
    let mut config = load_config(args.config.as_deref())?;
    args.overrides.apply(&mut config);
    let source = args
        .config
        .as_ref()
        .map_or("the command line".to_string(), |p| p.display().to_string());
    config.validate(&source).map_err(|e| e.to_string())?;
    preflight(&config, &source)?;
    prepare_out_dir(&args.out)?;
    claim_run_dir(&args.out, args.overwrite)?;
    let max_speed = args
        .max_speed
        .unwrap_or_else(|| cellsim_sim::runner::max_speed_for(&config));
    if !(max_speed.is_finite() && max_speed > 0.0) {
        return Err(format!("--max-speed {max_speed}: must be a number greater than 0").into());
    }
    let plan = crate::resume::Plan {
        steps: config.run.steps,
        run_id: args.run_id,
        checkpoint_every: args.checkpoint_every,
        vtp_every: args.vtp_every,
        xyz_every: args.xyz_every,
        xyz_nodes: args.xyz_nodes,
        traj_every: args.traj_every,
        max_speed,
    };
    crate::resume::execute(
        &args.out,
        crate::resume::Start::Fresh(Box::new(config), plan),
        args.quiet,
        stop,
    )
}
