//! Top-view pictures of a colony (PNG): each cell's outline, the convex hull of its nodes seen
//! from above, filled in its colour (by id, or by type in a colony of several), the pins drawn
//! with their rest shape.

use std::io::Write;
use std::path::{Path, PathBuf};

use cellsim_forces::Nodes;
use cellsim_sim::Simulation;

use crate::output::{AtomicFile, OutputError};

/// A cell outline seen from above, for pictures.
#[derive(Clone, Debug, PartialEq)]
pub struct Outline {
    /// Convex hull of the cell's nodes projected on the x–y plane, counter-clockwise.
    pub hull: Vec<[f64; 2]>,
    /// Colour (RGB).
    pub colour: [u8; 3],
}

/// Convex hull (Andrew's monotone chain) of 2-D points.
pub fn convex_hull(points: &mut [[f64; 2]]) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * points.len());
    for &p in points.iter() {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    let lower = hull.len() + 1;
    for &p in points.iter().rev().skip(1) {
        while hull.len() >= lower && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
    hull
}

/// A colour per cell from its id: a spread of hues, bright enough on a dark background.
pub fn cell_colour(id: u64) -> [u8; 3] {
    let h = ((id.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) as f64 / (1u64 << 24) as f64) * 6.0;
    let (s, v) = (0.55, 0.95);
    let i = h.floor() as u32 % 6;
    let f = h - h.floor();
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    let (r, g, b) = match i {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// The colours of cell types in pictures: type 0 red, then orange-yellow, green, violet,
/// cyan, and again (pins are blue).
pub const TYPE_COLOURS: [[u8; 3]; 5] = [
    [225, 60, 50],
    [245, 190, 40],
    [70, 190, 90],
    [170, 90, 220],
    [60, 200, 210],
];

/// The colour of cell type `kind` ([`TYPE_COLOURS`]).
pub fn type_colour(kind: u8) -> [u8; 3] {
    TYPE_COLOURS[usize::from(kind) % TYPE_COLOURS.len()]
}

/// Outlines of every cell of a simulation, coloured by id, or by type ([`type_colour`]) where
/// the colony has cell types beside the default.
pub fn outlines(sim: &Simulation) -> Vec<Outline> {
    let n = sim.nodes();
    (0..n.cells())
        .map(|c| {
            let mut pts: Vec<[f64; 2]> = Nodes::range(c).map(|i| [n.x[i], n.y[i]]).collect();
            Outline {
                hull: convex_hull(&mut pts),
                colour: if n.kinds.is_empty() {
                    cell_colour(sim.ids()[c])
                } else {
                    type_colour(n.kinds[c])
                },
            }
        })
        .collect()
}

/// Outlines of the cells (red) and of the pins (blue) of a simulation: the pictures of an
/// ensemble's replicates, where the pins show the substrate's disorder.
pub fn outlines_with_pins(sim: &Simulation) -> Vec<Outline> {
    let mut out = Vec::new();
    if let Some(pins) = sim.pins() {
        let mut shape: Vec<[f64; 2]> = pins.shape().iter().map(|o| [o[0], o[1]]).collect();
        let hull = convex_hull(&mut shape);
        for c in pins.centres() {
            out.push(Outline {
                hull: hull.iter().map(|h| [c[0] + h[0], c[1] + h[1]]).collect(),
                colour: [70, 110, 230],
            });
        }
    }
    let typed = !sim.kinds().is_empty();
    out.extend(outlines(sim).into_iter().map(|o| Outline {
        colour: if typed { o.colour } else { type_colour(0) },
        ..o
    }));
    out
}

/// Renders outlines seen from above into an RGB image of at most `max_side` pixels a side,
/// framing all outlines with a margin. Returns `(width, height, pixels)`.
pub fn render_top_view(outlines: &[Outline], max_side: u32) -> (u32, u32, Vec<u8>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for o in outlines {
        for p in &o.hull {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if !lo[0].is_finite() {
        lo = [-1.0, -1.0];
        hi = [1.0, 1.0];
    }
    let margin = 0.05 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1.0);
    for k in 0..2 {
        lo[k] -= margin;
        hi[k] += margin;
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let scale = max_side as f64 / span;
    let w = ((hi[0] - lo[0]) * scale).ceil().max(1.0) as u32;
    let h = ((hi[1] - lo[1]) * scale).ceil().max(1.0) as u32;
    let mut img = vec![0u8; (w * h * 3) as usize];
    for px in img.chunks_mut(3) {
        px.copy_from_slice(&[18, 20, 28]);
    }
    let to_px = |p: [f64; 2]| [(p[0] - lo[0]) * scale, (hi[1] - p[1]) * scale];
    for o in outlines {
        let poly: Vec<[f64; 2]> = o.hull.iter().map(|&p| to_px(p)).collect();
        if poly.len() < 3 {
            continue;
        }
        let ymin = poly
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0) as i64;
        let ymax = poly
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(h as f64 - 1.0) as i64;
        let border = [o.colour[0] / 3, o.colour[1] / 3, o.colour[2] / 3];
        for y in ymin..=ymax {
            let yc = y as f64 + 0.5;
            let mut xs: Vec<f64> = Vec::new();
            for k in 0..poly.len() {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                if (a[1] <= yc && b[1] > yc) || (b[1] <= yc && a[1] > yc) {
                    xs.push(a[0] + (yc - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks(2) {
                if pair.len() < 2 {
                    continue;
                }
                let x0 = pair[0].round().max(0.0) as i64;
                let x1 = (pair[1].round() as i64).min(w as i64 - 1);
                for x in x0..=x1 {
                    let edge = x - x0 < 1 || x1 - x < 1;
                    let c = if edge { border } else { o.colour };
                    let idx = ((y as u32 * w + x as u32) * 3) as usize;
                    img[idx..idx + 3].copy_from_slice(&c);
                }
            }
        }
        // Outline strokes so that neighbouring cells stay distinguishable.
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let steps = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize).max(1);
            for s in 0..=steps {
                let t = s as f64 / steps as f64;
                let x = (a[0] + t * (b[0] - a[0])) as i64;
                let y = (a[1] + t * (b[1] - a[1])) as i64;
                if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    let idx = ((y as u32 * w + x as u32) * 3) as usize;
                    img[idx..idx + 3].copy_from_slice(&border);
                }
            }
        }
    }
    (w, h, img)
}

/// Encodes an RGB image as PNG.
pub fn write_png(
    out: impl Write,
    width: u32,
    height: u32,
    rgb: &[u8],
) -> Result<(), png::EncodingError> {
    let mut enc = png::Encoder::new(out, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header()?;
    w.write_image_data(rgb)?;
    w.finish()
}

/// Writes an RGB image as a PNG file at `path` (atomically); a write error keeps its cause (a
/// full disk stays ENOSPC).
pub fn save_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<PathBuf, OutputError> {
    let mut f = AtomicFile::create(path)?;
    write_png(f.writer(), width, height, rgb).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: match e {
            png::EncodingError::IoError(e) => e,
            other => std::io::Error::other(other),
        },
    })?;
    f.finish()
}

/// Writes the top-view picture of a simulation to `path` (atomically).
pub fn save_top_view(sim: &Simulation, path: &Path, max_side: u32) -> Result<PathBuf, OutputError> {
    let (w, h, img) = render_top_view(&outlines(sim), max_side);
    save_png(path, w, h, &img)
}
