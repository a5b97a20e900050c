//! Output formats read back by real readers: VTP with VTK's own XML reader, extended XYZ with
//! ASE, the CellSim3D trajectory with an independent reader that follows the byte layout.
//! The VTK and ASE tests need the Python packages `vtk` and `ase`: where the `python3` on the
//! PATH lacks them, they are installed once into a virtual environment under the target
//! directory (see `readers`); without Python or network the tests fail saying what is missing.

mod readers;

mod scratch;
use cellsim_sim::config::{Boundary, LayoutKind, PlaneAxis};
use scratch::Scratch;
use std::borrow::Cow;
use std::path::Path;
use std::process::Command;

use cellsim_io::cellsim3d_traj::{TrajError, TrajHeader, TrajReader, TrajWriter, to_bytes};
use cellsim_io::vtk::{PvdEntry, VtpOptions, read_pvd, write_pvd, write_vtp};
use cellsim_io::xyz::{XyzContent, write_xyz_frame};
use cellsim_mesh::{CellMesh, NODES};
use cellsim_sim::frame::Frame;
use cellsim_sim::{Config, Simulation};

fn temp_dir(name: &str) -> Scratch {
    Scratch::new("cellsim-formats", name)
}

/// Runs a Python script with arguments on `interpreter` (one from [`readers`]); returns
/// its standard output, failing with the reason when there is no such interpreter or the script
/// fails.
fn python(
    interpreter: Result<&'static Path, &'static str>,
    script: &str,
    args: &[&Path],
) -> String {
    let python = interpreter.unwrap_or_else(|e| panic!("{e}"));
    let o = Command::new(python)
        .arg("-c")
        .arg(script)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    assert!(
        o.status.success(),
        "the reader script failed ({}):\n{}",
        python.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// Two cells, a few steps, in a periodic-in-x slab.
fn small_sim() -> Simulation {
    let mut c = Config::default();
    c.layout.kind = LayoutKind::Line;
    c.layout.count = 2;
    c.layout.axis = PlaneAxis::X;
    c.layout.spacing = 1.3;
    c.layout.origin = [1.0, 2.0, 0.9];
    c.domain.x.boundary = Boundary::Periodic;
    c.domain.x.lo = 0.0;
    c.domain.x.hi = 10.0;
    let mut sim = Simulation::new(c);
    for _ in 0..20 {
        sim.step();
    }
    sim
}

const VTK_DUMP: &str = r#"
import sys, json
import vtk
from vtk.util.numpy_support import vtk_to_numpy
r = vtk.vtkXMLPolyDataReader()
r.SetFileName(sys.argv[1])
r.Update()
if r.GetErrorCode() != 0:
    sys.exit("vtk reader error %d" % r.GetErrorCode())
pd = r.GetOutput()
polys = pd.GetPolys()
off = vtk_to_numpy(polys.GetOffsetsArray()).tolist()
conn = vtk_to_numpy(polys.GetConnectivityArray()).tolist()
cd, ptd = pd.GetCellData(), pd.GetPointData()
out = {
  "points": pd.GetNumberOfPoints(), "polys": pd.GetNumberOfPolys(), "cells": pd.GetNumberOfCells(),
  "offsets": off, "conn": conn,
  "xyz": vtk_to_numpy(pd.GetPoints().GetData()).astype(float).ravel().tolist(),
  "cell": {cd.GetArrayName(i): vtk_to_numpy(cd.GetArray(i)).astype(float).ravel().tolist() for i in range(cd.GetNumberOfArrays())},
  "point": {ptd.GetArrayName(i): vtk_to_numpy(ptd.GetArray(i)).astype(float).ravel().tolist() for i in range(ptd.GetNumberOfArrays())},
  "time": float(pd.GetFieldData().GetArray("TimeValue").GetValue(0)),
  "field": {pd.GetFieldData().GetArrayName(i): pd.GetFieldData().GetArray(i).GetValue(0) for i in range(pd.GetFieldData().GetNumberOfArrays())},
}
print(json.dumps(out))
"#;

#[test]
fn vtp_frame_reads_back_in_vtk_with_counts_connectivity_and_values() {
    let dir = temp_dir("vtp");
    let sim = small_sim();
    let mesh = CellMesh::c180();
    let mut frame = Frame::of(&sim);
    frame.pins = Cow::Owned(vec![[5.0, 5.0, 0.9]]);
    let path = dir.join("frame.vtp");
    let mut f = std::fs::File::create(&path).unwrap();
    write_vtp(&mut f, &frame, &mesh, &VtpOptions::default()).unwrap();
    drop(f);
    let v: serde_json::Value =
        serde_json::from_str(&python(readers::with_readers(), VTK_DUMP, &[&path])).unwrap();

    let objects = 3; // two cells and one pin
    assert_eq!(v["points"], objects * NODES);
    assert_eq!(v["polys"], objects * 92);
    assert_eq!(v["cells"], objects * 92);
    // Polygon sizes: 12 pentagons then 80 hexagons, per object.
    let off: Vec<u64> = serde_json::from_value(v["offsets"].clone()).unwrap();
    assert_eq!(off.len(), objects * 92 + 1);
    let sizes: Vec<u64> = off.windows(2).map(|w| w[1] - w[0]).collect();
    for o in 0..objects {
        assert!(sizes[o * 92..o * 92 + 12].iter().all(|&s| s == 5));
        assert!(sizes[o * 92 + 12..(o + 1) * 92].iter().all(|&s| s == 6));
    }
    // Connectivity: the mesh's faces, shifted by 180 per object.
    let conn: Vec<u64> = serde_json::from_value(v["conn"].clone()).unwrap();
    let mut expected = Vec::new();
    for o in 0..objects as u64 {
        for face in mesh.topology().faces() {
            expected.extend(face.vertices().iter().map(|&i| u64::from(i) + 180 * o));
        }
    }
    assert_eq!(conn, expected);
    // Positions (Float32) and point data.
    let xyz: Vec<f64> = serde_json::from_value(v["xyz"].clone()).unwrap();
    let vel: Vec<f64> = serde_json::from_value(v["point"]["velocity"].clone()).unwrap();
    let force: Vec<f64> = serde_json::from_value(v["point"]["force"].clone()).unwrap();
    let d = sim.dynamics();
    for k in 0..2 * NODES {
        assert_eq!(xyz[3 * k] as f32, d.nodes().x[k] as f32);
        assert_eq!(xyz[3 * k + 1] as f32, d.nodes().y[k] as f32);
        assert_eq!(xyz[3 * k + 2] as f32, d.nodes().z[k] as f32);
        assert_eq!(vel[3 * k + 2] as f32, d.nodes().vz[k] as f32);
        let [conservative, dissipative] = d.stored_forces();
        let fx = conservative.fx[k] + dissipative.fx[k];
        assert_eq!(force[3 * k] as f32, fx as f32);
    }
    // The pin is drawn around its centre.
    let pin_x: f64 = (2 * NODES..3 * NODES).map(|k| xyz[3 * k]).sum::<f64>() / NODES as f64;
    assert!((pin_x - 5.0).abs() < 1e-5, "{pin_x}");
    // Cell data, the same on each of a cell's 92 polygons.
    let id: Vec<f64> = serde_json::from_value(v["cell"]["id"].clone()).unwrap();
    let parent: Vec<f64> = serde_json::from_value(v["cell"]["parent"].clone()).unwrap();
    let kind: Vec<f64> = serde_json::from_value(v["cell"]["kind"].clone()).unwrap();
    let volume: Vec<f64> = serde_json::from_value(v["cell"]["volume"].clone()).unwrap();
    let pressure: Vec<f64> = serde_json::from_value(v["cell"]["pressure"].clone()).unwrap();
    let shapes = sim.shapes();
    for c in 0..2 {
        for p in c * 92..(c + 1) * 92 {
            assert_eq!(id[p], d.ids()[c] as f64);
            assert_eq!(parent[p], -1.0);
            assert_eq!(kind[p], 0.0);
            assert_eq!(volume[p] as f32, shapes[c].volume as f32);
            assert_eq!(pressure[p] as f32, d.pressures()[c] as f32);
        }
    }
    assert!(kind[2 * 92..].iter().all(|&k| k == 1.0));
    assert!(
        id[2 * 92..].iter().all(|&i| i == -1.0),
        "pin 0's id is -1, never a cell's"
    );
    assert!((v["time"].as_f64().unwrap() - sim.time()).abs() < 1e-15);
    assert_eq!(v["field"]["Step"], 20);
    assert!(v["field"].get("ShearOffset").is_none(), "{}", v["field"]);
}

/// A single cell in a 6 × 5 box periodic along x and y, sheared at the rate 2, after ten steps,
/// and its Lees–Edwards offset.
fn sheared_sim() -> (Simulation, f64) {
    let mut c = Config::default();
    for (a, hi) in [(&mut c.domain.x, 6.0), (&mut c.domain.y, 5.0)] {
        a.boundary = Boundary::Periodic;
        a.lo = 0.0;
        a.hi = hi;
    }
    c.layout.origin = [3.0, 2.5, 0.9];
    c.domain.shear_rate = 2.0;
    let mut sim = Simulation::new(c);
    for _ in 0..10 {
        sim.step();
    }
    let offset = sim.field().shear().unwrap().offset;
    assert!(offset > 0.0);
    (sim, offset)
}

/// A frame of a sheared run carries the Lees–Edwards offset as field data, which VTK reads.
#[test]
fn vtp_frame_of_a_sheared_run_carries_its_offset() {
    let dir = temp_dir("vtp-shear");
    let (sim, offset) = sheared_sim();
    let path = dir.join("frame.vtp");
    let mut f = std::fs::File::create(&path).unwrap();
    write_vtp(&mut f, &Frame::of(&sim), sim.mesh(), &VtpOptions::default()).unwrap();
    drop(f);
    let v: serde_json::Value =
        serde_json::from_str(&python(readers::with_readers(), VTK_DUMP, &[&path])).unwrap();
    assert_eq!(
        v["field"]["ShearOffset"].as_f64(),
        Some(offset),
        "{}",
        v["field"]
    );
    assert_eq!(v["field"]["Step"], 10);
}

/// The extended XYZ frames of a sheared run carry the sheared lattice: the first vector
/// `(L_x, offset, 0)`.
#[test]
fn xyz_frames_of_a_sheared_run_carry_the_sheared_lattice() {
    use cellsim_io::xyz::read_xyz;
    let (sim, offset) = sheared_sim();
    let mut out = Vec::new();
    write_xyz_frame(&mut out, &Frame::of(&sim), sim.mesh(), XyzContent::Centres).unwrap();
    let frames = read_xyz(std::str::from_utf8(&out).unwrap(), "colony.xyz").unwrap();
    assert_eq!(
        frames[0].info("Lattice"),
        Some(format!("6 {offset} 0 0 5 0 0 0 1.8").as_str())
    );
}

#[test]
fn pvd_collection_lists_frames_that_vtk_reads() {
    let dir = temp_dir("pvd");
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    let mut sim = small_sim();
    let mesh = CellMesh::c180();
    let mut entries = Vec::new();
    for _ in 0..3 {
        let name = cellsim_io::vtk::frame_file_name(sim.step_count());
        let mut f = std::fs::File::create(dir.join(&name)).unwrap();
        write_vtp(
            &mut f,
            &Frame::of(&sim),
            &mesh,
            &VtpOptions {
                point_data: false,
                compress: false,
            },
        )
        .unwrap();
        entries.push(PvdEntry {
            time: sim.time(),
            step: sim.step_count(),
            file: name,
        });
        for _ in 0..5 {
            sim.step();
        }
    }
    let pvd = dir.join("colony.pvd");
    let mut f = std::fs::File::create(&pvd).unwrap();
    write_pvd(&mut f, &entries).unwrap();
    drop(f);
    assert_eq!(read_pvd(&std::fs::read_to_string(&pvd).unwrap()), entries);
    let script = r#"
import sys, os, json
import xml.etree.ElementTree as ET
import vtk
root = ET.parse(sys.argv[1]).getroot()
assert root.get("type") == "Collection"
out = []
for ds in root.iter("DataSet"):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(os.path.join(os.path.dirname(sys.argv[1]), ds.get("file")))
    r.Update()
    assert r.GetErrorCode() == 0
    out.append([float(ds.get("timestep")), r.GetOutput().GetNumberOfPoints(), r.GetOutput().GetPointData().GetNumberOfArrays()])
print(json.dumps(out))
"#;
    let v: Vec<(f64, usize, usize)> =
        serde_json::from_str(&python(readers::with_readers(), script, &[&pvd])).unwrap();
    assert_eq!(v.len(), 3);
    for (e, (t, points, arrays)) in entries.iter().zip(v) {
        assert!((t - e.time).abs() <= 1e-12 * e.time.max(1.0));
        assert_eq!(points, 2 * NODES);
        assert_eq!(arrays, 0, "point data was switched off");
    }
}

#[test]
fn extended_xyz_reads_back_in_ase_with_box_pbc_and_properties() {
    let dir = temp_dir("xyz");
    let mut sim = small_sim();
    let mesh = CellMesh::c180();
    let path = dir.join("colony.xyz");
    let nodes_path = dir.join("nodes.xyz");
    let mut f = std::fs::File::create(&path).unwrap();
    let mut g = std::fs::File::create(&nodes_path).unwrap();
    let mut expected = Vec::new();
    for _ in 0..2 {
        let mut frame = Frame::of(&sim);
        frame.pins = Cow::Owned(vec![[4.0, 4.0, 0.9]]);
        write_xyz_frame(&mut f, &frame, &mesh, XyzContent::Centres).unwrap();
        write_xyz_frame(&mut g, &frame, &mesh, XyzContent::Nodes).unwrap();
        expected.push((sim.step_count(), sim.centres().to_vec(), sim.shapes()));
        for _ in 0..5 {
            sim.step();
        }
    }
    drop((f, g));
    let script = r#"
import sys, json
from ase.io import read
frames = read(sys.argv[1], index=":")
nodes = read(sys.argv[2], index=":")
print(json.dumps({
  "n": len(frames),
  "frames": [{
     "symbols": a.get_chemical_symbols(),
     "pos": a.get_positions().tolist(),
     "cell": a.get_cell().lengths().tolist(),
     "pbc": [bool(p) for p in a.get_pbc()],
     "step": int(a.info["Step"]),
     "id": a.arrays["id"].tolist(),
     "kind": a.arrays["kind"].tolist(),
     "volume": a.arrays["volume"].tolist(),
  } for a in frames],
  "nodes": [len(a) for a in nodes],
  "node_cells": nodes[0].arrays["cell"].tolist(),
  "node_pos": nodes[0].get_positions()[:3].tolist(),
}))
"#;
    let v: serde_json::Value = serde_json::from_str(&python(
        readers::with_readers(),
        script,
        &[&path, &nodes_path],
    ))
    .unwrap();
    assert_eq!(v["n"], 2);
    for (k, (step, centres, shapes)) in expected.iter().enumerate() {
        let fr = &v["frames"][k];
        assert_eq!(fr["step"], *step);
        assert_eq!(fr["symbols"], serde_json::json!(["C", "C", "X"]));
        assert_eq!(fr["pbc"], serde_json::json!([true, false, false]));
        assert_eq!(
            fr["id"],
            serde_json::json!([0, 1, -1]),
            "a pin's id is never a cell's"
        );
        assert_eq!(fr["kind"], serde_json::json!([0, 0, 1]));
        let cell: Vec<f64> = serde_json::from_value(fr["cell"].clone()).unwrap();
        assert_eq!(cell[0], 10.0, "the periodic length along x");
        assert!((cell[2] - 1.8).abs() < 1e-12, "the slab thickness along z");
        for c in 0..2 {
            for a in 0..3 {
                let got = fr["pos"][c][a].as_f64().unwrap();
                // Centres of mass from the frame's nodes.
                assert!(
                    (got - centres[c][a]).abs() < 1e-9,
                    "{got} vs {:?}",
                    centres[c]
                );
            }
            assert_eq!(fr["volume"][c].as_f64().unwrap(), shapes[c].volume);
        }
    }
    assert_eq!(v["nodes"], serde_json::json!([3 * NODES, 3 * NODES]));
    assert_eq!(v["node_cells"][NODES], 1);
    assert_eq!(
        v["node_cells"][2 * NODES],
        -1,
        "the pin's nodes carry its id"
    );
    assert_eq!(v["node_pos"].as_array().unwrap().len(), 3);
}

/// An independent reader of the CellSim3D layout with Python's struct module.
const TRAJ_READER: &str = r#"
import sys, struct, json
data = open(sys.argv[1], "rb").read()
ncells, flag, maxframes = struct.unpack_from("<3i", data, 0)
at = 12
frames = []
while at < len(data):
    step, frame, n = struct.unpack_from("<3i", data, at); at += 12
    cells = []
    for c in range(n):
        (cid,) = struct.unpack_from("<i", data, at); at += 4
        xs = struct.unpack_from("<192f", data, at); at += 768
        ys = struct.unpack_from("<192f", data, at); at += 768
        zs = struct.unpack_from("<192f", data, at); at += 768
        if flag:
            at += 4
        assert all(v == 0.0 for v in xs[180:] + ys[180:] + zs[180:]), "padding must be zero"
        cells.append([cid, xs[0], ys[179], zs[57]])
    frames.append([step, frame, n, cells])
assert at == len(data)
print(json.dumps({"header": [ncells, flag, maxframes], "frames": frames}))
"#;

#[test]
fn cellsim3d_trajectory_matches_the_byte_layout_and_round_trips() {
    let dir = temp_dir("traj");
    let mut sim = small_sim();
    let path = dir.join("traj.bin");
    let header = TrajHeader {
        cells: 10_000,
        type_flag: 0,
        max_frames: cellsim_io::cellsim3d_traj::cellsim3d_max_frames(10, 5),
    };
    assert_eq!(header.max_frames, 2, "CellSim3D's (T + 1) / W");
    let mut w = TrajWriter::new(std::fs::File::create(&path).unwrap(), header).unwrap();
    let mut expected = Vec::new();
    for _ in 0..3 {
        let d = sim.dynamics();
        w.write_frame(
            sim.step_count(),
            d.ids(),
            None,
            &d.nodes().x,
            &d.nodes().y,
            &d.nodes().z,
        )
        .unwrap();
        expected.push((
            sim.step_count(),
            d.nodes().x[0] as f32,
            d.nodes().y[179] as f32,
            d.nodes().z[NODES + 57] as f32,
        ));
        for _ in 0..5 {
            sim.step();
        }
    }
    w.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len(), 12 + 3 * (12 + 2 * (4 + 3 * 192 * 4)));
    let v: serde_json::Value =
        serde_json::from_str(&python(readers::plain(), TRAJ_READER, &[&path])).unwrap();
    assert_eq!(
        v["header"],
        serde_json::json!([2, 0, 2]),
        "cell count patched at the end"
    );
    for (k, (step, x0, y179, _)) in expected.iter().enumerate() {
        let f = &v["frames"][k];
        assert_eq!(f[0], *step);
        assert_eq!(f[1], k + 1, "frame numbers start at 1");
        assert_eq!(f[2], 2);
        assert_eq!(f[3][0][0], 0);
        assert_eq!(f[3][1][0], 1);
        assert_eq!(f[3][0][1].as_f64().unwrap() as f32, *x0);
        assert_eq!(f[3][0][2].as_f64().unwrap() as f32, *y179);
    }
    // Our reader, and a byte-exact round trip.
    let mut r = TrajReader::new(&bytes[..]).unwrap();
    let frames = r.read_all().unwrap();
    assert_eq!(frames.len(), 3);
    assert_eq!(frames[1].z[NODES + 57], expected[1].3);
    assert_eq!(to_bytes(r.header(), &frames).unwrap(), bytes);
}

#[test]
fn truncated_trajectory_is_a_clear_error_at_every_cut() {
    let header = TrajHeader {
        cells: 1,
        type_flag: 1,
        max_frames: 1,
    };
    let frame = cellsim_io::cellsim3d_traj::TrajFrame {
        step: 0,
        frame: 1,
        ids: vec![7],
        types: Some(vec![1]),
        x: vec![1.0; NODES],
        y: vec![2.0; NODES],
        z: vec![3.0; NODES],
    };
    let bytes = to_bytes(header, &[frame.clone(), frame]).unwrap();
    assert_eq!(bytes.len(), 12 + 2 * (12 + 4 + 3 * 768 + 4));
    for cut in [0, 5, 11, 12 + 7, 12 + 12 + 100, bytes.len() - 1] {
        let err = TrajReader::new(&bytes[..cut]).and_then(|mut r| r.read_all());
        match &err {
            Err(e @ TrajError::Truncated { offset, .. }) => {
                assert_eq!(*offset, cut as u64);
                let msg = e.to_string();
                assert!(
                    msg.contains("truncated") && msg.contains(&format!("byte {cut}")),
                    "{msg}"
                );
            }
            other => panic!("cut at {cut}: {other:?}"),
        }
    }
    let e = TrajReader::new(&[0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0, 0, 0, 0, 0][..]).unwrap_err();
    assert!(e.to_string().contains("must not be negative"), "{e}");
}

#[test]
fn extended_xyz_reads_back_with_the_crate_s_own_reader() {
    use cellsim_io::xyz::{XyzColumn, read_xyz};
    let mut sim = small_sim();
    let mesh = CellMesh::c180();
    let (mut centres, mut nodes) = (Vec::new(), Vec::new());
    for round in 0..2 {
        if round == 1 {
            for _ in 0..5 {
                sim.step();
            }
        }
        let mut frame = Frame::of(&sim);
        frame.pins = Cow::Owned(vec![[4.0, 4.0, 0.9]]);
        write_xyz_frame(&mut centres, &frame, &mesh, XyzContent::Centres).unwrap();
        write_xyz_frame(&mut nodes, &frame, &mesh, XyzContent::Nodes).unwrap();
    }
    let frames = read_xyz(std::str::from_utf8(&centres).unwrap(), "colony.xyz").unwrap();
    assert_eq!(frames.len(), 2);
    let cells = sim.cells();
    assert_eq!(frames[1].count, cells + 1);
    assert_eq!(
        frames[1].info("Step"),
        Some(sim.step_count().to_string().as_str())
    );
    let (k, pos) = frames[1].column("pos").unwrap();
    let XyzColumn::Real(pos) = pos else {
        panic!("pos is not real: {pos:?}")
    };
    assert_eq!(k, 3);
    assert_eq!(pos.len(), 3 * (cells + 1));
    assert_eq!(&pos[3 * cells..], &[4.0, 4.0, 0.9]);
    let mut ids: Vec<i64> = sim.ids().iter().map(|&i| i as i64).collect();
    ids.push(-1);
    assert_eq!(frames[1].column("id").unwrap().1, &XyzColumn::Int(ids));
    // Node positions come back bit for bit (Rust prints the shortest exact form of an f64).
    let node_frames = read_xyz(std::str::from_utf8(&nodes).unwrap(), "nodes.xyz").unwrap();
    let XyzColumn::Real(x) = node_frames[1].column("pos").unwrap().1 else {
        panic!("pos is not real")
    };
    let n = sim.nodes();
    for k in 0..n.len() {
        assert_eq!(
            [x[3 * k], x[3 * k + 1], x[3 * k + 2]].map(f64::to_bits),
            [n.x[k], n.y[k], n.z[k]].map(f64::to_bits),
            "node {k}"
        );
    }
    // Errors name the file and the line.
    let text = std::str::from_utf8(&centres)
        .unwrap()
        .replacen("\nC ", "\nC x", 1);
    let e = read_xyz(&text, "colony.xyz").unwrap_err().to_string();
    assert!(
        e.starts_with("colony.xyz:3: ") && e.contains("not a number"),
        "{e}"
    );
    let e = read_xyz("2\nProperties=species:S:1:pos:R:3\nC 0 0 0\n", "t.xyz")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("t.xyz:4:") && e.contains("1 of its 2 particles"),
        "{e}"
    );
}
