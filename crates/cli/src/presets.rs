//! `cellsim presets`: list the named configurations, or print one as an editable config file.

use cellsim_sim::presets;

use crate::exit::{Failure, print_out};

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
pub fn run(args: &PresetsArgs) -> Result<(), Failure> {
    let mut text = String::new();
    match &args.action {
        None => {
            text.push_str(&format!(
                "{:<28} {:<8} {:<52} cost\n",
                "name", "geometry", "size"
            ));
            for p in presets::all() {
                text.push_str(&format!(
                    "{:<28} {:<8} {:<52} {}\n    {}\n",
                    p.name,
                    p.geometry.name(),
                    p.size(),
                    p.cost(),
                    p.reproduces
                ));
            }
            text.push_str(&format!(
                "\ncosts: estimated from the paper's front velocity at {:.1e} node-steps per core-second; `cellsim presets show NAME` prints one\n",
                presets::NODE_STEPS_PER_CORE_SECOND
            ));
        }
        Some(PresetsAction::Show { name }) => {
            let p = presets::find(name).ok_or_else(|| {
                format!(
                    "unknown preset '{name}'; valid presets: {}",
                    presets::names().join(", ")
                )
            })?;
            text.push_str(&format!("# preset {}: {}\n", p.name, p.reproduces));
            text.push_str(&format!("# size: {}; cost: {}\n", p.size(), p.cost()));
            text.push_str(&p.config.to_toml());
        }
    }
    print_out(&text)
}
