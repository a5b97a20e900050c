//! Output files: the cell time series (CSV) and the final snapshot (CSV of every node), and the
//! two ways cellsim writes a file (the pictures are [`crate::picture`]'s).
//!
//! Whole files ([`AtomicFile`]) are written under a temporary name (`NAME.PID-N.partial`, unique
//! to the writer) and renamed to their final name only when complete, so a file with its final
//! name is never half-written, and processes writing the same file at once (the tasks of a job
//! array sharing an ensemble's folder) never write into each other's temporary file. Files a run
//! appends to ([`AppendFile`]: the time series, trajectories) grow under `NAME.partial`, are
//! renamed when the run ends, and can be cut back to the length a checkpoint recorded.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use cellsim_forces::Nodes;

use cellsim_sim::{NO_PARENT, Simulation};

/// An output error, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file could not be created, written or renamed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// An appended file is shorter than the length a checkpoint recorded for it.
    #[error(
        "{path} has {have} bytes but the checkpoint recorded {recorded}: it lost data after the checkpoint was written, so the run cannot continue it"
    )]
    Shorter {
        /// The file.
        path: PathBuf,
        /// Its length.
        have: u64,
        /// The length recorded.
        recorded: u64,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A file written under `NAME.PID-N.partial` and renamed to `NAME` by [`AtomicFile::finish`].
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<File>,
}

/// Temporary files created by this process so far: the `N` of `NAME.PID-N.partial`.
static PARTIALS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

impl AtomicFile {
    /// Creates `path.PID-N.partial`, a name no other writer uses. Errors, here and in the other
    /// methods, name `path`: the file the caller asked for, not its temporary name.
    pub fn create(path: &Path) -> Result<AtomicFile, OutputError> {
        let n = PARTIALS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut partial = path.as_os_str().to_owned();
        partial.push(format!(".{}-{n}.partial", std::process::id()));
        let partial = PathBuf::from(partial);
        let f = File::create_new(&partial).map_err(io_err(path))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            partial,
            out: BufWriter::new(f),
        })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        &mut self.out
    }

    /// The file's final name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes bytes, naming the file on error.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        self.out.write_all(bytes).map_err(io_err(&self.path))
    }

    /// Flushes what was written so far to the temporary file.
    pub fn flush(&mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(io_err(&self.path))
    }

    /// Flushes, syncs and renames the file to its final name.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        self.out.flush().map_err(io_err(&self.path))?;
        self.out.get_ref().sync_all().map_err(io_err(&self.path))?;
        std::fs::rename(&self.partial, &self.path).map_err(io_err(&self.path))?;
        Ok(self.path.clone())
    }

    /// Like [`AtomicFile::finish`], but gives the file its final name only where no file has it
    /// yet (another writer may have been first): `Ok(false)`, and the temporary file removed,
    /// when one exists.
    pub fn finish_new(mut self) -> Result<bool, OutputError> {
        self.out.flush().map_err(io_err(&self.path))?;
        self.out.get_ref().sync_all().map_err(io_err(&self.path))?;
        let linked = match std::fs::hard_link(&self.partial, &self.path) {
            Ok(()) => true,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => false,
            Err(e) => return Err(io_err(&self.path)(e)),
        };
        std::fs::remove_file(&self.partial).map_err(io_err(&self.partial))?;
        Ok(linked)
    }

    /// Whether `name` is the temporary name of an [`AtomicFile`] for the file `base`
    /// (`base.PID-N.partial`), or `base.partial`.
    pub fn is_partial_of(name: &str, base: &str) -> bool {
        name.strip_prefix(base) == Some(".partial") || Self::base_of_temporary(name) == Some(base)
    }

    /// The final name of the file whose [`AtomicFile`] temporary name is `name`
    /// (`base.PID-N.partial`); `None` for any other name.
    pub fn base_of_temporary(name: &str) -> Option<&str> {
        let rest = name.strip_suffix(".partial")?;
        let (rest, n) = rest.rsplit_once('-')?;
        let (base, pid) = rest.rsplit_once('.')?;
        let num = |p: &str| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit());
        (num(n) && num(pid) && !base.is_empty()).then_some(base)
    }

    /// Removes the [`AtomicFile`] temporary files in `dir` whose final name `keep` accepts: the
    /// leftovers of a writer that was killed before it could remove them (SIGKILL, a lost
    /// machine). Only for a directory no other writer uses (one this process has locked,
    /// [`crate::lock::DirLock`]). Returns what was removed.
    pub fn remove_stale(dir: &Path, keep: impl Fn(&str) -> bool) -> Vec<PathBuf> {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return Vec::new();
        };
        let mut removed = Vec::new();
        for e in rd.filter_map(Result::ok) {
            let name = e.file_name();
            let Some(name) = name.to_str() else { continue };
            if Self::base_of_temporary(name).is_some_and(&keep)
                && e.file_type().is_ok_and(|t| t.is_file())
                && std::fs::remove_file(e.path()).is_ok()
            {
                removed.push(e.path());
            }
        }
        removed.sort();
        removed
    }
}

/// A file dropped before [`AtomicFile::finish`] (its writing failed: a full disk, an error
/// elsewhere) is removed, so that it neither takes the space nor looks like output.
impl Drop for AtomicFile {
    fn drop(&mut self) {
        // After finish the temporary name no longer exists, and no other writer uses it.
        let _ = std::fs::remove_file(&self.partial);
    }
}

/// A file appended to under `NAME.partial` and renamed to `NAME` by [`AppendFile::finish`]; a
/// checkpoint records its length ([`AppendFile::sync`]) and [`AppendFile::reopen`] cuts it back
/// to that length, so that a continued run writes every record exactly once.
#[derive(Debug)]
pub struct AppendFile {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<File>,
}

impl AppendFile {
    /// Creates (or truncates) `path.partial`.
    pub fn create(path: &Path) -> Result<AppendFile, OutputError> {
        let partial = Self::partial_of(path);
        let f = File::create(&partial).map_err(io_err(&partial))?;
        Ok(AppendFile {
            path: path.to_path_buf(),
            partial,
            out: BufWriter::new(f),
        })
    }

    /// Reopens `path.partial` (or a finished `path`, which takes the temporary name again) cut
    /// to `len` bytes, positioned at its end; refused when the file is shorter than `len`.
    pub fn reopen(path: &Path, len: u64) -> Result<AppendFile, OutputError> {
        let partial = Self::partial_of(path);
        if !partial.exists() && path.exists() {
            std::fs::rename(path, &partial).map_err(io_err(&partial))?;
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&partial)
            .map_err(io_err(&partial))?;
        let have = f.metadata().map_err(io_err(&partial))?.len();
        if have < len {
            return Err(OutputError::Shorter {
                path: partial,
                have,
                recorded: len,
            });
        }
        f.set_len(len).map_err(io_err(&partial))?;
        f.seek(SeekFrom::End(0)).map_err(io_err(&partial))?;
        Ok(AppendFile {
            path: path.to_path_buf(),
            partial,
            out: BufWriter::new(f),
        })
    }

    /// `path.partial`.
    pub fn partial_of(path: &Path) -> PathBuf {
        let mut p = path.as_os_str().to_owned();
        p.push(".partial");
        PathBuf::from(p)
    }

    /// The temporary name the file has while it is written.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Flushes and syncs; returns the length.
    pub fn sync(&mut self) -> Result<u64, OutputError> {
        self.out.flush().map_err(io_err(&self.partial))?;
        let f = self.out.get_ref();
        f.sync_data().map_err(io_err(&self.partial))?;
        Ok(f.metadata().map_err(io_err(&self.partial))?.len())
    }

    /// Syncs and renames the file to its final name.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        self.sync()?;
        std::fs::rename(&self.partial, &self.path).map_err(io_err(&self.path))?;
        Ok(self.path)
    }
}

impl Write for AppendFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

impl Seek for AppendFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.out.seek(pos)
    }
}

/// Header of the time series.
pub const TIMESERIES_HEADER: &str = "run,t,step,cell,parent,x,y,z,volume,pressure";

/// The header of the time series of `sim`: [`TIMESERIES_HEADER`], and a `type` column where
/// the run has cell types beside the default.
pub fn timeseries_header(sim: &Simulation) -> String {
    if sim.type_names().len() > 1 {
        format!("{TIMESERIES_HEADER},type")
    } else {
        TIMESERIES_HEADER.to_string()
    }
}

/// The name of cell `c`'s type, after a comma, where the run has cell types beside the
/// default (the `type` column of the time series and the snapshot); empty otherwise.
fn type_column(sim: &Simulation, names: &[String], c: usize) -> String {
    if names.len() > 1 {
        format!(
            ",{}",
            names[usize::from(sim.kinds().get(c).copied().unwrap_or(0))]
        )
    } else {
        String::new()
    }
}

/// Appends one row per cell: `run,t,step,cell,parent,x,y,z,volume,pressure` (parent empty for
/// initial cells; x, y, z the centre of mass), and the name of the cell's type where the run
/// has cell types ([`timeseries_header`]).
pub fn write_timeseries_rows(
    out: &mut impl Write,
    run: u64,
    sim: &Simulation,
) -> std::io::Result<()> {
    let shapes = sim.shapes();
    let t = sim.time();
    let step = sim.step_count();
    let d = sim.dynamics();
    let names = sim.type_names();
    for c in 0..d.cells() {
        let p = sim.parents()[c];
        let parent = if p == NO_PARENT {
            String::new()
        } else {
            p.to_string()
        };
        let [x, y, z] = d.centres()[c];
        writeln!(
            out,
            "{run},{t},{step},{},{parent},{x},{y},{z},{},{}{}",
            d.ids()[c],
            shapes[c].volume,
            d.pressures()[c],
            type_column(sim, &names, c)
        )?;
    }
    Ok(())
}

/// Writes the state of every node: `cell,parent,node,x,y,z,vx,vy,vz` with a header, and the
/// cell's type (`type`) where the run has cell types beside the default.
pub fn write_snapshot(out: &mut impl Write, sim: &Simulation) -> std::io::Result<()> {
    let names = sim.type_names();
    let typed = if names.len() > 1 { ",type" } else { "" };
    writeln!(out, "cell,parent,node,x,y,z,vx,vy,vz{typed}")?;
    let n = sim.nodes();
    for c in 0..n.cells() {
        let kind = type_column(sim, &names, c);
        let id = sim.ids()[c];
        let p = sim.parents()[c];
        let parent = if p == NO_PARENT {
            String::new()
        } else {
            p.to_string()
        };
        for (k, i) in Nodes::range(c).enumerate() {
            writeln!(
                out,
                "{id},{parent},{k},{},{},{},{},{},{}{kind}",
                n.x[i], n.y[i], n.z[i], n.vx[i], n.vy[i], n.vz[i]
            )?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::AtomicFile;

    #[test]
    fn writers_of_the_same_file_at_once_never_share_a_temporary_file() {
        let dir = std::env::temp_dir().join(format!("cellsim-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("ensemble.toml");
        let _ = std::fs::remove_file(&path);
        // Two writers open the same file before either finishes, as two tasks of a job array
        // do: each writes its own temporary file, both renames succeed, the file is one whole.
        let mut a = AtomicFile::create(&path).unwrap();
        let mut b = AtomicFile::create(&path).unwrap();
        a.write_all(b"first writer\n").unwrap();
        b.write_all(b"second writer, longer\n").unwrap();
        b.finish().unwrap();
        a.finish().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"first writer\n");
        // finish_new names the file only where none exists yet.
        let mut c = AtomicFile::create(&path).unwrap();
        c.write_all(b"third").unwrap();
        assert!(!c.finish_new().unwrap());
        assert_eq!(std::fs::read(&path).unwrap(), b"first writer\n");
        std::fs::remove_file(&path).unwrap();
        let mut d = AtomicFile::create(&path).unwrap();
        d.write_all(b"fourth").unwrap();
        assert!(d.finish_new().unwrap());
        assert_eq!(std::fs::read(&path).unwrap(), b"fourth");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, ["ensemble.toml"], "no temporary file is left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temporary_names_are_recognised_and_nothing_else() {
        for name in [
            "run.json.partial",
            "run.json.123-0.partial",
            "run.json.9-17.partial",
        ] {
            assert!(AtomicFile::is_partial_of(name, "run.json"), "{name}");
        }
        assert_eq!(
            AtomicFile::base_of_temporary("checkpoint-000000000200.ckpt.4242-7.partial"),
            Some("checkpoint-000000000200.ckpt")
        );
        for name in [
            "run.json.partial",
            "run.json.x-1.partial",
            ".1-2.partial",
            "run.json",
        ] {
            assert_eq!(AtomicFile::base_of_temporary(name), None, "{name}");
        }
        for name in [
            "run.json",
            "run.json.x-1.partial",
            "run.json.1-.partial",
            "run.json.1.partial",
            "run.jsonx.partial",
            "other.json.1-1.partial",
        ] {
            assert!(!AtomicFile::is_partial_of(name, "run.json"), "{name}");
        }
    }
}
