//! The time-step parameters, their validation and the noise they describe
//! ([`CounterNoise::of`]).

use cellsim_forces::ParamError;

use crate::noise::{CounterNoise, Noise};

/// Time-step parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepParams {
    /// Time step dt. Paper: 1e-4.
    pub dt: f64,
    /// Node mass m. Paper: 0.04.
    pub mass: f64,
    /// Pressure increment per step. Paper: 0.002.
    pub pressure_growth: f64,
    /// Pressure cap (growth stops once P >= this). Paper: 65.
    pub pressure_max: f64,
    /// Pressure lost per step by a dying cell ([`crate::Dynamics::set_dying`]), with no floor
    /// and no cap. 0 unless apoptosis is on.
    pub squeeze_rate: f64,
    /// The random force.
    pub noise: Noise,
    /// Master seed of every random stream.
    pub seed: u64,
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams {
            dt: 1e-4,
            mass: 0.04,
            pressure_growth: 0.002,
            pressure_max: 65.0,
            squeeze_rate: 0.0,
            noise: Noise::Gaussian { sigma: 0.1 },
            seed: 1,
        }
    }
}

impl StepParams {
    /// Checks every parameter: dt and the mass finite and greater than 0; the pressure's
    /// increment, cap and squeeze rate, and the noise's sigma, temperature and drag, finite and at least 0.
    /// (The stability of dt against the stiffnesses is the configuration's check, which knows
    /// both.)
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::require_positive(&[("dt", self.dt), ("mass", self.mass)])?;
        let mut non_negative = vec![
            ("pressure_growth", self.pressure_growth),
            ("pressure_max", self.pressure_max),
            ("squeeze_rate", self.squeeze_rate),
        ];
        match self.noise {
            Noise::None => {}
            Noise::Gaussian { sigma } => non_negative.push(("noise.sigma", sigma)),
            Noise::Thermal { temperature, drag } => {
                non_negative.push(("noise.temperature", temperature));
                non_negative.push(("noise.drag", drag));
            }
        }
        ParamError::require_non_negative(&non_negative)?;
        Ok(())
    }
}

// Beside the parameters, so that the noise module does not depend on them.
impl CounterNoise {
    /// The noise a [`StepParams`] describes.
    pub fn of(params: &StepParams) -> CounterNoise {
        CounterNoise {
            sigma: params.noise.sigma(),
            seed: params.seed,
        }
    }
}
