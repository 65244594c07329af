//! One module per subcommand.

pub mod analyze;
pub mod bench;
pub mod eval;
pub mod exploit;
pub mod imitate;
pub mod render;
pub mod report;
pub mod reproduce;
pub mod simulate;
pub mod solve;
pub mod train;

use clap::Args as ClapArgs;
use std::path::PathBuf;

/// The configuration arguments every command that plays games takes.
#[derive(Debug, Clone, ClapArgs)]
pub struct ConfigArgs {
    /// Scenario file (TOML), e.g. `configs/e1-default.toml`.
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Override a setting: `--set game.width=12` (repeatable; validated like the file).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

/// A scenario file that may be left out (the defaults are used then), with `--set` overrides.
#[derive(Debug, Clone, ClapArgs)]
pub struct OptionalConfigArgs {
    /// Scenario file (TOML; default: the paper's game and the default settings).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override a setting of a table the command uses, e.g. `--set analysis.k=4` where it
    /// analyses or `--set game.width=7` where it plays (repeatable; validated like the file).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

impl OptionalConfigArgs {
    /// The scenario: the file (or the defaults) with the overrides applied, the tables `uses`
    /// names checked.
    pub fn read(&self, uses: pursuit::scenario::Uses) -> anyhow::Result<pursuit::scenario::Scenario> {
        pursuit::scenario::Scenario::read(self.config.as_deref(), &self.set, uses)
    }
}

/// The most games one command plays into a folder (`--games`). Games are written as they are
/// played, so memory does not grow with the count; this bounds the time and the disk.
pub const MAX_GAMES: usize = 1_000_000_000;

/// Checks `--games`: 1 to [`MAX_GAMES`].
pub fn check_games(games: usize) -> anyhow::Result<()> {
    check_count("--games", games, "games")
}

/// The mean capture time in a summary line: `mean capture 7.60 steps`, or `no capture`.
pub fn mean_capture(mean: Option<f64>) -> String {
    mean.map_or("no capture".to_owned(), |m| format!("mean capture {m:.2} steps"))
}

/// Checks a count of games given by `flag` (`--games`, `--starts`): 1 to [`MAX_GAMES`].
pub fn check_count(flag: &str, n: usize, what: &str) -> anyhow::Result<()> {
    if n == 0 || n > MAX_GAMES {
        anyhow::bail!("{flag} {n}: give 1 to {MAX_GAMES} {what}");
    }
    Ok(())
}

/// Runs `work` on a pool of `threads` worker threads (checked), or on the default pool.
pub fn with_threads<T: Send>(threads: Option<usize>, work: impl FnOnce() -> T + Send) -> anyhow::Result<T> {
    match threads {
        Some(n) => {
            pursuit_io::limits::check_threads(n).map_err(anyhow::Error::msg)?;
            Ok(rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(work))
        }
        None => Ok(work()),
    }
}

/// The run folders that `learned:RUN_DIR` players among `specs` read: inputs of the command,
/// which its output must not replace.
pub fn learned_inputs<'a>(specs: impl IntoIterator<Item = &'a str>) -> Vec<PathBuf> {
    specs.into_iter().filter_map(|s| s.strip_prefix("learned:")).map(PathBuf::from).collect()
}

/// Claims the output folder `out` of `command` (see [`pursuit_io::output`]): it must not exist,
/// or with `--overwrite` be a folder pursuit wrote that holds none of `inputs`. Every command
/// that writes a folder claims it before doing any work.
pub fn claim(
    out: &std::path::Path,
    kind: &pursuit_io::output::Kind,
    command: &str,
    overwrite: bool,
    inputs: &[PathBuf],
) -> anyhow::Result<pursuit_io::output::OutputDir> {
    pursuit_io::output::OutputDir::create(out, kind, command, overwrite, inputs).map_err(out_error)
}

/// An output-folder error in the command line's words.
pub fn out_error(e: pursuit_io::output::OutputError) -> anyhow::Error {
    match e {
        pursuit_io::output::OutputError::AlreadyExists(p) => {
            anyhow::anyhow!(
                "--out {} already exists (choose another folder or pass --overwrite)",
                p.display()
            )
        }
        e => anyhow::Error::new(e).context("--out"),
    }
}

/// [`out_error`] for the errors of a folder of games.
pub fn records_error(e: pursuit_env::RecordError) -> anyhow::Error {
    match e {
        pursuit_env::RecordError::Output(e) => out_error(e),
        e => e.into(),
    }
}
