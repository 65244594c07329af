//! [`Game`], the validated rules, and [`State`], one position of play.
//!
//! The state is a plain value and randomness is an argument: [`Game::reset`] draws a start from
//! the caller's generator, [`Game::step`] is a pure function of the state and the joint move.

use crate::config::{
    ConfigError, GameConfig, MAX_CELLS, MAX_DEPTH, MAX_OBSTACLES, MAX_PURSUERS, MAX_REWARD, MAX_SIDE,
    MAX_SPEED, MAX_STEPS, RewardMode, StartError,
};
use crate::geometry::{Boundary, Extent, Move, Pos};
use rand::Rng;

/// Whole random starts drawn before [`Game::random_start`] samples the valid starts directly.
pub const START_ATTEMPTS: usize = 64;

/// Whether an agent is a pursuer or the evader.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// One of the `n_pursuers` pursuers.
    Pursuer,
    /// The evader.
    Evader,
}

impl Role {
    /// `pursuer` or `evader`, as written in files.
    pub const fn name(self) -> &'static str {
        match self {
            Role::Pursuer => "pursuer",
            Role::Evader => "evader",
        }
    }
}

/// Where the game stands after a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Status {
    /// The game goes on.
    #[default]
    Running,
    /// A pursuer is within the capture radius; `capturer` is the nearest such pursuer (lowest
    /// index on ties).
    Captured {
        /// Index of the capturing pursuer.
        capturer: usize,
    },
    /// `max_steps` rounds passed without capture.
    Escaped,
}

impl Status {
    /// Whether the game has ended.
    #[inline]
    pub const fn is_done(self) -> bool {
        !matches!(self, Status::Running)
    }
}

/// Where the evader's final cell is, from the number of axes along which a neighbour is blocked
/// (a wall or an obstacle on at least one side; SPEC sections 4 and 10). A 2-D game names 1 axis
/// `boundary` and 2 `corner`; a 3-D game names 1 `face`, 2 `edge` and 3 `corner`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CaptureLocation {
    /// Blocked along every axis: two in 2-D, three in 3-D.
    Corner,
    /// 3-D: blocked along two of the three axes.
    Edge,
    /// 3-D: blocked along one axis.
    Face,
    /// 2-D: blocked along one of the two axes.
    Boundary,
    /// No neighbour blocked.
    Interior,
}

impl CaptureLocation {
    /// Every location of either game, in file order.
    pub const ALL: [CaptureLocation; 5] = [
        CaptureLocation::Corner,
        CaptureLocation::Edge,
        CaptureLocation::Face,
        CaptureLocation::Boundary,
        CaptureLocation::Interior,
    ];
    /// The locations of a 2-D game, in file order.
    pub const PLANE: [CaptureLocation; 3] =
        [CaptureLocation::Corner, CaptureLocation::Boundary, CaptureLocation::Interior];
    /// The locations of a 3-D game, in file order.
    pub const SPACE: [CaptureLocation; 4] =
        [CaptureLocation::Corner, CaptureLocation::Edge, CaptureLocation::Face, CaptureLocation::Interior];

    /// The locations of a game in `dims` (2 or 3) dimensions, in file order.
    pub const fn of_dims(dims: usize) -> &'static [CaptureLocation] {
        if dims == 3 { &Self::SPACE } else { &Self::PLANE }
    }

    /// The location blocked along `axes` of the `dims` axes of a game.
    pub const fn from_blocked_axes(dims: usize, axes: usize) -> Self {
        match (dims == 3, axes) {
            (_, 0) => CaptureLocation::Interior,
            (false, 1) => CaptureLocation::Boundary,
            (true, 1) => CaptureLocation::Face,
            (true, 2) => CaptureLocation::Edge,
            _ => CaptureLocation::Corner,
        }
    }

    /// `corner`, `edge`, `face`, `boundary` or `interior`, as written in files.
    pub const fn name(self) -> &'static str {
        match self {
            CaptureLocation::Corner => "corner",
            CaptureLocation::Edge => "edge",
            CaptureLocation::Face => "face",
            CaptureLocation::Boundary => "boundary",
            CaptureLocation::Interior => "interior",
        }
    }

    /// Parses a name written by [`CaptureLocation::name`].
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.name() == s)
    }
}

/// One position of play: where every agent is, how many rounds have passed, and whether the game
/// has ended. Agents are ordered pursuers first (`0..n_pursuers`), then the evader.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct State {
    /// Agent positions, `[n_agents]`.
    pub positions: Vec<Pos>,
    /// Rounds played so far, `t` of the paper.
    pub t: u32,
    /// Running, captured or escaped.
    pub status: Status,
}

impl State {
    /// The evader's position (the last agent).
    #[inline]
    pub fn evader(&self) -> Pos {
        self.positions[self.positions.len() - 1]
    }

    /// The pursuers' positions.
    #[inline]
    pub fn pursuers(&self) -> &[Pos] {
        &self.positions[..self.positions.len() - 1]
    }
}

/// The validated rules of one game variant. Built only by [`GameConfig::validate`], so every
/// `Game` satisfies every rule of [`ConfigError`].
#[derive(Clone, Debug)]
pub struct Game {
    config: GameConfig,
    n_pursuers: usize,
    width: i32,
    height: i32,
    /// The third side: 1 in a 2-D game.
    depth: i32,
    /// 2 (depth 1) or 3: the coordinates per agent in an observation.
    dims: usize,
    /// `blocked[(z * height + y) * width + x]`: an obstacle cell of the box.
    blocked: Vec<bool>,
    /// Whether an agent may stand on each cell of the box grown by one cell on every side,
    /// `free_padded[((z + 1) * (height + 2) + (y + 1)) * (width + 2) + (x + 1)]`: the hot path of
    /// every move is one look-up here, since a move from inside the box stops at the first
    /// blocked cell and so never looks further out than the padding. Only under `semi` and
    /// `free` can an agent stand beyond it. A 2-D game pads only its plane (`z = 0`): it has no
    /// cell off it.
    free_padded: Vec<bool>,
    /// Every free cell of the box, row-major, bottom layer first: where pursuers start.
    free_cells: Vec<Pos>,
    /// The central 2 x 2 cells (3-D: 2 x 2 x 2): where the evader starts.
    evader_starts: Vec<Pos>,
    /// For each evader start cell, the free cells a pursuer may start on (beyond the capture
    /// radius).
    start_room: Vec<usize>,
    /// `1 / (max(width, height, depth) - 1)`, the observation scale.
    obs_scale: f32,
}

/// The farthest cell, on either axis, an observation from outside may describe (in cells from
/// the origin, and as an offset between agents): 2^21, two million cells, so that whatever a
/// player then computes in `i32` stays in range: a position (own cell plus offset) is within
/// 2^22 of the origin, two positions at most 2^24 apart in L1, and a sum of such distances over
/// the most pursuers (64) at most 2^30.
pub const MAX_OBSERVED_CELL: i32 = 1 << 21;

impl Game {
    pub(crate) fn new(config: GameConfig) -> Result<Self, ConfigError> {
        for (field, value) in [("game.width", config.width), ("game.height", config.height)] {
            if value < 2 {
                return Err(ConfigError::GridTooSmall { field, value });
            }
            if value > MAX_SIDE {
                return Err(ConfigError::GridTooLarge { field, value });
            }
        }
        if config.depth == 0 || config.depth > MAX_DEPTH {
            return Err(ConfigError::BadDepth(config.depth));
        }
        let cells = u64::from(config.width) * u64::from(config.height) * u64::from(config.depth);
        if cells > MAX_CELLS {
            return Err(ConfigError::TooManyCells(cells));
        }
        if config.n_pursuers == 0 {
            return Err(ConfigError::NoPursuers);
        }
        if config.n_pursuers > MAX_PURSUERS {
            return Err(ConfigError::TooManyPursuers(config.n_pursuers));
        }
        for (field, value) in
            [("game.pursuer_speed", config.pursuer_speed), ("game.evader_speed", config.evader_speed)]
        {
            if value == 0 {
                return Err(ConfigError::ZeroSpeed { field });
            }
            if value > MAX_SPEED {
                return Err(ConfigError::SpeedTooLarge { field, value });
            }
        }
        if config.max_steps == 0 {
            return Err(ConfigError::ZeroMaxSteps);
        }
        if config.max_steps > MAX_STEPS {
            return Err(ConfigError::TooManySteps(config.max_steps));
        }
        for (field, value) in [("game.rho", config.rho), ("game.d_l", config.d_l)] {
            if !(0.0..=MAX_REWARD).contains(&value) {
                return Err(ConfigError::BadReward { field, value });
            }
        }
        let (width, height, depth) = (config.width as i32, config.height as i32, config.depth as i32);
        let dims = if depth > 1 { 3 } else { 2 };
        if config.obstacles.len() > MAX_OBSTACLES {
            return Err(ConfigError::TooManyObstacles(format!(
                "at most {MAX_OBSTACLES} rectangles (got {})",
                config.obstacles.len()
            )));
        }
        let area = config.obstacles.iter().fold(0u64, |a, r| a.saturating_add(r.cells()));
        if area > 4 * cells {
            let what = if dims == 3 { "boxes" } else { "rectangles" };
            return Err(ConfigError::TooManyObstacles(format!(
                "the {what} cover {area} cells in all, more than four times the grid's {cells}"
            )));
        }
        let extent = Extent { width, height, depth };
        let grid = extent.text();
        let mut blocked = vec![false; cells as usize];
        for (index, r) in config.obstacles.iter().enumerate() {
            let (size, place) = if dims == 3 || r.z != 0 || r.depth != 1 {
                let size = format!("{} x {} x {}", r.width, r.height, r.depth);
                let place = format!("x {}, y {}, z {}, {size}", r.x, r.y, r.z);
                (size, place)
            } else {
                let size = format!("{} x {}", r.width, r.height);
                (size.clone(), format!("x {}, y {}, {size}", r.x, r.y))
            };
            if r.width == 0 || r.height == 0 || r.depth == 0 {
                return Err(ConfigError::EmptyObstacle { index, size });
            }
            let within =
                |lo: i32, len: u32, side: i32| lo >= 0 && i64::from(lo) + i64::from(len) <= i64::from(side);
            if !(within(r.x, r.width, width) && within(r.y, r.height, height) && within(r.z, r.depth, depth))
            {
                return Err(ConfigError::ObstacleOutsideGrid { index, place, grid });
            }
            for z in r.z..r.z + r.depth as i32 {
                for y in r.y..r.y + r.height as i32 {
                    for x in r.x..r.x + r.width as i32 {
                        blocked[extent.index(Pos::new3(x, y, z)).expect("a box inside the grid")] = true;
                    }
                }
            }
        }
        let (cx, cy, cz) = ((width - 1) / 2, (height - 1) / 2, (depth - 1) / 2);
        let layers: &[i32] = if dims == 3 { &[0, 1] } else { &[0] };
        let evader_starts: Vec<Pos> = layers
            .iter()
            .flat_map(|&dz| {
                [(0, 0), (1, 0), (0, 1), (1, 1)]
                    .into_iter()
                    .map(move |(dx, dy)| Pos::new3(cx + dx, cy + dy, cz + dz))
            })
            .collect();
        for &cell in &evader_starts {
            if let Some(index) = config.obstacles.iter().position(|r| r.contains(cell)) {
                return Err(ConfigError::ObstacleCoversEvaderStart { index, cell });
            }
        }
        let free_cells: Vec<Pos> = (0..depth)
            .flat_map(|z| (0..height).flat_map(move |y| (0..width).map(move |x| Pos::new3(x, y, z))))
            .filter(|&p| !blocked[extent.index(p).expect("a cell of the box")])
            .collect();
        let n_pursuers = config.n_pursuers as usize;
        if free_cells.len() < n_pursuers + 1 {
            return Err(ConfigError::TooFewFreeCells { free: free_cells.len(), needed: n_pursuers + 1 });
        }
        let radius = config.capture_radius;
        let mut start_room = Vec::with_capacity(evader_starts.len());
        for &cell in &evader_starts {
            let available = free_cells.iter().filter(|p| i64::from(p.l1(cell)) > i64::from(radius)).count();
            if available < n_pursuers {
                return Err(ConfigError::CaptureRadiusTooLarge {
                    radius,
                    cell,
                    available,
                    needed: n_pursuers,
                });
            }
            start_room.push(available);
        }
        let obs_scale = 1.0 / (width.max(height).max(depth) - 1) as f32;
        let mut game = Self {
            free_padded: Vec::new(),
            n_pursuers,
            width,
            height,
            depth,
            dims,
            blocked,
            free_cells,
            evader_starts,
            start_room,
            obs_scale,
            config,
        };
        let layers = if dims == 3 { -1..=depth } else { 0..=0 };
        game.free_padded = layers
            .flat_map(|z| (-1..=height).flat_map(move |y| (-1..=width).map(move |x| Pos::new3(x, y, z))))
            .map(|p| game.is_free_slow(p))
            .collect();
        if let Some(start) = &game.config.start {
            game.state_at(start.positions())?;
        }
        Ok(game)
    }

    /// The configuration this game was built from.
    pub fn config(&self) -> &GameConfig {
        &self.config
    }

    /// Grid width.
    pub fn width(&self) -> i32 {
        self.width
    }

    /// Grid height.
    pub fn height(&self) -> i32 {
        self.height
    }

    /// Grid depth, the third side: 1 in a 2-D game.
    pub fn depth(&self) -> i32 {
        self.depth
    }

    /// The number of dimensions: 2 (depth 1) or 3.
    #[inline]
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The moves of this game in action-index order: five in 2-D, seven in 3-D.
    #[inline]
    pub fn moves(&self) -> &'static [Move] {
        Move::of_dims(self.dims)
    }

    /// The number of moves, every agent's number of actions (the learned actors' logits).
    #[inline]
    pub fn n_moves(&self) -> usize {
        self.moves().len()
    }

    /// The move with action index `i` if this game offers it (`i < 5` in 2-D, `i < 7` in 3-D).
    #[inline]
    pub fn move_at(&self, i: usize) -> Option<Move> {
        self.moves().get(i).copied()
    }

    /// The capture locations of this game, in file order.
    pub fn capture_locations(&self) -> &'static [CaptureLocation] {
        CaptureLocation::of_dims(self.dims)
    }

    /// The grid's size in words: `10 x 10`, or `6 x 6 x 6` in 3-D.
    pub fn size_text(&self) -> String {
        self.extent().text()
    }

    /// The number of cells of the box, `width * height * depth`.
    pub fn n_cells(&self) -> usize {
        self.extent().cells()
    }

    /// The box and its cell indices.
    #[inline]
    pub fn extent(&self) -> Extent {
        Extent { width: self.width, height: self.height, depth: self.depth }
    }

    /// Number of pursuers.
    #[inline]
    pub fn n_pursuers(&self) -> usize {
        self.n_pursuers
    }

    /// Number of agents: the pursuers and the evader.
    #[inline]
    pub fn n_agents(&self) -> usize {
        self.n_pursuers + 1
    }

    /// The evader's agent index (the last one).
    #[inline]
    pub fn evader(&self) -> usize {
        self.n_pursuers
    }

    /// Length of one agent's observation: `dims * n_agents` (6 in the paper's game, 9 for two
    /// pursuers in 3-D).
    #[inline]
    pub fn obs_dim(&self) -> usize {
        self.dims * self.n_agents()
    }

    /// Length of the global state for centralised critics: `n_agents * obs_dim` (18).
    #[inline]
    pub fn state_dim(&self) -> usize {
        self.n_agents() * self.obs_dim()
    }

    /// The role of agent `i`.
    #[inline]
    pub fn role(&self, agent: usize) -> Role {
        if agent < self.n_pursuers { Role::Pursuer } else { Role::Evader }
    }

    /// The id of agent `i` used in files: `pursuer_0`, `pursuer_1`, ..., `evader`.
    pub fn agent_id(&self, agent: usize) -> String {
        if agent < self.n_pursuers { format!("pursuer_{agent}") } else { "evader".to_owned() }
    }

    /// The index of an agent id written by [`Game::agent_id`].
    pub fn agent_index(&self, id: &str) -> Option<usize> {
        if id == "evader" {
            return Some(self.n_pursuers);
        }
        let i: usize = id.strip_prefix("pursuer_")?.parse().ok()?;
        (i < self.n_pursuers && id == format!("pursuer_{i}")).then_some(i)
    }

    /// Cells agent `i` moves per step.
    #[inline]
    pub fn speed(&self, agent: usize) -> u32 {
        if agent < self.n_pursuers { self.config.pursuer_speed } else { self.config.evader_speed }
    }

    /// Whether `p` lies in the box (`z = 0` in a 2-D game).
    #[inline]
    pub fn in_grid(&self, p: Pos) -> bool {
        self.extent().contains(p)
    }

    /// The index of a cell of the box in row-major order, bottom layer first (the order of
    /// [`Game::free_cells`] among the free ones); `None` outside the box.
    #[inline]
    pub fn cell_index(&self, p: Pos) -> Option<usize> {
        self.extent().index(p)
    }

    /// Whether an agent may stand on `p`: not an obstacle, and not beyond a wall.
    #[inline(always)]
    pub fn is_free(&self, p: Pos) -> bool {
        // A 2-D game has no cell off its plane.
        if self.dims == 2 { p.z == 0 && self.is_free_d::<2>(p) } else { self.is_free_d::<3>(p) }
    }

    /// [`Game::is_free`] in a game of `D = self.dims` dimensions (in 2-D, of a cell on the
    /// plane). The rules are written once, for any `D`, and compiled for each: in 2-D
    /// every cell lies on the plane `z = 0`, so the third axis costs nothing there (measured:
    /// checking it anyway slowed the 2-D step by a fifth).
    #[inline(always)]
    fn is_free_d<const D: usize>(&self, p: Pos) -> bool {
        let (px, py, pz) =
            (p.x.wrapping_add(1) as u32, p.y.wrapping_add(1) as u32, p.z.wrapping_add(1) as u32);
        let (pw, ph, pd) = ((self.width + 2) as u32, (self.height + 2) as u32, (self.depth + 2) as u32);
        if D == 2 {
            // A 2-D game's padded table is its one plane.
            if px < pw && py < ph {
                return self.free_padded[(py * pw + px) as usize];
            }
        } else if px < pw && py < ph && pz < pd {
            return self.free_padded[((pz * ph + py) * pw + px) as usize];
        }
        self.is_free_slow(p)
    }

    /// [`Game::is_free`] from the rules, without the padded table.
    #[cold]
    fn is_free_slow(&self, p: Pos) -> bool {
        if let Some(i) = self.cell_index(p) {
            return !self.blocked[i];
        }
        if self.dims == 2 && p.z != 0 {
            return false;
        }
        match self.config.boundary {
            Boundary::Bounded => false,
            Boundary::Semi => p.x >= 0 && p.y >= 0 && p.z >= 0,
            Boundary::Free => true,
        }
    }

    /// Every free cell of the box, row-major (bottom row first, bottom layer first).
    pub fn free_cells(&self) -> &[Pos] {
        &self.free_cells
    }

    /// The cells the evader's random start is drawn from (the central 2 x 2, 3-D: 2 x 2 x 2).
    pub fn evader_starts(&self) -> &[Pos] {
        &self.evader_starts
    }

    /// Where a move of `speed` cells in direction `m` from `p` ends: one cell at a time, stopping
    /// at the last free cell before a wall or an obstacle.
    /// In a 2-D game, `ascend` and `descend` (which it does not offer, and its edges refuse)
    /// leave an agent where it is: the plane has no third axis.
    #[inline(always)]
    pub fn moved(&self, p: Pos, m: Move, speed: u32) -> Pos {
        if self.dims == 2 { self.moved_d::<2>(p, m, speed) } else { self.moved_d::<3>(p, m, speed) }
    }

    /// [`Game::moved`] in a game of `D = self.dims` dimensions.
    #[inline(always)]
    fn moved_d<const D: usize>(&self, p: Pos, m: Move, speed: u32) -> Pos {
        // Branch-free on purpose: with random or learned moves the direction is unpredictable,
        // and a mispredicted branch per agent costs more than the whole move. `stay` has delta
        // (0, 0, 0), so it ends where it starts; a blocked step leaves the agent in place, and
        // every later step of the same move is blocked in the same way.
        let [dx, dy, dz] = m.delta3();
        let dz = if D == 3 { dz } else { 0 };
        let mut at = p;
        for _ in 0..speed {
            let next = Pos::new3(at.x + dx, at.y + dy, at.z + dz);
            at = if self.is_free_d::<D>(next) { next } else { at };
        }
        at
    }

    /// Where a move of `m` takes agent `agent` from `p`.
    #[inline(always)]
    pub fn moved_agent(&self, agent: usize, p: Pos, m: Move) -> Pos {
        self.moved(p, m, self.speed(agent))
    }

    /// The capture location of an evader on `p` (SPEC sections 4 and 10): the number of this
    /// game's axes along which a neighbour is blocked.
    pub fn capture_location(&self, p: Pos) -> CaptureLocation {
        let blocked = |m: Move| !self.is_free(p.offset(m));
        let axes: &[[Move; 2]] =
            &[[Move::Up, Move::Down], [Move::Left, Move::Right], [Move::Ascend, Move::Descend]];
        let n = axes[..self.dims].iter().filter(|&&[a, b]| blocked(a) || blocked(b)).count();
        CaptureLocation::from_blocked_axes(self.dims, n)
    }

    /// Whether pursuer position `p` captures an evader on `e`.
    #[inline]
    pub fn within_capture(&self, p: Pos, e: Pos) -> bool {
        i64::from(p.l1(e)) <= i64::from(self.config.capture_radius)
    }

    /// A lower bound on the rounds to a capture from `positions` (pursuers, then the evader),
    /// whatever anyone plays: a round closes a pursuer's distance to the evader by at most the
    /// sum of their speeds (walls and obstacles only stop a move short), so pursuer `i` at L1
    /// distance `d` needs at least `ceil((d - capture_radius) / (speed_i + evader_speed))`
    /// rounds. 0 where a pursuer is within the capture radius.
    pub fn fewest_rounds_to_capture(&self, positions: &[Pos]) -> u64 {
        let n = self.n_pursuers;
        let e = positions[n];
        let radius = i64::from(self.config.capture_radius);
        let evader_speed = u64::from(self.speed(n));
        positions[..n]
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let gap = (i64::from(p.l1(e)) - radius).max(0).unsigned_abs();
                gap.div_ceil(u64::from(self.speed(i)) + evader_speed)
            })
            .min()
            .unwrap_or(u64::MAX)
    }

    /// The status of positions after `t` rounds: captured by the nearest pursuer within the
    /// capture radius (lowest index on ties), else escaped if `t >= max_steps`, else running.
    #[inline]
    pub fn judge(&self, positions: &[Pos], t: u32) -> Status {
        let e = positions[self.n_pursuers];
        // Branch-free nearest pursuer; strict `<` keeps the lowest index on ties.
        let (mut best_d, mut best_i) = (i32::MAX, 0);
        for (i, &p) in positions[..self.n_pursuers].iter().enumerate() {
            let d = p.l1(e);
            let nearer = d < best_d;
            best_d = if nearer { d } else { best_d };
            best_i = if nearer { i } else { best_i };
        }
        self.status_of(best_d, best_i, t)
    }

    /// The status after `t` rounds when the nearest pursuer, `nearest`, is at `distance`.
    #[inline(always)]
    fn status_of(&self, distance: i32, nearest: usize, t: u32) -> Status {
        if i64::from(distance) <= i64::from(self.config.capture_radius) {
            Status::Captured { capturer: nearest }
        } else if t >= self.config.max_steps {
            Status::Escaped
        } else {
            Status::Running
        }
    }

    /// A validated state at round 0 from explicit positions (pursuers, then the evader): every
    /// agent on a free cell of the box, no two on one cell, no pursuer within the capture radius.
    pub fn state_at(&self, positions: Vec<Pos>) -> Result<State, StartError> {
        if positions.len() != self.n_agents() {
            return Err(StartError::WrongPursuerCount {
                given: positions.len().saturating_sub(1),
                expected: self.n_pursuers,
            });
        }
        for (i, &p) in positions.iter().enumerate() {
            if !self.in_grid(p) || !self.is_free(p) {
                return Err(StartError::NotFree { agent: self.agent_id(i), cell: p });
            }
            if let Some(j) = positions[..i].iter().position(|&q| q == p) {
                return Err(StartError::SharedCell {
                    first: self.agent_id(j),
                    second: self.agent_id(i),
                    cell: p,
                });
            }
        }
        let e = positions[self.n_pursuers];
        for (i, &p) in positions[..self.n_pursuers].iter().enumerate() {
            if self.within_capture(p, e) {
                return Err(StartError::StartsCaptured {
                    agent: self.agent_id(i),
                    distance: p.l1(e),
                    radius: self.config.capture_radius,
                });
            }
        }
        Ok(State { positions, t: 0, status: Status::Running })
    }

    /// Draws a random start (SPEC section 1): the evader uniform over the central 2 x 2 cells,
    /// each pursuer uniform over the free cells; a draw in which a pursuer starts within the
    /// capture radius or two agents share a cell is thrown away and drawn again.
    ///
    /// When such draws keep failing (many pursuers on a small grid, where nearly every draw
    /// has two pursuers on one cell, and drawing again would take practically forever), the
    /// same distribution is sampled directly after [`START_ATTEMPTS`] failures: the evader's
    /// cell with probability proportional to the number of valid pursuer placements around it,
    /// then the pursuers one by one among the cells still allowed. Each draw is an exact sample
    /// of the valid starts, so the mixture is too; a game whose first draws succeed (every
    /// ordinary game) is drawn exactly as before.
    pub fn random_start<R: Rng + ?Sized>(&self, rng: &mut R, positions: &mut Vec<Pos>) {
        let n = self.n_pursuers;
        positions.clear();
        positions.resize(n + 1, Pos::default());
        for _ in 0..START_ATTEMPTS {
            let e = self.evader_starts[rng.random_range(0..self.evader_starts.len())];
            positions[n] = e;
            let mut ok = true;
            for i in 0..n {
                let p = self.free_cells[rng.random_range(0..self.free_cells.len())];
                positions[i] = p;
                ok &= p != e && !self.within_capture(p, e) && !positions[..i].contains(&p);
            }
            if ok {
                return;
            }
        }
        // The evader's cell, weighted by the ordered placements of n distinct allowed cells.
        let log_w: Vec<f64> =
            self.start_room.iter().map(|&a| (0..n).map(|k| ((a - k) as f64).ln()).sum::<f64>()).collect();
        let top = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = log_w.iter().map(|l| (l - top).exp()).collect();
        let mut pick = rng.random::<f64>() * w.iter().sum::<f64>();
        let mut k = 0;
        while k + 1 < w.len() && pick >= w[k] {
            pick -= w[k];
            k += 1;
        }
        let e = self.evader_starts[k];
        positions[n] = e;
        for i in 0..n {
            positions[i] = loop {
                let p = self.free_cells[rng.random_range(0..self.free_cells.len())];
                if p != e && !self.within_capture(p, e) && !positions[..i].contains(&p) {
                    break p;
                }
            };
        }
    }

    /// Starts a game: the configured explicit start if there is one, else a random start drawn
    /// from `rng`.
    pub fn reset<R: Rng + ?Sized>(&self, rng: &mut R) -> State {
        let mut state = State::default();
        self.reset_into(rng, &mut state);
        state
    }

    /// [`Game::reset`] into an existing state, reusing its allocation.
    pub fn reset_into<R: Rng + ?Sized>(&self, rng: &mut R, state: &mut State) {
        match &self.config.start {
            Some(start) => {
                state.positions.clear();
                state.positions.extend(start.positions());
            }
            None => self.random_start(rng, &mut state.positions),
        }
        state.t = 0;
        state.status = Status::Running;
    }

    /// Plays one round: every agent moves at once (Eq. 1), then capture is judged (Eqs. 4-6).
    /// `moves` holds one move per agent, pursuers first. Stepping a game that has ended leaves it
    /// unchanged.
    #[inline]
    pub fn step(&self, state: &mut State, moves: &[Move]) -> Status {
        assert_eq!(moves.len(), self.n_agents(), "one move per agent");
        if state.status.is_done() {
            return state.status;
        }
        if self.dims == 2 { self.step_d::<2>(state, moves) } else { self.step_3d(state, moves) }
    }

    /// [`Game::step_d`] in 3-D, kept out of line so the 2-D step inlined into a caller's loop
    /// carries none of it (measured: with both inlined, the 2-D environment step lost a tenth).
    #[inline(never)]
    fn step_3d(&self, state: &mut State, moves: &[Move]) -> Status {
        self.step_d::<3>(state, moves)
    }

    /// [`Game::step`] of a running game of `D = self.dims` dimensions.
    #[inline(always)]
    fn step_d<const D: usize>(&self, state: &mut State, moves: &[Move]) -> Status {
        // Move the evader first, then each pursuer, judging capture on the fly: the same result
        // as moving everyone and then calling `judge`, but without reading back positions just
        // written (a store-forwarding stall that cost a third of the step).
        let n = self.n_pursuers;
        let e = self.moved_d::<D>(state.positions[n], moves[n], self.speed(n));
        state.positions[n] = e;
        let (mut best_d, mut best_i) = (i32::MAX, 0);
        for (i, (p, &m)) in state.positions[..n].iter_mut().zip(moves).enumerate() {
            let q = self.moved_d::<D>(*p, m, self.speed(i));
            *p = q;
            // A 2-D game's cells all have z = 0.
            let dz = if D == 3 { (q.z - e.z).abs() } else { 0 };
            let d = (q.x - e.x).abs() + (q.y - e.y).abs() + dz;
            let nearer = d < best_d;
            best_d = if nearer { d } else { best_d };
            best_i = if nearer { i } else { best_i };
        }
        state.t += 1;
        state.status = self.status_of(best_d, best_i, state.t);
        state.status
    }

    /// The rewards of the round that led to `state`, one per agent (Eqs. 9-15 and 34):
    /// before the end, `-rho` for each pursuer and `+rho` for the evader; at the end the time
    /// term is 0 and the outcome term applies: `+-D_L` as the reward mode says.
    #[inline]
    pub fn rewards_into(&self, state: &State, out: &mut [f32]) {
        let (rho, d_l) = (self.config.rho, self.config.d_l);
        let n = self.n_pursuers;
        let (pursuers, evader) = out.split_at_mut(n);
        match state.status {
            Status::Running => {
                pursuers.fill(-rho);
                evader[0] = rho;
            }
            Status::Escaped => {
                pursuers.fill(-d_l);
                evader[0] = d_l;
            }
            Status::Captured { .. } => {
                let e = state.evader();
                match self.config.reward_mode {
                    RewardMode::Shared => pursuers.fill(d_l),
                    RewardMode::Individual => {
                        for (r, &p) in pursuers.iter_mut().zip(state.pursuers()) {
                            *r = if self.within_capture(p, e) { d_l } else { -d_l };
                        }
                    }
                }
                evader[0] = -d_l;
            }
        }
    }

    /// Agent `agent`'s observation `O_i = [X_i, X_j - X_i, X_k - X_i, ...]`, the others in agent
    /// order (pursuers by index, then the evader), coordinates scaled by
    /// `1 / (max(width, height, depth) - 1)`. `out` has length [`Game::obs_dim`]:
    /// `[x_i, y_i, dx_1, dy_1, dx_2, dy_2, ...]`, and in 3-D
    /// `[x_i, y_i, z_i, dx_1, dy_1, dz_1, ...]`.
    #[inline]
    pub fn observe(&self, positions: &[Pos], agent: usize, out: &mut [f32]) {
        if self.dims == 2 {
            self.observe_d::<2>(positions, agent, out)
        } else {
            self.observe_3d(positions, agent, out)
        }
    }

    /// [`Game::observe_d`] in 3-D, out of line (see [`Game::step_3d`]).
    #[inline(never)]
    fn observe_3d(&self, positions: &[Pos], agent: usize, out: &mut [f32]) {
        self.observe_d::<3>(positions, agent, out)
    }

    /// [`Game::observe`] in a game of `D = self.dims` dimensions: `D` coordinates per agent.
    #[inline(always)]
    fn observe_d<const D: usize>(&self, positions: &[Pos], agent: usize, out: &mut [f32]) {
        let s = self.obs_scale;
        let me = positions[agent];
        out[0] = me.x as f32 * s;
        out[1] = me.y as f32 * s;
        if D == 3 {
            out[2] = me.z as f32 * s;
        }
        // The others' offsets, `D` values each, written through fixed-size chunks so that each
        // is one vector operation.
        let others = positions.iter().enumerate().filter(|&(j, _)| j != agent).map(|(_, p)| p);
        for (o, p) in out[D..].chunks_exact_mut(D).zip(others) {
            let o: &mut [f32; D] = o.try_into().expect("chunks of D");
            let d = [p.x - me.x, p.y - me.y, p.z - me.z];
            for a in 0..D {
                o[a] = d[a] as f32 * s;
            }
        }
    }

    /// The positions that agent `agent`'s observation `obs` ([`Game::observe`]) encodes, the
    /// inverse of `observe`: its own cell, then each other agent's offset, in agent order.
    /// Values are rounded to the nearest cell, so an observation that went through `f32`
    /// arithmetic decodes to the cells it came from. `obs` has length [`Game::obs_dim`].
    pub fn positions_from_observation(&self, agent: usize, obs: &[f32], out: &mut Vec<Pos>) {
        let inv = 1.0 / self.obs_scale;
        let d = self.dims;
        let at = |k: usize| {
            let cell = |v: f32| (v * inv).round() as i32;
            Pos::new3(cell(obs[k]), cell(obs[k + 1]), if d == 3 { cell(obs[k + 2]) } else { 0 })
        };
        let me = at(0);
        out.clear();
        let mut k = d;
        for j in 0..self.n_agents() {
            if j == agent {
                out.push(me);
            } else {
                let o = at(k);
                out.push(Pos::new3(me.x + o.x, me.y + o.y, me.z + o.z));
                k += d;
            }
        }
    }

    /// [`Game::positions_from_observation`] of an observation from outside (a Python agent's
    /// batch), checked first: every value finite, a whole number of cells (within single
    /// precision's rounding), and no cell farther than [`MAX_OBSERVED_CELL`] from the origin.
    /// The error names the value's index and what is wrong with it.
    pub fn positions_from_observation_checked(
        &self,
        agent: usize,
        obs: &[f32],
        out: &mut Vec<Pos>,
    ) -> Result<(), String> {
        if obs.len() != self.obs_dim() {
            return Err(format!(
                "has {} values, an observation of this game has {}",
                obs.len(),
                self.obs_dim()
            ));
        }
        let inv = 1.0 / f64::from(self.obs_scale);
        for (i, &v) in obs.iter().enumerate() {
            if !v.is_finite() {
                return Err(format!("value {i} is {v}, not a finite number"));
            }
            let cells = f64::from(v) * inv;
            if cells.abs() > f64::from(MAX_OBSERVED_CELL) {
                return Err(format!(
                    "value {i} is {v}, {cells:.0} cells away: farther than any game's agents get"
                ));
            }
            // A cell times the scale in f32, divided back: within a few units of the last place.
            let tolerance = 1e-3 + cells.abs() * 4.0 * f64::from(f32::EPSILON);
            if (cells - cells.round()).abs() > tolerance {
                return Err(format!(
                    "value {i} is {v}, {cells:.3} cells: not a whole number of cells (observations are cells times {})",
                    self.obs_scale
                ));
            }
        }
        self.positions_from_observation(agent, obs, out);
        Ok(())
    }

    /// Every agent's observation, concatenated in agent order: the global state of the
    /// centralised critics, `[n_agents * obs_dim]`.
    #[inline]
    pub fn observe_all(&self, positions: &[Pos], out: &mut [f32]) {
        let d = self.obs_dim();
        for (agent, chunk) in out[..self.state_dim()].chunks_exact_mut(d).enumerate() {
            self.observe(positions, agent, chunk);
        }
    }
}
