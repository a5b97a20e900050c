//! The CellSim3D force field over structure-of-arrays node data, in f64.
//!
//! Nodes of all cells live in one set of coordinate arrays, cell after cell, 180 nodes each
//! ([`Nodes`]). Every term of the model is a small struct behind one of three traits
//! ([`ConservativeTerm`], [`DissipativeTerm`], [`DrivingTerm`]) evaluated one cell at a time on a
//! [`CellContext`]; [`CellSim3dField`] composes them and evaluates all cells in parallel. Each
//! node's force is computed by its own cell, in a fixed order, so results never depend on the
//! number of threads.
//!
//! Contacts between nodes of different cells are found exactly by a uniform node grid
//! ([`grid::NodeGrid`]) whose buckets are at least the adhesion range wide: no pair within the
//! cutoff is ever missed.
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
pub mod grid;
pub mod simd;
pub mod terms;

use std::sync::Arc;

use cellsim_mesh::{CellMesh, NODES, Vec3};
use rayon::prelude::*;

pub use boundary::{Axis, Domain, minimum_image};
pub use terms::{
    AngleSpring, BondSpring, ConservativeTerm, Contact, DissipativeTerm, DrivingTerm,
    InternalDamping, MediumDrag, MembraneFriction, RadialPressure, SurfacePressure, Walls,
};

/// Default Verlet skin of the contact search (length units): the smallest the adaptive skin
/// takes.
pub const DEFAULT_SKIN: f64 = 0.05;

/// Largest adaptive skin, as a multiple of the smallest.
const SKIN_GROWTH_LIMIT: f64 = 2.0;
/// Factor of each widening or narrowing of the adaptive skin.
const SKIN_STEP: f64 = 1.2;
/// A list gone stale through motion is updated in place around the cells that moved (instead
/// of rebuilt) while they, with the cells updated since the last build, are at most one in
/// this many.
const PARTIAL_UPDATE_SHARE: usize = 16;

/// Marker in [`Pair::other`] for a partner node that belongs to a pinned (immobile) cell.
pub const PINNED: u32 = u32::MAX;

/// Positions and velocities of all nodes, structure of arrays, cell after cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Nodes {
    /// x positions.
    pub x: Vec<f64>,
    /// y positions.
    pub y: Vec<f64>,
    /// z positions.
    pub z: Vec<f64>,
    /// x velocities.
    pub vx: Vec<f64>,
    /// y velocities.
    pub vy: Vec<f64>,
    /// z velocities.
    pub vz: Vec<f64>,
}

impl Nodes {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.x.len() / NODES
    }

    /// Appends a cell: the rest shape scaled by `scale` and centred at `centre`, at rest.
    pub fn push_cell(&mut self, mesh: &CellMesh, centre: Vec3, scale: f64) {
        for p in mesh.rest().positions() {
            self.x.push(centre[0] + scale * p[0]);
            self.y.push(centre[1] + scale * p[1]);
            self.z.push(centre[2] + scale * p[2]);
        }
        self.vx.extend(std::iter::repeat_n(0.0, NODES));
        self.vy.extend(std::iter::repeat_n(0.0, NODES));
        self.vz.extend(std::iter::repeat_n(0.0, NODES));
    }

    /// The node range of cell `c`.
    #[inline]
    pub fn range(c: usize) -> std::ops::Range<usize> {
        c * NODES..(c + 1) * NODES
    }

    /// Centre of mass of every cell.
    pub fn centres(&self) -> Vec<Vec3> {
        (0..self.cells())
            .map(|c| {
                let r = Nodes::range(c);
                cellsim_mesh::geometry::centre_of_mass(
                    &self.x[r.clone()],
                    &self.y[r.clone()],
                    &self.z[r],
                )
            })
            .collect()
    }
}

/// A force per node, structure of arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceBuffer {
    /// x components.
    pub fx: Vec<f64>,
    /// y components.
    pub fy: Vec<f64>,
    /// z components.
    pub fz: Vec<f64>,
}

impl ForceBuffer {
    /// A zero force on `n` nodes.
    pub fn zeros(n: usize) -> ForceBuffer {
        ForceBuffer {
            fx: vec![0.0; n],
            fy: vec![0.0; n],
            fz: vec![0.0; n],
        }
    }

    /// Resizes to `n` nodes; components kept keep their values, new ones are zero.
    pub fn resize(&mut self, n: usize) {
        for v in [&mut self.fx, &mut self.fy, &mut self.fz] {
            v.resize(n, 0.0);
        }
    }

    /// Resizes to `n` nodes and sets every component to zero.
    pub fn reset(&mut self, n: usize) {
        for v in [&mut self.fx, &mut self.fy, &mut self.fz] {
            v.clear();
            v.resize(n, 0.0);
        }
    }

    /// The force slices of cell `c`.
    pub fn cell_mut(&mut self, c: usize) -> CellForces<'_> {
        let r = Nodes::range(c);
        CellForces {
            fx: &mut self.fx[r.clone()],
            fy: &mut self.fy[r.clone()],
            fz: &mut self.fz[r],
        }
    }
}

/// The force slices of one cell (180 entries each).
#[derive(Debug)]
pub struct CellForces<'a> {
    /// x components.
    pub fx: &'a mut [f64],
    /// y components.
    pub fy: &'a mut [f64],
    /// z components.
    pub fz: &'a mut [f64],
}

impl CellForces<'_> {
    /// Adds the end forces `(fp, fq)` of an angle to its end nodes `p`, `q` and minus their sum
    /// to its vertex `v`.
    #[inline(always)]
    pub fn add_angle(&mut self, v: usize, p: usize, q: usize, (fp, fq): ([f64; 3], [f64; 3])) {
        self.fx[p] += fp[0];
        self.fy[p] += fp[1];
        self.fz[p] += fp[2];
        self.fx[q] += fq[0];
        self.fy[q] += fq[1];
        self.fz[q] += fq[2];
        self.fx[v] -= fp[0] + fq[0];
        self.fy[v] -= fp[1] + fq[1];
        self.fz[v] -= fp[2] + fq[2];
    }
}

/// A contact: node `node` of this cell within the adhesion range of node `other` (a global node
/// index, or [`PINNED`]) of another cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// Local index (0..180) of the node in this cell.
    pub node: u16,
    /// Global index of the partner node, or [`PINNED`].
    pub other: u32,
    /// Minimum-image displacement `x_node - x_other`.
    pub d: Vec3,
}

impl Pair {
    /// The length of the displacement, `sqrt(dx^2 + dy^2 + dz^2)` (the value the contact search
    /// compares with the cut-off, recomputed rather than stored: 8 bytes less per pair).
    #[inline(always)]
    pub fn r(&self) -> f64 {
        let d = self.d;
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }
}

/// Everything a term may read about one cell.
#[derive(Clone, Copy, Debug)]
pub struct CellContext<'a> {
    /// The shared mesh (topology and rest shape).
    pub mesh: &'a CellMesh,
    /// The domain.
    pub domain: &'a Domain,
    /// This cell's node positions.
    pub x: &'a [f64],
    /// y positions.
    pub y: &'a [f64],
    /// z positions.
    pub z: &'a [f64],
    /// This cell's node velocities.
    pub vx: &'a [f64],
    /// y velocities.
    pub vy: &'a [f64],
    /// z velocities.
    pub vz: &'a [f64],
    /// Velocities of all nodes (for contact partners).
    pub all_vx: &'a [f64],
    /// y velocities of all nodes.
    pub all_vy: &'a [f64],
    /// z velocities of all nodes.
    pub all_vz: &'a [f64],
    /// Centre of mass of the cell.
    pub centre: Vec3,
    /// Internal pressure of the cell.
    pub pressure: f64,
    /// Contacts of this cell's nodes with nodes of other cells, grouped by node.
    pub pairs: &'a [Pair],
    /// The outward normals of the contact nodes at the present positions: one per run of
    /// equal [`Pair::node`] in `pairs`, in order (see [`contact_normals`]), or empty, and then
    /// the friction computes them itself.
    pub normals: &'a [Vec3],
}

/// Which pressure model drives growth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PressureModel {
    /// CellSim3D's `3 P r_hat` from the centre of mass (the default).
    #[default]
    Radial,
    /// `P dV/dx_i`, the paper's `P S n_hat`.
    Surface,
    /// CellSim3D's `3 P r_hat` less its mean over the cell's nodes, so that the pressure exerts
    /// no net force on a cell whatever its shape (an alternative, never the default).
    RadialBalanced,
}

/// All parameters of the force field, in simulation units, with the paper's values as default
/// (weak adhesion).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceParams {
    /// k_B, bond stiffness (strain form). Paper: 1000.
    pub bond_stiffness: f64,
    /// k_theta, angle stiffness. Paper/CellSim3D: 1000.
    pub angle_stiffness: f64,
    /// Regularisation under the square root of the angle gradient. CellSim3D: 1e-3.
    pub angle_epsilon: f64,
    /// Clamp of cos(theta). CellSim3D: 0.995.
    pub angle_clamp: f64,
    /// Pressure model.
    pub pressure_model: PressureModel,
    /// Factor of the radial pressure force. CellSim3D: 3.
    pub pressure_factor: f64,
    /// k_A, adhesion stiffness. Paper: 10 (weak) or 2000 (strong).
    pub attraction_stiffness: f64,
    /// r_A, adhesion range and contact cutoff. Paper: 0.3.
    pub attraction_range: f64,
    /// k_R, repulsion stiffness. Paper: 1e5.
    pub repulsion_stiffness: f64,
    /// r_R, repulsion range. Paper: 0.2.
    pub repulsion_range: f64,
    /// gamma_int, internal damping. Paper: 100.
    pub internal_damping: f64,
    /// gamma_ext, inter-membrane friction. Paper: 1.
    pub membrane_friction: f64,
    /// gamma_m, medium drag. Paper: 0.4.
    pub medium_drag: f64,
    /// Wall stiffness. CellSim3D: 100 E = 1e5.
    pub wall_stiffness: f64,
    /// Wall range. CellSim3D: 0.01.
    pub wall_threshold: f64,
}

impl Default for ForceParams {
    fn default() -> Self {
        ForceParams {
            bond_stiffness: 1000.0,
            angle_stiffness: 1000.0,
            angle_epsilon: 1e-3,
            angle_clamp: 0.995,
            pressure_model: PressureModel::Radial,
            pressure_factor: 3.0,
            attraction_stiffness: 10.0,
            attraction_range: 0.3,
            repulsion_stiffness: 1e5,
            repulsion_range: 0.2,
            internal_damping: 100.0,
            membrane_friction: 1.0,
            medium_drag: 0.4,
            wall_stiffness: 1e5,
            wall_threshold: 0.01,
        }
    }
}

/// A force field the integrator can drive: conservative (with driving) forces from positions,
/// dissipative forces from velocities.
pub trait ForceField: Send + Sync {
    /// Refreshes position-dependent caches (contact pairs) after positions changed.
    /// `centres` are the cells' centres of mass.
    fn prepare(&mut self, nodes: &Nodes, centres: &[Vec3]);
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
    fn own_dissipative(&self, _c: usize, _v: [&[f64]; 3], _out: &mut CellForces<'_>) {}
    /// Adds the rest of the dissipative force to `out`, which holds the own parts of every cell
    /// (only called where [`ForceField::splits_dissipative`]).
    fn add_pair_dissipative(&self, _nodes: &Nodes, _centres: &[Vec3], _out: &mut ForceBuffer) {}
    /// [`ForceField::prepare`], then [`ForceField::conservative`] into `conservative` and
    /// [`ForceField::dissipative`] into `dissipative`: the same numbers, which a field may
    /// compute in one pass over the cells while each cell's data is in cache.
    fn prepare_and_forces(
        &mut self,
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

/// The CellSim3D force field: every term of the model composed in a fixed order.
#[derive(Clone, Debug)]
pub struct CellSim3dField {
    mesh: Arc<CellMesh>,
    params: ForceParams,
    domain: Domain,
    bonds: BondSpring,
    angles: AngleSpring,
    radial: RadialPressure,
    contact: Contact,
    walls: Walls,
    damping: InternalDamping,
    drag: MediumDrag,
    friction: MembraneFriction,
    grid: grid::NodeGrid,
    pairs: Vec<Vec<Pair>>,
    /// Per cell: the normals of its contact nodes, one per run of equal node in its pairs
    /// (computed with the pairs, read by both friction evaluations of a step).
    normals: Vec<Vec<Vec3>>,
    static_contacts: Option<Arc<dyn StaticContacts>>,
    verlet: VerletList,
}

/// A cell's candidate contacts: (local node, global partner), sorted.
type CandidateList = Vec<(u16, u32)>;

/// Candidate contacts within `r_A + skin`, valid while no node has moved more than `skin / 2`
/// since they were found (so no pair within `r_A` can be missing).
#[derive(Clone, Debug, Default)]
struct VerletList {
    skin: f64,
    /// The skin's range: `skin` adapts within it to how long lists last (see
    /// [`CellSim3dField::take_pairs`]); equal bounds fix it.
    skin_range: (f64, f64),
    /// Lists handed out since the last build.
    uses: u64,
    /// Grid entries the last build looked at (its cost).
    build_checks: u64,
    /// Candidates of the last build (the cost of filtering them, every step).
    candidate_count: u64,
    /// Per cell: (local node, global partner) sorted, within r_A + skin at the last build.
    candidates: Vec<CandidateList>,
    /// Per node: a pinned partner was within r_A + skin at the last build.
    near_static: Vec<bool>,
    /// Positions at the last build, rounded to f32 (12 bytes per node instead of 24).
    reference: Vec<[f32; 3]>,
    /// Bound on the distance between a node's position at the last build and its f32
    /// reference: the staleness test subtracts it from the allowed displacement.
    reference_slack: f64,
    builds: u64,
    /// Per cell: its nodes were replaced or appended (a division) since the last build, so the
    /// grid does not hold them where they are; updates after divisions check them directly.
    recent: Vec<bool>,
    /// Updates after divisions since the field was made.
    updates: u64,
    /// Updates around the cells that had moved too far, in place of builds.
    motion_updates: u64,
}

/// Immobile interaction partners (pinned cells): a source of contact pairs for a node.
pub trait StaticContacts: Send + Sync + std::fmt::Debug {
    /// Appends to `out` a [`Pair`] (with `other = PINNED`) for every static node within `cutoff`
    /// of the node at `p` (local index `node`), in a deterministic order.
    fn pairs_near(&self, node: u16, p: Vec3, cutoff: f64, domain: &Domain, out: &mut Vec<Pair>);
}

impl CellSim3dField {
    /// Builds the field.
    pub fn new(mesh: Arc<CellMesh>, params: ForceParams, domain: Domain) -> CellSim3dField {
        CellSim3dField {
            bonds: BondSpring {
                stiffness: params.bond_stiffness,
            },
            angles: AngleSpring {
                stiffness: params.angle_stiffness,
                epsilon: params.angle_epsilon,
                clamp: params.angle_clamp,
            },
            radial: RadialPressure {
                factor: params.pressure_factor,
            },
            contact: Contact {
                attraction_stiffness: params.attraction_stiffness,
                attraction_range: params.attraction_range,
                repulsion_stiffness: params.repulsion_stiffness,
                repulsion_range: params.repulsion_range,
            },
            walls: Walls {
                stiffness: params.wall_stiffness,
                threshold: params.wall_threshold,
            },
            damping: InternalDamping {
                coefficient: params.internal_damping,
            },
            drag: MediumDrag {
                coefficient: params.medium_drag,
            },
            friction: MembraneFriction {
                coefficient: params.membrane_friction,
            },
            mesh,
            params,
            domain,
            grid: grid::NodeGrid::new(),
            pairs: Vec::new(),
            normals: Vec::new(),
            static_contacts: None,
            verlet: VerletList {
                skin: DEFAULT_SKIN,
                skin_range: (DEFAULT_SKIN, DEFAULT_SKIN * SKIN_GROWTH_LIMIT),
                ..VerletList::default()
            },
        }
    }

    /// Fixes the Verlet skin (length; by default it adapts between [`DEFAULT_SKIN`] and 2
    /// times that): candidate pairs are found within `r_A + skin` and reused until some node has
    /// moved more than `skin / 2`. Results do not depend on it: the pairs are exactly those
    /// within r_A, in the same order; 0 searches the grid every step.
    pub fn with_skin(mut self, skin: f64) -> CellSim3dField {
        self.verlet.skin = skin.max(0.0);
        self.verlet.skin_range = (self.verlet.skin, self.verlet.skin);
        self.verlet.reference.clear();
        self
    }

    /// How many times the candidate list has been rebuilt.
    pub fn list_builds(&self) -> u64 {
        self.verlet.builds
    }

    /// How many times the candidate list has been updated in place after a division (see
    /// [`CellSim3dField::prepare_changed`]) instead of rebuilt.
    pub fn list_updates(&self) -> u64 {
        self.verlet.updates
    }

    /// How many times the candidate list has been updated in place around the few cells whose
    /// nodes had moved too far, instead of rebuilt (see [`ForceField::prepare`]).
    pub fn list_motion_updates(&self) -> u64 {
        self.verlet.motion_updates
    }

    /// Refreshes the contact pairs after the nodes of the cells `changed` were replaced or
    /// appended (a division: the mother's slot and the new cells at the end), every other node
    /// being where the last [`ForceField::prepare`] saw it. Instead of rebuilding the candidate
    /// list it searches around the changed cells only and updates their neighbours' lists; the
    /// pairs are those [`ForceField::prepare`] finds, in the same order. Where the list cannot
    /// be updated (no list yet, another change of the node count, nodes moved too far) it is
    /// [`ForceField::prepare`].
    pub fn prepare_changed(&mut self, nodes: &Nodes, centres: &[Vec3], changed: &[usize]) {
        let Some(refresh) = self.update_candidates(nodes, changed, None) else {
            self.prepare(nodes, centres);
            return;
        };
        self.verlet.updates += 1;
        let cells = nodes.cells();
        let mut pairs = std::mem::take(&mut self.pairs);
        let mut normals = std::mem::take(&mut self.normals);
        pairs.resize_with(cells, Vec::new);
        normals.resize_with(cells, Vec::new);
        pairs
            .par_iter_mut()
            .zip(normals.par_iter_mut())
            .enumerate()
            .filter(|(c, _)| refresh[*c])
            .for_each(|(c, (p, n))| self.refresh_pairs(c, nodes, p, n));
        self.pairs = pairs;
        self.normals = normals;
    }

    /// Adds immobile contact partners (pinned cells).
    pub fn with_static_contacts(mut self, s: Arc<dyn StaticContacts>) -> CellSim3dField {
        self.static_contacts = Some(s);
        self
    }

    /// The parameters.
    pub fn params(&self) -> &ForceParams {
        &self.params
    }

    /// The domain.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The mesh.
    pub fn mesh(&self) -> &Arc<CellMesh> {
        &self.mesh
    }

    /// The contact pairs of each cell found by the last [`ForceField::prepare`].
    pub fn pairs(&self) -> &[Vec<Pair>] {
        &self.pairs
    }

    /// The node grid of the last [`ForceField::prepare`].
    pub fn grid(&self) -> &grid::NodeGrid {
        &self.grid
    }

    /// Bytes held by caches (grid, pairs, normals, candidates).
    pub fn heap_bytes(&self) -> usize {
        self.grid.heap_bytes()
            + nested_bytes(&self.pairs)
            + nested_bytes(&self.normals)
            + self.verlet.reference.capacity() * std::mem::size_of::<[f32; 3]>()
            + self.verlet.near_static.capacity()
            + self.verlet.recent.capacity()
            + nested_bytes(&self.verlet.candidates)
    }

    /// The context of cell `c` as seen by the terms (valid after [`ForceField::prepare`]).
    pub fn context<'a>(
        &'a self,
        c: usize,
        nodes: &'a Nodes,
        centres: &[Vec3],
        pressure: f64,
    ) -> CellContext<'a> {
        self.context_with_pairs(
            c,
            nodes,
            centres,
            pressure,
            (&self.pairs[c], &self.normals[c]),
        )
    }

    /// The context of cell `c` with the contact pairs `pairs` and their node normals.
    fn context_with_pairs<'a>(
        &'a self,
        c: usize,
        nodes: &'a Nodes,
        centres: &[Vec3],
        pressure: f64,
        (pairs, normals): (&'a [Pair], &'a [Vec3]),
    ) -> CellContext<'a> {
        let r = Nodes::range(c);
        CellContext {
            mesh: &self.mesh,
            domain: &self.domain,
            x: &nodes.x[r.clone()],
            y: &nodes.y[r.clone()],
            z: &nodes.z[r.clone()],
            vx: &nodes.vx[r.clone()],
            vy: &nodes.vy[r.clone()],
            vz: &nodes.vz[r.clone()],
            all_vx: &nodes.vx,
            all_vy: &nodes.vy,
            all_vz: &nodes.vz,
            centre: centres[c],
            pressure,
            pairs,
            normals,
        }
    }

    fn conservative_cell(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        crate::simd_dispatch!(conservative_cell_body, self, c, f)
    }

    fn dissipative_cell(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        crate::simd_dispatch!(dissipative_cell_body, self, c, f)
    }

    /// Conservative energies of all cells, by term, summed in cell order:
    /// `[bonds, angles, surface pressure (-PV; 0 for the radial model), contacts, walls]`.
    pub fn energies(&self, nodes: &Nodes, centres: &[Vec3], pressures: &[f64]) -> [f64; 5] {
        let per_cell: Vec<[f64; 5]> = (0..nodes.cells())
            .into_par_iter()
            .map(|c| {
                let ctx = self.context(c, nodes, centres, pressures[c]);
                [
                    self.bonds.energy(&ctx),
                    self.angles.energy(&ctx),
                    match self.params.pressure_model {
                        PressureModel::Radial | PressureModel::RadialBalanced => 0.0,
                        PressureModel::Surface => SurfacePressure.energy(&ctx),
                    },
                    self.contact.energy(&ctx),
                    self.walls.energy(&ctx),
                ]
            })
            .collect();
        let mut total = [0.0; 5];
        for e in per_cell {
            for k in 0..5 {
                total[k] += e[k];
            }
        }
        total
    }

    /// Candidates of cell `c` within `cut`: partner nodes of other cells, sorted by (node,
    /// partner), and for each node whether a pinned partner is within `cut`.
    fn find_candidates(
        &self,
        c: usize,
        nodes: &Nodes,
        cut: f64,
        out: &mut CandidateList,
        near_static: &mut [bool],
    ) -> u64 {
        out.clear();
        let mut checks = 0;
        let periods = self.domain.periods();
        let cut2 = cut * cut;
        let own = Nodes::range(c);
        let mut scratch = Vec::new();
        for i in own.clone() {
            let (xi, yi, zi) = (nodes.x[i], nodes.y[i], nodes.z[i]);
            let local = (i - own.start) as u16;
            let first = out.len();
            self.grid.for_each_near(self.grid.bucket_of(i), |items| {
                checks += items.len() as u64;
                keep_where(items, out, (0, 0), |j| {
                    let k = j as usize;
                    let dx = minimum_image(xi - nodes.x[k], periods[0]);
                    let dy = minimum_image(yi - nodes.y[k], periods[1]);
                    let dz = minimum_image(zi - nodes.z[k], periods[2]);
                    let other = k < own.start || k >= own.end;
                    ((local, j), other && dx * dx + dy * dy + dz * dz < cut2)
                });
            });
            out[first..].sort_unstable();
            near_static[local as usize] = match &self.static_contacts {
                Some(s) => {
                    scratch.clear();
                    s.pairs_near(local, [xi, yi, zi], cut, &self.domain, &mut scratch);
                    !scratch.is_empty()
                }
                None => false,
            };
        }
        // A list that once held many more (a squeezed start, a wider skin) gives the slack back.
        if out.capacity() > 2 * out.len().max(8) {
            out.shrink_to(out.len() + out.len() / 4);
        }
        checks
    }

    /// Rebuilds the candidate list if the nodes have moved too far, then hands out the per-cell
    /// pair lists and their normals (one each per cell, to be refilled by
    /// [`CellSim3dField::refresh_pairs`] and put back into `self.pairs` and `self.normals`).
    ///
    /// The skin adapts to the motion, balancing the two costs of the list by counts (so that it
    /// is the same on every machine and thread count): where the grid entries a build looked at,
    /// spread over the steps the list lasted, outnumber the candidates filtered every step, the
    /// next list gets a wider skin (fewer builds while a colony spreads); where they are fewer
    /// than half of them, a narrower one (fewer candidates in a still colony). Lists ended by a
    /// change of the node count (a division) leave it as it is.
    ///
    /// Where only a few cells have moved too far (at most one in [`PARTIAL_UPDATE_SHARE`],
    /// counting those updated since the last build), the list is updated in place around them
    /// instead, as after a division ([`CellSim3dField::update_candidates`]): in a growing colony
    /// a handful of fast cells (the daughters of recent divisions, the rim) would otherwise force
    /// a build of the whole list every few steps. The pairs are the same either way.
    fn take_pairs(&mut self, nodes: &Nodes) -> (Vec<Vec<Pair>>, Vec<Vec<Vec3>>) {
        let cells = nodes.cells();
        match self.list_is_stale(nodes) {
            Staleness::Fresh => {}
            Staleness::Moved(moved, largest) => {
                let recent = self.verlet.recent.iter().filter(|&&r| r).count();
                let few =
                    !moved.is_empty() && PARTIAL_UPDATE_SHARE * (moved.len() + recent) <= cells;
                if few
                    && self
                        .update_candidates(nodes, &moved, Some(largest))
                        .is_some()
                {
                    self.verlet.motion_updates += 1;
                } else {
                    self.adapt_skin();
                    self.rebuild_candidates(nodes);
                }
            }
            Staleness::Resized => self.rebuild_candidates(nodes),
        }
        self.verlet.uses += 1;
        self.pairs.resize_with(cells, Vec::new);
        self.pairs.truncate(cells);
        self.normals.resize_with(cells, Vec::new);
        self.normals.truncate(cells);
        (
            std::mem::take(&mut self.pairs),
            std::mem::take(&mut self.normals),
        )
    }

    /// The skin of the next list, from the counted costs of the last one (see
    /// [`CellSim3dField::take_pairs`]).
    fn adapt_skin(&mut self) {
        let v = &mut self.verlet;
        let (lo, hi) = v.skin_range;
        let build_per_step = v.build_checks / v.uses.max(1);
        if build_per_step > v.candidate_count {
            v.skin = (v.skin * SKIN_STEP).min(hi);
        } else if 2 * build_per_step < v.candidate_count {
            v.skin = (v.skin / SKIN_STEP).max(lo);
        }
    }

    /// Rebuilds the contact pairs of cell `c` into `p` from the candidate list, and the normals
    /// of their nodes into `n`.
    fn refresh_pairs(&self, c: usize, nodes: &Nodes, p: &mut Vec<Pair>, n: &mut Vec<Vec3>) {
        let r = Nodes::range(c);
        self.pairs_from_candidates(
            c,
            nodes,
            &self.verlet.candidates[c],
            &self.verlet.near_static[r.clone()],
            p,
        );
        // A cell that once had many contacts (a squeezed start, a division) gives the slack
        // back, so the lists hold about what is in use.
        if p.capacity() > 4 * p.len().max(8) {
            p.shrink_to(2 * p.len());
        }
        // Only the friction reads the normals.
        if self.friction.coefficient == 0.0 {
            n.clear();
            n.shrink_to_fit();
            return;
        }
        let neighbours = self.mesh.topology().neighbours();
        let (x, y, z) = (&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]);
        crate::simd_dispatch!(contact_normals_body, neighbours, [x, y, z], p, n);
        if n.capacity() > 2 * n.len().max(8) {
            n.shrink_to(n.len() + n.len() / 4);
        }
    }

    /// The contacts of cell `c` within r_A from its candidates, in candidate order, then the
    /// pinned partners of the nodes flagged near them: a pure function of the positions.
    fn pairs_from_candidates(
        &self,
        c: usize,
        nodes: &Nodes,
        candidates: &[(u16, u32)],
        near_static: &[bool],
        out: &mut Vec<Pair>,
    ) {
        out.clear();
        let periods = self.domain.periods();
        let cut = self.params.attraction_range;
        let cut2 = cut * cut;
        let base = c * NODES;
        let r = Nodes::range(c);
        let own = [&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]];
        let all = [&nodes.x[..], &nodes.y[..], &nodes.z[..]];
        crate::simd_dispatch!(
            candidate_pairs_body,
            own,
            all,
            candidates,
            periods,
            cut2,
            out
        );
        if let Some(s) = &self.static_contacts {
            for (local, _) in near_static.iter().enumerate().filter(|(_, f)| **f) {
                let i = base + local;
                s.pairs_near(
                    local as u16,
                    [nodes.x[i], nodes.y[i], nodes.z[i]],
                    cut,
                    &self.domain,
                    out,
                );
            }
        }
    }

    /// Whether the candidate list still covers every pair within r_A, and if not, why.
    fn list_is_stale(&self, nodes: &Nodes) -> Staleness {
        let v = &self.verlet;
        if v.reference.len() != nodes.len() || v.candidates.len() != nodes.cells() {
            return Staleness::Resized;
        }
        if 0.5 * v.skin - v.reference_slack <= 0.0 {
            return Staleness::Moved(Vec::new(), Vec::new());
        }
        let largest: Vec<f64> = (0..nodes.cells())
            .into_par_iter()
            .map(|c| self.largest_move(c, nodes))
            .collect();
        self.staleness_of(largest)
    }

    /// The staleness of the list given each cell's [`CellSim3dField::largest_move`].
    fn staleness_of(&self, largest: Vec<f64>) -> Staleness {
        let v = &self.verlet;
        let allowed = 0.5 * v.skin - v.reference_slack;
        // NaN positions force a full rebuild.
        if allowed <= 0.0 || largest.iter().any(|m| m.is_nan()) {
            return Staleness::Moved(Vec::new(), Vec::new());
        }
        let limit = allowed * allowed;
        let moved: Vec<usize> = (0..largest.len()).filter(|&c| largest[c] > limit).collect();
        if moved.is_empty() {
            Staleness::Fresh
        } else {
            Staleness::Moved(moved, largest)
        }
    }

    /// The largest squared displacement of a node of cell `c` from its reference (NaN where
    /// a position is not a number). Along periodic axes the displacement is taken to the
    /// nearest image (to within a tie at half a period, where either is as far).
    fn largest_move(&self, c: usize, nodes: &Nodes) -> f64 {
        let r = Nodes::range(c);
        let xyz = [
            &nodes.x[r.clone()],
            &nodes.y[r.clone()],
            &nodes.z[r.clone()],
        ];
        let periods = self.domain.periods();
        crate::simd_dispatch!(largest_move_body, xyz, &self.verlet.reference[r], periods)
    }

    /// Updates the candidate list in place after the cells `changed` got new nodes (see
    /// [`CellSim3dField::prepare_changed`]); returns the cells whose pairs must be refreshed, or
    /// `None` where the list cannot be updated.
    ///
    /// A changed node's reference is where it is now; every other node is within half the skin
    /// of its own reference (checked), so a partner of a changed node that can come within r_A
    /// while the list stays fresh is now within `r_A + 1.5 skin` of it. Partners the grid holds
    /// at their references are searched around the changed node's bucket; nodes changed since
    /// the last build (not in the grid where they are) are checked directly, cell by cell
    /// within reach of their bounding boxes. The lists stay symmetric and sorted, so the pairs
    /// filtered from them are a full build's, in its order.
    ///
    /// `moves`, where given, holds every cell's [`CellSim3dField::largest_move`] for the
    /// present positions and references: only the changed cells' are then computed anew.
    fn update_candidates(
        &mut self,
        nodes: &Nodes,
        changed: &[usize],
        moves: Option<Vec<f64>>,
    ) -> Option<Vec<bool>> {
        let cells = nodes.cells();
        let old = self.verlet.candidates.len();
        if old == 0 || cells < old || self.verlet.reference.len() != old * NODES {
            return None;
        }
        let mut is_changed = vec![false; cells];
        for &c in changed {
            *is_changed.get_mut(c)? = true;
        }
        if is_changed[old..].iter().any(|c| !c) {
            return None;
        }
        let changed: Vec<usize> = (0..cells).filter(|&c| is_changed[c]).collect();
        // The changed nodes' references: where they are now. The mothers' lists name the
        // neighbours that hold entries for the old nodes.
        let v = &mut self.verlet;
        let mut touched = vec![false; cells];
        for &c in changed.iter().filter(|&&c| c < old) {
            for &(_, j) in &v.candidates[c] {
                touched[j as usize / NODES] = true;
            }
        }
        v.candidates.resize_with(cells, Vec::new);
        v.reference.resize(cells * NODES, [0.0; 3]);
        let mut largest = 0.0f64;
        for &c in &changed {
            for i in Nodes::range(c) {
                let p = [nodes.x[i], nodes.y[i], nodes.z[i]];
                v.reference[i] = p.map(|x| x as f32);
                largest = p.iter().fold(largest, |m, x| m.max(x.abs()));
            }
        }
        v.reference_slack = v
            .reference_slack
            .max(3f64.sqrt() * largest * 2f64.powi(-23));
        let staleness = match moves {
            Some(mut moves) if moves.len() == cells => {
                for &c in &changed {
                    moves[c] = self.largest_move(c, nodes);
                }
                self.staleness_of(moves)
            }
            _ => self.list_is_stale(nodes),
        };
        if !matches!(staleness, Staleness::Fresh) {
            return None;
        }
        let v = &mut self.verlet;
        v.recent.resize(cells, false);
        for &c in &changed {
            v.recent[c] = true;
        }
        let boxes: Vec<(usize, [f64; 3], f64)> = (0..cells)
            .filter(|&c| self.verlet.recent[c])
            .map(|c| {
                let (centre, radius) = bounding_sphere(nodes, c);
                (c, centre, radius)
            })
            .collect();
        let found: Vec<(CandidateList, Vec<bool>, u64)> = changed
            .par_iter()
            .map(|&c| self.changed_candidates(c, nodes, &boxes))
            .collect();
        let checks = found.iter().map(|f| f.2).sum::<u64>();
        // Every new candidate of a changed cell, seen from its partner's side.
        let mut incoming: Vec<CandidateList> = vec![Vec::new(); cells];
        for (&c, (list, _, _)) in changed.iter().zip(&found) {
            for &(local, j) in list {
                let other = j as usize / NODES;
                if !is_changed[other] {
                    touched[other] = true;
                    incoming[other].push((
                        (j as usize % NODES) as u16,
                        (c * NODES) as u32 + local as u32,
                    ));
                }
            }
        }
        let v = &mut self.verlet;
        v.candidates
            .par_iter_mut()
            .zip(incoming.par_iter_mut())
            .enumerate()
            .filter(|(c, _)| touched[*c] && !is_changed[*c])
            .for_each(|(_, (list, add))| {
                list.retain(|&(_, j)| !is_changed[j as usize / NODES]);
                list.append(add);
                list.sort_unstable();
                list.dedup();
            });
        v.near_static.resize(cells * NODES, false);
        for (&c, (list, flags, _)) in changed.iter().zip(found) {
            v.candidates[c] = list;
            v.near_static[Nodes::range(c)].copy_from_slice(&flags);
            touched[c] = true;
        }
        v.candidate_count = v.candidates.iter().map(|c| c.len() as u64).sum();
        v.build_checks += checks;
        Some(touched)
    }

    /// Candidates of the changed cell `c` (see [`CellSim3dField::update_candidates`]), sorted
    /// by (node, partner), for each node whether a pinned partner is within `r_A + skin`, and
    /// the number of nodes looked at.
    fn changed_candidates(
        &self,
        c: usize,
        nodes: &Nodes,
        recent: &[(usize, [f64; 3], f64)],
    ) -> (CandidateList, Vec<bool>, u64) {
        let periods = self.domain.periods();
        let skin = self.verlet.skin;
        let cut = self.params.attraction_range + skin;
        let reach = cut + 0.5 * skin;
        let reach2 = reach * reach;
        let (centre, radius) = bounding_sphere(nodes, c);
        let near_recent: Vec<usize> = recent
            .iter()
            .filter(|&&(r, rc, rr)| {
                let d: [f64; 3] =
                    std::array::from_fn(|a| minimum_image(centre[a] - rc[a], periods[a]));
                r != c && (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() <= radius + rr + reach
            })
            .map(|&(r, _, _)| r)
            .collect();
        let mut out = Vec::new();
        let mut flags = vec![false; NODES];
        let mut scratch = Vec::new();
        let mut checks = 0;
        let own = Nodes::range(c);
        for i in own.clone() {
            let (xi, yi, zi) = (nodes.x[i], nodes.y[i], nodes.z[i]);
            let local = (i - own.start) as u16;
            let first = out.len();
            let mut check = |j: usize| {
                checks += 1;
                let dx = minimum_image(xi - nodes.x[j], periods[0]);
                let dy = minimum_image(yi - nodes.y[j], periods[1]);
                let dz = minimum_image(zi - nodes.z[j], periods[2]);
                if dx * dx + dy * dy + dz * dz < reach2 {
                    out.push((local, j as u32));
                }
            };
            self.grid
                .for_each_near(self.grid.bucket_index([xi, yi, zi]), |items| {
                    for &j in items {
                        if !self.verlet.recent[j as usize / NODES] {
                            check(j as usize);
                        }
                    }
                });
            for &r in &near_recent {
                Nodes::range(r).for_each(&mut check);
            }
            out[first..].sort_unstable();
            if let Some(s) = &self.static_contacts {
                scratch.clear();
                s.pairs_near(local, [xi, yi, zi], cut, &self.domain, &mut scratch);
                flags[local as usize] = !scratch.is_empty();
            }
        }
        (out, flags, checks)
    }

    fn rebuild_candidates(&mut self, nodes: &Nodes) {
        let cut = self.params.attraction_range + self.verlet.skin;
        self.grid
            .rebuild(&self.domain, cut, &nodes.x, &nodes.y, &nodes.z);
        let mut candidates = std::mem::take(&mut self.verlet.candidates);
        let mut near = std::mem::take(&mut self.verlet.near_static);
        candidates.resize_with(nodes.cells(), Vec::new);
        candidates.truncate(nodes.cells());
        near.clear();
        near.resize(nodes.len(), false);
        self.verlet.build_checks = candidates
            .par_iter_mut()
            .zip(near.par_chunks_mut(NODES))
            .enumerate()
            .map(|(c, (cand, flags))| self.find_candidates(c, nodes, cut, cand, flags))
            .sum();
        self.verlet.candidate_count = candidates.iter().map(|c| c.len() as u64).sum();
        self.verlet.candidates = candidates;
        self.verlet.near_static = near;
        self.verlet.reference.clear();
        self.verlet.reference.extend(
            (0..nodes.len()).map(|i| [nodes.x[i] as f32, nodes.y[i] as f32, nodes.z[i] as f32]),
        );
        // Rounding to f32 moves a coordinate by at most |x| 2^-24; twice that per axis, over
        // three axes, also covers the rounding of the f64 subtraction in the staleness test.
        let largest = [&nodes.x, &nodes.y, &nodes.z]
            .iter()
            .flat_map(|a| a.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        self.verlet.reference_slack = 3f64.sqrt() * largest * 2f64.powi(-23);
        self.verlet.builds += 1;
        self.verlet.uses = 0;
        self.verlet.recent.clear();
        self.verlet.recent.resize(nodes.cells(), false);
    }
}

/// The outward normals of the nodes of `pairs` (one cell's contacts, grouped by node) at the
/// positions `[x, y, z]` of the cell: one per run of equal [`Pair::node`], in order, each
/// [`cellsim_mesh::geometry::node_normal`] to the bit. The arms of a block of nodes are
/// gathered first, then their normals computed side by side.
pub fn contact_normals(
    neighbours: &[[u16; 3]],
    xyz: [&[f64]; 3],
    pairs: &[Pair],
    out: &mut Vec<Vec3>,
) {
    crate::simd_dispatch!(contact_normals_body, neighbours, xyz, pairs, out)
}

#[inline(always)]
fn contact_normals_body(
    neighbours: &[[u16; 3]],
    [x, y, z]: [&[f64]; 3],
    pairs: &[Pair],
    out: &mut Vec<Vec3>,
) {
    const BLOCK: usize = 32;
    out.clear();
    let runs = 1 + pairs.windows(2).filter(|w| w[0].node != w[1].node).count();
    out.reserve_exact(runs.min(pairs.len()));
    let mut nodes = [0u16; BLOCK];
    let mut filled = 0;
    let flush = |nodes: &[u16], out: &mut Vec<Vec3>| {
        let mut arms = [[[0.0f64; BLOCK]; 3]; 2];
        for (l, &i) in nodes.iter().enumerate() {
            let [n0, n1, n2] = neighbours[i as usize].map(usize::from);
            for (a, axis) in [x, y, z].into_iter().enumerate() {
                arms[0][a][l] = axis[n1] - axis[n0];
                arms[1][a][l] = axis[n2] - axis[n0];
            }
        }
        let mut normal = [[0.0f64; BLOCK]; 3];
        for l in 0..BLOCK {
            let a = [arms[0][0][l], arms[0][1][l], arms[0][2][l]];
            let b = [arms[1][0][l], arms[1][1][l], arms[1][2][l]];
            let n = cellsim_mesh::geometry::normal_from_arms(a, b);
            for k in 0..3 {
                normal[k][l] = n[k];
            }
        }
        out.extend((0..nodes.len()).map(|l| [normal[0][l], normal[1][l], normal[2][l]]));
    };
    let mut last = None;
    for p in pairs {
        if last == Some(p.node) {
            continue;
        }
        last = Some(p.node);
        nodes[filled] = p.node;
        filled += 1;
        if filled == BLOCK {
            flush(&nodes, out);
            filled = 0;
        }
    }
    flush(&nodes[..filled], out);
}

/// The largest squared distance of the nodes at `[x, y, z]` (at most [`NODES`]) from their
/// `reference`s (NaN if any is NaN), with the displacement along an axis of period `p > 0`
/// taken as `d - p floor(d / p + 1/2)`: one axis at a time over the nodes, without branches,
/// so that the loops run several nodes at once.
#[inline(always)]
fn largest_move_body(xyz: [&[f64]; 3], reference: &[[f32; 3]], periods: [f64; 3]) -> f64 {
    let n = xyz[0].len().min(reference.len()).min(NODES);
    let mut d2 = [0.0f64; NODES];
    for (a, (x, p)) in xyz.into_iter().zip(periods).enumerate() {
        let (x, r) = (&x[..n], &reference[..n]);
        if p > 0.0 {
            let inv = 1.0 / p;
            for i in 0..n {
                let d = x[i] - f64::from(r[i][a]);
                let d = d - p * (d * inv + 0.5).floor();
                d2[i] += d * d;
            }
        } else {
            for i in 0..n {
                let d = x[i] - f64::from(r[i][a]);
                d2[i] += d * d;
            }
        }
    }
    let mut largest = 0.0f64;
    let mut nan = false;
    for &v in &d2[..n] {
        nan |= v.is_nan();
        largest = if v > largest { v } else { largest };
    }
    if nan { f64::NAN } else { largest }
}

/// Appends to `out` the values `f` makes of `items` that it says to keep, in order, without a
/// branch per item (where about as many are kept as not, a branch would be mispredicted
/// often): every value goes into a small buffer and the count advances only for kept ones.
#[inline(always)]
fn keep_where<I: Copy, T: Copy>(
    items: &[I],
    out: &mut Vec<T>,
    zero: T,
    mut f: impl FnMut(I) -> (T, bool),
) {
    const CHUNK: usize = 64;
    let mut kept = [zero; CHUNK];
    for chunk in items.chunks(CHUNK) {
        let mut n = 0;
        for &item in chunk {
            let (value, keep) = f(item);
            // n < CHUNK: it counts the kept items of this chunk before this one.
            kept[n % CHUNK] = value;
            n += usize::from(keep);
        }
        out.extend_from_slice(&kept[..n]);
    }
}

/// The candidates `(local node, partner)` of one cell closer than `sqrt(cut2)`, appended to
/// `out` in candidate order with their minimum-image displacements: the coordinates are
/// gathered a block at a time, the displacements and distances computed side by side, and the
/// block compacted without a branch per candidate. `own` holds the cell's coordinates, `all`
/// every node's.
#[inline(always)]
fn candidate_pairs_body(
    own: [&[f64]; 3],
    all: [&[f64]; 3],
    candidates: &[(u16, u32)],
    periods: [f64; 3],
    cut2: f64,
    out: &mut Vec<Pair>,
) {
    const BLOCK: usize = 64;
    // Slices of equal lengths, so that one bounds check covers the three axes.
    let own = own.map(|a| &a[..NODES]);
    let all = all.map(|a| &a[..all[0].len()]);
    let zero = Pair {
        node: 0,
        other: 0,
        d: [0.0; 3],
    };
    // The buffers serve every block; lanes a short last block does not fill keep earlier
    // values (minimum images already), which only the rare test for a periodic image reads.
    let mut d = [[0.0f64; BLOCK]; 3];
    let mut keep = [0usize; BLOCK];
    let mut kept = [zero; BLOCK];
    for chunk in candidates.chunks(BLOCK) {
        for (l, &(i, j)) in chunk.iter().enumerate() {
            let (i, j) = (usize::from(i), j as usize);
            for a in 0..3 {
                d[a][l] = own[a][i] - all[a][j];
            }
        }
        // Displacements past half a period are rare (cells across a periodic boundary): a
        // block with one takes the minimum image of every entry, the identity for the rest.
        for (d, &period) in d.iter_mut().zip(&periods) {
            if period > 0.0 {
                let half = 0.5 * period;
                if d.iter().fold(false, |any, &v| any | (v.abs() >= half)) {
                    d.iter_mut().for_each(|v| *v = minimum_image(*v, period));
                }
            }
        }
        for (l, k) in keep.iter_mut().enumerate() {
            let r2 = d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l];
            *k = usize::from(r2 < cut2);
        }
        let mut n = 0;
        for (l, &(node, other)) in chunk.iter().enumerate() {
            // n <= l < BLOCK: it counts the kept candidates before this one.
            kept[n.min(l)] = Pair {
                node,
                other,
                d: [d[0][l], d[1][l], d[2][l]],
            };
            n += keep[l];
        }
        out.extend_from_slice(&kept[..n]);
    }
}

/// The centre of cell `c`'s bounding box and the radius of the sphere about it that holds the
/// cell's nodes.
fn bounding_sphere(nodes: &Nodes, c: usize) -> ([f64; 3], f64) {
    let r = Nodes::range(c);
    let axes = [&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]];
    let span = axes.map(|a| {
        a.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    });
    let centre = span.map(|(lo, hi)| 0.5 * (lo + hi));
    let radius = span
        .iter()
        .map(|(lo, hi)| 0.5 * (hi - lo))
        .map(|h| h * h)
        .sum::<f64>()
        .sqrt();
    (centre, radius)
}

/// Heap bytes of a list of per-cell lists: their elements' capacity and their headers.
fn nested_bytes<T>(lists: &Vec<Vec<T>>) -> usize {
    lists
        .iter()
        .map(|l| l.capacity() * std::mem::size_of::<T>())
        .sum::<usize>()
        + lists.capacity() * std::mem::size_of::<Vec<T>>()
}

/// Runs `f` in parallel on every cell's slices of `out`.
fn per_cell_forces(out: &mut ForceBuffer, f: impl Fn(usize, CellForces<'_>) + Sync + Send) {
    out.fx
        .par_chunks_mut(NODES)
        .zip(out.fy.par_chunks_mut(NODES))
        .zip(out.fz.par_chunks_mut(NODES))
        .enumerate()
        .for_each(|(c, ((fx, fy), fz))| f(c, CellForces { fx, fy, fz }));
}

/// Zeroes a cell's forces (done per cell, while its slices are in cache).
#[inline]
fn zero(f: &mut CellForces<'_>) {
    for v in [&mut *f.fx, &mut *f.fy, &mut *f.fz] {
        v.fill(0.0);
    }
}

/// The state of the candidate list before a step's pairs are taken from it.
enum Staleness {
    /// Every pair within r_A is among the candidates.
    Fresh,
    /// Some node has moved more than half the skin since the list was built: the nodes of
    /// the cells named first (none named: any node, or a position that is not a number), with
    /// every cell's [`CellSim3dField::largest_move`].
    Moved(Vec<usize>, Vec<f64>),
    /// The cells (and their nodes) are not those the list was built for.
    Resized,
}

/// Every conservative term on one cell, in the fixed order of the model.
#[inline(always)]
fn conservative_cell_body(field: &CellSim3dField, c: &CellContext<'_>, f: &mut CellForces<'_>) {
    if field.params.angle_stiffness != 0.0 {
        terms::add_bonds_and_angles(&field.bonds, &field.angles, c, f);
    } else {
        field.bonds.add_forces(c, f);
    }
    match field.params.pressure_model {
        PressureModel::Radial => field.radial.add_forces(c, f),
        PressureModel::RadialBalanced => field.radial.add_balanced_forces(c, f),
        PressureModel::Surface => SurfacePressure.add_forces(c, f),
    }
    field.contact.add_forces(c, f);
    field.walls.add_forces(c, f);
}

/// Every dissipative term on one cell (terms with a zero coefficient are skipped).
#[inline(always)]
fn dissipative_cell_body(field: &CellSim3dField, c: &CellContext<'_>, f: &mut CellForces<'_>) {
    own_dissipative_body(field, [c.vx, c.vy, c.vz], f);
    pair_dissipative_body(field, c, f);
}

/// The dissipative terms that read only the cell's own velocities, in the model's order.
#[inline(always)]
fn own_dissipative_body(field: &CellSim3dField, v: [&[f64]; 3], f: &mut CellForces<'_>) {
    if field.damping.coefficient != 0.0 {
        let bonded = field.mesh.topology().bonded_neighbours();
        field.damping.add_by_vertex(bonded, v, f);
    }
    if field.drag.coefficient != 0.0 {
        field.drag.add_from(v, f);
    }
}

/// The dissipative terms of the contact pairs, added after the others.
#[inline(always)]
fn pair_dissipative_body(field: &CellSim3dField, c: &CellContext<'_>, f: &mut CellForces<'_>) {
    if field.friction.coefficient != 0.0 {
        field.friction.add_forces(c, f);
    }
}

impl ForceField for CellSim3dField {
    fn prepare(&mut self, nodes: &Nodes, _centres: &[Vec3]) {
        let (mut pairs, mut normals) = self.take_pairs(nodes);
        pairs
            .par_iter_mut()
            .zip(normals.par_iter_mut())
            .enumerate()
            .for_each(|(c, (p, n))| self.refresh_pairs(c, nodes, p, n));
        self.pairs = pairs;
        self.normals = normals;
    }

    /// One pass over the cells: each cell's contact pairs, then its conservative and its
    /// dissipative forces (each cell's forces read only its own pairs).
    fn prepare_and_forces(
        &mut self,
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        conservative: &mut ForceBuffer,
        dissipative: &mut ForceBuffer,
    ) {
        let (mut pairs, mut normals) = self.take_pairs(nodes);
        conservative.resize(nodes.len());
        dissipative.resize(nodes.len());
        let this = &*self;
        pairs
            .par_iter_mut()
            .zip(normals.par_iter_mut())
            .zip(conservative.fx.par_chunks_mut(NODES))
            .zip(conservative.fy.par_chunks_mut(NODES))
            .zip(conservative.fz.par_chunks_mut(NODES))
            .zip(dissipative.fx.par_chunks_mut(NODES))
            .zip(dissipative.fy.par_chunks_mut(NODES))
            .zip(dissipative.fz.par_chunks_mut(NODES))
            .enumerate()
            .for_each(|(c, (((((((p, n), cx), cy), cz), dx), dy), dz))| {
                this.refresh_pairs(c, nodes, p, n);
                // Zeroed here, while the cell's slices are in cache.
                for v in [&mut *cx, &mut *cy, &mut *cz, &mut *dx, &mut *dy, &mut *dz] {
                    v.fill(0.0);
                }
                let ctx = this.context_with_pairs(c, nodes, centres, pressures[c], (p, n));
                this.conservative_cell(
                    &ctx,
                    &mut CellForces {
                        fx: cx,
                        fy: cy,
                        fz: cz,
                    },
                );
                let ctx = this.context_with_pairs(c, nodes, centres, 0.0, (p, n));
                this.dissipative_cell(
                    &ctx,
                    &mut CellForces {
                        fx: dx,
                        fy: dy,
                        fz: dz,
                    },
                );
            });
        self.pairs = pairs;
        self.normals = normals;
    }

    fn conservative(
        &self,
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        out: &mut ForceBuffer,
    ) {
        out.resize(nodes.len());
        per_cell_forces(out, |c, mut f| {
            zero(&mut f);
            let ctx = self.context(c, nodes, centres, pressures[c]);
            self.conservative_cell(&ctx, &mut f);
        });
    }

    fn splits_dissipative(&self) -> bool {
        true
    }

    fn own_dissipative(&self, _c: usize, v: [&[f64]; 3], out: &mut CellForces<'_>) {
        zero(out);
        crate::simd_dispatch!(own_dissipative_body, self, v, out)
    }

    fn add_pair_dissipative(&self, nodes: &Nodes, centres: &[Vec3], out: &mut ForceBuffer) {
        if self.friction.coefficient == 0.0 {
            return;
        }
        per_cell_forces(out, |c, mut f| {
            if self.pairs[c].is_empty() {
                return;
            }
            let ctx = self.context(c, nodes, centres, 0.0);
            let f = &mut f;
            crate::simd_dispatch!(pair_dissipative_body, self, &ctx, f)
        });
    }

    fn dissipative(&self, nodes: &Nodes, centres: &[Vec3], out: &mut ForceBuffer) {
        out.resize(nodes.len());
        per_cell_forces(out, |c, mut f| {
            zero(&mut f);
            let ctx = self.context(c, nodes, centres, 0.0);
            self.dissipative_cell(&ctx, &mut f);
        });
    }

    fn refresh_cells(
        &self,
        cells: &[usize],
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        conservative: &mut ForceBuffer,
        dissipative: &mut ForceBuffer,
    ) {
        let fresh: Vec<[[f64; NODES]; 6]> = cells
            .par_iter()
            .map(|&c| {
                let ctx = self.context(c, nodes, centres, pressures[c]);
                let mut b = [[0.0; NODES]; 6];
                let [b0, b1, b2, b3, b4, b5] = &mut b;
                self.conservative_cell(
                    &ctx,
                    &mut CellForces {
                        fx: b0,
                        fy: b1,
                        fz: b2,
                    },
                );
                self.dissipative_cell(
                    &ctx,
                    &mut CellForces {
                        fx: b3,
                        fy: b4,
                        fz: b5,
                    },
                );
                b
            })
            .collect();
        for (&c, b) in cells.iter().zip(&fresh) {
            let r = Nodes::range(c);
            conservative.fx[r.clone()].copy_from_slice(&b[0]);
            conservative.fy[r.clone()].copy_from_slice(&b[1]);
            conservative.fz[r.clone()].copy_from_slice(&b[2]);
            dissipative.fx[r.clone()].copy_from_slice(&b[3]);
            dissipative.fy[r.clone()].copy_from_slice(&b[4]);
            dissipative.fz[r].copy_from_slice(&b[5]);
        }
    }
}
