//! The centre-of-mass corrections of `[corrections]`, applied after the divisions of every step
//! (and the recentring once before the first force evaluation): the colony shifted so that the
//! mean of its cells' centres is the domain's centre, and the mean node velocity removed.
//!
//! Both are stateless functions of the current positions and velocities, so a resumed run
//! applies them exactly as an uninterrupted one. The mean centre weighs every cell equally, as
//! does the mean velocity (the mean over the cells of each cell's mean node velocity, which with
//! equal masses and node counts is the velocity of the centre of mass). Pins do not move, so with
//! pins the colony moves relative to them; with walls, pins or medium drag, which fix a frame,
//! removing the mean velocity is not a symmetry and adds momentum every step.

use cellsim_forces::Axis;
use cellsim_mesh::Vec3;

use crate::Simulation;

impl Simulation {
    /// Where [`Simulation::step`]'s recentring puts the mean of the cells' centres: per axis,
    /// the middle `(lo + hi) / 2` of a walled or periodic axis, and the mean of the initial
    /// layout's centres (in layout order) on an open axis.
    pub fn recentre_target(&self) -> Vec3 {
        let domain = self.field().domain();
        let mut open_mean: Option<Vec3> = None;
        let mut target = [0.0; 3];
        for (a, axis) in domain.axes.iter().enumerate() {
            target[a] = match *axis {
                Axis::Wall { lo, hi } | Axis::Periodic { lo, hi } => 0.5 * (lo + hi),
                Axis::Open => {
                    let m = *open_mean.get_or_insert_with(|| {
                        let centres = self.config().initial_centres();
                        let mut s = [0.0; 3];
                        for c in &centres {
                            for k in 0..3 {
                                s[k] += c[k];
                            }
                        }
                        s.map(|v| v / centres.len().max(1) as f64)
                    });
                    m[a]
                }
            };
        }
        target
    }

    /// The mean of the cells' centres (equal weight per cell, summed in memory order); zero
    /// without cells.
    pub fn mean_centre(&self) -> Vec3 {
        let centres = self.centres();
        let mut s = [0.0; 3];
        for c in centres {
            for k in 0..3 {
                s[k] += c[k];
            }
        }
        s.map(|v| v / centres.len().max(1) as f64)
    }

    /// The mean node velocity with equal weight per cell (see
    /// `cellsim_integrator::Dynamics::mean_velocity`).
    pub fn mean_velocity(&self) -> Vec3 {
        self.dynamics.mean_velocity()
    }

    /// Shifts every node and centre so that [`Simulation::mean_centre`] is
    /// [`Simulation::recentre_target`] (to rounding).
    pub(crate) fn recentre(&mut self) {
        if self.cells() == 0 {
            return;
        }
        let (s, t) = (self.mean_centre(), self.recentre_target());
        self.dynamics
            .translate_all([t[0] - s[0], t[1] - s[1], t[2] - s[2]]);
    }

    /// The corrections `[corrections]` asks for, in CellSim3D's order: the recentring, then the
    /// removal of the mean velocity.
    pub(crate) fn apply_corrections(&mut self) {
        let c = &self.config().corrections;
        let (recentre, remove) = (c.recentre, c.remove_mean_velocity);
        if recentre {
            self.recentre();
        }
        if remove && self.cells() > 0 {
            let u = self.dynamics.mean_velocity();
            self.dynamics.subtract_velocity(u);
        }
    }
}
