//! The ensemble-averaged curves at one time and the small statistics they share: means with
//! standard errors over runs, square roots of mean squares.

use super::{AnalysisOptions, TimeCurves};
use crate::estimate::Curve;
use crate::front::FrontEnsemble;
use crate::stats::{self, Spectral};

pub(super) fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len();
    let m = v.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (m, 0.0);
    }
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64;
    (m, (var / n as f64).sqrt())
}

pub(super) fn columns_mean_se(rows: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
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
pub(super) fn sqrt_curve(mean2: &[f64], se2: &[f64]) -> (Vec<f64>, Vec<f64>) {
    mean2
        .iter()
        .zip(se2)
        .map(|(&m, &s)| {
            let w = m.max(0.0).sqrt();
            (w, if w > 0.0 { s / (2.0 * w) } else { 0.0 })
        })
        .unzip()
}

pub(super) struct Ctx {
    pub(super) multi: bool,
}

impl Ctx {
    pub(super) fn curve(&self, x: Vec<f64>, y: Vec<f64>, se: Vec<f64>) -> Curve {
        Curve {
            x,
            y,
            se: if self.multi { Some(se) } else { None },
        }
    }
}

pub(super) fn nearest_index(ts: &[f64], t: f64) -> usize {
    let mut best = 0;
    for (i, v) in ts.iter().enumerate() {
        if (v - t).abs() < (ts[best] - t).abs() {
            best = i;
        }
    }
    best
}

/// Each run's own values of the curves at one time (rows[r][point]).
pub(super) struct RunRows {
    pub(super) local_width2: Vec<Vec<f64>>,
    pub(super) correlation: Vec<Vec<f64>>,
    pub(super) structure_binned: Vec<Vec<f64>>,
}

pub(super) fn snapshot_curves(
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
