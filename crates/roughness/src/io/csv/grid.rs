//! The grouping of a table's rows by time and run into fronts, checked to lie on one uniform
//! grid per time, or into point sets; and tables held in memory read the same way.

use super::{CsvInput, Layout, Row, loc};
use crate::error::{Result, RoughnessError};
use crate::front::{
    FrontEnsemble, Geometry, MIN_FRONT_POINTS, PointEnsemble, PointSnapshot, Snapshot,
};
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Groups the rows of a table by time and run and builds the fronts (checked to form one uniform
/// grid per time) or the point sets. `idx` holds the 0-based positions of the layout's columns,
/// for the locations of messages.
pub(super) fn assemble(
    layout: Layout,
    runs: Vec<String>,
    rows: Vec<Row>,
    source: &str,
    idx: [usize; 4],
    periodic: bool,
) -> Result<CsvInput> {
    let cols = layout.columns();
    if rows.is_empty() {
        return Err(RoughnessError::NoData {
            source_name: source.to_string(),
        });
    }
    // group by (time, run)
    let mut times: Vec<f64> = rows.iter().map(|r| r.t).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let tix: HashMap<u64, usize> = times
        .iter()
        .enumerate()
        .map(|(i, t)| (t.to_bits(), i))
        .collect();
    let mut groups: Vec<Vec<Vec<usize>>> = vec![vec![Vec::new(); runs.len()]; times.len()];
    for (i, r) in rows.iter().enumerate() {
        groups[tix[&r.t.to_bits()]][r.run].push(i);
    }
    for (ti, g) in groups.iter().enumerate() {
        if let Some(have) = g.iter().position(|v| !v.is_empty())
            && let Some(miss) = g.iter().position(Vec::is_empty)
        {
            return Err(RoughnessError::Grid {
                location: loc(source, rows[g[have][0]].line, None),
                message: format!(
                    "ragged input: run '{}' has data at t = {} (from this line on) but run '{}' has none; every run needs data at every time",
                    runs[have], times[ti], runs[miss]
                ),
            });
        }
    }
    match layout {
        Layout::Points => {
            let snapshots = groups
                .iter()
                .zip(&times)
                .map(|(g, &t)| PointSnapshot {
                    t,
                    points: g
                        .iter()
                        .map(|v| v.iter().map(|&i| [rows[i].a, rows[i].b]).collect())
                        .collect(),
                })
                .collect();
            Ok(CsvInput::Points(PointEnsemble { runs, snapshots }))
        }
        Layout::Profiles | Layout::Radial => {
            let geometry = if layout == Layout::Radial {
                Geometry::Radial
            } else {
                Geometry::Linear
            };
            let mut snaps = Vec::with_capacity(times.len());
            for (g, &t) in groups.iter_mut().zip(&times) {
                let mut grid: Option<(usize, f64, f64, usize)> = None; // n, x0, dx, run
                let mut fronts = Vec::with_capacity(runs.len());
                for (r, v) in g.iter_mut().enumerate() {
                    v.sort_by(|&i, &j| rows[i].a.total_cmp(&rows[j].a));
                    let n = v.len();
                    let first = &rows[v[0]];
                    if n < MIN_FRONT_POINTS {
                        return Err(RoughnessError::Grid {
                            location: loc(source, first.line, None),
                            message: format!(
                                "run '{}', t = {t}: {n} point(s) in the front; at least {MIN_FRONT_POINTS} are needed",
                                runs[r]
                            ),
                        });
                    }
                    for w in v.windows(2) {
                        if rows[w[0]].a == rows[w[1]].a {
                            return Err(RoughnessError::Grid {
                                location: loc(source, rows[w[1]].line, Some((idx[2] + 1, cols[2]))),
                                message: format!(
                                    "duplicate {} = {} for run '{}', t = {} (also on line {}); a front is single-valued: one row per grid point",
                                    cols[2], rows[w[1]].a, runs[r], t, rows[w[0]].line
                                ),
                            });
                        }
                    }
                    let x0 = first.a;
                    let dx = (rows[v[n - 1]].a - x0) / (n - 1) as f64;
                    let tol = 1e-6 * dx.abs() + 1e-12 * x0.abs();
                    for w in v.windows(2) {
                        let gap = rows[w[1]].a - rows[w[0]].a;
                        if (gap - dx).abs() > tol {
                            return Err(RoughnessError::Grid {
                                location: loc(source, rows[w[1]].line, Some((idx[2] + 1, cols[2]))),
                                message: format!(
                                    "{} is not uniformly spaced for run '{}', t = {}: gap {} between {} = {} (line {}) and {}, expected {} (a uniform grid is required)",
                                    cols[2],
                                    runs[r],
                                    t,
                                    gap,
                                    cols[2],
                                    rows[w[0]].a,
                                    rows[w[0]].line,
                                    rows[w[1]].a,
                                    dx
                                ),
                            });
                        }
                    }
                    match grid {
                        None => grid = Some((n, x0, dx, r)),
                        Some((n0, x00, dx0, r0)) => {
                            if n != n0
                                || (x0 - x00).abs() > tol.max(1e-6 * dx0)
                                || (dx - dx0).abs() > 1e-6 * dx0
                            {
                                return Err(RoughnessError::Grid {
                                    location: loc(source, first.line, None),
                                    message: format!(
                                        "ragged grid at t = {t}: run '{}' has {n} points from {} = {x0} with step {dx}, run '{}' has {n0} points from {x00} with step {dx0}; all runs need the same grid at each time",
                                        runs[r], cols[2], runs[r0]
                                    ),
                                });
                            }
                        }
                    }
                    if geometry == Geometry::Radial {
                        let cover = n as f64 * dx;
                        if (cover / TAU - 1.0).abs() > 1e-6 {
                            return Err(RoughnessError::Grid {
                                location: loc(source, first.line, Some((idx[2] + 1, "theta"))),
                                message: format!(
                                    "radial front of run '{}', t = {t}: {n} angles with step {dx} cover {cover}; theta must be a uniform grid in radians covering the full circle (n * dtheta = 2 pi = {TAU})",
                                    runs[r]
                                ),
                            });
                        }
                        if let Some(&i) = v.iter().find(|&&i| rows[i].b < 0.0) {
                            return Err(RoughnessError::Grid {
                                location: loc(source, rows[i].line, Some((idx[3] + 1, "r"))),
                                message: format!(
                                    "negative radius {}; r is a distance from the centre and must be >= 0",
                                    rows[i].b
                                ),
                            });
                        }
                    }
                    fronts.push(v.iter().map(|&i| rows[i].b).collect::<Vec<f64>>());
                }
                let (_, x0, dx, _) = grid.unwrap_or((0, 0.0, 1.0, 0));
                snaps.push(Snapshot {
                    t,
                    origin: x0,
                    step: dx,
                    fronts,
                });
            }
            Ok(CsvInput::Fronts(FrontEnsemble::new(
                geometry, periodic, runs, snaps,
            )?))
        }
    }
}

/// A table in one of the layouts held column by column, as a data frame holds it: per row, the
/// run (an index into `runs`), the time and the layout's two values (`x,h`, `theta,r` or `x,y`).
#[derive(Debug, Clone, Copy)]
pub struct Table<'a> {
    /// Run labels, in the order runs first appear.
    pub runs: &'a [String],
    /// Per row, the index of its run in `runs`.
    pub run: &'a [usize],
    /// Per row, the time.
    pub t: &'a [f64],
    /// Per row, the layout's third column (`x` or `theta`).
    pub a: &'a [f64],
    /// Per row, the layout's fourth column (`h`, `r` or `y`).
    pub b: &'a [f64],
}

/// Reads a table held in memory (see [`Table`]) exactly as [`read_csv`](super::read_csv) reads
/// the same rows from a file: the same checks, the same grouping by time and run, the same
/// fronts or point sets. Messages name row `i + 1` (1-based) where a file names its line, and
/// the layout's columns by their position 1 to 4.
pub fn from_table(layout: Layout, table: Table<'_>, source: &str, open: bool) -> Result<CsvInput> {
    let n = table.run.len();
    let cols = layout.columns();
    for (name, len) in [
        (cols[1], table.t.len()),
        (cols[2], table.a.len()),
        (cols[3], table.b.len()),
    ] {
        if len != n {
            return Err(RoughnessError::InvalidArgument {
                what: format!("{source} column '{name}'"),
                message: format!(
                    "{len} value(s) but the 'run' column has {n}; every column needs one value per row"
                ),
            });
        }
    }
    let mut rows = Vec::with_capacity(n);
    for i in 0..n {
        let line = i + 1;
        let r = table.run[i];
        if r >= table.runs.len() {
            return Err(RoughnessError::InvalidArgument {
                what: format!("{source} row {line}"),
                message: format!(
                    "run index {r} but there are {} run label(s)",
                    table.runs.len()
                ),
            });
        }
        let mut v = [table.t[i], table.a[i], table.b[i]];
        for (k, x) in v.iter_mut().enumerate() {
            let location = loc(source, line, Some((k + 2, cols[k + 1])));
            if !x.is_finite() {
                return Err(RoughnessError::NotFinite {
                    location,
                    value: x.to_string(),
                });
            }
            if x.abs() > crate::MAX_MAGNITUDE {
                return Err(RoughnessError::TooLarge {
                    location,
                    value: x.to_string(),
                });
            }
        }
        v[0] += 0.0;
        rows.push(Row {
            run: r,
            t: v[0],
            a: v[1],
            b: v[2],
            line,
        });
    }
    assemble(
        layout,
        table.runs.to_vec(),
        rows,
        source,
        [0, 1, 2, 3],
        !open,
    )
}
