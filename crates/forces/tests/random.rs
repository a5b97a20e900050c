//! Counter-based random numbers: statistics, keying, and a golden value.

use cellsim_forces::random::{Purpose, gaussian_pair, node_noise, stream, uniform};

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
    assert_eq!((a[0], b[0]), (g1, g2));
    let golden = [g1.to_bits(), g2.to_bits()];
    assert_eq!(golden, GOLDEN, "first values {g1} {g2}");
}

const GOLDEN: [u64; 2] = [0x4008_fb70_d05c_0789, 0x3ff1_61ae_529b_83fe];
