//! A training run's folder and the loop that fills it: what `pursuit train` writes, `--resume`
//! continues and learned players read.
//!
//! | file | content |
//! |---|---|
//! | `checkpoint.safetensors` | the complete trainer state ([`crate::state`]), written at episode 0, every `train.checkpoint_every` episodes and at the end; its header also holds the game, the caller's settings (`user`, with their fingerprint) and the lengths and fingerprints of the two CSVs |
//! | `weights.safetensors` | `actor.{i}` and `critic.{i}` of every agent ([`crate::checkpoint`]), written at the end, with the game they were trained on (and its fingerprint) in the header |
//! | `metrics.csv` | one row per finished episode: `episode,steps,captured,return_<agent>...` |
//! | `losses.csv` | every [`LOSS_EVERY`]th update: `update,agent,critic_loss,actor_loss`, and `teacher_loss` when the exact solver teaches |
//! | `exploitability.csv` | when `train.exploit_every` is set: both sides' exploitability every so many episodes ([`crate::exploitability`]) |
//!
//! In league training `metrics.csv` has a last column, `opponent`: `learner` (both learners
//! played) or the side and kind of the league opponent, e.g. `evader:best-response`.
//!
//! (`pursuit train` adds `config.json`, `summary.json` and the learning curves.) The two CSVs
//! are appended as training goes; each checkpoint records their lengths, and a resumed run cuts
//! them back to those lengths, so a run killed at any point continues from its last checkpoint
//! and ends with the same bytes as one never interrupted. A checkpoint is used only when it is
//! this run's: the caller approves its settings and the CSVs begin with the bytes they held
//! when it was taken ([`resume`]); learned players play only the game they were trained on
//! ([`load_actors`]).

use crate::agent::UpdateStats;
use crate::checkpoint::{self, CheckpointError};
use crate::config::TrainConfig;
use crate::logs::{EpisodeRow, LOSS_EVERY, LossRow};
use crate::mlp::Mlp;
use crate::trainer::Round;
use crate::trainer::{Episode, Trainer};
use pursuit_env::{Game, GameConfig};
use pursuit_io::output::Kind;
use serde_json::{Value, json};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A training run's folder: every file it may hold, listed by its marker from the start (the
/// table in the [module docs](self); `pursuit train` writes `config.json`, `summary.json` and
/// the curves).
pub const RUN: Kind = Kind::in_place(
    "run",
    &[
        "config.json",
        "checkpoint.safetensors",
        "weights.safetensors",
        "metrics.csv",
        "losses.csv",
        "exploitability.csv",
        "summary.json",
        "curves.png",
        "curves.svg",
    ],
);

/// The seed of the starts exploitability is measured on during training (the test games' seed
/// of `pursuit reproduce`, so the first starts of its test games).
pub const EXPLOIT_SEED: u64 = 20_250_101;

/// The weights file of a run folder.
pub fn weights_path(dir: &Path) -> PathBuf {
    dir.join("weights.safetensors")
}

/// The checkpoint file of a run folder.
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join("checkpoint.safetensors")
}

/// Saves every agent's actor and critic into `dir/weights.safetensors`, with the game they
/// were trained on in the header (`game`, the resolved `GameConfig`, and `game_fingerprint`,
/// the FNV-1a hash of its JSON).
pub fn save_weights(dir: &Path, trainer: &Trainer) -> Result<(), CheckpointError> {
    let mut nets: Vec<(String, &Mlp)> = Vec::new();
    for (i, a) in trainer.agents.iter().enumerate() {
        nets.push((format!("actor.{i}"), &a.actor));
        nets.push((format!("critic.{i}"), &a.critic));
    }
    let game = trainer.game.config();
    let fingerprint =
        pursuit_env::load::fingerprint(serde_json::to_string(game).unwrap_or_default().as_bytes());
    checkpoint::save(&weights_path(dir), &nets, json!({ "game": game, "game_fingerprint": fingerprint }))
}

/// The actors of the run in `dir`, checked against `game`: one per agent, `obs_dim ->
/// actions`, and trained on the same game (every rule but the explicit `start`, which only
/// chooses where games begin). The game is read from the weights' header, or, for weights
/// written before it was recorded there, from the run's `config.json`.
pub fn load_actors(dir: &Path, game: &Game) -> Result<Vec<Mlp>, CheckpointError> {
    let path = weights_path(dir);
    let r = checkpoint::Reader::open(&path)?;
    let trained: Option<GameConfig> = match r.header().get("game") {
        Some(v) => Some(
            serde_json::from_value(v.clone())
                .map_err(|e| r.corrupt(format!("its game is malformed: {e}")))?,
        ),
        None => pursuit_io::files::read_text(&dir.join("config.json"), pursuit_io::files::CONFIG_LIMIT)
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .and_then(|v| serde_json::from_value(v.get("game")?.clone()).ok()),
    };
    let Some(mut trained) = trained else {
        return Err(r.corrupt(
            "it does not record the game it was trained on (and the run has no config.json)".into(),
        ));
    };
    trained.start.clone_from(&game.config().start);
    // The depth first, in numbers: a 2-D game's files leave it out (it is 1).
    if trained.depth != game.config().depth {
        let dims = |d: u32| if d > 1 { "3-D" } else { "2-D" };
        return Err(r.mismatch(format!(
            "these actors were trained on a {} game and this one is {}: game.depth is {} there and {} here",
            dims(trained.depth),
            dims(game.config().depth),
            trained.depth,
            game.config().depth
        )));
    }
    if let Some((field, there, here)) = pursuit_env::load::first_difference(&trained, game.config(), "game") {
        return Err(r.mismatch(format!(
            "these actors were trained on another game: {field} is {there} there and {here} here"
        )));
    }
    checkpoint::load_from(&r, "actor", game.n_agents(), game.obs_dim(), game.n_moves())
}

/// Why a run stopped with an error.
#[derive(Debug, Error)]
pub enum RunError {
    /// A file of the run could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A checkpoint could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The league could not build an opponent it needs.
    #[error(transparent)]
    League(#[from] crate::league::LeagueError),
    /// Exploitability could not be measured.
    #[error("measuring exploitability at episode {episode}: {source}")]
    Exploitability {
        /// Episodes trained.
        episode: u64,
        /// Why.
        source: pursuit_solver::SolveError,
    },
    /// A loss or a weight became NaN or infinite.
    #[error(
        "training diverged at update {update}: {agent} has a non-finite loss or weight (critic loss {critic_loss}, actor loss {actor_loss}); {kept}"
    )]
    Diverged {
        /// The update that diverged.
        update: u64,
        /// The agent, e.g. `pursuer_0`.
        agent: String,
        /// Its critic loss.
        critic_loss: f32,
        /// Its actor loss.
        actor_loss: f32,
        /// What was kept.
        kept: String,
    },
}

/// How [`train`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    /// The episode budget was reached; the final checkpoint and the weights are written.
    Done,
    /// The observer asked to stop: nothing more was written, as if the process had been
    /// killed.
    Stopped,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io { path: path.display().to_string(), source }
}

/// Starts a fresh run in `dir` (which must exist): the CSVs with their headers, and a first
/// checkpoint at episode 0 carrying `user` (the caller's settings), so that a run killed at any
/// moment after this can be resumed.
pub fn start(dir: &Path, trainer: &Trainer, user: &Value) -> Result<(), RunError> {
    let ids: Vec<String> = (0..trainer.game.n_agents()).map(|a| trainer.game.agent_id(a)).collect();
    let header = EpisodeRow::header(&ids, trainer.league.is_some()) + "\n";
    let exploit = format!("{}\n", crate::exploitability::HEADER);
    let losses = format!("{}\n", LossRow::header(trainer.teacher.is_some()));
    for (name, text) in [
        ("metrics.csv", header.as_str()),
        ("losses.csv", losses.as_str()),
        ("exploitability.csv", exploit.as_str()),
    ] {
        if logs(trainer).iter().any(|(f, _)| *f == name) {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(io(&path))?;
        }
    }
    write_checkpoint(dir, trainer, user)
}

/// The logs a run appends to, with the key each checkpoint records their length under:
/// `metrics.csv`, `losses.csv`, and `exploitability.csv` when exploitability is measured.
fn logs(trainer: &Trainer) -> Vec<(&'static str, &'static str)> {
    let mut out = vec![("metrics.csv", "metrics"), ("losses.csv", "losses")];
    if trainer.config.exploit_every > 0 {
        out.push(("exploitability.csv", "exploitability"));
    }
    out
}

/// Writes the checkpoint of `trainer` into `dir` with the current lengths and fingerprints of
/// its logs (flushed by the caller) and `user`; refuses a state that is not finite.
fn write_checkpoint(dir: &Path, trainer: &Trainer, user: &Value) -> Result<(), RunError> {
    let mut meta = json!({
        "game": trainer.game.config(),
        "user": user,
        "user_fingerprint": pursuit_env::load::fingerprint(user.to_string().as_bytes()),
    });
    for (name, key) in logs(trainer) {
        let path = dir.join(name);
        let bytes = std::fs::metadata(&path).map_err(io(&path))?.len();
        meta[format!("{key}_bytes")] = json!(bytes);
        meta[format!("{key}_fingerprint")] = json!(prefix_fingerprint(&path, bytes)?);
    }
    if !trainer.is_finite() {
        return Err(RunError::Diverged {
            update: trainer.updates,
            agent: "an agent".into(),
            critic_loss: f32::NAN,
            actor_loss: f32::NAN,
            kept: "the last good checkpoint is kept".into(),
        });
    }
    trainer.save_state(&checkpoint_path(dir), meta)?;
    Ok(())
}

/// The fingerprint of the first `len` bytes of `file`, or `None` if it is shorter.
fn prefix_fingerprint(file: &Path, len: u64) -> Result<Option<String>, RunError> {
    let mut f = File::open(file).map_err(io(file))?;
    if f.metadata().map_err(io(file))?.len() < len {
        return Ok(None);
    }
    let mut buf = Vec::with_capacity(len.min(1 << 30) as usize);
    std::io::Read::take(&mut f, len).read_to_end(&mut buf).map_err(io(file))?;
    Ok(Some(pursuit_env::load::fingerprint(&buf)))
}

/// Loads the newest checkpoint of the run in `dir` for `game` and `config`, and cuts its CSVs
/// back to the lengths they had then; returns the trainer and the caller's JSON saved with it.
///
/// Nothing is changed until the checkpoint is known to be this run's: `accept` must approve
/// the caller's JSON saved with it (the run's settings), and the CSVs must begin with exactly
/// the bytes they had when it was taken (their fingerprints are in the checkpoint), so a
/// checkpoint of another run, or one copied in, is refused with the folder as it was.
pub fn resume(
    dir: &Path,
    game: Game,
    config: TrainConfig,
    accept: impl FnOnce(&Value) -> Result<(), String>,
) -> Result<(Trainer, Value), RunError> {
    let path = checkpoint_path(dir);
    let reader = checkpoint::Reader::open(&path)?;
    let refuse = |reason: String| CheckpointError::Mismatch { path: path.display().to_string(), reason };
    let run = reader.header().get("run").cloned().unwrap_or(Value::Null);
    let user = run.get("user").cloned().unwrap_or(Value::Null);
    accept(&user).map_err(refuse)?;
    let mut cuts = Vec::new();
    let logged = vec![("metrics.csv", "metrics"), ("losses.csv", "losses")]
        .into_iter()
        .chain((config.exploit_every > 0).then_some(("exploitability.csv", "exploitability")));
    for (name, key) in logged {
        let file = dir.join(name);
        let len = run.get(format!("{key}_bytes")).and_then(Value::as_u64).ok_or_else(|| {
            CheckpointError::Corrupt {
                path: path.display().to_string(),
                reason: format!("no '{key}_bytes' length"),
            }
        })?;
        let want = run.get(format!("{key}_fingerprint")).and_then(Value::as_str);
        match (prefix_fingerprint(&file, len)?, want) {
            (None, _) => {
                return Err(refuse(format!(
                    "it was taken when {name} held {len} bytes, but the file is shorter: it was cut or replaced, or the checkpoint is another run's"
                ))
                .into());
            }
            (Some(got), Some(want)) if got != want => {
                return Err(refuse(format!(
                    "{name} does not begin with the rows it held when the checkpoint was taken: the checkpoint is another run's, or the file was edited"
                ))
                .into());
            }
            _ => {}
        }
        cuts.push((file, len));
    }
    let (trainer, _) = Trainer::from_checkpoint(&reader, game, config)?;
    for (file, len) in cuts {
        let f = OpenOptions::new().write(true).open(&file).map_err(io(&file))?;
        f.set_len(len).map_err(io(&file))?;
    }
    Ok((trainer, user))
}

/// Cuts the logs of the run in `dir` back to the lengths its checkpoint on disk records, as a
/// resume would: after a run that failed part way (a checkpoint it could not write), the logs
/// then end where the checkpoint does, as they did before it started.
pub fn rewind(dir: &Path) -> Result<(), RunError> {
    let header = checkpoint::read_header(&checkpoint_path(dir))?;
    let run = header.get("run").cloned().unwrap_or(Value::Null);
    for (name, key) in
        [("metrics.csv", "metrics"), ("losses.csv", "losses"), ("exploitability.csv", "exploitability")]
    {
        let file = dir.join(name);
        let Some(len) = run.get(format!("{key}_bytes")).and_then(Value::as_u64) else { continue };
        if std::fs::metadata(&file).is_ok_and(|m| m.len() > len) {
            let f = OpenOptions::new().write(true).open(&file).map_err(io(&file))?;
            f.set_len(len).map_err(io(&file))?;
        }
    }
    Ok(())
}

/// Trains until `trainer.episodes` reaches `episodes`, appending to the CSVs of `dir` (made by
/// [`start`] or [`resume`]) and checkpointing every `checkpoint_every` episodes and at the end,
/// each checkpoint carrying `user` (the caller's settings). After every round `observe` sees the
/// trainer, the games that ended and the update's losses; it may stop the run.
///
/// A non-finite loss or weight stops the run with [`RunError::Diverged`]; the last checkpoint
/// (all finite) stays as it was.
pub fn train(
    dir: &Path,
    trainer: &mut Trainer,
    episodes: u64,
    checkpoint_every: u64,
    user: &Value,
    mut observe: impl FnMut(&mut Trainer, &[Episode], Option<&[UpdateStats]>) -> ControlFlow<()>,
) -> Result<Ended, RunError> {
    let ids: Vec<String> = (0..trainer.game.n_agents()).map(|a| trainer.game.agent_id(a)).collect();
    let open = |name: &str| -> Result<BufWriter<File>, RunError> {
        let path = dir.join(name);
        Ok(BufWriter::new(OpenOptions::new().append(true).open(&path).map_err(io(&path))?))
    };
    let (mut metrics, mut losses) = (open("metrics.csv")?, open("losses.csv")?);
    let every = trainer.config.exploit_every;
    let mut exploit = if every > 0 { Some(open("exploitability.csv")?) } else { None };
    let evaluator = (every > 0)
        .then(|| {
            let solution = trainer.league.as_ref().and_then(|l| l.solution().cloned());
            crate::exploitability::Evaluator::new(
                &trainer.game,
                solution,
                trainer.config.exploit_starts,
                EXPLOIT_SEED,
            )
        })
        .transpose()
        .map_err(|source| RunError::Exploitability { episode: trainer.episodes, source })?;
    // A run resumed keeps its losses.csv's layout.
    let teacher_column = LossRow::has_teacher_column(&dir.join("losses.csv")).map_err(|e| RunError::Io {
        path: dir.join("losses.csv").display().to_string(),
        source: std::io::Error::other(e.to_string()),
    })?;
    let mut next_eval = trainer.episodes.checked_div(every).map_or(u64::MAX, |k| (k + 1) * every);
    let mut last_checkpoint = Some(trainer.episodes); // `start` checkpoints episode 0
    let mut next_checkpoint = (trainer.episodes / checkpoint_every + 1) * checkpoint_every;
    let checkpoint = |trainer: &Trainer,
                      metrics: &mut BufWriter<File>,
                      losses: &mut BufWriter<File>,
                      exploit: &mut Option<BufWriter<File>>| {
        metrics.flush().map_err(io(&dir.join("metrics.csv")))?;
        losses.flush().map_err(io(&dir.join("losses.csv")))?;
        if let Some(x) = exploit {
            x.flush().map_err(io(&dir.join("exploitability.csv")))?;
        }
        write_checkpoint(dir, trainer, user)
    };
    while trainer.episodes < episodes {
        let first = trainer.episodes;
        let Round { episodes: done, update: stats } = trainer.step()?;
        for (k, ep) in done.iter().enumerate() {
            let row = EpisodeRow {
                episode: first + k as u64 + 1,
                steps: ep.steps,
                captured: ep.captured,
                returns: ep.returns.clone(),
                opponent: trainer.league.is_some().then(|| ep.matchup.describe()),
            };
            writeln!(metrics, "{}", row.line()).map_err(io(&dir.join("metrics.csv")))?;
        }
        if let Some(stats) = &stats {
            for (i, s) in stats.iter().enumerate() {
                let term_finite = s.term_loss.is_none_or(f32::is_finite);
                if !s.critic_loss.is_finite()
                    || !s.actor_loss.is_finite()
                    || !term_finite
                    || !trainer.agents[i].is_finite()
                {
                    let kept = match last_checkpoint {
                        Some(e) => format!(
                            "the last good checkpoint (episode {e}) is kept in {}",
                            checkpoint_path(dir).display()
                        ),
                        None => "no checkpoint had been written yet".to_owned(),
                    };
                    return Err(RunError::Diverged {
                        update: trainer.updates,
                        agent: ids[i].clone(),
                        critic_loss: s.critic_loss,
                        actor_loss: s.actor_loss,
                        kept,
                    });
                }
                if trainer.updates.is_multiple_of(LOSS_EVERY) {
                    let row = LossRow {
                        update: trainer.updates,
                        agent: ids[i].clone(),
                        critic_loss: s.critic_loss,
                        // A run whose losses.csv predates the teacher's column keeps its
                        // meaning: the actor's loss with the teacher's term in it.
                        actor_loss: match (teacher_column, s.term_loss) {
                            (false, Some(term)) => s.actor_loss + term,
                            _ => s.actor_loss,
                        },
                        teacher_loss: s.term_loss.filter(|_| teacher_column),
                    };
                    writeln!(losses, "{}", row.line()).map_err(io(&dir.join("losses.csv")))?;
                }
            }
        }
        if trainer.episodes >= next_eval {
            if let (Some(ev), Some(x)) = (&evaluator, &mut exploit) {
                let t0 = std::time::Instant::now();
                let actors = std::sync::Arc::new(trainer.agents.iter().map(|a| a.actor.clone()).collect());
                let m = ev
                    .measure(&trainer.game, &actors, trainer.episodes)
                    .map_err(|source| RunError::Exploitability { episode: trainer.episodes, source })?;
                trainer.timing.exploitability += t0.elapsed().as_secs_f64();
                writeln!(x, "{}", m.row()).map_err(io(&dir.join("exploitability.csv")))?;
            }
            next_eval = (trainer.episodes / every + 1) * every;
        }
        if observe(trainer, &done, stats.as_deref()).is_break() {
            return Ok(Ended::Stopped);
        }
        if trainer.episodes >= next_checkpoint && trainer.episodes < episodes {
            checkpoint(trainer, &mut metrics, &mut losses, &mut exploit)?;
            last_checkpoint = Some(trainer.episodes);
            next_checkpoint = (trainer.episodes / checkpoint_every + 1) * checkpoint_every;
        }
    }
    checkpoint(trainer, &mut metrics, &mut losses, &mut exploit)?;
    save_weights(dir, trainer)?;
    Ok(Ended::Done)
}
