//! Checkpoints (bit-identical continuation, corruption detection and fallback) and the import
//! of CellSim3D input files.

mod scratch;
use cellsim_io::checkpoint::{self, Checkpoint};
use cellsim_io::import::{ImportError, import_cellsim3d};
use cellsim_sim::config::{Boundary, LayoutKind, NoiseKind, PinPlacement, PlaneChoice};
use cellsim_sim::{Config, Simulation};
use scratch::Scratch;

/// The whole state of a simulation as bytes, every number by its bits (the checkpoint codec):
/// two simulations agree bit for bit exactly where these agree.
fn bits(sim: &Simulation) -> Vec<u8> {
    Checkpoint::of(sim).encode()
}

fn temp_dir(name: &str) -> Scratch {
    Scratch::new("cellsim-ckpt", name)
}

/// A cell that divides near step 6700 (pressure 50 -> 63.4 at 0.002 per step).
fn dividing_config() -> Config {
    let mut c = Config::default();
    c.run.steps = 7300;
    c
}

#[test]
fn resumed_simulation_is_bit_identical_across_a_division() {
    let mut straight = Simulation::new(dividing_config());
    for _ in 0..7300 {
        straight.step();
    }
    assert!(
        straight.cells() >= 2,
        "the test needs a division before the end"
    );

    let mut first = Simulation::new(dividing_config());
    for _ in 0..7000 {
        first.step();
    }
    assert!(
        first.cells() >= 2,
        "the checkpoint must come after a division"
    );
    let bytes = Checkpoint::of(&first).encode();
    drop(first);
    let ck = Checkpoint::decode(&bytes, "memory").unwrap();
    let mut resumed = ck.restore("memory").unwrap();
    assert_eq!(resumed.step_count(), 7000);
    for _ in 0..300 {
        resumed.step();
    }
    assert_eq!(bits(&resumed), bits(&straight));
    assert_eq!(resumed.ids(), straight.ids());
    assert_eq!(resumed.parents(), straight.parents());
    assert_eq!(resumed.events(), straight.events());
    assert_eq!(resumed.next_id(), straight.next_id());
}

#[test]
fn corrupted_or_truncated_checkpoint_is_detected_and_the_previous_one_used() {
    let dir = temp_dir("fallback");
    let mut sim = Simulation::new(Config::default());
    let mut saved = Vec::new();
    for _ in 0..3 {
        for _ in 0..10 {
            sim.step();
        }
        let mut ck = Checkpoint::of(&sim);
        ck.set_meta("note", "x");
        saved.push(checkpoint::save(&dir, &ck, 2).unwrap());
    }
    // Only the newest two are kept.
    let list = checkpoint::list(&dir).unwrap();
    assert_eq!(list.iter().map(|l| l.0).collect::<Vec<_>>(), [30, 20]);
    let (ck, path, msgs) = checkpoint::load_latest(&dir).unwrap();
    assert_eq!((ck.state.step, msgs.len()), (30, 0));
    assert_eq!(path, saved[2]);
    assert_eq!(ck.meta("note"), Some("x"));

    // One flipped bit in the newest.
    let mut b = std::fs::read(&saved[2]).unwrap();
    let mid = b.len() / 2;
    b[mid] ^= 0x10;
    std::fs::write(&saved[2], &b).unwrap();
    let (ck, _, msgs) = checkpoint::load_latest(&dir).unwrap();
    assert_eq!(ck.state.step, 20);
    assert_eq!(msgs.len(), 1);
    assert!(
        msgs[0].contains("checksum") && msgs[0].contains("using the previous checkpoint"),
        "{}",
        msgs[0]
    );

    // Truncated instead.
    std::fs::write(&saved[2], &b[..mid]).unwrap();
    let (ck, _, msgs) = checkpoint::load_latest(&dir).unwrap();
    assert_eq!(ck.state.step, 20);
    assert!(msgs[0].contains("truncated"), "{}", msgs[0]);

    // Both bad: a clear error listing why.
    std::fs::write(&saved[1], b"CELLSIM-CKPT-v1\n").unwrap();
    let e = checkpoint::load_latest(&dir).unwrap_err().to_string();
    assert!(e.starts_with("no usable checkpoint in"), "{e}");
    assert!(e.contains("truncated"), "{e}");
    let e = Checkpoint::decode(b"hello", "x.ckpt")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "x.ckpt: not a cellsim checkpoint (wrong magic bytes)");
}

const INP: &str = r#"
// A CellSim3D input with comments.
{
    "core": {
        "MaxNoofC180s": 10000,
        "particle_mass": 0.04,   // node mass
        "Youngs_mod": 1000,
        "stiffFactor1": 1.0,
        "internal_damping": 100,
        /* contacts: k_A = 0.01 * E = 10 (weak) */
        "attraction_strength": 0.01,
        "attraction_range": 0.3,
        "repulsion_strength": 100,
        "repulsion_range": 0.2,
        "viscotic_damping": 1,
        "gamma_visc": 0.4,
        "division_Vol": 2.9,
        "minPressure": 50,
        "maxPressure": 65,
        "growth_rate": 0.002,
        "time_interval": 1e-4,
        "div_time_steps": 50000,
        "non_div_time_steps": 0,
        "trajWriteInt": 1000,
        "checkSphericity": 1,
        "constrainAngles": 1,
        "trajFileName": "inp.xyz // not a comment",
        "correct_com": 1
    },
    "divParams": {"useDivPlaneBasis": 1, "divPlaneBasisX": 0, "divPlaneBasisY": 0, "divPlaneBasisZ": 1},
    "boxParams": {"useRigidSimulationBox": 0, "usePBCs": 1, "useRigidBoxZ": 1, "useLEbc": 0,
                  "box_len_x": 600, "box_len_y": 1000, "box_len_z": 1.8, "threshDist": 0.01,
                  "impurity": 1, "impurityNum": 300, "line": 1},
    "rand_params": {"add_rands": 1, "rand_scale_factor": 0.001, "rand_seed": 17},
    "ECMparams": {"ECM": 1, "Max_ECM_nodes": 10000},
    "apoptosis": {"apoptosis": 0},
    "ColloidParams": {"colloidal_dynamics": 1},
    "mystery": {"x": 1}
}
"#;

#[test]
fn cellsim3d_input_maps_every_supported_key_and_names_unsupported_features() {
    let imp = import_cellsim3d(INP, "inp.json").unwrap();
    let c = &imp.config;
    assert_eq!(c.mechanics.node_mass, 0.04);
    assert_eq!(c.mechanics.bond_stiffness, 1000.0);
    assert_eq!(c.contact.attraction_stiffness, 10.0);
    assert_eq!(c.contact.repulsion_stiffness, 1e5);
    assert_eq!(c.division.half_gap, 0.1);
    assert_eq!(c.medium.drag, 0.4);
    assert_eq!(c.run.steps, 50_000);
    assert_eq!(c.run.output_every, 1000);
    assert_eq!(c.run.seed, 17);
    assert_eq!(c.division.plane, PlaneChoice::Epithelial);
    assert_eq!(c.domain.x.boundary, Boundary::Periodic);
    assert_eq!((c.domain.x.lo, c.domain.x.hi), (0.0, 600.0));
    assert_eq!(c.domain.z.boundary, Boundary::Wall);
    assert_eq!(c.domain.z.hi, 1.8);
    assert_eq!(c.domain.wall_stiffness, 1e5);
    assert_eq!(c.layout.kind, LayoutKind::Line);
    // CellSim3D's line starts 1 from the lower x bound (its BoxMin is 0 with periodic axes),
    // 1.25 from the lower y bound, at half the box's z length.
    assert_eq!(c.layout.origin, [1.0, 1.25, 0.9]);
    // multigpu_y's angle constant is Youngs_mod.
    assert_eq!(c.mechanics.angle_stiffness, 1000.0);
    assert_eq!(c.medium.noise, NoiseKind::Gaussian);
    let all = imp.unsupported.join("\n");
    assert_eq!(
        (c.disorder.placement, c.disorder.count),
        (PinPlacement::Uniform, 300)
    );
    // core.correct_com is mapped, no longer unsupported.
    assert!(c.corrections.recentre && !c.corrections.remove_mean_velocity);
    for feature in ["ECM", "colloid"] {
        assert!(all.contains(feature), "{feature} not named in:\n{all}");
    }
    assert!(
        !all.contains("apoptosis"),
        "apoptosis is off in the file:\n{all}"
    );
    let notes = imp.notes.join("\n");
    assert!(notes.contains("\"mystery\""), "{notes}");
    assert!(notes.contains("apoptosis"), "{notes}");
    assert!(imp.missing.is_empty(), "{:?}", imp.missing);
    // The commented TOML is a valid configuration.
    let toml = cellsim_io::import::to_commented_toml(&imp, "inp.json");
    assert!(toml.contains("NOT SUPPORTED"));
    assert_eq!(&Config::from_toml(&toml, "imported.toml").unwrap(), c);
}

#[test]
fn features_are_judged_by_their_switch_keys_not_by_their_parameters() {
    // Sections as CellSim3D ships them: switched off, with non-zero parameters; the deprecated
    // walls block switched on (it computes positions no force uses).
    let text = INP
        .replace(
            r#""ECMparams": {"ECM": 1, "Max_ECM_nodes": 10000},"#,
            r#""ECMparams": {"ECM": 0, "Max_ECM_nodes": 10000},
    "population": {"doPopModel": 0, "totalFood": 5000.0, "cellLifeTime": 20000},
    "counting": {"countCells": 0, "cell_count_int": 1000, "radius_cutoff": 0.6},
    "NewCell": {"useDifferentCell": 0, "SizeFactor": 1.2},
    "stiffnessParams": {"useDifferentStiffnesses": 0, "softStiffFactor": 0.5},
    "walls": {"useWalls": 1, "perpAxis": "z", "dAxis": 1.1, "wallLen": 10.0, "wallWidth": 10.0, "threshDist": 0.01},"#,
        )
        .replace(r#""apoptosis": {"apoptosis": 0},"#, r#""apoptosis": {"apoptosis": 0, "popToStartApo": 2000},"#)
        .replace(r#""ColloidParams": {"colloidal_dynamics": 1},"#, r#""ColloidParams": {"colloidal_dynamics": 0, "dt_visc": 1},"#)
        .replace(r#""correct_com": 1"#, r#""correct_com": 0"#);
    let imp = import_cellsim3d(&text, "inp.json").unwrap();
    assert!(
        imp.unsupported.is_empty(),
        "every switch is off, so --strict must accept it: {:?}",
        imp.unsupported
    );
    let notes = imp.notes.join("\n");
    for off in [
        "ECMparams.ECM = 0",
        "population.doPopModel = 0",
        "counting.countCells = 0", // the older spelling of the switch
        "NewCell.useDifferentCell = 0",
        "stiffnessParams.useDifferentStiffnesses = 0",
        "apoptosis.apoptosis = 0",
        "ColloidParams.colloidal_dynamics = 0",
    ] {
        assert!(notes.contains(off), "{off} not noted in:\n{notes}");
    }
    assert!(notes.contains("walls.useWalls = 1"), "{notes}");
    assert!(!notes.contains("walls.useWalls is not a key"), "{notes}");
    // One switch on: that feature, named by its switch.
    let on = text.replace(r#""ECMparams": {"ECM": 0"#, r#""ECMparams": {"ECM": 1"#);
    let imp = import_cellsim3d(&on, "inp.json").unwrap();
    assert_eq!(
        imp.unsupported,
        ["extracellular matrix (ECM) (ECMparams.ECM = 1)"]
    );
}

#[test]
fn cellsim3d_input_errors_name_the_file_the_line_or_the_key() {
    let e = import_cellsim3d(
        "{\n  \"core\": {\n    \"particle_mass\": 0.04,,\n  }\n}",
        "inp.json",
    )
    .unwrap_err();
    assert!(matches!(e, ImportError::Syntax { line: 3, .. }), "{e:?}");
    assert!(e.to_string().starts_with("inp.json:3:"), "{e}");
    let e = import_cellsim3d("{\"core\": {\"particle_mass\": \"heavy\"}}", "inp.json").unwrap_err();
    assert_eq!(
        e.to_string(),
        "inp.json: `core.particle_mass` = \"heavy\": expected a number"
    );
    let e = import_cellsim3d("/* never closed\n{}", "inp.json").unwrap_err();
    assert!(e.to_string().contains("unterminated /* comment"), "{e}");
    // Missing keys read as 0, as CellSim3D does, and the message says so.
    let e = import_cellsim3d(&INP.replace("\"particle_mass\": 0.04,", ""), "inp.json").unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("mechanics.node_mass")
            && m.contains("core.particle_mass")
            && m.contains("missing"),
        "{m}"
    );
    let e = import_cellsim3d("[1, 2]", "inp.json").unwrap_err();
    assert!(e.to_string().contains("expected an object"), "{e}");
}

#[test]
fn resumed_simulation_with_pins_is_bit_identical_and_frames_carry_the_pins() {
    let mut c = Config::default();
    c.domain.x.boundary = Boundary::Wall;
    c.domain.x.lo = -6.0;
    c.domain.x.hi = 6.0;
    c.domain.y.boundary = Boundary::Wall;
    c.domain.y.lo = -6.0;
    c.domain.y.hi = 6.0;
    c.disorder.placement = PinPlacement::Uniform;
    c.disorder.count = 5;
    let mut straight = Simulation::new(c.clone());
    let pins = straight.pins().map_or(0, |p| p.len());
    assert_eq!(pins, 5);
    for _ in 0..200 {
        straight.step();
    }
    let mut first = Simulation::new(c);
    for _ in 0..120 {
        first.step();
    }
    let ck = Checkpoint::decode(&Checkpoint::of(&first).encode(), "memory").unwrap();
    let mut resumed = ck.restore("memory").unwrap();
    for _ in 0..80 {
        resumed.step();
    }
    assert_eq!(bits(&resumed), bits(&straight));
    let frame = cellsim_sim::frame::Frame::of(&resumed);
    assert_eq!(frame.pins.len(), 5);
    assert_eq!(&frame.pins[..], straight.pins().unwrap().centres());
}

#[test]
fn checkpoint_with_many_divisions_and_no_bookkeeping_round_trips() {
    // The events are the largest variable part after the state: a colony that divided hundreds
    // of times must decode however little follows them.
    let mut ck = Checkpoint::of(&Simulation::new(Config::default()));
    ck.state.events = (0..300u64)
        .map(|k| cellsim_sim::DivisionEvent {
            step: 1000 + k,
            mother: k,
            daughters: [2 * k + 1, 2 * k + 2],
            normal: [0.6, -0.8, k as f64 * 1e-3],
        })
        .collect();
    assert!(ck.meta.is_empty());
    let back = Checkpoint::decode(&ck.encode(), "memory").unwrap();
    assert_eq!(back, ck);
    ck.set_meta("note", "x");
    assert_eq!(Checkpoint::decode(&ck.encode(), "memory").unwrap(), ck);
}
