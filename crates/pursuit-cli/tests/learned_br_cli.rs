//! `pursuit exploit --learned-br`: a learned best response beside the exact one, alone where
//! the solver cannot serve the game, kept and reused with `--br-dir`, and its refusals.

use pursuit_solver::exploit::{Bound, ExploitFile};
use std::fs;
mod common;

use common::{ok, p, pursuit, refused};

fn exploit_file(out: &std::path::Path) -> ExploitFile {
    serde_json::from_slice(&fs::read(out.join("exploit.json")).unwrap()).unwrap()
}

#[test]
fn a_learned_best_response_is_measured_beside_the_exact_one_and_labelled_a_lower_bound() {
    let dir = tempfile::tempdir().unwrap();
    let starts = dir.path().join("starts");
    ok(&pursuit(&[
        "simulate",
        "--config",
        "configs/tiny.toml",
        "--evader",
        "greedy",
        "--games",
        "40",
        "--out",
        p(&starts),
    ]));
    let (out, keep) = (dir.path().join("exploit"), dir.path().join("br"));
    let args = |extra: &[&str]| {
        let mut a = vec!["exploit", "--pursuers", "greedy", "--evader", "greedy", "--starts", p(&starts)];
        a.extend(["--out", p(&out), "--learned-br", "--br-episodes", "1500", "--br-dir", p(&keep)]);
        a.extend(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        ok(&pursuit(&a.iter().map(String::as_str).collect::<Vec<_>>()))
    };
    let text = run(&[]);
    assert!(text.contains("measured beside it, for calibration"), "{text}");
    assert!(text.contains("lower bound"), "{text}");
    let file = exploit_file(&out);
    let (exact, learned) = (file.pursuers.unwrap(), file.pursuers_learned.unwrap());
    assert_eq!(exact.bound, Bound::Exact);
    assert!(exact.learned.is_none());
    assert!(learned.bound.is_lower_bound());
    let record = learned.learned.as_ref().expect("how it was trained");
    assert!(record.episodes >= 1500 && record.updates > 0 && record.learner == "dqn");
    // A lower bound: the learned evader does not beat the exact one on any start.
    for (e, l) in exact.starts.iter().zip(&learned.starts) {
        assert_eq!((e.v_upper, e.v_lower), (l.v_upper, l.v_lower), "the same starts' values");
        if let Some(c) = e.capture_steps {
            assert!(l.capture_steps.is_some_and(|d| d <= c), "start {}", e.game);
        }
    }
    let evader = file.evader_learned.unwrap();
    assert!(evader.bound.is_lower_bound() && evader.learned.is_some());
    for f in [
        "exploit-learned.csv",
        "exploit-evader-learned.csv",
        "games-learned/summary.json",
        "games-evader-learned/summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    for f in ["best-response-evader.safetensors", "best-response-pursuers.safetensors"] {
        assert!(keep.join(f).is_file(), "{f}");
    }
    // Run again into the same --br-dir: the trained best responses are reused, and the file
    // has the same bytes.
    let before = fs::read(out.join("exploit.json")).unwrap();
    let text = run(&["--overwrite"]);
    assert!(text.contains("kept in --br-dir"), "{text}");
    assert_eq!(fs::read(out.join("exploit.json")).unwrap(), before);
    // Trained again from scratch (no --br-dir): the same seed gives the same bytes.
    let again = dir.path().join("again");
    let a: Vec<String> =
        args(&[]).into_iter().map(|x| if x == p(&out) { p(&again).to_owned() } else { x }).collect();
    let a: Vec<&str> = a.iter().map(String::as_str).take_while(|&x| x != "--br-dir").collect();
    ok(&pursuit(&a));
    assert_eq!(fs::read(again.join("exploit.json")).unwrap(), before);
}

#[test]
fn where_the_solver_cannot_serve_the_game_only_the_learned_best_response_measures() {
    let dir = tempfile::tempdir().unwrap();
    let starts = dir.path().join("starts");
    ok(&pursuit(&[
        "simulate",
        "--config",
        "configs/e4-free-ratio2.toml",
        "--set",
        "game.max_steps=20",
        "--evader",
        "greedy",
        "--games",
        "20",
        "--out",
        p(&starts),
    ]));
    let out = dir.path().join("exploit");
    let base = ["exploit", "--pursuers", "greedy", "--starts", p(&starts), "--out", p(&out)];
    refused(&pursuit(&base), &["--learned-br"]);
    assert!(!out.exists());
    let mut args = base.to_vec();
    args.extend(["--learned-br", "--br-episodes", "300"]);
    let text = ok(&pursuit(&args));
    assert!(text.contains("no exact best response"), "{text}");
    let file = exploit_file(&out);
    assert!(file.pursuers.is_none());
    let learned = file.pursuers_learned.unwrap();
    assert!(learned.bound.is_lower_bound() && learned.games == 20);
    assert!(learned.starts.iter().all(|s| s.v_upper.is_none() && s.ratio.is_none()));
}

#[test]
fn bad_learned_best_response_settings_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let starts = dir.path().join("starts");
    ok(&pursuit(&["simulate", "--config", "configs/tiny.toml", "--games", "3", "--out", p(&starts)]));
    let out = dir.path().join("exploit");
    let base = ["exploit", "--pursuers", "greedy", "--starts", p(&starts), "--out", p(&out), "--learned-br"];
    for (extra, words) in [
        (&["--br-episodes", "0"][..], &["--br-episodes 0"][..]),
        (&["--br-seconds", "NaN"], &["--br-seconds NaN"]),
        (&["--br-seconds", "-3"], &["--br-seconds"]),
        (&["--br-set", "lr=-1"], &["--br-set lr"]),
        (&["--br-set", "gamma_evader=1"], &["--br-set gamma_evader"]),
        (&["--br-set", "nonsense=1"], &["no field nonsense"]),
        (&["--br-dir", p(&out)], &["--br-dir", "apart"]),
    ] {
        let mut args = base.to_vec();
        args.extend(extra);
        refused(&pursuit(&args), words);
        assert!(!out.exists(), "{extra:?}");
    }
    let mut args = base.to_vec();
    args[2] = "random";
    refused(&pursuit(&args), &["deterministic"]);
}

/// R4's own file, trained briefly: on an open boundary the league's best responses are learned
/// (both sides meet them), and the exact oracle or the teacher there is refused in one line.
#[test]
fn a_league_on_an_open_boundary_trains_against_learned_best_responses() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let small = [
        "--set",
        "train.hidden=32",
        "--set",
        "train.warmup=512",
        "--set",
        "train.league.best_response_every=150",
        "--set",
        "train.league.learned_br.episodes=200",
        "--set",
        "train.league.learned_br.learning_starts=256",
    ];
    let mut args = vec!["train", "--config", "configs/r4-robust-free.toml", "--episodes", "400"];
    args.extend(small);
    args.extend(["--out", p(&out)]);
    ok(&pursuit(&args));
    let metrics = fs::read_to_string(out.join("metrics.csv")).unwrap();
    for kind in ["evader:best-response", "pursuers:best-response"] {
        assert!(metrics.lines().any(|l| l.ends_with(kind)), "no game against {kind}");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["timing"]["league"].as_f64().unwrap() > 0.0, "the oracle's training is timed: {summary}");
    for (set, words) in [
        ("train.league.oracle=\"exact\"", &["train.league needs the exact solver"][..]),
        ("train.league.teacher=1.0", &["train.league needs the exact solver"]),
        ("train.league.learned_br.seconds=5.0", &["train.league.learned_br.seconds"]),
        ("train.league.learned_br.gamma_pursuers=1.5", &["train.league.learned_br.gamma_pursuers"]),
    ] {
        let other = dir.path().join("refused");
        let line = ["train", "--config", "configs/r4-robust-free.toml", "--set", set, "--out", p(&other)];
        refused(&pursuit(&line), words);
        assert!(!other.exists(), "{set}");
    }
}
