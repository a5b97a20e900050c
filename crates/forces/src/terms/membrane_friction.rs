//! Friction between the membranes of cells in contact (§5.6).

use cellsim_mesh::Vec3;

use super::DissipativeTerm;
use crate::{CellContext, CellForces};

/// Inter-membrane friction (§5.6): for every contact pair within `r_A`,
/// `F_i = -gamma_ext (v_ij - (v_ij . n_i) n_i)`, tangential to node `i`'s own outward normal.
/// Partners that are pinned have zero velocity. Under Lees–Edwards shear a partner reached
/// across the x faces `m` periods away moves at its y velocity plus `m` times the images'
/// velocity ([`crate::Shear::velocity`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MembraneFriction {
    /// gamma_ext (1 in the paper).
    pub coefficient: f64,
}

impl DissipativeTerm for MembraneFriction {
    fn name(&self) -> &'static str {
        "inter-membrane friction"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let g = self.coefficient;
        // Pairs come grouped by node, with one normal per group (computed here for a context
        // that does not bring them).
        let computed;
        let normals = if c.normals.is_empty() && !c.pairs.is_empty() {
            let mut n = Vec::new();
            crate::contact_normals(
                c.mesh.topology().neighbours(),
                [c.x, c.y, c.z],
                c.pairs,
                &mut n,
            );
            computed = n;
            &computed[..]
        } else {
            c.normals
        };
        // Under shear the partners reached across the x faces move with their images: the
        // same loop with that added, so that the loop without shear is as it was.
        match c.shear {
            None => friction_runs::<false>(g, c, normals, 0.0, f),
            Some(s) => friction_runs::<true>(g, c, normals, s.velocity, f),
        }
    }
}

/// The friction of every contact pair of the cell `c` (coefficient `g`, one normal per run of
/// pairs of a node), added to `f`; with `SHEARED`, a partner reached across the x faces `m`
/// periods away moves at its y velocity plus `m velocity`.
#[inline(always)]
fn friction_runs<const SHEARED: bool>(
    g: f64,
    c: &CellContext<'_>,
    normals: &[Vec3],
    velocity: f64,
    f: &mut CellForces<'_>,
) {
    // Slices and the partners' velocities taken out of the structs once, so that the
    // stores to the forces are not taken to move them; each node's three sums are kept in
    // registers over its run of pairs and stored once (the same additions in the same
    // order as one read-modify-write per pair).
    let (fx, fy, fz) = (&mut *f.fx, &mut *f.fy, &mut *f.fz);
    let (own_x, own_y, own_z) = (c.vx, c.vy, c.vz);
    let (all_x, all_y, all_z) = (c.all_vx, c.all_vy, c.all_vz);
    let mut normals = normals.iter();
    let mut rest = c.pairs;
    while let Some(first) = rest.first() {
        let node = first.node;
        let run = rest.iter().take_while(|p| p.node == node).count();
        let (group, tail) = rest.split_at(run);
        rest = tail;
        let n = *normals
            .next()
            .expect("one normal per group of pairs (CellContext::normals)");
        let i = node as usize;
        let (ui, vi, wi) = (own_x[i], own_y[i], own_z[i]);
        let (mut sx, mut sy, mut sz) = (fx[i], fy[i], fz[i]);
        for p in group {
            let j = p.other as usize;
            let (wx, mut wy, wz) = if p.other == crate::PINNED {
                (0.0, 0.0, 0.0)
            } else {
                (all_x[j], all_y[j], all_z[j])
            };
            if SHEARED {
                wy += c.partner_periods(p) * velocity;
            }
            let vx = ui - wx;
            let vy = vi - wy;
            let vz = wi - wz;
            let vn = vz.mul_add(n[2], vy.mul_add(n[1], vx * n[0]));
            sx = (-g).mul_add((-vn).mul_add(n[0], vx), sx);
            sy = (-g).mul_add((-vn).mul_add(n[1], vy), sy);
            sz = (-g).mul_add((-vn).mul_add(n[2], vz), sz);
        }
        fx[i] = sx;
        fy[i] = sy;
        fz[i] = sz;
    }
}
