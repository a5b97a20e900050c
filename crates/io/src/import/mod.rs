//! Import of a CellSim3D input file (`inp.json`) into a [`Config`].
//!
//! The file is JSON with `//` and `/* */` comments; as in CellSim3D, a missing key reads as 0
//! (or false), and the import lists every key it read as 0 that way. Every supported key of the
//! parameter table is mapped (stiffnesses multiplied by `Youngs_mod`, the wall stiffness
//! `100 Youngs_mod`, `div_time_steps + non_div_time_steps` steps, the division-plane basis, the
//! box, the noise); every feature cellsim does not implement (ECM, colloids, apoptosis, a second
//! cell type, soft cells, Lees–Edwards shear, restarts, centre-of-mass corrections, ...) is named
//! in [`Import::unsupported`] when the file turns it on, and keys that only steer CellSim3D's own
//! outputs or capacities are listed in [`Import::notes`]. Nothing is dropped silently.

use serde_json::{Map, Value};

use cellsim_sim::config::{
    Boundary, Config, LayoutKind, NoiseKind, PinPlacement, PlaneAxis, PlaneChoice,
};

/// An import error naming the file, the key or line, and what would be valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ImportError {
    /// The text is not (commented) JSON.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A key holds a value of the wrong type.
    #[error("{file}: `{key}` = {value}: {expected}")]
    Type {
        /// The file.
        file: String,
        /// Dotted key, e.g. `core.particle_mass`.
        key: String,
        /// The value found.
        value: String,
        /// What would be valid.
        expected: String,
    },
    /// The mapped configuration is invalid.
    #[error("{file}: the imported configuration is invalid: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// The validation message (naming cellsim's key and the CellSim3D key it came from).
        message: String,
    },
}

/// The result of an import.
#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    /// The configuration.
    pub config: Config,
    /// Features the file turns on that cellsim does not implement, one line each.
    pub unsupported: Vec<String>,
    /// Keys read as 0 because they are missing (CellSim3D's behaviour).
    pub missing: Vec<String>,
    /// Keys that were read but have no counterpart (outputs, capacities), and keys not known.
    pub notes: Vec<String>,
}

/// Removes `//` and `/* */` comments outside strings, keeping line breaks (so that positions in
/// error messages stay right). An unterminated block comment is an error.
pub fn strip_comments(text: &str) -> Result<String, (usize, usize, String)> {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    let (mut line, mut col) = (1usize, 1usize);
    let mut in_string = false;
    while let Some(c) = chars.next() {
        if in_string {
            out.push(c);
            if c == '\\' {
                if let Some(n) = chars.next() {
                    out.push(n);
                    col += 1;
                }
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
            out.push(c);
        } else if c == '/' && chars.peek() == Some(&'/') {
            for n in chars.by_ref() {
                if n == '\n' {
                    out.push('\n');
                    line += 1;
                    col = 0;
                    break;
                }
            }
        } else if c == '/' && chars.peek() == Some(&'*') {
            let (sl, sc) = (line, col);
            chars.next();
            let mut prev = ' ';
            let mut closed = false;
            for n in chars.by_ref() {
                if n == '\n' {
                    out.push('\n');
                    line += 1;
                    col = 0;
                } else {
                    out.push(' ');
                }
                col += 1;
                if prev == '*' && n == '/' {
                    closed = true;
                    break;
                }
                prev = n;
            }
            if !closed {
                return Err((sl, sc, "unterminated /* comment".into()));
            }
            out.push_str("  ");
            continue;
        } else {
            out.push(c);
        }
        if c == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    Ok(out)
}

/// Every key of the parameter table cellsim knows, by section (others are reported).
const KNOWN: &[(&str, &[&str])] = &[
    (
        "core",
        &[
            "MaxNoofC180s",
            "particle_mass",
            "Youngs_mod",
            "stiffFactor1",
            "internal_damping",
            "attraction_strength",
            "attraction_range",
            "repulsion_strength",
            "repulsion_range",
            "viscotic_damping",
            "gamma_visc",
            "division_Vol",
            "minPressure",
            "maxPressure",
            "growth_rate",
            "time_interval",
            "div_time_steps",
            "non_div_time_steps",
            "trajWriteInt",
            "checkSphericity",
            "constrainAngles",
            "binaryOutput",
            "trajFileName",
            "Restart",
            "correct_com",
            "correct_Vcom",
            "write_cont_force",
            "forces_file",
            "write_traj_file",
            "write_vel_file",
            "write_for_file",
            "write_cm_file",
            "write_vcm_file",
            "write_fcm_file",
            "doAdaptive_dt",
            "dt_max",
            "dt_tol",
            "phase_count",
            "MaxNeighList",
            "MaxBuffer",
            "shear_rate",
            "Polarity",
            "random_z_offset",
            "z_offset",
            "threshDist",
        ],
    ),
    (
        "divParams",
        &[
            "useDivPlaneBasis",
            "divPlaneBasisX",
            "divPlaneBasisY",
            "divPlaneBasisZ",
            "asymDivision",
        ],
    ),
    (
        "boxParams",
        &[
            "useRigidSimulationBox",
            "usePBCs",
            "useLEbc",
            "shear_rate",
            "useRigidBoxX",
            "useRigidBoxY",
            "useRigidBoxZ",
            "box_len_x",
            "box_len_y",
            "box_len_z",
            "BoxMin_x",
            "BoxMin_y",
            "BoxMin_z",
            "threshDist",
            "flatbox",
            "rand_pos",
            "line",
            "plane",
            "LineCenter",
            "impurity",
            "impurityNum",
            "dom_len",
            "boxLength",
            "pbcAx",
        ],
    ),
    // CellSim3D's deprecated walls block only computes wall positions that no force uses.
    (
        "walls",
        &[
            "threshDist",
            "useWalls",
            "perpAxis",
            "dAxis",
            "wallLen",
            "wallWidth",
        ],
    ),
    (
        "rand_params",
        &["add_rands", "rand_scale_factor", "rand_seed", "rand_dist"],
    ),
];

/// Sections that hold a feature cellsim does not implement, each with the switch keys that turn
/// it on in CellSim3D (the feature is on when one of them is non-zero; the section's other
/// values are its parameters and do not count).
const FEATURE_SECTIONS: &[(&str, &[&str], &str)] = &[
    ("ECMparams", &["ECM"], "extracellular matrix (ECM)"),
    ("ColloidParams", &["colloidal_dynamics"], "colloid mode"),
    (
        "apoptosis",
        &["apoptosis"],
        "apoptosis (cell death and removal)",
    ),
    ("NewCell", &["useDifferentCell"], "a second cell type"),
    (
        "stiffnessParams",
        &["useDifferentStiffnesses"],
        "soft cells with a second stiffness",
    ),
    ("population", &["doPopModel"], "the population model"),
    (
        "counting",
        &["countCells", "countcells"],
        "the mitotic-index output",
    ),
];

struct Reader<'a> {
    file: &'a str,
    root: &'a Map<String, Value>,
    missing: Vec<String>,
}

/// A value as a message shows it: its JSON text, cut after 60 characters (a file may hold a
/// string of megabytes where a number belongs).
fn brief(v: &Value) -> String {
    let text = v.to_string();
    let n = text.chars().count();
    if n <= 60 {
        text
    } else {
        format!(
            "{}… ({n} characters)",
            text.chars().take(60).collect::<String>()
        )
    }
}

fn truthy(v: &Value) -> bool {
    match v {
        Value::Bool(b) => *b,
        Value::Number(n) => n.as_f64().is_some_and(|x| x != 0.0),
        Value::String(s) => !s.is_empty(),
        Value::Array(a) => !a.is_empty(),
        Value::Object(o) => o.values().any(truthy),
        Value::Null => false,
    }
}

impl Reader<'_> {
    fn get(&self, section: &str, key: &str) -> Option<&Value> {
        self.root.get(section)?.as_object()?.get(key)
    }

    /// A number (booleans read as 0/1, as jsoncpp does); missing reads as 0 and is recorded.
    fn num(&mut self, section: &str, key: &str) -> Result<f64, ImportError> {
        match self.get(section, key) {
            None | Some(Value::Null) => {
                self.missing.push(format!("{section}.{key}"));
                Ok(0.0)
            }
            Some(Value::Number(n)) => Ok(n.as_f64().unwrap_or(0.0)),
            Some(Value::Bool(b)) => Ok(f64::from(u8::from(*b))),
            Some(v) => Err(ImportError::Type {
                file: self.file.to_string(),
                key: format!("{section}.{key}"),
                value: brief(v),
                expected: "expected a number".into(),
            }),
        }
    }

    fn flag(&mut self, section: &str, key: &str) -> Result<bool, ImportError> {
        Ok(self.num(section, key)? != 0.0)
    }

    /// `value` of `section.key` as a message shows it: "missing" where the file lacks the key.
    fn shown(&self, section: &str, key: &str, value: f64) -> String {
        let dotted = format!("{section}.{key}");
        if self.missing.contains(&dotted) {
            "missing (CellSim3D reads a missing key as 0)".into()
        } else {
            value.to_string()
        }
    }

    /// A number that only matters when present (no "missing" record).
    fn opt(&self, section: &str, key: &str) -> Option<f64> {
        match self.get(section, key)? {
            Value::Number(n) => n.as_f64(),
            Value::Bool(b) => Some(f64::from(u8::from(*b))),
            _ => None,
        }
    }
}

/// Imports a CellSim3D `inp.json` text. `file` names it in messages.
pub fn import_cellsim3d(text: &str, file: &str) -> Result<Import, ImportError> {
    // A byte-order mark, as some editors on Windows write one.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let clean = strip_comments(text).map_err(|(line, column, message)| ImportError::Syntax {
        file: file.to_string(),
        line,
        column,
        message,
    })?;
    let value: Value = serde_json::from_str(&clean).map_err(|e| ImportError::Syntax {
        file: file.to_string(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    let Value::Object(root) = &value else {
        return Err(ImportError::Type {
            file: file.to_string(),
            key: "(top level)".into(),
            value: brief(&value),
            expected: "expected an object with sections such as \"core\" and \"boxParams\"".into(),
        });
    };
    for (name, v) in root {
        if !v.is_object() && KNOWN.iter().any(|(s, _)| s == name) {
            return Err(ImportError::Type {
                file: file.to_string(),
                key: name.clone(),
                value: brief(v),
                expected: "expected an object of key–value pairs".into(),
            });
        }
    }
    let mut r = Reader {
        file,
        root,
        missing: Vec::new(),
    };
    let mut unsupported = Vec::new();
    let mut notes = Vec::new();
    let mut c = Config::default();

    // Mechanics.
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
    // Growth and division.
    c.division.volume_threshold = r.num("core", "division_Vol")?;
    c.growth.min_pressure = r.num("core", "minPressure")?;
    c.growth.max_pressure = r.num("core", "maxPressure")?;
    c.growth.pressure_growth = r.num("core", "growth_rate")?;
    if !r.flag("core", "checkSphericity")? {
        c.division.sphericity_tolerance = None;
    }
    // Time.
    c.run.dt = r.num("core", "time_interval")?;
    let t = r.num("core", "div_time_steps")?;
    let extra = r.num("core", "non_div_time_steps")?;
    if t < 0.0 || extra < 0.0 || t.fract() != 0.0 || extra.fract() != 0.0 || t + extra > 9e18 {
        return Err(ImportError::Type {
            file: file.to_string(),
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
        unsupported.push(format!(
            "a final phase without division (core.non_div_time_steps = {extra}): cellsim divides throughout the {} steps",
            c.run.steps
        ));
    }
    let w = r.num("core", "trajWriteInt")?;
    if !(w >= 1.0 && w.fract() == 0.0 && w <= 9e18) {
        return Err(ImportError::Type {
            file: file.to_string(),
            key: "core.trajWriteInt".into(),
            value: r.shown("core", "trajWriteInt", w),
            expected: "must be a whole number of at least 1 (the output interval in steps)".into(),
        });
    }
    c.run.output_every = w as u64;

    // Division plane.
    if r.flag("divParams", "useDivPlaneBasis")? {
        let v = [
            r.num("divParams", "divPlaneBasisX")?,
            r.num("divParams", "divPlaneBasisY")?,
            r.num("divParams", "divPlaneBasisZ")?,
        ];
        if v[0] == 0.0 && v[1] == 0.0 && v[2] != 0.0 {
            c.division.plane = PlaneChoice::Epithelial;
        } else {
            c.division.plane = PlaneChoice::Containing;
            c.division.plane_vector = v;
        }
    } else {
        c.division.plane = PlaneChoice::Isotropic;
    }
    if r.opt("divParams", "asymDivision").is_some_and(|v| v != 0.0) {
        unsupported.push("asymmetric division (divParams.asymDivision)".into());
    }

    // Box.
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
    if r.opt("boxParams", "useLEbc").is_some_and(|v| v != 0.0) {
        unsupported.push(format!(
            "Lees–Edwards sheared boundaries (boxParams.useLEbc, shear_rate {})",
            shear.map_or(0.0, |(_, v)| v)
        ));
    } else if let Some((sec, v)) = shear {
        notes.push(format!(
            "{sec}.shear_rate = {v} is the Lees–Edwards shear rate, unused with \
             boxParams.useLEbc off (as in CellSim3D)"
        ));
    }
    for (a, axis) in [&mut c.domain.x, &mut c.domain.y, &mut c.domain.z]
        .into_iter()
        .enumerate()
    {
        let (lo, hi) = if pbc { (0.0, len[a]) } else { (min[a], len[a]) };
        if pbc && !rigid_axis[a] {
            axis.boundary = Boundary::Periodic;
        } else if rigid || (pbc && rigid_axis[a]) {
            axis.boundary = Boundary::Wall;
        } else {
            axis.boundary = Boundary::Open;
        }
        axis.lo = lo;
        axis.hi = hi;
    }
    if !rigid && !pbc {
        notes.push(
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

    // Layout. CellSim3D's "centre" is half the box lengths (BoxMin aside), and its line starts
    // 1 from the lower x bound (at that centre with LineCenter) and 1.25 from the lower y bound.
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
                file: file.to_string(),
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
        notes.push(format!(
            "boxParams.line: a line of {} cells along y at spacing 2.5 (CellSim3D takes the count from its command line; set layout.count)",
            c.layout.count
        ));
    } else {
        c.layout.kind = LayoutKind::Single;
        for k in ["rand_pos", "plane"] {
            if r.opt("boxParams", k).is_some_and(|v| v != 0.0) {
                unsupported.push(format!(
                    "the initial layout boxParams.{k}: cellsim starts from one cell at the box centre (see layout.kind for line and grid layouts)"
                ));
            }
        }
    }
    if r.opt("boxParams", "impurity").is_some_and(|v| v != 0.0) {
        let n = r.num("boxParams", "impurityNum")?;
        let most = cellsim_sim::config::MAX_PINS;
        if !(n >= 0.0 && n.fract() == 0.0 && n <= most as f64) {
            return Err(ImportError::Type {
                file: file.to_string(),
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
        notes.push(format!(
            "boxParams.impurity: {n} pinned cells placed uniformly at random without overlap (disorder.count)"
        ));
    }

    // Noise.
    if r.flag("rand_params", "add_rands")? {
        c.medium.noise = NoiseKind::Gaussian;
        c.medium.noise_sigma = r.num("rand_params", "rand_scale_factor")?;
    } else {
        c.medium.noise = NoiseKind::None;
    }
    let seed = r.num("rand_params", "rand_seed")?;
    if seed < 0.0 {
        notes.push(format!(
            "rand_params.rand_seed = {seed} (a clock seed in CellSim3D): cellsim runs are reproducible, seed {} is used",
            c.run.seed
        ));
    } else if seed <= 9e18 {
        // CellSim3D's JSON reader takes the integer part of a fractional seed.
        c.run.seed = seed.trunc() as u64;
        if seed.fract() != 0.0 {
            notes.push(format!(
                "rand_params.rand_seed = {seed} is not a whole number: CellSim3D reads its \
                 integer part, and so does cellsim (seed {})",
                c.run.seed
            ));
        }
    } else {
        return Err(ImportError::Type {
            file: file.to_string(),
            key: "rand_params.rand_seed".into(),
            value: seed.to_string(),
            expected: "must be a whole number from 0 to 9e18 (negative: a clock seed)".into(),
        });
    }

    // Features and switches without a counterpart.
    let feature_keys: &[(&str, &str, &str)] = &[
        (
            "core",
            "Restart",
            "restarting from Restart.xyz (use `cellsim resume DIR`)",
        ),
        (
            "core",
            "correct_com",
            "recentring the colony every step (core.correct_com)",
        ),
        (
            "core",
            "correct_Vcom",
            "removing the mean velocity every step (core.correct_Vcom)",
        ),
        ("core", "Polarity", "cell polarity (core.Polarity)"),
        (
            "core",
            "doAdaptive_dt",
            "an adaptive time step (core.doAdaptive_dt)",
        ),
    ];
    for (s, k, what) in feature_keys {
        if r.opt(s, k).is_some_and(|v| v != 0.0) {
            unsupported.push((*what).to_string());
        }
    }
    for (s, switches, what) in FEATURE_SECTIONS {
        let Some(v) = root.get(*s) else { continue };
        let on: Vec<&str> = switches
            .iter()
            .copied()
            .filter(|k| v.get(k).is_some_and(truthy))
            .collect();
        if let Some(k) = on.first() {
            unsupported.push(format!("{what} ({s}.{k} = {})", brief(&v[*k])));
        } else if switches.iter().any(|k| v.get(k).is_some()) {
            notes.push(format!(
                "section \"{s}\" ({what}) is present but off ({s}.{} = 0)",
                switches
                    .iter()
                    .find(|k| v.get(**k).is_some())
                    .unwrap_or(&"")
            ));
        } else {
            notes.push(format!(
                "section \"{s}\" ({what}) has none of its switch keys ({}); read as off, as \
                 CellSim3D reads a missing key as 0",
                switches.join(", ")
            ));
        }
    }
    if r.opt("walls", "useWalls").is_some_and(|v| v != 0.0) {
        notes.push(
            "walls.useWalls = 1: CellSim3D's walls block only computes wall positions that no \
             force uses (it is deprecated there); the walls of this configuration come from \
             boxParams"
                .to_string(),
        );
    }
    for k in [
        "MaxNoofC180s",
        "binaryOutput",
        "trajFileName",
        "write_cont_force",
        "forces_file",
        "write_traj_file",
        "write_vel_file",
        "write_for_file",
        "write_cm_file",
        "write_vcm_file",
        "write_fcm_file",
        "dt_max",
        "dt_tol",
        "phase_count",
        "MaxNeighList",
        "MaxBuffer",
        "random_z_offset",
        "z_offset",
    ] {
        if let Some(v) = r.get("core", k) {
            let v = brief(v);
            notes.push(format!(
                "core.{k} = {v} has no counterpart (cellsim sizes arrays by the data and chooses outputs with `cellsim run` options such as --traj-every)"
            ));
        }
    }
    for (name, v) in root {
        let known = KNOWN.iter().find(|(s, _)| s == name);
        match (known, v.as_object()) {
            (Some((_, keys)), Some(obj)) => {
                for k in obj.keys() {
                    if !keys.contains(&k.as_str()) {
                        notes.push(format!(
                            "{name}.{k} is not a key cellsim knows; it is ignored"
                        ));
                    }
                }
            }
            (None, _) if FEATURE_SECTIONS.iter().any(|(s, _, _)| s == name) => {}
            (None, _) => notes.push(format!(
                "section \"{name}\" is not known to cellsim; it is ignored"
            )),
            _ => {}
        }
    }

    c.validate(file).map_err(|e| ImportError::Invalid {
        file: file.to_string(),
        message: match e {
            cellsim_sim::ConfigError::Invalid {
                key,
                value,
                expected,
                ..
            } => format!(
                "`{key}` = {value} {expected}{}",
                origin_hint(&key, &r.missing)
            ),
            other => other.to_string(),
        },
    })?;
    Ok(Import {
        config: c,
        unsupported,
        missing: r.missing,
        notes,
    })
}

/// Names the CellSim3D key(s) a cellsim key came from, and whether they were missing.
fn origin_hint(key: &str, missing: &[String]) -> String {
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

/// `text` with control characters (line breaks included) escaped, fit for a one-line comment.
fn comment_safe(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            let v: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            v
        })
        .collect()
}

/// A TOML text of the import: the configuration, preceded by comments listing the unsupported
/// features, the missing keys and the notes.
pub fn to_commented_toml(import: &Import, file: &str) -> String {
    let mut s = format!(
        "# Imported from the CellSim3D input {} by `cellsim import-cellsim3d`.\n",
        comment_safe(file)
    );
    let mut section = |title: &str, items: &[String]| {
        if !items.is_empty() {
            s.push_str(&format!("#\n# {title}:\n"));
            for i in items {
                s.push_str(&format!("#   - {}\n", comment_safe(i)));
            }
        }
    };
    section(
        "NOT SUPPORTED by cellsim (turned on in the input, not simulated)",
        &import.unsupported,
    );
    section("Missing keys, read as 0 as CellSim3D does", &import.missing);
    section("Notes", &import.notes);
    s.push('\n');
    s.push_str(&import.config.to_toml());
    s
}
