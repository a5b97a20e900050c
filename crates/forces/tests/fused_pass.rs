//! The one-pass `prepare_and_forces` gives bit for bit what `prepare`, `conservative` and
//! `dissipative` give in turn, and so do the two parts of the split dissipative force and the
//! pass that takes each cell's motion from the caller.

use std::sync::Arc;

use cellsim_forces::*;
use cellsim_mesh::CellMesh;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn bits(f: &ForceBuffer) -> Vec<u64> {
    [&f.fx, &f.fy, &f.fz]
        .iter()
        .flat_map(|a| a.iter().map(|v| v.to_bits()))
        .collect()
}

#[test]
fn one_pass_equals_the_three_calls_bit_for_bit() {
    let mesh = Arc::new(CellMesh::c180());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let domain = Domain {
        axes: [
            Axis::Periodic { lo: 0.0, hi: 6.0 },
            Axis::Wall { lo: 0.0, hi: 6.0 },
            Axis::Wall { lo: 0.0, hi: 1.8 },
        ],
    };
    let mut nodes = Nodes::default();
    for c in 0..9 {
        let centre = [0.2 + 1.9 * (c % 3) as f64, 1.2 + 1.8 * (c / 3) as f64, 0.9];
        nodes.push_cell(&mesh, centre, 1.8);
    }
    for i in 0..nodes.len() {
        nodes.x[i] += 0.1 * (uniform(&mut rng) - 0.5);
        nodes.y[i] += 0.1 * (uniform(&mut rng) - 0.5);
        nodes.vx[i] = uniform(&mut rng) - 0.5;
        nodes.vy[i] = uniform(&mut rng) - 0.5;
        nodes.vz[i] = uniform(&mut rng) - 0.5;
    }
    let pressures: Vec<f64> = (0..nodes.cells()).map(|c| 50.0 + c as f64).collect();
    let mut three = CellSim3dField::new(mesh.clone(), ForceParams::default(), domain);
    let mut one = three.clone();
    let mut given = three.clone();
    let (mut contacts, mut stale_rounds) = (0, 0);
    // Small moves keep the candidate list, larger ones make it stale.
    for (round, step) in [0.0, 0.002, 0.002, 0.08, 0.002].into_iter().enumerate() {
        for i in 0..nodes.len() {
            nodes.x[i] += step * (uniform(&mut rng) - 0.5);
            nodes.y[i] += step * (uniform(&mut rng) - 0.5);
            nodes.z[i] += step * (uniform(&mut rng) - 0.5);
        }
        let centres = nodes.centres();
        let n = nodes.len();
        let (mut c3, mut d3) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
        three.prepare(&nodes, &centres);
        three.conservative(&nodes, &centres, &pressures, &mut c3);
        three.dissipative(&nodes, &centres, &mut d3);
        // Stale contents must be overwritten, not added to.
        let (mut c1, mut d1) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
        c1.fx.iter_mut().for_each(|v| *v = 1.0);
        d1.fz.iter_mut().for_each(|v| *v = -1.0);
        one.prepare_and_forces(&nodes, &centres, &pressures, &mut c1, &mut d1);
        assert_eq!(bits(&c1), bits(&c3), "conservative, round {round}");
        assert_eq!(bits(&d1), bits(&d3), "dissipative, round {round}");
        assert_eq!(one.pairs(), three.pairs(), "pairs, round {round}");
        assert_eq!(one.list_builds(), three.list_builds());
        // Each cell's motion computed from its own slices, as the integrator does in its
        // kick-drift, then the pass that takes them for its staleness test.
        let motions: Vec<f64> = (0..nodes.cells())
            .map(|c| {
                let r = Nodes::range(c);
                let xyz = [&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]];
                given.cell_motion(c, xyz).expect("the field takes motions")
            })
            .collect();
        let (mut cg, mut dg) = (ForceBuffer::zeros(n), ForceBuffer::zeros(n));
        // The motions given are the staleness test: told that nothing moved, the field keeps
        // a list that its own test finds stale.
        let mut told_still = given.clone();
        let list_changes =
            |f: &CellSim3dField| (f.list_builds(), f.list_updates(), f.list_motion_updates());
        let before = list_changes(&given);
        given.prepare_and_forces_with_motions(
            &motions, &nodes, &centres, &pressures, &mut cg, &mut dg,
        );
        assert_eq!(
            bits(&cg),
            bits(&c3),
            "conservative with motions, round {round}"
        );
        assert_eq!(
            bits(&dg),
            bits(&d3),
            "dissipative with motions, round {round}"
        );
        assert_eq!(
            given.pairs(),
            three.pairs(),
            "pairs with motions, round {round}"
        );
        assert_eq!(given.list_builds(), three.list_builds());
        if round > 0 && list_changes(&given) != before {
            stale_rounds += 1;
            let still = vec![0.0; motions.len()];
            told_still.prepare_and_forces_with_motions(
                &still, &nodes, &centres, &pressures, &mut cg, &mut dg,
            );
            assert_eq!(list_changes(&told_still), before, "round {round}");
        }
        // The split the integrator uses: each cell's own part over stale contents, then the
        // pair part added.
        assert!(one.splits_dissipative());
        let mut split = ForceBuffer::zeros(n);
        split.fy.iter_mut().for_each(|v| *v = 2.0);
        for c in 0..nodes.cells() {
            let r = Nodes::range(c);
            let v = [
                &nodes.vx[r.clone()],
                &nodes.vy[r.clone()],
                &nodes.vz[r.clone()],
            ];
            let mut f = split.cell_mut(c);
            one.own_dissipative(c, 0, v, &mut f);
        }
        assert_ne!(bits(&split), bits(&d3), "the pair part is still to come");
        one.add_pair_dissipative(&nodes, &centres, &mut split);
        assert_eq!(
            bits(&split),
            bits(&d3),
            "own + pair dissipative, round {round}"
        );
        contacts += one.pairs().iter().map(Vec::len).sum::<usize>();
    }
    assert!(one.list_builds() >= 2, "the list was rebuilt on the way");
    assert!(stale_rounds >= 1, "a round's moves made the list stale");
    assert!(contacts > 100, "the cells touch ({contacts} pairs)");
}
