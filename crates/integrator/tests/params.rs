//! The time-step parameters' range checks.

use cellsim_integrator::{Noise, StepParams};

/// A parameter's name and the change that puts it out of range.
type Case = (&'static str, fn(&mut StepParams));

#[test]
fn the_paper_s_parameters_pass_and_each_bad_one_is_named() {
    StepParams::default().validate().unwrap();
    StepParams {
        noise: Noise::Thermal {
            temperature: 0.1,
            drag: 0.4,
        },
        ..StepParams::default()
    }
    .validate()
    .unwrap();
    let cases: [Case; 6] = [
        ("dt", |p| p.dt = 0.0),
        ("mass", |p| p.mass = f64::NAN),
        ("pressure_growth", |p| p.pressure_growth = -1.0),
        ("pressure_max", |p| p.pressure_max = f64::INFINITY),
        ("noise.sigma", |p| {
            p.noise = Noise::Gaussian { sigma: -1e-3 }
        }),
        ("noise.drag", |p| {
            p.noise = Noise::Thermal {
                temperature: 1.0,
                drag: f64::NAN,
            }
        }),
    ];
    for (name, spoil) in cases {
        let mut params = StepParams::default();
        spoil(&mut params);
        let e = params.validate().unwrap_err();
        assert_eq!(e.name, name, "{e}");
        assert!(e.to_string().starts_with(name), "{e}");
    }
}
