//! The random player: each agent of its side picks one of the five moves uniformly.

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

    fn act(&mut self, _game: &Game, _state: &State, rng: &mut dyn RngCore, moves: &mut [Move]) {
        for m in moves {
            *m = Move::ALL[rng.random_range(0..Move::ALL.len())];
        }
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
}
