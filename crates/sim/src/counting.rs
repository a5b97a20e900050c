//! The counting of divisions of `[counting]` (CellSim3D's `counting` section): after the
//! divisions of a step, the divisions that count (all, or only those whose new daughter lies
//! inside the colony), and at the end of the step the number of cells; kept as a
//! [`CountRecord`] for every step at which either is not nothing, so that the mitotic index of
//! any bin of steps follows from the records ([`mitotic_bins`]) and a resumed run, which
//! restores them with the [`State`](crate::State), gives the same bins.
//!
//! "Inside": within `radius_cutoff` times the colony's radius (the largest distance of a cell
//! centre from the mean centre) of the mean centre, with every centre taken after the step's
//! divisions (CellSim3D takes the daughters' centres from a copy refreshed only when it writes
//! them, which holds the values of whatever was in those slots before). Colonies of under 50
//! cells (after the step's divisions) count every division, as CellSim3D does. Under periodic
//! boundaries the centres are wrapped and the test means little.

use cellsim_mesh::Vec3;

/// Colonies with fewer cells than this after a step's divisions count every division of the
/// step in the internal-only mode.
pub const INTERNAL_MIN_CELLS: usize = 50;

/// What the counting kept of one step: the divisions that counted and the cells at its end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CountRecord {
    /// The step.
    pub step: u64,
    /// Divisions of the step that count (in the internal-only mode, those whose new daughter
    /// lies inside the colony).
    pub divisions: u64,
    /// Cells at the end of the step.
    pub cells: u64,
}

/// One bin of the mitotic index: `interval` steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MitoticBin {
    /// Bin number, from 0.
    pub bin: u64,
    /// First step of the bin (`bin * interval + 1`).
    pub step_start: u64,
    /// Last step of the bin (`(bin + 1) * interval`).
    pub step_end: u64,
    /// D: the divisions that counted in the bin.
    pub divisions: u64,
    /// T = N - D with N the cells at the end of the bin: the cells present at its start when
    /// no cell was removed in it (CellSim3D's definition).
    pub cells_at_start: u64,
    /// D / T, or 0 when T is 0.
    pub mitotic_index: f64,
}

/// The complete bins of `interval` steps up to `steps` from the records (in step order) of a
/// run that started with `initial_cells` cells.
pub fn mitotic_bins(
    records: &[CountRecord],
    initial_cells: u64,
    interval: u64,
    steps: u64,
) -> Vec<MitoticBin> {
    let interval = interval.max(1);
    let mut out = Vec::new();
    let mut next = 0usize;
    let mut cells = initial_cells;
    for bin in 0..steps / interval {
        let (start, end) = (bin * interval + 1, (bin + 1) * interval);
        let mut divisions = 0;
        while let Some(r) = records.get(next).filter(|r| r.step <= end) {
            if r.step >= start {
                divisions += r.divisions;
            }
            cells = r.cells;
            next += 1;
        }
        let t = cells.saturating_sub(divisions);
        out.push(MitoticBin {
            bin,
            step_start: start,
            step_end: end,
            divisions,
            cells_at_start: t,
            mitotic_index: if t == 0 {
                0.0
            } else {
                divisions as f64 / t as f64
            },
        });
    }
    out
}

/// Whether `p` lies within `f` times the radius `sqrt(r_max2)` of `mean`.
pub(crate) fn inside(p: Vec3, mean: Vec3, r_max2: f64, f: f64) -> bool {
    let d2 = (0..3)
        .map(|k| (p[k] - mean[k]) * (p[k] - mean[k]))
        .sum::<f64>();
    d2 <= f * f * r_max2
}
