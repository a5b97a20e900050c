//! Helpers shared by the CLI integration tests.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// The `cellsim` binary under test.
pub fn cellsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cellsim"))
}

#[path = "../../../io/tests/scratch/mod.rs"]
mod scratch;
pub use scratch::Scratch;

/// A fresh, empty directory for one test, removed when it passes (see [`Scratch`]).
pub fn temp_dir(name: &str) -> Scratch {
    Scratch::new("cellsim-test", name)
}

/// Asserts that a command failed with exit code 2 (bad input) and returns its standard error.
pub fn input_error(o: &std::process::Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Waits until `checkpoints` holds a checkpoint at step `min_step` or later, then kills `child`
/// with SIGKILL (panics if the child ends first or no checkpoint appears within 120 s).
pub fn kill_after_checkpoint(child: &mut Child, checkpoints: &Path, min_step: u64) {
    let t0 = Instant::now();
    loop {
        let newest = std::fs::read_dir(checkpoints)
            .map(|rd| {
                rd.filter_map(Result::ok)
                    .filter_map(|e| {
                        let n = e.file_name().into_string().ok()?;
                        n.strip_prefix("checkpoint-")?
                            .strip_suffix(".ckpt")?
                            .parse::<u64>()
                            .ok()
                    })
                    .max()
            })
            .ok()
            .flatten();
        if newest.is_some_and(|s| s >= min_step) {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no checkpoint appeared"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let k = Command::new("kill")
        .args(["-KILL", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
}
