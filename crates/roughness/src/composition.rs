//! The composition of a mixed colony's front: which type of cell holds each column or angular
//! bin of the front, against the types' shares of all cells, and how far each type's own
//! outermost cells lie behind the front.
//!
//! A front is extracted from the cell centres by [`crate::extract_fronts`]: in each column (or
//! angular bin about the centre of mass) the outermost centre. Here each of those outermost
//! centres carries the type of its cell. A type whose share of the front exceeds its share of
//! the cells is over-represented at the edge (it outgrows or pushes out the other); a type's
//! own front is, in each bin, its outermost cell, and its lag is the colony's mean front
//! height (or radius) minus the mean of its own, over the bins where it has a cell.

use crate::error::{Result, invalid};
use crate::front::{FrontEnsemble, Geometry, Grid, Snapshot, centre_of_mass};
use crate::resample::student_factor;
use std::collections::HashMap;

/// The centres of one run at one time, each with the index of its type.
type TypedSet = Vec<([f64; 2], usize)>;

/// Cell centres with the type of each cell, by run and time: the input of
/// [`front_composition`]. Types are kept in the order they are first met.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TypedPoints {
    types: Vec<String>,
    sets: HashMap<(String, u64), TypedSet>,
}

impl TypedPoints {
    /// No points.
    pub fn new() -> TypedPoints {
        TypedPoints::default()
    }

    /// Adds the centre `p` of a cell of type `kind` in run `run` at time `t`.
    pub fn push(&mut self, run: &str, t: f64, p: [f64; 2], kind: &str) {
        let k = match self.types.iter().position(|n| n == kind) {
            Some(k) => k,
            None => {
                self.types.push(kind.to_string());
                self.types.len() - 1
            }
        };
        self.sets
            .entry((run.to_string(), t.to_bits()))
            .or_default()
            .push((p, k));
    }

    /// The types met, in the order they were first met.
    pub fn types(&self) -> &[String] {
        &self.types
    }

    fn get(&self, run: &str, t: f64) -> Option<&[([f64; 2], usize)]> {
        self.sets
            .get(&(run.to_string(), t.to_bits()))
            .map(Vec::as_slice)
    }
}

/// A quantity's mean over the runs and its error: the runs' standard error times
/// [`student_factor`], as for the exponents (`None` with fewer than two runs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// Mean over the runs.
    pub mean: f64,
    /// Error of the mean (`None`: fewer than two runs).
    pub error: Option<f64>,
    /// Runs it is the mean of.
    pub runs: usize,
}

impl Spread {
    /// The mean and error of `values` (one per run); `None` for no value.
    pub fn of(values: &[f64]) -> Option<Spread> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let error = (n >= 2).then(|| {
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            (var / n as f64).sqrt() * student_factor(n)
        });
        Some(Spread {
            mean,
            error,
            runs: n,
        })
    }
}

/// One type at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct CompositionRow {
    /// Time.
    pub t: f64,
    /// The type's name.
    pub kind: String,
    /// The fraction of the front's occupied columns or bins whose outermost cell is of the type.
    pub front_share: Spread,
    /// The fraction of all cells that are of the type.
    pub cell_share: Spread,
    /// The mean over bins of the type's outermost cell (height or radius), over the runs in
    /// which the type has a cell (`None`: in none).
    pub own_front: Option<Spread>,
    /// The colony's mean front minus the type's own, over the same bins (`None`: as above).
    pub lag: Option<Spread>,
}

/// The composition of the front of every time, type by type.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontComposition {
    /// Geometry of the fronts.
    pub geometry: Geometry,
    /// The types, in the order of [`TypedPoints::types`].
    pub types: Vec<String>,
    /// One row per time and type, by time then type.
    pub rows: Vec<CompositionRow>,
}

/// What one run's cells are at one time, type by type.
struct RunShares {
    front: Vec<f64>,
    cells: Vec<f64>,
    own: Vec<Option<f64>>,
    lag: Vec<Option<f64>>,
}

/// One run's shares at one time, on the grid of its front `s` (of `n` bins).
fn shares(
    geometry: Geometry,
    s: &Snapshot,
    n: usize,
    pts: &[([f64; 2], usize)],
    types: usize,
) -> RunShares {
    let grid = match geometry {
        Geometry::Linear => Grid::Columns {
            x0: s.origin - 0.5 * s.step,
            dx: s.step,
            n,
        },
        Geometry::Radial => Grid::Angular {
            centre: centre_of_mass(&pts.iter().map(|p| p.0).collect::<Vec<_>>()),
            n,
        },
    };
    // the outermost of all cells, and of each type's, in each bin
    let mut outer: Vec<Option<(f64, usize)>> = vec![None; n];
    let mut own = vec![vec![f64::NAN; n]; types];
    let mut cells = vec![0.0; types];
    for &(p, k) in pts {
        cells[k] += 1.0;
        let Some((b, d)) = grid.locate(p) else {
            continue;
        };
        if outer[b].is_none_or(|(o, _)| d > o) {
            outer[b] = Some((d, k));
        }
        if own[k][b].is_nan() || d > own[k][b] {
            own[k][b] = d;
        }
    }
    let occupied = outer.iter().flatten().count().max(1) as f64;
    let total = pts.len().max(1) as f64;
    let mut front = vec![0.0; types];
    for (_, k) in outer.iter().flatten() {
        front[*k] += 1.0;
    }
    let mut own_mean = Vec::with_capacity(types);
    let mut lag = Vec::with_capacity(types);
    for o in &own {
        let bins: Vec<usize> = (0..n).filter(|&b| !o[b].is_nan()).collect();
        if bins.is_empty() {
            own_mean.push(None);
            lag.push(None);
            continue;
        }
        let m = bins.len() as f64;
        let mine = bins.iter().map(|&b| o[b]).sum::<f64>() / m;
        let all = bins
            .iter()
            .map(|&b| outer[b].map_or(f64::NAN, |(d, _)| d))
            .sum::<f64>()
            / m;
        own_mean.push(Some(mine));
        lag.push(Some(all - mine));
    }
    RunShares {
        front: front.iter().map(|f| f / occupied).collect(),
        cells: cells.iter().map(|c| c / total).collect(),
        own: own_mean,
        lag,
    }
}

/// The composition of the fronts `fronts` from the typed centres they were extracted from: for
/// every time and run of `fronts`, the points of `typed` at the same run label and time, binned
/// on the front's own grid. An error names a run and time without typed points.
pub fn front_composition(fronts: &FrontEnsemble, typed: &TypedPoints) -> Result<FrontComposition> {
    let types = typed.types.len();
    if types == 0 {
        return Err(invalid(
            "typed points",
            "no point; need the typed centres of every run",
        ));
    }
    let geometry = fronts.geometry();
    let mut rows = Vec::new();
    for s in fronts.snapshots() {
        let mut per_run = Vec::with_capacity(fronts.runs().len());
        for (r, run) in fronts.runs().iter().enumerate() {
            let pts = typed.get(run, s.t).ok_or_else(|| {
                invalid(
                    "typed points",
                    format!("run '{run}' has no typed centres at t = {}", s.t),
                )
            })?;
            per_run.push(shares(geometry, s, s.fronts[r].len(), pts, types));
        }
        for (k, kind) in typed.types.iter().enumerate() {
            let all =
                |f: &dyn Fn(&RunShares) -> f64| -> Vec<f64> { per_run.iter().map(f).collect() };
            let some = |f: &dyn Fn(&RunShares) -> Option<f64>| -> Option<Spread> {
                Spread::of(&per_run.iter().filter_map(f).collect::<Vec<_>>())
            };
            rows.push(CompositionRow {
                t: s.t,
                kind: kind.clone(),
                front_share: Spread::of(&all(&|x| x.front[k])).expect("one run at least"),
                cell_share: Spread::of(&all(&|x| x.cells[k])).expect("one run at least"),
                own_front: some(&|x| x.own[k]),
                lag: some(&|x| x.lag[k]),
            });
        }
    }
    Ok(FrontComposition {
        geometry,
        types: typed.types.clone(),
        rows,
    })
}

/// The header of [`composition_csv`].
pub const COMPOSITION_HEADER: &str = "t,type,front_share,front_share_err,cell_share,cell_share_err,own_front,own_front_err,lag,lag_err,runs";

/// The composition as CSV ([`COMPOSITION_HEADER`]); an unknown value is an empty field.
pub fn composition_csv(c: &FrontComposition) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let mut out = format!("{COMPOSITION_HEADER}\n");
    for r in &c.rows {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            r.t,
            r.kind,
            r.front_share.mean,
            opt(r.front_share.error),
            r.cell_share.mean,
            opt(r.cell_share.error),
            opt(r.own_front.map(|s| s.mean)),
            opt(r.own_front.and_then(|s| s.error)),
            opt(r.lag.map(|s| s.mean)),
            opt(r.lag.and_then(|s| s.error)),
            r.front_share.runs
        ));
    }
    out
}

/// The composition at the last time, as a Markdown section.
pub fn composition_markdown(c: &FrontComposition) -> String {
    let Some(last) = c.rows.last().map(|r| r.t) else {
        return String::new();
    };
    let pm = |s: &Spread, digits: usize| match s.error {
        Some(e) => format!("{:.digits$} ± {:.digits$}", s.mean, e),
        None => format!("{:.digits$}", s.mean),
    };
    let what = match c.geometry {
        Geometry::Linear => "height",
        Geometry::Radial => "radius",
    };
    let mut out = format!(
        "\n## Front composition at t = {last}\n\n\
         | type | share of the cells | share of the front | lag of its own front ({what}) |\n\
         |---|---|---|---|\n"
    );
    for r in c.rows.iter().filter(|r| r.t == last) {
        out.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.kind,
            pm(&r.cell_share, 3),
            pm(&r.front_share, 3),
            r.lag.map_or("no cell".to_string(), |l| pm(&l, 2))
        ));
    }
    out.push_str(
        "\nThe share of the front is the fraction of the front's columns or bins whose outermost \
         cell is of the type; above its share of the cells, the type is over-represented at the \
         edge. Its own front is, bin by bin, its outermost cell; the lag is the colony's mean \
         front minus that of its own, over the bins where it has a cell. Means over the \
         replicates with their standard errors (Student-corrected); the whole series is in \
         analysis/front-composition.csv.\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::front::{ExtractOptions, PointEnsemble, PointSnapshot, extract_fronts};
    use std::f64::consts::TAU;

    /// Two runs of a linear colony of 8 columns: type "a" fills rows 0..3 of every column,
    /// type "b" stands on top in columns 0..`b_cols`.
    fn colony(b_cols: [usize; 2]) -> (FrontEnsemble, TypedPoints) {
        let mut typed = TypedPoints::new();
        let mut sets = Vec::new();
        for (r, &nb) in b_cols.iter().enumerate() {
            let mut pts = Vec::new();
            for x in 0..8 {
                for y in 0..3 {
                    pts.push(([x as f64 + 0.5, y as f64], "a"));
                }
                if x < nb {
                    pts.push(([x as f64 + 0.5, 3.0], "b"));
                }
            }
            for (p, k) in &pts {
                typed.push(&r.to_string(), 1.0, *p, k);
            }
            sets.push(pts.iter().map(|p| p.0).collect());
        }
        let points = PointEnsemble {
            runs: vec!["0".into(), "1".into()],
            snapshots: vec![PointSnapshot {
                t: 1.0,
                points: sets,
            }],
        };
        let opts = ExtractOptions {
            dx: Some(1.0),
            x_range: Some((0.0, 8.0)),
            ..ExtractOptions::default()
        };
        (
            extract_fronts(&points, Geometry::Linear, &opts).unwrap(),
            typed,
        )
    }

    #[test]
    fn the_front_belongs_to_the_outermost_cells() {
        let (fronts, typed) = colony([2, 6]);
        let c = front_composition(&fronts, &typed).unwrap();
        assert_eq!(c.types, ["a", "b"]);
        let (a, b) = (&c.rows[0], &c.rows[1]);
        // front shares 6/8 and 2/8 (run 0), 2/8 and 6/8 (run 1): means 0.5, spread 0.25 each
        assert!((a.front_share.mean - 0.5).abs() < 1e-12);
        assert!((b.front_share.mean - 0.5).abs() < 1e-12);
        let se = 0.25 * student_factor(2);
        assert!((a.front_share.error.unwrap() - se).abs() < 1e-12, "{a:?}");
        // cell shares 24/26 and 24/30
        let want = (24.0 / 26.0 + 24.0 / 30.0) / 2.0;
        assert!((a.cell_share.mean - want).abs() < 1e-12);
        // a's own front is row 2 everywhere; the colony's mean over all 8 columns is
        // 2 + nb/8: lags 0.25 and 0.75
        assert!((a.own_front.unwrap().mean - 2.0).abs() < 1e-12);
        assert!((a.lag.unwrap().mean - 0.5).abs() < 1e-12);
        // b is the front wherever it stands: no lag
        assert!((b.own_front.unwrap().mean - 3.0).abs() < 1e-12);
        assert!(b.lag.unwrap().mean.abs() < 1e-12);
        let csv = composition_csv(&c);
        assert!(csv.starts_with(COMPOSITION_HEADER));
        assert_eq!(csv.lines().count(), 3);
        let md = composition_markdown(&c);
        assert!(md.contains("| b | 0.138 ± "), "{md}");
    }

    #[test]
    fn a_radial_front_is_binned_about_the_centre() {
        // a ring of 16 "a" cells at radius 2 with a "b" cell at radius 3 in every other bin
        let mut typed = TypedPoints::new();
        let mut pts = Vec::new();
        for j in 0..16 {
            let th = (j as f64 + 0.5) * TAU / 16.0;
            pts.push(([2.0 * th.cos(), 2.0 * th.sin()], "a"));
            if j % 2 == 0 {
                pts.push(([3.0 * th.cos(), 3.0 * th.sin()], "b"));
            }
        }
        // a cell at the centre balances nothing: the ring is symmetric about the origin
        let mut sets = Vec::new();
        for r in 0..2 {
            for (p, k) in &pts {
                typed.push(&r.to_string(), 2.0, *p, k);
            }
            sets.push(pts.iter().map(|p| p.0).collect());
        }
        let points = PointEnsemble {
            runs: vec!["0".into(), "1".into()],
            snapshots: vec![PointSnapshot {
                t: 2.0,
                points: sets,
            }],
        };
        let opts = ExtractOptions {
            bins: Some(16),
            ..ExtractOptions::default()
        };
        let fronts = extract_fronts(&points, Geometry::Radial, &opts).unwrap();
        let c = front_composition(&fronts, &typed).unwrap();
        let (a, b) = (&c.rows[0], &c.rows[1]);
        assert!((b.front_share.mean - 0.5).abs() < 1e-9, "{b:?}");
        assert_eq!(b.front_share.error, Some(0.0));
        assert!((a.front_share.mean - 0.5).abs() < 1e-9);
        assert!((b.cell_share.mean - 8.0 / 24.0).abs() < 1e-12);
        // the colony's mean front over a's bins (all 16): 2.5; a's own: 2
        assert!((a.lag.unwrap().mean - 0.5).abs() < 1e-9);
    }

    #[test]
    fn a_missing_run_is_named() {
        let (fronts, _) = colony([2, 6]);
        let mut typed = TypedPoints::new();
        typed.push("0", 1.0, [0.5, 0.0], "a");
        let e = front_composition(&fronts, &typed).unwrap_err().to_string();
        assert!(e.contains("run '1'") && e.contains("t = 1"), "{e}");
        assert!(front_composition(&fronts, &TypedPoints::new()).is_err());
    }
}
