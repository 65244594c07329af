//! `pursuit train`: MADDPG self-play of pursuers and evader (Algorithm 1), checkpointed and
//! resumable (`pursuit_marl::run`).

use crate::progress;
use anyhow::{Context, bail};
use pursuit::scenario::{Scenario, Uses};
use pursuit_env::load::first_difference;
use pursuit_io::files::write_file;
use pursuit_io::output::OutputDir;
use pursuit_marl::exploitability::Measurement;
use pursuit_marl::logs::{EpisodeRow, LossRow, TrainSummary};
use pursuit_marl::run::{self, Ended};
use pursuit_marl::trainer::Trainer;
use pursuit_plot::curves::{EpisodePoint, LearningCurves, LossPoint, Measured};
use pursuit_plot::figure::save;
use std::collections::VecDeque;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `pursuit train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (TOML), e.g. `configs/e1-default.toml` (with `--resume`: optional, and
    /// if given it must be the run's own).
    #[arg(long, value_name = "FILE", required_unless_present = "resume")]
    config: Option<PathBuf>,
    /// Override a setting: `--set train.lr_actor=0.005` (repeatable; validated like the file).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Run folder: checkpoint.safetensors, weights.safetensors, config.json, metrics.csv,
    /// losses.csv, summary.json, curves.png and curves.svg.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Episodes in all (default: `train.episodes`); with `--resume`, a new total to train to.
    /// Training stops after the first round of `train.n_envs` games that reaches it, so up to
    /// `n_envs - 1` more episodes end (`summary.json` says how many).
    #[arg(long)]
    episodes: Option<u64>,
    /// Master seed (default: the scenario's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Continue the run in `--out` from its newest checkpoint.
    #[arg(long, conflicts_with = "overwrite")]
    resume: bool,
    /// Replace an existing run folder.
    #[arg(long)]
    overwrite: bool,
}

/// The settings `pursuit train` uses: the game, the seed and `[train]`.
pub const USES: Uses = Uses { command: "train", game: true, analysis: false, train: true };

/// The scenario of a new run: the file with `--set`, `--seed` and `--episodes`.
fn new_scenario(args: &Args, file: &Path) -> anyhow::Result<Scenario> {
    let (mut s, _) = Scenario::load(file, &args.set, USES)?;
    s.paper = None; // the paper's values belong to the report, not to the run
    s.seed = args.seed.unwrap_or(s.seed);
    if let Some(e) = args.episodes {
        s.train.episodes = e;
    }
    s.train.check()?;
    Ok(s)
}

/// Reads a run's `config.json`.
fn saved_scenario(out: &Path) -> anyhow::Result<Scenario> {
    let path = out.join("config.json");
    let text = pursuit_io::files::read_text(&path, pursuit_io::files::CONFIG_LIMIT)
        .with_context(|| format!("--resume: {} is not a run folder", out.display()))?;
    serde_json::from_str(&text).with_context(|| format!("--resume: {} is malformed", path.display()))
}

/// The window of the success and capture time reported during and after training
/// (`success_last_1000` in `summary.json`): the last this many episodes.
const RECENT: usize = 1000;

/// The progress line's success and capture time are refreshed every this many updates.
const PROGRESS_EVERY: u64 = 10;

/// Runs `pursuit train`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let out = args.out.clone();
    let (mut claim, scenario, mut trainer, dir, replacing) = if args.resume {
        if !out.is_dir() {
            bail!("--resume: {} is not a run folder (it does not exist)", out.display());
        }
        let claim = OutputDir::open(&out, &run::RUN, "train", false, |d| {
            // A run folder written before folders had markers.
            d.join("config.json").is_file() && run::checkpoint_path(d).is_file()
        })
        .map_err(super::out_error)?;
        let mut saved = saved_scenario(&out)?;
        if let Some(file) = &args.config {
            let mut given = new_scenario(&args, file)?;
            given.train.episodes = saved.train.episodes;
            if let Some((field, a, b)) = first_difference(&given, &saved, "") {
                bail!(
                    "--resume: {} (with --set and --seed) differs from the configuration of the run in {}: {field} is {a} there and {b} in the run; resume without --config or train into a new folder",
                    file.display(),
                    out.display()
                );
            }
        } else if !args.set.is_empty() || args.seed.is_some_and(|s| s != saved.seed) {
            bail!("--resume continues the run as configured: --set and --seed cannot change it");
        }
        if let Some(e) = args.episodes {
            saved.train.episodes = e;
            saved.train.check()?;
        }
        if !run::checkpoint_path(&out).exists() {
            bail!(
                "--resume: {} holds no checkpoint.safetensors to continue from (a run of an older version killed before its first checkpoint): start it again with --overwrite",
                out.display()
            );
        }
        let game = saved.game.clone().validate().context("invalid game in the run's configuration")?;
        let expected = saved.clone();
        let (trainer, _) = run::resume(&out, game, saved.train.clone(), |user| {
            let mut taken: Scenario = serde_json::from_value(user.clone())
                .map_err(|e| format!("its settings are unreadable ({e})"))?;
            taken.train.episodes = expected.train.episodes;
            match first_difference(&taken, &expected, "") {
                None => Ok(()),
                Some((field, a, b)) => Err(format!(
                    "it was taken with other settings than the run's config.json says ({field} is {a} in the checkpoint and {b} in config.json): restore config.json, or train into a new folder"
                )),
            }
        })?;
        (claim, saved, trainer, out.clone(), false)
    } else {
        let file = args.config.as_deref().expect("clap requires --config");
        let scenario = new_scenario(&args, file)?;
        let game = scenario.game.clone().validate().context("invalid game")?;
        let mut claim = super::claim(&out, &run::RUN, "train", args.overwrite, &[file.to_owned()])?;
        // Everything that can fail at the start fails here, before a file is written.
        let trainer = Trainer::new(game, scenario.train.clone(), scenario.seed)?;
        // The run starts in a temporary sibling: its configuration, its logs and a first
        // checkpoint. A new run is then renamed into place and trained there (so a kill at any
        // moment leaves either nothing or a run that `--resume` continues); a replacement is
        // trained beside the old run, which it replaces only when it has finished.
        let replacing = claim.path().exists();
        let tmp = claim.begin().map_err(super::out_error)?;
        write_file(&tmp.join("config.json"), serde_json::to_string_pretty(&scenario)? + "\n")?;
        run::start(&tmp, &trainer, &serde_json::to_value(&scenario)?)?;
        let dir = if replacing {
            tmp
        } else {
            claim.commit(&tmp).map_err(super::out_error)?;
            claim.mark_in_place().map_err(super::out_error)?;
            claim.path().to_owned()
        };
        (claim, scenario, trainer, dir, replacing)
    };
    let out = &dir;
    // A resume that fails leaves the run as it was: its config.json, and its logs cut back to
    // its last checkpoint.
    let before = if args.resume { Some(std::fs::read(out.join("config.json"))?) } else { None };
    let restore = |e: anyhow::Error| -> anyhow::Error {
        if let Some(text) = &before {
            let _ = write_file(&out.join("config.json"), text);
            let _ = run::rewind(out);
        }
        e
    };
    if args.resume && scenario.train.episodes <= trainer.episodes {
        bail!(
            "--resume: the run in {} has trained {} episodes already, as many as its total of {}; give a larger --episodes to train on",
            args.out.display(),
            trainer.episodes,
            scenario.train.episodes
        );
    }
    write_file(&out.join("config.json"), serde_json::to_string_pretty(&scenario)? + "\n")?;
    let episodes = scenario.train.episodes;
    let started = trainer.episodes;
    let bar = progress::bar(episodes, "train", "episodes");
    bar.set_position(started.min(episodes));
    bar.reset_eta();
    let mut recent: VecDeque<(bool, u32)> = VecDeque::with_capacity(RECENT);
    let t0 = Instant::now();
    let ended = run::train(
        out,
        &mut trainer,
        episodes,
        scenario.train.checkpoint_every,
        &serde_json::to_value(&scenario)?,
        |trainer, done, stats| {
            for ep in done {
                if recent.len() == RECENT {
                    recent.pop_front();
                }
                recent.push_back((ep.captured, ep.steps));
            }
            bar.set_position(trainer.episodes.min(episodes));
            if stats.is_some() && trainer.updates.is_multiple_of(PROGRESS_EVERY) {
                let caught = recent.iter().filter(|r| r.0).count();
                let mean =
                    recent.iter().filter(|r| r.0).map(|r| f64::from(r.1)).sum::<f64>() / caught.max(1) as f64;
                bar.set_message(format!(
                    "success {:.1}%, capture {mean:.1} steps",
                    100.0 * caught as f64 / recent.len().max(1) as f64
                ));
            }
            ControlFlow::Continue(())
        },
    );
    bar.finish_and_clear();
    match ended {
        Ok(Ended::Done) => {}
        Ok(Ended::Stopped) => unreachable!("the observer never stops"),
        Err(e) => return Err(restore(e.into())),
    }
    let seconds = t0.elapsed().as_secs_f64();
    let (success, capture) = finish(out, &scenario, &trainer, started, seconds).map_err(restore)?;
    if replacing {
        claim.commit(out).map_err(super::out_error)?;
    }
    let out = claim.shown();
    crate::say(format!(
        "trained {} episodes ({} this time) in {seconds:.1} s ({:.0} episodes/s, {} updates): success over the last {} episodes {:.1}%, capture {capture:.1} steps -> {}",
        trainer.episodes,
        trainer.episodes - started,
        (trainer.episodes - started) as f64 / seconds.max(1e-9),
        trainer.updates,
        trainer.episodes.min(RECENT as u64),
        100.0 * success,
        out.display()
    ))?;
    Ok(())
}

/// Writes `summary.json` and the learning curves from the run's CSVs; returns the success rate
/// and mean capture time over the last 1000 episodes.
fn finish(
    out: &Path,
    scenario: &Scenario,
    trainer: &Trainer,
    started: u64,
    seconds: f64,
) -> anyhow::Result<(f64, f64)> {
    let game = &trainer.game;
    let ids: Vec<String> = (0..game.n_agents()).map(|a| game.agent_id(a)).collect();
    // In league training the curves follow the games between the two learners.
    let history: Vec<EpisodePoint> = EpisodeRow::read(&out.join("metrics.csv"), &ids)?
        .into_iter()
        .filter(EpisodeRow::between_learners)
        .map(|r| EpisodePoint {
            episode: r.episode,
            captured: r.captured,
            steps: r.steps,
            returns: r.returns,
        })
        .collect();
    let exploit_path = out.join("exploitability.csv");
    let exploit: Vec<(u64, Vec<f64>)> = if exploit_path.is_file() {
        Measurement::read(&exploit_path)?.iter().map(|m| (m.episode, m.values().to_vec())).collect()
    } else {
        Vec::new()
    };
    let mut losses: Vec<LossPoint> = Vec::new();
    for row in LossRow::read(&out.join("losses.csv"))? {
        let loss = [row.critic_loss, row.actor_loss];
        match losses.last_mut() {
            Some(p) if p.update == row.update => p.critic_actor.push(loss),
            _ => losses.push(LossPoint { update: row.update, critic_actor: vec![loss] }),
        }
    }
    let last = &history[history.len().saturating_sub(RECENT)..];
    let caught: Vec<f64> = last.iter().filter(|e| e.captured).map(|e| f64::from(e.steps)).collect();
    let success = caught.len() as f64 / last.len().max(1) as f64;
    let capture = caught.iter().sum::<f64>() / caught.len().max(1) as f64;
    let summary = TrainSummary {
        episodes: trainer.episodes,
        updates: trainer.updates,
        env_steps: trainer.env_steps,
        resumed_at: started,
        seconds,
        success_last_1000: success,
        capture_steps_last_1000: capture,
        timing: trainer.timing,
    };
    let window = (history.len() / 100).clamp(1, 1000);
    let title = format!(
        "{}: MADDPG learning curves, {} episodes, seed {}",
        scenario.name, trainer.episodes, scenario.seed
    );
    const EXPLOIT: [&str; 5] = [
        "pursuers: success vs best response",
        "pursuers: time / V+ vs best response",
        "pursuers: success vs greedy",
        "evader: time / V- vs best response",
        "evader: time / V+ vs optimal",
    ];
    let exploit = (!exploit.is_empty()).then_some(Measured { names: &EXPLOIT, rows: &exploit });
    let curves =
        LearningCurves { title: &title, agents: &ids, episodes: &history, losses: &losses, window, exploit };
    save(&curves, &out.join("curves.png"), &out.join("curves.svg"))?;
    // summary.json last: its presence marks a finished run.
    write_file(&TrainSummary::path(out), summary.to_json())?;
    Ok((success, capture))
}
