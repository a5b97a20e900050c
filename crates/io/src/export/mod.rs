//! Export of a [`Config`] as a CellSim3D input file (`inp.json`), the inverse of
//! [`import`](crate::import).
//!
//! The file is written for CellSim3D's `multigpu_y` branch (the paper authors' code) run on one
//! MPI rank as `CellDiv N inp.json 1 1 1`, N being [`Export::cells`]. Every section and key that
//! branch reads is written, so that nothing reads as 0 by being missing; the features cellsim
//! does not have (ECM, colloids, apoptosis, a second cell type, centre-of-mass corrections,
//! restarts) are written switched off. Every cellsim setting that CellSim3D cannot express is
//! named in [`Export::no_counterpart`], and every mapping that is not one to one (a transposed
//! box, a shifted line of cells, a seed brought into CellSim3D's range) in [`Export::notes`].
//!
//! CellSim3D's stiffnesses are factors of `Youngs_mod` E, which is also its angle stiffness
//! and a hundredth of its wall stiffness: E is cellsim's angle stiffness (the paper's 1000),
//! and the bond, adhesion and repulsion stiffnesses are written as factors of it.

use serde_json::{Value, json};

use cellsim_sim::config::{
    Boundary, Config, ConfigError, LayoutKind, NoiseKind, PinPlacement, PlaneAxis, PlaneChoice,
    PressureForm,
};

/// The result of an export.
#[derive(Clone, Debug, PartialEq)]
pub struct Export {
    /// The `inp.json` text.
    pub json: String,
    /// The number of initial cells, CellSim3D's first command-line argument.
    pub cells: usize,
    /// Whether x and y were swapped (CellSim3D lays a line of cells along y only).
    pub transposed: bool,
    /// cellsim settings CellSim3D cannot express, one line each (what was written instead).
    pub no_counterpart: Vec<String>,
    /// Mappings that are not one to one, one line each.
    pub notes: Vec<String>,
}

impl Export {
    /// The command line that runs the export (from a directory holding it as `inp.json` and
    /// CellSim3D's mesh files).
    pub fn command_line(&self) -> String {
        format!("CellDiv {} inp.json 1 1 1", self.cells)
    }
}

/// CellSim3D's constants that cellsim has as parameters: (cellsim key, CellSim3D's value).
const FIXED: &[(&str, f64)] = &[
    ("mechanics.angle_epsilon", 1e-3),
    ("mechanics.angle_clamp", 0.995),
    ("growth.pressure_factor", 3.0),
    ("division.sphericity_tolerance", 0.05),
    ("disorder.min_distance", 1.145),
    ("disorder.wall_margin", 0.6725),
];

/// Spacing of CellSim3D's line of initial cells, and the offset of the first from the wall.
const LINE_SPACING: f64 = 2.5;
const LINE_OFFSET: f64 = 1.0;
/// CellSim3D's `rand_seed` keys its RANMAR generator with (seed, 100 seed), valid to 300.
const MAX_SEED: u64 = 300;

/// Exports `config` (validated first) as CellSim3D's `inp.json`.
pub fn export_cellsim3d(config: &Config) -> Result<Export, ConfigError> {
    config.validate("the configuration to export")?;
    let mut none: Vec<String> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let c = transposed_if_needed(config, &mut notes);
    let transposed = c.layout.kind == LayoutKind::Line && config.layout.axis == PlaneAxis::X;

    // Mechanics: E is the angle stiffness (CellSim3D's angle constant is E itself).
    let angles = c.mechanics.angle_stiffness > 0.0;
    let e = if angles {
        c.mechanics.angle_stiffness
    } else if c.domain.wall_stiffness > 0.0 {
        c.domain.wall_stiffness / 100.0
    } else {
        1000.0
    };
    let wall_k = 100.0 * e;
    let walls_used = [&c.domain.x, &c.domain.y, &c.domain.z]
        .iter()
        .any(|a| a.boundary == Boundary::Wall);
    if walls_used && !close(c.domain.wall_stiffness, wall_k) {
        none.push(format!(
            "domain.wall_stiffness = {} (CellSim3D's walls are 100 Youngs_mod = {wall_k}, Youngs_mod \
             being the angle stiffness)",
            c.domain.wall_stiffness
        ));
    }
    let fixed_values = [
        c.mechanics.angle_epsilon,
        c.mechanics.angle_clamp,
        c.growth.pressure_factor,
        // none (no test) reads as a negative tolerance, which the check below skips
        c.division.sphericity_tolerance.unwrap_or(-1.0),
        c.disorder.min_distance,
        c.disorder.wall_margin,
    ];
    for ((key, theirs), ours) in FIXED.iter().zip(fixed_values) {
        let applies = match *key {
            "mechanics.angle_epsilon" | "mechanics.angle_clamp" => angles,
            "division.sphericity_tolerance" => ours >= 0.0,
            k if k.starts_with("disorder.") => c.pin_count() > 0,
            _ => true,
        };
        if applies && !close(ours, *theirs) {
            none.push(format!(
                "{key} = {ours} (a constant of CellSim3D's code: {theirs})"
            ));
        }
    }
    if c.growth.pressure_model != PressureForm::Radial {
        none.push(format!(
            "growth.pressure_model = \"{}\" (CellSim3D has only the radial 3 P r_hat; exported as radial)",
            c.growth.pressure_model
        ));
    }
    if !close(c.division.half_gap, 0.5 * c.contact.repulsion_range) {
        none.push(format!(
            "division.half_gap = {} (CellSim3D's is half the repulsion range, {})",
            c.division.half_gap,
            0.5 * c.contact.repulsion_range
        ));
    }
    if c.mechanics.cellsim3d_mesh.is_none() {
        notes.push(
            "CellSim3D runs with its own mesh files (C180, C180NN, C180_pentahexa); cellsim's \
             generated mesh differs from them by about 1 % (run cellsim with \
             mechanics.cellsim3d_mesh naming them for the same geometry)"
                .into(),
        );
    }

    // Time.
    let steps = c.run.steps;
    let (div_steps, non_div_steps) = if c.division.enabled {
        (steps, 0)
    } else {
        none.push(format!(
            "division.enabled = false (CellSim3D cannot switch division off; exported as {steps} \
             steps of its phase without division, non_div_time_steps)"
        ));
        (0, steps)
    };
    let write_every = largest_divisor_at_most(steps.max(1), c.run.output_every.max(1));
    if write_every != c.run.output_every {
        notes.push(format!(
            "run.output_every = {}: CellSim3D's trajWriteInt must divide the {steps} steps; {write_every} is written",
            c.run.output_every
        ));
    }
    if let Some(max) = c.run.max_cells {
        none.push(format!(
            "run.max_cells = {max} (CellSim3D divides until its capacity MaxNoofC180s and then aborts)"
        ));
    }

    // Noise and seed.
    let (add_rands, sigma) = match c.medium.noise {
        NoiseKind::Gaussian => (1, c.medium.noise_sigma),
        NoiseKind::None => (0, 0.0),
        NoiseKind::Thermal => {
            none.push(format!(
                "medium.noise = \"thermal\" at temperature {} (CellSim3D has only its gaussian \
                 noise, unrelated to the drag; exported without noise)",
                c.medium.temperature
            ));
            (0, 0.0)
        }
    };
    let seed = if (1..=MAX_SEED).contains(&c.run.seed) {
        c.run.seed
    } else {
        let s = (c.run.seed.wrapping_sub(1)) % MAX_SEED + 1;
        notes.push(format!(
            "run.seed = {}: CellSim3D's rand_seed must lie in 1..={MAX_SEED} (0 or less reads the clock); {s} is written",
            c.run.seed
        ));
        s
    };
    notes.push(
        "random numbers differ: CellSim3D draws its noise, division planes and pin positions \
         from its own generators, so runs agree only in distribution"
            .into(),
    );

    // Division plane.
    let (basis_on, basis) = match c.division.plane {
        PlaneChoice::Epithelial => (1, [0.0, 0.0, 1.0]),
        PlaneChoice::Isotropic => (0, [0.0, 0.0, 1.0]),
        PlaneChoice::Containing => {
            let v = c.division.plane_vector;
            if v[1] == 0.0 && v[0] != 0.0 {
                none.push(format!(
                    "division.plane_vector = {v:?} with no y component and a non-zero x: \
                     CellSim3D's basis construction stops with an error for such vectors"
                ));
            }
            (1, v)
        }
    };

    // Box.
    let axes = [&c.domain.x, &c.domain.y, &c.domain.z];
    let kinds: Vec<Boundary> = axes.iter().map(|a| a.boundary).collect();
    let any_periodic = kinds.contains(&Boundary::Periodic);
    let all_walls = kinds.iter().all(|b| *b == Boundary::Wall);
    let all_open = kinds.iter().all(|b| *b == Boundary::Open);
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    let centres = c.initial_centres();
    for (k, a) in axes.iter().enumerate() {
        if a.boundary == Boundary::Open {
            let (mn, mx) = centres.iter().fold((f64::MAX, f64::MIN), |(mn, mx), p| {
                (mn.min(p[k]), mx.max(p[k]))
            });
            lo[k] = 0.0;
            hi[k] = (mx + 50.0).max(2.0 * mn.max(1.0));
        } else {
            lo[k] = a.lo;
            hi[k] = a.hi;
        }
    }
    let name = ["x", "y", "z"];
    let (rigid, pbc, rigid_axis) = if all_walls {
        (1, 0, [0, 0, 0])
    } else if any_periodic {
        let mut ra = [0, 0, 0];
        for k in 0..3 {
            match kinds[k] {
                Boundary::Wall => ra[k] = 1,
                Boundary::Open => {
                    ra[k] = 1;
                    none.push(format!(
                        "domain.{}.boundary = \"open\" beside a periodic axis (CellSim3D's axes are \
                         periodic or walled then; exported with walls at 0 and {})",
                        name[k], hi[k]
                    ));
                }
                Boundary::Periodic => {}
            }
            if lo[k] != 0.0 {
                none.push(format!(
                    "domain.{}.lo = {} (with periodic boundaries CellSim3D's box starts at 0; \
                     exported as 0 to {})",
                    name[k], lo[k], hi[k]
                ));
                lo[k] = 0.0;
            }
        }
        (0, 1, ra)
    } else if all_open {
        notes.push(
            "every axis open: CellSim3D runs without walls; the box lengths written only size its \
             neighbour grid and place the cells"
                .into(),
        );
        (0, 0, [0, 0, 0])
    } else {
        for k in 0..3 {
            if kinds[k] == Boundary::Open {
                none.push(format!(
                    "domain.{}.boundary = \"open\" beside walls (CellSim3D has walls on every axis \
                     or none; exported with walls at {} and {})",
                    name[k], lo[k], hi[k]
                ));
            }
        }
        (1, 0, [0, 0, 0])
    };

    // Layout.
    let cells = centres.len();
    let (mut line, mut line_center) = (0, 0);
    match c.layout.kind {
        LayoutKind::Line => {
            line = 1;
            let o = c.layout.origin;
            let centre_x = 0.5 * hi[0];
            let x0 = if close(o[0], centre_x) {
                line_center = 1;
                centre_x
            } else {
                lo[0] + LINE_OFFSET
            };
            let want = [x0, lo[1] + 0.5 * LINE_SPACING, 0.5 * hi[2]];
            if !close(c.layout.spacing, LINE_SPACING) {
                none.push(format!(
                    "layout.spacing = {} (CellSim3D's line has spacing {LINE_SPACING})",
                    c.layout.spacing
                ));
            }
            let moved: Vec<String> = (0..3)
                .filter(|&k| !close(o[k], want[k]))
                .map(|k| format!("{} {} -> {}", name[k], o[k], want[k]))
                .collect();
            if !moved.is_empty() {
                none.push(format!(
                    "layout.origin = {o:?}: CellSim3D starts its line at {want:?} ({})",
                    moved.join(", ")
                ));
            }
            let capacity = ((hi[0] - lo[0]) / LINE_SPACING).floor() as usize;
            if cells > capacity {
                none.push(format!(
                    "{cells} cells on a line: CellSim3D refuses more than (box_len_x - BoxMin_x) / 2.5 = {capacity}"
                ));
            }
        }
        LayoutKind::Single => {
            let want = [0.5 * hi[0], 0.5 * hi[1], 0.5 * hi[2]];
            if (0..3).any(|k| !close(c.layout.origin[k], want[k])) {
                none.push(format!(
                    "layout.origin = {:?}: CellSim3D puts a single cell at half the box lengths, {want:?}",
                    c.layout.origin
                ));
            }
        }
        LayoutKind::Grid => {
            none.push(format!(
                "layout.kind = \"grid\" ({} x {} at spacing {}): CellSim3D's own grid (spacing 3 \
                 from the box centre) is used for the {cells} cells",
                c.layout.nx, c.layout.ny, c.layout.spacing
            ));
        }
    }
    if !close(c.layout.scale, 1.0) {
        none.push(format!(
            "layout.scale = {} (CellSim3D starts every cell at its rest shape)",
            c.layout.scale
        ));
    }

    // Pins.
    let pins = c.pin_count();
    let impurity = match c.disorder.placement {
        PinPlacement::None => 0,
        PinPlacement::Uniform => 1,
        PinPlacement::Gradient => {
            none.push(format!(
                "disorder.placement = \"gradient\" (CellSim3D places pins uniformly; the {pins} \
                 pins are exported as uniform)"
            ));
            1
        }
    };
    if impurity == 1 {
        if c.disorder.density > 0.0 {
            notes.push(format!(
                "disorder.density = {} is written as a count, boxParams.impurityNum = {pins}",
                c.disorder.density
            ));
        }
        if !c.disorder.flat {
            none.push(
                "disorder.flat = false (exported flat: CellSim3D's flatbox also puts pins in the mid-plane)".into(),
            );
        }
        notes.push(
            "CellSim3D draws pin centres from x = u (L_x - 1) + 1 (likewise y), also along a \
             periodic axis, so a strip about 1.7 wide at the start of each periodic axis has no \
             pins; cellsim places them uniformly over the period"
                .into(),
        );
    }

    // Capacity: a slab's cells never shrink below about a rest cell's footprint.
    let bounded = |k: usize| kinds[k] != Boundary::Open;
    let capacity = if bounded(0) && bounded(1) {
        let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
        let layers = ((hi[2] - lo[2]) / 1.8).ceil().max(1.0);
        ((area * layers).ceil() as usize).max(2 * cells).max(100)
    } else {
        notes.push(
            "an open axis in the plane: capacity MaxNoofC180s = 100000 (CellSim3D aborts beyond it)"
                .into(),
        );
        100_000
    };

    let v = section(vec![
        (
            "core",
            section(vec![
                ("MaxNoofC180s", json!(capacity)),
                ("MaxBuffer", json!(12000)),
                ("MaxNeighList", json!(128)),
                ("particle_mass", json!(c.mechanics.node_mass)),
                ("Youngs_mod", json!(e)),
                ("stiffFactor1", json!(c.mechanics.bond_stiffness / e)),
                ("internal_damping", json!(c.mechanics.internal_damping)),
                ("constrainAngles", json!(i32::from(angles))),
                (
                    "attraction_strength",
                    json!(c.contact.attraction_stiffness / e),
                ),
                ("attraction_range", json!(c.contact.attraction_range)),
                (
                    "repulsion_strength",
                    json!(c.contact.repulsion_stiffness / e),
                ),
                ("repulsion_range", json!(c.contact.repulsion_range)),
                ("viscotic_damping", json!(c.contact.membrane_friction)),
                ("gamma_visc", json!(c.medium.drag)),
                ("division_Vol", json!(c.division.volume_threshold)),
                (
                    "checkSphericity",
                    json!(i32::from(c.division.sphericity_tolerance.is_some())),
                ),
                ("minPressure", json!(c.growth.min_pressure)),
                ("maxPressure", json!(c.growth.max_pressure)),
                ("growth_rate", json!(c.growth.pressure_growth)),
                ("time_interval", json!(c.run.dt)),
                ("div_time_steps", json!(div_steps)),
                ("non_div_time_steps", json!(non_div_steps)),
                ("trajWriteInt", json!(write_every)),
                ("trajFileName", json!("inp.xyz")),
                ("binaryOutput", json!(1)),
                ("write_traj_file", json!(1)),
                ("write_vel_file", json!(0)),
                ("write_for_file", json!(0)),
                ("write_cm_file", json!(0)),
                ("write_vcm_file", json!(0)),
                ("write_fcm_file", json!(0)),
                ("write_cont_force", json!(0)),
                ("forces_file", json!("inp.csv")),
                ("Restart", json!(0)),
                ("correct_com", json!(0)),
                ("correct_Vcom", json!(0)),
                ("Polarity", json!(0)),
                ("doAdaptive_dt", json!(0)),
                ("dt_max", json!(c.run.dt)),
                ("dt_tol", json!(1e-8)),
                ("shear_rate", json!(0.0)),
                ("phase_count", json!(2_000_000_000u64)),
            ]),
        ),
        (
            "counting",
            section(vec![
                ("countcells", json!(0)),
                ("mit-index_file_name", json!("inp.dat")),
                ("count_only_internal_cells?", json!(0)),
                ("radius_cutoff", json!(0.6)),
                ("overwrite_mit_ind_file?", json!(1)),
                ("cell_count_int", json!(write_every)),
            ]),
        ),
        (
            "population",
            section(vec![
                ("doPopModel", json!(0)),
                ("totalFood", json!(0.0)),
                ("regular_consumption", json!(0.0)),
                ("division_consumption", json!(0.0)),
                ("death_release_food", json!(0.0)),
                ("haylimit", json!(0)),
                ("cellLifeTime", json!(0)),
                ("max_pop", json!(0)),
            ]),
        ),
        (
            "apoptosis",
            section(vec![
                ("apoptosis", json!(0)),
                ("popToStartApo", json!(0)),
                ("Apo_ratio", json!(0.0)),
                ("squeeze_rate", json!(0.0)),
                ("apoptosis_Vol", json!(0.0)),
            ]),
        ),
        (
            "ECMparams",
            section(vec![
                ("ECM", json!(0)),
                ("Max_ECM_nodes", json!(1)),
                ("Div_size", json!(1.0)),
                ("Buffer_size", json!(1)),
                ("MaxNeighList", json!(1)),
                ("mass", json!(c.mechanics.node_mass)),
                ("stiffness", json!(0.0)),
                ("stiffness_min", json!(0.0)),
                ("stiffness_max", json!(0.0)),
                ("vis_damp", json!(0.0)),
                ("gamma_env", json!(0.0)),
                ("vis_ecm_cell", json!(0.0)),
                ("attraction_range_ecm", json!(0.0)),
                ("repulsion_range_ecm", json!(0.0)),
                ("attraction_strength_ecm", json!(0.0)),
                ("repulsion_strength_ecm", json!(0.0)),
                ("clamped", json!(0)),
                ("write_traj_Ecm_file", json!(0)),
            ]),
        ),
        (
            "divParams",
            section(vec![
                ("useDivPlaneBasis", json!(basis_on)),
                ("divPlaneBasisX", json!(basis[0])),
                ("divPlaneBasisY", json!(basis[1])),
                ("divPlaneBasisZ", json!(basis[2])),
                ("asymDivision", json!(0)),
            ]),
        ),
        (
            "NewCell",
            section(vec![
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
            ]),
        ),
        (
            "ColloidParams",
            section(vec![
                ("colloidal_dynamics", json!(0)),
                ("dispersity", json!(0)),
                ("dispersity_max", json!(1.0)),
                ("dispersity_min", json!(1.0)),
                ("rand_vel", json!(0)),
                ("Two_Components", json!(0)),
                ("SizeFactor", json!(1.0)),
                ("Friction", json!(0.0)),
                ("Fraction", json!(0.0)),
                ("Xratio", json!(1.0)),
                ("Yratio", json!(1.0)),
                ("Zratio", json!(1.0)),
                ("RandInitDir", json!(0)),
                ("ReadInitialConf", json!(0)),
                ("Compressor", json!(0)),
                ("Compress_Value_X", json!(0.0)),
                ("Compress_Value_Y", json!(0.0)),
                ("Compress_Value_Z", json!(0.0)),
            ]),
        ),
        (
            "boxParams",
            section(vec![
                ("useRigidSimulationBox", json!(rigid)),
                ("usePBCs", json!(pbc)),
                ("useLEbc", json!(0)),
                ("useRigidBoxX", json!(rigid_axis[0])),
                ("useRigidBoxY", json!(rigid_axis[1])),
                ("useRigidBoxZ", json!(rigid_axis[2])),
                ("threshDist", json!(c.domain.wall_threshold)),
                ("box_len_x", json!(hi[0])),
                ("box_len_y", json!(hi[1])),
                ("box_len_z", json!(hi[2])),
                ("BoxMin_x", json!(lo[0])),
                ("BoxMin_y", json!(lo[1])),
                ("BoxMin_z", json!(lo[2])),
                ("flatbox", json!(1)),
                ("LineCenter", json!(line_center)),
                ("rand_pos", json!(0)),
                ("line", json!(line)),
                ("plane", json!(0)),
                ("impurity", json!(impurity)),
                ("impurityNum", json!(if impurity == 1 { pins } else { 0 })),
            ]),
        ),
        (
            "rand_params",
            section(vec![
                ("add_rands", json!(add_rands)),
                ("rand_seed", json!(seed)),
                ("rand_dist", json!(0)),
                ("rand_scale_factor", json!(sigma)),
            ]),
        ),
    ]);
    Ok(Export {
        json: pretty(&v),
        cells,
        transposed,
        no_counterpart: none,
        notes,
    })
}

/// The configuration with x and y swapped when its line of cells runs along x: CellSim3D lays
/// a line along y only. Everything that names an axis is swapped.
fn transposed_if_needed(config: &Config, notes: &mut Vec<String>) -> Config {
    let mut c = config.clone();
    if c.layout.kind != LayoutKind::Line || c.layout.axis != PlaneAxis::X {
        return c;
    }
    std::mem::swap(&mut c.domain.x, &mut c.domain.y);
    c.layout.origin.swap(0, 1);
    c.layout.axis = PlaneAxis::Y;
    std::mem::swap(&mut c.layout.nx, &mut c.layout.ny);
    c.division.plane_vector.swap(0, 1);
    c.disorder.axis = match c.disorder.axis {
        PlaneAxis::X => PlaneAxis::Y,
        PlaneAxis::Y => PlaneAxis::X,
    };
    notes.push(
        "x and y are swapped: CellSim3D lays its line of cells along y, this configuration's \
         line runs along x (read CellSim3D's x as cellsim's y and back)"
            .into(),
    );
    c
}

/// A JSON object of `pairs`, in their order.
fn section(pairs: Vec<(&str, Value)>) -> Value {
    Value::Object(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

/// Whether two settings are equal up to their decimal rounding.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

fn largest_divisor_at_most(n: u64, at_most: u64) -> u64 {
    (1..=at_most.min(n))
        .rev()
        .find(|d| n.is_multiple_of(*d))
        .unwrap_or(1)
}

/// JSON with four-space indentation and whole numbers written without a fraction.
fn pretty(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(&tidy(v)).expect("a JSON value always prints");
    s.push('\n');
    s
}

fn tidy(v: &Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(m.iter().map(|(k, v)| (k.clone(), tidy(v))).collect()),
        Value::Number(n) => match n.as_f64() {
            Some(x) if x.fract() == 0.0 && x.abs() < 9.0e15 && n.is_f64() => json!(x as i64),
            _ => v.clone(),
        },
        other => other.clone(),
    }
}
