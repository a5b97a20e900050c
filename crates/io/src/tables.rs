//! The small CSV tables of a run and of an ensemble: every node's position, the divisions, the
//! deaths (apoptosis), the mitotic index, the pins, and the cell centres of every replicate
//! combined from their time series.

use std::io::{BufRead, Write};
use std::path::Path;

use cellsim_sim::Simulation;

/// Writes every node's position as `run,t,x,y` (the layout `cellsim analyze` reads), with
/// `run` = `run_id`.
pub fn write_node_positions(
    out: &mut impl Write,
    run_id: u64,
    sim: &Simulation,
) -> std::io::Result<()> {
    let n = sim.nodes();
    let t = sim.time();
    writeln!(out, "run,t,x,y")?;
    for i in 0..n.len() {
        writeln!(out, "{run_id},{t},{},{}", n.x[i], n.y[i])?;
    }
    Ok(())
}

/// Writes every division of a run: `step,t,mother,daughter1,daughter2`.
pub fn write_divisions(out: &mut impl Write, sim: &Simulation) -> std::io::Result<()> {
    let dt = sim.config().run.dt;
    writeln!(out, "step,t,mother,daughter1,daughter2")?;
    for e in sim.events() {
        writeln!(
            out,
            "{},{},{},{},{}",
            e.step,
            e.step as f64 * dt,
            e.mother,
            e.daughters[0],
            e.daughters[1]
        )?;
    }
    Ok(())
}

/// Writes every removal of a dying cell (apoptosis): `step,t,cell`, `cell` the stable id, in
/// the order of the removals (by step, then by id).
pub fn write_deaths(out: &mut impl Write, sim: &Simulation) -> std::io::Result<()> {
    let dt = sim.config().run.dt;
    writeln!(out, "step,t,cell")?;
    for d in sim.deaths() {
        writeln!(out, "{},{},{}", d.step, d.step as f64 * dt, d.id)?;
    }
    Ok(())
}

/// Writes the mitotic index of `[counting]`, one row per complete bin of `counting.interval`
/// steps: `bin,step_start,step_end,t_end,divisions,cells_at_start,mitotic_index` (see
/// [`cellsim_sim::counting::MitoticBin`]).
pub fn write_mitotic_index(out: &mut impl Write, sim: &Simulation) -> std::io::Result<()> {
    let dt = sim.config().run.dt;
    writeln!(
        out,
        "bin,step_start,step_end,t_end,divisions,cells_at_start,mitotic_index"
    )?;
    for b in sim.mitotic_bins() {
        writeln!(
            out,
            "{},{},{},{},{},{},{}",
            b.bin,
            b.step_start,
            b.step_end,
            b.step_end as f64 * dt,
            b.divisions,
            b.cells_at_start,
            b.mitotic_index
        )?;
    }
    Ok(())
}

/// Writes the pins' centres: `pin,x,y,z`.
pub fn write_pins(out: &mut impl Write, sim: &Simulation) -> std::io::Result<()> {
    writeln!(out, "pin,x,y,z")?;
    for (i, c) in sim.pin_centres().iter().enumerate() {
        writeln!(out, "{i},{},{},{}", c[0], c[1], c[2])?;
    }
    Ok(())
}

/// Cell cycles from a divisions file's text ([`write_divisions`]): the mean time from a cell's
/// birth (its mother's division) to its own division, and how many cells were both born and
/// divided within the run. Cells still growing at the end are not counted, so long cycles are
/// under-represented in a short run.
pub fn mean_cycle(divisions_csv: &str) -> Option<(f64, usize)> {
    let mut born = std::collections::HashMap::new();
    let (mut sum, mut n) = (0.0, 0usize);
    for line in divisions_csv.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        if v.len() < 5 {
            continue;
        }
        let (Ok(t), Ok(m)) = (v[1].parse::<f64>(), v[2].parse::<u64>()) else {
            continue;
        };
        if let Some(b) = born.remove(&m) {
            sum += t - b;
            n += 1;
        }
        for d in &v[3..5] {
            if let Ok(d) = d.parse::<u64>() {
                born.insert(d, t);
            }
        }
    }
    (n > 0).then(|| (sum / n as f64, n))
}

/// Calls `each` with the fields of the columns `names` (in that order) of every complete row
/// of the time series at `timeseries`, read by its header; `Ok(false)` without calling it where
/// the header lacks `names[N - 1]` and `optional_last` is set. Errors name the file: a read
/// error, or a header without one of the columns.
fn each_row<const N: usize>(
    timeseries: &Path,
    names: [&str; N],
    optional_last: bool,
    mut each: impl FnMut([&str; N], usize) -> Result<(), CentresError>,
) -> Result<bool, CentresError> {
    let read = |e: std::io::Error| {
        CentresError::Read(format!("cannot read {}: {e}", timeseries.display()))
    };
    let file = std::fs::File::open(timeseries).map_err(read)?;
    let mut lines = std::io::BufReader::new(file).lines();
    let header = lines.next().transpose().map_err(read)?.unwrap_or_default();
    let cols: Vec<&str> = header.split(',').collect();
    let mut idx = [0; N];
    for (k, name) in names.iter().enumerate() {
        match cols.iter().position(|c| c == name) {
            Some(i) => idx[k] = i,
            None if optional_last && k + 1 == N => return Ok(false),
            None => {
                return Err(CentresError::Read(format!(
                    "{}: no column '{name}' in the header '{header}'",
                    timeseries.display()
                )));
            }
        }
    }
    for (n, line) in lines.enumerate() {
        let line = line.map_err(read)?;
        let v: Vec<&str> = line.split(',').collect();
        if v.len() < cols.len() {
            continue;
        }
        each(idx.map(|i| v[i]), n + 2)?;
    }
    Ok(true)
}

/// Appends the `run,t,x,y` columns of the time series at `timeseries` (read by its header) to
/// `out`, the combined centres of an ensemble. Errors name the file: a read error, or a header
/// without one of the columns.
pub fn append_centres(out: &mut impl Write, timeseries: &Path) -> Result<(), CentresError> {
    each_row(
        timeseries,
        ["run", "t", "x", "y"],
        false,
        |[r, t, x, y], _| writeln!(out, "{r},{t},{x},{y}").map_err(CentresError::Write),
    )
    .map(|_| ())
}

/// Calls `each(run, t, [x, y], type)` for every cell centre of the time series at `timeseries`
/// with its type (the `type` column, written where a run has [cell types]); `Ok(false)` where
/// the series has no `type` column (every cell of the one type). Errors name the file and the
/// line of a time or coordinate that is not a number.
///
/// [cell types]: cellsim_sim::Config::cell_types
pub fn typed_centres(
    timeseries: &Path,
    mut each: impl FnMut(&str, f64, [f64; 2], &str),
) -> Result<bool, CentresError> {
    each_row(
        timeseries,
        ["run", "t", "x", "y", "type"],
        true,
        |[r, t, x, y, k], line| {
            let num = |v: &str, name: &str| {
                v.parse::<f64>().map_err(|_| {
                    CentresError::Read(format!(
                        "{}:{line}: {name} '{v}' is not a number",
                        timeseries.display()
                    ))
                })
            };
            each(r, num(t, "t")?, [num(x, "x")?, num(y, "y")?], k);
            Ok(())
        },
    )
}

/// Why the combined centres could not be written.
#[derive(Debug)]
pub enum CentresError {
    /// A replicate's time series could not be read (the message names it).
    Read(String),
    /// The combined file could not be written.
    Write(std::io::Error),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cycle_is_the_time_from_birth_to_division() {
        // Cell 1 divides at t = 1 into 2 and 3; 2 divides at 3.5, 3 at 2: cycles 2.5 and 1.
        let text = "step,t,mother,daughter1,daughter2\n10,1,1,2,3\n20,2,3,4,5\n35,3.5,2,6,7\n";
        let (mean, n) = mean_cycle(text).unwrap();
        assert_eq!(n, 2);
        assert!((mean - 1.75).abs() < 1e-12, "{mean}");
        assert_eq!(
            mean_cycle("step,t,mother,daughter1,daughter2\n10,1,1,2,3\n"),
            None
        );
    }

    #[test]
    fn the_centres_are_read_by_the_header() {
        let dir = std::env::temp_dir().join(format!("cellsim-centres-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ts = dir.join("timeseries.csv");
        std::fs::write(&ts, "x,run,y,t\n1.5,3,2.5,0.1\n4,3\n").unwrap();
        let mut out = Vec::new();
        append_centres(&mut out, &ts).unwrap();
        assert_eq!(String::from_utf8(out).unwrap(), "3,0.1,1.5,2.5\n");
        std::fs::write(&ts, "run,t,x\n").unwrap();
        let Err(CentresError::Read(e)) = append_centres(&mut Vec::new(), &ts) else {
            panic!("a header without y is refused");
        };
        assert!(e.contains("no column 'y'"), "{e}");
        std::fs::write(&ts, "run,t,x,y\n0,1,2,3\n").unwrap();
        assert!(!typed_centres(&ts, |_, _, _, _| panic!("no type column")).unwrap());
        std::fs::write(
            &ts,
            "type,run,t,x,y\nsoft,0,1,2,3\nfirst,0,1,4,5\nfirst,0,x,1,1\n",
        )
        .unwrap();
        let mut seen = Vec::new();
        let e = typed_centres(&ts, |r, t, p, k| seen.push(format!("{r} {t} {p:?} {k}")));
        assert_eq!(seen, ["0 1 [2.0, 3.0] soft", "0 1 [4.0, 5.0] first"]);
        let Err(CentresError::Read(e)) = e else {
            panic!("a time that is not a number is refused");
        };
        assert!(e.contains("timeseries.csv:4: t 'x' is not a number"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
