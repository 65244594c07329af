//! Actions from Python: integers `0..5` in the crate's move order (`0..7` in a 3-D game).

use pursuit_env::{Game, Move};
use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

/// The move order, for messages.
pub const MOVE_ORDER: &str = "0 stay, 1 up, 2 down, 3 left, 4 right";

/// The move order of a 3-D game, for messages.
pub const MOVE_ORDER_3D: &str = "0 stay, 1 up, 2 down, 3 left, 4 right, 5 ascend, 6 descend";

/// Action `a` of agent `agent` as a move of `game`, or the error naming both (a move 5 or 6 in
/// a game of depth 1 is refused: the plane has no third axis).
#[inline]
pub fn to_move(game: &Game, agent: usize, a: i64, place: impl FnOnce() -> String) -> Result<Move, PyErr> {
    match usize::try_from(a).ok().and_then(|i| game.move_at(i)) {
        Some(m) => Ok(m),
        None => Err(PyValueError::new_err(format!(
            "{}: the action of {} must be 0 to {} ({}), got {a}",
            place(),
            game.agent_id(agent),
            game.n_moves() - 1,
            if game.dims() == 3 { MOVE_ORDER_3D } else { MOVE_ORDER }
        ))),
    }
}
