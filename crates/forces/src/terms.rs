//! The force terms of the CellSim3D model, each on one cell at a time.
//!
//! Conservative terms implement [`ConservativeTerm`] (force and, on request, energy); dissipative
//! terms implement [`DissipativeTerm`] and have no energy. Every term adds into the cell's force
//! slices; contact terms gather over the cell's precomputed contact pairs, so each node's force is
//! computed by its own cell only and the sum order is fixed.

use cellsim_mesh::NODES;

use crate::{CellContext, CellForces};

/// A conservative force term: `F = -grad E`.
pub trait ConservativeTerm: Sync {
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// Adds this term's force on every node of the cell.
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>);
    /// This term's energy attributed to the cell (pair terms count half of each pair).
    fn energy(&self, c: &CellContext<'_>) -> f64;
}

/// A dissipative (velocity-dependent) force term. It has no energy.
pub trait DissipativeTerm: Sync {
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// Adds this term's force on every node of the cell, from the current velocities.
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>);
}

/// A driving force that is neither conservative nor dissipative (no energy whose gradient it is).
pub trait DrivingTerm: Sync {
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// Adds this term's force on every node of the cell.
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>);
}

/// Bonds or angles handled together by the blocked kernels.
const BLOCK: usize = 64;

/// Bond spring in strain form (CellSim3D §5.1): `F_i = k_B (R - R0)/R0 * (x_j - x_i)/R` for both
/// ends of every bond; energy `k_B (R - R0)^2 / (2 R0)` per bond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondSpring {
    /// k_B (force units; 1000 in the paper).
    pub stiffness: f64,
}

impl ConservativeTerm for BondSpring {
    fn name(&self) -> &'static str {
        "bond spring"
    }

    /// Blocks of 64 bonds: gather the bond vectors, compute the scalar factors (a loop the
    /// compiler vectorises), then add to both ends in bond order.
    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let bonds = c.mesh.topology().bonds();
        let rest = c.mesh.rest().bond_lengths();
        // The arrays serve every block; lanes a short last block does not fill keep earlier
        // values and are never scattered.
        let mut d = [[0.0; BLOCK]; 3];
        let mut l0 = [1.0; BLOCK];
        let mut s = [0.0; BLOCK];
        for (bonds, rest) in bonds.chunks(BLOCK).zip(rest.chunks(BLOCK)) {
            for (k, (b, &l)) in bonds.iter().zip(rest).enumerate() {
                let (i, j) = (b[0] as usize, b[1] as usize);
                d[0][k] = c.x[j] - c.x[i];
                d[1][k] = c.y[j] - c.y[i];
                d[2][k] = c.z[j] - c.z[i];
                l0[k] = l;
            }
            for k in 0..BLOCK {
                let r = (d[0][k] * d[0][k] + d[1][k] * d[1][k] + d[2][k] * d[2][k]).sqrt();
                s[k] = self.stiffness * (r - l0[k]) / (l0[k] * r);
            }
            for (k, b) in bonds.iter().enumerate() {
                let (i, j) = (b[0] as usize, b[1] as usize);
                let (gx, gy, gz) = (s[k] * d[0][k], s[k] * d[1][k], s[k] * d[2][k]);
                f.fx[i] += gx;
                f.fy[i] += gy;
                f.fz[i] += gz;
                f.fx[j] -= gx;
                f.fy[j] -= gy;
                f.fz[j] -= gz;
            }
        }
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        let bonds = c.mesh.topology().bonds();
        let rest = c.mesh.rest().bond_lengths();
        bonds
            .iter()
            .zip(rest)
            .map(|(b, &l0)| {
                let (i, j) = (b[0] as usize, b[1] as usize);
                let r = ((c.x[j] - c.x[i]).powi(2)
                    + (c.y[j] - c.y[i]).powi(2)
                    + (c.z[j] - c.z[i]).powi(2))
                .sqrt();
                0.5 * self.stiffness * (r - l0).powi(2) / l0
            })
            .sum()
    }
}

/// Harmonic bond-angle term (CellSim3D §5.3): energy `(k/2)(theta - theta0)^2` over the 540 angles.
///
/// The force on an end node `p` of the angle at vertex `v` with arms `a = x_p - x_v`,
/// `b = x_q - x_v` is `k (theta - theta0) (b - (a.b/|a|^2) a) / D` with
/// `D = sqrt(|a|^2 |b|^2 - (a.b)^2 + epsilon)`, and `cos(theta)` clamped to `[-clamp, clamp]`; the
/// vertex takes minus the sum of the two end forces. With `epsilon = 0` (and angles inside the
/// clamp) this is exactly `-grad` of the energy; CellSim3D uses `epsilon = 1e-3`, which softens
/// the term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleSpring {
    /// k_theta (energy units per rad^2; 1000 in the paper).
    pub stiffness: f64,
    /// Regularisation under the square root of the gradient denominator (CellSim3D: 1e-3).
    pub epsilon: f64,
    /// Clamp of cos(theta) (CellSim3D: 0.995).
    pub clamp: f64,
}

/// Coefficients of `asin(s) = s + s^3 (A[0] + A[1] s^2 + ... + A[8] s^16)`:
/// `C(2n, n) / (4^n (2n + 1))` for n = 1..9. For `|s| <= ASIN_SERIES_LIMIT` the first omitted
/// term is below 1e-20 of `s`.
const ASIN_SERIES: [f64; 9] = [
    1.666_666_666_666_666_6e-1,
    7.5e-2,
    4.464_285_714_285_714_4e-2,
    3.038_194_444_444_444_4e-2,
    2.237_215_909_090_909_2e-2,
    1.735_276_442_307_692_4e-2,
    1.396_484_375e-2,
    1.155_180_089_613_970_5e-2,
    9.761_609_529_194_078e-3,
];

/// Vertices per block of the angle kernel (180 = 5 blocks).
const VERTEX_BLOCK: usize = 36;

/// The arms (neighbour slots) of the three angles at a vertex, in topology order.
const ANGLE_ARMS: [(usize, usize); 3] = [(0, 1), (1, 2), (0, 2)];

/// Largest `|sin(theta - theta0)|` (about 7 degrees) for which the series replaces `acos`.
const ASIN_SERIES_LIMIT: f64 = 0.125;

/// `asin(s)` for `|s| <= ASIN_SERIES_LIMIT` by its Taylor series, evaluated by Estrin's scheme
/// in `t = s^2` (short dependency chains).
#[inline(always)]
fn asin_small(s: f64) -> f64 {
    let a = &ASIN_SERIES;
    let t = s * s;
    let t2 = t * t;
    let t4 = t2 * t2;
    let p03 = a[3].mul_add(t, a[2]).mul_add(t2, a[1].mul_add(t, a[0]));
    let p47 = a[7].mul_add(t, a[6]).mul_add(t2, a[5].mul_add(t, a[4]));
    let p = a[8].mul_add(t4, p47).mul_add(t4, p03);
    (s * t).mul_add(p, s)
}

impl AngleSpring {
    /// The end forces of one angle with arms `a`, `b` and rest angle `theta0`, with
    /// `theta = acos(cos)`: the reference form, kept as the oracle that the fast kernel of
    /// [`ConservativeTerm::add_forces`] is tested against.
    #[inline(always)]
    pub fn angle_force_acos(&self, a: [f64; 3], b: [f64; 3], theta0: f64) -> ([f64; 3], [f64; 3]) {
        let aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        let bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
        let ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let cos = (ab / (aa * bb).sqrt()).clamp(-self.clamp, self.clamp);
        let theta = cos.acos();
        let d = (aa * bb - ab * ab + self.epsilon).sqrt();
        self.end_forces(a, b, aa, bb, ab, d, theta - theta0)
    }

    /// `k delta (b - (a.b/|a|^2) a) / d` and the same with `a`, `b` exchanged.
    #[inline(always)]
    fn end_forces(
        &self,
        a: [f64; 3],
        b: [f64; 3],
        aa: f64,
        bb: f64,
        ab: f64,
        d: f64,
        delta: f64,
    ) -> ([f64; 3], [f64; 3]) {
        let s = self.stiffness * delta / d;
        let ca = ab / aa;
        let cb = ab / bb;
        (
            [
                s * (b[0] - ca * a[0]),
                s * (b[1] - ca * a[1]),
                s * (b[2] - ca * a[2]),
            ],
            [
                s * (a[0] - cb * b[0]),
                s * (a[1] - cb * b[1]),
                s * (a[2] - cb * b[2]),
            ],
        )
    }

    /// Adds the angle forces of one cell computed with [`AngleSpring::angle_force_acos`]: the
    /// reference the tests compare [`ConservativeTerm::add_forces`] against.
    pub fn add_forces_acos(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let angles = c.mesh.topology().angles();
        let rest = c.mesh.rest().angle_values();
        for (an, &t0) in angles.iter().zip(rest) {
            let (v, p, q) = (an.vertex as usize, an.ends[0] as usize, an.ends[1] as usize);
            let a = [c.x[p] - c.x[v], c.y[p] - c.y[v], c.z[p] - c.z[v]];
            let b = [c.x[q] - c.x[v], c.y[q] - c.y[v], c.z[q] - c.z[v]];
            f.add_angle(v, p, q, self.angle_force_acos(a, b, t0));
        }
    }

    /// The angle forces (and with `bonds`, the bond springs) of one cell, by vertex: the pass
    /// [`add_bonds_and_angles`] describes.
    #[inline(always)]
    fn add_by_vertex(
        &self,
        bonds: Option<&BondSpring>,
        c: &CellContext<'_>,
        f: &mut CellForces<'_>,
    ) {
        let topo = c.mesh.topology();
        let neighbours = topo.neighbours();
        let rest = c.mesh.rest();
        let (theta0, [rest_cos, rest_sin]) = (rest.angle_values(), rest.angle_cos_sin_by_slot());
        debug_assert_eq!(topo.angles().len(), 3 * neighbours.len());
        // Arms e[arm][axis][k] from vertex v0 + k to its neighbour `arm`. The arrays serve every
        // block; lanes a short last block does not fill hold three orthogonal unit arms (right
        // angles at rest) or a previous block's arms: finite either way, and never scattered.
        let mut e = [[[0.0; VERTEX_BLOCK]; 3]; 3];
        for (arm, e) in e.iter_mut().enumerate() {
            e[arm] = [1.0; VERTEX_BLOCK];
        }
        let mut ee = [[0.0; VERTEX_BLOCK]; 3];
        // Per arm: 1/|a|^2 and 1/|a|, shared by the two angles of the arm.
        let mut inv2 = [[0.0; VERTEX_BLOCK]; 3];
        let mut inv = [[0.0; VERTEX_BLOCK]; 3];
        // Per angle slot: the end forces on its two ends.
        let mut fp = [[[0.0; VERTEX_BLOCK]; 3]; 3];
        let mut fq = [[[0.0; VERTEX_BLOCK]; 3]; 3];
        let (mut ab, mut cos) = ([0.0; VERTEX_BLOCK], [0.0; VERTEX_BLOCK]);
        let (mut delta, mut d) = ([0.0; VERTEX_BLOCK], [0.0; VERTEX_BLOCK]);
        let mut slow = [0u8; VERTEX_BLOCK];
        // The rest cosines and sines of a short last block; the lanes it does not fill hold
        // right angles.
        let mut short = [[0.0; VERTEX_BLOCK], [1.0; VERTEX_BLOCK]];
        // The bond forces on each vertex (zero without bonds), then the four sums added to
        // the nodes of each vertex: to n1, n2, n3 and to the vertex itself.
        let mut own = [[0.0; VERTEX_BLOCK]; 3];
        let mut to = [[[0.0; VERTEX_BLOCK]; 3]; 4];
        let inverse_lengths = rest.inverse_bond_lengths_by_arm();
        let mut short_lengths = [1.0; VERTEX_BLOCK];
        for v0 in (0..neighbours.len()).step_by(VERTEX_BLOCK) {
            let m = (neighbours.len() - v0).min(VERTEX_BLOCK);
            let nb = &neighbours[v0..v0 + m];
            for (k, n) in nb.iter().enumerate() {
                let v = v0 + k;
                for arm in 0..3 {
                    let p = n[arm] as usize;
                    e[arm][0][k] = c.x[p] - c.x[v];
                    e[arm][1][k] = c.y[p] - c.y[v];
                    e[arm][2][k] = c.z[p] - c.z[v];
                }
            }
            for arm in 0..3 {
                let e = &e[arm];
                for k in 0..VERTEX_BLOCK {
                    let aa = e[0][k] * e[0][k] + e[1][k] * e[1][k] + e[2][k] * e[2][k];
                    inv2[arm][k] = 1.0 / aa;
                    inv[arm][k] = inv2[arm][k].sqrt();
                    ee[arm][k] = aa;
                }
            }
            if let Some(bonds) = bonds {
                // k (r - R0) / (R0 r) = k (1/R0 - 1/r) along each arm, with the arm's 1/r (the
                // difference is exact near rest, where the two are within a factor of two).
                let kb = bonds.stiffness;
                let mut s = [[0.0; VERTEX_BLOCK]; 3];
                for (arm, s) in s.iter_mut().enumerate() {
                    let il = &inverse_lengths[arm][v0..v0 + m];
                    let il: &[f64; VERTEX_BLOCK] = match il.try_into() {
                        Ok(il) => il,
                        Err(_) => {
                            short_lengths[..m].copy_from_slice(il);
                            &short_lengths
                        }
                    };
                    for k in 0..VERTEX_BLOCK {
                        s[k] = kb * (il[k] - inv[arm][k]);
                    }
                }
                for (x, own) in own.iter_mut().enumerate() {
                    for k in 0..VERTEX_BLOCK {
                        own[k] = s[2][k].mul_add(
                            e[2][x][k],
                            s[1][k].mul_add(e[1][x][k], s[0][k] * e[0][x][k]),
                        );
                    }
                }
            }
            for (slot, &(ia, ib)) in ANGLE_ARMS.iter().enumerate() {
                let (a, b) = (&e[ia], &e[ib]);
                let (ia2, ib2) = (&inv2[ia], &inv2[ib]);
                let (ia1, ib1) = (&inv[ia], &inv[ib]);
                let (aa, bb) = (&ee[ia], &ee[ib]);
                // The rest angles' cosines and sines, read in place from whole blocks (all of
                // C180's), copied into `short` from a short last block.
                let (rc, rs) = (&rest_cos[slot][v0..v0 + m], &rest_sin[slot][v0..v0 + m]);
                let (rc, rs) = match (rc.try_into(), rs.try_into()) {
                    (Ok(rc), Ok(rs)) => (rc, rs),
                    _ => {
                        short[0][..m].copy_from_slice(rc);
                        short[1][..m].copy_from_slice(rs);
                        (&short[0], &short[1])
                    }
                };
                // Without regularisation D = |a x b| = sin(theta) |a| |b|: one square root
                // serves both (a loop of its own, so that neither loop computes the other's).
                let mut lane = |k: usize, exact: bool| {
                    let (rc, rs): (f64, f64) = (rc[k], rs[k]);
                    ab[k] = a[0][k] * b[0][k] + a[1][k] * b[1][k] + a[2][k] * b[2][k];
                    let w = aa[k] * bb[k] - ab[k] * ab[k];
                    cos[k] = ab[k] * (ia1[k] * ib1[k]);
                    let sin = if exact {
                        d[k] = w.max(0.0).sqrt();
                        d[k] * (ia1[k] * ib1[k])
                    } else {
                        d[k] = (w + self.epsilon).sqrt();
                        (w.max(0.0) * (ia2[k] * ib2[k])).sqrt()
                    };
                    let ds = sin.mul_add(rc, -(cos[k] * rs));
                    let dc = cos[k].mul_add(rc, sin * rs);
                    delta[k] = asin_small(ds);
                    let fast =
                        (cos[k].abs() < self.clamp) & (dc > 0.0) & (ds.abs() <= ASIN_SERIES_LIMIT);
                    slow[k] = u8::from(!fast);
                };
                if self.epsilon == 0.0 {
                    for k in 0..VERTEX_BLOCK {
                        lane(k, true);
                    }
                } else {
                    for k in 0..VERTEX_BLOCK {
                        lane(k, false);
                    }
                }
                for k in 0..m {
                    if slow[k] != 0 {
                        delta[k] = cos[k].clamp(-self.clamp, self.clamp).acos()
                            - theta0[3 * (v0 + k) + slot];
                    }
                }
                for k in 0..VERTEX_BLOCK {
                    let s = self.stiffness * delta[k] / d[k];
                    let ca = ab[k] * ia2[k];
                    let cb = ab[k] * ib2[k];
                    for x in 0..3 {
                        fp[slot][x][k] = s * (-ca).mul_add(a[x][k], b[x][k]);
                        fq[slot][x][k] = s * (-cb).mul_add(b[x][k], a[x][k]);
                    }
                }
            }
            // The sums for each node of a vertex, side by side: angles (n1 v n2), (n2 v n3),
            // (n1 v n3) end on n1, n2; n2, n3; n1, n3.
            for x in 0..3 {
                for k in 0..VERTEX_BLOCK {
                    let [p1, p2, p3] = [fp[0][x][k], fp[1][x][k], fp[2][x][k]];
                    let [q1, q2, q3] = [fq[0][x][k], fq[1][x][k], fq[2][x][k]];
                    to[0][x][k] = p1 + p3;
                    to[1][x][k] = q1 + p2;
                    to[2][x][k] = q2 + q3;
                    to[3][x][k] = own[x][k] - (p1 + q1) - (p2 + q2) - (p3 + q3);
                }
            }
            for (k, n) in nb.iter().enumerate() {
                let v = v0 + k;
                let [n1, n2, n3] = n.map(usize::from);
                for (x, out) in [&mut *f.fx, &mut *f.fy, &mut *f.fz].into_iter().enumerate() {
                    out[n1] += to[0][x][k];
                    out[n2] += to[1][x][k];
                    out[n3] += to[2][x][k];
                    out[v] += to[3][x][k];
                }
            }
        }
    }
}

impl ConservativeTerm for AngleSpring {
    fn name(&self) -> &'static str {
        "bond angle"
    }

    /// The angles alone, by vertex: the pass [`add_bonds_and_angles`] describes, without the
    /// bonds.
    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        self.add_by_vertex(None, c, f);
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        let angles = c.mesh.topology().angles();
        let rest = c.mesh.rest().angle_values();
        angles
            .iter()
            .zip(rest)
            .map(|(an, &t0)| {
                let v = an.vertex as usize;
                let (p, q) = (an.ends[0] as usize, an.ends[1] as usize);
                let a = [c.x[p] - c.x[v], c.y[p] - c.y[v], c.z[p] - c.z[v]];
                let b = [c.x[q] - c.x[v], c.y[q] - c.y[v], c.z[q] - c.z[v]];
                let ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                let aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
                let bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
                let theta = (ab / (aa * bb).sqrt()).clamp(-1.0, 1.0).acos();
                0.5 * self.stiffness * (theta - t0).powi(2)
            })
            .sum()
    }
}

/// The bond springs and bond angles of one cell in one pass over its vertices: what
/// [`crate::CellSim3dField`] evaluates for both terms. The forces equal those of
/// [`BondSpring`] plus [`AngleSpring`] to rounding (tested against the bond-by-bond and
/// `acos` forms to 1e-13 of the largest force).
///
/// Blocks of 36 vertices, each with its three angles (the topology lists them
/// vertex after vertex as `(n1, v, n2)`, `(n2, v, n3)`, `(n1, v, n3)`): gather the three arms
/// of every vertex, compute `theta - theta0` and the end forces in loops the compiler
/// vectorises, sum them for each of the four nodes of a vertex side by side, then add the
/// four sums to the nodes.
///
/// `theta - theta0` comes without `acos` where it can: with `sin(theta)` from
/// `|a x b|^2 = |a|^2 |b|^2 - (a.b)^2`, `sin(theta - theta0)` and `cos(theta - theta0)` follow
/// from the rest angle's sine and cosine, and for deviations up to about 7 degrees (nearly
/// all) `asin` of the former is a short series. Larger deviations and clamped angles take
/// `acos` in a scalar pass, as [`AngleSpring::angle_force_acos`] does everywhere; the two
/// agree to rounding (tested).
///
/// Each arm's `|a|^2`, `1/|a|^2` and `1/|a|` are computed once for the two angles that share
/// it, so that `cos(theta)`, `sin(theta)` and the two projections take multiplications: 2
/// divisions and 3 square roots per angle instead of the oracle's 5 and 3 (the forces differ
/// from the oracle's by rounding; tested to 1e-13 of the largest force).
///
/// Each vertex also takes the springs of its three bonds, `k (1/R0 - 1/r)` times the arm, from
/// the arms and `1/r` already there: every bond is evaluated from both ends without a square
/// root or division of its own, and nothing is scattered for it. Without regularisation
/// (`epsilon = 0`), `D = |a x b| = sin(theta) |a| |b|`, so one square root gives both.
/// [`AngleSpring`]'s own `add_forces` is this pass without the bonds.
#[inline(always)]
pub fn add_bonds_and_angles(
    bonds: &BondSpring,
    angles: &AngleSpring,
    c: &CellContext<'_>,
    f: &mut CellForces<'_>,
) {
    angles.add_by_vertex(Some(bonds), c, f);
}

/// CellSim3D's pressure force (§5.4, the "radial" model): `F_i = 3 P r_hat_i` with `r_hat_i` the
/// unit vector from the cell's centre of mass to node `i`.
///
/// It is not the gradient of an energy (the gradient of `-3P sum_i |x_i - c|` differs from it by
/// `3P` times the mean of the unit vectors) and its net force vanishes only for symmetric cells;
/// its net torque about the centre of mass is always zero.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RadialPressure {
    /// The factor in front of `P` (CellSim3D: 3).
    pub factor: f64,
}

impl DrivingTerm for RadialPressure {
    fn name(&self) -> &'static str {
        "radial pressure"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let s = self.factor * c.pressure;
        if s == 0.0 {
            // Nothing to add (adding the zeros would at most turn a force of -0 into +0).
            return;
        }
        let [cx, cy, cz] = c.centre;
        // Slices of the known length, so that the loop has no bounds checks and vectorises.
        let (x, y, z) = (&c.x[..NODES], &c.y[..NODES], &c.z[..NODES]);
        let (fx, fy, fz) = (&mut f.fx[..NODES], &mut f.fy[..NODES], &mut f.fz[..NODES]);
        for i in 0..NODES {
            let dx = x[i] - cx;
            let dy = y[i] - cy;
            let dz = z[i] - cz;
            let k = s / dz.mul_add(dz, dy.mul_add(dy, dx * dx)).sqrt();
            fx[i] = k.mul_add(dx, fx[i]);
            fy[i] = k.mul_add(dy, fy[i]);
            fz[i] = k.mul_add(dz, fz[i]);
        }
    }
}

impl RadialPressure {
    /// The radial pressure less its mean over the cell's nodes: `F_i = s r_hat_i - (s/N) sum_j
    /// r_hat_j` with `s = factor P`. The plain form pushes a cell that is not point-symmetric
    /// about its centre of mass (a freshly divided daughter, a cell squeezed by its neighbours)
    /// as a whole; this one exerts no net force on any shape, and the same radial stress.
    pub fn add_balanced_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let s = self.factor * c.pressure;
        if s == 0.0 {
            return;
        }
        let [cx, cy, cz] = c.centre;
        let (x, y, z) = (&c.x[..NODES], &c.y[..NODES], &c.z[..NODES]);
        let mut push = [[0.0; 3]; NODES];
        let mut sum = [0.0; 3];
        for i in 0..NODES {
            let d = [x[i] - cx, y[i] - cy, z[i] - cz];
            let k = s / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            for a in 0..3 {
                push[i][a] = k * d[a];
                sum[a] += push[i][a];
            }
        }
        let mean = sum.map(|v| v / NODES as f64);
        let (fx, fy, fz) = (&mut f.fx[..NODES], &mut f.fy[..NODES], &mut f.fz[..NODES]);
        for i in 0..NODES {
            fx[i] += push[i][0] - mean[0];
            fy[i] += push[i][1] - mean[1];
            fz[i] += push[i][2] - mean[2];
        }
    }
}

/// Pressure acting on the surface (the paper's `P S n_hat` form): `F_i = P dV/dx_i`, the node's
/// share of the outward area vector; energy `-P V`. Conservative and free of net force and torque.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SurfacePressure;

impl ConservativeTerm for SurfacePressure {
    fn name(&self) -> &'static str {
        "surface pressure"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        cellsim_mesh::geometry::add_volume_gradient(
            c.mesh.topology(),
            c.x,
            c.y,
            c.z,
            c.pressure,
            f.fx,
            f.fy,
            f.fz,
        );
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        -c.pressure * cellsim_mesh::geometry::shape(c.mesh.topology(), c.x, c.y, c.z).volume
    }
}

/// Repulsion and adhesion between nodes of different cells (§5.5): for `r < r_A`,
/// `F_i = -k_A (r_A - r) r_hat_ij`, plus `+k_R (r_R - r) r_hat_ij` for `r <= r_R`.
/// Pair energy `-k_A (r_A - r)^2 / 2 + k_R (r_R - r)^2 / 2` (second part only inside `r_R`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// k_A: adhesion stiffness (10 weak, 2000 strong in the paper).
    pub attraction_stiffness: f64,
    /// r_A: adhesion range, also the contact cutoff (0.3).
    pub attraction_range: f64,
    /// k_R: repulsion stiffness (1e5).
    pub repulsion_stiffness: f64,
    /// r_R: repulsion range (0.2).
    pub repulsion_range: f64,
}

impl Contact {
    /// Scalar force along `r_hat_ij` at distance `r < r_A`.
    #[inline(always)]
    pub fn magnitude(&self, r: f64) -> f64 {
        let mut m = -self.attraction_stiffness * (self.attraction_range - r);
        if r <= self.repulsion_range {
            m += self.repulsion_stiffness * (self.repulsion_range - r);
        }
        m
    }

    /// [`Contact::magnitude`] without a branch: the repulsion is added as zero beyond its
    /// range, which leaves the (non-zero) attraction's bits as they are.
    #[inline(always)]
    fn magnitude_branch_free(&self, r: f64) -> f64 {
        let m = -self.attraction_stiffness * (self.attraction_range - r);
        let repulsion = self.repulsion_stiffness * (self.repulsion_range - r);
        m + if r <= self.repulsion_range {
            repulsion
        } else {
            0.0
        }
    }

    /// Pair energy at distance `r` (zero beyond `r_A`).
    pub fn pair_energy(&self, r: f64) -> f64 {
        if r >= self.attraction_range {
            return 0.0;
        }
        let mut e = -0.5 * self.attraction_stiffness * (self.attraction_range - r).powi(2);
        if r <= self.repulsion_range {
            e += 0.5 * self.repulsion_stiffness * (self.repulsion_range - r).powi(2);
        }
        e
    }

    /// Distance at which adhesion and repulsion balance.
    pub fn zero_force_distance(&self) -> f64 {
        (self.repulsion_stiffness * self.repulsion_range
            - self.attraction_stiffness * self.attraction_range)
            / (self.repulsion_stiffness - self.attraction_stiffness)
    }
}

impl ConservativeTerm for Contact {
    fn name(&self) -> &'static str {
        "contact"
    }

    /// Blocks of 64 pairs: the factors `magnitude(r) / r` side by side (the square roots and
    /// divisions four at a time, the repulsion's range by a select instead of a branch), then
    /// added to the nodes pair after pair, each node's sums kept in registers over its run.
    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        const PAIR_BLOCK: usize = 64;
        let mut s = [0.0; PAIR_BLOCK];
        let (fx, fy, fz) = (&mut *f.fx, &mut *f.fy, &mut *f.fz);
        for pairs in c.pairs.chunks(PAIR_BLOCK) {
            for (s, p) in s.iter_mut().zip(pairs) {
                let r = p.r();
                *s = self.magnitude_branch_free(r) / r;
            }
            // Each node's run of pairs summed in registers and stored once (the same additions
            // in the same order as a read-modify-write per pair).
            let mut k = 0;
            while k < pairs.len() {
                let node = pairs[k].node;
                let i = node as usize;
                let (mut sx, mut sy, mut sz) = (fx[i], fy[i], fz[i]);
                while let Some(p) = pairs.get(k).filter(|p| p.node == node) {
                    sx = s[k].mul_add(p.d[0], sx);
                    sy = s[k].mul_add(p.d[1], sy);
                    sz = s[k].mul_add(p.d[2], sz);
                    k += 1;
                }
                fx[i] = sx;
                fy[i] = sy;
                fz[i] = sz;
            }
        }
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        c.pairs.iter().map(|p| 0.5 * self.pair_energy(p.r())).sum()
    }
}

/// Penalty walls (§5.9): on every wall axis, a node closer than `threshold` to a wall is pushed
/// back by `stiffness (threshold - gap)`; energy `stiffness (threshold - gap)^2 / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walls {
    /// Wall stiffness (CellSim3D: 100 E = 1e5).
    pub stiffness: f64,
    /// Range of the wall force (CellSim3D's threshDist: 0.01).
    pub threshold: f64,
}

impl Walls {
    #[inline(always)]
    fn axis(&self, v: &[f64], out: &mut [f64], lo: f64, hi: f64) {
        let t = self.threshold;
        for (vi, fi) in v.iter().zip(out.iter_mut()) {
            let g = *vi - lo;
            if g < t {
                *fi += self.stiffness * (t - g);
            }
            let g = hi - *vi;
            if g < t {
                *fi -= self.stiffness * (t - g);
            }
        }
    }
}

impl ConservativeTerm for Walls {
    fn name(&self) -> &'static str {
        "walls"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        for a in 0..3 {
            if let crate::Axis::Wall { lo, hi } = c.domain.axes[a] {
                let (v, out) = match a {
                    0 => (c.x, &mut *f.fx),
                    1 => (c.y, &mut *f.fy),
                    _ => (c.z, &mut *f.fz),
                };
                self.axis(v, out, lo, hi);
            }
        }
    }

    fn energy(&self, c: &CellContext<'_>) -> f64 {
        let mut e = 0.0;
        for a in 0..3 {
            if let crate::Axis::Wall { lo, hi } = c.domain.axes[a] {
                let v = [c.x, c.y, c.z][a];
                for &vi in v {
                    for g in [vi - lo, hi - vi] {
                        if g < self.threshold {
                            e += 0.5 * self.stiffness * (self.threshold - g).powi(2);
                        }
                    }
                }
            }
        }
        e
    }
}

/// Internal damping (§5.2): `F_i = -gamma_int sum_j (v_i - v_j)` over the three bonded neighbours,
/// with the full relative velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InternalDamping {
    /// gamma_int (100 in the paper).
    pub coefficient: f64,
}

impl DissipativeTerm for InternalDamping {
    fn name(&self) -> &'static str {
        "internal damping"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        self.add_by_vertex(c.mesh.topology().bonded_neighbours(), [c.vx, c.vy, c.vz], f);
    }
}

impl InternalDamping {
    /// [`DissipativeTerm::add_forces`] from the cell's velocities and each node's neighbours in
    /// bond order ([`cellsim_mesh::Topology::bonded_neighbours`]), node by node: the neighbours'
    /// velocities of a block of nodes are gathered, then `-gamma (v_i - v_j)` of the three
    /// bonds is added to each node of the block side by side. Each node takes its three terms
    /// in the order of the bond loop [`InternalDamping::add_from`], and the terms are the same
    /// numbers (`g (v_j - v_i)` is exactly `-(g (v_i - v_j))`), so the forces are bit for bit
    /// those of the bond loop (tested).
    #[inline(always)]
    pub fn add_by_vertex(&self, bonded: &[[u16; 3]], v: [&[f64]; 3], f: &mut CellForces<'_>) {
        const BLOCK: usize = 20;
        let g = self.coefficient;
        // Slices of equal lengths, so that one bounds check covers the three axes.
        let v = v.map(|a| &a[..v[0].len()]);
        let mut near = [[[0.0; BLOCK]; 3]; 3];
        for (v0, nb) in (0..bonded.len()).step_by(BLOCK).zip(bonded.chunks(BLOCK)) {
            for (k, n) in nb.iter().enumerate() {
                for arm in 0..3 {
                    let p = n[arm] as usize;
                    for x in 0..3 {
                        near[x][arm][k] = v[x][p];
                    }
                }
            }
            let m = nb.len();
            for (x, out) in [&mut *f.fx, &mut *f.fy, &mut *f.fz].into_iter().enumerate() {
                let (own, out) = (&v[x][v0..v0 + m], &mut out[v0..v0 + m]);
                let [n1, n2, n3] = near[x].each_ref().map(|a| &a[..m]);
                for k in 0..m {
                    let wk = own[k];
                    let o = (-g).mul_add(wk - n1[k], out[k]);
                    let o = (-g).mul_add(wk - n2[k], o);
                    out[k] = (-g).mul_add(wk - n3[k], o);
                }
            }
        }
    }

    /// The bond loop: `-gamma (v_i - v_j)` on `i` and its opposite on `j`, bond after bond (the
    /// reference [`InternalDamping::add_by_vertex`] is tested against).
    #[inline(always)]
    pub fn add_from(&self, bonds: &[[u16; 2]], v: [&[f64]; 3], f: &mut CellForces<'_>) {
        let g = self.coefficient;
        let [vx, vy, vz] = v;
        for b in bonds {
            let (i, j) = (b[0] as usize, b[1] as usize);
            let (dx, dy, dz) = (vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j]);
            f.fx[i] = (-g).mul_add(dx, f.fx[i]);
            f.fy[i] = (-g).mul_add(dy, f.fy[i]);
            f.fz[i] = (-g).mul_add(dz, f.fz[i]);
            f.fx[j] = g.mul_add(dx, f.fx[j]);
            f.fy[j] = g.mul_add(dy, f.fy[j]);
            f.fz[j] = g.mul_add(dz, f.fz[j]);
        }
    }
}

/// Medium drag (§5.7): `F_i = -gamma_m v_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MediumDrag {
    /// gamma_m (0.4 in the paper).
    pub coefficient: f64,
}

impl DissipativeTerm for MediumDrag {
    fn name(&self) -> &'static str {
        "medium drag"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        self.add_from([c.vx, c.vy, c.vz], f);
    }
}

impl MediumDrag {
    /// [`DissipativeTerm::add_forces`] from the cell's velocities alone.
    #[inline(always)]
    pub fn add_from(&self, v: [&[f64]; 3], f: &mut CellForces<'_>) {
        let g = self.coefficient;
        let [vx, vy, vz] = v;
        for (out, v) in [(&mut *f.fx, vx), (&mut *f.fy, vy), (&mut *f.fz, vz)] {
            for (o, v) in out.iter_mut().zip(v) {
                *o = (-g).mul_add(*v, *o);
            }
        }
    }
}

/// Inter-membrane friction (§5.6): for every contact pair within `r_A`,
/// `F_i = -gamma_ext (v_ij - (v_ij . n_i) n_i)`, tangential to node `i`'s own outward normal.
/// Partners that are pinned have zero velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MembraneFriction {
    /// gamma_ext (1 in the paper).
    pub coefficient: f64,
}

impl DissipativeTerm for MembraneFriction {
    fn name(&self) -> &'static str {
        "inter-membrane friction"
    }

    #[inline(always)]
    fn add_forces(&self, c: &CellContext<'_>, f: &mut CellForces<'_>) {
        let g = self.coefficient;
        // Pairs come grouped by node, with one normal per group (computed here for a context
        // that does not bring them).
        let computed;
        let normals = if c.normals.is_empty() && !c.pairs.is_empty() {
            let mut n = Vec::new();
            crate::contact_normals(
                c.mesh.topology().neighbours(),
                [c.x, c.y, c.z],
                c.pairs,
                &mut n,
            );
            computed = n;
            &computed[..]
        } else {
            c.normals
        };
        // Slices and the partners' velocities taken out of the structs once, so that the
        // stores to the forces are not taken to move them; each node's three sums are kept in
        // registers over its run of pairs and stored once (the same additions in the same
        // order as one read-modify-write per pair).
        let (fx, fy, fz) = (&mut *f.fx, &mut *f.fy, &mut *f.fz);
        let (own_x, own_y, own_z) = (c.vx, c.vy, c.vz);
        let (all_x, all_y, all_z) = (c.all_vx, c.all_vy, c.all_vz);
        let mut normals = normals.iter();
        let mut rest = c.pairs;
        while let Some(first) = rest.first() {
            let node = first.node;
            let run = rest.iter().take_while(|p| p.node == node).count();
            let (group, tail) = rest.split_at(run);
            rest = tail;
            let n = *normals
                .next()
                .expect("one normal per group of pairs (CellContext::normals)");
            let i = node as usize;
            let (ui, vi, wi) = (own_x[i], own_y[i], own_z[i]);
            let (mut sx, mut sy, mut sz) = (fx[i], fy[i], fz[i]);
            for p in group {
                let j = p.other as usize;
                let (wx, wy, wz) = if p.other == crate::PINNED {
                    (0.0, 0.0, 0.0)
                } else {
                    (all_x[j], all_y[j], all_z[j])
                };
                let vx = ui - wx;
                let vy = vi - wy;
                let vz = wi - wz;
                let vn = vz.mul_add(n[2], vy.mul_add(n[1], vx * n[0]));
                sx = (-g).mul_add((-vn).mul_add(n[0], vx), sx);
                sy = (-g).mul_add((-vn).mul_add(n[1], vy), sy);
                sz = (-g).mul_add((-vn).mul_add(n[2], vz), sz);
            }
            fx[i] = sx;
            fy[i] = sy;
            fz[i] = sz;
        }
    }
}
