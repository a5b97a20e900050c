//! Exit statuses: what a script or a batch system learns from `$?`.
//!
//! | status | meaning |
//! |---|---|
//! | 0 | completed |
//! | 1 | failed while running: an output could not be written (disk full, permissions), a replicate failed |
//! | 2 | invalid input: arguments, configuration, input files, or an output directory that holds another run |
//! | 3 | numerical blow-up: the state is in `blowup-snapshot.csv`, the last good checkpoint is kept |
//! | 130 | interrupted by Ctrl-C, SIGTERM or SIGHUP: every output is complete, and a checkpointed run continues with `cellsim resume` |
//!
//! The same table is in the README ("Exit statuses").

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
}

impl Exit {
    /// The process exit status.
    pub fn code(self) -> u8 {
        match self {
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
            if stop.load(Ordering::SeqCst) && f.exit != Exit::BlowUp {
                f.exit = Exit::Interrupted;
            }
            if !f.message.is_empty() {
                eprintln!("error: {}", f.message);
            }
            ExitCode::from(f.exit.code())
        }
    }
}
