//! Changes of frame applied to every cell at once: a rigid translation of the whole colony and
//! the removal of a common velocity (what `cellsim-sim`'s centre-of-mass corrections do after
//! the divisions of a step).

use cellsim_forces::Nodes;
use cellsim_mesh::Vec3;
use rayon::prelude::*;

use super::Dynamics;

impl Dynamics {
    /// Moves every node and every centre by `delta`. Relative positions, volumes and the
    /// stored forces are unchanged (the roundings of the new coordinates aside); contact
    /// searches see the move as the cells' displacement, as they see any other.
    pub fn translate_all(&mut self, delta: Vec3) {
        for (k, coords) in [&mut self.nodes.x, &mut self.nodes.y, &mut self.nodes.z]
            .into_iter()
            .enumerate()
        {
            let d = delta[k];
            if d == 0.0 {
                continue;
            }
            coords.par_iter_mut().for_each(|v| *v += d);
        }
        for c in &mut self.centres {
            for k in 0..3 {
                c[k] += delta[k];
            }
        }
        let shift = delta[0].abs().max(delta[1].abs()).max(delta[2].abs());
        if shift == 0.0 {
            return;
        }
        // A rigid shift changes no volume; only the roundings move nodes relative to each
        // other, by at most an ulp of each (as `shift_cell`).
        let n = &self.nodes;
        let bounds: Vec<f64> = (0..self.centres.len())
            .into_par_iter()
            .map(|c| {
                let r = Nodes::range(c);
                let largest = [&n.x[r.clone()], &n.y[r.clone()], &n.z[r]]
                    .iter()
                    .flat_map(|a| a.iter())
                    .fold(0.0f64, |m, v| m.max(v.abs()));
                2.0 * f64::EPSILON * (largest + shift)
            })
            .collect();
        for (m, b) in self.moved.iter_mut().zip(bounds) {
            *m += b;
        }
    }

    /// The mean node velocity with equal weight per cell: the mean over the cells of each
    /// cell's mean node velocity (with every cell of the same number of nodes and every node
    /// of the same mass, the velocity of the centre of mass). Each cell's sums are taken in
    /// node order and the cells' sums in cell order, so the result does not depend on the
    /// number of threads. Zero without cells.
    pub fn mean_velocity(&self) -> Vec3 {
        let cells = self.centres.len();
        if cells == 0 {
            return [0.0; 3];
        }
        let n = &self.nodes;
        let per_cell: Vec<Vec3> = (0..cells)
            .into_par_iter()
            .map(|c| {
                let r = Nodes::range(c);
                let len = r.len() as f64;
                let mean = |a: &[f64]| a.iter().sum::<f64>() / len;
                [
                    mean(&n.vx[r.clone()]),
                    mean(&n.vy[r.clone()]),
                    mean(&n.vz[r]),
                ]
            })
            .collect();
        let mut sum = [0.0; 3];
        for u in &per_cell {
            for k in 0..3 {
                sum[k] += u[k];
            }
        }
        sum.map(|s| s / cells as f64)
    }

    /// Subtracts `u` from every node's velocity. The stored forces are left as they are (the
    /// dissipative ones were evaluated at the velocities before).
    pub fn subtract_velocity(&mut self, u: Vec3) {
        for (k, v) in [&mut self.nodes.vx, &mut self.nodes.vy, &mut self.nodes.vz]
            .into_iter()
            .enumerate()
        {
            let d = u[k];
            v.par_iter_mut().for_each(|x| *x -= d);
        }
    }
}
