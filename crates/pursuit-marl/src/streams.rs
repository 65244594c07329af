//! The random streams of training and imitation, named once: each is
//! [`pursuit_env::seed::stream_rng_id`]`(seed, ID)` of the run's seed, so every random choice of
//! a run derives from that one seed, and no two uses share a stream.

/// The networks' initial weights (the trainer's and the capacity check's).
pub const INIT: u64 = 1;
/// The trainer's games: their starts and the exploration noise of the actors playing them.
pub const ENVS: u64 = 2;
/// The replay's minibatch sampling.
pub const SAMPLE: u64 = 3;
/// The league: its opponents and their random moves.
pub const LEAGUE: u64 = 4;
/// The teacher's extra states.
pub const TEACHER: u64 = 5;
/// The capacity check's shuffling of its dataset.
pub const IMITATE_SHUFFLE: u64 = 2;
/// Agent `i`'s own stream (the Gumbel noise of its updates) is `AGENT + i`.
pub const AGENT: u64 = 100;
