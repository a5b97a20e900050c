//! Exact O(N) contact search: a uniform grid over nodes.
//!
//! Buckets are at least the cutoff wide, so every pair of nodes closer than the cutoff lies in
//! the same or in adjacent buckets (also across periodic faces). The grid is rebuilt from scratch
//! by a counting sort in node order, so its content depends only on the positions, never on the
//! number of threads.
//!
//! Under Lees–Edwards shear ([`NodeGrid::rebuild_sheared`]) each node is binned at its image
//! inside the period along x (its y shifted with it by the offset), and the neighbourhood of a
//! bucket at the x faces takes, across them, the y rows around the bucket's sheared image
//! ([`NodeGrid::for_each_near_sheared`]): the sheared image of a bucket is not a bucket.

use crate::boundary::{Axis, Domain};
use crate::state::reserve_len;

/// Counting-sort grid of node indices.
#[derive(Clone, Debug, Default)]
pub struct NodeGrid {
    origin: [f64; 3],
    inv_width: [f64; 3],
    dims: [usize; 3],
    periodic: [bool; 3],
    start: Vec<u32>,
    items: Vec<u32>,
    bucket_of: Vec<u32>,
    /// The smallest bucket width asked for at the last rebuild.
    cutoff: f64,
    /// The Lees–Edwards offset the nodes were binned with (`None`: not sheared).
    shear: Option<f64>,
    /// The largest number of x periods a node was moved by to bin it (sheared grids).
    max_wraps: f64,
}

impl NodeGrid {
    /// An empty grid.
    pub fn new() -> NodeGrid {
        NodeGrid::default()
    }

    /// Rebuilds the grid for nodes at `(x, y, z)` with buckets at least `cutoff` wide.
    ///
    /// On periodic axes the grid spans exactly one period (positions are wrapped when binned);
    /// on other axes it spans the nodes' bounding box.
    pub fn rebuild(&mut self, domain: &Domain, cutoff: f64, x: &[f64], y: &[f64], z: &[f64]) {
        self.shear = None;
        self.layout(domain, cutoff, x, y, z);
        self.bin(x, y, z);
    }

    /// [`NodeGrid::rebuild`] for a domain periodic along x and y under the Lees–Edwards offset
    /// `offset` ([`crate::Shear::offset`]): a node is binned at its image inside the period
    /// along x, `(x - k L_x, y - k offset, z)` for the `k` that puts it there. Where x or y is
    /// not periodic it is [`NodeGrid::rebuild`].
    pub fn rebuild_sheared(
        &mut self,
        domain: &Domain,
        cutoff: f64,
        offset: f64,
        x: &[f64],
        y: &[f64],
        z: &[f64],
    ) {
        self.layout(domain, cutoff, x, y, z);
        if !(self.periodic[0] && self.periodic[1]) {
            self.shear = None;
            self.bin(x, y, z);
            return;
        }
        self.shear = Some(offset);
        let mut wraps = 0.0f64;
        for &v in x {
            wraps = wraps.max(self.wraps(v).abs());
        }
        self.max_wraps = wraps;
        self.bin(x, y, z);
    }

    /// The number of x periods `k` between `x` and the period's range (sheared grids), from
    /// the same rounding as the bucket column ([`NodeGrid::bucket_index`]), so that the two
    /// agree at the faces.
    #[inline]
    fn wraps(&self, x: f64) -> f64 {
        let t = ((x - self.origin[0]) * self.inv_width[0]).floor() as i64;
        t.div_euclid(self.dims[0] as i64) as f64
    }

    /// The extent and bucket counts of the grid for the nodes at `(x, y, z)`.
    fn layout(&mut self, domain: &Domain, cutoff: f64, x: &[f64], y: &[f64], z: &[f64]) {
        self.cutoff = cutoff;
        self.max_wraps = 0.0;
        let n = x.len();
        let coords = [x, y, z];
        let mut extent = [(0.0, cutoff, false); 3];
        let mut dims = [1.0f64; 3];
        for a in 0..3 {
            let (lo, len, periodic) = match domain.axes[a] {
                Axis::Periodic { lo, hi } => (lo, hi - lo, true),
                _ => {
                    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                    for &v in coords[a] {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                    if n == 0 || !(hi - lo).is_finite() {
                        (if n == 0 { 0.0 } else { lo }, cutoff, false)
                    } else {
                        (lo, (hi - lo).max(cutoff), false)
                    }
                }
            };
            extent[a] = (lo, len, periodic);
            dims[a] = (len / cutoff).floor().max(1.0);
        }
        // Buckets only need to be at least the cutoff wide: where the nodes are so sparse that
        // buckets of the cutoff would outnumber them many times (cells far apart, a huge box),
        // wider buckets keep the grid's memory bounded (64 buckets per node, at least 2^24 in
        // all: 64 MiB). The search stays exact.
        let cap = (64 * n).max(1 << 24) as f64;
        while dims.iter().product::<f64>() > cap {
            let f = (dims.iter().product::<f64>() / cap).cbrt().max(1.0 + 1e-9);
            for d in &mut dims {
                *d = (*d / f).floor().max(1.0);
            }
        }
        for a in 0..3 {
            let (lo, len, periodic) = extent[a];
            let mut d = dims[a] as usize;
            if periodic && d < 3 {
                // Fewer than three buckets across a period: one bucket, every pair is checked.
                d = 1;
            }
            self.origin[a] = lo;
            self.dims[a] = d;
            self.periodic[a] = periodic;
            // Width >= cutoff; the last bucket of an open axis absorbs the remainder.
            self.inv_width[a] = d as f64 / len;
        }
    }

    /// Bins the nodes at `(x, y, z)` into the buckets [`NodeGrid::layout`] laid out.
    fn bin(&mut self, x: &[f64], y: &[f64], z: &[f64]) {
        let n = x.len();
        let total = self.dims[0] * self.dims[1] * self.dims[2];
        self.start.clear();
        reserve_len(&mut self.start, total + 1);
        self.start.resize(total + 1, 0);
        self.bucket_of.clear();
        reserve_len(&mut self.bucket_of, n);
        self.bucket_of.resize(n, 0);
        {
            use rayon::prelude::*;
            let mut buckets = std::mem::take(&mut self.bucket_of);
            let this = &*self;
            buckets
                .par_chunks_mut(4096)
                .enumerate()
                .for_each(|(chunk, out)| {
                    for (k, b) in out.iter_mut().enumerate() {
                        let i = chunk * 4096 + k;
                        *b = this.binned_index([x[i], y[i], z[i]]) as u32;
                    }
                });
            self.bucket_of = buckets;
        }
        for &b in &self.bucket_of {
            self.start[b as usize + 1] += 1;
        }
        for b in 0..total {
            self.start[b + 1] += self.start[b];
        }
        self.items.clear();
        reserve_len(&mut self.items, n);
        self.items.resize(n, 0);
        let mut fill: Vec<u32> = self.start[..total].to_vec();
        for (i, &b) in self.bucket_of.iter().enumerate() {
            let slot = &mut fill[b as usize];
            self.items[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    #[inline]
    fn coord(&self, a: usize, v: f64) -> usize {
        let d = self.dims[a];
        let t = ((v - self.origin[a]) * self.inv_width[a]).floor();
        if self.periodic[a] {
            (t as i64).rem_euclid(d as i64) as usize
        } else {
            (t.max(0.0) as usize).min(d - 1)
        }
    }

    /// The bucket holding position `p`.
    #[inline]
    pub fn bucket_index(&self, p: [f64; 3]) -> usize {
        let (i, j, k) = (
            self.coord(0, p[0]),
            self.coord(1, p[1]),
            self.coord(2, p[2]),
        );
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// The bucket a node at `p` was binned in at the last rebuild: [`NodeGrid::bucket_index`],
    /// of its image inside the period along x where the grid is sheared.
    #[inline]
    fn binned_index(&self, p: [f64; 3]) -> usize {
        match self.shear {
            None => self.bucket_index(p),
            Some(offset) => self.bucket_index_sheared(p, offset),
        }
    }

    /// The bucket holding the image of `p` inside the period along x under the Lees–Edwards
    /// offset `offset`, `(x - k L_x, y - k offset, z)` (see [`NodeGrid::rebuild_sheared`]).
    #[inline]
    pub fn bucket_index_sheared(&self, p: [f64; 3], offset: f64) -> usize {
        let k = self.wraps(p[0]);
        let y = if k != 0.0 { p[1] - k * offset } else { p[1] };
        self.bucket_index([p[0], y, p[2]])
    }

    /// The bucket of node `i` as binned at the last rebuild.
    #[inline]
    pub fn bucket_of(&self, i: usize) -> usize {
        self.bucket_of[i] as usize
    }

    /// The node ranges to search around `bucket`: for each of the up to 9 (z, y) rows of the
    /// neighbourhood, the contiguous slice of `items` spanning the x-neighbours (two slices where
    /// a periodic x axis wraps). Calls `f` with each slice of node indices, in a fixed order.
    #[inline]
    pub fn for_each_near(&self, bucket: usize, mut f: impl FnMut(&[u32])) {
        let [dx, dy, _] = self.dims;
        let i = bucket % dx;
        let j = (bucket / dx) % dy;
        let k = bucket / (dx * dy);
        let (rk, nk) = self.near(2, k);
        let (rj, nj) = self.near(1, j);
        // x spans as (first, last) bucket columns, contiguous in memory.
        let mut spans = [(0usize, 0usize); 2];
        let nspans;
        if dx == 1 {
            spans[0] = (0, 0);
            nspans = 1;
        } else if self.periodic[0] {
            if i == 0 {
                spans = [(0, 1), (dx - 1, dx - 1)];
                nspans = 2;
            } else if i == dx - 1 {
                spans = [(0, 0), (dx - 2, dx - 1)];
                nspans = 2;
            } else {
                spans[0] = (i - 1, i + 1);
                nspans = 1;
            }
        } else {
            spans[0] = (i.saturating_sub(1), (i + 1).min(dx - 1));
            nspans = 1;
        }
        for &kk in &rk[..nk] {
            for &jj in &rj[..nj] {
                let row = (kk * dy + jj) * dx;
                for &(a, b) in &spans[..nspans] {
                    let lo = self.start[row + a] as usize;
                    let hi = self.start[row + b + 1] as usize;
                    f(&self.items[lo..hi]);
                }
            }
        }
    }

    /// [`NodeGrid::for_each_near`] on a sheared grid ([`NodeGrid::rebuild_sheared`]) around
    /// `bucket`, the bucket of a node's image inside the period along x under the offset
    /// `offset` ([`NodeGrid::bucket_index_sheared`]): in the columns across the x faces, the y
    /// rows around the bucket's rows shifted by the offset (the partners' images there are
    /// shifted by it), within the cutoff on both sides; every column with one x bucket (a
    /// period of fewer than three), all rows. `margin` (length, at least 0) widens the rows of
    /// every column by that much on both sides along y: for an offset other than the one the
    /// nodes were binned with, `(1 + max_wraps) |offset - binned offset|` covers the move of
    /// their images ([`NodeGrid::max_wraps`]). On a grid that is not sheared it is
    /// [`NodeGrid::for_each_near`].
    pub fn for_each_near_sheared(
        &self,
        bucket: usize,
        offset: f64,
        margin: f64,
        mut f: impl FnMut(&[u32]),
    ) {
        if self.shear.is_none() {
            self.for_each_near(bucket, f);
            return;
        }
        let [dx, dy, _] = self.dims;
        let i = bucket % dx;
        let j = (bucket / dx) % dy;
        let k = bucket / (dx * dy);
        let (rk, nk) = self.near(2, k);
        // (first column, last column, the y shift of the partners' rows there); `None`: every
        // row (all images along x fall in the one column).
        let mut spans = [(0usize, 0usize, Some(0.0f64)); 2];
        let nspans;
        if dx == 1 {
            spans[0] = (0, 0, None);
            nspans = 1;
        } else if i == 0 {
            spans = [(0, 1, Some(0.0)), (dx - 1, dx - 1, Some(offset))];
            nspans = 2;
        } else if i == dx - 1 {
            spans = [(0, 0, Some(-offset)), (dx - 2, dx - 1, Some(0.0))];
            nspans = 2;
        } else {
            spans[0] = (i - 1, i + 1, Some(0.0));
            nspans = 1;
        }
        for &kk in &rk[..nk] {
            for &(a, b, shift) in &spans[..nspans] {
                self.rows_around(j, shift, margin, |jj| {
                    let row = (kk * dy + jj) * dx;
                    let lo = self.start[row + a] as usize;
                    let hi = self.start[row + b + 1] as usize;
                    f(&self.items[lo..hi]);
                });
            }
        }
    }

    /// The largest number of x periods a node was moved by to bin it at the last rebuild (0 on
    /// a grid that is not sheared).
    pub fn max_wraps(&self) -> f64 {
        self.max_wraps
    }

    /// The offset the nodes were binned with (`None`: the grid is not sheared).
    pub fn shear_offset(&self) -> Option<f64> {
        self.shear
    }

    /// The buckets along axis `a` next to bucket coordinate `c` (and `c` itself): up to three,
    /// with their count.
    #[inline]
    fn near(&self, a: usize, c: usize) -> ([usize; 3], usize) {
        let d = self.dims[a];
        if d == 1 {
            ([0, 0, 0], 1)
        } else if self.periodic[a] {
            ([(c + d - 1) % d, c, (c + 1) % d], 3)
        } else {
            let lo = c.saturating_sub(1);
            let hi = (c + 1).min(d - 1);
            let mut r = [0; 3];
            for (n, v) in (lo..=hi).enumerate() {
                r[n] = v;
            }
            (r, hi - lo + 1)
        }
    }

    /// Calls `f` with each y row (once) that can hold a node within the cutoff plus `margin`
    /// along y of a point of row `j` shifted by `shift` (`None`: every row), on a sheared grid.
    #[inline]
    fn rows_around(&self, j: usize, shift: Option<f64>, margin: f64, mut f: impl FnMut(usize)) {
        let dy = self.dims[1];
        let all = |f: &mut dyn FnMut(usize)| (0..dy).for_each(f);
        let Some(s) = shift else {
            return all(&mut f);
        };
        if s == 0.0 && margin == 0.0 {
            let (r, n) = self.near(1, j);
            r[..n].iter().for_each(|&r| f(r));
            return;
        }
        // In units of rows; a row coordinate rounds the same way for the point and its
        // partner, and the allowance covers the rounding of the shift.
        let inv = self.inv_width[1];
        let reach = (self.cutoff + margin) * inv + 1e-9;
        let lo = (j as f64 + s * inv - reach).floor();
        let hi = (j as f64 + 1.0 + s * inv + reach).floor();
        let rows = hi - lo + 1.0;
        if rows.is_nan() || rows >= dy as f64 {
            return all(&mut f);
        }
        let d = dy as i64;
        for r in lo as i64..=hi as i64 {
            f(r.rem_euclid(d) as usize);
        }
    }

    /// The node indices in one bucket, in increasing order.
    #[inline]
    pub fn bucket(&self, bucket: u32) -> &[u32] {
        let b = bucket as usize;
        &self.items[self.start[b] as usize..self.start[b + 1] as usize]
    }

    /// Bytes held by the grid.
    pub fn heap_bytes(&self) -> usize {
        4 * (self.start.capacity() + self.items.capacity() + self.bucket_of.capacity())
    }
}
