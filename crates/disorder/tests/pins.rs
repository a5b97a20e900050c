//! Pins: placement statistics and hard core, exactness of the contact index, and the force a
//! cell feels from a pin against the force from an identical, immobile cell.

use std::sync::Arc;

use cellsim_disorder::{
    Gradient, HARD_CORE_DISTANCE, PinSet, Placement, PlacementError, Region, UniformHardCore,
};
use cellsim_forces::{
    Axis, CellSim3dField, Domain, ForceBuffer, ForceField, ForceParams, Nodes, PINNED, Pair,
    StaticContacts, minimum_image,
};
use cellsim_mesh::{CellMesh, Vec3};

fn dist(a: Vec3, b: Vec3, periods: [f64; 3]) -> f64 {
    let d: [f64; 3] = std::array::from_fn(|k| minimum_image(a[k] - b[k], periods[k]));
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

fn periodic_slab(lx: f64, ly: f64) -> Domain {
    Domain {
        axes: [
            Axis::Periodic { lo: 0.0, hi: lx },
            Axis::Wall { lo: 0.0, hi: ly },
            Axis::Wall { lo: 0.0, hi: 1.8 },
        ],
    }
}

#[test]
fn uniform_placement_has_a_hard_core_and_the_requested_density() {
    let (lx, ly) = (60.0, 100.0);
    let m = 0.6725;
    let region = Region::new([0.0, m, 0.9], [lx, ly - m, 0.9], [true, false, false]);
    // Initial line of cells at y = 1.25.
    let avoid: Vec<Vec3> = (0..24)
        .map(|k| [1.25 + 2.5 * k as f64, 1.25, 0.9])
        .collect();
    let density = 0.10;
    let n = (density * lx * ly) as usize;
    let pins = UniformHardCore::new(n).place(&region, &avoid, 11).unwrap();
    assert_eq!(pins.len(), n);
    let periods = [lx, 0.0, 0.0];
    for (i, a) in pins.iter().enumerate() {
        assert!(a[0] >= 0.0 && a[0] < lx && a[1] >= m && a[1] <= ly - m && a[2] == 0.9);
        for b in &pins[i + 1..] {
            assert!(dist(*a, *b, periods) >= HARD_CORE_DISTANCE, "{a:?} {b:?}");
        }
        for c in &avoid {
            assert!(dist(*a, *c, periods) >= HARD_CORE_DISTANCE);
        }
    }
    // Counts in 10 strips along y: Poisson-like fluctuations, chi^2 per degree of freedom
    // well below 3 (a clumped or shifted placement fails this).
    let mut strips = [0usize; 10];
    for p in &pins {
        strips[(((p[1] - m) / (ly - 2.0 * m)) * 10.0).min(9.0) as usize] += 1;
    }
    let expected = n as f64 / 10.0;
    let chi2: f64 = strips
        .iter()
        .map(|&c| (c as f64 - expected).powi(2) / expected)
        .sum();
    assert!(chi2 / 9.0 < 3.0, "strips {strips:?}, chi2 {chi2}");
    // Same seed, same pins; another seed, other pins.
    assert_eq!(
        pins,
        UniformHardCore::new(n).place(&region, &avoid, 11).unwrap()
    );
    assert_ne!(
        pins,
        UniformHardCore::new(n).place(&region, &avoid, 12).unwrap()
    );
}

#[test]
fn pins_wrap_across_a_periodic_seam_without_overlap() {
    let region = Region::new([0.0, 0.0, 0.9], [6.0, 6.0, 0.9], [true, true, false]);
    let pins = UniformHardCore::new(14).place(&region, &[], 3).unwrap();
    for (i, a) in pins.iter().enumerate() {
        for b in &pins[i + 1..] {
            assert!(dist(*a, *b, [6.0, 6.0, 0.0]) >= HARD_CORE_DISTANCE);
        }
    }
}

#[test]
fn an_impossible_density_is_an_error_not_a_hang() {
    let region = Region::new([0.0, 0.0, 0.9], [5.0, 5.0, 0.9], [false; 3]);
    let err = UniformHardCore::new(100)
        .place(&region, &[], 1)
        .unwrap_err();
    assert!(
        matches!(err, PlacementError::TooDense { requested: 100, .. }),
        "{err}"
    );
}

#[test]
fn a_count_beyond_memory_is_an_error_not_a_panic() {
    // 2e9 by 2e9 at density 0.1: 4e17 pins, whose centres alone would not fit in an address
    // space.
    let region = Region::new([-1e9, -1e9, 0.9], [1e9, 1e9, 0.9], [false; 3]);
    let count = 400_000_000_000_000_000usize;
    for rule in [
        Box::new(UniformHardCore::new(count)) as Box<dyn Placement>,
        Box::new(Gradient {
            count,
            min_distance: HARD_CORE_DISTANCE,
            axis: 1,
            start_weight: 1.0,
            end_weight: 2.0,
        }),
    ] {
        let e = rule.place(&region, &[], 1).unwrap_err();
        assert!(
            matches!(&e, PlacementError::Invalid(m) if m.contains("do not fit in memory")),
            "{e}"
        );
    }
}

#[test]
fn a_gradient_puts_more_pins_where_the_weight_is_higher() {
    let region = Region::new([0.0, 0.0, 0.9], [40.0, 100.0, 0.9], [true, false, false]);
    let g = Gradient {
        count: 400,
        min_distance: HARD_CORE_DISTANCE,
        axis: 1,
        start_weight: 0.0,
        end_weight: 1.0,
    };
    let pins = g.place(&region, &[], 5).unwrap();
    let upper = pins.iter().filter(|p| p[1] > 50.0).count();
    // Linear weight 0 -> 1: three quarters of the pins in the upper half (sd ~ 9).
    assert!((upper as f64 - 300.0).abs() < 40.0, "{upper}");
}

#[test]
fn the_index_finds_exactly_the_pairs_of_brute_force() {
    let mesh = CellMesh::c180();
    let (lx, ly) = (12.0, 15.0);
    let domain = periodic_slab(lx, ly);
    let region = Region::new(
        [0.0, 0.6725, 0.9],
        [lx, ly - 0.6725, 0.9],
        [true, false, false],
    );
    let centres = UniformHardCore::new(60).place(&region, &[], 9).unwrap();
    let pins = PinSet::new(&mesh, centres.clone(), domain, 0.3);
    let periods = domain.periods();
    let mut rng = cellsim_random::stream(4, cellsim_random::Purpose::Placement, 0, 0);
    let mut found = 0;
    for q in 0..3000 {
        let u = |r: &mut _| cellsim_random::uniform(r);
        // Queries near pin surfaces (most) and anywhere, including beyond the seam.
        let p: Vec3 = if q % 3 == 0 {
            [
                -1.0 + (lx + 2.0) * u(&mut rng),
                -1.0 + (ly + 2.0) * u(&mut rng),
                1.8 * u(&mut rng),
            ]
        } else {
            let c = centres[q % centres.len()];
            let r = 0.35 + 0.6 * u(&mut rng);
            let t = std::f64::consts::TAU * u(&mut rng);
            let shift = if q % 2 == 0 { lx } else { 0.0 };
            [
                c[0] + r * t.cos() + shift,
                c[1] + r * t.sin(),
                0.9 + 0.5 * (u(&mut rng) - 0.5),
            ]
        };
        let mut got: Vec<Pair> = Vec::new();
        pins.pairs_near(7, p, 0.3, &domain, &mut got);
        let mut want: Vec<(u64, u64, u64)> = Vec::new();
        for c in &centres {
            for o in mesh.rest().positions() {
                let x = [c[0] + o[0], c[1] + o[1], c[2] + o[2]];
                let d = dist(p, x, periods);
                if d < 0.3 {
                    want.push((d.to_bits(), 0, 0));
                }
            }
        }
        let mut have: Vec<(u64, u64, u64)> = got
            .iter()
            .map(|g| {
                assert_eq!((g.node, g.other), (7, PINNED));
                let r = (g.d[0] * g.d[0] + g.d[1] * g.d[1] + g.d[2] * g.d[2]).sqrt();
                assert_eq!(r.to_bits(), g.r().to_bits());
                (g.r().to_bits(), 0, 0)
            })
            .collect();
        want.sort();
        have.sort();
        assert_eq!(have.len(), want.len(), "query {p:?}");
        for (h, w) in have.iter().zip(&want) {
            assert!((f64::from_bits(h.0) - f64::from_bits(w.0)).abs() < 1e-12);
        }
        found += have.len();
    }
    assert!(found > 1000, "queries must actually hit pins ({found})");
}

#[test]
fn memory_grows_with_pins_not_nodes() {
    let mesh = CellMesh::c180();
    let (lx, ly) = (600.0, 1000.0);
    let region = Region::new(
        [0.0, 0.6725, 0.9],
        [lx, ly - 0.6725, 0.9],
        [true, false, false],
    );
    let centres = UniformHardCore::new(60_000).place(&region, &[], 1).unwrap();
    let pins = PinSet::new(&mesh, centres, periodic_slab(lx, ly), 0.3);
    let per_pin = pins.heap_bytes() as f64 / 60_000.0;
    // 180 stored nodes would be 4320 bytes a pin.
    assert!(per_pin < 80.0, "{per_pin} bytes per pin");
    assert!(pins.grid_cells() <= 60_000);
}

/// Forces on cell A (conservative + dissipative, every node) next to a pin, and next to an
/// identical cell B at rest at the same place.
fn forces_on_a(
    centre_distance: f64,
) -> (ForceBuffer, ForceBuffer, ForceBuffer, ForceBuffer, usize) {
    let mesh = Arc::new(CellMesh::c180());
    let params = ForceParams {
        attraction_stiffness: 2000.0,
        ..ForceParams::default()
    };
    let domain = periodic_slab(20.0, 20.0);
    let a: Vec3 = [5.0, 10.0, 0.9];
    let b: Vec3 = [5.0 + centre_distance, 10.0, 0.9];
    let mut one = Nodes::default();
    one.push_cell(&mesh, a, 1.0);
    // Cell A moves (friction needs a relative velocity).
    for i in 0..one.len() {
        one.vx[i] = 0.3 + 0.001 * i as f64;
        one.vy[i] = -0.2;
        one.vz[i] = 0.05;
    }
    let mut two = one.clone();
    two.push_cell(&mesh, b, 1.0);
    let pins = PinSet::new(&mesh, vec![b], domain, params.attraction_range);
    let mut with_pin =
        CellSim3dField::new(mesh.clone(), params, domain).with_static_contacts(Arc::new(pins));
    let mut with_cell = CellSim3dField::new(mesh.clone(), params, domain);
    let c1 = one.centres();
    let c2 = two.centres();
    with_pin.prepare(&one, &c1);
    with_cell.prepare(&two, &c2);
    let contacts = with_pin.pairs()[0].len();
    assert_eq!(contacts, with_cell.pairs()[0].len());
    let mut f = [
        ForceBuffer::zeros(0),
        ForceBuffer::zeros(0),
        ForceBuffer::zeros(0),
        ForceBuffer::zeros(0),
    ];
    with_pin.conservative(&one, &c1, &[55.0], &mut f[0]);
    with_pin.dissipative(&one, &c1, &mut f[1]);
    with_cell.conservative(&two, &c2, &[55.0, 55.0], &mut f[2]);
    with_cell.dissipative(&two, &c2, &mut f[3]);
    let [a, b, c, d] = f;
    (a, b, c, d, contacts)
}

#[test]
fn a_cell_pressed_against_a_pin_feels_what_it_feels_against_a_fixed_cell() {
    // 1.05: overlapping shells (repulsion); 1.3: adhesion only.
    for distance in [1.05, 1.3] {
        let (pc, pd, cc, cd, contacts) = forces_on_a(distance);
        assert!(
            contacts > 5,
            "the cells must touch ({contacts} pairs at {distance})"
        );
        let mut largest: f64 = 0.0;
        for i in 0..180 {
            for (p, c) in [
                (pc.fx[i], cc.fx[i]),
                (pc.fy[i], cc.fy[i]),
                (pc.fz[i], cc.fz[i]),
                (pd.fx[i], cd.fx[i]),
                (pd.fy[i], cd.fy[i]),
                (pd.fz[i], cd.fz[i]),
            ] {
                assert!(
                    (p - c).abs() <= 1e-9 * (1.0 + c.abs()),
                    "node {i}: {p} vs {c}"
                );
                largest = largest.max(c.abs());
            }
        }
        assert!(largest > 0.0);
        // The contact actually contributes: without the pin the force differs.
        let mesh = Arc::new(CellMesh::c180());
        let mut alone = Nodes::default();
        alone.push_cell(&mesh, [5.0, 10.0, 0.9], 1.0);
        let mut field =
            CellSim3dField::new(mesh, ForceParams::default(), periodic_slab(20.0, 20.0));
        let c = alone.centres();
        field.prepare(&alone, &c);
        let mut f = ForceBuffer::zeros(0);
        field.conservative(&alone, &c, &[55.0], &mut f);
        let diff: f64 = (0..180).map(|i| (f.fx[i] - pc.fx[i]).abs()).sum();
        assert!(diff > 1e-3, "the pin must exert a force ({diff})");
    }
}
