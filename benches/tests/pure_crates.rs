//! No crate below `cellsim-io` does I/O (ARCHITECTURE.md, "Only cellsim-io and the front ends
//! touch files"): the sources of the physics crates and of `cellsim-sim` never name the file
//! system or the environment (the choice of the kernels' build is the front ends' to make and
//! hand down, `cellsim_forces::simd::set_kernels`), except the roughness crate's optional
//! readers and writers.

use std::path::{Path, PathBuf};

const PURE: &[&str] = &[
    "crates/mesh/src",
    "crates/random/src",
    "crates/forces/src",
    "crates/integrator/src",
    "crates/division/src",
    "crates/disorder/src",
    "crates/roughness/src",
    "crates/sim/src",
];

/// Files and folders of a pure crate that may do I/O: the roughness crate's readers, writers
/// and plots.
const ALLOWED: &[&str] = &["crates/roughness/src/io"];

const FORBIDDEN: &[&str] = &[
    "std::fs",
    "File::",
    "File;",
    "OpenOptions",
    "read_dir",
    "std::env",
    "env::var",
    "current_dir",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn physics_crates_name_neither_files_nor_the_environment() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    for dir in PURE {
        sources(&root.join(dir), &mut files);
    }
    assert!(files.len() > 30, "only {} sources found", files.len());
    let mut found = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(&root)
            .unwrap_or(f)
            .to_string_lossy()
            .to_string();
        if ALLOWED.iter().any(|a| rel.starts_with(a)) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{rel}: {e}"));
        for (n, line) in text.lines().enumerate() {
            if FORBIDDEN.iter().any(|w| line.contains(w)) {
                found.push(format!("{rel}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "I/O below cellsim-io:\n{}",
        found.join("\n")
    );
}
