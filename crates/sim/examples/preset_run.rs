//! A preset run in a few lines with `cellsim-sim`: the demo colony (8 cells on pins) for 5,000
//! steps, its cell count and mean volume every 1,000.
//!
//! `cargo run --release -p cellsim-sim --example preset_run`

use cellsim_sim::{Simulation, presets};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = presets::find("demo").ok_or("no preset named demo")?.config;
    config.run.steps = 5_000;
    let mut sim = Simulation::try_new(config)?;
    sim.run_with(5_000, 1_000, |s| {
        let shapes = s.shapes();
        let mean = shapes.iter().map(|c| c.volume).sum::<f64>() / shapes.len() as f64;
        println!(
            "t = {:.2}: {} cells, mean volume {mean:.3}",
            s.time(),
            s.cells()
        );
        true
    });
    Ok(())
}
