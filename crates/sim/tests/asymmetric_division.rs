//! Asymmetric division in a run (`division.asymmetric`): the daughters split the mother's
//! volume as the drawn fraction places the planes, and a symmetric division is the division of
//! before, bit for bit.

use cellsim_sim::config::{Boundary, LayoutKind, NoiseKind, PlaneChoice};
use cellsim_sim::{Config, Simulation};

/// Four cells inflated to near division, far apart in open space (no contacts), no noise,
/// isotropic planes: they divide at the same step, each about its own centre.
fn four_free_cells(asymmetric: bool) -> Config {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Grid;
    c.layout.nx = 2;
    c.layout.ny = 2;
    c.layout.spacing = 5.0;
    c.layout.scale = 1.5;
    c.domain.z.boundary = Boundary::Open;
    c.medium.noise = NoiseKind::None;
    c.division.plane = PlaneChoice::Isotropic;
    c.division.asymmetric = asymmetric;
    c
}

/// The share of a ball of radius `r` beyond a plane at distance `d` from its centre.
fn cap_share(r: f64, d: f64) -> f64 {
    (r - d) * (r - d) * (2.0 * r + d) / (4.0 * r * r * r)
}

#[test]
fn daughters_share_the_volume_as_the_drawn_fraction_places_the_planes() {
    let config = four_free_cells(true);
    let params = config.division_params();
    let mut sim = Simulation::new(config.clone());
    let mut volumes_before = Vec::new();
    while sim.events().is_empty() {
        volumes_before = sim.shapes().iter().map(|s| s.volume).collect();
        sim.step();
        assert!(sim.step_count() < 20_000, "no division");
    }
    assert_eq!(
        sim.events().len(),
        4,
        "the four cells divide at the same step"
    );
    let shapes = sim.shapes();
    let ids = sim.ids();
    let mut shares = Vec::new();
    for e in sim.events() {
        let a = params.asymmetry(config.run.seed, e.step, e.mother);
        let (h1, h2) = params.half_gaps(a);
        let v = |id: u64| shapes[ids.iter().position(|&i| i == id).unwrap()].volume;
        // The mother's volume is the last one before the division step (it moved little in
        // that step); her radius that of the ball of the same volume.
        let v0 = volumes_before[0];
        let r = (3.0 * v0 / (4.0 * std::f64::consts::PI)).cbrt();
        let (s1, s2) = (v(e.daughters[0]) / v0, v(e.daughters[1]) / v0);
        shares.push((a, s1, s2, cap_share(r, h1), cap_share(r, h2)));
    }
    for &(a, s1, s2, e1, e2) in &shares {
        // The cell is a polyhedron of 180 nodes near a sphere; tolerance as in the division
        // crate's test of the split, 0.003 on a share that moves by 0.16 over a in [0, 1).
        assert!(
            (s1 - e1).abs() < 0.003 && (s2 - e2).abs() < 0.003,
            "a = {a}: shares {s1}, {s2}, caps {e1}, {e2}"
        );
    }
    // The four fractions differ (keyed by the mother's id).
    let mut a: Vec<f64> = shares.iter().map(|s| s.0).collect();
    a.sort_by(f64::total_cmp);
    a.dedup();
    assert_eq!(a.len(), 4);
}

/// FNV-1a of the bits of every node's position and velocity and every centre.
fn hash(sim: &Simulation) -> u64 {
    let n = sim.nodes();
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for v in
        n.x.iter()
            .chain(&n.y)
            .chain(&n.z)
            .chain(&n.vx)
            .chain(&n.vy)
            .chain(&n.vz)
            .chain(sim.centres().iter().flatten())
    {
        for b in v.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

#[test]
fn a_symmetric_division_is_the_division_of_before_bit_for_bit() {
    let mut sym = Simulation::new(four_free_cells(false));
    let mut asym = Simulation::new(four_free_cells(true));
    while sym.events().is_empty() {
        sym.step();
        asym.step();
    }
    // The state right after the division, hashed by the code before asymmetric division
    // existed (commit 845c423, x86-64 Linux; the division planes use the C library's sine
    // and cosine, so another platform's library may round them differently).
    assert_eq!(sym.step_count(), 6715);
    assert_eq!(hash(&sym), 0x049f_9caf_a27f_2ab0);
    // Written out, `asymmetric = false` is the same configuration.
    let mut explicit = four_free_cells(false);
    explicit.division.asymmetric = false;
    assert_eq!(explicit, four_free_cells(false));
    assert!(!explicit.to_toml().contains("asymmetric"));
    // The asymmetric run differs from the division on.
    assert_ne!(hash(&sym), hash(&asym));
    assert!(
        four_free_cells(true)
            .to_toml()
            .contains("asymmetric = true")
    );
}
