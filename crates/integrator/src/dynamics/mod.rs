//! [`Dynamics`], the state the step advances, read through accessors and changed only by the
//! step ([`Dynamics::step`], in `step.rs`) and the cell operations here; [`DynamicsParts`], its arrays owned, for a
//! saved state.

mod frame;
mod step;

use cellsim_forces::{ForceBuffer, ForceField, Nodes};
use cellsim_mesh::{CellMesh, NODES, Vec3};
use rayon::prelude::*;

use crate::noise::{CounterNoise, NoiseSource};
use crate::params::StepParams;

/// The dynamic state of all cells: nodes, per-cell centres, pressures, stable ids and whether
/// each is dying, and the stored forces of the last evaluation. Read through its accessors;
/// changed only by the integrator's own steps and by the cell operations below (append,
/// replace, shift, permute, remove, refresh), so that the stored forces always belong to the
/// positions they were computed at.
#[derive(Clone, Debug, Default)]
pub struct Dynamics {
    nodes: Nodes,
    centres: Vec<Vec3>,
    pressures: Vec<f64>,
    ids: Vec<u64>,
    /// Per cell: whether it is dying (its pressure falls by [`StepParams::squeeze_rate`] every
    /// step instead of growing).
    dying: Vec<bool>,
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
    /// The pressure rates of cell types 1, 2, ... (type 0's are the step parameters'); empty
    /// for a colony of one type. Not part of the state: the configuration's.
    type_rates: Vec<PressureRates>,
}

/// How the pressure of a cell type other than type 0 changes each step
/// ([`Dynamics::set_type_rates`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PressureRates {
    /// Increment per step of a growing cell (below the pressure cap).
    pub growth: f64,
    /// Decrement per step of a dying cell.
    pub squeeze: f64,
    /// From this step on, the type's cells have pressure 0 every step (CellSim3D's soft cells
    /// after `phase_count`); `u64::MAX` for never.
    pub zero_from_step: u64,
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
    /// Whether each cell is dying ([`Dynamics::set_dying`]); empty for no dying cell.
    pub dying: Vec<bool>,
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
    /// do not agree (one centre, pressure and id per cell, one dying flag per cell or none,
    /// [`NODES`] entries per cell in every node and force array).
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
        let kinds_fit = p.nodes.kinds.is_empty() || p.nodes.kinds.len() == cells;
        let forces = [&p.conservative, &p.dissipative, &p.random]
            .into_iter()
            .flat_map(|b| [&b.fx, &b.fy, &b.fz]);
        if !nodes.into_iter().chain(forces).all(|v| v.len() == n)
            || p.centres.len() != cells
            || p.pressures.len() != cells
            || !(p.dying.is_empty() || p.dying.len() == cells)
            || !kinds_fit
        {
            return Err(PartsError(format!(
                "the arrays do not describe {cells} cells of {NODES} nodes"
            )));
        }
        let dying = if p.dying.is_empty() {
            vec![false; cells]
        } else {
            p.dying
        };
        Ok(Dynamics {
            nodes: p.nodes,
            centres: p.centres,
            pressures: p.pressures,
            ids: p.ids,
            dying,
            conservative: p.conservative,
            dissipative: p.dissipative,
            random: p.random.map(|v| v as f32),
            step: p.step,
            moved: vec![f64::INFINITY; cells],
            track_moved: false,
            type_rates: Vec::new(),
        })
    }

    /// A copy of every array (the inverse of [`Dynamics::from_parts`]; `dying` is empty when no
    /// cell is dying).
    pub fn parts(&self) -> DynamicsParts {
        DynamicsParts {
            nodes: self.nodes.clone(),
            centres: self.centres.clone(),
            pressures: self.pressures.clone(),
            ids: self.ids.clone(),
            dying: if self.dying.contains(&true) {
                self.dying.clone()
            } else {
                Vec::new()
            },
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

    /// Whether each cell is dying (see [`Dynamics::set_dying`]).
    pub fn dying(&self) -> &[bool] {
        &self.dying
    }

    /// Marks cell `c` as dying: from the next step on its pressure falls by
    /// [`StepParams::squeeze_rate`] every step, below 0 if it lasts (CellSim3D's negative
    /// growth rate), instead of growing towards the cap. Its stored forces stay those of its
    /// present pressure.
    pub fn set_dying(&mut self, c: usize) {
        self.dying[c] = true;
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

    /// Adds `dv` to the velocity along `axis` of every node of cell `c` (a cell moved to the
    /// other side of a sheared face takes the velocity of its image there). The stored forces
    /// are left as they are: recompute those that depend on the velocities
    /// ([`Dynamics::refresh_cells`]).
    pub fn shift_cell_velocity(&mut self, c: usize, axis: usize, dv: f64) {
        let v = match axis {
            0 => &mut self.nodes.vx,
            1 => &mut self.nodes.vy,
            _ => &mut self.nodes.vz,
        };
        for v in &mut v[Nodes::range(c)] {
            *v += dv;
        }
    }

    /// Puts the cells in the order `order`: cell `k` afterwards is cell `order[k]` before, with
    /// its nodes, stored forces, centre, pressure, id, dying flag and displacement bound. No value changes;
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
        cellsim_forces::permute_blocks(&mut self.dying, order, 1);
        cellsim_forces::permute_blocks(&mut self.moved, order, 1);
    }

    /// Removes the cells `dead` (indices, in any order, each at most once), with every per-node
    /// and per-cell array of theirs; the other cells keep their relative order (cell `k`
    /// afterwards is the `k`-th survivor), their values and their stored forces, which a force
    /// field must be told of: the survivors that were in contact with a removed cell need their
    /// forces recomputed ([`Dynamics::refresh_cells`]), and a field that names nodes by index
    /// must drop those names (for [`cellsim_forces::CellSim3dField`], `cells_removed`). Returns
    /// the new index of every old cell (`None` for a removed one).
    ///
    /// # Panics
    /// When an index is out of range or repeated.
    pub fn remove_cells(&mut self, dead: &[usize]) -> Vec<Option<usize>> {
        let cells = self.cells();
        let mut keep = vec![true; cells];
        for &c in dead {
            assert!(
                c < cells && std::mem::replace(&mut keep[c], false),
                "cell {c} to remove is out of the {cells} cells or named twice"
            );
        }
        let mut new_index = Vec::with_capacity(cells);
        let mut next = 0;
        for &k in &keep {
            new_index.push(k.then(|| {
                next += 1;
                next - 1
            }));
        }
        let n = &mut self.nodes;
        for v in [
            &mut n.x, &mut n.y, &mut n.z, &mut n.vx, &mut n.vy, &mut n.vz,
        ] {
            retain_blocks(v, &keep, NODES);
        }
        for b in [&mut self.conservative, &mut self.dissipative] {
            for v in [&mut b.fx, &mut b.fy, &mut b.fz] {
                retain_blocks(v, &keep, NODES);
            }
        }
        let r = &mut self.random;
        for v in [&mut r.fx, &mut r.fy, &mut r.fz] {
            retain_blocks(v, &keep, NODES);
        }
        retain_blocks(&mut self.centres, &keep, 1);
        retain_blocks(&mut self.pressures, &keep, 1);
        retain_blocks(&mut self.ids, &keep, 1);
        retain_blocks(&mut self.dying, &keep, 1);
        retain_blocks(&mut self.moved, &keep, 1);
        if !self.nodes.kinds.is_empty() {
            retain_blocks(&mut self.nodes.kinds, &keep, 1);
        }
        new_index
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

    /// Sets the type of cell `c` ([`Nodes::set_kind`]): the force field reads it from the
    /// nodes, and the pressure update takes the type's rates ([`Dynamics::set_type_rates`]).
    pub fn set_kind(&mut self, c: usize, kind: u8) {
        self.nodes.set_kind(c, kind);
    }

    /// The pressure rates of cell types 1, 2, ... (`rates[0]` is type 1's); type 0 keeps the
    /// step parameters'. Every cell's type must have rates (or be 0).
    pub fn set_type_rates(&mut self, rates: Vec<PressureRates>) {
        self.type_rates = rates;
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

    /// Reserves room for exactly `cells` more cells in every per-node and per-cell array (a
    /// colony created at once then holds no slack; growth afterwards adds a sixteenth at a
    /// time, as [`Nodes::reserve_len`] does).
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
        self.dying.reserve_exact(cells);
        self.moved.reserve_exact(cells);
    }

    /// Records a cell's pressure and id (not dying) and gives its nodes zero stored forces.
    fn register_cell(&mut self, id: u64, pressure: f64) {
        self.pressures.push(pressure);
        self.ids.push(id);
        self.dying.push(false);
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
        self.nodes.note_new_cell(0);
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
    /// is recomputed by [`Dynamics::update_centres`]. A dying cell stays dying.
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
    pub fn initialise<F: ForceField>(&mut self, field: &mut F, params: &StepParams) {
        self.update_centres();
        field.set_time(self.step as f64 * params.dt);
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

    /// Bytes held by the state (positions, velocities, the three stored forces, per-cell data).
    pub fn heap_bytes(&self) -> usize {
        8 * (self.nodes.x.capacity() * 6
            + self.conservative.fx.capacity() * 3
            + self.dissipative.fx.capacity() * 3)
            + 4 * self.random.fx.capacity() * 3
            + self.centres.capacity() * 24
            + self.pressures.capacity() * 8
            + self.ids.capacity() * 8
            + self.dying.capacity()
    }
}

/// Keeps the blocks of `block` entries of `v` whose flag in `keep` is set, in their order.
fn retain_blocks<T: Copy>(v: &mut Vec<T>, keep: &[bool], block: usize) {
    debug_assert_eq!(v.len(), keep.len() * block);
    let mut to = 0;
    for (b, &k) in keep.iter().enumerate() {
        if k {
            v.copy_within(b * block..(b + 1) * block, to);
            to += block;
        }
    }
    v.truncate(to);
}
