//! Python bindings of cellsim: the module `cellsim` (its native part `cellsim._cellsim`).
//!
//! * [`analysis`]: the kinetic-roughening analysis of `cellsim analyze`, from numpy arrays or a
//!   table held column by column;
//! * [`simulation`]: a running colony, stepped with the GIL released, checkpointed and resumed;
//! * [`run_dir`] and [`ensemble`]: a run, an ensemble and a study written into folders as the
//!   command-line tool writes them;
//! * [`readers`]: CellSim3D binary trajectories and cellsim checkpoints as numpy arrays.
//!
//! Built by maturin from `pyproject.toml` (`pip install ./crates/python`), which enables the
//! `extension-module` feature; the Python package around it is `python/cellsim`.

use pyo3::prelude::*;

pub mod analysis;
pub mod arrays;
pub mod ensemble;
pub mod readers;
pub mod run_dir;
pub mod simulation;

pyo3::create_exception!(
    _cellsim,
    Error,
    pyo3::exceptions::PyValueError,
    "Invalid input to cellsim (a configuration, an array, an option, a file's content); the \
     message names what is wrong and what would be valid, as the command-line tool's does."
);

/// The exception of invalid input, with `message`.
pub fn error(message: impl Into<String>) -> PyErr {
    Error::new_err(message.into())
}

/// The native module.
#[pymodule]
fn _cellsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    if std::env::var_os(cellsim_sim::BASELINE_ENV).is_some() {
        cellsim_sim::set_kernels(cellsim_sim::Kernels::Baseline); // the same bits, slower
    }
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(analysis::analyze_heights, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::analyze_table, m)?)?;
    m.add_function(wrap_pyfunction!(readers::read_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(readers::read_checkpoint, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::presets, m)?)?;
    m.add_function(wrap_pyfunction!(run_dir::run_to, m)?)?;
    m.add_function(wrap_pyfunction!(run_dir::resume_run, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble::ensemble_to, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble::study_to, m)?)?;
    m.add_class::<simulation::Simulation>()?;
    Ok(())
}
