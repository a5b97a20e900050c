//! VTK XML PolyData (`.vtp`) frames and the `.pvd` collection that makes them a time series in
//! ParaView.
//!
//! Every cell is drawn as its 92 faces (12 pentagons and 80 hexagons, counter-clockwise seen from
//! outside, so normals point out); pinned cells follow the mobile cells, drawn with the mesh's
//! rest shape. The arrays:
//!
//! * points: node positions (Float32), one point per node, cell after cell, then the pins' nodes;
//! * point data `velocity` and `force` (Float32, 3 components; zero on pins and where unknown);
//! * cell (polygon) data, repeated on each of a cell's 92 polygons: `id` (Int64, stable cell id;
//!   `-1 - k` for pin `k`, never a cell's, [`cellsim_sim::frame::pin_id`]), `parent` (Int64, -1 for none), `volume` (Float32), `pressure`
//!   (Float32, NaN where unknown, 0 on pins), `kind` (UInt8: 0 cell, 1 pin);
//! * field data `TimeValue` (Float64) and `Step` (Int64), and under Lees–Edwards shear
//!   `ShearOffset` (Float64): the y shift of the box's image one period up in x (`γ̇ L_x t`
//!   modulo `L_y`), with which the periodic images are drawn.
//!
//! Data is binary, appended after the XML with UInt64 headers (VTK's `header_type="UInt64"`),
//! little-endian, connectivity and offsets Int32, each array zlib-compressed by default
//! (`compressor="vtkZLibDataCompressor"`, [`VtpOptions::compress`]): a 10,000-cell frame of a
//! running colony is about 54 MB with velocities and forces (110 MB uncompressed; less without
//! point data, [`VtpOptions::point_data`]), against several hundred MB as ASCII.

use std::io::{self, Write};

use cellsim_mesh::geometry::centre_of_mass;
use cellsim_mesh::{CellMesh, NODES, Vec3};

use cellsim_sim::frame::Frame;

/// What a `.vtp` frame contains besides the surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VtpOptions {
    /// Write the `velocity` and `force` point data.
    pub point_data: bool,
    /// Compress every appended array with zlib (VTK's `vtkZLibDataCompressor`, one block per
    /// array), which roughly halves a frame.
    pub compress: bool,
}

impl Default for VtpOptions {
    fn default() -> Self {
        VtpOptions {
            point_data: true,
            compress: true,
        }
    }
}

/// The bytes of one appended array as stored: `[u64 length] data` uncompressed, or the zlib
/// header `[u64 blocks = 1, u64 block size, u64 last block size, u64 compressed size]` followed
/// by the compressed block.
fn encode(bytes: &[u8], compress: bool) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len() / 2 + 32);
    if !compress {
        out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        out.extend_from_slice(bytes);
        return out;
    }
    if bytes.is_empty() {
        for v in [0u64, 0, 0] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        return out;
    }
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::new(6));
    z.write_all(bytes).expect("writing to memory");
    let packed = z.finish().expect("writing to memory");
    for v in [
        1u64,
        bytes.len() as u64,
        bytes.len() as u64,
        packed.len() as u64,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&packed);
    out
}

/// One appended array: its XML description and its bytes.
struct Array {
    xml_head: String,
    bytes: Vec<u8>,
}

fn f32_array(name: Option<&str>, components: usize, values: impl Iterator<Item = f64>) -> Array {
    let bytes: Vec<u8> = values.flat_map(|v| (v as f32).to_le_bytes()).collect();
    let name = name.map_or(String::new(), |n| format!(" Name=\"{n}\""));
    Array {
        xml_head: format!(
            "<DataArray type=\"Float32\"{name} NumberOfComponents=\"{components}\" format=\"appended\""
        ),
        bytes,
    }
}

fn f32_scalars(name: &str, values: impl Iterator<Item = f64>) -> Array {
    Array {
        xml_head: format!("<DataArray type=\"Float32\" Name=\"{name}\" format=\"appended\""),
        bytes: values.flat_map(|v| (v as f32).to_le_bytes()).collect(),
    }
}

fn f64_array(name: &str, values: impl Iterator<Item = f64>) -> Array {
    Array {
        xml_head: format!("<DataArray type=\"Float64\" Name=\"{name}\" format=\"appended\""),
        bytes: values.flat_map(f64::to_le_bytes).collect(),
    }
}

fn i64_array(name: &str, values: impl Iterator<Item = i64>) -> Array {
    Array {
        xml_head: format!("<DataArray type=\"Int64\" Name=\"{name}\" format=\"appended\""),
        bytes: values.flat_map(i64::to_le_bytes).collect(),
    }
}

/// Writes one frame as VTK XML PolyData with appended raw binary data.
///
/// `mesh` gives the faces (and the rest shape drawn for pins); the frame's node numbering must be
/// the mesh's.
pub fn write_vtp(
    out: &mut impl Write,
    frame: &Frame<'_>,
    mesh: &CellMesh,
    options: &VtpOptions,
) -> io::Result<()> {
    let faces = mesh.topology().faces();
    let cells = frame.cells();
    let pins = frame.pins.len();
    let objects = cells + pins;
    let points = objects * NODES;
    let polys = objects * faces.len();
    if objects * 540 > i32::MAX as usize {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{objects} cells are too many for one .vtp frame (32-bit connectivity)"),
        ));
    }

    let rest = mesh.rest().positions();
    let (rx, ry, rz): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        rest.iter().map(|p| p[0]).collect(),
        rest.iter().map(|p| p[1]).collect(),
        rest.iter().map(|p| p[2]).collect(),
    );
    let rc = centre_of_mass(&rx, &ry, &rz);
    let pin_node = |p: &Vec3, i: usize, a: usize| p[a] + rest[i][a] - rc[a];

    let coords = (0..points).flat_map(|k| {
        let (x, y, z) = if k < cells * NODES {
            (frame.x[k], frame.y[k], frame.z[k])
        } else {
            let j = k - cells * NODES;
            let p = &frame.pins[j / NODES];
            let i = j % NODES;
            (pin_node(p, i, 0), pin_node(p, i, 1), pin_node(p, i, 2))
        };
        [x, y, z]
    });
    let points_array = f32_array(None, 3, coords);

    let vec_data = |name: &str, v: &Option<[std::borrow::Cow<'_, [f64]>; 3]>| {
        f32_array(
            Some(name),
            3,
            (0..points).flat_map(move |k| match v {
                Some([a, b, c]) if k < cells * NODES => [a[k], b[k], c[k]],
                _ => [0.0; 3],
            }),
        )
    };
    let mut point_data = Vec::new();
    if options.point_data {
        point_data.push(vec_data("velocity", &frame.velocity));
        point_data.push(vec_data("force", &frame.force));
    }

    let nf = faces.len();
    let volumes = frame.volumes(mesh.topology());
    let pin_volume = cellsim_mesh::geometry::shape(mesh.topology(), &rx, &ry, &rz).volume;
    let per_poly = |o: usize| o / nf;
    let mut cell_data = vec![
        i64_array(
            "id",
            (0..polys).map(|k| {
                let o = per_poly(k);
                if o < cells {
                    frame.ids[o] as i64
                } else {
                    cellsim_sim::frame::pin_id(o - cells)
                }
            }),
        ),
        i64_array(
            "parent",
            (0..polys).map(|k| {
                let o = per_poly(k);
                if o < cells {
                    frame.parent_signed(o)
                } else {
                    -1
                }
            }),
        ),
        f32_scalars(
            "volume",
            (0..polys).map(|k| {
                let o = per_poly(k);
                if o < cells { volumes[o] } else { pin_volume }
            }),
        ),
        f32_scalars(
            "pressure",
            (0..polys).map(|k| {
                let o = per_poly(k);
                match &frame.pressures {
                    _ if o >= cells => 0.0,
                    Some(p) => p[o],
                    None => f64::NAN,
                }
            }),
        ),
        Array {
            xml_head: "<DataArray type=\"UInt8\" Name=\"kind\" format=\"appended\"".into(),
            bytes: (0..polys).map(|k| u8::from(per_poly(k) >= cells)).collect(),
        },
    ];
    // The cell type (an index into the run's types; -1 for pins), where the run has types.
    if let Some(types) = &frame.types {
        cell_data.push(i64_array(
            "type",
            (0..polys).map(|k| {
                let o = per_poly(k);
                if o < cells { i64::from(types[o]) } else { -1 }
            }),
        ));
    }

    let mut connectivity = Vec::with_capacity(objects * 540 * 4);
    let mut offsets = Vec::with_capacity(polys * 4);
    let mut end: u64 = 0;
    for o in 0..objects {
        let base = (o * NODES) as u64;
        for f in faces {
            for &v in f.vertices() {
                connectivity.extend_from_slice(&((base + u64::from(v)) as i32).to_le_bytes());
            }
            end += f.vertices().len() as u64;
            offsets.extend_from_slice(&(end as i32).to_le_bytes());
        }
    }
    let conn = Array {
        xml_head: "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"appended\"".into(),
        bytes: connectivity,
    };
    let offs = Array {
        xml_head: "<DataArray type=\"Int32\" Name=\"offsets\" format=\"appended\"".into(),
        bytes: offsets,
    };

    // The stored (possibly compressed) bytes of every array, in the appended order.
    let time = f64_array("TimeValue", std::iter::once(frame.time));
    let step = i64_array("Step", std::iter::once(frame.step as i64));
    let shear = frame
        .bounds
        .and_then(|b| b.shear_offset)
        .map(|o| f64_array("ShearOffset", std::iter::once(o)));
    let stored: Vec<Vec<u8>> = [&time, &step]
        .into_iter()
        .chain(shear.iter())
        .chain(point_data.iter().filter(|_| options.point_data))
        .chain(cell_data.iter())
        .chain([&points_array, &conn, &offs])
        .map(|a| encode(&a.bytes, options.compress))
        .collect();
    let mut sizes = stored.iter().map(|b| b.len() as u64);
    // XML with offsets into the appended block, in the same order.
    let mut offset: u64 = 0;
    let mut tag = |a: &Array| {
        let s = format!("{} offset=\"{offset}\"/>\n", a.xml_head);
        offset += sizes.next().expect("one stored entry per array");
        s
    };
    let mut xml = String::new();
    xml.push_str("<?xml version=\"1.0\"?>\n");
    xml.push_str(&format!(
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"{}>\n",
        if options.compress {
            " compressor=\"vtkZLibDataCompressor\""
        } else {
            ""
        }
    ));
    xml.push_str("<PolyData>\n");
    let one = |s: String| {
        s.replace(
            "format=\"appended\"",
            "NumberOfTuples=\"1\" format=\"appended\"",
        )
    };
    xml.push_str("<FieldData>\n");
    for a in [&time, &step].into_iter().chain(shear.iter()) {
        xml.push_str(&one(tag(a)));
    }
    xml.push_str("</FieldData>\n");
    xml.push_str(&format!(
        "<Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{polys}\">\n"
    ));
    if options.point_data {
        xml.push_str("<PointData Vectors=\"velocity\">\n");
        for a in &point_data {
            xml.push_str(&tag(a));
        }
        xml.push_str("</PointData>\n");
    }
    xml.push_str("<CellData Scalars=\"id\">\n");
    for a in &cell_data {
        xml.push_str(&tag(a));
    }
    xml.push_str("</CellData>\n<Points>\n");
    xml.push_str(&tag(&points_array));
    xml.push_str("</Points>\n<Polys>\n");
    xml.push_str(&tag(&conn));
    xml.push_str(&tag(&offs));
    xml.push_str("</Polys>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_");
    out.write_all(xml.as_bytes())?;

    for b in &stored {
        out.write_all(b)?;
    }
    out.write_all(b"\n</AppendedData>\n</VTKFile>\n")?;
    Ok(())
}

/// One entry of a `.pvd` collection.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdEntry {
    /// Simulation time of the frame.
    pub time: f64,
    /// Step of the frame.
    pub step: u64,
    /// Path of the `.vtp` file relative to the `.pvd` file.
    pub file: String,
}

/// The file name of the frame of `step` in a series: `frames/frame_<step, 10 digits>.vtp`.
pub fn frame_file_name(step: u64) -> String {
    format!("frames/frame_{step:010}.vtp")
}

/// Writes a `.pvd` collection listing `entries` in order.
pub fn write_pvd(out: &mut impl Write, entries: &[PvdEntry]) -> io::Result<()> {
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(
        out,
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(out, "<Collection>")?;
    for e in entries {
        writeln!(
            out,
            "<DataSet timestep=\"{:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
            e.time,
            xml_escape(&e.file)
        )?;
    }
    writeln!(out, "</Collection>")?;
    writeln!(out, "</VTKFile>")
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Reads back the entries of a `.pvd` file written by [`write_pvd`] (the step is taken from
/// file names made by [`frame_file_name`], 0 otherwise).
pub fn read_pvd(text: &str) -> Vec<PvdEntry> {
    let attr = |line: &str, key: &str| -> Option<String> {
        let start = line.find(&format!("{key}=\""))? + key.len() + 2;
        let end = line[start..].find('"')? + start;
        Some(
            line[start..end]
                .replace("&quot;", "\"")
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&"),
        )
    };
    text.lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
        .filter_map(|l| {
            let file = attr(l, "file")?;
            let time = attr(l, "timestep")?.parse().ok()?;
            let step = file
                .rsplit('_')
                .next()
                .and_then(|s| s.strip_suffix(".vtp"))
                .and_then(|s| s.parse().ok())
                .unwrap_or(0);
            Some(PvdEntry { time, step, file })
        })
        .collect()
}
