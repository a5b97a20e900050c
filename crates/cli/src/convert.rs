//! `cellsim convert IN OUT`: between CellSim3D binary trajectories, cellsim checkpoints, VTP,
//! extended XYZ and CSV.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use cellsim_io::convert::{ConvertError, ConvertOptions, Format, Input, convert, outputs};

use crate::exit::Failure;
use cellsim_io::run_dir::describe_io;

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

/// A conversion's error as a failure: unreadable input is invalid input, an output that cannot
/// be written a failure while running, a stop an interruption.
fn failure(e: ConvertError) -> Failure {
    match e {
        ConvertError::Write { path, source } => Failure::failed(describe_io(&path, &source)),
        e @ (ConvertError::CreateDir { .. } | ConvertError::Trajectory { .. }) => {
            Failure::failed(e.to_string())
        }
        e @ ConvertError::Stopped { .. } => Failure::interrupted(e.to_string()),
        e @ (ConvertError::Input(_) | ConvertError::OneFrame { .. }) => e.to_string().into(),
    }
}

/// The output format: `--to`, or the output's extension.
fn format_of(args: &ConvertArgs) -> Result<Format, Failure> {
    if let Some(to) = &args.to {
        return Format::from_name(to).ok_or_else(|| {
            format!(
                "--to {}: unknown format; valid: pvd, vtp, xyz, csv, cellsim3d",
                to.to_ascii_lowercase()
            )
            .into()
        });
    }
    let extension = args.output.extension().and_then(|e| e.to_str());
    extension.and_then(Format::of_extension).ok_or_else(|| {
        format!(
            "{}: cannot tell the output format from the extension {:?}; use .pvd, .vtp, .xyz, .csv or .bin, or --to pvd|vtp|xyz|csv|cellsim3d",
            args.output.display(),
            extension.map(str::to_ascii_lowercase).unwrap_or_default()
        )
        .into()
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
    let format = format_of(args)?;
    let mesh = cellsim_io::build::read_cellsim3d_mesh(args.cellsim3d_mesh.as_deref())
        .map_err(|e| e.to_string())?;
    let input = Input::read(&args.input, args.dt).map_err(failure)?;
    if stop.load(Ordering::SeqCst) {
        return Err(failure(ConvertError::Stopped {
            done: 0,
            output: args.output.clone(),
        }));
    }
    for w in input.warnings(&mesh, args.cellsim3d_mesh.as_deref()) {
        eprintln!("warning: {}: {w}", args.input.display());
    }
    let existing: Vec<String> = outputs(&input, &args.output, format)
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
    let options = ConvertOptions {
        format,
        nodes: args.nodes,
    };
    convert(&input, &args.output, &mesh, &options, stop).map_err(failure)?;
    eprintln!(
        "converted {} frame(s) of {} to {} ({format})",
        input.len(),
        args.input.display(),
        args.output.display()
    );
    Ok(())
}
