//! The MADDPG trainer (Algorithm 1): many games stepped together with batched actor inference,
//! transitions into the replay buffer, and every `update_every` environment steps one update
//! of every agent, the agents spread over the cores. Every random stream derives from one
//! seed, and each agent's update depends only on the shared batch and its own stream, so the
//! result does not depend on the thread count.
//!
//! Training beyond the paper plugs in at two hooks, and nowhere else: who plays each game's
//! sides ([`crate::league::Opponents`]: [`SelfPlay`], the paper's, or the [`League`]), and a
//! term added to every actor's loss ([`crate::agent::ActorTerm`]: the exact solver's teaching,
//! [`Teacher`]). [`Trainer::step`] and [`Trainer::update`] read as Algorithm 1 with those calls.

use crate::agent::{ActorTerm, Agent, Batch, UpdateStats};
use crate::config::{TrainConfig, TrainConfigError};
use crate::gumbel;
use crate::league::{League, LeagueError, Matchup, Opponents, SelfPlay};
use crate::replay::{NEXT_LEARNER, Replay};
use crate::streams;
use crate::teacher::{Teacher, TeacherBatch};
use pursuit_env::Valid;
use pursuit_env::seed::{GameRng, stream_rng_id};
use pursuit_env::{Game, Move, State};
use rayon::prelude::*;

/// How one training game went.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// Rounds played.
    pub steps: u32,
    /// Whether the evader was captured.
    pub captured: bool,
    /// Undiscounted return of each agent.
    pub returns: Vec<f32>,
    /// Who played (both learners, unless a league opponent played one side).
    pub matchup: Matchup,
}

/// Where a trainer's time went, in seconds (wall time, so not part of a checkpoint).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// Playing the games: the actors' inference, the rules, the replay.
    pub games: f64,
    /// The updates of the networks (Algorithm 1's inner loop).
    pub updates: f64,
    /// The league: snapshots and the best responses (tabulated, or trained by the learned oracle).
    pub league: f64,
    /// Measuring exploitability (`train.exploit_every`).
    pub exploitability: f64,
}

/// What one [`Trainer::step`] did.
#[derive(Clone, Debug)]
pub struct Round {
    /// The games that ended in this round, in environment order.
    pub episodes: Vec<Episode>,
    /// Every agent's losses, if an update ran (the last one, if several did).
    pub update: Option<Vec<UpdateStats>>,
}

/// The whole training state.
pub struct Trainer {
    /// The game.
    pub game: Game,
    /// Hyperparameters, checked.
    pub config: Valid<TrainConfig>,
    /// One agent per player: pursuers, then the evader.
    pub agents: Vec<Agent>,
    pub(crate) replay: Replay,
    pub(crate) envs: Vec<State>,
    pub(crate) returns: Vec<Vec<f32>>,
    pub(crate) env_rng: GameRng,
    pub(crate) sample_rng: GameRng,
    /// The stream of the teacher's uniformly drawn states.
    pub(crate) teacher_rng: GameRng,
    pub(crate) since_update: usize,
    /// Environment steps taken (summed over the games).
    pub env_steps: u64,
    /// Updates made.
    pub updates: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// The league of opponents, in league training (the first hook; `None`: self-play).
    pub league: Option<League>,
    /// The exact solver as a teacher, in league training with `train.league.teacher` above 0
    /// (the second hook).
    pub teacher: Option<Teacher>,
    /// The teacher's part of the last update.
    term: TeacherBatch,
    /// Where the time went since this trainer was made or loaded.
    pub timing: Timing,
    idx: Vec<usize>,
    batch: Batch,
    obs: Vec<f32>,
    states: Vec<f32>,
    next: Vec<f32>,
    noise: Vec<f32>,
}

impl Trainer {
    /// A trainer with fresh agents, every stream from `seed`.
    pub fn new(game: Game, config: TrainConfig, seed: u64) -> Result<Self, TrainConfigError> {
        let mut t = Self::build(game, config, seed)?;
        if let Some(league) = &mut t.league {
            // The first best responses answer the initial actors; then every game draws.
            let agents = &t.agents;
            let t0 = std::time::Instant::now();
            league
                .maintain(&t.game, 0, || agents.iter().map(|a| a.actor.clone()).collect())
                .map_err(|e| TrainConfigError::League(e.to_string()))?;
            t.timing.league += t0.elapsed().as_secs_f64();
            for e in 0..t.envs.len() {
                league.draw(e);
            }
        }
        Ok(t)
    }

    /// The trainer of [`Trainer::new`] before its league (if any) has drawn anything: what a
    /// checkpoint is loaded into.
    pub(crate) fn build(game: Game, config: TrainConfig, seed: u64) -> Result<Self, TrainConfigError> {
        config.check_for(&game)?;
        let config = Valid::new(config)?;
        let n = game.n_agents();
        let (od, sd, na) = (game.obs_dim(), game.state_dim(), game.n_moves());
        let mut init = stream_rng_id(seed, streams::INIT);
        let agents = (0..n)
            .map(|i| {
                Agent::new(
                    od,
                    na,
                    sd + na * n,
                    &config,
                    &mut init,
                    stream_rng_id(seed, streams::AGENT + i as u64),
                )
            })
            .collect();
        let mut env_rng = stream_rng_id(seed, streams::ENVS);
        let envs: Vec<State> = (0..config.n_envs).map(|_| game.reset(&mut env_rng)).collect();
        let league = match config.league.enabled {
            true => Some(
                League::new(
                    &game,
                    config.league.clone(),
                    config.n_envs,
                    stream_rng_id(seed, streams::LEAGUE),
                )
                .map_err(|e| TrainConfigError::League(e.to_string()))?,
            ),
            false => None,
        };
        // The teacher's tables from the league's own optimal evader (built once for both).
        let teacher = league
            .as_ref()
            .and_then(League::optimal_evader)
            .filter(|_| {
                config.league.teacher > 0.0
                    && game.n_pursuers() <= pursuit_solver::players::most_pursuers_in_a_joint_set(game.dims())
            })
            .map(|evader| Teacher::of_evader(&game, evader));
        let mut replay = if league.is_some() {
            Replay::with_fixed_opponents(config.buffer, sd, n)
        } else {
            Replay::new(config.buffer, sd, n)
        };
        if teacher.is_some() {
            replay.keep_codes();
        }
        Ok(Self {
            replay,
            league,
            teacher,
            term: TeacherBatch::default(),
            timing: Timing::default(),
            returns: vec![vec![0.0; n]; config.n_envs],
            envs,
            env_rng,
            sample_rng: stream_rng_id(seed, streams::SAMPLE),
            teacher_rng: stream_rng_id(seed, streams::TEACHER),
            since_update: 0,
            env_steps: 0,
            updates: 0,
            episodes: 0,
            idx: Vec::new(),
            batch: Batch {
                size: 0,
                states: Vec::new(),
                actions: Vec::new(),
                rewards: Vec::new(),
                next_states: Vec::new(),
                next_actions: Vec::new(),
                done: Vec::new(),
            },
            obs: Vec::new(),
            states: vec![0.0; config.n_envs * sd],
            next: vec![0.0; sd],
            noise: vec![0.0; na],
            agents,
            config,
            game,
        })
    }

    /// Plays one round of every game (exploring with a Gumbel-max sample of each actor's
    /// logits), stores the transitions, updates when due. Fails only when the league cannot
    /// build an opponent it needs.
    pub fn step(&mut self) -> Result<Round, LeagueError> {
        let t0 = std::time::Instant::now();
        let (g, n, od, sd) =
            (self.envs.len(), self.game.n_agents(), self.game.obs_dim(), self.game.state_dim());
        let na = self.game.n_moves();
        let opponents: &mut dyn Opponents = match &mut self.league {
            Some(league) => league,
            None => &mut SelfPlay,
        };
        for (e, state) in self.envs.iter().enumerate() {
            self.game.observe_all(&state.positions, &mut self.states[e * sd..(e + 1) * sd]);
        }
        // Batched inference: each actor on its observation from every game, [g, od] -> [g, actions].
        let mut moves = vec![0u8; g * n];
        for (i, agent) in self.agents.iter_mut().enumerate() {
            self.obs.clear();
            for e in 0..g {
                self.obs.extend_from_slice(&self.states[e * sd + i * od..e * sd + (i + 1) * od]);
            }
            let logits = agent.actor.forward(&self.obs, g, &mut agent.ws_rollout);
            for e in 0..g {
                // Gumbel-max: the argmax of logits plus Gumbel noise samples softmax(logits).
                gumbel::gumbel_noise(&mut self.env_rng, &mut self.noise);
                for (g, &l) in self.noise.iter_mut().zip(&logits[e * na..(e + 1) * na]) {
                    *g += l;
                }
                let sampled = gumbel::argmax(&self.noise) as u8;
                moves[e * n + i] = opponents.learner_move(e, &logits[e * na..(e + 1) * na], sampled);
            }
        }
        let mut finished = Vec::new();
        let mut joint = vec![Move::Stay; n];
        let mut rewards = vec![0.0f32; n];
        let mut next_fixed = vec![NEXT_LEARNER; n];
        for e in 0..g {
            // A fixed opponent plays its side instead of the learner.
            opponents.fixed_moves(&self.game, e, &self.envs[e], &mut moves[e * n..(e + 1) * n]);
            for (m, &a) in joint.iter_mut().zip(&moves[e * n..(e + 1) * n]) {
                *m = self.game.move_at(usize::from(a)).expect("an action index of the game's moves");
            }
            let code = self.teacher.as_ref().map(|t| t.code(&self.envs[e].positions));
            let status = self.game.step(&mut self.envs[e], &joint);
            self.game.rewards_into(&self.envs[e], &mut rewards);
            self.game.observe_all(&self.envs[e].positions, &mut self.next);
            // The opponent's next moves are decided now, for the critics' targets.
            next_fixed.fill(NEXT_LEARNER);
            let matchup = opponents.matchup(e);
            if !status.is_done() {
                opponents.decide_next(&self.game, e, &self.envs[e], &mut next_fixed);
            }
            self.replay.push_fixed(
                &self.states[e * sd..(e + 1) * sd],
                &moves[e * n..(e + 1) * n],
                &rewards,
                &self.next,
                status.is_done(),
                Some(&next_fixed),
            );
            if let Some(code) = code {
                self.replay.set_last_code(code);
            }
            for (r, &x) in self.returns[e].iter_mut().zip(&rewards) {
                *r += x;
            }
            self.env_steps += 1;
            self.since_update += 1;
            if status.is_done() {
                finished.push(Episode {
                    steps: self.envs[e].t,
                    captured: matches!(status, pursuit_env::Status::Captured { .. }),
                    returns: std::mem::replace(&mut self.returns[e], vec![0.0; n]),
                    matchup,
                });
                self.episodes += 1;
                self.game.reset_into(&mut self.env_rng, &mut self.envs[e]);
                opponents.new_episode(e);
            }
        }
        let t1 = std::time::Instant::now();
        self.timing.games += (t1 - t0).as_secs_f64();
        let agents = &self.agents;
        opponents
            .after_round(&self.game, self.episodes, &|| agents.iter().map(|a| a.actor.clone()).collect())?;
        let t2 = std::time::Instant::now();
        self.timing.league += (t2 - t1).as_secs_f64();
        // One update per `update_every` environment steps, exactly: a round adds `n_envs` steps,
        // so the remainder carries over. Before the warm-up ends no backlog builds up.
        let mut stats = None;
        if self.replay.len() < self.config.warmup.max(self.config.batch) {
            self.since_update = self.since_update.min(self.config.update_every);
        } else {
            while self.since_update >= self.config.update_every {
                self.since_update -= self.config.update_every;
                stats = Some(self.update());
            }
        }
        self.timing.updates += t2.elapsed().as_secs_f64();
        Ok(Round { episodes: finished, update: stats })
    }

    /// One update of every agent on one sampled batch (Algorithm 1's inner loop).
    pub fn update(&mut self) -> Vec<UpdateStats> {
        if self.config.lr_final < 1.0 {
            // The learning rates fall linearly with the episodes trained.
            let progress = (self.episodes as f64 / self.config.episodes.max(1) as f64).min(1.0) as f32;
            let scale = 1.0 - (1.0 - self.config.lr_final) * progress;
            for a in &mut self.agents {
                a.actor_opt.lr = self.config.lr_actor * scale;
                a.critic_opt.lr = self.config.lr_critic * scale;
            }
        }
        let (n, od, sd, b) =
            (self.game.n_agents(), self.game.obs_dim(), self.game.state_dim(), self.config.batch);
        let na = self.game.n_moves();
        // Sample a random minibatch of S transitions (s, a, r, s') from the replay.
        self.replay.sample(&mut self.sample_rng, b, &mut self.idx);
        let bt = &mut self.batch;
        bt.size = b;
        bt.states.clear();
        bt.next_states.clear();
        bt.rewards.clear();
        bt.done.clear();
        bt.actions.clear();
        bt.actions.resize(b * n * na, 0.0);
        for (r, &k) in self.idx.iter().enumerate() {
            bt.states.extend_from_slice(&self.replay.states[k * sd..(k + 1) * sd]);
            bt.next_states.extend_from_slice(&self.replay.next_states[k * sd..(k + 1) * sd]);
            bt.rewards.extend_from_slice(&self.replay.rewards[k * n..(k + 1) * n]);
            bt.done.push(self.replay.done[k]);
            for j in 0..n {
                bt.actions[r * n * na + j * na + usize::from(self.replay.actions[k * n + j])] = 1.0;
            }
        }
        // The target actors' actions at s' (shared by every agent's target, Eq. 17), the actors
        // in parallel.
        let tau = self.config.gumbel_tau;
        let next_states = &bt.next_states;
        let chosen: Vec<&[f32]> = self
            .agents
            .par_iter_mut()
            .enumerate()
            .map(|(j, agent)| agent.target_actions(j, next_states, b, od, tau)) // [b, actions] each
            .collect();
        bt.next_actions.resize(b * n * na, 0.0);
        for (j, a) in chosen.iter().enumerate() {
            for r in 0..b {
                bt.next_actions[r * n * na + j * na..r * n * na + (j + 1) * na]
                    .copy_from_slice(&a[r * na..(r + 1) * na]);
            }
        }
        // Where a fixed opponent played, the action it takes at s' (one-hot) instead.
        if self.replay.has_fixed_opponents() {
            for (r, &k) in self.idx.iter().enumerate() {
                for j in 0..n {
                    let fixed = self.replay.next_fixed[k * n + j];
                    if fixed != NEXT_LEARNER {
                        let row = &mut bt.next_actions[r * n * na + j * na..r * n * na + (j + 1) * na];
                        row.fill(0.0);
                        row[usize::from(fixed)] = 1.0;
                    }
                }
            }
        }
        // The extra actor term (hook 2): the teacher's sets of these rows and of states of its
        // own, and every actor's probabilities before the update.
        let term: Option<&dyn ActorTerm> = match &self.teacher {
            Some(teacher) => {
                teacher.batch(
                    &self.game,
                    self.config.league.teacher,
                    &self.replay,
                    &self.idx,
                    &self.batch,
                    self.config.league.teacher_states,
                    &mut self.teacher_rng,
                    &mut self.agents,
                    &mut self.term,
                );
                Some(&self.term)
            }
            None => None,
        };
        // Every agent's update (critic, actor, targets: Eqs. 16-19).
        let batch = &self.batch;
        let config = &self.config;
        let stats = self
            .agents
            .par_iter_mut()
            .enumerate()
            .map(|(i, a)| a.update(i, batch, term, od, config))
            .collect();
        self.updates += 1;
        stats
    }
}
