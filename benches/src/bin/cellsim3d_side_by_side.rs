//! cellsim's half of the comparison with CellSim3D built for a CPU (validation/cellsim3d-cpu,
//! driven by its compare.sh; docs/fidelity/cellsim3d-reference.md has the stages and results).
//!
//! ```text
//! cellsim3d_side_by_side prepare MESH DIR   the states and term-by-term runs in DIR/RUN/
//! cellsim3d_side_by_side forces MESH DIR    forces at step 0 against CellSim3D's records
//! cellsim3d_side_by_side steps MESH DIR     1 and 100 steps against CellSim3D's records
//! cellsim3d_side_by_side growth CONFIG OUT  a cell's (or colony's) volume and divisions
//! cellsim3d_side_by_side growth-prepare MESH DIR SEEDS   one cell to its first division
//! cellsim3d_side_by_side growth-report DIR  the first divisions of both codes, as CSV
//! cellsim3d_side_by_side front-prepare MESH DIR T RUNS  the reduced linear preset to time T
//! ```
//!
//! MESH is the folder of CellSim3D's mesh files (C180, C180NN, C180_pentahexa), which both codes
//! then use. `prepare` relaxes five states with cellsim (a cell, two cells in contact, a
//! compressed cluster of ten, a cell against a pin, a cell at a wall), gives their nodes a
//! velocity field, rounds them to single precision, and writes for each state and each term of
//! the model a run folder with `config.toml` (cellsim's configuration with only that term on),
//! `inp.json` (its export), `Restart.xyz` (the state, also as `state.xyz`, which CellSim3D
//! does not overwrite) and, with a pin, `inpPin.xyz`; `runs.txt`
//! lists the folders with their cell counts. After CellSim3D has run in each folder (its probe
//! records in `dump.bin`), `forces` and `steps` compare and print CSV.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use cellsim_benches::cellsim3d::{
    CellParams, Record, angle_forces_f32, as_buffer, c180_f32, difference, forces,
    friction_by_partner, pin_nodes_f32, read_file, read_records, read_restart, rounded,
    simulation_at, ulp32, worst_node, write_file, write_pins, write_restart,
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
        ["growth-prepare", mesh, dir, seeds] => growth_prepare(Path::new(mesh), Path::new(dir), seeds),
        ["growth-report", dir] => growth_report(Path::new(dir)),
        ["front-prepare", mesh, dir, time, runs] => front_prepare(Path::new(mesh), Path::new(dir), time, runs),
        _ => Err("usage: cellsim3d_side_by_side prepare MESH DIR | forces MESH DIR | steps MESH DIR | growth CONFIG OUT | growth-prepare MESH DIR SEEDS | growth-report DIR | front-prepare MESH DIR T RUNS".into()),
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

/// The states' box: walls at 0 and 32, the cells at coordinates of 20 to 32 (the size of the
/// reduced presets' coordinates, whose boxes also start at 0).
const CORNER: f64 = 20.0;
/// Side of the region of the box the states occupy (up to the box's upper walls).
const SIDE: f64 = 12.0;
/// Pressure of every cell of the states (below the division volume at rest).
const PRESSURE: f64 = 60.0;

/// The paper's model in a 32 x 32 box with walls, the slab's z walls, no noise, no division
/// (its threshold out of reach), CellSim3D's mesh.
fn base(mesh_dir: &Path) -> Config {
    let mut c = Config::default();
    let wall = |lo, hi| AxisSection {
        boundary: Boundary::Wall,
        lo,
        hi,
    };
    c.domain.x = wall(0.0, CORNER + SIDE);
    c.domain.y = wall(0.0, CORNER + SIDE);
    c.medium.noise = NoiseKind::None;
    c.division.volume_threshold = 100.0;
    c.growth.min_pressure = PRESSURE;
    c.growth.pressure_growth = 0.0;
    c.mechanics.cellsim3d_mesh = Some(mesh_dir.display().to_string());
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
    wall.layout.origin = [CORNER + SIDE - 0.8, mid, 0.9];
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
    ("all", true, |c| c.growth.pressure_growth = 0.002),
];

/// Every term off: stiffnesses, dampings and the pressure zero (the bond stiffness, which must
/// be positive, 10^-20), the walls' range zero. The wall stiffness stays 100 times the angle
/// stiffness (CellSim3D's E).
fn off(c: &mut Config) {
    c.mechanics.bond_stiffness = 1e-20;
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
    for mut s in states(&mesh_dir) {
        if s.config.pin_count() > 0 {
            // The cell next to the pin (the placement keeps it 1.145 from the cell, so moving
            // the cell to 1.55 from it keeps the pin where it is).
            let probe = Simulation::try_with_mesh(s.config.clone(), m.clone())
                .map_err(|e| e.to_string())?;
            let p = probe.pin_centres()[0];
            let side = if p[0] + 1.55 < CORNER + SIDE - 1.0 {
                1.55
            } else {
                -1.55
            };
            s.config.layout.origin = [p[0] + side, p[1], 0.9];
        }
        let mut sim =
            Simulation::try_with_mesh(s.config.clone(), m.clone()).map_err(|e| e.to_string())?;
        for _ in 0..s.relax_steps {
            sim.step();
        }
        let mut nodes = sim.nodes().clone();
        if s.name == "wall" {
            // The relaxed cell has been pushed off the wall: move it back into the wall's range.
            let hi = s.config.domain.x.hi;
            let shift = hi - 0.004 - nodes.x.iter().fold(f64::MIN, |a, v| a.max(*v));
            for x in &mut nodes.x {
                *x += shift;
            }
        }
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
            // CellSim3D overwrites Restart.xyz when its run ends: cellsim reads this copy.
            write_file(&run, "state.xyz", &restart)?;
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
    let (nodes, pressures) = read_restart(&read_file(run, "state.xyz")?)?;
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
        if term == "angles" {
            // The same formula in single precision, from the single-precision mesh file.
            let text =
                String::from_utf8(read_file(mesh_dir, "C180")?).map_err(|e| e.to_string())?;
            let f32s = angle_forces_f32(&m, &c180_f32(&text)?, &nodes, 1000.0);
            let (d, max) = difference(&rec.conservative, &f32s);
            let (d64, _) = difference(&fc, &f32s);
            // How far the angles are from their rest values: the term is proportional to
            // theta - theta0, two single-precision angles of about 2 whose spacing is 2.4e-7.
            let rest = m.rest().positions();
            let mut dev: Vec<f64> = Vec::new();
            for c in 0..nodes.cells() {
                for an in m.topology().angles() {
                    let at = |i: u16| {
                        let k = c * NODES + i as usize;
                        [nodes.x[k], nodes.y[k], nodes.z[k]]
                    };
                    let ang = |v: [f64; 3], p: [f64; 3], q: [f64; 3]| {
                        let a = [p[0] - v[0], p[1] - v[1], p[2] - v[2]];
                        let b = [q[0] - v[0], q[1] - v[1], q[2] - v[2]];
                        let ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                        let la = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                        let lb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
                        (ab / (la * lb)).acos()
                    };
                    let t = ang(at(an.vertex), at(an.ends[0]), at(an.ends[1]));
                    let r = |i: u16| rest[i as usize];
                    let t0 = ang(r(an.vertex), r(an.ends[0]), r(an.ends[1]));
                    dev.push((t - t0).abs());
                }
            }
            dev.sort_by(f64::total_cmp);
            eprintln!(
                "{name}: single-precision angle term against CellSim3D {:.3e}, against cellsim's f64 {:.3e} (of the largest force); |theta - theta0| median {:.2e}, largest {:.2e} rad",
                d / max,
                d64 / max,
                dev[dev.len() / 2],
                dev[dev.len() - 1]
            );
            println!(
                "{name},conservative-single-precision-formula,{d:.3e},{max:.4e},{:.3e},,",
                d / max
            );
        }
        if term == "friction" {
            friction_report(&name, &run, &m, &sim, &nodes, rec)?;
        }
        if let Ok(bytes) = read_file(&run, "inpPin.xyz") {
            // The pin as a cell at rest whose nodes are CellSim3D's single-precision ones: the
            // same contact and friction formulas, without the rounding of the pin's nodes.
            let text =
                String::from_utf8(read_file(mesh_dir, "C180")?).map_err(|e| e.to_string())?;
            let rest = c180_f32(&text)?;
            let mut c = sim.config().clone();
            c.disorder.placement = PinPlacement::None;
            c.disorder.count = 0;
            let mut two = nodes.clone();
            for centre in bytes[4..].chunks(12) {
                let f = |k: usize| {
                    f32::from_le_bytes([centre[k], centre[k + 1], centre[k + 2], centre[k + 3]])
                };
                for q in pin_nodes_f32(&rest, [f(0), f(4), f(8)]) {
                    two.x.push(q[0]);
                    two.y.push(q[1]);
                    two.z.push(q[2]);
                    two.vx.push(0.0);
                    two.vy.push(0.0);
                    two.vz.push(0.0);
                }
            }
            let plain = Simulation::try_with_mesh(c, m.clone()).map_err(|e| e.to_string())?;
            let mut p = sim.pressures().to_vec();
            p.resize(two.cells(), 0.0);
            let (fc2, fd2) = forces(&plain, &two, &p);
            let own = |b: &cellsim_forces::ForceBuffer| cellsim_forces::ForceBuffer {
                fx: b.fx[..nodes.len()].to_vec(),
                fy: b.fy[..nodes.len()].to_vec(),
                fz: b.fz[..nodes.len()].to_vec(),
            };
            for (kind, on, ours, theirs) in [
                (
                    "conservative-pin-nodes-in-single-precision",
                    conservative,
                    own(&fc2),
                    &rec.conservative,
                ),
                (
                    "dissipative-pin-nodes-in-single-precision",
                    dissipative,
                    own(&fd2),
                    &rec.dissipative,
                ),
            ] {
                if !on {
                    continue;
                }
                let (d, max) = difference(theirs, &ours);
                println!(
                    "{name},{kind},{d:.3e},{max:.4e},{:.3e},,",
                    d / max.max(f64::MIN_POSITIVE)
                );
            }
        }
    }
    Ok(())
}

/// Whether CellSim3D's friction is cellsim's less, on each node, the contribution of at most
/// one partner (the last entry of its neighbour-grid bucket, which its friction loop skips).
fn friction_report(
    name: &str,
    run: &Path,
    m: &Arc<CellMesh>,
    sim: &Simulation,
    nodes: &Nodes,
    rec: &Record,
) -> Result<(), String> {
    let pins: Vec<[f64; 3]> = match read_file(run, "inpPin.xyz") {
        Ok(b) => b[4..]
            .chunks(12)
            .map(|c| {
                let f =
                    |k: usize| f64::from(f32::from_le_bytes([c[k], c[k + 1], c[k + 2], c[k + 3]]));
                [f(0), f(4), f(8)]
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    let c = sim.config();
    let parts = friction_by_partner(
        m,
        nodes,
        &pins,
        c.contact.attraction_range,
        c.contact.membrane_friction,
    );
    let (_, fd) = forces(sim, nodes, sim.pressures());
    let max = (0..fd.fx.len())
        .map(|i| (fd.fx[i].powi(2) + fd.fy[i].powi(2) + fd.fz[i].powi(2)).sqrt())
        .fold(0.0f64, f64::max);
    let (mut brute, mut worst, mut touching, mut skipped, mut partners) = (0.0f64, 0.0f64, 0, 0, 0);
    for (i, p) in parts.iter().enumerate() {
        let total = p.iter().fold([0.0; 3], |a, (_, f)| {
            [a[0] + f[0], a[1] + f[1], a[2] + f[2]]
        });
        let d = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        brute = brute.max(d(total, [fd.fx[i], fd.fy[i], fd.fz[i]]));
        if p.is_empty() {
            continue;
        }
        touching += 1;
        partners += p.len();
        let theirs = [
            rec.dissipative.fx[i],
            rec.dissipative.fy[i],
            rec.dissipative.fz[i],
        ];
        let mut best = (d(theirs, total), false);
        for (_, f) in p {
            let less = [total[0] - f[0], total[1] - f[1], total[2] - f[2]];
            let e = d(theirs, less);
            if e < best.0 {
                best = (e, true);
            }
        }
        worst = worst.max(best.0);
        skipped += usize::from(best.1);
    }
    eprintln!(
        "{name}: {touching} nodes with friction ({partners} node-partner pairs); on {skipped} of them \
         CellSim3D leaves out exactly one partner; the largest difference left {:.3e} of the \
         largest force (brute force against cellsim's own friction {:.1e})",
        worst / max.max(f64::MIN_POSITIVE),
        brute / max.max(f64::MIN_POSITIVE)
    );
    println!(
        "{name},dissipative-less-one-partner-per-node,{worst:.3e},{max:.4e},{:.3e},,{skipped}/{touching} nodes",
        worst / max.max(f64::MIN_POSITIVE)
    );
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
        split_check(&name, &sim, &recs);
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

/// Whether CellSim3D's own consecutive records follow the documented split of a step: the
/// velocity after step s is v_half + dt/2m (Fc(x_s) + Fd(x_s, v_half)), v_half being the
/// velocity after the first kick with the forces stored at step s - 1. Fc is CellSim3D's
/// stored one, Fd(x_s, v_half) cellsim's (the friction aside, they agree to rounding). A step
/// whose kick misses Fd(x_s, v_half) by more than 10^-3 of the largest force and fits the
/// dissipative force stored at s - 1 ten times better is counted as stale (a kick with the
/// previous step's force).
fn split_check(name: &str, sim: &Simulation, recs: &[Record]) {
    let c = sim.config();
    let h = c.run.dt / (2.0 * c.mechanics.node_mass);
    let (mut worst, mut worst_step, mut stale, mut pairs) = (0.0f64, 0, 0, 0);
    for w in recs.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if b.step != a.step + 1 || a.nodes.len() != b.nodes.len() {
            continue;
        }
        pairs += 1;
        let mut at = b.nodes.clone();
        for i in 0..at.len() {
            at.vx[i] = a.nodes.vx[i] + h * (a.conservative.fx[i] + a.dissipative.fx[i]);
            at.vy[i] = a.nodes.vy[i] + h * (a.conservative.fy[i] + a.dissipative.fy[i]);
            at.vz[i] = a.nodes.vz[i] + h * (a.conservative.fz[i] + a.dissipative.fz[i]);
        }
        let p: Vec<f64> = b.cells.iter().map(|c| f64::from(c[4])).collect();
        let (_, fd) = forces(sim, &at, &p);
        let (mut fit, mut old, mut max) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..at.len() {
            let req = [
                (b.nodes.vx[i] - at.vx[i]) / h - b.conservative.fx[i],
                (b.nodes.vy[i] - at.vy[i]) / h - b.conservative.fy[i],
                (b.nodes.vz[i] - at.vz[i]) / h - b.conservative.fz[i],
            ];
            let d = |f: [f64; 3]| {
                ((req[0] - f[0]).powi(2) + (req[1] - f[1]).powi(2) + (req[2] - f[2]).powi(2)).sqrt()
            };
            fit = fit.max(d([fd.fx[i], fd.fy[i], fd.fz[i]]));
            old = old.max(d([
                a.dissipative.fx[i],
                a.dissipative.fy[i],
                a.dissipative.fz[i],
            ]));
            max = max.max((fd.fx[i].powi(2) + fd.fy[i].powi(2) + fd.fz[i].powi(2)).sqrt());
        }
        if fit > 1e-3 * max && old < 0.1 * fit {
            stale += 1;
        }
        if fit / max > worst {
            worst = fit / max;
            worst_step = b.step;
        }
    }
    eprintln!(
        "{name}: over {pairs} recorded steps CellSim3D's own updates follow the split within \
         {worst:.2e} of the largest dissipative force (worst at step {worst_step}); stale \
         dissipative kicks: {stale}"
    );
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

/// Steps of the growth stage: a lone cell divides after about 0.7 time units.
const GROWTH_STEPS: u64 = 15_000;

/// One cell at the centre of the reduced radial box (70 x 70, walls, no pins), the paper's
/// values: without noise in `DIR/quiet`, and with the preset's noise for seeds 1..=SEEDS in
/// `DIR/seed-K`, each with `config.toml` (CellSim3D's mesh) and `inp.json` (its export).
fn growth_prepare(mesh_dir: &Path, dir: &Path, seeds: &str) -> Result<(), String> {
    let seeds: u64 = seeds
        .parse()
        .map_err(|_| format!("not a count: {seeds:?}"))?;
    let mesh_dir = mesh_dir
        .canonicalize()
        .map_err(|e| format!("{}: {e}", mesh_dir.display()))?;
    let mut base = cellsim_sim::presets::find("radial-weak-reduced")
        .ok_or("no preset radial-weak-reduced")?
        .config;
    base.disorder.placement = PinPlacement::None;
    base.disorder.density = 0.0;
    base.run.steps = GROWTH_STEPS;
    base.run.output_every = GROWTH_STEPS;
    base.mechanics.cellsim3d_mesh = Some(mesh_dir.display().to_string());
    let mut runs = vec![("quiet".to_string(), {
        let mut c = base.clone();
        c.medium.noise = NoiseKind::None;
        c
    })];
    for k in 1..=seeds {
        let mut c = base.clone();
        c.run.seed = k;
        runs.push((format!("seed-{k}"), c));
    }
    let mut list = String::new();
    for (name, c) in runs {
        let run = dir.join(&name);
        std::fs::create_dir_all(&run).map_err(|e| e.to_string())?;
        let export = cellsim_io::export::export_cellsim3d(&c).map_err(|e| e.to_string())?;
        write_file(&run, "config.toml", c.to_toml().as_bytes())?;
        write_file(&run, "inp.json", export.json.as_bytes())?;
        list.push_str(&format!("{name} {}\n", export.cells));
    }
    write_file(dir, "runs.txt", list.as_bytes())
}

/// The first division of each run of `growth-prepare`: from CellSim3D's cell probe
/// (`cs3d-cells.txt`) and cellsim's `growth` output (`cellsim-cells.txt`), the step, the
/// mother's volume and pressure just before it, as CSV.
fn growth_report(dir: &Path) -> Result<(), String> {
    println!("run,code,first_division_step,time,volume_before,pressure_before");
    for (run, _) in run_dirs(dir)? {
        let name = run.file_name().unwrap().to_string_lossy().to_string();
        for (code, file, kind) in [
            ("CellSim3D", "cs3d-cells.txt", Some("d")),
            ("cellsim", "cellsim-cells.txt", None),
        ] {
            let text = String::from_utf8(read_file(&run, file)?).map_err(|e| e.to_string())?;
            let rows: Vec<Vec<&str>> = text
                .lines()
                .map(|l| l.split_whitespace().collect())
                .collect();
            let num = |v: &str| v.parse::<f64>().ok();
            let first = match kind {
                // CellSim3D: step n kind id x y z volume pressure; the 'd' line has the mother's
                // volume before it divided, the last 'c' line before it the pressure.
                Some(k) => rows
                    .iter()
                    .position(|f| f.len() == 9 && f[2] == k)
                    .and_then(|i| {
                        let step = rows[i][0].parse::<u64>().ok()?;
                        let p = rows[..i]
                            .iter()
                            .rev()
                            .find(|f| f.len() == 9 && f[2] == "c")
                            .and_then(|f| num(f[8]))?;
                        Some((step, num(rows[i][7])?, p))
                    }),
                // cellsim: step n cell x y z volume pressure, a division step when n > 1.
                None => rows
                    .iter()
                    .find(|f| f.len() == 8 && f[1] != "1")
                    .and_then(|f| Some((f[0].parse::<u64>().ok()?, num(f[6])?, num(f[7])?))),
            };
            match first {
                Some((step, v, p)) => println!(
                    "{name},{code},{step},{:.4},{v:.5},{p:.4}",
                    step as f64 * 1e-4
                ),
                None => println!("{name},{code},,,,"),
            }
        }
    }
    Ok(())
}

/// The reduced linear preset (`linear-weak-low-reduced`) to time T with outputs every 1,000
/// steps: `DIR/cellsim3d/run-K/inp.json` for K < RUNS (its export, CellSim3D's seed K + 1), and
/// `DIR/imported.toml`, the export of seed 1 read back by the importer with CellSim3D's mesh:
/// the configuration cellsim's ensemble runs (its replicates' seeds derived from it), the same
/// box, line of cells, pins' count and model as CellSim3D's runs.
fn front_prepare(mesh_dir: &Path, dir: &Path, time: &str, runs: &str) -> Result<(), String> {
    let t: f64 = time.parse().map_err(|_| format!("not a time: {time:?}"))?;
    let runs: u64 = runs.parse().map_err(|_| format!("not a count: {runs:?}"))?;
    let mesh_dir = mesh_dir
        .canonicalize()
        .map_err(|e| format!("{}: {e}", mesh_dir.display()))?;
    let mut c = cellsim_sim::presets::find("linear-weak-low-reduced")
        .ok_or("no preset linear-weak-low-reduced")?
        .config;
    c.run.steps = (t / c.run.dt).round() as u64;
    c.run.output_every = 1000;
    let mut cells = 0;
    for k in 0..runs {
        c.run.seed = k + 1;
        let export = cellsim_io::export::export_cellsim3d(&c).map_err(|e| e.to_string())?;
        let run = dir.join("cellsim3d").join(format!("run-{k:03}"));
        std::fs::create_dir_all(&run).map_err(|e| e.to_string())?;
        write_file(&run, "inp.json", export.json.as_bytes())?;
        cells = export.cells;
        if k == 0 {
            let imported = cellsim_io::import::import_cellsim3d(&export.json, "inp.json")
                .map_err(|e| e.to_string())?;
            let mut back = imported.config;
            back.layout.count = export.cells;
            back.mechanics.cellsim3d_mesh = Some(mesh_dir.display().to_string());
            write_file(dir, "imported.toml", back.to_toml().as_bytes())?;
        }
    }
    write_file(dir, "cells.txt", format!("{cells}\n").as_bytes())
}
