//! Outputs, checkpoints and failures of `cellsim` as a user meets them: a run killed with SIGKILL
//! and resumed equals an uninterrupted one byte for byte; conversions; imports; bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::{
    FOUR_CELLS, FOUR_CELLS_DIVIDING, cellsim, kill_after_checkpoint, run_ok, same_file, temp_dir,
};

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

/// Writes `config` into `dir/four.toml` and runs it uninterrupted with RUN_ARGS and `extra`
/// into `dir/NAME`: the reference the interrupted or reused runs are compared with.
fn config_and_run(dir: &Path, config: &str, name: &str, extra: &[&str]) -> (PathBuf, PathBuf) {
    let cfg = dir.join("four.toml");
    std::fs::write(&cfg, config).unwrap();
    let out = dir.join(name);
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(RUN_ARGS)
            .args(extra)
            .arg("--out")
            .arg(&out),
    );
    (cfg, out)
}

#[test]
fn run_killed_with_sigkill_and_resumed_equals_an_uninterrupted_run() {
    let dir = temp_dir("kill");
    let (cfg, straight) = config_and_run(&dir, FOUR_CELLS_DIVIDING, "straight", &[]);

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
        "colony.png",
        "colony.pvd",
        "frames/frame_0000000000.vtp",
        "frames/frame_0000001500.vtp",
        "frames/frame_0000003000.vtp",
    ] {
        same_file(&straight.join(f), &killed.join(f));
        assert!(!killed.join(format!("{f}.partial")).exists());
    }
    // Each frame once, in order; the cells divided after the checkpoint the run resumed from.
    let ts = std::fs::read_to_string(killed.join("timeseries.csv")).unwrap();
    let rows: Vec<u64> = ts
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    let mut steps = rows.clone();
    steps.dedup();
    assert_eq!(steps, (0..=30).map(|k| k * 100).collect::<Vec<u64>>());
    let cells_at = |s: u64| rows.iter().filter(|&&r| r == s).count();
    let first_division = steps.iter().copied().find(|&s| cells_at(s) > 4).unwrap();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["ended"], "completed");
    assert_eq!(run["steps_done"], 3000);
    let from = run["resumed_from"].as_str().unwrap();
    let from_step: u64 = from
        .rsplit("checkpoint-")
        .next()
        .and_then(|n| n.strip_suffix(".ckpt"))
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        from_step < first_division && cells_at(3000) == 8,
        "resumed at step {from_step}, divisions from step {first_division}: the resumed part divides"
    );
    // run.json reports the same results as the uninterrupted run's; only timings, the thread
    // count and where it resumed from may differ.
    let straight_run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(straight.join("run.json")).unwrap()).unwrap();
    for key in [
        "cells",
        "cells_initial",
        "divisions",
        "config",
        "config_hash_fnv1a64",
        "ended",
        "outputs",
        "seed",
        "steps_done",
        "steps_requested",
        "time",
    ] {
        assert_eq!(run[key], straight_run[key], "run.json's {key}");
    }
    assert_eq!(run["divisions"], 4);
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

#[test]
fn an_output_that_cannot_be_written_stops_the_run_and_resume_finishes_it_byte_identical() {
    // A file-size limit (RLIMIT_FSIZE, with SIGXFSZ ignored) makes writes past 120 kB fail as a
    // full disk does, on any machine and without privileges: the trajectory, the largest
    // appended output, reaches it first, near step 1300.
    let dir = temp_dir("full");
    let (cfg, straight) = config_and_run(&dir, FOUR_CELLS_DIVIDING, "straight", &[]);
    let full = dir.join("full");
    let o = Command::new("bash")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 120; exec \"$0\" \"$@\"")
        .arg(cellsim().get_program())
        .arg("run")
        .arg(&cfg)
        .args(RUN_ARGS)
        .arg("--out")
        .arg(&full)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "an output error exits with 1: {e}"
    );
    assert!(
        e.contains("trajectory.cellsim3d.bin.partial") && e.contains("cellsim resume"),
        "{e}"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(full.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["ended"], "error");
    for f in ["timeseries.csv", "colony.xyz", "trajectory.cellsim3d.bin"] {
        assert!(
            !full.join(f).exists() && full.join(format!("{f}.partial")).exists(),
            "{f} is not presented as complete"
        );
    }
    assert!(!full.join("snapshot.csv").exists());
    let leftovers: Vec<String> = std::fs::read_dir(full.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .collect();
    assert!(
        leftovers.is_empty(),
        "failed writes are removed: {leftovers:?}"
    );
    // Room again: resume continues from the last good checkpoint to the same bytes.
    let e = run_ok(cellsim().arg("resume").arg(&full).arg("-q"));
    assert!(e.contains("finished step 3000"), "{e}");
    for f in [
        "timeseries.csv",
        "colony.xyz",
        "trajectory.cellsim3d.bin",
        "snapshot.csv",
        "colony.png",
        "colony.pvd",
        "frames/frame_0000003000.vtp",
    ] {
        same_file(&straight.join(f), &full.join(f));
    }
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
    let (_, out) = config_and_run(&dir, FOUR_CELLS, "out", &[]);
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
    let (cfg, straight) = config_and_run(&dir, FOUR_CELLS, "straight", &["--seed", "2"]);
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

/// Runs the built-in single cell for `steps` with a trajectory frame every 100 steps into
/// `dir/out`; returns the trajectory's path.
fn one_cell_trajectory(dir: &Path, steps: u64) -> PathBuf {
    let out = dir.join("out");
    run_ok(
        cellsim()
            .args(["run", "--steps", &steps.to_string()])
            .args([
                "--output-every",
                "100",
                "--traj-every",
                "100",
                "-q",
                "--out",
            ])
            .arg(&out),
    );
    out.join("trajectory.cellsim3d.bin")
}

#[test]
fn convert_trajectory_to_every_format_and_back_byte_for_byte() {
    let dir = temp_dir("convert");
    let traj = one_cell_trajectory(&dir, 200);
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
fn convert_warns_on_a_foreign_node_numbering_and_on_absurd_coordinates() {
    let dir = temp_dir("convert-warn");
    let traj = one_cell_trajectory(&dir, 100);
    let b = std::fs::read(&traj).unwrap();
    // One cell, two frames: a 12-byte header, then per frame 12 bytes and one cell record of an
    // id and X, Y, Z of 192 float32 slots each.
    let (frame, slots) = (12 + 4 + 3 * 768, 192 * 4);
    assert_eq!(b.len(), 12 + 2 * frame);
    let convert = |input: &Path, name: &str| {
        let o = cellsim()
            .arg("convert")
            .arg(input)
            .arg(dir.join(name))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = convert(&traj, "plain.xyz");
    assert!(!e.contains("warning"), "cellsim's own trajectory: {e}");
    // The same nodes in another numbering (reversed), as a trajectory of another mesh has them.
    let mut rev = b.clone();
    for f in 0..2 {
        for axis in 0..3 {
            let start = 12 + f * frame + 16 + axis * slots;
            let nodes: Vec<[u8; 4]> = (0..180)
                .map(|i| b[start + 4 * i..start + 4 * i + 4].try_into().unwrap())
                .collect();
            for (i, n) in nodes.iter().rev().enumerate() {
                rev[start + 4 * i..start + 4 * i + 4].copy_from_slice(n);
            }
        }
    }
    let rev_path = dir.join("reversed.bin");
    std::fs::write(&rev_path, &rev).unwrap();
    let e = convert(&rev_path, "reversed.xyz");
    assert!(
        e.contains("reversed.bin") && e.contains("does not fit cellsim's own mesh"),
        "{e}"
    );
    assert!(e.contains("--cellsim3d-mesh DIR"), "{e}");
    assert!(!e.contains("NaN"), "{e}");
    // A NaN and a 1e38 in the second frame: named with their step and cell, still converted.
    let mut bad = b.clone();
    let x = 12 + frame + 16;
    bad[x..x + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    bad[x + 8..x + 12].copy_from_slice(&1e38f32.to_le_bytes());
    let bad_path = dir.join("bad.bin");
    std::fs::write(&bad_path, &bad).unwrap();
    let e = convert(&bad_path, "bad.xyz");
    assert!(
        e.contains("1 node coordinate(s) are NaN or infinite and 1 beyond ±1e6")
            && e.contains("step 100, cell 0"),
        "{e}"
    );
    assert!(
        !e.contains("does not fit"),
        "one bad node is not a numbering: {e}"
    );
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
  "ECMparams": {"ECM": 1}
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
        e.contains("warning: not supported, not simulated: extracellular matrix"),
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
    // Five million cells pass the layout's own limit but not this machine's memory: refused
    // before any is built, with the estimate, and nothing written.
    let p = dir.join("huge.toml");
    std::fs::write(
        &p,
        "[layout]\nkind = \"line\"\ncount = 5000000\nspacing = 1.5\n",
    )
    .unwrap();
    let out = dir.join("huge-out");
    let o = cellsim()
        .arg("run")
        .arg(&p)
        .arg("-q")
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(
        e.contains(&format!(
            "5000000 initial cells need about {:.1} GB",
            5e6 * cellsim_sim::config::BYTES_PER_CELL as f64 / 1e9
        )) && e.contains("available"),
        "{e}"
    );
    assert!(!out.join("run.json").exists() && !out.join("timeseries.csv").exists());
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
