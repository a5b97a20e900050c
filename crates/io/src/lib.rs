//! The files and formats of cellsim runs, over the state that `cellsim-sim` keeps.
//!
//! - [`checkpoint`]: the checksummed codec of the full [`State`](cellsim_sim::State) and the
//!   files of a checkpoint directory;
//! - [`output`]: [`AtomicFile`](output::AtomicFile) (written under a temporary name, renamed
//!   when complete), the time series and snapshot CSVs, the colony picture (PNG);
//! - [`vtk`], [`xyz`], [`cellsim3d_traj`]: ParaView frames, extended XYZ and CellSim3D's binary
//!   trajectory, each written from a [`Frame`](cellsim_sim::frame::Frame);
//! - [`import`]: CellSim3D's `inp.json` as a cellsim configuration, and [`export`] the
//!   inverse, the `inp.json` that makes CellSim3D run a configuration;
//! - [`convert`]: a trajectory or a checkpoint converted to another format;
//! - [`lock`]: the lock a process holds on an output directory while it writes there;
//! - [`run_dir`]: a run's folder from its start to its end (outputs, checkpoints with the
//!   run's plan, `run.json`, a resume), an ensemble's folder and its Slurm script;
//! - [`tables`]: the small CSV tables of a run (node positions, divisions, pins) and an
//!   ensemble's combined centres;
//! - [`build`]: a simulation as its configuration or checkpoint asks, reading CellSim3D's mesh
//!   files where the configuration names them.
//!
//! This is the only library crate of the workspace that touches the file system; the physics
//! crates and `cellsim-sim` below it do none.
//!
//! ```
//! use cellsim_io::checkpoint::Checkpoint;
//! use cellsim_sim::{Config, Simulation};
//!
//! let mut config = Config::default();
//! config.run.steps = 10;
//! let mut sim = Simulation::new(config);
//! for _ in 0..10 {
//!     sim.step();
//! }
//! let bytes = Checkpoint::of(&sim).encode();
//! let back = Checkpoint::decode(&bytes, "memory").unwrap();
//! let resumed = Simulation::restore(&back.state, "memory").unwrap();
//! assert_eq!(resumed.step_count(), 10);
//! ```

pub mod build;
pub mod cellsim3d_traj;
pub mod checkpoint;
pub mod convert;
pub mod export;
pub mod import;
pub mod lock;
pub mod output;
pub mod picture;
pub mod run_dir;
pub mod study;
pub mod tables;
pub mod vtk;
pub mod xyz;
