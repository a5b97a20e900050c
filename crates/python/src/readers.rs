//! `cellsim.read_trajectory` and `cellsim.read_checkpoint`: recorded frames as numpy arrays,
//! from CellSim3D binary trajectories, extended XYZ files (cellsim's own, ASE's, OVITO's) and
//! cellsim checkpoints.

use std::path::PathBuf;

use cellsim_io::cellsim3d_traj::TrajReader;
use cellsim_sim::Config;
use cellsim_sim::NO_PARENT;
use numpy::PyArray1;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::xyz_array;
use crate::error;

/// Reads a trajectory: an extended XYZ file (name ending in `.xyz` or `.extxyz`;
/// `cellsim run --xyz-every`, ASE, OVITO) or a CellSim3D binary trajectory (any other name;
/// `cellsim run --traj-every`, or CellSim3D's own).
///
/// Extended XYZ: a dict with `format` = "extxyz" and `frames`, a list of dicts with `count`,
/// `info` (the comment line's keys and values as strings) and `columns` (each `Properties`
/// entry as a numpy array of shape (count,) or (count, k), strings as lists), and `positions`
/// (count, 3) for `pos`. CellSim3D binary: `format` = "cellsim3d", the header (`cells`,
/// `type_flag`, `max_frames`) and `frames`, a list of dicts with `step`, `frame`, `ids`
/// (int32), `types` (int32 or None) and `positions` (cells, 180, 3) float32 as stored.
#[pyfunction]
pub fn read_trajectory<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let shown = path.display().to_string();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext.eq_ignore_ascii_case("xyz") || ext.eq_ignore_ascii_case("extxyz") {
        return read_extxyz(py, &path, &shown);
    }
    let file =
        std::fs::File::open(&path).map_err(|e| PyOSError::new_err(format!("{shown}: {e}")))?;
    let (header, frames) = py
        .allow_threads(|| {
            let mut r = TrajReader::new(std::io::BufReader::new(file))?;
            let frames = r.read_all()?;
            Ok::<_, cellsim_io::cellsim3d_traj::TrajError>((r.header(), frames))
        })
        .map_err(|e| error(format!("{shown}: {e}")))?;
    let out = PyDict::new(py);
    out.set_item("format", "cellsim3d")?;
    out.set_item("cells", header.cells)?;
    out.set_item("type_flag", header.type_flag)?;
    out.set_item("max_frames", header.max_frames)?;
    let list = PyList::empty(py);
    for f in frames {
        let d = PyDict::new(py);
        d.set_item("step", f.step)?;
        d.set_item("frame", f.frame)?;
        d.set_item(
            "positions",
            xyz_array(py, &f.x, &f.y, &f.z, cellsim_mesh::NODES)?,
        )?;
        d.set_item("ids", PyArray1::from_vec(py, f.ids))?;
        d.set_item("types", f.types.map(|t| PyArray1::from_vec(py, t)))?;
        list.append(d)?;
    }
    out.set_item("frames", list)?;
    Ok(out)
}

/// Reads a cellsim checkpoint: a dict with `step`, `time`, `next_id`, `config` (TOML),
/// `ids`, `parents` (-1 for initial cells), `positions` and `velocities` (cells, 180, 3),
/// `centres` (cells, 3), `pressures` and `meta` (the run's bookkeeping).
#[pyfunction]
pub fn read_checkpoint<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(&path).map_err(|e| PyOSError::new_err(format!("{shown}: {e}")))?;
    let ck = cellsim_io::checkpoint::Checkpoint::decode(&bytes, &shown)
        .map_err(|e| error(e.to_string()))?;
    let config =
        Config::from_toml(&ck.state.config_toml, &shown).map_err(|e| error(e.to_string()))?;
    let n = &ck.state.nodes;
    let out = PyDict::new(py);
    out.set_item("step", ck.state.step)?;
    out.set_item("time", ck.state.step as f64 * config.run.dt)?;
    out.set_item("next_id", ck.state.next_id)?;
    out.set_item("config", &ck.state.config_toml)?;
    let ids: Vec<i64> = ck.state.ids.iter().map(|&i| i as i64).collect();
    let parents: Vec<i64> = ck
        .state
        .parents
        .iter()
        .map(|&p| if p == NO_PARENT { -1 } else { p as i64 })
        .collect();
    out.set_item("ids", PyArray1::from_vec(py, ids))?;
    out.set_item("parents", PyArray1::from_vec(py, parents))?;
    out.set_item(
        "positions",
        xyz_array(py, &n.x, &n.y, &n.z, cellsim_mesh::NODES)?,
    )?;
    out.set_item(
        "velocities",
        xyz_array(py, &n.vx, &n.vy, &n.vz, cellsim_mesh::NODES)?,
    )?;
    let [cx, cy, cz]: [Vec<f64>; 3] =
        [0, 1, 2].map(|a| ck.state.centres.iter().map(|c| c[a]).collect());
    out.set_item("centres", xyz_array(py, &cx, &cy, &cz, 1)?)?;
    out.set_item(
        "pressures",
        PyArray1::from_vec(py, ck.state.pressures.clone()),
    )?;
    let meta = PyDict::new(py);
    for (k, v) in &ck.meta {
        meta.set_item(k, v)?;
    }
    out.set_item("meta", meta)?;
    Ok(out)
}

fn read_extxyz<'py>(
    py: Python<'py>,
    path: &std::path::Path,
    shown: &str,
) -> PyResult<Bound<'py, PyDict>> {
    use cellsim_io::xyz::{XyzColumn, read_xyz};
    let text =
        std::fs::read_to_string(path).map_err(|e| PyOSError::new_err(format!("{shown}: {e}")))?;
    let frames = py
        .allow_threads(|| read_xyz(&text, shown))
        .map_err(|e| error(e.to_string()))?;
    let out = PyDict::new(py);
    out.set_item("format", "extxyz")?;
    let list = PyList::empty(py);
    for f in frames {
        let d = PyDict::new(py);
        d.set_item("count", f.count)?;
        let info = PyDict::new(py);
        for (k, v) in &f.info {
            info.set_item(k, v)?;
        }
        d.set_item("info", info)?;
        let columns = PyDict::new(py);
        for (name, k, col) in f.columns {
            let shaped = |a: Bound<'py, PyAny>| -> PyResult<Bound<'py, PyAny>> {
                if k == 1 {
                    Ok(a)
                } else {
                    a.call_method1("reshape", ((f.count, k),))
                }
            };
            let value = match col {
                XyzColumn::Real(v) => shaped(PyArray1::from_vec(py, v).into_any())?,
                XyzColumn::Int(v) => shaped(PyArray1::from_vec(py, v).into_any())?,
                XyzColumn::Bool(v) => shaped(PyArray1::from_vec(py, v).into_any())?,
                XyzColumn::Str(v) => PyList::new(py, v)?.into_any(),
            };
            if name == "pos" {
                d.set_item("positions", &value)?;
            }
            columns.set_item(name, value)?;
        }
        d.set_item("columns", columns)?;
        list.append(d)?;
    }
    out.set_item("frames", list)?;
    Ok(out)
}
