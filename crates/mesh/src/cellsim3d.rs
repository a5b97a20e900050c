//! Reading and writing a CellSim3D mesh: the files `C180` (180 lines `x y z`), `C180NN`
//! (180 lines `n1, n2, n3, s`: the 1-based neighbours of each node and a sign) and
//! `C180_pentahexa` (12 lines of 5 then 80 lines of 6 zero-based face vertices in cyclic order).
//!
//! The parser takes the files' contents; the caller names them for error messages. The loaded
//! neighbour triples and faces are reordered where needed so that the mesh satisfies this crate's
//! outward-orientation invariant (CellSim3D's own face file is inconsistently oriented).

use crate::geometry::{centre_of_mass, faces_outward};
use crate::topology::{Face, Topology, TopologyError};
use crate::{CellMesh, FACES, NODES, PENTAGONS, Vec3, cross, dot, sub};

/// An error in a CellSim3D mesh file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Cellsim3dMeshError {
    /// A line could not be parsed.
    #[error("{file}:{line}: {message}")]
    Line {
        /// The file's name as given by the caller.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// The file has the wrong number of lines.
    #[error("{file}: expected {expected} non-empty lines, found {found}")]
    LineCount {
        /// The file's name.
        file: String,
        /// Lines expected.
        expected: usize,
        /// Lines found.
        found: usize,
    },
    /// The files parse but do not describe a valid C180 shell.
    #[error("{file}: {source}")]
    Topology {
        /// The file the inconsistency was found in.
        file: String,
        /// The underlying problem.
        source: TopologyError,
    },
}

/// The contents of the three CellSim3D mesh files, with names used in error messages.
#[derive(Clone, Copy, Debug)]
pub struct Cellsim3dFiles<'a> {
    /// Name and contents of the positions file (`C180`).
    pub positions: (&'a str, &'a str),
    /// Name and contents of the neighbour file (`C180NN`).
    pub neighbours: (&'a str, &'a str),
    /// Name and contents of the face file (`C180_pentahexa`).
    pub faces: (&'a str, &'a str),
}

fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty())
}

fn fields(line: &str) -> Vec<&str> {
    line.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .collect()
}

fn line_error(file: &str, line: usize, message: String) -> Cellsim3dMeshError {
    Cellsim3dMeshError::Line {
        file: file.to_string(),
        line,
        message,
    }
}

fn count_error(file: &str, expected: usize, found: usize) -> Cellsim3dMeshError {
    Cellsim3dMeshError::LineCount {
        file: file.to_string(),
        expected,
        found,
    }
}

/// Parses the three files into a mesh.
pub fn parse(files: Cellsim3dFiles<'_>) -> Result<CellMesh, Cellsim3dMeshError> {
    let (pname, ptext) = files.positions;
    let mut positions: Vec<Vec3> = Vec::with_capacity(NODES);
    for (n, line) in lines(ptext) {
        let f = fields(line);
        if f.len() != 3 {
            return Err(line_error(
                pname,
                n,
                format!("expected 3 coordinates `x y z`, found {} fields", f.len()),
            ));
        }
        let mut p = [0.0; 3];
        for (k, s) in f.iter().enumerate() {
            p[k] = s
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| line_error(pname, n, format!("`{s}` is not a finite number")))?;
        }
        positions.push(p);
    }
    if positions.len() != NODES {
        return Err(count_error(pname, NODES, positions.len()));
    }

    let (nname, ntext) = files.neighbours;
    let mut neighbours: Vec<[u16; 3]> = Vec::with_capacity(NODES);
    for (n, line) in lines(ntext) {
        let f = fields(line);
        if f.len() != 4 && f.len() != 3 {
            return Err(line_error(
                nname,
                n,
                format!(
                    "expected 3 neighbours and a sign `n1, n2, n3, s` (1-based), found {} fields",
                    f.len()
                ),
            ));
        }
        let mut t = [0u16; 3];
        for k in 0..3 {
            let v: usize = f[k].parse().map_err(|_| {
                line_error(
                    nname,
                    n,
                    format!("`{}` is not a node number 1..={NODES}", f[k]),
                )
            })?;
            if v == 0 || v > NODES {
                return Err(line_error(
                    nname,
                    n,
                    format!("neighbour {v} is out of range; node numbers are 1..={NODES}"),
                ));
            }
            t[k] = (v - 1) as u16;
        }
        if f.len() == 4 && !matches!(f[3], "1" | "-1" | "+1" | "1.0" | "-1.0") {
            return Err(line_error(
                nname,
                n,
                format!("sign `{}` must be 1 or -1", f[3]),
            ));
        }
        neighbours.push(t);
    }
    if neighbours.len() != NODES {
        return Err(count_error(nname, NODES, neighbours.len()));
    }

    let (fname, ftext) = files.faces;
    let mut faces = Vec::with_capacity(FACES);
    for (n, line) in lines(ftext) {
        let f = fields(line);
        let want = if faces.len() < PENTAGONS { 5 } else { 6 };
        if f.len() != want {
            return Err(line_error(
                fname,
                n,
                format!(
                    "expected {want} vertices (the first {PENTAGONS} faces are pentagons, the rest hexagons), found {}",
                    f.len()
                ),
            ));
        }
        let mut v = Vec::with_capacity(6);
        for s in f {
            let k: usize = s.parse().map_err(|_| {
                line_error(fname, n, format!("`{s}` is not a node index 0..{NODES}"))
            })?;
            if k >= NODES {
                return Err(line_error(
                    fname,
                    n,
                    format!("vertex {k} is out of range; indices are 0-based, 0..{NODES}"),
                ));
            }
            v.push(k as u16);
        }
        faces.push(Face::new(&v).expect("5 or 6 vertices"));
    }
    if faces.len() != FACES {
        return Err(count_error(fname, FACES, faces.len()));
    }

    // Orient neighbour triples outward by geometry.
    let (x, y, z): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        positions.iter().map(|p| p[0]).collect(),
        positions.iter().map(|p| p[1]).collect(),
        positions.iter().map(|p| p[2]).collect(),
    );
    let c = centre_of_mass(&x, &y, &z);
    for (i, t) in neighbours.iter_mut().enumerate() {
        let p = |k: u16| positions[k as usize];
        let normal = cross(sub(p(t[1]), p(t[0])), sub(p(t[2]), p(t[0])));
        if dot(normal, sub(positions[i], c)) < 0.0 {
            t.swap(1, 2);
        }
    }
    // Orient faces outward by geometry: build an unvalidated topology first.
    let topo_err = |file: &str, source| Cellsim3dMeshError::Topology {
        file: file.to_string(),
        source,
    };
    let probe = Topology::new_unchecked(neighbours.clone(), faces.clone())
        .map_err(|e| topo_err(nname, e))?;
    let flip: Vec<bool> = faces_outward(&probe, &x, &y, &z)
        .iter()
        .map(|o| !o)
        .collect();
    let topology =
        Topology::with_orientation(neighbours, faces, &flip).map_err(|e| topo_err(fname, e))?;
    CellMesh::new(topology, positions).map_err(|e| topo_err(pname, e))
}

/// The three CellSim3D files of a mesh, as text: `(C180, C180NN, C180_pentahexa)`.
///
/// The sign column is written as `1` because this crate's neighbour order is already outward.
pub fn write(mesh: &CellMesh) -> (String, String, String) {
    use std::fmt::Write;
    let mut p = String::new();
    for q in mesh.rest().positions() {
        writeln!(p, "{:.17e} {:.17e} {:.17e}", q[0], q[1], q[2]).expect("write to String");
    }
    let mut n = String::new();
    for t in mesh.topology().neighbours() {
        writeln!(n, "{}, {}, {}, 1", t[0] + 1, t[1] + 1, t[2] + 1).expect("write to String");
    }
    let mut f = String::new();
    for face in mesh.topology().faces() {
        let v: Vec<String> = face.vertices().iter().map(|k| k.to_string()).collect();
        writeln!(f, "{}", v.join(" ")).expect("write to String");
    }
    (p, n, f)
}
