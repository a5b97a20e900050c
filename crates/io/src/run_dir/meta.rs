//! What a run writes ([`Plan`]) and what its checkpoints record besides the state
//! ([`CheckpointMeta`]), as typed values over the checkpoint's key–value bookkeeping.

use std::path::Path;

use crate::checkpoint::Checkpoint;

/// What a run writes and how often (0: never), kept in every checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Total steps of the run.
    pub steps: u64,
    /// Replicate number written in the time series' `run` column.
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
    /// What a replicate of an ensemble writes besides (none for a single run).
    pub replicate: Option<ReplicatePlan>,
}

/// What a replicate of an ensemble writes: its pins, pictures (and node snapshots) at the
/// start and at [`PICTURE_FRACTIONS`](super::names::PICTURE_FRACTIONS) of the run, its
/// divisions at the end; its checkpoints are removed once it completes, and it writes no
/// final snapshot.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplicatePlan {
    /// The ensemble's master seed.
    pub master_seed: u64,
    /// Also every node's position at the picture times.
    pub node_snapshots: bool,
}

impl Plan {
    /// The plan of a single run of `steps` with the default outputs: the time series only.
    pub fn single(steps: u64, max_speed: f64) -> Plan {
        Plan {
            steps,
            run_id: 0,
            checkpoint_every: 0,
            vtp_every: 0,
            xyz_every: 0,
            xyz_nodes: false,
            traj_every: 0,
            max_speed,
            replicate: None,
        }
    }

    /// The plan of replicate `k` of an ensemble with master seed `master_seed`: `steps` steps,
    /// checkpoints about 20 times per run on output steps of `output_every`.
    pub fn replicate(
        k: u64,
        steps: u64,
        output_every: u64,
        max_speed: f64,
        master_seed: u64,
        node_snapshots: bool,
    ) -> Plan {
        let every = output_every.max(1);
        Plan {
            run_id: k,
            checkpoint_every: every * (steps / every / 20).max(1),
            replicate: Some(ReplicatePlan {
                master_seed,
                node_snapshots,
            }),
            ..Plan::single(steps, max_speed)
        }
    }

    /// The steps at which a replicate draws its pictures (none for a single run).
    pub fn picture_steps(&self) -> Vec<u64> {
        if self.replicate.is_none() {
            return Vec::new();
        }
        super::names::PICTURE_FRACTIONS
            .iter()
            .map(|(a, b)| self.steps * a / b)
            .collect()
    }
}

/// The lengths of a run's appended files when a checkpoint was written.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Lengths {
    /// Bytes of the time series.
    pub timeseries: u64,
    /// Bytes of the extended XYZ file, if the run writes one.
    pub xyz: Option<u64>,
    /// Bytes and frames of the CellSim3D trajectory, if the run writes one.
    pub traj: Option<(u64, i32)>,
}

/// What a run's checkpoint records besides the state.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckpointMeta {
    /// The run's plan (absent in the checkpoints of replicates written by earlier versions).
    pub plan: Option<Plan>,
    /// The run's identity (see [`RunRecord::run_identity`](super::RunRecord::run_identity)).
    pub identity: String,
    /// Seconds of stepping up to the checkpoint.
    pub wall_seconds: f64,
    /// Node-steps up to the checkpoint.
    pub node_steps: u64,
    /// The appended files' lengths.
    pub lengths: Lengths,
}

/// The key of a checkpoint's bookkeeping, and of `run.json`, that names the run it belongs to.
pub const IDENTITY: &str = "run_identity";

impl CheckpointMeta {
    /// Records the bookkeeping in `ck`.
    pub fn write(&self, ck: &mut Checkpoint) {
        if let Some(plan) = &self.plan {
            for (k, v) in [
                ("plan.steps", plan.steps),
                ("plan.run_id", plan.run_id),
                ("plan.checkpoint_every", plan.checkpoint_every),
                ("plan.vtp_every", plan.vtp_every),
                ("plan.xyz_every", plan.xyz_every),
                ("plan.xyz_nodes", u64::from(plan.xyz_nodes)),
                ("plan.traj_every", plan.traj_every),
            ] {
                ck.set_meta(k, v.to_string());
            }
            ck.set_meta("plan.max_speed", format!("{:?}", plan.max_speed));
            if let Some(r) = &plan.replicate {
                ck.set_meta("plan.master_seed", r.master_seed.to_string());
                ck.set_meta(
                    "plan.node_snapshots",
                    u64::from(r.node_snapshots).to_string(),
                );
            }
        }
        ck.set_meta(IDENTITY, self.identity.clone());
        ck.set_meta("wall_seconds", format!("{:?}", self.wall_seconds));
        ck.set_meta("node_steps", self.node_steps.to_string());
        ck.set_meta("len.timeseries", self.lengths.timeseries.to_string());
        if let Some(x) = self.lengths.xyz {
            ck.set_meta("len.xyz", x.to_string());
        }
        if let Some((len, frames)) = self.lengths.traj {
            ck.set_meta("traj.frames", frames.to_string());
            ck.set_meta("len.traj", len.to_string());
        }
    }

    /// Reads the bookkeeping of `ck`, loaded from `path` (named in the errors): the time
    /// series' length is required, and the plan's keys where it has any.
    pub fn read(ck: &Checkpoint, path: &Path) -> Result<CheckpointMeta, String> {
        let get = |k: &str| -> Result<u64, String> {
            ck.meta(k).and_then(|v| v.parse().ok()).ok_or_else(|| {
                format!(
                    "{}: the checkpoint lacks a valid `{k}` entry",
                    path.display()
                )
            })
        };
        let plan = if ck.meta("plan.steps").is_some() {
            let replicate = match ck.meta("plan.master_seed") {
                Some(_) => Some(ReplicatePlan {
                    master_seed: get("plan.master_seed")?,
                    node_snapshots: get("plan.node_snapshots")? != 0,
                }),
                None => None,
            };
            Some(Plan {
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
                replicate,
            })
        } else {
            None
        };
        let len = |k: &str| -> Result<u64, String> {
            ck.meta(k)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| format!("{}: the checkpoint lacks `{k}`", path.display()))
        };
        let xyz = match &plan {
            Some(p) if p.xyz_every > 0 => Some(len("len.xyz")?),
            _ => None,
        };
        let traj = match &plan {
            Some(p) if p.traj_every > 0 => Some((len("len.traj")?, len("traj.frames")? as i32)),
            _ => None,
        };
        Ok(CheckpointMeta {
            identity: ck.meta(IDENTITY).unwrap_or_default().to_owned(),
            wall_seconds: ck
                .meta("wall_seconds")
                .and_then(|v| v.parse().ok())
                .unwrap_or(0.0),
            node_steps: ck
                .meta("node_steps")
                .and_then(|v| v.parse().ok())
                .unwrap_or(0),
            lengths: Lengths {
                timeseries: len("len.timeseries")?,
                xyz,
                traj,
            },
            plan,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cellsim_sim::{Config, Simulation};

    fn checkpoint() -> Checkpoint {
        let mut c = Config::default();
        c.run.steps = 2;
        let mut sim = Simulation::new(c);
        sim.step();
        Checkpoint::of(&sim)
    }

    #[test]
    fn the_bookkeeping_reads_back_as_written() {
        for plan in [
            Plan {
                xyz_every: 5,
                traj_every: 7,
                xyz_nodes: true,
                max_speed: 0.1 + 0.2,
                ..Plan::single(100, 1.0)
            },
            Plan::replicate(3, 1000, 10, 2.5, 42, true),
        ] {
            let meta = CheckpointMeta {
                lengths: Lengths {
                    timeseries: 123,
                    xyz: (plan.xyz_every > 0).then_some(456),
                    traj: (plan.traj_every > 0).then_some((789, 4)),
                },
                plan: Some(plan),
                identity: "abc".into(),
                wall_seconds: 1.5,
                node_steps: 99,
            };
            let mut ck = checkpoint();
            meta.write(&mut ck);
            let back = Checkpoint::decode(&ck.encode(), "memory").unwrap();
            assert_eq!(CheckpointMeta::read(&back, Path::new("m")).unwrap(), meta);
        }
    }

    #[test]
    fn a_checkpoint_without_the_time_series_length_is_refused_by_name() {
        let e = CheckpointMeta::read(&checkpoint(), Path::new("x.ckpt")).unwrap_err();
        assert!(e.contains("x.ckpt") && e.contains("len.timeseries"), "{e}");
    }

    #[test]
    fn a_replicate_checkpoints_about_twenty_times_on_output_steps() {
        let p = Plan::replicate(0, 30_000, 100, 1.0, 1, false);
        assert_eq!(p.checkpoint_every, 1_500);
        assert_eq!(p.picture_steps(), vec![7_500, 15_000, 22_500, 30_000]);
        assert_eq!(
            Plan::replicate(0, 50, 100, 1.0, 1, false).checkpoint_every,
            100
        );
        assert!(Plan::single(10, 1.0).picture_steps().is_empty());
    }
}
