//! Composes the cellsim crates into a running colony simulation.
//!
//! A [`Simulation`] is built from a typed [`Config`] (TOML, every parameter named and documented
//! with its unit and the paper's value): the generated C180 mesh, the CellSim3D force field, the
//! integrator, division, boundaries per axis and an initial layout. A [`Runner`] steps it with
//! the blow-up check, the caller's [`Hooks`] (outputs, checkpoints, progress) and a stop flag.
//! [`Simulation::state`] and [`Simulation::restore`] take and give back the full [`State`];
//! [`frame::Frame`] is the view of it that the VTP and XYZ writers read. The crate does no I/O:
//! files and formats (checkpoints, CSV, PNG, VTP, extended XYZ, CellSim3D's) are `cellsim-io`'s.
//!
//! ```
//! use cellsim_sim::{Config, Ended, Runner, Simulation};
//!
//! let mut config = Config::default();
//! config.run.steps = 20;
//! let mut sim = Simulation::new(config);
//! let run = Runner::until_step(20).run(&mut sim, &mut ());
//! assert_eq!(run.ended, Ended::Completed);
//! assert_eq!((sim.step_count(), sim.cells()), (20, 1));
//! ```

pub mod config;
mod corrections;
pub mod counting;
pub mod disorder;
pub mod ensemble;
pub mod frame;
pub mod order;
pub mod presets;
pub mod runner;
pub mod simulation;
pub mod state;
mod tally;

pub use cellsim_forces::simd::{BASELINE_ENV, Kernels, set_kernels};
pub use config::{Config, ConfigError};
pub use runner::{Ended, HookError, Hooks, RunOutcome, Runner};
pub use simulation::{ApoptosisRecord, BlowUp, DeathEvent, DivisionEvent, NO_PARENT, Simulation};
pub use state::{State, StateError};
