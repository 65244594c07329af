//! `pursuit eval`: test games of a training run's learned players (argmax), as a folder of
//! game records.

use crate::progress;
use anyhow::Context;
use pursuit::players::{self, Players};
use pursuit::scenario::Scenario;
use pursuit_env::records::{FolderWriter, WriteOptions};
use pursuit_env::{RunInfo, simulate_range};
use std::path::PathBuf;

/// Arguments of `pursuit eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run folder written by `pursuit train`.
    #[arg(long, value_name = "DIR")]
    run: PathBuf,
    /// Number of test games.
    #[arg(long, default_value_t = 1000)]
    games: usize,
    /// Master seed of the test games (default: the run's seed + 1).
    #[arg(long)]
    seed: Option<u64>,
    /// The pursuers (default: the run's learned pursuers).
    #[arg(long)]
    pursuers: Option<String>,
    /// The evader (default: the run's learned evader); e.g. `greedy`, `best-response`.
    #[arg(long)]
    evader: Option<String>,
    /// Output folder of game records.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Replace an existing output folder.
    #[arg(long)]
    overwrite: bool,
}

/// Runs `pursuit eval`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let config_path = args.run.join("config.json");
    let text =
        pursuit_io::files::read_text(&config_path, pursuit_io::files::CONFIG_LIMIT).with_context(|| {
            format!("reading {} (is --run a folder written by pursuit train?)", config_path.display())
        })?;
    let scenario: Scenario = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a valid run configuration", config_path.display()))?;
    let game = scenario.game.clone().validate()?;
    super::check_games(args.games)?;
    let learned = format!("learned:{}", args.run.display());
    let p = args.pursuers.unwrap_or_else(|| learned.clone());
    let e = args.evader.unwrap_or(learned);
    let seed = args.seed.unwrap_or(scenario.seed.wrapping_add(1));
    let options = WriteOptions {
        overwrite: args.overwrite,
        parquet: true,
        command: "eval".into(),
        inputs: std::iter::once(args.run.clone())
            .chain(super::learned_inputs([p.as_str(), e.as_str()]))
            .collect(),
    };
    let run = RunInfo { pursuers: p.clone(), evader: e.clone(), seed, games: args.games };
    let mut writer =
        FolderWriter::create(&args.out, run, scenario.game.clone(), options).map_err(super::records_error)?;
    let Players { pursuers, evader } = players::build(&game, &p, &e)?;
    writer.set_players(pursuers.name(), evader.name());
    let bar = progress::bar(args.games as u64, "eval", "games");
    for start in (0..args.games).step_by(super::simulate::BATCH) {
        let range = start..(start + super::simulate::BATCH).min(args.games);
        writer
            .push(&simulate_range(&game, pursuers.as_ref(), evader.as_ref(), range, seed, &|| bar.inc(1)))?;
    }
    bar.finish_and_clear();
    let s = writer.finish().map_err(super::records_error)?;
    let loc = s.capture_locations;
    crate::say(format!(
        "{} test games: success {:.1}%, {} ({}) -> {}",
        s.games,
        100.0 * s.success_rate,
        super::mean_capture(s.mean_capture_steps),
        loc.describe(),
        args.out.display()
    ))?;
    Ok(())
}
