//! The optional features that cellsim has as their own sections or keys, as CellSim3D's keys:
//! the centre-of-mass corrections (`core.correct_com`, `core.correct_Vcom`) and asymmetric
//! division (`divParams.asymDivision`), the counting of divisions (the `counting` section), with
//! the notes of what is not one to one.

use cellsim_sim::config::Config;

/// Notes in `notes` (and settings without a counterpart in `none`) of the corrections,
/// asymmetric division and the counting.
pub(super) fn check(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) {
    let k = &c.counting;
    if k.enabled {
        if k.internal_only && !(0.4..=0.8).contains(&k.radius_cutoff) {
            none.push(format!(
                "counting.radius_cutoff = {} with counting.internal_only: CellSim3D takes 0.4 \
                 to 0.8 and counts every division otherwise",
                k.radius_cutoff
            ));
        }
        if k.interval > c.run.steps.saturating_add(1) {
            none.push(format!(
                "counting.interval = {} is longer than the run ({} steps), which CellSim3D \
                 refuses",
                k.interval, c.run.steps
            ));
        }
        notes.push(
            "counting: CellSim3D writes the mitotic index as a bare column of numbers to \
             inp.dat (its counting.mit-index_file_name), not cellsim's mitotic_index.csv"
                .into(),
        );
    }
    if c.corrections.recentre {
        notes.push(
            "corrections.recentre: CellSim3D recentres to (box_len - BoxMin) / 2 on every axis, \
             which is the middle of the box only where BoxMin is 0, and half the written box \
             length on the open axes (cellsim: the mean of the initial cells' centres)"
                .into(),
        );
    }
    if c.division.asymmetric {
        notes.push(
            "division.asymmetric: CellSim3D draws the plane offsets once per memory slot at \
             start, cellsim per division; they agree in distribution"
                .into(),
        );
    }
}

/// `core.correct_com` and `core.correct_Vcom`.
pub(super) fn corrections(c: &Config) -> (i32, i32) {
    (
        i32::from(c.corrections.recentre),
        i32::from(c.corrections.remove_mean_velocity),
    )
}

/// `divParams.asymDivision`.
pub(super) fn asymmetric_division(c: &Config) -> i32 {
    i32::from(c.division.asymmetric)
}

/// The `counting` section: `countcells`, `count_only_internal_cells?`, `radius_cutoff` and
/// `cell_count_int` (`write_every` when counting is off, as a harmless value).
pub(super) fn counting(c: &Config, write_every: u64) -> (i32, i32, f64, u64) {
    let k = &c.counting;
    if !k.enabled {
        return (0, 0, 0.6, write_every);
    }
    (
        1,
        i32::from(k.internal_only),
        if k.internal_only {
            k.radius_cutoff
        } else {
            0.6
        },
        k.interval,
    )
}
