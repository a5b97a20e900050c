//! Cell types (`[[cell_types]]`): which initial cells take a type (random, inner, below-y), the
//! per-type rest size, stiffness, drag and friction in the force field, the per-type pressure
//! growth, division volume and inheritance, the same bits on 1, 2 and 8 threads with two types
//! and apoptosis, a resume after typed divisions, and the checks of the keys.

mod common;

use cellsim_forces::{
    CellSim3dField, CellTypeParams, Domain, ForceBuffer, ForceField, ForceParams, Nodes,
};
use cellsim_mesh::CellMesh;
use cellsim_sim::config::{CellTypeSection, LayoutKind, NoiseKind, TypePlacement};
use cellsim_sim::{Config, Simulation};
use std::sync::Arc;

/// A grid of `nx` by `ny` cells at rest in the slab, `spacing` apart.
fn grid(nx: usize, ny: usize, spacing: f64) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = nx;
    c.layout.ny = ny;
    c.layout.spacing = spacing;
    c
}

/// A type of the given name and placement, with every other key left to type 0.
fn kind(name: &str, placement: TypePlacement) -> CellTypeSection {
    CellTypeSection::new(name, placement)
}

#[test]
fn a_random_type_takes_exactly_its_share_of_the_initial_cells_the_same_way_each_time() {
    let mut c = grid(6, 6, 2.2);
    c.cell_types.push(CellTypeSection {
        fraction: Some(0.5),
        ..kind("soft", TypePlacement::Random)
    });
    let sim = Simulation::new(c.clone());
    assert_eq!(sim.kinds().len(), 36);
    assert_eq!(sim.kinds().iter().filter(|&&k| k == 1).count(), 18);
    assert_eq!(Simulation::new(c.clone()).kinds(), sim.kinds());
    // Another seed, another choice of the same size.
    c.run.seed = 2;
    let other = Simulation::new(c);
    assert_eq!(other.kinds().iter().filter(|&&k| k == 1).count(), 18);
    assert_ne!(other.kinds(), sim.kinds());
    assert_eq!(sim.type_names(), ["default", "soft"]);
}

#[test]
fn inner_and_below_y_placements_take_the_cells_their_rule_names() {
    let mut c = grid(5, 5, 2.2);
    c.cell_types.push(CellTypeSection {
        radius: Some(0.45),
        ..kind("core", TypePlacement::Inner)
    });
    let sim = Simulation::new(c.clone());
    let y_lo = sim
        .centres()
        .iter()
        .map(|p| p[1])
        .fold(f64::INFINITY, f64::min);
    c.cell_types.push(CellTypeSection {
        y_below: Some(y_lo + 1.0),
        ..kind("bottom", TypePlacement::BelowY)
    });
    let sim = Simulation::new(c);
    let centres = sim.centres();
    let n = centres.len() as f64;
    let mean = [0, 1].map(|a| centres.iter().map(|p| p[a]).sum::<f64>() / n);
    let dist = |p: &[f64; 3]| ((p[0] - mean[0]).powi(2) + (p[1] - mean[1]).powi(2)).sqrt();
    let radius = centres.iter().map(dist).fold(0.0, f64::max);
    for (c, p) in centres.iter().enumerate() {
        let expected = if dist(p) <= 0.45 * radius {
            1
        } else if p[1] <= y_lo + 1.0 {
            2
        } else {
            0
        };
        assert_eq!(sim.kinds()[c], expected, "cell {c} at {p:?}");
    }
    // The centre cell and its four neighbours (distance 2.2 of a radius of 6.2); the lowest
    // row.
    assert_eq!(sim.kinds().iter().filter(|&&k| k == 1).count(), 5);
    assert_eq!(sim.kinds().iter().filter(|&&k| k == 2).count(), 5);
}

#[test]
fn each_type_has_its_rest_size_bond_stiffness_drag_and_friction_in_the_field() {
    let mesh = Arc::new(CellMesh::c180());
    let params = ForceParams {
        angle_stiffness: 0.0,
        ..ForceParams::default()
    };
    let types = [
        CellTypeParams {
            size: 0.75,
            bond_stiffness: 700.0,
            medium_drag: 0.01,
            membrane_friction: 0.01,
        },
        CellTypeParams {
            size: 1.0,
            bond_stiffness: 2000.0,
            medium_drag: 0.8,
            membrane_friction: 1.0,
        },
    ];
    let mut field =
        CellSim3dField::new(mesh.clone(), params, Domain::open()).with_cell_types(&types);
    // Three cells far apart: type 0 and type 1 at 0.75 of the rest size, type 2 stretched
    // by 10 %; no pressure, velocities 0.3 along x.
    let mut nodes = Nodes::default();
    for (k, (x, scale)) in [(0.0, 0.75), (10.0, 0.75), (20.0, 1.1)]
        .into_iter()
        .enumerate()
    {
        nodes.push_cell(&mesh, [x, 0.0, 0.0], scale);
        nodes.set_kind(k, k as u8);
    }
    nodes.vx.iter_mut().for_each(|v| *v = 0.3);
    let centres = nodes.centres();
    let pressures = [0.0; 3];
    field.prepare(&nodes, &centres);
    let mut fc = ForceBuffer::zeros(nodes.len());
    field.conservative(&nodes, &centres, &pressures, &mut fc);
    let largest = |c: usize| {
        Nodes::range(c)
            .map(|i| (fc.fx[i].powi(2) + fc.fy[i].powi(2) + fc.fz[i].powi(2)).sqrt())
            .fold(0.0, f64::max)
    };
    // Type 1's shell at 0.75 is at its rest shape; type 0's is compressed.
    assert!(largest(1) < 1e-9, "type 1 at rest: {}", largest(1));
    assert!(largest(0) > 10.0, "type 0 compressed: {}", largest(0));
    // Type 2 stretched: its bond forces are 2000/1000 times those of type 0 stretched alike.
    let mut plain = Nodes::default();
    plain.push_cell(&mesh, [20.0, 0.0, 0.0], 1.1);
    let mut f0 = ForceBuffer::zeros(plain.len());
    let mut single = CellSim3dField::new(mesh.clone(), params, Domain::open());
    single.prepare(&plain, &plain.centres());
    single.conservative(&plain, &plain.centres(), &[0.0], &mut f0);
    for (k, i) in Nodes::range(2).enumerate() {
        let expected = 2.0 * f0.fx[k];
        assert!((fc.fx[i] - expected).abs() <= 1e-9 * expected.abs().max(1.0));
    }
    // Uniform motion: internal damping and friction vanish, the drag is -gamma_m v.
    let mut fd = ForceBuffer::zeros(nodes.len());
    field.dissipative(&nodes, &centres, &mut fd);
    for (c, gamma) in [(0, 0.4), (1, 0.01), (2, 0.8)] {
        for i in Nodes::range(c) {
            assert!(
                (fd.fx[i] + gamma * 0.3).abs() < 1e-12,
                "cell {c}: {}",
                fd.fx[i]
            );
            assert!(fd.fy[i].abs() < 1e-12);
        }
    }
}

#[test]
fn each_type_grows_at_its_rate_and_divides_at_its_volume() {
    let mut c = grid(2, 1, 2.5);
    c.layout.scale = 1.4;
    c.medium.noise = NoiseKind::None;
    c.cell_types.push(CellTypeSection {
        count: Some(1),
        pressure_growth: Some(0.01),
        division_volume: Some(2.2),
        ..kind("fast", TypePlacement::Random)
    });
    // Without division: each cell's pressure rises by its type's rate.
    let mut growing = c.clone();
    growing.division.enabled = false;
    let mut sim = Simulation::new(growing);
    let fast = sim.kinds().iter().position(|&k| k == 1).unwrap();
    let slow = 1 - fast;
    let p0 = sim.pressures().to_vec();
    for _ in 0..100 {
        sim.step();
    }
    let p = sim.pressures();
    assert!((p[fast] - p0[fast] - 100.0 * 0.01).abs() < 1e-9);
    assert!((p[slow] - p0[slow] - 100.0 * 0.002).abs() < 1e-9);
    let mut sim = Simulation::new(c.clone());
    // The fast type divides first, at its own smaller volume, and both daughters keep it.
    while sim.events().is_empty() {
        sim.step();
        assert!(sim.step_count() < 20_000, "no division");
    }
    let e = sim.events()[0];
    let ids = sim.ids().to_vec();
    for d in e.daughters {
        let c = ids.iter().position(|&i| i == d).unwrap();
        assert_eq!(sim.kinds()[c], 1, "daughter {d} keeps the type");
    }
    assert_eq!(sim.cells(), 3, "the default cell has not divided yet");
    // A type that does not divide never does, whatever its volume.
    c.cell_types[0].divides = false;
    let mut never = Simulation::new(c);
    for _ in 0..e.step + 200 {
        never.step();
    }
    assert!(never.events().iter().all(|e| e.mother != fast as u64));
}

#[test]
fn daughters_of_a_type_that_does_not_pass_on_are_of_the_default_type_but_one() {
    let mut c = grid(1, 1, 2.5);
    c.layout.scale = 1.56;
    c.cell_types.push(CellTypeSection {
        count: Some(1),
        daughters_keep_type: false,
        ..kind("once", TypePlacement::Random)
    });
    let mut sim = Simulation::new(c);
    assert_eq!(sim.kinds(), [1]);
    while sim.events().is_empty() {
        sim.step();
        assert!(sim.step_count() < 5_000, "no division");
    }
    assert_eq!(sim.kinds(), [1, 0]);
}

#[test]
fn pressure_off_from_a_step_keeps_a_types_pressure_at_zero() {
    let mut c = grid(2, 1, 2.5);
    c.division.enabled = false;
    c.cell_types.push(CellTypeSection {
        count: Some(1),
        pressure_off_from_step: Some(10),
        ..kind("soft", TypePlacement::Random)
    });
    let mut sim = Simulation::new(c);
    let soft = sim.kinds().iter().position(|&k| k == 1).unwrap();
    for _ in 0..9 {
        sim.step();
    }
    assert!(sim.pressures()[soft] > 50.0);
    sim.step();
    assert_eq!(sim.pressures()[soft], 0.0);
    assert!(sim.pressures()[1 - soft] > 50.0);
}

/// Two types, the second softer, smaller and with its own apoptosis rates, on a dividing grid.
fn mixed() -> Config {
    let mut c = grid(2, 2, 2.0);
    c.layout.scale = 1.56;
    c.medium.noise_sigma = 0.05;
    c.apoptosis.enabled = true;
    c.apoptosis.start_population = 0;
    c.apoptosis.rate = 0.0;
    c.apoptosis.death_volume = 10.0;
    c.cell_types.push(CellTypeSection {
        fraction: Some(0.5),
        size: 0.9,
        bond_stiffness: Some(700.0),
        pressure_growth: Some(0.004),
        medium_drag: Some(0.2),
        membrane_friction: Some(0.5),
        apoptosis_rate: Some(0.0015),
        ..kind("soft", TypePlacement::Random)
    });
    c
}

#[test]
fn one_two_and_eight_threads_give_identical_bits_with_two_types_and_apoptosis() {
    let mut c = mixed();
    c.cell_types[0].apoptosis_rate = Some(0.004);
    let initial = Simulation::new(c.clone()).kinds().to_vec();
    assert!(
        initial.contains(&1) && initial.contains(&0),
        "two types: {initial:?}"
    );
    let run = |threads: usize| {
        common::on_threads(threads, || {
            let mut s = Simulation::new(c.clone());
            for _ in 0..300 {
                s.step();
            }
            (
                common::bits(&s),
                s.kinds().to_vec(),
                s.deaths().to_vec(),
                s.state(),
            )
        })
    };
    let one = run(1);
    assert!(!one.2.is_empty(), "cells died");
    assert!(one.3.events.len() >= 2, "cells divided");
    for t in [2, 8] {
        let other = run(t);
        assert_eq!(other.1, one.1);
        assert_eq!(other.2, one.2);
        assert!(other.0 == one.0, "{t} threads differ from 1 thread");
        assert!(other.3 == one.3, "{t} threads: another state");
    }
    // Only the soft type dies (the default's rate is 0).
    let state = &one.3;
    let mut seen_kind = std::collections::HashMap::new();
    let mut sim = Simulation::new(c);
    for _ in 0..300 {
        for (c, &id) in sim.ids().iter().enumerate() {
            seen_kind.insert(id, sim.kinds().get(c).copied().unwrap_or(0));
        }
        sim.step();
    }
    for d in &state.apoptosis.deaths {
        assert_eq!(
            seen_kind[&d.id], 1,
            "cell {} of the default type died",
            d.id
        );
    }
}

#[test]
fn a_resume_after_divisions_of_both_types_gives_the_bits_of_the_uninterrupted_run() {
    let c = mixed();
    let mut straight = Simulation::new(c.clone());
    let mut first = Simulation::new(c);
    for _ in 0..150 {
        first.step();
        straight.step();
    }
    let state = first.state();
    assert!(state.nodes.kinds.contains(&1) && !state.events.is_empty());
    let mut resumed = Simulation::restore(&state, "memory").unwrap();
    assert_eq!(resumed.state(), state);
    for _ in 0..150 {
        straight.step();
        resumed.step();
    }
    assert!(common::bits(&resumed) == common::bits(&straight));
    assert_eq!(resumed.state(), straight.state());
    // A state with a type the configuration does not have is refused.
    let mut bad = state.clone();
    bad.nodes.kinds[0] = 7;
    let e = Simulation::restore(&bad, "memory").unwrap_err().to_string();
    assert!(e.contains("type 7"), "{e}");
}

#[test]
fn without_cell_types_the_state_and_the_written_configuration_are_unchanged() {
    let c = Config::default();
    assert!(!c.to_toml().contains("cell_types"));
    let mut sim = Simulation::new(c);
    for _ in 0..20 {
        sim.step();
    }
    assert!(sim.kinds().is_empty());
    assert_eq!(sim.type_names(), ["default"]);
}

#[test]
fn the_tables_read_from_toml_and_bad_values_are_refused_with_the_key() {
    let text = r#"
[[cell_types]]
name = "soft"
fraction = 0.5
size = 0.75
bond_stiffness = 700.0
"#;
    let c = Config::from_toml(text, "t.toml").unwrap();
    assert_eq!(c.cell_types.len(), 1);
    assert_eq!(c.cell_types[0].size, 0.75);
    let back = Config::from_toml(&c.to_toml(), "back").unwrap();
    assert_eq!(back, c);
    for (bad, key) in [
        ("name = \"soft\"\nfraction = 1.5", "cell_types[0].fraction"),
        (
            "name = \"soft\"\nfraction = 0.5\nsize = 0",
            "cell_types[0].size",
        ),
        ("name = \"soft\"", "cell_types[0].placement"),
        (
            "name = \"soft\"\nfraction = 0.5\ncount = 3",
            "cell_types[0].placement",
        ),
        ("name = \"soft\"\nradius = 0.5", "cell_types[0].radius"),
        ("name = \"a b\"\nfraction = 0.5", "cell_types[0].name"),
        (
            "name = \"soft\"\nfraction = 0.5\nsqueeze_rate = -1",
            "cell_types[0].squeeze_rate",
        ),
    ] {
        let e = Config::from_toml(&format!("[[cell_types]]\n{bad}\n"), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{bad}: {e}");
    }
    let e = Config::from_toml("[[cell_types]]\nname = \"soft\"\nfracton = 0.5\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("fraction"), "{e}");
}
