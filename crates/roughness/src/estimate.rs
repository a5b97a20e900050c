//! What an analysis reports for each exponent: the value, its error from the spread between
//! runs, the goodness of fit, the per-run values, the window, or why it is undefined.

use crate::fit::{BrokenLineFit, Goodness, LineFit};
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

/// Where an error bar comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum ErrorMethod {
    /// Delete-one jackknife over the runs: the whole estimate (ensemble average, transform,
    /// fit) repeated without each run in turn,
    /// se^2 = (R - 1)/R sum_j (estimate_(-j) - mean of the estimates_(-j))^2, and the error
    /// se times [`crate::student_factor`]`(R)`, the half-width of the 68 % interval of Student's
    /// t with R - 1 degrees of freedom. For an estimate linear in the runs' data (the velocity)
    /// se is exactly the standard error of the runs' own fitted values.
    Jackknife {
        /// Number of runs.
        runs: usize,
    },
    /// One run only: the straight-line fit's own error from its residual scatter, which treats
    /// the points as independent and is too small for correlated points.
    SingleRunResidual,
}

impl ErrorMethod {
    /// The method in words, for summaries and reports.
    pub fn describe(&self) -> String {
        match self {
            ErrorMethod::Jackknife { runs } => format!("jackknife over {runs} runs"),
            ErrorMethod::SingleRunResidual => {
                "single run: residual scatter of the fit (points treated as independent)".into()
            }
        }
    }
}

/// Each run's own value of an exponent, from the same fit of that run's curve alone, and their
/// mean and standard error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PerRun {
    /// One entry per run (in the ensemble's order); `None` where that run's curve does not
    /// allow the fit (fewer than 3 points with a value in the window).
    pub values: Vec<Option<f64>>,
    /// Mean of the defined values.
    pub mean: Option<f64>,
    /// Their standard error (standard deviation / sqrt(count)), with at least 2 values.
    pub se: Option<f64>,
}

impl PerRun {
    /// Per-run values with their mean and standard error.
    pub fn new(values: Vec<Option<f64>>) -> PerRun {
        let v: Vec<f64> = values.iter().flatten().copied().collect();
        let n = v.len();
        let mean = (n > 0).then(|| v.iter().sum::<f64>() / n as f64);
        let se = match (mean, n) {
            (Some(m), n) if n >= 2 => {
                let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64;
                Some((var / n as f64).sqrt())
            }
            _ => None,
        };
        PerRun { values, mean, se }
    }
}

/// A measured exponent (or velocity).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurement {
    /// The exponent from the straight-line fit (least squares, unweighted) of the
    /// ensemble-averaged curve in the window.
    pub value: f64,
    /// Its standard error, from the spread between runs ([`Measurement::error_method`]).
    pub error: f64,
    /// Where the error comes from.
    pub error_method: ErrorMethod,
    /// The p-value of the straight line, from [`Measurement::goodness`]; `None` when not tested.
    pub p_value: Option<f64>,
    /// Goodness of fit: Hotelling's T^2 with the covariance of the curve's points estimated
    /// across runs, or why there is no p-value.
    pub goodness: Goodness,
    /// The chi^2 p-value of the weighted fit that treats the curve's points as independent
    /// (sigma_i the standard error of each point over runs; the paper's convention), for
    /// comparison only: neighbouring points of a curve are correlated, so it overstates the
    /// fit's quality.
    pub p_value_independent: Option<f64>,
    /// The straight-line fit of the ensemble-averaged curve (log10–log10, or lin–lin for the
    /// velocity); its own `slope_err` treats the points as independent and is not the error.
    pub fit: LineFit,
    /// Each run's own value.
    pub per_run: PerRun,
    /// The fit window.
    pub window: Window,
    /// Time of the curve fitted, for exponents measured at one time.
    pub at_time: Option<f64>,
    /// How the value derives from the slope.
    pub relation: String,
    /// Points of the window left out because the curve (or the curve without one of the runs)
    /// had no value there (zero where a logarithm is taken).
    pub points_dropped: usize,
}

/// An exponent that was measured, or a clear statement why it is undefined.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Estimate {
    /// Measured.
    Measured(Box<Measurement>),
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
    /// An undefined estimate with its reason.
    pub fn undefined(reason: impl Into<String>) -> Self {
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
        /// Its error (jackknife over runs; the fit's own for one run).
        zeta_small_err: f64,
        /// zeta above the crossover (slope2 / 2).
        zeta_large: f64,
        /// Its error.
        zeta_large_err: f64,
        /// Crossover length l_c (lateral units).
        crossover: f64,
        /// Interval of l_c where the fit's chi^2 is within its minimum + 1 (scaled).
        crossover_interval: (f64, f64),
        /// Standard error of log10 l_c (jackknife over runs; `None` for one run).
        crossover_log10_err: Option<f64>,
        /// Where the errors come from.
        error_method: ErrorMethod,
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

/// One exponent of [`Exponents`] as a column of a table: its name, its symbol and how it is read.
/// Every table of the exponents (the summary, a study's Table III, the replicates' table) takes
/// its columns from this one list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Exponent {
    /// [`Exponents::velocity`].
    Velocity,
    /// [`Exponents::beta`].
    Beta,
    /// [`Exponents::alpha`].
    Alpha,
    /// [`Exponents::alpha_loc`].
    AlphaLoc,
    /// [`Exponents::zeta`].
    Zeta,
    /// [`Exponents::lambda`].
    Lambda,
    /// [`Exponents::df_front`].
    DfFront,
    /// [`Exponents::df_colony`].
    DfColony,
    /// The fractal dimension a study reports: the front's where it is measured, else the
    /// colony's (as the paper gives for a branched colony without a front), which the tables
    /// mark as the colony's.
    Df,
}

impl Exponent {
    /// Every exponent of [`Exponents`], in the order of the reports.
    pub const ALL: [Exponent; 8] = [
        Exponent::Velocity,
        Exponent::Beta,
        Exponent::Alpha,
        Exponent::AlphaLoc,
        Exponent::Zeta,
        Exponent::Lambda,
        Exponent::DfFront,
        Exponent::DfColony,
    ];

    /// The columns of the paper's Table III, in its order.
    pub const TABLE_III: [Exponent; 7] = [
        Exponent::Df,
        Exponent::AlphaLoc,
        Exponent::Zeta,
        Exponent::Alpha,
        Exponent::Beta,
        Exponent::Lambda,
        Exponent::Velocity,
    ];

    /// The name (a column name of tables and a key of JSON objects).
    pub fn name(self) -> &'static str {
        match self {
            Exponent::Velocity => "velocity",
            Exponent::Beta => "beta",
            Exponent::Alpha => "alpha",
            Exponent::AlphaLoc => "alpha_loc",
            Exponent::Zeta => "zeta",
            Exponent::Lambda => "lambda",
            Exponent::DfFront => "d_f front",
            Exponent::DfColony => "d_f colony",
            Exponent::Df => "d_f",
        }
    }

    /// The symbol of the column in the paper's Table III.
    pub fn symbol(self) -> &'static str {
        match self {
            Exponent::Velocity => "⟨v⟩",
            Exponent::Beta => "β",
            Exponent::Alpha => "α",
            Exponent::AlphaLoc => "α_loc",
            Exponent::Zeta => "ζ",
            Exponent::Lambda => "λ",
            Exponent::DfFront => "d_f front",
            Exponent::DfColony => "d_f colony",
            Exponent::Df => "d_f",
        }
    }

    /// The estimate of this exponent in `e`.
    pub fn of(self, e: &Exponents) -> &Estimate {
        match self {
            Exponent::Velocity => &e.velocity,
            Exponent::Beta => &e.beta,
            Exponent::Alpha => &e.alpha,
            Exponent::AlphaLoc => &e.alpha_loc,
            Exponent::Zeta => &e.zeta,
            Exponent::Lambda => &e.lambda,
            Exponent::DfFront => &e.df_front,
            Exponent::DfColony => &e.df_colony,
            Exponent::Df => match e.df_front {
                Estimate::Measured(_) => &e.df_front,
                Estimate::Undefined { .. } => &e.df_colony,
            },
        }
    }
}

impl Exponents {
    /// Every exponent with its name, in the order of the reports ([`Exponent::ALL`]).
    pub fn named(&self) -> [(&'static str, &Estimate); 8] {
        Exponent::ALL.map(|x| (x.name(), x.of(self)))
    }
}
