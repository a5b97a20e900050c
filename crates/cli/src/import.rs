//! `cellsim import-cellsim3d inp.json`: a CellSim3D input file as a cellsim configuration.

use std::path::PathBuf;

use cellsim_io::import::{import_cellsim3d, to_commented_toml};

use crate::exit::{Failure, print_out};

/// Arguments of `cellsim import-cellsim3d`.
#[derive(clap::Args, Debug)]
pub struct ImportArgs {
    /// The CellSim3D input file (JSON with comments).
    pub input: PathBuf,
    /// Write the configuration here (default: standard output).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Fail when the input turns on a feature cellsim does not simulate.
    #[arg(long)]
    pub strict: bool,
}

/// Runs `cellsim import-cellsim3d`.
pub fn run(args: &ImportArgs) -> Result<(), Failure> {
    let name = args.input.display().to_string();
    let text = std::fs::read_to_string(&args.input)
        .map_err(|e| format!("cannot read the CellSim3D input file {name}: {e}"))?;
    let import = import_cellsim3d(&text, &name).map_err(|e| e.to_string())?;
    for u in &import.unsupported {
        eprintln!("warning: not supported, not simulated: {u}");
    }
    if !import.missing.is_empty() {
        eprintln!(
            "note: {} key(s) missing, read as 0 as CellSim3D does: {}",
            import.missing.len(),
            import.missing.join(", ")
        );
    }
    for n in &import.notes {
        eprintln!("note: {n}");
    }
    if args.strict && !import.unsupported.is_empty() {
        return Err(format!(
            "{name} turns on {} feature(s) cellsim does not simulate (listed above); without --strict they are listed in the configuration and left out",
            import.unsupported.len()
        )
        .into());
    }
    let toml = to_commented_toml(&import, &name);
    match &args.out {
        None => print_out(&toml)?,
        Some(p) => {
            crate::resume::write_whole(p, toml.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}
