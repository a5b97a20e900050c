//! The simulation's side of `[counting]` (the records and the bins are `counting.rs`'s): after
//! a step's divisions, the divisions that count; at the end of the step, its record.

use crate::Simulation;
use crate::counting::{CountRecord, INTERNAL_MIN_CELLS, MitoticBin, inside, mitotic_bins};

impl Simulation {
    /// The counting records so far (empty unless `counting.enabled`).
    pub fn count_records(&self) -> &[CountRecord] {
        &self.counts
    }

    /// The mitotic index of every complete bin of `counting.interval` steps so far.
    pub fn mitotic_bins(&self) -> Vec<MitoticBin> {
        mitotic_bins(
            &self.counts,
            self.config().initial_cell_count(),
            self.config().counting.interval,
            self.step_count(),
        )
    }

    /// The divisions that count among the events from `first_event` on (this step's), with
    /// the centres after the divisions.
    pub(crate) fn counted_divisions(&self, first_event: usize) -> u64 {
        let new = &self.events[first_event..];
        let counting = &self.config().counting;
        if !counting.internal_only || new.is_empty() || self.cells() < INTERNAL_MIN_CELLS {
            return new.len() as u64;
        }
        let centres = self.centres();
        let mean = self.mean_centre();
        let r_max2 = centres
            .iter()
            .map(|c| {
                (0..3)
                    .map(|k| (c[k] - mean[k]) * (c[k] - mean[k]))
                    .sum::<f64>()
            })
            .fold(0.0, f64::max);
        let ids = self.ids();
        // The new daughters were appended in the order of the events.
        let appended = self.cells() - new.len();
        new.iter()
            .enumerate()
            .filter(|&(k, e)| {
                let id = e.daughters[1];
                let c = if ids.get(appended + k) == Some(&id) {
                    appended + k
                } else {
                    ids.iter().position(|&i| i == id).expect("a new daughter")
                };
                inside(centres[c], mean, r_max2, counting.radius_cutoff)
            })
            .count() as u64
    }

    /// Keeps the record of the step just ended when it counted divisions or changed the
    /// number of cells from `cells_before`.
    pub(crate) fn record_count(&mut self, divisions: u64, cells_before: usize) {
        if divisions > 0 || self.cells() != cells_before {
            self.counts.push(CountRecord {
                step: self.step_count(),
                divisions,
                cells: self.cells() as u64,
            });
        }
    }
}
