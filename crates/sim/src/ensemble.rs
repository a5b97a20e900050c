//! Replicates of one configuration: seeds derived from a master seed.
//!
//! Replicate `k` of a configuration whose `run.seed` is the master seed runs with
//! [`replicate_seed`]`(master, k)`: a pure function drawn from the counter-based stream
//! `(master, Purpose::Replicate, 0)` at word `2 k`, so any replicate can be rerun alone (on a
//! cluster node, say) and gives the same result as inside the whole ensemble.

use cellsim_random::{Purpose, stream};
use rand_core::RngCore;

use crate::config::Config;

/// Seed of replicate `k` of an ensemble with master seed `master` (63 bits, so that it fits
/// TOML's signed integers).
pub fn replicate_seed(master: u64, k: u64) -> u64 {
    stream(master, Purpose::Replicate, 0, 2 * k as u128).next_u64() >> 1
}

/// The configuration of replicate `k`: `run.seed` replaced by [`replicate_seed`] of the
/// configuration's own seed (the master). The pins follow the replicate's seed, so every
/// replicate has its own disorder realisation, as in the paper.
pub fn replicate_config(master: &Config, k: u64) -> Config {
    let mut c = master.clone();
    c.run.seed = replicate_seed(master.run.seed, k);
    c
}
