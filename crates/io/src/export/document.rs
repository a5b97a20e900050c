//! The `inp.json` written: every section and key of CellSim3D's `multigpu_y` branch, in its
//! order, with the features cellsim does not have switched off.

use serde_json::{Value, json};

use cellsim_sim::config::Config;

use super::mapping::Mapped;

/// The text of the file for `c` mapped as `m`.
pub(super) fn document(c: &Config, m: &Mapped) -> String {
    let &Mapped {
        e,
        angles,
        div_steps,
        non_div_steps,
        write_every,
        add_rands,
        sigma,
        seed,
        basis_on,
        basis,
        line,
        line_center,
        impurity,
        pins,
        capacity,
        ref domain,
    } = m;
    let (lo, hi) = (domain.lo, domain.hi);
    let (correct_com, correct_vcom) = super::extras::corrections(c);
    let (count_on, count_internal, count_radius, count_every) =
        super::extras::counting(c, write_every);
    let (rigid, pbc, rigid_axis) = (domain.rigid, domain.pbc, domain.rigid_axis);
    let (lebc, shear_rate) = (domain.lebc, domain.shear_rate);
    let v = section(vec![
        (
            "core",
            section(vec![
                ("MaxNoofC180s", json!(capacity)),
                ("MaxBuffer", json!(12000)),
                ("MaxNeighList", json!(128)),
                ("particle_mass", json!(c.mechanics.node_mass)),
                ("Youngs_mod", json!(e)),
                ("stiffFactor1", json!(c.mechanics.bond_stiffness / e)),
                ("internal_damping", json!(c.mechanics.internal_damping)),
                ("constrainAngles", json!(i32::from(angles))),
                (
                    "attraction_strength",
                    json!(c.contact.attraction_stiffness / e),
                ),
                ("attraction_range", json!(c.contact.attraction_range)),
                (
                    "repulsion_strength",
                    json!(c.contact.repulsion_stiffness / e),
                ),
                ("repulsion_range", json!(c.contact.repulsion_range)),
                ("viscotic_damping", json!(c.contact.membrane_friction)),
                ("gamma_visc", json!(c.medium.drag)),
                ("division_Vol", json!(c.division.volume_threshold)),
                (
                    "checkSphericity",
                    json!(i32::from(c.division.sphericity_tolerance.is_some())),
                ),
                ("minPressure", json!(c.growth.min_pressure)),
                ("maxPressure", json!(c.growth.max_pressure)),
                ("growth_rate", json!(c.growth.pressure_growth)),
                ("time_interval", json!(c.run.dt)),
                ("div_time_steps", json!(div_steps)),
                ("non_div_time_steps", json!(non_div_steps)),
                ("trajWriteInt", json!(write_every)),
                ("trajFileName", json!("inp.xyz")),
                ("binaryOutput", json!(1)),
                ("write_traj_file", json!(1)),
                ("write_vel_file", json!(0)),
                ("write_for_file", json!(0)),
                ("write_cm_file", json!(0)),
                ("write_vcm_file", json!(0)),
                ("write_fcm_file", json!(0)),
                ("write_cont_force", json!(0)),
                ("forces_file", json!("inp.csv")),
                ("Restart", json!(0)),
                ("correct_com", json!(correct_com)),
                ("correct_Vcom", json!(correct_vcom)),
                ("Polarity", json!(0)),
                ("doAdaptive_dt", json!(0)),
                ("dt_max", json!(c.run.dt)),
                ("dt_tol", json!(1e-8)),
                ("shear_rate", json!(shear_rate)),
                ("phase_count", json!(2_000_000_000u64)),
            ]),
        ),
        (
            "counting",
            section(vec![
                ("countcells", json!(count_on)),
                ("mit-index_file_name", json!("inp.dat")),
                ("count_only_internal_cells?", json!(count_internal)),
                ("radius_cutoff", json!(count_radius)),
                ("overwrite_mit_ind_file?", json!(1)),
                ("cell_count_int", json!(count_every)),
            ]),
        ),
        (
            "population",
            section(vec![
                ("doPopModel", json!(0)),
                ("totalFood", json!(0.0)),
                ("regular_consumption", json!(0.0)),
                ("division_consumption", json!(0.0)),
                ("death_release_food", json!(0.0)),
                ("haylimit", json!(0)),
                ("cellLifeTime", json!(0)),
                ("max_pop", json!(0)),
            ]),
        ),
        (
            "apoptosis",
            section(vec![
                ("apoptosis", json!(i32::from(c.apoptosis.enabled))),
                ("popToStartApo", json!(c.apoptosis.start_population)),
                ("Apo_ratio", json!(c.apoptosis.rate)),
                // Positive, as CellSim3D's file holds it (its code negates it).
                ("squeeze_rate", json!(c.apoptosis.squeeze_rate)),
                ("apoptosis_Vol", json!(c.apoptosis.death_volume)),
            ]),
        ),
        (
            "ECMparams",
            section(vec![
                ("ECM", json!(0)),
                ("Max_ECM_nodes", json!(1)),
                ("Div_size", json!(1.0)),
                ("Buffer_size", json!(1)),
                ("MaxNeighList", json!(1)),
                ("mass", json!(c.mechanics.node_mass)),
                ("stiffness", json!(0.0)),
                ("stiffness_min", json!(0.0)),
                ("stiffness_max", json!(0.0)),
                ("vis_damp", json!(0.0)),
                ("gamma_env", json!(0.0)),
                ("vis_ecm_cell", json!(0.0)),
                ("attraction_range_ecm", json!(0.0)),
                ("repulsion_range_ecm", json!(0.0)),
                ("attraction_strength_ecm", json!(0.0)),
                ("repulsion_strength_ecm", json!(0.0)),
                ("clamped", json!(0)),
                ("write_traj_Ecm_file", json!(0)),
            ]),
        ),
        (
            "divParams",
            section(vec![
                ("useDivPlaneBasis", json!(basis_on)),
                ("divPlaneBasisX", json!(basis[0])),
                ("divPlaneBasisY", json!(basis[1])),
                ("divPlaneBasisZ", json!(basis[2])),
                ("asymDivision", json!(super::extras::asymmetric_division(c))),
            ]),
        ),
        ("NewCell", section(super::extras::new_cell(c, e, hi[1]))),
        (
            "ColloidParams",
            section(vec![
                ("colloidal_dynamics", json!(0)),
                ("dispersity", json!(0)),
                ("dispersity_max", json!(1.0)),
                ("dispersity_min", json!(1.0)),
                ("rand_vel", json!(0)),
                ("Two_Components", json!(0)),
                ("SizeFactor", json!(1.0)),
                ("Friction", json!(0.0)),
                ("Fraction", json!(0.0)),
                ("Xratio", json!(1.0)),
                ("Yratio", json!(1.0)),
                ("Zratio", json!(1.0)),
                ("RandInitDir", json!(0)),
                ("ReadInitialConf", json!(0)),
                ("Compressor", json!(0)),
                ("Compress_Value_X", json!(0.0)),
                ("Compress_Value_Y", json!(0.0)),
                ("Compress_Value_Z", json!(0.0)),
            ]),
        ),
        (
            "boxParams",
            section(vec![
                ("useRigidSimulationBox", json!(rigid)),
                ("usePBCs", json!(pbc)),
                ("useLEbc", json!(lebc)),
                ("shear_rate", json!(shear_rate)),
                ("useRigidBoxX", json!(rigid_axis[0])),
                ("useRigidBoxY", json!(rigid_axis[1])),
                ("useRigidBoxZ", json!(rigid_axis[2])),
                ("threshDist", json!(c.domain.wall_threshold)),
                ("box_len_x", json!(hi[0])),
                ("box_len_y", json!(hi[1])),
                ("box_len_z", json!(hi[2])),
                ("BoxMin_x", json!(lo[0])),
                ("BoxMin_y", json!(lo[1])),
                ("BoxMin_z", json!(lo[2])),
                ("flatbox", json!(1)),
                ("LineCenter", json!(line_center)),
                ("rand_pos", json!(0)),
                ("line", json!(line)),
                ("plane", json!(0)),
                ("impurity", json!(impurity)),
                ("impurityNum", json!(if impurity == 1 { pins } else { 0 })),
            ]),
        ),
        (
            "rand_params",
            section(vec![
                ("add_rands", json!(add_rands)),
                ("rand_seed", json!(seed)),
                ("rand_dist", json!(0)),
                ("rand_scale_factor", json!(sigma)),
            ]),
        ),
    ]);
    pretty(&v)
}

/// A JSON object of `pairs`, in their order.
fn section(pairs: Vec<(&str, Value)>) -> Value {
    Value::Object(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

/// JSON with four-space indentation and whole numbers written without a fraction.
fn pretty(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(&tidy(v)).expect("a JSON value always prints");
    s.push('\n');
    s
}

fn tidy(v: &Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(m.iter().map(|(k, v)| (k.clone(), tidy(v))).collect()),
        Value::Number(n) => match n.as_f64() {
            Some(x) if x.fract() == 0.0 && x.abs() < 9.0e15 && n.is_f64() => json!(x as i64),
            _ => v.clone(),
        },
        other => other.clone(),
    }
}
