//! Apoptosis in the files: CellSim3D's keys imported and exported, the checkpoint's apoptosis
//! section, and `deaths.csv`.

use cellsim_io::checkpoint::{APOPTOSIS_TAG, Checkpoint};
use cellsim_io::export::export_cellsim3d;
use cellsim_io::import::{ImportError, import_cellsim3d};
use cellsim_io::tables::write_deaths;
use cellsim_sim::config::LayoutKind;
use cellsim_sim::{ApoptosisRecord, Config, DeathEvent, Simulation};

/// A CellSim3D input with apoptosis on, `APO` replaced by the section's other keys.
const INP: &str = r#"{
    "core": {"particle_mass": 0.04, "Youngs_mod": 1000, "stiffFactor1": 1, "internal_damping": 100,
             "attraction_strength": 0.01, "attraction_range": 0.3, "repulsion_strength": 100,
             "repulsion_range": 0.2, "viscotic_damping": 1, "gamma_visc": 0.4, "division_Vol": 2.9,
             "minPressure": 50, "maxPressure": 65, "growth_rate": 0.002, "time_interval": 1e-4,
             "div_time_steps": 1000, "non_div_time_steps": 0, "trajWriteInt": 100,
             "checkSphericity": 1, "constrainAngles": 1},
    "divParams": {"useDivPlaneBasis": 1, "divPlaneBasisX": 0, "divPlaneBasisY": 0, "divPlaneBasisZ": 1},
    "boxParams": {"useRigidSimulationBox": 1, "box_len_x": 20, "box_len_y": 20, "box_len_z": 1.8,
                  "threshDist": 0.01},
    "rand_params": {"add_rands": 1, "rand_scale_factor": 0.1, "rand_seed": 3},
    "apoptosis": {"apoptosis": 1 APO}
}"#;

fn inp(apo: &str) -> String {
    INP.replace("APO", apo)
}

#[test]
fn cellsim3d_s_apoptosis_keys_are_imported_and_no_longer_unsupported() {
    let text = inp(
        r#", "popToStartApo": 100.7, "Apo_ratio": 0.000003, "squeeze_rate": 0.005, "apoptosis_Vol": 0.7"#,
    );
    let imp = import_cellsim3d(&text, "inp.json").unwrap();
    assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
    assert!(imp.missing.is_empty(), "{:?}", imp.missing);
    let a = &imp.config.apoptosis;
    assert!(a.enabled);
    // CellSim3D reads popToStartApo into an integer; its file's squeeze rate is positive and
    // negated in its code, the pressure a dying cell loses per step as cellsim has it.
    assert_eq!(a.start_population, 100);
    assert_eq!((a.rate, a.squeeze_rate, a.death_volume), (3e-6, 0.005, 0.7));
    let notes = imp.notes.join("\n");
    assert!(notes.contains("popToStartApo = 100.7"), "{notes}");
    assert!(!notes.contains("is not a key cellsim knows"), "{notes}");
    // The commented TOML reads back as the same configuration.
    let toml = cellsim_io::import::to_commented_toml(&imp, "inp.json");
    assert!(toml.contains("[apoptosis]"));
    assert_eq!(Config::from_toml(&toml, "t.toml").unwrap(), imp.config);
}

#[test]
fn a_switch_without_its_parameters_reads_them_as_0_and_the_refusal_names_the_key() {
    // CellSim3D reads a missing key as 0: a squeeze rate of 0 never kills, which cellsim refuses.
    let e = import_cellsim3d(&inp(""), "inp.json").unwrap_err();
    let ImportError::Invalid { message, .. } = &e else {
        panic!("{e:?}")
    };
    assert!(
        message.contains("`apoptosis.squeeze_rate` = 0"),
        "{message}"
    );
    assert!(message.contains("missing from the file"), "{message}");
    // A negative squeeze rate (which CellSim3D would turn into growth) is refused too.
    let e = import_cellsim3d(
        &inp(r#", "popToStartApo": 10, "Apo_ratio": 0.001, "squeeze_rate": -0.005, "apoptosis_Vol": 0.7"#),
        "inp.json",
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("apoptosis.squeeze_rate` = -0.005"),
        "{e}"
    );
    // Off: the parameters present are kept, the others keep their defaults.
    let off = INP.replace(
        r#""apoptosis": 1 APO"#,
        r#""apoptosis": 0, "Apo_ratio": 0.01"#,
    );
    let imp = import_cellsim3d(&off, "inp.json").unwrap();
    let a = &imp.config.apoptosis;
    assert!(!a.enabled);
    assert_eq!(
        (a.rate, a.squeeze_rate, a.start_population),
        (0.01, 0.005, 100)
    );
    assert!(imp.notes.join("\n").contains("apoptosis.apoptosis = 0"));
}

#[test]
fn apoptosis_is_exported_and_reads_back_unchanged() {
    let mut c = Config::default();
    c.run.steps = 40_000;
    c.apoptosis.enabled = true;
    c.apoptosis.start_population = 8;
    c.apoptosis.rate = 1e-4;
    c.apoptosis.squeeze_rate = 0.05;
    c.apoptosis.death_volume = 0.65;
    let export = export_cellsim3d(&c).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&cellsim_io::import::strip_comments(&export.json).unwrap()).unwrap();
    assert_eq!(v["apoptosis"]["apoptosis"], 1);
    assert_eq!(v["apoptosis"]["popToStartApo"], 8);
    assert_eq!(v["apoptosis"]["squeeze_rate"].as_f64(), Some(0.05));
    assert!(export.notes.iter().any(|n| n.contains("apoptosis")));
    let import = import_cellsim3d(&export.json, "exported.json").unwrap();
    assert!(import.unsupported.is_empty(), "{:?}", import.unsupported);
    assert_eq!(import.config.apoptosis, c.apoptosis);
    // Off, it is written off with its values, and reads back off with them.
    c.apoptosis.enabled = false;
    let back = import_cellsim3d(&export_cellsim3d(&c).unwrap().json, "e.json").unwrap();
    assert_eq!(back.config.apoptosis, c.apoptosis);
}

/// A few cells of which some are dying and some were removed.
fn dying_colony() -> Simulation {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = 3;
    c.layout.ny = 2;
    c.layout.spacing = 1.2;
    c.division.enabled = false;
    c.apoptosis.enabled = true;
    c.apoptosis.start_population = 0;
    c.apoptosis.rate = 0.02;
    c.apoptosis.death_volume = 10.0;
    let mut sim = Simulation::new(c);
    while sim.deaths().is_empty() || !sim.dying().contains(&true) {
        sim.step();
        assert!(sim.step_count() < 2000);
    }
    sim
}

#[test]
fn a_checkpoint_keeps_the_dying_cells_and_the_removals() {
    let sim = dying_colony();
    let ck = Checkpoint::of(&sim);
    assert!(ck.state.dying.contains(&true) && !ck.state.apoptosis.deaths.is_empty());
    let bytes = ck.encode();
    let back = Checkpoint::decode(&bytes, "c.ckpt").unwrap();
    assert_eq!(back, ck);
    let mut resumed = back.restore("c.ckpt").unwrap();
    let mut straight = Simulation::restore(&sim.state(), "memory").unwrap();
    for _ in 0..30 {
        resumed.step();
        straight.step();
    }
    assert_eq!(
        Checkpoint::of(&resumed).encode(),
        Checkpoint::of(&straight).encode()
    );
    // Without apoptosis state the section is not written: such checkpoints keep the bytes
    // they had before it existed.
    let mut plain = ck.clone();
    plain.state.dying.clear();
    plain.state.apoptosis = ApoptosisRecord::default();
    let plain_bytes = plain.encode();
    let tag = APOPTOSIS_TAG.to_le_bytes();
    assert!(bytes.windows(8).any(|w| w == tag));
    assert!(!plain_bytes.windows(8).any(|w| w == tag));
    assert_eq!(Checkpoint::decode(&plain_bytes, "p.ckpt").unwrap(), plain);
    // A damaged section is refused with what is wrong.
    let mut bad = ck.clone();
    bad.state.dying = vec![true; ck.state.cells() + 1];
    let e = Checkpoint::decode(&bad.encode(), "b.ckpt").unwrap_err();
    assert!(e.to_string().contains("dying cell"), "{e}");
}

#[test]
fn deaths_are_written_as_step_time_and_cell() {
    let sim = dying_colony();
    let mut out = Vec::new();
    write_deaths(&mut out, &sim).unwrap();
    let text = String::from_utf8(out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,t,cell"));
    let rows: Vec<DeathEvent> = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            let step: u64 = v[0].parse().unwrap();
            assert_eq!(v[1].parse::<f64>().unwrap(), step as f64 * 1e-4);
            DeathEvent {
                step,
                id: v[2].parse().unwrap(),
            }
        })
        .collect();
    assert_eq!(rows, sim.deaths());
}
