//! Composes the cellsim crates into a running colony simulation.
//!
//! A [`Simulation`] is built from a typed [`Config`] (TOML, every parameter named and documented
//! with its unit and the paper's value): the generated C180 mesh, the CellSim3D force field, the
//! integrator, division, boundaries per axis and an initial layout. [`Simulation::run_with`] calls
//! an observer every N steps; the [`io`] module writes the time series, snapshots and pictures.
//!
//! ```
//! use cellsim_sim::{Config, Simulation};
//!
//! let mut config = Config::default();
//! config.run.steps = 20;
//! let mut sim = Simulation::new(config);
//! let mut seen = 0;
//! sim.run_with(20, 10, |s| { seen += 1; s.cells() == 1 });
//! assert_eq!(seen, 2);
//! assert_eq!(sim.step_count(), 20);
//! ```

pub mod build;
pub mod cellsim3d_traj;
pub mod checkpoint;
pub mod config;
pub mod disorder;
pub mod ensemble;
pub mod frame;
pub mod import;
pub mod io;
pub mod presets;
pub mod simulation;
pub mod vtk;
pub mod xyz;

pub use config::{Config, ConfigError};
pub use simulation::{DivisionEvent, NO_PARENT, Simulation};
