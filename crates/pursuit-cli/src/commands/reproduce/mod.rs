//! `pursuit reproduce`: every experiment of the paper (SPEC section 8) from the files in
//! `configs/`, then one report.
//!
//! Each experiment `NAME` gets `OUT/NAME/` with the folders of the commands it runs, each step
//! being exactly a `pursuit` command line (the report lists them):
//!
//! | step | command | output |
//! |---|---|---|
//! | train | `pursuit train --config F --out OUT/NAME/run` | the run (checkpointed; resumed with `--resume`) |
//! | test | `pursuit eval --run .../run --games G --seed S` | `test/`: learned pursuers vs learned evader |
//! | greedy | `pursuit eval ... --evader greedy` | `test-greedy/` |
//! | analyze | `pursuit analyze .../test` | `test/analysis/` |
//! | solve | `pursuit solve --config F --summary-only` | `solve/summary.json` (bounded grids) |
//! | exploit | `pursuit exploit --pursuers learned:.../run --evader learned:.../run --starts .../test` | `exploit/`: both sides' exploitability (where the best responses fit) |
//! | capacity | `pursuit imitate ...` and `pursuit exploit` of its actors (league experiments) | `imitate/`, `exploit-imitate/` |
//! | learned exploit | `pursuit exploit ... --learned-br --no-exact --br-dir .../learned-br` | `exploit-learned/`: both sides against learned best responses (a lower bound; every experiment, open boundaries too), the learners kept in `learned-br/` |
//! | examples | (drawn by the suite) | `examples/`: the first captured and the first escaped test game |
//!
//! and the suite one more, `fig14/`: the same starts under shared and individual reward (the
//! first two experiments whose games differ only in the reward mode; drawn by the suite), and
//! with 3-D experiments `three-d/`: the exact capture time V+ of their test starts beside
//! their 2-D counterparts' ([`plane_counterpart`]).
//!
//! A step is done when its output exists (every command writes atomically, a training run is
//! done when its `summary.json` is written, a folder of figures when its marker is), so a
//! second start skips the finished steps and resumes a killed training from its last
//! checkpoint. The test games of every experiment use the same seed, so experiments on the
//! same grid start from identical positions (Fig. 14 compares E1 and E2 game by game). At the
//! end `OUT/report.md` and `OUT/report.html` are written from the folders: every step's output
//! read back typed (`results.rs`), the numbers computed from them (`stats.rs`), the figures
//! drawn by steps (`figures.rs`), the text laid out (`sections.rs`).

mod figures;
mod results;
mod sections;
mod stats;

use crate::progress;
use anyhow::{Context, bail};
use pursuit::scenario::{Scenario, Uses};
use pursuit_env::{Boundary, Game};
use pursuit_io::files::write_file;
use pursuit_io::output::{Kind, OutputDir};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `pursuit reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder: one subfolder per experiment, report.html, report.md.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Small budgets (the README's main command): 5,000 training episodes and 500 test games
    /// per experiment, minutes on 2 cores. Without it: the paper's scale (each file's
    /// `train.episodes`, 100,000 by default, and 1000 test games).
    #[arg(long)]
    quick: bool,
    /// The folder of experiment files: every scenario file (`*.toml`) in it is one experiment,
    /// unless it says `suite = false`. Its role in the report (the paper's E1 ... E5, a robust
    /// experiment) comes from its `[paper]` table and its settings, never from its name.
    #[arg(long, value_name = "DIR", default_value = "configs")]
    configs: PathBuf,
    /// Only these experiments (names, comma-separated), e.g. `e1-default,e2-individual-reward`.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    only: Vec<String>,
    /// Training episodes per experiment (replaces the preset's).
    #[arg(long)]
    episodes: Option<u64>,
    /// Test games per experiment (replaces the preset's).
    #[arg(long)]
    games: Option<usize>,
    /// A setting for every experiment, e.g. `--set train.hidden=64` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

/// `reproduce` uses every table of an experiment file.
const REPRODUCE_USES: Uses = Uses { command: "reproduce", game: true, analysis: true, train: true };

/// The seed of every experiment's test games (identical starts across experiments of a grid).
pub(crate) const TEST_SEED: u64 = 20_250_101;

/// One experiment of the suite.
pub(crate) struct Experiment {
    pub(crate) name: String,
    pub(crate) file: PathBuf,
    pub(crate) scenario: Scenario,
    pub(crate) game: Game,
    pub(crate) dir: PathBuf,
}

/// One step: what it does, the output that marks it done, and a guess of its cost in seconds
/// (for the ETA).
pub(crate) struct Step {
    /// The experiment it belongs to (its folder), or [`FIG14`] for the suite's own figure.
    pub(crate) experiment: String,
    pub(crate) name: StepName,
    pub(crate) action: Action,
    pub(crate) done: PathBuf,
    pub(crate) cost: f64,
}

/// The `experiment` of the suite's Fig. 14 step (its timing's key is `fig14/Fig. 14 games`).
pub(crate) const FIG14: &str = "fig14";

/// The `experiment` of the suite's 3-D figures step (`three-d/3-D figures`).
pub(crate) const THREE_D: &str = "three-d";

/// The steps of an experiment, in plan order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StepName {
    Train,
    Test,
    Greedy,
    Analysis,
    Solve,
    Exploit,
    /// Both sides against learned best responses.
    LearnedExploit,
    Capacity,
    CapacityExploit,
    Examples,
    Fig14,
    ThreeD,
    /// Optimal players (random ties) against the optimal evader or the greedy one.
    OptimalGames(Pairing),
    /// The behaviour analysis of those games.
    OptimalAnalysis(Pairing),
}

/// The evader the optimal pursuers (`optimal:random-ties`) meet in the analysis of optimal play.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Pairing {
    /// The optimal evader, ties at random: optimal play.
    Optimal,
    /// The greedy evader: competent, not optimal.
    Greedy,
}

impl Pairing {
    pub(crate) const ALL: [Pairing; 2] = [Pairing::Optimal, Pairing::Greedy];

    /// The folder of the games, in the experiment's folder.
    pub(crate) fn dir(self) -> &'static str {
        match self {
            Pairing::Optimal => "optimal",
            Pairing::Greedy => "optimal-greedy",
        }
    }

    /// The evader's player name.
    pub(crate) fn evader(self) -> &'static str {
        match self {
            Pairing::Optimal => "optimal:random-ties",
            Pairing::Greedy => "greedy",
        }
    }

    /// The pairing in words.
    pub(crate) fn label(self) -> &'static str {
        match self {
            Pairing::Optimal => "optimal vs optimal",
            Pairing::Greedy => "optimal vs greedy",
        }
    }
}

impl StepName {
    /// The step's name in the progress display, the report and `timings.json`.
    pub(crate) fn label(self) -> &'static str {
        match self {
            StepName::Train => "train",
            StepName::Test => "test games",
            StepName::Greedy => "vs greedy evader",
            StepName::Analysis => "analysis",
            StepName::Solve => "exact solver",
            StepName::Exploit => "exploitability",
            StepName::LearnedExploit => "learned exploitability",
            StepName::Capacity => "capacity check",
            StepName::CapacityExploit => "capacity exploitability",
            StepName::Examples => "example games",
            StepName::Fig14 => "Fig. 14 games",
            StepName::ThreeD => "3-D figures",
            StepName::OptimalGames(Pairing::Optimal) => "optimal games",
            StepName::OptimalGames(Pairing::Greedy) => "optimal vs greedy games",
            StepName::OptimalAnalysis(Pairing::Optimal) => "optimal analysis",
            StepName::OptimalAnalysis(Pairing::Greedy) => "optimal vs greedy analysis",
        }
    }
}

impl std::fmt::Display for StepName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// What a step does.
pub(crate) enum Action {
    /// A `pursuit` command line.
    Command(Vec<String>),
    /// Draw the experiment's example games ([`figures::draw_examples`]).
    Examples,
    /// Draw Fig. 14 from these two experiments (indices: shared, individual reward).
    Fig14(usize, usize),
    /// Draw the 3-D experiments' figures ([`figures::draw_three_d`]).
    ThreeD,
}

impl Step {
    /// The step as the report's table shows it: the command line, or what the suite draws.
    pub(crate) fn shown(&self) -> String {
        match &self.action {
            Action::Command(args) => format!("`pursuit {}`", args.join(" ")),
            Action::Examples => "(drawn by reproduce into examples/)".into(),
            Action::Fig14(..) => "(drawn by reproduce into fig14/)".into(),
            Action::ThreeD => "(drawn by reproduce into three-d/)".into(),
        }
    }
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

impl Experiment {
    /// Whether the experiment file says it reproduces the paper's experiment `which` (its game
    /// was checked to have that experiment's defining setting).
    pub(crate) fn is(&self, which: pursuit::scenario::PaperExperiment) -> bool {
        self.scenario.paper.as_ref().is_some_and(|p| p.experiment == which)
    }

    pub(crate) fn run(&self) -> PathBuf {
        self.dir.join("run")
    }
    pub(crate) fn test(&self) -> PathBuf {
        self.dir.join("test")
    }
    pub(crate) fn bounded(&self) -> bool {
        self.game.config().boundary == Boundary::Bounded
    }
    /// Why the best response cannot be tabulated here, if it cannot.
    pub(crate) fn exploit_blocked(&self) -> Option<String> {
        if !self.bounded() {
            return Some("the exact solver needs a bounded grid".into());
        }
        pursuit_solver::best_response::BestResponseEvader::check_size(&self.game).err().map(|e| e.to_string())
    }
}

/// The quick preset's lookahead of the learned best responses (`--br-set`).
const QUICK_LOOKAHEAD: [&str; 2] = ["lookahead=3", "lookahead_pursuers=2"];

/// The episodes of a learned best response to players trained for `trained` episodes: 30% of
/// them, at most the learner's default (`learned_br.episodes`, 30,000: the paper's scale of
/// 100,000 episodes gets it; the quick preset's 5,000 get 1,500).
pub(crate) fn br_episodes(trained: u64) -> u64 {
    (trained * 3 / 10).clamp(1, pursuit_marl::learned_br::BrConfig::default().episodes)
}

/// The episodes of an experiment's learned-exploitability step: [`br_episodes`] times the
/// board's cells over E1's 100 (at least once), as a larger board takes more to learn, and
/// twice that for each pursuer past two (three pursuers' 125 joint moves against two's 25).
/// Measured at the paper's scale, the learned pursuers' capture time over `V-` against the
/// exact pursuers' (before the shaping of their rewards): E5 15 x 15, 10.9% longer with
/// 30,000 episodes, 4.8% with 60,000, 5.1% with 67,500; 20 x 20, 20.1% longer with 30,000;
/// with it, R7's robust evader (three pursuers, 10 x 10): 10.5% longer with 30,000, 4.9%
/// with 60,000.
pub(crate) fn learned_exploit_episodes(trained: u64, game: &pursuit_env::Game) -> u64 {
    let pursuers = 2f64.powi(game.n_pursuers().saturating_sub(2) as i32);
    (br_episodes(trained) as f64 * larger_than_e1(game) * pursuers).round() as u64
}

/// How many times E1's 100 cells the board has, at least 1.
fn larger_than_e1(game: &pursuit_env::Game) -> f64 {
    let c = game.config();
    let cells = f64::from(c.width) * f64::from(c.height) * f64::from(c.depth);
    (cells / 100.0).max(1.0)
}

/// The learned pursuers' search at the paper's scale (`--br-set` settings): the learner's
/// defaults (10 rounds, 200 states kept a round) on a board of E1's 100 cells or fewer, and
/// on `r` times as many `10 r^(1/4)` rounds and `200 r^(5/3)` states, through the defaults and
/// the settings measured on E5 20 x 20 (`r` = 4: 14 rounds and 2,016 states; the learned
/// pursuers' capture time over `V-` 3.9% longer than the exact best response's, as with 2,000,
/// where the defaults gave 12.6%: `BrConfig::beam_pursuers` has the other settings measured).
/// Far from a capture the network alone decides, so the deeper search costs only near one.
pub(crate) fn learned_exploit_search(game: &pursuit_env::Game) -> Vec<String> {
    let r = larger_than_e1(game);
    if r <= 1.0 {
        return Vec::new();
    }
    let rounds = (10.0 * r.powf(0.25)).round() as u32;
    let beam = (200.0 * r.powf(5.0 / 3.0)).round() as usize;
    [format!("lookahead_pursuers={rounds}"), format!("beam_pursuers={beam}")]
        .into_iter()
        .flat_map(|s| ["--br-set".to_owned(), s])
        .collect()
}

/// `suite.json`: the settings a suite folder was started with, every experiment's resolved
/// configuration included. A second start must give the same, so that a report never mixes the
/// outputs of two configurations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Suite {
    /// `quick` or `paper`.
    pub(crate) preset: String,
    /// Training episodes per experiment (`None`: each file's `train.episodes`).
    pub(crate) episodes: Option<u64>,
    /// Test games per experiment.
    pub(crate) games: usize,
    /// The `--set` overrides given for every experiment.
    pub(crate) set: Vec<String>,
    /// The seed of every experiment's test games.
    pub(crate) test_seed: u64,
    /// The experiments, in order, each with its resolved configuration.
    pub(crate) experiments: Vec<SuiteExperiment>,
}

/// One experiment of `suite.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SuiteExperiment {
    /// The experiment's name (its file's stem).
    pub(crate) name: String,
    /// Its configuration, the overrides applied.
    pub(crate) config: Scenario,
}

impl Suite {
    fn of(args: &Args, episodes: Option<u64>, games: usize, exps: &[Experiment]) -> Self {
        Self {
            preset: if args.quick { "quick" } else { "paper" }.into(),
            episodes,
            games,
            set: args.set.clone(),
            test_seed: TEST_SEED,
            experiments: exps
                .iter()
                // The paper's values are the report's, not a setting of any step.
                .map(|e| SuiteExperiment {
                    name: e.name.clone(),
                    config: Scenario { paper: None, ..e.scenario.clone() },
                })
                .collect(),
        }
    }
}

/// A suite folder of `pursuit reproduce`: the files it writes at the top (each experiment's folder has its own
/// marker).
pub const SUITE: Kind = Kind::in_place(
    "suite",
    &[
        "suite.json",
        "timings.json",
        "report.md",
        "report.html",
        "calibration.png",
        "calibration.svg",
        "fig14/",
        "three-d/",
    ],
);

/// An experiment's folder in a suite: the files `reproduce` writes there itself (the steps'
/// outputs are folders with markers of their own).
pub const EXPERIMENT: Kind = Kind::in_place("suite experiment", &["examples/"]);

/// A folder of the suite's own figures (an experiment's example games, Fig. 14).
pub const SUITE_FIGURES: Kind = Kind::whole("suite figures");

/// The ordered states above which the quick preset leaves a league experiment out (unless
/// `--only` names it): the league recomputes both best responses over every state, minutes
/// each above this (R7's 10^8 states: about 4 minutes on 2 cores, where R1's 10^6 take 3 s),
/// so its quick run alone would take longer than the rest of the quick suite.
pub(crate) const QUICK_LEAGUE_STATES: f64 = 3e7;

/// The suite's experiments in natural order, and the names of those the quick preset leaves
/// out ([`QUICK_LEAGUE_STATES`]).
fn experiments(args: &Args) -> anyhow::Result<(Vec<Experiment>, Vec<String>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(&args.configs)
        .with_context(|| format!("--configs {}: cannot list the folder", args.configs.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            name.ends_with(".toml") && !name.starts_with('.')
        })
        .collect();
    // Natural order: e5-grid-8 before e5-grid-15.
    let key = |p: &PathBuf| -> Vec<(String, u64)> {
        let name = p.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let mut parts = Vec::new();
        let (mut text, mut digits) = (String::new(), String::new());
        for c in name.chars() {
            if c.is_ascii_digit() {
                digits.push(c);
            } else {
                if !digits.is_empty() {
                    parts.push((std::mem::take(&mut text), digits.parse().unwrap_or(u64::MAX)));
                    digits.clear();
                }
                text.push(c);
            }
        }
        parts.push((text, digits.parse().unwrap_or(0)));
        parts
    };
    files.sort_by_key(key);
    let mut out = Vec::new();
    let mut not_in_suite = Vec::new();
    let mut left_out = Vec::new();
    for file in files {
        let (scenario, game) = Scenario::load(&file, &args.set, REPRODUCE_USES)?;
        let name = file.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if !scenario.suite {
            not_in_suite.push(name);
            continue;
        }
        if !args.only.is_empty() && !args.only.contains(&name) {
            continue;
        }
        if args.quick
            && args.only.is_empty()
            && scenario.train.league.enabled
            && ordered_states(&game) > QUICK_LEAGUE_STATES
        {
            left_out.push(name);
            continue;
        }
        out.push(Experiment { dir: args.out.join(&name), name, file, scenario, game });
    }
    for want in &args.only {
        if not_in_suite.contains(want) {
            bail!(
                "--only {want}: {} says suite = false (a game for tests, not an experiment of the suite)",
                args.configs.join(format!("{want}.toml")).display()
            );
        }
        if !out.iter().any(|e| &e.name == want) {
            bail!("--only {want}: no configs file {want}.toml in {}", args.configs.display());
        }
    }
    if out.is_empty() {
        bail!("--configs {}: no experiment files (*.toml without suite = false)", args.configs.display());
    }
    Ok((out, left_out))
}

/// The `--set` arguments of `sets` that a step using `uses` takes (each step is given the
/// overrides of the tables it uses; the others would be refused by it).
fn sets_for(sets: &[String], uses: Uses) -> Vec<String> {
    sets.iter().filter(|a| uses.takes(a)).flat_map(|a| ["--set".to_owned(), a.clone()]).collect()
}

/// `pursuit analyze` of the games in `dir` with `e`'s analysis settings and the suite's.
fn analyze(e: &Experiment, dir: &Path, args: &Args) -> Vec<String> {
    ["analyze".to_owned(), s(dir), "--config".into(), s(&e.file)]
        .into_iter()
        .chain(sets_for(&args.set, crate::commands::analyze::USES))
        .collect()
}

/// `pursuit exploit` of both sides of the run `run` from `e`'s test starts, into `e`'s folder
/// `out`.
fn exploit_line(run: &Path, e: &Experiment, out: &str) -> Vec<String> {
    let learned = format!("learned:{}", s(run));
    vec![
        "exploit".to_owned(),
        "--pursuers".into(),
        learned.clone(),
        "--evader".into(),
        learned,
        "--starts".into(),
        s(&e.test()),
        "--out".into(),
        s(&e.dir.join(out)),
    ]
}

fn plan(exps: &[Experiment], args: &Args, episodes: Option<u64>, games: usize) -> Vec<Step> {
    let mut steps = Vec::new();
    for e in exps {
        let run = e.run();
        let mut train = vec!["train".to_owned(), "--config".into(), s(&e.file), "--out".into(), s(&run)];
        if let Some(n) = episodes {
            train.extend(["--episodes".into(), n.to_string()]);
            // A league's learned oracle trains on the budget of the measurement (30% of the
            // training's episodes), where that is below its own: the quick preset's league
            // on an open boundary then takes what its measurement takes. Before the user's
            // settings, which win.
            let league = &e.scenario.train.league;
            if league.enabled && league.uses_learned_oracle(&e.game) {
                let budget = br_episodes(n).min(league.learned_br.episodes);
                train.extend(["--set".into(), format!("train.league.learned_br.episodes={budget}")]);
            }
        }
        train.extend(sets_for(&args.set, crate::commands::train::USES));
        let n = episodes.unwrap_or(e.scenario.train.episodes) as f64;
        let length = f64::from(e.game.config().max_steps) / 50.0;
        steps.push(Step {
            experiment: e.name.clone(),
            name: StepName::Train,
            action: Action::Command(train),
            done: run.join("summary.json"),
            cost: n / 700.0 * length,
        });
        let eval = |out: &Path, evader: Option<&str>| {
            let mut a = vec!["eval".to_owned(), "--run".into(), s(&run), "--games".into(), games.to_string()];
            a.extend(["--seed".into(), TEST_SEED.to_string(), "--out".into(), s(out)]);
            if let Some(ev) = evader {
                a.extend(["--evader".into(), ev.into()]);
            }
            a
        };
        let g = games as f64;
        steps.push(Step {
            experiment: e.name.clone(),
            name: StepName::Test,
            action: Action::Command(eval(&e.test(), None)),
            done: e.test(),
            cost: g / 500.0,
        });
        let greedy = e.dir.join("test-greedy");
        steps.push(Step {
            experiment: e.name.clone(),
            name: StepName::Greedy,
            action: Action::Command(eval(&greedy, Some("greedy"))),
            done: greedy,
            cost: g / 500.0,
        });
        steps.push(Step {
            experiment: e.name.clone(),
            name: StepName::Analysis,
            action: Action::Command(analyze(e, &e.test(), args)),
            done: e.test().join("analysis"),
            cost: g / 150.0,
        });
        if e.bounded() {
            let mut solve = vec!["solve".to_owned(), "--config".into(), s(&e.file), "--summary-only".into()];
            solve.extend(sets_for(&args.set, Uses::game("solve")));
            solve.extend(["--out".into(), s(&e.dir.join("solve"))]);
            let cells = f64::from(e.game.config().width * e.game.config().height * e.game.config().depth);
            steps.push(Step {
                experiment: e.name.clone(),
                name: StepName::Solve,
                action: Action::Command(solve),
                done: e.dir.join("solve"),
                cost: (cells / 100.0).powi(3) * 0.1,
            });
        }
        if e.exploit_blocked().is_none() {
            let exploit = exploit_line(&run, e, "exploit");
            steps.push(Step {
                experiment: e.name.clone(),
                name: StepName::Exploit,
                action: Action::Command(exploit),
                done: e.dir.join("exploit"),
                cost: 4.0,
            });
            // The capacity check of the robust experiments: actors of the same size imitating
            // the exact optimal players, measured the same way.
            if let Some((epochs, boost)) =
                capacity_passes(&e.game, args.quick).filter(|_| e.scenario.train.league.enabled)
            {
                let imitate = e.dir.join("imitate");
                let mut line = vec!["imitate".to_owned(), "--config".into(), s(&e.file)];
                line.extend(sets_for(&args.set, Uses::game("imitate")));
                line.extend([
                    "--epochs".into(),
                    epochs.to_string(),
                    "--boost".into(),
                    boost.to_string(),
                    "--hidden".into(),
                    e.scenario.train.hidden.to_string(),
                    "--out".into(),
                    s(&imitate),
                ]);
                steps.push(Step {
                    experiment: e.name.clone(),
                    name: StepName::Capacity,
                    action: Action::Command(line),
                    done: imitate.clone(),
                    cost: epochs as f64 * 20.0,
                });
                steps.push(Step {
                    experiment: e.name.clone(),
                    name: StepName::CapacityExploit,
                    action: Action::Command(exploit_line(&imitate, e, "exploit-imitate")),
                    done: e.dir.join("exploit-imitate"),
                    cost: 4.0,
                });
            }
        }
        // Both sides against learned best responses: the only measurement where the exact one
        // is blocked, a calibration of the learner where it is not.
        let mut learned = exploit_line(&run, e, "exploit-learned");
        learned.extend([
            "--learned-br".into(),
            "--no-exact".into(),
            "--br-dir".into(),
            s(&e.dir.join("learned-br")),
            "--br-episodes".into(),
            learned_exploit_episodes(episodes.unwrap_or(e.scenario.train.episodes), &e.game).to_string(),
        ]);
        if args.quick {
            // The quick preset's players look 3 rounds ahead (the pursuers 2, every joint move),
            // the paper's scale the learner's defaults (16 and 10): the pursuers' 10 rounds
            // value up to 50,000 states a move wherever a capture is in their reach.
            learned.extend(QUICK_LOOKAHEAD.iter().flat_map(|s| ["--br-set".to_owned(), (*s).to_owned()]));
        } else {
            learned.extend(learned_exploit_search(&e.game));
        }
        steps.push(Step {
            experiment: e.name.clone(),
            name: StepName::LearnedExploit,
            action: Action::Command(learned),
            done: e.dir.join("exploit-learned"),
            cost: learned_exploit_episodes(episodes.unwrap_or(e.scenario.train.episodes), &e.game) as f64
                / 250.0,
        });
        // Optimal play, once per game: the experiments of the same rules (E1 and its reward
        // and robust variants) share the first one's games.
        if e.bounded() && optimal_play_of(exps, e).is_some_and(|o| std::ptr::eq(o, e)) {
            for pairing in Pairing::ALL {
                let out = e.dir.join(pairing.dir());
                let mut line = vec!["simulate".to_owned(), "--config".into(), s(&e.file)];
                line.extend(sets_for(&args.set, Uses::game("simulate")));
                line.extend([
                    "--pursuers".into(),
                    "optimal:random-ties".into(),
                    "--evader".into(),
                    pairing.evader().into(),
                    "--games".into(),
                    games.to_string(),
                    "--seed".into(),
                    TEST_SEED.to_string(),
                    "--no-parquet".into(),
                    "--out".into(),
                    s(&out),
                ]);
                steps.push(Step {
                    experiment: e.name.clone(),
                    name: StepName::OptimalGames(pairing),
                    action: Action::Command(line),
                    done: out.clone(),
                    cost: g / 500.0,
                });
                steps.push(Step {
                    experiment: e.name.clone(),
                    name: StepName::OptimalAnalysis(pairing),
                    action: Action::Command(analyze(e, &out, args)),
                    done: out.join("analysis"),
                    cost: g / 150.0,
                });
            }
        }
        steps.push(Step {
            experiment: e.name.clone(),
            name: StepName::Examples,
            action: Action::Examples,
            done: figures::done(&e.dir.join("examples")),
            cost: 0.5,
        });
    }
    if let Some((i, j)) = reward_pair(exps) {
        steps.push(Step {
            experiment: FIG14.into(),
            name: StepName::Fig14,
            action: Action::Fig14(i, j),
            done: figures::done(&args.out.join("fig14")),
            cost: 0.5,
        });
    }
    if exps.iter().any(|e| e.game.dims() == 3) {
        steps.push(Step {
            experiment: THREE_D.into(),
            name: StepName::ThreeD,
            action: Action::ThreeD,
            done: figures::done(&args.out.join(THREE_D)),
            cost: 0.5,
        });
    }
    steps
}

/// The ordered states of a game above which the quick preset leaves the capacity check out:
/// one pass over them costs more than the quick preset's three over the paper's board.
pub(crate) const QUICK_CAPACITY_STATES: f64 = 3e6;

/// The ordered states above which the paper's scale leaves it out too: one pass over R7's
/// 10^8 (three pursuers on the paper's board) would take about ten times R6's 290 s-pass over
/// its cube's 10^7, several times R7's own training, for a check that visits each state once.
pub(crate) const PAPER_CAPACITY_STATES: f64 = 3e7;

/// The ordered states of `game` (every agent on a free cell).
pub(crate) fn ordered_states(game: &Game) -> f64 {
    (game.free_cells().len() as f64).powi(game.n_agents() as i32)
}

/// The passes (epochs) and the boost of the capacity check of `game`: the preset's (3 and 10
/// quick, 40 and 40 at the paper's scale) on a game of at most the paper's board's 10^6 ordered
/// states, and on a larger game as many passes over its states as visit that many states in
/// all, at least one (the R6 cube's 10^7 states: 4 passes at the paper's scale), so that a
/// check costs about what R1's does. The quick preset leaves it out above
/// [`QUICK_CAPACITY_STATES`] (one pass over R6's cube took 290 s on 2 cores, beside R6's
/// quick training of 220 s), and both presets above [`PAPER_CAPACITY_STATES`]; the report
/// says so.
fn capacity_passes(game: &Game, quick: bool) -> Option<(usize, usize)> {
    let (epochs, boost) = if quick { (3, 10) } else { (40, 40) };
    let states = ordered_states(game);
    if states > capacity_limit(quick) {
        return None;
    }
    let passes = (epochs as f64 * 1e6 / states).round() as usize;
    Some((passes.clamp(1, epochs), boost))
}

/// The ordered states above which a preset leaves the capacity check out.
pub(crate) fn capacity_limit(quick: bool) -> f64 {
    if quick { QUICK_CAPACITY_STATES } else { PAPER_CAPACITY_STATES }
}

/// The 2-D experiment a 3-D experiment `exps[i]` is compared with in the report's "Three
/// dimensions" section: the first of the suite trained the same way (league or not, the
/// league's teacher or not) on a 2-D game with the same pursuers, speeds, boundary, capture
/// radius and reward, with obstacles if and only if the 3-D game has some (E6's is E1, R6's is
/// R1, the cube with a box's is E3). The grid's size and `max_steps` may differ: a cube of 6^3
/// cells is compared with the paper's 10 x 10 square, whose largest V+ is the same.
pub(crate) fn plane_counterpart(exps: &[Experiment], i: usize) -> Option<usize> {
    let (cube, c) = (&exps[i], exps[i].game.config());
    let trained = |e: &Experiment| (e.scenario.train.league.enabled, e.scenario.train.league.teacher > 0.0);
    exps.iter().position(|e| {
        let p = e.game.config();
        e.game.dims() == 2
            && trained(e) == trained(cube)
            && (p.n_pursuers, p.pursuer_speed, p.evader_speed)
                == (c.n_pursuers, c.pursuer_speed, c.evader_speed)
            && (p.boundary, p.capture_radius, p.reward_mode) == (c.boundary, c.capture_radius, c.reward_mode)
            && p.obstacles.is_empty() == c.obstacles.is_empty()
    })
}

/// The experiment whose optimal games stand for `e`'s: the first of the same rules, the reward
/// aside (optimal play does not depend on the reward the learners were trained with).
pub(crate) fn optimal_play_of<'a>(exps: &'a [Experiment], e: &Experiment) -> Option<&'a Experiment> {
    let rules = |c: &pursuit_env::GameConfig| {
        let mut c = c.clone();
        let plain = pursuit_env::GameConfig::default();
        (c.reward_mode, c.rho, c.d_l) = (plain.reward_mode, plain.rho, plain.d_l);
        c
    };
    let want = rules(e.game.config());
    exps.iter().find(|x| x.bounded() && rules(x.game.config()) == want)
}

/// The first experiments `(shared, individual)` whose games are the same but for the reward
/// mode, so their test games start from identical positions (Fig. 14).
pub(crate) fn reward_pair(exps: &[Experiment]) -> Option<(usize, usize)> {
    use pursuit_env::RewardMode;
    exps.iter().enumerate().filter(|(_, e)| e.game.config().reward_mode == RewardMode::Shared).find_map(
        |(i, a)| {
            let j = exps.iter().position(|b| {
                let mut c = b.game.config().clone();
                c.reward_mode = RewardMode::Shared;
                b.game.config().reward_mode == RewardMode::Individual && &c == a.game.config()
            })?;
            Some((i, j))
        },
    )
}

/// Runs `pursuit reproduce`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (episodes, games) = match args.quick {
        true => (Some(args.episodes.unwrap_or(5_000)), args.games.unwrap_or(500)),
        false => (args.episodes, args.games.unwrap_or(1000)),
    };
    // Every setting is checked before anything is written.
    if episodes == Some(0) {
        bail!("--episodes 0: give at least 1 training episode per experiment");
    }
    super::check_games(games)?;
    let (exps, left_out) = experiments(&args)?;
    let settings = Suite::of(&args, episodes, games, &exps);
    let claim = OutputDir::open(&args.out, &SUITE, "reproduce", true, |d| {
        d.join("suite.json").is_file() // a suite folder of an older version
    })
    .map_err(super::out_error)?;
    let suite = args.out.join("suite.json");
    match pursuit_io::files::read_text(&suite, pursuit_io::files::CONFIG_LIMIT) {
        Ok(text) => {
            let before: Suite = serde_json::from_str(&text).map_err(|e| {
                anyhow::anyhow!(
                    "--out {}: its suite.json was written by another version of pursuit or damaged ({}); choose another folder",
                    args.out.display(),
                    pursuit_io::files::short(&e.to_string())
                )
            })?;
            if let Some((field, a, b)) = pursuit_env::load::first_difference(&before, &settings, "") {
                bail!(
                    "--out {} was started with other settings ({field} is {a} there and {b} now); continue it with those, or choose another folder",
                    args.out.display()
                );
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            write_file(&suite, serde_json::to_string_pretty(&settings)? + "\n")?;
        }
        Err(e) => return Err(anyhow::Error::new(e).context(format!("reading {}", suite.display()))),
    }
    for e in &exps {
        std::fs::create_dir_all(&e.dir).with_context(|| format!("creating {}", e.dir.display()))?;
        if pursuit_io::output::Marker::read(&e.dir).is_none() {
            pursuit_io::output::Marker::new(
                &EXPERIMENT,
                "reproduce",
                EXPERIMENT.files.iter().map(|f| (*f).to_owned()).collect(),
            )
            .write(&e.dir)
            .with_context(|| format!("writing into {}", e.dir.display()))?;
        }
    }
    let timings_path = args.out.join("timings.json");
    // The time of every step run so far (a first start has none); a damaged file is an error
    // naming it, like every other output the suite reads back.
    let mut timings: BTreeMap<String, f64> =
        if timings_path.is_file() { pursuit_io::files::read_json(&timings_path)? } else { BTreeMap::new() };
    let steps = plan(&exps, &args, episodes, games);
    let total: f64 = steps.iter().map(|st| st.cost).sum();
    let bar = progress::bar((total * 10.0).ceil() as u64, "reproduce", "(est. 0.1 s)");
    if !left_out.is_empty() {
        bar.println(format!(
            "the quick preset leaves out {} (league experiments on more than {:.0} M ordered states; `--only` runs them)",
            left_out.join(", "),
            QUICK_LEAGUE_STATES / 1e6
        ));
    }
    let t0 = Instant::now();
    let mut position = 0.0;
    for (k, step) in steps.iter().enumerate() {
        let label = format!("[{}/{}] {}: {}", k + 1, steps.len(), step.experiment, step.name);
        bar.set_message(label.clone());
        if step.name == StepName::Train {
            // A killed start may have left the run beside its place (complete, but not yet
            // renamed): put it there before deciding whether the step is done, to resume or to
            // start over.
            let run = args.out.join(&step.experiment).join("run");
            pursuit_io::output::settle(&run).map_err(crate::commands::out_error)?;
        }
        if step.done.exists() {
            position += step.cost;
            bar.set_position((position * 10.0) as u64);
            bar.reset_eta();
            continue;
        }
        let started = Instant::now();
        match &step.action {
            Action::Command(args_) => {
                let mut line = args_.clone();
                if step.name == StepName::Train {
                    let run = args.out.join(&step.experiment).join("run");
                    if pursuit_marl::run::checkpoint_path(&run).exists() {
                        line.push("--resume".into());
                    } else if run.exists() {
                        // Killed before its first checkpoint (it has no checkpoint to resume
                        // from): the folder is this suite's own, and is replaced.
                        line.push("--overwrite".into());
                    }
                }
                bar.println(format!("{label}: pursuit {}", line.join(" ")));
                let cli = <crate::Cli as clap::Parser>::try_parse_from(
                    std::iter::once("pursuit".to_owned()).chain(line),
                )
                .with_context(|| format!("{label}: building the command line"))?;
                // Every command prints its line once its work is written: a closed standard
                // output (`pursuit reproduce ... | head -1`) ends that line, not the suite.
                match crate::run(cli) {
                    Err(e) if crate::is_closed_pipe(&e) => {}
                    r => r.with_context(|| label.clone())?,
                }
            }
            Action::Examples => {
                let e = exps
                    .iter()
                    .find(|e| e.name == step.experiment)
                    .expect("a step of the suite's experiment");
                let r = results::Results::read(e, &steps).with_context(|| label.clone())?;
                figures::draw_examples(&e.name, &e.dir, &r).with_context(|| label.clone())?;
            }
            &Action::Fig14(i, j) => {
                let read = |e: &Experiment| results::Results::read(e, &steps).with_context(|| label.clone());
                figures::draw_fig14(&args.out, &read(&exps[i])?, &read(&exps[j])?)
                    .with_context(|| label.clone())?;
            }
            Action::ThreeD => {
                let results = exps
                    .iter()
                    .map(|e| results::Results::read(e, &steps))
                    .collect::<anyhow::Result<Vec<_>>>()
                    .with_context(|| label.clone())?;
                figures::draw_three_d(&args.out, &exps, &results).with_context(|| label.clone())?;
            }
        }
        timings.insert(format!("{}/{}", step.experiment, step.name), started.elapsed().as_secs_f64());
        write_file(&timings_path, serde_json::to_string_pretty(&timings)? + "\n")?;
        position += step.cost;
        bar.set_position((position * 10.0) as u64);
    }
    bar.set_message("report");
    let results =
        exps.iter().map(|e| results::Results::read(e, &steps)).collect::<anyhow::Result<Vec<_>>>()?;
    let report = sections::write(&args.out, &exps, &results, &steps, &timings, &settings, &left_out)?;
    drop(claim);
    bar.finish_and_clear();
    crate::say(format!(
        "reproduced {} experiment{} in {:.1} s -> {} and {}",
        exps.len(),
        if exps.len() == 1 { "" } else { "s" },
        t0.elapsed().as_secs_f64(),
        report.0.display(),
        report.1.display()
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Action, Args, StepName, capacity_passes, experiments, learned_exploit_episodes, plan};
    use pursuit_env::GameConfig;
    use std::path::Path;

    /// The suite of the experiment files in `dir`, with the quick preset or not, and `only` those.
    fn args_in(dir: &Path, quick: bool, only: &[&str]) -> Args {
        Args {
            out: dir.join("out"),
            quick,
            configs: dir.to_path_buf(),
            only: only.iter().map(|s| (*s).to_owned()).collect(),
            episodes: None,
            games: None,
            set: Vec::new(),
        }
    }

    #[test]
    fn the_quick_preset_leaves_out_league_experiments_on_large_games_unless_only_names_them() {
        let dir = std::env::temp_dir().join(format!("pursuit-left-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let league = "[train.league]\nenabled = true\n";
        std::fs::write(dir.join("a.toml"), format!("name = \"a\"\n[game]\nn_pursuers = 3\n{league}"))
            .unwrap();
        std::fs::write(dir.join("b.toml"), "name = \"b\"\n[game]\nn_pursuers = 3\n").unwrap();
        std::fs::write(dir.join("c.toml"), format!("name = \"c\"\n{league}")).unwrap();
        let args = |quick: bool, only: &[&str]| args_in(&dir, quick, only);
        let names = |a: &Args| {
            let (exps, left_out) = experiments(a).unwrap();
            (exps.into_iter().map(|e| e.name).collect::<Vec<_>>(), left_out)
        };
        // Three pursuers with a league: 10^8 states; without a league, or with two pursuers
        // (10^6), it stays.
        assert_eq!(names(&args(true, &[])), (vec!["b".to_owned(), "c".into()], vec!["a".to_owned()]));
        assert_eq!(names(&args(false, &[])), (vec!["a".to_owned(), "b".into(), "c".into()], vec![]));
        assert_eq!(names(&args(true, &["a"])), (vec!["a".to_owned()], vec![]));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// With a preset's budget, a league on an open boundary trains its learned oracle on the
    /// measurement's budget; at the paper's scale, and on a bounded game, the file's own.
    #[test]
    fn a_preset_budget_scales_the_learned_oracle_of_an_open_boundary_league() {
        let dir = std::env::temp_dir().join(format!("pursuit-oracle-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let league =
            "[train.league]\nenabled = true\nevaders = { optimal = 0.0 }\npursuers = { optimal = 0.0 }\n";
        std::fs::write(
            dir.join("open.toml"),
            format!("name = \"open\"\n[game]\nboundary = \"free\"\n{league}"),
        )
        .unwrap();
        std::fs::write(dir.join("walls.toml"), format!("name = \"walls\"\n{league}")).unwrap();
        let args = args_in(&dir, true, &[]);
        let (exps, _) = experiments(&args).unwrap();
        let oracle = |episodes: Option<u64>| -> Vec<(String, Option<String>)> {
            plan(&exps, &args, episodes, 10)
                .into_iter()
                .filter(|s| s.name == StepName::Train)
                .map(|s| {
                    let Action::Command(line) = s.action else { panic!("training is a command") };
                    let set =
                        line.iter().find(|a| a.starts_with("train.league.learned_br.episodes=")).cloned();
                    (s.experiment, set)
                })
                .collect()
        };
        assert_eq!(
            oracle(Some(5_000)),
            vec![
                ("open".to_owned(), Some("train.league.learned_br.episodes=1500".to_owned())),
                ("walls".into(), None)
            ]
        );
        assert_eq!(oracle(None), vec![("open".to_owned(), None), ("walls".into(), None)]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_quick_preset_plays_its_learned_best_responses_with_a_short_lookahead() {
        let dir = std::env::temp_dir().join(format!("pursuit-quick-lookahead-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.toml"), "name = \"a\"\n").unwrap();
        std::fs::write(dir.join("b.toml"), "name = \"b\"\n[game]\nwidth = 20\nheight = 20\n").unwrap();
        let line = |quick: bool, name: &str| -> Vec<String> {
            let args = args_in(&dir, quick, &[]);
            let (exps, _) = experiments(&args).unwrap();
            let step = plan(&exps, &args, None, 10)
                .into_iter()
                .find(|s| s.name == StepName::LearnedExploit && s.experiment == name)
                .unwrap();
            let Action::Command(line) = step.action else { panic!("the learned step is a command") };
            line
        };
        let (quick, paper) = (line(true, "a"), line(false, "a"));
        assert!(quick.windows(2).any(|w| w == ["--br-set", "lookahead_pursuers=2"]), "{quick:?}");
        assert!(
            !paper.iter().any(|a| a.starts_with("lookahead") || a.starts_with("beam")),
            "the paper's scale plays the default on E1's board: {paper:?}"
        );
        // A board of four times E1's cells searches deeper and wider at the paper's scale.
        let large = line(false, "b");
        for set in ["lookahead_pursuers=14", "beam_pursuers=2016"] {
            assert!(large.windows(2).any(|w| w == ["--br-set", set]), "{set}: {large:?}");
        }
        let quick_large = line(true, "b");
        assert!(!quick_large.iter().any(|a| a.starts_with("beam")), "{quick_large:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_learned_best_response_trains_longer_on_a_larger_board_and_with_more_pursuers() {
        let game = |width, height, depth| {
            GameConfig { width, height, depth, ..GameConfig::default() }.validate().unwrap()
        };
        assert_eq!(learned_exploit_episodes(100_000, &game(10, 10, 1)), 30_000);
        assert_eq!(learned_exploit_episodes(100_000, &game(15, 15, 1)), 67_500);
        assert_eq!(learned_exploit_episodes(100_000, &game(20, 20, 1)), 120_000);
        assert_eq!(learned_exploit_episodes(100_000, &game(6, 6, 6)), 64_800);
        assert_eq!(learned_exploit_episodes(100_000, &game(8, 8, 1)), 30_000, "never fewer than E1's");
        let three = GameConfig { n_pursuers: 3, ..GameConfig::default() }.validate().unwrap();
        assert_eq!(learned_exploit_episodes(100_000, &three), 60_000, "three pursuers' 125 joint moves");
        assert_eq!(
            learned_exploit_episodes(5_000, &game(15, 15, 1)),
            3_375,
            "the quick preset's 1,500, scaled"
        );
    }

    #[test]
    fn the_capacity_check_visits_about_as_many_states_on_a_larger_game_as_on_the_papers_board() {
        let paper = GameConfig::default().validate().unwrap();
        assert_eq!(
            (capacity_passes(&paper, false), capacity_passes(&paper, true)),
            (Some((40, 40)), Some((3, 10)))
        );
        let cube = GameConfig { width: 6, height: 6, depth: 6, ..GameConfig::default() }.validate().unwrap();
        assert_eq!((capacity_passes(&cube, false), capacity_passes(&cube, true)), (Some((4, 40)), None));
        let small = GameConfig { width: 5, height: 4, ..GameConfig::default() }.validate().unwrap();
        assert_eq!(capacity_passes(&small, false), Some((40, 40)), "never more than the preset's");
        let three = GameConfig { n_pursuers: 3, ..GameConfig::default() }.validate().unwrap();
        assert_eq!((capacity_passes(&three, false), capacity_passes(&three, true)), (None, None));
    }
}
