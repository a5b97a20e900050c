//! The plots of an analysis's curves, each with its fitted line.

use super::{COLORS, FitLine, Plot, Series, fmt_tick, render};
use crate::analysis::Analysis;
use crate::error::{Result, RoughnessError};
use crate::estimate::{Curve, Estimate, TwoRegime};
use std::path::{Path, PathBuf};

/// A curve as a series: its points with their standard errors (none for a single run).
pub(super) fn series_of(c: &Curve, label: String, line: bool) -> Series {
    Series {
        label,
        points: (0..c.x.len())
            .map(|i| (c.x[i], c.y[i], c.se.as_ref().map_or(0.0, |s| s[i])))
            .collect(),
        line,
    }
}

/// The fitted line of a measured exponent, its value and error in the label.
fn fit_of(e: &Estimate, label: &str) -> Option<FitLine> {
    let m = e.measured()?;
    Some(FitLine {
        label: format!("{label} = {:.3} ± {:.3}", m.value, m.error),
        x_range: (m.window.lo, m.window.hi),
        slope: m.fit.slope,
        intercept: m.fit.intercept,
        broken: None,
        style: None,
    })
}

fn pick_times(a: &Analysis) -> Vec<usize> {
    // at most 4 curves: early, middle, late and the analysis time
    let n = a.curves.len();
    if n <= 4 {
        return (0..n).collect();
    }
    let mut v = vec![0, n / 2, n - 1];
    if let Some(i) = a.curves.iter().position(|c| c.t == a.analysis_time) {
        v.push(i);
    }
    v.sort_unstable();
    v.dedup();
    v
}

/// The skewness and excess kurtosis of h - <h> over time beside the Tracy–Widom and Gaussian
/// values, and the normalised covariance against l / xi at the curve times.
fn fluctuation_plots(a: &Analysis) -> Vec<(&'static str, Plot)> {
    let f = &a.fluctuations;
    let mut out = Vec::new();
    if f.skewness.x.len() >= 2 {
        let (t0, t1) = (f.skewness.x[0], f.skewness.x[f.skewness.x.len() - 1]);
        let sign = f
            .at_analysis_time
            .as_ref()
            .map_or(1.0, |d| if d.skewness.value < 0.0 { -1.0 } else { 1.0 });
        let mut fits = Vec::new();
        for r in crate::distribution::REFERENCE_DISTRIBUTIONS.iter().take(2) {
            let short = r.name.split(" (").next().unwrap_or(r.name);
            let dashed = !short.ends_with("GOE");
            let [b, rr] = [COLORS[0], COLORS[1]].map(|c| [c.0, c.1, c.2]);
            fits.push(FitLine {
                label: format!("{short}: skewness {:+.4}", sign * r.skewness),
                x_range: (t0, t1),
                slope: 0.0,
                intercept: sign * r.skewness,
                broken: None,
                style: Some((b, dashed)),
            });
            fits.push(FitLine {
                label: format!("{short}: excess kurtosis {:.4}", r.excess_kurtosis),
                x_range: (t0, t1),
                slope: 0.0,
                intercept: r.excess_kurtosis,
                broken: None,
                style: Some((rr, dashed)),
            });
        }
        out.push((
            "fluctuations",
            Plot {
                title: "One-point distribution of h - <h>".into(),
                x_label: "t".into(),
                y_label: "skewness, excess kurtosis".into(),
                log_x: t0 > 0.0,
                log_y: false,
                series: vec![
                    series_of(&f.skewness, "skewness".into(), true),
                    series_of(&f.excess_kurtosis, "excess kurtosis".into(), true),
                ],
                fits,
            },
        ));
    }
    let rescaled: Vec<Series> = f
        .covariance
        .iter()
        .filter_map(|c| {
            let xi = c.correlation_length?;
            let n = c.normalised.x.len();
            Some(Series {
                label: format!("t = {}, xi = {}", fmt_tick(c.t), fmt_tick(xi)),
                points: (0..n)
                    .filter(|&i| c.normalised.x[i] <= 4.0 * xi)
                    .map(|i| {
                        (
                            c.normalised.x[i] / xi,
                            c.normalised.y[i],
                            c.normalised.se.as_ref().map_or(0.0, |s| s[i]),
                        )
                    })
                    .collect(),
                line: true,
            })
        })
        .collect();
    if !rescaled.is_empty() {
        out.push((
            "covariance",
            Plot {
                title: "Covariance of h - <h>, rescaled by its correlation length".into(),
                x_label: "l / xi(t)".into(),
                y_label: "<dh(x+l) dh(x)> / <dh^2>".into(),
                log_x: false,
                log_y: false,
                series: rescaled,
                fits: Vec::new(),
            },
        ));
    }
    out
}

/// Writes every plot of an analysis into `dir` (SVG and PNG each):
/// `width` (W(t), beta), `mean_height` (velocity), `step_height` (lambda),
/// `local_width` (alpha_loc), `correlation` (zeta and the two-regime fit),
/// `structure_factor` (alpha), `box_counts` (d_f), `fluctuations` (skewness and excess
/// kurtosis of h − ⟨h⟩ over time) and `covariance` (its normalised covariance against l / xi).
pub fn write_plots(a: &Analysis, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| RoughnessError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let h = if a.geometry == crate::Geometry::Radial {
        "<R>"
    } else {
        "<h>"
    };
    let lat = if a.geometry == crate::Geometry::Radial {
        "arc length l"
    } else {
        "l"
    };
    let mut plots = Vec::new();
    plots.push((
        "width",
        Plot {
            title: "Global width W(L,t)".into(),
            x_label: "t".into(),
            y_label: "W".into(),
            log_x: true,
            log_y: true,
            series: vec![series_of(&a.series.width, "W(L,t)".into(), false)],
            fits: fit_of(&a.exponents.beta, "beta").into_iter().collect(),
        },
    ));
    plots.push((
        "mean_height",
        Plot {
            title: format!("Mean front position {h}(t)"),
            x_label: "t".into(),
            y_label: h.into(),
            log_x: false,
            log_y: false,
            series: vec![series_of(&a.series.mean_height, format!("{h}(t)"), false)],
            fits: fit_of(&a.exponents.velocity, "v").into_iter().collect(),
        },
    ));
    plots.push((
        "step_height",
        Plot {
            title: "Step height C(1,t)".into(),
            x_label: "t".into(),
            y_label: "C(1,t)".into(),
            log_x: true,
            log_y: true,
            series: vec![series_of(&a.series.step_height, "C(1,t)".into(), false)],
            fits: fit_of(&a.exponents.lambda, "lambda").into_iter().collect(),
        },
    ));
    let times = pick_times(a);
    let mk = |pick: fn(&crate::analysis::TimeCurves) -> &Curve| -> Vec<Series> {
        times
            .iter()
            .map(|&i| {
                series_of(
                    pick(&a.curves[i]),
                    format!("t = {}", fmt_tick(a.curves[i].t)),
                    true,
                )
            })
            .collect()
    };
    plots.push((
        "local_width",
        Plot {
            title: "Local width w(l,t)".into(),
            x_label: lat.into(),
            y_label: "w(l,t)".into(),
            log_x: true,
            log_y: true,
            series: mk(|c| &c.local_width),
            fits: fit_of(&a.exponents.alpha_loc, "alpha_loc")
                .into_iter()
                .collect(),
        },
    ));
    let mut cf: Vec<FitLine> = fit_of(&a.exponents.zeta, "zeta").into_iter().collect();
    if let TwoRegime::Measured {
        fit,
        window,
        zeta_small,
        zeta_large,
        crossover,
        ..
    } = &a.exponents.zeta_two_regime
    {
        cf.push(FitLine {
            label: format!(
                "two regimes: zeta {:.2} / {:.2}, l_c = {}",
                zeta_small,
                zeta_large,
                fmt_tick(*crossover)
            ),
            x_range: (window.lo, window.hi),
            slope: fit.slope1,
            intercept: fit.y_cross,
            broken: Some((*crossover, fit.slope2)),
            style: None,
        });
    }
    plots.push((
        "correlation",
        Plot {
            title: "Height-height correlation C(l,t)".into(),
            x_label: lat.into(),
            y_label: "C(l,t)".into(),
            log_x: true,
            log_y: true,
            series: mk(|c| &c.correlation),
            fits: cf,
        },
    ));
    plots.push((
        "structure_factor",
        Plot {
            title: "Structure factor S(k,t) (log-binned)".into(),
            x_label: "k".into(),
            y_label: "S(k,t)".into(),
            log_x: true,
            log_y: true,
            series: mk(|c| &c.structure_binned),
            fits: fit_of(&a.exponents.alpha, "alpha")
                .map(|mut f| {
                    f.label = format!("{} (slope {:.3})", f.label, f.slope);
                    f
                })
                .into_iter()
                .collect(),
        },
    ));
    let mut bs = Vec::new();
    let mut bf = Vec::new();
    if let Some(b) = &a.box_counts_front {
        bs.push(series_of(&b.counts, "front curve".into(), true));
        bf.extend(fit_of(&a.exponents.df_front, "d_f front"));
    }
    if let Some(b) = &a.box_counts_colony {
        bs.push(series_of(&b.counts, "colony".into(), true));
        bf.extend(fit_of(&a.exponents.df_colony, "d_f colony"));
    }
    if !bs.is_empty() {
        plots.push((
            "box_counts",
            Plot {
                title: "Box counting N(eps)".into(),
                x_label: "box size eps".into(),
                y_label: "N(eps)".into(),
                log_x: true,
                log_y: true,
                series: bs,
                fits: bf,
            },
        ));
    }
    plots.extend(fluctuation_plots(a));
    let mut out = Vec::new();
    for (name, p) in plots {
        match render(&p, &dir.join(name)) {
            Ok(v) => out.extend(v),
            // a curve that is zero everywhere (flat front) has nothing to show on log axes
            Err(RoughnessError::Plot { message, .. })
                if message.contains("no positive finite data") => {}
            Err(e) => return Err(e),
        }
    }
    Ok(out)
}
