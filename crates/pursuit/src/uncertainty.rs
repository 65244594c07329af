//! Numbers over seeds with their uncertainty, by the methods of rliable (Agarwal et al.,
//! "Deep RL at the edge of the statistical precipice", NeurIPS 2021), so that every command and
//! the report give the same estimates, and a Python test checks them against rliable itself.
//!
//! Scores are a matrix of runs (seeds) x tasks (experiments, or one quantity). The aggregates
//! are rliable's: the mean of every score, the **median** of the per-task means, and the
//! **interquartile mean** (the 25% trimmed mean of every score, `scipy.stats.trim_mean`).
//! Confidence intervals come from the **stratified bootstrap**: each replicate resamples the
//! runs of every task with replacement, independently per task, and the interval is the
//! percentile interval of the aggregate over the replicates (numpy's linear interpolation).
//! The **probability of improvement** of X over Y is `P(X > Y) + P(X = Y) / 2` per task (the
//! Mann-Whitney statistic over `n_x * n_y`), averaged over tasks, with its interval from
//! resampling both sets independently.
//!
//! Written here rather than bound to a library: no Rust crate offers rliable's stratified
//! bootstrap, and it is fifty lines over the seeded generator every other stream uses.

use pursuit_env::seed::{GameRng, stream_rng_id};
use rand::Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The random stream of every bootstrap (a stream of the seed given).
const BOOTSTRAP_STREAM: u64 = 0x626f_6f74;

/// Scores that cannot be summarised.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ScoresError {
    /// No run, or no task.
    #[error("scores need at least one run and one task (got {runs} x {tasks})")]
    Empty {
        /// Runs given.
        runs: usize,
        /// Tasks given.
        tasks: usize,
    },
    /// Rows of different lengths.
    #[error("run {run} has {got} scores, run 0 has {expected}: every run scores every task")]
    Ragged {
        /// The run.
        run: usize,
        /// Its scores.
        got: usize,
        /// Run 0's.
        expected: usize,
    },
    /// A NaN or an infinity.
    #[error("score of run {run}, task {task} is {value}: scores must be finite")]
    NotFinite {
        /// The run.
        run: usize,
        /// The task.
        task: usize,
        /// The value.
        value: f64,
    },
    /// Two score sets of different tasks.
    #[error("the two score sets have {x} and {y} tasks: a comparison needs the same tasks")]
    Tasks {
        /// Tasks of X.
        x: usize,
        /// Tasks of Y.
        y: usize,
    },
}

/// A matrix of scores, `runs x tasks`, every value finite.
#[derive(Clone, Debug, PartialEq)]
pub struct Scores {
    runs: usize,
    tasks: usize,
    /// Row-major: run `r`, task `t` at `r * tasks + t`.
    values: Vec<f64>,
}

impl Scores {
    /// Scores from one row per run.
    pub fn new(rows: &[Vec<f64>]) -> Result<Self, ScoresError> {
        let tasks = rows.first().map_or(0, Vec::len);
        if rows.is_empty() || tasks == 0 {
            return Err(ScoresError::Empty { runs: rows.len(), tasks });
        }
        let mut values = Vec::with_capacity(rows.len() * tasks);
        for (run, row) in rows.iter().enumerate() {
            if row.len() != tasks {
                return Err(ScoresError::Ragged { run, got: row.len(), expected: tasks });
            }
            for (task, &value) in row.iter().enumerate() {
                if !value.is_finite() {
                    return Err(ScoresError::NotFinite { run, task, value });
                }
                values.push(value);
            }
        }
        Ok(Self { runs: rows.len(), tasks, values })
    }

    /// One task's scores over runs (a quantity over seeds).
    pub fn of_runs(values: &[f64]) -> Result<Self, ScoresError> {
        Self::new(&values.iter().map(|&v| vec![v]).collect::<Vec<_>>())
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// Number of tasks.
    pub fn tasks(&self) -> usize {
        self.tasks
    }

    fn at(&self, run: usize, task: usize) -> f64 {
        self.values[run * self.tasks + task]
    }

    /// A stratified bootstrap replicate: per task, `runs` draws of its runs with replacement.
    fn resample(&self, rng: &mut GameRng, out: &mut Scores) {
        out.runs = self.runs;
        out.tasks = self.tasks;
        out.values.resize(self.values.len(), 0.0);
        for r in 0..self.runs {
            for t in 0..self.tasks {
                out.values[r * self.tasks + t] = self.at(rng.random_range(0..self.runs), t);
            }
        }
    }
}

/// An aggregate of a score matrix, as rliable defines it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregate {
    /// The mean of every score.
    Mean,
    /// The median of the per-task means.
    Median,
    /// The interquartile mean: the mean of every score after the lowest and the highest
    /// `floor(n / 4)` of the `n` scores are cut.
    Iqm,
}

impl Aggregate {
    /// Every aggregate, in report order.
    pub const ALL: [Aggregate; 3] = [Aggregate::Mean, Aggregate::Median, Aggregate::Iqm];

    /// The aggregate of `scores`.
    pub fn of(self, scores: &Scores) -> f64 {
        match self {
            Aggregate::Mean => mean(&scores.values),
            Aggregate::Median => {
                let means: Vec<f64> = (0..scores.tasks)
                    .map(|t| (0..scores.runs).map(|r| scores.at(r, t)).sum::<f64>() / scores.runs as f64)
                    .collect();
                median(&means)
            }
            Aggregate::Iqm => {
                let mut sorted = scores.values.clone();
                sorted.sort_by(f64::total_cmp);
                let cut = sorted.len() / 4;
                mean(&sorted[cut..sorted.len() - cut])
            }
        }
    }
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    percentile_sorted(&sorted, 50.0)
}

/// The `q`-th percentile (0-100) of sorted values, linearly interpolated (numpy's default).
fn percentile_sorted(sorted: &[f64], q: f64) -> f64 {
    let pos = q / 100.0 * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (pos - lo as f64) * (sorted[hi] - sorted[lo])
}

/// A point estimate and its confidence interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// The estimate on the scores themselves.
    pub point: f64,
    /// The interval's lower end.
    pub low: f64,
    /// Its upper end.
    pub high: f64,
}

impl Interval {
    /// `0.873 [0.812, 0.921]`, with `digits` decimals.
    pub fn show(&self, digits: usize) -> String {
        format!("{:.d$} [{:.d$}, {:.d$}]", self.point, self.low, self.high, d = digits)
    }
}

/// How the bootstrap runs: replicates, the interval's coverage, and the seed of its stream.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bootstrap {
    /// Replicates (rliable's default is 50,000; at most [`MAX_REPS`]).
    pub reps: usize,
    /// Coverage of the interval, e.g. 0.95.
    pub level: f64,
    /// Seed of the resampling stream.
    pub seed: u64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Self { reps: 50_000, level: 0.95, seed: 0 }
    }
}

/// The most bootstrap replicates: more changes no interval's digits, and each replicate's
/// aggregate is kept until the percentiles are taken.
pub const MAX_REPS: usize = 10_000_000;

/// Bootstrap settings that cannot run.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum BootstrapError {
    /// Replicates out of range.
    #[error("reps must be 1 to {MAX_REPS} bootstrap replicates (got {0})")]
    Reps(usize),
    /// Coverage out of range.
    #[error("level must be strictly between 0 and 1 (got {0})")]
    Level(f64),
}

impl Bootstrap {
    /// Checks the settings: 1 to [`MAX_REPS`] replicates (their aggregates held in memory, 8
    /// bytes each) and a level strictly between 0 and 1.
    pub fn check(&self) -> Result<(), BootstrapError> {
        if self.reps == 0 || self.reps > MAX_REPS {
            return Err(BootstrapError::Reps(self.reps));
        }
        if !(self.level > 0.0 && self.level < 1.0) {
            return Err(BootstrapError::Level(self.level));
        }
        Ok(())
    }

    fn percentiles(&self, mut stats: Vec<f64>) -> (f64, f64) {
        stats.sort_by(f64::total_cmp);
        let tail = (1.0 - self.level) / 2.0 * 100.0;
        (percentile_sorted(&stats, tail), percentile_sorted(&stats, 100.0 - tail))
    }

    /// `aggregate` of `scores` with its stratified-bootstrap percentile interval.
    pub fn interval(&self, scores: &Scores, aggregate: Aggregate) -> Interval {
        let mut rng = stream_rng_id(self.seed, BOOTSTRAP_STREAM);
        let mut replicate = scores.clone();
        let stats = (0..self.reps.max(1))
            .map(|_| {
                scores.resample(&mut rng, &mut replicate);
                aggregate.of(&replicate)
            })
            .collect();
        let (low, high) = self.percentiles(stats);
        Interval { point: aggregate.of(scores), low, high }
    }

    /// The probability of improvement of `x` over `y` with its interval (both sets resampled
    /// independently, each stratified by task).
    pub fn improvement(&self, x: &Scores, y: &Scores) -> Result<Interval, ScoresError> {
        let point = probability_of_improvement(x, y)?;
        let mut rng = stream_rng_id(self.seed, BOOTSTRAP_STREAM);
        let (mut rx, mut ry) = (x.clone(), y.clone());
        let stats = (0..self.reps.max(1))
            .map(|_| {
                x.resample(&mut rng, &mut rx);
                y.resample(&mut rng, &mut ry);
                probability_of_improvement(&rx, &ry).expect("the same tasks")
            })
            .collect();
        let (low, high) = self.percentiles(stats);
        Ok(Interval { point, low, high })
    }
}

/// `P(X > Y) + P(X = Y) / 2` per task, averaged over tasks (rliable's
/// `probability_of_improvement`; a task whose two score lists are identical counts 1/2).
pub fn probability_of_improvement(x: &Scores, y: &Scores) -> Result<f64, ScoresError> {
    if x.tasks != y.tasks {
        return Err(ScoresError::Tasks { x: x.tasks, y: y.tasks });
    }
    let mut total = 0.0;
    for t in 0..x.tasks {
        let mut wins = 0.0;
        for i in 0..x.runs {
            for j in 0..y.runs {
                let (a, b) = (x.at(i, t), y.at(j, t));
                wins += if a > b {
                    1.0
                } else if a == b {
                    0.5
                } else {
                    0.0
                };
            }
        }
        total += wins / (x.runs * y.runs) as f64;
    }
    Ok(total / x.tasks as f64)
}

/// One quantity over seeds: each seed's value, and every aggregate with its interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OverSeeds {
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// The value of each seed of `seeds`.
    pub values: Vec<f64>,
    /// Mean with its interval.
    pub mean: Interval,
    /// Median with its interval.
    pub median: Interval,
    /// Interquartile mean with its interval.
    pub iqm: Interval,
}

impl OverSeeds {
    /// Summarises the value of each seed with `bootstrap`.
    pub fn of(
        by_seed: &std::collections::BTreeMap<u64, f64>,
        bootstrap: &Bootstrap,
    ) -> Result<Self, ScoresError> {
        let values: Vec<f64> = by_seed.values().copied().collect();
        let scores = Scores::of_runs(&values)?;
        Ok(Self {
            seeds: by_seed.keys().copied().collect(),
            values,
            mean: bootstrap.interval(&scores, Aggregate::Mean),
            median: bootstrap.interval(&scores, Aggregate::Median),
            iqm: bootstrap.interval(&scores, Aggregate::Iqm),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scores(rows: &[&[f64]]) -> Scores {
        Scores::new(&rows.iter().map(|r| r.to_vec()).collect::<Vec<_>>()).unwrap()
    }

    #[test]
    fn aggregates_are_rliables() {
        let s = scores(&[&[1.0, 10.0], &[2.0, 20.0], &[3.0, 30.0], &[4.0, 40.0]]);
        assert_eq!(Aggregate::Mean.of(&s), 13.75);
        // Median of the task means 2.5 and 25.
        assert_eq!(Aggregate::Median.of(&s), 13.75);
        // Eight scores, two cut at each end: mean of 3, 4, 10, 20.
        assert_eq!(Aggregate::Iqm.of(&s), 9.25);
        let one = Scores::of_runs(&[5.0, 1.0, 3.0, 100.0, 2.0]).unwrap();
        assert_eq!(Aggregate::Median.of(&one), 22.2, "one task: the median of one mean");
        assert_eq!(Aggregate::Iqm.of(&one), 10.0 / 3.0, "cut 1 at each end: 2, 3, 5");
    }

    #[test]
    fn the_interval_holds_the_point_is_seeded_and_narrows_with_runs() {
        let b = Bootstrap { reps: 4000, level: 0.95, seed: 3 };
        let few = Scores::of_runs(&[0.2, 0.9, 0.5, 0.7]).unwrap();
        let i = b.interval(&few, Aggregate::Mean);
        assert!(i.low <= i.point && i.point <= i.high && i.low < i.high, "{i:?}");
        assert_eq!(i, b.interval(&few, Aggregate::Mean), "the same seed, the same interval");
        let many = Scores::of_runs(&[0.2, 0.9, 0.5, 0.7].repeat(25)).unwrap();
        let j = b.interval(&many, Aggregate::Mean);
        assert!(j.high - j.low < (i.high - i.low) / 3.0, "{i:?} vs {j:?}");
        let same = Scores::of_runs(&[0.5; 6]).unwrap();
        assert_eq!(b.interval(&same, Aggregate::Iqm), Interval { point: 0.5, low: 0.5, high: 0.5 });
    }

    #[test]
    fn improvement_counts_wins_and_half_ties() {
        let x = Scores::of_runs(&[3.0, 5.0]).unwrap();
        let y = Scores::of_runs(&[1.0, 3.0, 6.0]).unwrap();
        // Pairs: 3>1, 3=3, 3<6, 5>1, 5>3, 5<6: (3 + 0.5) / 6.
        assert_eq!(probability_of_improvement(&x, &y).unwrap(), 3.5 / 6.0);
        assert_eq!(probability_of_improvement(&x, &x).unwrap(), 0.5);
        let b = Bootstrap { reps: 2000, ..Bootstrap::default() };
        let far = b.improvement(&Scores::of_runs(&[9.0, 9.5, 10.0]).unwrap(), &y).unwrap();
        assert_eq!((far.point, far.low, far.high), (1.0, 1.0, 1.0));
        let two = scores(&[&[1.0, 2.0]]);
        assert!(matches!(probability_of_improvement(&x, &two), Err(ScoresError::Tasks { .. })));
    }

    #[test]
    fn bad_scores_are_refused_with_the_place() {
        assert!(matches!(Scores::new(&[]), Err(ScoresError::Empty { .. })));
        let e = Scores::new(&[vec![1.0, 2.0], vec![1.0]]).unwrap_err().to_string();
        assert!(e.contains("run 1 has 1 scores"), "{e}");
        let e = Scores::new(&[vec![1.0, f64::NAN]]).unwrap_err().to_string();
        assert!(e.contains("run 0, task 1 is NaN"), "{e}");
    }
}
