//! A study's folder: the roughening analysis of an ensemble's replicates from their combined
//! cell centres, written beside them — the analysis (`analysis/`: exponents, curves, plots),
//! the table in the form of the paper's Table III (`table.md`, `table.json`), each replicate's
//! own values (`replicates.csv`), the velocity and fronts plots, for a colony of several cell
//! types the composition of its front, and the first replicate's pictures.

use std::path::{Path, PathBuf};

use cellsim_roughness::io::plot::{composition_plot, fronts_plot, render, velocity_plot};
use cellsim_roughness::io::{self as rio, CsvInput, CsvOptions, Layout};
use cellsim_roughness::{
    Analysis, AnalysisOptions, ExtractOptions, FrontComposition, FrontEnsemble, Geometry,
    PaperValues, REPLICATES_FILE, ReplicateRecord, Study, TypedPoints, analyze, composition_csv,
    composition_markdown, extract_fronts, front_composition, radial_selection, replicates_csv,
    table_json, table_markdown,
};
use cellsim_sim::Config;
use cellsim_sim::config::Boundary;
use cellsim_sim::presets;

use crate::run_dir::names::{
    DIVISIONS, PICTURE_FRACTIONS, TIMESERIES, picture_name, replicate_dir,
};
use crate::run_dir::{RunError, write_whole};
use crate::tables::{CentresError, mean_cycle, typed_centres};

/// How a study extracts its fronts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StudyOptions {
    /// Column width of a linear front and arc length of a radial one's angular bins at the
    /// front's mean radius (`None`: the initial line's spacing, at least 0.5).
    pub dx: Option<f64>,
    /// Largest fraction of empty columns or bins in one front (they are filled from their
    /// neighbours).
    pub max_empty: f64,
}

/// What a study wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyReport {
    /// The table (Markdown), as `table.md` holds it.
    pub table: String,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// The study as its Table III describes it, from its configuration and, for a preset of the
/// paper, the paper's values.
fn study_of(config: &Config, label: &str, paper: Option<&presets::PaperValues>) -> Study {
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
fn replicate_table(a: &Analysis, out: &Path) -> Result<PathBuf, RunError> {
    let mut records = Vec::new();
    for label in &a.runs {
        let dir = replicate_dir(out, replicate_number(label)?);
        let run: serde_json::Value = std::fs::read_to_string(dir.join("run.json"))
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default();
        let mut fields = vec![replicate_number(label)?.to_string()];
        fields.extend(RECORDED.map(|key| run[key].to_string()));
        records.push(ReplicateRecord {
            fields,
            mean_cycle: std::fs::read_to_string(dir.join(DIVISIONS))
                .ok()
                .and_then(|d| mean_cycle(&d)),
        });
    }
    let mut leading = vec!["replicate"];
    leading.extend(RECORDED);
    write_whole(
        &out.join(REPLICATES_FILE),
        replicates_csv(a, &leading, &records).as_bytes(),
    )
}

fn replicate_number(label: &str) -> Result<u64, RunError> {
    label
        .parse()
        .map_err(|_| RunError::invalid(format!("replicate label '{label}' is not a number")))
}

/// The composition of the fronts by cell type, from the replicates' time series, where they
/// hold more than one type.
fn composition(fronts: &FrontEnsemble, out: &Path) -> Result<Option<FrontComposition>, RunError> {
    let mut typed = TypedPoints::new();
    for label in fronts.runs() {
        let ts = replicate_dir(out, replicate_number(label)?).join(TIMESERIES);
        let typed_run =
            typed_centres(&ts, |r, t, p, kind| typed.push(r, t, p, kind)).map_err(|e| match e {
                CentresError::Read(m) => RunError::failed(m),
                CentresError::Write(e) => RunError::failed(e.to_string()),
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
        .map_err(|e| RunError::failed(e.to_string()))
}

/// Analyses the ensemble of `master` in `out` from its combined centres `centres` and writes
/// the study's files into `out` (see the module's page). `label` names the study in its table;
/// `paper`, for a preset of the paper, gives the paper's values beside the measured ones;
/// `note` is told of each replicate or time a radial colony's analysis leaves out. Errors:
/// input that cannot be analysed is [`RunError::invalid`], a file that cannot be written
/// [`RunError::failed`].
pub fn write_study(
    master: &Config,
    out: &Path,
    centres: &Path,
    label: &str,
    paper: Option<&presets::PaperValues>,
    options: &StudyOptions,
    note: &dyn Fn(&str),
) -> Result<StudyReport, RunError> {
    rio::check_max_empty("the largest fraction of empty columns", options.max_empty)
        .map_err(RunError::invalid)?;
    let invalid = |e: cellsim_roughness::RoughnessError| RunError::invalid(e.to_string());
    let failed = |e: cellsim_roughness::RoughnessError| RunError::failed(e.to_string());
    let input = rio::read_csv_path(
        centres,
        &CsvOptions {
            layout: Some(Layout::Points),
            ..Default::default()
        },
    )
    .map_err(invalid)?;
    let CsvInput::Points(points) = input else {
        return Err(RunError::invalid(format!(
            "{}: expected cell centres 'run,t,x,y'",
            centres.display()
        )));
    };
    let width = options.dx.unwrap_or(master.layout.spacing.max(0.5));
    let (g, opts) = match presets::Geometry::of(master) {
        presets::Geometry::Linear => (
            Geometry::Linear,
            ExtractOptions {
                dx: Some(width),
                x_range: Some((master.domain.x.lo, master.domain.x.hi)),
                periodic: master.domain.x.boundary == Boundary::Periodic,
                max_empty_fraction: options.max_empty,
                ..ExtractOptions::default()
            },
        ),
        presets::Geometry::Radial => (
            Geometry::Radial,
            ExtractOptions {
                arc_length: Some(width),
                max_empty_fraction: options.max_empty,
                ..ExtractOptions::default()
            },
        ),
    };
    let (points, left_out) = match g {
        Geometry::Radial => radial_selection(points).map_err(invalid)?,
        Geometry::Linear => (points, Vec::new()),
    };
    for n in &left_out {
        note(n);
    }
    let at = |e: cellsim_roughness::RoughnessError| {
        RunError::invalid(format!("{}: {e}", centres.display()))
    };
    let fronts = extract_fronts(&points, g, &opts).map_err(at)?;
    let analysis = analyze(&fronts, Some(&points), &AnalysisOptions::default())
        .map_err(|e| RunError::invalid(format!("analysis of {}: {e}", centres.display())))?;
    let adir = out.join("analysis");
    let mut files =
        rio::write_all(&analysis, &centres.display().to_string(), &adir).map_err(failed)?;
    rio::remove_stale(&adir, &files).map_err(failed)?;
    let study = Study {
        left_out,
        ..study_of(master, label, paper)
    };
    let mut table = table_markdown(&analysis, &study);
    let mixed = composition(&fronts, out)?;
    if let Some(c) = &mixed {
        let csv = composition_csv(c);
        files.push(write_whole(
            &adir.join("front-composition.csv"),
            csv.as_bytes(),
        )?);
        table.push_str(&composition_markdown(c));
    }
    files.push(write_whole(&out.join("table.md"), table.as_bytes())?);
    files.push(replicate_table(&analysis, out)?);
    let json = serde_json::to_string_pretty(&table_json(&analysis, &study)).expect("json");
    files.push(write_whole(&out.join("table.json"), json.as_bytes())?);
    files.extend(render(&velocity_plot(&analysis), &out.join("velocity")).map_err(failed)?);
    files.extend(render(&fronts_plot(&fronts), &out.join("fronts")).map_err(failed)?);
    if let Some(c) = &mixed {
        files.extend(render(&composition_plot(c), &out.join("composition")).map_err(failed)?);
    }
    // Colony pictures of the first replicate (cells red, pins blue) at several times.
    let first = replicate_dir(out, 0);
    let mut steps: Vec<u64> = vec![0];
    steps.extend(
        PICTURE_FRACTIONS
            .iter()
            .map(|(a, b)| master.run.steps * a / b),
    );
    steps.dedup();
    for s in steps {
        let name = picture_name(s);
        let (from, to) = (first.join(&name), out.join(&name));
        std::fs::copy(&from, &to).map_err(|e| {
            RunError::failed(format!(
                "cannot copy {} to {}: {e}",
                from.display(),
                to.display()
            ))
        })?;
        files.push(to);
    }
    Ok(StudyReport { table, files })
}
