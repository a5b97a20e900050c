//! What is suspicious in a trajectory that reads: coordinates that are not finite or absurdly
//! large, frames numbered out of sequence, a cell id twice in a frame, and a node numbering that
//! does not fit the mesh the frames are drawn with.

use std::collections::HashSet;
use std::fmt;
use std::path::{Path, PathBuf};

use cellsim_mesh::{CellMesh, NODES};

use super::input::Input;

/// Coordinates beyond this magnitude are reported as absurd: CellSim3D's and cellsim's boxes are
/// at most a few thousand wide.
const ABSURD_COORDINATE: f64 = 1e6;

/// A bond counts as misfit when it is longer than this many rest lengths, or shorter than its
/// inverse: cells in a trajectory deform by tens of per cent, never by such factors, while a
/// wrong node numbering joins nodes a cell's diameter apart.
const MISFIT_STRETCH: f64 = 2.5;

/// Misfit bonds in the first frame above this fraction mean the numbering is not the mesh's.
const MISFIT_FRACTION: f64 = 0.2;

/// Something suspicious in a trajectory; the frames are converted as they are all the same.
/// Its text (`Display`) is one sentence that says what was found and what it may mean.
#[derive(Clone, Debug, PartialEq)]
pub enum InputWarning {
    /// Node coordinates that are NaN or infinite, or beyond ±1e6.
    Coordinates {
        /// Coordinates that are NaN or infinite.
        nonfinite: usize,
        /// Finite coordinates beyond ±1e6.
        absurd: usize,
        /// The step of the first frame with one.
        step: u64,
        /// The id of the first cell with one.
        cell: u64,
    },
    /// Frames not numbered 1, 2, 3, ... as CellSim3D numbers them.
    OutOfSequence {
        /// How many frames have a number other than their place.
        frames: usize,
        /// The frames of the file.
        total: usize,
        /// The place (1-based) of the first such frame.
        first: usize,
        /// The number it carries.
        numbered: i32,
    },
    /// Frames that hold the same cell id more than once.
    DuplicateIds {
        /// How many frames do.
        frames: usize,
        /// The step of the first.
        step: u64,
        /// The first id found twice in it.
        cell: u64,
    },
    /// The first frame with cells has over a fifth of its bonds more than 2.5 times their rest
    /// length or under 1/2.5 of it: the node numbering is not the mesh's.
    Numbering {
        /// Per cent of the bonds that misfit.
        percent: f64,
        /// The step of the frame.
        step: u64,
        /// The folder of CellSim3D's mesh files the frames were drawn with, `None` for cellsim's
        /// own mesh (the hint names `cellsim convert`'s `--cellsim3d-mesh` option).
        mesh_dir: Option<PathBuf>,
    },
}

impl fmt::Display for InputWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputWarning::Coordinates {
                nonfinite,
                absurd,
                step,
                cell,
            } => write!(
                f,
                "{nonfinite} node coordinate(s) are NaN or infinite and {absurd} beyond \
                 ±{ABSURD_COORDINATE:e} (the first at step {step}, cell {cell}): the file may be \
                 corrupt or not a CellSim3D trajectory; they are written out as they are"
            ),
            InputWarning::OutOfSequence {
                frames,
                total,
                first,
                numbered,
            } => write!(
                f,
                "{frames} of the {total} frames are numbered out of sequence (frame {first} is \
                 numbered {numbered}; CellSim3D numbers them 1, 2, 3, ...): the file may be \
                 spliced from several runs or damaged; the frames are converted in file order"
            ),
            InputWarning::DuplicateIds { frames, step, cell } => write!(
                f,
                "{frames} frame(s) hold the same cell id more than once (the first at step \
                 {step}: cell {cell}): the file may be corrupt; the cells are converted as they \
                 are, ids and all"
            ),
            InputWarning::Numbering {
                percent,
                step,
                mesh_dir,
            } => {
                let hint = match mesh_dir {
                    None => "cellsim's own mesh; a trajectory written by CellSim3D needs \
                             --cellsim3d-mesh DIR with CellSim3D's C180, C180NN and \
                             C180_pentahexa"
                        .to_string(),
                    Some(d) => format!(
                        "the mesh files in {}; a trajectory written by cellsim needs no \
                         --cellsim3d-mesh",
                        d.display()
                    ),
                };
                write!(
                    f,
                    "{percent:.0} % of the bonds in the frame at step {step} are over \
                     {MISFIT_STRETCH} times their rest length or under 1/{MISFIT_STRETCH} of it: \
                     the node numbering does not fit {hint}; the faces drawn would join unrelated \
                     nodes"
                )
            }
        }
    }
}

impl Input {
    /// What is suspicious in a trajectory drawn with `mesh` (read from the CellSim3D mesh files
    /// in `mesh_dir`, or cellsim's own without one), in the order of [`InputWarning`]'s
    /// variants. Checkpoints hold cellsim's own state and are not checked.
    pub fn warnings(&self, mesh: &CellMesh, mesh_dir: Option<&Path>) -> Vec<InputWarning> {
        let mut out = Vec::new();
        let Some(trajectory) = &self.trajectory else {
            return out;
        };
        let (mut nonfinite, mut absurd) = (0usize, 0usize);
        let mut first: Option<(u64, u64)> = None;
        for f in &self.frames {
            for (k, v) in f.pos.iter().flat_map(|a| a.iter().enumerate()) {
                if !v.is_finite() {
                    nonfinite += 1;
                } else if v.abs() > ABSURD_COORDINATE {
                    absurd += 1;
                } else {
                    continue;
                }
                first.get_or_insert((f.step, f.ids.get(k / NODES).copied().unwrap_or(0)));
            }
        }
        if let Some((step, cell)) = first {
            out.push(InputWarning::Coordinates {
                nonfinite,
                absurd,
                step,
                cell,
            });
        }
        // CellSim3D numbers the frames 1, 2, 3, ...; another numbering is a file spliced
        // together or damaged.
        let misnumbered: Vec<(usize, i32)> = trajectory
            .frames
            .iter()
            .enumerate()
            .filter(|(k, f)| i64::from(f.frame) != *k as i64 + 1)
            .map(|(k, f)| (k + 1, f.frame))
            .collect();
        if let Some(&(first, numbered)) = misnumbered.first() {
            out.push(InputWarning::OutOfSequence {
                frames: misnumbered.len(),
                total: trajectory.frames.len(),
                first,
                numbered,
            });
        }
        // A cell id twice in one frame: the cells' identities, which the outputs carry, are
        // lost.
        let mut duplicated = 0usize;
        let mut first_duplicate = None;
        for f in &self.frames {
            let mut seen = HashSet::with_capacity(f.ids.len());
            if let Some(&id) = f.ids.iter().find(|&&id| !seen.insert(id)) {
                duplicated += 1;
                first_duplicate.get_or_insert((f.step, id));
            }
        }
        if let Some((step, cell)) = first_duplicate {
            out.push(InputWarning::DuplicateIds {
                frames: duplicated,
                step,
                cell,
            });
        }
        if let Some(f) = self.frames.iter().find(|f| !f.ids.is_empty()) {
            let bonds = mesh.topology().bonds();
            let rest = mesh.rest().bond_lengths();
            let (mut misfit, mut total) = (0usize, 0usize);
            for c in 0..f.ids.len() {
                for (b, r) in bonds.iter().zip(rest) {
                    let (i, j) = (c * NODES + b[0] as usize, c * NODES + b[1] as usize);
                    let d = ((f.pos[0][i] - f.pos[0][j]).powi(2)
                        + (f.pos[1][i] - f.pos[1][j]).powi(2)
                        + (f.pos[2][i] - f.pos[2][j]).powi(2))
                    .sqrt();
                    if d.is_finite() {
                        total += 1;
                        if d > MISFIT_STRETCH * r || d * MISFIT_STRETCH < *r {
                            misfit += 1;
                        }
                    }
                }
            }
            if total > 0 && misfit as f64 > MISFIT_FRACTION * total as f64 {
                out.push(InputWarning::Numbering {
                    percent: 100.0 * misfit as f64 / total as f64,
                    step: f.step,
                    mesh_dir: mesh_dir.map(Path::to_path_buf),
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_warning_reads_as_one_sentence() {
        let text = |w: InputWarning| w.to_string();
        assert_eq!(
            text(InputWarning::Coordinates {
                nonfinite: 1,
                absurd: 2,
                step: 100,
                cell: 4
            }),
            "1 node coordinate(s) are NaN or infinite and 2 beyond ±1e6 (the first at step 100, \
             cell 4): the file may be corrupt or not a CellSim3D trajectory; they are written out \
             as they are"
        );
        assert_eq!(
            text(InputWarning::OutOfSequence {
                frames: 1,
                total: 3,
                first: 2,
                numbered: 5
            }),
            "1 of the 3 frames are numbered out of sequence (frame 2 is numbered 5; CellSim3D \
             numbers them 1, 2, 3, ...): the file may be spliced from several runs or damaged; \
             the frames are converted in file order"
        );
        assert_eq!(
            text(InputWarning::DuplicateIds {
                frames: 1,
                step: 0,
                cell: 3
            }),
            "1 frame(s) hold the same cell id more than once (the first at step 0: cell 3): the \
             file may be corrupt; the cells are converted as they are, ids and all"
        );
        assert_eq!(
            text(InputWarning::Numbering {
                percent: 96.4,
                step: 0,
                mesh_dir: None
            }),
            "96 % of the bonds in the frame at step 0 are over 2.5 times their rest length or \
             under 1/2.5 of it: the node numbering does not fit cellsim's own mesh; a trajectory \
             written by CellSim3D needs --cellsim3d-mesh DIR with CellSim3D's C180, C180NN and \
             C180_pentahexa; the faces drawn would join unrelated nodes"
        );
    }
}
