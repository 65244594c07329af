//! The exact players: optimal pursuers and the optimal evader (the best responses to a given
//! player are in [`crate::best_response`]).

use crate::Solution;
use crate::solve::{MOVES, UNREACHABLE};
use pursuit_env::{Game, Move, Policy, Side, State};
use rand::RngCore;
use std::sync::Arc;

/// The joint pursuer move with code `code` (base 5, pursuer 0 in the lowest digit).
pub(crate) fn joint_move(code: usize, n: usize, out: &mut [Move]) {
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
