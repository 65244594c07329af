//! The optimal players over many states at once: what [`OptimalPursuers::act`],
//! [`OptimalPursuers::optimal_joint_moves`] and [`OptimalEvader::move_sets`] compute state by
//! state, for runs of states that share the pursuers' positions (the evader's cell varying
//! fastest, as the best responses and the teacher enumerate them).
//!
//! Per state, those functions rank the placement every joint pursuer move reaches, map it to
//! its representative, and read the values of the evader's answers: for three pursuers in
//! 2-D, 125 placements and about 1,900 table reads a state, 100 M times on the paper's board
//! with three pursuers (R7's league setup ran for more than 20 minutes on 2 cores, unfinished;
//! the teacher's tables are now 154 s of it, 6.1x faster than state by state on 6 x 6). With the
//! pursuers fixed, the placements and their rows of values (mapped by their symmetries, one
//! entry per evader cell) do not depend on the evader, so [`Around`] computes them once for
//! every evader cell: a row per joint move, then each state reads its answers' entries from
//! those rows. The per-state functions stay the reference; the tests compare the two on every
//! state of small games.

use crate::players::{OptimalEvader, OptimalPursuers, joint_count, joint_move, worse};
use pursuit_env::{Game, Move, Pos};

/// Runs shorter than this are served state by state: building the rows costs about as much
/// as this many states computed one at a time.
const LEAST_RUN: usize = 8;

/// The optimal players' scores with the pursuers at fixed positions, for every evader cell.
#[derive(Default)]
pub(crate) struct Around {
    /// The free cells `F`.
    f: usize,
    /// The pursuers.
    n: usize,
    /// `moved[j * n + k]`: pursuer `k`'s position after joint move `j`.
    moved: Vec<Pos>,
    /// `worst[j * F + e]`: the worst `V+` (as [`worse`] orders it) the evader on cell `e` can
    /// answer joint move `j` with.
    worst: Vec<u32>,
    /// `least_lower[c]`: the least `V-` a joint move leaves with the evader moved to cell `c`
    /// (with the evader's scores only).
    least_lower: Vec<u32>,
    /// One joint move's row of values over the evader's cells (scratch).
    row: Vec<u32>,
}

impl Around {
    /// The scores of the pursuers at `pursuers` (and, with `lower`, the evader's `V-` scores).
    pub(crate) fn new_at(&mut self, optimal: &OptimalPursuers, game: &Game, pursuers: &[Pos], lower: bool) {
        let solution = optimal.solution();
        let space = &solution.space;
        let (f, n, km) = (space.cells.len(), game.n_pursuers(), space.n_moves());
        let joints = joint_count(game);
        (self.f, self.n) = (f, n);
        self.moved.clear();
        self.worst.resize(joints * f, 0);
        self.row.resize(f, 0);
        self.least_lower.clear();
        if lower {
            self.least_lower.resize(f, u32::MAX);
        }
        let mut joint = vec![Move::Stay; n];
        let mut cells = vec![0u16; n];
        for code in 0..joints {
            joint_move(code, space.moves, n, &mut joint);
            for k in 0..n {
                let q = game.moved_agent(k, pursuers[k], joint[k]);
                self.moved.push(q);
                cells[k] = space.cell(q);
            }
            let (r, g) = space.canonical(space.rank_unsorted(&mut cells));
            // `Space::table_index(p, c)` for every evader cell `c`.
            let (base, map) = (r * f, &space.symmetries.maps[g]);
            for (v, &m) in self.row.iter_mut().zip(map.iter()) {
                *v = worse(solution.v_upper[base + m as usize]);
            }
            if lower {
                for (least, &m) in self.least_lower.iter_mut().zip(map.iter()) {
                    *least = (*least).min(worse(solution.v_lower[base + m as usize]));
                }
            }
            let worst = &mut self.worst[code * f..(code + 1) * f];
            for (e, w) in worst.iter_mut().enumerate() {
                *w = space.evader_dest[e * km..(e + 1) * km]
                    .iter()
                    .map(|&d| self.row[d as usize])
                    .max()
                    .unwrap_or(0);
            }
        }
    }

    /// The least worst `V+` over the joint moves, with the evader on cell `e`.
    fn least(&self, e: usize) -> u32 {
        self.worst[e..].iter().step_by(self.f).copied().min().unwrap_or(0)
    }

    /// The fixed tie-break's joint move ([`OptimalPursuers::act`]) with the evader on cell `e`
    /// at `evader`: the least worst `V+`, then the least total distance to the evader, then the
    /// first code.
    pub(crate) fn best(&self, e: usize, evader: Pos) -> usize {
        let n = self.n;
        let mut best = (u32::MAX, i32::MAX, 0);
        for (j, &w) in self.worst[e..].iter().step_by(self.f).enumerate() {
            if w > best.0 {
                continue;
            }
            let dist: i32 = self.moved[j * n..(j + 1) * n].iter().map(|q| q.l1(evader)).sum();
            if (w, dist) < (best.0, best.1) {
                best = (w, dist, j);
            }
        }
        best.2
    }

    /// The optimal joint moves with the evader on cell `e` ([`OptimalPursuers::optimal_joint_moves`]).
    fn optimal_joint_moves(&self, e: usize) -> u128 {
        let least = self.least(e);
        self.worst[e..]
            .iter()
            .step_by(self.f)
            .enumerate()
            .filter(|(_, w)| **w == least)
            .fold(0u128, |m, (j, _)| m | 1 << j)
    }
}

/// The runs of consecutive states of `positions` (rows of `agents`) that share their first `n`
/// positions (the pursuers'), in order: each as its first state's index and its length.
fn runs(positions: &[Pos], agents: usize, n: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
    let states = positions.len() / agents;
    let mut at = 0;
    std::iter::from_fn(move || {
        if at == states {
            return None;
        }
        let first = &positions[at * agents..at * agents + n];
        let len = positions[at * agents..].chunks_exact(agents).take_while(|s| &s[..n] == first).count();
        at += len;
        Some((at - len, len))
    })
}

/// [`OptimalPursuers::act`]'s moves with the fixed tie-break in every state of `positions`
/// (rows of pursuers, then the evader) into `moves` (rows of the pursuers' moves).
pub(crate) fn optimal_pursuers_many(
    optimal: &OptimalPursuers,
    game: &Game,
    positions: &[Pos],
    moves: &mut [Move],
) {
    let (agents, n) = (game.n_agents(), game.n_pursuers());
    let space = &optimal.solution().space;
    let mut around = Around::default();
    for (at, run) in runs(positions, agents, n) {
        let (states, out) =
            (&positions[at * agents..(at + run) * agents], &mut moves[at * n..(at + run) * n]);
        if run < LEAST_RUN {
            for (s, m) in states.chunks_exact(agents).zip(out.chunks_exact_mut(n)) {
                let state =
                    pursuit_env::State { positions: s.to_vec(), t: 0, status: pursuit_env::Status::Running };
                joint_move(optimal.fixed_choice(game, &state), game.moves(), n, m);
            }
        } else {
            around.new_at(optimal, game, &states[..n], false);
            for (s, m) in states.chunks_exact(agents).zip(out.chunks_exact_mut(n)) {
                let best = around.best(space.cell(s[n]) as usize, s[n]);
                joint_move(best, game.moves(), n, m);
            }
        }
    }
}

/// The teacher's sets in every state of `positions` (rows of pursuers, then the evader; none
/// captured): the optimal joint pursuer moves ([`OptimalPursuers::optimal_joint_moves`]) and
/// the evader's two sets ([`OptimalEvader::move_sets`]), as those functions give them, for
/// `evader` (fixed ties) and the optimal pursuers it answers.
pub fn optimal_sets_many(evader: &OptimalEvader, game: &Game, positions: &[Pos]) -> Vec<(u128, (u8, u8))> {
    assert!(joint_count(game) <= 128, "a bit set of 128 joint moves holds up to 3 pursuers in 2-D, 2 in 3-D");
    let (agents, n) = (game.n_agents(), game.n_pursuers());
    let optimal = evader.pursuers();
    let space = &optimal.solution().space;
    let mut out = Vec::with_capacity(positions.len() / agents);
    let mut around = Around::default();
    let mut next = Vec::with_capacity(agents);
    for (at, run) in runs(positions, agents, n) {
        let states = &positions[at * agents..(at + run) * agents];
        if run < LEAST_RUN {
            for s in states.chunks_exact(agents) {
                let state =
                    pursuit_env::State { positions: s.to_vec(), t: 0, status: pursuit_env::Status::Running };
                out.push((optimal.optimal_joint_moves(game, &state), evader.move_sets(game, &state)));
            }
        } else {
            around.new_at(optimal, game, &states[..n], true);
            for s in states.chunks_exact(agents) {
                let (p, e_pos) = (&s[..n], s[n]);
                let e = space.cell(e_pos) as usize;
                // The optimal pursuers' next positions, for the evader's survival against them.
                let best = around.best(e, e_pos);
                next.clear();
                next.extend_from_slice(&around.moved[best * n..(best + 1) * n]);
                let ranked = game.moves().iter().map(|&m| {
                    let q = game.moved_agent(game.evader(), e_pos, m);
                    let least = around.least_lower[space.cell(q) as usize];
                    let nearest = p.iter().map(|x| x.l1(q)).min().unwrap_or(0);
                    next.push(q);
                    let survival = evader.survival(game, &next);
                    next.pop();
                    (least, survival, nearest)
                });
                out.push((around.optimal_joint_moves(e), OptimalEvader::sets_of_ranked(ranked.collect())));
            }
        }
    }
    out
}
