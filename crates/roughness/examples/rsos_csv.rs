//! Writes a `run,t,x,h` CSV of Kim–Kosterlitz RSOS fronts (KPZ class) to
//! the path given as first argument (default `rsos.csv`):
//! `cargo run -p cellsim-roughness --example rsos_csv -- rsos.csv [L] [tmax] [runs]`.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use std::io::Write;

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).cloned().unwrap_or_else(|| "rsos.csv".into());
    let l: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(256);
    let tmax: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(4000);
    let runs: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(10);
    let mut times: Vec<usize> = (0..=((tmax as f64).log10() * 10.0) as usize)
        .map(|i| 10f64.powf(i as f64 / 10.0).round() as usize)
        .collect();
    times.dedup();
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path)?);
    writeln!(out, "run,t,x,h")?;
    for r in 0..runs {
        let mut g = ChaCha8Rng::seed_from_u64(1000 + r as u64);
        let mut h = vec![0i64; l];
        let mut t = 0;
        for &tt in &times {
            while t < tt {
                for _ in 0..l {
                    let i = (((g.next_u64() >> 32) * l as u64) >> 32) as usize;
                    let hn = h[i] + 1;
                    if (hn - h[(i + 1) % l]).abs() <= 1 && (hn - h[(i + l - 1) % l]).abs() <= 1 {
                        h[i] = hn;
                    }
                }
                t += 1;
            }
            for (x, v) in h.iter().enumerate() {
                writeln!(out, "{r},{tt},{x},{v}")?;
            }
        }
    }
    Ok(())
}
