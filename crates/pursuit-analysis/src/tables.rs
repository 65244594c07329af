//! The analysis folder's tables that other stages read back (the reproduction report, a
//! sweep), each written and read by one type here, so that a renamed column fails a test and a
//! damaged file is an error naming it and its line.
//!
//! | file | rows |
//! |---|---|
//! | `analysis.json` | [`Headline`] |
//! | `strategies.csv` | [`Strategy`] (Table 4, numbers with 4 decimals, mean steps with 2) |
//! | `clusters.csv` | [`ClusterRow`] |
//! | `lazy.csv` | [`LazyRow`] |

use crate::analysis::Clustering;
use crate::behaviours::Behaviour;
use crate::labels::GameLabels;
use crate::outputs::Headline;
use crate::strategies::{Strategy, Traits};
use pursuit_env::Game;
use std::fmt::Write as _;
use std::path::Path;

/// A table of the analysis folder that could not be read: the file and the line, and what is
/// wrong.
pub use pursuit_io::files::FileError as TableError;

/// The columns of `strategies.csv` before the behaviours' shares; a 3-D game's file has `edge`
/// and `face` after `corner`.
pub const STRATEGY_COLUMNS: [&str; 12] = [
    "cluster",
    "strategy",
    "paper_name",
    "games",
    "success",
    "corner",
    "boundary",
    "interior",
    "lazy",
    "same_side",
    "mean_steps",
    "typical_start",
];

/// The column of a behaviour's share in `strategies.csv`: its name with `_` for spaces.
pub fn behaviour_column(b: Behaviour) -> String {
    b.name().replace(' ', "_")
}

fn strategy_header(three: bool) -> Vec<String> {
    let mut columns: Vec<String> = STRATEGY_COLUMNS.iter().map(|c| (*c).to_owned()).collect();
    if three {
        let at = columns.iter().position(|c| c == "corner").expect("a corner column") + 1;
        columns.splice(at..at, ["edge".to_owned(), "face".to_owned()]);
    }
    columns.extend(Behaviour::ALL.map(behaviour_column));
    columns
}

/// `strategies.csv` of `strategies` of a game in `dims` (2 or 3) dimensions.
pub fn strategies_csv(strategies: &[Strategy], dims: usize) -> String {
    let three = dims == 3;
    let mut out = strategy_header(three).join(",");
    out.push('\n');
    for s in strategies {
        let t = &s.traits;
        let edge_face = match (t.edge, t.face) {
            (Some(e), Some(f)) => format!("{e:.4},{f:.4},"),
            _ => String::new(),
        };
        let _ = write!(
            out,
            "{},{},{},{},{:.4},{:.4},{edge_face}{:.4},{:.4},{:.4},{:.4},{:.2},{}",
            s.cluster + 1,
            csv_field(&s.name),
            s.paper_name,
            t.games,
            t.success,
            t.corner,
            t.boundary,
            t.interior,
            t.lazy,
            t.same_side,
            t.mean_steps,
            csv_field(&t.typical_start)
        );
        for b in &t.behaviours {
            let _ = write!(out, ",{b:.4}");
        }
        out.push('\n');
    }
    out
}

/// Reads `strategies.csv` of analysis folder `dir` (numbers as written: 4 decimals, mean
/// steps 2; clusters numbered from 0 as in [`Strategy::cluster`]).
pub fn read_strategies(dir: &Path) -> Result<Vec<Strategy>, TableError> {
    let path = dir.join("strategies.csv");
    // A 3-D game's file names `edge` and `face` after `corner`: its later columns sit two on.
    let headers = [strategy_header(false), strategy_header(true)];
    let (which, rows) = records_of_either(&path, &headers)?;
    let (three, header) = (which == 1, &headers[which]);
    let k = if three { 2 } else { 0 };
    rows.into_iter()
        .map(|(line, f)| {
            let num = |i: usize| f[i].parse::<f64>().ok();
            let strategy = (|| {
                let cluster: usize = f[0].parse().ok()?;
                Some(Strategy {
                    cluster: cluster.checked_sub(1)?,
                    name: f[1].clone(),
                    paper_name: f[2].parse().ok()?,
                    traits: Traits {
                        games: f[3].parse().ok()?,
                        success: num(4)?,
                        corner: num(5)?,
                        edge: if three { Some(num(6)?) } else { None },
                        face: if three { Some(num(7)?) } else { None },
                        boundary: num(6 + k)?,
                        interior: num(7 + k)?,
                        lazy: num(8 + k)?,
                        same_side: num(9 + k)?,
                        mean_steps: num(10 + k)?,
                        typical_start: f[11 + k].clone(),
                        behaviours: (12 + k..header.len()).map(num).collect::<Option<_>>()?,
                    },
                })
            })();
            strategy.ok_or_else(|| malformed(&path, line, "not a row of strategies.csv"))
        })
        .collect()
}

/// A clustered game (`clusters.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct ClusterRow {
    /// The game's index in its folder.
    pub game: usize,
    /// Its K-means cluster, from 0.
    pub cluster: usize,
    /// Whether it is an outlier of its cluster.
    pub outlier: bool,
    /// Its t-SNE coordinates, if it was embedded.
    pub tsne: Option<(f64, f64)>,
    /// Its Gaussian-mixture component, if the mixture ran.
    pub gmm: Option<usize>,
}

const CLUSTER_HEADER: [&str; 6] = ["game", "cluster", "outlier", "tsne_x", "tsne_y", "gmm"];

/// `clusters.csv` of a clustering.
pub fn clusters_csv(c: &Clustering) -> String {
    let mut out = CLUSTER_HEADER.join(",");
    out.push('\n');
    for (i, &g) in c.games.iter().enumerate() {
        let gmm = c.gmm_labels[i].map_or(String::new(), |m| m.to_string());
        let coord = |v: f64| if v.is_finite() { format!("{v:.6}") } else { String::new() };
        let _ = writeln!(
            out,
            "{g},{},{},{},{},{gmm}",
            c.labels[i],
            c.outliers[i],
            coord(c.tsne[[i, 0]]),
            coord(c.tsne[[i, 1]])
        );
    }
    out
}

/// Reads `clusters.csv` of analysis folder `dir`.
pub fn read_clusters(dir: &Path) -> Result<Vec<ClusterRow>, TableError> {
    let path = dir.join("clusters.csv");
    let header = CLUSTER_HEADER.map(str::to_owned);
    records(&path, &header)?
        .into_iter()
        .map(|(line, f)| {
            let optional = |s: &str| -> Option<Option<f64>> {
                if s.is_empty() { Some(None) } else { s.parse().ok().map(Some) }
            };
            let row = (|| {
                let (x, y) = (optional(&f[3])?, optional(&f[4])?);
                Some(ClusterRow {
                    game: f[0].parse().ok()?,
                    cluster: f[1].parse().ok()?,
                    outlier: f[2].parse().ok()?,
                    tsne: x.zip(y),
                    gmm: if f[5].is_empty() { None } else { Some(f[5].parse().ok()?) },
                })
            })();
            row.ok_or_else(|| malformed(&path, line, "not a row of clusters.csv"))
        })
        .collect()
}

/// One pursuer of one game (`lazy.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct LazyRow {
    /// The game's index in its folder.
    pub game: usize,
    /// The pursuer's id, e.g. `pursuer_0`.
    pub agent: String,
    /// Its slack steps (SPEC section 6).
    pub slack_steps: usize,
    /// Whether it was lazy.
    pub lazy: bool,
}

const LAZY_HEADER: [&str; 4] = ["game", "agent", "slack_steps", "lazy"];

/// `lazy.csv` of the labels of a set of games.
pub fn lazy_csv(game: &Game, labels: &[GameLabels]) -> String {
    let mut out = LAZY_HEADER.join(",");
    out.push('\n');
    for (g, l) in labels.iter().enumerate() {
        for k in 0..game.n_pursuers() {
            let _ = writeln!(out, "{g},{},{},{}", game.agent_id(k), l.slack_steps[k], l.lazy[k]);
        }
    }
    out
}

/// Reads `lazy.csv` of analysis folder `dir`.
pub fn read_lazy(dir: &Path) -> Result<Vec<LazyRow>, TableError> {
    let path = dir.join("lazy.csv");
    let header = LAZY_HEADER.map(str::to_owned);
    records(&path, &header)?
        .into_iter()
        .map(|(line, f)| {
            let row = (|| {
                Some(LazyRow {
                    game: f[0].parse().ok()?,
                    agent: f[1].clone(),
                    slack_steps: f[2].parse().ok()?,
                    lazy: f[3].parse().ok()?,
                })
            })();
            row.ok_or_else(|| malformed(&path, line, "not a row of lazy.csv"))
        })
        .collect()
}

impl Headline {
    /// Reads `analysis.json` of analysis folder `dir`.
    pub fn read(dir: &Path) -> Result<Self, TableError> {
        pursuit_io::files::read_json(&dir.join("analysis.json"))
    }
}

/// A CSV file's rows: each row's line number and fields.
type Rows = Vec<(u64, Vec<String>)>;

/// The rows of CSV file `path` with their line numbers, its header checked to be `header` and
/// every row of its width.
fn records(path: &Path, header: &[String]) -> Result<Rows, TableError> {
    records_of_either(path, std::slice::from_ref(&header.to_vec())).map(|(_, rows)| rows)
}

/// [`records`] of a file whose header is one of `headers`: which one, and the rows.
fn records_of_either(path: &Path, headers: &[Vec<String>]) -> Result<(usize, Rows), TableError> {
    let file = std::fs::File::open(path).map_err(|source| TableError::io(path, source))?;
    let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(file);
    let head = reader.headers().map_err(|e| malformed(path, 1, &e.to_string()))?;
    let Some(which) = headers.iter().position(|h| head.iter().eq(h.iter().map(String::as_str))) else {
        let wanted: Vec<String> = headers.iter().map(|h| format!("'{}'", h.join(","))).collect();
        return Err(malformed(path, 1, &format!("the header should be {}", wanted.join(" or "))));
    };
    let rows = reader
        .records()
        .map(|r| {
            let r = r.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                malformed(path, line, &e.to_string())
            })?;
            let line = r.position().map_or(0, |p| p.line());
            Ok((line, r.iter().map(str::to_owned).collect()))
        })
        .collect::<Result<_, _>>()?;
    Ok((which, rows))
}

fn malformed(path: &Path, line: u64, what: &str) -> TableError {
    TableError::invalid(path, line as usize, what)
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
pub(crate) fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}
