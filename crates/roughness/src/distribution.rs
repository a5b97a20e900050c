//! Beyond exponents: the one-point distribution of the height fluctuations and their two-point
//! spatial covariance, as KPZ experiments analyse fronts (Takeuchi and Sano).
//!
//! The fluctuation is dh = h(x,t) - ⟨h⟩(t), with ⟨h⟩(t) the average over every point of every
//! run at time t (for radial fronts r(theta,t) - ⟨R⟩(t)). Its skewness
//! ⟨dh^3⟩ / ⟨dh^2⟩^(3/2) and excess kurtosis ⟨dh^4⟩ / ⟨dh^2⟩^2 - 3 pool every point of every
//! run; their errors are the delete-one jackknife over runs. In the KPZ class they tend to the
//! Tracy–Widom values (GOE for flat fronts, GUE for circular ones), with the sign of the
//! skewness that of the nonlinearity lambda; Edwards–Wilkinson fronts are Gaussian.

use crate::estimate::Curve;
use crate::resample::{jackknife_error, jackknife_se};
use crate::stats::Spectral;
use serde::Serialize;

/// Reference moments of a one-point distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Moments {
    /// Name.
    pub name: &'static str,
    /// Skewness.
    pub skewness: f64,
    /// Excess kurtosis.
    pub excess_kurtosis: f64,
}

/// Tracy–Widom GOE (flat KPZ fronts), GUE (circular KPZ fronts) and the Gaussian (EW).
pub const REFERENCE_DISTRIBUTIONS: [Moments; 3] = [
    Moments {
        name: "Tracy-Widom GOE (flat KPZ)",
        skewness: 0.2935,
        excess_kurtosis: 0.1652,
    },
    Moments {
        name: "Tracy-Widom GUE (circular KPZ)",
        skewness: 0.2241,
        excess_kurtosis: 0.0934,
    },
    Moments {
        name: "Gaussian (EW)",
        skewness: 0.0,
        excess_kurtosis: 0.0,
    },
];

/// A value with its jackknife error (`None` for one run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ValueError {
    /// The value.
    pub value: f64,
    /// Its standard error over runs.
    pub error: Option<f64>,
}

/// The one-point distribution at one time, beside the references.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DistributionSummary {
    /// Time.
    pub t: f64,
    /// Skewness of dh.
    pub skewness: ValueError,
    /// Excess kurtosis of dh.
    pub excess_kurtosis: ValueError,
    /// The reference distributions.
    pub references: Vec<Moments>,
}

/// The normalised spatial covariance of the fluctuations at one time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Covariance {
    /// Time.
    pub t: f64,
    /// Variance ⟨dh^2⟩.
    pub variance: f64,
    /// Correlation length xi: the first lateral distance at which the normalised covariance
    /// falls to 1/e (linear interpolation); `None` if it never does within the range.
    pub correlation_length: Option<f64>,
    /// x = l, y = ⟨dh(x + l) dh(x)⟩ / ⟨dh^2⟩, se = jackknife error.
    pub normalised: Curve,
}

/// Power sums of the fluctuations of one run about a centre.
#[derive(Clone, Copy, Default)]
struct Sums {
    n: f64,
    s: [f64; 4],
}

impl Sums {
    fn of(h: &[f64], c: f64) -> Sums {
        let mut s = [0.0; 4];
        for &v in h {
            let d = v - c;
            let d2 = d * d;
            s[0] += d;
            s[1] += d2;
            s[2] += d2 * d;
            s[3] += d2 * d2;
        }
        Sums {
            n: h.len() as f64,
            s,
        }
    }

    fn add(&mut self, o: &Sums, sign: f64) {
        self.n += sign * o.n;
        for k in 0..4 {
            self.s[k] += sign * o.s[k];
        }
    }

    /// (skewness, excess kurtosis) about the mean of the pooled values.
    fn shape(&self) -> (f64, f64) {
        let n = self.n;
        let (a1, a2, a3, a4) = (self.s[0] / n, self.s[1] / n, self.s[2] / n, self.s[3] / n);
        let m = a1;
        let m2 = a2 - m * m;
        let m3 = a3 - 3.0 * m * a2 + 2.0 * m * m * m;
        let m4 = a4 - 4.0 * m * a3 + 6.0 * m * m * a2 - 3.0 * m * m * m * m;
        (m3 / m2.powf(1.5), m4 / (m2 * m2) - 3.0)
    }
}

/// Skewness and excess kurtosis of the fluctuations of one time's fronts (one per run), each
/// with its jackknife error; `None` when the fronts are flat (zero variance).
pub(crate) fn shape_at(fronts: &[Vec<f64>]) -> Option<(ValueError, ValueError)> {
    let n: usize = fronts.iter().map(|f| f.len()).sum();
    let c = fronts.iter().flatten().sum::<f64>() / n as f64;
    let runs: Vec<Sums> = fronts.iter().map(|f| Sums::of(f, c)).collect();
    let mut all = Sums::default();
    for r in &runs {
        all.add(r, 1.0);
    }
    let var = all.s[1] / all.n - (all.s[0] / all.n).powi(2);
    let scale = all.s[1] / all.n;
    if !(var > 1e-18 * scale.max(f64::MIN_POSITIVE) && var > 0.0) {
        return None;
    }
    let (sk, ku) = all.shape();
    let (esk, eku) = if runs.len() >= 2 {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for r in &runs {
            let mut w = all;
            w.add(r, -1.0);
            let (x, y) = w.shape();
            a.push(x);
            b.push(y);
        }
        (Some(jackknife_error(&a)), Some(jackknife_error(&b)))
    } else {
        (None, None)
    };
    Some((
        ValueError {
            value: sk,
            error: esk,
        },
        ValueError {
            value: ku,
            error: eku,
        },
    ))
}

/// The normalised covariance of one time's fronts, lateral spacing `spacing`.
pub(crate) fn covariance_at(
    fronts: &[Vec<f64>],
    t: f64,
    spacing: f64,
    periodic: bool,
    spectral: &mut Spectral,
) -> Option<Covariance> {
    let n: usize = fronts.iter().map(|f| f.len()).sum();
    let c = fronts.iter().flatten().sum::<f64>() / n as f64;
    // per run: sums of dh(x+l) dh(x), their counts, and the sum and count of dh
    let per: Vec<(Vec<f64>, Vec<f64>, f64, f64)> = fronts
        .iter()
        .map(|f| {
            let (a, k) = spectral.autocovariance_sums(f, c, periodic);
            let s: f64 = f.iter().map(|v| v - c).sum();
            (a, k, s, f.len() as f64)
        })
        .collect();
    let len = per.iter().map(|p| p.0.len()).min()?;
    let cov = |skip: Option<usize>| -> Vec<f64> {
        let (mut s, mut m) = (0.0, 0.0);
        for (j, p) in per.iter().enumerate() {
            if Some(j) != skip {
                s += p.2;
                m += p.3;
            }
        }
        let mu = s / m;
        (0..len)
            .map(|l| {
                let (mut a, mut k) = (0.0, 0.0);
                for (j, p) in per.iter().enumerate() {
                    if Some(j) != skip {
                        a += p.0[l];
                        k += p.1[l];
                    }
                }
                a / k - mu * mu
            })
            .collect()
    };
    let full = cov(None);
    let var = full[0];
    if !(var > 0.0 && var.is_finite()) {
        return None;
    }
    let norm: Vec<f64> = full.iter().map(|v| v / var).collect();
    let se = if per.len() >= 2 {
        let js: Vec<Vec<f64>> = (0..per.len())
            .map(|j| {
                let v = cov(Some(j));
                v.iter().map(|x| x / v[0]).collect()
            })
            .collect();
        Some(
            (0..len)
                .map(|l| jackknife_se(&js.iter().map(|v| v[l]).collect::<Vec<_>>()))
                .collect(),
        )
    } else {
        None
    };
    let e = (-1.0f64).exp();
    let xi = norm.windows(2).enumerate().find_map(|(i, w)| {
        (w[0] >= e && w[1] < e).then(|| (i as f64 + (w[0] - e) / (w[0] - w[1])) * spacing)
    });
    Some(Covariance {
        t,
        variance: var,
        correlation_length: xi,
        normalised: Curve {
            x: (0..len).map(|l| l as f64 * spacing).collect(),
            y: norm,
            se,
        },
    })
}
