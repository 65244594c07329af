//! `pursuit simulate`: play games between two players, in parallel, and write the folder.

use super::ConfigArgs;
use crate::players::{self, Players};
use crate::progress;
use crate::scenario::Scenario;
use pursuit_env::records::{self, WriteOptions};
use pursuit_env::{RecordSet, RunInfo, simulate};
use std::path::PathBuf;

/// Arguments of `pursuit simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    config: ConfigArgs,
    /// The pursuers' player: `random`, `greedy`, `optimal` or `learned:RUN_DIR`.
    #[arg(long, default_value = "greedy")]
    pursuers: String,
    /// The evader's player: `random`, `greedy`, `optimal`, `best-response` or `learned:RUN_DIR`.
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

/// Runs `pursuit simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (scenario, game) = Scenario::load(&args.config.config, &args.config.set)?;
    super::check_out(&args.out, args.overwrite)?;
    let seed = args.seed.unwrap_or(scenario.seed);
    let Players { pursuers: p, evader: e } = players::build(&game, &args.pursuers, &args.evader)?;
    let bar = progress::bar(args.games as u64, "simulate", "games");
    let play = || simulate(&game, p.as_ref(), e.as_ref(), args.games, seed, &|| bar.inc(1));
    let games = match args.threads {
        Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(play),
        None => play(),
    };
    bar.finish_and_clear();
    let set = RecordSet {
        run: RunInfo { pursuers: p.name(), evader: e.name(), seed, games: args.games },
        game: scenario.game,
        games,
    };
    let options = WriteOptions { overwrite: args.overwrite, parquet: !args.no_parquet };
    let summary = records::write_folder(&args.out, &set, options)?;
    let mean = summary.mean_capture_steps.map_or("-".to_owned(), |m| format!("{m:.2}"));
    let loc = summary.capture_locations;
    println!(
        "{} games, {} vs {}: success {:.1}%, mean capture {mean} steps (corner {}, boundary {}, interior {}) -> {}",
        summary.games,
        p.name(),
        e.name(),
        100.0 * summary.success_rate,
        loc.corner,
        loc.boundary,
        loc.interior,
        args.out.display()
    );
    Ok(())
}
