//! [`RunDir`]: a run's folder from its start (or continuation) to its end.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use cellsim_sim::runner::likely_blow_up_cause;
use cellsim_sim::{Config, Ended, HookError, Hooks, RunOutcome, Runner, Simulation};

use super::meta::{CheckpointMeta, Plan};
use super::names::{
    BLOWUP_SNAPSHOT, CHECKPOINTS, CONFIG, DEATHS, DIVISIONS, PICTURE, PINS, RUN_JSON, SNAPSHOT,
};
use super::outputs::{Outputs, write_mitotic_index_file};
use super::record::{OutputsRecord, RunRecord};
use super::{ErrorKind, RunError, describe, describe_io, write_whole};
use crate::checkpoint::{self, Checkpoint, fnv1a64};
use crate::output::{AtomicFile, write_snapshot, write_timeseries_rows};
use crate::picture::save_top_view;
use crate::tables::{write_deaths, write_divisions, write_pins};

/// A run's folder while the run is under way: its plan, its open outputs and what its
/// `run.json` and checkpoints record. It is the run's [`Hooks`]: after each step it writes what
/// is due, and it writes the checkpoints.
pub struct RunDir {
    info: Info,
    outputs: Outputs,
}

/// What a run's folder records about the run.
struct Info {
    dir: PathBuf,
    plan: Plan,
    identity: String,
    prior_wall: f64,
    prior_node_steps: u64,
    resumed_from: Option<PathBuf>,
    setup_seconds: f64,
    started_unix: u64,
    started: Instant,
    config_hash: String,
    cells_initial: usize,
}

/// How a run ended, as [`RunDir::finish`] tells it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunEnd {
    /// Every step was done.
    Completed,
    /// Stopped on request with every output complete (a single run; a replicate that stops is
    /// an [`ErrorKind::Interrupted`] error).
    Interrupted,
}

/// A run that completed or stopped on request.
#[derive(Clone, Debug)]
pub struct Finished {
    /// How it ended.
    pub end: RunEnd,
    /// The files it wrote (the appended files, the final snapshot and picture of a single run,
    /// the configuration and `run.json`).
    pub written: Vec<PathBuf>,
    /// Seconds of stepping over every continuation.
    pub wall_seconds: f64,
    /// Node-steps over every continuation.
    pub node_steps: u64,
}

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

fn unix_seconds() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

fn built(e: impl std::fmt::Display) -> RunError {
    RunError::invalid(e.to_string())
}

impl RunDir {
    /// Starts a run of `config` in `dir` (which exists and holds no earlier run's outputs, see
    /// [`claim`](super::claim)): writes `config.toml`, builds the simulation, creates the
    /// outputs and records the initial state, and writes `run.json` as running.
    pub fn start(dir: &Path, config: Config, plan: Plan) -> Result<(RunDir, Simulation), RunError> {
        let setup = Instant::now();
        let toml = config.to_toml();
        let identity = new_identity(&toml, config.run.seed, plan.run_id);
        write_whole(&dir.join(CONFIG), toml.as_bytes())?;
        let sim = crate::build::new_simulation(config).map_err(built)?;
        if plan.replicate.is_some() {
            let path = dir.join(PINS);
            let mut f = AtomicFile::create(&path)?;
            write_pins(f.writer(), &sim).map_err(|e| RunError::failed(describe_io(&path, &e)))?;
            f.finish()?;
        }
        let outputs = Outputs::create(dir, &sim, &plan)?;
        if plan.checkpoint_every > 0 {
            super::create_folder(&dir.join(CHECKPOINTS))?;
        }
        let run = RunDir::new(dir, plan, identity, outputs, None, &sim, setup, (0.0, 0));
        run.info.record(&sim, "running", "", 0.0, 0)?;
        Ok((run, sim))
    }

    /// Continues the run in `dir` from its checkpoint `ck`, loaded from `path`, with the plan
    /// the checkpoint records (or `plan`, a replicate's, which its ensemble gives): cuts the
    /// appended files back to the lengths it recorded and writes `run.json` as running.
    pub fn resume(
        dir: &Path,
        ck: &Checkpoint,
        path: &Path,
        plan: Option<Plan>,
    ) -> Result<(RunDir, Simulation), RunError> {
        let setup = Instant::now();
        let meta = CheckpointMeta::read(ck, path).map_err(RunError::invalid)?;
        let plan = plan.or(meta.plan).ok_or_else(|| {
            RunError::invalid(format!(
                "{}: the checkpoint lacks a valid `plan.steps` entry",
                path.display()
            ))
        })?;
        let sim = crate::build::simulation_from_checkpoint(ck)
            .map_err(|e| RunError::invalid(format!("{}: {e}", path.display())))?;
        let outputs = Outputs::reopen(dir, &sim, &plan, &meta.lengths)?;
        if plan.checkpoint_every > 0 {
            super::create_folder(&dir.join(CHECKPOINTS))?;
        }
        let identity = if meta.identity.is_empty() {
            new_identity(&ck.state.config_toml, sim.config().run.seed, plan.run_id)
        } else {
            meta.identity
        };
        let prior = (meta.wall_seconds, meta.node_steps);
        let run = RunDir::new(
            dir,
            plan,
            identity,
            outputs,
            Some(path.to_path_buf()),
            &sim,
            setup,
            prior,
        );
        run.info.record(&sim, "running", "", prior.0, prior.1)?;
        Ok((run, sim))
    }

    #[allow(clippy::too_many_arguments)]
    fn new(
        dir: &Path,
        plan: Plan,
        identity: String,
        outputs: Outputs,
        resumed_from: Option<PathBuf>,
        sim: &Simulation,
        setup: Instant,
        (prior_wall, prior_node_steps): (f64, u64),
    ) -> RunDir {
        let toml = sim.config().to_toml();
        let info = Info {
            dir: dir.to_path_buf(),
            plan,
            identity,
            prior_wall,
            prior_node_steps,
            resumed_from,
            setup_seconds: setup.elapsed().as_secs_f64(),
            started_unix: unix_seconds(),
            started: Instant::now(),
            config_hash: format!("{:016x}", fnv1a64(toml.as_bytes())),
            cells_initial: sim.config().initial_centres().len(),
        };
        RunDir { info, outputs }
    }

    /// The run's folder.
    pub fn dir(&self) -> &Path {
        &self.info.dir
    }

    /// The run's plan.
    pub fn plan(&self) -> &Plan {
        &self.info.plan
    }

    /// Seconds of stepping before this continuation.
    pub fn prior_wall_seconds(&self) -> f64 {
        self.info.prior_wall
    }

    /// Node-steps before this continuation.
    pub fn prior_node_steps(&self) -> u64 {
        self.info.prior_node_steps
    }

    /// The run loop of the plan: until its last step, stopping on a blow-up beyond its speed
    /// bound, with its checkpoints (and one at the end of a single run), stopping when `stop`
    /// is set.
    pub fn runner<'a>(&self, stop: Option<&'a AtomicBool>) -> Runner<'a> {
        Runner {
            until_step: self.info.plan.steps,
            max_speed: self.info.plan.max_speed,
            check_blow_up: true,
            checkpoint_every: self.info.plan.checkpoint_every,
            checkpoint_at_end: self.info.plan.replicate.is_none(),
            stop,
            prior_node_steps: self.info.prior_node_steps,
        }
    }

    /// Ends the run after the loop returned `outcome`: writes the final outputs (the last time
    /// series row, the snapshot and picture of a single run, a replicate's divisions, the deaths
    /// of a run or replicate with apoptosis), renames
    /// the appended files, and writes `run.json` with how it ended. A blow-up leaves the state
    /// in `blowup-snapshot.csv`; an output that could not be written leaves the appended files
    /// under their `.partial` names, with what to do next in the message.
    pub fn finish(self, sim: &Simulation, outcome: RunOutcome) -> Result<Finished, RunError> {
        let RunDir { info, mut outputs } = self;
        let node_steps = outcome.node_steps;
        let wall = info.wall();
        let failed = |run: &Info, message: String| -> RunError {
            let mut message = run.about(message);
            message.push_str(&run.advice());
            if let Err(e) = run.record(sim, "error", &message, wall, node_steps) {
                if run.plan.replicate.is_some() {
                    message.push_str(&format!("; {}", e.message));
                } else {
                    message.push_str(&format!(
                        " ({} could not be updated either: {})",
                        run.dir.join(RUN_JSON).display(),
                        e.message
                    ));
                }
            }
            RunError::failed(message)
        };
        let (ended, end_error) = match outcome.ended {
            Ended::Completed => ("completed", None),
            Ended::Stopped if info.plan.replicate.is_none() => ("interrupted", None),
            Ended::Stopped => {
                let text = format!(
                    "replicate {} stopped at step {} of {}; run the same command again to \
                     continue it from its last checkpoint",
                    info.plan.run_id,
                    sim.step_count(),
                    info.plan.steps
                );
                (
                    "interrupted",
                    Some(RunError::new(ErrorKind::Interrupted, text)),
                )
            }
            Ended::BlowUp { cell, node, what } => {
                let cause =
                    likely_blow_up_cause(sim, cell).map_or(String::new(), |c| format!("; {c}"));
                let text = format!(
                    "numerical blow-up at step {}: cell {} (index {cell}), node {node}: \
                     {what}{cause}{}",
                    sim.step_count(),
                    sim.ids()[cell],
                    info.blow_up_records(sim)
                );
                (
                    "blow-up",
                    Some(RunError::new(ErrorKind::BlowUp, info.about(text))),
                )
            }
            Ended::Failed(e) => return Err(failed(&info, e.to_string())),
        };
        let finals = |run: &Info, outputs: &mut Outputs| -> Result<Vec<PathBuf>, String> {
            let mut written = Vec::new();
            if end_error.is_some() {
                return Ok(written);
            }
            let every = sim.config().run.output_every;
            if sim.config().apoptosis.enabled {
                let path = run.dir.join(DEATHS);
                let mut f = AtomicFile::create(&path).map_err(describe)?;
                write_deaths(f.writer(), sim).map_err(|e| describe_io(&path, &e))?;
                written.push(f.finish().map_err(describe)?);
            }
            if sim.config().counting.enabled {
                written.push(write_mitotic_index_file(&run.dir, sim)?);
            }
            if run.plan.replicate.is_some() {
                let path = run.dir.join(DIVISIONS);
                let mut f = AtomicFile::create(&path).map_err(describe)?;
                write_divisions(f.writer(), sim).map_err(|e| describe_io(&path, &e))?;
                written.push(f.finish().map_err(describe)?);
                return Ok(written);
            }
            if !sim.step_count().is_multiple_of(every) {
                let p = outputs.ts.partial_path().to_path_buf();
                write_timeseries_rows(&mut outputs.ts, run.plan.run_id, sim)
                    .map_err(|e| describe_io(&p, &e))?;
            }
            let snap_path = run.dir.join(SNAPSHOT);
            let mut snap = AtomicFile::create(&snap_path).map_err(describe)?;
            write_snapshot(snap.writer(), sim).map_err(|e| describe_io(&snap_path, &e))?;
            written.push(snap.finish().map_err(describe)?);
            written.push(save_top_view(sim, &run.dir.join(PICTURE), 900).map_err(describe)?);
            Ok(written)
        };
        let run = info;
        let written = match finals(&run, &mut outputs) {
            Ok(w) => w,
            Err(e) => return Err(failed(&run, e)),
        };
        let mut done = match outputs.finish() {
            Ok(d) => d,
            Err(e) if end_error.is_some() => {
                let mut f = end_error.expect("checked");
                f.message.push_str(&format!("; {e}"));
                return Err(run.ended_with(sim, ended, f, wall, node_steps));
            }
            Err(e) => return Err(failed(&run, e)),
        };
        if let Some(f) = end_error {
            return Err(run.ended_with(sim, ended, f, wall, node_steps));
        }
        done.extend(written);
        if run.plan.replicate.is_none() {
            done.push(run.dir.join(CONFIG));
            done.push(run.dir.join(RUN_JSON));
        }
        run.record(sim, ended, "", wall, node_steps)?;
        if run.plan.replicate.is_some() {
            let _ = std::fs::remove_dir_all(run.dir.join(CHECKPOINTS));
        }
        Ok(Finished {
            end: if ended == "completed" {
                RunEnd::Completed
            } else {
                RunEnd::Interrupted
            },
            written: done,
            wall_seconds: wall,
            node_steps,
        })
    }
}

impl Info {
    fn wall(&self) -> f64 {
        self.prior_wall + self.started.elapsed().as_secs_f64()
    }

    /// The run's record at this point.
    fn record_of(
        &self,
        sim: &Simulation,
        ended: &str,
        message: &str,
        wall: f64,
        node_steps: u64,
    ) -> RunRecord {
        let p = &self.plan;
        RunRecord {
            version: env!("CARGO_PKG_VERSION").to_string(),
            run_identity: self.identity.clone(),
            config: serde_json::to_value(sim.config()).unwrap_or_default(),
            config_hash_fnv1a64: self.config_hash.clone(),
            seed: sim.config().run.seed,
            replicate: p.replicate.as_ref().map(|_| p.run_id),
            master_seed: p.replicate.as_ref().map(|r| r.master_seed),
            steps_requested: p.steps,
            steps_done: sim.step_count(),
            time: sim.time(),
            cells_initial: self.cells_initial,
            cells: sim.cells(),
            pins: sim.pin_centres().len(),
            divisions: sim.events().len(),
            started_unix_seconds: self.started_unix,
            setup_seconds: self.setup_seconds,
            wall_seconds: wall,
            node_steps_per_second: node_steps as f64 / wall.max(1e-9),
            threads: rayon_threads(),
            resumed_from: self.resumed_from.as_ref().map(|p| p.display().to_string()),
            outputs: OutputsRecord {
                timeseries_every: sim.config().run.output_every,
                checkpoint_every: p.checkpoint_every,
                vtp_every: p.vtp_every,
                xyz_every: p.xyz_every,
                xyz_nodes: p.xyz_nodes,
                traj_every: p.traj_every,
                max_speed: p.max_speed,
            },
            ended: ended.to_string(),
            message: message.to_string(),
        }
    }

    fn record(
        &self,
        sim: &Simulation,
        ended: &str,
        message: &str,
        wall: f64,
        node_steps: u64,
    ) -> Result<(), RunError> {
        let r = self.record_of(sim, ended, message, wall, node_steps);
        write_whole(&self.dir.join(RUN_JSON), r.to_json().as_bytes()).map(|_| ())
    }

    /// The clause of a blow-up message that says where the state was saved
    /// (`blowup-snapshot.csv`) and where the last good checkpoint is, if any.
    fn blow_up_records(&self, sim: &Simulation) -> String {
        let mut clause = String::new();
        let snap = self.dir.join(BLOWUP_SNAPSHOT);
        if let Ok(mut f) = AtomicFile::create(&snap)
            && write_snapshot(f.writer(), sim).is_ok()
            && f.finish().is_ok()
        {
            clause.push_str(&format!("; the state is in {}", snap.display()));
        }
        if let Some((step, path)) = checkpoint::list(&self.dir.join(CHECKPOINTS))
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

    /// What to do after an output could not be written.
    fn advice(&self) -> String {
        let out = self.dir.display();
        if self.plan.replicate.is_some() {
            "; run the same command again, once there is room, to continue it from its last \
             checkpoint"
                .to_string()
        } else if self.plan.checkpoint_every > 0 {
            // Nothing is renamed to look complete: the appended outputs stay under their
            // .partial names, and `resume` cuts them back to its newest checkpoint.
            format!(
                "; the outputs stay as .partial files and the checkpoints are kept in {}: make \
                 room, then continue with `cellsim resume {out}`",
                self.dir.join(CHECKPOINTS).display(),
            )
        } else {
            format!(
                "; the outputs stay as .partial files and the run, which wrote no checkpoints \
                 (--checkpoint-every), cannot be continued: make room and run it again with \
                 --overwrite into {out}"
            )
        }
    }

    /// A message about the run, prefixed with the replicate it is about.
    fn about(&self, text: String) -> String {
        match self.plan.replicate {
            Some(_) => format!("replicate {}: {text}", self.plan.run_id),
            None => text,
        }
    }

    /// Records a run that did not complete and gives its error, with what could not be
    /// recorded added to the message.
    fn ended_with(
        &self,
        sim: &Simulation,
        ended: &str,
        mut e: RunError,
        wall: f64,
        node_steps: u64,
    ) -> RunError {
        if let Err(w) = self.record(sim, ended, &e.message, wall, node_steps) {
            e.message.push_str(&format!("; {}", w.message));
        }
        e
    }
}

fn rayon_threads() -> usize {
    cellsim_sim::runner::current_threads()
}

impl Hooks for RunDir {
    fn after_step(&mut self, sim: &Simulation) -> Result<(), HookError> {
        self.outputs
            .record(sim, &self.info.plan, false)
            .map_err(HookError::Output)
    }

    fn checkpoint(&mut self, sim: &Simulation, node_steps: u64) -> Result<(), HookError> {
        let lengths = self.outputs.bookmark().map_err(HookError::Checkpoint)?;
        let mut ck = Checkpoint::of(sim);
        CheckpointMeta {
            plan: Some(self.info.plan.clone()),
            identity: self.info.identity.clone(),
            wall_seconds: self.info.wall(),
            node_steps,
            lengths,
        }
        .write(&mut ck);
        checkpoint::save(&self.info.dir.join(CHECKPOINTS), &ck, 2)
            .map(|_| ())
            .map_err(|e| HookError::Checkpoint(e.to_string()))
    }
}
