//! A preset run in a few lines with `cellsim-sim`: the demo colony (8 cells on pins) for 5,000
//! steps, its cell count and mean volume every 1,000.
//!
//! `cargo run --release -p cellsim-sim --example preset_run`

use cellsim_sim::{HookError, Hooks, Runner, Simulation, presets};

/// Prints the colony every 1,000 steps.
struct Report;

impl Hooks for Report {
    fn after_step(&mut self, s: &Simulation) -> Result<(), HookError> {
        if s.step_count().is_multiple_of(1_000) {
            let shapes = s.shapes();
            let mean = shapes.iter().map(|c| c.volume).sum::<f64>() / shapes.len() as f64;
            println!(
                "t = {:.2}: {} cells, mean volume {mean:.3}",
                s.time(),
                s.cells()
            );
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = presets::find("demo").ok_or("no preset named demo")?.config;
    let mut sim = Simulation::try_new(config)?;
    let run = Runner::until_step(5_000).run(&mut sim, &mut Report);
    println!("{:?} after {} node-steps", run.ended, run.node_steps);
    Ok(())
}
