//! The data the terms work on: node positions and velocities, force buffers, one cell's view
//! and its contact pairs.

use cellsim_mesh::{CellMesh, NODES, Vec3};

use crate::{Domain, Shear};

/// Marker in [`Pair::other`] for a partner node that belongs to a pinned (immobile) cell.
pub const PINNED: u32 = u32::MAX;

/// Makes room in `v` for `len` entries in steps of a sixteenth: where its capacity is short of
/// `len`, it grows to `len + len / 16` (to `len` exactly when it holds no room yet, so that a
/// colony created at once holds no slack). The per-node arrays of a growing colony grow
/// through this instead of `Vec`'s doubling, which would leave up to half of each unused (a
/// colony of 4,200 cells held room for 8,192); the copies it costs, some sixteen times the
/// final size over a growth from one cell, are a small part of the growth's steps.
pub(crate) fn reserve_len<T>(v: &mut Vec<T>, len: usize) {
    if v.capacity() < len {
        let margin = if v.capacity() == 0 { 0 } else { len / 16 };
        v.reserve_exact(len + margin - v.len());
    }
}

/// Gives a list's slack back once its capacity exceeds its length by more than an eighth (and
/// 8 entries), keeping a sixteenth (and 4) for the next refill to grow into. The per-cell
/// lists are refilled every step and their lengths drift by a few entries; `Vec`'s doubling
/// alone would leave up to half of each unused (in a compressed colony the pairs held 2.4
/// times their length, a seventh of the state). A list that outgrows its slack is reallocated
/// twice (doubled, then trimmed), which costs a copy of the list: a small part of its refill.
pub(crate) fn trim_slack<T>(v: &mut Vec<T>) {
    let len = v.len();
    if v.capacity() > len + len / 8 + 8 {
        v.shrink_to(len + len / 16 + 4);
    }
}

/// Puts the blocks of `block` consecutive entries of `v` in the order `order`: block `k` of the
/// result is block `order[k]` of `v`. `v` keeps its capacity (through one temporary copy).
///
/// Not part of the crate's API: it is public for the workspace's crates that reorder cells
/// beside the force field's arrays (`cellsim-integrator`, `cellsim-sim`), and may change in
/// any release.
///
/// # Panics
/// When `v` does not hold `order.len()` blocks or `order` names a block outside them.
pub fn permute_blocks<T: Copy>(v: &mut [T], order: &[usize], block: usize) {
    assert_eq!(
        v.len(),
        order.len() * block,
        "one block per entry of the order"
    );
    let gathered: Vec<T> = order
        .iter()
        .flat_map(|&b| &v[b * block..(b + 1) * block])
        .copied()
        .collect();
    v.copy_from_slice(&gathered);
}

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
    /// The type of each cell: an index into the field's cell types (type 0 is the field's own
    /// parameters, see [`crate::CellSim3dField::with_cell_types`]). Empty while every cell is of
    /// type 0; otherwise one entry per cell.
    pub kinds: Vec<u8>,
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
        self.reserve_len(self.len() + NODES);
        for p in mesh.rest().positions() {
            self.x.push(centre[0] + scale * p[0]);
            self.y.push(centre[1] + scale * p[1]);
            self.z.push(centre[2] + scale * p[2]);
        }
        self.vx.extend(std::iter::repeat_n(0.0, NODES));
        self.vy.extend(std::iter::repeat_n(0.0, NODES));
        self.vz.extend(std::iter::repeat_n(0.0, NODES));
        self.note_new_cell(0);
    }

    /// The type of cell `c` (0 while [`Nodes::kinds`] is empty).
    #[inline(always)]
    pub fn kind(&self, c: usize) -> usize {
        self.kinds.get(c).map_or(0, |&k| usize::from(k))
    }

    /// Sets the type of cell `c`, filling [`Nodes::kinds`] with type 0 for every cell the first
    /// time a cell takes another type.
    pub fn set_kind(&mut self, c: usize, kind: u8) {
        if self.kinds.is_empty() {
            if kind == 0 {
                return;
            }
            self.kinds = vec![0; self.cells()];
        }
        self.kinds[c] = kind;
    }

    /// Records the type of a cell whose nodes were just appended (the last cell).
    pub fn note_new_cell(&mut self, kind: u8) {
        if !self.kinds.is_empty() {
            self.kinds.push(kind);
        } else if kind != 0 {
            self.set_kind(self.cells() - 1, kind);
        }
    }

    /// Whether [`Nodes::kinds`] is empty or holds one entry per cell.
    pub fn kinds_fit(&self) -> bool {
        self.kinds.is_empty() || self.kinds.len() == self.cells()
    }

    /// Makes room for `len` nodes in every array, in steps of a sixteenth (exactly `len` for
    /// arrays that hold no room yet, so that a colony created at once holds no slack).
    pub fn reserve_len(&mut self, len: usize) {
        for v in self.arrays_mut() {
            reserve_len(v, len);
        }
    }

    /// The six arrays: positions, then velocities.
    fn arrays_mut(&mut self) -> [&mut Vec<f64>; 6] {
        [
            &mut self.x,
            &mut self.y,
            &mut self.z,
            &mut self.vx,
            &mut self.vy,
            &mut self.vz,
        ]
    }

    /// The node range of cell `c`.
    #[inline]
    pub fn range(c: usize) -> std::ops::Range<usize> {
        c * NODES..(c + 1) * NODES
    }

    /// Puts the cells in the order `order` (cell `k` afterwards is cell `order[k]` before;
    /// [`permute_blocks`]).
    pub fn permute_cells(&mut self, order: &[usize]) {
        for v in self.arrays_mut() {
            permute_blocks(v, order, NODES);
        }
        if !self.kinds.is_empty() {
            permute_blocks(&mut self.kinds, order, 1);
        }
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

/// A force per node, structure of arrays: `f64` components, or `f32` where a force is held in
/// single precision (the integrator's random forces, drawn in single precision).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceBuffer<T = f64> {
    /// x components.
    pub fx: Vec<T>,
    /// y components.
    pub fy: Vec<T>,
    /// z components.
    pub fz: Vec<T>,
}

impl<T: Copy + Default> ForceBuffer<T> {
    /// Resizes to `n` nodes; components kept keep their values, new ones are zero.
    pub fn resize(&mut self, n: usize) {
        for v in [&mut self.fx, &mut self.fy, &mut self.fz] {
            reserve_len(v, n);
            v.resize(n, T::default());
        }
    }

    /// Resizes to `n` nodes and sets every component to zero.
    pub fn reset(&mut self, n: usize) {
        for v in [&mut self.fx, &mut self.fy, &mut self.fz] {
            v.clear();
            reserve_len(v, n);
            v.resize(n, T::default());
        }
    }

    /// Puts the cells' forces in the order `order` (as [`Nodes::permute_cells`]).
    pub fn permute_cells(&mut self, order: &[usize]) {
        for v in [&mut self.fx, &mut self.fy, &mut self.fz] {
            permute_blocks(v, order, NODES);
        }
    }

    /// The components converted by `f`, component by component.
    pub fn map<U>(&self, f: impl Fn(T) -> U) -> ForceBuffer<U> {
        let conv = |v: &Vec<T>| v.iter().map(|&x| f(x)).collect();
        ForceBuffer {
            fx: conv(&self.fx),
            fy: conv(&self.fy),
            fz: conv(&self.fz),
        }
    }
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
    /// x positions of all nodes (for contact partners: under shear, which image of the
    /// partner a pair's displacement is to).
    pub all_x: &'a [f64],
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
    /// The Lees–Edwards shear (`None`: none): a partner whose image across the x faces is `m`
    /// periods away ([`CellContext::partner_periods`]) moves at its y velocity plus
    /// `m` [`Shear::velocity`].
    pub shear: Option<&'a Shear>,
    /// Contacts of this cell's nodes with nodes of other cells, grouped by node.
    pub pairs: &'a [Pair],
    /// The outward normals of the contact nodes at the present positions: one per run of
    /// equal [`Pair::node`] in `pairs`, in order (see [`contact_normals`](crate::contact_normals)), or empty, and then
    /// the friction computes them itself.
    pub normals: &'a [Vec3],
}

impl CellContext<'_> {
    /// The number of x periods `m` between the partner of `pair` and the image of it that the
    /// pair's displacement is to (`x_node - (x_partner + m L_x)`); 0 for a pinned partner or
    /// along an x axis that is not periodic.
    #[inline(always)]
    pub fn partner_periods(&self, pair: &Pair) -> f64 {
        let lx = self.domain.periods()[0];
        if pair.other == PINNED || lx == 0.0 {
            return 0.0;
        }
        let dx = self.x[usize::from(pair.node)] - self.all_x[pair.other as usize];
        ((dx - pair.d[0]) / lx).round()
    }
}

/// The growth and trimming of the per-node and per-cell lists: room in steps of a sixteenth,
/// slack given back past an eighth.
#[cfg(test)]
mod tests {
    use super::{reserve_len, trim_slack};
    use cellsim_mesh::NODES;

    #[test]
    fn reserve_len_grows_in_sixteenths_and_starts_exact() {
        let mut v: Vec<f64> = Vec::new();
        reserve_len(&mut v, NODES);
        assert_eq!(v.capacity(), NODES, "a first reservation is exact");
        let mut reallocations = 0;
        for cells in 1..=2_000 {
            let len = cells * NODES;
            let before = v.capacity();
            reserve_len(&mut v, len);
            v.resize(len, 0.0);
            if v.capacity() != before {
                reallocations += 1;
            }
            // Doubling would leave up to half unused (capacity up to 2 len).
            assert!(
                v.capacity() <= len + len / 16 + NODES,
                "{cells} cells: capacity {} for {len} entries",
                v.capacity()
            );
        }
        // One per cell while a sixteenth is less than a cell (16 cells), then geometric steps of a
        // sixteenth to 2,000 cells: about 16 + ln(2000 / 16) / ln(17 / 16) = 96 (doubling: 11).
        assert!(
            (70..=110).contains(&reallocations),
            "{reallocations} reallocations"
        );
    }

    #[test]
    fn trim_slack_gives_back_what_a_shorter_refill_leaves() {
        let mut v: Vec<u32> = (0..1_000).collect();
        v.truncate(100);
        trim_slack(&mut v);
        assert!(
            v.capacity() >= 100 && v.capacity() <= 100 + 100 / 8 + 8,
            "{}",
            v.capacity()
        );
        // Within the allowance nothing moves: a list whose length drifts is not reallocated.
        let kept = v.capacity();
        let p = v.as_ptr();
        v.truncate(96);
        trim_slack(&mut v);
        assert_eq!((v.capacity(), v.as_ptr()), (kept, p));
        // Refilled past its room, then trimmed: at most an eighth (and 8) over.
        v.extend(0..400);
        trim_slack(&mut v);
        assert!(
            v.capacity() <= v.len() + v.len() / 8 + 8,
            "{}",
            v.capacity()
        );
    }
}
