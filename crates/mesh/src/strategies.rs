//! Proptest strategies for cell states (feature `proptest-support`), shared by the tests of the
//! force, division and integrator crates.

use proptest::prelude::*;

use crate::{CellMesh, NODES, Vec3};

/// Node coordinates of one or more cells, structure of arrays, 180 nodes per cell in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Cells {
    /// x coordinates.
    pub x: Vec<f64>,
    /// y coordinates.
    pub y: Vec<f64>,
    /// z coordinates.
    pub z: Vec<f64>,
}

impl Cells {
    /// Number of cells.
    pub fn count(&self) -> usize {
        self.x.len() / NODES
    }

    fn push_cell(&mut self, mesh: &CellMesh, scale: f64, rotation: [[f64; 3]; 3], centre: Vec3) {
        for p in mesh.rest().positions() {
            let q = [
                rotation[0][0] * p[0] + rotation[0][1] * p[1] + rotation[0][2] * p[2],
                rotation[1][0] * p[0] + rotation[1][1] * p[1] + rotation[1][2] * p[2],
                rotation[2][0] * p[0] + rotation[2][1] * p[1] + rotation[2][2] * p[2],
            ];
            self.x.push(centre[0] + scale * q[0]);
            self.y.push(centre[1] + scale * q[1]);
            self.z.push(centre[2] + scale * q[2]);
        }
    }
}

/// A rotation matrix from three angles (z-y-z Euler convention).
fn rotation(a: f64, b: f64, c: f64) -> [[f64; 3]; 3] {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    [
        [ca * cb * cc - sa * sc, -ca * cb * sc - sa * cc, ca * sb],
        [sa * cb * cc + ca * sc, -sa * cb * sc + ca * cc, sa * sb],
        [-sb * cc, sb * sc, cb],
    ]
}

fn rotations() -> impl Strategy<Value = [[f64; 3]; 3]> {
    (
        0.0..std::f64::consts::TAU,
        0.0..std::f64::consts::PI,
        0.0..std::f64::consts::TAU,
    )
        .prop_map(|(a, b, c)| rotation(a, b, c))
}

fn centres() -> impl Strategy<Value = Vec3> {
    [-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64]
}

/// One undeformed cell: the rest shape scaled by 0.9..1.6 (from rest size to an inflated cell),
/// rotated and translated.
pub fn cell() -> impl Strategy<Value = Cells> {
    (0.9..1.6f64, rotations(), centres()).prop_map(|(s, r, c)| {
        let mesh = CellMesh::c180();
        let mut cells = Cells {
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
        };
        cells.push_cell(&mesh, s, r, c);
        cells
    })
}

/// One strained cell: a scaled, rotated cell whose every node is displaced independently by up to
/// `0.02` per coordinate (a generic non-rest state; all bonds and angles strained).
pub fn strained_cell() -> impl Strategy<Value = Cells> {
    (cell(), proptest::collection::vec(-0.02..0.02f64, 3 * NODES)).prop_map(|(mut c, d)| {
        for i in 0..NODES {
            c.x[i] += d[3 * i];
            c.y[i] += d[3 * i + 1];
            c.z[i] += d[3 * i + 2];
        }
        c
    })
}

/// Two touching inflated cells: both scaled by 1.5 (radius about 0.87) and randomly rotated,
/// with centres `1.62..1.78` apart along a random direction, so that many node pairs of the two
/// cells are within 0.3 of each other and some within 0.2.
pub fn touching_cells() -> impl Strategy<Value = Cells> {
    (
        rotations(),
        rotations(),
        1.62..1.78f64,
        0.0..std::f64::consts::TAU,
        -1.0..1.0f64,
        proptest::collection::vec(-0.01..0.01f64, 6 * NODES),
    )
        .prop_map(|(r1, r2, d, phi, cz, jitter)| {
            let mesh = CellMesh::c180();
            let sz = (1.0 - cz * cz).sqrt();
            let dir = [sz * phi.cos(), sz * phi.sin(), cz];
            let mut cells = Cells {
                x: Vec::new(),
                y: Vec::new(),
                z: Vec::new(),
            };
            cells.push_cell(&mesh, 1.5, r1, [0.0; 3]);
            cells.push_cell(&mesh, 1.5, r2, [d * dir[0], d * dir[1], d * dir[2]]);
            for i in 0..2 * NODES {
                cells.x[i] += jitter[3 * i];
                cells.y[i] += jitter[3 * i + 1];
                cells.z[i] += jitter[3 * i + 2];
            }
            cells
        })
}
