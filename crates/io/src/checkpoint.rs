//! Checkpoints: the full [`State`] of a run, enough to continue it bit for bit, in a file.
//!
//! [`Checkpoint::meta`] carries the caller's bookkeeping (for example the lengths of
//! output files at the checkpoint, so that a resumed run writes each frame exactly once).
//!
//! File layout (little-endian): the 16-byte magic `CELLSIM-CKPT-v1\n`, a u64 payload length, the
//! payload, and a u64 FNV-1a checksum of the payload. The payload of a run with apoptosis under
//! way ends with a section of its own ([`APOPTOSIS_TAG`]), which the checkpoints of other runs
//! do not have. A truncated or corrupted file is detected
//! by [`Checkpoint::decode`]; [`load_latest`] then falls back to the previous checkpoint.

use std::io::Write;
use std::path::{Path, PathBuf};

use cellsim_forces::{ForceBuffer, Nodes};
use cellsim_mesh::{NODES, Vec3};

use crate::output::AtomicFile;
use cellsim_sim::counting::CountRecord;
use cellsim_sim::{ApoptosisRecord, DeathEvent, DivisionEvent, Simulation, State};

/// The magic bytes that open a checkpoint.
pub const MAGIC: &[u8; 16] = b"CELLSIM-CKPT-v1\n";

/// The word that opens the optional last section of a payload: apoptosis (whether it started,
/// the indices of the dying cells, the removals as step and id). The ASCII of `APOPTOSI`.
pub const APOPTOSIS_TAG: u64 = u64::from_le_bytes(*b"APOPTOSI");

/// The word that opens the optional section of `[counting]`'s records (step, divisions
/// counted, cells), written after the apoptosis section. The ASCII of `COUNTING`.
pub const COUNTS_TAG: u64 = u64::from_le_bytes(*b"COUNTING");

/// A checkpoint error, naming the file where there is one.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Not a checkpoint, truncated, corrupted or inconsistent.
    #[error("{path}: {message}")]
    Invalid {
        /// The file (or the name given to [`Checkpoint::decode`]).
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// No usable checkpoint in a directory.
    #[error("no usable checkpoint in {dir}{detail}")]
    None {
        /// The directory.
        dir: String,
        /// Why each candidate was rejected.
        detail: String,
    },
    /// The stored configuration does not parse or validate.
    #[error("the configuration stored in the checkpoint is invalid: {0}")]
    Config(String),
}

/// FNV-1a, 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A checkpoint: the full [`State`] of a run and the caller's bookkeeping.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Checkpoint {
    /// The state that continues the run bit for bit.
    pub state: State,
    /// The caller's bookkeeping, as key–value pairs.
    pub meta: Vec<(String, String)>,
}

struct Enc(Vec<u8>);

impl Enc {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.0.extend_from_slice(&x.to_bits().to_le_bytes());
        }
    }
    fn u64s(&mut self, v: &[u64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.u64(x);
        }
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
}

struct Dec<'a> {
    b: &'a [u8],
    at: usize,
}

impl Dec<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.b.len() - self.at < n {
            return Err(format!(
                "the payload ends at byte {} but {n} more bytes were needed",
                self.b.len()
            ));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64, String> {
        let s = self.take(8)?;
        Ok(u64::from_le_bytes(s.try_into().expect("8 bytes")))
    }
    fn len(&mut self, elem: usize) -> Result<usize, String> {
        let n = self.u64()?;
        let left = (self.b.len() - self.at) as u64;
        if n.saturating_mul(elem as u64) > left {
            return Err(format!(
                "an array of {n} elements does not fit the {left} bytes left"
            ));
        }
        Ok(n as usize)
    }
    fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.len(8)?;
        (0..n).map(|_| self.u64().map(f64::from_bits)).collect()
    }
    fn u64s(&mut self) -> Result<Vec<u64>, String> {
        let n = self.len(8)?;
        (0..n).map(|_| self.u64()).collect()
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.len(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| "a text field is not UTF-8".into())
    }
}

impl Checkpoint {
    /// The checkpoint of a simulation's current state, with empty bookkeeping.
    pub fn of(sim: &Simulation) -> Checkpoint {
        Checkpoint {
            state: sim.state(),
            meta: Vec::new(),
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.state.cells()
    }

    /// Steps the checkpointed run had taken.
    pub fn step(&self) -> u64 {
        self.state.step
    }

    /// The simulation this checkpoint continues, with the generated C180 mesh (`source` names
    /// the checkpoint in errors). A run with CellSim3D's mesh: [`crate::build::simulation_from_checkpoint`].
    pub fn restore(&self, source: &str) -> Result<Simulation, CheckpointError> {
        Simulation::restore(&self.state, source).map_err(|e| CheckpointError::Config(e.to_string()))
    }

    /// The value of a [`Checkpoint::meta`] key.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.meta
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Sets a [`Checkpoint::meta`] key.
    pub fn set_meta(&mut self, key: &str, value: impl Into<String>) {
        let value = value.into();
        match self.meta.iter_mut().find(|(k, _)| k == key) {
            Some(e) => e.1 = value,
            None => self.meta.push((key.to_string(), value)),
        }
    }

    /// The file's bytes: magic, length, payload, checksum.
    pub fn encode(&self) -> Vec<u8> {
        let st = &self.state;
        let mut e = Enc(Vec::new());
        e.str(&st.config_toml);
        e.u64(st.step);
        e.u64(st.next_id);
        let n = &st.nodes;
        for v in [&n.x, &n.y, &n.z, &n.vx, &n.vy, &n.vz] {
            e.f64s(v);
        }
        let flat: Vec<f64> = st.centres.iter().flatten().copied().collect();
        e.f64s(&flat);
        e.f64s(&st.pressures);
        e.u64s(&st.ids);
        e.u64s(&st.parents);
        for b in [&st.conservative, &st.dissipative, &st.random] {
            e.f64s(&b.fx);
            e.f64s(&b.fy);
            e.f64s(&b.fz);
        }
        e.u64(st.events.len() as u64);
        for ev in &st.events {
            e.u64(ev.step);
            e.u64(ev.mother);
            e.u64(ev.daughters[0]);
            e.u64(ev.daughters[1]);
            for x in ev.normal {
                e.u64(x.to_bits());
            }
        }
        e.u64(self.meta.len() as u64);
        for (k, v) in &self.meta {
            e.str(k);
            e.str(v);
        }
        if st.dying.contains(&true) || !st.apoptosis.is_empty() {
            e.u64(APOPTOSIS_TAG);
            e.u64(u64::from(st.apoptosis.started));
            let dying: Vec<u64> = (0..st.dying.len() as u64)
                .filter(|&c| st.dying[c as usize])
                .collect();
            e.u64s(&dying);
            e.u64(st.apoptosis.deaths.len() as u64);
            for d in &st.apoptosis.deaths {
                e.u64(d.step);
                e.u64(d.id);
            }
        }
        // `[counting]`'s records, in a section of their own after everything else and only
        // when there are any, so that a checkpoint of a run without counting is laid out as
        // before they existed.
        if !st.counts.is_empty() {
            e.u64(COUNTS_TAG);
            e.u64(st.counts.len() as u64);
            for r in &st.counts {
                e.u64(r.step);
                e.u64(r.divisions);
                e.u64(r.cells);
            }
        }
        let payload = e.0;
        let mut out = Vec::with_capacity(payload.len() + 32);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        out.extend_from_slice(&fnv1a64(&payload).to_le_bytes());
        out
    }

    /// Parses and checks a checkpoint's bytes. `path` names the source in errors.
    pub fn decode(bytes: &[u8], path: &str) -> Result<Checkpoint, CheckpointError> {
        let bad = |message: String| CheckpointError::Invalid {
            path: path.to_string(),
            message,
        };
        if bytes.len() < 16 || &bytes[..16] != MAGIC {
            return Err(bad("not a cellsim checkpoint (wrong magic bytes)".into()));
        }
        if bytes.len() < 24 {
            return Err(bad(format!(
                "truncated: {} bytes, no length field",
                bytes.len()
            )));
        }
        let len = u64::from_le_bytes(bytes[16..24].try_into().expect("8 bytes"));
        let have = (bytes.len() - 24) as u64;
        if have < len.saturating_add(8) {
            return Err(bad(format!(
                "truncated: {} bytes, {} expected",
                bytes.len(),
                len.saturating_add(32)
            )));
        }
        if have > len + 8 {
            return Err(bad(format!(
                "{} bytes of trailing data after the checksum",
                have - len - 8
            )));
        }
        let payload = &bytes[24..24 + len as usize];
        let sum = u64::from_le_bytes(bytes[24 + len as usize..].try_into().expect("8 bytes"));
        if fnv1a64(payload) != sum {
            return Err(bad(
                "corrupted: the checksum does not match the contents".into()
            ));
        }
        Self::decode_payload(payload).map_err(|m| bad(format!("inconsistent contents: {m}")))
    }

    fn decode_payload(payload: &[u8]) -> Result<Checkpoint, String> {
        let mut d = Dec { b: payload, at: 0 };
        let config_toml = d.str()?;
        let step = d.u64()?;
        let next_id = d.u64()?;
        let nodes = Nodes {
            x: d.f64s()?,
            y: d.f64s()?,
            z: d.f64s()?,
            vx: d.f64s()?,
            vy: d.f64s()?,
            vz: d.f64s()?,
        };
        let flat = d.f64s()?;
        let centres: Vec<Vec3> = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let pressures = d.f64s()?;
        let ids = d.u64s()?;
        let parents = d.u64s()?;
        let mut buf = || -> Result<ForceBuffer, String> {
            Ok(ForceBuffer {
                fx: d.f64s()?,
                fy: d.f64s()?,
                fz: d.f64s()?,
            })
        };
        let conservative = buf()?;
        let dissipative = buf()?;
        let random = buf()?;
        // An event is 7 words: step, mother, two daughters, three normal components.
        let n_events = d.len(56)?;
        let mut events = Vec::with_capacity(n_events);
        for _ in 0..n_events {
            events.push(DivisionEvent {
                step: d.u64()?,
                mother: d.u64()?,
                daughters: [d.u64()?, d.u64()?],
                normal: [
                    f64::from_bits(d.u64()?),
                    f64::from_bits(d.u64()?),
                    f64::from_bits(d.u64()?),
                ],
            });
        }
        let n_meta = d.len(16)?;
        let mut meta = Vec::with_capacity(n_meta);
        for _ in 0..n_meta {
            meta.push((d.str()?, d.str()?));
        }
        let cells = ids.len();
        let (mut dying, mut apoptosis) = (Vec::new(), ApoptosisRecord::default());
        let mut counts = Vec::new();
        // The optional sections, each opened by its tag, in the order they are written.
        while d.at < payload.len() {
            match d.u64()? {
                APOPTOSIS_TAG => (dying, apoptosis) = decode_apoptosis(&mut d, cells)?,
                COUNTS_TAG => {
                    // A record is 3 words: step, divisions, cells.
                    let n = d.len(24)?;
                    counts.reserve(n);
                    for _ in 0..n {
                        counts.push(CountRecord {
                            step: d.u64()?,
                            divisions: d.u64()?,
                            cells: d.u64()?,
                        });
                    }
                }
                tag => {
                    return Err(format!(
                        "an unknown section {tag:#018x} after the bookkeeping (the optional \
                         sections open with {APOPTOSIS_TAG:#018x} or {COUNTS_TAG:#018x})"
                    ));
                }
            }
        }
        if d.at != payload.len() {
            return Err(format!("{} unread bytes", payload.len() - d.at));
        }
        let n = cells * NODES;
        let lens_ok = [
            &nodes.x, &nodes.y, &nodes.z, &nodes.vx, &nodes.vy, &nodes.vz,
        ]
        .iter()
        .chain([
            &&conservative.fx,
            &&conservative.fy,
            &&conservative.fz,
            &&dissipative.fx,
            &&dissipative.fy,
            &&dissipative.fz,
            &&random.fx,
            &&random.fy,
            &&random.fz,
        ])
        .all(|v| v.len() == n);
        if !lens_ok || flat.len() != 3 * cells || pressures.len() != cells || parents.len() != cells
        {
            return Err(format!(
                "array lengths do not match {cells} cells of {NODES} nodes"
            ));
        }
        Ok(Checkpoint {
            state: State {
                config_toml,
                step,
                next_id,
                nodes,
                centres,
                pressures,
                ids,
                parents,
                conservative,
                dissipative,
                random,
                events,
                dying,
                apoptosis,
                counts,
            },
            meta,
        })
    }
}

/// The apoptosis section of a payload (after [`APOPTOSIS_TAG`]): the dying flags of the `cells`
/// cells and the record.
fn decode_apoptosis(d: &mut Dec<'_>, cells: usize) -> Result<(Vec<bool>, ApoptosisRecord), String> {
    let started = match d.u64()? {
        0 => false,
        1 => true,
        v => return Err(format!("the apoptosis start flag is {v}, not 0 or 1")),
    };
    let mut dying = vec![false; cells];
    for c in d.u64s()? {
        match dying.get_mut(c as usize) {
            Some(f) if !*f => *f = true,
            _ => {
                return Err(format!(
                    "dying cell {c} is repeated or not among the {cells} cells"
                ));
            }
        }
    }
    if !dying.contains(&true) {
        dying.clear();
    }
    let n = d.len(16)?;
    let mut deaths = Vec::with_capacity(n);
    for _ in 0..n {
        deaths.push(DeathEvent {
            step: d.u64()?,
            id: d.u64()?,
        });
    }
    Ok((dying, ApoptosisRecord { started, deaths }))
}

/// The file name of the checkpoint of `step`.
pub fn file_name(step: u64) -> String {
    format!("checkpoint-{step:012}.ckpt")
}

/// The checkpoints in `dir` (files named by [`file_name`]), newest first.
pub fn list(dir: &Path) -> Result<Vec<(u64, PathBuf)>, CheckpointError> {
    let rd = std::fs::read_dir(dir).map_err(|source| CheckpointError::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let mut v: Vec<(u64, PathBuf)> = rd
        .filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let step = name
                .strip_prefix("checkpoint-")?
                .strip_suffix(".ckpt")?
                .parse()
                .ok()?;
            Some((step, e.path()))
        })
        .collect();
    v.sort_by_key(|e| std::cmp::Reverse(e.0));
    Ok(v)
}

/// Removes the temporary files of checkpoint writes that never finished (a writer killed with
/// SIGKILL mid-write leaves `checkpoint-N.ckpt.PID-M.partial`). Only for a directory no other
/// process writes into (see [`crate::lock::DirLock`]). Returns what was removed.
pub fn remove_stale_temporaries(dir: &Path) -> Vec<PathBuf> {
    AtomicFile::remove_stale(dir, |base| {
        base.strip_prefix("checkpoint-")
            .and_then(|r| r.strip_suffix(".ckpt"))
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    })
}

/// Writes `ckpt` atomically into `dir` (temporary file, fsync, rename, fsync of the directory)
/// and deletes all but the newest `keep` checkpoints (at least 2 are kept, so that a corrupted
/// newest one leaves a good one).
pub fn save(dir: &Path, ckpt: &Checkpoint, keep: usize) -> Result<PathBuf, CheckpointError> {
    let path = dir.join(file_name(ckpt.state.step));
    let ioerr = |e: crate::output::OutputError| match e {
        crate::output::OutputError::Io { path, source } => CheckpointError::Io {
            path: path.display().to_string(),
            source,
        },
        other => CheckpointError::Invalid {
            path: path.display().to_string(),
            message: other.to_string(),
        },
    };
    let mut f = AtomicFile::create(&path).map_err(ioerr)?;
    f.writer()
        .write_all(&ckpt.encode())
        .map_err(|source| CheckpointError::Io {
            path: path.display().to_string(),
            source,
        })?;
    let path = f.finish().map_err(ioerr)?;
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    for (_, old) in list(dir)?.into_iter().skip(keep.max(2)) {
        let _ = std::fs::remove_file(old);
    }
    Ok(path)
}

/// Loads the newest checkpoint of `dir` that is intact. Returns it, its path, and one message
/// per newer checkpoint that was rejected (to show the user).
pub fn load_latest(dir: &Path) -> Result<(Checkpoint, PathBuf, Vec<String>), CheckpointError> {
    let mut rejected = Vec::new();
    for (_, path) in list(dir)? {
        let shown = path.display().to_string();
        let result = std::fs::read(&path)
            .map_err(|source| CheckpointError::Io {
                path: shown.clone(),
                source,
            })
            .and_then(|b| Checkpoint::decode(&b, &shown));
        match result {
            Ok(c) => {
                let rejected = rejected
                    .into_iter()
                    .map(|e: CheckpointError| {
                        format!("{e}; using the previous checkpoint {shown} instead")
                    })
                    .collect();
                return Ok((c, path, rejected));
            }
            Err(e) => rejected.push(e),
        }
    }
    let detail = if rejected.is_empty() {
        " (no checkpoint-*.ckpt files; was the run started with --checkpoint-every?)".to_string()
    } else {
        format!(
            ":\n  {}",
            rejected
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("\n  ")
        )
    };
    Err(CheckpointError::None {
        dir: dir.display().to_string(),
        detail,
    })
}
