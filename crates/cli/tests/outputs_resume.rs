//! Outputs, checkpoints and failures of `cellsim` as a user meets them: a run killed with SIGKILL
//! and resumed equals an uninterrupted one byte for byte; conversions; imports; bad input.

use std::path::Path;
use std::process::{Command, Stdio};

mod common;
use common::{cellsim, kill_after_checkpoint, temp_dir};

const FOUR_CELLS: &str = r#"
[layout]
kind = "grid"
nx = 2
ny = 2
spacing = 1.2
origin = [0.0, 0.0, 0.9]
"#;

const RUN_ARGS: &[&str] = &[
    "--steps",
    "3000",
    "--output-every",
    "100",
    "--checkpoint-every",
    "200",
    "--vtp-every",
    "500",
    "--xyz-every",
    "100",
    "--traj-every",
    "100",
    "-q",
];

fn run_ok(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{e}");
    e
}

fn same_file(a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(x == y, "{} and {} differ", a.display(), b.display());
}

#[test]
fn run_killed_with_sigkill_and_resumed_equals_an_uninterrupted_run() {
    let dir = temp_dir("kill");
    let cfg = dir.join("four.toml");
    std::fs::write(&cfg, FOUR_CELLS).unwrap();
    let straight = dir.join("straight");
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(RUN_ARGS)
            .arg("--out")
            .arg(&straight),
    );

    let killed = dir.join("killed");
    let mut child = cellsim()
        .arg("run")
        .arg(&cfg)
        .args(RUN_ARGS)
        .arg("--out")
        .arg(&killed)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoint(&mut child, &killed.join("checkpoints"), 1000);
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run must have been killed mid-run");
    assert!(
        !killed.join("timeseries.csv").exists() && killed.join("timeseries.csv.partial").exists(),
        "a killed run leaves only partial files"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["ended"], "running");

    let e = run_ok(cellsim().arg("resume").arg(&killed).arg("-q"));
    assert!(e.contains("finished step 3000"), "{e}");
    for f in [
        "timeseries.csv",
        "colony.xyz",
        "trajectory.cellsim3d.bin",
        "snapshot.csv",
        "colony.pvd",
        "frames/frame_0000000000.vtp",
        "frames/frame_0000001500.vtp",
        "frames/frame_0000003000.vtp",
    ] {
        same_file(&straight.join(f), &killed.join(f));
        assert!(!killed.join(format!("{f}.partial")).exists());
    }
    // Each frame once: the time series has steps 0, 100, ..., 3000, four cells each.
    let ts = std::fs::read_to_string(killed.join("timeseries.csv")).unwrap();
    let steps: Vec<u64> = ts
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    let expected: Vec<u64> = (0..=30).flat_map(|k| [k * 100; 4]).collect();
    assert_eq!(steps, expected);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["ended"], "completed");
    assert_eq!(run["steps_done"], 3000);
    assert!(
        run["resumed_from"]
            .as_str()
            .unwrap()
            .contains("checkpoint-")
    );
    assert_eq!(run["config_hash_fnv1a64"].as_str().unwrap().len(), 16);
    assert_eq!(run["seed"], 1);
    assert_eq!(run["cells_initial"], 4);

    // A finished run has nothing to resume.
    let o = cellsim()
        .arg("resume")
        .arg(&killed)
        .arg("-q")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to resume"));
}

/// Starts `cellsim run CFG RUN_ARGS --seed SEED --out OUT [extra]` and kills it with SIGKILL once
/// it has written a checkpoint at step `at` or later.
fn start_and_kill(cfg: &Path, seed: &str, out: &Path, extra: &[&str], at: u64) {
    let mut child = cellsim()
        .arg("run")
        .arg(cfg)
        .args(RUN_ARGS)
        .args(["--seed", seed])
        .args(extra)
        .arg("--out")
        .arg(out)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoint(&mut child, &out.join("checkpoints"), at);
    assert!(!child.wait().unwrap().success());
}

#[test]
fn a_used_output_directory_is_refused_and_overwrite_removes_only_cellsims_files() {
    let dir = temp_dir("reuse");
    let cfg = dir.join("four.toml");
    std::fs::write(&cfg, FOUR_CELLS).unwrap();
    let out = dir.join("out");
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(RUN_ARGS)
            .arg("--out")
            .arg(&out),
    );
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("frames").join("mine.txt"), "mine too").unwrap();
    let before = std::fs::read(out.join("timeseries.csv")).unwrap();
    // Another run into it, even of the same configuration: refused, nothing changed.
    let o = cellsim()
        .args(["run", "--steps", "100", "-q", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(e.contains("holds an earlier run's outputs"), "{e}");
    assert!(e.contains("seed 1") && e.contains("completed"), "{e}");
    assert!(e.contains("--overwrite"), "{e}");
    assert_eq!(std::fs::read(out.join("timeseries.csv")).unwrap(), before);
    // With --overwrite: the earlier run's frames, XYZ, trajectory and checkpoints are gone,
    // the user's files stay.
    run_ok(
        cellsim()
            .args(["run", "--steps", "100", "-q", "--overwrite", "--out"])
            .arg(&out),
    );
    for gone in [
        "colony.xyz",
        "colony.pvd",
        "trajectory.cellsim3d.bin",
        "frames/frame_0000000000.vtp",
    ] {
        assert!(
            !out.join(gone).exists(),
            "{gone} is left from the earlier run"
        );
    }
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(out.join("frames").join("mine.txt").is_file());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["steps_done"], 100);
}

#[test]
fn the_splice_scenario_refuses_or_leaves_each_file_wholly_one_runs() {
    // A checkpointed run killed mid-run, then a fresh run with another seed into the same
    // directory, then `resume`: the fresh run is refused; with --overwrite the resume
    // continues the second run only, and equals an uninterrupted run of it byte for byte.
    let dir = temp_dir("splice");
    let cfg = dir.join("four.toml");
    std::fs::write(&cfg, FOUR_CELLS).unwrap();
    let straight = dir.join("straight");
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(RUN_ARGS)
            .args(["--seed", "2", "--out"])
            .arg(&straight),
    );
    let out = dir.join("out");
    start_and_kill(&cfg, "1", &out, &[], 2000);
    let o = cellsim()
        .arg("run")
        .arg(&cfg)
        .args(RUN_ARGS)
        .args(["--seed", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(
        e.contains("holds an earlier run's outputs") && e.contains("running"),
        "{e}"
    );
    // The first run's checkpoints are moved aside (so that the kill below waits for the second
    // run's own checkpoint), the rest of its files stay for --overwrite to remove.
    let first = dir.join("first-checkpoints");
    std::fs::rename(out.join("checkpoints"), &first).unwrap();
    start_and_kill(&cfg, "2", &out, &["--overwrite"], 200);
    // The first run's later checkpoints, put back by hand, belong to another run: refused.
    for e in std::fs::read_dir(&first).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), out.join("checkpoints").join(e.file_name())).unwrap();
    }
    let o = cellsim()
        .arg("resume")
        .arg(&out)
        .arg("-q")
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(e.contains("belongs to another run"), "{e}");
    let ts = std::fs::read(out.join("timeseries.csv.partial")).unwrap();
    // Without them the resume continues the second run alone, to the same bytes.
    for e in std::fs::read_dir(&first).unwrap() {
        let _ = std::fs::remove_file(out.join("checkpoints").join(e.unwrap().file_name()));
    }
    assert_eq!(
        std::fs::read(out.join("timeseries.csv.partial")).unwrap(),
        ts
    );
    run_ok(cellsim().arg("resume").arg(&out).arg("-q"));
    for f in [
        "timeseries.csv",
        "colony.xyz",
        "trajectory.cellsim3d.bin",
        "snapshot.csv",
        "colony.pvd",
        "frames/frame_0000003000.vtp",
    ] {
        same_file(&straight.join(f), &out.join(f));
    }
}

#[test]
fn resume_falls_back_to_the_previous_checkpoint_when_the_newest_is_corrupt() {
    let dir = temp_dir("corrupt");
    let out = dir.join("out");
    run_ok(
        cellsim()
            .args([
                "run",
                "--steps",
                "300",
                "--output-every",
                "50",
                "--checkpoint-every",
                "100",
                "--xyz-every",
                "50",
                "-q",
                "--out",
            ])
            .arg(&out),
    );
    let reference = std::fs::read(out.join("colony.xyz")).unwrap();
    // Pretend the run was killed after its checkpoint at 300 was damaged.
    let newest = out.join("checkpoints/checkpoint-000000000300.ckpt");
    let mut b = std::fs::read(&newest).unwrap();
    b.truncate(b.len() - 9);
    std::fs::write(&newest, &b).unwrap();
    let o = cellsim()
        .arg("resume")
        .arg(&out)
        .arg("-q")
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("warning:")
            && e.contains("truncated")
            && e.contains("checkpoint-000000000200.ckpt"),
        "{e}"
    );
    assert_eq!(std::fs::read(out.join("colony.xyz")).unwrap(), reference);
}

#[test]
fn blow_up_stops_with_step_and_cell_and_writes_a_diagnostic_snapshot() {
    let dir = temp_dir("blowup");
    let out = dir.join("out");
    let o = cellsim()
        .args([
            "run",
            "--steps",
            "500",
            "--max-speed",
            "1e-6",
            "-q",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(3), "a blow-up exits with 3: {e}");
    assert!(e.contains("numerical blow-up at step 1: cell 0"), "{e}");
    assert!(e.contains("exceeds the bound"), "{e}");
    assert!(out.join("blowup-snapshot.csv").is_file());
    assert!(
        out.join("timeseries.csv").is_file(),
        "frames written before are kept"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["ended"], "blow-up");
    assert!(run["message"].as_str().unwrap().contains("step 1"));
}

#[test]
fn convert_trajectory_to_every_format_and_back_byte_for_byte() {
    let dir = temp_dir("convert");
    let out = dir.join("out");
    run_ok(
        cellsim()
            .args([
                "run",
                "--steps",
                "200",
                "--output-every",
                "100",
                "--traj-every",
                "100",
                "-q",
                "--out",
            ])
            .arg(&out),
    );
    let traj = out.join("trajectory.cellsim3d.bin");
    let b = std::fs::read(&traj).unwrap();
    // Header: final cell count 1, no types, CellSim3D's maxFrames (200 + 1) / 100 = 2.
    assert_eq!(&b[..12], &[1, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0]);
    assert_eq!(b.len(), 12 + 3 * (12 + 4 + 3 * 768));
    for name in ["c.pvd", "c.xyz", "c.csv", "c.bin"] {
        run_ok(cellsim().arg("convert").arg(&traj).arg(dir.join(name)));
    }
    same_file(&traj, &dir.join("c.bin"));
    // An existing output is not replaced without --overwrite; the series' frames count too.
    std::fs::write(
        dir.join("c.xyz.keep"),
        std::fs::read(dir.join("c.xyz")).unwrap(),
    )
    .unwrap();
    std::fs::remove_file(dir.join("c.pvd")).unwrap();
    for (name, names) in [("c.xyz", "c.xyz"), ("c.pvd", "frame_0000000000.vtp")] {
        let o = cellsim()
            .arg("convert")
            .arg(&traj)
            .arg(dir.join(name))
            .output()
            .unwrap();
        let e = common::input_error(&o);
        assert!(e.contains(names) && e.contains("--overwrite"), "{e}");
    }
    assert!(!dir.join("c.pvd").exists());
    run_ok(
        cellsim()
            .arg("convert")
            .arg(&traj)
            .arg(dir.join("c.pvd"))
            .arg("--overwrite"),
    );
    same_file(&dir.join("c.xyz"), &dir.join("c.xyz.keep"));
    let xyz = std::fs::read_to_string(dir.join("c.xyz")).unwrap();
    assert_eq!(xyz.lines().filter(|l| *l == "1").count(), 3);
    let csv = std::fs::read_to_string(dir.join("c.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 180);
    let pvd = std::fs::read_to_string(dir.join("c.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3);
    assert!(dir.join("frames/frame_0000000200.vtp").is_file());
    // A checkpoint converts too.
    run_ok(
        cellsim()
            .args([
                "run",
                "--steps",
                "100",
                "--checkpoint-every",
                "100",
                "-q",
                "--out",
            ])
            .arg(dir.join("ck")),
    );
    run_ok(
        cellsim()
            .arg("convert")
            .arg(dir.join("ck/checkpoints/checkpoint-000000000100.ckpt"))
            .arg(dir.join("ck.vtp")),
    );
    assert!(
        std::fs::read(dir.join("ck.vtp"))
            .unwrap()
            .starts_with(b"<?xml")
    );

    // Truncated input: a clear error naming the file and the byte.
    let cut = dir.join("cut.bin");
    std::fs::write(&cut, &b[..b.len() - 100]).unwrap();
    let o = cellsim()
        .arg("convert")
        .arg(&cut)
        .arg(dir.join("x.xyz"))
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(
        e.contains("cut.bin: the trajectory is truncated")
            && e.contains(&format!("byte {}", b.len() - 100)),
        "{e}"
    );
    assert!(!dir.join("x.xyz").exists() && !dir.join("x.xyz.partial").exists());
    let o = cellsim()
        .arg("convert")
        .arg(&traj)
        .arg(dir.join("x.doc"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot tell the output format"));
    let o = cellsim()
        .arg("convert")
        .arg(dir.join("missing.bin"))
        .arg(dir.join("x.xyz"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read"));
}

#[test]
fn import_cellsim3d_writes_a_config_that_runs_and_lists_unsupported_features() {
    let dir = temp_dir("import");
    let inp = dir.join("inp.json");
    std::fs::write(
        &inp,
        r#"{ // CellSim3D input
  "core": {"particle_mass": 0.04, "Youngs_mod": 1000, "stiffFactor1": 1, "internal_damping": 100,
           "attraction_strength": 0.01, "attraction_range": 0.3, "repulsion_strength": 100,
           "repulsion_range": 0.2, "viscotic_damping": 1, "gamma_visc": 0.4, "division_Vol": 2.9,
           "minPressure": 50, "maxPressure": 65, "growth_rate": 0.002, "time_interval": 1e-4,
           "div_time_steps": 100, "non_div_time_steps": 0, "trajWriteInt": 50,
           "checkSphericity": 1, "constrainAngles": 1},
  "divParams": {"useDivPlaneBasis": 1, "divPlaneBasisZ": 1},
  "boxParams": {"useRigidSimulationBox": 1, "box_len_x": 20, "box_len_y": 20, "box_len_z": 1.8, "threshDist": 0.01},
  "rand_params": {"add_rands": 1, "rand_scale_factor": 0.001, "rand_seed": 3},
  "apoptosis": {"apoptosis": 1}
}"#,
    )
    .unwrap();
    let cfg = dir.join("imported.toml");
    let e = run_ok(
        cellsim()
            .arg("import-cellsim3d")
            .arg(&inp)
            .arg("-o")
            .arg(&cfg),
    );
    assert!(
        e.contains("warning: not supported, not simulated: apoptosis"),
        "{e}"
    );
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(["-q", "--out"])
            .arg(dir.join("out")),
    );
    let o = cellsim()
        .arg("import-cellsim3d")
        .arg(&inp)
        .arg("--strict")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = cellsim()
        .arg("import-cellsim3d")
        .arg(dir.join("none.json"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read the CellSim3D input file"));
}

#[test]
fn bad_input_gets_a_clear_message() {
    let dir = temp_dir("bad");
    let cases: &[(&str, &str)] = &[
        ("[run]\nstepz = 10\n", "unknown field `stepz`"),
        ("[run]\nsteps = \"ten\"\n", "steps"),
        (
            "[mechanics]\nnode_mass = -1.0\n",
            "`mechanics.node_mass` = -1",
        ),
    ];
    for (k, (text, expect)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{k}.toml"));
        std::fs::write(&p, text).unwrap();
        let o = cellsim()
            .arg("run")
            .arg(&p)
            .arg("-q")
            .arg("--out")
            .arg(dir.join("o"))
            .output()
            .unwrap();
        let e = common::input_error(&o);
        assert!(
            e.contains(expect) && e.contains(&format!("bad{k}.toml")),
            "{e}"
        );
    }
    // Resume of a directory without checkpoints.
    let o = cellsim().arg("resume").arg(&dir).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("no usable checkpoint") || e.contains("checkpoints"),
        "{e}"
    );
    let o = cellsim()
        .arg("resume")
        .arg(dir.join("nope"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not a directory"));
    // An unwritable output directory is reported at the start.
    let o = cellsim()
        .args(["run", "-q", "--out", "/proc/cellsim-cannot-write"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/proc/cellsim-cannot-write"));
}
