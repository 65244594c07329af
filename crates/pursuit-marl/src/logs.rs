//! A run's logs and summary as typed rows: [`run::train`](crate::run::train) writes them with
//! these types and every reader (the learning curves, the reproduction report, a sweep) reads
//! them back with the same types, so a renamed column is a compile error or a refusal that
//! names the file and line, not a silently wrong number.
//!
//! | file | row |
//! |---|---|
//! | `metrics.csv` | [`EpisodeRow`]: `episode,steps,captured,return_<agent>...[,opponent]` |
//! | `losses.csv` | [`LossRow`]: `update,agent,critic_loss,actor_loss[,teacher_loss]`, every [`LOSS_EVERY`]th update |
//! | `exploitability.csv` | [`Measurement`] every `train.exploit_every` episodes |
//! | `summary.json` | [`TrainSummary`], written last: its presence marks a finished run |

use crate::exploitability::Measurement;
use crate::trainer::Timing;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `losses.csv` logs every this many updates.
pub const LOSS_EVERY: u64 = 10;

/// A log that could not be read: the file and the line, and what is wrong.
pub use pursuit_io::files::FileError as LogError;

/// One finished episode (`metrics.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRow {
    /// Episode number, from 1.
    pub episode: u64,
    /// Rounds played.
    pub steps: u32,
    /// Whether the evader was caught.
    pub captured: bool,
    /// Each agent's return, in agent order.
    pub returns: Vec<f32>,
    /// In league training, who played (`learner` for the two learners; see
    /// [`crate::league::Matchup::describe`]); `None` without a league.
    pub opponent: Option<String>,
}

impl EpisodeRow {
    /// The header line of `metrics.csv` for agents `ids`, with the `opponent` column in league
    /// training.
    pub fn header(ids: &[String], league: bool) -> String {
        let returns: Vec<String> = ids.iter().map(|i| format!("return_{i}")).collect();
        format!("episode,steps,captured,{}{}", returns.join(","), if league { ",opponent" } else { "" })
    }

    /// The row as a line of `metrics.csv` (no newline).
    pub fn line(&self) -> String {
        let returns: Vec<String> = self.returns.iter().map(|r| format!("{r}")).collect();
        let mut row = format!("{},{},{},{}", self.episode, self.steps, self.captured, returns.join(","));
        if let Some(o) = &self.opponent {
            row.push(',');
            row.push_str(o);
        }
        row
    }

    /// Whether the episode was a game between the two learners (every episode without a
    /// league).
    pub fn between_learners(&self) -> bool {
        self.opponent.as_deref().is_none_or(|o| o == "learner")
    }

    /// Reads `metrics.csv` of a run of agents `ids`: its header must be
    /// [`EpisodeRow::header`]'s, with or without the league's column.
    pub fn read(path: &Path, ids: &[String]) -> Result<Vec<Self>, LogError> {
        let text = read(path)?;
        let mut lines = text.lines();
        let head = lines.next().unwrap_or("");
        let league = if head == Self::header(ids, true) {
            true
        } else if head == Self::header(ids, false) {
            false
        } else {
            return Err(LogError::invalid(
                path,
                1,
                format!("the header should be '{}'", Self::header(ids, false)),
            ));
        };
        let n = ids.len();
        lines
            .enumerate()
            .map(|(k, line)| {
                let f: Vec<&str> = line.split(',').collect();
                let row = (|| {
                    if f.len() != 3 + n + usize::from(league) {
                        return None;
                    }
                    Some(EpisodeRow {
                        episode: f[0].parse().ok()?,
                        steps: f[1].parse().ok()?,
                        captured: f[2].parse().ok()?,
                        returns: f[3..3 + n].iter().map(|r| r.parse().ok()).collect::<Option<_>>()?,
                        opponent: league.then(|| f[3 + n].to_owned()),
                    })
                })();
                row.ok_or_else(|| {
                    LogError::invalid(path, k + 2, format!("not a row of {}", Self::header(ids, league)))
                })
            })
            .collect()
    }
}

/// One agent's losses at one logged update (`losses.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct LossRow {
    /// The update, from 1.
    pub update: u64,
    /// The agent's id, e.g. `pursuer_0`.
    pub agent: String,
    /// Its critic's loss (Eq. 18).
    pub critic_loss: f32,
    /// Its actor's loss (Eq. 16 with the logit regulariser).
    pub actor_loss: f32,
    /// With the exact solver teaching (`train.league.teacher`): the teacher's term of its
    /// actor's loss, weighted; `None` otherwise, and in runs written before the term had a
    /// column of its own (there `actor_loss` included it).
    pub teacher_loss: Option<f32>,
}

impl LossRow {
    /// The header line of `losses.csv` without a teacher.
    pub const HEADER: &'static str = "update,agent,critic_loss,actor_loss";

    /// The header line of `losses.csv` with the teacher's column when `teacher`.
    pub fn header(teacher: bool) -> &'static str {
        if teacher { "update,agent,critic_loss,actor_loss,teacher_loss" } else { Self::HEADER }
    }

    /// The row as a line of `losses.csv` (no newline).
    pub fn line(&self) -> String {
        let mut line = format!("{},{},{},{}", self.update, self.agent, self.critic_loss, self.actor_loss);
        if let Some(t) = self.teacher_loss {
            line.push_str(&format!(",{t}"));
        }
        line
    }

    /// Whether the `losses.csv` at `path` has the teacher's column (read from its header; a
    /// run resumed keeps its file's layout).
    pub fn has_teacher_column(path: &Path) -> Result<bool, LogError> {
        use std::io::BufRead;
        let file = std::fs::File::open(path).map_err(|e| LogError::io(path, e))?;
        let mut first = String::new();
        std::io::BufReader::new(std::io::Read::take(file, 4096))
            .read_line(&mut first)
            .map_err(|e| LogError::io(path, e))?;
        Ok(first.trim_end() == Self::header(true))
    }

    /// Reads `losses.csv`, with or without the teacher's column.
    pub fn read(path: &Path) -> Result<Vec<Self>, LogError> {
        let text = read(path)?;
        let mut lines = text.lines();
        let head = lines.next();
        let teacher = match head {
            Some(h) if h == Self::header(true) => true,
            Some(h) if h == Self::HEADER => false,
            _ => return Err(LogError::invalid(path, 1, format!("the header should be '{}'", Self::HEADER))),
        };
        let header = Self::header(teacher);
        lines
            .enumerate()
            .map(|(k, line)| {
                let f: Vec<&str> = line.split(',').collect();
                let row = (|| {
                    let (update, agent, critic, actor, taught) = match f[..] {
                        [u, a, c, x] if !teacher => (u, a, c, x, None),
                        [u, a, c, x, t] if teacher => (u, a, c, x, Some(t.parse().ok()?)),
                        _ => return None,
                    };
                    Some(LossRow {
                        update: update.parse().ok()?,
                        agent: agent.to_owned(),
                        critic_loss: critic.parse().ok()?,
                        actor_loss: actor.parse().ok()?,
                        teacher_loss: taught,
                    })
                })();
                row.ok_or_else(|| LogError::invalid(path, k + 2, format!("not a row of {header}")))
            })
            .collect()
    }
}

impl Measurement {
    /// Reads `exploitability.csv`.
    pub fn read(path: &Path) -> Result<Vec<Self>, LogError> {
        let text = read(path)?;
        let mut lines = text.lines();
        if lines.next() != Some(crate::exploitability::HEADER) {
            return Err(LogError::invalid(
                path,
                1,
                format!("the header should be '{}'", crate::exploitability::HEADER),
            ));
        }
        lines
            .enumerate()
            .map(|(k, line)| {
                let f: Vec<&str> = line.split(',').collect();
                let row = (|| {
                    let [episode, a, b, c, d, e] = f[..] else { return None };
                    Some(Measurement {
                        episode: episode.parse().ok()?,
                        pursuers_vs_best_response: a.parse().ok()?,
                        pursuers_time_over_v_upper: b.parse().ok()?,
                        pursuers_vs_greedy: c.parse().ok()?,
                        evader_time_over_v_lower: d.parse().ok()?,
                        evader_time_over_v_upper: e.parse().ok()?,
                    })
                })();
                row.ok_or_else(|| {
                    LogError::invalid(path, k + 2, "not a row of exploitability.csv".to_owned())
                })
            })
            .collect()
    }

    /// The measured values in [`crate::exploitability::HEADER`]'s order, after the episode.
    pub fn values(&self) -> [f64; 5] {
        [
            self.pursuers_vs_best_response,
            self.pursuers_time_over_v_upper,
            self.pursuers_vs_greedy,
            self.evader_time_over_v_lower,
            self.evader_time_over_v_upper,
        ]
    }
}

/// `summary.json` of a finished run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainSummary {
    /// Episodes trained in all.
    pub episodes: u64,
    /// Updates made in all.
    pub updates: u64,
    /// Environment steps in all.
    pub env_steps: u64,
    /// The episode this invocation started from (0 for a fresh run).
    pub resumed_at: u64,
    /// Wall time of this invocation.
    pub seconds: f64,
    /// Success over the last 1000 episodes between the learners.
    pub success_last_1000: f64,
    /// Mean capture time over the captured games among them.
    pub capture_steps_last_1000: f64,
    /// Where this invocation's time went.
    pub timing: Timing,
}

impl TrainSummary {
    /// The summary's file in run folder `dir`.
    pub fn path(dir: &Path) -> std::path::PathBuf {
        dir.join("summary.json")
    }

    /// The file's text: keys in alphabetical order (as the runs written before this type).
    pub fn to_json(&self) -> String {
        let value = serde_json::to_value(self).expect("a summary serialises");
        serde_json::to_string_pretty(&value).expect("a value serialises") + "\n"
    }

    /// Reads the summary of run folder `dir`.
    pub fn read(dir: &Path) -> Result<Self, LogError> {
        pursuit_io::files::read_json(&Self::path(dir))
    }
}

fn read(path: &Path) -> Result<String, LogError> {
    std::fs::read_to_string(path).map_err(|source| LogError::io(path, source))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_read_back_what_they_wrote_and_bad_lines_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let ids: Vec<String> = ["pursuer_0", "evader"].map(str::to_owned).to_vec();
        let rows = vec![
            EpisodeRow { episode: 1, steps: 7, captured: true, returns: vec![-0.1, 1e-7], opponent: None },
            EpisodeRow { episode: 2, steps: 50, captured: false, returns: vec![3.25, -2.0], opponent: None },
        ];
        let path = dir.path().join("metrics.csv");
        let text: String = std::iter::once(EpisodeRow::header(&ids, false))
            .chain(rows.iter().map(EpisodeRow::line))
            .map(|l| l + "\n")
            .collect();
        std::fs::write(&path, &text).unwrap();
        assert_eq!(EpisodeRow::read(&path, &ids).unwrap(), rows);
        std::fs::write(&path, text.replace("2,50,false", "2,50,maybe")).unwrap();
        let err = EpisodeRow::read(&path, &ids).unwrap_err().to_string();
        assert!(err.contains("metrics.csv line 3"), "{err}");
        std::fs::write(&path, text.replace("return_evader", "return_e")).unwrap();
        let err = EpisodeRow::read(&path, &ids).unwrap_err().to_string();
        assert!(err.contains("line 1") && err.contains("header"), "{err}");

        let loss = LossRow {
            update: 10,
            agent: "evader".into(),
            critic_loss: 0.5,
            actor_loss: -1.25,
            teacher_loss: None,
        };
        let path = dir.path().join("losses.csv");
        std::fs::write(&path, format!("{}\n{}\n", LossRow::HEADER, loss.line())).unwrap();
        assert_eq!(LossRow::read(&path).unwrap(), vec![loss]);

        let summary = TrainSummary {
            episodes: 3,
            updates: 2,
            env_steps: 10,
            resumed_at: 0,
            seconds: 1.5,
            success_last_1000: 0.5,
            capture_steps_last_1000: 7.0,
            timing: Timing::default(),
        };
        std::fs::write(TrainSummary::path(dir.path()), summary.to_json()).unwrap();
        assert_eq!(TrainSummary::read(dir.path()).unwrap(), summary);
        std::fs::write(TrainSummary::path(dir.path()), "garbage").unwrap();
        let err = TrainSummary::read(dir.path()).unwrap_err().to_string();
        assert!(err.contains("summary.json line 1"), "{err}");
    }
}
