//! The CellSim3D time step: velocity Verlet for conservative and random forces with explicit
//! dissipative half-kicks, generic over the force field.
//!
//! One step (CellSim3D §6.2, with `Fc`, `Fd`, `Fr` the stored conservative, dissipative and
//! random forces of the previous step):
//!
//! 1. kick and drift: `v += (dt Fc + dt Fd + sqrt(dt) Fr) / 2m`, then `x += dt v`;
//! 2. centres of mass from the new positions; the field refreshes its contact caches;
//! 3. pressure growth `P += g` while `P < P_max`;
//! 4. `Fc = Fc(x)`, `Fd' = Fd(x, v_half)`, `Fr` = a fresh draw;
//! 5. conservative kick `v += (dt Fc + sqrt(dt) Fr) / 2m`;
//! 6. dissipative kick `v += dt Fd' / 2m`;
//! 7. `Fd = Fd(x, v)` stored for the next step.
//!
//! Random forces come from a [`NoiseSource`]: by default [`CounterNoise`], CellSim3D's Gaussian
//! force drawn from [`cellsim_random::node_noise`], keyed by (seed, step, stable cell id, node).
//! All loops are partitioned by cell, so a step is bit-for-bit identical on any number of
//! threads.
//!
//! ```
//! use cellsim_forces::{CellSim3dField, Domain, ForceParams};
//! use cellsim_integrator::{Dynamics, Noise, StepParams};
//! use cellsim_mesh::CellMesh;
//! use std::sync::Arc;
//!
//! let mesh = Arc::new(CellMesh::c180());
//! let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), Domain::open());
//! let mut d = Dynamics::new();
//! d.push_cell(&mesh, [0.0; 3], 1.0, 0, 50.0);
//! let params = StepParams { noise: Noise::None, ..StepParams::default() };
//! d.initialise(&mut field, &params);
//! for _ in 0..100 {
//!     d.step(&mut field, &params);
//! }
//! // The pressure inflates the cell.
//! let r = cellsim_mesh::geometry::mean_radius(&d.nodes().x, &d.nodes().y, &d.nodes().z);
//! assert!(r > cellsim_mesh::REST_RADIUS);
//! ```

use cellsim_forces::{CellForces, ForceBuffer, ForceField, Nodes, ParamError, simd_dispatch};
use cellsim_mesh::{CellMesh, NODES, Vec3};
use rayon::prelude::*;

/// The random force on the nodes of one cell at one step: a pure function of (step, the cell's
/// stable id), so that it does not depend on the order cells are visited in or on the threads.
pub trait NoiseSource: Send + Sync {
    /// True when every force is zero (the integrator then zeroes the buffers itself).
    fn is_silent(&self) -> bool;
    /// Writes the random force on each node of the cell with stable id `cell_id` at `step`
    /// (one slice per component, one entry per node), in single precision: the integrator
    /// holds the random forces as `f32` (the precision of CellSim3D's `curand_normal` and of
    /// [`CounterNoise`]'s draws) and widens them exactly in the kicks.
    fn fill(&self, step: u64, cell_id: u64, fx: &mut [f32], fy: &mut [f32], fz: &mut [f32]);
}

/// CellSim3D's random force, `sigma N(0,1)` per component, from the counter-based stream of
/// `seed` ([`cellsim_random::node_noise`]), computed with AVX2 where the processor has it (the
/// same bits either way).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CounterNoise {
    /// Standard deviation of each component (0: no noise).
    pub sigma: f64,
    /// Master seed.
    pub seed: u64,
}

impl CounterNoise {
    /// The noise a [`StepParams`] describes.
    pub fn of(params: &StepParams) -> CounterNoise {
        CounterNoise {
            sigma: params.noise.sigma(),
            seed: params.seed,
        }
    }
}

impl NoiseSource for CounterNoise {
    fn is_silent(&self) -> bool {
        self.sigma == 0.0
    }

    fn fill(&self, step: u64, cell_id: u64, fx: &mut [f32], fy: &mut [f32], fz: &mut [f32]) {
        simd_dispatch!(
            cellsim_random::node_noise,
            self.seed,
            step,
            cell_id,
            self.sigma,
            fx,
            fy,
            fz
        )
    }
}

/// The random force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Noise {
    /// No random force.
    None,
    /// CellSim3D's noise: `sigma N(0,1)` per component, per node, per step (its
    /// `rand_scale_factor`), entering the velocity as `sqrt(dt) F / m`.
    Gaussian {
        /// Standard deviation of each component (force units times sqrt(time)).
        sigma: f64,
    },
    /// A Langevin thermostat consistent with the medium drag: the same form with
    /// `sigma = sqrt(2 gamma_m k_B T)`, so that isolated nodes equilibrate at `k_B T`.
    Thermal {
        /// k_B T in simulation energy units.
        temperature: f64,
        /// The medium drag gamma_m the noise balances.
        drag: f64,
    },
}

impl Noise {
    /// The standard deviation per component (0 without noise).
    pub fn sigma(&self) -> f64 {
        match *self {
            Noise::None => 0.0,
            Noise::Gaussian { sigma } => sigma,
            Noise::Thermal { temperature, drag } => (2.0 * drag * temperature).sqrt(),
        }
    }
}

/// Time-step parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepParams {
    /// Time step dt. Paper: 1e-4.
    pub dt: f64,
    /// Node mass m. Paper: 0.04.
    pub mass: f64,
    /// Pressure increment per step. Paper: 0.002.
    pub pressure_growth: f64,
    /// Pressure cap (growth stops once P >= this). Paper: 65.
    pub pressure_max: f64,
    /// The random force.
    pub noise: Noise,
    /// Master seed of every random stream.
    pub seed: u64,
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams {
            dt: 1e-4,
            mass: 0.04,
            pressure_growth: 0.002,
            pressure_max: 65.0,
            noise: Noise::Gaussian { sigma: 0.1 },
            seed: 1,
        }
    }
}

impl StepParams {
    /// Checks every parameter: dt and the mass finite and greater than 0; the pressure's
    /// increment and cap, and the noise's sigma, temperature and drag, finite and at least 0.
    /// (The stability of dt against the stiffnesses is the configuration's check, which knows
    /// both.)
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::require_positive(&[("dt", self.dt), ("mass", self.mass)])?;
        let mut non_negative = vec![
            ("pressure_growth", self.pressure_growth),
            ("pressure_max", self.pressure_max),
        ];
        match self.noise {
            Noise::None => {}
            Noise::Gaussian { sigma } => non_negative.push(("noise.sigma", sigma)),
            Noise::Thermal { temperature, drag } => {
                non_negative.push(("noise.temperature", temperature));
                non_negative.push(("noise.drag", drag));
            }
        }
        ParamError::require_non_negative(&non_negative)?;
        Ok(())
    }
}

/// The dynamic state of all cells: nodes, per-cell centres, pressures and stable ids, and the
/// stored forces of the last evaluation. Read through its accessors; changed only by the
/// integrator's own steps and by the cell operations below (append, replace, shift, refresh),
/// so that the stored forces always belong to the positions they were computed at.
#[derive(Clone, Debug, Default)]
pub struct Dynamics {
    nodes: Nodes,
    centres: Vec<Vec3>,
    pressures: Vec<f64>,
    ids: Vec<u64>,
    conservative: ForceBuffer,
    dissipative: ForceBuffer,
    random: ForceBuffer<f32>,
    step: u64,
    /// Per cell: a bound on how far any of its nodes has moved since
    /// [`Dynamics::clear_moved`] (infinite: unknown). Not part of the state: it only lets a
    /// caller skip work whose outcome it decides (the division trigger).
    moved: Vec<f64>,
    /// Whether the steps bound the displacements in `moved` (off: they leave it infinite).
    track_moved: bool,
}

/// Every array of a [`Dynamics`], owned: what [`Dynamics::from_parts`] takes to continue a
/// saved state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DynamicsParts {
    /// Node positions and velocities.
    pub nodes: Nodes,
    /// Centre of mass of each cell, as stored (not recomputed: bit-exact).
    pub centres: Vec<Vec3>,
    /// Internal pressure of each cell.
    pub pressures: Vec<f64>,
    /// Stable id of each cell (keys its random numbers).
    pub ids: Vec<u64>,
    /// Stored conservative (and driving) forces.
    pub conservative: ForceBuffer,
    /// Stored dissipative forces.
    pub dissipative: ForceBuffer,
    /// Stored random forces (held in single precision by [`Dynamics`]: values given here are
    /// rounded to the nearest `f32`, and [`Dynamics::parts`] gives them widened, exactly).
    pub random: ForceBuffer,
    /// Steps taken so far.
    pub step: u64,
}

/// [`DynamicsParts`] whose arrays do not describe one set of cells.
#[derive(Clone, Debug, PartialEq)]
pub struct PartsError(String);

impl std::fmt::Display for PartsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PartsError {}

impl Dynamics {
    /// An empty state.
    pub fn new() -> Dynamics {
        Dynamics::default()
    }

    /// A state from its arrays, as [`Dynamics::parts`] gave them; refused when their lengths
    /// do not agree (one centre, pressure and id per cell, [`NODES`] entries per cell in every
    /// node and force array).
    pub fn from_parts(p: DynamicsParts) -> Result<Dynamics, PartsError> {
        let cells = p.ids.len();
        let n = cells * NODES;
        let nodes = [
            &p.nodes.x,
            &p.nodes.y,
            &p.nodes.z,
            &p.nodes.vx,
            &p.nodes.vy,
            &p.nodes.vz,
        ];
        let forces = [&p.conservative, &p.dissipative, &p.random]
            .into_iter()
            .flat_map(|b| [&b.fx, &b.fy, &b.fz]);
        if !nodes.into_iter().chain(forces).all(|v| v.len() == n)
            || p.centres.len() != cells
            || p.pressures.len() != cells
        {
            return Err(PartsError(format!(
                "the arrays do not describe {cells} cells of {NODES} nodes"
            )));
        }
        Ok(Dynamics {
            nodes: p.nodes,
            centres: p.centres,
            pressures: p.pressures,
            ids: p.ids,
            conservative: p.conservative,
            dissipative: p.dissipative,
            random: p.random.map(|v| v as f32),
            step: p.step,
            moved: vec![f64::INFINITY; cells],
            track_moved: false,
        })
    }

    /// A copy of every array (the inverse of [`Dynamics::from_parts`]).
    pub fn parts(&self) -> DynamicsParts {
        DynamicsParts {
            nodes: self.nodes.clone(),
            centres: self.centres.clone(),
            pressures: self.pressures.clone(),
            ids: self.ids.clone(),
            conservative: self.conservative.clone(),
            dissipative: self.dissipative.clone(),
            random: self.random.map(f64::from),
            step: self.step,
        }
    }

    /// Node positions and velocities.
    pub fn nodes(&self) -> &Nodes {
        &self.nodes
    }

    /// Centre of mass of each cell.
    pub fn centres(&self) -> &[Vec3] {
        &self.centres
    }

    /// Internal pressure of each cell.
    pub fn pressures(&self) -> &[f64] {
        &self.pressures
    }

    /// Stable id of each cell (keys its random numbers).
    pub fn ids(&self) -> &[u64] {
        &self.ids
    }

    /// The stored forces of the last evaluation: conservative (and driving), dissipative.
    pub fn stored_forces(&self) -> [&ForceBuffer; 2] {
        [&self.conservative, &self.dissipative]
    }

    /// The stored random forces of the last step, in single precision.
    pub fn random_forces(&self) -> &ForceBuffer<f32> {
        &self.random
    }

    /// Steps taken so far.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Moves cell `c` rigidly by `shift` along axis `axis` (0, 1, 2), its stored centre with
    /// it: a periodic wrap, which changes no force.
    pub fn shift_cell(&mut self, c: usize, axis: usize, shift: f64) {
        let coords = match axis {
            0 => &mut self.nodes.x,
            1 => &mut self.nodes.y,
            _ => &mut self.nodes.z,
        };
        let mut largest = 0.0f64;
        for v in &mut coords[Nodes::range(c)] {
            *v += shift;
            largest = largest.max(v.abs());
        }
        self.centres[c][axis] += shift;
        // A rigid shift changes no volume; only the roundings of the new coordinates move the
        // nodes relative to each other, by at most an ulp of each.
        self.moved[c] += 2.0 * f64::EPSILON * (largest + shift.abs());
    }

    /// Puts the cells in the order `order`: cell `k` afterwards is cell `order[k]` before, with
    /// its nodes, stored forces, centre, pressure, id and displacement bound. No value changes;
    /// a force field that names nodes by index must be told (for [`cellsim_forces::CellSim3dField`],
    /// `cells_reordered`). The next evaluation sums each node's contacts in the partners' new
    /// order, so results differ at rounding from the next step on.
    ///
    /// # Panics
    /// When `order` is not a permutation of `0..self.cells()`.
    pub fn permute_cells(&mut self, order: &[usize]) {
        let mut seen = vec![false; self.cells()];
        assert!(
            order.len() == seen.len()
                && order
                    .iter()
                    .all(|&c| c < seen.len() && !std::mem::replace(&mut seen[c], true)),
            "the order is not a permutation of the {} cells",
            seen.len()
        );
        self.nodes.permute_cells(order);
        self.conservative.permute_cells(order);
        self.dissipative.permute_cells(order);
        self.random.permute_cells(order);
        cellsim_forces::permute_blocks(&mut self.centres, order, 1);
        cellsim_forces::permute_blocks(&mut self.pressures, order, 1);
        cellsim_forces::permute_blocks(&mut self.ids, order, 1);
        cellsim_forces::permute_blocks(&mut self.moved, order, 1);
    }

    /// A bound on how far any node of cell `c` has moved since [`Dynamics::clear_moved`] was
    /// last called for it, by the steps' drifts and by rigid shifts (up to their roundings); a
    /// cell appended, replaced or restored since has an infinite bound.
    pub fn moved(&self, c: usize) -> f64 {
        self.moved[c]
    }

    /// Starts the bound of [`Dynamics::moved`] afresh for cell `c` (at zero).
    pub fn clear_moved(&mut self, c: usize) {
        self.moved[c] = 0.0;
    }

    /// Whether the steps are to bound the displacements [`Dynamics::moved`] reports (off by
    /// default and after [`Dynamics::from_parts`]: the bound costs a pass over the velocities
    /// and positions, and stays infinite while off). It changes no result.
    pub fn set_track_moved(&mut self, on: bool) {
        self.track_moved = on;
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.ids.len()
    }

    /// Appends a cell at rest with the rest shape scaled by `scale` about `centre`.
    pub fn push_cell(&mut self, mesh: &CellMesh, centre: Vec3, scale: f64, id: u64, pressure: f64) {
        self.nodes.push_cell(mesh, centre, scale);
        self.centres.push(centre);
        self.register_cell(id, pressure);
    }

    /// Records a cell's pressure and id and gives its nodes zero stored forces.
    /// Reserves room for exactly `cells` more cells in every per-node and per-cell array (a
    /// colony created at once then holds no slack; growth afterwards adds a sixteenth at a
    /// time, [`cellsim_forces::reserve_len`]).
    pub fn reserve_cells(&mut self, cells: usize) {
        let n = cells * NODES;
        let nodes = &mut self.nodes;
        for v in [
            &mut nodes.x,
            &mut nodes.y,
            &mut nodes.z,
            &mut nodes.vx,
            &mut nodes.vy,
            &mut nodes.vz,
        ] {
            v.reserve_exact(n);
        }
        for b in [&mut self.conservative, &mut self.dissipative] {
            for v in [&mut b.fx, &mut b.fy, &mut b.fz] {
                v.reserve_exact(n);
            }
        }
        let r = &mut self.random;
        for v in [&mut r.fx, &mut r.fy, &mut r.fz] {
            v.reserve_exact(n);
        }
        self.centres.reserve_exact(cells);
        self.pressures.reserve_exact(cells);
        self.ids.reserve_exact(cells);
        self.moved.reserve_exact(cells);
    }

    fn register_cell(&mut self, id: u64, pressure: f64) {
        self.pressures.push(pressure);
        self.ids.push(id);
        self.moved.push(f64::INFINITY);
        let n = self.nodes.len();
        self.conservative.resize(n);
        self.dissipative.resize(n);
        self.random.resize(n);
    }

    /// Appends a cell with given node positions and velocities (180 each, structure of arrays).
    pub fn push_nodes(&mut self, pos: [&[f64]; 3], vel: [&[f64]; 3], id: u64, pressure: f64) {
        self.nodes.reserve_len(self.nodes.len() + pos[0].len());
        self.nodes.x.extend_from_slice(pos[0]);
        self.nodes.y.extend_from_slice(pos[1]);
        self.nodes.z.extend_from_slice(pos[2]);
        self.nodes.vx.extend_from_slice(vel[0]);
        self.nodes.vy.extend_from_slice(vel[1]);
        self.nodes.vz.extend_from_slice(vel[2]);
        self.centres.push(cellsim_mesh::geometry::centre_of_mass(
            pos[0], pos[1], pos[2],
        ));
        self.register_cell(id, pressure);
    }

    /// The node positions of cell `c` (`[x, y, z]`, one entry per node).
    pub fn cell_positions(&self, c: usize) -> [&[f64]; 3] {
        let r = Nodes::range(c);
        let n = &self.nodes;
        [&n.x[r.clone()], &n.y[r.clone()], &n.z[r]]
    }

    /// The node velocities of cell `c`.
    pub fn cell_velocities(&self, c: usize) -> [&[f64]; 3] {
        let r = Nodes::range(c);
        let n = &self.nodes;
        [&n.vx[r.clone()], &n.vy[r.clone()], &n.vz[r]]
    }

    /// Moves the nodes of cell `c` to `pos` (velocities kept) and gives the cell a new stable
    /// id and pressure (the first daughter of a division takes its mother's slot). Its centre
    /// is recomputed by [`Dynamics::update_centres`].
    pub fn replace_cell_positions(&mut self, c: usize, pos: [&[f64]; 3], id: u64, pressure: f64) {
        let r = Nodes::range(c);
        let n = &mut self.nodes;
        n.x[r.clone()].copy_from_slice(pos[0]);
        n.y[r.clone()].copy_from_slice(pos[1]);
        n.z[r].copy_from_slice(pos[2]);
        self.ids[c] = id;
        self.pressures[c] = pressure;
        self.moved[c] = f64::INFINITY;
    }

    /// After cells were replaced or appended: recomputes the stored conservative and
    /// dissipative forces of the cells `stale` (those the field's contacts say depend on the
    /// change) and draws the random force of the cells `new` for the current step.
    pub fn refresh_cells<F: ForceField>(
        &mut self,
        field: &F,
        stale: &[usize],
        new: &[usize],
        params: &StepParams,
    ) {
        field.refresh_cells(
            stale,
            &self.nodes,
            &self.centres,
            &self.pressures,
            &mut self.conservative,
            &mut self.dissipative,
        );
        self.draw_noise(new, params);
    }

    /// Recomputes every cell's centre of mass.
    pub fn update_centres(&mut self) {
        let nodes = &self.nodes;
        self.centres = (0..nodes.cells())
            .into_par_iter()
            .map(|c| {
                let r = Nodes::range(c);
                cellsim_mesh::geometry::centre_of_mass(
                    &nodes.x[r.clone()],
                    &nodes.y[r.clone()],
                    &nodes.z[r],
                )
            })
            .collect();
    }

    /// Initial evaluation (CellSim3D §6.1): centres, contact caches, `Fc(x0)`, `Fd(x0, v0)`, and
    /// `Fr = 0`.
    pub fn initialise<F: ForceField>(&mut self, field: &mut F, _params: &StepParams) {
        self.update_centres();
        field.prepare(&self.nodes, &self.centres);
        field.conservative(
            &self.nodes,
            &self.centres,
            &self.pressures,
            &mut self.conservative,
        );
        field.dissipative(&self.nodes, &self.centres, &mut self.dissipative);
        self.random.reset(self.nodes.len());
    }

    /// Draws the random force of the cells `cells` for the current step into the stored buffer,
    /// from the noise `params` describe.
    pub fn draw_noise(&mut self, cells: &[usize], params: &StepParams) {
        self.draw_noise_from(cells, &CounterNoise::of(params));
    }

    /// Draws the random force of the cells `cells` for the current step from `noise`.
    pub fn draw_noise_from<N: NoiseSource>(&mut self, cells: &[usize], noise: &N) {
        for &c in cells {
            let r = Nodes::range(c);
            let (fx, fy, fz) = (
                &mut self.random.fx[r.clone()],
                &mut self.random.fy[r.clone()],
                &mut self.random.fz[r],
            );
            if noise.is_silent() {
                fx.fill(0.0);
                fy.fill(0.0);
                fz.fill(0.0);
            } else {
                noise.fill(self.step, self.ids[c], fx, fy, fz);
            }
        }
    }

    /// Advances one time step with the noise `params` describe ([`CounterNoise`]).
    pub fn step<F: ForceField>(&mut self, field: &mut F, params: &StepParams) {
        self.step_with(field, params, &CounterNoise::of(params));
    }

    /// Advances one time step with the random forces of `noise`.
    pub fn step_with<F: ForceField, N: NoiseSource>(
        &mut self,
        field: &mut F,
        params: &StepParams,
        noise: &N,
    ) {
        // The step's parallel loops are started from a thread of the pool: called from outside
        // it, each loop would hand its work to the pool and put the caller to sleep until done,
        // some ten round trips per step (a tenth of the time of a 100-cell step).
        rayon::scope(|_| self.step_in_pool(field, params, noise));
    }

    fn step_in_pool<F: ForceField, N: NoiseSource>(
        &mut self,
        field: &mut F,
        params: &StepParams,
        noise: &N,
    ) {
        let dt = params.dt;
        let half = 0.5 / params.mass;
        let sdt = dt.sqrt();
        self.step += 1;
        // 1. Kick with stored forces, drift, and the new centre of mass of each cell and its
        //    motion in the field's measure of staleness while its positions are in cache.
        let motions = {
            let (fc, fd, fr) = (&self.conservative, &self.dissipative, &self.random);
            let track = self.track_moved;
            let field = &*field;
            let n = &mut self.nodes;
            let moved = per_cell_mut(
                [
                    &mut n.x, &mut n.y, &mut n.z, &mut n.vx, &mut n.vy, &mut n.vz,
                ],
                |c, [x, y, z, vx, vy, vz]| {
                    let r = Nodes::range(c);
                    let mut largest = [[0.0; 2]; 3];
                    for (k, (x, v)) in [(&mut *x, vx), (&mut *y, vy), (&mut *z, vz)]
                        .into_iter()
                        .enumerate()
                    {
                        let f = [axis(fc, k), axis(fd, k)].map(|f| &f[r.clone()]);
                        let fr = &axis(fr, k)[r.clone()];
                        simd_dispatch!(kick_drift, x, v, f[0], f[1], fr, dt, sdt, half);
                        if track {
                            largest[k] = simd_dispatch!(largest_magnitudes, v, x);
                        }
                    }
                    let moved = if track {
                        drift_bound(largest, dt)
                    } else {
                        f64::INFINITY
                    };
                    let motion = field.cell_motion(c, [x, y, z]);
                    let centre = cellsim_mesh::geometry::centre_of_mass(x, y, z);
                    (centre, moved, motion)
                },
            );
            self.centres.clear();
            let mut motions = Vec::with_capacity(moved.len());
            for (m, (centre, d, motion)) in self.moved.iter_mut().zip(moved) {
                self.centres.push(centre);
                *m += d;
                motions.extend(motion);
            }
            motions
        };
        // 2. Pressure growth.
        for p in &mut self.pressures {
            if *p < params.pressure_max {
                *p += params.pressure_growth;
            }
        }
        // 3. Contact caches and the forces at x_{n+1}: conservative, and dissipative with v_half
        //    (into the dissipative buffer, whose Fd(x_n, v_n) the kick of 1. has consumed).
        //    (`motions` is empty where the field takes none, and then gives none.)
        field.prepare_and_forces_with_motions(
            &motions,
            &self.nodes,
            &self.centres,
            &self.pressures,
            &mut self.conservative,
            &mut self.dissipative,
        );
        // 4. Per cell: fresh noise (while the kick needs it in cache), the conservative +
        //    random kick, then the dissipative kick with Fd(x, v_half); where the field allows,
        //    also the part of Fd(x, v_{n+1}) that needs only the cell's own new velocities.
        let split = field.splits_dissipative();
        {
            let silent = noise.is_silent();
            let (step, ids) = (self.step, &self.ids);
            let fc = &self.conservative;
            let (r, fd) = (&mut self.random, &mut self.dissipative);
            r.resize(self.nodes.len());
            let n = &mut self.nodes;
            let field = &*field;
            per_cell_mut2(
                [
                    &mut n.vx, &mut n.vy, &mut n.vz, &mut fd.fx, &mut fd.fy, &mut fd.fz,
                ],
                [&mut r.fx, &mut r.fy, &mut r.fz],
                |c, [vx, vy, vz, dx, dy, dz], [rx, ry, rz]| {
                    if silent {
                        for v in [&mut *rx, &mut *ry, &mut *rz] {
                            v.fill(0.0);
                        }
                    } else {
                        noise.fill(step, ids[c], rx, ry, rz);
                    }
                    let r = Nodes::range(c);
                    for (k, (v, (fr, fd))) in
                        [(&mut *vx, (rx, &*dx)), (vy, (ry, dy)), (vz, (rz, dz))]
                            .into_iter()
                            .enumerate()
                    {
                        let fc = &axis(fc, k)[r.clone()];
                        simd_dispatch!(kick, v, fc, fd, fr, dt, sdt, half);
                    }
                    if split {
                        let f = &mut CellForces {
                            fx: dx,
                            fy: dy,
                            fz: dz,
                        };
                        field.own_dissipative(c, [vx, vy, vz], f);
                    }
                },
            );
        }
        // 5. Dissipative forces with v_{n+1} (the rest of them where 4. computed a part).
        if split {
            field.add_pair_dissipative(&self.nodes, &self.centres, &mut self.dissipative);
        } else {
            field.dissipative(&self.nodes, &self.centres, &mut self.dissipative);
        }
    }

    /// Bytes held by the state (positions, velocities, the three stored forces, per-cell data).
    pub fn heap_bytes(&self) -> usize {
        8 * (self.nodes.x.capacity() * 6
            + self.conservative.fx.capacity() * 3
            + self.dissipative.fx.capacity() * 3)
            + 4 * self.random.fx.capacity() * 3
            + self.centres.capacity() * 24
            + self.pressures.capacity() * 8
            + self.ids.capacity() * 8
    }
}

/// Component `k` (0 = x, 1 = y, 2 = z) of a force buffer.
#[inline(always)]
fn axis<T>(f: &ForceBuffer<T>, k: usize) -> &[T] {
    match k {
        0 => &f.fx,
        1 => &f.fy,
        _ => &f.fz,
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kick_drift(
    x: &mut [f64],
    v: &mut [f64],
    fc: &[f64],
    fd: &[f64],
    fr: &[f32],
    dt: f64,
    sdt: f64,
    half: f64,
) {
    for i in 0..x.len() {
        let fr = f64::from(fr[i]);
        v[i] = half.mul_add(sdt.mul_add(fr, dt.mul_add(fd[i], dt * fc[i])), v[i]);
        x[i] = dt.mul_add(v[i], x[i]);
    }
}

/// The largest `|v_i|` and `|x_i|`. The magnitudes are compared as integers (the bits of
/// non-negative floats order as their values), so that the loop vectorises; a NaN counts as
/// larger than every number.
#[inline(always)]
fn largest_magnitudes(v: &[f64], x: &[f64]) -> [f64; 2] {
    const MAGNITUDE: u64 = !(1 << 63);
    let (mut lv, mut lx) = (0i64, 0i64);
    for (v, x) in v.iter().zip(x) {
        lv = lv.max((v.to_bits() & MAGNITUDE) as i64);
        lx = lx.max((x.to_bits() & MAGNITUDE) as i64);
    }
    [f64::from_bits(lv as u64), f64::from_bits(lx as u64)]
}

/// A bound on the displacement of any node in one drift `x' = x + dt v` (fused, one rounding),
/// from each axis's largest `|v|` and `|x'|`: per axis `|x' - x| <= |dt| |v| + ulp(x')`, and
/// the length of the displacement at most the root of the three squares (rounded up).
fn drift_bound(largest: [[f64; 2]; 3], dt: f64) -> f64 {
    let axes = largest.map(|[v, x]| dt.abs() * v + 2.0 * f64::EPSILON * x);
    let squares = axes[0] * axes[0] + axes[1] * axes[1] + axes[2] * axes[2];
    squares.sqrt() * (1.0 + 4.0 * f64::EPSILON)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kick(v: &mut [f64], fc: &[f64], fd: &[f64], fr: &[f32], dt: f64, sdt: f64, half: f64) {
    for i in 0..v.len() {
        v[i] = half.mul_add(sdt.mul_add(f64::from(fr[i]), dt * fc[i]), v[i]);
        v[i] = (dt * fd[i]).mul_add(half, v[i]);
    }
}

/// Runs `f` on every cell's slices of `N` per-node arrays (all of the same length) and collects
/// its results in cell order.
fn per_cell_mut<const N: usize, T: Send>(
    arrays: [&mut Vec<f64>; N],
    f: impl Fn(usize, [&mut [f64]; N]) -> T + Sync,
) -> Vec<T> {
    per_cell_mut2(arrays, [], |c, a, []| f(c, a))
}

/// One cell's slices of `N` arrays of `f64` and `M` of `f32`.
type CellSlices<'a, const N: usize, const M: usize> = ([&'a mut [f64]; N], [&'a mut [f32]; M]);

/// [`per_cell_mut`] over `N` arrays of `f64` and `M` of `f32` (all of the same length).
fn per_cell_mut2<const N: usize, const M: usize, T: Send>(
    arrays: [&mut Vec<f64>; N],
    singles: [&mut Vec<f32>; M],
    f: impl Fn(usize, [&mut [f64]; N], [&mut [f32]; M]) -> T + Sync,
) -> Vec<T> {
    let cells = arrays[0].len() / NODES;
    debug_assert!(arrays.iter().all(|a| a.len() == cells * NODES));
    debug_assert!(singles.iter().all(|a| a.len() == cells * NODES));
    let mut chunks = arrays.map(|a| a.chunks_exact_mut(NODES));
    let mut single_chunks = singles.map(|a| a.chunks_exact_mut(NODES));
    let slices: Vec<CellSlices<'_, N, M>> = (0..cells)
        .map(|_| {
            (
                std::array::from_fn(|k| chunks[k].next().unwrap_or_default()),
                std::array::from_fn(|k| single_chunks[k].next().unwrap_or_default()),
            )
        })
        .collect();
    slices
        .into_par_iter()
        .enumerate()
        .map(|(k, (s, t))| f(k, s, t))
        .collect()
}
