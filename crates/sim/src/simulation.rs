//! The running simulation: state, the step with division, observers.

use std::sync::Arc;

use cellsim_division::{DivisionParams, split_off_centre};
use cellsim_forces::{Axis, CellSim3dField, ForceField, Nodes, permute_blocks};
use cellsim_integrator::{Dynamics, StepParams};
use cellsim_mesh::geometry::{Shape, VOLUME_LANES, VolumeBound, shape, volume_bounds_about};
use cellsim_mesh::{CellMesh, NODES, Vec3};
use rayon::prelude::*;

use crate::config::Config;

mod apoptosis;
mod types;
pub use apoptosis::{ApoptosisRecord, DeathEvent, starts_dying};
pub use types::initial_kinds;

/// Sentinel parent id of the initial cells.
pub const NO_PARENT: u64 = u64::MAX;

/// A division that happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivisionEvent {
    /// Step of the division.
    pub step: u64,
    /// Stable id of the mother (which ends).
    pub mother: u64,
    /// Stable ids of the two daughters.
    pub daughters: [u64; 2],
    /// Unit normal of the division plane.
    pub normal: [f64; 3],
}

/// A colony simulation built from a [`Config`].
#[derive(Debug)]
pub struct Simulation {
    config: Config,
    mesh: Arc<CellMesh>,
    field: CellSim3dField,
    step_params: StepParams,
    division: DivisionParams,
    pub(crate) dynamics: Dynamics,
    /// Parent id of each cell ([`NO_PARENT`] for initial cells).
    pub(crate) parents: Vec<u64>,
    pub(crate) next_id: u64,
    pub(crate) events: Vec<DivisionEvent>,
    pins: Option<Arc<cellsim_disorder::PinSet>>,
    /// Per cell: its volume and what bounds it, from the last time the division trigger
    /// computed it (with [`Dynamics::moved`], the nodes' displacement since then).
    volume_bounds: Vec<VolumeBound>,
    /// Apoptosis: whether it has started, and the removals.
    pub(crate) apoptosis: ApoptosisRecord,
    /// `[counting]`: the steps that counted divisions or changed the number of cells.
    pub(crate) counts: Vec<crate::counting::CountRecord>,
    /// Every cell type, the default first (`types.rs`).
    types: Vec<crate::config::ResolvedType>,
    /// The division parameters of each type (its own volume threshold).
    type_division: Vec<DivisionParams>,
}

/// The bound of a cell whose volume has not been computed: no displacement lets it be skipped.
const UNKNOWN_VOLUME: VolumeBound = VolumeBound {
    volume: f64::INFINITY,
    reach: 0.0,
    radius: 0.0,
    triangles: 0.0,
};

/// Whether a node's position is finite and its velocity finite with a squared speed of at most
/// `max2`.
#[inline(always)]
fn node_is_sound(x: [f64; 3], v: [f64; 3], max2: f64) -> bool {
    let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    x[0].is_finite() & x[1].is_finite() & x[2].is_finite() & v2.is_finite() & (v2 <= max2)
}

/// [`node_is_sound`] for every node of a cell (`[x, y, z, vx, vy, vz]`), folded without a branch.
#[inline(always)]
fn cell_is_sound(a: [&[f64]; 6], max2: f64) -> bool {
    let [x, y, z, vx, vy, vz] = a.map(|s| &s[..NODES]);
    let mut sound = true;
    for i in 0..NODES {
        sound &= node_is_sound([x[i], y[i], z[i]], [vx[i], vy[i], vz[i]], max2);
    }
    sound
}

impl Simulation {
    /// Builds the simulation: the generated C180 mesh, the initial layout, and the first force
    /// evaluation.
    pub fn new(config: Config) -> Simulation {
        Simulation::with_mesh(config, Arc::new(CellMesh::c180()))
    }

    /// Builds the simulation with a given mesh (for example one loaded from CellSim3D files).
    ///
    /// # Panics
    /// When the `[disorder]` pins cannot be placed; [`Simulation::try_new`] returns that error.
    pub fn with_mesh(config: Config, mesh: Arc<CellMesh>) -> Simulation {
        let pins = config
            .place_pins(&mesh, "configuration")
            .unwrap_or_else(|e| panic!("{e}"));
        Simulation::with_pins(config, mesh, pins)
    }

    /// Builds the simulation with pins already placed (or none).
    ///
    /// # Panics
    /// When `domain.shear_rate` is not 0 and x or y is not periodic (a configuration that has
    /// not been validated: [`Config::from_toml`] refuses it).
    pub fn with_pins(
        config: Config,
        mesh: Arc<CellMesh>,
        pins: Option<Arc<cellsim_disorder::PinSet>>,
    ) -> Simulation {
        let types = config.cell_types();
        let mut field = CellSim3dField::new(mesh.clone(), config.force_params(), config.domain());
        if types.len() > 1 {
            let params: Vec<_> = types[1..].iter().map(|t| t.forces).collect();
            field = field.with_cell_types(&params);
        }
        if config.domain.shear_rate != 0.0 {
            // Validated: x and y periodic.
            field = field
                .with_shear_rate(config.domain.shear_rate)
                .unwrap_or_else(|e| panic!("domain.shear_rate: {e}"));
        }
        if let Some(p) = &pins {
            field = field.with_static_contacts(p.clone());
        }
        let step_params = config.step_params();
        let division = config.division_params();
        let type_division = types
            .iter()
            .map(|t| DivisionParams {
                volume_threshold: t.division_volume,
                ..division
            })
            .collect();
        let mut dynamics = Dynamics::new();
        let centres = config.initial_centres();
        let kinds = initial_kinds(&config, &centres);
        dynamics.reserve_cells(centres.len());
        for (k, c) in centres.iter().enumerate() {
            let kind = kinds.get(k).copied().unwrap_or(0);
            dynamics.push_cell(
                &mesh,
                *c,
                config.layout.scale * types[usize::from(kind)].forces.size,
                k as u64,
                config.growth.min_pressure,
            );
            dynamics.set_kind(k, kind);
        }
        let n = dynamics.cells();
        let mut sim = Simulation {
            config,
            mesh,
            field,
            step_params,
            division,
            dynamics,
            parents: vec![NO_PARENT; n],
            next_id: n as u64,
            events: Vec::new(),
            pins,
            volume_bounds: Vec::new(),
            apoptosis: ApoptosisRecord::default(),
            counts: Vec::new(),
            types,
            type_division,
        };
        sim.apply_type_rates();
        // `[corrections]`: the colony recentred once before the first force evaluation.
        if sim.config.corrections.recentre {
            sim.recentre();
        }
        sim.dynamics.initialise(&mut sim.field, &sim.step_params);
        sim
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The mesh.
    pub fn mesh(&self) -> &Arc<CellMesh> {
        &self.mesh
    }

    /// The force field.
    pub fn field(&self) -> &CellSim3dField {
        &self.field
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.dynamics.step_count()
    }

    /// Simulation time.
    pub fn time(&self) -> f64 {
        self.dynamics.step_count() as f64 * self.step_params.dt
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.dynamics.cells()
    }

    /// Divisions so far, in order.
    pub fn events(&self) -> &[DivisionEvent] {
        &self.events
    }

    /// Volume and area of every cell.
    pub fn shapes(&self) -> Vec<Shape> {
        let n = self.dynamics.nodes();
        let t = self.mesh.topology();
        (0..n.cells())
            .into_par_iter()
            .map(|c| {
                let r = Nodes::range(c);
                shape(t, &n.x[r.clone()], &n.y[r.clone()], &n.z[r])
            })
            .collect()
    }

    /// Advances one step: the integrator step, then divisions, then the divisions that count
    /// (`[counting]`), then apoptosis (removals and new dying cells, when enabled), then the
    /// centre-of-mass corrections of `[corrections]` (when on), then periodic wrapping.
    pub fn step(&mut self) {
        // On a thread of the pool, so that the parallel loops of the step and of the divisions
        // run without a round trip from the caller's thread each (see `Dynamics::step`).
        rayon::scope(|_| {
            let before = self.cells();
            let first_event = self.events.len();
            self.dynamics.step(&mut self.field, &self.step_params);
            if self.config.division.enabled {
                self.divide();
            }
            // `[counting]` (counting.rs): the divisions that count, with the fresh centres.
            let counted = self
                .config
                .counting
                .enabled
                .then(|| self.counted_divisions(first_event));
            if self.config.apoptosis.enabled {
                self.apoptosis_step();
            }
            // `[corrections]` (corrections.rs): after the divisions, before the wrapping.
            self.apply_corrections();
            self.wrap_periodic();
            if crate::order::reorder_due(before, self.cells()) {
                self.reorder_cells();
            }
            if let Some(d) = counted {
                self.record_count(d, before);
            }
        });
    }

    /// Puts the cells in memory in spatial order: the Morton order of their centres in boxes
    /// of one rest diameter ([`crate::order::spatial_order`]), so that cells in contact lie
    /// near each other in the arrays. Every per-cell and per-node array moves with its cell;
    /// the contact pairs are rebuilt. [`Simulation::step`] does it whenever its divisions take
    /// the colony past a size of the sequence of [`crate::order::reorder_due`]. No value
    /// changes; from the next step on, results differ from those of the old order at rounding
    /// (each node's contacts are summed in the order of the partners' indices). Cells are
    /// known by their stable ids ([`Simulation::ids`]), not by their places.
    pub fn reorder_cells(&mut self) {
        let radius = self
            .mesh
            .rest()
            .positions()
            .iter()
            .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
            .fold(0.0, f64::max);
        let bin = 2.0 * radius * self.config.layout.scale.abs();
        let order = crate::order::spatial_order(
            self.dynamics.centres(),
            self.dynamics.ids(),
            if bin > 0.0 { bin } else { 1.0 },
        );
        if order.iter().enumerate().all(|(k, &c)| k == c) {
            return;
        }
        self.dynamics.permute_cells(&order);
        permute_blocks(&mut self.parents, &order, 1);
        self.volume_bounds.resize(self.cells(), UNKNOWN_VOLUME);
        permute_blocks(&mut self.volume_bounds, &order, 1);
        self.field.cells_reordered(self.dynamics.nodes());
    }

    /// Divides every cell that meets the trigger, in increasing order of stable id, then refreshes
    /// centres, contacts and the stored forces of every cell whose forces changed.
    fn divide(&mut self) {
        if let Some(max) = self.config.run.max_cells
            && self.cells() >= max.get()
        {
            return;
        }
        // The trigger of every cell whose volume may have passed V_div since it was last
        // computed (the others cannot divide: `VolumeBound::largest_volume`), VOLUME_LANES
        // cells at a time (a short last group repeats its last cell), about the centres of
        // mass the step has just computed. The decisions are those of computing every volume.
        self.dynamics.set_track_moved(true);
        let cells = self.cells();
        self.volume_bounds.resize(cells, UNKNOWN_VOLUME);
        let candidates: Vec<usize> = (0..cells)
            .filter(|&c| {
                let threshold = self.type_division[self.kind_of(c)].volume_threshold;
                !self.volume_bounds[c].stays_within(self.dynamics.moved(c), threshold)
            })
            .collect();
        if candidates.is_empty() {
            return;
        }
        let (n, t) = (self.dynamics.nodes(), self.mesh.topology());
        let centres = self.dynamics.centres();
        let computed: Vec<(usize, VolumeBound, bool)> = candidates
            .par_chunks(VOLUME_LANES)
            .flat_map_iter(|group| {
                let ids: [usize; VOLUME_LANES] =
                    std::array::from_fn(|l| group[l.min(group.len() - 1)]);
                let coords = ids.map(|c| {
                    let r = Nodes::range(c);
                    [&n.x[r.clone()], &n.y[r.clone()], &n.z[r]]
                });
                let bounds = volume_bounds_about(t, coords, ids.map(|c| centres[c]));
                let (divisions, nodes) = (&self.type_division, n);
                (0..group.len()).map(move |l| {
                    let division = &divisions[nodes.kind(ids[l])];
                    let divides = division.divides_with_volume(bounds[l].volume, t, coords[l]);
                    (ids[l], bounds[l], divides)
                })
            })
            .collect();
        let mut dividing = Vec::new();
        for (c, bound, divides) in computed {
            self.volume_bounds[c] = bound;
            self.dynamics.clear_moved(c);
            if divides {
                dividing.push(c);
            }
        }
        if dividing.is_empty() {
            return;
        }
        dividing.sort_by_key(|&c| self.dynamics.ids()[c]);
        if let Some(max) = self.config.run.max_cells {
            dividing.truncate(max.get().saturating_sub(self.cells()));
        }
        let step = self.dynamics.step_count();
        let min_p = self.config.growth.min_pressure;
        let mut changed = Vec::with_capacity(2 * dividing.len());
        for &c in &dividing {
            let mother = self.dynamics.ids()[c];
            let normal = self.division.normal(self.step_params.seed, step, mother);
            // The planes' distances from the centre: the half gap on both sides unless the
            // division is asymmetric (`division.asymmetric`).
            let a = self.division.asymmetry(self.step_params.seed, step, mother);
            let (h1, h2) = self.division.half_gaps(a);
            let d = split_off_centre(
                self.dynamics.cell_positions(c),
                self.dynamics.centres()[c],
                normal,
                h1,
                h2,
            );
            let (id1, id2) = (self.next_id, self.next_id + 1);
            self.next_id += 2;
            // The second daughter copies the mother's velocities, the first keeps them.
            let vel = self.dynamics.cell_velocities(c).map(<[f64]>::to_vec);
            self.dynamics.replace_cell_positions(
                c,
                d.first.each_ref().map(Vec::as_slice),
                id1,
                min_p,
            );
            self.parents[c] = mother;
            self.dynamics.push_nodes(
                d.second.each_ref().map(Vec::as_slice),
                vel.each_ref().map(Vec::as_slice),
                id2,
                min_p,
            );
            self.parents.push(mother);
            // The first daughter, in the mother's place, keeps her type; the second takes it
            // too unless the type says otherwise (then she is of the default type).
            let kind = self.kind_of(c);
            if kind != 0 && self.types[kind].daughters_keep_type {
                self.dynamics.set_kind(self.cells() - 1, kind as u8);
            }
            changed.push(c);
            changed.push(self.cells() - 1);
            self.events.push(DivisionEvent {
                step,
                mother,
                daughters: [id1, id2],
                normal,
            });
        }
        self.dynamics.update_centres();
        changed.sort_unstable();
        let stale = self.field.cells_changed(self.dynamics.nodes(), &changed);
        self.dynamics
            .refresh_cells(&self.field, &stale, &changed, &self.step_params);
    }

    /// Shifts every cell whose centre left a periodic axis's range by one period (whole cells).
    ///
    /// Under Lees–Edwards shear a cell moved across the x faces takes its image's place: moved
    /// by `-m L_x` along x (`m = 1` through the upper face, `-1` through the lower), by
    /// `-m offset` along y (then wrapped along y with the rest) and with `-m` times the images'
    /// velocity added to its nodes' y velocities; its stored forces are recomputed at those
    /// velocities (the medium's drag, at rest in the lab frame, changes with them; its contacts
    /// are the same images as before).
    fn wrap_periodic(&mut self) {
        let shear = self.field.shear();
        let mut sheared = Vec::new();
        for (a, axis) in self.field.domain().axes.iter().enumerate() {
            let Axis::Periodic { lo, hi } = *axis else {
                continue;
            };
            let len = hi - lo;
            for c in 0..self.dynamics.cells() {
                let v = self.dynamics.centres()[c][a];
                let (shift, m) = if v < lo {
                    (len, -1.0)
                } else if v >= hi {
                    (-len, 1.0)
                } else {
                    continue;
                };
                self.dynamics.shift_cell(c, a, shift);
                if let Some(s) = shear.filter(|_| a == 0) {
                    self.dynamics.shift_cell(c, 1, -m * s.offset);
                    self.dynamics.shift_cell_velocity(c, 1, -m * s.velocity);
                    sheared.push(c);
                }
            }
        }
        if !sheared.is_empty() {
            self.dynamics
                .refresh_cells(&self.field, &sheared, &[], &self.step_params);
        }
    }

    /// Tells the field the time of the present positions (the Lees–Edwards offset), as the
    /// integrator does at every step: for a simulation whose state was put in place.
    pub(crate) fn field_at_time(&mut self) {
        let t = self.time();
        self.field.set_time(t);
    }

    /// Nodes of the moving cells (180 per cell).
    pub fn node_count(&self) -> usize {
        self.dynamics.nodes().len()
    }

    /// The stable ids.
    pub fn ids(&self) -> &[u64] {
        self.dynamics.ids()
    }

    /// Parent id of each cell ([`NO_PARENT`] for the initial cells).
    pub fn parents(&self) -> &[u64] {
        &self.parents
    }

    /// Node positions and velocities.
    pub fn nodes(&self) -> &Nodes {
        self.dynamics.nodes()
    }

    /// Centre of mass of each cell.
    pub fn centres(&self) -> &[Vec3] {
        self.dynamics.centres()
    }

    /// Internal pressure of each cell.
    pub fn pressures(&self) -> &[f64] {
        self.dynamics.pressures()
    }

    /// The dynamic state (nodes, centres, pressures, ids, stored forces), to read.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// Stable ids of the cells ever created (the next id to assign).
    pub fn next_id(&self) -> u64 {
        self.next_id
    }
}

/// What is wrong with the node [`Simulation::find_blow_up`] finds.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum BlowUp {
    /// Its position is not finite.
    #[error("position ({}, {}, {}) is not finite", .0[0], .0[1], .0[2])]
    Position([f64; 3]),
    /// Its speed is not finite or exceeds the bound.
    #[error("speed {speed} exceeds the bound {bound}")]
    Speed {
        /// The node's speed.
        speed: f64,
        /// The bound it exceeds.
        bound: f64,
    },
}

impl Simulation {
    /// The first node whose position or velocity is not finite or whose speed exceeds
    /// `max_speed`, as (cell index, node index, what is wrong with it).
    ///
    /// Each cell is tested whole by a fold without branches; only the first cell that fails is
    /// searched node by node, with the same test.
    pub fn find_blow_up(&self, max_speed: f64) -> Option<(usize, usize, BlowUp)> {
        let n = self.dynamics.nodes();
        let max2 = max_speed * max_speed;
        let cell = (0..n.cells()).into_par_iter().find_first(|&c| {
            let r = Nodes::range(c);
            let v = [&n.x, &n.y, &n.z, &n.vx, &n.vy, &n.vz].map(|a| &a[r.clone()]);
            !cellsim_forces::simd_dispatch!(cell_is_sound, v, max2)
        })?;
        let bad = Nodes::range(cell).find(|&i| {
            !node_is_sound([n.x[i], n.y[i], n.z[i]], [n.vx[i], n.vy[i], n.vz[i]], max2)
        })?;
        let position = [n.x[bad], n.y[bad], n.z[bad]];
        let what = if !position.iter().all(|x| x.is_finite()) {
            BlowUp::Position(position)
        } else {
            let v = (n.vx[bad] * n.vx[bad] + n.vy[bad] * n.vy[bad] + n.vz[bad] * n.vz[bad]).sqrt();
            BlowUp::Speed {
                speed: v,
                bound: max_speed,
            }
        };
        Some((bad / NODES, bad % NODES, what))
    }
}

impl Simulation {
    /// Builds the simulation, returning an error (naming `[disorder]`) when the pins cannot be
    /// placed.
    ///
    /// A configuration that names a CellSim3D mesh (`mechanics.cellsim3d_mesh`) is refused here:
    /// `cellsim_io::build::new_simulation` reads that mesh, or the caller loads it and calls
    /// [`Simulation::try_with_mesh`].
    pub fn try_new(config: Config) -> Result<Simulation, crate::ConfigError> {
        config.refuse_named_mesh("configuration")?;
        Simulation::try_with_mesh(config, Arc::new(CellMesh::c180()))
    }

    /// [`Simulation::try_new`] with a given mesh (for example CellSim3D's, loaded from the
    /// directory `mechanics.cellsim3d_mesh` names).
    pub fn try_with_mesh(
        config: Config,
        mesh: Arc<CellMesh>,
    ) -> Result<Simulation, crate::ConfigError> {
        let pins = config.place_pins(&mesh, "configuration")?;
        Ok(Simulation::with_pins(config, mesh, pins))
    }

    /// The pinned cells, if the configuration has disorder.
    pub fn pins(&self) -> Option<&Arc<cellsim_disorder::PinSet>> {
        self.pins.as_ref()
    }

    /// Centres of the pinned cells (empty without disorder).
    pub fn pin_centres(&self) -> &[cellsim_mesh::Vec3] {
        self.pins.as_ref().map_or(&[], |p| p.centres())
    }
}
