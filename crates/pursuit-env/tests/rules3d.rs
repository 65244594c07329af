//! The rules of SPEC section 10 in three dimensions, with their own oracle (read from the
//! configuration alone, as `rules.rs` does in 2-D), property tests over random 3-D games of every
//! boundary mode, and the refusals of 3-D settings. Sides are deliberately all different so that
//! any mix-up of axes fails.

use proptest::prelude::*;
use pursuit_env::seed::{Stream, stream_rng};
use pursuit_env::{Boundary, CaptureLocation, Game, GameConfig, Move, Pos, Rect, State, Status};
use rand::Rng;

/// A random valid 3-D game: three different sides, any boundary, speeds 1-3, up to three
/// pursuers, a few boxes.
fn arb_game() -> impl Strategy<Value = Game> {
    (
        (3u32..7, 3u32..7, 2u32..6),
        (1u32..4, 1u32..4, 1u32..4, 0u32..3),
        prop_oneof![Just(Boundary::Bounded), Just(Boundary::Semi), Just(Boundary::Free)],
        proptest::collection::vec((0i32..7, 0i32..7, 0i32..6, 1u32..3, 1u32..3, 1u32..3), 0..3),
        5u32..30,
    )
        .prop_filter_map("valid game", |((w, h, d), (n, up, ue, r), b, boxes, max)| {
            let obstacles = boxes
                .into_iter()
                .map(|(x, y, z, bw, bh, bd)| Rect { x, y, z, width: bw, height: bh, depth: bd })
                .collect();
            GameConfig {
                width: w,
                height: w + h, // never equal to the width
                depth: d,
                n_pursuers: n,
                pursuer_speed: up,
                evader_speed: ue,
                capture_radius: r,
                boundary: b,
                obstacles,
                max_steps: max,
                ..GameConfig::default()
            }
            .validate()
            .ok()
        })
}

/// Whether `p` is free by SPEC section 10, from the configuration alone: inside the walls of
/// every axis the boundary mode keeps, and in no box.
fn free_by_the_rules(game: &Game, p: Pos) -> bool {
    let c = game.config();
    let sides = [c.width as i32, c.height as i32, c.depth as i32];
    let q = [p.x, p.y, p.z];
    let inside = match c.boundary {
        Boundary::Bounded => (0..3).all(|a| (0..sides[a]).contains(&q[a])),
        Boundary::Semi => q.iter().all(|&v| v >= 0),
        Boundary::Free => true,
    };
    let in_box = |r: &Rect| {
        (r.x..r.x + r.width as i32).contains(&p.x)
            && (r.y..r.y + r.height as i32).contains(&p.y)
            && (r.z..r.z + r.depth as i32).contains(&p.z)
    };
    inside && !c.obstacles.iter().any(in_box)
}

/// The capture location of SPEC section 10: the number of axes along which a neighbour is
/// blocked, 0 interior, 1 face, 2 edge, 3 corner.
fn location_by_the_rules(game: &Game, e: Pos) -> CaptureLocation {
    let blocked = |d: [i32; 3]| !free_by_the_rules(game, Pos::new3(e.x + d[0], e.y + d[1], e.z + d[2]));
    let axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        .iter()
        .filter(|&&[a, b, c]| blocked([a, b, c]) || blocked([-a, -b, -c]))
        .count();
    [CaptureLocation::Interior, CaptureLocation::Face, CaptureLocation::Edge, CaptureLocation::Corner][axes]
}

/// The single-cell rule, written independently of `Game::moved`.
fn reference_move(game: &Game, p: Pos, m: Move, speed: u32) -> Pos {
    let d = match m {
        Move::Stay => [0, 0, 0],
        Move::Up => [0, 1, 0],
        Move::Down => [0, -1, 0],
        Move::Left => [-1, 0, 0],
        Move::Right => [1, 0, 0],
        Move::Ascend => [0, 0, 1],
        Move::Descend => [0, 0, -1],
    };
    let mut at = p;
    for k in 1..=speed as i32 {
        let next = Pos::new3(p.x + d[0] * k, p.y + d[1] * k, p.z + d[2] * k);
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
            *m = Move::SPACE[rng.random_range(0..7)];
        }
        let before = state.clone();
        game.step(&mut state, &moves);
        check(&before, &state, &moves);
    }
    state
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn moves_follow_the_oracle_on_every_axis(game in arb_game(), seed in any::<u64>()) {
        play_random(&game, seed, |before, after, moves| {
            for a in 0..game.n_agents() {
                let (p, q, m, u) = (before.positions[a], after.positions[a], moves[a], game.speed(a));
                assert_eq!(q, reference_move(&game, p, m, u), "agent {a} from {p} {m} speed {u}");
                assert!(free_by_the_rules(&game, q), "agent on blocked cell {q}");
            }
        });
    }

    #[test]
    fn capture_is_l1_over_all_three_axes(game in arb_game(), seed in any::<u64>()) {
        let r = game.config().capture_radius as i32;
        play_random(&game, seed, |_, after, _| {
            let e = after.evader();
            let near: Vec<i32> = after
                .pursuers()
                .iter()
                .map(|p| (p.x - e.x).abs() + (p.y - e.y).abs() + (p.z - e.z).abs())
                .collect();
            let best = *near.iter().min().unwrap();
            match after.status {
                Status::Captured { capturer } => {
                    assert!(best <= r);
                    assert_eq!(capturer, near.iter().position(|&d| d == best).unwrap(), "nearest, lowest index");
                    assert_eq!(game.capture_location(e), location_by_the_rules(&game, e));
                }
                _ => assert!(best > r),
            }
        });
    }

    #[test]
    fn random_starts_are_valid_and_the_evader_starts_in_the_central_cube(game in arb_game(), seed in any::<u64>()) {
        let s = game.reset(&mut stream_rng(seed, Stream::Start));
        let c = game.config();
        let centre = |side: u32, v: i32| v == (side as i32 - 1) / 2 || v == (side as i32 - 1) / 2 + 1;
        let e = s.evader();
        prop_assert!(centre(c.width, e.x) && centre(c.height, e.y) && centre(c.depth, e.z), "{e}");
        for (i, &p) in s.positions.iter().enumerate() {
            prop_assert!(game.in_grid(p) && free_by_the_rules(&game, p));
            prop_assert!(!s.positions[..i].contains(&p));
        }
        for &p in s.pursuers() {
            prop_assert!(p.l1(e) > c.capture_radius as i32);
        }
    }

    #[test]
    fn observations_have_three_coordinates_per_agent_and_decode(game in arb_game(), seed in any::<u64>()) {
        let s = game.reset(&mut stream_rng(seed, Stream::Start));
        let n = game.n_agents();
        prop_assert_eq!(game.obs_dim(), 3 * n);
        let c = game.config();
        let scale = 1.0 / (c.width.max(c.height).max(c.depth) - 1) as f32;
        let mut obs = vec![0.0; game.obs_dim()];
        let mut back = Vec::new();
        for a in 0..n {
            game.observe(&s.positions, a, &mut obs);
            let me = s.positions[a];
            prop_assert_eq!(&obs[..3], &[me.x as f32 * scale, me.y as f32 * scale, me.z as f32 * scale][..]);
            let others: Vec<Pos> = (0..n).filter(|&j| j != a).map(|j| s.positions[j]).collect();
            for (k, o) in others.iter().enumerate() {
                let got = &obs[3 + 3 * k..6 + 3 * k];
                let want = [(o.x - me.x) as f32 * scale, (o.y - me.y) as f32 * scale, (o.z - me.z) as f32 * scale];
                prop_assert_eq!(got, &want[..]);
            }
            game.positions_from_observation_checked(a, &obs, &mut back).unwrap();
            prop_assert_eq!(&back, &s.positions);
        }
    }

    #[test]
    fn a_2d_game_never_leaves_its_plane(seed in any::<u64>(), boundary in prop_oneof![Just(Boundary::Bounded), Just(Boundary::Semi), Just(Boundary::Free)]) {
        // Even moves 5 and 6, which a depth-1 game does not offer and its edges refuse, leave
        // an agent on the plane: there is no third axis to move along.
        let game = GameConfig { boundary, ..GameConfig::default() }.validate().unwrap();
        let mut rng = stream_rng(seed, Stream::Start);
        let mut state = game.reset(&mut rng);
        while !state.status.is_done() {
            let moves: Vec<Move> = (0..3).map(|_| Move::SPACE[rng.random_range(0..7)]).collect();
            game.step(&mut state, &moves);
            prop_assert!(state.positions.iter().all(|p| p.z == 0));
        }
    }
}

#[test]
fn a_3d_game_has_seven_moves_and_names_its_locations() {
    let game = GameConfig { width: 4, height: 5, depth: 3, ..GameConfig::default() }.validate().unwrap();
    assert_eq!(game.dims(), 3);
    assert_eq!(game.moves(), &Move::SPACE[..]);
    assert_eq!(game.moves()[..5], Move::PLANE, "the five of 2-D keep their indices");
    assert_eq!(game.evader_starts().len(), 8);
    assert_eq!(game.free_cells().len(), 60);
    assert_eq!(game.free_cells()[20], Pos::new3(0, 0, 1), "row-major, bottom layer first");
    let at = |x, y, z| game.capture_location(Pos::new3(x, y, z));
    assert_eq!(at(1, 2, 1), CaptureLocation::Interior);
    assert_eq!(at(1, 2, 0), CaptureLocation::Face);
    assert_eq!(at(0, 2, 0), CaptureLocation::Edge);
    assert_eq!(at(0, 0, 0), CaptureLocation::Corner);
    assert_eq!(at(3, 4, 2), CaptureLocation::Corner);
    let flat = GameConfig::default().validate().unwrap();
    assert_eq!((flat.dims(), flat.n_moves(), flat.obs_dim()), (2, 5, 6));
    assert_eq!(flat.capture_location(Pos::new(0, 3)), CaptureLocation::Boundary);
    assert_eq!(flat.capture_location(Pos::new(0, 0)), CaptureLocation::Corner);
}

#[test]
fn the_random_and_greedy_players_use_the_third_axis() {
    use pursuit_env::players::{GreedyEvader, GreedyPursuers, RandomPlayer};
    use pursuit_env::{Policy, Side};
    let game = GameConfig { width: 7, height: 8, depth: 6, max_steps: 40, ..GameConfig::default() }
        .validate()
        .unwrap();
    let mut rng = stream_rng(3, Stream::Pursuers);
    let state = game.reset(&mut stream_rng(3, Stream::Start));
    let mut random = RandomPlayer::new(Side::Pursuers);
    let mut counts = [0usize; 7];
    let mut moves = vec![Move::Stay; 2];
    for _ in 0..7000 {
        random.act(&game, &state, &mut rng, &mut moves);
        for m in &moves {
            counts[m.index()] += 1;
        }
    }
    assert!(counts.iter().all(|&c| (1700..2300).contains(&c)), "uniform over seven moves: {counts:?}");
    // A greedy pursuer straight below the evader climbs; one level with it closes the larger gap.
    let s = game.state_at(vec![Pos::new3(3, 4, 0), Pos::new3(0, 0, 2), Pos::new3(3, 4, 3)]).unwrap();
    assert_eq!(GreedyPursuers::choose(&game, &s, 0), Move::Ascend);
    assert_eq!(GreedyPursuers::choose(&game, &s, 1), Move::Up, "gaps 3, 4, 1: close y first");
    // The greedy evader in a corner column flees along the third axis, the only way that keeps
    // both pursuers at distance 3 (ascend before descend on the tie).
    let s = game.state_at(vec![Pos::new3(2, 0, 2), Pos::new3(0, 2, 2), Pos::new3(0, 0, 2)]).unwrap();
    assert_eq!(GreedyEvader::choose(&game, &s), Move::Ascend);
}

#[test]
fn a_box_blocks_every_layer_it_spans() {
    let game = GameConfig {
        width: 6,
        height: 7,
        depth: 4,
        obstacles: vec![Rect { x: 0, y: 0, z: 1, width: 2, height: 2, depth: 2 }],
        ..GameConfig::default()
    }
    .validate()
    .unwrap();
    assert!(game.is_free(Pos::new3(0, 0, 0)));
    assert!(!game.is_free(Pos::new3(0, 0, 1)) && !game.is_free(Pos::new3(1, 1, 2)));
    assert!(game.is_free(Pos::new3(0, 0, 3)));
    assert_eq!(game.free_cells().len(), 6 * 7 * 4 - 8);
    // Climbing into the box stops below it; a face of the box is a face.
    assert_eq!(game.moved(Pos::new3(0, 0, 0), Move::Ascend, 3), Pos::new3(0, 0, 0));
    assert_eq!(game.moved(Pos::new3(2, 0, 1), Move::Left, 2), Pos::new3(2, 0, 1));
    assert_eq!(game.capture_location(Pos::new3(2, 1, 1)), CaptureLocation::Face);
}

#[test]
fn semi_and_free_open_the_third_axis_too() {
    for (boundary, below, above) in
        [(Boundary::Bounded, false, false), (Boundary::Semi, false, true), (Boundary::Free, true, true)]
    {
        let game = GameConfig { depth: 3, boundary, ..GameConfig::default() }.validate().unwrap();
        assert_eq!(game.is_free(Pos::new3(4, 4, -1)), below, "{boundary}");
        assert_eq!(game.is_free(Pos::new3(4, 4, 3)), above, "{boundary}");
        assert_eq!(
            game.moved(Pos::new3(4, 4, 2), Move::Ascend, 2),
            Pos::new3(4, 4, if above { 4 } else { 2 })
        );
    }
}

#[test]
fn bad_3d_settings_are_refused_naming_the_field() {
    let err = |c: GameConfig| c.validate().unwrap_err().to_string();
    assert!(err(GameConfig { depth: 0, ..GameConfig::default() }).contains("game.depth must be 1"));
    assert!(err(GameConfig { depth: 5000, ..GameConfig::default() }).contains("got 5000"));
    let e = err(GameConfig { width: 4096, height: 4096, depth: 2, ..GameConfig::default() });
    assert!(e.contains("game.width x game.height x game.depth is 33554432 cells"), "{e}");
    let outside = Rect { x: 0, y: 0, z: 2, width: 1, height: 1, depth: 2 };
    let e = err(GameConfig { depth: 3, obstacles: vec![outside], ..GameConfig::default() });
    assert!(
        e.contains("game.obstacles[0] (x 0, y 0, z 2, 1 x 1 x 2) must lie inside the 10 x 10 x 3 grid"),
        "{e}"
    );
    let flat_box = Rect { x: 0, y: 0, z: 1, width: 1, height: 1, depth: 1 };
    let e = err(GameConfig { obstacles: vec![flat_box], ..GameConfig::default() });
    assert!(e.contains("must lie inside the 10 x 10 grid"), "a box above a 2-D game's plane: {e}");
    let everything = Rect { x: 0, y: 0, z: 0, width: 10, height: 10, depth: 3 };
    let e = err(GameConfig { depth: 3, obstacles: vec![everything], ..GameConfig::default() });
    assert!(e.contains("covers the evader's start cell"), "{e}");
    let empty = Rect { x: 0, y: 0, z: 0, width: 1, height: 1, depth: 0 };
    let e = err(GameConfig { depth: 3, obstacles: vec![empty], ..GameConfig::default() });
    assert!(e.contains("width, height and depth of at least 1 (got 1 x 1 x 0)"), "{e}");
}

#[test]
fn settings_files_read_boxes_and_3d_starts_and_2d_files_keep_their_bytes() {
    let flat: GameConfig =
        toml::from_str("obstacles = [{ x = 1, y = 2, width = 3, height = 1 }]\nstart = { pursuers = [[0, 0], [9, 9]], evader = [4, 4] }").unwrap();
    assert_eq!(flat.obstacles[0], Rect::new(1, 2, 3, 1));
    let json = serde_json::to_string(&flat).unwrap();
    assert!(!json.contains("depth") && !json.contains("\"z\""), "a 2-D game writes no third axis: {json}");
    assert!(json.contains("\"evader\":[4,4]"), "{json}");
    let cube: GameConfig = toml::from_str(
        "depth = 4\nobstacles = [{ x = 1, y = 2, z = 1, width = 3, height = 1, depth = 2 }]\nstart = { pursuers = [[0, 0, 3], [9, 9, 0]], evader = [4, 4, 1] }",
    )
    .unwrap();
    let game = cube.clone().validate().unwrap();
    let s = game.reset(&mut stream_rng(1, Stream::Start));
    assert_eq!(s.positions, vec![Pos::new3(0, 0, 3), Pos::new3(9, 9, 0), Pos::new3(4, 4, 1)]);
    let back: GameConfig = serde_json::from_str(&serde_json::to_string(&cube).unwrap()).unwrap();
    assert_eq!(back, cube);
    let bad = toml::from_str::<GameConfig>("start = { pursuers = [[0, 0, 0, 1], [9, 9]], evader = [4, 4] }");
    assert!(bad.unwrap_err().to_string().contains("a cell is [x, y] or [x, y, z], not 4 numbers"));
}
