//! The Barnes-Hut repulsion (van der Maaten 2014): a quadtree over the embedding, whose far
//! cells act as one point at their centre of mass.
//!
//! The tree is built top-down with an explicit stack into one array, never deeper than
//! [`MAX_DEPTH`] levels: points that still share a cell there (coincident points, which made
//! `bhtsne`'s recursive tree overflow its stack) stay together in one leaf, whose pairs are summed
//! exactly.

use rayon::prelude::*;

/// The deepest level of the quadtree; below it coincident (or nearly so) points share a leaf.
pub const MAX_DEPTH: usize = 48;

/// Every point's `sum_j q_ij^2 (y_i - y_j)` and `Z = sum_{i != j} q_ij`, with
/// `q_ij = 1 / (1 + |y_i - y_j|^2)`, cells of side `w` at distance `d` taken as one point when
/// `w / d < theta`.
pub(super) fn repulsion(y: &[[f64; 2]], theta: f64) -> (Vec<[f64; 2]>, f64) {
    let tree = QuadTree::new(y);
    let theta2 = theta * theta;
    let parts: Vec<(f64, [f64; 2])> = (0..y.len())
        .into_par_iter()
        .map_init(Vec::new, |stack, i| tree.repulsion(y, i as u32, y[i], theta2, stack))
        .collect();
    let z = parts.iter().map(|p| p.0).sum();
    (parts.into_iter().map(|p| p.1).collect(), z)
}

/// A cell of the quadtree: its square (centre, half side), its points' count and centre of
/// mass, its children (`first..first + children` in the node array) or, for a leaf, its points
/// (`order[lo..hi]`).
#[derive(Clone, Copy, Debug)]
struct Cell {
    centre: [f64; 2],
    half: f64,
    mass_centre: [f64; 2],
    count: f64,
    first: u32,
    children: u8,
    lo: u32,
    hi: u32,
}

struct QuadTree {
    cells: Vec<Cell>,
    order: Vec<u32>,
}

impl QuadTree {
    /// Built top-down with an explicit stack, never deeper than [`MAX_DEPTH`].
    fn new(y: &[[f64; 2]]) -> Self {
        let n = y.len();
        let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in y {
            for k in 0..2 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        let half = ((max[0] - min[0]).max(max[1] - min[1]) / 2.0).max(1e-12) * (1.0 + 1e-9);
        let centre = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut cells = vec![cell_of(y, &order, 0, n, centre, half)];
        let mut stack = vec![(0usize, 0usize)];
        let mut scratch: Vec<u32> = Vec::with_capacity(n);
        while let Some((c, depth)) = stack.pop() {
            let Cell { centre, half, lo, hi, .. } = cells[c];
            let (lo, hi) = (lo as usize, hi as usize);
            if hi - lo <= 1 || depth >= MAX_DEPTH {
                continue;
            }
            // Split into quadrants by a stable counting sort of order[lo..hi].
            let quadrant = |i: u32| {
                let p = y[i as usize];
                usize::from(p[0] >= centre[0]) | (usize::from(p[1] >= centre[1]) << 1)
            };
            let mut counts = [0usize; 4];
            for &i in &order[lo..hi] {
                counts[quadrant(i)] += 1;
            }
            scratch.clear();
            for q in 0..4 {
                scratch.extend(order[lo..hi].iter().copied().filter(|&i| quadrant(i) == q));
            }
            order[lo..hi].copy_from_slice(&scratch);
            let first = cells.len();
            let mut at = lo;
            for q in 0..4 {
                if counts[q] == 0 {
                    continue;
                }
                let h = half / 2.0;
                let sub = [
                    centre[0] + if q & 1 == 1 { h } else { -h },
                    centre[1] + if q & 2 == 2 { h } else { -h },
                ];
                cells.push(cell_of(y, &order, at, at + counts[q], sub, h));
                stack.push((cells.len() - 1, depth + 1));
                at += counts[q];
            }
            cells[c].first = first as u32;
            cells[c].children = (cells.len() - first) as u8;
        }
        Self { cells, order }
    }

    /// For the point at `p` (index `me`): `sum_j q_ij` and `sum_j q_ij^2 (p - y_j)` over every
    /// other point, `q_ij = 1 / (1 + |p - y_j|^2)`, far cells taken as one point.
    fn repulsion(
        &self,
        y: &[[f64; 2]],
        me: u32,
        p: [f64; 2],
        theta2: f64,
        stack: &mut Vec<u32>,
    ) -> (f64, [f64; 2]) {
        let (mut z, mut f) = (0.0, [0.0, 0.0]);
        stack.clear();
        stack.push(0);
        while let Some(c) = stack.pop() {
            let cell = &self.cells[c as usize];
            let dx = [p[0] - cell.mass_centre[0], p[1] - cell.mass_centre[1]];
            let d2 = dx[0] * dx[0] + dx[1] * dx[1];
            let side = 2.0 * cell.half;
            let contains_me =
                cell.children == 0 && self.order[cell.lo as usize..cell.hi as usize].contains(&me);
            if !contains_me && side * side < theta2 * d2 {
                let q = 1.0 / (1.0 + d2);
                z += cell.count * q;
                f[0] += cell.count * q * q * dx[0];
                f[1] += cell.count * q * q * dx[1];
            } else if cell.children == 0 {
                for &j in &self.order[cell.lo as usize..cell.hi as usize] {
                    if j == me {
                        continue;
                    }
                    let q = y[j as usize];
                    let dx = [p[0] - q[0], p[1] - q[1]];
                    let q = 1.0 / (1.0 + dx[0] * dx[0] + dx[1] * dx[1]);
                    z += q;
                    f[0] += q * q * dx[0];
                    f[1] += q * q * dx[1];
                }
            } else {
                stack.extend(cell.first..cell.first + u32::from(cell.children));
            }
        }
        (z, f)
    }
}

fn cell_of(y: &[[f64; 2]], order: &[u32], lo: usize, hi: usize, centre: [f64; 2], half: f64) -> Cell {
    let mut m = [0.0, 0.0];
    for &i in &order[lo..hi] {
        m[0] += y[i as usize][0];
        m[1] += y[i as usize][1];
    }
    let count = (hi - lo) as f64;
    Cell {
        centre,
        half,
        mass_centre: [m[0] / count, m[1] / count],
        count,
        first: 0,
        children: 0,
        lo: lo as u32,
        hi: hi as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barnes_hut_with_theta_zero_is_the_exact_repulsion() {
        let y: Vec<[f64; 2]> =
            (0..50).map(|i| [(i as f64 * 0.7).sin() * 3.0, (i as f64 * 1.3).cos()]).collect();
        let tree = QuadTree::new(&y);
        let mut stack = Vec::new();
        for i in 0..50 {
            let (z, f) = tree.repulsion(&y, i as u32, y[i], 0.0, &mut stack);
            let (mut ez, mut ef) = (0.0, [0.0, 0.0]);
            for j in (0..50).filter(|&j| j != i) {
                let dx = [y[i][0] - y[j][0], y[i][1] - y[j][1]];
                let q = 1.0 / (1.0 + dx[0] * dx[0] + dx[1] * dx[1]);
                ez += q;
                ef[0] += q * q * dx[0];
                ef[1] += q * q * dx[1];
            }
            assert!((z - ez).abs() < 1e-9 && (f[0] - ef[0]).abs() < 1e-9 && (f[1] - ef[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn coincident_points_share_a_leaf_at_the_depth_limit() {
        let mut y = vec![[1.0, 1.0]; 500];
        y.push([2.0, 2.0]);
        y.push([1.0 + 1e-300, 1.0]);
        let tree = QuadTree::new(&y);
        assert!(tree.cells.len() <= 4 * MAX_DEPTH + 8, "{} cells", tree.cells.len());
        let (z, _) = tree.repulsion(&y, 0, y[0], 0.25, &mut Vec::new());
        // 500 others at distance ~0 and one at sqrt(2).
        assert!((z - (500.0 + 1.0 / 3.0)).abs() < 1e-6, "{z}");
    }
}
