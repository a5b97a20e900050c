//! Generation of the GP(3,0) topology and its relaxed rest geometry from first principles.
//!
//! The C180 fullerene is the dual of the frequency-3 (class I) geodesic icosahedron: every
//! icosahedron face is cut into 9 triangles, giving 180 triangles, 270 edges and 92 vertices
//! (12 of degree five, 80 of degree six). Each triangle becomes a node, each shared triangle
//! edge a bond, each geodesic vertex a face (pentagon or hexagon).

use std::collections::HashMap;

use crate::topology::{Face, Topology};
use crate::{NODES, Vec3, add, cross, dot, norm, scale, sub};

const FREQUENCY: usize = 3;

/// The dual construction: node positions on the unit sphere, ordered neighbours and faces.
pub(crate) struct Dual {
    pub positions: Vec<Vec3>,
    pub neighbours: Vec<[u16; 3]>,
    pub faces: Vec<Face>,
}

fn icosahedron() -> (Vec<Vec3>, Vec<[usize; 3]>) {
    let p = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Vec3> = vec![
        [-1.0, p, 0.0],
        [1.0, p, 0.0],
        [-1.0, -p, 0.0],
        [1.0, -p, 0.0],
        [0.0, -1.0, p],
        [0.0, 1.0, p],
        [0.0, -1.0, -p],
        [0.0, 1.0, -p],
        [p, 0.0, -1.0],
        [p, 0.0, 1.0],
        [-p, 0.0, -1.0],
        [-p, 0.0, 1.0],
    ];
    for x in &mut v {
        *x = scale(*x, 1.0 / norm(*x));
    }
    // Every triple of mutually adjacent vertices is a face (edge length 2 / |(1, p, 0)|).
    let edge = 2.0 / (1.0 + p * p).sqrt();
    let adjacent = |a: usize, b: usize| (norm(sub(v[a], v[b])) - edge).abs() < 1e-9;
    let mut faces = Vec::new();
    for a in 0..12 {
        for b in a + 1..12 {
            for c in b + 1..12 {
                if adjacent(a, b) && adjacent(b, c) && adjacent(a, c) {
                    let n = cross(sub(v[b], v[a]), sub(v[c], v[a]));
                    if dot(n, v[a]) > 0.0 {
                        faces.push([a, b, c]);
                    } else {
                        faces.push([a, c, b]);
                    }
                }
            }
        }
    }
    debug_assert_eq!(faces.len(), 20);
    (v, faces)
}

/// Builds the dual of the frequency-3 geodesic icosahedron with outward orientation.
pub(crate) fn dual() -> Dual {
    let (ico, ico_faces) = icosahedron();
    // Geodesic vertices, merged across faces by position.
    let mut points: Vec<Vec3> = Vec::new();
    let mut index: HashMap<[i64; 3], usize> = HashMap::new();
    let mut key_of = |x: Vec3, points: &mut Vec<Vec3>| -> usize {
        let k = [
            (x[0] * 1e6).round() as i64,
            (x[1] * 1e6).round() as i64,
            (x[2] * 1e6).round() as i64,
        ];
        *index.entry(k).or_insert_with(|| {
            points.push(x);
            points.len() - 1
        })
    };
    let mut triangles: Vec<[usize; 3]> = Vec::with_capacity(NODES);
    let f = FREQUENCY as f64;
    for &[a, b, c] in &ico_faces {
        let mut grid = vec![vec![0usize; FREQUENCY + 1]; FREQUENCY + 1];
        for i in 0..=FREQUENCY {
            for j in 0..=FREQUENCY - i {
                let w = (FREQUENCY - i - j) as f64;
                let x = scale(
                    add(
                        add(scale(ico[a], w), scale(ico[b], i as f64)),
                        scale(ico[c], j as f64),
                    ),
                    1.0 / f,
                );
                grid[i][j] = key_of(x, &mut points);
            }
        }
        for i in 0..FREQUENCY {
            for j in 0..FREQUENCY - i {
                triangles.push([grid[i][j], grid[i + 1][j], grid[i][j + 1]]);
                if i + j + 1 < FREQUENCY {
                    triangles.push([grid[i + 1][j], grid[i + 1][j + 1], grid[i][j + 1]]);
                }
            }
        }
    }
    debug_assert_eq!(points.len(), 92);
    debug_assert_eq!(triangles.len(), NODES);

    // Directed edge -> triangle owning it.
    let mut owner: HashMap<(usize, usize), usize> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            owner.insert((tri[k], tri[(k + 1) % 3]), t);
        }
    }
    // Neighbours of triangle (p, q, r): across (p,q), (q,r), (r,p) -- counter-clockwise from outside.
    let neighbours: Vec<[u16; 3]> = triangles
        .iter()
        .map(|tri| {
            let mut n = [0u16; 3];
            for k in 0..3 {
                n[k] = owner[&(tri[(k + 1) % 3], tri[k])] as u16;
            }
            n
        })
        .collect();
    // Faces: triangles around each geodesic vertex, walked counter-clockwise.
    let mut faces: Vec<Face> = Vec::with_capacity(92);
    for v in 0..points.len() {
        let start = triangles
            .iter()
            .position(|t| t.contains(&v))
            .expect("every vertex is in a triangle");
        let mut ring = vec![start as u16];
        let mut t = start;
        loop {
            let tri = triangles[t];
            let k = tri
                .iter()
                .position(|&x| x == v)
                .expect("vertex in triangle");
            let next_vertex = tri[(k + 2) % 3];
            // Triangle holding the directed edge v -> next_vertex follows counter-clockwise.
            t = owner[&(v, next_vertex)];
            if t == start {
                break;
            }
            ring.push(t as u16);
        }
        faces.push(Face::new(&ring).expect("geodesic vertices have degree 5 or 6"));
    }
    faces.sort_by_key(|f| !f.is_pentagon());
    let positions = triangles
        .iter()
        .map(|t| {
            let c = scale(
                add(add(points[t[0]], points[t[1]]), points[t[2]]),
                1.0 / 3.0,
            );
            scale(c, 1.0 / norm(c))
        })
        .collect();
    Dual {
        positions,
        neighbours,
        faces,
    }
}

/// Ratio of pentagon-bond to hexagon-bond rest length in CellSim3D's reference geometry
/// (0.13201 / 0.13600), used as the relaxation target.
pub(crate) const PENTAGON_BOND_RATIO: f64 = 0.13201 / 0.13600;

/// Relaxes node positions on the unit sphere towards target bond lengths.
///
/// Minimises `sum_bonds (|x_i - x_j| - w_b l)^2` with `w_b` = [`PENTAGON_BOND_RATIO`] for bonds on a
/// pentagon and 1 otherwise, and `l` the current weighted mean, by projected gradient descent on
/// the unit sphere.
pub(crate) fn relax_on_sphere(
    topology: &Topology,
    mut x: Vec<Vec3>,
    iterations: usize,
) -> Vec<Vec3> {
    let bonds = topology.bonds();
    let mut pentagon_edges = std::collections::HashSet::new();
    for f in topology.faces().iter().filter(|f| f.is_pentagon()) {
        let v = f.vertices();
        for k in 0..v.len() {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            pentagon_edges.insert([a.min(b), a.max(b)]);
        }
    }
    let weight: Vec<f64> = bonds
        .iter()
        .map(|b| {
            if pentagon_edges.contains(b) {
                PENTAGON_BOND_RATIO
            } else {
                1.0
            }
        })
        .collect();
    for _ in 0..iterations {
        let mean: f64 = bonds
            .iter()
            .zip(&weight)
            .map(|(&[i, j], w)| norm(sub(x[i as usize], x[j as usize])) / w)
            .sum::<f64>()
            / bonds.len() as f64;
        let mut grad = vec![[0.0; 3]; x.len()];
        for (&[i, j], w) in bonds.iter().zip(&weight) {
            let (i, j) = (i as usize, j as usize);
            let d = sub(x[i], x[j]);
            let r = norm(d);
            let g = scale(d, (r - w * mean) / r);
            grad[i] = add(grad[i], g);
            grad[j] = sub(grad[j], g);
        }
        for (xi, gi) in x.iter_mut().zip(&grad) {
            let moved = sub(*xi, scale(*gi, 0.2));
            *xi = scale(moved, 1.0 / norm(moved));
        }
    }
    x
}
