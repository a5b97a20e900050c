//! `cellsim analyze`: kinetic-roughening analysis of front or point-set CSV files.

use cellsim_roughness::io::{self, CsvOptions, Layout};
use cellsim_roughness::{
    AnalysisOptions, ClassifyOptions, CurveTimes, Detrend, ExtractOptions, FitWindows, Geometry,
    analyze,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::exit::{Failure, print_out};

/// Geometry of the fronts.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometryArg {
    /// Height profiles over a straight substrate.
    Linear,
    /// Radius about the colony's centre of mass.
    Radial,
}

/// CSV layout.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayoutArg {
    /// `run,t,x,h` linear height profiles.
    Profiles,
    /// `run,t,theta,r` radial fronts (theta in radians).
    Radial,
    /// `run,t,x,y` point sets (cell centres, mesh nodes).
    Points,
}

/// Local-width detrending.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum DetrendArg {
    /// Subtract the window mean (default, as in the paper).
    Mean,
    /// Subtract a straight line fitted in each window.
    Linear,
}

/// Arguments of `cellsim analyze`.
#[derive(clap::Args, Debug)]
pub struct AnalyzeArgs {
    /// Input CSV with a header: `run,t,x,h`, `run,t,theta,r` or `run,t,x,y` (any column order, extra columns ignored).
    pub input: PathBuf,
    /// Geometry: linear or radial (default: radial for `run,t,theta,r`, linear for `run,t,x,h`; required for point sets).
    #[arg(long, value_enum)]
    pub geometry: Option<GeometryArg>,
    /// Force the CSV layout instead of detecting it from the header.
    #[arg(long, value_enum)]
    pub layout: Option<LayoutArg>,
    /// Output directory for exponents.json, curve CSVs and plots.
    #[arg(long, default_value = "roughness")]
    pub out: PathBuf,
    /// Field delimiter: comma, tab, semicolon, space or one character (default: detected from
    /// the header line).
    #[arg(long, value_parser = io::parse_delimiter)]
    pub delimiter: Option<u8>,
    /// Numbers use a decimal comma (1,5), as spreadsheets write them in many locales; needs a
    /// delimiter other than the comma.
    #[arg(long)]
    pub decimal_comma: bool,
    /// Column width for linear front extraction from point sets.
    #[arg(long)]
    pub dx: Option<f64>,
    /// Lateral domain A:B for linear extraction (default: the points' x range).
    #[arg(long, value_parser = io::parse_window)]
    pub x_range: Option<(f64, f64)>,
    /// A fixed number of angular bins for radial extraction (default: bins of the arc length
    /// --arc-length, or without it round(sqrt(pi n)) bins, n the fewest points of a run).
    #[arg(long)]
    pub bins: Option<usize>,
    /// Arc length of the angular bins at the front's mean radius, for radial extraction.
    #[arg(long)]
    pub arc_length: Option<f64>,
    /// Largest allowed fraction of empty columns/bins in one extracted front.
    #[arg(long, default_value_t = 0.1, value_parser = io::parse_max_empty)]
    pub max_empty: f64,
    /// Treat linear fronts as open (non-periodic) instead of periodic.
    #[arg(long)]
    pub open: bool,
    /// Time window A:B of the velocity fit.
    #[arg(long, value_parser = io::parse_window)]
    pub velocity_window: Option<(f64, f64)>,
    /// Time window A:B of the beta fit (W ~ t^beta).
    #[arg(long, value_parser = io::parse_window)]
    pub beta_window: Option<(f64, f64)>,
    /// Length window A:B of the alpha_loc fit (w ~ l^alpha_loc).
    #[arg(long, value_parser = io::parse_window)]
    pub alpha_loc_window: Option<(f64, f64)>,
    /// Length window A:B of the zeta fit (C ~ l^(2 zeta)).
    #[arg(long, value_parser = io::parse_window)]
    pub zeta_window: Option<(f64, f64)>,
    /// Length range A:B of the two-regime C(l) fit.
    #[arg(long, value_parser = io::parse_window)]
    pub crossover_window: Option<(f64, f64)>,
    /// Time window A:B of the lambda fit (C(1,t) ~ t^(2 lambda)).
    #[arg(long, value_parser = io::parse_window)]
    pub lambda_window: Option<(f64, f64)>,
    /// Wavenumber window A:B of the alpha fit (S ~ k^-(2 alpha + 1)).
    #[arg(long, value_parser = io::parse_window)]
    pub k_window: Option<(f64, f64)>,
    /// Box-size window A:B of the front's box counting.
    #[arg(long, value_parser = io::parse_window)]
    pub df_window: Option<(f64, f64)>,
    /// Box-size window A:B of the colony's box counting.
    #[arg(long, value_parser = io::parse_window)]
    pub df_colony_window: Option<(f64, f64)>,
    /// Local-width detrending.
    #[arg(long, value_enum, default_value_t = DetrendArg::Mean)]
    pub detrend: DetrendArg,
    /// Time of the l-, k- and box-count fits (nearest snapshot; default the last).
    #[arg(long)]
    pub time: Option<f64>,
    /// Write w(l), C(l) and S(k) at every time (default: early, middle, late).
    #[arg(long)]
    pub all_times: bool,
    /// Agreement with a class: |x - c| <= SIGMA * error + TOLERANCE.
    #[arg(long, default_value_t = 2.0)]
    pub class_sigma: f64,
    /// Absolute allowance for finite-size corrections in the classification.
    #[arg(long, default_value_t = 0.0)]
    pub class_tolerance: f64,
    /// Points per decade of window sizes, k bins and box sizes.
    #[arg(long, default_value_t = 10)]
    pub per_decade: usize,
    /// Skip the SVG/PNG plots.
    #[arg(long)]
    pub no_plots: bool,
}

/// Runs the analysis. A stop (Ctrl-C, SIGTERM) ends it at the next point between reading,
/// analysing and writing, with nothing more written.
pub fn run(args: &AnalyzeArgs, stop: &AtomicBool) -> Result<(), Failure> {
    let layout = args.layout.map(|l| match l {
        LayoutArg::Profiles => Layout::Profiles,
        LayoutArg::Radial => Layout::Radial,
        LayoutArg::Points => Layout::Points,
    });
    if args.out.exists() && !args.out.is_dir() {
        return Err(format!(
            "--out {}: that path is a file, not a directory; give the directory to write \
             exponents.json, the curves and the plots into (it is created if missing)",
            args.out.display()
        )
        .into());
    }
    let stopped = |what: &str| {
        Failure::interrupted(format!(
            "stopped {what}; nothing was written to {}",
            args.out.display()
        ))
    };
    let input = io::read_csv_path(
        &args.input,
        &CsvOptions {
            layout,
            open: args.open,
            delimiter: args.delimiter,
            decimal_comma: args.decimal_comma,
        },
    )
    .map_err(|e| e.to_string())?;
    if stop.load(Ordering::SeqCst) {
        return Err(stopped("after reading the input"));
    }
    let extract = ExtractOptions {
        dx: args.dx,
        x_range: args.x_range,
        periodic: !args.open,
        bins: args.bins,
        arc_length: args.arc_length,
        max_empty_fraction: args.max_empty,
    };
    let geometry = args.geometry.map(|g| match g {
        GeometryArg::Linear => Geometry::Linear,
        GeometryArg::Radial => Geometry::Radial,
    });
    let (fronts, points) = io::fronts_to_analyze(input, geometry, &extract)
        .map_err(|e| format!("{}: {e}", args.input.display()))?;
    let opts = AnalysisOptions {
        windows: FitWindows {
            velocity: args.velocity_window,
            beta: args.beta_window,
            alpha_loc: args.alpha_loc_window,
            zeta: args.zeta_window,
            two_regime: args.crossover_window,
            lambda: args.lambda_window,
            k: args.k_window,
            df_front: args.df_window,
            df_colony: args.df_colony_window,
        },
        detrend: match args.detrend {
            DetrendArg::Mean => Detrend::WindowMean,
            DetrendArg::Linear => Detrend::LocalLinear,
        },
        analysis_time: args.time,
        curve_times: if args.all_times {
            CurveTimes::All
        } else {
            CurveTimes::EarlyMiddleLate
        },
        per_decade: args.per_decade,
        classify: ClassifyOptions {
            n_sigma: args.class_sigma,
            tolerance: args.class_tolerance,
        },
    };
    let analysis = analyze(&fronts, points.as_ref(), &opts).map_err(|e| e.to_string())?;
    if stop.load(Ordering::SeqCst) {
        return Err(stopped("after the analysis"));
    }
    let name = args.input.display().to_string();
    let failed = |e: cellsim_roughness::RoughnessError| Failure::failed(e.to_string());
    crate::out_dir::create_out_dir(&args.out, "--out")?;
    let mut files = vec![io::write_exponents_json(&analysis, &name, &args.out).map_err(failed)?];
    files.extend(io::write_curves(&analysis, &args.out).map_err(failed)?);
    if !args.no_plots {
        files.extend(io::write_plots(&analysis, &args.out).map_err(failed)?);
    }
    // The directory holds this analysis alone: an earlier one's files it did not rewrite (its
    // plots, with --no-plots now) are removed.
    io::remove_stale(&args.out, &files).map_err(failed)?;
    print_out(&format!(
        "{}wrote {} files to {}\n",
        analysis.summary_table(),
        files.len(),
        args.out.display()
    ))
}
