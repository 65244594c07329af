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
    let text = ok(&pursuit(&["eval", "--run", p(&run), "--games", "50", "--out", p(&ev)]));
    assert!(text.contains("50 test games"), "{text}");
    let set = pursuit_env::records::read_folder(&ev).unwrap();
    assert!(set.run.pursuers.starts_with("learned:") && set.run.evader.starts_with("learned:"));
    let ev2 = dir.path().join("eval2");
    ok(&pursuit(&["eval", "--run", p(&run), "--games", "20", "--evader", "greedy", "--out", p(&ev2)]));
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
        "10",
        "--out",
        p(&sim),
    ]));
    let ex = dir.path().join("ex");
    ok(&pursuit(&["exploit", "--pursuers", &learned, "--starts", p(&ev), "--out", p(&ex)]));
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
    assert!(
        text.contains("MADDPG update, 3 agents, batch 1024") && text.contains("us per game step"),
        "{text}"
    );
}
