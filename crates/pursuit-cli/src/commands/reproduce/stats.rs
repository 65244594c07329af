//! The numbers the report computes from the outputs it reads (everything else it quotes).

use super::results::Results;
use pursuit_analysis::strategies::Strategy;
use std::collections::BTreeMap;

/// The test games' capture times against the exact optimum from the same starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct VersusOptimum {
    /// Mean `V+` of the starts of the captured games.
    pub(crate) mean_v_upper: f64,
    /// Mean capture time / `V+`.
    pub(crate) mean_ratio: f64,
    /// The largest capture time / `V+`.
    pub(crate) worst_ratio: f64,
}

impl VersusOptimum {
    /// Over the captured test games whose start has a finite, positive `V+` in the
    /// exploitability run (which replays the test starts; joined by game index).
    pub(crate) fn of(r: &Results) -> Option<Self> {
        let report = r.exploit_pursuers()?;
        let v_upper: BTreeMap<usize, u16> =
            report.starts.iter().filter_map(|s| s.v_upper.map(|v| (s.game, v))).collect();
        let ratios: Vec<(f64, f64)> = r
            .games
            .games
            .iter()
            .enumerate()
            .filter(|(_, g)| g.outcome.captured)
            .filter_map(|(i, g)| {
                let v = f64::from(*v_upper.get(&i)?);
                (v > 0.0).then(|| (v, f64::from(g.outcome.steps) / v))
            })
            .collect();
        if ratios.is_empty() {
            return None;
        }
        let n = ratios.len() as f64;
        Some(Self {
            mean_v_upper: ratios.iter().map(|r| r.0).sum::<f64>() / n,
            mean_ratio: ratios.iter().map(|r| r.1).sum::<f64>() / n,
            worst_ratio: ratios.iter().map(|r| r.1).fold(0.0, f64::max),
        })
    }

    /// What the mean and the worst say, in words, from their values (V+ bounds the capture
    /// time of optimal pursuers against any evader, so a ratio below 1 comes from an evader
    /// that is not optimal, one above 1 from pursuers that are not).
    pub(crate) fn reading(&self) -> String {
        let mut parts = Vec::new();
        if self.mean_ratio < 1.0 {
            parts.push(
                "a mean below 1: the co-trained evader is caught sooner than an optimal evader would be",
            );
        }
        if self.worst_ratio > 1.0 {
            parts.push(
                "a worst above 1: from some starts the pursuers take longer than the optimum guarantees",
            );
        }
        if parts.is_empty() { String::new() } else { format!(" ({})", parts.join("; ")) }
    }
}

/// Per test game, whether a pursuer was lazy in it.
pub(crate) fn lazy_by_game(r: &Results) -> BTreeMap<usize, bool> {
    let mut by_game = BTreeMap::new();
    for row in &r.lazy {
        *by_game.entry(row.game).or_insert(false) |= row.lazy;
    }
    by_game
}

/// The strategy with the highest share of games with a lazy pursuer, if any has one.
pub(crate) fn laziest(strategies: &[Strategy]) -> Option<&Strategy> {
    strategies.iter().max_by(|a, b| a.traits.lazy.total_cmp(&b.traits.lazy)).filter(|s| s.traits.lazy > 0.0)
}

/// Fig. 14's comparison of two experiments' test games from the same starts, by lazy pursuers.
pub(crate) struct LazyComparison {
    /// Games compared (the first `games` of both).
    pub(crate) games: usize,
    /// Whether the two sets start from identical positions.
    pub(crate) same_starts: bool,
    /// Per game: lazy in the first, lazy in the second.
    pub(crate) lazy: Vec<(bool, bool)>,
}

impl LazyComparison {
    pub(crate) fn of(a: &Results, b: &Results) -> Self {
        let (la, lb) = (lazy_by_game(a), lazy_by_game(b));
        let (sa, sb) = (&a.games.games, &b.games.games);
        let games = sa.len().min(sb.len());
        let same_starts =
            sa.len() == sb.len() && sa.iter().zip(sb).all(|(x, y)| x.positions_at(0) == y.positions_at(0));
        let lazy = (0..games)
            .map(|g| (la.get(&g).copied().unwrap_or(false), lb.get(&g).copied().unwrap_or(false)))
            .collect();
        Self { games, same_starts, lazy }
    }

    /// Games for which `f(lazy in the first, lazy in the second)` holds.
    pub(crate) fn count(&self, f: impl Fn(bool, bool) -> bool) -> usize {
        self.lazy.iter().filter(|(a, b)| f(*a, *b)).count()
    }

    /// The first `n` games with a lazy pursuer under the first reward mode only.
    pub(crate) fn only_first(&self, n: usize) -> Vec<usize> {
        (0..self.games).filter(|&g| self.lazy[g].0 && !self.lazy[g].1).take(n).collect()
    }
}
