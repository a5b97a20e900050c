//! The output directory of a command: creating it, checking that it can be written, and
//! locking it for one writer (with a warning where the file system has no locks). Shared by
//! `run`, `resume`, `ensemble`, `study` and `analyze`; what a run's folder holds is
//! [`cellsim_io::run_dir`]'s.

use std::path::Path;

use cellsim_io::lock::{DirLock, LockError};
use cellsim_io::run_dir::replicates::no_lock_warning;

/// Locks `dir` for this process alone (`exclusive`) or with the other tasks of a job array,
/// for as long as the returned lock lives. On a file system without locks (some cluster mounts)
/// the command goes ahead with a warning and without the lock.
pub fn lock_dir(dir: &Path, exclusive: bool) -> Result<Option<DirLock>, crate::exit::Failure> {
    let lock = if exclusive {
        DirLock::exclusive(dir)
    } else {
        DirLock::shared(dir)
    };
    match lock {
        Ok(l) => Ok(Some(l)),
        Err(LockError::Unsupported { path, source }) => {
            eprintln!("{}", no_lock_warning(&path, &source, dir));
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
}

/// Creates the output directory `dir` (given as `option`, such as `--out`) if it is missing;
/// a path that exists as something else than a directory is refused by name.
pub fn create_out_dir(dir: &Path, option: &str) -> Result<(), String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!(
            "{option} {}: that path is a file, not a directory; give a directory (it is created \
             if missing)",
            dir.display()
        ));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create the output directory {}: {e}", dir.display()))
}

/// Creates the output directory `dir` of `--out` and checks that it can be written.
pub fn prepare_out_dir(dir: &Path) -> Result<(), String> {
    create_out_dir(dir, "--out")?;
    let probe = dir.join(".cellsim-write-test");
    std::fs::write(&probe, b"")
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            format!(
                "the output directory {} is not writable: {e}",
                dir.display()
            )
        })
}
