//! The C180 fullerene cell mesh of CellSim3D-type cell models.
//!
//! Each cell is a closed shell of 180 nodes with the connectivity of the C180 fullerene, the
//! Goldberg polyhedron GP(3,0): 270 bonds, 540 bond angles and 92 faces (12 pentagons and 80
//! hexagons). This crate generates that topology from first principles (the dual of the
//! frequency-3 geodesic icosahedron) with a consistent outward orientation, gives it a relaxed
//! rest geometry of mean radius 0.5818, and computes the geometry of deformed cells: centre of
//! mass, volume, area, sphericity and node normals. It also parses a user-supplied CellSim3D
//! mesh (the files `C180`, `C180NN` and `C180_pentahexa`, given as text).
//!
//! ```
//! use cellsim_mesh::{CellMesh, geometry};
//!
//! let mesh = CellMesh::c180();
//! assert_eq!(mesh.topology().bonds().len(), 270);
//! let (x, y, z) = mesh.rest().coordinates();
//! let shape = geometry::shape(mesh.topology(), &x, &y, &z);
//! assert!((shape.volume - 0.7866).abs() < 0.01);
//! assert!(shape.sphericity() > 0.98);
//! ```
//!
//! The crate does no I/O: the CellSim3D parser takes the files' contents as strings.

pub mod cellsim3d;
mod generate;
pub mod geometry;
#[cfg(feature = "proptest-support")]
pub mod strategies;
pub mod topology;

pub use topology::{Angle, Face, Topology, TopologyError};

/// Nodes per cell.
pub const NODES: usize = 180;
/// Bonds per cell.
pub const BONDS: usize = 270;
/// Bond angles per cell (three at every node).
pub const ANGLES: usize = 540;
/// Faces per cell.
pub const FACES: usize = 92;
/// Pentagonal faces per cell.
pub const PENTAGONS: usize = 12;
/// Mean node radius of the rest shape (CellSim3D's reference geometry: 0.58179).
pub const REST_RADIUS: f64 = 0.581_786;

/// A 3-vector.
pub type Vec3 = [f64; 3];

#[inline]
pub(crate) fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline]
pub(crate) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub(crate) fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub(crate) fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// The rest (reference) shape of a cell: node positions centred at the origin, rest bond lengths
/// and rest bond angles.
#[derive(Clone, Debug, PartialEq)]
pub struct RestShape {
    positions: Vec<Vec3>,
    bond_lengths: Vec<f64>,
    angle_values: Vec<f64>,
    angle_cos_sin: Vec<[f64; 2]>,
    /// `[cos, sin]` of the rest angles by slot: `[c][s][a / 3]` for the angles `a` with
    /// `a % 3 == s`.
    angle_cos_sin_by_slot: [[Vec<f64>; 3]; 2],
    /// `1 / R0` of the bond from each node to its neighbour `arm`: `[arm][v]`.
    inverse_bond_lengths_by_arm: [Vec<f64>; 3],
}

impl RestShape {
    fn from_positions(topology: &Topology, mut positions: Vec<Vec3>) -> RestShape {
        let n = positions.len() as f64;
        let mut c = [0.0; 3];
        for p in &positions {
            c = add(c, *p);
        }
        c = scale(c, 1.0 / n);
        for p in &mut positions {
            *p = sub(*p, c);
        }
        let bond_lengths = topology
            .bonds()
            .iter()
            .map(|&[i, j]| norm(sub(positions[i as usize], positions[j as usize])))
            .collect();
        let angle_values: Vec<f64> = topology
            .angles()
            .iter()
            .map(|a| {
                let v = positions[a.vertex as usize];
                let p = sub(positions[a.ends[0] as usize], v);
                let q = sub(positions[a.ends[1] as usize], v);
                (dot(p, q) / (norm(p) * norm(q))).clamp(-1.0, 1.0).acos()
            })
            .collect();
        let angle_cos_sin: Vec<[f64; 2]> =
            angle_values.iter().map(|t| [t.cos(), t.sin()]).collect();
        let angle_cos_sin_by_slot = [0, 1].map(|c| {
            [0, 1, 2].map(|slot| {
                angle_cos_sin
                    .iter()
                    .skip(slot)
                    .step_by(3)
                    .map(|cs| cs[c])
                    .collect()
            })
        });
        let inverse_bond_lengths_by_arm = [0, 1, 2].map(|arm| {
            topology
                .neighbours()
                .iter()
                .enumerate()
                .map(|(v, n)| 1.0 / norm(sub(positions[v], positions[n[arm] as usize])))
                .collect()
        });
        RestShape {
            positions,
            bond_lengths,
            angle_values,
            angle_cos_sin,
            angle_cos_sin_by_slot,
            inverse_bond_lengths_by_arm,
        }
    }

    /// Node positions relative to the centre of mass.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The positions as three coordinate vectors (structure of arrays).
    pub fn coordinates(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        (
            self.positions.iter().map(|p| p[0]).collect(),
            self.positions.iter().map(|p| p[1]).collect(),
            self.positions.iter().map(|p| p[2]).collect(),
        )
    }

    /// Rest length of each bond, in [`Topology::bonds`] order.
    pub fn bond_lengths(&self) -> &[f64] {
        &self.bond_lengths
    }

    /// Rest value (radians) of each angle, in [`Topology::angles`] order.
    pub fn angle_values(&self) -> &[f64] {
        &self.angle_values
    }

    /// `[cos, sin]` of each rest angle, in [`Topology::angles`] order.
    pub fn angle_cos_sin(&self) -> &[[f64; 2]] {
        &self.angle_cos_sin
    }

    /// The same values by slot, for meshes that list their angles three per vertex (C180 and
    /// every mesh of degree three): `[cos, sin][slot][v]` belongs to angle `3 v + slot`.
    pub fn angle_cos_sin_by_slot(&self) -> &[[Vec<f64>; 3]; 2] {
        &self.angle_cos_sin_by_slot
    }

    /// `1 / R0` of the bond from node `v` to its neighbour `arm` ([`Topology::neighbours`]), as
    /// `[arm][v]`: each bond's rest length seen from both of its ends.
    pub fn inverse_bond_lengths_by_arm(&self) -> &[Vec<f64>; 3] {
        &self.inverse_bond_lengths_by_arm
    }
}

/// A cell mesh: topology plus rest shape. Shared by every cell of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct CellMesh {
    topology: Topology,
    rest: RestShape,
}

impl CellMesh {
    /// The generated C180 mesh: GP(3,0) topology, relaxed on the sphere towards equal bond
    /// lengths and scaled to mean radius [`REST_RADIUS`].
    pub fn c180() -> CellMesh {
        let dual = generate::dual();
        let topology = Topology::new(dual.neighbours, dual.faces)
            .expect("the generated GP(3,0) topology is valid");
        let relaxed = generate::relax_on_sphere(&topology, dual.positions, 4000);
        let mean = relaxed.iter().map(|p| norm(*p)).sum::<f64>() / relaxed.len() as f64;
        let positions = relaxed
            .iter()
            .map(|p| scale(*p, REST_RADIUS / mean))
            .collect();
        CellMesh::new(topology, positions).expect("the generated mesh is outward oriented")
    }

    /// Combines a topology with rest positions, checking the outward orientation.
    pub fn new(topology: Topology, positions: Vec<Vec3>) -> Result<CellMesh, TopologyError> {
        if positions.len() != NODES {
            return Err(TopologyError::NodeCount(positions.len()));
        }
        let rest = RestShape::from_positions(&topology, positions);
        let (x, y, z) = rest.coordinates();
        if !geometry::is_outward(&topology, &x, &y, &z) {
            return Err(TopologyError::NotOutward);
        }
        Ok(CellMesh { topology, rest })
    }

    /// The same topology with the rest shape scaled by `factor` about its centre: rest bond
    /// lengths `factor` times as long, the same rest angles (up to rounding). `factor` must be
    /// finite and greater than 0.
    pub fn scaled(&self, factor: f64) -> CellMesh {
        assert!(
            factor.is_finite() && factor > 0.0,
            "a mesh scale must be finite and greater than 0, not {factor}"
        );
        let positions = self
            .rest
            .positions
            .iter()
            .map(|p| scale(*p, factor))
            .collect();
        CellMesh {
            topology: self.topology.clone(),
            rest: RestShape::from_positions(&self.topology, positions),
        }
    }

    /// The connectivity.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// The rest shape.
    pub fn rest(&self) -> &RestShape {
        &self.rest
    }
}

/// Summary statistics of a rest shape, for comparison with CellSim3D's reference geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshStatistics {
    /// Mean bond length.
    pub mean_bond: f64,
    /// Mean length of bonds on pentagons.
    pub pentagon_bond: f64,
    /// Mean length of bonds between two hexagons.
    pub hexagon_bond: f64,
    /// Mean pentagon-interior angle (degrees).
    pub pentagon_angle: f64,
    /// Mean of the other angles (degrees).
    pub other_angle: f64,
    /// Volume.
    pub volume: f64,
    /// Area.
    pub area: f64,
    /// Sphericity.
    pub sphericity: f64,
    /// Mean node radius.
    pub mean_radius: f64,
}

impl MeshStatistics {
    /// CellSim3D's reference geometry (its file `C180`), as published in its documentation.
    pub const CELLSIM3D: MeshStatistics = MeshStatistics {
        mean_bond: 0.135114,
        pentagon_bond: 0.13201,
        hexagon_bond: 0.13600,
        pentagon_angle: 108.0,
        other_angle: 119.99,
        volume: 0.786651,
        area: 4.168143,
        sphericity: 0.98870,
        mean_radius: 0.581786,
    };

    /// Statistics of a mesh's rest shape.
    pub fn of(mesh: &CellMesh) -> MeshStatistics {
        let t = mesh.topology();
        let r = mesh.rest();
        let mut on_pentagon = [false; NODES];
        let mut pentagon_edges = std::collections::HashSet::new();
        for f in t.faces().iter().filter(|f| f.is_pentagon()) {
            let v = f.vertices();
            for k in 0..v.len() {
                on_pentagon[v[k] as usize] = true;
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                pentagon_edges.insert((a.min(b), a.max(b)));
            }
        }
        let (mut ps, mut pn, mut hs, mut hn) = (0.0, 0, 0.0, 0);
        for (b, &l) in t.bonds().iter().zip(r.bond_lengths()) {
            if pentagon_edges.contains(&(b[0], b[1])) {
                ps += l;
                pn += 1;
            } else {
                hs += l;
                hn += 1;
            }
        }
        let (mut pa, mut pan, mut oa, mut oan) = (0.0, 0, 0.0, 0);
        for (a, &v) in t.angles().iter().zip(r.angle_values()) {
            let [e0, e1] = a.ends;
            let interior = pentagon_edges.contains(&(a.vertex.min(e0), a.vertex.max(e0)))
                && pentagon_edges.contains(&(a.vertex.min(e1), a.vertex.max(e1)));
            if interior {
                pa += v.to_degrees();
                pan += 1;
            } else {
                oa += v.to_degrees();
                oan += 1;
            }
        }
        let (x, y, z) = r.coordinates();
        let s = geometry::shape(t, &x, &y, &z);
        MeshStatistics {
            mean_bond: r.bond_lengths().iter().sum::<f64>() / BONDS as f64,
            pentagon_bond: ps / pn as f64,
            hexagon_bond: hs / hn as f64,
            pentagon_angle: pa / pan as f64,
            other_angle: oa / oan as f64,
            volume: s.volume,
            area: s.area,
            sphericity: s.sphericity(),
            mean_radius: geometry::mean_radius(&x, &y, &z),
        }
    }
}
