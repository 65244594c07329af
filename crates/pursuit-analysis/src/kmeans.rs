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
//! The stopping rule is scikit-learn's: the centroids moved by less than `tolerance` times the
//! mean variance of the features (summed squared shift), or `max_iterations` steps. An empty
//! cluster takes the point farthest from its centroid, as scikit-learn relocates it.
//!
//! Deterministic: rows are processed in fixed blocks whose partial sums are added in block
//! order, so the result does not depend on the number of threads.

use ndarray::{Array2, ArrayView2, Axis, s};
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

/// The distinct rows of `data` and how often each occurs, and the distinct row of every row.
struct Distinct {
    rows: Array2<f64>,
    weights: Vec<f64>,
    of_row: Vec<usize>,
}

fn distinct(data: ArrayView2<'_, f64>) -> Distinct {
    let mut index: std::collections::HashMap<Vec<u64>, usize> = std::collections::HashMap::new();
    let mut first = Vec::new();
    let mut weights: Vec<f64> = Vec::new();
    let of_row = data
        .outer_iter()
        .enumerate()
        .map(|(i, row)| {
            let key: Vec<u64> = row.iter().map(|v| (v + 0.0).to_bits()).collect();
            let slot = *index.entry(key).or_insert_with(|| {
                first.push(i);
                weights.push(0.0);
                first.len() - 1
            });
            weights[slot] += 1.0;
            slot
        })
        .collect();
    Distinct { rows: data.select(Axis(0), &first), weights, of_row }
}

/// K-means on the rows of `data` (at least `k` of them, `k >= 1`).
pub fn fit(data: ArrayView2<'_, f64>, params: Params) -> Fit {
    let k = params.k.max(1);
    let d = distinct(data);
    let n = d.rows.nrows();
    let norms: Vec<f64> = d.rows.outer_iter().map(|r| r.dot(&r)).collect();
    // scikit-learn's tolerance: relative to the mean variance of the features.
    let total: f64 = d.weights.iter().sum();
    let mean = d.rows.t().dot(&ndarray::ArrayView1::from(&d.weights)) / total;
    let var: f64 = d
        .rows
        .outer_iter()
        .zip(&d.weights)
        .map(|(r, w)| w * r.iter().zip(&mean).map(|(x, m)| (x - m) * (x - m)).sum::<f64>())
        .sum::<f64>()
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
    let sse = data
        .outer_iter()
        .zip(&labels)
        .map(|(row, &c)| row.iter().zip(centroids.row(c)).map(|(x, y)| (x - y) * (x - y)).sum::<f64>())
        .sum();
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
            let mut nearest: Vec<f64> = (0..n).map(|i| dist2(&d.rows, norms, i, first)).collect();
            while chosen.len() < k {
                let next = if nearest.iter().any(|&v| v > 0.0) {
                    draw(&|i| nearest[i], rng)
                } else {
                    (0..n).find(|i| !chosen.contains(i)).expect("k <= rows")
                };
                chosen.push(next);
                for i in 0..n {
                    nearest[i] = nearest[i].min(dist2(&d.rows, norms, i, next));
                }
            }
        }
    }
    d.rows.select(Axis(0), &chosen)
}

fn dist2(rows: &Array2<f64>, norms: &[f64], i: usize, j: usize) -> f64 {
    (norms[i] + norms[j] - 2.0 * rows.row(i).dot(&rows.row(j))).max(0.0)
}

/// Lloyd's steps from `centroids`: the label of every distinct row, the centroids, the SSE.
fn lloyd(
    d: &Distinct,
    norms: &[f64],
    mut centroids: Array2<f64>,
    tol: f64,
    max_iterations: usize,
) -> (Vec<usize>, Array2<f64>, f64) {
    let (n, dims) = d.rows.dim();
    let k = centroids.nrows();
    let mut labels = vec![0usize; n];
    let mut nearest = vec![0.0f64; n];
    for _ in 0..max_iterations.max(1) {
        // Assign, block by block: [block, dims] x [dims, k].
        let c_norms: Vec<f64> = centroids.outer_iter().map(|c| c.dot(&c)).collect();
        let ct = centroids.t();
        let parts: Vec<(Array2<f64>, Vec<f64>)> = labels
            .par_chunks_mut(BLOCK)
            .zip(nearest.par_chunks_mut(BLOCK))
            .enumerate()
            .map(|(b, (lab, near))| {
                let lo = b * BLOCK;
                let rows = d.rows.slice(s![lo..lo + lab.len(), ..]);
                let products = rows.dot(&ct); // [block, k]
                let mut sums = Array2::<f64>::zeros((k, dims));
                let mut counts = vec![0.0; k];
                for (r, prod) in products.outer_iter().enumerate() {
                    let (mut best, mut best_d) = (0, f64::INFINITY);
                    for c in 0..k {
                        let dist = norms[lo + r] - 2.0 * prod[c] + c_norms[c];
                        if dist < best_d {
                            (best, best_d) = (c, dist);
                        }
                    }
                    lab[r] = best;
                    near[r] = best_d.max(0.0);
                    let w = d.weights[lo + r];
                    sums.row_mut(best).scaled_add(w, &rows.row(r));
                    counts[best] += w;
                }
                (sums, counts)
            })
            .collect();
        let mut sums = Array2::<f64>::zeros((k, dims));
        let mut counts = vec![0.0; k];
        for (s, c) in parts {
            sums += &s;
            for (a, b) in counts.iter_mut().zip(c) {
                *a += b;
            }
        }
        // New centroids; an empty cluster takes the row farthest from its centroid.
        let mut taken = vec![false; n];
        for c in 0..k {
            if counts[c] > 0.0 {
                let row = sums.row(c).mapv(|v| v / counts[c]);
                sums.row_mut(c).assign(&row);
            } else {
                let far = (0..n)
                    .filter(|&i| !taken[i])
                    .max_by(|&a, &b| nearest[a].total_cmp(&nearest[b]).then(b.cmp(&a)))
                    .expect("k <= rows");
                taken[far] = true;
                nearest[far] = 0.0;
                sums.row_mut(c).assign(&d.rows.row(far));
            }
        }
        let shift: f64 = (&sums - &centroids).iter().map(|v| v * v).sum();
        centroids = sums;
        if shift <= tol {
            break;
        }
    }
    // Final labels and SSE against the final centroids (exact differences, not the expansion).
    let sse_parts: Vec<f64> = labels
        .par_chunks_mut(BLOCK)
        .enumerate()
        .map(|(b, lab)| {
            let lo = b * BLOCK;
            let mut sse = 0.0;
            for (r, l) in lab.iter_mut().enumerate() {
                let row = d.rows.row(lo + r);
                let (mut best, mut best_d) = (0, f64::INFINITY);
                for c in 0..k {
                    let dist: f64 = row.iter().zip(centroids.row(c)).map(|(x, y)| (x - y) * (x - y)).sum();
                    if dist < best_d {
                        (best, best_d) = (c, dist);
                    }
                }
                *l = best;
                sse += d.weights[lo + r] * best_d;
            }
            sse
        })
        .collect();
    (labels, centroids, sse_parts.iter().sum())
}
