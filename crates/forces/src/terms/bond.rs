//! The bond spring (CellSim3D §5.1), bond by bond: the oracle of the one-pass kernel
//! [`super::add_bonds_and_angles`] and the term where the angles are off.

use super::ConservativeTerm;
use crate::{CellContext, CellForces};

/// Bonds or angles handled together by the blocked kernels.
const BLOCK: usize = 64;

/// Bond spring in strain form (CellSim3D §5.1): `F_i = k_B (R - R0)/R0 * (x_j - x_i)/R` for both
/// ends of every bond; energy `k_B (R - R0)^2 / (2 R0)` per bond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondSpring {
    /// k_B (force units; 1000 in the paper).
    pub stiffness: f64,
}

impl ConservativeTerm for BondSpring {
    fn name(&self) -> &'static str {
        "bond spring"
    }

    /// Blocks of 64 bonds: gather the bond vectors, compute the scalar factors (a loop the
    /// compiler vectorises), then add to both ends in bond order.
    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let bonds = c.mesh.topology().bonds();
        let rest = c.mesh.rest().bond_lengths();
        // The arrays serve every block; lanes a short last block does not fill keep earlier
        // values and are never scattered.
        let mut d = [[0.0; BLOCK]; 3];
        let mut l0 = [1.0; BLOCK];
        let mut s = [0.0; BLOCK];
        for (bonds, rest) in bonds.chunks(BLOCK).zip(rest.chunks(BLOCK)) {
            for (k, (b, &l)) in bonds.iter().zip(rest).enumerate() {
                let (i, j) = (b[0] as usize, b[1] as usize);
                d[0][k] = c.x[j] - c.x[i];
                d[1][k] = c.y[j] - c.y[i];
                d[2][k] = c.z[j] - c.z[i];
                l0[k] = l;
            }
            for k in 0..BLOCK {
                let r = (d[0][k] * d[0][k] + d[1][k] * d[1][k] + d[2][k] * d[2][k]).sqrt();
                s[k] = self.stiffness * (r - l0[k]) / (l0[k] * r);
            }
            for (k, b) in bonds.iter().enumerate() {
                let (i, j) = (b[0] as usize, b[1] as usize);
                let (gx, gy, gz) = (s[k] * d[0][k], s[k] * d[1][k], s[k] * d[2][k]);
                f.fx[i] += gx;
                f.fy[i] += gy;
                f.fz[i] += gz;
                f.fx[j] -= gx;
                f.fy[j] -= gy;
                f.fz[j] -= gz;
            }
        }
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        let bonds = c.mesh.topology().bonds();
        let rest = c.mesh.rest().bond_lengths();
        bonds
            .iter()
            .zip(rest)
            .map(|(b, &l0)| {
                let (i, j) = (b[0] as usize, b[1] as usize);
                let r = ((c.x[j] - c.x[i]).powi(2)
                    + (c.y[j] - c.y[i]).powi(2)
                    + (c.z[j] - c.z[i]).powi(2))
                .sqrt();
                0.5 * self.stiffness * (r - l0).powi(2) / l0
            })
            .sum()
    }
}
