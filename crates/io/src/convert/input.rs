//! The input of a conversion: a CellSim3D binary trajectory or a cellsim checkpoint, told apart
//! by their first bytes, read whole into frames.

use std::borrow::Cow;
use std::path::Path;

use cellsim_sim::frame::Frame;

use super::error::ConvertError;
use crate::cellsim3d_traj::{
    RecordLayout, SLOTS, TrajError, TrajFrame, TrajHeader, TrajReader, fitting_layouts,
};
use crate::checkpoint::{Checkpoint, MAGIC};

/// What the input must be, as the messages name it.
const READS: &str = "a CellSim3D binary trajectory or a cellsim checkpoint (.ckpt)";

/// One frame of the input, owning its arrays.
#[derive(Clone, Debug)]
pub(super) struct InputFrame {
    pub(super) step: u64,
    pub(super) time: f64,
    pub(super) ids: Vec<u64>,
    pub(super) parents: Option<Vec<u64>>,
    pub(super) pos: [Vec<f64>; 3],
    vel: Option<[Vec<f64>; 3]>,
    pressures: Option<Vec<f64>>,
    types: Option<Vec<u8>>,
}

impl InputFrame {
    pub(super) fn view(&self) -> Frame<'_> {
        Frame {
            step: self.step,
            time: self.time,
            ids: Cow::Borrowed(&self.ids),
            parents: self.parents.as_deref().map(Cow::Borrowed),
            x: Cow::Borrowed(&self.pos[0]),
            y: Cow::Borrowed(&self.pos[1]),
            z: Cow::Borrowed(&self.pos[2]),
            velocity: self.vel.as_ref().map(|[a, b, c]| {
                [
                    Cow::Borrowed(&a[..]),
                    Cow::Borrowed(&b[..]),
                    Cow::Borrowed(&c[..]),
                ]
            }),
            force: None,
            pressures: self.pressures.as_deref().map(Cow::Borrowed),
            types: self.types.as_deref().map(Cow::Borrowed),
            pins: Cow::Owned(Vec::new()),
            bounds: None,
        }
    }
}

/// A trajectory as its file holds it: the header and the frames in single precision.
#[derive(Clone, Debug)]
pub(super) struct Trajectory {
    pub(super) header: TrajHeader,
    pub(super) frames: Vec<TrajFrame>,
}

/// The frames of a CellSim3D binary trajectory or of a cellsim checkpoint, read whole.
///
/// A trajectory's frames carry the step, the ids and the node positions (widened from single
/// precision), and the time `step * dt`; a checkpoint gives one frame with the parents, the
/// velocities and the pressures too. A trajectory keeps its file's header and frames as read,
/// so that converting it to a trajectory again gives the same bytes.
#[derive(Clone, Debug)]
pub struct Input {
    pub(super) name: String,
    pub(super) frames: Vec<InputFrame>,
    pub(super) trajectory: Option<Trajectory>,
}

impl Input {
    /// Reads `path`: a cellsim checkpoint when it starts with the checkpoint's magic bytes,
    /// otherwise a CellSim3D binary trajectory, whose frames get the time `step * dt` (the
    /// file stores steps only; `dt` is taken as given). The errors name the file and say what
    /// it looks like instead: empty, a text file (with its first line), a damaged checkpoint,
    /// a trajectory cut short or whose records fit another layout than its header declares.
    pub fn read(path: &Path, dt: f64) -> Result<Input, ConvertError> {
        let bytes = std::fs::read(path)
            .map_err(|e| ConvertError::Input(format!("cannot read {}: {e}", path.display())))?;
        let is_ckpt = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ckpt"));
        Input::from_bytes(&bytes, &path.display().to_string(), is_ckpt, dt)
    }

    /// [`Input::read`] of bytes already read: `name` names them in messages, `named_ckpt`
    /// tells whether the file's name says it is a checkpoint (so that a damaged one is reported
    /// as such, not as a trajectory).
    pub fn from_bytes(
        bytes: &[u8],
        name: &str,
        named_ckpt: bool,
        dt: f64,
    ) -> Result<Input, ConvertError> {
        let invalid = |m: String| ConvertError::Input(m);
        if bytes.is_empty() {
            return Err(invalid(format!("{name} is empty; expected {READS}")));
        }
        if bytes.len() >= 16 && &bytes[..16] == MAGIC {
            let ck = Checkpoint::decode(bytes, name).map_err(|e| invalid(e.to_string()))?;
            let sim = crate::build::simulation_from_checkpoint(&ck)
                .map_err(|e| invalid(format!("{name}: {e}")))?;
            let n = sim.nodes();
            let frame = InputFrame {
                step: sim.step_count(),
                time: sim.time(),
                ids: sim.ids().to_vec(),
                parents: Some(sim.parents().to_vec()),
                pos: [n.x.clone(), n.y.clone(), n.z.clone()],
                vel: Some([n.vx.clone(), n.vy.clone(), n.vz.clone()]),
                pressures: Some(sim.pressures().to_vec()),
                types: (!sim.kinds().is_empty()).then(|| sim.kinds().to_vec()),
            };
            return Ok(Input {
                name: name.to_string(),
                frames: vec![frame],
                trajectory: None,
            });
        }
        if let Some(line) = text_start(bytes) {
            return Err(invalid(format!(
                "{name} is a text file (it starts \"{}\"), not {READS}: convert reads those two \
                 binary formats (an extended XYZ, VTP or CSV file is one of its outputs)",
                line.escape_debug()
            )));
        }
        if named_ckpt {
            return Err(invalid(format!(
                "{name} is not a cellsim checkpoint: it does not start with the checkpoint's \
                 magic bytes {:?} (a checkpoint that was cut short or overwritten, or another \
                 file named .ckpt)",
                String::from_utf8_lossy(MAGIC)
            )));
        }
        let read = || -> Result<(TrajHeader, Vec<TrajFrame>), TrajError> {
            let mut r = TrajReader::new(bytes)?;
            let frames = r.read_all()?;
            Ok((r.header(), frames))
        };
        let (header, raw) =
            read().map_err(|e| invalid(format!("{name}: {e}{}", layout_hint(bytes))))?;
        let frames = raw
            .iter()
            .map(|f| {
                let wide = |v: &[f32]| v.iter().map(|&a| f64::from(a)).collect::<Vec<f64>>();
                InputFrame {
                    step: f.step.max(0) as u64,
                    time: f64::from(f.step) * dt,
                    ids: f.ids.iter().map(|&i| i64::from(i) as u64).collect(),
                    parents: None,
                    pos: [wide(&f.x), wide(&f.y), wide(&f.z)],
                    vel: None,
                    pressures: None,
                    types: f
                        .types
                        .as_ref()
                        .map(|t| t.iter().map(|&k| k.clamp(0, 255) as u8).collect()),
                }
            })
            .collect();
        Ok(Input {
            name: name.to_string(),
            frames,
            trajectory: Some(Trajectory {
                header,
                frames: raw,
            }),
        })
    }

    /// The input as messages name it.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether the input holds no frame (a trajectory of a header only).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Whether the input is a CellSim3D trajectory (not a checkpoint).
    pub fn is_trajectory(&self) -> bool {
        self.trajectory.is_some()
    }

    /// The trajectory's header, for a trajectory.
    pub fn header(&self) -> Option<TrajHeader> {
        self.trajectory.as_ref().map(|t| t.header)
    }

    /// The step of each frame, in file order.
    pub fn steps(&self) -> impl Iterator<Item = u64> + '_ {
        self.frames.iter().map(|f| f.step)
    }

    /// The frames, in file order, as the writers take them.
    pub fn frames(&self) -> impl ExactSizeIterator<Item = Frame<'_>> + '_ {
        self.frames.iter().map(InputFrame::view)
    }
}

/// Why a trajectory that does not read may still be whole: the record layouts its length fits
/// when they differ from the one its header declares (a type flag written wrong, records of
/// another slot count), as the end of the message.
fn layout_hint(bytes: &[u8]) -> String {
    let declared = TrajReader::new(bytes).ok().map(|r| r.header());
    let fits: Vec<String> = fitting_layouts(bytes)
        .into_iter()
        .map(|l| l.to_string())
        .collect();
    match (declared, fits.is_empty()) {
        (Some(h), false) => format!(
            "; the file reads as whole frames with {}, not with the {} its header declares \
             (type flag {})",
            fits.join(" or with "),
            RecordLayout {
                types: h.type_flag != 0,
                slots: SLOTS
            },
            h.type_flag
        ),
        _ => String::new(),
    }
}

/// The first line of `bytes` when they look like text (valid UTF-8 without NUL bytes in the
/// first 4 kB; a binary trajectory's small integers are full of them), for the message that
/// tells a text file from the binary formats a conversion reads.
fn text_start(bytes: &[u8]) -> Option<String> {
    let head = &bytes[..bytes.len().min(4096)];
    if head.contains(&0) {
        return None;
    }
    let text = match std::str::from_utf8(head) {
        Ok(t) => t,
        Err(e) if e.valid_up_to() + 4 > head.len() => {
            std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or("")
        }
        Err(_) => return None,
    };
    let line: String = text.lines().next().unwrap_or("").chars().take(60).collect();
    Some(line)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_told_from_binary_by_its_first_kilobytes() {
        assert_eq!(text_start(b"4\nLattice=\"1 0 0\"\n").as_deref(), Some("4"));
        // A multi-byte character cut by the 4 kB window is still text.
        let mut long = "a".repeat(4095).into_bytes();
        long.extend_from_slice("é".as_bytes());
        assert!(text_start(&long).is_some());
        // A header's small integers hold NUL bytes; invalid UTF-8 is binary too.
        assert_eq!(text_start(&[1, 0, 0, 0]), None);
        assert_eq!(
            text_start(&[0xff, 0xfe, b'a', b'b', b'c', b'd', b'e']),
            None
        );
        // The line shown is cut after 60 characters.
        assert_eq!(text_start("x".repeat(100).as_bytes()).unwrap().len(), 60);
    }

    #[test]
    fn what_is_neither_format_is_named() {
        let err = |b: &[u8], ckpt: bool| {
            Input::from_bytes(b, "f", ckpt, 1e-4)
                .unwrap_err()
                .to_string()
        };
        assert!(err(b"", false).starts_with("f is empty; expected a CellSim3D"));
        assert!(err(b"step,t\n", false).contains("f is a text file (it starts \"step,t\")"));
        assert!(err(&[7, 0, 1, 2, 0xde, 0xad], true).contains("f is not a cellsim checkpoint"));
        assert!(err(&[1, 0, 0, 0, 0, 0], false).contains("f: the trajectory is truncated"));
    }
}
