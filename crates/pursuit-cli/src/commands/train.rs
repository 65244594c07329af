//! `pursuit train`: MADDPG self-play of pursuers and evader (Algorithm 1).

use super::ConfigArgs;
use crate::progress;
use crate::scenario::Scenario;
use anyhow::{Context, bail};
use pursuit_analysis::figure::save;
use pursuit_analysis::figures::LearningCurves;
use pursuit_env::atomic;
use pursuit_marl::trainer::Trainer;
use std::collections::VecDeque;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `pursuit train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    config: ConfigArgs,
    /// Run folder: weights.safetensors, config.json, metrics.csv, losses.csv, summary.json,
    /// curves.png and curves.svg.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Episodes (default: `train.episodes`).
    #[arg(long)]
    episodes: Option<u64>,
    /// Master seed (default: the scenario's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Replace an existing run folder.
    #[arg(long)]
    overwrite: bool,
}

/// Runs `pursuit train`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (mut scenario, game) = Scenario::load(&args.config.config, &args.config.set)?;
    if let Some(e) = args.episodes {
        scenario.train.episodes = e;
    }
    let seed = args.seed.unwrap_or(scenario.seed);
    scenario.seed = seed;
    super::check_out(&args.out, args.overwrite)?;
    let episodes = scenario.train.episodes;
    let mut trainer = Trainer::new(game.clone(), scenario.train.clone(), seed)?;
    let ids: Vec<String> = (0..game.n_agents()).map(|a| game.agent_id(a)).collect();
    let mut metrics = format!(
        "episode,steps,captured,{}\n",
        ids.iter().map(|i| format!("return_{i}")).collect::<Vec<_>>().join(",")
    );
    let mut losses = String::from("update,agent,critic_loss,actor_loss\n");
    let bar = progress::bar(episodes, "train", "episodes");
    let mut recent: VecDeque<(bool, u32)> = VecDeque::with_capacity(1000);
    let mut history: Vec<(bool, u32, Vec<f32>)> = Vec::with_capacity(episodes.min(1 << 20) as usize);
    let mut loss_history: Vec<(u64, Vec<f32>)> = Vec::new();
    let t0 = Instant::now();
    let mut written = 0u64;
    while trainer.episodes < episodes {
        let (done, stats) = trainer.step();
        for ep in done {
            // Several games can end in one round; the ones past the budget are not recorded.
            if written == episodes {
                break;
            }
            written += 1;
            let n = written;
            let returns: Vec<String> = ep.returns.iter().map(|r| format!("{r}")).collect();
            let _ = writeln!(metrics, "{n},{},{},{}", ep.steps, ep.captured, returns.join(","));
            if recent.len() == 1000 {
                recent.pop_front();
            }
            recent.push_back((ep.captured, ep.steps));
            history.push((ep.captured, ep.steps, ep.returns.clone()));
            bar.set_position(n);
        }
        if let Some(stats) = stats {
            for (i, s) in stats.iter().enumerate() {
                if !s.critic_loss.is_finite() || !s.actor_loss.is_finite() {
                    bar.abandon();
                    bail!(
                        "training diverged at update {}: {} has a non-finite loss (critic {}, actor {}); nothing was written",
                        trainer.updates,
                        ids[i],
                        s.critic_loss,
                        s.actor_loss
                    );
                }
                if trainer.updates % 10 == 0 {
                    let _ =
                        writeln!(losses, "{},{},{},{}", trainer.updates, ids[i], s.critic_loss, s.actor_loss);
                }
            }
            if trainer.updates % 10 == 0 {
                loss_history.push((trainer.updates, stats.iter().map(|s| s.critic_loss).collect()));
            }
            let caught = recent.iter().filter(|r| r.0).count();
            let mean =
                recent.iter().filter(|r| r.0).map(|r| f64::from(r.1)).sum::<f64>() / caught.max(1) as f64;
            bar.set_message(format!(
                "success {:.1}%, capture {mean:.1} steps",
                100.0 * caught as f64 / recent.len().max(1) as f64
            ));
        }
    }
    bar.finish_and_clear();
    let seconds = t0.elapsed().as_secs_f64();
    let caught = recent.iter().filter(|r| r.0).count();
    let summary = serde_json::json!({
        "episodes": episodes,
        "updates": trainer.updates,
        "env_steps": trainer.env_steps,
        "seconds": seconds,
        "success_last_1000": caught as f64 / recent.len().max(1) as f64,
    });
    atomic::write_dir(&args.out, |tmp| -> anyhow::Result<()> {
        pursuit_marl::run::save_weights(tmp, &trainer)?;
        std::fs::write(tmp.join("config.json"), serde_json::to_string_pretty(&scenario)? + "\n")?;
        std::fs::write(tmp.join("metrics.csv"), &metrics)?;
        std::fs::write(tmp.join("losses.csv"), &losses)?;
        std::fs::write(tmp.join("summary.json"), serde_json::to_string_pretty(&summary)? + "\n")?;
        let window = (episodes as usize / 100).clamp(1, 1000);
        let title = format!("{}: MADDPG learning curves, {episodes} episodes, seed {seed}", scenario.name);
        let curves =
            LearningCurves { title: &title, agents: &ids, episodes: &history, losses: &loss_history, window };
        save(&curves, &tmp.join("curves.png"), &tmp.join("curves.svg"))?;
        Ok(())
    })
    .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "trained {episodes} episodes in {seconds:.1} s ({:.0} episodes/s, {} updates): success over the last {} episodes {:.1}% -> {}",
        episodes as f64 / seconds,
        trainer.updates,
        recent.len(),
        100.0 * caught as f64 / recent.len().max(1) as f64,
        args.out.display()
    );
    Ok(())
}
