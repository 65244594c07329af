//! The rules of SPEC section 1, one test per rule, with property tests over random games.
//! Grids are deliberately non-square so that any x/y mix-up fails.

use proptest::prelude::*;
use pursuit_env::seed::{Stream, stream_rng};
use pursuit_env::{Boundary, CaptureLocation, Game, GameConfig, Move, Pos, Rect, RewardMode, State, Status};
use rand::Rng;

/// A random valid game: non-square sides, any boundary, speeds 1-3, up to three pursuers, a few
/// obstacles away from the centre.
fn arb_game() -> impl Strategy<Value = Game> {
    (
        4u32..12,
        4u32..12,
        1u32..4,
        1u32..4,
        1u32..4,
        0u32..3,
        prop_oneof![Just(Boundary::Bounded), Just(Boundary::Semi), Just(Boundary::Free)],
        prop_oneof![Just(RewardMode::Shared), Just(RewardMode::Individual)],
        proptest::collection::vec((0i32..12, 0i32..12, 1u32..3, 1u32..3), 0..3),
        5u32..40,
    )
        .prop_filter_map("valid game", |(w, h, n, up, ue, r, b, mode, obs, max)| {
            let obstacles = obs.into_iter().map(|(x, y, rw, rh)| Rect::new(x, y, rw, rh)).collect();
            GameConfig {
                width: w,
                height: h + 1, // never square when w == h
                n_pursuers: n,
                pursuer_speed: up,
                evader_speed: ue,
                capture_radius: r,
                boundary: b,
                reward_mode: mode,
                obstacles,
                max_steps: max,
                ..GameConfig::default()
            }
            .validate()
            .ok()
        })
}

/// Whether `p` is free by the rules of SPEC section 1, read from the configuration alone (the
/// boundary mode and the obstacle rectangles), not from the game's padded table of free cells.
fn free_by_the_rules(game: &Game, p: Pos) -> bool {
    let c = game.config();
    let (w, h) = (c.width as i32, c.height as i32);
    let inside = match c.boundary {
        Boundary::Bounded => (0..w).contains(&p.x) && (0..h).contains(&p.y),
        Boundary::Semi => p.x >= 0 && p.y >= 0,
        Boundary::Free => true,
    };
    let in_obstacle =
        |r: &Rect| (r.x..r.x + r.width as i32).contains(&p.x) && (r.y..r.y + r.height as i32).contains(&p.y);
    inside && !c.obstacles.iter().any(in_obstacle)
}

/// The capture location of SPEC section 1 from `free_by_the_rules`: a corner is blocked in
/// both axes, a boundary cell in one.
fn location_by_the_rules(game: &Game, e: Pos) -> CaptureLocation {
    let blocked = |dx: i32, dy: i32| !free_by_the_rules(game, Pos::new(e.x + dx, e.y + dy));
    match (blocked(0, 1) || blocked(0, -1), blocked(1, 0) || blocked(-1, 0)) {
        (true, true) => CaptureLocation::Corner,
        (false, false) => CaptureLocation::Interior,
        _ => CaptureLocation::Boundary,
    }
}

/// The single-cell rule, written independently of `Game::moved`: walk cell by cell.
fn reference_move(game: &Game, p: Pos, m: Move, speed: u32) -> Pos {
    let (dx, dy) = m.delta();
    let mut at = p;
    for k in 1..=speed as i32 {
        let next = Pos::new(p.x + dx * k, p.y + dy * k);
        if !free_by_the_rules(game, next) {
            break;
        }
        at = next;
    }
    at
}

fn play_random(game: &Game, seed: u64, mut check: impl FnMut(&State, &State, &[Move])) -> State {
    let mut rng = stream_rng(seed, Stream::Start);
    let mut state = game.reset(&mut rng);
    let mut moves = vec![Move::Stay; game.n_agents()];
    while !state.status.is_done() {
        for m in &mut moves {
            *m = Move::PLANE[rng.random_range(0..5)];
        }
        let before = state.clone();
        game.step(&mut state, &moves);
        check(&before, &state, &moves);
    }
    state
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// `fewest_rounds_to_capture` is a lower bound: a game captured on round `T` was at least
    /// its bound from capture on every earlier round, whatever the boundary, obstacles,
    /// speeds and radius.
    #[test]
    fn no_capture_comes_sooner_than_its_bound(game in arb_game(), seed in any::<u64>()) {
        let mut bounds = Vec::new();
        let end = play_random(&game, seed, |before, _, _| {
            bounds.push(game.fewest_rounds_to_capture(&before.positions));
        });
        if matches!(end.status, Status::Captured { .. }) {
            let rounds = bounds.len() as u64;
            for (t, &b) in bounds.iter().enumerate() {
                prop_assert!(b <= rounds - t as u64, "round {t}: bound {b}, captured {} rounds on", rounds - t as u64);
            }
        }
    }

    #[test]
    fn agents_stand_only_on_free_cells(game in arb_game(), seed in any::<u64>()) {
        let end = play_random(&game, seed, |_, after, _| {
            for &p in &after.positions {
                assert!(free_by_the_rules(&game, p), "agent on blocked cell {p}");
            }
        });
        prop_assert!(end.positions.iter().all(|&p| free_by_the_rules(&game, p)));
    }

    #[test]
    fn a_fast_move_stops_at_the_last_free_cell(game in arb_game(), seed in any::<u64>()) {
        play_random(&game, seed, |before, after, moves| {
            for a in 0..game.n_agents() {
                let (p, q, m, u) = (before.positions[a], after.positions[a], moves[a], game.speed(a));
                assert_eq!(q, reference_move(&game, p, m, u), "agent {a} from {p} {m} speed {u}");
                // Either it went the full distance, or the next cell is blocked.
                let travelled = p.l1(q) as u32;
                assert!(travelled <= u);
                if m != Move::Stay && travelled < u {
                    assert!(!free_by_the_rules(&game, q.offset(m)), "stopped early at {q} before a free cell");
                }
            }
        });
    }

    #[test]
    fn capture_exactly_when_a_pursuer_is_within_the_radius(game in arb_game(), seed in any::<u64>()) {
        let r = game.config().capture_radius as i32;
        play_random(&game, seed, |_, after, _| {
            let e = after.evader();
            let near: Vec<i32> = after.pursuers().iter().map(|p| p.l1(e)).collect();
            let caught = near.iter().any(|&d| d <= r);
            match after.status {
                Status::Captured { capturer } => {
                    assert!(caught);
                    let best = *near.iter().min().unwrap();
                    assert_eq!(near[capturer], best, "capturer is the nearest pursuer");
                    assert_eq!(near.iter().position(|&d| d == best), Some(capturer), "lowest index on ties");
                    assert_eq!(game.capture_location(e), location_by_the_rules(&game, e), "captured on {}", e);
                }
                _ => assert!(!caught, "a pursuer within {r} but no capture"),
            }
        });
    }

    #[test]
    fn games_never_last_longer_than_max_steps(game in arb_game(), seed in any::<u64>()) {
        let max = game.config().max_steps;
        let end = play_random(&game, seed, |before, after, _| {
            assert_eq!(after.t, before.t + 1);
            assert!(after.t <= max);
        });
        prop_assert!(end.t <= max);
        if end.status == Status::Escaped {
            prop_assert_eq!(end.t, max);
        }
    }

    #[test]
    fn rewards_follow_eqs_12_to_15_and_34(game in arb_game(), seed in any::<u64>()) {
        let (rho, d_l) = (game.config().rho, game.config().d_l);
        let mode = game.config().reward_mode;
        let mut rewards = vec![0.0f32; game.n_agents()];
        play_random(&game, seed, |_, after, _| {
            game.rewards_into(after, &mut rewards);
            let ev = rewards[game.evader()];
            let e = after.evader();
            match after.status {
                Status::Running => {
                    assert!(rewards[..game.n_pursuers()].iter().all(|&r| r == -rho));
                    assert_eq!(ev, rho);
                }
                Status::Escaped => {
                    assert!(rewards[..game.n_pursuers()].iter().all(|&r| r == -d_l));
                    assert_eq!(ev, d_l);
                }
                Status::Captured { .. } => {
                    assert_eq!(ev, -d_l);
                    for (j, &p) in after.pursuers().iter().enumerate() {
                        let expected = match mode {
                            RewardMode::Shared => d_l,
                            RewardMode::Individual if p.l1(e) <= game.config().capture_radius as i32 => d_l,
                            RewardMode::Individual => -d_l,
                        };
                        assert_eq!(rewards[j], expected, "pursuer {j}");
                    }
                }
            }
        });
    }

    #[test]
    fn random_starts_follow_the_spec(game in arb_game(), seed in any::<u64>()) {
        let state = game.reset(&mut stream_rng(seed, Stream::Start));
        let e = state.evader();
        prop_assert!(game.evader_starts().contains(&e));
        for (i, &p) in state.pursuers().iter().enumerate() {
            let c = game.config();
            prop_assert!((0..c.width as i32).contains(&p.x) && (0..c.height as i32).contains(&p.y), "{} outside the grid", p);
            prop_assert!(free_by_the_rules(&game, p));
            prop_assert!(p.l1(e) > game.config().capture_radius as i32, "a pursuer starts within capture");
            prop_assert!(!state.positions[..i].contains(&p));
        }
        prop_assert_eq!(state.t, 0);
    }

    #[test]
    fn observations_are_own_cell_then_offsets(game in arb_game(), seed in any::<u64>()) {
        let state = game.reset(&mut stream_rng(seed, Stream::Start));
        let s = 1.0 / (game.width().max(game.height()) - 1) as f32;
        let mut all = vec![0.0; game.state_dim()];
        game.observe_all(&state.positions, &mut all);
        for (i, obs) in all.chunks(game.obs_dim()).enumerate() {
            let me = state.positions[i];
            prop_assert_eq!(obs[0], me.x as f32 * s);
            prop_assert_eq!(obs[1], me.y as f32 * s);
            let others: Vec<Pos> = (0..game.n_agents()).filter(|&j| j != i).map(|j| state.positions[j]).collect();
            for (k, o) in others.iter().enumerate() {
                prop_assert_eq!(obs[2 + 2 * k], (o.x - me.x) as f32 * s);
                prop_assert_eq!(obs[3 + 2 * k], (o.y - me.y) as f32 * s);
            }
        }
    }

    #[test]
    fn every_observation_decodes_to_the_positions(game in arb_game(), seed in any::<u64>()) {
        // After random play, so that positions beyond an open boundary are covered too.
        let mut seen = Vec::new();
        let end = play_random(&game, seed, |_, after, _| seen.push(after.positions.clone()));
        seen.push(end.positions);
        let mut all = vec![0.0; game.state_dim()];
        let mut decoded = Vec::new();
        for positions in &seen {
            game.observe_all(positions, &mut all);
            for (i, obs) in all.chunks(game.obs_dim()).enumerate() {
                game.positions_from_observation(i, obs, &mut decoded);
                prop_assert_eq!(&decoded, positions, "agent {}", i);
            }
        }
    }
}

fn tiny() -> Game {
    GameConfig { width: 6, height: 4, ..GameConfig::default() }.validate().unwrap()
}

#[test]
fn observation_layout_on_a_non_square_grid() {
    // 6 x 4: scale 1/5. pursuer_0 (1, 0), pursuer_1 (5, 3), evader (2, 2).
    let game = tiny();
    let pos = [Pos::new(1, 0), Pos::new(5, 3), Pos::new(2, 2)];
    let mut obs = [0.0f32; 18];
    game.observe_all(&pos, &mut obs);
    let s = 0.2f32;
    let want = [
        1.0, 0.0, 4.0, 3.0, 1.0, 2.0, // pursuer_0: own, p1 - p0, e - p0
        5.0, 3.0, -4.0, -3.0, -3.0, -1.0, // pursuer_1: own, p0 - p1, e - p1
        2.0, 2.0, -1.0, -2.0, 3.0, 1.0, // evader: own, p0 - e, p1 - e
    ];
    for (k, (&got, &w)) in obs.iter().zip(&want).enumerate() {
        assert_eq!(got, w * s, "index {k}");
    }
}

#[test]
fn up_is_plus_y_and_walls_hold_on_a_non_square_grid() {
    let game = tiny();
    assert_eq!(game.moved(Pos::new(5, 3), Move::Right, 1), Pos::new(5, 3));
    assert_eq!(game.moved(Pos::new(5, 3), Move::Up, 1), Pos::new(5, 3));
    assert_eq!(game.moved(Pos::new(4, 2), Move::Up, 1), Pos::new(4, 3));
    assert_eq!(game.moved(Pos::new(0, 0), Move::Right, 3), Pos::new(3, 0));
    assert_eq!(game.moved(Pos::new(0, 0), Move::Up, 9), Pos::new(0, 3));
    assert!(game.in_grid(Pos::new(5, 0)) && !game.in_grid(Pos::new(0, 5)));
}

#[test]
fn speed_two_stops_before_an_obstacle() {
    let game = GameConfig {
        width: 7,
        height: 5,
        pursuer_speed: 2,
        obstacles: vec![Rect::new(5, 0, 1, 1)],
        ..GameConfig::default()
    }
    .validate()
    .unwrap();
    // From (3, 0) right: (4, 0) free, (5, 0) obstacle: stops at (4, 0).
    assert_eq!(game.moved_agent(0, Pos::new(3, 0), Move::Right), Pos::new(4, 0));
    assert_eq!(game.moved_agent(0, Pos::new(4, 0), Move::Right), Pos::new(4, 0));
    assert_eq!(game.moved_agent(0, Pos::new(1, 0), Move::Right), Pos::new(3, 0));
}

#[test]
fn semi_boundary_walls_only_left_and_bottom() {
    let game = GameConfig { boundary: Boundary::Semi, ..GameConfig::default() }.validate().unwrap();
    assert!(!game.is_free(Pos::new(-1, 3)) && !game.is_free(Pos::new(3, -1)));
    assert!(game.is_free(Pos::new(10, 3)) && game.is_free(Pos::new(3, 10)) && game.is_free(Pos::new(40, 40)));
    let free = GameConfig { boundary: Boundary::Free, ..GameConfig::default() }.validate().unwrap();
    assert!(free.is_free(Pos::new(-5, -5)));
}

#[test]
fn capture_locations_count_blocked_neighbours() {
    let game =
        GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() }.validate().unwrap();
    assert_eq!(game.capture_location(Pos::new(0, 0)), CaptureLocation::Corner);
    assert_eq!(game.capture_location(Pos::new(9, 0)), CaptureLocation::Corner);
    assert_eq!(game.capture_location(Pos::new(4, 0)), CaptureLocation::Boundary);
    assert_eq!(game.capture_location(Pos::new(4, 4)), CaptureLocation::Interior);
    // Next to the left obstacle (x 0..=2, y 3..=6): blocked on the left only.
    assert_eq!(game.capture_location(Pos::new(3, 4)), CaptureLocation::Boundary);
    // Below the obstacle and against the left wall: blocked up and left: a corner.
    assert_eq!(game.capture_location(Pos::new(0, 2)), CaptureLocation::Corner);
    // Under the upper-right block and against the right wall.
    assert_eq!(game.capture_location(Pos::new(9, 6)), CaptureLocation::Corner);
    let free = GameConfig { boundary: Boundary::Free, ..GameConfig::default() }.validate().unwrap();
    assert_eq!(free.capture_location(Pos::new(0, 0)), CaptureLocation::Interior);
}

#[test]
fn a_game_reaching_max_steps_escapes_and_stepping_after_the_end_changes_nothing() {
    let game = GameConfig {
        max_steps: 3,
        start: Some(pursuit_env::StartConfig::new([[0, 0], [9, 9]], [4, 5])),
        ..GameConfig::default()
    }
    .validate()
    .unwrap();
    let mut state = game.reset(&mut stream_rng(0, Stream::Start));
    let stay = [Move::Stay; 3];
    assert_eq!(game.step(&mut state, &stay), Status::Running);
    assert_eq!(game.step(&mut state, &stay), Status::Running);
    assert_eq!(game.step(&mut state, &stay), Status::Escaped);
    let frozen = state.clone();
    assert_eq!(game.step(&mut state, &[Move::Up; 3]), Status::Escaped);
    assert_eq!(state, frozen);
}

#[test]
fn capture_beats_the_last_round() {
    // Captured on round max_steps: captured, not escaped.
    let game = GameConfig {
        max_steps: 1,
        start: Some(pursuit_env::StartConfig::new([[2, 5], [9, 9]], [4, 5])),
        ..GameConfig::default()
    }
    .validate()
    .unwrap();
    let mut state = game.reset(&mut stream_rng(0, Stream::Start));
    let status = game.step(&mut state, &[Move::Right, Move::Stay, Move::Stay]);
    assert_eq!(status, Status::Captured { capturer: 0 });
}

#[test]
fn the_same_seed_gives_the_same_game_whatever_ran_before() {
    let config = GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() };
    let game = config.clone().validate().unwrap();
    let forward: Vec<State> = (0..20).map(|s| play_random(&game, s, |_, _, _| {})).collect();
    // A second game built on another thread plays other games first, then the seeds in reverse:
    // no state is shared between games or carried from one to the next.
    let mut backward = std::thread::spawn(move || {
        let game = config.validate().unwrap();
        play_random(&game, 999, |_, _, _| {});
        (0..20).rev().map(|s| play_random(&game, s, |_, _, _| {})).collect::<Vec<State>>()
    })
    .join()
    .unwrap();
    backward.reverse();
    assert!(forward == backward, "a seed gave another game after other games or in another Game");
    let starts: std::collections::HashSet<Vec<Pos>> =
        (0..50).map(|s| game.reset(&mut stream_rng(s, Stream::Start)).positions).collect();
    assert!(starts.len() > 40, "different seeds give different starts");
}

#[test]
fn the_evader_starts_on_each_of_the_four_central_cells() {
    let game = GameConfig::default().validate().unwrap();
    let mut seen = std::collections::BTreeMap::new();
    for s in 0..2000 {
        *seen.entry(game.reset(&mut stream_rng(s, Stream::Start)).evader()).or_insert(0) += 1;
    }
    let cells: Vec<Pos> = seen.keys().copied().collect();
    assert_eq!(cells, vec![Pos::new(4, 4), Pos::new(4, 5), Pos::new(5, 4), Pos::new(5, 5)]);
    assert!(seen.values().all(|&n| (400..600).contains(&n)), "roughly uniform: {seen:?}");
}

/// Regression: 64 pursuers on a 10 x 10 grid. Drawing whole starts again until no two
/// pursuers share a cell would practically never end (the chance of a draw without a shared
/// cell is below 1e-30); the direct sampler after a few failed draws gives valid starts at once,
/// with the evader on each of its four cells about as often as the valid starts around it say.
#[test]
fn a_crowded_game_starts_at_once() {
    let game = GameConfig { n_pursuers: 64, ..GameConfig::default() }.validate().unwrap();
    let t0 = std::time::Instant::now();
    let mut seen = std::collections::BTreeMap::new();
    for seed in 0..400 {
        let state = game.reset(&mut stream_rng(seed, Stream::Start));
        let e = state.evader();
        for (i, &p) in state.pursuers().iter().enumerate() {
            assert!(
                free_by_the_rules(&game, p)
                    && p.l1(e) > game.config().capture_radius as i32
                    && !state.positions[..i].contains(&p)
            );
        }
        *seen.entry(e).or_insert(0) += 1;
    }
    assert!(t0.elapsed().as_secs_f64() < 5.0, "400 starts took {:?}", t0.elapsed());
    // The four central cells have the same room on the symmetric 10 x 10 grid: each near 100.
    assert_eq!(seen.len(), 4);
    assert!(seen.values().all(|&c| (60..140).contains(&c)), "{seen:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// On a free board with pursuers of speed 2 (E4d), a pursuer keeps the parity of each of
    /// its coordinates (it goes two cells along an axis, or stays), so an evader that stands
    /// still at an odd offset on both axes from every pursuer is never within L1 distance 1 of
    /// one: no pursuers, however they play, capture it. The starts where the pursuers share a
    /// parity class and the evader starts in the opposite one are escapes for any team (61 of
    /// E4d's 1000 test starts), so no team beats a best-response evader from all of them.
    #[test]
    fn a_still_evader_at_odd_offsets_escapes_any_speed_two_pursuers_on_a_free_board(
        seed in any::<u64>(),
        offsets in proptest::collection::vec((-2i32..=2, -3i32..=1), 2),
    ) {
        let game = GameConfig { boundary: Boundary::Free, pursuer_speed: 2, ..GameConfig::default() }
            .validate()
            .unwrap();
        let e = Pos::new(4, 5);
        let mut positions: Vec<Pos> =
            offsets.iter().map(|&(dx, dy)| Pos::new(e.x + 2 * dx + 1, e.y + 2 * dy + 1)).collect();
        prop_assume!(positions[0] != positions[1]);
        positions.push(e);
        let mut state = game.state_at(positions).unwrap();
        let mut rng = stream_rng(seed, Stream::Start);
        let mut moves = vec![Move::Stay; game.n_agents()];
        for _ in 0..game.config().max_steps {
            for m in &mut moves[..2] {
                *m = Move::PLANE[rng.random_range(0..5)];
            }
            let status = game.step(&mut state, &moves);
            prop_assert!(!matches!(status, Status::Captured { .. }), "captured at {:?}", state.positions);
        }
        // (The starts lie on the grid: start cells are the board's even when it has no walls.)
        // And from an even offset a pursuer that heads for it lands on it.
        let near = game.state_at(vec![Pos::new(2, 5), Pos::new(9, 9), e]);
        let mut near = near.unwrap();
        let status = game.step(&mut near, &[Move::Right, Move::Stay, Move::Stay]);
        prop_assert!(matches!(status, Status::Captured { .. }), "not captured from an even offset");
    }
}

/// Head on, the bound is the capture time: a pursuer and an evader six cells apart on one row,
/// both of speed 1, radius 1, stepping toward each other, meet on round 3 (distance 4, 2, 0);
/// a pursuer of speed 2 on round 2 (3, 0).
#[test]
fn head_on_the_bound_is_the_capture_time() {
    for (speed, rounds) in [(1, 3), (2, 2)] {
        let game = GameConfig {
            width: 12,
            height: 5,
            n_pursuers: 1,
            pursuer_speed: speed,
            boundary: Boundary::Free,
            ..GameConfig::default()
        }
        .validate()
        .unwrap();
        let mut state = game.state_at(vec![Pos::new(0, 2), Pos::new(6, 2)]).unwrap();
        assert_eq!(game.fewest_rounds_to_capture(&state.positions), rounds);
        let mut t = 0;
        while !game.step(&mut state, &[Move::Right, Move::Left]).is_done() {
            t += 1;
        }
        assert_eq!((t + 1, state.status), (rounds, Status::Captured { capturer: 0 }), "speed {speed}");
    }
}
