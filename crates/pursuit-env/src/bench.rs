//! The environment-step benchmark shared by `cargo bench` and `pursuit bench env`, and matched
//! by `bench/env_step.py` (the pure-Python reference).
//!
//! The loop: one game, moves read from a pre-drawn table of uniformly random moves (so that the
//! cost of the generator is not measured, in either language), and per round: step, rewards,
//! every agent's observation; a finished game is reset with a fresh random start.

use crate::game::{Game, State};
use crate::geometry::Move;
use crate::seed::{Stream, stream_rng};
use rand::Rng;

/// Length of the pre-drawn move table, in joint moves.
pub const MOVE_TABLE: usize = 4096;

/// A game, its buffers and a table of random moves.
pub struct EnvBench {
    game: Game,
    state: State,
    rng: crate::seed::GameRng,
    moves: Vec<Move>,
    cursor: usize,
    obs: Vec<f32>,
    rewards: Vec<f32>,
}

impl EnvBench {
    /// A benchmark of `game` with seed `seed`.
    pub fn new(game: Game, seed: u64) -> Self {
        let mut rng = stream_rng(seed, Stream::Start);
        let n = game.n_agents();
        let k = game.n_moves();
        let moves = (0..MOVE_TABLE * n).map(|_| game.moves()[rng.random_range(0..k)]).collect();
        let state = game.reset(&mut rng);
        Self { obs: vec![0.0; game.state_dim()], rewards: vec![0.0; n], state, rng, moves, cursor: 0, game }
    }

    /// Agents per round.
    pub fn n_agents(&self) -> usize {
        self.game.n_agents()
    }

    /// Plays `rounds` rounds; returns the number of games finished (and a checksum of the
    /// observations and rewards, so that nothing is optimised away).
    pub fn run(&mut self, rounds: usize) -> (usize, f32) {
        let n = self.game.n_agents();
        let mut finished = 0;
        let mut checksum = 0.0f32;
        for _ in 0..rounds {
            let joint = &self.moves[self.cursor * n..(self.cursor + 1) * n];
            self.cursor = (self.cursor + 1) % MOVE_TABLE;
            let status = self.game.step(&mut self.state, joint);
            self.game.rewards_into(&self.state, &mut self.rewards);
            self.game.observe_all(&self.state.positions, &mut self.obs);
            checksum += self.obs[0] + self.rewards[0];
            if status.is_done() {
                finished += 1;
                self.game.reset_into(&mut self.rng, &mut self.state);
            }
        }
        (finished, checksum)
    }
}
