//! K-means (Lloyd's algorithm), with the paper's random initial centroids or k-means++, the best
//! of several seeded restarts.
//!
//! Written here rather than taken from linfa: linfa-clustering 0.8's K-means computed every
//! point-to-centroid distance one pair at a time through `ndarray-stats` and was most of the
//! analysis's time (the elbow runs 10 restarts for each K = 1..10). Here one step is a matrix
//! product (`ndarray`'s `dot`, the `matrixmultiply` kernels with runtime AVX2/FMA dispatch):
//! `|x - c|^2 = |x|^2 - 2 x.c + |c|^2` for a block of rows against every centroid at once, then
//! the centroids as sums over the same blocks. Games with identical features are clustered once,
//! with their count as a weight, which changes no assignment and no sum.
//!
//! Rows that are mostly zeros (the paper's one-hot sequence features: about 30 ones in 600
//! columns) are kept by their nonzero entries ([`Rows::Sparse`]): a row's products with the `k`
//! centroids then cost `nonzeros x k` instead of `columns x k`, which is what lets the elbow's
//! 550 fits run on 100,000 games.
//!
//! The stopping rule is scikit-learn's: the centroids moved by less than `tolerance` times the
//! mean variance of the features (summed squared shift), or `max_iterations` steps. An empty
//! cluster takes the point farthest from its centroid, as scikit-learn relocates it.
//!
//! Deterministic: rows are processed in fixed blocks whose partial sums are added in block
//! order, so the result does not depend on the number of threads.

use crate::cluster::dist2;
use crate::sparse::Csr;
use ndarray::{Array1, Array2, ArrayView1, ArrayView2, ArrayViewMut1, Axis, s};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rayon::prelude::*;

/// How K-means picks its first centroids.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// Random games as the initial centroids (the paper's choice).
    Random,
    /// k-means++ (Arthur and Vassilvitskii 2007): each next centroid drawn with probability
    /// proportional to the squared distance to the nearest one so far.
    KmeansPlusPlus,
}

/// Settings of one K-means fit.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    /// Number of clusters.
    pub k: usize,
    /// Initialisation.
    pub init: Init,
    /// Seeded restarts; the one with the lowest SSE is kept (ties: the first).
    pub restarts: usize,
    /// Relative tolerance (scikit-learn's `tol`, default 1e-4).
    pub tolerance: f64,
    /// Most Lloyd steps per restart (scikit-learn's default 300).
    pub max_iterations: usize,
    /// Seed of every restart.
    pub seed: u64,
}

/// A fit: the cluster of each row, the `[k, dims]` centroids and the SSE (inertia).
#[derive(Clone, Debug)]
pub struct Fit {
    /// Cluster of each row.
    pub labels: Vec<usize>,
    /// `[k, dims]` centroids.
    pub centroids: Array2<f64>,
    /// Sum of squared distances to the nearest centroid.
    pub sse: f64,
}

/// Rows per block of the distance products and the centroid sums.
const BLOCK: usize = 256;

/// Rows kept by their nonzero entries when fewer than one entry in this many is nonzero.
const SPARSE_BELOW: usize = 8;

/// The rows K-means works on: every entry, or only the nonzero ones.
enum Rows {
    Dense(Array2<f64>),
    Sparse(Csr),
}

impl Rows {
    fn nrows(&self) -> usize {
        match self {
            Rows::Dense(x) => x.nrows(),
            Rows::Sparse(x) => x.rows(),
        }
    }

    fn ncols(&self) -> usize {
        match self {
            Rows::Dense(x) => x.ncols(),
            Rows::Sparse(x) => x.columns(),
        }
    }

    /// `x_i . v`.
    fn dot(&self, i: usize, v: ArrayView1<'_, f64>) -> f64 {
        match self {
            Rows::Dense(x) => x.row(i).dot(&v),
            Rows::Sparse(x) => x.dot_dense(i, v),
        }
    }

    /// `x_i . x_j`.
    fn dot_rows(&self, i: usize, j: usize) -> f64 {
        match self {
            Rows::Dense(x) => x.row(i).dot(&x.row(j)),
            Rows::Sparse(x) => {
                let ((a, va), (b, vb)) = (x.row(i), x.row(j));
                let (mut p, mut q, mut sum) = (0, 0, 0.0);
                while p < a.len() && q < b.len() {
                    match a[p].cmp(&b[q]) {
                        std::cmp::Ordering::Less => p += 1,
                        std::cmp::Ordering::Greater => q += 1,
                        std::cmp::Ordering::Equal => {
                            sum += va[p] * vb[q];
                            (p, q) = (p + 1, q + 1);
                        }
                    }
                }
                sum
            }
        }
    }

    /// `out += w x_i`.
    fn add_to(&self, i: usize, w: f64, mut out: ArrayViewMut1<'_, f64>) {
        match self {
            Rows::Dense(x) => out.scaled_add(w, &x.row(i)),
            Rows::Sparse(x) => {
                let (index, value) = x.row(i);
                for (&j, &x) in index.iter().zip(value) {
                    out[j as usize] += w * x;
                }
            }
        }
    }

    /// Row `i` with every entry.
    fn dense(&self, i: usize) -> Array1<f64> {
        let mut row = Array1::zeros(self.ncols());
        self.add_to(i, 1.0, row.view_mut());
        row
    }

    /// `|x_i - c|^2`, `c_norm = |c|^2`; for a sparse row
    /// `|c|^2 + sum over its nonzeros of (x_j - c_j)^2 - c_j^2`.
    fn dist2(&self, i: usize, c: ArrayView1<'_, f64>, c_norm: f64) -> f64 {
        match self {
            Rows::Dense(x) => dist2(x.row(i), c),
            Rows::Sparse(x) => {
                let (index, value) = x.row(i);
                let own: f64 = index
                    .iter()
                    .zip(value)
                    .map(|(&j, &x)| {
                        let cj = c[j as usize];
                        (x - cj) * (x - cj) - cj * cj
                    })
                    .sum();
                (c_norm + own).max(0.0)
            }
        }
    }

    /// The products of rows `lo..hi` with every centroid, `[hi - lo, k]`; `ct` is the centroids
    /// transposed, `[columns, k]` in standard layout (for sparse rows).
    fn products(&self, lo: usize, hi: usize, centroids: &Array2<f64>, ct: &Array2<f64>) -> Array2<f64> {
        match self {
            Rows::Dense(x) => x.slice(s![lo..hi, ..]).dot(&centroids.t()),
            Rows::Sparse(x) => {
                let k = centroids.nrows();
                let mut out = Array2::<f64>::zeros((hi - lo, k));
                for (r, mut prod) in out.outer_iter_mut().enumerate() {
                    Self::sparse_products(x, lo + r, ct, prod.as_slice_mut().expect("standard layout"));
                }
                out
            }
        }
    }

    /// The products of row `i` with every centroid.
    fn products_of(&self, i: usize, centroids: &Array2<f64>, ct: &Array2<f64>) -> Array1<f64> {
        match self {
            Rows::Dense(x) => centroids.dot(&x.row(i)),
            Rows::Sparse(x) => {
                let mut out = Array1::zeros(centroids.nrows());
                Self::sparse_products(x, i, ct, out.as_slice_mut().expect("standard layout"));
                out
            }
        }
    }

    /// `out[c] = x_i . centroid c`, through the row's nonzeros: a row of `ct` per nonzero.
    fn sparse_products(x: &Csr, i: usize, ct: &Array2<f64>, out: &mut [f64]) {
        let (index, value) = x.row(i);
        let ct = ct.as_slice().expect("standard layout");
        let k = out.len();
        for (&j, &x) in index.iter().zip(value) {
            let c = &ct[j as usize * k..(j as usize + 1) * k];
            for (o, &cv) in out.iter_mut().zip(c) {
                *o += x * cv;
            }
        }
    }

    /// The given rows as a dense `[rows, columns]` matrix.
    fn select(&self, rows: &[usize]) -> Array2<f64> {
        let mut out = Array2::zeros((rows.len(), self.ncols()));
        for (mut o, &i) in out.outer_iter_mut().zip(rows) {
            self.add_to(i, 1.0, o.view_mut());
        }
        out
    }
}

/// The distinct rows of `data` and how often each occurs, and the distinct row of every row.
struct Distinct {
    rows: Rows,
    weights: Vec<f64>,
    of_row: Vec<usize>,
}

fn distinct(data: ArrayView2<'_, f64>) -> Distinct {
    let (n, columns) = data.dim();
    let nonzeros = data.iter().filter(|v| **v != 0.0).count();
    let sparse = nonzeros.saturating_mul(SPARSE_BELOW) < n.saturating_mul(columns);
    // A row's nonzero entries (column and value), -0 counted as 0.
    let entries = |i: usize| {
        data.row(i).into_iter().enumerate().filter(|(_, v)| **v != 0.0).map(|(j, v)| (j as u32, *v))
    };
    // Its key: the same, with the value's bits.
    let (first, of_row) = crate::distinct::group_equal(
        (0..n).map(|i| entries(i).map(|(j, v)| (j, v.to_bits())).collect::<Vec<_>>()),
    );
    let mut weights = vec![0.0; first.len()];
    for &g in &of_row {
        weights[g] += 1.0;
    }
    let rows = if sparse {
        let mut rows = Csr::new(columns);
        for &i in &first {
            rows.push(entries(i));
        }
        Rows::Sparse(rows)
    } else {
        Rows::Dense(data.select(Axis(0), &first))
    };
    Distinct { rows, weights, of_row }
}

/// K-means on the rows of `data` (at least `k` of them, `k >= 1`).
pub fn fit(data: ArrayView2<'_, f64>, params: Params) -> Fit {
    let k = params.k.max(1);
    let d = distinct(data);
    let n = d.rows.nrows();
    let norms: Vec<f64> = (0..n).map(|i| d.rows.dot_rows(i, i)).collect();
    // scikit-learn's tolerance: relative to the mean variance of the features.
    let total: f64 = d.weights.iter().sum();
    let mut mean = Array1::<f64>::zeros(d.rows.ncols());
    for (i, &w) in d.weights.iter().enumerate() {
        d.rows.add_to(i, w, mean.view_mut());
    }
    mean /= total;
    let mean_norm = mean.dot(&mean);
    let var: f64 = (0..n).map(|i| d.weights[i] * d.rows.dist2(i, mean.view(), mean_norm)).sum::<f64>()
        / total
        / d.rows.ncols().max(1) as f64;
    let tol = params.tolerance * var;
    let runs: Vec<(Vec<usize>, Array2<f64>, f64)> = (0..params.restarts.max(1))
        .into_par_iter()
        .map(|r| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(
                params.seed ^ (r as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            let centroids = initial(&d, &norms, k.min(n), params.init, &mut rng);
            lloyd(&d, &norms, centroids, tol, params.max_iterations)
        })
        .collect();
    let best = runs
        .into_iter()
        .enumerate()
        .min_by(|a, b| a.1.2.total_cmp(&b.1.2).then(a.0.cmp(&b.0)))
        .map(|(_, run)| run)
        .expect("at least one restart");
    let (labels, mut centroids, _) = best;
    // Fewer distinct rows than k: the extra clusters stay empty, at the first centroid.
    if centroids.nrows() < k {
        let extra =
            Array2::from_shape_fn((k - centroids.nrows(), centroids.ncols()), |(_, j)| centroids[[0, j]]);
        centroids.append(Axis(0), extra.view()).expect("same width");
    }
    let labels: Vec<usize> = d.of_row.iter().map(|&u| labels[u]).collect();
    let sse = crate::cluster::sse(data, &labels, &centroids);
    Fit { labels, centroids, sse }
}

/// The first centroids, `k <= rows`.
fn initial(d: &Distinct, norms: &[f64], k: usize, init: Init, rng: &mut impl RngCore) -> Array2<f64> {
    let n = d.rows.nrows();
    // A game drawn with probability proportional to `score[i] * weight[i]`.
    let draw = |score: &dyn Fn(usize) -> f64, rng: &mut dyn RngCore| -> usize {
        let sum: f64 = (0..n).map(|i| score(i) * d.weights[i]).sum();
        let mut u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * sum;
        for i in 0..n {
            u -= score(i) * d.weights[i];
            if u < 0.0 {
                return i;
            }
        }
        (0..n).rev().find(|&i| score(i) > 0.0).unwrap_or(n - 1)
    };
    let mut chosen: Vec<usize> = Vec::with_capacity(k);
    match init {
        Init::Random => {
            // k different games, each drawn uniformly among the games not drawn yet (a distinct
            // row is drawn with its count as weight).
            let mut left = vec![true; n];
            for _ in 0..k {
                let i = draw(&|i| if left[i] { 1.0 } else { 0.0 }, rng);
                left[i] = false;
                chosen.push(i);
            }
        }
        Init::KmeansPlusPlus => {
            let first = draw(&|_| 1.0, rng);
            chosen.push(first);
            let mut nearest: Vec<f64> = (0..n).map(|i| dist2_by_norms(&d.rows, norms, i, first)).collect();
            while chosen.len() < k {
                let next = if nearest.iter().any(|&v| v > 0.0) {
                    draw(&|i| nearest[i], rng)
                } else {
                    (0..n).find(|i| !chosen.contains(i)).expect("k <= rows")
                };
                chosen.push(next);
                for i in 0..n {
                    nearest[i] = nearest[i].min(dist2_by_norms(&d.rows, norms, i, next));
                }
            }
        }
    }
    d.rows.select(&chosen)
}

/// `|x_i - x_j|^2` from the rows' squared norms and one product.
fn dist2_by_norms(rows: &Rows, norms: &[f64], i: usize, j: usize) -> f64 {
    (norms[i] + norms[j] - 2.0 * rows.dot_rows(i, j)).max(0.0)
}

/// Lloyd's steps from `centroids`, accelerated by Hamerly's bounds (2010): every row keeps an
/// upper bound on the distance to its centroid and a lower bound on the distance to any other;
/// when the bounds, moved by how far the centroids moved, still separate them, the row keeps its
/// centroid without a distance computed. The assignments are Lloyd's own; only the work differs.
/// The centroid sums are updated by the rows that change cluster. Returns the label of every
/// distinct row, the centroids and the SSE.
fn lloyd(
    d: &Distinct,
    norms: &[f64],
    mut centroids: Array2<f64>,
    tol: f64,
    max_iterations: usize,
) -> (Vec<usize>, Array2<f64>, f64) {
    let (n, dims) = (d.rows.nrows(), d.rows.ncols());
    // The centroids transposed, `[dims, k]`, for the products of sparse rows.
    let transposed = |c: &Array2<f64>| match d.rows {
        Rows::Sparse(_) => c.t().as_standard_layout().into_owned(),
        Rows::Dense(_) => Array2::zeros((0, 0)),
    };
    let k = centroids.nrows();
    let mut labels = vec![0usize; n];
    let mut upper = vec![0.0f64; n];
    let mut lower = vec![0.0f64; n];
    // Every distance of every row, by block products: [block, dims] x [dims, k].
    {
        let c_norms: Vec<f64> = centroids.outer_iter().map(|c| c.dot(&c)).collect();
        let ct = transposed(&centroids);
        labels
            .par_chunks_mut(BLOCK)
            .zip(upper.par_chunks_mut(BLOCK))
            .zip(lower.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, ((lab, up), low))| {
                let lo = b * BLOCK;
                let products = d.rows.products(lo, lo + lab.len(), &centroids, &ct);
                for (r, prod) in products.outer_iter().enumerate() {
                    let dist = |c: usize| (norms[lo + r] - 2.0 * prod[c] + c_norms[c]).max(0.0).sqrt();
                    let (best, first, second) = two_nearest(k, dist);
                    (lab[r], up[r], low[r]) = (best, first, second);
                }
            });
    }
    let (mut sums, mut counts) = (Array2::<f64>::zeros((k, dims)), vec![0.0; k]);
    for i in 0..n {
        d.rows.add_to(i, d.weights[i], sums.row_mut(labels[i]));
        counts[labels[i]] += d.weights[i];
    }
    let mut converged = false;
    for step in 0..=max_iterations.max(1) {
        // The last pass only brings the labels up to date with the final centroids.
        let last = converged || step == max_iterations.max(1);
        if !last {
            // New centroids; an empty cluster takes the row farthest from its centroid, and
            // every bound is dropped (the next pass computes every distance).
            let mut fresh = centroids.clone();
            let mut reset = false;
            for c in 0..k {
                if counts[c] > 0.0 {
                    fresh.row_mut(c).assign(&sums.row(c).mapv(|v| v / counts[c]));
                } else {
                    let far = (0..n)
                        .filter(|&i| counts[labels[i]] > d.weights[i])
                        .max_by(|&a, &b| upper[a].total_cmp(&upper[b]).then(b.cmp(&a)))
                        .expect("k <= rows");
                    let old = labels[far];
                    let row = d.rows.dense(far);
                    sums.row_mut(old).scaled_add(-d.weights[far], &row);
                    counts[old] -= d.weights[far];
                    sums.row_mut(c).assign(&row.mapv(|v| v * d.weights[far]));
                    counts[c] = d.weights[far];
                    labels[far] = c;
                    fresh.row_mut(c).assign(&row);
                    reset = true;
                }
            }
            let moved: Vec<f64> = (0..k).map(|c| dist2(fresh.row(c), centroids.row(c))).collect();
            centroids = fresh;
            converged = moved.iter().sum::<f64>() <= tol;
            let moved: Vec<f64> = moved.iter().map(|v| v.sqrt()).collect();
            // Move the bounds: the own centroid moved `moved[label]`, any other at most the
            // largest move among the others.
            let (top, top_at) = moved
                .iter()
                .enumerate()
                .fold((0.0f64, 0usize), |m, (c, &v)| if v > m.0 { (v, c) } else { m });
            let second =
                moved.iter().enumerate().filter(|&(c, _)| c != top_at).fold(0.0f64, |m, (_, &v)| m.max(v));
            for i in 0..n {
                if reset {
                    upper[i] = f64::INFINITY;
                    lower[i] = 0.0;
                } else {
                    upper[i] += moved[labels[i]];
                    lower[i] -= if labels[i] == top_at { second } else { top };
                }
            }
        }
        // Half the distance from each centroid to the nearest other: a row nearer than that to
        // its centroid cannot be nearer another.
        let c_norms: Vec<f64> = centroids.outer_iter().map(|c| c.dot(&c)).collect();
        let ct = transposed(&centroids);
        let half: Vec<f64> = (0..k)
            .map(|c| {
                (0..k)
                    .filter(|&o| o != c)
                    .map(|o| dist2(centroids.row(c), centroids.row(o)))
                    .fold(f64::INFINITY, f64::min)
                    .sqrt()
                    / 2.0
            })
            .collect();
        // Rows whose bounds no longer separate: exact distances, and their moves.
        let moves: Vec<Vec<(usize, usize, usize)>> = labels
            .par_chunks_mut(BLOCK)
            .zip(upper.par_chunks_mut(BLOCK))
            .zip(lower.par_chunks_mut(BLOCK))
            .enumerate()
            .map(|(b, ((lab, up), low))| {
                let lo = b * BLOCK;
                let mut moves = Vec::new();
                for r in 0..lab.len() {
                    let i = lo + r;
                    let bound = half[lab[r]].max(low[r]);
                    if up[r] <= bound {
                        continue;
                    }
                    let own = lab[r];
                    up[r] =
                        (norms[i] - 2.0 * d.rows.dot(i, centroids.row(own)) + c_norms[own]).max(0.0).sqrt();
                    if up[r] <= bound {
                        continue;
                    }
                    let prod = d.rows.products_of(i, &centroids, &ct);
                    let dist = |c: usize| (norms[i] - 2.0 * prod[c] + c_norms[c]).max(0.0).sqrt();
                    let (best, first, second) = two_nearest(k, dist);
                    if best != own {
                        moves.push((i, own, best));
                        lab[r] = best;
                    }
                    (up[r], low[r]) = (first, second);
                }
                moves
            })
            .collect();
        let mut changed = false;
        for (i, from, to) in moves.into_iter().flatten() {
            let w = d.weights[i];
            d.rows.add_to(i, -w, sums.row_mut(from));
            d.rows.add_to(i, w, sums.row_mut(to));
            counts[from] -= w;
            counts[to] += w;
            changed = true;
        }
        if last {
            break;
        }
        // No row changed cluster: the next centroids are these, and Lloyd has converged.
        if !changed && !converged {
            converged = true;
        }
    }
    let c_norms: Vec<f64> = centroids.outer_iter().map(|c| c.dot(&c)).collect();
    let sse: f64 = (0..n)
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| d.weights[i] * d.rows.dist2(i, centroids.row(labels[i]), c_norms[labels[i]]))
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    (labels, centroids, sse)
}

/// The nearest of `k` centroids by `dist`, its distance and the second smallest distance
/// (infinite for one centroid). Ties go to the lower index.
fn two_nearest(k: usize, dist: impl Fn(usize) -> f64) -> (usize, f64, f64) {
    let (mut best, mut first, mut second) = (0, f64::INFINITY, f64::INFINITY);
    for c in 0..k {
        let v = dist(c);
        if v < first {
            (best, second, first) = (c, first, v);
        } else if v < second {
            second = v;
        }
    }
    (best, first, second)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lloyd's algorithm in plain loops, for comparison.
    fn plain_lloyd(x: &Array2<f64>, mut c: Array2<f64>, tol: f64, max: usize) -> (Vec<usize>, Array2<f64>) {
        let (n, k) = (x.nrows(), c.nrows());
        let nearest = |c: &Array2<f64>, i: usize| {
            (0..k)
                .map(|j| (dist2(x.row(i), c.row(j)), j))
                .fold((f64::INFINITY, 0), |m, v| if v.0 < m.0 { v } else { m })
                .1
        };
        for _ in 0..max {
            let labels: Vec<usize> = (0..n).map(|i| nearest(&c, i)).collect();
            let mut fresh = Array2::<f64>::zeros(c.dim());
            let mut counts = vec![0.0; k];
            for i in 0..n {
                fresh.row_mut(labels[i]).scaled_add(1.0, &x.row(i));
                counts[labels[i]] += 1.0;
            }
            for j in 0..k {
                let mean = fresh.row(j).mapv(|v| v / counts[j]);
                fresh.row_mut(j).assign(&mean);
            }
            let shift: f64 = (&fresh - &c).iter().map(|v| v * v).sum();
            c = fresh;
            if shift <= tol {
                break;
            }
        }
        ((0..n).map(|i| nearest(&c, i)).collect(), c)
    }

    /// Overlapping clouds, where many points change cluster over the steps.
    fn clouds(n: usize, seed: u64) -> Array2<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut u = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        Array2::from_shape_fn((n, 6), |(i, _)| (i % 3) as f64 + 2.0 * u())
    }

    /// Mostly zeros: each row has about 5% nonzero entries, uniform in 0..3, in clusters by
    /// the columns they use, so that many rows change cluster.
    fn sparse(n: usize, seed: u64) -> Array2<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut u = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        Array2::from_shape_fn((n, 200), |(i, j)| {
            let near = (j / 50 == i % 4) as u8 as f64;
            if u() < 0.02 + 0.1 * near { 3.0 * u() } else { 0.0 }
        })
    }

    /// The distinct rows with every entry, and their squared norms.
    fn dense_of(d: &Distinct) -> (Array2<f64>, Vec<f64>) {
        let rows = d.rows.select(&(0..d.rows.nrows()).collect::<Vec<_>>());
        let norms = rows.outer_iter().map(|r| r.dot(&r)).collect();
        (rows, norms)
    }

    #[test]
    fn hamerly_steps_give_lloyds_assignments_on_dense_and_sparse_rows() {
        for (seed, k, x) in [
            (1u64, 2usize, clouds(400, 1)),
            (2, 5, clouds(400, 2)),
            (3, 9, clouds(400, 3)),
            (4, 3, sparse(500, 4)),
            (5, 8, sparse(500, 5)),
        ] {
            let d = distinct(x.view());
            assert_eq!(matches!(d.rows, Rows::Sparse(_)), seed >= 4, "the sparse rows are kept sparse");
            let (rows, norms) = dense_of(&d);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let start = initial(&d, &norms, k, Init::Random, &mut rng);
            let (labels, centroids, sse) = lloyd(&d, &norms, start.clone(), 0.0, 300);
            let (want, want_c) = plain_lloyd(&rows, start, 0.0, 300);
            assert_eq!(labels, want, "k = {k}");
            assert!((&centroids - &want_c).iter().all(|v| v.abs() < 1e-9));
            let exact: f64 = (0..rows.nrows()).map(|i| dist2(rows.row(i), want_c.row(want[i]))).sum();
            assert!((sse - exact).abs() < 1e-9 * exact.max(1.0));
        }
    }

    #[test]
    fn duplicates_count_as_weights_and_threads_do_not_matter() {
        let base = clouds(300, 7);
        let x = ndarray::concatenate(Axis(0), &[base.view(), base.slice(s![..100, ..])]).unwrap();
        let params = Params {
            k: 4,
            init: Init::KmeansPlusPlus,
            restarts: 3,
            tolerance: 1e-4,
            max_iterations: 300,
            seed: 5,
        };
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let rare = sparse(300, 8);
        let y = ndarray::concatenate(Axis(0), &[rare.view(), rare.slice(s![..100, ..])]).unwrap();
        for x in [x, y] {
            let a = fit(x.view(), params);
            for i in 0..100 {
                assert_eq!(a.labels[300 + i], a.labels[i]);
            }
            let b = one.install(|| fit(x.view(), params));
            assert_eq!((a.labels, a.sse.to_bits()), (b.labels, b.sse.to_bits()));
            assert_eq!(a.centroids, b.centroids);
        }
    }

    #[test]
    fn an_empty_cluster_takes_the_farthest_game() {
        // Two centroids start on the same point: one cluster is empty after the first step.
        let x = clouds(60, 3);
        let d = distinct(x.view());
        let (rows, norms) = dense_of(&d);
        let start = ndarray::stack(Axis(0), &[rows.row(0), rows.row(0), rows.row(1)]).unwrap();
        let (labels, _, _) = lloyd(&d, &norms, start, 0.0, 300);
        for c in 0..3 {
            assert!(labels.contains(&c), "cluster {c} is empty: {labels:?}");
        }
    }
}
