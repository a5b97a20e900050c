//! The counting of divisions (`[counting]`): the bins from the records, a run's bins against
//! an independent count of its divisions, and the internal-only mode against distances
//! computed here.

use cellsim_sim::config::{Boundary, LayoutKind, NoiseKind, PlaneChoice};
use cellsim_sim::counting::{CountRecord, mitotic_bins};
use cellsim_sim::{Config, Simulation};

#[test]
fn bins_sum_the_divisions_and_take_the_cells_at_their_end() {
    let r = |step, divisions, cells| CountRecord {
        step,
        divisions,
        cells,
    };
    // 4 cells; 2 divisions at step 3, 1 at step 5 (a bin boundary), 3 at step 6; a cell
    // removed at step 9 (cells down without divisions).
    let records = [r(3, 2, 6), r(5, 1, 7), r(6, 3, 10), r(9, 0, 9)];
    let bins = mitotic_bins(&records, 4, 5, 12);
    assert_eq!(bins.len(), 2, "two complete bins of 5 in 12 steps");
    let b = bins[0];
    assert_eq!((b.bin, b.step_start, b.step_end), (0, 1, 5));
    assert_eq!((b.divisions, b.cells_at_start), (3, 4));
    assert_eq!(b.mitotic_index, 0.75);
    let b = bins[1];
    assert_eq!((b.step_start, b.step_end, b.divisions), (6, 10, 3));
    // T = N(10) - D = 9 - 3 (CellSim3D's definition: the removal counts against the start).
    assert_eq!(b.cells_at_start, 6);
    assert_eq!(b.mitotic_index, 0.5);
    // No records: no divisions, the initial cells throughout; no cells: index 0.
    let bins = mitotic_bins(&[], 4, 1, 3);
    assert!(
        bins.iter()
            .all(|b| b.divisions == 0 && b.cells_at_start == 4)
    );
    assert_eq!(mitotic_bins(&[r(1, 0, 0)], 1, 1, 2)[1].mitotic_index, 0.0);
}

/// `nx` by `ny` cells far apart (no contacts) in open space, inflated near division with a
/// pressure near the division's, no noise, isotropic planes: every cell divides at the same
/// early step.
fn free_grid(nx: usize, ny: usize) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = nx;
    c.layout.ny = ny;
    c.layout.spacing = 3.0;
    c.layout.scale = 1.5;
    c.growth.min_pressure = 63.1;
    c.domain.z.boundary = Boundary::Open;
    c.medium.noise = NoiseKind::None;
    c.division.plane = PlaneChoice::Isotropic;
    c.counting.enabled = true;
    c
}

/// The cell dividing grid of tests/dynamics.rs (four touching cells with noise).
fn touching_grid() -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = 2;
    c.layout.ny = 2;
    c.layout.spacing = 2.0;
    c.layout.scale = 1.56;
    c.medium.noise_sigma = 0.05;
    c.counting.enabled = true;
    c.counting.interval = 50;
    c
}

#[test]
fn a_run_s_bins_equal_a_count_of_its_division_events() {
    let config = touching_grid();
    let mut sim = Simulation::new(config.clone());
    for _ in 0..1200 {
        sim.step();
    }
    assert!(sim.events().len() >= 4, "the cells divided");
    let bins = sim.mitotic_bins();
    assert_eq!(bins.len(), 24);
    for b in &bins {
        let d = sim
            .events()
            .iter()
            .filter(|e| (b.step_start..=b.step_end).contains(&e.step))
            .count() as u64;
        let before = sim
            .events()
            .iter()
            .filter(|e| e.step < b.step_start)
            .count() as u64;
        // Each division adds one cell.
        assert_eq!((b.divisions, b.cells_at_start), (d, 4 + before), "{b:?}");
    }
    // Resumed from a state in the middle, the bins are the same.
    let mut first = Simulation::new(config);
    for _ in 0..600 {
        first.step();
    }
    let mut resumed = Simulation::restore(&first.state(), "memory").unwrap();
    for _ in 600..1200 {
        resumed.step();
    }
    assert_eq!(resumed.mitotic_bins(), bins);
    assert_eq!(resumed.count_records(), sim.count_records());
}

#[test]
fn internal_only_counts_the_divisions_whose_new_daughter_lies_inside_the_colony() {
    // 8 x 7 = 56 cells, 112 after the divisions: above the 50 under which every division
    // counts.
    let run = |f: f64| {
        let mut c = free_grid(8, 7);
        c.counting.internal_only = true;
        c.counting.radius_cutoff = f;
        let mut sim = Simulation::new(c);
        while sim.events().is_empty() {
            sim.step();
            assert!(sim.step_count() < 3000, "no division");
        }
        sim
    };
    let sim = run(0.6);
    assert_eq!(
        sim.events().len(),
        56,
        "every cell divides at the same step"
    );
    // The count here: the second daughters within 0.6 of the largest distance of a centre
    // from the mean centre, all taken after the division.
    let centres = sim.centres();
    let n = centres.len() as f64;
    let mean: Vec<f64> = (0..3)
        .map(|k| centres.iter().map(|c| c[k]).sum::<f64>() / n)
        .collect();
    let dist = |c: &[f64; 3]| {
        ((c[0] - mean[0]).powi(2) + (c[1] - mean[1]).powi(2) + (c[2] - mean[2]).powi(2)).sqrt()
    };
    let r_max = centres.iter().map(dist).fold(0.0, f64::max);
    let ids = sim.ids();
    let inside = sim
        .events()
        .iter()
        .filter(|e| {
            let c = ids.iter().position(|&i| i == e.daughters[1]).unwrap();
            dist(&centres[c]) <= 0.6 * r_max
        })
        .count() as u64;
    let rec = sim.count_records();
    assert_eq!(rec.len(), 1);
    assert_eq!(rec[0].cells, 112);
    assert_eq!(rec[0].divisions, inside);
    // The daughters at the grid's rim lie outside: excluded.
    assert!(inside > 0 && inside < 40, "{inside} of 56 inside");
    // With the whole radius every daughter is inside.
    assert_eq!(run(1.0).count_records()[0].divisions, 56);
    // Under 50 cells after the divisions (5 x 4 = 20 cells become 40) every division counts.
    let mut c = free_grid(5, 4);
    c.counting.internal_only = true;
    let mut sim = Simulation::new(c);
    while sim.events().is_empty() {
        sim.step();
    }
    assert_eq!(sim.count_records()[0].divisions, 20);
}

#[test]
fn counting_is_checked_and_off_by_default() {
    assert!(!Config::default().counting.enabled);
    assert!(!Config::default().to_toml().contains("counting"));
    let e = Config::from_toml("[counting]\nenabled = true\ninterval = 0\n", "c.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("counting.interval") && e.contains("from 1"),
        "{e}"
    );
    let e = Config::from_toml("[counting]\nradius_cutoff = 1.5\n", "c.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("counting.radius_cutoff") && e.contains("(0, 1]"),
        "{e}"
    );
    let e = Config::from_toml("[counting]\nintervall = 5\n", "c.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("interval"), "{e}");
    let c = Config::from_toml(
        "[run]\nsteps = 10\n[counting]\nenabled = true\ninterval = 20\n",
        "c.toml",
    )
    .unwrap();
    assert!(c.warnings().iter().any(|w| w.contains("no complete bin")));
    // Without counting no records are kept.
    let mut sim = Simulation::new(Config {
        counting: Default::default(),
        ..touching_grid()
    });
    for _ in 0..200 {
        sim.step();
    }
    assert!(sim.count_records().is_empty() && sim.cells() > 4);
}
