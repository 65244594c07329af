//! The exact solver against a brute-force minimax, and the guarantees of its players.

use pursuit_env::players::{GreedyEvader, GreedyPursuers, RandomPlayer};
use pursuit_env::seed::{Stream, game_seed, stream_rng};
use pursuit_env::{Game, GameConfig, Move, Policy, Pos, Rect, Side, play_from};
use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
use pursuit_solver::players::{OptimalEvader, OptimalPursuers, Ties};
use pursuit_solver::symmetry::Symmetries;
use pursuit_solver::{UNREACHABLE, solve, solve_with};
use std::collections::HashMap;
use std::sync::Arc;

/// Plain recursion with memoisation, written from the definitions and the game's own move
/// rules (no shared tables with the solver): whether capture is forced within `k` rounds.
struct Brute<'a> {
    game: &'a Game,
    upper: bool,
    memo: HashMap<(Vec<Pos>, u32), bool>,
}

impl Brute<'_> {
    fn captured(&self, s: &[Pos]) -> bool {
        let e = s[s.len() - 1];
        s[..s.len() - 1].iter().any(|&p| self.game.within_capture(p, e))
    }

    fn after(&self, s: &[Pos], pm: (Move, Move), em: Move) -> Vec<Pos> {
        vec![
            self.game.moved_agent(0, s[0], pm.0),
            self.game.moved_agent(1, s[1], pm.1),
            self.game.moved_agent(2, s[2], em),
        ]
    }

    fn won(&mut self, s: &[Pos], k: u32) -> bool {
        if self.captured(s) {
            return true;
        }
        if k == 0 {
            return false;
        }
        if let Some(&v) = self.memo.get(&(s.to_vec(), k)) {
            return v;
        }
        let moves = self.game.moves();
        let joint: Vec<(Move, Move)> =
            moves.iter().flat_map(|&a| moves.iter().map(move |&b| (a, b))).collect();
        let v = if self.upper {
            joint.iter().any(|&pm| moves.iter().all(|&em| self.won(&self.after(s, pm, em), k - 1)))
        } else {
            moves.iter().all(|&em| joint.iter().any(|&pm| self.won(&self.after(s, pm, em), k - 1)))
        };
        self.memo.insert((s.to_vec(), k), v);
        v
    }

    fn value(&mut self, s: &[Pos], horizon: u32) -> u16 {
        (0..=horizon).find(|&k| self.won(s, k)).map_or(UNREACHABLE, |k| k as u16)
    }
}

fn all_states(game: &Game) -> Vec<Vec<Pos>> {
    let cells = game.free_cells();
    let mut out = Vec::new();
    for &a in cells {
        for &b in cells {
            for &e in cells {
                out.push(vec![a, b, e]);
            }
        }
    }
    out
}

fn agrees_with_brute_force(config: GameConfig) {
    let game = config.validate().unwrap();
    let solution = solve(&game).unwrap();
    let horizon = 40;
    let mut up = Brute { game: &game, upper: true, memo: HashMap::new() };
    let mut low = Brute { game: &game, upper: false, memo: HashMap::new() };
    let mut finite = 0;
    for s in all_states(&game) {
        let (vu, vl) = solution.value(&s);
        assert_eq!(vu, up.value(&s, horizon), "V+ of {s:?}");
        assert_eq!(vl, low.value(&s, horizon), "V- of {s:?}");
        finite += usize::from(vu != UNREACHABLE);
    }
    assert!(finite > 0);
}

#[test]
fn agrees_with_brute_force_on_3x3() {
    agrees_with_brute_force(GameConfig { width: 3, height: 3, capture_radius: 0, ..GameConfig::default() });
    agrees_with_brute_force(GameConfig { width: 3, height: 3, ..GameConfig::default() });
}

#[test]
fn agrees_with_brute_force_on_4x4_with_an_obstacle() {
    agrees_with_brute_force(GameConfig {
        width: 4,
        height: 4,
        capture_radius: 0,
        obstacles: vec![Rect::new(0, 3, 1, 1)],
        ..GameConfig::default()
    });
}

#[test]
fn agrees_with_brute_force_on_a_non_square_grid_with_a_fast_evader() {
    agrees_with_brute_force(GameConfig {
        width: 5,
        height: 3,
        evader_speed: 2,
        capture_radius: 0,
        ..GameConfig::default()
    });
}

#[test]
fn agrees_with_brute_force_in_3d_on_a_3x3x3_cube_and_a_4x3x2_box_with_an_obstacle() {
    agrees_with_brute_force(GameConfig { width: 3, height: 3, depth: 3, ..GameConfig::default() });
    agrees_with_brute_force(GameConfig {
        width: 4,
        height: 3,
        depth: 2,
        capture_radius: 0,
        obstacles: vec![Rect { x: 0, y: 2, z: 1, width: 1, height: 1, depth: 1 }],
        ..GameConfig::default()
    });
}

#[test]
fn best_responses_agree_with_brute_force_in_3d() {
    best_responses_agree_with_brute_force(GameConfig {
        width: 3,
        height: 2,
        depth: 2,
        max_steps: 6,
        capture_radius: 0,
        ..GameConfig::default()
    });
}

fn paper_game() -> Game {
    GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() }.validate().unwrap()
}

/// The tables over the board's symmetries against the full tables (one entry per placement)
/// on every ordered state, with `symmetries` symmetries found.
fn reduced_tables_agree_with_the_full_ones(config: GameConfig, symmetries: usize) {
    let game = config.validate().unwrap();
    let reduced = solve(&game).unwrap();
    let full = solve_with(&game, Symmetries::identity(&game)).unwrap();
    assert_eq!(reduced.space.symmetries.count(), symmetries);
    assert_eq!(full.space.reps.len(), full.space.placements);
    if symmetries > 1 {
        assert!(
            reduced.space.reps.len() * symmetries < 2 * full.space.placements,
            "about 1/{symmetries} of the entries"
        );
    }
    let codes = pursuit_solver::ordered::OrderedStates::new(&game).unwrap();
    for code in 0..codes.states() {
        let s = codes.decode(code);
        assert_eq!(reduced.value(&s), full.value(&s), "{s:?}");
    }
    assert_eq!((reduced.sweeps_upper, reduced.sweeps_lower), (full.sweeps_upper, full.sweeps_lower));
}

#[test]
fn tables_over_the_symmetries_agree_with_the_full_tables_on_every_state() {
    let base = GameConfig { max_steps: 30, ..GameConfig::default() };
    reduced_tables_agree_with_the_full_ones(GameConfig { width: 6, height: 6, ..base.clone() }, 8);
    reduced_tables_agree_with_the_full_ones(
        GameConfig { width: 7, height: 5, capture_radius: 0, ..base.clone() },
        4,
    );
    let symmetric = [(1, 1), (4, 1), (1, 4), (4, 4)].map(|(x, y)| Rect::new(x, y, 1, 1)).to_vec();
    reduced_tables_agree_with_the_full_ones(
        GameConfig { width: 6, height: 6, obstacles: symmetric, ..base.clone() },
        8,
    );
    let mirror = vec![Rect::new(0, 2, 1, 2)];
    reduced_tables_agree_with_the_full_ones(
        GameConfig { width: 6, height: 6, obstacles: mirror, ..base.clone() },
        2,
    );
    let skew = vec![Rect::new(0, 0, 1, 1), Rect::new(3, 0, 1, 1)];
    reduced_tables_agree_with_the_full_ones(
        GameConfig { width: 6, height: 6, obstacles: skew, ..base.clone() },
        1,
    );
    reduced_tables_agree_with_the_full_ones(
        GameConfig { width: 5, height: 5, n_pursuers: 3, capture_radius: 0, ..base.clone() },
        8,
    );
    reduced_tables_agree_with_the_full_ones(
        GameConfig { width: 7, height: 7, evader_speed: 2, ..base.clone() },
        8,
    );
    reduced_tables_agree_with_the_full_ones(GameConfig { width: 4, height: 4, depth: 4, ..base.clone() }, 48);
    reduced_tables_agree_with_the_full_ones(GameConfig { width: 3, height: 3, depth: 4, ..base }, 16);
}

#[test]
fn lower_value_never_exceeds_upper_and_zero_is_exactly_capture() {
    let game = paper_game();
    let solution = solve(&game).unwrap();
    let f = solution.space.n_cells();
    let mut members = vec![0u16; 2];
    for p in 0..solution.space.placements {
        solution.space.unrank(p, &mut members);
        for e in 0..f {
            let i = solution.space.table_index(p, e);
            let (vu, vl) = (solution.v_upper[i], solution.v_lower[i]);
            assert!(vl <= vu, "V- {vl} > V+ {vu}");
            let ep = solution.space.cells[e];
            let caught = members.iter().any(|&c| game.within_capture(solution.space.cells[c as usize], ep));
            assert_eq!(vu == 0, caught);
            assert_eq!(vl == 0, caught);
        }
    }
}

#[test]
fn optimal_pursuers_capture_within_v_upper_against_every_evader() {
    let game = paper_game();
    let solution = Arc::new(solve(&game).unwrap());
    let evaders: Vec<Box<dyn Policy>> = vec![
        Box::new(RandomPlayer::new(Side::Evader)),
        Box::new(GreedyEvader),
        Box::new(OptimalEvader::new(&game, solution.clone())),
    ];
    let mut pursuers = OptimalPursuers::new(solution.clone());
    for seed in 0..60 {
        let seed = game_seed(5, seed);
        let start = game.reset(&mut stream_rng(seed, Stream::Start));
        let (vu, vl) = solution.value(&start.positions);
        for evader in &evaders {
            let record = play_from(&game, start.clone(), &mut pursuers, evader.fresh().as_mut(), seed);
            if vu != UNREACHABLE && u32::from(vu) <= game.config().max_steps {
                assert!(record.outcome.captured, "{} escaped from V+ = {vu}", evader.name());
                assert!(
                    record.outcome.steps <= u32::from(vu),
                    "{} took {} > V+ {vu}",
                    evader.name(),
                    record.outcome.steps
                );
            }
            if evader.name() == "optimal" && record.outcome.captured {
                assert!(record.outcome.steps >= u32::from(vl), "optimal evader caught before V-");
            }
        }
    }
}

#[test]
fn optimal_players_with_random_ties_keep_both_guarantees_vary_their_games_and_repeat_them_for_a_seed() {
    let game = paper_game();
    let solution = Arc::new(solve(&game).unwrap());
    let pursuers = OptimalPursuers::with_ties(solution.clone(), Ties::Random);
    let evader = OptimalEvader::with_ties(&game, solution.clone(), Ties::Random);
    assert!(!pursuers.is_deterministic() && !evader.is_deterministic(), "a best response cannot answer them");
    assert_eq!(
        (pursuers.name(), evader.name()),
        ("optimal:random-ties".into(), "optimal:random-ties".into())
    );
    let fixed_p = OptimalPursuers::new(solution.clone());
    let fixed_e = OptimalEvader::new(&game, solution.clone());
    let mut varied = 0;
    for g in 0..40 {
        let seed = game_seed(9, g);
        let start = game.reset(&mut stream_rng(seed, Stream::Start));
        let (vu, vl) = solution.value(&start.positions);
        let play = |p: &dyn Policy, e: &dyn Policy, seed: u64| {
            play_from(&game, start.clone(), p.fresh().as_mut(), e.fresh().as_mut(), seed)
        };
        for (p, e) in
            [(&pursuers as &dyn Policy, &evader as &dyn Policy), (&pursuers, &fixed_e), (&fixed_p, &evader)]
        {
            let r = play(p, e, seed);
            assert!(
                r.outcome.captured && r.outcome.steps <= u32::from(vu),
                "{} vs {}: V+ {vu}",
                p.name(),
                e.name()
            );
            assert!(r.outcome.steps >= u32::from(vl), "{} vs {}: V- {vl}", p.name(), e.name());
        }
        let (a, b) = (play(&pursuers, &evader, seed), play(&pursuers, &evader, seed));
        assert_eq!(a, b, "the same seed gives the same game");
        varied += usize::from(play(&pursuers, &evader, seed ^ 1).moves != a.moves);
    }
    assert!(varied >= 20, "another seed gives another game from most starts ({varied} of 40)");
}

#[test]
fn best_response_does_at_least_as_well_as_every_scripted_evader() {
    let game = paper_game();
    let greedy = GreedyPursuers;
    let br = BestResponseEvader::new(&game, &greedy).unwrap();
    let scripted: Vec<Box<dyn Policy>> =
        vec![Box::new(RandomPlayer::new(Side::Evader)), Box::new(GreedyEvader)];
    // Escaping counts as surviving max_steps + 1 rounds.
    let survival = |r: &pursuit_env::GameRecord| if r.outcome.captured { r.outcome.steps } else { u32::MAX };
    let mut strictly_better = 0;
    for seed in 0..100 {
        let seed = game_seed(9, seed);
        let start = game.reset(&mut stream_rng(seed, Stream::Start));
        let best = play_from(&game, start.clone(), &mut GreedyPursuers, &mut br.clone(), seed);
        assert_eq!(best.outcome.captured.then_some(best.outcome.steps), br.capture_time(&start.positions, 0));
        for evader in &scripted {
            let other = play_from(&game, start.clone(), &mut GreedyPursuers, evader.fresh().as_mut(), seed);
            assert!(survival(&best) >= survival(&other), "best response worse than {}", evader.name());
            strictly_better += usize::from(survival(&best) > survival(&other));
        }
    }
    assert!(strictly_better > 50, "the best response should often beat the scripted evaders");
}

#[test]
fn best_response_refuses_a_random_pursuer_and_unbounded_games_are_refused() {
    let game = paper_game();
    let err = BestResponseEvader::new(&game, &RandomPlayer::new(Side::Pursuers)).err().unwrap();
    assert!(err.to_string().contains("deterministic"), "{err}");
    let free =
        GameConfig { boundary: pursuit_env::Boundary::Free, ..GameConfig::default() }.validate().unwrap();
    let err = solve(&free).err().unwrap();
    assert!(err.to_string().contains("bounded"), "{err}");
}

#[test]
fn the_solution_does_not_depend_on_the_thread_count() {
    let game = paper_game();
    let one =
        rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| solve(&game).unwrap());
    let two =
        rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap().install(|| solve(&game).unwrap());
    assert_eq!(one.v_upper, two.v_upper);
    assert_eq!(one.v_lower, two.v_lower);
}

/// The best responses against a plain recursion over the game's own rules: the capture time a
/// best-responding side gets against a fixed deterministic player, from every state and for
/// every number of rounds left.
fn best_responses_agree_with_brute_force(config: GameConfig) {
    let game = config.validate().unwrap();
    let max = game.config().max_steps;
    let moves = game.moves();
    let joint: Vec<[Move; 2]> = moves.iter().flat_map(|&a| moves.iter().map(move |&b| [a, b])).collect();
    let captured = |s: &[Pos]| s[..2].iter().any(|&p| game.within_capture(p, s[2]));
    let after = |s: &[Pos], pm: [Move; 2], em: Move| {
        vec![
            game.moved_agent(0, s[0], pm[0]),
            game.moved_agent(1, s[1], pm[1]),
            game.moved_agent(2, s[2], em),
        ]
    };
    let state =
        |s: &[Pos]| pursuit_env::State { positions: s.to_vec(), t: 0, status: pursuit_env::Status::Running };
    let mut rng = stream_rng(0, Stream::Evader);
    // None = escapes.
    fn rec(
        memo: &mut HashMap<(Vec<Pos>, u32), Option<u32>>,
        s: Vec<Pos>,
        h: u32,
        step: &mut dyn FnMut(&[Pos]) -> Vec<Vec<Pos>>,
        captured: &dyn Fn(&[Pos]) -> bool,
        pursuers_choose: bool,
    ) -> Option<u32> {
        if captured(&s) {
            return Some(0);
        }
        if h == 0 {
            return None;
        }
        if let Some(&v) = memo.get(&(s.clone(), h)) {
            return v;
        }
        let next: Vec<Option<u32>> =
            step(&s).into_iter().map(|n| rec(memo, n, h - 1, step, captured, pursuers_choose)).collect();
        let key = |v: &Option<u32>| v.unwrap_or(u32::MAX);
        let best = if pursuers_choose {
            next.iter().min_by_key(|v| key(v))
        } else {
            next.iter().max_by_key(|v| key(v))
        };
        let v = best.copied().flatten().map(|v| v + 1);
        memo.insert((s, h), v);
        v
    }
    let br_p = BestResponsePursuers::new(&game, &GreedyEvader).unwrap();
    let br_e = BestResponseEvader::new(&game, &GreedyPursuers).unwrap();
    let (mut memo_p, mut memo_e) = (HashMap::new(), HashMap::new());
    let mut checked = 0;
    for s in all_states(&game) {
        for h in [1, max / 2, max] {
            let mut evader_step = |s: &[Pos]| -> Vec<Vec<Pos>> {
                let mut m = [Move::Stay];
                GreedyEvader.act(&game, &state(s), &mut rng, &mut m);
                joint.iter().map(|&pm| after(s, pm, m[0])).collect()
            };
            let want = rec(&mut memo_p, s.clone(), h, &mut evader_step, &captured, true);
            assert_eq!(
                br_p.capture_time(&s, max - h),
                want,
                "pursuers' best response at {s:?}, {h} rounds left"
            );
            let mut pursuer_step = |s: &[Pos]| -> Vec<Vec<Pos>> {
                let mut m = [Move::Stay; 2];
                GreedyPursuers.act(&game, &state(s), &mut rng, &mut m);
                moves.iter().map(|&em| after(s, m, em)).collect()
            };
            let want = rec(&mut memo_e, s.clone(), h, &mut pursuer_step, &captured, false);
            assert_eq!(
                br_e.capture_time(&s, max - h),
                want,
                "evader's best response at {s:?}, {h} rounds left"
            );
            checked += 1;
        }
    }
    assert!(checked > 100);
}

#[test]
fn best_responses_agree_with_brute_force_on_small_grids() {
    best_responses_agree_with_brute_force(GameConfig {
        width: 4,
        height: 3,
        max_steps: 8,
        capture_radius: 0,
        ..GameConfig::default()
    });
    best_responses_agree_with_brute_force(GameConfig {
        width: 4,
        height: 4,
        max_steps: 10,
        obstacles: vec![Rect::new(0, 3, 1, 1)],
        ..GameConfig::default()
    });
}

#[test]
fn the_pursuers_best_response_plays_its_table_and_beats_every_other_team() {
    let game = paper_game();
    let solution = Arc::new(solve(&game).unwrap());
    for evader in
        [Box::new(GreedyEvader) as Box<dyn Policy>, Box::new(OptimalEvader::new(&game, solution.clone()))]
    {
        let br = BestResponsePursuers::new(&game, evader.as_ref()).unwrap();
        let teams: Vec<Box<dyn Policy>> =
            vec![Box::new(GreedyPursuers), Box::new(OptimalPursuers::new(solution.clone()))];
        for seed in 0..80 {
            let seed = game_seed(13, seed);
            let start = game.reset(&mut stream_rng(seed, Stream::Start));
            let best = play_from(&game, start.clone(), &mut br.clone(), evader.fresh().as_mut(), seed);
            // It plays what its table says.
            assert_eq!(
                best.outcome.captured.then_some(best.outcome.steps),
                br.capture_time(&start.positions, 0)
            );
            let time =
                |r: &pursuit_env::GameRecord| if r.outcome.captured { r.outcome.steps } else { u32::MAX };
            for team in &teams {
                let other =
                    play_from(&game, start.clone(), team.fresh().as_mut(), evader.fresh().as_mut(), seed);
                assert!(time(&best) <= time(&other), "the best response is slower than {}", team.name());
            }
            let (vu, vl) = solution.value(&start.positions);
            if evader.name() == "optimal" {
                // Against the optimal evader no team beats V-; the best response needs at most V+.
                assert!(best.outcome.steps >= u32::from(vl) && best.outcome.steps <= u32::from(vu));
            }
        }
    }
    let err = BestResponsePursuers::new(&game, &RandomPlayer::new(Side::Evader)).err().unwrap();
    assert!(err.to_string().contains("deterministic"), "{err}");
}

/// A policy that says it is deterministic but is not: greedy in even rounds, still in odd ones
/// (`rounds`), or greedy unless its random stream says otherwise (`random`).
#[derive(Clone)]
struct Pretender {
    rounds: bool,
}

impl Policy for Pretender {
    fn name(&self) -> String {
        "pretender".into()
    }
    fn side(&self) -> Side {
        Side::Pursuers
    }
    fn act(
        &mut self,
        game: &Game,
        state: &pursuit_env::State,
        rng: &mut dyn rand::RngCore,
        moves: &mut [Move],
    ) {
        GreedyPursuers.act(game, state, rng, moves);
        let odd = if self.rounds { state.t % 2 == 1 } else { rng.next_u32() % 2 == 1 };
        if odd {
            moves.fill(Move::Stay);
        }
    }
    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
    fn is_deterministic(&self) -> bool {
        true
    }
}

#[test]
fn the_best_response_checks_that_the_policy_it_answers_is_a_function_of_the_positions() {
    let game = GameConfig { width: 5, height: 4, max_steps: 20, ..GameConfig::default() }.validate().unwrap();
    for rounds in [true, false] {
        let err = BestResponseEvader::new(&game, &Pretender { rounds }).err().expect("refused").to_string();
        assert!(
            err.contains("pretender") && err.contains("changed with the round or the random stream"),
            "{err}"
        );
    }
    assert!(BestResponseEvader::new(&game, &GreedyPursuers).is_ok());
}

/// `pursuit exploit` plays any number of starts in bounded memory: the streamed measurement
/// hands the games on in batches of at most `BATCH` starts, in order, and its report is the
/// collected one's (issue 25, C5: every game of 80,000 starts was kept, 7.5 KB each).
#[test]
fn the_streamed_exploitability_hands_its_games_on_in_batches() {
    use pursuit_env::players::GreedyPursuers;
    use pursuit_env::seed::{Stream, game_seed, stream_rng};
    use pursuit_solver::exploit::{BATCH, exploit, exploit_streamed};
    let game = pursuit_env::GameConfig { width: 4, height: 3, max_steps: 12, ..Default::default() }
        .validate()
        .unwrap();
    let solution = pursuit_solver::solve(&game).unwrap();
    let n = BATCH + BATCH / 2 + 7;
    let seeds: Vec<u64> = (0..n as u64).map(|g| game_seed(3, g)).collect();
    let starts: Vec<_> =
        seeds.iter().map(|&s| game.reset(&mut stream_rng(s, Stream::Start)).positions).collect();
    let mut batches = Vec::new();
    let mut first_seeds = Vec::new();
    let streamed = exploit_streamed(&game, &solution, &GreedyPursuers, &starts, &seeds, &mut |games| {
        batches.push(games.len());
        first_seeds.push(games[0].seed);
    })
    .unwrap();
    assert_eq!(batches, vec![BATCH, n - BATCH]);
    assert_eq!(first_seeds, vec![seeds[0], seeds[BATCH]]);
    let (collected, records) = exploit(&game, &solution, &GreedyPursuers, &starts, &seeds).unwrap();
    assert_eq!(streamed, collected);
    assert_eq!(records.len(), n);
}

/// The batched optimal players (`pursuit_solver::batched`) against the per-state ones on every
/// state not captured, in code order (the pursuers' positions shared in runs, as the best
/// responses and the teacher ask): the pursuers' moves, their optimal joint moves and the
/// evader's two sets are the same.
fn batched_agrees_with_the_per_state_players(config: GameConfig) {
    let game = config.validate().unwrap();
    let solution = Arc::new(solve(&game).unwrap());
    let evader = OptimalEvader::new(&game, solution.clone());
    let pursuers = OptimalPursuers::new(solution);
    let (n, agents) = (game.n_pursuers(), game.n_agents());
    let codes = pursuit_solver::ordered::OrderedStates::new(&game).unwrap();
    let states: Vec<Vec<Pos>> = (0..codes.states())
        .map(|c| codes.decode(c))
        .filter(|s| !s[..n].iter().any(|&p| game.within_capture(p, s[n])))
        .collect();
    let flat: Vec<Pos> = states.iter().flatten().copied().collect();
    let mut batched = vec![Move::Stay; states.len() * n];
    let mut rng = stream_rng(0, Stream::Pursuers);
    pursuers.clone().act_many(&game, &flat, &mut rng, &mut batched);
    let sets = pursuit_solver::batched::optimal_sets_many(&evader, &game, &flat);
    assert_eq!(sets.len(), states.len());
    let mut one = vec![Move::Stay; n];
    for (k, s) in states.iter().enumerate() {
        let state = pursuit_env::State { positions: s.clone(), t: 0, status: pursuit_env::Status::Running };
        pursuers.clone().act(&game, &state, &mut rng, &mut one);
        assert_eq!(&batched[k * n..(k + 1) * n], &one[..], "{s:?}: the pursuers' move");
        let want = (pursuers.optimal_joint_moves(&game, &state), evader.move_sets(&game, &state));
        assert_eq!(sets[k], want, "{s:?}: the teacher's sets");
    }
    assert_eq!(flat.len(), states.len() * agents);
}

#[test]
fn the_batched_optimal_players_agree_with_the_per_state_ones_on_every_state() {
    // Three pursuers; obstacles without symmetry and a fast evader; a 3-D box.
    batched_agrees_with_the_per_state_players(GameConfig {
        width: 5,
        height: 4,
        n_pursuers: 3,
        max_steps: 12,
        ..GameConfig::default()
    });
    batched_agrees_with_the_per_state_players(GameConfig {
        width: 7,
        height: 6,
        evader_speed: 2,
        obstacles: vec![
            Rect { x: 1, y: 1, z: 0, width: 2, height: 1, depth: 1 },
            Rect { x: 5, y: 4, z: 0, width: 1, height: 2, depth: 1 },
        ],
        max_steps: 20,
        ..GameConfig::default()
    });
    batched_agrees_with_the_per_state_players(GameConfig {
        width: 4,
        height: 4,
        depth: 3,
        max_steps: 15,
        ..GameConfig::default()
    });
}
