//! The league's learned oracle (`train.league.oracle`): on a bounded game it answers the
//! learners about as well as the exact best response it stands in for; on an open boundary,
//! where no exact one exists, a league run killed and resumed ends with the bytes of one never
//! interrupted; its settings are checked at the edge.

use pursuit_env::seed::{Stream, game_seed, stream_rng};
use pursuit_env::{Boundary, Game, GameConfig, Pos, Side};
use pursuit_marl::config::{LeagueConfig, OpponentWeights, Oracle, TrainConfig};
use pursuit_marl::learned_br::{BrConfig, LearnedBestResponse};
use pursuit_marl::player::LearnedPlayer;
use pursuit_marl::run;
use pursuit_marl::trainer::Trainer;
use pursuit_solver::exploit::{Bound, evader_against, exploit, exploit_evader, pursuers_against};
use serde_json::json;
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::Arc;

fn starts(game: &Game, n: u64) -> (Vec<Vec<Pos>>, Vec<u64>) {
    let seeds: Vec<u64> = (0..n).map(|g| game_seed(78, g)).collect();
    let starts = seeds.iter().map(|&s| game.reset(&mut stream_rng(s, Stream::Start)).positions).collect();
    (starts, seeds)
}

/// A small trainer (the resume tests' sizes) with a league of learners and best responses
/// only, whose best responses are `oracle`'s, learned with `learned_br`.
fn league_config(oracle: Oracle, learned_br: BrConfig, best_response_every: u64) -> TrainConfig {
    let weights = OpponentWeights {
        learner: 1.0,
        snapshot: 0.0,
        random: 0.0,
        greedy: 0.0,
        optimal: 0.0,
        best_response: 1.0,
    };
    TrainConfig {
        n_envs: 4,
        hidden: 16,
        batch: 64,
        buffer: 3_000,
        warmup: 256,
        update_every: 16,
        checkpoint_every: 50,
        league: LeagueConfig {
            enabled: true,
            best_response_every,
            evaders: weights.clone(),
            pursuers: weights,
            oracle,
            learned_br,
            ..Default::default()
        },
        ..TrainConfig::default()
    }
}

/// On 5 x 5, where the exact best response exists, the league's learned evader (forced with
/// `oracle = "learned"`) against the pursuers it answers escapes from about as many starts as
/// the exact one. A learner that did not train (or did not keep what it learned) would not.
#[test]
fn the_learned_oracle_answers_the_learners_about_as_the_exact_best_response_does() {
    let game = GameConfig { width: 5, height: 5, max_steps: 30, ..GameConfig::default() }.validate().unwrap();
    let learned_br = BrConfig { episodes: 6_000, ..LeagueConfig::default_learned_br() };
    let config = league_config(Oracle::Learned, learned_br.clone(), 1_000);
    // The first best responses are trained when the trainer is built, against its initial actors.
    let trainer = Trainer::new(game.clone(), config, 3).unwrap();
    let league = trainer.league.as_ref().unwrap();
    assert!(league.learned_oracle());
    let [evader_q, _] = league.learned_q.clone().expect("the learned oracle trained its best responses");
    let actors = league.best_response_of.clone().unwrap();
    let pursuers = LearnedPlayer::new("initial".into(), Side::Pursuers, Arc::clone(&actors));
    let evader =
        LearnedBestResponse::new("oracle".into(), Side::Evader, evader_q, &pursuers, &game, &learned_br);
    let solution = Arc::new(pursuit_solver::solve(&game).unwrap());
    let (starts, seeds) = starts(&game, 300);
    let (exact, _) = exploit(&game, &solution, &pursuers, &starts, &seeds).unwrap();
    let learned =
        pursuers_against(&game, None, &pursuers, &evader, Bound::LowerBound, &starts, &seeds, &mut |_| {});
    let (x, l) = (1.0 - exact.success_rate, 1.0 - learned.success_rate);
    eprintln!("escapes from the initial pursuers: exact {x:.3}, the league's learned oracle {l:.3}");
    assert!(x >= 0.2, "the initial pursuers must leave escapes: {x}");
    assert!(
        l >= x - 0.05,
        "the oracle's evader escapes from {l:.3} of the starts, the exact one from {x:.3}"
    );
    // The pursuers' side, the sharper one: an untrained team rarely captures at all.
    let [_, pursuers_q] = league.learned_q.clone().unwrap();
    let evader = LearnedPlayer::new("initial".into(), Side::Evader, Arc::clone(&actors));
    let team =
        LearnedBestResponse::new("oracle".into(), Side::Pursuers, pursuers_q, &evader, &game, &learned_br);
    let (exact, _) = exploit_evader(&game, &solution, &evader, &starts, &seeds).unwrap();
    let learned = evader_against(
        &game,
        Some(&solution),
        &evader,
        &team,
        Bound::LowerBound,
        &starts,
        &seeds,
        &mut |_| {},
    );
    let (x, l) = (exact.ratio_to_v_lower.unwrap().mean, learned.ratio_to_v_lower.unwrap().mean);
    eprintln!(
        "the initial evader captured by the exact best response in {x:.3} x V-, by the oracle's in {l:.3} x V- ({} of {} starts)",
        learned.captured, learned.games
    );
    assert_eq!(learned.captured, learned.games, "the oracle's pursuers capture from every start");
    assert!(l <= 1.15 * x, "capture time over V-: the oracle's {l:.3}, the exact {x:.3}");
}

/// The free-boundary game of the resume tests' size: the exact solver cannot tabulate it.
fn open_game() -> Game {
    GameConfig { width: 5, height: 4, max_steps: 15, boundary: Boundary::Free, ..GameConfig::default() }
        .validate()
        .unwrap()
}

/// A tiny oracle: a few hundred episodes per recomputation.
fn tiny_oracle() -> TrainConfig {
    let learned_br = BrConfig {
        episodes: 120,
        hidden: vec![16],
        batch: 32,
        buffer: 1_600,
        learning_starts: 64,
        ..LeagueConfig::default_learned_br()
    };
    league_config(Oracle::Auto, learned_br, 60)
}

#[test]
fn a_league_on_an_open_boundary_learns_its_best_responses_and_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (straight, killed) = (tmp.path().join("a"), tmp.path().join("b"));
    let user = json!({ "name": "oracle" });
    let fresh = |dir: &Path| {
        std::fs::create_dir_all(dir).unwrap();
        let t = Trainer::new(open_game(), tiny_oracle(), 21).unwrap();
        run::start(dir, &t, &user).unwrap();
        t
    };
    let mut t = fresh(&straight);
    assert!(t.league.as_ref().unwrap().learned_oracle(), "auto learns where the solver cannot tabulate");
    run::train(&straight, &mut t, 300, 50, &user, |_, _, _| ControlFlow::Continue(())).unwrap();
    let q_at_end = t.league.as_ref().unwrap().learned_q.clone().unwrap();
    // Killed between checkpoints, after several recomputations, with games against the
    // learned best responses in progress.
    let mut t = fresh(&killed);
    run::train(&killed, &mut t, 300, 50, &user, |t, _, _| {
        if t.episodes >= 190 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    })
    .unwrap();
    drop(t);
    let (mut t, _) = run::resume(&killed, open_game(), tiny_oracle(), |_| Ok(())).unwrap();
    assert!((150..190).contains(&t.episodes), "resumed from the checkpoint at 150, got {}", t.episodes);
    run::train(&killed, &mut t, 300, 50, &user, |_, _, _| ControlFlow::Continue(())).unwrap();
    for f in ["weights.safetensors", "checkpoint.safetensors", "metrics.csv", "losses.csv"] {
        let (x, y) = (std::fs::read(straight.join(f)).unwrap(), std::fs::read(killed.join(f)).unwrap());
        assert!(x == y, "{f} differs between the straight and the killed-and-resumed run");
    }
    let resumed_q = t.league.as_ref().unwrap().learned_q.clone().unwrap();
    assert!(resumed_q[0].params == q_at_end[0].params && resumed_q[1].params == q_at_end[1].params);
    // Both sides met the learned best responses.
    let metrics = std::fs::read_to_string(straight.join("metrics.csv")).unwrap();
    for kind in ["evader:best-response", "pursuers:best-response"] {
        assert!(metrics.lines().any(|l| l.ends_with(&format!(",{kind}"))), "no game against {kind}");
    }
    // The checkpoint's networks must fit the settings: other layers are refused, by name.
    let mut other = tiny_oracle();
    other.league.learned_br.hidden = vec![8];
    let text = run::resume(&killed, open_game(), other, |_| Ok(())).err().unwrap().to_string();
    assert!(text.contains("learned_br"), "{text}");
}

#[test]
fn the_oracles_settings_are_checked_at_the_edge() {
    let parse = |text: &str| toml::from_str::<TrainConfig>(text);
    // A table that names one field keeps the league's other defaults, not the learned best
    // response's own.
    let c = parse("[league]\noracle = \"learned\"\n[league.learned_br]\nepisodes = 700\n").unwrap();
    assert_eq!(c.league.oracle, Oracle::Learned);
    assert_eq!(c.league.learned_br, BrConfig { episodes: 700, ..LeagueConfig::default_learned_br() });
    assert_eq!(parse("").unwrap().league.learned_br, LeagueConfig::default_learned_br());
    // Written only when not the default (a run's config.json keeps its old bytes), and read
    // back as written.
    let plain = serde_json::to_value(TrainConfig::default()).unwrap();
    assert!(plain["league"].get("oracle").is_none() && plain["league"].get("learned_br").is_none());
    let written = serde_json::to_value(&c).unwrap();
    assert_eq!(written["league"]["oracle"], "learned");
    assert_eq!(serde_json::from_value::<TrainConfig>(written).unwrap(), c);
    // An unknown field, a bad value and a time budget are refused naming the field.
    let e = parse("[league.learned_br]\nepisdes = 700\n").unwrap_err().to_string();
    assert!(e.contains("episdes"), "{e}");
    let bad = |text: &str| parse(text).unwrap().check().unwrap_err().to_string();
    let e = bad("[league.learned_br]\nlr = -1.0\n");
    assert!(e.starts_with("train.league.learned_br.lr"), "{e}");
    let e = bad("[league.learned_br]\nseconds = 30.0\n");
    assert!(e.starts_with("train.league.learned_br.seconds"), "{e}");
    // The exact oracle where the solver cannot tabulate the game, and the teacher there.
    let mut exact = tiny_oracle();
    exact.league.oracle = Oracle::Exact;
    let e = exact.check_for(&open_game()).unwrap_err().to_string();
    assert!(e.contains("train.league needs the exact solver"), "{e}");
    let mut teacher = tiny_oracle();
    teacher.league.teacher = 1.0;
    assert!(teacher.check_for(&open_game()).unwrap_err().to_string().contains("exact solver"));
    // The learned oracle's learners count in the memory check.
    let mut huge = tiny_oracle();
    huge.league.learned_br.buffer = 10_000_000;
    huge.league.learned_br.learning_starts = 64;
    let parts = huge.memory_parts(&open_game());
    assert!(parts.iter().any(|p| p.what.contains("learned oracle") && p.bytes > 10_000_000 * 8));
}

/// Each recomputation starts from the last one's Q-network (PSRO's warm start): with a
/// learning rate too small to move the weights, the next networks are the last ones, where a
/// fresh start from the new seed would give others.
#[test]
fn each_recomputation_is_warm_started_from_the_last() {
    let mut config = tiny_oracle();
    config.league.learned_br.lr = 1e-12;
    let game = open_game();
    let mut t = Trainer::new(game.clone(), config, 5).unwrap();
    let league = t.league.as_mut().unwrap();
    let first = league.learned_q.clone().unwrap();
    let actors = league.best_response_of.clone().unwrap();
    league.set_best_responses(&game, actors).unwrap();
    let next = league.learned_q.clone().unwrap();
    for (a, b) in first.iter().zip(&next) {
        let far = a.params.iter().zip(&b.params).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(far < 1e-4, "the next network moved {far} from the last one");
    }
}
