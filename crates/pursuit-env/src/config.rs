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

/// An axis-aligned rectangle of blocked cells: `x..x+width` by `y..y+height`.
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
}

impl Rect {
    /// Whether `p` is one of the rectangle's cells.
    pub fn contains(&self, p: Pos) -> bool {
        p.x >= self.x
            && p.y >= self.y
            && i64::from(p.x) < i64::from(self.x) + i64::from(self.width)
            && i64::from(p.y) < i64::from(self.y) + i64::from(self.height)
    }
}

/// Explicit initial positions (used for side-by-side comparisons such as the paper's Fig. 14).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartConfig {
    /// One `[x, y]` per pursuer, in pursuer order.
    pub pursuers: Vec<[i32; 2]>,
    /// The evader's `[x, y]`.
    pub evader: [i32; 2],
}

impl StartConfig {
    /// The positions in agent order: pursuers, then the evader.
    pub fn positions(&self) -> Vec<Pos> {
        self.pursuers.iter().chain(std::iter::once(&self.evader)).map(|&[x, y]| Pos::new(x, y)).collect()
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
    /// Number of pursuers. Default 2 (the paper's case). 1 to 64.
    pub n_pursuers: u32,
    /// Cells a pursuer moves per step, `u_P^max` of Eq. 2. Default 1. 1 to 4096.
    pub pursuer_speed: u32,
    /// Cells the evader moves per step, `u_E^max` of Eq. 3. Default 1. 1 to 4096.
    pub evader_speed: u32,
    /// Which sides are walls: `bounded` (default), `semi` (left and bottom) or `free`.
    pub boundary: Boundary,
    /// Rectangles of blocked cells, inside the grid; at most 1024, covering at most four times
    /// the grid's cells in all. Default none.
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
        vec![Rect { x: 7, y: 7, width: 3, height: 3 }, Rect { x: 0, y: 3, width: 3, height: 4 }]
    }

    /// Checks every rule and builds the game. See [`ConfigError`] for the rules.
    pub fn validate(self) -> Result<crate::Game, ConfigError> {
        crate::Game::new(self)
    }
}

/// A rule of [`GameConfig`] that a value broke. Each message names the field and the rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// `width` or `height` below 2.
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
    #[error("game.obstacles[{index}] must have width and height of at least 1 (got {width} x {height})")]
    EmptyObstacle {
        /// Index in `game.obstacles`.
        index: usize,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// An obstacle reaching outside the grid.
    #[error("game.obstacles[{index}] (x {x}, y {y}, {w} x {h}) must lie inside the {width} x {height} grid")]
    ObstacleOutsideGrid {
        /// Index in `game.obstacles`.
        index: usize,
        /// Its left column.
        x: i32,
        /// Its bottom row.
        y: i32,
        /// Its width.
        w: u32,
        /// Its height.
        h: u32,
        /// Grid width.
        width: u32,
        /// Grid height.
        height: u32,
    },
    /// An obstacle covering one of the evader's central start cells.
    #[error(
        "game.obstacles[{index}] covers the evader's start cell {cell}: the central 2 x 2 cells must stay free"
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
