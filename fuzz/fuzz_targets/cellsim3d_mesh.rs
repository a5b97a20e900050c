//! The CellSim3D mesh parser never panics on any three files; accepted meshes round-trip.
#![no_main]

use cellsim_mesh::cellsim3d::{Cellsim3dFiles, parse, write};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

/// The generated mesh's three files, made once.
fn generated() -> &'static (String, String, String) {
    static FILES: OnceLock<(String, String, String)> = OnceLock::new();
    FILES.get_or_init(|| write(&cellsim_mesh::CellMesh::c180()))
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Split the input into the three files at two NUL characters; otherwise mutate the
    // generated mesh's neighbour file with the input.
    let parts: Vec<&str> = text.splitn(3, '\0').collect();
    let (p, n, f);
    if parts.len() == 3 {
        (p, n, f) = (
            parts[0].to_string(),
            parts[1].to_string(),
            parts[2].to_string(),
        );
    } else {
        let (gp, gn, gf) = generated();
        let cut = text.len().min(gn.len());
        let cut = (cut..=gn.len())
            .find(|&c| gn.is_char_boundary(c))
            .unwrap_or(gn.len());
        (p, n, f) = (gp.clone(), format!("{text}{}", &gn[cut..]), gf.clone());
    }
    if let Ok(mesh) = parse(Cellsim3dFiles {
        positions: ("C180", &p),
        neighbours: ("C180NN", &n),
        faces: ("C180_pentahexa", &f),
    }) {
        let (a, b, c) = write(&mesh);
        let back = parse(Cellsim3dFiles {
            positions: ("C180", &a),
            neighbours: ("C180NN", &b),
            faces: ("C180_pentahexa", &c),
        })
        .expect("a written mesh parses back");
        assert_eq!(back.topology(), mesh.topology());
    }
});
