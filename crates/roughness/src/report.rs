//! Human summary and JSON report of an [`Analysis`].

use crate::analysis::{Analysis, Estimate, TwoRegime};
use crate::classify::CLASSES;
use serde_json::{Value, json};

fn fmt_est(e: &Estimate) -> (String, String, String) {
    match e {
        Estimate::Measured(m) => (
            format!("{:.4} ± {:.4}", m.value, m.error),
            m.fit
                .p_value
                .map_or("n/a (unweighted)".into(), |p| format!("{p:.3}")),
            format!(
                "[{:.4}, {:.4}]{}",
                m.window.lo,
                m.window.hi,
                if m.window.automatic { " auto" } else { "" }
            ),
        ),
        Estimate::Undefined { .. } => ("undefined".into(), "-".into(), "-".into()),
    }
}

impl Analysis {
    /// The content of `exponents.json`: every exponent with error, fit
    /// (chi^2, dof, p-value), window and number of runs, the two-regime
    /// fit, the classification, the notes and the extraction report.
    pub fn exponents_json(&self, input: &str) -> Value {
        json!({
            "input": input,
            "geometry": self.geometry,
            "periodic": self.periodic,
            "n_runs": self.n_runs,
            "runs": self.runs,
            "n_times": self.series.width.x.len(),
            "weighted_fits": self.weighted,
            "error_bars": if self.weighted { "standard error of the mean over runs" } else { "none (single run): unweighted fits, errors from residual scatter" },
            "analysis_time": self.analysis_time,
            "detrend": self.detrend,
            "notes": self.notes,
            "exponents": self.exponents,
            "classification": self.classification,
            "extraction": self.extraction,
        })
    }

    /// A short table of every exponent beside the KPZ, qKPZ, EW and MBE values,
    /// followed by the classification and the notes.
    pub fn summary_table(&self) -> String {
        let e = &self.exponents;
        let cls = |f: fn(&crate::ClassExponents) -> f64| -> Vec<String> {
            CLASSES.iter().map(|c| format!("{:.3}", f(c))).collect()
        };
        let none = || vec!["-".to_string(); CLASSES.len()];
        let rows: Vec<(&str, &Estimate, Vec<String>)> = vec![
            ("velocity", &e.velocity, none()),
            ("beta", &e.beta, cls(|c| c.beta)),
            ("alpha (S(k))", &e.alpha, cls(|c| c.alpha)),
            ("alpha_loc", &e.alpha_loc, cls(|c| c.alpha_loc)),
            ("zeta", &e.zeta, none()),
            ("lambda", &e.lambda, none()),
            ("d_f front", &e.df_front, none()),
            ("d_f colony", &e.df_colony, none()),
        ];
        let mut s = format!(
            "{} fronts, {} run(s), {} time(s); fits at t = {}; {}\n",
            self.geometry,
            self.n_runs,
            self.series.width.x.len(),
            self.analysis_time,
            if self.weighted {
                "weighted fits (sigma = standard error over runs)"
            } else {
                "SINGLE RUN: no error bars, unweighted fits"
            }
        );
        s.push_str(&format!(
            "{:<13} {:>22} {:>17} {:>27}",
            "exponent", "value", "p-value", "window"
        ));
        for c in CLASSES.iter() {
            s.push_str(&format!(" {:>6}", c.name));
        }
        s.push('\n');
        for (name, est, refs) in rows {
            let (v, p, w) = fmt_est(est);
            s.push_str(&format!("{name:<13} {v:>22} {p:>17} {w:>27}"));
            for r in refs {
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
        for (name, est) in [
            ("velocity", &e.velocity),
            ("beta", &e.beta),
            ("alpha", &e.alpha),
            ("alpha_loc", &e.alpha_loc),
            ("zeta", &e.zeta),
            ("lambda", &e.lambda),
            ("d_f front", &e.df_front),
            ("d_f colony", &e.df_colony),
        ] {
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
