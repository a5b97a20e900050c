//! cellsim's half of the comparison with CellSim3D built for a CPU (validation/cellsim3d-cpu,
//! driven by its compare.sh; docs/fidelity/cellsim3d-reference.md has the stages and results).
//!
//! ```text
//! cellsim3d_side_by_side prepare MESH DIR   the states and term-by-term runs in DIR/RUN/
//! cellsim3d_side_by_side forces MESH DIR    forces at step 0 against CellSim3D's records
//! cellsim3d_side_by_side steps MESH DIR     1 and 100 steps against CellSim3D's records
//! cellsim3d_side_by_side growth CONFIG OUT  a cell's (or colony's) volume and divisions
//! ```
//!
//! MESH is the folder of CellSim3D's mesh files (C180, C180NN, C180_pentahexa), which both codes
//! then use. `prepare` relaxes five states with cellsim (a cell, two cells in contact, a
//! compressed cluster of ten, a cell against a pin, a cell at a wall), gives their nodes a
//! velocity field, rounds them to single precision, and writes for each state and each term of
//! the model a run folder with `config.toml` (cellsim's configuration with only that term on),
//! `inp.json` (its export), `Restart.xyz` (the state) and, with a pin, `inpPin.xyz`; `runs.txt`
//! lists the folders with their cell counts. After CellSim3D has run in each folder (its probe
//! records in `dump.bin`), `forces` and `steps` compare and print CSV.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use cellsim_benches::cellsim3d::{
    CellParams, Record, as_buffer, difference, forces, read_file, read_records, read_restart,
    rounded, simulation_at, ulp32, worst_node, write_file, write_pins, write_restart,
};
use cellsim_forces::Nodes;
use cellsim_mesh::{CellMesh, NODES};
use cellsim_sim::config::{AxisSection, Boundary, LayoutKind, NoiseKind, PinPlacement};
use cellsim_sim::{Config, Simulation};

fn main() -> ExitCode {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .expect("the global pool is built once");
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["prepare", mesh, dir] => prepare(Path::new(mesh), Path::new(dir)),
        ["forces", mesh, dir] => check_forces(Path::new(mesh), Path::new(dir)),
        ["steps", mesh, dir] => check_steps(Path::new(mesh), Path::new(dir)),
        ["growth", config, out] => growth(Path::new(config), Path::new(out)),
        _ => Err("usage: cellsim3d_side_by_side prepare MESH DIR | forces MESH DIR | steps MESH DIR | growth CONFIG OUT".into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cellsim3d_side_by_side: {e}");
            ExitCode::FAILURE
        }
    }
}

fn mesh(dir: &Path) -> Result<Arc<CellMesh>, String> {
    cellsim_io::build::read_cellsim3d_mesh(Some(dir))
        .map(Arc::new)
        .map_err(|e| e.to_string())
}

/// Lower corner of the states' box: coordinates of 20 to 32, as in the reduced presets' boxes.
const CORNER: f64 = 20.0;
/// Side of the states' box.
const SIDE: f64 = 12.0;
/// Pressure of every cell of the states (below the division volume at rest).
const PRESSURE: f64 = 60.0;

/// The paper's model in a 12 x 12 box with walls, the slab's z walls, no noise, no division
/// (its threshold out of reach), CellSim3D's mesh.
fn base(mesh_dir: &Path) -> Config {
    let mut c = Config::default();
    let wall = |lo, hi| AxisSection {
        boundary: Boundary::Wall,
        lo,
        hi,
    };
    c.domain.x = wall(CORNER, CORNER + SIDE);
    c.domain.y = wall(CORNER, CORNER + SIDE);
    c.medium.noise = NoiseKind::None;
    c.division.volume_threshold = 100.0;
    c.growth.min_pressure = PRESSURE;
    c.growth.pressure_growth = 0.0;
    c.mechanics.cellsim3d_mesh = mesh_dir.display().to_string();
    c.run.steps = 100;
    c.run.output_every = 100;
    c
}

struct StateSpec {
    name: &'static str,
    what: &'static str,
    config: Config,
    relax_steps: u64,
}

fn states(mesh_dir: &Path) -> Vec<StateSpec> {
    let mid = CORNER + 0.5 * SIDE;
    let mut one = base(mesh_dir);
    one.layout.origin = [mid, mid, 0.9];
    let mut two = base(mesh_dir);
    two.layout.kind = LayoutKind::Line;
    two.layout.axis = cellsim_sim::config::PlaneAxis::X;
    two.layout.count = 2;
    two.layout.spacing = 1.6;
    two.layout.origin = [mid - 0.8, mid, 0.9];
    two.contact.attraction_stiffness = 2000.0;
    let mut ten = base(mesh_dir);
    ten.layout.kind = LayoutKind::Grid;
    ten.layout.nx = 5;
    ten.layout.ny = 2;
    ten.layout.spacing = 1.45;
    ten.layout.origin = [mid - 2.9, mid - 0.725, 0.9];
    ten.growth.min_pressure = 65.0;
    ten.contact.attraction_stiffness = 2000.0;
    let mut pin = base(mesh_dir);
    pin.layout.origin = [mid - 0.9, mid, 0.9];
    pin.disorder.placement = PinPlacement::Uniform;
    pin.disorder.count = 1;
    pin.contact.attraction_stiffness = 2000.0;
    let mut wall = base(mesh_dir);
    wall.layout.origin = [CORNER + 0.8, mid, 0.9];
    vec![
        StateSpec {
            name: "cell",
            what: "a relaxed cell",
            config: one,
            relax_steps: 3000,
        },
        StateSpec {
            name: "pair",
            what: "two cells in contact",
            config: two,
            relax_steps: 3000,
        },
        StateSpec {
            name: "cluster",
            what: "a compressed cluster of ten",
            config: ten,
            relax_steps: 1000,
        },
        StateSpec {
            name: "pin",
            what: "a cell against a pin",
            config: pin,
            relax_steps: 2000,
        },
        StateSpec {
            name: "wall",
            what: "a cell at a wall",
            config: wall,
            relax_steps: 2000,
        },
    ]
}

/// The terms, each alone, and all together: (name, conservative or dissipative, how to keep
/// only it).
type Only = fn(&mut Config);
const TERMS: &[(&str, bool, Only)] = &[
    ("bonds", true, |c| {
        off(c);
        c.mechanics.bond_stiffness = 1000.0;
    }),
    ("angles", true, |c| {
        off(c);
        c.mechanics.angle_stiffness = 1000.0;
    }),
    ("pressure", true, |c| {
        off(c);
        c.growth.min_pressure = PRESSURE;
    }),
    ("attraction", true, |c| {
        off(c);
        c.contact.attraction_stiffness = 2000.0;
    }),
    ("repulsion", true, |c| {
        off(c);
        c.contact.repulsion_stiffness = 1e5;
    }),
    ("walls", true, |c| {
        off(c);
        c.domain.wall_threshold = 0.01;
    }),
    ("internal-damping", false, |c| {
        off(c);
        c.mechanics.internal_damping = 100.0;
    }),
    ("friction", false, |c| {
        off(c);
        c.contact.membrane_friction = 1.0;
    }),
    ("drag", false, |c| {
        off(c);
        c.medium.drag = 0.4;
    }),
    ("all", true, |_| {}),
];

/// Every term off: stiffnesses, dampings and the pressure zero, the walls' range zero. The
/// wall stiffness stays 100 times the angle stiffness (CellSim3D's E).
fn off(c: &mut Config) {
    c.mechanics.bond_stiffness = 0.0;
    c.mechanics.angle_stiffness = 0.0;
    c.mechanics.internal_damping = 0.0;
    c.growth.min_pressure = 0.0;
    c.contact.attraction_stiffness = 0.0;
    c.contact.repulsion_stiffness = 0.0;
    c.contact.membrane_friction = 0.0;
    c.medium.drag = 0.0;
    c.domain.wall_threshold = 0.0;
}

/// A deterministic velocity field of about 0.05 per component (so that every dissipative term
/// has something to act on).
fn stir(nodes: &mut Nodes) {
    for i in 0..nodes.len() {
        let t = i as f64;
        nodes.vx[i] += 0.05 * (0.37 * t).sin();
        nodes.vy[i] += 0.05 * (0.71 * t + 1.0).cos();
        nodes.vz[i] += 0.02 * (1.13 * t + 2.0).sin();
    }
}

fn run_dirs(dir: &Path) -> Result<Vec<(PathBuf, usize)>, String> {
    let list = String::from_utf8(read_file(dir, "runs.txt")?).map_err(|e| e.to_string())?;
    list.lines()
        .map(|l| {
            let mut f = l.split_whitespace();
            let name = f.next().ok_or("empty line in runs.txt")?;
            let n = f
                .next()
                .and_then(|n| n.parse().ok())
                .ok_or("runs.txt: no cell count")?;
            Ok((dir.join(name), n))
        })
        .collect()
}

fn prepare(mesh_dir: &Path, dir: &Path) -> Result<(), String> {
    let mesh_dir = mesh_dir
        .canonicalize()
        .map_err(|e| format!("{}: {e}", mesh_dir.display()))?;
    let m = mesh(&mesh_dir)?;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let mut runs = String::new();
    for s in states(&mesh_dir) {
        let mut sim =
            Simulation::try_with_mesh(s.config.clone(), m.clone()).map_err(|e| e.to_string())?;
        for _ in 0..s.relax_steps {
            sim.step();
        }
        let mut nodes = sim.nodes().clone();
        stir(&mut nodes);
        let nodes = rounded(&nodes);
        let pins = sim.pin_centres().to_vec();
        let mut contact_pairs = 0usize;
        for p in sim.field().pairs() {
            contact_pairs += p.len();
        }
        eprintln!(
            "{}: {} ({} cells, {} pins, {contact_pairs} contact pairs after {} relaxation steps)",
            s.name,
            s.what,
            nodes.cells(),
            pins.len(),
            s.relax_steps
        );
        for (term, _, only) in TERMS {
            let mut c = s.config.clone();
            only(&mut c);
            let pressure = c.growth.min_pressure;
            let run = dir.join(format!("{}-{term}", s.name));
            std::fs::create_dir_all(&run).map_err(|e| e.to_string())?;
            let export = cellsim_io::export::export_cellsim3d(&c).map_err(|e| e.to_string())?;
            write_file(&run, "config.toml", c.to_toml().as_bytes())?;
            // CellSim3D starts from Restart.xyz (and inpPin.xyz) and runs 100 steps.
            let mut json: serde_json::Value =
                serde_json::from_str(&export.json).map_err(|e| e.to_string())?;
            json["core"]["Restart"] = 1.into();
            json["core"]["div_time_steps"] = 100.into();
            json["core"]["trajWriteInt"] = 100.into();
            let json = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
            write_file(&run, "inp.json", json.as_bytes())?;
            let params: Vec<CellParams> = (0..nodes.cells())
                .map(|_| CellParams::of(&c, pressure))
                .collect();
            let mut restart = Vec::new();
            write_restart(&mut restart, &nodes, &params).map_err(|e| e.to_string())?;
            write_file(&run, "Restart.xyz", &restart)?;
            if !pins.is_empty() {
                let mut p = Vec::new();
                write_pins(&mut p, &pins).map_err(|e| e.to_string())?;
                write_file(&run, "inpPin.xyz", &p)?;
            }
            runs.push_str(&format!("{}-{term} {}\n", s.name, nodes.cells()));
        }
    }
    write_file(dir, "runs.txt", runs.as_bytes())
}

/// The state and configuration of a run folder, as both codes read them.
fn load(run: &Path, m: &Arc<CellMesh>) -> Result<(Config, Simulation, Nodes), String> {
    let text = String::from_utf8(read_file(run, "config.toml")?).map_err(|e| e.to_string())?;
    let mut c = Config::from_toml(&text, "config.toml").map_err(|e| e.to_string())?;
    c.run.steps = 100;
    let (nodes, pressures) = read_restart(&read_file(run, "Restart.xyz")?)?;
    let p: Vec<f64> = pressures.iter().map(|v| f64::from(*v)).collect();
    let sim = simulation_at(&c, m.clone(), &nodes, &p)?;
    Ok((c, sim, nodes))
}

fn records(run: &Path) -> Result<Vec<Record>, String> {
    read_records(&read_file(run, "dump.bin")?)
}

fn check_forces(mesh_dir: &Path, dir: &Path) -> Result<(), String> {
    let m = mesh(mesh_dir)?;
    println!("run,force,max_abs_difference,max_abs_force,relative,rms_relative,worst_node");
    for (run, _) in run_dirs(dir)? {
        let name = run.file_name().unwrap().to_string_lossy().to_string();
        let term = name.split_once('-').map_or("", |(_, t)| t);
        let (_, sim, nodes) = load(&run, &m)?;
        let recs = records(&run)?;
        let rec = recs
            .iter()
            .find(|r| r.step == 0)
            .ok_or_else(|| format!("{}: no step-0 record", run.display()))?;
        let (fc, fd) = forces(&sim, &nodes, sim.pressures());
        let (conservative, dissipative) = match TERMS.iter().find(|t| t.0 == term) {
            Some((_, true, _)) if term != "all" => (true, false),
            Some((_, false, _)) => (false, true),
            _ => (true, true),
        };
        for (kind, on, ours, theirs) in [
            ("conservative", conservative, &fc, &rec.conservative),
            ("dissipative", dissipative, &fd, &rec.dissipative),
        ] {
            if !on {
                continue;
            }
            let (d, max) = difference(theirs, ours);
            let mut sq = 0.0;
            for i in 0..ours.fx.len() {
                let e = [
                    theirs.fx[i] - ours.fx[i],
                    theirs.fy[i] - ours.fy[i],
                    theirs.fz[i] - ours.fz[i],
                ];
                sq += e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
            }
            let rms = (sq / ours.fx.len() as f64).sqrt();
            let w = worst_node(theirs, ours);
            println!(
                "{name},{kind},{d:.3e},{max:.4e},{:.3e},{:.3e},{}:{}",
                d / max.max(f64::MIN_POSITIVE),
                rms / max.max(f64::MIN_POSITIVE),
                w / NODES,
                w % NODES
            );
        }
    }
    Ok(())
}

fn check_steps(mesh_dir: &Path, dir: &Path) -> Result<(), String> {
    let m = mesh(mesh_dir)?;
    println!(
        "run,step,max_position_difference,position_ulps,max_velocity_difference,max_velocity,velocity_relative"
    );
    for (run, _) in run_dirs(dir)? {
        let name = run.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with("-all") {
            continue;
        }
        let (_, mut sim, _) = load(&run, &m)?;
        let recs = records(&run)?;
        let mut done = 0u64;
        for target in [1u64, 100] {
            let Some(rec) = recs.iter().find(|r| r.step as u64 == target) else {
                continue;
            };
            while done < target {
                sim.step();
                done += 1;
            }
            let ours = sim.nodes();
            let (dx, _) = difference(&as_buffer(&rec.nodes, false), &as_buffer(ours, false));
            let xmax = ours
                .x
                .iter()
                .chain(&ours.y)
                .chain(&ours.z)
                .fold(0.0f64, |a, v| a.max(v.abs()));
            let (dv, vmax) = difference(&as_buffer(&rec.nodes, true), &as_buffer(ours, true));
            println!(
                "{name},{target},{dx:.3e},{:.2},{dv:.3e},{vmax:.4e},{:.3e}",
                dx / ulp32(xmax),
                dv / vmax.max(f64::MIN_POSITIVE)
            );
        }
    }
    Ok(())
}

/// Runs CONFIG (cellsim's configuration, e.g. an exported one read back) to its end and writes
/// OUT as CellSim3D's cell probe writes its file: `step n_cells cell cm_x cm_y cm_z volume
/// pressure`, one line per cell every 100 steps and, at every step whose divisions changed the
/// number of cells, one line per cell before them (the volume CellSim3D's absolute form; at a
/// division step the volumes of the step before, where CellSim3D reports those of the
/// division step itself, before dividing).
fn growth(config: &Path, out: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(config).map_err(|e| format!("{}: {e}", config.display()))?;
    let c = Config::from_toml(&text, &config.display().to_string()).map_err(|e| e.to_string())?;
    let mut sim = cellsim_io::build::new_simulation(c.clone()).map_err(|e| e.to_string())?;
    let mesh = sim.mesh().clone();
    let volumes = |sim: &Simulation| -> Vec<f64> {
        let nodes = sim.nodes();
        (0..sim.cells())
            .map(|k| {
                let r = Nodes::range(k);
                cellsim_mesh::geometry::absolute_volume(
                    mesh.topology(),
                    &nodes.x[r.clone()],
                    &nodes.y[r.clone()],
                    &nodes.z[r],
                )
            })
            .collect()
    };
    let mut lines = String::new();
    let mut before = (
        volumes(&sim),
        sim.centres().to_vec(),
        sim.pressures().to_vec(),
    );
    for step in 1..=c.run.steps {
        let n0 = sim.cells();
        sim.step();
        let n = sim.cells();
        let write = |lines: &mut String, v: &[f64], cm: &[[f64; 3]], p: &[f64], n: usize| {
            for k in 0..v.len() {
                lines.push_str(&format!(
                    "{step} {n} {k} {:.9} {:.9} {:.9} {:.9} {:.9}\n",
                    cm[k][0], cm[k][1], cm[k][2], v[k], p[k]
                ));
            }
        };
        if n != n0 {
            write(&mut lines, &before.0, &before.1, &before.2, n);
        } else if step % 100 == 0 {
            write(
                &mut lines,
                &volumes(&sim),
                sim.centres(),
                sim.pressures(),
                n,
            );
        }
        if n <= 32 || step % 100 == 99 {
            before = (
                volumes(&sim),
                sim.centres().to_vec(),
                sim.pressures().to_vec(),
            );
        }
    }
    std::fs::write(out, lines).map_err(|e| format!("{}: {e}", out.display()))
}
