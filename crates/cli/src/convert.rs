//! `cellsim convert IN OUT`: between CellSim3D binary trajectories, cellsim checkpoints, VTP,
//! extended XYZ and CSV.

use std::borrow::Cow;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use cellsim_io::cellsim3d_traj::{TrajFrame, TrajHeader, TrajReader, TrajWriter};
use cellsim_io::checkpoint::{Checkpoint, MAGIC};
use cellsim_io::output::AtomicFile;
use cellsim_io::vtk::{PvdEntry, VtpOptions, frame_file_name, write_pvd, write_vtp};
use cellsim_io::xyz::{XyzContent, write_xyz_frame};
use cellsim_mesh::{CellMesh, NODES};
use cellsim_sim::NO_PARENT;
use cellsim_sim::frame::Frame;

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

fn read_input(path: &Path, dt: f64) -> Result<Input, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let shown = path.display().to_string();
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
    let mut r = TrajReader::new(&bytes[..]).map_err(|e| format!("{shown}: {e}"))?;
    let raw = r.read_all().map_err(|e| format!("{shown}: {e}"))?;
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
        header: Some(r.header()),
        raw,
    })
}

/// Runs `cellsim convert`.
pub fn run(args: &ConvertArgs) -> Result<(), String> {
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
                ));
            }
        },
    };
    if !["pvd", "vtp", "xyz", "csv", "cellsim3d"].contains(&format.as_str()) {
        return Err(format!(
            "--to {format}: unknown format; valid: pvd, vtp, xyz, csv, cellsim3d"
        ));
    }
    let mesh = Arc::new(
        cellsim_io::build::read_cellsim3d_mesh(args.cellsim3d_mesh.as_deref())
            .map_err(|e| e.to_string())?,
    );
    let input = read_input(&args.input, args.dt)?;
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
        ));
    }
    let ioerr = |p: &Path| {
        let p = p.to_path_buf();
        move |e: std::io::Error| format!("cannot write {}: {e}", p.display())
    };
    let atomic = |p: &Path| AtomicFile::create(p).map_err(|e| e.to_string());
    match format.as_str() {
        "vtp" => {
            let [f] = &input.frames[..] else {
                return Err(format!(
                    "{} holds {} frames; a .vtp file holds one: convert to a .pvd series instead",
                    args.input.display(),
                    input.frames.len()
                ));
            };
            let mut a = atomic(out)?;
            write_vtp(a.writer(), &f.view(), &mesh, &VtpOptions::default()).map_err(ioerr(out))?;
            a.finish().map_err(|e| e.to_string())?;
        }
        "pvd" => {
            let dir = out
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            std::fs::create_dir_all(dir.join("frames"))
                .map_err(|e| format!("cannot create {}: {e}", dir.join("frames").display()))?;
            let mut entries = Vec::new();
            for f in &input.frames {
                let name = frame_file_name(f.step);
                let p = dir.join(&name);
                let mut a = atomic(&p)?;
                write_vtp(a.writer(), &f.view(), &mesh, &VtpOptions::default())
                    .map_err(ioerr(&p))?;
                a.finish().map_err(|e| e.to_string())?;
                entries.push(PvdEntry {
                    time: f.time,
                    step: f.step,
                    file: name,
                });
            }
            let mut a = atomic(out)?;
            write_pvd(a.writer(), &entries).map_err(ioerr(out))?;
            a.finish().map_err(|e| e.to_string())?;
        }
        "xyz" => {
            let mut a = atomic(out)?;
            let content = if args.nodes {
                XyzContent::Nodes
            } else {
                XyzContent::Centres
            };
            for f in &input.frames {
                write_xyz_frame(a.writer(), &f.view(), &mesh, content).map_err(ioerr(out))?;
            }
            a.finish().map_err(|e| e.to_string())?;
        }
        "csv" => {
            let mut a = atomic(out)?;
            let w = a.writer();
            writeln!(w, "step,t,cell,parent,node,x,y,z").map_err(ioerr(out))?;
            for f in &input.frames {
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
            a.finish().map_err(|e| e.to_string())?;
        }
        _ => {
            let header = input.header.unwrap_or(TrajHeader {
                cells: 0,
                type_flag: 0,
                max_frames: input.frames.len() as i32,
            });
            let mut tw = TrajWriter::new(std::io::Cursor::new(Vec::new()), header)
                .map_err(|e| format!("{}: {e}", out.display()))?;
            if input.raw.is_empty() {
                for f in &input.frames {
                    tw.write_frame(f.step, &f.ids, None, &f.pos[0], &f.pos[1], &f.pos[2])
                        .map_err(|e| format!("{}: {e}", out.display()))?;
                }
            } else {
                for f in &input.raw {
                    tw.write_frame_raw(f)
                        .map_err(|e| format!("{}: {e}", out.display()))?;
                }
            }
            let bytes = tw
                .finish()
                .map_err(|e| format!("{}: {e}", out.display()))?
                .into_inner();
            let mut a = atomic(out)?;
            a.write_all(&bytes).map_err(|e| e.to_string())?;
            a.finish().map_err(|e| e.to_string())?;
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
