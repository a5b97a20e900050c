//! The run loop shared by `cellsim run` and `cellsim resume DIR`: outputs at their intervals,
//! checkpoints, blow-up detection and `run.json`.
//!
//! Appended outputs (time series, extended XYZ, CellSim3D trajectory) are written under
//! `NAME.partial` and renamed when the run ends. A checkpoint records their lengths (after
//! syncing them); a resume truncates them to those lengths and deletes the VTP frames after the
//! checkpoint, so every frame is in the outputs exactly once.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use cellsim_io::cellsim3d_traj::{TrajHeader, TrajWriter, cellsim3d_max_frames};
use cellsim_io::checkpoint::{self, Checkpoint, fnv1a64};
use cellsim_io::output::{
    AppendFile, AtomicFile, OutputError, TIMESERIES_HEADER, save_top_view, write_snapshot,
    write_timeseries_rows,
};
use cellsim_io::vtk::{PvdEntry, VtpOptions, frame_file_name, read_pvd, write_pvd, write_vtp};
use cellsim_io::xyz::{XyzContent, write_xyz_frame};
use cellsim_sim::frame::Frame;
use cellsim_sim::{Config, Ended, HookError, Hooks, Runner, Simulation};
use indicatif::{ProgressBar, ProgressStyle};

use crate::exit::{Exit, Failure};

/// Name of the time series.
pub const TIMESERIES: &str = "timeseries.csv";
/// Name of the extended XYZ file.
pub const XYZ: &str = "colony.xyz";
/// Name of the CellSim3D binary trajectory.
pub const TRAJ: &str = "trajectory.cellsim3d.bin";
/// Name of the VTP collection.
pub const PVD: &str = "colony.pvd";
/// Directory of the checkpoints.
pub const CHECKPOINTS: &str = "checkpoints";

/// What a run writes and how often (0: never), kept in every checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Total steps of the run.
    pub steps: u64,
    /// Replicate number of the time series.
    pub run_id: u64,
    /// Steps between checkpoints.
    pub checkpoint_every: u64,
    /// Steps between VTP frames.
    pub vtp_every: u64,
    /// Steps between extended XYZ frames.
    pub xyz_every: u64,
    /// Extended XYZ of nodes rather than centres.
    pub xyz_nodes: bool,
    /// Steps between CellSim3D trajectory frames.
    pub traj_every: u64,
    /// Node speed beyond which the run stops as blown up.
    pub max_speed: f64,
}

impl Plan {
    fn to_meta(&self, ck: &mut Checkpoint) {
        for (k, v) in [
            ("plan.steps", self.steps),
            ("plan.run_id", self.run_id),
            ("plan.checkpoint_every", self.checkpoint_every),
            ("plan.vtp_every", self.vtp_every),
            ("plan.xyz_every", self.xyz_every),
            ("plan.xyz_nodes", u64::from(self.xyz_nodes)),
            ("plan.traj_every", self.traj_every),
        ] {
            ck.set_meta(k, v.to_string());
        }
        ck.set_meta("plan.max_speed", format!("{:?}", self.max_speed));
    }

    fn from_meta(ck: &Checkpoint, path: &Path) -> Result<Plan, String> {
        let get = |k: &str| -> Result<u64, String> {
            ck.meta(k).and_then(|v| v.parse().ok()).ok_or_else(|| {
                format!(
                    "{}: the checkpoint lacks a valid `{k}` entry",
                    path.display()
                )
            })
        };
        Ok(Plan {
            steps: get("plan.steps")?,
            run_id: get("plan.run_id")?,
            checkpoint_every: get("plan.checkpoint_every")?,
            vtp_every: get("plan.vtp_every")?,
            xyz_every: get("plan.xyz_every")?,
            xyz_nodes: get("plan.xyz_nodes")? != 0,
            traj_every: get("plan.traj_every")?,
            max_speed: ck
                .meta("plan.max_speed")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| {
                    format!("{}: the checkpoint lacks `plan.max_speed`", path.display())
                })?,
        })
    }
}

/// A write error as the user reads it: the file, the cause, and what a full disk or the file-size
/// limit means. What to do next (resume or run again) depends on the command and is said there.
pub(crate) fn describe_io(path: &Path, e: &std::io::Error) -> String {
    let hint = match e.raw_os_error() {
        Some(28) => " (the disk is full)",
        Some(27) => " (the file-size limit of this process is reached: `ulimit -f`)",
        _ => "",
    };
    format!("cannot write {}: {e}{hint}", path.display())
}

/// Writes `bytes` to `path` as a whole ([`AtomicFile`]): the file has its name only when
/// complete. An error is a failure while running, naming the file.
pub(crate) fn write_whole(path: &Path, bytes: &[u8]) -> Result<PathBuf, Failure> {
    AtomicFile::create(path)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.finish()))
        .map_err(|e| Failure::failed(describe(e)))
}

/// [`AppendFile::reopen`], with its errors as the user reads them.
pub(crate) fn reopen(path: &Path, len: u64) -> Result<AppendFile, String> {
    AppendFile::reopen(path, len).map_err(|e| match e {
        OutputError::Io { path, source } => {
            format!("cannot reopen {} to resume: {source}", path.display())
        }
        other => other.to_string(),
    })
}

/// An output error as the user reads it: the file, the cause, and what to do about a full disk.
pub(crate) fn describe(e: OutputError) -> String {
    match e {
        OutputError::Io { path, source } => describe_io(&path, &source),
        other => other.to_string(),
    }
}

/// The open outputs of a run.
struct Outputs {
    dir: PathBuf,
    ts: AppendFile,
    xyz: Option<AppendFile>,
    traj: Option<TrajWriter<AppendFile>>,
    pvd: Vec<PvdEntry>,
}

impl Outputs {
    fn record(&mut self, sim: &Simulation, plan: &Plan, force_ts: bool) -> Result<(), String> {
        let s = sim.step_count();
        let every = sim.config().run.output_every;
        if force_ts || s.is_multiple_of(every) {
            let p = self.ts.partial_path().to_path_buf();
            write_timeseries_rows(&mut self.ts, plan.run_id, sim)
                .map_err(|e| describe_io(&p, &e))?;
        }
        let due = |n: u64| n > 0 && s.is_multiple_of(n);
        if !(due(plan.vtp_every) || due(plan.xyz_every) || due(plan.traj_every)) {
            return Ok(());
        }
        let frame = Frame::of(sim);
        if due(plan.vtp_every) {
            let name = frame_file_name(s);
            let path = self.dir.join(&name);
            let mut f = AtomicFile::create(&path).map_err(|e| e.to_string())?;
            write_vtp(f.writer(), &frame, sim.mesh(), &VtpOptions::default())
                .map_err(|e| describe_io(&path, &e))?;
            f.finish().map_err(|e| e.to_string())?;
            self.pvd.retain(|e| e.step < s);
            self.pvd.push(PvdEntry {
                time: sim.time(),
                step: s,
                file: name,
            });
            self.write_pvd()?;
        }
        if due(plan.xyz_every)
            && let Some(x) = self.xyz.as_mut()
        {
            let content = if plan.xyz_nodes {
                XyzContent::Nodes
            } else {
                XyzContent::Centres
            };
            let p = x.partial_path().to_path_buf();
            write_xyz_frame(x, &frame, sim.mesh(), content).map_err(|e| describe_io(&p, &e))?;
        }
        if due(plan.traj_every)
            && let Some(t) = self.traj.as_mut()
        {
            let p = t.get_mut().partial_path().to_path_buf();
            let d = sim.dynamics();
            t.write_frame(s, d.ids(), None, &d.nodes().x, &d.nodes().y, &d.nodes().z)
                .map_err(|e| format!("{}: {e}", p.display()))?;
        }
        Ok(())
    }

    fn write_pvd(&self) -> Result<(), String> {
        let path = self.dir.join(PVD);
        let mut f = AtomicFile::create(&path).map_err(|e| e.to_string())?;
        write_pvd(f.writer(), &self.pvd).map_err(|e| describe_io(&path, &e))?;
        f.finish().map_err(|e| e.to_string())?;
        Ok(())
    }

    /// Syncs every appended file and records its length in `ck`.
    fn bookmark(&mut self, ck: &mut Checkpoint) -> Result<(), String> {
        ck.set_meta(
            "len.timeseries",
            self.ts.sync().map_err(describe)?.to_string(),
        );
        if let Some(x) = self.xyz.as_mut() {
            ck.set_meta("len.xyz", x.sync().map_err(describe)?.to_string());
        }
        if let Some(t) = self.traj.as_mut() {
            ck.set_meta("traj.frames", t.frames().to_string());
            ck.set_meta(
                "len.traj",
                t.get_mut().sync().map_err(describe)?.to_string(),
            );
        }
        Ok(())
    }

    fn finish(self) -> Result<Vec<PathBuf>, String> {
        let mut done = vec![self.ts.finish().map_err(describe)?];
        if let Some(x) = self.xyz {
            done.push(x.finish().map_err(describe)?);
        }
        if let Some(t) = self.traj {
            let f = t.finish().map_err(|e| e.to_string())?;
            done.push(f.finish().map_err(describe)?);
        }
        if !self.pvd.is_empty() {
            done.push(self.dir.join(PVD));
        }
        Ok(done)
    }
}

/// How a run is started.
pub enum Start {
    /// A fresh run of a configuration.
    Fresh(Box<Config>, Plan),
    /// A continuation from a checkpoint (with the path it was loaded from).
    Resume(Box<Checkpoint>, PathBuf),
}

pub(crate) fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(v).unwrap_or_else(|_| v.to_string());
    write_whole(path, text.as_bytes()).map(|_| ())
}

/// Writes the state of a run that blew up to `blowup-snapshot.csv` in `dir`, returning the
/// clause that says where it is and where the last good checkpoint is (if any was written), for
/// the message.
pub(crate) fn blow_up_records(sim: &Simulation, dir: &Path, checkpoints: &Path) -> String {
    let mut clause = String::new();
    let snap = dir.join("blowup-snapshot.csv");
    if let Ok(mut f) = AtomicFile::create(&snap)
        && write_snapshot(f.writer(), sim).is_ok()
        && f.finish().is_ok()
    {
        clause.push_str(&format!("; the state is in {}", snap.display()));
    }
    if let Some((step, path)) = checkpoint::list(checkpoints)
        .ok()
        .and_then(|l| l.into_iter().next())
    {
        clause.push_str(&format!(
            "; the last good checkpoint, at step {step}, is {}",
            path.display()
        ));
    }
    clause
}

/// The key of a checkpoint's meta data, and of `run.json`, that names the run it belongs to.
pub const IDENTITY: &str = "run_identity";

/// A new run's identity: its configuration hash, seed and replicate number, and when and by
/// which process it started, hashed. Two runs never share one, even with the same configuration.
fn new_identity(config_toml: &str, seed: u64, run_id: u64) -> String {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let text = format!(
        "{:016x} {seed} {run_id} {now} {}",
        fnv1a64(config_toml.as_bytes()),
        std::process::id()
    );
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// The identity `run.json` in `dir` records, if any.
pub fn recorded_identity(dir: &Path) -> Option<String> {
    recorded_run(dir)?
        .get(IDENTITY)?
        .as_str()
        .map(str::to_owned)
}

/// How often a progress line is printed where stderr is not a terminal (a batch job's log).
pub const PROGRESS_LINE_SECONDS: f64 = 60.0;

/// Runs (or continues) a simulation into `out`.
pub fn execute(
    out: &Path,
    start: Start,
    quiet: bool,
    stop: Arc<AtomicBool>,
) -> Result<(), Failure> {
    let setup = Instant::now();
    let (mut sim, plan, mut outputs, resumed_from, prior_wall, prior_node_steps, identity) =
        match start {
            Start::Fresh(config, plan) => {
                let identity = new_identity(&config.to_toml(), config.run.seed, plan.run_id);
                write_whole(&out.join("config.toml"), config.to_toml().as_bytes())?;
                let max_cells = config.run.max_cells;
                let sim = cellsim_io::build::new_simulation(*config).map_err(|e| e.to_string())?;
                let failed = |e| Failure::failed(describe(e));
                let mut ts = AppendFile::create(&out.join(TIMESERIES)).map_err(failed)?;
                writeln!(ts, "{TIMESERIES_HEADER}")
                    .map_err(|e| Failure::failed(describe_io(ts.partial_path(), &e)))?;
                let xyz = if plan.xyz_every > 0 {
                    Some(AppendFile::create(&out.join(XYZ)).map_err(failed)?)
                } else {
                    None
                };
                let traj = if plan.traj_every > 0 {
                    let f = AppendFile::create(&out.join(TRAJ)).map_err(failed)?;
                    let header = TrajHeader {
                        cells: i32::try_from(max_cells.map_or(0, |n| n.get())).unwrap_or(i32::MAX),
                        type_flag: 0,
                        max_frames: cellsim3d_max_frames(plan.steps, plan.traj_every),
                    };
                    let path = out.join(TRAJ);
                    Some(TrajWriter::new(f, header).map_err(|e| {
                        Failure::failed(format!("cannot write {}: {e}", path.display()))
                    })?)
                } else {
                    None
                };
                let folder = |name: &str| {
                    let p = out.join(name);
                    std::fs::create_dir_all(&p)
                        .map_err(|e| Failure::failed(format!("cannot create {}: {e}", p.display())))
                };
                if plan.vtp_every > 0 {
                    folder("frames")?;
                }
                if plan.checkpoint_every > 0 {
                    folder(CHECKPOINTS)?;
                }
                let mut o = Outputs {
                    dir: out.to_path_buf(),
                    ts,
                    xyz,
                    traj,
                    pvd: Vec::new(),
                };
                o.record(&sim, &plan, true).map_err(Failure::failed)?;
                (sim, plan, o, None, 0.0, 0u64, identity)
            }
            Start::Resume(ck, path) => {
                let plan = Plan::from_meta(&ck, &path)?;
                let identity = ck.meta(IDENTITY).unwrap_or_default().to_owned();
                let sim = cellsim_io::build::simulation_from_checkpoint(&ck)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                let len = |k: &str| -> Result<u64, String> {
                    ck.meta(k)
                        .and_then(|v| v.parse().ok())
                        .ok_or_else(|| format!("{}: the checkpoint lacks `{k}`", path.display()))
                };
                let ts = reopen(&out.join(TIMESERIES), len("len.timeseries")?)?;
                let xyz = if plan.xyz_every > 0 {
                    Some(reopen(&out.join(XYZ), len("len.xyz")?)?)
                } else {
                    None
                };
                let traj = if plan.traj_every > 0 {
                    let f = reopen(&out.join(TRAJ), len("len.traj")?)?;
                    let header = TrajHeader {
                        cells: (sim.config().run.max_cells.map_or(0, |n| n.get()))
                            .try_into()
                            .unwrap_or(i32::MAX),
                        type_flag: 0,
                        max_frames: cellsim3d_max_frames(plan.steps, plan.traj_every),
                    };
                    let frames = len("traj.frames")? as i32;
                    Some(TrajWriter::resume(f, 0, header, frames))
                } else {
                    None
                };
                let mut pvd = Vec::new();
                if plan.vtp_every > 0 {
                    let text = std::fs::read_to_string(out.join(PVD)).unwrap_or_default();
                    pvd = read_pvd(&text);
                    pvd.retain(|e| e.step <= sim.step_count());
                    // Frames after the checkpoint are rewritten; remove the stale ones (frames
                    // only: other files in the folder are not the run's).
                    if let Ok(rd) = std::fs::read_dir(out.join("frames")) {
                        for e in rd.filter_map(Result::ok) {
                            let file = e.file_name().to_string_lossy().into_owned();
                            let name = format!("frames/{file}");
                            if file.ends_with(".vtp") && !pvd.iter().any(|p| p.file == name) {
                                let _ = std::fs::remove_file(e.path());
                            }
                        }
                    }
                }
                let o = Outputs {
                    dir: out.to_path_buf(),
                    ts,
                    xyz,
                    traj,
                    pvd,
                };
                if plan.vtp_every > 0 {
                    o.write_pvd().map_err(Failure::failed)?;
                }
                let prior_wall = ck
                    .meta("wall_seconds")
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0.0);
                let prior_ns = ck
                    .meta("node_steps")
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0);
                (sim, plan, o, Some(path), prior_wall, prior_ns, identity)
            }
        };

    let setup_seconds = setup.elapsed().as_secs_f64();
    let config_toml = sim.config().to_toml();
    let config_hash = format!("{:016x}", fnv1a64(config_toml.as_bytes()));
    let cells_initial = sim.config().initial_centres().len();
    let started_unix = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let summary = |sim: &Simulation, ended: &str, message: &str, wall: f64, node_steps: u64| {
        serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            IDENTITY: identity,
            "config": serde_json::to_value(sim.config()).unwrap_or_default(),
            "config_hash_fnv1a64": config_hash,
            "seed": sim.config().run.seed,
            "steps_requested": plan.steps,
            "steps_done": sim.step_count(),
            "time": sim.time(),
            "cells_initial": cells_initial,
            "cells": sim.cells(),
            "divisions": sim.events().len(),
            "started_unix_seconds": started_unix,
            "setup_seconds": setup_seconds,
            "wall_seconds": wall,
            "node_steps_per_second": node_steps as f64 / wall.max(1e-9),
            "threads": rayon::current_num_threads(),
            "resumed_from": resumed_from.as_ref().map(|p| p.display().to_string()),
            "outputs": {
                "timeseries_every": sim.config().run.output_every,
                "checkpoint_every": plan.checkpoint_every,
                "vtp_every": plan.vtp_every,
                "xyz_every": plan.xyz_every,
                "xyz_nodes": plan.xyz_nodes,
                "traj_every": plan.traj_every,
                "max_speed": plan.max_speed,
            },
            "ended": ended,
            "message": message,
        })
    };
    let run_path = out.join("run.json");
    write_json(
        &run_path,
        &summary(&sim, "running", "", prior_wall, prior_node_steps),
    )?;

    // Without a terminal (a batch job's log) a plain line every PROGRESS_LINE_SECONDS instead.
    let lines = !quiet && !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let last_line = Instant::now();
    let bar = if quiet || lines {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(plan.steps);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps  {msg}  (ETA {eta})",
            )
            .expect("valid template"),
        );
        b.set_position(sim.step_count());
        b
    };
    let started = Instant::now();
    let mut hooks = CliHooks {
        outputs: &mut outputs,
        plan: &plan,
        identity: &identity,
        checkpoints: out.join(CHECKPOINTS),
        prior_wall,
        prior_node_steps,
        started,
        start_step: sim.step_count(),
        bar: &bar,
        lines,
        last_line,
        last: (Instant::now(), prior_node_steps),
    };
    let runner = Runner {
        until_step: plan.steps,
        max_speed: plan.max_speed,
        check_blow_up: true,
        checkpoint_every: plan.checkpoint_every,
        checkpoint_at_end: true,
        stop: Some(&stop),
        prior_node_steps,
    };
    let outcome = runner.run(&mut sim, &mut hooks);
    drop(hooks);
    let node_steps = outcome.node_steps;
    let mut ended = "completed";
    let mut message = String::new();
    let mut failure: Option<Failure> = None;
    match outcome.ended {
        Ended::Completed => {}
        Ended::Stopped => ended = "interrupted",
        Ended::BlowUp {
            cell: c,
            node,
            what,
        } => {
            let id = sim.ids()[c];
            message = format!(
                "numerical blow-up at step {}: cell {id} (index {c}), node {node}: {what}{}{}",
                sim.step_count(),
                likely_cause(&sim, c),
                blow_up_records(&sim, out, &out.join(CHECKPOINTS))
            );
            ended = "blow-up";
            failure = Some(Failure::new(Exit::BlowUp, message.clone()));
        }
        Ended::Failed(e) => {
            let e = e.to_string();
            ended = "error";
            message = e;
        }
    }
    bar.finish_and_clear();
    let wall = prior_wall + started.elapsed().as_secs_f64();
    // What to do after an output could not be written (a full disk, the file-size limit, a
    // lost mount): nothing is renamed to look complete, the appended outputs stay under their
    // .partial names, and a checkpointed run continues (or only writes its final outputs) with
    // `resume`, which cuts them back to its newest checkpoint.
    let advice = if plan.checkpoint_every > 0 {
        format!(
            "; the outputs stay as .partial files and the checkpoints are kept in {}: make room, \
             then continue with `cellsim resume {}`",
            out.join(CHECKPOINTS).display(),
            out.display()
        )
    } else {
        format!(
            "; the outputs stay as .partial files and the run, which wrote no checkpoints \
             (--checkpoint-every), cannot be continued: make room and run it again with \
             --overwrite into {}",
            out.display()
        )
    };
    let write_failed = |mut message: String, sim: &Simulation| {
        message.push_str(&advice);
        if let Err(e) = write_json(
            &run_path,
            &summary(sim, "error", &message, wall, node_steps),
        ) {
            message.push_str(&format!(
                " ({} could not be updated either: {})",
                run_path.display(),
                e.message
            ));
        }
        Failure::failed(message)
    };
    if ended == "error" {
        drop(outputs);
        return Err(write_failed(message, &sim));
    }
    // The final outputs: the last row of the time series, the snapshot and the picture (each
    // whole or absent), then the appended files under their final names.
    let finish = |mut outputs: Outputs, sim: &Simulation| -> Result<Vec<PathBuf>, String> {
        let every = sim.config().run.output_every;
        let mut written = Vec::new();
        if failure.is_none() {
            if !sim.step_count().is_multiple_of(every) {
                let p = outputs.ts.partial_path().to_path_buf();
                write_timeseries_rows(&mut outputs.ts, plan.run_id, sim)
                    .map_err(|e| describe_io(&p, &e))?;
            }
            let snap_path = out.join("snapshot.csv");
            let mut snap = AtomicFile::create(&snap_path).map_err(describe)?;
            write_snapshot(snap.writer(), sim).map_err(|e| describe_io(&snap_path, &e))?;
            written.push(snap.finish().map_err(describe)?);
            written.push(save_top_view(sim, &out.join("colony.png"), 900).map_err(describe)?);
        }
        let mut done = outputs.finish()?;
        done.append(&mut written);
        Ok(done)
    };
    let mut written = match finish(outputs, &sim) {
        Ok(w) => w,
        Err(e) => return Err(write_failed(e, &sim)),
    };
    written.push(out.join("config.toml"));
    written.push(run_path.clone());
    write_json(&run_path, &summary(&sim, ended, &message, wall, node_steps))?;
    if let Some(f) = failure {
        return Err(f);
    }
    let how = if ended == "interrupted" {
        "interrupted at"
    } else {
        "finished"
    };
    eprintln!(
        "{how} step {} (t = {:.3}): {} cells after {} divisions, {:.1} s, {:.2}M node-steps/s on {} threads",
        sim.step_count(),
        sim.time(),
        sim.cells(),
        sim.events().len(),
        wall,
        node_steps as f64 / wall.max(1e-9) / 1e6,
        rayon::current_num_threads()
    );
    eprintln!("output in {}:", out.display());
    for p in &written {
        eprintln!("  {}", p.display());
    }
    if ended == "interrupted" {
        if plan.checkpoint_every > 0 {
            eprintln!(
                "continue it with `cellsim resume {}` (from its last checkpoint)",
                out.display()
            );
        }
        return Err(Failure::new(Exit::Interrupted, ""));
    }
    Ok(())
}

/// Seconds as h:mm:ss.
fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// What most likely made cell `c` blow up, as a clause to append to the message (or nothing).
fn likely_cause(sim: &Simulation, c: usize) -> String {
    let cfg = sim.config();
    let centres = sim.centres();
    let Some(&here) = centres.get(c) else {
        return String::new();
    };
    if here.iter().any(|v| !v.is_finite()) {
        return "; the cell's centre is not finite: look for a non-finite or extreme parameter \
                (pressures, stiffnesses, the time step) in the configuration"
            .to_string();
    }
    let nearest = centres
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != c)
        .map(|(_, p)| {
            ((p[0] - here[0]).powi(2) + (p[1] - here[1]).powi(2) + (p[2] - here[2]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min);
    if nearest < 0.25 {
        return format!(
            "; likely cause: its centre is {nearest:.3} from another cell's (overlapping cells: \
             check the layout's spacing and origin)"
        );
    }
    let z = &cfg.domain.z;
    if z.boundary == cellsim_sim::config::Boundary::Wall && (here[2] < z.lo || here[2] > z.hi) {
        return format!(
            "; likely cause: its centre z = {:.3} is outside the walls [{}, {}] (check \
             layout.origin)",
            here[2], z.lo, z.hi
        );
    }
    String::new()
}

/// Arguments of `cellsim resume`.
#[derive(clap::Args, Debug)]
pub struct ResumeArgs {
    /// The output directory of a run started with `--checkpoint-every`.
    pub dir: PathBuf,
    /// Worker threads (default: all cores). Results are identical for any value.
    #[arg(long, short = 'j')]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// What `run` and `resume` do at the points of the run loop: the outputs after every step, the
/// checkpoints with the run's identity and timing, the progress bar or lines.
struct CliHooks<'a> {
    outputs: &'a mut Outputs,
    plan: &'a Plan,
    identity: &'a str,
    checkpoints: PathBuf,
    prior_wall: f64,
    prior_node_steps: u64,
    started: Instant,
    start_step: u64,
    bar: &'a ProgressBar,
    lines: bool,
    last_line: Instant,
    last: (Instant, u64),
}

impl Hooks for CliHooks<'_> {
    fn after_step(&mut self, sim: &Simulation) -> Result<(), HookError> {
        self.outputs
            .record(sim, self.plan, false)
            .map_err(HookError::Output)
    }

    fn checkpoint(&mut self, sim: &Simulation, node_steps: u64) -> Result<(), HookError> {
        let mut ck = Checkpoint::of(sim);
        self.plan.to_meta(&mut ck);
        ck.set_meta(IDENTITY, self.identity.to_string());
        let wall = self.prior_wall + self.started.elapsed().as_secs_f64();
        ck.set_meta("wall_seconds", format!("{wall:?}"));
        ck.set_meta("node_steps", node_steps.to_string());
        self.outputs
            .bookmark(&mut ck)
            .and_then(|()| {
                checkpoint::save(&self.checkpoints, &ck, 2)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            })
            .map_err(HookError::Checkpoint)
    }

    fn progress(&mut self, sim: &Simulation, node_steps: u64) {
        let (s, steps) = (sim.step_count(), self.plan.steps);
        if s % 50 != 0 && s != steps {
            return;
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last.0).as_secs_f64();
        if dt > 0.5 || s == steps {
            let rate = (node_steps - self.last.1) as f64 / dt.max(1e-9);
            self.bar.set_message(format!(
                "{} cells, {:.2}M node-steps/s",
                sim.cells(),
                rate / 1e6
            ));
            self.last = (now, node_steps);
        }
        self.bar.set_position(s);
        if self.lines
            && (self.last_line.elapsed().as_secs_f64() >= PROGRESS_LINE_SECONDS || s == steps)
        {
            let elapsed = self.started.elapsed().as_secs_f64();
            let done = (s - self.start_step) as f64;
            let left = elapsed / done.max(1.0) * (steps - s) as f64;
            eprintln!(
                "step {s}/{steps} ({:.1}%), t = {:.3}, {} cells, {:.2}M node-steps/s, {} left",
                100.0 * s as f64 / steps.max(1) as f64,
                sim.time(),
                sim.cells(),
                (node_steps - self.prior_node_steps) as f64 / elapsed.max(1e-9) / 1e6,
                clock(left)
            );
            self.last_line = Instant::now();
        }
    }
}

/// What `run.json` in `dir` records, if it is there and parses.
pub fn recorded_run(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("run.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Why `dir` has no checkpoint to continue from, in words, from what its `run.json` says.
fn no_checkpoint(dir: &Path, ckdir: &Path) -> String {
    let Some(run) = recorded_run(dir) else {
        return format!(
            "{} holds no run to continue (no readable run.json, no checkpoints): give the --out \
             directory of a run started with --checkpoint-every",
            dir.display()
        );
    };
    let every = run["outputs"]["checkpoint_every"].as_u64().unwrap_or(0);
    let (done, ended) = (&run["steps_done"], &run["ended"]);
    if every == 0 {
        return format!(
            "the run in {} (ended {ended} at step {done}) wrote no checkpoints: it was started \
             without --checkpoint-every, so it cannot be continued; run it again with \
             --checkpoint-every N (and --overwrite)",
            dir.display()
        );
    }
    format!(
        "the run in {} stopped at step {done} (ended {ended}) before its first checkpoint (every \
         {every} steps), so {} holds none to continue from; run it again with --overwrite",
        dir.display(),
        ckdir.display()
    )
}

/// Refuses a `config.toml` in `dir` that is not the configuration the checkpoint continues (an
/// edit after the run started would sit beside a run.json and outputs that say otherwise).
fn check_config_unchanged(dir: &Path, ck: &Checkpoint, ck_path: &Path) -> Result<(), String> {
    let path = dir.join("config.toml");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let shown = path.display().to_string();
    let advice = format!(
        "`resume` continues the configuration stored in the checkpoint {}: put {shown} back as \
         it was, or start a new run of the edited file (`cellsim run {shown} --out NEW`)",
        ck_path.display()
    );
    let theirs = Config::from_toml(&text, &shown)
        .map_err(|e| format!("{shown} was changed after the run started: {e}\n{advice}"))?;
    let ours = Config::from_toml(&ck.state.config_toml, &ck_path.display().to_string())
        .map_err(|e| e.to_string())?;
    let changed = ours.differences(&theirs);
    if changed.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{shown} was changed after the run started: {}; {advice}",
        describe_differences(&changed, "the checkpoint", "config.toml")
    ))
}

/// Changed keys as a list for a message: "`run.steps` = 3000 in A, 4000 in B, ...".
pub(crate) fn describe_differences(
    changed: &[(String, String, String)],
    a: &str,
    b: &str,
) -> String {
    let shown: Vec<String> = changed
        .iter()
        .take(6)
        .map(|(k, x, y)| format!("`{k}` = {x} in {a}, {y} in {b}"))
        .collect();
    let more = changed.len().saturating_sub(shown.len());
    if more > 0 {
        format!("{} and {more} more key(s)", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

/// Runs `cellsim resume`.
pub fn resume(args: &ResumeArgs, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    let ckdir = args.dir.join(CHECKPOINTS);
    if !args.dir.is_dir() {
        return Err(format!(
            "{} is not a directory (give the --out directory of the run)",
            args.dir.display()
        )
        .into());
    }
    if checkpoint::list(&ckdir).map_or(true, |l| l.is_empty()) {
        return Err(no_checkpoint(&args.dir, &ckdir).into());
    }
    // Held until the run ends: no other run or resume may write here meanwhile.
    let _lock = crate::out_dir::lock_dir(&args.dir, true)?;
    let (ck, path, rejected) = checkpoint::load_latest(&ckdir).map_err(|e| e.to_string())?;
    for r in &rejected {
        eprintln!("warning: {r}");
    }
    let steps = ck.meta("plan.steps").and_then(|v| v.parse::<u64>().ok());
    let recorded = recorded_identity(&args.dir);
    if ck.meta(IDENTITY).map(str::to_owned) != recorded {
        return Err(format!(
            "{} belongs to another run than {} (run identity {} against {}): the directory \
             holds files of two runs, so resuming could splice them; start the run again with \
             --overwrite, or into a new --out",
            path.display(),
            args.dir.join("run.json").display(),
            ck.meta(IDENTITY).unwrap_or("none"),
            recorded.as_deref().unwrap_or("none")
        )
        .into());
    }
    check_config_unchanged(&args.dir, &ck, &path)?;
    let at_end = steps.is_some_and(|s| ck.state.step >= s);
    let ended = recorded_run(&args.dir).and_then(|r| r["ended"].as_str().map(str::to_owned));
    if at_end && ended.as_deref() == Some("completed") {
        return Err(format!(
            "the run in {} completed (run.json) and its newest checkpoint {} is at step {}, the \
             end of the run: nothing to resume",
            args.dir.display(),
            path.display(),
            ck.state.step
        )
        .into());
    }
    // Temporary files of whole-file writes a killed process left behind (checkpoints,
    // frames, run.json): no live writer has them, since this process holds the lock.
    checkpoint::remove_stale_temporaries(&ckdir);
    AtomicFile::remove_stale(&args.dir.join("frames"), |b| b.ends_with(".vtp"));
    AtomicFile::remove_stale(&args.dir, |b| crate::out_dir::RUN_FILES.contains(&b));
    if !args.quiet {
        if at_end {
            eprintln!(
                "the run reached its last step (checkpoint {}, {} cells) but did not write all \
                 of its final outputs; writing them now",
                path.display(),
                ck.cells()
            );
        } else {
            eprintln!(
                "resuming from {} (step {}, {} cells)",
                path.display(),
                ck.state.step,
                ck.cells()
            );
        }
    }
    execute(
        &args.dir,
        Start::Resume(Box::new(ck), path),
        args.quiet,
        stop,
    )
}
