//! The random force: what a step draws ([`NoiseSource`]), CellSim3D's counter-based draw
//! ([`CounterNoise`]) and the kinds a configuration names ([`Noise`]).

use cellsim_forces::simd_dispatch;

/// The random force on the nodes of one cell at one step: a pure function of (step, the cell's
/// stable id), so that it does not depend on the order cells are visited in or on the threads.
pub trait NoiseSource: Send + Sync {
    /// True when every force is zero (the integrator then zeroes the buffers itself).
    fn is_silent(&self) -> bool;
    /// Writes the random force on each node of the cell with stable id `cell_id` at `step`
    /// (one slice per component, one entry per node), in single precision: the integrator
    /// holds the random forces as `f32` (the precision of CellSim3D's `curand_normal` and of
    /// [`CounterNoise`]'s draws) and widens them exactly in the kicks.
    fn fill(&self, step: u64, cell_id: u64, fx: &mut [f32], fy: &mut [f32], fz: &mut [f32]);
}

/// CellSim3D's random force, `sigma N(0,1)` per component, from the counter-based stream of
/// `seed` ([`cellsim_random::node_noise`]), computed with AVX2 where the processor has it (the
/// same bits either way).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CounterNoise {
    /// Standard deviation of each component (0: no noise).
    pub sigma: f64,
    /// Master seed.
    pub seed: u64,
}

impl NoiseSource for CounterNoise {
    fn is_silent(&self) -> bool {
        self.sigma == 0.0
    }

    fn fill(&self, step: u64, cell_id: u64, fx: &mut [f32], fy: &mut [f32], fz: &mut [f32]) {
        simd_dispatch!(
            cellsim_random::node_noise,
            self.seed,
            step,
            cell_id,
            self.sigma,
            fx,
            fy,
            fz
        )
    }
}

/// The random force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Noise {
    /// No random force.
    None,
    /// CellSim3D's noise: `sigma N(0,1)` per component, per node, per step (its
    /// `rand_scale_factor`), entering the velocity as `sqrt(dt) F / m`.
    Gaussian {
        /// Standard deviation of each component (force units times sqrt(time)).
        sigma: f64,
    },
    /// A Langevin thermostat consistent with the medium drag: the same form with
    /// `sigma = sqrt(2 gamma_m k_B T)`, so that isolated nodes equilibrate at `k_B T`.
    Thermal {
        /// k_B T in simulation energy units.
        temperature: f64,
        /// The medium drag gamma_m the noise balances.
        drag: f64,
    },
}

impl Noise {
    /// The standard deviation per component (0 without noise).
    pub fn sigma(&self) -> f64 {
        match *self {
            Noise::None => 0.0,
            Noise::Gaussian { sigma } => sigma,
            Noise::Thermal { temperature, drag } => (2.0 * drag * temperature).sqrt(),
        }
    }
}
