//! Extended XYZ (the format of ASE and OVITO): every frame of a run appended to one file.
//!
//! Each frame is a count line, a comment line of `key=value` pairs, and one line per particle:
//!
//! ```text
//! 2
//! Lattice="Lx 0 0 0 Ly 0 0 0 Lz" Origin="x0 y0 z0" pbc="F T F" Time=0.1 Step=1000 Properties=species:S:1:pos:R:3:id:I:1:parent:I:1:kind:I:1:volume:R:1:pressure:R:1:velo:R:3
//! C 1.0 2.0 0.9 0 -1 0 2.31 50.0 0.0 0.0 0.0
//! ```
//!
//! Particles are cell centres ([`XyzContent::Centres`]; species `C`, pins `X`, with the id,
//! parent, kind (0 cell, 1 pin), volume, pressure and centre-of-mass velocity of each cell) or
//! every node ([`XyzContent::Nodes`]; species `C`/`X`, with the cell id, the node index 0..179,
//! kind and velocity). Pin `k` has the id `-1 - k` ([`cellsim_sim::frame::pin_id`]), never a cell's. The lattice is orthorhombic: its edges are the walls or periods of bounded
//! axes and the extent of the colony plus one length unit on open axes; `pbc` marks the periodic
//! axes and `Origin` (read by OVITO) the lower corner. Under Lees–Edwards shear the first lattice
//! vector is `(L_x, offset, 0)`, the image one period up in x being shifted by the offset along
//! y (`Lattice="Lx offset 0 0 Ly 0 0 0 Lz"`; the positions are those of the orthorhombic box,
//! images of the same points).

use std::io::{self, Write};

use cellsim_mesh::geometry::centre_of_mass;
use cellsim_mesh::{CellMesh, NODES};

use cellsim_sim::frame::Frame;

/// What the particles of an XYZ file are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XyzContent {
    /// One particle per cell, at its centre of mass.
    Centres,
    /// One particle per node.
    Nodes,
}

fn lattice_keys(frame: &Frame<'_>) -> String {
    let b = frame.report_box();
    let l: Vec<f64> = (0..3).map(|a| b.hi[a] - b.lo[a]).collect();
    let t = |p: bool| if p { "T" } else { "F" };
    format!(
        "Lattice=\"{} {} 0 0 {} 0 0 0 {}\" Origin=\"{} {} {}\" pbc=\"{} {} {}\" Time={} Step={}",
        l[0],
        b.shear_offset.unwrap_or(0.0),
        l[1],
        l[2],
        b.lo[0],
        b.lo[1],
        b.lo[2],
        t(b.periodic[0]),
        t(b.periodic[1]),
        t(b.periodic[2]),
        frame.time,
        frame.step
    )
}

/// Appends one frame. `mesh` gives the faces for the cell volumes and the rest shape for pins'
/// nodes.
pub fn write_xyz_frame(
    out: &mut impl Write,
    frame: &Frame<'_>,
    mesh: &CellMesh,
    content: XyzContent,
) -> io::Result<()> {
    let cells = frame.cells();
    let pins = frame.pins.len();
    let vel = |c: usize| -> [f64; 3] {
        match &frame.velocity {
            Some([vx, vy, vz]) => {
                let r = c * NODES..(c + 1) * NODES;
                centre_of_mass(&vx[r.clone()], &vy[r.clone()], &vz[r])
            }
            None => [0.0; 3],
        }
    };
    // The cell type (an index into the run's types; -1 for pins), where the run has types.
    let type_property = if frame.types.is_some() {
        ":type:I:1"
    } else {
        ""
    };
    let kind = |c: Option<usize>| match (&frame.types, c) {
        (Some(t), Some(c)) => format!(" {}", t[c]),
        (Some(_), None) => " -1".to_string(),
        (None, _) => String::new(),
    };
    match content {
        XyzContent::Centres => {
            writeln!(out, "{}", cells + pins)?;
            writeln!(
                out,
                "{} Properties=species:S:1:pos:R:3:id:I:1:parent:I:1:kind:I:1:volume:R:1:pressure:R:1:velo:R:3{type_property}",
                lattice_keys(frame)
            )?;
            let centres = frame.centres();
            let volumes = frame.volumes(mesh.topology());
            for c in 0..cells {
                let [x, y, z] = centres[c];
                let [vx, vy, vz] = vel(c);
                let p = frame.pressures.as_ref().map_or(f64::NAN, |p| p[c]);
                writeln!(
                    out,
                    "C {x} {y} {z} {} {} 0 {} {p} {vx} {vy} {vz}{}",
                    frame.ids[c],
                    frame.parent_signed(c),
                    volumes[c],
                    kind(Some(c))
                )?;
            }
            let pin_volume = {
                let (x, y, z) = mesh.rest().coordinates();
                cellsim_mesh::geometry::shape(mesh.topology(), &x, &y, &z).volume
            };
            for (k, [x, y, z]) in frame.pins.iter().enumerate() {
                let id = cellsim_sim::frame::pin_id(k);
                writeln!(
                    out,
                    "X {x} {y} {z} {id} -1 1 {pin_volume} 0 0 0 0{}",
                    kind(None)
                )?;
            }
        }
        XyzContent::Nodes => {
            writeln!(out, "{}", (cells + pins) * NODES)?;
            writeln!(
                out,
                "{} Properties=species:S:1:pos:R:3:cell:I:1:node:I:1:kind:I:1:velo:R:3{type_property}",
                lattice_keys(frame)
            )?;
            for c in 0..cells {
                let id = frame.ids[c];
                let t = kind(Some(c));
                for i in 0..NODES {
                    let k = c * NODES + i;
                    let v = match &frame.velocity {
                        Some([vx, vy, vz]) => [vx[k], vy[k], vz[k]],
                        None => [0.0; 3],
                    };
                    writeln!(
                        out,
                        "C {} {} {} {id} {i} 0 {} {} {}{t}",
                        frame.x[k], frame.y[k], frame.z[k], v[0], v[1], v[2]
                    )?;
                }
            }
            let (rx, ry, rz) = mesh.rest().coordinates();
            let rc = centre_of_mass(&rx, &ry, &rz);
            let t = kind(None);
            for (k, p) in frame.pins.iter().enumerate() {
                let id = cellsim_sim::frame::pin_id(k);
                for i in 0..NODES {
                    writeln!(
                        out,
                        "X {} {} {} {id} {i} 1 0 0 0{t}",
                        p[0] + rx[i] - rc[0],
                        p[1] + ry[i] - rc[1],
                        p[2] + rz[i] - rc[2]
                    )?;
                }
            }
        }
    }
    Ok(())
}

/// A column of an extended XYZ frame, by the type its `Properties` entry gives (`R`, `I`, `S`
/// or `L`), row-major for columns of several components.
#[derive(Clone, Debug, PartialEq)]
pub enum XyzColumn {
    /// Real numbers (`R`).
    Real(Vec<f64>),
    /// Integers (`I`).
    Int(Vec<i64>),
    /// Strings (`S`).
    Str(Vec<String>),
    /// Logicals (`L`: `T`/`F`, `True`/`False`).
    Bool(Vec<bool>),
}

/// One frame of an extended XYZ file: its comment line's `key=value` pairs and its columns.
#[derive(Clone, Debug, PartialEq)]
pub struct XyzFrame {
    /// Number of particles.
    pub count: usize,
    /// The comment line's keys and values (quotes removed), `Properties` included.
    pub info: Vec<(String, String)>,
    /// The columns in the order of `Properties`: name, components per particle, values.
    pub columns: Vec<(String, usize, XyzColumn)>,
}

impl XyzFrame {
    /// The value of a comment-line key.
    pub fn info(&self, key: &str) -> Option<&str> {
        self.info
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(key))
            .map(|(_, v)| v.as_str())
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<(usize, &XyzColumn)> {
        self.columns
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, k, c)| (*k, c))
    }
}

/// An extended XYZ file that cannot be read: where, and what would be valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{source_name}:{line}: {message}")]
pub struct XyzError {
    /// The file's name.
    pub source_name: String,
    /// The 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Splits a comment line into `key=value` pairs; values may be quoted with `"`.
fn comment_pairs(line: &str) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    let mut rest = line.trim();
    while !rest.is_empty() {
        let Some(eq) = rest.find('=') else {
            // A bare word: a flag, as ASE writes some.
            let (word, tail) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
            out.push((word.to_string(), "T".to_string()));
            rest = tail.trim_start();
            continue;
        };
        let key = rest[..eq].trim();
        if key.is_empty() || key.contains(char::is_whitespace) {
            return Err(format!("`{}` is not a key=value pair", &rest[..eq]));
        }
        let after = &rest[eq + 1..];
        let (value, tail) = if let Some(quoted) = after.strip_prefix('"') {
            let end = quoted
                .find('"')
                .ok_or_else(|| format!("the value of `{key}` has no closing quote"))?;
            (&quoted[..end], &quoted[end + 1..])
        } else {
            after.split_once(char::is_whitespace).unwrap_or((after, ""))
        };
        out.push((key.to_string(), value.to_string()));
        rest = tail.trim_start();
    }
    Ok(out)
}

/// Parses `Properties=name:type:count:...`.
fn properties(spec: &str) -> Result<Vec<(String, char, usize)>, String> {
    let parts: Vec<&str> = spec.split(':').collect();
    if !parts.len().is_multiple_of(3) || parts.is_empty() {
        return Err(format!(
            "Properties=\"{spec}\" is not a list of name:type:count triples"
        ));
    }
    parts
        .chunks(3)
        .map(|t| {
            let kind = match t[1] {
                "R" | "I" | "S" | "L" => t[1].chars().next().unwrap_or('R'),
                other => {
                    return Err(format!(
                        "property `{}` has the type `{other}`; valid types are R, I, S and L",
                        t[0]
                    ));
                }
            };
            let n: usize = t[2]
                .parse()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| format!("property `{}` has the count `{}`", t[0], t[2]))?;
            Ok((t[0].to_string(), kind, n))
        })
        .collect()
}

/// Reads every frame of an extended XYZ text (cellsim's, ASE's, OVITO's); `source_name`
/// names it in errors. Without `Properties` a frame has the classic columns
/// `species:S:1:pos:R:3`.
pub fn read_xyz(text: &str, source_name: &str) -> Result<Vec<XyzFrame>, XyzError> {
    let err = |line: usize, message: String| XyzError {
        source_name: source_name.to_string(),
        line,
        message,
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut frames = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim().is_empty() {
            i += 1;
            continue;
        }
        let count: usize = lines[i].trim().parse().map_err(|_| {
            err(
                i + 1,
                format!(
                    "`{}` is not a particle count (each frame starts with one)",
                    lines[i].trim()
                ),
            )
        })?;
        let Some(comment) = lines.get(i + 1) else {
            return Err(err(i + 2, "the frame ends before its comment line".into()));
        };
        let info = comment_pairs(comment).map_err(|m| err(i + 2, m))?;
        let spec = info
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case("Properties"))
            .map_or("species:S:1:pos:R:3", |(_, v)| v.as_str());
        let props = properties(spec).map_err(|m| err(i + 2, m))?;
        let width: usize = props.iter().map(|p| p.2).sum();
        let mut columns: Vec<(String, usize, XyzColumn)> = props
            .iter()
            .map(|(name, kind, n)| {
                let cap = count.min(lines.len()) * n;
                let col = match kind {
                    'R' => XyzColumn::Real(Vec::with_capacity(cap)),
                    'I' => XyzColumn::Int(Vec::with_capacity(cap)),
                    'L' => XyzColumn::Bool(Vec::with_capacity(cap)),
                    _ => XyzColumn::Str(Vec::with_capacity(cap)),
                };
                (name.clone(), *n, col)
            })
            .collect();
        for p in 0..count {
            let ln = i + 2 + p;
            let Some(line) = lines.get(ln) else {
                return Err(err(
                    ln + 1,
                    format!("the frame ends after {p} of its {count} particles"),
                ));
            };
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.len() != width {
                return Err(err(
                    ln + 1,
                    format!(
                        "{} fields; Properties=\"{spec}\" gives {width}",
                        fields.len()
                    ),
                ));
            }
            let mut f = fields.iter();
            for (name, n, col) in &mut columns {
                for _ in 0..*n {
                    let v = f.next().copied().unwrap_or_default();
                    let bad = |what: &str| err(ln + 1, format!("`{v}` in `{name}` is not {what}"));
                    match col {
                        XyzColumn::Real(c) => c.push(v.parse().map_err(|_| bad("a number"))?),
                        XyzColumn::Int(c) => c.push(v.parse().map_err(|_| bad("an integer"))?),
                        XyzColumn::Str(c) => c.push(v.to_string()),
                        XyzColumn::Bool(c) => c.push(match v {
                            "T" | "True" | "true" | "1" => true,
                            "F" | "False" | "false" | "0" => false,
                            _ => return Err(bad("T or F")),
                        }),
                    }
                }
            }
        }
        frames.push(XyzFrame {
            count,
            info,
            columns,
        });
        i += 2 + count;
    }
    Ok(frames)
}
