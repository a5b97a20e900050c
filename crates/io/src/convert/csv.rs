//! The CSV of every node a conversion writes: one row per node of every cell of every frame.
//!
//! ```text
//! step,t,cell,parent,node,x,y,z
//! 0,0,0,,0,-0.22269262373447418,0.5333973169326782,0.9661080241203308
//! 0,0,0,,1,-0.11150115728378296,0.552983283996582,1.042309284210205
//! ```
//!
//! `cell` is the stable id, `parent` its mother's id (empty for an initial cell and where the
//! input does not know it: trajectories carry no parents), `node` the index 0..179 in the mesh's
//! numbering; numbers are written as Rust prints an `f64`, the shortest text that reads back to
//! the same value (a trajectory's single-precision coordinates widened exactly, hence their
//! long digits).

use std::io::{self, Write};

use cellsim_mesh::NODES;
use cellsim_sim::NO_PARENT;
use cellsim_sim::frame::Frame;

/// The header line of the CSV, without its line break.
pub const CSV_HEADER: &str = "step,t,cell,parent,node,x,y,z";

/// Writes the header line.
pub fn write_csv_header(out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{CSV_HEADER}")
}

/// Writes the rows of every node of `frame`, cell after cell.
pub fn write_csv_frame(out: &mut impl Write, frame: &Frame<'_>) -> io::Result<()> {
    for (c, &id) in frame.ids.iter().enumerate() {
        let parent = match &frame.parents {
            Some(p) if p[c] != NO_PARENT => p[c].to_string(),
            _ => String::new(),
        };
        for i in 0..NODES {
            let k = c * NODES + i;
            writeln!(
                out,
                "{},{},{id},{parent},{i},{},{},{}",
                frame.step, frame.time, frame.x[k], frame.y[k], frame.z[k]
            )?;
        }
    }
    Ok(())
}
