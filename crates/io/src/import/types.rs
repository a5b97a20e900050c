//! CellSim3D's cell types to `[[cell_types]]`: the second cell type of `multigpu_y`
//! (`NewCell`) and the soft cells of `master` (`stiffnessParams`), each with the rule that
//! chooses its cells at the start; and the population model (`population`), which `multigpu_y`
//! reads but never runs.

use cellsim_sim::config::{CellTypeSection, Config, TypePlacement};

use super::reader::{ImportError, Reader, truthy};

/// Whether `section.key` is on (non-zero, as CellSim3D reads a switch).
fn on(r: &Reader<'_>, section: &str, key: &str) -> bool {
    r.root
        .get(section)
        .and_then(|s| s.get(key))
        .is_some_and(truthy)
}

/// `NewCell` with `useDifferentCell` on to a `[[cell_types]]` table named "second":
/// `SizeFactor` (size), `StiffFactor` times `Youngs_mod` (bond stiffness), `GrowthRate`,
/// `divisionV`, `VisDamping` (membrane friction), `Apo_rate2`, `squeeze_rate2`, `daughtSame`;
/// the medium drag from the key CellSim3D reads, `gamma` (0 when it is missing, as in the
/// shipped file, which names it `gammaV`); the placement from `closenessToCenter` (inner),
/// `Yseparation` times `box_len_y` (below-y), or `fractionOfCells` / `numberOfCells` (random);
/// `recalc_r0` with a stiffness other than type 0's stops the type's cells from dividing. The
/// late conversion (`duringGrowth = 0`) is not simulated.
pub(super) fn new_cell(r: &mut Reader<'_>, c: &mut Config, e: f64) -> Result<(), ImportError> {
    const S: &str = "NewCell";
    if r.root.get(S).is_none() {
        return Ok(());
    }
    if !on(r, S, "useDifferentCell") {
        r.notes.push(format!(
            "section \"{S}\" (a second cell type) is present but off ({S}.useDifferentCell = {})",
            r.opt(S, "useDifferentCell").unwrap_or(0.0)
        ));
        return Ok(());
    }
    let mut t = CellTypeSection::new("second", TypePlacement::Random);
    t.size = r.num(S, "SizeFactor")?;
    let stiffness = r.num(S, "StiffFactor")? * e;
    t.bond_stiffness = Some(stiffness);
    t.pressure_growth = Some(r.num(S, "GrowthRate")?);
    t.division_volume = Some(r.num(S, "divisionV")?);
    t.membrane_friction = Some(r.num(S, "VisDamping")?);
    t.medium_drag = Some(r.opt(S, "gamma").unwrap_or(0.0));
    if let Some(v) = r.opt(S, "gammaV")
        && r.opt(S, "gamma").is_none()
    {
        r.notes.push(format!(
            "{S}.gammaV = {v} is not read by CellSim3D, which reads {S}.gamma (missing: 0): the \
             second type has no medium drag, as in CellSim3D (cell_types[].medium_drag = 0; \
             set it to {v} for the drag the file names)"
        ));
    }
    if c.apoptosis.enabled {
        t.apoptosis_rate = Some(r.num(S, "Apo_rate2")?);
        let q = r.num(S, "squeeze_rate2")?;
        if q > 0.0 {
            t.squeeze_rate = Some(q);
        }
    }
    t.daughters_keep_type = r.opt(S, "daughtSame").is_none_or(|v| v != 0.0);
    if on(r, S, "recalc_r0") && stiffness != c.mechanics.bond_stiffness {
        t.divides = false;
        r.notes.push(format!(
            "{S}.recalc_r0 = 1 with a stiffness other than stiffFactor1's: the second type's \
             cells never divide, as in CellSim3D (cell_types[].divides = false)"
        ));
    }
    if r.opt(S, "duringGrowth").is_some_and(|v| v == 0.0) {
        r.unsupported.push(format!(
            "{S}.duringGrowth = 0: a conversion of cells to the second type at the end of the \
             division phase (CellSim3D's own version of it copies stale per-cell arrays); the \
             types are chosen at the start"
        ));
    }
    let n0 = c.initial_centres().len();
    let closeness = r.opt(S, "closenessToCenter").unwrap_or(0.0);
    let y_separation = r.opt(S, "Yseparation").unwrap_or(0.0);
    if closeness > 0.0 && closeness < 1.0 {
        t.placement = TypePlacement::Inner;
        t.radius = Some(closeness);
    } else if y_separation > 0.0 && y_separation < 1.0 {
        t.placement = TypePlacement::BelowY;
        t.y_below = Some(y_separation * r.num("boxParams", "box_len_y")?);
    } else {
        let f = r.opt(S, "fractionOfCells").unwrap_or(0.0);
        if f > 0.0 && f < 1.0 {
            t.fraction = Some(f);
        } else {
            let n = r.num(S, "numberOfCells")?;
            let count = n.max(0.0).round() as u64;
            if count as usize > n0 {
                r.notes.push(format!(
                    "{S}.numberOfCells = {n} is more than the {n0} initial cells: CellSim3D then \
                     converts none; cellsim converts every cell"
                ));
            }
            t.count = Some(count);
        }
        r.notes.push(format!(
            "{S}: the cells of the second type are drawn without repetition from a stream of \
             the seed and each cell's id (CellSim3D draws slots with repetition, so it may \
             convert fewer)"
        ));
    }
    c.cell_types.push(t);
    Ok(())
}

/// `stiffnessParams` with `useDifferentStiffnesses` on (CellSim3D's `master` branch; its
/// `multigpu_y` reads no such section) to a `[[cell_types]]` table named "soft": the bond
/// stiffness `softStiffFactor` times `Youngs_mod`, nothing else of its own; the placement from
/// `closenessToCenter` (inner) or `numberOfSofterCells` / `fractionOfSofterCells` (random);
/// `daughtSameStiffness`; `recalc_r0` stops the soft cells from dividing; from
/// `core.phase_count` on they have no pressure.
pub(super) fn soft_cells(r: &mut Reader<'_>, c: &mut Config, e: f64) -> Result<(), ImportError> {
    const S: &str = "stiffnessParams";
    if r.root.get(S).is_none() {
        return Ok(());
    }
    if !on(r, S, "useDifferentStiffnesses") {
        r.notes.push(format!(
            "section \"{S}\" (soft cells with a second stiffness) is present but off \
             ({S}.useDifferentStiffnesses = {})",
            r.opt(S, "useDifferentStiffnesses").unwrap_or(0.0)
        ));
        return Ok(());
    }
    let mut t = CellTypeSection::new("soft", TypePlacement::Random);
    t.bond_stiffness = Some(r.num(S, "softStiffFactor")? * e);
    t.daughters_keep_type = r.opt(S, "daughtSameStiffness").is_none_or(|v| v != 0.0);
    if on(r, S, "recalc_r0") {
        t.divides = false;
        r.notes.push(format!(
            "{S}.recalc_r0 = 1: the soft cells never divide, as in CellSim3D's master branch \
             (whose recomputation of rest lengths after phase_count, which overwrites other \
             cells' rest lengths, is not reproduced)"
        ));
    }
    if let Some(p) = r.opt("core", "phase_count")
        && p >= 0.0
        && p < (c.run.steps as f64)
    {
        t.pressure_off_from_step = Some(p as u64);
    }
    if r.opt(S, "duringGrowth").is_some_and(|v| v == 0.0) {
        r.unsupported.push(format!(
            "{S}.duringGrowth = 0: a conversion of cells to soft cells at the end of the \
             division phase; the types are chosen at the start"
        ));
    }
    let closeness = r.opt(S, "closenessToCenter").unwrap_or(0.0);
    if closeness > 0.0 && closeness < 1.0 {
        t.placement = TypePlacement::Inner;
        t.radius = Some(closeness);
    } else {
        let f = r.opt(S, "fractionOfSofterCells").unwrap_or(0.0);
        let n = r.opt(S, "numberOfSofterCells").unwrap_or(0.0);
        if n > 0.0 {
            t.count = Some(n.round() as u64);
        } else if f > 0.0 && f < 1.0 {
            t.fraction = Some(f);
        } else {
            t.count = Some(0);
        }
    }
    r.notes.push(format!(
        "{S}: CellSim3D's multigpu_y ignores this section (its master branch reads it); \
         mapped to the type \"soft\""
    ));
    c.cell_types.push(t);
    Ok(())
}

/// `population`: `multigpu_y` reads the section but no step uses it (and forces `doPopModel`
/// to 0 unless it is exactly 1), so on or off the run is the same: a note, not a feature.
/// (CellSim3D's `master` branch scales the growth by `1 - N / max_pop` with `doPopModel = 1`;
/// with `max_pop` missing, as in every shipped file, no cell grows.)
pub(super) fn population(r: &mut Reader<'_>) {
    const S: &str = "population";
    if r.root.get(S).is_none() {
        return;
    }
    if on(r, S, "doPopModel") {
        r.notes.push(format!(
            "{S}.doPopModel = 1: CellSim3D's multigpu_y reads the population model's keys but \
             no step uses them, so the run is as without it (its master branch scales the \
             growth by 1 - N / max_pop, and with max_pop missing stops all growth); nothing \
             to map"
        ));
    } else {
        r.notes.push(format!(
            "section \"{S}\" (the population model, unused by CellSim3D's steps) is present \
             but off ({S}.doPopModel = {})",
            r.opt(S, "doPopModel").unwrap_or(0.0)
        ));
    }
}
