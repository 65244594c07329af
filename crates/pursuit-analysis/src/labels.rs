//! Labelling games step by step: each pursuer's single action, the pursuers' cooperative
//! action, the lazy flag per pursuer, and the capture location (SPEC sections 4-6).

use crate::taxonomy::{Action, classify_d, coop_name};
use pursuit_env::{CaptureLocation, Game, GameRecord, Pos};

/// Labelling settings. The single actions are computed exactly in integers
/// ([`crate::taxonomy::classify_d`], in 2-D and 3-D alike), so SPEC's equality tolerance is not needed here; the float
/// form with a tolerance, [`crate::taxonomy::classify_float`], is kept and tested against it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LabelConfig {
    /// A pursuer is lazy in a game when it has more than this many steps in which it stays or
    /// moves away from the evader (its move increases its L1 distance to the evader's cell at
    /// `t`). Default 5 (Fig. 15a).
    pub lazy_steps: usize,
}

impl Default for LabelConfig {
    fn default() -> Self {
        Self { lazy_steps: 5 }
    }
}

/// The labels of one game.
#[derive(Clone, Debug, PartialEq)]
pub struct GameLabels {
    /// `actions[t][k]`: pursuer `k`'s single action at step `t` (`0..steps`).
    pub actions: Vec<Vec<Action>>,
    /// `coop[t][p]`: the cooperative action of pair `p` of [`pursuer_pairs`] at step `t`, if
    /// both of its pursuers pursued (one pair, pursuers 0 and 1, in the paper's game).
    pub coop: Vec<Vec<Option<&'static str>>>,
    /// Steps in which each pursuer stayed or moved away from the evader.
    pub slack_steps: Vec<usize>,
    /// Whether each pursuer was lazy.
    pub lazy: Vec<bool>,
    /// Where the evader was captured, if it was.
    pub capture_location: Option<CaptureLocation>,
}

fn delta(a: Pos, b: Pos) -> [i32; 3] {
    [b.x - a.x, b.y - a.y, b.z - a.z]
}

/// The evader's heading at every step, `[x, y, z]` (`z` 0 in 2-D): its velocity, or the most
/// recent non-zero one, or before it has moved the first future non-zero one, or `+y` if it
/// never moves.
pub fn evader_headings(record: &GameRecord, evader: usize) -> Vec<[i32; 3]> {
    let steps = record.steps();
    let v: Vec<[i32; 3]> = (0..steps)
        .map(|t| delta(record.positions_at(t)[evader], record.positions_at(t + 1)[evader]))
        .collect();
    let first = v.iter().copied().find(|&d| d != [0, 0, 0]).unwrap_or([0, 1, 0]);
    let mut last = first;
    v.into_iter()
        .map(|d| {
            if d != [0, 0, 0] {
                last = d;
            }
            last
        })
        .collect()
}

/// Every pair of pursuers `(a, b)`, `a < b`, in order: `(0, 1), (0, 2), ..., (n - 2, n - 1)`.
/// Cooperative actions (SPEC section 5) are labelled, counted and drawn per pair.
pub fn pursuer_pairs(n: usize) -> Vec<(usize, usize)> {
    (0..n).flat_map(|a| (a + 1..n).map(move |b| (a, b))).collect()
}

/// Labels one game.
pub fn label_game(game: &Game, record: &GameRecord, config: &LabelConfig) -> GameLabels {
    let n = game.n_pursuers();
    let ev = game.evader();
    let steps = record.steps();
    let headings = evader_headings(record, ev);
    let mut actions = Vec::with_capacity(steps);
    let mut slack = vec![0usize; n];
    for t in 0..steps {
        let (now, next) = (record.positions_at(t), record.positions_at(t + 1));
        let e = now[ev];
        let row: Vec<Action> =
            (0..n).map(|k| classify_d(now[k], delta(now[k], next[k]), e, headings[t])).collect();
        for k in 0..n {
            if next[k] == now[k] || next[k].l1(e) > now[k].l1(e) {
                slack[k] += 1;
            }
        }
        actions.push(row);
    }
    let pairs = pursuer_pairs(n);
    let coop =
        actions.iter().map(|row| pairs.iter().map(|&(a, b)| coop_name(row[a], row[b])).collect()).collect();
    GameLabels {
        actions,
        coop,
        lazy: slack.iter().map(|&s| s > config.lazy_steps).collect(),
        slack_steps: slack,
        capture_location: record.outcome.capture_location,
    }
}
