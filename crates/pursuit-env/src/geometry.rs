//! Cells, moves and boundary modes: the vocabulary of the grid.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A cell of the grid, `x` to the right and `y` up (Eq. 1). Under the `semi` and `free`
/// boundary modes an agent can leave the `width x height` box, so coordinates are signed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Pos {
    /// Column, `0..width` on a bounded grid.
    pub x: i32,
    /// Row, `0..height` on a bounded grid; `up` increases it.
    pub y: i32,
}

impl Pos {
    /// The cell `(x, y)`.
    pub const fn new(x: i32, y: i32) -> Self {
        Self { x, y }
    }

    /// Grid-line (L1) distance, the paper's `r_i` of Eqs. 5-6.
    #[inline]
    pub fn l1(self, other: Pos) -> i32 {
        (self.x - other.x).abs() + (self.y - other.y).abs()
    }

    /// The neighbouring cell one step in direction `m` (`stay` gives the cell itself).
    #[inline]
    pub fn offset(self, m: Move) -> Pos {
        let (dx, dy) = m.delta();
        Pos::new(self.x + dx, self.y + dy)
    }
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// One of the five moves of Eqs. 2-3. The discriminant is the action index used by one-hot
/// encodings and by the learned actors' five logits: `stay, up, down, left, right`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[repr(u8)]
pub enum Move {
    /// Stay on the current cell.
    #[default]
    Stay = 0,
    /// `+y`.
    Up = 1,
    /// `-y`.
    Down = 2,
    /// `-x`.
    Left = 3,
    /// `+x`.
    Right = 4,
}

impl Move {
    /// All moves in action-index order.
    pub const ALL: [Move; 5] = [Move::Stay, Move::Up, Move::Down, Move::Left, Move::Right];
    /// The number of moves: every agent's number of actions.
    pub const COUNT: usize = Move::ALL.len();
    /// The four moves that change the cell.
    pub const DIRECTIONS: [Move; 4] = [Move::Up, Move::Down, Move::Left, Move::Right];

    /// Unit displacement `(dx, dy)`.
    #[inline]
    pub const fn delta(self) -> (i32, i32) {
        const DELTAS: [(i32, i32); 5] = [(0, 0), (0, 1), (0, -1), (-1, 0), (1, 0)];
        DELTAS[self as usize]
    }

    /// The action index `0..5`.
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The move with action index `i`, if `i < 5`.
    pub const fn from_index(i: usize) -> Option<Move> {
        match i {
            0 => Some(Move::Stay),
            1 => Some(Move::Up),
            2 => Some(Move::Down),
            3 => Some(Move::Left),
            4 => Some(Move::Right),
            _ => None,
        }
    }

    /// The lowercase name used in files: `stay`, `up`, `down`, `left`, `right`.
    pub const fn name(self) -> &'static str {
        match self {
            Move::Stay => "stay",
            Move::Up => "up",
            Move::Down => "down",
            Move::Left => "left",
            Move::Right => "right",
        }
    }

    /// Parses a name written by [`Move::name`].
    pub fn from_name(s: &str) -> Option<Move> {
        Move::ALL.into_iter().find(|m| m.name() == s)
    }
}

impl fmt::Display for Move {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which sides of the `width x height` box are walls (Fig. 16).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Walls on all four sides (the paper's default game).
    #[default]
    Bounded,
    /// Walls on the left and bottom only: `x >= 0` and `y >= 0`.
    Semi,
    /// No walls; only obstacles block.
    Free,
}

impl Boundary {
    /// The lowercase name used in configuration files.
    pub const fn name(self) -> &'static str {
        match self {
            Boundary::Bounded => "bounded",
            Boundary::Semi => "semi",
            Boundary::Free => "free",
        }
    }
}

impl fmt::Display for Boundary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn move_index_round_trips() {
        for m in Move::ALL {
            assert_eq!(Move::from_index(m.index()), Some(m));
            assert_eq!(Move::from_name(m.name()), Some(m));
        }
        assert_eq!(Move::from_index(5), None);
        assert_eq!(Move::from_name("north"), None);
    }

    #[test]
    fn up_increases_y_and_right_increases_x() {
        assert_eq!(Pos::new(3, 4).offset(Move::Up), Pos::new(3, 5));
        assert_eq!(Pos::new(3, 4).offset(Move::Right), Pos::new(4, 4));
        assert_eq!(Pos::new(3, 4).l1(Pos::new(0, 0)), 7);
    }
}
