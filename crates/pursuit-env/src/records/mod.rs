//! Sets of game records as folders (SPEC section 4).
//!
//! A folder holds:
//!
//! | file | content |
//! |---|---|
//! | `trajectories.csv` | `game,step,agent,role,x,y,move`: one row per game, step (`0..=steps`) and agent; `move` is the move chosen at that step, empty on the last step |
//! | `games.csv` | `game,seed,steps,captured,capturer,capture_location` |
//! | `trajectories.parquet`, `games.parquet` | the same tables in Parquet |
//! | `config.toml` | `[run]` (players, seed, games) and `[game]`, the resolved game configuration |
//! | `summary.json` | games, success rate, mean and median capture steps, capture location and capturer counts |
//!
//! [`write_folder`] (or [`FolderWriter`], which streams games of a set of any size) writes into
//! a temporary sibling folder and renames it into place when every file is complete, so a killed
//! run leaves no half-written folder; an existing folder is replaced only if pursuit wrote it
//! ([`pursuit_io::output`]). [`read_folder`] loads a
//! folder back and checks it whole: every row in place, every position reachable from the one
//! before by the recorded moves under the game's rules, every outcome as the rules judge it, and
//! the summary equal to the one the games give, and the Parquet tables, when present, equal to
//! the CSV tables row for row.

mod csv_tables;
mod folder;
mod parquet_tables;
mod summary;

pub use folder::{FolderWriter, GAMES, WriteOptions, read_folder, write_folder};
pub use parquet_tables::{read_games_parquet, read_trajectories_parquet};
pub use summary::{LocationCounts, Summary};

use crate::config::GameConfig;
use crate::record::GameRecord;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use thiserror::Error;

/// How a set of games was made: the `[run]` table of `config.toml`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunInfo {
    /// The pursuers' player, as named on the command line.
    pub pursuers: String,
    /// The evader's player.
    pub evader: String,
    /// The master seed.
    pub seed: u64,
    /// Number of games.
    pub games: usize,
}

/// A set of games with everything needed to read them back: how they were made and the rules.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordSet {
    /// Players and seed.
    pub run: RunInfo,
    /// The game's rules.
    pub game: GameConfig,
    /// The games, in order (`game` column `0..games`).
    pub games: Vec<GameRecord>,
}

/// The contents of `config.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FolderConfig {
    pub run: RunInfo,
    pub game: GameConfig,
}

/// What went wrong reading or writing a folder of games.
#[derive(Debug, Error)]
pub enum RecordError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The output folder cannot be written (it exists, is not pursuit's, is locked, ...).
    #[error(transparent)]
    Output(#[from] pursuit_io::output::OutputError),
    /// A file of the folder is missing.
    #[error("{0} is missing: not a complete folder of games")]
    Missing(PathBuf),
    /// A file's content breaks the format or disagrees with the rest of the folder.
    #[error("{path}{}: {message}", line.map(|l| format!(" line {l}")).unwrap_or_default())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The 1-based line, for CSV files.
        line: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// A Parquet file could not be written or read.
    #[error("{path}: {source}")]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: parquet::errors::ParquetError,
    },
}

impl RecordError {
    pub(crate) fn invalid(path: &std::path::Path, line: Option<u64>, message: impl Into<String>) -> Self {
        RecordError::Invalid { path: path.to_owned(), line, message: message.into() }
    }

    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| RecordError::Io { path: path.to_owned(), source }
    }
}
