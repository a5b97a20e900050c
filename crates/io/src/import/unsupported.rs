//! What the import names rather than maps: the features cellsim does not simulate, the keys
//! that steer only CellSim3D's own outputs or capacities, and the keys and sections it does not
//! know.

use super::reader::{Reader, brief, truthy};

/// Every key of the parameter table cellsim knows, by section (others are reported).
const KNOWN: &[(&str, &[&str])] = &[
    (
        "core",
        &[
            "MaxNoofC180s",
            "particle_mass",
            "Youngs_mod",
            "stiffFactor1",
            "internal_damping",
            "attraction_strength",
            "attraction_range",
            "repulsion_strength",
            "repulsion_range",
            "viscotic_damping",
            "gamma_visc",
            "division_Vol",
            "minPressure",
            "maxPressure",
            "growth_rate",
            "time_interval",
            "div_time_steps",
            "non_div_time_steps",
            "trajWriteInt",
            "checkSphericity",
            "constrainAngles",
            "binaryOutput",
            "trajFileName",
            "Restart",
            "correct_com",
            "correct_Vcom",
            "write_cont_force",
            "forces_file",
            "write_traj_file",
            "write_vel_file",
            "write_for_file",
            "write_cm_file",
            "write_vcm_file",
            "write_fcm_file",
            "doAdaptive_dt",
            "dt_max",
            "dt_tol",
            "phase_count",
            "MaxNeighList",
            "MaxBuffer",
            "shear_rate",
            "Polarity",
            "random_z_offset",
            "z_offset",
            "threshDist",
        ],
    ),
    (
        "divParams",
        &[
            "useDivPlaneBasis",
            "divPlaneBasisX",
            "divPlaneBasisY",
            "divPlaneBasisZ",
            "asymDivision",
        ],
    ),
    (
        "boxParams",
        &[
            "useRigidSimulationBox",
            "usePBCs",
            "useLEbc",
            "shear_rate",
            "useRigidBoxX",
            "useRigidBoxY",
            "useRigidBoxZ",
            "box_len_x",
            "box_len_y",
            "box_len_z",
            "BoxMin_x",
            "BoxMin_y",
            "BoxMin_z",
            "threshDist",
            "flatbox",
            "rand_pos",
            "line",
            "plane",
            "LineCenter",
            "impurity",
            "impurityNum",
            "dom_len",
            "boxLength",
            "pbcAx",
        ],
    ),
    // CellSim3D's deprecated walls block only computes wall positions that no force uses.
    (
        "walls",
        &[
            "threshDist",
            "useWalls",
            "perpAxis",
            "dAxis",
            "wallLen",
            "wallWidth",
        ],
    ),
    (
        "rand_params",
        &["add_rands", "rand_scale_factor", "rand_seed", "rand_dist"],
    ),
    (
        "apoptosis",
        &[
            "apoptosis",
            "popToStartApo",
            "Apo_ratio",
            "squeeze_rate",
            "apoptosis_Vol",
        ],
    ),
    (
        "counting",
        &[
            "countcells",
            "countCells",
            "mit-index_file_name",
            "count_only_internal_cells?",
            "radius_cutoff",
            "overwrite_mit_ind_file?",
            "cell_count_int",
        ],
    ),
];

/// Sections that hold a feature cellsim does not implement, each with the switch keys that turn
/// it on in CellSim3D (the feature is on when one of them is non-zero; the section's other
/// values are its parameters and do not count).
const FEATURE_SECTIONS: &[(&str, &[&str], &str)] = &[
    ("ECMparams", &["ECM"], "extracellular matrix (ECM)"),
    ("ColloidParams", &["colloidal_dynamics"], "colloid mode"),
    ("NewCell", &["useDifferentCell"], "a second cell type"),
    (
        "stiffnessParams",
        &["useDifferentStiffnesses"],
        "soft cells with a second stiffness",
    ),
    ("population", &["doPopModel"], "the population model"),
];

/// Whether `name` is a section of the parameter table cellsim maps.
pub(super) fn is_known_section(name: &str) -> bool {
    KNOWN.iter().any(|(s, _)| *s == name)
}

/// Records the features the file turns on that cellsim does not implement, the keys without a
/// counterpart and the keys and sections cellsim does not know.
pub(super) fn features_and_notes(r: &mut Reader<'_>) {
    let feature_keys: &[(&str, &str, &str)] = &[
        (
            "core",
            "Restart",
            "restarting from Restart.xyz (use `cellsim resume DIR`)",
        ),
        ("core", "Polarity", "cell polarity (core.Polarity)"),
        (
            "core",
            "doAdaptive_dt",
            "an adaptive time step (core.doAdaptive_dt)",
        ),
    ];
    for (s, k, what) in feature_keys {
        if r.opt(s, k).is_some_and(|v| v != 0.0) {
            r.unsupported.push((*what).to_string());
        }
    }
    for (s, switches, what) in FEATURE_SECTIONS {
        let Some(v) = r.root.get(*s) else { continue };
        let on: Vec<&str> = switches
            .iter()
            .copied()
            .filter(|k| v.get(k).is_some_and(truthy))
            .collect();
        if let Some(k) = on.first() {
            r.unsupported
                .push(format!("{what} ({s}.{k} = {})", brief(&v[*k])));
        } else if switches.iter().any(|k| v.get(k).is_some()) {
            r.notes.push(format!(
                "section \"{s}\" ({what}) is present but off ({s}.{} = 0)",
                switches
                    .iter()
                    .find(|k| v.get(**k).is_some())
                    .unwrap_or(&"")
            ));
        } else {
            r.notes.push(format!(
                "section \"{s}\" ({what}) has none of its switch keys ({}); read as off, as \
                 CellSim3D reads a missing key as 0",
                switches.join(", ")
            ));
        }
    }
    if r.opt("walls", "useWalls").is_some_and(|v| v != 0.0) {
        r.notes.push(
            "walls.useWalls = 1: CellSim3D's walls block only computes wall positions that no \
             force uses (it is deprecated there); the walls of this configuration come from \
             boxParams"
                .to_string(),
        );
    }
    for k in [
        "MaxNoofC180s",
        "binaryOutput",
        "trajFileName",
        "write_cont_force",
        "forces_file",
        "write_traj_file",
        "write_vel_file",
        "write_for_file",
        "write_cm_file",
        "write_vcm_file",
        "write_fcm_file",
        "dt_max",
        "dt_tol",
        "phase_count",
        "MaxNeighList",
        "MaxBuffer",
        "random_z_offset",
        "z_offset",
    ] {
        if let Some(v) = r.get("core", k) {
            let v = brief(v);
            r.notes.push(format!(
                "core.{k} = {v} has no counterpart (cellsim sizes arrays by the data and chooses outputs with `cellsim run` options such as --traj-every)"
            ));
        }
    }
    for (name, v) in r.root {
        let known = KNOWN.iter().find(|(s, _)| s == name);
        match (known, v.as_object()) {
            (Some((_, keys)), Some(obj)) => {
                for k in obj.keys() {
                    if !keys.contains(&k.as_str()) {
                        r.notes.push(format!(
                            "{name}.{k} is not a key cellsim knows; it is ignored"
                        ));
                    }
                }
            }
            (None, _) if FEATURE_SECTIONS.iter().any(|(s, _, _)| s == name) => {}
            (None, _) => r.notes.push(format!(
                "section \"{name}\" is not known to cellsim; it is ignored"
            )),
            _ => {}
        }
    }
}
