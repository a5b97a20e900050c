//! Shared set-ups of the criterion benchmarks in `benches/`.

pub mod cellsim3d;
pub mod lammps;

use cellsim_sim::{Config, Simulation};

/// Takes the baseline build of the kernels when `CELLSIM_BASELINE_KERNELS`
/// ([`cellsim_forces::simd::BASELINE_ENV`]) is set, as the `cellsim` binary does: the way to time
/// or count that build. Every benchmark and binary here calls it first.
pub fn kernels_from_environment() {
    if std::env::var_os(cellsim_forces::simd::BASELINE_ENV).is_some() {
        cellsim_forces::simd::set_kernels(cellsim_forces::simd::Kernels::Baseline);
    }
}

/// A confluent monolayer of `n x n` inflated cells on a square grid of spacing 1.8 in the
/// 1.8-thick slab. The pressure is held at 65 (free radius about 0.91), so neighbours press into
/// each other, and strong adhesion (k_A = 2000) keeps the sheet together: every cell touches its
/// four neighbours. Division is off so the state stays comparable; every other term of the model
/// (bonds, angles, pressure, contacts, friction, drag, walls, noise) is on.
pub fn monolayer(n: usize) -> Config {
    let mut c = Config::default();
    c.layout.kind = cellsim_sim::config::LayoutKind::Grid;
    c.layout.nx = n;
    c.layout.ny = n;
    c.layout.spacing = 1.8;
    c.layout.scale = 1.5;
    c.division.enabled = false;
    c.growth.min_pressure = 65.0;
    c.growth.pressure_growth = 0.0;
    c.contact.attraction_stiffness = 2000.0;
    c
}

/// A monolayer after `settle` steps, ready to be timed.
pub fn settled_monolayer(n: usize, settle: u64) -> Simulation {
    let mut s = Simulation::new(monolayer(n));
    for _ in 0..settle {
        s.step();
    }
    s
}

/// Heap bytes per node held by the state and the force field's caches.
pub fn bytes_per_node(sim: &Simulation) -> f64 {
    (sim.dynamics().heap_bytes() + sim.field().heap_bytes()) as f64 / sim.nodes().len() as f64
}

/// Total and steal jiffies of all CPUs so far (`/proc/stat`), where the system reports them.
pub fn cpu_jiffies() -> Option<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let fields: Vec<u64> = stat
        .lines()
        .next()?
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().ok())
        .collect::<Option<_>>()?;
    Some((fields.iter().sum(), *fields.get(7)?))
}

/// The value given after a command-line flag, parsed as a positive number: `None` when it is
/// missing, not a number of type `T`, or not above zero (NaN included).
pub fn positive_value<T>(value: Option<String>) -> Option<T>
where
    T: std::str::FromStr + PartialOrd + Default,
{
    value?.parse::<T>().ok().filter(|v| *v > T::default())
}
