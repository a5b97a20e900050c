//! Lees–Edwards shear: the contact search finds exactly the pairs of a brute-force search over
//! the sheared images, at any offset and while the offset moves, and the forces across the
//! sheared faces are those of the images.

use std::sync::Arc;

use cellsim_forces::*;
use cellsim_mesh::{CellMesh, NODES};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Periodic along x and y with the periods `lx` and `ly`; along z the slab's walls, or a period.
fn sheared_domain(lx: f64, ly: f64, periodic_z: bool) -> Domain {
    Domain {
        axes: [
            Axis::Periodic { lo: 0.0, hi: lx },
            Axis::Periodic { lo: 0.0, hi: ly },
            if periodic_z {
                Axis::Periodic { lo: 0.0, hi: 3.7 }
            } else {
                Axis::Wall { lo: 0.0, hi: 1.8 }
            },
        ],
    }
}

/// A field sheared so that the offset at time `t` is `t` modulo `L_y` (rate `1 / L_x`), at
/// time `t`.
fn field_at(mesh: &Arc<CellMesh>, domain: Domain, t: f64) -> CellSim3dField {
    let lx = domain.periods()[0];
    let mut field = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain)
        .with_shear_rate(1.0 / lx)
        .expect("a periodic domain");
    field.set_time(t);
    field
}

/// Every pair of nodes of different cells closer than `cut` in some image: the partner moved
/// by `m` periods along x (and by `m offset` along y with it) and by any periods along y and
/// z, over every `m` and period that can matter, each pair with its shortest displacement.
fn brute_force(nodes: &Nodes, domain: &Domain, offset: f64, cut: f64) -> Vec<(u32, u32, [f64; 3])> {
    let [lx, ly, lz] = domain.periods();
    let z_images: &[f64] = if lz > 0.0 { &[-1.0, 0.0, 1.0] } else { &[0.0] };
    let mut out = Vec::new();
    for i in 0..nodes.len() {
        for j in 0..nodes.len() {
            if i / NODES == j / NODES {
                continue;
            }
            let mut best: Option<(f64, [f64; 3])> = None;
            for m in -2..=2 {
                let m = f64::from(m);
                let dx = nodes.x[i] - (nodes.x[j] + m * lx);
                if dx.abs() >= cut {
                    continue;
                }
                let y = nodes.y[j] + m * offset;
                for n in -4..=4 {
                    let dy = nodes.y[i] - (y + f64::from(n) * ly);
                    if dy.abs() >= cut {
                        continue;
                    }
                    for &k in z_images {
                        let dz = nodes.z[i] - (nodes.z[j] + k * lz);
                        let r2 = dx * dx + dy * dy + dz * dz;
                        if r2 < cut * cut && best.is_none_or(|(b, _)| r2 < b) {
                            best = Some((r2, [dx, dy, dz]));
                        }
                    }
                }
            }
            if let Some((_, d)) = best {
                out.push((i as u32, j as u32, d));
            }
        }
    }
    out
}

fn pairs_of(field: &CellSim3dField) -> Vec<(u32, u32, [f64; 3])> {
    let mut out: Vec<(u32, u32, [f64; 3])> = field
        .pairs()
        .iter()
        .enumerate()
        .flat_map(|(c, ps)| {
            ps.iter()
                .map(move |p| ((c * NODES) as u32 + p.node as u32, p.other, p.d))
        })
        .collect();
    out.sort_by_key(|p| (p.0, p.1));
    out
}

/// The same pairs (compared sorted) with the same displacements to rounding.
fn assert_same_pairs(got: &[(u32, u32, [f64; 3])], expect: &[(u32, u32, [f64; 3])], what: &str) {
    let names = |v: &[(u32, u32, [f64; 3])]| v.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>();
    assert_eq!(names(got), names(expect), "{what}");
    for (g, e) in got.iter().zip(expect) {
        for a in 0..3 {
            assert!(
                (g.2[a] - e.2[a]).abs() <= 1e-12 * (1.0 + e.2[a].abs()),
                "{what}: pair {:?} displacement {:?}, expected {:?}",
                (g.0, g.1),
                g.2,
                e.2
            );
        }
    }
}

/// Cells at random places, deformed, some straddling the faces, in sheared boxes.
fn random_cells(mesh: &CellMesh, rng: &mut ChaCha8Rng, cells: usize, l: [f64; 3]) -> Nodes {
    let mut nodes = Nodes::default();
    for k in 0..cells {
        // Half the cells next to the x faces, where the shear matters.
        let x = if k % 2 == 0 {
            let s = 0.6 * uniform(rng);
            if k % 4 == 0 { s } else { l[0] - s }
        } else {
            l[0] * uniform(rng)
        };
        let c = [x, l[1] * uniform(rng), l[2] * uniform(rng)];
        nodes.push_cell(mesh, c, 1.2 + 0.6 * uniform(rng));
    }
    for i in 0..nodes.len() {
        nodes.x[i] += 0.3 * (uniform(rng) - 0.5);
        nodes.y[i] += 0.3 * (uniform(rng) - 0.5);
        nodes.z[i] += 0.3 * (uniform(rng) - 0.5);
    }
    nodes
}

/// At offsets from 0 to past a period, near half the period of y and at fractions of the grid's
/// buckets, a fresh search finds the brute force's pairs with its displacements.
#[test]
fn sheared_contacts_equal_brute_force_at_every_offset() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut total = 0;
    let mut across = 0;
    for (trial, (lx, ly, periodic_z)) in [
        (4.4, 5.3, false),
        (5.3, 4.1, true),
        (3.9, 6.2, false),
        // Buckets wider than the cutoff along y (a period that is not a whole number of them).
        (4.0, 1.47, false),
    ]
    .into_iter()
    .enumerate()
    {
        let domain = sheared_domain(lx, ly, periodic_z);
        let lz = if periodic_z { 3.7 } else { 1.8 };
        let nodes = random_cells(&mesh, &mut rng, 6 + trial, [lx, ly, lz]);
        let half = 0.5 * ly;
        for offset in [
            0.0,
            0.13,
            0.37,
            0.71,
            half - 1e-9,
            half,
            half + 0.011,
            ly - 0.02,
            ly - 1e-12,
            3.0 * ly + 0.2,
        ] {
            let mut field = field_at(&mesh, domain, offset);
            field.prepare(&nodes, &nodes.centres());
            let o = field.shear().expect("sheared").offset;
            assert!((0.0..ly).contains(&o), "offset {o} in [0, {ly})");
            let expect = brute_force(&nodes, &domain, o, 0.3);
            assert_same_pairs(
                &pairs_of(&field),
                &expect,
                &format!("trial {trial}, offset {o}"),
            );
            total += expect.len();
            across += expect
                .iter()
                .filter(|p| (nodes.x[p.0 as usize] - nodes.x[p.1 as usize]).abs() > 0.5 * lx)
                .count();
        }
    }
    assert!(
        total > 5000,
        "the configurations have contacts to find ({total})"
    );
    assert!(
        across > 1000,
        "many of them across the sheared faces ({across})"
    );
}

/// The offset moving every step, nodes jittering, two cells drifting along x through the
/// sheared faces (moved across as the simulation moves whole cells: `x - L_x`, `y - offset`)
/// and now and then a division (a cell's nodes replaced, one appended): the reused and updated
/// candidate list hands out, step by step, the pairs of a search of the grid at every step, and
/// those of the brute force where it is checked.
#[test]
fn sheared_candidates_stay_exact_while_the_offset_moves() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let (lx, ly) = (9.6, 9.6);
    let domain = sheared_domain(lx, ly, false);
    let mut nodes = Nodes::default();
    for k in 0..36 {
        let c = [0.8 + 1.6 * (k % 6) as f64, 0.8 + 1.6 * (k / 6) as f64, 0.9];
        nodes.push_cell(&mesh, c, 1.45);
    }
    let mut velocities: Vec<[f64; 3]> = Vec::new();
    let jitter = |rng: &mut ChaCha8Rng| -> [f64; 3] {
        std::array::from_fn(|_| 0.0008 * (uniform(rng) - 0.5))
    };
    velocities.resize_with(nodes.len(), || jitter(&mut rng));
    // Cell 11 (the upper x face) and cell 24 (the lower one) cross within 30 steps.
    for c in [11, 24] {
        for v in &mut velocities[Nodes::range(c)] {
            v[0] += if c == 11 { 0.03 } else { -0.03 };
        }
    }
    let mut field = field_at(&mesh, domain, 0.0);
    let mut every_step = field_at(&mesh, domain, 0.0).with_skin(0.0);
    let mut crossings = 0;
    for step in 1..=180 {
        // The offset grows by 0.0031 a step (half the smallest skin in 8 steps).
        let t = 0.0031 * step as f64;
        field.set_time(t);
        every_step.set_time(t);
        let offset = field.shear().unwrap().offset;
        for (i, v) in velocities.iter().enumerate() {
            nodes.x[i] += v[0];
            nodes.y[i] += v[1];
            nodes.z[i] += v[2];
        }
        // Whole cells across the x faces, as Simulation::wrap_periodic moves them.
        let centres = nodes.centres();
        for (c, centre) in centres.iter().enumerate() {
            let m = if centre[0] >= lx {
                1.0
            } else if centre[0] < 0.0 {
                -1.0
            } else {
                continue;
            };
            crossings += 1;
            for i in Nodes::range(c) {
                nodes.x[i] -= m * lx;
                nodes.y[i] -= m * offset;
            }
            let cy = nodes.centres()[c][1];
            let wrap = if cy >= ly {
                -ly
            } else if cy < 0.0 {
                ly
            } else {
                0.0
            };
            for i in Nodes::range(c) {
                nodes.y[i] += wrap;
            }
        }
        field.prepare(&nodes, &nodes.centres());
        if step % 30 == 15 {
            // Cell `c` splits across x: two smaller copies, the first in its slot.
            let c = (rng.next_u64() % nodes.cells() as u64) as usize;
            let centre = nodes.centres()[c];
            let r = Nodes::range(c);
            let shape: Vec<[f64; 3]> = r
                .clone()
                .map(|i| [nodes.x[i], nodes.y[i], nodes.z[i]])
                .collect();
            let daughter = |sign: f64| -> [Vec<f64>; 3] {
                std::array::from_fn(|a| {
                    shape
                        .iter()
                        .map(|p| {
                            centre[a]
                                + 0.8 * (p[a] - centre[a])
                                + if a == 0 { sign * 0.35 } else { 0.0 }
                        })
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
            velocities.resize_with(nodes.len(), || jitter(&mut rng));
            field.prepare_changed(&nodes, &nodes.centres(), &[c, nodes.cells() - 1]);
        }
        every_step.prepare(&nodes, &nodes.centres());
        assert_eq!(field.pairs(), every_step.pairs(), "step {step}");
        if step % 45 == 0 || step % 30 == 15 {
            let expect = brute_force(&nodes, &domain, offset, 0.3);
            assert_same_pairs(&pairs_of(&field), &expect, &format!("step {step}"));
        }
    }
    assert!(crossings >= 2, "{crossings} crossings of the x faces");
    assert!(
        field.list_updates() >= 5,
        "{} division updates",
        field.list_updates()
    );
    assert!(
        field.list_motion_updates() >= 4,
        "{} updates around the fast cells",
        field.list_motion_updates()
    );
    // The offset's drift alone makes the list stale within 16 steps of the smallest skin.
    assert!(field.list_builds() >= 10, "{} builds", field.list_builds());
}

/// Two cells in contact across the x faces of a sheared box, with random velocities: the forces
/// on the first are the same whether the second is where it is or moved to its image on the
/// first's side (`x - L_x`, `y - offset`, `v_y - γ̇ L_x`); with the second moving as its image
/// does (the first's velocity plus the images'), the friction between them vanishes.
#[test]
fn forces_across_the_sheared_faces_are_those_of_the_images() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (lx, ly) = (7.0, 6.0);
    let domain = sheared_domain(lx, ly, false);
    let rate = 0.35;
    let t = 12.3;
    let field = {
        let mut f = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain)
            .with_shear_rate(rate)
            .unwrap();
        f.set_time(t);
        f
    };
    let shear = field.shear().unwrap();
    assert_eq!(shear.velocity, rate * lx);
    assert_eq!(shear.offset, (rate * lx * t).rem_euclid(ly));
    // The first cell at the lower x face; the second at the upper one, its image touching it.
    let a = [0.55, 2.0, 0.9];
    let b = [lx - 0.5, (2.0 + shear.offset).rem_euclid(ly), 0.9];
    let build = |b: [f64; 3]| {
        let mut nodes = Nodes::default();
        nodes.push_cell(&mesh, a, 1.0);
        nodes.push_cell(&mesh, b, 1.0);
        nodes
    };
    let mut here = build(b);
    for v in [&mut here.vx, &mut here.vy, &mut here.vz] {
        for v in v.iter_mut() {
            *v = uniform(&mut rng) - 0.5;
        }
    }
    let mut moved = here.clone();
    for i in Nodes::range(1) {
        moved.x[i] -= lx;
        moved.y[i] -= shear.offset;
        moved.vy[i] -= shear.velocity;
    }
    let forces = |nodes: &Nodes| {
        let mut f = field.clone();
        let centres = nodes.centres();
        f.prepare(nodes, &centres);
        let (mut fc, mut fd) = (
            ForceBuffer::zeros(nodes.len()),
            ForceBuffer::zeros(nodes.len()),
        );
        f.conservative(nodes, &centres, &[1.0, 1.0], &mut fc);
        f.dissipative(nodes, &centres, &mut fd);
        (f.pairs()[0].len(), fc, fd)
    };
    let (pairs, fc, fd) = forces(&here);
    let (pairs_moved, fc_moved, fd_moved) = forces(&moved);
    assert!(
        pairs > 10,
        "the cells touch across the faces ({pairs} pairs)"
    );
    assert_eq!(pairs, pairs_moved);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
    let mut friction = 0.0f64;
    // The medium's drag is in the lab frame: on the moved cell it sees the image's velocity.
    let drag = ForceParams::default().medium_drag;
    for i in 0..here.len() {
        let lab = if i < NODES {
            0.0
        } else {
            drag * shear.velocity
        };
        for (p, q) in [
            (fc.fx[i], fc_moved.fx[i]),
            (fc.fy[i], fc_moved.fy[i]),
            (fc.fz[i], fc_moved.fz[i]),
            (fd.fx[i], fd_moved.fx[i]),
            (fd.fy[i], fd_moved.fy[i] - lab),
            (fd.fz[i], fd_moved.fz[i]),
        ] {
            assert!(close(p, q), "node {i}: {p} against {q}");
        }
        friction = friction.max(fd.fy[i].abs());
    }
    assert!(friction > 1e-3, "the friction acts ({friction})");

    // The second cell moving with the image of the first's (uniform) velocity: no friction.
    let mut still = build(b);
    for i in 0..still.len() {
        still.vx[i] = 0.1;
        still.vy[i] = if i < NODES { 0.2 } else { 0.2 + shear.velocity };
    }
    let mut f = field.clone();
    let centres = still.centres();
    f.prepare(&still, &centres);
    let mut fd = ForceBuffer::zeros(still.len());
    f.dissipative(&still, &centres, &mut fd);
    // Internal damping sees no relative velocity within a cell, and the medium drag is the
    // only force left: -drag v on each node.
    for i in 0..still.len() {
        let expect = [-drag * still.vx[i], -drag * still.vy[i], 0.0];
        for (a, got) in [fd.fx[i], fd.fy[i], fd.fz[i]].into_iter().enumerate() {
            assert!(
                (got - expect[a]).abs() <= 1e-9 * (1.0 + expect[a].abs()),
                "node {i} axis {a}: {got}, expected {}",
                expect[a]
            );
        }
    }
}

/// Shear needs a domain periodic along x and y, and a finite rate.
#[test]
fn shear_is_refused_without_periodic_x_and_y() {
    let mesh = Arc::new(CellMesh::c180());
    for domain in [
        Domain::slab(1.8),
        Domain {
            axes: [Axis::Periodic { lo: 0.0, hi: 4.0 }, Axis::Open, Axis::Open],
        },
    ] {
        let field = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
        let e = field.with_shear_rate(0.5).unwrap_err();
        assert_eq!(e.name, "shear_rate");
        let field = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
        assert!(field.with_shear_rate(0.0).unwrap().shear().is_none());
    }
    let field = CellSim3dField::new(
        mesh,
        ForceParams::default(),
        sheared_domain(4.0, 4.0, false),
    );
    assert!(field.with_shear_rate(f64::NAN).is_err());
}
