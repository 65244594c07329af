//! The scripted players of SPEC section 2.

use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::{GameConfig, Move, Pos, Rect, State, Status};

fn state(positions: &[(i32, i32)]) -> State {
    State {
        positions: positions.iter().map(|&(x, y)| Pos::new(x, y)).collect(),
        t: 0,
        status: Status::Running,
    }
}

#[test]
fn a_greedy_pursuer_steps_to_reduce_the_distance_along_the_larger_gap() {
    let game = GameConfig::default().validate().unwrap();
    // pursuer_0 at (1, 1), evader at (6, 3): x gap 5 > y gap 2, so right.
    let s = state(&[(1, 1), (9, 9), (6, 3)]);
    assert_eq!(GreedyPursuers::choose(&game, &s, 0), Move::Right);
    // pursuer_1 at (9, 9): y gap 6 > x gap 3, so down.
    assert_eq!(GreedyPursuers::choose(&game, &s, 1), Move::Down);
}

#[test]
fn a_greedy_pursuer_blocked_by_an_obstacle_waits_rather_than_backing_off() {
    let game =
        GameConfig { obstacles: vec![Rect::new(2, 1, 1, 1)], ..GameConfig::default() }.validate().unwrap();
    // pursuer_0 at (1, 1), evader at (6, 1): right is blocked and every other move increases the
    // distance, so one-step greed stays (a known limit of the greedy baseline, which the learned
    // and exact players do not share).
    let s = state(&[(1, 1), (9, 9), (6, 1)]);
    assert_eq!(GreedyPursuers::choose(&game, &s, 0), Move::Stay);
    // With the evader diagonal, it takes the free axis.
    let s = state(&[(1, 1), (9, 9), (6, 4)]);
    assert_eq!(GreedyPursuers::choose(&game, &s, 0), Move::Up);
}

#[test]
fn the_greedy_evader_maximises_the_distance_to_the_nearest_pursuer() {
    let game = GameConfig::default().validate().unwrap();
    // Pursuers left and below: the evader goes up or right, and right also gains on pursuer_1.
    let s = state(&[(2, 5), (5, 2), (5, 5)]);
    let m = GreedyEvader::choose(&game, &s);
    let e = game.moved_agent(2, Pos::new(5, 5), m);
    let nearest = |q: Pos| s.pursuers().iter().map(|p| p.l1(q)).min().unwrap();
    for alt in Move::PLANE {
        assert!(nearest(e) >= nearest(game.moved_agent(2, Pos::new(5, 5), alt)), "{m} vs {alt}");
    }
    assert!(m == Move::Up || m == Move::Right);
}

#[test]
fn greedy_players_are_deterministic() {
    use pursuit_env::Policy;
    assert!(GreedyPursuers.is_deterministic() && GreedyEvader.is_deterministic());
    // From a fixed start, the games of different seeds are one game: the random stream is
    // never read.
    let game = GameConfig {
        start: Some(pursuit_env::StartConfig::new([[0, 0], [9, 1]], [5, 7])),
        ..GameConfig::default()
    }
    .validate()
    .unwrap();
    let a = pursuit_env::play(&game, &mut GreedyPursuers, &mut GreedyEvader, 11);
    let b = pursuit_env::play(&game, &mut GreedyPursuers, &mut GreedyEvader, 12);
    assert_eq!(
        (a.positions, a.moves, a.outcome),
        (b.positions, b.moves, b.outcome),
        "another seed changed the game"
    );
    // And every move of random games is the function of the state alone: a fresh player asked
    // at any recorded state, out of its game's order, chooses the recorded move.
    let game = GameConfig::default().validate().unwrap();
    let records = pursuit_env::simulate(&game, &GreedyPursuers, &GreedyEvader, 50, 3, &|| {});
    let n = game.n_agents();
    for r in &records {
        for t in (0..r.outcome.steps as usize).rev() {
            let positions = r.positions_at(t).to_vec();
            let s = State { positions, t: t as u32, status: Status::Running };
            assert_eq!(GreedyEvader::choose(&game, &s), r.moves_at(t)[n - 1], "game {} step {t}", r.seed);
            let mut moves = vec![Move::Stay; n - 1];
            GreedyPursuers.fresh().act(
                &game,
                &s,
                &mut pursuit_env::seed::stream_rng(t as u64, pursuit_env::seed::Stream::Start),
                &mut moves,
            );
            assert_eq!(moves[..], r.moves_at(t)[..n - 1], "game {} step {t}", r.seed);
        }
    }
}
