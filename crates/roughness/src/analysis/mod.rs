//! Ensemble statistics over runs, exponent fits and their windows.
//!
//! Files: here the results, the options and [`analyze`]; `curves.rs` the curves at one time and
//! the means over runs; `fits.rs` the fits of the time series and their windows;
//! `box_counting.rs` the fractal dimensions of the front and the colony.

mod box_counting;
mod curves;
mod fits;

use crate::classify::{Classification, ClassifyOptions, classify};
use crate::distribution::{self, Covariance, DistributionSummary, REFERENCE_DISTRIBUTIONS};
use crate::error::{Result, invalid};
pub use crate::estimate::{
    Curve, ErrorMethod, Estimate, Exponents, Measurement, PerRun, TwoRegime, Window,
};
use crate::front::{ExtractionReport, FrontEnsemble, Geometry, PointEnsemble};
use crate::resample::{CurveSpec, Transform};
use crate::stats::{self, Detrend, Spectral};
use serde::Serialize;

use box_counting::{colony_box_counts, front_box_counts};
use curves::{Ctx, columns_mean_se, nearest_index, snapshot_curves, sqrt_curve};
use fits::{Growth, check_windows, fit_growth, fit_two_regime, fit_velocity};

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
    /// Where the exponents' error bars come from (the jackknife over runs, or the residual
    /// scatter of one run's fits).
    pub error_method: ErrorMethod,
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
    /// The one-point distribution and the covariance of the height fluctuations.
    pub fluctuations: Fluctuations,
}

/// The height fluctuations beyond the width: their one-point distribution over time and at the
/// analysis time, and their normalised spatial covariance at the curve times (see
/// [`crate::distribution`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fluctuations {
    /// Skewness of h - ⟨h⟩ over time (x = t; se = jackknife error; flat times left out).
    pub skewness: Curve,
    /// Excess kurtosis of h - ⟨h⟩ over time.
    pub excess_kurtosis: Curve,
    /// Both at the analysis time, beside the Tracy–Widom and Gaussian values.
    pub at_analysis_time: Option<DistributionSummary>,
    /// The normalised covariance at each curve time.
    pub covariance: Vec<Covariance>,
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
    if opts.per_decade == 0 {
        return Err(invalid(
            "per_decade",
            "0 points per decade; need at least 1",
        ));
    }
    let snaps = ens.snapshots();
    let nr = ens.runs().len();
    let ctx = Ctx { multi: nr >= 2 };
    let periodic = ens.periodic();
    let mut notes = Vec::new();
    if !ctx.multi {
        notes.push("single run: no ensemble error bars; every error is the residual scatter of an unweighted fit, which treats the points as independent; no p-value".to_string());
    }
    let ts: Vec<f64> = snaps.iter().map(|s| s.t).collect();
    let nt = ts.len();
    // per-run scalar series: rows[r][time]
    let mut rows_h = vec![vec![0.0; nt]; nr];
    let mut rows_w2 = vec![vec![0.0; nt]; nr];
    let mut rows_c1 = vec![vec![0.0; nt]; nr];
    let mut spacing = Vec::with_capacity(nt);
    let mut series = TimeSeries::default();
    let mut scale: f64 = 0.0;
    let (mut skew, mut kurt) = (
        (Vec::new(), Vec::new(), Vec::new()),
        (Vec::new(), Vec::new(), Vec::new()),
    );
    for (ti, s) in snaps.iter().enumerate() {
        for (r, f) in s.fronts.iter().enumerate() {
            let m = stats::mean(f);
            rows_h[r][ti] = m;
            rows_w2[r][ti] = stats::width_squared(f);
            let l = f.len();
            let nsteps = if periodic { l } else { l - 1 };
            rows_c1[r][ti] = (0..nsteps)
                .map(|i| (f[(i + 1) % l] - f[i]).powi(2))
                .sum::<f64>()
                / nsteps as f64;
            scale = scale.max(m.abs());
        }
        if let Some((a, b)) = distribution::shape_at(&s.fronts) {
            skew.0.push(s.t);
            skew.1.push(a.value);
            skew.2.push(a.error.unwrap_or(0.0));
            kurt.0.push(s.t);
            kurt.1.push(b.value);
            kurt.2.push(b.error.unwrap_or(0.0));
        }
        let mean_h = rows_h.iter().map(|r| r[ti]).sum::<f64>() / nr as f64;
        let l = s.fronts[0].len();
        let sp = match ens.geometry() {
            Geometry::Linear => s.step,
            Geometry::Radial => mean_h.abs() * s.step,
        };
        spacing.push(sp);
        series.system_size.push(sp * l as f64);
        series.points.push(l);
        scale = scale.max(sp * l as f64);
    }
    let zero = ZERO_WIDTH_RELATIVE * scale.max(f64::MIN_POSITIVE);
    let (mh, mhse) = columns_mean_se(&rows_h);
    let (w2m, w2se) = columns_mean_se(&rows_w2);
    let (c1m, c1se) = columns_mean_se(&rows_c1);
    let (wm, wse) = sqrt_curve(&w2m, &w2se);
    series.mean_height = ctx.curve(ts.clone(), mh, mhse);
    series.width = ctx.curve(ts.clone(), wm, wse);
    series.step_height = ctx.curve(ts.clone(), c1m, c1se);

    // analysis time and curve times
    let ia = match opts.analysis_time {
        Some(t) => nearest_index(&ts, t),
        None => nt - 1,
    };
    let mut idx: Vec<usize> = match &opts.curve_times {
        CurveTimes::All => (0..nt).collect(),
        CurveTimes::Times(v) => v.iter().map(|&t| nearest_index(&ts, t)).collect(),
        CurveTimes::EarlyMiddleLate => {
            let first = ts.iter().position(|&t| t > 0.0).unwrap_or(0);
            let last = nt - 1;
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
    let mut rows_a = None;
    for &i in &idx {
        let (c, rows) = snapshot_curves(ens, i, spacing[i], opts, &ctx, &mut spectral);
        if i == ia {
            rows_a = Some(rows);
        }
        curves.push(c);
    }
    let rows_a = rows_a.expect("the analysis time is among the curve times");
    let ca = curves
        .iter()
        .find(|c| c.t == ts[ia])
        .cloned()
        .expect("the analysis time is among the curve times");
    let la = series.system_size[ia];
    let sa = spacing[ia];
    let npts = series.points[ia];

    // fits
    let velocity = fit_velocity(
        &series.mean_height,
        &rows_h,
        opts.windows.velocity,
        &mut notes,
    );
    let beta = fit_growth(
        &series.width,
        &rows_w2,
        opts.windows.beta,
        zero,
        Growth::Beta,
        &mut notes,
    );
    let lambda = fit_growth(
        &series.step_height,
        &rows_c1,
        opts.windows.lambda,
        zero,
        Growth::Lambda,
        &mut notes,
    );
    // two-regime first (its crossover caps the automatic l windows)
    let two = fit_two_regime(&ca, &rows_a, opts.windows.two_regime, zero * zero, nr);
    let (l_lo, l_hi) = (4.0 * sa, la / 8.0);
    let mut l_rule = format!("automatic: l from 4 grid spacings to L/8 at t = {}", ts[ia]);
    let mut cap = l_hi;
    if let TwoRegime::Measured {
        zeta_small,
        zeta_small_err,
        zeta_large,
        zeta_large_err,
        crossover,
        ..
    } = &two
    {
        // a crossover counts when C(l) flattens beyond it by more than two errors
        let flattening = 0.5 * zeta_small - zeta_large;
        let err = (0.25 * zeta_small_err * zeta_small_err + zeta_large_err * zeta_large_err).sqrt();
        if flattening > 2.0 * err && *crossover > 2.0 * l_lo && *crossover < l_hi {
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
    let window_at = |win: Option<(f64, f64)>, auto: (f64, f64), rule: &str| match win {
        Some((a, b)) => Window {
            lo: a,
            hi: b,
            automatic: false,
            rule: format!("explicit, at t = {}", ts[ia]),
        },
        None => Window {
            lo: auto.0,
            hi: auto.1,
            automatic: true,
            rule: rule.to_string(),
        },
    };
    let alpha_loc = CurveSpec {
        what: "alpha_loc",
        quantity: "the local width w(l)",
        x: &ca.local_width.x,
        log_x: true,
        rows: &rows_a.local_width2,
        transform: Transform::Log10Sqrt,
        zero: zero * zero,
        factor: 1.0,
        offset: 0.0,
        relation: "w(l) ~ l^alpha_loc: alpha_loc = slope",
        at_time: Some(ts[ia]),
    }
    .estimate(
        window_at(opts.windows.alpha_loc, auto_l, &l_rule),
        &mut notes,
    );
    let sub = stats::log_spaced_sizes(1, ca.correlation.x.len(), opts.per_decade);
    let sub_x: Vec<f64> = sub.iter().map(|&i| ca.correlation.x[i - 1]).collect();
    let sub_rows: Vec<Vec<f64>> = rows_a
        .correlation
        .iter()
        .map(|r| sub.iter().map(|&i| r[i - 1]).collect())
        .collect();
    let zeta = CurveSpec {
        what: "zeta",
        quantity: "the correlation C(l)",
        x: &sub_x,
        log_x: true,
        rows: &sub_rows,
        transform: Transform::Log10,
        zero: zero * zero,
        factor: 0.5,
        offset: 0.0,
        relation: "C(l) ~ l^(2 zeta): zeta = slope / 2",
        at_time: Some(ts[ia]),
    }
    .estimate(window_at(opts.windows.zeta, auto_l, &l_rule), &mut notes);
    let kmin = ca.structure.x.first().copied().unwrap_or(0.0);
    let k_auto = (kmin * 0.999, std::f64::consts::TAU / (8.0 * sa) * 1.001);
    let k_rule = format!(
        "automatic: small k, wavelengths from L down to 8 grid spacings (k <= 2 pi / (8 dx)), log-binned S(k) at t = {}",
        ts[ia]
    );
    let alpha = CurveSpec {
        what: "alpha",
        quantity: "the structure factor S(k)",
        x: &ca.structure_binned.x,
        log_x: true,
        rows: &rows_a.structure_binned,
        transform: Transform::Log10,
        zero: zero * zero,
        factor: -0.5,
        offset: -0.5,
        relation: "S(k) ~ k^-(2 alpha + 1): alpha = (-slope - 1) / 2",
        at_time: Some(ts[ia]),
    }
    .estimate(window_at(opts.windows.k, k_auto, &k_rule), &mut notes);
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
    // fluctuations beyond the width
    let at_analysis_time =
        distribution::shape_at(&snaps[ia].fronts).map(|(s, k)| DistributionSummary {
            t: ts[ia],
            skewness: s,
            excess_kurtosis: k,
            references: REFERENCE_DISTRIBUTIONS.to_vec(),
        });
    let covariance = idx
        .iter()
        .filter_map(|&i| {
            distribution::covariance_at(
                &snaps[i].fronts,
                ts[i],
                spacing[i],
                periodic,
                &mut spectral,
            )
        })
        .collect();
    let fluctuations = Fluctuations {
        skewness: ctx.curve(skew.0, skew.1, skew.2),
        excess_kurtosis: ctx.curve(kurt.0, kurt.1, kurt.2),
        at_analysis_time,
        covariance,
    };
    Ok(Analysis {
        geometry: ens.geometry(),
        periodic,
        n_runs: nr,
        runs: ens.runs().to_vec(),
        error_method: if ctx.multi {
            ErrorMethod::Jackknife { runs: nr }
        } else {
            ErrorMethod::SingleRunResidual
        },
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
        fluctuations,
    })
}
