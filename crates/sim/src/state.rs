//! The full state of a run, as plain data: what a checkpoint stores and what continues the run
//! bit for bit.
//!
//! Random numbers are pure functions of (seed, purpose, step, stable id), so the state is the
//! configuration, the step, every node's position and velocity, the cells' centres, pressures,
//! ids and parents, the three stored forces of the last evaluation, the division history (and
//! the counting records of `[counting]`) and the next id, and with apoptosis the cells' dying
//! flags, whether dying has started and the removals. [`Simulation::state`] takes it;
//! [`Simulation::restore`] rebuilds a simulation from
//! it. How it is laid out in a file is `cellsim-io`'s business (its `checkpoint` module).

use std::sync::Arc;

use cellsim_forces::{ForceBuffer, Nodes};
use cellsim_integrator::{Dynamics, DynamicsParts};
use cellsim_mesh::{CellMesh, Vec3};

use crate::config::{Config, ConfigError};
use crate::counting::CountRecord;
use crate::simulation::{ApoptosisRecord, DivisionEvent, Simulation};

/// Why a [`State`] cannot be restored.
#[derive(Debug, thiserror::Error)]
pub enum StateError {
    /// The stored configuration does not parse or validate, or its pins cannot be placed.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The arrays do not describe one set of cells.
    #[error("{source_name}: {message}")]
    Inconsistent {
        /// Where the state came from.
        source_name: String,
        /// What does not agree.
        message: String,
    },
}

/// The full state of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// The run's configuration as TOML.
    pub config_toml: String,
    /// Steps taken.
    pub step: u64,
    /// The next stable id to assign.
    pub next_id: u64,
    /// Node positions and velocities.
    pub nodes: Nodes,
    /// Per-cell centres as stored by the simulation (not recomputed: bit-exact).
    pub centres: Vec<Vec3>,
    /// Per-cell pressures.
    pub pressures: Vec<f64>,
    /// Per-cell stable ids.
    pub ids: Vec<u64>,
    /// Per-cell parent ids.
    pub parents: Vec<u64>,
    /// Stored conservative forces.
    pub conservative: ForceBuffer,
    /// Stored dissipative forces.
    pub dissipative: ForceBuffer,
    /// Stored random forces.
    pub random: ForceBuffer,
    /// Every division so far.
    pub events: Vec<DivisionEvent>,
    /// Per-cell dying flags (apoptosis); empty when no cell is dying.
    pub dying: Vec<bool>,
    /// Apoptosis: whether it has started, and every removal so far.
    pub apoptosis: ApoptosisRecord,
    /// `[counting]`'s records (empty unless counting is on).
    pub counts: Vec<CountRecord>,
}

impl State {
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.ids.len()
    }

    /// The stored configuration, parsed and validated (`source` names the state's origin in
    /// errors, for example the checkpoint file).
    pub fn config(&self, source: &str) -> Result<Config, ConfigError> {
        Config::from_toml(&self.config_toml, source)
    }

    // The one place where a state and the integrator's `DynamicsParts` meet: both functions
    // name every field of both structs, so that a field added to either does not compile until
    // it is given its place here.

    /// A state of the integrator's arrays `d` and the simulation's own data.
    fn from_parts(
        d: DynamicsParts,
        config_toml: String,
        next_id: u64,
        parents: Vec<u64>,
        events: Vec<DivisionEvent>,
        apoptosis: ApoptosisRecord,
        counts: Vec<CountRecord>,
    ) -> State {
        let DynamicsParts {
            nodes,
            centres,
            pressures,
            ids,
            dying,
            conservative,
            dissipative,
            random,
            step,
        } = d;
        State {
            config_toml,
            step,
            next_id,
            nodes,
            centres,
            pressures,
            ids,
            parents,
            conservative,
            dissipative,
            random,
            events,
            dying,
            apoptosis,
            counts,
        }
    }

    /// The integrator's arrays of the state, copied (the inverse of [`State::from_parts`] for
    /// them).
    fn dynamics_parts(&self) -> DynamicsParts {
        let State {
            config_toml: _,
            step,
            next_id: _,
            nodes,
            centres,
            pressures,
            ids,
            parents: _,
            conservative,
            dissipative,
            random,
            events: _,
            dying,
            apoptosis: _,
            counts: _,
        } = self;
        DynamicsParts {
            nodes: nodes.clone(),
            centres: centres.clone(),
            pressures: pressures.clone(),
            ids: ids.clone(),
            dying: dying.clone(),
            conservative: conservative.clone(),
            dissipative: dissipative.clone(),
            random: random.clone(),
            step: *step,
        }
    }
}

impl Simulation {
    /// The full state.
    pub fn state(&self) -> State {
        State::from_parts(
            self.dynamics.parts(),
            self.config().to_toml(),
            self.next_id,
            self.parents.clone(),
            self.events.clone(),
            self.apoptosis.clone(),
            self.counts.clone(),
        )
    }

    /// Rebuilds a simulation from a state with the generated C180 mesh; stepping it gives bit
    /// for bit what the original run would have given. `source` names the state's origin in
    /// errors. A state of a run with a CellSim3D mesh is refused here; load that mesh and call
    /// [`Simulation::restore_with_mesh`].
    ///
    /// ```
    /// use cellsim_sim::{Config, Simulation};
    ///
    /// let (mut straight, mut first) = (Simulation::new(Config::default()), Simulation::new(Config::default()));
    /// for _ in 0..30 {
    ///     straight.step();
    ///     first.step();
    /// }
    /// let mut resumed = Simulation::restore(&first.state(), "memory").unwrap();
    /// for _ in 0..30 {
    ///     straight.step();
    ///     resumed.step();
    /// }
    /// assert_eq!(resumed.state(), straight.state());
    /// ```
    pub fn restore(state: &State, source: &str) -> Result<Simulation, StateError> {
        state.config(source)?.refuse_named_mesh(source)?;
        Simulation::restore_with_mesh(state, Arc::new(CellMesh::c180()), source)
    }

    /// [`Simulation::restore`] with a given mesh (the one the run used).
    pub fn restore_with_mesh(
        state: &State,
        mesh: Arc<CellMesh>,
        source: &str,
    ) -> Result<Simulation, StateError> {
        let config = state.config(source)?;
        let pins = config.place_pins(&mesh, source)?;
        let mut sim = Simulation::with_pins(config, mesh, pins);
        sim.dynamics =
            Dynamics::from_parts(state.dynamics_parts()).map_err(|e| StateError::Inconsistent {
                source_name: source.to_string(),
                message: e.to_string(),
            })?;
        if state.parents.len() != state.ids.len() {
            return Err(StateError::Inconsistent {
                source_name: source.to_string(),
                message: format!(
                    "{} parents for {} cells",
                    state.parents.len(),
                    state.ids.len()
                ),
            });
        }
        sim.parents = state.parents.clone();
        sim.next_id = state.next_id;
        sim.events = state.events.clone();
        sim.apoptosis = state.apoptosis.clone();
        sim.counts = state.counts.clone();
        sim.apply_type_rates();
        sim.check_kinds()
            .map_err(|message| StateError::Inconsistent {
                source_name: source.to_string(),
                message,
            })?;
        // The field's time (the Lees–Edwards offset) is the restored step's; the next step
        // sets the next one.
        sim.field_at_time();
        Ok(sim)
    }
}
