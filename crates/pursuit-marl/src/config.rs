//! [`TrainConfig`]: every hyperparameter of MADDPG training (the `[train]` table).
//!
//! The paper's Table 2 is not available. The defaults start from the original MADDPG code's, as
//! SPEC section 3 suggests (Adam at 1e-2, gamma 0.95, tau 0.01, batch 1024, replay 1e6,
//! gradient clip 0.5), with one update of every agent per 100 environment steps after a
//! warm-up of 25 batches, 16 games stepped together and 128-wide hidden layers. Measured on E1
//! (100,000 episodes, then 1000 test games of `pursuit eval`; one run each, this 2-core
//! machine):
//!
//! | variant | training | success vs co-trained evader | vs greedy evader | boundary / corner / interior |
//! |---|---|---|---|---|
//! | the defaults, seed 1 | 124 s | 99.9% | 88.3% | 371 / 52 / 576 |
//! | the defaults, seed 2 | 138 s | 99.9% | 82.1% | 429 / 110 / 460 |
//! | `lr_actor = lr_critic = 5e-3` | 105 s | 98.3% | 69.2% | 373 / 5 / 605 |
//! | `tau = 0.02` | 133 s | 99.7% | 89.3% | 313 / 101 / 583 |
//!
//! The defaults reach the paper's 99.9% on both seeds and were kept; halving the learning rates
//! weakens the pursuers most against the greedy evader.

use crate::learned_br::BrConfig;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Training hyperparameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Episodes to train. Default 100,000 (the paper's scale).
    pub episodes: u64,
    /// A checkpoint of the whole trainer state every this many episodes (and at the end), for
    /// `--resume`. Default 10,000.
    pub checkpoint_every: u64,
    /// Games stepped together (batched actor inference). Default 16.
    pub n_envs: usize,
    /// Hidden layer width of actors and critics. Default 128 (the paper's).
    pub hidden: usize,
    /// Actor learning rate (Adam). Default 1e-2.
    pub lr_actor: f32,
    /// Critic learning rate (Adam). Default 1e-2.
    pub lr_critic: f32,
    /// Discount `gamma` of Eq. 17. Default 0.95.
    pub gamma: f32,
    /// Soft-update coefficient `tau` of Eq. 19. Default 0.01.
    pub tau: f32,
    /// Minibatch size. Default 1024.
    pub batch: usize,
    /// Replay capacity in transitions. Default 1,000,000.
    pub buffer: usize,
    /// One update of every agent per this many environment steps (summed over the games).
    /// Default 100.
    pub update_every: usize,
    /// Updates start once the buffer holds this many transitions. Default 1024 x 25.
    pub warmup: usize,
    /// Gradient-norm clip. Default 0.5.
    pub grad_clip: f32,
    /// Gumbel-softmax temperature. Default 1.
    pub gumbel_tau: f32,
    /// Weight of the squared-logit regulariser of the actor loss. Default 1e-3.
    pub logit_reg: f32,
    /// The learning rates fall linearly over the episodes to this fraction of `lr_actor` and
    /// `lr_critic` (1: constant, the default).
    pub lr_final: f32,
    /// Training against a league of opponents (`[train.league]`); off by default: the paper's
    /// plain self-play.
    pub league: LeagueConfig,
    /// Every this many episodes, the exploitability of both learners is measured on
    /// `exploit_starts` fixed starts and written to `exploitability.csv` (0: never, the
    /// default; bounded games only).
    pub exploit_every: u64,
    /// The starts of the exploitability measurements. Default 500.
    pub exploit_starts: usize,
}

/// How often each kind of opponent is met, as weights (normalised when drawn).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OpponentWeights {
    /// The other side's learner (plain self-play).
    pub learner: f64,
    /// A frozen snapshot of the other side's learner.
    pub snapshot: f64,
    /// The random player.
    pub random: f64,
    /// The greedy player.
    pub greedy: f64,
    /// The exact solver's optimal player.
    pub optimal: f64,
    /// The exact best response to this side's current greedy (argmax) policy.
    pub best_response: f64,
}

impl Default for OpponentWeights {
    fn default() -> Self {
        Self { learner: 0.3, snapshot: 0.1, random: 0.0, greedy: 0.1, optimal: 0.2, best_response: 0.3 }
    }
}

impl LeagueConfig {
    /// Whether the league needs the exact solver on `game`: an optimal opponent with a weight,
    /// the teacher, or a best-response opponent with a weight answered exactly
    /// ([`LeagueConfig::exact_oracle`]).
    pub fn needs_solver(&self, game: &pursuit_env::Game) -> bool {
        self.teacher > 0.0
            || self.weighted(|w| w.optimal)
            || (self.weighted(|w| w.best_response) && self.exact_oracle(game))
    }

    /// Whether this league trains learned best responses on `game`: a best-response opponent
    /// with a weight, not answered exactly.
    pub fn uses_learned_oracle(&self, game: &pursuit_env::Game) -> bool {
        self.weighted(|w| w.best_response) && !self.exact_oracle(game)
    }

    /// Whether either side meets the opponent kind `weight` picks with a weight above 0.
    fn weighted(&self, weight: fn(&OpponentWeights) -> f64) -> bool {
        weight(&self.evaders) > 0.0 || weight(&self.pursuers) > 0.0
    }

    /// Whether the best responses of this league on `game` are the exact ones (tabulated) or
    /// learned: [`Oracle::Auto`] takes the exact ones wherever the solver can tabulate them.
    pub fn exact_oracle(&self, game: &pursuit_env::Game) -> bool {
        match self.oracle {
            Oracle::Exact => true,
            Oracle::Learned => false,
            Oracle::Auto => pursuit_solver::best_response::BestResponseEvader::check_size(game).is_ok(),
        }
    }

    /// The settings of the learned oracle when `train.league.learned_br` is not given: the
    /// learned best response's ([`BrConfig`]) with a budget for a warm start every
    /// `best_response_every` episodes. 5,000 episodes with exploration from 0.5 (the network
    /// already answers the last opponent), and no lookahead: the oracle plays many training
    /// games, where a lookahead would cost more than its games.
    pub fn default_learned_br() -> BrConfig {
        BrConfig {
            episodes: 5_000,
            epsilon_start: 0.5,
            lookahead: 0,
            lookahead_pursuers: 0,
            buffer: 100_000,
            // The oracle as R4 was trained (the shaping came after it).
            shaping_pursuers: 0.0,
            ..BrConfig::default()
        }
    }

    fn is_default_learned_br(c: &BrConfig) -> bool {
        *c == Self::default_learned_br()
    }
}

impl Oracle {
    fn is_auto(&self) -> bool {
        *self == Oracle::Auto
    }
}

/// Where the league's best-response opponents come from (PSRO's oracle).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Oracle {
    /// The exact best responses where the solver can tabulate the game (bounded, within its
    /// size limit), the learned ones elsewhere (open boundaries, larger games). The default.
    #[default]
    Auto,
    /// Always the exact best responses (an error where they cannot be tabulated).
    Exact,
    /// Always learned best responses ([`crate::learned_br`]), on any game.
    Learned,
}

/// `train.league.learned_br` as given, over the league's defaults
/// ([`LeagueConfig::default_learned_br`]) rather than the learned best response's own: a
/// table that names only `episodes` keeps the league's other settings.
fn league_br<'de, D: serde::Deserializer<'de>>(d: D) -> Result<BrConfig, D::Error> {
    use serde::de::Error;
    let given = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
    let mut merged = serde_json::to_value(LeagueConfig::default_learned_br()).map_err(D::Error::custom)?;
    let table = merged.as_object_mut().expect("a struct serialises to an object");
    for (k, v) in given {
        table.insert(k, v);
    }
    serde_json::from_value(merged).map_err(D::Error::custom)
}

impl OpponentWeights {
    /// The weights in a fixed order: learner, snapshot, random, greedy, optimal, best response.
    pub fn as_array(&self) -> [f64; 6] {
        [self.learner, self.snapshot, self.random, self.greedy, self.optimal, self.best_response]
    }
}

/// League training (PSRO and AlphaStar's league in the small): at each episode one side's
/// learner meets an opponent drawn from its pool, the other side's learner included. Games
/// against fixed opponents are ordinary transitions for every learner (the opponent's action
/// enters the centralised critics, and their targets use the action the opponent takes next).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LeagueConfig {
    /// Train against the league. Default false.
    pub enabled: bool,
    /// Whom the learning pursuers meet.
    pub evaders: OpponentWeights,
    /// Whom the learning evader meets.
    pub pursuers: OpponentWeights,
    /// A frozen snapshot of every learner every this many episodes. Default 5,000.
    pub snapshot_every: u64,
    /// Snapshots kept; the oldest is replaced. Default 8.
    pub snapshots: usize,
    /// The exact best responses to the learners' greedy policies are recomputed every this many
    /// episodes. Default 2,000.
    pub best_response_every: u64,
    /// Against a league opponent a learner plays its greedy (argmax) policy, which is what the
    /// best responses answer and what is tested, with a random move with this probability (its
    /// exploration); between the learners both sample their Gumbel-softmax policies, as in plain
    /// self-play. Default 0.1.
    pub epsilon: f64,
    /// Weight of the exact solver as a teacher (`crate::teacher`): an imitation term of the
    /// optimal moves added to every actor's loss on the replayed states, as AlphaStar's league
    /// agents are held near their supervised policy. 0 (the default): no teacher, the league
    /// alone.
    pub teacher: f32,
    /// With a teacher: states of the whole game drawn uniformly at each update, on which the
    /// actors are taught besides the replay's states (coverage of the states training games
    /// do not reach). Default 0.
    pub teacher_states: usize,
    /// Where the best-response opponents come from: `auto` (the default: exact where the
    /// solver can tabulate the game, learned elsewhere), `exact` or `learned`. Written only
    /// when not the default, as is `learned_br`: a run's `config.json` and checkpoint keep the
    /// bytes they had before these settings existed.
    #[serde(skip_serializing_if = "Oracle::is_auto")]
    pub oracle: Oracle,
    /// The learned oracle's settings (`[train.league.learned_br]`, the fields of
    /// [`BrConfig`]; those not given keep [`LeagueConfig::default_learned_br`]'s). Every
    /// `best_response_every` episodes each side's best response is trained for `episodes`
    /// episodes against the other side's current greedy policy, warm-started from the last
    /// one's Q-network. Each recomputation draws its seed from the league's stream (derived
    /// from the run's seed) mixed with `seed`; the budget is in episodes only (`seconds` would
    /// make training depend on the machine, and is refused).
    #[serde(deserialize_with = "league_br", skip_serializing_if = "LeagueConfig::is_default_learned_br")]
    pub learned_br: BrConfig,
}

impl Default for LeagueConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            evaders: OpponentWeights::default(),
            pursuers: OpponentWeights::default(),
            snapshot_every: 5_000,
            snapshots: 8,
            best_response_every: 2_000,
            epsilon: 0.1,
            teacher: 0.0,
            teacher_states: 0,
            oracle: Oracle::Auto,
            learned_br: Self::default_learned_br(),
        }
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            episodes: 100_000,
            checkpoint_every: 10_000,
            n_envs: 16,
            hidden: 128,
            lr_actor: 1e-2,
            lr_critic: 1e-2,
            gamma: 0.95,
            tau: 0.01,
            batch: 1024,
            buffer: 1_000_000,
            update_every: 100,
            warmup: 1024 * 25,
            grad_clip: 0.5,
            gumbel_tau: 1.0,
            logit_reg: 1e-3,
            lr_final: 1.0,
            league: LeagueConfig::default(),
            exploit_every: 0,
            exploit_starts: 500,
        }
    }
}

/// A hyperparameter that breaks its rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrainConfigError {
    /// A count that must be positive is 0.
    #[error("train.{0} must be at least 1")]
    Zero(&'static str),
    /// A rate outside its range.
    #[error("train.{field} must be in {range} (got {value})")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// The allowed range.
        range: &'static str,
        /// The value given.
        value: f32,
    },
    /// The buffer cannot hold a batch.
    #[error("train.buffer ({buffer}) must hold at least one batch ({batch})")]
    BufferTooSmall {
        /// Buffer size.
        buffer: usize,
        /// Batch size.
        batch: usize,
    },
    /// The warm-up can never end: the buffer holds fewer transitions.
    #[error("train.warmup ({warmup}) must not exceed train.buffer ({buffer}): updates would never start")]
    WarmupBeyondBuffer {
        /// Warm-up transitions.
        warmup: usize,
        /// Buffer size.
        buffer: usize,
    },
    /// A size above its limit.
    #[error("train.{field} must be at most {limit} (got {value})")]
    TooLarge {
        /// The field.
        field: &'static str,
        /// The limit.
        limit: usize,
        /// The value given.
        value: usize,
    },
    /// A count outside its range.
    #[error("train.{field} must be {low} to {high} (got {value})")]
    Between {
        /// The field.
        field: &'static str,
        /// The least value.
        low: usize,
        /// The largest value.
        high: usize,
        /// The value given.
        value: usize,
    },
    /// Opponent weights that are negative, not finite or all zero.
    #[error("train.league.{0}: every weight must be a finite number of at least 0, and one above 0")]
    BadWeights(&'static str),
    /// The league asks for the exact solver's players, best responses or teacher on a game
    /// the solver cannot tabulate.
    #[error(
        "train.league needs the exact solver (its optimal opponents, its teacher, or train.league.oracle = \"exact\"), and {0}; for this game give the optimal weights and train.league.teacher 0, with train.league.oracle \"auto\" or \"learned\" (its best responses are then learned)"
    )]
    NeedsSolver(String),
    /// Exploitability is to be measured on a game the solver cannot tabulate.
    #[error(
        "train.exploit_every measures exploitability with the exact solver, and {0}; set train.exploit_every = 0 for this game"
    )]
    ExploitNeedsSolver(String),
    /// A setting of the league's learned oracle breaks its rule (named `learned_br.FIELD`).
    #[error("train.league.{0}")]
    LearnedBr(String),
    /// The league could not build an opponent it needs (the exact solver failed).
    #[error("{0}")]
    League(String),
    /// The whole training state would not fit in memory.
    #[error(transparent)]
    Memory(#[from] pursuit_io::limits::MemoryError),
}

/// The largest accepted `train.hidden`.
pub const MAX_HIDDEN: usize = 8192;
/// The largest accepted `train.batch`.
pub const MAX_BATCH: usize = 1 << 20;
/// The largest accepted `train.n_envs`.
pub const MAX_ENVS: usize = 1 << 16;

impl TrainConfig {
    /// Checks every rule.
    pub fn check(&self) -> Result<(), TrainConfigError> {
        for (name, v) in [
            ("episodes", self.episodes as usize),
            ("checkpoint_every", self.checkpoint_every as usize),
            ("n_envs", self.n_envs),
            ("hidden", self.hidden),
            ("batch", self.batch),
            ("buffer", self.buffer),
            ("update_every", self.update_every),
        ] {
            if v == 0 {
                return Err(TrainConfigError::Zero(name));
            }
        }
        for (field, value, range, ok) in [
            ("lr_actor", self.lr_actor, "(0, 1]", self.lr_actor > 0.0 && self.lr_actor <= 1.0),
            ("lr_critic", self.lr_critic, "(0, 1]", self.lr_critic > 0.0 && self.lr_critic <= 1.0),
            ("gamma", self.gamma, "[0, 1]", (0.0..=1.0).contains(&self.gamma)),
            ("tau", self.tau, "(0, 1]", self.tau > 0.0 && self.tau <= 1.0),
            ("grad_clip", self.grad_clip, "(0, inf)", self.grad_clip > 0.0 && self.grad_clip.is_finite()),
            ("gumbel_tau", self.gumbel_tau, "(0, inf)", self.gumbel_tau > 0.0 && self.gumbel_tau.is_finite()),
            ("logit_reg", self.logit_reg, "[0, inf)", self.logit_reg >= 0.0 && self.logit_reg.is_finite()),
            ("lr_final", self.lr_final, "(0, 1]", self.lr_final > 0.0 && self.lr_final <= 1.0),
        ] {
            if !ok {
                return Err(TrainConfigError::OutOfRange { field, range, value });
            }
        }
        for (field, limit, value) in [
            ("hidden", MAX_HIDDEN, self.hidden),
            ("batch", MAX_BATCH, self.batch),
            ("n_envs", MAX_ENVS, self.n_envs),
        ] {
            if value > limit {
                return Err(TrainConfigError::TooLarge { field, limit, value });
            }
        }
        if self.buffer < self.batch {
            return Err(TrainConfigError::BufferTooSmall { buffer: self.buffer, batch: self.batch });
        }
        if self.warmup > self.buffer {
            return Err(TrainConfigError::WarmupBeyondBuffer { warmup: self.warmup, buffer: self.buffer });
        }
        if self.exploit_starts == 0 || self.exploit_starts > 100_000 {
            return Err(TrainConfigError::Between {
                field: "exploit_starts",
                low: 1,
                high: 100_000,
                value: self.exploit_starts,
            });
        }
        // The league's settings are checked whether or not it is enabled: a value that breaks
        // its rule is a mistake either way.
        let l = &self.league;
        {
            for (side, w) in [("evaders", &l.evaders), ("pursuers", &l.pursuers)] {
                if w.as_array().iter().any(|&x| !(x.is_finite() && x >= 0.0))
                    || w.as_array().iter().sum::<f64>() <= 0.0
                {
                    return Err(TrainConfigError::BadWeights(side));
                }
            }
            for (name, v) in [
                ("league.snapshot_every", l.snapshot_every),
                ("league.best_response_every", l.best_response_every),
            ] {
                if v == 0 {
                    return Err(TrainConfigError::Zero(name));
                }
            }
            if !(0.0..=1.0).contains(&l.epsilon) {
                return Err(TrainConfigError::OutOfRange {
                    field: "league.epsilon",
                    range: "[0, 1]",
                    value: l.epsilon as f32,
                });
            }
            if !(l.teacher.is_finite() && l.teacher >= 0.0) {
                return Err(TrainConfigError::OutOfRange {
                    field: "league.teacher",
                    range: "[0, inf)",
                    value: l.teacher,
                });
            }
            if l.teacher_states > 1 << 20 {
                return Err(TrainConfigError::TooLarge {
                    field: "league.teacher_states",
                    limit: 1 << 20,
                    value: l.teacher_states,
                });
            }
            l.learned_br.validate().map_err(TrainConfigError::LearnedBr)?;
            if l.learned_br.seconds.is_some() {
                return Err(TrainConfigError::LearnedBr(
                    "learned_br.seconds: the league's best responses train to an episode budget (a time cap would make training depend on the machine); give learned_br.episodes".into(),
                ));
            }
            if l.snapshots == 0 || l.snapshots > crate::league::MAX_SNAPSHOTS {
                return Err(TrainConfigError::Between {
                    field: "league.snapshots",
                    low: 1,
                    high: crate::league::MAX_SNAPSHOTS,
                    value: l.snapshots,
                });
            }
        }
        Ok(())
    }

    /// Checks every rule, that the exact solver can serve what asks for it (the league's
    /// exact opponents and teacher, the exploitability measured during training), and that
    /// everything training holds at once for `game` fits the memory budget
    /// ([`pursuit_io::limits`]): the trainer, and with the solver its solution, the teacher's
    /// tables and batch, the league's two best responses and the two the measurement
    /// tabulates beside them.
    pub fn check_for(&self, game: &pursuit_env::Game) -> Result<(), TrainConfigError> {
        self.check()?;
        let l = &self.league;
        let league_solves = l.enabled && l.needs_solver(game);
        if league_solves {
            pursuit_solver::best_response::BestResponseEvader::check_size(game)
                .map_err(|e| TrainConfigError::NeedsSolver(e.to_string()))?;
            let most = pursuit_solver::players::most_pursuers_in_a_joint_set(game.dims());
            if l.teacher > 0.0 && game.n_pursuers() > most {
                return Err(TrainConfigError::NeedsSolver(format!(
                    "its teacher takes at most {most} pursuers in {}-D (game.n_pursuers is {})",
                    game.dims(),
                    game.n_pursuers()
                )));
            }
        }
        if self.exploit_every > 0 {
            pursuit_solver::best_response::BestResponseEvader::check_size(game)
                .map_err(|e| TrainConfigError::ExploitNeedsSolver(e.to_string()))?;
        }
        let what = format!(
            "training with train.buffer = {}, train.hidden = {}, train.batch = {} on this game",
            self.buffer, self.hidden, self.batch
        );
        let hint = if league_solves || self.exploit_every > 0 {
            "lower train.buffer, train.hidden, train.batch or train.league.teacher_states, or train a smaller game"
        } else {
            "lower train.buffer, train.hidden or train.batch"
        };
        pursuit_io::limits::check_memory_parts(&what, &self.memory_parts(game), hint)?;
        Ok(())
    }

    /// What training holds at once for `game`, estimated from above, part by part.
    pub fn memory_parts(&self, game: &pursuit_env::Game) -> Vec<pursuit_io::limits::Part> {
        use pursuit_io::limits::Part;
        use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
        let mut parts = vec![Part::new("the trainer", self.memory_bytes(game))];
        let l = &self.league;
        let league_solves = l.enabled && l.needs_solver(game);
        if league_solves || self.exploit_every > 0 {
            let solution = pursuit_solver::Space::estimate_bytes(game);
            parts.push(Part::new("the exact solution", solution));
            // Each best response of each side: the league keeps two, and a measurement of
            // exploitability tabulates two more beside them.
            let brs = BestResponseEvader::estimate_bytes(game)
                .saturating_add(BestResponsePursuers::estimate_bytes(game));
            let sets = u64::from(league_solves) + u64::from(self.exploit_every > 0);
            parts.push(Part::new("the best responses", brs.saturating_mul(sets)));
        }
        if l.enabled && l.uses_learned_oracle(game) {
            let bytes = [pursuit_env::Side::Evader, pursuit_env::Side::Pursuers]
                .map(|side| l.learned_br.memory_bytes(game, side));
            parts.push(Part::new(
                "the learned oracle's two learners (train.league.learned_br.buffer)",
                bytes[0].saturating_add(bytes[1]),
            ));
        }
        if l.enabled && l.teacher > 0.0 {
            parts.push(Part::new("the teacher's tables", crate::teacher::memory_bytes(game)));
            parts.push(Part::new(
                "the teacher's batch (train.league.teacher_states)",
                self.teacher_batch_bytes(game),
            ));
        }
        parts
    }

    /// The teacher's part of one update, from above: every row's sets, every agent's
    /// probabilities and observations, and the forward pass of every actor over the batch and
    /// the teacher's states.
    fn teacher_batch_bytes(&self, game: &pursuit_env::Game) -> u64 {
        let (n, od) = (game.n_agents() as u64, game.obs_dim() as u64);
        let rows = (self.batch as u64).saturating_add(self.league.teacher_states as u64);
        let actions = game.n_moves() as u64;
        let h = self.hidden as u64;
        // Sets (u128 + u16), probabilities [rows, n, actions] f32, observations [extra, n, od] f32 and
        // the per-agent input copy, and each actor's activations (two hidden layers and its
        // logits, f32) on all rows.
        let per_row = 18 + 4 * n * actions + 8 * n * od + 4 * n * (2 * h + 2 * actions);
        rows.saturating_mul(per_row)
    }

    /// An estimate (from above) of the bytes the training state takes for `game`: the replay
    /// buffer, every network with its target, Adam moments and gradients, and the update's
    /// work space.
    pub fn memory_bytes(&self, game: &pursuit_env::Game) -> u64 {
        let (n, od, sd) = (game.n_agents() as u64, game.obs_dim() as u64, game.state_dim() as u64);
        let (h, b, buf) = (self.hidden as u64, self.batch as u64, self.buffer as u64);
        let actions = game.n_moves() as u64;
        let critic_in = sd + actions * n;
        // Transition: state and next state (f32), a reward per agent (f32), done (f32), an
        // action index per agent (u8).
        let replay = buf.saturating_mul(4 * (2 * sd + n + 1) + n);
        let actor = od * h + h + h * h + h + h * actions + actions;
        let critic = critic_in * h + h + h * h + h + h + 1;
        // Weights, target, two Adam moments, gradients of two row blocks, a spare copy.
        let params = n.saturating_mul((actor + critic).saturating_mul(7 * 4));
        // Activations and deltas of every layer for the critic, its target and the actors on
        // a batch, twice over for the row blocks; and the batch itself.
        let layers = critic_in + 2 * h + 1 + od + 2 * h + actions;
        let work = n.saturating_mul(b.saturating_mul(layers * 2 * 4 * 4));
        let batch = b.saturating_mul(4 * (2 * sd + 2 * actions * n + n + 1));
        let envs = (self.n_envs as u64).saturating_mul(4 * (sd + 4 * n) + 64);
        replay.saturating_add(params).saturating_add(work).saturating_add(batch).saturating_add(envs)
    }
}

impl pursuit_env::Rules for TrainConfig {
    type Error = TrainConfigError;

    fn check(&self) -> Result<(), TrainConfigError> {
        TrainConfig::check(self)
    }
}
