//! The mapping of each section of the parameter table to the configuration: stiffnesses as
//! multiples of `Youngs_mod`, the steps, the division-plane basis, the box and its walls, the
//! initial layout and the pins, the noise and the seed, apoptosis.

use cellsim_sim::config::{
    Boundary, Config, LayoutKind, NoiseKind, PinPlacement, PlaneAxis, PlaneChoice,
};

use super::reader::{ImportError, Reader};

/// Maps every section `r` holds into `c`, recording what it finds in `r`.
pub(super) fn map_sections(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    let e = mechanics(r, c)?;
    growth_and_division(r, c)?;
    time(r, c)?;
    division_plane(r, c)?;
    let (len, min) = domain(r, c, e)?;
    layout(r, c, len, min)?;
    pins(r, c)?;
    noise_and_seed(r, c)?;
    apoptosis(r, c)?;
    // The optional features of their own sections or keys (extras.rs), the cell types
    // (types.rs; after the layout and apoptosis, which they read).
    super::extras::corrections(r, c)?;
    super::extras::asymmetric_division(r, c)?;
    super::extras::counting(r, c)?;
    super::types::new_cell(r, c, e)?;
    super::types::soft_cells(r, c, e)?;
    super::types::population(r);
    Ok(())
}

/// The mechanics (the stiffnesses as multiples of `Youngs_mod`, which it returns), the contact
/// forces and the drag.
fn mechanics(r: &mut Reader<'_>, c: &mut Config) -> Result<f64, ImportError> {
    let e = r.num("core", "Youngs_mod")?;
    c.mechanics.node_mass = r.num("core", "particle_mass")?;
    c.mechanics.bond_stiffness = r.num("core", "stiffFactor1")? * e;
    c.mechanics.internal_damping = r.num("core", "internal_damping")?;
    // multigpu_y's angle constant is Youngs_mod itself (not a key of the file).
    c.mechanics.angle_stiffness = if r.flag("core", "constrainAngles")? {
        e
    } else {
        0.0
    };
    c.contact.attraction_stiffness = r.num("core", "attraction_strength")? * e;
    c.contact.attraction_range = r.num("core", "attraction_range")?;
    c.contact.repulsion_stiffness = r.num("core", "repulsion_strength")? * e;
    c.contact.repulsion_range = r.num("core", "repulsion_range")?;
    c.division.half_gap = 0.5 * c.contact.repulsion_range;
    c.contact.membrane_friction = r.num("core", "viscotic_damping")?;
    c.medium.drag = r.num("core", "gamma_visc")?;
    Ok(e)
}

/// The division volume, the pressures, the sphericity test.
fn growth_and_division(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    c.division.volume_threshold = r.num("core", "division_Vol")?;
    c.growth.min_pressure = r.num("core", "minPressure")?;
    c.growth.max_pressure = r.num("core", "maxPressure")?;
    c.growth.pressure_growth = r.num("core", "growth_rate")?;
    if !r.flag("core", "checkSphericity")? {
        c.division.sphericity_tolerance = None;
    }
    Ok(())
}

/// The time step, the steps and the output interval.
fn time(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    c.run.dt = r.num("core", "time_interval")?;
    let t = r.num("core", "div_time_steps")?;
    let extra = r.num("core", "non_div_time_steps")?;
    if t < 0.0 || extra < 0.0 || t.fract() != 0.0 || extra.fract() != 0.0 || t + extra > 9e18 {
        return Err(ImportError::Type {
            file: r.file.to_string(),
            key: "core.div_time_steps".into(),
            value: format!(
                "{} (non_div_time_steps {})",
                r.shown("core", "div_time_steps", t),
                r.shown("core", "non_div_time_steps", extra)
            ),
            expected: "step counts must be whole numbers of at least 0, together at most 9e18"
                .into(),
        });
    }
    c.run.steps = (t + extra) as u64;
    if extra > 0.0 {
        r.unsupported.push(format!(
            "a final phase without division (core.non_div_time_steps = {extra}): cellsim divides throughout the {} steps",
            c.run.steps
        ));
    }
    let w = r.num("core", "trajWriteInt")?;
    if !(w >= 1.0 && w.fract() == 0.0 && w <= 9e18) {
        return Err(ImportError::Type {
            file: r.file.to_string(),
            key: "core.trajWriteInt".into(),
            value: r.shown("core", "trajWriteInt", w),
            expected: "must be a whole number of at least 1 (the output interval in steps)".into(),
        });
    }
    c.run.output_every = w as u64;
    Ok(())
}

/// The division planes.
fn division_plane(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    if r.flag("divParams", "useDivPlaneBasis")? {
        let v = [
            r.num("divParams", "divPlaneBasisX")?,
            r.num("divParams", "divPlaneBasisY")?,
            r.num("divParams", "divPlaneBasisZ")?,
        ];
        if v == [0.0; 3] {
            // CellSim3D normalises a zero basis to NaN normals and stops at its next check.
            return Err(ImportError::Type {
                file: r.file.to_string(),
                key: "divParams.divPlaneBasisX/Y/Z".into(),
                value: format!("({}, {}, {})", v[0], v[1], v[2]),
                expected: "with divParams.useDivPlaneBasis on, the basis vector must not be zero                            (CellSim3D's planes would have no direction: its normals come out                            NaN); give the vector the planes contain, e.g. (0, 0, 1)"
                    .into(),
            });
        }
        if v[1] == 0.0 && v[0] != 0.0 {
            r.notes.push(format!(
                "divParams.divPlaneBasis = ({}, {}, {}): with no y component and a non-zero x,                  CellSim3D's basis construction gives normals that are not unit vectors and                  stops at the first division; cellsim's planes contain the vector",
                v[0], v[1], v[2]
            ));
        }
        if v[0] == 0.0 && v[1] == 0.0 {
            c.division.plane = PlaneChoice::Epithelial;
        } else {
            c.division.plane = PlaneChoice::Containing;
            c.division.plane_vector = v;
        }
    } else {
        c.division.plane = PlaneChoice::Isotropic;
    }
    Ok(())
}

/// The box: each axis open, walled or periodic, the wall stiffness `100 E` and threshold;
/// returns the box lengths and lower bounds.
fn domain(r: &mut Reader<'_>, c: &mut Config, e: f64) -> Result<([f64; 3], [f64; 3]), ImportError> {
    let len = [
        r.num("boxParams", "box_len_x")?,
        r.num("boxParams", "box_len_y")?,
        r.num("boxParams", "box_len_z")?,
    ];
    let min = [
        r.opt("boxParams", "BoxMin_x").unwrap_or(0.0),
        r.opt("boxParams", "BoxMin_y").unwrap_or(0.0),
        r.opt("boxParams", "BoxMin_z").unwrap_or(0.0),
    ];
    let rigid = r.flag("boxParams", "useRigidSimulationBox")?;
    let pbc = r.opt("boxParams", "usePBCs").is_some_and(|v| v != 0.0);
    let rigid_axis = [
        r.opt("boxParams", "useRigidBoxX").is_some_and(|v| v != 0.0),
        r.opt("boxParams", "useRigidBoxY").is_some_and(|v| v != 0.0),
        r.opt("boxParams", "useRigidBoxZ").is_some_and(|v| v != 0.0),
    ];
    // CellSim3D keeps the shear rate beside useLEbc in boxParams; older files have it in core.
    let shear = ["boxParams", "core"]
        .into_iter()
        .find_map(|sec| r.opt(sec, "shear_rate").map(|v| (sec, v)));
    let lebc = r.opt("boxParams", "useLEbc").is_some_and(|v| v != 0.0);
    if lebc {
        // CellSim3D's Lees–Edwards box is periodic without a rigid box or its periodic
        // boundaries (it stops with either), and needs y periodic.
        let refuse = |key: &str, value: f64, expected: &str| ImportError::Type {
            file: r.file.to_string(),
            key: key.into(),
            value: value.to_string(),
            expected: expected.into(),
        };
        if rigid {
            return Err(refuse(
                "boxParams.useRigidSimulationBox",
                1.0,
                "0 with boxParams.useLEbc = 1 (CellSim3D stops: the Lees–Edwards box has no rigid \
                 walls)",
            ));
        }
        if pbc {
            return Err(refuse(
                "boxParams.usePBCs",
                1.0,
                "0 with boxParams.useLEbc = 1 (CellSim3D stops: the Lees–Edwards boundaries are \
                 its periodic boundaries)",
            ));
        }
        if rigid_axis[0] || rigid_axis[1] {
            let k = if rigid_axis[0] { "X" } else { "Y" };
            return Err(refuse(
                &format!("boxParams.useRigidBox{k}"),
                1.0,
                "0 with boxParams.useLEbc = 1 (the shear needs x and y periodic)",
            ));
        }
        let rate = match shear {
            Some((_, rate)) => rate,
            None => r.num("boxParams", "shear_rate")?,
        };
        c.domain.shear_rate = rate;
        if rate == 0.0 {
            r.notes.push(
                "boxParams.useLEbc = 1 with shear_rate 0: periodic boundaries without shear".into(),
            );
        }
    } else if let Some((sec, v)) = shear {
        r.notes.push(format!(
            "{sec}.shear_rate = {v} is the Lees–Edwards shear rate, unused with \
             boxParams.useLEbc off (as in CellSim3D)"
        ));
    }
    for (a, axis) in [&mut c.domain.x, &mut c.domain.y, &mut c.domain.z]
        .into_iter()
        .enumerate()
    {
        // Lees–Edwards: every axis periodic from 0 (z walled where useRigidBoxZ asks, as with
        // usePBCs).
        let periodic = pbc || lebc;
        let (lo, hi) = if periodic {
            (0.0, len[a])
        } else {
            (min[a], len[a])
        };
        if periodic && !rigid_axis[a] {
            axis.boundary = Boundary::Periodic;
        } else if rigid || (periodic && rigid_axis[a]) {
            axis.boundary = Boundary::Wall;
        } else {
            axis.boundary = Boundary::Open;
        }
        axis.lo = lo;
        axis.hi = hi;
    }
    if !rigid && !pbc && !lebc {
        r.notes.push(
            "no rigid box and no periodic boundaries: every axis is open (the box lengths only place the cells)".into(),
        );
    }
    c.domain.wall_stiffness = 100.0 * e;
    c.domain.wall_threshold = match (
        r.opt("boxParams", "threshDist"),
        r.opt("walls", "threshDist"),
    ) {
        (Some(v), _) | (None, Some(v)) => v,
        (None, None) => r.num("core", "threshDist")?,
    };
    Ok((len, min))
}

/// The initial layout. CellSim3D's "centre" is half the box lengths `len` (BoxMin `min` aside),
/// and its line starts 1 from the lower x bound (at that centre with LineCenter) and 1.25 from
/// the lower y bound.
fn layout(
    r: &mut Reader<'_>,
    c: &mut Config,
    len: [f64; 3],
    min: [f64; 3],
) -> Result<(), ImportError> {
    let centre = [0.5 * len[0], 0.5 * len[1], 0.5 * len[2]];
    c.layout.origin = centre;
    if r.opt("boxParams", "line").is_some_and(|v| v != 0.0) {
        c.layout.kind = LayoutKind::Line;
        c.layout.axis = PlaneAxis::Y;
        c.layout.spacing = 2.5;
        let x0 = if r.opt("boxParams", "LineCenter").is_some_and(|v| v != 0.0) {
            centre[0]
        } else {
            c.domain.x.lo + 1.0
        };
        c.layout.origin = [x0, 1.25 + c.domain.y.lo, centre[2]];
        let count = ((len[1] - c.domain.y.lo) / 2.5).floor().max(1.0);
        if count > cellsim_sim::config::MAX_INITIAL_CELLS as f64 {
            return Err(ImportError::Type {
                file: r.file.to_string(),
                key: "boxParams.box_len_y".into(),
                value: format!("{} (BoxMin_y {})", len[1], min[1]),
                expected: format!(
                    "boxParams.line lays cells 2.5 apart along y: a box this long would hold \
                     {count:e} of them, more than the {} initial cells cellsim takes",
                    cellsim_sim::config::MAX_INITIAL_CELLS
                ),
            });
        }
        c.layout.count = count as usize;
        r.notes.push(format!(
            "boxParams.line: a line of {} cells along y at spacing 2.5 (CellSim3D takes the count from its command line; set layout.count)",
            c.layout.count
        ));
    } else {
        c.layout.kind = LayoutKind::Single;
        for k in ["rand_pos", "plane"] {
            if r.opt("boxParams", k).is_some_and(|v| v != 0.0) {
                r.unsupported.push(format!(
                    "the initial layout boxParams.{k}: cellsim starts from one cell at the box centre (see layout.kind for line and grid layouts)"
                ));
            }
        }
    }
    Ok(())
}

/// The pinned cells (`boxParams.impurity`).
fn pins(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    if r.opt("boxParams", "impurity").is_some_and(|v| v != 0.0) {
        let n = r.num("boxParams", "impurityNum")?;
        let most = cellsim_sim::config::MAX_PINS;
        if !(n >= 0.0 && n.fract() == 0.0 && n <= most as f64) {
            return Err(ImportError::Type {
                file: r.file.to_string(),
                key: "boxParams.impurityNum".into(),
                value: r.shown("boxParams", "impurityNum", n),
                expected: format!(
                    "must be a whole number of pinned cells from 0 to {most} (the most cellsim \
                     places)"
                ),
            });
        }
        c.disorder.placement = PinPlacement::Uniform;
        c.disorder.count = n as usize;
        r.notes.push(format!(
            "boxParams.impurity: {n} pinned cells placed uniformly at random without overlap (disorder.count)"
        ));
    }
    Ok(())
}

/// The noise and the seed.
fn noise_and_seed(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    if r.flag("rand_params", "add_rands")? {
        c.medium.noise = NoiseKind::Gaussian;
        c.medium.noise_sigma = r.num("rand_params", "rand_scale_factor")?;
    } else {
        c.medium.noise = NoiseKind::None;
    }
    let seed = r.num("rand_params", "rand_seed")?;
    if seed < 0.0 {
        r.notes.push(format!(
            "rand_params.rand_seed = {seed} (a clock seed in CellSim3D): cellsim runs are reproducible, seed {} is used",
            c.run.seed
        ));
    } else if seed <= 9e18 {
        // CellSim3D's JSON reader takes the integer part of a fractional seed.
        c.run.seed = seed.trunc() as u64;
        if seed.fract() != 0.0 {
            r.notes.push(format!(
                "rand_params.rand_seed = {seed} is not a whole number: CellSim3D reads its \
                 integer part, and so does cellsim (seed {})",
                c.run.seed
            ));
        }
    } else {
        return Err(ImportError::Type {
            file: r.file.to_string(),
            key: "rand_params.rand_seed".into(),
            value: seed.to_string(),
            expected: "must be a whole number from 0 to 9e18 (negative: a clock seed)".into(),
        });
    }
    Ok(())
}

/// Names the CellSim3D key(s) a cellsim key came from, and whether they were missing.
pub(super) fn origin_hint(key: &str, missing: &[String]) -> String {
    // Keys of a section's subtable (`domain.x.hi`) come from the same CellSim3D keys.
    let section = |prefix: &str| key == prefix || key.starts_with(&format!("{prefix}."));
    let from: &[&str] = match key {
        "mechanics.node_mass" => &["core.particle_mass"],
        "mechanics.bond_stiffness" => &["core.stiffFactor1", "core.Youngs_mod"],
        "mechanics.internal_damping" => &["core.internal_damping"],
        "contact.attraction_stiffness" => &["core.attraction_strength", "core.Youngs_mod"],
        "contact.repulsion_stiffness" => &["core.repulsion_strength", "core.Youngs_mod"],
        "contact.attraction_range" => &["core.attraction_range"],
        "contact.repulsion_range" => &["core.repulsion_range"],
        "contact.membrane_friction" => &["core.viscotic_damping"],
        "division.volume_threshold" => &["core.division_Vol"],
        "division.half_gap" => &["core.repulsion_range"],
        "division.plane_vector" => &[
            "divParams.divPlaneBasisX",
            "divParams.divPlaneBasisY",
            "divParams.divPlaneBasisZ",
        ],
        "run.dt" => &["core.time_interval"],
        "run.steps" => &["core.div_time_steps", "core.non_div_time_steps"],
        "run.output_every" => &["core.trajWriteInt"],
        "run.seed" => &["rand_params.rand_seed"],
        "growth.min_pressure" => &["core.minPressure"],
        "growth.max_pressure" => &["core.maxPressure"],
        "growth.pressure_growth" => &["core.growth_rate"],
        "medium.drag" => &["core.gamma_visc"],
        "medium.noise_sigma" => &["rand_params.rand_scale_factor"],
        "domain.wall_stiffness" => &["core.Youngs_mod"],
        "domain.wall_threshold" => &["boxParams.threshDist"],
        "layout.count" => &["boxParams.box_len_y", "boxParams.BoxMin_y"],
        "layout.origin" | "layout.spacing" => &[
            "boxParams.box_len_x",
            "boxParams.box_len_y",
            "boxParams.box_len_z",
            "boxParams.BoxMin_x",
            "boxParams.BoxMin_y",
            "boxParams.BoxMin_z",
        ],
        "disorder.count" | "disorder.density" => &["boxParams.impurityNum"],
        "apoptosis.start_population" => &["apoptosis.popToStartApo"],
        "apoptosis.rate" => &["apoptosis.Apo_ratio"],
        "apoptosis.squeeze_rate" => &["apoptosis.squeeze_rate"],
        "apoptosis.death_volume" => &["apoptosis.apoptosis_Vol"],
        _ if section("domain.x") => &["boxParams.box_len_x", "boxParams.BoxMin_x"],
        _ if section("domain.y") => &["boxParams.box_len_y", "boxParams.BoxMin_y"],
        _ if section("domain.z") => &["boxParams.box_len_z", "boxParams.BoxMin_z"],
        _ => &[],
    };
    if from.is_empty() {
        return String::new();
    }
    let miss: Vec<&str> = from
        .iter()
        .copied()
        .filter(|k| missing.iter().any(|m| m == k))
        .collect();
    let mut s = format!(" (from {})", from.join(" and "));
    if !miss.is_empty() {
        s.push_str(&format!(
            "; {} missing from the file, so read as 0 as CellSim3D does",
            miss.join(" and ")
        ));
    }
    s
}

/// Apoptosis (`apoptosis`): the switch `apoptosis.apoptosis`, the start population
/// `popToStartApo` (CellSim3D reads it into an integer: its whole part), the rate `Apo_ratio`,
/// `squeeze_rate` (the file's positive number, which CellSim3D negates into the dying cells'
/// growth rate, is cellsim's `squeeze_rate` as it stands) and the death volume
/// `apoptosis_Vol`. With the switch on, a missing parameter reads as 0 as in CellSim3D; with it
/// off, the parameters present are kept and the others keep cellsim's defaults.
fn apoptosis(r: &mut Reader<'_>, c: &mut Config) -> Result<(), ImportError> {
    const S: &str = "apoptosis";
    if r.root.get(S).is_none() {
        return Ok(());
    }
    let on = r.opt(S, "apoptosis").is_some_and(|v| v != 0.0);
    c.apoptosis.enabled = on;
    let read = |r: &mut Reader<'_>, key: &str| -> Result<Option<f64>, ImportError> {
        if on || r.get(S, key).is_some() {
            r.num(S, key).map(Some)
        } else {
            Ok(None)
        }
    };
    if let Some(n) = read(r, "popToStartApo")? {
        if !(n.is_finite() && n.abs() <= 9e18) {
            return Err(ImportError::Type {
                file: r.file.to_string(),
                key: "apoptosis.popToStartApo".into(),
                value: r.shown(S, "popToStartApo", n),
                expected: "must be a number of cells from 0 to 9e18".into(),
            });
        }
        // CellSim3D compares the cell count with the whole part; a negative one is passed at
        // once, as 0 is.
        let whole = n.trunc().max(0.0);
        if whole != n {
            r.notes.push(format!(
                "apoptosis.popToStartApo = {n}: CellSim3D compares the cell count with its whole \
                 part, {}, and so does cellsim (apoptosis.start_population)",
                whole
            ));
        }
        c.apoptosis.start_population = whole as u64;
    }
    if let Some(v) = read(r, "Apo_ratio")? {
        c.apoptosis.rate = v;
    }
    if let Some(v) = read(r, "squeeze_rate")? {
        c.apoptosis.squeeze_rate = v;
    }
    if let Some(v) = read(r, "apoptosis_Vol")? {
        c.apoptosis.death_volume = v;
    }
    if on {
        r.notes.push(format!(
            "apoptosis.apoptosis = 1: cells start dying at random once the colony has more than \
             {} cells; their pressure falls by squeeze_rate = {} per step and they are removed \
             below apoptosis_Vol = {}, tested every step (not only in the division phase) \
             ([apoptosis])",
            c.apoptosis.start_population, c.apoptosis.squeeze_rate, c.apoptosis.death_volume
        ));
    } else {
        r.notes.push(format!(
            "section \"apoptosis\" (cell death and removal) is present but off \
             (apoptosis.apoptosis = {}); its parameters are kept in [apoptosis]",
            r.opt(S, "apoptosis").unwrap_or(0.0)
        ));
    }
    Ok(())
}
