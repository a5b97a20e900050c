//! A simulation built as its configuration asks: with the mesh `mechanics.cellsim3d_mesh` names,
//! read from CellSim3D's files, or the generated C180 mesh. What the command-line tool and the
//! Python module both build their runs with.

use std::path::Path;
use std::sync::Arc;

use cellsim_mesh::CellMesh;

use crate::checkpoint::Checkpoint;
use cellsim_sim::{Config, Simulation};

/// CellSim3D's mesh from the files `C180`, `C180NN` and `C180_pentahexa` in `dir`, or the
/// generated C180 mesh without a directory.
pub fn read_cellsim3d_mesh(dir: Option<&Path>) -> Result<CellMesh, String> {
    let Some(dir) = dir else {
        return Ok(CellMesh::c180());
    };
    let read = |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p)
            .map(|t| (p.display().to_string(), t))
            .map_err(|e| format!("cannot read the CellSim3D mesh file {}: {e}", p.display()))
    };
    let (pn, pt) = read("C180")?;
    let (nn, nt) = read("C180NN")?;
    let (fname, ft) = read("C180_pentahexa")?;
    cellsim_mesh::cellsim3d::parse(cellsim_mesh::cellsim3d::Cellsim3dFiles {
        positions: (&pn, &pt),
        neighbours: (&nn, &nt),
        faces: (&fname, &ft),
    })
    .map_err(|e| e.to_string())
}

/// The mesh a configuration asks for: CellSim3D's files from the directory
/// `mechanics.cellsim3d_mesh` names, or the generated C180 mesh.
pub fn mesh_for(config: &Config) -> Result<Arc<CellMesh>, String> {
    let dir = &config.mechanics.cellsim3d_mesh;
    let dir = (!dir.is_empty()).then(|| Path::new(dir.as_str()));
    read_cellsim3d_mesh(dir)
        .map(Arc::new)
        .map_err(|e| format!("mechanics.cellsim3d_mesh: {e}"))
}

/// A simulation of `config`, with the mesh it asks for.
pub fn new_simulation(config: Config) -> Result<Simulation, String> {
    let mesh = mesh_for(&config)?;
    Simulation::try_with_mesh(config, mesh).map_err(|e| e.to_string())
}

/// A simulation continued from a checkpoint, with the mesh its configuration asks for.
pub fn simulation_from_checkpoint(ck: &Checkpoint) -> Result<Simulation, String> {
    let config = ck.state.config("checkpoint").map_err(|e| e.to_string())?;
    let mesh = mesh_for(&config)?;
    Simulation::restore_with_mesh(&ck.state, mesh, "checkpoint").map_err(|e| e.to_string())
}
