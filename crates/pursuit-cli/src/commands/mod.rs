//! One module per subcommand.

pub mod analyze;
pub mod bench;
pub mod eval;
pub mod exploit;
pub mod render;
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
