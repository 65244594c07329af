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
        let mut steps: Vec<u32> = Vec::new();
        let mut locations = LocationCounts::default();
        let mut capturers: BTreeMap<String, usize> =
            (0..config.n_pursuers).map(|i| (format!("pursuer_{i}"), 0)).collect();
        for g in games.iter().filter(|g| g.outcome.captured) {
            steps.push(g.outcome.steps);
            match g.outcome.capture_location {
                Some(CaptureLocation::Corner) => locations.corner += 1,
                Some(CaptureLocation::Boundary) => locations.boundary += 1,
                Some(CaptureLocation::Interior) => locations.interior += 1,
                None => {}
            }
            if let Some(c) = g.outcome.capturer {
                *capturers.entry(format!("pursuer_{c}")).or_default() += 1;
            }
        }
        steps.sort_unstable();
        let n = steps.len();
        let mean = (n > 0).then(|| steps.iter().map(|&s| f64::from(s)).sum::<f64>() / n as f64);
        let median = (n > 0).then(|| {
            if n % 2 == 1 {
                f64::from(steps[n / 2])
            } else {
                (f64::from(steps[n / 2 - 1]) + f64::from(steps[n / 2])) / 2.0
            }
        });
        Self {
            games: games.len(),
            captured: n,
            success_rate: if games.is_empty() { 0.0 } else { n as f64 / games.len() as f64 },
            mean_capture_steps: mean,
            median_capture_steps: median,
            capture_locations: locations,
            capturers,
        }
    }
}
