//! The Parquet copies of `games.csv` and `trajectories.csv`, for large sets of games (columnar,
//! typed, compact; read directly by pandas, polars or DuckDB). Same columns and rows as the CSV
//! files; an empty CSV field (`capturer`, `capture_location`, the last step's `move`) is a null.
//!
//! Written with the `parquet` crate's low-level column writers, without Arrow, to keep the game
//! crate's dependencies small.

use super::RecordError;
use crate::game::Game;
use crate::record::GameRecord;
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, Int32Type, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::parser::parse_message_type;
use pursuit_io::files::short;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

const GAMES_SCHEMA: &str = "message games {
    REQUIRED INT64 game;
    REQUIRED INT64 seed (INTEGER(64, false));
    REQUIRED INT32 steps;
    REQUIRED BOOLEAN captured;
    OPTIONAL BYTE_ARRAY capturer (UTF8);
    OPTIONAL BYTE_ARRAY capture_location (UTF8);
}";

/// The trajectories' schema: `z` after `y` in a 3-D game, as in its CSV table.
fn trajectories_schema(three: bool) -> String {
    format!(
        "message trajectories {{
    REQUIRED INT64 game;
    REQUIRED INT32 step;
    REQUIRED BYTE_ARRAY agent (UTF8);
    REQUIRED BYTE_ARRAY role (UTF8);
    REQUIRED INT32 x;
    REQUIRED INT32 y;{}
    OPTIONAL BYTE_ARRAY move (UTF8);
}}",
        if three { "\n    REQUIRED INT32 z;" } else { "" }
    )
}

/// One column's values, with definition levels for the optional ones.
enum Column {
    I64(Vec<i64>),
    I32(Vec<i32>),
    Bool(Vec<bool>),
    Str(Vec<ByteArray>),
    OptStr(Vec<ByteArray>, Vec<i16>),
}

fn opt_str(values: &mut Vec<ByteArray>, levels: &mut Vec<i16>, s: Option<&str>) {
    match s {
        Some(s) => {
            values.push(ByteArray::from(s));
            levels.push(1);
        }
        None => levels.push(0),
    }
}

/// One Parquet table written as row groups, one per batch of games.
struct Table {
    path: PathBuf,
    writer: SerializedFileWriter<File>,
    groups: usize,
}

impl Table {
    fn create(path: &Path, schema: &str) -> Result<Self, RecordError> {
        let pq = |source| RecordError::Parquet { path: path.to_owned(), source };
        let schema = Arc::new(parse_message_type(schema).map_err(pq)?);
        let props = Arc::new(WriterProperties::builder().set_created_by("pursuit".to_owned()).build());
        let file = File::create(path).map_err(RecordError::io(path))?;
        let writer = SerializedFileWriter::new(file, schema, props).map_err(pq)?;
        Ok(Self { path: path.to_owned(), writer, groups: 0 })
    }

    fn row_group(&mut self, columns: Vec<Column>) -> Result<(), RecordError> {
        let path = &self.path;
        let pq = |source| RecordError::Parquet { path: path.clone(), source };
        let mut group = self.writer.next_row_group().map_err(pq)?;
        for column in &columns {
            let mut col = group.next_column().map_err(pq)?.expect("schema has one column per value list");
            match column {
                Column::I64(v) => col.typed::<Int64Type>().write_batch(v, None, None),
                Column::I32(v) => col.typed::<Int32Type>().write_batch(v, None, None),
                Column::Bool(v) => col.typed::<BoolType>().write_batch(v, None, None),
                Column::Str(v) => col.typed::<ByteArrayType>().write_batch(v, None, None),
                Column::OptStr(v, d) => col.typed::<ByteArrayType>().write_batch(v, Some(d), None),
            }
            .map_err(pq)?;
            col.close().map_err(pq)?;
        }
        group.close().map_err(pq)?;
        self.groups += 1;
        Ok(())
    }

    fn finish(self) -> Result<(), RecordError> {
        let pq = |source| RecordError::Parquet { path: self.path.clone(), source };
        let file = self.writer.into_inner().map_err(pq)?;
        file.sync_all().map_err(RecordError::io(&self.path))
    }
}

/// Streams `games.parquet` and `trajectories.parquet`: one row group per batch of games.
pub(crate) struct ParquetWriter {
    games: Table,
    trajectories: Table,
    ids: Vec<ByteArray>,
    roles: Vec<ByteArray>,
    /// A 3-D game: the `z` column is written.
    three: bool,
}

impl ParquetWriter {
    /// Creates both files in `dir`.
    pub(crate) fn create(dir: &Path, game: &Game) -> Result<Self, RecordError> {
        Ok(Self {
            games: Table::create(&dir.join("games.parquet"), GAMES_SCHEMA)?,
            trajectories: Table::create(
                &dir.join("trajectories.parquet"),
                &trajectories_schema(game.dims() == 3),
            )?,
            ids: (0..game.n_agents()).map(|a| ByteArray::from(game.agent_id(a).as_str())).collect(),
            roles: (0..game.n_agents()).map(|a| ByteArray::from(game.role(a).name())).collect(),
            three: game.dims() == 3,
        })
    }

    /// Appends `games` (the first is game number `first`) as one row group of each table.
    pub(crate) fn push(
        &mut self,
        game: &Game,
        first: usize,
        games: &[GameRecord],
    ) -> Result<(), RecordError> {
        self.games.row_group(games_columns(game, first, games))?;
        self.trajectories.row_group(self.trajectory_columns(first, games))?;
        Ok(())
    }

    /// Closes both files (an empty set still gets its one, empty, row group).
    pub(crate) fn finish(mut self, game: &Game) -> Result<(), RecordError> {
        if self.games.groups == 0 {
            self.push(game, 0, &[])?;
        }
        self.games.finish()?;
        self.trajectories.finish()
    }

    fn trajectory_columns(&self, first: usize, games: &[GameRecord]) -> Vec<Column> {
        let rows: usize = games.iter().map(|g| g.positions.len()).sum();
        let mut cols = (
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
        );
        let mut zs = Vec::with_capacity(if self.three { rows } else { 0 });
        for (k, g) in games.iter().enumerate() {
            for t in 0..=g.steps() {
                for (a, p) in g.positions_at(t).iter().enumerate() {
                    cols.0.push((first + k) as i64);
                    cols.1.push(t as i32);
                    cols.2.push(self.ids[a].clone());
                    cols.3.push(self.roles[a].clone());
                    cols.4.push(p.x);
                    cols.5.push(p.y);
                    if self.three {
                        zs.push(p.z);
                    }
                    let m = (t < g.steps()).then(|| g.moves_at(t)[a].name());
                    opt_str(&mut cols.6, &mut cols.7, m);
                }
            }
        }
        let mut columns = vec![
            Column::I64(cols.0),
            Column::I32(cols.1),
            Column::Str(cols.2),
            Column::Str(cols.3),
            Column::I32(cols.4),
            Column::I32(cols.5),
        ];
        if self.three {
            columns.push(Column::I32(zs));
        }
        columns.push(Column::OptStr(cols.6, cols.7));
        columns
    }
}

fn games_columns(game: &Game, first: usize, games: &[GameRecord]) -> Vec<Column> {
    let n = games.len();
    let (mut ids, mut seeds, mut steps, mut captured) =
        (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut cap, mut cap_d, mut loc, mut loc_d) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, g) in games.iter().enumerate() {
        ids.push((first + k) as i64);
        // Stored as the same 64 bits; the column's logical type says unsigned.
        seeds.push(g.seed as i64);
        steps.push(g.outcome.steps as i32);
        captured.push(g.outcome.captured);
        let capturer = g.outcome.capturer.map(|c| game.agent_id(c));
        opt_str(&mut cap, &mut cap_d, capturer.as_deref());
        opt_str(&mut loc, &mut loc_d, g.outcome.capture_location.map(|l| l.name()));
    }
    vec![
        Column::I64(ids),
        Column::I64(seeds),
        Column::I32(steps),
        Column::Bool(captured),
        Column::OptStr(cap, cap_d),
        Column::OptStr(loc, loc_d),
    ]
}

thread_local! {
    /// Set while this thread reads a Parquet file under [`contained`].
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs a read of the `parquet` crate on `path`, turning a panic into an error.
///
/// The crate panics on some damaged files (assertions in its metadata decoding; seen here in
/// fuzzing: "column start and length should not be negative", and reported upstream for other
/// fields, e.g. apache/arrow-rs#9705), where it should return an error. A damaged file given by
/// a user must end in a one-line refusal, so the read is contained: the panic is caught, and a
/// panic hook installed once stays silent for such reads (and defers to the previous hook for
/// every other panic).
fn contained<T>(path: &Path, read: impl FnOnce() -> Result<T, RecordError>) -> Result<T, RecordError> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(std::cell::Cell::get) {
                previous(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(read));
    QUIET.with(|q| q.set(false));
    result.unwrap_or_else(|_| {
        Err(RecordError::invalid(path, None, "is not a valid Parquet file (its metadata is damaged)"))
    })
}

/// Checks that the Parquet table at `path` holds exactly the rows `expected` gives (the rows of
/// the CSV table, formatted as there), naming the first row that differs.
pub(crate) fn check_rows(
    path: &Path,
    csv_name: &str,
    expected: impl Iterator<Item = Vec<String>>,
) -> Result<(), RecordError> {
    contained(path, || check_rows_inner(path, csv_name, expected))
}

fn check_rows_inner(
    path: &Path,
    csv_name: &str,
    expected: impl Iterator<Item = Vec<String>>,
) -> Result<(), RecordError> {
    let pq = |source| RecordError::Parquet { path: path.to_owned(), source };
    let file = File::open(path).map_err(RecordError::io(path))?;
    let reader = SerializedFileReader::new(file).map_err(pq)?;
    let mut rows = reader.get_row_iter(None).map_err(pq)?;
    for (i, want) in expected.enumerate() {
        let Some(row) = rows.next() else {
            return Err(RecordError::invalid(
                path,
                None,
                format!("ends at row {i}, before the rows of {csv_name} end"),
            ));
        };
        let got = fields(&row.map_err(pq)?);
        if got != want {
            return Err(RecordError::invalid(
                path,
                None,
                format!(
                    "row {i} is '{}', but {csv_name} says '{}'",
                    short(&got.join(",")),
                    short(&want.join(","))
                ),
            ));
        }
    }
    if rows.next().is_some() {
        return Err(RecordError::invalid(path, None, format!("has rows beyond those of {csv_name}")));
    }
    Ok(())
}

fn fields(row: &parquet::record::Row) -> Vec<String> {
    row.get_column_iter()
        .map(|(_, f)| match f {
            Field::Null => String::new(),
            Field::Str(s) => s.clone(),
            Field::Bool(b) => b.to_string(),
            Field::Int(v) => v.to_string(),
            Field::Long(v) => v.to_string(),
            Field::ULong(v) => v.to_string(),
            other => other.to_string(),
        })
        .collect()
}

fn read_rows(path: &Path) -> Result<Vec<Vec<String>>, RecordError> {
    contained(path, || read_rows_inner(path))
}

fn read_rows_inner(path: &Path) -> Result<Vec<Vec<String>>, RecordError> {
    let pq = |source| RecordError::Parquet { path: path.to_owned(), source };
    let file = match File::open(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(RecordError::Missing(path.to_owned()));
        }
        r => r.map_err(RecordError::io(path))?,
    };
    let reader = SerializedFileReader::new(file).map_err(pq)?;
    let mut out = Vec::new();
    for row in reader.get_row_iter(None).map_err(pq)? {
        out.push(fields(&row.map_err(pq)?));
    }
    Ok(out)
}

/// The rows of a `games.parquet`, each field formatted as in `games.csv`.
pub fn read_games_parquet(path: &Path) -> Result<Vec<Vec<String>>, RecordError> {
    read_rows(path)
}

/// The rows of a `trajectories.parquet`, each field formatted as in `trajectories.csv`.
pub fn read_trajectories_parquet(path: &Path) -> Result<Vec<Vec<String>>, RecordError> {
    read_rows(path)
}
