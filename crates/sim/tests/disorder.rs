//! Pins in a running simulation: they never move, the linear configuration is periodic across
//! its seam, replicates are reproducible from the master seed, and bad `[disorder]` input is an
//! error naming the key.

use cellsim_sim::config::Boundary;
use cellsim_sim::ensemble::{replicate_config, replicate_seed};
use cellsim_sim::{Config, Simulation, presets};

fn small_linear() -> Config {
    let mut c = presets::linear(12.5, 14.0, presets::WEAK, 0.10, 0.1);
    c.run.steps = 60;
    c
}

#[test]
fn pins_never_move_and_cells_feel_them() {
    let mut config = small_linear();
    config.disorder.density = 0.3;
    let mut with = Simulation::try_new(config.clone()).unwrap();
    let before: Vec<[u64; 3]> = with
        .pin_centres()
        .iter()
        .map(|c| c.map(f64::to_bits))
        .collect();
    assert_eq!(before.len(), config.pin_count());
    assert_eq!(before.len(), (0.3f64 * 12.5 * 14.0).round() as usize);
    for _ in 0..60 {
        with.step();
    }
    let after: Vec<[u64; 3]> = with
        .pin_centres()
        .iter()
        .map(|c| c.map(f64::to_bits))
        .collect();
    assert_eq!(before, after, "pin centres must stay bit-identical");
    // Every pair with a pin refers to the shared shape at a fixed centre: recompute each pair's
    // pin node from the cell node and check it is a node of the rest shape at a pin centre.
    let pins = with.pins().unwrap();
    let shape = pins.shape();
    let n = with.nodes();
    let mut pin_pairs = 0;
    for (c, pairs) in with.field().pairs().iter().enumerate() {
        for p in pairs.iter().filter(|p| p.other == cellsim_forces::PINNED) {
            let i = c * 180 + p.node as usize;
            let x = [n.x[i] - p.d[0], n.y[i] - p.d[1], n.z[i] - p.d[2]];
            let ok = pins.centres().iter().any(|cc| {
                shape.iter().any(|o| {
                    (0..3).all(|k| {
                        let mut d = x[k] - (cc[k] + o[k]);
                        if k == 0 {
                            d -= 12.5 * (d / 12.5).round();
                        }
                        d.abs() < 1e-9
                    })
                })
            });
            assert!(ok, "pair partner {x:?} is not a pin node");
            pin_pairs += 1;
        }
    }
    assert!(pin_pairs > 0, "the dense substrate must touch the line");
}

#[test]
fn pins_avoid_the_initial_line_and_lie_in_the_slab_mid_plane() {
    let config = small_linear();
    let sim = Simulation::try_new(config.clone()).unwrap();
    let cells = config.initial_centres();
    for p in sim.pin_centres() {
        assert_eq!(p[2], 0.9);
        assert!(p[1] >= 0.6725 && p[1] <= 14.0 - 0.6725);
        for c in &cells {
            let mut dx = p[0] - c[0];
            dx -= 12.5 * (dx / 12.5).round();
            let d = (dx * dx + (p[1] - c[1]).powi(2)).sqrt();
            assert!(d >= 1.145);
        }
    }
}

#[test]
fn a_cell_crossing_the_seam_interacts_across_it() {
    // Two cells touching across x = 0 of a periodic axis: one just inside the upper end, one
    // just inside the lower end, 1.2 apart through the seam.
    let mut c = presets::linear(20.0, 10.0, presets::STRONG, 0.0, 0.01);
    c.layout.count = 2;
    c.layout.origin = [19.4, 5.0, 0.9];
    c.layout.spacing = 1.2;
    let mut sim = Simulation::try_new(c).unwrap();
    sim.step();
    // The second cell started at x = 20.6 and was wrapped to 0.6.
    let x1 = sim.centres()[1][0];
    assert!(x1 < 1.0, "the cell beyond the seam must be wrapped ({x1})");
    let across = sim.field().pairs()[0]
        .iter()
        .filter(|p| p.other != cellsim_forces::PINNED && p.other as usize / 180 == 1)
        .count();
    assert!(across > 0, "contacts across the seam");
    // The pair evolves across the seam exactly as the same pair in the middle of the box.
    let mut c = presets::linear(20.0, 10.0, presets::STRONG, 0.0, 0.01);
    c.layout.count = 2;
    c.layout.origin = [9.4, 5.0, 0.9];
    c.layout.spacing = 1.2;
    let mut inner = Simulation::try_new(c).unwrap();
    inner.step();
    for _ in 0..200 {
        sim.step();
        inner.step();
    }
    let gap = |s: &Simulation| (s.centres()[1][0] - s.centres()[0][0]).rem_euclid(20.0);
    assert!(
        (gap(&sim) - 1.2).abs() > 0.05,
        "the cells must push each other ({})",
        gap(&sim)
    );
    assert!(
        (gap(&sim) - gap(&inner)).abs() < 1e-9,
        "{} vs {}",
        gap(&sim),
        gap(&inner)
    );
}

#[test]
fn replicates_are_reproducible_from_the_master_seed() {
    let master = small_linear();
    let seeds: Vec<u64> = (0..4).map(|k| replicate_seed(master.run.seed, k)).collect();
    assert_eq!(
        seeds,
        (0..4)
            .map(|k| replicate_seed(master.run.seed, k))
            .collect::<Vec<_>>()
    );
    let mut sorted = seeds.clone();
    sorted.dedup();
    assert_eq!(sorted.len(), 4);
    assert!(seeds.iter().all(|s| *s <= i64::MAX as u64));
    let run = |k: u64| {
        let mut s = Simulation::try_new(replicate_config(&master, k)).unwrap();
        for _ in 0..20 {
            s.step();
        }
        (s.pin_centres().to_vec(), s.nodes().x.clone())
    };
    let a = run(1);
    assert_eq!(a, run(1));
    let b = run(2);
    assert_ne!(a.0, b.0, "each replicate has its own disorder");
    // Round trip through TOML keeps the replicate identical.
    let c = replicate_config(&master, 1);
    assert_eq!(Config::from_toml(&c.to_toml(), "x").unwrap(), c);
}

#[test]
fn bad_disorder_input_names_the_key() {
    let e = Config::from_toml("[disorder]\nplacement = \"clumpy\"\n", "f.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("f.toml")
            && e.contains("`disorder.placement`")
            && e.contains("expected one of `none`, `uniform`, `gradient`"),
        "{e}"
    );
    let mut c = small_linear();
    c.disorder.density = 0.9;
    let e = c.validate("f.toml").unwrap_err().to_string();
    assert!(e.contains("disorder.density") && e.contains("cover"), "{e}");
    let mut c = small_linear();
    c.domain.y.boundary = Boundary::Open;
    let e = c.validate("f.toml").unwrap_err().to_string();
    assert!(e.contains("domain.y.boundary"), "{e}");
    let e = Config::from_toml("[disorder]\ndensty = 0.1\n", "f.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("disorder.density"), "{e}");
}

#[test]
fn every_preset_is_valid_and_the_paper_counts_match() {
    for p in presets::all() {
        p.config.validate(&p.name).unwrap();
        assert!(p.core_hours() > 0.0);
    }
    let count = |n: &str| presets::find(n).unwrap().config.pin_count();
    assert_eq!(count("linear-weak-low"), 60_000);
    assert_eq!(count("linear-weak-high"), 72_000);
    assert_eq!(count("linear-strong"), 18_000);
    assert_eq!(count("radial-weak"), 51_200);
    assert_eq!(count("radial-strong"), 4_800);
    assert_eq!(count("radial-weak-high"), 76_800);
    let l = presets::find("linear-weak-low").unwrap().config;
    assert_eq!(l.initial_centres().len(), 240);
    let r = presets::find("radial-weak").unwrap().config;
    assert_eq!(r.initial_centres(), vec![[400.0, 400.0, 0.9]]);
}
