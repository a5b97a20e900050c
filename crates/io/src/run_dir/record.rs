//! `run.json`: what a run is and how far it got, one layout for every run and replicate.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::names::RUN_JSON;

/// The output intervals of a run, as `run.json` records them (0: never).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OutputsRecord {
    /// Steps between rows of the time series.
    pub timeseries_every: u64,
    /// Steps between checkpoints.
    pub checkpoint_every: u64,
    /// Steps between VTP frames.
    pub vtp_every: u64,
    /// Steps between extended XYZ frames.
    pub xyz_every: u64,
    /// Whether the extended XYZ holds every node.
    pub xyz_nodes: bool,
    /// Steps between CellSim3D trajectory frames.
    pub traj_every: u64,
    /// Node speed beyond which the run stops as blown up.
    pub max_speed: f64,
}

/// The contents of `run.json`. Written when a run starts (`ended` is `running`) and again
/// however it ends: `completed`, `interrupted`, `blow-up` or `error` (with `message`). A file
/// of an earlier layout reads with the keys it lacks at their defaults.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunRecord {
    /// The version of cellsim that wrote it.
    pub version: String,
    /// The run's identity, which its checkpoints also carry.
    pub run_identity: String,
    /// The configuration.
    pub config: serde_json::Value,
    /// FNV-1a 64 hash of the configuration's TOML, in hexadecimal.
    pub config_hash_fnv1a64: String,
    /// The run's seed.
    pub seed: u64,
    /// The replicate number within its ensemble (none for a single run).
    pub replicate: Option<u64>,
    /// The ensemble's master seed (none for a single run).
    pub master_seed: Option<u64>,
    /// Steps the run was asked for.
    pub steps_requested: u64,
    /// Steps done.
    pub steps_done: u64,
    /// Simulated time reached.
    pub time: f64,
    /// Cells at the start.
    pub cells_initial: usize,
    /// Cells now.
    pub cells: usize,
    /// Pinned cells of the substrate.
    pub pins: usize,
    /// Divisions so far.
    pub divisions: usize,
    /// When the run (or this continuation of it) started, in seconds since 1970.
    pub started_unix_seconds: u64,
    /// Seconds spent building the simulation before the first step.
    pub setup_seconds: f64,
    /// Seconds of stepping, over every continuation.
    pub wall_seconds: f64,
    /// Node-steps per second of stepping.
    pub node_steps_per_second: f64,
    /// Worker threads of this continuation.
    pub threads: usize,
    /// The checkpoint this continuation started from.
    pub resumed_from: Option<String>,
    /// The output intervals.
    pub outputs: OutputsRecord,
    /// How the run ended, or `running`.
    pub ended: String,
    /// Why it did not complete (empty when it did).
    pub message: String,
}

impl RunRecord {
    /// The record in `dir`, if there is one that parses.
    pub fn read(dir: &Path) -> Option<RunRecord> {
        let text = std::fs::read_to_string(dir.join(RUN_JSON)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// The record as the pretty-printed JSON of `run.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Whether the run completed.
    pub fn completed(&self) -> bool {
        self.ended == "completed"
    }
}
