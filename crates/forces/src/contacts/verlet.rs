//! The candidate list: its builds, its staleness, and its updates in place after divisions
//! and around fast cells.

use cellsim_mesh::NODES;
use rayon::prelude::*;

use super::filter::{KEEP_CHUNK, keep_where};
use super::{CandidateList, ContactSearch, Staleness, bounding_sphere};
use crate::state::{reserve_len, trim_slack};
use crate::{Nodes, minimum_image, sheared_image};

impl ContactSearch {
    /// Candidates of cell `c` within `cut`: partner nodes of other cells, sorted by (node,
    /// partner), and for each node whether a pinned partner is within `cut`.
    ///
    /// The cell's nodes are taken bucket by bucket: the nodes of other cells around a bucket
    /// are gathered once, with their coordinates side by side, for all of the cell's nodes in
    /// it (some five), and the cell's own nodes (two thirds of those around) are left out
    /// before any distance is computed. The count returned is the one a search node by node
    /// would make (every node around each node), which sets the skin (see `adapt_skin`).
    fn find_candidates(
        &self,
        c: usize,
        nodes: &Nodes,
        cut: f64,
        out: &mut CandidateList,
        near_static: &mut [bool],
    ) -> u64 {
        out.clear();
        let mut checks = 0;
        let periods = self.domain.periods();
        let cut2 = cut * cut;
        let own = Nodes::range(c);
        let (lo, hi) = (own.start as u32, own.end as u32);
        let mut by_bucket: Vec<(u32, u16)> = own
            .clone()
            .map(|i| (self.grid.bucket_of(i) as u32, (i - own.start) as u16))
            .collect();
        by_bucket.sort_unstable();
        let mut around: Vec<(u32, [f64; 3])> = Vec::new();
        let mut kept = [(0, 0); KEEP_CHUNK];
        for group in by_bucket.chunk_by(|a, b| a.0 == b.0) {
            around.clear();
            let mut seen = 0;
            let mut gather = |items: &[u32]| {
                seen += items.len() as u64;
                around.extend(items.iter().filter(|&&j| j < lo || j >= hi).map(|&j| {
                    let k = j as usize;
                    (j, [nodes.x[k], nodes.y[k], nodes.z[k]])
                }));
            };
            let bucket = group[0].0 as usize;
            match self.shear {
                None => self.grid.for_each_near(bucket, &mut gather),
                Some(s) => self
                    .grid
                    .for_each_near_sheared(bucket, s.offset, 0.0, &mut gather),
            }
            checks += seen * group.len() as u64;
            for &(_, local) in group {
                let i = own.start + local as usize;
                let (xi, yi, zi) = (nodes.x[i], nodes.y[i], nodes.z[i]);
                if let Some(s) = self.shear {
                    keep_where(&around, out, &mut kept, |(j, p)| {
                        let d = sheared_image([xi - p[0], yi - p[1], zi - p[2]], periods, s.offset);
                        ((local, j), d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut2)
                    });
                    continue;
                }
                keep_where(&around, out, &mut kept, |(j, p)| {
                    let dx = minimum_image(xi - p[0], periods[0]);
                    let dy = minimum_image(yi - p[1], periods[1]);
                    let dz = minimum_image(zi - p[2], periods[2]);
                    ((local, j), dx * dx + dy * dy + dz * dz < cut2)
                });
            }
        }
        // The same set a search node by node finds, in the same order.
        out.sort_unstable();
        if let Some(s) = &self.static_contacts {
            let mut scratch = Vec::new();
            for (local, flag) in near_static[..NODES].iter_mut().enumerate() {
                let i = own.start + local;
                scratch.clear();
                let p = [nodes.x[i], nodes.y[i], nodes.z[i]];
                s.pairs_near(local as u16, p, cut, &self.domain, &mut scratch);
                *flag = !scratch.is_empty();
            }
        } else {
            near_static[..NODES].fill(false);
        }
        // A list that once held more (a squeezed start, a wider skin) gives the slack back.
        trim_slack(out);
        checks
    }

    /// Whether the candidate list still covers every pair within r_A, and if not, why.
    /// `moves`, where given for every cell, holds each cell's [`ContactSearch::largest_move`]
    /// at the present positions (computed by the caller while they were in cache); otherwise
    /// they are computed here.
    pub(super) fn list_is_stale(&self, nodes: &Nodes, moves: Option<&[f64]>) -> Staleness {
        let v = &self.verlet;
        if v.reference.len() != nodes.len() || v.candidates.len() != nodes.cells() {
            return Staleness::Resized;
        }
        if self.allowed_move() <= 0.0 {
            return Staleness::Moved(Vec::new(), Vec::new());
        }
        let largest: Vec<f64> = match moves {
            Some(m) if m.len() == nodes.cells() => m.to_vec(),
            _ => (0..nodes.cells())
                .into_par_iter()
                .map(|c| self.largest_move(c, nodes))
                .collect(),
        };
        self.staleness_of(largest)
    }

    /// The staleness of the list given each cell's [`ContactSearch::largest_move`].
    fn staleness_of(&self, largest: Vec<f64>) -> Staleness {
        let allowed = self.allowed_move();
        // NaN positions force a full rebuild.
        if allowed <= 0.0 || largest.iter().any(|m| m.is_nan()) {
            return Staleness::Moved(Vec::new(), Vec::new());
        }
        let limit = allowed * allowed;
        let moved: Vec<usize> = (0..largest.len()).filter(|&c| largest[c] > limit).collect();
        if moved.is_empty() {
            Staleness::Fresh
        } else {
            Staleness::Moved(moved, largest)
        }
    }

    /// The largest squared displacement of a node of cell `c` from its reference (NaN where
    /// a position is not a number). Along periodic axes the displacement is taken to the
    /// nearest image (to within a tie at half a period, where either is as far).
    fn largest_move(&self, c: usize, nodes: &Nodes) -> f64 {
        let r = Nodes::range(c);
        self.largest_move_of(c, [&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]])
    }

    /// [`ContactSearch::largest_move`] of cell `c` with its nodes at `xyz` (NaN where the list
    /// holds no reference for the cell).
    pub(crate) fn largest_move_of(&self, c: usize, xyz: [&[f64]; 3]) -> f64 {
        let r = Nodes::range(c);
        match self.verlet.reference.get(r) {
            Some(reference) if xyz.iter().all(|a| a.len() == NODES) => {
                let periods = self.move_periods();
                crate::simd_dispatch!(largest_move_body, xyz, reference, periods)
            }
            _ => f64::NAN,
        }
    }

    /// Updates the candidate list in place after the cells `changed` got new nodes (see
    /// [`ContactSearch::prepare_changed`]); returns the cells whose pairs must be refreshed, or
    /// `None` where the list cannot be updated.
    ///
    /// A changed node's reference is where it is now; every other node is within half the skin
    /// of its own reference (checked), so a partner of a changed node that can come within r_A
    /// while the list stays fresh is now within `r_A + 1.5 skin` of it. Partners the grid holds
    /// at their references are searched around the changed node's bucket; nodes changed since
    /// the last build (not in the grid where they are) are checked directly, cell by cell
    /// within reach of their bounding boxes. The lists stay symmetric and sorted, so the pairs
    /// filtered from them are a full build's, in its order.
    ///
    /// `moves`, where given, holds every cell's [`ContactSearch::largest_move`] for the
    /// present positions and references: only the changed cells' are then computed anew.
    pub(super) fn update_candidates(
        &mut self,
        nodes: &Nodes,
        changed: &[usize],
        moves: Option<Vec<f64>>,
    ) -> Option<Vec<bool>> {
        let cells = nodes.cells();
        let old = self.verlet.candidates.len();
        if old == 0 || cells < old || self.verlet.reference.len() != old * NODES {
            return None;
        }
        let mut is_changed = vec![false; cells];
        for &c in changed {
            *is_changed.get_mut(c)? = true;
        }
        if is_changed[old..].iter().any(|c| !c) {
            return None;
        }
        let changed: Vec<usize> = (0..cells).filter(|&c| is_changed[c]).collect();
        // The changed nodes' references: where they are now. The mothers' lists name the
        // neighbours that hold entries for the old nodes.
        let v = &mut self.verlet;
        let mut touched = vec![false; cells];
        for &c in changed.iter().filter(|&&c| c < old) {
            for &(_, j) in &v.candidates[c] {
                touched[j as usize / NODES] = true;
            }
        }
        reserve_len(&mut v.candidates, cells);
        v.candidates.resize_with(cells, Vec::new);
        reserve_len(&mut v.reference, cells * NODES);
        v.reference.resize(cells * NODES, [0.0; 3]);
        let mut largest = 0.0f64;
        for &c in &changed {
            for i in Nodes::range(c) {
                let p = [nodes.x[i], nodes.y[i], nodes.z[i]];
                v.reference[i] = p.map(|x| x as f32);
                largest = p.iter().fold(largest, |m, x| m.max(x.abs()));
            }
        }
        v.reference_slack = v
            .reference_slack
            .max(3f64.sqrt() * largest * 2f64.powi(-23));
        let staleness = match moves {
            Some(mut moves) if moves.len() == cells => {
                for &c in &changed {
                    moves[c] = self.largest_move(c, nodes);
                }
                self.staleness_of(moves)
            }
            _ => self.list_is_stale(nodes, None),
        };
        if !matches!(staleness, Staleness::Fresh) {
            return None;
        }
        let v = &mut self.verlet;
        reserve_len(&mut v.recent, cells);
        v.recent.resize(cells, false);
        for &c in &changed {
            v.recent[c] = true;
        }
        let boxes: Vec<(usize, [f64; 3], f64)> = (0..cells)
            .filter(|&c| self.verlet.recent[c])
            .map(|c| {
                let (centre, radius) = bounding_sphere(nodes, c);
                (c, centre, radius)
            })
            .collect();
        let found: Vec<(CandidateList, Vec<bool>, u64)> = changed
            .par_iter()
            .map(|&c| self.changed_candidates(c, nodes, &boxes))
            .collect();
        let checks = found.iter().map(|f| f.2).sum::<u64>();
        // Every new candidate of a changed cell, seen from its partner's side.
        let mut incoming: Vec<CandidateList> = vec![Vec::new(); cells];
        for (&c, (list, _, _)) in changed.iter().zip(&found) {
            for &(local, j) in list {
                let other = j as usize / NODES;
                if !is_changed[other] {
                    touched[other] = true;
                    incoming[other].push((
                        (j as usize % NODES) as u16,
                        (c * NODES) as u32 + local as u32,
                    ));
                }
            }
        }
        let v = &mut self.verlet;
        v.candidates
            .par_iter_mut()
            .zip(incoming.par_iter_mut())
            .enumerate()
            .filter(|(c, _)| touched[*c] && !is_changed[*c])
            .for_each(|(_, (list, add))| {
                list.retain(|&(_, j)| !is_changed[j as usize / NODES]);
                list.append(add);
                list.sort_unstable();
                list.dedup();
            });
        reserve_len(&mut v.near_static, cells * NODES);
        v.near_static.resize(cells * NODES, false);
        for (&c, (list, flags, _)) in changed.iter().zip(found) {
            v.candidates[c] = list;
            v.near_static[Nodes::range(c)].copy_from_slice(&flags);
            touched[c] = true;
        }
        v.candidate_count = v.candidates.iter().map(|c| c.len() as u64).sum();
        v.build_checks += checks;
        Some(touched)
    }

    /// Candidates of the changed cell `c` (see [`ContactSearch::update_candidates`]), sorted
    /// by (node, partner), for each node whether a pinned partner is within `r_A + skin`, and
    /// the number of nodes looked at.
    fn changed_candidates(
        &self,
        c: usize,
        nodes: &Nodes,
        recent: &[(usize, [f64; 3], f64)],
    ) -> (CandidateList, Vec<bool>, u64) {
        let periods = self.domain.periods();
        let skin = self.verlet.skin;
        let cut = self.range + skin;
        // Under shear the offset has drifted since the build: a partner can come within r_A
        // from half the drift farther (the rest of the drift is taken off the nodes' allowed
        // move), and the grid's nodes, binned at the build's offset, lie up to the drift
        // farther along y than where the present offset puts their images, once more for each
        // period along x they were moved by to bin them.
        let drift = self.offset_drift();
        let offset = self.offset();
        let reach = cut + 0.5 * skin + 0.5 * drift;
        let reach2 = reach * reach;
        let margin = (1.0 + self.grid.max_wraps()) * drift;
        let (centre, radius) = bounding_sphere(nodes, c);
        let near_recent: Vec<usize> = recent
            .iter()
            .filter(|&&(r, rc, rr)| {
                let within = radius + rr + reach;
                let d: [f64; 3] = if self.shear.is_some() {
                    // The nearest image along x is the one sheared_image takes only where the
                    // reach is less than half the period; beyond, every cell is checked.
                    if within >= 0.5 * periods[0] {
                        return r != c;
                    }
                    sheared_image(std::array::from_fn(|a| centre[a] - rc[a]), periods, offset)
                } else {
                    std::array::from_fn(|a| minimum_image(centre[a] - rc[a], periods[a]))
                };
                r != c && (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() <= within
            })
            .map(|&(r, _, _)| r)
            .collect();
        let mut out = Vec::new();
        let mut flags = vec![false; NODES];
        let mut scratch = Vec::new();
        let mut checks = 0;
        let own = Nodes::range(c);
        for i in own.clone() {
            let (xi, yi, zi) = (nodes.x[i], nodes.y[i], nodes.z[i]);
            let local = (i - own.start) as u16;
            let first = out.len();
            let mut check = |j: usize| {
                checks += 1;
                let d = [xi - nodes.x[j], yi - nodes.y[j], zi - nodes.z[j]];
                let d = if self.shear.is_some() {
                    sheared_image(d, periods, offset)
                } else {
                    std::array::from_fn(|a| minimum_image(d[a], periods[a]))
                };
                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach2 {
                    out.push((local, j as u32));
                }
            };
            let mut each = |items: &[u32]| {
                for &j in items {
                    if !self.verlet.recent[j as usize / NODES] {
                        check(j as usize);
                    }
                }
            };
            if self.shear.is_some() {
                let bucket = self.grid.bucket_index_sheared([xi, yi, zi], offset);
                self.grid
                    .for_each_near_sheared(bucket, offset, margin, &mut each);
            } else {
                self.grid
                    .for_each_near(self.grid.bucket_index([xi, yi, zi]), &mut each);
            }
            for &r in &near_recent {
                Nodes::range(r).for_each(&mut check);
            }
            out[first..].sort_unstable();
            if let Some(s) = &self.static_contacts {
                scratch.clear();
                s.pairs_near(local, [xi, yi, zi], cut, &self.domain, &mut scratch);
                flags[local as usize] = !scratch.is_empty();
            }
        }
        (out, flags, checks)
    }

    pub(super) fn rebuild_candidates(&mut self, nodes: &Nodes) {
        let cut = self.range + self.verlet.skin;
        match self.shear {
            None => self
                .grid
                .rebuild(&self.domain, cut, &nodes.x, &nodes.y, &nodes.z),
            Some(s) => {
                self.grid
                    .rebuild_sheared(&self.domain, cut, s.offset, &nodes.x, &nodes.y, &nodes.z)
            }
        }
        self.verlet.offset = self.offset();
        let mut candidates = std::mem::take(&mut self.verlet.candidates);
        let mut near = std::mem::take(&mut self.verlet.near_static);
        reserve_len(&mut candidates, nodes.cells());
        candidates.resize_with(nodes.cells(), Vec::new);
        candidates.truncate(nodes.cells());
        near.clear();
        reserve_len(&mut near, nodes.len());
        near.resize(nodes.len(), false);
        self.verlet.build_checks = candidates
            .par_iter_mut()
            .zip(near.par_chunks_mut(NODES))
            .enumerate()
            .map(|(c, (cand, flags))| self.find_candidates(c, nodes, cut, cand, flags))
            .sum();
        self.verlet.candidate_count = candidates.iter().map(|c| c.len() as u64).sum();
        self.verlet.candidates = candidates;
        self.verlet.near_static = near;
        self.verlet.reference.clear();
        reserve_len(&mut self.verlet.reference, nodes.len());
        self.verlet.reference.extend(
            (0..nodes.len()).map(|i| [nodes.x[i] as f32, nodes.y[i] as f32, nodes.z[i] as f32]),
        );
        // Rounding to f32 moves a coordinate by at most |x| 2^-24; twice that per axis, over
        // three axes, also covers the rounding of the f64 subtraction in the staleness test.
        let largest = [&nodes.x, &nodes.y, &nodes.z]
            .iter()
            .flat_map(|a| a.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        self.verlet.reference_slack = 3f64.sqrt() * largest * 2f64.powi(-23);
        self.verlet.builds += 1;
        self.verlet.uses = 0;
        self.verlet.recent.clear();
        reserve_len(&mut self.verlet.recent, nodes.cells());
        self.verlet.recent.resize(nodes.cells(), false);
    }
}

/// The largest squared distance of the nodes at `[x, y, z]` (at most [`NODES`]) from their
/// `reference`s (NaN if any is NaN), with the displacement along an axis of period `p > 0`
/// taken as `d - p floor(d / p + 1/2)`: one axis at a time over the nodes, without branches,
/// so that the loops run several nodes at once.
#[inline(always)]
fn largest_move_body(xyz: [&[f64]; 3], reference: &[[f32; 3]], periods: [f64; 3]) -> f64 {
    let n = xyz[0].len().min(reference.len()).min(NODES);
    let mut d2 = [0.0f64; NODES];
    for (a, (x, p)) in xyz.into_iter().zip(periods).enumerate() {
        let (x, r) = (&x[..n], &reference[..n]);
        if p > 0.0 {
            let inv = 1.0 / p;
            for i in 0..n {
                let d = x[i] - f64::from(r[i][a]);
                let d = d - p * (d * inv + 0.5).floor();
                d2[i] += d * d;
            }
        } else {
            for i in 0..n {
                let d = x[i] - f64::from(r[i][a]);
                d2[i] += d * d;
            }
        }
    }
    let mut largest = 0.0f64;
    let mut nan = false;
    for &v in &d2[..n] {
        nan |= v.is_nan();
        largest = if v > largest { v } else { largest };
    }
    if nan { f64::NAN } else { largest }
}
