//! The `cellsim` command-line tool.

use std::io::Write;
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
mod out_dir;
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

/// Write failures past the file-size limit (`ulimit -f`) come back as errors (EFBIG) that name
/// the file, instead of SIGXFSZ ending the process with no word and `run.json` saying
/// "running": the signal is blocked in every thread (they inherit the mask from this one, so
/// this runs before any thread starts), which the kernel treats as ignoring it.
fn block_file_size_signal() {
    #[cfg(unix)]
    {
        use nix::sys::signal::{SigSet, Signal};
        let mut set = SigSet::empty();
        set.add(Signal::SIGXFSZ);
        let _ = set.thread_block();
    }
}

fn main() -> ExitCode {
    block_file_size_signal();
    let cli = Cli::parse();
    if std::env::var_os(cellsim_sim::BASELINE_ENV).is_some() {
        cellsim_sim::set_kernels(cellsim_sim::Kernels::Baseline); // the same bits, slower
    }
    let stop = Arc::new(AtomicBool::new(false));
    // Commands that step a simulation stop after the current step with every output written;
    // the others stop at the next point where nothing is half done, writing nothing more.
    let steps = matches!(
        cli.command,
        Command::Run(_) | Command::Resume(_) | Command::Ensemble(_) | Command::Study(_)
    );
    {
        let stop = stop.clone();
        // Ctrl-C, SIGTERM (what Slurm sends at the time limit) and SIGHUP; a second one exits
        // at once.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(i32::from(exit::Exit::Interrupted.code()));
            }
            let what = if steps {
                "stopping after this step and writing the output"
            } else {
                "stopping"
            };
            let _ = writeln!(std::io::stderr(), "\ninterrupted: {what}");
        });
    }
    let threads = match &cli.command {
        Command::Run(args) => args.threads,
        Command::Resume(args) => args.threads,
        _ => None,
    };
    if let Some(t) = threads
        && let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
    {
        let failure = exit::Failure::failed(format!("cannot start {t} threads: {e}"));
        return exit::report(Err(failure), &stop);
    }
    let result: Result<(), exit::Failure> = match &cli.command {
        Command::Run(args) => run::run(args, stop.clone()),
        Command::Resume(args) => resume::resume(args, stop.clone()),
        Command::Convert(args) => convert::run(args, &stop),
        Command::ImportCellsim3d(args) => import::run(args),
        Command::ExportCellsim3d(args) => export::run(args).map_err(Into::into),
        Command::Analyze(args) => analyze::run(args, &stop),
        Command::Presets(args) => presets::run(args),
        Command::Ensemble(args) => ensemble::run(args, stop.clone()),
        Command::Study(args) => study::run(args, stop.clone()),
        Command::Config { config } => config
            .as_deref()
            .map_or(
                Ok(cellsim_sim::Config::default()),
                cellsim_io::build::read_config,
            )
            .map_err(exit::Failure::from)
            .and_then(|c| exit::print_out(&c.to_toml())),
    };
    exit::report(result, &stop)
}
