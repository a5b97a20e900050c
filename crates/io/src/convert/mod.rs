//! A CellSim3D binary trajectory or a cellsim checkpoint converted to another format: a ParaView
//! series (`.pvd` and a `.vtp` per frame), one `.vtp` frame, extended XYZ, a CSV of every node
//! ([`csv`]) or a CellSim3D trajectory again (a trajectory gives back its own bytes).
//!
//! A conversion reads its input whole ([`Input::read`]), may look at what is suspicious in it
//! ([`Input::warnings`]) and at the files it will write ([`outputs`]), then writes them
//! ([`convert`]), each whole under its final name only when complete.
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//!
//! use cellsim_io::cellsim3d_traj::{TrajHeader, TrajWriter};
//! use cellsim_io::convert::{ConvertOptions, Format, Input, convert};
//! use cellsim_mesh::{CellMesh, NODES};
//!
//! // A trajectory of one cell at the rest shape, two frames.
//! let mesh = CellMesh::c180();
//! let (x, y, z) = mesh.rest().coordinates();
//! let header = TrajHeader { cells: 1, type_flag: 0, max_frames: 2 };
//! let mut w = TrajWriter::new(std::io::Cursor::new(Vec::new()), header).unwrap();
//! for step in [0, 100] {
//!     w.write_frame(step, &[0], None, &x, &y, &z).unwrap();
//! }
//! let bytes = w.finish().unwrap().into_inner();
//!
//! let input = Input::from_bytes(&bytes, "memory.bin", false, 1e-4).unwrap();
//! assert_eq!(input.len(), 2);
//! assert!(input.warnings(&mesh, None).is_empty());
//! let dir = std::env::temp_dir().join(format!("cellsim-convert-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let out = dir.join("nodes.csv");
//! let options = ConvertOptions { format: Format::Csv, nodes: false };
//! convert(&input, &out, &mesh, &options, &AtomicBool::new(false)).unwrap();
//! let csv = std::fs::read_to_string(&out).unwrap();
//! assert_eq!(csv.lines().count(), 1 + 2 * NODES);
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

pub mod csv;
mod error;
mod input;
mod warnings;

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use cellsim_mesh::CellMesh;

use crate::cellsim3d_traj::{TrajError, TrajHeader, TrajWriter};
use crate::output::{AtomicFile, OutputError};
use crate::vtk::{PvdEntry, VtpOptions, frame_file_name, write_pvd, write_vtp};
use crate::xyz::{XyzContent, write_xyz_frame};

pub use error::ConvertError;
pub use input::Input;
pub use warnings::InputWarning;

/// The formats a conversion writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A ParaView series: the `.pvd` collection, and a `.vtp` file per frame in a `frames/`
    /// folder beside it.
    Pvd,
    /// One `.vtp` frame (of an input of one frame).
    Vtp,
    /// Extended XYZ, every frame in one file: cell centres, or every node.
    Xyz,
    /// A CSV of every node ([`csv`]).
    Csv,
    /// CellSim3D's binary trajectory.
    Cellsim3d,
}

impl Format {
    /// Every format, in the order the messages list them.
    pub const ALL: [Format; 5] = [
        Format::Pvd,
        Format::Vtp,
        Format::Xyz,
        Format::Csv,
        Format::Cellsim3d,
    ];

    /// The format's name: `pvd`, `vtp`, `xyz`, `csv` or `cellsim3d`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Pvd => "pvd",
            Format::Vtp => "vtp",
            Format::Xyz => "xyz",
            Format::Csv => "csv",
            Format::Cellsim3d => "cellsim3d",
        }
    }

    /// The format of a name as [`Format::name`] gives it, in any case.
    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(name))
    }

    /// The format a file's extension names, in any case: `.pvd`, `.vtp`, `.xyz` or `.extxyz`,
    /// `.csv`, `.bin` or `.traj` (CellSim3D's trajectory).
    pub fn of_extension(extension: &str) -> Option<Format> {
        match extension.to_ascii_lowercase().as_str() {
            "pvd" => Some(Format::Pvd),
            "vtp" => Some(Format::Vtp),
            "xyz" | "extxyz" => Some(Format::Xyz),
            "csv" => Some(Format::Csv),
            "bin" | "traj" => Some(Format::Cellsim3d),
            _ => None,
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConvertOptions {
    /// The output format.
    pub format: Format,
    /// In extended XYZ, every node instead of the cell centres (the other formats ignore it).
    pub nodes: bool,
}

/// The folder a series' files go in: the output's, or the current one for a bare file name.
fn series_dir(output: &Path) -> &Path {
    output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The files a conversion of `input` to `output` in `format` writes: `output`, and for a series
/// each frame's `frames/frame_<step>.vtp` beside it.
pub fn outputs(input: &Input, output: &Path, format: Format) -> Vec<PathBuf> {
    let mut files = vec![output.to_path_buf()];
    if format == Format::Pvd {
        let dir = series_dir(output);
        files.extend(input.steps().map(|s| dir.join(frame_file_name(s))));
    }
    files
}

/// An error of the [`AtomicFile`] `path`, naming the file.
fn write_error(path: &Path) -> impl FnOnce(OutputError) -> ConvertError + '_ {
    move |e| match e {
        OutputError::Io { path, source } => ConvertError::Write { path, source },
        // Only an appended file can be shorter than recorded; a whole file's errors are I/O.
        other @ OutputError::Shorter { .. } => ConvertError::Write {
            path: path.to_path_buf(),
            source: std::io::Error::other(other.to_string()),
        },
    }
}

/// Writes the whole file `path` with `write`, under a temporary name until it is complete.
fn write_whole(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> Result<(), ConvertError>,
) -> Result<(), ConvertError> {
    let mut file = AtomicFile::create(path).map_err(write_error(path))?;
    write(file.writer())?;
    file.finish().map_err(write_error(path))?;
    Ok(())
}

/// Converts `input` to `output` as `options` ask, drawing cells with `mesh` (its faces for VTP
/// and the cell volumes, its numbering for the nodes). Each file is written whole under its
/// final name only when complete; a series writes its frames first and its `.pvd` last.
/// `stop` is looked at before each frame (and before a trajectory is written): once raised, the
/// conversion ends with [`ConvertError::Stopped`], the files written so far whole.
pub fn convert(
    input: &Input,
    output: &Path,
    mesh: &CellMesh,
    options: &ConvertOptions,
    stop: &AtomicBool,
) -> Result<(), ConvertError> {
    let stopped = |done: usize| ConvertError::Stopped {
        done,
        output: output.to_path_buf(),
    };
    let io_error = |path: &Path| {
        let path = path.to_path_buf();
        move |source: std::io::Error| ConvertError::Write { path, source }
    };
    match options.format {
        Format::Vtp => {
            let [f] = &input.frames[..] else {
                return Err(ConvertError::OneFrame {
                    input: input.name.clone(),
                    frames: input.len(),
                });
            };
            write_whole(output, |w| {
                write_vtp(w, &f.view(), mesh, &VtpOptions::default()).map_err(io_error(output))
            })?;
        }
        Format::Pvd => {
            let dir = series_dir(output);
            let frames = dir.join("frames");
            std::fs::create_dir_all(&frames).map_err(|source| ConvertError::CreateDir {
                path: frames,
                source,
            })?;
            let mut entries = Vec::new();
            for (done, f) in input.frames().enumerate() {
                if stop.load(Ordering::SeqCst) {
                    return Err(stopped(done));
                }
                let name = frame_file_name(f.step);
                let path = dir.join(&name);
                write_whole(&path, |w| {
                    write_vtp(w, &f, mesh, &VtpOptions::default()).map_err(io_error(&path))
                })?;
                entries.push(PvdEntry {
                    time: f.time,
                    step: f.step,
                    file: name,
                });
            }
            write_whole(output, |w| write_pvd(w, &entries).map_err(io_error(output)))?;
        }
        Format::Xyz => {
            let content = if options.nodes {
                XyzContent::Nodes
            } else {
                XyzContent::Centres
            };
            write_whole(output, |w| {
                for (done, f) in input.frames().enumerate() {
                    if stop.load(Ordering::SeqCst) {
                        return Err(stopped(done));
                    }
                    write_xyz_frame(w, &f, mesh, content).map_err(io_error(output))?;
                }
                Ok(())
            })?;
        }
        Format::Csv => {
            write_whole(output, |w| {
                csv::write_csv_header(w).map_err(io_error(output))?;
                for (done, f) in input.frames().enumerate() {
                    if stop.load(Ordering::SeqCst) {
                        return Err(stopped(done));
                    }
                    csv::write_csv_frame(w, &f).map_err(io_error(output))?;
                }
                Ok(())
            })?;
        }
        Format::Cellsim3d => {
            let bytes = trajectory_bytes(input).map_err(|source| ConvertError::Trajectory {
                path: output.to_path_buf(),
                source,
            })?;
            if stop.load(Ordering::SeqCst) {
                return Err(stopped(0));
            }
            write_whole(output, |w| w.write_all(&bytes).map_err(io_error(output)))?;
        }
    }
    Ok(())
}

/// The input as a CellSim3D trajectory: a trajectory's own header and frames as read (the same
/// bytes), a checkpoint's frame under a header of no types.
fn trajectory_bytes(input: &Input) -> Result<Vec<u8>, TrajError> {
    let header = input.header().unwrap_or(TrajHeader {
        cells: 0,
        type_flag: 0,
        max_frames: input.len() as i32,
    });
    let mut w = TrajWriter::new(std::io::Cursor::new(Vec::new()), header)?;
    match &input.trajectory {
        Some(t) => {
            for f in &t.frames {
                w.write_frame_raw(f)?;
            }
        }
        None => {
            for f in &input.frames {
                w.write_frame(f.step, &f.ids, None, &f.pos[0], &f.pos[1], &f.pos[2])?;
            }
        }
    }
    Ok(w.finish()?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_are_named_by_their_name_or_extension_in_any_case() {
        for f in Format::ALL {
            assert_eq!(Format::from_name(&f.name().to_uppercase()), Some(f));
            assert_eq!(f.to_string(), f.name());
        }
        assert_eq!(Format::from_name("traj"), None);
        assert_eq!(Format::of_extension("EXTXYZ"), Some(Format::Xyz));
        assert_eq!(Format::of_extension("traj"), Some(Format::Cellsim3d));
        assert_eq!(Format::of_extension("bin"), Some(Format::Cellsim3d));
        assert_eq!(Format::of_extension("doc"), None);
    }

    #[test]
    fn a_series_lists_its_frames_beside_it() {
        let bytes = {
            let header = TrajHeader {
                cells: 0,
                type_flag: 0,
                max_frames: 2,
            };
            let mut w = TrajWriter::new(std::io::Cursor::new(Vec::new()), header).unwrap();
            for step in [0, 500] {
                w.write_frame(step, &[], None, &[], &[], &[]).unwrap();
            }
            w.finish().unwrap().into_inner()
        };
        let input = Input::from_bytes(&bytes, "t.bin", false, 1e-4).unwrap();
        let names = |out: &str, format| -> Vec<String> {
            outputs(&input, Path::new(out), format)
                .iter()
                .map(|p| p.display().to_string())
                .collect()
        };
        assert_eq!(
            names("c.pvd", Format::Pvd),
            [
                "c.pvd",
                "./frames/frame_0000000000.vtp",
                "./frames/frame_0000000500.vtp"
            ]
        );
        assert_eq!(
            names("d/c.pvd", Format::Pvd)[2],
            "d/frames/frame_0000000500.vtp"
        );
        assert_eq!(names("d/c.xyz", Format::Xyz), ["d/c.xyz"]);
    }
}
