//! League training: the opponents a learner meets besides the other side's learner.
//!
//! At the start of each episode, one side is chosen (each with probability 1/2) and its
//! opponent is drawn from that side's weights ([`LeagueConfig`]): the other side's learner
//! (both learners then play, as in plain self-play), a frozen snapshot of it, the random or
//! greedy player, the exact optimal player, or the best response to this side's current
//! greedy (argmax) policy. Snapshots are taken every `snapshot_every` episodes (the oldest is
//! replaced once `snapshots` are kept); the best responses are recomputed every
//! `best_response_every` episodes, and games in progress go on against the new ones.
//!
//! The best responses are the exact ones (tabulated by the solver) wherever the solver can
//! tabulate the game, and learned elsewhere (`train.league.oracle`): open boundaries, boards
//! past the memory budget. The learned oracle is PSRO's (Lanctot et al. 2017): at each
//! recomputation, each side's best response is a DQN ([`crate::learned_br`]) trained for
//! `train.league.learned_br.episodes` episodes against the other side's current greedy policy,
//! warm-started from the Q-network of the last one (the opponent moved a little; its answer
//! needs a little more training, not a fresh start). The two sides train side by side, each on
//! its own thread, each from a seed the league draws from its stream: the bytes do not depend
//! on the threads. A checkpoint keeps both Q-networks, so that a resumed run plays and
//! warm-starts from the same ones.
//!
//! A fixed opponent's move for the next round is decided when a transition is stored (and then
//! played), so the replay can hold it: the critics' targets use the action the opponent actually
//! takes at `s'`, not a learner's target actor ([`crate::replay::Replay::next_fixed`]).
//!
//! Everything is a function of the run's seed (the league's own random stream), and the whole
//! league is saved in a checkpoint: snapshots, the actors the best responses answer (the tables
//! are recomputed from them), every game's matchup and decided moves.
//!
//! The league is the trainer's first hook ([`Opponents`]): who plays each game's sides. Plain
//! self-play, the paper's, is [`SelfPlay`]: both learners in every game. An opponent the league
//! cannot build (the exact solver failed, a best response could not be tabulated) is an error,
//! never a game in which the learner silently plays both sides.

use crate::config::LeagueConfig;
use crate::learned_br::{BrConfig, BrError, BrLearner, LearnedBestResponse};
use crate::mlp::Mlp;
use crate::player::LearnedPlayer;
use pursuit_env::players::{GreedyEvader, GreedyPursuers, RandomPlayer};
use pursuit_env::seed::GameRng;
use pursuit_env::{Game, Move, Policy, Side, State};
use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
use pursuit_solver::players::{OptimalEvader, OptimalPursuers};
use pursuit_solver::{Solution, SolveError};
use rand::Rng;
use std::sync::Arc;
use thiserror::Error;

/// The most snapshots a league keeps: a snapshot's opponent code is one byte,
/// `16 + k` ([`Opponent::code`]).
pub const MAX_SNAPSHOTS: usize = u8::MAX as usize - 15;

/// Why the league could not build an opponent it needs.
#[derive(Debug, Error)]
pub enum LeagueError {
    /// The exact solver, or a best response, failed.
    #[error("the league's {what}: {source}")]
    Solver {
        /// What was being built.
        what: &'static str,
        /// Why it failed.
        source: SolveError,
    },
    /// A learned best response could not be trained.
    #[error("the league's learned best response of the {side}: {source}")]
    Learned {
        /// The side that answers.
        side: Side,
        /// Why it failed.
        source: BrError,
    },
}

/// The trainer's first hook: who plays each game's sides. The trainer (Algorithm 1) asks it,
/// for every game and round, which moves the learners' actors play and which a fixed opponent
/// plays instead; [`SelfPlay`] (the paper's) lets both learners play every game, [`League`]
/// draws an opponent for one side per episode.
pub trait Opponents {
    /// Who plays game `env`'s current episode.
    fn matchup(&self, env: usize) -> Matchup;
    /// The learner's move in game `env`: from its actor's `logits`, or the move `sampled`
    /// from them (Gumbel-max, Algorithm 1's exploration).
    fn learner_move(&mut self, env: usize, logits: &[f32], sampled: u8) -> u8;
    /// Puts the moves of game `env`'s fixed side in `state` into `moves` (one entry per agent;
    /// those of its agents are replaced).
    fn fixed_moves(&mut self, game: &Game, env: usize, state: &State, moves: &mut [u8]);
    /// After a round of game `env` that did not end: the fixed side's moves for the next round,
    /// decided now for the critics' targets, into `next` (one entry per agent; the learners'
    /// stay [`crate::replay::NEXT_LEARNER`]).
    fn decide_next(&mut self, game: &Game, env: usize, state: &State, next: &mut [u8]);
    /// Game `env` ended: who plays its next episode.
    fn new_episode(&mut self, env: usize);
    /// After every round, with the episodes trained so far and the learners' current actors.
    fn after_round(
        &mut self,
        game: &Game,
        episodes: u64,
        actors: &dyn Fn() -> Vec<Mlp>,
    ) -> Result<(), LeagueError>;
}

/// Plain self-play (the paper's): both learners in every game, each sampling its policy.
pub struct SelfPlay;

impl Opponents for SelfPlay {
    fn matchup(&self, _env: usize) -> Matchup {
        Matchup::LEARNERS
    }

    fn learner_move(&mut self, _env: usize, _logits: &[f32], sampled: u8) -> u8 {
        sampled
    }

    fn fixed_moves(&mut self, _game: &Game, _env: usize, _state: &State, _moves: &mut [u8]) {}

    fn decide_next(&mut self, _game: &Game, _env: usize, _state: &State, _next: &mut [u8]) {}

    fn new_episode(&mut self, _env: usize) {}

    fn after_round(
        &mut self,
        _game: &Game,
        _episodes: u64,
        _actors: &dyn Fn() -> Vec<Mlp>,
    ) -> Result<(), LeagueError> {
        Ok(())
    }
}

/// A kind of opponent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Opponent {
    /// The other side's learner.
    Learner,
    /// Snapshot `k` of the other side's learner.
    Snapshot(usize),
    /// The random player.
    Random,
    /// The greedy player.
    Greedy,
    /// The exact optimal player.
    Optimal,
    /// The best response to the learner (exact or learned: `train.league.oracle`).
    BestResponse,
}

impl Opponent {
    /// A one-byte code (for checkpoints): 0 learner, 1 random, 2 greedy, 3 optimal, 4 best
    /// response, 16 + k snapshot `k` (`k` below [`MAX_SNAPSHOTS`], as `train.league.snapshots`
    /// is checked to be).
    pub fn code(self) -> u8 {
        match self {
            Opponent::Learner => 0,
            Opponent::Random => 1,
            Opponent::Greedy => 2,
            Opponent::Optimal => 3,
            Opponent::BestResponse => 4,
            Opponent::Snapshot(k) => u8::try_from(16 + k).expect("a snapshot index below MAX_SNAPSHOTS"),
        }
    }

    /// The opponent of a code written by [`Opponent::code`].
    pub fn from_code(c: u8) -> Option<Self> {
        Some(match c {
            0 => Opponent::Learner,
            1 => Opponent::Random,
            2 => Opponent::Greedy,
            3 => Opponent::Optimal,
            4 => Opponent::BestResponse,
            c if c >= 16 => Opponent::Snapshot(usize::from(c - 16)),
            _ => return None,
        })
    }

    /// In words, for the metrics: `learner`, `snapshot`, `random`, `greedy`, `optimal`,
    /// `best-response`.
    pub fn name(self) -> &'static str {
        match self {
            Opponent::Learner => "learner",
            Opponent::Snapshot(_) => "snapshot",
            Opponent::Random => "random",
            Opponent::Greedy => "greedy",
            Opponent::Optimal => "optimal",
            Opponent::BestResponse => "best-response",
        }
    }
}

/// Who plays one game: at most one side is a fixed opponent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Matchup {
    /// The side that a fixed opponent plays, if any.
    pub fixed: Option<Side>,
    /// The opponent (for the fixed side; [`Opponent::Learner`] when none is fixed).
    pub opponent: Opponent,
}

impl Matchup {
    /// Both learners.
    pub const LEARNERS: Matchup = Matchup { fixed: None, opponent: Opponent::Learner };

    /// `learner`, or e.g. `evader:best-response` (the side the opponent plays).
    pub fn describe(&self) -> String {
        match self.fixed {
            None => "learner".into(),
            Some(side) => format!("{side}:{}", self.opponent.name()),
        }
    }
}

/// The league's state (see the [module docs](self)).
pub struct League {
    /// Its settings.
    pub config: LeagueConfig,
    solution: Option<Arc<Solution>>,
    optimal_pursuers: Option<OptimalPursuers>,
    optimal_evader: Option<OptimalEvader>,
    /// Frozen copies of every learner's actor, oldest first (a ring of `config.snapshots`).
    pub snapshots: Vec<Arc<Vec<Mlp>>>,
    /// The actors the current best responses answer.
    pub best_response_of: Option<Arc<Vec<Mlp>>>,
    /// Whether the best responses are the exact ones (else learned, when weighted).
    exact_oracle: bool,
    /// With the learned oracle: the Q-networks of the current best responses, the evader's
    /// and the pursuers' (what they play, and the next ones' warm start).
    pub learned_q: Option<[Arc<Mlp>; 2]>,
    br_evader: Option<Box<dyn Policy>>,
    br_pursuers: Option<Box<dyn Policy>>,
    /// The league's random stream (matchups and the random player).
    pub rng: GameRng,
    /// Per game in progress, its matchup.
    pub matchups: Vec<Matchup>,
    /// Per game in progress, the fixed side's moves decided for the next round.
    pub pending: Vec<Option<Vec<Move>>>,
    players: Vec<Option<Box<dyn Policy>>>,
    /// The episode count at which the next snapshot is taken.
    pub next_snapshot: u64,
    /// The episode count at which the best responses are next recomputed.
    pub next_best_response: u64,
}

impl League {
    /// A league for `n_envs` games of `game`, every game between the learners until the first
    /// draws. A game that needs the exact solver (an optimal or best-response opponent with a
    /// weight, or the teacher) is solved here, and a failure is an error; one that does not is
    /// solved when it can be, for nothing.
    pub fn new(game: &Game, config: LeagueConfig, n_envs: usize, rng: GameRng) -> Result<Self, LeagueError> {
        let solution = if config.needs_solver(game) {
            let s = pursuit_solver::solve(game)
                .map_err(|source| LeagueError::Solver { what: "exact solution", source })?;
            Some(Arc::new(s))
        } else {
            None
        };
        let optimal_pursuers = solution.as_ref().map(|s| OptimalPursuers::new(Arc::clone(s)));
        let optimal_evader = solution.as_ref().map(|s| OptimalEvader::new(game, Arc::clone(s)));
        Ok(Self {
            next_snapshot: config.snapshot_every,
            next_best_response: 0,
            exact_oracle: !config.uses_learned_oracle(game),
            learned_q: None,
            config,
            solution,
            optimal_pursuers,
            optimal_evader,
            snapshots: Vec::new(),
            best_response_of: None,
            br_evader: None,
            br_pursuers: None,
            rng,
            matchups: vec![Matchup::LEARNERS; n_envs],
            pending: vec![None; n_envs],
            players: (0..n_envs).map(|_| None).collect(),
        })
    }

    /// The exact solution, when the game has one.
    pub fn solution(&self) -> Option<&Arc<Solution>> {
        self.solution.as_ref()
    }

    /// The optimal evader (fixed ties), when the game has the exact solution.
    pub fn optimal_evader(&self) -> Option<&OptimalEvader> {
        self.optimal_evader.as_ref()
    }

    /// Takes a snapshot and recomputes the best responses when their episode counts are
    /// reached; `actors` gives the learners' current actors.
    pub fn maintain(
        &mut self,
        game: &Game,
        episodes: u64,
        actors: impl Fn() -> Vec<Mlp>,
    ) -> Result<(), LeagueError> {
        if episodes >= self.next_snapshot {
            let copy = Arc::new(actors());
            if self.snapshots.len() < self.config.snapshots {
                self.snapshots.push(copy);
            } else {
                let k =
                    ((self.next_snapshot / self.config.snapshot_every - 1) as usize) % self.config.snapshots;
                self.snapshots[k] = copy;
            }
            self.next_snapshot = (episodes / self.config.snapshot_every + 1) * self.config.snapshot_every;
            self.refresh_players(game);
        }
        if episodes >= self.next_best_response {
            self.set_best_responses(game, Arc::new(actors()))?;
            self.next_best_response =
                (episodes / self.config.best_response_every + 1) * self.config.best_response_every;
        }
        Ok(())
    }

    /// Recomputes the best responses to the greedy policies of `actors`: tabulated when the
    /// league has the exact solution, trained by the learned oracle when it uses one (warm
    /// from the last ones); a best response that fails is an error.
    pub fn set_best_responses(&mut self, game: &Game, actors: Arc<Vec<Mlp>>) -> Result<(), LeagueError> {
        let p = LearnedPlayer::new("learner".into(), Side::Pursuers, Arc::clone(&actors));
        let e = LearnedPlayer::new("learner".into(), Side::Evader, Arc::clone(&actors));
        if self.exact_oracle {
            if self.solution.is_some() {
                let failed = |source| LeagueError::Solver { what: "best response", source };
                self.br_evader = Some(Box::new(BestResponseEvader::new(game, &p).map_err(failed)?));
                self.br_pursuers = Some(Box::new(BestResponsePursuers::new(game, &e).map_err(failed)?));
            }
        } else {
            // Each side's seed from the league's stream, mixed with the settings' own.
            let base = &self.config.learned_br;
            let seeded =
                |rng: &mut GameRng| BrConfig { seed: rng.random::<u64>() ^ base.seed, ..base.clone() };
            let configs = [seeded(&mut self.rng), seeded(&mut self.rng)];
            let warm = self.learned_q.clone();
            let learn = |k: usize, side: Side, opponent: &LearnedPlayer| {
                let failed = |source| LeagueError::Learned { side, source };
                let mut learner = BrLearner::new(game.clone(), side, configs[k].clone()).map_err(failed)?;
                if let Some(q) = &warm {
                    learner.warm_start(&q[k]).map_err(failed)?;
                }
                learner.train_to_budget(opponent);
                Ok::<_, LeagueError>(Arc::new(learner.q().clone()))
            };
            // Side by side on two threads: each learner is deterministic on its own thread.
            let (evader, pursuers) =
                rayon::join(|| learn(0, Side::Evader, &p), || learn(1, Side::Pursuers, &e));
            self.learned_q = Some([evader?, pursuers?]);
            self.learned_players(game, &actors);
        }
        self.best_response_of = Some(actors);
        self.refresh_players(game);
        Ok(())
    }

    /// The learned best responses' players, from their Q-networks and the actors they answer
    /// (which their lookahead, if any, asks).
    fn learned_players(&mut self, game: &Game, actors: &Arc<Vec<Mlp>>) {
        let Some([evader, pursuers]) = self.learned_q.clone() else { return };
        let c = &self.config.learned_br;
        let p = LearnedPlayer::new("learner".into(), Side::Pursuers, Arc::clone(actors));
        let e = LearnedPlayer::new("learner".into(), Side::Evader, Arc::clone(actors));
        let name = "learned best response".to_owned();
        self.br_evader =
            Some(Box::new(LearnedBestResponse::new(name.clone(), Side::Evader, evader, &p, game, c)));
        self.br_pursuers =
            Some(Box::new(LearnedBestResponse::new(name, Side::Pursuers, pursuers, &e, game, c)));
    }

    /// Rebuilds every game's fixed player from its matchup (after the pool changed).
    fn refresh_players(&mut self, _game: &Game) {
        for e in 0..self.matchups.len() {
            self.players[e] = self.player(self.matchups[e]);
        }
    }

    /// Draws the matchup of game `e`'s next episode and builds its fixed player.
    pub fn draw(&mut self, e: usize) {
        let side = if self.rng.random::<bool>() { Side::Pursuers } else { Side::Evader };
        // The learner of `side` meets an opponent from its weights.
        let weights = match side {
            Side::Pursuers => &self.config.evaders,
            Side::Evader => &self.config.pursuers,
        };
        let available = [
            true,
            !self.snapshots.is_empty(),
            true,
            true,
            self.solution.is_some(),
            self.br_evader.is_some() && self.br_pursuers.is_some(),
        ];
        let w: Vec<f64> =
            weights.as_array().iter().zip(available).map(|(&w, ok)| if ok { w } else { 0.0 }).collect();
        let total: f64 = w.iter().sum();
        let mut pick = self.rng.random::<f64>() * total;
        // The kinds with a weight, in order; with none available yet (only snapshots weighted,
        // before the first), the other side's learner.
        let weighted: Vec<usize> = (0..w.len()).filter(|&k| w[k] > 0.0).collect();
        let mut kind = 0;
        for (at, &k) in weighted.iter().enumerate() {
            kind = k;
            if pick < w[k] || at + 1 == weighted.len() {
                break;
            }
            pick -= w[k];
        }
        let opponent = match kind {
            0 => Opponent::Learner,
            1 => Opponent::Snapshot(self.rng.random_range(0..self.snapshots.len())),
            2 => Opponent::Random,
            3 => Opponent::Greedy,
            4 => Opponent::Optimal,
            _ => Opponent::BestResponse,
        };
        let other = match side {
            Side::Pursuers => Side::Evader,
            Side::Evader => Side::Pursuers,
        };
        let fixed = (opponent != Opponent::Learner).then_some(other);
        self.matchups[e] = Matchup { fixed, opponent };
        self.pending[e] = None;
        self.players[e] = self.player(self.matchups[e]);
    }

    /// The fixed player of a matchup, if any.
    fn player(&self, m: Matchup) -> Option<Box<dyn Policy>> {
        let side = m.fixed?;
        Some(match (m.opponent, side) {
            (Opponent::Learner, _) => return None,
            (Opponent::Snapshot(k), side) => {
                Box::new(LearnedPlayer::new("snapshot".into(), side, Arc::clone(&self.snapshots[k])))
            }
            (Opponent::Random, side) => Box::new(RandomPlayer::new(side)),
            (Opponent::Greedy, Side::Pursuers) => Box::new(GreedyPursuers),
            (Opponent::Greedy, Side::Evader) => Box::new(GreedyEvader),
            (Opponent::Optimal, Side::Pursuers) => Box::new(self.optimal_pursuers.clone()?),
            (Opponent::Optimal, Side::Evader) => Box::new(self.optimal_evader.clone()?),
            (Opponent::BestResponse, Side::Pursuers) => self.br_pursuers.as_ref()?.fresh(),
            (Opponent::BestResponse, Side::Evader) => self.br_evader.as_ref()?.fresh(),
        })
    }

    /// The fixed side's moves in `state` of game `e` (one with a fixed side; its player was
    /// built when the matchup was drawn).
    fn decide(&mut self, game: &Game, e: usize, state: &State) -> Vec<Move> {
        let side = self.matchups[e].fixed.expect("a game with a fixed side");
        let player = self.players[e].as_mut().expect("a drawn opponent is built (its kind was available)");
        let mut moves = vec![Move::Stay; side.agents(game).len()];
        player.act(game, state, &mut self.rng, &mut moves);
        moves
    }

    /// A learner's move against a league opponent: the argmax of its `logits`, or with
    /// probability `epsilon` a uniformly random move.
    pub fn greedy_move(&mut self, logits: &[f32]) -> u8 {
        if self.config.epsilon > 0.0 && self.rng.random::<f64>() < self.config.epsilon {
            self.rng.random_range(0..logits.len()) as u8
        } else {
            crate::gumbel::argmax(logits) as u8
        }
    }

    /// The first game whose matchup names a fixed side without a player for it (a damaged
    /// checkpoint's: a learner as the fixed opponent, a best response with no actors to
    /// answer, an optimal player without the solution), if there is one.
    pub fn unplayable(&self) -> Option<usize> {
        (0..self.matchups.len()).find(|&e| self.matchups[e].fixed.is_some() != self.players[e].is_some())
    }

    /// Restores the players after a checkpoint's matchups and pool were loaded: the exact
    /// best responses tabulated again from the actors they answer, the learned ones from
    /// their saved Q-networks ([`League::learned_q`]; trained again, they would not be the
    /// same).
    pub fn restore(&mut self, game: &Game) -> Result<(), LeagueError> {
        if let Some(actors) = self.best_response_of.clone() {
            if self.exact_oracle {
                self.set_best_responses(game, actors)?;
            } else {
                self.learned_players(game, &actors);
            }
        }
        self.refresh_players(game);
        Ok(())
    }

    /// Whether the best responses are learned ([`League::learned_q`] then holds their
    /// networks once the first are trained).
    pub fn learned_oracle(&self) -> bool {
        !self.exact_oracle
    }
}

impl Opponents for League {
    fn matchup(&self, env: usize) -> Matchup {
        self.matchups[env]
    }

    /// Against a league opponent the learner plays its greedy policy (the one the best
    /// responses answer, and the one tested), a random move with probability epsilon; between
    /// the learners both sample, as in plain self-play.
    fn learner_move(&mut self, env: usize, logits: &[f32], sampled: u8) -> u8 {
        if self.matchups[env].fixed.is_some() { self.greedy_move(logits) } else { sampled }
    }

    /// The moves decided when the last transition was stored, or decided now.
    fn fixed_moves(&mut self, game: &Game, env: usize, state: &State, moves: &mut [u8]) {
        let Some(side) = self.matchups[env].fixed else { return };
        let fixed = match self.pending[env].take() {
            Some(m) => m,
            None => self.decide(game, env, state),
        };
        for (agent, m) in side.agents(game).zip(fixed) {
            moves[agent] = m.index() as u8;
        }
    }

    fn decide_next(&mut self, game: &Game, env: usize, state: &State, next: &mut [u8]) {
        let Some(side) = self.matchups[env].fixed else { return };
        let moves = self.decide(game, env, state);
        for (agent, m) in side.agents(game).zip(&moves) {
            next[agent] = m.index() as u8;
        }
        self.pending[env] = Some(moves);
    }

    fn new_episode(&mut self, env: usize) {
        self.draw(env);
    }

    fn after_round(
        &mut self,
        game: &Game,
        episodes: u64,
        actors: &dyn Fn() -> Vec<Mlp>,
    ) -> Result<(), LeagueError> {
        self.maintain(game, episodes, actors)
    }
}
