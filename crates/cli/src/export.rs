//! `cellsim export-cellsim3d CONFIG`: a cellsim configuration as CellSim3D's `inp.json`.

use std::path::PathBuf;

use cellsim_io::export::export_cellsim3d;
use cellsim_io::output::AtomicFile;

/// Arguments of `cellsim export-cellsim3d`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// The configuration file (TOML). Or use --preset.
    pub config: Option<PathBuf>,
    /// A named preset instead of a CONFIG (`cellsim presets` lists them).
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// Write the inp.json here (default: standard output).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Fail when a setting has no counterpart in CellSim3D.
    #[arg(long)]
    pub strict: bool,
}

/// Runs `cellsim export-cellsim3d`.
pub fn run(args: &ExportArgs) -> Result<(), String> {
    let (config, name) =
        cellsim_io::build::config_or_preset(args.preset.as_deref(), args.config.as_deref())?;
    let export = export_cellsim3d(&config).map_err(|e| e.to_string())?;
    for n in &export.no_counterpart {
        eprintln!("warning: no counterpart in CellSim3D: {n}");
    }
    for n in &export.notes {
        eprintln!("note: {n}");
    }
    eprintln!(
        "note: run it as `{}` beside CellSim3D's mesh files",
        export.command_line()
    );
    if args.strict && !export.no_counterpart.is_empty() {
        return Err(format!(
            "{name} has {} setting(s) CellSim3D cannot express (listed above); without --strict the closest is written",
            export.no_counterpart.len()
        ));
    }
    match &args.out {
        None => print!("{}", export.json),
        Some(p) => {
            let mut f = AtomicFile::create(p).map_err(|e| e.to_string())?;
            f.write_all(export.json.as_bytes())
                .map_err(|e| e.to_string())?;
            f.finish().map_err(|e| e.to_string())?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}
