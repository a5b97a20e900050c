//! The medium's drag (§5.7).

use super::DissipativeTerm;
use crate::{CellContext, CellForces};

/// Medium drag (§5.7): `F_i = -gamma_m v_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MediumDrag {
    /// gamma_m (0.4 in the paper).
    pub coefficient: f64,
}

impl DissipativeTerm for MediumDrag {
    fn name(&self) -> &'static str {
        "medium drag"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        self.add_from([c.vx, c.vy, c.vz], f);
    }
}

impl MediumDrag {
    /// [`DissipativeTerm::add_forces`] from the cell's velocities alone.
    #[inline(always)]
    pub fn add_from(&self, v: [&[f64]; 3], f: &mut CellForces<'_>) {
        let g = self.coefficient;
        let [vx, vy, vz] = v;
        for (out, v) in [(&mut *f.fx, vx), (&mut *f.fy, vy), (&mut *f.fz, vz)] {
            for (o, v) in out.iter_mut().zip(v) {
                *o = (-g).mul_add(*v, *o);
            }
        }
    }
}
