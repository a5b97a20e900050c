//! The conversion of a trajectory or a checkpoint through its public entry point: the CSV's
//! layout, a trajectory's bytes given back, a checkpoint's frame, the stop flag and what is
//! refused.

mod scratch;

use std::sync::atomic::AtomicBool;

use cellsim_io::cellsim3d_traj::{TrajHeader, TrajWriter};
use cellsim_io::checkpoint::Checkpoint;
use cellsim_io::convert::{
    ConvertError, ConvertOptions, Format, Input, InputWarning, convert, outputs,
};
use cellsim_mesh::{CellMesh, NODES};
use cellsim_sim::{Config, Simulation};
use scratch::Scratch;

fn temp_dir(name: &str) -> Scratch {
    Scratch::new("cellsim-convert", name)
}

/// A time step that is a power of two, so that every frame's time is exact.
const DT: f64 = 1.0 / 1024.0;

/// Node `i` of the cell in place `c` at step `s`, in numbers single precision holds exactly.
fn node(c: usize, i: usize, s: u64) -> [f64; 3] {
    [
        100.0 * c as f64 + 0.5 * i as f64,
        0.25 * i as f64 - 1.0,
        s as f64 / 8.0,
    ]
}

/// A trajectory of the cells `ids` at `steps`, written by the io writer.
fn trajectory(ids: &[u64], steps: &[u64]) -> Vec<u8> {
    let header = TrajHeader {
        cells: ids.len() as i32,
        type_flag: 0,
        max_frames: steps.len() as i32,
    };
    let mut w = TrajWriter::new(std::io::Cursor::new(Vec::new()), header).unwrap();
    for &s in steps {
        let mut xyz = [Vec::new(), Vec::new(), Vec::new()];
        for c in 0..ids.len() {
            for i in 0..NODES {
                for (a, v) in node(c, i, s).into_iter().enumerate() {
                    xyz[a].push(v);
                }
            }
        }
        w.write_frame(s, ids, None, &xyz[0], &xyz[1], &xyz[2])
            .unwrap();
    }
    w.finish().unwrap().into_inner()
}

fn options(format: Format) -> ConvertOptions {
    ConvertOptions {
        format,
        nodes: false,
    }
}

#[test]
fn a_trajectory_converts_to_the_csv_of_every_node() {
    let dir = temp_dir("csv");
    let bytes = trajectory(&[7, 3], &[0, 256]);
    let path = dir.join("t.bin");
    std::fs::write(&path, &bytes).unwrap();
    let input = Input::read(&path, DT).unwrap();
    assert_eq!((input.len(), input.is_trajectory()), (2, true));
    assert_eq!(input.steps().collect::<Vec<_>>(), [0, 256]);
    let out = dir.join("nodes.csv");
    assert_eq!(
        outputs(&input, &out, Format::Csv),
        std::slice::from_ref(&out)
    );
    let mesh = CellMesh::c180();
    convert(
        &input,
        &out,
        &mesh,
        &options(Format::Csv),
        &AtomicBool::new(false),
    )
    .unwrap();
    let csv = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "step,t,cell,parent,node,x,y,z");
    assert_eq!(rows.len(), 1 + 2 * 2 * NODES);
    // Frame after frame, cell after cell in file order, node after node; a trajectory has no
    // parents, so that column is empty.
    assert_eq!(rows[1], "0,0,7,,0,0,-1,0");
    let row = rows[1 + 2 * NODES + NODES + 5];
    assert_eq!(row, "256,0.25,3,,5,102.5,0.25,32");
    assert!(
        csv.ends_with("256,0.25,3,,179,189.5,43.75,32\n"),
        "{}",
        rows.last().unwrap()
    );
}

#[test]
fn a_trajectory_converts_back_to_its_own_bytes_and_to_a_series() {
    let dir = temp_dir("round-trip");
    let bytes = trajectory(&[0, 1, 2], &[100, 200, 300]);
    let input = Input::from_bytes(&bytes, "t.bin", false, DT).unwrap();
    let mesh = CellMesh::c180();
    let stop = AtomicBool::new(false);
    let back = dir.join("back.bin");
    convert(&input, &back, &mesh, &options(Format::Cellsim3d), &stop).unwrap();
    assert_eq!(std::fs::read(&back).unwrap(), bytes);
    let pvd = dir.join("s.pvd");
    let files = outputs(&input, &pvd, Format::Pvd);
    assert_eq!(files.len(), 4);
    convert(&input, &pvd, &mesh, &options(Format::Pvd), &stop).unwrap();
    assert!(files.iter().all(|f| f.is_file()), "{files:?}");
    assert!(dir.join("frames/frame_0000000300.vtp").is_file());
    // A .vtp holds one frame.
    let e = convert(
        &input,
        &dir.join("one.vtp"),
        &mesh,
        &options(Format::Vtp),
        &stop,
    );
    assert!(
        matches!(e, Err(ConvertError::OneFrame { frames: 3, .. })),
        "{e:?}"
    );
    assert!(!dir.join("one.vtp").exists());
}

#[test]
fn a_checkpoint_converts_to_one_frame_with_its_parents() {
    let dir = temp_dir("checkpoint");
    let mut config = Config::default();
    config.run.steps = 10;
    let mut sim = Simulation::new(config);
    for _ in 0..10 {
        sim.step();
    }
    let bytes = Checkpoint::of(&sim).encode();
    let input = Input::from_bytes(&bytes, "c.ckpt", true, DT).unwrap();
    assert_eq!((input.len(), input.is_trajectory()), (1, false));
    let mesh = CellMesh::c180();
    assert!(input.warnings(&mesh, None).is_empty());
    let stop = AtomicBool::new(false);
    let out = dir.join("c.csv");
    convert(&input, &out, &mesh, &options(Format::Csv), &stop).unwrap();
    let csv = std::fs::read_to_string(&out).unwrap();
    let first = csv.lines().nth(1).unwrap();
    let x = sim.nodes().x[0];
    assert_eq!(
        first,
        format!(
            "10,{},{},,0,{x},{},{}",
            sim.time(),
            sim.ids()[0],
            sim.nodes().y[0],
            sim.nodes().z[0]
        )
    );
    let vtp = dir.join("c.vtp");
    convert(&input, &vtp, &mesh, &options(Format::Vtp), &stop).unwrap();
    assert!(std::fs::read(&vtp).unwrap().starts_with(b"<?xml"));
    // As a trajectory: the frame in single precision, readable again.
    let traj = dir.join("c.bin");
    convert(&input, &traj, &mesh, &options(Format::Cellsim3d), &stop).unwrap();
    let again = Input::read(&traj, sim.config().run.dt).unwrap();
    assert_eq!(again.steps().collect::<Vec<_>>(), [10]);
}

#[test]
fn a_raised_stop_writes_nothing() {
    let dir = temp_dir("stop");
    let input = Input::from_bytes(&trajectory(&[0], &[0, 1]), "t.bin", false, DT).unwrap();
    let mesh = CellMesh::c180();
    for (name, format) in [
        ("s.xyz", Format::Xyz),
        ("s.csv", Format::Csv),
        ("s.pvd", Format::Pvd),
        ("s.bin", Format::Cellsim3d),
    ] {
        let out = dir.join(name);
        let e = convert(
            &input,
            &out,
            &mesh,
            &options(format),
            &AtomicBool::new(true),
        );
        let Err(e @ ConvertError::Stopped { done: 0, .. }) = e else {
            panic!("{name}: {e:?}");
        };
        assert!(e.to_string().contains("is not complete"), "{e}");
        assert!(!out.exists(), "{name}");
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "frames")
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_foreign_numbering_and_absurd_coordinates_are_warned_of() {
    let mesh = CellMesh::c180();
    let (x, y, z) = mesh.rest().coordinates();
    let write = |x: &[f64]| {
        let header = TrajHeader {
            cells: 1,
            type_flag: 0,
            max_frames: 1,
        };
        let mut w = TrajWriter::new(std::io::Cursor::new(Vec::new()), header).unwrap();
        w.write_frame(40, &[9], None, x, &y, &z).unwrap();
        w.finish().unwrap().into_inner()
    };
    let input = |bytes: &[u8]| Input::from_bytes(bytes, "t.bin", false, DT).unwrap();
    assert!(input(&write(&x)).warnings(&mesh, None).is_empty());
    let mut bad = x.clone();
    bad[3] = 1e30;
    assert_eq!(
        input(&write(&bad)).warnings(&mesh, None),
        [InputWarning::Coordinates {
            nonfinite: 0,
            absurd: 1,
            step: 40,
            cell: 9
        }]
    );
    // The rest shape with its nodes' x in reverse order: not this mesh's numbering.
    let reversed: Vec<f64> = x.iter().rev().copied().collect();
    let w = input(&write(&reversed)).warnings(&mesh, Some("cs3d".as_ref()));
    let [InputWarning::Numbering { step: 40, .. }] = &w[..] else {
        panic!("{w:?}");
    };
    assert!(
        w[0].to_string().ends_with(
            "the node numbering does not fit the mesh files in cs3d; a trajectory \
                        written by cellsim needs no --cellsim3d-mesh; the faces drawn would join \
                        unrelated nodes"
        ),
        "{}",
        w[0]
    );
}
