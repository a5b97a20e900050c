//! What each cellsim setting becomes in CellSim3D's parameter table, and which settings it
//! cannot express: the constants of its code, its stiffnesses as factors of `Youngs_mod`, its
//! steps, noise and seed, its division planes, its box, its line of cells, its pins and its
//! capacity.

use cellsim_sim::config::{
    Boundary, Config, LayoutKind, NoiseKind, PinPlacement, PlaneChoice, PressureForm,
};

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

/// The axes as messages name them.
const AXIS: [&str; 3] = ["x", "y", "z"];

/// The values the file is written with.
pub(super) struct Mapped {
    /// `Youngs_mod`: the angle stiffness.
    pub(super) e: f64,
    /// Whether the angle term is on (`constrainAngles`).
    pub(super) angles: bool,
    /// `div_time_steps` and `non_div_time_steps`.
    pub(super) div_steps: u64,
    pub(super) non_div_steps: u64,
    /// `trajWriteInt`: a divisor of the steps.
    pub(super) write_every: u64,
    /// `add_rands`, `rand_scale_factor` and `rand_seed`.
    pub(super) add_rands: i32,
    pub(super) sigma: f64,
    pub(super) seed: u64,
    /// `useDivPlaneBasis` and the basis vector.
    pub(super) basis_on: i32,
    pub(super) basis: [f64; 3],
    /// The box.
    pub(super) domain: Domain,
    /// `line` and `LineCenter`.
    pub(super) line: i32,
    pub(super) line_center: i32,
    /// `impurity` and the pins' count.
    pub(super) impurity: i32,
    pub(super) pins: usize,
    /// `MaxNoofC180s`.
    pub(super) capacity: usize,
}

/// The box as CellSim3D has it.
pub(super) struct Domain {
    /// Each axis's boundary in the configuration.
    kinds: Vec<Boundary>,
    /// `BoxMin_x/y/z` and `box_len_x/y/z`.
    pub(super) lo: [f64; 3],
    pub(super) hi: [f64; 3],
    /// `useRigidSimulationBox`, `usePBCs` and `useRigidBoxX/Y/Z`.
    pub(super) rigid: i32,
    pub(super) pbc: i32,
    pub(super) rigid_axis: [i32; 3],
    /// `useLEbc` (Lees–Edwards shear, in place of `usePBCs`) and the shear rate.
    pub(super) lebc: i32,
    pub(super) shear_rate: f64,
    /// The initial cells, CellSim3D's first command-line argument.
    pub(super) cells: usize,
}

/// Maps `c` (with its line of cells along y), naming in `none` what CellSim3D cannot express
/// and in `notes` the mappings that are not one to one.
pub(super) fn map(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) -> Mapped {
    let (e, angles) = mechanics(c, none, notes);
    let (div_steps, non_div_steps, write_every) = time(c, none, notes);
    let (add_rands, sigma, seed) = noise_and_seed(c, none, notes);
    let (basis_on, basis) = division_plane(c, none);
    let domain = domain(c, none, notes);
    let (line, line_center) = layout(c, &domain, none);
    let (impurity, pins) = pins(c, none, notes);
    let capacity = capacity(&domain, notes);
    apoptosis(c, notes);
    Mapped {
        e,
        angles,
        div_steps,
        non_div_steps,
        write_every,
        add_rands,
        sigma,
        seed,
        basis_on,
        basis,
        domain,
        line,
        line_center,
        impurity,
        pins,
        capacity,
    }
}

/// E, the angle stiffness (CellSim3D's angle constant is E itself; without angles, a hundredth
/// of the wall stiffness, or 1000), and whether the angle term is on; the constants of
/// CellSim3D's code, the pressure model, the half gap, the mesh.
fn mechanics(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) -> (f64, bool) {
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
    (e, angles)
}

/// The steps of each phase and the output interval.
fn time(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) -> (u64, u64, u64) {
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
    (div_steps, non_div_steps, write_every)
}

/// `add_rands`, the noise's scale and the seed.
fn noise_and_seed(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) -> (i32, f64, u64) {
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
    (add_rands, sigma, seed)
}

/// Whether division planes contain a vector, and which.
fn division_plane(c: &Config, none: &mut Vec<String>) -> (i32, [f64; 3]) {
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
    (basis_on, basis)
}

/// The box: its bounds (an open axis gets room around the initial cells) and CellSim3D's walls
/// and periodic axes.
fn domain(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) -> Domain {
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
                        AXIS[k], hi[k]
                    ));
                }
                Boundary::Periodic => {}
            }
            if lo[k] != 0.0 {
                none.push(format!(
                    "domain.{}.lo = {} (with periodic boundaries CellSim3D's box starts at 0; \
                     exported as 0 to {})",
                    AXIS[k], lo[k], hi[k]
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
                    AXIS[k], lo[k], hi[k]
                ));
            }
        }
        (1, 0, [0, 0, 0])
    };
    // Lees–Edwards shear (validated: x and y periodic): CellSim3D's useLEbc in place of its
    // periodic boundaries, which it refuses beside them.
    let shear_rate = c.domain.shear_rate;
    let (pbc, lebc) = if shear_rate != 0.0 { (0, 1) } else { (pbc, 0) };
    Domain {
        kinds,
        lo,
        hi,
        rigid,
        pbc,
        rigid_axis,
        lebc,
        shear_rate,
        cells: centres.len(),
    }
}

/// `line` and `LineCenter`: CellSim3D's line of cells, or its single cell or grid.
fn layout(c: &Config, domain: &Domain, none: &mut Vec<String>) -> (i32, i32) {
    let (lo, hi, cells) = (domain.lo, domain.hi, domain.cells);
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
                .map(|k| format!("{} {} -> {}", AXIS[k], o[k], want[k]))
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
    (line, line_center)
}

/// `impurity` and the count of pins.
fn pins(c: &Config, none: &mut Vec<String>, notes: &mut Vec<String>) -> (i32, usize) {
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
    (impurity, pins)
}

/// The capacity `MaxNoofC180s`: a slab's cells never shrink below about a rest cell's footprint.
fn capacity(domain: &Domain, notes: &mut Vec<String>) -> usize {
    let (kinds, lo, hi, cells) = (&domain.kinds, domain.lo, domain.hi, domain.cells);
    let bounded = |k: usize| kinds[k] != Boundary::Open;
    if bounded(0) && bounded(1) {
        let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
        let layers = ((hi[2] - lo[2]) / 1.8).ceil().max(1.0);
        ((area * layers).ceil() as usize).max(2 * cells).max(100)
    } else {
        notes.push(
            "an open axis in the plane: capacity MaxNoofC180s = 100000 (CellSim3D aborts beyond it)"
                .into(),
        );
        100_000
    }
}

/// Whether two settings are equal up to their decimal rounding.
/// Apoptosis has its keys in CellSim3D; what differs is named.
fn apoptosis(c: &Config, notes: &mut Vec<String>) {
    if c.apoptosis.enabled {
        notes.push(
            "apoptosis: CellSim3D draws which cells start dying with its own generator (runs \
             agree in distribution), and removes a cell found below apoptosis_Vol at the next \
             step's start instead of at the end of the step that found it"
                .into(),
        );
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

fn largest_divisor_at_most(n: u64, at_most: u64) -> u64 {
    (1..=at_most.min(n))
        .rev()
        .find(|d| n.is_multiple_of(*d))
        .unwrap_or(1)
}
