//! Repulsion and adhesion between nodes of different cells (§5.5).

use super::ConservativeTerm;
use crate::{CellContext, CellForces};

/// Repulsion and adhesion between nodes of different cells (§5.5): for `r < r_A`,
/// `F_i = -k_A (r_A - r) r_hat_ij`, plus `+k_R (r_R - r) r_hat_ij` for `r <= r_R`.
/// Pair energy `-k_A (r_A - r)^2 / 2 + k_R (r_R - r)^2 / 2` (second part only inside `r_R`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// k_A: adhesion stiffness (10 weak, 2000 strong in the paper).
    pub attraction_stiffness: f64,
    /// r_A: adhesion range, also the contact cutoff (0.3).
    pub attraction_range: f64,
    /// k_R: repulsion stiffness (1e5).
    pub repulsion_stiffness: f64,
    /// r_R: repulsion range (0.2).
    pub repulsion_range: f64,
}

impl Contact {
    /// Scalar force along `r_hat_ij` at distance `r < r_A`.
    #[inline(always)]
    pub fn magnitude(&self, r: f64) -> f64 {
        let mut m = -self.attraction_stiffness * (self.attraction_range - r);
        if r <= self.repulsion_range {
            m += self.repulsion_stiffness * (self.repulsion_range - r);
        }
        m
    }

    /// [`Contact::magnitude`] without a branch: the repulsion is added as zero beyond its
    /// range, which leaves the (non-zero) attraction's bits as they are.
    #[inline(always)]
    fn magnitude_branch_free(&self, r: f64) -> f64 {
        let m = -self.attraction_stiffness * (self.attraction_range - r);
        let repulsion = self.repulsion_stiffness * (self.repulsion_range - r);
        m + if r <= self.repulsion_range {
            repulsion
        } else {
            0.0
        }
    }

    /// Pair energy at distance `r` (zero beyond `r_A`).
    pub fn pair_energy(&self, r: f64) -> f64 {
        if r >= self.attraction_range {
            return 0.0;
        }
        let mut e = -0.5 * self.attraction_stiffness * (self.attraction_range - r).powi(2);
        if r <= self.repulsion_range {
            e += 0.5 * self.repulsion_stiffness * (self.repulsion_range - r).powi(2);
        }
        e
    }

    /// Distance at which adhesion and repulsion balance.
    pub fn zero_force_distance(&self) -> f64 {
        (self.repulsion_stiffness * self.repulsion_range
            - self.attraction_stiffness * self.attraction_range)
            / (self.repulsion_stiffness - self.attraction_stiffness)
    }
}

impl ConservativeTerm for Contact {
    fn name(&self) -> &'static str {
        "contact"
    }

    /// Blocks of 64 pairs: the factors `magnitude(r) / r` side by side (the square roots and
    /// divisions four at a time, the repulsion's range by a select instead of a branch), then
    /// added to the nodes pair after pair, each node's sums kept in registers over its run.
    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        const PAIR_BLOCK: usize = 64;
        let mut s = [0.0; PAIR_BLOCK];
        let (fx, fy, fz) = (&mut *f.fx, &mut *f.fy, &mut *f.fz);
        for pairs in c.pairs.chunks(PAIR_BLOCK) {
            for (s, p) in s.iter_mut().zip(pairs) {
                let r = p.r();
                *s = self.magnitude_branch_free(r) / r;
            }
            // Each node's run of pairs summed in registers and stored once (the same additions
            // in the same order as a read-modify-write per pair).
            let mut k = 0;
            while k < pairs.len() {
                let node = pairs[k].node;
                let i = node as usize;
                let (mut sx, mut sy, mut sz) = (fx[i], fy[i], fz[i]);
                while let Some(p) = pairs.get(k).filter(|p| p.node == node) {
                    sx = s[k].mul_add(p.d[0], sx);
                    sy = s[k].mul_add(p.d[1], sy);
                    sz = s[k].mul_add(p.d[2], sz);
                    k += 1;
                }
                fx[i] = sx;
                fy[i] = sy;
                fz[i] = sz;
            }
        }
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        c.pairs.iter().map(|p| 0.5 * self.pair_energy(p.r())).sum()
    }
}
