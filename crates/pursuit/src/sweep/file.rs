//! The sweep file: what a sweep runs, read and checked once, for every front end (the Ray
//! runner `python -m pursuit.sweep`, `pursuit report`).
//!
//! ```toml
//! name = "e1-e3-seeds"
//! configs = "../configs"            # the folder of scenario files (relative to this file)
//! experiments = ["e1-default", "e2-individual-reward"]
//! seeds = [1, 2, 3, 4, 5]
//! args = ["--episodes", "20000"]    # passed to every job's `pursuit reproduce`
//! objective = "paper-distance"      # what a search optimises, declared before it runs
//!
//! [grid]                            # every combination of these (`--set` paths), or
//! "train.lr_actor" = [0.001, 0.0003]
//! # [[points]]                      # listed points instead of a grid
//! # "train.lr_actor" = 0.001
//! ```
//!
//! Every rule is checked here, with the file and the key named: the experiments are plain
//! names of scenario files in `configs` (a job's folder is `jobs/EXPERIMENT/...`, which a name
//! with `/` or `..` would leave), each once; the seeds are distinct; `args` are the few
//! `reproduce` flags a job may be given (`--quick`, `--episodes N`, `--games N`, and `--set
//! PATH=VALUE` of a setting every job shares): the seed, the settings the sweep varies and the
//! folders are the sweep's own, and `args` that set them would make every job run the same
//! thing; and a sweep has at most [`MAX_JOBS`] jobs.

use super::SweepError;
use std::path::{Path, PathBuf};

/// The most jobs a sweep may have.
pub const MAX_JOBS: usize = 10_000;

/// The largest sweep file read.
const FILE_LIMIT: u64 = 1 << 20;

/// The keys of a sweep file.
const KEYS: [&str; 8] = ["name", "configs", "experiments", "seeds", "args", "objective", "grid", "points"];

/// One point of a sweep: the settings its jobs get (`--set PATH=VALUE`), in the file's order.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Point {
    /// `(path, value)` pairs, e.g. `("train.lr_actor", 0.001)`.
    pub settings: Vec<(String, toml::Value)>,
}

impl Point {
    /// The `--set` arguments of this point: `path=value`, the value as a TOML literal.
    pub fn sets(&self) -> Vec<String> {
        self.settings.iter().map(|(k, v)| format!("{k}={v}")).collect()
    }
}

/// A sweep file, read and checked (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sweep {
    /// Its name (the file's stem when it gives none).
    pub name: String,
    /// The folder of scenario files, relative to the sweep file's folder as given.
    pub configs: PathBuf,
    /// The experiments: scenario files `configs/NAME.toml`.
    pub experiments: Vec<String>,
    /// The seeds, in the file's order.
    pub seeds: Vec<u64>,
    /// Arguments of every job's `pursuit reproduce`.
    pub args: Vec<String>,
    /// What a search optimises, as declared.
    pub objective: String,
    /// The points: one without settings when the sweep varies none.
    pub points: Vec<Point>,
}

/// The file's text as TOML, with the keys checked.
fn table(path: &Path, text: &str) -> Result<toml::Table, SweepError> {
    let bad = |rule: String| SweepError::File { path: path.to_owned(), rule };
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let message = pursuit_env::load::toml_message(text, &e);
        if message.contains("as i128") {
            // An integer TOML cannot hold (above 2^63 - 1).
            bad(format!(
                "not valid TOML: a number above 9223372036854775807, the largest TOML integer ({message})"
            ))
        } else {
            bad(format!("not valid TOML: {message}"))
        }
    })?;
    if let Some(k) = table.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(bad(format!(
            "unknown key '{}' (known: {})",
            pursuit_io::files::short(k),
            KEYS.join(", ")
        )));
    }
    Ok(table)
}

/// Whether `name` is a plain name: letters, digits, `.`, `_` and `-`, not starting with `.`.
fn plain(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
}

impl Sweep {
    /// Reads and checks the sweep file `path`.
    pub fn read(path: &Path) -> Result<Sweep, SweepError> {
        let meta =
            std::fs::metadata(path).map_err(|source| SweepError::Io { path: path.to_owned(), source })?;
        if !meta.is_file() {
            return Err(SweepError::File { path: path.to_owned(), rule: "is not a file".into() });
        }
        let text = pursuit_io::files::read_text(path, FILE_LIMIT)
            .map_err(|source| SweepError::Io { path: path.to_owned(), source })?;
        Self::parse(path, &text)
    }

    /// Checks the text of a sweep file (`path` names it in errors and gives its stem).
    pub fn parse(path: &Path, text: &str) -> Result<Sweep, SweepError> {
        let bad = |rule: String| SweepError::File { path: path.to_owned(), rule };
        // The keys of the grid and of each point in the file's order (a table sorts them):
        // by where each key is written.
        type Spanned = std::collections::BTreeMap<toml::Spanned<String>, toml::Value>;
        #[derive(serde::Deserialize)]
        struct Spans {
            #[serde(default)]
            grid: Option<Spanned>,
            #[serde(default)]
            points: Option<Vec<Spanned>>,
        }
        let in_order = |keys: Spanned| -> Vec<String> {
            let mut keys: Vec<(usize, String)> =
                keys.into_keys().map(|k| (k.span().start, k.into_inner())).collect();
            keys.sort();
            keys.into_iter().map(|(_, k)| k).collect()
        };
        let spans =
            || toml::from_str::<Spans>(text).map_err(|e| bad(format!("not valid TOML: {}", e.message())));
        let mut table = table(path, text)?;
        let string = |table: &toml::Table, key: &str| -> Result<Option<String>, SweepError> {
            match table.get(key) {
                None => Ok(None),
                Some(toml::Value::String(s)) => Ok(Some(s.clone())),
                Some(v) => Err(bad(format!("{key} must be a string (got {})", v.type_str()))),
            }
        };
        let name = string(&table, "name")?.unwrap_or_else(|| {
            path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
        });
        let configs = PathBuf::from(string(&table, "configs")?.unwrap_or_else(|| "configs".into()));
        let objective = string(&table, "objective")?.unwrap_or_default();
        let list = |key: &str| -> Result<Vec<toml::Value>, SweepError> {
            match table.get(key) {
                Some(toml::Value::Array(a)) if !a.is_empty() => Ok(a.clone()),
                _ => Err(bad(format!("{key} must be a non-empty list"))),
            }
        };
        let mut experiments = Vec::new();
        for v in list("experiments")? {
            let toml::Value::String(e) = v else {
                return Err(bad(format!("experiments must be names of scenario files (got {v})")));
            };
            if !plain(&e) {
                return Err(bad(format!(
                    "experiments: {:?} is not a plain name (letters, digits, '.', '_' and '-'; a job's folder is jobs/NAME, inside the sweep's)",
                    pursuit_io::files::short(&e)
                )));
            }
            if experiments.contains(&e) {
                return Err(bad(format!("experiments must be distinct ({e} is listed twice)")));
            }
            experiments.push(e);
        }
        let mut seeds = Vec::new();
        for v in list("seeds")? {
            let seed = match v {
                toml::Value::Integer(s) if s >= 0 => s as u64,
                _ => return Err(bad(format!("seeds must be non-negative integers (got {v})"))),
            };
            if seeds.contains(&seed) {
                return Err(bad(format!("seeds must be distinct ({seed} is listed twice)")));
            }
            seeds.push(seed);
        }
        let args = match table.get("args") {
            None => Vec::new(),
            Some(toml::Value::Array(a)) => a
                .iter()
                .map(|v| match v {
                    toml::Value::String(s) => Ok(s.clone()),
                    v => Err(bad(format!("args must be a list of strings (got {v})"))),
                })
                .collect::<Result<_, _>>()?,
            Some(v) => {
                return Err(bad(format!(
                    "args must be a list of strings, e.g. [\"--episodes\", \"2000\"] (got {})",
                    v.type_str()
                )));
            }
        };
        let points = match (table.remove("grid"), table.remove("points")) {
            (Some(_), Some(_)) => return Err(bad("give a grid or listed points, not both".into())),
            (Some(toml::Value::Table(grid)), None) => {
                let mut axes = Vec::new();
                for key in in_order(spans()?.grid.unwrap_or_default()) {
                    match &grid[&key] {
                        toml::Value::Array(values) if !values.is_empty() => axes.push((key, values.clone())),
                        _ => return Err(bad(format!("grid.{key} must be a non-empty list of values"))),
                    }
                }
                let count =
                    axes.iter().try_fold(1usize, |n, (_, v)| n.checked_mul(v.len())).unwrap_or(usize::MAX);
                if count.saturating_mul(experiments.len()).saturating_mul(seeds.len()) > MAX_JOBS {
                    return Err(bad(format!(
                        "the grid has {count} points: with {} experiments and {} seeds that is more than {MAX_JOBS} jobs",
                        experiments.len(),
                        seeds.len()
                    )));
                }
                let mut points = vec![Point::default()];
                for (key, values) in &axes {
                    points = points
                        .into_iter()
                        .flat_map(|p| {
                            values.iter().map(move |v| {
                                let mut q = p.clone();
                                q.settings.push((key.clone(), v.clone()));
                                q
                            })
                        })
                        .collect();
                }
                points
            }
            (Some(_), None) => return Err(bad("grid must be a table of setting = [values]".into())),
            (None, Some(toml::Value::Array(points)))
                if !points.is_empty() && points.iter().all(toml::Value::is_table) =>
            {
                let spans = spans()?.points.unwrap_or_default();
                spans
                    .into_iter()
                    .map(|p| {
                        let values: Vec<toml::Value> = p.values().cloned().collect();
                        let mut settings: Vec<(usize, String, toml::Value)> = p
                            .into_keys()
                            .zip(values)
                            .map(|(k, v)| (k.span().start, k.into_inner(), v))
                            .collect();
                        settings.sort_by_key(|s| s.0);
                        Point { settings: settings.into_iter().map(|(_, k, v)| (k, v)).collect() }
                    })
                    .collect()
            }
            (None, Some(_)) => return Err(bad("points must be a non-empty list of tables".into())),
            (None, None) => vec![Point::default()],
        };
        for p in &points {
            if p.settings.iter().any(|(k, _)| k.split('.').next() == Some("seed")) {
                return Err(bad("seed is set by seeds, not as a setting".into()));
            }
        }
        let varied: Vec<&str> =
            points.iter().flat_map(|p| p.settings.iter().map(|(k, _)| k.as_str())).collect();
        check_args(&args, &varied).map_err(bad)?;
        let jobs = experiments.len().saturating_mul(points.len()).saturating_mul(seeds.len());
        if jobs > MAX_JOBS {
            return Err(bad(format!("{jobs} jobs, more than {MAX_JOBS}: sweep fewer points or seeds")));
        }
        Ok(Sweep { name, configs, experiments, seeds, args, objective, points })
    }

    /// Whether the sweep varies settings (its jobs are then `jobs/EXP/point-K/seed-S`).
    pub fn has_points(&self) -> bool {
        self.points.len() != 1
    }

    /// The number of jobs: experiments x points x seeds.
    pub fn job_count(&self) -> usize {
        self.experiments.len() * self.points.len() * self.seeds.len()
    }

    /// The `--set PATH=VALUE` arguments that `args` give every job.
    pub fn shared_sets(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (k, a) in self.args.iter().enumerate() {
            match a.strip_prefix("--set=") {
                Some(v) => out.push(v.to_owned()),
                None if a == "--set" => out.extend(self.args.get(k + 1).cloned()),
                None => {}
            }
        }
        out
    }

    /// The folder of scenario files, for a sweep file in `dir`.
    pub fn configs_in(&self, dir: &Path) -> PathBuf {
        dir.join(&self.configs)
    }
}

/// The `reproduce` flags a job may be given, and whether each takes a value.
const ARGS: [(&str, bool); 4] =
    [("--quick", false), ("--episodes", true), ("--games", true), ("--set", true)];

/// Checks a sweep's `args`: only [`ARGS`], each count a positive integer, each `--set` of a
/// setting that is neither the seed nor one the sweep varies (`varied`).
fn check_args(args: &[String], varied: &[&str]) -> Result<(), String> {
    let mut k = 0;
    while k < args.len() {
        let (flag, inline) = match args[k].split_once('=') {
            Some((f, v)) => (f, Some(v.to_owned())),
            None => (args[k].as_str(), None),
        };
        let Some(&(_, takes)) = ARGS.iter().find(|(f, _)| *f == flag) else {
            let why = match flag {
                "--out" | "--configs" | "--only" => format!("the sweep gives every job its {flag}"),
                _ => "it is not a flag the jobs take".to_owned(),
            };
            let allowed: Vec<&str> = ARGS.iter().map(|(f, _)| *f).collect();
            return Err(format!(
                "args: {:?} is refused ({why}); a job may be given {}",
                pursuit_io::files::short(&args[k]),
                allowed.join(", ")
            ));
        };
        if takes {
            let value = match inline {
                Some(v) => v,
                None => {
                    k += 1;
                    args.get(k).cloned().ok_or_else(|| format!("args: {flag} needs a value"))?
                }
            };
            let shown = pursuit_io::files::short(&value);
            if flag == "--set" {
                let path = value.split('=').next().unwrap_or("").trim();
                if path == "seed" || path.starts_with("seed.") {
                    return Err(format!(
                        "args: --set {shown}: the seed is set by seeds (an args seed would make every job run one seed)"
                    ));
                }
                if varied.contains(&path) {
                    return Err(format!(
                        "args: --set {shown}: {path} is a setting the sweep varies ([grid] or [[points]])"
                    ));
                }
                if !value.contains('=') {
                    return Err(format!("args: --set {shown}: give PATH=VALUE"));
                }
            } else if !value.parse::<u64>().is_ok_and(|v| v > 0) {
                return Err(format!("args: {flag} {shown:?} must be a positive integer"));
            }
        } else if inline.is_some() {
            return Err(format!("args: {flag} takes no value"));
        }
        k += 1;
    }
    Ok(())
}
