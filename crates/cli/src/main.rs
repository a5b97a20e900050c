//! The `cellsim` command-line tool.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

mod analyze;
mod run;

/// Simulate growing epithelial colonies with the CellSim3D model and analyse their fronts.
#[derive(Parser, Debug)]
#[command(name = "cellsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Grow a colony (the built-in scenario without a CONFIG).
    Run(run::RunArgs),
    /// Measure the roughening of growing fronts: velocity, widths, correlations, structure
    /// factor, fractal dimensions, exponents with errors and p-values, and the nearest class.
    Analyze(Box<analyze::AnalyzeArgs>),
    /// Print a configuration (the built-in one, or CONFIG after validation) as TOML.
    Config {
        /// A configuration file to validate and print in full.
        config: Option<std::path::PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C exits at once.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\ninterrupted: stopping after this step and writing the output");
        });
    }
    let result = match &cli.command {
        Command::Run(args) => {
            if let Some(t) = args.threads {
                if let Err(e) = rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build_global()
                {
                    eprintln!("error: cannot start {t} threads: {e}");
                    return ExitCode::from(2);
                }
            }
            run::run(args, stop)
        }
        Command::Analyze(args) => analyze::run(args),
        Command::Config { config } => {
            run::load_config(config.as_deref()).map(|c| print!("{}", c.to_toml()))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}
