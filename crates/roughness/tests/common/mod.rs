//! Growth models with known exponents, generated with fixed seeds.
#![allow(dead_code)]

use cellsim_roughness::{FrontEnsemble, Geometry, PointEnsemble, PointSnapshot, Snapshot};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use rustfft::{FftPlanner, num_complex::Complex64};

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn uniform(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

pub fn gauss(r: &mut ChaCha8Rng) -> f64 {
    let u1 = uniform(r).max(1e-300);
    let u2 = uniform(r);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

pub fn below(r: &mut ChaCha8Rng, n: usize) -> usize {
    (((r.next_u64() >> 32) * n as u64) >> 32) as usize
}

/// Integer times roughly log-spaced from 1 to tmax (per_decade per decade).
pub fn log_times(tmax: usize, per_decade: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..=((tmax as f64).log10() * per_decade as f64).round() as usize)
        .map(|i| 10f64.powf(i as f64 / per_decade as f64).round() as usize)
        .filter(|&t| t <= tmax)
        .collect();
    v.dedup();
    v
}

fn ensemble(l: usize, times: &[usize], runs: Vec<Vec<Vec<f64>>>) -> FrontEnsemble {
    // runs[r][ti] -> front
    let labels = (0..runs.len()).map(|r| r.to_string()).collect();
    let snaps = times
        .iter()
        .enumerate()
        .map(|(ti, &t)| Snapshot {
            t: t as f64,
            origin: 0.0,
            step: 1.0,
            fronts: runs.iter().map(|r| r[ti].clone()).collect(),
        })
        .collect();
    let _ = l;
    FrontEnsemble::new(Geometry::Linear, true, labels, snaps).unwrap()
}

/// Random deposition: beta = 1/2 exactly.
pub fn random_deposition(l: usize, tmax: usize, nruns: usize, seed: u64) -> FrontEnsemble {
    let times = log_times(tmax, 8);
    let runs = (0..nruns)
        .map(|r| {
            let mut g = rng(seed + r as u64);
            let mut h = vec![0.0; l];
            let mut out = Vec::new();
            let mut t = 0;
            for &tt in &times {
                while t < tt {
                    for _ in 0..l {
                        h[below(&mut g, l)] += 1.0;
                    }
                    t += 1;
                }
                out.push(h.clone());
            }
            out
        })
        .collect();
    ensemble(l, &times, runs)
}

/// Discretised Edwards–Wilkinson equation dh/dt = nu lap h + eta,
/// <eta eta> = 2 D delta: beta = 1/4.
pub fn edwards_wilkinson(l: usize, tmax: usize, nruns: usize, seed: u64) -> FrontEnsemble {
    let dt: f64 = 0.2;
    let times = log_times(tmax, 8);
    let runs = (0..nruns)
        .map(|r| {
            let mut g = rng(seed + r as u64);
            let mut h = vec![0.0; l];
            let mut nh = vec![0.0; l];
            let mut out = Vec::new();
            let mut step = 0usize;
            let amp = (2.0 * 0.5 * dt).sqrt();
            for &tt in &times {
                while (step as f64) * dt < tt as f64 - 1e-9 {
                    for i in 0..l {
                        let lap = h[(i + 1) % l] + h[(i + l - 1) % l] - 2.0 * h[i];
                        nh[i] = h[i] + dt * lap + amp * gauss(&mut g);
                    }
                    std::mem::swap(&mut h, &mut nh);
                    step += 1;
                }
                out.push(h.clone());
            }
            out
        })
        .collect();
    ensemble(l, &times, runs)
}

/// Kim–Kosterlitz restricted solid-on-solid model (KPZ class).
pub fn rsos(l: usize, tmax: usize, nruns: usize, seed: u64) -> FrontEnsemble {
    let times = log_times(tmax, 8);
    let runs = (0..nruns)
        .map(|r| {
            let mut g = rng(seed + r as u64);
            let mut h = vec![0i64; l];
            let mut out = Vec::new();
            let mut t = 0;
            for &tt in &times {
                while t < tt {
                    for _ in 0..l {
                        let i = below(&mut g, l);
                        let hn = h[i] + 1;
                        if (hn - h[(i + 1) % l]).abs() <= 1 && (hn - h[(i + l - 1) % l]).abs() <= 1
                        {
                            h[i] = hn;
                        }
                    }
                    t += 1;
                }
                out.push(h.iter().map(|&v| v as f64).collect());
            }
            out
        })
        .collect();
    ensemble(l, &times, runs)
}

/// Periodic Gaussian self-affine profiles with S(k) ~ k^-(2H+1).
pub fn self_affine(l: usize, hurst: f64, nruns: usize, seed: u64) -> FrontEnsemble {
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_inverse(l);
    let fronts = (0..nruns)
        .map(|r| {
            let mut g = rng(seed + r as u64);
            let mut buf = vec![Complex64::new(0.0, 0.0); l];
            for m in 1..l / 2 {
                let k = std::f64::consts::TAU * m as f64 / l as f64;
                let amp = k.powf(-(2.0 * hurst + 1.0) / 2.0) / 2f64.sqrt();
                let c = Complex64::new(amp * gauss(&mut g), amp * gauss(&mut g));
                buf[m] = c;
                buf[l - m] = c.conj();
            }
            fft.process(&mut buf);
            buf.iter()
                .map(|c| c.re / (l as f64).sqrt())
                .collect::<Vec<f64>>()
        })
        .collect();
    let labels = (0..nruns).map(|r| r.to_string()).collect();
    FrontEnsemble::new(
        Geometry::Linear,
        true,
        labels,
        vec![Snapshot {
            t: 1.0,
            origin: 0.0,
            step: 1.0,
            fronts,
        }],
    )
    .unwrap()
}

/// On-lattice diffusion-limited aggregation of `n` particles from a seed at
/// the origin (walkers launched on a circle outside the cluster, long
/// excursions shortened by jumps on circles that do not reach the cluster).
pub fn dla(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let size = 1024i64;
    let half = size / 2;
    let mut occ = vec![false; (size * size) as usize];
    let id = |x: i64, y: i64| ((y + half) * size + (x + half)) as usize;
    occ[id(0, 0)] = true;
    let mut pts = vec![[0.0, 0.0]];
    let mut rmax: f64 = 0.0;
    let mut g = rng(seed);
    while pts.len() < n {
        let a = std::f64::consts::TAU * uniform(&mut g);
        let r0 = rmax + 5.0;
        let (mut x, mut y) = ((r0 * a.cos()).round() as i64, (r0 * a.sin()).round() as i64);
        loop {
            let d = ((x * x + y * y) as f64).sqrt();
            if d > 3.0 * rmax + 50.0 || d > (half - 4) as f64 {
                let a = std::f64::consts::TAU * uniform(&mut g);
                x = (r0 * a.cos()).round() as i64;
                y = (r0 * a.sin()).round() as i64;
                continue;
            }
            if d > rmax + 8.0 {
                let j = d - rmax - 5.0;
                let a = std::f64::consts::TAU * uniform(&mut g);
                x += (j * a.cos()).round() as i64;
                y += (j * a.sin()).round() as i64;
                continue;
            }
            match g.next_u32() & 3 {
                0 => x += 1,
                1 => x -= 1,
                2 => y += 1,
                _ => y -= 1,
            }
            if occ[id(x + 1, y)] || occ[id(x - 1, y)] || occ[id(x, y + 1)] || occ[id(x, y - 1)] {
                if !occ[id(x, y)] {
                    occ[id(x, y)] = true;
                    pts.push([x as f64, y as f64]);
                    rmax = rmax.max(((x * x + y * y) as f64).sqrt());
                }
                break;
            }
        }
    }
    pts
}

/// Lattice points of a filled disk of radius r centred at c.
pub fn disk(r: f64, c: [f64; 2]) -> Vec<[f64; 2]> {
    let ri = r.ceil() as i64 + 1;
    let mut v = Vec::new();
    for i in -ri..=ri {
        for j in -ri..=ri {
            let (x, y) = (i as f64, j as f64);
            if (x - c[0]).powi(2) + (y - c[1]).powi(2) <= r * r {
                v.push([x, y]);
            }
        }
    }
    v
}

pub fn single_time_points(sets: Vec<Vec<[f64; 2]>>, t: f64) -> PointEnsemble {
    PointEnsemble {
        runs: (0..sets.len()).map(|r| r.to_string()).collect(),
        snapshots: vec![PointSnapshot { t, points: sets }],
    }
}
