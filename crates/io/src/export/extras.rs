//! The optional features that cellsim has as their own sections or keys, as CellSim3D's keys:
//! the centre-of-mass corrections (`core.correct_com`, `core.correct_Vcom`) and asymmetric
//! division (`divParams.asymDivision`), the counting of divisions (the `counting` section), with
//! the notes of what is not one to one.

use serde_json::{Value, json};

use cellsim_sim::config::{Config, TypePlacement};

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
    cell_types(c, none, notes);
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

/// The `NewCell` section: the first `[[cell_types]]` table as CellSim3D's second cell type, or
/// the section switched off. `e` is `Youngs_mod` (the stiffness is its factor), `box_y` the
/// box's y length (`Yseparation` is its fraction).
pub(super) fn new_cell(c: &Config, e: f64, box_y: f64) -> Vec<(&'static str, Value)> {
    let Some(t) = c.cell_types.first() else {
        return vec![
            ("useDifferentCell", json!(0)),
            ("SizeFactor", json!(1.0)),
            ("StiffFactor", json!(1.0)),
            ("GrowthRate", json!(c.growth.pressure_growth)),
            // Also the neighbour-grid spacing of a thin box with walls (its buckets must be at
            // least 0.9 + r_A + the skin wide).
            ("divisionV", json!(2.0)),
            ("gamma", json!(c.medium.drag)),
            ("VisDamping", json!(c.contact.membrane_friction)),
            ("Apo_rate2", json!(0.0)),
            ("squeeze_rate2", json!(0.0)),
            ("numberOfCells", json!(0)),
            ("fractionOfCells", json!(0.0)),
            ("closenessToCenter", json!(0.0)),
            ("Yseparation", json!(0.0)),
            ("chooseRandomCellIndices", json!(0)),
            ("daughtSame", json!(1)),
            ("duringGrowth", json!(1)),
            ("recalc_r0", json!(0)),
        ];
    };
    let r = &c.cell_types()[1];
    let (count, fraction, closeness, y_separation) = match t.placement {
        TypePlacement::Random => (
            t.count.unwrap_or(0),
            t.fraction.filter(|&f| f < 1.0).unwrap_or(0.0),
            0.0,
            0.0,
        ),
        TypePlacement::Inner => (0, 0.0, t.radius.unwrap_or(0.0), 0.0),
        TypePlacement::BelowY => (0, 0.0, 0.0, t.y_below.unwrap_or(0.0) / box_y),
    };
    // A fraction of 1 is every cell: CellSim3D reads it as numberOfCells.
    let count = if t.fraction == Some(1.0) {
        c.initial_centres().len() as u64
    } else {
        count
    };
    vec![
        ("useDifferentCell", json!(1)),
        ("SizeFactor", json!(r.forces.size)),
        ("StiffFactor", json!(r.forces.bond_stiffness / e)),
        ("GrowthRate", json!(r.pressure.growth)),
        (
            "divisionV",
            json!(t.division_volume.unwrap_or(c.division.volume_threshold)),
        ),
        // The key CellSim3D reads for the type's medium drag.
        ("gamma", json!(r.forces.medium_drag)),
        ("VisDamping", json!(r.forces.membrane_friction)),
        ("Apo_rate2", json!(r.apoptosis_rate)),
        ("squeeze_rate2", json!(r.pressure.squeeze)),
        ("numberOfCells", json!(count)),
        ("fractionOfCells", json!(fraction)),
        ("closenessToCenter", json!(closeness)),
        ("Yseparation", json!(y_separation)),
        ("chooseRandomCellIndices", json!(0)),
        ("daughtSame", json!(i32::from(t.daughters_keep_type))),
        ("duringGrowth", json!(1)),
        ("recalc_r0", json!(i32::from(!t.divides))),
    ]
}

/// What of the `[[cell_types]]` CellSim3D cannot express (in `none`) or does otherwise (in
/// `notes`).
fn cell_types(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) {
    let Some(t) = c.cell_types.first() else {
        return;
    };
    if c.cell_types.len() > 1 {
        none.push(format!(
            "{} cell types beside the default: CellSim3D has one (NewCell), which takes the \
             first, \"{}\"",
            c.cell_types.len(),
            t.name
        ));
    }
    if t.pressure_off_from_step.is_some() {
        none.push(
            "cell_types[0].pressure_off_from_step: CellSim3D's multigpu_y has no step after \
             which a type's pressure is 0 (its master branch's soft cells do, from \
             core.phase_count)"
                .into(),
        );
    }
    if !t.divides
        && t.bond_stiffness
            .is_none_or(|k| k == c.mechanics.bond_stiffness)
    {
        none.push(
            "cell_types[0].divides = false with the default's stiffness: CellSim3D stops a \
             type's divisions (recalc_r0) only where its stiffness differs"
                .into(),
        );
    }
    if t.placement == TypePlacement::Random {
        notes.push(
            "cell_types[0]: CellSim3D draws the cells of its second type by slot with \
             repetition (cellsim draws them without), so it may convert fewer and others"
                .into(),
        );
    }
}
