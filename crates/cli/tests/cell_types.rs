//! Cell types through the command line: a run of two types writes the `type` column, a run
//! killed and resumed gives the same files, and a CellSim3D input that turns its second cell
//! type on passes `--strict`.

mod common;

use std::process::Stdio;

use common::{cellsim, kill_after_checkpoint, run_ok, same_file, temp_dir};

/// Eight dividing cells, half of them of a smaller, softer type that also dies now and then.
const MIXED: &str = "[run]\nsteps = 3000\noutput_every = 200\n\
[layout]\nkind = \"grid\"\nnx = 4\nny = 2\nspacing = 2.0\norigin = [0.0, 0.0, 0.9]\nscale = 1.56\n\
[apoptosis]\nenabled = true\nstart_population = 0\nrate = 0.0\ndeath_volume = 10.0\n\
[[cell_types]]\nname = \"soft\"\nfraction = 0.5\nsize = 0.9\nbond_stiffness = 700.0\n\
apoptosis_rate = 5e-4\n";

#[test]
fn a_run_of_two_types_writes_them_and_a_killed_one_resumes_to_the_same_files() {
    let dir = temp_dir("cell-types");
    let cfg = dir.join("mixed.toml");
    std::fs::write(&cfg, MIXED).unwrap();
    let straight = dir.join("straight");
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(["-q", "--xyz-every", "1000", "--out"])
            .arg(&straight),
    );
    let ts = std::fs::read_to_string(straight.join("timeseries.csv")).unwrap();
    let mut lines = ts.lines();
    assert_eq!(
        lines.next().unwrap(),
        "run,t,step,cell,parent,x,y,z,volume,pressure,type"
    );
    let types: std::collections::BTreeSet<&str> =
        lines.map(|l| l.rsplit(',').next().unwrap()).collect();
    assert_eq!(types.into_iter().collect::<Vec<_>>(), ["default", "soft"]);
    let config = std::fs::read_to_string(straight.join("config.toml")).unwrap();
    assert!(config.contains("[[cell_types]]"), "{config}");
    // Killed after a checkpoint, then resumed: the same outputs.
    let killed = dir.join("killed");
    let mut child = cellsim()
        .arg("run")
        .arg(&cfg)
        .args([
            "-j",
            "1",
            "--xyz-every",
            "1000",
            "--checkpoint-every",
            "500",
            "--out",
        ])
        .arg(&killed)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoint(&mut child, &killed.join("checkpoints"), 1000);
    assert!(!child.wait().unwrap().success());
    run_ok(cellsim().arg("resume").arg(&killed).arg("-q"));
    for f in ["timeseries.csv", "snapshot.csv", "colony.xyz", "deaths.csv"] {
        same_file(&straight.join(f), &killed.join(f));
    }
}

#[test]
fn a_cellsim3d_input_with_a_second_cell_type_passes_strict() {
    let dir = temp_dir("cell-types-import");
    let (out, text) = common::import_strict(
        &dir,
        r#"  "NewCell": {"useDifferentCell": 1, "SizeFactor": 0.75, "StiffFactor": 0.7, "GrowthRate": 0.005,
              "divisionV": 2.0, "gammaV": 0.01, "VisDamping": 0.01, "Apo_rate2": 0.001,
              "squeeze_rate2": 0.005, "numberOfCells": 0, "fractionOfCells": 0.5,
              "closenessToCenter": 0, "Yseparation": 0, "chooseRandomCellindices": 0,
              "daughtSame": 1, "duringGrowth": 1, "recalc_r0": 0},
  "population": {"doPopModel": 1, "totalFood": 5000, "regular_consumption": 2,
                 "division_consumption": 10, "death_release_food": 10, "haylimit": 10,
                 "cellLifeTime": 20000}
}"#,
    );
    assert!(
        text.contains("[[cell_types]]") && text.contains("name = \"second\""),
        "{text}"
    );
    // The imported configuration runs.
    run_ok(
        cellsim()
            .arg("run")
            .arg(&out)
            .args(["--steps", "20", "-q", "--out"])
            .arg(dir.join("run")),
    );
}
