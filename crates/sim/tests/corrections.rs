//! The centre-of-mass corrections of `[corrections]`: the mean velocity removed to rounding,
//! the mean centre at the domain's centre, the same bits on any number of threads and across a
//! resume.

mod common;

use cellsim_sim::config::{AxisSection, Boundary, LayoutKind};
use cellsim_sim::{Config, Simulation};

/// Four inflated cells in the slab that divide at once, then grow with noise (the grid of
/// tests/dynamics.rs), between walls in x at [-3, 9] so that every axis but y has a middle.
fn dividing_grid(recentre: bool, remove: bool) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = 2;
    c.layout.ny = 2;
    c.layout.spacing = 2.0;
    c.layout.scale = 1.56;
    c.medium.noise_sigma = 0.05;
    c.domain.x = AxisSection {
        boundary: Boundary::Wall,
        lo: -3.0,
        hi: 9.0,
    };
    c.corrections.recentre = recentre;
    c.corrections.remove_mean_velocity = remove;
    c
}

fn largest_speed(sim: &Simulation) -> f64 {
    let n = sim.nodes();
    (0..n.len())
        .map(|i| n.vx[i].abs().max(n.vy[i].abs()).max(n.vz[i].abs()))
        .fold(0.0, f64::max)
}

/// The mean node velocity computed here, independently of the simulation's own sum: in
/// extended precision by pairs (Neumaier's compensated sum over every node).
fn mean_node_velocity(sim: &Simulation) -> [f64; 3] {
    let n = sim.nodes();
    let mut out = [0.0; 3];
    for (k, v) in [&n.vx, &n.vy, &n.vz].into_iter().enumerate() {
        let (mut s, mut comp) = (0.0f64, 0.0f64);
        for &x in v.iter() {
            let t = s + x;
            comp += if s.abs() >= x.abs() {
                (s - t) + x
            } else {
                (x - t) + s
            };
            s = t;
        }
        out[k] = (s + comp) / v.len() as f64;
    }
    out
}

#[test]
fn removing_the_mean_velocity_leaves_it_zero_to_rounding_after_every_step() {
    let mut on = Simulation::new(dividing_grid(false, true));
    let mut off = Simulation::new(dividing_grid(false, false));
    let mut largest_drift = 0.0f64;
    for _ in 0..300 {
        on.step();
        off.step();
        // Each cell's mean and the mean over cells are sums of 180 and N terms: the mean left
        // after the subtraction is bounded by (180 + N + 2) eps max|v| per component.
        let eps = f64::EPSILON;
        let tol = (180.0 + on.cells() as f64 + 2.0) * eps * largest_speed(&on);
        let u = mean_node_velocity(&on);
        assert!(
            u.iter().all(|c| c.abs() <= tol),
            "step {}: mean velocity {u:?} above {tol:e}",
            on.step_count()
        );
        let w = mean_node_velocity(&off);
        largest_drift = largest_drift.max(w.iter().fold(0.0f64, |m, c| m.max(c.abs())));
    }
    assert_eq!(on.cells(), 8, "every cell divided");
    // Without the correction the noise leaves a mean velocity far above that bound.
    let tol = 200.0 * f64::EPSILON * largest_speed(&off);
    assert!(
        largest_drift > 1e6 * tol,
        "the uncorrected run's mean velocity {largest_drift:e} is not far above rounding"
    );
}

#[test]
fn recentring_puts_the_mean_centre_at_the_domain_centre() {
    let config = dividing_grid(true, false);
    // x: between the walls at -3 and 9; y open: the mean of the initial centres (0, 0), (2, 0),
    // (0, 2), (2, 2); z: between the slab's walls at 0 and 1.8.
    let target = [3.0, 1.0, 0.9];
    let mut sim = Simulation::new(config.clone());
    assert_eq!(sim.recentre_target(), target);
    let check = |sim: &Simulation| {
        let s = sim.mean_centre();
        let largest = sim
            .centres()
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        // A translation rounds every coordinate once (eps/2 each) and the mean is a sum of N.
        let tol = (sim.cells() as f64 + 2.0) * f64::EPSILON * largest;
        for k in 0..3 {
            assert!(
                (s[k] - target[k]).abs() <= tol,
                "step {}: mean centre {s:?}, target {target:?} (tolerance {tol:e})",
                sim.step_count()
            );
        }
    };
    // Recentred before the first force evaluation: the grid starts 2 to the right.
    check(&sim);
    assert!((sim.centres()[0][0] - 2.0).abs() < 1e-12);
    let mut plain = Simulation::new(dividing_grid(false, false));
    for _ in 0..300 {
        sim.step();
        plain.step();
        check(&sim);
    }
    assert_eq!(sim.cells(), 8, "every cell divided");
    // Without it, the colony's mean moves away from the middle: the noise and the divisions
    // move it by more than rounding.
    let p = plain.mean_centre();
    assert!((p[1] - 1.0).abs() > 1e-9, "uncorrected mean {p:?}");
}

#[test]
fn corrections_give_the_same_bits_on_one_two_and_eight_threads_and_across_a_resume() {
    let config = dividing_grid(true, true);
    let run = |threads: usize| {
        common::on_threads(threads, || {
            let mut s = Simulation::new(config.clone());
            for _ in 0..300 {
                s.step();
            }
            common::bits(&s)
        })
    };
    let one = run(1);
    for t in [2, 8] {
        assert!(run(t) == one, "{t} threads differ from 1 thread");
    }
    // The corrections change the trajectory.
    let mut plain = Simulation::new(dividing_grid(false, false));
    for _ in 0..300 {
        plain.step();
    }
    assert!(common::bits(&plain) != one);
    // Stopped at a step where the cells divide (the first division happens within the first
    // 100 steps of this grid) and resumed: the same bits as straight through.
    let mut first = Simulation::new(config.clone());
    let mut divided_at = None;
    for _ in 0..300 {
        first.step();
        if first.cells() > 4 {
            divided_at = Some(first.step_count());
            break;
        }
    }
    let at = divided_at.expect("a division");
    let mut resumed = Simulation::restore(&first.state(), "memory").unwrap();
    for _ in at..300 {
        resumed.step();
    }
    assert!(
        common::bits(&resumed) == one,
        "a resume after step {at} differs"
    );
    // And a resume one step before it: the division step itself after the restore.
    let mut early = Simulation::new(config);
    for _ in 1..at {
        early.step();
    }
    let mut resumed = Simulation::restore(&early.state(), "memory").unwrap();
    for _ in (at - 1)..300 {
        resumed.step();
    }
    assert!(
        common::bits(&resumed) == one,
        "a resume before step {at} differs"
    );
}
