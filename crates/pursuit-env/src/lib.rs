//! # The pursuit-evasion grid game (rules version 1)
//!
//! The game of Xu and Dang (Scientific Reports 2025), with the choices the paper leaves open fixed
//! as in the project's SPEC. This page is the rulebook; every number here is a default of
//! [`GameConfig`] and can be changed in the `[game]` table of a configuration file.
//!
//! ## Agents
//!
//! | index | id | role | speed (cells per step) |
//! |---|---|---|---|
//! | `0..n_pursuers` | `pursuer_0`, `pursuer_1`, ... | pursuer | `pursuer_speed` (1) |
//! | `n_pursuers` | `evader` | evader | `evader_speed` (1) |
//!
//! The paper's game has `n_pursuers = 2`; nothing in the game assumes it.
//!
//! ## Grid and moves
//!
//! Cells `(x, y)` with `x in 0..width`, `y in 0..height` (10 x 10). Five moves, with action
//! indices `0 stay`, `1 up (+y)`, `2 down (-y)`, `3 left (-x)`, `4 right (+x)` ([`Move`]). All
//! agents move at once (Eq. 1). A move of speed `u` goes `u` cells in its direction, one cell at
//! a time, and stops at the last free cell before a wall or an obstacle. Agents do not block
//! each other.
//!
//! Boundaries ([`Boundary`]): `bounded` (walls on all four sides, default), `semi` (walls on the
//! left and bottom only: `x >= 0`, `y >= 0`), `free` (no walls). Obstacles are rectangles of
//! blocked cells inside the grid ([`Rect`]); the paper's obstacle scenario is
//! [`GameConfig::paper_obstacles`].
//!
//! ## Three dimensions (SPEC section 10)
//!
//! `depth` above 1 makes the game 3-D: cells `(x, y, z)` with `z in 0..depth`, seven moves (the
//! five above keep their indices, then `5 ascend (+z)`, `6 descend (-z)`; [`Game::moves`]),
//! obstacles as boxes (`z`, `depth` beside `x, y, width, height`; a rectangle is a box of depth
//! 1 at `z = 0`), the boundary mode on every axis (`semi`: walls at `x >= 0`, `y >= 0`,
//! `z >= 0`), capture at L1 distance over the three axes, the evader's start on the central
//! 2 x 2 x 2 cells, and three coordinates per agent in an observation, scaled by
//! `1 / (max(width, height, depth) - 1)` (length `3 * n_agents`). A capture location counts the
//! axes along which a neighbour is blocked: `interior`, `face`, `edge`, `corner`
//! ([`CaptureLocation`]). A game of depth 1 is the 2-D game: one implementation, compiled for
//! each dimension, and the same bytes as before the third axis existed.
//!
//! ## Capture and the end of a game
//!
//! After each round the evader is captured when some pursuer is within L1 (grid-line) distance
//! `capture_radius` (1) of it (Eqs. 4-6). The capturer is the nearest such pursuer, the lowest
//! index on ties. A game ends at capture or after `max_steps` (50) rounds; `t_f` is the round at
//! which it ends.
//!
//! ## Start
//!
//! The evader starts uniformly on one of the central 2 x 2 cells (`x in {(w-1)/2, (w-1)/2 + 1}`,
//! likewise `y`; on an odd side this pair sits just right of or above the middle), each pursuer
//! uniformly on a free cell; a draw in which a pursuer is within the capture radius, or two
//! agents share a cell, is drawn again. `start` gives explicit positions instead.
//!
//! ## Observations
//!
//! Agent `i` observes `O_i = [X_i, X_j - X_i, X_k - X_i, ...]`: its own cell, then the offset of
//! every other agent in agent order (pursuers by index, then the evader), all scaled by
//! `1 / (max(width, height) - 1)`. Length `2 * n_agents` (6). For the paper's game:
//!
//! | agent | 0, 1 | 2, 3 | 4, 5 |
//! |---|---|---|---|
//! | `pursuer_0` | own x, y | `pursuer_1 - pursuer_0` | `evader - pursuer_0` |
//! | `pursuer_1` | own x, y | `pursuer_0 - pursuer_1` | `evader - pursuer_1` |
//! | `evader` | own x, y | `pursuer_0 - evader` | `pursuer_1 - evader` |
//!
//! The global state of the centralised critics ([`Game::observe_all`]) is the concatenation of
//! all observations in agent order (18).
//!
//! Neither holds the round `t`, as in the paper, though the escape after `max_steps` ends the
//! game and pays `±D_L`: the end is a rule of the game (a termination, not a cut-off of an
//! endless task), yet a player cannot see it coming, so a policy of the positions alone (every
//! learned player, and what the exact best responses assume of the player they answer) plays the
//! same in round 1 as in round `max_steps`. Adding `t / max_steps` to the observation would be a
//! change of the rules, with a new [`RULES_VERSION`].
//!
//! ## Rewards (Eqs. 9-15 and 34)
//!
//! Each round gives one reward per agent ([`Game::rewards_into`]):
//!
//! | round | pursuer | evader |
//! |---|---|---|
//! | before the end (`t < t_f`) | `-rho` (-1) | `+rho` (+1) |
//! | end, captured, `shared` (Eq. 14, default) | `+D_L` (+100) each | `-D_L` |
//! | end, captured, `individual` (Eq. 34) | `+D_L` if itself within the radius, else `-D_L` | `-D_L` |
//! | end, escaped after `max_steps` | `-D_L` | `+D_L` |
//!
//! ## Settings
//!
//! | field | default | rule |
//! |---|---|---|
//! | `width`, `height` | 10, 10 | 2 ..= 4096 |
//! | `depth` | 1 (2-D) | 1, or 2 ..= 4096 (3-D); at most 2^24 cells in all |
//! | `n_pursuers` | 2 | 1 ..= 64 |
//! | `pursuer_speed`, `evader_speed` | 1, 1 | 1 ..= 4096 |
//! | `boundary` | `bounded` | `bounded`, `semi`, `free` |
//! | `obstacles` | none | inside the grid, not on the evader's start cells, enough free cells left; at most 1024, covering at most 4 x the grid's cells in all |
//! | `capture_radius` | 1 | a valid start must exist from every evader start cell |
//! | `max_steps` | 50 | 1 ..= 10,000 |
//! | `reward_mode` | `shared` | `shared`, `individual` |
//! | `rho`, `d_l` | 1, 100 | 0 ..= 10^6 (magnitudes: the signs come from the table above) |
//! | `start` | random | valid positions: free cells, distinct, no pursuer within the radius |
//!
//! ## Seeds
//!
//! Everything random derives from one seed ([`seed`]): the same seed and configuration give
//! the same games, bit for bit, whatever the number of threads.
//!
//! ## Versions
//!
//! - 1: the rules above, in the plane.
//! - 2: the third axis (`depth`, SPEC section 10). Every game of depth 1 plays exactly as under
//!   version 1, to the byte.
//!
//! ## Example
//!
//! ```
//! use pursuit_env::{GameConfig, Move, seed::{stream_rng, Stream}};
//!
//! let game = GameConfig::default().validate()?;
//! let mut state = game.reset(&mut stream_rng(7, Stream::Start));
//! let status = game.step(&mut state, &[Move::Up, Move::Left, Move::Stay]);
//! let mut rewards = [0.0; 3];
//! game.rewards_into(&state, &mut rewards);
//! let mut obs = vec![0.0; game.state_dim()];
//! game.observe_all(&state.positions, &mut obs);
//! assert_eq!(obs.len(), 18);
//! # let _ = status;
//! # Ok::<(), pursuit_env::ConfigError>(())
//! ```

pub mod bench;
pub mod config;
pub mod game;
pub mod geometry;
pub mod load;
pub mod play;
pub mod players;
pub mod record;
#[cfg(feature = "records")]
pub mod records;
pub mod seed;
pub mod valid;

pub use config::{ConfigError, GameConfig, Rect, RewardMode, StartConfig, StartError};
pub use game::{CaptureLocation, Game, Role, State, Status};
pub use geometry::{Boundary, Extent, Move, Pos};
pub use play::{play, play_from, simulate, simulate_range};
pub use players::{Policy, Side};
pub use record::{GameRecord, Outcome};
#[cfg(feature = "records")]
pub use records::{RecordError, RecordSet, RunInfo, Summary};
pub use valid::{Rules, Valid};

/// The version of the rules above; bumped, with a line under "Versions", whenever they change.
pub const RULES_VERSION: u32 = 2;
