//! The composed CellSim3D field: every term of the model in a fixed order, over the contact
//! pairs the search keeps.

use std::sync::Arc;

use cellsim_mesh::{CellMesh, NODES, Vec3};
use rayon::prelude::*;

use crate::contacts::ContactSearch;

mod setup;
use crate::terms::{
    self, AngleSpring, BondSpring, ConservativeTerm, Contact, DissipativeTerm, DrivingTerm,
    InternalDamping, MediumDrag, MembraneFriction, RadialPressure, SurfacePressure, Walls,
};
use crate::{
    CellContext, CellForces, CellTypeParams, Domain, ForceBuffer, ForceField, ForceParams, Nodes,
    Pair, PressureModel, Shear,
};

/// Terms a caller adds to the model's ([`CellSim3dField::with_conservative_term`],
/// [`CellSim3dField::with_dissipative_term`]), evaluated after the model's terms of their kind,
/// in the order they were added.
#[derive(Clone, Default)]
struct ExtraTerms {
    conservative: Vec<Arc<dyn ConservativeTerm + Send>>,
    dissipative: Vec<Arc<dyn DissipativeTerm + Send>>,
}

impl std::fmt::Debug for ExtraTerms {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExtraTerms")
            .field(
                "conservative",
                &self
                    .conservative
                    .iter()
                    .map(|t| t.name())
                    .collect::<Vec<_>>(),
            )
            .field(
                "dissipative",
                &self
                    .dissipative
                    .iter()
                    .map(|t| t.name())
                    .collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// The terms whose parameters differ between cell types ([`CellTypeParams`]): the rest shape
/// (through the type's mesh), the bonds, the medium drag and the membrane friction.
#[derive(Clone, Debug)]
struct TypeTerms {
    mesh: Arc<CellMesh>,
    bonds: BondSpring,
    drag: MediumDrag,
    friction: MembraneFriction,
}

impl TypeTerms {
    fn new(mesh: &Arc<CellMesh>, t: &CellTypeParams) -> TypeTerms {
        TypeTerms {
            // Type 0 (and any type of the mesh's own size) shares the mesh itself.
            mesh: if t.size == 1.0 {
                mesh.clone()
            } else {
                Arc::new(mesh.scaled(t.size))
            },
            bonds: BondSpring {
                stiffness: t.bond_stiffness,
            },
            drag: MediumDrag {
                coefficient: t.medium_drag,
            },
            friction: MembraneFriction {
                coefficient: t.membrane_friction,
            },
        }
    }
}

/// The CellSim3D force field: every term of the model composed in a fixed order, and any terms
/// of the caller's own after them.
#[derive(Clone, Debug)]
pub struct CellSim3dField {
    mesh: Arc<CellMesh>,
    params: ForceParams,
    /// Type 0 (from `params`), then the types of [`CellSim3dField::with_cell_types`].
    types: Vec<TypeTerms>,
    angles: AngleSpring,
    radial: RadialPressure,
    contact: Contact,
    walls: Walls,
    damping: InternalDamping,
    contacts: ContactSearch,
    extra: ExtraTerms,
    /// The Lees–Edwards shear rate γ̇ (0: none).
    shear_rate: f64,
}

impl CellSim3dField {
    /// Builds the field.
    pub fn new(mesh: Arc<CellMesh>, params: ForceParams, domain: Domain) -> CellSim3dField {
        CellSim3dField {
            types: vec![TypeTerms::new(&mesh, &CellTypeParams::of(&params))],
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
            contacts: ContactSearch::new(
                mesh.clone(),
                params.attraction_range,
                domain,
                params.membrane_friction != 0.0,
            ),
            mesh,
            params,
            extra: ExtraTerms::default(),
            shear_rate: 0.0,
        }
    }

    /// The terms of cell `c`'s type.
    #[inline(always)]
    fn terms_of(&self, nodes: &Nodes, c: usize) -> &TypeTerms {
        &self.types[nodes.kind(c)]
    }

    /// Whether any type has inter-membrane friction.
    fn any_friction(&self) -> bool {
        self.types.iter().any(|t| t.friction.coefficient != 0.0)
    }

    /// The context of cell `c` as seen by the terms (valid after [`ForceField::prepare`]).
    pub fn context<'a>(
        &'a self,
        c: usize,
        nodes: &'a Nodes,
        centres: &[Vec3],
        pressure: f64,
    ) -> CellContext<'a> {
        let t = self.terms_of(nodes, c);
        self.context_with_pairs(t, c, nodes, centres, pressure, self.contacts.cell(c))
    }

    /// The context of cell `c`, of the type whose terms are `t`, with the contact pairs `pairs`
    /// and their node normals.
    fn context_with_pairs<'a>(
        &'a self,
        t: &'a TypeTerms,
        c: usize,
        nodes: &'a Nodes,
        centres: &[Vec3],
        pressure: f64,
        (pairs, normals): (&'a [Pair], &'a [Vec3]),
    ) -> CellContext<'a> {
        let r = Nodes::range(c);
        CellContext {
            mesh: &t.mesh,
            domain: self.contacts.domain(),
            x: &nodes.x[r.clone()],
            y: &nodes.y[r.clone()],
            z: &nodes.z[r.clone()],
            vx: &nodes.vx[r.clone()],
            vy: &nodes.vy[r.clone()],
            vz: &nodes.vz[r.clone()],
            all_x: &nodes.x,
            all_vx: &nodes.vx,
            all_vy: &nodes.vy,
            all_vz: &nodes.vz,
            centre: centres[c],
            pressure,
            shear: self.contacts.shear_ref(),
            pairs,
            normals,
        }
    }

    fn conservative_cell(&self, t: &TypeTerms, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        crate::simd_dispatch!(conservative_cell_body, self, t, c, f)
    }

    fn dissipative_cell(&self, t: &TypeTerms, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        crate::simd_dispatch!(dissipative_cell_body, self, t, c, f)
    }

    /// Conservative energies of all cells, by term, summed in cell order:
    /// `[bonds, angles, surface pressure (-PV; 0 for the radial model), contacts, walls]`.
    pub fn energies(&self, nodes: &Nodes, centres: &[Vec3], pressures: &[f64]) -> [f64; 5] {
        let per_cell: Vec<[f64; 5]> = (0..nodes.cells())
            .into_par_iter()
            .map(|c| {
                let ctx = self.context(c, nodes, centres, pressures[c]);
                [
                    self.terms_of(nodes, c).bonds.energy(&ctx),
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

#[inline(always)]
fn conservative_cell_body(
    field: &CellSim3dField,
    t: &TypeTerms,
    c: &CellContext<'_>,
    f: &mut CellForces<'_>,
) {
    if field.params.angle_stiffness != 0.0 {
        terms::add_bonds_and_angles(&t.bonds, &field.angles, c, f);
    } else {
        t.bonds.add_forces(c, f);
    }
    match field.params.pressure_model {
        PressureModel::Radial => field.radial.add_forces(c, f),
        PressureModel::RadialBalanced => field.radial.add_balanced_forces(c, f),
        PressureModel::Surface => SurfacePressure.add_forces(c, f),
    }
    field.contact.add_forces(c, f);
    field.walls.add_forces(c, f);
    for t in &field.extra.conservative {
        t.add_forces(c, f);
    }
}

/// Every dissipative term on one cell (terms with a zero coefficient are skipped).
#[inline(always)]
fn dissipative_cell_body(
    field: &CellSim3dField,
    t: &TypeTerms,
    c: &CellContext<'_>,
    f: &mut CellForces<'_>,
) {
    own_dissipative_body(field, t, [c.vx, c.vy, c.vz], f);
    pair_dissipative_body(field, t, c, f);
}

/// The dissipative terms that read only the cell's own velocities, in the model's order.
#[inline(always)]
fn own_dissipative_body(
    field: &CellSim3dField,
    t: &TypeTerms,
    v: [&[f64]; 3],
    f: &mut CellForces<'_>,
) {
    if field.damping.coefficient != 0.0 {
        let bonded = field.mesh.topology().bonded_neighbours();
        field.damping.add_by_vertex(bonded, v, f);
    }
    if t.drag.coefficient != 0.0 {
        t.drag.add_from(v, f);
    }
}

/// The dissipative terms of the contact pairs, added after the others.
#[inline(always)]
fn pair_dissipative_body(
    field: &CellSim3dField,
    t: &TypeTerms,
    c: &CellContext<'_>,
    f: &mut CellForces<'_>,
) {
    if t.friction.coefficient != 0.0 {
        t.friction.add_forces(c, f);
    }
    for t in &field.extra.dissipative {
        t.add_forces(c, f);
    }
}

impl ForceField for CellSim3dField {
    fn prepare(&mut self, nodes: &Nodes, _centres: &[Vec3]) {
        self.contacts.prepare(nodes);
    }

    /// Sets the Lees–Edwards offset to `γ̇ L_x t` (modulo `L_y`) where the field is sheared
    /// ([`CellSim3dField::with_shear_rate`]); nothing otherwise.
    fn set_time(&mut self, t: f64) {
        if self.shear_rate != 0.0 {
            let shear = Shear::at(self.shear_rate, self.contacts.domain(), t);
            self.contacts.set_shear(shear);
        }
    }

    /// The largest squared move of the cell's nodes from the contact list's reference
    /// positions (NaN where the list has none for the cell): what the list's staleness test
    /// computes.
    fn cell_motion(&self, c: usize, xyz: [&[f64]; 3]) -> Option<f64> {
        Some(self.contacts.largest_move_of(c, xyz))
    }

    /// One pass over the cells: each cell's contact pairs, then its conservative and its
    /// dissipative forces (each cell's forces read only its own pairs). The motions, where
    /// given for every cell, are the contact list's staleness test.
    fn prepare_and_forces_with_motions(
        &mut self,
        motions: &[f64],
        nodes: &Nodes,
        centres: &[Vec3],
        pressures: &[f64],
        conservative: &mut ForceBuffer,
        dissipative: &mut ForceBuffer,
    ) {
        let (mut pairs, mut normals) = self.contacts.take_pairs(nodes, Some(motions));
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
                this.contacts.refresh_pairs(c, nodes, p, n);
                // Zeroed here, while the cell's slices are in cache.
                for v in [&mut *cx, &mut *cy, &mut *cz, &mut *dx, &mut *dy, &mut *dz] {
                    v.fill(0.0);
                }
                let t = this.terms_of(nodes, c);
                let ctx = this.context_with_pairs(t, c, nodes, centres, pressures[c], (p, n));
                this.conservative_cell(
                    t,
                    &ctx,
                    &mut CellForces {
                        fx: cx,
                        fy: cy,
                        fz: cz,
                    },
                );
                let ctx = this.context_with_pairs(t, c, nodes, centres, 0.0, (p, n));
                this.dissipative_cell(
                    t,
                    &ctx,
                    &mut CellForces {
                        fx: dx,
                        fy: dy,
                        fz: dz,
                    },
                );
            });
        self.contacts.put_back(pairs, normals);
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
            self.conservative_cell(self.terms_of(nodes, c), &ctx, &mut f);
        });
    }

    fn splits_dissipative(&self) -> bool {
        true
    }

    fn own_dissipative(&self, _c: usize, kind: usize, v: [&[f64]; 3], out: &mut CellForces<'_>) {
        zero(out);
        let t = &self.types[kind];
        crate::simd_dispatch!(own_dissipative_body, self, t, v, out)
    }

    fn add_pair_dissipative(&self, nodes: &Nodes, centres: &[Vec3], out: &mut ForceBuffer) {
        let extra = !self.extra.dissipative.is_empty();
        if !self.any_friction() && !extra {
            return;
        }
        per_cell_forces(out, |c, mut f| {
            if self.contacts.pairs()[c].is_empty() && !extra {
                return;
            }
            let t = self.terms_of(nodes, c);
            let ctx = self.context_with_pairs(t, c, nodes, centres, 0.0, self.contacts.cell(c));
            let f = &mut f;
            crate::simd_dispatch!(pair_dissipative_body, self, t, &ctx, f)
        });
    }

    fn dissipative(&self, nodes: &Nodes, centres: &[Vec3], out: &mut ForceBuffer) {
        out.resize(nodes.len());
        per_cell_forces(out, |c, mut f| {
            zero(&mut f);
            let ctx = self.context(c, nodes, centres, 0.0);
            self.dissipative_cell(self.terms_of(nodes, c), &ctx, &mut f);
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
                let t = self.terms_of(nodes, c);
                let mut b = [[0.0; NODES]; 6];
                let [b0, b1, b2, b3, b4, b5] = &mut b;
                self.conservative_cell(
                    t,
                    &ctx,
                    &mut CellForces {
                        fx: b0,
                        fy: b1,
                        fz: b2,
                    },
                );
                self.dissipative_cell(
                    t,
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
