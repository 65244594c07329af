//! The greedy players of SPEC section 2: one-step lookahead on L1 distance, against the other
//! side's current positions. Both are deterministic: ties are broken by a fixed rule, so that the
//! exact solver can compute an evader's best response to the greedy pursuers.

use super::{Policy, Side};
use crate::game::{Game, State};
use crate::geometry::{Move, Pos};
use rand::RngCore;

/// Each pursuer takes the move whose resulting cell (after walls and obstacles) is nearest in L1
/// to the evader's current cell. Ties prefer closing the largest of the axis gaps first (a
/// staircase towards the evader), then the order `stay, up, down, left, right` (3-D: then
/// `ascend, descend`), so a pursuer never stays when some move brings it closer.
#[derive(Clone, Copy, Debug, Default)]
pub struct GreedyPursuers;

impl GreedyPursuers {
    /// The greedy move of the pursuer `agent` in `state`.
    pub fn choose(game: &Game, state: &State, agent: usize) -> Move {
        let p = state.positions[agent];
        let e = state.evader();
        let gap = |q: Pos| ((q.x - e.x).abs(), (q.y - e.y).abs(), (q.z - e.z).abs());
        let mut best = (Move::Stay, (i32::MAX, i32::MAX));
        for &m in game.moves() {
            let q = game.moved_agent(agent, p, m);
            let (gx, gy, gz) = gap(q);
            // Primary key: L1 distance; secondary: the largest remaining axis gap.
            let key = (gx + gy + gz, gx.max(gy).max(gz));
            if key < best.1 {
                best = (m, key);
            }
        }
        best.0
    }
}

impl Policy for GreedyPursuers {
    fn name(&self) -> String {
        "greedy".to_owned()
    }

    fn side(&self) -> Side {
        Side::Pursuers
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        for (agent, m) in moves.iter_mut().enumerate() {
            *m = Self::choose(game, state, agent);
        }
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(*self)
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

/// The evader takes the move whose resulting cell maximises the L1 distance to the nearest
/// pursuer's current cell. Ties prefer the larger sum of distances to all pursuers, then the
/// order `stay, up, down, left, right` (3-D: then `ascend, descend`).
#[derive(Clone, Copy, Debug, Default)]
pub struct GreedyEvader;

impl GreedyEvader {
    /// The greedy evader's move in `state`.
    pub fn choose(game: &Game, state: &State) -> Move {
        let agent = game.evader();
        let e = state.evader();
        let mut best = (Move::Stay, (i32::MIN, i32::MIN));
        for &m in game.moves() {
            let q = game.moved_agent(agent, e, m);
            let dists = state.pursuers().iter().map(|&p| p.l1(q));
            let nearest = dists.clone().min().unwrap_or(i32::MAX);
            let key = (nearest, dists.sum::<i32>());
            if key > best.1 {
                best = (m, key);
            }
        }
        best.0
    }
}

impl Policy for GreedyEvader {
    fn name(&self) -> String {
        "greedy".to_owned()
    }

    fn side(&self) -> Side {
        Side::Evader
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        moves[0] = Self::choose(game, state);
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(*self)
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}
