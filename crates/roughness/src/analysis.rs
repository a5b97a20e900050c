//! Ensemble statistics over runs, exponent fits and their windows.

use crate::classify::{Classification, ClassifyOptions, classify};
use crate::distribution::{self, Covariance, DistributionSummary, REFERENCE_DISTRIBUTIONS};
use crate::error::{Result, invalid};
pub use crate::estimate::{
    Curve, ErrorMethod, Estimate, Exponents, Measurement, PerRun, TwoRegime, Window,
};
use crate::front::{ExtractionReport, FrontEnsemble, Geometry, PointEnsemble};
use crate::resample::{self, CurveSpec, Transform};
use crate::stats::{self, Detrend, Spectral};
use serde::Serialize;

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

fn fit_velocity(
    c: &Curve,
    rows: &[Vec<f64>],
    win: Option<(f64, f64)>,
    notes: &mut Vec<String>,
) -> Estimate {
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
    CurveSpec {
        what: "velocity",
        quantity: "the mean height",
        x: &c.x,
        log_x: false,
        rows,
        transform: Transform::Identity,
        zero: f64::NEG_INFINITY,
        factor: 1.0,
        offset: 0.0,
        relation: "<h>(t) = h0 + v t: v = slope (lin-lin)",
        at_time: None,
    }
    .estimate(window, notes)
}

/// The two growth exponents fitted on time series.
#[derive(Clone, Copy, PartialEq)]
enum Growth {
    Beta,
    Lambda,
}

fn fit_growth(
    c: &Curve,
    rows: &[Vec<f64>],
    win: Option<(f64, f64)>,
    zero: f64,
    which: Growth,
    notes: &mut Vec<String>,
) -> Estimate {
    let (what, quantity, czero) = match which {
        Growth::Beta => ("beta", "the global width W(t)", zero),
        Growth::Lambda => ("lambda", "the step height C(1,t)", zero * zero),
    };
    let window = match win {
        Some((a, b)) => Window {
            lo: a,
            hi: b,
            automatic: false,
            rule: "explicit".into(),
        },
        None => match auto_growth_window(c, czero) {
            Some((lo, hi, rule)) => Window {
                lo,
                hi,
                automatic: true,
                rule,
            },
            None => {
                let nonzero =
                    c.y.iter()
                        .zip(&c.x)
                        .filter(|(y, t)| **y > czero && **t > 0.0)
                        .count();
                return Estimate::undefined(if nonzero == 0 {
                    resample::zero_reason(what, quantity)
                } else {
                    format!(
                        "{what} undefined: only {nonzero} time(s) with t > 0 and {quantity} > 0; a fit needs at least 3"
                    )
                });
            }
        },
    };
    let spec = match which {
        Growth::Beta => CurveSpec {
            what,
            quantity,
            x: &c.x,
            log_x: true,
            rows,
            transform: Transform::Log10Sqrt,
            zero: zero * zero,
            factor: 1.0,
            offset: 0.0,
            relation: "W(L,t) ~ t^beta: beta = slope",
            at_time: None,
        },
        Growth::Lambda => CurveSpec {
            what,
            quantity,
            x: &c.x,
            log_x: true,
            rows,
            transform: Transform::Log10,
            zero: zero * zero,
            factor: 0.5,
            offset: 0.0,
            relation: "C(1,t) ~ t^(2 lambda): lambda = slope / 2",
            at_time: None,
        },
    };
    spec.estimate(window, notes)
}

fn fit_two_regime(
    ca: &TimeCurves,
    rows: &RunRows,
    win: Option<(f64, f64)>,
    zero2: f64,
    nr: usize,
) -> TwoRegime {
    let sub = stats::log_spaced_sizes(1, ca.correlation.x.len(), 10);
    let x: Vec<f64> = sub.iter().map(|&i| ca.correlation.x[i - 1]).collect();
    let sub_rows: Vec<Vec<f64>> = rows
        .correlation
        .iter()
        .map(|r| sub.iter().map(|&i| r[i - 1]).collect())
        .collect();
    let (lo, hi, automatic, rule) = match win {
        Some((a, b)) => (a, b, false, "explicit".to_string()),
        None => (
            0.0,
            f64::INFINITY,
            true,
            "automatic: every l from one grid spacing to L/2 (log-spaced)".to_string(),
        ),
    };
    let spec = CurveSpec {
        what: "two-regime zeta",
        quantity: "the correlation C(l)",
        x: &x,
        log_x: true,
        rows: &sub_rows,
        transform: Transform::Log10,
        zero: zero2,
        factor: 0.5,
        offset: 0.0,
        relation: "",
        at_time: Some(ca.t),
    };
    let p = spec.prepare(lo, hi);
    if p.in_window > 0 && p.zeros == p.in_window {
        return TwoRegime::Undefined {
            reason: resample::zero_reason("two-regime zeta", "the correlation C(l)"),
        };
    }
    resample::two_regime(
        &p,
        Window {
            lo,
            hi,
            automatic,
            rule,
        },
        ca.t,
        nr,
    )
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
        if let Some((a, b)) = v
            && !(a.is_finite() && b.is_finite() && a < b)
        {
            return Err(invalid(
                name,
                format!("{a}:{b}; expected A:B with finite A < B"),
            ));
        }
    }
    Ok(())
}

/// Each run's own values of the curves at one time (rows[r][point]).
struct RunRows {
    local_width2: Vec<Vec<f64>>,
    correlation: Vec<Vec<f64>>,
    structure_binned: Vec<Vec<f64>>,
}

fn snapshot_curves(
    ens: &FrontEnsemble,
    i: usize,
    sp: f64,
    opts: &AnalysisOptions,
    ctx: &Ctx,
    spectral: &mut Spectral,
) -> (TimeCurves, RunRows) {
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
    let curves = TimeCurves {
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
    };
    (
        curves,
        RunRows {
            local_width2: wrows,
            correlation: crows,
            structure_binned: brows,
        },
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
        resample::slope(&x, &y)
    };
    let late: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0 >= lt1 - 0.25 * span)
        .collect();
    let mut hi = lt1;
    let mut rule = "automatic: skip the first 20% of the log-time range (lattice transient), fit to the last time (no saturation detected)".to_string();
    if let (Some(s_all), Some(s_late)) = (slope(&cand), slope(&late))
        && s_all > 0.0
        && s_late < 0.25 * s_all
    {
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
        let window = match self.window {
            Some((a, b)) => Window {
                lo: a,
                hi: b,
                automatic: false,
                rule: format!("explicit, at t = {}", self.t),
            },
            None => Window {
                lo: 4.0 * a * 0.999,
                hi: extent / 8.0,
                automatic: true,
                rule: format!(
                    "automatic: box sizes from 4 point spacings (median nearest-neighbour distance or segment length) to 1/8 of the extent, at t = {}",
                    self.t
                ),
            },
        };
        let est = CurveSpec {
            what: self.what,
            quantity: "the box count",
            x: &sizes,
            log_x: true,
            rows: &rows,
            transform: Transform::NaturalToLog10,
            zero: 0.0,
            factor: -1.0,
            offset: 0.0,
            relation: "N(eps) ~ eps^-d_f: d_f = -slope",
            at_time: Some(self.t),
        }
        .estimate(window, notes);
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
