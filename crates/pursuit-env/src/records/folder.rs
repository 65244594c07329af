//! Writing a folder of games atomically, and reading one back with every check.

use super::csv_tables::{self, GameRow};
use super::summary::Summary;
use super::{FolderConfig, RecordError, RecordSet, parquet_tables};
use crate::game::{Game, State, Status};
use crate::record::{GameRecord, Outcome};
use std::fs;
use std::path::Path;

/// How [`write_folder`] treats an existing folder, and which files it writes.
#[derive(Clone, Copy, Debug)]
pub struct WriteOptions {
    /// Replace an existing folder (the old one is removed only after the new one is in place).
    pub overwrite: bool,
    /// Also write the Parquet tables.
    pub parquet: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self { overwrite: false, parquet: true }
    }
}

/// Writes `set` as the folder `dir` and returns its summary. Every file is written into a
/// temporary sibling folder that is renamed to `dir` only when complete.
pub fn write_folder(dir: &Path, set: &RecordSet, options: WriteOptions) -> Result<Summary, RecordError> {
    let game = set
        .game
        .clone()
        .validate()
        .map_err(|e| RecordError::invalid(&dir.join("config.toml"), None, e.to_string()))?;
    if dir.exists() && !options.overwrite {
        return Err(RecordError::AlreadyExists(dir.to_owned()));
    }
    let tmp = crate::atomic::begin(dir).map_err(RecordError::io(dir))?;
    let summary = match write_files(&tmp, &game, set, options) {
        Ok(s) => s,
        Err(e) => {
            crate::atomic::abandon(&tmp);
            return Err(e);
        }
    };
    crate::atomic::commit(&tmp, dir).map_err(RecordError::io(dir))?;
    Ok(summary)
}

fn write_files(
    dir: &Path,
    game: &Game,
    set: &RecordSet,
    options: WriteOptions,
) -> Result<Summary, RecordError> {
    csv_tables::write_trajectories(&dir.join("trajectories.csv"), game, &set.games)?;
    csv_tables::write_games(&dir.join("games.csv"), game, &set.games)?;
    if options.parquet {
        parquet_tables::write_trajectories(&dir.join("trajectories.parquet"), game, &set.games)?;
        parquet_tables::write_games(&dir.join("games.parquet"), game, &set.games)?;
    }
    let config = FolderConfig { run: set.run.clone(), game: set.game.clone() };
    let path = dir.join("config.toml");
    let text = toml::to_string(&config).map_err(|e| RecordError::invalid(&path, None, e.to_string()))?;
    fs::write(&path, text).map_err(RecordError::io(&path))?;
    let summary = Summary::of(&set.game, &set.games);
    let path = dir.join("summary.json");
    let mut text = serde_json::to_string_pretty(&summary).expect("a summary always serialises");
    text.push('\n');
    fs::write(&path, text).map_err(RecordError::io(&path))?;
    Ok(summary)
}

/// Reads the folder `dir` back and checks it whole (see the [module docs](super)).
pub fn read_folder(dir: &Path) -> Result<RecordSet, RecordError> {
    if !dir.is_dir() {
        return Err(RecordError::Missing(dir.to_owned()));
    }
    let path = dir.join("config.toml");
    let text = match fs::read_to_string(&path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(RecordError::Missing(path)),
        r => r.map_err(RecordError::io(&path))?,
    };
    let config: FolderConfig = toml::from_str(&text)
        .map_err(|e| RecordError::invalid(&path, None, e.to_string().trim().to_owned()))?;
    let game =
        config.game.clone().validate().map_err(|e| RecordError::invalid(&path, None, e.to_string()))?;

    let games_path = dir.join("games.csv");
    let rows = csv_tables::read_games(&games_path, &game)?;
    if rows.len() != config.run.games {
        return Err(RecordError::invalid(
            &games_path,
            None,
            format!("has {} games, but config.toml says {}", rows.len(), config.run.games),
        ));
    }
    let traj_path = dir.join("trajectories.csv");
    let tables = csv_tables::read_trajectories(&traj_path, &game, &rows)?;
    let mut games = Vec::with_capacity(rows.len());
    let mut first_line = 2; // header is line 1
    for (g, (row, (positions, moves))) in rows.iter().zip(tables).enumerate() {
        let record =
            GameRecord { seed: row.seed, n_agents: game.n_agents(), positions, moves, outcome: row.outcome };
        replay(&game, g, &record, row, first_line, &traj_path, &games_path)?;
        first_line += record.positions.len() as u64;
        games.push(record);
    }

    let path = dir.join("summary.json");
    let text = match fs::read_to_string(&path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(RecordError::Missing(path)),
        r => r.map_err(RecordError::io(&path))?,
    };
    let stored: Summary = serde_json::from_str(&text)
        .map_err(|e| RecordError::invalid(&path, Some(e.line() as u64), e.to_string()))?;
    let actual = Summary::of(&config.game, &games);
    if stored != actual {
        return Err(RecordError::invalid(
            &path,
            None,
            format!(
                "does not match the games: it says {} games, {} captured; the tables give {} games, {} captured",
                stored.games, stored.captured, actual.games, actual.captured
            ),
        ));
    }
    Ok(RecordSet { run: config.run, game: config.game, games })
}

/// Plays the recorded moves under the rules and checks every position and the outcome.
fn replay(
    game: &Game,
    g: usize,
    record: &GameRecord,
    row: &GameRow,
    first_line: u64,
    traj_path: &Path,
    games_path: &Path,
) -> Result<(), RecordError> {
    let n = game.n_agents() as u64;
    let line_of = |t: usize, a: usize| first_line + t as u64 * n + a as u64;
    let mut state: State = game
        .state_at(record.positions_at(0).to_vec())
        .map_err(|e| RecordError::invalid(traj_path, Some(line_of(0, 0)), format!("game {g} start {e}")))?;
    for t in 0..record.steps() {
        if state.status.is_done() {
            return Err(RecordError::invalid(
                traj_path,
                Some(line_of(t, 0)),
                format!(
                    "game {g} is over at step {t} by the rules, but its rows go on to step {}",
                    record.steps()
                ),
            ));
        }
        game.step(&mut state, record.moves_at(t));
        for (a, (&want, &got)) in state.positions.iter().zip(record.positions_at(t + 1)).enumerate() {
            if want != got {
                return Err(RecordError::invalid(
                    traj_path,
                    Some(line_of(t + 1, a)),
                    format!(
                        "game {g} step {}: {} is on {got}, but its move '{}' at step {t} leads to {want}",
                        t + 1,
                        game.agent_id(a),
                        record.moves_at(t)[a]
                    ),
                ));
            }
        }
    }
    if state.status == Status::Running {
        return Err(RecordError::invalid(
            games_path,
            Some(row.line),
            format!(
                "game {g} stops at step {} but is not over by the rules (no capture, max_steps not reached)",
                record.steps()
            ),
        ));
    }
    let expected = Outcome::of(game, &state);
    if expected != record.outcome {
        return Err(RecordError::invalid(
            games_path,
            Some(row.line),
            format!("game {g}: the outcome does not match its trajectory (expected {expected:?})"),
        ));
    }
    Ok(())
}
