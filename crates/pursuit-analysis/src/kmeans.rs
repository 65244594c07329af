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

use crate::cluster::dist2;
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
    d.rows.select(Axis(0), &chosen)
}

/// `|x_i - x_j|^2` from the rows' squared norms and one product.
fn dist2_by_norms(rows: &Array2<f64>, norms: &[f64], i: usize, j: usize) -> f64 {
    (norms[i] + norms[j] - 2.0 * rows.row(i).dot(&rows.row(j))).max(0.0)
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
    let (n, dims) = d.rows.dim();
    let k = centroids.nrows();
    let mut labels = vec![0usize; n];
    let mut upper = vec![0.0f64; n];
    let mut lower = vec![0.0f64; n];
    // Every distance of every row, by block products: [block, dims] x [dims, k].
    {
        let c_norms: Vec<f64> = centroids.outer_iter().map(|c| c.dot(&c)).collect();
        let ct = centroids.t();
        labels
            .par_chunks_mut(BLOCK)
            .zip(upper.par_chunks_mut(BLOCK))
            .zip(lower.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, ((lab, up), low))| {
                let lo = b * BLOCK;
                let products = d.rows.slice(s![lo..lo + lab.len(), ..]).dot(&ct);
                for (r, prod) in products.outer_iter().enumerate() {
                    let dist = |c: usize| (norms[lo + r] - 2.0 * prod[c] + c_norms[c]).max(0.0).sqrt();
                    let (best, first, second) = two_nearest(k, dist);
                    (lab[r], up[r], low[r]) = (best, first, second);
                }
            });
    }
    let (mut sums, mut counts) = (Array2::<f64>::zeros((k, dims)), vec![0.0; k]);
    for i in 0..n {
        sums.row_mut(labels[i]).scaled_add(d.weights[i], &d.rows.row(i));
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
                    sums.row_mut(old).scaled_add(-d.weights[far], &d.rows.row(far));
                    counts[old] -= d.weights[far];
                    sums.row_mut(c).assign(&d.rows.row(far).mapv(|v| v * d.weights[far]));
                    counts[c] = d.weights[far];
                    labels[far] = c;
                    fresh.row_mut(c).assign(&d.rows.row(far));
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
                    let row = d.rows.row(i);
                    let own = lab[r];
                    up[r] = (norms[i] - 2.0 * row.dot(&centroids.row(own)) + c_norms[own]).max(0.0).sqrt();
                    if up[r] <= bound {
                        continue;
                    }
                    let prod = centroids.dot(&row);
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
            let (w, row) = (d.weights[i], d.rows.row(i));
            sums.row_mut(from).scaled_add(-w, &row);
            sums.row_mut(to).scaled_add(w, &row);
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
    let sse: f64 = (0..n)
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| d.weights[i] * dist2(d.rows.row(i), centroids.row(labels[i])))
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

    #[test]
    fn hamerly_steps_give_lloyds_assignments() {
        for (seed, k) in [(1u64, 2usize), (2, 5), (3, 9)] {
            let x = clouds(400, seed);
            let d = distinct(x.view());
            let norms: Vec<f64> = d.rows.outer_iter().map(|r| r.dot(&r)).collect();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let start = initial(&d, &norms, k, Init::Random, &mut rng);
            let (labels, centroids, sse) = lloyd(&d, &norms, start.clone(), 0.0, 300);
            let (want, want_c) = plain_lloyd(&d.rows, start, 0.0, 300);
            assert_eq!(labels, want, "k = {k}");
            assert!((&centroids - &want_c).iter().all(|v| v.abs() < 1e-9));
            let exact: f64 = (0..d.rows.nrows()).map(|i| dist2(d.rows.row(i), want_c.row(want[i]))).sum();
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
        let a = fit(x.view(), params);
        for i in 0..100 {
            assert_eq!(a.labels[300 + i], a.labels[i]);
        }
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let b = one.install(|| fit(x.view(), params));
        assert_eq!((a.labels, a.sse.to_bits()), (b.labels, b.sse.to_bits()));
        assert_eq!(a.centroids, b.centroids);
    }

    #[test]
    fn an_empty_cluster_takes_the_farthest_game() {
        // Two centroids start on the same point: one cluster is empty after the first step.
        let x = clouds(60, 3);
        let d = distinct(x.view());
        let norms: Vec<f64> = d.rows.outer_iter().map(|r| r.dot(&r)).collect();
        let start = ndarray::stack(Axis(0), &[d.rows.row(0), d.rows.row(0), d.rows.row(1)]).unwrap();
        let (labels, _, _) = lloyd(&d, &norms, start, 0.0, 300);
        for c in 0..3 {
            assert!(labels.contains(&c), "cluster {c} is empty: {labels:?}");
        }
    }
}
