//! [`GameRecord`]: one played game, kept whole (SPEC section 4), and its [`Outcome`].

use crate::game::{CaptureLocation, Game, State, Status};
use crate::geometry::{Move, Pos};

/// How a game ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Outcome {
    /// Rounds played, `t_f`.
    pub steps: u32,
    /// Whether the evader was captured.
    pub captured: bool,
    /// The capturing pursuer's index (the nearest within the radius, lowest index on ties).
    pub capturer: Option<usize>,
    /// Where the evader was captured (SPEC section 4); `None` when it escaped.
    pub capture_location: Option<CaptureLocation>,
}

impl Outcome {
    /// The outcome of a finished state.
    pub fn of(game: &Game, state: &State) -> Self {
        let capturer = match state.status {
            Status::Captured { capturer } => Some(capturer),
            _ => None,
        };
        Self {
            steps: state.t,
            captured: capturer.is_some(),
            capturer,
            capture_location: capturer.map(|_| game.capture_location(state.evader())),
        }
    }

    /// In words: `captured by pursuer_1 at step 9 (corner)` or `escaped after 50 steps`.
    pub fn describe(&self, game: &Game) -> String {
        match (self.capturer, self.capture_location) {
            (Some(c), Some(l)) => {
                format!("captured by {} at step {} ({})", game.agent_id(c), self.steps, l.name())
            }
            _ => format!("escaped after {} steps", self.steps),
        }
    }
}

/// One game: every agent's position at every step, the moves chosen, the outcome and the seed.
///
/// Positions are stored flat, `[(steps + 1) * n_agents]`: row `t` holds the positions at step
/// `t`, agents in order (pursuers, then the evader). Moves are `[steps * n_agents]`: row `t`
/// holds the moves chosen at step `t`, which lead to row `t + 1` of the positions.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct GameRecord {
    /// The seed this game was played with (see [`crate::seed`]).
    pub seed: u64,
    /// Agents per step.
    pub n_agents: usize,
    /// `[(steps + 1) * n_agents]` positions.
    pub positions: Vec<Pos>,
    /// `[steps * n_agents]` moves.
    pub moves: Vec<Move>,
    /// How it ended.
    pub outcome: Outcome,
}

/// How far beyond the grid an ASCII frame shows an open boundary's agents, in cells.
pub const ASCII_MARGIN: i32 = 20;

impl GameRecord {
    /// Rounds played.
    pub fn steps(&self) -> usize {
        self.outcome.steps as usize
    }

    /// Positions at step `t` (`0..=steps`), `[n_agents]`.
    pub fn positions_at(&self, t: usize) -> &[Pos] {
        &self.positions[t * self.n_agents..(t + 1) * self.n_agents]
    }

    /// Moves chosen at step `t` (`0..steps`), `[n_agents]`.
    pub fn moves_at(&self, t: usize) -> &[Move] {
        &self.moves[t * self.n_agents..(t + 1) * self.n_agents]
    }

    /// The path of agent `agent`, `[steps + 1]`.
    pub fn path(&self, agent: usize) -> impl Iterator<Item = Pos> + '_ {
        self.positions.chunks_exact(self.n_agents).map(move |row| row[agent])
    }

    /// The state at step `t`, as a [`State`] (status judged by the game's rules).
    pub fn state_at(&self, game: &Game, t: usize) -> State {
        let positions = self.positions_at(t).to_vec();
        let status = if t == 0 { Status::Running } else { game.judge(&positions, t as u32) };
        State { positions, t: t as u32, status }
    }

    /// Step `t` drawn as text: `.` free, `#` blocked, `0`-`9` pursuers (`P` beyond 9), `E` the
    /// evader, `X` a pursuer on the evader's cell. Row `height - 1` comes first, so up is up. A
    /// 3-D game is drawn layer by layer, the top layer first, each under a line `z = k`.
    /// Under the `semi` and `free` modes the frame grows to show agents outside the box, by at
    /// most [`ASCII_MARGIN`] cells; an agent farther out is listed under the frame.
    pub fn ascii_frame(&self, game: &Game, t: usize) -> String {
        let row = self.positions_at(t);
        // The grid, and beyond it (an open boundary) as far as the agents are, but at most
        // `ASCII_MARGIN` cells: an agent farther out is listed under the frame, so a frame
        // stays the grid's size whatever the distances.
        let (w, h, d) = (game.width(), game.height(), game.depth());
        let (mut x0, mut y0, mut z0, mut x1, mut y1, mut z1) = (0, 0, 0, w - 1, h - 1, d - 1);
        let three = game.dims() == 3;
        for p in row {
            x0 = x0.min(p.x.max(-ASCII_MARGIN));
            y0 = y0.min(p.y.max(-ASCII_MARGIN));
            x1 = x1.max(p.x.min(w - 1 + ASCII_MARGIN));
            y1 = y1.max(p.y.min(h - 1 + ASCII_MARGIN));
            if three {
                z0 = z0.min(p.z.max(-ASCII_MARGIN));
                z1 = z1.max(p.z.min(d - 1 + ASCII_MARGIN));
            }
        }
        let e = row[row.len() - 1];
        let mut out = String::new();
        for z in (z0..=z1).rev() {
            if three {
                out.push_str(&format!("z = {z}\n"));
            }
            for y in (y0..=y1).rev() {
                for x in x0..=x1 {
                    let p = Pos::new3(x, y, z);
                    let pursuer = row[..row.len() - 1].iter().position(|&q| q == p);
                    let c = match (pursuer, p == e) {
                        (Some(_), true) => 'X',
                        (Some(i), false) => char::from_digit(i as u32, 10).unwrap_or('P'),
                        (None, true) => 'E',
                        (None, false) if game.is_free(p) => '.',
                        (None, false) => '#',
                    };
                    out.push(c);
                }
                out.push('\n');
            }
        }
        for (i, p) in row.iter().enumerate() {
            if p.x < x0 || p.x > x1 || p.y < y0 || p.y > y1 || p.z < z0 || p.z > z1 {
                let who = if i + 1 == row.len() { "evader".to_owned() } else { format!("pursuer {i}") };
                out.push_str(&format!("({who} at {p}, outside this view)\n"));
            }
        }
        out
    }
}
