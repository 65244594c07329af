//! The learned best response against the exact one on a small bounded game, its resume, and
//! its label.

use pursuit_env::play::play_from;
use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::seed::{Stream, game_seed, stream_rng};
use pursuit_env::{Game, GameConfig, Policy, Pos, Side};
use pursuit_marl::learned_br::{self, BrConfig, BrError, Keep, LearnedBestResponse};
use pursuit_marl::mlp::Mlp;
use pursuit_solver::exploit::{Bound, evader_against, exploit, exploit_evader, pursuers_against};
use std::sync::Arc;

/// 5 x 5, two pursuers, 30 rounds: greedy pursuers let the exact best-response evader escape
/// from about half the starts, so the calibration's 2-point target applies.
fn game() -> Game {
    GameConfig { width: 5, height: 5, max_steps: 30, ..GameConfig::default() }.validate().unwrap()
}

fn starts(game: &Game, n: u64) -> (Vec<Vec<Pos>>, Vec<u64>) {
    let seeds: Vec<u64> = (0..n).map(|g| game_seed(77, g)).collect();
    let starts = seeds.iter().map(|&s| game.reset(&mut stream_rng(s, Stream::Start)).positions).collect();
    (starts, seeds)
}

/// The learner alone (no lookahead, no shaping), on a small budget. The shaping is the
/// default for the strong evaders a lookahead plays against (R1's: without it the learned
/// pursuers let it escape from 83.2% of the starts); here, where the greedy evader is caught
/// in a few rounds and the network alone decides, it costs a little (capture time over V-
/// 1.039 with it, 1.005 without, the exact 0.963).
fn config() -> BrConfig {
    BrConfig {
        episodes: 15_000,
        lookahead: 0,
        lookahead_pursuers: 0,
        shaping_pursuers: 0.0,
        seed: 5,
        ..BrConfig::default()
    }
}

/// The game's exact solution and 500 starts.
fn setup() -> (Game, Arc<pursuit_solver::Solution>, Vec<Vec<Pos>>, Vec<u64>) {
    let game = game();
    let solution = Arc::new(pursuit_solver::solve(&game).unwrap());
    let (starts, seeds) = starts(&game, 500);
    (game, solution, starts, seeds)
}

/// The evader answering greedy pursuers (the two sides are two tests, so they run side by
/// side).
#[test]
fn the_learned_best_response_comes_within_the_targets_of_the_exact_one() {
    let (game, solution, starts, seeds) = setup();
    let (exact, _) = exploit(&game, &solution, &GreedyPursuers, &starts, &seeds).unwrap();
    let t0 = std::time::Instant::now();
    let (evader, record) = learned_br::train(
        &game,
        Side::Evader,
        &GreedyPursuers,
        &config(),
        "learned".into(),
        None,
        &mut |_| true,
    )
    .unwrap();
    let seconds = t0.elapsed().as_secs_f64();
    let learned = pursuers_against(
        &game,
        Some(&solution),
        &GreedyPursuers,
        &evader,
        Bound::LowerBound,
        &starts,
        &seeds,
        &mut |_| {},
    );
    let (escape_exact, escape_learned) = (1.0 - exact.success_rate, 1.0 - learned.success_rate);
    eprintln!(
        "evader: exact escapes {escape_exact:.3}, learned {escape_learned:.3} ({} episodes, {} updates, {seconds:.1} s)",
        record.episodes, record.updates
    );
    assert!(escape_exact >= 0.2, "the game must leave the exact evader escapes: {escape_exact}");
    assert!(
        (escape_exact - escape_learned).abs() <= 0.02,
        "the learned evader escapes from {escape_learned:.3} of the starts, the exact one from {escape_exact:.3}"
    );
    // A lower bound: never more than the exact best response, start by start.
    for (e, l) in exact.starts.iter().zip(&learned.starts) {
        if e.capture_steps.is_some() {
            assert!(l.capture_steps.is_some_and(|c| c <= e.capture_steps.unwrap()), "start {}", e.game);
        }
    }
}

/// The pursuers answering the greedy evader.
#[test]
fn the_learned_best_response_pursuers_come_within_the_targets_of_the_exact_ones() {
    let (game, solution, starts, seeds) = setup();
    let (exact, _) = exploit_evader(&game, &solution, &GreedyEvader, &starts, &seeds).unwrap();
    let (pursuers, _) = learned_br::train(
        &game,
        Side::Pursuers,
        &GreedyEvader,
        &config(),
        "learned".into(),
        None,
        &mut |_| true,
    )
    .unwrap();
    let learned = evader_against(
        &game,
        Some(&solution),
        &GreedyEvader,
        &pursuers,
        Bound::LowerBound,
        &starts,
        &seeds,
        &mut |_| {},
    );
    let (e, l) = (exact.ratio_to_v_lower.unwrap().mean, learned.ratio_to_v_lower.unwrap().mean);
    eprintln!("pursuers: exact capture time / V- {e:.3}, learned {l:.3}");
    assert_eq!(learned.captured, learned.games, "the learned pursuers capture from every start");
    assert!((l - e).abs() <= 0.05 * e, "capture time over V-: learned {l:.3}, exact {e:.3}");
}

/// The pursuers' Q-network of `config` with every weight 0: all its values are equal.
fn flat_network(game: &Game, config: &BrConfig) -> Arc<Mlp> {
    let sizes = config.q_sizes(game, Side::Pursuers).unwrap();
    let params: usize = sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
    Arc::new(Mlp::from_params(&sizes, vec![0.0; params]).unwrap())
}

/// A Q-network whose values are all equal: without memory its player makes its first joint
/// move (both pursuers stay) in every state, and against the greedy evader, which settles
/// where it is safest, the game cycles to the round limit. The pursuers' player never goes back
/// to positions it has played from while another move leads elsewhere, so no state of its games
/// repeats; going on to new positions, it meets the evader in about half of them.
#[test]
fn the_learned_pursuers_never_go_back_to_a_position_while_another_move_leads_on() {
    let game = game();
    let config = config();
    let flat = flat_network(&game, &config);
    let player = LearnedBestResponse::new("flat".into(), Side::Pursuers, flat, &GreedyEvader, &game, &config);
    assert!(!player.is_deterministic(), "the pursuers' player has memory");
    let (starts, seeds) = starts(&game, 40);
    let (mut cycled_without, mut captured) = (0, 0);
    let n = game.n_agents();
    for (start, &seed) in starts.iter().zip(&seeds) {
        let state = game.state_at(start.clone()).unwrap();
        let record = play_from(&game, state.clone(), player.fresh().as_mut(), &mut GreedyEvader, seed);
        let states: Vec<&[Pos]> = record.positions.chunks_exact(n).collect();
        let distinct: std::collections::HashSet<&[Pos]> = states.iter().copied().collect();
        assert_eq!(distinct.len(), states.len(), "a state repeats in the game from start {start:?}");
        captured += usize::from(record.outcome.captured);
        // The same values without the memory: both pursuers stay, round after round.
        let mut state = state;
        let mut moves = vec![pursuit_env::Move::Stay; n];
        let mut seen = std::collections::HashSet::new();
        while !state.status.is_done() && seen.insert(state.positions.clone()) {
            GreedyEvader.act(
                &game,
                &state,
                &mut pursuit_env::seed::stream_rng(seed, Stream::Evader),
                &mut moves[n - 1..],
            );
            game.step(&mut state, &moves);
        }
        cycled_without += usize::from(!state.status.is_done());
    }
    eprintln!("without the memory {cycled_without} of 40 games cycle; with it {captured} end in a capture");
    assert!(cycled_without >= 30, "without the memory {cycled_without} of 40 games cycle");
    assert!(captured >= 10, "with it {captured} of 40 games end in a capture");
}

/// With a network whose values are all equal, the pursuers' lookahead is a breadth-first search
/// for the shortest capture: with the widest beam (4,000 states for 25 joint moves) and as many
/// rounds as the longest capture takes, it captures the greedy evader exactly when the exact
/// best response does, from every start (with a beam of 1 it does not).
#[test]
fn a_flat_network_with_a_whole_beam_captures_in_the_exact_best_response_time() {
    let game = game();
    let solution = Arc::new(pursuit_solver::solve(&game).unwrap());
    let (starts, seeds) = starts(&game, 40);
    let (exact, _) = exploit_evader(&game, &solution, &GreedyEvader, &starts, &seeds).unwrap();
    let longest = exact.starts.iter().filter_map(|s| s.capture_steps).max().unwrap();
    let config = BrConfig {
        hidden: vec![4],
        lookahead_pursuers: longest,
        beam_pursuers: learned_br::MAX_BEAM,
        ..config()
    };
    let flat = flat_network(&game, &config);
    let player = LearnedBestResponse::new("flat".into(), Side::Pursuers, flat, &GreedyEvader, &game, &config);
    let learned = evader_against(
        &game,
        Some(&solution),
        &GreedyEvader,
        &player,
        Bound::LowerBound,
        &starts,
        &seeds,
        &mut |_| {},
    );
    assert_eq!(exact.captured, exact.games, "the exact pursuers capture from every start");
    for (e, l) in exact.starts.iter().zip(&learned.starts) {
        assert_eq!(l.capture_steps, e.capture_steps, "start {}: searched against exact", e.game);
    }
}

#[test]
fn a_killed_learned_best_response_resumes_to_the_same_bytes() {
    let game = game();
    let config = BrConfig { episodes: 600, checkpoint_every: 200, ..config() };
    let dir = tempfile::tempdir().unwrap();
    let train = |path: Option<&std::path::Path>, stop_at: Option<u64>| {
        learned_br::train(
            &game,
            Side::Evader,
            &GreedyPursuers,
            &config,
            "learned".into(),
            path.map(|path| Keep { path }),
            &mut |n| stop_at.is_none_or(|s| n < s),
        )
    };
    let (straight, record) = train(None, None).unwrap();
    let path = dir.path().join("br.safetensors");
    // Killed between the checkpoints at 200 and 400 episodes, then run again.
    assert!(matches!(train(Some(&path), Some(300)), Err(BrError::Interrupted(n)) if n >= 300));
    let (resumed, again) = train(Some(&path), None).unwrap();
    assert_eq!(straight.network().params, resumed.network().params, "the same weights");
    assert_eq!(
        (record.episodes, record.updates, record.env_steps),
        (again.episodes, again.updates, again.env_steps)
    );
    // A finished one is reused as it is, whatever the pursuers' shaping (not the evader's
    // setting); another opponent is refused.
    let (reused, _) = train(Some(&path), None).unwrap();
    assert_eq!(reused.network().params, straight.network().params);
    let shaped = BrConfig { shaping_pursuers: 0.5, ..config.clone() };
    let (reused, _) = learned_br::train(
        &game,
        Side::Evader,
        &GreedyPursuers,
        &shaped,
        "x".into(),
        Some(Keep { path: &path }),
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(reused.network().params, straight.network().params, "the evader's file serves any shaping");
    let other = learned_br::train(
        &game,
        Side::Evader,
        &pursuit_solver::players::OptimalPursuers::new(Arc::new(pursuit_solver::solve(&game).unwrap())),
        &config,
        "learned".into(),
        Some(Keep { path: &path }),
        &mut |_| true,
    );
    assert!(matches!(other, Err(BrError::Checkpoint(_))), "another opponent");
    // Other settings are refused, by field.
    let changed = BrConfig { lr: 5e-4, ..config.clone() };
    let e = learned_br::train(
        &game,
        Side::Evader,
        &GreedyPursuers,
        &changed,
        "learned".into(),
        Some(Keep { path: &path }),
        &mut |_| true,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("learned_br.lr is 0.001") && !e.to_string().contains('\n'), "{e}");
}

#[test]
fn random_opponents_and_bad_budgets_are_refused_in_one_line() {
    let game = game();
    let random = pursuit_env::players::RandomPlayer::new(Side::Pursuers);
    let e = learned_br::train(&game, Side::Evader, &random, &config(), "x".into(), None, &mut |_| true)
        .err()
        .unwrap();
    assert!(e.to_string().contains("not deterministic") && !e.to_string().contains('\n'), "{e}");
    let e =
        learned_br::train(&game, Side::Pursuers, &GreedyPursuers, &config(), "x".into(), None, &mut |_| true)
            .err()
            .unwrap();
    assert!(e.to_string().contains("plays the pursuers"), "{e}");
    for bad in [BrConfig { episodes: 0, ..config() }, BrConfig { lr: f32::NAN, ..config() }] {
        let e =
            learned_br::train(&game, Side::Evader, &GreedyPursuers, &bad, "x".into(), None, &mut |_| true)
                .err()
                .unwrap();
        assert!(e.to_string().starts_with("learned_br."), "{e}");
    }
    // The label survives the file: parsed back, the report is a lower bound.
    let (starts, seeds) = starts(&game, 20);
    let (evader, record) = learned_br::train(
        &game,
        Side::Evader,
        &GreedyPursuers,
        &BrConfig { episodes: 50, learning_starts: 500, ..config() },
        "x".into(),
        None,
        &mut |_| true,
    )
    .unwrap();
    let mut report = pursuers_against(
        &game,
        None,
        &GreedyPursuers,
        &evader,
        Bound::LowerBound,
        &starts,
        &seeds,
        &mut |_| {},
    );
    report.learned = Some(record);
    let back: pursuit_solver::exploit::ExploitReport =
        serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
    assert!(back.bound.is_lower_bound() && back.learned.is_some());
    assert!(back.starts.iter().all(|s| s.v_upper.is_none()), "no exact values without a solution");
}
