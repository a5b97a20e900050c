//! The cells' order in memory. A division leaves its first daughter in the mother's place and
//! appends the second, so after a few generations a cell's neighbours in the colony lie
//! anywhere in the arrays and every contact reads its partner from a far place in memory. The
//! simulation puts its cells back in spatial order (the Morton order of [`spatial_order`])
//! whenever divisions take the colony past one of a fixed sequence of sizes ([`reorder_due`]):
//! a pure function of the state, so that runs on any number of threads and runs resumed from a
//! checkpoint reorder at the same steps.

use cellsim_mesh::Vec3;

/// The first colony size at which the cells are put in spatial order; each next size is an
/// eighth more than the one before, rounded up (16, 18, 21, 24, 27, 31, 35, ...).
pub const FIRST_REORDER_SIZE: usize = 16;

/// The smallest size of the sequence that starts at [`FIRST_REORDER_SIZE`] above `n`.
pub fn next_reorder_size(n: usize) -> usize {
    let mut size = FIRST_REORDER_SIZE;
    while size <= n {
        size += size.div_ceil(8);
    }
    size
}

/// Whether a step that took the colony from `before` to `after` cells passed a size of the
/// sequence ([`next_reorder_size`]).
pub fn reorder_due(before: usize, after: usize) -> bool {
    after > before && next_reorder_size(before) <= after
}

/// The last box per axis of the Morton code (21 bits of each coordinate in 63 bits).
const LAST_BOX: u64 = (1 << 21) - 1;

/// Spreads the low 21 bits of `v` to every third bit.
fn spread(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// The cells listed along the Morton (Z-order) curve through boxes of side `bin` counted from
/// the lowest centre on each axis, cells in one box by stable id: cell `k` of the new order is
/// cell `order[k]` of the present one. A centre that is not a number counts as in the first
/// box; a colony wider than 2^21 boxes shares the last ones.
pub fn spatial_order(centres: &[Vec3], ids: &[u64], bin: f64) -> Vec<usize> {
    let lo = centres.iter().fold([f64::INFINITY; 3], |m, c| {
        [m[0].min(c[0]), m[1].min(c[1]), m[2].min(c[2])]
    });
    let keys: Vec<(u64, u64)> = centres
        .iter()
        .zip(ids)
        .map(|(c, &id)| {
            // `as` saturates: a NaN is box 0, and so is a box below the first.
            let b = |a: usize| (((c[a] - lo[a]) / bin).floor() as u64).min(LAST_BOX);
            (spread(b(0)) | spread(b(1)) << 1 | spread(b(2)) << 2, id)
        })
        .collect();
    let mut order: Vec<usize> = (0..centres.len()).collect();
    order.sort_unstable_by_key(|&c| keys[c]);
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sizes_grow_by_an_eighth_from_sixteen() {
        let mut sizes = vec![next_reorder_size(0)];
        while sizes.len() < 8 {
            sizes.push(next_reorder_size(*sizes.last().unwrap()));
        }
        assert_eq!(sizes, [16, 18, 21, 24, 27, 31, 35, 40]);
        assert_eq!(next_reorder_size(17), 18);
        assert!(reorder_due(15, 16) && reorder_due(17, 19) && reorder_due(10, 40));
        assert!(!reorder_due(16, 17) && !reorder_due(18, 20) && !reorder_due(20, 20));
        // A colony that loses cells (none of the model's operations does) never reorders.
        assert!(!reorder_due(40, 16));
    }

    #[test]
    fn spreading_interleaves_bits() {
        assert_eq!(spread(0b1011), 0b001_000_001_001);
        assert_eq!(spread(0x1f_ffff), 0x1249_2492_4924_9249);
        assert_eq!(spread(1 << 21), 0, "only 21 bits");
    }

    #[test]
    fn a_shuffled_grid_comes_back_in_z_order() {
        // A 4 x 4 grid of boxes in the plane z = 0, listed in a scrambled order; box (i, j) has
        // Morton code i + 2j in its low bits and the codes of the 2 x 2 quadrants follow.
        let z_order = [
            (0, 0),
            (1, 0),
            (0, 1),
            (1, 1),
            (2, 0),
            (3, 0),
            (2, 1),
            (3, 1),
            (0, 2),
            (1, 2),
            (0, 3),
            (1, 3),
            (2, 2),
            (3, 2),
            (2, 3),
            (3, 3),
        ];
        let scrambled: Vec<usize> = (0..16).map(|k| (7 * k + 3) % 16).collect();
        let centres: Vec<Vec3> = scrambled
            .iter()
            .map(|&k| {
                let (i, j) = z_order[k];
                [2.0 * i as f64 + 0.5, 2.0 * j as f64 - 5.0, 1.0]
            })
            .collect();
        let ids: Vec<u64> = (100..116).collect();
        let order = spatial_order(&centres, &ids, 2.0);
        let boxes: Vec<(usize, usize)> = order.iter().map(|&c| z_order[scrambled[c]]).collect();
        assert_eq!(boxes, z_order);
    }

    #[test]
    fn cells_in_one_box_go_by_id_and_nan_goes_first() {
        let centres = [
            [0.5, 0.5, 0.0],
            [0.1, 0.2, 0.0],
            [f64::NAN, 3.0, 0.0],
            [0.0, 0.0, 0.0],
        ];
        let ids = [7, 3, 9, 5];
        assert_eq!(spatial_order(&centres, &ids, 1.0), [1, 3, 0, 2]);
        // With the NaN cell's y in the first box it precedes them: x NaN is box 0 too.
        let centres = [[0.5, 0.5, 0.0], [0.1, 0.2, 0.0], [f64::NAN, 0.0, 0.0]];
        assert_eq!(spatial_order(&centres, &[7, 3, 1], 1.0), [2, 1, 0]);
        assert!(spatial_order(&[], &[], 1.0).is_empty());
    }
}
