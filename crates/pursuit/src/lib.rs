//! The toolkit as a library: what every front end (the `pursuit` binary, the Python binding, a
//! sweep runner) needs above the four engine crates.
//!
//! - [`scenario`]: a scenario file (`configs/*.toml`) read and checked, with `--set` overrides;
//! - [`players`]: the players named on the command line (`greedy`, `optimal`,
//!   `best-response`, `learned:RUN_DIR`, ...), parsed into a [`players::PlayerSpec`] and built
//!   by whichever crate implements them.
//!
//! The engine crates below stay independent of one another where they can: `pursuit-env` (the
//! game, free of ML and plotting), `pursuit-solver` (the exact solver), `pursuit-marl`
//! (MADDPG) and `pursuit-analysis` (the behaviour analysis).

pub mod players;
pub mod scenario;
