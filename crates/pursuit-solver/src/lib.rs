//! # Exact solver of the grid pursuit-evasion game
//!
//! Beyond the paper (SPEC section 7): on a bounded grid the game is small enough to solve
//! exactly. For every state (pursuers' cells, evader's cell) the solver computes, by retrograde
//! dynamic programming ([`solve()`]):
//!
//! - `V+`, the guaranteed capture time when the pursuers commit to their joint move first and
//!   the evader answers knowing it (`min` over pursuer moves of `max` over evader moves), and
//! - `V-`, the capture time when the evader commits first (`max` of `min`),
//!
//! in rounds, with `V = 0` exactly on captured states and [`UNREACHABLE`] where the evader can
//! avoid capture forever. `V- <= V+` everywhere: committing first can only hurt.
//!
//! From them come the players ([`players`]): optimal pursuers (greedy on `V+`, so capture comes
//! within `V+` rounds against every evader) and the optimal evader (greedy on `V-`, so capture
//! takes at least `V-` rounds against every pursuer team). [`best_response`] gives the exact
//! best response of either side to a deterministic player of the other (dynamic programming
//! over the induced one-player problem within `max_steps`), and [`exploit`] measures a pursuer
//! team against its best-response evader and `V+`, and an evader against its best-response
//! pursuers and `V-`: the exploitability of both sides of a learned pair.
//!
//! Pursuers are interchangeable, so the tables hold one entry per *placement* (multiset of
//! pursuer cells) rather than per ordered tuple: half the states for two pursuers. And the
//! board's symmetries that the rules keep ([`symmetry`]: the square's 8, a rectangle's 4, the
//! cube's 48) map a state to one of the same values, so the tables hold one placement of each
//! orbit ([`Space`]): a square's tables are about an eighth of that again.

pub mod batched;
pub mod best_response;
pub mod exploit;
pub mod ordered;
pub mod output;
pub mod players;
pub mod rows;
pub mod solve;
pub mod space;
pub mod symmetry;

pub use solve::{Order, UNREACHABLE};
pub use space::Space;

use pursuit_env::{Boundary, Game, Pos};
use std::time::Instant;
use thiserror::Error;

/// Why a game cannot be solved.
#[derive(Debug, Error)]
pub enum SolveError {
    /// The state space is infinite.
    #[error("the exact solver needs a bounded grid (game.boundary = \"bounded\"), not \"{0}\"")]
    Unbounded(Boundary),
    /// Too many pursuer placements for the solver's tables.
    #[error("the game has {placements} pursuer placements, more than the solver's limit of {limit}")]
    TooLarge {
        /// Placements of the game.
        placements: u64,
        /// The limit.
        limit: u64,
    },
    /// Too many free cells for the solver's cell indices.
    #[error("the game has {cells} free cells, more than the solver's limit of {limit}")]
    TooManyCells {
        /// Free cells of the game.
        cells: usize,
        /// The limit.
        limit: usize,
    },
    /// More pursuer codes than the best responses' `u32` codes hold.
    #[error(
        "the best response codes the pursuers' cells in 32 bits: the game has {codes} pursuer codes (free cells ^ pursuers), more than its limit of {limit}"
    )]
    TooManyCodes {
        /// Pursuer codes, `free cells ^ n_pursuers`.
        codes: u64,
        /// The limit.
        limit: u64,
    },
    /// More rounds than the best response's one-byte capture times hold.
    #[error(
        "the best response counts rounds in one byte: game.max_steps must be below {limit} (got {max_steps})"
    )]
    TooManyRounds {
        /// The game's `max_steps`.
        max_steps: usize,
        /// The bound.
        limit: usize,
    },
    /// The tables would not fit in memory.
    #[error(transparent)]
    Memory(#[from] pursuit_io::limits::MemoryError),
    /// A policy that is not a function of the state was given where one is needed.
    #[error("the best response needs a deterministic {side} policy; {name} is not one")]
    NotDeterministic {
        /// The side of the policy answered: `pursuer` or `evader`.
        side: &'static str,
        /// The policy, and what gave it away.
        name: String,
    },
    /// A player was asked to play a side it cannot.
    #[error("{0}")]
    WrongSide(String),
}

/// Both values of every state of a game.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The state space the values index.
    pub space: Space,
    /// `V+[r * n_cells + e]` over the representatives `r` ([`Space::table_index`]).
    pub v_upper: Vec<u16>,
    /// `V-[r * n_cells + e]`.
    pub v_lower: Vec<u16>,
    /// Sweeps until the upper sets stopped growing.
    pub sweeps_upper: u32,
    /// Sweeps until the lower sets stopped growing.
    pub sweeps_lower: u32,
    /// Wall time of the solve, seconds.
    pub seconds: f64,
}

impl Solution {
    /// `(V+, V-)` of the state with these positions (pursuers, then the evader).
    ///
    /// # Panics
    /// If an agent is not on a free cell.
    pub fn value(&self, positions: &[Pos]) -> (u16, u16) {
        let (p, e) = self.space.state_of(positions).expect("agents on free cells");
        let i = self.space.table_index(p, e as usize);
        (self.v_upper[i], self.v_lower[i])
    }
}

/// Solves `game`: both values of every state, tabulated over the board's symmetries.
pub fn solve(game: &Game) -> Result<Solution, SolveError> {
    solve_with(game, symmetry::Symmetries::of(game))
}

/// Solves `game` with tables over `symmetries` ([`symmetry::Symmetries::identity`]: one entry
/// per placement, as a check of the reduced tables).
pub fn solve_with(game: &Game, symmetries: symmetry::Symmetries) -> Result<Solution, SolveError> {
    let t0 = Instant::now();
    let space = Space::with_symmetries(game, symmetries)?;
    let (v_upper, sweeps_upper) = solve::values(&space, Order::PursuersFirst);
    let (v_lower, sweeps_lower) = solve::values(&space, Order::EvaderFirst);
    Ok(Solution { space, v_upper, v_lower, sweeps_upper, sweeps_lower, seconds: t0.elapsed().as_secs_f64() })
}
