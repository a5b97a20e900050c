//! The field's configuration after [`CellSim3dField::new`] (cell types, shear, the caller's own
//! terms, the Verlet skin, pinned partners), the contact search's updates after divisions,
//! reorderings and removals, and the accessors.

use std::sync::Arc;

use cellsim_mesh::{CellMesh, Vec3};
use rayon::prelude::*;

use super::{CellSim3dField, TypeTerms};
use crate::contacts::{ContactSearch, StaticContacts};
use crate::terms::{ConservativeTerm, DissipativeTerm};
use crate::{CellTypeParams, Domain, ForceField, ForceParams, Nodes, Pair, Shear};

impl CellSim3dField {
    /// Adds cell types 1, 2, ... (`types[0]` is type 1; type 0 is the field's own parameters):
    /// a cell of type `k` ([`Nodes::kind`]) has the rest shape, bond stiffness, medium drag and
    /// membrane friction of its type. The types must be valid ([`CellTypeParams::validate`]),
    /// at most 255 of them, and every cell's type one of them.
    ///
    /// # Panics
    /// When there are more than 255 types or a size is not finite and greater than 0.
    pub fn with_cell_types(mut self, types: &[CellTypeParams]) -> Self {
        assert!(types.len() < 256, "at most 255 cell types beside type 0");
        self.types.truncate(1);
        self.types
            .extend(types.iter().map(|t| TypeTerms::new(&self.mesh, t)));
        if types.iter().any(|t| t.membrane_friction != 0.0) {
            self.contacts.set_normals(true);
        }
        self
    }

    /// Number of cell types (1 + those of [`CellSim3dField::with_cell_types`]).
    pub fn cell_types(&self) -> usize {
        self.types.len()
    }

    /// Shears the domain at the rate `rate` γ̇ (per time unit; 0: no shear) with Lees–Edwards
    /// boundaries: gradient along x, flow along y. The image of the box at `x + L_x` is shifted
    /// along y by `γ̇ L_x t` and moves at `γ̇ L_x`; contacts across the x faces are found
    /// between the sheared images and their friction sees the partners' velocities with the
    /// images' (see [`crate::Shear`]). The time is set by [`ForceField::set_time`] (the
    /// integrator does it every step); until then it is 0. The domain must be periodic along x
    /// and y; pinned partners ([`CellSim3dField::with_static_contacts`]) are seen with plain
    /// periodic images.
    pub fn with_shear_rate(mut self, rate: f64) -> Result<CellSim3dField, crate::ParamError> {
        let domain = self.contacts.domain();
        let periodic = domain.axes[0].period().is_some() && domain.axes[1].period().is_some();
        if !rate.is_finite() || (rate != 0.0 && !periodic) {
            return Err(crate::ParamError {
                name: "shear_rate",
                value: rate,
                expected: "a finite number, and 0 unless the domain is periodic along x and y",
            });
        }
        self.shear_rate = rate;
        self.set_time(0.0);
        Ok(self)
    }

    /// The Lees–Edwards shear at the time last set (`None`: no shear).
    pub fn shear(&self) -> Option<Shear> {
        self.contacts.shear()
    }

    /// Adds a conservative term of the caller's own (an external field, a substrate potential),
    /// evaluated on every cell after the model's terms, in the order added; its energy is in
    /// [`CellSim3dField::extra_energies`].
    ///
    /// ```
    /// use std::sync::Arc;
    /// use cellsim_forces::{CellContext, CellForces, CellSim3dField, ConservativeTerm, Domain, ForceParams};
    /// use cellsim_mesh::CellMesh;
    ///
    /// /// A uniform force `g` along -z: energy `g z` per node.
    /// struct Gravity(f64);
    /// impl ConservativeTerm for Gravity {
    ///     fn name(&self) -> &'static str { "gravity" }
    ///     fn add_forces(&self, _c: &CellContext<'_>, f: &mut CellForces<'_>) {
    ///         f.fz.iter_mut().for_each(|v| *v -= self.0);
    ///     }
    ///     fn energy(&self, c: &CellContext<'_>) -> f64 {
    ///         self.0 * c.z.iter().sum::<f64>()
    ///     }
    /// }
    ///
    /// let mesh = Arc::new(CellMesh::c180());
    /// let field = CellSim3dField::new(mesh, ForceParams::default(), Domain::open())
    ///     .with_conservative_term(Arc::new(Gravity(0.5)));
    /// # let _ = field;
    /// ```
    pub fn with_conservative_term(mut self, term: Arc<dyn ConservativeTerm + Send>) -> Self {
        self.extra.conservative.push(term);
        self
    }

    /// Adds a dissipative term of the caller's own, evaluated on every cell after the model's
    /// dissipative terms (with the contact friction, so it may read the partners' velocities
    /// through [`crate::CellContext::all_vx`]), in the order added.
    pub fn with_dissipative_term(mut self, term: Arc<dyn DissipativeTerm + Send>) -> Self {
        self.extra.dissipative.push(term);
        self
    }

    /// The energy of each term added by [`CellSim3dField::with_conservative_term`], in the order
    /// added, summed over the cells in cell order.
    pub fn extra_energies(&self, nodes: &Nodes, centres: &[Vec3], pressures: &[f64]) -> Vec<f64> {
        self.extra
            .conservative
            .iter()
            .map(|t| {
                let per_cell: Vec<f64> = (0..nodes.cells())
                    .into_par_iter()
                    .map(|c| t.energy(&self.context(c, nodes, centres, pressures[c])))
                    .collect();
                per_cell.iter().sum()
            })
            .collect()
    }

    /// Builds the field after checking the parameters ([`ForceParams::validate`]).
    pub fn try_new(
        mesh: Arc<CellMesh>,
        params: ForceParams,
        domain: Domain,
    ) -> Result<CellSim3dField, crate::ParamError> {
        params.validate()?;
        Ok(CellSim3dField::new(mesh, params, domain))
    }

    /// Fixes the Verlet skin (length; by default it adapts between
    /// [`crate::contacts::DEFAULT_SKIN`] and 2 times that): candidate pairs are found within
    /// `r_A + skin` and reused until some node has moved more than `skin / 2`. Results do not
    /// depend on it: the pairs are exactly those within r_A, in the same order; 0 searches the
    /// grid every step.
    pub fn with_skin(mut self, skin: f64) -> CellSim3dField {
        self.contacts.set_skin(skin);
        self
    }

    /// How many times the candidate list has been rebuilt.
    pub fn list_builds(&self) -> u64 {
        self.contacts.builds()
    }

    /// How many times the candidate list has been updated in place after a division (see
    /// [`CellSim3dField::cells_changed`]) instead of rebuilt.
    pub fn list_updates(&self) -> u64 {
        self.contacts.updates()
    }

    /// How many times the candidate list has been updated in place around the few cells whose
    /// nodes had moved too far, instead of rebuilt (see [`ForceField::prepare`]).
    pub fn list_motion_updates(&self) -> u64 {
        self.contacts.motion_updates()
    }

    /// Refreshes the contact pairs after the nodes of the cells `changed` were replaced or
    /// appended (see [`ContactSearch::prepare_changed`]).
    pub fn prepare_changed(&mut self, nodes: &Nodes, _centres: &[Vec3], changed: &[usize]) {
        self.contacts.prepare_changed(nodes, changed);
    }

    /// After the nodes of the cells `changed` were replaced or appended (divisions), refreshes
    /// the contacts and returns every cell whose stored forces are stale, in increasing order:
    /// the changed cells and every cell in contact with one of them before or after the change
    /// (see [`ContactSearch::cells_changed`]). Recompute their forces with
    /// [`ForceField::refresh_cells`].
    pub fn cells_changed(&mut self, nodes: &Nodes, changed: &[usize]) -> Vec<usize> {
        self.contacts.cells_changed(nodes, changed)
    }

    /// After the cells were put in another order (every per-node array permuted by whole
    /// cells): rebuilds the contact pairs, which name their partners by index
    /// ([`ContactSearch::cells_reordered`]).
    pub fn cells_reordered(&mut self, nodes: &Nodes) {
        self.contacts.cells_reordered(nodes);
    }

    /// After cells were removed (every per-node array kept only the survivors' blocks, in
    /// their order): rebuilds the contact pairs, which name their partners by index, as
    /// [`CellSim3dField::cells_reordered`] does. The survivors' pairs are those they had less
    /// those with the removed cells, in the same order; the cells that lost a partner need their
    /// stored forces recomputed ([`ForceField::refresh_cells`]).
    pub fn cells_removed(&mut self, nodes: &Nodes) {
        self.contacts.cells_reordered(nodes);
    }

    /// Adds immobile contact partners (pinned cells).
    pub fn with_static_contacts(mut self, s: Arc<dyn StaticContacts>) -> CellSim3dField {
        self.contacts.set_static_contacts(s);
        self
    }

    /// The parameters.
    pub fn params(&self) -> &ForceParams {
        &self.params
    }

    /// The domain.
    pub fn domain(&self) -> &Domain {
        self.contacts.domain()
    }

    /// The mesh.
    pub fn mesh(&self) -> &Arc<CellMesh> {
        &self.mesh
    }

    /// The contact pairs of each cell found by the last [`ForceField::prepare`].
    pub fn pairs(&self) -> &[Vec<Pair>] {
        self.contacts.pairs()
    }

    /// The contact search (its grid, counters and memory).
    pub fn contacts(&self) -> &ContactSearch {
        &self.contacts
    }

    /// Bytes held by caches (grid, pairs, normals, candidates).
    pub fn heap_bytes(&self) -> usize {
        self.contacts.heap_bytes()
    }
}
