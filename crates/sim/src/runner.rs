//! The run loop every driver shares: `cellsim run` and `resume`, the ensemble's replicates, the
//! growth benchmark and the Python module step a [`Simulation`] through a [`Runner`], which owns
//! the order of what happens after each step: the blow-up check, the caller's outputs, the
//! checkpoints, the progress report and the stop flag.
//!
//! ```
//! use cellsim_sim::{Config, Ended, HookError, Hooks, Runner, Simulation};
//!
//! struct Count(u64);
//! impl Hooks for Count {
//!     fn after_step(&mut self, sim: &Simulation) -> Result<(), HookError> {
//!         if sim.step_count() % 10 == 0 {
//!             self.0 += 1;
//!         }
//!         Ok(())
//!     }
//! }
//!
//! let mut sim = Simulation::new(Config::default());
//! let mut hooks = Count(0);
//! let run = Runner::until_step(20).run(&mut sim, &mut hooks);
//! assert_eq!(run.ended, Ended::Completed);
//! assert_eq!((hooks.0, sim.step_count(), run.node_steps), (2, 20, 20 * 180));
//! ```

use crate::simulation::BlowUp;
use crate::{Config, Simulation};
use std::sync::atomic::{AtomicBool, Ordering};

/// The default blow-up bound of a run: a node may not move half the repulsion range in one step.
pub fn max_speed_for(config: &Config) -> f64 {
    0.5 * config.contact.repulsion_range / config.run.dt
}

/// The worker threads of the rayon pool the caller runs in (what a run's record reports).
pub fn current_threads() -> usize {
    rayon::current_num_threads()
}

/// What most likely made cell `c` blow up, in words with what to check (none when nothing
/// stands out): a centre that is not finite (an extreme or non-finite parameter), a centre
/// closer than 0.25 to another cell's (overlapping cells from the layout), or a centre outside
/// the walls of a walled z axis.
pub fn likely_blow_up_cause(sim: &Simulation, c: usize) -> Option<String> {
    let cfg = sim.config();
    let centres = sim.centres();
    let here = *centres.get(c)?;
    if here.iter().any(|v| !v.is_finite()) {
        return Some(
            "the cell's centre is not finite: look for a non-finite or extreme parameter \
             (pressures, stiffnesses, the time step) in the configuration"
                .to_string(),
        );
    }
    let nearest = centres
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != c)
        .map(|(_, p)| {
            ((p[0] - here[0]).powi(2) + (p[1] - here[1]).powi(2) + (p[2] - here[2]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min);
    if nearest < 0.25 {
        return Some(format!(
            "likely cause: its centre is {nearest:.3} from another cell's (overlapping cells: \
             check the layout's spacing and origin)"
        ));
    }
    let z = &cfg.domain.z;
    if z.boundary == crate::config::Boundary::Wall && (here[2] < z.lo || here[2] > z.hi) {
        return Some(format!(
            "likely cause: its centre z = {:.3} is outside the walls [{}, {}] (check \
             layout.origin)",
            here[2], z.lo, z.hi
        ));
    }
    None
}

/// Why a hook ended a run: which of its duties failed, with the caller's own account of it
/// (the file and the cause, what to do about a full disk).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum HookError {
    /// An output could not be written ([`Hooks::after_step`]).
    #[error("{0}")]
    Output(String),
    /// A checkpoint could not be saved ([`Hooks::checkpoint`]).
    #[error("{0}")]
    Checkpoint(String),
    /// The caller's host asked the run to stop and keeps the reason itself (a signal the Python
    /// interpreter received).
    #[error("interrupted")]
    Interrupted,
}

/// What the caller does at the points of the loop. Every method has a default that does
/// nothing, so a caller implements only what it needs.
pub trait Hooks {
    /// After every step that did not blow up: the caller's outputs. An error ends the run
    /// with [`Ended::Failed`].
    fn after_step(&mut self, _sim: &Simulation) -> Result<(), HookError> {
        Ok(())
    }
    /// At every step that is a multiple of [`Runner::checkpoint_every`], after
    /// [`Hooks::after_step`]; `node_steps` counts those done so far. An error ends the run with
    /// [`Ended::Failed`].
    fn checkpoint(&mut self, _sim: &Simulation, _node_steps: u64) -> Result<(), HookError> {
        Ok(())
    }
    /// After the outputs and the checkpoint of every step: a progress report (the hook
    /// decides how often it prints).
    fn progress(&mut self, _sim: &Simulation, _node_steps: u64) {}
    /// Whether the run has reached its goal before its last step (the growth benchmark's
    /// target colony); asked before every step.
    fn done(&self, _sim: &Simulation) -> bool {
        false
    }
}

/// The hooks of a run that only steps.
impl Hooks for () {}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ended {
    /// The last step was reached, or [`Hooks::done`] said so.
    Completed,
    /// The stop flag was raised with steps left to do; the last step taken is complete.
    Stopped,
    /// A node's position or velocity stopped being finite, or its speed exceeded
    /// [`Runner::max_speed`], in the last step.
    BlowUp {
        /// Cell index.
        cell: usize,
        /// Node index within the cell.
        node: usize,
        /// What is wrong with it.
        what: BlowUp,
    },
    /// A hook returned an error.
    Failed(HookError),
}

/// The result of [`Runner::run`].
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// How the run ended.
    pub ended: Ended,
    /// Node-steps done, counting the `prior_node_steps` the runner started from.
    pub node_steps: u64,
}

/// Steps a simulation to a step count, with the checks and hooks of every driver.
#[derive(Clone, Copy, Debug)]
pub struct Runner<'a> {
    /// The step count at which the run ends.
    pub until_step: u64,
    /// Speed above which a node counts as blown up; infinite for no bound (non-finite
    /// positions and velocities are caught either way, unless `check_blow_up` is off).
    pub max_speed: f64,
    /// Whether to look for a blow-up after every step.
    pub check_blow_up: bool,
    /// Steps between checkpoints (0: none).
    pub checkpoint_every: u64,
    /// Whether the last step (`until_step`) also gets a checkpoint.
    pub checkpoint_at_end: bool,
    /// Raised (from a signal handler, another thread) to stop after the current step.
    pub stop: Option<&'a AtomicBool>,
    /// Node-steps done before this run (a resumed run's earlier segments).
    pub prior_node_steps: u64,
}

impl<'a> Runner<'a> {
    /// A runner to step `until_step`, with the blow-up check on (no speed bound), no
    /// checkpoints and no stop flag.
    pub fn until_step(until_step: u64) -> Runner<'a> {
        Runner {
            until_step,
            max_speed: f64::INFINITY,
            check_blow_up: true,
            checkpoint_every: 0,
            checkpoint_at_end: false,
            stop: None,
            prior_node_steps: 0,
        }
    }

    /// Runs the loop: for each step, [`Simulation::step`], the blow-up check, then
    /// [`Hooks::after_step`], [`Hooks::checkpoint`] where due, [`Hooks::progress`], and the
    /// stop flag.
    pub fn run(&self, sim: &mut Simulation, hooks: &mut impl Hooks) -> RunOutcome {
        let mut node_steps = self.prior_node_steps;
        let end = |ended, node_steps| RunOutcome { ended, node_steps };
        while sim.step_count() < self.until_step && !hooks.done(sim) {
            sim.step();
            node_steps += sim.node_count() as u64;
            if self.check_blow_up
                && let Some((cell, node, what)) = sim.find_blow_up(self.max_speed)
            {
                return end(Ended::BlowUp { cell, node, what }, node_steps);
            }
            if let Err(e) = hooks.after_step(sim) {
                return end(Ended::Failed(e), node_steps);
            }
            let s = sim.step_count();
            if self.checkpoint_every > 0
                && s.is_multiple_of(self.checkpoint_every)
                && (s < self.until_step || self.checkpoint_at_end)
                && let Err(e) = hooks.checkpoint(sim, node_steps)
            {
                return end(Ended::Failed(e), node_steps);
            }
            hooks.progress(sim, node_steps);
            // A stop raised during the last step (or before the first, during the setup of a
            // one-step run) finds nothing left to do: the run completed.
            if self.stop.is_some_and(|f| f.load(Ordering::Relaxed))
                && sim.step_count() < self.until_step
                && !hooks.done(sim)
            {
                return end(Ended::Stopped, node_steps);
            }
        }
        end(Ended::Completed, node_steps)
    }
}

#[cfg(test)]
mod diagnosis {
    use super::*;
    use crate::config::LayoutKind;

    #[test]
    fn a_blow_up_of_overlapping_cells_names_the_overlap() {
        let mut c = Config::default();
        c.layout.kind = LayoutKind::Line;
        c.layout.count = 2;
        c.layout.spacing = 0.1;
        let sim = Simulation::new(c);
        let why = likely_blow_up_cause(&sim, 0).expect("two centres 0.1 apart");
        assert!(why.contains("0.100 from another cell's"), "{why}");
        // One cell alone, inside the box: nothing stands out.
        assert_eq!(
            likely_blow_up_cause(&Simulation::new(Config::default()), 0),
            None
        );
        assert_eq!(likely_blow_up_cause(&sim, 5), None, "no such cell");
    }
}
