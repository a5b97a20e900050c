//! The typed configuration of a run, read from TOML.
//!
//! Every parameter has a name, a unit and the paper's value as its default; unknown keys are
//! rejected with a suggestion, and [`Config::validate`] checks ranges and the stability of the
//! time step. `Config::default()` is the built-in scenario: one cell grown into a colony in the
//! 1.8-thick epithelial slab.
//!
//! Files: `sections.rs` (the sections and their defaults), `extras.rs` (the `[corrections]` and
//! `[counting]` sections), `choices.rs` (the keys with a few
//! named values), `forms.rs` (how the three optional keys are written), `validate.rs` (ranges, stability, layout, warnings), `suggest.rs` (the
//! parser's messages with a suggestion and the dotted key), `apoptosis.rs` (the `[apoptosis]`
//! section, its checks and warning), and here the whole [`Config`], its TOML form and the
//! parameters of the crates below.

mod apoptosis;
mod choices;
mod extras;
mod forms;
mod sections;
mod suggest;
mod validate;

pub use apoptosis::ApoptosisSection;
pub use choices::{
    Boundary, LayoutKind, NoiseKind, PinPlacement, PlaneAxis, PlaneChoice, PressureForm,
};
pub use extras::{CorrectionsSection, CountingSection};
pub use sections::{
    AxisSection, ContactSection, DisorderSection, DivisionSection, DomainSection, GrowthSection,
    LayoutSection, MechanicsSection, MediumSection, RunSection,
};
pub(crate) use validate::invalid;
pub use validate::{
    BYTES_PER_CELL, BYTES_PER_PIN, MAX_INITIAL_CELLS, MAX_PINS, MIN_SPACING_DIAMETERS,
};

use serde::{Deserialize, Serialize};

use cellsim_division::{DivisionParams, PlaneMode};
use cellsim_forces::{Axis, Domain, ForceParams, PressureModel};
use cellsim_integrator::{Noise, StepParams};

use suggest::{with_key, with_suggestion};

/// A configuration error: which key, what is wrong, what would be valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The TOML could not be parsed or a key is unknown or of the wrong type.
    #[error("{source_name}: {message}")]
    Parse {
        /// The file name (or "built-in configuration").
        source_name: String,
        /// The parser's message, with line, column and suggestion.
        message: String,
    },
    /// A value is out of its valid range.
    #[error("{source_name}: `{key}` = {value}: {expected}")]
    Invalid {
        /// The file name.
        source_name: String,
        /// Dotted key, e.g. `mechanics.bond_stiffness`.
        key: String,
        /// The offending value.
        value: String,
        /// What would be valid.
        expected: String,
    },
}

/// A whole run configuration.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Duration, time step, seed, output interval.
    pub run: RunSection,
    /// Shell mechanics.
    pub mechanics: MechanicsSection,
    /// Pressure growth.
    pub growth: GrowthSection,
    /// Cell–cell contacts.
    pub contact: ContactSection,
    /// Medium drag and noise.
    pub medium: MediumSection,
    /// Division.
    pub division: DivisionSection,
    /// Boundaries.
    pub domain: DomainSection,
    /// Initial cells.
    pub layout: LayoutSection,
    /// Pinned cells (quenched disorder).
    pub disorder: DisorderSection,
    /// Cell death and removal (off by default; not written while every key has its default).
    #[serde(skip_serializing_if = "ApoptosisSection::is_default")]
    pub apoptosis: ApoptosisSection,
    /// Centre-of-mass corrections after the divisions of a step (off by default; not written
    /// when at its defaults).
    #[serde(skip_serializing_if = "CorrectionsSection::is_default")]
    pub corrections: CorrectionsSection,
    /// Division counting and the mitotic index (off by default; not written when at its
    /// defaults).
    #[serde(skip_serializing_if = "CountingSection::is_default")]
    pub counting: CountingSection,
}

impl Config {
    /// Parses a TOML text. `source_name` names the file in error messages.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Config, ConfigError> {
        // A byte-order mark, as some editors on Windows write one.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let config: Config = toml::from_str(text).map_err(|e| ConfigError::Parse {
            source_name: source_name.to_string(),
            message: with_key(with_suggestion(e.to_string()), text, e.span()),
        })?;
        config.validate(source_name)?;
        Ok(config)
    }

    /// The configuration as TOML (every key, with its current value).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a config always serialises")
    }

    /// The keys whose values differ between `self` and `other`, sorted by dotted key, each as
    /// `(dotted key, value in self, value in other)` with the values as TOML writes them.
    pub fn differences(&self, other: &Config) -> Vec<(String, String, String)> {
        fn flatten(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        let key = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        flatten(&key, v, out);
                    }
                }
                other => out.push((prefix.to_string(), other.to_string())),
            }
        }
        let pairs = |c: &Config| {
            let mut out = Vec::new();
            if let Ok(v) = toml::Value::try_from(c) {
                flatten("", &v, &mut out);
            }
            out
        };
        let (mine, theirs) = (pairs(self), pairs(other));
        let mut keys: Vec<&String> = mine.iter().map(|(k, _)| k).collect();
        for (k, _) in &theirs {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let value = |list: &[(String, String)], k: &str| {
            list.iter()
                .find(|(key, _)| key == k)
                .map_or_else(|| "(not set)".to_string(), |(_, v)| v.clone())
        };
        keys.into_iter()
            .filter_map(|k| {
                let (a, b) = (value(&mine, k), value(&theirs, k));
                (a != b).then(|| (k.clone(), a, b))
            })
            .collect()
    }

    /// Number of initial cells, computed without building them (a grid's `nx * ny` may be far
    /// beyond what memory holds; saturating).
    pub fn initial_cell_count(&self) -> u64 {
        match self.layout.kind {
            LayoutKind::Line => self.layout.count as u64,
            LayoutKind::Grid => (self.layout.nx as u64).saturating_mul(self.layout.ny as u64),
            LayoutKind::Single => 1,
        }
    }

    /// The force-field parameters.
    pub fn force_params(&self) -> ForceParams {
        ForceParams {
            bond_stiffness: self.mechanics.bond_stiffness,
            angle_stiffness: self.mechanics.angle_stiffness,
            angle_epsilon: self.mechanics.angle_epsilon,
            angle_clamp: self.mechanics.angle_clamp,
            pressure_model: match self.growth.pressure_model {
                PressureForm::Surface => PressureModel::Surface,
                PressureForm::RadialBalanced => PressureModel::RadialBalanced,
                PressureForm::Radial => PressureModel::Radial,
            },
            pressure_factor: self.growth.pressure_factor,
            attraction_stiffness: self.contact.attraction_stiffness,
            attraction_range: self.contact.attraction_range,
            repulsion_stiffness: self.contact.repulsion_stiffness,
            repulsion_range: self.contact.repulsion_range,
            internal_damping: self.mechanics.internal_damping,
            membrane_friction: self.contact.membrane_friction,
            medium_drag: self.medium.drag,
            wall_stiffness: self.domain.wall_stiffness,
            wall_threshold: self.domain.wall_threshold,
        }
    }

    /// The domain.
    pub fn domain(&self) -> Domain {
        let axis = |a: &AxisSection| match a.boundary {
            Boundary::Wall => Axis::Wall { lo: a.lo, hi: a.hi },
            Boundary::Periodic => Axis::Periodic { lo: a.lo, hi: a.hi },
            Boundary::Open => Axis::Open,
        };
        Domain {
            axes: [
                axis(&self.domain.x),
                axis(&self.domain.y),
                axis(&self.domain.z),
            ],
        }
    }

    /// The time-step parameters.
    pub fn step_params(&self) -> StepParams {
        StepParams {
            dt: self.run.dt,
            mass: self.mechanics.node_mass,
            pressure_growth: self.growth.pressure_growth,
            pressure_max: self.growth.max_pressure,
            squeeze_rate: if self.apoptosis.enabled {
                self.apoptosis.squeeze_rate
            } else {
                0.0
            },
            noise: match self.medium.noise {
                NoiseKind::None => Noise::None,
                NoiseKind::Thermal => Noise::Thermal {
                    temperature: self.medium.temperature,
                    drag: self.medium.drag,
                },
                NoiseKind::Gaussian => Noise::Gaussian {
                    sigma: self.medium.noise_sigma,
                },
            },
            seed: self.run.seed,
        }
    }

    /// The division parameters.
    pub fn division_params(&self) -> DivisionParams {
        DivisionParams {
            volume_threshold: self.division.volume_threshold,
            sphericity_tolerance: self.division.sphericity_tolerance,
            half_gap: self.division.half_gap,
            plane: match self.division.plane {
                PlaneChoice::Isotropic => PlaneMode::Isotropic,
                PlaneChoice::Containing => PlaneMode::Containing(self.division.plane_vector),
                PlaneChoice::Epithelial => PlaneMode::Containing([0.0, 0.0, 1.0]),
            },
            asymmetric: self.division.asymmetric,
        }
    }

    /// Centres of the initial cells.
    pub fn initial_centres(&self) -> Vec<[f64; 3]> {
        let l = &self.layout;
        match l.kind {
            LayoutKind::Line => (0..l.count)
                .map(|k| {
                    let mut c = l.origin;
                    c[l.axis.index()] += k as f64 * l.spacing;
                    c
                })
                .collect(),
            LayoutKind::Grid => (0..l.ny)
                .flat_map(|j| {
                    (0..l.nx).map(move |i| {
                        [
                            l.origin[0] + i as f64 * l.spacing,
                            l.origin[1] + j as f64 * l.spacing,
                            l.origin[2],
                        ]
                    })
                })
                .collect(),
            LayoutKind::Single => vec![l.origin],
        }
    }
}
