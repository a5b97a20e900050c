//! Cell division for C180 cells (CellSim3D §9): the trigger, the division plane, and the
//! construction of the two daughters.
//!
//! A cell divides when its volume exceeds `V_div` and it is nearly spherical
//! (`|1 - psi| <= 0.05`). The plane passes through the centre of mass with a random normal:
//! uniform on the sphere, or uniform among the directions perpendicular to a given vector `b` (so
//! that the plane contains `b`; the epithelial mode uses `b = (0, 0, 1)` and daughters lie side by
//! side in the monolayer). Both daughters keep all 180 nodes: nodes on a daughter's side of a plane
//! shifted by the half gap keep their position, the others are projected onto that plane, so the
//! two flat faces end up `2 h` apart. An asymmetric division moves the gap off the centre: with a
//! fraction `a` drawn uniformly in [0, 1) per division, daughter 1's plane lies `2 (1 - a) h`
//! along the normal and daughter 2's `2 a h` against it (CellSim3D's `asymDivision`, with the
//! gap `2 h` its repulsion range); a symmetric division is `a = 1/2`.
//!
//! ```
//! use cellsim_division::{PlaneMode, split};
//! use cellsim_mesh::CellMesh;
//!
//! let mesh = CellMesh::c180();
//! let (x, y, z) = mesh.rest().coordinates();
//! let d = split([&x, &y, &z], [0.0; 3], [1.0, 0.0, 0.0], 0.1);
//! // Daughter 1 lies on the +x side of x = 0.1, daughter 2 on the -x side of x = -0.1.
//! assert!(d.first[0].iter().all(|&v| v >= 0.1 - 1e-12));
//! assert!(d.second[0].iter().all(|&v| v <= -0.1 + 1e-12));
//! # let _ = PlaneMode::Isotropic;
//! ```

use cellsim_mesh::geometry::{self, Shape};
use cellsim_mesh::{NODES, Topology, Vec3};
use cellsim_random::{self as random, Purpose};

/// How the division plane's normal is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlaneMode {
    /// Normal uniform on the unit sphere (Marsaglia's method).
    Isotropic,
    /// Normal uniform on the circle perpendicular to the vector, so the plane contains it.
    Containing(Vec3),
}

/// Division parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivisionParams {
    /// V_div: a cell divides once its volume is strictly above this. Paper: 2.9.
    pub volume_threshold: f64,
    /// Maximum |1 - sphericity| for division, or `None` to skip the test. CellSim3D: 0.05.
    pub sphericity_tolerance: Option<f64>,
    /// Half gap h between the two daughters' flat faces. CellSim3D: r_R / 2 = 0.1.
    pub half_gap: f64,
    /// Plane orientation.
    pub plane: PlaneMode,
    /// Whether the gap between the daughters is placed off the centre by a fraction drawn per
    /// division ([`DivisionParams::asymmetry`]). CellSim3D: off.
    pub asymmetric: bool,
}

impl Default for DivisionParams {
    fn default() -> Self {
        DivisionParams {
            volume_threshold: 2.9,
            sphericity_tolerance: Some(0.05),
            half_gap: 0.1,
            plane: PlaneMode::Containing([0.0, 0.0, 1.0]),
            asymmetric: false,
        }
    }
}

/// An invalid division parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DivisionError {
    /// The basis vector of the plane is zero or not finite.
    #[error("the division-plane vector {0:?} must be finite and non-zero")]
    BadPlaneVector(Vec3),
}

impl DivisionParams {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), DivisionError> {
        if let PlaneMode::Containing(b) = self.plane {
            let n = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
            if !n.is_finite() || n == 0.0 {
                return Err(DivisionError::BadPlaneVector(b));
            }
        }
        Ok(())
    }

    /// [`DivisionParams::should_divide`] for the cell with node coordinates `x`, `y`, `z`,
    /// computing the area only for a cell above the volume threshold when the sphericity
    /// condition needs it (most cells on most steps need the volume alone).
    pub fn cell_divides(&self, topology: &Topology, x: &[f64], y: &[f64], z: &[f64]) -> bool {
        let above = geometry::volume(topology, x, y, z) > self.volume_threshold;
        if !above || self.sphericity_tolerance.is_none() {
            return above;
        }
        self.should_divide(&geometry::shape(topology, x, y, z))
    }

    /// [`DivisionParams::cell_divides`] for [`geometry::VOLUME_LANES`] cells at once, given their
    /// coordinates and centres of mass (the same decisions: the volumes are bit for bit those of
    /// [`geometry::volume`]). To ask about fewer cells, repeat one of them.
    pub fn cells_divide(
        &self,
        topology: &Topology,
        cells: [[&[f64]; 3]; geometry::VOLUME_LANES],
        centres: [Vec3; geometry::VOLUME_LANES],
    ) -> [bool; geometry::VOLUME_LANES] {
        let volumes = geometry::volumes_about(topology, cells, centres);
        std::array::from_fn(|l| self.divides_with_volume(volumes[l], topology, cells[l]))
    }

    /// [`DivisionParams::cell_divides`] for a cell whose volume (bit for bit
    /// [`geometry::volume`]) is known: the area is computed only if the sphericity condition
    /// needs it.
    pub fn divides_with_volume(&self, volume: f64, topology: &Topology, cell: [&[f64]; 3]) -> bool {
        let above = volume > self.volume_threshold;
        if !above || self.sphericity_tolerance.is_none() {
            return above;
        }
        let [x, y, z] = cell;
        self.should_divide(&geometry::shape(topology, x, y, z))
    }

    /// The division trigger: `V > V_div` and, if enabled, `|1 - psi| <= tolerance`.
    pub fn should_divide(&self, shape: &Shape) -> bool {
        shape.volume > self.volume_threshold
            && self
                .sphericity_tolerance
                .is_none_or(|t| (1.0 - shape.sphericity()).abs() <= t)
    }

    /// The plane normal for the division of cell `cell_id` at `step`, from the counter-based
    /// stream keyed by (seed, division purpose, step, cell id).
    pub fn normal(&self, seed: u64, step: u64, cell_id: u64) -> Vec3 {
        let mut rng = random::stream(seed, Purpose::DivisionPlane, step, cell_id as u128 * 64);
        sample_normal(self.plane, &mut rng)
    }

    /// The fraction `a` of the division of cell `cell_id` at `step`: 1/2 for a symmetric
    /// division, otherwise uniform in [0, 1) from the counter-based stream keyed by (seed,
    /// asymmetry purpose, step, cell id), so that it depends on the dividing cell's stable id
    /// and on nothing else (neither on the cell's place in memory nor on the other divisions).
    pub fn asymmetry(&self, seed: u64, step: u64, cell_id: u64) -> f64 {
        if !self.asymmetric {
            return 0.5;
        }
        let mut rng = random::stream(seed, Purpose::DivisionAsymmetry, step, cell_id as u128 * 2);
        random::uniform(&mut rng)
    }

    /// The distances `(h1, h2)` of the daughters' planes from the centre for the fraction `a`:
    /// `(half_gap, half_gap)` for a symmetric division (exactly), otherwise
    /// `(2 (1 - a) half_gap, 2 a half_gap)`: daughter 1's plane lies `h1` along the normal,
    /// daughter 2's `h2` against it, and the gap between them is always `2 half_gap`.
    pub fn half_gaps(&self, a: f64) -> (f64, f64) {
        if !self.asymmetric {
            return (self.half_gap, self.half_gap);
        }
        let gap = 2.0 * self.half_gap;
        ((1.0 - a) * gap, a * gap)
    }
}

/// Draws a unit normal.
pub fn sample_normal(mode: PlaneMode, rng: &mut impl rand_core::RngCore) -> Vec3 {
    match mode {
        PlaneMode::Isotropic => loop {
            let u1 = 2.0 * random::uniform(rng) - 1.0;
            let u2 = 2.0 * random::uniform(rng) - 1.0;
            let s = u1 * u1 + u2 * u2;
            if s < 1.0 {
                let r = (1.0 - s).sqrt();
                return [2.0 * u1 * r, 2.0 * u2 * r, 1.0 - 2.0 * s];
            }
        },
        PlaneMode::Containing(b) => {
            let (v, w) = orthonormal_basis(b);
            let (s, c) = (std::f64::consts::TAU * random::uniform(rng)).sin_cos();
            [
                c * v[0] + s * w[0],
                c * v[1] + s * w[1],
                c * v[2] + s * w[2],
            ]
        }
    }
}

/// An orthonormal basis `(v, w)` of the plane perpendicular to `b` (Gram–Schmidt from the
/// coordinate axis least aligned with `b`).
pub fn orthonormal_basis(b: Vec3) -> (Vec3, Vec3) {
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    let u = [b[0] / nb, b[1] / nb, b[2] / nb];
    let axis = if u[0].abs() <= u[1].abs() && u[0].abs() <= u[2].abs() {
        [1.0, 0.0, 0.0]
    } else if u[1].abs() <= u[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let d = axis[0] * u[0] + axis[1] * u[1] + axis[2] * u[2];
    let v = [axis[0] - d * u[0], axis[1] - d * u[1], axis[2] - d * u[2]];
    let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let v = [v[0] / nv, v[1] / nv, v[2] / nv];
    let w = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    (v, w)
}

/// The two daughters' node positions, structure of arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct Daughters {
    /// Daughter 1 (keeps the mother's slot): `[x, y, z]`, on the `+n` side.
    pub first: [Vec<f64>; 3],
    /// Daughter 2 (new cell), on the `-n` side.
    pub second: [Vec<f64>; 3],
}

/// Splits a mother cell with node positions `pos` (180 each) and centre of mass `centre` by the
/// plane through the centre with unit normal `n` (CellSim3D §9.3).
///
/// Daughter 1 keeps nodes with `(x - c).n > h` and projects the others onto `(x - c).n = h`;
/// daughter 2 keeps nodes with `(x - c).n < -h` and projects the others onto `(x - c).n = -h`.
pub fn split(pos: [&[f64]; 3], centre: Vec3, n: Vec3, half_gap: f64) -> Daughters {
    split_off_centre(pos, centre, n, half_gap, half_gap)
}

/// [`split`] with the two planes at different distances from the centre: daughter 1 keeps
/// nodes with `(x - c).n > h1` and projects the others onto `(x - c).n = h1`; daughter 2 keeps
/// nodes with `(x - c).n < -h2` and projects the others onto `(x - c).n = -h2`
/// (an asymmetric division, [`DivisionParams::half_gaps`]). `split_off_centre(.., h, h)` is
/// [`split`]`(.., h)` bit for bit.
pub fn split_off_centre(pos: [&[f64]; 3], centre: Vec3, n: Vec3, h1: f64, h2: f64) -> Daughters {
    let mut first = [vec![0.0; NODES], vec![0.0; NODES], vec![0.0; NODES]];
    let mut second = first.clone();
    for i in 0..NODES {
        let rel = [
            pos[0][i] - centre[0],
            pos[1][i] - centre[1],
            pos[2][i] - centre[2],
        ];
        let s = rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2];
        // Daughter 1: project if s - h1 <= 0.
        let t1 = if s - h1 <= 0.0 { s - h1 } else { 0.0 };
        // Daughter 2: project if -(s + h2) <= 0.
        let t2 = if s + h2 >= 0.0 { s + h2 } else { 0.0 };
        for k in 0..3 {
            first[k][i] = pos[k][i] - t1 * n[k];
            second[k][i] = pos[k][i] - t2 * n[k];
        }
    }
    Daughters { first, second }
}
