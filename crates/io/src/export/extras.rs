//! The optional features that cellsim has as their own sections or keys, as CellSim3D's keys:
//! the centre-of-mass corrections (`core.correct_com`, `core.correct_Vcom`) and asymmetric
//! division (`divParams.asymDivision`), with the notes of what is not one to one.

use cellsim_sim::config::Config;

/// Notes in `notes` (and settings without a counterpart in `none`) of the corrections.
pub(super) fn check(c: &Config, _none: &mut Vec<String>, notes: &mut Vec<String>) {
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
