//! [`GameConfig`]: every rule of the game as a documented setting, and its validation into a
//! [`Game`](crate::Game).
//!
//! Validation happens once, at the edge: [`GameConfig::validate`] is the only way to build a
//! `Game`, and each rule it enforces has its own [`ConfigError`] variant whose message names the
//! field and the rule.

use crate::geometry::{Boundary, Pos};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The largest accepted `width` or `height`; keeps cell indices and the exact solver's tables
/// within memory.
pub const MAX_SIDE: u32 = 4096;

/// The largest accepted `depth`, the third side. With [`MAX_SIDE`] on the other two, the box's
/// cells, `width * height * depth`, are also bounded by [`MAX_CELLS`].
pub const MAX_DEPTH: u32 = 4096;

/// The most cells accepted in the box (`width * height * depth`): 2^24, the most a 2-D game of
/// [`MAX_SIDE`] squared has, so a 3-D game's tables stay as small as the largest 2-D game's.
pub const MAX_CELLS: u64 = (MAX_SIDE as u64) * (MAX_SIDE as u64);

/// The largest accepted speed (cells per step): a move never needs to cross more than the grid,
/// and with [`MAX_STEPS`] rounds even an agent on an open boundary stays far inside `i32`
/// coordinates.
pub const MAX_SPEED: u32 = MAX_SIDE;

/// The largest accepted `max_steps`: a game record holds every round, so this bounds its size
/// (and, with [`MAX_SPEED`], how far an agent can travel: under 5 x 10^7 cells).
pub const MAX_STEPS: u32 = 10_000;

/// The most pursuers accepted: observations and critic inputs grow with the square of the
/// agent count.
pub const MAX_PURSUERS: u32 = 64;

/// The most obstacles accepted.
pub const MAX_OBSTACLES: usize = 1024;

/// The largest magnitude accepted for `rho` and `d_l`: rewards stay far from `f32` overflow
/// when summed over a game and discounted by the critics.
pub const MAX_REWARD: f32 = 1e6;

/// How the pursuers' terminal reward is shared (Eq. 14 versus Eq. 34).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RewardMode {
    /// Eq. 14: if any pursuer captures, every pursuer gets `+D_L`, else every pursuer `-D_L`.
    #[default]
    Shared,
    /// Eq. 34: pursuer `j` gets `+D_L` only if it is itself within the capture radius at the end.
    Individual,
}

/// An axis-aligned box of blocked cells: `x..x+width` by `y..y+height` by `z..z+depth`. In a
/// 2-D game (and in every file written before 3-D) it is a rectangle: `z` and `depth` are left
/// out and read as 0 and 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    /// Leftmost column.
    pub x: i32,
    /// Bottom row.
    pub y: i32,
    /// Number of columns, at least 1.
    pub width: u32,
    /// Number of rows, at least 1.
    pub height: u32,
    /// Lowest layer (3-D). Default 0.
    #[serde(default, skip_serializing_if = "is_zero_i32")]
    pub z: i32,
    /// Number of layers, at least 1 (3-D). Default 1.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub depth: u32,
}

fn is_zero_i32(v: &i32) -> bool {
    *v == 0
}

fn one() -> u32 {
    1
}

fn is_one(v: &u32) -> bool {
    *v == 1
}

impl Rect {
    /// The rectangle `x..x+width` by `y..y+height` of the plane (a box of depth 1 at `z = 0`).
    pub const fn new(x: i32, y: i32, width: u32, height: u32) -> Self {
        Self { x, y, width, height, z: 0, depth: 1 }
    }

    /// Whether `p` is one of the box's cells.
    pub fn contains(&self, p: Pos) -> bool {
        let inside = |v: i32, lo: i32, len: u32| v >= lo && i64::from(v) < i64::from(lo) + i64::from(len);
        inside(p.x, self.x, self.width) && inside(p.y, self.y, self.height) && inside(p.z, self.z, self.depth)
    }

    /// The number of cells it blocks.
    pub fn cells(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height) * u64::from(self.depth)
    }
}

/// One cell of an explicit start: `[x, y]` in a 2-D game, `[x, y, z]` in 3-D (`[x, y]` there is
/// the cell at `z = 0`). Written back as `[x, y]` whenever `z` is 0, so a 2-D configuration's
/// files keep their bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "Vec<i32>", into = "Vec<i32>")]
pub struct StartCell(pub Pos);

impl TryFrom<Vec<i32>> for StartCell {
    type Error = String;

    fn try_from(v: Vec<i32>) -> Result<Self, String> {
        match v[..] {
            [x, y] => Ok(StartCell(Pos::new(x, y))),
            [x, y, z] => Ok(StartCell(Pos::new3(x, y, z))),
            _ => Err(format!("a cell is [x, y] or [x, y, z], not {} numbers", v.len())),
        }
    }
}

impl From<StartCell> for Vec<i32> {
    fn from(c: StartCell) -> Vec<i32> {
        let Pos { x, y, z } = c.0;
        if z == 0 { vec![x, y] } else { vec![x, y, z] }
    }
}

impl From<[i32; 2]> for StartCell {
    fn from([x, y]: [i32; 2]) -> Self {
        StartCell(Pos::new(x, y))
    }
}

impl From<[i32; 3]> for StartCell {
    fn from([x, y, z]: [i32; 3]) -> Self {
        StartCell(Pos::new3(x, y, z))
    }
}

/// Explicit initial positions (used for side-by-side comparisons such as the paper's Fig. 14).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartConfig {
    /// One `[x, y]` (3-D: `[x, y, z]`) per pursuer, in pursuer order.
    pub pursuers: Vec<StartCell>,
    /// The evader's `[x, y]` (3-D: `[x, y, z]`).
    pub evader: StartCell,
}

impl StartConfig {
    /// The start of cells given as `[x, y]` (or `[x, y, z]`) arrays.
    pub fn new<C: Into<StartCell>>(pursuers: impl IntoIterator<Item = C>, evader: C) -> Self {
        Self { pursuers: pursuers.into_iter().map(Into::into).collect(), evader: evader.into() }
    }

    /// The positions in agent order: pursuers, then the evader.
    pub fn positions(&self) -> Vec<Pos> {
        self.pursuers.iter().chain(std::iter::once(&self.evader)).map(|c| c.0).collect()
    }
}

/// Every rule of the game. The defaults are the paper's game (SPEC section 1): a bounded 10 x 10
/// grid, two pursuers and one evader at speed 1, capture at L1 distance 1, 50 rounds, shared
/// reward with `rho = 1` and `D_L = 100`.
///
/// In TOML this is the `[game]` table; every field may be left out to take its default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GameConfig {
    /// Number of columns, `x in 0..width`. Default 10. At least 2.
    pub width: u32,
    /// Number of rows, `y in 0..height`. Default 10. At least 2.
    pub height: u32,
    /// Number of layers, `z in 0..depth` (SPEC section 10). Default 1: the 2-D game of the
    /// paper, with five moves. Above 1 the game is 3-D, with seven moves; then at least 2, and
    /// `width * height * depth` at most 2^24 cells.
    #[serde(skip_serializing_if = "is_one")]
    pub depth: u32,
    /// Number of pursuers. Default 2 (the paper's case). 1 to 64.
    pub n_pursuers: u32,
    /// Cells a pursuer moves per step, `u_P^max` of Eq. 2. Default 1. 1 to 4096.
    pub pursuer_speed: u32,
    /// Cells the evader moves per step, `u_E^max` of Eq. 3. Default 1. 1 to 4096.
    pub evader_speed: u32,
    /// Which sides are walls: `bounded` (default), `semi` (left and bottom) or `free`.
    pub boundary: Boundary,
    /// Boxes of blocked cells (rectangles in 2-D), inside the grid; at most 1024, covering at
    /// most four times the grid's cells in all. Default none.
    pub obstacles: Vec<Rect>,
    /// The evader is captured when a pursuer is within this L1 distance (`r_s` of Eq. 4).
    /// Default 1.
    pub capture_radius: u32,
    /// Maximum number of rounds `N`; a game not captured by then ends. Default 50. 1 to 10,000.
    pub max_steps: u32,
    /// `shared` (Eq. 14, default) or `individual` (Eq. 34) terminal reward for the pursuers.
    pub reward_mode: RewardMode,
    /// Magnitude of the per-step time reward `rho` (Eqs. 12-13). Default 1. 0 to 10^6.
    pub rho: f32,
    /// Magnitude of the terminal reward `D_L` (Eqs. 14-15, 34). Default 100. 0 to 10^6.
    pub d_l: f32,
    /// Explicit initial positions; when absent every game draws a random start (SPEC section 1).
    pub start: Option<StartConfig>,
}

impl Default for GameConfig {
    fn default() -> Self {
        Self {
            width: 10,
            height: 10,
            depth: 1,
            n_pursuers: 2,
            pursuer_speed: 1,
            evader_speed: 1,
            boundary: Boundary::Bounded,
            obstacles: Vec::new(),
            capture_radius: 1,
            max_steps: 50,
            reward_mode: RewardMode::Shared,
            rho: 1.0,
            d_l: 100.0,
            start: None,
        }
    }
}

impl GameConfig {
    /// The paper's obstacle scenario (E3): a 3 x 3 block in the upper-right corner
    /// (x 7..=9, y 7..=9) and a 3 x 4 block on the left side (x 0..=2, y 3..=6).
    pub fn paper_obstacles() -> Vec<Rect> {
        vec![Rect::new(7, 7, 3, 3), Rect::new(0, 3, 3, 4)]
    }

    /// Checks every rule and builds the game. See [`ConfigError`] for the rules.
    pub fn validate(self) -> Result<crate::Game, ConfigError> {
        crate::Game::new(self)
    }
}

/// A rule of [`GameConfig`] that a value broke. Each message names the field and the rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// `width` or `height` below 2, or `depth` 0.
    #[error("{field} must be at least 2 (got {value}): the evader starts on the central 2 x 2 cells")]
    GridTooSmall {
        /// `game.width` or `game.height`.
        field: &'static str,
        /// The value given.
        value: u32,
    },
    /// `width` or `height` above [`MAX_SIDE`].
    #[error("{field} must be at most {MAX_SIDE} (got {value})")]
    GridTooLarge {
        /// `game.width` or `game.height`.
        field: &'static str,
        /// The value given.
        value: u32,
    },
    /// `depth` of 0, or above [`MAX_DEPTH`].
    #[error(
        "game.depth must be 1 (a 2-D game) or 2 to {MAX_DEPTH} (a 3-D game, its evader starting on the central 2 x 2 x 2 cells); got {0}"
    )]
    BadDepth(u32),
    /// More cells than [`MAX_CELLS`].
    #[error("game.width x game.height x game.depth is {0} cells, more than the {MAX_CELLS} accepted")]
    TooManyCells(u64),
    /// No pursuer.
    #[error("game.n_pursuers must be at least 1 (got 0)")]
    NoPursuers,
    /// More pursuers than [`MAX_PURSUERS`].
    #[error("game.n_pursuers must be at most {MAX_PURSUERS} (got {0})")]
    TooManyPursuers(u32),
    /// A speed of 0.
    #[error("{field} must be at least 1 cell per step (got 0)")]
    ZeroSpeed {
        /// `game.pursuer_speed` or `game.evader_speed`.
        field: &'static str,
    },
    /// A speed above [`MAX_SPEED`].
    #[error("{field} must be at most {MAX_SPEED} cells per step (got {value})")]
    SpeedTooLarge {
        /// `game.pursuer_speed` or `game.evader_speed`.
        field: &'static str,
        /// The value given.
        value: u32,
    },
    /// `max_steps` of 0.
    #[error("game.max_steps must be at least 1 (got 0)")]
    ZeroMaxSteps,
    /// `max_steps` above [`MAX_STEPS`].
    #[error("game.max_steps must be at most {MAX_STEPS} (got {0})")]
    TooManySteps(u32),
    /// `rho` or `d_l` is NaN, infinite, negative or above [`MAX_REWARD`].
    #[error("{field} must be a number from 0 to 1e6 (got {})", reward_text(*value))]
    BadReward {
        /// `game.rho` or `game.d_l`.
        field: &'static str,
        /// The value given.
        value: f32,
    },
    /// More obstacles than [`MAX_OBSTACLES`], or obstacles covering far more than the grid.
    #[error("game.obstacles: {0}")]
    TooManyObstacles(String),
    /// An obstacle with no cells.
    #[error("game.obstacles[{index}] must have width, height and depth of at least 1 (got {size})")]
    EmptyObstacle {
        /// Index in `game.obstacles`.
        index: usize,
        /// Its size, `W x H` (3-D: `W x H x D`).
        size: String,
    },
    /// An obstacle reaching outside the grid.
    #[error("game.obstacles[{index}] ({place}) must lie inside the {grid} grid")]
    ObstacleOutsideGrid {
        /// Index in `game.obstacles`.
        index: usize,
        /// Where it is: `x X, y Y, W x H` (3-D: `x X, y Y, z Z, W x H x D`).
        place: String,
        /// The grid's size, `W x H` (3-D: `W x H x D`).
        grid: String,
    },

    /// An obstacle covering one of the evader's central start cells.
    #[error(
        "game.obstacles[{index}] covers the evader's start cell {cell}: the central 2 x 2 cells (3-D: 2 x 2 x 2) must stay free"
    )]
    ObstacleCoversEvaderStart {
        /// Index in `game.obstacles`.
        index: usize,
        /// The covered cell.
        cell: Pos,
    },
    /// Fewer free cells than agents.
    #[error("game.obstacles leave {free} free cells, fewer than the {needed} agents need")]
    TooFewFreeCells {
        /// Free cells left.
        free: usize,
        /// Agents to place.
        needed: usize,
    },
    /// No valid random start exists from some evader start cell.
    #[error(
        "game.capture_radius {radius} is too large: from the evader's start cell {cell} only {available} free cells lie beyond it, but {needed} pursuers must start there"
    )]
    CaptureRadiusTooLarge {
        /// The radius given.
        radius: u32,
        /// The evader start cell without room.
        cell: Pos,
        /// Free cells farther than the radius.
        available: usize,
        /// Pursuers to place.
        needed: usize,
    },
    /// `start` is inconsistent with the rest of the configuration.
    #[error("game.start {0}")]
    BadStart(#[from] StartError),
}

/// A reward value in words: an infinity read from a file came from a number too large for a
/// 32-bit float.
fn reward_text(value: f32) -> String {
    if value.is_infinite() {
        format!(
            "{}: beyond the range of a 32-bit float",
            if value > 0.0 { "a number above 3.4e38" } else { "a number below -3.4e38" }
        )
    } else {
        value.to_string()
    }
}

/// Why a set of initial positions is not a valid start.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum StartError {
    /// Wrong number of pursuer positions.
    #[error("gives {given} pursuer positions, but the game has {expected} pursuers")]
    WrongPursuerCount {
        /// Positions given.
        given: usize,
        /// `n_pursuers`.
        expected: usize,
    },
    /// A position outside the grid or on an obstacle.
    #[error("puts {agent} on {cell}, which is not a free cell of the grid")]
    NotFree {
        /// Agent id.
        agent: String,
        /// The cell.
        cell: Pos,
    },
    /// Two agents on one cell.
    #[error("puts {first} and {second} on the same cell {cell}")]
    SharedCell {
        /// One agent.
        first: String,
        /// The other agent.
        second: String,
        /// The cell.
        cell: Pos,
    },
    /// A pursuer starting within the capture radius.
    #[error("puts {agent} at L1 distance {distance} of the evader, within the capture radius {radius}")]
    StartsCaptured {
        /// Agent id.
        agent: String,
        /// Its distance to the evader.
        distance: i32,
        /// The capture radius.
        radius: u32,
    },
}
