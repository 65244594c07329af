//! Behaviours: organised sequences of actions (Definition 2; Table 3; Figs. 10-15), found in a
//! pursuer's label sequence or in the evader's path. Thresholds are settings
//! ([`BehaviourConfig`]).
//!
//! | behaviour | agent | detected as | example label run |
//! |---|---|---|---|
//! | serpentine movement | pursuer | drive and intercept alternating, no label twice in a row, at least `serpentine_min` steps | `drive intercept drive intercept` |
//! | parallel approach | pursuer | at least `parallel_min` consecutive intercepts | `intercept intercept intercept` |
//! | vertical approach | pursuer | at least `vertical_min` consecutive chase or engage | `chase chase engage` |
//! | ladder-like motion | pursuer | `intercept^m drive^n intercept^f`, `m, n, f >= 1`, some run at least `ladder_run` | `intercept intercept drive intercept` |
//! | lazy pursuit | pursuer | the lazy flag of [`crate::labels`] (more than `lazy_steps` slack steps) | - |
//! | boundary shuttling | evader | on boundary cells, at least `shuttle_reversals` reversals of its direction along the boundary in one stretch | `left left right right left` along a wall |
//! | confined wandering | evader | once first on a corner cell, it visits at most `confined_cells` cells for at least `confined_steps` steps until the end | Fig. 15c |
//!
//! Why they matter: serpentine and ladder-like motions press the evader step by step; parallel
//! and vertical approaches are long straight pursuits; lazy pursuit is social loafing under a
//! shared reward (Fig. 15a), which individual rewards remove (Fig. 14); the evader's shuttling
//! and confined wandering show it trapped against the boundary (Figs. 15b-c).

use crate::taxonomy::Action;
use pursuit_env::{Game, GameRecord, Pos};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Behaviour thresholds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BehaviourConfig {
    /// Shortest serpentine run. Default 4.
    pub serpentine_min: usize,
    /// Shortest run of intercepts for a parallel approach. Default 3.
    pub parallel_min: usize,
    /// Shortest run of chase/engage for a vertical approach. Default 3.
    pub vertical_min: usize,
    /// In a ladder, some run must be at least this long. Default 2.
    pub ladder_run: usize,
    /// Reversals along a boundary for shuttling. Default 2.
    pub shuttle_reversals: usize,
    /// Most distinct cells of confined wandering. Default 4.
    pub confined_cells: usize,
    /// Fewest steps of confined wandering. Default 4.
    pub confined_steps: usize,
}

impl Default for BehaviourConfig {
    fn default() -> Self {
        Self {
            serpentine_min: 4,
            parallel_min: 3,
            vertical_min: 3,
            ladder_run: 2,
            shuttle_reversals: 2,
            confined_cells: 4,
            confined_steps: 4,
        }
    }
}

/// A behaviour kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Behaviour {
    /// Drive and intercept alternating.
    Serpentine,
    /// Consecutive intercepts.
    ParallelApproach,
    /// Consecutive chase or engage.
    VerticalApproach,
    /// Intercept, drive, intercept runs.
    LadderLike,
    /// Lazy pursuit.
    Lazy,
    /// The evader shuttling along a boundary.
    BoundaryShuttling,
    /// The evader wandering in a small area once cornered.
    ConfinedWandering,
}

impl Behaviour {
    /// Every behaviour, in table order.
    pub const ALL: [Behaviour; 7] = [
        Behaviour::Serpentine,
        Behaviour::ParallelApproach,
        Behaviour::VerticalApproach,
        Behaviour::LadderLike,
        Behaviour::Lazy,
        Behaviour::BoundaryShuttling,
        Behaviour::ConfinedWandering,
    ];

    /// The pursuers' behaviours (Table 3), in table order; the others are the evader's.
    pub const PURSUERS: [Behaviour; 5] = [
        Behaviour::Serpentine,
        Behaviour::ParallelApproach,
        Behaviour::VerticalApproach,
        Behaviour::LadderLike,
        Behaviour::Lazy,
    ];

    /// The name used in tables.
    pub const fn name(self) -> &'static str {
        match self {
            Behaviour::Serpentine => "serpentine movement",
            Behaviour::ParallelApproach => "parallel approach",
            Behaviour::VerticalApproach => "vertical approach",
            Behaviour::LadderLike => "ladder-like motion",
            Behaviour::Lazy => "lazy pursuit",
            Behaviour::BoundaryShuttling => "boundary shuttling",
            Behaviour::ConfinedWandering => "confined wandering",
        }
    }
}

impl fmt::Display for Behaviour {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One occurrence: `agent` showed `behaviour` over steps `start..end`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Span {
    /// The behaviour.
    pub behaviour: Behaviour,
    /// Agent index (pursuers, then the evader).
    pub agent: usize,
    /// First step.
    pub start: usize,
    /// One past the last step.
    pub end: usize,
}

/// Maximal runs of `labels` where `keep(prev, label)` holds between neighbours and every label
/// passes `member`, at least `min` long.
fn runs(
    labels: &[Action],
    min: usize,
    member: impl Fn(Action) -> bool,
    chain: impl Fn(Action, Action) -> bool,
) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < labels.len() {
        if !member(labels[start]) {
            start += 1;
            continue;
        }
        let mut end = start + 1;
        while end < labels.len() && member(labels[end]) && chain(labels[end - 1], labels[end]) {
            end += 1;
        }
        if end - start >= min {
            out.push((start, end));
        }
        start = end;
    }
    out
}

/// The behaviours in one pursuer's label sequence (without lazy pursuit, which is per game).
pub fn pursuer_behaviours(labels: &[Action], agent: usize, config: &BehaviourConfig) -> Vec<Span> {
    use Action::{Chase, Drive, Engage, Intercept};
    let span = |behaviour, (start, end)| Span { behaviour, agent, start, end };
    let mut out = Vec::new();
    for r in runs(labels, config.serpentine_min, |a| a == Drive || a == Intercept, |a, b| a != b) {
        out.push(span(Behaviour::Serpentine, r));
    }
    for r in runs(labels, config.parallel_min, |a| a == Intercept, |_, _| true) {
        out.push(span(Behaviour::ParallelApproach, r));
    }
    for r in runs(labels, config.vertical_min, |a| a == Chase || a == Engage, |_, _| true) {
        out.push(span(Behaviour::VerticalApproach, r));
    }
    // Ladder: consecutive runs intercept^m drive^n intercept^f with some run >= ladder_run.
    let blocks = runs(labels, 1, |_| true, |a, b| a == b);
    for w in blocks.windows(3) {
        let kinds = [labels[w[0].0], labels[w[1].0], labels[w[2].0]];
        let longest = w.iter().map(|(s, e)| e - s).max().unwrap_or(0);
        if kinds == [Intercept, Drive, Intercept] && longest >= config.ladder_run {
            out.push(span(Behaviour::LadderLike, (w[0].0, w[2].1)));
        }
    }
    out.sort_by_key(|s| (s.start, s.behaviour));
    out
}

/// The evader's behaviours in one game.
pub fn evader_behaviours(game: &Game, record: &GameRecord, config: &BehaviourConfig) -> Vec<Span> {
    let ev = game.evader();
    let path: Vec<Pos> = record.path(ev).collect();
    let on_boundary = |p: Pos| game.moves()[1..].iter().any(|&m| !game.is_free(p.offset(m)));
    let mut out = Vec::new();
    // Shuttling: stretches of moves between boundary cells; count reversals within each.
    let mut t = 0;
    while t + 1 < path.len() {
        if !(on_boundary(path[t]) && on_boundary(path[t + 1])) {
            t += 1;
            continue;
        }
        let start = t;
        let mut last: Option<[i32; 3]> = None;
        let mut reversals = 0;
        while t + 1 < path.len() && on_boundary(path[t]) && on_boundary(path[t + 1]) {
            let (a, b) = (path[t], path[t + 1]);
            let d = [b.x - a.x, b.y - a.y, b.z - a.z];
            if d != [0, 0, 0] {
                if let Some(l) = last
                    && (l[0] * d[0] + l[1] * d[1] + l[2] * d[2]) < 0
                {
                    reversals += 1;
                }
                last = Some(d);
            }
            t += 1;
        }
        if reversals >= config.shuttle_reversals {
            out.push(Span { behaviour: Behaviour::BoundaryShuttling, agent: ev, start, end: t });
        }
    }
    // Confined wandering once cornered.
    let corner = |p: Pos| game.capture_location(p) == pursuit_env::CaptureLocation::Corner;
    if let Some(t0) = path.iter().position(|&p| corner(p)) {
        let mut cells: Vec<Pos> = path[t0..].to_vec();
        cells.sort();
        cells.dedup();
        let steps = path.len() - 1 - t0;
        if cells.len() <= config.confined_cells && steps >= config.confined_steps {
            out.push(Span {
                behaviour: Behaviour::ConfinedWandering,
                agent: ev,
                start: t0,
                end: path.len() - 1,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use Action::*;

    fn kinds(labels: &[Action]) -> Vec<(Behaviour, usize, usize)> {
        pursuer_behaviours(labels, 0, &BehaviourConfig::default())
            .into_iter()
            .map(|s| (s.behaviour, s.start, s.end))
            .collect()
    }

    #[test]
    fn serpentine_needs_four_alternating_steps() {
        assert_eq!(
            kinds(&[Chase, Drive, Intercept, Drive, Intercept, Chase]),
            vec![(Behaviour::Serpentine, 1, 5)]
        );
        assert!(kinds(&[Drive, Intercept, Drive]).is_empty());
        // A repeated label breaks the alternation.
        assert!(
            !kinds(&[Drive, Intercept, Intercept, Drive, Intercept])
                .iter()
                .any(|k| k.0 == Behaviour::Serpentine)
        );
    }

    #[test]
    fn parallel_and_vertical_approaches() {
        assert_eq!(kinds(&[Intercept, Intercept, Intercept]), vec![(Behaviour::ParallelApproach, 0, 3)]);
        assert_eq!(kinds(&[Drive, Chase, Engage, Chase]), vec![(Behaviour::VerticalApproach, 1, 4)]);
        assert!(kinds(&[Chase, Chase, Drive]).is_empty());
    }

    #[test]
    fn ladder_needs_intercept_drive_intercept_with_a_long_run() {
        assert_eq!(kinds(&[Intercept, Intercept, Drive, Intercept]), vec![(Behaviour::LadderLike, 0, 4)]);
        // All runs of length 1: that is serpentine-like, not a ladder.
        assert!(!kinds(&[Intercept, Drive, Intercept]).iter().any(|k| k.0 == Behaviour::LadderLike));
        let k = kinds(&[Intercept, Drive, Drive, Drive, Intercept]);
        assert!(k.contains(&(Behaviour::LadderLike, 0, 5)), "{k:?}");
    }
}
