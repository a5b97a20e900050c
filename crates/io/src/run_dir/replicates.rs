//! Running an ensemble's replicates: each in its own folder, locked while it runs and continued
//! from its newest checkpoint where an earlier attempt left one; several at a time, with the
//! threads shared out between them. Results never depend on how many run at once.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use cellsim_sim::Config;

use super::ensemble::open_replicate;
use super::names::replicate_dir;
use super::{ErrorKind, RunError, describe_io};
use crate::lock::{DirLock, LockError};

/// What the replicates report as they run, for the caller to show.
#[derive(Debug)]
pub enum ReplicateEvent<'a> {
    /// Replicate `k`'s checkpoints could not be continued (`why`); it starts over.
    StartedOver {
        /// The replicate.
        k: u64,
        /// Why.
        why: &'a str,
    },
    /// Replicate `k`'s folder could not be locked because its file system has no locks; it
    /// runs without the lock ([`no_lock_warning`] says what that risks).
    NoLock {
        /// The replicate.
        k: u64,
        /// The warning.
        warning: String,
    },
    /// Replicate `k` completed after `wall` seconds (this attempt and earlier ones) on
    /// `threads` threads.
    Finished {
        /// The replicate.
        k: u64,
        /// Wall seconds.
        wall: f64,
        /// Threads.
        threads: usize,
    },
}

/// The warning where `dir` runs unlocked because the file system of its lock file `path` has
/// no locks (`source`: what it answered).
pub fn no_lock_warning(path: &Path, source: &std::io::Error, dir: &Path) -> String {
    format!(
        "warning: cannot lock {} ({source}): this file system has no locks, so a second \
         cellsim writing into {} at the same time would not be refused",
        path.display(),
        dir.display()
    )
}

/// Runs replicate `k` of `master` into its folder in `out` (created and locked here),
/// continuing it from its newest checkpoint where an earlier attempt left one. Returns the wall
/// time of this attempt and the earlier ones. However it ends, its `run.json` says how
/// (completed, interrupted, blow-up or error) and its time series is whole; a blow-up also
/// leaves the state in `blowup-snapshot.csv`.
pub fn run_replicate(
    master: &Config,
    k: u64,
    out: &Path,
    node_snapshots: bool,
    stop: &AtomicBool,
    report: &(dyn Fn(ReplicateEvent<'_>) + Sync),
) -> Result<f64, RunError> {
    let dir = replicate_dir(out, k);
    std::fs::create_dir_all(&dir).map_err(|e| RunError::failed(describe_io(&dir, &e)))?;
    // Held while the replicate runs: two tasks given the same replicate cannot both write it.
    let _lock = match DirLock::exclusive(&dir) {
        Ok(l) => Some(l),
        Err(LockError::Unsupported { path, source }) => {
            report(ReplicateEvent::NoLock {
                k,
                warning: no_lock_warning(&path, &source, &dir),
            });
            None
        }
        Err(busy @ LockError::Busy { .. }) => return Err(RunError::invalid(busy.to_string())),
        Err(e) => return Err(RunError::failed(e.to_string())),
    };
    let started = Instant::now();
    let mut r = open_replicate(master, k, out, node_snapshots)?;
    if let Some(why) = &r.started_over {
        report(ReplicateEvent::StartedOver { k, why });
    }
    let prior = r.run.prior_wall_seconds();
    let outcome = r.run.runner(Some(stop)).run(&mut r.sim, &mut r.run);
    r.run.finish(&r.sim, outcome)?;
    Ok(prior + started.elapsed().as_secs_f64())
}

/// Checks a number of worker threads: at least 1, and at most max(cores, 1024), since more
/// only cost the time to create them (minutes for 100,000) and change no result. The message
/// says what would be valid.
pub fn check_threads(n: usize) -> Result<usize, String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max = cores.max(1024);
    match n {
        0 => Err("give at least 1 (or leave it out for all cores)".into()),
        n if n > max => Err(format!(
            "at most {max} threads (this machine has {cores} cores; results are the same on any \
             number of threads)"
        )),
        n => Ok(n),
    }
}

/// How [`run_replicates`] ended.
#[derive(Debug, Default)]
pub struct ReplicatesOutcome {
    /// How many replicates were started (fewer than asked when `stop` was set).
    pub started: usize,
    /// The replicates that did not complete, with why (`None`: a failure before any replicate
    /// started, such as a thread pool that could not be built).
    pub errors: Vec<(Option<u64>, RunError)>,
}

impl ReplicatesOutcome {
    /// The replicates' failures as one error, of the worst of their kinds (a failure to write
    /// before a blow-up, a blow-up before invalid input, invalid input before a stop), its
    /// message each replicate's on a line of its own, naming the replicate; `None` when every
    /// replicate completed.
    pub fn error(&self) -> Option<RunError> {
        let rank = |e: &RunError| match e.kind {
            ErrorKind::Failed => 0,
            ErrorKind::BlowUp => 1,
            ErrorKind::Invalid => 2,
            ErrorKind::Interrupted => 3,
        };
        let worst = self.errors.iter().map(|(_, e)| e).min_by_key(|e| rank(e))?;
        let text: Vec<String> = self
            .errors
            .iter()
            .map(|(k, e)| match k {
                Some(k) if !e.message.starts_with(&format!("replicate {k}")) => {
                    format!("replicate {k}: {}", e.message)
                }
                _ => e.message.clone(),
            })
            .collect();
        Some(RunError::new(worst.kind, text.join("\n")))
    }
}

/// Runs the replicates `todo` of `master`, `parallel` at a time with `threads` threads shared
/// out between them, each by [`run_replicate`]; once `stop` is set no further one starts.
pub fn run_replicates(
    master: &Config,
    todo: &[u64],
    out: &Path,
    threads: usize,
    parallel: usize,
    node_snapshots: bool,
    stop: &AtomicBool,
    report: &(dyn Fn(ReplicateEvent<'_>) + Sync),
) -> ReplicatesOutcome {
    let parallel = parallel.clamp(1, todo.len().max(1));
    let per = (threads / parallel).max(1);
    let next = AtomicUsize::new(0);
    let started = AtomicUsize::new(0);
    let errors = Mutex::new(Vec::new());
    let push = |k: Option<u64>, e: RunError| {
        errors
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push((k, e))
    };
    std::thread::scope(|scope| {
        for _ in 0..parallel {
            scope.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new().num_threads(per).build() {
                    Ok(p) => p,
                    Err(e) => {
                        let message = format!("cannot start {per} threads: {e}");
                        push(None, RunError::failed(message));
                        return;
                    }
                };
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= todo.len() || stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let k = todo[i];
                    started.fetch_add(1, Ordering::SeqCst);
                    match pool
                        .install(|| run_replicate(master, k, out, node_snapshots, stop, report))
                    {
                        Ok(wall) => report(ReplicateEvent::Finished {
                            k,
                            wall,
                            threads: per,
                        }),
                        Err(e) => push(Some(k), e),
                    }
                }
            });
        }
    });
    ReplicatesOutcome {
        started: started.load(Ordering::SeqCst),
        errors: errors.into_inner().unwrap_or_else(|p| p.into_inner()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outcome_error_has_the_worst_kind_and_names_every_replicate() {
        let none = ReplicatesOutcome::default();
        assert!(none.error().is_none());
        let outcome = ReplicatesOutcome {
            started: 3,
            errors: vec![
                (Some(0), RunError::invalid("replicate 0: a bad pin file")),
                (
                    Some(2),
                    RunError::new(ErrorKind::BlowUp, "blew up at step 7"),
                ),
                (Some(1), RunError::failed("disk full")),
                (None, RunError::failed("cannot start 4 threads")),
            ],
        };
        let e = outcome.error().unwrap();
        assert_eq!(e.kind, ErrorKind::Failed);
        assert_eq!(
            e.message,
            "replicate 0: a bad pin file\nreplicate 2: blew up at step 7\nreplicate 1: disk full\n\
             cannot start 4 threads"
        );
        let blow_up = ReplicatesOutcome {
            started: 2,
            errors: vec![
                (Some(4), RunError::invalid("x")),
                (Some(5), RunError::new(ErrorKind::BlowUp, "y")),
            ],
        };
        assert_eq!(blow_up.error().unwrap().kind, ErrorKind::BlowUp);
    }
}
