//! One cell's forces and energies with `cellsim-forces` and `cellsim-mesh` alone: a C180
//! shell inflated by 30 %, then squeezed along x, at the paper's lowest pressure.
//!
//! `cargo run -p cellsim-forces --example one_cell`

use cellsim_forces::{CellSim3dField, Domain, ForceBuffer, ForceField, ForceParams, Nodes};
use cellsim_mesh::CellMesh;
use std::sync::Arc;

fn main() {
    let mesh = Arc::new(CellMesh::c180());
    let mut nodes = Nodes::default();
    nodes.push_cell(&mesh, [0.0, 0.0, 0.0], 1.3);
    let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), Domain::open());
    let pressure = [50.0];
    for squeeze in [1.0, 0.9, 0.8] {
        let mut cell = nodes.clone();
        cell.x.iter_mut().for_each(|x| *x *= squeeze);
        let centres = cell.centres();
        field.prepare(&cell, &centres);
        let mut f = ForceBuffer::zeros(cell.len());
        field.conservative(&cell, &centres, &pressure, &mut f);
        let net = [
            f.fx.iter().sum::<f64>(),
            f.fy.iter().sum(),
            f.fz.iter().sum(),
        ];
        let largest = (0..cell.len())
            .map(|i| (f.fx[i].powi(2) + f.fy[i].powi(2) + f.fz[i].powi(2)).sqrt())
            .fold(0.0, f64::max);
        let [bonds, angles, _, _, _] = field.energies(&cell, &centres, &pressure);
        let volume = cellsim_mesh::geometry::volume(mesh.topology(), &cell.x, &cell.y, &cell.z);
        println!(
            "x squeezed to {squeeze:.1}: volume {volume:.4}, bond energy {bonds:.4}, angle energy \
             {angles:.4}, largest node force {largest:.2}, net force ({:.1e}, {:.1e}, {:.1e})",
            net[0], net[1], net[2]
        );
    }
}
