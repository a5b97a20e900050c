//! Hostile runs of the `cellsim` binary: closed pipes and full devices, sizes beyond memory,
//! two processes in one directory, a full disk at the last write, edited files, signals at
//! awkward moments, and the messages that must name the key, file or cause.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

mod common;
use common::{
    FOUR_CELLS_DIVIDING, cellsim, input_error, kill_after_checkpoint, run_ok, same_file, signal,
    temp_dir,
};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(path: &Path, text: &str) -> PathBuf {
    std::fs::write(path, text).unwrap();
    path.to_path_buf()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn no_panic(e: &str) {
    assert!(!e.contains("panicked"), "a panic: {e}");
}

/// Runs `cmd`, which must be refused as invalid input (status 2) without a panic; its standard
/// error.
fn refused(cmd: &mut Command) -> String {
    let e = input_error(&cmd.output().unwrap());
    no_panic(&e);
    e
}

/// `cellsim ARGS` with `limit_kib` as its file-size limit (`ulimit -f`), SIGXFSZ left at its
/// default action: the binary must not die of it.
fn with_file_limit(limit_kib: u64, args: &[&std::ffi::OsStr]) -> Output {
    Command::new("bash")
        .arg("-c")
        .arg(format!("ulimit -f {limit_kib}; exec \"$0\" \"$@\""))
        .arg(cellsim().get_program())
        .args(args)
        .output()
        .unwrap()
}

/// A named pipe at `path`: a command that reads it blocks until the test writes, which lets a
/// signal arrive at a known point (after the command started, before it has its input).
fn fifo(path: &Path) -> PathBuf {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
    path.to_path_buf()
}

/// Opens the named pipe `path` for writing (which waits for `child` to open it for reading),
/// sends SIGTERM to `child`, then writes `text` and closes the pipe.
fn terminate_then_feed(child: &Child, path: &Path, text: &[u8]) {
    let mut w = std::fs::OpenOptions::new().write(true).open(path).unwrap();
    signal(child.id(), "TERM");
    // Give the signal handler's thread its moment before the input arrives.
    std::thread::sleep(std::time::Duration::from_millis(200));
    w.write_all(text).unwrap();
}

/// Linear fronts of restricted solid-on-solid growth: `runs` runs of `width` columns, `times`
/// snapshots, as `run,t,x,h` (a deterministic generator, enough for every fit).
fn rsos_csv(runs: usize, width: usize, times: usize) -> String {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut text = String::from("run,t,x,h\n");
    for r in 0..runs {
        let mut h = vec![0i64; width];
        let mut t = 0usize;
        for snap in 1..=times {
            let target = snap * snap * width / 4;
            while t < target {
                let i = (next() % width as u64) as usize;
                let (l, rr) = (h[(i + width - 1) % width], h[(i + 1) % width]);
                if (h[i] + 1 - l).abs() <= 1 && (h[i] + 1 - rr).abs() <= 1 {
                    h[i] += 1;
                }
                t += 1;
            }
            for (x, v) in h.iter().enumerate() {
                text.push_str(&format!("{r},{},{x},{v}\n", snap as f64));
            }
        }
    }
    text
}

#[test]
fn standard_output_ends_quietly_on_a_closed_pipe_and_fails_on_a_full_device() {
    let dir = temp_dir("stdout");
    let inp = write(
        &dir.join("inp.json"),
        r#"{"core": {"trajWriteInt": 100, "time_interval": 1e-4, "particle_mass": 0.04,
            "Youngs_mod": 1, "stiffFactor1": 1000, "division_Vol": 2.9,
            "attraction_range": 0.3, "repulsion_range": 0.2, "gamma_visc": 0.4}}"#,
    );
    let csv = write(&dir.join("fronts.csv"), &rsos_csv(3, 64, 12));
    let commands: Vec<Vec<std::ffi::OsString>> = vec![
        vec!["presets".into()],
        vec!["presets".into(), "show".into(), "demo".into()],
        vec!["config".into()],
        vec!["import-cellsim3d".into(), inp.into()],
        vec![
            "analyze".into(),
            csv.into(),
            "--no-plots".into(),
            "--out".into(),
            dir.join("analysis").into(),
        ],
    ];
    for args in &commands {
        // A reader that is gone before the first byte is written.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = cellsim()
            .args(args)
            .stdout(Stdio::from(writer))
            .output()
            .unwrap();
        let e = stderr(&o);
        no_panic(&e);
        assert_eq!(o.status.code(), Some(0), "{args:?} on a closed pipe: {e}");
        // A full device: an error naming standard output, status 1.
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = cellsim()
            .args(args)
            .stdout(Stdio::from(full))
            .output()
            .unwrap();
        let e = stderr(&o);
        no_panic(&e);
        assert_eq!(o.status.code(), Some(1), "{args:?} on /dev/full: {e}");
        assert!(
            e.contains("cannot write to standard output") && e.contains("No space left"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn pins_beyond_what_memory_holds_are_refused_naming_the_key() {
    let dir = temp_dir("pins");
    for (k, (half, placement)) in [(1e9, "uniform"), (5e4, "uniform"), (5e4, "gradient")]
        .into_iter()
        .enumerate()
    {
        let cfg = write(
            &dir.join(format!("pins{k}.toml")),
            &format!(
                "[domain.x]\nboundary = \"wall\"\nlo = -{half}\nhi = {half}\n\
                 [domain.y]\nboundary = \"wall\"\nlo = -{half}\nhi = {half}\n\
                 [disorder]\nplacement = \"{placement}\"\ndensity = 0.1\ndensity_end = 0.1\n"
            ),
        );
        let e = refused(cellsim().arg("config").arg(&cfg));
        assert!(
            e.contains("`disorder.density` = 0.1") && e.contains("at most 10000000 pins"),
            "{e}"
        );
    }
}

#[test]
fn an_ensemble_of_more_replicates_than_can_be_held_is_refused() {
    let dir = temp_dir("runs");
    for runs in ["18446744073709551615", "10000000000"] {
        let o = cellsim()
            .args([
                "ensemble", "--preset", "demo", "--runs", runs, "-q", "--out",
            ])
            .arg(dir.join("e"))
            .output()
            .unwrap();
        let e = input_error(&o);
        no_panic(&e);
        assert!(
            e.contains(&format!("--runs {runs}")) && e.contains("at most 100000"),
            "{e}"
        );
    }
}

#[test]
fn a_thread_count_beyond_any_machine_is_refused_before_threads_start() {
    let dir = temp_dir("threads");
    for args in [
        vec!["run", "-j", "100000", "--steps", "1", "-q", "--out"],
        vec!["resume", "-j", "100000"],
        vec![
            "ensemble", "--preset", "demo", "--runs", "1", "-j", "100000", "-q", "--out",
        ],
        vec![
            "ensemble",
            "--preset",
            "demo",
            "--runs",
            "1",
            "--parallel",
            "100000",
            "-q",
            "--out",
        ],
    ] {
        let o = cellsim().args(&args).arg(dir.join("out")).output().unwrap();
        let e = input_error(&o);
        assert!(
            e.contains("invalid value '100000'") && e.contains("at most 1024 threads"),
            "{args:?}: {e}"
        );
    }
    assert!(!dir.join("out").join("run.json").exists());
}

#[test]
fn a_directory_in_use_by_a_live_run_is_refused_and_released_when_that_run_is_killed() {
    let dir = temp_dir("lock");
    let out = dir.join("out");
    let mut first = cellsim()
        .args(["run", "--steps", "10000000", "--seed", "1", "-q", "--out"])
        .arg(&out)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !out.join("run.json").exists() {
        assert!(first.try_wait().unwrap().is_none(), "the first run ended");
        assert!(t0.elapsed().as_secs() < 120, "the first run did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let identity = json(&out.join("run.json"))["run_identity"].clone();
    for extra in [&["--overwrite"][..], &[]] {
        let o = cellsim()
            .args(["run", "--steps", "10", "--seed", "2", "-q"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let e = input_error(&o);
        assert!(e.contains("in use by another cellsim process"), "{e}");
    }
    let o = cellsim().arg("resume").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(json(&out.join("run.json"))["run_identity"], identity);
    // SIGKILL: the lock goes with the process.
    signal(first.id(), "KILL");
    assert!(!first.wait().unwrap().success());
    run_ok(
        cellsim()
            .args([
                "run",
                "--steps",
                "10",
                "--seed",
                "2",
                "-q",
                "--overwrite",
                "--out",
            ])
            .arg(&out),
    );
    assert_eq!(json(&out.join("run.json"))["steps_done"], 10);
}

/// The args of a four-cell run of `steps` steps into `out`, checkpointed every `every` steps.
fn four_cell_run(cfg: &Path, steps: u64, every: u64, out: &Path) -> Vec<std::ffi::OsString> {
    let mut v: Vec<std::ffi::OsString> = vec!["run".into(), cfg.into()];
    for a in [
        "--steps",
        &steps.to_string(),
        "--output-every",
        "100",
        "--checkpoint-every",
        &every.to_string(),
        "--xyz-every",
        "100",
        "-q",
        "--out",
    ] {
        v.push(a.into());
    }
    v.push(out.into());
    v
}

#[test]
fn a_full_disk_at_the_final_snapshot_loses_nothing_and_resume_writes_the_final_outputs() {
    let dir = temp_dir("final");
    let cfg = write(&dir.join("four.toml"), FOUR_CELLS_DIVIDING);
    // A checkpoint at 1500 (4 cells); the cells divide near step 1900, so the final snapshot at
    // 2500 holds 8 cells, twice the size of anything written before the end.
    let straight = dir.join("straight");
    run_ok(cellsim().args(four_cell_run(&cfg, 2500, 1500, &straight)));
    let size = |p: PathBuf| std::fs::metadata(p).unwrap().len();
    let before_end = [
        size(straight.join("timeseries.csv")),
        size(straight.join("colony.xyz")),
        size(straight.join("checkpoints/checkpoint-000000001500.ckpt")),
        size(straight.join("colony.png")),
    ]
    .into_iter()
    .max()
    .unwrap();
    let snapshot = size(straight.join("snapshot.csv"));
    assert!(
        snapshot > before_end + 8192,
        "the snapshot ({snapshot} bytes) must be the largest file ({before_end})"
    );
    // A file-size limit between the two: only the final snapshot's write fails, as on a disk
    // that fills up at the last write.
    let limit_kib = (before_end + snapshot) / 2 / 1024;
    let out = dir.join("out");
    let args = four_cell_run(&cfg, 2500, 1500, &out);
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let o = with_file_limit(limit_kib, &refs);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("snapshot.csv") && e.contains("File too large") && e.contains("cellsim resume"),
        "{e}"
    );
    let run = json(&out.join("run.json"));
    assert_eq!(run["ended"], "error");
    assert_eq!(run["steps_done"], 2500);
    assert!(!out.join("snapshot.csv").exists() && !out.join("timeseries.csv").exists());
    // With room again, resume writes what is missing: the same bytes as the uninterrupted run.
    let e = run_ok(cellsim().arg("resume").arg(&out).arg("-q"));
    assert!(e.contains("finished step 2500"), "{e}");
    for f in ["snapshot.csv", "colony.png", "timeseries.csv", "colony.xyz"] {
        same_file(&straight.join(f), &out.join(f));
    }
    assert_eq!(json(&out.join("run.json"))["ended"], "completed");
}

#[test]
fn a_run_whose_last_checkpoint_is_its_last_step_can_still_write_its_final_outputs() {
    // The run reached its last step and checkpointed it, then its final outputs could not be
    // written (what a disk full at that moment leaves): resume writes them from that checkpoint.
    let dir = temp_dir("final-at-end");
    let cfg = write(&dir.join("four.toml"), FOUR_CELLS_DIVIDING);
    let straight = dir.join("straight");
    run_ok(cellsim().args(four_cell_run(&cfg, 1000, 500, &straight)));
    let out = dir.join("out");
    run_ok(cellsim().args(four_cell_run(&cfg, 1000, 500, &out)));
    for f in ["snapshot.csv", "colony.png"] {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    let mut run = json(&out.join("run.json"));
    run["ended"] = "error".into();
    std::fs::write(out.join("run.json"), run.to_string()).unwrap();
    let e = run_ok(cellsim().arg("resume").arg(&out));
    assert!(
        e.contains("writing them now") && e.contains("finished step 1000"),
        "{e}"
    );
    for f in ["snapshot.csv", "colony.png", "timeseries.csv", "colony.xyz"] {
        same_file(&straight.join(f), &out.join(f));
    }
    let run = json(&out.join("run.json"));
    assert_eq!(
        (&run["ended"], &run["steps_done"]),
        (&"completed".into(), &1000.into())
    );
    // Now it is complete: nothing to resume.
    let o = cellsim().arg("resume").arg(&out).output().unwrap();
    assert!(input_error(&o).contains("nothing to resume"));
}

/// A four-cell run killed with SIGKILL once it has a checkpoint at step 500 or later.
fn killed_run(dir: &Path) -> PathBuf {
    let cfg = write(&dir.join("four.toml"), FOUR_CELLS_DIVIDING);
    let out = dir.join("killed");
    let mut child = cellsim()
        .args(four_cell_run(&cfg, 1_000_000, 500, &out))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoint(&mut child, &out.join("checkpoints"), 500);
    assert!(!child.wait().unwrap().success());
    out
}

#[test]
fn resume_refuses_an_edited_configuration_naming_the_changed_keys() {
    let dir = temp_dir("edited");
    let out = killed_run(&dir);
    let path = out.join("config.toml");
    let original = std::fs::read_to_string(&path).unwrap();
    let edited = original
        .replace("attraction_stiffness = 10.0", "attraction_stiffness = 20.0")
        .replace("seed = 1\n", "seed = 7\n");
    assert_ne!(edited, original);
    std::fs::write(&path, &edited).unwrap();
    let o = cellsim()
        .arg("resume")
        .arg(&out)
        .arg("-q")
        .output()
        .unwrap();
    let e = input_error(&o);
    assert!(
        e.contains("config.toml was changed")
            && e.contains(
                "`contact.attraction_stiffness` = 10.0 in the checkpoint, 20.0 in config.toml"
            )
            && e.contains("`run.seed` = 1 in the checkpoint, 7 in config.toml"),
        "{e}"
    );
    assert_eq!(json(&out.join("run.json"))["ended"], "running");
}

#[test]
fn the_plane_vector_must_have_a_length_double_precision_can_hold() {
    let dir = temp_dir("plane");
    for v in [
        "[1e308, 1e308, 1e308]",
        "[1e-320, 0.0, 0.0]",
        "[1e200, 0.0, 0.0]",
    ] {
        let cfg = write(
            &dir.join("plane.toml"),
            &format!("[division]\nplane = \"containing\"\nplane_vector = {v}\n"),
        );
        let e = refused(cellsim().arg("config").arg(&cfg));
        assert!(
            e.contains("`division.plane_vector`") && e.contains("length"),
            "{v}: {e}"
        );
    }
    // A small but representable vector is a direction like any other.
    let cfg = write(
        &dir.join("plane.toml"),
        "[division]\nplane = \"containing\"\nplane_vector = [1e-150, 0.0, 0.0]\n",
    );
    assert!(
        cellsim()
            .arg("config")
            .arg(&cfg)
            .output()
            .unwrap()
            .status
            .success()
    );
}

#[test]
fn a_second_analysis_into_the_same_folder_leaves_none_of_the_first() {
    let dir = temp_dir("analyze-twice");
    let csv = write(&dir.join("fronts.csv"), &rsos_csv(3, 64, 12));
    let out = dir.join("analysis");
    let analyze = |extra: &[&str]| {
        run_ok(
            cellsim()
                .arg("analyze")
                .arg(&csv)
                .args(extra)
                .arg("--out")
                .arg(&out),
        )
    };
    analyze(&[]);
    let plots = |d: &Path| -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".svg") || n.ends_with(".png"))
            .collect()
    };
    assert!(!plots(&out).is_empty());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    analyze(&["--no-plots"]);
    assert_eq!(
        plots(&out),
        Vec::<String>::new(),
        "the first analysis's plots remain"
    );
    assert!(out.join("exponents.json").is_file() && out.join("notes.txt").is_file());
}

/// A configuration that blows up at its first steps: a pressure no cell can hold.
const BLOWS_UP: &str = r#"
[growth]
min_pressure = 1e9
max_pressure = 1e9
"#;

#[test]
fn every_replicate_says_how_it_ended_when_interrupted_or_blown_up() {
    let dir = temp_dir("ensemble-ends");
    let out = dir.join("e");
    let mut child = cellsim()
        .args([
            "ensemble", "--preset", "demo", "--runs", "3", "--steps", "3000000", "-j", "2", "-q",
            "--out",
        ])
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    for k in 0..2 {
        wait_for(
            &mut child,
            &out.join(format!("run-{k:03}/timeseries.csv.partial")),
        );
    }
    signal(child.id(), "TERM");
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    for k in 0..2 {
        let r = out.join(format!("run-{k:03}"));
        let run = json(&r.join("run.json"));
        assert_eq!(run["ended"], "interrupted", "{k}");
        assert!(run["steps_done"].as_u64().unwrap() > 0);
        assert!(r.join("timeseries.csv").is_file() && !r.join("timeseries.csv.partial").exists());
    }
    // A replicate that blows up: status 3, its run.json and state, no checkpoint pointed at.
    let cfg = write(&dir.join("blows.toml"), BLOWS_UP);
    let out = dir.join("b");
    let o = cellsim()
        .arg("ensemble")
        .arg(&cfg)
        .args(["--runs", "1", "--steps", "1000", "-q", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(
        e.contains("numerical blow-up") && !e.contains("checkpoint"),
        "{e}"
    );
    let r = out.join("run-000");
    assert_eq!(json(&r.join("run.json"))["ended"], "blow-up");
    assert!(r.join("blowup-snapshot.csv").is_file());
}

/// Waits (up to 120 s) until `path` exists, panicking if `child` ends first.
fn wait_for(child: &mut Child, path: &Path) {
    let t0 = std::time::Instant::now();
    while !path.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended before {path:?} appeared"
        );
        assert!(t0.elapsed().as_secs() < 120, "no {path:?}");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn a_resume_removes_what_a_killed_checkpoint_write_left() {
    let dir = temp_dir("stale");
    let out = killed_run(&dir);
    // What SIGKILL in the middle of a checkpoint's write leaves: its temporary file.
    let stale = out.join("checkpoints/checkpoint-000000000600.ckpt.4194303-9.partial");
    std::fs::write(&stale, b"half a checkpoint").unwrap();
    let stale_json = out.join("run.json.4194303-2.partial");
    std::fs::write(&stale_json, b"{").unwrap();
    let mine = out.join("checkpoints/notes.4194303-2.partial");
    std::fs::write(&mine, b"not cellsim's").unwrap();
    // The run is long: stop it after the resume has started, and look.
    let mut child = cellsim()
        .arg("resume")
        .arg(&out)
        .arg("-q")
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while stale.exists() || stale_json.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the resume ended");
        assert!(t0.elapsed().as_secs() < 120, "the stale files stayed");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    signal(child.id(), "TERM");
    assert_eq!(child.wait().unwrap().code(), Some(130));
    assert!(mine.is_file(), "a file that is not cellsim's stays");
}

/// A trajectory of the four cells: 3 frames (steps 0, 100, 200) of 4 cells, no types.
fn four_cell_trajectory(dir: &Path) -> Vec<u8> {
    let cfg = write(&dir.join("four.toml"), FOUR_CELLS_DIVIDING);
    let out = dir.join("traj");
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(["--steps", "200", "--traj-every", "100", "-q", "--out"])
            .arg(&out),
    );
    std::fs::read(out.join("trajectory.cellsim3d.bin")).unwrap()
}

/// Bytes of a cell record without types.
const CELL: usize = 4 + 3 * 192 * 4;

#[test]
fn convert_refuses_a_time_step_that_is_no_time_and_warns_of_a_damaged_numbering() {
    let dir = temp_dir("convert-dt");
    let traj = dir.join("t.bin");
    let mut b = four_cell_trajectory(&dir);
    std::fs::write(&traj, &b).unwrap();
    for dt in ["NaN", "-1", "inf", "0"] {
        let o = cellsim()
            .arg("convert")
            .arg(&traj)
            .arg(dir.join("o.xyz"))
            .arg(format!("--dt={dt}"))
            .output()
            .unwrap();
        let e = input_error(&o);
        assert!(
            e.contains(&format!("--dt {}", dt.parse::<f64>().unwrap())),
            "{e}"
        );
    }
    assert!(!dir.join("o.xyz").exists());
    // Frame 2 numbered 5, and cell 3's id made cell 0's in frame 1.
    let frame2 = 12 + (12 + 4 * CELL);
    b[frame2 + 4..frame2 + 8].copy_from_slice(&5i32.to_le_bytes());
    let id0 = 24;
    let id3 = 24 + 3 * CELL;
    let first = b[id0..id0 + 4].to_vec();
    b[id3..id3 + 4].copy_from_slice(&first);
    std::fs::write(&traj, &b).unwrap();
    let o = cellsim()
        .arg("convert")
        .arg(&traj)
        .arg(dir.join("o.xyz"))
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("frame 2 is numbered 5") && e.contains("out of sequence"),
        "{e}"
    );
    assert!(e.contains("the same cell id more than once"), "{e}");
}

#[test]
fn ensembles_exit_with_the_status_of_what_went_wrong() {
    let dir = temp_dir("ensemble-status");
    // A write failure: 1.
    let out = dir.join("full");
    let o = with_file_limit(
        8,
        &[
            "ensemble".as_ref(),
            "--preset".as_ref(),
            "demo".as_ref(),
            "--runs".as_ref(),
            "1".as_ref(),
            "--steps".as_ref(),
            "2000".as_ref(),
            "-q".as_ref(),
            "--out".as_ref(),
            out.as_os_str(),
        ],
    );
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("cannot write") && e.contains("File too large"),
        "{e}"
    );
    // A second ensemble into a folder an ensemble is running in: refused at once, 2.
    let out = dir.join("twice");
    let mut first = cellsim()
        .args([
            "ensemble", "--preset", "demo", "--runs", "2", "--steps", "3000000", "-q", "--out",
        ])
        .arg(&out)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for(&mut first, &out.join("run-000/timeseries.csv.partial"));
    let o = cellsim()
        .args([
            "ensemble", "--preset", "demo", "--runs", "2", "--steps", "3000000", "-q", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let e = input_error(&o);
    assert!(e.contains("in use by another cellsim process"), "{e}");
    // ...and so is a job-array task of it, while the task of another replicate may not take
    // one that runs.
    let o = cellsim()
        .args([
            "ensemble",
            "--preset",
            "demo",
            "--runs",
            "2",
            "--steps",
            "3000000",
            "--only-run",
            "1",
            "-q",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(input_error(&o).contains("in use by another cellsim process"));
    signal(first.id(), "KILL");
    let _ = first.wait();
}

#[test]
fn the_file_size_limit_is_a_write_failure_naming_the_file() {
    let dir = temp_dir("fsize");
    let out = dir.join("out");
    let o = with_file_limit(
        64,
        &[
            "run".as_ref(),
            "--steps".as_ref(),
            "3000".as_ref(),
            "--xyz-every".as_ref(),
            "10".as_ref(),
            "--xyz-nodes".as_ref(),
            "-q".as_ref(),
            "--out".as_ref(),
            out.as_os_str(),
        ],
    );
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "killed instead of failing: {e}");
    assert!(
        e.contains("colony.xyz.partial") && e.contains("File too large") && e.contains("ulimit"),
        "{e}"
    );
    assert!(
        !e.contains("cellsim resume"),
        "no checkpoints, no resume: {e}"
    );
    let run = json(&out.join("run.json"));
    assert_eq!(run["ended"], "error");
    assert!(run["message"].as_str().unwrap().contains("File too large"));
}

#[test]
fn a_signal_during_the_setup_of_a_one_step_run_leaves_it_completed() {
    let dir = temp_dir("setup-signal");
    let cfg = fifo(&dir.join("config.toml"));
    let out = dir.join("out");
    let child = cellsim()
        .arg("run")
        .arg(&cfg)
        .args(["--steps", "1", "--checkpoint-every", "1", "-q", "--out"])
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    terminate_then_feed(&child, &cfg, FOUR_CELLS_DIVIDING.as_bytes());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    let run = json(&out.join("run.json"));
    assert_eq!(
        (&run["ended"], &run["steps_done"]),
        (&"completed".into(), &1.into())
    );
}

#[test]
fn a_signal_stops_analyze_and_convert_with_nothing_written() {
    let dir = temp_dir("stop-analysis");
    let input = fifo(&dir.join("fronts.csv"));
    let out = dir.join("analysis");
    let child = cellsim()
        .arg("analyze")
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    terminate_then_feed(&child, &input, rsos_csv(3, 64, 12).as_bytes());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(e.contains("nothing was written"), "{e}");
    assert!(!out.exists());
    // convert, from a trajectory that arrives after the signal.
    let traj = four_cell_trajectory(&dir);
    let input = fifo(&dir.join("t.bin"));
    let child = cellsim()
        .arg("convert")
        .arg(&input)
        .arg(dir.join("t.xyz"))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    terminate_then_feed(&child, &input, &traj);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(!dir.join("t.xyz").exists());
}

#[test]
fn messages_name_the_key_file_or_cause() {
    let dir = temp_dir("messages");
    let traj = four_cell_trajectory(&dir);
    let full_box = "[domain.x]\nboundary = \"wall\"\nlo = -10.0\nhi = 10.0\n\
                    [domain.y]\nboundary = \"wall\"\nlo = -10.0\nhi = 10.0\n";
    let afile = write(&dir.join("afile"), "x");
    let good_csv = write(&dir.join("good.csv"), &rsos_csv(3, 64, 12));
    // Each case: its files, the arguments, the exit status, what the message must say and
    // what it must not.
    struct Case {
        files: Vec<(&'static str, Vec<u8>)>,
        args: Vec<String>,
        status: i32,
        says: Vec<&'static str>,
        not: Vec<&'static str>,
    }
    let d = |p: &str| dir.join(p).display().to_string();
    let case = |files: Vec<(&'static str, Vec<u8>)>,
                args: &[&str],
                status,
                says: &[&'static str],
                not: &[&'static str]| Case {
        files,
        args: args.iter().map(|a| a.to_string()).collect(),
        status,
        says: says.to_vec(),
        not: not.to_vec(),
    };
    let toml = |s: &str| s.as_bytes().to_vec();
    let mut type_flag = traj.clone();
    type_flag[4..8].copy_from_slice(&1i32.to_le_bytes());
    let mut seven = traj.clone();
    seven[4..8].copy_from_slice(&7i32.to_le_bytes());
    // The same frames written with 180 node slots per coordinate instead of 192.
    let slots180 = {
        let mut v = traj[..12].to_vec();
        let mut at = 12;
        while at < traj.len() {
            let n = i32::from_le_bytes(traj[at + 8..at + 12].try_into().unwrap()) as usize;
            v.extend_from_slice(&traj[at..at + 12]);
            at += 12;
            for _ in 0..n {
                v.extend_from_slice(&traj[at..at + 4]);
                for a in 0..3 {
                    let base = at + 4 + a * 192 * 4;
                    v.extend_from_slice(&traj[base..base + 180 * 4]);
                }
                at += CELL;
            }
        }
        v
    };
    let cases = vec![
        case(
            vec![("count.toml", toml(&format!("{full_box}[disorder]\nplacement = \"uniform\"\ncount = 100000\n")))],
            &["config", &d("count.toml")],
            2,
            &["`disorder.count` = 100000"],
            &["disorder.density"],
        ),
        case(
            vec![("grid.toml", toml("[layout]\nkind = \"grid\"\nnx = 100000\nny = 100000\n"))],
            &["config", &d("grid.toml")],
            2,
            &["`layout.nx x layout.ny` = 100000 x 100000 = 10000000000 initial cells"],
            &[],
        ),
        case(vec![], &["run", "-q", "--out", &d("afile")], 2, &["afile: that path is a file"], &["File exists"]),
        case(
            vec![],
            &["analyze", &d("good.csv"), "--out", &d("good.csv")],
            2,
            &["good.csv: that path is a file"],
            &["File exists"],
        ),
        case(
            vec![],
            &["analyze", &d("good.csv"), "--max-empty", "1.5", "--out", &d("a2")],
            2,
            &["--max-empty", "1.5 is not a fraction; expected a number in [0, 1]"],
            &[],
        ),
        case(
            vec![],
            &["study", "demo", "--runs", "1", "--max-empty=-0.1", "--out", &d("s1")],
            2,
            &["--max-empty", "-0.1 is not a fraction"],
            &[],
        ),
        case(
            vec![],
            &["analyze", &d("good.csv"), "--delimiter", "tab", "--out", &d("a1")],
            2,
            &["no tab", "looks comma-separated"],
            &["missing column"],
        ),
        case(
            vec![("flag1.bin", type_flag)],
            &["convert", &d("flag1.bin"), &d("o1.xyz")],
            2,
            &["type flag", "no type: type flag 0"],
            &[],
        ),
        case(
            vec![("flag7.bin", seven)],
            &["convert", &d("flag7.bin"), &d("o2.xyz")],
            2,
            &["type flag", "no type: type flag 0"],
            &[],
        ),
        case(
            vec![("slots.bin", slots180)],
            &["convert", &d("slots.bin"), &d("o3.xyz")],
            2,
            &["180 node slots"],
            &[],
        ),
        case(
            vec![("colony.xyz", b"4\nLattice=\"1 0 0\" Properties=species:S:1\n".to_vec())],
            &["convert", &d("colony.xyz"), &d("o4.csv")],
            2,
            &["is a text file"],
            &["truncated"],
        ),
        case(
            vec![("garbage.ckpt", vec![0xde, 0xad, 0, 0, 0xbe, 0xef, 0, 1, 2, 3, 4, 5, 6, 7])],
            &["convert", &d("garbage.ckpt"), &d("o5.csv")],
            2,
            &["not a cellsim checkpoint"],
            &["truncated"],
        ),
        case(
            vec![("empty.ckpt", Vec::new())],
            &["convert", &d("empty.ckpt"), &d("o6.csv")],
            2,
            &["is empty"],
            &["truncated"],
        ),
        case(
            vec![("bom.json", "\u{feff}{\"core\": {\"trajWriteInt\": 100, \"time_interval\": 1e-4, \"particle_mass\": 0.04, \"Youngs_mod\": 1, \"stiffFactor1\": 1000, \"division_Vol\": 2.9, \"attraction_range\": 0.3, \"repulsion_range\": 0.2, \"gamma_visc\": 0.4}}".as_bytes().to_vec())],
            &["import-cellsim3d", &d("bom.json"), "-o", &d("bom.toml")],
            0,
            &[],
            &["line 1 column 1"],
        ),
        case(
            vec![("notraj.json", b"{\"core\": {}}".to_vec())],
            &["import-cellsim3d", &d("notraj.json")],
            2,
            &["`core.trajWriteInt` = missing"],
            &["= 0:"],
        ),
        case(
            vec![("bigbox.json", b"{\"core\": {\"trajWriteInt\": 100, \"time_interval\": 1e-4, \"particle_mass\": 0.04, \"Youngs_mod\": 1, \"stiffFactor1\": 1000, \"division_Vol\": 2.9, \"attraction_range\": 0.3, \"repulsion_range\": 0.2, \"gamma_visc\": 0.4}, \"boxParams\": {\"line\": 1, \"box_len_x\": 10, \"box_len_y\": 1e308, \"box_len_z\": 1.8}}".to_vec())],
            &["import-cellsim3d", &d("bigbox.json")],
            2,
            &["boxParams.box_len_y"],
            &["18446744073709551615"],
        ),
        case(
            vec![("pins.json", b"{\"core\": {\"trajWriteInt\": 100, \"time_interval\": 1e-4, \"particle_mass\": 0.04, \"Youngs_mod\": 1, \"stiffFactor1\": 1000, \"division_Vol\": 2.9, \"attraction_range\": 0.3, \"repulsion_range\": 0.2, \"gamma_visc\": 0.4}, \"boxParams\": {\"impurity\": 1, \"impurityNum\": 1e30}}".to_vec())],
            &["import-cellsim3d", &d("pins.json")],
            2,
            &["boxParams.impurityNum", "10000000"],
            &["18446744073709551615"],
        ),
        case(
            vec![("seed.json", b"{\"core\": {\"trajWriteInt\": 100, \"time_interval\": 1e-4, \"particle_mass\": 0.04, \"Youngs_mod\": 1, \"stiffFactor1\": 1000, \"division_Vol\": 2.9, \"attraction_range\": 0.3, \"repulsion_range\": 0.2, \"gamma_visc\": 0.4, \"shear_rate\": 0.5}, \"boxParams\": {\"useLEbc\": 0, \"shear_rate\": 0.5}, \"rand_params\": {\"rand_seed\": 1.5}}".to_vec())],
            &["import-cellsim3d", &d("seed.json"), "-o", &d("seed.toml")],
            0,
            &["integer part", "shear_rate = 0.5 is the Lees–Edwards shear rate, unused"],
            &["clock seed", "not a key cellsim knows"],
        ),
        case(
            vec![("long.json", format!("{{\"core\": {{\"trajWriteInt\": \"{}\"}}}}", "x".repeat(1_000_000)).into_bytes())],
            &["import-cellsim3d", &d("long.json")],
            2,
            &["(1000002 characters)"],
            &[],
        ),
        case(
            vec![],
            &["run", "--max-speed", "inf", "-q", "--out", &d("ms")],
            2,
            &["--max-speed inf: must be a finite number"],
            &[],
        ),
        case(
            vec![],
            &["resume", &d("never")],
            2,
            &["not a directory"],
            &["No such file"],
        ),
        case(
            vec![],
            &["ensemble", "--preset", "demo", "--runs", "2", "--emit-slurm", &d("nodir/job.sh"), "-q", "--out", &d("slurm")],
            1,
            &["nodir/job.sh"],
            &[".partial"],
        ),
    ];
    let _ = (&afile, &good_csv);
    for (k, c) in cases.iter().enumerate() {
        for (name, bytes) in &c.files {
            std::fs::write(dir.join(name), bytes).unwrap();
        }
        let o = cellsim().args(&c.args).output().unwrap();
        let e = stderr(&o);
        no_panic(&e);
        assert_eq!(
            o.status.code(),
            Some(c.status),
            "case {k} {:?}: {e}",
            c.args
        );
        for s in &c.says {
            assert!(
                e.contains(s),
                "case {k} {:?} does not say {s:?}: {e}",
                c.args
            );
        }
        for s in &c.not {
            assert!(!e.contains(s), "case {k} {:?} says {s:?}: {e}", c.args);
        }
    }
}

#[test]
fn resume_explains_a_run_without_checkpoints_and_one_before_its_first() {
    let dir = temp_dir("no-checkpoint");
    // Never checkpointed.
    let plain = dir.join("plain");
    run_ok(
        cellsim()
            .args(["run", "--steps", "20", "-q", "--out"])
            .arg(&plain),
    );
    let o = cellsim().arg("resume").arg(&plain).output().unwrap();
    let e = input_error(&o);
    assert!(
        e.contains("wrote no checkpoints") && !e.contains("No such file"),
        "{e}"
    );
    // Stopped before its first checkpoint.
    let early = dir.join("early");
    let mut child = cellsim()
        .args([
            "run",
            "--steps",
            "1000000",
            "--checkpoint-every",
            "900000",
            "-q",
            "--out",
        ])
        .arg(&early)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !early.join("run.json").exists() {
        assert!(t0.elapsed().as_secs() < 120);
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    signal(child.id(), "TERM");
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let o = cellsim().arg("resume").arg(&early).output().unwrap();
    let e = input_error(&o);
    assert!(
        e.contains("before its first checkpoint (every 900000 steps)")
            && !e.contains("was the run started with --checkpoint-every"),
        "{e}"
    );
    // A full disk in a run without checkpoints does not advise a resume.
    let out = dir.join("full");
    let o = with_file_limit(
        16,
        &[
            "run".as_ref(),
            "--steps".as_ref(),
            "2000".as_ref(),
            "--output-every".as_ref(),
            "1".as_ref(),
            "-q".as_ref(),
            "--out".as_ref(),
            out.as_os_str(),
        ],
    );
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("cannot be continued") && !e.contains("cellsim resume"),
        "{e}"
    );
}

#[test]
fn a_changed_option_on_an_existing_ensemble_names_the_key() {
    let dir = temp_dir("ensemble-changed");
    let out = dir.join("e");
    let o = cellsim()
        .args([
            "ensemble",
            "--preset",
            "demo",
            "--runs",
            "1",
            "--steps",
            "100",
            "--emit-slurm",
        ])
        .arg(dir.join("job.sh"))
        .args(["-q", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = cellsim()
        .args([
            "ensemble", "--preset", "demo", "--runs", "1", "--steps", "200", "-q", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let e = input_error(&o);
    assert!(
        e.contains("`run.steps` = 100 in ensemble.toml, 200 in this command"),
        "{e}"
    );
}
