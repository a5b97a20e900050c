//! Statistics of a single front on a uniform grid (pure functions): mean, width, local width,
//! height-height correlation and structure factor; the box counts and nearest-neighbour
//! distances of points and curves in the plane are re-exported from a module of their own.
//!
//! Distances and sizes here are in grid units (number of grid steps);
//! [`crate::analyze`] converts them to lateral lengths.

use rustfft::{FftPlanner, num_complex::Complex64};
use serde::Serialize;

mod boxes;

pub use boxes::{box_count_curve, box_count_points, median_nearest_neighbour};

/// How the local width subtracts the trend inside each window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Detrend {
    /// Subtract the window mean (the paper's Eq. 4; default).
    #[default]
    WindowMean,
    /// Subtract a least-squares straight line fitted inside each window.
    LocalLinear,
}

/// Arithmetic mean (0 for an empty slice).
pub fn mean(h: &[f64]) -> f64 {
    if h.is_empty() {
        0.0
    } else {
        h.iter().sum::<f64>() / h.len() as f64
    }
}

/// Squared global width mean_x (h - mean h)^2 (two-pass, population variance).
pub fn width_squared(h: &[f64]) -> f64 {
    let m = mean(h);
    if h.is_empty() {
        0.0
    } else {
        h.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / h.len() as f64
    }
}

/// Log-spaced integer sizes from `min` to `max` inclusive, about
/// `per_decade` per decade, without duplicates.
pub fn log_spaced_sizes(min: usize, max: usize, per_decade: usize) -> Vec<usize> {
    let min = min.max(1);
    if max < min {
        return Vec::new();
    }
    let per = per_decade.max(1) as f64;
    let n = ((max as f64 / min as f64).log10() * per).ceil() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let v = (min as f64 * 10f64.powf(i as f64 / per)).round() as usize;
        let v = v.clamp(min, max);
        if out.last() != Some(&v) {
            out.push(v);
        }
    }
    if out.last() != Some(&max) {
        out.push(max);
    }
    out
}

/// Squared local width w^2(n) for each window size n (in grid points):
/// the variance of h inside a window of n consecutive points, averaged over
/// every window position (all L positions when periodic, wrapping around;
/// the L - n + 1 positions otherwise). Computed from prefix sums in
/// O(L) per size. Sizes outside `2..=L` give 0.
pub fn local_width_squared(
    h: &[f64],
    sizes: &[usize],
    periodic: bool,
    detrend: Detrend,
) -> Vec<f64> {
    let l = h.len();
    if l == 0 {
        return vec![0.0; sizes.len()];
    }
    let m = mean(h);
    let ext = if periodic { 2 * l } else { l };
    // prefix sums of g, g^2 and i*g, with g = h - mean
    let mut s1 = vec![0.0; ext + 1];
    let mut s2 = vec![0.0; ext + 1];
    let mut sx = vec![0.0; ext + 1];
    for i in 0..ext {
        let g = h[i % l] - m;
        s1[i + 1] = s1[i] + g;
        s2[i + 1] = s2[i] + g * g;
        sx[i + 1] = sx[i] + i as f64 * g;
    }
    sizes
        .iter()
        .map(|&n| {
            if n < 2 || n > l {
                return 0.0;
            }
            let starts = if periodic { l } else { l - n + 1 };
            let nf = n as f64;
            let var_x = (nf * nf - 1.0) / 12.0;
            let mut acc = 0.0;
            for a in 0..starts {
                let b = a + n;
                let sum = s1[b] - s1[a];
                let mg = sum / nf;
                let mut v = (s2[b] - s2[a]) / nf - mg * mg;
                if detrend == Detrend::LocalLinear {
                    let mx = a as f64 + (nf - 1.0) / 2.0;
                    let cov = (sx[b] - sx[a]) / nf - mx * mg;
                    v -= cov * cov / var_x;
                }
                acc += v.max(0.0);
            }
            acc / starts as f64
        })
        .collect()
}

/// Reusable FFT plans for [`Spectral::analyse`].
pub struct Spectral {
    planner: FftPlanner<f64>,
    buf: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl std::fmt::Debug for Spectral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Spectral")
    }
}

impl Default for Spectral {
    fn default() -> Self {
        Self::new()
    }
}

/// Height-height correlation and structure factor of one front.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpectralResult {
    /// C(n) = mean_x (h(x+n) - h(x))^2 for n = 0..=L/2 (periodic) or
    /// n = 0..L-1 (open, normalised by 1/(L-n)).
    pub correlation: Vec<f64>,
    /// S(k_m) = |h_k|^2 with h_k = L^{-1/2} sum_x (h_x - mean h) e^{-i k x},
    /// k_m = 2 pi m / L (grid units), for m = 1..=L/2.
    pub structure: Vec<f64>,
}

impl Spectral {
    /// New workspace.
    pub fn new() -> Self {
        Self {
            planner: FftPlanner::new(),
            buf: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// C(n) for all n and S(k) for all k in O(L log L) (Wiener–Khinchin).
    ///
    /// Open fronts: C uses zero padding to 2L; S is computed after
    /// subtracting the straight line through the two end points (so the
    /// profile becomes periodic-compatible and the step at the boundary does
    /// not leak a spurious k^-2 tail).
    pub fn analyse(&mut self, h: &[f64], periodic: bool) -> SpectralResult {
        let l = h.len();
        if l < 2 {
            return SpectralResult {
                correlation: vec![0.0; l],
                structure: Vec::new(),
            };
        }
        let m = mean(h);
        let half = l / 2;
        // structure factor
        let fft = self.planner.plan_fft_forward(l);
        self.buf.clear();
        if periodic {
            self.buf
                .extend(h.iter().map(|v| Complex64::new(v - m, 0.0)));
        } else {
            let slope = (h[l - 1] - h[0]) / (l - 1) as f64;
            let d: Vec<f64> = h
                .iter()
                .enumerate()
                .map(|(i, v)| v - slope * i as f64)
                .collect();
            let md = mean(&d);
            self.buf
                .extend(d.iter().map(|v| Complex64::new(v - md, 0.0)));
        }
        self.scratch
            .resize(fft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
        fft.process_with_scratch(&mut self.buf, &mut self.scratch);
        let structure: Vec<f64> = (1..=half)
            .map(|k| self.buf[k].norm_sqr() / l as f64)
            .collect();
        let correlation = if periodic {
            // power spectrum -> circular autocorrelation
            for c in self.buf.iter_mut() {
                *c = Complex64::new(c.norm_sqr(), 0.0);
            }
            let ifft = self.planner.plan_fft_inverse(l);
            self.scratch
                .resize(ifft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
            ifft.process_with_scratch(&mut self.buf, &mut self.scratch);
            // buf[n].re = L * A_n with A_n = sum_x g_x g_{x+n}
            let a0 = self.buf[0].re / l as f64;
            (0..=half)
                .map(|n| (2.0 * (a0 - self.buf[n].re / l as f64) / l as f64).max(0.0))
                .collect()
        } else {
            let p = 2 * l;
            let fft = self.planner.plan_fft_forward(p);
            self.buf.clear();
            self.buf
                .extend(h.iter().map(|v| Complex64::new(v - m, 0.0)));
            self.buf.resize(p, Complex64::new(0.0, 0.0));
            self.scratch
                .resize(fft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
            fft.process_with_scratch(&mut self.buf, &mut self.scratch);
            for c in self.buf.iter_mut() {
                *c = Complex64::new(c.norm_sqr(), 0.0);
            }
            let ifft = self.planner.plan_fft_inverse(p);
            self.scratch
                .resize(ifft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
            ifft.process_with_scratch(&mut self.buf, &mut self.scratch);
            let mut pre = vec![0.0; l + 1];
            for i in 0..l {
                let g = h[i] - m;
                pre[i + 1] = pre[i] + g * g;
            }
            (0..l)
                .map(|n| {
                    let a = self.buf[n].re / p as f64;
                    let head = pre[l - n];
                    let tail = pre[l] - pre[n];
                    ((head + tail - 2.0 * a) / (l - n) as f64).max(0.0)
                })
                .collect()
        };
        SpectralResult {
            correlation,
            structure,
        }
    }
}

impl Spectral {
    /// Sums over x of (h(x + n) - c)(h(x) - c) for n = 0..=L/2, with the number of pairs in
    /// each: every x with wrap-around for a periodic front (L pairs), the L - n pairs inside an
    /// open one. O(L log L).
    pub fn autocovariance_sums(
        &mut self,
        h: &[f64],
        c: f64,
        periodic: bool,
    ) -> (Vec<f64>, Vec<f64>) {
        let l = h.len();
        let half = l / 2;
        let p = if periodic { l } else { 2 * l };
        if l == 0 {
            return (Vec::new(), Vec::new());
        }
        let fft = self.planner.plan_fft_forward(p);
        self.buf.clear();
        self.buf
            .extend(h.iter().map(|v| Complex64::new(v - c, 0.0)));
        self.buf.resize(p, Complex64::new(0.0, 0.0));
        self.scratch
            .resize(fft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
        fft.process_with_scratch(&mut self.buf, &mut self.scratch);
        for z in self.buf.iter_mut() {
            *z = Complex64::new(z.norm_sqr(), 0.0);
        }
        let ifft = self.planner.plan_fft_inverse(p);
        self.scratch
            .resize(ifft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
        ifft.process_with_scratch(&mut self.buf, &mut self.scratch);
        let sums = (0..=half).map(|n| self.buf[n].re / p as f64).collect();
        let counts = (0..=half)
            .map(|n| if periodic { l as f64 } else { (l - n) as f64 })
            .collect();
        (sums, counts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn hand_computed_alternating_profile() {
        // h = 0,1,0,1: W^2 = 1/4, C(1) = 1, C(2) = 0, S(pi) = |(-2)|^2/4 = 1, S(pi/2) = 0
        let h = [0.0, 1.0, 0.0, 1.0];
        assert!((width_squared(&h) - 0.25).abs() < 1e-15);
        let r = Spectral::new().analyse(&h, true);
        let expect_c = [0.0, 1.0, 0.0];
        for (a, b) in r.correlation.iter().zip(expect_c) {
            assert!((a - b).abs() < 1e-12, "{:?}", r.correlation);
        }
        assert!(
            (r.structure[0]).abs() < 1e-12 && (r.structure[1] - 1.0).abs() < 1e-12,
            "{:?}",
            r.structure
        );
        // every window of 2 points has variance 1/4
        let w = local_width_squared(&h, &[2, 4], true, Detrend::WindowMean);
        assert!((w[0] - 0.25).abs() < 1e-15 && (w[1] - 0.25).abs() < 1e-15);
    }

    #[test]
    fn hand_computed_ramp() {
        // open ramp h = 0,1,2,3: C(n) = n^2; local linear detrending leaves nothing
        let h = [0.0, 1.0, 2.0, 3.0];
        let r = Spectral::new().analyse(&h, false);
        for (n, c) in r.correlation.iter().enumerate() {
            assert!((c - (n * n) as f64).abs() < 1e-12, "{:?}", r.correlation);
        }
        let w = local_width_squared(&h, &[2, 3, 4], false, Detrend::LocalLinear);
        assert!(w.iter().all(|v| v.abs() < 1e-12), "{w:?}");
        // window mean: variance of n consecutive integers = (n^2 - 1)/12
        let w = local_width_squared(&h, &[2, 3, 4], false, Detrend::WindowMean);
        for (v, n) in w.iter().zip([2.0f64, 3.0, 4.0]) {
            assert!((v - (n * n - 1.0) / 12.0).abs() < 1e-12);
        }
        // endpoint-matched S(k) of a pure ramp is zero
        assert!(r.structure.iter().all(|s| s.abs() < 1e-20));
    }

    #[test]
    fn log_sizes() {
        assert_eq!(log_spaced_sizes(1, 10, 4), vec![1, 2, 3, 6, 10]);
        assert_eq!(log_spaced_sizes(4, 4, 10), vec![4]);
        assert!(log_spaced_sizes(5, 4, 10).is_empty());
    }

    fn brute_c(h: &[f64], periodic: bool) -> Vec<f64> {
        let l = h.len();
        let nmax = if periodic { l / 2 } else { l - 1 };
        (0..=nmax)
            .map(|n| {
                let m = if periodic { l } else { l - n };
                (0..m).map(|x| (h[(x + n) % l] - h[x]).powi(2)).sum::<f64>() / m as f64
            })
            .collect()
    }

    fn brute_w2(h: &[f64], n: usize, periodic: bool) -> f64 {
        let l = h.len();
        let starts = if periodic { l } else { l - n + 1 };
        (0..starts)
            .map(|a| {
                let v: Vec<f64> = (0..n).map(|i| h[(a + i) % l]).collect();
                width_squared(&v)
            })
            .sum::<f64>()
            / starts as f64
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn fft_and_prefix_sums_match_brute_force(h in proptest::collection::vec(-100.0f64..100.0, 8..64), periodic in any::<bool>()) {
            let r = Spectral::new().analyse(&h, periodic);
            let b = brute_c(&h, periodic);
            prop_assert_eq!(r.correlation.len(), b.len());
            for (x, y) in r.correlation.iter().zip(&b) {
                prop_assert!((x - y).abs() < 1e-8 * (1.0 + y.abs()), "{} vs {}", x, y);
            }
            for n in [2, 3, h.len() / 2, h.len()] {
                let w = local_width_squared(&h, &[n], periodic, Detrend::WindowMean)[0];
                let bw = brute_w2(&h, n, periodic);
                prop_assert!((w - bw).abs() < 1e-8 * (1.0 + bw), "{} vs {}", w, bw);
            }
            if periodic {
                // Parseval: sum over all m of S = L W^2 (S(k) = S(-k), m = L/2 once when L even)
                let l = h.len();
                let mut tot = 2.0 * r.structure.iter().sum::<f64>();
                if l % 2 == 0 { tot -= r.structure[l / 2 - 1]; }
                let w2 = width_squared(&h) * l as f64;
                prop_assert!((tot - w2).abs() < 1e-8 * (1.0 + w2));
            }
        }
    }
}
