//! Fits of ensemble-averaged curves with errors from the spread between runs.
//!
//! Every fitted curve is a transform of an average over runs of per-run values (the mean
//! height, the squared width, C(l), S(k), the logarithm of a box count). Its exponent is the
//! slope of the straight line through the transformed ensemble average in the window; the error
//! of that slope is the delete-one jackknife over runs (the same average, transform and fit
//! without each run in turn), widened by [`student_factor`] to a 68 % interval; the goodness of fit is Hotelling's T^2 of the line with the
//! covariance of the curve's points estimated from the jackknife pseudo-values (for a plain
//! mean, the runs' own curves); and each run's own curve is fitted alone for the per-run
//! values.

use crate::estimate::{ErrorMethod, Estimate, Measurement, PerRun, TwoRegime, Window};
use crate::fit::{Goodness, LineFit, fit_broken_line, fit_line, line_test};

/// How the fitted curve is formed from an average of per-run values m.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Transform {
    /// y = m (lin–lin fits: the velocity).
    Identity,
    /// y = log10 m (C(l), S(k), C(1,t)).
    Log10,
    /// y = log10 sqrt m (widths from averaged squares).
    Log10Sqrt,
    /// y = m / ln 10 for an average of natural logarithms (box counts: the log10 of the
    /// geometric mean count).
    NaturalToLog10,
}

impl Transform {
    fn apply(self, m: f64) -> f64 {
        match self {
            Transform::Identity => m,
            Transform::Log10 => m.log10(),
            Transform::Log10Sqrt => 0.5 * m.log10(),
            Transform::NaturalToLog10 => m / std::f64::consts::LN_10,
        }
    }

    fn takes_log(self) -> bool {
        matches!(self, Transform::Log10 | Transform::Log10Sqrt)
    }
}

/// A curve to fit: abscissae, one row of values per run, and how to form and read the fit.
pub(crate) struct CurveSpec<'a> {
    /// Name of the exponent (for reasons and notes).
    pub what: &'static str,
    /// The averaged quantity in words (for the zero-curve reason).
    pub quantity: &'static str,
    /// Abscissae of the curve's points.
    pub x: &'a [f64],
    /// Fit against log10 x (otherwise x).
    pub log_x: bool,
    /// rows[r][i]: run r's value at x[i].
    pub rows: &'a [Vec<f64>],
    /// How the fitted curve is formed from an average.
    pub transform: Transform,
    /// Averages at or below this are zero (no logarithm): a flat front.
    pub zero: f64,
    /// exponent = factor * slope + offset.
    pub factor: f64,
    /// See `factor`.
    pub offset: f64,
    /// The relation, in words.
    pub relation: &'a str,
    /// Time of the curve, for curves at one time.
    pub at_time: Option<f64>,
}

/// The curve prepared for fitting: fit-variable x, the transformed ensemble average and the
/// transformed averages without each run, at the window's points where all of them exist.
pub(crate) struct Prepared {
    /// Fit-variable abscissae.
    pub x: Vec<f64>,
    /// Transformed ensemble average.
    pub y: Vec<f64>,
    /// Transformed averages without run j (empty for one run).
    pub without: Vec<Vec<f64>>,
    /// Indices into the spec's x of the points kept.
    pub index: Vec<usize>,
    /// Points in the window.
    pub in_window: usize,
    /// Points in the window whose average is zero (or below `zero`).
    pub zeros: usize,
    /// Points in the window left out (zeros and points that vanish without one run).
    pub dropped: usize,
}

impl CurveSpec<'_> {
    /// The window's points with values, transformed.
    pub fn prepare(&self, lo: f64, hi: f64) -> Prepared {
        let nr = self.rows.len();
        let ok = |m: f64| m.is_finite() && (!self.transform.takes_log() || m > self.zero);
        let (mut x, mut y, mut index) = (Vec::new(), Vec::new(), Vec::new());
        let mut without = vec![Vec::new(); if nr >= 2 { nr } else { 0 }];
        let (mut in_window, mut zeros, mut dropped) = (0, 0, 0);
        for (i, &xi) in self.x.iter().enumerate() {
            if !(xi >= lo && xi <= hi) || (self.log_x && xi <= 0.0) {
                continue;
            }
            in_window += 1;
            let sum: f64 = self.rows.iter().map(|r| r[i]).sum();
            let m = sum / nr as f64;
            if !ok(m) {
                zeros += 1;
                dropped += 1;
                continue;
            }
            let mj: Vec<f64> = if nr >= 2 {
                self.rows
                    .iter()
                    .map(|r| (sum - r[i]) / (nr - 1) as f64)
                    .collect()
            } else {
                Vec::new()
            };
            if !mj.iter().all(|&v| ok(v)) {
                dropped += 1;
                continue;
            }
            x.push(if self.log_x { xi.log10() } else { xi });
            y.push(self.transform.apply(m));
            for (j, v) in mj.into_iter().enumerate() {
                without[j].push(self.transform.apply(v));
            }
            index.push(i);
        }
        Prepared {
            x,
            y,
            without,
            index,
            in_window,
            zeros,
            dropped,
        }
    }

    /// Each run's own exponent from its curve alone at the kept points.
    fn per_run(&self, p: &Prepared) -> PerRun {
        let values = self
            .rows
            .iter()
            .map(|r| {
                let (mut x, mut y) = (Vec::new(), Vec::new());
                for (k, &i) in p.index.iter().enumerate() {
                    let v = r[i];
                    if v.is_finite() && (!self.transform.takes_log() || v > self.zero) {
                        x.push(p.x[k]);
                        y.push(self.transform.apply(v));
                    }
                }
                fit_line(&x, &y, None)
                    .ok()
                    .map(|f| self.factor * f.slope + self.offset)
            })
            .collect();
        PerRun::new(values)
    }

    /// Fits the curve in `window`: the exponent, its jackknife error, the goodness of fit and
    /// the per-run values; or why it is undefined.
    pub fn estimate(&self, window: Window, notes: &mut Vec<String>) -> Estimate {
        let what = self.what;
        let p = self.prepare(window.lo, window.hi);
        if p.in_window > 0 && p.zeros == p.in_window {
            return Estimate::undefined(zero_reason(what, self.quantity));
        }
        if p.dropped > 0 {
            notes.push(format!(
                "{what}: {} of the {} point(s) in the window left out of the fit ({} with an average of zero, the rest zero without one of the runs)",
                p.dropped, p.in_window, p.zeros
            ));
        }
        let fit = match fit_line(&p.x, &p.y, None) {
            Ok(f) => f,
            Err(e) => {
                return Estimate::undefined(format!(
                    "{what} undefined: {e} (window [{}, {}])",
                    window.lo, window.hi
                ));
            }
        };
        let nr = self.rows.len();
        let (error, error_method) = if nr >= 2 {
            let slopes: Vec<f64> = p
                .without
                .iter()
                .filter_map(|y| fit_line(&p.x, y, None).ok().map(|f| f.slope))
                .collect();
            if slopes.len() != nr {
                return Estimate::undefined(format!(
                    "{what} undefined: the fit fails without one of the runs (window [{}, {}])",
                    window.lo, window.hi
                ));
            }
            (
                self.factor.abs() * jackknife_error(&slopes),
                ErrorMethod::Jackknife { runs: nr },
            )
        } else {
            (
                self.factor.abs() * fit.slope_err,
                ErrorMethod::SingleRunResidual,
            )
        };
        let goodness = if nr >= 2 {
            let pseudo = pseudo_values(&p.y, &p.without);
            line_test(&p.x, &p.y, &pseudo)
        } else {
            Goodness::NotTested {
                reason: "one run: the covariance of the curve's points cannot be estimated".into(),
            }
        };
        let p_value_independent = independent_p(&p);
        Estimate::Measured(Box::new(Measurement {
            value: self.factor * fit.slope + self.offset,
            error,
            error_method,
            p_value: goodness.p_value(),
            goodness,
            p_value_independent,
            per_run: self.per_run(&p),
            fit,
            window,
            at_time: self.at_time,
            relation: self.relation.to_string(),
            points_dropped: p.dropped,
        }))
    }
}

/// The half-width of the central 68.27 % interval (one normal sigma) of Student's t with
/// `runs - 1` degrees of freedom, in standard errors: 1.059 for 10 runs, 1.142 for 5, 1.321
/// for 3, 1 in the limit. An estimate's error is its jackknife standard error times this
/// factor, so that the one-error interval covers the true value 68 % of the time however few
/// the runs: the standard error itself comes from the runs' spread, with `runs - 1` degrees of
/// freedom, and plus or minus one of it covers 66 % with 10 runs and 61 % with 4. 1 for fewer
/// than 2 runs (no spread).
pub fn student_factor(runs: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    if runs < 2 {
        return 1.0;
    }
    // the normal distribution's mass within one sigma of the mean
    const ONE_SIGMA: f64 = 0.682_689_492_137_085_9;
    StudentsT::new(0.0, 1.0, (runs - 1) as f64)
        .map(|t| t.inverse_cdf(0.5 + ONE_SIGMA / 2.0))
        .unwrap_or(1.0)
}

/// The reported error of an estimate from the R estimates without one run each: the jackknife
/// standard error times [`student_factor`]`(R)`.
pub(crate) fn jackknife_error(values: &[f64]) -> f64 {
    jackknife_se(values) * student_factor(values.len())
}

/// Standard error of the delete-one jackknife from the R estimates without one run each.
pub(crate) fn jackknife_se(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    if values.len() < 2 {
        return 0.0;
    }
    let m = values.iter().sum::<f64>() / n;
    ((n - 1.0) / n * values.iter().map(|v| (v - m) * (v - m)).sum::<f64>()).sqrt()
}

/// Jackknife pseudo-values R y - (R - 1) y_(-j) of every point, one curve per run.
pub(crate) fn pseudo_values(y: &[f64], without: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let r = without.len() as f64;
    without
        .iter()
        .map(|w| {
            y.iter()
                .zip(w)
                .map(|(a, b)| r * a - (r - 1.0) * b)
                .collect()
        })
        .collect()
}

/// chi^2 p-value of the weighted line with each point's jackknife standard error, the points
/// treated as independent (for comparison with the convention that does so).
fn independent_p(p: &Prepared) -> Option<f64> {
    if p.without.len() < 2 {
        return None;
    }
    let se: Vec<f64> = (0..p.y.len())
        .map(|i| {
            let v: Vec<f64> = p.without.iter().map(|w| w[i]).collect();
            jackknife_se(&v)
        })
        .collect();
    fit_line(&p.x, &p.y, Some(&se)).ok().and_then(|f| f.p_value)
}

/// The two-regime (broken-line) fit of a prepared log–log curve, with jackknife errors of both
/// slopes and of the crossover.
pub(crate) fn two_regime(p: &Prepared, window: Window, at_time: f64, nr: usize) -> TwoRegime {
    let f = match fit_broken_line(&p.x, &p.y, None) {
        Ok(f) => f,
        Err(e) => {
            return TwoRegime::Undefined {
                reason: format!("two-regime fit undefined: {e}"),
            };
        }
    };
    let (e1, e2, ec, method) = if nr >= 2 {
        let fits: Vec<_> = p
            .without
            .iter()
            .filter_map(|y| fit_broken_line(&p.x, y, None).ok())
            .collect();
        if fits.len() != nr {
            return TwoRegime::Undefined {
                reason: "two-regime fit undefined: the fit fails without one of the runs".into(),
            };
        }
        let s1: Vec<f64> = fits.iter().map(|f| f.slope1).collect();
        let s2: Vec<f64> = fits.iter().map(|f| f.slope2).collect();
        let xc: Vec<f64> = fits.iter().map(|f| f.x_cross).collect();
        (
            jackknife_error(&s1),
            jackknife_error(&s2),
            Some(jackknife_error(&xc)),
            ErrorMethod::Jackknife { runs: nr },
        )
    } else {
        (
            f.slope1_err,
            f.slope2_err,
            None,
            ErrorMethod::SingleRunResidual,
        )
    };
    let window = Window {
        lo: p.x.first().map_or(window.lo, |v| 10f64.powf(*v)),
        hi: p.x.last().map_or(window.hi, |v| 10f64.powf(*v)),
        ..window
    };
    TwoRegime::Measured {
        zeta_small: f.slope1 / 2.0,
        zeta_small_err: e1 / 2.0,
        zeta_large: f.slope2 / 2.0,
        zeta_large_err: e2 / 2.0,
        crossover: 10f64.powf(f.x_cross),
        crossover_interval: (10f64.powf(f.x_cross_lo), 10f64.powf(f.x_cross_hi)),
        crossover_log10_err: ec,
        error_method: method,
        fit: Box::new(f),
        window,
        at_time,
    }
}

/// Why an exponent is undefined on a zero curve.
pub(crate) fn zero_reason(what: &str, quantity: &str) -> String {
    format!(
        "{what} undefined: {quantity} is zero (a flat front, e.g. a straight line or a perfect circle) throughout the window, so there is no power law to fit"
    )
}

/// Slope of the plain least-squares line (for window rules), if defined.
pub(crate) fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    fit_line(x, y, None).ok().map(|f: LineFit| f.slope)
}
