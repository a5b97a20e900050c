//! The CellSim3D input importer never panics, and what it accepts is a valid configuration that
//! round-trips through TOML.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(import) = cellsim_io::import::import_cellsim3d(text, "fuzz.json") {
            let toml = cellsim_io::import::to_commented_toml(&import, "fuzz.json");
            let back = cellsim_sim::Config::from_toml(&toml, "round-trip")
                .expect("an imported configuration parses back");
            assert_eq!(back, import.config);
        }
    }
});
