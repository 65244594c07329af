//! Cells, moves and boundary modes: the vocabulary of the grid.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A cell of the grid, `x` to the right, `y` up (Eq. 1) and `z`, in a game of depth above 1, the
/// third axis (SPEC section 10). A 2-D game is the 3-D game of depth 1: every cell has `z = 0`.
/// Under the `semi` and `free` boundary modes an agent can leave the box, so coordinates are
/// signed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Pos {
    /// Column, `0..width` on a bounded grid.
    pub x: i32,
    /// Row, `0..height` on a bounded grid; `up` increases it.
    pub y: i32,
    /// Layer, `0..depth` on a bounded grid; `ascend` increases it. Always 0 in a 2-D game.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub z: i32,
}

fn is_zero(z: &i32) -> bool {
    *z == 0
}

impl Pos {
    /// The cell `(x, y)` of the plane (`z = 0`).
    pub const fn new(x: i32, y: i32) -> Self {
        Self { x, y, z: 0 }
    }

    /// The cell `(x, y, z)`.
    pub const fn new3(x: i32, y: i32, z: i32) -> Self {
        Self { x, y, z }
    }

    /// Grid-line (L1) distance over every axis, the paper's `r_i` of Eqs. 5-6.
    #[inline]
    pub fn l1(self, other: Pos) -> i32 {
        (self.x - other.x).abs() + (self.y - other.y).abs() + (self.z - other.z).abs()
    }

    /// The neighbouring cell one step in direction `m` (`stay` gives the cell itself).
    #[inline]
    pub fn offset(self, m: Move) -> Pos {
        let [dx, dy, dz] = m.delta3();
        Pos::new3(self.x + dx, self.y + dy, self.z + dz)
    }

    /// The coordinates as an array, `[x, y, z]`.
    #[inline]
    pub const fn coords(self) -> [i32; 3] {
        [self.x, self.y, self.z]
    }
}

impl fmt::Display for Pos {
    /// `(x, y)` on the plane, `(x, y, z)` off it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.z == 0 {
            write!(f, "({}, {})", self.x, self.y)
        } else {
            write!(f, "({}, {}, {})", self.x, self.y, self.z)
        }
    }
}

/// The box of a game: `width x height x depth` cells (`depth` 1 in 2-D), and its cells' indices
/// in row-major order, bottom layer first. The one indexing of every table over the box's cells
/// (the game's blocked and padded cells, the exact solver's cells).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Extent {
    /// Columns.
    pub width: i32,
    /// Rows.
    pub height: i32,
    /// Layers: 1 in 2-D.
    pub depth: i32,
}

impl Extent {
    /// Whether `p` lies in the box.
    #[inline]
    pub fn contains(self, p: Pos) -> bool {
        p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x < self.width && p.y < self.height && p.z < self.depth
    }

    /// The index of the cell `p`, `(z * height + y) * width + x`; `None` outside the box.
    #[inline]
    pub fn index(self, p: Pos) -> Option<usize> {
        self.contains(p).then(|| ((p.z * self.height + p.y) * self.width + p.x) as usize)
    }

    /// The number of cells.
    pub fn cells(self) -> usize {
        (self.width * self.height * self.depth) as usize
    }

    /// The size in words: `10 x 10`, or `6 x 6 x 6` with a third side.
    pub fn text(self) -> String {
        if self.depth > 1 {
            format!("{} x {} x {}", self.width, self.height, self.depth)
        } else {
            format!("{} x {}", self.width, self.height)
        }
    }
}

/// One of the moves of Eqs. 2-3, and of SPEC section 10 in 3-D. The discriminant is the action
/// index used by one-hot encodings and by the learned actors' logits: `stay, up, down, left,
/// right` (the five of a 2-D game, [`Move::PLANE`]), then `ascend, descend` (`+z`, `-z`), offered
/// only in a game of depth above 1.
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
    /// `+z` (3-D only).
    Ascend = 5,
    /// `-z` (3-D only).
    Descend = 6,
}

impl Move {
    /// The five moves of a 2-D game (depth 1), in action-index order.
    pub const PLANE: [Move; 5] = [Move::Stay, Move::Up, Move::Down, Move::Left, Move::Right];
    /// The seven moves of a 3-D game (depth above 1), in action-index order: [`Move::PLANE`],
    /// then `ascend`, `descend`.
    pub const SPACE: [Move; 7] =
        [Move::Stay, Move::Up, Move::Down, Move::Left, Move::Right, Move::Ascend, Move::Descend];
    /// The most moves of any game (3-D): the room a per-move table needs. A game's own moves
    /// are `Game::moves`.
    pub const MAX_COUNT: usize = Move::SPACE.len();
    /// The moves of a game in `dims` (2 or 3) dimensions.
    #[inline]
    pub const fn of_dims(dims: usize) -> &'static [Move] {
        if dims == 3 { &Move::SPACE } else { &Move::PLANE }
    }

    /// Unit displacement `(dx, dy)` in the plane (0, 0 for `ascend` and `descend`).
    #[inline]
    pub const fn delta(self) -> (i32, i32) {
        let [dx, dy, _] = self.delta3();
        (dx, dy)
    }

    /// Unit displacement `[dx, dy, dz]`.
    #[inline]
    pub const fn delta3(self) -> [i32; 3] {
        const DELTAS: [[i32; 3]; 7] =
            [[0, 0, 0], [0, 1, 0], [0, -1, 0], [-1, 0, 0], [1, 0, 0], [0, 0, 1], [0, 0, -1]];
        DELTAS[self as usize]
    }

    /// The action index `0..7`.
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The move with action index `i`, if `i < 7` (a game of depth 1 offers only `i < 5`).
    pub const fn from_index(i: usize) -> Option<Move> {
        match i {
            0 => Some(Move::Stay),
            1 => Some(Move::Up),
            2 => Some(Move::Down),
            3 => Some(Move::Left),
            4 => Some(Move::Right),
            5 => Some(Move::Ascend),
            6 => Some(Move::Descend),
            _ => None,
        }
    }

    /// The lowercase name used in files: `stay`, `up`, `down`, `left`, `right`, `ascend`,
    /// `descend`.
    pub const fn name(self) -> &'static str {
        match self {
            Move::Stay => "stay",
            Move::Up => "up",
            Move::Down => "down",
            Move::Left => "left",
            Move::Right => "right",
            Move::Ascend => "ascend",
            Move::Descend => "descend",
        }
    }

    /// Parses a name written by [`Move::name`].
    pub fn from_name(s: &str) -> Option<Move> {
        Move::SPACE.into_iter().find(|m| m.name() == s)
    }
}

impl fmt::Display for Move {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which sides of the box are walls (Fig. 16), on every axis of the game.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Walls on every side (the paper's default game).
    #[default]
    Bounded,
    /// Walls on the low side of each axis only: `x >= 0` and `y >= 0` (the left and bottom),
    /// and `z >= 0` in 3-D.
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
        for m in Move::SPACE {
            assert_eq!(Move::from_index(m.index()), Some(m));
            assert_eq!(Move::from_name(m.name()), Some(m));
        }
        assert_eq!(Move::from_index(7), None);
        assert_eq!(Move::PLANE, Move::SPACE[..5]);
        assert_eq!(Move::from_name("north"), None);
    }

    #[test]
    fn up_increases_y_and_right_increases_x() {
        assert_eq!(Pos::new(3, 4).offset(Move::Up), Pos::new(3, 5));
        assert_eq!(Pos::new(3, 4).offset(Move::Right), Pos::new(4, 4));
        assert_eq!(Pos::new(3, 4).l1(Pos::new(0, 0)), 7);
        assert_eq!(Pos::new(3, 4).offset(Move::Ascend), Pos::new3(3, 4, 1));
        assert_eq!(Pos::new3(3, 4, 2).l1(Pos::new(0, 0)), 9);
    }
}
