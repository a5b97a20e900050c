//! The one run loop: the order of its hooks, checkpoints, the stop flag and the blow-up check.

use cellsim_sim::{Config, Ended, Hooks, Runner, Simulation};
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Default)]
struct Log {
    events: Vec<(u64, &'static str)>,
    stop_at: Option<(u64, &'static AtomicBool)>,
}

impl Hooks for Log {
    fn after_step(&mut self, sim: &Simulation) -> Result<(), String> {
        self.events.push((sim.step_count(), "step"));
        if let Some((s, flag)) = self.stop_at
            && sim.step_count() == s
        {
            flag.store(true, Ordering::Relaxed);
        }
        Ok(())
    }
    fn checkpoint(&mut self, sim: &Simulation, node_steps: u64) -> Result<(), String> {
        assert_eq!(node_steps, 1000 + 180 * sim.step_count());
        self.events.push((sim.step_count(), "checkpoint"));
        if sim.step_count() == 40 {
            return Err("disk full".into());
        }
        Ok(())
    }
    fn progress(&mut self, sim: &Simulation, _node_steps: u64) {
        self.events.push((sim.step_count(), "progress"));
    }
}

fn quiet() -> Simulation {
    Simulation::new(Config::default())
}

/// A one-cell simulation whose node 5 moves at a speed no step can give it.
fn kicked() -> Simulation {
    let mut state = quiet().state();
    state.nodes.vx[5] = 1e6;
    Simulation::restore(&state, "kicked").unwrap()
}

#[test]
fn hooks_run_in_order_and_checkpoints_fall_on_multiples() {
    for (at_end, expected) in [(false, vec![10, 20]), (true, vec![10, 20, 30])] {
        let mut sim = quiet();
        let mut log = Log::default();
        let run = Runner {
            checkpoint_every: 10,
            checkpoint_at_end: at_end,
            prior_node_steps: 1000,
            ..Runner::until_step(30)
        }
        .run(&mut sim, &mut log);
        assert_eq!(run.ended, Ended::Completed);
        assert_eq!(run.node_steps, 1000 + 30 * 180);
        let checkpoints: Vec<u64> = log
            .events
            .iter()
            .filter(|e| e.1 == "checkpoint")
            .map(|e| e.0)
            .collect();
        assert_eq!(checkpoints, expected);
        // Step 10: the outputs, then the checkpoint, then the progress report.
        let at_10: Vec<&str> = log
            .events
            .iter()
            .filter(|e| e.0 == 10)
            .map(|e| e.1)
            .collect();
        assert_eq!(at_10, ["step", "checkpoint", "progress"]);
    }
}

#[test]
fn a_failing_hook_ends_the_run_with_its_message() {
    let mut sim = quiet();
    let mut log = Log::default();
    let run = Runner {
        checkpoint_every: 10,
        prior_node_steps: 1000,
        ..Runner::until_step(100)
    }
    .run(&mut sim, &mut log);
    assert_eq!(run.ended, Ended::Failed("disk full".into()));
    assert_eq!(sim.step_count(), 40);
}

#[test]
fn the_stop_flag_stops_after_the_current_step() {
    static STOP: AtomicBool = AtomicBool::new(false);
    let mut sim = quiet();
    let mut log = Log {
        stop_at: Some((7, &STOP)),
        ..Log::default()
    };
    let run = Runner {
        stop: Some(&STOP),
        ..Runner::until_step(100)
    }
    .run(&mut sim, &mut log);
    assert_eq!(run.ended, Ended::Stopped);
    assert_eq!(sim.step_count(), 7);
    assert_eq!(log.events.last(), Some(&(7, "progress")));
}

#[test]
fn a_blow_up_ends_the_run_before_the_outputs_of_that_step() {
    let mut sim = kicked();
    let mut log = Log::default();
    let run = Runner {
        max_speed: 100.0,
        ..Runner::until_step(100)
    }
    .run(&mut sim, &mut log);
    match run.ended {
        Ended::BlowUp { cell, node, what } => {
            // The kicked node or one its bonds dragged along in the same step.
            assert_eq!(cell, 0);
            assert!(node < 180, "{node}");
            assert!(what.contains("exceeds the bound 100"), "{what}");
        }
        other => panic!("expected a blow-up, got {other:?}"),
    }
    assert_eq!(sim.step_count(), 1);
    assert!(log.events.is_empty(), "{:?}", log.events);
    // Without the check the same run goes on.
    let mut sim = kicked();
    let run = Runner {
        max_speed: 100.0,
        check_blow_up: false,
        ..Runner::until_step(3)
    }
    .run(&mut sim, &mut ());
    assert_eq!((run.ended, sim.step_count()), (Ended::Completed, 3));
}
