//! Quenched disorder: immobile pinned cells that interact with cell nodes like cells do.
//!
//! A pinned cell is the rigid rest shape of the C180 mesh translated to its centre. It never
//! moves, grows or divides and feels nothing; cell nodes near it get the same adhesion, repulsion
//! and friction (with partner velocity 0) as near a node of another cell. A [`PinSet`] stores only
//! the centres and one shared reference shape, with a static spatial index built once, so memory
//! grows with the number of pins, never with 180 nodes per pin. It implements
//! [`cellsim_forces::StaticContacts`], the force field's hook for immobile partners.
//!
//! Centres come from a [`Placement`]: [`UniformHardCore`] (random sequential addition with a
//! hard core, as in the paper) or [`Gradient`] (the same with a density that varies linearly
//! along one axis). Placement is serial and draws from the counter-based stream
//! `(seed, Purpose::Pinning, 0)`, so it is the same on any number of threads.
//!
//! ```
//! use cellsim_disorder::{Placement, PinSet, Region, UniformHardCore};
//! use cellsim_forces::{Domain, Pair, StaticContacts};
//! use cellsim_mesh::CellMesh;
//!
//! let mesh = CellMesh::c180();
//! // A 20 x 20 box in the 1.8-thick slab, pins in its mid-plane.
//! let region = Region::new([0.6725, 0.6725, 0.9], [19.3275, 19.3275, 0.9], [false; 3]);
//! let centres = UniformHardCore::new(40).place(&region, &[], 7).unwrap();
//! assert_eq!(centres.len(), 40);
//! let pins = PinSet::new(&mesh, centres, Domain::slab(1.8), 0.3);
//! // A node 0.25 outside the first pin's surface sees some of its nodes.
//! let c = pins.centres()[0];
//! let mut out: Vec<Pair> = Vec::new();
//! pins.pairs_near(0, [c[0] + 0.58 + 0.25, c[1], c[2]], 0.3, &Domain::slab(1.8), &mut out);
//! assert!(!out.is_empty());
//! ```

mod index;
mod placement;

pub use index::PinSet;
pub use placement::{
    Gradient, HARD_CORE_DISTANCE, Placement, PlacementError, Region, UniformHardCore, WALL_MARGIN,
};
