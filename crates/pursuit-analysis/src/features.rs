//! Per-game feature vectors for clustering (SPEC section 6). Pursuers are interchangeable, so
//! they are put in a canonical order first: the capturer, then the others by index.
//!
//! | set | per game | dimensions (paper's game) |
//! |---|---|---|
//! | `sequence` (the paper's) | per step: one-hot single action of each pursuer (8 labels) and one-hot evader move (5; 7 in 3-D), zero-padded to `max_steps` | `50 x (8 + 8 + 5) = 1050` |
//! | `histogram` | each pursuer's label shares (8 each), the evader's move shares (5; 7 in 3-D), each pair of pursuers' cooperative action shares (21 each, pairs in [`crate::labels::pursuer_pairs`] order), game length / `max_steps`, capture location one-hot (corner, boundary, interior, escaped; in 3-D corner, edge, face, interior, escaped) | `8 + 8 + 5 + 21 + 1 + 4 = 47` |
//!
//! `sequence` keeps the order of actions, as the paper's `x_i = [a_P1, a_P2, a_E]`; `histogram`
//! is order-free and much smaller, so it clusters games by their mix of actions.

use crate::labels::GameLabels;
use crate::taxonomy::coop_names;
use ndarray::Array2;
use pursuit_env::{Game, GameRecord};
use serde::{Deserialize, Serialize};

/// A named feature set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeatureSet {
    /// One-hot labels and evader moves per step, zero-padded (the paper's).
    Sequence,
    /// Shares of labels, moves and cooperative actions, length and capture location.
    Histogram,
}

impl FeatureSet {
    /// The name used in configuration and reports.
    pub const fn name(self) -> &'static str {
        match self {
            FeatureSet::Sequence => "sequence",
            FeatureSet::Histogram => "histogram",
        }
    }
}

/// The pursuers in canonical order: the capturer first, then the others by index.
pub fn canonical_pursuers(game: &Game, record: &GameRecord) -> Vec<usize> {
    let first = record.outcome.capturer.unwrap_or(0);
    std::iter::once(first).chain((0..game.n_pursuers()).filter(|&k| k != first)).collect()
}

/// The feature matrix `[games, dimensions]` of `set`.
pub fn features(set: FeatureSet, game: &Game, records: &[GameRecord], labels: &[GameLabels]) -> Array2<f64> {
    let n = game.n_pursuers();
    let max = game.config().max_steps as usize;
    let ev = game.evader();
    let moves = game.n_moves();
    let per_step = 8 * n + moves;
    let coop = coop_names();
    let pairs = n * n.saturating_sub(1) / 2;
    let locations = game.capture_locations();
    let dims = match set {
        FeatureSet::Sequence => max * per_step,
        FeatureSet::Histogram => 8 * n + moves + coop.len() * pairs + 1 + locations.len() + 1,
    };
    let mut x = Array2::<f64>::zeros((records.len(), dims));
    for (g, (record, lab)) in records.iter().zip(labels).enumerate() {
        let order = canonical_pursuers(game, record);
        let steps = record.steps();
        let mut row = x.row_mut(g);
        match set {
            FeatureSet::Sequence => {
                for t in 0..steps.min(max) {
                    let base = t * per_step;
                    for (slot, &k) in order.iter().enumerate() {
                        row[base + 8 * slot + lab.actions[t][k].index()] = 1.0;
                    }
                    row[base + 8 * n + record.moves_at(t)[ev].index()] = 1.0;
                }
            }
            FeatureSet::Histogram => {
                let w = if steps > 0 { 1.0 / steps as f64 } else { 0.0 };
                for t in 0..steps {
                    for (slot, &k) in order.iter().enumerate() {
                        row[8 * slot + lab.actions[t][k].index()] += w;
                    }
                    row[8 * n + record.moves_at(t)[ev].index()] += w;
                    for (p, c) in lab.coop[t].iter().enumerate() {
                        if let Some(c) = c {
                            let i = coop.iter().position(|name| name == c).expect("a known name");
                            row[8 * n + moves + coop.len() * p + i] += w;
                        }
                    }
                }
                let base = 8 * n + moves + coop.len() * pairs;
                row[base] = steps as f64 / max as f64;
                // The game's locations in file order, then escaped.
                let loc = record
                    .outcome
                    .capture_location
                    .and_then(|l| locations.iter().position(|&x| x == l))
                    .unwrap_or(locations.len());
                row[base + 1 + loc] = 1.0;
            }
        }
    }
    x
}
