//! Straight-line fits: weighted least squares with chi-squared and p-value,
//! a continuous two-regime (broken-line) fit with a fitted crossover, and
//! the goodness of fit of a straight line to an ensemble-averaged curve whose
//! points are correlated ([`line_test`]).

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};

mod goodness;

pub use goodness::{Goodness, MIN_RUNS_FOR_TEST, line_test};

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FitError {
    /// x, y (and sigma) have different lengths.
    #[error("x, y and sigma lengths differ")]
    LengthMismatch,
    /// Too few points for the fit and its error.
    #[error("{found} point(s) in the window; {what} needs at least {needed}")]
    TooFewPoints {
        /// Points given.
        found: usize,
        /// Points needed.
        needed: usize,
        /// The fit, in words.
        what: &'static str,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value in the fit data")]
    NonFinite,
    /// A standard error is zero, negative or not finite.
    #[error("standard errors must be positive and finite for a weighted fit")]
    BadSigma,
    /// Every x is the same.
    #[error("all x values in the window are equal")]
    EqualX,
    /// Not enough distinct x on each side of a crossover.
    #[error("not enough distinct x values on each side for a crossover")]
    NoCrossoverRoom,
    /// The normal equations are singular.
    #[error("the fit is singular")]
    Singular,
}

/// Result of fitting y = intercept + slope * x.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineFit {
    /// Slope a.
    pub slope: f64,
    /// Standard error of the slope.
    pub slope_err: f64,
    /// Intercept b.
    pub intercept: f64,
    /// Standard error of the intercept.
    pub intercept_err: f64,
    /// Number of points fitted.
    pub n_points: usize,
    /// Degrees of freedom N - 2.
    pub dof: usize,
    /// chi^2 = sum ((y - f)/sigma)^2; `None` for an unweighted fit.
    pub chi2: Option<f64>,
    /// p-value Q(chi^2 | N - 2), the chi-squared survival function;
    /// `None` for an unweighted fit.
    pub p_value: Option<f64>,
    /// Whether the fit was weighted by 1/sigma_i^2.
    pub weighted: bool,
    /// Residual sum of squares (unweighted).
    pub rss: f64,
}

/// Chi-squared survival function Q(chi2 | dof).
pub fn chi2_survival(chi2: f64, dof: usize) -> Option<f64> {
    if dof == 0 || !chi2.is_finite() {
        return None;
    }
    ChiSquared::new(dof as f64)
        .ok()
        .map(|d| d.sf(chi2.max(0.0)))
}

/// Least-squares straight line through (x, y).
///
/// With `sigma` (one positive standard error per point) the fit is weighted
/// by 1/sigma^2 and reports chi^2 and Q(chi^2 | N-2); the parameter errors
/// are the square roots of the covariance diagonal. Without `sigma` it is an
/// unweighted fit whose errors come from the residual scatter
/// s^2 = RSS/(N-2); chi^2 and p are then `None`.
///
/// Errors (as a reason string): fewer than 3 points, non-finite values,
/// non-positive sigma, or all x equal.
pub fn fit_line(x: &[f64], y: &[f64], sigma: Option<&[f64]>) -> Result<LineFit, FitError> {
    let n = x.len();
    if y.len() != n || sigma.is_some_and(|s| s.len() != n) {
        return Err(FitError::LengthMismatch);
    }
    if n < 3 {
        return Err(FitError::TooFewPoints {
            found: n,
            needed: 3,
            what: "a fit with an error estimate",
        });
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(FitError::NonFinite);
    }
    let w: Vec<f64> = match sigma {
        Some(s) => {
            if s.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(FitError::BadSigma);
            }
            s.iter().map(|v| 1.0 / (v * v)).collect()
        }
        None => vec![1.0; n],
    };
    let sw: f64 = w.iter().sum();
    let xm = x.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let ym = y.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let sxx: f64 = x.iter().zip(&w).map(|(a, b)| b * (a - xm) * (a - xm)).sum();
    let sxy: f64 = x
        .iter()
        .zip(y)
        .zip(&w)
        .map(|((a, c), b)| b * (a - xm) * (c - ym))
        .sum();
    if sxx.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(FitError::EqualX);
    }
    let slope = sxy / sxx;
    let intercept = ym - slope * xm;
    let mut chi2 = 0.0;
    let mut rss = 0.0;
    for i in 0..n {
        let r = y[i] - intercept - slope * x[i];
        chi2 += w[i] * r * r;
        rss += r * r;
    }
    let dof = n - 2;
    // covariance of (slope, intercept) for weights w: var a = 1/Sxx,
    // var b = 1/Sw + xm^2/Sxx
    let (var_a, var_b) = (1.0 / sxx, 1.0 / sw + xm * xm / sxx);
    let (scale, chi2o, p) = if sigma.is_some() {
        (1.0, Some(chi2), chi2_survival(chi2, dof))
    } else {
        (rss / dof as f64, None, None)
    };
    Ok(LineFit {
        slope,
        slope_err: (var_a * scale).sqrt(),
        intercept,
        intercept_err: (var_b * scale).sqrt(),
        n_points: n,
        dof,
        chi2: chi2o,
        p_value: p,
        weighted: sigma.is_some(),
        rss,
    })
}

/// Continuous two-regime fit: slope1 below the crossover x_c, slope2 above.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BrokenLineFit {
    /// Slope below the crossover.
    pub slope1: f64,
    /// Its standard error (at fixed crossover).
    pub slope1_err: f64,
    /// Slope above the crossover.
    pub slope2: f64,
    /// Its standard error (at fixed crossover).
    pub slope2_err: f64,
    /// Value of the fitted line at the crossover.
    pub y_cross: f64,
    /// Crossover position (in the fitted x variable).
    pub x_cross: f64,
    /// Lower end of the crossover interval where chi^2 <= min + 1 (scaled chi^2 for unweighted fits).
    pub x_cross_lo: f64,
    /// Upper end of that interval.
    pub x_cross_hi: f64,
    /// Number of points.
    pub n_points: usize,
    /// Degrees of freedom N - 4 (two slopes, one level, one crossover).
    pub dof: usize,
    /// chi^2 (weighted fits only).
    pub chi2: Option<f64>,
    /// Q(chi^2 | N - 4) (weighted fits only).
    pub p_value: Option<f64>,
    /// Whether weighted.
    pub weighted: bool,
}

/// Solves the 3x3 symmetric positive-definite system `m p = r` by Cholesky; also returns the
/// inverse of `m` when `inverse` is set. `None` when `m` is not positive definite.
fn solve3(m: [[f64; 3]; 3], r: [f64; 3], inverse: bool) -> Option<([f64; 3], [[f64; 3]; 3])> {
    let mut l = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            let mut v = m[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            if i == j {
                if !(v > 0.0 && v.is_finite()) {
                    return None;
                }
                l[i][i] = v.sqrt();
            } else {
                l[i][j] = v / l[j][j];
            }
        }
    }
    let solve = |b: [f64; 3]| {
        let mut z = [0.0; 3];
        for i in 0..3 {
            let mut v = b[i];
            for k in 0..i {
                v -= l[i][k] * z[k];
            }
            z[i] = v / l[i][i];
        }
        let mut x = [0.0; 3];
        for i in (0..3).rev() {
            let mut v = z[i];
            for k in i + 1..3 {
                v -= l[k][i] * x[k];
            }
            x[i] = v / l[i][i];
        }
        x
    };
    let p = solve(r);
    let mut inv = [[0.0; 3]; 3];
    if inverse {
        for c in 0..3 {
            let mut e = [0.0; 3];
            e[c] = 1.0;
            let col = solve(e);
            for rr in 0..3 {
                inv[rr][c] = col[rr];
            }
        }
    }
    Some((p, inv))
}

/// The hinge (broken line at `xc`) fitted by weighted least squares: parameters (level at the
/// crossover, slope below, slope above), their unscaled covariance (when asked) and chi^2.
fn hinge_solve(
    x: &[f64],
    y: &[f64],
    w: &[f64],
    xc: f64,
    covariance: bool,
) -> Option<([f64; 3], [[f64; 3]; 3], f64)> {
    let mut nm = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for i in 0..x.len() {
        let b = [1.0, (x[i] - xc).min(0.0), (x[i] - xc).max(0.0)];
        for r in 0..3 {
            rhs[r] += w[i] * b[r] * y[i];
            for c in 0..3 {
                nm[r][c] += w[i] * b[r] * b[c];
            }
        }
    }
    let (p, cov) = solve3(nm, rhs, covariance)?;
    let mut chi2 = 0.0;
    for i in 0..x.len() {
        let f = p[0] + p[1] * (x[i] - xc).min(0.0) + p[2] * (x[i] - xc).max(0.0);
        chi2 += w[i] * (y[i] - f) * (y[i] - f);
    }
    Some((p, cov, chi2))
}

/// Fits a continuous broken line with a free crossover; needs at least 3
/// points on each side of the crossover (so at least 6 points). The
/// crossover is searched on a grid of 200 positions between the 3rd and the
/// (N-2)th point (x sorted), refined around the best position.
pub fn fit_broken_line(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<BrokenLineFit, FitError> {
    let n = x.len();
    if n < 6 {
        return Err(FitError::TooFewPoints {
            found: n,
            needed: 6,
            what: "a two-regime fit",
        });
    }
    if y.len() != n || sigma.is_some_and(|s| s.len() != n) {
        return Err(FitError::LengthMismatch);
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(FitError::NonFinite);
    }
    let w: Vec<f64> = match sigma {
        Some(s) => {
            if s.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(FitError::BadSigma);
            }
            s.iter().map(|v| 1.0 / (v * v)).collect()
        }
        None => vec![1.0; n],
    };
    let mut xs: Vec<f64> = x.to_vec();
    xs.sort_by(f64::total_cmp);
    let (lo, hi) = (xs[2], xs[n - 3]);
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Err(FitError::NoCrossoverRoom);
    }
    let grid = 200;
    let eval = |xc: f64| {
        hinge_solve(x, y, &w, xc, false)
            .map(|r| r.2)
            .unwrap_or(f64::INFINITY)
    };
    let cand: Vec<f64> = (0..=grid)
        .map(|i| lo + (hi - lo) * i as f64 / grid as f64)
        .collect();
    let chis: Vec<f64> = cand.iter().map(|&c| eval(c)).collect();
    let (ib, _) = chis
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .ok_or(FitError::Singular)?;
    // refine with a fine grid in the neighbouring cells
    let (a, b) = (cand[ib.saturating_sub(1)], cand[(ib + 1).min(grid)]);
    let mut best = (cand[ib], chis[ib]);
    for i in 0..=100 {
        let c = a + (b - a) * i as f64 / 100.0;
        let v = eval(c);
        if v < best.1 {
            best = (c, v);
        }
    }
    let (xc, chi_min) = best;
    if !chi_min.is_finite() {
        return Err(FitError::Singular);
    }
    let (p, cov, chi2) = hinge_solve(x, y, &w, xc, true).ok_or(FitError::Singular)?;
    let dof = n.saturating_sub(4);
    let scale = if sigma.is_some() {
        1.0
    } else if dof > 0 {
        chi2 / dof as f64
    } else {
        f64::NAN
    };
    let thresh = chi_min + if sigma.is_some() { 1.0 } else { scale };
    let inside: Vec<f64> = cand
        .iter()
        .zip(&chis)
        .filter(|(_, v)| **v <= thresh)
        .map(|(c, _)| *c)
        .collect();
    let (clo, chi) = (
        inside.first().copied().unwrap_or(xc).min(xc),
        inside.last().copied().unwrap_or(xc).max(xc),
    );
    Ok(BrokenLineFit {
        slope1: p[1],
        slope1_err: (cov[1][1] * scale).sqrt(),
        slope2: p[2],
        slope2_err: (cov[2][2] * scale).sqrt(),
        y_cross: p[0],
        x_cross: xc,
        x_cross_lo: clo,
        x_cross_hi: chi,
        n_points: n,
        dof,
        chi2: sigma.map(|_| chi2),
        p_value: if sigma.is_some() {
            chi2_survival(chi2, dof)
        } else {
            None
        },
        weighted: sigma.is_some(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_by_hand() {
        // y = 1 + 2x through 4 points, sigma = 0.5: chi^2 = 0, Q = 1
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 3.0, 5.0, 7.0];
        let f = fit_line(&x, &y, Some(&[0.5; 4])).unwrap();
        assert!((f.slope - 2.0).abs() < 1e-12 && (f.intercept - 1.0).abs() < 1e-12);
        // var(slope) = sigma^2 / sum (x - xm)^2 = 0.25 / 5
        assert!((f.slope_err - (0.05f64).sqrt()).abs() < 1e-12);
        // var(intercept) = sigma^2 (1/N + xm^2 / Sxx) = 0.25 (0.25 + 2.25/5)
        assert!((f.intercept_err - (0.25f64 * (0.25 + 0.45)).sqrt()).abs() < 1e-12);
        assert_eq!((f.dof, f.chi2, f.p_value), (2, Some(0.0), Some(1.0)));
    }

    #[test]
    fn chi2_and_p_by_hand() {
        // residuals +1, -1, -1, +1 around y = 0 with sigma 1: chi^2 = 4, dof 1... (3 points here)
        let f = fit_line(&[0.0, 1.0, 2.0], &[1.0, -2.0, 1.0], Some(&[1.0; 3])).unwrap();
        // best line is y = 0 (slope 0): chi^2 = 1 + 4 + 1 = 6, Q(6 | 1) = 0.014306
        assert!(f.slope.abs() < 1e-12 && (f.chi2.unwrap() - 6.0).abs() < 1e-12);
        assert!((f.p_value.unwrap() - 0.014306).abs() < 1e-5);
        // unweighted: s^2 = 6 / 1, var slope = s^2 / Sxx = 6 / 2
        let u = fit_line(&[0.0, 1.0, 2.0], &[1.0, -2.0, 1.0], None).unwrap();
        assert!((u.slope_err - 3f64.sqrt()).abs() < 1e-12 && u.p_value.is_none() && !u.weighted);
    }

    #[test]
    fn fit_errors() {
        assert!(matches!(
            fit_line(&[1.0, 2.0], &[1.0, 2.0], None),
            Err(FitError::TooFewPoints {
                found: 2,
                needed: 3,
                ..
            })
        ));
        assert!(
            fit_line(&[1.0; 3], &[1.0, 2.0, 3.0], None)
                .unwrap_err()
                .to_string()
                .contains("equal")
        );
        assert!(fit_line(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0], Some(&[1.0, 0.0, 1.0])).is_err());
    }

    #[test]
    fn broken_line_recovers_crossover() {
        // slope 1 below x = 2, slope 0.2 above, sigma 0.01 with deterministic +-0.005 jitter
        let x: Vec<f64> = (0..40).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = x.iter().enumerate().map(|(i, &v)| if v < 2.0 { v } else { 2.0 + 0.2 * (v - 2.0) } + if i % 2 == 0 { 0.005 } else { -0.005 }).collect();
        let f = fit_broken_line(&x, &y, Some(&[0.01; 40])).unwrap();
        // tolerances: crossover 0.02, slopes 0.01
        assert!((f.x_cross - 2.0).abs() < 0.02, "{f:?}");
        assert!(
            (f.slope1 - 1.0).abs() < 0.01 && (f.slope2 - 0.2).abs() < 0.01,
            "{f:?}"
        );
        assert!(f.x_cross_lo <= f.x_cross && f.x_cross <= f.x_cross_hi);
        assert_eq!(f.dof, 36);
        assert!(fit_broken_line(&x[..5], &y[..5], None).is_err());
    }
}
