//! Why a conversion did not complete.

use std::path::PathBuf;

use crate::cellsim3d_traj::TrajError;

/// A conversion's failure; every message names the file it is about.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// The input cannot be read, is neither of the formats a conversion reads, or is damaged;
    /// the message names the file and, where it can, what the file looks like instead.
    #[error("{0}")]
    Input(String),
    /// A `.vtp` file was asked of an input of several frames.
    #[error(
        "{input} holds {frames} frames; a .vtp file holds one: convert to a .pvd series instead"
    )]
    OneFrame {
        /// The input, as messages show it.
        input: String,
        /// Its number of frames.
        frames: usize,
    },
    /// An output file could not be created, written or given its final name.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file (its final name, never the temporary one).
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The folder of a series' frames could not be created.
    #[error("cannot create {}: {source}", path.display())]
    CreateDir {
        /// The folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The frames cannot be written as a CellSim3D trajectory (a step or id beyond its 32-bit
    /// fields).
    #[error("cannot write {}: {source}", path.display())]
    Trajectory {
        /// The output.
        path: PathBuf,
        /// The cause.
        source: TrajError,
    },
    /// The stop flag was raised: the files written so far are whole, `output` is not.
    #[error(
        "stopped after {done} of the frames; {} is not complete (run the conversion again)",
        output.display()
    )]
    Stopped {
        /// Frames written before the stop.
        done: usize,
        /// The output named on the command line (a series' `.pvd` is written last).
        output: PathBuf,
    },
}
