//! The exact players: optimal pursuers, the optimal evader, and the best-response evader.

use crate::solve::{MOVES, UNREACHABLE};
use crate::{Solution, SolveError, Space};
use pursuit_env::{Game, Move, Policy, Pos, Side, State};
use rand::RngCore;
use rayon::prelude::*;
use std::sync::Arc;

/// The joint pursuer move with code `code` (base 5, pursuer 0 in the lowest digit).
fn joint_move(code: usize, n: usize, out: &mut [Move]) {
    let mut c = code;
    for m in out.iter_mut().take(n) {
        *m = MOVES[c % 5];
        c /= 5;
    }
}

fn worse(v: u16) -> u32 {
    // UNREACHABLE compares as the worst (largest) value.
    if v == UNREACHABLE { u32::MAX } else { u32::from(v) }
}

/// Pursuers that play greedily on `V+`: the joint move whose worst evader answer has the least
/// `V+` (ties: the least total L1 distance to the evader, then the first move in order). From a
/// state with `V+ = v`, capture follows within `v` rounds whatever the evader does.
#[derive(Clone)]
pub struct OptimalPursuers {
    solution: Arc<Solution>,
}

impl OptimalPursuers {
    /// Optimal pursuers from a solution.
    pub fn new(solution: Arc<Solution>) -> Self {
        Self { solution }
    }
}

impl Policy for OptimalPursuers {
    fn name(&self) -> String {
        "optimal".to_owned()
    }

    fn side(&self) -> Side {
        Side::Pursuers
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let space = &self.solution.space;
        let n = game.n_pursuers();
        let f = space.n_cells();
        let e = space.cell(state.evader()) as usize;
        let mut cells = vec![0u16; n];
        let mut joint = vec![Move::Stay; n];
        let mut best = (u32::MAX, i32::MAX, 0usize);
        for code in 0..5usize.pow(n as u32) {
            joint_move(code, n, &mut joint);
            let mut dist = 0;
            for k in 0..n {
                let q = game.moved_agent(k, state.positions[k], joint[k]);
                dist += q.l1(state.evader());
                cells[k] = space.cell(q);
            }
            let p = space.rank_unsorted(&mut cells);
            let worst = space.evader_dest[e * 5..e * 5 + 5]
                .iter()
                .map(|&d| worse(self.solution.v_upper[p * f + d as usize]))
                .max()
                .unwrap_or(0);
            if (worst, dist) < (best.0, best.1) {
                best = (worst, dist, code);
            }
        }
        joint_move(best.2, n, moves);
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

/// The evader that plays greedily on `V-`: the move whose best pursuer answer leaves the largest
/// `V-` (ties: the larger distance to the nearest pursuer, then the first move). From a state
/// with `V- = v`, capture takes at least `v` rounds whatever the pursuers do.
#[derive(Clone)]
pub struct OptimalEvader {
    solution: Arc<Solution>,
}

impl OptimalEvader {
    /// The optimal evader from a solution.
    pub fn new(solution: Arc<Solution>) -> Self {
        Self { solution }
    }
}

impl Policy for OptimalEvader {
    fn name(&self) -> String {
        "optimal".to_owned()
    }

    fn side(&self) -> Side {
        Side::Evader
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let space = &self.solution.space;
        let n = game.n_pursuers();
        let f = space.n_cells();
        // The placements the pursuers can reach, once.
        let mut cells = vec![0u16; n];
        let mut joint = vec![Move::Stay; n];
        let mut reach = Vec::with_capacity(5usize.pow(n as u32));
        for code in 0..5usize.pow(n as u32) {
            joint_move(code, n, &mut joint);
            for k in 0..n {
                cells[k] = space.cell(game.moved_agent(k, state.positions[k], joint[k]));
            }
            reach.push(space.rank_unsorted(&mut cells));
        }
        let ev = game.evader();
        let mut best = (0u32, i32::MIN, Move::Stay);
        for m in MOVES {
            let q = game.moved_agent(ev, state.evader(), m);
            let d = space.cell(q) as usize;
            let least = reach.iter().map(|&p| worse(self.solution.v_lower[p * f + d])).min().unwrap_or(0);
            let nearest = state.pursuers().iter().map(|p| p.l1(q)).min().unwrap_or(0);
            if (least, nearest) > (best.0, best.1) {
                best = (least, nearest, m);
            }
        }
        moves[0] = best.2;
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

/// "Escapes": the evader survives the remaining rounds.
const ESCAPES: u8 = u8::MAX;

/// The evader's best response to a fixed deterministic pursuer policy, within `max_steps`.
///
/// With the pursuers' moves a function of the state, the evader faces a one-player problem over
/// ordered states `(p_1, ..., p_n, e)` and rounds left `h`:
/// `U_0(s) = 0 if captured, else escapes`; `U_h(s) = 0 if captured, else 1 + max_m U_{h-1}(s')`,
/// with "escapes" above every capture time. It plays the maximising move, so no evader does
/// better against these pursuers from any start.
#[derive(Clone)]
pub struct BestResponse {
    table: Arc<BestResponseTable>,
}

/// The tables behind [`BestResponse`].
pub struct BestResponseTable {
    space: Space,
    pursuers: String,
    max_steps: usize,
    /// Ordered states `F^(n+1)`.
    states: usize,
    /// `next_p[s]`: the ordered pursuer tuple (as `sum c_k F^k`) the policy moves to from `s`.
    next_p: Vec<u32>,
    /// `captured[s]`.
    captured: Vec<bool>,
    /// `values[h * states + s] = U_h(s)`.
    values: Vec<u8>,
}

/// The most ordered states x rounds the best response tabulates (bytes of its value table).
pub const MAX_BEST_RESPONSE_TABLE: usize = 1 << 31;

impl BestResponse {
    /// Whether the best response of `game` can be tabulated (a bounded game, `max_steps`
    /// below 255 and at most [`MAX_BEST_RESPONSE_TABLE`] ordered states x rounds); returns its
    /// state space.
    pub fn check_size(game: &Game) -> Result<Space, SolveError> {
        let space = Space::new(game)?;
        let f = space.n_cells();
        let max_steps = game.config().max_steps as usize;
        if max_steps >= usize::from(ESCAPES) {
            return Err(SolveError::TooManyRounds { max_steps, limit: usize::from(ESCAPES) });
        }
        let states = (f as u64).checked_pow(game.n_pursuers() as u32 + 1).unwrap_or(u64::MAX);
        let rounds = max_steps as u64 + 1;
        if states.saturating_mul(rounds) > MAX_BEST_RESPONSE_TABLE as u64 {
            return Err(SolveError::TableTooLarge { states, rounds, limit: MAX_BEST_RESPONSE_TABLE as u64 });
        }
        // The table (one byte per state and round), the pursuers' moves (u32) and capture flags.
        pursuit_env::limits::check_memory(
            format!("the best response of this game ({states} ordered states x {rounds} rounds)"),
            states * (rounds + 5),
            "lower game.max_steps or the grid size",
        )?;
        Ok(space)
    }

    /// The best response of the evader of `game` to `pursuers`.
    pub fn new(game: &Game, pursuers: &dyn Policy) -> Result<Self, SolveError> {
        if pursuers.side() != Side::Pursuers {
            return Err(SolveError::WrongSide("best-response answers a pursuer policy".into()));
        }
        if !pursuers.is_deterministic() {
            return Err(SolveError::NotDeterministic(pursuers.name()));
        }
        let space = Self::check_size(game)?;
        let n = game.n_pursuers();
        let f = space.n_cells();
        let max_steps = game.config().max_steps as usize;
        let states = f.checked_pow(n as u32 + 1).unwrap_or(usize::MAX);
        let decode = |mut s: usize, out: &mut Vec<Pos>| {
            out.clear();
            let e = s % f;
            s /= f;
            for _ in 0..n {
                out.push(space.cells[s % f]);
                s /= f;
            }
            out.push(space.cells[e]);
        };
        // The pursuers' move from every ordered state, in parallel chunks with a fresh policy each.
        let chunk = 4096;
        let mut next_p = vec![0u32; states];
        let mut captured = vec![false; states];
        next_p.par_chunks_mut(chunk).zip(captured.par_chunks_mut(chunk)).enumerate().for_each(
            |(c, (next, cap))| {
                let mut policy = pursuers.fresh();
                let mut rng = pursuit_env::seed::stream_rng(0, pursuit_env::seed::Stream::Pursuers);
                let mut positions = Vec::with_capacity(n + 1);
                let mut moves = vec![Move::Stay; n];
                for (i, (np, cp)) in next.iter_mut().zip(cap.iter_mut()).enumerate() {
                    let s = c * chunk + i;
                    decode(s, &mut positions);
                    let e = positions[n];
                    *cp = positions[..n].iter().any(|&p| game.within_capture(p, e));
                    if *cp {
                        continue;
                    }
                    let state =
                        State { positions: positions.clone(), t: 0, status: pursuit_env::Status::Running };
                    policy.act(game, &state, &mut rng, &mut moves);
                    let mut code = 0usize;
                    for k in (0..n).rev() {
                        let q = game.moved_agent(k, positions[k], moves[k]);
                        code = code * f + space.cell(q) as usize;
                    }
                    *np = code as u32;
                }
            },
        );
        // U_0, then each round back.
        let mut values = vec![0u8; states * (max_steps + 1)];
        for s in 0..states {
            values[s] = if captured[s] { 0 } else { ESCAPES };
        }
        for h in 1..=max_steps {
            let (done, rest) = values.split_at_mut(h * states);
            let prev = &done[(h - 1) * states..];
            rest[..states].par_iter_mut().enumerate().for_each(|(s, out)| {
                *out = if captured[s] {
                    0
                } else {
                    let (p, e) = (next_p[s] as usize, s % f);
                    let best = space.evader_dest[e * 5..e * 5 + 5]
                        .iter()
                        .map(|&d| prev[p * f + d as usize])
                        .max()
                        .unwrap_or(0);
                    if best == ESCAPES { ESCAPES } else { best + 1 }
                };
            });
        }
        Ok(Self {
            table: Arc::new(BestResponseTable {
                space,
                pursuers: pursuers.name(),
                max_steps,
                states,
                next_p,
                captured,
                values,
            }),
        })
    }

    fn ordered(&self, positions: &[Pos]) -> usize {
        let t = &self.table;
        let f = t.space.n_cells();
        let n = t.space.n;
        let mut code = 0usize;
        for k in (0..n).rev() {
            code = code * f + t.space.cell(positions[k]) as usize;
        }
        code * f + t.space.cell(positions[n]) as usize
    }

    /// The capture time the best response achieves from `positions` at round `t`, or `None`
    /// if the evader escapes until `max_steps`.
    pub fn capture_time(&self, positions: &[Pos], t: u32) -> Option<u32> {
        let h = self.table.max_steps.saturating_sub(t as usize);
        let v = self.table.values[h * self.table.states + self.ordered(positions)];
        (v != ESCAPES).then_some(u32::from(v))
    }

    /// The pursuer player this evader answers.
    pub fn answers(&self) -> &str {
        &self.table.pursuers
    }
}

impl Policy for BestResponse {
    fn name(&self) -> String {
        "best-response".to_owned()
    }

    fn side(&self) -> Side {
        Side::Evader
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let t = &self.table;
        let f = t.space.n_cells();
        let s = self.ordered(&state.positions);
        let h = t.max_steps.saturating_sub(state.t as usize).max(1);
        let prev = &t.values[(h - 1) * t.states..h * t.states];
        let p = if t.captured[s] { 0 } else { t.next_p[s] as usize };
        let ev = game.evader();
        let mut best = (0u8, Move::Stay);
        for m in MOVES {
            let d = t.space.cell(game.moved_agent(ev, state.evader(), m)) as usize;
            let v = prev[p * f + d];
            if v > best.0 {
                best = (v, m);
            }
        }
        moves[0] = best.1;
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}
