//! A simulation built as its configuration asks: with the mesh `mechanics.cellsim3d_mesh` names,
//! read from CellSim3D's files, or the generated C180 mesh. What the command-line tool and the
//! Python module both build their runs with.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use cellsim_mesh::CellMesh;
use cellsim_mesh::cellsim3d::Cellsim3dMeshError;

use crate::checkpoint::Checkpoint;
use cellsim_sim::{Config, ConfigError, Simulation, StateError};

/// Why a simulation could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A CellSim3D mesh file could not be read.
    #[error("cannot read the CellSim3D mesh file {}: {source}", path.display())]
    ReadMesh {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The CellSim3D mesh files do not describe a C180 mesh.
    #[error(transparent)]
    Mesh(#[from] Cellsim3dMeshError),
    /// The configuration is invalid or its pins cannot be placed.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A checkpoint's state cannot be restored.
    #[error(transparent)]
    State(#[from] StateError),
    /// An error of the mesh that `mechanics.cellsim3d_mesh` names.
    #[error("mechanics.cellsim3d_mesh: {0}")]
    ConfiguredMesh(Box<BuildError>),
}

/// CellSim3D's mesh from the files `C180`, `C180NN` and `C180_pentahexa` in `dir`, or the
/// generated C180 mesh without a directory.
pub fn read_cellsim3d_mesh(dir: Option<&Path>) -> Result<CellMesh, BuildError> {
    let Some(dir) = dir else {
        return Ok(CellMesh::c180());
    };
    let read = |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p)
            .map(|t| (p.display().to_string(), t))
            .map_err(|source| BuildError::ReadMesh { path: p, source })
    };
    let (pn, pt) = read("C180")?;
    let (nn, nt) = read("C180NN")?;
    let (fname, ft) = read("C180_pentahexa")?;
    cellsim_mesh::cellsim3d::parse(cellsim_mesh::cellsim3d::Cellsim3dFiles {
        positions: (&pn, &pt),
        neighbours: (&nn, &nt),
        faces: (&fname, &ft),
    })
    .map_err(BuildError::from)
}

/// The mesh a configuration asks for: CellSim3D's files from the directory
/// `mechanics.cellsim3d_mesh` names, or the generated C180 mesh.
pub fn mesh_for(config: &Config) -> Result<Arc<CellMesh>, BuildError> {
    read_cellsim3d_mesh(config.mechanics.cellsim3d_mesh.as_deref().map(Path::new))
        .map(Arc::new)
        .map_err(|e| BuildError::ConfiguredMesh(Box::new(e)))
}

/// A simulation of `config`, with the mesh it asks for.
pub fn new_simulation(config: Config) -> Result<Simulation, BuildError> {
    let mesh = mesh_for(&config)?;
    Ok(Simulation::try_with_mesh(config, mesh)?)
}

/// A simulation continued from a checkpoint, with the mesh its configuration asks for.
pub fn simulation_from_checkpoint(ck: &Checkpoint) -> Result<Simulation, BuildError> {
    let config = ck.state.config("checkpoint")?;
    let mesh = mesh_for(&config)?;
    Ok(Simulation::restore_with_mesh(
        &ck.state,
        mesh,
        "checkpoint",
    )?)
}
