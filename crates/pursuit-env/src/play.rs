//! Playing games: one game between two players, and sets of games in parallel.

use crate::game::{Game, State};
use crate::geometry::Move;
use crate::players::{Policy, Side};
use crate::record::{GameRecord, Outcome};
use crate::seed::{Stream, game_seed, stream_rng};
use rayon::prelude::*;

/// Plays one game from `state` to its end and records it. The players' randomness comes from
/// the [`Stream::Pursuers`] and [`Stream::Evader`] streams of `seed`.
///
/// # Panics
/// If `pursuers` does not play [`Side::Pursuers`] or `evader` does not play [`Side::Evader`].
pub fn play_from(
    game: &Game,
    mut state: State,
    pursuers: &mut dyn Policy,
    evader: &mut dyn Policy,
    seed: u64,
) -> GameRecord {
    assert_eq!(pursuers.side(), Side::Pursuers, "the pursuer player must play the pursuers");
    assert_eq!(evader.side(), Side::Evader, "the evader player must play the evader");
    let n = game.n_agents();
    let np = game.n_pursuers();
    let mut rng_p = stream_rng(seed, Stream::Pursuers);
    let mut rng_e = stream_rng(seed, Stream::Evader);
    let max = game.config().max_steps as usize;
    let mut positions = Vec::with_capacity((max + 1) * n);
    let mut moves_log = Vec::with_capacity(max * n);
    positions.extend_from_slice(&state.positions);
    let mut moves = vec![Move::Stay; n];
    while !state.status.is_done() {
        pursuers.act(game, &state, &mut rng_p, &mut moves[..np]);
        evader.act(game, &state, &mut rng_e, &mut moves[np..]);
        game.step(&mut state, &moves);
        moves_log.extend_from_slice(&moves);
        positions.extend_from_slice(&state.positions);
    }
    GameRecord { seed, n_agents: n, positions, moves: moves_log, outcome: Outcome::of(game, &state) }
}

/// Plays one game with seed `seed`: the start comes from [`Game::reset`] with the
/// [`Stream::Start`] stream (the configured explicit start, if any, else a random one).
pub fn play(game: &Game, pursuers: &mut dyn Policy, evader: &mut dyn Policy, seed: u64) -> GameRecord {
    let state = game.reset(&mut stream_rng(seed, Stream::Start));
    play_from(game, state, pursuers, evader, seed)
}

/// Plays `games` games in parallel (rayon); game `g` has seed [`game_seed`]`(seed, g)` and its
/// own fresh copy of each player, so the result does not depend on the number of threads.
/// `on_game` is called once per finished game (for a progress bar).
pub fn simulate(
    game: &Game,
    pursuers: &dyn Policy,
    evader: &dyn Policy,
    games: usize,
    seed: u64,
    on_game: &(dyn Fn() + Sync),
) -> Vec<GameRecord> {
    simulate_range(game, pursuers, evader, 0..games, seed, on_game)
}

/// Games `range` of the set [`simulate`] plays (game `g` has seed [`game_seed`]`(seed, g)`
/// whatever the range), so a large set can be played and written in batches with the same
/// result as in one go.
pub fn simulate_range(
    game: &Game,
    pursuers: &dyn Policy,
    evader: &dyn Policy,
    range: std::ops::Range<usize>,
    seed: u64,
    on_game: &(dyn Fn() + Sync),
) -> Vec<GameRecord> {
    range
        .into_par_iter()
        .map(|g| {
            let record =
                play(game, pursuers.fresh().as_mut(), evader.fresh().as_mut(), game_seed(seed, g as u64));
            on_game();
            record
        })
        .collect()
}
