//! Writing an [`Analysis`] as tables (CSV, Markdown), figures (PNG and SVG) and
//! `analysis.md`, into a folder (the caller makes it atomic).
//!
//! | file | content |
//! |---|---|
//! | `labels.csv` | `game,step,agent,action`: one row per pursuer and step before the last |
//! | `coop.csv` | `game,step,coop`: the cooperative action, empty when there is none |
//! | `lazy.csv` | `game,agent,slack_steps,lazy` ([`crate::tables::LazyRow`]) |
//! | `actions.csv` | each single action's count and share |
//! | `coop_table.csv` | the 6 x 6 symmetric counts over captured games (Fig. 6) |
//! | `coop_pairs.csv` | the 21 cooperative actions' counts and shares |
//! | `behaviours.csv` | Table 3: each behaviour, its occurrences, games, action composition |
//! | `spans.csv` | `game,agent,behaviour,start,end`: every occurrence |
//! | `features.csv` | the clustered games' feature matrix (for outside tools) |
//! | `elbow.csv` | `k,sse` with the configured initialisation (Fig. 7) |
//! | `clusters.csv` | `game,cluster,outlier,tsne_x,tsne_y,gmm` (Fig. 8; [`crate::tables::ClusterRow`]) |
//! | `strategies.csv` | Table 4: per strategy its games, success, capture shares, lazy rate, same-side share, behaviours, start layout ([`crate::tables::read_strategies`]) |
//! | `analysis.json` | the headline numbers ([`Headline`]) |
//! | `timings.json` | each stage's seconds (`pursuit::analyze::TimingsFile`, written by `pursuit analyze` beside these): the one file whose bytes change from run to run |
//! | `figures/` | `coop_heatmap`, `elbow`, `tsne`, `panels`, `strategy-N` (PNG and SVG) |
//! | `analysis.md` | everything above tied together |
//!
//! The three `coop*` tables and the heatmap are per pair of pursuers: with more than two
//! pursuers each name gets its pair, as `coop_table-pursuer_0-pursuer_2.csv`.

use crate::analysis::{Analysis, AnalysisConfig, PairTable};
use crate::figures::{AnnotatedGame, ClusterPanels, CoopHeatmap, Elbow, TsneScatter};
use crate::taxonomy::{Action, COOP};
use pursuit_env::{Game, GameRecord};
use pursuit_io::output::Kind;
use pursuit_plot::figure::{RenderError, save};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::fs;
use std::io;
use std::path::Path;

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] RenderError),
}

fn write(dir: &Path, name: &str, text: &str) -> Result<(), ReportError> {
    let path = dir.join(name);
    fs::write(&path, text).map_err(|source| ReportError::Io { path: path.display().to_string(), source })
}

fn pct(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

/// The headline numbers (`analysis.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Headline {
    /// Games analysed.
    pub games: usize,
    /// Captured games.
    pub captured: usize,
    /// Captures in corners, at boundaries, in the interior.
    pub corner: usize,
    /// 3-D: captures on an edge (absent in 2-D).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge: Option<usize>,
    /// 3-D: captures on a face (absent in 2-D).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face: Option<usize>,
    /// See `corner` (2-D only: 0 in 3-D).
    pub boundary: usize,
    /// See `corner`.
    pub interior: usize,
    /// Games with a lazy pursuer.
    pub lazy_games: usize,
    /// Single action shares, by name.
    pub action_shares: Vec<(String, f64)>,
    /// The most frequent cooperative actions, by name.
    pub top_coop: Vec<(String, u64)>,
    /// The knee of the elbow curve.
    pub knee: Option<usize>,
    /// The K used.
    pub k: Option<usize>,
    /// Outliers removed before the final fit.
    pub outliers: Option<usize>,
    /// Strategy names, in cluster order.
    pub strategies: Vec<String>,
    /// K-means silhouette, Davies-Bouldin, Calinski-Harabasz.
    pub kmeans_scores: Option<crate::cluster::Scores>,
    /// Mixture silhouette, Davies-Bouldin, Calinski-Harabasz.
    pub gmm_scores: Option<crate::cluster::Scores>,
    /// Adjusted Rand index of K-means against the mixture.
    pub ari_kmeans_gmm: Option<f64>,
    /// Why there is no clustering, if there is none.
    pub clustering_skipped: Option<String>,
    /// Why the Gaussian mixture (a side comparison) was not fitted, if it was not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mixture_skipped: Option<String>,
    /// Why there is no t-SNE embedding (a side comparison), if there is none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tsne_skipped: Option<String>,
}

/// The cooperative actions' counts of one pair of pursuers: name, count (each of the 21 once).
fn coop_pairs(p: &PairTable) -> Vec<(String, u64)> {
    (0..6).flat_map(|i| (i..6).map(move |j| (COOP[i][j].to_owned(), p.table[i][j]))).collect()
}

/// The cooperative actions' counts summed over every pair of pursuers.
fn coop_totals(a: &Analysis) -> Vec<(String, u64)> {
    let mut totals: Vec<(String, u64)> = Vec::new();
    for p in &a.coop {
        for (k, (name, c)) in coop_pairs(p).into_iter().enumerate() {
            match totals.get_mut(k) {
                Some(t) => t.1 += c,
                None => totals.push((name, c)),
            }
        }
    }
    totals
}

/// The suffix of a pair's files: none with two pursuers (the only pair, as in the paper),
/// `-pursuer_0-pursuer_2` with more.
pub fn pair_suffix(game: &Game, (a, b): (usize, usize)) -> String {
    if game.n_pursuers() == 2 { String::new() } else { format!("-{}-{}", game.agent_id(a), game.agent_id(b)) }
}

/// `pursuer_0 and pursuer_1`.
fn pair_name(game: &Game, p: &PairTable) -> String {
    format!("{} and {}", game.agent_id(p.pair.0), game.agent_id(p.pair.1))
}

/// The headline numbers of an analysis of games of a game in `dims` (2 or 3) dimensions.
pub fn headline(records: &[GameRecord], a: &Analysis, dims: usize) -> Headline {
    use pursuit_env::CaptureLocation::*;
    let count = |l| records.iter().filter(|r| r.outcome.capture_location == Some(l)).count();
    let three = dims == 3;
    let total: u64 = a.action_counts.iter().sum::<u64>().max(1);
    let mut top = coop_totals(a);
    top.sort_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(&y.0)));
    top.truncate(5);
    let c = a.clustering.as_ref();
    Headline {
        games: records.len(),
        captured: records.iter().filter(|r| r.outcome.captured).count(),
        corner: count(Corner),
        edge: three.then(|| count(Edge)),
        face: three.then(|| count(Face)),
        boundary: count(Boundary),
        interior: count(Interior),
        lazy_games: a.lazy_games,
        action_shares: Action::ALL
            .iter()
            .map(|x| (x.name().to_owned(), a.action_counts[x.index()] as f64 / total as f64))
            .collect(),
        top_coop: top,
        knee: c.and_then(|c| c.knee),
        k: c.map(|c| c.k),
        outliers: c.map(|c| c.outliers.iter().filter(|&&o| o).count()),
        strategies: c.map(|c| c.strategies.iter().map(|s| s.name.clone()).collect()).unwrap_or_default(),
        kmeans_scores: c.map(|c| c.kmeans_scores.clone()),
        gmm_scores: c.and_then(|c| c.gmm_scores.clone()),
        ari_kmeans_gmm: c.and_then(|c| c.ari_kmeans_gmm),
        clustering_skipped: a.clustering_skipped.clone(),
        mixture_skipped: c.and_then(|c| c.mixture_skipped.clone()),
        tsne_skipped: c.and_then(|c| c.tsne_skipped.clone()),
    }
}

/// An analysis folder, whether `pursuit analyze` or Python's `pursuit.analyze` wrote it.
pub const ANALYSIS: Kind = Kind::whole("analysis");

/// Writes every table, figure and `analysis.md` of `a` into `dir` (which must exist).
pub fn write_report(
    dir: &Path,
    game: &Game,
    records: &[GameRecord],
    a: &Analysis,
    config: &AnalysisConfig,
    source: &str,
) -> Result<Headline, ReportError> {
    let figs = dir.join("figures");
    fs::create_dir_all(&figs)
        .map_err(|source| ReportError::Io { path: figs.display().to_string(), source })?;

    // Labels, cooperative actions (per pair of pursuers), lazy flags.
    let mut labels = String::from("game,step,agent,action\n");
    for (g, l) in a.labels.iter().enumerate() {
        for (t, row) in l.actions.iter().enumerate() {
            for (k, act) in row.iter().enumerate() {
                let _ = writeln!(labels, "{g},{t},{},{act}", game.agent_id(k));
            }
        }
    }
    write(dir, "labels.csv", &labels)?;
    for (pi, p) in a.coop.iter().enumerate() {
        let mut coop = String::from("game,step,coop\n");
        for (g, l) in a.labels.iter().enumerate() {
            for (t, row) in l.coop.iter().enumerate() {
                let _ = writeln!(coop, "{g},{t},{}", row[pi].unwrap_or(""));
            }
        }
        write(dir, &format!("coop{}.csv", pair_suffix(game, p.pair)), &coop)?;
    }
    write(dir, "lazy.csv", &crate::tables::lazy_csv(game, &a.labels))?;

    // Action statistics.
    let total: u64 = a.action_counts.iter().sum::<u64>().max(1);
    let mut actions = String::from("action,count,share\n");
    for x in Action::ALL {
        let c = a.action_counts[x.index()];
        let _ = writeln!(actions, "{x},{c},{:.6}", c as f64 / total as f64);
    }
    write(dir, "actions.csv", &actions)?;
    for p in &a.coop {
        let suffix = pair_suffix(game, p.pair);
        let mut table = String::from("action");
        for x in Action::PURSUIT {
            let _ = write!(table, ",{x}");
        }
        table.push('\n');
        for (i, x) in Action::PURSUIT.iter().enumerate() {
            let _ = write!(table, "{x}");
            for j in 0..6 {
                let _ = write!(table, ",{}", p.table[i][j]);
            }
            table.push('\n');
        }
        write(dir, &format!("coop_table{suffix}.csv"), &table)?;
        let pairs = coop_pairs(p);
        let pair_total: u64 = pairs.iter().map(|p| p.1).sum::<u64>().max(1);
        let mut pairs_csv = String::from("coop,count,share\n");
        for (name, c) in &pairs {
            let _ = writeln!(pairs_csv, "{name},{c},{:.6}", *c as f64 / pair_total as f64);
        }
        let _ = writeln!(pairs_csv, "none,{},", p.no_coop_steps);
        write(dir, &format!("coop_pairs{suffix}.csv"), &pairs_csv)?;
        let title = if suffix.is_empty() {
            "cooperative actions over captured games".to_owned()
        } else {
            format!("cooperative actions of {} over captured games", pair_name(game, p))
        };
        save(
            &CoopHeatmap { table: &p.table, title: &title },
            &figs.join(format!("coop_heatmap{suffix}.png")),
            &figs.join(format!("coop_heatmap{suffix}.svg")),
        )?;
    }

    // Behaviours (Table 3) and their occurrences.
    let mut beh = String::from("behaviour,instances,games,share_of_games");
    for x in Action::ALL {
        let _ = write!(beh, ",{x}");
    }
    beh.push_str(",top_coop\n");
    for row in &a.behaviours {
        let _ = write!(
            beh,
            "{},{},{},{:.6}",
            row.behaviour,
            row.instances,
            row.games,
            row.games as f64 / records.len().max(1) as f64
        );
        for c in &row.actions {
            let _ = write!(beh, ",{c}");
        }
        let top: Vec<String> = row.top_coop.iter().map(|(n, c)| format!("{n} {c}")).collect();
        let _ = writeln!(beh, ",{}", top.join("; "));
    }
    write(dir, "behaviours.csv", &beh)?;
    let mut spans = String::from("game,agent,behaviour,start,end\n");
    for (g, s) in a.spans.iter().enumerate() {
        for x in s {
            let _ = writeln!(spans, "{g},{},{},{},{}", game.agent_id(x.agent), x.behaviour, x.start, x.end);
        }
    }
    write(dir, "spans.csv", &spans)?;

    // Clustering.
    if let Some(c) = &a.clustering {
        let mut feats = String::from("game");
        for d in 0..c.features.ncols() {
            let _ = write!(feats, ",f{d}");
        }
        feats.push('\n');
        for (row, &g) in c.features.outer_iter().zip(&c.games) {
            let _ = write!(feats, "{g}");
            for v in row {
                let _ = write!(feats, ",{v}");
            }
            feats.push('\n');
        }
        write(dir, "features.csv", &feats)?;
        let mut elbow = String::from("k,sse\n");
        for (k, v) in c.ks.iter().zip(&c.sse) {
            let _ = writeln!(elbow, "{k},{v:.6}");
        }
        write(dir, "elbow.csv", &elbow)?;
        write(dir, "clusters.csv", &crate::tables::clusters_csv(c))?;
        write(dir, "strategies.csv", &crate::tables::strategies_csv(&c.strategies, game.dims()))?;

        save(
            &Elbow {
                ks: &c.ks,
                sse: &c.sse,
                label: init_name(config.init),
                knee: c.knee,
                title: &format!("elbow curve ({} features)", config.features.name()),
            },
            &figs.join("elbow.png"),
            &figs.join("elbow.svg"),
        )?;
        let points: Vec<(f64, f64)> = c.tsne.outer_iter().map(|r| (r[0], r[1])).collect();
        let names: Vec<String> = c.strategies.iter().map(|s| s.name.clone()).collect();
        save(
            &TsneScatter {
                points: &points,
                labels: &c.labels,
                outliers: &c.outliers,
                names: &names,
                title: "games in t-SNE, coloured by K-means cluster",
            },
            &figs.join("tsne.png"),
            &figs.join("tsne.svg"),
        )?;
        let rows = c
            .panels
            .iter()
            .enumerate()
            .map(|(k, games)| {
                let cells = games
                    .iter()
                    .map(|&g| (&records[g], format!("game {g}, {} steps", records[g].steps())))
                    .collect();
                (format!("strategy {}: {}", k + 1, c.strategies[k].name), cells)
            })
            .collect();
        save(&ClusterPanels { game, rows }, &figs.join("panels.png"), &figs.join("panels.svg"))?;
        for (k, g) in c.representatives.iter().enumerate() {
            let Some(g) = *g else { continue };
            let title = format!("strategy {}: {} (game {g})", k + 1, c.strategies[k].name);
            save(
                &AnnotatedGame { game, record: &records[g], labels: &a.labels[g], title: &title },
                &figs.join(format!("strategy-{}.png", k + 1)),
                &figs.join(format!("strategy-{}.svg", k + 1)),
            )?;
        }
    }

    let head = headline(records, a, game.dims());
    let mut json = serde_json::to_string_pretty(&head).expect("serialisable");
    json.push('\n');
    write(dir, "analysis.json", &json)?;
    write(dir, "analysis.md", &markdown(game, a, config, source, &head))?;
    Ok(head)
}

fn markdown(game: &Game, a: &Analysis, config: &AnalysisConfig, source: &str, h: &Headline) -> String {
    let mut m = String::new();
    let _ = writeln!(m, "# Analysis of {source}\n");
    let _ = writeln!(
        m,
        "{} games on a {} grid ({} pursuers, {} boundary, {} obstacles): {} captured ({}), {} in corners, {}, {} in the interior. Games with a lazy pursuer: {} ({}).\n",
        h.games,
        game.size_text(),
        game.n_pursuers(),
        game.config().boundary,
        game.config().obstacles.len(),
        h.captured,
        pct(h.captured as f64 / h.games.max(1) as f64),
        h.corner,
        match (h.edge, h.face) {
            (Some(e), Some(f)) => format!("{e} on edges, {f} on faces"),
            _ => format!("{} at boundaries", h.boundary),
        },
        h.interior,
        h.lazy_games,
        pct(h.lazy_games as f64 / h.games.max(1) as f64)
    );
    let _ = writeln!(m, "## Single actions\n\n| action | share |\n|---|---|");
    for (name, share) in &h.action_shares {
        let _ = writeln!(m, "| {name} | {} |", pct(*share));
    }
    let _ = writeln!(m, "\nTables: [actions.csv](actions.csv), per step [labels.csv](labels.csv).\n");
    let _ = writeln!(m, "## Cooperative actions (Fig. 6)\n");
    for p in &a.coop {
        let suffix = pair_suffix(game, p.pair);
        if !suffix.is_empty() {
            let _ = writeln!(m, "### {}\n", pair_name(game, p));
        }
        let _ = writeln!(m, "![cooperative actions](figures/coop_heatmap{suffix}.png)\n");
        let _ = writeln!(m, "| cooperative action | steps |\n|---|---|");
        let mut top = coop_pairs(p);
        top.sort_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(&y.0)));
        for (name, c) in top.iter().take(5) {
            let _ = writeln!(m, "| {name} | {c} |");
        }
        let _ = writeln!(
            m,
            "\nSteps of captured games with no cooperative action (a pursuer idle or invalid): {}. All 21: [coop_pairs{suffix}.csv](coop_pairs{suffix}.csv); per step [coop{suffix}.csv](coop{suffix}.csv); figure [PNG](figures/coop_heatmap{suffix}.png), [SVG](figures/coop_heatmap{suffix}.svg).\n",
            p.no_coop_steps
        );
    }
    if a.coop.is_empty() {
        let _ = writeln!(m, "One pursuer: no pair of pursuers, so no cooperative actions.\n");
    }
    let _ = writeln!(
        m,
        "## Behaviours (Table 3)\n\n| behaviour | occurrences | games | main actions | main cooperative actions |\n|---|---|---|---|---|"
    );
    for row in &a.behaviours {
        let mut acts: Vec<(u64, &str)> =
            Action::ALL.iter().map(|x| (row.actions[x.index()], x.name())).filter(|p| p.0 > 0).collect();
        acts.sort_by_key(|x| std::cmp::Reverse(x.0));
        let acts: Vec<String> = acts.iter().take(3).map(|(c, n)| format!("{n} {c}")).collect();
        let coop: Vec<String> = row.top_coop.iter().map(|(n, c)| format!("{n} {c}")).collect();
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} |",
            row.behaviour,
            row.instances,
            row.games,
            acts.join(", "),
            coop.join(", ")
        );
    }
    let _ = writeln!(
        m,
        "\nEvery occurrence: [spans.csv](spans.csv); thresholds in the configuration (`analysis.behaviours`).\n"
    );
    match &a.clustering {
        None => {
            let _ =
                writeln!(m, "## Clustering\n\nSkipped: {}.", a.clustering_skipped.as_deref().unwrap_or("-"));
        }
        Some(c) => {
            let outliers = c.outliers.iter().filter(|&&o| o).count();
            let _ = writeln!(
                m,
                "## Clustering (Figs. 7-8)\n\n{} {} games, `{}` features ({} dimensions, {} of them varying), K-means with {}, {} restarts. Elbow knee (Kneedle): {}; K used: {}. Outliers removed before the final fit: {} (farther than mean + {} std from their centroid).\n",
                c.games.len(),
                if config.captured_only { "captured" } else { "" },
                config.features.name(),
                c.features.ncols(),
                c.varying_columns,
                init_name(config.init),
                config.restarts,
                c.knee.map_or("none".into(), |k| k.to_string()),
                c.k,
                outliers,
                config.outlier_std
            );
            let _ = writeln!(m, "![elbow](figures/elbow.png)\n\n![t-SNE](figures/tsne.png)\n");
            let _ = writeln!(
                m,
                "| method | silhouette | Davies-Bouldin | Calinski-Harabasz |\n|---|---|---|---|"
            );
            for (name, s) in [
                ("K-means", Some(&c.kmeans_scores)),
                (&*format!("Gaussian mixture (PCA {})", config.pca_dims), c.gmm_scores.as_ref()),
            ] {
                match s {
                    Some(s) => {
                        let _ = writeln!(
                            m,
                            "| {name} | {:.3} | {:.3} | {:.1} |",
                            s.silhouette, s.davies_bouldin, s.calinski_harabasz
                        );
                    }
                    None => {
                        let _ = writeln!(m, "| {name} | - | - | - |");
                    }
                }
            }
            for (what, why) in [("The mixture", &c.mixture_skipped), ("The t-SNE embedding", &c.tsne_skipped)]
            {
                if let Some(why) = why {
                    let _ = writeln!(
                        m,
                        "\n{what} was skipped ({why}); K-means, K and the strategies do not depend on it."
                    );
                }
            }
            let ari = c.ari_kmeans_gmm.map_or("- (no mixture)".to_owned(), |a| format!("{a:.3}"));
            let _ = writeln!(
                m,
                "\nAdjusted Rand index, K-means against the mixture: {ari}. On the inliers at K = {k}, the other initialisation ({other}) gives SSE {sse_other:.1} against {sse:.1}, adjusted Rand index {ari_inits:.3}. Tables: [elbow.csv](elbow.csv), [clusters.csv](clusters.csv), [features.csv](features.csv).\n",
                other = init_name(match config.init {
                    crate::cluster::Init::Random => crate::cluster::Init::KmeansPlusPlus,
                    crate::cluster::Init::KmeansPlusPlus => crate::cluster::Init::Random,
                }),
                k = c.k,
                sse_other = c.sse_other_init,
                sse = c.sse_inliers,
                ari_inits = c.ari_inits
            );
            let three = game.dims() == 3;
            let _ = writeln!(
                m,
                "## Strategies (Table 4, Figs. 9-13)\n\n| # | strategy | games | success | corner | {} | interior | lazy | same side | mean steps | typical start |\n|---|---|---|---|---|---|---|---|---|---|---|{}",
                if three { "edge | face" } else { "boundary" },
                if three { "---|" } else { "" }
            );
            for s in &c.strategies {
                let t = &s.traits;
                let partly = match (t.edge, t.face) {
                    (Some(e), Some(f)) => format!("{} | {}", pct(e), pct(f)),
                    _ => pct(t.boundary),
                };
                let _ = writeln!(
                    m,
                    "| {} | {}{} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {} |",
                    s.cluster + 1,
                    s.name,
                    if s.paper_name { "" } else { " (ours)" },
                    t.games,
                    pct(t.success),
                    pct(t.corner),
                    partly,
                    pct(t.interior),
                    pct(t.lazy),
                    pct(t.same_side),
                    t.mean_steps,
                    t.typical_start
                );
            }
            let _ = writeln!(
                m,
                "\nNames come from the clusters' measured traits (see `pursuit_analysis::strategies`); \"(ours)\" marks a cluster that fits none of the paper's four. Table: [strategies.csv](strategies.csv).\n\n![panels](figures/panels.png)\n"
            );
            for (k, g) in c.representatives.iter().enumerate() {
                if g.is_some() {
                    let _ = writeln!(m, "![strategy {}](figures/strategy-{}.png)\n", k + 1, k + 1);
                }
            }
        }
    }
    let _ = writeln!(m, "## Figures\n");
    let mut names: Vec<String> =
        a.coop.iter().map(|p| format!("coop_heatmap{}", pair_suffix(game, p.pair))).collect();
    if a.clustering.is_some() {
        names.extend(["elbow", "tsne", "panels"].map(str::to_owned));
    }
    for n in names {
        let _ = writeln!(m, "- {n}: [PNG](figures/{n}.png), [SVG](figures/{n}.svg)");
    }
    if let Some(c) = &a.clustering {
        for (k, g) in c.representatives.iter().enumerate() {
            if g.is_some() {
                let _ = writeln!(
                    m,
                    "- strategy {0}: [PNG](figures/strategy-{0}.png), [SVG](figures/strategy-{0}.svg)",
                    k + 1
                );
            }
        }
    }
    let _ =
        writeln!(m, "\nConfiguration (the `[analysis]` table, as JSON):\n\n```json\n{}```", json_of(config));
    m
}

fn init_name(init: crate::cluster::Init) -> &'static str {
    match init {
        crate::cluster::Init::Random => "random initial centroids",
        crate::cluster::Init::KmeansPlusPlus => "k-means++",
    }
}

fn json_of(config: &AnalysisConfig) -> String {
    serde_json::to_string_pretty(config).map(|v| v + "\n").unwrap_or_default()
}
