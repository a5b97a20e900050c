//! `cellsim presets`: list the named configurations, or print one as an editable config file.

use cellsim_sim::presets;

/// Arguments of `cellsim presets`.
#[derive(clap::Args, Debug)]
pub struct PresetsArgs {
    #[command(subcommand)]
    pub action: Option<PresetsAction>,
}

/// What to do with the presets.
#[derive(clap::Subcommand, Debug)]
pub enum PresetsAction {
    /// Print a preset as a configuration file (TOML) to edit and pass to `cellsim run`,
    /// `cellsim ensemble` or `cellsim study`.
    Show {
        /// Preset name.
        name: String,
    },
}

/// Runs `cellsim presets`.
pub fn run(args: &PresetsArgs) -> Result<(), String> {
    match &args.action {
        None => {
            println!("{:<28} {:<8} {:<52} cost", "name", "geometry", "size");
            for p in presets::all() {
                println!(
                    "{:<28} {:<8} {:<52} {}\n    {}",
                    p.name,
                    p.geometry.name(),
                    p.size(),
                    p.cost(),
                    p.reproduces
                );
            }
            println!(
                "\ncosts: estimated from the paper's front velocity at {:.1e} node-steps per core-second; `cellsim presets show NAME` prints one",
                presets::NODE_STEPS_PER_CORE_SECOND
            );
            Ok(())
        }
        Some(PresetsAction::Show { name }) => {
            let p = presets::find(name).ok_or_else(|| {
                format!(
                    "unknown preset '{name}'; valid presets: {}",
                    presets::names().join(", ")
                )
            })?;
            println!("# preset {}: {}", p.name, p.reproduces);
            println!("# size: {}; cost: {}", p.size(), p.cost());
            print!("{}", p.config.to_toml());
            Ok(())
        }
    }
}
