//! Lees–Edwards shear (`domain.shear_rate`): cells moved across the sheared faces take their
//! images' places and velocities, a periodic tissue develops the linear velocity profile of
//! simple shear, and sheared runs give the same bits on any number of threads and across a
//! resume.

mod common;

use cellsim_sim::config::{AxisSection, Boundary, LayoutKind, NoiseKind, PinPlacement};
use cellsim_sim::{Config, Simulation};

fn periodic(hi: f64) -> AxisSection {
    AxisSection {
        boundary: Boundary::Periodic,
        lo: 0.0,
        hi,
    }
}

/// One cell in a box periodic along x and y (`lx` by `ly`), the slab's walls along z, sheared at
/// `rate`, without noise or growth.
fn one_cell(rate: f64, lx: f64, ly: f64, origin: [f64; 3]) -> Config {
    let mut c = Config::default();
    c.domain.x = periodic(lx);
    c.domain.y = periodic(ly);
    c.domain.shear_rate = rate;
    c.medium.noise = NoiseKind::None;
    c.growth.pressure_growth = 0.0;
    c.division.enabled = false;
    c.layout.origin = origin;
    c
}

/// The simulation of `config` restored at step `step` with every node's velocity `v`.
fn moving(config: Config, step: u64, v: [f64; 3]) -> Simulation {
    let mut state = Simulation::new(config).state();
    state.step = step;
    for (a, vel) in [
        &mut state.nodes.vx,
        &mut state.nodes.vy,
        &mut state.nodes.vz,
    ]
    .into_iter()
    .enumerate()
    {
        vel.iter_mut().for_each(|x| *x = v[a]);
    }
    Simulation::restore(&state, "test").expect("a valid state")
}

/// A cell whose centre leaves the box through an x face is moved by `-m L_x` along x and
/// `-m offset` along y, keeps its shape, and has `-m γ̇ L_x` added to its y velocities: the
/// same step of the same cell without shear, moved so, to the bit.
#[test]
fn a_cell_across_the_sheared_faces_takes_its_images_place_and_velocity() {
    let (lx, ly, rate) = (6.0, 5.0, 0.3);
    let step = 12_345;
    for (m, x0, vx) in [(1.0, lx - 1e-4, 2.0), (-1.0, 1e-4, -2.0)] {
        let origin = [x0, 2.5, 0.9];
        let mut sheared = moving(one_cell(rate, lx, ly, origin), step, [vx, 0.1, 0.0]);
        let mut plain = moving(one_cell(0.0, lx, ly, origin), step, [vx, 0.1, 0.0]);
        sheared.step();
        plain.step();
        let t = (step + 1) as f64 * 1e-4;
        let offset = (rate * lx * t).rem_euclid(ly);
        let velocity = rate * lx;
        let shear = sheared.field().shear().expect("sheared");
        assert_eq!((shear.offset, shear.velocity), (offset, velocity));
        assert!(offset > 0.5, "a sizeable offset ({offset})");
        // Without shear the cell is moved by -m L_x alone.
        let (s, p) = (sheared.nodes(), plain.nodes());
        assert!(p.x.iter().all(|&x| (0.0 - 0.9..lx + 0.9).contains(&x)));
        assert_eq!(s.x, p.x, "m = {m}: the same move along x");
        assert_eq!(s.z, p.z);
        assert_eq!(s.vx, p.vx);
        assert_eq!(s.vz, p.vz);
        let centre_y = sheared.centres()[0][1];
        assert!((0.0..ly).contains(&centre_y), "wrapped along y: {centre_y}");
        let wrap = if p.y[0] - m * offset + 1.0 < 0.0 {
            ly
        } else {
            0.0
        };
        for i in 0..s.len() {
            assert_eq!(s.y[i], p.y[i] + -m * offset + wrap, "node {i}");
            assert_eq!(s.vy[i], p.vy[i] + -m * velocity, "node {i}");
            // The shape: every node where it is relative to the centre.
            let rel = |n: &cellsim_forces::Nodes, c: [f64; 3], i: usize| {
                [n.x[i] - c[0], n.y[i] - c[1], n.z[i] - c[2]]
            };
            let (a, b) = (
                rel(s, sheared.centres()[0], i),
                rel(p, plain.centres()[0], i),
            );
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-12, "node {i}: {a:?} against {b:?}");
            }
        }
        // The stored forces are those of the new velocities: the medium's drag, in the lab
        // frame, on the image's velocity.
        let drag = sheared.config().medium.drag;
        let [_, fd] = sheared.dynamics().stored_forces();
        let [_, fd_plain] = plain.dynamics().stored_forces();
        for i in 0..s.len() {
            let expect = fd_plain.fy[i] + drag * m * velocity;
            assert!(
                (fd.fy[i] - expect).abs() < 1e-9,
                "node {i}: {} against {expect}",
                fd.fy[i]
            );
        }
        sheared.step();
        assert!(sheared.find_blow_up(100.0).is_none());
    }
}

/// A monolayer filling a box periodic along x and y: `nx` columns of `ny` cells.
fn tissue(nx: usize, ny: usize, spacing: f64, rate: f64) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = nx;
    c.layout.ny = ny;
    c.layout.spacing = spacing;
    c.layout.scale = 1.45;
    c.layout.origin = [0.5 * spacing, 0.5 * spacing, 0.9];
    c.domain.x = periodic(nx as f64 * spacing);
    c.domain.y = periodic(ny as f64 * spacing);
    c.domain.shear_rate = rate;
    c
}

/// The mean y velocity of each cell and its centre's x.
fn profile(sim: &Simulation) -> Vec<(f64, f64)> {
    let n = sim.nodes();
    (0..sim.cells())
        .map(|c| {
            let r = cellsim_forces::Nodes::range(c);
            let vy = n.vy[r.clone()].iter().sum::<f64>() / r.len() as f64;
            (sim.centres()[c][0], vy)
        })
        .collect()
}

/// Least-squares line `v = a + b x` through the points, and its R².
fn fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx = points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let sxy = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>();
    let syy = points.iter().map(|p| (p.1 - my).powi(2)).sum::<f64>();
    let b = sxy / sxx;
    (my - b * mx, b, sxy * sxy / (sxx * syy))
}

/// Simple shear of a tissue: without the medium's drag (which would hold every cell back in the
/// lab frame) and without noise, growth or division, four columns of cells filling a sheared
/// box (two cells each) reach a steady state whose y velocity grows linearly with x at the
/// shear rate, the momentum carried across the faces by the friction alone (it is reached in
/// some 5,000 steps; 8,000 are run). Every interface between columns
/// (the one across the faces among them) is alike, so the velocity steps between columns are
/// equal and add up to `γ̇ L_x` over the period: the slope of the cells' mean velocities against
/// their centres is `γ̇`. Checked: the fitted slope within 2% of `γ̇`, R² above 0.999, the
/// columns' mean velocities increasing with x, and the early response of the right sign (the
/// column at the upper face dragged along +y by the images of the first, the first along -y).
#[test]
fn a_sheared_tissue_develops_a_linear_velocity_profile() {
    let rate = 0.05;
    let mut c = tissue(4, 2, 1.6, rate);
    c.medium.drag = 0.0;
    c.medium.noise = NoiseKind::None;
    c.growth.pressure_growth = 0.0;
    c.division.enabled = false;
    let lx = c.domain.x.hi;
    let mut sim = Simulation::new(c);
    let column = |x: f64| ((x / 1.6).floor() as usize).min(3);
    let column_means = |sim: &Simulation| {
        let mut sum = [0.0; 4];
        let mut count = [0.0; 4];
        for (x, v) in profile(sim) {
            sum[column(x.rem_euclid(lx))] += v;
            count[column(x.rem_euclid(lx))] += 1.0;
        }
        std::array::from_fn::<f64, 4, _>(|k| sum[k] / count[k])
    };
    for _ in 0..200 {
        sim.step();
    }
    let early = column_means(&sim);
    assert!(
        early[3] > 0.0 && early[0] < 0.0,
        "the faces' columns dragged along the images' motion: {early:?}"
    );
    for _ in 200..8_000 {
        sim.step();
    }
    assert!(sim.find_blow_up(100.0).is_none());
    let pairs: usize = sim.field().pairs().iter().map(Vec::len).sum();
    assert!(
        pairs > 1500,
        "the tissue holds together ({pairs} contact pairs)"
    );
    let points = profile(&sim);
    let (_, slope, r2) = fit(&points);
    let means = column_means(&sim);
    assert!(
        means.windows(2).all(|w| w[1] > w[0]),
        "the columns' velocities increase with x: {means:?}"
    );
    assert!(
        (slope - rate).abs() < 0.02 * rate,
        "slope {slope} against the shear rate {rate} (R² {r2})"
    );
    assert!(r2 > 0.999, "R² {r2} of the line through {points:?}");
}

/// A sheared, growing, dividing tissue with noise.
fn sheared_dividing() -> Config {
    let mut c = tissue(3, 3, 2.0, 1.0);
    c.layout.scale = 1.56;
    c.medium.noise_sigma = 0.05;
    c
}

#[test]
fn sheared_runs_give_the_same_bits_on_1_2_and_8_threads() {
    let run = |threads| {
        common::on_threads(threads, || {
            let mut sim = Simulation::new(sheared_dividing());
            for _ in 0..250 {
                sim.step();
            }
            (common::bits(&sim), sim.cells())
        })
    };
    let (one, cells) = run(1);
    assert!(cells > 9, "divisions happened ({cells} cells)");
    assert_eq!(run(2).0, one);
    assert_eq!(run(8).0, one);
}

/// A run resumed from its state gives the uninterrupted run's bits, the offset growing before
/// and after the checkpoint by more than the contact list's largest skin (0.1).
#[test]
fn a_resumed_sheared_run_gives_the_uninterrupted_bits() {
    let mut straight = Simulation::new(sheared_dividing());
    let mut first = Simulation::new(sheared_dividing());
    for _ in 0..150 {
        straight.step();
        first.step();
    }
    let offset = first.field().shear().unwrap().offset;
    assert!(offset > 0.08, "the offset has grown ({offset})");
    let mut resumed = Simulation::restore(&first.state(), "memory").unwrap();
    assert_eq!(resumed.field().shear(), first.field().shear());
    for _ in 0..150 {
        straight.step();
        resumed.step();
    }
    assert!(straight.cells() > 9, "divisions happened");
    let grown = straight.field().shear().unwrap().offset - offset;
    assert!(
        grown > 0.08,
        "the offset has grown after the checkpoint ({grown})"
    );
    assert_eq!(resumed.state(), straight.state());
    assert_eq!(common::bits(&resumed), common::bits(&straight));
}

/// `domain.shear_rate` needs x and y periodic and no pins, and a finite value.
#[test]
fn shear_needs_periodic_x_and_y_and_no_pins() {
    let base = tissue(3, 3, 2.0, 0.4).to_toml();
    let ok = Config::from_toml(&base, "t.toml").expect("valid");
    assert_eq!(ok.domain.shear_rate, 0.4);
    // Written back only when not 0.
    assert!(base.contains("shear_rate = 0.4"));
    assert!(!Config::default().to_toml().contains("shear_rate"));
    for (edit, words) in [
        (
            base.replace(
                "[domain.y]\nboundary = \"periodic\"",
                "[domain.y]\nboundary = \"wall\"",
            ),
            "domain.y.boundary is \"wall\"",
        ),
        (
            base.replace(
                "[domain.x]\nboundary = \"periodic\"",
                "[domain.x]\nboundary = \"open\"",
            ),
            "domain.x.boundary is \"open\"",
        ),
        (
            {
                let mut c = ok.clone();
                c.disorder.placement = PinPlacement::Uniform;
                c.disorder.count = 3;
                c.to_toml()
            },
            "pinned cells are not sheared",
        ),
        (
            base.replace("shear_rate = 0.4", "shear_rate = nan"),
            "finite",
        ),
    ] {
        assert_ne!(edit, base);
        let e = Config::from_toml(&edit, "t.toml").unwrap_err().to_string();
        assert!(e.contains("domain.shear_rate") && e.contains(words), "{e}");
    }
    let typo = base.replace("shear_rate", "shear_rat");
    let e = Config::from_toml(&typo, "t.toml").unwrap_err().to_string();
    assert!(e.contains("domain.shear_rate"), "{e}");
}

/// The example configuration parses, validates, is sheared, and steps.
#[test]
fn the_shear_example_is_a_valid_sheared_run() {
    let text = include_str!("../../../examples/shear.toml");
    let c = Config::from_toml(text, "examples/shear.toml").expect("a valid example");
    assert_eq!(c.domain.shear_rate, 0.05);
    assert!(c.warnings().is_empty(), "{:?}", c.warnings());
    let mut sim = Simulation::new(c);
    for _ in 0..20 {
        sim.step();
    }
    assert!(sim.field().shear().is_some());
    assert!(sim.find_blow_up(100.0).is_none());
}
