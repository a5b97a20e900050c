//! Apoptosis ([`crate::config::ApoptosisSection`]): at the end of every step, after the
//! divisions, the dying cells whose volume is below the death volume are removed, then, once the
//! colony has had more cells than the start population, every growing cell starts dying with
//! the configured probability. A dying cell's pressure falls by the squeeze rate every step
//! (the integrator's pressure update, [`cellsim_integrator::Dynamics::set_dying`]).
//!
//! The death test reads the present state every step, so no list of dead cells outlives the
//! step; cells dying in the same step are recorded in increasing stable id; the survivors keep
//! their relative order in memory; a removed cell's id is never given again (ids only grow).
//! Whether a cell starts dying is a uniform number of the counter-based stream keyed by (seed,
//! [`Purpose::Apoptosis`], step, stable id), the same on any number of threads.

use cellsim_forces::PINNED;
use cellsim_mesh::NODES;
use cellsim_random::{Purpose, stream, uniform};
use rayon::prelude::*;

use super::{Simulation, UNKNOWN_VOLUME};

/// A cell that died (was removed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DeathEvent {
    /// Step of the removal.
    pub step: u64,
    /// Stable id of the removed cell.
    pub id: u64,
}

/// What apoptosis has done in a run, beside the cells' dying flags: part of the full state.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ApoptosisRecord {
    /// Whether the colony has had more cells than `apoptosis.start_population` (from then on
    /// cells may start dying, for the rest of the run).
    pub started: bool,
    /// Every removal so far, in order (by step, then by stable id).
    pub deaths: Vec<DeathEvent>,
}

impl ApoptosisRecord {
    /// Whether nothing has happened yet (not started, no death).
    pub fn is_empty(&self) -> bool {
        !self.started && self.deaths.is_empty()
    }
}

impl Simulation {
    /// Removals so far, in order.
    pub fn deaths(&self) -> &[DeathEvent] {
        &self.apoptosis.deaths
    }

    /// The apoptosis record (whether dying has started, the removals).
    pub fn apoptosis(&self) -> &ApoptosisRecord {
        &self.apoptosis
    }

    /// Whether each cell is dying.
    pub fn dying(&self) -> &[bool] {
        self.dynamics.dying()
    }

    /// The apoptosis phase of a step: the death test and removal, then the start test and the
    /// draws of the growing cells.
    pub(super) fn apoptosis_step(&mut self) {
        let step = self.dynamics.step_count();
        let death_volume = self.config.apoptosis.death_volume;
        let t = self.mesh.topology();
        let dying: Vec<usize> = (0..self.cells())
            .filter(|&c| self.dynamics.dying()[c])
            .collect();
        let dead: Vec<usize> = dying
            .par_iter()
            .copied()
            .filter(|&c| {
                let [x, y, z] = self.dynamics.cell_positions(c);
                cellsim_mesh::geometry::volume(t, x, y, z) < death_volume
            })
            .collect();
        if !dead.is_empty() {
            self.remove_cells(&dead, step);
        }
        if !self.apoptosis.started && self.cells() as u64 > self.config.apoptosis.start_population {
            self.apoptosis.started = true;
        }
        let rate = self.config.apoptosis.rate;
        if !self.apoptosis.started || rate <= 0.0 || self.step_params.pressure_growth <= 0.0 {
            return;
        }
        let seed = self.step_params.seed;
        let (ids, dying) = (self.dynamics.ids(), self.dynamics.dying());
        let starting: Vec<usize> = (0..ids.len())
            .into_par_iter()
            .filter(|&c| !dying[c] && starts_dying(seed, step, ids[c], rate))
            .collect();
        for c in starting {
            self.dynamics.set_dying(c);
        }
    }

    /// Removes the cells `dead` (indices, increasing) and records them; refreshes the contacts
    /// and the stored forces of the survivors that touched one of them.
    fn remove_cells(&mut self, dead: &[usize], step: u64) {
        let cells = self.cells();
        let mut is_dead = vec![false; cells];
        for &c in dead {
            is_dead[c] = true;
        }
        // The survivors whose stored forces include a removed cell's contact.
        let pairs = self.field.pairs();
        let touched: Vec<usize> = (0..cells)
            .filter(|&c| {
                !is_dead[c]
                    && pairs.get(c).is_some_and(|p| {
                        p.iter()
                            .any(|p| p.other != PINNED && is_dead[p.other as usize / NODES])
                    })
            })
            .collect();
        let mut ids: Vec<u64> = dead.iter().map(|&c| self.dynamics.ids()[c]).collect();
        ids.sort_unstable();
        self.apoptosis
            .deaths
            .extend(ids.into_iter().map(|id| DeathEvent { step, id }));
        let new_index = self.dynamics.remove_cells(dead);
        drop_flagged(&mut self.parents, &is_dead);
        self.volume_bounds.resize(cells, UNKNOWN_VOLUME);
        drop_flagged(&mut self.volume_bounds, &is_dead);
        self.field.cells_removed(self.dynamics.nodes());
        let stale: Vec<usize> = touched.iter().filter_map(|&c| new_index[c]).collect();
        self.dynamics
            .refresh_cells(&self.field, &stale, &[], &self.step_params);
    }
}

/// Drops the entries of `v` whose flag in `dead` is set, keeping the others' order.
fn drop_flagged<T>(v: &mut Vec<T>, dead: &[bool]) {
    let mut k = 0;
    v.retain(|_| {
        k += 1;
        !dead[k - 1]
    });
}

/// Whether the growing cell `id` starts dying at `step`: a uniform number in [0, 1) of the
/// stream (seed, [`Purpose::Apoptosis`], step) at the cell's own word is below `rate`.
pub fn starts_dying(seed: u64, step: u64, id: u64, rate: f64) -> bool {
    uniform(&mut stream(
        seed,
        Purpose::Apoptosis,
        step,
        u128::from(id) * 2,
    )) < rate
}
