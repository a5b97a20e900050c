//! The contact pairs within r_A from the candidates, filtered a block at a time without a
//! branch per candidate.

use cellsim_mesh::NODES;

use super::ContactSearch;
use crate::{Nodes, Pair, image_periods, minimum_image};

impl ContactSearch {
    /// The contacts of cell `c` within r_A from its candidates, in candidate order, then the
    /// pinned partners of the nodes flagged near them: a pure function of the positions.
    pub(super) fn pairs_from_candidates(
        &self,
        c: usize,
        nodes: &Nodes,
        candidates: &[(u16, u32)],
        near_static: &[bool],
        out: &mut Vec<Pair>,
    ) {
        out.clear();
        let periods = self.domain.periods();
        let cut = self.range;
        let cut2 = cut * cut;
        let base = c * NODES;
        let r = Nodes::range(c);
        let own = [&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]];
        let all = [&nodes.x[..], &nodes.y[..], &nodes.z[..]];
        let offset = self.shear.map_or(0.0, |s| s.offset);
        crate::simd_dispatch!(
            candidate_pairs_body,
            own,
            all,
            candidates,
            periods,
            offset,
            cut2,
            out
        );
        if let Some(s) = &self.static_contacts {
            for (local, _) in near_static.iter().enumerate().filter(|(_, f)| **f) {
                let i = base + local;
                s.pairs_near(
                    local as u16,
                    [nodes.x[i], nodes.y[i], nodes.z[i]],
                    cut,
                    &self.domain,
                    out,
                );
            }
        }
    }
}

/// The values [`keep_where`] buffers between appends.
pub(super) const KEEP_CHUNK: usize = 64;

/// Appends to `out` the values `f` makes of `items` that it says to keep, in order, without a
/// branch per item (where about as many are kept as not, a branch would be mispredicted
/// often): every value goes into the buffer `kept` (the caller's, so that it is not zeroed
/// at every call) and the count advances only for kept ones.
#[inline(always)]
pub(super) fn keep_where<I: Copy, T: Copy>(
    items: &[I],
    out: &mut Vec<T>,
    kept: &mut [T; KEEP_CHUNK],
    mut f: impl FnMut(I) -> (T, bool),
) {
    for chunk in items.chunks(KEEP_CHUNK) {
        let mut n = 0;
        for &item in chunk {
            let (value, keep) = f(item);
            // n < KEEP_CHUNK: it counts the kept items of this chunk before this one.
            kept[n % KEEP_CHUNK] = value;
            n += usize::from(keep);
        }
        out.extend_from_slice(&kept[..n]);
    }
}

/// The candidates `(local node, partner)` of one cell closer than `sqrt(cut2)`, appended to
/// `out` in candidate order with their minimum-image displacements: the coordinates are
/// gathered a block at a time, the displacements and distances computed side by side, and the
/// block compacted without a branch per candidate. `own` holds the cell's coordinates, `all`
/// every node's; `offset` is the Lees–Edwards offset (0: none), by which a displacement across
/// the x faces is shifted along y ([`crate::sheared_image`]).
#[inline(always)]
fn candidate_pairs_body(
    own: [&[f64]; 3],
    all: [&[f64]; 3],
    candidates: &[(u16, u32)],
    periods: [f64; 3],
    offset: f64,
    cut2: f64,
    out: &mut Vec<Pair>,
) {
    const BLOCK: usize = 64;
    // Slices of equal lengths, so that one bounds check covers the three axes.
    let own = own.map(|a| &a[..NODES]);
    let all = all.map(|a| &a[..all[0].len()]);
    // The buffers serve every block; lanes a short last block does not fill keep earlier
    // values (minimum images already), which only the rare test for a periodic image reads.
    let mut d = [[0.0f64; BLOCK]; 3];
    let mut keep = [0usize; BLOCK];
    let mut kept = [0u8; BLOCK];
    for chunk in candidates.chunks(BLOCK) {
        for (l, &(i, j)) in chunk.iter().enumerate() {
            let (i, j) = (usize::from(i), j as usize);
            for a in 0..3 {
                d[a][l] = own[a][i] - all[a][j];
            }
        }
        // Displacements past half a period are rare (cells across a periodic boundary): a
        // block with one takes the minimum image of every entry, the identity for the rest.
        // Under shear the x faces come first, and shift the y displacements they wrap.
        if offset != 0.0 {
            sheared_seam(&mut d, periods[0], offset);
        }
        for (d, &period) in d.iter_mut().zip(&periods) {
            if period > 0.0 {
                let half = 0.5 * period;
                if d.iter().fold(false, |any, &v| any | (v.abs() >= half)) {
                    d.iter_mut().for_each(|v| *v = minimum_image(*v, period));
                }
            }
        }
        for (l, k) in keep.iter_mut().enumerate() {
            let r2 = d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l];
            *k = usize::from(r2 < cut2);
        }
        // The places in the block of the kept candidates (a byte each, written for every
        // candidate), then only their pairs written, straight into `out`.
        let mut n = 0;
        for l in 0..chunk.len() {
            // n <= l < BLOCK: it counts the kept candidates before this one.
            kept[n.min(l)] = l as u8;
            n += keep[l];
        }
        out.reserve(n);
        for &l in &kept[..n] {
            let l = usize::from(l);
            let (node, other) = chunk[l];
            out.push(Pair {
                node,
                other,
                d: [d[0][l], d[1][l], d[2][l]],
            });
        }
    }
}

/// The x faces of a block of displacements under the Lees–Edwards offset `offset`: where one
/// spans half the x period `period` or more, every x displacement is wrapped by its
/// [`image_periods`] `m` and its y displacement shifted by `-m offset` (the identity where
/// `m = 0`); the y and z minimum images follow as without shear. The x displacements are then
/// minimum images, which the plain pass leaves as they are.
#[inline(always)]
fn sheared_seam<const N: usize>(d: &mut [[f64; N]; 3], period: f64, offset: f64) {
    let half = 0.5 * period;
    if period > 0.0 && d[0].iter().fold(false, |any, &v| any | (v.abs() >= half)) {
        let [dx, dy, _] = d;
        for (x, y) in dx.iter_mut().zip(dy.iter_mut()) {
            let m = image_periods(*x, period);
            *x -= m * period;
            *y -= m * offset;
        }
    }
}
