//! The output directory of a run: the files and folders a run writes there, claiming a
//! directory that may hold an earlier run's outputs, creating it, and locking it for one
//! writer. Shared by `run`, `resume`, `ensemble`, `study` and `analyze`.

use std::path::{Path, PathBuf};

use cellsim_io::lock::{DirLock, LockError};

/// The files `cellsim run` writes into its output directory (each also under a temporary
/// `.partial` name while it is written).
pub const RUN_FILES: &[&str] = &[
    "timeseries.csv",
    "snapshot.csv",
    "colony.png",
    "config.toml",
    "run.json",
    "colony.xyz",
    "colony.pvd",
    "trajectory.cellsim3d.bin",
    "blowup-snapshot.csv",
];

/// The folders of `cellsim run`'s output directory, with the ending of the files it writes there.
pub const RUN_FOLDERS: &[(&str, &str)] = &[("frames", ".vtp"), ("checkpoints", ".ckpt")];

/// The entries of `dir` that a run writes: its files, their temporary `.partial` forms, and the
/// frames and checkpoints in its folders.
pub fn run_outputs_in(dir: &Path) -> Vec<PathBuf> {
    use cellsim_io::output::AtomicFile;
    let names = |d: &Path| -> Vec<(String, PathBuf)> {
        std::fs::read_dir(d)
            .map(|rd| {
                rd.filter_map(Result::ok)
                    .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut found = Vec::new();
    for (name, path) in names(dir) {
        if RUN_FILES
            .iter()
            .any(|f| name == *f || AtomicFile::is_partial_of(&name, f))
        {
            found.push(path);
        }
    }
    for (folder, ending) in RUN_FOLDERS {
        for (name, path) in names(&dir.join(folder)) {
            let base = name.find(ending).map(|i| &name[..i + ending.len()]);
            if name.ends_with(ending) || base.is_some_and(|b| AtomicFile::is_partial_of(&name, b)) {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Refuses an output directory that holds an earlier run's outputs, or with `overwrite` removes
/// them (and the run's folders, where they are left empty); nothing else is touched.
pub fn claim_run_dir(dir: &Path, overwrite: bool) -> Result<(), String> {
    let found = run_outputs_in(dir);
    if found.is_empty() {
        return Ok(());
    }
    if !overwrite {
        let earlier = std::fs::read_to_string(dir.join("run.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|v| {
                format!(
                    " (run.json: seed {}, configuration hash {}, {}, step {})",
                    v["seed"], v["config_hash_fnv1a64"], v["ended"], v["steps_done"]
                )
            })
            .unwrap_or_default();
        let shown: Vec<String> = found
            .iter()
            .take(4)
            .map(|p| p.display().to_string())
            .collect();
        let more = found.len().saturating_sub(4);
        return Err(format!(
            "the output directory {} holds an earlier run's outputs{earlier}: {}{}. Choose \
             another --out, continue that run with `cellsim resume {}` if it was checkpointed, \
             or add --overwrite to remove cellsim's files there first",
            dir.display(),
            shown.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            },
            dir.display()
        ));
    }
    for p in &found {
        std::fs::remove_file(p)
            .map_err(|e| format!("--overwrite: cannot remove {}: {e}", p.display()))?;
    }
    for (folder, _) in RUN_FOLDERS {
        // Only when empty: a folder holding someone else's files stays.
        let _ = std::fs::remove_dir(dir.join(folder));
    }
    Ok(())
}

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
            eprintln!(
                "warning: cannot lock {} ({source}): this file system has no locks, so a second \
                 cellsim writing into {} at the same time would not be refused",
                path.display(),
                dir.display()
            );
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
