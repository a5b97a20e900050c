//! Named configurations: the paper's six colonies on disordered substrates at full size, each
//! also reduced (`NAME-reduced`, minutes per replicate on one core) and sized for one 16–64-core
//! node overnight (`NAME-node`, a front three times as wide, hours per replicate), and a demo
//! of a couple of minutes.
//!
//! Every preset has the paper's Table I parameters (weak adhesion k_A = 10, strong 2000) and its
//! Table II disorder density (x 100 per unit area, as in the configuration key
//! `disorder.density`). Linear colonies start as a line of cells at spacing 2.5 along x, near the
//! lower wall of y, in a box periodic along the line; radial colonies start as one cell at the
//! centre of a square box with walls. Both are in the 1.8-thick slab with division planes
//! containing z.
//!
//! Costs are estimates: node-steps from the paper's front velocity and a colony density of
//! [`COLONY_DENSITY`] cells per unit area, at [`NODE_STEPS_PER_CORE_SECOND`] (measured with
//! `cellsim run` on one core of the development machine).

use crate::config::{
    AxisSection, Boundary, Config, LayoutKind, NoiseKind, PinPlacement, PlaneAxis,
};

/// Measured engine speed used for cost estimates: node-steps per second on one core, for
/// replicates run one per core. The fidelity campaign's 45 reduced replicates (one thread each,
/// two at a time on the 2-core development machine, node snapshots on) ran at 2.7–8.8 M
/// node-steps per core-second, 4.9 M at the median; the estimate takes the lower quartile.
pub const NODE_STEPS_PER_CORE_SECOND: f64 = 4.0e6;

/// Cells per unit area of a grown colony in the slab, assumed for cost estimates.
pub const COLONY_DENSITY: f64 = 0.55;

/// Shape of the initial colony and of its front.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Geometry {
    /// A line of cells growing as a front into the box.
    Linear,
    /// One cell growing into a round colony.
    Radial,
}

impl Geometry {
    /// "linear" or "radial".
    pub fn name(self) -> &'static str {
        match self {
            Geometry::Linear => "linear",
            Geometry::Radial => "radial",
        }
    }

    /// The geometry of a configuration: linear for a line layout, radial otherwise.
    pub fn of(config: &Config) -> Geometry {
        if config.layout.kind == LayoutKind::Line {
            Geometry::Linear
        } else {
            Geometry::Radial
        }
    }
}

/// Values the paper reports for a configuration (Table III and the velocities of §IV), for
/// comparison beside a study's results. `None` where the paper gives none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperValues {
    /// Front velocity and error (at short times where the paper gives a crossover).
    pub velocity: Option<(f64, f64)>,
    /// The late-time front velocity where the paper reports a crossover (linear, weak adhesion,
    /// high disorder: 1.06 at short times, 0.73 late).
    pub velocity_late: Option<(f64, f64)>,
    /// Fractal dimension of the front (colony for the chiral case).
    pub df: Option<(f64, f64)>,
    /// alpha_loc.
    pub alpha_loc: Option<(f64, f64)>,
    /// zeta.
    pub zeta: Option<(f64, f64)>,
    /// alpha (structure factor).
    pub alpha: Option<(f64, f64)>,
    /// beta.
    pub beta: Option<(f64, f64)>,
}

/// A named configuration.
#[derive(Clone, Debug)]
pub struct Preset {
    /// Name used on the command line.
    pub name: String,
    /// What it reproduces.
    pub reproduces: String,
    /// Linear or radial.
    pub geometry: Geometry,
    /// The configuration.
    pub config: Config,
    /// The paper's values for this configuration, if it is one of the paper's.
    pub paper: Option<PaperValues>,
}

impl Preset {
    /// Size in words: box, initial cells, pins, duration.
    pub fn size(&self) -> String {
        let c = &self.config;
        format!(
            "{} x {} box, {} cell{}, {} pins, t = {}",
            c.domain.x.hi - c.domain.x.lo,
            c.domain.y.hi - c.domain.y.lo,
            c.initial_centres().len(),
            if c.initial_centres().len() == 1 {
                ""
            } else {
                "s"
            },
            c.pin_count(),
            c.run.steps as f64 * c.run.dt
        )
    }

    /// Estimated node-steps of one replicate.
    pub fn node_steps(&self) -> f64 {
        estimate_node_steps(&self.config, self.velocity())
    }

    /// Estimated core-hours of one replicate.
    pub fn core_hours(&self) -> f64 {
        self.node_steps() / NODE_STEPS_PER_CORE_SECOND / 3600.0
    }

    /// Cost in words.
    pub fn cost(&self) -> String {
        let h = self.core_hours();
        if h < 0.1 {
            format!("~{:.0} core-minutes per replicate", (h * 60.0).max(1.0))
        } else if h < 48.0 {
            format!("~{h:.1} core-hours per replicate")
        } else {
            format!("~{:.0} core-hours per replicate", h)
        }
    }

    fn velocity(&self) -> f64 {
        self.paper.and_then(|p| p.velocity).map_or(1.8, |v| v.0)
    }
}

/// Estimated node-steps of a run: 180 nodes x steps x the mean number of cells, with the colony
/// growing at `velocity` (front height v t for a line of width L: N = L v t rho; radius v t for a
/// round colony: N = pi (v t)^2 rho), never fewer than the initial cells.
pub fn estimate_node_steps(config: &Config, velocity: f64) -> f64 {
    let t = config.run.steps as f64 * config.run.dt;
    let n0 = config.initial_centres().len() as f64;
    let cell_time = match Geometry::of(config) {
        Geometry::Linear => {
            let l = config.domain.x.hi - config.domain.x.lo;
            n0 * t + l * COLONY_DENSITY * velocity * t * t / 2.0
        }
        Geometry::Radial => {
            n0 * t + std::f64::consts::PI * velocity * velocity * COLONY_DENSITY * t.powi(3) / 3.0
        }
    };
    180.0 * cell_time / config.run.dt
}

fn axis(boundary: Boundary, lo: f64, hi: f64) -> AxisSection {
    AxisSection { boundary, lo, hi }
}

/// A linear colony: `width / 2.5` cells along x at y = 1.25 in a box `width` (periodic) by
/// `depth` (walls), adhesion `k_a`, uniform pins at `density` per unit area, for `time`.
pub fn linear(width: f64, depth: f64, k_a: f64, density: f64, time: f64) -> Config {
    let mut c = Config::default();
    c.contact.attraction_stiffness = k_a;
    c.domain.x = axis(Boundary::Periodic, 0.0, width);
    c.domain.y = axis(Boundary::Wall, 0.0, depth);
    c.layout.kind = LayoutKind::Line;
    c.layout.axis = PlaneAxis::X;
    c.layout.spacing = 2.5;
    c.layout.count = (width / 2.5).floor() as usize;
    c.layout.origin = [1.25, 1.25, 0.9];
    c.disorder.placement = if density > 0.0 {
        PinPlacement::Uniform
    } else {
        PinPlacement::None
    };
    c.disorder.density = density;
    set_time(&mut c, time);
    c
}

/// A radial colony: one cell at the centre of a `side` x `side` box with walls, adhesion `k_a`,
/// uniform pins at `density` per unit area, for `time`.
pub fn radial(side: f64, k_a: f64, density: f64, time: f64) -> Config {
    let mut c = Config::default();
    c.contact.attraction_stiffness = k_a;
    c.domain.x = axis(Boundary::Wall, 0.0, side);
    c.domain.y = axis(Boundary::Wall, 0.0, side);
    c.layout.kind = LayoutKind::Single;
    c.layout.origin = [0.5 * side, 0.5 * side, 0.9];
    c.disorder.placement = if density > 0.0 {
        PinPlacement::Uniform
    } else {
        PinPlacement::None
    };
    c.disorder.density = density;
    set_time(&mut c, time);
    c
}

fn set_time(c: &mut Config, time: f64) {
    c.run.steps = (time / c.run.dt).round() as u64;
    // About 60 rows of the time series.
    let every = (c.run.steps / 60).max(100);
    c.run.output_every = (every / 100).max(1) * 100;
}

/// Weak adhesion k_A (Table I).
pub const WEAK: f64 = 10.0;
/// Strong adhesion k_A (Table I).
pub const STRONG: f64 = 2000.0;

fn m(v: f64, e: f64) -> Option<(f64, f64)> {
    Some((v, e))
}

fn paper_linear_weak_low() -> PaperValues {
    PaperValues {
        velocity: m(1.82, 0.02),
        velocity_late: None,
        df: m(1.34, 0.03),
        alpha: m(0.52, 0.04),
        alpha_loc: m(0.53, 0.02),
        zeta: m(0.53, 0.01),
        beta: m(0.33, 0.08),
    }
}

fn paper_linear_weak_high() -> PaperValues {
    PaperValues {
        velocity: m(1.06, 0.03),
        velocity_late: m(0.73, 0.07),
        df: m(1.33, 0.06),
        alpha: m(0.50, 0.03),
        alpha_loc: m(0.53, 0.05),
        zeta: m(0.53, 0.01),
        beta: m(0.49, 0.07),
    }
}

fn paper_linear_strong() -> PaperValues {
    PaperValues {
        velocity: m(0.74, 0.02),
        velocity_late: None,
        df: m(1.28, 0.07),
        alpha: m(0.47, 0.07),
        alpha_loc: m(0.55, 0.05),
        zeta: m(0.53, 0.01),
        beta: m(0.67, 0.07),
    }
}

fn paper_radial_weak() -> PaperValues {
    PaperValues {
        velocity: m(2.19, 0.03),
        velocity_late: None,
        df: m(1.23, 0.02),
        alpha: m(0.64, 0.04),
        alpha_loc: m(0.60, 0.02),
        zeta: m(0.58, 0.01),
        beta: m(0.46, 0.13),
    }
}

fn paper_radial_strong() -> PaperValues {
    PaperValues {
        velocity: m(1.86, 0.02),
        velocity_late: None,
        df: m(1.23, 0.01),
        alpha: m(0.63, 0.04),
        alpha_loc: m(0.62, 0.02),
        zeta: m(0.58, 0.01),
        beta: m(0.47, 0.13),
    }
}

fn paper_radial_weak_high() -> PaperValues {
    PaperValues {
        df: m(1.74, 0.06),
        ..PaperValues::none()
    }
}

impl PaperValues {
    /// No values.
    pub fn none() -> PaperValues {
        PaperValues {
            velocity: None,
            velocity_late: None,
            df: None,
            alpha_loc: None,
            zeta: None,
            alpha: None,
            beta: None,
        }
    }
}

/// Full-size linear duration (time units): the front advances about 180 of the 1000.
pub const FULL_LINEAR_TIME: f64 = 100.0;
/// Full-size radial duration (time units): the colony reaches a radius near 300 of the 400.
pub const FULL_RADIAL_TIME: f64 = 140.0;
/// Reduced linear: 50 wide, 60 deep, t = 12 (5–11 minutes per replicate on one core).
pub const REDUCED_LINEAR: (f64, f64, f64) = (50.0, 60.0, 12.0);
/// Reduced radial: 70 x 70, t = 11 (up to 5 minutes per replicate on one core).
pub const REDUCED_RADIAL: (f64, f64) = (70.0, 11.0);
/// Node-sized linear: 150 wide, 120 deep, t = 30; three times the reduced front, ten
/// replicates in a night on one 16–64-core node.
pub const NODE_LINEAR: (f64, f64, f64) = (150.0, 120.0, 30.0);
/// Node-sized radial: 150 x 150, t = 27 (a radius near 60 at the paper's velocity).
pub const NODE_RADIAL: (f64, f64) = (150.0, 27.0);

/// A preset's description with the noise its configuration uses, which the paper does not
/// state (docs/decisions.md, "The noise amplitude").
fn with_noise(what: &str, config: &Config) -> String {
    match config.medium.noise {
        NoiseKind::None => format!("{what}, no noise"),
        NoiseKind::Gaussian => format!("{what}, noise sigma {}", config.medium.noise_sigma),
        NoiseKind::Thermal => format!("{what}, thermal noise"),
    }
}

/// Every preset, in the order `cellsim presets` lists them.
pub fn all() -> Vec<Preset> {
    let lin = [
        (
            "linear-weak-low",
            "Fig. 1a/c, Table III row 'linear, low disorder, weak': k_A = 10, density 0.10",
            WEAK,
            0.10,
            paper_linear_weak_low(),
        ),
        (
            "linear-weak-high",
            "Table III row 'linear, high disorder, weak': k_A = 10, density 0.12",
            WEAK,
            0.12,
            paper_linear_weak_high(),
        ),
        (
            "linear-strong",
            "Fig. 1b/d, velocity 0.74: k_A = 2000, density 0.03",
            STRONG,
            0.03,
            paper_linear_strong(),
        ),
    ];
    let rad = [
        (
            "radial-weak",
            "Fig. 2a/c, Table III row 'circular, low disorder, weak': k_A = 10, density 0.08",
            WEAK,
            0.08,
            paper_radial_weak(),
        ),
        (
            "radial-strong",
            "Fig. 2b, velocity 1.86: k_A = 2000, density 0.0075",
            STRONG,
            0.0075,
            paper_radial_strong(),
        ),
        (
            "radial-weak-high",
            "Fig. 2d, chiral pinned colony, d_f 1.74: k_A = 10, density 0.12",
            WEAK,
            0.12,
            paper_radial_weak_high(),
        ),
    ];
    let mut out = Vec::new();
    for (name, what, k, d, p) in lin {
        out.push(Preset {
            name: name.into(),
            reproduces: with_noise(what, &linear(600.0, 1000.0, k, d, FULL_LINEAR_TIME)),
            geometry: Geometry::Linear,
            config: linear(600.0, 1000.0, k, d, FULL_LINEAR_TIME),
            paper: Some(p),
        });
    }
    for (name, what, k, d, p) in rad {
        out.push(Preset {
            name: name.into(),
            reproduces: with_noise(what, &radial(800.0, k, d, FULL_RADIAL_TIME)),
            geometry: Geometry::Radial,
            config: radial(800.0, k, d, FULL_RADIAL_TIME),
            paper: Some(p),
        });
    }
    let full = out.clone();
    let smaller = [
        (
            "reduced",
            "reduced box and time",
            REDUCED_LINEAR,
            REDUCED_RADIAL,
        ),
        (
            "node",
            "box and time for one node overnight",
            NODE_LINEAR,
            NODE_RADIAL,
        ),
    ];
    for (suffix, words, (lw, ld, lt), (rs, rt)) in smaller {
        for p in &full {
            let c = &p.config;
            let (k, d) = (c.contact.attraction_stiffness, c.disorder.density);
            let config = match p.geometry {
                Geometry::Linear => linear(lw, ld, k, d, lt),
                Geometry::Radial => radial(rs, k, d, rt),
            };
            out.push(Preset {
                name: format!("{}-{suffix}", p.name),
                reproduces: format!("{} ({words})", p.reproduces),
                geometry: p.geometry,
                config,
                paper: p.paper,
            });
        }
    }
    out.push(Preset {
        name: "demo".into(),
        reproduces: "a small linear colony at weak adhesion on the paper's low disorder (0.10): the whole pipeline in a couple of minutes".into(),
        geometry: Geometry::Linear,
        config: demo(),
        paper: None,
    });
    out
}

/// The demo: 8 cells across a 20-wide periodic box, 24 deep, k_A = 10, density 0.10, t = 1.5.
pub fn demo() -> Config {
    linear(20.0, 24.0, WEAK, 0.10, 1.5)
}

/// The preset called `name`.
pub fn find(name: &str) -> Option<Preset> {
    all().into_iter().find(|p| p.name == name)
}

/// Names of every preset.
pub fn names() -> Vec<String> {
    all().into_iter().map(|p| p.name).collect()
}
