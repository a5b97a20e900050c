//! CellSim3D's radial pressure (§5.4), and its balanced form.

use cellsim_mesh::NODES;

use super::DrivingTerm;
use crate::{CellContext, CellForces};

/// CellSim3D's pressure force (§5.4, the "radial" model): `F_i = 3 P r_hat_i` with `r_hat_i` the
/// unit vector from the cell's centre of mass to node `i`.
///
/// It is not the gradient of an energy (the gradient of `-3P sum_i |x_i - c|` differs from it by
/// `3P` times the mean of the unit vectors) and its net force vanishes only for symmetric cells;
/// its net torque about the centre of mass is always zero.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RadialPressure {
    /// The factor in front of `P` (CellSim3D: 3).
    pub factor: f64,
}

impl DrivingTerm for RadialPressure {
    fn name(&self) -> &'static str {
        "radial pressure"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let s = self.factor * c.pressure;
        if s == 0.0 {
            // Nothing to add (adding the zeros would at most turn a force of -0 into +0).
            return;
        }
        let [cx, cy, cz] = c.centre;
        // Slices of the known length, so that the loop has no bounds checks and vectorises.
        let (x, y, z) = (&c.x[..NODES], &c.y[..NODES], &c.z[..NODES]);
        let (fx, fy, fz) = (&mut f.fx[..NODES], &mut f.fy[..NODES], &mut f.fz[..NODES]);
        for i in 0..NODES {
            let dx = x[i] - cx;
            let dy = y[i] - cy;
            let dz = z[i] - cz;
            let k = s / dz.mul_add(dz, dy.mul_add(dy, dx * dx)).sqrt();
            fx[i] = k.mul_add(dx, fx[i]);
            fy[i] = k.mul_add(dy, fy[i]);
            fz[i] = k.mul_add(dz, fz[i]);
        }
    }
}

impl RadialPressure {
    /// The radial pressure less its mean over the cell's nodes: `F_i = s r_hat_i - (s/N) sum_j
    /// r_hat_j` with `s = factor P`. The plain form pushes a cell that is not point-symmetric
    /// about its centre of mass (a freshly divided daughter, a cell squeezed by its neighbours)
    /// as a whole; this one exerts no net force on any shape, and the same radial stress.
    pub fn add_balanced_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let s = self.factor * c.pressure;
        if s == 0.0 {
            return;
        }
        let [cx, cy, cz] = c.centre;
        let (x, y, z) = (&c.x[..NODES], &c.y[..NODES], &c.z[..NODES]);
        let mut push = [[0.0; 3]; NODES];
        let mut sum = [0.0; 3];
        for i in 0..NODES {
            let d = [x[i] - cx, y[i] - cy, z[i] - cz];
            let k = s / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            for a in 0..3 {
                push[i][a] = k * d[a];
                sum[a] += push[i][a];
            }
        }
        let mean = sum.map(|v| v / NODES as f64);
        let (fx, fy, fz) = (&mut f.fx[..NODES], &mut f.fy[..NODES], &mut f.fz[..NODES]);
        for i in 0..NODES {
            fx[i] += push[i][0] - mean[0];
            fy[i] += push[i][1] - mean[1];
            fz[i] += push[i][2] - mean[2];
        }
    }
}
