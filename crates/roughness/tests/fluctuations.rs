//! The one-point distribution and the covariance of height fluctuations against models whose
//! distributions are known: the KPZ class (RSOS, flat: Tracy–Widom GOE) and Edwards–Wilkinson
//! (Gaussian).

mod common;
use cellsim_roughness::*;

fn options(times: &[f64]) -> AnalysisOptions {
    AnalysisOptions {
        curve_times: CurveTimes::Times(times.to_vec()),
        ..Default::default()
    }
}

/// Mean of a curve's values (and of their errors) over the times in [lo, hi].
fn late_mean(c: &Curve, lo: f64, hi: f64) -> (f64, f64) {
    let se = c.se.as_ref().expect("several runs");
    let idx: Vec<usize> = (0..c.x.len())
        .filter(|&i| c.x[i] >= lo && c.x[i] <= hi)
        .collect();
    let n = idx.len() as f64;
    (
        idx.iter().map(|&i| c.y[i]).sum::<f64>() / n,
        idx.iter().map(|&i| se[i]).sum::<f64>() / n,
    )
}

#[test]
fn rsos_fluctuations_approach_tracy_widom_goe() {
    // 32 runs of L = 8192 to t = 562: the correlation length (about 40 at the end) stays far
    // below L, so the front is in its growth regime throughout
    let ens = common::rsos(8192, 562, 32, 77);
    let a = analyze(&ens, None, &options(&[100.0, 562.0])).unwrap();
    let f = &a.fluctuations;
    let goe = REFERENCE_DISTRIBUTIONS[0];
    // RSOS has a negative nonlinearity (lambda < 0), so h - <h> is skewed to the negative side:
    // the skewness tends to -0.2935. Its magnitude grows from about 0.15 at t = 10 (the
    // finite-time correction, of order t^-1/3) to 0.26-0.30 at t >= 100; averaged over
    // t = 100..562 it lies within 0.05 of the GOE value, and the excess kurtosis within 0.08.
    let (sk, sk_err) = late_mean(&f.skewness, 100.0, 562.0);
    let (ku, ku_err) = late_mean(&f.excess_kurtosis, 100.0, 562.0);
    assert!(
        (sk + goe.skewness).abs() < 0.05,
        "skewness {sk} ± {sk_err}, GOE -{}",
        goe.skewness
    );
    assert!(
        (ku - goe.excess_kurtosis).abs() < 0.08,
        "excess kurtosis {ku} ± {ku_err}, GOE {}",
        goe.excess_kurtosis
    );
    let (early, _) = late_mean(&f.skewness, 9.0, 11.0);
    assert!(
        early.abs() < sk.abs() - 0.05,
        "the skewness at t = 10 ({early}) should be well short of its late value ({sk})"
    );
    // jackknife errors over 32 runs: a few hundredths
    assert!(sk_err > 0.003 && sk_err < 0.04, "skewness error {sk_err}");
    // the summary at the analysis time carries the references
    let d = f.at_analysis_time.as_ref().unwrap();
    assert_eq!(d.t, 562.0);
    assert_eq!(d.references.len(), 3);
    // the correlation length grows as t^(1/z), z = 3/2 for KPZ: between t = 100 and 562,
    // log(xi ratio) / log 5.62 = 2/3 within 0.08
    let xi: Vec<f64> = f
        .covariance
        .iter()
        .map(|c| c.correlation_length.unwrap())
        .collect();
    assert_eq!(f.covariance.len(), 2);
    let inv_z = (xi[1] / xi[0]).ln() / 5.62f64.ln();
    assert!(
        (inv_z - 2.0 / 3.0).abs() < 0.08,
        "1/z = {inv_z} (xi {xi:?})"
    );
    // rescaled by xi, the normalised covariance collapses: at l / xi = 0.5, 1, 2 the two
    // times agree within 0.05
    let at = |c: &Covariance, u: f64| {
        let l = u * c.correlation_length.unwrap();
        let x = &c.normalised.x;
        let i = x.iter().position(|&v| v >= l).unwrap();
        let w = (l - x[i - 1]) / (x[i] - x[i - 1]);
        c.normalised.y[i - 1] * (1.0 - w) + c.normalised.y[i] * w
    };
    for u in [0.5, 1.0, 2.0] {
        let (g0, g1) = (at(&f.covariance[0], u), at(&f.covariance[1], u));
        assert!((g0 - g1).abs() < 0.05, "l / xi = {u}: {g0} vs {g1}");
    }
    let g1 = at(&f.covariance[1], 1.0);
    assert!(
        (g1 - (-1.0f64).exp()).abs() < 1e-9,
        "normalised covariance at xi: {g1}"
    );
}

#[test]
fn edwards_wilkinson_fluctuations_are_gaussian() {
    let ens = common::edwards_wilkinson(4096, 300, 10, 91);
    let a = analyze(&ens, None, &options(&[30.0, 300.0])).unwrap();
    let f = &a.fluctuations;
    // a linear equation driven by Gaussian noise: skewness and excess kurtosis 0; over
    // t = 30..300, within 0.03 and within three errors
    let (sk, sk_err) = late_mean(&f.skewness, 30.0, 300.0);
    let (ku, ku_err) = late_mean(&f.excess_kurtosis, 30.0, 300.0);
    assert!(
        sk.abs() < 0.03 && sk.abs() < 3.0 * sk_err,
        "skewness {sk} ± {sk_err}"
    );
    assert!(
        ku.abs() < 0.03 && ku.abs() < 3.0 * ku_err,
        "kurtosis {ku} ± {ku_err}"
    );
    // EW: xi ~ t^(1/2) (z = 2), within 0.08
    let xi: Vec<f64> = f
        .covariance
        .iter()
        .map(|c| c.correlation_length.unwrap())
        .collect();
    let inv_z = (xi[1] / xi[0]).ln() / 10f64.ln();
    assert!((inv_z - 0.5).abs() < 0.08, "1/z = {inv_z} (xi {xi:?})");
}

#[test]
fn flat_fronts_have_no_distribution() {
    let snaps = (1..=5)
        .map(|t| Snapshot {
            t: t as f64,
            origin: 0.0,
            step: 1.0,
            fronts: vec![vec![2.0 * t as f64; 64]; 3],
        })
        .collect();
    let ens = FrontEnsemble::new(
        Geometry::Linear,
        true,
        vec!["a".into(), "b".into(), "c".into()],
        snaps,
    )
    .unwrap();
    let a = analyze(&ens, None, &AnalysisOptions::default()).unwrap();
    assert!(a.fluctuations.skewness.x.is_empty());
    assert!(a.fluctuations.at_analysis_time.is_none());
    assert!(a.fluctuations.covariance.is_empty());
}
