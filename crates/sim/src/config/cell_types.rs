//! The `[[cell_types]]` tables: cell types beside the default one (CellSim3D's second cell type,
//! `NewCell`, and its soft cells, `stiffnessParams`), each with its own size, stiffness,
//! growth, division volume, frictions and apoptosis rates, and the rule that chooses which of
//! the initial cells take it. Their checks and what they give the crates below.

use serde::{Deserialize, Serialize};

use cellsim_forces::CellTypeParams;
use cellsim_integrator::PressureRates;

use super::validate::invalid;
use super::{Config, ConfigError};

/// The most types a configuration may list (type 0, the default, is not listed).
pub const MAX_CELL_TYPES: usize = 255;

/// Which of the initial cells take a type.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TypePlacement {
    /// Exactly `count` cells (or `fraction` of the initial cells, rounded), drawn without
    /// repetition: the cells with the smallest numbers of the counter-based stream keyed by the
    /// seed, the type's index and each cell's stable id (the same cells on any machine and any
    /// number of threads).
    #[default]
    Random,
    /// The cells whose centre lies within `radius` times the colony's radius of its centre
    /// (the colony's centre is the mean of the initial centres, its radius the largest distance
    /// of a centre from it).
    Inner,
    /// The cells whose centre's y is at most `y_below` (CellSim3D's `Yseparation` times the
    /// box's y length).
    BelowY,
}

/// One cell type beside the default (type 0, whose parameters are those of the other sections).
/// A key left out takes type 0's value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellTypeSection {
    /// A name for outputs and messages (letters, digits, `-` and `_`; unique).
    pub name: String,
    /// "random", "inner" or "below-y": which initial cells take the type.
    #[serde(default)]
    pub placement: TypePlacement,
    /// For "random": the share of the initial cells that take the type (0 to 1; the number is
    /// rounded to the nearest integer). Give `fraction` or `count`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fraction: Option<f64>,
    /// For "random": the number of initial cells that take the type.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    /// For "inner": the radius within which cells take the type, as a fraction of the colony's
    /// radius (0 to 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// For "below-y": the largest y of a centre that takes the type (length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_below: Option<f64>,
    /// σ, the type's size relative to type 0 (dimensionless, greater than 0): its cells start
    /// scaled by σ about their centres and their rest bond lengths are σ times type 0's.
    /// CellSim3D's `SizeFactor`; default 1.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub size: f64,
    /// k_B of the type's bonds (force units). CellSim3D: `StiffFactor` times `Youngs_mod`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bond_stiffness: Option<f64>,
    /// Pressure increment per step (force / area per step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_growth: Option<f64>,
    /// From this step on, the type's cells have pressure 0 every step (CellSim3D's soft cells
    /// after `phase_count`). Default: never.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_off_from_step: Option<u64>,
    /// V_div of the type (volume).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub division_volume: Option<f64>,
    /// Whether the type's cells divide (CellSim3D's `recalc_r0` stops the cells of a second
    /// stiffness from dividing). Default: true.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub divides: bool,
    /// gamma_m of the type's nodes (force time / length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium_drag: Option<f64>,
    /// gamma_ext of the type's nodes (force time / length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub membrane_friction: Option<f64>,
    /// Probability per step that a growing cell of the type starts dying, when `[apoptosis]`
    /// is on (0 to 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub apoptosis_rate: Option<f64>,
    /// Pressure a dying cell of the type loses per step (greater than 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub squeeze_rate: Option<f64>,
    /// Whether both daughters of a cell of this type are of this type (CellSim3D's
    /// `daughtSame`); otherwise the first daughter (in the mother's place) keeps the type and
    /// the second is of type 0. Default: true.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub daughters_keep_type: bool,
}

impl CellTypeSection {
    /// A type of the given name and placement with every other key left out (the placement's
    /// own key is still to be given: `fraction` or `count`, `radius`, `y_below`).
    pub fn new(name: &str, placement: TypePlacement) -> CellTypeSection {
        CellTypeSection {
            name: name.into(),
            placement,
            fraction: None,
            count: None,
            radius: None,
            y_below: None,
            size: 1.0,
            bond_stiffness: None,
            pressure_growth: None,
            pressure_off_from_step: None,
            division_volume: None,
            divides: true,
            medium_drag: None,
            membrane_friction: None,
            apoptosis_rate: None,
            squeeze_rate: None,
            daughters_keep_type: true,
        }
    }
}

fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

fn yes() -> bool {
    true
}

fn is_true(v: &bool) -> bool {
    *v
}

/// The parameters of one cell type, every key resolved (type 0's values where it leaves one
/// out): what the simulation reads per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedType {
    /// The name ("default" for type 0).
    pub name: String,
    /// The force field's parameters.
    pub forces: CellTypeParams,
    /// The pressure's rates.
    pub pressure: PressureRates,
    /// V_div, infinite for a type that does not divide.
    pub division_volume: f64,
    /// The apoptosis start rate (0 when `[apoptosis]` is off).
    pub apoptosis_rate: f64,
    /// Whether both daughters keep the type.
    pub daughters_keep_type: bool,
}

impl Config {
    /// Every cell type: type 0 from the other sections, then the `[[cell_types]]` in order.
    pub fn cell_types(&self) -> Vec<ResolvedType> {
        let forces = CellTypeParams::of(&self.force_params());
        let step = self.step_params();
        let apoptosis = |rate: Option<f64>| {
            if self.apoptosis.enabled {
                rate.unwrap_or(self.apoptosis.rate)
            } else {
                0.0
            }
        };
        let type0 = ResolvedType {
            name: "default".into(),
            forces,
            pressure: PressureRates {
                growth: step.pressure_growth,
                squeeze: step.squeeze_rate,
                zero_from_step: u64::MAX,
            },
            division_volume: self.division.volume_threshold,
            apoptosis_rate: apoptosis(None),
            daughters_keep_type: true,
        };
        let mut all = vec![type0];
        for t in &self.cell_types {
            all.push(ResolvedType {
                name: t.name.clone(),
                forces: CellTypeParams {
                    size: t.size,
                    bond_stiffness: t.bond_stiffness.unwrap_or(forces.bond_stiffness),
                    medium_drag: t.medium_drag.unwrap_or(forces.medium_drag),
                    membrane_friction: t.membrane_friction.unwrap_or(forces.membrane_friction),
                },
                pressure: PressureRates {
                    growth: t.pressure_growth.unwrap_or(step.pressure_growth),
                    squeeze: if self.apoptosis.enabled {
                        t.squeeze_rate.unwrap_or(step.squeeze_rate)
                    } else {
                        0.0
                    },
                    zero_from_step: t.pressure_off_from_step.unwrap_or(u64::MAX),
                },
                division_volume: if t.divides {
                    t.division_volume.unwrap_or(self.division.volume_threshold)
                } else {
                    f64::INFINITY
                },
                apoptosis_rate: apoptosis(t.apoptosis_rate),
                daughters_keep_type: t.daughters_keep_type,
            });
        }
        all
    }

    /// The ranges of every `[[cell_types]]` key and the rule of its placement.
    pub(super) fn validate_cell_types(&self, source_name: &str) -> Result<(), ConfigError> {
        if self.cell_types.len() > MAX_CELL_TYPES {
            return invalid(
                source_name,
                "cell_types",
                format!("{} tables", self.cell_types.len()),
                format!("at most {MAX_CELL_TYPES} cell types beside the default"),
            );
        }
        for (k, t) in self.cell_types.iter().enumerate() {
            let key = |name: &str| format!("cell_types[{k}].{name}");
            if t.name.is_empty()
                || !t
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
                || t.name == "default"
            {
                return invalid(
                    source_name,
                    &key("name"),
                    format!("{:?}", t.name),
                    "must be a name of letters, digits, '-' and '_', other than \"default\"".into(),
                );
            }
            if self.cell_types[..k].iter().any(|u| u.name == t.name) {
                return invalid(
                    source_name,
                    &key("name"),
                    format!("{:?}", t.name),
                    "must differ from every other cell type's name".into(),
                );
            }
            let check = |name: &str, v: Option<f64>, ok: fn(f64) -> bool, what: &str| match v {
                Some(v) if !(v.is_finite() && ok(v)) => {
                    invalid(source_name, &key(name), v.to_string(), what.into())
                }
                _ => Ok(()),
            };
            let positive = |v: f64| v > 0.0;
            let non_negative = |v: f64| v >= 0.0;
            let unit = |v: f64| (0.0..=1.0).contains(&v);
            let inside = |v: f64| v > 0.0 && v <= 1.0;
            check(
                "size",
                Some(t.size),
                positive,
                "must be a finite number greater than 0",
            )?;
            check(
                "bond_stiffness",
                t.bond_stiffness,
                positive,
                "must be a finite number greater than 0",
            )?;
            check(
                "pressure_growth",
                t.pressure_growth,
                non_negative,
                "must be a finite number of at least 0",
            )?;
            check(
                "division_volume",
                t.division_volume,
                positive,
                "must be a finite number greater than 0",
            )?;
            for (name, v) in [
                ("medium_drag", t.medium_drag),
                ("membrane_friction", t.membrane_friction),
            ] {
                check(
                    name,
                    v,
                    non_negative,
                    "must be a finite number of at least 0",
                )?;
            }
            check(
                "apoptosis_rate",
                t.apoptosis_rate,
                unit,
                "must be a probability per step, from 0 to 1",
            )?;
            check(
                "squeeze_rate",
                t.squeeze_rate,
                positive,
                "must be a finite number greater than 0",
            )?;
            check(
                "fraction",
                t.fraction,
                unit,
                "must be a share of the initial cells, from 0 to 1",
            )?;
            check(
                "radius",
                t.radius,
                inside,
                "must be a fraction of the colony's radius, greater than 0 and at most 1",
            )?;
            check("y_below", t.y_below, |_| true, "must be a finite number")?;
            if let Some(s) = t.pressure_off_from_step
                && s > i64::MAX as u64
            {
                return invalid(
                    source_name,
                    &key("pressure_off_from_step"),
                    s.to_string(),
                    "must be at most 9223372036854775807 (the largest TOML integer)".into(),
                );
            }
            let given = [
                ("fraction", t.fraction.is_some()),
                ("count", t.count.is_some()),
                ("radius", t.radius.is_some()),
                ("y_below", t.y_below.is_some()),
            ];
            let wanted: &[&str] = match t.placement {
                TypePlacement::Random => &["fraction", "count"],
                TypePlacement::Inner => &["radius"],
                TypePlacement::BelowY => &["y_below"],
            };
            let placement = match t.placement {
                TypePlacement::Random => "random",
                TypePlacement::Inner => "inner",
                TypePlacement::BelowY => "below-y",
            };
            if let Some((name, _)) = given
                .iter()
                .find(|(name, set)| *set && !wanted.contains(name))
            {
                return invalid(
                    source_name,
                    &key(name),
                    "set".into(),
                    format!(
                        "is not read by placement = \"{placement}\", which takes {}",
                        wanted.join(" or ")
                    ),
                );
            }
            let count = given.iter().filter(|(_, set)| *set).count();
            if count != 1 {
                return invalid(
                    source_name,
                    &key("placement"),
                    format!("\"{placement}\""),
                    format!(
                        "needs exactly one of {} (given: {count})",
                        wanted.join(" or ")
                    ),
                );
            }
        }
        Ok(())
    }
}
