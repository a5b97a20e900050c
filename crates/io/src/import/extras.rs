//! The mapping of the optional features that cellsim has as their own sections or keys: the
//! centre-of-mass corrections (`core.correct_com`, `core.correct_Vcom` to `[corrections]`) and
//! asymmetric division (`divParams.asymDivision` to `division.asymmetric`), the counting of
//! divisions (the `counting` section to `[counting]`).

use cellsim_sim::config::{Boundary, Config};

use super::reader::{ImportError, Reader};

/// `core.correct_com` and `core.correct_Vcom` to `corrections.recentre` and
/// `corrections.remove_mean_velocity`, with notes where CellSim3D's correction differs from
/// cellsim's (its box centre `(box_len - BoxMin) / 2`, its x component of the mean velocity
/// taken from z when `ECMparams.ECM` is on).
pub(super) fn corrections(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    c.corrections.recentre = r.opt("core", "correct_com").is_some_and(|v| v != 0.0);
    c.corrections.remove_mean_velocity = r.opt("core", "correct_Vcom").is_some_and(|v| v != 0.0);
    if c.corrections.recentre {
        let axes = [&c.domain.x, &c.domain.y, &c.domain.z];
        for (name, a) in ["x", "y", "z"].into_iter().zip(axes) {
            if a.boundary != Boundary::Open && a.lo != 0.0 {
                r.notes.push(format!(
                    "core.correct_com: CellSim3D recentres to (box_len_{name} - BoxMin_{name}) / 2 \
                     = {}, which is not the middle of the box when BoxMin_{name} = {} is not 0; \
                     cellsim recentres to the middle, {}",
                    0.5 * (a.hi - a.lo),
                    a.lo,
                    0.5 * (a.hi + a.lo)
                ));
            }
        }
        r.notes.push(
            "core.correct_com: on an open axis cellsim recentres to the mean of the initial \
             cells' centres (CellSim3D: half the box length)"
                .into(),
        );
    }
    let ecm = r
        .root
        .get("ECMparams")
        .and_then(|s| s.get("ECM"))
        .is_some_and(super::reader::truthy);
    if c.corrections.remove_mean_velocity && ecm {
        r.notes.push(
            "core.correct_Vcom with ECMparams.ECM on: CellSim3D then subtracts the mean z \
             velocity from the x velocities (a slip in its code) and so never removes the x \
             drift; cellsim removes the mean velocity in all three components"
                .into(),
        );
    }
    Ok(())
}

/// `divParams.asymDivision` to `division.asymmetric`, with the note that the fractions are
/// drawn per division rather than per memory slot.
pub(super) fn asymmetric_division(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    c.division.asymmetric = r.opt("divParams", "asymDivision").is_some_and(|v| v != 0.0);
    if c.division.asymmetric {
        r.notes.push(
            "divParams.asymDivision: the plane's offset fraction is drawn per division from              the dividing cell's id and the step (CellSim3D draws one per memory slot at start,              so its fractions depend on where daughters land in memory)"
                .into(),
        );
    }
    Ok(())
}

/// The `counting` section to `[counting]` when its switch (`countcells`, or `countCells` as some
/// files spell it) is on; off, the section is left at its defaults. CellSim3D reads a bin of
/// 0 steps as 1 and turns the internal-only counting off, with a message, for a radius
/// fraction outside [0.4, 0.8]; so does the import.
pub(super) fn counting(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    let Some(section) = r.root.get("counting") else {
        return Ok(());
    };
    let switch = ["countcells", "countCells"]
        .into_iter()
        .find(|k| section.get(*k).is_some());
    let on = switch.is_some_and(|k| section.get(k).is_some_and(super::reader::truthy));
    let Some(k) = switch else {
        r.notes.push(
            "section \"counting\" has no countcells key: read as off, as CellSim3D reads a \
             missing key as 0"
                .into(),
        );
        return Ok(());
    };
    if !on {
        r.notes.push(format!(
            "section \"counting\" (the mitotic index) is present but off (counting.{k} = 0)"
        ));
        return Ok(());
    }
    c.counting.enabled = true;
    let w = r.opt("counting", "cell_count_int").unwrap_or(0.0);
    if !(w >= 0.0 && w.fract() == 0.0 && w <= 9e18) {
        return Err(ImportError::Type {
            file: r.file.to_string(),
            key: "counting.cell_count_int".into(),
            value: w.to_string(),
            expected: "must be a whole number of steps of at least 0 (0 reads as 1)".into(),
        });
    }
    c.counting.interval = (w as u64).max(1);
    if w == 0.0 {
        r.notes
            .push("counting.cell_count_int = 0 reads as 1, as in CellSim3D".into());
    }
    if c.counting.interval > c.run.steps.saturating_add(1) {
        r.notes.push(format!(
            "counting.cell_count_int = {} is longer than the run ({} steps): CellSim3D stops \
             at start with such a bin; cellsim writes no bins",
            c.counting.interval, c.run.steps
        ));
    }
    let internal = r
        .opt("counting", "count_only_internal_cells?")
        .is_some_and(|v| v != 0.0);
    let f = r.opt("counting", "radius_cutoff").unwrap_or(0.0);
    if internal {
        if (0.4..=0.8).contains(&f) {
            c.counting.internal_only = true;
            c.counting.radius_cutoff = f;
        } else {
            r.notes.push(format!(
                "counting.radius_cutoff = {f} is outside CellSim3D's [0.4, 0.8], so CellSim3D \
                 counts every division, and so does the import (counting.internal_only = false)"
            ));
        }
    }
    let name = section
        .get("mit-index_file_name")
        .map_or_else(|| "(none)".to_string(), super::reader::brief);
    r.notes.push(format!(
        "counting.mit-index_file_name = {name}: cellsim writes the mitotic index as \
         mitotic_index.csv, with a header and a row per bin, whole at the end of the run \
         (counting.overwrite_mit_ind_file? has no counterpart)"
    ));
    Ok(())
}
