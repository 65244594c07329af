//! Checkpoints: a run continued from a checkpoint (after a clean stop, a kill, or a split
//! budget) ends with the same bytes as one never interrupted; divergence keeps the last good
//! checkpoint; a damaged or mismatched checkpoint is refused with the reason.

use pursuit_env::GameConfig;
use pursuit_marl::config::TrainConfig;
use pursuit_marl::run::{self, Ended, RunError};
use pursuit_marl::trainer::Trainer;
use serde_json::json;
use std::ops::ControlFlow;
use std::path::Path;

fn setup() -> (pursuit_env::Game, TrainConfig) {
    let game = GameConfig { width: 5, height: 4, max_steps: 15, ..GameConfig::default() }.validate().unwrap();
    let config = TrainConfig {
        n_envs: 4,
        hidden: 16,
        batch: 64,
        buffer: 3_000,
        warmup: 256,
        update_every: 16,
        checkpoint_every: 50,
        ..TrainConfig::default()
    };
    (game, config)
}

const FILES: [&str; 4] = ["weights.safetensors", "checkpoint.safetensors", "metrics.csv", "losses.csv"];

fn fresh(dir: &Path) -> Trainer {
    fresh_seeded(dir, 11)
}

fn fresh_seeded(dir: &Path, seed: u64) -> Trainer {
    let (game, config) = setup();
    std::fs::create_dir_all(dir).unwrap();
    let trainer = Trainer::new(game, config, seed).unwrap();
    run::start(dir, &trainer, &json!({ "name": "test" })).unwrap();
    trainer
}

fn train_to(dir: &Path, trainer: &mut Trainer, episodes: u64) -> Ended {
    run::train(dir, trainer, episodes, 50, &json!({ "name": "test" }), |_, _, _| ControlFlow::Continue(()))
        .unwrap()
}

fn resumed(dir: &Path) -> Trainer {
    let (game, config) = setup();
    let (trainer, user) = run::resume(dir, game, config, |_| Ok(())).unwrap();
    assert_eq!(user, json!({ "name": "test" }));
    trainer
}

fn same_files(a: &Path, b: &Path) {
    for f in FILES {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
}

#[test]
fn split_and_killed_runs_end_with_the_bytes_of_a_straight_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (straight, split, killed) = (tmp.path().join("a"), tmp.path().join("b"), tmp.path().join("c"));
    let mut t = fresh(&straight);
    assert_eq!(train_to(&straight, &mut t, 300), Ended::Done);
    assert!(t.updates > 50, "the run must update ({} updates)", t.updates);

    // N/2, then resume to N.
    let mut t = fresh(&split);
    train_to(&split, &mut t, 150);
    drop(t);
    let mut t = resumed(&split);
    assert!(t.episodes >= 150);
    train_to(&split, &mut t, 300);
    same_files(&straight, &split);

    // Killed between checkpoints (rows already appended past the last one), then resumed.
    let mut t = fresh(&killed);
    let stopped = run::train(&killed, &mut t, 300, 50, &json!({ "name": "test" }), |t, _, _| {
        if t.episodes >= 230 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    })
    .unwrap();
    assert_eq!(stopped, Ended::Stopped);
    let rows = std::fs::read_to_string(killed.join("metrics.csv")).unwrap().lines().count();
    assert!(rows > 201, "rows past the checkpoint were written ({rows})");
    let mut t = resumed(&killed);
    assert!((200..230).contains(&t.episodes), "resumed from the checkpoint at 200, got {}", t.episodes);
    train_to(&killed, &mut t, 300);
    same_files(&straight, &killed);
}

#[test]
fn a_nan_stops_the_run_and_keeps_the_last_good_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut t = fresh(&dir);
    let err = run::train(&dir, &mut t, 300, 50, &json!({}), |t, _, _| {
        if t.episodes >= 120 {
            t.agents[1].critic.params[7] = f32::NAN; // a poisoned weight makes the next loss NaN
        }
        ControlFlow::Continue(())
    })
    .unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, RunError::Diverged { .. }), "{text}");
    assert!(text.contains("pursuer_1") && text.contains("last good checkpoint (episode 1"), "{text}");
    let (game, config) = setup();
    let (kept, _) = run::resume(&dir, game, config, |_| Ok(())).unwrap();
    assert!(kept.is_finite());
    assert!((100..120).contains(&kept.episodes), "checkpoint at {}", kept.episodes);
}

#[test]
fn a_damaged_or_mismatched_checkpoint_is_refused_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut t = fresh(&dir);
    train_to(&dir, &mut t, 60);
    let (game, config) = setup();
    let err =
        |config: TrainConfig| run::resume(&dir, game.clone(), config, |_| Ok(())).err().unwrap().to_string();
    assert!(err(TrainConfig { hidden: 8, ..config.clone() }).contains("train.hidden"));
    assert!(err(TrainConfig { n_envs: 3, ..config.clone() }).contains("train.n_envs = 3"));
    assert!(err(TrainConfig { buffer: 256, ..config.clone() }).contains("train.buffer is 256"));
    let other = GameConfig { n_pursuers: 3, ..game.config().clone() }.validate().unwrap();
    let text = run::resume(&dir, other, config.clone(), |_| Ok(())).err().unwrap().to_string();
    assert!(text.contains("4 agents") && text.contains("holds 3"), "{text}");
    // A truncated file.
    let path = run::checkpoint_path(&dir);
    let good = std::fs::read(&path).unwrap();
    std::fs::write(&path, &good[..good.len() / 2]).unwrap();
    assert!(err(config.clone()).contains("not a valid weights file"));
    // A NaN written over the first weight of critic.0 (found through the safetensors header:
    // an 8-byte length, then JSON with each tensor's data offsets).
    let mut bad = good.clone();
    let len = u64::from_le_bytes(good[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&good[8..8 + len]).unwrap();
    let at = 8 + len + header["critic.0"]["data_offsets"][0].as_u64().unwrap() as usize;
    bad[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(&path, &bad).unwrap();
    let text = err(config.clone());
    assert!(text.contains("'critic.0' holds NaN"), "{text}");
    // A metrics file cut below the checkpoint's length.
    std::fs::write(&path, &good).unwrap();
    std::fs::write(dir.join("metrics.csv"), "episode\n").unwrap();
    assert!(err(config).contains("was cut or replaced"));
}

fn dir_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    files.sort();
    files
}

#[test]
fn a_checkpoint_of_another_run_or_other_settings_is_refused_before_anything_changes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let mut t = fresh(&a);
    train_to(&a, &mut t, 120);
    let mut t = fresh_seeded(&b, 12);
    train_to(&b, &mut t, 60);
    // b's checkpoint copied into a: same game and settings, but not a's rows.
    std::fs::copy(run::checkpoint_path(&b), run::checkpoint_path(&a)).unwrap();
    let before = dir_bytes(&a);
    let (game, config) = setup();
    let err = run::resume(&a, game.clone(), config.clone(), |_| Ok(())).err().unwrap().to_string();
    assert!(
        err.contains("metrics.csv does not begin with the rows") && err.contains("another run's"),
        "{err}"
    );
    assert_eq!(dir_bytes(&a), before, "nothing was cut or written");
    // The caller refuses the settings saved with the checkpoint.
    let err = run::resume(&b, game, config, |user| {
        assert_eq!(user, &json!({ "name": "test" }));
        Err("the settings differ".into())
    })
    .err()
    .unwrap()
    .to_string();
    assert!(err.contains("the settings differ"), "{err}");
}

#[test]
fn a_run_killed_before_its_first_periodic_checkpoint_resumes_from_episode_zero() {
    let tmp = tempfile::tempdir().unwrap();
    let (straight, killed) = (tmp.path().join("a"), tmp.path().join("b"));
    let mut t = fresh(&straight);
    train_to(&straight, &mut t, 120);
    let mut t = fresh(&killed);
    let stopped = run::train(&killed, &mut t, 120, 50, &json!({ "name": "test" }), |t, _, _| {
        if t.episodes >= 30 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    })
    .unwrap();
    assert_eq!(stopped, Ended::Stopped);
    let mut t = resumed(&killed);
    assert_eq!(t.episodes, 0);
    train_to(&killed, &mut t, 120);
    same_files(&straight, &killed);
}

/// League training on the tiny game: every kind of opponent, snapshots and best responses
/// often, exploitability measured often.
fn league_config() -> TrainConfig {
    let (_, config) = setup();
    TrainConfig {
        league: pursuit_marl::config::LeagueConfig {
            enabled: true,
            snapshot_every: 40,
            snapshots: 2,
            best_response_every: 60,
            teacher: 1.0,
            teacher_states: 64,
            evaders: pursuit_marl::config::OpponentWeights {
                learner: 1.0,
                snapshot: 1.0,
                random: 1.0,
                greedy: 1.0,
                optimal: 1.0,
                best_response: 1.0,
            },
            ..Default::default()
        },
        exploit_every: 70,
        exploit_starts: 20,
        ..config
    }
}

fn fresh_league(dir: &Path) -> Trainer {
    let (game, _) = setup();
    std::fs::create_dir_all(dir).unwrap();
    let trainer = Trainer::new(game, league_config(), 11).unwrap();
    run::start(dir, &trainer, &json!({ "name": "league" })).unwrap();
    trainer
}

#[test]
fn league_training_meets_every_opponent_and_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (straight, killed) = (tmp.path().join("a"), tmp.path().join("b"));
    let go = |dir: &Path, t: &mut Trainer, to: u64| {
        run::train(dir, t, to, 50, &json!({ "name": "league" }), |_, _, _| ControlFlow::Continue(())).unwrap()
    };
    let mut t = fresh_league(&straight);
    go(&straight, &mut t, 400);
    // Killed between checkpoints, with snapshots, best responses and league games in progress.
    let mut t = fresh_league(&killed);
    run::train(&killed, &mut t, 400, 50, &json!({ "name": "league" }), |t, _, _| {
        if t.episodes >= 230 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    })
    .unwrap();
    drop(t);
    let (game, _) = setup();
    let (mut t, _) = run::resume(&killed, game, league_config(), |_| Ok(())).unwrap();
    assert!((200..230).contains(&t.episodes), "resumed from the checkpoint at 200, got {}", t.episodes);
    go(&killed, &mut t, 400);
    for f in
        ["weights.safetensors", "checkpoint.safetensors", "metrics.csv", "losses.csv", "exploitability.csv"]
    {
        let (x, y) = (std::fs::read(straight.join(f)).unwrap(), std::fs::read(killed.join(f)).unwrap());
        assert!(x == y, "{f} differs between the straight and the killed-and-resumed run");
    }
    // Every opponent kind was met, on both sides.
    let metrics = std::fs::read_to_string(straight.join("metrics.csv")).unwrap();
    assert!(metrics.lines().next().unwrap().ends_with(",opponent"));
    for kind in [
        "learner",
        "evader:snapshot",
        "evader:random",
        "evader:greedy",
        "evader:optimal",
        "evader:best-response",
        "pursuers:best-response",
        "pursuers:optimal",
    ] {
        assert!(metrics.lines().any(|l| l.ends_with(&format!(",{kind}"))), "no game against {kind}");
    }
    // Exploitability every 70 episodes, with values in range.
    let exploit = std::fs::read_to_string(straight.join("exploitability.csv")).unwrap();
    let rows: Vec<Vec<f64>> =
        exploit.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    // (measured after the round that reaches each multiple of 70: 4 games step together)
    let at: Vec<u64> = rows.iter().map(|r| r[0] as u64).collect();
    assert_eq!(at.len(), 5, "{at:?}");
    for (k, &e) in at.iter().enumerate() {
        assert!((70 * (k as u64 + 1)..70 * (k as u64 + 1) + 4).contains(&e), "{at:?}");
    }
    for r in &rows {
        assert!((0.0..=1.0).contains(&r[1]) && (0.0..=1.0).contains(&r[3]), "{r:?}");
        assert!(r[2].is_nan() || r[2] >= 1.0, "no team beats V+ against its best response: {r:?}");
        assert!(r[4] <= 1.0 + 1e-9, "no evader outlasts V- against its best response: {r:?}");
    }
}

/// The teacher's term has a column of its own in `losses.csv`; the actor's loss is Eq. 16's.
#[test]
fn the_teachers_loss_is_logged_in_its_own_column() {
    use pursuit_marl::logs::LossRow;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("a");
    let mut t = fresh_league(&dir);
    run::train(&dir, &mut t, 150, 50, &json!({ "name": "league" }), |_, _, _| ControlFlow::Continue(()))
        .unwrap();
    let text = std::fs::read_to_string(dir.join("losses.csv")).unwrap();
    assert_eq!(text.lines().next(), Some(LossRow::header(true)));
    let rows = LossRow::read(&dir.join("losses.csv")).unwrap();
    assert!(!rows.is_empty());
    assert!(rows.iter().all(|r| r.teacher_loss.is_some_and(|l| l.is_finite() && l > 0.0)), "{rows:?}");
    // Without a teacher the file keeps the paper's four columns.
    let plain = tmp.path().join("b");
    let mut t = fresh(&plain);
    train_to(&plain, &mut t, 60);
    let rows = LossRow::read(&plain.join("losses.csv")).unwrap();
    assert!(rows.iter().all(|r| r.teacher_loss.is_none()));
    assert_eq!(
        std::fs::read_to_string(plain.join("losses.csv")).unwrap().lines().next(),
        Some(LossRow::HEADER)
    );
}

/// The league run of [`league_config`] killed at episode 230, whose checkpoint `damage` then
/// rewrites tensor by tensor; returns what resuming it says.
fn resume_damaged(damage: impl Fn(&str, &mut Vec<u8>)) -> String {
    use safetensors::tensor::{SafeTensors, TensorView};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("a");
    let mut t = fresh_league(&dir);
    run::train(&dir, &mut t, 400, 50, &json!({ "name": "league" }), |t, _, _| {
        if t.episodes >= 230 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    })
    .unwrap();
    drop(t);
    let path = run::checkpoint_path(&dir);
    let bytes = std::fs::read(&path).unwrap();
    let (_, meta) = SafeTensors::read_metadata(&bytes).unwrap();
    let st = SafeTensors::deserialize(&bytes).unwrap();
    let mut tensors: Vec<(String, safetensors::Dtype, Vec<usize>, Vec<u8>)> = st
        .tensors()
        .into_iter()
        .map(|(name, v)| (name, v.dtype(), v.shape().to_vec(), v.data().to_vec()))
        .collect();
    for (name, _, _, data) in &mut tensors {
        damage(name, data);
    }
    let views: Vec<(String, TensorView<'_>)> =
        tensors.iter().map(|(n, d, s, b)| (n.clone(), TensorView::new(*d, s.clone(), b).unwrap())).collect();
    std::fs::write(&path, safetensors::tensor::serialize(views, meta.metadata().clone()).unwrap()).unwrap();
    let (game, _) = setup();
    run::resume(&dir, game, league_config(), |_| Ok(()))
        .err()
        .expect("a damaged checkpoint is refused")
        .to_string()
}

/// A damaged byte among the league's decided moves is refused, not read as "stay" (issue 25,
/// item 4).
#[test]
fn a_damaged_pending_move_of_the_league_is_refused() {
    let err = resume_damaged(|name, data| {
        if name == "league.pending" {
            let at = data.iter().position(|&m| m != u8::MAX).expect("a decided move in the checkpoint");
            data[at] = 7;
        }
    });
    assert!(err.contains("league.pending holds 7"), "{err}");
}

/// A matchup whose fixed side has no player (a learner named as the fixed opponent) and a
/// replay code that is no state of the game are refused when the checkpoint is read, not a
/// panic in the first round.
#[test]
fn a_damaged_matchup_or_teacher_code_is_refused() {
    let err = resume_damaged(|name, data| {
        if name == "league.matchups" {
            // Game 0: the evader fixed, played by "the learner".
            data[0] = 2;
            data[1] = 0;
        }
    });
    assert!(err.contains("cannot build"), "{err}");
    let err = resume_damaged(|name, data| {
        if name == "replay.codes" {
            data[..4].copy_from_slice(&(i32::MAX - 1).to_le_bytes());
        }
    });
    assert!(err.contains("replay.codes[0]"), "{err}");
}
