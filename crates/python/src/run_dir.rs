//! `cellsim.run` and `cellsim.resume`: a run into a folder with the files `cellsim run` writes,
//! through the same [`RunDir`] as the command-line tool, and its continuation from the newest
//! checkpoint.

use std::path::{Path, PathBuf};

use cellsim_io::lock::DirLock;
use cellsim_io::run_dir::{self, ErrorKind, Plan, RunDir, RunError};
use cellsim_sim::{Ended, HookError, Hooks, Simulation};
use std::ffi::CString;

use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyUserWarning};
use pyo3::prelude::*;

use crate::error;
use crate::simulation::{Signals, config_of};

/// The run folder's hooks with the checks for signals (KeyboardInterrupt).
struct Watched<'a> {
    run: &'a mut RunDir,
    signals: Signals,
}

impl Hooks for Watched<'_> {
    fn after_step(&mut self, sim: &Simulation) -> Result<(), HookError> {
        self.run.after_step(sim)?;
        self.signals.check()
    }

    fn checkpoint(&mut self, sim: &Simulation, node_steps: u64) -> Result<(), HookError> {
        self.run.checkpoint(sim, node_steps)
    }
}

/// The Python exception of a run's error, by its kind.
pub(crate) fn py_error(e: RunError) -> PyErr {
    match e.kind {
        ErrorKind::Failed => PyOSError::new_err(e.message),
        ErrorKind::Interrupted => PyKeyboardInterrupt::new_err(e.message),
        ErrorKind::Invalid | ErrorKind::BlowUp => error(e.message),
    }
}

/// Locks `dir` for this process (nothing where the file system has no locks).
pub(crate) fn lock(dir: &Path) -> PyResult<Option<DirLock>> {
    match DirLock::exclusive(dir) {
        Ok(l) => Ok(Some(l)),
        Err(cellsim_io::lock::LockError::Unsupported { .. }) => Ok(None),
        Err(e) => Err(error(e.to_string())),
    }
}

/// Steps the run to its end with the GIL released and writes its final outputs; returns the
/// text of its `run.json`. A signal stops it after a whole step with every output complete
/// (continue it with `resume`) and raises KeyboardInterrupt.
fn drive(py: Python<'_>, dir: &Path, mut run: RunDir, mut sim: Simulation) -> PyResult<String> {
    let (result, signal) = py.allow_threads(|| {
        let runner = run.runner(None);
        let mut hooks = Watched {
            run: &mut run,
            signals: Signals::new(),
        };
        let mut outcome = runner.run(&mut sim, &mut hooks);
        let signal = hooks.signals.error.take();
        if outcome.ended == Ended::Failed(HookError::Interrupted) {
            // A signal: the run stopped after a whole step, as a stop flag stops it.
            outcome.ended = Ended::Stopped;
        }
        (run.finish(&sim, outcome), signal)
    });
    result.map_err(py_error)?;
    if let Some(e) = signal {
        return Err(e);
    }
    std::fs::read_to_string(dir.join(run_dir::names::RUN_JSON))
        .map_err(|e| PyOSError::new_err(format!("cannot read {}: {e}", dir.display())))
}

/// The configuration `config` (a file, a dict, a preset's name, or the built-in one) with the
/// overrides given, validated, and checked before a run as `cellsim run` checks it
/// (`cellsim_io::build::preflight`): its warnings become Python warnings, a run that would not
/// fit in memory is refused.
pub fn prepared(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    seed: Option<u64>,
    steps: Option<u64>,
    output_every: Option<u64>,
) -> PyResult<(cellsim_sim::Config, String)> {
    let (mut config, source) = config_of(config)?;
    if let Some(s) = seed {
        config.run.seed = s;
    }
    if let Some(s) = steps {
        config.run.steps = s;
    }
    if let Some(e) = output_every {
        config.run.output_every = e;
    }
    config.validate(&source).map_err(|e| error(e.to_string()))?;
    for w in cellsim_io::build::preflight(&config, &source).map_err(error)? {
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &CString::new(w)?, 1)?;
    }
    Ok((config, source))
}

/// Runs `config` (as `Simulation(config)` takes it) into the folder `out` with the files
/// `cellsim run` writes there, and the same options; returns its `run.json` as text.
#[pyfunction]
#[pyo3(signature = (config=None, out=PathBuf::from("cellsim-out"), *, seed=None, steps=None,
    checkpoint_every=0, vtp_every=0, xyz_every=0, xyz_nodes=false, traj_every=0,
    max_speed=None, run_id=0, overwrite=false))]
#[allow(clippy::too_many_arguments)]
pub fn run_to(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    out: PathBuf,
    seed: Option<u64>,
    steps: Option<u64>,
    checkpoint_every: u64,
    vtp_every: u64,
    xyz_every: u64,
    xyz_nodes: bool,
    traj_every: u64,
    max_speed: Option<f64>,
    run_id: u64,
    overwrite: bool,
) -> PyResult<String> {
    let (config, _) = prepared(py, config, seed, steps, None)?;
    let max_speed = max_speed.unwrap_or_else(|| cellsim_sim::runner::max_speed_for(&config));
    if !(max_speed.is_finite() && max_speed > 0.0) {
        return Err(error(format!(
            "max_speed {max_speed}: must be a finite number greater than 0"
        )));
    }
    std::fs::create_dir_all(&out).map_err(|e| {
        PyOSError::new_err(format!(
            "cannot create the output directory {}: {e}",
            out.display()
        ))
    })?;
    let _lock = lock(&out)?;
    run_dir::claim(&out, overwrite).map_err(error)?;
    let plan = Plan {
        run_id,
        checkpoint_every,
        vtp_every,
        xyz_every,
        xyz_nodes,
        traj_every,
        ..Plan::single(config.run.steps, max_speed)
    };
    let (run, sim) = RunDir::start(&out, config, plan).map_err(py_error)?;
    drive(py, &out, run, sim)
}

/// Continues the checkpointed run in the folder `dir` (as `cellsim resume DIR` does) to its
/// end; returns its `run.json` as text.
#[pyfunction]
pub fn resume_run(py: Python<'_>, dir: PathBuf) -> PyResult<String> {
    run_dir::resumable(&dir).map_err(py_error)?;
    let _lock = lock(&dir)?;
    let r = run_dir::load_for_resume(&dir).map_err(py_error)?;
    let (run, sim) = RunDir::resume(&dir, &r.checkpoint, &r.path, None).map_err(py_error)?;
    drive(py, &dir, run, sim)
}
