//! Geometry of a (possibly deformed) cell given its node positions as three coordinate slices.
//!
//! All functions take structure-of-arrays coordinates `x`, `y`, `z` of one cell (180 entries each,
//! in node order) and never allocate.

use crate::topology::Topology;
use crate::{Vec3, add, cross, dot, norm, scale, sub};

/// (36 pi)^(1/3): the sphericity constant, `psi = K V^(2/3) / A` equals 1 for a sphere.
pub const SPHERICITY_CONSTANT: f64 = 4.835_975_862_049_408;

#[inline]
fn at(x: &[f64], y: &[f64], z: &[f64], i: usize) -> Vec3 {
    [x[i], y[i], z[i]]
}

/// Arithmetic mean of the node positions.
pub fn centre_of_mass(x: &[f64], y: &[f64], z: &[f64]) -> Vec3 {
    let n = x.len() as f64;
    let (mut sx, mut sy, mut sz) = (0.0, 0.0, 0.0);
    for i in 0..x.len() {
        sx += x[i];
        sy += y[i];
        sz += z[i];
    }
    [sx / n, sy / n, sz / n]
}

/// Volume, area and other shape measures of one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// Signed enclosed volume (positive for outward faces), from 540 tetrahedra.
    pub volume: f64,
    /// Surface area of the fan-triangulated faces.
    pub area: f64,
}

impl Shape {
    /// Sphericity `psi = (36 pi)^(1/3) V^(2/3) / A` (1 for a sphere).
    pub fn sphericity(&self) -> f64 {
        SPHERICITY_CONSTANT * self.volume.abs().powf(2.0 / 3.0) / self.area
    }
}

/// Signed volume and area of a cell.
///
/// Each face is fanned into triangles `(a_f, p_k, p_{k+1})` about its vertex centroid `a_f`; the
/// volume is the sum of the signed tetrahedra `(c, a_f, p_k, p_{k+1})` with `c` the centre of mass,
/// which for a closed, consistently oriented surface does not depend on `c`.
pub fn shape(topology: &Topology, x: &[f64], y: &[f64], z: &[f64]) -> Shape {
    shape_parts::<true>(topology, x, y, z)
}

/// The volume of [`shape`] alone (bit for bit the same number), without the cost of the area.
pub fn volume(topology: &Topology, x: &[f64], y: &[f64], z: &[f64]) -> f64 {
    shape_parts::<false>(topology, x, y, z).volume
}

/// Cells whose volumes [`volumes_about`] computes together.
pub const VOLUME_LANES: usize = 4;

/// The volumes of [`VOLUME_LANES`] cells at once, each bit for bit [`volume`] of that cell when
/// `centres` are the cells' [`centre_of_mass`] (as the caller holds them after a step).
///
/// Each cell's 540 tetrahedra are summed in the same order with the same operations as
/// [`volume`] does; the cells sit side by side so that the four sums advance together, instead
/// of one long chain of dependent additions after another.
pub fn volumes_about(
    topology: &Topology,
    cells: [[&[f64]; 3]; VOLUME_LANES],
    centres: [Vec3; VOLUME_LANES],
) -> [f64; VOLUME_LANES] {
    shape_lanes::<VOLUME_LANES, false>(topology, cells, centres).map(|s| s.volume)
}

/// The 540 fan tetrahedra about the centre of mass (apex of each face's fan at the mean of its
/// vertices); the area only when `AREA`.
#[inline(always)]
fn shape_parts<const AREA: bool>(topology: &Topology, x: &[f64], y: &[f64], z: &[f64]) -> Shape {
    let c = centre_of_mass(x, y, z);
    shape_lanes::<1, AREA>(topology, [[x, y, z]], [c])[0]
}

/// [`shape_parts`] of `L` cells about the given centres, lane by lane the same operations in
/// the same order (lanes innermost, so that the compiler may put them in one vector register).
#[inline(always)]
fn shape_lanes<const L: usize, const AREA: bool>(
    topology: &Topology,
    cells: [[&[f64]; 3]; L],
    c: [Vec3; L],
) -> [Shape; L] {
    shape_and_reach_lanes::<L, AREA, false>(topology, cells, c).0
}

/// [`shape_lanes`] and, when `REACH`, each lane's largest squared distances of a face's vertex
/// from the face's centroid and from the centre (`[reach², radius²]`), computed beside the
/// volume without changing its operations.
#[inline(always)]
fn shape_and_reach_lanes<const L: usize, const AREA: bool, const REACH: bool>(
    topology: &Topology,
    cells: [[&[f64]; 3]; L],
    c: [Vec3; L],
) -> ([Shape; L], [[f64; 2]; L]) {
    let mut volume = [0.0; L];
    let mut area = [0.0; L];
    let mut reach = [[0.0f64; 2]; L];
    // Lane l of pts[k][axis] and a[axis] belongs to cell l.
    let lane = |v: &[[f64; L]; 3], l: usize| [v[0][l], v[1][l], v[2][l]];
    for f in topology.faces() {
        let v = f.vertices();
        let inv = 1.0 / v.len() as f64;
        // The face's vertices relative to the centre (at most six), each computed once.
        let mut pts = [[[0.0; L]; 3]; 6];
        let mut a = [[0.0; L]; 3];
        for (p, &k) in pts.iter_mut().zip(v) {
            let k = k as usize;
            for axis in 0..3 {
                for l in 0..L {
                    p[axis][l] = cells[l][axis][k] - c[l][axis];
                    a[axis][l] += p[axis][l];
                }
            }
        }
        for a in &mut a {
            for a in a.iter_mut() {
                *a *= inv;
            }
        }
        let pts = &pts[..v.len()];
        if REACH {
            for p in pts {
                for (l, r) in reach.iter_mut().enumerate() {
                    let (p, a) = (lane(p, l), lane(&a, l));
                    let d = sub(p, a);
                    r[0] = r[0].max(dot(d, d));
                    r[1] = r[1].max(dot(p, p));
                }
            }
        }
        for (k, p) in pts.iter().enumerate() {
            let q = if k + 1 == pts.len() {
                &pts[0]
            } else {
                &pts[k + 1]
            };
            for l in 0..L {
                let (p, q, a) = (lane(p, l), lane(q, l), lane(&a, l));
                volume[l] += dot(a, cross(p, q));
                if AREA {
                    area[l] += norm(cross(sub(p, a), sub(q, a)));
                }
            }
        }
    }
    (
        std::array::from_fn(|l| Shape {
            volume: volume[l] / 6.0,
            area: area[l] / 2.0,
        }),
        reach,
    )
}

/// A cell's volume with what bounds the volume of any nearby configuration: computed once,
/// it tells how far the nodes may move before the volume can pass a threshold, so that a test
/// such as the division trigger can skip cells far from it (the same decisions, bit for bit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeBound {
    /// The volume, bit for bit [`volume`].
    pub volume: f64,
    /// The largest distance of a node from the centroid of a face it belongs to.
    pub reach: f64,
    /// The largest distance of a node from the centre the volume was computed about.
    pub radius: f64,
    /// The number of fan triangles (540 for C180).
    pub triangles: f64,
}

/// Relative size of the rounding allowance of [`VolumeBound::largest_volume`]: the two computed
/// volumes it relates differ from the exact ones by at most about `(n + 10) n 2^-53 rho^3`
/// for `n` fan triangles and nodes within `rho` of the centre (`3.3e-11 rho^3` for C180), and
/// the allowance is `1e-9 n rho^3`, some thirty thousand times more.
const ROUNDING_ALLOWANCE: f64 = 1e-9;

impl VolumeBound {
    /// An upper bound on the volume [`volume`] computes for the cell once every node has moved
    /// by at most `moved` from where this bound was computed (infinite when `moved` exceeds
    /// [`VolumeBound::reach`], or is not a number).
    ///
    /// Along the straight path from the old to the new positions every point of the fanned
    /// surface moves by at most `moved` (it interpolates its triangle's corners, and a face's
    /// centroid averages its vertices), so the volume changes at a rate of at most `moved`
    /// times the area; each fan triangle has two edges from its centroid no longer than
    /// `reach + 2 moved` on the way, so its area stays below `(reach + 2 moved)^2 / 2`. Hence
    /// `|V' - V| <= moved * triangles * (reach + 2 moved)^2 / 2`, to which a rounding allowance
    /// of both computations is added. The new volume may be computed about another centre: a
    /// centre of mass moves by at most `moved` too, so the nodes stay within
    /// `radius + 2 moved` of it, the distance the allowance is taken at.
    pub fn largest_volume(&self, moved: f64) -> f64 {
        // A NaN distance is not within reach either.
        if moved.is_nan() || moved > self.reach {
            return f64::INFINITY;
        }
        let n = self.triangles;
        let swept = moved * 0.5 * n * (self.reach + 2.0 * moved).powi(2);
        let rho = self.radius + 2.0 * moved;
        self.volume + swept + ROUNDING_ALLOWANCE * n * rho * rho * rho
    }

    /// True when the volume [`volume`] computes after a displacement of at most `moved` is
    /// certainly at most `threshold` (false whenever that is not certain, a NaN included).
    pub fn stays_within(&self, moved: f64, threshold: f64) -> bool {
        self.largest_volume(moved) <= threshold
    }
}

/// [`volumes_about`] with each cell's [`VolumeBound`] (the same volumes, bit for bit).
pub fn volume_bounds_about(
    topology: &Topology,
    cells: [[&[f64]; 3]; VOLUME_LANES],
    centres: [Vec3; VOLUME_LANES],
) -> [VolumeBound; VOLUME_LANES] {
    let (shapes, reach) =
        shape_and_reach_lanes::<VOLUME_LANES, false, true>(topology, cells, centres);
    let triangles = topology
        .faces()
        .iter()
        .map(|f| f.vertices().len())
        .sum::<usize>() as f64;
    std::array::from_fn(|l| VolumeBound {
        volume: shapes[l].volume,
        reach: reach[l][0].sqrt(),
        radius: reach[l][1].sqrt(),
        triangles,
    })
}

/// CellSim3D's volume: the same 540 tetrahedra taken with absolute values (independent of face
/// orientation; equal to the signed volume for star-shaped cells).
pub fn absolute_volume(topology: &Topology, x: &[f64], y: &[f64], z: &[f64]) -> f64 {
    let c = centre_of_mass(x, y, z);
    let mut volume = 0.0;
    for f in topology.faces() {
        let v = f.vertices();
        let mut a = [0.0; 3];
        for &k in v {
            a = add(a, sub(at(x, y, z, k as usize), c));
        }
        a = scale(a, 1.0 / v.len() as f64);
        for k in 0..v.len() {
            let p = sub(at(x, y, z, v[k] as usize), c);
            let q = sub(at(x, y, z, v[(k + 1) % v.len()] as usize), c);
            volume += dot(p, cross(q, a)).abs();
        }
    }
    volume / 6.0
}

/// Gradient of the signed volume with respect to every node position, added into `gx, gy, gz`
/// multiplied by `factor` (so `factor = P` gives the pressure force `P dV/dx_i`).
pub fn add_volume_gradient(
    topology: &Topology,
    x: &[f64],
    y: &[f64],
    z: &[f64],
    factor: f64,
    gx: &mut [f64],
    gy: &mut [f64],
    gz: &mut [f64],
) {
    let s = factor / 6.0;
    for f in topology.faces() {
        let v = f.vertices();
        let n = v.len();
        let inv = 1.0 / n as f64;
        let mut a = [0.0; 3];
        for &k in v {
            a = add(a, at(x, y, z, k as usize));
        }
        a = scale(a, inv);
        // V_f = (1/6) sum_k a . (p_k x p_{k+1}); d/da = (1/6) sum_k p_k x p_{k+1}.
        let mut da = [0.0; 3];
        for k in 0..n {
            let i = v[k] as usize;
            let j = v[(k + 1) % n] as usize;
            let p = at(x, y, z, i);
            let q = at(x, y, z, j);
            da = add(da, cross(p, q));
            // d/dp of a.(p x q) = q x a ; d/dq = a x p
            let gp = cross(q, a);
            let gq = cross(a, p);
            gx[i] += s * gp[0];
            gy[i] += s * gp[1];
            gz[i] += s * gp[2];
            gx[j] += s * gq[0];
            gy[j] += s * gq[1];
            gz[j] += s * gq[2];
        }
        for &k in v {
            let k = k as usize;
            gx[k] += s * inv * da[0];
            gy[k] += s * inv * da[1];
            gz[k] += s * inv * da[2];
        }
    }
}

/// Unit normal at each node: `unit((x[n2] - x[n1]) x (x[n3] - x[n1]))` with the outward neighbour
/// order of the topology. Writes into `out` (180 entries).
pub fn node_normals(topology: &Topology, x: &[f64], y: &[f64], z: &[f64], out: &mut [Vec3]) {
    for (i, n) in topology.neighbours().iter().enumerate() {
        out[i] = node_normal(x, y, z, n);
    }
}

/// The outward unit normal at one node from its ordered neighbours.
#[inline]
pub fn node_normal(x: &[f64], y: &[f64], z: &[f64], n: &[u16; 3]) -> Vec3 {
    let p1 = at(x, y, z, n[0] as usize);
    normal_from_arms(
        sub(at(x, y, z, n[1] as usize), p1),
        sub(at(x, y, z, n[2] as usize), p1),
    )
}

/// `unit(a x b)`: the node normal of [`node_normal`] from its two arms, `a` from the first
/// neighbour to the second and `b` from the first to the third (for loops that gather the arms
/// of many nodes first and then compute their normals side by side, with the same bits).
#[inline(always)]
pub fn normal_from_arms(a: Vec3, b: Vec3) -> Vec3 {
    let c = cross(a, b);
    scale(c, 1.0 / norm(c))
}

/// True when every node normal points away from the centre of mass and every face is
/// counter-clockwise seen from outside: the orientation invariant of [`Topology`].
pub fn is_outward(topology: &Topology, x: &[f64], y: &[f64], z: &[f64]) -> bool {
    let c = centre_of_mass(x, y, z);
    let normals_ok = topology
        .neighbours()
        .iter()
        .enumerate()
        .all(|(i, n)| dot(node_normal(x, y, z, n), sub(at(x, y, z, i), c)) > 0.0);
    normals_ok && faces_outward(topology, x, y, z).iter().all(|&o| o)
}

/// For each face, whether its vertex order is counter-clockwise seen from outside.
pub fn faces_outward(topology: &Topology, x: &[f64], y: &[f64], z: &[f64]) -> Vec<bool> {
    let c = centre_of_mass(x, y, z);
    topology
        .faces()
        .iter()
        .map(|f| {
            let v = f.vertices();
            let mut a = [0.0; 3];
            let mut area = [0.0; 3];
            for k in 0..v.len() {
                let p = at(x, y, z, v[k] as usize);
                let q = at(x, y, z, v[(k + 1) % v.len()] as usize);
                a = add(a, p);
                area = add(area, cross(p, q));
            }
            a = scale(a, 1.0 / v.len() as f64);
            dot(area, sub(a, c)) > 0.0
        })
        .collect()
}

/// Mean distance of the nodes from their centre of mass.
pub fn mean_radius(x: &[f64], y: &[f64], z: &[f64]) -> f64 {
    let c = centre_of_mass(x, y, z);
    (0..x.len())
        .map(|i| norm(sub(at(x, y, z, i), c)))
        .sum::<f64>()
        / x.len() as f64
}
