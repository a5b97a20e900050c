//! The checks of a resume: whether a folder holds a run to continue ([`resumable`]) and the
//! newest good checkpoint loaded with the checks that it continues that run
//! ([`load_for_resume`]).

use std::path::{Path, PathBuf};

use cellsim_sim::Config;

use super::meta::IDENTITY;
use super::names::{CHECKPOINTS, CONFIG, FRAMES, RUN_FILES, RUN_JSON};
use super::record::RunRecord;
use super::{RunError, describe_differences};
use crate::checkpoint::{self, Checkpoint};
use crate::output::AtomicFile;

/// A checkpointed run in `dir` that `cellsim resume` may continue: its newest good
/// checkpoint, loaded from `path`, the checkpoints that were passed over as damaged, and
/// whether the run already reached its last step (only its final outputs are missing).
pub struct Resumable {
    /// The checkpoint.
    pub checkpoint: Checkpoint,
    /// Where it was loaded from.
    pub path: PathBuf,
    /// Newer checkpoints that could not be read, in words.
    pub rejected: Vec<String>,
    /// Whether the checkpoint is at the run's last step.
    pub at_end: bool,
}

/// Whether `dir` holds a run with a checkpoint to continue from; the error says why not, from
/// what its `run.json` says. Checked before the folder is locked.
pub fn resumable(dir: &Path) -> Result<(), RunError> {
    if !dir.is_dir() {
        return Err(RunError::invalid(format!(
            "{} is not a directory (give the --out directory of the run)",
            dir.display()
        )));
    }
    let ckdir = dir.join(CHECKPOINTS);
    if !checkpoint::list(&ckdir).map_or(true, |l| l.is_empty()) {
        return Ok(());
    }
    let Some(run) = RunRecord::read(dir) else {
        return Err(RunError::invalid(format!(
            "{} holds no run to continue (no readable run.json, no checkpoints): give the --out \
             directory of a run started with --checkpoint-every",
            dir.display()
        )));
    };
    let every = run.outputs.checkpoint_every;
    let (done, ended) = (run.steps_done, serde_json::Value::from(run.ended));
    Err(RunError::invalid(if every == 0 {
        format!(
            "the run in {} (ended {ended} at step {done}) wrote no checkpoints: it was started \
             without --checkpoint-every, so it cannot be continued; run it again with \
             --checkpoint-every N (and --overwrite)",
            dir.display()
        )
    } else {
        format!(
            "the run in {} stopped at step {done} (ended {ended}) before its first checkpoint \
             (every {every} steps), so {} holds none to continue from; run it again with \
             --overwrite",
            dir.display(),
            ckdir.display()
        )
    }))
}

/// Loads the newest good checkpoint of the run in `dir` for a resume, once the caller holds
/// the folder's lock: refuses a checkpoint of another run than `run.json`'s, a `config.toml`
/// edited after the run started, and a run that completed; removes the temporary files a
/// killed process left behind.
pub fn load_for_resume(dir: &Path) -> Result<Resumable, RunError> {
    let ckdir = dir.join(CHECKPOINTS);
    let (ck, path, rejected) =
        checkpoint::load_latest(&ckdir).map_err(|e| RunError::invalid(e.to_string()))?;
    let steps = ck.meta("plan.steps").and_then(|v| v.parse::<u64>().ok());
    let record = RunRecord::read(dir);
    let recorded = record.as_ref().map(|r| r.run_identity.clone());
    if ck.meta(IDENTITY).map(str::to_owned) != recorded {
        return Err(RunError::invalid(format!(
            "{} belongs to another run than {} (run identity {} against {}): the directory \
             holds files of two runs, so resuming could splice them; start the run again with \
             --overwrite, or into a new --out",
            path.display(),
            dir.join(RUN_JSON).display(),
            ck.meta(IDENTITY).unwrap_or("none"),
            recorded.as_deref().unwrap_or("none")
        )));
    }
    check_config_unchanged(dir, &ck, &path).map_err(RunError::invalid)?;
    let at_end = steps.is_some_and(|s| ck.state.step >= s);
    if at_end && record.as_ref().is_some_and(RunRecord::completed) {
        return Err(RunError::invalid(format!(
            "the run in {} completed (run.json) and its newest checkpoint {} is at step {}, the \
             end of the run: nothing to resume",
            dir.display(),
            path.display(),
            ck.state.step
        )));
    }
    // Temporary files of whole-file writes a killed process left behind (checkpoints, frames,
    // run.json): no live writer has them, since the caller holds the lock.
    checkpoint::remove_stale_temporaries(&ckdir);
    AtomicFile::remove_stale(&dir.join(FRAMES), |b| b.ends_with(".vtp"));
    AtomicFile::remove_stale(dir, |b| RUN_FILES.contains(&b));
    Ok(Resumable {
        checkpoint: ck,
        path,
        rejected,
        at_end,
    })
}

/// Refuses a `config.toml` in `dir` that is not the configuration the checkpoint continues (an
/// edit after the run started would sit beside a run.json and outputs that say otherwise).
fn check_config_unchanged(dir: &Path, ck: &Checkpoint, ck_path: &Path) -> Result<(), String> {
    let path = dir.join(CONFIG);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let shown = path.display().to_string();
    let advice = format!(
        "`resume` continues the configuration stored in the checkpoint {}: put {shown} back as \
         it was, or start a new run of the edited file (`cellsim run {shown} --out NEW`)",
        ck_path.display()
    );
    let theirs = Config::from_toml(&text, &shown)
        .map_err(|e| format!("{shown} was changed after the run started: {e}\n{advice}"))?;
    let ours = Config::from_toml(&ck.state.config_toml, &ck_path.display().to_string())
        .map_err(|e| e.to_string())?;
    let changed = ours.differences(&theirs);
    if changed.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{shown} was changed after the run started: {}; {advice}",
        describe_differences(&changed, "the checkpoint", "config.toml")
    ))
}
