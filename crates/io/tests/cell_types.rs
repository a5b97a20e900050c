//! Cell types in the formats: CellSim3D's `NewCell` and `stiffnessParams` imported to
//! `[[cell_types]]` (passing `--strict`) and exported back, the population model named as
//! unused, the types in a checkpoint, and the type column, VTP array and XYZ property of a run.

use cellsim_io::checkpoint::Checkpoint;
use cellsim_io::export::export_cellsim3d;
use cellsim_io::import::import_cellsim3d;
use cellsim_io::output::{timeseries_header, write_snapshot, write_timeseries_rows};
use cellsim_io::vtk::{VtpOptions, write_vtp};
use cellsim_io::xyz::{XyzContent, write_xyz_frame};
use cellsim_sim::config::{CellTypeSection, Config, LayoutKind, TypePlacement};
use cellsim_sim::frame::Frame;
use cellsim_sim::{Simulation, presets};

fn radial() -> Config {
    let mut c = presets::find("radial-weak-reduced").unwrap().config;
    c.run.output_every = 1000;
    c
}

/// The inp.json of `c` with `edit` applied to its JSON.
fn edited(c: &Config, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value =
        serde_json::from_str(&export_cellsim3d(c).unwrap().json).unwrap();
    edit(&mut v);
    v.to_string()
}

/// `core.Youngs_mod` of an inp.json.
fn youngs_modulus(text: &str) -> f64 {
    serde_json::from_str::<serde_json::Value>(text).unwrap()["core"]["Youngs_mod"]
        .as_f64()
        .unwrap()
}

fn soft(fraction: f64) -> CellTypeSection {
    CellTypeSection {
        fraction: Some(fraction),
        size: 0.75,
        bond_stiffness: Some(700.0),
        pressure_growth: Some(0.005),
        division_volume: Some(2.0),
        medium_drag: Some(0.01),
        membrane_friction: Some(0.01),
        ..CellTypeSection::new("soft", TypePlacement::Random)
    }
}

#[test]
fn a_second_cell_type_is_imported_as_cellsim3d_runs_it_and_passes_strict() {
    let c = radial();
    // The shipped NewCell section, switched on, with a fraction of 0.5.
    let text = edited(&c, |v| {
        let n = &mut v["NewCell"];
        n["useDifferentCell"] = 1.into();
        n["SizeFactor"] = 0.75.into();
        n["StiffFactor"] = 0.7.into();
        n["GrowthRate"] = 0.005.into();
        n["divisionV"] = 2.0.into();
        n.as_object_mut().unwrap().remove("gamma");
        n["gammaV"] = 0.01.into();
        n["VisDamping"] = 0.01.into();
        n["fractionOfCells"] = 0.5.into();
    });
    let imp = import_cellsim3d(&text, "inp.json").unwrap();
    assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
    let t = &imp.config.cell_types[0];
    let e = youngs_modulus(&text);
    assert_eq!(t.size, 0.75);
    assert!((t.bond_stiffness.unwrap() - 0.7 * e).abs() < 1e-9 * e);
    assert_eq!(t.pressure_growth, Some(0.005));
    assert_eq!(t.division_volume, Some(2.0));
    assert_eq!(t.membrane_friction, Some(0.01));
    // CellSim3D reads `gamma`, not the file's `gammaV`: no drag for the type, and a note.
    assert_eq!(t.medium_drag, Some(0.0));
    assert!(
        imp.notes.iter().any(|n| n.contains("gammaV")),
        "{:?}",
        imp.notes
    );
    assert_eq!(
        (t.placement, t.fraction),
        (TypePlacement::Random, Some(0.5))
    );
    // closenessToCenter and Yseparation choose the other placements.
    let inner = edited(&c, |v| {
        v["NewCell"]["useDifferentCell"] = 1.into();
        v["NewCell"]["closenessToCenter"] = 0.4.into();
    });
    let t = &import_cellsim3d(&inner, "inp.json")
        .unwrap()
        .config
        .cell_types[0];
    assert_eq!((t.placement, t.radius), (TypePlacement::Inner, Some(0.4)));
    let below = edited(&c, |v| {
        v["NewCell"]["useDifferentCell"] = 1.into();
        v["NewCell"]["Yseparation"] = 0.5.into();
    });
    let imp = import_cellsim3d(&below, "inp.json").unwrap();
    let t = &imp.config.cell_types[0];
    let box_y: f64 =
        serde_json::from_str::<serde_json::Value>(&below).unwrap()["boxParams"]["box_len_y"]
            .as_f64()
            .unwrap();
    assert_eq!(
        (t.placement, t.y_below),
        (TypePlacement::BelowY, Some(0.5 * box_y))
    );
    // The late conversion is named as not simulated.
    let late = edited(&c, |v| {
        v["NewCell"]["useDifferentCell"] = 1.into();
        v["NewCell"]["duringGrowth"] = 0.into();
    });
    let imp = import_cellsim3d(&late, "inp.json").unwrap();
    assert_eq!(imp.unsupported.len(), 1, "{:?}", imp.unsupported);
    // Off: no type.
    let imp = import_cellsim3d(&export_cellsim3d(&c).unwrap().json, "inp.json").unwrap();
    assert!(imp.config.cell_types.is_empty());
}

#[test]
fn a_cell_type_is_exported_as_new_cell_and_read_back() {
    let mut c = radial();
    c.cell_types.push(soft(0.5));
    let export = export_cellsim3d(&c).unwrap();
    assert!(
        export.no_counterpart.is_empty(),
        "{:?}",
        export.no_counterpart
    );
    let v: serde_json::Value = serde_json::from_str(&export.json).unwrap();
    assert_eq!(v["NewCell"]["useDifferentCell"], 1);
    assert_eq!(v["NewCell"]["gamma"], 0.01);
    let imp = import_cellsim3d(&export.json, "inp.json").unwrap();
    assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
    let back = &imp.config.cell_types[0];
    let t = &c.cell_types[0];
    assert_eq!(back.size, t.size);
    assert!((back.bond_stiffness.unwrap() - 700.0).abs() < 1e-9);
    assert_eq!(back.pressure_growth, t.pressure_growth);
    assert_eq!(back.division_volume, t.division_volume);
    assert_eq!(back.medium_drag, t.medium_drag);
    assert_eq!(back.membrane_friction, t.membrane_friction);
    assert_eq!(back.fraction, t.fraction);
    // What CellSim3D cannot hold is named.
    c.cell_types.push(CellTypeSection {
        name: "third".into(),
        ..soft(0.2)
    });
    c.cell_types[0].pressure_off_from_step = Some(100);
    let export = export_cellsim3d(&c).unwrap();
    assert_eq!(
        export.no_counterpart.len(),
        2,
        "{:?}",
        export.no_counterpart
    );
}

#[test]
fn soft_cells_and_the_population_model_are_imported_and_pass_strict() {
    let c = radial();
    let text = edited(&c, |v| {
        v["core"]["phase_count"] = 5000.into();
        v["stiffnessParams"] = serde_json::json!({
            "useDifferentStiffnesses": 1,
            "softStiffFactor": 0.8,
            "numberOfSofterCells": 0,
            "fractionOfSofterCells": 0.3,
            "duringGrowth": 1,
            "daughtSameStiffness": 1,
            "closenessToCenter": 0,
            "startAtPop": 2000,
            "chooseRandomCellIndices": 0,
            "recalc_r0": 1
        });
        v["population"]["doPopModel"] = 1.into();
    });
    let imp = import_cellsim3d(&text, "inp.json").unwrap();
    assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
    let t = &imp.config.cell_types[0];
    assert_eq!(t.name, "soft");
    let e = youngs_modulus(&text);
    assert!((t.bond_stiffness.unwrap() - 0.8 * e).abs() < 1e-9 * e);
    assert_eq!(t.fraction, Some(0.3));
    assert!(!t.divides);
    assert_eq!(t.pressure_off_from_step, Some(5000));
    assert_eq!(
        (t.size, t.pressure_growth, t.medium_drag),
        (1.0, None, None)
    );
    let notes = imp.notes.join("\n");
    assert!(notes.contains("doPopModel = 1"), "{notes}");
    assert!(notes.contains("multigpu_y ignores"), "{notes}");
    // The imported configuration runs.
    let mut imported = imp.config.clone();
    imported.run.steps = 2;
    let mut sim = Simulation::new(imported);
    sim.step();
}

/// A small dividing grid of two types.
fn typed_grid() -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = 3;
    c.layout.ny = 2;
    c.layout.spacing = 2.0;
    c.layout.scale = 1.56;
    c.cell_types.push(soft(0.5));
    c
}

#[test]
fn the_types_travel_in_a_checkpoint_and_appear_in_every_output() {
    let mut sim = Simulation::new(typed_grid());
    for _ in 0..20 {
        sim.step();
    }
    assert!(sim.kinds().contains(&1) && sim.kinds().contains(&0));
    // Checkpoint: encoded and decoded, the same state, types included.
    let ck = Checkpoint {
        state: sim.state(),
        meta: Vec::new(),
    };
    let back = Checkpoint::decode(&ck.encode(), "c.ckpt").unwrap();
    assert_eq!(back, ck);
    assert_eq!(back.state.nodes.kinds, sim.kinds());
    // A state whose types section is cut is refused.
    let mut short = ck.clone();
    short.state.nodes.kinds.pop();
    assert!(Checkpoint::decode(&short.encode(), "c.ckpt").is_err());
    // The time series and the snapshot: a type column with the types' names.
    assert!(timeseries_header(&sim).ends_with(",pressure,type"));
    let mut ts = Vec::new();
    write_timeseries_rows(&mut ts, 0, &sim).unwrap();
    let ts = String::from_utf8(ts).unwrap();
    let names: Vec<&str> = ts.lines().map(|l| l.rsplit(',').next().unwrap()).collect();
    assert_eq!(names.len(), sim.cells());
    for (c, name) in names.iter().enumerate() {
        assert_eq!(*name, ["default", "soft"][usize::from(sim.kinds()[c])]);
    }
    let mut snap = Vec::new();
    write_snapshot(&mut snap, &sim).unwrap();
    let snap = String::from_utf8(snap).unwrap();
    assert!(snap.lines().next().unwrap().ends_with(",type"));
    assert_eq!(
        snap.lines().filter(|l| l.ends_with(",soft")).count() % 180,
        0
    );
    // VTP: a type array; XYZ: a type property.
    let frame = Frame::of(&sim);
    let mut vtp = Vec::new();
    write_vtp(&mut vtp, &frame, sim.mesh(), &VtpOptions::default()).unwrap();
    assert!(String::from_utf8_lossy(&vtp).contains("Name=\"type\""));
    let mut xyz = Vec::new();
    write_xyz_frame(&mut xyz, &frame, sim.mesh(), XyzContent::Centres).unwrap();
    let xyz = String::from_utf8(xyz).unwrap();
    assert!(xyz.lines().nth(1).unwrap().contains("velo:R:3:type:I:1"));
    let last: Vec<&str> = xyz
        .lines()
        .skip(2)
        .map(|l| l.rsplit(' ').next().unwrap())
        .collect();
    for (c, t) in last.iter().enumerate() {
        assert_eq!(t.parse::<u8>().unwrap(), sim.kinds()[c]);
    }
    // Without types none of this is written.
    let plain = Simulation::new(Config::default());
    assert!(!timeseries_header(&plain).contains("type"));
    assert!(Frame::of(&plain).types.is_none());
}
