//! A scenario file: one experiment's settings (the files in `configs/`).
//!
//! ```toml
//! name = "e1-default"   # the experiment id
//! seed = 1              # master seed of every random stream
//! suite = true          # an experiment of `pursuit reproduce` (the default)
//! [game]                # pursuit_env::GameConfig; omitted fields take the paper's defaults
//! width = 10
//! ```
//!
//! `[analysis]` holds the settings of `pursuit analyze` (`pursuit_analysis::analysis::AnalysisConfig`);
//! `[train]` those of `pursuit train` (`pursuit_marl::config::TrainConfig`); `[paper]` what the
//! paper reports for the experiment ([`Paper`]), for the report.

use anyhow::{Context, bail};
use pursuit_analysis::analysis::AnalysisConfig;
use pursuit_env::{Boundary, Game, GameConfig, RewardMode};
use pursuit_marl::config::TrainConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The settings of one experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The experiment id, e.g. `e1-default`.
    pub name: String,
    /// Master seed; `--seed` on the command line replaces it.
    pub seed: u64,
    /// Whether `pursuit reproduce` runs this file as an experiment of its suite (default true;
    /// `configs/tiny.toml`, the tests' small game, says false).
    /// (Written only when false, so that the settings recorded in runs and suites of files
    /// without it, before it existed, stay the same.)
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub suite: bool,
    /// The game's rules.
    pub game: GameConfig,
    /// The behaviour analysis (`pursuit analyze`).
    pub analysis: AnalysisConfig,
    /// MADDPG training (`pursuit train`).
    pub train: TrainConfig,
    /// What the paper reports for this experiment (read by `pursuit reproduce`'s report; no
    /// command's work depends on it).
    pub paper: Option<Paper>,
}

fn yes() -> bool {
    true
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_yes(b: &bool) -> bool {
    *b
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: String::new(),
            seed: 0,
            suite: true,
            game: GameConfig::default(),
            analysis: AnalysisConfig::default(),
            train: TrainConfig::default(),
            paper: None,
        }
    }
}

/// The paper's experiments (SPEC section 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PaperExperiment {
    /// The default game, shared reward.
    E1,
    /// Individual reward (Eq. 34).
    E2,
    /// Obstacles.
    E3,
    /// Semi and free boundaries at speed ratios 1 and 2.
    E4,
    /// Other grid sizes (the project's extension).
    E5,
}

impl PaperExperiment {
    /// `E1` ... `E5`.
    pub fn id(self) -> &'static str {
        match self {
            PaperExperiment::E1 => "E1",
            PaperExperiment::E2 => "E2",
            PaperExperiment::E3 => "E3",
            PaperExperiment::E4 => "E4",
            PaperExperiment::E5 => "E5",
        }
    }

    /// The setting that defines the experiment, checked against the game: its role comes from
    /// the configuration, the table only names it.
    fn check(self, game: &GameConfig) -> Result<(), &'static str> {
        let ok = match self {
            PaperExperiment::E1 => game.reward_mode == RewardMode::Shared,
            PaperExperiment::E2 => game.reward_mode == RewardMode::Individual,
            PaperExperiment::E3 => !game.obstacles.is_empty(),
            PaperExperiment::E4 => game.boundary != Boundary::Bounded,
            PaperExperiment::E5 => game.boundary == Boundary::Bounded && game.obstacles.is_empty(),
        };
        let rule = match self {
            PaperExperiment::E1 => "E1 is the shared-reward game, but game.reward_mode is individual",
            PaperExperiment::E2 => {
                "E2 is the individual-reward game (Eq. 34), but game.reward_mode is shared"
            }
            PaperExperiment::E3 => "E3 is the game with obstacles, but game.obstacles is empty",
            PaperExperiment::E4 => "E4 has a semi or free boundary, but game.boundary is bounded",
            PaperExperiment::E5 => "E5 varies the size of the bounded, open grid, but this game is not one",
        };
        if ok { Ok(()) } else { Err(rule) }
    }
}

/// Capture locations of the paper's test games.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperCaptures {
    /// On the boundary (not a corner).
    pub boundary: usize,
    /// In a corner.
    pub corner: usize,
    /// In the interior (the paper gives it only as the remainder of its captures).
    pub interior: usize,
}

/// The `[paper]` table of an experiment file: what the paper reports, as data, for the report
/// to put beside our numbers. Every value is optional; the report shows those given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Paper {
    /// The paper's experiment this file reproduces; the game must have its defining setting.
    pub experiment: PaperExperiment,
    /// Success rate against the co-trained evader.
    pub success: Option<f64>,
    /// Where the paper's figure for the success is, e.g. `Fig. 17`.
    pub source: Option<String>,
    /// The paper's finding in words where it gives no number, e.g. `capture hard (Fig. 16)`.
    pub finding: Option<String>,
    /// Capture locations of the test games.
    pub captures: Option<PaperCaptures>,
    /// The number of strategies K.
    pub k: Option<usize>,
    /// The strategies' names.
    #[serde(default)]
    pub strategies: Vec<String>,
    /// What the paper finds about lazy pursuers.
    pub lazy: Option<String>,
}

/// The tables of a scenario a command uses: a `--set` on any other is refused (it would be
/// ignored), and the tables used are checked.
#[derive(Clone, Copy, Debug)]
pub struct Uses {
    /// The command, for messages (`simulate`).
    pub command: &'static str,
    /// `[game]` and the top-level `seed`.
    pub game: bool,
    /// `[analysis]`.
    pub analysis: bool,
    /// `[train]`.
    pub train: bool,
}

impl Uses {
    /// A command that plays games: `[game]` and `seed`.
    pub const fn game(command: &'static str) -> Self {
        Self { command, game: true, analysis: false, train: false }
    }

    /// Whether the override `arg` (`path=value`) sets a table this command uses (`[paper]`
    /// holds the paper's values: no command uses it, they are edited in the file).
    pub fn takes(&self, arg: &str) -> bool {
        match arg.split(['=', '.']).next().unwrap_or("").trim() {
            "game" | "seed" => self.game,
            "analysis" => self.analysis,
            "train" => self.train,
            "paper" => false,
            _ => true,
        }
    }

    fn check_overrides(&self, overrides: &[String]) -> anyhow::Result<()> {
        let used: Vec<&str> = [("[game]", self.game), ("[analysis]", self.analysis), ("[train]", self.train)]
            .into_iter()
            .filter_map(|(t, u)| u.then_some(t))
            .collect();
        for arg in overrides {
            // Unknown keys are refused by the loader, with the field named.
            let top = arg.split(['=', '.']).next().unwrap_or("").trim();
            if !self.takes(arg) {
                bail!(
                    "--set {}: `pursuit {}` does not use the {} settings (it uses {})",
                    pursuit_io::files::short(arg),
                    self.command,
                    if top == "seed" { "seed".to_owned() } else { format!("[{top}]") },
                    if used.is_empty() { "none".to_owned() } else { used.join(" and ") }
                );
            }
        }
        Ok(())
    }
}

impl Scenario {
    /// Reads `path` (or, without one, starts from the defaults), applies the `--set`
    /// overrides, and checks the tables `uses` names (the game is validated by
    /// [`Scenario::load`]).
    pub fn read(path: Option<&Path>, overrides: &[String], uses: Uses) -> anyhow::Result<Scenario> {
        uses.check_overrides(overrides)?;
        let scenario: Scenario = match path {
            Some(path) => pursuit_env::load::load(path, overrides)?,
            None => pursuit_env::load::parse("", Path::new("<defaults>"), overrides)?,
        };
        let origin = path.map_or("(the defaults with --set)".to_owned(), |p| p.display().to_string());
        if let Some(paper) = &scenario.paper {
            paper.experiment.check(&scenario.game).map_err(|rule| {
                anyhow::anyhow!(
                    "invalid configuration {origin}: paper.experiment = \"{}\": {rule}",
                    paper.experiment.id()
                )
            })?;
            if let Some(s) = paper.success.filter(|s| !(0.0..=1.0).contains(s)) {
                bail!("invalid configuration {origin}: paper.success must be a rate from 0 to 1 (got {s})");
            }
        }
        // Every table is checked, the ones this command does not use too: a value that breaks
        // its rule is a mistake in the file whichever command reads it (and `--set` of it is
        // refused the same way).
        scenario.analysis.check().with_context(|| format!("invalid configuration {origin}"))?;
        scenario.train.check().with_context(|| format!("invalid configuration {origin}"))?;
        scenario.game.clone().validate().with_context(|| format!("invalid configuration {origin}"))?;
        Ok(scenario)
    }

    /// [`Scenario::read`] of `path`, with the game validated.
    pub fn load(path: &Path, overrides: &[String], uses: Uses) -> anyhow::Result<(Scenario, Game)> {
        let scenario = Self::read(Some(path), overrides, uses)?;
        let game = scenario
            .game
            .clone()
            .validate()
            .with_context(|| format!("invalid configuration {}", path.display()))?;
        Ok((scenario, game))
    }
}
