//! cellsim's half of the side-by-side benchmark against LAMMPS (driven by
//! benches/lammps/side-by-side.sh; the setup is described in benches/lammps/README.md).
//!
//! ```text
//! lammps_side_by_side prepare DIR               relax the block, write the LAMMPS files into DIR
//! lammps_side_by_side cellsim DIR SIDE STEPS    time cellsim on SIDE x SIDE cells
//! lammps_side_by_side check DIR SIDE            compare with LAMMPS's force dumps in DIR
//! ```
//!
//! cellsim runs on `RAYON_NUM_THREADS` threads (default 2). Results are printed as one line of
//! `key=value` pairs.

use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use cellsim_benches::lammps;
use cellsim_forces::ForceField;
use cellsim_mesh::NODES;

/// Largest random displacement (x and y) of the second force check.
const JITTER: f64 = 0.005;

fn main() -> ExitCode {
    cellsim_benches::kernels_from_environment();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let threads = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(2);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .expect("the global pool is built once");
    let result = match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["prepare", dir] => prepare(Path::new(dir)),
        ["cellsim", dir, side, steps] => side_of(side)
            .and_then(|side| time_cellsim(Path::new(dir), side, number(steps)?, threads)),
        ["check", dir, side] => side_of(side).and_then(|side| check(Path::new(dir), side)),
        _ => Err(
            "usage: lammps_side_by_side prepare DIR | cellsim DIR SIDE STEPS | check DIR SIDE"
                .into(),
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lammps_side_by_side: {e}");
            ExitCode::FAILURE
        }
    }
}

fn number(s: &str) -> Result<usize, String> {
    s.parse().map_err(|_| format!("not a count: {s:?}"))
}

/// Cells per side: a positive multiple of the block side.
fn side_of(s: &str) -> Result<usize, String> {
    let side = number(s)?;
    if side == 0 || side % lammps::BLOCK != 0 {
        return Err(format!(
            "SIDE must be a positive multiple of {}",
            lammps::BLOCK
        ));
    }
    Ok(side)
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

fn write(dir: &Path, name: &str, text: &str) -> Result<(), String> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Relaxes the block and writes `block.data`, `contact.table`, `field.in`, `bench.in` and
/// `check.in`.
fn prepare(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mesh = Arc::new(lammps::mesh());
    let p = lammps::params();
    let t = Instant::now();
    let (block, r) = lammps::relax_block(&mesh, lammps::RELAX_DRAG, lammps::RELAX_STEPS);
    write(dir, "block.data", &lammps::data_file(&mesh, &block, &p))?;
    write(
        dir,
        "contact.table",
        &lammps::table_file(&lammps::contact(&p)),
    )?;
    write(dir, "field.in", &lammps::field_input(&p))?;
    write(dir, "bench.in", &lammps::bench_input())?;
    write(dir, "check.in", &lammps::check_input(JITTER))?;
    println!(
        "prepare relax_steps={} relax_drag={} seconds={:.1} max_force={:.3e} \
         max_speed={:.3e} min_plate_gap={:.4}",
        r.steps,
        lammps::RELAX_DRAG,
        t.elapsed().as_secs_f64(),
        r.max_force,
        r.max_speed,
        r.min_gap
    );
    Ok(())
}

/// The relaxed block tiled to `side` x `side` cells.
fn tiled(dir: &Path, side: usize) -> Result<cellsim_forces::Nodes, String> {
    let block = lammps::parse_data_positions(&read(&dir.join("block.data"))?)?;
    Ok(lammps::tile(&block, side / lammps::BLOCK))
}

/// Times `steps` steps of cellsim's equivalent field (setup excluded).
fn time_cellsim(dir: &Path, side: usize, steps: usize, threads: usize) -> Result<(), String> {
    let mesh = Arc::new(lammps::mesh());
    let nodes = tiled(dir, side)?;
    let mut field = lammps::field(mesh, lammps::params(), side);
    let mut d = lammps::dynamics(&nodes);
    let sp = lammps::step_params();
    d.initialise(&mut field, &sp);
    let builds = field.list_builds();
    let t = Instant::now();
    for _ in 0..steps {
        d.step(&mut field, &sp);
    }
    let seconds = t.elapsed().as_secs_f64();
    field.prepare(d.nodes(), d.centres());
    let pairs: usize = field.pairs().iter().map(Vec::len).sum();
    let n = d.nodes().len();
    println!(
        "cellsim cells={} nodes={n} steps={steps} threads={threads} seconds={seconds:.3} \
         node_steps_per_s={:.0} list_builds={} pairs_per_node={:.2}",
        n / NODES,
        (n * steps) as f64 / seconds,
        field.list_builds() - builds,
        pairs as f64 / n as f64
    );
    Ok(())
}

/// Compares cellsim's forces with LAMMPS's on LAMMPS's dumped positions, and those positions at
/// rest with cellsim's tiling.
fn check(dir: &Path, side: usize) -> Result<(), String> {
    let mesh = Arc::new(lammps::mesh());
    let reps = side / lammps::BLOCK;
    let l = side as f64 * lammps::SPACING;
    let reference = tiled(dir, side)?;
    let mut line = format!("check cells={}", side * side);
    for name in ["rest", "jitter"] {
        let mut dump = lammps::parse_dump(&read(&dir.join(format!("{name}_{reps}.dump")))?)?;
        let off = |hi: f64| (hi - l).abs() > 1e-12 * l;
        if off(dump.box_hi[0]) || off(dump.box_hi[1]) || dump.nodes.len() != reference.len() {
            return Err(format!(
                "{name} dump: box {:?}, not {side} x {side} cells",
                dump.box_hi
            ));
        }
        if name == "rest" {
            let moved = lammps::position_difference(&dump.nodes, &reference, l);
            line += &format!(" rest_position_diff={moved:.2e}");
        }
        lammps::unwrap_like(&mut dump.nodes, &reference, l);
        let ours = lammps::forces(mesh.clone(), &dump.nodes, side);
        let (diff, max) = lammps::force_difference(&dump.forces, &ours);
        line += &format!(
            " {name}_max_force={max:.4e} {name}_max_diff={diff:.3e} {name}_rel_diff={:.2e}",
            diff / max
        );
    }
    println!("{line}");
    Ok(())
}
