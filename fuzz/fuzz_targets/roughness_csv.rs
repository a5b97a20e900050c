#![no_main]
//! Every CSV reader must return Ok or Err, never panic, on any input.

use cellsim_roughness::io::{CsvInput, CsvOptions, Layout, read_csv};
use cellsim_roughness::{ExtractOptions, Geometry, extract_fronts};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for layout in [
        None,
        Some(Layout::Profiles),
        Some(Layout::Radial),
        Some(Layout::Points),
    ] {
        for (open, delimiter, decimal_comma) in [
            (false, None, false),
            (true, None, false),
            (false, Some(b';'), true),
        ] {
            let opts = CsvOptions {
                layout,
                open,
                delimiter,
                decimal_comma,
            };
            if let Ok(CsvInput::Points(p)) = read_csv(data, "fuzz.csv", &opts) {
                // extraction on small inputs only (column count is bounded by the data range / dx)
                let n: usize = p
                    .snapshots
                    .iter()
                    .map(|s| s.points.iter().map(Vec::len).sum::<usize>())
                    .sum();
                if n < 4096 {
                    let _ = extract_fronts(&p, Geometry::Radial, &ExtractOptions::default());
                    let o = ExtractOptions {
                        dx: Some(1.0),
                        x_range: Some((0.0, 64.0)),
                        ..Default::default()
                    };
                    let _ = extract_fronts(&p, Geometry::Linear, &o);
                }
            }
        }
    }
});
