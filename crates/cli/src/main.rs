//! The `cellsim` command-line tool.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

mod analyze;
mod convert;
mod ensemble;
mod exit;
mod export;
mod import;
mod presets;
mod resume;
mod run;
mod study;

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
    /// Continue a run from its newest intact checkpoint (started with --checkpoint-every).
    Resume(resume::ResumeArgs),
    /// Convert between a CellSim3D binary trajectory or a checkpoint and VTP, extended XYZ, CSV
    /// or CellSim3D binary.
    Convert(convert::ConvertArgs),
    /// Turn a CellSim3D input file (inp.json) into a cellsim configuration, naming every
    /// unsupported feature it turns on.
    #[command(name = "import-cellsim3d")]
    ImportCellsim3d(import::ImportArgs),
    /// Write the CellSim3D input file (inp.json) that runs a configuration, naming every
    /// setting CellSim3D cannot express.
    #[command(name = "export-cellsim3d")]
    ExportCellsim3d(export::ExportArgs),
    /// List the named configurations (the paper's colonies, reduced variants, a demo), or print
    /// one as a configuration file with `cellsim presets show NAME`.
    Presets(presets::PresetsArgs),
    /// Run replicates of a configuration or preset with seeds derived from its master seed,
    /// skipping finished ones; combine their cell centres into one `run,t,x,y` file.
    Ensemble(Box<ensemble::EnsembleArgs>),
    /// Ensemble plus analysis: a Table-III-form table (Markdown, JSON), plots, colony pictures
    /// with the pins, and the fronts overlaid.
    Study(Box<study::StudyArgs>),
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
        // Ctrl-C, SIGTERM (what Slurm sends at the time limit) and SIGHUP all stop after the
        // current step with every output complete; a second one exits at once.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(i32::from(exit::Exit::Interrupted.code()));
            }
            eprintln!("\ninterrupted: stopping after this step and writing the output");
        });
    }
    let threads = match &cli.command {
        Command::Run(args) => args.threads,
        Command::Resume(args) => args.threads,
        _ => None,
    };
    if threads == Some(0) {
        eprintln!("error: -j/--threads 0: give at least 1 thread (or leave it out for all cores)");
        return ExitCode::from(exit::Exit::Invalid.code());
    }
    if let Some(t) = threads
        && let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
    {
        eprintln!("error: cannot start {t} threads: {e}");
        return ExitCode::from(exit::Exit::Invalid.code());
    }
    let result: Result<(), exit::Failure> = match &cli.command {
        Command::Run(args) => run::run(args, stop.clone()),
        Command::Resume(args) => resume::resume(args, stop.clone()),
        Command::Convert(args) => convert::run(args).map_err(Into::into),
        Command::ImportCellsim3d(args) => import::run(args).map_err(Into::into),
        Command::ExportCellsim3d(args) => export::run(args).map_err(Into::into),
        Command::Analyze(args) => analyze::run(args).map_err(Into::into),
        Command::Presets(args) => presets::run(args).map_err(Into::into),
        Command::Ensemble(args) => ensemble::run(args, stop.clone()).map_err(Into::into),
        Command::Study(args) => study::run(args, stop.clone()).map_err(Into::into),
        Command::Config { config } => run::load_config(config.as_deref())
            .map(|c| print!("{}", c.to_toml()))
            .map_err(Into::into),
    };
    exit::report(result, &stop)
}
