//! The importer and exporter of the colony-wide features cellsim has as their own sections or
//! keys: the centre-of-mass corrections (`core.correct_com`, `core.correct_Vcom`), asymmetric
//! division (`divParams.asymDivision`) and the division-plane basis it sits beside, the counting
//! of divisions (the `counting` section) and its records in a checkpoint.

use cellsim_io::export::export_cellsim3d;
use cellsim_io::import::import_cellsim3d;
use cellsim_sim::config::Config;
use cellsim_sim::presets;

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

#[test]
fn corrections_are_imported_and_exported_and_pass_strict() {
    let mut c = radial();
    c.corrections.recentre = true;
    c.corrections.remove_mean_velocity = true;
    let export = export_cellsim3d(&c).unwrap();
    let v: serde_json::Value = serde_json::from_str(&export.json).unwrap();
    assert_eq!(v["core"]["correct_com"], 1);
    assert_eq!(v["core"]["correct_Vcom"], 1);
    assert!(
        export.no_counterpart.is_empty(),
        "{:?}",
        export.no_counterpart
    );
    let imp = import_cellsim3d(&export.json, "inp.json").unwrap();
    // What `--strict` checks: nothing unsupported.
    assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
    assert_eq!(imp.config.corrections, c.corrections);
    // Only one of them.
    let text = edited(&c, |v| v["core"]["correct_com"] = 0.into());
    let imp = import_cellsim3d(&text, "inp.json").unwrap();
    assert!(!imp.config.corrections.recentre && imp.config.corrections.remove_mean_velocity);
    // With ECM on, CellSim3D's slip in the x component is named (the ECM itself is
    // unsupported).
    let text = edited(&c, |v| v["ECMparams"]["ECM"] = 1.into());
    let imp = import_cellsim3d(&text, "inp.json").unwrap();
    let notes = imp.notes.join("\n");
    assert!(notes.contains("mean z velocity from the x"), "{notes}");
    assert_eq!(imp.unsupported.len(), 1, "{:?}", imp.unsupported);
    // Off: the section is at its defaults and is not written back.
    let imp = import_cellsim3d(&export_cellsim3d(&radial()).unwrap().json, "inp.json").unwrap();
    assert!(imp.config.corrections.is_default());
    assert!(!imp.config.to_toml().contains("[corrections]"));
}

#[test]
fn asymmetric_division_is_imported_and_exported_and_passes_strict() {
    let mut c = radial();
    c.division.asymmetric = true;
    let export = export_cellsim3d(&c).unwrap();
    let v: serde_json::Value = serde_json::from_str(&export.json).unwrap();
    assert_eq!(v["divParams"]["asymDivision"], 1);
    assert!(
        export
            .notes
            .iter()
            .any(|n| n.contains("division.asymmetric"))
    );
    let imp = import_cellsim3d(&export.json, "inp.json").unwrap();
    assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
    assert!(imp.config.division.asymmetric);
    assert!(imp.notes.iter().any(|n| n.contains("per memory slot")));
    let imp = import_cellsim3d(&export_cellsim3d(&radial()).unwrap().json, "inp.json").unwrap();
    assert!(!imp.config.division.asymmetric);
}

#[test]
fn the_division_plane_basis_is_checked_as_cellsim3d_would_use_it() {
    let c = radial();
    let basis = |b: [f64; 3]| {
        edited(&c, |v| {
            v["divParams"]["useDivPlaneBasis"] = 1.into();
            v["divParams"]["divPlaneBasisX"] = b[0].into();
            v["divParams"]["divPlaneBasisY"] = b[1].into();
            v["divParams"]["divPlaneBasisZ"] = b[2].into();
        })
    };
    // A zero basis: refused, naming the keys and what would be valid.
    let e = import_cellsim3d(&basis([0.0; 3]), "inp.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("divParams.divPlaneBasisX/Y/Z"), "{e}");
    assert!(e.contains("must not be zero"), "{e}");
    // Off, a zero basis is not used and passes.
    let off = edited(&c, |v| {
        v["divParams"]["useDivPlaneBasis"] = 0.into();
        v["divParams"]["divPlaneBasisZ"] = 0.0.into();
    });
    let imp = import_cellsim3d(&off, "inp.json").unwrap();
    assert_eq!(
        imp.config.division.plane,
        cellsim_sim::config::PlaneChoice::Isotropic
    );
    // Any non-zero switch turns it on; (0, 0, -2) is the epithelial plane.
    let two = edited(&c, |v| {
        v["divParams"]["useDivPlaneBasis"] = 2.into();
        v["divParams"]["divPlaneBasisZ"] = (-2.0).into();
    });
    let imp = import_cellsim3d(&two, "inp.json").unwrap();
    assert_eq!(
        imp.config.division.plane,
        cellsim_sim::config::PlaneChoice::Epithelial
    );
    // No y and a non-zero x: CellSim3D stops at the first division; a note says so.
    let imp = import_cellsim3d(&basis([1.0, 0.0, 0.5]), "inp.json").unwrap();
    assert_eq!(imp.config.division.plane_vector, [1.0, 0.0, 0.5]);
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("stops at the first division")),
        "{:?}",
        imp.notes
    );
    // With a y component the basis is used as it is.
    let imp = import_cellsim3d(&basis([1.0, 2.0, 0.0]), "inp.json").unwrap();
    assert_eq!(imp.config.division.plane_vector, [1.0, 2.0, 0.0]);
    assert!(
        !imp.notes
            .iter()
            .any(|n| n.contains("stops at the first division"))
    );
}

#[test]
fn a_checkpoint_carries_the_counting_records_and_one_without_them_reads_as_before() {
    use cellsim_io::checkpoint::Checkpoint;
    use cellsim_sim::Simulation;
    let mut c = Config::default();
    c.layout.kind = cellsim_sim::config::LayoutKind::Grid;
    c.layout.nx = 2;
    c.layout.ny = 2;
    c.layout.spacing = 2.0;
    c.layout.scale = 1.56;
    c.counting.enabled = true;
    c.counting.interval = 10;
    let mut sim = Simulation::new(c.clone());
    while sim.count_records().is_empty() {
        sim.step();
    }
    let ck = Checkpoint {
        state: sim.state(),
        meta: vec![("k".into(), "v".into())],
    };
    let back = Checkpoint::decode(&ck.encode(), "c.ckpt").unwrap();
    assert_eq!(back, ck);
    assert_eq!(back.state.counts, sim.count_records());
    // Without records nothing is written for them: the section's word and length (8 bytes
    // each) and 24 bytes a record.
    let mut none = ck.clone();
    none.state.counts.clear();
    let bytes = none.encode();
    assert_eq!(
        ck.encode().len() - bytes.len(),
        16 + 24 * ck.state.counts.len()
    );
    assert_eq!(Checkpoint::decode(&bytes, "c.ckpt").unwrap(), none);
}

#[test]
fn counting_is_imported_and_exported_and_passes_strict() {
    let mut c = radial();
    c.counting.enabled = true;
    c.counting.interval = 500;
    c.counting.internal_only = true;
    c.counting.radius_cutoff = 0.7;
    let export = export_cellsim3d(&c).unwrap();
    assert!(
        export.no_counterpart.is_empty(),
        "{:?}",
        export.no_counterpart
    );
    let v: serde_json::Value = serde_json::from_str(&export.json).unwrap();
    assert_eq!(v["counting"]["countcells"], 1);
    assert_eq!(v["counting"]["cell_count_int"], 500);
    assert_eq!(v["counting"]["count_only_internal_cells?"], 1);
    assert_eq!(v["counting"]["radius_cutoff"], 0.7);
    let imp = import_cellsim3d(&export.json, "inp.json").unwrap();
    assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
    assert_eq!(imp.config.counting, c.counting);
    // CellSim3D's own readings: a bin of 0 steps is 1; a radius fraction outside [0.4, 0.8]
    // turns the internal-only counting off; the older spelling of the switch.
    let text = edited(&c, |v| {
        let k = &mut v["counting"];
        k["cell_count_int"] = 0.into();
        k["radius_cutoff"] = 0.9.into();
        let on = k["countcells"].take();
        k.as_object_mut().unwrap().remove("countcells");
        k["countCells"] = on;
    });
    let imp = import_cellsim3d(&text, "inp.json").unwrap();
    let k = &imp.config.counting;
    assert!(k.enabled && !k.internal_only && k.interval == 1, "{k:?}");
    let notes = imp.notes.join("\n");
    assert!(notes.contains("outside CellSim3D's [0.4, 0.8]"), "{notes}");
    assert!(notes.contains("reads as 1"), "{notes}");
    // Off: the section stays at its defaults and is noted.
    let imp = import_cellsim3d(&export_cellsim3d(&radial()).unwrap().json, "inp.json").unwrap();
    assert!(imp.config.counting.is_default());
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("counting.countcells = 0"))
    );
    // A radius CellSim3D does not take has no counterpart.
    let mut far = c.clone();
    far.counting.radius_cutoff = 0.95;
    let export = export_cellsim3d(&far).unwrap();
    assert!(
        export
            .no_counterpart
            .iter()
            .any(|n| n.contains("counting.radius_cutoff")),
        "{:?}",
        export.no_counterpart
    );
}
