//! Seeds: every random stream of a run derives from one master seed.
//!
//! A set of games with master seed `S` gives game `g` the seed [`game_seed`]`(S, g)`; within a
//! game, the start, the pursuers' and the evader's randomness are separate ChaCha8 streams of
//! that seed ([`Stream`]), so changing the evader's player does not change the pursuers' draws.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator used everywhere: ChaCha8, portable and reproducible across platforms.
pub type GameRng = ChaCha8Rng;

/// SplitMix64 finaliser: a bijective mix of 64 bits.
#[inline]
pub const fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of game `game` in a set with master seed `master`.
#[inline]
pub const fn game_seed(master: u64, game: u64) -> u64 {
    splitmix64(master ^ splitmix64(game))
}

/// The independent random streams of one game.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// The random start.
    Start = 1,
    /// The pursuers' player.
    Pursuers = 2,
    /// The evader's player.
    Evader = 3,
}

/// The generator of stream `stream` of a game with seed `seed`.
pub fn stream_rng(seed: u64, stream: Stream) -> GameRng {
    stream_rng_id(seed, stream as u64)
}

/// The ChaCha8 generator of seed `seed` on stream `id`: every named random stream of the
/// project (a game's, a training run's) is one of these.
pub fn stream_rng_id(seed: u64, id: u64) -> GameRng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(id);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_and_repeat() {
        let a: u64 = stream_rng(7, Stream::Pursuers).random();
        let b: u64 = stream_rng(7, Stream::Evader).random();
        let c: u64 = stream_rng(7, Stream::Pursuers).random();
        assert_ne!(a, b);
        assert_eq!(a, c);
        assert_ne!(game_seed(1, 0), game_seed(1, 1));
        assert_ne!(game_seed(1, 0), game_seed(2, 0));
    }
}
