//! Counter-based random numbers: every draw is a pure function of
//! (seed, purpose, step, stable id), so results never depend on thread count or call order.
//!
//! A ChaCha8 generator is keyed by the seed and a purpose tag; its stream is the step number and
//! its word position is derived from the stable id. Gaussian numbers use the Box–Muller
//! transform on 53-bit uniforms.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// What a random stream is for; each purpose gets an independent key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Per-node random force of the integrator.
    NodeNoise = 1,
    /// Division-plane orientation.
    DivisionPlane = 2,
    /// Initial placement of cells.
    Placement = 3,
    /// Placement of pinned cells.
    Pinning = 4,
    /// Seeds of ensemble replicates.
    Replicate = 5,
}

/// Number of 32-bit words reserved per node per step in the node-noise stream (a cell of `n`
/// nodes uses `3n/2` of its `4n` reserved u64 draws).
pub const WORDS_PER_NODE: u128 = 8;

/// A generator for (seed, purpose, step) positioned at 32-bit word `word`.
pub fn stream(seed: u64, purpose: Purpose, step: u64, word: u128) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&(purpose as u64).to_le_bytes());
    key[16..24].copy_from_slice(b"cellsim\0");
    let mut rng = ChaCha8Rng::from_seed(key);
    rng.set_stream(step);
    rng.set_word_pos(word);
    rng
}

/// A uniform number in [0, 1) with 53 random bits.
#[inline]
pub fn uniform(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Two independent standard normal numbers (Box–Muller) from two uniforms.
#[inline]
pub fn gaussian_pair(rng: &mut impl RngCore) -> (f64, f64) {
    // 1 - u lies in (0, 1], so the logarithm is finite.
    let u1 = 1.0 - uniform(rng);
    let u2 = uniform(rng);
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
}

/// Fills `fx, fy, fz` (the nodes of one cell) with `sigma * N(0,1)` for the cell with stable id
/// `cell_id` at `step`. The cell's `3 n` normal numbers come from consecutive Box–Muller pairs in
/// node-major order (x, y, z of node 0, then node 1, ...), read from the words
/// `[cell_id * n * 8, (cell_id + 1) * n * 8)` of the step's stream (`n` = nodes per cell), so
/// they depend only on (seed, step, cell id).
pub fn node_noise(
    seed: u64,
    step: u64,
    cell_id: u64,
    sigma: f64,
    fx: &mut [f64],
    fy: &mut [f64],
    fz: &mut [f64],
) {
    let nodes = fx.len();
    let mut rng = stream(
        seed,
        Purpose::NodeNoise,
        step,
        cell_id as u128 * nodes as u128 * WORDS_PER_NODE,
    );
    let mut k = 0;
    let total = 3 * nodes;
    let mut put = |k: usize, v: f64| {
        let (i, c) = (k / 3, k % 3);
        match c {
            0 => fx[i] = sigma * v,
            1 => fy[i] = sigma * v,
            _ => fz[i] = sigma * v,
        }
    };
    while k < total {
        let (a, b) = gaussian_pair(&mut rng);
        put(k, a);
        if k + 1 < total {
            put(k + 1, b);
        }
        k += 2;
    }
}
