//! The sections of the optional features that act on the whole colony rather than on a cell:
//! the centre-of-mass corrections after the divisions of a step (`[corrections]`) and the
//! counting of divisions into a mitotic index (`[counting]`). Both are off by default, and a
//! section left at its defaults is not written back (so a configuration without them reads and
//! writes as it did before they existed).

use serde::{Deserialize, Serialize};

/// Corrections of the colony's frame after the divisions of every step (CellSim3D's
/// `core.correct_com` and `core.correct_Vcom`). Both off by default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CorrectionsSection {
    /// Shift every node so that the mean of the cells' centres (equal weight per cell) is the
    /// domain's centre: `(lo + hi) / 2` on a walled or periodic axis, the mean of the initial
    /// cells' centres on an open axis. Done once before the first force evaluation and after
    /// the divisions of every step. Pins do not move.
    pub recentre: bool,
    /// Subtract the mean node velocity (equal weight per cell) from every node after the
    /// divisions of every step. With walls, pins or medium drag this is not a symmetry of the
    /// dynamics: it adds momentum every step.
    pub remove_mean_velocity: bool,
}

impl CorrectionsSection {
    /// Whether the section is at its defaults (then not written).
    pub fn is_default(&self) -> bool {
        *self == CorrectionsSection::default()
    }
}

/// Counting of divisions into a mitotic index, written as `mitotic_index.csv` (CellSim3D's
/// `counting` section). Off by default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CountingSection {
    /// Whether divisions are counted.
    pub enabled: bool,
    /// W, the width of a bin in steps (at least 1). CellSim3D's `cell_count_int` (shipped: 1).
    pub interval: u64,
    /// Count only the divisions whose new daughter (the second) lies within `radius_cutoff`
    /// times the colony's radius of the colony's centre, with both taken from the centres
    /// after the step's divisions; colonies of under 50 cells after the divisions count every
    /// division (as CellSim3D).
    pub internal_only: bool,
    /// f_r, the fraction of the colony's radius (the largest distance of a cell centre from
    /// the mean centre) within which a daughter counts as internal; in (0, 1]. CellSim3D
    /// accepts [0.4, 0.8] (shipped: 0.6).
    pub radius_cutoff: f64,
}

impl Default for CountingSection {
    fn default() -> Self {
        CountingSection {
            enabled: false,
            interval: 1000,
            internal_only: false,
            radius_cutoff: 0.6,
        }
    }
}

impl CountingSection {
    /// Whether the section is at its defaults (then not written).
    pub fn is_default(&self) -> bool {
        *self == CountingSection::default()
    }
}

impl super::Config {
    /// The ranges of `[counting]` (`[corrections]` has only switches).
    pub(super) fn validate_extras(&self, source_name: &str) -> Result<(), super::ConfigError> {
        let c = &self.counting;
        if c.interval == 0 || c.interval > i64::MAX as u64 {
            return super::invalid(
                source_name,
                "counting.interval",
                c.interval.to_string(),
                "must be a whole number of steps from 1 to 9223372036854775807 (the width of a \
                 bin of the mitotic index)"
                    .into(),
            );
        }
        if !(c.radius_cutoff.is_finite() && c.radius_cutoff > 0.0 && c.radius_cutoff <= 1.0) {
            return super::invalid(
                source_name,
                "counting.radius_cutoff",
                c.radius_cutoff.to_string(),
                "must be a fraction of the colony's radius in (0, 1] (CellSim3D accepts 0.4 to \
                 0.8)"
                    .into(),
            );
        }
        Ok(())
    }

    /// The warnings of `[counting]`: a bin wider than the run.
    pub(super) fn extras_warnings(&self, out: &mut Vec<String>) {
        let c = &self.counting;
        if c.enabled && c.interval > self.run.steps {
            out.push(format!(
                "counting.interval = {} is longer than the run's {} steps: mitotic_index.csv \
                 will have no complete bin and no rows",
                c.interval, self.run.steps
            ));
        }
    }
}
