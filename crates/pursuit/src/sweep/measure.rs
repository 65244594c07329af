//! What one finished job measured: every headline quantity of its experiment, read from the
//! job's own typed outputs, with the seed the job's run was trained with (checked against the
//! job's name, so a copied or renamed folder cannot pass for another seed).

use super::Job;
use crate::scenario::Scenario;
use anyhow::{Context, bail};
use pursuit_analysis::outputs::Headline;
use pursuit_env::{Game, GameRecord, Summary};
use pursuit_io::files::read_json;
use pursuit_marl::logs::TrainSummary;
use pursuit_solver::exploit::ExploitFile;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A headline quantity of one experiment's seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Success against the co-trained evader (the test games).
    Success,
    /// Success against the greedy evader.
    SuccessGreedy,
    /// Success against the exact best-response evader.
    SuccessBestResponse,
    /// Mean capture steps of the captured test games.
    CaptureSteps,
    /// Mean capture time / `V+` over the captured test games.
    RatioToOptimum,
    /// Share of captures in a corner cell (blocked along every axis: in 2-D two perpendicular
    /// neighbours blocked).
    Corner,
    /// 3-D: share of captures on an edge cell (blocked along two of the three axes).
    Edge,
    /// 3-D: share of captures on a face cell (blocked along one axis).
    Face,
    /// 2-D: share of captures on a boundary cell (a neighbour blocked, not a corner).
    Boundary,
    /// Share of captures with no neighbour blocked.
    Interior,
    /// Share of captures within one cell of a corner of the grid (of the box, in 3-D).
    NearCorner,
    /// Share of captures within one cell of the grid's edge (the box's faces, in 3-D), not
    /// near a corner.
    NearBoundary,
    /// Share of captures farther than one cell from the edge.
    NearInterior,
    /// The number of strategies K.
    K,
    /// Share of test games with a lazy pursuer.
    Lazy,
}

impl Quantity {
    /// Every quantity, in the report's order.
    pub const ALL: [Quantity; 15] = [
        Quantity::Success,
        Quantity::SuccessGreedy,
        Quantity::SuccessBestResponse,
        Quantity::CaptureSteps,
        Quantity::RatioToOptimum,
        Quantity::Corner,
        Quantity::Edge,
        Quantity::Face,
        Quantity::Boundary,
        Quantity::Interior,
        Quantity::NearCorner,
        Quantity::NearBoundary,
        Quantity::NearInterior,
        Quantity::K,
        Quantity::Lazy,
    ];

    /// In words, for tables and figures.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::Success => "success vs the co-trained evader",
            Quantity::SuccessGreedy => "success vs the greedy evader",
            Quantity::SuccessBestResponse => "success vs the best-response evader",
            Quantity::CaptureSteps => "mean capture steps",
            Quantity::RatioToOptimum => "capture time / V+ (mean)",
            Quantity::Corner => "captures on a corner cell",
            Quantity::Edge => "captures on an edge cell (3-D)",
            Quantity::Face => "captures on a face cell (3-D)",
            Quantity::Boundary => "captures on a boundary cell",
            Quantity::Interior => "captures on an interior cell",
            Quantity::NearCorner => "captures within one cell of a corner",
            Quantity::NearBoundary => "captures within one cell of the edge (not a corner)",
            Quantity::NearInterior => "captures farther from the edge",
            Quantity::K => "number of strategies K",
            Quantity::Lazy => "games with a lazy pursuer",
        }
    }

    /// Its name in the JSON files (`success_greedy`).
    pub fn name(self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
    }
}

/// What one finished job measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The seed its run was trained with (the job's seed: checked).
    pub seed: u64,
    /// Every quantity the job has (a seed without captures has no capture shares).
    pub quantities: BTreeMap<Quantity, f64>,
    /// Training episodes of its run.
    pub episodes: u64,
    /// Its analysis's largest K (`analysis.k_max`).
    pub k_max: usize,
}

/// Shares of `n` out of `total`, 0 when there is none.
fn share(n: usize, total: usize) -> f64 {
    if total == 0 { 0.0 } else { n as f64 / total as f64 }
}

/// Every quantity of the finished job `job`, with its seed checked.
pub fn measure(job: &Job) -> anyhow::Result<Measured> {
    let d = job.experiment_dir();
    let run: Scenario = read_json(&d.join("run/config.json"))?;
    if run.seed != job.seed {
        bail!(
            "{}: its run was trained with seed {}, not the job's seed {} (a copied or renamed job folder)",
            job.out.display(),
            run.seed,
            job.seed
        );
    }
    let test: Summary = read_json(&d.join("test/summary.json"))?;
    let greedy: Summary = read_json(&d.join("test-greedy/summary.json"))?;
    let head = Headline::read(&d.join("test/analysis"))?;
    let set =
        pursuit_env::records::read_folder(&d.join("test")).with_context(|| format!("{}", d.display()))?;
    let game = set.game.clone().validate()?;
    let mut q = BTreeMap::new();
    q.insert(Quantity::Success, test.success_rate);
    q.insert(Quantity::SuccessGreedy, greedy.success_rate);
    if let Some(m) = test.mean_capture_steps {
        q.insert(Quantity::CaptureSteps, m);
    }
    let loc = test.capture_locations;
    let caught = loc.total();
    if caught > 0 {
        // The game's own classes: 2-D's three, or 3-D's four (SPEC section 10).
        q.insert(Quantity::Corner, share(loc.corner, caught));
        match (loc.edge, loc.face) {
            (Some(edge), Some(face)) => {
                q.insert(Quantity::Edge, share(edge, caught));
                q.insert(Quantity::Face, share(face, caught));
            }
            _ => {
                q.insert(Quantity::Boundary, share(loc.boundary, caught));
            }
        }
        q.insert(Quantity::Interior, share(loc.interior, caught));
        let (near_corner, near_edge) = near_edge_counts(&game, &set.games);
        q.insert(Quantity::NearCorner, share(near_corner, caught));
        q.insert(Quantity::NearBoundary, share(near_edge - near_corner, caught));
        q.insert(Quantity::NearInterior, share(caught - near_edge, caught));
    }
    if let Some(k) = head.k {
        q.insert(Quantity::K, k as f64);
    }
    q.insert(Quantity::Lazy, share(head.lazy_games, head.games));
    exploitability(job, &set.games, &mut q)?;
    let episodes = TrainSummary::read(&d.join("run"))?.episodes;
    Ok(Measured { seed: job.seed, quantities: q, episodes, k_max: run.analysis.k_max })
}

/// The success against the best-response evader and capture time / `V+`, from `exploit.json`:
/// required where the job's suite measured exploitability (its `timings.json` records the
/// step; `reproduce` runs it where the game's best responses fit the machine), and joined with
/// the test games by game index.
fn exploitability(job: &Job, games: &[GameRecord], q: &mut BTreeMap<Quantity, f64>) -> anyhow::Result<()> {
    let d = job.experiment_dir();
    let path = d.join("exploit/exploit.json");
    let timings = job.out.join("timings.json");
    let expected = if timings.is_file() {
        let steps: BTreeMap<String, f64> = read_json(&timings)?;
        steps.contains_key(&format!("{}/exploitability", job.experiment))
    } else {
        d.join("exploit").is_dir()
    };
    if !path.is_file() {
        if expected {
            bail!("{} is missing: the job's suite measured exploitability", path.display());
        }
        return Ok(());
    }
    let file: ExploitFile = read_json(&path)?;
    let Some(p) = file.pursuers else {
        bail!("{}: holds no result of the pursuers against their best response", path.display());
    };
    if p.games != games.len() {
        bail!(
            "{}: measured {} starts, but the test folder holds {} games",
            path.display(),
            p.games,
            games.len()
        );
    }
    q.insert(Quantity::SuccessBestResponse, p.success_rate);
    let v: BTreeMap<usize, u16> = p.starts.iter().filter_map(|s| s.v_upper.map(|v| (s.game, v))).collect();
    let ratios: Vec<f64> = games
        .iter()
        .enumerate()
        .filter(|(_, g)| g.outcome.captured)
        .filter_map(|(i, g)| {
            v.get(&i).filter(|&&v| v > 0).map(|&v| f64::from(g.outcome.steps) / f64::from(v))
        })
        .collect();
    if !ratios.is_empty() {
        q.insert(Quantity::RatioToOptimum, ratios.iter().sum::<f64>() / ratios.len() as f64);
    }
    Ok(())
}

/// Captured games whose evader ends within one cell of a corner of the grid, and within one
/// cell of its edge (corners included): the "near the boundary" reading of the paper. In 3-D
/// the same over the three axes: near a corner of the box is within one cell of a wall on
/// every axis, near its edge within one cell of a wall on some axis.
pub fn near_edge_counts(game: &Game, games: &[GameRecord]) -> (usize, usize) {
    let sides = [game.width(), game.height(), game.depth()];
    let axes = game.dims();
    let (mut corner, mut edge) = (0, 0);
    for g in games.iter().filter(|g| g.outcome.captured) {
        let e = g.positions_at(g.steps())[game.evader()];
        let near: Vec<bool> =
            [e.x, e.y, e.z].iter().zip(sides).take(axes).map(|(&v, n)| v.min(n - 1 - v) <= 1).collect();
        corner += usize::from(near.iter().all(|&n| n));
        edge += usize::from(near.iter().any(|&n| n));
    }
    (corner, edge)
}
