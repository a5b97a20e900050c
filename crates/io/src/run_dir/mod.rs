//! A run's output folder, owned by one type from its start to its end: what `cellsim run`,
//! `cellsim resume`, every replicate of an ensemble and the Python module's `run` write, in one
//! layout.
//!
//! - [`names`]: the files and folders of a run folder, and finding or clearing an earlier run's
//!   ([`claim`]);
//! - [`Plan`]: what a run writes and how often, kept in every checkpoint as typed
//!   [`CheckpointMeta`] with the appended files' lengths and the run's identity and timing;
//! - [`RunRecord`]: `run.json`, written when the run starts (`"ended": "running"`) and again
//!   however it ends;
//! - [`RunDir`]: a run started ([`RunDir::start`]) or continued from its newest checkpoint
//!   ([`RunDir::resume`], after the checks of [`resumable`]), the [`Hooks`](cellsim_sim::Hooks)
//!   that write its outputs and checkpoints, and [`RunDir::finish`], which writes its final
//!   outputs and says how it ended;
//! - [`ensemble`]: an ensemble's folder (its master configuration, the replicates' folders and
//!   the combined centres); [`replicates`]: running them, several at a time;
//! - [`slurm`]: the job-array script of an ensemble.
//!
//! Appended outputs (time series, extended XYZ, CellSim3D trajectory) grow under
//! `NAME.partial` and are renamed when the run ends. A checkpoint records their lengths (after
//! syncing them); a resume cuts them back to those lengths and deletes the VTP frames after the
//! checkpoint, so every frame is in the outputs exactly once.

mod claim;
pub mod ensemble;
mod meta;
pub mod names;
mod outputs;
mod record;
pub mod replicates;
mod resume;
mod session;
pub mod slurm;

use std::path::Path;

pub use claim::{claim, run_outputs_in};
pub use meta::{CheckpointMeta, Lengths, Plan, ReplicatePlan};
pub use record::RunRecord;
pub use resume::{Resumable, load_for_resume, resumable};
pub use session::{Finished, RunDir, RunEnd};

use crate::output::OutputError;

/// What kind of failure ended or refused a run: the front end's exit status follows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// Invalid input: a configuration, a checkpoint or a folder that cannot be used as asked.
    Invalid,
    /// An output could not be written (a full disk, the file-size limit, permissions).
    Failed,
    /// The simulation blew up numerically.
    BlowUp,
    /// The run stopped on request, with every output complete.
    Interrupted,
}

/// A run that could not start, or did not complete: its kind and what to tell the user (the
/// file, the cause and what to do next).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct RunError {
    /// The kind of failure.
    pub kind: ErrorKind,
    /// The message.
    pub message: String,
}

impl RunError {
    /// A failure of `kind`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> RunError {
        RunError {
            kind,
            message: message.into(),
        }
    }

    /// Invalid input.
    pub fn invalid(message: impl Into<String>) -> RunError {
        RunError::new(ErrorKind::Invalid, message)
    }

    /// An output that could not be written.
    pub fn failed(message: impl Into<String>) -> RunError {
        RunError::new(ErrorKind::Failed, message)
    }
}

impl From<OutputError> for RunError {
    fn from(e: OutputError) -> RunError {
        RunError::failed(describe(e))
    }
}

/// A write error as the user reads it: the file, the cause, and what a full disk or the
/// file-size limit means.
pub fn describe_io(path: &Path, e: &std::io::Error) -> String {
    let hint = match e.raw_os_error() {
        Some(28) => " (the disk is full)",
        Some(27) => " (the file-size limit of this process is reached: `ulimit -f`)",
        _ => "",
    };
    format!("cannot write {}: {e}{hint}", path.display())
}

/// An output error as the user reads it (see [`describe_io`]).
pub fn describe(e: OutputError) -> String {
    match e {
        OutputError::Io { path, source } => describe_io(&path, &source),
        other => other.to_string(),
    }
}

/// Writes `bytes` to `path` as a whole ([`AtomicFile`](crate::output::AtomicFile)): the file
/// has its name only when complete. Returns the path.
pub fn write_whole(path: &Path, bytes: &[u8]) -> Result<std::path::PathBuf, RunError> {
    crate::output::AtomicFile::create(path)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.finish()))
        .map_err(RunError::from)
}

/// Changed keys as a list for a message: "`run.steps` = 3000 in A, 4000 in B, ...", the first
/// six and how many more.
pub fn describe_differences(changed: &[(String, String, String)], a: &str, b: &str) -> String {
    let shown: Vec<String> = changed
        .iter()
        .take(6)
        .map(|(k, x, y)| format!("`{k}` = {x} in {a}, {y} in {b}"))
        .collect();
    let more = changed.len().saturating_sub(shown.len());
    if more > 0 {
        format!("{} and {more} more key(s)", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

/// Creates the folder `path` (and its parents) if missing.
pub(crate) fn create_folder(path: &Path) -> Result<(), RunError> {
    std::fs::create_dir_all(path)
        .map_err(|e| RunError::failed(format!("cannot create {}: {e}", path.display())))
}
