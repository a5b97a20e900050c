//! `cellsim study`: an ensemble of a preset (or configuration) and its roughening analysis, as a
//! table in the form of the paper's Table III (Markdown and JSON), plots, colony pictures with
//! the pins, and the successive fronts overlaid.

use std::path::{Path, PathBuf};

use crate::run::RunOverrides;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::exit::Failure;
use cellsim_roughness::io::plot::{FitLine, Plot, Series, render};
use cellsim_roughness::io::{self, CsvInput, CsvOptions, Layout};
use cellsim_roughness::{
    AnalysisOptions, CLASSES, Estimate, ExtractOptions, FrontEnsemble, Geometry, PointEnsemble,
    analyze, extract_fronts,
};
use cellsim_sim::Config;
use cellsim_sim::presets::{self, PaperValues};

use crate::ensemble::{self, EnsembleArgs};

/// Arguments of `cellsim study`.
#[derive(clap::Args, Debug)]
pub struct StudyArgs {
    /// A preset name (`cellsim presets`) or a configuration file (TOML).
    pub target: String,
    /// Number of replicates.
    #[arg(long, default_value_t = 10)]
    pub runs: u64,
    /// Output directory.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Total worker threads (default: all cores).
    #[arg(long, short = 'j')]
    pub threads: Option<usize>,
    /// Replicates run at the same time (default: one per thread).
    #[arg(long)]
    pub parallel: Option<usize>,
    /// Overrides of the configuration's `[run]` section.
    #[command(flatten)]
    pub overrides: RunOverrides,
    /// Column width of linear front extraction, and the arc length of the angular bins of a
    /// radial one at the front's mean radius (default: the initial line's spacing, 2.5 in the
    /// paper's configurations, so that both geometries' fronts have the same lateral step).
    #[arg(long)]
    pub dx: Option<f64>,
    /// Largest fraction of empty columns/bins allowed in one extracted front (they are filled
    /// from their neighbours).
    #[arg(long, default_value_t = 0.25)]
    pub max_empty: f64,
    /// Write a Slurm job-array script for the replicates and a dependent study job, instead of
    /// running.
    #[arg(long)]
    pub emit_slurm: Option<PathBuf>,
    /// Also write node snapshots at the picture times (see `cellsim ensemble --help`).
    #[arg(long)]
    pub node_snapshots: bool,
    /// Print nothing but errors and the table.
    #[arg(long, short)]
    pub quiet: bool,
}

fn ensemble_args(a: &StudyArgs) -> EnsembleArgs {
    let path = PathBuf::from(&a.target);
    let is_file = path.is_file() || a.target.ends_with(".toml");
    EnsembleArgs {
        config: is_file.then_some(path),
        preset: (!is_file).then(|| a.target.clone()),
        runs: a.runs,
        out: a.out.clone(),
        only_run: None,
        emit_slurm: a.emit_slurm.clone(),
        threads: a.threads,
        parallel: a.parallel,
        overrides: a.overrides.clone(),
        node_snapshots: a.node_snapshots,
        quiet: a.quiet,
    }
}

fn cell(e: &Estimate) -> (String, serde_json::Value) {
    match e {
        Estimate::Measured(m) => {
            let p = m
                .p_value
                .map_or(String::new(), |p| format!(" (p = {p:.2})"));
            (
                format!("{:.2} ± {:.2}{p}", m.value, m.error),
                serde_json::json!({"value": m.value, "error": m.error, "error_method": m.error_method.describe(), "p_value": m.p_value, "per_run": m.per_run.values}),
            )
        }
        Estimate::Undefined { reason } => (
            "–".into(),
            serde_json::json!({"value": null, "reason": reason}),
        ),
    }
}

fn paper_cell(v: Option<(f64, f64)>) -> String {
    v.map_or("–".into(), |(a, b)| format!("{a:.2} ± {b:.2}"))
}

fn write_text(path: &Path, text: &str) -> Result<PathBuf, Failure> {
    crate::resume::write_whole(path, text.as_bytes())
}

/// The Table III form: this study, the paper (for its presets) and the reference classes.
fn table(
    a: &cellsim_roughness::Analysis,
    config: &Config,
    label: &str,
    paper: Option<PaperValues>,
) -> (String, serde_json::Value) {
    let e = &a.exponents;
    let geometry = presets::Geometry::of(config).name();
    let adhesion = if config.contact.attraction_stiffness > 100.0 {
        "strong"
    } else {
        "weak"
    };
    let df = if matches!(e.df_front, Estimate::Measured(_)) {
        &e.df_front
    } else {
        &e.df_colony
    };
    let cols = [
        ("d_f", df),
        ("alpha_loc", &e.alpha_loc),
        ("zeta", &e.zeta),
        ("alpha", &e.alpha),
        ("beta", &e.beta),
        ("lambda", &e.lambda),
        ("velocity", &e.velocity),
    ];
    let mut md = String::new();
    let disorder = match config.pin_count() {
        0 => "no disorder".to_string(),
        pins => format!("disorder density {} ({pins} pins)", config.disorder.density),
    };
    md.push_str(&format!(
        "# {label}: {geometry} colony, {adhesion} adhesion (k_A = {}), {disorder}, {} runs\n\n",
        config.contact.attraction_stiffness, a.n_runs
    ));
    md.push_str("| Configuration | Adhesion | d_f | α_loc | ζ | α | β | λ | ⟨v⟩ |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|\n");
    let mut json_cols = serde_json::Map::new();
    let mut row = format!("| this study ({} runs) | {adhesion} |", a.n_runs);
    for (name, est) in cols {
        let (s, j) = cell(est);
        row.push_str(&format!(" {s} |"));
        json_cols.insert(name.into(), j);
    }
    md.push_str(&row);
    md.push('\n');
    if let Some(p) = paper {
        md.push_str(&format!(
            "| paper | {adhesion} | {} | {} | {} | {} | {} | – | {} |\n",
            paper_cell(p.df),
            paper_cell(p.alpha_loc),
            paper_cell(p.zeta),
            paper_cell(p.alpha),
            paper_cell(p.beta),
            match p.velocity_late {
                Some(late) => format!(
                    "{} (short times), {} (late)",
                    paper_cell(p.velocity),
                    paper_cell(Some(late))
                ),
                None => paper_cell(p.velocity),
            }
        ));
    }
    let mut classes = Vec::new();
    for c in CLASSES.iter() {
        md.push_str(&format!(
            "| {} | – | – | {:.2} | – | {:.2} | {:.2} | – | – |\n",
            c.name, c.alpha_loc, c.alpha, c.beta
        ));
        classes.push(serde_json::json!({"name": c.name, "alpha": c.alpha, "alpha_loc": c.alpha_loc, "beta": c.beta}));
    }
    md.push_str(&format!(
        "\nErrors: {}. p: goodness of each power law or line (Hotelling's T^2 with the covariance of the curve's points across runs; none with fewer than 4 runs). Each replicate's own values: {REPLICATES}.\n",
        a.error_method.describe()
    ));
    md.push_str(&format!(
        "\nNearest class: {} (from {}).\n",
        a.classification.class,
        a.classification.used.join(", ")
    ));
    for n in &a.notes {
        md.push_str(&format!("\n- {n}"));
    }
    md.push('\n');
    let paper_json = paper.map(|p| {
        serde_json::json!({
            "velocity": p.velocity, "velocity_late": p.velocity_late, "d_f": p.df, "alpha_loc": p.alpha_loc,
            "zeta": p.zeta, "alpha": p.alpha, "beta": p.beta,
        })
    });
    let json = serde_json::json!({
        "study": label,
        "geometry": geometry,
        "adhesion": adhesion,
        "attraction_stiffness": config.contact.attraction_stiffness,
        "disorder_density": config.disorder.density,
        "pins": config.pin_count(),
        "runs": a.n_runs,
        "measured": json_cols,
        "paper": paper_json,
        "classes": classes,
        "nearest_class": a.classification.class,
    });
    (md, json)
}

fn velocity_plot(
    a: &cellsim_roughness::Analysis,
    geometry: presets::Geometry,
    stem: &Path,
) -> Result<Vec<PathBuf>, Failure> {
    let s = &a.series.mean_height;
    let se = s.se.clone().unwrap_or_else(|| vec![0.0; s.x.len()]);
    let h = if geometry == presets::Geometry::Linear {
        "⟨h⟩"
    } else {
        "⟨R⟩"
    };
    let mut fits = Vec::new();
    let mut title = format!("{h}(t) and the front velocity");
    if let Estimate::Measured(m) = &a.exponents.velocity {
        title = format!("{h}(t): v = {:.3} ± {:.3}", m.value, m.error);
        fits.push(FitLine {
            label: format!("fit, v = {:.3}", m.value),
            x_range: (m.window.lo, m.window.hi),
            slope: m.fit.slope,
            intercept: m.fit.intercept,
            broken: None,
            style: None,
        });
    }
    let plot = Plot {
        title,
        x_label: "t".into(),
        y_label: h.into(),
        log_x: false,
        log_y: false,
        series: vec![Series {
            label: format!("{h}(t), {} runs", a.n_runs),
            points: s
                .x
                .iter()
                .zip(&s.y)
                .zip(&se)
                .map(|((x, y), e)| (*x, *y, *e))
                .collect(),
            line: false,
        }],
        fits,
    };
    render(&plot, stem).map_err(|e| Failure::failed(e.to_string()))
}

/// The fronts of the first replicate at successive times, overlaid (x–h for linear fronts, x–y
/// about the centre of mass for radial ones).
fn fronts_plot(fronts: &FrontEnsemble, stem: &Path) -> Result<Vec<PathBuf>, Failure> {
    let snaps = fronts.snapshots();
    let pick = (snaps.len() / 8).max(1);
    let mut series = Vec::new();
    for (i, s) in snaps.iter().enumerate() {
        if i % pick != 0 && i + 1 != snaps.len() {
            continue;
        }
        let f = &s.fronts[0];
        let points: Vec<(f64, f64, f64)> = match fronts.geometry() {
            Geometry::Linear => f
                .iter()
                .enumerate()
                .map(|(j, h)| (s.origin + j as f64 * s.step, *h, 0.0))
                .collect(),
            Geometry::Radial => f
                .iter()
                .enumerate()
                .chain(std::iter::once((0, &f[0])))
                .map(|(j, r)| {
                    let th = s.origin + j as f64 * s.step;
                    (r * th.cos(), r * th.sin(), 0.0)
                })
                .collect(),
        };
        series.push(Series {
            label: format!("t = {:.2}", s.t),
            points,
            line: true,
        });
    }
    let (xl, yl) = match fronts.geometry() {
        Geometry::Linear => ("x", "h"),
        Geometry::Radial => ("x - x_cm", "y - y_cm"),
    };
    let plot = Plot {
        title: format!("successive fronts of replicate {}", fronts.runs()[0]),
        x_label: xl.into(),
        y_label: yl.into(),
        log_x: false,
        log_y: false,
        series,
        fits: Vec::new(),
    };
    render(&plot, stem).map_err(|e| Failure::failed(e.to_string()))
}

/// Name of the per-replicate table of a study.
pub const REPLICATES: &str = "replicates.csv";

/// Writes `replicates.csv`: one row per replicate with its seed, final time, cells and
/// divisions, its mean cell cycle, and its own velocity and exponents (each from its own
/// curve alone, the `per_run` values of the analysis; empty where undefined), so that every
/// entry of the study's table can be recomputed from the replicates.
/// The fewest cells a radial colony needs at a time for its front to be analysed: with fewer,
/// most of the angular bins (about 2 sqrt(cells)) are empty.
pub const MIN_RADIAL_CELLS: usize = 32;

/// The replicates and times a radial analysis can use: replicates that never reach
/// [`MIN_RADIAL_CELLS`] cells (a seed cell caged by pins stops growing) are left out, and so are
/// the times at which a remaining replicate has fewer. Returns what was left out, in words.
fn radial_selection(mut points: PointEnsemble) -> Result<(PointEnsemble, Vec<String>), String> {
    let mut notes = Vec::new();
    let most: Vec<usize> = (0..points.runs.len())
        .map(|r| {
            points
                .snapshots
                .iter()
                .map(|s| s.points[r].len())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let keep: Vec<usize> = (0..points.runs.len())
        .filter(|&r| most[r] >= MIN_RADIAL_CELLS)
        .collect();
    for (r, label) in points.runs.iter().enumerate() {
        if most[r] < MIN_RADIAL_CELLS {
            notes.push(format!(
                "replicate {label} (never more than {} cells: the colony stopped growing)",
                most[r]
            ));
        }
    }
    if keep.len() < 2 {
        return Err(format!(
            "fewer than 2 replicates reach {MIN_RADIAL_CELLS} cells, the fewest a radial front \
             can be analysed with ({} did not)",
            notes.join(", ")
        ));
    }
    points.runs = keep.iter().map(|&r| points.runs[r].clone()).collect();
    for s in &mut points.snapshots {
        s.points = keep
            .iter()
            .map(|&r| std::mem::take(&mut s.points[r]))
            .collect();
    }
    let before = points.snapshots.len();
    points
        .snapshots
        .retain(|s| s.points.iter().all(|p| p.len() >= MIN_RADIAL_CELLS));
    if let Some(first) = points.snapshots.first()
        && points.snapshots.len() < before
    {
        notes.push(format!(
            "the {} times before t = {} (some replicate had fewer than {MIN_RADIAL_CELLS} \
                 cells)",
            before - points.snapshots.len(),
            first.t
        ));
    }
    Ok((points, notes))
}

fn replicate_table(a: &cellsim_roughness::Analysis, out: &Path) -> Result<PathBuf, Failure> {
    let e = &a.exponents;
    let df = if matches!(e.df_front, Estimate::Measured(_)) {
        &e.df_front
    } else {
        &e.df_colony
    };
    let cols: [(&str, &Estimate); 7] = [
        ("velocity", &e.velocity),
        ("d_f", df),
        ("alpha_loc", &e.alpha_loc),
        ("zeta", &e.zeta),
        ("alpha", &e.alpha),
        ("beta", &e.beta),
        ("lambda", &e.lambda),
    ];
    let mut text =
        String::from("replicate,seed,time,cells,divisions,mean_cycle,cycles,velocity_per_cycle");
    for (name, _) in &cols {
        text.push_str(&format!(",{name}"));
    }
    text.push('\n');
    let value = |est: &Estimate, r: usize| -> Option<f64> {
        est.measured()
            .and_then(|m| m.per_run.values.get(r).copied().flatten())
    };
    let fmt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    for (r, label) in a.runs.iter().enumerate() {
        let k: u64 = label
            .parse()
            .map_err(|_| format!("replicate label '{label}' is not a number"))?;
        let dir = ensemble::replicate_dir(out, k);
        let run: serde_json::Value = std::fs::read_to_string(dir.join("run.json"))
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default();
        let cycle = ensemble::mean_cycle(&dir);
        let v = value(&e.velocity, r);
        text.push_str(&format!(
            "{k},{},{},{},{},{},{},{}",
            run["seed"],
            run["time"],
            run["cells"],
            run["divisions"],
            fmt(cycle.map(|c| c.0)),
            cycle.map_or(String::new(), |c| c.1.to_string()),
            fmt(v.zip(cycle).map(|(v, c)| v * c.0)),
        ));
        for (_, est) in &cols {
            text.push_str(&format!(",{}", fmt(value(est, r))));
        }
        text.push('\n');
    }
    write_text(&out.join(REPLICATES), &text)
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
    let out = &args.out;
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
        presets::Geometry::Radial => radial_selection(points)?,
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
    let label = args.target.clone();
    let paper = if eargs.preset.is_some() {
        presets::find(&args.target).and_then(|p| p.paper)
    } else {
        None
    };
    let (mut md, mut json) = table(&analysis, &master, &label, paper);
    if !left_out.is_empty() {
        md.push_str(&format!(
            "\nLeft out of the analysis: {}.\n",
            left_out.join("; ")
        ));
        json["left_out"] = serde_json::json!(left_out);
    }
    files.push(write_text(&out.join("table.md"), &md)?);
    files.push(replicate_table(&analysis, out)?);
    files.push(write_text(
        &out.join("table.json"),
        &serde_json::to_string_pretty(&json).expect("json"),
    )?);
    files.extend(velocity_plot(&analysis, geometry, &out.join("velocity"))?);
    files.extend(fronts_plot(&fronts, &out.join("fronts"))?);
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
    if !args.quiet {
        eprintln!("wrote {} files to {}", files.len(), out.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use cellsim_roughness::PointSnapshot;

    /// `n` points on a circle of radius 1 + n / 10.
    fn colony(n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                let r = 1.0 + n as f64 / 10.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    }

    #[test]
    fn radial_selection_leaves_out_stalled_replicates_and_early_times() {
        // Replicate 0 stalls at 2 cells; 1 and 2 grow, 2 more slowly.
        let sizes = [[1, 1, 1], [2, 8, 4], [2, 40, 20], [2, 80, 40], [2, 160, 80]];
        let points = PointEnsemble {
            runs: vec!["0".into(), "1".into(), "2".into()],
            snapshots: sizes
                .iter()
                .enumerate()
                .map(|(t, n)| PointSnapshot {
                    t: t as f64,
                    points: n.iter().map(|&n| colony(n)).collect(),
                })
                .collect(),
        };
        let (kept, notes) = radial_selection(points.clone()).unwrap();
        assert_eq!(kept.runs, ["1", "2"]);
        let times: Vec<f64> = kept.snapshots.iter().map(|s| s.t).collect();
        assert_eq!(times, [3.0, 4.0], "t = 2 has a replicate with 20 cells");
        assert_eq!(kept.snapshots[0].points[1].len(), 40);
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(notes[0].contains("replicate 0") && notes[0].contains("never more than 2"));
        assert!(notes[1].contains("before t = 3"), "{notes:?}");
        // With only one replicate left: an error that names the stalled ones.
        let mut two = points;
        two.runs.truncate(2);
        for s in &mut two.snapshots {
            s.points.truncate(2);
            s.points[1] = colony(3);
        }
        let e = radial_selection(two).unwrap_err();
        assert!(
            e.contains("replicate 0") && e.contains("replicate 1"),
            "{e}"
        );
    }
}
