//! `pursuit train`, `pursuit eval` and learned players on the command line.

use std::fs;
mod common;

use common::{SMALL_TRAINING, ok, p, pursuit};
use std::path::{Path, PathBuf};

/// A short run of the tiny game with small networks.
fn train(dir: &Path) -> PathBuf {
    train_to(&dir.join("run"), 300)
}

fn train_to(run: &Path, episodes: u64) -> PathBuf {
    let episodes = episodes.to_string();
    let mut args = vec!["train", "--config", "configs/tiny.toml", "--episodes", &episodes, "--out", p(run)];
    args.extend(SMALL_TRAINING);
    ok(&pursuit(&args));
    run.to_owned()
}

#[test]
fn train_writes_a_run_that_eval_and_the_other_commands_can_play() {
    let dir = tempfile::tempdir().unwrap();
    let run = train(dir.path());
    for f in [
        "weights.safetensors",
        "checkpoint.safetensors",
        "config.json",
        "metrics.csv",
        "losses.csv",
        "summary.json",
        "curves.png",
        "curves.svg",
    ] {
        assert!(run.join(f).is_file(), "{f} missing");
    }
    let metrics = fs::read_to_string(run.join("metrics.csv")).unwrap();
    // One row per finished episode: at least the 300 asked for, plus any other game that ended
    // in the last round (the games are stepped together).
    let rows = metrics.lines().count() as u64 - 1;
    assert!((300..316).contains(&rows), "{rows} rows");
    let numbers: Vec<u64> =
        metrics.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(numbers, (1..=rows).collect::<Vec<u64>>(), "episodes numbered from 1");
    assert!(metrics.starts_with("episode,steps,captured,return_pursuer_0,return_pursuer_1,return_evader"));
    let svg = fs::read_to_string(run.join("curves.svg")).unwrap();
    for panel in
        ["success rate", "episode length", "return", "critic loss", "actor loss", "pursuer_0", "evader"]
    {
        assert!(svg.contains(panel), "curves.svg lacks {panel}");
    }
    // eval: learned against learned, and against a scripted evader.
    let ev = dir.path().join("eval");
    let text = ok(&pursuit(&["eval", "--run", p(&run), "--games", "50", "--seed", "7", "--out", p(&ev)]));
    let set = pursuit_env::records::read_folder(&ev).unwrap();
    assert!(set.run.pursuers.starts_with("learned:") && set.run.evader.starts_with("learned:"));
    assert_eq!(set.games.len(), 50);
    assert_printed_success(&text, &set);
    let ev2 = dir.path().join("eval2");
    let text = ok(&pursuit(&[
        "eval",
        "--run",
        p(&run),
        "--games",
        "20",
        "--seed",
        "7",
        "--evader",
        "greedy",
        "--out",
        p(&ev2),
    ]));
    let greedy = pursuit_env::records::read_folder(&ev2).unwrap();
    assert_eq!(greedy.run.evader, "greedy");
    assert_printed_success(&text, &greedy);
    // Learned players in simulate and exploit (deterministic, so the best response applies).
    let learned = format!("learned:{}", run.display());
    let sim = dir.path().join("sim");
    ok(&pursuit(&[
        "simulate",
        "--config",
        "configs/tiny.toml",
        "--pursuers",
        &learned,
        "--evader",
        "best-response",
        "--games",
        "20",
        "--seed",
        "7",
        "--out",
        p(&sim),
    ]));
    // The same seed gives the same starts; from each, the best-response evader lasts at least
    // as long against the learned pursuers as the greedy evader did, and at least V+.
    let br = pursuit_env::records::read_folder(&sim).unwrap();
    let game = br.game.clone().validate().unwrap();
    let solution = pursuit_solver::solve(&game).unwrap();
    let lasts = |g: &pursuit_env::GameRecord| if g.outcome.captured { g.outcome.steps } else { u32::MAX };
    for (b, g) in br.games.iter().zip(&greedy.games) {
        assert_eq!(b.positions_at(0), g.positions_at(0), "game {}: the same start", b.seed);
        assert!(
            lasts(b) >= lasts(g),
            "game {}: best response {:?}, greedy {:?}",
            b.seed,
            b.outcome,
            g.outcome
        );
        let (v_upper, _) = solution.value(b.positions_at(0));
        assert!(lasts(b) >= u32::from(v_upper), "game {}: caught before V+ = {v_upper}", b.seed);
    }
    // exploit on eval's starts: from each, the best response outlasts the learned evader.
    let ex = dir.path().join("ex");
    let text = ok(&pursuit(&["exploit", "--pursuers", &learned, "--starts", p(&ev), "--out", p(&ex)]));
    let file: pursuit_solver::exploit::ExploitFile =
        serde_json::from_slice(&fs::read(ex.join("exploit.json")).unwrap()).unwrap();
    let report = file.pursuers.expect("the pursuers' section");
    assert_eq!(report.starts.len(), 50);
    for (r, g) in report.starts.iter().zip(&set.games) {
        let caught = r.capture_steps.unwrap_or(u32::MAX);
        assert!(
            caught >= lasts(g),
            "start {}: best response {caught}, learned evader {:?}",
            r.game,
            g.outcome
        );
        let v = u32::from(r.v_upper.expect("V+ from every start"));
        assert!(caught >= v, "start {}: captured at {caught} before V+ = {v}", r.game);
    }
    assert!((printed_success(&text) - 100.0 * report.success_rate).abs() < 0.051, "{text}");
}

/// The success rate a command printed is the share of captures in the folder it wrote.
fn assert_printed_success(text: &str, set: &pursuit_env::records::RecordSet) {
    let captured = set.games.iter().filter(|g| g.outcome.captured).count();
    let share = 100.0 * captured as f64 / set.games.len() as f64;
    let printed = printed_success(text);
    assert!((printed - share).abs() < 0.051, "{printed}% printed, {share}% in the folder: {text}");
}

#[test]
fn the_same_seed_trains_the_same_weights() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (ra, rb) = (train(a.path()), train(b.path()));
    for f in ["weights.safetensors", "metrics.csv", "losses.csv"] {
        assert!(
            fs::read(ra.join(f)).unwrap() == fs::read(rb.join(f)).unwrap(),
            "{f} differs between two runs of one seed"
        );
    }
}

#[test]
fn half_a_run_resumed_gives_the_weights_of_the_whole_run() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let whole = train(a.path());
    let half = train_to(&b.path().join("run"), 150);
    // The run's own configuration is read back; a different one is refused.
    let out = pursuit(&["train", "--resume", "--out", p(&half), "--set", "train.tau=0.5"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume continues the run as configured"));
    let text = ok(&pursuit(&["train", "--resume", "--out", p(&half), "--episodes", "300"]));
    assert!(text.contains("this time"), "{text}");
    for f in ["weights.safetensors", "checkpoint.safetensors", "metrics.csv", "losses.csv"] {
        assert!(fs::read(whole.join(f)).unwrap() == fs::read(half.join(f)).unwrap(), "{f} differs");
    }
    let config: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(half.join("config.json")).unwrap()).unwrap();
    assert_eq!(config["train"]["episodes"], 300);
    // Nothing to resume from.
    let out = pursuit(&["train", "--resume", "--out", p(&b.path().join("none"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not a run folder"));
}

#[test]
fn a_corrupted_or_mismatched_run_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = train(dir.path());
    // Another game: the tiny run's actors do not fit three pursuers.
    let out = pursuit(&[
        "simulate",
        "--config",
        "configs/tiny.toml",
        "--set",
        "game.n_pursuers=3",
        "--pursuers",
        &format!("learned:{}", run.display()),
        "--out",
        p(&dir.path().join("x")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("trained on another game: game.n_pursuers is 2 there and 3 here"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A truncated weights file.
    let w = run.join("weights.safetensors");
    let bytes = fs::read(&w).unwrap();
    fs::write(&w, &bytes[..bytes.len() / 2]).unwrap();
    let out = pursuit(&["eval", "--run", p(&run), "--games", "5", "--out", p(&dir.path().join("y"))]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not a valid weights file") && err.trim_end().lines().count() == 1, "{err}");
    assert!(!dir.path().join("y").exists());
    // A bad hyperparameter.
    let out = pursuit(&[
        "train",
        "--config",
        "configs/tiny.toml",
        "--set",
        "train.gamma=2",
        "--out",
        p(&dir.path().join("z")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("train.gamma"));
    assert!(!dir.path().join("z").exists());
}

#[test]
fn bench_update_reports_the_update_time_and_inference() {
    let text = ok(&pursuit(&["bench", "update", "--repeats", "1", "--episodes", "0"]));
    assert!(text.contains("MADDPG update, 3 agents, batch 1024"), "{text}");
    // An update of 1.39 GFLOP cannot take less than a millisecond here, nor a forward pass of
    // three small actors less than 100 ns; the figures are measured, not printed constants.
    assert!(common::figure(&text, "ms (median of 1)") > 1.0, "{text}");
    assert!(common::figure(&text, "us per game step") > 0.1, "{text}");
}

#[test]
fn bench_train_times_each_part_of_league_training_with_and_without_the_teacher() {
    use pursuit_cli::commands::bench::BenchFile;
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("train.json");
    let mut args = vec![
        "bench",
        "train",
        "--config",
        "configs/tiny.toml",
        "--episodes",
        "300",
        "--repeats",
        "3",
        "--json",
        p(&json),
        "--set",
        "train.league.enabled=true",
        "--set",
        "train.league.teacher=1",
        "--set",
        "train.league.teacher_states=256",
        "--set",
        "train.league.best_response_every=100",
        "--set",
        "train.exploit_every=150",
    ];
    args.extend(SMALL_TRAINING);
    let text = ok(&pursuit(&args));
    assert!(text.contains("without the teacher"), "{text}");
    let file: BenchFile = serde_json::from_str(&fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(file.bench, "train");
    let at = |name: &str| {
        file.figures.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("no {name} in {text}")).value
    };
    // The parts are measured inside the training loop, so together they take no longer than it;
    // each one that ran took some time.
    let parts = at("games_s") + at("updates_s") + at("best_responses_s") + at("exploitability_s");
    assert!(parts <= at("training_s") + 1e-3, "{parts} > {}", at("training_s"));
    for name in ["games_s", "updates_s", "best_responses_s", "exploitability_s", "update_ms"] {
        assert!(at(name) > 0.0, "{name} is {}: {text}", at(name));
    }
    assert!(at("updates") >= 1.0 && at("update_without_teacher_ms") > 0.0);
    let share = at("teacher_share");
    assert!((share - (1.0 - at("update_without_teacher_ms") / at("update_ms"))).abs() < 1e-9);
    // Nothing is left behind: the run lived in a temporary folder.
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// The percentage printed after "success ".
fn printed_success(text: &str) -> f64 {
    text.split("success ")
        .nth(1)
        .and_then(|t| t.split('%').next())
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or_else(|| panic!("no success rate in '{text}'"))
}
