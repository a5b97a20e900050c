//! The pressure on the surface, the paper's `P S n_hat` form.

use super::ConservativeTerm;
use crate::{CellContext, CellForces};

/// Pressure acting on the surface (the paper's `P S n_hat` form): `F_i = P dV/dx_i`, the node's
/// share of the outward area vector; energy `-P V`. Conservative and free of net force and torque.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SurfacePressure;

impl ConservativeTerm for SurfacePressure {
    fn name(&self) -> &'static str {
        "surface pressure"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        cellsim_mesh::geometry::add_volume_gradient(
            c.mesh.topology(),
            c.x,
            c.y,
            c.z,
            c.pressure,
            f.fx,
            f.fy,
            f.fz,
        );
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        -c.pressure * cellsim_mesh::geometry::shape(c.mesh.topology(), c.x, c.y, c.z).volume
    }
}
