//! Writing a folder of games atomically, and reading one back with every check.

use super::csv_tables::{self, CsvWriter, GameRow};
use super::parquet_tables::{self, ParquetWriter};
use super::summary::{Summary, SummaryBuilder};
use super::{FolderConfig, RecordError, RecordSet, RunInfo};
use crate::config::GameConfig;
use crate::game::{Game, State, Status};
use crate::record::{GameRecord, Outcome};
use pursuit_io::files::{CONFIG_LIMIT, read_text};
use pursuit_io::output::{Kind, OutputDir};
use std::fs;
use std::path::{Path, PathBuf};

/// A folder of games, whichever command wrote it (`simulate`, `eval`, `exploit`'s games,
/// Python's `records.write`).
pub const GAMES: Kind = Kind::whole("games");

/// How [`write_folder`] treats an existing folder, and which files it writes.
#[derive(Clone, Debug)]
pub struct WriteOptions {
    /// Replace an existing folder, if it is one pursuit wrote (see [`pursuit_io::output`]); the old
    /// one is removed only after the new one is in place.
    pub overwrite: bool,
    /// Also write the Parquet tables.
    pub parquet: bool,
    /// The command writing the folder, recorded in its marker (e.g. `simulate`).
    pub command: String,
    /// Files the writer reads: a folder holding one of them is never replaced.
    pub inputs: Vec<PathBuf>,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self { overwrite: false, parquet: true, command: "records".into(), inputs: Vec::new() }
    }
}

/// Writes `set` as the folder `dir` and returns its summary. Every file is written into a
/// temporary sibling folder that is renamed to `dir` only when complete.
pub fn write_folder(dir: &Path, set: &RecordSet, options: WriteOptions) -> Result<Summary, RecordError> {
    let mut w = FolderWriter::create(dir, set.run.clone(), set.game.clone(), options)?;
    w.push(&set.games)?;
    w.finish()
}

/// A folder of games written as the games arrive, so a set of any size is written in bounded
/// memory: [`FolderWriter::push`] appends games to the tables, [`FolderWriter::finish`] writes
/// `config.toml` and `summary.json` and renames the folder into place. Dropped unfinished (an
/// error, a panic), it removes its temporary folder and leaves `dir` as it was.
pub struct FolderWriter {
    out: Option<OutputDir>,
    tmp: PathBuf,
    game: Game,
    run: RunInfo,
    config: GameConfig,
    csv: Option<CsvWriter>,
    parquet: Option<ParquetWriter>,
    summary: SummaryBuilder,
    written: usize,
}

impl FolderWriter {
    /// Claims `dir` (see [`pursuit_io::output::OutputDir::create`]) and starts the tables in a
    /// temporary sibling. `run.games` is set to the number of games pushed when finished.
    pub fn create(
        dir: &Path,
        run: RunInfo,
        config: GameConfig,
        options: WriteOptions,
    ) -> Result<Self, RecordError> {
        let game = config
            .clone()
            .validate()
            .map_err(|e| RecordError::invalid(&dir.join("config.toml"), None, e.to_string()))?;
        let out = OutputDir::create(dir, &GAMES, &options.command, options.overwrite, &options.inputs)?;
        let tmp = out.begin()?;
        let mut w = Self {
            out: Some(out),
            tmp,
            summary: SummaryBuilder::new(&config),
            game,
            run,
            config,
            csv: None,
            parquet: None,
            written: 0,
        };
        w.csv = Some(CsvWriter::create(&w.tmp, &w.game)?);
        if options.parquet {
            w.parquet = Some(ParquetWriter::create(&w.tmp, &w.game)?);
        }
        Ok(w)
    }

    /// Appends `games` (numbered on from the games pushed before).
    pub fn push(&mut self, games: &[GameRecord]) -> Result<(), RecordError> {
        if let Some(g) = games.iter().find(|g| g.n_agents != self.game.n_agents()) {
            return Err(RecordError::invalid(
                &self.tmp,
                None,
                format!("a game of {} agents does not fit this game of {}", g.n_agents, self.game.n_agents()),
            ));
        }
        if let Some(csv) = &mut self.csv {
            csv.push(&self.game, self.written, games)?;
        }
        if let Some(pq) = &mut self.parquet {
            pq.push(&self.game, self.written, games)?;
        }
        for g in games {
            self.summary.add(g);
        }
        self.written += games.len();
        Ok(())
    }

    /// Names the players in `config.toml` (as the players call themselves once built).
    pub fn set_players(&mut self, pursuers: String, evader: String) {
        self.run.pursuers = pursuers;
        self.run.evader = evader;
    }

    /// Games pushed so far.
    pub fn written(&self) -> usize {
        self.written
    }

    /// Completes the folder and renames it into place; returns its summary.
    pub fn finish(mut self) -> Result<Summary, RecordError> {
        if let Some(csv) = self.csv.take() {
            csv.finish()?;
        }
        if let Some(pq) = self.parquet.take() {
            pq.finish(&self.game)?;
        }
        self.run.games = self.written;
        let config = FolderConfig { run: self.run.clone(), game: self.config.clone() };
        let path = self.tmp.join("config.toml");
        let text = toml::to_string(&config).map_err(|e| RecordError::invalid(&path, None, e.to_string()))?;
        fs::write(&path, text).map_err(RecordError::io(&path))?;
        let summary = std::mem::replace(&mut self.summary, SummaryBuilder::new(&self.config)).finish();
        let path = self.tmp.join("summary.json");
        let mut text = serde_json::to_string_pretty(&summary).expect("a summary always serialises");
        text.push('\n');
        fs::write(&path, text).map_err(RecordError::io(&path))?;
        let mut out = self.out.take().expect("finished once");
        out.commit(&self.tmp)?;
        Ok(summary)
    }
}

impl Drop for FolderWriter {
    fn drop(&mut self) {
        if self.out.is_some() {
            self.csv = None;
            self.parquet = None;
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Reads the folder `dir` back and checks it whole (see the [module docs](super)).
pub fn read_folder(dir: &Path) -> Result<RecordSet, RecordError> {
    if !dir.is_dir() {
        return Err(RecordError::Missing(dir.to_owned()));
    }
    let path = dir.join("config.toml");
    let text = match read_text(&path, CONFIG_LIMIT) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(RecordError::Missing(path)),
        r => r.map_err(RecordError::io(&path))?,
    };
    let table: toml::Table =
        text.parse().map_err(|e| RecordError::invalid(&path, None, crate::load::toml_message(&text, &e)))?;
    let config: FolderConfig =
        toml::Value::Table(table.clone()).try_into().map_err(|e: toml::de::Error| {
            RecordError::invalid(&path, None, pursuit_io::files::short(e.message()))
        })?;
    // A folder records every rule of its game (only `start` may be absent): a setting missing
    // from a damaged or hand-edited file would silently take its default.
    let all = toml::Table::try_from(GameConfig::default()).expect("a configuration serialises");
    let given = table.get("game").and_then(toml::Value::as_table);
    if let Some(missing) = all.keys().find(|k| given.is_none_or(|g| !g.contains_key(*k))) {
        return Err(RecordError::invalid(
            &path,
            None,
            format!("game.{missing} is missing: a folder of games records every rule of its game"),
        ));
    }
    let game =
        config.game.clone().validate().map_err(|e| RecordError::invalid(&path, None, e.to_string()))?;

    // The tables in memory: every row of trajectories.csv (25 bytes of text or more) becomes
    // one position (8 bytes) and one move, every row of games.csv (20 bytes or more) one row
    // of 40 bytes. Estimated from the files' sizes before anything is read.
    let traj_path = dir.join("trajectories.csv");
    let size = |p: &Path| fs::metadata(p).map(|m| m.len()).unwrap_or(0);
    pursuit_io::limits::check_memory(
        format!("reading the games of {}", dir.display()),
        size(&traj_path) / 2 + size(&dir.join("games.csv")) * 2,
        "read a smaller folder",
    )
    .map_err(|e| RecordError::invalid(dir, None, e.to_string()))?;
    let games_path = dir.join("games.csv");
    let rows = csv_tables::read_games(&games_path, &game, config.run.games)?;
    if rows.len() != config.run.games {
        return Err(RecordError::invalid(
            &games_path,
            None,
            format!("has {} games, but config.toml says {}", rows.len(), config.run.games),
        ));
    }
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
    let text = match read_text(&path, CONFIG_LIMIT) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(RecordError::Missing(path)),
        r => r.map_err(RecordError::io(&path))?,
    };
    let stored: Summary = serde_json::from_str(&text).map_err(|e| {
        RecordError::invalid(&path, Some(e.line() as u64), pursuit_io::files::short(&e.to_string()))
    })?;
    let actual = Summary::of(&config.game, &games);
    if stored != actual {
        let what = match crate::load::first_difference(&stored, &actual, "") {
            Some((field, there, here)) => format!("{field} is {there} there, {here} in the tables"),
            None => "it differs from the tables".to_owned(),
        };
        return Err(RecordError::invalid(&path, None, format!("does not match the games: {what}")));
    }
    check_parquet(dir, &game, &games)?;
    Ok(RecordSet { run: config.run, game: config.game, games })
}

/// Checks the Parquet tables, when the folder has them, against the games read from the CSV
/// tables: both present or both absent, and row for row the same.
fn check_parquet(dir: &Path, game: &Game, games: &[GameRecord]) -> Result<(), RecordError> {
    let (g_path, t_path) = (dir.join("games.parquet"), dir.join("trajectories.parquet"));
    match (g_path.exists(), t_path.exists()) {
        (false, false) => return Ok(()),
        (true, false) => return Err(RecordError::Missing(t_path)),
        (false, true) => return Err(RecordError::Missing(g_path)),
        (true, true) => {}
    }
    let ids: Vec<String> = (0..game.n_agents()).map(|a| game.agent_id(a)).collect();
    let game_rows = games.iter().enumerate().map(|(i, g)| {
        let o = &g.outcome;
        vec![
            i.to_string(),
            g.seed.to_string(),
            o.steps.to_string(),
            o.captured.to_string(),
            o.capturer.map(|c| ids[c].clone()).unwrap_or_default(),
            o.capture_location.map(|l| l.name().to_owned()).unwrap_or_default(),
        ]
    });
    parquet_tables::check_rows(&g_path, "games.csv", game_rows)?;
    let traj_rows = games.iter().enumerate().flat_map(|(i, g)| {
        let ids = &ids;
        (0..=g.steps()).flat_map(move |t| {
            (0..g.n_agents).map(move |a| {
                let p = g.positions_at(t)[a];
                let mut row =
                    vec![i.to_string(), t.to_string(), ids[a].clone(), game.role(a).name().to_owned()];
                row.extend(p.coords()[..game.dims()].iter().map(|c| c.to_string()));
                row.push(if t < g.steps() { g.moves_at(t)[a].name().to_owned() } else { String::new() });
                row
            })
        })
    });
    parquet_tables::check_rows(&t_path, "trajectories.csv", traj_rows)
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
            format!(
                "game {g}: the outcome does not match its trajectory (by the rules it is {})",
                expected.describe(game)
            ),
        ));
    }
    Ok(())
}
