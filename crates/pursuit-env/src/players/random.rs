//! The random player: each agent of its side picks one of the game's moves uniformly (five in
//! 2-D, seven in 3-D).

use super::{Policy, Side};
use crate::game::{Game, State};
use crate::geometry::Move;
use rand::{Rng, RngCore};

/// Uniformly random moves for every agent of its side, every step.
#[derive(Clone, Debug)]
pub struct RandomPlayer {
    side: Side,
}

impl RandomPlayer {
    /// A random player for `side`.
    pub fn new(side: Side) -> Self {
        Self { side }
    }
}

impl Policy for RandomPlayer {
    fn name(&self) -> String {
        "random".to_owned()
    }

    fn side(&self) -> Side {
        self.side
    }

    fn act(&mut self, game: &Game, _state: &State, rng: &mut dyn RngCore, moves: &mut [Move]) {
        let all = game.moves();
        for m in moves {
            *m = all[rng.random_range(0..all.len())];
        }
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
}
