//! t-SNE (van der Maaten and Hinton 2008) to two dimensions, with the Barnes-Hut gradient
//! (van der Maaten 2014) and openTSNE's schedule.
//!
//! Written here rather than taken from linfa-tsne: its `bhtsne` backend recursed without end
//! building its Barnes-Hut tree on the features of ordinary games (a stack overflow aborts the
//! process), and its exact fallback costs `O(n^2)` time and memory per iteration (60 s for 2000
//! games). This one:
//! - finds each game's `3 x perplexity` nearest neighbours ([`crate::neighbours`]: exact up to
//!   20,000 games, from random-projection trees above, as openTSNE), and calibrates their
//!   affinities to the perplexity by bisection, as every t-SNE does;
//! - builds its quadtree iteratively into one array, never deeper than [`MAX_DEPTH`] levels:
//!   points that still share a cell there stay together in one leaf, whose pairs are summed
//!   exactly. Coincident points, the case that broke `bhtsne`, cost nothing special;
//! - starts from the first two principal components, scaled to a standard deviation of 1e-4,
//!   and runs openTSNE's schedule: 250 iterations with exaggeration 12, then 500 without,
//!   momentum 0.8, learning rate `n / exaggeration`, delta-bar-delta gains;
//! - is deterministic: every point's repulsion is computed on its own (in parallel) and the sums
//!   over points are taken in order, so the embedding does not depend on the number of threads.

use ndarray::{Array2, ArrayView2};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rayon::prelude::*;

/// Settings of one embedding.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    /// Perplexity (effective number of neighbours); at most `(n - 1) / 3` is used.
    pub perplexity: f64,
    /// Iterations with early exaggeration.
    pub early_iterations: usize,
    /// The exaggeration of those iterations.
    pub exaggeration: f64,
    /// Iterations after them.
    pub iterations: usize,
    /// Barnes-Hut accuracy: a cell of side `w` at distance `d` is one point when `w / d < theta`.
    pub theta: f64,
    /// Seed (of the start when the features have no spread; otherwise the start is PCA's).
    pub seed: u64,
}

impl Default for Params {
    /// openTSNE's defaults.
    fn default() -> Self {
        Self {
            perplexity: 30.0,
            early_iterations: 250,
            exaggeration: 12.0,
            iterations: 500,
            theta: 0.5,
            seed: 0,
        }
    }
}

/// An embedding and its Kullback-Leibler divergence `KL(P || Q)` (Q by the Barnes-Hut
/// normalisation of the last iteration).
#[derive(Clone, Debug)]
pub struct Embedding {
    /// `[n, 2]` positions.
    pub points: Array2<f64>,
    /// The divergence, in nats.
    pub kl: f64,
}

/// The deepest level of the quadtree; below it coincident (or nearly so) points share a leaf.
pub const MAX_DEPTH: usize = 48;

/// A symmetric sparse affinity matrix in rows (CSR).
struct Affinities {
    start: Vec<usize>,
    column: Vec<u32>,
    value: Vec<f64>,
}

/// Embeds the rows of `data` (at least two).
pub fn embed(data: ArrayView2<'_, f64>, params: &Params) -> Embedding {
    let n = data.nrows();
    assert!(n >= 2, "t-SNE needs at least two points");
    let perplexity = params.perplexity.min((n as f64 - 1.0) / 3.0).max(1.0);
    let p = affinities(data, perplexity, params.seed);
    let mut y = start(data, params.seed);
    let mut update = vec![[0.0f64; 2]; n];
    let mut gains = vec![[1.0f64; 2]; n];
    let total = params.early_iterations + params.iterations;
    let mut z = 1.0;
    for it in 0..total {
        let exaggeration = if it < params.early_iterations { params.exaggeration } else { 1.0 };
        let rate = (n as f64 / exaggeration).max(1.0);
        let (grad, sum_q) = gradient(&p, &y, exaggeration, params.theta);
        z = sum_q;
        for i in 0..n {
            for k in 0..2 {
                let g = grad[i][k];
                gains[i][k] =
                    if (g > 0.0) != (update[i][k] > 0.0) { gains[i][k] + 0.2 } else { gains[i][k] * 0.8 };
                gains[i][k] = gains[i][k].max(0.01);
                update[i][k] = 0.8 * update[i][k] - rate * gains[i][k] * g;
                y[i][k] += update[i][k];
            }
        }
        // Keep the embedding centred.
        let mean = y.iter().fold([0.0, 0.0], |m, p| [m[0] + p[0], m[1] + p[1]]);
        for p in &mut y {
            p[0] -= mean[0] / n as f64;
            p[1] -= mean[1] / n as f64;
        }
    }
    let kl = divergence(&p, &y, z);
    let points = Array2::from_shape_fn((n, 2), |(i, k)| y[i][k]);
    Embedding { points, kl }
}

/// The conditional affinities `p(j | i)` over each row's neighbours, calibrated to
/// `perplexity` by bisection on the Gaussian's precision, then symmetrised:
/// `P_ij = (p(j | i) + p(i | j)) / 2n`.
fn affinities(data: ArrayView2<'_, f64>, perplexity: f64, seed: u64) -> Affinities {
    let n = data.nrows();
    let k = ((3.0 * perplexity) as usize).clamp(1, n - 1);
    let near = crate::neighbours::nearest(data, k, crate::neighbours::default_trees(n), seed);
    let target = perplexity.ln();
    let conditional: Vec<Vec<f64>> = near
        .par_iter()
        .map(|row| {
            let d0 = row[0].0;
            let (mut beta, mut lo, mut hi) = (1.0f64, 0.0f64, f64::INFINITY);
            let mut p = vec![0.0; row.len()];
            for _ in 0..200 {
                let mut sum = 0.0;
                let mut weighted = 0.0;
                for (q, &(d, _)) in p.iter_mut().zip(row) {
                    *q = (-beta * (d - d0)).exp();
                    sum += *q;
                    weighted += *q * (d - d0);
                }
                let entropy = sum.ln() + beta * weighted / sum;
                if (entropy - target).abs() < 1e-5 {
                    break;
                }
                if entropy > target {
                    lo = beta;
                    beta = if hi.is_finite() { (beta + hi) / 2.0 } else { beta * 2.0 };
                } else {
                    hi = beta;
                    beta = (beta + lo) / 2.0;
                }
            }
            let sum: f64 = p.iter().sum();
            p.iter().map(|v| v / sum).collect()
        })
        .collect();
    // Symmetrise: every (i, j, p(j|i)) and its mirror, sorted and merged.
    let mut entries: Vec<(u32, u32, f64)> = Vec::with_capacity(2 * n * k);
    for (i, (row, p)) in near.iter().zip(&conditional).enumerate() {
        for (&(_, j), &v) in row.iter().zip(p) {
            entries.push((i as u32, j, v));
            entries.push((j, i as u32, v));
        }
    }
    entries.par_sort_unstable_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)).then(a.2.total_cmp(&b.2)));
    let mut start = vec![0usize; n + 1];
    let mut column = Vec::with_capacity(entries.len());
    let mut value: Vec<f64> = Vec::with_capacity(entries.len());
    let mut last: Option<(u32, u32)> = None;
    for (i, j, v) in entries {
        if last == Some((i, j)) {
            *value.last_mut().expect("merged") += v;
        } else {
            column.push(j);
            value.push(v);
            start[i as usize + 1] = column.len();
            last = Some((i, j));
        }
    }
    for i in 0..n {
        start[i + 1] = start[i + 1].max(start[i]);
    }
    let scale = 1.0 / (2.0 * n as f64);
    value.iter_mut().for_each(|v| *v *= scale);
    Affinities { start, column, value }
}

/// The start: the first two principal components (by power iteration on the covariance),
/// scaled to a standard deviation of 1e-4 on the first; a seeded Gaussian of that spread when
/// the features do not vary.
fn start(data: ArrayView2<'_, f64>, seed: u64) -> Vec<[f64; 2]> {
    let (n, d) = data.dim();
    let mean = data.mean_axis(ndarray::Axis(0)).expect("rows");
    let centred = &data - &mean;
    let cov = centred.t().dot(&centred); // [d, d]
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut normal = move || {
        // Box-Muller.
        let u = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        let v = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let mut components: Vec<ndarray::Array1<f64>> = Vec::new();
    for _ in 0..2 {
        let mut v = ndarray::Array1::from_shape_fn(d, |_| normal());
        for _ in 0..300 {
            for c in &components {
                let along = v.dot(c);
                v.scaled_add(-along, c);
            }
            let w = cov.dot(&v);
            let norm = w.dot(&w).sqrt();
            if norm < 1e-300 {
                break;
            }
            v = w / norm;
        }
        // A fixed sign: the largest coordinate positive.
        let big = v.iter().copied().fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
        if big < 0.0 {
            v.mapv_inplace(|x| -x);
        }
        components.push(v);
    }
    let pc: Vec<[f64; 2]> =
        centred.outer_iter().map(|r| [r.dot(&components[0]), r.dot(&components[1])]).collect();
    let sd = (pc.iter().map(|p| p[0] * p[0]).sum::<f64>() / n as f64).sqrt();
    if sd.is_finite() && sd > 1e-12 {
        pc.iter().map(|p| [p[0] / sd * 1e-4, p[1] / sd * 1e-4]).collect()
    } else {
        (0..n).map(|_| [normal() * 1e-4, normal() * 1e-4]).collect()
    }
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

/// The gradient of `KL(P || Q)` (without the constant factor 4, as openTSNE, whose learning
/// rate assumes it) and the normalisation `Z = sum_{i != j} q_ij`.
fn gradient(p: &Affinities, y: &[[f64; 2]], exaggeration: f64, theta: f64) -> (Vec<[f64; 2]>, f64) {
    let tree = QuadTree::new(y);
    let theta2 = theta * theta;
    let parts: Vec<([f64; 2], f64, [f64; 2])> = (0..y.len())
        .into_par_iter()
        .map_init(Vec::new, |stack, i| {
            let yi = y[i];
            let mut attract = [0.0, 0.0];
            for e in p.start[i]..p.start[i + 1] {
                let yj = y[p.column[e] as usize];
                let dx = [yi[0] - yj[0], yi[1] - yj[1]];
                let w = p.value[e] / (1.0 + dx[0] * dx[0] + dx[1] * dx[1]);
                attract[0] += w * dx[0];
                attract[1] += w * dx[1];
            }
            let (z, repel) = tree.repulsion(y, i as u32, yi, theta2, stack);
            (attract, z, repel)
        })
        .collect();
    let z: f64 = parts.iter().map(|p| p.1).sum::<f64>().max(f64::MIN_POSITIVE);
    let grad = parts
        .iter()
        .map(|(a, _, r)| [exaggeration * a[0] - r[0] / z, exaggeration * a[1] - r[1] / z])
        .collect();
    (grad, z)
}

/// `KL(P || Q) = sum P_ij ln(P_ij / Q_ij)`, `Q_ij = q_ij / Z`.
fn divergence(p: &Affinities, y: &[[f64; 2]], z: f64) -> f64 {
    (0..y.len())
        .map(|i| {
            (p.start[i]..p.start[i + 1])
                .map(|e| {
                    let (v, yj) = (p.value[e], y[p.column[e] as usize]);
                    let d2 = (y[i][0] - yj[0]).powi(2) + (y[i][1] - yj[1]).powi(2);
                    if v > 0.0 { v * (v * z * (1.0 + d2)).ln() } else { 0.0 }
                })
                .sum::<f64>()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two tight groups far apart, and exact duplicates.
    fn groups() -> Array2<f64> {
        Array2::from_shape_fn((60, 4), |(i, j)| {
            let base = if i < 30 { 0.0 } else { 20.0 };
            base + ((i * 7 + j * 3) % 11) as f64 * 0.1
        })
    }

    #[test]
    fn affinities_are_symmetric_and_sum_to_one() {
        let p = affinities(groups().view(), 5.0, 0);
        let total: f64 = p.value.iter().sum();
        assert!((total - 1.0).abs() < 1e-9, "{total}");
        let at = |i: usize, j: u32| {
            (p.start[i]..p.start[i + 1]).find(|&e| p.column[e] == j).map_or(0.0, |e| p.value[e])
        };
        for i in 0..60 {
            for e in p.start[i]..p.start[i + 1] {
                let j = p.column[e];
                assert!((p.value[e] - at(j as usize, i as u32)).abs() < 1e-15);
            }
        }
    }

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

    #[test]
    fn separated_groups_stay_separated_and_the_embedding_is_seeded() {
        let x = groups();
        let params = Params { iterations: 300, ..Params::default() };
        let a = embed(x.view(), &params);
        assert_eq!(a.points, embed(x.view(), &params).points);
        assert!(a.kl.is_finite() && a.kl >= 0.0, "{}", a.kl);
        let centre = |r: std::ops::Range<usize>| {
            let m = a.points.slice(ndarray::s![r, ..]).mean_axis(ndarray::Axis(0)).unwrap();
            [m[0], m[1]]
        };
        let (c0, c1) = (centre(0..30), centre(30..60));
        let gap = ((c0[0] - c1[0]).powi(2) + (c0[1] - c1[1]).powi(2)).sqrt();
        let spread = (0..30)
            .map(|i| ((a.points[[i, 0]] - c0[0]).powi(2) + (a.points[[i, 1]] - c0[1]).powi(2)).sqrt())
            .fold(0.0, f64::max);
        assert!(gap > 2.0 * spread, "gap {gap}, spread {spread}");
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        assert_eq!(one.install(|| embed(x.view(), &params)).points, a.points);
    }
}
