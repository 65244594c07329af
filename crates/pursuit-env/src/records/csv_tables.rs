//! The CSV tables of a folder of games: `games.csv` and `trajectories.csv`.

use super::RecordError;
use crate::game::{CaptureLocation, Game};
use crate::geometry::{Move, Pos};
use crate::record::{GameRecord, Outcome};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

pub(crate) const GAMES_HEADER: [&str; 6] =
    ["game", "seed", "steps", "captured", "capturer", "capture_location"];
pub(crate) const TRAJECTORIES_HEADER: [&str; 7] = ["game", "step", "agent", "role", "x", "y", "move"];

fn writer(path: &Path) -> Result<csv::Writer<BufWriter<File>>, RecordError> {
    let file = File::create(path).map_err(RecordError::io(path))?;
    Ok(csv::WriterBuilder::new().from_writer(BufWriter::with_capacity(1 << 20, file)))
}

fn csv_err(path: &Path, e: csv::Error) -> RecordError {
    let line = e.position().map(|p| p.line());
    match e.into_kind() {
        csv::ErrorKind::Io(source) => RecordError::Io { path: path.to_owned(), source },
        kind => RecordError::invalid(path, line, format!("{kind:?}")),
    }
}

fn finish(path: &Path, w: csv::Writer<BufWriter<File>>) -> Result<(), RecordError> {
    let buf = w.into_inner().map_err(|e| RecordError::Io {
        path: path.to_owned(),
        source: std::io::Error::other(e.to_string()),
    })?;
    let file = buf.into_inner().map_err(|e| RecordError::Io {
        path: path.to_owned(),
        source: std::io::Error::other(e.to_string()),
    })?;
    file.sync_all().map_err(RecordError::io(path))
}

/// Writes `games.csv`.
pub(crate) fn write_games(path: &Path, game: &Game, games: &[GameRecord]) -> Result<(), RecordError> {
    let mut w = writer(path)?;
    w.write_record(GAMES_HEADER).map_err(|e| csv_err(path, e))?;
    for (i, g) in games.iter().enumerate() {
        let o = &g.outcome;
        let capturer = o.capturer.map(|c| game.agent_id(c)).unwrap_or_default();
        let location = o.capture_location.map(|l| l.name()).unwrap_or_default();
        w.write_record([
            i.to_string().as_str(),
            &g.seed.to_string(),
            &o.steps.to_string(),
            if o.captured { "true" } else { "false" },
            &capturer,
            location,
        ])
        .map_err(|e| csv_err(path, e))?;
    }
    finish(path, w)
}

/// Writes `trajectories.csv`.
pub(crate) fn write_trajectories(path: &Path, game: &Game, games: &[GameRecord]) -> Result<(), RecordError> {
    let ids: Vec<String> = (0..game.n_agents()).map(|a| game.agent_id(a)).collect();
    let file = File::create(path).map_err(RecordError::io(path))?;
    let mut out = BufWriter::with_capacity(1 << 20, file);
    // Every field is a number or a fixed identifier, so no quoting is ever needed: write rows
    // directly, which is several times faster than going through a generic CSV writer.
    let io = RecordError::io(path);
    (|| -> std::io::Result<()> {
        writeln!(out, "{}", TRAJECTORIES_HEADER.join(","))?;
        for (i, g) in games.iter().enumerate() {
            for t in 0..=g.steps() {
                for (a, p) in g.positions_at(t).iter().enumerate() {
                    let m = if t < g.steps() { g.moves_at(t)[a].name() } else { "" };
                    let role = game.role(a).name();
                    writeln!(out, "{i},{t},{},{role},{},{},{m}", ids[a], p.x, p.y)?;
                }
            }
        }
        out.flush()?;
        out.get_ref().sync_all()
    })()
    .map_err(io)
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
                header.iter().collect::<Vec<_>>().join(",")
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
    s.parse().map_err(|_| RecordError::invalid(path, Some(line), format!("{name} '{s}' is not valid")))
}

/// Reads `games.csv`.
pub(crate) fn read_games(path: &Path, game: &Game) -> Result<Vec<GameRow>, RecordError> {
    let mut r = reader(path)?;
    check_header(path, &mut r, &GAMES_HEADER)?;
    let mut rows = Vec::new();
    for rec in r.records() {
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
        let captured: bool = field(path, line, &rec, 3, "captured")?;
        let capturer = match &rec[4] {
            "" => None,
            id => Some(game.agent_index(id).filter(|&i| i < game.n_pursuers()).ok_or_else(|| {
                RecordError::invalid(
                    path,
                    Some(line),
                    format!("capturer '{id}' is not a pursuer of this game"),
                )
            })?),
        };
        let capture_location = match &rec[5] {
            "" => None,
            s => Some(CaptureLocation::from_name(s).ok_or_else(|| {
                RecordError::invalid(
                    path,
                    Some(line),
                    format!("capture_location '{s}' is not corner, boundary or interior"),
                )
            })?),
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
    check_header(path, &mut r, &TRAJECTORIES_HEADER)?;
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
                            here.0, here.1, here.2
                        ),
                    ));
                }
                let role = game.role(a).name();
                if &rec[3] != role {
                    return Err(RecordError::invalid(
                        path,
                        Some(line),
                        format!("role of {id} must be '{role}', found '{}'", &rec[3]),
                    ));
                }
                let x: i32 = field(path, line, &rec, 4, "x")?;
                let y: i32 = field(path, line, &rec, 5, "y")?;
                positions.push(Pos::new(x, y));
                let m = &rec[6];
                if t < steps {
                    moves.push(Move::from_name(m).ok_or_else(|| {
                        RecordError::invalid(
                            path,
                            Some(line),
                            format!("move '{m}' is not one of stay, up, down, left, right"),
                        )
                    })?);
                } else if !m.is_empty() {
                    return Err(RecordError::invalid(
                        path,
                        Some(line),
                        format!("the last step of game {g} has move '{m}'; it must be empty"),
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
