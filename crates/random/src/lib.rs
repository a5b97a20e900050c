//! Counter-based random numbers: every draw is a pure function of
//! (seed, purpose, step, stable id), so results never depend on thread count or call order.
//!
//! ```
//! use cellsim_random::{Purpose, node_noise, stream, uniform};
//! // the same (seed, purpose, step, word) always gives the same numbers
//! let a = uniform(&mut stream(7, Purpose::Placement, 0, 0));
//! let b = uniform(&mut stream(7, Purpose::Placement, 0, 0));
//! assert_eq!(a, b);
//! // sigma N(0,1) for the 180 nodes of the cell with stable id 3 at step 12
//! let (mut fx, mut fy, mut fz) = (vec![0.0f32; 180], vec![0.0; 180], vec![0.0; 180]);
//! node_noise(1, 12, 3, 0.001, &mut fx, &mut fy, &mut fz);
//! assert!(fx.iter().all(|v| v.abs() < 0.01));
//! ```
//!
//! A ChaCha8 generator is keyed by the seed and a purpose tag; its stream is the step number and
//! its word position is derived from the stable id. Gaussian numbers use the Box–Muller
//! transform: [`gaussian_pair`] on 53-bit uniforms in double precision, and the node noise
//! [`gaussian_pair_f32`] on 32-bit words in single precision (the precision of CellSim3D's
//! `curand_normal`, at under half the cost).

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
    /// Whether a growing cell starts dying (apoptosis).
    Apoptosis = 6,
    /// The offset of an asymmetric division's plane from the centre.
    DivisionAsymmetry = 7,
}

/// Number of 32-bit words reserved per node per step in the node-noise stream (a cell of `n`
/// nodes uses `3n` of its `8n` reserved words).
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

/// `2 / (2k+1)` for k = 1..5, in single precision: the series `ln(m) = 2 atanh(s) = 2 s + s^3 (2/3 + 2/5 s^2 + ...)`
/// cut where it reaches the precision of an `f32` (for `|s| <= 0.1716` the first term left out is below 2e-9 of `2 s`).
const ATANH2_F32: [f32; 5] = [
    6.666_667e-1,
    4e-1,
    2.857_142_8e-1,
    2.222_222_2e-1,
    1.818_181_8e-1,
];

/// `(-1)^k / (2k+1)!` for k = 1..4 in single precision (on `|x| <= pi/4` the first left out,
/// `x^11 / 11!`, is below 2e-9).
const SIN_F32: [f32; 4] = [-1.666_666_7e-1, 8.333_333e-3, -1.984_127e-4, 2.755_732e-6];

/// `(-1)^k / (2k)!` for k = 1..5 in single precision (on `|x| <= pi/4` the first left out,
/// `x^12 / 12!`, is below 2e-10).
const COS_F32: [f32; 5] = [
    -0.5,
    4.166_666_8e-2,
    -1.388_888_9e-3,
    2.480_158_8e-5,
    -2.755_732e-7,
];

/// `ln 2` split so that `e * LN2_HI_F32` is exact for any exponent `|e| < 2^8`.
const LN2_HI_F32: f32 = 0.693_145_75;
const LN2_LO_F32: f32 = 1.428_606_8e-6;

#[inline(always)]
fn horner_f32(x: f32, c: &[f32]) -> f32 {
    let mut p = 0.0f32;
    for &k in c.iter().rev() {
        p = p.mul_add(x, k);
    }
    p
}

/// `2^23` as a float: or-ed into the exponent bits, it turns an integer below `2^23` into
/// `2^23 + i`.
const TWO23: f32 = 8_388_608.0;

/// Natural logarithm of `u` in `(0, 1]` (positive, normal numbers) in single precision,
/// branch-free: `u = m 2^e` with `m` in `[sqrt(1/2), sqrt(2))`, `ln m` by the `atanh` series
/// (`|s| <= 0.1716`). Agrees with `f32::ln` to a few units in the last place.
#[inline(always)]
pub fn ln_unit_f32(u: f32) -> f32 {
    let bits = u.to_bits();
    let m = f32::from_bits((bits & 0x007f_ffff) | 1.0f32.to_bits());
    let big = m > std::f32::consts::SQRT_2;
    let m = if big { 0.5 * m } else { m };
    let e = (f32::from_bits(TWO23.to_bits() | (((bits >> 23) & 0xff) + u32::from(big))) - TWO23)
        - 127.0;
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let s2 = s * s;
    let lnm = (s * s2).mul_add(horner_f32(s2, &ATANH2_F32), 2.0 * s);
    e.mul_add(LN2_HI_F32, e.mul_add(LN2_LO_F32, lnm))
}

/// `(sin, cos)` of `2 pi u` for `u` in `[0, 1)` in single precision, branch-free: `4u = q + f`
/// exactly with integer `q` (rounded by adding `1.5 * 2^23`) and `|f| <= 1/2`, Taylor
/// polynomials on `|(pi/2) f| <= pi/4`, then the quadrant's rotation by swapping and sign bits.
/// Agrees with `f64::sin_cos(TAU * u)` within a few units in the last place of an `f32`.
#[inline(always)]
pub fn sin_cos_turns_f32(u: f32) -> (f32, f32) {
    const ROUND: f32 = 1.5 * TWO23;
    let v = 4.0 * u;
    let t = v + ROUND;
    let q = t.to_bits();
    let x = (v - (t - ROUND)) * std::f32::consts::FRAC_PI_2;
    let x2 = x * x;
    let s = (x * x2).mul_add(horner_f32(x2, &SIN_F32), x);
    let c = x2.mul_add(horner_f32(x2, &COS_F32), 1.0);
    let odd = q & 1 != 0;
    let (s, c) = if odd { (c, s) } else { (s, c) };
    let sign_s = (q & 2) << 30;
    let sign_c = ((q ^ (q >> 1)) & 1) << 31;
    (
        f32::from_bits(s.to_bits() ^ sign_s),
        f32::from_bits(c.to_bits() ^ sign_c),
    )
}

/// Two independent standard normal numbers in single precision (Box–Muller, as CellSim3D's
/// `curand_normal`) from two 32-bit words, free of calls and branches so that a block of pairs
/// vectorises: the radius from `u1 = (floor(w1 / 2) + 1/2) 2^-31` in `(0, 1]` (the smallest
/// `2^-32`, so the radius reaches 6.66; `curand_normal`'s reaches 6.76), the angle from the top
/// 24 bits of `w2`, `u2 = floor(w2 / 2^8) 2^-24` in `[0, 1)`.
#[inline(always)]
pub fn gaussian_pair_f32(w1: u32, w2: u32) -> (f32, f32) {
    const SCALE: f32 = 1.0 / (1u64 << 31) as f32;
    let u1 = ((w1 >> 1) as i32 as f32 + 0.5) * SCALE;
    let u2 = (w2 >> 8) as i32 as f32 * (1.0 / (1u32 << 24) as f32);
    let r = (-2.0 * ln_unit_f32(u1)).sqrt();
    let (s, c) = sin_cos_turns_f32(u2);
    (r * c, r * s)
}

/// Fills `fx, fy, fz` (the nodes of one cell) with `sigma * N(0,1)` for the cell with stable id
/// `cell_id` at `step`. The cell's `3 n` normal numbers come from consecutive Box–Muller pairs in
/// node-major order (x, y, z of node 0, then node 1, ...), each pair from two 32-bit words, read
/// from the first `3 n` of the words `[cell_id * n * 8, (cell_id + 1) * n * 8)` of the step's
/// stream (`n` = nodes per cell), so they depend only on (seed, step, cell id). The transform is
/// [`gaussian_pair_f32`], in single precision as CellSim3D's `curand_normal`; each normal is
/// multiplied by `sigma` in double precision and the product rounded to the nearest `f32`.
///
/// `#[inline(always)]`, and free of calls, so that a caller compiling it for a wider
/// instruction set (the integrator's run-time AVX2 dispatch) gets the whole loop in that build;
/// every build computes the same bits.
#[inline(always)]
pub fn node_noise(
    seed: u64,
    step: u64,
    cell_id: u64,
    sigma: f64,
    fx: &mut [f32],
    fy: &mut [f32],
    fz: &mut [f32],
) {
    let nodes = fx.len();
    let mut rng = stream(
        seed,
        Purpose::NodeNoise,
        step,
        cell_id as u128 * nodes as u128 * WORDS_PER_NODE,
    );
    // Blocks of BLOCK pairs (64 nodes): draw the words, transform, then write x, y, z. The
    // words are the keystream's consecutive little-endian u32s.
    const BLOCK: usize = 96;
    let total = 3 * nodes;
    let mut bytes = [0u8; 8 * BLOCK];
    let mut normals = [0.0f32; 2 * BLOCK];
    let mut k0 = 0;
    while k0 < total {
        let pairs = (total - k0).div_ceil(2).min(BLOCK);
        rng.fill_bytes(&mut bytes[..8 * pairs]);
        let word = |w: usize| {
            let b: [u8; 4] = bytes[4 * w..4 * w + 4].try_into().expect("4 bytes");
            u32::from_le_bytes(b)
        };
        for j in 0..pairs {
            let (a, b) = gaussian_pair_f32(word(2 * j), word(2 * j + 1));
            normals[2 * j] = a;
            normals[2 * j + 1] = b;
        }
        let n = (2 * pairs).min(total - k0);
        // Blocks hold whole nodes: 2 * BLOCK and the total 3 n are multiples of 3.
        let first = k0 / 3;
        for (i, v) in normals[..n].chunks_exact(3).enumerate() {
            fx[first + i] = (sigma * f64::from(v[0])) as f32;
            fy[first + i] = (sigma * f64::from(v[1])) as f32;
            fz[first + i] = (sigma * f64::from(v[2])) as f32;
        }
        k0 += n;
    }
}
