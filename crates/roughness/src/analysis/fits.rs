//! The fits of the time series: the velocity, the growth exponents beta and lambda, the
//! two-regime fit of C(l), and the automatic windows and explicit windows' checks.

use super::curves::RunRows;
use super::{FitWindows, TimeCurves};
use crate::error::{Result, invalid};
use crate::estimate::{Curve, Estimate, TwoRegime, Window};
use crate::resample::{self, CurveSpec, Transform};
use crate::stats;

pub(super) fn fit_velocity(
    c: &Curve,
    rows: &[Vec<f64>],
    win: Option<(f64, f64)>,
    notes: &mut Vec<String>,
) -> Estimate {
    let n = c.x.len();
    let (t0, t1) = (c.x[0], c.x[n - 1]);
    let window = match win {
        Some((a, b)) => explicit_window(a, b),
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
pub(super) enum Growth {
    Beta,
    Lambda,
}

pub(super) fn fit_growth(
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
        Some((a, b)) => explicit_window(a, b),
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

pub(super) fn fit_two_regime(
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

pub(super) fn check_windows(w: &FitWindows) -> Result<()> {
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

/// Automatic growth-regime window (documented in the crate docs).
pub(super) fn auto_growth_window(c: &Curve, zero: f64) -> Option<(f64, f64, String)> {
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

/// The window the caller gave.
fn explicit_window(lo: f64, hi: f64) -> Window {
    Window {
        lo,
        hi,
        automatic: false,
        rule: "explicit".into(),
    }
}
