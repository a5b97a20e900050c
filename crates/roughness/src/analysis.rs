//! Ensemble statistics over runs, exponent fits and their windows.

use crate::classify::{Classification, ClassifyOptions, classify};
use crate::error::{Result, invalid};
use crate::fit::{BrokenLineFit, LineFit, fit_broken_line, fit_line};
use crate::front::{ExtractionReport, FrontEnsemble, Geometry, PointEnsemble};
use crate::stats::{self, Detrend, Spectral};
use serde::Serialize;

/// An ensemble-averaged curve y(x) with the standard error of each point.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Curve {
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ensemble means.
    pub y: Vec<f64>,
    /// Standard errors of the means over runs; `None` for a single run.
    pub se: Option<Vec<f64>>,
}

/// A fit window `[lo, hi]` in the units of the fitted abscissa (time,
/// lateral length, wavenumber or box size), and how it was chosen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Window {
    /// Lower end (inclusive).
    pub lo: f64,
    /// Upper end (inclusive).
    pub hi: f64,
    /// Whether chosen by the automatic rule.
    pub automatic: bool,
    /// The rule, in words.
    pub rule: String,
}

/// A measured exponent (or velocity) with its fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurement {
    /// Value of the exponent.
    pub value: f64,
    /// Its standard error (from the fit).
    pub error: f64,
    /// The underlying straight-line fit (log10–log10, or lin–lin for the velocity).
    pub fit: LineFit,
    /// The fit window.
    pub window: Window,
    /// Time of the curve fitted, for exponents measured at one time.
    pub at_time: Option<f64>,
    /// How the value derives from the slope.
    pub relation: String,
}

/// An exponent that was measured, or a clear statement why it is undefined.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Estimate {
    /// Measured.
    Measured(Measurement),
    /// Not defined for these data.
    Undefined {
        /// Why.
        reason: String,
    },
}

impl Estimate {
    /// The measurement, if any.
    pub fn measured(&self) -> Option<&Measurement> {
        match self {
            Estimate::Measured(m) => Some(m),
            Estimate::Undefined { .. } => None,
        }
    }
    /// Value and error, if measured.
    pub fn value(&self) -> Option<(f64, f64)> {
        self.measured().map(|m| (m.value, m.error))
    }
    fn undefined(reason: impl Into<String>) -> Self {
        Estimate::Undefined {
            reason: reason.into(),
        }
    }
}

/// Two-regime fit of C(l) with a fitted crossover length.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum TwoRegime {
    /// Fitted.
    Measured {
        /// zeta below the crossover (slope1 / 2).
        zeta_small: f64,
        /// Its error.
        zeta_small_err: f64,
        /// zeta above the crossover (slope2 / 2).
        zeta_large: f64,
        /// Its error.
        zeta_large_err: f64,
        /// Crossover length l_c (lateral units).
        crossover: f64,
        /// Interval of l_c where chi^2 <= min + 1.
        crossover_interval: (f64, f64),
        /// The broken-line fit in log10–log10 variables.
        fit: Box<BrokenLineFit>,
        /// The l range fitted.
        window: Window,
        /// Time of the curve.
        at_time: f64,
    },
    /// Not defined for these data.
    Undefined {
        /// Why.
        reason: String,
    },
}

/// Every exponent of the analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exponents {
    /// Front velocity d⟨h⟩/dt or d⟨R⟩/dt (lin–lin fit).
    pub velocity: Estimate,
    /// Growth exponent: W(L,t) ~ t^beta.
    pub beta: Estimate,
    /// Local roughness exponent: w(l,t) ~ l^alpha_loc.
    pub alpha_loc: Estimate,
    /// Correlation exponent: C(l,t) ~ l^(2 zeta).
    pub zeta: Estimate,
    /// Two-regime fit of C(l,t).
    pub zeta_two_regime: TwoRegime,
    /// Step-height exponent: C(1,t) ~ t^(2 lambda).
    pub lambda: Estimate,
    /// Global roughness exponent from S(k) ~ k^-(2 alpha + 1) at small k.
    pub alpha: Estimate,
    /// Box-counting dimension of the front curve.
    pub df_front: Estimate,
    /// Box-counting dimension of the colony point set (point-set input only).
    pub df_colony: Estimate,
}

/// Curves at one time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeCurves {
    /// Time.
    pub t: f64,
    /// Lateral grid spacing at this time (dx, or ⟨R⟩ dtheta for radial fronts).
    pub spacing: f64,
    /// Local width w(l) = sqrt(⟨w^2(l)⟩_runs), x = l.
    pub local_width: Curve,
    /// Height-height correlation C(l), x = l = n * spacing, n = 1..=L/2 (periodic).
    pub correlation: Curve,
    /// Structure factor S(k), x = k = 2 pi m / (L spacing), m = 1..=L/2.
    pub structure: Curve,
    /// S(k) averaged in log-spaced bins of k (x = geometric bin centre); used for the alpha fit.
    pub structure_binned: Curve,
}

/// Time series of the scalar statistics.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TimeSeries {
    /// ⟨h⟩(t) (linear) or ⟨R⟩(t) (radial).
    pub mean_height: Curve,
    /// Global width W(L,t) = sqrt(<mean_x (h - mean h)^2>_runs).
    pub width: Curve,
    /// Step height C(1,t) (one grid spacing).
    pub step_height: Curve,
    /// Lateral system size L(t) (number of points times spacing).
    pub system_size: Vec<f64>,
    /// Number of grid points per front.
    pub points: Vec<usize>,
}

/// Box counts N(eps) (geometric mean over runs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxCounts {
    /// Time of the snapshot counted.
    pub t: f64,
    /// x = box size eps, y = exp(⟨ln N⟩_runs), se of y.
    pub counts: Curve,
}

/// Full result of [`analyze`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// Geometry.
    pub geometry: Geometry,
    /// Whether fronts were treated as periodic.
    pub periodic: bool,
    /// Number of runs.
    pub n_runs: usize,
    /// Run labels.
    pub runs: Vec<String>,
    /// Whether fits are weighted by the ensemble standard errors (false for a single run).
    pub weighted: bool,
    /// Notes about the analysis (fallbacks, dropped points, …).
    pub notes: Vec<String>,
    /// Time at which l-, k- and box-count curves are fitted.
    pub analysis_time: f64,
    /// Local-width detrending.
    pub detrend: Detrend,
    /// Scalar time series.
    pub series: TimeSeries,
    /// Curves at the selected times (early, middle, late and the analysis time by default).
    pub curves: Vec<TimeCurves>,
    /// Box counts of the front curve at the analysis time.
    pub box_counts_front: Option<BoxCounts>,
    /// Box counts of the colony point set (point-set input only).
    pub box_counts_colony: Option<BoxCounts>,
    /// Every exponent.
    pub exponents: Exponents,
    /// Nearest universality class and anomalous-roughening flags.
    pub classification: Classification,
    /// Front extraction report (point-set input only).
    pub extraction: Option<ExtractionReport>,
}

/// Explicit fit windows; `None` selects the automatic rule.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FitWindows {
    /// Time window of the velocity fit.
    pub velocity: Option<(f64, f64)>,
    /// Time window of the beta fit.
    pub beta: Option<(f64, f64)>,
    /// Lateral-length window of the alpha_loc fit.
    pub alpha_loc: Option<(f64, f64)>,
    /// Lateral-length window of the zeta fit.
    pub zeta: Option<(f64, f64)>,
    /// Lateral-length range of the two-regime fit.
    pub two_regime: Option<(f64, f64)>,
    /// Time window of the lambda fit.
    pub lambda: Option<(f64, f64)>,
    /// Wavenumber window of the alpha fit.
    pub k: Option<(f64, f64)>,
    /// Box-size window of the front's box counting.
    pub df_front: Option<(f64, f64)>,
    /// Box-size window of the colony's box counting.
    pub df_colony: Option<(f64, f64)>,
}

/// At which times full curves (w, C, S) are computed.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum CurveTimes {
    /// Early (first time > 0), middle (nearest the geometric mean) and late (last) times.
    #[default]
    EarlyMiddleLate,
    /// Every time.
    All,
    /// The snapshots nearest these times.
    Times(Vec<f64>),
}

/// Options of [`analyze`].
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisOptions {
    /// Explicit fit windows.
    pub windows: FitWindows,
    /// Local-width detrending (default: window mean).
    pub detrend: Detrend,
    /// Time of the l-, k- and box-count fits (nearest snapshot); default the last.
    pub analysis_time: Option<f64>,
    /// Times of the curves.
    pub curve_times: CurveTimes,
    /// Points per decade of the log-spaced window sizes, k bins and box sizes (default 10).
    pub per_decade: usize,
    /// Classification options.
    pub classify: ClassifyOptions,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        Self {
            windows: FitWindows::default(),
            detrend: Detrend::WindowMean,
            analysis_time: None,
            curve_times: CurveTimes::EarlyMiddleLate,
            per_decade: 10,
            classify: ClassifyOptions::default(),
        }
    }
}

/// Relative size under which a width is taken as exactly zero (roundoff).
pub const ZERO_WIDTH_RELATIVE: f64 = 1e-9;

fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len();
    let m = v.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (m, 0.0);
    }
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64;
    (m, (var / n as f64).sqrt())
}

fn columns_mean_se(rows: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let m = rows[0].len();
    let mut mean = Vec::with_capacity(m);
    let mut se = Vec::with_capacity(m);
    let mut col = Vec::with_capacity(rows.len());
    for j in 0..m {
        col.clear();
        col.extend(rows.iter().map(|r| r[j]));
        let (a, b) = mean_se(&col);
        mean.push(a);
        se.push(b);
    }
    (mean, se)
}

/// sqrt of a mean of squares, with the delta-method error.
fn sqrt_curve(mean2: &[f64], se2: &[f64]) -> (Vec<f64>, Vec<f64>) {
    mean2
        .iter()
        .zip(se2)
        .map(|(&m, &s)| {
            let w = m.max(0.0).sqrt();
            (w, if w > 0.0 { s / (2.0 * w) } else { 0.0 })
        })
        .unzip()
}

struct Ctx {
    multi: bool,
}

impl Ctx {
    fn curve(&self, x: Vec<f64>, y: Vec<f64>, se: Vec<f64>) -> Curve {
        Curve {
            x,
            y,
            se: if self.multi { Some(se) } else { None },
        }
    }
}

fn nearest_index(ts: &[f64], t: f64) -> usize {
    let mut best = 0;
    for (i, v) in ts.iter().enumerate() {
        if (v - t).abs() < (ts[best] - t).abs() {
            best = i;
        }
    }
    best
}

/// Analyses an ensemble of fronts (and, for point-set input, the point sets
/// themselves for the colony's fractal dimension).
///
/// See the crate documentation for every convention. Errors only on invalid
/// options (bad windows); data that do not allow an exponent give
/// [`Estimate::Undefined`] with the reason.
pub fn analyze(
    ens: &FrontEnsemble,
    points: Option<&PointEnsemble>,
    opts: &AnalysisOptions,
) -> Result<Analysis> {
    check_windows(&opts.windows)?;
    let snaps = ens.snapshots();
    let nr = ens.runs().len();
    let ctx = Ctx { multi: nr >= 2 };
    let periodic = ens.periodic();
    let mut notes = Vec::new();
    if !ctx.multi {
        notes.push("single run: no ensemble error bars; every fit is an unweighted least-squares fit, errors from the residual scatter, no chi^2 or p-value".to_string());
    }
    let ts: Vec<f64> = snaps.iter().map(|s| s.t).collect();
    // lateral spacing and scale per snapshot
    let mut spacing = Vec::with_capacity(snaps.len());
    let mut series = TimeSeries::default();
    let (mut mh, mut mhse, mut w2m, mut w2se, mut c1m, mut c1se) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    let mut scale: f64 = 0.0;
    let mut per_run = vec![0.0; nr];
    let mut per_run_w = vec![0.0; nr];
    let mut per_run_c = vec![0.0; nr];
    for s in snaps {
        for (r, f) in s.fronts.iter().enumerate() {
            let m = stats::mean(f);
            per_run[r] = m;
            per_run_w[r] = stats::width_squared(f);
            let l = f.len();
            let nsteps = if periodic { l } else { l - 1 };
            per_run_c[r] = (0..nsteps)
                .map(|i| (f[(i + 1) % l] - f[i]).powi(2))
                .sum::<f64>()
                / nsteps as f64;
            scale = scale.max(m.abs());
        }
        let (a, b) = mean_se(&per_run);
        mh.push(a);
        mhse.push(b);
        let (a, b) = mean_se(&per_run_w);
        w2m.push(a);
        w2se.push(b);
        let (a, b) = mean_se(&per_run_c);
        c1m.push(a);
        c1se.push(b);
        let l = s.fronts[0].len();
        let sp = match ens.geometry() {
            Geometry::Linear => s.step,
            Geometry::Radial => mh.last().copied().unwrap_or(0.0).abs() * s.step,
        };
        spacing.push(sp);
        series.system_size.push(sp * l as f64);
        series.points.push(l);
        scale = scale.max(sp * l as f64);
    }
    let zero = ZERO_WIDTH_RELATIVE * scale.max(f64::MIN_POSITIVE);
    let (wm, wse) = sqrt_curve(&w2m, &w2se);
    series.mean_height = ctx.curve(ts.clone(), mh, mhse);
    series.width = ctx.curve(ts.clone(), wm, wse);
    series.step_height = ctx.curve(ts.clone(), c1m, c1se);

    // analysis time and curve times
    let ia = match opts.analysis_time {
        Some(t) => nearest_index(&ts, t),
        None => ts.len() - 1,
    };
    let mut idx: Vec<usize> = match &opts.curve_times {
        CurveTimes::All => (0..ts.len()).collect(),
        CurveTimes::Times(v) => v.iter().map(|&t| nearest_index(&ts, t)).collect(),
        CurveTimes::EarlyMiddleLate => {
            let first = ts.iter().position(|&t| t > 0.0).unwrap_or(0);
            let last = ts.len() - 1;
            let mid = if ts[first] > 0.0 && ts[last] > 0.0 {
                nearest_index(&ts, (ts[first] * ts[last]).sqrt())
            } else {
                (first + last) / 2
            };
            vec![first, mid, last]
        }
    };
    idx.push(ia);
    idx.sort_unstable();
    idx.dedup();
    let mut spectral = Spectral::new();
    let mut curves = Vec::with_capacity(idx.len());
    for &i in &idx {
        curves.push(snapshot_curves(
            ens,
            i,
            spacing[i],
            opts,
            &ctx,
            &mut spectral,
        ));
    }
    let ca = curves
        .iter()
        .find(|c| c.t == ts[ia])
        .cloned()
        .unwrap_or_else(|| snapshot_curves(ens, ia, spacing[ia], opts, &ctx, &mut spectral));
    let la = series.system_size[ia];
    let sa = spacing[ia];
    let npts = series.points[ia];

    // fits
    let velocity = fit_velocity(&series.mean_height, opts.windows.velocity, &mut notes);
    let beta = fit_growth(
        &series.width,
        opts.windows.beta,
        zero,
        "beta",
        "W(L,t) ~ t^beta: beta = slope",
        1.0,
        &mut notes,
    );
    let lambda = fit_growth(
        &series.step_height,
        opts.windows.lambda,
        zero * zero,
        "lambda",
        "C(1,t) ~ t^(2 lambda): lambda = slope / 2",
        0.5,
        &mut notes,
    );
    // two-regime first (its crossover caps the automatic l windows)
    let two = fit_two_regime(&ca, opts.windows.two_regime, zero * zero, &mut notes);
    let (l_lo, l_hi) = (4.0 * sa, la / 8.0);
    let mut l_rule = format!("automatic: l from 4 grid spacings to L/8 at t = {}", ts[ia]);
    let mut cap = l_hi;
    if let TwoRegime::Measured {
        zeta_small,
        zeta_large,
        crossover,
        ..
    } = &two
    {
        if *zeta_large < 0.5 * zeta_small && *crossover > 2.0 * l_lo && *crossover < l_hi {
            cap = *crossover;
            l_rule.push_str(&format!(
                ", capped at the fitted crossover l_c = {crossover:.4} (C(l) flattens beyond it)"
            ));
        }
    }
    let auto_l = if cap > l_lo && npts >= 32 {
        (l_lo, cap)
    } else {
        (2.0 * sa, la / 2.0)
    };
    if !(cap > l_lo && npts >= 32) {
        l_rule = format!(
            "automatic: l from 2 grid spacings to L/2 at t = {} (front too short for [4 dx, L/8])",
            ts[ia]
        );
    }
    let alpha_loc = fit_at_time(
        &ca.local_width,
        opts.windows.alpha_loc,
        (auto_l, &l_rule),
        zero,
        "alpha_loc",
        "w(l) ~ l^alpha_loc: alpha_loc = slope",
        1.0,
        0.0,
        ts[ia],
        &mut notes,
    );
    let corr_sub = log_subsample(&ca.correlation, opts.per_decade);
    let zeta = fit_at_time(
        &corr_sub,
        opts.windows.zeta,
        (auto_l, &l_rule),
        zero * zero,
        "zeta",
        "C(l) ~ l^(2 zeta): zeta = slope / 2",
        0.5,
        0.0,
        ts[ia],
        &mut notes,
    );
    let kmin = ca.structure.x.first().copied().unwrap_or(0.0);
    let k_auto = (kmin * 0.999, std::f64::consts::TAU / (8.0 * sa) * 1.001);
    let k_rule = format!(
        "automatic: small k, wavelengths from L down to 8 grid spacings (k <= 2 pi / (8 dx)), log-binned S(k) at t = {}",
        ts[ia]
    );
    let alpha = fit_at_time(
        &ca.structure_binned,
        opts.windows.k,
        (k_auto, &k_rule),
        zero * zero,
        "alpha",
        "S(k) ~ k^-(2 alpha + 1): alpha = (-slope - 1) / 2",
        -0.5,
        -0.5,
        ts[ia],
        &mut notes,
    );
    // box counting
    let (box_counts_front, df_front) = front_box_counts(ens, ia, opts, &ctx, &mut notes);
    let (box_counts_colony, df_colony) = match points {
        Some(p) if !p.snapshots.is_empty() => colony_box_counts(p, ts[ia], opts, &ctx, &mut notes),
        _ => (
            None,
            Estimate::undefined(
                "no point-set input: the colony dimension needs the 'run,t,x,y' layout",
            ),
        ),
    };
    let exponents = Exponents {
        velocity,
        beta,
        alpha_loc,
        zeta,
        zeta_two_regime: two,
        lambda,
        alpha,
        df_front,
        df_colony,
    };
    let classification = classify(&exponents, &opts.classify);
    Ok(Analysis {
        geometry: ens.geometry(),
        periodic,
        n_runs: nr,
        runs: ens.runs().to_vec(),
        weighted: ctx.multi,
        notes,
        analysis_time: ts[ia],
        detrend: opts.detrend,
        series,
        curves,
        box_counts_front,
        box_counts_colony,
        exponents,
        classification,
        extraction: ens.extraction().cloned(),
    })
}

fn check_windows(w: &FitWindows) -> Result<()> {
    let all = [
        ("velocity window", w.velocity),
        ("beta window", w.beta),
        ("alpha_loc window", w.alpha_loc),
        ("zeta window", w.zeta),
        ("two-regime window", w.two_regime),
        ("lambda window", w.lambda),
        ("k window", w.k),
        ("df front window", w.df_front),
        ("df colony window", w.df_colony),
    ];
    for (name, v) in all {
        if let Some((a, b)) = v {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(invalid(
                    name,
                    format!("{a}:{b}; expected A:B with finite A < B"),
                ));
            }
        }
    }
    Ok(())
}

fn snapshot_curves(
    ens: &FrontEnsemble,
    i: usize,
    sp: f64,
    opts: &AnalysisOptions,
    ctx: &Ctx,
    spectral: &mut Spectral,
) -> TimeCurves {
    let s = &ens.snapshots()[i];
    let l = s.fronts[0].len();
    let periodic = ens.periodic();
    let sizes = stats::log_spaced_sizes(2, l, opts.per_decade);
    let mut wrows = Vec::with_capacity(s.fronts.len());
    let mut crows = Vec::with_capacity(s.fronts.len());
    let mut srows = Vec::with_capacity(s.fronts.len());
    let half = l / 2;
    // log bins of m = 1..=half
    let edges = stats::log_spaced_sizes(1, half + 1, opts.per_decade);
    let mut bins: Vec<(usize, usize)> = edges.windows(2).map(|w| (w[0], w[1])).collect();
    if bins.is_empty() {
        bins.push((1, half + 1));
    }
    let mut brows = Vec::with_capacity(s.fronts.len());
    for f in &s.fronts {
        wrows.push(stats::local_width_squared(
            f,
            &sizes,
            periodic,
            opts.detrend,
        ));
        let sr = spectral.analyse(f, periodic);
        let c = sr.correlation[1..].to_vec();
        brows.push(
            bins.iter()
                .map(|&(a, b)| sr.structure[a - 1..b - 1].iter().sum::<f64>() / (b - a) as f64)
                .collect::<Vec<_>>(),
        );
        crows.push(c);
        srows.push(sr.structure);
    }
    let (w2, w2se) = columns_mean_se(&wrows);
    let (w, wse) = sqrt_curve(&w2, &w2se);
    let (c, cse) = columns_mean_se(&crows);
    let (sk, skse) = columns_mean_se(&srows);
    let (sb, sbse) = columns_mean_se(&brows);
    let kunit = std::f64::consts::TAU / (l as f64 * sp);
    TimeCurves {
        t: s.t,
        spacing: sp,
        local_width: ctx.curve(sizes.iter().map(|&n| n as f64 * sp).collect(), w, wse),
        correlation: ctx.curve((1..=c.len()).map(|n| n as f64 * sp).collect(), c, cse),
        structure: ctx.curve((1..=sk.len()).map(|m| m as f64 * kunit).collect(), sk, skse),
        structure_binned: ctx.curve(
            bins.iter()
                .map(|&(a, b)| (a as f64 * (b - 1) as f64).sqrt() * kunit)
                .collect(),
            sb,
            sbse,
        ),
    }
}

/// Log-spaced subset of a curve sampled at x = n * dx, n = 1, 2, …
fn log_subsample(c: &Curve, per_decade: usize) -> Curve {
    let n = c.x.len();
    if n == 0 {
        return c.clone();
    }
    let idx = stats::log_spaced_sizes(1, n, per_decade);
    Curve {
        x: idx.iter().map(|&i| c.x[i - 1]).collect(),
        y: idx.iter().map(|&i| c.y[i - 1]).collect(),
        se: c
            .se
            .as_ref()
            .map(|s| idx.iter().map(|&i| s[i - 1]).collect()),
    }
}

/// Selects the points of `c` inside `[lo, hi]` with y above `zero`, in
/// log10 variables, with sigma_log = se / (y ln 10).
fn log_points(
    c: &Curve,
    lo: f64,
    hi: f64,
    zero: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, usize, usize) {
    let (mut x, mut y, mut s) = (vec![], vec![], vec![]);
    let mut in_window = 0;
    let mut zeros = 0;
    for i in 0..c.x.len() {
        if c.x[i] >= lo && c.x[i] <= hi && c.x[i] > 0.0 {
            in_window += 1;
            if c.y[i] > zero {
                x.push(c.x[i].log10());
                y.push(c.y[i].log10());
                s.push(
                    c.se.as_ref()
                        .map_or(0.0, |v| v[i] / (c.y[i] * std::f64::consts::LN_10)),
                );
            } else {
                zeros += 1;
            }
        }
    }
    (x, y, s, in_window, zeros)
}

fn do_fit(
    x: &[f64],
    y: &[f64],
    s: &[f64],
    multi: bool,
    what: &str,
    notes: &mut Vec<String>,
) -> std::result::Result<LineFit, String> {
    if multi && s.iter().all(|v| *v > 1e-12 && v.is_finite()) {
        fit_line(x, y, Some(s))
    } else {
        if multi {
            notes.push(format!(
                "{what}: some points have zero ensemble error (identical runs); unweighted fit used"
            ));
        }
        fit_line(x, y, None)
    }
}

fn zero_reason(what: &str, quantity: &str) -> String {
    format!(
        "{what} undefined: {quantity} is zero (a flat front, e.g. a straight line or a perfect circle) throughout the window, so there is no power law to fit"
    )
}

#[allow(clippy::too_many_arguments)]
fn finish(
    fit: std::result::Result<LineFit, String>,
    window: Window,
    what: &str,
    relation: &str,
    factor: f64,
    offset: f64,
    at_time: Option<f64>,
) -> Estimate {
    match fit {
        Ok(f) => Estimate::Measured(Measurement {
            value: factor * f.slope + offset,
            error: factor.abs() * f.slope_err,
            fit: f,
            window,
            at_time,
            relation: relation.to_string(),
        }),
        Err(e) => Estimate::undefined(format!(
            "{what} undefined: {e} (window [{}, {}])",
            window.lo, window.hi
        )),
    }
}

fn fit_velocity(c: &Curve, win: Option<(f64, f64)>, notes: &mut Vec<String>) -> Estimate {
    let n = c.x.len();
    let (t0, t1) = (c.x[0], c.x[n - 1]);
    let window = match win {
        Some((a, b)) => Window {
            lo: a,
            hi: b,
            automatic: false,
            rule: "explicit".into(),
        },
        None => Window {
            lo: t0 + 0.2 * (t1 - t0),
            hi: t1,
            automatic: true,
            rule: "automatic: the last 80% of the time range (skips the initial transient)".into(),
        },
    };
    let (mut x, mut y, mut s) = (vec![], vec![], vec![]);
    for i in 0..n {
        if c.x[i] >= window.lo && c.x[i] <= window.hi {
            x.push(c.x[i]);
            y.push(c.y[i]);
            s.push(c.se.as_ref().map_or(0.0, |v| v[i]));
        }
    }
    let fit = do_fit(&x, &y, &s, c.se.is_some(), "velocity", notes);
    finish(
        fit,
        window,
        "velocity",
        "<h>(t) = h0 + v t: v = slope (lin-lin)",
        1.0,
        0.0,
        None,
    )
}

/// Automatic growth-regime window (documented in the crate docs).
fn auto_growth_window(c: &Curve, zero: f64) -> Option<(f64, f64, String)> {
    let pts: Vec<(f64, f64)> =
        c.x.iter()
            .zip(&c.y)
            .filter(|(t, y)| **t > 0.0 && **y > zero)
            .map(|(t, y)| (t.log10(), y.log10()))
            .collect();
    if pts.len() < 3 {
        return None;
    }
    let (lt0, lt1) = (pts[0].0, pts[pts.len() - 1].0);
    let span = lt1 - lt0;
    let start = lt0 + 0.2 * span;
    let cand: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0 >= start - 1e-12)
        .collect();
    let slope = |v: &[(f64, f64)]| -> Option<f64> {
        let x: Vec<f64> = v.iter().map(|p| p.0).collect();
        let y: Vec<f64> = v.iter().map(|p| p.1).collect();
        fit_line(&x, &y, None).ok().map(|f| f.slope)
    };
    let late: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0 >= lt1 - 0.25 * span)
        .collect();
    let mut hi = lt1;
    let mut rule = "automatic: skip the first 20% of the log-time range (lattice transient), fit to the last time (no saturation detected)".to_string();
    if let (Some(s_all), Some(s_late)) = (slope(&cand), slope(&late)) {
        if s_all > 0.0 && s_late < 0.25 * s_all {
            let mut tail: Vec<f64> = pts
                .iter()
                .filter(|p| p.0 >= lt1 - 0.1 * span)
                .map(|p| p.1)
                .collect();
            tail.sort_by(f64::total_cmp);
            let ylate = tail[tail.len() / 2];
            let thr = ylate - 2f64.log10();
            if let Some(p) = cand.iter().find(|p| p.1 >= thr) {
                hi = p.0;
                rule = "automatic: skip the first 20% of the log-time range (lattice transient); saturation detected (late log-slope < 1/4 of the overall), so the window ends where the curve first reaches half its late-time plateau".to_string();
            }
        }
    }
    let mut inside: Vec<f64> = cand
        .iter()
        .map(|p| p.0)
        .filter(|&t| t <= hi + 1e-12)
        .collect();
    if inside.len() < 4 {
        inside = cand.iter().map(|p| p.0).take(4.max(inside.len())).collect();
        rule.push_str("; widened to the first 4 points after the transient");
    }
    let lo = inside.first().copied()?;
    let hi = inside.last().copied()?;
    Some((
        10f64.powf(lo) * (1.0 - 1e-12),
        10f64.powf(hi) * (1.0 + 1e-12),
        rule,
    ))
}

#[allow(clippy::too_many_arguments)]
fn fit_growth(
    c: &Curve,
    win: Option<(f64, f64)>,
    zero: f64,
    what: &str,
    relation: &str,
    factor: f64,
    notes: &mut Vec<String>,
) -> Estimate {
    let window = match win {
        Some((a, b)) => Window {
            lo: a,
            hi: b,
            automatic: false,
            rule: "explicit".into(),
        },
        None => match auto_growth_window(c, zero) {
            Some((lo, hi, rule)) => Window {
                lo,
                hi,
                automatic: true,
                rule,
            },
            None => {
                let quantity = if what == "beta" {
                    "the global width W(t)"
                } else {
                    "the step height C(1,t)"
                };
                let nonzero =
                    c.y.iter()
                        .zip(&c.x)
                        .filter(|(y, t)| **y > zero && **t > 0.0)
                        .count();
                return Estimate::undefined(if nonzero == 0 {
                    zero_reason(what, quantity)
                } else {
                    format!(
                        "{what} undefined: only {nonzero} time(s) with t > 0 and {quantity} > 0; a fit needs at least 3"
                    )
                });
            }
        },
    };
    log_fit(c, window, zero, what, relation, factor, 0.0, None, notes)
}

#[allow(clippy::too_many_arguments)]
fn log_fit(
    c: &Curve,
    window: Window,
    zero: f64,
    what: &str,
    relation: &str,
    factor: f64,
    offset: f64,
    at_time: Option<f64>,
    notes: &mut Vec<String>,
) -> Estimate {
    let (x, y, s, nwin, nzero) = log_points(c, window.lo, window.hi, zero);
    if nwin > 0 && nzero == nwin {
        let q = match what {
            "beta" => "the global width",
            "lambda" => "the step height C(1,t)",
            "alpha_loc" => "the local width w(l)",
            "zeta" => "the correlation C(l)",
            "alpha" => "the structure factor S(k)",
            _ => "the box count",
        };
        return Estimate::undefined(zero_reason(what, q));
    }
    if nzero > 0 {
        notes.push(format!(
            "{what}: {nzero} point(s) of zero value in the window were left out of the log-log fit"
        ));
    }
    let fit = do_fit(&x, &y, &s, c.se.is_some(), what, notes);
    finish(fit, window, what, relation, factor, offset, at_time)
}

#[allow(clippy::too_many_arguments)]
fn fit_at_time(
    c: &Curve,
    win: Option<(f64, f64)>,
    auto: ((f64, f64), &str),
    zero: f64,
    what: &str,
    relation: &str,
    factor: f64,
    offset: f64,
    t: f64,
    notes: &mut Vec<String>,
) -> Estimate {
    let window = match win {
        Some((a, b)) => Window {
            lo: a,
            hi: b,
            automatic: false,
            rule: format!("explicit, at t = {t}"),
        },
        None => Window {
            lo: auto.0.0,
            hi: auto.0.1,
            automatic: true,
            rule: auto.1.to_string(),
        },
    };
    log_fit(
        c,
        window,
        zero,
        what,
        relation,
        factor,
        offset,
        Some(t),
        notes,
    )
}

fn fit_two_regime(
    ca: &TimeCurves,
    win: Option<(f64, f64)>,
    zero2: f64,
    notes: &mut Vec<String>,
) -> TwoRegime {
    let c = log_subsample(&ca.correlation, 10);
    let (lo, hi, automatic, rule) = match win {
        Some((a, b)) => (a, b, false, "explicit".to_string()),
        None => (
            0.0,
            f64::INFINITY,
            true,
            "automatic: every l from one grid spacing to L/2 (log-spaced)".to_string(),
        ),
    };
    let (x, y, s, nwin, nzero) = log_points(&c, lo, hi, zero2);
    if nwin > 0 && nzero == nwin {
        return TwoRegime::Undefined {
            reason: zero_reason("two-regime zeta", "the correlation C(l)"),
        };
    }
    let multi = c.se.is_some() && s.iter().all(|v| *v > 0.0);
    if c.se.is_some() && !multi {
        notes
            .push("two-regime fit: zero ensemble error at some points; unweighted fit used".into());
    }
    match fit_broken_line(&x, &y, if multi { Some(&s) } else { None }) {
        Ok(f) => {
            let window = Window {
                lo: x.first().map_or(lo, |v| 10f64.powf(*v)),
                hi: x.last().map_or(hi, |v| 10f64.powf(*v)),
                automatic,
                rule,
            };
            TwoRegime::Measured {
                zeta_small: f.slope1 / 2.0,
                zeta_small_err: f.slope1_err / 2.0,
                zeta_large: f.slope2 / 2.0,
                zeta_large_err: f.slope2_err / 2.0,
                crossover: 10f64.powf(f.x_cross),
                crossover_interval: (10f64.powf(f.x_cross_lo), 10f64.powf(f.x_cross_hi)),
                fit: Box::new(f),
                window,
                at_time: ca.t,
            }
        }
        Err(e) => TwoRegime::Undefined {
            reason: format!("two-regime fit undefined: {e}"),
        },
    }
}

fn box_sizes(a: f64, extent: f64, per_decade: usize) -> Vec<f64> {
    if !(a > 0.0 && extent > a) {
        return Vec::new();
    }
    let per = per_decade.max(1) as f64;
    let n = ((extent / 2.0 / a).log10() * per).floor().max(0.0) as usize;
    (0..=n).map(|i| a * 10f64.powf(i as f64 / per)).collect()
}

fn counts_curve(rows: &[Vec<f64>], sizes: &[f64], ctx: &Ctx) -> Curve {
    // rows: ln N per run; sigma(ln N) is floored at the rounding error of an
    // integer count, 1 / (sqrt(12) N sqrt(runs)), so that runs with identical
    // counts do not get infinite weight
    let (m, se) = columns_mean_se(rows);
    let nr = rows.len() as f64;
    let y: Vec<f64> = m.iter().map(|v| v.exp()).collect();
    let s: Vec<f64> = y
        .iter()
        .zip(&se)
        .map(|(a, b)| a * b.max(1.0 / (12f64.sqrt() * a * nr.sqrt())))
        .collect();
    ctx.curve(sizes.to_vec(), y, s)
}

fn df_fit(
    c: &Curve,
    win: Option<(f64, f64)>,
    auto: (f64, f64),
    what: &str,
    t: f64,
    notes: &mut Vec<String>,
) -> Estimate {
    let window = match win {
        Some((a, b)) => Window {
            lo: a,
            hi: b,
            automatic: false,
            rule: format!("explicit, at t = {t}"),
        },
        None => Window {
            lo: auto.0,
            hi: auto.1,
            automatic: true,
            rule: format!(
                "automatic: box sizes from 4 point spacings (median nearest-neighbour distance or segment length) to 1/8 of the extent, at t = {t}"
            ),
        },
    };
    log_fit(
        c,
        window,
        0.0,
        what,
        "N(eps) ~ eps^-d_f: d_f = -slope",
        -1.0,
        0.0,
        Some(t),
        notes,
    )
}

fn front_box_counts(
    ens: &FrontEnsemble,
    ia: usize,
    opts: &AnalysisOptions,
    ctx: &Ctx,
    notes: &mut Vec<String>,
) -> (Option<BoxCounts>, Estimate) {
    let s = &ens.snapshots()[ia];
    let curves: Vec<Vec<[f64; 2]>> = s
        .fronts
        .iter()
        .map(|f| {
            f.iter()
                .enumerate()
                .map(|(i, &v)| {
                    let c = s.origin + i as f64 * s.step;
                    match ens.geometry() {
                        Geometry::Linear => [c, v],
                        Geometry::Radial => [v * c.cos(), v * c.sin()],
                    }
                })
                .collect()
        })
        .collect();
    let closed = ens.geometry() == Geometry::Radial;
    let mut seg: Vec<f64> = curves[0]
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .filter(|d| *d > 0.0)
        .collect();
    if seg.is_empty() {
        return (
            None,
            Estimate::undefined("d_f (front) undefined: the front curve has zero length"),
        );
    }
    let mid = seg.len() / 2;
    seg.select_nth_unstable_by(mid, f64::total_cmp);
    let a = seg[mid];
    let counted = BoxCounted {
        sets: &curves,
        spacing: a,
        window: opts.windows.df_front,
        what: "d_f (front)",
        t: s.t,
    };
    counted.estimate(opts, ctx, notes, |c, o, sizes| {
        stats::box_count_curve(c, closed, o, sizes)
    })
}

fn colony_box_counts(
    p: &PointEnsemble,
    t: f64,
    opts: &AnalysisOptions,
    ctx: &Ctx,
    notes: &mut Vec<String>,
) -> (Option<BoxCounts>, Estimate) {
    let ts: Vec<f64> = p.snapshots.iter().map(|s| s.t).collect();
    let s = &p.snapshots[nearest_index(&ts, t)];
    let counted = BoxCounted {
        sets: &s.points,
        spacing: stats::median_nearest_neighbour(&s.points[0]),
        window: opts.windows.df_colony,
        what: "d_f (colony)",
        t: s.t,
    };
    counted.estimate(opts, ctx, notes, stats::box_count_points)
}

/// Point sets (one per run) to box-count at one time, and how to fit their dimension.
struct BoxCounted<'a> {
    sets: &'a [Vec<[f64; 2]>],
    spacing: f64,
    window: Option<(f64, f64)>,
    what: &'static str,
    t: f64,
}

impl BoxCounted<'_> {
    /// Box counts over log-spaced sizes from the spacing to the extent, averaged over runs, and
    /// the fitted dimension.
    fn estimate(
        &self,
        opts: &AnalysisOptions,
        ctx: &Ctx,
        notes: &mut Vec<String>,
        count: impl Fn(&[[f64; 2]], [f64; 2], &[f64]) -> Vec<usize>,
    ) -> (Option<BoxCounts>, Estimate) {
        let a = self.spacing;
        let extent = bbox_extent(self.sets.iter().flatten());
        let sizes = box_sizes(a, extent, opts.per_decade);
        if sizes.len() < 3 {
            return (
                None,
                Estimate::undefined(format!(
                    "{} undefined: fewer than 3 box sizes between the point spacing and the extent",
                    self.what
                )),
            );
        }
        let rows: Vec<Vec<f64>> = self
            .sets
            .iter()
            .map(|c| {
                count(c, bbox_min(c.iter()), &sizes)
                    .iter()
                    .map(|&n| (n.max(1) as f64).ln())
                    .collect()
            })
            .collect();
        let counts = counts_curve(&rows, &sizes, ctx);
        let est = df_fit(
            &counts,
            self.window,
            (4.0 * a * 0.999, extent / 8.0),
            self.what,
            self.t,
            notes,
        );
        (Some(BoxCounts { t: self.t, counts }), est)
    }
}

fn bbox_min<'a>(pts: impl Iterator<Item = &'a [f64; 2]>) -> [f64; 2] {
    pts.fold([f64::INFINITY, f64::INFINITY], |m, p| {
        [m[0].min(p[0]), m[1].min(p[1])]
    })
}

fn bbox_extent<'a>(pts: impl Iterator<Item = &'a [f64; 2]>) -> f64 {
    let (mut a, mut b) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        for k in 0..2 {
            a[k] = a[k].min(p[k]);
            b[k] = b[k].max(p[k]);
        }
    }
    (b[0] - a[0]).max(b[1] - a[1]).max(0.0)
}
