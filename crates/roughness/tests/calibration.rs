//! Calibration of the reported errors: hundreds of small ensembles from generators whose
//! answers are known exactly, each analysed alone (10 runs, and 4 for the growth models). The
//! spread of the estimates from one ensemble to the next must match the mean reported error,
//! and the one-error intervals must cover the known value 68.3 % of the time whatever the
//! number of runs (the two-error ones as Student's t says), each within a few binomial standard
//! deviations. Reported errors are the jackknife's standard error widened by Student's t
//! factor; without it, one standard error covers 65.7 % with 10 runs and 60.9 % with 4.
//!
//! Known values are the large-ensemble limits of the estimators, computed from the exact
//! expected curves (the expectation of W^2(t), w^2(l), C(l) of each generator) by the same
//! straight-line fit over the same window points. For random deposition they are exactly
//! beta = 1/2 and v = 1; for the spectral profiles, alpha = H and the real-space values are
//! H up to the discreteness of the lattice; for Edwards–Wilkinson beta is 1/4 up to the lattice
//! correction of the window's early times.

mod common;

use cellsim_roughness::{
    AnalysisOptions, Estimate, FrontEnsemble, Geometry, Snapshot, analyze, student_factor,
};
use common::{gauss, rng};
use rand_chacha::ChaCha8Rng;
use rustfft::{FftPlanner, num_complex::Complex64};
use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::function::gamma::ln_gamma;
use std::f64::consts::TAU;

/// Sixteen log-spaced times from 1 to 1000.
fn times() -> Vec<f64> {
    (0..16).map(|i| 10f64.powf(3.0 * i as f64 / 15.0)).collect()
}

fn linear_ensemble(times: &[f64], runs: Vec<Vec<Vec<f64>>>) -> FrontEnsemble {
    let labels = (0..runs.len()).map(|r| r.to_string()).collect();
    let snaps = times
        .iter()
        .enumerate()
        .map(|(i, &t)| Snapshot {
            t,
            origin: 0.0,
            step: 1.0,
            fronts: runs.iter().map(|r| r[i].clone()).collect(),
        })
        .collect();
    FrontEnsemble::new(Geometry::Linear, true, labels, snaps).unwrap()
}

/// Random deposition in continuous form: every column an independent Brownian motion with unit
/// drift, h_i(t) = t + B_i(t). E W^2(t) = t (1 - 1/L) exactly (beta = 1/2), v = 1.
fn random_deposition(l: usize, runs: usize, g: &mut ChaCha8Rng) -> FrontEnsemble {
    let ts = times();
    let all = (0..runs)
        .map(|_| {
            let mut h = vec![0.0; l];
            let mut t0 = 0.0;
            ts.iter()
                .map(|&t| {
                    let s = (t - t0).sqrt();
                    for v in h.iter_mut() {
                        *v += (t - t0) + s * gauss(g);
                    }
                    t0 = t;
                    h.clone()
                })
                .collect()
        })
        .collect();
    linear_ensemble(&ts, all)
}

const EW_NU: f64 = 1.0;
const EW_D: f64 = 1.0;

fn lattice_eigenvalue(l: usize, m: usize) -> f64 {
    2.0 * (1.0 - (TAU * m as f64 / l as f64).cos())
}

/// The Edwards–Wilkinson equation on a ring of L sites, dh_x/dt = nu (h_{x+1} - 2 h_x +
/// h_{x-1}) + 1 + eta_x, <eta eta> = 2 D delta, sampled exactly at the times (every Fourier
/// mode is an Ornstein–Uhlenbeck process); flat at t = 0. v = 1.
fn edwards_wilkinson(l: usize, runs: usize, g: &mut ChaCha8Rng) -> FrontEnsemble {
    let ts = times();
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_inverse(l);
    let all = (0..runs)
        .map(|_| {
            // modes m = 0..L (complex, with h_{L-m} = conj h_m), normalised as
            // h_x = L^-1/2 sum_m c_m e^{2 pi i m x / L}
            let mut c = vec![Complex64::new(0.0, 0.0); l];
            let mut t0 = 0.0;
            ts.iter()
                .map(|&t| {
                    let dt = t - t0;
                    // zero mode: drift sqrt(L) and a Brownian part of variance 2 D dt
                    c[0] += Complex64::new(
                        dt * (l as f64).sqrt() + (2.0 * EW_D * dt).sqrt() * gauss(g),
                        0.0,
                    );
                    for m in 1..=l / 2 {
                        let lam = EW_NU * lattice_eigenvalue(l, m);
                        let decay = (-lam * dt).exp();
                        // stationary variance E|c_m|^2 = D / lam; the update adds
                        // (D / lam)(1 - e^{-2 lam dt})
                        let var = EW_D / lam * (1.0 - (-2.0 * lam * dt).exp());
                        if m == l - m {
                            c[m] = Complex64::new(c[m].re * decay + var.sqrt() * gauss(g), 0.0);
                        } else {
                            let s = (var / 2.0).sqrt();
                            c[m] = c[m] * decay + Complex64::new(s * gauss(g), s * gauss(g));
                            c[l - m] = c[m].conj();
                        }
                    }
                    t0 = t;
                    let mut buf = c.clone();
                    fft.process(&mut buf);
                    buf.iter().map(|z| z.re / (l as f64).sqrt()).collect()
                })
                .collect()
        })
        .collect();
    linear_ensemble(&ts, all)
}

/// E W^2(t) of [`edwards_wilkinson`]: (1/L) sum_{m != 0} (D / lam_m)(1 - e^{-2 lam_m t}).
fn ew_width2(l: usize, t: f64) -> f64 {
    (1..l)
        .map(|m| {
            let lam = EW_NU * lattice_eigenvalue(l, m);
            EW_D / lam * (1.0 - (-2.0 * lam * t).exp())
        })
        .sum::<f64>()
        / l as f64
}

/// S_m of the spectral profiles: k_m^-(2H + 1), m = 1 .. L/2 - 1.
fn spectrum(l: usize, h: f64, m: usize) -> f64 {
    (TAU * m as f64 / l as f64).powf(-(2.0 * h + 1.0))
}

/// Periodic Gaussian profiles of L points with E|h_k|^2 = k^-(2H+1) (one time).
fn spectral_profiles(l: usize, h: f64, runs: usize, g: &mut ChaCha8Rng) -> FrontEnsemble {
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_inverse(l);
    let fronts = (0..runs)
        .map(|_| {
            let mut buf = vec![Complex64::new(0.0, 0.0); l];
            for m in 1..l / 2 {
                let s = (spectrum(l, h, m) / 2.0).sqrt();
                buf[m] = Complex64::new(s * gauss(g), s * gauss(g));
                buf[l - m] = buf[m].conj();
            }
            fft.process(&mut buf);
            buf.iter().map(|z| z.re / (l as f64).sqrt()).collect()
        })
        .collect();
    let labels = (0..runs).map(|r| r.to_string()).collect();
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

/// E C(n) of the spectral profiles: (2/L) sum_m S_m 2 (1 - cos k_m n).
fn spectral_correlation(l: usize, h: f64, n: f64) -> f64 {
    (1..l / 2)
        .map(|m| {
            let k = TAU * m as f64 / l as f64;
            4.0 * spectrum(l, h, m) * (1.0 - (k * n).cos())
        })
        .sum::<f64>()
        / l as f64
}

/// E w^2(n) of the spectral profiles (window mean subtracted, every periodic window):
/// (2/L) sum_m S_m (1 - |D_n(k_m)|^2), D_n(k) = (1/n) sum_{j<n} e^{ikj}.
fn spectral_local_width2(l: usize, h: f64, n: usize) -> f64 {
    (1..l / 2)
        .map(|m| {
            let k = TAU * m as f64 / l as f64;
            let d2 = if n == 0 {
                1.0
            } else {
                let nf = n as f64;
                ((nf * k / 2.0).sin() / (nf * (k / 2.0).sin())).powi(2)
            };
            2.0 * spectrum(l, h, m) * (1.0 - d2)
        })
        .sum::<f64>()
        / l as f64
}

/// E S of the log-binned structure factor at the analysis's bin centres: the mean of S_m over
/// each bin (the analysis's bins: log-spaced edges of m = 1..=L/2, 10 per decade), keyed by the
/// bin's centre k.
fn spectral_binned(l: usize, h: f64) -> Vec<(f64, f64)> {
    let half = l / 2;
    let edges = cellsim_roughness::stats::log_spaced_sizes(1, half + 1, 10);
    let kunit = TAU / l as f64;
    edges
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            // the generator leaves the Nyquist mode m = L/2 empty
            let s: f64 = (a..b)
                .map(|m| if m < half { spectrum(l, h, m) } else { 0.0 })
                .sum();
            (
                (a as f64 * (b - 1) as f64).sqrt() * kunit,
                s / (b - a) as f64,
            )
        })
        .collect()
}

/// Unweighted slope of log10 y against log10 x.
fn log_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.log10()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.log10()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// The x values of `xs` inside a measurement's window.
fn in_window(xs: &[f64], e: &Estimate) -> Vec<f64> {
    let m = e.measured().expect("measured");
    xs.iter()
        .copied()
        .filter(|&x| x >= m.window.lo && x <= m.window.hi && x > 0.0)
        .collect()
}

/// One estimator's record over the ensembles.
#[derive(Default)]
struct Record {
    values: Vec<f64>,
    errors: Vec<f64>,
    targets: Vec<f64>,
    p_values: Vec<f64>,
}

struct Summary {
    spread: f64,
    mean_error: f64,
    ratio: f64,
    cover1: f64,
    cover2: f64,
    median_p: Option<f64>,
    bias: f64,
}

impl Record {
    fn push(&mut self, e: &Estimate, target: f64) {
        let m = e.measured().expect("measured");
        self.values.push(m.value);
        self.errors.push(m.error);
        self.targets.push(target);
        if let Some(p) = p_value(e) {
            self.p_values.push(p);
        }
    }

    fn summary(&self) -> Summary {
        let n = self.values.len() as f64;
        let mean = self.values.iter().sum::<f64>() / n;
        let spread =
            (self.values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let mean_error = self.errors.iter().sum::<f64>() / n;
        let cover = |k: f64| {
            self.values
                .iter()
                .zip(&self.errors)
                .zip(&self.targets)
                .filter(|((v, e), t)| (*v - *t).abs() <= k * *e)
                .count() as f64
                / n
        };
        let mut p = self.p_values.clone();
        p.sort_by(f64::total_cmp);
        let bias = self
            .values
            .iter()
            .zip(&self.targets)
            .map(|(v, t)| v - t)
            .sum::<f64>()
            / n;
        Summary {
            spread,
            mean_error,
            ratio: spread / mean_error,
            cover1: cover(1.0),
            cover2: cover(2.0),
            median_p: (!p.is_empty()).then(|| p[p.len() / 2]),
            bias,
        }
    }
}

fn p_value(e: &Estimate) -> Option<f64> {
    e.measured().and_then(|m| m.p_value)
}

fn report(name: &str, r: &Record) -> Summary {
    let s = r.summary();
    eprintln!(
        "{name:<34} spread {:.4}  mean error {:.4}  spread/error {:.2}  1-sigma {:.2}  2-sigma {:.2}  median p {}  bias {:+.4}",
        s.spread,
        s.mean_error,
        s.ratio,
        s.cover1,
        s.cover2,
        s.median_p.map_or("-".into(), |p| format!("{p:.2}")),
        s.bias
    );
    s
}

const ENSEMBLES: usize = 300;
const RUNS: usize = 10;

/// Random deposition and Edwards–Wilkinson ensembles of `runs` runs: velocity and beta.
fn growth_records(seed: u64, runs: usize) -> Vec<(String, usize, Record)> {
    // twice the ensembles for the small ones, whose coverage is the one the correction for
    // few runs changes most
    let ensembles = if runs < RUNS {
        2 * ENSEMBLES
    } else {
        ENSEMBLES
    };
    let opts = AnalysisOptions::default();
    let mut g = rng(seed);
    let (mut rd_v, mut rd_beta, mut ew_v, mut ew_beta) = (
        Record::default(),
        Record::default(),
        Record::default(),
        Record::default(),
    );
    let l = 256;
    for _ in 0..ensembles {
        let a = analyze(&random_deposition(l, runs, &mut g), None, &opts).unwrap();
        rd_v.push(&a.exponents.velocity, 1.0);
        rd_beta.push(&a.exponents.beta, 0.5);
        let a = analyze(&edwards_wilkinson(l, runs, &mut g), None, &opts).unwrap();
        let ts = in_window(&a.series.width.x, &a.exponents.beta);
        let w: Vec<f64> = ts.iter().map(|&t| ew_width2(l, t).sqrt()).collect();
        ew_beta.push(&a.exponents.beta, log_slope(&ts, &w));
        ew_v.push(&a.exponents.velocity, 1.0);
    }
    let name = |q: &str| format!("{q} ({runs} runs)");
    vec![
        (name("random deposition: v"), runs, rd_v),
        (name("random deposition: beta"), runs, rd_beta),
        (name("Edwards-Wilkinson: v"), runs, ew_v),
        (name("Edwards-Wilkinson: beta"), runs, ew_beta),
    ]
}

/// Spectral profiles of Hurst exponent h: alpha_loc, zeta and alpha.
fn profile_records(h: f64, seed: u64) -> Vec<(String, usize, Record)> {
    let opts = AnalysisOptions::default();
    let mut g = rng(seed);
    let lp = 1024;
    let (mut aloc, mut zeta, mut alpha) = (Record::default(), Record::default(), Record::default());
    let binned = spectral_binned(lp, h);
    for _ in 0..ENSEMBLES {
        let a = analyze(&spectral_profiles(lp, h, RUNS, &mut g), None, &opts).unwrap();
        let c = a.curves.iter().find(|c| c.t == a.analysis_time).unwrap();
        let ls = in_window(&c.local_width.x, &a.exponents.alpha_loc);
        let w: Vec<f64> = ls
            .iter()
            .map(|&x| spectral_local_width2(lp, h, x.round() as usize).sqrt())
            .collect();
        aloc.push(&a.exponents.alpha_loc, log_slope(&ls, &w));
        let sub: Vec<f64> =
            cellsim_roughness::stats::log_spaced_sizes(1, c.correlation.x.len(), 10)
                .iter()
                .map(|&i| c.correlation.x[i - 1])
                .collect();
        let ls = in_window(&sub, &a.exponents.zeta);
        let cc: Vec<f64> = ls.iter().map(|&x| spectral_correlation(lp, h, x)).collect();
        zeta.push(&a.exponents.zeta, log_slope(&ls, &cc) / 2.0);
        let ks = in_window(&c.structure_binned.x, &a.exponents.alpha);
        let sk: Vec<f64> = ks
            .iter()
            .map(|&k| {
                binned
                    .iter()
                    .find(|b| (b.0 - k).abs() < 1e-9 * k)
                    .expect("bin centre")
                    .1
            })
            .collect();
        alpha.push(&a.exponents.alpha, (-log_slope(&ks, &sk) - 1.0) / 2.0);
    }
    let name = |q: &str| format!("spectral H = {h}: {q}");
    vec![
        (name("alpha_loc"), RUNS, aloc),
        (name("zeta"), RUNS, zeta),
        (name("alpha"), RUNS, alpha),
    ]
}

#[test]
fn reported_errors_match_the_spread_between_ensembles() {
    // 300 ensembles of 10 runs per generator, two threads
    let (growth, mut profiles) = std::thread::scope(|s| {
        let p = s.spawn(|| {
            let mut v = profile_records(0.3, 11);
            v.extend(profile_records(0.7, 12));
            v
        });
        let mut g = growth_records(2026, RUNS);
        g.extend(growth_records(2027, 4));
        (g, p.join().unwrap())
    });
    let mut all = growth;
    all.append(&mut profiles);
    let mut failures = Vec::new();
    for (name, runs, r) in &all {
        let s = report(name, r);
        let ensembles = r.values.len() as f64;
        // Each error is the jackknife standard error times Student's t factor for runs - 1
        // degrees of freedom (the half-width of the 68.27 % interval), so for estimates that
        // are normal: one error covers 68.27 %, two errors cover P(|T| < 2 factor), and the mean
        // error is c4 * factor times the true spread, c4 the bias of a sample standard
        // deviation (0.973 for 10 runs, 0.921 for 4).
        let factor = student_factor(*runs);
        let t = StudentsT::new(0.0, 1.0, (*runs - 1) as f64).unwrap();
        let want1 = 0.682_689_492_137_085_9;
        let want2 = 2.0 * t.cdf(2.0 * factor) - 1.0;
        let n = *runs as f64;
        let c4 = (2.0 / (n - 1.0)).sqrt() * (ln_gamma(n / 2.0) - ln_gamma((n - 1.0) / 2.0)).exp();
        let want_ratio = 1.0 / (c4 * factor);
        // the spread between ensembles over the mean error: within 15 % of that (3.5 standard
        // deviations of the ratio over 300 ensembles, about 4.3 % each; the growth window that
        // the automatic rule chooses on the data jumps in a few ensembles of 4 runs of
        // Edwards–Wilkinson near saturation, which widens the spread by such outliers, +14 %,
        // but not the coverage below)
        let off = (s.ratio / want_ratio - 1.0).abs();
        if off.is_nan() || off > 0.15 {
            failures.push(format!(
                "{name}: spread / error = {:.2}, expected {want_ratio:.2}",
                s.ratio
            ));
        }
        // coverage within 3.3 binomial standard deviations of the expected fractions (300
        // ensembles: 2.7 % and 1.4 % at 10 runs; 600 at 4 runs)
        let band = |p: f64| 3.3 * (p * (1.0 - p) / ensembles).sqrt();
        if (s.cover1 - want1).abs() > band(want1) {
            failures.push(format!(
                "{name}: one-sigma coverage {:.3}, expected {want1:.3} ± {:.3}",
                s.cover1,
                band(want1)
            ));
        }
        if (s.cover2 - want2).abs() > band(want2) {
            failures.push(format!(
                "{name}: two-sigma coverage {:.3}, expected {want2:.3} ± {:.3}",
                s.cover2,
                band(want2)
            ));
        }
        // p-values of curves whose mean is a straight line are uniform: median 0.5 (bounds
        // 0.35-0.65 for 300 values; sd of the median 0.03): <h>(t) and the random-deposition
        // W(t) exactly, the binned S(k) of a power-law spectrum nearly. W(t) of EW, and w(l) and
        // C(l) of the lattice profiles, are curved (the test rightly rejects them when the
        // runs pin the curve down), so they are not checked.
        let straight = name.contains(": v")
            || name.contains("random deposition: beta")
            || name.ends_with(": alpha");
        if straight {
            let m = s.median_p.expect("p-values with 10 runs");
            if !(0.35..=0.65).contains(&m) {
                failures.push(format!("{name}: median p-value {m:.2}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
