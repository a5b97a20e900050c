//! Terms of a caller's own added to the CellSim3D field: they add exactly their forces, after
//! the model's, on every path the integrator takes (the one-pass forces, the split dissipative
//! force, the refresh after a division), and their energy is reported.

use std::sync::Arc;

use cellsim_forces::*;
use cellsim_mesh::CellMesh;

/// A uniform force `g` along -z: energy `g z` per node.
struct Gravity(f64);

impl ConservativeTerm for Gravity {
    fn name(&self) -> &'static str {
        "gravity"
    }
    fn add_forces(&self, _c: &CellContext<'_>, f: &mut CellForces<'_>) {
        f.fz.iter_mut().for_each(|v| *v -= self.0);
    }
    fn energy(&self, c: &CellContext<'_>) -> f64 {
        self.0 * c.z.iter().sum::<f64>()
    }
}

/// A drag towards the mean velocity of the cell's contact partners (reads other cells'
/// velocities, so it belongs with the pair terms).
struct PartnerDrag(f64);

impl DissipativeTerm for PartnerDrag {
    fn name(&self) -> &'static str {
        "partner drag"
    }
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        for p in c.pairs {
            let (i, j) = (p.node as usize, p.other as usize);
            if p.other == PINNED {
                continue;
            }
            f.fx[i] += self.0 * (c.all_vx[j] - c.vx[i]);
            f.fy[i] += self.0 * (c.all_vy[j] - c.vy[i]);
            f.fz[i] += self.0 * (c.all_vz[j] - c.vz[i]);
        }
    }
}

/// Two touching cells in a slab, moving.
fn two_cells(mesh: &CellMesh) -> (Nodes, Vec<f64>) {
    let mut nodes = Nodes::default();
    nodes.push_cell(mesh, [0.0, 0.0, 0.9], 1.8);
    nodes.push_cell(mesh, [1.85, 0.1, 0.9], 1.8);
    for i in 0..nodes.len() {
        let t = i as f64;
        nodes.vx[i] = (0.37 * t).sin();
        nodes.vy[i] = (0.11 * t).cos();
        nodes.vz[i] = 0.1 * (0.23 * t).sin();
    }
    (nodes, vec![50.0, 60.0])
}

fn field(mesh: &Arc<CellMesh>) -> CellSim3dField {
    let domain = Domain {
        axes: [Axis::Open, Axis::Open, Axis::Wall { lo: 0.0, hi: 1.8 }],
    };
    CellSim3dField::new(mesh.clone(), ForceParams::default(), domain)
}

#[test]
fn an_added_conservative_term_adds_exactly_its_forces_and_its_energy() {
    let mesh = Arc::new(CellMesh::c180());
    let (nodes, pressures) = two_cells(&mesh);
    let centres = nodes.centres();
    let mut base = field(&mesh);
    let mut with = field(&mesh).with_conservative_term(Arc::new(Gravity(0.75)));
    let n = nodes.len();
    let (mut b, mut w) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
    base.prepare(&nodes, &centres);
    with.prepare(&nodes, &centres);
    assert!(
        with.pairs().iter().any(|p| !p.is_empty()),
        "the cells touch"
    );
    base.conservative(&nodes, &centres, &pressures, &mut b);
    with.conservative(&nodes, &centres, &pressures, &mut w);
    for i in 0..n {
        assert_eq!((w.fx[i], w.fy[i]), (b.fx[i], b.fy[i]));
        assert_eq!(w.fz[i], b.fz[i] - 0.75, "node {i}");
    }
    // The same in the one-pass evaluation and in the refresh after a division.
    let (mut c1, mut d1) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
    with.prepare_and_forces(&nodes, &centres, &pressures, &mut c1, &mut d1);
    assert_eq!(c1, w);
    let (mut c2, mut d2) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
    with.refresh_cells(&[0, 1], &nodes, &centres, &pressures, &mut c2, &mut d2);
    assert_eq!(c2, w);
    assert_eq!(d2, d1);
    // The model's energies are unchanged; the added term's is reported on its own.
    assert_eq!(
        with.energies(&nodes, &centres, &pressures),
        base.energies(&nodes, &centres, &pressures)
    );
    let e = with.extra_energies(&nodes, &centres, &pressures);
    let expected: f64 = (0..2)
        .map(|c| 0.75 * nodes.z[Nodes::range(c)].iter().sum::<f64>())
        .sum();
    assert_eq!(e, vec![expected]);
    assert!(base.extra_energies(&nodes, &centres, &pressures).is_empty());
    assert!(format!("{with:?}").contains("gravity"));
}

#[test]
fn an_added_dissipative_term_is_in_every_dissipative_path() {
    let mesh = Arc::new(CellMesh::c180());
    let (nodes, pressures) = two_cells(&mesh);
    let centres = nodes.centres();
    let n = nodes.len();
    // Without friction, the split dissipative force has no pair part of the model's own, so
    // the added term alone makes it non-empty.
    let params = ForceParams {
        membrane_friction: 0.0,
        ..ForceParams::default()
    };
    let domain = Domain {
        axes: [Axis::Open, Axis::Open, Axis::Wall { lo: 0.0, hi: 1.8 }],
    };
    let mut base = CellSim3dField::new(mesh.clone(), params, domain);
    let mut with = CellSim3dField::new(mesh.clone(), params, domain)
        .with_dissipative_term(Arc::new(PartnerDrag(2.0)));
    base.prepare(&nodes, &centres);
    with.prepare(&nodes, &centres);
    let (mut b, mut w) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
    base.dissipative(&nodes, &centres, &mut b);
    with.dissipative(&nodes, &centres, &mut w);
    let mut touched = 0;
    for c in 0..2 {
        let (mut ex, mut ey, mut ez) = (
            b.fx[Nodes::range(c)].to_vec(),
            b.fy[Nodes::range(c)].to_vec(),
            b.fz[Nodes::range(c)].to_vec(),
        );
        let ctx = with.context(c, &nodes, &centres, 0.0);
        PartnerDrag(2.0).add_forces(
            &ctx,
            &mut CellForces {
                fx: &mut ex,
                fy: &mut ey,
                fz: &mut ez,
            },
        );
        let expected = [ex, ey, ez];
        touched += ctx.pairs.len();
        let r = Nodes::range(c);
        assert_eq!(&w.fx[r.clone()], &expected[0][..]);
        assert_eq!(&w.fy[r.clone()], &expected[1][..]);
        assert_eq!(&w.fz[r], &expected[2][..]);
    }
    assert!(touched > 0, "the cells touch");
    assert_ne!(w, b);
    // The integrator's split: own parts, then the pair parts, give the same bits.
    assert!(with.splits_dissipative());
    let mut split = ForceBuffer::zeros(n);
    for c in 0..2 {
        let r = Nodes::range(c);
        let v = [
            &nodes.vx[r.clone()],
            &nodes.vy[r.clone()],
            &nodes.vz[r.clone()],
        ];
        with.own_dissipative(
            c,
            0,
            v,
            &mut CellForces {
                fx: &mut split.fx[r.clone()],
                fy: &mut split.fy[r.clone()],
                fz: &mut split.fz[r],
            },
        );
    }
    with.add_pair_dissipative(&nodes, &centres, &mut split);
    assert_eq!(split, w);
    let (mut c1, mut d1) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
    with.prepare_and_forces(&nodes, &centres, &pressures, &mut c1, &mut d1);
    assert_eq!(d1, w);
}
