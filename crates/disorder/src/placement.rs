//! Where pins go: random sequential addition with a hard core, behind the [`Placement`] trait.

use std::collections::HashMap;

use cellsim_forces::minimum_image;
use cellsim_mesh::Vec3;
use cellsim_random::{Purpose, stream, uniform};

/// Smallest distance between pin centres, and between a pin centre and an initial cell's centre:
/// twice CellSim3D's check radius 0.5725.
pub const HARD_CORE_DISTANCE: f64 = 1.145;

/// Distance of a pin centre from a wall: CellSim3D's check radius 0.5725 plus 0.1.
pub const WALL_MARGIN: f64 = 0.6725;

/// A placement that could not be completed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlacementError {
    /// The hard core left no room for all requested pins.
    #[error(
        "placed only {placed} of {requested} pins after {attempts} attempts: the region is too small or the density too high for centres {min_distance} apart (random sequential addition jams near an area fraction of 0.547)"
    )]
    TooDense {
        /// Pins placed.
        placed: usize,
        /// Pins requested.
        requested: usize,
        /// Attempts made.
        attempts: u64,
        /// The hard-core distance.
        min_distance: f64,
    },
    /// The region or a parameter is not usable.
    #[error("{0}")]
    Invalid(String),
}

/// The box in which pin centres may lie: `[lo, hi]` per axis (an axis with `lo == hi` is fixed,
/// as the mid-plane of the epithelial slab), periodic axes wrapping at `hi` (`[lo, hi)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// Lower corner.
    pub lo: Vec3,
    /// Upper corner.
    pub hi: Vec3,
    /// Which axes are periodic (distances use the minimum image; the period is `hi - lo`).
    pub periodic: [bool; 3],
}

impl Region {
    /// A region from its corners and periodic axes.
    pub fn new(lo: Vec3, hi: Vec3, periodic: [bool; 3]) -> Region {
        Region { lo, hi, periodic }
    }

    fn check(&self) -> Result<(), PlacementError> {
        for a in 0..3 {
            let (l, h) = (self.lo[a], self.hi[a]);
            if !(l.is_finite() && h.is_finite() && h >= l) || (self.periodic[a] && h <= l) {
                return Err(PlacementError::Invalid(format!(
                    "the pin region on axis {} is [{l}, {h}]; it must be finite with hi >= lo (hi > lo when periodic)",
                    ["x", "y", "z"][a]
                )));
            }
        }
        Ok(())
    }

    fn periods(&self) -> [f64; 3] {
        std::array::from_fn(|a| {
            if self.periodic[a] {
                self.hi[a] - self.lo[a]
            } else {
                0.0
            }
        })
    }
}

/// A rule that places pin centres in a region, away from the initial cells.
pub trait Placement: std::fmt::Debug + Send + Sync {
    /// The centres, in placement order, a pure function of the arguments. `avoid` are the
    /// centres of the initial cells, which no pin may come closer to than the hard core.
    fn place(
        &self,
        region: &Region,
        avoid: &[Vec3],
        seed: u64,
    ) -> Result<Vec<Vec3>, PlacementError>;
}

/// Uniform random centres with a hard core: random sequential addition (each candidate uniform in
/// the region, rejected when closer than `min_distance` to an accepted pin or an initial cell).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformHardCore {
    /// Number of pins.
    pub count: usize,
    /// Hard-core distance between centres (default [`HARD_CORE_DISTANCE`]).
    pub min_distance: f64,
}

impl UniformHardCore {
    /// `count` pins with the paper's hard core.
    pub fn new(count: usize) -> UniformHardCore {
        UniformHardCore {
            count,
            min_distance: HARD_CORE_DISTANCE,
        }
    }
}

impl Placement for UniformHardCore {
    fn place(
        &self,
        region: &Region,
        avoid: &[Vec3],
        seed: u64,
    ) -> Result<Vec<Vec3>, PlacementError> {
        sequential_addition(self.count, self.min_distance, region, avoid, seed, |_| 1.0)
    }
}

/// Random centres whose density varies linearly along one axis, from `start_weight` at the
/// region's lower end to `end_weight` at its upper end (relative weights; for example a substrate
/// that becomes denser ahead of a front). Same hard core as [`UniformHardCore`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gradient {
    /// Number of pins.
    pub count: usize,
    /// Hard-core distance between centres.
    pub min_distance: f64,
    /// Axis of the gradient (0, 1 or 2).
    pub axis: usize,
    /// Relative density at the lower end (at least 0).
    pub start_weight: f64,
    /// Relative density at the upper end (at least 0).
    pub end_weight: f64,
}

impl Placement for Gradient {
    fn place(
        &self,
        region: &Region,
        avoid: &[Vec3],
        seed: u64,
    ) -> Result<Vec<Vec3>, PlacementError> {
        let (w0, w1) = (self.start_weight, self.end_weight);
        if self.axis > 2
            || !(w0.is_finite() && w1.is_finite() && w0 >= 0.0 && w1 >= 0.0 && w0.max(w1) > 0.0)
        {
            return Err(PlacementError::Invalid(format!(
                "a gradient needs an axis 0..=2 (got {}) and finite weights >= 0, not both 0 (got {w0}, {w1})",
                self.axis
            )));
        }
        let (lo, hi) = (region.lo[self.axis], region.hi[self.axis]);
        let top = w0.max(w1);
        let axis = self.axis;
        sequential_addition(
            self.count,
            self.min_distance,
            region,
            avoid,
            seed,
            move |p| {
                let s = if hi > lo {
                    (p[axis] - lo) / (hi - lo)
                } else {
                    0.5
                };
                (w0 + (w1 - w0) * s) / top
            },
        )
    }
}

/// A hash grid of accepted points for the hard-core test.
struct HardCoreGrid {
    cell: f64,
    periods: [f64; 3],
    lo: Vec3,
    counts: [i64; 3],
    buckets: HashMap<[i64; 3], Vec<Vec3>>,
}

impl HardCoreGrid {
    fn key(&self, p: Vec3) -> [i64; 3] {
        std::array::from_fn(|a| {
            let mut u = p[a] - self.lo[a];
            if self.periods[a] > 0.0 {
                u = u.rem_euclid(self.periods[a]);
            }
            let k = (u / self.cell).floor() as i64;
            if self.periods[a] > 0.0 {
                k.min(self.counts[a] - 1)
            } else {
                k
            }
        })
    }

    fn insert(&mut self, p: Vec3) {
        let k = self.key(p);
        self.buckets.entry(k).or_default().push(p);
    }

    fn free(&self, p: Vec3, d: f64) -> bool {
        let k = self.key(p);
        let d2 = d * d;
        for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let mut q = [k[0] + dx, k[1] + dy, k[2] + dz];
                    for a in 0..3 {
                        if self.periods[a] > 0.0 {
                            q[a] = q[a].rem_euclid(self.counts[a]);
                        }
                    }
                    if let Some(v) = self.buckets.get(&q) {
                        for c in v {
                            let r: [f64; 3] = std::array::from_fn(|a| {
                                minimum_image(p[a] - c[a], self.periods[a])
                            });
                            if r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < d2 {
                                return false;
                            }
                        }
                    }
                }
            }
        }
        true
    }
}

fn sequential_addition(
    count: usize,
    min_distance: f64,
    region: &Region,
    avoid: &[Vec3],
    seed: u64,
    weight: impl Fn(Vec3) -> f64,
) -> Result<Vec<Vec3>, PlacementError> {
    region.check()?;
    if !(min_distance.is_finite() && min_distance >= 0.0) {
        return Err(PlacementError::Invalid(format!(
            "the hard-core distance must be a finite number >= 0, not {min_distance}"
        )));
    }
    let periods = region.periods();
    let cell = min_distance.max(1e-6);
    // Periodic axes: a whole number of hash cells (the last one wider), or a single cell when
    // fewer than three fit, so that the +-1 neighbourhood never wraps onto itself wrongly.
    let mut counts = [0i64; 3];
    for a in 0..3 {
        if periods[a] > 0.0 {
            counts[a] = (periods[a] / cell).floor() as i64;
            if counts[a] < 3 {
                counts[a] = 1;
            }
        }
    }
    let mut grid = HardCoreGrid {
        cell,
        periods,
        lo: region.lo,
        counts,
        buckets: HashMap::new(),
    };
    for &c in avoid {
        grid.insert(c);
    }
    let mut rng = stream(seed, Purpose::Pinning, 0, 0);
    let mut out = Vec::new();
    out.try_reserve_exact(count).map_err(|_| {
        PlacementError::Invalid(format!(
            "{count} pins do not fit in memory ({} bytes of centres alone)",
            (count as u128) * std::mem::size_of::<Vec3>() as u128
        ))
    })?;
    let max_attempts = (count as u64).saturating_mul(200).saturating_add(100_000);
    let mut attempts = 0u64;
    while out.len() < count {
        if attempts >= max_attempts {
            return Err(PlacementError::TooDense {
                placed: out.len(),
                requested: count,
                attempts,
                min_distance,
            });
        }
        attempts += 1;
        let p: Vec3 = std::array::from_fn(|a| {
            let u = uniform(&mut rng);
            region.lo[a] + u * (region.hi[a] - region.lo[a])
        });
        let keep = uniform(&mut rng) < weight(p);
        if keep && grid.free(p, min_distance) {
            grid.insert(p);
            out.push(p);
        }
    }
    Ok(out)
}
