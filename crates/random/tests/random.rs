//! Counter-based random numbers: statistics, keying, and a golden value.

use cellsim_random::{Purpose, gaussian_pair, ln_unit, node_noise, sin_cos_turns, stream, uniform};

#[test]
fn node_noise_is_standard_normal_times_sigma() {
    let sigma = 0.5;
    let (mut s1, mut s2, mut s4, mut n) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut fx, mut fy, mut fz) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
    for step in 0..200 {
        node_noise(9, step, 3, sigma, &mut fx, &mut fy, &mut fz);
        for v in fx.iter().chain(&fy).chain(&fz) {
            let u = v / sigma;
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

/// Golden values: the first numbers of the node-noise stream for seed 1, step 1, cell 0. A change
/// here changes every trajectory; update only on purpose.
#[test]
fn golden_first_noise_values() {
    let mut r = stream(1, Purpose::NodeNoise, 1, 0);
    let (g1, g2) = gaussian_pair(&mut r);
    let (mut a, mut b, mut c) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
    node_noise(1, 1, 0, 1.0, &mut a, &mut b, &mut c);
    assert!((a[0] - g1).abs() < 1e-14 && (b[0] - g2).abs() < 1e-14);
    let golden = [g1.to_bits(), g2.to_bits()];
    assert_eq!(golden, GOLDEN, "first values {g1} {g2}");
}

const GOLDEN: [u64; 2] = [0x4008_fb70_d05c_0789, 0x3ff1_61ae_529b_83fe];

/// The fast logarithm against `f64::ln` on (0, 1]: within 4 units in the last place.
#[test]
fn fast_log_matches_library_log() {
    let mut r = stream(7, Purpose::NodeNoise, 3, 0);
    let mut worst = 0.0f64;
    let mut check = |u: f64| {
        let (a, b) = (ln_unit(u), u.ln());
        let ulps = (a - b).abs() / (b.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
        worst = worst.max(ulps);
    };
    for _ in 0..200_000 {
        check(1.0 - uniform(&mut r));
    }
    for u in [
        1.0,
        0.5,
        2f64.powi(-53),
        1.0 - 2f64.powi(-53),
        std::f64::consts::FRAC_1_SQRT_2,
    ] {
        check(u);
    }
    assert_eq!(ln_unit(1.0), 0.0);
    assert!(worst <= 4.0, "worst {worst} ulp");
}

/// The fast `(sin, cos)` of `2 pi u` against the library's on [0, 1): within 1e-15 absolute (the
/// library's own argument `TAU * u` is rounded, an error of up to 4e-16 near `u = 1`).
#[test]
fn fast_sin_cos_matches_library() {
    let mut r = stream(8, Purpose::NodeNoise, 3, 0);
    let mut worst = 0.0f64;
    let mut check = |u: f64| {
        let (s, c) = sin_cos_turns(u);
        let (s0, c0) = (std::f64::consts::TAU * u).sin_cos();
        worst = worst.max((s - s0).abs()).max((c - c0).abs());
    };
    for _ in 0..200_000 {
        check(uniform(&mut r));
    }
    for k in 0..64 {
        check(k as f64 / 64.0);
        check(k as f64 / 64.0 + 1e-9);
    }
    check(1.0 - 2f64.powi(-53));
    assert!(worst < 1e-15, "worst {worst:e}");
}

/// `node_noise` (fast transform) against the reference `gaussian_pair` on the same stream, for
/// several cells and steps: every number within 1e-14 (normals reach about 6).
#[test]
fn node_noise_matches_reference_box_muller() {
    for (step, id) in [(1u64, 0u64), (2, 5), (1000, 123_456)] {
        let (mut a, mut b, mut c) = (vec![0.0; 180], vec![0.0; 180], vec![0.0; 180]);
        node_noise(3, step, id, 1.0, &mut a, &mut b, &mut c);
        let mut rng = stream(3, Purpose::NodeNoise, step, id as u128 * 180 * 8);
        let mut want = Vec::new();
        while want.len() < 540 {
            let (g1, g2) = gaussian_pair(&mut rng);
            want.extend([g1, g2]);
        }
        for i in 0..180 {
            for (k, got) in [a[i], b[i], c[i]].into_iter().enumerate() {
                let w = want[3 * i + k];
                assert!(
                    (got - w).abs() < 1e-14,
                    "step {step} id {id} node {i}: {got} vs {w}"
                );
            }
        }
    }
}

/// The fast pair uses the same uniforms as the reference: its inputs agree bit for bit, and
/// `uniform` itself is `(w >> 11) 2^-53`.
#[test]
fn fast_pair_takes_the_reference_uniforms() {
    use cellsim_random::gaussian_pair_fast;
    for (w1, w2) in [
        (0u64, 0u64),
        (u64::MAX, u64::MAX),
        (1 << 11, 3 << 11),
        (0x0123_4567_89ab_cdef, 0xfedc_ba98_7654_3210),
    ] {
        let (a, b) = gaussian_pair_fast(w1, w2);
        let u1 = 1.0 - (w1 >> 11) as f64 / (1u64 << 53) as f64;
        let u2 = (w2 >> 11) as f64 / (1u64 << 53) as f64;
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        assert!(
            (a - r * c).abs() <= 1e-14 * r.max(1.0) && (b - r * s).abs() <= 1e-14 * r.max(1.0),
            "{w1:x} {w2:x}"
        );
    }
}
