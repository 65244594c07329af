//! Sets of games from Python, written as the folders every command reads (`read_folder`
//! checks them back whole), and folders checked before pandas reads their tables.

use crate::moves::to_move;
use crate::settings::Rules;
use pursuit_env::records::{FolderWriter, WriteOptions, read_folder};
use pursuit_env::{Game, GameRecord, Move, Outcome, Pos, RecordError, RunInfo};
use pursuit_io::output::OutputError;
use pyo3::exceptions::{PyFileExistsError, PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A folder error as the Python exception a user expects: an existing output folder is a
/// `FileExistsError`, a missing file a `FileNotFoundError`, a file that cannot be read an
/// `OSError`, and a folder that breaks the
/// format a `ValueError` naming the file and line.
pub fn record_error(e: RecordError) -> PyErr {
    let text = e.to_string();
    match e {
        RecordError::Output(e) => output_error(e),
        RecordError::Missing(_) => PyFileNotFoundError::new_err(text),
        RecordError::Io { .. } => PyOSError::new_err(text),
        _ => PyValueError::new_err(text),
    }
}

/// An output folder refused: one that exists is a `FileExistsError` in the Python API's words
/// (`overwrite=True`, not `--overwrite`); any other refusal a `ValueError` with its text.
pub fn output_error(e: OutputError) -> PyErr {
    match e {
        OutputError::AlreadyExists(p) => PyFileExistsError::new_err(format!(
            "{} already exists (choose another folder, or pass overwrite=True to replace a folder pursuit wrote)",
            p.display()
        )),
        e => crate::settings::value_error(e.into()),
    }
}

/// Games of one game variant, ready to be written as a folder.
#[pyclass(module = "pursuit._native")]
pub struct Games {
    game: Game,
    records: Vec<GameRecord>,
}

impl Games {
    /// A set of `records` of `game`.
    pub fn from_records(game: Game, records: Vec<GameRecord>) -> Self {
        Self { game, records }
    }

    /// Refuses `other` unless its games are of this set's game.
    fn same_game(&self, other: &Games) -> PyResult<()> {
        match pursuit_env::load::first_difference(self.game.config(), other.game.config(), "game") {
            None => Ok(()),
            Some((field, a, b)) => {
                Err(PyValueError::new_err(format!("the games are of another game: {field} is {b}, not {a}")))
            }
        }
    }
}

#[pymethods]
impl Games {
    /// An empty set of games of `rules`.
    #[new]
    fn new(rules: &Rules) -> Self {
        Self { game: rules.game.clone(), records: Vec::new() }
    }

    fn __len__(&self) -> usize {
        self.records.len()
    }

    /// Appends the games of `other`, which must be of the same game.
    fn extend(&mut self, other: &Games) -> PyResult<()> {
        if other.game.config() != self.game.config() {
            let (field, a, b) =
                pursuit_env::load::first_difference(self.game.config(), other.game.config(), "game")
                    .unwrap_or_default();
            return Err(PyValueError::new_err(format!(
                "the games are of another game: {field} is {b}, this set's is {a}"
            )));
        }
        self.records.extend(other.records.iter().cloned());
        Ok(())
    }

    /// Appends one game played from `start` (`[[x, y], ...]`, pursuers then the evader) by
    /// `moves` (one row of actions per round, agents in order), replayed under the rules:
    /// the game must end (capture or escape) exactly at its last row. `seed` is recorded.
    /// With `positions` (`[[[x, y], ...], ...]`, every step's cells), each step of the replay
    /// must be where `positions` says: a table whose cells disagree with its moves is refused.
    #[pyo3(signature = (start, moves, seed=None, positions=None))]
    fn append(
        &mut self,
        start: &Bound<'_, PyAny>,
        moves: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
        positions: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        // Each argument named with its form when it is not of it (an OverflowError or a
        // TypeError of the conversion said neither).
        let start: Vec<Vec<i32>> = crate::settings::extract("start", "a list of [x, y] cells", start)?;
        let moves: Vec<Vec<i64>> =
            crate::settings::extract("moves", "a list of rows of actions (0-4, 0-6 in 3-D)", moves)?;
        let seed: u64 = match seed {
            Some(s) => crate::settings::extract("seed", "an integer from 0 to 2**64 - 1", s)?,
            None => 0,
        };
        let positions: Option<Vec<Vec<Vec<i32>>>> = positions
            .map(|p| crate::settings::extract("positions", "a list of steps of [x, y] cells", p))
            .transpose()?;
        let n_agents = self.game.n_agents();
        if let Some(p) = &positions {
            if let Some((t, row)) = p.iter().enumerate().find(|(_, row)| row.len() != n_agents) {
                return Err(PyValueError::new_err(format!(
                    "game {}: step {t} of positions gives {} cells, the game has {n_agents} agents",
                    self.records.len(),
                    row.len()
                )));
            }
            if p.first().is_some_and(|first| *first != start) {
                return Err(PyValueError::new_err(format!(
                    "game {}: step 0 of positions is not the start",
                    self.records.len()
                )));
            }
        }
        if let Some(p) = &positions
            && p.len() != moves.len() + 1
        {
            return Err(PyValueError::new_err(format!(
                "game {}: {} steps of positions for {} rounds of moves (one more is the start)",
                self.records.len(),
                p.len(),
                moves.len()
            )));
        }
        let g = &self.game;
        let index = self.records.len();
        let here = |what: String| PyValueError::new_err(format!("game {index}: {what}"));
        // A cell is [x, y], or [x, y, z] in a 3-D game.
        let d = g.dims();
        let cell = |c: &[i32], what: &str| -> PyResult<Pos> {
            match *c {
                [x, y] if d == 2 => Ok(Pos::new(x, y)),
                [x, y, z] if d == 3 => Ok(Pos::new3(x, y, z)),
                _ => Err(here(format!("{what} {c:?} is not a cell of a {d}-D game ({d} numbers)"))),
            }
        };
        let start_cells: Vec<Pos> = start.iter().map(|c| cell(c, "start cell")).collect::<PyResult<_>>()?;
        let mut state = g.state_at(start_cells).map_err(|e| here(format!("start {e}")))?;
        let n = g.n_agents();
        let mut replayed = state.positions.clone();
        let mut joint = vec![Move::Stay; n];
        let mut all_moves = Vec::with_capacity(moves.len() * n);
        for (t, row) in moves.iter().enumerate() {
            if state.status.is_done() {
                return Err(here(format!(
                    "it ended after {t} rounds ({}), but {} rows of moves are given",
                    Outcome::of(g, &state).describe(g),
                    moves.len()
                )));
            }
            if row.len() != n {
                return Err(here(format!("round {t} gives {} moves, the game has {n} agents", row.len())));
            }
            for (i, &a) in row.iter().enumerate() {
                joint[i] = to_move(g, i, a, || format!("game {index}, round {t}"))?;
            }
            g.step(&mut state, &joint);
            all_moves.extend_from_slice(&joint);
            if let Some(given) = positions.as_ref().and_then(|p| p.get(t + 1)) {
                for (i, (&q, c)) in state.positions.iter().zip(given).enumerate() {
                    let p = cell(c, "a cell of positions")?;
                    if q != p {
                        return Err(here(format!(
                            "step {}: {} is at {p} in the table, but its moves take it to {q}",
                            t + 1,
                            g.agent_id(i)
                        )));
                    }
                }
            }
            replayed.extend_from_slice(&state.positions);
        }
        if !state.status.is_done() {
            return Err(here(format!(
                "it has not ended after its {} rounds (a folder holds finished games)",
                moves.len()
            )));
        }
        self.records.push(GameRecord {
            seed,
            n_agents: n,
            positions: replayed,
            moves: all_moves,
            outcome: Outcome::of(g, &state),
        });
        Ok(())
    }

    /// Rounds played in each game.
    #[getter]
    fn steps(&self) -> Vec<u32> {
        self.records.iter().map(|r| r.outcome.steps).collect()
    }

    /// Whether each game ended in a capture.
    #[getter]
    fn captured(&self) -> Vec<bool> {
        self.records.iter().map(|r| r.outcome.captured).collect()
    }

    /// Each game's seed.
    #[getter]
    fn seeds(&self) -> Vec<u64> {
        self.records.iter().map(|r| r.seed).collect()
    }
}

/// Writes the games of `games` (sets of one game) as the folder `folder` (atomically: complete
/// or not at all; an existing folder only with `overwrite`, and only one pursuit wrote).
/// Returns `summary.json`'s text.
#[pyfunction]
#[pyo3(signature = (folder, games, pursuers, evader, seed, overwrite=false, parquet=true))]
#[allow(clippy::too_many_arguments)] // the Python function's keyword arguments
pub fn write_folder(
    py: Python<'_>,
    folder: PathBuf,
    games: Vec<PyRef<'_, Games>>,
    pursuers: String,
    evader: String,
    seed: u64,
    overwrite: bool,
    parquet: bool,
) -> PyResult<String> {
    let empty = || PyValueError::new_err("no games to write: a folder holds at least one game");
    let first = games.first().ok_or_else(empty)?;
    for other in &games[1..] {
        first.same_game(other)?;
    }
    let records: Vec<GameRecord> = games.iter().flat_map(|g| g.records.iter().cloned()).collect();
    if records.is_empty() {
        return Err(empty());
    }
    let config = first.game.config().clone();
    let run = RunInfo { pursuers, evader, seed, games: records.len() };
    let options =
        WriteOptions { overwrite, parquet, command: "python records.write".into(), inputs: Vec::new() };
    let summary = py.detach(move || -> Result<_, RecordError> {
        let mut writer = FolderWriter::create(&folder, run, config, options)?;
        writer.push(&records)?;
        writer.finish()
    });
    let summary = summary.map_err(record_error)?;
    Ok(serde_json::to_string(&summary).expect("a summary serialises"))
}

/// Reads the folder `folder` and checks it whole, as every command does; returns its
/// `[run]` and `[game]` tables as JSON.
#[pyfunction]
pub fn check_folder(py: Python<'_>, folder: PathBuf) -> PyResult<(String, String)> {
    let set = py.detach(|| read_folder(&folder)).map_err(record_error)?;
    Ok((
        serde_json::to_string(&set.run).expect("run info serialises"),
        serde_json::to_string(&set.game).expect("a game configuration serialises"),
    ))
}
