//! The one run loop: the order of its hooks, checkpoints, the stop flag and the blow-up check.

use cellsim_sim::{Config, Ended, HookError, Hooks, Runner, Simulation};
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Default)]
struct Log {
    events: Vec<(u64, &'static str)>,
    stop_at: Option<(u64, &'static AtomicBool)>,
}

impl Hooks for Log {
    fn after_step(&mut self, sim: &Simulation) -> Result<(), HookError> {
        self.events.push((sim.step_count(), "step"));
        if let Some((s, flag)) = self.stop_at
            && sim.step_count() == s
        {
            flag.store(true, Ordering::Relaxed);
        }
        Ok(())
    }
    fn checkpoint(&mut self, sim: &Simulation, node_steps: u64) -> Result<(), HookError> {
        assert_eq!(node_steps, 1000 + 180 * sim.step_count());
        self.events.push((sim.step_count(), "checkpoint"));
        if sim.step_count() == 40 {
            return Err(HookError::Checkpoint("disk full".into()));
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
    assert_eq!(
        run.ended,
        Ended::Failed(HookError::Checkpoint("disk full".into()))
    );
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
fn a_stop_during_the_last_step_or_before_the_first_of_one_leaves_the_run_completed() {
    // Raised during the last step: nothing is left to do.
    static LAST: AtomicBool = AtomicBool::new(false);
    let mut sim = quiet();
    let mut log = Log {
        stop_at: Some((5, &LAST)),
        ..Log::default()
    };
    let run = Runner {
        stop: Some(&LAST),
        ..Runner::until_step(5)
    }
    .run(&mut sim, &mut log);
    assert_eq!(run.ended, Ended::Completed);
    assert_eq!(sim.step_count(), 5);
    // Raised before a one-step run starts (during its setup): the step is taken, and that
    // completes it.
    let early = AtomicBool::new(true);
    let mut sim = quiet();
    let run = Runner {
        stop: Some(&early),
        ..Runner::until_step(1)
    }
    .run(&mut sim, &mut ());
    assert_eq!((run.ended, sim.step_count()), (Ended::Completed, 1));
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
            assert!(what.to_string().contains("exceeds the bound 100"), "{what}");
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

/// The first node, in node order, that a plain search finds not finite or too fast.
fn first_unsound(sim: &Simulation, max_speed: f64) -> Option<(usize, usize)> {
    let n = sim.nodes();
    (0..n.len())
        .find(|&i| {
            let v2 = n.vx[i] * n.vx[i] + n.vy[i] * n.vy[i] + n.vz[i] * n.vz[i];
            !(n.x[i].is_finite()
                && n.y[i].is_finite()
                && n.z[i].is_finite()
                && v2.is_finite()
                && v2 <= max_speed * max_speed)
        })
        .map(|i| (i / 180, i % 180))
}

#[test]
fn the_blow_up_check_names_the_first_unsound_node_of_many_cells() {
    let mut config = Config::default();
    config.layout.kind = cellsim_sim::config::LayoutKind::Grid;
    config.layout.nx = 4;
    config.layout.ny = 3;
    let clean = Simulation::new(config).state();
    // (node, which coordinate: 0-2 position, 3-5 velocity, value), several per case, so that
    // the first in node order is not the first written.
    let cases: &[&[(usize, usize, f64)]] = &[
        &[],
        &[(7 * 180 + 100, 4, 101.0)],
        &[(11 * 180 + 179, 0, f64::NAN), (3 * 180 + 2, 5, -200.0)],
        &[(9 * 180, 1, f64::INFINITY), (9 * 180 + 1, 3, 1e300)],
        &[
            (5 * 180 + 30, 3, 1e200),
            (5 * 180 + 29, 2, f64::NEG_INFINITY),
        ],
        &[(2 * 180 + 17, 5, f64::NAN), (10 * 180, 4, 150.0)],
    ];
    for (k, case) in cases.iter().enumerate() {
        let mut state = clean.clone();
        for &(i, which, value) in *case {
            let n = &mut state.nodes;
            let a = [
                &mut n.x, &mut n.y, &mut n.z, &mut n.vx, &mut n.vy, &mut n.vz,
            ];
            a.into_iter().nth(which).unwrap()[i] = value;
        }
        let sim = Simulation::restore(&state, "faults").unwrap();
        for max_speed in [100.0, f64::INFINITY] {
            let found = sim.find_blow_up(max_speed).map(|(c, i, _)| (c, i));
            assert_eq!(
                found,
                first_unsound(&sim, max_speed),
                "case {k}, bound {max_speed}"
            );
        }
    }
}
