//! Players: one [`Policy`] interface for every kind of player, so that any pursuer team can meet
//! any evader (SPEC section 2).
//!
//! A policy controls one *side*: the pursuer team (all pursuers at once, so that team policies
//! such as the exact solver's joint optimum fit) or the evader. The players of this crate are
//! the scripted ones; the names a user gives players (`greedy`, `optimal`, `learned:RUN`) are
//! parsed and built above every crate that implements one (`pursuit::players`).

mod greedy;
mod random;

pub use greedy::{GreedyEvader, GreedyPursuers};
pub use random::RandomPlayer;

use crate::game::{Game, State};
use rand::RngCore;
use std::fmt;

/// Which side a policy plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// All pursuers together.
    Pursuers,
    /// The evader.
    Evader,
}

impl Side {
    /// The agent indices this side controls in `game`.
    pub fn agents(self, game: &Game) -> std::ops::Range<usize> {
        match self {
            Side::Pursuers => 0..game.n_pursuers(),
            Side::Evader => game.evader()..game.n_agents(),
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Side::Pursuers => "pursuers",
            Side::Evader => "evader",
        })
    }
}

/// A player of one side.
///
/// `act` sees the whole state (complete information, as in the paper) and writes one move per
/// agent of its side into `moves` (`n_pursuers` moves for the pursuers, one for the evader).
/// Randomness comes only from `rng`, a stream of the game's seed.
pub trait Policy: Send + Sync {
    /// The name this player was given on the command line, e.g. `greedy`.
    fn name(&self) -> String;

    /// The side this policy plays.
    fn side(&self) -> Side;

    /// Chooses the side's moves in `state`.
    fn act(&mut self, game: &Game, state: &State, rng: &mut dyn RngCore, moves: &mut [crate::Move]);

    /// The side's moves in many states at once, for tables over every state of a game (the
    /// exact best responses): `positions` holds `batch` states of `n_agents` positions each
    /// (round 0), `moves` gets `batch` rows of this side's moves. The default asks
    /// [`Policy::act`] state by state; a player with a faster batched path (a learned actor's
    /// one forward pass over a batch) overrides it, and must give the moves `act` gives.
    fn act_many(
        &mut self,
        game: &Game,
        positions: &[crate::Pos],
        rng: &mut dyn RngCore,
        moves: &mut [crate::Move],
    ) {
        let (agents, side) = (game.n_agents(), self.side().agents(game).len());
        let mut state = State { positions: Vec::with_capacity(agents), t: 0, status: crate::Status::Running };
        for (s, out) in positions.chunks_exact(agents).zip(moves.chunks_exact_mut(side)) {
            state.positions.clear();
            state.positions.extend_from_slice(s);
            self.act(game, &state, rng, out);
        }
    }

    /// A copy ready for a new game (players with memory start afresh). Sets of games are played
    /// in parallel, each with its own copy.
    fn fresh(&self) -> Box<dyn Policy>;

    /// Whether the policy's moves are a function of the state alone (no randomness, no memory);
    /// the exact solver's best response needs such a pursuer policy.
    fn is_deterministic(&self) -> bool {
        false
    }
}
