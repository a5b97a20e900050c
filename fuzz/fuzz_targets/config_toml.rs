//! The configuration parser never panics, an accepted configuration round-trips, and a small
//! accepted configuration builds a simulation that takes a few steps without a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

/// Configurations up to this many initial cells and pins are also run.
const RUN_UP_TO: usize = 16;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(config) = cellsim_sim::Config::from_toml(text, "fuzz.toml") {
            let back = cellsim_sim::Config::from_toml(&config.to_toml(), "round-trip")
                .expect("a validated configuration parses back");
            assert_eq!(back, config);
            let small = config.initial_cell_count() <= RUN_UP_TO as u64
                && config.pin_count() <= RUN_UP_TO
                && config.mechanics.cellsim3d_mesh.is_none();
            if small {
                // Building may fail with an error (pins that do not fit); it must not panic,
                // and neither may the steps, whatever the parameters did to the cells.
                if let Ok(mut sim) = cellsim_sim::Simulation::try_new(config) {
                    for _ in 0..3 {
                        sim.step();
                    }
                }
            }
        }
    }
});
