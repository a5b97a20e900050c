//! Validation against growth models with known exponents (fixed seeds).
//! Each tolerance is stated beside its assertion.

mod common;
use cellsim_roughness::*;
use std::f64::consts::TAU;

fn val(e: &Estimate, what: &str) -> (f64, f64) {
    e.value()
        .unwrap_or_else(|| panic!("{what} should be measured, got {e:?}"))
}

#[test]
fn random_deposition_beta_is_one_half() {
    let a = analyze(
        &common::random_deposition(256, 1000, 10, 11),
        None,
        &AnalysisOptions::default(),
    )
    .unwrap();
    let (b, e) = val(&a.exponents.beta, "beta");
    // exact beta = 1/2; tolerance 0.02 (statistical error ~0.002)
    assert!((b - 0.5).abs() < 0.02, "beta = {b} ± {e}");
    // RD columns are independent: C(1,t) = 2 W^2 grows like t, lambda = 1/2 (tol 0.03)
    let (l, _) = val(&a.exponents.lambda, "lambda");
    assert!((l - 0.5).abs() < 0.03, "lambda = {l}");
    // one deposit per column per unit time: v = 1 exactly (tol 1e-3)
    let (v, _) = val(&a.exponents.velocity, "velocity");
    assert!((v - 1.0).abs() < 1e-3, "v = {v}");
    let m = a.exponents.beta.measured().unwrap();
    // ten runs: jackknife error, a Hotelling p-value, each run's own value
    assert_eq!(m.error_method, ErrorMethod::Jackknife { runs: 10 });
    assert!(m.p_value.is_some() && m.window.automatic && !m.fit.weighted);
    assert_eq!(m.per_run.values.len(), 10);
    let pr = m.per_run.mean.unwrap();
    assert!((pr - 0.5).abs() < 0.02, "per-run mean beta = {pr}");
}

#[test]
fn edwards_wilkinson_beta_is_one_quarter() {
    let a = analyze(
        &common::edwards_wilkinson(1024, 300, 10, 21),
        None,
        &AnalysisOptions::default(),
    )
    .unwrap();
    eprintln!("{:?}", a.exponents.beta.measured().map(|m| &m.window));
    let (b, e) = val(&a.exponents.beta, "beta");
    // beta = 1/4; tolerance 0.03 (early-time lattice corrections push it up)
    assert!((b - 0.25).abs() < 0.03, "beta = {b} ± {e}");
}

#[test]
fn rsos_growth_is_kpz() {
    let a = analyze(
        &common::rsos(1024, 1000, 10, 31),
        None,
        &AnalysisOptions::default(),
    )
    .unwrap();
    let (b, e) = val(&a.exponents.beta, "beta");
    // KPZ beta = 1/3, approached from below in RSOS; finite-time tolerance 0.04
    assert!((b - 1.0 / 3.0).abs() < 0.04, "beta = {b} ± {e}");
    assert!(
        b < 1.0 / 3.0 + 0.01,
        "effective beta approaches 1/3 from below, got {b}"
    );
    // velocity of RSOS (Kim-Kosterlitz) in 1+1 d is about 0.42 per attempt per site (tol 0.02)
    let (v, _) = val(&a.exponents.velocity, "velocity");
    assert!((v - 0.42).abs() < 0.02, "v = {v}");
}

#[test]
fn rsos_saturated_roughness_is_one_half() {
    let a = analyze(
        &common::rsos(128, 8000, 10, 41),
        None,
        &AnalysisOptions::default(),
    )
    .unwrap();
    // KPZ alpha = alpha_loc = zeta = 1/2 in the saturated regime; L = 128 tolerance 0.1
    for (name, e) in [
        ("alpha", &a.exponents.alpha),
        ("alpha_loc", &a.exponents.alpha_loc),
        ("zeta", &a.exponents.zeta),
    ] {
        let (x, s) = val(e, name);
        assert!((x - 0.5).abs() < 0.1, "{name} = {x} ± {s}");
    }
    // no anomaly: alpha and alpha_loc agree
    assert_eq!(a.classification.intrinsic_anomalous, Some(false));
    assert_eq!(a.classification.super_roughening, Some(false));
}

#[test]
fn self_affine_profiles_recover_h() {
    for (h, seed) in [(0.3, 51), (0.7, 52)] {
        let a = analyze(
            &common::self_affine(4096, h, 10, seed),
            None,
            &AnalysisOptions::default(),
        )
        .unwrap();
        let (al, _) = val(&a.exponents.alpha, "alpha");
        // spectral fit of an exact power law: tolerance 0.03
        assert!((al - h).abs() < 0.03, "H = {h}: alpha = {al}");
        // real-space estimators have known finite-window bias (strongest at small H): tolerance 0.07
        let (aloc, _) = val(&a.exponents.alpha_loc, "alpha_loc");
        assert!((aloc - h).abs() < 0.07, "H = {h}: alpha_loc = {aloc}");
        let (z, _) = val(&a.exponents.zeta, "zeta");
        assert!((z - h).abs() < 0.07, "H = {h}: zeta = {z}");
        // W for a single time: beta undefined, with a reason, not NaN
        assert!(matches!(a.exponents.beta, Estimate::Undefined { .. }));
    }
}

fn assert_flat_undefined(a: &Analysis) {
    let e = &a.exponents;
    for (name, x) in [
        ("beta", &e.beta),
        ("alpha_loc", &e.alpha_loc),
        ("zeta", &e.zeta),
        ("alpha", &e.alpha),
        ("lambda", &e.lambda),
    ] {
        match x {
            Estimate::Undefined { reason } => assert!(reason.contains("zero"), "{name}: {reason}"),
            Estimate::Measured(m) => panic!(
                "{name} should be undefined for a flat front, got {}",
                m.value
            ),
        }
    }
    assert!(matches!(e.zeta_two_regime, TwoRegime::Undefined { .. }));
    let json = serde_json::to_string(&a.exponents_json("test")).unwrap();
    assert!(!json.contains("NaN") && json.contains("undefined"));
    assert_eq!(a.classification.class, "unclassified");
}

#[test]
fn straight_line_has_zero_width_and_no_exponents() {
    let snaps = (0..20)
        .map(|t| Snapshot {
            t: t as f64,
            origin: 0.0,
            step: 1.0,
            fronts: vec![vec![3.0 * t as f64; 1024]; 3],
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
    assert_flat_undefined(&a);
    assert!(a.series.width.y.iter().all(|w| *w == 0.0));
    // velocity 3 exactly (tol 1e-12); identical runs: no spread, so a zero error and no
    // p-value, with the reason
    let (v, e) = val(&a.exponents.velocity, "velocity");
    assert!((v - 3.0).abs() < 1e-12 && e == 0.0, "v = {v} ± {e}");
    let m = a.exponents.velocity.measured().unwrap();
    assert!(matches!(&m.goodness, Goodness::NotTested { .. }));
    // with four identical runs the reason is the singular covariance
    let four = FrontEnsemble::new(
        Geometry::Linear,
        true,
        (0..4).map(|r| r.to_string()).collect(),
        ens.snapshots()
            .iter()
            .map(|s| Snapshot {
                fronts: vec![s.fronts[0].clone(); 4],
                ..s.clone()
            })
            .collect(),
    )
    .unwrap();
    let a4 = analyze(&four, None, &AnalysisOptions::default()).unwrap();
    let g = &a4.exponents.velocity.measured().unwrap().goodness;
    assert!(
        matches!(g, Goodness::NotTested { reason } if reason.contains("do not vary")),
        "{g:?}"
    );
    // a straight line has d_f = 1; box counting of a finite segment counts
    // L/eps + 1 boxes, which lowers the slope slightly: tolerance 0.03
    let (d, _) = val(&a.exponents.df_front, "d_f");
    assert!((d - 1.0).abs() < 0.03, "d_f = {d}");
}

#[test]
fn perfect_circle_front_and_point_set() {
    // radial fronts r(theta) = R(t) = 10 + 2t
    let n = 1024;
    let snaps = (1..=12)
        .map(|t| Snapshot {
            t: t as f64,
            origin: 0.0,
            step: TAU / n as f64,
            fronts: vec![vec![100.0 + 2.0 * t as f64; n]; 2],
        })
        .collect();
    let ens =
        FrontEnsemble::new(Geometry::Radial, true, vec!["0".into(), "1".into()], snaps).unwrap();
    let a = analyze(&ens, None, &AnalysisOptions::default()).unwrap();
    assert_flat_undefined(&a);
    let (v, _) = val(&a.exponents.velocity, "velocity");
    assert!((v - 2.0).abs() < 1e-9);
    // the circle's curve has d_f = 1 (tol 0.03)
    let (d, _) = val(&a.exponents.df_front, "d_f front");
    assert!((d - 1.0).abs() < 0.03, "d_f = {d}");
    // the same circle as a point set off the origin: roundoff-level radii are zero width
    let pts: Vec<[f64; 2]> = (0..4096)
        .map(|i| {
            let th = TAU * i as f64 / 4096.0;
            [7.5 + 100.0 * th.cos(), -3.25 + 100.0 * th.sin()]
        })
        .collect();
    let pe = PointEnsemble {
        runs: vec!["0".into(), "1".into()],
        snapshots: (1..=5)
            .map(|t| PointSnapshot {
                t: t as f64,
                points: vec![pts.clone(), pts.clone()],
            })
            .collect(),
    };
    let fe = extract_fronts(&pe, Geometry::Radial, &ExtractOptions::default()).unwrap();
    let a = analyze(&fe, Some(&pe), &AnalysisOptions::default()).unwrap();
    assert_flat_undefined(&a);
    // mean radius 100 (tol 1e-9)
    assert!((a.series.mean_height.y[0] - 100.0).abs() < 1e-9);
}

#[test]
fn filled_disk_has_dimension_two() {
    let pe = common::single_time_points(
        vec![
            common::disk(300.0, [0.0, 0.0]),
            common::disk(300.0, [0.4, 0.2]),
            common::disk(300.0, [0.1, 0.7]),
        ],
        1.0,
    );
    let fe = extract_fronts(&pe, Geometry::Radial, &ExtractOptions::default()).unwrap();
    let a = analyze(&fe, Some(&pe), &AnalysisOptions::default()).unwrap();
    let (d, e) = val(&a.exponents.df_colony, "d_f colony");
    // d_f = 2, lowered by the boundary's 2 pi R / eps boxes at the largest boxes: the boxes
    // that meet an ideal disk of radius 300 give, over the same window and fit, the value below
    let m = a.exponents.df_colony.measured().unwrap();
    let sizes: Vec<f64> = a
        .box_counts_colony
        .as_ref()
        .unwrap()
        .counts
        .x
        .iter()
        .copied()
        .filter(|&s| s >= m.window.lo && s <= m.window.hi)
        .collect();
    let ideal: Vec<(f64, f64)> = sizes
        .iter()
        .map(|&eps| {
            let r = 300.0;
            let k = (2.0 * r / eps).ceil() as i64 + 1;
            let mut n = 0;
            for i in 0..k {
                for j in 0..k {
                    let (x0, y0) = (-r + i as f64 * eps, -r + j as f64 * eps);
                    let cx = 0f64.clamp(x0, x0 + eps);
                    let cy = 0f64.clamp(y0, y0 + eps);
                    n += (cx * cx + cy * cy <= r * r) as usize;
                }
            }
            (eps.log10(), (n as f64).log10())
        })
        .collect();
    let (mx, my) = (
        ideal.iter().map(|p| p.0).sum::<f64>() / ideal.len() as f64,
        ideal.iter().map(|p| p.1).sum::<f64>() / ideal.len() as f64,
    );
    let slope = ideal.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / ideal.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    // the lattice disks and the ideal one: tolerance 0.01
    assert!(
        (d + slope).abs() < 0.01,
        "d_f = {d} ± {e}, ideal disk {}",
        -slope
    );
    assert!((d - 2.0).abs() < 0.1, "d_f = {d} ± {e}");
    let (df, _) = val(&a.exponents.df_front, "d_f front");
    // its front is a (lattice) circle: d_f = 1, tolerance 0.05
    assert!((df - 1.0).abs() < 0.05, "front d_f = {df}");
}

#[test]
fn dla_cluster_dimension_in_literature_range() {
    let clusters: Vec<Vec<[f64; 2]>> = (0..2).map(|s| common::dla(6000, 61 + s)).collect();
    let pe = common::single_time_points(clusters, 1.0);
    let fe = extract_fronts(
        &pe,
        Geometry::Radial,
        &ExtractOptions {
            max_empty_fraction: 0.9,
            ..Default::default()
        },
    )
    .unwrap();
    let a = analyze(&fe, Some(&pe), &AnalysisOptions::default()).unwrap();
    let (d, e) = val(&a.exponents.df_colony, "d_f colony");
    // DLA: 1.71 asymptotically; box counting of on-lattice clusters of a few
    // thousand particles gives lower effective values, about 1.55–1.70
    assert!((1.5..=1.78).contains(&d), "d_f = {d} ± {e}");
}

#[test]
fn single_run_gives_unweighted_fits_and_says_so() {
    let a = analyze(
        &common::random_deposition(128, 300, 1, 71),
        None,
        &AnalysisOptions::default(),
    )
    .unwrap();
    assert_eq!(a.error_method, ErrorMethod::SingleRunResidual);
    let m = a.exponents.beta.measured().unwrap();
    assert!(!m.fit.weighted && m.p_value.is_none() && m.fit.chi2.is_none());
    assert!(matches!(&m.goodness, Goodness::NotTested { reason } if reason.contains("one run")));
    assert!(m.error > 0.0);
    assert!(a.notes.iter().any(|n| n.starts_with("single run")));
    assert!(a.summary_table().contains("SINGLE RUN"));
    let j = a.exponents_json("x");
    assert_eq!(j["error_method"]["method"], "single_run_residual");
    // still beta = 1/2 (tol 0.05, one run)
    assert!((m.value - 0.5).abs() < 0.05, "beta = {}", m.value);
}

#[test]
fn explicit_windows_are_used_and_reported() {
    let ens = common::random_deposition(128, 1000, 4, 81);
    let opts = AnalysisOptions {
        windows: FitWindows {
            beta: Some((10.0, 100.0)),
            ..Default::default()
        },
        ..Default::default()
    };
    let a = analyze(&ens, None, &opts).unwrap();
    let m = a.exponents.beta.measured().unwrap();
    assert_eq!(
        (m.window.lo, m.window.hi, m.window.automatic),
        (10.0, 100.0, false)
    );
    // times 10..100 at 8 per decade: 9 points
    assert_eq!(m.fit.n_points, 9);
    let opts = AnalysisOptions {
        windows: FitWindows {
            beta: Some((10.0, 11.0)),
            ..Default::default()
        },
        ..Default::default()
    };
    let a = analyze(&ens, None, &opts).unwrap();
    match &a.exponents.beta {
        Estimate::Undefined { reason } => assert!(reason.contains("at least 3"), "{reason}"),
        other => panic!("expected undefined, got {other:?}"),
    }
    let bad = AnalysisOptions {
        windows: FitWindows {
            zeta: Some((5.0, 1.0)),
            ..Default::default()
        },
        ..Default::default()
    };
    let err = analyze(&ens, None, &bad).unwrap_err().to_string();
    assert!(
        err.contains("zeta window") && err.contains("A < B"),
        "{err}"
    );
}

#[test]
fn local_linear_detrending_option() {
    let ens = common::self_affine(2048, 0.7, 4, 91);
    let opts = AnalysisOptions {
        detrend: Detrend::LocalLinear,
        ..Default::default()
    };
    let a = analyze(&ens, None, &opts).unwrap();
    let b = analyze(&ens, None, &AnalysisOptions::default()).unwrap();
    // detrending removes part of the variance: w is smaller at every l > 2
    let (wl, wm) = (&a.curves[0].local_width.y, &b.curves[0].local_width.y);
    assert!(wl.iter().zip(wm).skip(1).all(|(x, y)| x < y));
    let (al, _) = val(&a.exponents.alpha_loc, "alpha_loc");
    // still near H = 0.7 (tolerance 0.1)
    assert!((al - 0.7).abs() < 0.1, "alpha_loc (detrended) = {al}");
}

#[test]
fn outputs_are_written() {
    let a = analyze(
        &common::rsos(128, 300, 3, 101),
        None,
        &AnalysisOptions::default(),
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("cellsim-roughness-out-{}", std::process::id()));
    let files = io::write_all(&a, "rsos", &dir).unwrap();
    for f in &files {
        let name = f.file_name().unwrap().to_str().unwrap();
        assert!(
            io::OUTPUT_FILES.contains(&name),
            "{name} is not in OUTPUT_FILES"
        );
    }
    for name in [
        "exponents.json",
        "timeseries.csv",
        "local_width.csv",
        "correlation.csv",
        "structure_factor.csv",
        "width.svg",
        "width.png",
        "local_width.png",
        "correlation.png",
        "structure_factor.png",
        "box_counts.png",
    ] {
        assert!(
            files.iter().any(|f| f.ends_with(name)),
            "{name} missing from {files:?}"
        );
        assert!(
            std::fs::metadata(dir.join(name)).unwrap().len() > 100,
            "{name} is empty"
        );
    }
    let png = std::fs::read(dir.join("width.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("exponents.json")).unwrap())
            .unwrap();
    assert_eq!(j["n_runs"], 3);
    assert_eq!(j["exponents"]["beta"]["status"], "measured");
    assert!(j["exponents"]["beta"]["window"]["lo"].is_number());
    // three runs: a jackknife error, each run's value, and no p-value (it needs four runs)
    assert_eq!(
        j["exponents"]["beta"]["error_method"]["method"],
        "jackknife"
    );
    assert_eq!(
        j["exponents"]["beta"]["per_run"]["values"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    assert!(j["exponents"]["beta"]["p_value"].is_null());
    assert!(
        j["exponents"]["beta"]["goodness"]["reason"]
            .as_str()
            .unwrap()
            .contains("at least 4")
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A colony-like disk of radius `r`: a triangular lattice of spacing 1.7 (cell centres in a
/// packed colony), turned and shifted at random, each point moved by up to 0.3 in each
/// direction.
fn jittered_disk(r: f64, g: &mut rand_chacha::ChaCha8Rng) -> Vec<[f64; 2]> {
    let a = 1.7;
    let (turn, sx, sy) = (
        TAU * common::uniform(g),
        a * common::uniform(g),
        a * common::uniform(g),
    );
    let (c, s) = (turn.cos(), turn.sin());
    let k = (r / a).ceil() as i64 + 2;
    let mut pts = Vec::new();
    for i in -k..=k {
        for j in -k..=k {
            let (u, v) = (
                sx + a * (i as f64 + 0.5 * j as f64),
                sy + a * 0.75f64.sqrt() * j as f64,
            );
            let (x, y) = (c * u - s * v, s * u + c * v);
            if x.hypot(y) <= r {
                pts.push([
                    x + 0.6 * (common::uniform(g) - 0.5),
                    y + 0.6 * (common::uniform(g) - 0.5),
                ]);
            }
        }
    }
    pts
}

/// Four runs of a disk growing at dR/dt = 1.5 from R = 6 to 28.5 (45 to 1,000 points), drawn
/// anew at every time.
fn growing_disks() -> PointEnsemble {
    let mut g = common::rng(97);
    let times: Vec<f64> = (0..=15).map(f64::from).collect();
    let mut snaps: Vec<PointSnapshot> = times
        .iter()
        .map(|&t| PointSnapshot {
            t,
            points: Vec::new(),
        })
        .collect();
    for _ in 0..4 {
        for s in &mut snaps {
            s.points.push(jittered_disk(6.0 + 1.5 * s.t, &mut g));
        }
    }
    PointEnsemble {
        runs: (0..4).map(|r| r.to_string()).collect(),
        snapshots: snaps,
    }
}

#[test]
fn radial_fronts_of_a_disk_growing_at_a_known_rate_give_its_velocity() {
    let pe = growing_disks();
    for (what, opts) in [
        ("default bins", ExtractOptions::default()),
        (
            "arc length 2.5",
            ExtractOptions {
                arc_length: Some(2.5),
                ..Default::default()
            },
        ),
    ] {
        let fe = extract_fronts(&pe, Geometry::Radial, &opts).unwrap();
        let a = analyze(&fe, Some(&pe), &AnalysisOptions::default()).unwrap();
        let (v, e) = val(&a.exponents.velocity, "velocity");
        // dR/dt = 1.5 exactly; the outermost point of a bin lies a bias below R that is the
        // same at every time when a bin covers the same arc: tolerance 2 % (0.03)
        assert!((v - 1.5).abs() < 0.03, "{what}: v = {v} ± {e}");
    }
    // The bins' arc: 2.5 at the front's radius, so about 2 pi 28 / 2.5 = 70 bins at the end.
    let fe = extract_fronts(
        &pe,
        Geometry::Radial,
        &ExtractOptions {
            arc_length: Some(2.5),
            ..Default::default()
        },
    )
    .unwrap();
    let last = fe.snapshots().last().unwrap();
    let n = last.fronts[0].len();
    assert!((66..=72).contains(&n), "{n} bins at R = 28.5");
}

#[test]
fn doubling_the_bins_lowers_the_mean_radius_of_a_disk() {
    // The mechanism a bin count that doubles with the point count suffers from: the same
    // disks (R = 15, about 280 points) give a mean outermost radius lower by 0.15 or more with
    // 16 bins than with 8 (about 0.25 on these disks); with bins of one arc length the jump
    // cannot happen.
    let mut g = common::rng(5);
    let pe = common::single_time_points((0..8).map(|_| jittered_disk(15.0, &mut g)).collect(), 1.0);
    let mean_radius = |bins: usize| {
        let fe = extract_fronts(
            &pe,
            Geometry::Radial,
            &ExtractOptions {
                bins: Some(bins),
                ..Default::default()
            },
        )
        .unwrap();
        let fronts = &fe.snapshots()[0].fronts;
        fronts.iter().flatten().sum::<f64>() / (fronts.len() * bins) as f64
    };
    let (r8, r16) = (mean_radius(8), mean_radius(16));
    eprintln!("mean radius: 8 bins {r8:.3}, 16 bins {r16:.3}");
    assert!(r8 - r16 > 0.15, "8 bins {r8}, 16 bins {r16}");
}
