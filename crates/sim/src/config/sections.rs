//! The sections of a configuration, each with the paper's values as its defaults.

use std::num::NonZeroUsize;

use serde::{Deserialize, Serialize};

use super::forms;

use super::choices::{
    Boundary, LayoutKind, NoiseKind, PinPlacement, PlaneAxis, PlaneChoice, PressureForm,
};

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
    /// Stop dividing once the colony has this many cells; none (the default) for no limit,
    /// written `max_cells = 0`.
    #[serde(with = "forms::cell_limit")]
    pub max_cells: Option<NonZeroUsize>,
}

impl Default for RunSection {
    fn default() -> Self {
        RunSection {
            steps: 40_000,
            dt: 1e-4,
            seed: 1,
            output_every: 1_000,
            max_cells: None,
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
    /// None (the default: the key left out, and then not written; an empty string reads as
    /// none): the generated mesh. A relative path is taken from the working directory of the
    /// command that reads the configuration.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "forms::mesh_folder::deserialize"
    )]
    pub cellsim3d_mesh: Option<String>,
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
            cellsim3d_mesh: None,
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
    /// Maximum |1 - sphericity| for division, or none for no sphericity test, written
    /// `sphericity_tolerance = "off"` (a negative number, as earlier files wrote it, reads as
    /// off). CellSim3D: 0.05.
    #[serde(with = "forms::tolerance")]
    pub sphericity_tolerance: Option<f64>,
    /// Half gap between the daughters' flat faces (length). CellSim3D: r_R / 2 = 0.1.
    pub half_gap: f64,
    /// "epithelial" (plane contains z), "isotropic", or "containing" (plane contains `plane_vector`).
    pub plane: PlaneChoice,
    /// The vector the plane contains when `plane = "containing"`.
    pub plane_vector: [f64; 3],
    /// Asymmetric division (CellSim3D's `divParams.asymDivision`): the gap between the
    /// daughters placed off the centre by a fraction a drawn uniformly in [0, 1) per division,
    /// daughter 1's plane 2 (1 - a) half_gap along the normal, daughter 2's 2 a half_gap against
    /// it. Off by default (a = 1/2); not written when off.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub asymmetric: bool,
}

impl Default for DivisionSection {
    fn default() -> Self {
        DivisionSection {
            enabled: true,
            volume_threshold: 2.9,
            sphericity_tolerance: Some(0.05),
            half_gap: 0.1,
            plane: PlaneChoice::Epithelial,
            plane_vector: [0.0, 0.0, 1.0],
            asymmetric: false,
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
    /// Lees–Edwards shear rate γ̇ (per time unit; CellSim3D's `boxParams.useLEbc` with
    /// `shear_rate`): gradient along x, flow along y, the image of the box at `x + L_x`
    /// shifted along y by `γ̇ L_x t` and moving at `γ̇ L_x`. Needs x and y periodic and no pins;
    /// negative reverses the flow. Default 0: no shear (not written when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub shear_rate: f64,
}

/// Whether a value is 0 (the keys not written at their default of 0).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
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
            shear_rate: 0.0,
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
