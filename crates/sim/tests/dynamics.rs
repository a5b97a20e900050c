//! Dynamics: rest, determinism, thread-count independence, confinement, epithelial division.

mod common;

use cellsim_sim::config::{Boundary, LayoutKind, NoiseKind, PinPlacement};
use cellsim_sim::{Config, Simulation};

/// The nodes' positions and velocities: what the recorded hash of the dividing grid is of.
fn node_bits(sim: &Simulation) -> Vec<u64> {
    let n = sim.nodes();
    n.x.iter()
        .chain(&n.y)
        .chain(&n.z)
        .chain(&n.vx)
        .chain(&n.vy)
        .chain(&n.vz)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn cell_at_rest_stays_at_rest_without_noise() {
    let mut c = Config::default();
    c.medium.noise = NoiseKind::None;
    c.growth.min_pressure = 0.0;
    c.growth.max_pressure = 0.0;
    c.domain.z.boundary = Boundary::Open;
    c.layout.origin = [3.0, -2.0, 1.0];
    let mut sim = Simulation::new(c);
    let start = sim.nodes().clone();
    for _ in 0..1000 {
        sim.step();
    }
    let n = sim.nodes();
    let moved = (0..n.len())
        .map(|i| {
            (n.x[i] - start.x[i])
                .abs()
                .max((n.y[i] - start.y[i]).abs())
                .max((n.z[i] - start.z[i]).abs())
        })
        .fold(0.0f64, f64::max);
    assert!(moved < 1e-12, "a cell at rest moved by {moved}");
}

/// A grid of `nx` by `ny` cells inflated to `scale` in the slab, `spacing` apart, with noise.
fn noisy_grid(nx: usize, ny: usize, spacing: f64, scale: f64) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = nx;
    c.layout.ny = ny;
    c.layout.spacing = spacing;
    c.layout.scale = scale;
    c.medium.noise_sigma = 0.05;
    c
}

/// Four inflated cells in the slab that divide at once, then grow with noise.
fn dividing_grid() -> Config {
    noisy_grid(2, 2, 2.0, 1.56)
}

#[test]
fn without_noise_runs_are_deterministic() {
    let mut c = dividing_grid();
    c.medium.noise = NoiseKind::None;
    let run = || {
        let mut s = Simulation::new(c.clone());
        for _ in 0..200 {
            s.step();
        }
        s
    };
    let (a, b) = (run(), run());
    assert!(a.cells() > 4, "divisions happened");
    assert_eq!(common::bits(&a), common::bits(&b));
}

/// The dividing grid across the seam of a periodic x axis (the grid spans x = 0 to 2 in a
/// period of [-1.2, 3.2), so cells touch across it), between walls in y, with pins.
fn dividing_grid_on_a_seam_with_pins() -> Config {
    let mut c = dividing_grid();
    c.domain.x = cellsim_sim::config::AxisSection {
        boundary: Boundary::Periodic,
        lo: -1.2,
        hi: 3.2,
    };
    c.domain.y = cellsim_sim::config::AxisSection {
        boundary: Boundary::Wall,
        lo: -1.5,
        hi: 6.5,
    };
    c.disorder.placement = PinPlacement::Uniform;
    c.disorder.count = 2;
    c
}

#[test]
fn with_noise_one_two_and_eight_threads_give_identical_bits() {
    let run = |config: &Config, threads: usize| {
        common::on_threads(threads, || {
            let mut s = Simulation::new(config.clone());
            for _ in 0..300 {
                s.step();
            }
            let pins = s.pins().map_or(0, |p| p.len());
            (common::bits(&s), s.cells(), s.ids().to_vec(), pins)
        })
    };
    for config in [dividing_grid(), dividing_grid_on_a_seam_with_pins()] {
        let one = run(&config, 1);
        assert_eq!(one.1, 8, "every cell divided");
        let pinned = config.disorder.count;
        assert_eq!(one.3, pinned, "the pins are placed");
        for t in [2, 8] {
            let other = run(&config, t);
            assert_eq!(other.1, one.1);
            assert_eq!(other.2, one.2);
            assert!(
                other.0 == one.0,
                "{t} threads differ from 1 thread ({pinned} pins)"
            );
        }
    }
    let one = run(&dividing_grid(), 1);
    // A different seed gives a different trajectory.
    let mut c = dividing_grid();
    c.run.seed = 2;
    let mut s = Simulation::new(c);
    for _ in 0..300 {
        s.step();
    }
    assert_ne!(common::bits(&s), one.0);
}

#[test]
fn colony_from_one_cell_in_the_slab_reaches_sixteen_cells_side_by_side() {
    let c = Config::default();
    let mut sim = Simulation::new(c);
    let mut steps = 0;
    let mut zmin = f64::INFINITY;
    let mut zmax = f64::NEG_INFINITY;
    while sim.cells() < 16 {
        sim.step();
        steps += 1;
        assert!(
            steps < 45_000,
            "only {} cells after {steps} steps",
            sim.cells()
        );
        if steps % 50 == 0 {
            for &z in &sim.nodes().z {
                zmin = zmin.min(z);
                zmax = zmax.max(z);
            }
        }
        // Daughters of the divisions of this step lie side by side in the plane.
        let evs: Vec<_> = sim
            .events()
            .iter()
            .filter(|e| e.step == sim.step_count())
            .copied()
            .collect();
        for e in evs {
            assert_eq!(e.normal[2], 0.0, "division plane contains z");
            let idx: Vec<usize> = e
                .daughters
                .iter()
                .map(|d| sim.ids().iter().position(|i| i == d).unwrap())
                .collect();
            let (a, b) = (sim.centres()[idx[0]], sim.centres()[idx[1]]);
            let lateral = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            assert!(
                (a[2] - b[2]).abs() < 0.05 && lateral > 0.5,
                "daughters {a:?} {b:?}"
            );
        }
    }
    for &z in &sim.nodes().z {
        zmin = zmin.min(z);
        zmax = zmax.max(z);
    }
    println!("16 cells after {steps} steps; node z in [{zmin:.4}, {zmax:.4}]");
    // Penalty walls (stiffness 1e5, range 0.01) let loaded nodes sink slightly into the wall:
    // the bound is five wall ranges, 3 % of the slab thickness.
    assert!(
        zmin > -0.05 && zmax < 1.85,
        "nodes left the slab: [{zmin}, {zmax}]"
    );
    // A monolayer: every centre near the mid-plane. The smallest cells (just divided, V about
    // 1.45, radius about 0.70) have 0.2 of room on either side in the 1.8 slab, which the
    // noise (sigma 0.1) explores; a cell on top of another would be a diameter off.
    for c in sim.centres() {
        assert!(
            (c[2] - 0.9).abs() < 0.25,
            "cell centre off the mid-plane: {c:?}"
        );
    }
}

/// FNV-1a of the node state after 600 steps of the dividing grid (divisions, contacts, noise).
fn dividing_grid_hash() -> u64 {
    let mut s = Simulation::new(dividing_grid());
    for _ in 0..600 {
        s.step();
    }
    assert!(s.cells() > 4, "the grid divided");
    node_bits(&s).iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The dividing grid's hash as the engine gives it: a change that should leave a run's results
/// alone (a refactoring, a faster kernel) must leave it; one that alters the last bits on
/// purpose records the new value here.
const DIVIDING_GRID_HASH: u64 = 0xa203_30f5_af22_3db8;

#[test]
fn the_dividing_grid_gives_its_recorded_bits() {
    assert_eq!(
        format!("{:016x}", dividing_grid_hash()),
        format!("{DIVIDING_GRID_HASH:016x}")
    );
}

/// The kernels run an AVX2 build where the processor has it and the baseline build elsewhere
/// (`cellsim_forces::simd`); both must give the same bits. The test runs the dividing grid with
/// the baseline build forced ([`cellsim_forces::simd::set_kernels`]), then with the widest, and
/// compares. (Other tests of this binary that run meanwhile take the baseline build too, which
/// changes none of their bits.)
#[test]
fn baseline_and_avx2_kernels_give_identical_bits() {
    use cellsim_forces::simd::{Kernels, has_avx2, set_kernels};
    set_kernels(Kernels::Baseline);
    assert!(!has_avx2(), "the baseline build runs");
    let base = dividing_grid_hash();
    set_kernels(Kernels::Widest);
    let wide = dividing_grid_hash();
    println!(
        "baseline {base:016x}, widest {wide:016x} (AVX2 and FMA: {})",
        has_avx2()
    );
    assert_eq!(base, wide, "baseline and AVX2 builds differ");
}

/// The division trigger skips cells whose volume cannot have reached V_div since it was last
/// computed (`VolumeBound::largest_volume` with the nodes' displacement bound); the decisions
/// must be those of computing every volume at every step. After each step every cell that did
/// not just appear must therefore lie at or below V_div: a skipped cell that had crossed it
/// would not have divided. Three cells start below V_div and grow into it, with noise, so that
/// they are skipped for a while and then cross at slightly different steps; their daughters
/// are skipped from their first steps on (the test fails with the swept volume of the bound
/// left out).
#[test]
fn skipping_far_cells_keeps_every_division() {
    let mut c = noisy_grid(3, 1, 2.4, 1.52);
    // Ten times the default growth of the pressure: the cells reach V_div in about 700 steps.
    c.growth.pressure_growth *= 10.0;
    let mut s = Simulation::new(c);
    let threshold = s.config().division.volume_threshold;
    let volumes = |s: &Simulation| -> Vec<f64> { s.shapes().iter().map(|v| v.volume).collect() };
    let first = volumes(&s);
    assert!(
        first.iter().all(|&v| v < threshold && v > 0.8 * threshold),
        "the cells start below V_div: {first:?}"
    );
    let mut divisions = 0;
    for _ in 0..1500 {
        let before = s.cells();
        s.step();
        let events = s.events().len();
        divisions = events;
        // Cells appended by this step's divisions are the last ones; the first daughters took
        // their mothers' slots and are far below V_div anyway.
        for (k, &v) in volumes(&s).iter().enumerate().take(before) {
            assert!(
                v <= threshold,
                "cell {k} at volume {v} > V_div = {threshold} after step {} did not divide",
                s.step_count()
            );
        }
    }
    assert!(
        divisions >= 3,
        "every cell crossed V_div ({divisions} divisions)"
    );
}
