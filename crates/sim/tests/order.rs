//! The cells' order in memory: a reorder moves every cell whole and changes results only at
//! rounding; the reorders of a growing colony happen at the same steps on any number of threads
//! and in a run resumed from its state.

mod common;

use std::collections::HashMap;

use cellsim_sim::config::LayoutKind;
use cellsim_sim::{Config, Simulation};

/// A 4 x 4 grid of cells in the slab, `spacing` apart and inflated to `scale`, with noise.
fn grid(spacing: f64, scale: f64) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = 4;
    c.layout.ny = 4;
    c.layout.spacing = spacing;
    c.layout.scale = scale;
    c.medium.noise_sigma = 0.05;
    c
}

/// Every cell's node positions, by stable id.
fn by_id(sim: &Simulation) -> HashMap<u64, Vec<[f64; 3]>> {
    let n = sim.nodes();
    sim.ids()
        .iter()
        .enumerate()
        .map(|(c, &id)| {
            let r = cellsim_forces::Nodes::range(c);
            (id, r.map(|i| [n.x[i], n.y[i], n.z[i]]).collect())
        })
        .collect()
}

#[test]
fn a_reorder_moves_whole_cells_and_changes_results_only_at_rounding() {
    // Touching cells that do not divide: the contacts and the friction act across the grid.
    let mut config = grid(2.0, 1.6);
    config.division.enabled = false;
    let mut sim = Simulation::new(config);
    for _ in 0..50 {
        sim.step();
    }
    let state = sim.state();
    let mut kept = Simulation::restore(&state, "memory").unwrap();
    let mut moved = Simulation::restore(&state, "memory").unwrap();
    moved.reorder_cells();
    assert_ne!(
        moved.ids(),
        kept.ids(),
        "the row-major grid is not in Morton order"
    );
    assert_eq!(by_id(&moved), by_id(&kept), "no position changes");
    // The same contacts, named by stable ids (`sim`'s pairs are those of its present
    // positions; a restored simulation finds its own at its first step).
    let contacts = |s: &Simulation| -> Vec<(u64, u16, u64, u32, [u64; 3])> {
        let ids = s.ids();
        let mut all: Vec<_> = s
            .field()
            .pairs()
            .iter()
            .enumerate()
            .flat_map(|(c, p)| {
                p.iter().map(move |p| {
                    let other = p.other as usize;
                    let n = cellsim_mesh::NODES;
                    let d = p.d.map(f64::to_bits);
                    (ids[c], p.node, ids[other / n], (other % n) as u32, d)
                })
            })
            .collect();
        all.sort_unstable();
        all
    };
    let before = contacts(&sim);
    assert!(
        before.len() > 100,
        "the cells are in contact: {} pairs",
        before.len()
    );
    assert_eq!(contacts(&moved), before);
    // Each cell keeps its parent, centre and pressure.
    let per_cell = |s: &Simulation| -> HashMap<u64, (u64, [u64; 3], u64)> {
        (0..s.cells())
            .map(|c| {
                let centre = s.centres()[c].map(f64::to_bits);
                (
                    s.ids()[c],
                    (s.parents()[c], centre, s.pressures()[c].to_bits()),
                )
            })
            .collect()
    };
    assert_eq!(per_cell(&moved), per_cell(&kept));
    for _ in 0..100 {
        kept.step();
        moved.step();
    }
    let (a, b) = (by_id(&kept), by_id(&moved));
    let mut largest = 0.0f64;
    for (id, xs) in &a {
        for (p, q) in xs.iter().zip(&b[id]) {
            for k in 0..3 {
                largest = largest.max((p[k] - q[k]).abs());
            }
        }
    }
    // The order of a node's contacts changes its sum only where it has three or more (two
    // addends commute exactly), and then at 1e-16 a step; a cell given another's forces or
    // noise would be off by more than 1e-6.
    assert!(
        largest < 1e-12,
        "positions differ by {largest} after 100 steps"
    );
}

#[test]
fn a_growing_colony_reorders_at_the_same_steps_on_any_threads_and_when_resumed() {
    // Sixteen inflated cells that divide within the first steps: the colony passes 18 and
    // every size up to 31 and is reordered.
    let config = grid(2.0, 1.56);
    let run = |threads: usize, resume_at: Option<u64>| {
        common::on_threads(threads, || {
            let mut s = Simulation::new(config.clone());
            while s.step_count() < 300 {
                s.step();
                if Some(s.step_count()) == resume_at {
                    s = Simulation::restore(&s.state(), "memory").unwrap();
                }
            }
            s
        })
    };
    let one = run(1, None);
    assert_eq!(one.cells(), 32, "every cell divided");
    // Without a reorder the second daughters, with odd ids, would be the last sixteen cells.
    assert!(
        !one.ids()[16..].iter().all(|id| id % 2 == 1),
        "the colony was reordered: {:?}",
        one.ids()
    );
    let first_division = one.events()[0].step;
    for (threads, resume_at) in [
        (2, None),
        (8, None),
        (2, Some(first_division - 1)),
        (1, Some(first_division)),
    ] {
        let other = run(threads, resume_at);
        assert!(
            common::bits(&other) == common::bits(&one),
            "{threads} threads, resumed at {resume_at:?}, differ from one thread"
        );
    }
}
