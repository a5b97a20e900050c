//! The integrator's noise: the wide (AVX2 + FMA) build of the transform that `CounterNoise`
//! picks at run time gives the bits of the baseline build, which this test binary compiles when
//! it calls `cellsim_random::node_noise` directly.

use cellsim_integrator::{CounterNoise, NoiseSource};

#[test]
fn dispatched_noise_has_the_baseline_bits() {
    let noise = CounterNoise {
        sigma: 1e-3,
        seed: 11,
    };
    for (step, id) in [(1u64, 0u64), (7, 3), (90_000, 4_321)] {
        let mut wide = [[0.0; 180]; 3];
        let mut base = [[0.0; 180]; 3];
        let [x, y, z] = &mut wide;
        noise.fill(step, id, x, y, z);
        let [x, y, z] = &mut base;
        cellsim_random::node_noise(11, step, id, 1e-3, x, y, z);
        let bits =
            |f: &[[f32; 180]; 3]| -> Vec<u32> { f.iter().flatten().map(|v| v.to_bits()).collect() };
        assert_eq!(bits(&wide), bits(&base), "step {step}, cell {id}");
        assert!(wide[0].iter().any(|v| *v != 0.0));
    }
}
