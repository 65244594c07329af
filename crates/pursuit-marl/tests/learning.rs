//! Training lifts the pursuers' success against the greedy evader clearly above teams that know
//! nothing (standing still, moving at random, untrained actors), and training against the league with the exact solver as teacher gives pursuers that hold
//! against their exact best-response evader, where plain self-play's do not.

use pursuit_env::players::{GreedyEvader, GreedyPursuers, Policy, RandomPlayer};
use pursuit_env::{Game, GameConfig, Move, Side, State, simulate};
use pursuit_marl::config::{LeagueConfig, TrainConfig};
use pursuit_marl::exploitability::{Evaluator, Measurement};
use pursuit_marl::player::LearnedPlayer;
use pursuit_marl::trainer::Trainer;
use rand::RngCore;
use std::sync::Arc;

fn small() -> (pursuit_env::Game, TrainConfig) {
    let game = GameConfig { width: 6, height: 5, max_steps: 20, ..GameConfig::default() }.validate().unwrap();
    let config = TrainConfig {
        episodes: 1,
        n_envs: 16,
        hidden: 64,
        batch: 256,
        buffer: 50_000,
        warmup: 2_000,
        update_every: 32,
        ..TrainConfig::default()
    };
    (game, config)
}

/// Pursuers that never move: the floor every trained team must clear.
#[derive(Clone)]
struct StandStill;

impl Policy for StandStill {
    fn name(&self) -> String {
        "stand-still".into()
    }
    fn side(&self) -> Side {
        Side::Pursuers
    }
    fn act(&mut self, _: &Game, _: &State, _: &mut dyn RngCore, moves: &mut [Move]) {
        moves.fill(Move::Stay);
    }
    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
}

/// The share of `games` test games (seed 99) that `pursuers` win against the greedy evader.
fn success_vs_greedy(game: &Game, pursuers: &dyn Policy, games: usize) -> f64 {
    let records = simulate(game, pursuers, &GreedyEvader, games, 99, &|| {});
    records.iter().filter(|r| r.outcome.captured).count() as f64 / games as f64
}

fn learned(trainer: &Trainer) -> LearnedPlayer {
    let actors = Arc::new(trainer.agents.iter().map(|a| a.actor.clone()).collect::<Vec<_>>());
    LearnedPlayer::new("learned".into(), Side::Pursuers, actors)
}

#[test]
fn a_short_training_beats_the_trivial_teams_against_the_greedy_evader() {
    // The bar comes from teams that know nothing, measured here on the same test games: against
    // a random evader standing still already wins most games of this small grid, so the test
    // plays the greedy evader, which trivial teams lose to.
    let (game, _) = small();
    let still = success_vs_greedy(&game, &StandStill, 300);
    let random = success_vs_greedy(&game, &RandomPlayer::new(Side::Pursuers), 300);
    let greedy = success_vs_greedy(&game, &GreedyPursuers, 300);
    eprintln!("against the greedy evader: stand still {still:.3}, random {random:.3}, greedy {greedy:.3}");
    for seed in [1u64, 2, 3] {
        let (game, config) = small();
        let mut trainer = Trainer::new(game.clone(), config, seed).unwrap();
        let before = success_vs_greedy(&game, &learned(&trainer), 300);
        let t0 = std::time::Instant::now();
        while trainer.episodes < 2_500 {
            trainer.step().unwrap();
        }
        let after = success_vs_greedy(&game, &learned(&trainer), 300);
        eprintln!(
            "seed {seed}: {before:.3} -> {after:.3} in {:.1} s, {} updates",
            t0.elapsed().as_secs_f64(),
            trainer.updates
        );
        // Measured: stand still 0.00, random 0.16, untrained actors 0.03-0.17, the greedy
        // pursuers 1.00; trained 1.00 on each seed.
        let floor = still.max(random).max(before);
        assert!(
            after > floor + 0.5 && after >= 0.9 * greedy,
            "seed {seed}: {after} after training; trivial teams reach {floor}, the greedy pursuers {greedy}"
        );
    }
}

#[test]
fn the_same_seed_gives_identical_weights_with_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let (game, config) = small();
            let mut trainer = Trainer::new(game, config, 7).unwrap();
            while trainer.updates < 20 {
                trainer.step().unwrap();
            }
            trainer
                .agents
                .iter()
                .flat_map(|a| {
                    [a.actor.params.clone(), a.critic.params.clone(), a.target_critic.params.clone()]
                })
                .collect::<Vec<_>>()
        })
    };
    let (one, two) = (run(1), run(2));
    assert!(one == two, "weights differ between 1 and 2 threads");
    let (game, config) = small();
    let mut other = Trainer::new(game, config, 8).unwrap();
    while other.updates < 20 {
        other.step().unwrap();
    }
    assert_ne!(other.agents[0].actor.params, one[0], "another seed gives other weights");
}

#[test]
fn a_bad_hyperparameter_is_refused_with_its_rule() {
    let (game, mut config) = small();
    config.gamma = 1.5;
    let err = Trainer::new(game.clone(), config, 1).err().unwrap().to_string();
    assert!(err.contains("train.gamma") && err.contains("[0, 1]"), "{err}");
    let (_, mut config) = small();
    config.buffer = 10;
    let err = Trainer::new(game, config, 1).err().unwrap().to_string();
    assert!(err.contains("train.buffer"), "{err}");
    // A league that needs the exact solver, on a game it cannot solve (an open boundary).
    let (_, mut config) = small();
    config.league = LeagueConfig { enabled: true, ..LeagueConfig::default() };
    let free =
        GameConfig { boundary: pursuit_env::Boundary::Free, ..GameConfig::default() }.validate().unwrap();
    let err = Trainer::new(free.clone(), config.clone(), 1).err().unwrap().to_string();
    assert!(err.contains("train.league needs the exact solver") && err.contains("bounded"), "{err}");
    // Without the exact opponents and the teacher, the same league trains on that game.
    for w in [&mut config.league.evaders, &mut config.league.pursuers] {
        (w.optimal, w.best_response) = (0.0, 0.0);
    }
    assert!(Trainer::new(free, config, 1).is_ok());
}

/// The exploitability of a trainer's greedy actors on 300 fixed starts of its game.
fn exploitability(trainer: &Trainer) -> Measurement {
    let ev = Evaluator::new(&trainer.game, None, 300, 4242).expect("a bounded game is solved");
    let actors = Arc::new(trainer.agents.iter().map(|a| a.actor.clone()).collect::<Vec<_>>());
    ev.measure(&trainer.game, &actors, trainer.episodes).expect("a bounded game is measured")
}

#[test]
fn the_league_with_the_solver_as_teacher_gives_pursuers_that_beat_their_best_response() {
    use pursuit_env::players::GreedyPursuers;
    use pursuit_solver::best_response::BestResponseEvader;
    let (game, config) = small();
    // The bar comes from a scripted team on the same starts: the greedy pursuers against their
    // best-response evader.
    let ev = Evaluator::new(&game, None, 300, 4242).unwrap();
    let br = BestResponseEvader::new(&game, &GreedyPursuers).unwrap();
    let greedy = ev.starts().iter().filter(|s| br.capture_time(s, 0).is_some()).count() as f64 / 300.0;
    let train = |league: LeagueConfig| {
        let mut trainer = Trainer::new(game.clone(), TrainConfig { league, ..config.clone() }, 5).unwrap();
        while trainer.episodes < 6_000 {
            trainer.step().unwrap();
        }
        exploitability(&trainer)
    };
    let plain = train(LeagueConfig::default());
    let robust =
        train(LeagueConfig { enabled: true, teacher: 100.0, teacher_states: 256, ..LeagueConfig::default() });
    eprintln!("greedy pursuers vs best response: {greedy:.3}");
    eprintln!("plain self-play: {plain:?}");
    eprintln!("league and teacher: {robust:?}");
    // Measured: greedy pursuers 0.52 against their best response; after 6,000 episodes plain
    // self-play's pursuers 0.20 (time / V+ 1.64, evader 0.61 of V-), the league's with the
    // teacher 0.96 (1.09, evader 0.87 of V-). The bars leave a margin for other processors.
    let (r, p) = (&robust, &plain);
    assert!(
        r.pursuers_vs_best_response >= 0.9 && r.pursuers_vs_best_response > greedy + 0.2,
        "robust pursuers {} vs best response (greedy pursuers {greedy})",
        r.pursuers_vs_best_response
    );
    assert!(r.pursuers_time_over_v_upper <= 1.2, "{r:?}");
    assert!(r.evader_time_over_v_lower >= 0.8, "robust evader against its best response: {r:?}");
    assert!(
        r.pursuers_vs_best_response > p.pursuers_vs_best_response + 0.3
            && r.evader_time_over_v_lower > p.evader_time_over_v_lower + 0.1,
        "the league must do better than plain self-play: {p:?} against {r:?}"
    );
}

/// With only snapshots weighted, the league has no opponent before its first snapshot: the
/// learners play each other, and every game says so (issue 25, item 3: they fell through to a
/// best response of weight 0, or to the learner playing both sides under its name).
#[test]
fn a_league_with_no_weighted_opponent_available_plays_the_learners() {
    use pursuit_marl::config::OpponentWeights;
    use pursuit_marl::league::Opponent;
    let (game, config) = small();
    let only = OpponentWeights {
        learner: 0.0,
        snapshot: 1.0,
        random: 0.0,
        greedy: 0.0,
        optimal: 0.0,
        best_response: 0.0,
    };
    let league = LeagueConfig {
        enabled: true,
        evaders: only.clone(),
        pursuers: only,
        snapshot_every: 1_000_000,
        ..LeagueConfig::default()
    };
    let mut trainer = Trainer::new(game, TrainConfig { league, ..config }, 3).unwrap();
    for _ in 0..20 {
        let round = trainer.step().unwrap();
        for ep in round.episodes {
            assert_eq!(ep.matchup.opponent, Opponent::Learner, "{:?}", ep.matchup);
            assert_eq!(ep.matchup.fixed, None);
        }
    }
    assert!(trainer.league.as_ref().unwrap().matchups.iter().all(|m| m.fixed.is_none()));
}

/// Every snapshot index the settings allow has its own code, and one more is refused (issue
/// 25, item 4: `16 + k as u8` wrapped for k >= 240 while 256 snapshots were accepted).
#[test]
fn every_snapshot_the_league_may_keep_has_its_own_code() {
    use pursuit_marl::league::{MAX_SNAPSHOTS, Opponent};
    let mut codes = std::collections::BTreeSet::new();
    for k in 0..MAX_SNAPSHOTS {
        let c = Opponent::Snapshot(k).code();
        assert_eq!(Opponent::from_code(c), Some(Opponent::Snapshot(k)));
        assert!(codes.insert(c));
    }
    let (_, config) = small();
    let league = LeagueConfig { snapshots: MAX_SNAPSHOTS + 1, ..LeagueConfig::default() };
    let err = TrainConfig { league, ..config.clone() }.check().unwrap_err().to_string();
    assert_eq!(
        err,
        format!("train.league.snapshots must be 1 to {MAX_SNAPSHOTS} (got {})", MAX_SNAPSHOTS + 1)
    );
    let league = LeagueConfig { snapshots: 0, ..LeagueConfig::default() };
    let err = TrainConfig { league, ..config }.check().unwrap_err().to_string();
    assert!(err.contains("must be 1 to"), "a zero is refused with the range, not the upper limit: {err}");
}

/// Exploitability during training is `pursuit exploit`'s computation: the learned pursuers'
/// success against their best response is the share of starts the best response's table says
/// they capture, and a game with no exact solution is an error, not an empty measurement
/// (issue 25, item 3).
#[test]
fn exploitability_during_training_agrees_with_the_best_responses_tables() {
    use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
    let (game, config) = small();
    let mut trainer = Trainer::new(game.clone(), config, 9).unwrap();
    while trainer.episodes < 300 {
        trainer.step().unwrap();
    }
    let m = exploitability(&trainer);
    let ev = Evaluator::new(&game, None, 300, 4242).unwrap();
    let actors = Arc::new(trainer.agents.iter().map(|a| a.actor.clone()).collect::<Vec<_>>());
    let p = LearnedPlayer::new("learner".into(), pursuit_env::Side::Pursuers, Arc::clone(&actors));
    let e = LearnedPlayer::new("learner".into(), pursuit_env::Side::Evader, Arc::clone(&actors));
    let br_e = BestResponseEvader::new(&game, &p).unwrap();
    let caught = ev.starts().iter().filter(|s| br_e.capture_time(s, 0).is_some()).count();
    assert_eq!(m.pursuers_vs_best_response, caught as f64 / 300.0);
    let solution = pursuit_solver::solve(&game).unwrap();
    let br_p = BestResponsePursuers::new(&game, &e).unwrap();
    let ratios: Vec<f64> = ev
        .starts()
        .iter()
        .filter_map(|s| {
            let v = solution.value(s).1;
            br_p.capture_time(s, 0)
                .filter(|_| v != pursuit_solver::UNREACHABLE && v > 0)
                .map(|t| f64::from(t) / f64::from(v))
        })
        .collect();
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!((m.evader_time_over_v_lower - mean).abs() < 1e-12, "{} vs {mean}", m.evader_time_over_v_lower);
    let free =
        GameConfig { boundary: pursuit_env::Boundary::Free, ..game.config().clone() }.validate().unwrap();
    let err =
        Evaluator::new(&free, None, 10, 1).err().expect("no exact solver for a free boundary").to_string();
    assert!(err.contains("free"), "{err}");
}

/// Three pursuers end to end: the league meets the exact best responses to the learners of a
/// three-pursuer team (every ordered state tabulated, one level a state), the
/// solver teaches every actor, and exploitability during training is the best responses'
/// own computation.
#[test]
fn three_pursuers_train_in_the_league_with_the_solver_teaching_and_are_measured_on_both_sides() {
    use pursuit_marl::league::Opponent;
    use pursuit_solver::best_response::BestResponseEvader;
    let game = GameConfig { width: 5, height: 4, n_pursuers: 3, max_steps: 15, ..GameConfig::default() }
        .validate()
        .unwrap();
    let (_, base) = small();
    let league = LeagueConfig {
        enabled: true,
        teacher: 100.0,
        teacher_states: 128,
        best_response_every: 500,
        ..LeagueConfig::default()
    };
    let config = TrainConfig { league, ..base };
    config.check_for(&game).unwrap();
    let mut trainer = Trainer::new(game.clone(), config, 11).unwrap();
    let mut best_response_games = 0;
    while trainer.episodes < 1_500 {
        let round = trainer.step().unwrap();
        best_response_games +=
            round.episodes.iter().filter(|e| e.matchup.opponent == Opponent::BestResponse).count();
    }
    assert!(best_response_games > 0, "the league's best responses played");
    let m = exploitability(&trainer);
    let ev = Evaluator::new(&game, None, 300, 4242).unwrap();
    let actors = Arc::new(trainer.agents.iter().map(|a| a.actor.clone()).collect::<Vec<_>>());
    let p = LearnedPlayer::new("learner".into(), pursuit_env::Side::Pursuers, actors);
    let br_e = BestResponseEvader::new(&game, &p).unwrap();
    let caught = ev.starts().iter().filter(|s| br_e.capture_time(s, 0).is_some()).count();
    assert_eq!(m.pursuers_vs_best_response, caught as f64 / 300.0);
    assert!(m.evader_time_over_v_lower.is_finite() && m.evader_time_over_v_lower > 0.0, "{m:?}");
}
