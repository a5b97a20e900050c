//! The checks of a configuration: every value's range, the stability of the time step, the
//! initial layout, and the warnings for settings that are valid but cannot work.

use super::choices::{Boundary, LayoutKind, PlaneAxis, PlaneChoice, PressureForm};
use super::{Config, ConfigError};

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

impl Config {
    /// Whether the run fits in `available` bytes of memory: an error when the initial cells, or
    /// the pins while they are placed, need more ([`BYTES_PER_CELL`], [`BYTES_PER_PIN`]); a
    /// warning when `run.max_cells` allows a colony that would not fit.
    pub fn check_memory(&self, available: u64) -> Result<Option<String>, String> {
        let gb = |b: u64| b as f64 / 1e9;
        let cells = self.initial_cell_count();
        let need = cells.saturating_mul(BYTES_PER_CELL);
        if need > available {
            return Err(format!(
                "the layout's {cells} initial cells need about {:.1} GB ({} kB per cell), more \
                 than the {:.1} GB this machine has available: lay out fewer cells \
                 (layout.count, or layout.nx x layout.ny)",
                gb(need),
                BYTES_PER_CELL / 1000,
                gb(available)
            ));
        }
        let pins = self.pin_count() as u64;
        let pin_bytes = pins.saturating_mul(BYTES_PER_PIN);
        if need.saturating_add(pin_bytes) > available && pins > 0 {
            return Err(format!(
                "the {pins} pins (disorder) need about {:.1} GB while they are placed, with the \
                 initial cells more than the {:.1} GB this machine has available: ask for fewer \
                 pins (disorder.density or disorder.count) or a smaller box",
                gb(pin_bytes),
                gb(available)
            ));
        }
        let cap = self.run.max_cells.map_or(0, |n| n.get() as u64);
        if cap > 0 && cap.saturating_mul(BYTES_PER_CELL) > available {
            return Ok(Some(format!(
                "run.max_cells = {cap} allows a colony of about {:.1} GB, more than the {:.1} GB \
                 available; the run may be killed for memory before it reaches it",
                gb(cap.saturating_mul(BYTES_PER_CELL)),
                gb(available)
            )));
        }
        Ok(None)
    }
}

impl Config {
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
        self.apoptosis_warnings(&mut out);
        self.extras_warnings(&mut out);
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
            (
                "run.max_cells",
                self.run.max_cells.map_or(0, |n| n.get() as u64),
            ),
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
        if let Some(t) = self.division.sphericity_tolerance
            && (t.is_nan() || t < 0.0)
        {
            // Only a value set in code: the parser reads a negative number as off.
            return bad(
                "division.sphericity_tolerance",
                t.to_string(),
                "must be a number of at least 0, or none (written \"off\") for no sphericity test",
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
                "must be a vector whose length sqrt(x^2 + y^2 + z^2) is a finite number greater \
                 than 0 in double precision (components between about 1e-150 and 1e150 in \
                 magnitude, not all 0; only its direction matters, so scale it)",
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
        self.validate_shear(source_name)?;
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
        self.validate_apoptosis(source_name)?;
        self.validate_cell_types(source_name)?;
        self.validate_extras(source_name)?;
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

    /// `domain.shear_rate`: finite, and where it is not 0, x and y periodic (Lees–Edwards:
    /// gradient along x, flow along y) and no pins, as CellSim3D refuses its sheared boundaries
    /// with a rigid box or without periodic axes.
    fn validate_shear(&self, source_name: &str) -> Result<(), ConfigError> {
        let rate = self.domain.shear_rate;
        let bad = |expected: String| {
            invalid(source_name, "domain.shear_rate", rate.to_string(), expected)
        };
        if !rate.is_finite() {
            return bad(
                "must be a finite number (per time unit; 0, the default, for no shear)".into(),
            );
        }
        if rate == 0.0 {
            return Ok(());
        }
        for (name, a) in [("domain.x", &self.domain.x), ("domain.y", &self.domain.y)] {
            if a.boundary != Boundary::Periodic {
                return bad(format!(
                    "0 unless domain.x.boundary and domain.y.boundary are both \"periodic\" \
                     (Lees–Edwards shear: gradient along x, flow along y); {name}.boundary is \
                     \"{}\"",
                    a.boundary
                ));
            }
        }
        if self.has_disorder() {
            return bad(format!(
                "0 with pins (disorder.placement = \"{}\"): pinned cells are not sheared; set \
                 disorder.placement = \"none\" or domain.shear_rate = 0",
                self.disorder.placement
            ));
        }
        Ok(())
    }

    /// An error when `mechanics.cellsim3d_mesh` names a mesh directory: for constructors that
    /// build the generated mesh and cannot read files.
    pub fn refuse_named_mesh(&self, source_name: &str) -> Result<(), ConfigError> {
        let Some(folder) = &self.mechanics.cellsim3d_mesh else {
            return Ok(());
        };
        Err(ConfigError::Invalid {
            source_name: source_name.to_string(),
            key: "mechanics.cellsim3d_mesh".into(),
            value: format!("{folder:?}"),
            expected: "a mesh read from files: load it (the cellsim command does) and build the \
                       simulation with Simulation::try_with_mesh, or leave the key out for the \
                       generated mesh"
                .into(),
        })
    }
}
