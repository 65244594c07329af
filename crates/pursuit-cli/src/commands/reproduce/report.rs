//! The reproduction report: what `pursuit reproduce` reads back from the experiment folders,
//! laid out as a [`Doc`] (headline table, Fig. 14, the replay, one section per experiment).

use super::{Experiment, Step, Suite, TEST_SEED};
use crate::report::{Block, Doc};
use anyhow::Context;
use pursuit::scenario::{Paper, PaperExperiment};
use pursuit_env::files::write_file;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A JSON file of a step's output, or `Null` when it is missing.
fn json_at(path: &Path) -> Value {
    std::fs::read_to_string(path).ok().and_then(|t| serde_json::from_str(&t).ok()).unwrap_or(Value::Null)
}

fn pct(v: &Value) -> String {
    v.as_f64().map_or("-".into(), |x| format!("{:.1}%", 100.0 * x))
}

fn num(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// Rows of a CSV file as maps from column to value (empty when the file is missing).
fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let Ok(mut reader) = csv::Reader::from_path(path) else { return Vec::new() };
    let head: Vec<String> =
        reader.headers().map(|h| h.iter().map(str::to_owned).collect()).unwrap_or_default();
    reader
        .records()
        .filter_map(Result::ok)
        .map(|r| head.iter().cloned().zip(r.iter().map(str::to_owned)).collect())
        .collect()
}

/// `boundary / corner / interior` captures of a game folder's `summary.json`.
fn locations(summary: &Value) -> String {
    let l = &summary["capture_locations"];
    format!("{} / {} / {}", l["boundary"], l["corner"], l["interior"])
}

/// What the report reads of one experiment.
struct Results {
    /// The test games with their rules, read (and verified) once for every part of the report
    /// that draws or replays them; `None` when the folder is missing or unreadable.
    games: Option<(pursuit_env::RecordSet, pursuit_env::Game)>,
    /// Over the captured test games: mean V+ of their starts, mean and worst capture time / V+.
    versus_optimum: Option<(f64, f64, f64)>,
    train: Value,
    test: Value,
    greedy: Value,
    analysis: Value,
    solve: Value,
    /// The learned pursuers against their best-response evader.
    exploit: Value,
    /// The learned evader against its best-response pursuers and the optimal pursuers.
    exploit_evader: Value,
    /// The capacity check's actors, both sides (robust experiments).
    imitated: Value,
}

impl Results {
    fn of(e: &Experiment) -> Self {
        let file = json_at(&e.dir.join("exploit/exploit.json"));
        let mut exploit = file["pursuers"].clone();
        let mut exploit_evader = file["evader"].clone();
        // The test games' capture times against V+ from the same starts (the exploit run
        // replays the test starts, in order).
        let v_upper: Vec<Option<f64>> = exploit["starts"]
            .as_array()
            .map(|a| a.iter().map(|s| s["v_upper"].as_f64()).collect())
            .unwrap_or_default();
        let games = pursuit_env::records::read_folder(&e.test())
            .ok()
            .and_then(|set| set.game.clone().validate().ok().map(|game| (set, game)));
        let ratios: Vec<(f64, f64)> = games
            .iter()
            .flat_map(|(set, _)| &set.games)
            .zip(&v_upper)
            .filter(|(g, _)| g.outcome.captured)
            .filter_map(|(g, v)| v.filter(|&v| v > 0.0).map(|v| (v, f64::from(g.outcome.steps) / v)))
            .collect();
        let n = ratios.len().max(1) as f64;
        let versus_optimum = (!ratios.is_empty()).then(|| {
            let worst = ratios.iter().map(|r| r.1).fold(0.0, f64::max);
            (ratios.iter().map(|r| r.0).sum::<f64>() / n, ratios.iter().map(|r| r.1).sum::<f64>() / n, worst)
        });
        for section in [&mut exploit, &mut exploit_evader] {
            if let Some(o) = section.as_object_mut() {
                o.remove("starts");
            }
        }
        Self {
            games,
            versus_optimum,
            train: json_at(&e.run().join("summary.json")),
            test: json_at(&e.test().join("summary.json")),
            greedy: json_at(&e.dir.join("test-greedy/summary.json")),
            analysis: json_at(&e.test().join("analysis/analysis.json")),
            solve: json_at(&e.dir.join("solve/summary.json")),
            exploit,
            exploit_evader,
            imitated: json_at(&e.dir.join("exploit-imitate/exploit.json")),
        }
    }

    fn lazy_share(&self) -> String {
        match (self.analysis["lazy_games"].as_f64(), self.analysis["games"].as_f64()) {
            (Some(l), Some(g)) if g > 0.0 => format!("{:.1}% of games ({l} of {g})", 100.0 * l / g),
            _ => "-".into(),
        }
    }

    fn optimum(&self, e: &Experiment) -> String {
        if !e.bounded() {
            return format!(
                "no exact solver for a {} boundary (bounded grids only)",
                e.game.config().boundary
            );
        }
        let mut out = format!(
            "capture guaranteed from {} of random starts (mean V+ {})",
            pct(&self.solve["guaranteed_share"]),
            num(&self.solve["mean_v_upper_random_starts"], 2)
        );
        match e.exploit_blocked() {
            Some(why) => out.push_str(&format!("; no best response ({why})")),
            None => {
                out.push_str(&format!("; vs best-response evader {}", pct(&self.exploit["success_rate"])))
            }
        }
        out
    }
}

/// What a mean and a worst ratio of capture time to V+ say, in words (V+ bounds the capture
/// time of optimal pursuers against any evader, so a ratio below 1 comes from an evader that is
/// not optimal, one above 1 from pursuers that are not).
fn versus_optimum_reading(mean: f64, worst: f64) -> String {
    let mut parts = Vec::new();
    if mean < 1.0 {
        parts.push("a mean below 1: the co-trained evader is caught sooner than an optimal evader would be");
    }
    if worst > 1.0 {
        parts.push("a worst above 1: from some starts the pursuers take longer than the optimum guarantees");
    }
    if parts.is_empty() { String::new() } else { format!(" ({})", parts.join("; ")) }
}

fn figure(path: PathBuf, caption: &str, blocks: &mut Vec<Block>) {
    if path.is_file() {
        blocks.push(Block::Figure(path, caption.to_owned()));
    }
}

/// Writes `out/report.md` and `out/report.html`: headline table, Fig. 14, the replay and the
/// per-experiment sections; returns their paths.
pub(crate) fn write(
    out: &Path,
    exps: &[Experiment],
    steps: &[Step],
    timings: &BTreeMap<String, f64>,
    settings: &Suite,
) -> anyhow::Result<(PathBuf, PathBuf)> {
    let results: Vec<Results> = exps.iter().map(Results::of).collect();
    let mut b: Vec<Block> = Vec::new();
    b.push(Block::Para(format!(
        "Every experiment of the paper (SPEC section 8) trained, tested, analysed and measured against the exact solver by `pursuit reproduce` ({} preset: {} training episodes per experiment, {} test games, test seed {TEST_SEED}). The paper is Xu and Dang, Scientific Reports 2025. Settings for every experiment: `{}`.",
        settings.preset,
        settings.episodes.map_or("each file's train.episodes".into(), |e| e.to_string()),
        settings.games,
        if settings.set.is_empty() { "none beyond the files".to_owned() } else { settings.set.join(" ") }
    )));

    // Headline table: a row for each value the experiment files' [paper] tables give.
    b.push(Block::Heading(2, "Headline: the paper and ours".into(), "headline".into()));
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (e, r) in exps.iter().zip(&results) {
        let Some(paper) = &e.scenario.paper else { continue };
        headline_rows(e, r, paper, &mut rows);
    }
    b.push(Block::Table(
        vec![
            "quantity".into(),
            "paper".into(),
            "ours".into(),
            "exact optimum and exploitability (ours)".into(),
        ],
        rows,
    ));
    b.push(Block::Para("Success is over the test games against the evader trained with the pursuers; the exploitability column plays the same starts against the exact best-response evader of the (deterministic) learned pursuers, and the optimum is the solver's guaranteed capture time V+ (SPEC section 7). The paper gives no interior count: its 224 is the remainder of its 999 captures.".into()));

    robust_section(exps, &results, &mut b);
    strong_play_section(exps, &results, &mut b);

    // Fig. 14: shared against individual reward from identical starts: the first pair of
    // experiments whose games differ in the reward mode alone.
    if let Some((i1, i2)) = reward_pair(exps) {
        compare((&exps[i1], &results[i1]), (&exps[i2], &results[i2]), out, &mut b)?;
    }

    // The replay.
    b.push(Block::Heading(2, "Replay of representative games".into(), "replay-games".into()));
    let data = replay_data(exps, &results);
    let data = serde_json::to_string(&data)?.replace("</", "<\\/");
    b.push(Block::Html(
        format!(
            "<div id=\"replay\"><div><canvas width=\"560\" height=\"560\"></canvas></div><div><p><select aria-label=\"game\"></select></p><p class=\"controls\"><button data-do=\"first\" title=\"first step\">\u{23EE}</button> <button data-do=\"back\" title=\"step back (left arrow)\">\u{25C0}</button> <button data-do=\"play\" title=\"play or pause\">\u{25B6}</button> <button data-do=\"forward\" title=\"step forward (right arrow)\">\u{25B6}\u{25B6}</button> <button data-do=\"last\" title=\"last step\">\u{23ED}</button></p><p><input type=\"range\" min=\"0\" max=\"0\" value=\"0\" aria-label=\"step\"></p><div class=\"info\"></div></div></div>\n<script id=\"replay-data\" type=\"application/json\">{data}</script>"
        ),
        "The interactive replay of representative games is in report.html.".into(),
    ));
    b.push(Block::Para("Representative games of every experiment: for E1 the first game of each strategy, for the others the first captured and the first escaped game. Labels are the single actions of each pursuer and their cooperative action (SPEC section 5).".into()));

    // Per experiment.
    for (e, r) in exps.iter().zip(&results) {
        experiment_section(e, r, steps, timings, &mut b);
    }
    let doc = Doc { title: "pursuit: reproduction of Xu and Dang (2025)".into(), blocks: b };
    let (md, html) = (out.join("report.md"), out.join("report.html"));
    write_file(&md, doc.markdown(out))?;
    let page = doc
        .html(include_str!("../../../assets/report.css"), include_str!("../../../assets/replay.js"))
        .context("building report.html")?;
    write_file(&html, page)?;
    Ok((md, html))
}

/// One row of the exploitability table: pursuers against their best-response evader and the
/// greedy evader, the evader against its best-response pursuers and the optimal pursuers.
fn exploit_row(label: String, file: &Value, greedy: &Value) -> Vec<String> {
    let (p, e) = (&file["pursuers"], &file["evader"]);
    vec![
        label,
        pct(&p["success_rate"]),
        num(&p["ratio_to_v_upper"]["mean"], 2),
        if greedy.is_null() { "-".into() } else { pct(&greedy["success_rate"]) },
        num(&e["ratio_to_v_lower"]["mean"], 2),
        num(&e["ratio_to_v_upper"]["mean"], 2),
    ]
}

/// Robust agents: the exploitability of both sides of every bounded experiment, the league's
/// beside plain self-play, and the capacity check of the league experiments.
fn robust_section(exps: &[Experiment], results: &[Results], b: &mut Vec<Block>) {
    let rows: Vec<Vec<String>> = exps
        .iter()
        .zip(results)
        .filter(|(_, r)| r.exploit.is_object())
        .flat_map(|(e, r)| {
            let how = if e.scenario.train.league.enabled {
                if e.scenario.train.league.teacher > 0.0 { "league, solver as teacher" } else { "league" }
            } else {
                "self-play"
            };
            let file = json!({ "pursuers": r.exploit, "evader": r.exploit_evader });
            let mut out = vec![exploit_row(
                format!("{} ({how}; {})", e.name, describe(e.game.config())),
                &file,
                &r.greedy,
            )];
            if r.imitated.is_object() {
                out.push(exploit_row(
                    format!("{}: capacity check (actors imitating the exact optimum)", e.name),
                    &r.imitated,
                    &Value::Null,
                ));
            }
            out
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    b.push(Block::Heading(2, "Robust agents: the exploitability of both sides".into(), "robust".into()));
    b.push(Block::Para("From the test starts of each bounded experiment, measured exactly: the learned pursuers against their best-response evader (success, and capture time over V+ of the same start: 1 is optimal, more is slower) and against the greedy evader; the learned evader against its best-response pursuers (capture time over V-: 1 is optimal, less is exploited) and against the optimal pursuers (over V+). Plain self-play is the paper's training; the league meets snapshots, scripted and exact players and the exact best responses (SPEC section 9); the capacity check imitates the exact optimal players with actors of the same size, the best such an actor was found to do.".into()));
    b.push(Block::Table(
        vec![
            "experiment (training; game)".into(),
            "pursuers vs best response".into(),
            "their time / V+".into(),
            "pursuers vs greedy".into(),
            "evader vs best response: time / V-".into(),
            "evader vs optimal: time / V+".into(),
        ],
        rows,
    ));
}

/// A row of a comparison table: what it shows, and how it reads that of one experiment.
type Quantity = (&'static str, fn(&Results) -> String);

/// Each robust experiment beside its plain self-play counterpart (the experiment of the same
/// game without a league): which of the paper's findings (capture locations, strategies, lazy
/// pursuers) survive in strong play.
fn strong_play_section(exps: &[Experiment], results: &[Results], b: &mut Vec<Block>) {
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (r, robust) in exps.iter().zip(results).filter(|(e, _)| e.scenario.train.league.enabled) {
        let Some((plain, p)) = exps
            .iter()
            .zip(results)
            .find(|(e, _)| !e.scenario.train.league.enabled && e.game.config() == r.game.config())
        else {
            continue;
        };
        let names = |x: &Results| -> String {
            let names: Vec<&str> = x.analysis["strategies"]
                .as_array()
                .map(|a| a.iter().filter_map(Value::as_str).collect())
                .unwrap_or_default();
            if names.is_empty() { "-".into() } else { names.join("; ") }
        };
        let quantities: [Quantity; 7] = [
            ("success vs the co-trained evader", |x| {
                format!(
                    "{} (mean {} steps)",
                    pct(&x.test["success_rate"]),
                    num(&x.test["mean_capture_steps"], 2)
                )
            }),
            ("success vs the greedy evader", |x| {
                format!(
                    "{} (mean {} steps)",
                    pct(&x.greedy["success_rate"]),
                    num(&x.greedy["mean_capture_steps"], 2)
                )
            }),
            ("success vs the best-response evader", |x| pct(&x.exploit["success_rate"])),
            ("captures of the co-trained evader: boundary / corner / interior", |x| locations(&x.test)),
            ("captures of the greedy evader: boundary / corner / interior", |x| locations(&x.greedy)),
            ("number of strategies K (knee)", |x| format!("{} ({})", x.analysis["k"], x.analysis["knee"])),
            ("lazy pursuers", Results::lazy_share),
        ];
        for (what, f) in quantities {
            rows.push(vec![format!("{} / {}: {what}", plain.name, r.name), f(p), f(robust)]);
        }
        rows.push(vec![format!("{} / {}: strategies", plain.name, r.name), names(p), names(robust)]);
    }
    if rows.is_empty() {
        return;
    }
    b.push(Block::Heading(2, "Strong play against self-play: what survives".into(), "strong-play".into()));
    b.push(Block::Para("Each robust experiment beside the paper's experiment of the same game: the same test starts, the same analysis of the co-trained games (the behaviour analysis of SPEC section 6), with pursuers and evader trained by plain self-play (left) or against the league with the solver as teacher (right).".into()));
    b.push(Block::Table(vec!["quantity".into(), "self-play".into(), "robust".into()], rows));
}

/// The first experiments `(shared, individual)` whose games are the same but for the reward
/// mode, so their test games start from identical positions.
fn reward_pair(exps: &[Experiment]) -> Option<(usize, usize)> {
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

/// What an experiment's game changes from the paper's default game, in words: `the paper's
/// game`, `individual reward`, `free boundary, speed ratio 2`, `grid 8 x 8, 40 steps`.
pub(crate) fn describe(config: &pursuit_env::GameConfig) -> String {
    let d = pursuit_env::GameConfig::default();
    let mut parts = Vec::new();
    if (config.width, config.height) != (d.width, d.height) {
        parts.push(format!("grid {} x {}", config.width, config.height));
    }
    if config.n_pursuers != d.n_pursuers {
        parts.push(format!("{} pursuers", config.n_pursuers));
    }
    if config.boundary != d.boundary {
        parts.push(format!("{} boundary", config.boundary));
    }
    if (config.pursuer_speed, config.evader_speed) != (d.pursuer_speed, d.evader_speed) {
        let ratio = f64::from(config.pursuer_speed) / f64::from(config.evader_speed);
        parts.push(format!("speed ratio {ratio}"));
    }
    if !config.obstacles.is_empty() {
        let n = config.obstacles.len();
        parts.push(format!("{n} obstacle{}", if n == 1 { "" } else { "s" }));
    }
    if config.capture_radius != d.capture_radius {
        parts.push(format!("capture radius {}", config.capture_radius));
    }
    if config.max_steps != d.max_steps {
        parts.push(format!("{} steps", config.max_steps));
    }
    if config.reward_mode != d.reward_mode {
        parts.push(format!("{} reward", reward(config)));
    }
    if (config.rho, config.d_l) != (d.rho, d.d_l) {
        parts.push(format!("rho {}, D_L {}", config.rho, config.d_l));
    }
    if parts.is_empty() { "the paper's game".into() } else { parts.join(", ") }
}

/// `shared` or `individual`.
fn reward(config: &pursuit_env::GameConfig) -> &'static str {
    match config.reward_mode {
        pursuit_env::RewardMode::Shared => "shared",
        pursuit_env::RewardMode::Individual => "individual",
    }
}

/// The headline rows of one experiment: each value its [paper] table gives, beside ours.
fn headline_rows(e: &Experiment, r: &Results, paper: &Paper, rows: &mut Vec<Vec<String>>) {
    let id = paper.experiment.id();
    let what = describe(e.game.config());
    let reported = match (paper.success, &paper.finding) {
        (Some(s), _) => format!(
            "{:.1}%{}",
            100.0 * s,
            paper.source.as_ref().map(|f| format!(" ({f})")).unwrap_or_default()
        ),
        (None, Some(f)) => f.clone(),
        (None, None) => "-".into(),
    };
    rows.push(vec![
        format!("{id} success vs the co-trained evader ({what})"),
        reported,
        format!("{} (mean {} steps)", pct(&r.test["success_rate"]), num(&r.test["mean_capture_steps"], 2)),
        r.optimum(e),
    ]);
    if let Some(c) = paper.captures {
        rows.push(vec![
            format!("{id} captures: boundary / corner / interior"),
            format!("{} / {} / {}", c.boundary, c.corner, c.interior),
            locations(&r.test),
            "-".into(),
        ]);
    }
    if paper.k.is_some() || !paper.strategies.is_empty() {
        rows.push(vec![
            format!("{id} capture time against the optimum"),
            "-".into(),
            format!("mean {} steps", num(&r.test["mean_capture_steps"], 2)),
            match r.versus_optimum {
                Some((v, mean, worst)) => format!(
                    "mean V+ of the same starts {v:.2}; capture time / V+ mean {mean:.2}, worst {worst:.2}{}",
                    versus_optimum_reading(mean, worst)
                ),
                None => "-".into(),
            },
        ]);
        rows.push(vec![
            format!("{id} success vs the greedy evader"),
            "-".into(),
            pct(&r.greedy["success_rate"]),
            "-".into(),
        ]);
        rows.push(vec![
            format!("{id} number of strategies K"),
            paper.k.map_or("-".into(), |k| k.to_string()),
            format!("{} (knee {})", r.analysis["k"], r.analysis["knee"]),
            "-".into(),
        ]);
        let names: Vec<String> = r.analysis["strategies"]
            .as_array()
            .map(|a| a.iter().filter_map(|s| s.as_str().map(str::to_owned)).collect())
            .unwrap_or_default();
        rows.push(vec![
            format!("{id} strategies"),
            if paper.strategies.is_empty() { "-".into() } else { paper.strategies.join("; ") },
            names.join("; "),
            "-".into(),
        ]);
    }
    if let Some(lazy) = &paper.lazy {
        rows.push(vec![
            format!("Lazy pursuers, {} reward ({id})", reward(e.game.config())),
            lazy.clone(),
            format!("{}{}", r.lazy_share(), laziest_strategy(e)),
            "-".into(),
        ]);
    }
}

/// Where the lazy pursuers are among the strategies: `; most in strategy 2 (..., lazy rate
/// 0.05)`, or that the clustered games have none.
fn laziest_strategy(e: &Experiment) -> String {
    let strategies = csv_rows(&e.test().join("analysis/strategies.csv"));
    let lazy =
        |m: &BTreeMap<String, String>| m.get("lazy").and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    if strategies.is_empty() {
        return String::new();
    }
    strategies
        .iter()
        .max_by(|a, b| lazy(a).total_cmp(&lazy(b)))
        .filter(|m| lazy(m) > 0.0)
        .map(|m| {
            format!(
                "; most in strategy {} ({}, lazy rate {})",
                m.get("cluster").cloned().unwrap_or_default(),
                m.get("strategy").cloned().unwrap_or_default(),
                m.get("lazy").cloned().unwrap_or_default()
            )
        })
        .unwrap_or_else(|| "; none among the clustered games (outliers are left out)".into())
}

fn experiment_section(
    e: &Experiment,
    r: &Results,
    steps: &[Step],
    timings: &BTreeMap<String, f64>,
    b: &mut Vec<Block>,
) {
    b.push(Block::Heading(2, format!("Experiment {}", e.name), e.name.clone()));
    let c = e.game.config();
    b.push(Block::Para(format!(
        "{} x {} grid, {} pursuers, {} boundary, speeds {}/{}, {} obstacles, {} reward, max {} steps. Trained {} episodes ({} updates) in {} s; success over the last 1000 training episodes {}.",
        c.width,
        c.height,
        c.n_pursuers,
        c.boundary,
        c.pursuer_speed,
        c.evader_speed,
        c.obstacles.len(),
        format!("{:?}", c.reward_mode).to_lowercase(),
        c.max_steps,
        r.train["episodes"],
        r.train["updates"],
        num(&r.train["seconds"], 1),
        pct(&r.train["success_last_1000"]),
    )));
    b.push(Block::Table(
        vec![
            "test".into(),
            "success".into(),
            "mean capture (steps)".into(),
            "boundary / corner / interior".into(),
        ],
        vec![
            vec![
                "vs co-trained evader".into(),
                pct(&r.test["success_rate"]),
                num(&r.test["mean_capture_steps"], 2),
                locations(&r.test),
            ],
            vec![
                "vs greedy evader".into(),
                pct(&r.greedy["success_rate"]),
                num(&r.greedy["mean_capture_steps"], 2),
                locations(&r.greedy),
            ],
            vec![
                "vs best-response evader".into(),
                pct(&r.exploit["success_rate"]),
                num(&r.exploit["capture_steps"]["mean"], 2),
                "-".into(),
            ],
        ],
    ));
    if r.exploit.is_object() || r.exploit_evader.is_object() {
        b.push(Block::Para("Exploitability of both sides, from the test starts (1 is optimal on every ratio): the learned pursuers against their exact best-response evader (capture time / V+, at least 1), and the learned evader against its exact best-response pursuers (capture time / V-, at most 1) and against the optimal pursuers (capture time / V+, at most 1).".into()));
        b.push(Block::Table(
            vec![
                "side".into(),
                "against".into(),
                "capture rate".into(),
                "capture time / optimum: mean (worst)".into(),
            ],
            vec![
                vec![
                    "learned pursuers".into(),
                    "best-response evader".into(),
                    pct(&r.exploit["success_rate"]),
                    format!(
                        "{} ({}) of V+",
                        num(&r.exploit["ratio_to_v_upper"]["mean"], 2),
                        num(&r.exploit["ratio_to_v_upper"]["worst"], 2)
                    ),
                ],
                vec![
                    "learned evader".into(),
                    "best-response pursuers".into(),
                    pct(&r.exploit_evader["captured"]
                        .as_f64()
                        .zip(r.exploit_evader["games"].as_f64())
                        .map(|(c, g)| Value::from(c / g.max(1.0)))
                        .unwrap_or(Value::Null)),
                    format!(
                        "{} ({}) of V-",
                        num(&r.exploit_evader["ratio_to_v_lower"]["mean"], 2),
                        num(&r.exploit_evader["ratio_to_v_lower"]["worst"], 2)
                    ),
                ],
                vec![
                    "learned evader".into(),
                    "optimal pursuers".into(),
                    pct(&r.exploit_evader["optimal_captured"]
                        .as_f64()
                        .zip(r.exploit_evader["games"].as_f64())
                        .map(|(c, g)| Value::from(c / g.max(1.0)))
                        .unwrap_or(Value::Null)),
                    format!(
                        "{} ({}) of V+",
                        num(&r.exploit_evader["ratio_to_v_upper"]["mean"], 2),
                        num(&r.exploit_evader["ratio_to_v_upper"]["worst"], 2)
                    ),
                ],
            ],
        ));
    }
    b.push(Block::Para(format!("Exact optimum: {}.", r.optimum(e))));
    figure(
        e.run().join("curves.png"),
        "Learning curves: success rate, episode length, returns, critic losses",
        b,
    );
    let a = e.test().join("analysis");
    let figs = a.join("figures");
    figure(figs.join("coop_heatmap.png"), "Cooperative actions of the two pursuers (Fig. 6)", b);
    figure(figs.join("elbow.png"), "Elbow curve with the knee (Fig. 7)", b);
    let pair: Vec<(PathBuf, String)> = [
        (figs.join("tsne.png"), "t-SNE of the games, coloured by K-means cluster (Fig. 8)"),
        (figs.join("panels.png"), "The strategies' capture locations and traits (Fig. 9)"),
    ]
    .into_iter()
    .filter(|(p, _)| p.is_file())
    .map(|(p, c)| (p, c.to_owned()))
    .collect();
    if !pair.is_empty() {
        b.push(Block::Figures(pair));
    }
    let strategies = csv_rows(&a.join("strategies.csv"));
    if !strategies.is_empty() {
        let cols = [
            "cluster",
            "strategy",
            "games",
            "success",
            "corner",
            "boundary",
            "lazy",
            "same_side",
            "mean_steps",
            "typical_start",
        ];
        let behaviours = [
            "serpentine_movement",
            "parallel_approach",
            "vertical_approach",
            "ladder-like_motion",
            "lazy_pursuit",
        ];
        let rows4 = strategies
            .iter()
            .map(|m| cols.iter().map(|c| m.get(*c).cloned().unwrap_or_default()).collect())
            .collect();
        b.push(Block::Para("Table 4: the strategies (K-means clusters of the test games), with capture-location rates, the share of games with a lazy pursuer and of games whose pursuers start on the same side of the evader.".into()));
        b.push(Block::Table(cols.iter().map(|c| (*c).to_owned()).collect(), rows4));
        let rows3 = strategies
            .iter()
            .map(|m| {
                std::iter::once(m.get("strategy").cloned().unwrap_or_default())
                    .chain(behaviours.iter().map(|c| m.get(*c).cloned().unwrap_or_default()))
                    .collect()
            })
            .collect();
        b.push(Block::Para(
            "Table 3: the share of games of each strategy in which a pursuer shows each behaviour.".into(),
        ));
        b.push(Block::Table(
            std::iter::once("strategy".to_owned())
                .chain(behaviours.iter().map(|c| c.replace('_', " ")))
                .collect(),
            rows3,
        ));
        // One annotated game per strategy (Figs. 10-13), for E1 as in the paper; the other
        // experiments' are in their analysis folders.
        let mut games = Vec::new();
        let per_strategy = if e.is(PaperExperiment::E1) { strategies.len().min(8) } else { 0 };
        for k in 1..=per_strategy {
            let p = figs.join(format!("strategy-{k}.png"));
            if p.is_file() {
                games.push((p, format!("A game of strategy {k} with its action sequence (Figs. 10-13)")));
            }
        }
        for chunk in games.chunks(2) {
            b.push(Block::Figures(chunk.to_vec()));
        }
    }
    if let Err(err) = examples(e, r, b) {
        b.push(Block::Para(format!("(The example games could not be drawn: {err:#}.)")));
    }
    figure(
        e.dir.join("exploit/exploit.png"),
        "Capture time against the best-response evader versus V+ from the same starts",
        b,
    );
    b.push(Block::Para(format!(
        "Details: {}, the run's `metrics.csv` and `losses.csv` in {}.",
        crate::report::link("analysis", &Path::new(&e.name).join("test/analysis/analysis.md")),
        crate::report::link(&format!("{}/run", e.name), &Path::new(&e.name).join("run"))
    )));
    let mut rows = Vec::new();
    for st in steps.iter().filter(|st| st.experiment == e.name) {
        let t = timings.get(&format!("{}/{}", e.name, st.name)).map_or("-".into(), |t| format!("{t:.1}"));
        rows.push(vec![st.name.to_owned(), t, format!("`pursuit {}`", st.args.join(" "))]);
    }
    b.push(Block::Table(vec!["step".into(), "seconds".into(), "command".into()], rows));
    let config = std::fs::read_to_string(&e.file).unwrap_or_default();
    b.push(Block::Code(format!("# {}\n{config}", e.file.display())));
}

/// Example games of an experiment (the paper's Figs. 16 and 17 for E4 and E3): the first
/// captured and the first escaped test game, drawn into `NAME/examples/`.
fn examples(e: &Experiment, r: &Results, b: &mut Vec<Block>) -> anyhow::Result<()> {
    let Some((set, game)) = &r.games else {
        anyhow::bail!("no readable test games in {}", e.test().display())
    };
    let dir = e.dir.join("examples");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut figs = Vec::new();
    for captured in [true, false] {
        if let Some(g) = set.games.iter().position(|r| r.outcome.captured == captured) {
            let record = &set.games[g];
            let title = format!("{}, test game {g}: {}", e.name, record.outcome.describe(game));
            let png = dir.join(format!("game-{g}.png"));
            pursuit_plot::render::render_game(game, record, &title, &png, &png.with_extension("svg"))?;
            figs.push((png, format!("Test game {g}: {}", record.outcome.describe(game))));
        }
    }
    mark(&dir)?;
    if !figs.is_empty() {
        b.push(Block::Figures(figs));
    }
    Ok(())
}

/// Marks a folder of figures that the report draws in place as reproduce's own (its marker
/// lists what is in it), so that replacing the suite later knows them.
fn mark(dir: &Path) -> anyhow::Result<()> {
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    files.sort();
    pursuit_env::output::Marker::new("reproduce", files)
        .write(dir)
        .with_context(|| format!("writing into {}", dir.display()))
}

/// Fig. 14: games from identical starts with shared (E1) and individual (E2) reward.
fn compare(
    (e1, r1): (&Experiment, &Results),
    (e2, r2): (&Experiment, &Results),
    out: &Path,
    b: &mut Vec<Block>,
) -> anyhow::Result<()> {
    b.push(Block::Heading(
        2,
        "Shared against individual reward from identical starts (Fig. 14)".into(),
        "fig14".into(),
    ));
    let lazy = |e: &Experiment| -> BTreeMap<usize, bool> {
        let mut by_game = BTreeMap::new();
        for row in csv_rows(&e.test().join("analysis/lazy.csv")) {
            let g = row.get("game").and_then(|g| g.parse().ok()).unwrap_or(usize::MAX);
            let l = row.get("lazy").is_some_and(|l| l == "true");
            *by_game.entry(g).or_insert(false) |= l;
        }
        by_game
    };
    let (l1, l2) = (lazy(e1), lazy(e2));
    let (Some((s1, g1)), Some((s2, g2))) = (&r1.games, &r2.games) else {
        b.push(Block::Para("The test games of E1 or E2 are missing.".into()));
        return Ok(());
    };
    let same = s1.games.len() == s2.games.len()
        && s1.games.iter().zip(&s2.games).all(|(a, b)| a.positions_at(0) == b.positions_at(0));
    let n = s1.games.len().min(s2.games.len());
    let count = |f: &dyn Fn(bool, bool) -> bool| {
        (0..n).filter(|g| f(l1.get(g) == Some(&true), l2.get(g) == Some(&true))).count()
    };
    b.push(Block::Para(format!(
        "The {n} test games of E1 (shared reward, Eq. 14) and E2 (individual reward, Eq. 34) start from {} positions. A lazy pursuer (SPEC section 6) appears in {} E1 games and {} E2 games; in {} starts only under shared reward, in {} only under individual reward.",
        if same { "identical" } else { "different (the grids differ)" },
        count(&|a, _| a),
        count(&|_, b| b),
        count(&|a, b| a && !b),
        count(&|a, b| !a && b)
    )));
    let chosen: Vec<usize> =
        (0..n).filter(|g| l1.get(g) == Some(&true) && l2.get(g) != Some(&true)).take(2).collect();
    let dir = out.join("fig14");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    for g in chosen {
        let mut pair = Vec::new();
        for (tag, set, game) in [("shared", s1, g1), ("individual", s2, g2)] {
            let record = &set.games[g];
            let title = format!("game {g}, {tag} reward: {}", record.outcome.describe(game));
            let png = dir.join(format!("game-{g}-{tag}.png"));
            pursuit_plot::render::render_game(game, record, &title, &png, &png.with_extension("svg"))?;
            pair.push((png, format!("Start {g}, {tag} reward")));
        }
        b.push(Block::Figures(pair));
    }
    mark(&dir)?;
    Ok(())
}

/// Representative games for the replay.
fn replay_data(exps: &[Experiment], results: &[Results]) -> Vec<Value> {
    let mut out = Vec::new();
    for (k, (e, r)) in exps.iter().zip(results).enumerate() {
        let Some((set, game)) = &r.games else { continue };
        let a = e.test().join("analysis");
        let mut picks: Vec<(usize, String)> = Vec::new();
        if k == 0 || e.is(PaperExperiment::E1) {
            let strategies = csv_rows(&a.join("strategies.csv"));
            let clusters = csv_rows(&a.join("clusters.csv"));
            for st in &strategies {
                let c = st.get("cluster").cloned().unwrap_or_default();
                if let Some(row) = clusters
                    .iter()
                    .find(|r| r.get("cluster") == Some(&c) && r.get("outlier").is_some_and(|o| o == "false"))
                    && let Some(g) = row.get("game").and_then(|g| g.parse().ok())
                {
                    picks.push((
                        g,
                        format!("strategy {c}: {}", st.get("strategy").cloned().unwrap_or_default()),
                    ));
                }
            }
        }
        if let Some(g) = set.games.iter().position(|r| r.outcome.captured) {
            picks.push((g, "captured".into()));
        }
        if let Some(g) = set.games.iter().position(|r| !r.outcome.captured) {
            picks.push((g, "escaped".into()));
        }
        picks.dedup_by_key(|p| p.0);
        for (g, what) in picks {
            let record = &set.games[g];
            let l = pursuit_analysis::labels::label_game(game, record, &e.scenario.analysis.labels);
            let game_labels: Vec<Vec<&str>> = (0..record.steps())
                .map(|t| {
                    let mut step: Vec<&str> = l.actions[t].iter().map(|a| a.name()).collect();
                    if game.n_pursuers() == 2 {
                        step.push(l.coop[t].unwrap_or("-"));
                    }
                    step
                })
                .collect();
            let positions: Vec<Vec<[i32; 2]>> = (0..=record.steps())
                .map(|t| record.positions_at(t).iter().map(|p| [p.x, p.y]).collect())
                .collect();
            let obstacles: Vec<[u32; 4]> =
                game.config().obstacles.iter().map(|o| [o.x as u32, o.y as u32, o.width, o.height]).collect();
            out.push(json!({
                "title": format!("{}: game {g} ({what})", e.name),
                "width": game.config().width,
                "height": game.config().height,
                "obstacles": obstacles,
                "agents": (0..game.n_agents()).map(|a| game.agent_id(a)).collect::<Vec<_>>(),
                "positions": positions,
                "labels": game_labels,
                "outcome": record.outcome.describe(game),
            }));
        }
    }
    out
}
