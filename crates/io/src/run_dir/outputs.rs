//! The open outputs of a run: the appended files, the VTP collection and a replicate's
//! pictures, written at their steps.

use std::io::Write;
use std::path::{Path, PathBuf};

use cellsim_sim::Simulation;
use cellsim_sim::frame::Frame;

use super::meta::{Lengths, Plan};
use super::names::{FRAMES, PVD, TIMESERIES, TRAJ, XYZ, node_snapshot_name, picture_name};
use super::{RunError, describe, describe_io};
use crate::cellsim3d_traj::{TrajHeader, TrajWriter, cellsim3d_max_frames};
use crate::output::{
    AppendFile, AtomicFile, OutputError, timeseries_header, write_timeseries_rows,
};
use crate::picture::{outlines_with_pins, render_top_view, save_png};
use crate::tables::write_node_positions;
use crate::vtk::{PvdEntry, VtpOptions, frame_file_name, read_pvd, write_pvd, write_vtp};
use crate::xyz::{XyzContent, write_xyz_frame};

/// The open outputs of a run.
pub(crate) struct Outputs {
    dir: PathBuf,
    pub(crate) ts: AppendFile,
    xyz: Option<AppendFile>,
    traj: Option<TrajWriter<AppendFile>>,
    pvd: Vec<PvdEntry>,
    pictures: Vec<u64>,
}

/// [`AppendFile::reopen`], with its errors as the user reads them.
fn reopen(path: &Path, len: u64) -> Result<AppendFile, RunError> {
    AppendFile::reopen(path, len).map_err(|e| {
        RunError::invalid(match e {
            OutputError::Io { path, source } => {
                format!("cannot reopen {} to resume: {source}", path.display())
            }
            other => other.to_string(),
        })
    })
}

fn traj_header(sim: &Simulation, plan: &Plan) -> TrajHeader {
    TrajHeader {
        cells: i32::try_from(sim.config().run.max_cells.map_or(0, |n| n.get())).unwrap_or(i32::MAX),
        // CellSim3D's per-cell type (0 or 1 for its two types): the type's index here.
        type_flag: i32::from(sim.type_names().len() > 1),
        max_frames: cellsim3d_max_frames(plan.steps, plan.traj_every),
    }
}

impl Outputs {
    /// Creates the outputs of a new run in `dir` and records the initial state.
    pub(crate) fn create(dir: &Path, sim: &Simulation, plan: &Plan) -> Result<Outputs, RunError> {
        let mut ts = AppendFile::create(&dir.join(TIMESERIES))?;
        writeln!(ts, "{}", timeseries_header(sim))
            .map_err(|e| RunError::failed(describe_io(ts.partial_path(), &e)))?;
        let xyz = if plan.xyz_every > 0 {
            Some(AppendFile::create(&dir.join(XYZ))?)
        } else {
            None
        };
        let traj =
            if plan.traj_every > 0 {
                let f = AppendFile::create(&dir.join(TRAJ))?;
                let path = dir.join(TRAJ);
                Some(TrajWriter::new(f, traj_header(sim, plan)).map_err(|e| {
                    RunError::failed(format!("cannot write {}: {e}", path.display()))
                })?)
            } else {
                None
            };
        if plan.vtp_every > 0 {
            super::create_folder(&dir.join(FRAMES))?;
        }
        let mut o = Outputs {
            dir: dir.to_path_buf(),
            ts,
            xyz,
            traj,
            pvd: Vec::new(),
            pictures: plan.picture_steps(),
        };
        if plan.replicate.is_some() {
            o.pictures.insert(0, 0);
        }
        o.record(sim, plan, true).map_err(RunError::failed)?;
        Ok(o)
    }

    /// Reopens the outputs of a run in `dir` at the lengths a checkpoint recorded, removing the
    /// VTP frames written after it.
    pub(crate) fn reopen(
        dir: &Path,
        sim: &Simulation,
        plan: &Plan,
        lengths: &Lengths,
    ) -> Result<Outputs, RunError> {
        let ts = reopen(&dir.join(TIMESERIES), lengths.timeseries)?;
        let xyz = match lengths.xyz {
            Some(len) if plan.xyz_every > 0 => Some(reopen(&dir.join(XYZ), len)?),
            _ => None,
        };
        let traj = match lengths.traj {
            Some((len, frames)) if plan.traj_every > 0 => {
                let f = reopen(&dir.join(TRAJ), len)?;
                Some(TrajWriter::resume(f, 0, traj_header(sim, plan), frames))
            }
            _ => None,
        };
        let mut pvd = Vec::new();
        if plan.vtp_every > 0 {
            let text = std::fs::read_to_string(dir.join(PVD)).unwrap_or_default();
            pvd = read_pvd(&text);
            pvd.retain(|e| e.step <= sim.step_count());
            // Frames after the checkpoint are rewritten; remove the stale ones (frames only:
            // other files in the folder are not the run's).
            if let Ok(rd) = std::fs::read_dir(dir.join(FRAMES)) {
                for e in rd.filter_map(Result::ok) {
                    let file = e.file_name().to_string_lossy().into_owned();
                    let name = format!("{FRAMES}/{file}");
                    if file.ends_with(".vtp") && !pvd.iter().any(|p| p.file == name) {
                        let _ = std::fs::remove_file(e.path());
                    }
                }
            }
        }
        let o = Outputs {
            dir: dir.to_path_buf(),
            ts,
            xyz,
            traj,
            pvd,
            pictures: plan.picture_steps(),
        };
        if plan.vtp_every > 0 {
            o.write_pvd().map_err(RunError::failed)?;
        }
        Ok(o)
    }

    /// Writes what is due at the simulation's step (the time series row always when
    /// `force_ts`).
    pub(crate) fn record(
        &mut self,
        sim: &Simulation,
        plan: &Plan,
        force_ts: bool,
    ) -> Result<(), String> {
        let s = sim.step_count();
        let every = sim.config().run.output_every;
        let last = plan.replicate.is_some() && s == plan.steps;
        if force_ts || last || s.is_multiple_of(every) {
            let p = self.ts.partial_path().to_path_buf();
            write_timeseries_rows(&mut self.ts, plan.run_id, sim)
                .map_err(|e| describe_io(&p, &e))?;
        }
        if self.pictures.contains(&s) {
            let path = self.dir.join(picture_name(s));
            let (w, h, img) = render_top_view(&outlines_with_pins(sim), 900);
            save_png(&path, w, h, &img).map_err(describe)?;
            if plan.replicate.as_ref().is_some_and(|r| r.node_snapshots) {
                let path = self.dir.join(node_snapshot_name(s));
                let mut f = AtomicFile::create(&path).map_err(describe)?;
                write_node_positions(f.writer(), plan.run_id, sim)
                    .map_err(|e| describe_io(&path, &e))?;
                f.finish().map_err(describe)?;
            }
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
            let n = d.nodes();
            let types: Option<Vec<i32>> = (sim.type_names().len() > 1)
                .then(|| (0..n.cells()).map(|c| n.kind(c) as i32).collect());
            t.write_frame(s, d.ids(), types.as_deref(), &n.x, &n.y, &n.z)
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

    /// Syncs every appended file and returns their lengths.
    pub(crate) fn bookmark(&mut self) -> Result<Lengths, String> {
        let timeseries = self.ts.sync().map_err(describe)?;
        let xyz = match self.xyz.as_mut() {
            Some(x) => Some(x.sync().map_err(describe)?),
            None => None,
        };
        let traj = match self.traj.as_mut() {
            Some(t) => {
                let frames = t.frames();
                Some((t.get_mut().sync().map_err(describe)?, frames))
            }
            None => None,
        };
        Ok(Lengths {
            timeseries,
            xyz,
            traj,
        })
    }

    /// Renames the appended files to their final names; returns the files written.
    pub(crate) fn finish(self) -> Result<Vec<PathBuf>, String> {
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

/// Writes `mitotic_index.csv` whole into `dir` from the simulation's counting records (they
/// are part of its state, so a resumed run writes the same file); its path.
pub(super) fn write_mitotic_index_file(dir: &Path, sim: &Simulation) -> Result<PathBuf, String> {
    let path = dir.join(super::names::MITOTIC_INDEX);
    let mut f = AtomicFile::create(&path).map_err(describe)?;
    crate::tables::write_mitotic_index(f.writer(), sim).map_err(|e| describe_io(&path, &e))?;
    f.finish().map_err(describe)
}
