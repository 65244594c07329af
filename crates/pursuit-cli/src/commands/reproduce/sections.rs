//! The reproduction report's text: the headline table beside the paper's values (from each
//! experiment file's `[paper]` table), the robust and strong-play sections, Fig. 14, the replay
//! and one section per experiment, laid out as a [`Doc`] and written as `report.md` and
//! `report.html`. It reads nothing itself: the outputs come typed from [`super::results`], the
//! numbers computed from them from [`super::stats`], the figures from the plan's steps.

use super::figures::{example_games, example_png, fig14_games, fig14_png};
use super::results::Results;
use super::stats::{LazyComparison, VersusOptimum, laziest};
use super::{Experiment, Step, Suite, TEST_SEED};
use crate::doc::{Block, Doc};
use anyhow::Context;
use pursuit::scenario::{Paper, PaperExperiment};
use pursuit_analysis::behaviours::Behaviour;
use pursuit_analysis::outputs::Headline;
use pursuit_env::records::LocationCounts;
use pursuit_io::files::write_file;
use pursuit_solver::exploit::Stats;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn pct(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

fn opt_pct(x: Option<f64>) -> String {
    x.map_or("-".into(), pct)
}

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn mean(s: &Option<Stats>) -> Option<f64> {
    s.as_ref().map(|s| s.mean)
}

fn worst(s: &Option<Stats>) -> Option<f64> {
    s.as_ref().map(|s| s.worst)
}

/// `boundary / corner / interior` (3-D: `face / edge / corner / interior`, SPEC section 10).
fn locations(l: &LocationCounts) -> String {
    match (l.face, l.edge) {
        (Some(face), Some(edge)) => format!("{face} / {edge} / {} / {}", l.corner, l.interior),
        _ => format!("{} / {} / {}", l.boundary, l.corner, l.interior),
    }
}

/// The names of [`locations`]' counts for a game of `dims` dimensions.
fn location_names(dims: usize) -> &'static str {
    if dims == 3 { "face / edge / corner / interior" } else { "boundary / corner / interior" }
}

/// `K (knee K)` as the analysis found them (`null` when the clustering was skipped).
fn k_and_knee(a: &Headline) -> (String, String) {
    let show = |v: Option<usize>| v.map_or("null".into(), |v| v.to_string());
    (show(a.k), show(a.knee))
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
    results: &[Results],
    steps: &[Step],
    timings: &BTreeMap<String, f64>,
    settings: &Suite,
    left_out: &[String],
) -> anyhow::Result<(PathBuf, PathBuf)> {
    let mut b: Vec<Block> = Vec::new();
    let left_out = if left_out.is_empty() {
        String::new()
    } else {
        format!(
            " The quick preset leaves out {}: league experiments on games of more than {:.0} M ordered states, whose best responses take minutes each time the league recomputes them; the paper's scale runs them, and `--only` runs them with any preset.",
            left_out.join(", "),
            super::QUICK_LEAGUE_STATES / 1e6
        )
    };
    b.push(Block::Para(format!(
        "Every experiment of the paper (SPEC section 8) trained, tested, analysed and measured against the exact solver by `pursuit reproduce` ({} preset: {} training episodes per experiment, {} test games, test seed {TEST_SEED}). The paper is Xu and Dang, Scientific Reports 2025. Settings for every experiment: `{}`.{left_out}",
        settings.preset,
        settings.episodes.map_or("each file's train.episodes".into(), |e| e.to_string()),
        settings.games,
        if settings.set.is_empty() { "none beyond the files".to_owned() } else { settings.set.join(" ") }
    )));

    // Headline table: a row for each value the experiment files' [paper] tables give.
    b.push(Block::Heading(2, "Headline: the paper and ours".into(), "headline".into()));
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (e, r) in exps.iter().zip(results) {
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
    b.push(Block::Para(format!(
        "Success is over the test games against the evader trained with the pursuers; the exploitability column plays the same starts against the exact best-response evader of the (deterministic) learned pursuers, and the optimum is the solver's guaranteed capture time V+ (SPEC section 7).{}",
        interior_note(exps)
    )));

    robust_section(exps, results, settings, out, &mut b);
    strong_play_section(exps, results, &mut b);
    optimal_play_section(exps, results, &mut b);

    // Fig. 14: shared against individual reward from identical starts.
    if let Some((i1, i2)) = super::reward_pair(exps) {
        compare((&exps[i1], &results[i1]), (&exps[i2], &results[i2]), out, &mut b);
    }

    // The replay of the 2-D games (the 3-D ones are in their own section).
    let data = replay_data(exps, results, 2);
    if !data.is_empty() {
        b.push(Block::Heading(2, "Replay of representative games".into(), "replay-games".into()));
        b.push(replay_widget("replay", (560, 560), "", &data)?);
        b.push(Block::Para("Representative games of every experiment: for E1 the first game of each strategy, for the others the first captured and the first escaped game. Labels are the single actions of each pursuer and their cooperative action (SPEC section 5).".into()));
    }
    three_d_section(exps, results, out, &mut b)?;

    // Per experiment.
    for (e, r) in exps.iter().zip(results) {
        experiment_section(e, r, steps, timings, &mut b);
    }
    let doc = Doc { title: "pursuit: reproduction of Xu and Dang (2025)".into(), blocks: b };
    let (md, html) = (out.join("report.md"), out.join("report.html"));
    write_file(&md, doc.markdown(out))?;
    let page = doc
        .html(
            include_str!("../../../assets/report.css"),
            concat!(
                include_str!("../../../assets/replay-controls.js"),
                include_str!("../../../assets/replay.js"),
                include_str!("../../../assets/replay3d.js")
            ),
        )
        .context("building report.html")?;
    write_file(&html, page)?;
    Ok((md, html))
}

/// A replay of `games` in report.html: the canvas, the game list, the step controls (and
/// `extra` ones), the slider and the labels, with the games as JSON beside it; `id` is the
/// element the script (`assets/replay.js` or `replay3d.js`) looks for, and its data's
/// `ID-data`.
fn replay_widget(
    id: &str,
    (width, height): (u32, u32),
    extra: &str,
    games: &[ReplayGame<'_>],
) -> anyhow::Result<Block> {
    let data = serde_json::to_string(games)?.replace("</", "<\\/");
    Ok(Block::Html(
        format!(
            "<div id=\"{id}\" class=\"replay\"><div><canvas width=\"{width}\" height=\"{height}\"></canvas></div><div><p><select aria-label=\"game\"></select></p><p class=\"controls\"><button data-do=\"first\" title=\"first step\">\u{23EE}</button> <button data-do=\"back\" title=\"step back (left arrow)\">\u{25C0}</button> <button data-do=\"play\" title=\"play or pause\">\u{25B6}</button> <button data-do=\"forward\" title=\"step forward (right arrow)\">\u{25B6}\u{25B6}</button> <button data-do=\"last\" title=\"last step\">\u{23ED}</button>{extra}</p><p><input type=\"range\" min=\"0\" max=\"0\" value=\"0\" aria-label=\"step\"></p><div class=\"info\"></div></div></div>\n<script id=\"{id}-data\" type=\"application/json\">{data}</script>"
        ),
        format!("The interactive replay of these games ({}) is in report.html.", games.len()),
    ))
}

/// What the headline's interior counts are in the paper: it gives none, so the files' value is
/// the remainder of its captures (said for every experiment whose `[paper]` table gives
/// capture locations).
fn interior_note(exps: &[Experiment]) -> String {
    let notes: Vec<String> = exps
        .iter()
        .filter_map(|e| {
            let paper = e.scenario.paper.as_ref()?;
            let c = paper.captures?;
            let captured = c.boundary + c.corner + c.interior;
            Some(format!(
                " The paper gives no interior count for {}: its {} is the remainder of its {captured} captures.",
                paper.experiment.id(),
                c.interior
            ))
        })
        .collect();
    notes.concat()
}

/// One row of the exploitability table: pursuers against their best-response evader (exact,
/// and learned where measured) and the greedy evader, the evader against its best-response
/// pursuers (exact, learned) and the optimal pursuers.
fn exploit_row(
    label: String,
    file: Option<&pursuit_solver::exploit::ExploitFile>,
    learned: Option<&pursuit_solver::exploit::ExploitFile>,
    greedy: Option<f64>,
) -> Vec<String> {
    let (p, e) = (file.and_then(|f| f.pursuers.as_ref()), file.and_then(|f| f.evader.as_ref()));
    let (lp, le) =
        (learned.and_then(|f| f.pursuers_learned.as_ref()), learned.and_then(|f| f.evader_learned.as_ref()));
    vec![
        label,
        opt_pct(p.map(|p| p.success_rate)),
        opt_pct(lp.map(|p| p.success_rate)),
        num(p.and_then(|p| mean(&p.ratio_to_v_upper)), 2),
        opt_pct(greedy),
        num(e.and_then(|e| mean(&e.ratio_to_v_lower)), 2),
        le.map_or("-".into(), learned_evader),
        num(e.and_then(|e| mean(&e.ratio_to_v_upper)), 2),
    ]
}

/// The evader against learned best-response pursuers: its capture time over `V-` where the game
/// has exact values, and how often it survived.
fn learned_evader(r: &pursuit_solver::exploit::EvaderExploitReport) -> String {
    match mean(&r.ratio_to_v_lower) {
        Some(m) => format!("{m:.2} (survives {})", pct(r.survival_rate)),
        None => format!(
            "survives {}, captured in {} rounds",
            pct(r.survival_rate),
            num(mean(&r.capture_steps), 1)
        ),
    }
}

/// How an experiment was trained, in words.
fn training(e: &Experiment) -> &'static str {
    let league = &e.scenario.train.league;
    match (league.enabled, league.teacher > 0.0, league.uses_learned_oracle(&e.game)) {
        (false, _, _) => "self-play",
        (true, _, true) => "league, learned best responses",
        (true, false, false) => "league",
        (true, true, false) => "league, solver as teacher",
    }
}

/// Robust agents: the exploitability of both sides of every bounded experiment, the league's
/// beside plain self-play, and the capacity check of the league experiments.
fn robust_section(
    exps: &[Experiment],
    results: &[Results],
    settings: &Suite,
    out: &Path,
    b: &mut Vec<Block>,
) {
    let rows: Vec<Vec<String>> = exps
        .iter()
        .zip(results)
        .filter(|(_, r)| r.exploit.is_some() || r.learned.is_some())
        .flat_map(|(e, r)| {
            let label = format!("{} ({}; {})", e.name, training(e), describe(e.game.config()));
            let mut out =
                vec![exploit_row(label, r.exploit.as_ref(), r.learned.as_ref(), Some(r.greedy.success_rate))];
            if let Some(imitated) = &r.imitated {
                let label = format!("{}: capacity check (actors imitating the exact optimum)", e.name);
                out.push(exploit_row(label, Some(imitated), None, None));
            }
            out
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    b.push(Block::Heading(2, "Robust agents: the exploitability of both sides".into(), "robust".into()));
    b.push(Block::Para("From the test starts of each experiment. The learned best response (`pursuit exploit --learned-br`: double DQN against the frozen player, with a lookahead) is a lower bound on exploitability: the only measurement on open boundaries, beside the exact one elsewhere. Measured exactly on bounded grids: the learned pursuers against their best-response evader (success, and capture time over V+ of the same start: 1 is optimal, more is slower) and against the greedy evader; the learned evader against its best-response pursuers (capture time over V-: 1 is optimal, less is exploited) and against the optimal pursuers (over V+). Plain self-play is the paper's training; the league meets snapshots, scripted and exact players and the exact best responses (SPEC section 9), or on an open boundary learned best responses, retrained every few thousand episodes from the last ones (PSRO's oracle); the capacity check imitates the exact optimal players with actors of the same size, the best such an actor was found to do.".into()));
    // League experiments without their capacity check: the presets leave it out on large
    // games.
    let unchecked: Vec<String> = exps
        .iter()
        .zip(results)
        .filter(|(e, r)| e.scenario.train.league.enabled && r.exploit.is_some() && r.imitated.is_none())
        .map(|(e, _)| format!("{} ({:.1} M ordered states)", e.name, super::ordered_states(&e.game) / 1e6))
        .collect();
    if !unchecked.is_empty() {
        b.push(Block::Para(if settings.preset == "quick" {
            format!(
                "The quick preset leaves out the capacity check of {}: one pass over more than {:.0} M states costs more than the whole check on the paper's board. The paper's scale runs it on games of up to {:.0} M states.",
                unchecked.join(", "),
                super::QUICK_CAPACITY_STATES / 1e6,
                super::PAPER_CAPACITY_STATES / 1e6
            )
        } else {
            format!(
                "The paper's scale leaves out the capacity check of {}: one pass over more than {:.0} M states costs several times the training itself.",
                unchecked.join(", "),
                super::PAPER_CAPACITY_STATES / 1e6
            )
        }));
    }
    b.push(Block::Table(
        vec![
            "experiment (training; game)".into(),
            "pursuers vs best response".into(),
            "pursuers vs learned best response (lower bound)".into(),
            "their time / V+".into(),
            "pursuers vs greedy".into(),
            "evader vs best response: time / V-".into(),
            "evader vs learned best response (lower bound): time / V-".into(),
            "evader vs optimal: time / V+".into(),
        ],
        rows,
    ));
    calibration(exps, results, out, b);
}

/// The learned best response beside the exact one, where both were measured: a table and the
/// figure `calibration.png` (one point per experiment and side).
fn calibration(exps: &[Experiment], results: &[Results], out: &Path, b: &mut Vec<Block>) {
    use pursuit_plot::exploit::CalibrationPoint;
    let (mut pursuers, mut evader, mut rows) = (Vec::new(), Vec::new(), Vec::new());
    for (e, r) in exps.iter().zip(results) {
        let (Some(exact), Some(learned)) = (&r.exploit, &r.learned) else { continue };
        let point = |exact: f64, learned: f64| CalibrationPoint { label: e.name.clone(), exact, learned };
        let mut row = vec![e.name.clone()];
        match (&exact.pursuers, &learned.pursuers_learned) {
            (Some(x), Some(l)) => {
                pursuers.push(point(x.success_rate, l.success_rate));
                let off = (l.success_rate - x.success_rate).abs() * 100.0;
                let target = 1.0 - x.success_rate >= 0.2;
                row.extend([
                    pct(x.success_rate),
                    pct(l.success_rate),
                    if target { format!("{off:.1} points (target 2)") } else { format!("{off:.1} points") },
                ]);
            }
            _ => row.extend(["-".into(), "-".into(), "-".into()]),
        }
        match (
            mean(&exact.evader.as_ref().and_then(|x| x.ratio_to_v_lower.clone())),
            learned.evader_learned.as_ref().and_then(|l| mean(&l.ratio_to_v_lower)),
        ) {
            (Some(x), Some(l)) => {
                evader.push(point(x, l));
                row.extend([
                    format!("{x:.2}"),
                    format!("{l:.2}"),
                    format!("{:.0}% (target 5%)", 100.0 * (l - x).abs() / x),
                ]);
            }
            _ => row.extend(["-".into(), "-".into(), "-".into()]),
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return;
    }
    b.push(Block::Heading(
        3,
        "The learned best response calibrated against the exact one".into(),
        "calibration".into(),
    ));
    b.push(Block::Para("Where both were measured on the same starts: the learned pursuers' success against each best-response evader (the learned evader finds at most the exact one's escapes), and the learned evader's capture time over V- against each best-response pursuers (the learned pursuers capture no sooner than the exact ones). The targets: within 2 points of the exact success where the exact evader escapes from 20% of the starts or more, within 5% of the exact capture-time ratio.".into()));
    b.push(Block::Table(
        vec![
            "experiment".into(),
            "pursuers vs exact".into(),
            "vs learned".into(),
            "difference".into(),
            "evader: exact time / V-".into(),
            "learned".into(),
            "difference".into(),
        ],
        rows,
    ));
    let (png, svg) = (out.join("calibration.png"), out.join("calibration.svg"));
    match pursuit_plot::exploit::calibration(&pursuers, &evader, &png, &svg) {
        Ok(()) => figure(
            png,
            "The learned best response against the exact one: one point per experiment and side (on y = x, as strong).",
            b,
        ),
        Err(e) => b.push(Block::Para(format!("(The calibration figure could not be drawn: {e}.)"))),
    }
}

/// `NAME; NAME` of the strategies, or `-`.
fn strategy_names(a: &Headline) -> String {
    if a.strategies.is_empty() { "-".into() } else { a.strategies.join("; ") }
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
        let quantities: [Quantity; 7] = [
            ("success vs the co-trained evader", |x| {
                format!("{} (mean {} steps)", pct(x.test.success_rate), num(x.test.mean_capture_steps, 2))
            }),
            ("success vs the greedy evader", |x| {
                format!("{} (mean {} steps)", pct(x.greedy.success_rate), num(x.greedy.mean_capture_steps, 2))
            }),
            ("success vs the best-response evader", |x| {
                opt_pct(x.exploit_pursuers().map(|p| p.success_rate))
            }),
            ("captures of the co-trained evader", |x| x.test.capture_locations.describe()),
            ("captures of the greedy evader", |x| x.greedy.capture_locations.describe()),
            ("number of strategies K (knee)", |x| {
                let (k, knee) = k_and_knee(&x.analysis);
                format!("{k} ({knee})")
            }),
            ("lazy pursuers", |x| lazy_share(&x.analysis)),
        ];
        for (what, f) in quantities {
            rows.push(vec![format!("{} / {}: {what}", plain.name, r.name), f(p), f(robust)]);
        }
        rows.push(vec![
            format!("{} / {}: strategies", plain.name, r.name),
            strategy_names(&p.analysis),
            strategy_names(&robust.analysis),
        ]);
    }
    if rows.is_empty() {
        return;
    }
    b.push(Block::Heading(2, "Strong play against self-play: what survives".into(), "strong-play".into()));
    b.push(Block::Para("Each robust experiment beside the paper's experiment of the same game: the same test starts, the same analysis of the co-trained games (the behaviour analysis of SPEC section 6), with pursuers and evader trained by plain self-play (left) or against the league (right: with the solver as teacher on bounded grids, against learned best responses on open boundaries).".into()));
    b.push(Block::Table(vec!["quantity".into(), "self-play".into(), "robust".into()], rows));
}

/// A row of the optimal-play table: what it shows, how it reads a column, what the paper says.
type PlayedRow = (String, fn(&Played) -> String, Option<String>);

/// Games as the optimal-play table shows them: their summary and analysis, whoever played.
struct Played<'a> {
    name: String,
    summary: &'a pursuit_env::Summary,
    analysis: &'a Headline,
}

/// The paper's analysis applied to optimal play (issue: what the analysis says about optimal
/// play): for each game the solver solves, the exact optimal pursuers (ties at random, so
/// the games vary) against the optimal evader and against the greedy one, labelled, clustered
/// and named as the learned games are, beside the paper's findings and the learned games of
/// every experiment of the same rules.
fn optimal_play_section(exps: &[Experiment], results: &[Results], b: &mut Vec<Block>) {
    let mut blocks = Vec::new();
    for (e, r) in exps.iter().zip(results).filter(|(_, r)| !r.optimal.is_empty()) {
        let same: Vec<usize> = (0..exps.len())
            .filter(|&j| super::optimal_play_of(exps, &exps[j]).is_some_and(|o| std::ptr::eq(o, e)))
            .collect();
        let mut cols: Vec<Played> = same
            .iter()
            .map(|&j| Played {
                name: format!("{} ({})", exps[j].name, training(&exps[j])),
                summary: &results[j].test,
                analysis: &results[j].analysis,
            })
            .collect();
        cols.extend(r.optimal.iter().map(|(p, g)| Played {
            name: p.label().to_owned(),
            summary: &g.summary,
            analysis: &g.analysis,
        }));
        let paper = same.iter().find_map(|&j| exps[j].scenario.paper.as_ref());
        let dims = e.game.dims();
        let rows_of: [PlayedRow; 6] = [
            (
                "success".into(),
                |c: &Played| pct(c.summary.success_rate),
                paper.and_then(|p| p.success).map(|s| format!("{:.1}%", 100.0 * s)),
            ),
            ("mean capture steps".into(), |c: &Played| num(c.summary.mean_capture_steps, 2), None),
            (
                format!("captures: {}", location_names(dims)),
                |c: &Played| locations(&c.summary.capture_locations),
                paper
                    .and_then(|p| p.captures)
                    .map(|c| format!("{} / {} / {}", c.boundary, c.corner, c.interior)),
            ),
            (
                "number of strategies K (knee)".into(),
                |c: &Played| {
                    let (k, knee) = k_and_knee(c.analysis);
                    format!("{k} ({knee})")
                },
                paper.and_then(|p| p.k).map(|k| k.to_string()),
            ),
            (
                "strategies".into(),
                |c: &Played| strategy_names(c.analysis),
                paper.filter(|p| !p.strategies.is_empty()).map(|p| p.strategies.join("; ")),
            ),
            ("lazy pursuers".into(), |c: &Played| lazy_share(c.analysis), paper.and_then(|p| p.lazy.clone())),
        ];
        let rows = rows_of
            .iter()
            .map(|(what, f, said)| {
                let mut row = vec![what.clone()];
                if paper.is_some() {
                    row.push(said.clone().unwrap_or_else(|| "-".into()));
                }
                row.extend(cols.iter().map(f));
                row
            })
            .collect();
        let mut head = vec!["quantity".to_owned()];
        if paper.is_some() {
            head.push("paper".into());
        }
        head.extend(cols.iter().map(|c| c.name.clone()));
        blocks.push(Block::Heading(
            3,
            format!("{}: {}", e.name, describe(e.game.config())),
            format!("optimal-{}", e.name),
        ));
        blocks.push(Block::Table(head, rows));
        if let Some(p) = paper.filter(|p| !p.strategies.is_empty()) {
            let mut says = Vec::new();
            for (pairing, g) in &r.optimal {
                let (has, lacks): (Vec<&String>, Vec<&String>) =
                    p.strategies.iter().partition(|s| g.analysis.strategies.contains(s));
                let list = |v: &[&String]| {
                    if v.is_empty() {
                        "none".to_owned()
                    } else {
                        v.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("; ")
                    }
                };
                says.push(format!(
                    "{} has {} of the paper's {} strategies ({}) and not {}.",
                    pairing.label(),
                    has.len(),
                    p.strategies.len(),
                    list(&has),
                    list(&lacks)
                ));
            }
            blocks.push(Block::Para(says.join(" ")));
        }
    }
    if blocks.is_empty() {
        return;
    }
    b.push(Block::Heading(2, "Optimal play".into(), "optimal-play".into()));
    b.push(Block::Para("What the paper's analysis says about optimal play: on each game the solver solves, the exact optimal pursuers (`optimal:random-ties`: every joint move whose worst evader answer keeps V+ least, one drawn at random from the game's seed, so the games vary and capture still comes within V+) against the optimal evader (a random move among those that keep V-) and against the greedy evader (competent, not optimal), from the test starts, labelled, clustered and named by the same analysis as the learned games (SPEC sections 5-6). Beside them: the paper's findings and the learned games of every experiment of the same rules (optimal play does not depend on the reward the learners had).".into()));
    b.extend(blocks);
}

/// Three dimensions (SPEC section 10): each 3-D experiment beside its 2-D counterpart
/// ([`super::plane_counterpart`]) on the same quantities, the V+ of their test starts, and the
/// rotatable replay of 3-D games.
fn three_d_section(
    exps: &[Experiment],
    results: &[Results],
    out: &Path,
    b: &mut Vec<Block>,
) -> anyhow::Result<()> {
    let cubes: Vec<usize> = (0..exps.len()).filter(|&i| exps[i].game.dims() == 3).collect();
    if cubes.is_empty() {
        return Ok(());
    }
    b.push(Block::Heading(2, "Three dimensions".into(), "three-d".into()));
    b.push(Block::Para("The paper's future work (SPEC section 10): the game in a box of cells, seven moves (the plane's five, and up and down along z), capture at L1 distance over the three axes, and a capture located on a face, an edge or a corner of the blocked cells around it, or in the interior. Each 3-D experiment stands beside its 2-D counterpart, the first experiment of the suite on a 2-D game trained the same way, with the same pursuers, speeds, boundary, capture radius and reward, and with obstacles if and only if the 3-D game has them. Every quantity is measured as in 2-D: success on the test starts against each evader, both sides against their exact best responses, where the captures happen (four classes in 3-D, three in 2-D), the strategies the behaviour analysis finds and the lazy pursuers.".into()));
    let quantities: [Quantity; 13] = [
        ("game", |x| describe(x.game.config())),
        ("success vs the co-trained evader", |x| {
            format!("{} (mean {} steps)", pct(x.test.success_rate), num(x.test.mean_capture_steps, 2))
        }),
        ("success vs the greedy evader", |x| {
            format!("{} (mean {} steps)", pct(x.greedy.success_rate), num(x.greedy.mean_capture_steps, 2))
        }),
        ("success vs the best-response evader", |x| opt_pct(x.exploit_pursuers().map(|p| p.success_rate))),
        ("pursuers' capture time / V+ against it (1 is optimal)", |x| {
            num(x.exploit_pursuers().and_then(|p| mean(&p.ratio_to_v_upper)), 2)
        }),
        ("evader vs its best-response pursuers: time / V- (1 is optimal)", |x| {
            num(x.exploit_evader().and_then(|v| mean(&v.ratio_to_v_lower)), 2)
        }),
        ("evader vs the optimal pursuers: time / V+ (1 is optimal)", |x| {
            num(x.exploit_evader().and_then(|v| mean(&v.ratio_to_v_upper)), 2)
        }),
        ("captures of the co-trained evader", |x| x.test.capture_locations.describe()),
        ("captures of the greedy evader", |x| x.greedy.capture_locations.describe()),
        ("exact optimum over random starts", |x| match &x.solve {
            Some(s) => format!(
                "capture guaranteed from {}; mean V+ {:.2}, largest {}",
                pct(s.guaranteed_share),
                s.mean_v_upper_random_starts,
                s.max_v_upper
            ),
            None => "-".into(),
        }),
        ("number of strategies K (knee)", |x| {
            let (k, knee) = k_and_knee(&x.analysis);
            format!("{k} ({knee})")
        }),
        ("strategies", |x| strategy_names(&x.analysis)),
        ("lazy pursuers", |x| lazy_share(&x.analysis)),
    ];
    for &i in &cubes {
        let twin = super::plane_counterpart(exps, i);
        let mut header = vec!["quantity".to_owned()];
        let (title, id) = match twin {
            Some(j) => {
                header.push(format!("2-D: {}", exps[j].name));
                (format!("{} beside {}", exps[i].name, exps[j].name), format!("three-d-{}", exps[i].name))
            }
            None => (
                format!("{} (no 2-D counterpart in the suite)", exps[i].name),
                format!("three-d-{}", exps[i].name),
            ),
        };
        header.push(format!("3-D: {}", exps[i].name));
        let rows = quantities
            .iter()
            .map(|(what, f)| {
                std::iter::once((*what).to_owned())
                    .chain(twin.map(|j| f(&results[j])))
                    .chain(std::iter::once(f(&results[i])))
                    .collect()
            })
            .collect();
        b.push(Block::Heading(3, title, id));
        b.push(Block::Table(header, rows));
    }
    figure(
        super::figures::v_upper_png(out),
        "The exact capture time V+ of the test starts (shares of each experiment's starts): each 3-D experiment beside its 2-D counterpart",
        b,
    );
    let data = replay_data(exps, results, 3);
    if !data.is_empty() {
        b.push(Block::Heading(3, "Replay of 3-D games".into(), "replay-3d".into()));
        let reset = " <button data-do=\"reset\" title=\"turn the view back\">reset view</button>";
        b.push(replay_widget("replay3d", (640, 560), reset, &data)?);
        b.push(Block::Para("Drag on the view to turn it; the step controls and the arrow keys are the 2-D replay's. The floor is shaded, each path casts its shadow on it, a dashed line drops from each agent to the floor, and nearer agents are drawn larger. Representative games: of the first 3-D experiment the first game of each strategy, of every one the first captured and the first escaped game.".into()));
    }
    Ok(())
}

/// The share of test games with a lazy pursuer.
fn lazy_share(a: &Headline) -> String {
    let (l, g) = (a.lazy_games, a.games);
    if g == 0 {
        return "-".into();
    }
    format!("{:.1}% of games ({l} of {g})", 100.0 * l as f64 / g as f64)
}

/// What an experiment's game changes from the paper's default game, in words: `the paper's
/// game`, `individual reward`, `free boundary, speed ratio 2`, `grid 8 x 8, 40 steps`.
pub(crate) fn describe(config: &pursuit_env::GameConfig) -> String {
    let d = pursuit_env::GameConfig::default();
    let mut parts = Vec::new();
    if config.depth > 1 {
        parts.push(format!("grid {} x {} x {}", config.width, config.height, config.depth));
    } else if (config.width, config.height) != (d.width, d.height) {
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

/// The exact optimum of an experiment in words: the guaranteed share and mean V+ of random
/// starts, and the learned pursuers' success against their best-response evader.
fn optimum(e: &Experiment, r: &Results) -> String {
    let Some(solve) = &r.solve else {
        let mut out =
            format!("no exact solver for a {} boundary (bounded grids only)", e.game.config().boundary);
        if let Some(p) = r.learned.as_ref().and_then(|f| f.pursuers_learned.as_ref()) {
            out.push_str(&format!(
                "; vs a learned best-response evader {} (a lower bound)",
                pct(p.success_rate)
            ));
        }
        return out;
    };
    let mut out = format!(
        "capture guaranteed from {} of random starts (mean V+ {:.2})",
        pct(solve.guaranteed_share),
        solve.mean_v_upper_random_starts
    );
    match (e.exploit_blocked(), r.exploit_pursuers()) {
        (Some(why), _) => out.push_str(&format!("; no best response ({why})")),
        (None, p) => {
            out.push_str(&format!("; vs best-response evader {}", opt_pct(p.map(|p| p.success_rate))))
        }
    }
    out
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
        format!("{} (mean {} steps)", pct(r.test.success_rate), num(r.test.mean_capture_steps, 2)),
        optimum(e, r),
    ]);
    if let Some(c) = paper.captures {
        rows.push(vec![
            format!("{id} captures: boundary / corner / interior"),
            format!("{} / {} / {}", c.boundary, c.corner, c.interior),
            locations(&r.test.capture_locations),
            "-".into(),
        ]);
    }
    if paper.k.is_some() || !paper.strategies.is_empty() {
        rows.push(vec![
            format!("{id} capture time against the optimum"),
            "-".into(),
            format!("mean {} steps", num(r.test.mean_capture_steps, 2)),
            match VersusOptimum::of(r) {
                Some(v) => format!(
                    "mean V+ of the same starts {:.2}; capture time / V+ mean {:.2}, worst {:.2}{}",
                    v.mean_v_upper,
                    v.mean_ratio,
                    v.worst_ratio,
                    v.reading()
                ),
                None => "-".into(),
            },
        ]);
        rows.push(vec![
            format!("{id} success vs the greedy evader"),
            "-".into(),
            pct(r.greedy.success_rate),
            "-".into(),
        ]);
        let (k, knee) = k_and_knee(&r.analysis);
        rows.push(vec![
            format!("{id} number of strategies K"),
            paper.k.map_or("-".into(), |k| k.to_string()),
            format!("{k} (knee {knee})"),
            "-".into(),
        ]);
        rows.push(vec![
            format!("{id} strategies"),
            if paper.strategies.is_empty() { "-".into() } else { paper.strategies.join("; ") },
            r.analysis.strategies.join("; "),
            "-".into(),
        ]);
    }
    if let Some(lazy) = &paper.lazy {
        rows.push(vec![
            format!("Lazy pursuers, {} reward ({id})", reward(e.game.config())),
            lazy.clone(),
            format!("{}{}", lazy_share(&r.analysis), laziest_strategy(r)),
            "-".into(),
        ]);
    }
}

/// Where the lazy pursuers are among the strategies: `; most in strategy 2 (..., lazy rate
/// 0.05)`, or that the clustered games have none.
fn laziest_strategy(r: &Results) -> String {
    if r.strategies.is_empty() {
        return String::new();
    }
    match laziest(&r.strategies) {
        Some(s) => {
            format!("; most in strategy {} ({}, lazy rate {:.4})", s.cluster + 1, s.name, s.traits.lazy)
        }
        None => "; none among the clustered games (outliers are left out)".into(),
    }
}

/// The columns of Table 4 in the report.
const TABLE4: [&str; 10] = [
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
        "{} grid, {} pursuers, {} boundary, speeds {}/{}, {} obstacles, {} reward, max {} steps. Trained {} episodes ({} updates) in {} s; success over the last 1000 training episodes {}.",
        if c.depth > 1 {
            format!("{} x {} x {}", c.width, c.height, c.depth)
        } else {
            format!("{} x {}", c.width, c.height)
        },
        c.n_pursuers,
        c.boundary,
        c.pursuer_speed,
        c.evader_speed,
        c.obstacles.len(),
        reward(c),
        c.max_steps,
        r.train.episodes,
        r.train.updates,
        num(Some(r.train.seconds), 1),
        pct(r.train.success_last_1000),
    )));
    let p = r.exploit_pursuers();
    b.push(Block::Table(
        vec![
            "test".into(),
            "success".into(),
            "mean capture (steps)".into(),
            location_names(e.game.dims()).into(),
        ],
        vec![
            vec![
                "vs co-trained evader".into(),
                pct(r.test.success_rate),
                num(r.test.mean_capture_steps, 2),
                locations(&r.test.capture_locations),
            ],
            vec![
                "vs greedy evader".into(),
                pct(r.greedy.success_rate),
                num(r.greedy.mean_capture_steps, 2),
                locations(&r.greedy.capture_locations),
            ],
            vec![
                "vs best-response evader".into(),
                opt_pct(p.map(|p| p.success_rate)),
                num(p.and_then(|p| mean(&p.capture_steps)), 2),
                "-".into(),
            ],
        ],
    ));
    if p.is_some() || r.exploit_evader().is_some() {
        let v = r.exploit_evader();
        let share = |captured: Option<usize>| {
            opt_pct(captured.zip(v).map(|(c, v)| c as f64 / (v.games as f64).max(1.0)))
        };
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
                    opt_pct(p.map(|p| p.success_rate)),
                    format!(
                        "{} ({}) of V+",
                        num(p.and_then(|p| mean(&p.ratio_to_v_upper)), 2),
                        num(p.and_then(|p| worst(&p.ratio_to_v_upper)), 2)
                    ),
                ],
                vec![
                    "learned evader".into(),
                    "best-response pursuers".into(),
                    share(v.map(|v| v.captured)),
                    format!(
                        "{} ({}) of V-",
                        num(v.and_then(|v| mean(&v.ratio_to_v_lower)), 2),
                        num(v.and_then(|v| worst(&v.ratio_to_v_lower)), 2)
                    ),
                ],
                vec![
                    "learned evader".into(),
                    "optimal pursuers".into(),
                    share(v.map(|v| v.optimal_captured)),
                    format!(
                        "{} ({}) of V+",
                        num(v.and_then(|v| mean(&v.ratio_to_v_upper)), 2),
                        num(v.and_then(|v| worst(&v.ratio_to_v_upper)), 2)
                    ),
                ],
            ],
        ));
    }
    b.push(Block::Para(format!("Exact optimum: {}.", optimum(e, r))));
    figure(
        e.run().join("curves.png"),
        "Learning curves: success rate, episode length, returns, critic losses",
        b,
    );
    let a = e.test().join("analysis");
    let figs = a.join("figures");
    for (x, y) in pursuit_analysis::labels::pursuer_pairs(c.n_pursuers as usize) {
        let suffix = pursuit_analysis::outputs::pair_suffix(&e.game, (x, y));
        let caption = if suffix.is_empty() {
            "Cooperative actions of the two pursuers (Fig. 6)".to_owned()
        } else {
            format!("Cooperative actions of {} and {} (Fig. 6)", e.game.agent_id(x), e.game.agent_id(y))
        };
        figure(figs.join(format!("coop_heatmap{suffix}.png")), &caption, b);
    }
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
    if !r.strategies.is_empty() {
        let behaviours = Behaviour::PURSUERS;
        let rows4 = r
            .strategies
            .iter()
            .map(|s| {
                let t = &s.traits;
                vec![
                    (s.cluster + 1).to_string(),
                    s.name.clone(),
                    t.games.to_string(),
                    format!("{:.4}", t.success),
                    format!("{:.4}", t.corner),
                    format!("{:.4}", t.boundary),
                    format!("{:.4}", t.lazy),
                    format!("{:.4}", t.same_side),
                    format!("{:.2}", t.mean_steps),
                    t.typical_start.clone(),
                ]
            })
            .collect();
        b.push(Block::Para("Table 4: the strategies (K-means clusters of the test games), with capture-location rates, the share of games with a lazy pursuer and of games whose pursuers start on the same side of the evader.".into()));
        b.push(Block::Table(TABLE4.iter().map(|c| (*c).to_owned()).collect(), rows4));
        let rows3 = r
            .strategies
            .iter()
            .map(|s| {
                std::iter::once(s.name.clone())
                    .chain(behaviours.iter().map(|&x| {
                        let i = Behaviour::ALL.iter().position(|&y| y == x).expect("a behaviour");
                        format!("{:.4}", s.traits.behaviours[i])
                    }))
                    .collect()
            })
            .collect();
        b.push(Block::Para(
            "Table 3: the share of games of each strategy in which a pursuer shows each behaviour.".into(),
        ));
        b.push(Block::Table(
            std::iter::once("strategy".to_owned())
                .chain(behaviours.iter().map(|x| x.name().to_owned()))
                .collect(),
            rows3,
        ));
        // One annotated game per strategy (Figs. 10-13), for E1 as in the paper; the other
        // experiments' are in their analysis folders.
        let mut games = Vec::new();
        let per_strategy = if e.is(PaperExperiment::E1) { r.strategies.len().min(8) } else { 0 };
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
    let examples: Vec<(PathBuf, String)> = example_games(r)
        .into_iter()
        .map(|g| {
            (example_png(&e.dir, g), format!("Test game {g}: {}", r.games.games[g].outcome.describe(&r.game)))
        })
        .collect();
    if !examples.is_empty() {
        b.push(Block::Figures(examples));
    }
    figure(
        e.dir.join("exploit/exploit.png"),
        "Capture time against the best-response evader versus V+ from the same starts",
        b,
    );
    b.push(Block::Para(format!(
        "Details: {}, the run's `metrics.csv` and `losses.csv` in {}.",
        crate::doc::link("analysis", &Path::new(&e.name).join("test/analysis/analysis.md")),
        crate::doc::link(&format!("{}/run", e.name), &Path::new(&e.name).join("run"))
    )));
    let mut rows = Vec::new();
    for st in steps.iter().filter(|st| st.experiment == e.name) {
        let label = st.name.label();
        let t = timings.get(&format!("{}/{label}", e.name)).map_or("-".into(), |t| format!("{t:.1}"));
        rows.push(vec![label.to_owned(), t, st.shown()]);
    }
    b.push(Block::Table(vec!["step".into(), "seconds".into(), "command".into()], rows));
    let config = std::fs::read_to_string(&e.file).unwrap_or_default();
    b.push(Block::Code(format!("# {}\n{config}", e.file.display())));
}

/// Fig. 14: games from identical starts with shared (E1) and individual (E2) reward.
fn compare(
    (e1, r1): (&Experiment, &Results),
    (e2, r2): (&Experiment, &Results),
    out: &Path,
    b: &mut Vec<Block>,
) {
    b.push(Block::Heading(
        2,
        "Shared against individual reward from identical starts (Fig. 14)".into(),
        "fig14".into(),
    ));
    let cmp = LazyComparison::of(r1, r2);
    let (id1, id2) = (experiment_id(e1), experiment_id(e2));
    b.push(Block::Para(format!(
        "The {} test games of {id1} (shared reward, Eq. 14) and {id2} (individual reward, Eq. 34) start from {} positions. A lazy pursuer (SPEC section 6) appears in {} {id1} games and {} {id2} games; in {} starts only under shared reward, in {} only under individual reward.",
        cmp.games,
        if cmp.same_starts { "identical" } else { "different (the grids differ)" },
        cmp.count(|a, _| a),
        cmp.count(|_, b| b),
        cmp.count(|a, b| a && !b),
        cmp.count(|a, b| !a && b)
    )));
    for g in fig14_games(r1, r2) {
        let pair = ["shared", "individual"]
            .into_iter()
            .map(|tag| (fig14_png(out, g, tag), format!("Start {g}, {tag} reward")))
            .collect();
        b.push(Block::Figures(pair));
    }
}

/// The paper's id of an experiment (`E1`), or its name.
fn experiment_id(e: &Experiment) -> String {
    e.scenario.paper.as_ref().map_or(e.name.clone(), |p| p.experiment.id().to_owned())
}

/// One game of the replay, as `assets/replay.js` (2-D) and `assets/replay3d.js` read it
/// (fields in alphabetical order, as the report's pages written before this type have them).
#[derive(serde::Serialize)]
struct ReplayGame<'a> {
    /// Agent ids, pursuers then the evader.
    agents: Vec<String>,
    /// The grid's depth (3-D only).
    #[serde(skip_serializing_if = "Option::is_none")]
    depth: Option<u32>,
    height: u32,
    /// Per move: each pursuer's single action, then each pair's cooperative action.
    labels: Vec<Vec<&'a str>>,
    /// `[x, y, width, height]` per obstacle (3-D: `[x, y, z, width, height, depth]`).
    obstacles: Vec<Vec<i64>>,
    outcome: String,
    /// The pairs' names, with more than one pair of pursuers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pairs: Option<Vec<String>>,
    /// Per step, `[x, y]` per agent (3-D: `[x, y, z]`).
    positions: Vec<Vec<Vec<i32>>>,
    title: String,
    width: u32,
}

/// Representative games of the experiments in `dims` dimensions for their replay: of the
/// first such experiment (and of E1) the first game of each strategy, of every one the first
/// captured and the first escaped game.
fn replay_data<'a>(exps: &[Experiment], results: &'a [Results], dims: usize) -> Vec<ReplayGame<'a>> {
    let mut out = Vec::new();
    let of_dims = exps.iter().zip(results).filter(|(e, _)| e.game.dims() == dims);
    for (k, (e, r)) in of_dims.enumerate() {
        let (set, game) = (&r.games, &r.game);
        let mut picks: Vec<(usize, String)> = Vec::new();
        if k == 0 || e.is(PaperExperiment::E1) {
            for s in &r.strategies {
                if let Some(row) = r.clusters.iter().find(|row| row.cluster == s.cluster && !row.outlier) {
                    picks.push((row.game, format!("strategy {}: {}", s.cluster + 1, s.name)));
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
        let three = dims == 3;
        for (g, what) in picks {
            let record = &set.games[g];
            let l = pursuit_analysis::labels::label_game(game, record, &e.scenario.analysis.labels);
            // Each pursuer's single action, then each pair's cooperative action.
            let game_labels: Vec<Vec<&str>> = (0..record.steps())
                .map(|t| {
                    let mut step: Vec<&str> = l.actions[t].iter().map(|a| a.name()).collect();
                    step.extend(l.coop[t].iter().map(|c| c.unwrap_or("-")));
                    step
                })
                .collect();
            let positions: Vec<Vec<Vec<i32>>> = (0..=record.steps())
                .map(|t| {
                    record
                        .positions_at(t)
                        .iter()
                        .map(|p| if three { vec![p.x, p.y, p.z] } else { vec![p.x, p.y] })
                        .collect()
                })
                .collect();
            let obstacles: Vec<Vec<i64>> = game
                .config()
                .obstacles
                .iter()
                .map(|o| {
                    let (x, y, z) = (i64::from(o.x), i64::from(o.y), i64::from(o.z));
                    let (w, h, d) = (i64::from(o.width), i64::from(o.height), i64::from(o.depth));
                    if three { vec![x, y, z, w, h, d] } else { vec![x, y, w, h] }
                })
                .collect();
            // With more than one pair of pursuers, the pairs' names for the cooperative labels.
            let pairs = pursuit_analysis::labels::pursuer_pairs(game.n_pursuers());
            out.push(ReplayGame {
                agents: (0..game.n_agents()).map(|a| game.agent_id(a)).collect(),
                depth: three.then_some(game.config().depth),
                height: game.config().height,
                labels: game_labels,
                obstacles,
                outcome: record.outcome.describe(game),
                pairs: (pairs.len() > 1).then(|| {
                    pairs
                        .iter()
                        .map(|&(a, b)| format!("{} + {}", game.agent_id(a), game.agent_id(b)))
                        .collect()
                }),
                positions,
                title: format!("{}: game {g} ({what})", e.name),
                width: game.config().width,
            });
        }
    }
    out
}
