//! The plots of a study: the mean front position with the velocity's fit, the successive
//! fronts of one replicate, and the composition of a mixed colony's front.

use super::curves::series_of;
use super::{FitLine, Plot, Series};
use crate::analysis::Analysis;
use crate::composition::{FrontComposition, Spread};
use crate::estimate::Estimate;
use crate::front::{FrontEnsemble, Geometry};

/// ⟨h⟩(t) (⟨R⟩(t) for radial fronts) averaged over the runs, with the standard errors and the
/// velocity's fitted line, the velocity and its error in the title.
pub fn velocity_plot(a: &Analysis) -> Plot {
    let h = if a.geometry == Geometry::Linear {
        "⟨h⟩"
    } else {
        "⟨R⟩"
    };
    let mut fits = Vec::new();
    let mut title = format!("{h}(t) and the front velocity");
    if let Estimate::Measured(m) = &a.exponents.velocity {
        title = format!("{h}(t): v = {:.3} ± {:.3}", m.value, m.error);
        fits.push(FitLine {
            label: format!("fit, v = {:.3}", m.value),
            x_range: (m.window.lo, m.window.hi),
            slope: m.fit.slope,
            intercept: m.fit.intercept,
            broken: None,
            style: None,
        });
    }
    Plot {
        title,
        x_label: "t".into(),
        y_label: h.into(),
        log_x: false,
        log_y: false,
        series: vec![series_of(
            &a.series.mean_height,
            format!("{h}(t), {} runs", a.n_runs),
            false,
        )],
        fits,
    }
}

/// The fronts of the first run at successive times, overlaid: about eight of the times, evenly
/// spaced, and the last; x–h for linear fronts, x–y about the centre of mass for radial ones
/// (each closed).
pub fn fronts_plot(fronts: &FrontEnsemble) -> Plot {
    let snaps = fronts.snapshots();
    let pick = (snaps.len() / 8).max(1);
    let mut series = Vec::new();
    for (i, s) in snaps.iter().enumerate() {
        if i % pick != 0 && i + 1 != snaps.len() {
            continue;
        }
        let f = &s.fronts[0];
        let points: Vec<(f64, f64, f64)> = match fronts.geometry() {
            Geometry::Linear => f
                .iter()
                .enumerate()
                .map(|(j, h)| (s.origin + j as f64 * s.step, *h, 0.0))
                .collect(),
            Geometry::Radial => f
                .iter()
                .enumerate()
                .chain(std::iter::once((0, &f[0])))
                .map(|(j, r)| {
                    let th = s.origin + j as f64 * s.step;
                    (r * th.cos(), r * th.sin(), 0.0)
                })
                .collect(),
        };
        series.push(Series {
            label: format!("t = {:.2}", s.t),
            points,
            line: true,
        });
    }
    let (xl, yl) = match fronts.geometry() {
        Geometry::Linear => ("x", "h"),
        Geometry::Radial => ("x - x_cm", "y - y_cm"),
    };
    Plot {
        title: format!("successive fronts of replicate {}", fronts.runs()[0]),
        x_label: xl.into(),
        y_label: yl.into(),
        log_x: false,
        log_y: false,
        series,
        fits: Vec::new(),
    }
}

/// The shares of the front and of the cells of each type over time, from
/// [`crate::front_composition`], with their errors.
pub fn composition_plot(c: &FrontComposition) -> Plot {
    let mut series = Vec::new();
    for kind in &c.types {
        let rows = || c.rows.iter().filter(move |r| &r.kind == kind);
        let point = |s: &Spread, t: f64| (t, s.mean, s.error.unwrap_or(0.0));
        series.push(Series {
            label: format!("{kind}: share of the front"),
            points: rows().map(|r| point(&r.front_share, r.t)).collect(),
            line: true,
        });
        series.push(Series {
            label: format!("{kind}: share of the cells"),
            points: rows().map(|r| point(&r.cell_share, r.t)).collect(),
            line: false,
        });
    }
    Plot {
        title: "the front's composition by cell type".into(),
        x_label: "t".into(),
        y_label: "share".into(),
        log_x: false,
        log_y: false,
        series,
        fits: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::front::Snapshot;
    use crate::{AnalysisOptions, analyze};

    /// Two runs of a linear front of 16 points rising at 2 per unit time, at t = 1..=n.
    fn rising(n: usize) -> FrontEnsemble {
        let snaps = (1..=n)
            .map(|t| {
                let t = t as f64;
                let front = |p: f64| -> Vec<f64> {
                    (0..16).map(|x| 2.0 * t + (x as f64 + p).sin()).collect()
                };
                Snapshot {
                    t,
                    origin: 0.5,
                    step: 2.0,
                    fronts: vec![front(0.0), front(1.0)],
                }
            })
            .collect();
        FrontEnsemble::new(Geometry::Linear, true, vec!["7".into(), "8".into()], snaps).unwrap()
    }

    #[test]
    fn the_velocity_plot_shows_the_fit_and_its_value() {
        let a = analyze(&rising(20), None, &AnalysisOptions::default()).unwrap();
        let p = velocity_plot(&a);
        assert_eq!(p.title, "⟨h⟩(t): v = 2.000 ± 0.000");
        assert_eq!(
            (p.y_label.as_str(), p.log_x, p.log_y),
            ("⟨h⟩", false, false)
        );
        assert_eq!(p.series.len(), 1);
        assert_eq!(p.series[0].label, "⟨h⟩(t), 2 runs");
        assert_eq!(p.series[0].points.len(), 20);
        let (t, h, _) = p.series[0].points[4];
        assert_eq!(t, 5.0);
        assert!((h - a.series.mean_height.y[4]).abs() < 1e-12);
        assert_eq!(p.fits.len(), 1);
        assert!((p.fits[0].slope - 2.0).abs() < 1e-9, "{:?}", p.fits[0]);
    }

    #[test]
    fn the_fronts_plot_overlays_about_eight_times_and_the_last() {
        let p = fronts_plot(&rising(20));
        let labels: Vec<&str> = p.series.iter().map(|s| s.label.as_str()).collect();
        // every second of 20 times (20 / 8 = 2), and the last
        assert_eq!(
            labels,
            [
                "t = 1.00",
                "t = 3.00",
                "t = 5.00",
                "t = 7.00",
                "t = 9.00",
                "t = 11.00",
                "t = 13.00",
                "t = 15.00",
                "t = 17.00",
                "t = 19.00",
                "t = 20.00"
            ]
        );
        assert_eq!(p.title, "successive fronts of replicate 7");
        let first = &p.series[0].points;
        assert_eq!(first.len(), 16);
        assert_eq!(first[1], (2.5, 2.0 + 1f64.sin(), 0.0));
        assert!(p.series.iter().all(|s| s.line));
    }
}
