//! The `cellsim` binary as a user runs it.

use std::process::Command;

mod common;
use common::{cellsim, temp_dir};

#[test]
fn run_writes_every_output_and_says_where() {
    let dir = temp_dir("run");
    let out = dir.join("out");
    let o = cellsim()
        .args([
            "run",
            "--steps",
            "300",
            "--output-every",
            "100",
            "-q",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("output in"), "{stderr}");
    for f in [
        "timeseries.csv",
        "snapshot.csv",
        "colony.png",
        "config.toml",
        "run.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
        assert!(stderr.contains(f), "{f} not announced");
        assert!(!out.join(format!("{f}.partial")).exists());
    }
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = ts.lines();
    assert_eq!(
        lines.next().unwrap(),
        "run,t,step,cell,parent,x,y,z,volume,pressure"
    );
    // Steps 0, 100, 200, 300 with one cell each.
    let steps: Vec<&str> = lines.map(|l| l.split(',').nth(2).unwrap()).collect();
    assert_eq!(steps, ["0", "100", "200", "300"]);
    let png = std::fs::read(out.join("colony.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // The written configuration reproduces the run's parameters.
    let cfg = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(cfg.contains("steps = 300"), "{cfg}");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["steps_done"], 300);
    assert_eq!(run["ended"], "completed");
}

#[test]
fn missing_config_file_is_a_clear_error() {
    let o = cellsim()
        .args(["run", "/no/such/config.toml", "-q"])
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(
        e.starts_with("error: cannot read the configuration file /no/such/config.toml"),
        "{e}"
    );
}

#[test]
fn config_errors_reach_the_user_with_file_key_and_suggestion() {
    let dir = temp_dir("cfg");
    let f = dir.join("bad.toml");
    std::fs::write(&f, "[run]\nstepz = 10\n").unwrap();
    let e = run_rejected(&f, &dir.join("o"));
    assert!(
        e.contains("bad.toml")
            && e.contains("unknown field `stepz`")
            && e.contains("did you mean `run.steps`?"),
        "{e}"
    );
    assert!(
        !dir.join("o").join("timeseries.csv").exists(),
        "nothing written for a bad config"
    );
}

#[test]
fn unwritable_output_directory_is_reported_before_running() {
    let dir = temp_dir("ro");
    let blocker = dir.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let o = cellsim()
        .args(["run", "-q", "--out"])
        .arg(blocker.join("sub"))
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(e.contains("cannot create the output directory"), "{e}");
}

#[test]
fn help_documents_every_run_option() {
    let o = cellsim().args(["run", "--help"]).output().unwrap();
    let h = String::from_utf8_lossy(&o.stdout);
    for opt in [
        "--out",
        "--steps",
        "--seed",
        "--output-every",
        "--threads",
        "--run-id",
        "--quiet",
        "[CONFIG]",
    ] {
        assert!(h.contains(opt), "{opt} missing from:\n{h}");
    }
}

#[test]
fn config_prints_the_builtin_scenario_which_parses_back() {
    let o = cellsim().arg("config").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("[contact]") && text.contains("attraction_stiffness = 10.0"),
        "{text}"
    );
    let back = cellsim_sim::Config::from_toml(&text, "printed").unwrap();
    assert_eq!(back, cellsim_sim::Config::default());
}

/// Starts a long run, sends `signal` once it is under way, and checks that it stopped cleanly:
/// exit status 130, every output complete, `run.json` "interrupted" at the step it stopped.
fn stops_cleanly_on(signal: &str) {
    let dir = temp_dir(&format!("signal-{signal}"));
    let out = dir.join("out");
    let child = cellsim()
        .args(["run", "--steps", "10000000", "-q", "--out"])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way.
    let partial = out.join("timeseries.csv.partial");
    for _ in 0..200 {
        if partial.exists() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(25));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "SIG{signal}: {e}");
    assert!(e.contains("interrupted"), "{e}");
    assert!(
        !e.contains("error:"),
        "an interruption is not an error: {e}"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["ended"], "interrupted");
    let done = run["steps_done"].as_u64().unwrap();
    assert!(done > 0 && done < 10_000_000);
    // The time series ends with the state at the step where the run stopped.
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let last_step: u64 = ts
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(last_step, done);
    assert!(!partial.exists());
    assert!(out.join("snapshot.csv").is_file() && out.join("colony.png").is_file());
}

#[test]
fn ctrl_c_stops_cleanly_with_every_output_written() {
    stops_cleanly_on("INT");
}

#[test]
fn sigterm_and_sighup_stop_like_ctrl_c() {
    // SIGTERM is what Slurm sends at a job's time limit; SIGHUP what a closed terminal sends.
    stops_cleanly_on("TERM");
    stops_cleanly_on("HUP");
}

#[test]
fn without_a_terminal_progress_comes_as_lines() {
    let dir = temp_dir("progress-lines");
    let o = cellsim()
        .args(["run", "--steps", "300", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    // stderr is a pipe here: no bar, but a line (at least the last one) with step, t, cells,
    // speed and the time left.
    let line = e
        .lines()
        .find(|l| l.starts_with("step 300/300 (100.0%), t = 0.030, 1 cells, "))
        .unwrap_or_else(|| panic!("no progress line in: {e}"));
    assert!(
        line.contains("M node-steps/s") && line.ends_with("0:00:00 left"),
        "{line}"
    );
    assert!(
        !e.contains('\r'),
        "no terminal control characters in a log: {e:?}"
    );
}

#[test]
fn zero_threads_is_refused() {
    let dir = temp_dir("zero-threads");
    let o = cellsim()
        .args(["run", "-j", "0", "-q", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let e = common::input_error(&o);
    assert!(e.contains("'0' for '--threads"), "{e}");
    assert!(e.contains("give at least 1"), "{e}");
    assert!(!dir.join("out").exists());
}

#[test]
fn unreadable_config_file_is_a_clear_error() {
    // A directory cannot be read as a file, even by root.
    let dir = temp_dir("unreadable");
    let e = run_rejected(&dir, &dir.join("o"));
    assert!(
        e.starts_with("error: cannot read the configuration file"),
        "{e}"
    );
    assert!(e.contains(&dir.display().to_string()), "{e}");
}

/// `cellsim run CONFIG -q --out OUT`, which must fail as bad input; its standard error.
fn run_rejected(config: &std::path::Path, out: &std::path::Path) -> String {
    let o = cellsim()
        .arg("run")
        .arg(config)
        .args(["-q", "--out"])
        .arg(out)
        .output()
        .unwrap();
    common::input_error(&o)
}

#[test]
fn export_cellsim3d_names_what_has_no_counterpart_and_imports_back() {
    let dir = temp_dir("export");
    let inp = dir.join("inp.json");
    let o = cellsim()
        .args([
            "export-cellsim3d",
            "--preset",
            "linear-weak-low-reduced",
            "-o",
        ])
        .arg(&inp)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: no counterpart in CellSim3D: layout.origin"),
        "{stderr}"
    );
    assert!(stderr.contains("x and y are swapped"), "{stderr}");
    assert!(stderr.contains("CellDiv 20 inp.json 1 1 1"), "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&inp).unwrap()).unwrap();
    assert_eq!(json["boxParams"]["impurityNum"], 300);
    // The file reads back with nothing unsupported.
    let o = cellsim()
        .arg("import-cellsim3d")
        .arg(&inp)
        .arg("--strict")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // --strict refuses a configuration CellSim3D cannot run as it is.
    let o = cellsim()
        .args([
            "export-cellsim3d",
            "--preset",
            "linear-weak-low-reduced",
            "--strict",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot express"));
    // A configuration file works as well as a preset; no argument is an error.
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, "[run]\nsteps = 1000\noutput_every = 100\n").unwrap();
    let o = cellsim()
        .arg("export-cellsim3d")
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"div_time_steps\": 1000"));
    let o = cellsim().arg("export-cellsim3d").output().unwrap();
    assert!(!o.status.success());
}
