//! One recorded frame of a colony, independent of where it came from (a running
//! [`Simulation`], a checkpoint or a CellSim3D trajectory), as the VTP and XYZ writers
//! (`cellsim_io::vtk`, `cellsim_io::xyz`) take it; CellSim3D's trajectory writer takes the
//! positions and ids alone.

use std::borrow::Cow;

use cellsim_forces::Axis;
use cellsim_mesh::NODES;
use cellsim_mesh::Topology;
use cellsim_mesh::Vec3;
use cellsim_mesh::geometry::{centre_of_mass, shape};

use crate::simulation::{NO_PARENT, Simulation};

/// The box of a frame, per axis: bounds and whether the axis is periodic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameBox {
    /// Lower corner.
    pub lo: [f64; 3],
    /// Upper corner.
    pub hi: [f64; 3],
    /// Periodic axes.
    pub periodic: [bool; 3],
    /// Axes with bounds (walls or periodic); an unbounded axis gets the colony's extent.
    pub bounded: [bool; 3],
    /// The Lees–Edwards offset of a sheared box (`None`: not sheared): the image one period up
    /// in x is shifted by it along y, so the lattice vector along x is `(L_x, shear_offset, 0)`.
    pub shear_offset: Option<f64>,
}

/// The id of pin `k` in every output format: `-1 - k`. Cells have ids from 0 up, so a pin's id is
/// never a cell's and does not change as the colony grows.
pub fn pin_id(k: usize) -> i64 {
    -1 - k as i64
}

/// One frame: every cell's 180 nodes (structure of arrays, cell after cell) with per-cell and
/// per-node data, and the centres of pinned cells.
#[derive(Clone, Debug)]
pub struct Frame<'a> {
    /// Step number.
    pub step: u64,
    /// Simulation time.
    pub time: f64,
    /// Stable id of each cell.
    pub ids: Cow<'a, [u64]>,
    /// Parent id of each cell ([`NO_PARENT`] for initial cells), when known.
    pub parents: Option<Cow<'a, [u64]>>,
    /// Node x coordinates (180 per cell).
    pub x: Cow<'a, [f64]>,
    /// Node y coordinates.
    pub y: Cow<'a, [f64]>,
    /// Node z coordinates.
    pub z: Cow<'a, [f64]>,
    /// Node velocities, when known.
    pub velocity: Option<[Cow<'a, [f64]>; 3]>,
    /// Force on each node (stored conservative plus dissipative force), when known.
    pub force: Option<[Cow<'a, [f64]>; 3]>,
    /// Internal pressure of each cell, when known.
    pub pressures: Option<Cow<'a, [f64]>>,
    /// The type of each cell (an index into the run's cell types), when the colony has more
    /// than one type.
    pub types: Option<Cow<'a, [u8]>>,
    /// Centres of pinned (immobile) cells; drawn with the rest shape of the mesh.
    pub pins: Cow<'a, [Vec3]>,
    /// The simulation box, when known.
    pub bounds: Option<FrameBox>,
}

impl<'a> Frame<'a> {
    /// Number of (mobile) cells.
    pub fn cells(&self) -> usize {
        self.ids.len()
    }

    /// A frame of a running simulation, borrowing its state (pinned cells included).
    pub fn of(sim: &'a Simulation) -> Frame<'a> {
        let d = sim.dynamics();
        let nodes = d.nodes();
        let n = nodes.len();
        let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let [c, di] = d.stored_forces();
        for i in 0..n.min(c.fx.len()).min(di.fx.len()) {
            f[0][i] = c.fx[i] + di.fx[i];
            f[1][i] = c.fy[i] + di.fy[i];
            f[2][i] = c.fz[i] + di.fz[i];
        }
        let [fx, fy, fz] = f;
        let domain = sim.field().domain();
        let mut bounds = FrameBox {
            lo: [0.0; 3],
            hi: [0.0; 3],
            periodic: [false; 3],
            bounded: [false; 3],
            shear_offset: sim.field().shear().map(|s| s.offset),
        };
        for (a, axis) in domain.axes.iter().enumerate() {
            match *axis {
                Axis::Periodic { lo, hi } => {
                    bounds.lo[a] = lo;
                    bounds.hi[a] = hi;
                    bounds.periodic[a] = true;
                    bounds.bounded[a] = true;
                }
                Axis::Wall { lo, hi } => {
                    bounds.lo[a] = lo;
                    bounds.hi[a] = hi;
                    bounds.bounded[a] = true;
                }
                Axis::Open => {}
            }
        }
        Frame {
            step: sim.step_count(),
            time: sim.time(),
            ids: Cow::Borrowed(d.ids()),
            parents: Some(Cow::Borrowed(sim.parents())),
            x: Cow::Borrowed(&nodes.x),
            y: Cow::Borrowed(&nodes.y),
            z: Cow::Borrowed(&nodes.z),
            velocity: Some([
                Cow::Borrowed(&nodes.vx),
                Cow::Borrowed(&nodes.vy),
                Cow::Borrowed(&nodes.vz),
            ]),
            force: Some([Cow::Owned(fx), Cow::Owned(fy), Cow::Owned(fz)]),
            pressures: Some(Cow::Borrowed(d.pressures())),
            types: (!nodes.kinds.is_empty()).then(|| Cow::Borrowed(&nodes.kinds[..])),
            pins: sim
                .pins()
                .map_or(Cow::Owned(Vec::new()), |p| Cow::Borrowed(p.centres())),
            bounds: Some(bounds),
        }
    }

    /// Centre of mass of each cell.
    pub fn centres(&self) -> Vec<Vec3> {
        (0..self.cells())
            .map(|c| {
                let r = c * NODES..(c + 1) * NODES;
                centre_of_mass(&self.x[r.clone()], &self.y[r.clone()], &self.z[r])
            })
            .collect()
    }

    /// Volume of each cell from the faces of `topology`.
    pub fn volumes(&self, topology: &Topology) -> Vec<f64> {
        (0..self.cells())
            .map(|c| {
                let r = c * NODES..(c + 1) * NODES;
                shape(topology, &self.x[r.clone()], &self.y[r.clone()], &self.z[r]).volume
            })
            .collect()
    }

    /// Parent id of cell `c` as a signed number (-1 for none or unknown).
    pub fn parent_signed(&self, c: usize) -> i64 {
        match &self.parents {
            Some(p) if p[c] != NO_PARENT => p[c] as i64,
            _ => -1,
        }
    }

    /// The box to report: the known bounds on bounded axes, the extent of every node (and
    /// pin) plus one cell diameter elsewhere.
    pub fn report_box(&self) -> FrameBox {
        let mut b = self.bounds.unwrap_or(FrameBox {
            lo: [0.0; 3],
            hi: [0.0; 3],
            periodic: [false; 3],
            bounded: [false; 3],
            shear_offset: None,
        });
        let coords = [&self.x, &self.y, &self.z];
        for a in 0..3 {
            if b.bounded[a] {
                continue;
            }
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for &v in coords[a].iter() {
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            for p in self.pins.iter() {
                lo = lo.min(p[a] - 1.0);
                hi = hi.max(p[a] + 1.0);
            }
            if lo > hi {
                lo = 0.0;
                hi = 0.0;
            }
            b.lo[a] = lo - 1.0;
            b.hi[a] = hi + 1.0;
        }
        b
    }
}
