//! Writers of the curve CSVs and of `exponents.json`.

use crate::analysis::Analysis;
use crate::error::{Result, RoughnessError};
use crate::estimate::Curve;
use std::io::Write;
use std::path::{Path, PathBuf};

fn io_err(p: &Path) -> impl Fn(std::io::Error) -> RoughnessError + '_ {
    move |e| RoughnessError::Io {
        path: p.display().to_string(),
        source: e,
    }
}

/// The temporary name a file of `path` is written under before it is renamed into place:
/// `STEM.PID-N.partial.EXT`, unique to this writer, with the file's own extension last (the plot
/// backends choose the image format by it).
pub(crate) fn temporary_path(path: &Path) -> PathBuf {
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    path.with_file_name(format!("{stem}.{}-{n}.partial{ext}", std::process::id()))
}

/// Renames the finished temporary file `tmp` to `path`, or removes it when `result` is an error,
/// so that a file under its final name is never half-written.
pub(crate) fn put_in_place(tmp: &Path, path: &Path, result: Result<()>) -> Result<()> {
    match result.and_then(|()| std::fs::rename(tmp, path).map_err(io_err(path))) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(tmp);
            Err(e)
        }
    }
}

fn write_file(path: &Path, body: &str) -> Result<()> {
    let tmp = temporary_path(path);
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(body.as_bytes()).and_then(|()| f.sync_all()))
        .map_err(io_err(path));
    put_in_place(&tmp, path, written)
}

/// Every file the writers of an analysis may write into its directory: `exponents.json`, the
/// curve tables of [`curve_tables`] and the plots, each as SVG and PNG. An analysis writes those
/// its data allow; [`remove_stale`] removes the others left by an earlier analysis.
pub const OUTPUT_FILES: &[&str] = &[
    "exponents.json",
    "timeseries.csv",
    "local_width.csv",
    "correlation.csv",
    "structure_factor.csv",
    "structure_factor_binned.csv",
    "fluctuations.csv",
    "covariance.csv",
    "box_counts_front.csv",
    "box_counts_colony.csv",
    "width.svg",
    "width.png",
    "mean_height.svg",
    "mean_height.png",
    "step_height.svg",
    "step_height.png",
    "local_width.svg",
    "local_width.png",
    "correlation.svg",
    "correlation.png",
    "structure_factor.svg",
    "structure_factor.png",
    "box_counts.svg",
    "box_counts.png",
    "fluctuations.svg",
    "fluctuations.png",
    "covariance.svg",
    "covariance.png",
];

/// Removes from `dir` the files of [`OUTPUT_FILES`] that are not among `written` (an earlier
/// analysis's plots beside a new analysis written with `--no-plots`, say), so that the directory
/// holds one analysis. Nothing else is touched. Returns what was removed.
pub fn remove_stale(dir: &Path, written: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for name in OUTPUT_FILES {
        let p = dir.join(name);
        if written.iter().any(|w| w.file_name() == p.file_name()) || !p.is_file() {
            continue;
        }
        std::fs::remove_file(&p).map_err(io_err(&p))?;
        removed.push(p);
    }
    Ok(removed)
}

/// One curve table of an analysis, column by column: what [`write_curves`] writes as the CSV
/// file `name` and what the Python module returns as arrays. A missing value (a standard
/// error of a single run, an undefined correlation length) is `None`, an empty CSV field.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveTable {
    /// File name (`timeseries.csv`, `local_width.csv`, …).
    pub name: &'static str,
    /// Column names, in order.
    pub columns: Vec<&'static str>,
    /// The columns' values, one vector per column, all of the same length.
    pub values: Vec<Vec<Option<f64>>>,
}

impl CurveTable {
    fn new(name: &'static str, columns: &[&'static str]) -> Self {
        Self {
            name,
            columns: columns.to_vec(),
            values: vec![Vec::new(); columns.len()],
        }
    }

    fn push(&mut self, row: &[Option<f64>]) {
        for (c, v) in self.values.iter_mut().zip(row) {
            c.push(*v);
        }
    }

    /// The table as CSV text with a header line.
    pub fn to_csv(&self) -> String {
        let mut b = self.columns.join(",");
        b.push('\n');
        let rows = self.values.first().map_or(0, Vec::len);
        for i in 0..rows {
            for (k, c) in self.values.iter().enumerate() {
                if k > 0 {
                    b.push(',');
                }
                if let Some(v) = c[i] {
                    b.push_str(&v.to_string());
                }
            }
            b.push('\n');
        }
        b
    }
}

fn se_at(c: &Curve, i: usize) -> Option<f64> {
    c.se.as_ref().map(|s| s[i])
}

/// The curve tables of an analysis, in the order [`write_curves`] writes them:
/// `timeseries.csv` (t, mean height, W, C(1) with standard errors, L, points),
/// `local_width.csv`, `correlation.csv`, `structure_factor.csv`, `structure_factor_binned.csv`
/// (long format: one block per curve time), `fluctuations.csv` (skewness and excess kurtosis
/// of h − ⟨h⟩ over time) and `covariance.csv` (its normalised covariance at the curve times,
/// with the correlation length and the variance) when computed, and `box_counts_front.csv` /
/// `box_counts_colony.csv` when computed.
pub fn curve_tables(a: &Analysis) -> Vec<CurveTable> {
    let mut out = Vec::new();
    let s = &a.series;
    let mut t = CurveTable::new(
        "timeseries.csv",
        &[
            "t",
            "mean_height",
            "mean_height_se",
            "width",
            "width_se",
            "step_height",
            "step_height_se",
            "system_size",
            "points",
        ],
    );
    for i in 0..s.width.x.len() {
        t.push(&[
            Some(s.width.x[i]),
            Some(s.mean_height.y[i]),
            se_at(&s.mean_height, i),
            Some(s.width.y[i]),
            se_at(&s.width, i),
            Some(s.step_height.y[i]),
            se_at(&s.step_height, i),
            Some(s.system_size[i]),
            Some(s.points[i] as f64),
        ]);
    }
    out.push(t);
    type Pick = fn(&crate::analysis::TimeCurves) -> &Curve;
    let sets: [(&'static str, [&'static str; 4], Pick); 4] = [
        ("local_width.csv", ["t", "l", "w", "w_se"], |c| {
            &c.local_width
        }),
        ("correlation.csv", ["t", "l", "C", "C_se"], |c| {
            &c.correlation
        }),
        ("structure_factor.csv", ["t", "k", "S", "S_se"], |c| {
            &c.structure
        }),
        (
            "structure_factor_binned.csv",
            ["t", "k", "S", "S_se"],
            |c| &c.structure_binned,
        ),
    ];
    for (name, head, pick) in sets {
        let mut t = CurveTable::new(name, &head);
        for tc in &a.curves {
            let c = pick(tc);
            for i in 0..c.x.len() {
                t.push(&[Some(tc.t), Some(c.x[i]), Some(c.y[i]), se_at(c, i)]);
            }
        }
        out.push(t);
    }
    let f = &a.fluctuations;
    if !f.skewness.x.is_empty() {
        let mut t = CurveTable::new(
            "fluctuations.csv",
            &[
                "t",
                "skewness",
                "skewness_se",
                "excess_kurtosis",
                "excess_kurtosis_se",
            ],
        );
        for i in 0..f.skewness.x.len() {
            t.push(&[
                Some(f.skewness.x[i]),
                Some(f.skewness.y[i]),
                se_at(&f.skewness, i),
                Some(f.excess_kurtosis.y[i]),
                se_at(&f.excess_kurtosis, i),
            ]);
        }
        out.push(t);
    }
    if !f.covariance.is_empty() {
        let mut t = CurveTable::new(
            "covariance.csv",
            &[
                "t",
                "l",
                "covariance",
                "covariance_se",
                "correlation_length",
                "variance",
            ],
        );
        for c in &f.covariance {
            for i in 0..c.normalised.x.len() {
                t.push(&[
                    Some(c.t),
                    Some(c.normalised.x[i]),
                    Some(c.normalised.y[i]),
                    se_at(&c.normalised, i),
                    c.correlation_length,
                    Some(c.variance),
                ]);
            }
        }
        out.push(t);
    }
    for (name, bc) in [
        ("box_counts_front.csv", &a.box_counts_front),
        ("box_counts_colony.csv", &a.box_counts_colony),
    ] {
        if let Some(bc) = bc {
            let mut t = CurveTable::new(name, &["t", "eps", "N", "N_se"]);
            for i in 0..bc.counts.x.len() {
                t.push(&[
                    Some(bc.t),
                    Some(bc.counts.x[i]),
                    Some(bc.counts.y[i]),
                    se_at(&bc.counts, i),
                ]);
            }
            out.push(t);
        }
    }
    out
}

/// Writes the curve CSVs of [`curve_tables`] into `dir` and returns their paths. A
/// standard-error field is empty for a single run.
pub fn write_curves(a: &Analysis, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut out = Vec::new();
    for t in curve_tables(a) {
        let p = dir.join(t.name);
        write_file(&p, &t.to_csv())?;
        out.push(p);
    }
    Ok(out)
}

/// Writes `exponents.json` (see [`Analysis::exponents_json`]) into `dir`.
#[cfg(feature = "json")]
pub fn write_exponents_json(a: &Analysis, input: &str, dir: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let p = dir.join("exponents.json");
    let body =
        serde_json::to_string_pretty(&a.exponents_json(input)).map_err(|e| RoughnessError::Io {
            path: p.display().to_string(),
            source: std::io::Error::other(e),
        })?;
    write_file(&p, &(body + "\n"))?;
    Ok(p)
}

/// Writes everything: `exponents.json`, the curve CSVs and the plots.
#[cfg(all(feature = "json", feature = "plots"))]
pub fn write_all(a: &Analysis, input: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v = vec![write_exponents_json(a, input, dir)?];
    v.extend(write_curves(a, dir)?);
    v.extend(crate::io::plot::write_plots(a, dir)?);
    Ok(v)
}
