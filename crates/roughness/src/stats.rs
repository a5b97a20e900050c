//! Statistics of a single front on a uniform grid (pure functions).
//!
//! Distances and sizes here are in grid units (number of grid steps);
//! [`crate::analyze`] converts them to lateral lengths.

use rustfft::{FftPlanner, num_complex::Complex64};
use serde::Serialize;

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

/// Counts of occupied boxes of side `eps` for each size, boxes anchored at
/// `origin`. Non-finite points are ignored.
pub fn box_count_points(points: &[[f64; 2]], origin: [f64; 2], sizes: &[f64]) -> Vec<usize> {
    let mut keys: Vec<(i64, i64)> = Vec::with_capacity(points.len());
    sizes
        .iter()
        .map(|&eps| {
            keys.clear();
            for p in points {
                if p[0].is_finite() && p[1].is_finite() {
                    keys.push(cell(p, origin, eps));
                }
            }
            keys.sort_unstable();
            keys.dedup();
            keys.len()
        })
        .collect()
}

fn cell(p: &[f64; 2], origin: [f64; 2], eps: f64) -> (i64, i64) {
    (
        floor_i64((p[0] - origin[0]) / eps),
        floor_i64((p[1] - origin[1]) / eps),
    )
}

/// floor(x) as an integer (saturating), without a library call on processors that lack a
/// rounding instruction in the baseline build.
#[inline(always)]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// Counts of boxes of side `eps` visited by a polyline: every box a segment passes through
/// (an exact grid traversal of each segment, so the count is that of the curve itself, not of
/// its vertices), boxes anchored at `origin`; `closed` joins the last vertex to the first.
/// Non-finite vertices end the segments that touch them.
pub fn box_count_curve(
    vertices: &[[f64; 2]],
    closed: bool,
    origin: [f64; 2],
    sizes: &[f64],
) -> Vec<usize> {
    let mut keys: Vec<(i64, i64)> = Vec::new();
    let nv = vertices.len();
    let nseg = if closed { nv } else { nv.saturating_sub(1) };
    let finite = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
    let mut occupied = BoxSet::default();
    sizes
        .iter()
        .map(|&eps| {
            keys.clear();
            for v in vertices.iter().filter(|v| finite(v)) {
                keys.push(cell(v, origin, eps));
            }
            for s in 0..nseg {
                let (a, b) = (vertices[s], vertices[(s + 1) % nv]);
                if finite(&a) && finite(&b) {
                    traverse(a, b, origin, eps, &mut keys);
                }
            }
            occupied.count(&mut keys)
        })
        .collect()
}

/// Counts distinct boxes: in a bit set over the boxes' bounding range when that is small
/// enough, by sorting otherwise.
#[derive(Default)]
struct BoxSet {
    bits: Vec<u64>,
}

impl BoxSet {
    /// Bit sets up to this many boxes (8 MB).
    const MAX_BITS: i64 = 1 << 26;

    fn count(&mut self, keys: &mut Vec<(i64, i64)>) -> usize {
        let Some(&first) = keys.first() else {
            return 0;
        };
        let (mut lo, mut hi) = (first, first);
        for &(i, j) in keys.iter() {
            lo = (lo.0.min(i), lo.1.min(j));
            hi = (hi.0.max(i), hi.1.max(j));
        }
        let (nx, ny) = (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1);
        if nx.checked_mul(ny).is_none_or(|n| n > Self::MAX_BITS) {
            keys.sort_unstable();
            keys.dedup();
            return keys.len();
        }
        let words = ((nx * ny + 63) / 64) as usize;
        self.bits.clear();
        self.bits.resize(words, 0);
        let mut n = 0;
        for &(i, j) in keys.iter() {
            let b = ((j - lo.1) * nx + (i - lo.0)) as usize;
            let (w, m) = (b / 64, 1u64 << (b % 64));
            n += (self.bits[w] & m == 0) as usize;
            self.bits[w] |= m;
        }
        n
    }
}

/// Appends the boxes strictly between the end boxes that the segment a-b crosses (the end
/// boxes are added by the caller), walking from box to box across the nearer grid line.
fn traverse(a: [f64; 2], b: [f64; 2], origin: [f64; 2], eps: f64, keys: &mut Vec<(i64, i64)>) {
    let (ca, cb) = (cell(&a, origin, eps), cell(&b, origin, eps));
    if ca == cb {
        return;
    }
    let u = [(a[0] - origin[0]) / eps, (a[1] - origin[1]) / eps];
    let d = [(b[0] - a[0]) / eps, (b[1] - a[1]) / eps];
    let mut c = [ca.0, ca.1];
    let step = [d[0].signum() as i64, d[1].signum() as i64];
    // parameter of the next grid line crossed on each axis, and between two of them
    let mut next = [f64::INFINITY; 2];
    let mut delta = [f64::INFINITY; 2];
    for k in 0..2 {
        if d[k] != 0.0 {
            let edge = if d[k] > 0.0 {
                c[k] as f64 + 1.0
            } else {
                c[k] as f64
            };
            next[k] = (edge - u[k]) / d[k];
            delta[k] = 1.0 / d[k].abs();
        }
    }
    let moves = (cb.0 - ca.0).abs() + (cb.1 - ca.1).abs();
    for _ in 0..moves {
        let k = if next[0] < next[1] { 0 } else { 1 };
        c[k] += step[k];
        next[k] += delta[k];
        if (c[0], c[1]) == cb {
            return;
        }
        keys.push((c[0], c[1]));
    }
}

/// Median nearest-neighbour distance of a point set (grid hashing, O(n));
/// 0 for fewer than two distinct points.
pub fn median_nearest_neighbour(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    if n < 2 {
        return 0.0;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in points {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let area = ((x1 - x0) * (y1 - y0)).max(((x1 - x0).max(y1 - y0)).powi(2) / n as f64);
    let c = (area / n as f64).sqrt().max(1e-300);
    if !c.is_finite() || c <= 0.0 {
        return 0.0;
    }
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> =
        std::collections::HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(cell(p, [x0, y0], c)).or_default().push(i);
    }
    let mut d: Vec<f64> = Vec::with_capacity(n);
    for (i, p) in points.iter().enumerate() {
        let (cx, cy) = cell(p, [x0, y0], c);
        let mut best = f64::INFINITY;
        let mut ring = 1i64;
        loop {
            for gx in cx - ring..=cx + ring {
                for gy in cy - ring..=cy + ring {
                    if let Some(v) = grid.get(&(gx, gy)) {
                        for &j in v {
                            if j != i {
                                let dd = (points[j][0] - p[0]).hypot(points[j][1] - p[1]);
                                if dd > 0.0 && dd < best {
                                    best = dd;
                                }
                            }
                        }
                    }
                }
            }
            // a neighbour found within `ring` cells is exact once the ring
            // radius exceeds it
            if best <= (ring as f64) * c || ring > 64 {
                break;
            }
            ring *= 2;
        }
        if best.is_finite() {
            d.push(best);
        }
    }
    if d.is_empty() {
        return 0.0;
    }
    let mid = d.len() / 2;
    d.select_nth_unstable_by(mid, f64::total_cmp);
    d[mid]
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
    fn box_counts_by_hand() {
        let pts = [[0.0, 0.0], [0.5, 0.5], [1.5, 0.2], [3.9, 3.9]];
        assert_eq!(
            box_count_points(&pts, [0.0, 0.0], &[1.0, 2.0, 4.0]),
            vec![3, 2, 1]
        );
        // a unit-length horizontal segment from 0 to 4 visits 4 boxes of size 1 (plus the end box)
        assert_eq!(
            box_count_curve(&[[0.0, 0.5], [3.99, 0.5]], false, [0.0, 0.0], &[1.0]),
            vec![4]
        );
        let nn = median_nearest_neighbour(&[[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]);
        assert!((nn - 1.0).abs() < 1e-12);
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
