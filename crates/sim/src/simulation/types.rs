//! Cell types ([`crate::config::CellTypeSection`]): which initial cells take each type, and the
//! simulation's side of a colony of several types (each cell's type lives with its nodes,
//! [`cellsim_forces::Nodes::kinds`]; the force field and the pressure update read it there, the
//! division trigger, the daughters and the apoptosis draws here).
//!
//! The initial choice is made once, before the first force evaluation, from the initial
//! centres: types in the order listed, each among the cells no earlier type took. A resumed run
//! keeps the types its state holds.

use cellsim_mesh::Vec3;
use cellsim_random::{Purpose, stream, uniform};

use super::Simulation;
use crate::config::{Config, TypePlacement};

/// The type of every initial cell (`centres` in the order of their stable ids 0, 1, ...): 0
/// for the default, `k` for the `k`-th `[[cell_types]]` table. Empty where there is no table
/// or no cell takes another type.
pub fn initial_kinds(config: &Config, centres: &[Vec3]) -> Vec<u8> {
    let n = centres.len();
    let mut kinds = vec![0u8; n];
    if n == 0 || config.cell_types.is_empty() {
        return Vec::new();
    }
    let mean = {
        let mut s = [0.0; 3];
        for c in centres {
            for a in 0..3 {
                s[a] += c[a];
            }
        }
        s.map(|v| v / n as f64)
    };
    let distance = |c: &Vec3| {
        ((c[0] - mean[0]).powi(2) + (c[1] - mean[1]).powi(2) + (c[2] - mean[2]).powi(2)).sqrt()
    };
    let radius = centres.iter().map(distance).fold(0.0, f64::max);
    for (k, t) in config.cell_types.iter().enumerate() {
        let kind = (k + 1) as u8;
        let free: Vec<usize> = (0..n).filter(|&c| kinds[c] == 0).collect();
        let chosen: Vec<usize> = match t.placement {
            TypePlacement::Random => {
                let wanted = match (t.count, t.fraction) {
                    (Some(count), _) => count.min(n as u64) as usize,
                    (None, Some(f)) => (f * n as f64).round() as usize,
                    (None, None) => 0,
                };
                // The cells with the smallest draws (ties, which a 53-bit draw makes
                // negligible, broken by id).
                let mut draws: Vec<(f64, usize)> = free
                    .iter()
                    .map(|&c| {
                        let mut rng =
                            stream(config.run.seed, Purpose::CellTypes, kind as u64, c as u128);
                        (uniform(&mut rng), c)
                    })
                    .collect();
                draws.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                draws.truncate(wanted);
                draws.into_iter().map(|(_, c)| c).collect()
            }
            TypePlacement::Inner => {
                let r = t.radius.unwrap_or(0.0) * radius;
                free.into_iter()
                    .filter(|&c| distance(&centres[c]) <= r)
                    .collect()
            }
            TypePlacement::BelowY => {
                let top = t.y_below.unwrap_or(f64::NEG_INFINITY);
                free.into_iter().filter(|&c| centres[c][1] <= top).collect()
            }
        };
        for c in chosen {
            kinds[c] = kind;
        }
    }
    if kinds.iter().all(|&k| k == 0) {
        Vec::new()
    } else {
        kinds
    }
}

impl Simulation {
    /// The type of each cell (0 for the default, `k` for the `k`-th `[[cell_types]]` table);
    /// empty while every cell is of the default type.
    pub fn kinds(&self) -> &[u8] {
        &self.dynamics.nodes().kinds
    }

    /// The name of each type, the default's ("default") first.
    pub fn type_names(&self) -> Vec<String> {
        self.types.iter().map(|t| t.name.clone()).collect()
    }

    /// The type of cell `c`.
    #[inline]
    pub(super) fn kind_of(&self, c: usize) -> usize {
        self.dynamics.nodes().kind(c)
    }

    /// Gives the integrator the types' pressure rates (none for a colony of one type).
    pub(crate) fn apply_type_rates(&mut self) {
        let rates = if self.types.len() > 1 {
            self.types[1..].iter().map(|t| t.pressure).collect()
        } else {
            Vec::new()
        };
        self.dynamics.set_type_rates(rates);
    }

    /// The type of every cell is one the configuration lists: the message for a state whose
    /// types are not.
    pub(crate) fn check_kinds(&self) -> Result<(), String> {
        let nodes = self.dynamics.nodes();
        if !nodes.kinds_fit() {
            return Err(format!(
                "{} cell types for {} cells",
                nodes.kinds.len(),
                nodes.cells()
            ));
        }
        match nodes
            .kinds
            .iter()
            .find(|&&k| usize::from(k) >= self.types.len())
        {
            Some(k) => Err(format!(
                "a cell of type {k}, but the configuration has {} cell types",
                self.types.len()
            )),
            None => Ok(()),
        }
    }
}
