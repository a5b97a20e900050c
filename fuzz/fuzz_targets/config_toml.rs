//! The configuration parser never panics, and an accepted configuration round-trips.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(config) = cellsim_sim::Config::from_toml(text, "fuzz.toml") {
            let back = cellsim_sim::Config::from_toml(&config.to_toml(), "round-trip")
                .expect("a validated configuration parses back");
            assert_eq!(back, config);
        }
    }
});
