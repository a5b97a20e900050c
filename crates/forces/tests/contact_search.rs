//! The node grid finds exactly the pairs a brute-force search finds.

use std::sync::Arc;

use cellsim_forces::*;
use cellsim_mesh::{CellMesh, NODES};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A random velocity, each component uniform in [-0.5, 0.5).
fn velocity(rng: &mut ChaCha8Rng) -> [f64; 3] {
    std::array::from_fn(|_| uniform(rng) - 0.5)
}

/// `cells` inflated cells in rows of `columns` at spacing 1.6 in the 1.8-thick slab, periodic
/// along x with period `period`, open along y.
fn cells_in_rows(mesh: &CellMesh, cells: usize, columns: usize, period: f64) -> (Domain, Nodes) {
    let domain = Domain {
        axes: [
            Axis::Periodic {
                lo: 0.0,
                hi: period,
            },
            Axis::Open,
            Axis::Wall { lo: 0.0, hi: 1.8 },
        ],
    };
    let mut nodes = Nodes::default();
    for k in 0..cells {
        let c = [1.6 * (k % columns) as f64, 1.6 * (k / columns) as f64, 0.9];
        nodes.push_cell(mesh, c, 1.45);
    }
    (domain, nodes)
}

fn brute_force(nodes: &Nodes, domain: &Domain, cut: f64) -> Vec<(u32, u32)> {
    let p = domain.periods();
    let mut out = Vec::new();
    for i in 0..nodes.len() {
        for j in 0..nodes.len() {
            if i / NODES == j / NODES {
                continue;
            }
            let dx = minimum_image(nodes.x[i] - nodes.x[j], p[0]);
            let dy = minimum_image(nodes.y[i] - nodes.y[j], p[1]);
            let dz = minimum_image(nodes.z[i] - nodes.z[j], p[2]);
            if dx * dx + dy * dy + dz * dz < cut * cut {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

fn grid_pairs(field: &CellSim3dField) -> Vec<(u32, u32)> {
    let mut out: Vec<(u32, u32)> = field
        .pairs()
        .iter()
        .enumerate()
        .flat_map(|(c, ps)| {
            ps.iter()
                .map(move |p| ((c * NODES) as u32 + p.node as u32, p.other))
        })
        .collect();
    out.sort();
    out
}

/// Random clusters of deformed, randomly placed cells, in open and periodic domains.
#[test]
fn grid_contacts_equal_brute_force_on_random_configurations() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let domains = [
        Domain::open(),
        Domain::slab(1.8),
        Domain {
            axes: [
                Axis::Periodic { lo: 0.0, hi: 4.0 },
                Axis::Open,
                Axis::Periodic { lo: -1.0, hi: 2.5 },
            ],
        },
        Domain {
            axes: [
                Axis::Periodic { lo: 0.0, hi: 5.3 },
                Axis::Periodic { lo: 0.0, hi: 4.1 },
                Axis::Periodic { lo: 0.0, hi: 3.7 },
            ],
        },
    ];
    let mut total = 0;
    for (trial, domain) in domains.iter().cycle().take(12).enumerate() {
        let cells = 3 + trial % 4;
        let mut nodes = Nodes::default();
        for _ in 0..cells {
            let c = [
                4.0 * uniform(&mut rng),
                4.0 * uniform(&mut rng),
                3.0 * uniform(&mut rng),
            ];
            nodes.push_cell(&mesh, c, 1.2 + 0.6 * uniform(&mut rng));
        }
        // Deform every node, including displacements that cross periodic faces.
        for i in 0..nodes.len() {
            nodes.x[i] += 0.3 * (uniform(&mut rng) - 0.5);
            nodes.y[i] += 0.3 * (uniform(&mut rng) - 0.5);
            nodes.z[i] += 0.3 * (uniform(&mut rng) - 0.5);
        }
        let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), *domain);
        field.prepare(&nodes, &nodes.centres());
        let mut expect = brute_force(&nodes, domain, 0.3);
        expect.sort();
        let got = grid_pairs(&field);
        assert_eq!(got, expect, "trial {trial} in {domain:?}");
        total += got.len();
        // Cached displacements and distances are the minimum-image ones.
        for (c, ps) in field.pairs().iter().enumerate() {
            for p in ps {
                let i = c * NODES + p.node as usize;
                let j = p.other as usize;
                let per = domain.periods();
                let d = [
                    minimum_image(nodes.x[i] - nodes.x[j], per[0]),
                    minimum_image(nodes.y[i] - nodes.y[j], per[1]),
                    minimum_image(nodes.z[i] - nodes.z[j], per[2]),
                ];
                assert_eq!(p.d, d);
                assert!(p.r() < 0.3);
            }
        }
    }
    assert!(
        total > 1000,
        "the configurations have contacts to find ({total})"
    );
}

/// Over a trajectory of moving nodes the reused candidate list keeps finding exactly the pairs a
/// brute-force search finds, and it is rebuilt only when nodes have moved by half the skin.
#[test]
fn verlet_candidates_stay_exact_while_nodes_move() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (domain, mut nodes) = cells_in_rows(&mesh, 6, 3, 5.0);
    let velocities: Vec<[f64; 3]> = (0..nodes.len()).map(|_| velocity(&mut rng)).collect();
    let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
    let mut fixed =
        CellSim3dField::new(mesh, ForceParams::default(), domain).with_skin(DEFAULT_SKIN);
    for step in 0..200 {
        for i in 0..nodes.len() {
            nodes.x[i] += 0.002 * velocities[i][0];
            nodes.y[i] += 0.002 * velocities[i][1];
            nodes.z[i] += 0.002 * velocities[i][2];
        }
        field.prepare(&nodes, &nodes.centres());
        fixed.prepare(&nodes, &nodes.centres());
        let mut expect = brute_force(&nodes, &domain, 0.3);
        expect.sort();
        assert_eq!(grid_pairs(&field), expect, "step {step}");
        // The adaptive skin hands out the very pairs of the fixed one, in the same order.
        assert_eq!(field.pairs(), fixed.pairs(), "step {step}");
    }
    // Nodes move at most 0.002 * sqrt(3) / 2 per step: a build with the smallest skin lasts at
    // least 14 steps; lists that short make the adaptive skin wider, so it builds fewer.
    assert!(
        fixed.list_builds() > 1 && fixed.list_builds() <= 200 / 14 + 1,
        "{} builds",
        fixed.list_builds()
    );
    assert!(
        field.list_builds() > 1 && field.list_builds() < fixed.list_builds(),
        "{} adaptive against {} fixed builds",
        field.list_builds(),
        fixed.list_builds()
    );
}

/// Divisions (a cell's nodes replaced, a cell appended) update the candidate list in place; the
/// pairs handed out are those of a full build, in its order, step by step.
#[test]
fn division_updates_hand_out_the_pairs_of_a_full_build() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (domain, mut nodes) = cells_in_rows(&mesh, 8, 4, 6.4);
    let mut velocities = Vec::new();
    let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
    let mut full = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
    for step in 0..100 {
        velocities.resize_with(nodes.len(), || velocity(&mut rng));
        for (i, v) in velocities.iter().enumerate() {
            nodes.x[i] += 0.002 * v[0];
            nodes.y[i] += 0.002 * v[1];
            nodes.z[i] += 0.002 * v[2];
        }
        field.prepare(&nodes, &nodes.centres());
        let divides = step % 4 == 3;
        if divides {
            // Cell `c` splits along a random direction in the plane: two smaller copies side
            // by side, the first in its slot, the second appended.
            let c = (rng.next_u64() % nodes.cells() as u64) as usize;
            let centre = nodes.centres()[c];
            let phi = std::f64::consts::TAU * uniform(&mut rng);
            let n = [phi.cos(), phi.sin(), 0.0];
            let r = Nodes::range(c);
            let shape: Vec<[f64; 3]> = r
                .clone()
                .map(|i| [nodes.x[i], nodes.y[i], nodes.z[i]])
                .collect();
            let daughter = |sign: f64| -> [Vec<f64>; 3] {
                std::array::from_fn(|a| {
                    shape
                        .iter()
                        .map(|p| centre[a] + 0.8 * (p[a] - centre[a]) + sign * 0.35 * n[a])
                        .collect()
                })
            };
            let (first, second) = (daughter(-1.0), daughter(1.0));
            nodes.x[r.clone()].copy_from_slice(&first[0]);
            nodes.y[r.clone()].copy_from_slice(&first[1]);
            nodes.z[r].copy_from_slice(&first[2]);
            nodes.x.extend_from_slice(&second[0]);
            nodes.y.extend_from_slice(&second[1]);
            nodes.z.extend_from_slice(&second[2]);
            for v in [&mut nodes.vx, &mut nodes.vy, &mut nodes.vz] {
                v.resize(nodes.x.len(), 0.0);
            }
            field.prepare_changed(&nodes, &nodes.centres(), &[c, nodes.cells() - 1]);
        }
        full.prepare(&nodes, &nodes.centres());
        if divides || step % 10 == 0 {
            let mut expect = brute_force(&nodes, &domain, 0.3);
            expect.sort();
            assert_eq!(grid_pairs(&field), expect, "step {step}");
        }
        assert_eq!(field.pairs(), full.pairs(), "step {step}");
    }
    assert_eq!(field.list_updates(), 25);
    assert!(
        field.list_builds() < full.list_builds(),
        "{} builds with updates, {} without",
        field.list_builds(),
        full.list_builds()
    );
}

/// A few fast cells among slow ones: the list goes stale through their motion alone and is
/// updated in place around them instead of rebuilt; the pairs handed out are, step by step,
/// those of a search of the grid at every step (and of the brute force where it is checked).
#[test]
fn a_few_fast_cells_update_the_list_in_place() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (domain, mut nodes) = cells_in_rows(&mesh, 64, 8, 12.8);
    // Slow jitter everywhere; cells 9 and 42 drift along their rows, through their neighbours.
    let mut velocities: Vec<[f64; 3]> = (0..nodes.len())
        .map(|_| velocity(&mut rng).map(|v| 0.0004 * v))
        .collect();
    for c in [9, 42] {
        for v in &mut velocities[Nodes::range(c)] {
            v[0] += if c == 9 { 0.01 } else { -0.008 };
        }
    }
    let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
    let mut every_step = CellSim3dField::new(mesh, ForceParams::default(), domain).with_skin(0.0);
    for step in 0..120 {
        for (i, v) in velocities.iter().enumerate() {
            nodes.x[i] += v[0];
            nodes.y[i] += v[1];
            nodes.z[i] += v[2];
        }
        field.prepare(&nodes, &nodes.centres());
        every_step.prepare(&nodes, &nodes.centres());
        assert_eq!(field.pairs(), every_step.pairs(), "step {step}");
        if step % 40 == 39 {
            let mut expect = brute_force(&nodes, &domain, 0.3);
            expect.sort();
            assert_eq!(grid_pairs(&field), expect, "step {step}");
        }
    }
    // The fast cells move 0.01 per step, past half the skin (at most 0.05) every 10 steps at
    // the latest; the slow ones need hundreds of steps.
    assert!(
        field.list_motion_updates() >= 10,
        "{} updates in place",
        field.list_motion_updates()
    );
    assert!(field.list_builds() <= 3, "{} builds", field.list_builds());
}

/// Cells far apart, or in a huge periodic box, would need astronomically many buckets of the
/// cutoff's width; the grid widens its buckets instead, keeps its memory proportional to the
/// nodes, and still finds exactly the pairs a brute-force search finds.
#[test]
fn sparse_and_huge_domains_keep_the_grid_small_and_exact() {
    let mesh = Arc::new(CellMesh::c180());
    let cases = [
        // Two touching cells and one 1e9 away, in open space.
        (
            Domain::open(),
            vec![[0.0, 0.0, 0.0], [1.1, 0.0, 0.0], [1e9, -1e9, 5e8]],
        ),
        // A periodic box of 1e7 × 1e7 with cells near both faces (contacts across the seam).
        (
            Domain {
                axes: [
                    Axis::Periodic { lo: 0.0, hi: 1e7 },
                    Axis::Periodic { lo: 0.0, hi: 1e7 },
                    Axis::Wall { lo: 0.0, hi: 1.8 },
                ],
            },
            vec![[0.3, 5.0, 0.9], [1e7 - 0.8, 5.0, 0.9], [5e6, 5e6, 0.9]],
        ),
    ];
    for (domain, centres) in cases {
        let mut nodes = Nodes::default();
        for c in &centres {
            nodes.push_cell(&mesh, *c, 1.0);
        }
        let mut grid = grid::NodeGrid::new();
        grid.rebuild(&domain, 0.35, &nodes.x, &nodes.y, &nodes.z);
        assert!(
            grid.heap_bytes() < 100 << 20,
            "{} bytes for {} nodes",
            grid.heap_bytes(),
            nodes.len()
        );
        let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
        field.prepare(&nodes, &nodes.centres());
        let mut expect = brute_force(&nodes, &domain, 0.3);
        expect.sort();
        assert!(!expect.is_empty(), "the touching cells have contacts");
        assert_eq!(grid_pairs(&field), expect, "{domain:?}");
    }
}
