//! Point sets and curves in the plane: box counts (of points, and of the boxes a polyline
//! passes through) and the median nearest-neighbour distance.

/// Counts of occupied boxes of side `eps` for each size, boxes anchored at
/// `origin`. Non-finite points are ignored.
pub fn box_count_points(points: &[[f64; 2]], origin: [f64; 2], sizes: &[f64]) -> Vec<usize> {
    let mut keys: Vec<(i64, i64)> = Vec::with_capacity(points.len());
    sizes
        .iter()
        .map(|&eps| {
            keys.clear();
            for p in points {
                if p[0].is_finite() && p[1].is_finite() {
                    keys.push(cell(p, origin, eps));
                }
            }
            keys.sort_unstable();
            keys.dedup();
            keys.len()
        })
        .collect()
}

fn cell(p: &[f64; 2], origin: [f64; 2], eps: f64) -> (i64, i64) {
    (
        floor_i64((p[0] - origin[0]) / eps),
        floor_i64((p[1] - origin[1]) / eps),
    )
}

/// floor(x) as an integer (saturating), without a library call on processors that lack a
/// rounding instruction in the baseline build.
#[inline(always)]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// Counts of boxes of side `eps` visited by a polyline: every box a segment passes through
/// (an exact grid traversal of each segment, so the count is that of the curve itself, not of
/// its vertices), boxes anchored at `origin`; `closed` joins the last vertex to the first.
/// Non-finite vertices end the segments that touch them.
pub fn box_count_curve(
    vertices: &[[f64; 2]],
    closed: bool,
    origin: [f64; 2],
    sizes: &[f64],
) -> Vec<usize> {
    let mut keys: Vec<(i64, i64)> = Vec::new();
    let nv = vertices.len();
    let nseg = if closed { nv } else { nv.saturating_sub(1) };
    let finite = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
    let mut occupied = BoxSet::default();
    sizes
        .iter()
        .map(|&eps| {
            keys.clear();
            for v in vertices.iter().filter(|v| finite(v)) {
                keys.push(cell(v, origin, eps));
            }
            for s in 0..nseg {
                let (a, b) = (vertices[s], vertices[(s + 1) % nv]);
                if finite(&a) && finite(&b) {
                    traverse(a, b, origin, eps, &mut keys);
                }
            }
            occupied.count(&mut keys)
        })
        .collect()
}

/// Counts distinct boxes: in a bit set over the boxes' bounding range when that is small
/// enough, by sorting otherwise.
#[derive(Default)]
struct BoxSet {
    bits: Vec<u64>,
}

impl BoxSet {
    /// Bit sets up to this many boxes (8 MB).
    const MAX_BITS: i64 = 1 << 26;

    fn count(&mut self, keys: &mut Vec<(i64, i64)>) -> usize {
        let Some(&first) = keys.first() else {
            return 0;
        };
        let (mut lo, mut hi) = (first, first);
        for &(i, j) in keys.iter() {
            lo = (lo.0.min(i), lo.1.min(j));
            hi = (hi.0.max(i), hi.1.max(j));
        }
        let (nx, ny) = (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1);
        if nx.checked_mul(ny).is_none_or(|n| n > Self::MAX_BITS) {
            keys.sort_unstable();
            keys.dedup();
            return keys.len();
        }
        let words = ((nx * ny + 63) / 64) as usize;
        self.bits.clear();
        self.bits.resize(words, 0);
        let mut n = 0;
        for &(i, j) in keys.iter() {
            let b = ((j - lo.1) * nx + (i - lo.0)) as usize;
            let (w, m) = (b / 64, 1u64 << (b % 64));
            n += (self.bits[w] & m == 0) as usize;
            self.bits[w] |= m;
        }
        n
    }
}

/// Appends the boxes strictly between the end boxes that the segment a-b crosses (the end
/// boxes are added by the caller), walking from box to box across the nearer grid line.
fn traverse(a: [f64; 2], b: [f64; 2], origin: [f64; 2], eps: f64, keys: &mut Vec<(i64, i64)>) {
    let (ca, cb) = (cell(&a, origin, eps), cell(&b, origin, eps));
    if ca == cb {
        return;
    }
    let u = [(a[0] - origin[0]) / eps, (a[1] - origin[1]) / eps];
    let d = [(b[0] - a[0]) / eps, (b[1] - a[1]) / eps];
    let mut c = [ca.0, ca.1];
    let step = [d[0].signum() as i64, d[1].signum() as i64];
    // parameter of the next grid line crossed on each axis, and between two of them
    let mut next = [f64::INFINITY; 2];
    let mut delta = [f64::INFINITY; 2];
    for k in 0..2 {
        if d[k] != 0.0 {
            let edge = if d[k] > 0.0 {
                c[k] as f64 + 1.0
            } else {
                c[k] as f64
            };
            next[k] = (edge - u[k]) / d[k];
            delta[k] = 1.0 / d[k].abs();
        }
    }
    let moves = (cb.0 - ca.0).abs() + (cb.1 - ca.1).abs();
    for _ in 0..moves {
        let k = if next[0] < next[1] { 0 } else { 1 };
        c[k] += step[k];
        next[k] += delta[k];
        if (c[0], c[1]) == cb {
            return;
        }
        keys.push((c[0], c[1]));
    }
}

/// Median nearest-neighbour distance of a point set (grid hashing, O(n));
/// 0 for fewer than two distinct points.
pub fn median_nearest_neighbour(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    if n < 2 {
        return 0.0;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in points {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let area = ((x1 - x0) * (y1 - y0)).max(((x1 - x0).max(y1 - y0)).powi(2) / n as f64);
    let c = (area / n as f64).sqrt().max(1e-300);
    if !c.is_finite() || c <= 0.0 {
        return 0.0;
    }
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> =
        std::collections::HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(cell(p, [x0, y0], c)).or_default().push(i);
    }
    let mut d: Vec<f64> = Vec::with_capacity(n);
    for (i, p) in points.iter().enumerate() {
        let (cx, cy) = cell(p, [x0, y0], c);
        let mut best = f64::INFINITY;
        let mut ring = 1i64;
        loop {
            for gx in cx - ring..=cx + ring {
                for gy in cy - ring..=cy + ring {
                    if let Some(v) = grid.get(&(gx, gy)) {
                        for &j in v {
                            if j != i {
                                let dd = (points[j][0] - p[0]).hypot(points[j][1] - p[1]);
                                if dd > 0.0 && dd < best {
                                    best = dd;
                                }
                            }
                        }
                    }
                }
            }
            // a neighbour found within `ring` cells is exact once the ring
            // radius exceeds it
            if best <= (ring as f64) * c || ring > 64 {
                break;
            }
            ring *= 2;
        }
        if best.is_finite() {
            d.push(best);
        }
    }
    if d.is_empty() {
        return 0.0;
    }
    let mid = d.len() / 2;
    d.select_nth_unstable_by(mid, f64::total_cmp);
    d[mid]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_counts_by_hand() {
        let pts = [[0.0, 0.0], [0.5, 0.5], [1.5, 0.2], [3.9, 3.9]];
        assert_eq!(
            box_count_points(&pts, [0.0, 0.0], &[1.0, 2.0, 4.0]),
            vec![3, 2, 1]
        );
        // a unit-length horizontal segment from 0 to 4 visits 4 boxes of size 1 (plus the end box)
        assert_eq!(
            box_count_curve(&[[0.0, 0.5], [3.99, 0.5]], false, [0.0, 0.0], &[1.0]),
            vec![4]
        );
        let nn = median_nearest_neighbour(&[[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]);
        assert!((nn - 1.0).abs() < 1e-12);
    }
}
