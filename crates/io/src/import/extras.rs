//! The mapping of the optional features that cellsim has as their own sections or keys: the
//! centre-of-mass corrections (`core.correct_com`, `core.correct_Vcom` to `[corrections]`) and
//! asymmetric division (`divParams.asymDivision` to `division.asymmetric`).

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
