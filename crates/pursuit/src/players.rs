//! The players named on the command line (and by the Python binding), parsed into a
//! [`PlayerSpec`] and built by whichever crate implements them: the scripted players of
//! `pursuit-env`, the exact players of `pursuit-solver`, the learned players of `pursuit-marl`.
//!
//! A name is `kind` or `kind:argument`. Every kind is a variant here and is built by one
//! exhaustive `match`, so a new player is a compile error wherever it is not yet handled.

use anyhow::{Context, bail};
use pursuit_env::players::{GreedyEvader, GreedyPursuers, RandomPlayer};
use pursuit_env::{Game, Policy, Side};
use pursuit_marl::player::LearnedPlayer;
use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
use pursuit_solver::players::{OptimalEvader, OptimalPursuers, Ties};
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::{Arc, OnceLock};
use thiserror::Error;

/// A player that plays by itself, whoever it meets.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum FixedPlayer {
    /// `random`: a uniformly random move for every agent, every step (`pursuit-env`).
    Random,
    /// `greedy`: the greedy pursuers or greedy evader of SPEC section 2 (`pursuit-env`).
    Greedy,
    /// `optimal`: the exact solver's optimal pursuers (from `V+`) or optimal evader (from `V-`)
    /// (`pursuit-solver`); `optimal:random-ties` breaks ties among the optimal moves at random
    /// (seeded by the game), for varied optimal games.
    Optimal(Ties),
    /// `learned:RUN_DIR`: the actors of a training run, argmax (`pursuit-marl`).
    Learned(PathBuf),
}

/// A player named by the user.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum PlayerSpec {
    /// A player that plays by itself.
    Fixed(FixedPlayer),
    /// `best-response`: the exact best response to the (deterministic) player of the other
    /// side (`pursuit-solver`).
    BestResponse,
}

/// The player kinds [`PlayerSpec`] accepts, for error messages.
pub const PLAYER_KINDS: &str = "random, greedy, optimal, optimal:random-ties, best-response, learned:RUN_DIR";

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
        if s == "optimal:random-ties" {
            return Ok(PlayerSpec::Fixed(FixedPlayer::Optimal(Ties::Random)));
        }
        if kind == "learned" {
            return match arg {
                Some(dir) if !dir.is_empty() => Ok(PlayerSpec::Fixed(FixedPlayer::Learned(dir.into()))),
                _ => Err(PlayerSpecError::MissingArgument { kind: kind.to_owned(), what: "RUN_DIR" }),
            };
        }
        let spec = match kind {
            "random" => PlayerSpec::Fixed(FixedPlayer::Random),
            "greedy" => PlayerSpec::Fixed(FixedPlayer::Greedy),
            "optimal" if arg.is_some() => {
                return Err(PlayerSpecError::UnexpectedArgument {
                    kind: "optimal".into(),
                    arg: format!("{} (the one it takes is random-ties)", arg.unwrap_or_default()),
                });
            }
            "optimal" => PlayerSpec::Fixed(FixedPlayer::Optimal(Ties::Fixed)),
            "best-response" => PlayerSpec::BestResponse,
            _ => return Err(PlayerSpecError::Unknown(s.to_owned())),
        };
        if let Some(arg) = arg {
            return Err(PlayerSpecError::UnexpectedArgument { kind: kind.to_owned(), arg: arg.to_owned() });
        }
        Ok(spec)
    }
}

impl fmt::Display for FixedPlayer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FixedPlayer::Random => f.write_str("random"),
            FixedPlayer::Greedy => f.write_str("greedy"),
            FixedPlayer::Optimal(Ties::Fixed) => f.write_str("optimal"),
            FixedPlayer::Optimal(Ties::Random) => f.write_str("optimal:random-ties"),
            FixedPlayer::Learned(dir) => write!(f, "learned:{}", dir.display()),
        }
    }
}

impl fmt::Display for PlayerSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlayerSpec::Fixed(p) => p.fmt(f),
            PlayerSpec::BestResponse => f.write_str("best-response"),
        }
    }
}

/// The two sides of a game.
pub struct Players {
    /// The pursuer team.
    pub pursuers: Box<dyn Policy>,
    /// The evader.
    pub evader: Box<dyn Policy>,
}

/// Builds fixed players for one game, solving it at most once (the optimal players of both
/// sides share the solution).
pub struct Builder<'a> {
    game: &'a Game,
    solution: OnceLock<Arc<pursuit_solver::Solution>>,
}

impl<'a> Builder<'a> {
    /// A builder for `game`.
    pub fn new(game: &'a Game) -> Self {
        Self { game, solution: OnceLock::new() }
    }

    fn solved(&self) -> anyhow::Result<Arc<pursuit_solver::Solution>> {
        if let Some(s) = self.solution.get() {
            return Ok(Arc::clone(s));
        }
        let s = Arc::new(
            pursuit_solver::solve(self.game).context("the optimal player needs the exact solution")?,
        );
        Ok(Arc::clone(self.solution.get_or_init(|| s)))
    }

    /// The player `spec` for `side`.
    pub fn fixed(&self, spec: &FixedPlayer, side: Side) -> anyhow::Result<Box<dyn Policy>> {
        let game = self.game;
        Ok(match (spec, side) {
            (FixedPlayer::Random, side) => Box::new(RandomPlayer::new(side)),
            (FixedPlayer::Greedy, Side::Pursuers) => Box::new(GreedyPursuers),
            (FixedPlayer::Greedy, Side::Evader) => Box::new(GreedyEvader),
            (FixedPlayer::Optimal(ties), Side::Pursuers) => {
                Box::new(OptimalPursuers::with_ties(self.solved()?, *ties))
            }
            (FixedPlayer::Optimal(ties), Side::Evader) => {
                Box::new(OptimalEvader::with_ties(game, self.solved()?, *ties))
            }
            (FixedPlayer::Learned(dir), side) => {
                let actors = pursuit_marl::run::load_actors(dir, game)
                    .with_context(|| format!("loading the learned players of {}", dir.display()))?;
                Box::new(LearnedPlayer::new(format!("learned:{}", dir.display()), side, Arc::new(actors)))
            }
        })
    }
}

/// The exact best response of `side` to the deterministic player `fixed` of the other side.
fn best_response(game: &Game, side: Side, fixed: &dyn Policy) -> anyhow::Result<Box<dyn Policy>> {
    Ok(match side {
        Side::Pursuers => Box::new(BestResponsePursuers::new(game, fixed)?),
        Side::Evader => Box::new(BestResponseEvader::new(game, fixed)?),
    })
}

/// Builds the players `pursuers` and `evader` for `game`. `optimal` solves the game exactly
/// (once, shared by both sides); `best-response` is built against the player of the other side.
pub fn build(game: &Game, pursuers: &str, evader: &str) -> anyhow::Result<Players> {
    let p_spec: PlayerSpec = pursuers.parse().context("--pursuers")?;
    let e_spec: PlayerSpec = evader.parse().context("--evader")?;
    let builder = Builder::new(game);
    // A best response is built against the other side, so that side comes first.
    let (pursuers, evader): (Box<dyn Policy>, Box<dyn Policy>) = match (p_spec, e_spec) {
        (PlayerSpec::BestResponse, PlayerSpec::BestResponse) => bail!(
            "--pursuers best-response and --evader best-response: a best response needs a fixed player to answer"
        ),
        (PlayerSpec::BestResponse, PlayerSpec::Fixed(e)) => {
            let evader = builder.fixed(&e, Side::Evader).with_context(|| format!("--evader {e}"))?;
            let pursuers = best_response(game, Side::Pursuers, evader.as_ref())
                .with_context(|| format!("--pursuers best-response against --evader {}", evader.name()))?;
            (pursuers, evader)
        }
        (PlayerSpec::Fixed(p), PlayerSpec::BestResponse) => {
            let pursuers = builder.fixed(&p, Side::Pursuers).with_context(|| format!("--pursuers {p}"))?;
            let evader = best_response(game, Side::Evader, pursuers.as_ref())
                .with_context(|| format!("--evader best-response against --pursuers {}", pursuers.name()))?;
            (pursuers, evader)
        }
        (PlayerSpec::Fixed(p), PlayerSpec::Fixed(e)) => (
            builder.fixed(&p, Side::Pursuers).with_context(|| format!("--pursuers {p}"))?,
            builder.fixed(&e, Side::Evader).with_context(|| format!("--evader {e}"))?,
        ),
    };
    Ok(Players { pursuers, evader })
}

/// Builds one side's player: `name` for `side`, and for `best-response` the best response to
/// the fixed player `against` of the other side (for a caller that plays the other side
/// itself, such as a Python agent).
pub fn build_side(
    game: &Game,
    side: Side,
    name: &str,
    against: Option<&str>,
) -> anyhow::Result<Box<dyn Policy>> {
    let spec: PlayerSpec = name.parse()?;
    let builder = Builder::new(game);
    let other = match side {
        Side::Pursuers => Side::Evader,
        Side::Evader => Side::Pursuers,
    };
    Ok(match (spec, against) {
        (PlayerSpec::Fixed(p), None) => builder.fixed(&p, side)?,
        (PlayerSpec::Fixed(p), Some(a)) => {
            bail!("{p} plays by itself: only best-response answers another player (got against {a})")
        }
        (PlayerSpec::BestResponse, None) => {
            bail!("best-response needs the fixed player it answers (greedy, optimal, learned:RUN_DIR, ...)")
        }
        (PlayerSpec::BestResponse, Some(a)) => {
            let fixed = match a.parse::<PlayerSpec>()? {
                PlayerSpec::Fixed(f) => f,
                PlayerSpec::BestResponse => {
                    bail!("a best response needs a fixed player to answer, not best-response")
                }
            };
            let fixed = builder.fixed(&fixed, other).with_context(|| format!("the {other} player {a}"))?;
            best_response(game, side, fixed.as_ref())
                .with_context(|| format!("best-response against {}", fixed.name()))?
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn player_names_parse_and_print() {
        for name in ["random", "greedy", "optimal", "optimal:random-ties", "best-response", "learned:runs/e1"]
        {
            assert_eq!(name.parse::<PlayerSpec>().unwrap().to_string(), name);
        }
        let err = "smart".parse::<PlayerSpec>().unwrap_err();
        assert!(err.to_string().contains("unknown player 'smart'"), "{err}");
        assert!(err.to_string().contains(PLAYER_KINDS), "{err}");
        let err = "optimal:random".parse::<PlayerSpec>().unwrap_err().to_string();
        assert!(err.contains("(got 'random (the one it takes is random-ties)')"), "{err}");
        assert!(matches!("greedy:x".parse::<PlayerSpec>(), Err(PlayerSpecError::UnexpectedArgument { .. })));
        assert!(matches!("learned".parse::<PlayerSpec>(), Err(PlayerSpecError::MissingArgument { .. })));
    }

    #[test]
    fn every_kind_is_built_for_both_sides_with_its_name() {
        let game = pursuit_env::GameConfig { width: 5, height: 4, max_steps: 20, ..Default::default() }
            .validate()
            .unwrap();
        for (p, e) in [
            ("random", "greedy"),
            ("optimal", "optimal"),
            ("optimal:random-ties", "optimal:random-ties"),
            ("greedy", "best-response"),
            ("best-response", "optimal"),
        ] {
            let players = build(&game, p, e).unwrap();
            assert_eq!((players.pursuers.name(), players.pursuers.side()), (p.to_owned(), Side::Pursuers));
            assert_eq!((players.evader.name(), players.evader.side()), (e.to_owned(), Side::Evader));
        }
        for (side, name, against) in
            [(Side::Pursuers, "greedy", None), (Side::Evader, "best-response", Some("optimal"))]
        {
            let player = build_side(&game, side, name, against).unwrap();
            assert_eq!((player.name(), player.side()), (name.to_owned(), side));
        }
        for (name, against, says) in [
            ("best-response", None, "needs the fixed player"),
            ("greedy", Some("random"), "only best-response answers"),
            ("best-response", Some("best-response"), "needs a fixed player"),
        ] {
            let err = format!("{:#}", build_side(&game, Side::Evader, name, against).err().unwrap());
            assert!(err.contains(says), "{err}");
        }
        let err = build(&game, "best-response", "best-response").err().unwrap().to_string();
        assert!(err.contains("needs a fixed player"), "{err}");
        let err = format!("{:#}", build(&game, "learned:/no/such/run", "greedy").err().unwrap());
        assert!(err.contains("--pursuers learned:/no/such/run") && err.contains("/no/such/run"), "{err}");
    }
}
