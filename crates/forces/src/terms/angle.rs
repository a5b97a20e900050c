//! The bond-angle term (CellSim3D §5.3) and the one pass by vertex over the bonds and angles
//! that the field runs ([`add_bonds_and_angles`]).

use super::{BondSpring, ConservativeTerm};
use crate::{CellContext, CellForces};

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
