//! The outward normals of the contact nodes, computed with the pairs.

use cellsim_mesh::Vec3;

use crate::Pair;

/// The outward normals of the nodes of `pairs` (one cell's contacts, grouped by node) at the
/// positions `[x, y, z]` of the cell: one per run of equal [`Pair::node`], in order, each
/// [`cellsim_mesh::geometry::node_normal`] to the bit. The arms of a block of nodes are
/// gathered first, then their normals computed side by side.
pub fn contact_normals(
    neighbours: &[[u16; 3]],
    xyz: [&[f64]; 3],
    pairs: &[Pair],
    out: &mut Vec<Vec3>,
) {
    crate::simd_dispatch!(contact_normals_body, neighbours, xyz, pairs, out)
}

#[inline(always)]
pub(super) fn contact_normals_body(
    neighbours: &[[u16; 3]],
    [x, y, z]: [&[f64]; 3],
    pairs: &[Pair],
    out: &mut Vec<Vec3>,
) {
    const BLOCK: usize = 32;
    out.clear();
    let runs = 1 + pairs.windows(2).filter(|w| w[0].node != w[1].node).count();
    out.reserve_exact(runs.min(pairs.len()));
    let mut nodes = [0u16; BLOCK];
    let mut filled = 0;
    let flush = |nodes: &[u16], out: &mut Vec<Vec3>| {
        let mut arms = [[[0.0f64; BLOCK]; 3]; 2];
        for (l, &i) in nodes.iter().enumerate() {
            let [n0, n1, n2] = neighbours[i as usize].map(usize::from);
            for (a, axis) in [x, y, z].into_iter().enumerate() {
                arms[0][a][l] = axis[n1] - axis[n0];
                arms[1][a][l] = axis[n2] - axis[n0];
            }
        }
        let mut normal = [[0.0f64; BLOCK]; 3];
        for l in 0..BLOCK {
            let a = [arms[0][0][l], arms[0][1][l], arms[0][2][l]];
            let b = [arms[1][0][l], arms[1][1][l], arms[1][2][l]];
            let n = cellsim_mesh::geometry::normal_from_arms(a, b);
            for k in 0..3 {
                normal[k][l] = n[k];
            }
        }
        out.extend((0..nodes.len()).map(|l| [normal[0][l], normal[1][l], normal[2][l]]));
    };
    let mut last = None;
    for p in pairs {
        if last == Some(p.node) {
            continue;
        }
        last = Some(p.node);
        nodes[filled] = p.node;
        filled += 1;
        if filled == BLOCK {
            flush(&nodes, out);
            filled = 0;
        }
    }
    flush(&nodes[..filled], out);
}
