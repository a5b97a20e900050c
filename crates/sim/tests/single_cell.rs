//! An isolated cell: static inflation against the reference volumes, and growth to division.

use cellsim_forces::{Domain, ForceParams};
use cellsim_integrator::{Dynamics, Noise, StepParams};
use cellsim_mesh::CellMesh;
use cellsim_mesh::geometry::shape;
use cellsim_sim::config::{Boundary, NoiseKind, PressureForm};
use cellsim_sim::{Config, Simulation};
use std::sync::Arc;

/// Relaxes a cell at fixed pressure with the dynamics (no noise, no growth) until the volume is
/// stationary; returns the volume.
fn relaxed_volume(pressure: f64) -> f64 {
    relaxed_volume_with(pressure, ForceParams::default())
}

fn relaxed_volume_with(pressure: f64, force_params: ForceParams) -> f64 {
    let mesh = Arc::new(CellMesh::c180());
    let mut field = cellsim_forces::CellSim3dField::new(mesh.clone(), force_params, Domain::open());
    let params = StepParams {
        noise: Noise::None,
        pressure_growth: 0.0,
        ..StepParams::default()
    };
    let mut d = Dynamics::new();
    d.push_cell(&mesh, [0.0; 3], 1.3, 0, pressure);
    d.initialise(&mut field, &params);
    let vol =
        |d: &Dynamics| shape(mesh.topology(), &d.nodes().x, &d.nodes().y, &d.nodes().z).volume;
    let mut last = vol(&d);
    for _ in 0..40 {
        for _ in 0..500 {
            d.step(&mut field, &params);
        }
        let v = vol(&d);
        if (v - last).abs() < 1e-7 * v {
            return v;
        }
        last = v;
    }
    panic!("volume did not converge at P = {pressure}: {last}");
}

/// Relative tolerance of the static volumes: the generated mesh's rest bonds are 0.16 % longer
/// than CellSim3D's, which moves the volumes by 0.11–0.13 %; 0.2 % leaves room for that (the
/// relaxation is deterministic and converged to 1e-7), and is a third of the effect of the angle
/// term (see below).
const STATIC_TOLERANCE: f64 = 0.002;

#[test]
fn static_inflation_reproduces_reference_volumes_within_a_fifth_of_a_percent() {
    // Reference (CellSim3D geometry, bonds + regularised angles + radial pressure):
    // P = 50 -> V = 2.3095, P = 65 -> V = 2.9951. The generated mesh gives 2.3069 and 2.9911
    // (0.11 % and 0.13 % below; its rest bonds are 0.16 % longer than CellSim3D's).
    let v50 = relaxed_volume(50.0);
    let v65 = relaxed_volume(65.0);
    println!("relaxed volumes: P = 50 -> {v50:.4}, P = 65 -> {v65:.4}");
    assert!(
        (v50 - 2.3095).abs() / 2.3095 < STATIC_TOLERANCE,
        "V(50) = {v50}"
    );
    assert!(
        (v65 - 2.9951).abs() / 2.9951 < STATIC_TOLERANCE,
        "V(65) = {v65}"
    );
    // The check sees the angle term: without it the same cell inflates to 3.0141, 0.63 % above
    // the reference and three tolerances away, so a lost angle force fails the test above.
    let no_angles = relaxed_volume_with(
        65.0,
        ForceParams {
            angle_stiffness: 0.0,
            ..ForceParams::default()
        },
    );
    println!("without the angle term: P = 65 -> {no_angles:.4}");
    assert!(
        (no_angles - 2.9951).abs() / 2.9951 > 2.5 * STATIC_TOLERANCE,
        "V(65) without angles = {no_angles}"
    );
}

#[test]
fn isolated_growing_cell_divides_into_two_halves_with_reset_pressure() {
    let mut config = Config::default();
    config.domain.z.boundary = Boundary::Open;
    config.medium.noise = NoiseKind::None;
    let mut sim = Simulation::new(config);
    let mut before = None;
    for _ in 0..12_000 {
        let shape_now = sim.shapes()[0];
        sim.step();
        if sim.cells() == 2 {
            before = Some(shape_now);
            break;
        }
    }
    let mother = before.expect("the cell divides within 12000 steps");
    assert!(
        mother.volume > 2.85,
        "mother volume before the dividing step {}",
        mother.volume
    );
    let ev = sim.events()[0];
    assert!(
        ev.step > 5_000,
        "division needs the pressure to grow first (step {})",
        ev.step
    );
    let shapes = sim.shapes();
    let total: f64 = shapes.iter().map(|s| s.volume).sum();
    for s in &shapes {
        assert!(
            (s.volume / total - 0.5).abs() < 0.02,
            "daughter share {}",
            s.volume / total
        );
        assert!(s.volume > 0.4 * 2.9 && s.volume < 0.5 * mother.volume + 0.05);
    }
    assert_eq!(sim.pressures(), vec![50.0, 50.0]);
    assert_eq!(sim.parents(), vec![0, 0]);
    assert_eq!(sim.ids(), &[1, 2]);
}

#[test]
fn surface_pressure_cannot_grow_a_cell_to_division_and_the_configuration_says_so() {
    // The numbers the warning quotes: at the largest pressure a lone cell settles near its
    // initial volume (0.787) with the surface form, just above V_div = 2.9 with the radial form.
    let surface = relaxed_volume_with(
        65.0,
        ForceParams {
            pressure_model: cellsim_forces::PressureModel::Surface,
            ..ForceParams::default()
        },
    );
    let radial = relaxed_volume(65.0);
    assert!((surface - 0.80).abs() < 0.01, "surface form: V = {surface}");
    assert!((radial - 2.99).abs() < 0.01, "radial form: V = {radial}");

    let mut c = Config::default();
    assert!(c.warnings().is_empty(), "{:?}", c.warnings());
    c.growth.pressure_model = PressureForm::Surface;
    let w = c.warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("growth.pressure_model") && w[0].contains("none will divide"));
    c.division.enabled = false;
    assert!(
        c.warnings().is_empty(),
        "without division: {:?}",
        c.warnings()
    );
}
