//! CellSim3D's Lees–Edwards boundaries (`boxParams.useLEbc` with `shear_rate`) read as
//! `domain.shear_rate` and written back; the combinations CellSim3D stops on are refused; a
//! sheared run continues from its checkpoint bit for bit (the offset is a function of the step:
//! the checkpoint holds nothing new).

use cellsim_io::checkpoint::Checkpoint;
use cellsim_io::export::export_cellsim3d;
use cellsim_io::import::import_cellsim3d;
use cellsim_sim::Simulation;
use cellsim_sim::config::{AxisSection, Boundary, Config, LayoutKind, NoiseKind};

/// A CellSim3D input with the given `boxParams` and its single cell at the box's centre.
fn input(box_params: &str) -> String {
    format!(
        r#"{{
  "core": {{"particle_mass": 0.04, "Youngs_mod": 1000, "stiffFactor1": 1, "internal_damping": 100,
           "attraction_strength": 0.01, "attraction_range": 0.3, "repulsion_strength": 100,
           "repulsion_range": 0.2, "viscotic_damping": 1, "gamma_visc": 0.4, "division_Vol": 2.9,
           "minPressure": 50, "maxPressure": 65, "growth_rate": 0.002, "time_interval": 1e-4,
           "div_time_steps": 100, "non_div_time_steps": 0, "trajWriteInt": 50,
           "checkSphericity": 1, "constrainAngles": 1}},
  "divParams": {{"useDivPlaneBasis": 1, "divPlaneBasisX": 0, "divPlaneBasisY": 0,
                "divPlaneBasisZ": 1}},
  "boxParams": {{{box_params}, "box_len_x": 12, "box_len_y": 10, "box_len_z": 1.8,
                "threshDist": 0.01}},
  "rand_params": {{"add_rands": 1, "rand_scale_factor": 0.001, "rand_seed": 3}}
}}"#
    )
}

#[test]
fn lees_edwards_boundaries_map_to_the_shear_rate() {
    for (box_params, z) in [
        (
            r#""useRigidSimulationBox": 0, "usePBCs": 0, "useLEbc": 1, "shear_rate": 0.25"#,
            Boundary::Periodic,
        ),
        (
            r#""useRigidSimulationBox": 0, "usePBCs": 0, "useLEbc": 1, "shear_rate": 0.25,
               "useRigidBoxZ": 1"#,
            Boundary::Wall,
        ),
    ] {
        let imp = import_cellsim3d(&input(box_params), "inp.json").unwrap();
        // Nothing left unsupported: `cellsim import-cellsim3d --strict` accepts it.
        assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
        assert!(imp.missing.is_empty(), "{:?}", imp.missing);
        let c = &imp.config;
        assert_eq!(c.domain.shear_rate, 0.25);
        for (a, hi) in [(&c.domain.x, 12.0), (&c.domain.y, 10.0)] {
            assert_eq!((a.boundary, a.lo, a.hi), (Boundary::Periodic, 0.0, hi));
        }
        assert_eq!((c.domain.z.boundary, c.domain.z.hi), (z, 1.8));
        // The commented TOML is the same valid configuration.
        let toml = cellsim_io::import::to_commented_toml(&imp, "inp.json");
        assert!(toml.contains("shear_rate = 0.25"), "{toml}");
        assert_eq!(&Config::from_toml(&toml, "imported.toml").unwrap(), c);
    }
    // Older files keep the rate in core.
    let older = input(r#""useRigidSimulationBox": 0, "usePBCs": 0, "useLEbc": 1"#).replace(
        r#""constrainAngles": 1}"#,
        r#""constrainAngles": 1, "shear_rate": -0.5}"#,
    );
    let imp = import_cellsim3d(&older, "inp.json").unwrap();
    assert_eq!(imp.config.domain.shear_rate, -0.5);
}

#[test]
fn lees_edwards_beside_a_rigid_box_or_periodic_boundaries_is_refused() {
    for (box_params, key) in [
        (
            r#""useRigidSimulationBox": 1, "usePBCs": 0, "useLEbc": 1, "shear_rate": 0.25"#,
            "boxParams.useRigidSimulationBox",
        ),
        (
            r#""useRigidSimulationBox": 0, "usePBCs": 1, "useLEbc": 1, "shear_rate": 0.25"#,
            "boxParams.usePBCs",
        ),
        (
            r#""useRigidSimulationBox": 0, "usePBCs": 0, "useLEbc": 1, "shear_rate": 0.25,
               "useRigidBoxY": 1"#,
            "boxParams.useRigidBoxY",
        ),
    ] {
        let e = import_cellsim3d(&input(box_params), "inp.json")
            .err()
            .unwrap_or_else(|| panic!("{key} beside useLEbc accepted"))
            .to_string();
        assert!(
            e.contains(key) && e.contains("useLEbc = 1") && e.contains("inp.json"),
            "{e}"
        );
    }
    // Off, the rate is only noted, as before.
    let imp = import_cellsim3d(
        &input(r#""useRigidSimulationBox": 1, "useLEbc": 0, "shear_rate": 0.25"#),
        "inp.json",
    )
    .unwrap();
    assert_eq!(imp.config.domain.shear_rate, 0.0);
    assert!(
        imp.notes
            .join("\n")
            .contains("unused with boxParams.useLEbc off")
    );
}

#[test]
fn a_sheared_configuration_is_exported_with_lees_edwards_boundaries_and_reads_back() {
    for z in [Boundary::Periodic, Boundary::Wall] {
        let mut c = Config::default();
        let axis = |boundary, hi| AxisSection {
            boundary,
            lo: 0.0,
            hi,
        };
        c.domain.x = axis(Boundary::Periodic, 12.0);
        c.domain.y = axis(Boundary::Periodic, 10.0);
        c.domain.z = axis(z, 1.8);
        c.domain.shear_rate = 0.125;
        c.layout.origin = [6.0, 5.0, 0.9];
        c.medium.noise = NoiseKind::Gaussian;
        c.run.steps = 1000;
        c.run.output_every = 100;
        let c = Config::from_toml(&c.to_toml(), "sheared.toml").unwrap();
        let export = export_cellsim3d(&c).unwrap();
        assert!(
            export.no_counterpart.is_empty(),
            "{:?}",
            export.no_counterpart
        );
        let json: serde_json::Value = serde_json::from_str(&export.json).unwrap();
        let b = &json["boxParams"];
        assert_eq!(b["useLEbc"], 1);
        assert_eq!(b["usePBCs"], 0);
        assert_eq!(b["useRigidSimulationBox"], 0);
        assert_eq!(b["shear_rate"], 0.125);
        assert_eq!(b["useRigidBoxZ"], i32::from(z == Boundary::Wall));
        let imp = import_cellsim3d(&export.json, "exported.json").unwrap();
        assert!(imp.unsupported.is_empty(), "{:?}", imp.unsupported);
        let mut back = imp.config;
        assert_eq!(back.layout.kind, LayoutKind::Single);
        back.layout.count = c.layout.count;
        assert_eq!(back, c, "{}", export.json);
    }
}

/// A sheared tissue of 3 x 3 touching cells growing with noise, resumed from its encoded
/// checkpoint after 200 steps, gives the uninterrupted run's bits 200 steps later; the offset
/// has grown by more than the contact list's largest skin (0.1) on both sides of the checkpoint.
#[test]
fn a_sheared_run_resumed_from_its_checkpoint_is_bit_identical() {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = 3;
    c.layout.ny = 3;
    c.layout.spacing = 2.0;
    c.layout.scale = 1.56;
    c.layout.origin = [1.0, 1.0, 0.9];
    for a in [&mut c.domain.x, &mut c.domain.y] {
        *a = AxisSection {
            boundary: Boundary::Periodic,
            lo: 0.0,
            hi: 6.0,
        };
    }
    c.domain.shear_rate = 1.0;
    c.medium.noise_sigma = 0.05;
    let bits = |sim: &Simulation| Checkpoint::of(sim).encode();
    let mut straight = Simulation::new(c.clone());
    let mut first = Simulation::new(c);
    for _ in 0..200 {
        straight.step();
        first.step();
    }
    let at_checkpoint = first.field().shear().unwrap().offset;
    let ck = Checkpoint::decode(&Checkpoint::of(&first).encode(), "memory").unwrap();
    drop(first);
    let mut resumed = ck.restore("memory").unwrap();
    assert_eq!(resumed.field().shear().unwrap().offset, at_checkpoint);
    for _ in 0..200 {
        straight.step();
        resumed.step();
    }
    let end = straight.field().shear().unwrap().offset;
    assert!(
        at_checkpoint > 0.1 && end - at_checkpoint > 0.1,
        "offsets {at_checkpoint} and {end}"
    );
    assert_eq!(bits(&resumed), bits(&straight));
}
