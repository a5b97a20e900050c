//! Internal damping along the bonds (§5.2).

use super::DissipativeTerm;
use crate::{CellContext, CellForces};

/// Internal damping (§5.2): `F_i = -gamma_int sum_j (v_i - v_j)` over the three bonded neighbours,
/// with the full relative velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InternalDamping {
    /// gamma_int (100 in the paper).
    pub coefficient: f64,
}

impl DissipativeTerm for InternalDamping {
    fn name(&self) -> &'static str {
        "internal damping"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        self.add_by_vertex(c.mesh.topology().bonded_neighbours(), [c.vx, c.vy, c.vz], f);
    }
}

impl InternalDamping {
    /// [`DissipativeTerm::add_forces`] from the cell's velocities and each node's neighbours in
    /// bond order ([`cellsim_mesh::Topology::bonded_neighbours`]), node by node: the neighbours'
    /// velocities of a block of nodes are gathered, then `-gamma (v_i - v_j)` of the three
    /// bonds is added to each node of the block side by side. Each node takes its three terms
    /// in the order of the bond loop [`InternalDamping::add_from`], and the terms are the same
    /// numbers (`g (v_j - v_i)` is exactly `-(g (v_i - v_j))`), so the forces are bit for bit
    /// those of the bond loop (tested).
    #[inline(always)]
    pub fn add_by_vertex(&self, bonded: &[[u16; 3]], v: [&[f64]; 3], f: &mut CellForces<'_>) {
        const BLOCK: usize = 20;
        let g = self.coefficient;
        // Slices of equal lengths, so that one bounds check covers the three axes.
        let v = v.map(|a| &a[..v[0].len()]);
        let mut near = [[[0.0; BLOCK]; 3]; 3];
        for (v0, nb) in (0..bonded.len()).step_by(BLOCK).zip(bonded.chunks(BLOCK)) {
            for (k, n) in nb.iter().enumerate() {
                for arm in 0..3 {
                    let p = n[arm] as usize;
                    for x in 0..3 {
                        near[x][arm][k] = v[x][p];
                    }
                }
            }
            let m = nb.len();
            for (x, out) in [&mut *f.fx, &mut *f.fy, &mut *f.fz].into_iter().enumerate() {
                let (own, out) = (&v[x][v0..v0 + m], &mut out[v0..v0 + m]);
                let [n1, n2, n3] = near[x].each_ref().map(|a| &a[..m]);
                for k in 0..m {
                    let wk = own[k];
                    let o = (-g).mul_add(wk - n1[k], out[k]);
                    let o = (-g).mul_add(wk - n2[k], o);
                    out[k] = (-g).mul_add(wk - n3[k], o);
                }
            }
        }
    }

    /// The bond loop: `-gamma (v_i - v_j)` on `i` and its opposite on `j`, bond after bond (the
    /// reference [`InternalDamping::add_by_vertex`] is tested against).
    #[inline(always)]
    pub fn add_from(&self, bonds: &[[u16; 2]], v: [&[f64]; 3], f: &mut CellForces<'_>) {
        let g = self.coefficient;
        let [vx, vy, vz] = v;
        for b in bonds {
            let (i, j) = (b[0] as usize, b[1] as usize);
            let (dx, dy, dz) = (vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j]);
            f.fx[i] = (-g).mul_add(dx, f.fx[i]);
            f.fy[i] = (-g).mul_add(dy, f.fy[i]);
            f.fz[i] = (-g).mul_add(dz, f.fz[i]);
            f.fx[j] = g.mul_add(dx, f.fx[j]);
            f.fy[j] = g.mul_add(dy, f.fy[j]);
            f.fz[j] = g.mul_add(dz, f.fz[j]);
        }
    }
}
