//! `pursuit imitate`: the capacity check. Actors trained by supervised learning to imitate the
//! exact optimal players on every state of a bounded game (`pursuit_marl::imitate`), written as
//! a run folder whose `learned:DIR` players `pursuit exploit` measures like trained ones.

use super::ConfigArgs;
use crate::progress;
use anyhow::{Context, bail};
use pursuit::scenario::{Scenario, Uses};
use pursuit_io::output::Kind;
use pursuit_marl::imitate::{self, ImitateConfig};
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;

/// A folder of `pursuit imitate`: the imitated actors (a learned player) and their history.
pub const IMITATION: Kind = Kind::whole("imitation");

/// Arguments of `pursuit imitate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    config: ConfigArgs,
    /// Output folder: weights.safetensors (the imitated actors), config.json, imitation.json.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Passes over every state.
    #[arg(long, default_value_t = ImitateConfig::default().epochs)]
    epochs: usize,
    /// Hidden layer width of the actors (the paper's is 128).
    #[arg(long, default_value_t = ImitateConfig::default().hidden)]
    hidden: usize,
    /// Hidden layers of the actors (the paper's is 2).
    #[arg(long, default_value_t = ImitateConfig::default().layers)]
    layers: usize,
    /// Seed of the initial weights and of the order of the states.
    #[arg(long, default_value_t = ImitateConfig::default().seed)]
    seed: u64,
    /// After each pass, add the states the exact best responses to the current actors reach
    /// (from `--starts` random starts) this many times more to the next pass (0: plain
    /// imitation).
    #[arg(long, default_value_t = ImitateConfig::default().boost)]
    boost: usize,
    /// Random starts from which the best responses are played to find the states to boost.
    #[arg(long, default_value_t = 2000)]
    starts: usize,
    /// Replace an existing output folder (one that `pursuit imitate` wrote).
    #[arg(long)]
    overwrite: bool,
}

/// `imitation.json`: how the actors learned their teacher.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct ImitationFile {
    /// The settings.
    pub config: ImitateConfig,
    /// States imitated (every state not yet captured).
    pub states: usize,
    /// Seconds of training.
    pub seconds: f64,
    /// After each pass.
    pub epochs: Vec<imitate::EpochStats>,
}

/// Runs `pursuit imitate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (scenario, game) = Scenario::load(&args.config.config, &args.config.set, Uses::game("imitate"))?;
    for (flag, value, lo, hi) in [
        ("--epochs", args.epochs, 1, 10_000),
        ("--hidden", args.hidden, 1, 4096),
        ("--layers", args.layers, 1, 8),
    ] {
        if value < lo || value > hi {
            bail!("{flag} {value}: give {lo} to {hi}");
        }
    }
    let config = ImitateConfig {
        epochs: args.epochs,
        hidden: args.hidden,
        layers: args.layers,
        seed: args.seed,
        boost: args.boost,
        ..ImitateConfig::default()
    };
    if args.boost > 100 {
        bail!("--boost {}: give 0 to 100", args.boost);
    }
    super::check_count("--starts", args.starts, "random starts")?;
    // Everything it holds is estimated, and every rule checked, before anything is computed.
    imitate::check(&game, &config)?;
    let claim = super::claim(
        &args.out,
        &IMITATION,
        "imitate",
        args.overwrite,
        std::slice::from_ref(&args.config.config),
    )?;
    let solution = Arc::new(pursuit_solver::solve(&game).context("the teacher needs the exact solution")?);
    let states = imitate::states(&game);
    let data = imitate::dataset(&game, &solution, &states);
    let bar = progress::bar(config.epochs as u64, "imitate", "passes");
    let t0 = std::time::Instant::now();
    // A best response that cannot be built stops the run at once (a boost without it would
    // silently be plain imitation).
    let hard =
        |actors: &[pursuit_marl::mlp::Mlp]| hard_states(&game, &data, actors, args.starts, scenario.seed);
    let trained = imitate::imitate(&game, &data, &config, hard, |s| {
        bar.set_message(format!("joint accuracy of the pursuers {:.2}%", 100.0 * s.joint_accuracy));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let (actors, history) = trained.context("the best responses to boost the hard states")?;
    let seconds = t0.elapsed().as_secs_f64();
    let last = history.last().expect("at least one pass");
    claim.write(|tmp| -> anyhow::Result<()> {
        let nets: Vec<(String, &pursuit_marl::mlp::Mlp)> =
            actors.iter().enumerate().map(|(i, a)| (format!("actor.{i}"), a)).collect();
        let header = json!({ "game": game.config(), "imitated": "optimal players of the exact solver" });
        pursuit_marl::checkpoint::save(&pursuit_marl::run::weights_path(tmp), &nets, header)?;
        let mut saved = scenario.clone();
        saved.paper = None;
        saved.train.hidden = config.hidden;
        pursuit_io::files::write_file(
            &tmp.join("config.json"),
            serde_json::to_string_pretty(&saved)? + "\n",
        )?;
        let file =
            ImitationFile { config: config.clone(), states: states.len(), seconds, epochs: history.clone() };
        pursuit_io::files::write_file(
            &tmp.join("imitation.json"),
            serde_json::to_string_pretty(&file)? + "\n",
        )?;
        Ok(())
    })?;
    let agents: Vec<String> = (0..game.n_agents())
        .map(|a| format!("{} {:.2}%", game.agent_id(a), 100.0 * last.accuracy[a]))
        .collect();
    crate::say(format!(
        "imitated the optimal players on {} states with {} x {} hidden actors in {seconds:.1} s: an optimal move chosen by {}; an optimal joint move by the pursuers {:.2}% -> {}",
        states.len(),
        config.layers,
        config.hidden,
        agents.join(", "),
        100.0 * last.joint_accuracy,
        args.out.display()
    ))?;
    Ok(())
}

/// The states that the exact best responses to `actors` reach from `starts` random starts:
/// the evader's best response against the actors' pursuers, and the pursuers' best response
/// against the actors' evader (indices into `data`, sorted). The games are played in batches
/// and only the states they visit are kept, so any number of starts takes bounded memory.
fn hard_states(
    game: &pursuit_env::Game,
    data: &imitate::Dataset,
    actors: &[pursuit_marl::mlp::Mlp],
    starts: usize,
    seed: u64,
) -> Result<(Vec<usize>, Vec<usize>), pursuit_solver::SolveError> {
    use pursuit_env::{Policy, Side, simulate_range};
    use pursuit_marl::player::LearnedPlayer;
    use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
    const BATCH: usize = 4096;
    let actors = Arc::new(actors.to_vec());
    let pursuers = LearnedPlayer::new("imitated".into(), Side::Pursuers, Arc::clone(&actors));
    let evader = LearnedPlayer::new("imitated".into(), Side::Evader, actors);
    let visited = |p: &dyn Policy, e: &dyn Policy| -> Vec<usize> {
        let mut seen = vec![false; data.len];
        for from in (0..starts).step_by(BATCH) {
            for g in simulate_range(game, p, e, from..(from + BATCH).min(starts), seed, &|| {}) {
                for t in 0..=g.steps() {
                    if let Some(i) = data.find(g.positions_at(t)) {
                        seen[i] = true;
                    }
                }
            }
        }
        (0..data.len).filter(|&i| seen[i]).collect()
    };
    let team = visited(&pursuers, &BestResponseEvader::new(game, &pursuers)?);
    let alone = visited(&BestResponsePursuers::new(game, &evader)?, &evader);
    Ok((team, alone))
}
