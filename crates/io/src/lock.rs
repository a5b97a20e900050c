//! Output directories in use: an advisory lock on a lock file held for as long as a process
//! writes into the directory.
//!
//! A run takes [`DirLock::exclusive`] on its output directory before it looks at what is there,
//! so a second run (with `--overwrite` or not) or a `resume` of the same directory is refused
//! while the first is alive; the tasks of a job array share an ensemble's folder
//! ([`DirLock::shared`]) and each takes its replicate's own folder exclusively. The lock is the
//! operating system's (`flock` on Unix), held by the open file: it ends with the process however
//! the process ends, so a run killed with SIGKILL leaves nothing locked. The lock file itself
//! stays (removing it would let a second process lock a new file while a third still holds the
//! old one); it is empty and belongs to no run.

use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

/// The lock file's name inside a locked directory.
pub const LOCK_FILE: &str = ".cellsim.lock";

/// Why a directory could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another live process holds the lock.
    #[error(
        "{dir} is in use by another cellsim process that is still running (it holds {lock}): wait for it to end, or choose another directory"
    )]
    Busy {
        /// The directory.
        dir: PathBuf,
        /// Its lock file.
        lock: PathBuf,
    },
    /// The file system does not lock files (some network and cluster mounts).
    #[error("cannot lock {path}: {source} (the file system does not support locks)")]
    Unsupported {
        /// The lock file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The lock file could not be opened or locked.
    #[error("cannot lock {path}: {source}")]
    Io {
        /// The lock file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Whether `e` says that the file system has no locks (ENOLCK, ENOSYS, EOPNOTSUPP, EINVAL: what
/// NFS without a lock manager and Lustre without `flock` answer).
fn unsupported(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::Unsupported
        || matches!(e.raw_os_error(), Some(22 | 37 | 38 | 95))
}

/// A held lock on a directory; dropping it (or the end of the process) releases it.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
    dir: PathBuf,
}

impl DirLock {
    /// Locks `dir` (which must exist) for this process alone.
    pub fn exclusive(dir: &Path) -> Result<DirLock, LockError> {
        Self::take(dir, true)
    }

    /// Locks `dir` together with other shared holders (the tasks of one ensemble), against any
    /// exclusive holder.
    pub fn shared(dir: &Path) -> Result<DirLock, LockError> {
        Self::take(dir, false)
    }

    fn take(dir: &Path, exclusive: bool) -> Result<DirLock, LockError> {
        let path = dir.join(LOCK_FILE);
        let io = |source| LockError::Io {
            path: path.clone(),
            source,
        };
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io)?;
        let locked = if exclusive {
            file.try_lock()
        } else {
            file.try_lock_shared()
        };
        match locked {
            Ok(()) => Ok(DirLock {
                _file: file,
                dir: dir.to_path_buf(),
            }),
            Err(TryLockError::WouldBlock) => Err(LockError::Busy {
                dir: dir.to_path_buf(),
                lock: path,
            }),
            Err(TryLockError::Error(e)) if unsupported(&e) => {
                Err(LockError::Unsupported { path, source: e })
            }
            Err(TryLockError::Error(e)) => Err(io(e)),
        }
    }

    /// The locked directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exclusive_lock_excludes_every_other_and_shared_locks_share() {
        let dir = std::env::temp_dir().join(format!("cellsim-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = DirLock::exclusive(&dir).unwrap();
        assert!(matches!(
            DirLock::exclusive(&dir),
            Err(LockError::Busy { .. })
        ));
        assert!(matches!(DirLock::shared(&dir), Err(LockError::Busy { .. })));
        drop(a);
        let s1 = DirLock::shared(&dir).unwrap();
        let s2 = DirLock::shared(&dir).unwrap();
        let e = DirLock::exclusive(&dir).unwrap_err().to_string();
        assert!(e.contains("in use by another cellsim process"), "{e}");
        drop((s1, s2));
        let again = DirLock::exclusive(&dir).unwrap();
        assert_eq!(again.dir(), dir);
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
