//! `pursuit bench`: measure a hot path and print its rate.

use super::OptionalConfigArgs;
use pursuit::scenario::Uses;
use pursuit_env::bench::EnvBench;
use std::time::Instant;

/// A folder of `pursuit bench --out`.
pub const BENCH: pursuit_io::output::Kind = pursuit_io::output::Kind::whole("bench");

/// Arguments of `pursuit bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to measure.
    #[command(subcommand)]
    what: What,
    /// Also write the figures to this JSON file, for a script to read (it must not exist:
    /// a benchmark never replaces a file).
    #[arg(long, global = true, value_name = "FILE")]
    json: Option<std::path::PathBuf>,
}

/// One measured figure.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measured {
    /// What was measured, e.g. `update_ms`.
    pub name: String,
    /// The value.
    pub value: f64,
    /// Its unit, e.g. `ms`.
    pub unit: String,
}

/// The JSON file of `pursuit bench --json FILE`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BenchFile {
    /// The benchmark: `env`, `analyze`, `update` or `solve`.
    pub bench: String,
    /// Worker threads it ran on.
    pub threads: usize,
    /// The figures, in the order printed.
    pub figures: Vec<Measured>,
}

fn figure(name: &str, value: f64, unit: &str) -> Measured {
    Measured { name: name.to_owned(), value, unit: unit.to_owned() }
}

/// The benchmarks.
#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Environment step with rewards and every agent's observation, one thread: agent-steps/s.
    Env {
        /// The scenario (default: the paper's game).
        #[command(flatten)]
        config: OptionalConfigArgs,
        /// Rounds per measurement.
        #[arg(long, default_value_t = 20_000_000)]
        rounds: usize,
        /// Measurements; the median is reported.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
    },
    /// The whole behaviour analysis (labels, elbow K = 1..10, t-SNE, mixture, report) of games
    /// between two players, greedy against greedy by default: seconds, per stage.
    Analyze {
        /// The scenario (default: the paper's game).
        #[command(flatten)]
        config: OptionalConfigArgs,
        /// Games to analyse.
        #[arg(long, default_value_t = 1000)]
        games: usize,
        /// The pursuers who play them (as `pursuit simulate --pursuers`).
        #[arg(long, default_value = "greedy")]
        pursuers: String,
        /// The evader who plays them (as `pursuit simulate --evader`); `random` gives short games
        /// with many identical rows.
        #[arg(long, default_value = "greedy")]
        evader: String,
        /// Keep the report here (default: a temporary folder, removed); must not exist, unless
        /// `--overwrite`.
        #[arg(long, value_name = "DIR")]
        out: Option<std::path::PathBuf>,
        /// Replace an existing `--out` folder (one that pursuit wrote).
        #[arg(long)]
        overwrite: bool,
    },
    /// One MADDPG update of every agent (batch from `train.batch`) and training throughput,
    /// on the paper's game: milliseconds per update, episodes per second.
    Update {
        /// Updates to time; the median is reported.
        #[arg(long, default_value_t = 30)]
        repeats: usize,
        /// Training episodes for the throughput figure (0 to skip).
        #[arg(long, default_value_t = 2000)]
        episodes: u64,
    },
    /// Training as `pursuit train` runs it (league, teacher, exploitability and all) for a few
    /// episodes, into a temporary folder: each part's seconds (games, updates, the league's
    /// best responses, exploitability), then the median update with and without the teacher.
    Train {
        /// The scenario, e.g. `configs/r1-robust.toml`.
        #[command(flatten)]
        config: super::ConfigArgs,
        /// Episodes to train (the learning-rate schedule stays the file's `train.episodes`).
        #[arg(long, default_value_t = 5000)]
        episodes: u64,
        /// Updates to time after training, with the teacher and without; the medians are
        /// reported (0 to skip).
        #[arg(long, default_value_t = 20)]
        repeats: usize,
    },
    /// Both exact best responses to a pair of deterministic players (the answered player's
    /// moves in every state, then the sweeps), on all cores: seconds.
    BestResponse {
        /// The scenario (default: the paper's game).
        #[command(flatten)]
        config: OptionalConfigArgs,
        /// The pursuers answered: `greedy`, `optimal` or `learned:RUN_DIR`.
        #[arg(long, default_value = "greedy")]
        pursuers: String,
        /// The evader answered.
        #[arg(long, default_value = "greedy")]
        evader: String,
    },
    /// The league teacher's tables (every state's optimal moves of both sides, from the exact
    /// solution), on all cores: seconds; with `--reference`, also the per-state reference
    /// computation of the same tables, checked equal.
    Teacher {
        /// The scenario (default: the paper's game).
        #[command(flatten)]
        config: OptionalConfigArgs,
        /// Also compute the tables state by state (the players' own per-state functions) and
        /// check that they are the same.
        #[arg(long)]
        reference: bool,
    },
    /// The exact solver (V+ and V- of every state), on all cores: seconds.
    Solve {
        /// The scenario (default: the paper's game).
        #[command(flatten)]
        config: OptionalConfigArgs,
        /// Measurements; the median is reported.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
    },
}

/// The settings the benchmarks of games use.
const GAME: Uses = Uses::game("bench");

/// Checks a count of a benchmark: 1 to `limit`.
fn count(flag: &str, value: u64, limit: u64) -> anyhow::Result<()> {
    if value == 0 || value > limit {
        anyhow::bail!("{flag} {value}: give 1 to {limit}");
    }
    Ok(())
}

/// Runs `pursuit bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(path) = &args.json {
        if std::fs::symlink_metadata(path).is_ok() {
            anyhow::bail!(
                "--json {}: the file exists (choose another; a benchmark never replaces a file)",
                path.display()
            );
        }
        // Its folder is checked before the measurement, not after it.
        let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
        if !parent.is_dir() {
            anyhow::bail!("--json {}: the folder {} does not exist", path.display(), parent.display());
        }
    }
    let json = args.json.clone();
    let bench = match &args.what {
        What::Env { .. } => "env",
        What::Analyze { .. } => "analyze",
        What::Update { .. } => "update",
        What::Train { .. } => "train",
        What::Solve { .. } => "solve",
        What::BestResponse { .. } => "best-response",
        What::Teacher { .. } => "teacher",
    };
    let figures = measure(args)?;
    if let Some(path) = json {
        let file = BenchFile { bench: bench.to_owned(), threads: rayon::current_num_threads(), figures };
        pursuit_io::files::write_file(&path, serde_json::to_string_pretty(&file)? + "\n")
            .map_err(|e| anyhow::anyhow!("--json {}: {e}", path.display()))?;
    }
    Ok(())
}

/// Runs the benchmark, prints its figures and returns them.
fn measure(args: Args) -> anyhow::Result<Vec<Measured>> {
    match &args.what {
        What::Env { rounds, repeats, .. } => {
            count("--rounds", *rounds as u64, 10_000_000_000)?;
            count("--repeats", *repeats as u64, 1000)?;
        }
        What::Update { repeats, episodes } => {
            count("--repeats", *repeats as u64, 1000)?;
            if *episodes > 10_000_000 {
                anyhow::bail!("--episodes {episodes}: give 0 to 10000000");
            }
        }
        What::Solve { repeats, .. } => count("--repeats", *repeats as u64, 1000)?,
        What::Train { episodes, repeats, .. } => {
            count("--episodes", *episodes, 10_000_000)?;
            if *repeats > 1000 {
                anyhow::bail!("--repeats {repeats}: give 0 to 1000");
            }
        }
        What::Analyze { .. } | What::BestResponse { .. } | What::Teacher { .. } => {}
    }
    match args.what {
        What::Analyze { config, games, pursuers, evader, out, overwrite } => {
            let scenario =
                config.read(Uses { command: "bench analyze", game: true, analysis: true, train: false })?;
            super::check_games(games)?;
            let game = scenario.game.clone().validate()?;
            // The players are built before the output is claimed: a bad name writes nothing.
            let players = pursuit::players::build(&game, &pursuers, &evader)?;
            pursuit_io::limits::check_memory(
                format!("the analysis of {games} games"),
                // The games themselves (a position and a move per agent and round), then the
                // analysis of them.
                (games as u64)
                    .saturating_mul(u64::from(game.config().max_steps) + 1)
                    .saturating_mul(game.n_agents() as u64 * 9)
                    .saturating_add(scenario.analysis.memory_bytes(&game, games)),
                "analyse fewer games",
            )?;
            // The output is claimed before any work; without --out, a fresh temporary folder.
            let claim = match &out {
                Some(dir) => Some(super::claim(dir, &BENCH, "bench", overwrite, &[])?),
                None => None,
            };
            let records = pursuit_env::simulate(
                &game,
                players.pursuers.as_ref(),
                players.evader.as_ref(),
                games,
                scenario.seed,
                &|| {},
            );
            let config = pursuit_env::Valid::new(scenario.analysis.clone())?;
            let t0 = Instant::now();
            let analysis = pursuit_analysis::analysis::analyze(&game, &records, &config);
            let t_analysis = t0.elapsed().as_secs_f64();
            // The figure claims to time the whole analysis: a clustering that was skipped (too
            // few captured games) or an embedding that failed would make it a time of less.
            let Some(clustering) = &analysis.clustering else {
                anyhow::bail!(
                    "bench analyze: the clustering did not run ({}); nothing to time, use more --games",
                    analysis.clustering_skipped.as_deref().unwrap_or("no reason given")
                );
            };
            anyhow::ensure!(
                clustering.tsne.iter().any(|v| v.is_finite()),
                "bench analyze: the t-SNE embedding did not run; nothing to time"
            );
            let write = |dir: &std::path::Path| -> anyhow::Result<()> {
                pursuit_analysis::outputs::write_report(
                    dir,
                    &game,
                    &records,
                    &analysis,
                    &scenario.analysis,
                    "bench",
                )?;
                Ok(())
            };
            match claim {
                Some(claim) => claim.write(write)?,
                None => write(tempfile::tempdir()?.path())?,
            }
            let total = t0.elapsed().as_secs_f64();
            let t = analysis.timings;
            crate::say(format!(
                "analyze {games} games, {pursuers} vs {evader} ({} threads): analysis {t_analysis:.2} s, with the report {total:.2} s\n  \
                 stages: {}",
                rayon::current_num_threads(),
                t.line(),
            ))?;
            Ok(vec![
                figure("analysis_s", t_analysis, "s"),
                figure("with_report_s", total, "s"),
                figure("labels_s", t.labels, "s"),
                figure("features_s", t.features, "s"),
                figure("elbow_s", t.elbow, "s"),
                figure("fit_s", t.fit, "s"),
                figure("mixture_s", t.mixture, "s"),
                figure("scores_s", t.scores, "s"),
                figure("tsne_s", t.tsne, "s"),
            ])
        }
        What::Update { repeats, episodes } => {
            let game = pursuit_env::GameConfig::default().validate()?;
            let config = pursuit_marl::config::TrainConfig { warmup: 1024, ..Default::default() };
            let mut trainer = pursuit_marl::trainer::Trainer::new(game, config, 1)?;
            while trainer.updates == 0 {
                trainer.step()?;
            }
            let repeats = repeats.max(1);
            let flops_before = pursuit_marl::linalg::flops();
            let median = median_update_ms(&mut trainer, repeats);
            // The products' operations per update, counted by `linalg::matmul` itself.
            let gflop = (pursuit_marl::linalg::flops() - flops_before) as f64 / repeats as f64 / 1e9;
            let threads = rayon::current_num_threads();
            let peak = pursuit_marl::linalg::peak_flops(threads, 0.5) / 1e9;
            let limit_ms = gflop / peak * 1e3;
            let mut figures = vec![
                figure("update_ms", median, "ms"),
                figure("update_gflop", gflop, "GFLOP"),
                figure("peak_gflops", peak, "GFLOP/s"),
                figure("limit_ms", limit_ms, "ms"),
                figure("ratio_to_limit", median / limit_ms, "x"),
            ];
            crate::say(format!(
                "MADDPG update, 3 agents, batch {} ({threads} threads, {} kernels): {median:.2} ms (median of {})",
                trainer.config.batch,
                pursuit_marl::linalg::kernel(),
                repeats
            ))?;
            crate::say(format!(
                "  {gflop:.3} GFLOP in products, {:.0} GFLOP/s; peak (FMA chains, {threads} threads) {peak:.0} GFLOP/s, \
                 so at least {limit_ms:.2} ms: the update takes {:.2}x that",
                gflop / median * 1e3,
                median / limit_ms
            ))?;
            // Batch-1 inference of the three actors for one game step (the test-time path).
            {
                use pursuit_env::{Policy, Side};
                let actors =
                    std::sync::Arc::new(trainer.agents.iter().map(|a| a.actor.clone()).collect::<Vec<_>>());
                let mut p = pursuit_marl::player::LearnedPlayer::new(
                    "learned".into(),
                    Side::Pursuers,
                    actors.clone(),
                );
                let mut e = pursuit_marl::player::LearnedPlayer::new("learned".into(), Side::Evader, actors);
                let game = &trainer.game;
                let state =
                    game.reset(&mut pursuit_env::seed::stream_rng(1, pursuit_env::seed::Stream::Start));
                let mut rng = pursuit_env::seed::stream_rng(1, pursuit_env::seed::Stream::Pursuers);
                let mut moves = vec![pursuit_env::Move::Stay; game.n_agents()];
                let np = game.n_pursuers();
                let calls = 100_000;
                let t0 = Instant::now();
                for _ in 0..calls {
                    p.act(game, &state, &mut rng, &mut moves[..np]);
                    e.act(game, &state, &mut rng, &mut moves[np..]);
                }
                std::hint::black_box(&moves);
                let us = t0.elapsed().as_secs_f64() / f64::from(calls) * 1e6;
                figures.push(figure("inference_us", us, "us"));
                crate::say(format!("three-actor inference, batch 1, one thread: {us:.2} us per game step"))?;
            }
            if episodes > 0 {
                let start = trainer.episodes;
                let t0 = Instant::now();
                while trainer.episodes < start + episodes {
                    trainer.step()?;
                }
                let secs = t0.elapsed().as_secs_f64();
                figures.push(figure("episodes_per_s", episodes as f64 / secs, "episodes/s"));
                crate::say(format!(
                    "training throughput: {:.0} episodes/s ({} episodes in {secs:.1} s; 100,000 episodes would take {:.1} min)",
                    episodes as f64 / secs,
                    episodes,
                    100_000.0 / (episodes as f64 / secs) / 60.0
                ))?;
            }
            Ok(figures)
        }
        What::Train { config, episodes, repeats } => train(&config, episodes, repeats),
        What::BestResponse { config, pursuers, evader } => {
            use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers, BuildTime};
            let game = config.read(GAME)?.game.validate()?;
            let players = pursuit::players::build(&game, &pursuers, &evader)?;
            let t0 = Instant::now();
            let br_e = BestResponseEvader::new(&game, players.pursuers.as_ref())?;
            let t1 = Instant::now();
            let br_p = BestResponsePursuers::new(&game, players.evader.as_ref())?;
            let t2 = Instant::now();
            let states = (game.free_cells().len() as u64).pow(game.n_agents() as u32);
            let line = |what: &str, answered: &str, total: f64, b: BuildTime| {
                format!(
                    "{what} to {answered}: {total:.2} s ({:.2} s its moves in every state, {:.2} s for {} sweeps)",
                    b.moves_seconds, b.sweeps_seconds, b.sweeps
                )
            };
            let (e_s, p_s) = ((t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64());
            crate::say(format!(
                "best responses on {} x {}{} ({} pursuers, {states} ordered states), {} threads: {:.2} s\n  {}\n  {}",
                game.width(),
                game.height(),
                if game.dims() == 3 { format!(" x {}", game.depth()) } else { String::new() },
                game.n_pursuers(),
                rayon::current_num_threads(),
                e_s + p_s,
                line("the evader's", &pursuers, e_s, br_e.build_time()),
                line("the pursuers'", &evader, p_s, br_p.build_time()),
            ))?;
            Ok(vec![
                figure("both_s", e_s + p_s, "s"),
                figure("evader_s", e_s, "s"),
                figure("evader_moves_s", br_e.build_time().moves_seconds, "s"),
                figure("evader_sweeps_s", br_e.build_time().sweeps_seconds, "s"),
                figure("pursuers_s", p_s, "s"),
                figure("pursuers_moves_s", br_p.build_time().moves_seconds, "s"),
                figure("pursuers_sweeps_s", br_p.build_time().sweeps_seconds, "s"),
            ])
        }
        What::Teacher { config, reference } => {
            use pursuit_marl::teacher::Teacher;
            let game = config.read(GAME)?.game.validate()?;
            let most = pursuit_solver::players::most_pursuers_in_a_joint_set(game.dims());
            if game.n_pursuers() > most {
                anyhow::bail!(
                    "--config: the teacher holds up to 128 joint pursuer moves ({most} pursuers in {}-D), this game has {} pursuers",
                    game.dims(),
                    game.n_pursuers()
                );
            }
            pursuit_io::limits::check_memory(
                "the teacher's tables".to_owned(),
                pursuit_marl::teacher::memory_bytes(&game).saturating_mul(if reference { 2 } else { 1 }),
                "choose a smaller game",
            )?;
            let solution = std::sync::Arc::new(pursuit_solver::solve(&game)?);
            let t0 = Instant::now();
            let teacher = Teacher::new(&game, &solution);
            let batched = t0.elapsed().as_secs_f64();
            let mut figures = vec![figure("teacher_s", batched, "s")];
            let mut text = format!(
                "the teacher's tables on {} x {}{} ({} pursuers, {} ordered states), {} threads: {batched:.2} s",
                game.width(),
                game.height(),
                if game.dims() == 3 { format!(" x {}", game.depth()) } else { String::new() },
                game.n_pursuers(),
                teacher.pursuers.len(),
                rayon::current_num_threads(),
            );
            if reference {
                let t1 = Instant::now();
                let per_state = Teacher::per_state(&game, &solution);
                let secs = t1.elapsed().as_secs_f64();
                if per_state.pursuers != teacher.pursuers || per_state.evader != teacher.evader {
                    anyhow::bail!("the teacher's tables differ from the per-state reference's");
                }
                figures.push(figure("reference_s", secs, "s"));
                figures.push(figure("speedup", secs / batched, "x"));
                text +=
                    &format!("; state by state {secs:.2} s, the same tables ({:.1}x faster)", secs / batched);
            }
            crate::say(text)?;
            Ok(figures)
        }
        What::Solve { config, repeats } => {
            let game = config.read(GAME)?.game.validate()?;
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..repeats.max(1) {
                let s = pursuit_solver::solve(&game)?;
                times.push(s.seconds);
                last = Some(s);
            }
            let (runs, median) = (times.len(), median(times));
            let s = last.expect("at least one solve");
            crate::say(format!(
                "solve {} x {} ({} pursuers, {} placements x {} cells, {} + {} sweeps), {} threads: {:.4} s (median of {})",
                game.width(),
                game.height(),
                game.n_pursuers(),
                s.space.placements,
                s.space.n_cells(),
                s.sweeps_upper,
                s.sweeps_lower,
                rayon::current_num_threads(),
                median,
                runs
            ))?;
            Ok(vec![figure("solve_s", median, "s")])
        }
        What::Env { config, rounds, repeats } => {
            let game = config.read(GAME)?.game.validate()?;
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
            let runs = rates.len();
            let median = median(rates);
            crate::say(format!(
                "env step+rewards+observations, 1 thread: {:.1} M agent-steps/s ({:.1} ns per round of {agents} agents; median of {})",
                median / 1e6,
                agents as f64 / median * 1e9,
                runs
            ))?;
            Ok(vec![
                figure("agent_steps_per_s", median, "agent-steps/s"),
                figure("round_ns", agents as f64 / median * 1e9, "ns"),
            ])
        }
    }
}

/// The median of `times` (not empty).
fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// The median milliseconds of `repeats` (at least 1) updates of `trainer`.
fn median_update_ms(trainer: &mut pursuit_marl::trainer::Trainer, repeats: usize) -> f64 {
    median(
        (0..repeats)
            .map(|_| {
                let t0 = Instant::now();
                std::hint::black_box(trainer.update());
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}

/// `pursuit bench train`: the real training loop ([`pursuit_marl::run::train`]) in a
/// temporary folder, so every part a run pays for (the CSVs and checkpoints included) is timed.
fn train(config: &super::ConfigArgs, episodes: u64, repeats: usize) -> anyhow::Result<Vec<Measured>> {
    use pursuit_marl::trainer::Trainer;
    let scenario = pursuit::scenario::Scenario::read(
        Some(&config.config),
        &config.set,
        Uses { command: "bench train", game: true, analysis: false, train: true },
    )?;
    let game = scenario.game.clone().validate()?;
    let user = serde_json::to_value(&scenario)?;
    let t0 = Instant::now();
    // The solver, the teacher's tables and the league's first best responses.
    let mut trainer = Trainer::new(game, scenario.train.clone(), scenario.seed)?;
    let setup = t0.elapsed().as_secs_f64();
    let setup_league = trainer.timing.league;
    let dir = tempfile::tempdir()?;
    pursuit_marl::run::start(dir.path(), &trainer, &user)?;
    let bar = crate::progress::bar(episodes, "bench train", "episodes");
    let t1 = Instant::now();
    let every = scenario.train.checkpoint_every;
    pursuit_marl::run::train(dir.path(), &mut trainer, episodes, every, &user, |t, _, _| {
        bar.set_position(t.episodes.min(episodes));
        std::ops::ControlFlow::Continue(())
    })?;
    bar.finish_and_clear();
    let training = t1.elapsed().as_secs_f64();
    let t = trainer.timing;
    let league = t.league - setup_league;
    let per_update = t.updates / trainer.updates.max(1) as f64 * 1e3;
    let mut figures = vec![
        figure("setup_s", setup, "s"),
        figure("training_s", training, "s"),
        figure("games_s", t.games, "s"),
        figure("updates_s", t.updates, "s"),
        figure("best_responses_s", league, "s"),
        figure("exploitability_s", t.exploitability, "s"),
        figure("updates", trainer.updates as f64, "updates"),
        figure("update_ms_in_training", per_update, "ms"),
    ];
    let mut text = format!(
        "bench train {} ({episodes} episodes, {} threads): setup {setup:.2} s (solver, tables, first best responses), \
         training {training:.2} s\n  games {:.2} s, updates {:.2} s ({} at {per_update:.2} ms), best responses {league:.2} s, \
         exploitability {:.2} s",
        config.config.display(),
        rayon::current_num_threads(),
        t.games,
        t.updates,
        trainer.updates,
        t.exploitability,
    );
    if repeats > 0 && trainer.updates > 0 {
        let with = median_update_ms(&mut trainer, repeats);
        figures.push(figure("update_ms", with, "ms"));
        text += &format!("\n  one update: {with:.2} ms (median of {repeats})");
        if let Some(teacher) = trainer.teacher.take() {
            let without = median_update_ms(&mut trainer, repeats);
            trainer.teacher = Some(teacher);
            figures.push(figure("update_without_teacher_ms", without, "ms"));
            figures.push(figure("teacher_share", 1.0 - without / with, "fraction"));
            text += &format!(
                ", {without:.2} ms without the teacher (the teacher is {:.0}% of it)",
                100.0 * (1.0 - without / with)
            );
        }
    }
    crate::say(text)?;
    Ok(figures)
}
