//! Exact O(N) contact search: a uniform grid over nodes.
//!
//! Buckets are at least the cutoff wide, so every pair of nodes closer than the cutoff lies in
//! the same or in adjacent buckets (also across periodic faces). The grid is rebuilt from scratch
//! by a counting sort in node order, so its content depends only on the positions, never on the
//! number of threads.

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
                        *b = this.bucket_index([x[i], y[i], z[i]]) as u32;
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
        let rows = |a: usize, c: usize| -> ([usize; 3], usize) {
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
        };
        let (rk, nk) = rows(2, k);
        let (rj, nj) = rows(1, j);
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
