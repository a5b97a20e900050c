//! Human summary and JSON report of an [`Analysis`].

use crate::analysis::Analysis;
use crate::classify::CLASSES;
use crate::estimate::{ErrorMethod, Estimate, Exponent, TwoRegime};
#[cfg(feature = "json")]
use serde_json::{Value, json};

fn fmt_est(e: &Estimate) -> [String; 4] {
    match e {
        Estimate::Measured(m) => [
            format!("{:.4} ± {:.4}", m.value, m.error),
            m.p_value.map_or("n/a".into(), |p| format!("{p:.3}")),
            match (m.per_run.mean, m.per_run.se) {
                (Some(a), Some(b)) => format!("{a:.4} ± {b:.4}"),
                (Some(a), None) => format!("{a:.4}"),
                _ => "-".into(),
            },
            format!(
                "[{:.4}, {:.4}]{}",
                m.window.lo,
                m.window.hi,
                if m.window.automatic { " auto" } else { "" }
            ),
        ],
        Estimate::Undefined { .. } => ["undefined".into(), "-".into(), "-".into(), "-".into()],
    }
}

/// The name of an exponent in the summary table: the structure factor's alpha is told from the
/// local one.
fn summary_name(x: Exponent) -> &'static str {
    match x {
        Exponent::Alpha => "alpha (S(k))",
        other => other.name(),
    }
}

/// What the error bars are, in words.
#[cfg(feature = "json")]
pub(crate) fn error_bars_text(a: &Analysis) -> String {
    match a.error_method {
        ErrorMethod::Jackknife { runs } => format!(
            "the spread between the {runs} runs: delete-one jackknife of the whole estimate (average over runs, fit of the averaged curve), its standard error times {:.3}, Student's t factor for {} degrees of freedom, so that plus or minus one error is a 68 % interval; for the velocity the standard error equals that of the runs' own fitted velocities", crate::student_factor(runs), runs.saturating_sub(1)
        ),
        ErrorMethod::SingleRunResidual => "one run: no spread between runs; each error is the residual scatter of the fit, which treats the curve's points as independent and understates the error".into(),
    }
}

/// How the p-values are obtained, in words.
#[cfg(feature = "json")]
pub(crate) const P_VALUES_TEXT: &str = "goodness of the straight line by Hotelling's T^2 with the covariance of the curve's points estimated across runs (jackknife pseudo-values), F(q, R - q) with q = points - 2; at most R - 1 points of a window, evenly spaced, enter the test; none with fewer than 4 runs. p_value_independent is the chi^2 p-value that treats the points as independent, for comparison only";

impl Analysis {
    /// The content of `exponents.json`: every exponent with error, fit
    /// (chi^2, dof, p-value), window and number of runs, the two-regime
    /// fit, the classification, the notes and the extraction report.
    #[cfg(feature = "json")]
    pub fn exponents_json(&self, input: &str) -> Value {
        json!({
            "input": input,
            "geometry": self.geometry,
            "periodic": self.periodic,
            "n_runs": self.n_runs,
            "runs": self.runs,
            "n_times": self.series.width.x.len(),
            "error_bars": error_bars_text(self),
            "error_method": self.error_method,
            "p_values": P_VALUES_TEXT,
            "fits": "unweighted least squares of the ensemble-averaged curve in the window (log10-log10; lin-lin for the velocity); per_run holds each run's own fit of its own curve",
            "analysis_time": self.analysis_time,
            "detrend": self.detrend,
            "notes": self.notes,
            "exponents": self.exponents,
            "classification": self.classification,
            "extraction": self.extraction,
            "fluctuations": self.fluctuations,
        })
    }

    /// A short table of every exponent beside the KPZ, qKPZ, EW and MBE values,
    /// followed by the classification and the notes.
    pub fn summary_table(&self) -> String {
        let e = &self.exponents;
        let mut s = format!(
            "{} fronts, {} run(s), {} time(s); fits at t = {}; errors: {}; p: {}\n",
            self.geometry,
            self.n_runs,
            self.series.width.x.len(),
            self.analysis_time,
            match self.error_method {
                ErrorMethod::Jackknife { runs } => format!("jackknife over {runs} runs"),
                ErrorMethod::SingleRunResidual =>
                    "SINGLE RUN, no spread between runs (residual scatter only)".into(),
            },
            if self.n_runs >= crate::fit::MIN_RUNS_FOR_TEST {
                "Hotelling T^2, covariance of the points across runs"
            } else {
                "none (needs at least 4 runs)"
            }
        );
        s.push_str(&format!(
            "{:<13} {:>22} {:>8} {:>22} {:>27}",
            "exponent", "value ± error", "p-value", "per-run mean ± se", "window"
        ));
        for c in CLASSES.iter() {
            s.push_str(&format!(" {:>6}", c.name));
        }
        s.push('\n');
        for x in Exponent::ALL {
            let [v, p, pr, w] = fmt_est(x.of(e));
            let name = summary_name(x);
            s.push_str(&format!("{name:<13} {v:>22} {p:>8} {pr:>22} {w:>27}"));
            for c in CLASSES.iter() {
                let r = c.value(x).map_or("-".to_string(), |v| format!("{v:.3}"));
                s.push_str(&format!(" {r:>6}"));
            }
            s.push('\n');
        }
        match &e.zeta_two_regime {
            TwoRegime::Measured { zeta_small, zeta_small_err, zeta_large, zeta_large_err, crossover, crossover_interval, .. } => s.push_str(&format!(
                "two-regime C(l): zeta = {zeta_small:.3} ± {zeta_small_err:.3} below l_c = {crossover:.4} [{:.4}, {:.4}], {zeta_large:.3} ± {zeta_large_err:.3} above\n",
                crossover_interval.0, crossover_interval.1
            )),
            TwoRegime::Undefined { reason } => s.push_str(&format!("two-regime C(l): {reason}\n")),
        }
        if let Some(d) = &self.fluctuations.at_analysis_time {
            let ve = |v: &crate::distribution::ValueError| match v.error {
                Some(e) => format!("{:.3} ± {:.3}", v.value, e),
                None => format!("{:.3}", v.value),
            };
            let refs: Vec<String> = d
                .references
                .iter()
                .map(|r| format!("{} {:.4} / {:.4}", r.name, r.skewness, r.excess_kurtosis))
                .collect();
            s.push_str(&format!(
                "fluctuations at t = {}: skewness {}, excess kurtosis {} ({})\n",
                d.t,
                ve(&d.skewness),
                ve(&d.excess_kurtosis),
                refs.join("; ")
            ));
        }
        let c = &self.classification;
        s.push_str(&format!(
            "class: {} (nearest: {}; compared on {}; within {} sigma + {})\n",
            c.class,
            c.nearest.as_deref().unwrap_or("-"),
            if c.used.is_empty() {
                "nothing".to_string()
            } else {
                c.used.join(", ")
            },
            c.options.n_sigma,
            c.options.tolerance
        ));
        let flag = |f: Option<bool>| match f {
            Some(true) => "yes",
            Some(false) => "no",
            None => "undetermined",
        };
        s.push_str(&format!(
            "intrinsic anomalous roughening: {}; super-roughening: {}\n",
            flag(c.intrinsic_anomalous),
            flag(c.super_roughening)
        ));
        if let Some(x) = &self.extraction {
            s.push_str(&format!(
                "front extraction: {} of {} bins empty and filled (worst front {:.1}%)\n",
                x.filled_bins,
                x.total_bins,
                100.0 * x.worst_fraction
            ));
        }
        for (name, est) in e.named() {
            if let Estimate::Undefined { reason } = est {
                s.push_str(&format!("note: {name}: {reason}\n"));
            }
        }
        for n in &self.notes {
            s.push_str(&format!("note: {n}\n"));
        }
        s
    }
}
