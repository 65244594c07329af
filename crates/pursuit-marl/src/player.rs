//! Learned players: the actors of a trained run, playing by the argmax of their logits (the
//! paper's deterministic test-time policies).

use crate::mlp::{Mlp, Workspace};
use pursuit_env::{Game, Move, Policy, Pos, Side, State};
use rand::RngCore;
use std::sync::Arc;

/// The actors of one side.
#[derive(Clone)]
pub struct LearnedPlayer {
    name: String,
    side: Side,
    /// One actor per agent of the whole game (pursuers, then the evader).
    actors: Arc<Vec<Mlp>>,
    ws: Workspace,
    obs: Vec<f32>,
}

impl LearnedPlayer {
    /// The learned player of `side`, named `name` (e.g. `learned:runs/e1`).
    pub fn new(name: String, side: Side, actors: Arc<Vec<Mlp>>) -> Self {
        Self { name, side, actors, ws: Workspace::default(), obs: Vec::new() }
    }
}

impl Policy for LearnedPlayer {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn side(&self) -> Side {
        self.side
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        self.obs.resize(game.obs_dim(), 0.0);
        for (slot, agent) in self.side.agents(game).enumerate() {
            game.observe(&state.positions, agent, &mut self.obs);
            let logits = self.actors[agent].forward(&self.obs, 1, &mut self.ws);
            let best = crate::gumbel::argmax(logits);
            moves[slot] = game.move_at(best).expect("one logit per move of the game (checked when loaded)");
        }
    }

    /// One forward pass per actor over the whole batch. The moves equal `act`'s row by row
    /// (the product's sum over a row does not depend on the other rows); the best response
    /// checks that on a sample of states.
    fn act_many(&mut self, game: &Game, positions: &[Pos], _rng: &mut dyn RngCore, moves: &mut [Move]) {
        let (agents, od) = (game.n_agents(), game.obs_dim());
        let batch = positions.len() / agents;
        let side = self.side.agents(game);
        let width = side.len();
        self.obs.resize(batch * od, 0.0);
        for (slot, agent) in side.enumerate() {
            for (s, row) in positions.chunks_exact(agents).zip(self.obs.chunks_exact_mut(od)) {
                game.observe(s, agent, row);
            }
            let logits = self.actors[agent].forward(&self.obs[..batch * od], batch, &mut self.ws); // [batch, moves]
            let na = self.actors[agent].outputs();
            for (r, l) in logits.chunks_exact(na).enumerate() {
                moves[r * width + slot] = game
                    .move_at(crate::gumbel::argmax(l))
                    .expect("one logit per move of the game (checked when loaded)");
            }
        }
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(Self::new(self.name.clone(), self.side, Arc::clone(&self.actors)))
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}
