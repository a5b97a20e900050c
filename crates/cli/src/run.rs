//! `cellsim run`: grow a colony from a configuration file or the built-in scenario.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use cellsim_sim::io::{
    AtomicFile, TIMESERIES_HEADER, save_top_view, write_snapshot, write_timeseries_rows,
};
use cellsim_sim::{Config, Simulation};
use indicatif::{ProgressBar, ProgressStyle};

/// Arguments of `cellsim run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Configuration file (TOML). Without it, the built-in scenario runs: one cell grown into a
    /// colony in the 1.8-thick epithelial slab (`cellsim config` prints it).
    pub config: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, short, default_value = "cellsim-out")]
    pub out: PathBuf,
    /// Number of time steps (overrides `run.steps`).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Master seed (overrides `run.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Steps between rows of the time series (overrides `run.output_every`).
    #[arg(long)]
    pub output_every: Option<u64>,
    /// Worker threads (default: all cores). Results are identical for any value.
    #[arg(long, short = 'j')]
    pub threads: Option<usize>,
    /// Replicate number written in the `run` column of the time series.
    #[arg(long, default_value_t = 0)]
    pub run_id: u64,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Reads and validates a configuration, or returns the built-in one.
pub fn load_config(path: Option<&Path>) -> Result<Config, String> {
    match path {
        None => Ok(Config::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read the configuration file {}: {e}", p.display()))?;
            Config::from_toml(&text, &p.display().to_string()).map_err(|e| e.to_string())
        }
    }
}

fn prepare_out_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create the output directory {}: {e}", dir.display()))?;
    let probe = dir.join(".cellsim-write-test");
    std::fs::write(&probe, b"")
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            format!(
                "the output directory {} is not writable: {e}",
                dir.display()
            )
        })
}

/// Runs `cellsim run`.
pub fn run(args: &RunArgs, stop: Arc<AtomicBool>) -> Result<(), String> {
    let mut config = load_config(args.config.as_deref())?;
    if let Some(s) = args.steps {
        config.run.steps = s;
    }
    if let Some(s) = args.seed {
        config.run.seed = s;
    }
    if let Some(e) = args.output_every {
        config.run.output_every = e;
    }
    let source = args
        .config
        .as_ref()
        .map_or("the command line".to_string(), |p| p.display().to_string());
    config.validate(&source).map_err(|e| e.to_string())?;
    prepare_out_dir(&args.out)?;
    let err = |e: cellsim_sim::io::OutputError| e.to_string();
    let ioerr = |p: &Path| {
        let p = p.to_path_buf();
        move |e: std::io::Error| format!("{}: {e}", p.display())
    };

    let config_path = args.out.join("config.toml");
    let mut cf = AtomicFile::create(&config_path).map_err(err)?;
    cf.write_all(config.to_toml().as_bytes()).map_err(err)?;
    cf.finish().map_err(err)?;

    let steps = config.run.steps;
    let every = config.run.output_every;
    let mut sim = Simulation::new(config);
    let ts_path = args.out.join("timeseries.csv");
    let mut ts = AtomicFile::create(&ts_path).map_err(err)?;
    writeln!(ts.writer(), "{TIMESERIES_HEADER}").map_err(ioerr(&ts_path))?;
    write_timeseries_rows(ts.writer(), args.run_id, &sim).map_err(ioerr(&ts_path))?;

    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(steps);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps  {msg}  (ETA {eta})",
            )
            .expect("valid template"),
        );
        b
    };
    let started = Instant::now();
    let mut node_steps: u64 = 0;
    let mut last = (Instant::now(), 0u64);
    let mut interrupted = false;
    for _ in 0..steps {
        sim.step();
        node_steps += sim.dynamics.nodes.len() as u64;
        let s = sim.step_count();
        if s % every == 0 {
            write_timeseries_rows(ts.writer(), args.run_id, &sim).map_err(ioerr(&ts_path))?;
        }
        if s % 50 == 0 || s == steps {
            let now = Instant::now();
            let dt = now.duration_since(last.0).as_secs_f64();
            if dt > 0.5 || s == steps {
                let rate = (node_steps - last.1) as f64 / dt.max(1e-9);
                bar.set_message(format!(
                    "{} cells, {:.2}M node-steps/s",
                    sim.cells(),
                    rate / 1e6
                ));
                last = (now, node_steps);
            }
            bar.set_position(s);
        }
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
    }
    bar.finish_and_clear();
    if sim.step_count() % every != 0 {
        write_timeseries_rows(ts.writer(), args.run_id, &sim).map_err(ioerr(&ts_path))?;
    }
    let wall = started.elapsed().as_secs_f64();
    let ts_done = ts.finish().map_err(err)?;

    let snap_path = args.out.join("snapshot.csv");
    let mut snap = AtomicFile::create(&snap_path).map_err(err)?;
    write_snapshot(snap.writer(), &sim).map_err(ioerr(&snap_path))?;
    snap.finish().map_err(err)?;
    let png = save_top_view(&sim, &args.out.join("colony.png"), 900).map_err(err)?;

    let summary = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "seed": sim.config().run.seed,
        "steps_requested": steps,
        "steps_done": sim.step_count(),
        "time": sim.time(),
        "cells": sim.cells(),
        "divisions": sim.events().len(),
        "wall_seconds": wall,
        "node_steps_per_second": node_steps as f64 / wall.max(1e-9),
        "threads": rayon::current_num_threads(),
        "ended": if interrupted { "interrupted" } else { "completed" },
    });
    let run_path = args.out.join("run.json");
    let mut rj = AtomicFile::create(&run_path).map_err(err)?;
    rj.write_all(
        serde_json::to_string_pretty(&summary)
            .expect("json")
            .as_bytes(),
    )
    .map_err(err)?;
    rj.finish().map_err(err)?;

    let how = if interrupted {
        "interrupted at"
    } else {
        "finished"
    };
    eprintln!(
        "{how} step {} (t = {:.3}): {} cells after {} divisions, {:.1} s, {:.2}M node-steps/s on {} threads",
        sim.step_count(),
        sim.time(),
        sim.cells(),
        sim.events().len(),
        wall,
        node_steps as f64 / wall.max(1e-9) / 1e6,
        rayon::current_num_threads()
    );
    eprintln!("output in {}:", args.out.display());
    for p in [&ts_done, &snap_path, &png, &config_path, &run_path] {
        eprintln!("  {}", p.display());
    }
    Ok(())
}
