//! `summary.json`: the outcome statistics of a set of games.

use crate::config::GameConfig;
use crate::game::CaptureLocation;
use crate::record::GameRecord;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Captures per location.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocationCounts {
    /// Captures with two perpendicular blocked neighbours.
    pub corner: usize,
    /// Captures with some other blocked neighbour.
    pub boundary: usize,
    /// Captures with no blocked neighbour.
    pub interior: usize,
}

/// Outcome statistics of a set of games.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// Number of games.
    pub games: usize,
    /// Games that ended in capture.
    pub captured: usize,
    /// `captured / games` (0 for an empty set).
    pub success_rate: f64,
    /// Mean rounds to capture over the captured games; `null` if none.
    pub mean_capture_steps: Option<f64>,
    /// Median rounds to capture over the captured games; `null` if none.
    pub median_capture_steps: Option<f64>,
    /// Where the captures happened.
    pub capture_locations: LocationCounts,
    /// Captures per pursuer id (`pursuer_0`, ...), every pursuer listed.
    pub capturers: BTreeMap<String, usize>,
}

impl Summary {
    /// The statistics of `games` played under `config`.
    pub fn of(config: &GameConfig, games: &[GameRecord]) -> Self {
        let mut s = SummaryBuilder::new(config);
        for g in games {
            s.add(g);
        }
        s.finish()
    }
}

/// [`Summary`] accumulated game by game, so a set of games can be summarised as it streams to
/// disk: capture times are counted per number of rounds, which gives the exact median.
#[derive(Clone, Debug)]
pub(crate) struct SummaryBuilder {
    games: usize,
    /// `by_steps[t]`: captures after `t` rounds.
    by_steps: Vec<usize>,
    locations: LocationCounts,
    capturers: BTreeMap<String, usize>,
}

impl SummaryBuilder {
    pub(crate) fn new(config: &GameConfig) -> Self {
        Self {
            games: 0,
            by_steps: Vec::new(),
            locations: LocationCounts::default(),
            capturers: (0..config.n_pursuers).map(|i| (format!("pursuer_{i}"), 0)).collect(),
        }
    }

    pub(crate) fn add(&mut self, g: &GameRecord) {
        self.games += 1;
        if !g.outcome.captured {
            return;
        }
        let t = g.outcome.steps as usize;
        if self.by_steps.len() <= t {
            self.by_steps.resize(t + 1, 0);
        }
        self.by_steps[t] += 1;
        match g.outcome.capture_location {
            Some(CaptureLocation::Corner) => self.locations.corner += 1,
            Some(CaptureLocation::Boundary) => self.locations.boundary += 1,
            Some(CaptureLocation::Interior) => self.locations.interior += 1,
            None => {}
        }
        if let Some(c) = g.outcome.capturer {
            *self.capturers.entry(format!("pursuer_{c}")).or_default() += 1;
        }
    }

    /// The `k`-th smallest capture time (0-based).
    fn kth(&self, k: usize) -> f64 {
        let mut seen = 0;
        for (t, &c) in self.by_steps.iter().enumerate() {
            seen += c;
            if seen > k {
                return t as f64;
            }
        }
        unreachable!("k is below the number of captures")
    }

    pub(crate) fn finish(self) -> Summary {
        let n: usize = self.by_steps.iter().sum();
        // An exact integer sum (far below 2^53), so the mean is the same as summing floats.
        let total: u64 = self.by_steps.iter().enumerate().map(|(t, &c)| t as u64 * c as u64).sum();
        let mean = (n > 0).then(|| total as f64 / n as f64);
        let median = (n > 0).then(|| {
            if n % 2 == 1 { self.kth(n / 2) } else { (self.kth(n / 2 - 1) + self.kth(n / 2)) / 2.0 }
        });
        Summary {
            games: self.games,
            captured: n,
            success_rate: if self.games == 0 { 0.0 } else { n as f64 / self.games as f64 },
            mean_capture_steps: mean,
            median_capture_steps: median,
            capture_locations: self.locations,
            capturers: self.capturers,
        }
    }
}
