//! A study's results in the form of the paper's Table III (Markdown, and JSON with the feature
//! `json`), beside the paper's values and the reference classes, and the table of every
//! replicate's own exponents (`replicates.csv`).
//!
//! Both take their exponent columns from [`Exponent::TABLE_III`], so that every value of the
//! study's table can be found again, replicate by replicate, in the replicates' table.

use crate::analysis::Analysis;
use crate::classify::CLASSES;
use crate::estimate::{Estimate, Exponent};
use serde::Serialize;

/// Name of the per-replicate table a study writes beside its Table III.
pub const REPLICATES_FILE: &str = "replicates.csv";

/// Values the paper reports for a configuration (Table III and the velocities of its §IV), as
/// value and error; `None` where the paper gives none. The paper gives no lambda.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PaperValues {
    /// Front velocity (at short times where the paper gives a crossover).
    pub velocity: Option<(f64, f64)>,
    /// The late-time front velocity where the paper reports a crossover.
    pub velocity_late: Option<(f64, f64)>,
    /// Fractal dimension of the front (of the colony where the front has none).
    #[serde(rename = "d_f")]
    pub df: Option<(f64, f64)>,
    /// alpha_loc.
    pub alpha_loc: Option<(f64, f64)>,
    /// zeta.
    pub zeta: Option<(f64, f64)>,
    /// alpha (structure factor).
    pub alpha: Option<(f64, f64)>,
    /// beta.
    pub beta: Option<(f64, f64)>,
}

impl PaperValues {
    /// The paper's value of an exponent (the short-time velocity for [`Exponent::Velocity`]);
    /// `None` where it gives none.
    pub fn get(&self, x: Exponent) -> Option<(f64, f64)> {
        match x {
            Exponent::Velocity => self.velocity,
            Exponent::Df | Exponent::DfFront | Exponent::DfColony => self.df,
            Exponent::AlphaLoc => self.alpha_loc,
            Exponent::Zeta => self.zeta,
            Exponent::Alpha => self.alpha,
            Exponent::Beta => self.beta,
            Exponent::Lambda => None,
        }
    }
}

/// What a study's Table III says of the study beside its measured values: the configuration
/// as the caller names and describes it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Study {
    /// The study's name (a preset's name, or a configuration file).
    pub label: String,
    /// The adhesion in words, as the paper's table names it ("strong" or "weak").
    pub adhesion: String,
    /// The contact attraction stiffness k_A.
    pub attraction_stiffness: f64,
    /// The density of the pins.
    pub disorder_density: f64,
    /// The number of pins (0: no disorder).
    pub pins: usize,
    /// The paper's values, for its own configurations.
    pub paper: Option<PaperValues>,
    /// What was left out of the analysis, in words (the notes of
    /// [`crate::radial_selection`]); empty when nothing was.
    pub left_out: Vec<String>,
}

/// A measured cell of the Markdown table: value ± error and the p-value, or a dash.
fn cell_text(e: &Estimate) -> String {
    match e {
        Estimate::Measured(m) => {
            let p = m
                .p_value
                .map_or(String::new(), |p| format!(" (p = {p:.2})"));
            format!("{:.2} ± {:.2}{p}", m.value, m.error)
        }
        Estimate::Undefined { .. } => "–".into(),
    }
}

/// Whether the column `x` shows the colony's fractal dimension: [`Exponent::Df`] where the
/// front has none. The tables say so beside the value, since a compact colony's dimension (near
/// 2) is not its front's.
fn df_of_colony(x: Exponent, e: &crate::Exponents) -> bool {
    x == Exponent::Df && std::ptr::eq(x.of(e), &e.df_colony)
}

/// One of the paper's values: value ± error, or a dash.
fn paper_cell(v: Option<(f64, f64)>) -> String {
    v.map_or("–".into(), |(a, b)| format!("{a:.2} ± {b:.2}"))
}

/// The paper's entry of a column: value ± error, both velocities where it reports a crossover.
fn paper_entry(p: &PaperValues, x: Exponent) -> String {
    match (x, p.velocity_late) {
        (Exponent::Velocity, Some(late)) => format!(
            "{} (short times), {} (late)",
            paper_cell(p.velocity),
            paper_cell(Some(late))
        ),
        _ => paper_cell(p.get(x)),
    }
}

/// One row of the Markdown table: its name, its adhesion and a cell per column.
fn row(md: &mut String, name: &str, adhesion: &str, cell: impl Fn(Exponent) -> String) {
    md.push_str(&format!("| {name} | {adhesion} |"));
    for x in Exponent::TABLE_III {
        md.push_str(&format!(" {} |", cell(x)));
    }
    md.push('\n');
}

/// The study's Table III in Markdown: a title naming the configuration, the row of this study
/// (value ± error and the p-value of each column of [`Exponent::TABLE_III`]), the paper's row
/// where the study has [`Study::paper`], a row per reference class, then how the errors and
/// p-values were obtained, the nearest class, the analysis's notes and what was left out.
pub fn table_markdown(a: &Analysis, s: &Study) -> String {
    let adhesion = &s.adhesion;
    let disorder = match s.pins {
        0 => "no disorder".to_string(),
        pins => format!("disorder density {} ({pins} pins)", s.disorder_density),
    };
    let mut md = format!(
        "# {}: {} colony, {adhesion} adhesion (k_A = {}), {disorder}, {} runs\n\n",
        s.label, a.geometry, s.attraction_stiffness, a.n_runs
    );
    md.push_str("| Configuration | Adhesion |");
    for x in Exponent::TABLE_III {
        md.push_str(&format!(" {} |", x.symbol()));
    }
    md.push_str("\n|---|---|");
    for _ in Exponent::TABLE_III {
        md.push_str("---|");
    }
    md.push('\n');
    let e = &a.exponents;
    row(
        &mut md,
        &format!("this study ({} runs)", a.n_runs),
        adhesion,
        |x| {
            let text = cell_text(x.of(e));
            match x.of(e).measured() {
                Some(_) if df_of_colony(x, e) => format!("{text} (colony)"),
                _ => text,
            }
        },
    );
    if let Some(p) = &s.paper {
        row(&mut md, "paper", adhesion, |x| paper_entry(p, x));
    }
    for c in CLASSES.iter() {
        row(&mut md, c.name, "–", |x| {
            c.value(x).map_or("–".into(), |v| format!("{v:.2}"))
        });
    }
    md.push_str(&format!(
        "\nErrors: {}. p: goodness of each power law or line (Hotelling's T^2 with the covariance of the curve's points across runs; none with fewer than 4 runs). Each replicate's own values: {REPLICATES_FILE}.\n",
        a.error_method.describe()
    ));
    md.push_str(&format!(
        "\nNearest class: {} (from {}).\n",
        a.classification.class,
        a.classification.used.join(", ")
    ));
    for n in &a.notes {
        md.push_str(&format!("\n- {n}"));
    }
    md.push('\n');
    if !s.left_out.is_empty() {
        md.push_str(&format!(
            "\nLeft out of the analysis: {}.\n",
            s.left_out.join("; ")
        ));
    }
    md
}

/// One measured cell of the table in JSON: value, error, how the error was obtained, p-value and
/// each run's own value; or no value and why.
#[cfg(feature = "json")]
fn cell_json(e: &Estimate) -> serde_json::Value {
    match e {
        Estimate::Measured(m) => serde_json::json!({
            "value": m.value,
            "error": m.error,
            "error_method": m.error_method.describe(),
            "p_value": m.p_value,
            "per_run": m.per_run.values,
        }),
        Estimate::Undefined { reason } => serde_json::json!({"value": null, "reason": reason}),
    }
}

/// The study's Table III in JSON: the configuration (`study`, `geometry`, `adhesion`,
/// `attraction_stiffness`, `disorder_density`, `pins`, `runs`), the measured columns of
/// [`Exponent::TABLE_III`] by name, the paper's values (null for a configuration not the
/// paper's), the reference classes, the nearest class and, where something was, `left_out`.
#[cfg(feature = "json")]
pub fn table_json(a: &Analysis, s: &Study) -> serde_json::Value {
    let measured: serde_json::Map<String, serde_json::Value> = Exponent::TABLE_III
        .iter()
        .map(|x| {
            let estimate = x.of(&a.exponents);
            let mut cell = cell_json(estimate);
            // Whose dimension a measured d_f is.
            if *x == Exponent::Df && estimate.measured().is_some() {
                let of = if df_of_colony(*x, &a.exponents) {
                    "colony"
                } else {
                    "front"
                };
                cell["of"] = serde_json::json!(of);
            }
            (x.name().to_string(), cell)
        })
        .collect();
    let classes: Vec<serde_json::Value> = CLASSES
        .iter()
        .map(|c| serde_json::json!({"name": c.name, "alpha": c.alpha, "alpha_loc": c.alpha_loc, "beta": c.beta}))
        .collect();
    let mut json = serde_json::json!({
        "study": s.label,
        "geometry": a.geometry.to_string(),
        "adhesion": s.adhesion,
        "attraction_stiffness": s.attraction_stiffness,
        "disorder_density": s.disorder_density,
        "pins": s.pins,
        "runs": a.n_runs,
        "measured": measured,
        "paper": s.paper,
        "classes": classes,
        "nearest_class": a.classification.class,
    });
    if !s.left_out.is_empty() {
        json["left_out"] = serde_json::json!(s.left_out);
    }
    json
}

/// One replicate's row of the replicates' table beyond its exponents.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReplicateRecord {
    /// The caller's own fields of the replicate (its number, seed, …), one per name of the
    /// leading columns given to [`replicates_csv`], as they are to be written.
    pub fields: Vec<String>,
    /// The mean cell cycle of the replicate (the mean time from a cell's birth to its own
    /// division) and the number of cycles it averages; `None` where no cell completed one.
    pub mean_cycle: Option<(f64, usize)>,
}

/// The replicates' table (`replicates.csv`): a row per run of the analysis, in its order, with
/// the caller's `leading` columns, the mean cell cycle and the number of cycles it averages,
/// the velocity in lengths per cell cycle, and the run's own value of the velocity and of every
/// other column of [`Exponent::TABLE_III`] (each from that run's curve alone, the `per_run`
/// values of the analysis), so that every entry of the study's table can be recomputed from the
/// replicates. A field is empty where its value is undefined. `records` holds one record per run
/// of the analysis.
pub fn replicates_csv(a: &Analysis, leading: &[&str], records: &[ReplicateRecord]) -> String {
    let columns = replicate_columns();
    let mut text = leading.join(",");
    text.push_str(",mean_cycle,cycles,velocity_per_cycle");
    for x in &columns {
        text.push_str(&format!(",{}", x.name()));
    }
    text.push('\n');
    let value = |x: Exponent, r: usize| -> Option<f64> {
        x.of(&a.exponents)
            .measured()
            .and_then(|m| m.per_run.values.get(r).copied().flatten())
    };
    let fmt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    for (r, record) in records.iter().enumerate() {
        let cycle = record.mean_cycle;
        text.push_str(&record.fields.join(","));
        text.push_str(&format!(
            ",{},{},{}",
            fmt(cycle.map(|c| c.0)),
            cycle.map_or(String::new(), |c| c.1.to_string()),
            fmt(value(Exponent::Velocity, r)
                .zip(cycle)
                .map(|(v, c)| v * c.0)),
        ));
        for &x in &columns {
            text.push_str(&format!(",{}", fmt(value(x, r))));
        }
        text.push('\n');
    }
    text
}

/// The exponent columns of the replicates' table: the velocity first, then the other columns
/// of Table III in its order.
fn replicate_columns() -> Vec<Exponent> {
    std::iter::once(Exponent::Velocity)
        .chain(
            Exponent::TABLE_III
                .into_iter()
                .filter(|&x| x != Exponent::Velocity),
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::front::{FrontEnsemble, Geometry, Snapshot};
    use crate::{AnalysisOptions, analyze};
    use std::f64::consts::TAU;

    /// Two runs of a sinusoidal front (4 periods, 64 points) rising at 2 per unit time and
    /// growing in amplitude, at t = 1..=20.
    fn analysis() -> Analysis {
        let snaps = (1..=20)
            .map(|t| {
                let t = t as f64;
                let front = |phase: f64| -> Vec<f64> {
                    (0..64)
                        .map(|x| 2.0 * t + t.sqrt() * (x as f64 * TAU * 4.0 / 64.0 + phase).sin())
                        .collect()
                };
                Snapshot {
                    t,
                    origin: 0.0,
                    step: 1.0,
                    fronts: vec![front(0.0), front(1.0)],
                }
            })
            .collect();
        let ens = FrontEnsemble::new(Geometry::Linear, true, vec!["0".into(), "1".into()], snaps)
            .unwrap();
        analyze(&ens, None, &AnalysisOptions::default()).unwrap()
    }

    fn study(paper: Option<PaperValues>) -> Study {
        Study {
            label: "lwl".into(),
            adhesion: "weak".into(),
            attraction_stiffness: 10.0,
            disorder_density: 0.1,
            pins: 48,
            paper,
            left_out: vec!["replicate 3 (never more than 2 cells)".into()],
        }
    }

    fn paper() -> PaperValues {
        PaperValues {
            velocity: Some((1.06, 0.03)),
            velocity_late: Some((0.73, 0.07)),
            df: Some((1.33, 0.06)),
            beta: Some((0.51, 0.05)),
            ..PaperValues::default()
        }
    }

    /// The cells of a Markdown table row.
    fn cells(line: &str) -> Vec<&str> {
        let inner = line.strip_prefix("| ").and_then(|l| l.strip_suffix(" |"));
        inner.expect(line).split(" | ").collect()
    }

    #[test]
    fn the_markdown_has_a_column_per_exponent_the_paper_row_and_the_classes() {
        let a = analysis();
        let md = table_markdown(&a, &study(Some(paper())));
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(
            lines[0],
            "# lwl: linear colony, weak adhesion (k_A = 10), disorder density 0.1 (48 pins), 2 runs"
        );
        assert_eq!(
            lines[2],
            "| Configuration | Adhesion | d_f | α_loc | ζ | α | β | λ | ⟨v⟩ |"
        );
        assert_eq!(lines[3], "|---|---|---|---|---|---|---|---|---|");
        let rows: Vec<Vec<&str>> = lines[4..]
            .iter()
            .take_while(|l| l.starts_with('|'))
            .map(|l| cells(l))
            .collect();
        assert_eq!(rows.len(), 2 + CLASSES.len(), "{md}");
        assert!(
            rows.iter()
                .all(|r| r.len() == 2 + Exponent::TABLE_III.len())
        );
        // This study: a cell per exponent, each the analysis's own value.
        assert_eq!(rows[0][..2], ["this study (2 runs)", "weak"]);
        for (x, cell) in Exponent::TABLE_III.iter().zip(&rows[0][2..]) {
            match x.of(&a.exponents).value() {
                Some((v, e)) => assert!(cell.starts_with(&format!("{v:.2} ± {e:.2}")), "{x:?}"),
                None => assert_eq!(*cell, "–", "{x:?}"),
            }
        }
        assert!(rows[0][8].starts_with("2.00 ± 0.00"), "{:?}", rows[0]);
        // The paper: its values where it gives them, both velocities of a crossover.
        assert_eq!(
            rows[1],
            [
                "paper",
                "weak",
                "1.33 ± 0.06",
                "–",
                "–",
                "–",
                "0.51 ± 0.05",
                "–",
                "1.06 ± 0.03 (short times), 0.73 ± 0.07 (late)"
            ]
        );
        assert_eq!(
            rows[2],
            ["KPZ", "–", "–", "0.50", "–", "0.50", "0.33", "–", "–"]
        );
        assert_eq!(rows[5][0], "MBE");
        assert!(md.contains("Each replicate's own values: replicates.csv."));
        assert!(
            md.ends_with("\nLeft out of the analysis: replicate 3 (never more than 2 cells).\n")
        );
        // Without the paper's values, no paper row; nothing left out, no such line.
        let plain = table_markdown(
            &a,
            &Study {
                left_out: Vec::new(),
                pins: 0,
                ..study(None)
            },
        );
        assert!(!plain.contains("| paper |") && !plain.contains("Left out"));
        assert!(
            plain
                .starts_with("# lwl: linear colony, weak adhesion (k_A = 10), no disorder, 2 runs")
        );
    }

    #[cfg(feature = "json")]
    #[test]
    fn the_json_names_every_column_and_the_paper_values() {
        let a = analysis();
        let j = table_json(&a, &study(Some(paper())));
        let measured = j["measured"].as_object().unwrap();
        let names: Vec<&str> = measured.keys().map(String::as_str).collect();
        let mut expected: Vec<&str> = Exponent::TABLE_III.iter().map(|x| x.name()).collect();
        expected.sort_unstable();
        assert_eq!(names, expected);
        let v = &measured["velocity"];
        assert!((v["value"].as_f64().unwrap() - 2.0).abs() < 1e-9, "{v}");
        assert_eq!(v["per_run"].as_array().unwrap().len(), 2);
        assert_eq!(v["error_method"], "jackknife over 2 runs");
        assert!(measured["d_f"]["value"].is_null() && measured["d_f"]["reason"].is_string());
        assert_eq!(j["paper"]["d_f"], serde_json::json!([1.33, 0.06]));
        assert_eq!(j["paper"]["velocity_late"], serde_json::json!([0.73, 0.07]));
        assert!(j["paper"]["zeta"].is_null());
        assert_eq!(
            (j["geometry"].as_str(), j["pins"].as_u64()),
            (Some("linear"), Some(48))
        );
        assert_eq!(j["runs"], 2);
        assert_eq!(j["classes"].as_array().unwrap().len(), CLASSES.len());
        assert_eq!(j["left_out"][0], "replicate 3 (never more than 2 cells)");
        assert!(table_json(&a, &study(None))["paper"].is_null());
    }

    #[test]
    fn the_replicates_table_has_each_runs_own_values() {
        let a = analysis();
        let records = [
            ReplicateRecord {
                fields: vec!["0".into(), "11".into()],
                mean_cycle: Some((0.5, 3)),
            },
            ReplicateRecord {
                fields: vec!["1".into(), "12".into()],
                mean_cycle: None,
            },
        ];
        let csv = replicates_csv(&a, &["replicate", "seed"], &records);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "replicate,seed,mean_cycle,cycles,velocity_per_cycle,velocity,d_f,alpha_loc,zeta,alpha,beta,lambda"
        );
        assert_eq!(lines.len(), 3);
        let per_run = |x: Exponent| {
            x.of(&a.exponents)
                .measured()
                .map_or(vec![None; 2], |m| m.per_run.values.clone())
        };
        for (r, line) in lines[1..].iter().enumerate() {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 12, "{line}");
            assert_eq!(f[..2], [r.to_string().as_str(), ["11", "12"][r]]);
            let v: f64 = f[5].parse().unwrap();
            assert!((v - 2.0).abs() < 1e-9, "{line}");
            for (k, x) in replicate_columns().into_iter().enumerate() {
                let want = per_run(x)[r].map_or(String::new(), |v| v.to_string());
                assert_eq!(f[5 + k], want, "{x:?} of run {r}");
            }
        }
        let first: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(first[2..4], ["0.5", "3"]);
        assert!((first[4].parse::<f64>().unwrap() - 1.0).abs() < 1e-9);
        let second: Vec<&str> = lines[2].split(',').collect();
        assert_eq!(second[2..5], ["", "", ""]);
    }

    #[test]
    fn a_colonys_fractal_dimension_in_the_front_column_is_marked_as_the_colonys() {
        let mut a = analysis();
        let study = study(None);
        // The front's own: no mark.
        a.exponents.df_front = a.exponents.velocity.clone();
        a.exponents.df_colony = Estimate::undefined("no colony");
        let md = table_markdown(&a, &study);
        let row = md.lines().find(|l| l.starts_with("| this study")).unwrap();
        assert!(
            cells(row)[2].starts_with("2.00 ± ") && !row.contains("colony"),
            "{row}"
        );
        #[cfg(feature = "json")]
        assert_eq!(table_json(&a, &study)["measured"]["d_f"]["of"], "front");
        // The front has none and the colony's stands in: marked in both tables.
        a.exponents.df_colony = a.exponents.df_front.clone();
        a.exponents.df_front = Estimate::undefined("window too short");
        let md = table_markdown(&a, &study);
        let row = md.lines().find(|l| l.starts_with("| this study")).unwrap();
        assert!(cells(row)[2].ends_with(" (colony)"), "{row}");
        #[cfg(feature = "json")]
        assert_eq!(table_json(&a, &study)["measured"]["d_f"]["of"], "colony");
        // Neither: a dash, no mark.
        a.exponents.df_colony = Estimate::undefined("no colony");
        let md = table_markdown(&a, &study);
        let row = md.lines().find(|l| l.starts_with("| this study")).unwrap();
        assert_eq!(cells(row)[2], "–");
        #[cfg(feature = "json")]
        assert!(
            table_json(&a, &study)["measured"]["d_f"]
                .get("of")
                .is_none()
        );
    }

    #[test]
    fn the_studys_fractal_dimension_is_the_fronts_else_the_colonys() {
        let mut e = analysis().exponents;
        e.df_front = Estimate::undefined("no front");
        e.df_colony = Estimate::undefined("no colony");
        assert_eq!(Exponent::Df.of(&e), &e.df_colony);
        e.df_front = e.velocity.clone();
        assert_eq!(Exponent::Df.of(&e), &e.df_front);
        assert_eq!(Exponent::DfFront.of(&e), &e.df_front);
        let named = e.named();
        assert_eq!(named.len(), Exponent::ALL.len());
        assert_eq!(named[2], ("alpha", &e.alpha));
        assert_eq!(PaperValues::default().get(Exponent::Lambda), None);
        assert_eq!(paper().get(Exponent::Df), Some((1.33, 0.06)));
        assert_eq!(CLASSES[0].value(Exponent::Beta), Some(1.0 / 3.0));
        assert_eq!(CLASSES[3].value(Exponent::Alpha), Some(1.5));
        assert_eq!(CLASSES[0].value(Exponent::Zeta), None);
    }
}
