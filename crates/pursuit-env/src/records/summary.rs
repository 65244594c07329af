//! `summary.json`: the outcome statistics of a set of games.

use crate::config::GameConfig;
use crate::game::CaptureLocation;
use crate::record::GameRecord;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Captures per location (SPEC sections 4 and 10). A 2-D game counts `corner`, `boundary` and
/// `interior`; a 3-D game counts `corner`, `edge`, `face` and `interior` (its `boundary` is 0),
/// and only a 3-D game writes `edge` and `face`, so a 2-D summary keeps its bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocationCounts {
    /// Captures blocked along every axis (2-D: two perpendicular blocked neighbours).
    pub corner: usize,
    /// 3-D: captures blocked along two of the three axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge: Option<usize>,
    /// 3-D: captures blocked along one axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face: Option<usize>,
    /// 2-D: captures with some other blocked neighbour.
    pub boundary: usize,
    /// Captures with no blocked neighbour.
    pub interior: usize,
}

impl LocationCounts {
    /// No captures yet, for a game in `dims` dimensions.
    pub fn empty(dims: usize) -> Self {
        let three = (dims == 3).then_some(0);
        Self { edge: three, face: three, ..Self::default() }
    }

    /// The captures at `location`.
    pub fn count(&self, location: CaptureLocation) -> usize {
        match location {
            CaptureLocation::Corner => self.corner,
            CaptureLocation::Edge => self.edge.unwrap_or(0),
            CaptureLocation::Face => self.face.unwrap_or(0),
            CaptureLocation::Boundary => self.boundary,
            CaptureLocation::Interior => self.interior,
        }
    }

    /// The locations these counts are of, in file order: 3-D's four when `edge` is present,
    /// else 2-D's three.
    pub fn locations(&self) -> &'static [CaptureLocation] {
        CaptureLocation::of_dims(if self.edge.is_some() { 3 } else { 2 })
    }

    /// Every capture counted.
    pub fn total(&self) -> usize {
        self.locations().iter().map(|&l| self.count(l)).sum()
    }

    /// In words, in file order: `corner 1, boundary 4, interior 20` (3-D:
    /// `corner 1, edge 2, face 3, interior 20`).
    pub fn describe(&self) -> String {
        let parts: Vec<String> =
            self.locations().iter().map(|&l| format!("{} {}", l.name(), self.count(l))).collect();
        parts.join(", ")
    }

    /// Counts one capture at `location`.
    fn add(&mut self, location: CaptureLocation) {
        match location {
            CaptureLocation::Corner => self.corner += 1,
            CaptureLocation::Edge => *self.edge.get_or_insert(0) += 1,
            CaptureLocation::Face => *self.face.get_or_insert(0) += 1,
            CaptureLocation::Boundary => self.boundary += 1,
            CaptureLocation::Interior => self.interior += 1,
        }
    }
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
            locations: LocationCounts::empty(if config.depth > 1 { 3 } else { 2 }),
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
        if let Some(location) = g.outcome.capture_location {
            self.locations.add(location);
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
