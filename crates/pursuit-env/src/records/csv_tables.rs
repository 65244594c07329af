//! The CSV tables of a folder of games: `games.csv` and `trajectories.csv`.

use super::RecordError;
use crate::game::{CaptureLocation, Game};
use crate::geometry::{Move, Pos};
use crate::record::{GameRecord, Outcome};
use pursuit_io::files::short;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub(crate) const GAMES_HEADER: [&str; 6] =
    ["game", "seed", "steps", "captured", "capturer", "capture_location"];
pub(crate) const TRAJECTORIES_HEADER: [&str; 7] = ["game", "step", "agent", "role", "x", "y", "move"];
/// A 3-D game's `trajectories.csv` header: `z` after `y`.
pub(crate) const TRAJECTORIES_HEADER_3D: [&str; 8] = ["game", "step", "agent", "role", "x", "y", "z", "move"];

/// The `trajectories.csv` header of `game`: 2-D's seven columns, or eight with `z` in 3-D.
pub(crate) fn trajectories_header(game: &Game) -> &'static [&'static str] {
    if game.dims() == 3 { &TRAJECTORIES_HEADER_3D } else { &TRAJECTORIES_HEADER }
}

/// `a, b or c`: the names a field may take, for a message.
pub(crate) fn one_of(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

fn csv_err(path: &Path, e: csv::Error) -> RecordError {
    let line = e.position().map(|p| p.line());
    let text = e.to_string();
    let message = match e.into_kind() {
        csv::ErrorKind::Io(source) => return RecordError::Io { path: path.to_owned(), source },
        csv::ErrorKind::Utf8 { err, .. } => format!("is not UTF-8 text (field {})", err.field() + 1),
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("has {len} fields where the header has {expected_len}")
        }
        _ => format!("is not valid CSV ({})", short(&text)),
    };
    RecordError::invalid(path, line, message)
}

/// Streams `games.csv` and `trajectories.csv` as games arrive.
pub(crate) struct CsvWriter {
    games_path: PathBuf,
    traj_path: PathBuf,
    games: BufWriter<File>,
    traj: BufWriter<File>,
    ids: Vec<String>,
}

impl CsvWriter {
    /// Creates both files in `dir` with their headers.
    pub(crate) fn create(dir: &Path, game: &Game) -> Result<Self, RecordError> {
        let games_path = dir.join("games.csv");
        let traj_path = dir.join("trajectories.csv");
        let open = |p: &Path| -> Result<BufWriter<File>, RecordError> {
            Ok(BufWriter::with_capacity(1 << 20, File::create(p).map_err(RecordError::io(p))?))
        };
        let mut w = Self {
            games: open(&games_path)?,
            traj: open(&traj_path)?,
            ids: (0..game.n_agents()).map(|a| game.agent_id(a)).collect(),
            games_path,
            traj_path,
        };
        writeln!(w.games, "{}", GAMES_HEADER.join(",")).map_err(RecordError::io(&w.games_path))?;
        writeln!(w.traj, "{}", trajectories_header(game).join(",")).map_err(RecordError::io(&w.traj_path))?;
        Ok(w)
    }

    /// Appends `games`, the first of which is game number `first`. Every field is a number or a
    /// fixed identifier, so no quoting is ever needed: rows are written directly, which is
    /// several times faster than a generic CSV writer.
    pub(crate) fn push(
        &mut self,
        game: &Game,
        first: usize,
        games: &[GameRecord],
    ) -> Result<(), RecordError> {
        let three = game.dims() == 3;
        for (k, g) in games.iter().enumerate() {
            let i = first + k;
            let o = &g.outcome;
            let capturer = o.capturer.map(|c| self.ids[c].as_str()).unwrap_or_default();
            let location = o.capture_location.map(|l| l.name()).unwrap_or_default();
            writeln!(self.games, "{i},{},{},{},{capturer},{location}", g.seed, o.steps, o.captured)
                .map_err(RecordError::io(&self.games_path))?;
            for t in 0..=g.steps() {
                for (a, p) in g.positions_at(t).iter().enumerate() {
                    let m = if t < g.steps() { g.moves_at(t)[a].name() } else { "" };
                    let role = game.role(a).name();
                    let id = &self.ids[a];
                    if three {
                        writeln!(self.traj, "{i},{t},{id},{role},{},{},{},{m}", p.x, p.y, p.z)
                    } else {
                        writeln!(self.traj, "{i},{t},{id},{role},{},{},{m}", p.x, p.y)
                    }
                    .map_err(RecordError::io(&self.traj_path))?;
                }
            }
        }
        Ok(())
    }

    /// Flushes both files to disk.
    pub(crate) fn finish(self) -> Result<(), RecordError> {
        for (path, mut w) in [(self.games_path, self.games), (self.traj_path, self.traj)] {
            w.flush().map_err(RecordError::io(&path))?;
            w.get_ref().sync_all().map_err(RecordError::io(&path))?;
        }
        Ok(())
    }
}

/// One row of `games.csv`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct GameRow {
    pub seed: u64,
    pub outcome: Outcome,
    pub line: u64,
}

fn reader(path: &Path) -> Result<csv::Reader<File>, RecordError> {
    let file = match File::open(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(RecordError::Missing(path.to_owned()));
        }
        r => r.map_err(RecordError::io(path))?,
    };
    // A device or a pipe (a link to /dev/zero) never ends: only a regular file is read, and
    // its size is checked against memory before (see `read_folder`).
    if !file.metadata().map_err(RecordError::io(path))?.is_file() {
        return Err(RecordError::invalid(path, None, "is not a regular file"));
    }
    Ok(csv::ReaderBuilder::new().has_headers(true).from_reader(file))
}

fn check_header(path: &Path, r: &mut csv::Reader<File>, expected: &[&str]) -> Result<(), RecordError> {
    let header = r.headers().map_err(|e| csv_err(path, e))?;
    if header.iter().ne(expected.iter().copied()) {
        return Err(RecordError::invalid(
            path,
            Some(1),
            format!(
                "header must be '{}', found '{}'",
                expected.join(","),
                short(&header.iter().collect::<Vec<_>>().join(","))
            ),
        ));
    }
    Ok(())
}

fn field<T: std::str::FromStr>(
    path: &Path,
    line: u64,
    rec: &csv::StringRecord,
    index: usize,
    name: &str,
) -> Result<T, RecordError> {
    let s = rec.get(index).unwrap_or("");
    s.parse()
        .map_err(|_| RecordError::invalid(path, Some(line), format!("{name} '{}' is not valid", short(s))))
}

/// Reads `games.csv`.
/// Reads `games.csv`, which must hold `expected` rows (reading stops past them).
pub(crate) fn read_games(path: &Path, game: &Game, expected: usize) -> Result<Vec<GameRow>, RecordError> {
    let mut r = reader(path)?;
    check_header(path, &mut r, &GAMES_HEADER)?;
    let mut rows = Vec::new();
    for rec in r.records() {
        if rows.len() == expected {
            return Err(RecordError::invalid(
                path,
                rec.ok().and_then(|r| r.position().map(|p| p.line())),
                format!("has more than the {expected} games config.toml says"),
            ));
        }
        let rec = rec.map_err(|e| csv_err(path, e))?;
        let line = rec.position().map_or(0, |p| p.line());
        let index: usize = field(path, line, &rec, 0, "game")?;
        if index != rows.len() {
            return Err(RecordError::invalid(
                path,
                Some(line),
                format!("game {index} out of order: expected game {}", rows.len()),
            ));
        }
        let seed: u64 = field(path, line, &rec, 1, "seed")?;
        let steps: u32 = field(path, line, &rec, 2, "steps")?;
        let max_steps = game.config().max_steps;
        if steps > max_steps {
            return Err(RecordError::invalid(
                path,
                Some(line),
                format!("steps {steps} is more than the game's max_steps {max_steps}"),
            ));
        }
        let captured: bool = field(path, line, &rec, 3, "captured")?;
        let capturer = match &rec[4] {
            "" => None,
            id => Some(game.agent_index(id).filter(|&i| i < game.n_pursuers()).ok_or_else(|| {
                RecordError::invalid(
                    path,
                    Some(line),
                    format!("capturer '{}' is not a pursuer of this game", short(id)),
                )
            })?),
        };
        let capture_location = match &rec[5] {
            "" => None,
            s => Some(
                CaptureLocation::from_name(s).filter(|l| game.capture_locations().contains(l)).ok_or_else(
                    || {
                        let names: Vec<&str> = game.capture_locations().iter().map(|l| l.name()).collect();
                        RecordError::invalid(
                            path,
                            Some(line),
                            format!(
                                "capture_location '{}' is not {} (a {}-D game's locations)",
                                short(s),
                                one_of(&names),
                                game.dims()
                            ),
                        )
                    },
                )?,
            ),
        };
        if captured != capturer.is_some() || captured != capture_location.is_some() {
            return Err(RecordError::invalid(
                path,
                Some(line),
                "captured, capturer and capture_location disagree (a captured game names both, an escape neither)",
            ));
        }
        rows.push(GameRow { seed, outcome: Outcome { steps, captured, capturer, capture_location }, line });
    }
    Ok(rows)
}

/// One game's rows of `trajectories.csv`: its positions and moves, flat as in `GameRecord`.
pub(crate) type Trajectory = (Vec<Pos>, Vec<Move>);

/// Reads `trajectories.csv` into per-game positions and moves, checking that the rows are
/// exactly those `rows` announce, in order.
pub(crate) fn read_trajectories(
    path: &Path,
    game: &Game,
    rows: &[GameRow],
) -> Result<Vec<Trajectory>, RecordError> {
    let mut r = reader(path)?;
    let header = trajectories_header(game);
    check_header(path, &mut r, header)?;
    let three = game.dims() == 3;
    let move_names: Vec<&str> = game.moves().iter().map(|m| m.name()).collect();
    let n = game.n_agents();
    let ids: Vec<String> = (0..n).map(|a| game.agent_id(a)).collect();
    let mut records = r.records();
    let mut out = Vec::with_capacity(rows.len());
    let mut last_line = 1;
    for (g, row) in rows.iter().enumerate() {
        let steps = row.outcome.steps as usize;
        let mut positions = Vec::with_capacity((steps + 1) * n);
        let mut moves = Vec::with_capacity(steps * n);
        for t in 0..=steps {
            for (a, id) in ids.iter().enumerate() {
                let Some(rec) = records.next() else {
                    return Err(RecordError::invalid(
                        path,
                        Some(last_line + 1),
                        format!(
                            "ends early: game {g} needs rows up to step {steps}, but the file stops at step {t} (truncated?)"
                        ),
                    ));
                };
                let rec = rec.map_err(|e| csv_err(path, e))?;
                let line = rec.position().map_or(0, |p| p.line());
                last_line = line;
                let here = (
                    field::<usize>(path, line, &rec, 0, "game")?,
                    field::<usize>(path, line, &rec, 1, "step")?,
                    &rec[2],
                );
                if here != (g, t, id.as_str()) {
                    return Err(RecordError::invalid(
                        path,
                        Some(line),
                        format!(
                            "expected game {g} step {t} agent {id}, found game {} step {} agent {}",
                            here.0,
                            here.1,
                            short(here.2)
                        ),
                    ));
                }
                let role = game.role(a).name();
                if &rec[3] != role {
                    return Err(RecordError::invalid(
                        path,
                        Some(line),
                        format!("role of {id} must be '{role}', found '{}'", short(&rec[3])),
                    ));
                }
                let x: i32 = field(path, line, &rec, 4, "x")?;
                let y: i32 = field(path, line, &rec, 5, "y")?;
                let z: i32 = if three { field(path, line, &rec, 6, "z")? } else { 0 };
                positions.push(Pos::new3(x, y, z));
                let m = &rec[header.len() - 1];
                if t < steps {
                    moves.push(Move::from_name(m).filter(|m| game.moves().contains(m)).ok_or_else(|| {
                        RecordError::invalid(
                            path,
                            Some(line),
                            format!(
                                "move '{}' is not one of {} (a {}-D game's moves)",
                                short(m),
                                move_names.join(", "),
                                game.dims()
                            ),
                        )
                    })?);
                } else if !m.is_empty() {
                    return Err(RecordError::invalid(
                        path,
                        Some(line),
                        format!("the last step of game {g} has move '{}'; it must be empty", short(m)),
                    ));
                }
            }
        }
        out.push((positions, moves));
    }
    if let Some(rec) = records.next() {
        let line = rec.ok().and_then(|r| r.position().map(|p| p.line()));
        return Err(RecordError::invalid(
            path,
            line,
            format!("has rows beyond the {} games of games.csv", rows.len()),
        ));
    }
    Ok(out)
}
