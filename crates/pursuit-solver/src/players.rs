//! The exact players: optimal pursuers and the optimal evader (the best responses to a given
//! player are in [`crate::best_response`]).

use crate::Solution;
use crate::solve::UNREACHABLE;
use pursuit_env::{Game, Move, Policy, Pos, Side, State};
use rand::{Rng, RngCore};
use std::sync::Arc;

/// How an optimal player chooses among its optimal moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Ties {
    /// A fixed rule (for the pursuers the least distance to the evader, for the evader the
    /// longest survival against the optimal pursuers, then the farthest from them; then the
    /// first move in order): the moves are a function of the positions, so a best response
    /// can answer them.
    #[default]
    Fixed,
    /// Uniformly at random among the optimal moves, from the side's random stream of the game
    /// (SPEC section 2): varied games that are still optimal (the pursuers capture within `V+`,
    /// the evader lasts at least `V-`), the same for the same seed. The evader's optimal moves
    /// are all those that keep `V-`. Not deterministic in the best response's sense.
    Random,
}

/// The joint pursuer move with code `code` over the game's `moves` (base 5 in 2-D, 7 in 3-D;
/// pursuer 0 in the lowest digit).
pub(crate) fn joint_move(code: usize, moves: &[Move], n: usize, out: &mut [Move]) {
    let mut c = code;
    for m in out.iter_mut().take(n) {
        *m = moves[c % moves.len()];
        c /= moves.len();
    }
}

/// The number of joint pursuer moves of `game`: `moves ^ n_pursuers`.
pub(crate) fn joint_count(game: &Game) -> usize {
    game.n_moves().pow(game.n_pursuers() as u32)
}

/// The most pursuers whose joint moves a bit set of 128 holds ([`OptimalPursuers::optimal_joint_moves`],
/// the teacher and the capacity check): 3 in 2-D (`5^3 = 125`), 2 in 3-D (`7^2 = 49`).
pub const fn most_pursuers_in_a_joint_set(dims: usize) -> usize {
    if dims == 3 { 2 } else { 3 }
}

pub(crate) fn worse(v: u16) -> u32 {
    // UNREACHABLE compares as the worst (largest) value.
    if v == UNREACHABLE { u32::MAX } else { u32::from(v) }
}

/// Pursuers that play greedily on `V+`: the joint move whose worst evader answer has the least
/// `V+` (ties: the least total L1 distance to the evader, then the first move in order). From a
/// state with `V+ = v`, capture follows within `v` rounds whatever the evader does.
#[derive(Clone)]
pub struct OptimalPursuers {
    solution: Arc<Solution>,
    ties: Ties,
}

impl OptimalPursuers {
    /// Optimal pursuers from a solution, with the fixed tie-break.
    pub fn new(solution: Arc<Solution>) -> Self {
        Self { solution, ties: Ties::Fixed }
    }

    /// Optimal pursuers that break ties as `ties` says.
    pub fn with_ties(solution: Arc<Solution>, ties: Ties) -> Self {
        Self { solution, ties }
    }

    /// The solution it plays from.
    pub fn solution(&self) -> &Arc<Solution> {
        &self.solution
    }

    /// The joint move code the fixed tie-break plays from `state`.
    pub(crate) fn fixed_choice(&self, game: &Game, state: &State) -> usize {
        let scores = self.joint_scores(game, state);
        (0..scores.len()).min_by_key(|&j| scores[j]).unwrap_or(0)
    }

    /// For every joint move (code `j`, base 5 or 7, pursuer 0 in the lowest digit): the worst `V+`
    /// the evader can answer it with, and the pursuers' total L1 distance to the evader after it.
    fn joint_scores(&self, game: &Game, state: &State) -> Vec<(u32, i32)> {
        let space = &self.solution.space;
        let n = game.n_pursuers();
        let e = space.cell(state.evader()) as usize;
        let mut cells = vec![0u16; n];
        let mut joint = vec![Move::Stay; n];
        let k_moves = space.n_moves();
        (0..joint_count(game))
            .map(|code| {
                joint_move(code, space.moves, n, &mut joint);
                let mut dist = 0;
                for k in 0..n {
                    let q = game.moved_agent(k, state.positions[k], joint[k]);
                    dist += q.l1(state.evader());
                    cells[k] = space.cell(q);
                }
                let p = space.rank_unsorted(&mut cells);
                let worst = space.evader_dest[e * k_moves..(e + 1) * k_moves]
                    .iter()
                    .map(|&d| worse(self.solution.v_upper[space.table_index(p, d as usize)]))
                    .max()
                    .unwrap_or(0);
                (worst, dist)
            })
            .collect()
    }

    /// Every optimal joint move from `state` as a bit set over joint codes (bit `j` for code
    /// `j`): those whose worst evader answer leaves the least `V+`. Capture within `V+` follows
    /// from playing any of them every round. Up to 128 joint moves: 3 pursuers in 2-D (125), 2
    /// in 3-D (49).
    pub fn optimal_joint_moves(&self, game: &Game, state: &State) -> u128 {
        assert!(
            joint_count(game) <= 128,
            "a bit set of 128 joint moves holds up to 3 pursuers in 2-D, 2 in 3-D"
        );
        let scores = self.joint_scores(game, state);
        let least = scores.iter().map(|s| s.0).min().unwrap_or(0);
        scores.iter().enumerate().filter(|(_, s)| s.0 == least).fold(0u128, |m, (j, _)| m | 1 << j)
    }
}

impl Policy for OptimalPursuers {
    fn side(&self) -> Side {
        Side::Pursuers
    }

    fn name(&self) -> String {
        optimal_name(self.ties)
    }

    fn act(&mut self, game: &Game, state: &State, rng: &mut dyn RngCore, moves: &mut [Move]) {
        let best = match self.ties {
            Ties::Fixed => self.fixed_choice(game, state),
            Ties::Random => {
                let scores = self.joint_scores(game, state);
                // Any number of joint moves (3-D with three pursuers has 343): a list, not a
                // 128-bit set.
                let least = scores.iter().map(|s| s.0).min().unwrap_or(0);
                let optimal: Vec<usize> = (0..scores.len()).filter(|&j| scores[j].0 == least).collect();
                optimal[rng.random_range(0..optimal.len())]
            }
        };
        joint_move(best, game.moves(), game.n_pursuers(), moves);
    }

    /// With the fixed tie-break, runs of states that share the pursuers' positions are served
    /// together ([`crate::batched`]); the moves are those of [`Policy::act`].
    fn act_many(&mut self, game: &Game, positions: &[Pos], rng: &mut dyn RngCore, moves: &mut [Move]) {
        if self.ties == Ties::Fixed {
            crate::batched::optimal_pursuers_many(self, game, positions, moves);
            return;
        }
        let (agents, n) = (game.n_agents(), game.n_pursuers());
        for (s, out) in positions.chunks_exact(agents).zip(moves.chunks_exact_mut(n)) {
            let state = State { positions: s.to_vec(), t: 0, status: pursuit_env::Status::Running };
            self.act(game, &state, rng, out);
        }
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        self.ties == Ties::Fixed
    }
}

/// The evader that plays greedily on `V-`: the move whose best pursuer answer leaves the largest
/// `V-`. From a state with `V- = v`, capture takes at least `v` rounds whatever the pursuers do.
///
/// Several moves often keep `V-`; among them it plays the one that survives longest against the
/// optimal pursuers (the evader's exact best response to them, where its table fits), then the
/// one farthest from the nearest pursuer, then the first. Measured on the paper's game from 1000
/// starts, the plain tie-break (distance only) is caught by the optimal pursuers after 0.91 x
/// `V+` on average, this one after 0.96 x `V+`, both after exactly `V-` by their best-response
/// pursuers.
#[derive(Clone)]
pub struct OptimalEvader {
    solution: Arc<Solution>,
    pursuers: OptimalPursuers,
    /// The evader's best response to the optimal pursuers, for the tie-break.
    against: Option<crate::best_response::BestResponseEvader>,
    ties: Ties,
}

impl OptimalEvader {
    /// The optimal evader of `game` from its solution, with the fixed tie-break.
    pub fn new(game: &Game, solution: Arc<Solution>) -> Self {
        let pursuers = OptimalPursuers::new(Arc::clone(&solution));
        let against = crate::best_response::BestResponseEvader::new(game, &pursuers).ok();
        Self { solution, pursuers, against, ties: Ties::Fixed }
    }

    /// The optimal evader that breaks ties as `ties` says (at random it needs no best
    /// response for its tie-break, so none is built).
    pub fn with_ties(game: &Game, solution: Arc<Solution>, ties: Ties) -> Self {
        match ties {
            Ties::Fixed => Self::new(game, solution),
            Ties::Random => {
                let pursuers = OptimalPursuers::new(Arc::clone(&solution));
                Self { solution, pursuers, against: None, ties }
            }
        }
    }

    /// Per move of the game, in action-index order: the least `V-` the pursuers can answer it with, how long
    /// it survives then against the optimal pursuers within `max_steps` rounds from the start
    /// (`u32::MAX`: escapes), and its distance to the nearest pursuer.
    fn ranked(&self, game: &Game, state: &State) -> Vec<(u32, u32, i32)> {
        let scores = self.move_scores(game, state);
        let mut next: Vec<Pos> = match &self.against {
            Some(_) => {
                let mut joint = vec![Move::Stay; game.n_pursuers()];
                let best = self.pursuers.fixed_choice(game, state);
                joint_move(best, game.moves(), game.n_pursuers(), &mut joint);
                (0..game.n_pursuers()).map(|k| game.moved_agent(k, state.positions[k], joint[k])).collect()
            }
            None => Vec::new(),
        };
        game.moves()
            .iter()
            .zip(scores)
            .map(|(&m, (least, nearest))| {
                next.push(game.moved_agent(game.evader(), state.evader(), m));
                let survival = self.survival(game, &next);
                next.pop();
                (least, survival, nearest)
            })
            .collect()
    }

    /// The optimal pursuers it answers in its tie-break (fixed ties).
    pub(crate) fn pursuers(&self) -> &OptimalPursuers {
        &self.pursuers
    }

    /// How long the evader survives against the optimal pursuers from `positions` (the
    /// pursuers after their move, then the evader after its own): 0 if captured there,
    /// `u32::MAX` if it escapes; 0 for every move without the best response (no tie-break).
    pub(crate) fn survival(&self, game: &Game, positions: &[Pos]) -> u32 {
        let Some(br) = &self.against else { return 0 };
        let (pursuers, e) = (&positions[..game.n_pursuers()], positions[game.n_pursuers()]);
        if pursuers.iter().any(|&q| game.within_capture(q, e)) {
            0
        } else {
            // Counted as from the first round, whatever the round: the evader stays a function
            // of the positions alone (what `is_deterministic` promises and the best response
            // against it needs); at round 0, where the teacher asks, nothing changes.
            br.capture_time(positions, 1).map_or(u32::MAX, |v| v + 1)
        }
    }

    /// For each of the evader's moves, in action-index order: the least `V-` the pursuers can
    /// answer it with, and its distance to the nearest pursuer after it.
    fn move_scores(&self, game: &Game, state: &State) -> Vec<(u32, i32)> {
        let space = &self.solution.space;
        let n = game.n_pursuers();
        // The placements the pursuers can reach, once.
        let mut cells = vec![0u16; n];
        let mut joint = vec![Move::Stay; n];
        let mut reach = Vec::with_capacity(joint_count(game));
        for code in 0..joint_count(game) {
            joint_move(code, game.moves(), n, &mut joint);
            for k in 0..n {
                cells[k] = space.cell(game.moved_agent(k, state.positions[k], joint[k]));
            }
            reach.push(space.rank_unsorted(&mut cells));
        }
        let ev = game.evader();
        game.moves()
            .iter()
            .map(|&m| {
                let q = game.moved_agent(ev, state.evader(), m);
                let d = space.cell(q) as usize;
                let least = reach
                    .iter()
                    .map(|&p| worse(self.solution.v_lower[space.table_index(p, d)]))
                    .min()
                    .unwrap_or(0);
                let nearest = state.pursuers().iter().map(|p| p.l1(q)).min().unwrap_or(0);
                (least, nearest)
            })
            .collect()
    }

    /// Every optimal move from `state` as a bit set over the game's moves (bit `m` for move
    /// index `m`): those whose best pursuer answer leaves the largest `V-` and, among them,
    /// that survive longest against the optimal pursuers.
    pub fn optimal_moves(&self, game: &Game, state: &State) -> u8 {
        self.move_sets(game, state).1
    }

    /// The moves that keep `V-` (those whose best pursuer answer leaves the largest `V-`), and
    /// among them the ones that also survive longest against the optimal pursuers, as bit sets.
    pub fn move_sets(&self, game: &Game, state: &State) -> (u8, u8) {
        Self::sets_of_ranked(self.ranked(game, state))
    }

    /// [`OptimalEvader::move_sets`] from the moves' ranking ([`OptimalEvader::ranked`]).
    pub(crate) fn sets_of_ranked(ranked: Vec<(u32, u32, i32)>) -> (u8, u8) {
        let most = ranked.iter().map(|r| r.0).max().unwrap_or(0);
        let best = ranked.iter().map(|r| (r.0, r.1)).max().unwrap_or((0, 0));
        let set = |keep: &dyn Fn(&(u32, u32, i32)) -> bool| {
            ranked.iter().enumerate().filter(|(_, r)| keep(r)).fold(0u8, |m, (i, _)| m | 1 << i)
        };
        (set(&|r| r.0 == most), set(&|r| (r.0, r.1) == best))
    }
}

impl Policy for OptimalEvader {
    fn name(&self) -> String {
        optimal_name(self.ties)
    }

    fn side(&self) -> Side {
        Side::Evader
    }

    fn act(&mut self, game: &Game, state: &State, rng: &mut dyn RngCore, moves: &mut [Move]) {
        if self.ties == Ties::Random {
            let scores = self.move_scores(game, state);
            let most = scores.iter().map(|r| r.0).max().unwrap_or(0);
            let keep: Vec<usize> = (0..scores.len()).filter(|&m| scores[m].0 == most).collect();
            moves[0] = game.moves()[keep[rng.random_range(0..keep.len())]];
            return;
        }
        let ranked = self.ranked(game, state);
        let mut best = (0u32, 0u32, i32::MIN, Move::Stay);
        for (m, &(least, survival, nearest)) in game.moves().iter().zip(&ranked) {
            if (least, survival, nearest) > (best.0, best.1, best.2) {
                best = (least, survival, nearest, *m);
            }
        }
        moves[0] = best.3;
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    fn is_deterministic(&self) -> bool {
        self.ties == Ties::Fixed
    }
}

/// An optimal player's name, as the command line gives it.
fn optimal_name(ties: Ties) -> String {
    match ties {
        Ties::Fixed => "optimal".to_owned(),
        Ties::Random => "optimal:random-ties".to_owned(),
    }
}
