//! The names of the files and folders in a run's folder and in an ensemble's.

/// The time series, one row per cell per output step.
pub const TIMESERIES: &str = "timeseries.csv";
/// The extended XYZ file.
pub const XYZ: &str = "colony.xyz";
/// CellSim3D's binary trajectory.
pub const TRAJ: &str = "trajectory.cellsim3d.bin";
/// The collection of VTP frames.
pub const PVD: &str = "colony.pvd";
/// The folder of the VTP frames.
pub const FRAMES: &str = "frames";
/// The folder of the checkpoints.
pub const CHECKPOINTS: &str = "checkpoints";
/// The run's configuration.
pub const CONFIG: &str = "config.toml";
/// The run's record ([`RunRecord`](super::RunRecord)).
pub const RUN_JSON: &str = "run.json";
/// The state of every node at the end.
pub const SNAPSHOT: &str = "snapshot.csv";
/// The picture of the colony at the end.
pub const PICTURE: &str = "colony.png";
/// The state of every node when the run blew up.
pub const BLOWUP_SNAPSHOT: &str = "blowup-snapshot.csv";
/// Every division of a replicate: `step,t,mother,daughter1,daughter2`.
pub const DIVISIONS: &str = "divisions.csv";
/// Every removal of a dying cell, of a run or replicate with apoptosis: `step,t,cell`.
pub const DEATHS: &str = "deaths.csv";
/// The mitotic index of `[counting]`, one row per bin (written when counting is on).
pub const MITOTIC_INDEX: &str = "mitotic_index.csv";
/// The pins of a replicate: `pin,x,y,z`.
pub const PINS: &str = "pins.csv";
/// The master configuration of an ensemble.
pub const MASTER_CONFIG: &str = "ensemble.toml";
/// The cell centres of every replicate of an ensemble, `run,t,x,y`.
pub const CENTRES: &str = "centres.csv";

/// The files a run writes into its folder (each also under a temporary `.partial` name while
/// it is written).
pub const RUN_FILES: &[&str] = &[
    TIMESERIES,
    SNAPSHOT,
    PICTURE,
    CONFIG,
    RUN_JSON,
    XYZ,
    PVD,
    TRAJ,
    BLOWUP_SNAPSHOT,
    DEATHS,
    MITOTIC_INDEX,
];

/// The folders of a run's folder, with the ending of the files it writes there.
pub const RUN_FOLDERS: &[(&str, &str)] = &[(FRAMES, ".vtp"), (CHECKPOINTS, ".ckpt")];

/// Fractions of the run at which a replicate draws its pictures (and node snapshots).
pub const PICTURE_FRACTIONS: [(u64, u64); 4] = [(1, 4), (1, 2), (3, 4), (1, 1)];

/// The picture of a replicate at step `s`.
pub fn picture_name(s: u64) -> String {
    format!("colony-step{s:09}.png")
}

/// The node snapshot of a replicate at step `s`.
pub fn node_snapshot_name(s: u64) -> String {
    format!("nodes-step{s:09}.csv")
}

/// The folder of replicate `k` inside an ensemble's folder.
pub fn replicate_dir(out: &std::path::Path, k: u64) -> std::path::PathBuf {
    out.join(format!("run-{k:03}"))
}
