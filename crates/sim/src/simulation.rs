//! The running simulation: state, the step with division, observers.

use std::collections::BTreeSet;
use std::sync::Arc;

use cellsim_division::{DivisionParams, split};
use cellsim_forces::{Axis, CellSim3dField, ForceField, Nodes, PINNED};
use cellsim_integrator::{Dynamics, StepParams};
use cellsim_mesh::geometry::{Shape, shape};
use cellsim_mesh::{CellMesh, NODES};
use rayon::prelude::*;

use crate::config::Config;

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
    /// The dynamic state (nodes, centres, pressures, ids, stored forces).
    pub dynamics: Dynamics,
    /// Parent id of each cell ([`NO_PARENT`] for initial cells).
    pub parents: Vec<u64>,
    next_id: u64,
    events: Vec<DivisionEvent>,
}

impl Simulation {
    /// Builds the simulation: the generated C180 mesh, the initial layout, and the first force
    /// evaluation.
    pub fn new(config: Config) -> Simulation {
        Simulation::with_mesh(config, Arc::new(CellMesh::c180()))
    }

    /// Builds the simulation with a given mesh (for example one loaded from CellSim3D files).
    pub fn with_mesh(config: Config, mesh: Arc<CellMesh>) -> Simulation {
        let field = CellSim3dField::new(mesh.clone(), config.force_params(), config.domain());
        let step_params = config.step_params();
        let division = config.division_params();
        let mut dynamics = Dynamics::new();
        for (k, c) in config.initial_centres().iter().enumerate() {
            dynamics.push_cell(
                &mesh,
                *c,
                config.layout.scale,
                k as u64,
                config.growth.min_pressure,
            );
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
        };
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
        self.dynamics.step
    }

    /// Simulation time.
    pub fn time(&self) -> f64 {
        self.dynamics.step as f64 * self.step_params.dt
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
        let n = &self.dynamics.nodes;
        let t = self.mesh.topology();
        (0..n.cells())
            .into_par_iter()
            .map(|c| {
                let r = Nodes::range(c);
                shape(t, &n.x[r.clone()], &n.y[r.clone()], &n.z[r])
            })
            .collect()
    }

    /// Advances one step: the integrator step, then divisions, then periodic wrapping.
    pub fn step(&mut self) {
        self.dynamics.step(&mut self.field, &self.step_params);
        if self.config.division.enabled {
            self.divide();
        }
        self.wrap_periodic();
    }

    /// Divides every cell that meets the trigger, in increasing order of stable id, then refreshes
    /// centres, contacts and the stored forces of every cell whose forces changed.
    fn divide(&mut self) {
        let max = self.config.run.max_cells;
        if max > 0 && self.cells() >= max {
            return;
        }
        let shapes = self.shapes();
        let mut dividing: Vec<usize> = (0..self.cells())
            .filter(|&c| self.division.should_divide(&shapes[c]))
            .collect();
        if dividing.is_empty() {
            return;
        }
        dividing.sort_by_key(|&c| self.dynamics.ids[c]);
        if max > 0 {
            dividing.truncate(max.saturating_sub(self.cells()));
        }
        // Cells whose contacts involve a dividing cell before the division.
        let mut affected: BTreeSet<usize> = BTreeSet::new();
        let div_set: BTreeSet<usize> = dividing.iter().copied().collect();
        for (c, pairs) in self.field.pairs().iter().enumerate() {
            if pairs
                .iter()
                .any(|p| p.other != PINNED && div_set.contains(&(p.other as usize / NODES)))
            {
                affected.insert(c);
            }
        }
        let step = self.dynamics.step;
        let min_p = self.config.growth.min_pressure;
        let mut new_cells = Vec::new();
        for &c in &dividing {
            let mother = self.dynamics.ids[c];
            let normal = self.division.normal(self.step_params.seed, step, mother);
            let r = Nodes::range(c);
            let n = &self.dynamics.nodes;
            let d = split(
                [&n.x[r.clone()], &n.y[r.clone()], &n.z[r.clone()]],
                self.dynamics.centres[c],
                normal,
                self.division.half_gap,
            );
            let vel: [Vec<f64>; 3] = [
                n.vx[r.clone()].to_vec(),
                n.vy[r.clone()].to_vec(),
                n.vz[r.clone()].to_vec(),
            ];
            let n = &mut self.dynamics.nodes;
            n.x[r.clone()].copy_from_slice(&d.first[0]);
            n.y[r.clone()].copy_from_slice(&d.first[1]);
            n.z[r].copy_from_slice(&d.first[2]);
            let (id1, id2) = (self.next_id, self.next_id + 1);
            self.next_id += 2;
            self.dynamics.ids[c] = id1;
            self.dynamics.pressures[c] = min_p;
            self.parents[c] = mother;
            self.dynamics.push_nodes(
                [&d.second[0], &d.second[1], &d.second[2]],
                [&vel[0], &vel[1], &vel[2]],
                id2,
                min_p,
            );
            self.parents.push(mother);
            new_cells.push(self.cells() - 1);
            self.events.push(DivisionEvent {
                step,
                mother,
                daughters: [id1, id2],
                normal,
            });
        }
        self.dynamics.update_centres();
        self.field
            .prepare(&self.dynamics.nodes, &self.dynamics.centres);
        let changed: BTreeSet<usize> = dividing.iter().chain(&new_cells).copied().collect();
        affected.extend(changed.iter().copied());
        for (c, pairs) in self.field.pairs().iter().enumerate() {
            if pairs
                .iter()
                .any(|p| p.other != PINNED && changed.contains(&(p.other as usize / NODES)))
            {
                affected.insert(c);
            }
        }
        let affected: Vec<usize> = affected.into_iter().collect();
        let d = &mut self.dynamics;
        self.field.refresh_cells(
            &affected,
            &d.nodes,
            &d.centres,
            &d.pressures,
            &mut d.conservative,
            &mut d.dissipative,
        );
        let fresh: Vec<usize> = changed.into_iter().collect();
        d.draw_noise(&fresh, &self.step_params);
    }

    /// Shifts every cell whose centre left a periodic axis's range by one period (whole cells).
    fn wrap_periodic(&mut self) {
        for (a, axis) in self.field.domain().axes.iter().enumerate() {
            let Axis::Periodic { lo, hi } = *axis else {
                continue;
            };
            let len = hi - lo;
            for c in 0..self.dynamics.cells() {
                let v = self.dynamics.centres[c][a];
                let shift = if v < lo {
                    len
                } else if v >= hi {
                    -len
                } else {
                    continue;
                };
                let r = Nodes::range(c);
                let coords = match a {
                    0 => &mut self.dynamics.nodes.x,
                    1 => &mut self.dynamics.nodes.y,
                    _ => &mut self.dynamics.nodes.z,
                };
                for x in &mut coords[r] {
                    *x += shift;
                }
                self.dynamics.centres[c][a] += shift;
            }
        }
    }

    /// Runs `steps` steps, calling `observer` after every `every` steps (and never more than
    /// once per step), and stopping early when `observer` returns `false`.
    pub fn run_with(
        &mut self,
        steps: u64,
        every: u64,
        mut observer: impl FnMut(&Simulation) -> bool,
    ) {
        for _ in 0..steps {
            self.step();
            if self.dynamics.step % every == 0 && !observer(self) {
                return;
            }
        }
    }

    /// The stable ids.
    pub fn ids(&self) -> &[u64] {
        &self.dynamics.ids
    }

    /// Stable ids of the cells ever created (the next id to assign).
    pub fn next_id(&self) -> u64 {
        self.next_id
    }
}
