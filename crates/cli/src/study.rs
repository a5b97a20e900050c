//! `cellsim study`: an ensemble of a preset (or configuration) and its roughening analysis, as a
//! table in the form of the paper's Table III (Markdown and JSON), plots, colony pictures with
//! the pins, the successive fronts overlaid, and for a colony of several cell types the
//! composition of its front.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use cellsim_roughness::io::plot::{composition_plot, fronts_plot, render, velocity_plot};
use cellsim_roughness::io::{self, CsvInput, CsvOptions, Layout};
use cellsim_roughness::{
    Analysis, AnalysisOptions, ExtractOptions, FrontComposition, FrontEnsemble, Geometry,
    PaperValues, REPLICATES_FILE, ReplicateRecord, Study, TypedPoints, analyze, composition_csv,
    composition_markdown, extract_fronts, front_composition, radial_selection, replicates_csv,
    table_json, table_markdown,
};
use cellsim_sim::Config;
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
    #[arg(long, default_value_t = 0.25)]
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

fn write_text(path: &Path, text: &str) -> Result<PathBuf, Failure> {
    crate::resume::write_whole(path, text.as_bytes())
}

/// The study as its Table III describes it, from its configuration and, for a preset of the
/// paper, the paper's values.
fn study_of(config: &Config, label: &str, paper: Option<presets::PaperValues>) -> Study {
    let k_a = config.contact.attraction_stiffness;
    Study {
        label: label.to_string(),
        adhesion: if k_a > 100.0 { "strong" } else { "weak" }.to_string(),
        attraction_stiffness: k_a,
        disorder_density: config.disorder.density,
        pins: config.pin_count(),
        paper: paper.map(|p| PaperValues {
            velocity: p.velocity,
            velocity_late: p.velocity_late,
            df: p.df,
            alpha_loc: p.alpha_loc,
            zeta: p.zeta,
            alpha: p.alpha,
            beta: p.beta,
        }),
        left_out: Vec::new(),
    }
}

/// The keys of a replicate's `run.json` that `replicates.csv` repeats.
const RECORDED: [&str; 4] = ["seed", "time", "cells", "divisions"];

/// Writes `replicates.csv`: each replicate's number, seed, final time, cells and divisions (as
/// its `run.json` records them) and its mean cell cycle, beside its own exponents.
fn replicate_table(a: &Analysis, out: &Path) -> Result<PathBuf, Failure> {
    let mut records = Vec::new();
    for label in &a.runs {
        let k: u64 = label
            .parse()
            .map_err(|_| format!("replicate label '{label}' is not a number"))?;
        let dir = ensemble::replicate_dir(out, k);
        let run: serde_json::Value = std::fs::read_to_string(dir.join("run.json"))
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default();
        let mut fields = vec![k.to_string()];
        fields.extend(RECORDED.map(|key| run[key].to_string()));
        records.push(ReplicateRecord {
            fields,
            mean_cycle: ensemble::mean_cycle(&dir),
        });
    }
    let mut leading = vec!["replicate"];
    leading.extend(RECORDED);
    write_text(
        &out.join(REPLICATES_FILE),
        &replicates_csv(a, &leading, &records),
    )
}

/// The composition of the fronts by cell type, from the replicates' time series, where they
/// hold more than one type.
fn composition(fronts: &FrontEnsemble, out: &Path) -> Result<Option<FrontComposition>, Failure> {
    let mut typed = TypedPoints::new();
    for label in fronts.runs() {
        let k: u64 = label
            .parse()
            .map_err(|_| format!("replicate label '{label}' is not a number"))?;
        let ts = ensemble::replicate_dir(out, k).join(cellsim_io::run_dir::names::TIMESERIES);
        let typed_run =
            cellsim_io::tables::typed_centres(&ts, |r, t, p, kind| typed.push(r, t, p, kind))
                .map_err(|e| match e {
                    cellsim_io::tables::CentresError::Read(m) => Failure::failed(m),
                    cellsim_io::tables::CentresError::Write(e) => Failure::failed(e.to_string()),
                })?;
        if !typed_run {
            return Ok(None);
        }
    }
    if typed.types().len() < 2 {
        return Ok(None);
    }
    front_composition(fronts, &typed)
        .map(Some)
        .map_err(|e| Failure::failed(e.to_string()))
}

/// Runs `cellsim study`.
pub fn run(args: &StudyArgs, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    if !(0.0..=1.0).contains(&args.max_empty) {
        return Err(format!(
            "--max-empty {} is not a fraction; expected a number in [0, 1]",
            args.max_empty
        )
        .into());
    }
    let eargs = ensemble_args(args);
    // The ensemble's lock is held through the analysis, which writes into the same folder.
    let (master, centres, _lock) = ensemble::run_ensemble(&eargs, stop, true)?;
    let Some(centres) = centres else {
        return Ok(());
    };
    let out = &args.replicates.out;
    let geometry = presets::Geometry::of(&master);
    let input = io::read_csv_path(
        &centres,
        &CsvOptions {
            layout: Some(Layout::Points),
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let CsvInput::Points(points) = input else {
        return Err(format!("{}: expected cell centres 'run,t,x,y'", centres.display()).into());
    };
    let opts = match geometry {
        presets::Geometry::Linear => ExtractOptions {
            dx: Some(args.dx.unwrap_or(master.layout.spacing.max(0.5))),
            x_range: Some((master.domain.x.lo, master.domain.x.hi)),
            periodic: master.domain.x.boundary == cellsim_sim::config::Boundary::Periodic,
            max_empty_fraction: args.max_empty,
            ..ExtractOptions::default()
        },
        presets::Geometry::Radial => ExtractOptions {
            arc_length: Some(args.dx.unwrap_or(master.layout.spacing.max(0.5))),
            max_empty_fraction: args.max_empty,
            ..ExtractOptions::default()
        },
    };
    let g = match geometry {
        presets::Geometry::Linear => Geometry::Linear,
        presets::Geometry::Radial => Geometry::Radial,
    };
    let (points, left_out) = match geometry {
        presets::Geometry::Radial => radial_selection(points).map_err(|e| e.to_string())?,
        presets::Geometry::Linear => (points, Vec::new()),
    };
    for note in &left_out {
        eprintln!("note: {note}");
    }
    let fronts =
        extract_fronts(&points, g, &opts).map_err(|e| format!("{}: {e}", centres.display()))?;
    let analysis = analyze(&fronts, Some(&points), &AnalysisOptions::default())
        .map_err(|e| format!("analysis of {}: {e}", centres.display()))?;
    let adir = out.join("analysis");
    let mut files = io::write_all(&analysis, &centres.display().to_string(), &adir)
        .map_err(|e| Failure::failed(e.to_string()))?;
    io::remove_stale(&adir, &files).map_err(|e| Failure::failed(e.to_string()))?;
    let paper = if eargs.preset.is_some() {
        presets::find(&args.target).and_then(|p| p.paper)
    } else {
        None
    };
    let study = Study {
        left_out,
        ..study_of(&master, &args.target, paper)
    };
    let mut md = table_markdown(&analysis, &study);
    let mixed = composition(&fronts, out)?;
    if let Some(c) = &mixed {
        files.push(write_text(
            &adir.join("front-composition.csv"),
            &composition_csv(c),
        )?);
        md.push_str(&composition_markdown(c));
    }
    files.push(write_text(&out.join("table.md"), &md)?);
    files.push(replicate_table(&analysis, out)?);
    files.push(write_text(
        &out.join("table.json"),
        &serde_json::to_string_pretty(&table_json(&analysis, &study)).expect("json"),
    )?);
    let plot_failed = |e: cellsim_roughness::RoughnessError| Failure::failed(e.to_string());
    files.extend(render(&velocity_plot(&analysis), &out.join("velocity")).map_err(plot_failed)?);
    files.extend(render(&fronts_plot(&fronts), &out.join("fronts")).map_err(plot_failed)?);
    if let Some(c) = &mixed {
        files.extend(render(&composition_plot(c), &out.join("composition")).map_err(plot_failed)?);
    }
    // Colony pictures of the first replicate (cells red, pins blue) at several times.
    let first = ensemble::replicate_dir(out, 0);
    let mut steps: Vec<u64> = vec![0];
    steps.extend(
        ensemble::PICTURE_FRACTIONS
            .iter()
            .map(|(a, b)| master.run.steps * a / b),
    );
    steps.dedup();
    for s in steps {
        let name = ensemble::picture_name(s);
        let from = first.join(&name);
        let to = out.join(&name);
        std::fs::copy(&from, &to).map_err(|e| {
            Failure::failed(format!(
                "cannot copy {} to {}: {e}",
                from.display(),
                to.display()
            ))
        })?;
        files.push(to);
    }
    crate::exit::print_out(&md)?;
    if !args.replicates.quiet {
        eprintln!("wrote {} files to {}", files.len(), out.display());
    }
    Ok(())
}
