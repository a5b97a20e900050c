//! The pin set: centres, one shared reference shape, and static spatial indices over both.

use std::sync::Arc;

use cellsim_forces::{Axis, Domain, Pair, StaticContacts, minimum_image};
use cellsim_mesh::{CellMesh, Vec3};

/// The shared reference shape of every pin with a small uniform grid over its nodes, so that a
/// query near a pin visits only the shape nodes in the neighbouring grid cells instead of all 180.
#[derive(Clone, Debug)]
struct ShapeIndex {
    /// Node offsets from the pin centre.
    offsets: Vec<Vec3>,
    /// Largest node distance from the centre.
    reach: f64,
    /// Grid origin (lower corner) and cell size.
    lo: f64,
    cell: f64,
    /// Cells per axis.
    n: usize,
    /// CSR bucket starts (n^3 + 1) into `items`.
    starts: Vec<u32>,
    /// Node indices, bucket after bucket, increasing within a bucket.
    items: Vec<u16>,
}

impl ShapeIndex {
    fn new(offsets: Vec<Vec3>, cell: f64) -> ShapeIndex {
        let reach = offsets
            .iter()
            .map(|o| (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt())
            .fold(0.0, f64::max);
        let lo = -reach - 1e-9;
        let n = ((2.0 * (reach + 1e-9) / cell).ceil() as usize).max(1);
        let bucket = |o: &Vec3| {
            let ix = |v: f64| (((v - lo) / cell) as usize).min(n - 1);
            (ix(o[0]) * n + ix(o[1])) * n + ix(o[2])
        };
        let mut counts = vec![0u32; n * n * n + 1];
        for o in &offsets {
            counts[bucket(o) + 1] += 1;
        }
        for b in 0..n * n * n {
            counts[b + 1] += counts[b];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u16; offsets.len()];
        for (k, o) in offsets.iter().enumerate() {
            let b = bucket(o);
            items[fill[b] as usize] = k as u16;
            fill[b] += 1;
        }
        ShapeIndex {
            offsets,
            reach,
            lo,
            cell,
            n,
            starts: counts,
            items,
        }
    }

    /// Appends a pair for every shape node within `cutoff` of `q` (relative to the pin centre).
    #[inline]
    fn pairs(&self, node: u16, q: Vec3, cutoff: f64, out: &mut Vec<Pair>) {
        let cut2 = cutoff * cutoff;
        let mut push = |k: usize| {
            let o = self.offsets[k];
            let d = [q[0] - o[0], q[1] - o[1], q[2] - o[2]];
            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if r2 < cut2 {
                out.push(Pair {
                    node,
                    other: cellsim_forces::PINNED,
                    d,
                });
            }
        };
        if cutoff > self.cell {
            (0..self.offsets.len()).for_each(&mut push);
            return;
        }
        let n = self.n as i64;
        let range = |v: f64| {
            let a = ((v - cutoff - self.lo) / self.cell).floor() as i64;
            let b = ((v + cutoff - self.lo) / self.cell).floor() as i64;
            (a.max(0), b.min(n - 1))
        };
        let (x0, x1) = range(q[0]);
        let (y0, y1) = range(q[1]);
        let (z0, z1) = range(q[2]);
        for ix in x0..=x1 {
            for iy in y0..=y1 {
                let row = ((ix * n + iy) * n) as usize;
                if z0 > z1 {
                    continue;
                }
                let s = self.starts[row + z0 as usize] as usize;
                let e = self.starts[row + z1 as usize + 1] as usize;
                for &k in &self.items[s..e] {
                    push(k as usize);
                }
            }
        }
    }
}

/// One axis of the centre grid.
#[derive(Clone, Copy, Debug)]
struct GridAxis {
    lo: f64,
    cell: f64,
    n: usize,
    /// Period of a periodic axis (0 otherwise).
    period: f64,
}

impl GridAxis {
    fn bucket(&self, v: f64) -> i64 {
        let mut u = v - self.lo;
        if self.period > 0.0 {
            u = u.rem_euclid(self.period);
        }
        (u / self.cell).floor() as i64
    }
}

/// A set of immobile pinned cells: centres plus one shared reference shape, with a uniform grid
/// over the centres built once.
///
/// The grid's cells are at least as wide as a pin's reach plus the contact range, and wide enough
/// that there are no more cells than pins (so its memory is proportional to the pins); a query
/// visits the neighbouring cells, tests each pin's centre distance, and then the reference shape's
/// own small grid. Pairs are appended in a fixed order (grid cells in index order, pins in
/// placement order within a cell, shape nodes in the shape grid's order), so contacts and forces
/// never depend on threads.
#[derive(Clone, Debug)]
pub struct PinSet {
    centres: Vec<Vec3>,
    /// Centres in bucket order (for locality) with their placement index.
    sorted: Vec<Vec3>,
    starts: Vec<u32>,
    axes: [GridAxis; 3],
    shape: Arc<ShapeIndex>,
}

impl PinSet {
    /// Builds the pin set for `centres` with the rest shape of `mesh`, in `domain` (periodic axes
    /// wrap), indexed for contacts up to `contact_range` (queries with a larger cutoff stay exact
    /// but visit more cells).
    pub fn new(mesh: &CellMesh, centres: Vec<Vec3>, domain: Domain, contact_range: f64) -> PinSet {
        let offsets = mesh.rest().positions().to_vec();
        let shape = Arc::new(ShapeIndex::new(offsets, contact_range.max(1e-3)));
        let reach = shape.reach + contact_range;
        // Cell volume per pin: no more cells than pins.
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for c in &centres {
            for a in 0..3 {
                lo[a] = lo[a].min(c[a]);
                hi[a] = hi[a].max(c[a]);
            }
        }
        if centres.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let mut extent = [0.0; 3];
        for a in 0..3 {
            extent[a] = match domain.axes[a] {
                Axis::Periodic { lo: l, hi: h } => {
                    lo[a] = l;
                    h - l
                }
                _ => hi[a] - lo[a],
            };
        }
        // Axes thinner than one reach-wide cell get one cell; the others share the per-pin volume.
        let wide: Vec<usize> = (0..3).filter(|&a| extent[a] > reach).collect();
        let volume: f64 = wide.iter().map(|&a| extent[a]).product();
        let per_pin = if wide.is_empty() {
            reach
        } else {
            (volume / centres.len().max(1) as f64).powf(1.0 / wide.len() as f64)
        };
        let cell = reach.max(per_pin);
        let axes: [GridAxis; 3] = std::array::from_fn(|a| {
            let period = domain.axes[a].period().unwrap_or(0.0);
            if period > 0.0 {
                let n = ((period / cell).floor() as usize).max(1);
                GridAxis {
                    lo: lo[a],
                    cell: period / n as f64,
                    n,
                    period,
                }
            } else {
                let n = ((extent[a] / cell).floor() as usize + 1).max(1);
                GridAxis {
                    lo: lo[a],
                    cell,
                    n,
                    period: 0.0,
                }
            }
        });
        let bucket_of = |c: &Vec3| {
            let b: [usize; 3] =
                std::array::from_fn(|a| (axes[a].bucket(c[a]).max(0) as usize).min(axes[a].n - 1));
            (b[0] * axes[1].n + b[1]) * axes[2].n + b[2]
        };
        let nb = axes[0].n * axes[1].n * axes[2].n;
        let mut starts = vec![0u32; nb + 1];
        for c in &centres {
            starts[bucket_of(c) + 1] += 1;
        }
        for b in 0..nb {
            starts[b + 1] += starts[b];
        }
        let mut fill = starts.clone();
        let mut sorted = vec![[0.0; 3]; centres.len()];
        for c in &centres {
            let b = bucket_of(c);
            sorted[fill[b] as usize] = *c;
            fill[b] += 1;
        }
        PinSet {
            centres,
            sorted,
            starts,
            axes,
            shape,
        }
    }

    /// The pin centres, in placement order.
    pub fn centres(&self) -> &[Vec3] {
        &self.centres
    }

    /// Number of pins.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// True when there are no pins.
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// The reference shape's node offsets from a pin's centre.
    pub fn shape(&self) -> &[Vec3] {
        &self.shape.offsets
    }

    /// Largest distance of a shape node from the pin centre.
    pub fn reach(&self) -> f64 {
        self.shape.reach
    }

    /// Number of cells of the centre grid.
    pub fn grid_cells(&self) -> usize {
        self.starts.len() - 1
    }

    /// Bytes held by the set (centres twice, grid, shape), proportional to the number of pins.
    pub fn heap_bytes(&self) -> usize {
        (self.centres.capacity() + self.sorted.capacity()) * std::mem::size_of::<Vec3>()
            + self.starts.capacity() * 4
            + self.shape.offsets.capacity() * std::mem::size_of::<Vec3>()
            + self.shape.starts.capacity() * 4
            + self.shape.items.capacity() * 2
    }

    /// Indices of pins (in placement order) whose centre lies within `radius` of `p`, found by
    /// the grid; for tests and diagnostics.
    pub fn centres_near(&self, p: Vec3, radius: f64, domain: &Domain) -> Vec<Vec3> {
        let mut found = Vec::new();
        let periods = domain.periods();
        self.visit(p, radius, |c| {
            let d: [f64; 3] = std::array::from_fn(|a| minimum_image(p[a] - c[a], periods[a]));
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= radius * radius {
                found.push(*c);
            }
        });
        found
    }

    /// Calls `f` on every centre in the grid cells that may hold centres within `radius` of `p`.
    #[inline]
    fn visit(&self, p: Vec3, radius: f64, mut f: impl FnMut(&Vec3)) {
        if self.sorted.is_empty() {
            return;
        }
        let mut ranges = [[0i64; 2]; 3];
        let mut all = [false; 3];
        for a in 0..3 {
            let ax = &self.axes[a];
            let n = ax.n as i64;
            if ax.period > 0.0 {
                let k = (radius / ax.cell).ceil() as i64;
                let b = ax.bucket(p[a]);
                if 2 * k + 1 >= n {
                    all[a] = true;
                    ranges[a] = [0, n - 1];
                } else {
                    ranges[a] = [b - k, b + k];
                }
            } else {
                let b0 = ((p[a] - radius - ax.lo) / ax.cell).floor() as i64;
                let b1 = ((p[a] + radius - ax.lo) / ax.cell).floor() as i64;
                let (b0, b1) = (b0.max(0), b1.min(n - 1));
                if b0 > b1 {
                    return;
                }
                ranges[a] = [b0, b1];
                all[a] = true;
            }
        }
        let (nx, ny, nz) = (
            self.axes[0].n as i64,
            self.axes[1].n as i64,
            self.axes[2].n as i64,
        );
        let wrap = |b: i64, n: i64, all: bool| if all { b } else { b.rem_euclid(n) };
        for bx in ranges[0][0]..=ranges[0][1] {
            let ix = wrap(bx, nx, all[0]);
            for by in ranges[1][0]..=ranges[1][1] {
                let iy = wrap(by, ny, all[1]);
                for bz in ranges[2][0]..=ranges[2][1] {
                    let iz = wrap(bz, nz, all[2]);
                    let b = ((ix * ny + iy) * nz + iz) as usize;
                    let (s, e) = (self.starts[b] as usize, self.starts[b + 1] as usize);
                    for c in &self.sorted[s..e] {
                        f(c);
                    }
                }
            }
        }
    }
}

impl StaticContacts for PinSet {
    fn pairs_near(&self, node: u16, p: Vec3, cutoff: f64, domain: &Domain, out: &mut Vec<Pair>) {
        let periods = domain.periods();
        let reach = self.shape.reach + cutoff;
        let reach2 = reach * reach;
        let shape = &self.shape;
        self.visit(p, reach, |c| {
            let q = [
                minimum_image(p[0] - c[0], periods[0]),
                minimum_image(p[1] - c[1], periods[1]),
                minimum_image(p[2] - c[2], periods[2]),
            ];
            if q[0] * q[0] + q[1] * q[1] + q[2] * q[2] <= reach2 {
                shape.pairs(node, q, cutoff, out);
            }
        });
    }
}
