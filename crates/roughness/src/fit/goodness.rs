//! The goodness of fit of a straight line to an ensemble-averaged curve whose points are
//! correlated: Hotelling's T^2 with the covariance of the points estimated across runs.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

/// Goodness of fit of a straight line to a curve averaged over runs, or why it was not tested.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Goodness {
    /// Hotelling's T^2 test of the straight line with the covariance of the curve's points
    /// estimated across runs ([`line_test`]).
    Tested {
        /// The p-value: the probability of a misfit at least this large if the curve's mean is
        /// a straight line.
        p_value: f64,
        /// The F statistic (R - q) T^2 / (q (R - 1)).
        f: f64,
        /// Its degrees of freedom (q, R - q), q = points tested - 2.
        dof: (usize, usize),
        /// Points of the window that entered the test.
        points_tested: usize,
        /// Points in the window.
        points_in_window: usize,
    },
    /// No p-value, and why.
    NotTested {
        /// Why.
        reason: String,
    },
}

impl Goodness {
    /// The p-value, if tested.
    pub fn p_value(&self) -> Option<f64> {
        match self {
            Goodness::Tested { p_value, .. } => Some(*p_value),
            Goodness::NotTested { .. } => None,
        }
    }

    fn not(reason: impl Into<String>) -> Goodness {
        Goodness::NotTested {
            reason: reason.into(),
        }
    }
}

/// Fewest runs for which [`line_test`] gives a p-value.
pub const MIN_RUNS_FOR_TEST: usize = 4;

/// Tests whether the mean of a curve is a straight line in `x`, from `samples[r][i]`, one
/// curve per run (or jackknife pseudo-values of a statistic of the ensemble: for a plain mean
/// the two are the same), whose mean is `ybar`.
///
/// The covariance of the points is estimated across the R samples, so the statistic is
/// Hotelling's T^2 of the residuals of the generalised least-squares line,
/// T^2 = R min_b (ybar - X b)' S^-1 (ybar - X b), and (R - q) T^2 / (q (R - 1)) follows
/// F(q, R - q) for Gaussian samples, q = n - 2 for n points. The estimate S needs more samples
/// than points: when the window holds more than R - 1 points, R - 1 of them, evenly spaced in
/// index and including both ends, enter the test. Fewer than [`MIN_RUNS_FOR_TEST`] runs, or a
/// singular covariance (identical runs), give [`Goodness::NotTested`] with the reason.
pub fn line_test(x: &[f64], ybar: &[f64], samples: &[Vec<f64>]) -> Goodness {
    let r = samples.len();
    let n = x.len();
    if r < MIN_RUNS_FOR_TEST {
        return Goodness::not(format!(
            "{r} run(s): a p-value with the covariance of the curve's points estimated across runs needs at least {MIN_RUNS_FOR_TEST}"
        ));
    }
    if n < 3 {
        return Goodness::not(format!(
            "{n} point(s) in the window; a test needs at least 3"
        ));
    }
    let m = n.min(r - 1);
    let idx: Vec<usize> = if m == n {
        (0..n).collect()
    } else {
        let mut v: Vec<usize> = (0..m)
            .map(|j| ((j as f64) * (n - 1) as f64 / (m - 1) as f64).round() as usize)
            .collect();
        v.dedup();
        v
    };
    let m = idx.len();
    let q = m - 2;
    // sample covariance of the selected points
    let mut cov = Mat::<f64>::zeros(m, m);
    let mean: Vec<f64> = idx
        .iter()
        .map(|&i| samples.iter().map(|s| s[i]).sum::<f64>() / r as f64)
        .collect();
    for s in samples {
        for (a, &i) in idx.iter().enumerate() {
            let da = s[i] - mean[a];
            for (b, &j) in idx.iter().enumerate() {
                cov[(a, b)] += da * (s[j] - mean[b]);
            }
        }
    }
    let scale = (0..m).map(|a| cov[(a, a)]).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return Goodness::not(
            "the curve's points do not vary between runs; their covariance is singular",
        );
    }
    for a in 0..m {
        for b in 0..m {
            cov[(a, b)] /= (r - 1) as f64;
        }
    }
    let Ok(llt) = cov.llt(Side::Lower) else {
        return Goodness::not(
            "the covariance of the curve's points across runs is singular (runs too few or too alike)",
        );
    };
    // GLS line: minimise (y - X b)' S^-1 (y - X b)
    let mut xm = Mat::<f64>::zeros(m, 2);
    let mut ym = Mat::<f64>::zeros(m, 1);
    for (a, &i) in idx.iter().enumerate() {
        xm[(a, 0)] = 1.0;
        xm[(a, 1)] = x[i];
        ym[(a, 0)] = ybar[i];
    }
    let sx = llt.solve(&xm);
    let sy = llt.solve(&ym);
    let mut nm = Mat::<f64>::zeros(2, 2);
    let mut rhs = Mat::<f64>::zeros(2, 1);
    for a in 0..m {
        for c in 0..2 {
            rhs[(c, 0)] += xm[(a, c)] * sy[(a, 0)];
            for d in 0..2 {
                nm[(c, d)] += xm[(a, c)] * sx[(a, d)];
            }
        }
    }
    let Ok(nl) = nm.llt(Side::Lower) else {
        return Goodness::not("all x values in the window are equal");
    };
    let b = nl.solve(&rhs);
    let mut res = Mat::<f64>::zeros(m, 1);
    for a in 0..m {
        res[(a, 0)] = ym[(a, 0)] - b[(0, 0)] - b[(1, 0)] * xm[(a, 1)];
    }
    let sr = llt.solve(&res);
    let quad: f64 = (0..m).map(|a| res[(a, 0)] * sr[(a, 0)]).sum();
    let t2 = r as f64 * quad.max(0.0);
    let f = (r - q) as f64 * t2 / (q as f64 * (r - 1) as f64);
    let p = FisherSnedecor::new(q as f64, (r - q) as f64)
        .ok()
        .map(|d| d.sf(f));
    match p {
        Some(p) if p.is_finite() => Goodness::Tested {
            p_value: p,
            f,
            dof: (q, r - q),
            points_tested: m,
            points_in_window: n,
        },
        _ => Goodness::not("the test statistic is not finite"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random-walk noise (strongly correlated points) on a straight line, R runs.
    fn walk_samples(
        g: &mut rand_chacha::ChaCha8Rng,
        r: usize,
        n: usize,
        bend: f64,
    ) -> Vec<Vec<f64>> {
        use rand_core::RngCore;
        let mut gauss = || {
            let u = |g: &mut rand_chacha::ChaCha8Rng| {
                ((g.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
            };
            let (a, b) = (u(g), u(g));
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        };
        (0..r)
            .map(|_| {
                let mut w = 0.0;
                (0..n)
                    .map(|i| {
                        w += gauss();
                        let x = i as f64;
                        1.0 + 0.5 * x + bend * x * x + w
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn line_test_p_values_are_uniform_for_correlated_points_on_a_line() {
        use rand_core::SeedableRng;
        let mut g = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (r, n, reps) = (10, 16, 2000);
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut small = 0;
        let mut below_half = 0;
        for _ in 0..reps {
            let s = walk_samples(&mut g, r, n, 0.0);
            let ybar: Vec<f64> = (0..n)
                .map(|i| s.iter().map(|v| v[i]).sum::<f64>() / r as f64)
                .collect();
            let gd = line_test(&x, &ybar, &s);
            let Goodness::Tested {
                p_value,
                dof,
                points_tested,
                ..
            } = gd
            else {
                panic!("{gd:?}");
            };
            assert_eq!((dof, points_tested), ((7, 3), 9));
            small += (p_value < 0.05) as usize;
            below_half += (p_value < 0.5) as usize;
        }
        // exact F distribution: 5 % below 0.05 and 50 % below 0.5; binomial sd over 2000
        // repetitions 0.5 % and 1.1 %, bounds about four of them
        let (f05, f5) = (small as f64 / reps as f64, below_half as f64 / reps as f64);
        assert!((0.03..=0.07).contains(&f05), "P(p < 0.05) = {f05}");
        assert!((0.45..=0.55).contains(&f5), "P(p < 0.5) = {f5}");
        // a curved mean is rejected
        let s = walk_samples(&mut g, 40, n, 0.3);
        let ybar: Vec<f64> = (0..n)
            .map(|i| s.iter().map(|v| v[i]).sum::<f64>() / 40.0)
            .collect();
        assert!(line_test(&x, &ybar, &s).p_value().unwrap() < 1e-3);
        // three runs: no p-value, with the reason
        let s = walk_samples(&mut g, 3, n, 0.0);
        let gd = line_test(&x, &s[0], &s);
        assert!(
            matches!(&gd, Goodness::NotTested { reason } if reason.contains("at least 4")),
            "{gd:?}"
        );
        // identical runs: singular covariance
        let same = vec![s[0].clone(); 6];
        assert!(matches!(
            line_test(&x, &s[0], &same),
            Goodness::NotTested { .. }
        ));
    }
}
