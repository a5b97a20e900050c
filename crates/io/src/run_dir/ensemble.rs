//! An ensemble's folder: its master configuration (`ensemble.toml`), one run folder per
//! replicate (`run-000`, ...), and the cell centres of every replicate combined
//! (`centres.csv`).

use std::io::Write;
use std::path::{Path, PathBuf};

use cellsim_sim::Config;
use cellsim_sim::ensemble::replicate_config;

use super::meta::{CheckpointMeta, Plan};
use super::names::{
    CENTRES, CHECKPOINTS, CONFIG, MASTER_CONFIG, RUN_JSON, TIMESERIES, replicate_dir,
};
use super::{RunDir, RunError, RunRecord, describe, describe_differences, describe_io};
use crate::checkpoint::{self, Checkpoint};
use crate::output::AtomicFile;
use crate::tables::{CentresError, append_centres};
use cellsim_sim::Simulation;

/// Whether the TOML file at `path` holds exactly `config` (compared as configurations, so that
/// a file written by another version of the program, with keys in another order or defaults
/// written out, still matches).
fn same_config(path: &Path, config: &Config) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|s| Config::from_toml(&s, &path.display().to_string()).ok())
        .is_some_and(|c| &c == config)
}

/// Most replicates an ensemble may have: each is a folder of its own, and a campaign of more is
/// better split into several ensembles.
pub const MAX_RUNS: u64 = 100_000;

/// The replicates of an ensemble of `runs` to run: all of them, or replicate `only` alone (one
/// task of a job array). `runs_name` is how the caller's user gives the count (`--runs`,
/// `runs =`), named in the message that refuses 0 or more than [`MAX_RUNS`].
pub fn selection(runs: u64, only: Option<u64>, runs_name: &str) -> Result<Vec<u64>, String> {
    if runs == 0 || runs > MAX_RUNS {
        return Err(format!(
            "{runs_name} {runs}: give 1 to at most {MAX_RUNS} replicates in one ensemble (split \
             a larger campaign into several ensembles, each with its own output folder and seed)"
        ));
    }
    match only {
        Some(k) if k >= runs => Err(format!(
            "--only-run {k} is not a replicate; expected 0..{}",
            runs - 1
        )),
        Some(k) => Ok(vec![k]),
        None => Ok((0..runs).collect()),
    }
}

/// Whether the run folder `dir` holds a completed run of exactly `config`.
pub fn finished(dir: &Path, config: &Config) -> bool {
    RunRecord::read(dir).is_some_and(|r| r.completed()) && same_config(&dir.join(CONFIG), config)
}

/// The replicates of `ks` whose folders in `out` do not hold a completed run of their
/// configuration (derived from `master`), in the order given.
pub fn unfinished(out: &Path, master: &Config, ks: &[u64]) -> Vec<u64> {
    ks.iter()
        .copied()
        .filter(|&k| !finished(&replicate_dir(out, k), &replicate_config(master, k)))
        .collect()
}

/// Writes the master configuration into the ensemble's folder `out`, or accepts the one there
/// if it is the same; refuses a folder that holds another ensemble, naming the keys that
/// differ. Returns the master configuration's path.
pub fn claim(out: &Path, master: &Config) -> Result<PathBuf, RunError> {
    let path = out.join(MASTER_CONFIG);
    let theirs = |path: PathBuf| -> Result<PathBuf, RunError> {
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
        Err(RunError::invalid(format!(
            "{} holds an ensemble of another configuration ({why}); use another --out, or the \
             ensemble's own configuration and options",
            out.display()
        )))
    };
    if path.exists() {
        return theirs(path);
    }
    let mut f = AtomicFile::create(&path)?;
    f.write_all(master.to_toml().as_bytes())?;
    // Tasks of a job array start at once: the first to finish names the ensemble; the others
    // then check that it is theirs.
    if f.finish_new()? {
        Ok(path)
    } else {
        theirs(path)
    }
}

/// The newest good checkpoint of the replicate in `dir` if it belongs to exactly `config` and
/// records its time-series length; anything else means starting over: `Err(None)` when there
/// is no checkpoint at all, `Err(Some(why))` when there are checkpoints that cannot be used.
fn continuable(dir: &Path, config: &Config) -> Result<(Checkpoint, PathBuf), Option<String>> {
    let ckdir = dir.join(CHECKPOINTS);
    if checkpoint::list(&ckdir).map_or(true, |l| l.is_empty()) {
        return Err(None);
    }
    let (ck, path, _) = checkpoint::load_latest(&ckdir).map_err(|e| Some(e.to_string()))?;
    let shown = path.display();
    if ck.meta("len.timeseries").is_none() {
        return Err(Some(format!(
            "{shown} does not record the time-series length"
        )));
    }
    CheckpointMeta::read(&ck, &path).map_err(Some)?;
    match Config::from_toml(&ck.state.config_toml, &shown.to_string()) {
        Ok(c) if &c == config => Ok((ck, path)),
        Ok(c) => Err(Some(format!(
            "{shown} belongs to another configuration: {}",
            describe_differences(&c.differences(config), "the checkpoint", "this ensemble")
        ))),
        Err(e) => Err(Some(e.to_string())),
    }
}

/// A replicate ready to run: its folder, its simulation, and why an earlier attempt's
/// checkpoints could not be continued, if that is so (it then started over).
pub struct Replicate {
    /// The replicate's run folder.
    pub run: RunDir,
    /// Its simulation.
    pub sim: Simulation,
    /// Why its checkpoints were not continued.
    pub started_over: Option<String>,
}

/// Opens replicate `k` of `master` in the ensemble folder `out`, whose replicate folder the
/// caller has created and locked: continues it from its newest checkpoint (saved about 20
/// times per run; the result is bit-identical to an uninterrupted run), or starts it from the
/// beginning, replacing partial files.
pub fn open_replicate(
    master: &Config,
    k: u64,
    out: &Path,
    node_snapshots: bool,
) -> Result<Replicate, RunError> {
    let config = replicate_config(master, k);
    let dir = replicate_dir(out, k);
    let _ = std::fs::remove_file(dir.join(RUN_JSON));
    let ckdir = dir.join(CHECKPOINTS);
    checkpoint::remove_stale_temporaries(&ckdir);
    AtomicFile::remove_stale(&dir, |_| true);
    let plan = Plan::replicate(
        k,
        config.run.steps,
        config.run.output_every,
        cellsim_sim::runner::max_speed_for(&config),
        master.run.seed,
        node_snapshots,
    );
    let (started_over, (run, sim)) = match continuable(&dir, &config) {
        Ok((ck, path)) => (None, RunDir::resume(&dir, &ck, &path, Some(plan))?),
        Err(why) => {
            let _ = std::fs::remove_dir_all(&ckdir);
            (why, RunDir::start(&dir, config, plan)?)
        }
    };
    Ok(Replicate {
        run,
        sim,
        started_over,
    })
}

/// Writes `centres.csv` in `out` (`run,t,x,y`: the cell centres of every replicate at every
/// output time) from the replicates' time series.
pub fn combine(out: &Path, runs: u64) -> Result<PathBuf, RunError> {
    let path = out.join(CENTRES);
    let mut f = AtomicFile::create(&path)?;
    let ioerr = |e: std::io::Error| RunError::failed(describe_io(&path, &e));
    writeln!(f.writer(), "run,t,x,y").map_err(ioerr)?;
    for k in 0..runs {
        let ts = replicate_dir(out, k).join(TIMESERIES);
        append_centres(f.writer(), &ts).map_err(|e| match e {
            CentresError::Read(m) => RunError::failed(m),
            CentresError::Write(e) => ioerr(e),
        })?;
    }
    f.finish().map_err(|e| RunError::failed(describe(e)))
}
