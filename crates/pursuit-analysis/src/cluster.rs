//! Clustering games into strategies (the paper's section "Identification of cooperative
//! behaviors"): K-means with the paper's random initial centroids or k-means++, the elbow curve
//! with its knee found by Kneedle, outlier removal, t-SNE for the scatter, a Gaussian mixture on
//! PCA-reduced features for comparison, and the usual quality scores.
//!
//! K-means ([`crate::kmeans`]) and t-SNE ([`crate::tsne`]) are written here, each file saying
//! why; the Gaussian mixture and PCA come from linfa. Davies-Bouldin, Calinski-Harabasz and the
//! adjusted Rand index are a few lines each and not in linfa, so they are written here (and
//! tested on known cases); so is the silhouette, which linfa has but computes pair by pair (see
//! [`silhouette`]; tested against linfa's).

use linfa::DatasetBase;
use linfa::prelude::*;
use linfa_clustering::GaussianMixtureModel;
use ndarray::{Array1, Array2, ArrayView1, ArrayView2, Axis};
use rand_xoshiro::Xoshiro256Plus;
use rand_xoshiro::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use crate::kmeans::Init;

/// A clustering step that failed.
#[derive(Debug, Error)]
pub enum ClusterError {
    /// Too few games for the requested method.
    #[error("{0}")]
    TooFew(String),
    /// A method's result is not finite (a diverged optimisation).
    #[error("{0}: the result is not finite")]
    NotFinite(&'static str),
    /// A linfa algorithm failed.
    #[error("{method}: {message}")]
    Linfa {
        /// Which method.
        method: &'static str,
        /// Its message.
        message: String,
    },
}

fn linfa_err(method: &'static str) -> impl Fn(String) -> ClusterError {
    move |message| ClusterError::Linfa { method, message }
}

/// A K-means fit.
#[derive(Clone, Debug)]
pub struct KMeansFit {
    /// Cluster of each game.
    pub labels: Vec<usize>,
    /// `[k, dims]` centroids.
    pub centroids: Array2<f64>,
    /// Sum of squared distances to the nearest centroid (inertia).
    pub sse: f64,
}

/// K-means with `k` clusters, the best of `restarts` seeded runs ([`crate::kmeans`]), with
/// scikit-learn's defaults: relative tolerance 1e-4, at most 300 steps.
pub fn kmeans(
    data: &Array2<f64>,
    k: usize,
    init: Init,
    restarts: usize,
    seed: u64,
) -> Result<KMeansFit, ClusterError> {
    if data.nrows() < k {
        return Err(ClusterError::TooFew(format!(
            "K-means with K = {k} needs at least {k} games, got {}",
            data.nrows()
        )));
    }
    let params = crate::kmeans::Params { k, init, restarts, tolerance: 1e-4, max_iterations: 300, seed };
    let fit = crate::kmeans::fit(data.view(), params);
    Ok(KMeansFit { labels: fit.labels, centroids: fit.centroids, sse: fit.sse })
}

/// Squared Euclidean distance.
pub(crate) fn dist2(a: ArrayView1<f64>, b: ArrayView1<f64>) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Sum of squared distances of each row to its cluster's centroid.
pub fn sse(data: ArrayView2<'_, f64>, labels: &[usize], centroids: &Array2<f64>) -> f64 {
    data.outer_iter().zip(labels).map(|(row, &c)| dist2(row, centroids.row(c))).sum()
}

/// The elbow curve: SSE of the best K-means fit for each `k` in `ks`.
pub fn elbow(
    data: &Array2<f64>,
    ks: &[usize],
    init: Init,
    restarts: usize,
    seed: u64,
) -> Result<Vec<f64>, ClusterError> {
    use rayon::prelude::*;
    ks.par_iter()
        .map(|&k| kmeans(data, k, init, restarts, seed.wrapping_add(k as u64)).map(|f| f.sse))
        .collect()
}

/// Kneedle (Satopaa et al. 2011) for a decreasing convex curve: normalise both axes to `[0, 1]`
/// and take the point farthest below the chord from the first to the last point. Returns its
/// index, or `None` if the curve is flat or has fewer than three points.
pub fn kneedle(xs: &[f64], ys: &[f64]) -> Option<usize> {
    if xs.len() < 3 || xs.len() != ys.len() {
        return None;
    }
    let (x0, x1) = (xs[0], xs[xs.len() - 1]);
    let (ymin, ymax) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| (a.min(y), b.max(y)));
    if (x1 - x0).abs() < 1e-12 || (ymax - ymin).abs() < 1e-12 {
        return None;
    }
    let diff = |i: usize| {
        let xn = (xs[i] - x0) / (x1 - x0);
        let yn = (ys[i] - ymin) / (ymax - ymin);
        (1.0 - xn) - yn
    };
    let best = (0..xs.len()).max_by(|&a, &b| diff(a).total_cmp(&diff(b)))?;
    (diff(best) > 1e-9).then_some(best)
}

/// Outliers: games farther from their centroid than the mean plus two standard deviations of
/// their cluster's distances.
pub fn outliers(data: &Array2<f64>, labels: &[usize], centroids: &Array2<f64>, std_devs: f64) -> Vec<bool> {
    let k = centroids.nrows();
    let d: Vec<f64> =
        data.outer_iter().zip(labels).map(|(r, &c)| dist2(r, centroids.row(c)).sqrt()).collect();
    let mut out = vec![false; d.len()];
    for c in 0..k {
        let members: Vec<usize> = (0..d.len()).filter(|&i| labels[i] == c).collect();
        if members.len() < 2 {
            continue;
        }
        let mean = members.iter().map(|&i| d[i]).sum::<f64>() / members.len() as f64;
        let var = members.iter().map(|&i| (d[i] - mean).powi(2)).sum::<f64>() / members.len() as f64;
        let limit = mean + std_devs * var.sqrt();
        for &i in &members {
            out[i] = d[i] > limit + 1e-12;
        }
    }
    out
}

/// PCA to `dims` dimensions (at most the data's rank): the centred rows projected on the
/// leading eigenvectors of their covariance.
///
/// The eigenvectors come from the `[d, d]` covariance (one product over the rows, then
/// `linfa-linalg`'s symmetric eigendecomposition) rather than from linfa-reduction's `Pca`,
/// whose iterative truncated SVD (LOBPCG) made this a third of the analysis's mixture stage
/// (measured on 100,000 greedy-against-random games: 8.7 s of the analysis's 75 s of CPU time).
/// The decomposition is exact, so the projection is the same up to the rounding and the sign
/// of each component, which is fixed here: its largest coordinate is positive.
pub fn pca(data: &Array2<f64>, dims: usize) -> Result<Array2<f64>, ClusterError> {
    use linfa_linalg::eigh::EighInto;
    let (n, d) = data.dim();
    if n == 0 || d == 0 {
        return Err(ClusterError::TooFew("PCA needs at least one game and one feature".into()));
    }
    let dims = dims.min(d).min(n.saturating_sub(1)).max(1);
    let mean = data.mean_axis(Axis(0)).expect("rows");
    let centred = data - &mean;
    let cov = centred.t().dot(&centred); // [d, d]
    let (values, vectors) = cov.eigh_into().map_err(|e| e.to_string()).map_err(linfa_err("PCA"))?;
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]).then(a.cmp(&b)));
    let mut basis = Array2::<f64>::zeros((d, dims)); // [d, dims]
    for (c, &j) in order.iter().take(dims).enumerate() {
        basis.column_mut(c).assign(&vectors.column(j));
        largest_positive(basis.column_mut(c));
    }
    let projected = centred.dot(&basis); // [n, dims]
    if projected.iter().any(|v| !v.is_finite()) {
        return Err(ClusterError::NotFinite("PCA"));
    }
    Ok(projected)
}

/// Fixes the sign of a principal direction `v`: its largest coordinate (the first of equal
/// ones) positive, as the PCA here and t-SNE's start take it.
pub(crate) fn largest_positive(mut v: ndarray::ArrayViewMut1<'_, f64>) {
    let big = v.iter().copied().fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
    if big < 0.0 {
        v.mapv_inplace(|x| -x);
    }
}

/// t-SNE to two dimensions, seeded ([`crate::tsne`]: Barnes-Hut or FFT interpolation,
/// openTSNE's schedule). Every game is embedded, games with identical features too (as
/// scikit-learn and openTSNE do; merging them would weigh a feature vector played by many games
/// as one).
pub fn tsne(data: ArrayView2<'_, f64>, perplexity: f64, seed: u64) -> Result<Array2<f64>, ClusterError> {
    let n = data.nrows();
    if n < 5 {
        return Err(ClusterError::TooFew(format!("t-SNE needs at least 5 games, got {n}")));
    }
    let params = crate::tsne::Params { perplexity, seed, ..crate::tsne::Params::default() };
    let embedded = crate::tsne::embed(data, &params).points;
    if embedded.iter().any(|v| !v.is_finite()) {
        return Err(ClusterError::NotFinite("t-SNE"));
    }
    Ok(embedded)
}

/// A Gaussian mixture with `k` components (full covariances, regularised), seeded; the
/// component of each game.
pub fn gmm(data: &Array2<f64>, k: usize, restarts: usize, seed: u64) -> Result<Vec<usize>, ClusterError> {
    if data.nrows() < k {
        return Err(ClusterError::TooFew(format!("a mixture of {k} needs at least {k} games")));
    }
    // linfa's K-means initialisation of the mixture panics on data with fewer distinct points
    // than components (measured: forty copies of one game); such data has no mixture of `k`.
    let mut distinct: Vec<Vec<u64>> =
        data.outer_iter().map(|r| r.iter().map(|v| v.to_bits()).collect()).collect();
    distinct.sort_unstable();
    distinct.dedup();
    if distinct.len() < k {
        return Err(ClusterError::TooFew(format!(
            "a mixture of {k} needs at least {k} distinct games, got {}",
            distinct.len()
        )));
    }
    let rng = Xoshiro256Plus::seed_from_u64(seed);
    let dataset = DatasetBase::from(data.clone());
    // A panic inside linfa (on data it does not expect) ends the mixture, not the analysis.
    let fitted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        GaussianMixtureModel::params_with_rng(k, rng)
            .n_runs(restarts.max(1) as u64)
            .reg_covariance(1e-3)
            .tolerance(1e-4)
            .max_n_iterations(200)
            .fit(&dataset)
            .map(|model| model.predict(data))
            .map_err(|e| e.to_string())
    }))
    .unwrap_or_else(|_| Err("linfa panicked".to_owned()));
    let labels: Array1<usize> = fitted.map_err(linfa_err("Gaussian mixture"))?;
    Ok(labels.to_vec())
}

/// Clustering quality scores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    /// Mean silhouette, in `[-1, 1]`, higher is better.
    pub silhouette: f64,
    /// Davies-Bouldin index, lower is better.
    pub davies_bouldin: f64,
    /// Calinski-Harabasz index, higher is better.
    pub calinski_harabasz: f64,
}

fn centroids_of(data: &Array2<f64>, labels: &[usize], k: usize) -> (Array2<f64>, Vec<usize>) {
    let mut c = Array2::<f64>::zeros((k, data.ncols()));
    let mut counts = vec![0usize; k];
    for (row, &l) in data.outer_iter().zip(labels) {
        c.row_mut(l).scaled_add(1.0, &row);
        counts[l] += 1;
    }
    for (mut r, &n) in c.outer_iter_mut().zip(&counts) {
        if n > 0 {
            r /= n as f64;
        }
    }
    (c, counts)
}

/// The mean silhouette (Rousseeuw 1987) of a labelling into `k` clusters: per game,
/// `(b - a) / max(a, b)` with `a` its mean distance to the rest of its cluster and `b` the
/// smallest mean distance to another cluster; 0 for a game alone in its cluster (scikit-learn's
/// convention). The distances come a block of games at a time from one matrix product
/// (`|x - y|^2 = |x|^2 - 2 x.y + |y|^2`); linfa's silhouette took them one pair at a time and
/// was a quarter of the analysis's time.
///
/// Above [`SILHOUETTE_MAX_GAMES`] games it is the silhouette of an evenly spaced subset of at
/// most that many games, among themselves, as scikit-learn's `sample_size`: measuring a subset
/// against every game would cost `O(subset x n)` distances, 10^9 at 100,000 games.
pub fn silhouette(data: &Array2<f64>, labels: &[usize], k: usize) -> f64 {
    silhouette_of_at_most(data, labels, k, SILHOUETTE_MAX_GAMES)
}

fn silhouette_of_at_most(data: &Array2<f64>, labels: &[usize], k: usize, most: usize) -> f64 {
    let n = data.nrows();
    if n > most {
        let stride = n.div_ceil(most.max(1)).max(1);
        let subset: Vec<usize> = (0..n).step_by(stride).collect();
        let labels: Vec<usize> = subset.iter().map(|&i| labels[i]).collect();
        return silhouette_of_all(&data.select(Axis(0), &subset), &labels, k);
    }
    silhouette_of_all(data, labels, k)
}

fn silhouette_of_all(data: &Array2<f64>, labels: &[usize], k: usize) -> f64 {
    use rayon::prelude::*;
    const BLOCK: usize = 128;
    let n = data.nrows();
    let mut sizes = vec![0usize; k];
    for &l in labels {
        sizes[l] += 1;
    }
    // One game's silhouette from its distance to every game.
    let of = |i: usize, distance: &mut dyn FnMut(usize) -> f64| {
        let mut sums = vec![0.0; k];
        for j in (0..n).filter(|&j| j != i) {
            sums[labels[j]] += distance(j);
        }
        let own = labels[i];
        if sizes[own] < 2 {
            return 0.0;
        }
        let a = sums[own] / (sizes[own] - 1) as f64;
        let b = (0..k)
            .filter(|&c| c != own && sizes[c] > 0)
            .map(|c| sums[c] / sizes[c] as f64)
            .fold(f64::INFINITY, f64::min);
        if a.max(b) > 0.0 { (b - a) / a.max(b) } else { 0.0 }
    };
    let per_game: Vec<f64> = match crate::neighbours::Bits::of(data.view()) {
        // Zeros and ones (the sequence features): the squared distances are counts of
        // differing bits, the same integers the products give, 64 columns a word.
        Some(bits) => (0..n)
            .into_par_iter()
            .with_min_len(16)
            .map_init(
                || vec![0u32; n],
                |d, i| {
                    bits.distances(i, d);
                    of(i, &mut |j| f64::from(d[j]).sqrt())
                },
            )
            .collect(),
        None => {
            let norms: Vec<f64> = data.outer_iter().map(|r| r.dot(&r)).collect();
            let rows: Vec<usize> = (0..n).collect();
            rows.par_chunks(BLOCK)
                .flat_map_iter(|block| {
                    let products = data.select(Axis(0), block).dot(&data.t());
                    let norms = &norms;
                    let of = &of;
                    block.iter().enumerate().map(move |(r, &i)| {
                        let row = products.row(r);
                        of(i, &mut |j| (norms[i] + norms[j] - 2.0 * row[j]).max(0.0).sqrt())
                    })
                })
                .collect()
        }
    };
    per_game.iter().sum::<f64>() / n.max(1) as f64
}

/// The most games whose silhouettes are averaged ([`silhouette`]).
pub const SILHOUETTE_MAX_GAMES: usize = 10_000;

/// Silhouette, Davies-Bouldin and Calinski-Harabasz of a labelling. `NaN` where a score
/// is undefined (a single cluster).
pub fn scores(data: &Array2<f64>, labels: &[usize]) -> Scores {
    let k = labels.iter().max().map_or(0, |m| m + 1);
    let (c, counts) = centroids_of(data, labels, k);
    let used: Vec<usize> = (0..k).filter(|&i| counts[i] > 0).collect();
    if used.len() < 2 {
        return Scores { silhouette: f64::NAN, davies_bouldin: f64::NAN, calinski_harabasz: f64::NAN };
    }
    let silhouette = silhouette(data, labels, k);
    // Davies-Bouldin: mean over clusters of max_j (s_i + s_j) / d(c_i, c_j).
    let mut spread = vec![0.0; k];
    for (row, &l) in data.outer_iter().zip(labels) {
        spread[l] += dist2(row, c.row(l)).sqrt();
    }
    for i in &used {
        spread[*i] /= counts[*i] as f64;
    }
    let db = used
        .iter()
        .map(|&i| {
            used.iter()
                .filter(|&&j| j != i)
                .map(|&j| (spread[i] + spread[j]) / dist2(c.row(i), c.row(j)).sqrt().max(1e-12))
                .fold(0.0, f64::max)
        })
        .sum::<f64>()
        / used.len() as f64;
    // Calinski-Harabasz: (between / (k - 1)) / (within / (n - k)).
    let n = data.nrows();
    let mean = data.mean_axis(Axis(0)).expect("non-empty");
    let between: f64 = used.iter().map(|&i| counts[i] as f64 * dist2(c.row(i), mean.view())).sum();
    let within: f64 = data.outer_iter().zip(labels).map(|(r, &l)| dist2(r, c.row(l))).sum();
    let kk = used.len() as f64;
    let ch = if within > 0.0 && n as f64 > kk {
        (between / (kk - 1.0)) / (within / (n as f64 - kk))
    } else {
        f64::NAN
    };
    Scores { silhouette, davies_bouldin: db, calinski_harabasz: ch }
}

/// The adjusted Rand index of two labellings (1 identical up to renaming, about 0 by chance).
pub fn adjusted_rand(a: &[usize], b: &[usize]) -> f64 {
    let ka = a.iter().max().map_or(0, |m| m + 1);
    let kb = b.iter().max().map_or(0, |m| m + 1);
    let mut table = vec![vec![0u64; kb]; ka];
    for (&x, &y) in a.iter().zip(b) {
        table[x][y] += 1;
    }
    let c2 = |n: u64| (n * n.saturating_sub(1)) as f64 / 2.0;
    let index: f64 = table.iter().flatten().map(|&n| c2(n)).sum();
    let rows: f64 = table.iter().map(|r| c2(r.iter().sum())).sum();
    let cols: f64 = (0..kb).map(|j| c2(table.iter().map(|r| r[j]).sum())).sum();
    let total = c2(a.len() as u64);
    let expected = rows * cols / total.max(1.0);
    let max = (rows + cols) / 2.0;
    if (max - expected).abs() < 1e-12 { 1.0 } else { (index - expected) / (max - expected) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_xoshiro::rand_core::RngCore;

    #[test]
    fn pca_projects_as_linfa_does_up_to_each_components_sign() {
        use linfa_reduction::Pca;
        let (x, _) = blobs();
        // Sparse-looking columns too, as the one-hot sequence features are.
        let x = ndarray::concatenate![Axis(1), x, x.mapv(|v| if v > 4.0 { 1.0 } else { 0.0 })];
        let ours = pca(&x, 3).unwrap();
        let model = Pca::params(3).fit(&DatasetBase::from(x.clone())).unwrap();
        let theirs = model.predict(&x);
        assert_eq!(ours.dim(), (120, 3));
        for c in 0..3 {
            let (a, b) = (ours.column(c), theirs.column(c));
            let sign = if a.dot(&b) < 0.0 { -1.0 } else { 1.0 };
            let worst = a.iter().zip(b).map(|(p, q)| (p - sign * q).abs()).fold(0.0, f64::max);
            // linfa's truncated SVD is iterative (LOBPCG, to its tolerance); this one is exact.
            assert!(worst < 1e-4, "component {c}: off by {worst}");
        }
        // Exact: the components are uncorrelated to the rounding.
        let gram = ours.t().dot(&ours);
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            assert!(gram[[i, j]].abs() < 1e-9 * gram[[0, 0]], "components {i} and {j}: {}", gram[[i, j]]);
        }
        // Components in order of variance, and each one's sign fixed by its largest coordinate.
        let var = |c: usize| ours.column(c).mapv(|v| v * v).sum();
        assert!(var(0) >= var(1) && var(1) >= var(2), "{} {} {}", var(0), var(1), var(2));
        let flipped = pca(&x.mapv(|v| -v), 3).unwrap();
        // The covariance of -x is that of x, so the same components: the projection flips.
        let worst = (&flipped + &ours).iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst}");
        assert!(pca(&Array2::zeros((0, 3)), 2).is_err());
    }

    /// Three well-separated blobs in 5 dimensions, 40 points each.
    fn blobs() -> (Array2<f64>, Vec<usize>) {
        let mut rng = Xoshiro256Plus::seed_from_u64(3);
        let centres = [[0.0, 0.0, 0.0, 0.0, 0.0], [10.0, 0.0, 5.0, 0.0, 0.0], [0.0, 10.0, 0.0, -5.0, 3.0]];
        let mut rows = Vec::new();
        let mut truth = Vec::new();
        for (c, centre) in centres.iter().enumerate() {
            for _ in 0..40 {
                for &m in centre {
                    let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                    rows.push(m + (u - 0.5));
                }
                truth.push(c);
            }
        }
        (Array2::from_shape_vec((120, 5), rows).unwrap(), truth)
    }

    #[test]
    fn kmeans_recovers_known_blobs_with_both_inits() {
        let (x, truth) = blobs();
        for init in [Init::Random, Init::KmeansPlusPlus] {
            let fit = kmeans(&x, 3, init, 10, 1).unwrap();
            assert!((adjusted_rand(&fit.labels, &truth) - 1.0).abs() < 1e-12, "{init:?}");
        }
        let gmm_labels = gmm(&x, 3, 3, 1).unwrap();
        assert!(adjusted_rand(&gmm_labels, &truth) > 0.99);
        let s = scores(&x, &truth);
        // The same silhouette as linfa's pairwise one, here and on a poor labelling.
        for labels in [truth.clone(), (0..120).map(|i| i % 3).collect()] {
            let linfa = DatasetBase::new(x.clone(), Array1::from(labels.clone())).silhouette_score().unwrap();
            assert!((silhouette(&x, &labels, 3) - linfa).abs() < 1e-9, "{linfa}");
        }
        // Above the limit: the silhouette of an evenly spaced subset among themselves, as
        // scikit-learn's `sample_size` (here linfa's on those games).
        let subset: Vec<usize> = (0..120).step_by(3).collect();
        let sub = DatasetBase::new(
            x.select(Axis(0), &subset),
            Array1::from(subset.iter().map(|&i| truth[i]).collect::<Vec<_>>()),
        );
        let want = sub.silhouette_score().unwrap();
        assert!((silhouette_of_at_most(&x, &truth, 3, 40) - want).abs() < 1e-9);
        assert!((silhouette_of_at_most(&x, &truth, 3, 40) - silhouette(&x, &truth, 3)).abs() > 1e-12);
        // Rows of zeros and ones take the bit-count path: still linfa's silhouette.
        let bits =
            Array2::from_shape_fn((90, 70), |(i, j)| f64::from(u8::from((i * 7 + j * (i % 3 + 1)) % 5 < 2)));
        let bit_labels: Vec<usize> = (0..90).map(|i| (i % 3 + i / 45) % 3).collect();
        let linfa =
            DatasetBase::new(bits.clone(), Array1::from(bit_labels.clone())).silhouette_score().unwrap();
        assert!((silhouette(&bits, &bit_labels, 3) - linfa).abs() < 1e-9, "{linfa}");
        assert!(s.silhouette > 0.8 && s.davies_bouldin < 0.3 && s.calinski_harabasz > 100.0, "{s:?}");
    }

    #[test]
    fn the_elbow_of_three_blobs_is_at_three() {
        let (x, _) = blobs();
        let ks: Vec<usize> = (1..=10).collect();
        let sse = elbow(&x, &ks, Init::KmeansPlusPlus, 5, 2).unwrap();
        assert!(sse.windows(2).all(|w| w[1] <= w[0] + 1e-9), "SSE falls with K: {sse:?}");
        let xs: Vec<f64> = ks.iter().map(|&k| k as f64).collect();
        assert_eq!(kneedle(&xs, &sse).map(|i| ks[i]), Some(3));
    }

    #[test]
    fn kneedle_finds_the_knee_of_a_known_curve() {
        // y = 1 / x on 1..=10 has its Kneedle knee at x = 3 (normalised distance 0.52).
        let xs: Vec<f64> = (1..=10).map(f64::from).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 1.0 / x).collect();
        assert_eq!(kneedle(&xs, &ys), Some(2));
        let flat = vec![1.0; 10];
        assert_eq!(kneedle(&xs, &flat), None);
    }

    #[test]
    fn adjusted_rand_is_one_for_renamed_labels_and_near_zero_for_unrelated() {
        assert!((adjusted_rand(&[0, 0, 1, 1, 2, 2], &[2, 2, 0, 0, 1, 1]) - 1.0).abs() < 1e-12);
        let a: Vec<usize> = (0..1000).map(|i| i % 4).collect();
        let b: Vec<usize> = (0..1000).map(|i| (i / 4) % 3).collect();
        assert!(adjusted_rand(&a, &b).abs() < 0.02);
    }

    #[test]
    fn an_outlier_far_from_its_cluster_is_flagged() {
        let (mut x, _) = blobs();
        x[[0, 0]] = 6.0; // far from blob 0's centre yet nearest to it
        let fit = kmeans(&x, 3, Init::KmeansPlusPlus, 5, 1).unwrap();
        let out = outliers(&x, &fit.labels, &fit.centroids, 2.0);
        assert!(out[0]);
        assert!(out.iter().filter(|&&o| o).count() < 12);
    }

    #[test]
    fn tsne_is_seeded() {
        let (x, _) = blobs();
        let a = tsne(x.view(), 30.0, 4).unwrap();
        let b = tsne(x.view(), 30.0, 4).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.dim(), (120, 2));
    }
}
