//! Apoptosis: how many cells start dying against the binomial law, the linear fall of a dying
//! cell's pressure, the removal of dying cells below the death volume, the same bits on any
//! number of threads, a resume across a removal, and nothing changed with apoptosis off.

mod common;

use std::collections::HashSet;

use cellsim_forces::{ForceBuffer, ForceField};
use cellsim_sim::config::{Boundary, LayoutKind, NoiseKind};
use cellsim_sim::simulation::starts_dying;
use cellsim_sim::{Config, Simulation};

/// A grid of `nx` by `ny` cells at rest in the slab, `spacing` apart, with apoptosis on from
/// the first step (start population 0) and division off.
fn grid(nx: usize, ny: usize, spacing: f64) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = nx;
    c.layout.ny = ny;
    c.layout.spacing = spacing;
    c.division.enabled = false;
    c.apoptosis.enabled = true;
    c.apoptosis.start_population = 0;
    c
}

#[test]
fn the_number_of_cells_that_start_dying_follows_the_binomial_law() {
    // 64 cells that never die (death volume 0) draw once a step until they start dying: after
    // S steps each is dying with probability p = 1 - (1 - r)^S, independently, so the count is
    // binomial(64, p). With r = 0.005 and S = 200, p = 0.6330, mean 40.5, standard deviation
    // 3.86; the tolerance is three of them. A rate applied twice a step (p = 0.866, mean 55.4)
    // or once per cell (p = 0.005) falls far outside.
    let (cells, steps, rate) = (64usize, 200u64, 0.005);
    let mut c = grid(8, 8, 2.5);
    c.medium.noise = NoiseKind::None;
    c.apoptosis.rate = rate;
    c.apoptosis.death_volume = 0.0;
    let mut sim = Simulation::new(c.clone());
    for _ in 0..steps {
        sim.step();
    }
    let dying = sim.dying().iter().filter(|&&d| d).count();
    let p = 1.0 - (1.0f64 - rate).powi(steps as i32);
    let (mean, sd) = (cells as f64 * p, (cells as f64 * p * (1.0 - p)).sqrt());
    assert!((mean - 40.5).abs() < 0.05 && (sd - 3.86).abs() < 0.01);
    assert!(
        (dying as f64 - mean).abs() <= 3.0 * sd,
        "{dying} dying cells, binomial mean {mean:.1} +- {sd:.2}"
    );
    // And exactly the cells whose own draws say so: cell `id` starts dying at the first step
    // whose draw is below the rate (no cell was removed or reordered).
    assert_eq!(sim.ids(), (0..cells as u64).collect::<Vec<_>>());
    for (k, &id) in sim.ids().iter().enumerate() {
        let expected = (1..=steps).any(|s| starts_dying(c.run.seed, s, id, rate));
        assert_eq!(sim.dying()[k], expected, "cell {id}");
    }
    assert!(sim.deaths().is_empty());
}

#[test]
fn a_dying_cell_loses_the_squeeze_rate_every_step_without_a_floor() {
    // Pressures that are sums of quarters are exact: a cell starts at 2, grows by 0.5 in step 1
    // (2.5), starts dying at the end of step 1 (rate 1), and loses 0.25 in every step after,
    // through 0 and below.
    let mut c = Config::default();
    c.medium.noise = NoiseKind::None;
    c.division.enabled = false;
    c.domain.z.boundary = Boundary::Open;
    c.growth.min_pressure = 2.0;
    c.growth.pressure_growth = 0.5;
    c.apoptosis.enabled = true;
    c.apoptosis.start_population = 0;
    c.apoptosis.rate = 1.0;
    c.apoptosis.squeeze_rate = 0.25;
    c.apoptosis.death_volume = 0.0;
    let mut sim = Simulation::new(c);
    sim.step();
    assert_eq!(sim.pressures(), [2.5]);
    assert_eq!(sim.dying(), [true]);
    for k in 2..=30u32 {
        sim.step();
        assert_eq!(
            sim.pressures()[0],
            2.5 - 0.25 * f64::from(k - 1),
            "step {k}"
        );
    }
    assert_eq!(sim.pressures()[0], -4.75);
    assert_eq!(sim.cells(), 1);
}

/// A 4 x 4 grid of touching cells with noise where a few cells start dying every few steps and
/// are removed at the next step's test (death volume 10, above any cell's volume).
fn dying_grid() -> Config {
    let mut c = grid(4, 4, 1.2);
    c.medium.noise_sigma = 0.05;
    c.apoptosis.rate = 0.01;
    c.apoptosis.death_volume = 10.0;
    c
}

#[test]
fn dying_cells_below_the_death_volume_are_removed_and_recorded() {
    let mut sim = Simulation::new(dying_grid());
    let mut seen: HashSet<u64> = sim.ids().iter().copied().collect();
    let mut removed: HashSet<u64> = HashSet::new();
    let mut removed_a_touching_cell = false;
    for _ in 0..150 {
        let before: Vec<u64> = sim.ids().to_vec();
        let dying_before: Vec<u64> = before
            .iter()
            .zip(sim.dying())
            .filter(|(_, d)| **d)
            .map(|(id, _)| *id)
            .collect();
        // Whether a cell about to be removed touches another (whose forces then change).
        removed_a_touching_cell |= sim.dying().iter().enumerate().any(|(k, &d)| {
            d && sim.field().pairs()[k]
                .iter()
                .any(|p| p.other != cellsim_forces::PINNED)
        });
        let deaths_before = sim.deaths().len();
        sim.step();
        let step = sim.step_count();
        // Every cell dying before the step (all below the death volume) is gone, recorded
        // in increasing id at this step.
        let new: Vec<_> = sim.deaths()[deaths_before..].to_vec();
        let mut gone: Vec<u64> = new.iter().map(|d| d.id).collect();
        assert!(new.iter().all(|d| d.step == step));
        assert!(gone.is_sorted());
        gone.sort_unstable();
        assert_eq!(gone, dying_before, "step {step}");
        removed.extend(gone.iter().copied());
        // The survivors keep their order; the arrays agree; ids are unique and never back.
        let survivors: Vec<u64> = before
            .iter()
            .copied()
            .filter(|id| !gone.contains(id))
            .collect();
        assert_eq!(sim.ids(), survivors);
        let n = sim.cells();
        assert_eq!(n, before.len() - gone.len());
        assert_eq!(
            (
                sim.pressures().len(),
                sim.centres().len(),
                sim.parents().len()
            ),
            (n, n, n)
        );
        assert_eq!((sim.dying().len(), sim.nodes().len()), (n, n * 180));
        let [fc, fd] = sim.dynamics().stored_forces();
        assert_eq!((fc.fx.len(), fd.fz.len()), (n * 180, n * 180));
        assert_eq!(sim.dynamics().random_forces().fy.len(), n * 180);
        assert!(sim.ids().iter().all(|id| !removed.contains(id)));
        seen.extend(sim.ids().iter().copied());
        assert_eq!(sim.ids().iter().collect::<HashSet<_>>().len(), n);
        // The stored forces are those of the present cells: a fresh evaluation agrees.
        if !gone.is_empty() {
            let d = sim.dynamics();
            let mut fresh = ForceBuffer::default();
            fresh.resize(d.nodes().len());
            sim.field()
                .conservative(d.nodes(), d.centres(), d.pressures(), &mut fresh);
            let worst = (0..fresh.fx.len())
                .map(|i| {
                    (fresh.fx[i] - fc.fx[i])
                        .abs()
                        .max((fresh.fz[i] - fc.fz[i]).abs())
                })
                .fold(0.0f64, f64::max);
            assert!(worst < 1e-9, "stored forces off by {worst} at step {step}");
        }
    }
    assert!(removed.len() >= 5, "{} removals", removed.len());
    assert!(sim.cells() >= 1, "a few cells are left");
    assert!(removed_a_touching_cell, "no removed cell had a contact");
    assert_eq!(sim.next_id(), 16, "no id given again");
    assert_eq!(seen.len(), 16);
}

#[test]
fn one_two_and_eight_threads_give_identical_bits_with_apoptosis() {
    // Dividing cells (the dividing grid of tests/dynamics.rs) that also die.
    let mut c = grid(2, 2, 2.0);
    c.layout.scale = 1.56;
    c.division.enabled = true;
    c.medium.noise_sigma = 0.05;
    c.apoptosis.rate = 0.004;
    c.apoptosis.death_volume = 10.0;
    let run = |threads: usize| {
        common::on_threads(threads, || {
            let mut s = Simulation::new(c.clone());
            for _ in 0..300 {
                s.step();
            }
            (
                common::bits(&s),
                s.ids().to_vec(),
                s.deaths().to_vec(),
                s.state(),
            )
        })
    };
    let one = run(1);
    assert!(!one.2.is_empty(), "cells died");
    assert!(one.3.events.len() >= 4, "cells divided");
    for t in [2, 8] {
        let other = run(t);
        assert_eq!(other.1, one.1);
        assert_eq!(other.2, one.2);
        assert!(other.0 == one.0, "{t} threads differ from 1 thread");
        assert!(other.3 == one.3, "{t} threads: another state");
    }
}

#[test]
fn a_resume_before_a_removal_gives_the_bits_of_the_uninterrupted_run() {
    let c = dying_grid();
    let mut straight = Simulation::new(c.clone());
    let mut first = Simulation::new(c);
    // Up to a step after which some cell is dying and due for removal in the next step.
    let mut at = 0;
    while !first.dying().contains(&true) {
        first.step();
        straight.step();
        at += 1;
        assert!(at < 500, "no cell started dying");
    }
    let state = first.state();
    assert!(state.dying.contains(&true) && state.apoptosis.started);
    let mut resumed = Simulation::restore(&state, "memory").unwrap();
    assert_eq!(resumed.state(), state);
    let deaths_at_checkpoint = straight.deaths().len();
    for _ in 0..60 {
        straight.step();
        resumed.step();
    }
    assert!(
        straight.deaths().len() > deaths_at_checkpoint,
        "a removal after the resume"
    );
    assert_eq!(straight.deaths()[deaths_at_checkpoint].step, at + 1);
    assert!(common::bits(&resumed) == common::bits(&straight));
    assert_eq!(resumed.state(), straight.state());
}

#[test]
fn with_apoptosis_off_the_run_and_its_configuration_are_unchanged() {
    // The section is off by default and left out of the written configuration, so a file
    // written before it existed reads and writes the same.
    let c = Config::default();
    assert!(!c.apoptosis.enabled);
    assert!(!c.to_toml().contains("apoptosis"));
    // Its parameters alone change nothing while it is off.
    let mut off = c.clone();
    off.apoptosis.rate = 1.0;
    off.apoptosis.death_volume = 100.0;
    off.apoptosis.start_population = 0;
    assert!(off.to_toml().contains("[apoptosis]"));
    let run = |c: &Config| {
        let mut s = Simulation::new(c.clone());
        for _ in 0..50 {
            s.step();
        }
        s
    };
    let (a, b) = (run(&c), run(&off));
    assert!(common::bits(&a) == common::bits(&b));
    assert!(b.deaths().is_empty() && !b.dying().contains(&true));
    assert!(b.state().dying.is_empty() && b.state().apoptosis.is_empty());
}

#[test]
fn apoptosis_values_out_of_range_are_refused_with_the_key() {
    for (key, text) in [
        ("apoptosis.rate", "rate = 1.5"),
        ("apoptosis.rate", "rate = -0.1"),
        ("apoptosis.squeeze_rate", "squeeze_rate = 0.0"),
        ("apoptosis.squeeze_rate", "squeeze_rate = -0.005"),
        ("apoptosis.death_volume", "death_volume = -1.0"),
    ] {
        let e = Config::from_toml(&format!("[apoptosis]\n{text}\n"), "a.toml").unwrap_err();
        assert!(e.to_string().contains(key), "{key}: {e}");
    }
    let e = Config::from_toml("[apoptosis]\nrates = 0.1\n", "a.toml").unwrap_err();
    assert!(e.to_string().contains("apoptosis.rate"), "{e}");
    let mut c = Config::default();
    c.apoptosis.enabled = true;
    c.growth.pressure_growth = 0.0;
    assert!(c.warnings().iter().any(|w| w.contains("apoptosis")));
}

#[test]
fn a_colony_whose_every_cell_died_keeps_stepping() {
    let mut c = Config::default();
    c.apoptosis.enabled = true;
    c.apoptosis.start_population = 0;
    c.apoptosis.rate = 1.0;
    c.apoptosis.death_volume = 10.0;
    let mut sim = Simulation::new(c);
    for _ in 0..5 {
        sim.step();
    }
    assert_eq!(sim.cells(), 0);
    assert_eq!(sim.deaths().len(), 1);
    assert_eq!(sim.deaths()[0].step, 2);
    let state = sim.state();
    let mut resumed = Simulation::restore(&state, "memory").unwrap();
    resumed.step();
    assert_eq!(resumed.cells(), 0);
}
