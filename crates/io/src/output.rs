//! Output files: the cell time series (CSV), the final snapshot (CSV of every node) and a
//! top-view picture (PNG), and the two ways cellsim writes a file.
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

/// A cell outline seen from above, for pictures.
#[derive(Clone, Debug, PartialEq)]
pub struct Outline {
    /// Convex hull of the cell's nodes projected on the x–y plane, counter-clockwise.
    pub hull: Vec<[f64; 2]>,
    /// Colour (RGB).
    pub colour: [u8; 3],
}

/// Convex hull (Andrew's monotone chain) of 2-D points.
pub fn convex_hull(points: &mut [[f64; 2]]) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * points.len());
    for &p in points.iter() {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    let lower = hull.len() + 1;
    for &p in points.iter().rev().skip(1) {
        while hull.len() >= lower && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
    hull
}

/// A colour per cell from its id: a spread of hues, bright enough on a dark background.
pub fn cell_colour(id: u64) -> [u8; 3] {
    let h = ((id.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) as f64 / (1u64 << 24) as f64) * 6.0;
    let (s, v) = (0.55, 0.95);
    let i = h.floor() as u32 % 6;
    let f = h - h.floor();
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    let (r, g, b) = match i {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// The colours of cell types in pictures: type 0 red, then orange-yellow, green, violet,
/// cyan, and again (pins are blue).
pub const TYPE_COLOURS: [[u8; 3]; 5] = [
    [225, 60, 50],
    [245, 190, 40],
    [70, 190, 90],
    [170, 90, 220],
    [60, 200, 210],
];

/// The colour of cell type `kind` ([`TYPE_COLOURS`]).
pub fn type_colour(kind: u8) -> [u8; 3] {
    TYPE_COLOURS[usize::from(kind) % TYPE_COLOURS.len()]
}

/// Outlines of every cell of a simulation, coloured by id, or by type ([`type_colour`]) where
/// the colony has cell types beside the default.
pub fn outlines(sim: &Simulation) -> Vec<Outline> {
    let n = sim.nodes();
    (0..n.cells())
        .map(|c| {
            let mut pts: Vec<[f64; 2]> = Nodes::range(c).map(|i| [n.x[i], n.y[i]]).collect();
            Outline {
                hull: convex_hull(&mut pts),
                colour: if n.kinds.is_empty() {
                    cell_colour(sim.ids()[c])
                } else {
                    type_colour(n.kinds[c])
                },
            }
        })
        .collect()
}

/// Outlines of the cells (red) and of the pins (blue) of a simulation: the pictures of an
/// ensemble's replicates, where the pins show the substrate's disorder.
pub fn outlines_with_pins(sim: &Simulation) -> Vec<Outline> {
    let mut out = Vec::new();
    if let Some(pins) = sim.pins() {
        let mut shape: Vec<[f64; 2]> = pins.shape().iter().map(|o| [o[0], o[1]]).collect();
        let hull = convex_hull(&mut shape);
        for c in pins.centres() {
            out.push(Outline {
                hull: hull.iter().map(|h| [c[0] + h[0], c[1] + h[1]]).collect(),
                colour: [70, 110, 230],
            });
        }
    }
    let typed = !sim.kinds().is_empty();
    out.extend(outlines(sim).into_iter().map(|o| Outline {
        colour: if typed { o.colour } else { type_colour(0) },
        ..o
    }));
    out
}

/// Renders outlines seen from above into an RGB image of at most `max_side` pixels a side,
/// framing all outlines with a margin. Returns `(width, height, pixels)`.
pub fn render_top_view(outlines: &[Outline], max_side: u32) -> (u32, u32, Vec<u8>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for o in outlines {
        for p in &o.hull {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if !lo[0].is_finite() {
        lo = [-1.0, -1.0];
        hi = [1.0, 1.0];
    }
    let margin = 0.05 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1.0);
    for k in 0..2 {
        lo[k] -= margin;
        hi[k] += margin;
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let scale = max_side as f64 / span;
    let w = ((hi[0] - lo[0]) * scale).ceil().max(1.0) as u32;
    let h = ((hi[1] - lo[1]) * scale).ceil().max(1.0) as u32;
    let mut img = vec![0u8; (w * h * 3) as usize];
    for px in img.chunks_mut(3) {
        px.copy_from_slice(&[18, 20, 28]);
    }
    let to_px = |p: [f64; 2]| [(p[0] - lo[0]) * scale, (hi[1] - p[1]) * scale];
    for o in outlines {
        let poly: Vec<[f64; 2]> = o.hull.iter().map(|&p| to_px(p)).collect();
        if poly.len() < 3 {
            continue;
        }
        let ymin = poly
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0) as i64;
        let ymax = poly
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(h as f64 - 1.0) as i64;
        let border = [o.colour[0] / 3, o.colour[1] / 3, o.colour[2] / 3];
        for y in ymin..=ymax {
            let yc = y as f64 + 0.5;
            let mut xs: Vec<f64> = Vec::new();
            for k in 0..poly.len() {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                if (a[1] <= yc && b[1] > yc) || (b[1] <= yc && a[1] > yc) {
                    xs.push(a[0] + (yc - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks(2) {
                if pair.len() < 2 {
                    continue;
                }
                let x0 = pair[0].round().max(0.0) as i64;
                let x1 = (pair[1].round() as i64).min(w as i64 - 1);
                for x in x0..=x1 {
                    let edge = x - x0 < 1 || x1 - x < 1;
                    let c = if edge { border } else { o.colour };
                    let idx = ((y as u32 * w + x as u32) * 3) as usize;
                    img[idx..idx + 3].copy_from_slice(&c);
                }
            }
        }
        // Outline strokes so that neighbouring cells stay distinguishable.
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let steps = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize).max(1);
            for s in 0..=steps {
                let t = s as f64 / steps as f64;
                let x = (a[0] + t * (b[0] - a[0])) as i64;
                let y = (a[1] + t * (b[1] - a[1])) as i64;
                if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    let idx = ((y as u32 * w + x as u32) * 3) as usize;
                    img[idx..idx + 3].copy_from_slice(&border);
                }
            }
        }
    }
    (w, h, img)
}

/// Encodes an RGB image as PNG.
pub fn write_png(
    out: impl Write,
    width: u32,
    height: u32,
    rgb: &[u8],
) -> Result<(), png::EncodingError> {
    let mut enc = png::Encoder::new(out, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header()?;
    w.write_image_data(rgb)?;
    w.finish()
}

/// Writes an RGB image as a PNG file at `path` (atomically); a write error keeps its cause (a
/// full disk stays ENOSPC).
pub fn save_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<PathBuf, OutputError> {
    let mut f = AtomicFile::create(path)?;
    write_png(f.writer(), width, height, rgb).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: match e {
            png::EncodingError::IoError(e) => e,
            other => std::io::Error::other(other),
        },
    })?;
    f.finish()
}

/// Writes the top-view picture of a simulation to `path` (atomically).
pub fn save_top_view(sim: &Simulation, path: &Path, max_side: u32) -> Result<PathBuf, OutputError> {
    let (w, h, img) = render_top_view(&outlines(sim), max_side);
    save_png(path, w, h, &img)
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
