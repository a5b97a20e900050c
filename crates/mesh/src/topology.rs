//! The C180 graph: nodes, ordered neighbours, bonds, bond angles and faces.

use crate::{ANGLES, BONDS, FACES, NODES, PENTAGONS};

/// One bond angle: the angle at `vertex` between the arms to `ends[0]` and `ends[1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Angle {
    /// The node at the apex of the angle.
    pub vertex: u16,
    /// The two end nodes (both bonded to `vertex`).
    pub ends: [u16; 2],
}

/// A face of the shell: a pentagon or a hexagon, vertices in counter-clockwise order seen from outside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Face {
    len: u8,
    vertices: [u16; 6],
}

impl Face {
    /// Builds a face from 5 or 6 node indices in cyclic order. Returns `None` for any other length.
    pub fn new(vertices: &[u16]) -> Option<Face> {
        if vertices.len() != 5 && vertices.len() != 6 {
            return None;
        }
        let mut v = [0u16; 6];
        v[..vertices.len()].copy_from_slice(vertices);
        Some(Face {
            len: vertices.len() as u8,
            vertices: v,
        })
    }

    /// The vertices in cyclic order.
    pub fn vertices(&self) -> &[u16] {
        &self.vertices[..self.len as usize]
    }

    /// True for the 12 pentagons.
    pub fn is_pentagon(&self) -> bool {
        self.len == 5
    }

    fn reversed(&self) -> Face {
        let mut v: Vec<u16> = self.vertices().to_vec();
        v.reverse();
        Face::new(&v).expect("same length")
    }
}

/// The connectivity of a C180 shell.
///
/// Architecture invariant: for every node `i` with neighbours `[n1, n2, n3]`,
/// `(x[n2] - x[n1]) x (x[n3] - x[n1])` points out of the cell for any star-shaped placement,
/// and every face lists its vertices counter-clockwise seen from outside. Forces and normals
/// rely on this orientation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topology {
    neighbours: Vec<[u16; 3]>,
    bonds: Vec<[u16; 2]>,
    bond_slots: Vec<[u8; 2]>,
    bonded: Vec<[u16; 3]>,
    angles: Vec<Angle>,
    faces: Vec<Face>,
}

/// What is wrong with a candidate topology.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TopologyError {
    /// The node count is not 180.
    #[error("expected {NODES} nodes, found {0}")]
    NodeCount(usize),
    /// A neighbour index is out of range or repeated.
    #[error(
        "node {node}: neighbour list {neighbours:?} must hold three distinct nodes in 0..{NODES}, none equal to the node itself"
    )]
    BadNeighbours {
        /// The node (0-based).
        node: usize,
        /// Its neighbour list.
        neighbours: [u16; 3],
    },
    /// Node a lists b but b does not list a.
    #[error("bond {a}-{b} is listed by node {a} but not by node {b}")]
    Asymmetric {
        /// First node.
        a: usize,
        /// Second node.
        b: usize,
    },
    /// Wrong number of faces or of pentagons.
    #[error(
        "expected {FACES} faces ({PENTAGONS} pentagons, 80 hexagons), found {faces} faces with {pentagons} pentagons"
    )]
    FaceCount {
        /// Number of faces found.
        faces: usize,
        /// Number of pentagons found.
        pentagons: usize,
    },
    /// Consecutive face vertices that are not bonded.
    #[error("face {face}: consecutive vertices {a} and {b} are not bonded")]
    FaceEdge {
        /// Face index (0-based).
        face: usize,
        /// First vertex.
        a: usize,
        /// Second vertex.
        b: usize,
    },
    /// An edge that is not in exactly two faces.
    #[error("bond {a}-{b} lies in {count} faces; every bond must lie in exactly 2")]
    EdgeFaceCount {
        /// First node.
        a: usize,
        /// Second node.
        b: usize,
        /// How many faces contain it.
        count: usize,
    },
    /// Node normals or faces point inwards for the given positions.
    #[error(
        "the neighbour order or face order is not outward for the given positions (node normals and faces must point away from the centre)"
    )]
    NotOutward,
    /// The faces are not consistently oriented.
    #[error("faces are not consistently oriented: directed edge {a}->{b} appears twice")]
    Orientation {
        /// First node.
        a: usize,
        /// Second node.
        b: usize,
    },
}

impl Topology {
    /// Builds and validates a topology from ordered neighbour triples and faces.
    ///
    /// The neighbour order and face orientation are taken as given; [`Topology::validate`]
    /// checks the combinatorics (degrees, symmetry, faces, Euler characteristic) but not the
    /// geometric orientation, which needs positions (see [`crate::geometry::is_outward`]).
    pub fn new(neighbours: Vec<[u16; 3]>, faces: Vec<Face>) -> Result<Topology, TopologyError> {
        let t = Topology::new_parts(neighbours, faces)?;
        t.validate()?;
        Ok(t)
    }

    fn new_parts(neighbours: Vec<[u16; 3]>, faces: Vec<Face>) -> Result<Topology, TopologyError> {
        if neighbours.len() != NODES {
            return Err(TopologyError::NodeCount(neighbours.len()));
        }
        for (i, n) in neighbours.iter().enumerate() {
            let bad = n.iter().any(|&j| j as usize >= NODES || j as usize == i)
                || n[0] == n[1]
                || n[1] == n[2]
                || n[0] == n[2];
            if bad {
                return Err(TopologyError::BadNeighbours {
                    node: i,
                    neighbours: *n,
                });
            }
        }
        let mut bonds = Vec::with_capacity(BONDS);
        let mut bond_slots = Vec::with_capacity(BONDS);
        for (i, n) in neighbours.iter().enumerate() {
            for (s, &j) in n.iter().enumerate() {
                let j = j as usize;
                let back = neighbours[j].iter().position(|&k| k as usize == i);
                let Some(back) = back else {
                    return Err(TopologyError::Asymmetric { a: i, b: j });
                };
                if i < j {
                    bonds.push([i as u16, j as u16]);
                    bond_slots.push([s as u8, back as u8]);
                }
            }
        }
        let mut bonded = vec![[0u16; 3]; NODES];
        let mut filled = [0usize; NODES];
        for &[i, j] in &bonds {
            for (a, b) in [(i, j), (j, i)] {
                bonded[a as usize][filled[a as usize]] = b;
                filled[a as usize] += 1;
            }
        }
        let mut angles = Vec::with_capacity(ANGLES);
        for (i, n) in neighbours.iter().enumerate() {
            for (a, b) in [(0, 1), (1, 2), (0, 2)] {
                angles.push(Angle {
                    vertex: i as u16,
                    ends: [n[a], n[b]],
                });
            }
        }
        Ok(Topology {
            neighbours,
            bonds,
            bond_slots,
            bonded,
            angles,
            faces,
        })
    }

    /// Builds a topology checking only the neighbour lists (degrees and symmetry), not the faces.
    pub(crate) fn new_unchecked(
        neighbours: Vec<[u16; 3]>,
        faces: Vec<Face>,
    ) -> Result<Topology, TopologyError> {
        Topology::new_parts(neighbours, faces)
    }

    /// Checks counts, face edges, that each bond lies in two faces, and consistent face orientation.
    pub fn validate(&self) -> Result<(), TopologyError> {
        let pentagons = self.faces.iter().filter(|f| f.is_pentagon()).count();
        if self.faces.len() != FACES || pentagons != PENTAGONS {
            return Err(TopologyError::FaceCount {
                faces: self.faces.len(),
                pentagons,
            });
        }
        let mut directed = std::collections::HashSet::new();
        let mut edge_count = std::collections::HashMap::new();
        for (fi, f) in self.faces.iter().enumerate() {
            let v = f.vertices();
            for k in 0..v.len() {
                let a = v[k] as usize;
                let b = v[(k + 1) % v.len()] as usize;
                if a >= NODES || b >= NODES || !self.neighbours[a].contains(&(b as u16)) {
                    return Err(TopologyError::FaceEdge { face: fi, a, b });
                }
                if !directed.insert((a, b)) {
                    return Err(TopologyError::Orientation { a, b });
                }
                *edge_count.entry((a.min(b), a.max(b))).or_insert(0usize) += 1;
            }
        }
        for &[a, b] in &self.bonds {
            let count = edge_count
                .get(&(a as usize, b as usize))
                .copied()
                .unwrap_or(0);
            if count != 2 {
                return Err(TopologyError::EdgeFaceCount {
                    a: a as usize,
                    b: b as usize,
                    count,
                });
            }
        }
        Ok(())
    }

    /// The three neighbours of each node, in outward (counter-clockwise) order.
    pub fn neighbours(&self) -> &[[u16; 3]] {
        &self.neighbours
    }

    /// The 270 bonds, each once, as `[i, j]` with `i < j`.
    pub fn bonds(&self) -> &[[u16; 2]] {
        &self.bonds
    }

    /// The three neighbours of each node in the order of their bonds in [`Topology::bonds`]:
    /// a loop over the nodes that takes each node's bonds in this order adds to each node in
    /// the order a loop over the bonds does.
    pub fn bonded_neighbours(&self) -> &[[u16; 3]] {
        &self.bonded
    }

    /// For each bond `[i, j]`, the slot of `j` in `i`'s neighbour list and of `i` in `j`'s.
    pub fn bond_slots(&self) -> &[[u8; 2]] {
        &self.bond_slots
    }

    /// The 540 bond angles: for node `i` with neighbours `[n1, n2, n3]` the angles
    /// `(n1, i, n2)`, `(n2, i, n3)`, `(n1, i, n3)`, in that order, node after node.
    pub fn angles(&self) -> &[Angle] {
        &self.angles
    }

    /// The 92 faces: first the 12 pentagons, then the 80 hexagons (for generated meshes; a loaded
    /// mesh keeps its file order).
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// Number of nodes minus bonds plus faces (2 for a sphere).
    pub fn euler_characteristic(&self) -> i64 {
        self.neighbours.len() as i64 - self.bonds.len() as i64 + self.faces.len() as i64
    }

    /// Builds a topology reversing the faces flagged in `flip_faces`.
    pub(crate) fn with_orientation(
        neighbours: Vec<[u16; 3]>,
        faces: Vec<Face>,
        flip_faces: &[bool],
    ) -> Result<Topology, TopologyError> {
        let faces = faces
            .iter()
            .zip(flip_faces)
            .map(|(f, &flip)| if flip { f.reversed() } else { *f })
            .collect();
        Topology::new(neighbours, faces)
    }
}
