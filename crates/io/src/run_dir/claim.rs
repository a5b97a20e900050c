//! Finding an earlier run's outputs in a folder, and refusing or clearing them.

use std::path::{Path, PathBuf};

use super::RunRecord;
use super::names::{RUN_FILES, RUN_FOLDERS};
use crate::output::AtomicFile;

/// The entries of `dir` that a run writes: its files, their temporary `.partial` forms, and the
/// frames and checkpoints in its folders.
pub fn run_outputs_in(dir: &Path) -> Vec<PathBuf> {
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

/// Refuses a folder that holds an earlier run's outputs, naming them and what its `run.json`
/// says, or with `overwrite` removes them (and the run's folders, where they are left empty);
/// nothing else is touched.
pub fn claim(dir: &Path, overwrite: bool) -> Result<(), String> {
    let found = run_outputs_in(dir);
    if found.is_empty() {
        return Ok(());
    }
    if !overwrite {
        let earlier = RunRecord::read(dir)
            .map(|r| {
                format!(
                    " (run.json: seed {}, configuration hash {:?}, {:?}, step {})",
                    r.seed, r.config_hash_fnv1a64, r.ended, r.steps_done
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
