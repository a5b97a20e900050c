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

/// The layout of [`FOUR_CELLS`], as a literal for `concat!`.
macro_rules! four_cells {
    () => {
        "\n[layout]\nkind = \"grid\"\nnx = 2\nny = 2\nspacing = 1.2\norigin = [0.0, 0.0, 0.9]\n"
    };
}

/// Four cells in a 2 x 2 grid, in the slab.
pub const FOUR_CELLS: &str = four_cells!();

/// The four cells with a division volume they reach near step 1900 (4 cells become 8): a run
/// that divides within a few thousand steps.
pub const FOUR_CELLS_DIVIDING: &str =
    concat!(four_cells!(), "\n[division]\nvolume_threshold = 2.45\n");

/// Runs `cmd`, asserts that it succeeded and returns its standard error.
pub fn run_ok(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{e}");
    e
}

/// Asserts that the files `a` and `b` hold the same bytes.
pub fn same_file(a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(x == y, "{} and {} differ", a.display(), b.display());
}

/// Sends `signal` (`TERM`, `KILL`, ...) to the process `pid`.
pub fn signal(pid: u32, signal: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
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
    signal(child.id(), "KILL");
}

/// The sections of a small CellSim3D input (core, division plane, rigid box, noise), each line
/// ending with a comma: a test opens the object, adds its own sections and closes it.
pub const CELLSIM3D_BASE: &str = r#"  "core": {"particle_mass": 0.04, "Youngs_mod": 1000, "stiffFactor1": 1, "internal_damping": 100,
           "attraction_strength": 0.01, "attraction_range": 0.3, "repulsion_strength": 100,
           "repulsion_range": 0.2, "viscotic_damping": 1, "gamma_visc": 0.4, "division_Vol": 2.9,
           "minPressure": 50, "maxPressure": 65, "growth_rate": 0.002, "time_interval": 1e-4,
           "div_time_steps": 100, "non_div_time_steps": 0, "trajWriteInt": 50,
           "checkSphericity": 1, "constrainAngles": 1},
  "divParams": {"useDivPlaneBasis": 1, "divPlaneBasisZ": 1},
  "boxParams": {"useRigidSimulationBox": 1, "box_len_x": 20, "box_len_y": 20, "box_len_z": 1.8, "threshDist": 0.01},
  "rand_params": {"add_rands": 1, "rand_scale_factor": 0.1, "rand_seed": 3},
"#;

/// Imports the CellSim3D input `inp` with `--strict` into `out` and returns the text written.
pub fn import_strict_file(inp: &Path, out: &Path) -> String {
    run_ok(
        cellsim()
            .arg("import-cellsim3d")
            .arg(inp)
            .arg("--strict")
            .arg("-o")
            .arg(out),
    );
    std::fs::read_to_string(out).unwrap()
}

/// Writes `dir/inp.json`, the small CellSim3D input [`CELLSIM3D_BASE`] with the `sections`
/// after it (JSON members, the last closing the object), imports it with `--strict` into
/// `dir/imported.toml` ([`import_strict_file`]) and returns that file's path and text.
pub fn import_strict(dir: &Path, sections: &str) -> (std::path::PathBuf, String) {
    let inp = dir.join("inp.json");
    std::fs::write(&inp, format!("{{\n{CELLSIM3D_BASE}{sections}")).unwrap();
    let out = dir.join("imported.toml");
    let text = import_strict_file(&inp, &out);
    (out, text)
}
