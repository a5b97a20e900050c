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
    let e = common::input_error(&o);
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
