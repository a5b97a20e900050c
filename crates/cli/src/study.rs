//! `cellsim study`: an ensemble of a preset (or configuration) and its roughening analysis, as a
//! table in the form of the paper's Table III (Markdown and JSON), plots, colony pictures with
//! the pins, the successive fronts overlaid, and for a colony of several cell types the
//! composition of its front.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use cellsim_io::study::{StudyOptions, write_study};
use cellsim_sim::presets;

use crate::ensemble::{self, EnsembleArgs, ReplicatesArgs};
use crate::exit::Failure;

/// Arguments of `cellsim study`.
#[derive(clap::Args, Debug)]
pub struct StudyArgs {
    /// A preset name (`cellsim presets`) or a configuration file (TOML).
    pub target: String,
    /// The replicates, where they go and how they run.
    #[command(flatten)]
    pub replicates: ReplicatesArgs,
    /// Column width of linear front extraction, and the arc length of the angular bins of a
    /// radial one at the front's mean radius (default: the initial line's spacing, 2.5 in the
    /// paper's configurations, so that both geometries' fronts have the same lateral step).
    #[arg(long)]
    pub dx: Option<f64>,
    /// Largest fraction of empty columns/bins allowed in one extracted front (they are filled
    /// from their neighbours).
    #[arg(long, default_value_t = 0.25, value_parser = cellsim_roughness::io::parse_max_empty)]
    pub max_empty: f64,
}

fn ensemble_args(a: &StudyArgs) -> EnsembleArgs {
    let path = PathBuf::from(&a.target);
    let is_file = path.is_file() || a.target.ends_with(".toml");
    EnsembleArgs {
        config: is_file.then_some(path),
        preset: (!is_file).then(|| a.target.clone()),
        only_run: None,
        replicates: a.replicates.clone(),
    }
}

/// Runs `cellsim study`.
pub fn run(args: &StudyArgs, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    let eargs = ensemble_args(args);
    // The ensemble's lock is held through the analysis, which writes into the same folder.
    let (master, centres, _lock) = ensemble::run_ensemble(&eargs, stop, true)?;
    let Some(centres) = centres else {
        return Ok(());
    };
    let paper = eargs
        .preset
        .as_ref()
        .and_then(|_| presets::find(&args.target))
        .and_then(|p| p.paper);
    let options = StudyOptions {
        dx: args.dx,
        max_empty: args.max_empty,
    };
    let note = |n: &str| eprintln!("note: {n}");
    let out = &args.replicates.out;
    let report = write_study(
        &master,
        out,
        &centres,
        &args.target,
        paper.as_ref(),
        &options,
        &note,
    )?;
    crate::exit::print_out(&report.table)?;
    if !args.replicates.quiet {
        eprintln!("wrote {} files to {}", report.files.len(), out.display());
    }
    Ok(())
}
