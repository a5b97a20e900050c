//! Property and reference tests of every force term.

use std::sync::Arc;

use cellsim_forces::terms::*;
use cellsim_forces::*;
use cellsim_mesh::strategies::{self, Cells};
use cellsim_mesh::{CellMesh, NODES};
use proptest::prelude::*;

fn mesh() -> Arc<CellMesh> {
    Arc::new(CellMesh::c180())
}

fn nodes_of(c: &Cells) -> Nodes {
    let n = c.x.len();
    Nodes {
        x: c.x.clone(),
        y: c.y.clone(),
        z: c.z.clone(),
        vx: vec![0.0; n],
        vy: vec![0.0; n],
        vz: vec![0.0; n],
        kinds: Vec::new(),
    }
}

/// The bits of every component of a force buffer.
fn bits(f: &ForceBuffer) -> Vec<u64> {
    [&f.fx, &f.fy, &f.fz]
        .iter()
        .flat_map(|a| a.iter().map(|v| v.to_bits()))
        .collect()
}

/// Force of one term on all nodes and its total energy, for a state.
fn force_and_energy<T: ConservativeTerm>(
    term: &T,
    field: &mut CellSim3dField,
    nodes: &Nodes,
    pressure: f64,
) -> (ForceBuffer, f64) {
    let centres = nodes.centres();
    field.prepare(nodes, &centres);
    let mut f = ForceBuffer::zeros(nodes.len());
    let mut e = 0.0;
    for c in 0..nodes.cells() {
        let ctx = field.context(c, nodes, &centres, pressure);
        term.add_forces(&ctx, &mut f.cell_mut(c));
        e += term.energy(&ctx);
    }
    (f, e)
}

/// Central-difference check of F = -grad E on a sample of coordinates and along F itself.
/// The tolerance is relative to the largest force component, with h = 1e-6 (error ~ h^2 E''').
fn check_gradient<T: ConservativeTerm>(term: &T, domain: Domain, cells: &Cells, pressure: f64) {
    let m = mesh();
    let mut field = CellSim3dField::new(m, ForceParams::default(), domain);
    let nodes = nodes_of(cells);
    let (f, _) = force_and_energy(term, &mut field, &nodes, pressure);
    let fmax =
        f.fx.iter()
            .chain(&f.fy)
            .chain(&f.fz)
            .fold(0.0f64, |a, b| a.max(b.abs()));
    let h = 1e-6;
    let tol = 1e-5 * fmax.max(1.0);
    let n = nodes.len();
    for i in (0..n).step_by(n / 24 + 1).chain([n - 1]) {
        for k in 0..3 {
            let energy_at = |d: f64| {
                let mut p = nodes.clone();
                [&mut p.x, &mut p.y, &mut p.z][k][i] += d;
                force_and_energy(term, &mut field.clone(), &p, pressure).1
            };
            let fd = -(energy_at(h) - energy_at(-h)) / (2.0 * h);
            let an = [&f.fx, &f.fy, &f.fz][k][i];
            assert!(
                (fd - an).abs() <= tol,
                "{}: node {i} axis {k}: -dE/dx = {fd}, F = {an} (tol {tol})",
                term.name()
            );
        }
    }
    // Directional derivative along the force: dE/ds = -|F|^2 for a unit step along F/|F|.
    let norm: f64 =
        f.fx.iter()
            .chain(&f.fy)
            .chain(&f.fz)
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
    if norm > 0.0 {
        let along = |s: f64| {
            let mut p = nodes.clone();
            for i in 0..n {
                p.x[i] += s * f.fx[i] / norm;
                p.y[i] += s * f.fy[i] / norm;
                p.z[i] += s * f.fz[i] / norm;
            }
            force_and_energy(term, &mut field.clone(), &p, pressure).1
        };
        let de = (along(h) - along(-h)) / (2.0 * h);
        assert!(
            (de + norm).abs() <= 1e-5 * norm.max(1.0),
            "{}: directional derivative {de} vs -|F| = {}",
            term.name(),
            -norm
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, .. ProptestConfig::default() })]

    #[test]
    fn bond_force_is_minus_energy_gradient(c in strategies::strained_cell()) {
        check_gradient(&BondSpring { stiffness: 1000.0 }, Domain::open(), &c, 0.0);
    }

    #[test]
    fn exact_angle_force_is_minus_energy_gradient(c in strategies::strained_cell()) {
        // epsilon = 0 and no clamp in reach: the exact gradient of (k/2)(theta - theta0)^2.
        check_gradient(&AngleSpring { stiffness: 1000.0, epsilon: 0.0, clamp: 1.0 }, Domain::open(), &c, 0.0);
    }

    #[test]
    fn surface_pressure_is_minus_gradient_of_minus_pv(c in strategies::strained_cell(), p in 40.0..70.0f64) {
        check_gradient(&SurfacePressure, Domain::open(), &c, p);
    }

    #[test]
    fn contact_force_is_minus_energy_gradient(c in strategies::touching_cells(), strong in any::<bool>()) {
        let term = Contact {
            attraction_stiffness: if strong { 2000.0 } else { 10.0 },
            attraction_range: 0.3,
            repulsion_stiffness: 1e5,
            repulsion_range: 0.2,
        };
        check_gradient(&term, Domain::open(), &c, 0.0);
    }

    #[test]
    fn contact_force_across_a_periodic_seam_is_minus_energy_gradient(c in strategies::touching_cells()) {
        // The touching pair moved so that the seam x = 0 of a period of 20 runs between the
        // two cells, and the cell left of it wrapped to the far end: every contact is seen
        // through the minimum image.
        const PERIOD: f64 = 20.0;
        let mut c = c;
        let centre = |c: &Cells, k: usize| c.x[k * NODES..(k + 1) * NODES].iter().sum::<f64>() / NODES as f64;
        let (x0, x1) = (centre(&c, 0), centre(&c, 1));
        prop_assume!((x1 - x0).abs() > 0.8, "the pair lies across x, so the seam can run between them");
        let mid = 0.5 * (x0 + x1);
        let left = if x0 < x1 { 0 } else { 1 };
        for k in 0..2 {
            for x in &mut c.x[k * NODES..(k + 1) * NODES] {
                *x += if k == left { PERIOD - mid } else { -mid };
            }
        }
        let domain = Domain { axes: [Axis::Periodic { lo: 0.0, hi: PERIOD }, Axis::Open, Axis::Open] };
        let term = Contact {
            attraction_stiffness: 2000.0,
            attraction_range: 0.3,
            repulsion_stiffness: 1e5,
            repulsion_range: 0.2,
        };
        let mut field = CellSim3dField::new(mesh(), ForceParams::default(), domain);
        let (f, _) = force_and_energy(&term, &mut field, &nodes_of(&c), 0.0);
        prop_assert!(field.pairs()[0].iter().any(|p| p.other as usize / NODES == 1), "contacts across the seam");
        prop_assert!(f.fx.iter().any(|v| *v != 0.0), "the contact force is not zero");
        check_gradient(&term, domain, &c, 0.0);
    }

    #[test]
    fn radial_pressure_is_three_p_along_the_unit_vector_from_the_centre_of_mass(c in strategies::strained_cell(), p in 40.0..70.0f64) {
        // The model's pressure force, F_i = 3 P (r_i - r_cm) / |r_i - r_cm|, computed here from
        // the node positions alone (equal masses: the centre of mass is their mean).
        let mut field = CellSim3dField::new(mesh(), ForceParams::default(), Domain::open());
        let nodes = nodes_of(&c);
        let centres = nodes.centres();
        field.prepare(&nodes, &centres);
        let ctx = field.context(0, &nodes, &centres, p);
        let mut f = ForceBuffer::zeros(NODES);
        RadialPressure { factor: 3.0 }.add_forces(&ctx, &mut f.cell_mut(0));
        let cm = [c.x.iter(), c.y.iter(), c.z.iter()].map(|a| a.sum::<f64>() / NODES as f64);
        for i in 0..NODES {
            let r = [c.x[i] - cm[0], c.y[i] - cm[1], c.z[i] - cm[2]];
            let len = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let got = [f.fx[i], f.fy[i], f.fz[i]];
            for k in 0..3 {
                let want = 3.0 * p * r[k] / len;
                prop_assert!((got[k] - want).abs() <= 1e-9 * 3.0 * p, "node {i} axis {k}: {} vs {want}", got[k]);
            }
        }
    }

    #[test]
    fn wall_force_is_minus_energy_gradient(c in strategies::cell()) {
        // Put the lower wall through the cell so that some nodes are within the range.
        let zmin = c.z.iter().cloned().fold(f64::INFINITY, f64::min);
        let domain = Domain { axes: [Axis::Open, Axis::Open, Axis::Wall { lo: zmin + 0.004, hi: zmin + 50.0 }] };
        check_gradient(&Walls { stiffness: 1e5, threshold: 0.01 }, domain, &c, 0.0);
    }

    #[test]
    fn internal_terms_have_zero_net_force_and_torque(c in strategies::strained_cell(), p in 40.0..70.0f64) {
        let m = mesh();
        let mut field = CellSim3dField::new(m, ForceParams::default(), Domain::open());
        let mut nodes = nodes_of(&c);
        for i in 0..NODES {
            nodes.vx[i] = (i as f64 * 0.37).sin();
            nodes.vy[i] = (i as f64 * 0.91).cos();
            nodes.vz[i] = (i as f64 * 1.71).sin();
        }
        let centres = nodes.centres();
        field.prepare(&nodes, &centres);
        let ctx = field.context(0, &nodes, &centres, p);
        let cm = centres[0];
        let check = |name: &str, f: &ForceBuffer, torque: bool| {
            let (mut net, mut tq) = ([0.0f64; 3], [0.0f64; 3]);
            let mut scale = 0.0f64;
            for i in 0..NODES {
                let r = [nodes.x[i] - cm[0], nodes.y[i] - cm[1], nodes.z[i] - cm[2]];
                let fi = [f.fx[i], f.fy[i], f.fz[i]];
                scale = scale.max(fi[0].abs()).max(fi[1].abs()).max(fi[2].abs());
                for k in 0..3 { net[k] += fi[k]; }
                tq[0] += r[1] * fi[2] - r[2] * fi[1];
                tq[1] += r[2] * fi[0] - r[0] * fi[2];
                tq[2] += r[0] * fi[1] - r[1] * fi[0];
            }
            let tol = 1e-11 * scale.max(1.0) * NODES as f64;
            for k in 0..3 {
                assert!(net[k].abs() < tol, "{name}: net force {net:?}");
                if torque { assert!(tq[k].abs() < tol, "{name}: net torque {tq:?}"); }
            }
        };
        let run = |t: &dyn Fn(&mut CellForces<'_>)| { let mut f = ForceBuffer::zeros(NODES); t(&mut f.cell_mut(0)); f };
        check("bonds", &run(&|f| BondSpring { stiffness: 1000.0 }.add_forces(&ctx, f)), true);
        check("angles", &run(&|f| AngleSpring { stiffness: 1000.0, epsilon: 1e-3, clamp: 0.995 }.add_forces(&ctx, f)), true);
        check("surface pressure", &run(&|f| SurfacePressure.add_forces(&ctx, f)), true);
        check("bonds and angles", &run(&|f| add_bonds_and_angles(&BondSpring { stiffness: 1000.0 }, &AngleSpring { stiffness: 1000.0, epsilon: 1e-3, clamp: 0.995 }, &ctx, f)), true);
        check("internal damping", &run(&|f| InternalDamping { coefficient: 100.0 }.add_forces(&ctx, f)), false);
        // Radial pressure: zero torque about the centre of mass (its net force need not vanish).
        let f = run(&|f| RadialPressure { factor: 3.0 }.add_forces(&ctx, f));
        let mut tq = [0.0f64; 3];
        for i in 0..NODES {
            let r = [nodes.x[i] - cm[0], nodes.y[i] - cm[1], nodes.z[i] - cm[2]];
            tq[0] += r[1] * f.fz[i] - r[2] * f.fy[i];
            tq[1] += r[2] * f.fx[i] - r[0] * f.fz[i];
            tq[2] += r[0] * f.fy[i] - r[1] * f.fx[i];
        }
        assert!(tq.iter().all(|t| t.abs() < 1e-9), "radial torque {tq:?}");
    }

    /// The damping node by node is, bit for bit, the bond loop, onto forces already there.
    #[test]
    fn internal_damping_by_node_is_the_bond_loop(seed in 0u64..1000, g in 1.0..200.0f64) {
        let topo = mesh().topology().clone();
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let v: Vec<Vec<f64>> = (0..3).map(|_| (0..NODES).map(|_| next()).collect()).collect();
        let start: Vec<f64> = (0..3 * NODES).map(|_| 1e3 * next()).collect();
        let term = InternalDamping { coefficient: g };
        let mut results = Vec::new();
        for by_node in [false, true] {
            let mut f = ForceBuffer::zeros(NODES);
            f.fx.copy_from_slice(&start[..NODES]);
            f.fy.copy_from_slice(&start[NODES..2 * NODES]);
            f.fz.copy_from_slice(&start[2 * NODES..]);
            let w = [&v[0][..], &v[1][..], &v[2][..]];
            if by_node {
                term.add_by_vertex(topo.bonded_neighbours(), w, &mut f.cell_mut(0));
            } else {
                term.add_from(topo.bonds(), w, &mut f.cell_mut(0));
            }
            results.push(bits(&f));
        }
        prop_assert_eq!(&results[0], &results[1]);
    }

    #[test]
    fn contact_forces_are_equal_and_opposite(c in strategies::touching_cells()) {
        let m = mesh();
        let mut field = CellSim3dField::new(m, ForceParams { attraction_stiffness: 2000.0, ..ForceParams::default() }, Domain::open());
        let nodes = nodes_of(&c);
        let centres = nodes.centres();
        field.prepare(&nodes, &centres);
        let term = Contact { attraction_stiffness: 2000.0, attraction_range: 0.3, repulsion_stiffness: 1e5, repulsion_range: 0.2 };
        // Every pair seen from cell 0 is seen from cell 1 with the exactly negated displacement.
        let pairs = field.pairs();
        assert!(!pairs[0].is_empty(), "the cells touch");
        let mut from1: Vec<(u32, u32, [f64; 3])> = pairs[1].iter().map(|p| (p.other, p.node as u32 + NODES as u32, p.d)).collect();
        from1.sort_by_key(|a| (a.0, a.1));
        let mut from0: Vec<(u32, u32, [f64; 3])> = pairs[0].iter().map(|p| (p.node as u32, p.other, p.d)).collect();
        from0.sort_by_key(|a| (a.0, a.1));
        assert_eq!(from0.len(), from1.len());
        for (a, b) in from0.iter().zip(&from1) {
            assert_eq!((a.0, a.1), (b.0, b.1));
            for k in 0..3 { assert_eq!(a.2[k].to_bits(), (-b.2[k]).to_bits()); }
        }
        let mut f = ForceBuffer::zeros(nodes.len());
        for cell in 0..2 {
            let ctx = field.context(cell, &nodes, &centres, 0.0);
            term.add_forces(&ctx, &mut f.cell_mut(cell));
        }
        for (k, comp) in [&f.fx, &f.fy, &f.fz].iter().enumerate() {
            let a: f64 = comp[..NODES].iter().sum();
            let b: f64 = comp[NODES..].iter().sum();
            let scale = comp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!((a + b).abs() < 1e-10 * scale * NODES as f64, "axis {k}: {a} vs {b}");
        }
    }

    /// The friction with the normals computed once per contact node with the pairs is, bit for
    /// bit, the formula of §5.6 with each pair's normal taken afresh from the positions, and it
    /// is tangential to the node's normal.
    #[test]
    fn friction_matches_the_pair_by_pair_formula(c in strategies::touching_cells(), seed in any::<u64>()) {
        let m = mesh();
        let g = 1.7;
        let mut field = CellSim3dField::new(m.clone(), ForceParams::default(), Domain::open());
        let mut nodes = nodes_of(&c);
        let mut rng = seed;
        for v in nodes.vx.iter_mut().chain(nodes.vy.iter_mut()).chain(nodes.vz.iter_mut()) {
            // A 64-bit linear congruential step: velocities in [-1, 1).
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *v = (rng >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
        }
        let centres = nodes.centres();
        field.prepare(&nodes, &centres);
        let term = MembraneFriction { coefficient: g };
        let neighbours = m.topology().neighbours();
        for cell in 0..2 {
            let ctx = field.context(cell, &nodes, &centres, 0.0);
            prop_assert!(!ctx.pairs.is_empty(), "the cells touch");
            let mut f = ForceBuffer::zeros(NODES);
            term.add_forces(&ctx, &mut f.cell_mut(0));
            let mut want = ForceBuffer::zeros(NODES);
            for p in ctx.pairs {
                let (i, j) = (p.node as usize, p.other as usize);
                let n = cellsim_mesh::geometry::node_normal(ctx.x, ctx.y, ctx.z, &neighbours[i]);
                let v = [ctx.vx[i] - nodes.vx[j], ctx.vy[i] - nodes.vy[j], ctx.vz[i] - nodes.vz[j]];
                // -g (v - (v.n) n), each product-and-sum fused (as the kernels compute it).
                let vn = v[2].mul_add(n[2], v[1].mul_add(n[1], v[0] * n[0]));
                want.fx[i] = (-g).mul_add((-vn).mul_add(n[0], v[0]), want.fx[i]);
                want.fy[i] = (-g).mul_add((-vn).mul_add(n[1], v[1]), want.fy[i]);
                want.fz[i] = (-g).mul_add((-vn).mul_add(n[2], v[2]), want.fz[i]);
                prop_assert!(
                    (want.fx[i] * n[0] + want.fy[i] * n[1] + want.fz[i] * n[2]).abs() < 1e-12 * (1.0 + want.fx[i].abs() + want.fy[i].abs() + want.fz[i].abs()),
                    "tangential"
                );
            }
            prop_assert_eq!(bits(&f), bits(&want));
            let runs = 1 + ctx.pairs.windows(2).filter(|w| w[0].node != w[1].node).count();
            prop_assert_eq!(ctx.normals.len(), runs);
            // A context without the normals gets them computed, with the same bits.
            let mut g2 = ForceBuffer::zeros(NODES);
            term.add_forces(&CellContext { normals: &[], ..ctx }, &mut g2.cell_mut(0));
            prop_assert_eq!(bits(&g2), bits(&f));
        }
    }
}

#[test]
fn rest_shape_is_force_free_for_bonds_and_regularised_angles() {
    let m = mesh();
    let mut nodes = Nodes::default();
    nodes.push_cell(&m, [1.0, -2.0, 3.0], 1.0);
    let centres = nodes.centres();
    let mut field = CellSim3dField::new(m, ForceParams::default(), Domain::open());
    field.prepare(&nodes, &centres);
    let ctx = field.context(0, &nodes, &centres, 0.0);
    for (name, term) in [
        (
            "bonds",
            &BondSpring { stiffness: 1000.0 } as &dyn ConservativeTerm,
        ),
        (
            "angles",
            &AngleSpring {
                stiffness: 1000.0,
                epsilon: 1e-3,
                clamp: 0.995,
            },
        ),
    ] {
        let mut f = ForceBuffer::zeros(NODES);
        term.add_forces(&ctx, &mut f.cell_mut(0));
        let max =
            f.fx.iter()
                .chain(&f.fy)
                .chain(&f.fz)
                .fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(max < 1e-9, "{name}: max |F| = {max} at rest");
    }
}

/// CellSim3D's angle force written node by node as in its description (§5.3): the vertex term
/// for the three angles at i, and for each neighbour m the two angles at m that have i as an end.
fn angle_force_by_slots(mesh: &CellMesh, x: &[f64], y: &[f64], z: &[f64], k: f64) -> Vec<[f64; 3]> {
    let t = mesh.topology();
    let nn = t.neighbours();
    let theta0 = mesh.rest().angle_values();
    let p = |i: usize| [x[i], y[i], z[i]];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let g = |a: [f64; 3], b: [f64; 3], t0: f64| -> [f64; 3] {
        let aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        let bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
        let ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let d = (aa * bb - ab * ab + 1e-3).sqrt();
        let c2 = ab / aa;
        let cos = (ab / (aa.sqrt() * bb.sqrt())).clamp(-0.995, 0.995);
        let th = cos.acos();
        let s = k * (th - t0) / d;
        [
            s * (b[0] - c2 * a[0]),
            s * (b[1] - c2 * a[1]),
            s * (b[2] - c2 * a[2]),
        ]
    };
    // theta0 of node i's angles in our table: (n1,n2), (n2,n3), (n1,n3) = 3i, 3i+1, 3i+2.
    let aij = |i: usize| theta0[3 * i];
    let ajk = |i: usize| theta0[3 * i + 1];
    let aik = |i: usize| theta0[3 * i + 2];
    let mut out = vec![[0.0; 3]; NODES];
    for i in 0..NODES {
        let n = nn[i].map(|v| v as usize);
        let mut f = [0.0; 3];
        for (a, b, t0) in [
            (n[0], n[1], aij(i)),
            (n[1], n[2], ajk(i)),
            (n[0], n[2], aik(i)),
        ] {
            let ga = g(sub(p(a), p(i)), sub(p(b), p(i)), t0);
            let gb = g(sub(p(b), p(i)), sub(p(a), p(i)), t0);
            for c in 0..3 {
                f[c] -= ga[c] + gb[c];
            }
        }
        for &m in &n {
            let mn = nn[m].map(|v| v as usize);
            let slot = mn.iter().position(|&v| v == i).unwrap();
            let (others, t0s) = match slot {
                0 => ([mn[1], mn[2]], [aij(m), aik(m)]),
                1 => ([mn[0], mn[2]], [aij(m), ajk(m)]),
                _ => ([mn[0], mn[1]], [aik(m), ajk(m)]),
            };
            for (o, t0) in others.iter().zip(t0s) {
                let ga = g(sub(p(i), p(m)), sub(p(*o), p(m)), t0);
                for c in 0..3 {
                    f[c] += ga[c];
                }
            }
        }
        out[i] = f;
    }
    out
}

#[test]
fn regularised_angle_force_matches_direct_node_by_node_formula() {
    let m = mesh();
    let (mut x, mut y, mut z) = m.rest().coordinates();
    for i in 0..NODES {
        let s = 1.5;
        x[i] = s * x[i] + 0.02 * (i as f64 * 0.77).sin();
        y[i] = s * y[i] + 0.02 * (i as f64 * 1.31).cos();
        z[i] = s * z[i] + 0.02 * (i as f64 * 2.03).sin();
    }
    let direct = angle_force_by_slots(&m, &x, &y, &z, 1000.0);
    let nodes = nodes_of(&Cells { x, y, z });
    let centres = nodes.centres();
    let mut field = CellSim3dField::new(m, ForceParams::default(), Domain::open());
    field.prepare(&nodes, &centres);
    let ctx = field.context(0, &nodes, &centres, 0.0);
    let mut f = ForceBuffer::zeros(NODES);
    AngleSpring {
        stiffness: 1000.0,
        epsilon: 1e-3,
        clamp: 0.995,
    }
    .add_forces(&ctx, &mut f.cell_mut(0));
    for i in 0..NODES {
        for (k, v) in [f.fx[i], f.fy[i], f.fz[i]].iter().enumerate() {
            assert!(
                (v - direct[i][k]).abs() < 1e-9 * (1.0 + direct[i][k].abs()),
                "node {i}: {v} vs {}",
                direct[i][k]
            );
        }
    }
}

#[test]
fn node_node_zero_force_distance_matches_reference() {
    let c = |ka: f64| Contact {
        attraction_stiffness: ka,
        attraction_range: 0.3,
        repulsion_stiffness: 1e5,
        repulsion_range: 0.2,
    };
    assert!((c(500.0).zero_force_distance() - 0.19950).abs() < 5e-6);
    assert!((c(2000.0).zero_force_distance() - 0.19796).abs() < 5e-6);
    // The force changes sign there: repulsive inside, attractive outside.
    for ka in [500.0, 2000.0] {
        let r0 = c(ka).zero_force_distance();
        assert!(c(ka).magnitude(r0).abs() < 1e-9);
        assert!(c(ka).magnitude(r0 - 1e-4) > 0.0 && c(ka).magnitude(r0 + 1e-4) < 0.0);
    }
}

/// Largest strain of `strained_cell` is 0.02 per coordinate; this one reaches 0.08, so some
/// angles deviate beyond the series range of the fast angle form and take its `acos` branch.
fn strongly_strained_cell() -> impl Strategy<Value = Cells> {
    (
        strategies::cell(),
        proptest::collection::vec(-0.08..0.08f64, 3 * NODES),
    )
        .prop_map(|(mut c, d)| {
            for i in 0..NODES {
                c.x[i] += d[3 * i];
                c.y[i] += d[3 * i + 1];
                c.z[i] += d[3 * i + 2];
            }
            c
        })
}

/// The angle forces of the fast form (series for `theta - theta0`) against the `acos` oracle:
/// the largest difference on any node, relative to the largest angle force.
fn angle_fast_vs_acos(c: &Cells, term: AngleSpring) -> f64 {
    fast_vs_oracle(
        c,
        |ctx, f| term.add_forces(ctx, f),
        |ctx, f| term.add_forces_acos(ctx, f),
    )
}

/// The forces of `fast` against those of `oracle` on one cell: the largest difference on any
/// node, relative to the largest oracle force.
fn fast_vs_oracle(
    c: &Cells,
    fast_forces: impl Fn(&CellContext<'_>, &mut CellForces<'_>),
    oracle: impl Fn(&CellContext<'_>, &mut CellForces<'_>),
) -> f64 {
    let m = mesh();
    let mut field = CellSim3dField::new(m, ForceParams::default(), Domain::open());
    let nodes = nodes_of(c);
    let centres = nodes.centres();
    field.prepare(&nodes, &centres);
    let mut fast = ForceBuffer::zeros(nodes.len());
    let mut slow = ForceBuffer::zeros(nodes.len());
    let ctx = field.context(0, &nodes, &centres, 0.0);
    fast_forces(&ctx, &mut fast.cell_mut(0));
    oracle(&ctx, &mut slow.cell_mut(0));
    let mut fmax = 0.0f64;
    let mut dmax = 0.0f64;
    for i in 0..nodes.len() {
        for (a, b) in [
            (fast.fx[i], slow.fx[i]),
            (fast.fy[i], slow.fy[i]),
            (fast.fz[i], slow.fz[i]),
        ] {
            fmax = fmax.max(b.abs());
            dmax = dmax.max((a - b).abs());
        }
    }
    dmax / fmax
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, .. ProptestConfig::default() })]

    /// Tolerance 1e-13 of the largest force (measured over 1,600 cells: at most 1.2e-14, the
    /// largest without regularisation, where `d` is smallest): both forms round differently in
    /// `theta - theta0` (a few 1e-16 absolute) and in the fast form's reciprocals of the arm
    /// lengths, and forces reach k |b| / d ~ 1e4 per radian.
    #[test]
    fn fast_angle_form_matches_acos_oracle(small in strategies::strained_cell(), large in strongly_strained_cell()) {
        for c in [&small, &large] {
            for term in [
                AngleSpring { stiffness: 1000.0, epsilon: 1e-3, clamp: 0.995 },
                AngleSpring { stiffness: 1000.0, epsilon: 0.0, clamp: 1.0 },
            ] {
                let r = angle_fast_vs_acos(c, term);
                prop_assert!(r < 1e-13, "relative difference {r:e}");
            }
        }
    }

    /// The one-pass bonds and angles against the bond-by-bond springs plus the `acos` angles,
    /// to the same 1e-13 of the largest force: the pass takes each bond's `k (1/R0 - 1/r)`
    /// from the arm's `1/r` instead of `k (r - R0) / (R0 r)` from `r`, and sums in another
    /// order.
    #[test]
    fn bonds_and_angles_in_one_pass_match_the_terms_one_by_one(small in strategies::strained_cell(), large in strongly_strained_cell()) {
        let bonds = BondSpring { stiffness: 1000.0 };
        for c in [&small, &large] {
            for angles in [
                AngleSpring { stiffness: 1000.0, epsilon: 1e-3, clamp: 0.995 },
                AngleSpring { stiffness: 1000.0, epsilon: 0.0, clamp: 1.0 },
            ] {
                let r = fast_vs_oracle(
                    c,
                    |ctx, f| add_bonds_and_angles(&bonds, &angles, ctx, f),
                    |ctx, f| {
                        bonds.add_forces(ctx, f);
                        angles.add_forces_acos(ctx, f);
                    },
                );
                prop_assert!(r < 1e-13, "relative difference {r:e}");
            }
        }
    }
}

#[test]
fn asin_series_branch_and_acos_branch_are_both_taken() {
    // A strongly strained cell has angles on both sides of the series limit, so the oracle test
    // above exercises both branches; check that on one fixed state.
    let mesh = CellMesh::c180();
    let rest = mesh.rest();
    let (mut x, mut y, mut z) = rest.coordinates();
    let mut rng = 12345u64;
    let mut next = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for i in 0..NODES {
        x[i] += 0.16 * next();
        y[i] += 0.16 * next();
        z[i] += 0.16 * next();
    }
    let (mut small, mut large) = (0, 0);
    for (an, &t0) in mesh.topology().angles().iter().zip(rest.angle_values()) {
        let (v, p, q) = (an.vertex as usize, an.ends[0] as usize, an.ends[1] as usize);
        let a = [x[p] - x[v], y[p] - y[v], z[p] - z[v]];
        let b = [x[q] - x[v], y[q] - y[v], z[q] - z[v]];
        let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        if ((dot / (na * nb)).acos() - t0).sin().abs() <= 0.25 {
            small += 1;
        } else {
            large += 1;
        }
    }
    assert!(
        small > 100 && large > 10,
        "{small} small, {large} large deviations"
    );
}
