//! Data model: ensembles of single-valued fronts, point sets, and the
//! overhang-correcting extraction of a front from a point set.

use crate::error::{Result, RoughnessError, invalid};
use serde::Serialize;
use std::f64::consts::{PI, TAU};

/// Geometry of the growth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    /// Height profile h(x) over a straight substrate.
    Linear,
    /// Radius r(theta) about the colony's centre of mass.
    Radial,
}

impl std::fmt::Display for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Geometry::Linear => "linear",
            Geometry::Radial => "radial",
        })
    }
}

/// All runs' fronts at one time, on a common uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Time.
    pub t: f64,
    /// Coordinate of the first grid point (x for linear, theta for radial).
    pub origin: f64,
    /// Grid step (dx for linear, dtheta in radians for radial).
    pub step: f64,
    /// One front per run (same order as [`FrontEnsemble::runs`]), each of the
    /// same length: heights h_i (linear) or radii r_i (radial).
    pub fronts: Vec<Vec<f64>>,
}

/// Replicated fronts over time: the input of [`crate::analyze`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrontEnsemble {
    geometry: Geometry,
    periodic: bool,
    runs: Vec<String>,
    snapshots: Vec<Snapshot>,
    extraction: Option<ExtractionReport>,
}

/// Smallest number of grid points per front accepted by [`FrontEnsemble::new`].
pub const MIN_FRONT_POINTS: usize = 8;

/// Largest height or radius magnitude accepted by [`FrontEnsemble::new`]: squares and their
/// sums over a million points stay far inside `f64` (whose squares overflow near 1.3e154).
pub const MAX_MAGNITUDE: f64 = 1e100;

impl FrontEnsemble {
    /// Builds and validates an ensemble.
    ///
    /// Requirements: at least one run and one snapshot; every snapshot holds
    /// one front per run, all of the same length (at least
    /// [`MIN_FRONT_POINTS`]); finite values; positive finite step; distinct
    /// finite times (snapshots are sorted by time). Radial fronts are
    /// periodic and must cover the full circle (`len * step = 2 pi` within
    /// 1e-6 relative); linear fronts are periodic when `periodic` is true.
    pub fn new(
        geometry: Geometry,
        periodic: bool,
        runs: Vec<String>,
        mut snapshots: Vec<Snapshot>,
    ) -> Result<Self> {
        if runs.is_empty() {
            return Err(invalid("ensemble", "no run given; need at least one run"));
        }
        if snapshots.is_empty() {
            return Err(invalid(
                "ensemble",
                "no snapshot given; need at least one time",
            ));
        }
        for s in &snapshots {
            if !s.t.is_finite() {
                return Err(invalid("ensemble", format!("time {} is not finite", s.t)));
            }
            if !(s.step.is_finite() && s.step > 0.0 && s.origin.is_finite()) {
                return Err(invalid(
                    "ensemble",
                    format!(
                        "t = {}: grid step {} / origin {} must be finite, step > 0",
                        s.t, s.step, s.origin
                    ),
                ));
            }
            if s.fronts.len() != runs.len() {
                return Err(invalid(
                    "ensemble",
                    format!(
                        "t = {}: {} front(s) for {} run(s); need one front per run",
                        s.t,
                        s.fronts.len(),
                        runs.len()
                    ),
                ));
            }
            let n = s.fronts[0].len();
            if n < MIN_FRONT_POINTS {
                return Err(RoughnessError::TooFewPoints {
                    what: format!("a front at t = {}", s.t),
                    got: n,
                    need: MIN_FRONT_POINTS,
                });
            }
            for (r, f) in s.fronts.iter().enumerate() {
                if f.len() != n {
                    return Err(invalid(
                        "ensemble",
                        format!(
                            "t = {}: run '{}' has {} points, run '{}' has {}; all runs need the same grid",
                            s.t,
                            runs[r],
                            f.len(),
                            runs[0],
                            n
                        ),
                    ));
                }
                if let Some(v) = f.iter().find(|v| !v.is_finite()) {
                    return Err(invalid(
                        "ensemble",
                        format!(
                            "t = {}: run '{}' holds non-finite value {}",
                            s.t, runs[r], v
                        ),
                    ));
                }
                if let Some(v) = f.iter().find(|v| v.abs() > MAX_MAGNITUDE) {
                    return Err(invalid(
                        "ensemble",
                        format!(
                            "t = {}: run '{}' holds {v:e}, beyond ±{MAX_MAGNITUDE:e}: the squares \
                             of such heights overflow, so widths and correlations would be \
                             infinite; rescale the data (the exponents do not depend on the unit)",
                            s.t, runs[r]
                        ),
                    ));
                }
            }
            if geometry == Geometry::Radial && ((n as f64 * s.step) / TAU - 1.0).abs() > 1e-6 {
                return Err(invalid(
                    "ensemble",
                    format!(
                        "t = {}: radial front of {} points with dtheta = {} covers {} rad; it must cover the full circle 2 pi",
                        s.t,
                        n,
                        s.step,
                        n as f64 * s.step
                    ),
                ));
            }
        }
        snapshots.sort_by(|a, b| a.t.total_cmp(&b.t));
        if let Some(w) = snapshots.windows(2).find(|w| w[0].t == w[1].t) {
            return Err(invalid(
                "ensemble",
                format!("time {} appears twice", w[0].t),
            ));
        }
        Ok(Self {
            geometry,
            periodic: periodic || geometry == Geometry::Radial,
            runs,
            snapshots,
            extraction: None,
        })
    }

    /// Geometry.
    pub fn geometry(&self) -> Geometry {
        self.geometry
    }
    /// Whether the fronts are periodic (always true for radial fronts).
    pub fn periodic(&self) -> bool {
        self.periodic
    }
    /// Run labels.
    pub fn runs(&self) -> &[String] {
        &self.runs
    }
    /// Snapshots sorted by time.
    pub fn snapshots(&self) -> &[Snapshot] {
        &self.snapshots
    }
    /// Report of the front extraction, when the ensemble was extracted from a point set.
    pub fn extraction(&self) -> Option<&ExtractionReport> {
        self.extraction.as_ref()
    }
}

/// Point coordinates of every run at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSnapshot {
    /// Time.
    pub t: f64,
    /// One point set per run (same order as [`PointEnsemble::runs`]).
    pub points: Vec<Vec<[f64; 2]>>,
}

/// Replicated point sets (cell centres, mesh nodes) over time.
#[derive(Debug, Clone, PartialEq)]
pub struct PointEnsemble {
    /// Run labels.
    pub runs: Vec<String>,
    /// Snapshots sorted by time; every run has at least one point at every time.
    pub snapshots: Vec<PointSnapshot>,
}

/// How to turn point sets into single-valued fronts.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtractOptions {
    /// Linear: column width dx (required for linear extraction).
    pub dx: Option<f64>,
    /// Linear: lateral domain `[x0, x1)`; default: from the smallest to the
    /// largest x of all points, widened to a whole number of columns.
    pub x_range: Option<(f64, f64)>,
    /// Linear: whether the lateral domain is periodic (default true).
    pub periodic: bool,
    /// Radial: a fixed number of angular bins at every time (at least 8). Takes precedence
    /// over `arc_length`.
    pub bins: Option<usize>,
    /// Radial: the arc length of the angular bins at the front's mean radius R (mean over
    /// runs): at each time max(8, round(2 pi R / arc_length)) bins. Default (neither this nor
    /// `bins`): round(sqrt(pi n)) bins (at least 8), n the smallest point count over runs,
    /// which for a compact colony is an arc of about two point spacings. Either way a bin
    /// covers the same stretch of front at every time, so the bias of taking the outermost
    /// point of a bin does not change as the colony grows; a number of bins that jumped with
    /// the point count (a power of two, say) would shift the mean radius at each jump.
    pub arc_length: Option<f64>,
    /// Largest allowed fraction of empty columns/bins in any front (default 0.1).
    pub max_empty_fraction: f64,
}

impl Default for ExtractOptions {
    fn default() -> Self {
        Self {
            dx: None,
            x_range: None,
            periodic: true,
            bins: None,
            arc_length: None,
            max_empty_fraction: 0.1,
        }
    }
}

/// What the extraction did: how many empty columns/bins were filled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExtractionReport {
    /// Geometry extracted.
    pub geometry: Geometry,
    /// Total number of columns/bins over all fronts.
    pub total_bins: usize,
    /// Number of empty columns/bins filled by interpolation, over all fronts.
    pub filled_bins: usize,
    /// Largest fraction of empty bins in a single front.
    pub worst_fraction: f64,
    /// Allowed fraction.
    pub max_empty_fraction: f64,
    /// The fill rule, in words.
    pub fill_rule: String,
}

/// Fills NaN entries by linear interpolation between the nearest filled
/// neighbours (wrapping around when periodic; copying the nearest filled
/// value at open ends). Returns the number filled. All-empty input is left
/// unchanged and returns its length.
pub fn fill_empty(v: &mut [f64], periodic: bool) -> usize {
    let n = v.len();
    let filled: Vec<usize> = (0..n).filter(|&i| !v[i].is_nan()).collect();
    let empty = n - filled.len();
    if filled.is_empty() || empty == 0 {
        return empty;
    }
    for i in 0..n {
        if !v[i].is_nan() {
            continue;
        }
        // nearest filled neighbours
        let pos = filled.partition_point(|&j| j < i);
        let (left, right) = match (
            pos.checked_sub(1).map(|p| filled[p]),
            filled.get(pos).copied(),
        ) {
            (Some(l), Some(r)) => (l as f64, r as f64),
            (None, Some(r)) => {
                if periodic {
                    (*filled.last().unwrap_or(&r) as f64 - n as f64, r as f64)
                } else {
                    v[i] = v[r];
                    continue;
                }
            }
            (Some(l), None) => {
                if periodic {
                    (l as f64, filled[0] as f64 + n as f64)
                } else {
                    v[i] = v[l];
                    continue;
                }
            }
            (None, None) => continue,
        };
        let vl = v[(left.rem_euclid(n as f64)) as usize];
        let vr = v[(right.rem_euclid(n as f64)) as usize];
        let w = if right > left {
            (i as f64 - left) / (right - left)
        } else {
            0.0
        };
        v[i] = vl + w * (vr - vl);
    }
    empty
}

/// Centre of mass (equal weights) of a point set.
pub fn centre_of_mass(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len().max(1) as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0], b + p[1]));
    [sx / n, sy / n]
}

/// A front's grid: where a point falls on it.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Grid {
    /// `n` columns of width `dx` from `x0`.
    Columns { x0: f64, dx: f64, n: usize },
    /// `n` equal angular bins about `centre`.
    Angular { centre: [f64; 2], n: usize },
}

impl Grid {
    /// The bin of `p` and its height (columns) or distance from the centre (angular bins);
    /// `None` outside the columns.
    pub(crate) fn locate(&self, p: [f64; 2]) -> Option<(usize, f64)> {
        match *self {
            Grid::Columns { x0, dx, n } => {
                let c = ((p[0] - x0) / dx).floor();
                (c >= 0.0 && c < n as f64).then_some((c as usize, p[1]))
            }
            Grid::Angular { centre, n } => {
                let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
                let th = dy.atan2(dx).rem_euclid(TAU);
                let b = ((th / (TAU / n as f64)) as usize).min(n - 1);
                Some((b, dx.hypot(dy)))
            }
        }
    }

    /// The outermost height or distance in each bin (NaN where a bin holds no point).
    fn outermost(&self, pts: &[[f64; 2]]) -> Vec<f64> {
        let n = match *self {
            Grid::Columns { n, .. } | Grid::Angular { n, .. } => n,
        };
        let mut bins = vec![f64::NAN; n];
        for &p in pts {
            if let Some((b, d)) = self.locate(p)
                && (bins[b].is_nan() || d > bins[b])
            {
                bins[b] = d;
            }
        }
        bins
    }
}

/// The outermost distance from the points' centre of mass in each of `nb` equal angular bins
/// (NaN where a bin holds no point).
fn radial_front(pts: &[[f64; 2]], nb: usize) -> Vec<f64> {
    Grid::Angular {
        centre: centre_of_mass(pts),
        n: nb,
    }
    .outermost(pts)
}

/// Extracts overhang-corrected fronts from point sets.
///
/// Linear: for each column of width dx the highest y (the outermost point).
/// Radial: for each angular bin about the colony's centre of mass (computed
/// per run and time) the largest distance from it. Empty columns/bins are
/// filled by [`fill_empty`]; a front with a larger empty fraction than
/// `max_empty_fraction` is an error.
pub fn extract_fronts(
    points: &PointEnsemble,
    geometry: Geometry,
    opts: &ExtractOptions,
) -> Result<FrontEnsemble> {
    if points.snapshots.is_empty() || points.runs.is_empty() {
        return Err(invalid("point set", "no points"));
    }
    if !(0.0..=1.0).contains(&opts.max_empty_fraction) {
        return Err(invalid(
            "max empty fraction",
            format!("{} is outside [0, 1]", opts.max_empty_fraction),
        ));
    }
    let mut total = 0usize;
    let mut filled_total = 0usize;
    let mut worst = 0.0f64;
    let mut snaps = Vec::with_capacity(points.snapshots.len());
    let check = |run: &str, t: f64, empty: usize, n: usize, what: &'static str| -> Result<f64> {
        let frac = empty as f64 / n as f64;
        if frac > opts.max_empty_fraction || empty == n {
            return Err(RoughnessError::TooManyEmptyBins {
                run: run.to_string(),
                t,
                empty,
                total: n,
                what,
                max_fraction: opts.max_empty_fraction,
            });
        }
        Ok(frac)
    };
    match geometry {
        Geometry::Linear => {
            let dx = opts.dx.ok_or_else(|| invalid("column width", "linear extraction from a point set needs the column width dx (--dx), a positive number"))?;
            if !(dx.is_finite() && dx > 0.0) {
                return Err(invalid(
                    "column width",
                    format!("dx = {dx}; it must be a positive finite number"),
                ));
            }
            let (x0, x1) = match opts.x_range {
                Some(r) => r,
                None => {
                    let mut lo = f64::INFINITY;
                    let mut hi = f64::NEG_INFINITY;
                    for s in &points.snapshots {
                        for p in s.points.iter().flatten() {
                            lo = lo.min(p[0]);
                            hi = hi.max(p[0]);
                        }
                    }
                    (lo, hi)
                }
            };
            if !(x0.is_finite()
                && x1.is_finite()
                && (x1 > x0 || (opts.x_range.is_none() && x1 >= x0)))
            {
                return Err(invalid(
                    "x range",
                    format!("[{x0}, {x1}) is empty or not finite"),
                ));
            }
            let ncol_f = if opts.x_range.is_some() {
                ((x1 - x0) / dx).ceil().max(1.0)
            } else {
                ((x1 - x0) / dx).floor() + 1.0
            };
            if ncol_f > 1e8 {
                return Err(invalid(
                    "column width",
                    format!(
                        "dx = {dx} gives {ncol_f} columns over [{x0}, {x1}); choose a larger dx"
                    ),
                ));
            }
            let ncol = ncol_f as usize;
            for s in &points.snapshots {
                let mut fronts = Vec::with_capacity(s.points.len());
                for (r, pts) in s.points.iter().enumerate() {
                    let mut col = Grid::Columns { x0, dx, n: ncol }.outermost(pts);
                    let empty = col.iter().filter(|v| v.is_nan()).count();
                    worst = worst.max(check(&points.runs[r], s.t, empty, ncol, "columns")?);
                    filled_total += fill_empty(&mut col, opts.periodic);
                    total += ncol;
                    fronts.push(col);
                }
                snaps.push(Snapshot {
                    t: s.t,
                    origin: x0 + 0.5 * dx,
                    step: dx,
                    fronts,
                });
            }
        }
        Geometry::Radial => {
            if let Some(b) = opts.bins.filter(|&b| b < 8) {
                return Err(invalid(
                    "bins",
                    format!("{b} angular bins; need at least 8"),
                ));
            }
            if let Some(a) = opts.arc_length.filter(|a| !(a.is_finite() && *a > 0.0)) {
                return Err(invalid(
                    "arc length",
                    format!("{a}; the angular bins' arc length must be a positive finite number"),
                ));
            }
            for s in &points.snapshots {
                let nmin = s.points.iter().map(Vec::len).min().unwrap_or(0);
                let by_count = ((PI * nmin as f64).sqrt().round() as usize).max(8);
                let nb = match (opts.bins, opts.arc_length) {
                    (Some(b), _) => b,
                    (None, Some(arc)) => {
                        // the front's mean radius, from the fronts of the default binning
                        let r = s
                            .points
                            .iter()
                            .map(|pts| {
                                let f = radial_front(pts, by_count);
                                let known: Vec<f64> =
                                    f.into_iter().filter(|v| !v.is_nan()).collect();
                                known.iter().sum::<f64>() / known.len().max(1) as f64
                            })
                            .sum::<f64>()
                            / s.points.len() as f64;
                        let nb = (TAU * r / arc).round();
                        if nb > 1e7 {
                            return Err(invalid(
                                "arc length",
                                format!(
                                    "{arc} gives {nb} angular bins at radius {r}; choose a larger one"
                                ),
                            ));
                        }
                        (nb as usize).max(8)
                    }
                    (None, None) => by_count,
                };
                let dtheta = TAU / nb as f64;
                let mut fronts = Vec::with_capacity(s.points.len());
                for (r, pts) in s.points.iter().enumerate() {
                    let mut bins = radial_front(pts, nb);
                    let empty = bins.iter().filter(|v| v.is_nan()).count();
                    worst = worst.max(check(&points.runs[r], s.t, empty, nb, "angular bins")?);
                    filled_total += fill_empty(&mut bins, true);
                    total += nb;
                    fronts.push(bins);
                }
                snaps.push(Snapshot {
                    t: s.t,
                    origin: 0.5 * dtheta,
                    step: dtheta,
                    fronts,
                });
            }
        }
    }
    let mut ens = FrontEnsemble::new(geometry, opts.periodic, points.runs.clone(), snaps)?;
    ens.extraction = Some(ExtractionReport {
        geometry,
        total_bins: total,
        filled_bins: filled_total,
        worst_fraction: worst,
        max_empty_fraction: opts.max_empty_fraction,
        fill_rule: "empty columns/bins are filled by linear interpolation between the nearest non-empty neighbours (periodic wrap-around; nearest value at open ends)".into(),
    });
    Ok(ens)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_rule() {
        let mut v = vec![0.0, f64::NAN, 2.0, f64::NAN, f64::NAN, 5.0];
        assert_eq!(fill_empty(&mut v, false), 3);
        assert_eq!(v, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        // periodic wrap: neighbours of index 0 are 5 (value 5) and 1 (value 1)
        let mut v = vec![f64::NAN, 1.0, 1.0, 1.0, 1.0, 5.0];
        fill_empty(&mut v, true);
        assert!((v[0] - 3.0).abs() < 1e-12);
        let mut v = vec![f64::NAN, 1.0, 1.0, 1.0, 1.0, 5.0];
        fill_empty(&mut v, false);
        assert_eq!(v[0], 1.0);
    }
}
