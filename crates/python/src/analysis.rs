//! `cellsim.analyze`: the analysis of `cellsim analyze` on numpy arrays, with the library's
//! own readers and analysis (nothing of it is done again here).

use std::f64::consts::TAU;

use cellsim_roughness::io::{self, CsvInput, Layout, Table};
use cellsim_roughness::{
    AnalysisOptions, ClassifyOptions, CurveTimes, Detrend, ExtractOptions, FitWindows,
    FrontEnsemble, Geometry, Snapshot, analyze,
};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::arrays::{f64_array, first_non_finite};
use crate::error;

/// The options `cellsim analyze` takes, by their Python names.
const OPTIONS: &[&str] = &[
    "geometry",
    "layout",
    "dx",
    "x_range",
    "bins",
    "arc_length",
    "max_empty",
    "open",
    "velocity_window",
    "beta_window",
    "alpha_loc_window",
    "zeta_window",
    "crossover_window",
    "lambda_window",
    "k_window",
    "df_window",
    "df_colony_window",
    "detrend",
    "time",
    "all_times",
    "class_sigma",
    "class_tolerance",
    "per_decade",
];

/// The options of one call, read from the keyword arguments.
struct Options<'py> {
    kw: Option<Bound<'py, PyDict>>,
}

impl<'py> Options<'py> {
    fn new(kw: Option<Bound<'py, PyDict>>) -> PyResult<Self> {
        if let Some(kw) = &kw {
            for k in kw.keys() {
                let k: String = k.extract()?;
                if !OPTIONS.contains(&k.as_str()) {
                    return Err(error(format!(
                        "unknown option '{k}'; valid options: {}",
                        OPTIONS.join(", ")
                    )));
                }
            }
        }
        Ok(Self { kw })
    }

    fn get<T: for<'a> FromPyObject<'a>>(&self, name: &str, expected: &str) -> PyResult<Option<T>> {
        let Some(kw) = &self.kw else { return Ok(None) };
        match kw.get_item(name)? {
            None => Ok(None),
            Some(v) if v.is_none() => Ok(None),
            Some(v) => v.extract().map(Some).map_err(|_| {
                error(format!(
                    "{name}={}: expected {expected}",
                    v.repr().map_or("?".into(), |r| r.to_string())
                ))
            }),
        }
    }

    fn window(&self, name: &str) -> PyResult<Option<(f64, f64)>> {
        self.get(
            name,
            "a pair (A, B) of numbers with A < B, or None for the automatic window",
        )
    }

    fn geometry(&self) -> PyResult<Option<Geometry>> {
        match self
            .get::<String>("geometry", "'linear' or 'radial'")?
            .as_deref()
        {
            None => Ok(None),
            Some("linear") => Ok(Some(Geometry::Linear)),
            Some("radial") => Ok(Some(Geometry::Radial)),
            Some(g) => Err(error(format!(
                "geometry '{g}': expected 'linear' or 'radial'"
            ))),
        }
    }

    fn extract(&self) -> PyResult<ExtractOptions> {
        let max_empty = self
            .get("max_empty", "a fraction in [0, 1]")?
            .unwrap_or(0.1);
        cellsim_roughness::io::check_max_empty("max_empty", max_empty).map_err(error)?;
        Ok(ExtractOptions {
            dx: self.get("dx", "a column width > 0")?,
            x_range: self.window("x_range")?,
            periodic: !self.open()?,
            bins: self.get("bins", "a number of angular bins")?,
            arc_length: self.get("arc_length", "an arc length > 0")?,
            max_empty_fraction: max_empty,
        })
    }

    fn open(&self) -> PyResult<bool> {
        Ok(self.get("open", "True or False")?.unwrap_or(false))
    }

    fn analysis(&self) -> PyResult<AnalysisOptions> {
        let detrend = match self
            .get::<String>("detrend", "'mean' or 'linear'")?
            .as_deref()
        {
            None | Some("mean") => Detrend::WindowMean,
            Some("linear") => Detrend::LocalLinear,
            Some(d) => return Err(error(format!("detrend '{d}': expected 'mean' or 'linear'"))),
        };
        let all_times: bool = self.get("all_times", "True or False")?.unwrap_or(false);
        Ok(AnalysisOptions {
            windows: FitWindows {
                velocity: self.window("velocity_window")?,
                beta: self.window("beta_window")?,
                alpha_loc: self.window("alpha_loc_window")?,
                zeta: self.window("zeta_window")?,
                two_regime: self.window("crossover_window")?,
                lambda: self.window("lambda_window")?,
                k: self.window("k_window")?,
                df_front: self.window("df_window")?,
                df_colony: self.window("df_colony_window")?,
            },
            detrend,
            analysis_time: self.get("time", "a time (the nearest snapshot is used)")?,
            curve_times: if all_times {
                CurveTimes::All
            } else {
                CurveTimes::EarlyMiddleLate
            },
            per_decade: self.get("per_decade", "a whole number >= 1")?.unwrap_or(10),
            classify: ClassifyOptions {
                n_sigma: self.get("class_sigma", "a number")?.unwrap_or(2.0),
                tolerance: self.get("class_tolerance", "a number")?.unwrap_or(0.0),
            },
        })
    }
}

/// What an analysis returns to Python: `exponents.json`'s text, the summary table and the
/// curve tables (name without `.csv` -> column -> float64 array, NaN where the CSV is empty).
type Returned<'py> = (String, String, Bound<'py, PyDict>);

fn run<'py>(
    py: Python<'py>,
    fronts: FrontEnsemble,
    points: Option<cellsim_roughness::PointEnsemble>,
    opts: &AnalysisOptions,
    name: &str,
) -> PyResult<Returned<'py>> {
    let (json, summary, tables) = py
        .allow_threads(|| {
            let a = analyze(&fronts, points.as_ref(), opts)?;
            let json = serde_json::to_string(&a.exponents_json(name)).map_err(|e| {
                cellsim_roughness::RoughnessError::InvalidArgument {
                    what: "report".into(),
                    message: e.to_string(),
                }
            })?;
            Ok::<_, cellsim_roughness::RoughnessError>((
                json,
                a.summary_table(),
                io::curve_tables(&a),
            ))
        })
        .map_err(|e| error(e.to_string()))?;
    let curves = PyDict::new(py);
    for t in tables {
        let cols = PyDict::new(py);
        for (c, v) in t.columns.iter().zip(t.values) {
            let v: Vec<f64> = v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect();
            cols.set_item(*c, PyArray1::from_vec(py, v))?;
        }
        curves.set_item(t.name.trim_end_matches(".csv"), cols)?;
    }
    Ok((json, summary, curves))
}

/// Analyses heights (linear) or radii (radial) of shape (runs, times, positions) at `times` on
/// a uniform grid: from `x` (its first value and `(x[-1] - x[0]) / (n - 1)`, as the CSV reader
/// takes the grid) or from `x0` and `dx` (default 1 for linear fronts, 2 pi / positions for
/// radial ones). Returns `exponents.json`'s text, the summary table and the curve tables.
#[pyfunction]
#[pyo3(signature = (heights, times, x=None, x0=0.0, name="<array>".to_string(), **options))]
pub fn analyze_heights<'py>(
    py: Python<'py>,
    heights: &Bound<'py, PyAny>,
    times: &Bound<'py, PyAny>,
    x: Option<&Bound<'py, PyAny>>,
    x0: f64,
    name: String,
    options: Option<Bound<'py, PyDict>>,
) -> PyResult<Returned<'py>> {
    let opts = Options::new(options)?;
    let geometry = opts.geometry()?.unwrap_or(Geometry::Linear);
    let shape = "(runs, times, positions)";
    let h = f64_array::<numpy::Ix3>(heights, "heights", shape)?;
    let h = h.readonly();
    let [runs, nt, n] = [h.shape()[0], h.shape()[1], h.shape()[2]];
    if runs == 0 || nt == 0 || n == 0 {
        return Err(error(format!(
            "heights has shape ({runs}, {nt}, {n}); need at least one run, one time and one \
             position: {shape}"
        )));
    }
    let t = f64_array::<numpy::Ix1>(times, "times", "(times,)")?;
    let t = t.readonly();
    let t = t.as_slice().map_err(|e| error(format!("times: {e}")))?;
    if t.len() != nt {
        return Err(error(format!(
            "times has {} value(s) but heights has {nt} times (axis 1 of {shape})",
            t.len()
        )));
    }
    if let Some((i, v)) = first_non_finite(t) {
        return Err(error(format!(
            "times[{i}] is {v}; every time must be finite"
        )));
    }
    let (origin, step) = match x {
        Some(x) => {
            let x = f64_array::<numpy::Ix1>(x, "x", "(positions,)")?;
            let x = x.readonly();
            let x = x.as_slice().map_err(|e| error(format!("x: {e}")))?;
            if x.len() != n || n < 2 {
                return Err(error(format!(
                    "x has {} value(s) but heights has {n} positions (axis 2 of {shape})",
                    x.len()
                )));
            }
            (x[0], (x[n - 1] - x[0]) / (n - 1) as f64)
        }
        None => {
            let dx = opts.get::<f64>("dx", "a grid spacing > 0")?;
            let dx = dx.unwrap_or(match geometry {
                Geometry::Linear => 1.0,
                Geometry::Radial => TAU / n as f64,
            });
            (x0, dx)
        }
    };
    let opts_a = opts.analysis()?;
    let periodic = !opts.open()?;
    // A contiguous array is read as one slice; any other layout through its strides.
    let contiguous = h.as_slice().ok();
    let view = h.as_array();
    let at = |r: usize, ti: usize| -> Vec<f64> {
        match contiguous {
            Some(s) => s[(r * nt + ti) * n..(r * nt + ti + 1) * n].to_vec(),
            None => view.slice(numpy::ndarray::s![r, ti, ..]).to_vec(),
        }
    };
    let mut snaps = Vec::with_capacity(nt);
    for (ti, &time) in t.iter().enumerate() {
        let fronts: Vec<Vec<f64>> = (0..runs).map(|r| at(r, ti)).collect();
        if let Some((r, (i, v))) = fronts
            .iter()
            .enumerate()
            .find_map(|(r, f)| first_non_finite(f).map(|b| (r, b)))
        {
            return Err(error(format!(
                "heights[{r}, {ti}, {i}] is {v}; every height must be finite (NaN and infinite \
                 values are not valid)"
            )));
        }
        snaps.push(Snapshot {
            t: time + 0.0,
            origin,
            step,
            fronts,
        });
    }
    let labels = (0..runs).map(|r| r.to_string()).collect();
    let fronts = FrontEnsemble::new(geometry, periodic, labels, snaps)
        .map_err(|e| error(format!("{name}: {e}")))?;
    run(py, fronts, None, &opts_a, &name)
}

/// Analyses a table held column by column: `names` are all its column names, `columns` maps
/// the lower-case names of the layouts' numeric columns to float64 arrays; `runs` are the run labels and `run` each row's index into them. The layout
/// is `layout` ("profiles", "radial" or "points") or detected from the names as the CSV reader
/// detects it. Returns what [`analyze_heights`] returns.
#[pyfunction]
#[pyo3(signature = (names, columns, runs, run, name="<table>".to_string(), **options))]
pub fn analyze_table<'py>(
    py: Python<'py>,
    names: Vec<String>,
    columns: &Bound<'py, PyDict>,
    runs: Vec<String>,
    run: &Bound<'py, PyAny>,
    name: String,
    options: Option<Bound<'py, PyDict>>,
) -> PyResult<Returned<'py>> {
    let opts = Options::new(options)?;
    let names: Vec<String> = names
        .iter()
        .map(|n| n.trim().to_ascii_lowercase())
        .collect();
    let layout = match opts
        .get::<String>("layout", "'profiles', 'radial' or 'points'")?
        .as_deref()
    {
        Some("profiles") => Layout::Profiles,
        Some("radial") => Layout::Radial,
        Some("points") => Layout::Points,
        Some(l) => {
            return Err(error(format!(
                "layout '{l}': expected 'profiles' (run,t,x,h), 'radial' (run,t,theta,r) or \
                 'points' (run,t,x,y)"
            )));
        }
        None => io::detect_layout(&names).ok_or_else(|| {
            error(format!(
                "{name}: the columns [{}] are none of the layouts 'run,t,x,h' (linear \
                 profiles), 'run,t,theta,r' (radial fronts), 'run,t,x,y' (point sets)",
                names.join(",")
            ))
        })?,
    };
    let cols = layout.columns();
    let mut data = Vec::new();
    for c in &cols[1..] {
        let Some(v) = columns
            .get_item(*c)?
            .filter(|_| names.iter().any(|n| n == c))
        else {
            return Err(error(format!(
                "{name}: missing column '{c}' (layout {layout}); the columns are [{}]",
                names.join(",")
            )));
        };
        let a = f64_array::<numpy::Ix1>(&v, &format!("column '{c}'"), "(rows,)")?;
        data.push(a.to_vec()?);
    }
    let run = run
        .downcast::<numpy::PyArray1<i64>>()
        .map_err(|_| error("the run column's indices must be an int64 array"))?;
    let run: Vec<usize> = run
        .to_vec()?
        .into_iter()
        .map(|r| usize::try_from(r).unwrap_or(usize::MAX))
        .collect();
    let table = Table {
        runs: &runs,
        run: &run,
        t: &data[0],
        a: &data[1],
        b: &data[2],
    };
    let open = opts.open()?;
    let geometry = opts.geometry()?;
    let extract = opts.extract()?;
    let opts_a = opts.analysis()?;
    let (fronts, points) = py.allow_threads(|| {
        let input: CsvInput =
            io::from_table(layout, table, &name, open).map_err(|e| error(e.to_string()))?;
        io::fronts_to_analyze(input, geometry, &extract).map_err(|e| error(format!("{name}: {e}")))
    })?;
    self::run(py, fronts, points, &opts_a, &name)
}
