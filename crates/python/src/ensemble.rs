//! `cellsim.ensemble` and `cellsim.study`: the replicates of one configuration in an ensemble's
//! folder, as `cellsim ensemble` and `cellsim study` write them (the same seeds, files and
//! bits), and the study's analysis beside them.

use std::cell::RefCell;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use cellsim_io::run_dir::ensemble as ensemble_dir;
use cellsim_io::run_dir::replicates::{self, ReplicateEvent};
use cellsim_io::study::{StudyOptions, write_study};
use cellsim_sim::Config;
use pyo3::exceptions::{PyOSError, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error;
use crate::run_dir::{lock, prepared, py_error};

/// Runs the unfinished replicates `0..runs` of `master` into `out` on `threads` threads (one
/// replicate per thread), with the GIL released; a signal stops them after a whole step with
/// every output complete (run the same call again to continue) and is raised. Returns the
/// combined centres.
fn run_all(
    py: Python<'_>,
    master: &Config,
    out: &Path,
    runs: u64,
    threads: usize,
) -> PyResult<PathBuf> {
    let all = ensemble_dir::selection(runs, None, "runs =").map_err(error)?;
    replicates::check_threads(threads).map_err(|e| error(format!("threads = {threads}: {e}")))?;
    std::fs::create_dir_all(out).map_err(|e| {
        PyOSError::new_err(format!(
            "cannot create the output directory {}: {e}",
            out.display()
        ))
    })?;
    let _lock = lock(out)?;
    ensemble_dir::claim(out, master).map_err(py_error)?;
    let todo = ensemble_dir::unfinished(out, master, &all);
    let stop = AtomicBool::new(false);
    let done = AtomicBool::new(false);
    let mut signal = None;
    // The replicates run on a thread of their own; this one holds the GIL only to look for
    // signals every 50 ms.
    let outcome = std::thread::scope(|s| {
        let worker = s.spawn(|| {
            let quiet = |_: ReplicateEvent<'_>| {};
            let o = replicates::run_replicates(
                master, &todo, out, threads, threads, false, &stop, &quiet,
            );
            done.store(true, Ordering::SeqCst);
            o
        });
        while !done.load(Ordering::SeqCst) {
            py.allow_threads(|| std::thread::sleep(Duration::from_millis(50)));
            if signal.is_none()
                && let Err(e) = py.check_signals()
            {
                signal = Some(e);
                stop.store(true, Ordering::SeqCst);
            }
        }
        worker.join()
    })
    .map_err(|_| PyOSError::new_err("a replicate's thread panicked"))?;
    if let Some(e) = signal {
        return Err(e);
    }
    if let Some(e) = outcome.error() {
        return Err(py_error(e));
    }
    ensemble_dir::combine(out, runs).map_err(py_error)
}

fn threads_or_all(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Runs the `runs` replicates of `config` (as `Simulation(config)` takes it) into the folder
/// `out` as `cellsim ensemble` does, skipping finished ones; returns the path of the combined
/// centres (`centres.csv`).
#[pyfunction]
#[pyo3(signature = (config=None, out=PathBuf::from("cellsim-ensemble"), runs=10, *, seed=None,
    steps=None, output_every=None, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn ensemble_to(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    out: PathBuf,
    runs: u64,
    seed: Option<u64>,
    steps: Option<u64>,
    output_every: Option<u64>,
    threads: Option<usize>,
) -> PyResult<PathBuf> {
    let (master, _) = prepared(py, config, seed, steps, output_every)?;
    run_all(py, &master, &out, runs, threads_or_all(threads))
}

/// Runs the ensemble as [`ensemble_to`] does, then writes the study into `out` as `cellsim
/// study` does; returns a dict with the table (`table`, Markdown) and the files written
/// (`files`).
#[pyfunction]
#[pyo3(signature = (config=None, out=PathBuf::from("cellsim-study"), runs=10, *, seed=None,
    steps=None, output_every=None, threads=None, dx=None, max_empty=0.25))]
#[allow(clippy::too_many_arguments)]
pub fn study_to<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    out: PathBuf,
    runs: u64,
    seed: Option<u64>,
    steps: Option<u64>,
    output_every: Option<u64>,
    threads: Option<usize>,
    dx: Option<f64>,
    max_empty: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let (master, source) = prepared(py, config, seed, steps, output_every)?;
    let options = StudyOptions { dx, max_empty };
    cellsim_roughness::io::check_max_empty("max_empty =", max_empty).map_err(error)?;
    let centres = run_all(py, &master, &out, runs, threads_or_all(threads))?;
    let preset = source.strip_prefix("preset ");
    let paper = preset
        .and_then(cellsim_sim::presets::find)
        .and_then(|p| p.paper);
    let label = preset.unwrap_or(&source);
    // A radial study's replicates and times left out become warnings.
    let notes = RefCell::new(Vec::new());
    let note = |n: &str| notes.borrow_mut().push(n.to_string());
    let report = write_study(
        &master,
        &out,
        &centres,
        label,
        paper.as_ref(),
        &options,
        &note,
    )
    .map_err(py_error)?;
    for n in notes.into_inner() {
        let text = CString::new(format!("left out of the analysis: {n}"))?;
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 1)?;
    }
    let d = PyDict::new(py);
    d.set_item("table", report.table)?;
    d.set_item("files", report.files)?;
    Ok(d)
}
