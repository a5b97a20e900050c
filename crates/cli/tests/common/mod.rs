//! Helpers shared by the CLI integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The `cellsim` binary under test.
pub fn cellsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cellsim"))
}

/// A fresh, empty directory for one test (unique per process and name).
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cellsim-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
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
