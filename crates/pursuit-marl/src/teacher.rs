//! The exact solver as a teacher in league training (`train.league.teacher`): a term added to
//! each learner's actor loss that pulls its policy toward an optimal move of the exact solver
//! on the states of the replay, as AlphaStar's league agents are pulled toward their supervised
//! policy (a KL term) and as kickstarting distils a teacher into a reinforcement learner.
//!
//! The teacher's moves are sets: every move that keeps the optimum (see
//! [`crate::imitate::Dataset`]). For the pursuer team the term is `-log P(joint move optimal)`
//! with `P = sum over optimal joint moves J of prod_k p_k(J_k)`: pursuer `i`'s gradient with
//! respect to its logits is `p_i - q_i / P`, `q_i[m]` the mass of the optimal joint moves in
//! which it plays `m`, the other pursuers' probabilities taken from their actors before the
//! update. For the evader it is `-log P(its move optimal)`.
//!
//! The states of the replay include the league's games against the exact best responses: the
//! learners are taught hardest where they are exploited (DAgger's idea).

use crate::ACTIONS;
use pursuit_env::{Game, Pos, State, Status};
use pursuit_solver::Solution;
use pursuit_solver::players::{OptimalEvader, OptimalPursuers};
use rayon::prelude::*;
use std::sync::Arc;

/// No teacher for this state (a captured state, or no table).
pub const UNKNOWN: u32 = u32::MAX;

/// The optimal move sets of every state of a bounded game.
pub struct Teacher {
    /// Free cells.
    f: usize,
    width: i32,
    /// `cell[y * width + x]`: the index of a free cell, `u32::MAX` for a blocked one.
    cell: Vec<u32>,
    /// `pursuers[code]`: the optimal joint pursuer moves (bit `j` for joint code `j`).
    pub pursuers: Vec<u128>,
    /// `evader[code]`: two sets of evader moves packed in 10 bits (see [`evader_sets`]): those
    /// that keep `V-` (bits 0-4), and among them those that survive longest against the
    /// optimal pursuers (bits 5-9).
    pub evader: Vec<u16>,
}

/// The positions of the `n` agents with state code `code` (agent 0's cell the most
/// significant digit in base `cells.len()`).
fn decode(cells: &[Pos], n: usize, mut code: usize) -> Vec<Pos> {
    let mut positions = vec![Pos::default(); n];
    for k in (0..n).rev() {
        positions[k] = cells[code % cells.len()];
        code /= cells.len();
    }
    positions
}

/// The teacher's sets at `state`: the optimal joint pursuer moves, and the evader's two sets
/// packed as a [`Teacher::evader`] entry (the one packing [`crate::imitate::dataset`] uses too).
pub fn optimal_sets(
    pursuers: &OptimalPursuers,
    evader: &OptimalEvader,
    game: &Game,
    state: &State,
) -> (u128, u16) {
    let (broad, narrow) = evader.move_sets(game, state);
    (pursuers.optimal_joint_moves(game, state), u16::from(broad) | u16::from(narrow) << ACTIONS)
}

/// The two evader sets packed in one [`Teacher::evader`] entry: `(keeps V-, and survives
/// longest against the optimal pursuers)`.
pub fn evader_sets(packed: u16) -> (u8, u8) {
    let set = (1u16 << ACTIONS) - 1; // one bit per move
    ((packed & set) as u8, (packed >> ACTIONS & set) as u8)
}

impl Teacher {
    /// The sets of every ordered state of `game` (up to 3 pursuers), from its solution.
    pub fn new(game: &Game, solution: &Arc<Solution>) -> Self {
        let cells = game.free_cells();
        let f = cells.len();
        let n = game.n_agents();
        let mut cell = vec![u32::MAX; (game.width() * game.height()) as usize];
        for (i, p) in cells.iter().enumerate() {
            cell[(p.y * game.width() + p.x) as usize] = i as u32;
        }
        let pursuers_player = OptimalPursuers::new(Arc::clone(solution));
        let evader_player = OptimalEvader::new(game, Arc::clone(solution));
        let states = f.pow(n as u32);
        let sets: Vec<(u128, u16)> = (0..states)
            .into_par_iter()
            .map(|code| {
                let positions = decode(cells, n, code);
                let e = positions[n - 1];
                if positions[..n - 1].iter().any(|&p| game.within_capture(p, e)) {
                    return (0, 0);
                }
                let state = State { positions, t: 0, status: Status::Running };
                optimal_sets(&pursuers_player, &evader_player, game, &state)
            })
            .collect();
        Self {
            f,
            width: game.width(),
            cell,
            pursuers: sets.iter().map(|s| s.0).collect(),
            evader: sets.iter().map(|s| s.1).collect(),
        }
    }

    /// A state drawn uniformly among those with a teacher (not captured): its code and
    /// positions.
    pub fn draw<R: rand::Rng + ?Sized>(&self, game: &Game, rng: &mut R) -> (u32, Vec<Pos>) {
        let cells = game.free_cells();
        let n = game.n_agents();
        loop {
            let code = rng.random_range(0..self.pursuers.len());
            if self.pursuers[code] == 0 {
                continue;
            }
            return (code as u32, decode(cells, n, code));
        }
    }

    /// The code of a state (agent 0's cell the most significant digit), or [`UNKNOWN`].
    pub fn code(&self, positions: &[Pos]) -> u32 {
        let mut code = 0usize;
        for p in positions {
            let c = match usize::try_from(p.y * self.width + p.x).ok().and_then(|i| self.cell.get(i)) {
                Some(&c) if c != u32::MAX && p.x >= 0 && p.x < self.width => c,
                _ => return UNKNOWN,
            };
            code = code * self.f + c as usize;
        }
        u32::try_from(code).unwrap_or(UNKNOWN)
    }
}

/// The teacher's part of one batch: the sets of its rows and every agent's move
/// probabilities before the update.
#[derive(Clone, Debug, Default)]
pub struct TeacherBatch {
    /// The weight of the term.
    pub weight: f32,
    /// `[size]`: the optimal joint pursuer moves of each row (0: no teacher).
    pub pursuers: Vec<u128>,
    /// `[size]`: the evader's two sets of each row, packed as [`Teacher::evader`] (0: no
    /// teacher).
    pub evader: Vec<u16>,
    /// `[size + extra, n_agents, 5]`: each agent's softmax at its observation.
    pub probs: Vec<f32>,
    /// Pursuers.
    pub n_pursuers: usize,
    /// States of the whole game drawn uniformly besides the replay's rows (`sets` and `probs`
    /// hold them after the replay's): per agent, their observations `[extra, obs_dim]`.
    pub extra_obs: Vec<Vec<f32>>,
}

impl TeacherBatch {
    /// States drawn uniformly besides the replay's rows.
    pub fn extra(&self) -> usize {
        self.extra_obs.first().map_or(0, |o| o.len()) / self.obs_dim().max(1)
    }

    fn obs_dim(&self) -> usize {
        2 * (self.n_pursuers + 1)
    }
}

/// The softmax of one row of logits.
pub fn softmax(logits: &[f32]) -> [f32; ACTIONS] {
    let top = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut p = [0.0f32; ACTIONS];
    let mut sum = 0.0;
    for (q, &l) in p.iter_mut().zip(logits) {
        *q = (l - top).exp();
        sum += *q;
    }
    for q in &mut p {
        *q /= sum;
    }
    p
}

impl TeacherBatch {
    /// Adds agent `agent`'s teacher gradient for batch row `row` (its current logits
    /// `logits`) into `d_logits`, scaled by `weight / size`; returns the row's loss, `-log P`
    /// (0 for a row without a teacher).
    pub fn add_gradient(
        &self,
        agent: usize,
        row: usize,
        logits: &[f32],
        size: usize,
        d_logits: &mut [f32],
    ) -> f32 {
        let np = self.n_pursuers;
        let n = np + 1;
        let mine = softmax(logits);
        let scale = self.weight / size as f32;
        if agent >= np {
            // Both sets: any move that keeps V-, and preferably one that also survives longest
            // against the optimal pursuers.
            let (broad, narrow) = evader_sets(self.evader[row]);
            let mut loss = 0.0;
            for set in [broad, narrow] {
                if set == 0 {
                    continue;
                }
                let p: f32 = (0..5).filter(|&m| set >> m & 1 == 1).map(|m| mine[m]).sum::<f32>().max(1e-30);
                for m in 0..5 {
                    let q = if set >> m & 1 == 1 { mine[m] } else { 0.0 };
                    d_logits[m] += scale * (mine[m] - q / p);
                }
                loss -= p.ln();
            }
            return loss;
        }
        let set = self.pursuers[row];
        if set == 0 {
            return 0.0;
        }
        let probs = |k: usize| -> [f32; ACTIONS] {
            if k == agent {
                mine
            } else {
                let at = (row * n + k) * ACTIONS;
                self.probs[at..at + ACTIONS].try_into().expect("a row of ACTIONS")
            }
        };
        let all: Vec<[f32; ACTIONS]> = (0..np).map(probs).collect();
        let mut q = [0.0f64; ACTIONS];
        let mut total = 0.0f64;
        for code in (0..ACTIONS.pow(np as u32)).filter(|&j| set >> j & 1 == 1) {
            let (mut c, mut mass, mut own) = (code, 1.0f64, 0);
            for (k, pk) in all.iter().enumerate() {
                let m = c % ACTIONS;
                c /= ACTIONS;
                mass *= f64::from(pk[m]);
                if k == agent {
                    own = m;
                }
            }
            total += mass;
            q[own] += mass;
        }
        let total = total.max(1e-30);
        for m in 0..5 {
            d_logits[m] += scale * (mine[m] - (q[m] / total) as f32);
        }
        -(total.ln() as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The teacher's gradient against finite differences of its loss, for a pursuer (coupled
    /// with the other pursuer) and for the evader.
    #[test]
    fn the_gradient_matches_finite_differences() {
        let other = softmax(&[0.3, -0.2, 1.1, 0.0, -0.7]);
        let evader = softmax(&[0.0; 5]);
        let batch = |set_p: u128, set_e: u8| TeacherBatch {
            weight: 1.0,
            pursuers: vec![set_p],
            evader: vec![u16::from(set_e) | u16::from(set_e & 0b00110) << 5],
            probs: [[0.0f32; 5], other, evader].concat(),
            n_pursuers: 2,
            extra_obs: Vec::new(),
        };
        // Optimal joint moves: (0, 2), (1, 2), (3, 0), (4, 4) as codes a0 + 5 a1.
        let set: u128 = [2 * 5, 1 + 2 * 5, 3, 4 + 4 * 5].iter().fold(0, |s, &j| s | 1 << j);
        let tb = batch(set, 0b10110);
        for (agent, z) in [(0usize, [0.5f32, -0.1, 0.2, 0.9, -0.4]), (2, [0.1, 0.4, -0.3, 0.2, 0.0])] {
            let mut d = [0.0f32; 5];
            let loss = tb.add_gradient(agent, 0, &z, 1, &mut d);
            for m in 0..5 {
                let h = 1e-3;
                let (mut up, mut down) = (z, z);
                up[m] += h;
                down[m] -= h;
                let mut scratch = [0.0f32; 5];
                let numeric = (tb.add_gradient(agent, 0, &up, 1, &mut scratch)
                    - tb.add_gradient(agent, 0, &down, 1, &mut scratch))
                    / (2.0 * h);
                assert!((numeric - d[m]).abs() < 2e-3, "agent {agent} logit {m}: {numeric} vs {}", d[m]);
            }
            assert!(loss > 0.0);
        }
        // No teacher: no gradient.
        let mut d = [0.0f32; 5];
        assert_eq!(batch(0, 0).add_gradient(0, 0, &[0.0; 5], 1, &mut d), 0.0);
        assert_eq!(d, [0.0; 5]);
    }
}
