//! The typed configuration of a run, read from TOML.
//!
//! Every parameter has a name, a unit and the paper's value as its default; unknown keys are
//! rejected with a suggestion, and [`Config::validate`] checks ranges and the stability of the
//! time step. `Config::default()` is the built-in scenario: one cell grown into a colony in the
//! 1.8-thick epithelial slab.

use serde::{Deserialize, Serialize};

use cellsim_division::{DivisionParams, PlaneMode};
use cellsim_forces::{Axis, Domain, ForceParams, PressureModel};
use cellsim_integrator::{Noise, StepParams};

/// Defines a configuration value that TOML writes as one of a few strings: a serde enum whose
/// unknown values are rejected with the list of valid ones (serde's "unknown variant `x`,
/// expected one of ..." with the line and column of the value).
macro_rules! choice {
    ($(#[$doc:meta])* $name:ident { $($(#[$vdoc:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vdoc])* #[serde(rename = $text)] $variant),+
        }

        impl $name {
            /// Every value, in the order the documentation lists them.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The value as the configuration file writes it.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

choice! {
    /// `growth.pressure_model`: how the pressure pushes the nodes.
    PressureForm {
        /// CellSim3D's 3 P r_hat along the unit vector from the cell's centre of mass.
        Radial = "radial",
        /// P dV/dx, the paper's P S n_hat.
        Surface = "surface",
        /// 3 P r_hat less its mean over the cell: no net force on any shape.
        RadialBalanced = "radial-balanced",
    }
}

choice! {
    /// `medium.noise`: the random force.
    NoiseKind {
        /// CellSim3D's sigma N(0, 1) per component.
        Gaussian = "gaussian",
        /// Langevin noise, sigma from the temperature and the drag.
        Thermal = "thermal",
        /// No random force.
        None = "none",
    }
}

choice! {
    /// `division.plane`: the orientation of the division plane.
    PlaneChoice {
        /// The plane contains z (daughters side by side in the slab).
        Epithelial = "epithelial",
        /// A uniformly random plane.
        Isotropic = "isotropic",
        /// The plane contains `division.plane_vector`.
        Containing = "containing",
    }
}

choice! {
    /// `domain.AXIS.boundary`: what bounds one axis of the box.
    Boundary {
        /// Unbounded.
        Open = "open",
        /// Walls at `lo` and `hi`.
        Wall = "wall",
        /// Periodic between `lo` and `hi`.
        Periodic = "periodic",
    }
}

choice! {
    /// `layout.kind`: the initial cells.
    LayoutKind {
        /// One cell at `origin`.
        Single = "single",
        /// `count` cells from `origin` along `axis` at `spacing`.
        Line = "line",
        /// `nx` x `ny` cells from `origin` at `spacing`.
        Grid = "grid",
    }
}

choice! {
    /// An axis in the plane of the slab (`layout.axis`, `disorder.axis`).
    PlaneAxis {
        /// The x axis.
        X = "x",
        /// The y axis.
        Y = "y",
    }
}

impl PlaneAxis {
    /// The coordinate index: 0 for x, 1 for y.
    pub fn index(self) -> usize {
        match self {
            PlaneAxis::X => 0,
            PlaneAxis::Y => 1,
        }
    }
}

choice! {
    /// `disorder.placement`: how pins are placed.
    PinPlacement {
        /// No pins.
        None = "none",
        /// Random with a hard core, as in the paper.
        Uniform = "uniform",
        /// Density varying linearly along `disorder.axis`.
        Gradient = "gradient",
    }
}

/// A configuration error: which key, what is wrong, what would be valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The TOML could not be parsed or a key is unknown or of the wrong type.
    #[error("{source_name}: {message}")]
    Parse {
        /// The file name (or "built-in configuration").
        source_name: String,
        /// The parser's message, with line, column and suggestion.
        message: String,
    },
    /// A value is out of its valid range.
    #[error("{source_name}: `{key}` = {value}: {expected}")]
    Invalid {
        /// The file name.
        source_name: String,
        /// Dotted key, e.g. `mechanics.bond_stiffness`.
        key: String,
        /// The offending value.
        value: String,
        /// What would be valid.
        expected: String,
    },
}

/// The error for `key` = `value` in `source_name`, with what would be valid.
pub(crate) fn invalid(
    source_name: &str,
    key: &str,
    value: String,
    expected: String,
) -> Result<(), ConfigError> {
    Err(ConfigError::Invalid {
        source_name: source_name.to_string(),
        key: key.to_string(),
        value,
        expected,
    })
}

/// Most initial cells a configuration may lay out.
pub const MAX_INITIAL_CELLS: u64 = 10_000_000;

/// Most pins a configuration may place: 10 million pins take about 1.6 GB while they are placed
/// ([`BYTES_PER_PIN`]), far beyond the paper's largest substrate (60,000 pins in 600 x 1000).
pub const MAX_PINS: usize = 10_000_000;

/// Memory per pin while pins are placed and indexed, for estimates: the pin set's 52 bytes and
/// the placement's hash grid of accepted centres.
pub const BYTES_PER_PIN: u64 = 160;

/// Memory per cell of a running simulation, for estimates: 180 nodes with positions, velocities,
/// forces and the contact search. `cellsim run` measured 30 kB per cell (peak resident memory of
/// grids of 100, 1,600 and 10,000 cells apart); 40 kB leaves room for the contact lists of a
/// packed colony.
pub const BYTES_PER_CELL: u64 = 40_000;

/// Smallest spacing of initial cells, in cell diameters at rest.
pub const MIN_SPACING_DIAMETERS: f64 = 0.9;

/// How long to run and how often to record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunSection {
    /// Number of time steps.
    pub steps: u64,
    /// Time step dt (simulation time units). Paper: 1e-4.
    pub dt: f64,
    /// Master seed of every random stream.
    pub seed: u64,
    /// Steps between rows of the time series (and observer calls).
    pub output_every: u64,
    /// Stop dividing once the colony has this many cells (0: no limit).
    pub max_cells: usize,
}

impl Default for RunSection {
    fn default() -> Self {
        RunSection {
            steps: 40_000,
            dt: 1e-4,
            seed: 1,
            output_every: 1_000,
            max_cells: 0,
        }
    }
}

/// Mechanics of a cell shell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MechanicsSection {
    /// k_B, bond stiffness, strain form F = k_B (R - R0)/R0 (force). Paper: 1000.
    pub bond_stiffness: f64,
    /// k_theta, bond-angle stiffness (energy / rad^2). Paper: 1000.
    pub angle_stiffness: f64,
    /// Regularisation under the square root of the angle gradient (length^4). CellSim3D: 1e-3.
    pub angle_epsilon: f64,
    /// Clamp of cos(theta) in the angle term (dimensionless). CellSim3D: 0.995.
    pub angle_clamp: f64,
    /// gamma_int, internal bond damping (mass / time). Paper: 100.
    pub internal_damping: f64,
    /// Node mass m. Paper: 0.04.
    pub node_mass: f64,
    /// Directory holding CellSim3D's mesh files `C180`, `C180NN` and `C180_pentahexa`, whose
    /// geometry and numbering the cells (and pins) then take instead of the generated C180 mesh.
    /// Empty (the default, and then not written out): the generated mesh. A relative path is
    /// taken from the working directory of the command that reads the configuration.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub cellsim3d_mesh: String,
}

impl Default for MechanicsSection {
    fn default() -> Self {
        MechanicsSection {
            bond_stiffness: 1000.0,
            angle_stiffness: 1000.0,
            angle_epsilon: 1e-3,
            angle_clamp: 0.995,
            internal_damping: 100.0,
            node_mass: 0.04,
            cellsim3d_mesh: String::new(),
        }
    }
}

/// Pressure growth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GrowthSection {
    /// "radial" (CellSim3D's 3 P r_hat), "surface" (P dV/dx, the paper's P S n_hat) or
    /// "radial-balanced" (3 P r_hat less its mean over the cell: no net force on any shape).
    pub pressure_model: PressureForm,
    /// Factor of the radial pressure force (dimensionless). CellSim3D: 3.
    pub pressure_factor: f64,
    /// Initial and post-division pressure (force / area). Paper: 50.
    pub min_pressure: f64,
    /// Pressure cap. Paper: 65.
    pub max_pressure: f64,
    /// Pressure increment per time step. Paper: 0.002.
    pub pressure_growth: f64,
}

impl Default for GrowthSection {
    fn default() -> Self {
        GrowthSection {
            pressure_model: PressureForm::Radial,
            pressure_factor: 3.0,
            min_pressure: 50.0,
            max_pressure: 65.0,
            pressure_growth: 0.002,
        }
    }
}

/// Interactions between nodes of different cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSection {
    /// k_A, adhesion stiffness (force / length). Paper: 10 (weak) or 2000 (strong).
    pub attraction_stiffness: f64,
    /// r_A, adhesion range and contact cutoff (length). Paper: 0.3.
    pub attraction_range: f64,
    /// k_R, repulsion stiffness (force / length). Paper: "10 x 10^5", taken as 1e5 (CellSim3D's default).
    pub repulsion_stiffness: f64,
    /// r_R, repulsion range (length). Paper: 0.2.
    pub repulsion_range: f64,
    /// gamma_ext, inter-membrane friction (mass / time). Paper: 1.
    pub membrane_friction: f64,
}

impl Default for ContactSection {
    fn default() -> Self {
        ContactSection {
            attraction_stiffness: 10.0,
            attraction_range: 0.3,
            repulsion_stiffness: 1e5,
            repulsion_range: 0.2,
            membrane_friction: 1.0,
        }
    }
}

/// The surrounding medium: drag and noise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MediumSection {
    /// gamma_m, medium drag (mass / time). Paper: 0.4.
    pub drag: f64,
    /// "gaussian" (CellSim3D's sigma N(0,1) per component), "thermal" (Langevin, sigma from the
    /// temperature and the drag) or "none".
    pub noise: NoiseKind,
    /// sigma of the gaussian noise (force sqrt(time)). Default 0.1: the paper's equation of motion
    /// has a Gaussian noise term without its amplitude, and every input file of CellSim3D's
    /// branches that turns the noise on sets 0.1 (the paper authors' branch from 2022 on); 0.001
    /// appears only in files with the noise off. docs/decisions.md gives the evidence.
    pub noise_sigma: f64,
    /// k_B T of the thermal noise (energy).
    pub temperature: f64,
}

impl Default for MediumSection {
    fn default() -> Self {
        MediumSection {
            drag: 0.4,
            noise: NoiseKind::Gaussian,
            noise_sigma: 0.1,
            temperature: 0.0,
        }
    }
}

/// Division.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DivisionSection {
    /// Whether cells divide.
    pub enabled: bool,
    /// V_div (volume). Paper: 2.9.
    pub volume_threshold: f64,
    /// Maximum |1 - sphericity| for division; a negative value disables the test. CellSim3D: 0.05.
    pub sphericity_tolerance: f64,
    /// Half gap between the daughters' flat faces (length). CellSim3D: r_R / 2 = 0.1.
    pub half_gap: f64,
    /// "epithelial" (plane contains z), "isotropic", or "containing" (plane contains `plane_vector`).
    pub plane: PlaneChoice,
    /// The vector the plane contains when `plane = "containing"`.
    pub plane_vector: [f64; 3],
}

impl Default for DivisionSection {
    fn default() -> Self {
        DivisionSection {
            enabled: true,
            volume_threshold: 2.9,
            sphericity_tolerance: 0.05,
            half_gap: 0.1,
            plane: PlaneChoice::Epithelial,
            plane_vector: [0.0, 0.0, 1.0],
        }
    }
}

/// One axis of the domain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSection {
    /// "open", "wall" or "periodic".
    pub boundary: Boundary,
    /// Lower bound (wall position or start of the period).
    #[serde(default)]
    pub lo: f64,
    /// Upper bound.
    #[serde(default)]
    pub hi: f64,
}

impl AxisSection {
    fn open() -> AxisSection {
        AxisSection {
            boundary: Boundary::Open,
            lo: 0.0,
            hi: 0.0,
        }
    }
}

/// The domain: a boundary per axis and the wall penalty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DomainSection {
    /// x axis.
    pub x: AxisSection,
    /// y axis.
    pub y: AxisSection,
    /// z axis. Default: walls at 0 and 1.8 (the epithelial slab).
    pub z: AxisSection,
    /// Wall stiffness (force / length). CellSim3D: 100 E = 1e5.
    pub wall_stiffness: f64,
    /// Wall range (length). CellSim3D: 0.01.
    pub wall_threshold: f64,
}

impl Default for DomainSection {
    fn default() -> Self {
        DomainSection {
            x: AxisSection::open(),
            y: AxisSection::open(),
            z: AxisSection {
                boundary: Boundary::Wall,
                lo: 0.0,
                hi: 1.8,
            },
            wall_stiffness: 1e5,
            wall_threshold: 0.01,
        }
    }
}

/// The initial cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LayoutSection {
    /// "single" (one cell at `origin`), "line" (`count` cells from `origin` along `axis` at `spacing`)
    /// or "grid" (`nx` x `ny` cells from `origin` at `spacing`).
    pub kind: LayoutKind,
    /// Centre of the first cell.
    pub origin: [f64; 3],
    /// Number of cells of a line.
    pub count: usize,
    /// Axis of a line: "x" or "y".
    pub axis: PlaneAxis,
    /// Distance between neighbouring cell centres (length). CellSim3D's line: 2.5.
    pub spacing: f64,
    /// Cells along x of a grid.
    pub nx: usize,
    /// Cells along y of a grid.
    pub ny: usize,
    /// Scale of the initial cells relative to the rest shape (1 = radius 0.58).
    pub scale: f64,
}

impl Default for LayoutSection {
    fn default() -> Self {
        LayoutSection {
            kind: LayoutKind::Single,
            origin: [0.0, 0.0, 0.9],
            count: 1,
            axis: PlaneAxis::Y,
            spacing: 2.5,
            nx: 1,
            ny: 1,
            scale: 1.0,
        }
    }
}

/// Quenched disorder: immobile pinned cells placed at t = 0 (cellsim3d-model.md §5.11).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisorderSection {
    /// "none", "uniform" (random with a hard core, as in the paper) or "gradient" (density
    /// varying linearly along `axis` from `density` to `density_end`).
    pub placement: PinPlacement,
    /// Number of pins (used when `density` is 0).
    pub count: usize,
    /// Pins per unit area of the box's x–y extent (Table II x 100: e.g. 0.10 gives 60,000 pins in
    /// 600 x 1000). For "gradient", the density at the lower end of `axis`.
    pub density: f64,
    /// "gradient": density at the upper end of `axis`.
    pub density_end: f64,
    /// "gradient": axis of the gradient, "x" or "y".
    pub axis: PlaneAxis,
    /// Smallest distance between pin centres and from initial cells (length). CellSim3D: 1.145.
    pub min_distance: f64,
    /// Smallest distance of a pin centre from a wall (length). CellSim3D: 0.5725 + 0.1.
    pub wall_margin: f64,
    /// Pins in the mid-plane of the z walls (the epithelial slab) instead of at random z.
    pub flat: bool,
    /// Added to `run.seed` to key the placement stream (0: the disorder follows the run seed).
    pub seed_offset: u64,
}

impl Default for DisorderSection {
    fn default() -> Self {
        DisorderSection {
            placement: PinPlacement::None,
            count: 0,
            density: 0.0,
            density_end: 0.0,
            axis: PlaneAxis::Y,
            min_distance: cellsim_disorder::HARD_CORE_DISTANCE,
            wall_margin: cellsim_disorder::WALL_MARGIN,
            flat: true,
            seed_offset: 0,
        }
    }
}

/// A whole run configuration.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Duration, time step, seed, output interval.
    pub run: RunSection,
    /// Shell mechanics.
    pub mechanics: MechanicsSection,
    /// Pressure growth.
    pub growth: GrowthSection,
    /// Cell–cell contacts.
    pub contact: ContactSection,
    /// Medium drag and noise.
    pub medium: MediumSection,
    /// Division.
    pub division: DivisionSection,
    /// Boundaries.
    pub domain: DomainSection,
    /// Initial cells.
    pub layout: LayoutSection,
    /// Pinned cells (quenched disorder).
    pub disorder: DisorderSection,
}

/// The keys of every section, for suggestions.
const SECTIONS: &[(&str, &[&str])] = &[
    ("run", &["steps", "dt", "seed", "output_every", "max_cells"]),
    (
        "mechanics",
        &[
            "bond_stiffness",
            "angle_stiffness",
            "angle_epsilon",
            "angle_clamp",
            "internal_damping",
            "node_mass",
            "cellsim3d_mesh",
        ],
    ),
    (
        "growth",
        &[
            "pressure_model",
            "pressure_factor",
            "min_pressure",
            "max_pressure",
            "pressure_growth",
        ],
    ),
    (
        "contact",
        &[
            "attraction_stiffness",
            "attraction_range",
            "repulsion_stiffness",
            "repulsion_range",
            "membrane_friction",
        ],
    ),
    ("medium", &["drag", "noise", "noise_sigma", "temperature"]),
    (
        "division",
        &[
            "enabled",
            "volume_threshold",
            "sphericity_tolerance",
            "half_gap",
            "plane",
            "plane_vector",
        ],
    ),
    (
        "domain",
        &["x", "y", "z", "wall_stiffness", "wall_threshold"],
    ),
    (
        "layout",
        &[
            "kind", "origin", "count", "axis", "spacing", "nx", "ny", "scale",
        ],
    ),
    (
        "disorder",
        &[
            "placement",
            "count",
            "density",
            "density_end",
            "axis",
            "min_distance",
            "wall_margin",
            "flat",
            "seed_offset",
        ],
    ),
];

fn suggest(unknown: &str) -> Option<String> {
    let mut best: Option<(f64, String)> = None;
    let mut consider = |name: String| {
        let score = strsim::jaro_winkler(unknown, name.rsplit('.').next().unwrap_or(&name));
        if best.as_ref().is_none_or(|(s, _)| score > *s) {
            best = Some((score, name));
        }
    };
    for (section, keys) in SECTIONS {
        consider((*section).to_string());
        for k in *keys {
            consider(format!("{section}.{k}"));
        }
    }
    for k in ["boundary", "lo", "hi"] {
        consider(format!("domain.x.{k}"));
    }
    best.filter(|(s, _)| *s > 0.7).map(|(_, n)| n)
}

fn with_suggestion(message: String) -> String {
    // serde's wording: "unknown field `name`, expected one of ..."
    let Some(start) = message.find("unknown field `") else {
        return message;
    };
    let rest = &message[start + "unknown field `".len()..];
    let Some(end) = rest.find('`') else {
        return message;
    };
    let unknown = &rest[..end];
    match suggest(unknown) {
        Some(s) => format!("{}\n  did you mean `{s}`?", message.trim_end()),
        None => message,
    }
}

/// Names the dotted key of a value the parser rejected (an unknown choice, a wrong type):
/// the section header above the value's line and the key before its `=`.
fn with_key(message: String, text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(span) = span else {
        return message;
    };
    if message.contains("unknown field") || span.start > text.len() {
        return message;
    }
    let before = &text[..span.start];
    let line = before.rsplit('\n').next().unwrap_or("");
    let Some((key, _)) = line.split_once('=') else {
        return message;
    };
    let key = key.trim().trim_matches('"');
    let section = before
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let dotted = match section {
        Some(s) if !s.is_empty() => format!("{s}.{key}"),
        _ => key.to_string(),
    };
    format!("{}\n  (key `{dotted}`)", message.trim_end())
}

impl Config {
    /// Parses a TOML text. `source_name` names the file in error messages.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Config, ConfigError> {
        // A byte-order mark, as some editors on Windows write one.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let config: Config = toml::from_str(text).map_err(|e| ConfigError::Parse {
            source_name: source_name.to_string(),
            message: with_key(with_suggestion(e.to_string()), text, e.span()),
        })?;
        config.validate(source_name)?;
        Ok(config)
    }

    /// The configuration as TOML (every key, with its current value).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a config always serialises")
    }

    /// The keys whose values differ between `self` and `other`, sorted by dotted key, each as
    /// `(dotted key, value in self, value in other)` with the values as TOML writes them.
    pub fn differences(&self, other: &Config) -> Vec<(String, String, String)> {
        fn flatten(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        let key = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        flatten(&key, v, out);
                    }
                }
                other => out.push((prefix.to_string(), other.to_string())),
            }
        }
        let pairs = |c: &Config| {
            let mut out = Vec::new();
            if let Ok(v) = toml::Value::try_from(c) {
                flatten("", &v, &mut out);
            }
            out
        };
        let (mine, theirs) = (pairs(self), pairs(other));
        let mut keys: Vec<&String> = mine.iter().map(|(k, _)| k).collect();
        for (k, _) in &theirs {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let value = |list: &[(String, String)], k: &str| {
            list.iter()
                .find(|(key, _)| key == k)
                .map_or_else(|| "(not set)".to_string(), |(_, v)| v.clone())
        };
        keys.into_iter()
            .filter_map(|k| {
                let (a, b) = (value(&mine, k), value(&theirs, k));
                (a != b).then(|| (k.clone(), a, b))
            })
            .collect()
    }

    /// Settings that are valid but cannot do what they seem to ask for, one sentence each: the
    /// run goes ahead, and the command line prints them as warnings.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.division.enabled && self.growth.pressure_model == PressureForm::Surface {
            // Measured (crates/sim/tests/single_cell.rs): a lone cell at P = 65 settles at
            // V = 0.80 with the surface form and at 2.99 with the radial form.
            out.push(format!(
                "growth.pressure_model = \"surface\" with division on: the surface form pushes each \
                 node with P times the volume's gradient there, far less than the radial form's 3 P \
                 (a lone cell at P = 65 settles at V = 0.80, against 2.99 with the radial form), so \
                 cells stay far below division.volume_threshold = {} and none will divide (the \
                 paper's model is \"radial\")",
                self.division.volume_threshold
            ));
        }
        out
    }

    /// Checks every value's range and the stability of the time step.
    pub fn validate(&self, source_name: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: String, expected: &str| {
            Err(ConfigError::Invalid {
                source_name: source_name.to_string(),
                key: key.to_string(),
                value,
                expected: expected.to_string(),
            })
        };
        let positive = [
            ("run.dt", self.run.dt),
            ("mechanics.bond_stiffness", self.mechanics.bond_stiffness),
            ("mechanics.node_mass", self.mechanics.node_mass),
            ("contact.attraction_range", self.contact.attraction_range),
            ("contact.repulsion_range", self.contact.repulsion_range),
            ("division.volume_threshold", self.division.volume_threshold),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(k, v.to_string(), "must be a finite number greater than 0");
            }
        }
        let non_negative = [
            ("mechanics.angle_stiffness", self.mechanics.angle_stiffness),
            ("mechanics.angle_epsilon", self.mechanics.angle_epsilon),
            (
                "mechanics.internal_damping",
                self.mechanics.internal_damping,
            ),
            ("growth.pressure_factor", self.growth.pressure_factor),
            ("growth.min_pressure", self.growth.min_pressure),
            ("growth.max_pressure", self.growth.max_pressure),
            ("growth.pressure_growth", self.growth.pressure_growth),
            (
                "contact.attraction_stiffness",
                self.contact.attraction_stiffness,
            ),
            (
                "contact.repulsion_stiffness",
                self.contact.repulsion_stiffness,
            ),
            ("contact.membrane_friction", self.contact.membrane_friction),
            ("medium.drag", self.medium.drag),
            ("medium.noise_sigma", self.medium.noise_sigma),
            ("medium.temperature", self.medium.temperature),
            ("division.half_gap", self.division.half_gap),
            ("domain.wall_stiffness", self.domain.wall_stiffness),
            ("domain.wall_threshold", self.domain.wall_threshold),
            ("layout.spacing", self.layout.spacing),
        ];
        for (k, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return bad(k, v.to_string(), "must be a finite number of at least 0");
            }
        }
        // A configuration is written back as TOML (config.toml, checkpoints), whose integers
        // are signed 64-bit.
        let integers = [
            ("run.steps", self.run.steps),
            ("run.seed", self.run.seed),
            ("run.output_every", self.run.output_every),
            ("run.max_cells", self.run.max_cells as u64),
            ("layout.count", self.layout.count as u64),
            ("layout.nx", self.layout.nx as u64),
            ("layout.ny", self.layout.ny as u64),
            ("disorder.count", self.disorder.count as u64),
            ("disorder.seed_offset", self.disorder.seed_offset),
        ];
        for (k, v) in integers {
            if v > i64::MAX as u64 {
                return bad(
                    k,
                    v.to_string(),
                    "must be at most 9223372036854775807 (2^63 - 1, the largest TOML integer)",
                );
            }
        }
        if let Some(i) = self.layout.origin.iter().position(|v| !v.is_finite()) {
            return bad(
                "layout.origin",
                format!("{:?}", self.layout.origin),
                &format!("must be three finite numbers (component {i} is not)"),
            );
        }
        if !(self.mechanics.angle_clamp > 0.0 && self.mechanics.angle_clamp <= 1.0) {
            return bad(
                "mechanics.angle_clamp",
                self.mechanics.angle_clamp.to_string(),
                "must be in (0, 1]",
            );
        }
        if !(self.layout.scale.is_finite() && self.layout.scale > 0.0) {
            return bad(
                "layout.scale",
                self.layout.scale.to_string(),
                "must be a finite number greater than 0",
            );
        }
        if self.run.output_every == 0 {
            return bad("run.output_every", "0".into(), "must be at least 1");
        }
        if self.growth.max_pressure < self.growth.min_pressure {
            return bad(
                "growth.max_pressure",
                self.growth.max_pressure.to_string(),
                &format!(
                    "must be at least growth.min_pressure = {}",
                    self.growth.min_pressure
                ),
            );
        }
        if self.division.plane == PlaneChoice::Containing
            && self.division_params().validate().is_err()
        {
            // The division normalises the vector by its length: a length that overflows (1e308)
            // or underflows to 0 (1e-320) gives no direction at all.
            return bad(
                "division.plane_vector",
                format!("{:?}", self.division.plane_vector),
                "must be a vector whose length sqrt(x^2 + y^2 + z^2) is a finite number greater                  than 0 in double precision (components between about 1e-150 and 1e150 in                  magnitude, not all 0; only its direction matters, so scale it)",
            );
        }
        for (name, a) in [
            ("domain.x", &self.domain.x),
            ("domain.y", &self.domain.y),
            ("domain.z", &self.domain.z),
        ] {
            if a.boundary == Boundary::Open {
                continue;
            }
            if !(a.lo.is_finite() && a.hi.is_finite() && a.hi > a.lo) {
                return bad(
                    &format!("{name}.hi"),
                    a.hi.to_string(),
                    &format!("must be finite and greater than {name}.lo = {}", a.lo),
                );
            }
            if a.boundary == Boundary::Periodic && a.hi - a.lo < 3.0 * self.contact.attraction_range
            {
                return bad(
                    &format!("{name}.hi"),
                    a.hi.to_string(),
                    "a periodic axis must be at least 3 attraction ranges long",
                );
            }
        }
        match self.layout.kind {
            LayoutKind::Single => {}
            LayoutKind::Line => {
                if self.layout.count == 0 {
                    return bad("layout.count", "0".into(), "a line needs at least 1 cell");
                }
            }
            LayoutKind::Grid => {
                if self.layout.nx == 0 || self.layout.ny == 0 {
                    return bad(
                        "layout.nx",
                        format!("{} x {}", self.layout.nx, self.layout.ny),
                        "a grid needs nx >= 1 and ny >= 1",
                    );
                }
            }
        }
        self.validate_layout(source_name)?;
        self.validate_disorder(source_name)?;
        // Stability of the explicit scheme.
        let dt = self.run.dt;
        let m = self.mechanics.node_mass;
        let damping = dt * 6.0 * self.mechanics.internal_damping / m;
        if damping >= 2.0 {
            let max = 2.0 * m / (6.0 * self.mechanics.internal_damping);
            return bad(
                "run.dt",
                dt.to_string(),
                &format!(
                    "too large for stable integration: dt * 6 * internal_damping / node_mass = {damping:.3} must stay below 2, so dt < {max:.3e}"
                ),
            );
        }
        let stiffest = self
            .contact
            .repulsion_stiffness
            .max(self.domain.wall_stiffness)
            .max(self.mechanics.bond_stiffness / 0.13);
        let omega_dt = (stiffest / m).sqrt() * dt;
        if omega_dt >= 1.0 {
            let max = (m / stiffest).sqrt();
            return bad(
                "run.dt",
                dt.to_string(),
                &format!(
                    "too large for stable integration: sqrt(k_max / node_mass) * dt = {omega_dt:.3} must stay below 1 (k_max = {stiffest:.3e}), so dt < {max:.3e}"
                ),
            );
        }
        Ok(())
    }

    /// Number of initial cells, computed without building them (a grid's `nx * ny` may be far
    /// beyond what memory holds; saturating).
    pub fn initial_cell_count(&self) -> u64 {
        match self.layout.kind {
            LayoutKind::Line => self.layout.count as u64,
            LayoutKind::Grid => (self.layout.nx as u64).saturating_mul(self.layout.ny as u64),
            LayoutKind::Single => 1,
        }
    }

    /// The initial cells must fit in memory, lie inside the walls and not overlap one another:
    /// checked before any cell is built, so that a layout of 1e12 cells or a cell outside the box
    /// is an error naming the key instead of an abort or a blow-up at the first step.
    fn validate_layout(&self, source_name: &str) -> Result<(), ConfigError> {
        let bad =
            |key: &str, value: String, expected: String| invalid(source_name, key, value, expected);
        let l = &self.layout;
        let n = self.initial_cell_count();
        if n > MAX_INITIAL_CELLS {
            let (key, value) = if l.kind == LayoutKind::Grid {
                (
                    "layout.nx x layout.ny",
                    format!("{} x {} = {n} initial cells", l.nx, l.ny),
                )
            } else {
                ("layout.count", format!("{n} initial cells"))
            };
            return bad(
                key,
                value,
                format!(
                    "at most {MAX_INITIAL_CELLS} initial cells (about {} GB of cell state)",
                    MAX_INITIAL_CELLS * BYTES_PER_CELL / 1_000_000_000
                ),
            );
        }
        let diameter = 2.0 * cellsim_mesh::REST_RADIUS * l.scale;
        if n > 1 && l.spacing < MIN_SPACING_DIAMETERS * diameter {
            return bad(
                "layout.spacing",
                l.spacing.to_string(),
                format!(
                    "at least {:.3} ({MIN_SPACING_DIAMETERS} cell diameters of {diameter:.3} at \
                     layout.scale {}): closer cells overlap and their contact forces blow up",
                    MIN_SPACING_DIAMETERS * diameter,
                    l.scale
                ),
            );
        }
        // The extent of the layout along x and y: the first and last centre.
        let (span_x, span_y) = match l.kind {
            LayoutKind::Line if l.axis == PlaneAxis::X => {
                (l.count.saturating_sub(1) as f64 * l.spacing, 0.0)
            }
            LayoutKind::Line => (0.0, l.count.saturating_sub(1) as f64 * l.spacing),
            LayoutKind::Grid => (
                l.nx.saturating_sub(1) as f64 * l.spacing,
                l.ny.saturating_sub(1) as f64 * l.spacing,
            ),
            LayoutKind::Single => (0.0, 0.0),
        };
        let axes = [
            ("x", &self.domain.x, span_x),
            ("y", &self.domain.y, span_y),
            ("z", &self.domain.z, 0.0),
        ];
        for (i, (name, a, span)) in axes.into_iter().enumerate() {
            let (first, last) = (l.origin[i], l.origin[i] + span);
            match a.boundary {
                Boundary::Wall if first <= a.lo || last >= a.hi => {
                    return bad(
                        "layout.origin",
                        format!("{:?}", l.origin),
                        format!(
                            "initial cell centres inside the walls of {name}, ({}, {}); they span \
                             {first} to {last} along {name}",
                            a.lo, a.hi
                        ),
                    );
                }
                Boundary::Periodic
                    if span > 0.0 && a.hi - a.lo - span < MIN_SPACING_DIAMETERS * diameter =>
                {
                    return bad(
                        "layout.spacing",
                        l.spacing.to_string(),
                        format!(
                            "a layout that fits in the period of {name} ({}): its cells span {span} \
                             and the first and last would overlap across the boundary; at most \
                             {} cells fit along {name} at this spacing",
                            a.hi - a.lo,
                            ((a.hi - a.lo - MIN_SPACING_DIAMETERS * diameter) / l.spacing).floor()
                                + 1.0
                        ),
                    );
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// An error when `mechanics.cellsim3d_mesh` names a mesh directory: for constructors that
    /// build the generated mesh and cannot read files.
    pub fn refuse_named_mesh(&self, source_name: &str) -> Result<(), ConfigError> {
        if self.mechanics.cellsim3d_mesh.is_empty() {
            return Ok(());
        }
        Err(ConfigError::Invalid {
            source_name: source_name.to_string(),
            key: "mechanics.cellsim3d_mesh".into(),
            value: format!("{:?}", self.mechanics.cellsim3d_mesh),
            expected: "a mesh read from files: load it (the cellsim command does) and build the \
                       simulation with Simulation::try_with_mesh, or leave the key empty for \
                       the generated mesh"
                .into(),
        })
    }

    /// The force-field parameters.
    pub fn force_params(&self) -> ForceParams {
        ForceParams {
            bond_stiffness: self.mechanics.bond_stiffness,
            angle_stiffness: self.mechanics.angle_stiffness,
            angle_epsilon: self.mechanics.angle_epsilon,
            angle_clamp: self.mechanics.angle_clamp,
            pressure_model: match self.growth.pressure_model {
                PressureForm::Surface => PressureModel::Surface,
                PressureForm::RadialBalanced => PressureModel::RadialBalanced,
                PressureForm::Radial => PressureModel::Radial,
            },
            pressure_factor: self.growth.pressure_factor,
            attraction_stiffness: self.contact.attraction_stiffness,
            attraction_range: self.contact.attraction_range,
            repulsion_stiffness: self.contact.repulsion_stiffness,
            repulsion_range: self.contact.repulsion_range,
            internal_damping: self.mechanics.internal_damping,
            membrane_friction: self.contact.membrane_friction,
            medium_drag: self.medium.drag,
            wall_stiffness: self.domain.wall_stiffness,
            wall_threshold: self.domain.wall_threshold,
        }
    }

    /// The domain.
    pub fn domain(&self) -> Domain {
        let axis = |a: &AxisSection| match a.boundary {
            Boundary::Wall => Axis::Wall { lo: a.lo, hi: a.hi },
            Boundary::Periodic => Axis::Periodic { lo: a.lo, hi: a.hi },
            Boundary::Open => Axis::Open,
        };
        Domain {
            axes: [
                axis(&self.domain.x),
                axis(&self.domain.y),
                axis(&self.domain.z),
            ],
        }
    }

    /// The time-step parameters.
    pub fn step_params(&self) -> StepParams {
        StepParams {
            dt: self.run.dt,
            mass: self.mechanics.node_mass,
            pressure_growth: self.growth.pressure_growth,
            pressure_max: self.growth.max_pressure,
            noise: match self.medium.noise {
                NoiseKind::None => Noise::None,
                NoiseKind::Thermal => Noise::Thermal {
                    temperature: self.medium.temperature,
                    drag: self.medium.drag,
                },
                NoiseKind::Gaussian => Noise::Gaussian {
                    sigma: self.medium.noise_sigma,
                },
            },
            seed: self.run.seed,
        }
    }

    /// The division parameters.
    pub fn division_params(&self) -> DivisionParams {
        DivisionParams {
            volume_threshold: self.division.volume_threshold,
            sphericity_tolerance: (self.division.sphericity_tolerance >= 0.0)
                .then_some(self.division.sphericity_tolerance),
            half_gap: self.division.half_gap,
            plane: match self.division.plane {
                PlaneChoice::Isotropic => PlaneMode::Isotropic,
                PlaneChoice::Containing => PlaneMode::Containing(self.division.plane_vector),
                PlaneChoice::Epithelial => PlaneMode::Containing([0.0, 0.0, 1.0]),
            },
        }
    }

    /// Centres of the initial cells.
    pub fn initial_centres(&self) -> Vec<[f64; 3]> {
        let l = &self.layout;
        match l.kind {
            LayoutKind::Line => (0..l.count)
                .map(|k| {
                    let mut c = l.origin;
                    c[l.axis.index()] += k as f64 * l.spacing;
                    c
                })
                .collect(),
            LayoutKind::Grid => (0..l.ny)
                .flat_map(|j| {
                    (0..l.nx).map(move |i| {
                        [
                            l.origin[0] + i as f64 * l.spacing,
                            l.origin[1] + j as f64 * l.spacing,
                            l.origin[2],
                        ]
                    })
                })
                .collect(),
            LayoutKind::Single => vec![l.origin],
        }
    }
}
