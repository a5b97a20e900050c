//! The side-by-side benchmark against LAMMPS: a force field that cellsim and LAMMPS both compute
//! exactly, the relaxed configuration both run from, and the LAMMPS files describing it.
//!
//! The field (benches/lammps/README.md has the full account) is the part of the CellSim3D model
//! that maps one to one onto standard LAMMPS styles:
//!
//! | cellsim term | LAMMPS |
//! |---|---|
//! | [`BondSpring`](cellsim_forces::BondSpring), `k_B (r - R0)^2 / (2 R0)` | `bond_style harmonic`, `K = k_B / (2 R0)`, one type per bond of the mesh |
//! | [`AngleSpring`](cellsim_forces::AngleSpring) with `epsilon = 0`, `(k/2)(theta - theta0)^2` | `angle_style harmonic`, `K = k / 2`, one type per angle of the mesh |
//! | [`Contact`] between nodes of different cells | `pair_style table linear` on an exact grid in r², `neigh_modify exclude molecule/intra all` |
//! | [`MediumDrag`](cellsim_forces::MediumDrag) | `fix viscous` |
//! | [`Walls`](cellsim_forces::Walls) at z = 0 and z = 1.8 | `fix wall/harmonic`, `epsilon = stiffness / 2` |
//!
//! Pressure, internal damping, membrane friction and noise are off. Cells are the C180 rest shape
//! scaled to a mean radius of [`RADIUS`] (rest lengths scale, angles do not), so an isolated cell
//! is at rest without pressure. A 2 × 2 block of them ([`BLOCK`]) is relaxed in a periodic box at
//! grid spacing [`SPACING`] and tiled to any even side; LAMMPS reads the same block and tiles it
//! with `replicate`, which numbers atoms and molecules in the same order.
//!
//! Nothing here touches files: writers return strings and parsers take them.

use std::fmt::Write as _;
use std::sync::Arc;

use cellsim_forces::{
    Axis, CellSim3dField, Contact, Domain, ForceBuffer, ForceField, ForceParams, Nodes,
};
use cellsim_integrator::{Dynamics, Noise, StepParams};
use cellsim_mesh::{CellMesh, NODES, REST_RADIUS};

/// Mean node radius of a cell at rest.
pub const RADIUS: f64 = 0.9;
/// Distance between neighbouring cell centres on the square grid.
pub const SPACING: f64 = 1.8;
/// Distance between the plates at z = 0 and z = [`SLAB`].
pub const SLAB: f64 = 1.8;
/// Cells per side of the relaxed block that is tiled.
pub const BLOCK: usize = 2;
/// Node mass.
pub const MASS: f64 = 0.04;
/// Time step.
pub const DT: f64 = 1e-4;
/// Drag of the relaxation of the block, 12.5 times the benchmark's (with 20 the block was still
/// creeping after 40,000 steps).
pub const RELAX_DRAG: f64 = 5.0;
/// Steps of the relaxation; they leave a largest force below 1e-6 (the forces of a strained cell
/// are of order 1e3).
pub const RELAX_STEPS: usize = 30_000;
/// Spacing in r² of the LAMMPS contact table. The table's inner end is chosen so that r_R² and
/// r_A² are grid points, so linear interpolation in r² never straddles the kink at r_R.
pub const TABLE_DR2: f64 = 1e-6;
/// Inner end (r²) of the LAMMPS contact table; closer node pairs stop LAMMPS with an error.
pub const TABLE_INNER_R2: f64 = 1e-3;

/// The force parameters of the LAMMPS-equivalent field: bonds and angles at k = 1000 (angles
/// without CellSim3D's regularisation or clamp), strong adhesion, drag 0.4, walls; pressure,
/// internal damping and membrane friction off.
pub fn params() -> ForceParams {
    ForceParams {
        angle_epsilon: 0.0,
        angle_clamp: 1.0,
        pressure_factor: 0.0,
        attraction_stiffness: 2000.0,
        internal_damping: 0.0,
        membrane_friction: 0.0,
        medium_drag: 0.4,
        ..ForceParams::default()
    }
}

/// The time-step parameters: dt and mass as above, no pressure growth, no noise.
pub fn step_params() -> StepParams {
    StepParams {
        dt: DT,
        mass: MASS,
        pressure_growth: 0.0,
        pressure_max: 0.0,
        squeeze_rate: 0.0,
        noise: Noise::None,
        seed: 0,
    }
}

/// The C180 mesh with its rest shape scaled to mean radius [`RADIUS`].
pub fn mesh() -> CellMesh {
    let c180 = CellMesh::c180();
    let s = RADIUS / REST_RADIUS;
    let positions = c180
        .rest()
        .positions()
        .iter()
        .map(|p| [s * p[0], s * p[1], s * p[2]])
        .collect();
    CellMesh::new(c180.topology().clone(), positions).expect("scaling keeps the orientation")
}

/// Periodic in x and y over `side` grid spacings, plates in z.
pub fn domain(side: usize) -> Domain {
    let l = side as f64 * SPACING;
    Domain {
        axes: [
            Axis::Periodic { lo: 0.0, hi: l },
            Axis::Periodic { lo: 0.0, hi: l },
            Axis::Wall { lo: 0.0, hi: SLAB },
        ],
    }
}

/// cellsim's force field for a periodic square of `side` × `side` cells.
pub fn field(mesh: Arc<CellMesh>, params: ForceParams, side: usize) -> CellSim3dField {
    CellSim3dField::new(mesh, params, domain(side))
}

/// A state at rest (no pressure) holding the cells of `nodes`, ids in cell order.
pub fn dynamics(nodes: &Nodes) -> Dynamics {
    let mut d = Dynamics::new();
    for c in 0..nodes.cells() {
        let r = Nodes::range(c);
        let zero = [0.0; NODES];
        d.push_nodes(
            [&nodes.x[r.clone()], &nodes.y[r.clone()], &nodes.z[r]],
            [&zero, &zero, &zero],
            c as u64,
            0.0,
        );
    }
    d
}

/// How a relaxation ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relaxed {
    /// Steps taken.
    pub steps: usize,
    /// Largest conservative force on a node at the end.
    pub max_force: f64,
    /// Largest node speed at the end.
    pub max_speed: f64,
    /// Smallest distance of a node from a plate.
    pub min_gap: f64,
}

/// Relaxes a [`BLOCK`] × [`BLOCK`] block of cells placed at the grid points in the slab's
/// mid-plane, with the field of [`params`] but a stronger drag (`drag`), for `steps` steps.
/// Returns the positions (velocities zero) and how far it got.
pub fn relax_block(mesh: &Arc<CellMesh>, drag: f64, steps: usize) -> (Nodes, Relaxed) {
    let mut nodes = Nodes::default();
    for j in 0..BLOCK {
        for i in 0..BLOCK {
            let centre = [
                (i as f64 + 0.5) * SPACING,
                (j as f64 + 0.5) * SPACING,
                0.5 * SLAB,
            ];
            nodes.push_cell(mesh, centre, 1.0);
        }
    }
    let p = ForceParams {
        medium_drag: drag,
        ..params()
    };
    let mut f = field(mesh.clone(), p, BLOCK);
    let mut d = dynamics(&nodes);
    let sp = step_params();
    d.initialise(&mut f, &sp);
    for _ in 0..steps {
        d.step(&mut f, &sp);
    }
    let n = d.nodes();
    let [conservative, _] = d.stored_forces();
    let max_force = (0..n.len())
        .map(|i| norm([conservative.fx[i], conservative.fy[i], conservative.fz[i]]))
        .fold(0.0, f64::max);
    let max_speed = (0..n.len())
        .map(|i| norm([n.vx[i], n.vy[i], n.vz[i]]))
        .fold(0.0, f64::max);
    let min_gap =
        n.z.iter()
            .map(|&z| z.min(SLAB - z))
            .fold(f64::MAX, f64::min);
    let mut out = d.nodes().clone();
    for v in [&mut out.vx, &mut out.vy, &mut out.vz] {
        v.fill(0.0);
    }
    (
        out,
        Relaxed {
            steps,
            max_force,
            max_speed,
            min_gap,
        },
    )
}

/// Tiles a block `reps` × `reps` times in x and y, in LAMMPS `replicate` order (x fastest).
pub fn tile(block: &Nodes, reps: usize) -> Nodes {
    let l = BLOCK as f64 * SPACING;
    let mut out = Nodes::default();
    for iy in 0..reps {
        for ix in 0..reps {
            let (sx, sy) = (ix as f64 * l, iy as f64 * l);
            out.x.extend(block.x.iter().map(|x| x + sx));
            out.y.extend(block.y.iter().map(|y| y + sy));
            out.z.extend_from_slice(&block.z);
        }
    }
    let n = out.x.len();
    out.vx = vec![0.0; n];
    out.vy = vec![0.0; n];
    out.vz = vec![0.0; n];
    out
}

/// cellsim's conservative force on every node of a periodic square of `side` × `side` cells.
pub fn forces(mesh: Arc<CellMesh>, nodes: &Nodes, side: usize) -> ForceBuffer {
    let mut f = field(mesh, params(), side);
    let centres = nodes.centres();
    f.prepare(nodes, &centres);
    let mut out = ForceBuffer::zeros(nodes.len());
    f.conservative(nodes, &centres, &vec![0.0; nodes.cells()], &mut out);
    out
}

/// `max_i |a_i - b_i|` and `max_i |b_i|` over the nodes' force vectors.
pub fn force_difference(a: &ForceBuffer, b: &ForceBuffer) -> (f64, f64) {
    let (mut diff, mut max) = (0.0f64, 0.0f64);
    for i in 0..b.fx.len() {
        let d = [a.fx[i] - b.fx[i], a.fy[i] - b.fy[i], a.fz[i] - b.fz[i]];
        diff = diff.max(norm(d));
        max = max.max(norm([b.fx[i], b.fy[i], b.fz[i]]));
    }
    (diff, max)
}

/// The largest minimum-image distance between the same node in `a` and `b` (periodic in x and y
/// with period `l`).
pub fn position_difference(a: &Nodes, b: &Nodes, l: f64) -> f64 {
    let mi = |d: f64| d - l * (d / l).round();
    (0..a.len())
        .map(|i| norm([mi(a.x[i] - b.x[i]), mi(a.y[i] - b.y[i]), a.z[i] - b.z[i]]))
        .fold(0.0, f64::max)
}

/// Moves every node of `nodes` to the periodic image (x and y, period `l`) nearest to the same
/// node of `reference`. LAMMPS wraps atoms one by one, cellsim keeps cells whole.
pub fn unwrap_like(nodes: &mut Nodes, reference: &Nodes, l: f64) {
    for (v, r) in [(&mut nodes.x, &reference.x), (&mut nodes.y, &reference.y)] {
        for (v, r) in v.iter_mut().zip(r) {
            *v += l * ((r - *v) / l).round();
        }
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The LAMMPS data file (`atom_style molecular`) of a block with the stiffnesses of `p`: one atom
/// type of mass [`MASS`], one molecule per cell, atom `180 c + k + 1` = node `k` of cell `c`, one
/// bond type per bond and one angle type per angle of the mesh with their coefficients, positions
/// wrapped into the periodic box with image flags. Numbers are written in shortest round-trip
/// form.
pub fn data_file(mesh: &CellMesh, block: &Nodes, p: &ForceParams) -> String {
    let (k_bond, k_angle) = (p.bond_stiffness, p.angle_stiffness);
    let t = mesh.topology();
    let (bonds, angles) = (t.bonds(), t.angles());
    let cells = block.cells();
    let l = BLOCK as f64 * SPACING;
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, "cellsim {BLOCK} x {BLOCK} block of relaxed C180 cells\n");
    let _ = writeln!(w, "{} atoms\n1 atom types", block.len());
    let _ = writeln!(
        w,
        "{} bonds\n{} bond types",
        cells * bonds.len(),
        bonds.len()
    );
    let _ = writeln!(
        w,
        "{} angles\n{} angle types\n",
        cells * angles.len(),
        angles.len()
    );
    let _ = writeln!(w, "0 {l} xlo xhi\n0 {l} ylo yhi\n0 {SLAB} zlo zhi");
    let _ = writeln!(w, "\nMasses\n\n1 {MASS}");
    let _ = writeln!(w, "\nBond Coeffs # harmonic\n");
    for (b, r0) in mesh.rest().bond_lengths().iter().enumerate() {
        let _ = writeln!(w, "{} {} {}", b + 1, k_bond / (2.0 * r0), r0);
    }
    let _ = writeln!(w, "\nAngle Coeffs # harmonic\n");
    for (a, theta0) in mesh.rest().angle_values().iter().enumerate() {
        let _ = writeln!(w, "{} {} {}", a + 1, k_angle / 2.0, theta0.to_degrees());
    }
    let _ = writeln!(w, "\nAtoms # molecular\n");
    for i in 0..block.len() {
        let (ix, x) = wrap(block.x[i], l);
        let (iy, y) = wrap(block.y[i], l);
        let z = block.z[i];
        let _ = writeln!(w, "{} {} 1 {x} {y} {z} {ix} {iy} 0", i + 1, i / NODES + 1);
    }
    let _ = writeln!(w, "\nBonds\n");
    for c in 0..cells {
        let o = c * NODES + 1;
        for (k, b) in bonds.iter().enumerate() {
            let id = c * bonds.len() + k + 1;
            let _ = writeln!(
                w,
                "{id} {} {} {}",
                k + 1,
                o + b[0] as usize,
                o + b[1] as usize
            );
        }
    }
    let _ = writeln!(w, "\nAngles\n");
    for c in 0..cells {
        let o = c * NODES + 1;
        for (k, a) in angles.iter().enumerate() {
            let id = c * angles.len() + k + 1;
            let [p, q] = a.ends.map(|e| o + e as usize);
            let _ = writeln!(w, "{id} {} {p} {} {q}", k + 1, o + a.vertex as usize);
        }
    }
    s
}

/// `x` wrapped into `[0, l)` and the image it came from.
fn wrap(x: f64, l: f64) -> (i64, f64) {
    let image = (x / l).floor();
    let mut w = x - image * l;
    if w >= l {
        w -= l;
    }
    (image as i64, w)
}

/// Number of points of the LAMMPS contact table.
pub fn table_points(contact: &Contact) -> usize {
    let r2 = contact.attraction_range.powi(2);
    ((r2 - TABLE_INNER_R2) / TABLE_DR2).round() as usize + 1
}

/// The LAMMPS pair table `CONTACT` of the contact force: energy and force (positive = repulsive)
/// at r values evenly spaced in r² (`RSQ`) from `sqrt(TABLE_INNER_R2)` to r_A, computed as LAMMPS
/// recomputes them, so that `pair_style table linear N` with the same N uses the values as given.
pub fn table_file(contact: &Contact) -> String {
    let n = table_points(contact);
    let (lo, hi) = (TABLE_INNER_R2.sqrt(), contact.attraction_range);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# cellsim contact force: -k_A (r_A - r) + k_R (r_R - r) for r <= r_R\n"
    );
    let _ = writeln!(s, "CONTACT\nN {n} RSQ {lo} {hi}\n");
    for i in 0..n {
        let r = (lo * lo + (hi * hi - lo * lo) * i as f64 / (n - 1) as f64).sqrt();
        let (e, f) = (contact.pair_energy(r), contact.magnitude(r));
        let _ = writeln!(s, "{} {r} {e} {f}", i + 1);
    }
    s
}

/// The LAMMPS commands of the field, shared by the timed run and the force check (read after
/// `read_data` and `replicate`).
pub fn field_input(p: &ForceParams) -> String {
    let n = table_points(&contact(p));
    let skin = cellsim_forces::DEFAULT_SKIN;
    let eps = p.wall_stiffness / 2.0;
    let t = p.wall_threshold;
    format!(
        "pair_style table linear {n}\n\
         pair_coeff 1 1 contact.table CONTACT {r_a}\n\
         neighbor {skin} bin\n\
         neigh_modify every 1 delay 0 check yes exclude molecule/intra all\n\
         fix integrate all nve\n\
         fix drag all viscous {drag}\n\
         fix plates all wall/harmonic zlo EDGE {eps} 1.0 {t} zhi EDGE {eps} 1.0 {t} units box\n\
         timestep {DT}\n",
        r_a = p.attraction_range,
        drag = p.medium_drag,
    )
}

/// The contact term of a parameter set.
pub fn contact(p: &ForceParams) -> Contact {
    Contact {
        attraction_stiffness: p.attraction_stiffness,
        attraction_range: p.attraction_range,
        repulsion_stiffness: p.repulsion_stiffness,
        repulsion_range: p.repulsion_range,
    }
}

/// The start of both LAMMPS inputs: styles, the block and its replication (variable `rep`).
pub const INPUT_HEAD: &str = "units lj\n\
atom_style molecular\n\
boundary p p f\n\
bond_style harmonic\n\
angle_style harmonic\n\
read_data block.data\n\
replicate ${rep} ${rep} 1\n\
include field.in\n";

/// The timed LAMMPS run (variables `rep`, `steps`): energies only at the first and last step.
pub fn bench_input() -> String {
    format!("# cellsim side by side: timed run\n{INPUT_HEAD}thermo ${{steps}}\nrun ${{steps}}\n")
}

/// The LAMMPS force check (variable `rep`): forces at the relaxed positions into
/// `rest_${rep}.dump`, then at positions displaced at random by up to `jitter` in x and y into
/// `jitter_${rep}.dump`, sorted by atom id with round-trip precision.
pub fn check_input(jitter: f64) -> String {
    let dump = |name: &str| {
        format!(
            "dump {name} all custom 1 {name}_${{rep}}.dump id mol x y z fx fy fz\n\
             dump_modify {name} sort id format float %.17g\n\
             run 0\n\
             undump {name}\n"
        )
    };
    format!(
        "# cellsim side by side: forces on the same positions\n{INPUT_HEAD}{}\
         displace_atoms all random {jitter} {jitter} 0 4242 units box\n{}",
        dump("rest"),
        dump("jitter"),
    )
}

/// A LAMMPS dump of `id mol x y z fx fy fz`, sorted by id.
#[derive(Clone, Debug, Default)]
pub struct Dump {
    /// Upper box bounds (the lower ones are 0).
    pub box_hi: [f64; 3],
    /// Positions (velocities zero), node `id - 1`.
    pub nodes: Nodes,
    /// Forces.
    pub forces: ForceBuffer,
}

/// Parses a dump written by [`check_input`]; checks that atom `id` belongs to molecule
/// `(id - 1) / 180 + 1`, i.e. that LAMMPS numbered the cells as [`tile`] does.
pub fn parse_dump(text: &str) -> Result<Dump, String> {
    let mut lines = text.lines();
    let mut d = Dump::default();
    let mut atoms = 0usize;
    while let Some(line) = lines.next() {
        if line.starts_with("ITEM: NUMBER OF ATOMS") {
            atoms = parse(lines.next().unwrap_or(""))?;
        } else if line.starts_with("ITEM: BOX BOUNDS") {
            for a in 0..3 {
                let b = lines.next().unwrap_or("");
                d.box_hi[a] = parse(b.split_whitespace().nth(1).unwrap_or(""))?;
            }
        } else if line.starts_with("ITEM: ATOMS") {
            break;
        }
    }
    for (k, line) in lines.enumerate() {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(parse)
            .collect::<Result<_, _>>()?;
        if v.len() != 8 {
            return Err(format!("dump line {}: expected 8 columns", k + 1));
        }
        if v[0] as usize != k + 1 || v[1] as usize != k / NODES + 1 {
            return Err(format!(
                "dump line {}: atom {} of molecule {}",
                k + 1,
                v[0],
                v[1]
            ));
        }
        d.nodes.x.push(v[2]);
        d.nodes.y.push(v[3]);
        d.nodes.z.push(v[4]);
        d.forces.fx.push(v[5]);
        d.forces.fy.push(v[6]);
        d.forces.fz.push(v[7]);
    }
    if d.nodes.len() != atoms || !atoms.is_multiple_of(NODES) {
        return Err(format!("{} atoms read, header says {atoms}", d.nodes.len()));
    }
    d.nodes.vx = vec![0.0; atoms];
    d.nodes.vy = vec![0.0; atoms];
    d.nodes.vz = vec![0.0; atoms];
    Ok(d)
}

/// Reads the node positions back from a data file written by [`data_file`] (unwrapped with the
/// image flags).
pub fn parse_data_positions(text: &str) -> Result<Nodes, String> {
    let l = BLOCK as f64 * SPACING;
    let mut nodes = Nodes::default();
    let mut section = "";
    for line in text.lines() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with(|c: char| c.is_ascii_alphabetic()) {
            section = line.split_whitespace().next().unwrap_or("");
            continue;
        }
        if section != "Atoms" {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(parse)
            .collect::<Result<_, _>>()?;
        if v.len() != 9 || v[0] as usize != nodes.len() + 1 {
            return Err(format!("unexpected atom line: {line}"));
        }
        nodes.x.push(v[3] + v[6] * l);
        nodes.y.push(v[4] + v[7] * l);
        nodes.z.push(v[5]);
    }
    if nodes.is_empty() || nodes.len() % NODES != 0 {
        return Err(format!(
            "{} atoms is not a whole number of cells",
            nodes.len()
        ));
    }
    let n = nodes.len();
    nodes.vx = vec![0.0; n];
    nodes.vy = vec![0.0; n];
    nodes.vz = vec![0.0; n];
    Ok(nodes)
}

fn parse<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    s.trim().parse().map_err(|_| format!("not a number: {s:?}"))
}
