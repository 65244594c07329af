//! t-SNE (van der Maaten and Hinton 2008) to two dimensions, with the Barnes-Hut repulsion
//! (van der Maaten 2014) below [`FFT_MIN_POINTS`] points and the FFT-interpolated one
//! (Linderman et al. 2019, FIt-SNE; openTSNE's grid) from there, and openTSNE's schedule.
//!
//! Written here rather than taken from linfa-tsne: its `bhtsne` backend recursed without end
//! building its Barnes-Hut tree on the features of ordinary games (a stack overflow aborts the
//! process), and its exact fallback costs `O(n^2)` time and memory per iteration (60 s for 2000
//! games). This one:
//! - finds each game's `3 x perplexity` nearest neighbours ([`crate::neighbours`]: exact up to
//!   20,000 distinct games, from random-projection trees above, as openTSNE), and calibrates their
//!   affinities to the perplexity by bisection, as every t-SNE does;
//! - builds its quadtree iteratively into one array, never deeper than [`MAX_DEPTH`] levels:
//!   points that still share a cell there stay together in one leaf, whose pairs are summed
//!   exactly. Coincident points, the case that broke `bhtsne`, cost nothing special
//!   (`barnes_hut.rs`); from [`FFT_MIN_POINTS`] points the repulsion is interpolated on a grid
//!   and convolved by FFT instead (`fft.rs`), with no tree at all;
//! - starts from the first two principal components, scaled to a standard deviation of 1e-4,
//!   and runs openTSNE's schedule: 250 iterations with exaggeration 12, then 500 without,
//!   momentum 0.8, learning rate `n / exaggeration`, delta-bar-delta gains, steps of at most
//!   [`MAX_STEP`];
//! - is deterministic: every point's forces are computed on their own (in parallel), grids are
//!   filled by fixed chunks of points added in order, and sums over points are taken in order,
//!   so the embedding does not depend on the number of threads.

mod barnes_hut;
mod fft;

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

pub use barnes_hut::MAX_DEPTH;
pub use fft::{MAX_BOXES, MAX_GRID_BYTES};

/// The longest step of one point in one iteration (openTSNE's `max_step_norm`).
pub const MAX_STEP: f64 = 5.0;

/// -1, 0 or 1, as numpy's `sign`.
fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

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
    let mut work = fft::Workspace::default();
    for it in 0..total {
        let exaggeration = if it < params.early_iterations { params.exaggeration } else { 1.0 };
        let rate = (n as f64 / exaggeration).max(1.0);
        let (grad, sum_q) = gradient(&p, &y, exaggeration, params.theta, &mut work);
        z = sum_q;
        // openTSNE's step: delta-bar-delta gains (up 0.2 when the gradient's sign differs from
        // the last step's, else times 0.8 plus 0.01), momentum 0.8, and no point moved more
        // than MAX_STEP at once.
        for i in 0..n {
            for k in 0..2 {
                let g = grad[i][k];
                gains[i][k] =
                    if sign(g) != sign(update[i][k]) { gains[i][k] + 0.2 } else { gains[i][k] * 0.8 + 0.01 };
                update[i][k] = 0.8 * update[i][k] - rate * gains[i][k] * g;
            }
            let norm = (update[i][0] * update[i][0] + update[i][1] * update[i][1]).sqrt();
            if norm > MAX_STEP {
                update[i][0] *= MAX_STEP / norm;
                update[i][1] *= MAX_STEP / norm;
            }
            y[i][0] += update[i][0];
            y[i][1] += update[i][1];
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
        crate::cluster::largest_positive(v.view_mut());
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

/// The gradient of `KL(P || Q)` (without the constant factor 4, as openTSNE, whose learning
/// rate assumes it) and the normalisation `Z = sum_{i != j} q_ij`: the attraction over the
/// affinities, the repulsion by Barnes-Hut below [`FFT_MIN_POINTS`] points and by FFT
/// interpolation from there (openTSNE's `auto`).
fn gradient(
    p: &Affinities,
    y: &[[f64; 2]],
    exaggeration: f64,
    theta: f64,
    work: &mut fft::Workspace,
) -> (Vec<[f64; 2]>, f64) {
    let (repel, z) =
        if y.len() < FFT_MIN_POINTS { barnes_hut::repulsion(y, theta) } else { fft::repulsion(y, work) };
    let z = z.max(f64::MIN_POSITIVE);
    let grad = (0..y.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            let yi = y[i];
            let mut attract = [0.0, 0.0];
            for e in p.start[i]..p.start[i + 1] {
                let yj = y[p.column[e] as usize];
                let dx = [yi[0] - yj[0], yi[1] - yj[1]];
                let w = p.value[e] / (1.0 + dx[0] * dx[0] + dx[1] * dx[1]);
                attract[0] += w * dx[0];
                attract[1] += w * dx[1];
            }
            [exaggeration * attract[0] - repel[i][0] / z, exaggeration * attract[1] - repel[i][1] / z]
        })
        .collect();
    (grad, z)
}

/// From this many points the repulsion is computed by FFT interpolation. openTSNE switches at
/// 10,000; here Barnes-Hut is kept further, because on openTSNE's grid the interpolation is the
/// less accurate of the two (`bench/tsne_quality.py`, greedy games): on 10,000 of them the FFT
/// took t-SNE from 20.4 s to 13.9 s but its KL from 0.734 to 0.827, and on 12,000 from 0.740
/// to 0.831. openTSNE on the same 12,000 games reached 0.709 by Barnes-Hut and 0.770 by FFT
/// (its default) from its Annoy neighbours, and 0.744 by Barnes-Hut from the exact neighbours
/// this one uses.
/// At 100,000 points Barnes-Hut is out of reach, and the FFT's KL is below openTSNE's (1.124
/// against 1.126).
pub const FFT_MIN_POINTS: usize = 50_000;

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
