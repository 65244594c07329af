//! The exact best responses: the evader's best response to a deterministic pursuer team, and
//! the pursuers' best response to a deterministic evader.
//!
//! With one side's moves a function of the state, the other side faces a one-player problem
//! over *ordered* states `s = (p_0, ..., p_{n-1}, e)` (the fixed side's policy may tell the
//! pursuers apart) and rounds left `h`, solved backwards in `h`:
//!
//! - evader: `U_0(s) = 0` if captured, else "escapes"; `U_h(s) = 0` if captured, else
//!   `1 + max_m U_{h-1}(P(s), e + m)`, where `P(s)` is where the pursuers' policy takes them;
//! - pursuers: `U_h(s) = 0` if captured, else `1 + min_J U_{h-1}(p + J, E(s))`, where `E(s)`
//!   is where the evader's policy takes it (the moves are simultaneous, but a best response
//!   knows the deterministic policy it answers, so it knows the evader's move).
//!
//! "Escapes" (`u8::MAX`) is above every capture time. Once a round leaves every value as it
//! was, every later round does too, so the tables stop there. A state is coded as every table
//! over ordered states codes it ([`crate::ordered`]): `s = p * F + e` over the `F` free cells,
//! `p` the pursuer code (pursuer 0 its most significant digit).

use crate::ordered::OrderedStates;
use crate::players::{joint_count, joint_move};
use crate::{SolveError, Space};
use pursuit_env::{Game, Move, Policy, Pos, Side, State, Status};
use rand::RngCore;
use rayon::prelude::*;
use std::sync::Arc;

/// "Escapes": the evader survives the remaining rounds.
const ESCAPES: u8 = u8::MAX;

/// The most ordered states x rounds a best response tabulates (bytes of its value table).
pub const MAX_BEST_RESPONSE_TABLE: usize = 1 << 31;

/// Ordered states of a game and their codes.
#[derive(Clone, Debug)]
struct Ordered {
    space: Space,
    /// Their codes.
    codes: OrderedStates,
    /// Free cells `F`.
    f: usize,
    /// Pursuers.
    n: usize,
    /// `F^(n + 1)`.
    states: usize,
    max_steps: usize,
}

/// Bytes per state besides the table of the evader's best response: the pursuers' next code
/// (u32) and the capture flag.
const EVADER_EXTRA: u64 = 5;

impl Ordered {
    /// The bytes of a best response's tables over `game`'s ordered states (`extra` bytes per
    /// state besides the one per state and round), saturating.
    fn bytes(game: &Game, extra: u64) -> u64 {
        let f = game.free_cells().len() as u64;
        let states = f.checked_pow(game.n_pursuers() as u32 + 1).unwrap_or(u64::MAX);
        let rounds = u64::from(game.config().max_steps) + 1;
        states.saturating_mul(rounds.saturating_add(extra))
    }

    /// Checks that the best responses of `game` can be tabulated: a bounded game, `max_steps`
    /// below 255 and at most [`MAX_BEST_RESPONSE_TABLE`] ordered states x rounds, within the
    /// memory budget (`extra` bytes per state besides the table).
    fn of(game: &Game, extra: u64) -> Result<Self, SolveError> {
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
        // The table (one byte per state and round), the fixed side's moves and capture flags.
        pursuit_io::limits::check_memory(
            format!("the best response of this game ({states} ordered states x {rounds} rounds)"),
            states * (rounds + extra),
            "lower game.max_steps or the grid size",
        )?;
        let codes = OrderedStates::new(game).expect("counted above");
        Ok(Self { f, n: game.n_pursuers(), states: states as usize, max_steps, space, codes })
    }

    /// The positions of state `s` (pursuers, then the evader).
    fn decode(&self, s: usize, out: &mut Vec<Pos>) {
        self.codes.decode_into(s, out);
    }

    /// The state of `positions` (agents of the game on its free cells).
    fn code(&self, positions: &[Pos]) -> usize {
        self.codes.code(positions).expect("a state of the game: every agent on a free cell")
    }

    /// Calls `fixed` (a deterministic policy of one side) on every state that is not captured
    /// and maps its move: `f(game, state, moves)` gives the value stored. In parallel chunks,
    /// each with a fresh copy of the policy.
    ///
    /// The tables hold one move per state, so the policy must be what
    /// [`Policy::is_deterministic`] promises: a function of the positions alone, not of the
    /// round, its memory or its random stream. That promise is checked, not trusted: at every
    /// 61st state a second fresh copy is asked again in another round (the last) with another
    /// random stream, and a different move refuses the policy.
    fn over_states<T: Copy + Default + Send>(
        &self,
        game: &Game,
        fixed: &dyn Policy,
        value: impl Fn(&[Pos], &[Move]) -> T + Sync,
    ) -> Result<(Vec<T>, Vec<bool>), SolveError> {
        let chunk = 4096;
        let mut out = vec![T::default(); self.states];
        let mut captured = vec![false; self.states];
        let side = fixed.side();
        let moves_len = side.agents(game).len();
        let broken = std::sync::atomic::AtomicBool::new(false);
        out.par_chunks_mut(chunk).zip(captured.par_chunks_mut(chunk)).enumerate().for_each(
            |(c, (vals, cap))| {
                let mut policy = fixed.fresh();
                let stream = match side {
                    Side::Pursuers => pursuit_env::seed::Stream::Pursuers,
                    Side::Evader => pursuit_env::seed::Stream::Evader,
                };
                let mut rng = pursuit_env::seed::stream_rng(0, stream);
                let mut other_rng = pursuit_env::seed::stream_rng(1, stream);
                let mut positions = Vec::with_capacity(self.n + 1);
                let mut moves = vec![Move::Stay; moves_len];
                let mut again = vec![Move::Stay; moves_len];
                for (i, (v, cp)) in vals.iter_mut().zip(cap.iter_mut()).enumerate() {
                    let s = c * chunk + i;
                    self.decode(s, &mut positions);
                    let e = positions[self.n];
                    *cp = positions[..self.n].iter().any(|&p| game.within_capture(p, e));
                    if *cp {
                        continue;
                    }
                    let mut state = State { positions: positions.clone(), t: 0, status: Status::Running };
                    policy.act(game, &state, &mut rng, &mut moves);
                    if s % 61 == 0 {
                        state.t = self.max_steps.saturating_sub(1) as u32;
                        fixed.fresh().act(game, &state, &mut other_rng, &mut again);
                        if again != moves {
                            broken.store(true, std::sync::atomic::Ordering::Relaxed);
                        }
                    }
                    *v = value(&positions, &moves);
                }
            },
        );
        if broken.into_inner() {
            return Err(SolveError::NotDeterministic {
                side: side_name(side),
                name: format!(
                    "'{}' (it says it is, but its move at a state changed with the round or the random stream)",
                    fixed.name()
                ),
            });
        }
        Ok((out, captured))
    }

    /// Fills the value tables round by round with `round(prev, s)` for the states not captured,
    /// until `max_steps` or a round that changes nothing; returns the tables (`[rounds *
    /// states]`, round 0 first) and the number of rounds kept.
    fn tables(&self, captured: &[bool], round: impl Fn(&[u8], usize) -> u8 + Sync) -> (Vec<u8>, usize) {
        let states = self.states;
        // Every round's table in one allocation made now, of the size estimated before (a
        // growing vector would reallocate to twice what it holds, past the estimate).
        let mut values: Vec<u8> = Vec::with_capacity(states * (self.max_steps + 1));
        values.extend(captured.iter().map(|&c| if c { 0 } else { ESCAPES }));
        let mut kept = 1;
        for h in 1..=self.max_steps {
            values.resize((h + 1) * states, 0);
            let (done, rest) = values.split_at_mut(h * states);
            let prev = &done[(h - 1) * states..];
            rest.par_iter_mut().enumerate().for_each(|(s, out)| {
                *out = if captured[s] { 0 } else { round(prev, s) };
            });
            kept = h + 1;
            if values[h * states..] == values[(h - 1) * states..h * states] {
                values.truncate(h * states);
                kept = h;
                break;
            }
        }
        (values, kept)
    }
}

/// The tabulated value of `s` with `h` rounds left, from tables of `kept` rounds.
fn value_at(values: &[u8], kept: usize, states: usize, h: usize, s: usize) -> u8 {
    values[h.min(kept - 1) * states + s]
}

/// A side in words, as a policy of it is named: `pursuer` or `evader`.
fn side_name(side: Side) -> &'static str {
    match side {
        Side::Pursuers => "pursuer",
        Side::Evader => "evader",
    }
}

fn check_fixed(policy: &dyn Policy, side: Side, what: &str) -> Result<(), SolveError> {
    if policy.side() != side {
        return Err(SolveError::WrongSide(format!(
            "{what} answers a{} policy",
            if side == Side::Evader { "n evader" } else { " pursuer" }
        )));
    }
    if !policy.is_deterministic() {
        return Err(SolveError::NotDeterministic {
            side: side_name(side),
            name: format!("'{}'", policy.name()),
        });
    }
    Ok(())
}

/// The evader's best response to a fixed deterministic pursuer policy, within `max_steps`: it
/// plays the move that delays capture longest (or escapes), so no evader does better against
/// these pursuers from any start.
#[derive(Clone)]
pub struct BestResponseEvader {
    table: Arc<EvaderTable>,
}

struct EvaderTable {
    ordered: Ordered,
    pursuers: String,
    /// `next_p[s]`: the pursuer code the policy moves to from `s`.
    next_p: Vec<u32>,
    captured: Vec<bool>,
    /// `values[h * states + s] = U_h(s)`, `kept` rounds.
    values: Vec<u8>,
    kept: usize,
}

impl BestResponseEvader {
    /// Whether the best responses of `game` can be tabulated (a bounded game, `max_steps`
    /// below 255 and at most [`MAX_BEST_RESPONSE_TABLE`] ordered states x rounds, within the
    /// memory budget); returns its state space.
    pub fn check_size(game: &Game) -> Result<Space, SolveError> {
        Ok(Ordered::of(game, EVADER_EXTRA)?.space)
    }

    /// The bytes this best response takes for `game` (its table of every state and round,
    /// the pursuers' moves and capture flags), without building anything.
    pub fn estimate_bytes(game: &Game) -> u64 {
        Ordered::bytes(game, EVADER_EXTRA)
    }

    /// The best response of the evader of `game` to `pursuers`.
    pub fn new(game: &Game, pursuers: &dyn Policy) -> Result<Self, SolveError> {
        check_fixed(pursuers, Side::Pursuers, "the evader's best response")?;
        let ordered = Ordered::of(game, EVADER_EXTRA)?;
        let o = &ordered;
        let (next_p, captured) = o.over_states(game, pursuers, |positions, moves| {
            let mut code = 0usize;
            for k in 0..o.n {
                let q = game.moved_agent(k, positions[k], moves[k]);
                code = code * o.f + o.space.cell(q) as usize;
            }
            code as u32
        })?;
        let (values, kept) = o.tables(&captured, |prev, s| {
            let (p, e) = (next_p[s] as usize, s % o.f);
            let k = o.space.n_moves();
            let best = o.space.evader_dest[e * k..(e + 1) * k]
                .iter()
                .map(|&d| prev[p * o.f + d as usize])
                .max()
                .unwrap_or(0);
            if best == ESCAPES { ESCAPES } else { best + 1 }
        });
        Ok(Self {
            table: Arc::new(EvaderTable {
                ordered,
                pursuers: pursuers.name(),
                next_p,
                captured,
                values,
                kept,
            }),
        })
    }

    /// The capture time the best response achieves from `positions` at round `t`, or `None`
    /// if the evader escapes until `max_steps`.
    pub fn capture_time(&self, positions: &[Pos], t: u32) -> Option<u32> {
        let t_ = &self.table;
        let o = &t_.ordered;
        let h = o.max_steps.saturating_sub(t as usize);
        let v = value_at(&t_.values, t_.kept, o.states, h, o.code(positions));
        (v != ESCAPES).then_some(u32::from(v))
    }

    /// The pursuer player this evader answers.
    pub fn answers(&self) -> &str {
        &self.table.pursuers
    }
}

impl Policy for BestResponseEvader {
    fn name(&self) -> String {
        "best-response".to_owned()
    }

    fn side(&self) -> Side {
        Side::Evader
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let t = &self.table;
        let o = &t.ordered;
        let s = o.code(&state.positions);
        let h = o.max_steps.saturating_sub(state.t as usize).max(1);
        let p = if t.captured[s] { 0 } else { t.next_p[s] as usize };
        let ev = game.evader();
        let mut best = (0u8, Move::Stay);
        for &m in game.moves() {
            let d = o.space.cell(game.moved_agent(ev, state.evader(), m)) as usize;
            let v = value_at(&t.values, t.kept, o.states, h - 1, p * o.f + d);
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

/// The pursuers' best response to a fixed deterministic evader (one whose move depends on the
/// positions alone, as a learned or the optimal evader's does), within `max_steps`: the joint
/// move that captures soonest (ties: the least total L1 distance to where the evader goes,
/// then the first move in order), so no pursuer team captures this evader sooner from any
/// start.
#[derive(Clone)]
pub struct BestResponsePursuers {
    table: Arc<PursuerTable>,
}

struct PursuerTable {
    ordered: Ordered,
    evader: String,
    /// `next_e[s]`: the evader's cell after its move from `s`.
    next_e: Vec<u16>,
    captured: Vec<bool>,
    /// `succ[code * J + j]`: the pursuer code after joint move `j` (`J = 5^n`, 3-D: `7^n`).
    succ: Vec<u32>,
    joint: usize,
    values: Vec<u8>,
    kept: usize,
}

impl BestResponsePursuers {
    /// The bytes this best response takes for `game`, without building anything.
    pub fn estimate_bytes(game: &Game) -> u64 {
        Ordered::bytes(game, Self::extra(game))
    }

    /// Bytes per state besides the table: the evader's moves (u16), capture flags and the
    /// successor codes per pursuer code (J of them, u32), `3 + 4 J / F`.
    fn extra(game: &Game) -> u64 {
        let joint = joint_count(game) as u64;
        3 + (4 * joint).div_ceil(game.free_cells().len().max(1) as u64)
    }

    /// The best response of the pursuers of `game` to `evader`.
    pub fn new(game: &Game, evader: &dyn Policy) -> Result<Self, SolveError> {
        check_fixed(evader, Side::Evader, "the pursuers' best response")?;
        let n = game.n_pursuers();
        let joint = joint_count(game);
        let ordered = Ordered::of(game, Self::extra(game))?;
        let o = &ordered;
        let ev = game.evader();
        let (next_e, captured) = o.over_states(game, evader, |positions, moves| {
            o.space.cell(game.moved_agent(ev, positions[o.n], moves[0]))
        })?;
        let codes = o.states / o.f;
        let mut succ = vec![0u32; codes * joint];
        succ.par_chunks_mut(joint).enumerate().for_each(|(code, out)| {
            let mut positions = Vec::with_capacity(n + 1);
            o.decode(code * o.f, &mut positions);
            let mut moves = vec![Move::Stay; n];
            for (j, slot) in out.iter_mut().enumerate() {
                joint_move(j, game.moves(), n, &mut moves);
                let mut c = 0usize;
                for k in 0..n {
                    c = c * o.f + o.space.cell(game.moved_agent(k, positions[k], moves[k])) as usize;
                }
                *slot = c as u32;
            }
        });
        let (values, kept) = o.tables(&captured, |prev, s| {
            let (code, e) = (s / o.f, next_e[s] as usize);
            let best = succ[code * joint..(code + 1) * joint]
                .iter()
                .map(|&c| prev[c as usize * o.f + e])
                .min()
                .unwrap_or(ESCAPES);
            if best == ESCAPES { ESCAPES } else { best + 1 }
        });
        Ok(Self {
            table: Arc::new(PursuerTable {
                ordered,
                evader: evader.name(),
                next_e,
                captured,
                succ,
                joint,
                values,
                kept,
            }),
        })
    }

    /// The capture time these pursuers achieve from `positions` at round `t`, or `None` if the
    /// evader escapes them until `max_steps`.
    pub fn capture_time(&self, positions: &[Pos], t: u32) -> Option<u32> {
        let t_ = &self.table;
        let o = &t_.ordered;
        let h = o.max_steps.saturating_sub(t as usize);
        let v = value_at(&t_.values, t_.kept, o.states, h, o.code(positions));
        (v != ESCAPES).then_some(u32::from(v))
    }

    /// The evader player these pursuers answer.
    pub fn answers(&self) -> &str {
        &self.table.evader
    }
}

impl Policy for BestResponsePursuers {
    fn name(&self) -> String {
        "best-response".to_owned()
    }

    fn side(&self) -> Side {
        Side::Pursuers
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let t = &self.table;
        let o = &t.ordered;
        let n = o.n;
        let s = o.code(&state.positions);
        let h = o.max_steps.saturating_sub(state.t as usize).max(1);
        let e = if t.captured[s] { s % o.f } else { t.next_e[s] as usize };
        let target = o.space.cells[e];
        let code = s / o.f;
        let mut joint = vec![Move::Stay; n];
        let mut best = (u8::MAX, i32::MAX, 0usize);
        for (j, &c) in t.succ[code * t.joint..(code + 1) * t.joint].iter().enumerate() {
            let v = value_at(&t.values, t.kept, o.states, h - 1, c as usize * o.f + e);
            joint_move(j, game.moves(), n, &mut joint);
            let dist: i32 =
                (0..n).map(|k| game.moved_agent(k, state.positions[k], joint[k]).l1(target)).sum();
            if (v, dist) < (best.0, best.1) {
                best = (v, dist, j);
            }
        }
        joint_move(best.2, game.moves(), n, moves);
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}
