//! Universality classes and anomalous-roughening flags.

use crate::estimate::{Exponent, Exponents};
use serde::Serialize;

/// Reference exponents of a universality class in 1+1 dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassExponents {
    /// Name.
    pub name: &'static str,
    /// Global roughness exponent alpha.
    pub alpha: f64,
    /// Local roughness exponent alpha_loc.
    pub alpha_loc: f64,
    /// Growth exponent beta.
    pub beta: f64,
}

impl ClassExponents {
    /// The class's value of an exponent; `None` for those it does not fix (all but alpha,
    /// alpha_loc and beta).
    pub fn value(&self, x: Exponent) -> Option<f64> {
        match x {
            Exponent::Alpha => Some(self.alpha),
            Exponent::AlphaLoc => Some(self.alpha_loc),
            Exponent::Beta => Some(self.beta),
            _ => None,
        }
    }
}

/// The reference table: KPZ, qKPZ (the paper's Table III values), EW and linear MBE.
pub const CLASSES: [ClassExponents; 4] = [
    ClassExponents {
        name: "KPZ",
        alpha: 0.5,
        alpha_loc: 0.5,
        beta: 1.0 / 3.0,
    },
    ClassExponents {
        name: "qKPZ",
        alpha: 0.75,
        alpha_loc: 0.75,
        beta: 0.6,
    },
    ClassExponents {
        name: "EW",
        alpha: 0.5,
        alpha_loc: 0.5,
        beta: 0.25,
    },
    ClassExponents {
        name: "MBE",
        alpha: 1.5,
        alpha_loc: 1.0,
        beta: 0.375,
    },
];

/// How strict the comparison is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassifyOptions {
    /// A measured exponent x +- s agrees with a reference value c when
    /// |x - c| <= n_sigma * s + tolerance (default n_sigma = 2).
    pub n_sigma: f64,
    /// Absolute allowance for systematic (finite-size) corrections (default 0).
    pub tolerance: f64,
}

impl Default for ClassifyOptions {
    fn default() -> Self {
        Self {
            n_sigma: 2.0,
            tolerance: 0.0,
        }
    }
}

/// Comparison with one class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassComparison {
    /// The class.
    pub class: ClassExponents,
    /// Root-mean-square of (x - c) / sqrt(s^2 + tolerance^2) over the measured exponents.
    pub distance: f64,
    /// Whether every measured exponent agrees within n_sigma * s + tolerance.
    pub compatible: bool,
}

/// Result of the classification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Classification {
    /// The nearest compatible class, or "unclassified".
    pub class: String,
    /// The nearest class regardless of compatibility (None when nothing was measured).
    pub nearest: Option<String>,
    /// Exponents used (of alpha, alpha_loc, beta).
    pub used: Vec<String>,
    /// One row per reference class.
    pub table: Vec<ClassComparison>,
    /// Intrinsic anomalous roughening: alpha_loc < 1 and alpha > alpha_loc
    /// (each beyond n_sigma errors); None when alpha or alpha_loc is undefined.
    pub intrinsic_anomalous: Option<bool>,
    /// Super-roughening: alpha > 1 (beyond errors) and alpha_loc = 1 within
    /// errors; None when alpha or alpha_loc is undefined.
    pub super_roughening: Option<bool>,
    /// The options used.
    pub options: ClassifyOptions,
}

/// Compares measured alpha (from S(k)), alpha_loc and beta with [`CLASSES`].
pub fn classify(e: &Exponents, o: &ClassifyOptions) -> Classification {
    let alpha = e.alpha.value();
    let aloc = e.alpha_loc.value();
    let beta = e.beta.value();
    let mut used = Vec::new();
    for (n, v) in [("alpha", alpha), ("alpha_loc", aloc), ("beta", beta)] {
        if v.is_some() {
            used.push(n.to_string());
        }
    }
    let agree = |m: (f64, f64), c: f64| (m.0 - c).abs() <= o.n_sigma * m.1 + o.tolerance;
    let table: Vec<ClassComparison> = CLASSES
        .iter()
        .map(|c| {
            let mut d2 = 0.0;
            let mut k = 0;
            let mut ok = true;
            for (m, cv) in [(alpha, c.alpha), (aloc, c.alpha_loc), (beta, c.beta)] {
                if let Some(m) = m {
                    let s = (m.1 * m.1 + o.tolerance * o.tolerance).sqrt().max(1e-12);
                    d2 += ((m.0 - cv) / s).powi(2);
                    k += 1;
                    ok &= agree(m, cv);
                }
            }
            ClassComparison {
                class: *c,
                distance: if k > 0 {
                    (d2 / k as f64).sqrt()
                } else {
                    f64::INFINITY
                },
                compatible: k > 0 && ok,
            }
        })
        .collect();
    let nearest = if used.is_empty() {
        None
    } else {
        table
            .iter()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
            .map(|c| c.class.name.to_string())
    };
    let class = table
        .iter()
        .filter(|c| c.compatible)
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .map_or_else(|| "unclassified".to_string(), |c| c.class.name.to_string());
    let (intrinsic_anomalous, super_roughening) = match (alpha, aloc) {
        (Some(a), Some(l)) => {
            let sd = (a.1 * a.1 + l.1 * l.1).sqrt();
            let intrinsic = l.0 + o.n_sigma * l.1 < 1.0 && a.0 - l.0 > o.n_sigma * sd + o.tolerance;
            let sup = a.0 - o.n_sigma * a.1 > 1.0 && agree(l, 1.0);
            (Some(intrinsic), Some(sup))
        }
        _ => (None, None),
    };
    Classification {
        class,
        nearest,
        used,
        table,
        intrinsic_anomalous,
        super_roughening,
        options: *o,
    }
}
