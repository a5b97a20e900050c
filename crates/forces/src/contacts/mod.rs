//! The exact contact search: which nodes of different cells are within the adhesion range,
//! found with a uniform node grid and a Verlet list of candidates.
//!
//! Grid buckets are at least `r_A + skin` wide (also across periodic faces), so every pair of
//! nodes of different cells within `r_A + skin` is a candidate; the list is reused until some
//! node has moved more than half the skin, so no pair within `r_A` can be missing; a division
//! or a few fast cells update it in place instead of a rebuild. The pairs are a pure function
//! of the positions: sorted candidates, filtered in order, then the pinned partners.
//!
//! * [`grid`]: the node grid;
//! * `verlet`: the candidate list, its staleness and its builds and updates;
//! * `filter`: the pairs within `r_A` from the candidates, without a branch per candidate;
//! * `normals`: the node normals of the contact nodes, which the friction reads.

mod filter;
pub mod grid;
mod normals;
mod verlet;

use std::sync::Arc;

use cellsim_mesh::{CellMesh, NODES, Vec3};
use rayon::prelude::*;

use crate::state::{reserve_len, trim_slack};
use crate::{Domain, Nodes, PINNED, Pair, Shear, minimum_image};

pub use normals::contact_normals;

/// Default Verlet skin of the contact search (length units): the smallest the adaptive skin
/// takes.
pub const DEFAULT_SKIN: f64 = 0.05;

/// Largest adaptive skin, as a multiple of the smallest.
const SKIN_GROWTH_LIMIT: f64 = 2.0;
/// Factor of each widening or narrowing of the adaptive skin.
const SKIN_STEP: f64 = 1.2;
/// A list gone stale through motion is updated in place around the cells that moved (instead
/// of rebuilt) while they, with the cells updated since the last build, are at most one in
/// this many.
const PARTIAL_UPDATE_SHARE: usize = 16;

/// Immobile interaction partners (pinned cells): a source of contact pairs for a node.
pub trait StaticContacts: Send + Sync + std::fmt::Debug {
    /// Appends to `out` a [`Pair`] (with `other = PINNED`) for every static node within `cutoff`
    /// of the node at `p` (local index `node`), in a deterministic order.
    fn pairs_near(&self, node: u16, p: Vec3, cutoff: f64, domain: &Domain, out: &mut Vec<Pair>);
}

/// A cell's candidate contacts: (local node, global partner), sorted.
type CandidateList = Vec<(u16, u32)>;

/// Candidate contacts within `r_A + skin`, valid while no node has moved more than `skin / 2`
/// since they were found (so no pair within `r_A` can be missing).
#[derive(Clone, Debug, Default)]
struct VerletList {
    skin: f64,
    /// The skin's range: `skin` adapts within it to how long lists last (see
    /// [`ContactSearch::take_pairs`]); equal bounds fix it.
    skin_range: (f64, f64),
    /// Lists handed out since the last build.
    uses: u64,
    /// Grid entries the last build looked at (its cost).
    build_checks: u64,
    /// Candidates of the last build (the cost of filtering them, every step).
    candidate_count: u64,
    /// Per cell: (local node, global partner) sorted, within r_A + skin at the last build.
    candidates: Vec<CandidateList>,
    /// Per node: a pinned partner was within r_A + skin at the last build.
    near_static: Vec<bool>,
    /// Positions at the last build, rounded to f32 (12 bytes per node instead of 24).
    reference: Vec<[f32; 3]>,
    /// Bound on the distance between a node's position at the last build and its f32
    /// reference: the staleness test subtracts it from the allowed displacement.
    reference_slack: f64,
    builds: u64,
    /// The Lees–Edwards offset at the last build (0 without shear).
    offset: f64,
    /// Per cell: its nodes were replaced or appended (a division) since the last build, so the
    /// grid does not hold them where they are; updates after divisions check them directly.
    recent: Vec<bool>,
    /// Updates after divisions since the field was made.
    updates: u64,
    /// Updates around the cells that had moved too far, in place of builds.
    motion_updates: u64,
}

/// The state of the candidate list before a step's pairs are taken from it.
enum Staleness {
    /// Every pair within r_A is among the candidates.
    Fresh,
    /// Some node has moved more than half the skin since the list was built: the nodes of
    /// the cells named first (none named: any node, or a position that is not a number), with
    /// every cell's [`ContactSearch::largest_move`].
    Moved(Vec<usize>, Vec<f64>),
    /// The cells (and their nodes) are not those the list was built for.
    Resized,
}

/// The contact pairs of every cell and the search that keeps them: the node grid, the Verlet
/// list of candidates, and the immobile partners (pinned cells), for the adhesion range `r_A`.
#[derive(Clone, Debug)]
pub struct ContactSearch {
    /// r_A, the contact cutoff.
    range: f64,
    domain: Domain,
    mesh: Arc<CellMesh>,
    /// Whether the normals of the contact nodes are computed with the pairs (the friction
    /// reads them).
    needs_normals: bool,
    grid: grid::NodeGrid,
    pairs: Vec<Vec<Pair>>,
    /// Per cell: the normals of its contact nodes, one per run of equal node in its pairs
    /// (computed with the pairs, read by both friction evaluations of a step).
    normals: Vec<Vec<Vec3>>,
    static_contacts: Option<Arc<dyn StaticContacts>>,
    verlet: VerletList,
    /// Lees–Edwards shear at the present positions (`None`: none).
    shear: Option<Shear>,
}

impl ContactSearch {
    /// A search for pairs within `range` of cells of `mesh` in `domain`; `needs_normals`: also
    /// compute the normals of the contact nodes.
    pub fn new(mesh: Arc<CellMesh>, range: f64, domain: Domain, needs_normals: bool) -> Self {
        ContactSearch {
            range,
            domain,
            mesh,
            needs_normals,
            grid: grid::NodeGrid::new(),
            pairs: Vec::new(),
            normals: Vec::new(),
            static_contacts: None,
            verlet: VerletList {
                skin: DEFAULT_SKIN,
                skin_range: (DEFAULT_SKIN, DEFAULT_SKIN * SKIN_GROWTH_LIMIT),
                ..VerletList::default()
            },
            shear: None,
        }
    }

    /// Whether the normals of the contact nodes are computed with the pairs (from the next
    /// search on).
    pub fn set_normals(&mut self, on: bool) {
        self.needs_normals = on;
    }

    /// Sets the Lees–Edwards shear of the positions the next pairs are found at (`None`: no
    /// shear): pairs across the x faces are then found between the sheared images
    /// ([`crate::sheared_image`]). Only for a domain periodic along x and y (where
    /// it is not, the shear is ignored). The offset may change between calls (it does every
    /// step): the candidate list allows for its change since the list was built. Pinned
    /// partners ([`StaticContacts`]) are found with the plain periodic images.
    pub fn set_shear(&mut self, shear: Option<Shear>) {
        let periodic =
            self.domain.axes[0].period().is_some() && self.domain.axes[1].period().is_some();
        self.shear = shear.filter(|_| periodic);
    }

    /// The Lees–Edwards shear (see [`ContactSearch::set_shear`]).
    pub fn shear(&self) -> Option<Shear> {
        self.shear
    }

    /// The Lees–Edwards shear by reference, as a cell's context holds it.
    pub(crate) fn shear_ref(&self) -> Option<&Shear> {
        self.shear.as_ref()
    }

    /// The Lees–Edwards offset of the present positions (0 without shear).
    #[inline]
    fn offset(&self) -> f64 {
        self.shear.map_or(0.0, |s| s.offset)
    }

    /// How far the sheared images have moved along y since the list was built: the change of
    /// the offset, to the nearest period of y (0 without shear).
    #[inline]
    fn offset_drift(&self) -> f64 {
        match self.shear {
            None => 0.0,
            Some(s) => minimum_image(s.offset - self.verlet.offset, self.domain.periods()[1]).abs(),
        }
    }

    /// The largest move of a node from its reference that keeps the list fresh: half the skin,
    /// less half the offset's drift under shear (a pair across the x faces comes closer by as
    /// much as the drift without either node moving), less the rounding of the references.
    #[inline]
    fn allowed_move(&self) -> f64 {
        0.5 * (self.verlet.skin - self.offset_drift()) - self.verlet.reference_slack
    }

    /// The periods a node's move from its reference is measured with: the domain's, except
    /// that under shear x is measured without its period, so that a cell moved across the x
    /// faces (and shifted along y with its image) counts as moved and gets its candidates anew.
    #[inline]
    fn move_periods(&self) -> [f64; 3] {
        let mut p = self.domain.periods();
        if self.shear.is_some() {
            p[0] = 0.0;
        }
        p
    }

    /// Fixes the Verlet skin (see [`crate::CellSim3dField::with_skin`]).
    pub fn set_skin(&mut self, skin: f64) {
        self.verlet.skin = skin.max(0.0);
        self.verlet.skin_range = (self.verlet.skin, self.verlet.skin);
        self.verlet.reference.clear();
    }

    /// Adds immobile contact partners (pinned cells).
    pub fn set_static_contacts(&mut self, s: Arc<dyn StaticContacts>) {
        self.static_contacts = Some(s);
    }

    /// The domain.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The contact pairs of each cell found by the last [`ContactSearch::prepare`].
    pub fn pairs(&self) -> &[Vec<Pair>] {
        &self.pairs
    }

    /// The contact pairs of cell `c` and the normals of their nodes.
    pub(crate) fn cell(&self, c: usize) -> (&[Pair], &[Vec3]) {
        (&self.pairs[c], &self.normals[c])
    }

    /// The node grid of the last build.
    pub fn grid(&self) -> &grid::NodeGrid {
        &self.grid
    }

    /// How many times the candidate list has been rebuilt.
    pub fn builds(&self) -> u64 {
        self.verlet.builds
    }

    /// How many times the candidate list has been updated in place after a division.
    pub fn updates(&self) -> u64 {
        self.verlet.updates
    }

    /// How many times the candidate list has been updated in place around the few cells whose
    /// nodes had moved too far, instead of rebuilt.
    pub fn motion_updates(&self) -> u64 {
        self.verlet.motion_updates
    }

    /// Bytes held by the grid, the pairs, the normals and the candidates.
    pub fn heap_bytes(&self) -> usize {
        self.grid.heap_bytes()
            + nested_bytes(&self.pairs)
            + nested_bytes(&self.normals)
            + self.verlet.reference.capacity() * std::mem::size_of::<[f32; 3]>()
            + self.verlet.near_static.capacity()
            + self.verlet.recent.capacity()
            + nested_bytes(&self.verlet.candidates)
    }

    /// Finds every cell's contact pairs at the present positions (rebuilding or updating the
    /// candidate list where it has gone stale).
    pub fn prepare(&mut self, nodes: &Nodes) {
        let (mut pairs, mut normals) = self.take_pairs(nodes, None);
        pairs
            .par_iter_mut()
            .zip(normals.par_iter_mut())
            .enumerate()
            .for_each(|(c, (p, n))| self.refresh_pairs(c, nodes, p, n));
        self.put_back(pairs, normals);
    }

    /// After the cells were put in another order (the same nodes at other indices): drops the
    /// candidate list, which names partners by index, and finds every cell's pairs afresh
    /// (a build, as [`ContactSearch::prepare`] after a change of the node count).
    pub fn cells_reordered(&mut self, nodes: &Nodes) {
        self.verlet.reference.clear();
        self.prepare(nodes);
    }

    /// Puts back the lists [`ContactSearch::take_pairs`] handed out, refilled.
    pub(crate) fn put_back(&mut self, pairs: Vec<Vec<Pair>>, normals: Vec<Vec<Vec3>>) {
        self.pairs = pairs;
        self.normals = normals;
    }

    /// After the nodes of the cells `changed` were replaced or appended (divisions: the
    /// mothers' slots and the new cells at the end), every other node being where the last
    /// [`ContactSearch::prepare`] saw it: refreshes the pairs (see
    /// [`ContactSearch::prepare_changed`]) and returns every cell whose forces depend on the
    /// change — the changed cells and every cell in contact with one of them before or after
    /// it — in increasing order.
    pub fn cells_changed(&mut self, nodes: &Nodes, changed: &[usize]) -> Vec<usize> {
        let mut is_changed = vec![false; nodes.cells()];
        for &c in changed {
            is_changed[c] = true;
        }
        let touches = |pairs: &[Vec<Pair>], out: &mut Vec<bool>| {
            for (c, p) in pairs.iter().enumerate() {
                if p.iter()
                    .any(|p| p.other != PINNED && is_changed[p.other as usize / NODES])
                {
                    out[c] = true;
                }
            }
        };
        let mut affected = is_changed.clone();
        touches(&self.pairs, &mut affected);
        self.prepare_changed(nodes, changed);
        touches(&self.pairs, &mut affected);
        (0..affected.len()).filter(|&c| affected[c]).collect()
    }

    /// Refreshes the contact pairs after the nodes of the cells `changed` were replaced or
    /// appended (a division: the mother's slot and the new cells at the end), every other node
    /// being where the last [`ContactSearch::prepare`] saw it. Instead of rebuilding the candidate
    /// list it searches around the changed cells only and updates their neighbours' lists; the
    /// pairs are those [`ContactSearch::prepare`] finds, in the same order. Where the list cannot
    /// be updated (no list yet, another change of the node count, nodes moved too far) it is
    /// [`ContactSearch::prepare`].
    pub fn prepare_changed(&mut self, nodes: &Nodes, changed: &[usize]) {
        let Some(refresh) = self.update_candidates(nodes, changed, None) else {
            self.prepare(nodes);
            return;
        };
        self.verlet.updates += 1;
        let cells = nodes.cells();
        let mut pairs = std::mem::take(&mut self.pairs);
        let mut normals = std::mem::take(&mut self.normals);
        reserve_len(&mut pairs, cells);
        pairs.resize_with(cells, Vec::new);
        reserve_len(&mut normals, cells);
        normals.resize_with(cells, Vec::new);
        pairs
            .par_iter_mut()
            .zip(normals.par_iter_mut())
            .enumerate()
            .filter(|(c, _)| refresh[*c])
            .for_each(|(c, (p, n))| self.refresh_pairs(c, nodes, p, n));
        self.pairs = pairs;
        self.normals = normals;
    }

    /// Rebuilds the candidate list if the nodes have moved too far, then hands out the per-cell
    /// pair lists and their normals (one each per cell, to be refilled by
    /// [`ContactSearch::refresh_pairs`] and put back into `self.pairs` and `self.normals`).
    ///
    /// The skin adapts to the motion, balancing the two costs of the list by counts (so that it
    /// is the same on every machine and thread count): where the grid entries a build looked at,
    /// spread over the steps the list lasted, outnumber the candidates filtered every step, the
    /// next list gets a wider skin (fewer builds while a colony spreads); where they are fewer
    /// than half of them, a narrower one (fewer candidates in a still colony). Lists ended by a
    /// change of the node count (a division) leave it as it is.
    ///
    /// Where only a few cells have moved too far (at most one in [`PARTIAL_UPDATE_SHARE`],
    /// counting those updated since the last build), the list is updated in place around them
    /// instead, as after a division ([`ContactSearch::update_candidates`]): in a growing colony
    /// a handful of fast cells (the daughters of recent divisions, the rim) would otherwise force
    /// a build of the whole list every few steps. The pairs are the same either way.
    ///
    /// `moves`, where given, holds every cell's largest squared move from the list's reference
    /// positions at the present positions ([`ContactSearch::largest_move_of`]), so that they
    /// are not read again here.
    pub(crate) fn take_pairs(
        &mut self,
        nodes: &Nodes,
        moves: Option<&[f64]>,
    ) -> (Vec<Vec<Pair>>, Vec<Vec<Vec3>>) {
        let cells = nodes.cells();
        match self.list_is_stale(nodes, moves) {
            Staleness::Fresh => {}
            Staleness::Moved(moved, largest) => {
                let recent = self.verlet.recent.iter().filter(|&&r| r).count();
                let few =
                    !moved.is_empty() && PARTIAL_UPDATE_SHARE * (moved.len() + recent) <= cells;
                if few
                    && self
                        .update_candidates(nodes, &moved, Some(largest))
                        .is_some()
                {
                    self.verlet.motion_updates += 1;
                } else {
                    self.adapt_skin();
                    self.rebuild_candidates(nodes);
                }
            }
            Staleness::Resized => self.rebuild_candidates(nodes),
        }
        self.verlet.uses += 1;
        reserve_len(&mut self.pairs, cells);
        self.pairs.resize_with(cells, Vec::new);
        self.pairs.truncate(cells);
        reserve_len(&mut self.normals, cells);
        self.normals.resize_with(cells, Vec::new);
        self.normals.truncate(cells);
        (
            std::mem::take(&mut self.pairs),
            std::mem::take(&mut self.normals),
        )
    }

    /// The skin of the next list, from the counted costs of the last one (see
    /// [`ContactSearch::take_pairs`]).
    fn adapt_skin(&mut self) {
        let v = &mut self.verlet;
        let (lo, hi) = v.skin_range;
        let build_per_step = v.build_checks / v.uses.max(1);
        if build_per_step > v.candidate_count {
            v.skin = (v.skin * SKIN_STEP).min(hi);
        } else if 2 * build_per_step < v.candidate_count {
            v.skin = (v.skin / SKIN_STEP).max(lo);
        }
    }

    /// Rebuilds the contact pairs of cell `c` into `p` from the candidate list, and the normals
    /// of their nodes into `n`.
    pub(crate) fn refresh_pairs(
        &self,
        c: usize,
        nodes: &Nodes,
        p: &mut Vec<Pair>,
        n: &mut Vec<Vec3>,
    ) {
        let r = Nodes::range(c);
        self.pairs_from_candidates(
            c,
            nodes,
            &self.verlet.candidates[c],
            &self.verlet.near_static[r.clone()],
            p,
        );
        // A cell that once had more contacts (a squeezed start, a division, a neighbour gone)
        // gives the slack back, so the lists hold about what is in use.
        trim_slack(p);
        // Only the friction reads the normals.
        if !self.needs_normals {
            n.clear();
            n.shrink_to_fit();
            return;
        }
        let neighbours = self.mesh.topology().neighbours();
        let (x, y, z) = (&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]);
        crate::simd_dispatch!(normals::contact_normals_body, neighbours, [x, y, z], p, n);
        trim_slack(n);
    }
}

/// The centre of cell `c`'s bounding box and the radius of the sphere about it that holds the
/// cell's nodes.
fn bounding_sphere(nodes: &Nodes, c: usize) -> ([f64; 3], f64) {
    let r = Nodes::range(c);
    let axes = [&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]];
    let span = axes.map(|a| {
        a.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    });
    let centre = span.map(|(lo, hi)| 0.5 * (lo + hi));
    let radius = span
        .iter()
        .map(|(lo, hi)| 0.5 * (hi - lo))
        .map(|h| h * h)
        .sum::<f64>()
        .sqrt();
    (centre, radius)
}

/// Heap bytes of a list of per-cell lists: their elements' capacity and their headers.
fn nested_bytes<T>(lists: &Vec<Vec<T>>) -> usize {
    lists
        .iter()
        .map(|l| l.capacity() * std::mem::size_of::<T>())
        .sum::<usize>()
        + lists.capacity() * std::mem::size_of::<Vec<T>>()
}
