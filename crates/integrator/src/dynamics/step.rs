//! The step of CellSim3D §6.2 ([`Dynamics::step`], [`Dynamics::step_with`]) and the kernels of
//! its kicks and drift.

use cellsim_forces::{CellForces, ForceBuffer, ForceField, Nodes, simd_dispatch};
use cellsim_mesh::NODES;
use rayon::prelude::*;

use super::{Dynamics, PressureRates};
use crate::noise::{CounterNoise, NoiseSource};
use crate::params::StepParams;

impl Dynamics {
    /// Advances one time step with the noise `params` describe ([`CounterNoise`]).
    pub fn step<F: ForceField>(&mut self, field: &mut F, params: &StepParams) {
        self.step_with(field, params, &CounterNoise::of(params));
    }

    /// Advances one time step with the random forces of `noise`.
    pub fn step_with<F: ForceField, N: NoiseSource>(
        &mut self,
        field: &mut F,
        params: &StepParams,
        noise: &N,
    ) {
        // The step's parallel loops are started from a thread of the pool: called from outside
        // it, each loop would hand its work to the pool and put the caller to sleep until done,
        // some ten round trips per step (a tenth of the time of a 100-cell step).
        rayon::scope(|_| self.step_in_pool(field, params, noise));
    }

    fn step_in_pool<F: ForceField, N: NoiseSource>(
        &mut self,
        field: &mut F,
        params: &StepParams,
        noise: &N,
    ) {
        let dt = params.dt;
        let half = 0.5 / params.mass;
        let sdt = dt.sqrt();
        self.step += 1;
        // The time of the positions the drift makes (t = step dt, from the count: no drift).
        field.set_time(self.step as f64 * dt);
        // 1. Kick with stored forces, drift, and the new centre of mass of each cell and its
        //    motion in the field's measure of staleness while its positions are in cache.
        let motions = {
            let (fc, fd, fr) = (&self.conservative, &self.dissipative, &self.random);
            let track = self.track_moved;
            let field = &*field;
            let n = &mut self.nodes;
            let moved = per_cell_mut(
                [
                    &mut n.x, &mut n.y, &mut n.z, &mut n.vx, &mut n.vy, &mut n.vz,
                ],
                |c, [x, y, z, vx, vy, vz]| {
                    let r = Nodes::range(c);
                    let mut largest = [[0.0; 2]; 3];
                    for (k, (x, v)) in [(&mut *x, vx), (&mut *y, vy), (&mut *z, vz)]
                        .into_iter()
                        .enumerate()
                    {
                        let f = [axis(fc, k), axis(fd, k)].map(|f| &f[r.clone()]);
                        let fr = &axis(fr, k)[r.clone()];
                        simd_dispatch!(kick_drift, x, v, f[0], f[1], fr, dt, sdt, half);
                        if track {
                            largest[k] = simd_dispatch!(largest_magnitudes, v, x);
                        }
                    }
                    let moved = if track {
                        drift_bound(largest, dt)
                    } else {
                        f64::INFINITY
                    };
                    let motion = field.cell_motion(c, [x, y, z]);
                    let centre = cellsim_mesh::geometry::centre_of_mass(x, y, z);
                    (centre, moved, motion)
                },
            );
            self.centres.clear();
            let mut motions = Vec::with_capacity(moved.len());
            for (m, (centre, d, motion)) in self.moved.iter_mut().zip(moved) {
                self.centres.push(centre);
                *m += d;
                motions.extend(motion);
            }
            motions
        };
        // 2. Pressure growth; a dying cell loses `squeeze_rate` instead, with no floor.
        //    With several cell types, each cell takes its type's rates.
        if self.type_rates.is_empty() {
            for (p, &dying) in self.pressures.iter_mut().zip(&self.dying) {
                if dying {
                    *p -= params.squeeze_rate;
                } else if *p < params.pressure_max {
                    *p += params.pressure_growth;
                }
            }
        } else {
            let type0 = PressureRates {
                growth: params.pressure_growth,
                squeeze: params.squeeze_rate,
                zero_from_step: u64::MAX,
            };
            for (c, (p, &dying)) in self.pressures.iter_mut().zip(&self.dying).enumerate() {
                let r = match self.nodes.kind(c) {
                    0 => &type0,
                    k => &self.type_rates[k - 1],
                };
                if self.step >= r.zero_from_step {
                    *p = 0.0;
                } else if dying {
                    *p -= r.squeeze;
                } else if *p < params.pressure_max {
                    *p += r.growth;
                }
            }
        }
        // 3. Contact caches and the forces at x_{n+1}: conservative, and dissipative with v_half
        //    (into the dissipative buffer, whose Fd(x_n, v_n) the kick of 1. has consumed).
        //    (`motions` is empty where the field takes none, and then gives none.)
        field.prepare_and_forces_with_motions(
            &motions,
            &self.nodes,
            &self.centres,
            &self.pressures,
            &mut self.conservative,
            &mut self.dissipative,
        );
        // 4. Per cell: fresh noise (while the kick needs it in cache), the conservative +
        //    random kick, then the dissipative kick with Fd(x, v_half); where the field allows,
        //    also the part of Fd(x, v_{n+1}) that needs only the cell's own new velocities.
        let split = field.splits_dissipative();
        {
            let silent = noise.is_silent();
            let (step, ids) = (self.step, &self.ids);
            let fc = &self.conservative;
            let (r, fd) = (&mut self.random, &mut self.dissipative);
            r.resize(self.nodes.len());
            let n = &mut self.nodes;
            let kinds = &n.kinds;
            let field = &*field;
            per_cell_mut2(
                [
                    &mut n.vx, &mut n.vy, &mut n.vz, &mut fd.fx, &mut fd.fy, &mut fd.fz,
                ],
                [&mut r.fx, &mut r.fy, &mut r.fz],
                |c, [vx, vy, vz, dx, dy, dz], [rx, ry, rz]| {
                    if silent {
                        for v in [&mut *rx, &mut *ry, &mut *rz] {
                            v.fill(0.0);
                        }
                    } else {
                        noise.fill(step, ids[c], rx, ry, rz);
                    }
                    let r = Nodes::range(c);
                    for (k, (v, (fr, fd))) in
                        [(&mut *vx, (rx, &*dx)), (vy, (ry, dy)), (vz, (rz, dz))]
                            .into_iter()
                            .enumerate()
                    {
                        let fc = &axis(fc, k)[r.clone()];
                        simd_dispatch!(kick, v, fc, fd, fr, dt, sdt, half);
                    }
                    if split {
                        let f = &mut CellForces {
                            fx: dx,
                            fy: dy,
                            fz: dz,
                        };
                        field.own_dissipative(
                            c,
                            kinds.get(c).map_or(0, |&k| usize::from(k)),
                            [vx, vy, vz],
                            f,
                        );
                    }
                },
            );
        }
        // 5. Dissipative forces with v_{n+1} (the rest of them where 4. computed a part).
        if split {
            field.add_pair_dissipative(&self.nodes, &self.centres, &mut self.dissipative);
        } else {
            field.dissipative(&self.nodes, &self.centres, &mut self.dissipative);
        }
    }
}

/// Component `k` (0 = x, 1 = y, 2 = z) of a force buffer.
#[inline(always)]
fn axis<T>(f: &ForceBuffer<T>, k: usize) -> &[T] {
    match k {
        0 => &f.fx,
        1 => &f.fy,
        _ => &f.fz,
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kick_drift(
    x: &mut [f64],
    v: &mut [f64],
    fc: &[f64],
    fd: &[f64],
    fr: &[f32],
    dt: f64,
    sdt: f64,
    half: f64,
) {
    for i in 0..x.len() {
        let fr = f64::from(fr[i]);
        v[i] = half.mul_add(sdt.mul_add(fr, dt.mul_add(fd[i], dt * fc[i])), v[i]);
        x[i] = dt.mul_add(v[i], x[i]);
    }
}

/// The largest `|v_i|` and `|x_i|`. The magnitudes are compared as integers (the bits of
/// non-negative floats order as their values), so that the loop vectorises; a NaN counts as
/// larger than every number.
#[inline(always)]
fn largest_magnitudes(v: &[f64], x: &[f64]) -> [f64; 2] {
    const MAGNITUDE: u64 = !(1 << 63);
    let (mut lv, mut lx) = (0i64, 0i64);
    for (v, x) in v.iter().zip(x) {
        lv = lv.max((v.to_bits() & MAGNITUDE) as i64);
        lx = lx.max((x.to_bits() & MAGNITUDE) as i64);
    }
    [f64::from_bits(lv as u64), f64::from_bits(lx as u64)]
}

/// A bound on the displacement of any node in one drift `x' = x + dt v` (fused, one rounding),
/// from each axis's largest `|v|` and `|x'|`: per axis `|x' - x| <= |dt| |v| + ulp(x')`, and
/// the length of the displacement at most the root of the three squares (rounded up).
fn drift_bound(largest: [[f64; 2]; 3], dt: f64) -> f64 {
    let axes = largest.map(|[v, x]| dt.abs() * v + 2.0 * f64::EPSILON * x);
    let squares = axes[0] * axes[0] + axes[1] * axes[1] + axes[2] * axes[2];
    squares.sqrt() * (1.0 + 4.0 * f64::EPSILON)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kick(v: &mut [f64], fc: &[f64], fd: &[f64], fr: &[f32], dt: f64, sdt: f64, half: f64) {
    for i in 0..v.len() {
        v[i] = half.mul_add(sdt.mul_add(f64::from(fr[i]), dt * fc[i]), v[i]);
        v[i] = (dt * fd[i]).mul_add(half, v[i]);
    }
}

/// Runs `f` on every cell's slices of `N` per-node arrays (all of the same length) and collects
/// its results in cell order.
fn per_cell_mut<const N: usize, T: Send>(
    arrays: [&mut Vec<f64>; N],
    f: impl Fn(usize, [&mut [f64]; N]) -> T + Sync,
) -> Vec<T> {
    per_cell_mut2(arrays, [], |c, a, []| f(c, a))
}

/// One cell's slices of `N` arrays of `f64` and `M` of `f32`.
type CellSlices<'a, const N: usize, const M: usize> = ([&'a mut [f64]; N], [&'a mut [f32]; M]);

/// [`per_cell_mut`] over `N` arrays of `f64` and `M` of `f32` (all of the same length).
fn per_cell_mut2<const N: usize, const M: usize, T: Send>(
    arrays: [&mut Vec<f64>; N],
    singles: [&mut Vec<f32>; M],
    f: impl Fn(usize, [&mut [f64]; N], [&mut [f32]; M]) -> T + Sync,
) -> Vec<T> {
    let cells = arrays[0].len() / NODES;
    debug_assert!(arrays.iter().all(|a| a.len() == cells * NODES));
    debug_assert!(singles.iter().all(|a| a.len() == cells * NODES));
    let mut chunks = arrays.map(|a| a.chunks_exact_mut(NODES));
    let mut single_chunks = singles.map(|a| a.chunks_exact_mut(NODES));
    let slices: Vec<CellSlices<'_, N, M>> = (0..cells)
        .map(|_| {
            (
                std::array::from_fn(|k| chunks[k].next().unwrap_or_default()),
                std::array::from_fn(|k| single_chunks[k].next().unwrap_or_default()),
            )
        })
        .collect();
    slices
        .into_par_iter()
        .enumerate()
        .map(|(k, (s, t))| f(k, s, t))
        .collect()
}
