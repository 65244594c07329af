//! `pursuit simulate`: play games between two players, in parallel, and write the folder.

use super::ConfigArgs;
use crate::progress;
use pursuit::players::{self, Players};
use pursuit::scenario::{Scenario, Uses};
use pursuit_env::records::{FolderWriter, WriteOptions};
use pursuit_env::{RunInfo, simulate_range};
use std::path::PathBuf;

/// Arguments of `pursuit simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    config: ConfigArgs,
    /// The pursuers' player: `random`, `greedy`, `optimal`, `optimal:random-ties`,
    /// `best-response` (to a deterministic evader) or `learned:RUN_DIR`.
    #[arg(long, default_value = "greedy")]
    pursuers: String,
    /// The evader's player: `random`, `greedy`, `optimal`, `optimal:random-ties`,
    /// `best-response` (to deterministic pursuers) or `learned:RUN_DIR`.
    #[arg(long, default_value = "random")]
    evader: String,
    /// Number of games.
    #[arg(long, default_value_t = 1000)]
    games: usize,
    /// Master seed (default: the scenario's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder (must not exist, unless `--overwrite`).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Replace an existing output folder.
    #[arg(long)]
    overwrite: bool,
    /// Skip the Parquet copies of the tables.
    #[arg(long)]
    no_parquet: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

/// Games played and written per batch: memory stays bounded however many games are asked for.
pub(crate) const BATCH: usize = 1 << 16;

/// Runs `pursuit simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (scenario, game) = Scenario::load(&args.config.config, &args.config.set, Uses::game("simulate"))?;
    super::check_games(args.games)?;
    if let Some(n) = args.threads {
        pursuit_io::limits::check_threads(n).map_err(anyhow::Error::msg)?;
    }
    let seed = args.seed.unwrap_or(scenario.seed);
    let options = WriteOptions {
        overwrite: args.overwrite,
        parquet: !args.no_parquet,
        command: "simulate".into(),
        inputs: std::iter::once(args.config.config.clone())
            .chain(super::learned_inputs([args.pursuers.as_str(), args.evader.as_str()]))
            .collect(),
    };
    let run =
        RunInfo { pursuers: args.pursuers.clone(), evader: args.evader.clone(), seed, games: args.games };
    // The folder is claimed (checked and locked) before any work, and filled as games are played.
    let mut writer =
        FolderWriter::create(&args.out, run, scenario.game.clone(), options).map_err(super::records_error)?;
    let Players { pursuers: p, evader: e } = players::build(&game, &args.pursuers, &args.evader)?;
    writer.set_players(p.name(), e.name());
    let bar = progress::bar(args.games as u64, "simulate", "games");
    for start in (0..args.games).step_by(BATCH) {
        let range = start..(start + BATCH).min(args.games);
        let games = super::with_threads(args.threads, || {
            simulate_range(&game, p.as_ref(), e.as_ref(), range, seed, &|| bar.inc(1))
        })?;
        writer.push(&games)?;
    }
    bar.finish_and_clear();
    let summary = writer.finish().map_err(super::records_error)?;
    let mean = super::mean_capture(summary.mean_capture_steps);
    let loc = summary.capture_locations;
    crate::say(format!(
        "{} games, {} vs {}: success {:.1}%, {mean} ({}) -> {}",
        summary.games,
        p.name(),
        e.name(),
        100.0 * summary.success_rate,
        loc.describe(),
        args.out.display()
    ))?;
    Ok(())
}
