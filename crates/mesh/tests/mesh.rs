//! Tests of the generated C180 mesh, its geometry and the CellSim3D file parser.

use cellsim_mesh::cellsim3d::{self, Cellsim3dFiles, Cellsim3dMeshError};
use cellsim_mesh::geometry::{self, absolute_volume, centre_of_mass, shape};
use cellsim_mesh::{CellMesh, MeshStatistics, NODES, TopologyError};

#[test]
fn counts_degrees_and_euler_characteristic() {
    let mesh = CellMesh::c180();
    let t = mesh.topology();
    assert_eq!(t.neighbours().len(), 180);
    assert_eq!(t.bonds().len(), 270);
    assert_eq!(t.angles().len(), 540);
    assert_eq!(t.faces().len(), 92);
    assert_eq!(t.faces().iter().filter(|f| f.is_pentagon()).count(), 12);
    assert_eq!(t.faces().iter().filter(|f| !f.is_pentagon()).count(), 80);
    assert_eq!(t.euler_characteristic(), 2);
    // Every node has three distinct neighbours and lies in exactly three faces.
    let mut in_faces = [0usize; NODES];
    for f in t.faces() {
        for &v in f.vertices() {
            in_faces[v as usize] += 1;
        }
    }
    assert!(in_faces.iter().all(|&c| c == 3));
    // Each vertex lies on at most one pentagon; 60 pentagon vertices in all.
    let mut on_pentagon = [0usize; NODES];
    for f in t.faces().iter().filter(|f| f.is_pentagon()) {
        for &v in f.vertices() {
            on_pentagon[v as usize] += 1;
        }
    }
    assert!(on_pentagon.iter().all(|&c| c <= 1));
    assert_eq!(on_pentagon.iter().sum::<usize>(), 60);
    // validate(): each edge in exactly two faces, consistent orientation.
    t.validate().unwrap();
}

#[test]
fn orientation_is_outward() {
    let mesh = CellMesh::c180();
    let (x, y, z) = mesh.rest().coordinates();
    assert!(geometry::is_outward(mesh.topology(), &x, &y, &z));
    // Every directed face edge appears once, so every bond is traversed once in each direction.
    let mut directed = std::collections::HashSet::new();
    for f in mesh.topology().faces() {
        let v = f.vertices();
        for k in 0..v.len() {
            assert!(directed.insert((v[k], v[(k + 1) % v.len()])));
        }
    }
    assert_eq!(directed.len(), 540);
    // Signed volume is positive, and the mirror image (reflected coordinates) gives a negative one.
    let s = shape(mesh.topology(), &x, &y, &z);
    assert!(s.volume > 0.0);
    let xm: Vec<f64> = x.iter().map(|v| -v).collect();
    assert!(shape(mesh.topology(), &xm, &y, &z).volume < 0.0);
}

#[test]
fn generated_geometry_is_close_to_cellsim3d_reference() {
    let s = MeshStatistics::of(&CellMesh::c180());
    let r = MeshStatistics::CELLSIM3D;
    println!("generated: {s:#?}\nCellSim3D: {r:#?}");
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(
        rel(s.mean_radius, r.mean_radius) < 1e-6,
        "mean radius {}",
        s.mean_radius
    );
    assert!(
        rel(s.mean_bond, r.mean_bond) < 0.005,
        "mean bond {}",
        s.mean_bond
    );
    assert!(
        rel(s.pentagon_bond, r.pentagon_bond) < 0.005,
        "pentagon bond {}",
        s.pentagon_bond
    );
    assert!(
        rel(s.hexagon_bond, r.hexagon_bond) < 0.005,
        "hexagon bond {}",
        s.hexagon_bond
    );
    assert!((s.pentagon_angle - r.pentagon_angle).abs() < 0.5);
    assert!((s.other_angle - r.other_angle).abs() < 0.5);
    assert!(rel(s.volume, r.volume) < 0.001, "volume {}", s.volume);
    assert!(rel(s.area, r.area) < 0.001, "area {}", s.area);
    assert!(
        (s.sphericity - r.sphericity).abs() < 0.001,
        "sphericity {}",
        s.sphericity
    );
}

#[test]
fn rest_shape_tables_match_positions() {
    let mesh = CellMesh::c180();
    assert_eq!(mesh.rest().bond_lengths().len(), 270);
    assert_eq!(mesh.rest().angle_values().len(), 540);
    let p = mesh.rest().positions();
    for (b, &l) in mesh
        .topology()
        .bonds()
        .iter()
        .zip(mesh.rest().bond_lengths())
    {
        let d: f64 = (0..3)
            .map(|k| (p[b[0] as usize][k] - p[b[1] as usize][k]).powi(2))
            .sum();
        assert!((d.sqrt() - l).abs() < 1e-15);
    }
    // The three angles at a node sum to slightly less than 360 degrees (a convex shell).
    for node in mesh.rest().angle_values().chunks(3) {
        let sum: f64 = node.iter().sum::<f64>().to_degrees();
        assert!(sum > 350.0 && sum < 360.0, "{sum}");
    }
}

#[test]
fn signed_volume_equals_cellsim3d_absolute_volume_on_star_shaped_cells() {
    let mesh = CellMesh::c180();
    let (x, y, z) = mesh.rest().coordinates();
    for &s in &[1.0, 1.3, 1.55] {
        // An ellipsoidal stretch keeps the cell star-shaped.
        let xs: Vec<f64> = x.iter().map(|v| v * s * 1.2 + 3.0).collect();
        let ys: Vec<f64> = y.iter().map(|v| v * s).collect();
        let zs: Vec<f64> = z.iter().map(|v| v * s * 0.8 - 1.0).collect();
        let signed = shape(mesh.topology(), &xs, &ys, &zs).volume;
        let abs = absolute_volume(mesh.topology(), &xs, &ys, &zs);
        assert!((signed - abs).abs() < 1e-12 * abs, "{signed} vs {abs}");
        // The volume-only routine the division trigger uses gives the very same bits.
        let alone = geometry::volume(mesh.topology(), &xs, &ys, &zs);
        assert_eq!(alone.to_bits(), signed.to_bits());
        let expected = 0.786_615 * s * s * s * 1.2 * 0.8;
        assert!((signed - expected).abs() < 1e-4, "{signed} vs {expected}");
    }
}

#[test]
fn volumes_of_four_cells_at_once_are_bit_for_bit_the_volumes_one_by_one() {
    let mesh = CellMesh::c180();
    let (x, y, z) = mesh.rest().coordinates();
    // Four different cells: stretched, shifted and deformed node by node.
    let cells: Vec<[Vec<f64>; 3]> = (0..geometry::VOLUME_LANES)
        .map(|k| {
            let s = 1.0 + 0.17 * k as f64;
            let wobble = |i: usize| 0.01 * ((i * (k + 3)) % 7) as f64;
            [
                x.iter()
                    .enumerate()
                    .map(|(i, v)| v * s + 2.0 * k as f64 + wobble(i))
                    .collect(),
                y.iter()
                    .enumerate()
                    .map(|(i, v)| v * s * 0.9 - wobble(i))
                    .collect(),
                z.iter().map(|v| v / s).collect(),
            ]
        })
        .collect();
    let coords = std::array::from_fn(|l| [&cells[l][0][..], &cells[l][1][..], &cells[l][2][..]]);
    let centres = std::array::from_fn(|l| centre_of_mass(&cells[l][0], &cells[l][1], &cells[l][2]));
    let together = geometry::volumes_about(mesh.topology(), coords, centres);
    for (l, c) in cells.iter().enumerate() {
        let alone = geometry::volume(mesh.topology(), &c[0], &c[1], &c[2]);
        assert_eq!(
            together[l].to_bits(),
            alone.to_bits(),
            "cell {l}: {} vs {alone}",
            together[l]
        );
        assert_eq!(
            alone.to_bits(),
            shape(mesh.topology(), &c[0], &c[1], &c[2]).volume.to_bits()
        );
    }
    // The cells differ, so a mix-up of lanes would show.
    assert!(together.windows(2).all(|w| w[0] != w[1]), "{together:?}");
}

#[test]
fn volume_gradient_matches_central_differences() {
    let mesh = CellMesh::c180();
    let (mut x, mut y, mut z) = mesh.rest().coordinates();
    // A generic deformation.
    for i in 0..NODES {
        let f = i as f64;
        x[i] = 1.4 * x[i] + 0.01 * (f * 0.7).sin();
        y[i] = 1.4 * y[i] + 0.01 * (f * 1.3).cos();
        z[i] = 1.1 * z[i] + 0.01 * (f * 2.1).sin();
    }
    let t = mesh.topology();
    let (mut gx, mut gy, mut gz) = (vec![0.0; NODES], vec![0.0; NODES], vec![0.0; NODES]);
    geometry::add_volume_gradient(t, &x, &y, &z, 1.0, &mut gx, &mut gy, &mut gz);
    let h = 1e-6;
    for i in (0..NODES).step_by(7) {
        for (coord, g) in [(0, gx[i]), (1, gy[i]), (2, gz[i])] {
            let v = |d: f64| {
                let (mut a, mut b, mut c) = (x.clone(), y.clone(), z.clone());
                [&mut a, &mut b, &mut c][coord][i] += d;
                shape(t, &a, &b, &c).volume
            };
            let fd = (v(h) - v(-h)) / (2.0 * h);
            assert!((fd - g).abs() < 1e-7, "node {i} coord {coord}: {fd} vs {g}");
        }
    }
}

fn files(mesh: &CellMesh) -> (String, String, String) {
    cellsim3d::write(mesh)
}

#[test]
fn cellsim3d_files_round_trip() {
    let mesh = CellMesh::c180();
    let (p, n, f) = files(&mesh);
    let back = cellsim3d::parse(Cellsim3dFiles {
        positions: ("C180", &p),
        neighbours: ("C180NN", &n),
        faces: ("C180_pentahexa", &f),
    })
    .unwrap();
    assert_eq!(back.topology(), mesh.topology());
    for (a, b) in back.rest().positions().iter().zip(mesh.rest().positions()) {
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-15);
        }
    }
}

#[test]
fn cellsim3d_parser_reorients_inconsistent_files() {
    // CellSim3D's own files have clockwise faces and a sign column; emulate both.
    let mesh = CellMesh::c180();
    let (p, _, _) = files(&mesh);
    let mut n = String::new();
    for (i, t) in mesh.topology().neighbours().iter().enumerate() {
        if i % 2 == 0 {
            n.push_str(&format!("{}, {}, {}, -1\n", t[0] + 1, t[2] + 1, t[1] + 1));
        } else {
            n.push_str(&format!("{},{},{},1\n", t[0] + 1, t[1] + 1, t[2] + 1));
        }
    }
    let mut f = String::new();
    for (k, face) in mesh.topology().faces().iter().enumerate() {
        let mut v: Vec<String> = face.vertices().iter().map(|x| x.to_string()).collect();
        if k % 3 == 0 {
            v.reverse();
        }
        f.push_str(&v.join("  "));
        f.push('\n');
    }
    let back = cellsim3d::parse(Cellsim3dFiles {
        positions: ("C180", &p),
        neighbours: ("C180NN", &n),
        faces: ("C180_pentahexa", &f),
    })
    .unwrap();
    let (x, y, z) = back.rest().coordinates();
    assert!(geometry::is_outward(back.topology(), &x, &y, &z));
    let v = shape(back.topology(), &x, &y, &z).volume;
    assert!((v - 0.7866).abs() < 1e-3);
}

fn parse_err(p: &str, n: &str, f: &str) -> Cellsim3dMeshError {
    cellsim3d::parse(Cellsim3dFiles {
        positions: ("mesh/C180", p),
        neighbours: ("mesh/C180NN", n),
        faces: ("mesh/C180_pentahexa", f),
    })
    .unwrap_err()
}

#[test]
fn cellsim3d_parser_errors_name_file_line_and_what_is_valid() {
    let mesh = CellMesh::c180();
    let (p, n, f) = files(&mesh);
    // A neighbour line with two neighbours only.
    let bad_n = n.replacen("\n", "\n1, 2\n", 1);
    let e = parse_err(&p, &bad_n, &f).to_string();
    assert!(e.starts_with("mesh/C180NN:2:"), "{e}");
    assert!(e.contains("expected 3 neighbours"), "{e}");
    // An out-of-range neighbour.
    let bad_n = n.replacen(&n.lines().next().unwrap().to_string(), "1, 2, 181, 1", 1);
    let e = parse_err(&p, &bad_n, &f).to_string();
    assert!(
        e.contains("mesh/C180NN:1:") && e.contains("out of range"),
        "{e}"
    );
    // Asymmetric neighbours (node 1 lists 3 but 3 does not list 1).
    let first = n.lines().next().unwrap().to_string();
    let t = mesh.topology().neighbours()[0];
    let other = (1..=180)
        .find(|k| *k != 1 && !t.iter().any(|&j| j as usize + 1 == *k))
        .unwrap();
    let bad_n = n.replacen(
        &first,
        &format!("{}, {}, {other}, 1", t[0] + 1, t[1] + 1),
        1,
    );
    let e = parse_err(&p, &bad_n, &f).to_string();
    assert!(
        e.contains("mesh/C180NN") && e.contains("is listed by node"),
        "{e}"
    );
    // A non-numeric coordinate.
    let bad_p = p.replacen("e", "x", 1);
    let e = parse_err(&bad_p, &n, &f).to_string();
    assert!(
        e.contains("mesh/C180:1:") && e.contains("not a finite number"),
        "{e}"
    );
    // Too few positions.
    let short: String = p.lines().take(179).map(|l| format!("{l}\n")).collect();
    let e = parse_err(&short, &n, &f).to_string();
    assert_eq!(e, "mesh/C180: expected 180 non-empty lines, found 179");
    // A hexagon where a pentagon belongs.
    let bad_f = f.replacen(&f.lines().next().unwrap().to_string(), "0 1 2 3 4 5", 1);
    let e = parse_err(&p, &n, &bad_f).to_string();
    assert!(
        e.contains("mesh/C180_pentahexa:1:") && e.contains("expected 5 vertices"),
        "{e}"
    );
    // A face whose vertices are not bonded.
    let line = f.lines().nth(20).unwrap().to_string();
    let mut v: Vec<&str> = line.split_whitespace().collect();
    v.swap(0, 2);
    let bad_f = f.replacen(&line, &v.join(" "), 1);
    let e = parse_err(&p, &n, &bad_f);
    assert!(
        matches!(
            e,
            Cellsim3dMeshError::Topology {
                source: TopologyError::FaceEdge { .. },
                ..
            }
        ),
        "{e}"
    );
}

/// `VolumeBound::largest_volume` bounds the volume after every node has moved by at most `D`:
/// checked on a strained C180 for displacements of random directions, for every node pushed
/// outward along its normal by exactly `D` (which grows the volume nearly as fast as any
/// displacement can) and for the bound's own limits (infinite beyond the reach and for NaN).
/// The pushed cell also shows the bound is not loose: for displacements up to 0.01 the volume
/// gained is at least a quarter of the bound's allowance for it (measured: 1/2.3 to 1/2.7).
#[test]
fn volume_bound_holds_for_displacements_up_to_its_distance() {
    let mesh = CellMesh::c180();
    let t = mesh.topology();
    let (mut x, y, mut z) = mesh.rest().coordinates();
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    for i in 0..NODES {
        // A squashed, rippled cell, not a sphere.
        x[i] *= 1.3 + 0.05 * uniform();
        z[i] *= 0.8 + 0.05 * uniform();
    }
    let c = centre_of_mass(&x, &y, &z);
    let cell = [&x[..], &y[..], &z[..]];
    let bound = geometry::volume_bounds_about(t, [cell; 4], [c; 4])[0];
    assert_eq!(bound.volume, geometry::volume(t, &x, &y, &z));
    assert_eq!(bound.triangles, 540.0);
    assert!(bound.reach > 0.0 && bound.reach < bound.radius);
    let normals: Vec<_> = (0..NODES)
        .map(|i| geometry::node_normal(&x, &y, &z, &t.neighbours()[i]))
        .collect();
    for d in [1e-6, 1e-4, 1e-3, 1e-2, 0.5 * bound.reach, bound.reach] {
        let largest = bound.largest_volume(d);
        for trial in 0..20 {
            let (mut x2, mut y2, mut z2) = (x.clone(), y.clone(), z.clone());
            for i in 0..NODES {
                let u = if trial == 0 {
                    normals[i]
                } else {
                    let (a, b) = (std::f64::consts::TAU * uniform(), 2.0 * uniform() - 1.0);
                    let s = (1.0 - b * b).sqrt();
                    [s * a.cos(), s * a.sin(), b]
                };
                let r = if trial == 0 { d } else { d * uniform() };
                x2[i] += r * u[0];
                y2[i] += r * u[1];
                z2[i] += r * u[2];
            }
            let v = geometry::volume(t, &x2, &y2, &z2);
            assert!(
                v <= largest,
                "D = {d}: volume {v} above the bound {largest}"
            );
            if trial == 0 {
                let gained = v - bound.volume;
                assert!(
                    d > 0.01 || gained > (largest - bound.volume) / 4.0,
                    "D = {d}: gained {gained}, allowed {}",
                    largest - bound.volume
                );
            }
        }
    }
    assert_eq!(bound.largest_volume(1.01 * bound.reach), f64::INFINITY);
    assert_eq!(bound.largest_volume(f64::NAN), f64::INFINITY);
    assert!(bound.stays_within(0.0, bound.volume + 1e-3));
    assert!(!bound.stays_within(0.0, bound.volume));
    assert!(!bound.stays_within(f64::NAN, 1e300));
}
