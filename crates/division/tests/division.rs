//! Division planes and daughters.

use cellsim_division::{DivisionParams, PlaneMode, orthonormal_basis, sample_normal, split};
use cellsim_mesh::CellMesh;
use cellsim_mesh::geometry::shape;
use cellsim_random::{Purpose, stream};

#[test]
fn isotropic_normals_are_uniform_on_the_sphere() {
    let mut rng = stream(3, Purpose::DivisionPlane, 0, 0);
    let n = 20_000;
    let mut mean = [0.0f64; 3];
    let mut zz = 0.0;
    for _ in 0..n {
        let v = sample_normal(PlaneMode::Isotropic, &mut rng);
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((len - 1.0).abs() < 1e-12);
        for k in 0..3 {
            mean[k] += v[k] / n as f64;
        }
        zz += v[2] * v[2] / n as f64;
    }
    // Mean 0 and <z^2> = 1/3, within 4 standard errors (sd of z is 1/sqrt(3), of z^2 about 0.3).
    for m in mean {
        assert!(m.abs() < 4.0 * 0.577 / (n as f64).sqrt(), "mean {mean:?}");
    }
    assert!(
        (zz - 1.0 / 3.0).abs() < 4.0 * 0.3 / (n as f64).sqrt(),
        "<z^2> = {zz}"
    );
}

#[test]
fn containing_planes_contain_the_vector_for_any_vector() {
    // Includes b with b_y = 0, b_x != 0 (where CellSim3D's basis construction fails).
    for b in [
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [0.3, 0.0, -2.0],
        [1.0, 2.0, 3.0],
        [0.0, -1.0, 0.0],
    ] {
        let (v, w) = orthonormal_basis(b);
        let dot = |a: [f64; 3], c: [f64; 3]| a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
        assert!(dot(v, b).abs() < 1e-12 && dot(w, b).abs() < 1e-12 && dot(v, w).abs() < 1e-12);
        assert!((dot(v, v) - 1.0).abs() < 1e-12 && (dot(w, w) - 1.0).abs() < 1e-12);
        let mut rng = stream(1, Purpose::DivisionPlane, 5, 0);
        let mut angle_mean = [0.0, 0.0];
        for _ in 0..4000 {
            let n = sample_normal(PlaneMode::Containing(b), &mut rng);
            assert!(
                dot(n, b).abs() < 1e-12,
                "normal {n:?} not perpendicular to {b:?}"
            );
            assert!((dot(n, n) - 1.0).abs() < 1e-12);
            angle_mean[0] += dot(n, v) / 4000.0;
            angle_mean[1] += dot(n, w) / 4000.0;
        }
        // Uniform on the circle: mean direction near zero (sd 0.71/sqrt(4000) = 0.011).
        assert!(
            angle_mean[0].abs() < 0.05 && angle_mean[1].abs() < 0.05,
            "{angle_mean:?}"
        );
    }
}

#[test]
fn epithelial_normals_are_horizontal_and_keyed_by_cell_and_step() {
    let p = DivisionParams::default();
    let a = p.normal(1, 100, 7);
    assert_eq!(a[2], 0.0);
    assert_eq!(a, p.normal(1, 100, 7), "same key, same normal");
    assert_ne!(a, p.normal(1, 100, 8));
    assert_ne!(a, p.normal(1, 101, 7));
    assert_ne!(a, p.normal(2, 100, 7));
}

#[test]
fn trigger_needs_volume_above_threshold_and_sphericity() {
    let p = DivisionParams::default();
    let s = |volume, area| cellsim_mesh::geometry::Shape { volume, area };
    // A sphere of volume V has area (36 pi V^2)^(1/3).
    let sphere_area = |v: f64| (36.0 * std::f64::consts::PI * v * v).cbrt();
    assert!(
        !p.should_divide(&s(2.9, sphere_area(2.9))),
        "strictly above V_div"
    );
    assert!(p.should_divide(&s(2.91, sphere_area(2.91))));
    assert!(
        !p.should_divide(&s(2.91, 1.06 * sphere_area(2.91))),
        "too aspherical"
    );
    let lenient = DivisionParams {
        sphericity_tolerance: None,
        ..p
    };
    assert!(lenient.should_divide(&s(2.91, 1.5 * sphere_area(2.91))));
}

#[test]
fn split_projects_onto_planes_a_gap_apart_and_halves_the_volume() {
    let mesh = CellMesh::c180();
    let (x, y, z) = mesh.rest().coordinates();
    let s = 1.55;
    let (x, y, z): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        x.iter().map(|v| s * v + 2.0).collect(),
        y.iter().map(|v| s * v - 1.0).collect(),
        z.iter().map(|v| s * v + 0.9).collect(),
    );
    let c = [2.0, -1.0, 0.9];
    let n = [0.6, 0.8, 0.0];
    let d = split([&x, &y, &z], c, n, 0.1);
    let side = |p: &[Vec<f64>; 3], i: usize| {
        (p[0][i] - c[0]) * n[0] + (p[1][i] - c[1]) * n[1] + (p[2][i] - c[2]) * n[2]
    };
    let mut flat = 0;
    for i in 0..180 {
        assert!(side(&d.first, i) >= 0.1 - 1e-12);
        assert!(side(&d.second, i) <= -0.1 + 1e-12);
        if (side(&d.first, i) - 0.1).abs() < 1e-12 {
            flat += 1;
        }
    }
    assert!(
        flat > 60 && flat < 120,
        "about half the nodes on the flat face: {flat}"
    );
    let v0 = shape(mesh.topology(), &x, &y, &z).volume;
    let v1 = shape(mesh.topology(), &d.first[0], &d.first[1], &d.first[2]).volume;
    let v2 = shape(mesh.topology(), &d.second[0], &d.second[1], &d.second[2]).volume;
    // Each daughter is the mother's half minus a slab of thickness h = 0.1: for a sphere of
    // radius R = 0.9 its share is 1/2 - 3h/(4R) = 0.4167.
    let r = cellsim_mesh::geometry::mean_radius(&x, &y, &z);
    let expected = 0.5 - 3.0 * 0.1 / (4.0 * r);
    for v in [v1, v2] {
        assert!(
            (v / v0 - expected).abs() < 0.01,
            "daughter volume share {} vs {expected}",
            v / v0
        );
    }
    assert!((v1 - v2).abs() < 0.02 * v0, "symmetric division");
}
