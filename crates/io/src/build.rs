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

/// Reads a configuration file (TOML); the errors name the file, and the key and line of a bad
/// value.
pub fn read_config(path: &Path) -> Result<Config, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read the configuration file {}: {e}", path.display()))?;
    Config::from_toml(&text, &path.display().to_string()).map_err(|e| e.to_string())
}

/// The configuration a command is given: the preset `preset`, or else the file `path`, with
/// the words that name its source in messages ("preset NAME" or the path).
pub fn config_or_preset(
    preset: Option<&str>,
    path: Option<&Path>,
) -> Result<(Config, String), String> {
    match (preset, path) {
        (Some(name), _) => {
            let p = cellsim_sim::presets::find(name).ok_or_else(|| {
                format!(
                    "unknown preset '{name}'; valid presets: {}",
                    cellsim_sim::presets::names().join(", ")
                )
            })?;
            Ok((p.config, format!("preset {name}")))
        }
        (None, Some(path)) => Ok((read_config(path)?, path.display().to_string())),
        (None, None) => {
            Err("give a CONFIG file or --preset NAME (`cellsim presets` lists them)".into())
        }
    }
}

/// Memory this machine has available (Linux's MemAvailable), in bytes; `None` where unknown.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// What is checked before a run of a valid configuration starts: its warnings
/// (`Config::warnings`, each after `source`), and whether it fits in the memory available
/// ([`Config::check_memory`]; its error after `source`). Returns the warnings to show.
pub fn preflight(config: &Config, source: &str) -> Result<Vec<String>, String> {
    let mut warnings: Vec<String> = config
        .warnings()
        .into_iter()
        .map(|w| format!("{source}: {w}"))
        .collect();
    if let Some(available) = available_memory() {
        let memory = config
            .check_memory(available)
            .map_err(|e| format!("{source}: {e}"))?;
        warnings.extend(memory);
    }
    Ok(warnings)
}
