//! The generated C180 mesh against numbers that do not come from this code or from CellSim3D's
//! files: the symmetry group of the icosahedral C180 fullerene (the Goldberg polyhedron with
//! indices (3, 0), point group I_h of order 120) and the angles of the regular icosahedron on
//! which its twelve pentagons sit.
//!
//! The group is computed here from the faces alone (a map of the graph is fixed by the image of
//! one face's three consecutive vertices, and every face then maps onto a face of the same
//! size), so the counts below test the topology, and the equal lengths within each symmetry
//! class test the coordinates.

use cellsim_mesh::{CellMesh, NODES, Vec3};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// Every automorphism of the mesh's face structure, as vertex permutations.
fn automorphisms(mesh: &CellMesh) -> Vec<Vec<usize>> {
    let faces: Vec<Vec<usize>> = mesh
        .topology()
        .faces()
        .iter()
        .map(|f| f.vertices().iter().map(|&v| v as usize).collect())
        .collect();
    // Each directed triple (a, b, c) of consecutive vertices, in either direction around its
    // face, names that face and the position of b in it.
    let mut triples: HashMap<(usize, usize, usize), (usize, usize, bool)> = HashMap::new();
    for (fi, f) in faces.iter().enumerate() {
        let n = f.len();
        for k in 0..n {
            let (a, b, c) = (f[(k + n - 1) % n], f[k], f[(k + 1) % n]);
            triples.insert((a, b, c), (fi, k, true));
            triples.insert((c, b, a), (fi, k, false));
        }
    }
    let edges: BTreeSet<(usize, usize)> = faces
        .iter()
        .flat_map(|f| (0..f.len()).map(move |k| (f[k], f[(k + 1) % f.len()])))
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    let nb: Vec<[usize; 3]> = mesh
        .topology()
        .neighbours()
        .iter()
        .map(|n| n.map(|v| v as usize))
        .collect();
    let f0 = &faces[0];
    let start = (f0[f0.len() - 1], f0[0], f0[1]);
    let mut found = Vec::new();
    for (&image, &(fi, _, _)) in &triples {
        if faces[fi].len() != f0.len() {
            continue;
        }
        let mut map = vec![usize::MAX; NODES];
        map[start.0] = image.0;
        map[start.1] = image.1;
        map[start.2] = image.2;
        let mut consistent = true;
        let mut changed = true;
        while changed && consistent {
            changed = false;
            // A node whose image and two of whose neighbours' images are known: its third
            // neighbour maps to its image's third neighbour.
            for v in 0..NODES {
                if map[v] == usize::MAX {
                    continue;
                }
                let open: Vec<usize> = nb[v]
                    .iter()
                    .copied()
                    .filter(|&u| map[u] == usize::MAX)
                    .collect();
                if open.len() != 1 {
                    continue;
                }
                let used: Vec<usize> = nb[v]
                    .iter()
                    .filter(|&&u| u != open[0])
                    .map(|&u| map[u])
                    .collect();
                let rest: Vec<usize> = nb[map[v]]
                    .iter()
                    .copied()
                    .filter(|u| !used.contains(u))
                    .collect();
                if rest.len() != 1 {
                    consistent = false;
                    break;
                }
                map[open[0]] = rest[0];
                changed = true;
            }
            for f in &faces {
                let n = f.len();
                // A face with three consecutive mapped vertices maps onto the face that holds
                // their images, walked in the same direction.
                let Some(k) = (0..n).find(|&k| {
                    [f[(k + n - 1) % n], f[k], f[(k + 1) % n]]
                        .iter()
                        .all(|&v| map[v] != usize::MAX)
                }) else {
                    continue;
                };
                let key = (map[f[(k + n - 1) % n]], map[f[k]], map[f[(k + 1) % n]]);
                let Some(&(gi, j, forward)) = triples.get(&key) else {
                    consistent = false;
                    break;
                };
                let g = &faces[gi];
                if g.len() != n {
                    consistent = false;
                    break;
                }
                for step in 0..n {
                    let target = if forward {
                        g[(j + step) % n]
                    } else {
                        g[(j + n - step) % n]
                    };
                    let v = f[(k + step) % n];
                    if map[v] == usize::MAX {
                        map[v] = target;
                        changed = true;
                    } else if map[v] != target {
                        consistent = false;
                        break;
                    }
                }
            }
        }
        if !consistent || map.contains(&usize::MAX) {
            continue;
        }
        let images: BTreeSet<usize> = map.iter().copied().collect();
        let preserves_edges = edges.iter().all(|&(a, b)| {
            let (x, y) = (map[a], map[b]);
            edges.contains(&(x.min(y), x.max(y)))
        });
        if images.len() == NODES && preserves_edges {
            found.push(map);
        }
    }
    found
}

/// Orbit sizes of `items` under `group`, where `act` applies a permutation to an item.
fn orbit_sizes<T: Ord + Clone>(
    items: &[T],
    group: &[Vec<usize>],
    act: impl Fn(&[usize], &T) -> T,
) -> (Vec<usize>, BTreeMap<T, usize>) {
    let mut class: BTreeMap<T, usize> = BTreeMap::new();
    let mut sizes = Vec::new();
    for item in items {
        if class.contains_key(item) {
            continue;
        }
        let orbit: BTreeSet<T> = group.iter().map(|g| act(g, item)).collect();
        for o in &orbit {
            class.insert(o.clone(), sizes.len());
        }
        sizes.push(orbit.len());
    }
    (sizes, class)
}

fn sorted(mut v: Vec<usize>) -> Vec<usize> {
    v.sort_unstable();
    v
}

fn dist(a: Vec3, b: Vec3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn unit(v: Vec3) -> Vec3 {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

fn angle_deg(a: Vec3, b: Vec3) -> f64 {
    let (a, b) = (unit(a), unit(b));
    (a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn face_centre(mesh: &CellMesh, face: &[u16]) -> Vec3 {
    let p = mesh.rest().positions();
    let mut c = [0.0; 3];
    for &v in face {
        for k in 0..3 {
            c[k] += p[v as usize][k] / face.len() as f64;
        }
    }
    c
}

#[test]
fn the_symmetry_group_has_the_order_of_the_icosahedral_group_with_inversion() {
    // I_h: 60 rotations of the icosahedron and as many improper operations.
    assert_eq!(automorphisms(&CellMesh::c180()).len(), 120);
}

#[test]
fn nodes_and_bonds_fall_into_the_symmetry_classes_of_the_3_0_goldberg_polyhedron() {
    // Derived by hand for (3, 0): the 60 pentagon nodes are one class; the other 120 nodes
    // are the vertices of the 20 hexagons on the 3-fold axes, alternately bonded outward to a
    // pentagon and to another such hexagon (two classes of 60). Bonds: 60 pentagon edges, 60
    // pentagon-to-hexagon bonds, the 120 edges of the 20 axial hexagons, and 30 bonds across
    // the 2-fold axes joining two axial hexagons.
    let mesh = CellMesh::c180();
    let group = automorphisms(&mesh);
    let nodes: Vec<usize> = (0..NODES).collect();
    let (node_orbits, _) = orbit_sizes(&nodes, &group, |g, &v| g[v]);
    assert_eq!(sorted(node_orbits), vec![60, 60, 60]);
    let bonds: Vec<(usize, usize)> = mesh
        .topology()
        .bonds()
        .iter()
        .map(|b| (b[0] as usize, b[1] as usize))
        .collect();
    let act = |g: &[usize], &(a, b): &(usize, usize)| (g[a].min(g[b]), g[a].max(g[b]));
    let canonical: Vec<(usize, usize)> = bonds.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
    let (bond_orbits, class) = orbit_sizes(&canonical, &group, act);
    assert_eq!(sorted(bond_orbits.clone()), vec![30, 60, 60, 120]);

    // The coordinates have the same symmetry: bonds of one class have one length (the mesh
    // is generated in double precision).
    let p = mesh.rest().positions();
    let mut lengths: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for &(a, b) in &canonical {
        lengths
            .entry(class[&(a, b)])
            .or_default()
            .push(dist(p[a], p[b]));
    }
    for (c, l) in &lengths {
        let (lo, hi) = l
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &x| (lo.min(x), hi.max(x)));
        assert!(hi - lo < 1e-9, "bond class {c}: lengths {lo} to {hi}");
    }
    // Every pair distance is preserved by every symmetry, not only the bonds.
    for g in &group {
        for i in 0..NODES {
            for j in 0..i {
                let (d, e) = (dist(p[i], p[j]), dist(p[g[i]], p[g[j]]));
                assert!((d - e).abs() < 1e-9, "nodes {i}, {j}: {d} against {e}");
            }
        }
    }
}

#[test]
fn pentagons_sit_on_the_vertices_of_a_regular_icosahedron() {
    // Angles between vertex directions of the regular icosahedron: arccos(1/sqrt 5) = 63.435
    // degrees to the 5 nearest, 180 minus that to the 5 beyond, 180 to the opposite vertex.
    let mesh = CellMesh::c180();
    let faces = mesh.topology().faces();
    let pent: Vec<Vec3> = faces
        .iter()
        .filter(|f| f.is_pentagon())
        .map(|f| face_centre(&mesh, f.vertices()))
        .collect();
    assert_eq!(pent.len(), 12);
    let near = (1.0f64 / 5f64.sqrt()).acos().to_degrees();
    for (i, &a) in pent.iter().enumerate() {
        let mut angles: Vec<f64> = (0..12)
            .filter(|&j| j != i)
            .map(|j| angle_deg(a, pent[j]))
            .collect();
        angles.sort_by(f64::total_cmp);
        for (k, &ang) in angles.iter().enumerate() {
            let expected = match k {
                0..5 => near,
                5..10 => 180.0 - near,
                _ => 180.0,
            };
            // Compared as cosines: near 180 degrees the arc cosine loses half the digits.
            let (c, e) = (ang.to_radians().cos(), expected.to_radians().cos());
            assert!(
                (c - e).abs() < 1e-12,
                "pentagon {i}: angle {ang} to its neighbour {k}, expected {expected}"
            );
        }
    }
    // The 20 hexagons that touch no pentagon sit on the icosahedron's face centres: at
    // arccos(r_in / r_out) = 37.377 degrees from the three pentagons of their face, where
    // r_in / r_out = sqrt(3) (3 + sqrt 5) / (3 sqrt(10 + 2 sqrt 5)) for the regular icosahedron.
    let s5 = 5f64.sqrt();
    let ratio = 3f64.sqrt() * (3.0 + s5) / (3.0 * (10.0 + 2.0 * s5).sqrt());
    let to_face = ratio.acos().to_degrees();
    let pentagon_nodes: BTreeSet<u16> = faces
        .iter()
        .filter(|f| f.is_pentagon())
        .flat_map(|f| f.vertices().iter().copied())
        .collect();
    let mut touching = BTreeMap::new();
    for f in faces.iter().filter(|f| !f.is_pentagon()) {
        let shared = f
            .vertices()
            .iter()
            .filter(|v| pentagon_nodes.contains(v))
            .count();
        // A hexagon touches a pentagon along a bond, so it shares 0 or 2 of its nodes.
        *touching.entry(shared / 2).or_insert(0) += 1;
        if shared == 0 {
            let c = face_centre(&mesh, f.vertices());
            let mut angles: Vec<f64> = pent.iter().map(|&q| angle_deg(c, q)).collect();
            angles.sort_by(f64::total_cmp);
            for &ang in &angles[..3] {
                assert!((ang - to_face).abs() < 1e-6, "{ang} against {to_face}");
            }
            assert!(angles[3] > to_face + 10.0, "{angles:?}");
        }
    }
    assert_eq!(touching, BTreeMap::from([(0, 20), (1, 60)]));
}

#[test]
fn volume_and_area_agree_with_a_triangulation_about_each_face_centre() {
    // The divergence theorem on a different triangulation (each face fanned from its own
    // centroid instead of from its first vertex or the cell's centre), and the bounds of the
    // spheres through the nearest and the farthest node.
    let mesh = CellMesh::c180();
    let p = mesh.rest().positions();
    let sub = |a: Vec3, b: Vec3| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: Vec3, b: Vec3| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let (mut volume, mut area) = (0.0, 0.0);
    for f in mesh.topology().faces() {
        let c = face_centre(&mesh, f.vertices());
        let v = f.vertices();
        for k in 0..v.len() {
            let (a, b) = (p[v[k] as usize], p[v[(k + 1) % v.len()] as usize]);
            let n = cross(sub(a, c), sub(b, c));
            volume += (c[0] * n[0] + c[1] * n[1] + c[2] * n[2]) / 6.0;
            area += (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() / 2.0;
        }
    }
    let (x, y, z) = mesh.rest().coordinates();
    let s = cellsim_mesh::geometry::shape(mesh.topology(), &x, &y, &z);
    assert!(
        ((s.volume - volume) / volume).abs() < 1e-3,
        "{} against {volume}",
        s.volume
    );
    assert!(
        ((s.area - area) / area).abs() < 1e-3,
        "{} against {area}",
        s.area
    );
    let radii: Vec<f64> = p.iter().map(|&q| dist(q, [0.0; 3])).collect();
    let (r_min, r_max) = radii
        .iter()
        .fold((f64::MAX, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    assert!(
        volume < ball(r_max) && volume > 0.9 * ball(r_min),
        "{volume}: {r_min} to {r_max}"
    );
    // A sphere has the least area for its volume.
    let sphere_area = (36.0 * std::f64::consts::PI * volume * volume).cbrt();
    assert!(
        area > sphere_area && area < 1.05 * sphere_area,
        "{area} {sphere_area}"
    );
}
