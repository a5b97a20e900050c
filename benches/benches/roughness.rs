//! Roughness analysis of 1,000 snapshots of 4,096-point RSOS profiles from 10 runs.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use cellsim_roughness::{AnalysisOptions, CurveTimes, FrontEnsemble, Geometry, Snapshot, analyze};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const L: usize = 4096;
const RUNS: usize = 10;
const TIMES: usize = 1000;

fn xorshift(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

/// RSOS fronts: one snapshot per monolayer, t = 1..=1000.
fn ensemble() -> FrontEnsemble {
    let mut fronts: Vec<Vec<Vec<f64>>> = (0..TIMES).map(|_| Vec::with_capacity(RUNS)).collect();
    for r in 0..RUNS {
        let mut s = 0x9E37_79B9_7F4A_7C15u64 ^ (r as u64 + 1);
        let mut h = vec![0i32; L];
        for snap in fronts.iter_mut() {
            for _ in 0..L {
                let i = ((xorshift(&mut s) >> 32) as usize * L) >> 32;
                let hn = h[i] + 1;
                if (hn - h[(i + 1) % L]).abs() <= 1 && (hn - h[(i + L - 1) % L]).abs() <= 1 {
                    h[i] = hn;
                }
            }
            snap.push(h.iter().map(|&v| v as f64).collect());
        }
    }
    let snaps = fronts
        .into_iter()
        .enumerate()
        .map(|(t, f)| Snapshot {
            t: (t + 1) as f64,
            origin: 0.0,
            step: 1.0,
            fronts: f,
        })
        .collect();
    FrontEnsemble::new(
        Geometry::Linear,
        true,
        (0..RUNS).map(|r| r.to_string()).collect(),
        snaps,
    )
    .expect("valid ensemble")
}

fn bench(c: &mut Criterion) {
    let ens = ensemble();
    let mut g = c.benchmark_group("roughness");
    g.sample_size(10);
    g.throughput(Throughput::Elements((TIMES * RUNS) as u64));
    g.bench_function("analyze_1000x10x4096_default_curves", |b| {
        b.iter(|| analyze(black_box(&ens), None, &AnalysisOptions::default()).expect("analysis"))
    });
    let all = AnalysisOptions {
        curve_times: CurveTimes::All,
        ..Default::default()
    };
    g.bench_function("analyze_1000x10x4096_all_curves", |b| {
        b.iter(|| analyze(black_box(&ens), None, &all).expect("analysis"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
