//! The CellSim3D time step: velocity Verlet for conservative and random forces with explicit
//! dissipative half-kicks, generic over the force field.
//!
//! One step (CellSim3D §6.2, with `Fc`, `Fd`, `Fr` the stored conservative, dissipative and
//! random forces of the previous step):
//!
//! 1. kick and drift: `v += (dt Fc + dt Fd + sqrt(dt) Fr) / 2m`, then `x += dt v`;
//! 2. centres of mass from the new positions; the field refreshes its contact caches;
//! 3. pressure growth `P += g` while `P < P_max`;
//! 4. `Fc = Fc(x)`, `Fd' = Fd(x, v_half)`, `Fr` = a fresh draw;
//! 5. conservative kick `v += (dt Fc + sqrt(dt) Fr) / 2m`;
//! 6. dissipative kick `v += dt Fd' / 2m`;
//! 7. `Fd = Fd(x, v)` stored for the next step.
//!
//! Random forces come from a [`NoiseSource`]: by default [`CounterNoise`], CellSim3D's Gaussian
//! force drawn from [`cellsim_random::node_noise`], keyed by (seed, step, stable cell id, node).
//! All loops are partitioned by cell, so a step is bit-for-bit identical on any number of
//! threads.
//!
//! ```
//! use cellsim_forces::{CellSim3dField, Domain, ForceParams};
//! use cellsim_integrator::{Dynamics, Noise, StepParams};
//! use cellsim_mesh::CellMesh;
//! use std::sync::Arc;
//!
//! let mesh = Arc::new(CellMesh::c180());
//! let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), Domain::open());
//! let mut d = Dynamics::new();
//! d.push_cell(&mesh, [0.0; 3], 1.0, 0, 50.0);
//! let params = StepParams { noise: Noise::None, ..StepParams::default() };
//! d.initialise(&mut field, &params);
//! for _ in 0..100 {
//!     d.step(&mut field, &params);
//! }
//! // The pressure inflates the cell.
//! let r = cellsim_mesh::geometry::mean_radius(&d.nodes().x, &d.nodes().y, &d.nodes().z);
//! assert!(r > cellsim_mesh::REST_RADIUS);
//! ```

mod dynamics;
mod noise;
mod params;

pub use dynamics::{Dynamics, DynamicsParts, PartsError, PressureRates};
pub use noise::{CounterNoise, Noise, NoiseSource};
pub use params::StepParams;
