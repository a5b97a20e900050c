//! The CellSim3D force field over structure-of-arrays node data, in f64.
//!
//! Nodes of all cells live in one set of coordinate arrays, cell after cell, 180 nodes each
//! ([`Nodes`]). Every term of the model is a small struct behind one of three traits
//! ([`ConservativeTerm`], [`DissipativeTerm`], [`DrivingTerm`]) evaluated one cell at a time on a
//! [`CellContext`]; [`CellSim3dField`] composes them and evaluates all cells in parallel. Each
//! node's force is computed by its own cell, in a fixed order, so results never depend on the
//! number of threads.
//!
//! Contacts between nodes of different cells are found exactly by a uniform node grid and a
//! Verlet list ([`contacts`]): no pair within the cutoff is ever missed.
//!
//! Modules: [`state`] (nodes, force buffers, one cell's context and pairs), [`params`],
//! [`terms`] (one struct per term), [`contacts`] (grid, candidate list, pair filter, contact
//! normals), [`field`] (the composed [`CellSim3dField`]), [`simd`] (run-time AVX2 selection),
//! and the [`ForceField`] trait the integrator drives.
//!
//! ```
//! use cellsim_forces::{CellSim3dField, Domain, ForceBuffer, ForceField, ForceParams, Nodes};
//! use cellsim_mesh::CellMesh;
//! use std::sync::Arc;
//!
//! let mesh = Arc::new(CellMesh::c180());
//! let mut nodes = Nodes::default();
//! nodes.push_cell(&mesh, [0.0, 0.0, 0.0], 1.0);
//! let centres = vec![[0.0; 3]];
//! let pressures = vec![50.0];
//! let mut field = CellSim3dField::new(mesh, ForceParams::default(), Domain::open());
//! field.prepare(&nodes, &centres);
//! let mut f = ForceBuffer::zeros(nodes.len());
//! field.conservative(&nodes, &centres, &pressures, &mut f);
//! // At the rest shape only the pressure acts: 3 P = 150 outwards on every node.
//! for i in 0..nodes.len() {
//!     let radial = f.fx[i] * nodes.x[i] + f.fy[i] * nodes.y[i] + f.fz[i] * nodes.z[i];
//!     let r = (nodes.x[i].powi(2) + nodes.y[i].powi(2) + nodes.z[i].powi(2)).sqrt();
//!     assert!((radial / r - 150.0).abs() < 1e-6);
//! }
//! ```

mod boundary;
pub mod contacts;
pub mod field;
pub mod params;
pub mod simd;
pub mod state;
pub mod terms;

use cellsim_mesh::Vec3;

pub use boundary::{Axis, Domain, Shear, image_periods, minimum_image, sheared_image};
pub use contacts::{ContactSearch, DEFAULT_SKIN, StaticContacts, contact_normals, grid};
pub use field::CellSim3dField;
pub use params::{CellTypeParams, ForceParams, ParamError, PressureModel};
pub use state::{CellContext, CellForces, ForceBuffer, Nodes, PINNED, Pair, permute_blocks};
pub use terms::{
    AngleSpring, BondSpring, ConservativeTerm, Contact, DissipativeTerm, DrivingTerm,
    InternalDamping, MediumDrag, MembraneFriction, RadialPressure, SurfacePressure, Walls,
};

/// A force field the integrator can drive: conservative (with driving) forces from positions,
/// dissipative forces from velocities.
pub trait ForceField: Send + Sync {
    /// Refreshes position-dependent caches (contact pairs) after positions changed.
    /// `centres` are the cells' centres of mass.
    fn prepare(&mut self, nodes: &Nodes, centres: &[Vec3]);
    /// Tells the field the time of the positions it is next evaluated at, for forces that
    /// depend on it (the Lees–Edwards offset of a sheared [`CellSim3dField`]). The integrator
    /// calls it before the first evaluation and at the top of every step, before the drift.
    /// Default: nothing.
    fn set_time(&mut self, _t: f64) {}
    /// Writes (overwrites) the conservative and driving force on every node.
    fn conservative(
        &self,
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        out: &mut ForceBuffer,
    );
    /// Writes (overwrites) the dissipative force on every node from the current velocities.
    fn dissipative(&self, nodes: &Nodes, centres: &[Vec3], out: &mut ForceBuffer);
    /// Whether the dissipative force splits into a part that depends on a cell's own velocities
    /// alone ([`ForceField::own_dissipative`]) and the rest ([`ForceField::add_pair_dissipative`]),
    /// which added in that order give [`ForceField::dissipative`] bit for bit: an integrator may
    /// then compute the first part of a cell while it updates that cell's velocities. Default:
    /// no, and the two methods below are never called.
    fn splits_dissipative(&self) -> bool {
        false
    }
    /// Writes (overwrites) the part of cell `c`'s dissipative force that depends on its own
    /// velocities `v` alone (only called where [`ForceField::splits_dissipative`]).
    /// `kind` is the cell's type ([`Nodes::kind`]).
    fn own_dissipative(&self, _c: usize, _kind: usize, _v: [&[f64]; 3], _out: &mut CellForces<'_>) {
    }
    /// Adds the rest of the dissipative force to `out`, which holds the own parts of every cell
    /// (only called where [`ForceField::splits_dissipative`]).
    fn add_pair_dissipative(&self, _nodes: &Nodes, _centres: &[Vec3], _out: &mut ForceBuffer) {}
    /// [`ForceField::prepare`], then [`ForceField::conservative`] into `conservative` and
    /// [`ForceField::dissipative`] into `dissipative`: the same numbers, which a field may
    /// compute in one pass over the cells while each cell's data is in cache. It is
    /// [`ForceField::prepare_and_forces_with_motions`] with no motions given, which is the one
    /// to override.
    fn prepare_and_forces(
        &mut self,
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        conservative: &mut ForceBuffer,
        dissipative: &mut ForceBuffer,
    ) {
        self.prepare_and_forces_with_motions(
            &[],
            nodes,
            centres,
            pressures,
            conservative,
            dissipative,
        );
    }
    /// How far cell `c`'s nodes, now at `xyz`, have moved in the measure the field's caches go
    /// stale by (for [`CellSim3dField`], the largest squared move from the contact list's
    /// reference positions), for an integrator to compute while it has the positions in cache
    /// and hand to [`ForceField::prepare_and_forces_with_motions`]. `None` (the default): the
    /// field takes none.
    fn cell_motion(&self, _c: usize, _xyz: [&[f64]; 3]) -> Option<f64> {
        None
    }
    /// [`ForceField::prepare_and_forces`] given every cell's [`ForceField::cell_motion`] at the
    /// present positions (the same numbers; the field need not read the positions again to
    /// know whether its caches are stale). `motions` of another length than the number of
    /// cells (an empty slice) give none. Default: [`ForceField::prepare`],
    /// [`ForceField::conservative`] and [`ForceField::dissipative`] in turn, the motions
    /// ignored.
    fn prepare_and_forces_with_motions(
        &mut self,
        _motions: &[f64],
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        conservative: &mut ForceBuffer,
        dissipative: &mut ForceBuffer,
    ) {
        self.prepare(nodes, centres);
        self.conservative(nodes, centres, pressures, conservative);
        self.dissipative(nodes, centres, dissipative);
    }
    /// Recomputes both forces for the listed cells only (after a local change such as a division),
    /// leaving other cells' entries as they are.
    fn refresh_cells(
        &self,
        cells: &[usize],
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        conservative: &mut ForceBuffer,
        dissipative: &mut ForceBuffer,
    );
}
