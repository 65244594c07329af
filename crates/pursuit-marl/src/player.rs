//! Learned players: the actors of a trained run, playing by the argmax of their logits (the
//! paper's deterministic test-time policies).

use crate::mlp::{Mlp, Workspace};
use pursuit_env::{Game, Move, Policy, Side, State};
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

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(Self::new(self.name.clone(), self.side, Arc::clone(&self.actors)))
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}
