//! A learned best response: a single-agent learner trained against a frozen player of the
//! other side, for the games the exact solver cannot tabulate (open boundaries, large boards,
//! many pursuers). Its success is a **lower bound** on the frozen player's exploitability: the
//! exact best response does at least as well.
//!
//! The learner is DQN (Mnih et al. 2015) with double Q-learning (van Hasselt et al. 2016): a
//! Q-network over the side's joint moves (`n_moves ^ agents` outputs: 5 for an evader, 25 for
//! two pursuers, 125 for three), a target network copied every [`BrConfig::target_every`]
//! updates, a replay buffer, epsilon-greedy exploration annealed linearly, the Huber loss and
//! Adam. DQN rather than PPO: the frozen opponent makes the problem a stationary, deterministic
//! MDP with few discrete actions, where an off-policy learner reuses every transition; the
//! OpenSpiel maintainers' advice for approximate exploitability is the same ("run DQN against a
//! fixed policy", open_spiel#519). It is built on the project's own [`Mlp`] and [`Adam`].
//!
//! **The objective is the exact best response's.** The exact evader maximises the capture time
//! (escaping is best), the exact pursuers minimise it. Two measures of it ([`Objective`]), one
//! per side:
//! - *discounted* (the default): reward 0 on every round and `-1` (evader) or `+1`
//!   (pursuers) on the round of capture, discounted by [`BrConfig::gamma`] (one per side): the
//!   return is `-gamma^(T-1)` or `+gamma^(T-1)`, monotone in the capture time `T`, so the
//!   optimal policy is the exact best response whatever `gamma < 1`;
//! - *time*: the capture time itself in units of the round limit `H`,
//!   `+-1/(H+1)` a round, undiscounted and capped at `+-1`; the game and the frozen player are
//!   deterministic, so this is the shortest-path (longest-path) equation of the exact tables,
//!   and adjacent capture times differ by `1/(H+1)` at any distance. Measured on E1's evader it
//!   did worse (the learned pursuers' capture time 0.80 x V-, discounted 0.68), so it is an
//!   option.
//!
//! The round limit is a truncation, not an end (its target bootstraps): as for the exact tables,
//! the policy does not depend on the rounds left, and escaping until the limit is what the
//! longest capture time gives.
//!
//! **Determinism.** Every random draw (starts, exploration, sampling, initial weights) comes from
//! streams of [`BrConfig::seed`]; the games are stepped in a fixed order and the networks run on
//! one thread. The same seed, opponent and settings give the same bytes; a run saved to a
//! checkpoint and resumed gives the bytes of one never interrupted ([`BrLearner::save`]). Only
//! the budget in seconds ([`BrConfig::seconds`]) depends on the machine; the result records the
//! episodes trained, which reproduce it as an episode budget.

use crate::adam::{Adam, clip_grad_norm};
use crate::checkpoint::{CheckpointError, Reader, Writer};
use crate::mlp::{Mlp, Workspace};
use crate::state::{read_envs, rng_from, rng_json, write_envs};
use pursuit_env::seed::{GameRng, stream_rng_id};
use pursuit_env::{Game, Move, Policy, Pos, Side, State, Status};
use pursuit_solver::exploit::{Learned, Stopped};
use rand::{Rng, RngCore};
use rustc_hash::{FxHashMap, FxHashSet};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::collections::hash_map::Entry;
use std::path::Path;
use std::sync::Arc;

/// Random streams of a learned best response, by id (seeded with [`BrConfig::seed`]).
mod streams {
    pub const INIT: u64 = 1;
    pub const STARTS: u64 = 2;
    pub const EXPLORE: u64 = 3;
    pub const SAMPLE: u64 = 4;
}

/// The learner's settings, validated by [`BrConfig::validate`]. The defaults were measured on
/// the paper's 10 x 10 game against E1's learned pursuers and evader (the calibration of the
/// README).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrConfig {
    /// The budget: episodes (games) trained; training stops after the first round of
    /// [`BrConfig::n_envs`] games that reaches it.
    pub episodes: u64,
    /// A cap in seconds of training, if any. Reached first, it ends training early, and the
    /// result then depends on the machine's speed (the episodes trained are recorded).
    pub seconds: Option<f64>,
    /// The master seed of every random stream.
    pub seed: u64,
    /// Hidden layer widths of the Q-network.
    pub hidden: Vec<usize>,
    /// Adam's learning rate.
    pub lr: f32,
    /// The evader's discount (0 < gamma < 1: any such value has the exact best response as
    /// its optimum). Near 1, as the evader's aim lies far off: surviving to the round limit.
    pub gamma_evader: f32,
    /// The pursuers' discount: lower, as their aim is near (measured on E1's evader: capture
    /// time over `V-` 1.10 with 0.98, 0.81 with 0.95, 0.68 with 0.9, the exact 0.57).
    pub gamma_pursuers: f32,
    /// Transitions per update.
    pub batch: usize,
    /// Replay buffer capacity, in transitions.
    pub buffer: usize,
    /// Games played side by side; one round steps each of them once.
    pub n_envs: usize,
    /// Updates after each round (once the buffer holds [`BrConfig::learning_starts`]).
    pub updates_per_round: usize,
    /// Transitions stored before the first update.
    pub learning_starts: usize,
    /// Updates between copies of the Q-network into the target network.
    pub target_every: u64,
    /// Exploration rate at the start.
    pub epsilon_start: f32,
    /// Exploration rate at the end of the annealing.
    pub epsilon_end: f32,
    /// Share of the episode budget over which the exploration rate falls linearly.
    pub explore_fraction: f32,
    /// Gradient-norm clip.
    pub grad_clip: f32,
    /// Episodes between checkpoints, when training keeps a folder.
    pub checkpoint_every: u64,
    /// What the evader's values measure ([`Objective`]).
    pub objective_evader: Objective,
    /// What the pursuers' values measure.
    pub objective_pursuers: Objective,
    /// Steps of the returns the updates learn from (1: one-step Q-learning).
    pub n_step: usize,
    /// Rounds of lookahead the trained evader plays with (0: the Q-network's argmax;
    /// [`LearnedBestResponse`]). Measured on E3's learned pursuers at the paper's scale (the
    /// exact best-response evader is caught from 1.8% of the starts), with 1,000 states kept:
    /// caught 8.6% with 3 rounds, 3.6% with 6, 2.0% with 10, 1.8% with 16 (in 2.8 times 10's
    /// time); on E7's three learned pursuers (the exact 15.8%), 20.2% with 10 rounds, 17.1%
    /// with 13, 16.2% with 16, 15.9% with 20 (1000 games: 17, 28, 39 and 57 s with a training
    /// run beside it).
    pub lookahead: u32,
    /// Rounds of lookahead the trained pursuers play with (0: the argmax). Measured on E1's
    /// learned evader, capture time over `V-` (the exact 0.572): 0.605 with the network's 3
    /// best moves from each state for 6 rounds (the tree before the beam), 0.586 with a beam
    /// of 200 states for 6 rounds, 0.582 with 80 for 10, 0.576 with 200 for 10.
    pub lookahead_pursuers: u32,
    /// The states the evader's lookahead keeps each round (its beam): the best-valued distinct
    /// states of a round go on, the others are valued by the Q-network; at most
    /// [`MAX_VALUED`] states are valued a round (the beam times the side's joint moves: an
    /// evader's 200 states are 1,000). A beam of every state is the whole tree. Measured on
    /// E3's learned pursuers, the evader's 10 rounds with 1,000 states kept find no more
    /// escapes than with 200.
    pub beam: usize,
    /// Potential-based shaping of the pursuers' rewards (Ng, Harada and Russell 1999): each
    /// round adds `gamma * phi(s') - phi(s)`, `phi(s) = -shaping_pursuers * d / (w + h + depth)`
    /// with `d` the mean of the nearest pursuer's L1 distance to the evader and all the
    /// pursuers' mean distance (`phi` = 0 at a capture). It leaves the optimal policy as it is
    /// and rewards closing in long before a capture, which against an evader that escapes most
    /// games is the only reward the learner would see. The network then learns values less
    /// `phi`; the player adds `phi` back. 0: off; 1 by default. Measured, the learned pursuers'
    /// capture time over `V-` against the exact one's (the same learner's seed and episodes):
    /// R1's robust evader (exact 0.930) escapes the unshaped learner from 83.2% of the starts,
    /// is caught from all in 0.973 with the nearest distance alone, 0.981 with the mean alone,
    /// 0.968 with both; E7's three pursuers (exact 0.569) 0.588 unshaped, 0.600, 0.586 and
    /// 0.593; E5 15 x 15 (exact 0.556) 0.586, 0.583, - and 0.573; E1 (exact 0.572) 0.576,
    /// 0.575, - and 0.575. Missing from a table (a kept learner's file of an earlier version,
    /// the league's `learned_br`): 0, as those were trained.
    #[serde(default)]
    pub shaping_pursuers: f32,
    /// The states the pursuers' lookahead keeps each round, as [`BrConfig::beam`] (two
    /// pursuers' 200 states are 5,000 valued a round, three pursuers' 25,000). A larger board
    /// needs more: on E5 20 x 20's learned evader (the exact best-response pursuers' capture
    /// time over `V-` 0.514), the learned pursuers took 12.6% longer with 200 states and 10
    /// rounds, 12.5% with 200 and 16, 8.6% with 1,000 and 10, 5.3% with 1,000 and 14, 3.9%
    /// with 2,000 and 14 (`pursuit reproduce` scales both with the board, in the CLI's
    /// `learned_exploit_search`). Missing from a table (a file of an earlier version, where
    /// [`BrConfig::beam`] served both sides): 200.
    #[serde(default = "default_beam")]
    pub beam_pursuers: usize,
}

/// [`BrConfig::beam`]'s and [`BrConfig::beam_pursuers`]' default.
fn default_beam() -> usize {
    200
}

impl Default for BrConfig {
    fn default() -> Self {
        Self {
            episodes: 30_000,
            seconds: None,
            seed: 1,
            hidden: vec![128, 128],
            lr: 1e-3,
            gamma_evader: 0.98,
            gamma_pursuers: 0.9,
            batch: 128,
            buffer: 200_000,
            n_envs: 16,
            updates_per_round: 4,
            learning_starts: 2000,
            target_every: 500,
            epsilon_start: 1.0,
            epsilon_end: 0.02,
            explore_fraction: 0.5,
            grad_clip: 10.0,
            checkpoint_every: 1000,
            lookahead: 16,
            lookahead_pursuers: 10,
            beam: default_beam(),
            n_step: 1,
            objective_evader: Objective::Discounted,
            objective_pursuers: Objective::Discounted,
            shaping_pursuers: 1.0,
            beam_pursuers: default_beam(),
        }
    }
}

/// The largest replay buffer, in transitions (each holds two observations: at most about 1 GB
/// with the widest observation, 3-D with three pursuers).
pub const MAX_BUFFER: usize = 10_000_000;

/// The most rounds of lookahead.
pub const MAX_LOOKAHEAD: u32 = 20;

/// The settings of how a trained player plays, not of how it learns (and of earlier versions).
const PLAY_SETTINGS: [&str; 5] =
    ["lookahead", "lookahead_pursuers", "beam", "beam_pursuers", "lookahead_width"];

/// The most states of a lookahead valued in one forward pass.
const CHUNK: usize = 1024;

/// The widest beam of a lookahead (states kept a round).
pub const MAX_BEAM: usize = 100_000;

/// The most states a lookahead values a round: the beam is cut to fit.
pub const MAX_VALUED: usize = 100_000;

/// The most joint moves a Q-network may have outputs for.
pub const MAX_JOINT_MOVES: usize = 4096;

impl BrConfig {
    /// The discount of the side that answers.
    pub fn gamma(&self, side: Side) -> f32 {
        match side {
            Side::Evader => self.gamma_evader,
            Side::Pursuers => self.gamma_pursuers,
        }
    }

    /// The layers of the Q-network of `side` in `game`: the observation, the hidden widths,
    /// one output per joint move of the side (an error past [`MAX_JOINT_MOVES`]).
    pub fn q_sizes(&self, game: &Game, side: Side) -> Result<Vec<usize>, BrError> {
        let agents = side.agents(game).len();
        let joint =
            (game.n_moves() as u64).checked_pow(agents as u32).filter(|&j| j <= MAX_JOINT_MOVES as u64);
        let Some(joint) = joint else {
            return Err(BrError::Config(format!(
                "a learned best response of {agents} {side} has {}^{agents} joint moves, more than the {MAX_JOINT_MOVES} a Q-network here outputs",
                game.n_moves()
            )));
        };
        let mut sizes = vec![game.obs_dim()];
        sizes.extend(&self.hidden);
        sizes.push(joint as usize);
        Ok(sizes)
    }

    /// The bytes a learner of `side` in `game` holds, from above: its buffer (two observations
    /// and four numbers a transition) and its two networks with Adam's moments and gradients.
    pub fn memory_bytes(&self, game: &Game, side: Side) -> u64 {
        let od = game.obs_dim() as u64;
        let buffer = (self.buffer as u64).saturating_mul(8 * od + 16);
        let params = self
            .q_sizes(game, side)
            .map_or(0, |s| s.windows(2).map(|w| (w[0] as u64 + 1) * w[1] as u64).sum::<u64>());
        buffer.saturating_add(params.saturating_mul(5 * 4))
    }

    /// Checks every setting; the error names the field (as `learned_br.FIELD`) and its rule.
    pub fn validate(&self) -> Result<(), String> {
        let positive_f = |name: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("learned_br.{name} {v}: give a positive number"))
            }
        };
        let positive_u = |name: &str, v: u64| {
            if v > 0 { Ok(()) } else { Err(format!("learned_br.{name} 0: give a positive count")) }
        };
        positive_u("episodes", self.episodes)?;
        if let Some(s) = self.seconds
            && !(s.is_finite() && s > 0.0)
        {
            return Err(format!("learned_br.seconds {s}: give a positive number of seconds"));
        }
        if self.hidden.is_empty() || self.hidden.iter().any(|&h| h == 0 || h > 4096) {
            return Err(format!("learned_br.hidden {:?}: give one or more widths of 1 to 4096", self.hidden));
        }
        positive_f("lr", self.lr)?;
        for (name, gamma) in [("gamma_evader", self.gamma_evader), ("gamma_pursuers", self.gamma_pursuers)] {
            if !(gamma > 0.0 && gamma < 1.0) {
                return Err(format!("learned_br.{name} {gamma}: give a discount strictly between 0 and 1"));
            }
        }
        positive_u("batch", self.batch as u64)?;
        positive_u("n_envs", self.n_envs as u64)?;
        positive_u("updates_per_round", self.updates_per_round as u64)?;
        positive_u("target_every", self.target_every)?;
        positive_u("checkpoint_every", self.checkpoint_every)?;
        if self.buffer < self.batch || self.buffer > MAX_BUFFER {
            return Err(format!(
                "learned_br.buffer {}: give {} (the batch) to {MAX_BUFFER} transitions",
                self.buffer, self.batch
            ));
        }
        if self.learning_starts < self.batch || self.learning_starts > self.buffer {
            return Err(format!(
                "learned_br.learning_starts {}: give the batch ({}) to the buffer ({})",
                self.learning_starts, self.batch, self.buffer
            ));
        }
        for (name, v) in [("epsilon_start", self.epsilon_start), ("epsilon_end", self.epsilon_end)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("learned_br.{name} {v}: give a rate from 0 to 1"));
            }
        }
        if !(self.explore_fraction > 0.0 && self.explore_fraction <= 1.0) {
            return Err(format!(
                "learned_br.explore_fraction {}: give a share above 0 and at most 1",
                self.explore_fraction
            ));
        }
        positive_f("grad_clip", self.grad_clip)?;
        if !(self.shaping_pursuers.is_finite() && self.shaping_pursuers >= 0.0) {
            return Err(format!(
                "learned_br.shaping_pursuers {}: give a weight of 0 (off) or more",
                self.shaping_pursuers
            ));
        }
        if self.n_step == 0 || self.n_step > 100 {
            return Err(format!("learned_br.n_step {}: give 1 to 100 steps", self.n_step));
        }
        if !self.buffer.is_multiple_of(self.n_envs) {
            return Err(format!(
                "learned_br.buffer {}: give a multiple of learned_br.n_envs ({}), so that a game's steps lie n_envs rows apart",
                self.buffer, self.n_envs
            ));
        }
        for (field, beam) in [("beam", self.beam), ("beam_pursuers", self.beam_pursuers)] {
            if beam == 0 || beam > MAX_BEAM {
                return Err(format!("learned_br.{field} {beam}: give 1 to {MAX_BEAM} states kept a round"));
            }
        }
        if self.lookahead > MAX_LOOKAHEAD {
            return Err(format!("learned_br.lookahead {}: give 0 to {MAX_LOOKAHEAD} rounds", self.lookahead));
        }
        if self.lookahead_pursuers > MAX_LOOKAHEAD {
            return Err(format!(
                "learned_br.lookahead_pursuers {}: give 0 to {MAX_LOOKAHEAD} rounds",
                self.lookahead_pursuers
            ));
        }
        Ok(())
    }
}

/// Why a learned best response could not be trained.
#[derive(Debug, thiserror::Error)]
pub enum BrError {
    /// A setting breaks its rule.
    #[error("{0}")]
    Config(String),
    /// The opponent cannot be answered by a learned best response.
    #[error("{0}")]
    Opponent(String),
    /// Stopped by the caller after this many episodes.
    #[error("stopped after {0} episodes")]
    Interrupted(u64),
    /// A checkpoint could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

/// A fingerprint of a deterministic player's behaviour: a hash of its moves on 512 states
/// drawn from a fixed stream. Two players that differ on any of them have other fingerprints;
/// a checkpoint is resumed only against the player it was trained against.
pub fn behaviour_fingerprint(game: &Game, player: &dyn Policy) -> String {
    let mut rng = stream_rng_id(0x5eed_f00d, 9);
    let mut positions = Vec::new();
    let mut all = Vec::new();
    for _ in 0..512 {
        game.random_start(&mut rng, &mut positions);
        all.extend_from_slice(&positions);
    }
    let width = player.side().agents(game).len();
    let mut moves = vec![Move::Stay; 512 * width];
    player.fresh().act_many(game, &all, &mut rng, &mut moves);
    // FNV-1a over the move indices.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for m in &moves {
        h ^= m.index() as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The policy of a trained Q-network, playing by a lookahead of [`BrConfig::lookahead`] rounds
/// (the pursuers: [`BrConfig::lookahead_pursuers`]) over its own joint moves: the game's rules
/// are known and the frozen player is deterministic, so each of its own moves leads to one next
/// state (the opponent's moves in a state are asked of it); a capture ends a line (`-1` for the
/// evader, `+1` for the pursuers), the round limit too (0: the evader escaped), and the lines
/// that go on are valued by the Q-network's best move, discounted. A lookahead of 0 plays the
/// Q-network's argmax. The lookahead mends the network's errors near capture, where a wrong
/// move is lost at once; the player is still a policy, so its success stays a lower bound.
///
/// The lookahead is a beam search ([`BrConfig::beam`], [`BrConfig::beam_pursuers`]): each
/// round, every joint move from each state kept is played, the states reached are valued by
/// the network in batched forward passes, and the best-valued distinct ones are kept for the
/// next round; a state not kept is a leaf of its line. Every state reached at one depth is a
/// round from the start, so their values compare. A move is worth the best of the lines it
/// begins (a single player's tree: its value is the best of its leaves). With a beam of every state it is the whole tree; a
/// narrow beam goes deeper for the same states valued, and the pursuers' aim lies rounds
/// ahead, where the network's values are flattest (measured on E1's learned evader, capture
/// time over `V-`: 0.65 with 2 whole rounds, 0.60 with 6 rounds of the network's 3 best moves
/// from each state, 0.576 with the beam's 10 rounds; the exact 0.572).
///
/// A state's value from the network is cut to the values a line that goes on can have
/// ([`Values::going_on`]: no better than a capture on the next round, for the pursuers, and no
/// worse than it, for the evader). Then a capture is worth more to the pursuers than every
/// longer line, and their search stops at the first round where a line captures: every state
/// reached then is a leaf, and the move it chooses is the whole search's (a later round only
/// adds lines worth less than the capture). The evader's search runs its rounds.
///
/// Where the pursuers are farther from the evader than the search's rounds can close (each
/// round closes a pursuer's distance by at most its speed and the evader's:
/// [`Game::fewest_rounds_to_capture`]), no line can capture and the player plays the network's
/// argmax, as with no lookahead: on an open board, where an escape runs its 50 rounds far
/// from the pursuers, the pursuers' search would value 50,000 states a move for nothing but
/// the network's values ten rounds on.
///
/// The pursuers' player also remembers the positions it has played from in this game, and
/// never goes back to one while another move leads elsewhere. Both players are deterministic,
/// so returning to a position repeats the rounds since then forever: the game runs to the round
/// limit, which a shortest capture never does. The Q-network's values are flattest in long
/// chases, where its argmax can cycle (measured on E3's and E5 8 x 8's learned evaders at the
/// paper's scale: 9 and 3 of 1000 starts ran to the limit, where the exact best response
/// captured in 5-11 rounds). The evader's player keeps no memory: a cycle is its aim.
pub struct LearnedBestResponse {
    name: String,
    side: Side,
    q: Arc<Mlp>,
    opponent: Box<dyn Policy>,
    lookahead: u32,
    /// The states kept a round.
    lines: usize,
    values: Values,
    ws: Workspace,
    obs: Vec<f32>,
    /// The pursuers' player: the positions it has played from in this game.
    visited: FxHashSet<Vec<Pos>>,
}

impl Clone for LearnedBestResponse {
    fn clone(&self) -> Self {
        Self {
            name: self.name.clone(),
            side: self.side,
            q: Arc::clone(&self.q),
            opponent: self.opponent.fresh(),
            lookahead: self.lookahead,
            lines: self.lines,
            values: self.values,
            ws: Workspace::default(),
            obs: Vec::new(),
            // A copy plays a new game ([`Policy::fresh`]).
            visited: FxHashSet::default(),
        }
    }
}

/// The agent whose observation the Q-network of `side` reads: the evader, or the first
/// pursuer (both observations hold every position).
fn observer(game: &Game, side: Side) -> usize {
    side.agents(game).start
}

/// Writes the moves of joint move `a` of `side` into `moves` (agent `k` of the side takes digit
/// `k` of `a` in base `n_moves`).
fn decode(game: &Game, mut a: usize, moves: &mut [Move]) {
    let n = game.n_moves();
    for m in moves.iter_mut() {
        *m = game.move_at(a % n).expect("a digit below n_moves");
        a /= n;
    }
}

/// The moves of every agent: the side's joint move `a` and the opponent's moves `theirs`.
fn joint_moves(game: &Game, side: Side, a: usize, theirs: &[Move], moves: &mut [Move]) {
    let np = game.n_pursuers();
    match side {
        Side::Evader => {
            moves[..np].copy_from_slice(theirs);
            moves[np] = game.move_at(a).expect("an evader's move");
        }
        Side::Pursuers => {
            decode(game, a, &mut moves[..np]);
            moves[np] = theirs[0];
        }
    }
}

/// What the learner's values measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// The discounted capture reward: 0 each round, `-1` (evader) or `+1` (pursuers) at
    /// capture, discounted by the side's `gamma`; a value is `-+gamma^(T-1)`.
    Discounted,
    /// The capture time itself, in units of one more than the round limit `H`: `+1/(H+1)`
    /// (evader) or `-1/(H+1)` (pursuers) each round, undiscounted and capped at `+-1` (escape).
    /// A value is `+-min(T, H+1) / (H+1)`: adjacent capture times differ by `1/(H+1)` at any
    /// distance, where discounted values differ by `gamma^T (1 - gamma)`.
    Time,
}

/// The values of one side's learner: rewards, the values of lines that end, and the backup.
#[derive(Clone, Copy, Debug)]
struct Values {
    side: Side,
    objective: Objective,
    gamma: f32,
    unit: f32,
    /// The potential's weight over the board's scale (0: no shaping).
    shaping: f32,
}

impl Values {
    fn of(game: &Game, side: Side, config: &BrConfig) -> Self {
        let objective = match side {
            Side::Evader => config.objective_evader,
            Side::Pursuers => config.objective_pursuers,
        };
        let gamma = match objective {
            Objective::Discounted => config.gamma(side),
            Objective::Time => 1.0,
        };
        let shaping = match side {
            Side::Evader => 0.0,
            Side::Pursuers => config.shaping_pursuers / (game.width() + game.height() + game.depth()) as f32,
        };
        // A capture on the last round (H) stays below escaping (1).
        Self { side, objective, gamma, unit: 1.0 / (game.config().max_steps + 1) as f32, shaping }
    }

    /// The shaping potential of `positions` (`BrConfig::shaping_pursuers`): minus the weighted
    /// mean of the nearest pursuer's distance to the evader and the pursuers' mean distance; 0
    /// without shaping.
    fn potential(self, game: &Game, positions: &[Pos]) -> f32 {
        if self.shaping == 0.0 {
            return 0.0;
        }
        let (e, n) = (positions[game.n_pursuers()], game.n_pursuers());
        let (nearest, sum) =
            positions[..n].iter().map(|p| p.l1(e)).fold((i32::MAX, 0), |(m, s), d| (m.min(d), s + d));
        -self.shaping * 0.5 * (nearest as f32 + sum as f32 / n as f32)
    }

    /// The shaped reward of a round from `before` that ended in `status` at `after`.
    fn shaped(self, game: &Game, before: &[Pos], status: Status, after: &[Pos]) -> f32 {
        let next = if matches!(status, Status::Captured { .. }) { 0.0 } else { self.potential(game, after) };
        self.reward(status) + self.gamma * next - self.potential(game, before)
    }

    /// The sign of the side's values: `+1` for the evader (longer is better), `-1` for the
    /// pursuers.
    fn sign(self) -> f32 {
        match self.side {
            Side::Evader => 1.0,
            Side::Pursuers => -1.0,
        }
    }

    /// The learner's reward for a round that ended in `status`.
    fn reward(self, status: Status) -> f32 {
        match (self.objective, status) {
            (Objective::Discounted, Status::Captured { .. }) => -self.sign(),
            (Objective::Discounted, _) => 0.0,
            (Objective::Time, _) => self.sign() * self.unit,
        }
    }

    /// The value of a move whose round ends the game in `status`.
    fn ended(self, status: Status) -> f32 {
        match (self.objective, status) {
            (_, Status::Captured { .. }) => self.reward(status),
            // Escaped: the evader's best, the pursuers' worst.
            (Objective::Discounted, _) => 0.0,
            (Objective::Time, _) => self.sign(),
        }
    }

    /// The values a state whose game goes on can have, lowest first: the next round's capture
    /// at one end (`-1` for the evader, `+1` for the pursuers; the time objective's one round,
    /// `-+1/(H+1)`), never captured at the other (`0`; the time objective's `+-1`). A
    /// network's value outside them is cut to them.
    fn going_on(self) -> (f32, f32) {
        let (capture, never) = match self.objective {
            Objective::Discounted => (-self.sign(), 0.0),
            Objective::Time => (self.sign() * self.unit, self.sign()),
        };
        (capture.min(never), capture.max(never))
    }

    /// The value of a round's `reward` followed by a line worth `next`, `discount` being the
    /// discount over the rounds between them.
    fn backup(self, reward: f32, discount: f32, next: f32) -> f32 {
        let v = reward + discount * next;
        match self.objective {
            Objective::Discounted => v,
            Objective::Time => v.clamp(-1.0, 1.0),
        }
    }
}

impl LearnedBestResponse {
    /// The player of `side` in `game` that answers `opponent` with `q`, valuing and looking
    /// ahead as `config` says.
    pub fn new(
        name: String,
        side: Side,
        q: Arc<Mlp>,
        opponent: &dyn Policy,
        game: &Game,
        config: &BrConfig,
    ) -> Self {
        let (lookahead, beam) = match side {
            Side::Evader => (config.lookahead, config.beam),
            Side::Pursuers => (config.lookahead_pursuers, config.beam_pursuers),
        };
        Self {
            name,
            side,
            q: Arc::clone(&q),
            opponent: opponent.fresh(),
            lookahead,
            lines: beam.min(MAX_VALUED / q.outputs()).max(1),
            values: Values::of(game, side, config),
            ws: Workspace::default(),
            obs: Vec::new(),
            visited: FxHashSet::default(),
        }
    }

    /// The Q-network.
    pub fn network(&self) -> &Mlp {
        &self.q
    }

    /// The pursuers' move: the best-valued joint move (the first of equals, as `argmax`) whose
    /// round captures or leads to positions not played from yet in this game; the best move
    /// if every one leads back.
    fn best_unvisited(&mut self, game: &Game, state: &State, values: &[f32]) -> usize {
        self.visited.insert(state.positions.clone());
        let mut theirs = [Move::Stay];
        self.opponent.act(game, state, &mut stream_rng_id(0, 0), &mut theirs);
        let mut moves = vec![Move::Stay; game.n_agents()];
        let mut next = state.clone();
        let mut goes_on = |a: usize, next: &mut State| {
            joint_moves(game, Side::Pursuers, a, &theirs, &mut moves);
            next.clone_from(state);
            let status = game.step(next, &moves);
            matches!(status, Status::Captured { .. }) || !self.visited.contains(&next.positions)
        };
        // The argmax itself wherever it captures or leads on: the move without the memory.
        let best = crate::gumbel::argmax(values);
        if goes_on(best, &mut next) {
            return best;
        }
        // Descending by value, the lower index first among equals (a stable sort).
        let mut order: Vec<usize> = (0..values.len()).collect();
        order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
        order.into_iter().find(|&a| goes_on(a, &mut next)).unwrap_or(best)
    }

    /// The value of each joint move from `state`, by the beam search of `self.lookahead >= 1`
    /// rounds.
    fn move_values(&mut self, game: &Game, state: &State) -> Vec<f32> {
        let (na, od, n) = (self.q.outputs(), game.obs_dim(), game.n_agents());
        let width = n - self.side.agents(game).len();
        let me = observer(game, self.side);
        let mut best = vec![f32::NEG_INFINITY; na];
        // The states kept, with the line's value so far: `acc + disc * v` if the state is worth
        // `v`; the moves that began them (a state reached by several, once).
        let mut kept = vec![Line { state: state.clone(), roots: Vec::new(), acc: 0.0, disc: 1.0 }];
        let (mut theirs, mut moves, mut positions) = (Vec::new(), vec![Move::Stay; n], Vec::new());
        let (low, high) = self.values.going_on();
        for round in 0..self.lookahead {
            // The opponent's moves in every state kept, in one batch.
            positions.clear();
            positions.extend(kept.iter().flat_map(|l| l.state.positions.iter().copied()));
            theirs.clear();
            theirs.resize(kept.len() * width, Move::Stay);
            self.opponent.act_many(game, &positions, &mut stream_rng_id(0, 0), &mut theirs);
            // Every joint move from every state kept: a line that ends is valued, the others
            // go on.
            let mut reached = Vec::with_capacity(kept.len() * na);
            let mut captured = false;
            for (line, theirs) in kept.iter().zip(theirs.chunks_exact(width)) {
                for a in 0..na {
                    joint_moves(game, self.side, a, theirs, &mut moves);
                    let mut next = line.state.clone();
                    let status = game.step(&mut next, &moves);
                    let roots = if round == 0 { vec![a] } else { line.roots.clone() };
                    if status.is_done() {
                        captured |= matches!(status, Status::Captured { .. });
                        let v =
                            self.values.backup(0.0, 1.0, line.acc + line.disc * self.values.ended(status));
                        roots.iter().for_each(|&r| best[r] = best[r].max(v));
                    } else {
                        let acc = line.acc + line.disc * self.values.reward(status);
                        reached.push(Line { state: next, roots, acc, disc: line.disc * self.values.gamma });
                    }
                }
            }
            // A state reached twice at this depth is valued once, for every move that reached it:
            // the same lines follow, and every line at one depth has the same reward so far and
            // discount, so each copy would be worth as much.
            let reached = distinct(reached);
            // Forward passes of at most CHUNK states value them all (memory bounded whatever the
            // joint moves).
            let mut value = Vec::with_capacity(reached.len());
            for lines in reached.chunks(CHUNK) {
                self.obs.resize(lines.len() * od, 0.0);
                for (line, row) in lines.iter().zip(self.obs.chunks_exact_mut(od)) {
                    game.observe(&line.state.positions, me, row);
                }
                let q = self.q.forward(&self.obs[..lines.len() * od], lines.len(), &mut self.ws); // [lines, joint moves]
                let values = self.values;
                value.extend(lines.iter().zip(q.chunks_exact(na)).map(|(l, row)| {
                    // The network learns the value less the shaping potential.
                    let v = row.iter().copied().fold(f32::NEG_INFINITY, f32::max)
                        + values.potential(game, &l.state.positions);
                    values.backup(l.acc, l.disc, v.clamp(low, high))
                }));
            }
            // The best states go on (all are leaves in the last round, and in the pursuers' first
            // round that captures); descending by value, the first reached among equals (a
            // stable sort).
            let last = round + 1 == self.lookahead || (captured && self.side == Side::Pursuers);
            let room = if last { 0 } else { self.lines };
            let mut ranked: Vec<(f32, Line)> = value.into_iter().zip(reached).collect();
            ranked.sort_by(|(a, _), (b, _)| b.total_cmp(a));
            for (v, leaf) in ranked.split_off(room.min(ranked.len())) {
                leaf.roots.iter().for_each(|&r| best[r] = best[r].max(v));
            }
            kept = ranked.into_iter().map(|(_, line)| line).collect();
            if kept.is_empty() {
                break;
            }
        }
        best
    }
}

/// The distinct states of `lines`, in the order first reached, each with the root moves of
/// every line that reached it (the first line's first, then the others' in order).
fn distinct(lines: Vec<Line>) -> Vec<Line> {
    let mut at: FxHashMap<&[Pos], usize> = FxHashMap::default();
    // For each distinct state: the line that reached it first, and the roots the others add.
    let (mut first, mut more): (Vec<usize>, Vec<Vec<usize>>) = (Vec::new(), Vec::new());
    for (i, line) in lines.iter().enumerate() {
        match at.entry(&line.state.positions) {
            Entry::Occupied(k) => {
                let k = *k.get();
                for &r in &line.roots {
                    if !lines[first[k]].roots.contains(&r) && !more[k].contains(&r) {
                        more[k].push(r);
                    }
                }
            }
            Entry::Vacant(slot) => {
                slot.insert(first.len());
                first.push(i);
                more.push(Vec::new());
            }
        }
    }
    drop(at);
    let mut lines: Vec<Option<Line>> = lines.into_iter().map(Some).collect();
    first
        .into_iter()
        .zip(more)
        .map(|(i, more)| {
            let mut line = lines[i].take().expect("a line is first of one state");
            line.roots.extend(more);
            line
        })
        .collect()
}

/// A line of the lookahead: the state it reached, the root moves that began it, and its value
/// so far (`acc + disc * v` for a state worth `v`).
#[derive(Clone)]
struct Line {
    state: State,
    roots: Vec<usize>,
    acc: f32,
    disc: f32,
}

impl Policy for LearnedBestResponse {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn side(&self) -> Side {
        self.side
    }

    fn act(&mut self, game: &Game, state: &State, _rng: &mut dyn RngCore, moves: &mut [Move]) {
        // Where no line of the search can capture, its lines are all valued by the network:
        // the network's own values decide instead.
        let out_of_reach = game.fewest_rounds_to_capture(&state.positions) > u64::from(self.lookahead);
        let values = if self.lookahead == 0 || out_of_reach {
            self.obs.resize(game.obs_dim(), 0.0);
            game.observe(&state.positions, observer(game, self.side), &mut self.obs);
            self.q.forward(&self.obs, 1, &mut self.ws).to_vec() // [1, joint moves]
        } else {
            self.move_values(game, state)
        };
        let best = match self.side {
            Side::Evader => crate::gumbel::argmax(&values),
            Side::Pursuers => self.best_unvisited(game, state, &values),
        };
        decode(game, best, moves);
    }

    fn fresh(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }

    /// The evader's player is a function of the state; the pursuers' remembers the positions
    /// of its game.
    fn is_deterministic(&self) -> bool {
        self.side == Side::Evader
    }
}

/// The replay buffer: a ring of `(o, a, r, o', done)` over the side's observations.
struct Buffer {
    obs: Vec<f32>,     // [capacity, obs_dim]
    next: Vec<f32>,    // [capacity, obs_dim]
    actions: Vec<i32>, // [capacity]
    rewards: Vec<f32>, // [capacity]
    done: Vec<f32>,    // [capacity]: 1 at capture (no bootstrap)
    ended: Vec<f32>,   // [capacity]: 1 where the game ended (capture or the round limit)
    len: usize,
    cursor: usize,
}

/// The learner's whole state: what [`BrLearner::save`] writes and [`BrLearner::load`] reads.
pub struct BrLearner {
    game: Game,
    side: Side,
    config: BrConfig,
    q: Mlp,
    target: Mlp,
    adam: Adam,
    buffer: Buffer,
    envs: Vec<State>,
    starts: GameRng,
    explore: GameRng,
    sample: GameRng,
    episodes: u64,
    env_steps: u64,
    updates: u64,
    seconds: f64,
    // Scratch, not saved.
    ws: Workspace,
    ws_next: Workspace,
    ws_target: Workspace,
    grads: Vec<f32>,
}

impl BrLearner {
    /// A new learner of `side` (the side that answers) in `game`.
    pub fn new(game: Game, side: Side, config: BrConfig) -> Result<Self, BrError> {
        config.validate().map_err(BrError::Config)?;
        let od = game.obs_dim();
        let q = Mlp::new(&config.q_sizes(&game, side)?, &mut stream_rng_id(config.seed, streams::INIT));
        let cap = config.buffer;
        let buffer = Buffer {
            obs: vec![0.0; cap * od],
            next: vec![0.0; cap * od],
            actions: vec![0; cap],
            rewards: vec![0.0; cap],
            done: vec![0.0; cap],
            ended: vec![0.0; cap],
            len: 0,
            cursor: 0,
        };
        let mut starts = stream_rng_id(config.seed, streams::STARTS);
        let envs = (0..config.n_envs).map(|_| game.reset(&mut starts)).collect();
        Ok(Self {
            adam: Adam::new(q.n_params(), config.lr),
            grads: vec![0.0; q.n_params()],
            target: q.clone(),
            q,
            buffer,
            envs,
            starts,
            explore: stream_rng_id(config.seed, streams::EXPLORE),
            sample: stream_rng_id(config.seed, streams::SAMPLE),
            episodes: 0,
            env_steps: 0,
            updates: 0,
            seconds: 0.0,
            ws: Workspace::default(),
            ws_next: Workspace::default(),
            ws_target: Workspace::default(),
            game,
            side,
            config,
        })
    }

    /// Episodes trained so far.
    pub fn episodes(&self) -> u64 {
        self.episodes
    }

    /// The Q-network as it is now.
    pub fn q(&self) -> &Mlp {
        &self.q
    }

    /// Starts from the weights of `q` (a Q-network of the same layers, an earlier learner's):
    /// the warm start of the league's oracle. The target network is copied from it; the
    /// optimiser, the buffer and the exploration schedule start afresh.
    pub fn warm_start(&mut self, q: &Mlp) -> Result<(), BrError> {
        if q.sizes() != self.q.sizes() {
            return Err(BrError::Config(format!(
                "a warm start from a Q-network of layers {:?} into one of {:?}",
                q.sizes(),
                self.q.sizes()
            )));
        }
        self.q.params.copy_from_slice(&q.params);
        self.target.params.copy_from_slice(&q.params);
        Ok(())
    }

    /// Trains against `opponent` until the budget is spent, without a checkpoint or progress
    /// (the league's oracle, inside a training run that checkpoints itself).
    pub fn train_to_budget(&mut self, opponent: &dyn Policy) -> Stopped {
        let never_stops = |_: &Self, _: u64| Ok(());
        self.rounds_until_done(opponent.fresh().as_mut(), never_stops).expect("nothing stops it")
    }

    /// Rounds against `opponent` until the budget is spent, each timed; after each,
    /// `after_round` hears the learner and the episodes trained before the round, and may stop
    /// training with an error.
    fn rounds_until_done(
        &mut self,
        opponent: &mut dyn Policy,
        mut after_round: impl FnMut(&Self, u64) -> Result<(), BrError>,
    ) -> Result<Stopped, BrError> {
        loop {
            if let Some(stopped) = self.done() {
                return Ok(stopped);
            }
            let (t0, before) = (std::time::Instant::now(), self.episodes);
            self.round(opponent);
            self.seconds += t0.elapsed().as_secs_f64();
            after_round(self, before)?;
        }
    }

    /// The exploration rate now: linear from `epsilon_start` to `epsilon_end` over the first
    /// `explore_fraction` of the episode budget.
    fn epsilon(&self) -> f32 {
        let c = &self.config;
        let span = (c.explore_fraction as f64 * c.episodes as f64).max(1.0);
        let f = (self.episodes as f64 / span).min(1.0) as f32;
        c.epsilon_start + f * (c.epsilon_end - c.epsilon_start)
    }

    /// One round: every game steps once against `opponent` (each game's move from the
    /// Q-network, or a random one with the exploration rate), the transitions are stored,
    /// finished games start again, and the Q-network is updated
    /// [`BrConfig::updates_per_round`] times.
    fn round(&mut self, opponent: &mut dyn Policy) {
        let game = &self.game;
        let (n, od) = (self.envs.len(), game.obs_dim());
        let na = self.q.outputs();
        let me = observer(game, self.side);
        let agents = game.n_agents();
        let mut obs = vec![0.0f32; n * od]; // [n_envs, obs_dim]
        for (s, row) in self.envs.iter().zip(obs.chunks_exact_mut(od)) {
            game.observe(&s.positions, me, row);
        }
        let eps = self.epsilon();
        let q = self.q.forward(&obs, n, &mut self.ws); // [n_envs, joint moves]
        let actions: Vec<usize> = q
            .chunks_exact(na)
            .map(|row| {
                if self.explore.random::<f32>() < eps {
                    self.explore.random_range(0..na)
                } else {
                    crate::gumbel::argmax(row)
                }
            })
            .collect();
        // The opponent's moves in every game at once (it is deterministic: its generator is
        // never drawn from).
        let positions: Vec<Pos> = self.envs.iter().flat_map(|s| s.positions.iter().copied()).collect();
        let width = agents - self.side.agents(game).len();
        let mut theirs = vec![Move::Stay; n * width];
        opponent.act_many(game, &positions, &mut stream_rng_id(0, 0), &mut theirs);
        let mut moves = vec![Move::Stay; agents];
        let mut next = vec![0.0f32; od];
        let values = Values::of(game, self.side, &self.config);
        for (e, state) in self.envs.iter_mut().enumerate() {
            joint_moves(game, self.side, actions[e], &theirs[e * width..(e + 1) * width], &mut moves);
            let before = &positions[e * agents..(e + 1) * agents];
            let status = game.step(state, &moves);
            let captured = matches!(status, Status::Captured { .. });
            game.observe(&state.positions, me, &mut next);
            let b = &mut self.buffer;
            let at = b.cursor;
            b.obs[at * od..(at + 1) * od].copy_from_slice(&obs[e * od..(e + 1) * od]);
            b.next[at * od..(at + 1) * od].copy_from_slice(&next);
            b.actions[at] = actions[e] as i32;
            b.rewards[at] = values.shaped(game, before, status, &state.positions);
            b.done[at] = if captured { 1.0 } else { 0.0 };
            b.ended[at] = if status.is_done() { 1.0 } else { 0.0 };
            b.cursor = (at + 1) % self.config.buffer;
            b.len = (b.len + 1).min(self.config.buffer);
            if status.is_done() {
                self.episodes += 1;
                game.reset_into(&mut self.starts, state);
            }
        }
        self.env_steps += 1;
        if self.buffer.len >= self.config.learning_starts {
            for _ in 0..self.config.updates_per_round {
                self.update();
            }
        }
    }

    /// One double-DQN update on a batch drawn uniformly from the buffer, with `n`-step returns
    /// (`n` = [`BrConfig::n_step`], fewer at the end of a game):
    /// `y = sum_k gamma^k r_k + gamma^n (1 - done) Q_target(o_n, argmax_a Q(o_n, a))`, the Huber loss of
    /// `Q(o, a) - y`, a clipped Adam step, and the target copied every `target_every` updates.
    fn update(&mut self) {
        let c = &self.config;
        let (bs, od, na) = (c.batch, self.game.obs_dim(), self.q.outputs());
        let values = Values::of(&self.game, self.side, c);
        let gamma = values.gamma;
        let b = &self.buffer;
        let picks: Vec<usize> = (0..bs).map(|_| self.sample.random_range(0..b.len)).collect();
        // Each pick's n-step return: its game's next transitions lie `n_envs` rows apart (a
        // round stores one per game, in game order), up to `n_step` of them, to the end of the
        // game or the newest row stored.
        let (n_envs, cap) = (self.envs.len(), c.buffer);
        let mut obs = Vec::with_capacity(bs * od); // [batch, obs_dim]
        let mut next = Vec::with_capacity(bs * od); // [batch, obs_dim]
        let mut returns = Vec::with_capacity(bs); // [batch]: discounted rewards of the steps
        let mut tails = Vec::with_capacity(bs); // [batch]: gamma^steps, 0 after a capture
        for &i in &picks {
            obs.extend_from_slice(&b.obs[i * od..(i + 1) * od]);
            let newer = (b.cursor + cap - 1 - i) % cap; // rows stored after row i
            let (mut j, mut ret, mut discount) = (i, 0.0f32, 1.0f32);
            for step in 0..c.n_step {
                if step > 0 {
                    if step * n_envs > newer {
                        break;
                    }
                    j = (i + step * n_envs) % cap;
                }
                ret += discount * b.rewards[j];
                discount *= gamma;
                if b.ended[j] > 0.0 {
                    break;
                }
            }
            next.extend_from_slice(&b.next[j * od..(j + 1) * od]);
            returns.push(ret);
            tails.push(discount * (1.0 - b.done[j]));
        }
        // The online network picks the next move, the target network values it.
        let chosen: Vec<usize> = self
            .q
            .forward(&next, bs, &mut self.ws_next)
            .chunks_exact(na)
            .map(crate::gumbel::argmax)
            .collect();
        let valued = self.target.forward(&next, bs, &mut self.ws_target); // [batch, joint moves]
        let y: Vec<f32> =
            (0..bs).map(|k| values.backup(returns[k], tails[k], valued[k * na + chosen[k]])).collect();
        let q = self.q.forward(&obs, bs, &mut self.ws); // [batch, joint moves]
        let mut dy = vec![0.0f32; bs * na]; // [batch, joint moves]: only the moves taken
        for (k, &i) in picks.iter().enumerate() {
            let a = b.actions[i] as usize;
            let td = q[k * na + a] - y[k];
            // The Huber loss's gradient (delta 1), averaged over the batch.
            dy[k * na + a] = td.clamp(-1.0, 1.0) / bs as f32;
        }
        self.grads.fill(0.0);
        self.q.backward(&dy, bs, &mut self.ws, Some(&mut self.grads), None);
        clip_grad_norm(&mut self.grads, c.grad_clip);
        self.adam.step(&mut self.q.params, &self.grads);
        self.updates += 1;
        if self.updates.is_multiple_of(c.target_every) {
            self.target.params.copy_from_slice(&self.q.params);
        }
    }

    /// Whether the budget is spent.
    fn done(&self) -> Option<Stopped> {
        if self.episodes >= self.config.episodes {
            return Some(Stopped::Episodes);
        }
        self.config.seconds.filter(|&s| self.seconds >= s).map(|_| Stopped::Seconds)
    }

    /// The player of the Q-network as it is now against `opponent`, named `name`.
    pub fn player(&self, name: String, opponent: &dyn Policy) -> LearnedBestResponse {
        LearnedBestResponse::new(
            name,
            self.side,
            Arc::new(self.q.clone()),
            opponent,
            &self.game,
            &self.config,
        )
    }

    /// What training has done so far.
    fn record(&self, stopped: Stopped, fingerprint: &str) -> Learned {
        Learned {
            learner: "dqn".into(),
            seed: self.config.seed,
            budget_episodes: self.config.episodes,
            budget_seconds: self.config.seconds,
            episodes: self.episodes,
            env_steps: self.env_steps,
            updates: self.updates,
            seconds: self.seconds,
            stopped,
            opponent_fingerprint: fingerprint.into(),
        }
    }

    /// Saves the whole state to `path` atomically, with `run` (the caller's JSON) beside it.
    pub fn save(&self, path: &Path, run: Value) -> Result<(), CheckpointError> {
        let mut w = Writer::default();
        w.network("q", &self.q);
        w.network("target", &self.target);
        w.f32s("adam.m", &self.adam.m);
        w.f32s("adam.v", &self.adam.v);
        let (b, od) = (&self.buffer, self.game.obs_dim());
        w.f32s("buffer.obs", &b.obs[..b.len * od]);
        w.f32s("buffer.next", &b.next[..b.len * od]);
        w.i32s("buffer.actions", &b.actions[..b.len]);
        w.f32s("buffer.rewards", &b.rewards[..b.len]);
        w.f32s("buffer.done", &b.done[..b.len]);
        w.f32s("buffer.ended", &b.ended[..b.len]);
        write_envs(&mut w, &self.game, &self.envs);
        let learner = json!({
            "side": self.side.to_string(),
            "config": self.config,
            "episodes": self.episodes,
            "env_steps": self.env_steps,
            "updates": self.updates,
            "seconds": self.seconds,
            "adam_t": self.adam.t,
            "buffer_len": b.len,
            "buffer_cursor": b.cursor,
            "rngs": {
                "starts": rng_json(&self.starts),
                "explore": rng_json(&self.explore),
                "sample": rng_json(&self.sample),
            },
        });
        w.save(path, json!({ "learned_br": learner, "run": run }))
    }

    /// Loads a learner saved by [`BrLearner::save`] for `game`, `side` and `config` (which
    /// must be the saved one's, but for the players' lookahead); returns it with
    /// the caller's `run` JSON.
    pub fn load(path: &Path, game: Game, side: Side, config: BrConfig) -> Result<(Self, Value), BrError> {
        let r = Reader::open(path)?;
        let h = r
            .header()
            .get("learned_br")
            .cloned()
            .ok_or_else(|| r.corrupt("no learned best response".into()))?;
        // The lookahead is how the trained player plays, not how it learns: a kept learner
        // serves any, and its play-time settings (those of any version: `lookahead_width` was
        // one) are not read.
        let mut settings = h.get("config").cloned().ok_or_else(|| r.corrupt("no settings".into()))?;
        if let Some(fields) = settings.as_object_mut() {
            fields.retain(|k, _| !PLAY_SETTINGS.contains(&k.as_str()));
        }
        let saved: BrConfig = serde_json::from_value(settings)
            .map(|saved: BrConfig| BrConfig {
                lookahead: config.lookahead,
                lookahead_pursuers: config.lookahead_pursuers,
                beam: config.beam,
                beam_pursuers: config.beam_pursuers,
                // The shaping is the pursuers' alone: an evader trained before it was a
                // setting, or with another weight, learned the same.
                shaping_pursuers: match side {
                    Side::Evader => config.shaping_pursuers,
                    Side::Pursuers => saved.shaping_pursuers,
                },
                ..saved
            })
            .map_err(|e| r.corrupt(format!("settings: {e}")))?;
        if saved != config {
            // Named by field, as the settings are given.
            let (a, b) = (json!(saved), json!(config));
            let fields: Vec<String> = a
                .as_object()
                .into_iter()
                .flatten()
                .filter(|(k, v)| b.get(k.as_str()) != Some(v))
                .map(|(k, v)| format!("learned_br.{k} is {v} there and {} here", b[k.as_str()]))
                .collect();
            return Err(r
                .mismatch(format!("it was trained with other settings: {}", fields.join(", ")))
                .into());
        }
        if h.get("side").and_then(Value::as_str) != Some(&side.to_string()) {
            return Err(r.mismatch(format!("it is not a best response of the {side}")).into());
        }
        let mut l = Self::new(game, side, config)?;
        let count = |key: &str| -> Result<u64, CheckpointError> {
            h.get(key).and_then(Value::as_u64).ok_or_else(|| r.corrupt(format!("no counter '{key}'")))
        };
        let (od, na) = (l.game.obs_dim(), l.q.outputs());
        let sizes = l.q.sizes().to_vec();
        l.q = r.network_of("q", &sizes, "learned_br")?;
        l.target = r.network_of("target", &sizes, "learned_br")?;
        let p = l.q.n_params();
        l.adam.m = r.f32s("adam.m", Some(p))?;
        l.adam.v = r.f32s("adam.v", Some(p))?;
        l.adam.t = count("adam_t")?;
        let (len, cursor) = (count("buffer_len")? as usize, count("buffer_cursor")? as usize);
        if len > l.config.buffer || cursor >= l.config.buffer || (len < l.config.buffer && cursor != len) {
            return Err(r.corrupt(format!("buffer cursor {cursor} with {len} rows")).into());
        }
        let b = &mut l.buffer;
        (b.len, b.cursor) = (len, cursor);
        b.obs[..len * od].copy_from_slice(&r.f32s("buffer.obs", Some(len * od))?);
        b.next[..len * od].copy_from_slice(&r.f32s("buffer.next", Some(len * od))?);
        b.actions[..len].copy_from_slice(&r.i32s("buffer.actions", len)?);
        if b.actions[..len].iter().any(|&a| a < 0 || a as usize >= na) {
            return Err(r.corrupt("a stored move is out of range".into()).into());
        }
        b.rewards[..len].copy_from_slice(&r.f32s("buffer.rewards", Some(len))?);
        b.done[..len].copy_from_slice(&r.f32s("buffer.done", Some(len))?);
        b.ended[..len].copy_from_slice(&r.f32s("buffer.ended", Some(len))?);
        l.envs = read_envs(&r, &l.game, l.config.n_envs, "learned_br.n_envs")?;
        let rngs = h.get("rngs").cloned().unwrap_or(Value::Null);
        l.starts = rng_from(&r, &rngs["starts"], "starts")?;
        l.explore = rng_from(&r, &rngs["explore"], "explore")?;
        l.sample = rng_from(&r, &rngs["sample"], "sample")?;
        l.episodes = count("episodes")?;
        l.env_steps = count("env_steps")?;
        l.updates = count("updates")?;
        l.seconds = h.get("seconds").and_then(Value::as_f64).ok_or_else(|| r.corrupt("no seconds".into()))?;
        let run = r.header().get("run").cloned().unwrap_or(Value::Null);
        Ok((l, run))
    }
}

/// Where a learned best response keeps its state between runs: a checkpoint file, written
/// every [`BrConfig::checkpoint_every`] episodes and at the end, and resumed from when it
/// holds this training's state (same game, side, settings and opponent).
pub struct Keep<'a> {
    /// The checkpoint file.
    pub path: &'a Path,
}

/// Trains the best response of `side` to the frozen `opponent` (which must play the other
/// side and be deterministic) in `game`, named `name`; with `keep`, resumes from its checkpoint
/// and saves to it as it goes. `on_progress` hears the episodes trained after every round and
/// says whether to go on: `false` stops at once, as a kill would ([`BrError::Interrupted`];
/// what the last checkpoint holds is kept).
pub fn train(
    game: &Game,
    side: Side,
    opponent: &dyn Policy,
    config: &BrConfig,
    name: String,
    keep: Option<Keep<'_>>,
    on_progress: &mut dyn FnMut(u64) -> bool,
) -> Result<(LearnedBestResponse, Learned), BrError> {
    config.validate().map_err(BrError::Config)?;
    if opponent.side() == side {
        return Err(BrError::Opponent(format!(
            "the opponent {} plays the {side}, the side that answers",
            opponent.name()
        )));
    }
    if !opponent.is_deterministic() {
        return Err(BrError::Opponent(format!(
            "{} is not deterministic: a best response answers a fixed player (give greedy, optimal or learned:RUN_DIR)",
            opponent.name()
        )));
    }
    let fingerprint = behaviour_fingerprint(game, opponent);
    let run =
        json!({ "opponent": opponent.name(), "opponent_fingerprint": fingerprint, "game": game.config() });
    let mut learner = match &keep {
        Some(k) if k.path.exists() => {
            let (l, saved) = BrLearner::load(k.path, game.clone(), side, config.clone())?;
            if saved.get("opponent_fingerprint") != run.get("opponent_fingerprint")
                || saved.get("game") != run.get("game")
            {
                return Err(BrError::Checkpoint(CheckpointError::Mismatch {
                    path: k.path.display().to_string(),
                    reason: "it answers another opponent or another game".into(),
                }));
            }
            l
        }
        _ => BrLearner::new(game.clone(), side, config.clone())?,
    };
    let mut opponent = opponent.fresh();
    let _ = on_progress(learner.episodes);
    let stopped = learner.rounds_until_done(opponent.as_mut(), |learner, before| {
        if !on_progress(learner.episodes) {
            return Err(BrError::Interrupted(learner.episodes));
        }
        let every = config.checkpoint_every;
        if let Some(k) = &keep
            && learner.episodes / every > before / every
            && learner.done().is_none()
        {
            learner.save(k.path, run.clone())?;
        }
        Ok(())
    })?;
    if let Some(k) = &keep {
        learner.save(k.path, run.clone())?;
    }
    Ok((learner.player(name, opponent.as_ref()), learner.record(stopped, &fingerprint)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_warm_start_copies_the_network_and_refuses_other_layers() {
        let game = pursuit_env::GameConfig::default().validate().unwrap();
        let config = BrConfig { buffer: 1600, learning_starts: 128, ..BrConfig::default() };
        let donor =
            BrLearner::new(game.clone(), Side::Evader, BrConfig { seed: 9, ..config.clone() }).unwrap();
        let mut l = BrLearner::new(game.clone(), Side::Evader, config.clone()).unwrap();
        assert_ne!(l.q().params, donor.q().params);
        l.warm_start(donor.q()).unwrap();
        assert_eq!(l.q().params, donor.q().params);
        assert_eq!(l.target.params, donor.q().params);
        let team = BrLearner::new(game, Side::Pursuers, config).unwrap();
        assert!(l.warm_start(team.q()).unwrap_err().to_string().contains("warm start"));
    }

    /// The whole tree of `depth` more rounds after this one, move by move, as the lookahead
    /// was before it was a beam search (the network's values with the shaping potential, cut
    /// to those of a line that goes on): the beam search with room for every state must give
    /// its values.
    fn tree_values(p: &mut LearnedBestResponse, game: &Game, state: &State, depth: u32) -> Vec<f32> {
        let (na, od) = (p.q.outputs(), game.obs_dim());
        let mut theirs = vec![Move::Stay; game.n_agents() - p.side.agents(game).len()];
        p.opponent.act(game, state, &mut stream_rng_id(0, 0), &mut theirs);
        let mut moves = vec![Move::Stay; game.n_agents()];
        (0..na)
            .map(|a| {
                joint_moves(game, p.side, a, &theirs, &mut moves);
                let mut next = state.clone();
                let status = game.step(&mut next, &moves);
                if status.is_done() {
                    return p.values.ended(status);
                }
                let best = if depth == 0 {
                    let mut obs = vec![0.0; od];
                    game.observe(&next.positions, observer(game, p.side), &mut obs);
                    let (low, high) = p.values.going_on();
                    let mut ws = Workspace::default();
                    let q = p.q.forward(&obs, 1, &mut ws).iter().copied().fold(f32::NEG_INFINITY, f32::max);
                    // The network learned the value less the shaping potential.
                    (q + p.values.potential(game, &next.positions)).clamp(low, high)
                } else {
                    tree_values(p, game, &next, depth - 1).into_iter().fold(f32::NEG_INFINITY, f32::max)
                };
                p.values.backup(p.values.reward(status), p.values.gamma, best)
            })
            .collect()
    }

    /// The evader's search gives every move the whole tree's value. The pursuers' stops at its
    /// first round that captures: the moves it values less may differ, the best value and the
    /// move chosen may not.
    #[test]
    fn a_beam_with_room_for_every_state_is_the_whole_tree() {
        let game = pursuit_env::GameConfig { width: 6, height: 5, max_steps: 12, ..Default::default() }
            .validate()
            .unwrap();
        let mut rng = stream_rng_id(3, 0);
        let (mut stopped, mut starts) = (0, 0);
        for (side, rounds) in [(Side::Evader, 4), (Side::Pursuers, 3)] {
            for objective in [Objective::Discounted, Objective::Time] {
                let config = BrConfig {
                    hidden: vec![16],
                    lookahead: rounds,
                    lookahead_pursuers: rounds,
                    beam: MAX_BEAM,
                    beam_pursuers: MAX_BEAM,
                    objective_evader: objective,
                    objective_pursuers: objective,
                    ..BrConfig::default()
                };
                let q = Arc::new(Mlp::new(&config.q_sizes(&game, side).unwrap(), &mut rng));
                let opponent: Box<dyn Policy> = match side {
                    Side::Evader => Box::new(pursuit_env::players::GreedyPursuers),
                    Side::Pursuers => Box::new(pursuit_env::players::GreedyEvader),
                };
                let mut p = LearnedBestResponse::new("p".into(), side, q, opponent.as_ref(), &game, &config);
                for _ in 0..30 {
                    let state = game.reset(&mut rng);
                    let (beam, tree) =
                        (p.move_values(&game, &state), tree_values(&mut p, &game, &state, rounds - 1));
                    let close = |b: f32, t: f32| (b - t).abs() <= 1e-6 * t.abs().max(1.0);
                    let best = |v: &[f32]| v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                    let same = beam.iter().zip(&tree).all(|(&b, &t)| close(b, t));
                    match side {
                        Side::Evader => assert!(same, "{objective:?}: beam {beam:?}, tree {tree:?}"),
                        Side::Pursuers => {
                            assert!(close(best(&beam), best(&tree)), "{objective:?}: {beam:?}, {tree:?}");
                            let (b, t) = (crate::gumbel::argmax(&beam), crate::gumbel::argmax(&tree));
                            assert!(b == t || close(tree[b], tree[t]), "{objective:?}: move {b}, tree's {t}");
                            (stopped, starts) = (stopped + usize::from(!same), starts + 1);
                        }
                    }
                }
            }
        }
        // The stop was exercised: some searches left a move worth less than the tree says.
        assert!(stopped > 0 && stopped < starts, "{stopped} of {starts} pursuers' searches stopped early");
    }

    /// Out of the search's reach the player plays the network's argmax (as with no
    /// lookahead), within it the search: random networks, either side, 30 x 30.
    #[test]
    fn out_of_reach_of_a_capture_the_network_alone_decides() {
        let game =
            pursuit_env::GameConfig { width: 30, height: 30, ..Default::default() }.validate().unwrap();
        let mut rng = stream_rng_id(4, 0);
        let (mut far, mut near_differs) = (0, 0);
        for side in [Side::Evader, Side::Pursuers] {
            let config =
                BrConfig { hidden: vec![16], lookahead: 4, lookahead_pursuers: 4, ..BrConfig::default() };
            let q = Arc::new(Mlp::new(&config.q_sizes(&game, side).unwrap(), &mut rng));
            let opponent: Box<dyn Policy> = match side {
                Side::Evader => Box::new(pursuit_env::players::GreedyPursuers),
                Side::Pursuers => Box::new(pursuit_env::players::GreedyEvader),
            };
            let plain = BrConfig { lookahead: 0, lookahead_pursuers: 0, ..config.clone() };
            for _ in 0..200 {
                let state = game.reset(&mut rng);
                let play = |c: &BrConfig| {
                    let mut p = LearnedBestResponse::new(
                        "p".into(),
                        side,
                        Arc::clone(&q),
                        opponent.as_ref(),
                        &game,
                        c,
                    );
                    let mut moves = vec![Move::Stay; side.agents(&game).len()];
                    p.act(&game, &state, &mut stream_rng_id(0, 0), &mut moves);
                    moves
                };
                let (searched, alone) = (play(&config), play(&plain));
                if game.fewest_rounds_to_capture(&state.positions) > 4 {
                    assert_eq!(searched, alone, "{side:?} out of reach");
                    far += 1;
                } else {
                    near_differs += usize::from(searched != alone);
                }
            }
        }
        assert!(
            far > 0 && near_differs > 0,
            "{far} starts out of reach, {near_differs} near where the search chose otherwise"
        );
    }

    /// Potential-based shaping changes a game's discounted return by `-phi(start)` alone, so
    /// every line from a start keeps its order (the optimal policy is the same): greedy
    /// pursuers against a random evader, with and without shaping.
    #[test]
    fn shaping_shifts_every_return_from_a_start_by_its_potential() {
        let game = pursuit_env::GameConfig::default().validate().unwrap();
        let plain = Values::of(&game, Side::Pursuers, &BrConfig::default());
        let shaped =
            Values::of(&game, Side::Pursuers, &BrConfig { shaping_pursuers: 2.0, ..BrConfig::default() });
        let mut rng = stream_rng_id(6, 0);
        let (mut shifted, mut captures) = (0, 0);
        for _ in 0..50 {
            let mut state = game.reset(&mut rng);
            let start = state.positions.clone();
            let (mut with, mut without, mut discount) = (0.0f64, 0.0f64, 1.0f64);
            let mut moves = vec![Move::Stay; game.n_agents()];
            while !state.status.is_done() {
                let before = state.positions.clone();
                pursuit_env::players::GreedyPursuers.act(&game, &state, &mut rng, &mut moves[..2]);
                moves[2] = game.move_at(rng.random_range(0..game.n_moves())).unwrap();
                let status = game.step(&mut state, &moves);
                with += discount * f64::from(shaped.shaped(&game, &before, status, &state.positions));
                without += discount * f64::from(plain.reward(status));
                discount *= f64::from(plain.gamma);
            }
            if !matches!(state.status, Status::Captured { .. }) {
                continue; // an escape bootstraps from the last state's value
            }
            captures += 1;
            let expected = without - f64::from(shaped.potential(&game, &start));
            assert!(
                (with - expected).abs() < 1e-4,
                "shaped {with}, plain {without} less the start's potential"
            );
            shifted += usize::from(shaped.potential(&game, &start) != 0.0);
        }
        assert!(captures > 10 && shifted == captures, "{shifted} of {captures} captures shifted");
    }

    #[test]
    fn joint_moves_decode_digit_by_digit() {
        let game = pursuit_env::GameConfig::default().validate().unwrap();
        let mut moves = [Move::Stay; 2];
        decode(&game, 3 + 5 * 4, &mut moves);
        assert_eq!(moves, [game.move_at(3).unwrap(), game.move_at(4).unwrap()]);
    }

    /// Under either objective, a line's value orders capture times as the exact best response
    /// does: the evader prefers later captures and escape above all, the pursuers the reverse.
    #[test]
    fn both_objectives_order_capture_times_as_the_exact_best_response() {
        let game = pursuit_env::GameConfig::default().validate().unwrap();
        let horizon = game.config().max_steps;
        for objective in [Objective::Discounted, Objective::Time] {
            let config = BrConfig {
                objective_evader: objective,
                objective_pursuers: objective,
                ..BrConfig::default()
            };
            for side in [Side::Evader, Side::Pursuers] {
                let v = Values::of(&game, side, &config);
                // Captured on round `t`: the capture's value backed up over t - 1 rounds.
                let value = |t: u32| {
                    let mut x = v.ended(Status::Captured { capturer: 0 });
                    for _ in 1..t {
                        x = v.backup(v.reward(Status::Running), v.gamma, x);
                    }
                    x
                };
                let escape = v.ended(Status::Escaped);
                for t in 1..horizon {
                    let (now, later) = (value(t), value(t + 1));
                    match side {
                        Side::Evader => assert!(later > now && escape > later, "{objective:?} {t}"),
                        Side::Pursuers => assert!(later < now && escape < later, "{objective:?} {t}"),
                    }
                }
            }
        }
    }

    #[test]
    fn bad_settings_are_refused_naming_the_field() {
        let bad = |f: fn(&mut BrConfig)| {
            let mut c = BrConfig::default();
            f(&mut c);
            c.validate().unwrap_err()
        };
        assert!(bad(|c| c.episodes = 0).starts_with("learned_br.episodes"));
        assert!(bad(|c| c.seconds = Some(f64::NAN)).starts_with("learned_br.seconds"));
        assert!(bad(|c| c.seconds = Some(-1.0)).starts_with("learned_br.seconds"));
        assert!(bad(|c| c.lr = f32::NAN).starts_with("learned_br.lr"));
        assert!(bad(|c| c.gamma_evader = 1.0).starts_with("learned_br.gamma_evader"));
        assert!(bad(|c| c.gamma_pursuers = 0.0).starts_with("learned_br.gamma_pursuers"));
        assert!(bad(|c| c.shaping_pursuers = -1.0).starts_with("learned_br.shaping_pursuers"));
        assert!(bad(|c| c.shaping_pursuers = f32::NAN).starts_with("learned_br.shaping_pursuers"));
        assert!(bad(|c| c.learning_starts = 1).starts_with("learned_br.learning_starts"));
        assert!(bad(|c| c.hidden.clear()).starts_with("learned_br.hidden"));
        assert!(bad(|c| c.beam = 0).starts_with("learned_br.beam"));
        assert!(bad(|c| c.beam = MAX_BEAM + 1).starts_with("learned_br.beam "));
        assert!(bad(|c| c.beam_pursuers = 0).starts_with("learned_br.beam_pursuers"));
        assert!(bad(|c| c.lookahead = MAX_LOOKAHEAD + 1).starts_with("learned_br.lookahead "));
        assert!(
            bad(|c| c.lookahead_pursuers = MAX_LOOKAHEAD + 1).starts_with("learned_br.lookahead_pursuers")
        );
        assert!(BrConfig::default().validate().is_ok());
    }
}
