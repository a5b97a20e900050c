//! Box counting: the fractal dimension of the front (its curve) and of the colony (its point
//! set), box counts averaged over runs and fitted.

use super::curves::{Ctx, columns_mean_se, nearest_index};
use super::{AnalysisOptions, BoxCounts};
use crate::estimate::{Curve, Estimate, Window};
use crate::front::{FrontEnsemble, Geometry, PointEnsemble};
use crate::resample::{CurveSpec, Transform};
use crate::stats;

pub(super) fn box_sizes(a: f64, extent: f64, per_decade: usize) -> Vec<f64> {
    if !(a > 0.0 && extent > a) {
        return Vec::new();
    }
    let per = per_decade.max(1) as f64;
    let n = ((extent / 2.0 / a).log10() * per).floor().max(0.0) as usize;
    (0..=n).map(|i| a * 10f64.powf(i as f64 / per)).collect()
}

pub(super) fn counts_curve(rows: &[Vec<f64>], sizes: &[f64], ctx: &Ctx) -> Curve {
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

pub(super) fn front_box_counts(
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

pub(super) fn colony_box_counts(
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
pub(super) struct BoxCounted<'a> {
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

pub(super) fn bbox_min<'a>(pts: impl Iterator<Item = &'a [f64; 2]>) -> [f64; 2] {
    pts.fold([f64::INFINITY, f64::INFINITY], |m, p| {
        [m[0].min(p[0]), m[1].min(p[1])]
    })
}

pub(super) fn bbox_extent<'a>(pts: impl Iterator<Item = &'a [f64; 2]>) -> f64 {
    let (mut a, mut b) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        for k in 0..2 {
            a[k] = a[k].min(p[k]);
            b[k] = b[k].max(p[k]);
        }
    }
    (b[0] - a[0]).max(b[1] - a[1]).max(0.0)
}
