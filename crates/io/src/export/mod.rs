//! Export of a [`Config`] as a CellSim3D input file (`inp.json`), the inverse of
//! [`import`](crate::import).
//!
//! The file is written for CellSim3D's `multigpu_y` branch (the paper authors' code) run on one
//! MPI rank as `CellDiv N inp.json 1 1 1`, N being [`Export::cells`]. Every section and key that
//! branch reads is written, so that nothing reads as 0 by being missing; the features cellsim
//! does not have (ECM, colloids, a second cell type, restarts) are written switched off;
//! apoptosis, the centre-of-mass corrections, asymmetric division and counting are written as
//! the configuration has them. Every cellsim setting that CellSim3D cannot express is
//! named in [`Export::no_counterpart`], and every mapping that is not one to one (a transposed
//! box, a shifted line of cells, a seed brought into CellSim3D's range) in [`Export::notes`].
//!
//! CellSim3D's stiffnesses are factors of `Youngs_mod` E, which is also its angle stiffness
//! and a hundredth of its wall stiffness: E is cellsim's angle stiffness (the paper's 1000),
//! and the bond, adhesion and repulsion stiffnesses are written as factors of it.

mod document;
mod extras;
mod mapping;

use cellsim_sim::config::{Config, ConfigError, LayoutKind, PlaneAxis};

/// The result of an export.
#[derive(Clone, Debug, PartialEq)]
pub struct Export {
    /// The `inp.json` text.
    pub json: String,
    /// The number of initial cells, CellSim3D's first command-line argument.
    pub cells: usize,
    /// Whether x and y were swapped (CellSim3D lays a line of cells along y only).
    pub transposed: bool,
    /// cellsim settings CellSim3D cannot express, one line each (what was written instead).
    pub no_counterpart: Vec<String>,
    /// Mappings that are not one to one, one line each.
    pub notes: Vec<String>,
}

impl Export {
    /// The command line that runs the export (from a directory holding it as `inp.json` and
    /// CellSim3D's mesh files).
    pub fn command_line(&self) -> String {
        format!("CellDiv {} inp.json 1 1 1", self.cells)
    }
}

/// Exports `config` (validated first) as CellSim3D's `inp.json`.
pub fn export_cellsim3d(config: &Config) -> Result<Export, ConfigError> {
    config.validate("the configuration to export")?;
    let mut none: Vec<String> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let c = transposed_if_needed(config, &mut notes);
    let transposed = c.layout.kind == LayoutKind::Line && config.layout.axis == PlaneAxis::X;
    let m = mapping::map(&c, &mut none, &mut notes);
    extras::check(&c, &mut none, &mut notes);
    Ok(Export {
        json: document::document(&c, &m),
        cells: m.domain.cells,
        transposed,
        no_counterpart: none,
        notes,
    })
}

/// The configuration with x and y swapped when its line of cells runs along x: CellSim3D lays
/// a line along y only. Everything that names an axis is swapped.
fn transposed_if_needed(config: &Config, notes: &mut Vec<String>) -> Config {
    let mut c = config.clone();
    if c.layout.kind != LayoutKind::Line || c.layout.axis != PlaneAxis::X {
        return c;
    }
    std::mem::swap(&mut c.domain.x, &mut c.domain.y);
    c.layout.origin.swap(0, 1);
    c.layout.axis = PlaneAxis::Y;
    std::mem::swap(&mut c.layout.nx, &mut c.layout.ny);
    c.division.plane_vector.swap(0, 1);
    c.disorder.axis = match c.disorder.axis {
        PlaneAxis::X => PlaneAxis::Y,
        PlaneAxis::Y => PlaneAxis::X,
    };
    notes.push(
        "x and y are swapped: CellSim3D lays its line of cells along y, this configuration's \
         line runs along x (read CellSim3D's x as cellsim's y and back)"
            .into(),
    );
    c
}
