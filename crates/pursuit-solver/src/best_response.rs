//! The exact best responses: the evader's best response to a deterministic pursuer team, and
//! the pursuers' best response to a deterministic evader.
//!
//! With one side's moves a function of the positions, the other side faces a one-player
//! problem over *ordered* states `s = (p_0, ..., p_{n-1}, e)` (the fixed side's policy may tell
//! the pursuers apart). With `h` rounds left its value is
//!
//! - evader: `U_h(s) = 0` if captured, "escapes" if `h = 0`, else `1 + max_m U_{h-1}(P(s), e + m)`,
//!   where `P(s)` is where the pursuers' policy takes them;
//! - pursuers: `U_h(s) = 0` if captured, "escapes" if `h = 0`, else
//!   `1 + min_J U_{h-1}(p + J, E(s))`, where `E(s)` is where the evader's policy takes it (the
//!   moves are simultaneous, but a best response knows the deterministic policy it answers, so
//!   it knows the evader's move).
//!
//! The fixed side does not look at the round, so the problem is stationary and one number per
//! state holds every `U_h`: the *level* `L(s)`, the least `k` with `U_k(s)` a capture (the
//! capture time under the best response when there is no horizon). Then `U_h(s) = L(s)` if
//! `L(s) <= h` and "escapes" otherwise, by induction on `h`. The tables hold `L` in one byte a
//! state (levels above `max_steps` are all "escapes"), where a table per round held
//! `max_steps + 1` bytes: a hundred times less for E5's 20 x 20 board.
//!
//! The levels are found the way the solver finds `V+` ([`crate::solve`]): `W_k`, the states of
//! level at most `k`, grows sweep by sweep from the captured states `W_0`, as one bit set over
//! the evader's cells per pursuer code:
//!
//! - evader: `s in W_k` iff every move `m` lands in `W_{k-1}` after the pursuers' move, that is
//!   `e in H(P(s))` with `H(q) = AND_m shift_m(W_{k-1}(q))`, one pass of shifted word
//!   operations per code;
//! - pursuers: `s in W_k` iff some joint move lands in `W_{k-1}`, that is `E(s) in A(p)` with
//!   `A(p) = OR_{q in N(p)} W_{k-1}(q)` over the codes `N(p)` one joint move reaches.
//!
//! Each sweep then reads one bit per unresolved state. The bits are over the cells of the box
//! (blocked ones never set), so a move is a shift of the whole row: by `+1` for a step right,
//! `+width` for a step up, `0` where a wall stops the agent. The sweeps stop at `max_steps` or
//! at one that adds no state, after which none would. Each is a pure function of the previous
//! sets, so the tables do not depend on the thread count.
//!
//! A state is coded as every table over ordered states codes it ([`crate::ordered`]):
//! `s = p * F + e` over the `F` free cells, `p` the pursuer code (pursuer 0 its most
//! significant digit).

use crate::SolveError;
use crate::ordered::OrderedStates;
use crate::players::{joint_count, joint_move};
use crate::rows::{Rows, bit};
use pursuit_env::{Boundary, Game, Move, Policy, Pos, Side, State, Status};
use rand::RngCore;
use rayon::prelude::*;
use std::sync::Arc;

/// "Escapes": the evader survives the remaining rounds.
const ESCAPES: u8 = u8::MAX;

/// The value of a state of level `level` with `h` rounds left.
#[inline]
fn within(level: u8, h: usize) -> u8 {
    if usize::from(level) <= h { level } else { ESCAPES }
}

/// The ordered states of a game, each agent's moves over its free cells, and the bit sets over
/// the box's cells that the sweeps work on.
#[derive(Clone, Debug)]
struct Ordered {
    codes: OrderedStates,
    /// Free cells `F`.
    f: usize,
    /// Pursuers.
    n: usize,
    /// `F^(n + 1)`.
    states: usize,
    /// Pursuer codes, `F^n`.
    pursuer_codes: usize,
    max_steps: usize,
    moves: &'static [Move],
    /// `dest[k][i * moves + m]`: agent `k`'s free cell after move `m` from free cell `i`.
    dest: Vec<Vec<u32>>,
    /// The sweeps' rows: bit sets over the box's cells.
    rows: Rows,
}

impl Ordered {
    /// The bytes of a best response's tables over `game`: per state its level and `per_state`
    /// more bytes (the answered side's moves), and three rows of bits per pursuer code.
    fn bytes(game: &Game, per_state: u64) -> u64 {
        let f = game.free_cells().len() as u64;
        let codes = f.checked_pow(game.n_pursuers() as u32).unwrap_or(u64::MAX);
        let words = (game.n_cells() as u64).div_ceil(64);
        codes
            .saturating_mul(f)
            .saturating_mul(1 + per_state)
            .saturating_add(codes.saturating_mul(words).saturating_mul(3 * 8))
    }

    /// Checks that the best responses of `game` can be tabulated (a bounded game, `max_steps`
    /// below 255, pursuer codes that fit `u32`, within the memory budget with `per_state`
    /// bytes a state besides its level) and builds the tables' view of it.
    fn of(game: &Game, per_state: u64) -> Result<Self, SolveError> {
        if game.config().boundary != Boundary::Bounded {
            return Err(SolveError::Unbounded(game.config().boundary));
        }
        let max_steps = game.config().max_steps as usize;
        if max_steps >= usize::from(ESCAPES) {
            return Err(SolveError::TooManyRounds { max_steps, limit: usize::from(ESCAPES) });
        }
        let f = game.free_cells().len();
        if f >= usize::from(u16::MAX) {
            return Err(SolveError::TooManyCells { cells: f, limit: usize::from(u16::MAX) - 1 });
        }
        let n = game.n_pursuers();
        let codes = (f as u64).checked_pow(n as u32).unwrap_or(u64::MAX);
        if codes > u64::from(u32::MAX) {
            return Err(SolveError::TooManyCodes { codes, limit: u64::from(u32::MAX) });
        }
        let states = codes.saturating_mul(f as u64);
        pursuit_io::limits::check_memory(
            format!("the best response of this game ({states} ordered states)"),
            Self::bytes(game, per_state),
            "use a smaller grid or fewer pursuers",
        )?;
        let codes = OrderedStates::new(game).expect("counted above");
        let moves = game.moves();
        let cell = |p: Pos| codes.cell(p).expect("a move ends on a free cell") as u32;
        let dest: Vec<Vec<u32>> = (0..game.n_agents())
            .map(|k| {
                (0..f)
                    .flat_map(|i| moves.iter().map(move |&m| (i, m)))
                    .map(|(i, m)| cell(game.moved_agent(k, codes.cell_at(i), m)))
                    .collect()
            })
            .collect();
        let ev = game.evader();
        let rows = Rows::new(game, game.free_cells(), |i, m| dest[ev][i * moves.len() + m] as usize);
        Ok(Self {
            f,
            n,
            states: states as usize,
            pursuer_codes: codes.states() / f,
            max_steps,
            moves,
            dest,
            rows,
            codes,
        })
    }

    /// The positions of state `s` (pursuers, then the evader).
    fn decode(&self, s: usize, out: &mut Vec<Pos>) {
        self.codes.decode_into(s, out);
    }

    /// The state of `positions` (agents of the game on its free cells).
    fn code(&self, positions: &[Pos]) -> usize {
        self.codes.code(positions).expect("a state of the game: every agent on a free cell")
    }

    /// Agent `k`'s free cell after move `m` (index into the game's moves) from free cell `i`.
    #[inline]
    fn moved(&self, k: usize, i: usize, m: usize) -> usize {
        self.dest[k][i * self.moves.len() + m] as usize
    }

    /// The captured states as rows: `W_0(p)` holds the cells within the capture radius of a
    /// pursuer of code `p`.
    fn captured_rows(&self, game: &Game) -> Vec<u64> {
        let (f, w) = (self.f, self.rows.words);
        let mut near = vec![0u64; f * w];
        for c in 0..f {
            for e in 0..f {
                if game.within_capture(self.codes.cell_at(c), self.codes.cell_at(e)) {
                    self.rows.put(&mut near[c * w..(c + 1) * w], e);
                }
            }
        }
        let mut rows = vec![0u64; self.pursuer_codes * w];
        rows.par_chunks_mut(w).enumerate().for_each(|(p, row)| {
            let mut code = p;
            for _ in 0..self.n {
                let c = code % f;
                code /= f;
                for (r, &x) in row.iter_mut().zip(&near[c * w..(c + 1) * w]) {
                    *r |= x;
                }
            }
        });
        rows
    }

    /// The levels of the captured states (0) and of the rest ("escapes" until found).
    fn initial_levels(&self, won: &[u64]) -> Vec<u8> {
        let mut levels = vec![ESCAPES; self.states];
        levels.par_chunks_mut(self.f).zip(won.par_chunks(self.rows.words)).for_each(|(l, row)| {
            for (i, v) in l.iter_mut().enumerate() {
                if self.rows.has(row, i) {
                    *v = 0;
                }
            }
        });
        levels
    }

    /// Asks `fixed` (a deterministic policy of one side) for its moves in every state not
    /// captured, in batches ([`Policy::act_many`]), and maps them: `value(positions, moves)`
    /// gives the value stored (the default for captured states). In parallel, each worker with
    /// its own copy of the policy.
    ///
    /// The tables hold one move per state, so the policy must be what
    /// [`Policy::is_deterministic`] promises: a function of the positions alone, not of the
    /// round, its memory or its random stream. That promise is checked, not trusted: at every
    /// 61st state a second fresh copy is asked one state at a time ([`Policy::act`]) in
    /// another round (the last) with another random stream, and a move different from the
    /// batch's refuses the policy. So the batched moves are also checked against the ones the
    /// player plays in a game.
    fn over_states<T: Copy + Default + Send>(
        &self,
        game: &Game,
        fixed: &dyn Policy,
        won: &[u64],
        value: impl Fn(&[Pos], &[Move]) -> T + Sync,
    ) -> Result<Vec<T>, SolveError> {
        const CHUNK: usize = 4096;
        let mut out = vec![T::default(); self.states];
        let side = fixed.side();
        let width = side.agents(game).len();
        let agents = self.n + 1;
        let stream = match side {
            Side::Pursuers => pursuit_env::seed::Stream::Pursuers,
            Side::Evader => pursuit_env::seed::Stream::Evader,
        };
        let broken = std::sync::atomic::AtomicBool::new(false);
        out.par_chunks_mut(CHUNK).enumerate().for_each_init(
            || {
                (
                    fixed.fresh(),
                    pursuit_env::seed::stream_rng(0, stream),
                    pursuit_env::seed::stream_rng(1, stream),
                )
            },
            |(policy, rng, other_rng), (c, vals)| {
                let mut one = Vec::with_capacity(agents);
                let mut positions = Vec::with_capacity(vals.len() * agents);
                let mut asked = Vec::with_capacity(vals.len());
                for i in 0..vals.len() {
                    let s = c * CHUNK + i;
                    let (p, e) = (s / self.f, s % self.f);
                    let w = self.rows.words;
                    if self.rows.has(&won[p * w..(p + 1) * w], e) {
                        continue;
                    }
                    self.decode(s, &mut one);
                    positions.extend_from_slice(&one);
                    asked.push(i);
                }
                let mut moves = vec![Move::Stay; asked.len() * width];
                policy.act_many(game, &positions, rng, &mut moves);
                let mut again = vec![Move::Stay; width];
                for (r, &i) in asked.iter().enumerate() {
                    let (state, chosen) =
                        (&positions[r * agents..(r + 1) * agents], &moves[r * width..(r + 1) * width]);
                    if (c * CHUNK + i).is_multiple_of(61) {
                        let state = State {
                            positions: state.to_vec(),
                            t: self.max_steps.saturating_sub(1) as u32,
                            status: Status::Running,
                        };
                        fixed.fresh().act(game, &state, other_rng, &mut again);
                        if again != chosen {
                            broken.store(true, std::sync::atomic::Ordering::Relaxed);
                        }
                    }
                    vals[i] = value(state, chosen);
                }
            },
        );
        if broken.into_inner() {
            return Err(SolveError::NotDeterministic {
                side: side_name(side),
                name: format!(
                    "'{}' (it says it is, but its move at a state changed with the round or the random stream, or its batched moves differ from its moves one state at a time)",
                    fixed.name()
                ),
            });
        }
        Ok(out)
    }

    /// Grows `won` (the rows of `W_0`) sweep by sweep to `W_k` for `k` up to `max_steps`,
    /// writing each state's level into `levels`, until a sweep adds nothing. `reach(p, row,
    /// scratch)` fills `scratch` with the row a state of code `p` must find its bit in;
    /// `target(s)` is the bit a state must find there (`p` and the bit are in the module's
    /// documentation, per side). Returns the number of sweeps that added states.
    fn sweeps(
        &self,
        won: &mut Vec<u64>,
        levels: &mut [u8],
        reach: impl Fn(usize, &[u64], &mut [u64]) + Sync,
        target: impl Fn(usize) -> usize + Sync,
    ) -> usize {
        let w = self.rows.words;
        let mut scratch = vec![0u64; won.len()];
        let mut next = vec![0u64; won.len()];
        for k in 1..=self.max_steps {
            {
                let prev: &[u64] = won;
                scratch.par_chunks_mut(w).enumerate().for_each(|(p, row)| reach(p, prev, row));
            }
            let scratch = &scratch;
            let prev: &[u64] = won;
            let grew = next
                .par_chunks_mut(w)
                .zip(levels.par_chunks_mut(self.f))
                .enumerate()
                .map(|(p, (row, level))| {
                    row.copy_from_slice(&prev[p * w..(p + 1) * w]);
                    let mut grew = false;
                    for j in 0..w {
                        let mut open = self.rows.free[j] & !row[j];
                        while open != 0 {
                            let b = j * 64 + open.trailing_zeros() as usize;
                            open &= open - 1;
                            let i = self.rows.free_of[b] as usize;
                            let t = target(p * self.f + i);
                            if bit(&scratch[t / (64 * w) * w..], t % (64 * w)) {
                                row[j] |= 1 << (b % 64);
                                level[i] = k as u8;
                                grew = true;
                            }
                        }
                    }
                    grew
                })
                .reduce(|| false, |a, b| a || b);
            std::mem::swap(won, &mut next);
            if !grew {
                return k - 1;
            }
        }
        self.max_steps
    }
}

/// Where the time of building a best response went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildTime {
    /// Asking the answered player for its moves in every state, seconds.
    pub moves_seconds: f64,
    /// The sweeps that find every state's level, seconds.
    pub sweeps_seconds: f64,
    /// Sweeps that added states.
    pub sweeps: usize,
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

/// Bytes per state of the evader's best response besides its level: the pursuers' next code.
const EVADER_PER_STATE: u64 = 4;
/// Bytes per state of the pursuers' best response besides its level: the evader's next cell.
const PURSUERS_PER_STATE: u64 = 2;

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
    /// `next_p[s]`: the pursuer code the policy moves to from `s` (0 for a captured state).
    next_p: Vec<u32>,
    /// `levels[s] = L(s)`.
    levels: Vec<u8>,
    time: BuildTime,
}

impl BestResponseEvader {
    /// Whether the best responses of `game` can be tabulated: a bounded game, `max_steps`
    /// below 255, and tables within the memory budget.
    pub fn check_size(game: &Game) -> Result<(), SolveError> {
        Ordered::of(game, EVADER_PER_STATE).map(|_| ())
    }

    /// The bytes this best response takes for `game` (the level and the pursuers' next code
    /// of every state, the sweeps' rows), without building anything.
    pub fn estimate_bytes(game: &Game) -> u64 {
        Ordered::bytes(game, EVADER_PER_STATE)
    }

    /// The best response of the evader of `game` to `pursuers`.
    pub fn new(game: &Game, pursuers: &dyn Policy) -> Result<Self, SolveError> {
        check_fixed(pursuers, Side::Pursuers, "the evader's best response")?;
        let t0 = std::time::Instant::now();
        let o = Ordered::of(game, EVADER_PER_STATE)?;
        let mut won = o.captured_rows(game);
        let mut levels = o.initial_levels(&won);
        let next_p = o.over_states(game, pursuers, &won, |positions, moves| {
            let mut code = 0usize;
            for k in 0..o.n {
                let q = game.moved_agent(k, positions[k], moves[k]);
                code = code * o.f + o.codes.cell(q).expect("a move ends on a free cell");
            }
            code as u32
        })?;
        let t1 = std::time::Instant::now();
        let w = o.rows.words;
        let row_bits = 64 * w;
        let sweeps = o.sweeps(
            &mut won,
            &mut levels,
            // H(q): the cells all of whose moves land in W(q).
            |q, prev, out| o.rows.all_moves_in(&prev[q * w..(q + 1) * w], out),
            |s| next_p[s] as usize * row_bits + o.rows.bit_of[s % o.f] as usize,
        );
        let time = BuildTime {
            moves_seconds: (t1 - t0).as_secs_f64(),
            sweeps_seconds: t1.elapsed().as_secs_f64(),
            sweeps,
        };
        Ok(Self {
            table: Arc::new(EvaderTable { ordered: o, pursuers: pursuers.name(), next_p, levels, time }),
        })
    }

    /// The capture time the best response achieves from `positions` at round `t`, or `None`
    /// if the evader escapes until `max_steps`.
    pub fn capture_time(&self, positions: &[Pos], t: u32) -> Option<u32> {
        let t_ = &self.table;
        let o = &t_.ordered;
        let v = within(t_.levels[o.code(positions)], o.max_steps.saturating_sub(t as usize));
        (v != ESCAPES).then_some(u32::from(v))
    }

    /// The pursuer player this evader answers.
    pub fn answers(&self) -> &str {
        &self.table.pursuers
    }

    /// Where the time of building it went.
    pub fn build_time(&self) -> BuildTime {
        self.table.time
    }
}

impl Policy for BestResponseEvader {
    fn name(&self) -> String {
        "best-response".to_owned()
    }

    fn side(&self) -> Side {
        Side::Evader
    }

    fn act(&mut self, _game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let t = &self.table;
        let o = &t.ordered;
        let s = o.code(&state.positions);
        let h = o.max_steps.saturating_sub(state.t as usize).max(1);
        let p = t.next_p[s] as usize;
        let mut best = (0u8, Move::Stay);
        for (m, &mv) in o.moves.iter().enumerate() {
            let d = o.moved(o.n, s % o.f, m);
            let v = within(t.levels[p * o.f + d], h - 1);
            if v > best.0 {
                best = (v, mv);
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
    /// `next_e[s]`: the evader's free cell after its move from `s` (0 for a captured state).
    next_e: Vec<u16>,
    levels: Vec<u8>,
    time: BuildTime,
}

impl BestResponsePursuers {
    /// The bytes this best response takes for `game`, without building anything.
    pub fn estimate_bytes(game: &Game) -> u64 {
        Ordered::bytes(game, PURSUERS_PER_STATE)
    }

    /// The best response of the pursuers of `game` to `evader`.
    pub fn new(game: &Game, evader: &dyn Policy) -> Result<Self, SolveError> {
        check_fixed(evader, Side::Evader, "the pursuers' best response")?;
        let t0 = std::time::Instant::now();
        let o = Ordered::of(game, PURSUERS_PER_STATE)?;
        let mut won = o.captured_rows(game);
        let mut levels = o.initial_levels(&won);
        let ev = game.evader();
        let next_e = o.over_states(game, evader, &won, |positions, moves| {
            o.codes.cell(game.moved_agent(ev, positions[o.n], moves[0])).expect("a move ends on a free cell")
                as u16
        })?;
        // Each pursuer's distinct cells one move away, by cell: the codes one joint move
        // reaches are their products.
        let near: Vec<Vec<Vec<u32>>> = (0..o.n)
            .map(|k| {
                (0..o.f)
                    .map(|i| {
                        let mut d: Vec<u32> = (0..o.moves.len()).map(|m| o.moved(k, i, m) as u32).collect();
                        d.sort_unstable();
                        d.dedup();
                        d
                    })
                    .collect()
            })
            .collect();
        let t1 = std::time::Instant::now();
        let (w, f, n) = (o.rows.words, o.f, o.n);
        let row_bits = 64 * w;
        let sweeps = o.sweeps(
            &mut won,
            &mut levels,
            // A(p): the union of W over the codes one joint move reaches.
            |p, prev, out| {
                out.fill(0);
                let mut cells = [0usize; 8];
                let mut code = p;
                for k in (0..n).rev() {
                    cells[k] = code % f;
                    code /= f;
                }
                let lists: Vec<&[u32]> = (0..n).map(|k| near[k][cells[k]].as_slice()).collect();
                let mut at = [0usize; 8];
                loop {
                    let q = (0..n).fold(0usize, |c, k| c * f + lists[k][at[k]] as usize);
                    for (o_, &x) in out.iter_mut().zip(&prev[q * w..(q + 1) * w]) {
                        *o_ |= x;
                    }
                    // The next joint destination, odometer-wise.
                    let mut k = n;
                    loop {
                        if k == 0 {
                            return;
                        }
                        k -= 1;
                        at[k] += 1;
                        if at[k] < lists[k].len() {
                            break;
                        }
                        at[k] = 0;
                    }
                }
            },
            |s| (s / f) * row_bits + o.rows.bit_of[next_e[s] as usize] as usize,
        );
        let time = BuildTime {
            moves_seconds: (t1 - t0).as_secs_f64(),
            sweeps_seconds: t1.elapsed().as_secs_f64(),
            sweeps,
        };
        Ok(Self { table: Arc::new(PursuerTable { ordered: o, evader: evader.name(), next_e, levels, time }) })
    }

    /// The capture time these pursuers achieve from `positions` at round `t`, or `None` if the
    /// evader escapes them until `max_steps`.
    pub fn capture_time(&self, positions: &[Pos], t: u32) -> Option<u32> {
        let t_ = &self.table;
        let o = &t_.ordered;
        let v = within(t_.levels[o.code(positions)], o.max_steps.saturating_sub(t as usize));
        (v != ESCAPES).then_some(u32::from(v))
    }

    /// The evader player these pursuers answer.
    pub fn answers(&self) -> &str {
        &self.table.evader
    }

    /// Where the time of building it went.
    pub fn build_time(&self) -> BuildTime {
        self.table.time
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
        let e = if t.levels[s] == 0 { s % o.f } else { t.next_e[s] as usize };
        let target = o.codes.cell_at(e);
        let cells: Vec<usize> =
            state.positions[..n].iter().map(|&p| o.codes.cell(p).expect("a free cell")).collect();
        let mut best = (u8::MAX, i32::MAX, 0usize);
        for j in 0..joint_count(game) {
            let mut code = 0usize;
            let mut dist = 0i32;
            for k in 0..n {
                // Pursuer k's move is digit k of the joint code (pursuer 0 the lowest).
                let m = j / o.moves.len().pow(k as u32) % o.moves.len();
                let c = o.moved(k, cells[k], m);
                code = code * o.f + c;
                dist += o.codes.cell_at(c).l1(target);
            }
            let v = within(t.levels[code * o.f + e], h - 1);
            if (v, dist) < (best.0, best.1) {
                best = (v, dist, j);
            }
        }
        joint_move(best.2, o.moves, n, moves);
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}
