//! The `[apoptosis]` section: cells that start dying at random once the colony is large enough,
//! shrink as their pressure falls, and are removed below a volume (CellSim3D's `multigpu_y`
//! apoptosis). Off by default; its checks and its warning.

use serde::{Deserialize, Serialize};

use super::validate::invalid;
use super::{Config, ConfigError};

/// Cell death and removal. Off by default; the values are those CellSim3D's `multigpu_y` input
/// file ships with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApoptosisSection {
    /// Whether cells may die.
    pub enabled: bool,
    /// Dying is possible once the colony has had more than this many cells (cells; counted at
    /// the end of each step, and once reached it stays possible for the rest of the run).
    /// CellSim3D: 100.
    pub start_population: u64,
    /// Probability per step that a growing cell starts dying (1 / step, from 0 to 1): the
    /// waiting time is geometric with mean 1 / rate steps. CellSim3D: 3e-6.
    pub rate: f64,
    /// Pressure a dying cell loses per step (force / area per step, greater than 0), with no
    /// floor: the pressure turns negative and pulls the shell in. CellSim3D: 0.005 (its file
    /// stores the positive number; its code negates it into the dying cell's growth rate).
    pub squeeze_rate: f64,
    /// A dying cell whose volume is below this is removed (volume, at least 0). CellSim3D: 0.7
    /// (the rest volume of a cell is about 0.79).
    pub death_volume: f64,
}

impl Default for ApoptosisSection {
    fn default() -> Self {
        ApoptosisSection {
            enabled: false,
            start_population: 100,
            rate: 3e-6,
            squeeze_rate: 0.005,
            death_volume: 0.7,
        }
    }
}

impl ApoptosisSection {
    /// Whether every key has its default (the section is then not written: a configuration
    /// without apoptosis reads and writes as it did before the section existed).
    pub fn is_default(&self) -> bool {
        *self == ApoptosisSection::default()
    }
}

impl Config {
    /// The ranges of the `[apoptosis]` keys (checked whether or not it is enabled).
    pub(super) fn validate_apoptosis(&self, source_name: &str) -> Result<(), ConfigError> {
        let a = &self.apoptosis;
        if !(a.rate.is_finite() && (0.0..=1.0).contains(&a.rate)) {
            return invalid(
                source_name,
                "apoptosis.rate",
                a.rate.to_string(),
                "must be a probability per step, from 0 to 1".into(),
            );
        }
        if !(a.squeeze_rate.is_finite() && a.squeeze_rate > 0.0) {
            return invalid(
                source_name,
                "apoptosis.squeeze_rate",
                a.squeeze_rate.to_string(),
                "must be a finite number greater than 0 (the pressure a dying cell loses per \
                 step; CellSim3D's file stores it positive too)"
                    .into(),
            );
        }
        if !(a.death_volume.is_finite() && a.death_volume >= 0.0) {
            return invalid(
                source_name,
                "apoptosis.death_volume",
                a.death_volume.to_string(),
                "must be a finite number of at least 0".into(),
            );
        }
        if a.start_population > i64::MAX as u64 {
            return invalid(
                source_name,
                "apoptosis.start_population",
                a.start_population.to_string(),
                "must be at most 9223372036854775807 (2^63 - 1, the largest TOML integer)".into(),
            );
        }
        Ok(())
    }

    /// The warning for apoptosis that cannot start: only growing cells start dying, and with
    /// `growth.pressure_growth = 0` no cell grows.
    pub(super) fn apoptosis_warnings(&self, out: &mut Vec<String>) {
        let a = &self.apoptosis;
        if a.enabled && a.rate > 0.0 && self.growth.pressure_growth <= 0.0 {
            out.push(
                "apoptosis.enabled with growth.pressure_growth = 0: only growing cells start \
                 dying (as in CellSim3D), so no cell will die"
                    .to_string(),
            );
        }
    }
}
