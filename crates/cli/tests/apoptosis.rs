//! Apoptosis through the command line: a run and an ensemble's replicate write `deaths.csv`, a
//! run killed and resumed gives the same files, and a CellSim3D input that turns apoptosis on passes `--strict`.

mod common;

use std::process::Stdio;

use common::{cellsim, kill_after_checkpoint, run_ok, same_file, temp_dir};

/// Eight touching cells, some of which start dying now and then and are removed at the next
/// step (death volume 10).
const DYING: &str = "[run]\nsteps = 6000\noutput_every = 200\n\
[layout]\nkind = \"grid\"\nnx = 4\nny = 2\nspacing = 1.2\norigin = [0.0, 0.0, 0.9]\n\
[division]\nenabled = false\n\
[apoptosis]\nenabled = true\nstart_population = 0\nrate = 3e-4\ndeath_volume = 10.0\n";

#[test]
fn a_run_with_apoptosis_writes_its_deaths_and_a_killed_one_resumes_to_the_same_files() {
    let dir = temp_dir("apoptosis");
    let cfg = dir.join("dying.toml");
    std::fs::write(&cfg, DYING).unwrap();
    let straight = dir.join("straight");
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(["-q", "--out"])
            .arg(&straight),
    );
    let deaths = std::fs::read_to_string(straight.join("deaths.csv")).unwrap();
    let rows: Vec<&str> = deaths.lines().collect();
    assert_eq!(rows[0], "step,t,cell");
    assert!(rows.len() > 2, "cells died:\n{deaths}");
    // Killed after a checkpoint, then resumed: the same outputs.
    let killed = dir.join("killed");
    let mut child = cellsim()
        .arg("run")
        .arg(&cfg)
        .args(["-j", "1", "--checkpoint-every", "500", "--out"])
        .arg(&killed)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoint(&mut child, &killed.join("checkpoints"), 1000);
    assert!(!child.wait().unwrap().success());
    assert!(!killed.join("deaths.csv").exists());
    run_ok(cellsim().arg("resume").arg(&killed).arg("-q"));
    for f in ["deaths.csv", "timeseries.csv", "snapshot.csv"] {
        same_file(&straight.join(f), &killed.join(f));
    }
    // The file is one of the run's outputs: a second run into the folder is refused.
    let o = cellsim()
        .arg("run")
        .arg(&cfg)
        .args(["-q", "--out"])
        .arg(&straight)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn an_ensemble_replicate_with_apoptosis_writes_its_deaths() {
    let dir = temp_dir("apoptosis-ensemble");
    let cfg = dir.join("dying.toml");
    std::fs::write(&cfg, DYING).unwrap();
    let out = dir.join("ens");
    run_ok(
        cellsim()
            .arg("ensemble")
            .arg(&cfg)
            .args(["--runs", "1", "--steps", "3000", "-q", "--out"])
            .arg(&out),
    );
    let deaths = std::fs::read_to_string(out.join("run-000").join("deaths.csv")).unwrap();
    assert!(deaths.starts_with("step,t,cell\n"), "{deaths}");
    assert!(deaths.lines().count() > 1, "cells died:\n{deaths}");
    assert!(out.join("run-000").join("divisions.csv").exists());
}

#[test]
fn a_cellsim3d_input_with_apoptosis_passes_strict() {
    let dir = temp_dir("apoptosis-import");
    let (_, text) = common::import_strict(
        &dir,
        r#"  "apoptosis": {"apoptosis": 1, "popToStartApo": 100, "Apo_ratio": 0.000003,
                "squeeze_rate": 0.005, "apoptosis_Vol": 0.7}
}"#,
    );
    assert!(
        text.contains("[apoptosis]") && text.contains("squeeze_rate = 0.005"),
        "{text}"
    );
}
