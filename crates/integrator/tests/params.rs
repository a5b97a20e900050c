//! The time-step parameters' range checks.

use cellsim_integrator::{Noise, StepParams};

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
    let cases = [
        (
            StepParams {
                dt: 0.0,
                ..StepParams::default()
            },
            "dt",
        ),
        (
            StepParams {
                mass: f64::NAN,
                ..StepParams::default()
            },
            "mass",
        ),
        (
            StepParams {
                pressure_growth: -1.0,
                ..StepParams::default()
            },
            "pressure_growth",
        ),
        (
            StepParams {
                pressure_max: f64::INFINITY,
                ..StepParams::default()
            },
            "pressure_max",
        ),
        (
            StepParams {
                noise: Noise::Gaussian { sigma: -1e-3 },
                ..StepParams::default()
            },
            "noise.sigma",
        ),
        (
            StepParams {
                noise: Noise::Thermal {
                    temperature: 1.0,
                    drag: f64::NAN,
                },
                ..StepParams::default()
            },
            "noise.drag",
        ),
    ];
    for (params, name) in cases {
        let e = params.validate().unwrap_err();
        assert_eq!(e.name, name, "{e}");
        assert!(e.to_string().starts_with(name), "{e}");
    }
}
