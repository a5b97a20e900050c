//! The force terms of the CellSim3D model, each on one cell at a time.
//!
//! Conservative terms implement [`ConservativeTerm`] (force and, on request, energy); dissipative
//! terms implement [`DissipativeTerm`] and have no energy. Every term adds into the cell's force
//! slices; contact terms gather over the cell's precomputed contact pairs, so each node's force is
//! computed by its own cell only and the sum order is fixed.
//!
//! One term per file: [`BondSpring`] (`bond.rs`), [`AngleSpring`] and the one pass over both
//! [`add_bonds_and_angles`] (`angle.rs`), [`RadialPressure`] (`radial_pressure.rs`),
//! [`SurfacePressure`] (`surface_pressure.rs`), [`Contact`] (`contact.rs`), [`Walls`]
//! (`walls.rs`), [`InternalDamping`] (`internal_damping.rs`), [`MediumDrag`] (`medium_drag.rs`)
//! and [`MembraneFriction`] (`membrane_friction.rs`).

mod angle;
mod bond;
mod contact;
mod internal_damping;
mod medium_drag;
mod membrane_friction;
mod radial_pressure;
mod surface_pressure;
mod walls;

pub use angle::{AngleSpring, add_bonds_and_angles};
pub use bond::BondSpring;
pub use contact::Contact;
pub use internal_damping::InternalDamping;
pub use medium_drag::MediumDrag;
pub use membrane_friction::MembraneFriction;
pub use radial_pressure::RadialPressure;
pub use surface_pressure::SurfacePressure;
pub use walls::Walls;

use crate::{CellContext, CellForces};

/// A conservative force term: `F = -grad E`.
pub trait ConservativeTerm: Sync {
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// Adds this term's force on every node of the cell.
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>);
    /// This term's energy attributed to the cell (pair terms count half of each pair).
    fn energy(&self, c: &CellContext<'_>) -> f64;
}

/// A dissipative (velocity-dependent) force term. It has no energy.
pub trait DissipativeTerm: Sync {
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// Adds this term's force on every node of the cell, from the current velocities.
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>);
}

/// A driving force that is neither conservative nor dissipative (no energy whose gradient it is).
pub trait DrivingTerm: Sync {
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// Adds this term's force on every node of the cell.
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>);
}
