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
//! let (mut fx, mut fy, mut fz) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
//! node_noise(1, 12, 3, 0.001, &mut fx, &mut fy, &mut fz);
//! assert!(fx.iter().all(|v| v.abs() < 0.01));
//! ```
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

/// `(-1)^k / (2k+1)!` for k = 1..8: the Taylor coefficients of `sin` after `x` (on `|x| <= pi/4`
/// the first left out, `x^19 / 19!`, is below 1e-19).
const SIN: [f64; 8] = [
    -1.666_666_666_666_666_6e-1,
    8.333_333_333_333_333e-3,
    -1.984_126_984_126_984e-4,
    2.755_731_922_398_589_3e-6,
    -2.505_210_838_544_172e-8,
    1.605_904_383_682_161_3e-10,
    -7.647_163_731_819_816e-13,
    2.811_457_254_345_520_6e-15,
];

/// `(-1)^k / (2k)!` for k = 1..8: the Taylor coefficients of `cos` after 1 (on `|x| <= pi/4` the
/// first left out, `x^18 / 18!`, is below 3e-18, a fortieth of a unit in the last place of
/// `cos x >= 0.7`).
const COS: [f64; 8] = [
    -0.5,
    4.166_666_666_666_666_4e-2,
    -1.388_888_888_888_889e-3,
    2.480_158_730_158_73e-5,
    -2.755_731_922_398_589e-7,
    2.087_675_698_786_81e-9,
    -1.147_074_559_772_972_5e-11,
    4.779_477_332_387_385e-14,
];

/// `2 / (2k+1)` for k = 1..10: `ln(m) = 2 atanh(s) = 2 s + s^3 (2/3 + 2/5 s^2 + ...)` (for
/// `|s| <= 0.1716` the first term left out is below 1e-18 of `2 s`).
const ATANH2: [f64; 10] = [
    6.666_666_666_666_666e-1,
    4e-1,
    2.857_142_857_142_857e-1,
    2.222_222_222_222_222e-1,
    1.818_181_818_181_818_2e-1,
    1.538_461_538_461_538_5e-1,
    1.333_333_333_333_333_3e-1,
    1.176_470_588_235_294_1e-1,
    1.052_631_578_947_368_4e-1,
    9.523_809_523_809_523e-2,
];

/// `ln 2` split so that `e * LN2_HI` is exact for any binary exponent `e`.
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;

#[inline(always)]
fn horner(x: f64, c: &[f64]) -> f64 {
    let mut p = 0.0f64;
    for &k in c.iter().rev() {
        p = p.mul_add(x, k);
    }
    p
}

/// `2^52` as a float: or-ed into the exponent bits, it turns an integer below `2^52` into
/// `2^52 + i`.
const TWO52: f64 = 4_503_599_627_370_496.0;

/// The float `i + 0.0` for an integer `i < 2^52`, exactly, with integer operations only (so
/// that loops over many values vectorise: there is no packed integer-to-float conversion
/// before AVX-512).
#[inline(always)]
fn small_int_to_f64(i: u64) -> f64 {
    f64::from_bits(TWO52.to_bits() | i) - TWO52
}

/// A uniform number in [0, 1) with 53 random bits from one word: the value of [`uniform`], built
/// without an integer-to-float conversion.
#[inline(always)]
fn unit_53(w: u64) -> f64 {
    let top = small_int_to_f64(w >> 12);
    let low = f64::from_bits(((w >> 11) & 1).wrapping_neg() & 1.0f64.to_bits());
    (2.0 * top + low) * (1.0 / (1u64 << 53) as f64)
}

/// Natural logarithm of `u` in `(0, 1]` (positive, normal numbers), branch-free: `u = m 2^e`
/// with `m` in `[sqrt(1/2), sqrt(2))`, `ln m` by the `atanh` series (|s| <= 0.1716, truncation
/// below 1e-18). Agrees with `f64::ln` to a few units in the last place.
#[inline(always)]
pub fn ln_unit(u: f64) -> f64 {
    let bits = u.to_bits();
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 1.0f64.to_bits());
    let big = m > std::f64::consts::SQRT_2;
    let m = if big { 0.5 * m } else { m };
    let e = small_int_to_f64(((bits >> 52) & 0x7ff) + u64::from(big)) - 1023.0;
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let s2 = s * s;
    let lnm = (s * s2).mul_add(horner(s2, &ATANH2), 2.0 * s);
    e.mul_add(LN2_HI, e.mul_add(LN2_LO, lnm))
}

/// `(sin, cos)` of `2 pi u` for `u` in `[0, 1)`, branch-free: `4u = q + f` exactly with integer
/// `q` (rounded by adding `1.5 * 2^52`) and `|f| <= 1/2`, Taylor polynomials on
/// `|(pi/2) f| <= pi/4` (truncation below 3e-18), then the quadrant's rotation by swapping and
/// sign bits. Agrees with `f64::sin_cos(TAU * u)` to a few units in the last place.
#[inline(always)]
pub fn sin_cos_turns(u: f64) -> (f64, f64) {
    const ROUND: f64 = 1.5 * TWO52;
    let v = 4.0 * u;
    let t = v + ROUND;
    let q = t.to_bits();
    let x = (v - (t - ROUND)) * std::f64::consts::FRAC_PI_2;
    let x2 = x * x;
    let s = (x * x2).mul_add(horner(x2, &SIN), x);
    let c = x2.mul_add(horner(x2, &COS), 1.0);
    let odd = q & 1 != 0;
    let (s, c) = if odd { (c, s) } else { (s, c) };
    let sign_s = (q & 2) << 62;
    let sign_c = ((q ^ (q >> 1)) & 1) << 63;
    (
        f64::from_bits(s.to_bits() ^ sign_s),
        f64::from_bits(c.to_bits() ^ sign_c),
    )
}

/// The pair of [`gaussian_pair`] from the same two words, with [`ln_unit`] and
/// [`sin_cos_turns`] in place of the library's `ln` and `sin_cos`: equal to it within a few
/// units in the last place (tested), and free of calls and branches, so that a block of pairs
/// vectorises.
#[inline(always)]
pub fn gaussian_pair_fast(w1: u64, w2: u64) -> (f64, f64) {
    let u1 = 1.0 - unit_53(w1);
    let u2 = unit_53(w2);
    let r = (-2.0 * ln_unit(u1)).sqrt();
    let (s, c) = sin_cos_turns(u2);
    (r * c, r * s)
}

/// Fills `fx, fy, fz` (the nodes of one cell) with `sigma * N(0,1)` for the cell with stable id
/// `cell_id` at `step`. The cell's `3 n` normal numbers come from consecutive Box–Muller pairs in
/// node-major order (x, y, z of node 0, then node 1, ...), read from the words
/// `[cell_id * n * 8, (cell_id + 1) * n * 8)` of the step's stream (`n` = nodes per cell), so
/// they depend only on (seed, step, cell id). The transform is [`gaussian_pair_fast`].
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
    // Blocks of BLOCK pairs (64 nodes): draw the words, transform, then write x, y, z. The
    // words are the keystream's consecutive little-endian u64s (the word position is even, so
    // `fill_bytes` yields what successive `next_u64` calls would).
    const BLOCK: usize = 96;
    let total = 3 * nodes;
    let mut bytes = [0u8; 16 * BLOCK];
    let mut normals = [0.0f64; 2 * BLOCK];
    let mut k0 = 0;
    while k0 < total {
        let pairs = (total - k0).div_ceil(2).min(BLOCK);
        rng.fill_bytes(&mut bytes[..16 * pairs]);
        let word = |w: usize| {
            let b: [u8; 8] = bytes[8 * w..8 * w + 8].try_into().expect("8 bytes");
            u64::from_le_bytes(b)
        };
        for j in 0..pairs {
            let (a, b) = gaussian_pair_fast(word(2 * j), word(2 * j + 1));
            normals[2 * j] = sigma * a;
            normals[2 * j + 1] = sigma * b;
        }
        let n = (2 * pairs).min(total - k0);
        // Blocks hold whole nodes: 2 * BLOCK and the total 3 n are multiples of 3.
        let first = k0 / 3;
        for (i, v) in normals[..n].chunks_exact(3).enumerate() {
            fx[first + i] = v[0];
            fy[first + i] = v[1];
            fz[first + i] = v[2];
        }
        k0 += n;
    }
}
