//! The penalty walls (§5.9).

use super::ConservativeTerm;
use crate::{CellContext, CellForces};

/// Penalty walls (§5.9): on every wall axis, a node closer than `threshold` to a wall is pushed
/// back by `stiffness (threshold - gap)`; energy `stiffness (threshold - gap)^2 / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walls {
    /// Wall stiffness (CellSim3D: 100 E = 1e5).
    pub stiffness: f64,
    /// Range of the wall force (CellSim3D's threshDist: 0.01).
    pub threshold: f64,
}

impl Walls {
    #[inline(always)]
    fn axis(&self, v: &[f64], out: &mut [f64], lo: f64, hi: f64) {
        let t = self.threshold;
        for (vi, fi) in v.iter().zip(out.iter_mut()) {
            let g = *vi - lo;
            if g < t {
                *fi += self.stiffness * (t - g);
            }
            let g = hi - *vi;
            if g < t {
                *fi -= self.stiffness * (t - g);
            }
        }
    }
}

impl ConservativeTerm for Walls {
    fn name(&self) -> &'static str {
        "walls"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        for a in 0..3 {
            if let crate::Axis::Wall { lo, hi } = c.domain.axes[a] {
                let (v, out) = match a {
                    0 => (c.x, &mut *f.fx),
                    1 => (c.y, &mut *f.fy),
                    _ => (c.z, &mut *f.fz),
                };
                self.axis(v, out, lo, hi);
            }
        }
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        let mut e = 0.0;
        for a in 0..3 {
            if let crate::Axis::Wall { lo, hi } = c.domain.axes[a] {
                let v = [c.x, c.y, c.z][a];
                for &vi in v {
                    for g in [vi - lo, hi - vi] {
                        if g < self.threshold {
                            e += 0.5 * self.stiffness * (self.threshold - g).powi(2);
                        }
                    }
                }
            }
        }
        e
    }
}
