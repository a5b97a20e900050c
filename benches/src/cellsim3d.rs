//! The files of the comparison with CellSim3D built for a CPU (validation/cellsim3d-cpu): the
//! restart state CellSim3D starts from (`Restart.xyz`, `inpPin.xyz`), the node records its
//! probes write, and the states the comparison uses. docs/fidelity/cellsim3d-reference.md
//! describes the stages.
//!
//! CellSim3D stores 192 slots per cell (180 nodes and 12 of padding) in single precision; the
//! writer rounds cellsim's positions and velocities to `f32`, and [`read_restart`] gives the
//! rounded values back, so that both codes start from the same numbers.

use std::io::{self, Read, Write};
use std::path::Path;
use std::sync::Arc;

use cellsim_forces::{ForceBuffer, ForceField, Nodes};
use cellsim_mesh::{CellMesh, NODES, Vec3};
use cellsim_sim::{Config, Simulation, State};

/// Slots per cell in CellSim3D's arrays.
pub const SLOTS: usize = 192;
/// Magic number of a node record of the probes.
pub const MAGIC: i32 = 0x4353_3344;

/// A cell's parameters as CellSim3D's restart file stores them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellParams {
    /// Pressure.
    pub pressure: f32,
    /// Bond stiffness k_B (its per-cell "Youngs_mod").
    pub bond_stiffness: f32,
    /// Pressure growth per step.
    pub growth: f32,
    /// Division volume.
    pub division_volume: f32,
    /// Medium drag gamma_m.
    pub drag: f32,
    /// Inter-membrane friction gamma_ext.
    pub friction: f32,
}

impl CellParams {
    /// A cell of `config` at pressure `pressure`.
    pub fn of(config: &Config, pressure: f64) -> CellParams {
        CellParams {
            pressure: pressure as f32,
            bond_stiffness: config.mechanics.bond_stiffness as f32,
            growth: config.growth.pressure_growth as f32,
            division_volume: config.division.volume_threshold as f32,
            drag: config.medium.drag as f32,
            friction: config.contact.membrane_friction as f32,
        }
    }
}

fn f32s(w: &mut impl Write, v: impl IntoIterator<Item = f32>) -> io::Result<()> {
    for x in v {
        w.write_all(&x.to_le_bytes())?;
    }
    Ok(())
}

fn i32s(w: &mut impl Write, v: impl IntoIterator<Item = i32>) -> io::Result<()> {
    for x in v {
        w.write_all(&x.to_le_bytes())?;
    }
    Ok(())
}

/// The nodes with positions and velocities rounded to single precision.
pub fn rounded(nodes: &Nodes) -> Nodes {
    let r = |v: &Vec<f64>| v.iter().map(|x| f64::from(*x as f32)).collect();
    Nodes {
        x: r(&nodes.x),
        y: r(&nodes.y),
        z: r(&nodes.z),
        vx: r(&nodes.vx),
        vy: r(&nodes.vy),
        vz: r(&nodes.vz),
    }
}

/// Writes CellSim3D's `Restart.xyz` for `nodes` (rounded to single precision) and one
/// [`CellParams`] per cell: step and frame 1 (CellSim3D continues from step 0), the cells'
/// centres, positions and velocities in 192 slots per cell (padding zero), then the per-cell
/// values in CellSim3D's order (pressure, stiffness, growth, scale 1, division volume,
/// apoptosis rate 0, squeeze rate 0, gamma_m, gamma_ext, id k + 1).
pub fn write_restart(w: &mut impl Write, nodes: &Nodes, cells: &[CellParams]) -> io::Result<()> {
    let n = nodes.cells();
    assert_eq!(n, cells.len(), "one parameter set per cell");
    i32s(w, [1, 1, n as i32, 0, 0])?;
    f32s(w, [0.0])?;
    for c in rounded(nodes).centres() {
        f32s(w, c.iter().map(|v| *v as f32))?;
    }
    for arrays in [
        [&nodes.x, &nodes.y, &nodes.z],
        [&nodes.vx, &nodes.vy, &nodes.vz],
    ] {
        for c in 0..n {
            for a in arrays {
                let cell = &a[c * NODES..(c + 1) * NODES];
                f32s(w, cell.iter().map(|v| *v as f32))?;
                f32s(w, std::iter::repeat_n(0.0, SLOTS - NODES))?;
            }
        }
    }
    for (k, p) in cells.iter().enumerate() {
        f32s(
            w,
            [
                p.pressure,
                p.bond_stiffness,
                p.growth,
                1.0,
                p.division_volume,
                0.0,
                0.0,
                p.drag,
                p.friction,
            ],
        )?;
        i32s(w, [k as i32 + 1])?;
    }
    Ok(())
}

/// Reads the positions and velocities of a restart file written by [`write_restart`].
pub fn read_restart(bytes: &[u8]) -> Result<(Nodes, Vec<f32>), String> {
    let mut r = bytes;
    let int = |r: &mut &[u8]| -> Result<i32, String> {
        let mut b = [0u8; 4];
        r.read_exact(&mut b).map_err(|e| e.to_string())?;
        Ok(i32::from_le_bytes(b))
    };
    let head: Vec<i32> = (0..5).map(|_| int(&mut r)).collect::<Result<_, _>>()?;
    let n = head[2] as usize;
    let floats = |r: &mut &[u8], k: usize| -> Result<Vec<f32>, String> {
        let mut b = vec![0u8; 4 * k];
        r.read_exact(&mut b).map_err(|e| e.to_string())?;
        Ok(b.chunks(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    };
    floats(&mut r, 1 + 3 * n)?;
    let mut nodes = Nodes::default();
    for part in 0..2 {
        for _ in 0..n {
            for a in 0..3 {
                let v = floats(&mut r, SLOTS)?;
                let dst = match (part, a) {
                    (0, 0) => &mut nodes.x,
                    (0, 1) => &mut nodes.y,
                    (0, _) => &mut nodes.z,
                    (_, 0) => &mut nodes.vx,
                    (_, 1) => &mut nodes.vy,
                    _ => &mut nodes.vz,
                };
                dst.extend(v[..NODES].iter().map(|x| f64::from(*x)));
            }
        }
    }
    let mut pressures = Vec::with_capacity(n);
    for _ in 0..n {
        let p = floats(&mut r, 9)?;
        pressures.push(p[0]);
        int(&mut r)?;
    }
    Ok((nodes, pressures))
}

/// Writes CellSim3D's `inpPin.xyz`: the count, then each centre in single precision.
pub fn write_pins(w: &mut impl Write, centres: &[Vec3]) -> io::Result<()> {
    i32s(w, [centres.len() as i32])?;
    for c in centres {
        f32s(w, c.iter().map(|v| *v as f32))?;
    }
    Ok(())
}

/// One node record of CellSim3D's probes.
#[derive(Clone, Debug, Default)]
pub struct Record {
    /// The step after which it was taken (0: after the initial force evaluation).
    pub step: i32,
    /// Positions and velocities.
    pub nodes: Nodes,
    /// Stored conservative force.
    pub conservative: ForceBuffer,
    /// Stored dissipative force.
    pub dissipative: ForceBuffer,
    /// The contact part of the conservative force (cells and pins).
    pub contact: ForceBuffer,
    /// The inter-membrane friction part of the dissipative force.
    pub friction: ForceBuffer,
    /// Per cell: centre, volume, pressure.
    pub cells: Vec<[f32; 5]>,
}

/// Reads every node record of a probe file.
pub fn read_records(bytes: &[u8]) -> Result<Vec<Record>, String> {
    let mut out = Vec::new();
    let mut r = bytes;
    let word = |r: &mut &[u8]| -> Result<[u8; 4], String> {
        let mut b = [0u8; 4];
        r.read_exact(&mut b).map_err(|e| e.to_string())?;
        Ok(b)
    };
    while !r.is_empty() {
        let magic = i32::from_le_bytes(word(&mut r)?);
        if magic != MAGIC {
            return Err(format!("not a probe record (magic {magic:#x})"));
        }
        let step = i32::from_le_bytes(word(&mut r)?);
        let n = i32::from_le_bytes(word(&mut r)?) as usize;
        let mut rec = Record {
            step,
            conservative: ForceBuffer::zeros(n * NODES),
            dissipative: ForceBuffer::zeros(n * NODES),
            contact: ForceBuffer::zeros(n * NODES),
            friction: ForceBuffer::zeros(n * NODES),
            ..Record::default()
        };
        for k in 0..n * NODES {
            let mut v = [0.0f64; 18];
            for x in &mut v {
                *x = f64::from(f32::from_le_bytes(word(&mut r)?));
            }
            rec.nodes.x.push(v[0]);
            rec.nodes.y.push(v[1]);
            rec.nodes.z.push(v[2]);
            rec.nodes.vx.push(v[3]);
            rec.nodes.vy.push(v[4]);
            rec.nodes.vz.push(v[5]);
            for (q, buf) in [
                &mut rec.conservative,
                &mut rec.dissipative,
                &mut rec.contact,
                &mut rec.friction,
            ]
            .into_iter()
            .enumerate()
            {
                buf.fx[k] = v[6 + 3 * q];
                buf.fy[k] = v[7 + 3 * q];
                buf.fz[k] = v[8 + 3 * q];
            }
        }
        for _ in 0..n {
            let mut c = [0.0f32; 5];
            for x in &mut c {
                *x = f32::from_le_bytes(word(&mut r)?);
            }
            rec.cells.push(c);
        }
        out.push(rec);
    }
    Ok(out)
}

/// cellsim's stored forces for `nodes`: the conservative force (pressures `pressures`) and the
/// dissipative force at the nodes' velocities, from the force field of `sim` (its parameters,
/// domain and pins).
pub fn forces(sim: &Simulation, nodes: &Nodes, pressures: &[f64]) -> (ForceBuffer, ForceBuffer) {
    let mut field = sim.field().clone();
    let centres = nodes.centres();
    field.prepare(nodes, &centres);
    let mut fc = ForceBuffer::zeros(nodes.len());
    let mut fd = ForceBuffer::zeros(nodes.len());
    field.conservative(nodes, &centres, pressures, &mut fc);
    field.dissipative(nodes, &centres, &mut fd);
    (fc, fd)
}

/// A simulation of `config` (with `mesh`) in the state `nodes` at `pressures`, its stored forces
/// evaluated there as CellSim3D evaluates them before its first step (the random force zero).
pub fn simulation_at(
    config: &Config,
    mesh: Arc<CellMesh>,
    nodes: &Nodes,
    pressures: &[f64],
) -> Result<Simulation, String> {
    let n = nodes.cells();
    let base =
        Simulation::try_with_mesh(config.clone(), mesh.clone()).map_err(|e| e.to_string())?;
    let mut state = State {
        config_toml: config.to_toml(),
        step: 0,
        next_id: n as u64,
        nodes: nodes.clone(),
        centres: nodes.centres(),
        pressures: pressures.to_vec(),
        ids: (0..n as u64).collect(),
        parents: vec![u64::MAX; n],
        conservative: ForceBuffer::zeros(nodes.len()),
        dissipative: ForceBuffer::zeros(nodes.len()),
        random: ForceBuffer::zeros(nodes.len()),
        events: Vec::new(),
        ..State::default()
    };
    let (fc, fd) = forces(&base, nodes, pressures);
    state.conservative = fc;
    state.dissipative = fd;
    Simulation::restore_with_mesh(&state, mesh, "comparison state").map_err(|e| e.to_string())
}

/// Largest |a_i - b_i| over the nodes' vectors and the largest |b_i|.
pub fn difference(a: &ForceBuffer, b: &ForceBuffer) -> (f64, f64) {
    let (mut d, mut m) = (0.0f64, 0.0f64);
    for i in 0..a.fx.len() {
        let e = [a.fx[i] - b.fx[i], a.fy[i] - b.fy[i], a.fz[i] - b.fz[i]];
        d = d.max(norm(e));
        m = m.max(norm([b.fx[i], b.fy[i], b.fz[i]]));
    }
    (d, m)
}

/// The node where |a_i - b_i| is largest.
pub fn worst_node(a: &ForceBuffer, b: &ForceBuffer) -> usize {
    (0..a.fx.len())
        .max_by(|&i, &j| {
            let e = |k: usize| norm([a.fx[k] - b.fx[k], a.fy[k] - b.fy[k], a.fz[k] - b.fz[k]]);
            e(i).total_cmp(&e(j))
        })
        .unwrap_or(0)
}

/// Positions (or velocities with `velocities`) of `nodes` as a force buffer, for [`difference`].
pub fn as_buffer(nodes: &Nodes, velocities: bool) -> ForceBuffer {
    let (x, y, z) = if velocities {
        (&nodes.vx, &nodes.vy, &nodes.vz)
    } else {
        (&nodes.x, &nodes.y, &nodes.z)
    };
    ForceBuffer {
        fx: x.clone(),
        fy: y.clone(),
        fz: z.clone(),
    }
}

/// The spacing of single-precision numbers at `x` (one unit in the last place).
pub fn ulp32(x: f64) -> f64 {
    let f = (x.abs() as f32).max(f32::MIN_POSITIVE);
    f64::from(f32::from_bits(f.to_bits() + 1) - f)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Writes `bytes` to `dir/name`.
pub fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), String> {
    let p = dir.join(name);
    std::fs::write(&p, bytes).map_err(|e| format!("{}: {e}", p.display()))
}

/// Reads `dir/name`.
pub fn read_file(dir: &Path, name: &str) -> Result<Vec<u8>, String> {
    let p = dir.join(name);
    std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))
}

/// CellSim3D's mesh positions as it reads them (`C180`, single precision).
pub fn c180_f32(text: &str) -> Result<Vec<[f32; 3]>, String> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f32> = l
                .split_whitespace()
                .map(|t| t.parse::<f32>().map_err(|e| format!("C180: {t:?}: {e}")))
                .collect::<Result<_, _>>()?;
            if v.len() != 3 {
                return Err(format!("C180: {l:?} is not three coordinates"));
            }
            Ok([v[0], v[1], v[2]])
        })
        .collect()
}

fn sub3(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot3(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The angle term as CellSim3D evaluates it, in single precision: for each of the 540 angles
/// (vertex v, ends p and q, rest angle from the single-precision mesh file), the force on an
/// end `k (theta - theta0) / sqrt(|a|^2 |b|^2 - (a.b)^2 + 1e-3) (b - (a.b)/|a|^2 a)` with the
/// cosine clamped to 0.995, its negative on the vertex. Accumulated in single precision per
/// node (CellSim3D sums a node's twelve terms in another order, and its compiler fuses some
/// multiply-adds, so the two agree to rounding, not bit for bit).
pub fn angle_forces_f32(mesh: &CellMesh, rest: &[[f32; 3]], nodes: &Nodes, k: f32) -> ForceBuffer {
    let g = |a: [f32; 3], b: [f32; 3], theta0: f32| -> [f32; 3] {
        let ab = dot3(a, b);
        let aa = dot3(a, a);
        let bb = dot3(b, b);
        let c1 = -1.0f32 / (aa * bb - ab * ab + 1.0e-3f32).sqrt();
        let c2 = ab / aa;
        let cos = (ab / (aa.sqrt() * bb.sqrt())).clamp(-0.995, 0.995);
        let s = -k * c1 * (cos.acos() - theta0);
        [
            s * (b[0] - c2 * a[0]),
            s * (b[1] - c2 * a[1]),
            s * (b[2] - c2 * a[2]),
        ]
    };
    let theta0: Vec<f32> = mesh
        .topology()
        .angles()
        .iter()
        .map(|an| {
            let v = rest[an.vertex as usize];
            let a = sub3(rest[an.ends[0] as usize], v);
            let b = sub3(rest[an.ends[1] as usize], v);
            (dot3(a, b) / (dot3(a, a).sqrt() * dot3(b, b).sqrt())).acos()
        })
        .collect();
    let mut f = vec![[0.0f32; 3]; nodes.len()];
    for c in 0..nodes.cells() {
        let at = |i: usize| -> [f32; 3] {
            let k = c * NODES + i;
            [nodes.x[k] as f32, nodes.y[k] as f32, nodes.z[k] as f32]
        };
        for (an, t0) in mesh.topology().angles().iter().zip(&theta0) {
            let (v, p, q) = (an.vertex as usize, an.ends[0] as usize, an.ends[1] as usize);
            let a = sub3(at(p), at(v));
            let b = sub3(at(q), at(v));
            let fp = g(a, b, *t0);
            let fq = g(b, a, *t0);
            for d in 0..3 {
                f[c * NODES + p][d] += fp[d];
                f[c * NODES + q][d] += fq[d];
                f[c * NODES + v][d] -= fp[d] + fq[d];
            }
        }
    }
    ForceBuffer {
        fx: f.iter().map(|v| f64::from(v[0])).collect(),
        fy: f.iter().map(|v| f64::from(v[1])).collect(),
        fz: f.iter().map(|v| f64::from(v[2])).collect(),
    }
}

/// The inter-membrane friction on each node from each partner (another cell, or a pin), in
/// double precision, by brute force over node pairs within `range` (`|r|^2 <= range^2`, as
/// CellSim3D tests): `-gamma (v_ij - (v_ij . n_i) n_i)` with n_i node i's outward normal and
/// a pin's nodes at rest. Per node, the partners in order with their summed contribution.
pub fn friction_by_partner(
    mesh: &CellMesh,
    nodes: &Nodes,
    pins: &[Vec3],
    range: f64,
    gamma: f64,
) -> Vec<Vec<(usize, [f64; 3])>> {
    let nb = mesh.topology().neighbours();
    let shape = mesh.rest().positions();
    let n = nodes.len();
    let pos = |k: usize| [nodes.x[k], nodes.y[k], nodes.z[k]];
    let vel = |k: usize| [nodes.vx[k], nodes.vy[k], nodes.vz[k]];
    let mut out: Vec<Vec<(usize, [f64; 3])>> = vec![Vec::new(); n];
    for (i, slot) in out.iter_mut().enumerate() {
        let (c, a) = (i / NODES, i % NODES);
        let base = c * NODES;
        let [n1, n2, n3] = nb[a].map(|j| pos(base + j as usize));
        let u = [n2[0] - n1[0], n2[1] - n1[1], n2[2] - n1[2]];
        let w = [n3[0] - n1[0], n3[1] - n1[1], n3[2] - n1[2]];
        let cr = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        let l = norm(cr);
        let nrm = [cr[0] / l, cr[1] / l, cr[2] / l];
        let xi = pos(i);
        let vi = vel(i);
        let mut add = |partner: usize, vj: [f64; 3]| {
            let vij = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
            let vn = vij[0] * nrm[0] + vij[1] * nrm[1] + vij[2] * nrm[2];
            let f = [
                -gamma * (vij[0] - vn * nrm[0]),
                -gamma * (vij[1] - vn * nrm[1]),
                -gamma * (vij[2] - vn * nrm[2]),
            ];
            match slot.iter_mut().find(|(p, _)| *p == partner) {
                Some((_, s)) => {
                    for d in 0..3 {
                        s[d] += f[d];
                    }
                }
                None => slot.push((partner, f)),
            }
        };
        for j in 0..n {
            if j / NODES == c {
                continue;
            }
            let xj = pos(j);
            let r2 = (xi[0] - xj[0]).powi(2) + (xi[1] - xj[1]).powi(2) + (xi[2] - xj[2]).powi(2);
            if r2 <= range * range {
                add(j / NODES, vel(j));
            }
        }
        for (p, centre) in pins.iter().enumerate() {
            for s in shape {
                let xj = [centre[0] + s[0], centre[1] + s[1], centre[2] + s[2]];
                let r2 =
                    (xi[0] - xj[0]).powi(2) + (xi[1] - xj[1]).powi(2) + (xi[2] - xj[2]).powi(2);
                if r2 <= range * range {
                    add(usize::MAX - p, [0.0; 3]);
                }
            }
        }
    }
    out
}

/// A pin's nodes as CellSim3D builds them, in single precision: the mesh file's positions less
/// their centroid (summed in order, divided by 180), plus the pin's centre.
pub fn pin_nodes_f32(rest: &[[f32; 3]], centre: [f32; 3]) -> Vec<[f64; 3]> {
    let mut sum = [0.0f32; 3];
    for p in rest {
        for d in 0..3 {
            sum[d] += p[d];
        }
    }
    let mean = sum.map(|s| (f64::from(s) / 180.0) as f32);
    rest.iter()
        .map(|p| {
            let mut q = [0.0f64; 3];
            for d in 0..3 {
                q[d] = f64::from((p[d] - mean[d]) + centre[d]);
            }
            q
        })
        .collect()
}
