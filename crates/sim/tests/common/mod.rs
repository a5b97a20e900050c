//! Helpers shared by the integration tests.

/// Runs `f` on a rayon pool of its own with `threads` threads.
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

/// The bits of everything a step changes that the tests compare: every node's position and
/// velocity, every cell's centre and pressure, and the cells' stable ids and parents.
#[allow(dead_code)] // not every test file compares states
pub fn bits(sim: &cellsim_sim::Simulation) -> Vec<u64> {
    let n = sim.nodes();
    [&n.x, &n.y, &n.z, &n.vx, &n.vy, &n.vz]
        .into_iter()
        .flatten()
        .chain(sim.centres().iter().flatten())
        .chain(sim.pressures())
        .map(|v| v.to_bits())
        .chain(sim.ids().iter().copied())
        .chain(sim.parents().iter().copied())
        .collect()
}
