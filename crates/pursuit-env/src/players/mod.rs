//! Players: one [`Policy`] interface for every kind of player, so that any pursuer team can meet
//! any evader (SPEC section 2).
//!
//! A policy controls one *side*: the pursuer team (all pursuers at once, so that team policies
//! such as the exact solver's joint optimum fit) or the evader. Players are named on the command
//! line with one syntax, parsed by [`PlayerSpec`]: `kind` or `kind:argument`.

mod greedy;
mod random;

pub use greedy::{GreedyEvader, GreedyPursuers};
pub use random::RandomPlayer;

use crate::game::{Game, State};
use rand::RngCore;
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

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

    /// A copy ready for a new game (players with memory start afresh). Sets of games are played
    /// in parallel, each with its own copy.
    fn fresh(&self) -> Box<dyn Policy>;

    /// Whether the policy's moves are a function of the state alone (no randomness, no memory);
    /// the exact solver's best response needs such a pursuer policy.
    fn is_deterministic(&self) -> bool {
        false
    }
}

/// A player named on the command line.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum PlayerSpec {
    /// `random`: a uniformly random move for every agent, every step.
    Random,
    /// `greedy`: the greedy pursuer or greedy evader of SPEC section 2.
    Greedy,
    /// `optimal`: the exact solver's optimal pursuers (from `V+`) or optimal evader (from
    /// `V-`); built by `pursuit-solver`.
    Optimal,
    /// `best-response`: the evader's exact best response to the pursuers it meets (which must
    /// be deterministic); built by `pursuit-solver`.
    BestResponse,
    /// `learned:RUN_DIR`: the actors of a training run (argmax); built by `pursuit-marl`.
    Learned(std::path::PathBuf),
}

/// The player kinds [`PlayerSpec`] accepts, for error messages.
pub const PLAYER_KINDS: &str = "random, greedy, optimal, best-response, learned:RUN_DIR";

/// A player name that [`PlayerSpec`] does not accept.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum PlayerSpecError {
    /// Not a known kind.
    #[error("unknown player '{0}' (known players: {PLAYER_KINDS})")]
    Unknown(String),
    /// A kind that needs an argument was given none.
    #[error("player '{kind}' needs an argument: {kind}:{what}")]
    MissingArgument {
        /// The kind.
        kind: String,
        /// What the argument is.
        what: &'static str,
    },
    /// A kind that takes no argument was given one.
    #[error("player '{kind}' takes no argument (got '{arg}')")]
    UnexpectedArgument {
        /// The kind.
        kind: String,
        /// The argument given.
        arg: String,
    },
}

impl FromStr for PlayerSpec {
    type Err = PlayerSpecError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (kind, arg) = match s.split_once(':') {
            Some((k, a)) => (k, Some(a)),
            None => (s, None),
        };
        if kind == "learned" {
            return match arg {
                Some(dir) if !dir.is_empty() => Ok(PlayerSpec::Learned(dir.into())),
                _ => Err(PlayerSpecError::MissingArgument { kind: kind.to_owned(), what: "RUN_DIR" }),
            };
        }
        let spec = match kind {
            "random" => PlayerSpec::Random,
            "greedy" => PlayerSpec::Greedy,
            "optimal" => PlayerSpec::Optimal,
            "best-response" => PlayerSpec::BestResponse,
            _ => return Err(PlayerSpecError::Unknown(s.to_owned())),
        };
        if let Some(arg) = arg {
            return Err(PlayerSpecError::UnexpectedArgument { kind: kind.to_owned(), arg: arg.to_owned() });
        }
        Ok(spec)
    }
}

impl fmt::Display for PlayerSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlayerSpec::Random => f.write_str("random"),
            PlayerSpec::Greedy => f.write_str("greedy"),
            PlayerSpec::Optimal => f.write_str("optimal"),
            PlayerSpec::BestResponse => f.write_str("best-response"),
            PlayerSpec::Learned(dir) => write!(f, "learned:{}", dir.display()),
        }
    }
}

impl PlayerSpec {
    /// Builds the scripted player of this spec for `side`; `None` for the players that other
    /// crates build (`optimal`, `best-response`).
    pub fn build_scripted(&self, side: Side) -> Option<Box<dyn Policy>> {
        match (self, side) {
            (PlayerSpec::Random, side) => Some(Box::new(RandomPlayer::new(side))),
            (PlayerSpec::Greedy, Side::Pursuers) => Some(Box::new(GreedyPursuers)),
            (PlayerSpec::Greedy, Side::Evader) => Some(Box::new(GreedyEvader)),
            (PlayerSpec::Optimal | PlayerSpec::BestResponse | PlayerSpec::Learned(_), _) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn player_names_parse_and_print() {
        for name in ["random", "greedy", "optimal", "best-response", "learned:runs/e1"] {
            assert_eq!(name.parse::<PlayerSpec>().unwrap().to_string(), name);
        }
        let err = "smart".parse::<PlayerSpec>().unwrap_err();
        assert!(err.to_string().contains("unknown player 'smart'"), "{err}");
        assert!(err.to_string().contains("random, greedy, optimal, best-response, learned:RUN_DIR"), "{err}");
        assert!(matches!("greedy:x".parse::<PlayerSpec>(), Err(PlayerSpecError::UnexpectedArgument { .. })));
    }
}
