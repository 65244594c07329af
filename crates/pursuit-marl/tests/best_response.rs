//! The stationary best responses (one level a state, `pursuit_solver::best_response`) against
//! a table per round, the way they were built before: on every start of E1's test games, the
//! capture time and the whole game played agree, against a scripted, an optimal and a learned
//! player of each side. Here rather than beside the solver because a learned player is one of
//! the three (this crate's, the solver's crate cannot depend on it).

use pursuit_env::players::{GreedyEvader, GreedyPursuers};
use pursuit_env::seed::{Stream, stream_rng};
use pursuit_env::{Game, GameConfig, Move, Policy, Pos, Side, State, Status, play_from};
use pursuit_marl::exploitability::Evaluator;
use pursuit_marl::mlp::Mlp;
use pursuit_marl::player::LearnedPlayer;
use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
use pursuit_solver::ordered::OrderedStates;
use pursuit_solver::players::{OptimalEvader, OptimalPursuers};
use rand::RngCore;
use rand::SeedableRng;
use rayon::prelude::*;
use std::sync::Arc;

const ESCAPES: u8 = u8::MAX;

/// A best response from one table per round `U_h`, `h = 0..=max_steps`, written from the
/// definitions with the game's own rules and `Policy::act` state by state.
#[derive(Clone)]
struct PerRound {
    side: Side,
    codes: Arc<OrderedStates>,
    /// The fixed side's positions after its move from each state (the evader's cell, or the
    /// pursuers' code).
    fixed: Arc<Vec<u32>>,
    tables: Arc<Vec<Vec<u8>>>,
}

impl PerRound {
    fn new(game: &Game, answered: &dyn Policy) -> Self {
        let codes = OrderedStates::new(game).unwrap();
        let (n, states) = (game.n_pursuers(), codes.states());
        let captured = |p: &[Pos]| p[..n].iter().any(|&q| game.within_capture(q, p[n]));
        let mut policy = answered.fresh();
        let mut rng = stream_rng(0, Stream::Evader);
        let mut moves = vec![Move::Stay; answered.side().agents(game).len()];
        let mut fixed = vec![0u32; states];
        let mut u0 = vec![0u8; states];
        for (s, out) in fixed.iter_mut().enumerate() {
            let positions = codes.decode(s);
            if captured(&positions) {
                continue;
            }
            u0[s] = ESCAPES;
            let state = State { positions: positions.clone(), t: 0, status: Status::Running };
            policy.act(game, &state, &mut rng, &mut moves);
            *out = match answered.side() {
                Side::Pursuers => {
                    let moved: Vec<Pos> =
                        (0..n).map(|k| game.moved_agent(k, positions[k], moves[k])).collect();
                    codes.pursuer_code(&moved).unwrap() as u32
                }
                Side::Evader => codes.cell(game.moved_agent(n, positions[n], moves[0])).unwrap() as u32,
            };
        }
        let side = match answered.side() {
            Side::Pursuers => Side::Evader,
            Side::Evader => Side::Pursuers,
        };
        // Every state's successors, once (the rounds only look them up).
        let k = if side == Side::Evader { game.n_moves() } else { game.n_moves().pow(n as u32) };
        let mut succ = vec![0u32; states * k];
        succ.par_chunks_mut(k).enumerate().for_each(|(s, out)| {
            for (o, (t, _)) in out.iter_mut().zip(successors(game, &codes, &fixed, side, s)) {
                *o = t as u32;
            }
        });
        let mut tables = vec![u0];
        for _ in 0..game.config().max_steps {
            let prev = tables.last().unwrap();
            let next: Vec<u8> = (0..states)
                .into_par_iter()
                .map(|s| {
                    if prev[s] == 0 {
                        return 0;
                    }
                    let best = succ[s * k..(s + 1) * k].iter().map(|&t| prev[t as usize]);
                    let best = if side == Side::Evader { best.max() } else { best.min() }.unwrap();
                    if best == ESCAPES { ESCAPES } else { best + 1 }
                })
                .collect();
            tables.push(next);
        }
        Self { side, codes: Arc::new(codes), fixed: Arc::new(fixed), tables: Arc::new(tables) }
    }

    fn capture_time(&self, positions: &[Pos], t: u32) -> Option<u32> {
        let h = self.tables.len() - 1 - t as usize;
        let v = self.tables[h][self.codes.code(positions).unwrap()];
        (v != ESCAPES).then_some(u32::from(v))
    }
}

/// The states one move of the best-responding `side` reaches from `s` (after the fixed side's
/// move), with that side's moves, in the order of the game's moves (joint codes: pursuer 0 the
/// lowest digit).
fn successors(
    game: &Game,
    codes: &OrderedStates,
    fixed: &[u32],
    side: Side,
    s: usize,
) -> Vec<(usize, Vec<Move>)> {
    let (f, n) = (codes.n_cells(), game.n_pursuers());
    let positions = codes.decode(s);
    let moves = game.moves();
    match side {
        Side::Evader => moves
            .iter()
            .map(|&m| {
                let e = codes.cell(game.moved_agent(n, positions[n], m)).unwrap();
                (fixed[s] as usize * f + e, vec![m])
            })
            .collect(),
        Side::Pursuers => (0..moves.len().pow(n as u32))
            .map(|j| {
                let joint: Vec<Move> =
                    (0..n).map(|k| moves[j / moves.len().pow(k as u32) % moves.len()]).collect();
                let moved: Vec<Pos> = (0..n).map(|k| game.moved_agent(k, positions[k], joint[k])).collect();
                (codes.pursuer_code(&moved).unwrap() * f + fixed[s] as usize, joint)
            })
            .collect(),
    }
}

impl Policy for PerRound {
    fn name(&self) -> String {
        "per-round".into()
    }

    fn side(&self) -> Side {
        self.side
    }

    fn act(&mut self, game: &Game, state: &State, _: &mut dyn RngCore, out: &mut [Move]) {
        let s = self.codes.code(&state.positions).unwrap();
        let h = (self.tables.len() - 1).saturating_sub(state.t as usize).max(1);
        let prev = &self.tables[h - 1];
        let n = game.n_pursuers();
        let succ = successors(game, &self.codes, &self.fixed, self.side, s);
        match self.side {
            Side::Evader => {
                let mut best = (0u8, Move::Stay);
                for (t, m) in succ {
                    if prev[t] > best.0 {
                        best = (prev[t], m[0]);
                    }
                }
                out[0] = best.1;
            }
            Side::Pursuers => {
                // The evader's cell after its fixed move (it stays on a captured state).
                let f = self.codes.n_cells();
                let e = if self.tables[0][s] == 0 { s % f } else { self.fixed[s] as usize };
                let target = self.codes.cell_at(e);
                let mut best = (u8::MAX, i32::MAX, vec![Move::Stay; n]);
                for (t, m) in succ {
                    let dist: i32 =
                        (0..n).map(|k| game.moved_agent(k, state.positions[k], m[k]).l1(target)).sum();
                    if (prev[t], dist) < (best.0, best.1) {
                        best = (prev[t], dist, m);
                    }
                }
                out.copy_from_slice(&best.2);
            }
        }
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

fn learned(game: &Game, side: Side, seed: u64) -> LearnedPlayer {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let sizes = [game.obs_dim(), 32, 32, game.n_moves()];
    let actors = (0..game.n_agents()).map(|_| Mlp::new(&sizes, &mut rng)).collect();
    LearnedPlayer::new(format!("learned:untrained-{seed}"), side, Arc::new(actors))
}

/// Where two games part.
fn differ(a: &pursuit_env::GameRecord, b: &pursuit_env::GameRecord) -> String {
    let at = a.moves.iter().zip(&b.moves).position(|(x, y)| x != y);
    format!("the moves differ first at entry {at:?}; outcomes {:?} and {:?}", a.outcome, b.outcome)
}

/// From every start, the best response `new` (capture times `new_time`) and the per-round one
/// `old`, both answering `fixed`, give the same capture time and play the same game. Returns
/// the starts from which the evader escapes.
fn same_play(
    game: &Game,
    starts: &[Vec<Pos>],
    fixed: &dyn Policy,
    new: &dyn Policy,
    new_time: &dyn Fn(&[Pos]) -> Option<u32>,
    old: &PerRound,
) -> usize {
    let mut escapes = 0;
    for (g, start) in starts.iter().enumerate() {
        let what = format!("the {} best response to {} from start {g}", new.side(), fixed.name());
        assert_eq!(new_time(start), old.capture_time(start, 0), "{what}");
        escapes += usize::from(new_time(start).is_none());
        let state = State { positions: start.clone(), t: 0, status: Status::Running };
        let (a, b) = if new.side() == Side::Evader {
            let play = |br: &dyn Policy| {
                play_from(game, state.clone(), &mut *fixed.fresh(), &mut *br.fresh(), g as u64)
            };
            (play(new), play(old))
        } else {
            let play = |br: &dyn Policy| {
                play_from(game, state.clone(), &mut *br.fresh(), &mut *fixed.fresh(), g as u64)
            };
            (play(new), play(old))
        };
        assert!(a == b, "{what}: {}", differ(&a, &b));
    }
    escapes
}

#[test]
fn stationary_best_responses_play_as_a_table_per_round_on_every_start_of_e1s_test_games() {
    let game = GameConfig::default().validate().unwrap();
    let evaluator = Evaluator::new(&game, None, 1000, 20_250_101).unwrap();
    let solution = Arc::new(pursuit_solver::solve(&game).unwrap());
    let pursuer_teams: Vec<Box<dyn Policy>> = vec![
        Box::new(GreedyPursuers),
        Box::new(OptimalPursuers::new(Arc::clone(&solution))),
        Box::new(learned(&game, Side::Pursuers, 7)),
    ];
    let evaders: Vec<Box<dyn Policy>> = vec![
        Box::new(GreedyEvader),
        Box::new(OptimalEvader::new(&game, Arc::clone(&solution))),
        Box::new(learned(&game, Side::Evader, 8)),
    ];
    let starts = evaluator.starts();
    let mut escapes = 0;
    for fixed in &pursuer_teams {
        let new = BestResponseEvader::new(&game, fixed.as_ref()).unwrap();
        let old = PerRound::new(&game, fixed.as_ref());
        escapes += same_play(&game, starts, fixed.as_ref(), &new, &|s| new.capture_time(s, 0), &old);
    }
    assert!(escapes > 0, "some start escapes a scripted or untrained team");
    for fixed in &evaders {
        let new = BestResponsePursuers::new(&game, fixed.as_ref()).unwrap();
        let old = PerRound::new(&game, fixed.as_ref());
        same_play(&game, starts, fixed.as_ref(), &new, &|s| new.capture_time(s, 0), &old);
    }
}
