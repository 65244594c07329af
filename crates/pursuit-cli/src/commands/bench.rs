//! `pursuit bench`: measure a hot path and print its rate.

use super::ConfigArgs;
use crate::scenario::Scenario;
use pursuit_env::bench::EnvBench;
use std::time::Instant;

/// Arguments of `pursuit bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to measure.
    #[command(subcommand)]
    what: What,
}

/// The benchmarks.
#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Environment step with rewards and every agent's observation, one thread: agent-steps/s.
    Env {
        /// Scenario file (default: the paper's game).
        #[arg(long, value_name = "FILE")]
        config: Option<std::path::PathBuf>,
        /// Override a setting (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Rounds per measurement.
        #[arg(long, default_value_t = 20_000_000)]
        rounds: usize,
        /// Measurements; the median is reported.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
    },
}

/// Runs `pursuit bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Env { config, set, rounds, repeats } => {
            let game = match config {
                Some(path) => Scenario::load(&path, &set)?.1,
                None if set.is_empty() => pursuit_env::GameConfig::default().validate()?,
                None => {
                    let cfg = ConfigArgs { config: "<defaults>".into(), set };
                    let scenario: Scenario = pursuit_env::load::parse("", &cfg.config, &cfg.set)?;
                    scenario.game.validate()?
                }
            };
            let mut bench = EnvBench::new(game, 1);
            let agents = bench.n_agents();
            bench.run(rounds / 10); // warm up
            let mut rates = Vec::with_capacity(repeats);
            for _ in 0..repeats.max(1) {
                let t0 = Instant::now();
                let (finished, checksum) = bench.run(rounds);
                let secs = t0.elapsed().as_secs_f64();
                std::hint::black_box((finished, checksum));
                rates.push((rounds * agents) as f64 / secs);
            }
            rates.sort_by(f64::total_cmp);
            let median = rates[rates.len() / 2];
            println!(
                "env step+rewards+observations, 1 thread: {:.1} M agent-steps/s ({:.1} ns per round of {agents} agents; median of {})",
                median / 1e6,
                agents as f64 / median * 1e9,
                rates.len()
            );
            Ok(())
        }
    }
}
