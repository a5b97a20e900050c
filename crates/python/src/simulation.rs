//! `cellsim.Simulation`: a colony built from a preset, a configuration (TOML text, a file, a
//! dict) or a checkpoint, stepped with the GIL released.

use std::path::Path;
use std::time::{Duration, Instant};

use cellsim_io::checkpoint::{self, Checkpoint, CheckpointError};
use cellsim_io::output::{AtomicFile, write_snapshot};
use cellsim_sim::presets as sim_presets;
use cellsim_sim::{Config, Ended, HookError, Hooks, NO_PARENT, Runner};
use numpy::PyArray1;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::arrays::xyz_array;
use crate::error;

/// Steps between checks for a pending signal (KeyboardInterrupt), at most.
const CHECK_EVERY_STEPS: u64 = 100;
/// Time between checks for a pending signal, at most (checked after whole steps).
const CHECK_EVERY: Duration = Duration::from_millis(50);

/// The names of the presets `Simulation(name)` takes.
#[pyfunction]
pub fn presets() -> Vec<String> {
    sim_presets::names()
}

fn io_error(e: impl std::fmt::Display) -> PyErr {
    PyOSError::new_err(e.to_string())
}

fn checkpoint_error(e: CheckpointError) -> PyErr {
    match e {
        CheckpointError::Io { .. } => io_error(e),
        e => error(e.to_string()),
    }
}

/// A configuration from what `Simulation(config)` was given, and the name for messages.
pub(crate) fn config_of(config: Option<&Bound<'_, PyAny>>) -> PyResult<(Config, String)> {
    let Some(c) = config else {
        return Ok((Config::default(), "the built-in configuration".into()));
    };
    if let Ok(d) = c.downcast::<PyDict>() {
        let json: String = c
            .py()
            .import("json")?
            .call_method1("dumps", (d,))
            .map_err(|e| error(format!("the configuration dict is not plain data: {e}")))?
            .extract()?;
        let value: serde_json::Value = serde_json::from_str(&json)
            .map_err(|e| error(format!("the configuration dict: {e}")))?;
        let text = toml::Value::try_from(value)
            .and_then(|v| toml::to_string(&v))
            .map_err(|e| {
                error(format!(
                    "the configuration dict cannot be written as TOML ({e}); use tables of \
                     numbers, strings and booleans as `cellsim config` prints them"
                ))
            })?;
        let source = "the configuration dict";
        return Config::from_toml(&text, source)
            .map(|c| (c, source.into()))
            .map_err(|e| error(e.to_string()));
    }
    let s: String = if let Ok(p) = c.downcast::<PyString>() {
        p.to_string()
    } else if let Ok(p) = c.call_method0("__fspath__") {
        p.extract()?
    } else {
        return Err(error(format!(
            "a configuration is a preset name, TOML text, a path or a dict, not a {}",
            c.get_type().name()?
        )));
    };
    if s.contains('\n') || s.contains('=') || s.trim().starts_with('[') {
        let source = "the configuration text";
        return Config::from_toml(&s, source)
            .map(|c| (c, source.into()))
            .map_err(|e| error(e.to_string()));
    }
    if let Some(p) = sim_presets::find(&s) {
        return Ok((p.config, format!("preset {s}")));
    }
    let path = Path::new(&s);
    if !path.exists() {
        return Err(error(format!(
            "'{s}' is neither a preset (valid: {}), nor a configuration file, nor TOML text",
            sim_presets::names().join(", ")
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| {
        io_error(format!(
            "cannot read the configuration file {}: {e}",
            path.display()
        ))
    })?;
    Config::from_toml(&text, &path.display().to_string())
        .map(|c| (c, path.display().to_string()))
        .map_err(|e| error(e.to_string()))
}

/// A checkpoint from a file, or the latest good one of a run directory (its `checkpoints`
/// folder, as `cellsim resume DIR` takes it) or of a folder of checkpoints.
fn load_checkpoint(path: &Path) -> PyResult<Checkpoint> {
    if path.is_dir() {
        let dir = path.join("checkpoints");
        let dir = if dir.is_dir() {
            dir
        } else {
            path.to_path_buf()
        };
        return checkpoint::load_latest(&dir)
            .map(|(c, _, _)| c)
            .map_err(checkpoint_error);
    }
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| io_error(format!("{shown}: {e}")))?;
    Checkpoint::decode(&bytes, &shown).map_err(checkpoint_error)
}

/// A colony simulation: the same state, step for step and bit for bit, as `cellsim run` with
/// the same configuration and seed.
#[pyclass(module = "cellsim._cellsim")]
pub struct Simulation {
    sim: cellsim_sim::Simulation,
}

impl Simulation {
    /// Steps until `target` steps are done, releasing the GIL and checking for signals between
    /// steps; on a signal (KeyboardInterrupt) the state is that after the last whole step.
    fn advance(&mut self, py: Python<'_>, target: u64) -> PyResult<()> {
        let sim = &mut self.sim;
        py.allow_threads(|| {
            let mut hooks = Signals::new();
            let runner = Runner {
                max_speed: cellsim_sim::runner::max_speed_for(sim.config()),
                ..Runner::until_step(target)
            };
            match runner.run(sim, &mut hooks).ended {
                Ended::Completed | Ended::Stopped => Ok(()),
                Ended::Failed(_) => Err(hooks.error.take().expect("the error a hook returned")),
                Ended::BlowUp { cell, node, what } => Err(crate::error(format!(
                    "numerical blow-up at step {}: cell {} (index {cell}), node {node}: {what}",
                    sim.step_count(),
                    sim.ids()[cell]
                ))),
            }
        })
    }
}

/// Checks for signals (KeyboardInterrupt) every `CHECK_EVERY_STEPS` steps or `CHECK_EVERY`,
/// between whole steps; the Python error it finds ends the run.
pub(crate) struct Signals {
    since: (Instant, u64),
    /// The Python error a check found.
    pub(crate) error: Option<PyErr>,
}

impl Signals {
    /// Nothing checked yet.
    pub(crate) fn new() -> Signals {
        Signals {
            since: (Instant::now(), 0),
            error: None,
        }
    }

    /// Counts a step and, when a check is due, checks for a pending signal.
    pub(crate) fn check(&mut self) -> Result<(), HookError> {
        self.since.1 += 1;
        if self.since.1 >= CHECK_EVERY_STEPS || self.since.0.elapsed() >= CHECK_EVERY {
            self.since = (Instant::now(), 0);
            if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                self.error = Some(e);
                return Err(HookError::Interrupted);
            }
        }
        Ok(())
    }
}

impl Hooks for Signals {
    fn after_step(&mut self, _sim: &cellsim_sim::Simulation) -> Result<(), HookError> {
        self.check()
    }
}

#[pymethods]
impl Simulation {
    /// A simulation of `config`: a preset name (`cellsim.presets()`), TOML text, the path of a
    /// TOML file, or a dict of the configuration's tables; none for the built-in scenario of
    /// `cellsim run`. `seed` and `steps` override `run.seed` and `run.steps` as `--seed` and
    /// `--steps` do.
    #[new]
    #[pyo3(signature = (config=None, *, seed=None, steps=None))]
    fn new(
        config: Option<&Bound<'_, PyAny>>,
        seed: Option<u64>,
        steps: Option<u64>,
    ) -> PyResult<Self> {
        let (mut config, source) = config_of(config)?;
        if let Some(s) = seed {
            config.run.seed = s;
        }
        if let Some(s) = steps {
            config.run.steps = s;
        }
        config.validate(&source).map_err(|e| error(e.to_string()))?;
        let sim = cellsim_io::build::new_simulation(config).map_err(|e| error(e.to_string()))?;
        Ok(Self { sim })
    }

    /// The simulation continued from a checkpoint file written by `checkpoint(path)` or by
    /// `cellsim run --checkpoint-every`, or from the latest good checkpoint of a run directory.
    #[staticmethod]
    fn resume(path: std::path::PathBuf) -> PyResult<Self> {
        let ck = load_checkpoint(&path)?;
        let sim = cellsim_io::build::simulation_from_checkpoint(&ck)
            .map_err(|e| error(format!("{}: {e}", path.display())))?;
        Ok(Self { sim })
    }

    /// Advances `n` steps (the GIL released; Ctrl-C stops after a whole step).
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let target = self.sim.step_count().saturating_add(n);
        self.advance(py, target)
    }

    /// Advances until time `until` (the first step at or after it), or without it to the
    /// configuration's `run.steps` as `cellsim run` does.
    #[pyo3(signature = (until=None))]
    fn run(&mut self, py: Python<'_>, until: Option<f64>) -> PyResult<()> {
        let target = match until {
            None => self.sim.config().run.steps,
            Some(t) if t.is_finite() && t >= 0.0 => {
                let dt = self.sim.config().run.dt;
                let n = (t / dt * (1.0 - 1e-12)).ceil();
                if n >= u64::MAX as f64 {
                    return Err(error(format!("until={t}: too many steps of dt = {dt}")));
                }
                n as u64
            }
            Some(t) => {
                return Err(error(format!("until={t}: expected a finite time >= 0")));
            }
        };
        self.advance(py, target)
    }

    /// Simulation time.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> u64 {
        self.sim.step_count()
    }

    /// Number of cells.
    #[getter]
    fn cell_count(&self) -> usize {
        self.sim.cells()
    }

    /// The configuration as TOML (what `cellsim run` writes to config.toml).
    #[getter]
    fn config(&self) -> String {
        self.sim.config().to_toml()
    }

    /// Every node's position, shape (cells, 180, 3), float64, the cells in the order of
    /// `cells()["id"]` (which changes as the colony grows: know a cell by its id).
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let n = self.sim.nodes();
        xyz_array(py, &n.x, &n.y, &n.z, cellsim_mesh::NODES)
    }

    /// Every node's velocity, shape (cells, 180, 3), float64.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let n = self.sim.nodes();
        xyz_array(py, &n.vx, &n.vy, &n.vz, cellsim_mesh::NODES)
    }

    /// Per cell, as timeseries.csv has them: `id`, `parent` (-1 for initial cells), `kind`
    /// (0 for a cell), `centre` (cells, 3), `volume`, `pressure`. With `pins`, the pinned cells
    /// of `[disorder]` follow as the XYZ output writes them: id -1 - k, parent -1, kind 1, the
    /// rest shape's volume, pressure 0.
    #[pyo3(signature = (pins=false))]
    fn cells<'py>(&self, py: Python<'py>, pins: bool) -> PyResult<Bound<'py, PyDict>> {
        let sim = &self.sim;
        let d = sim.dynamics();
        let shapes = sim.shapes();
        let mut id: Vec<i64> = d.ids().iter().map(|&i| i as i64).collect();
        let mut parent: Vec<i64> = sim
            .parents()
            .iter()
            .map(|&p| if p == NO_PARENT { -1 } else { p as i64 })
            .collect();
        let mut kind = vec![0u8; id.len()];
        let mut centre: Vec<[f64; 3]> = d.centres().to_vec();
        let mut volume: Vec<f64> = shapes.iter().map(|s| s.volume).collect();
        let mut pressure: Vec<f64> = d.pressures().to_vec();
        if pins {
            let mesh = sim.mesh();
            let (x, y, z) = mesh.rest().coordinates();
            let rest = cellsim_mesh::geometry::shape(mesh.topology(), &x, &y, &z).volume;
            for (k, c) in sim.pin_centres().iter().enumerate() {
                id.push(cellsim_sim::frame::pin_id(k));
                parent.push(-1);
                kind.push(1);
                centre.push(*c);
                volume.push(rest);
                pressure.push(0.0);
            }
        }
        let out = PyDict::new(py);
        let [cx, cy, cz]: [Vec<f64>; 3] = [0, 1, 2].map(|a| centre.iter().map(|c| c[a]).collect());
        out.set_item("id", PyArray1::from_vec(py, id))?;
        out.set_item("parent", PyArray1::from_vec(py, parent))?;
        out.set_item("kind", PyArray1::from_vec(py, kind))?;
        out.set_item("centre", xyz_array(py, &cx, &cy, &cz, 1)?)?;
        out.set_item("volume", PyArray1::from_vec(py, volume))?;
        out.set_item("pressure", PyArray1::from_vec(py, pressure))?;
        Ok(out)
    }

    /// Writes the full state to `path` (a cellsim checkpoint; `Simulation.resume(path)`
    /// continues it bit for bit).
    fn checkpoint(&self, path: std::path::PathBuf) -> PyResult<()> {
        let bytes = Checkpoint::of(&self.sim).encode();
        let mut f = AtomicFile::create(&path).map_err(io_error)?;
        f.write_all(&bytes).map_err(io_error)?;
        f.finish().map_err(io_error)?;
        Ok(())
    }

    /// Writes every node's state as `cellsim run` writes snapshot.csv.
    fn write_snapshot(&self, path: std::path::PathBuf) -> PyResult<()> {
        let mut f = AtomicFile::create(&path).map_err(io_error)?;
        write_snapshot(f.writer(), &self.sim)
            .map_err(|e| io_error(format!("{}: {e}", path.display())))?;
        f.finish().map_err(io_error)?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(step_count={}, time={}, cells={})",
            self.sim.step_count(),
            self.sim.time(),
            self.sim.cells()
        )
    }
}
