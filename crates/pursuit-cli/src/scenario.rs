//! A scenario file: one experiment's settings (the files in `configs/`).
//!
//! ```toml
//! name = "e1-default"   # the experiment id
//! seed = 1              # master seed of every random stream
//! [game]                # pursuit_env::GameConfig; omitted fields take the paper's defaults
//! width = 10
//! ```
//!
//! `[analysis]` holds the settings of `pursuit analyze` (`pursuit_analysis::analysis::AnalysisConfig`);
//! `[train]` those of `pursuit train` (`pursuit_marl::config::TrainConfig`).

use anyhow::Context;
use pursuit_analysis::analysis::AnalysisConfig;
use pursuit_env::{Game, GameConfig};
use pursuit_marl::config::TrainConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The settings of one experiment.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The experiment id, e.g. `e1-default`.
    pub name: String,
    /// Master seed; `--seed` on the command line replaces it.
    pub seed: u64,
    /// The game's rules.
    pub game: GameConfig,
    /// The behaviour analysis (`pursuit analyze`).
    pub analysis: AnalysisConfig,
    /// MADDPG training (`pursuit train`).
    pub train: TrainConfig,
}

impl Scenario {
    /// Reads `path` (or, without one, starts from the defaults) and applies the `--set`
    /// overrides, without validating the game.
    pub fn read(path: Option<&Path>, overrides: &[String]) -> anyhow::Result<Scenario> {
        Ok(match path {
            Some(path) => pursuit_env::load::load(path, overrides)?,
            None => pursuit_env::load::parse("", Path::new("<defaults>"), overrides)?,
        })
    }

    /// Reads `path`, applies the `--set` overrides, and validates the game.
    pub fn load(path: &Path, overrides: &[String]) -> anyhow::Result<(Scenario, Game)> {
        let scenario: Scenario = pursuit_env::load::load(path, overrides)?;
        let game = scenario
            .game
            .clone()
            .validate()
            .with_context(|| format!("invalid configuration {}", path.display()))?;
        Ok((scenario, game))
    }
}
