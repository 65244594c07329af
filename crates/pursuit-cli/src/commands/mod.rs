//! One module per subcommand.

pub mod analyze;
pub mod bench;
pub mod eval;
pub mod exploit;
pub mod render;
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
    /// Override a setting, e.g. `--set game.width=7` or `--set analysis.k=4` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

impl OptionalConfigArgs {
    /// The scenario: the file (or the defaults) with the overrides applied.
    pub fn read(&self) -> anyhow::Result<crate::scenario::Scenario> {
        crate::scenario::Scenario::read(self.config.as_deref(), &self.set)
    }
}

/// Refuses to write into an existing output folder unless `--overwrite` was given; every
/// command that writes a folder checks this before doing any work.
pub fn check_out(out: &std::path::Path, overwrite: bool) -> anyhow::Result<()> {
    if out.exists() && !overwrite {
        anyhow::bail!("--out {} already exists (choose another folder or pass --overwrite)", out.display());
    }
    Ok(())
}
