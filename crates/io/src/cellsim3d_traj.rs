//! CellSim3D's binary trajectory, byte for byte.
//!
//! All numbers are little-endian 32-bit (`int32`, `float32`), without padding or record markers.
//!
//! * Header, 3 × int32: the number of cells (written as given at creation and patched with the
//!   final cell count by [`TrajWriter::finish`]), the type flag (0: no per-cell type; non-zero:
//!   every cell record ends with an int32 type), and `maxFrames`. CellSim3D writes
//!   `maxFrames = (steps + 1) / interval` (integer division, [`cellsim3d_max_frames`]), which is
//!   one less than the frames written when the interval divides the steps; its reader stops after
//!   `maxFrames` frames, ours reads to the end of the file.
//! * Frames: int32 step, int32 frame number (1 for the first frame, then 2, 3, ...), int32
//!   number of cells, then per cell int32 id, float32 X\[192\], float32 Y\[192\], float32
//!   Z\[192\] (nodes 0..179, slots 180..191 zero padding) and, when the type flag is set, int32
//!   type. A frame is `12 + nCells * (4 + 3 * 192 * 4 [+ 4])` bytes.
//!
//! cellsim writes each cell's stable id as its id (an error past `i32::MAX`) and node positions
//! rounded to float32; the node numbering is the mesh's, so a trajectory of cellsim is drawn with
//! cellsim's mesh and one of CellSim3D with CellSim3D's mesh files.

use std::io::{self, Read, Seek, SeekFrom, Write};

use cellsim_mesh::NODES;

/// Node slots per cell in the file (180 real nodes and 12 padding slots).
pub const SLOTS: usize = 192;

/// An error reading or writing a trajectory; messages name the byte offset and frame.
#[derive(Debug, thiserror::Error)]
pub enum TrajError {
    /// The file ends inside a header, frame or cell record.
    #[error(
        "the trajectory is truncated: it ends at byte {offset}, inside {what} (frame {frame}); a complete file has whole frames of 12 + nCells * {cell_bytes} bytes"
    )]
    Truncated {
        /// Where the data ends.
        offset: u64,
        /// What was being read.
        what: &'static str,
        /// 1-based index of the frame being read (0 in the header).
        frame: u64,
        /// Bytes per cell record.
        cell_bytes: usize,
    },
    /// A field holds an impossible value.
    #[error("invalid trajectory at byte {offset}: {message}")]
    Invalid {
        /// Offset of the field.
        offset: u64,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// An I/O error of the underlying reader or writer.
    #[error("{0}")]
    Io(#[from] io::Error),
}

/// The header of a trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrajHeader {
    /// The number of cells field (CellSim3D's `maxNCells`: the final cell count once a run ended).
    pub cells: i32,
    /// The type flag: non-zero when each cell record carries an int32 type.
    pub type_flag: i32,
    /// The `maxFrames` field.
    pub max_frames: i32,
}

impl TrajHeader {
    /// Bytes per cell record.
    pub fn cell_bytes(&self) -> usize {
        4 + 3 * SLOTS * 4 + if self.type_flag != 0 { 4 } else { 0 }
    }
}

/// One frame, with 180 nodes per cell (the padding slots are dropped).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrajFrame {
    /// Step number.
    pub step: i32,
    /// Frame number (1-based).
    pub frame: i32,
    /// Cell ids.
    pub ids: Vec<i32>,
    /// Per-cell types, present when the header's type flag is set.
    pub types: Option<Vec<i32>>,
    /// Node x coordinates, 180 per cell.
    pub x: Vec<f32>,
    /// Node y coordinates.
    pub y: Vec<f32>,
    /// Node z coordinates.
    pub z: Vec<f32>,
}

impl TrajFrame {
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.ids.len()
    }
}

/// CellSim3D's `maxFrames` for a run of `steps` steps written every `interval` steps.
pub fn cellsim3d_max_frames(steps: u64, interval: u64) -> i32 {
    ((steps + 1) / interval.max(1)).min(i32::MAX as u64) as i32
}

/// Writes a trajectory frame by frame; [`TrajWriter::finish`] patches the cell count.
#[derive(Debug)]
pub struct TrajWriter<W: Write + Seek> {
    out: W,
    header: TrajHeader,
    start: u64,
    frames: i32,
    last_cells: i32,
}

fn to_i32(v: u64, what: &str) -> Result<i32, TrajError> {
    i32::try_from(v).map_err(|_| TrajError::Invalid {
        offset: 0,
        message: format!("{what} {v} does not fit the format's int32"),
    })
}

impl<W: Write + Seek> TrajWriter<W> {
    /// Writes the header at the current position. `header.type_flag` must be 0 (cellsim has one
    /// cell type) unless types are given to every [`TrajWriter::write_frame`].
    pub fn new(mut out: W, header: TrajHeader) -> Result<TrajWriter<W>, TrajError> {
        let start = out.stream_position()?;
        for v in [header.cells, header.type_flag, header.max_frames] {
            out.write_all(&v.to_le_bytes())?;
        }
        Ok(TrajWriter {
            out,
            header,
            start,
            frames: 0,
            last_cells: 0,
        })
    }

    /// Continues a trajectory whose header and `frames` frames are already in `out`, positioned
    /// at its end (after a resume).
    pub fn resume(out: W, start: u64, header: TrajHeader, frames: i32) -> TrajWriter<W> {
        TrajWriter {
            out,
            header,
            start,
            frames,
            last_cells: header.cells,
        }
    }

    /// Frames written so far.
    pub fn frames(&self) -> i32 {
        self.frames
    }

    /// The underlying writer.
    pub fn get_mut(&mut self) -> &mut W {
        &mut self.out
    }

    /// Appends a frame of `ids.len()` cells with 180 nodes each (structure of arrays), numbered
    /// one after the previous frame.
    pub fn write_frame(
        &mut self,
        step: u64,
        ids: &[u64],
        types: Option<&[i32]>,
        x: &[f64],
        y: &[f64],
        z: &[f64],
    ) -> Result<(), TrajError> {
        let n = ids.len();
        if x.len() != n * NODES || y.len() != n * NODES || z.len() != n * NODES {
            return Err(TrajError::Invalid {
                offset: 0,
                message: format!("{n} cells need {} node coordinates", n * NODES),
            });
        }
        let f32s = |v: &[f64]| v.iter().map(|&a| a as f32).collect::<Vec<f32>>();
        let frame = TrajFrame {
            step: to_i32(step, "step")?,
            frame: self.frames + 1,
            ids: ids
                .iter()
                .map(|&i| to_i32(i, "cell id"))
                .collect::<Result<_, _>>()?,
            types: types.map(<[i32]>::to_vec),
            x: f32s(x),
            y: f32s(y),
            z: f32s(z),
        };
        self.write_frame_raw(&frame)
    }

    /// Appends a frame exactly as given (its own step, frame number and ids).
    pub fn write_frame_raw(&mut self, f: &TrajFrame) -> Result<(), TrajError> {
        let n = f.ids.len();
        if f.x.len() != n * NODES || f.y.len() != n * NODES || f.z.len() != n * NODES {
            return Err(TrajError::Invalid {
                offset: 0,
                message: format!("{n} cells need {} node coordinates", n * NODES),
            });
        }
        if (self.header.type_flag != 0) != f.types.is_some()
            || f.types.as_ref().is_some_and(|t| t.len() != n)
        {
            return Err(TrajError::Invalid {
                offset: 0,
                message: "one type per cell must be given exactly when the type flag is set".into(),
            });
        }
        let mut buf = Vec::with_capacity(12 + n * self.header.cell_bytes());
        buf.extend_from_slice(&f.step.to_le_bytes());
        buf.extend_from_slice(&f.frame.to_le_bytes());
        buf.extend_from_slice(&to_i32(n as u64, "cell count")?.to_le_bytes());
        for c in 0..n {
            buf.extend_from_slice(&f.ids[c].to_le_bytes());
            for coord in [&f.x, &f.y, &f.z] {
                for &v in &coord[c * NODES..(c + 1) * NODES] {
                    buf.extend_from_slice(&v.to_le_bytes());
                }
                buf.extend_from_slice(&[0u8; (SLOTS - NODES) * 4]);
            }
            if let Some(t) = &f.types {
                buf.extend_from_slice(&t[c].to_le_bytes());
            }
        }
        self.out.write_all(&buf)?;
        self.frames += 1;
        self.last_cells = n as i32;
        Ok(())
    }

    /// Patches the header's cell count with the last frame's, flushes, and returns the writer.
    pub fn finish(mut self) -> Result<W, TrajError> {
        let end = self.out.stream_position()?;
        self.out.seek(SeekFrom::Start(self.start))?;
        self.out.write_all(&self.last_cells.to_le_bytes())?;
        self.out.seek(SeekFrom::Start(end))?;
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Reads a trajectory frame by frame, checking every field.
#[derive(Debug)]
pub struct TrajReader<R: Read> {
    input: R,
    header: TrajHeader,
    offset: u64,
    frames: u64,
}

/// Reads up to `buf.len()` bytes, stopping early only at the end of the input; returns the count.
fn read_full(input: &mut impl Read, buf: &mut [u8]) -> io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match input.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

impl<R: Read> TrajReader<R> {
    /// Reads and checks the header.
    pub fn new(mut input: R) -> Result<TrajReader<R>, TrajError> {
        let mut b = [0u8; 12];
        let got = read_full(&mut input, &mut b)?;
        let int =
            |k: usize| i32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]]);
        let header = TrajHeader {
            cells: int(0),
            type_flag: int(1),
            max_frames: int(2),
        };
        if got < 12 {
            return Err(TrajError::Truncated {
                offset: got as u64,
                what: "the 12-byte header",
                frame: 0,
                cell_bytes: header.cell_bytes(),
            });
        }
        if header.cells < 0 || header.max_frames < 0 {
            return Err(TrajError::Invalid {
                offset: 0,
                message: format!(
                    "the header's cell count {} and frame count {} must not be negative (is this a CellSim3D binary trajectory?)",
                    header.cells, header.max_frames
                ),
            });
        }
        Ok(TrajReader {
            input,
            header,
            offset: 12,
            frames: 0,
        })
    }

    /// The header.
    pub fn header(&self) -> TrajHeader {
        self.header
    }

    /// Frames read so far.
    pub fn frames_read(&self) -> u64 {
        self.frames
    }

    /// The next frame, `None` at the end of the file.
    pub fn next_frame(&mut self) -> Result<Option<TrajFrame>, TrajError> {
        let frame_no = self.frames + 1;
        let cell_bytes = self.header.cell_bytes();
        let mut b = [0u8; 12];
        let got = read_full(&mut self.input, &mut b)?;
        if got == 0 {
            return Ok(None);
        }
        if got < 12 {
            return Err(TrajError::Truncated {
                offset: self.offset + got as u64,
                what: "a frame header",
                frame: frame_no,
                cell_bytes,
            });
        }
        let int =
            |k: usize| i32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]]);
        let (step, frame, n) = (int(0), int(1), int(2));
        if n < 0 {
            let hint = if frame_no > 1 {
                format!(
                    " (step {step}, frame number {frame}): the frame before it did not end where \
                     the header's layout says, which is what a wrong type flag ({}: cell records \
                     of {cell_bytes} bytes) or another node-slot count than {SLOTS} gives; \
                     otherwise the file is corrupt",
                    self.header.type_flag
                )
            } else {
                format!(
                    " (step {step}, frame number {frame}): is this a CellSim3D binary trajectory?"
                )
            };
            return Err(TrajError::Invalid {
                offset: self.offset + 8,
                message: format!("frame {frame_no} has a negative cell count {n}{hint}"),
            });
        }
        self.offset += 12;
        let mut out = TrajFrame {
            step,
            frame,
            types: (self.header.type_flag != 0).then(Vec::new),
            ..TrajFrame::default()
        };
        let mut rec = vec![0u8; cell_bytes];
        for c in 0..n as usize {
            let got = read_full(&mut self.input, &mut rec)?;
            if got < cell_bytes {
                return Err(TrajError::Truncated {
                    offset: self.offset + got as u64,
                    what: if c == 0 {
                        "the first cell record"
                    } else {
                        "a cell record"
                    },
                    frame: frame_no,
                    cell_bytes,
                });
            }
            self.offset += cell_bytes as u64;
            let f = |k: usize| f32::from_le_bytes([rec[k], rec[k + 1], rec[k + 2], rec[k + 3]]);
            out.ids
                .push(i32::from_le_bytes([rec[0], rec[1], rec[2], rec[3]]));
            for (a, coord) in [&mut out.x, &mut out.y, &mut out.z].into_iter().enumerate() {
                let base = 4 + a * SLOTS * 4;
                coord.extend((0..NODES).map(|i| f(base + 4 * i)));
            }
            if let Some(t) = out.types.as_mut() {
                let k = 4 + 3 * SLOTS * 4;
                t.push(i32::from_le_bytes([
                    rec[k],
                    rec[k + 1],
                    rec[k + 2],
                    rec[k + 3],
                ]));
            }
        }
        self.frames += 1;
        Ok(Some(out))
    }

    /// Reads every remaining frame.
    pub fn read_all(&mut self) -> Result<Vec<TrajFrame>, TrajError> {
        let mut v = Vec::new();
        while let Some(f) = self.next_frame()? {
            v.push(f);
        }
        Ok(v)
    }
}

/// A layout of a trajectory's cell records: whether each ends with a type, and the node slots
/// per coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordLayout {
    /// Each cell record ends with an int32 type (the header's type flag set).
    pub types: bool,
    /// Node slots per coordinate ([`SLOTS`] in CellSim3D's files).
    pub slots: usize,
}

impl RecordLayout {
    /// Bytes per cell record.
    pub fn cell_bytes(self) -> usize {
        4 + 3 * self.slots * 4 + if self.types { 4 } else { 0 }
    }
}

impl std::fmt::Display for RecordLayout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cell records of {} bytes ({} node slots per coordinate, {})",
            self.cell_bytes(),
            self.slots,
            if self.types {
                "a type per cell: type flag 1"
            } else {
                "no type: type flag 0"
            }
        )
    }
}

/// The record layouts (with or without types, 192 or 180 node slots) under which `bytes` read as
/// whole frames numbered 1, 2, 3, ... to the end of the file: what a file that does not read
/// with its header's layout would have been written with.
pub fn fitting_layouts(bytes: &[u8]) -> Vec<RecordLayout> {
    let int = |at: usize| -> Option<i64> {
        bytes
            .get(at..at + 4)
            .map(|b| i64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])))
    };
    let fits = |layout: RecordLayout| {
        let mut at = 12usize;
        let mut k = 0i64;
        while at < bytes.len() {
            k += 1;
            let (Some(frame), Some(n)) = (int(at + 4), int(at + 8)) else {
                return false;
            };
            if frame != k || n < 0 {
                return false;
            }
            let Some(next) = (n as usize)
                .checked_mul(layout.cell_bytes())
                .and_then(|b| b.checked_add(at + 12))
            else {
                return false;
            };
            at = next;
        }
        k > 0 && at == bytes.len()
    };
    [SLOTS, NODES]
        .into_iter()
        .flat_map(|slots| [false, true].map(|types| RecordLayout { types, slots }))
        .filter(|&l| bytes.len() >= 12 && fits(l))
        .collect()
}

/// Writes a whole trajectory (header and frames) to a byte vector, every field as given except
/// the header's cell count, which becomes the last frame's (as [`TrajWriter::finish`] does).
pub fn to_bytes(header: TrajHeader, frames: &[TrajFrame]) -> Result<Vec<u8>, TrajError> {
    let mut w = TrajWriter::new(io::Cursor::new(Vec::new()), header)?;
    for f in frames {
        w.write_frame_raw(f)?;
    }
    Ok(w.finish()?.into_inner())
}
