//! `cellsim convert IN OUT`: between CellSim3D binary trajectories, cellsim checkpoints, VTP,
//! extended XYZ and CSV.

use std::borrow::Cow;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use std::sync::atomic::{AtomicBool, Ordering};

use cellsim_io::cellsim3d_traj::{
    RecordLayout, SLOTS, TrajFrame, TrajHeader, TrajReader, TrajWriter, fitting_layouts,
};
use cellsim_io::checkpoint::{Checkpoint, MAGIC};
use cellsim_io::output::AtomicFile;
use cellsim_io::vtk::{PvdEntry, VtpOptions, frame_file_name, write_pvd, write_vtp};
use cellsim_io::xyz::{XyzContent, write_xyz_frame};
use cellsim_mesh::{CellMesh, NODES};
use cellsim_sim::NO_PARENT;
use cellsim_sim::frame::Frame;

use crate::exit::Failure;
use crate::resume::{describe, describe_io};

/// Arguments of `cellsim convert`.
#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// A CellSim3D binary trajectory, or a cellsim checkpoint (`.ckpt`).
    pub input: PathBuf,
    /// The output; its format follows its extension unless `--to` is given: `.pvd` (a VTP
    /// series, frames in a `frames/` folder beside it), `.vtp` (one frame), `.xyz` or `.extxyz`
    /// (extended XYZ), `.csv` (every node), `.bin` or `.traj` (CellSim3D binary trajectory).
    pub output: PathBuf,
    /// Output format: pvd, vtp, xyz, csv or cellsim3d.
    #[arg(long)]
    pub to: Option<String>,
    /// Directory with CellSim3D's mesh files (C180, C180NN, C180_pentahexa): the node numbering
    /// of a trajectory written by CellSim3D. Without it, cellsim's own mesh is used (right for
    /// trajectories written by cellsim).
    #[arg(long, value_name = "DIR")]
    pub cellsim3d_mesh: Option<PathBuf>,
    /// Extended XYZ of every node instead of cell centres.
    #[arg(long)]
    pub nodes: bool,
    /// Time step used to give trajectory frames a time (CellSim3D files store steps only).
    #[arg(long, default_value_t = 1e-4)]
    pub dt: f64,
    /// Replace output files that exist already (without it, an existing file is refused).
    #[arg(long)]
    pub overwrite: bool,
}

/// An input turned into frames.
struct Input {
    frames: Vec<OwnedFrame>,
    header: Option<TrajHeader>,
    raw: Vec<TrajFrame>,
}

struct OwnedFrame {
    step: u64,
    time: f64,
    ids: Vec<u64>,
    parents: Option<Vec<u64>>,
    pos: [Vec<f64>; 3],
    vel: Option<[Vec<f64>; 3]>,
    pressures: Option<Vec<f64>>,
}

impl OwnedFrame {
    fn view(&self) -> Frame<'_> {
        Frame {
            step: self.step,
            time: self.time,
            ids: Cow::Borrowed(&self.ids),
            parents: self.parents.as_deref().map(Cow::Borrowed),
            x: Cow::Borrowed(&self.pos[0]),
            y: Cow::Borrowed(&self.pos[1]),
            z: Cow::Borrowed(&self.pos[2]),
            velocity: self.vel.as_ref().map(|[a, b, c]| {
                [
                    Cow::Borrowed(&a[..]),
                    Cow::Borrowed(&b[..]),
                    Cow::Borrowed(&c[..]),
                ]
            }),
            force: None,
            pressures: self.pressures.as_deref().map(Cow::Borrowed),
            pins: Cow::Owned(Vec::new()),
            bounds: None,
        }
    }
}

/// The first line of `bytes` when they look like text (valid UTF-8 without NUL bytes in the
/// first 4 kB; a binary trajectory's small integers are full of them), for the message that
/// tells a text file from the binary formats `convert` reads.
fn text_start(bytes: &[u8]) -> Option<String> {
    let head = &bytes[..bytes.len().min(4096)];
    if head.contains(&0) {
        return None;
    }
    let text = match std::str::from_utf8(head) {
        Ok(t) => t,
        Err(e) if e.valid_up_to() + 4 > head.len() => {
            std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or("")
        }
        Err(_) => return None,
    };
    let line: String = text.lines().next().unwrap_or("").chars().take(60).collect();
    Some(line)
}

fn read_input(path: &Path, dt: f64) -> Result<Input, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let shown = path.display().to_string();
    const READS: &str = "a CellSim3D binary trajectory or a cellsim checkpoint (.ckpt)";
    if bytes.is_empty() {
        return Err(format!("{shown} is empty; expected {READS}"));
    }
    if bytes.len() >= 16 && &bytes[..16] == MAGIC {
        let ck = Checkpoint::decode(&bytes, &shown).map_err(|e| e.to_string())?;
        let sim = cellsim_io::build::simulation_from_checkpoint(&ck)
            .map_err(|e| format!("{shown}: {e}"))?;
        let n = sim.nodes();
        let frame = OwnedFrame {
            step: sim.step_count(),
            time: sim.time(),
            ids: sim.ids().to_vec(),
            parents: Some(sim.parents().to_vec()),
            pos: [n.x.clone(), n.y.clone(), n.z.clone()],
            vel: Some([n.vx.clone(), n.vy.clone(), n.vz.clone()]),
            pressures: Some(sim.pressures().to_vec()),
        };
        return Ok(Input {
            frames: vec![frame],
            header: None,
            raw: Vec::new(),
        });
    }
    if let Some(line) = text_start(&bytes) {
        return Err(format!(
            "{shown} is a text file (it starts \"{}\"), not {READS}: convert reads those two \
             binary formats (an extended XYZ, VTP or CSV file is one of its outputs)",
            line.escape_debug()
        ));
    }
    let is_ckpt = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ckpt"));
    if is_ckpt {
        return Err(format!(
            "{shown} is not a cellsim checkpoint: it does not start with the checkpoint's magic \
             bytes {:?} (a checkpoint that was cut short or overwritten, or another file named \
             .ckpt)",
            String::from_utf8_lossy(MAGIC)
        ));
    }
    let read = || -> Result<(TrajHeader, Vec<TrajFrame>), cellsim_io::cellsim3d_traj::TrajError> {
        let mut r = TrajReader::new(&bytes[..])?;
        let frames = r.read_all()?;
        Ok((r.header(), frames))
    };
    let (header, raw) = read().map_err(|e| {
        let declared = TrajReader::new(&bytes[..]).ok().map(|r| r.header());
        let fits: Vec<String> = fitting_layouts(&bytes)
            .into_iter()
            .map(|l| l.to_string())
            .collect();
        let hint = match (declared, fits.is_empty()) {
            (Some(h), false) => format!(
                "; the file reads as whole frames with {}, not with the {} its header declares \
                 (type flag {})",
                fits.join(" or with "),
                RecordLayout {
                    types: h.type_flag != 0,
                    slots: SLOTS
                },
                h.type_flag
            ),
            _ => String::new(),
        };
        format!("{shown}: {e}{hint}")
    })?;
    let frames = raw
        .iter()
        .map(|f| {
            let wide = |v: &[f32]| v.iter().map(|&a| f64::from(a)).collect::<Vec<f64>>();
            OwnedFrame {
                step: f.step.max(0) as u64,
                time: f64::from(f.step) * dt,
                ids: f.ids.iter().map(|&i| i64::from(i) as u64).collect(),
                parents: None,
                pos: [wide(&f.x), wide(&f.y), wide(&f.z)],
                vel: None,
                pressures: None,
            }
        })
        .collect();
    Ok(Input {
        frames,
        header: Some(header),
        raw,
    })
}

/// Runs `cellsim convert`. A stop (Ctrl-C, SIGTERM) ends it before the next file is written;
/// the files written so far are whole, the collection (`.pvd`) is not written.
pub fn run(args: &ConvertArgs, stop: &AtomicBool) -> Result<(), Failure> {
    if !(args.dt.is_finite() && args.dt > 0.0) {
        return Err(format!(
            "--dt {}: must be a finite number greater than 0 (the time step that gives the \
             trajectory's frames their times; 1e-4 by default)",
            args.dt
        )
        .into());
    }
    let stopped = |done: usize| {
        Failure::interrupted(format!(
            "stopped after {done} of the frames; {} is not complete (run the conversion again)",
            args.output.display()
        ))
    };
    let format = match &args.to {
        Some(f) => f.to_ascii_lowercase(),
        None => match args
            .output
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("pvd") => "pvd".into(),
            Some("vtp") => "vtp".into(),
            Some("xyz" | "extxyz") => "xyz".into(),
            Some("csv") => "csv".into(),
            Some("bin" | "traj") => "cellsim3d".into(),
            other => {
                return Err(format!(
                    "{}: cannot tell the output format from the extension {:?}; use .pvd, .vtp, .xyz, .csv or .bin, or --to pvd|vtp|xyz|csv|cellsim3d",
                    args.output.display(),
                    other.unwrap_or("")
                )
                .into());
            }
        },
    };
    if !["pvd", "vtp", "xyz", "csv", "cellsim3d"].contains(&format.as_str()) {
        return Err(
            format!("--to {format}: unknown format; valid: pvd, vtp, xyz, csv, cellsim3d").into(),
        );
    }
    let mesh = Arc::new(
        cellsim_io::build::read_cellsim3d_mesh(args.cellsim3d_mesh.as_deref())
            .map_err(|e| e.to_string())?,
    );
    let input = read_input(&args.input, args.dt)?;
    if stop.load(Ordering::SeqCst) {
        return Err(stopped(0));
    }
    for w in input_warnings(&input, &mesh, args) {
        eprintln!("warning: {}: {w}", args.input.display());
    }
    let out = &args.output;
    let mut targets = vec![out.clone()];
    if format == "pvd" {
        let dir = out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        targets.extend(
            input
                .frames
                .iter()
                .map(|f| dir.join(frame_file_name(f.step))),
        );
    }
    let existing: Vec<String> = targets
        .iter()
        .filter(|p| p.symlink_metadata().is_ok())
        .map(|p| p.display().to_string())
        .collect();
    if !existing.is_empty() && !args.overwrite {
        return Err(format!(
            "{} exist(s) already{}: choose another output, or add --overwrite to replace",
            existing[..existing.len().min(3)].join(", "),
            if existing.len() > 3 {
                format!(" (and {} more)", existing.len() - 3)
            } else {
                String::new()
            }
        )
        .into());
    }
    let ioerr = |p: &Path| {
        let p = p.to_path_buf();
        move |e: std::io::Error| Failure::failed(describe_io(&p, &e))
    };
    let atomic = |p: &Path| AtomicFile::create(p).map_err(|e| Failure::failed(describe(e)));
    let finish = |a: AtomicFile| a.finish().map_err(|e| Failure::failed(describe(e)));
    let traj_err = |e: cellsim_io::cellsim3d_traj::TrajError| {
        Failure::failed(format!("cannot write {}: {e}", out.display()))
    };
    match format.as_str() {
        "vtp" => {
            let [f] = &input.frames[..] else {
                return Err(format!(
                    "{} holds {} frames; a .vtp file holds one: convert to a .pvd series instead",
                    args.input.display(),
                    input.frames.len()
                )
                .into());
            };
            let mut a = atomic(out)?;
            write_vtp(a.writer(), &f.view(), &mesh, &VtpOptions::default()).map_err(ioerr(out))?;
            finish(a)?;
        }
        "pvd" => {
            let dir = out
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            std::fs::create_dir_all(dir.join("frames")).map_err(|e| {
                Failure::failed(format!(
                    "cannot create {}: {e}",
                    dir.join("frames").display()
                ))
            })?;
            let mut entries = Vec::new();
            for (done, f) in input.frames.iter().enumerate() {
                if stop.load(Ordering::SeqCst) {
                    return Err(stopped(done));
                }
                let name = frame_file_name(f.step);
                let p = dir.join(&name);
                let mut a = atomic(&p)?;
                write_vtp(a.writer(), &f.view(), &mesh, &VtpOptions::default())
                    .map_err(ioerr(&p))?;
                finish(a)?;
                entries.push(PvdEntry {
                    time: f.time,
                    step: f.step,
                    file: name,
                });
            }
            let mut a = atomic(out)?;
            write_pvd(a.writer(), &entries).map_err(ioerr(out))?;
            finish(a)?;
        }
        "xyz" => {
            let mut a = atomic(out)?;
            let content = if args.nodes {
                XyzContent::Nodes
            } else {
                XyzContent::Centres
            };
            for (done, f) in input.frames.iter().enumerate() {
                if stop.load(Ordering::SeqCst) {
                    return Err(stopped(done));
                }
                write_xyz_frame(a.writer(), &f.view(), &mesh, content).map_err(ioerr(out))?;
            }
            finish(a)?;
        }
        "csv" => {
            let mut a = atomic(out)?;
            let w = a.writer();
            writeln!(w, "step,t,cell,parent,node,x,y,z").map_err(ioerr(out))?;
            for (done, f) in input.frames.iter().enumerate() {
                if stop.load(Ordering::SeqCst) {
                    return Err(stopped(done));
                }
                for (c, &id) in f.ids.iter().enumerate() {
                    let parent = match &f.parents {
                        Some(p) if p[c] != NO_PARENT => p[c].to_string(),
                        _ => String::new(),
                    };
                    for i in 0..cellsim_mesh_nodes() {
                        let k = c * cellsim_mesh_nodes() + i;
                        writeln!(
                            w,
                            "{},{},{id},{parent},{i},{},{},{}",
                            f.step, f.time, f.pos[0][k], f.pos[1][k], f.pos[2][k]
                        )
                        .map_err(ioerr(out))?;
                    }
                }
            }
            finish(a)?;
        }
        _ => {
            let header = input.header.unwrap_or(TrajHeader {
                cells: 0,
                type_flag: 0,
                max_frames: input.frames.len() as i32,
            });
            let mut tw =
                TrajWriter::new(std::io::Cursor::new(Vec::new()), header).map_err(traj_err)?;
            if input.raw.is_empty() {
                for f in &input.frames {
                    tw.write_frame(f.step, &f.ids, None, &f.pos[0], &f.pos[1], &f.pos[2])
                        .map_err(traj_err)?;
                }
            } else {
                for f in &input.raw {
                    tw.write_frame_raw(f).map_err(traj_err)?;
                }
            }
            let bytes = tw.finish().map_err(traj_err)?.into_inner();
            if stop.load(Ordering::SeqCst) {
                return Err(stopped(0));
            }
            crate::resume::write_whole(out, &bytes)?;
        }
    }
    eprintln!(
        "converted {} frame(s) of {} to {} ({format})",
        input.frames.len(),
        args.input.display(),
        out.display()
    );
    Ok(())
}

/// Coordinates beyond this magnitude are reported as absurd: CellSim3D's and cellsim's boxes are
/// at most a few thousand wide.
const ABSURD_COORDINATE: f64 = 1e6;

/// A bond counts as misfit when it is longer than this many rest lengths, or shorter than its
/// inverse: cells in a trajectory deform by tens of per cent, never by such factors, while a
/// wrong node numbering joins nodes a cell's diameter apart.
const MISFIT_STRETCH: f64 = 2.5;

/// Misfit bonds in the first frame above this fraction mean the numbering is not the mesh's.
const MISFIT_FRACTION: f64 = 0.2;

/// What is suspicious in a trajectory: coordinates that are not finite or absurdly large, and a
/// node numbering that does not fit the mesh the frames are drawn with (the bond lengths of the
/// first frame with cells against the mesh's rest lengths). Checkpoints hold cellsim's own
/// state and are not checked.
fn input_warnings(input: &Input, mesh: &CellMesh, args: &ConvertArgs) -> Vec<String> {
    let mut out = Vec::new();
    if input.header.is_none() {
        return out;
    }
    let (mut nonfinite, mut absurd) = (0usize, 0usize);
    let mut first: Option<(u64, u64)> = None;
    for f in &input.frames {
        for (k, v) in f.pos.iter().flat_map(|a| a.iter().enumerate()) {
            let bad = !v.is_finite();
            if bad {
                nonfinite += 1;
            } else if v.abs() > ABSURD_COORDINATE {
                absurd += 1;
            } else {
                continue;
            }
            first.get_or_insert((f.step, f.ids.get(k / NODES).copied().unwrap_or(0)));
        }
    }
    if let Some((step, id)) = first {
        out.push(format!(
            "{nonfinite} node coordinate(s) are NaN or infinite and {absurd} beyond ±{ABSURD_COORDINATE:e} \
             (the first at step {step}, cell {id}): the file may be corrupt or not a CellSim3D \
             trajectory; they are written out as they are"
        ));
    }
    // CellSim3D numbers the frames 1, 2, 3, ...; another numbering is a file spliced together
    // or damaged.
    let misnumbered: Vec<(usize, i32)> = input
        .raw
        .iter()
        .enumerate()
        .filter(|(k, f)| i64::from(f.frame) != *k as i64 + 1)
        .map(|(k, f)| (k + 1, f.frame))
        .collect();
    if let Some(&(k, number)) = misnumbered.first() {
        out.push(format!(
            "{} of the {} frames are numbered out of sequence (frame {k} is numbered {number}; \
             CellSim3D numbers them 1, 2, 3, ...): the file may be spliced from several runs or \
             damaged; the frames are converted in file order",
            misnumbered.len(),
            input.raw.len()
        ));
    }
    // A cell id twice in one frame: the cells' identities, which the outputs carry, are lost.
    let mut duplicated = 0usize;
    let mut first_duplicate = None;
    for f in &input.frames {
        let mut seen = std::collections::HashSet::with_capacity(f.ids.len());
        if let Some(&id) = f.ids.iter().find(|&&id| !seen.insert(id)) {
            duplicated += 1;
            first_duplicate.get_or_insert((f.step, id));
        }
    }
    if let Some((step, id)) = first_duplicate {
        out.push(format!(
            "{duplicated} frame(s) hold the same cell id more than once (the first at step {step}: \
             cell {id}): the file may be corrupt; the cells are converted as they are, ids and all"
        ));
    }
    if let Some(f) = input.frames.iter().find(|f| !f.ids.is_empty()) {
        let bonds = mesh.topology().bonds();
        let rest = mesh.rest().bond_lengths();
        let (mut misfit, mut total) = (0usize, 0usize);
        for c in 0..f.ids.len() {
            for (b, r) in bonds.iter().zip(rest) {
                let (i, j) = (c * NODES + b[0] as usize, c * NODES + b[1] as usize);
                let d = ((f.pos[0][i] - f.pos[0][j]).powi(2)
                    + (f.pos[1][i] - f.pos[1][j]).powi(2)
                    + (f.pos[2][i] - f.pos[2][j]).powi(2))
                .sqrt();
                if d.is_finite() {
                    total += 1;
                    if d > MISFIT_STRETCH * r || d * MISFIT_STRETCH < *r {
                        misfit += 1;
                    }
                }
            }
        }
        if total > 0 && misfit as f64 > MISFIT_FRACTION * total as f64 {
            let hint = match &args.cellsim3d_mesh {
                None => "cellsim's own mesh; a trajectory written by CellSim3D needs \
                         --cellsim3d-mesh DIR with CellSim3D's C180, C180NN and C180_pentahexa"
                    .to_string(),
                Some(d) => format!(
                    "the mesh files in {}; a trajectory written by cellsim needs no \
                     --cellsim3d-mesh",
                    d.display()
                ),
            };
            out.push(format!(
                "{:.0} % of the bonds in the frame at step {} are over {MISFIT_STRETCH} times \
                 their rest length or under 1/{MISFIT_STRETCH} of it: the node numbering does not \
                 fit {hint}; the faces drawn would join unrelated nodes",
                100.0 * misfit as f64 / total as f64,
                f.step
            ));
        }
    }
    out
}

fn cellsim_mesh_nodes() -> usize {
    NODES
}
