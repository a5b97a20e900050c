//! The state of a colony grown a cell at a time holds little more than what it uses.

use cellsim_integrator::Dynamics;
use cellsim_mesh::{CellMesh, NODES};

#[test]
fn a_colony_grown_cell_by_cell_holds_at_most_a_sixteenth_of_slack() {
    let mesh = CellMesh::c180();
    let mut d = Dynamics::new();
    // Positions, velocities and three stored forces: 15 arrays of f64 per node.
    let used = |cells: usize| 15 * 8 * cells * NODES;
    let mut largest = 0.0f64;
    for c in 0..300 {
        d.push_cell(&mesh, [3.0 * c as f64, 0.0, 0.0], 1.0, c as u64, 0.0);
        // Per cell: centre, pressure, id and the displacement bound.
        let per_cell = 48 * (c + 1);
        let over = (d.heap_bytes() - per_cell) as f64 / used(c + 1) as f64;
        largest = largest.max(over);
    }
    // With doubling, 257 cells would hold room for 512 (a ratio near 2).
    assert!(
        largest <= 1.0 + 1.0 / 16.0 + 1.0 / 257.0,
        "the state held up to {largest} times its size"
    );
}
