//! The whole analysis of a set of games, as one value ([`Analysis`]) computed from the games
//! and an [`AnalysisConfig`]; [`crate::outputs`] writes it out.

use crate::behaviours::{self, Behaviour, BehaviourConfig, Span};
use crate::cluster::{self, ClusterError, Init, Scores};
use crate::features::{FeatureSet, features};
use crate::labels::{GameLabels, LabelConfig, evader_headings, label_game};
use crate::strategies::{self, GameFacts, Strategy};
use crate::taxonomy::Action;
use ndarray::Array2;
use pursuit_env::{Game, GameRecord};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Every setting of the analysis (the `[analysis]` table of a scenario file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnalysisConfig {
    /// Seed of every random choice (K-means starts, t-SNE, the mixture). Default 0.
    pub seed: u64,
    /// Labelling settings.
    pub labels: LabelConfig,
    /// Behaviour thresholds.
    pub behaviours: BehaviourConfig,
    /// Feature set for clustering: `sequence` (the paper's, default) or `histogram`.
    pub features: FeatureSet,
    /// Cluster only the captured games (the strategies of capture). Default true.
    pub captured_only: bool,
    /// The elbow curve runs K = 1..=k_max. Default 10.
    pub k_max: usize,
    /// The number of clusters; `None` (default) takes the elbow's knee.
    pub k: Option<usize>,
    /// K-means initialisation: `random` (the paper's, default) or `kmeans-plus-plus`.
    pub init: Init,
    /// K-means restarts per fit (the best is kept). Default 10.
    pub restarts: usize,
    /// Outliers lie farther from their centroid than mean + this many standard deviations of
    /// their cluster's distances. Default 2.
    pub outlier_std: f64,
    /// t-SNE perplexity. Default 30.
    pub perplexity: f64,
    /// At most this many games are embedded by t-SNE (an evenly spaced subset beyond it).
    /// Default 10000.
    pub tsne_max_games: usize,
    /// PCA dimensions for the Gaussian mixture. Default 10.
    pub pca_dims: usize,
    /// Gaussian mixture restarts. Default 3.
    pub gmm_restarts: usize,
    /// Games drawn per cluster in the panels (Fig. 9). Default 4.
    pub panels_per_cluster: usize,
    /// Smallest score for a paper strategy name. Default 0.05.
    pub min_strategy_score: f64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            labels: LabelConfig::default(),
            behaviours: BehaviourConfig::default(),
            features: FeatureSet::Sequence,
            captured_only: true,
            k_max: 10,
            k: None,
            init: Init::Random,
            restarts: 10,
            outlier_std: 2.0,
            perplexity: 30.0,
            tsne_max_games: 10_000,
            pca_dims: 10,
            gmm_restarts: 3,
            panels_per_cluster: 4,
            min_strategy_score: 0.05,
        }
    }
}

/// A setting of [`AnalysisConfig`] that breaks its rule.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("analysis.{field} must be {rule} (got {value})")]
pub struct AnalysisConfigError {
    /// The field, e.g. `k_max`.
    pub field: &'static str,
    /// The rule, e.g. `1 to 100`.
    pub rule: &'static str,
    /// The value given.
    pub value: String,
}

/// The largest accepted `k_max` and `k`.
pub const MAX_K: usize = 100;
/// The most games t-SNE embeds (`tsne_max_games`): above 20,000 distinct games its neighbours
/// come from random-projection trees, and from 50,000 games its repulsion from the FFT grid,
/// `O(n)` memory and time per iteration.
pub const MAX_TSNE_GAMES: usize = 1_000_000;

impl AnalysisConfig {
    /// Checks every rule: counts within their ranges, finite thresholds, K at least 1.
    pub fn check(&self) -> Result<(), AnalysisConfigError> {
        let count = |field, value: usize, lo: usize, hi: usize, rule| {
            if value < lo || value > hi {
                return Err(AnalysisConfigError { field, rule, value: value.to_string() });
            }
            Ok(())
        };
        count("k_max", self.k_max, 1, MAX_K, "1 to 100")?;
        if let Some(k) = self.k {
            count("k", k, 1, MAX_K, "1 to 100 (or left out for the elbow's knee)")?;
        }
        count("restarts", self.restarts, 1, 1000, "1 to 1000")?;
        count("gmm_restarts", self.gmm_restarts, 1, 1000, "1 to 1000")?;
        count("pca_dims", self.pca_dims, 1, 1000, "1 to 1000")?;
        count("tsne_max_games", self.tsne_max_games, 5, MAX_TSNE_GAMES, "5 to 1000000")?;
        count("panels_per_cluster", self.panels_per_cluster, 1, 100, "1 to 100")?;
        let b = &self.behaviours;
        for (field, value) in [
            ("behaviours.serpentine_min", b.serpentine_min),
            ("behaviours.parallel_min", b.parallel_min),
            ("behaviours.vertical_min", b.vertical_min),
            ("behaviours.ladder_run", b.ladder_run),
            ("behaviours.shuttle_reversals", b.shuttle_reversals),
            ("behaviours.confined_cells", b.confined_cells),
            ("behaviours.confined_steps", b.confined_steps),
        ] {
            count(field, value, 1, usize::MAX, "at least 1")?;
        }
        let real = |field, value: f64, ok: bool, rule| {
            if !ok || !value.is_finite() {
                return Err(AnalysisConfigError { field, rule, value: value.to_string() });
            }
            Ok(())
        };
        real(
            "outlier_std",
            self.outlier_std,
            (0.0..=100.0).contains(&self.outlier_std),
            "a number from 0 to 100",
        )?;
        real(
            "perplexity",
            self.perplexity,
            self.perplexity > 0.0 && self.perplexity <= 1000.0,
            "a number above 0, at most 1000",
        )?;
        real(
            "min_strategy_score",
            self.min_strategy_score,
            (0.0..=1.0).contains(&self.min_strategy_score),
            "a number from 0 to 1",
        )?;
        Ok(())
    }
}

impl AnalysisConfig {
    /// An estimate (from above) of the bytes the analysis of `games` games of `game` takes: the
    /// labels of every step, the feature matrix with its reduced copy, the K-means work and
    /// t-SNE's neighbours, affinities and blocks of distances.
    pub fn memory_bytes(&self, game: &Game, games: usize) -> u64 {
        let (n, max) = (game.n_pursuers() as u64, u64::from(game.config().max_steps));
        let games = games as u64;
        let per_step = 8 * n + game.n_moves() as u64;
        let dims = match self.features {
            FeatureSet::Sequence => max * per_step,
            FeatureSet::Histogram => per_step + 64,
        };
        let labels = games.saturating_mul(max * (n * 2 + 32));
        let features = games.saturating_mul(dims).saturating_mul(8 * 3);
        let kmeans = games.saturating_mul(8 * 16);
        let t = games.min(self.tsne_max_games as u64);
        // Per embedded game: 3 x perplexity neighbours, twice over in the symmetric affinities
        // (16 bytes each), and the positions, gains and steps; plus one block of 4 Mi distances
        // per thread.
        let neighbours = (3.0 * self.perplexity.max(1.0)).ceil() as u64;
        let tsne = t.saturating_mul(neighbours * 64 + 256).saturating_add(2 * (4 << 20) * 8);
        // From FFT_MIN_POINTS games the repulsion's grids, at most MAX_GRID_BYTES.
        let tsne = if t as usize >= crate::tsne::FFT_MIN_POINTS {
            tsne.saturating_add(crate::tsne::MAX_GRID_BYTES)
        } else {
            tsne
        };
        labels.saturating_add(features).saturating_add(kmeans).saturating_add(tsne)
    }
}

/// One row of the Table 3 equivalent.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BehaviourRow {
    /// The behaviour.
    pub behaviour: Behaviour,
    /// Occurrences.
    pub instances: usize,
    /// Games showing it at least once.
    pub games: usize,
    /// Single actions of the agent inside the occurrences, `[8]` in [`Action::ALL`] order
    /// (for evader behaviours: of the pursuers during them).
    pub actions: Vec<u64>,
    /// The most frequent cooperative actions during the occurrences, with counts.
    pub top_coop: Vec<(String, u64)>,
}

/// The clustering of games into strategies.
#[derive(Clone, Debug)]
pub struct Clustering {
    /// Indices (into the set) of the clustered games.
    pub games: Vec<usize>,
    /// The full feature matrix, `[games, dims]`.
    pub features: Array2<f64>,
    /// K of the elbow curve.
    pub ks: Vec<usize>,
    /// Feature columns that vary across the clustered games (the others are constant, so
    /// dropping them changes no distance, no SSE and no assignment: an exact reduction).
    pub varying_columns: usize,
    /// SSE per K with the configured initialisation.
    pub sse: Vec<f64>,
    /// SSE of the final fit (inliers, configured initialisation).
    pub sse_inliers: f64,
    /// SSE on the same inliers at the same K with the other initialisation, for comparison.
    pub sse_other_init: f64,
    /// The knee of the elbow curve.
    pub knee: Option<usize>,
    /// The K used.
    pub k: usize,
    /// Cluster of each clustered game (outliers get their nearest centroid's).
    pub labels: Vec<usize>,
    /// Outlier flags.
    pub outliers: Vec<bool>,
    /// t-SNE coordinates, `[games, 2]` (`NaN` for games left out of the embedding, and for
    /// every game if the embedding failed: see `tsne_skipped`).
    pub tsne: Array2<f64>,
    /// Why there is no t-SNE embedding, if there is none. Like the mixture's, its failure
    /// leaves K-means, K and the strategies (the paper's result) as they are.
    pub tsne_skipped: Option<String>,
    /// Gaussian-mixture component of each clustered game (`None` for outliers, and for every
    /// game if the mixture failed: see `mixture_skipped`).
    pub gmm_labels: Vec<Option<usize>>,
    /// Scores of K-means (inliers).
    pub kmeans_scores: Scores,
    /// Scores of the mixture (inliers, same features), if it was fitted.
    pub gmm_scores: Option<Scores>,
    /// Adjusted Rand index between K-means and the mixture (inliers), if it was fitted.
    pub ari_kmeans_gmm: Option<f64>,
    /// Why there is no mixture (PCA or the Gaussian mixture failed), if there is none.
    pub mixture_skipped: Option<String>,
    /// Adjusted Rand index between the two K-means initialisations at K (inliers).
    pub ari_inits: f64,
    /// The named strategies, one per cluster.
    pub strategies: Vec<Strategy>,
    /// Per cluster: the inlier nearest its centroid.
    pub representatives: Vec<Option<usize>>,
    /// Per cluster: a few inliers for the panels, nearest first.
    pub panels: Vec<Vec<usize>>,
}

/// The cooperative actions of one pair of pursuers over captured games (Fig. 6).
#[derive(Clone, Debug, PartialEq)]
pub struct PairTable {
    /// The pair's pursuers, `a < b`.
    pub pair: (usize, usize),
    /// Symmetric counts, `[6][6]` in [`Action::PURSUIT`] order (`i != j` counted in both cells).
    pub table: [[u64; 6]; 6],
    /// Steps of captured games in which the pair had no cooperative action (one of them idle
    /// or invalid).
    pub no_coop_steps: u64,
}

/// Everything the analysis finds in a set of games.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// Per game labels.
    pub labels: Vec<GameLabels>,
    /// Per game behaviour occurrences.
    pub spans: Vec<Vec<Span>>,
    /// The cooperative actions of each pair of pursuers ([`crate::labels::pursuer_pairs`]) over
    /// captured games.
    pub coop: Vec<PairTable>,
    /// Single action counts over all games, `[8]`.
    pub action_counts: [u64; 8],
    /// Lazy pursuer-games over all games, and games with a lazy pursuer.
    pub lazy_games: usize,
    /// The Table 3 equivalent.
    pub behaviours: Vec<BehaviourRow>,
    /// The clustering, when there are enough games.
    pub clustering: Option<Clustering>,
    /// Why there is no clustering, if there is none.
    pub clustering_skipped: Option<String>,
    /// How long each stage took.
    pub timings: Timings,
}

/// Wall-clock seconds of each stage of [`analyze`]. t-SNE runs on its own thread beside the
/// K-means stages (they share the thread pool), so `tsne` overlaps them and the stages add up
/// to more than the whole.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Timings {
    /// The labels of every step and the behaviours of every game.
    pub labels: f64,
    /// The feature matrix of the clustered games, and its varying columns.
    pub features: f64,
    /// The elbow curve (K = 1..=k_max, every restart).
    pub elbow: f64,
    /// The fit at K, the outliers and the fit on the inliers.
    pub fit: f64,
    /// PCA and the Gaussian mixture, beside K-means with the other initialisation.
    pub mixture: f64,
    /// The scores (silhouette, Davies-Bouldin, Calinski-Harabasz) of both clusterings.
    pub scores: f64,
    /// The t-SNE embedding: neighbours, affinities and the optimisation.
    pub tsne: f64,
    /// The whole analysis.
    pub total: f64,
}

impl Timings {
    /// The stages in one line, as the commands print them: `labels 0.15 s, features ...`.
    pub fn line(&self) -> String {
        format!(
            "labels {:.2} s, features {:.2} s, elbow {:.2} s, fit {:.2} s, mixture {:.2} s, scores {:.2} s, \
             t-SNE {:.2} s beside them",
            self.labels, self.features, self.elbow, self.fit, self.mixture, self.scores, self.tsne
        )
    }
}

impl pursuit_env::Rules for AnalysisConfig {
    type Error = AnalysisConfigError;

    fn check(&self) -> Result<(), AnalysisConfigError> {
        AnalysisConfig::check(self)
    }
}

/// Runs the analysis with settings that passed their rules ([`pursuit_env::Valid::new`]).
pub fn analyze(game: &Game, records: &[GameRecord], config: &pursuit_env::Valid<AnalysisConfig>) -> Analysis {
    let start = Instant::now();
    let mut timings = Timings::default();
    let n = game.n_pursuers();
    let labels: Vec<GameLabels> = records.par_iter().map(|r| label_game(game, r, &config.labels)).collect();
    let spans: Vec<Vec<Span>> = records
        .par_iter()
        .zip(&labels)
        .map(|(r, l)| {
            let mut s: Vec<Span> = (0..n)
                .flat_map(|k| {
                    let seq: Vec<Action> = l.actions.iter().map(|row| row[k]).collect();
                    behaviours::pursuer_behaviours(&seq, k, &config.behaviours)
                })
                .collect();
            for (k, &lazy) in l.lazy.iter().enumerate() {
                if lazy {
                    s.push(Span { behaviour: Behaviour::Lazy, agent: k, start: 0, end: r.steps() });
                }
            }
            s.extend(behaviours::evader_behaviours(game, r, &config.behaviours));
            s
        })
        .collect();

    let mut coop: Vec<PairTable> = crate::labels::pursuer_pairs(n)
        .into_iter()
        .map(|pair| PairTable { pair, table: [[0; 6]; 6], no_coop_steps: 0 })
        .collect();
    let mut action_counts = [0u64; 8];
    for (r, l) in records.iter().zip(&labels) {
        for row in &l.actions {
            for a in row {
                action_counts[a.index()] += 1;
            }
            if !r.outcome.captured {
                continue;
            }
            for p in &mut coop {
                let (a, b) = (row[p.pair.0], row[p.pair.1]);
                if a.is_pursuit() && b.is_pursuit() {
                    p.table[a.index()][b.index()] += 1;
                    if a != b {
                        p.table[b.index()][a.index()] += 1;
                    }
                } else {
                    p.no_coop_steps += 1;
                }
            }
        }
    }
    let behaviours = behaviour_rows(game, &labels, &spans);
    let lazy_games = labels.iter().filter(|l| l.lazy.iter().any(|&x| x)).count();
    timings.labels = start.elapsed().as_secs_f64();
    let (clustering, clustering_skipped) =
        match cluster_games(game, records, &labels, &spans, config, &mut timings) {
            Ok(c) => (Some(c), None),
            Err(e) => (None, Some(e.to_string())),
        };
    timings.total = start.elapsed().as_secs_f64();
    Analysis {
        labels,
        spans,
        coop,
        action_counts,
        lazy_games,
        behaviours,
        clustering,
        clustering_skipped,
        timings,
    }
}

fn behaviour_rows(game: &Game, labels: &[GameLabels], spans: &[Vec<Span>]) -> Vec<BehaviourRow> {
    let ev = game.evader();
    let pairs = crate::labels::pursuer_pairs(game.n_pursuers());
    Behaviour::ALL
        .iter()
        .map(|&b| {
            let mut actions = vec![0u64; 8];
            let mut coop: Vec<(String, u64)> = Vec::new();
            let (mut instances, mut games) = (0, 0);
            for (l, s) in labels.iter().zip(spans) {
                let mine: Vec<&Span> = s.iter().filter(|x| x.behaviour == b).collect();
                instances += mine.len();
                games += usize::from(!mine.is_empty());
                for span in mine {
                    for t in span.start..span.end.min(l.actions.len()) {
                        if span.agent == ev {
                            for a in &l.actions[t] {
                                actions[a.index()] += 1;
                            }
                        } else {
                            actions[l.actions[t][span.agent].index()] += 1;
                        }
                        // The pairs the agent is in (every pair for the evader's behaviours).
                        for (c, &(a, b)) in l.coop[t].iter().zip(&pairs) {
                            let Some(c) = c else { continue };
                            if span.agent != ev && span.agent != a && span.agent != b {
                                continue;
                            }
                            match coop.iter_mut().find(|(n, _)| n == c) {
                                Some((_, k)) => *k += 1,
                                None => coop.push(((*c).to_owned(), 1)),
                            }
                        }
                    }
                }
            }
            coop.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            coop.truncate(3);
            BehaviourRow { behaviour: b, instances, games, actions, top_coop: coop }
        })
        .collect()
}

fn cluster_games(
    game: &Game,
    records: &[GameRecord],
    labels: &[GameLabels],
    spans: &[Vec<Span>],
    config: &AnalysisConfig,
    timings: &mut Timings,
) -> Result<Clustering, ClusterError> {
    let clock = Instant::now();
    let chosen: Vec<usize> =
        (0..records.len()).filter(|&g| !config.captured_only || records[g].outcome.captured).collect();
    let k_max = config.k_max.max(1);
    let needed = (k_max.max(config.k.unwrap_or(1)) + 2).max(10);
    if chosen.len() < needed {
        return Err(ClusterError::TooFew(format!(
            "clustering needs at least {needed} games to cluster, got {}",
            chosen.len()
        )));
    }
    let recs: Vec<GameRecord> = chosen.iter().map(|&g| records[g].clone()).collect();
    let labs: Vec<GameLabels> = chosen.iter().map(|&g| labels[g].clone()).collect();
    let full = features(config.features, game, &recs, &labs);
    // Drop the columns that are constant over these games: an exact reduction (every distance
    // and SSE is unchanged) that makes K-means several times faster on the zero-padded
    // sequence features.
    let varying: Vec<usize> = (0..full.ncols())
        .filter(|&j| {
            let col = full.column(j);
            col.iter().any(|&v| v != col[0])
        })
        .collect();
    let varying = if varying.is_empty() { vec![0] } else { varying };
    let x = full.select(ndarray::Axis(1), &varying);
    timings.features = clock.elapsed().as_secs_f64();
    // t-SNE does not depend on K: it runs on its own thread while K-means uses the pool.
    let stride = x.nrows().div_ceil(config.tsne_max_games.max(5));
    let embedded: Vec<usize> = (0..x.nrows()).step_by(stride.max(1)).collect();
    // Every game embedded: no copy of the features.
    let subset;
    let sample = if embedded.len() == x.nrows() {
        x.view()
    } else {
        subset = x.select(ndarray::Axis(0), &embedded);
        subset.view()
    };
    std::thread::scope(|scope| {
        let tsne_job = scope.spawn(|| {
            let clock = Instant::now();
            (cluster::tsne(sample, config.perplexity, config.seed), clock.elapsed().as_secs_f64())
        });
        // The embedding of every clustered game (NaN for those left out), once the thread ends.
        // A side comparison: a failure leaves every coordinate NaN and says why.
        let tsne = |timings: &mut Timings| -> (Array2<f64>, Option<String>) {
            let (part, seconds) = tsne_job
                .join()
                .unwrap_or_else(|_| (Err(ClusterError::TooFew("the t-SNE thread panicked".into())), 0.0));
            timings.tsne = seconds;
            let mut tsne = Array2::<f64>::from_elem((x.nrows(), 2), f64::NAN);
            let part = match part {
                Ok(p) => p,
                Err(e) => return (tsne, Some(e.to_string())),
            };
            for (j, &i) in embedded.iter().enumerate() {
                tsne[[i, 0]] = part[[j, 0]];
                tsne[[i, 1]] = part[[j, 1]];
            }
            (tsne, None)
        };
        let reduced = Reduced { full, varying_columns: varying.len(), x: &x };
        fit_clusters(game, &recs, &labs, spans, &chosen, config, k_max, reduced, tsne, timings)
    })
}

/// The clustered games' features: all of them, and the varying columns `x` K-means sees.
struct Reduced<'a> {
    full: Array2<f64>,
    varying_columns: usize,
    x: &'a Array2<f64>,
}

/// K-means, outliers, the mixture and the strategies on the reduced features, with the t-SNE
/// embedding `tsne` gives once they are done.
#[allow(clippy::too_many_arguments)]
fn fit_clusters(
    game: &Game,
    recs: &[GameRecord],
    labs: &[GameLabels],
    spans: &[Vec<Span>],
    chosen: &[usize],
    config: &AnalysisConfig,
    k_max: usize,
    reduced: Reduced<'_>,
    tsne: impl FnOnce(&mut Timings) -> (Array2<f64>, Option<String>),
    timings: &mut Timings,
) -> Result<Clustering, ClusterError> {
    let mut clock = Instant::now();
    let mut lap = || std::mem::replace(&mut clock, Instant::now()).elapsed().as_secs_f64();
    let x = reduced.x;
    let chosen = chosen.to_vec();
    let ks: Vec<usize> = (1..=k_max).collect();
    let seed = config.seed;
    let sse = cluster::elbow(x, &ks, config.init, config.restarts, seed)?;
    let xs: Vec<f64> = ks.iter().map(|&k| k as f64).collect();
    let knee = cluster::kneedle(&xs, &sse).map(|i| ks[i]);
    // Without a knee, two clusters, or one when `k_max` allows no more.
    let k = config.k.or(knee).unwrap_or(2.min(k_max)).max(1);
    timings.elbow = lap();

    // Fit, drop outliers, fit again on the inliers.
    let first = cluster::kmeans(x, k, config.init, config.restarts, seed ^ 0x5eed)?;
    let outliers = cluster::outliers(x, &first.labels, &first.centroids, config.outlier_std);
    let inliers: Vec<usize> = (0..x.nrows()).filter(|&i| !outliers[i]).collect();
    let xi = x.select(ndarray::Axis(0), &inliers);
    let fit = cluster::kmeans(&xi, k, config.init, config.restarts, seed ^ 0x5eed)?;
    let nearest = |row: ndarray::ArrayView1<f64>| {
        (0..k)
            .min_by(|&a, &b| {
                cluster::dist2(row, fit.centroids.row(a))
                    .total_cmp(&cluster::dist2(row, fit.centroids.row(b)))
            })
            .expect("k >= 1")
    };
    let labels_all: Vec<usize> = x.outer_iter().map(nearest).collect();
    timings.fit = lap();
    let other_init = if config.init == Init::Random { Init::KmeansPlusPlus } else { Init::Random };
    let (gmm_labels, other) = rayon::join(
        || cluster::pca(&xi, config.pca_dims).and_then(|r| cluster::gmm(&r, k, config.gmm_restarts, seed)),
        || cluster::kmeans(&xi, k, other_init, config.restarts, seed ^ 0xa11),
    );
    // The mixture is a side comparison: its failure (PCA's or the mixture's) is reported and
    // leaves K-means, K and the strategies as they are.
    let other = other?;
    let (gmm_inliers, mixture_skipped) = match gmm_labels {
        Ok(l) => (Some(l), None),
        Err(e) => (None, Some(e.to_string())),
    };
    timings.mixture = lap();
    let mut gmm_all = vec![None; x.nrows()];
    if let Some(g) = &gmm_inliers {
        for (j, &i) in inliers.iter().enumerate() {
            gmm_all[i] = Some(g[j]);
        }
    }
    let kmeans_scores = cluster::scores(&xi, &fit.labels);
    let gmm_scores = gmm_inliers.as_ref().map(|g| cluster::scores(&xi, g));
    let ari_kmeans_gmm = gmm_inliers.as_ref().map(|g| cluster::adjusted_rand(&fit.labels, g));
    let ari_inits = cluster::adjusted_rand(&fit.labels, &other.labels);
    timings.scores = lap();

    // Strategies from the traits of each cluster's inliers.
    let facts: Vec<GameFacts> = recs
        .iter()
        .zip(labs)
        .zip(chosen.iter().map(|&g| &spans[g]))
        .map(|((r, l), s)| {
            let heading = evader_headings(r, game.evader()).first().copied().unwrap_or([0, 1, 0]);
            let shows = Behaviour::ALL.iter().map(|b| s.iter().any(|x| x.behaviour == *b)).collect();
            GameFacts::of(game, r, heading, l.lazy.iter().any(|&z| z), shows)
        })
        .collect();
    let traits = (0..k)
        .map(|c| {
            let members: Vec<&GameFacts> =
                inliers.iter().filter(|&&i| labels_all[i] == c).map(|&i| &facts[i]).collect();
            strategies::traits(&members, game.dims())
        })
        .collect();
    let strategies = strategies::name_clusters(traits, config.min_strategy_score);
    let mut panels = Vec::with_capacity(k);
    let mut representatives = Vec::with_capacity(k);
    let (embedded, tsne_skipped) = tsne(timings);
    for c in 0..k {
        let mut members: Vec<(f64, usize)> = inliers
            .iter()
            .filter(|&&i| labels_all[i] == c)
            .map(|&i| (cluster::dist2(x.row(i), fit.centroids.row(c)), i))
            .collect();
        members.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        representatives.push(members.first().map(|m| chosen[m.1]));
        panels.push(members.iter().take(config.panels_per_cluster).map(|m| chosen[m.1]).collect());
    }
    Ok(Clustering {
        games: chosen,
        features: reduced.full,
        varying_columns: reduced.varying_columns,
        ks,
        sse,
        sse_inliers: fit.sse,
        sse_other_init: other.sse,
        knee,
        k,
        labels: labels_all,
        outliers,
        tsne: embedded,
        tsne_skipped,
        gmm_labels: gmm_all,
        kmeans_scores,
        gmm_scores,
        ari_kmeans_gmm,
        mixture_skipped,
        ari_inits,
        strategies,
        representatives,
        panels,
    })
}
