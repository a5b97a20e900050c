//! Exit statuses: what a script or a batch system learns from `$?`.
//!
//! | status | meaning |
//! |---|---|
//! | 0 | completed (also when the reader of standard output closed it early) |
//! | 1 | failed while running: an output or standard output could not be written (disk full, the file-size limit, permissions); a replicate failed so |
//! | 2 | invalid input: arguments, configuration, input files, or an output directory that cannot be created, holds another run or is in use by a running cellsim |
//! | 3 | numerical blow-up: the state is in `blowup-snapshot.csv`, the last good checkpoint is kept |
//! | 130 | interrupted by Ctrl-C, SIGTERM or SIGHUP: every output is complete, and a checkpointed run continues with `cellsim resume` |
//!
//! The same table is in the README ("Exit statuses"), with what each command does on a signal.
//! An ensemble whose replicates fail in different ways exits with the worst of their kinds
//! ([`cellsim_io::run_dir::replicates::ReplicatesOutcome::error`]).

use std::io::Write;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a command did not complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Failed while running (I/O).
    Failed,
    /// Invalid input or a refused output directory.
    Invalid,
    /// Numerical blow-up.
    BlowUp,
    /// Stopped by a signal, outputs complete.
    Interrupted,
    /// The reader of standard output went away (`cellsim presets | head -1`): it has what it
    /// wanted, so the command ends quietly, as completed.
    ReaderGone,
}

impl Exit {
    /// The process exit status.
    pub fn code(self) -> u8 {
        match self {
            Exit::ReaderGone => 0,
            Exit::Failed => 1,
            Exit::Invalid => 2,
            Exit::BlowUp => 3,
            Exit::Interrupted => 130,
        }
    }
}

/// A command's failure: its kind and the message shown after `error:` (none when empty).
#[derive(Debug)]
pub struct Failure {
    /// What kind of failure, hence the exit status.
    pub exit: Exit,
    /// What to tell the user.
    pub message: String,
}

impl Failure {
    /// A failure of `exit`'s kind.
    pub fn new(exit: Exit, message: impl Into<String>) -> Failure {
        Failure {
            exit,
            message: message.into(),
        }
    }

    /// A failure while running: an output that could not be written.
    pub fn failed(message: impl Into<String>) -> Failure {
        Failure::new(Exit::Failed, message)
    }

    /// The command stopped on a signal; `message` says what was (not) written.
    pub fn interrupted(message: impl Into<String>) -> Failure {
        Failure::new(Exit::Interrupted, message)
    }
}

/// Writes `text` to standard output. A reader that went away (a closed pipe) ends the command
/// quietly ([`Exit::ReaderGone`]); any other error (a full device) is a failure naming standard
/// output.
pub fn print_out(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            Err(Failure::new(Exit::ReaderGone, ""))
        }
        Err(e) => Err(Failure::failed(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// A thread count as the user gives it (`-j/--threads`, `--parallel`): a whole number that
/// [`cellsim_io::run_dir::replicates::check_threads`] accepts.
pub fn parse_threads(s: &str) -> Result<usize, String> {
    let n = s
        .trim()
        .parse::<usize>()
        .map_err(|_| format!("'{s}' is not a number of threads; expected a whole number ≥ 1"))?;
    cellsim_io::run_dir::replicates::check_threads(n)
}

impl From<cellsim_io::lock::LockError> for Failure {
    fn from(e: cellsim_io::lock::LockError) -> Failure {
        match e {
            busy @ cellsim_io::lock::LockError::Busy { .. } => {
                Failure::new(Exit::Invalid, busy.to_string())
            }
            // Callers warn and go on (out_dir::lock_dir); as a failure, it is one of the system's.
            other => Failure::failed(other.to_string()),
        }
    }
}

/// Errors described as text are invalid input unless said otherwise.
impl From<String> for Failure {
    fn from(message: String) -> Failure {
        Failure::new(Exit::Invalid, message)
    }
}

impl From<&str> for Failure {
    fn from(message: &str) -> Failure {
        Failure::new(Exit::Invalid, message)
    }
}

/// Prints the failure and gives the exit status. A command that failed after a stop was
/// requested (an ensemble's replicates stop with an error saying where) counts as interrupted.
pub fn report(result: Result<(), Failure>, stop: &AtomicBool) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(mut f) => {
            if stop.load(Ordering::SeqCst) && !matches!(f.exit, Exit::BlowUp | Exit::ReaderGone) {
                f.exit = Exit::Interrupted;
            }
            if !f.message.is_empty() {
                // Not eprintln!, which panics where standard error cannot be written.
                let prefix = if f.exit == Exit::Interrupted {
                    "interrupted"
                } else {
                    "error"
                };
                let _ = writeln!(std::io::stderr(), "{prefix}: {}", f.message);
            }
            ExitCode::from(f.exit.code())
        }
    }
}
