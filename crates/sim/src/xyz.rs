//! Extended XYZ (the format of ASE and OVITO): every frame of a run appended to one file.
//!
//! Each frame is a count line, a comment line of `key=value` pairs, and one line per particle:
//!
//! ```text
//! 2
//! Lattice="Lx 0 0 0 Ly 0 0 0 Lz" Origin="x0 y0 z0" pbc="F T F" Time=0.1 Step=1000 Properties=species:S:1:pos:R:3:id:I:1:parent:I:1:kind:I:1:volume:R:1:pressure:R:1:velo:R:3
//! C 1.0 2.0 0.9 0 -1 0 2.31 50.0 0.0 0.0 0.0
//! ```
//!
//! Particles are cell centres ([`XyzContent::Centres`]; species `C`, pins `X`, with the id,
//! parent, kind (0 cell, 1 pin), volume, pressure and centre-of-mass velocity of each cell) or
//! every node ([`XyzContent::Nodes`]; species `C`/`X`, with the cell id, the node index 0..179,
//! kind and velocity). Pin `k` has the id `-1 - k` ([`crate::frame::pin_id`]), never a cell's. The lattice is orthorhombic: its edges are the walls or periods of bounded
//! axes and the extent of the colony plus one length unit on open axes; `pbc` marks the periodic
//! axes and `Origin` (read by OVITO) the lower corner.

use std::io::{self, Write};

use cellsim_mesh::geometry::centre_of_mass;
use cellsim_mesh::{CellMesh, NODES};

use crate::frame::Frame;

/// What the particles of an XYZ file are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XyzContent {
    /// One particle per cell, at its centre of mass.
    Centres,
    /// One particle per node.
    Nodes,
}

fn lattice_keys(frame: &Frame<'_>) -> String {
    let b = frame.report_box();
    let l: Vec<f64> = (0..3).map(|a| b.hi[a] - b.lo[a]).collect();
    let t = |p: bool| if p { "T" } else { "F" };
    format!(
        "Lattice=\"{} 0 0 0 {} 0 0 0 {}\" Origin=\"{} {} {}\" pbc=\"{} {} {}\" Time={} Step={}",
        l[0],
        l[1],
        l[2],
        b.lo[0],
        b.lo[1],
        b.lo[2],
        t(b.periodic[0]),
        t(b.periodic[1]),
        t(b.periodic[2]),
        frame.time,
        frame.step
    )
}

/// Appends one frame. `mesh` gives the faces for the cell volumes and the rest shape for pins'
/// nodes.
pub fn write_xyz_frame(
    out: &mut impl Write,
    frame: &Frame<'_>,
    mesh: &CellMesh,
    content: XyzContent,
) -> io::Result<()> {
    let cells = frame.cells();
    let pins = frame.pins.len();
    let vel = |c: usize| -> [f64; 3] {
        match &frame.velocity {
            Some([vx, vy, vz]) => {
                let r = c * NODES..(c + 1) * NODES;
                centre_of_mass(&vx[r.clone()], &vy[r.clone()], &vz[r])
            }
            None => [0.0; 3],
        }
    };
    match content {
        XyzContent::Centres => {
            writeln!(out, "{}", cells + pins)?;
            writeln!(
                out,
                "{} Properties=species:S:1:pos:R:3:id:I:1:parent:I:1:kind:I:1:volume:R:1:pressure:R:1:velo:R:3",
                lattice_keys(frame)
            )?;
            let centres = frame.centres();
            let volumes = frame.volumes(mesh.topology());
            for c in 0..cells {
                let [x, y, z] = centres[c];
                let [vx, vy, vz] = vel(c);
                let p = frame.pressures.as_ref().map_or(f64::NAN, |p| p[c]);
                writeln!(
                    out,
                    "C {x} {y} {z} {} {} 0 {} {p} {vx} {vy} {vz}",
                    frame.ids[c],
                    frame.parent_signed(c),
                    volumes[c]
                )?;
            }
            let pin_volume = {
                let (x, y, z) = mesh.rest().coordinates();
                cellsim_mesh::geometry::shape(mesh.topology(), &x, &y, &z).volume
            };
            for (k, [x, y, z]) in frame.pins.iter().enumerate() {
                let id = crate::frame::pin_id(k);
                writeln!(out, "X {x} {y} {z} {id} -1 1 {pin_volume} 0 0 0 0")?;
            }
        }
        XyzContent::Nodes => {
            writeln!(out, "{}", (cells + pins) * NODES)?;
            writeln!(
                out,
                "{} Properties=species:S:1:pos:R:3:cell:I:1:node:I:1:kind:I:1:velo:R:3",
                lattice_keys(frame)
            )?;
            for c in 0..cells {
                let id = frame.ids[c];
                for i in 0..NODES {
                    let k = c * NODES + i;
                    let v = match &frame.velocity {
                        Some([vx, vy, vz]) => [vx[k], vy[k], vz[k]],
                        None => [0.0; 3],
                    };
                    writeln!(
                        out,
                        "C {} {} {} {id} {i} 0 {} {} {}",
                        frame.x[k], frame.y[k], frame.z[k], v[0], v[1], v[2]
                    )?;
                }
            }
            let (rx, ry, rz) = mesh.rest().coordinates();
            let rc = centre_of_mass(&rx, &ry, &rz);
            for (k, p) in frame.pins.iter().enumerate() {
                let id = crate::frame::pin_id(k);
                for i in 0..NODES {
                    writeln!(
                        out,
                        "X {} {} {} {id} {i} 1 0 0 0",
                        p[0] + rx[i] - rc[0],
                        p[1] + ry[i] - rc[1],
                        p[2] + rz[i] - rc[2]
                    )?;
                }
            }
        }
    }
    Ok(())
}
