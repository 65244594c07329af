//! One test per configuration rule: each invalid value has its own error naming the field.

use pursuit_env::{Boundary, ConfigError, GameConfig, Pos, Rect, StartConfig, StartError};

fn err(config: GameConfig) -> ConfigError {
    config.validate().expect_err("the configuration must be refused")
}

fn says(e: &ConfigError, words: &[&str]) {
    let msg = e.to_string();
    for w in words {
        assert!(msg.contains(w), "'{msg}' should mention '{w}'");
    }
}

#[test]
fn zero_width_is_refused() {
    let e = err(GameConfig { width: 0, ..Default::default() });
    assert_eq!(e, ConfigError::GridTooSmall { field: "game.width", value: 0 });
    says(&e, &["game.width", "at least 2"]);
}

#[test]
fn one_cell_grid_is_refused() {
    let e = err(GameConfig { width: 1, height: 1, ..Default::default() });
    assert!(matches!(e, ConfigError::GridTooSmall { field: "game.width", value: 1 }));
    let e = err(GameConfig { height: 1, ..Default::default() });
    says(&e, &["game.height", "at least 2"]);
}

#[test]
fn huge_grid_is_refused() {
    let e = err(GameConfig { height: 100_000, ..Default::default() });
    says(&e, &["game.height", "at most 4096"]);
}

#[test]
fn no_pursuers_is_refused() {
    let e = err(GameConfig { n_pursuers: 0, ..Default::default() });
    assert_eq!(e, ConfigError::NoPursuers);
    says(&e, &["game.n_pursuers", "at least 1"]);
}

#[test]
fn speed_zero_is_refused() {
    let e = err(GameConfig { pursuer_speed: 0, ..Default::default() });
    says(&e, &["game.pursuer_speed", "at least 1"]);
    let e = err(GameConfig { evader_speed: 0, ..Default::default() });
    says(&e, &["game.evader_speed", "at least 1"]);
}

#[test]
fn max_steps_zero_is_refused() {
    let e = err(GameConfig { max_steps: 0, ..Default::default() });
    assert_eq!(e, ConfigError::ZeroMaxSteps);
    says(&e, &["game.max_steps"]);
}

#[test]
fn rewards_that_are_not_finite_magnitudes_are_refused() {
    says(&err(GameConfig { rho: f32::NAN, ..Default::default() }), &["game.rho", "from 0 to 1e6", "NaN"]);
    says(
        &err(GameConfig { d_l: f32::INFINITY, ..Default::default() }),
        &["game.d_l", "above 3.4e38", "32-bit float"],
    );
    says(&err(GameConfig { rho: -1.0, ..Default::default() }), &["game.rho", "from 0 to 1e6", "-1"]);
    says(&err(GameConfig { d_l: 2e6, ..Default::default() }), &["game.d_l", "2000000"]);
    assert!(GameConfig { rho: 0.0, d_l: 1e6, ..Default::default() }.validate().is_ok());
}

#[test]
fn sizes_beyond_their_limits_are_refused() {
    // An evader this fast on a free boundary overflowed i32 positions before.
    let e = err(GameConfig { evader_speed: 1_500_000_000, boundary: Boundary::Free, ..Default::default() });
    says(&e, &["game.evader_speed", "at most 4096", "1500000000"]);
    says(&err(GameConfig { pursuer_speed: u32::MAX, ..Default::default() }), &["game.pursuer_speed", "4096"]);
    says(&err(GameConfig { max_steps: 10_001, ..Default::default() }), &["game.max_steps", "at most 10000"]);
    says(&err(GameConfig { n_pursuers: 65, ..Default::default() }), &["game.n_pursuers", "at most 64"]);
    let many = vec![Rect::new(0, 0, 1, 1); 1025];
    says(&err(GameConfig { obstacles: many, ..Default::default() }), &["game.obstacles", "at most 1024"]);
    let big = vec![Rect::new(0, 0, 10, 4); 11];
    says(&err(GameConfig { obstacles: big, ..Default::default() }), &["game.obstacles", "440 cells", "100"]);
    let fast =
        GameConfig { evader_speed: 4096, max_steps: 10_000, boundary: Boundary::Free, ..Default::default() };
    assert!(fast.validate().is_ok(), "the limits themselves are accepted");
}

#[test]
fn capture_radius_too_large_for_any_start_is_refused() {
    let e = err(GameConfig { capture_radius: 10, ..Default::default() });
    assert!(matches!(e, ConfigError::CaptureRadiusTooLarge { radius: 10, .. }), "{e:?}");
    says(&e, &["game.capture_radius", "too large"]);
    // 9 is still fine on 10 x 10: the far corners are at distance 10 from some central cells,
    // but from (4, 4) only (9, 9) lies beyond 9 and two pursuers need two cells.
    let e = err(GameConfig { capture_radius: 9, ..Default::default() });
    assert!(
        matches!(
            e,
            ConfigError::CaptureRadiusTooLarge {
                cell: Pos { x: 4, y: 4, z: 0 },
                available: 1,
                needed: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(GameConfig { capture_radius: 8, ..Default::default() }.validate().is_ok());
}

#[test]
fn obstacle_outside_the_grid_is_refused() {
    let e = err(GameConfig { obstacles: vec![Rect::new(8, 0, 3, 1)], ..Default::default() });
    assert!(matches!(e, ConfigError::ObstacleOutsideGrid { index: 0, .. }));
    says(&e, &["game.obstacles[0]", "inside the 10 x 10 grid"]);
    let e = err(GameConfig {
        obstacles: vec![Rect::new(0, 0, 1, 1), Rect::new(-1, 0, 1, 1)],
        ..Default::default()
    });
    says(&e, &["game.obstacles[1]"]);
}

#[test]
fn obstacles_outside_the_box_are_refused_under_free_boundaries_too() {
    let e = err(GameConfig {
        boundary: Boundary::Free,
        obstacles: vec![Rect::new(12, 12, 1, 1)],
        ..Default::default()
    });
    says(&e, &["game.obstacles[0]", "inside"]);
}

#[test]
fn empty_obstacle_is_refused() {
    let e = err(GameConfig { obstacles: vec![Rect::new(0, 0, 0, 2)], ..Default::default() });
    says(&e, &["game.obstacles[0]", "at least 1"]);
}

#[test]
fn obstacle_covering_the_evaders_start_cells_is_refused() {
    let e = err(GameConfig { obstacles: vec![Rect::new(5, 5, 1, 1)], ..Default::default() });
    assert_eq!(e, ConfigError::ObstacleCoversEvaderStart { index: 0, cell: Pos::new(5, 5) });
    says(&e, &["game.obstacles[0]", "evader's start cell (5, 5)"]);
}

#[test]
fn obstacles_leaving_too_few_free_cells_are_refused() {
    // 4 x 2 grid: centre cells (1, 0), (2, 0), (1, 1), (2, 1); block the rest but one.
    let e = err(GameConfig {
        width: 4,
        height: 2,
        n_pursuers: 4,
        capture_radius: 0,
        obstacles: vec![Rect::new(0, 0, 1, 2), Rect::new(3, 0, 1, 2)],
        ..Default::default()
    });
    assert_eq!(e, ConfigError::TooFewFreeCells { free: 4, needed: 5 });
    says(&e, &["game.obstacles", "4 free cells", "5 agents"]);
}

#[test]
fn explicit_start_must_be_valid() {
    let with = |pursuers: Vec<[i32; 2]>, evader: [i32; 2]| {
        err(GameConfig { start: Some(StartConfig::new(pursuers, evader)), ..Default::default() })
    };
    let e = with(vec![[0, 0]], [4, 4]);
    assert!(matches!(e, ConfigError::BadStart(StartError::WrongPursuerCount { given: 1, expected: 2 })));
    says(&e, &["game.start", "1 pursuer positions", "2 pursuers"]);
    says(&with(vec![[0, 0], [10, 0]], [4, 4]), &["game.start", "pursuer_1", "(10, 0)", "not a free cell"]);
    says(&with(vec![[0, 0], [0, 0]], [4, 4]), &["game.start", "pursuer_0 and pursuer_1", "same cell"]);
    says(&with(vec![[0, 0], [4, 3]], [4, 4]), &["game.start", "pursuer_1", "capture radius"]);
    assert!(
        GameConfig { start: Some(StartConfig::new([[0, 0], [9, 9]], [4, 4])), ..Default::default() }
            .validate()
            .is_ok()
    );
}

#[test]
fn the_paper_game_and_obstacle_game_are_valid() {
    let g = GameConfig::default().validate().unwrap();
    assert_eq!((g.width(), g.height(), g.n_agents(), g.obs_dim(), g.state_dim()), (10, 10, 3, 6, 18));
    let g = GameConfig { obstacles: GameConfig::paper_obstacles(), ..Default::default() }.validate().unwrap();
    assert_eq!(g.free_cells().len(), 100 - 9 - 12);
}
