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

fn se_at(c: &Curve, i: usize) -> String {
    c.se.as_ref().map_or(String::new(), |s| format!("{}", s[i]))
}

fn write_file(path: &Path, body: &str) -> Result<()> {
    let mut f = std::fs::File::create(path).map_err(io_err(path))?;
    f.write_all(body.as_bytes()).map_err(io_err(path))
}

/// Writes the curve CSVs into `dir` and returns their paths:
/// `timeseries.csv` (t, mean height, W, C(1) with standard errors, L,
/// points), `local_width.csv`, `correlation.csv`, `structure_factor.csv`,
/// `structure_factor_binned.csv` (long format: one block per curve time) and
/// `box_counts_front.csv` / `box_counts_colony.csv` when computed, `fluctuations.csv`
/// (skewness and excess kurtosis of h − ⟨h⟩ over time) and `covariance.csv` (its normalised
/// covariance at the curve times, with the correlation length and the variance). A
/// standard-error field is empty for a single run.
pub fn write_curves(a: &Analysis, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut out = Vec::new();
    let s = &a.series;
    let mut b = String::from(
        "t,mean_height,mean_height_se,width,width_se,step_height,step_height_se,system_size,points\n",
    );
    for i in 0..s.width.x.len() {
        b.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            s.width.x[i],
            s.mean_height.y[i],
            se_at(&s.mean_height, i),
            s.width.y[i],
            se_at(&s.width, i),
            s.step_height.y[i],
            se_at(&s.step_height, i),
            s.system_size[i],
            s.points[i]
        ));
    }
    let p = dir.join("timeseries.csv");
    write_file(&p, &b)?;
    out.push(p);
    type Pick = fn(&crate::analysis::TimeCurves) -> &Curve;
    let sets: [(&str, &str, Pick); 4] = [
        ("local_width.csv", "t,l,w,w_se\n", |c| &c.local_width),
        ("correlation.csv", "t,l,C,C_se\n", |c| &c.correlation),
        ("structure_factor.csv", "t,k,S,S_se\n", |c| &c.structure),
        ("structure_factor_binned.csv", "t,k,S,S_se\n", |c| {
            &c.structure_binned
        }),
    ];
    for (name, head, pick) in sets {
        let mut b = String::from(head);
        for tc in &a.curves {
            let c = pick(tc);
            for i in 0..c.x.len() {
                b.push_str(&format!("{},{},{},{}\n", tc.t, c.x[i], c.y[i], se_at(c, i)));
            }
        }
        let p = dir.join(name);
        write_file(&p, &b)?;
        out.push(p);
    }
    let f = &a.fluctuations;
    if !f.skewness.x.is_empty() {
        let mut b = String::from("t,skewness,skewness_se,excess_kurtosis,excess_kurtosis_se\n");
        for i in 0..f.skewness.x.len() {
            b.push_str(&format!(
                "{},{},{},{},{}\n",
                f.skewness.x[i],
                f.skewness.y[i],
                se_at(&f.skewness, i),
                f.excess_kurtosis.y[i],
                se_at(&f.excess_kurtosis, i)
            ));
        }
        let p = dir.join("fluctuations.csv");
        write_file(&p, &b)?;
        out.push(p);
    }
    if !f.covariance.is_empty() {
        let mut b = String::from("t,l,covariance,covariance_se,correlation_length,variance\n");
        for c in &f.covariance {
            let xi = c
                .correlation_length
                .map_or(String::new(), |v| v.to_string());
            for i in 0..c.normalised.x.len() {
                b.push_str(&format!(
                    "{},{},{},{},{xi},{}\n",
                    c.t,
                    c.normalised.x[i],
                    c.normalised.y[i],
                    se_at(&c.normalised, i),
                    c.variance
                ));
            }
        }
        let p = dir.join("covariance.csv");
        write_file(&p, &b)?;
        out.push(p);
    }
    for (name, bc) in [
        ("box_counts_front.csv", &a.box_counts_front),
        ("box_counts_colony.csv", &a.box_counts_colony),
    ] {
        if let Some(bc) = bc {
            let mut b = String::from("t,eps,N,N_se\n");
            for i in 0..bc.counts.x.len() {
                b.push_str(&format!(
                    "{},{},{},{}\n",
                    bc.t,
                    bc.counts.x[i],
                    bc.counts.y[i],
                    se_at(&bc.counts, i)
                ));
            }
            let p = dir.join(name);
            write_file(&p, &b)?;
            out.push(p);
        }
    }
    Ok(out)
}

/// Writes `exponents.json` (see [`Analysis::exponents_json`]) into `dir`.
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
pub fn write_all(a: &Analysis, input: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v = vec![write_exponents_json(a, input, dir)?];
    v.extend(write_curves(a, dir)?);
    v.extend(crate::io::plot::write_plots(a, dir)?);
    Ok(v)
}
