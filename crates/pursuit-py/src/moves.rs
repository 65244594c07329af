//! Actions from Python: integers `0..5` in the crate's move order.

use pursuit_env::{Game, Move};
use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

/// The move order, for messages.
pub const MOVE_ORDER: &str = "0 stay, 1 up, 2 down, 3 left, 4 right";

/// Action `a` of agent `agent` as a move, or the error naming both.
#[inline]
pub fn to_move(game: &Game, agent: usize, a: i64, place: impl FnOnce() -> String) -> Result<Move, PyErr> {
    match usize::try_from(a).ok().and_then(|i| Move::ALL.get(i)) {
        Some(&m) => Ok(m),
        None => Err(PyValueError::new_err(format!(
            "{}: the action of {} must be 0 to {} ({MOVE_ORDER}), got {a}",
            place(),
            game.agent_id(agent),
            Move::COUNT - 1
        ))),
    }
}
