//! Counter-based random numbers: statistics, keying, and a golden value.

use cellsim_random::{
    Purpose, gaussian_pair_f32, ln_unit_f32, node_noise, sin_cos_turns_f32, stream, uniform,
};
use rand_core::RngCore;

#[test]
fn node_noise_is_standard_normal_times_sigma() {
    let sigma = 0.5;
    let (mut s1, mut s2, mut s4, mut n) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut fx, mut fy, mut fz) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
    for step in 0..200 {
        node_noise(9, step, 3, sigma, &mut fx, &mut fy, &mut fz);
        for v in fx.iter().chain(&fy).chain(&fz) {
            let u = f64::from(*v) / sigma;
            s1 += u;
            s2 += u * u;
            s4 += u * u * u * u;
            n += 1.0;
        }
    }
    let (mean, var, kurt) = (s1 / n, s2 / n, s4 / n);
    // n = 108,000: standard errors 0.003 (mean), 0.0043 (variance), 0.03 (fourth moment 3).
    assert!(mean.abs() < 0.015, "mean {mean}");
    assert!((var - 1.0).abs() < 0.02, "variance {var}");
    assert!((kurt - 3.0).abs() < 0.15, "fourth moment {kurt}");
}

#[test]
fn noise_depends_only_on_seed_step_and_cell_id() {
    let draw = |seed, step, id| {
        let (mut a, mut b, mut c) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
        node_noise(seed, step, id, 1.0, &mut a, &mut b, &mut c);
        (a, b, c)
    };
    assert_eq!(draw(1, 5, 7), draw(1, 5, 7));
    assert_ne!(draw(1, 5, 7).0, draw(1, 5, 8).0);
    assert_ne!(draw(1, 5, 7).0, draw(1, 6, 7).0);
    assert_ne!(draw(1, 5, 7).0, draw(2, 5, 7).0);
    // Neighbouring cells read disjoint words: no number of cell 7 reappears in cell 8.
    let (a, _, _) = draw(1, 5, 7);
    let (b, _, _) = draw(1, 5, 8);
    assert!(a.iter().all(|x| !b.contains(x)));
}

#[test]
fn purposes_are_independent_streams() {
    let mut a = stream(1, Purpose::NodeNoise, 0, 0);
    let mut b = stream(1, Purpose::DivisionPlane, 0, 0);
    let ua: Vec<f64> = (0..8).map(|_| uniform(&mut a)).collect();
    let ub: Vec<f64> = (0..8).map(|_| uniform(&mut b)).collect();
    assert_ne!(ua, ub);
    assert!(ua.iter().all(|u| (0.0..1.0).contains(u)));
}

/// The words of the node-noise stream at (seed, step) for the cell with stable id `id`: the
/// first `3 * 180` 32-bit words of its reserved range.
fn cell_words(seed: u64, step: u64, id: u64) -> Vec<u32> {
    let mut r = stream(seed, Purpose::NodeNoise, step, id as u128 * 180 * 8);
    (0..540).map(|_| r.next_u32()).collect()
}

/// The Box–Muller pair of two words in double precision, from the same uniforms as
/// `gaussian_pair_f32` (the radius's `u1` rounded to single precision as there).
fn reference_pair(w1: u32, w2: u32) -> (f64, f64) {
    let u1 = f64::from(((w1 >> 1) as f32 + 0.5) * 2f32.powi(-31));
    let u2 = f64::from(w2 >> 8) * 2f64.powi(-24);
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
}

/// Golden values: the first numbers of the node noise for seed 1, step 1, cell 0. A change
/// here changes every trajectory; update only on purpose.
#[test]
fn golden_first_noise_values() {
    let (mut a, mut b, mut c) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
    node_noise(1, 1, 0, 1.0, &mut a, &mut b, &mut c);
    let w = cell_words(1, 1, 0);
    let (g1, g2) = gaussian_pair_f32(w[0], w[1]);
    assert_eq!((a[0], b[0]), (g1, g2));
    let golden = [g1.to_bits(), g2.to_bits(), c[179].to_bits()];
    assert_eq!(golden, GOLDEN, "first values {g1} {g2}, last {}", c[179]);
}

const GOLDEN: [u32; 3] = [0x3fa7_74f5, 0xbd0e_669a, 0x3e43_ff77];

/// Units in the last place of an `f32` of magnitude `b`, the smallest normal for 0.
fn ulps_f32(a: f64, b: f64) -> f64 {
    (a - b).abs() / (b.abs() * f64::from(f32::EPSILON)).max(f64::from(f32::MIN_POSITIVE))
}

/// The single-precision logarithm against `f64::ln` on (0, 1]: within 2 units in the last place
/// of an `f32`, and exactly 0 at 1.
#[test]
fn fast_log_matches_library_log() {
    let mut r = stream(7, Purpose::NodeNoise, 3, 0);
    let mut worst = 0.0f64;
    let mut check = |u: f32| {
        let (a, b) = (ln_unit_f32(u), f64::from(u).ln());
        worst = worst.max(ulps_f32(f64::from(a), b));
    };
    for _ in 0..200_000 {
        check(((r.next_u32() >> 1) as f32 + 0.5) * 2f32.powi(-31));
    }
    for u in [
        1.0,
        0.5,
        2f32.powi(-32),
        1.0 - 2f32.powi(-24),
        std::f32::consts::FRAC_1_SQRT_2,
        std::f32::consts::SQRT_2 / 2.0 + f32::EPSILON,
    ] {
        check(u);
    }
    assert_eq!(ln_unit_f32(1.0), 0.0);
    assert!(worst <= 2.0, "worst {worst} ulp");
}

/// The single-precision `(sin, cos)` of `2 pi u` against the library's in double precision on
/// [0, 1): within 1.5e-7 absolute (a unit in the last place of an `f32` below 1 is up to 6e-8).
#[test]
fn fast_sin_cos_matches_library() {
    let mut r = stream(8, Purpose::NodeNoise, 3, 0);
    let mut worst = 0.0f64;
    let mut check = |u: f32| {
        let (s, c) = sin_cos_turns_f32(u);
        let (s0, c0) = (std::f64::consts::TAU * f64::from(u)).sin_cos();
        worst = worst
            .max((f64::from(s) - s0).abs())
            .max((f64::from(c) - c0).abs());
    };
    for _ in 0..200_000 {
        check((r.next_u32() >> 8) as f32 * 2f32.powi(-24));
    }
    for k in 0..64 {
        check(k as f32 / 64.0);
        check(k as f32 / 64.0 + 2f32.powi(-24));
    }
    check(1.0 - 2f32.powi(-24));
    assert!(worst < 1.5e-7, "worst {worst:e}");
}

/// `node_noise` against the Box–Muller pair in double precision on the same words, for several
/// cells and steps: every number within 1e-6 of the radius (normals reach about 6), in node-major
/// order, and each the `f32` widened and times sigma.
#[test]
fn node_noise_matches_reference_box_muller() {
    let sigma = 0.25;
    let mut worst = 0.0f64;
    for (step, id) in [(1u64, 0u64), (2, 5), (1000, 123_456)] {
        let (mut a, mut b, mut c) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
        node_noise(3, step, id, sigma, &mut a, &mut b, &mut c);
        let w = cell_words(3, step, id);
        let mut want = Vec::new();
        let mut fast = Vec::new();
        for p in w.chunks_exact(2) {
            let (g1, g2) = reference_pair(p[0], p[1]);
            want.extend([g1, g2]);
            let (f1, f2) = gaussian_pair_f32(p[0], p[1]);
            fast.extend([f1, f2]);
        }
        for i in 0..180 {
            for (k, got) in [a[i], b[i], c[i]].into_iter().enumerate() {
                let (w, f) = (want[3 * i + k], fast[3 * i + k]);
                assert_eq!(
                    got,
                    (sigma * f64::from(f)) as f32,
                    "step {step} id {id} node {i}"
                );
                let err = (f64::from(got) / sigma - w).abs() / w.abs().max(1.0);
                worst = worst.max(err);
            }
        }
    }
    assert!(worst < 1e-6, "worst relative error {worst:e}");
}

/// The extremes of the pair's uniforms: the largest word gives `u1 = 1` and a radius of 0, the
/// smallest the largest radius, `sqrt(64 ln 2) = 6.66` (`curand_normal`'s, from `2^-33`, is 6.76).
#[test]
fn fast_pair_extremes() {
    assert_eq!(gaussian_pair_f32(u32::MAX, 0), (0.0, 0.0));
    let (a, b) = gaussian_pair_f32(0, 0);
    let largest = (64.0 * std::f64::consts::LN_2).sqrt();
    assert!((f64::from(a) - largest).abs() < 1e-6 && b == 0.0, "{a} {b}");
    let (a, b) = gaussian_pair_f32(0, 1 << 30);
    assert!(
        a.abs() < 1e-6 && (f64::from(b) - largest).abs() < 1e-6,
        "{a} {b}"
    );
}
