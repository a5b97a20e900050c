//! Which replicates and times of a radial colony have a front to analyse.

use crate::error::{Result, RoughnessError};
use crate::front::PointEnsemble;

/// The fewest cells a radial colony needs at a time for its front to be analysed: with fewer,
/// most of the angular bins (about 2 sqrt(cells)) are empty.
pub const MIN_RADIAL_CELLS: usize = 32;

/// The replicates and times a radial analysis can use: replicates that never reach
/// [`MIN_RADIAL_CELLS`] cells (a seed cell caged by pins stops growing) are left out, and so are
/// the times at which a remaining replicate has fewer. Returns the points kept and what was
/// left out, in words (the replicates first, then the times); fewer than two replicates left is
/// [`RoughnessError::TooFewGrownRuns`], which names the replicates left out.
pub fn radial_selection(mut points: PointEnsemble) -> Result<(PointEnsemble, Vec<String>)> {
    let mut notes = Vec::new();
    let most: Vec<usize> = (0..points.runs.len())
        .map(|r| {
            points
                .snapshots
                .iter()
                .map(|s| s.points[r].len())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let keep: Vec<usize> = (0..points.runs.len())
        .filter(|&r| most[r] >= MIN_RADIAL_CELLS)
        .collect();
    for (r, label) in points.runs.iter().enumerate() {
        if most[r] < MIN_RADIAL_CELLS {
            notes.push(format!(
                "replicate {label} (never more than {} cells: the colony stopped growing)",
                most[r]
            ));
        }
    }
    if keep.len() < 2 {
        return Err(RoughnessError::TooFewGrownRuns {
            min_cells: MIN_RADIAL_CELLS,
            left_out: notes,
        });
    }
    points.runs = keep.iter().map(|&r| points.runs[r].clone()).collect();
    for s in &mut points.snapshots {
        s.points = keep
            .iter()
            .map(|&r| std::mem::take(&mut s.points[r]))
            .collect();
    }
    let before = points.snapshots.len();
    points
        .snapshots
        .retain(|s| s.points.iter().all(|p| p.len() >= MIN_RADIAL_CELLS));
    if let Some(first) = points.snapshots.first()
        && points.snapshots.len() < before
    {
        notes.push(format!(
            "the {} times before t = {} (some replicate had fewer than {MIN_RADIAL_CELLS} \
                 cells)",
            before - points.snapshots.len(),
            first.t
        ));
    }
    Ok((points, notes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::front::PointSnapshot;

    /// `n` points on a circle of radius 1 + n / 10.
    fn colony(n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                let r = 1.0 + n as f64 / 10.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    }

    #[test]
    fn radial_selection_leaves_out_stalled_replicates_and_early_times() {
        // Replicate 0 stalls at 2 cells; 1 and 2 grow, 2 more slowly.
        let sizes = [[1, 1, 1], [2, 8, 4], [2, 40, 20], [2, 80, 40], [2, 160, 80]];
        let points = PointEnsemble {
            runs: vec!["0".into(), "1".into(), "2".into()],
            snapshots: sizes
                .iter()
                .enumerate()
                .map(|(t, n)| PointSnapshot {
                    t: t as f64,
                    points: n.iter().map(|&n| colony(n)).collect(),
                })
                .collect(),
        };
        let (kept, notes) = radial_selection(points.clone()).unwrap();
        assert_eq!(kept.runs, ["1", "2"]);
        let times: Vec<f64> = kept.snapshots.iter().map(|s| s.t).collect();
        assert_eq!(times, [3.0, 4.0], "t = 2 has a replicate with 20 cells");
        assert_eq!(kept.snapshots[0].points[1].len(), 40);
        assert_eq!(kept.snapshots[1].points[0], colony(160));
        assert_eq!(
            notes,
            [
                "replicate 0 (never more than 2 cells: the colony stopped growing)",
                "the 3 times before t = 3 (some replicate had fewer than 32 cells)"
            ]
        );
        // With only one replicate left: an error that names the stalled ones.
        let mut two = points;
        two.runs.truncate(2);
        for s in &mut two.snapshots {
            s.points.truncate(2);
            s.points[1] = colony(3);
        }
        let e = radial_selection(two).unwrap_err();
        assert!(
            matches!(&e, RoughnessError::TooFewGrownRuns { min_cells: 32, left_out } if left_out.len() == 2),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "fewer than 2 replicates reach 32 cells, the fewest a radial front can be analysed \
             with (replicate 0 (never more than 2 cells: the colony stopped growing), replicate 1 \
             (never more than 3 cells: the colony stopped growing) did not)"
        );
    }

    #[test]
    fn grown_replicates_are_kept_whole() {
        let points = PointEnsemble {
            runs: vec!["a".into(), "b".into()],
            snapshots: (0..3)
                .map(|t| PointSnapshot {
                    t: t as f64,
                    points: vec![colony(MIN_RADIAL_CELLS + t), colony(MIN_RADIAL_CELLS)],
                })
                .collect(),
        };
        let (kept, notes) = radial_selection(points.clone()).unwrap();
        assert_eq!(kept, points);
        assert!(notes.is_empty(), "{notes:?}");
    }
}
