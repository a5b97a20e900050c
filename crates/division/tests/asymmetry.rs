//! Asymmetric division: the fraction a drawn per division, the planes it places, the daughters'
//! volumes against the caps of a sphere cut by those planes, and the symmetric division as it
//! was.

use cellsim_division::{DivisionParams, PlaneMode, sample_normal, split, split_off_centre};
use cellsim_mesh::CellMesh;
use cellsim_mesh::geometry::{mean_radius, shape};
use cellsim_random::{Purpose, stream};

/// The share of a ball of radius `r` beyond a plane at distance `d` from its centre (the
/// volume of the cap of height `r - d`, `pi (r - d)^2 (2 r + d) / 3`, over `4 pi r^3 / 3`).
fn cap_share(r: f64, d: f64) -> f64 {
    (r - d) * (r - d) * (2.0 * r + d) / (4.0 * r * r * r)
}

fn asymmetric() -> DivisionParams {
    DivisionParams {
        plane: PlaneMode::Isotropic,
        asymmetric: true,
        ..DivisionParams::default()
    }
}

#[test]
fn the_fraction_is_uniform_with_mean_one_half_and_keyed_by_step_and_cell() {
    let p = asymmetric();
    let n = 100_000u64;
    let (mut sum, mut sum2) = (0.0, 0.0);
    for id in 0..n {
        let a = p.asymmetry(7, 1000 + id % 13, id);
        assert!((0.0..1.0).contains(&a), "a = {a}");
        sum += a;
        sum2 += a * a;
    }
    let mean = sum / n as f64;
    let var = sum2 / n as f64 - mean * mean;
    // U[0, 1): mean 1/2 with standard error sqrt(1/12) / sqrt(n) = 0.00091, variance 1/12
    // (standard error of the variance sqrt(1/180) / sqrt(n) = 0.00024); both within 5 errors.
    assert!((mean - 0.5).abs() < 5.0 * 0.00091, "mean {mean}");
    assert!((var - 1.0 / 12.0).abs() < 5.0 * 0.00024, "variance {var}");
    // A pure function of (seed, step, id).
    assert_eq!(p.asymmetry(7, 5, 3), p.asymmetry(7, 5, 3));
    assert_ne!(p.asymmetry(7, 5, 3), p.asymmetry(7, 5, 4));
    assert_ne!(p.asymmetry(7, 5, 3), p.asymmetry(7, 6, 3));
    assert_ne!(p.asymmetry(7, 5, 3), p.asymmetry(8, 5, 3));
    // Symmetric: exactly 1/2 and the half gap on both sides.
    let sym = DivisionParams::default();
    assert_eq!(sym.asymmetry(7, 5, 3), 0.5);
    assert_eq!(sym.half_gaps(0.3), (0.1, 0.1));
    // Asymmetric: the gap stays 2 h, split as (1 - a) and a.
    let (h1, h2) = p.half_gaps(0.25);
    assert!((h1 - 0.15).abs() < 1e-15 && (h2 - 0.05).abs() < 1e-15);
}

#[test]
fn daughter_volumes_match_the_caps_of_a_sphere_cut_at_the_drawn_planes() {
    let mesh = CellMesh::c180();
    let (x, y, z) = mesh.rest().coordinates();
    let s = 1.55;
    let c = [2.0, -1.0, 0.9];
    let (x, y, z): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        x.iter().map(|v| s * v + c[0]).collect(),
        y.iter().map(|v| s * v + c[1]).collect(),
        z.iter().map(|v| s * v + c[2]).collect(),
    );
    let t = mesh.topology();
    let v0 = shape(t, &x, &y, &z).volume;
    let r = mean_radius(&x, &y, &z);
    let p = asymmetric();
    let mut rng = stream(11, Purpose::DivisionPlane, 0, 0);
    let mut worst = 0.0f64;
    let (mut a_min, mut a_max) = (1.0f64, 0.0f64);
    for id in 0..300u64 {
        let a = p.asymmetry(11, 42, id);
        a_min = a_min.min(a);
        a_max = a_max.max(a);
        let n = sample_normal(PlaneMode::Isotropic, &mut rng);
        let (h1, h2) = p.half_gaps(a);
        let d = split_off_centre([&x, &y, &z], c, n, h1, h2);
        let v1 = shape(t, &d.first[0], &d.first[1], &d.first[2]).volume / v0;
        let v2 = shape(t, &d.second[0], &d.second[1], &d.second[2]).volume / v0;
        // Every node of daughter 1 on or beyond its plane, of daughter 2 on or before its own.
        let side = |q: &[Vec<f64>; 3], i: usize| {
            (q[0][i] - c[0]) * n[0] + (q[1][i] - c[1]) * n[1] + (q[2][i] - c[2]) * n[2]
        };
        for i in 0..180 {
            assert!(side(&d.first, i) >= h1 - 1e-12 && side(&d.second, i) <= -h2 + 1e-12);
        }
        for (v, h) in [(v1, h1), (v2, h2)] {
            worst = worst.max((v - cap_share(r, h)).abs());
        }
    }
    // The mesh is a polyhedron of 180 nodes, not a ball, and the nodes near a plane are
    // projected onto it rather than cut; measured, the shares agree with the sphere's caps to
    // 0.0011 over these 300 divisions. Tolerance 0.003: a share moves by 0.16 between a = 0
    // and a = 1, over 50 times that, so planes swapped or misplaced fail.
    assert!(worst < 0.003, "largest difference from the caps {worst}");
    assert!(
        a_min < 0.05 && a_max > 0.95,
        "a spans [0, 1): {a_min}..{a_max}"
    );
    // A symmetric division is the split of before, bit for bit.
    let n = [0.6, 0.8, 0.0];
    assert_eq!(
        split_off_centre([&x, &y, &z], c, n, 0.1, 0.1),
        split([&x, &y, &z], c, n, 0.1)
    );
}
