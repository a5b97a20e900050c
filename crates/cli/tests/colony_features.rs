//! The colony-wide options through the command line: a run with asymmetric division, both
//! corrections and the counting, killed and resumed, equals an uninterrupted one byte for byte
//! (`mitotic_index.csv` included), and its mitotic index equals a count from its time series.

use std::process::Stdio;

mod common;
use common::{FOUR_CELLS_DIVIDING, cellsim, kill_after_checkpoint, run_ok, same_file, temp_dir};

const ARGS: &[&str] = &[
    "--steps",
    "3000",
    "--output-every",
    "100",
    "--checkpoint-every",
    "200",
    "-q",
];

fn config() -> String {
    format!(
        "{FOUR_CELLS_DIVIDING}asymmetric = true\n\n[corrections]\nrecentre = true\n\
         remove_mean_velocity = true\n\n[counting]\nenabled = true\ninterval = 100\n"
    )
}

#[test]
fn a_killed_and_resumed_run_with_the_colony_options_equals_an_uninterrupted_one() {
    let dir = temp_dir("colony-options");
    let cfg = dir.join("options.toml");
    std::fs::write(&cfg, config()).unwrap();
    let straight = dir.join("straight");
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(ARGS)
            .arg("--out")
            .arg(&straight),
    );
    let killed = dir.join("killed");
    let mut child = cellsim()
        .arg("run")
        .arg(&cfg)
        .args(ARGS)
        .arg("--out")
        .arg(&killed)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoint(&mut child, &killed.join("checkpoints"), 1000);
    assert!(!child.wait().unwrap().success(), "killed mid-run");
    assert!(!killed.join("mitotic_index.csv").exists());
    run_ok(cellsim().arg("resume").arg(&killed).arg("-q"));
    for f in [
        "timeseries.csv",
        "snapshot.csv",
        "mitotic_index.csv",
        "config.toml",
    ] {
        same_file(&straight.join(f), &killed.join(f));
    }
    let toml = std::fs::read_to_string(straight.join("config.toml")).unwrap();
    assert!(toml.contains("asymmetric = true") && toml.contains("[counting]"));

    // The mitotic index against the time series: with bins as wide as the output interval
    // and no cell removed, a bin's divisions are the growth of the cell count over it and
    // its cells at the start the count at its first row.
    let ts = std::fs::read_to_string(straight.join("timeseries.csv")).unwrap();
    let steps: Vec<u64> = ts
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    let cells_at = |s: u64| steps.iter().filter(|&&r| r == s).count() as u64;
    let mi = std::fs::read_to_string(straight.join("mitotic_index.csv")).unwrap();
    let mut lines = mi.lines();
    assert_eq!(
        lines.next(),
        Some("bin,step_start,step_end,t_end,divisions,cells_at_start,mitotic_index")
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 30);
    let mut divided = 0;
    for (b, r) in rows.iter().enumerate() {
        let b = b as u64;
        let (start, end) = (b * 100, (b + 1) * 100);
        assert_eq!(r[0], b.to_string());
        assert_eq!(r[1], (start + 1).to_string());
        assert_eq!(r[2], end.to_string());
        assert_eq!(r[3].parse::<f64>().unwrap(), end as f64 * 1e-4);
        let (d, t) = (cells_at(end) - cells_at(start), cells_at(start));
        assert_eq!(
            (r[4].parse::<u64>().unwrap(), r[5].parse::<u64>().unwrap()),
            (d, t)
        );
        assert_eq!(r[6].parse::<f64>().unwrap(), d as f64 / t as f64);
        divided += d;
    }
    assert_eq!(divided, 4, "the four cells divided once each");
}
