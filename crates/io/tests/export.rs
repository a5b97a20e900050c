//! `export_cellsim3d` against its inverse, the importer: what it writes reads back as the same
//! configuration, and what it cannot write is named.

use cellsim_io::export::export_cellsim3d;
use cellsim_io::import::import_cellsim3d;
use cellsim_sim::config::{
    Boundary, Config, LayoutKind, NoiseKind, PinPlacement, PlaneAxis, PlaneChoice, PressureForm,
};
use cellsim_sim::presets;

/// The configuration CellSim3D runs from `config`'s export, as the importer reads it, with the
/// one thing the file cannot hold (the number of cells, a command-line argument) put back.
fn round_trip(config: &Config) -> (Config, cellsim_io::export::Export) {
    let export = export_cellsim3d(config).unwrap();
    let import = import_cellsim3d(&export.json, "exported.json").unwrap();
    assert!(
        import.unsupported.is_empty(),
        "the export turns on features cellsim lacks: {:?}",
        import.unsupported
    );
    assert!(
        import.missing.is_empty(),
        "missing keys: {:?}",
        import.missing
    );
    let mut back = import.config;
    back.layout.count = if back.layout.kind == LayoutKind::Line {
        export.cells
    } else {
        config.layout.count
    };
    (back, export)
}

/// What the import gives back where the file stores the same thing in another form: pins as a
/// count, and the settings of a layout or disorder the configuration does not use.
fn normalised(config: &Config) -> Config {
    let mut c = config.clone();
    if c.disorder.placement != PinPlacement::None {
        c.disorder.count = c.pin_count();
        c.disorder.density = 0.0;
    }
    c
}

fn radial() -> Config {
    let mut c = presets::find("radial-weak-reduced").unwrap().config;
    // An interval that divides the steps, as CellSim3D's trajWriteInt must.
    c.run.output_every = 1000;
    c
}

/// A line along y in a box periodic in y with walls in x and z, as CellSim3D lays it.
fn line_along_y() -> Config {
    let mut c = presets::find("linear-weak-low-reduced").unwrap().config;
    std::mem::swap(&mut c.domain.x, &mut c.domain.y);
    c.layout.axis = PlaneAxis::Y;
    c.layout.origin = [1.0, 1.25, 0.9];
    c
}

#[test]
fn a_configuration_cellsim3d_can_express_reads_back_unchanged() {
    let mut isotropic = radial();
    isotropic.division.plane = PlaneChoice::Isotropic;
    isotropic.medium.noise = NoiseKind::None;
    isotropic.medium.noise_sigma = 1e-3;
    isotropic.contact.attraction_stiffness = 2000.0;
    isotropic.run.seed = 17;
    isotropic.disorder.placement = PinPlacement::None;
    isotropic.disorder.density = 0.0;
    let mut noisy = line_along_y();
    noisy.medium.noise_sigma = 0.1;
    noisy.mechanics.bond_stiffness = 1500.0;
    noisy.medium.drag = 0.8;
    noisy.growth.pressure_growth = 0.004;
    noisy.run.steps = 5000;
    noisy.run.output_every = 250;
    for (name, c) in [
        ("radial", radial()),
        ("line along y", line_along_y()),
        ("isotropic, strong, no noise", isotropic),
        ("changed values", noisy),
    ] {
        let (back, export) = round_trip(&c);
        assert!(
            export.no_counterpart.is_empty(),
            "{name}: {:?}",
            export.no_counterpart
        );
        assert!(!export.transposed, "{name}");
        let want = normalised(&c);
        // The noise level is not stored when the noise is off.
        let mut back = back;
        if want.medium.noise == NoiseKind::None {
            back.medium.noise_sigma = want.medium.noise_sigma;
        }
        assert_eq!(back, want, "{name}:\n{}", export.json);
    }
}

#[test]
fn a_line_along_x_is_exported_transposed_and_its_shift_is_named() {
    let preset = presets::find("linear-weak-low-reduced").unwrap().config;
    let (back, export) = round_trip(&preset);
    assert!(export.transposed);
    assert_eq!(export.cells, 20);
    assert!(
        export
            .notes
            .iter()
            .any(|n| n.contains("x and y are swapped")),
        "{:?}",
        export.notes
    );
    // CellSim3D starts its line 1 from the wall; the preset's starts 1.25 from it.
    assert_eq!(
        export.no_counterpart.len(),
        1,
        "{:?}",
        export.no_counterpart
    );
    assert!(export.no_counterpart[0].contains("layout.origin"));
    assert_eq!(back.domain.x.boundary, Boundary::Wall);
    assert_eq!((back.domain.x.lo, back.domain.x.hi), (0.0, 60.0));
    assert_eq!(back.domain.y.boundary, Boundary::Periodic);
    assert_eq!((back.domain.y.lo, back.domain.y.hi), (0.0, 50.0));
    assert_eq!(back.layout.origin, [1.0, 1.25, 0.9]);
    assert_eq!(back.disorder.count, 300);
    let mut want = normalised(&preset);
    std::mem::swap(&mut want.domain.x, &mut want.domain.y);
    want.layout.axis = PlaneAxis::Y;
    want.layout.origin = [1.0, 1.25, 0.9];
    assert_eq!(back, want);
}

#[test]
fn every_setting_without_a_counterpart_is_named() {
    let mut c = radial();
    c.medium.noise = NoiseKind::Thermal;
    c.medium.temperature = 1e-3;
    c.growth.pressure_model = PressureForm::Surface;
    c.growth.pressure_factor = 2.0;
    c.mechanics.angle_epsilon = 0.0;
    c.division.half_gap = 0.2;
    c.division.sphericity_tolerance = Some(0.1);
    c.domain.wall_stiffness = 5e4;
    c.layout.scale = 0.9;
    c.run.max_cells = std::num::NonZeroUsize::new(100);
    c.disorder.placement = PinPlacement::Gradient;
    c.disorder.density_end = 0.2;
    let export = export_cellsim3d(&c).unwrap();
    for key in [
        "medium.noise",
        "growth.pressure_model",
        "growth.pressure_factor",
        "mechanics.angle_epsilon",
        "division.half_gap",
        "division.sphericity_tolerance",
        "domain.wall_stiffness",
        "layout.scale",
        "run.max_cells",
        "disorder.placement",
    ] {
        assert!(
            export.no_counterpart.iter().any(|n| n.starts_with(key)),
            "{key} is not named: {:#?}",
            export.no_counterpart
        );
    }
    assert_eq!(
        export.no_counterpart.len(),
        10,
        "{:#?}",
        export.no_counterpart
    );

    // The built-in scenario: open x and y beside the walls of the slab.
    let d = export_cellsim3d(&Config::default()).unwrap();
    assert!(
        d.no_counterpart
            .iter()
            .any(|n| n.starts_with("domain.x.boundary")),
        "{:?}",
        d.no_counterpart
    );
}

#[test]
fn every_key_cellsim3d_reads_is_written() {
    let export = export_cellsim3d(&radial()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&export.json).unwrap();
    // The sections and keys CellSim3D's multigpu_y branch reads; a missing one reads as 0.
    let keys: &[(&str, &[&str])] = &[
        (
            "core",
            &[
                "MaxNoofC180s",
                "MaxBuffer",
                "MaxNeighList",
                "particle_mass",
                "Youngs_mod",
                "stiffFactor1",
                "internal_damping",
                "constrainAngles",
                "attraction_strength",
                "attraction_range",
                "repulsion_strength",
                "repulsion_range",
                "viscotic_damping",
                "gamma_visc",
                "division_Vol",
                "checkSphericity",
                "minPressure",
                "maxPressure",
                "growth_rate",
                "time_interval",
                "div_time_steps",
                "non_div_time_steps",
                "trajWriteInt",
                "trajFileName",
                "binaryOutput",
                "write_traj_file",
                "write_vel_file",
                "write_for_file",
                "write_cm_file",
                "write_vcm_file",
                "write_fcm_file",
                "write_cont_force",
                "forces_file",
                "Restart",
                "correct_com",
                "correct_Vcom",
                "Polarity",
                "doAdaptive_dt",
                "dt_max",
                "dt_tol",
                "shear_rate",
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
        ("ECMparams", &["ECM"]),
        ("NewCell", &["useDifferentCell", "divisionV"]),
        ("ColloidParams", &["colloidal_dynamics"]),
        ("apoptosis", &["apoptosis"]),
        ("population", &["doPopModel"]),
        ("counting", &["countcells", "cell_count_int"]),
        (
            "boxParams",
            &[
                "useRigidSimulationBox",
                "usePBCs",
                "useLEbc",
                "useRigidBoxX",
                "useRigidBoxY",
                "useRigidBoxZ",
                "threshDist",
                "box_len_x",
                "box_len_y",
                "box_len_z",
                "BoxMin_x",
                "BoxMin_y",
                "BoxMin_z",
                "flatbox",
                "LineCenter",
                "rand_pos",
                "line",
                "plane",
                "impurity",
                "impurityNum",
            ],
        ),
        (
            "rand_params",
            &["add_rands", "rand_seed", "rand_dist", "rand_scale_factor"],
        ),
    ];
    for (section, names) in keys {
        for k in *names {
            assert!(
                v[section].get(k).is_some(),
                "{section}.{k} missing from\n{}",
                export.json
            );
        }
    }
    // Values CellSim3D needs to be whole numbers are written as integers.
    assert!(v["core"]["div_time_steps"].is_u64());
    assert!(v["core"]["trajWriteInt"].is_u64());
    assert!(v["boxParams"]["impurityNum"].is_u64());
    // Youngs_mod is the angle stiffness, and the stiffnesses are its factors.
    assert_eq!(v["core"]["Youngs_mod"], 1000);
    assert_eq!(v["core"]["attraction_strength"].as_f64(), Some(0.01));
    assert_eq!(v["core"]["repulsion_strength"], 100);
}

#[test]
fn output_interval_and_seed_are_brought_into_cellsim3d_s_ranges() {
    let mut c = radial();
    c.run.steps = 1000;
    c.run.output_every = 300;
    c.run.seed = 12345;
    let export = export_cellsim3d(&c).unwrap();
    let v: serde_json::Value = serde_json::from_str(&export.json).unwrap();
    assert_eq!(v["core"]["trajWriteInt"], 250);
    let seed = v["rand_params"]["rand_seed"].as_u64().unwrap();
    assert!((1..=300).contains(&seed), "{seed}");
    assert!(export.notes.iter().any(|n| n.starts_with("run.seed")));
    assert!(
        export
            .notes
            .iter()
            .any(|n| n.starts_with("run.output_every"))
    );
}
