//! `cellsim presets`, `cellsim ensemble` and `cellsim study` as a user runs them: the demo preset
//! end to end with a tiny replicate count, skipping finished replicates, `--only-run`, and the
//! Slurm script (valid bash, and its per-task command works here).

use std::path::Path;
use std::process::Command;

mod common;
use common::{cellsim, temp_dir};

fn ok(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        o.status.success(),
        "stderr: {err}\nstdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stdout).to_string() + &err
}

const SHORT: [&str; 4] = ["--steps", "2000", "--output-every", "250"];

#[test]
fn presets_list_and_show_an_editable_config() {
    let list = ok(&cellsim().arg("presets").output().unwrap());
    for name in [
        "linear-weak-low",
        "linear-weak-high",
        "linear-strong",
        "radial-weak",
        "radial-strong",
        "radial-weak-high",
        "linear-weak-low-reduced",
        "radial-weak-high-reduced",
        "demo",
    ] {
        assert!(list.contains(name), "{name} missing from:\n{list}");
    }
    assert!(list.contains("60000 pins") && list.contains("core-hours"));
    let dir = temp_dir("show");
    let shown = cellsim()
        .args(["presets", "show", "demo"])
        .output()
        .unwrap();
    let text = ok(&shown);
    let file = dir.join("demo.toml");
    std::fs::write(&file, String::from_utf8_lossy(&shown.stdout).as_bytes()).unwrap();
    assert!(text.contains("[disorder]") && text.contains("placement = \"uniform\""));
    // The printed file is a valid configuration.
    ok(&cellsim().arg("config").arg(&file).output().unwrap());
    let bad = cellsim()
        .args(["presets", "show", "nope"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("valid presets: linear-weak-low"));
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn the_demo_study_produces_every_output() {
    let dir = temp_dir("demo");
    let out = dir.join("study");
    let o = cellsim()
        .args(["study", "demo", "--runs", "2", "-q", "--out"])
        .arg(&out)
        .args(SHORT)
        .output()
        .unwrap();
    let text = ok(&o);
    assert!(text.contains("| this study (2 runs) | weak |"), "{text}");
    let top = files(&out);
    for f in [
        "table.md",
        "table.json",
        "velocity.svg",
        "velocity.png",
        "fronts.svg",
        "fronts.png",
        "centres.csv",
        "ensemble.toml",
        "colony-step000000000.png",
        "colony-step000001000.png",
        "colony-step000002000.png",
        "run-000",
        "run-001",
        "analysis",
    ] {
        assert!(top.contains(&f.to_string()), "{f} missing from {top:?}");
    }
    let analysis = files(&out.join("analysis"));
    assert!(
        analysis.contains(&"exponents.json".to_string()),
        "{analysis:?}"
    );
    // One type of cell: no composition of the front.
    assert!(!analysis.contains(&"front-composition.csv".to_string()));
    assert!(!top.contains(&"composition.svg".to_string()));
    assert!(
        analysis.iter().any(|f| f.starts_with("mean_height")),
        "{analysis:?}"
    );
    for k in ["run-000", "run-001"] {
        let r = files(&out.join(k));
        for f in ["config.toml", "pins.csv", "run.json", "timeseries.csv"] {
            assert!(r.contains(&f.to_string()), "{k}/{f} missing");
        }
    }
    let table_text = std::fs::read_to_string(out.join("table.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&table_text).unwrap();
    assert_eq!(json["runs"], 2);
    assert_eq!(json["pins"], 48);
    for k in [
        "d_f",
        "alpha_loc",
        "zeta",
        "alpha",
        "beta",
        "lambda",
        "velocity",
    ] {
        assert!(json["measured"].get(k).is_some(), "{k}");
    }
    // The values, not only the keys: the velocity is the mean of the replicates' own fits, its
    // error their standard error (the jackknife of a mean) times Student's factor for one degree
    // of freedom (1.84: one error is a 68 % interval with two runs), the replicates' table carries the
    // same per-run numbers, and each replicate's cell count is its run.json's.
    let v = &json["measured"]["velocity"];
    let per_run: Vec<f64> = serde_json::from_value(v["per_run"].clone()).unwrap();
    assert_eq!(per_run.len(), 2, "{v}");
    let value = v["value"].as_f64().unwrap();
    let error = v["error"].as_f64().unwrap();
    let mean = per_run.iter().sum::<f64>() / 2.0;
    let sem = (per_run[0] - per_run[1]).abs() / 2.0 * cellsim_roughness::student_factor(2);
    assert!((cellsim_roughness::student_factor(2) - 1.837).abs() < 1e-3);
    assert!(
        (value - mean).abs() <= 1e-12 * mean.abs(),
        "{value} vs {mean}"
    );
    assert!(
        (error - sem).abs() <= 1e-9 * sem.max(1e-300),
        "{error} vs {sem}"
    );
    // t = 0.2 is the cells' initial settling, so the sign is not asserted; the size is bounded.
    assert!(value.abs() < 10.0, "{value}");
    let reps = std::fs::read_to_string(out.join("replicates.csv")).unwrap();
    let header: Vec<&str> = reps.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (k, line) in reps.lines().skip(1).enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let velocity: f64 = f[col("velocity")].parse().unwrap();
        assert_eq!(velocity.to_bits(), per_run[k].to_bits(), "replicate {k}");
        let run: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("run-{k:03}/run.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(
            f[col("cells")].parse::<u64>().unwrap(),
            run["cells"].as_u64().unwrap()
        );
    }
    assert_eq!(reps.lines().count(), 3, "a header and two replicates");
    // The combined file: header and both replicates.
    let centres = std::fs::read_to_string(out.join("centres.csv")).unwrap();
    assert!(centres.starts_with("run,t,x,y\n"));
    assert!(centres.lines().any(|l| l.starts_with("1,")));
    // `cellsim analyze` reads the combined file.
    ok(&cellsim()
        .arg("analyze")
        .arg(out.join("centres.csv"))
        .args([
            "--geometry",
            "linear",
            "--dx",
            "2.5",
            "--x-range",
            "0:20",
            "--max-empty",
            "0.25",
            "--no-plots",
            "--out",
        ])
        .arg(dir.join("an"))
        .output()
        .unwrap());
    // A second study skips both finished replicates and gives the same table.
    let again = ok(&cellsim()
        .args(["study", "demo", "--runs", "2", "--out"])
        .arg(&out)
        .args(SHORT)
        .output()
        .unwrap());
    assert!(again.contains("2 replicate(s) already finished"), "{again}");
    assert_eq!(
        std::fs::read_to_string(out.join("table.json")).unwrap(),
        table_text
    );
}

/// The demo with half its cells of a second, softer type: the study adds the front's
/// composition by type, whose shares of the front and of the cells each sum to one at every
/// time, and which names both types.
#[test]
fn a_mixed_colony_study_adds_the_composition_of_its_front() {
    let dir = temp_dir("mixed-study");
    let shown = cellsim()
        .args(["presets", "show", "demo"])
        .output()
        .unwrap();
    let mut config = String::from_utf8_lossy(&shown.stdout).to_string();
    config.push_str("\n[[cell_types]]\nname = \"soft\"\nfraction = 0.5\nbond_stiffness = 500.0\n");
    let file = dir.join("mixed.toml");
    std::fs::write(&file, config).unwrap();
    let out = dir.join("study");
    let text = ok(&cellsim()
        .arg("study")
        .arg(&file)
        .args(["--runs", "2", "-q", "--out"])
        .arg(&out)
        .args(SHORT)
        .output()
        .unwrap());
    assert!(text.contains("## Front composition at t = "), "{text}");
    assert!(
        text.contains("| soft | ") && text.contains("| default | "),
        "{text}"
    );
    for f in ["composition.svg", "composition.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("analysis/front-composition.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(cellsim_roughness::COMPOSITION_HEADER));
    let mut sums: std::collections::BTreeMap<String, (f64, f64, usize)> = Default::default();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert!(f[1] == "soft" || f[1] == "default", "{line}");
        assert_eq!(f[10], "2", "{line}");
        let e = sums.entry(f[0].to_string()).or_default();
        e.0 += f[2].parse::<f64>().unwrap();
        e.1 += f[4].parse::<f64>().unwrap();
        e.2 += 1;
    }
    assert_eq!(sums.len(), 9, "one time per output: {sums:?}");
    for (t, (front, cells, n)) in sums {
        assert_eq!(n, 2, "t = {t}");
        assert!(
            (front - 1.0).abs() < 1e-12 && (cells - 1.0).abs() < 1e-12,
            "t = {t}"
        );
    }
}

#[test]
fn only_run_and_the_slurm_script() {
    let dir = temp_dir("slurm");
    let out = dir.join("ens");
    let script = dir.join("job.sh");
    let o = cellsim()
        .args(["ensemble", "--preset", "demo", "--runs", "3", "--out"])
        .arg(&out)
        .args(SHORT)
        .arg("--emit-slurm")
        .arg(&script)
        .output()
        .unwrap();
    ok(&o);
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("--array=0-2") && text.contains("--dependency=afterok"));
    assert!(text.contains("--only-run \"${SLURM_ARRAY_TASK_ID"));
    let syntax = Command::new("bash")
        .arg("-n")
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        syntax.status.success(),
        "{}",
        String::from_utf8_lossy(&syntax.stderr)
    );
    // The per-task command as an array task would run it: replicate 1 only.
    let task = Command::new("bash")
        .arg(&script)
        .arg("task")
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_CPUS_PER_TASK", "1")
        .env("CELLSIM", env!("CARGO_BIN_EXE_cellsim"))
        .output()
        .unwrap();
    ok(&task);
    assert!(out.join("run-001").join("run.json").exists());
    assert!(!out.join("run-000").exists() && !out.join("run-002").exists());
    // The same replicate through `--only-run` directly is skipped as finished, with identical
    // results from the same master seed.
    let ts = std::fs::read_to_string(out.join("run-001/timeseries.csv")).unwrap();
    let again = ok(&cellsim()
        .args([
            "ensemble",
            "--preset",
            "demo",
            "--runs",
            "3",
            "--only-run",
            "1",
            "--out",
        ])
        .arg(&out)
        .args(SHORT)
        .output()
        .unwrap());
    assert!(again.contains("already finished"), "{again}");
    let other = dir.join("other");
    ok(&cellsim()
        .args([
            "ensemble",
            "--preset",
            "demo",
            "--runs",
            "3",
            "--only-run",
            "1",
            "-q",
            "-j",
            "2",
            "--out",
        ])
        .arg(&other)
        .args(SHORT)
        .output()
        .unwrap());
    assert_eq!(
        ts,
        std::fs::read_to_string(other.join("run-001/timeseries.csv")).unwrap()
    );
    // Another configuration in the same directory is refused.
    let clash = cellsim()
        .args([
            "ensemble", "--preset", "demo", "--runs", "3", "--steps", "500", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!clash.status.success());
    assert!(String::from_utf8_lossy(&clash.stderr).contains("another configuration"));
    let bad = cellsim()
        .args([
            "ensemble",
            "--preset",
            "demo",
            "--runs",
            "3",
            "--only-run",
            "3",
            "--out",
        ])
        .arg(&out)
        .args(SHORT)
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&bad.stderr).contains("expected 0..2"));
    // The other two tasks, then the dependent analysis job as Slurm runs it: it must find
    // the extraction settings of a linear colony by itself (it once stopped, asking for --dx).
    let script_step = |what: &str, task: &str| {
        let o = Command::new("bash")
            .arg(&script)
            .arg(what)
            .env("SLURM_ARRAY_TASK_ID", task)
            .env("SLURM_CPUS_PER_TASK", "1")
            .env("CELLSIM", env!("CARGO_BIN_EXE_cellsim"))
            .output()
            .unwrap();
        ok(&o)
    };
    script_step("task", "0");
    script_step("task", "2");
    script_step("analyse", "");
    let exponents = std::fs::read_to_string(out.join("analysis/exponents.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&exponents).unwrap();
    assert_eq!(v["n_runs"], 3, "the analysis covers the three replicates");
}

#[test]
fn a_killed_replicate_continues_from_its_checkpoint_and_equals_an_uninterrupted_one() {
    let dir = temp_dir("ens-resume");
    let args = |out: &Path| {
        let mut c = cellsim();
        c.args(["ensemble", "--preset", "demo", "--runs", "1", "--out"])
            .arg(out)
            .args(["--steps", "3000", "--output-every", "100"]);
        c
    };
    let straight = dir.join("straight");
    ok(&args(&straight).output().unwrap());
    let killed = dir.join("killed");
    let mut child = args(&killed)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    common::kill_after_checkpoint(&mut child, &killed.join("run-000/checkpoints"), 1000);
    assert!(!child.wait().unwrap().success(), "killed mid-run");
    // A killed replicate's record still says it is running (nothing could update it).
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("run-000/run.json")).unwrap())
            .unwrap();
    assert_eq!(record["ended"], "running");
    assert_eq!(record["replicate"], 0);
    let again = ok(&args(&killed).output().unwrap());
    assert!(!again.contains("already finished"), "{again}");
    for f in ["run-000/timeseries.csv", "centres.csv", "run-000/pins.csv"] {
        assert_eq!(
            std::fs::read(straight.join(f)).unwrap(),
            std::fs::read(killed.join(f)).unwrap(),
            "{f} differs from the uninterrupted run"
        );
    }
    assert!(
        !killed.join("run-000/checkpoints").exists(),
        "checkpoints removed when done"
    );

    // Checkpoints that cannot be read: the replicate says so and starts over, same result.
    let spoiled = dir.join("spoiled");
    let mut child = args(&spoiled)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ckdir = spoiled.join("run-000/checkpoints");
    common::kill_after_checkpoint(&mut child, &ckdir, 1000);
    assert!(!child.wait().unwrap().success(), "killed mid-run");
    for e in std::fs::read_dir(&ckdir).unwrap() {
        std::fs::write(e.unwrap().path(), b"not a checkpoint").unwrap();
    }
    let again = ok(&args(&spoiled).output().unwrap());
    assert!(
        again.contains("replicate 0: cannot continue") && again.contains("starting it over"),
        "{again}"
    );
    assert_eq!(
        std::fs::read(straight.join("run-000/timeseries.csv")).unwrap(),
        std::fs::read(spoiled.join("run-000/timeseries.csv")).unwrap(),
    );
    let _ = std::fs::remove_dir_all(&dir);
}
