//! One MADDPG agent: its actor and centralised critic, their target copies and optimisers, and
//! the update of Eqs. 16-19 for a sampled batch.
//!
//! The batch is cut into [`CHUNKS`] blocks of rows, each worked by its own task with its own
//! scratch; the blocks' gradients are summed in block order before each optimiser step. The
//! count is fixed rather than the number of threads, so the result is the same on any number
//! of cores. Splitting whole agents over the cores instead leaves one of 2 cores idle for a
//! third of the time with 3 agents (measured on the 3-agent update at batch 1024, 2 threads:
//! 14.6 ms split by agents, 12.9 ms by blocks; 9.4-9.7 ms once the target actors also ran in
//! parallel).

use crate::MAX_ACTIONS;
use crate::adam::{Adam, clip_grad_norm, soft_update};
use crate::config::TrainConfig;
use crate::gumbel;
use crate::mlp::{Mlp, Workspace};
use pursuit_env::Valid;
use pursuit_env::seed::GameRng;
use rayon::prelude::*;

/// Row blocks of a batch worked in parallel within one agent's update.
pub const CHUNKS: usize = 2;

/// The sampled batch every agent learns from, with the target actions already chosen.
pub struct Batch {
    /// Rows.
    pub size: usize,
    /// `[size, state_dim]`: all observations at `t`.
    pub states: Vec<f32>,
    /// `[size, n_agents * 5]`: the one-hot actions taken.
    pub actions: Vec<f32>,
    /// `[size, n_agents]`.
    pub rewards: Vec<f32>,
    /// `[size, state_dim]`: all observations at `t + 1`.
    pub next_states: Vec<f32>,
    /// `[size, n_agents * 5]`: the target actors' one-hot actions at `t + 1`.
    pub next_actions: Vec<f32>,
    /// `[size]`: 1 where the game ended.
    pub done: Vec<f32>,
}

/// A term added to every actor's loss besides Eq. 16: the trainer's hook for an extra actor
/// loss (the exact solver's teaching in league training, [`crate::teacher::TeacherBatch`]).
/// It is taken on the batch's rows (3b of [`Agent::update_with_noise`]) and on rows of its own
/// with no critic (3c).
pub trait ActorTerm: Sync {
    /// The term's weight in the actor's loss.
    fn weight(&self) -> f32;
    /// Adds agent `agent`'s gradient of the term at row `row` (its current `logits`) into
    /// `d_logits`, scaled by `weight / size`; returns the row's loss. Rows `0..batch.size` are
    /// the batch's, the ones after them the term's own, in order.
    fn add_gradient(
        &self,
        agent: usize,
        row: usize,
        logits: &[f32],
        size: usize,
        d_logits: &mut [f32],
    ) -> f32;
    /// The observations of agent `agent` at the term's own rows, `[m, obs_dim]` (empty: none).
    fn own_rows(&self, agent: usize) -> &[f32];
}

/// Losses of one update of one agent.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Mean squared TD error of the critic (Eq. 18).
    pub critic_loss: f32,
    /// `-mean Q` plus the logit regulariser (Eq. 16).
    pub actor_loss: f32,
    /// The extra actor term's loss, weighted ([`ActorTerm`]; the exact solver's teaching), if
    /// there is one.
    pub term_loss: Option<f32>,
}

/// The scratch of one block of rows: activations, gradients and this block's share of a loss.
#[derive(Default)]
struct Block {
    ws_actor: Workspace,
    ws_critic: Workspace,
    ws_target: Workspace,
    g_actor: Vec<f32>,
    g_critic: Vec<f32>,
    target_in: Vec<f32>,
    critic_in: Vec<f32>,
    d_action: Vec<f32>,
    obs: Vec<f32>,
    logits: Vec<f32>,
    soft: Vec<f32>,
    hard: Vec<f32>,
    d_logits: Vec<f32>,
    dq: Vec<f32>,
    loss: f32,
    term_loss: f32,
}

/// One agent's networks, optimisers and scratch buffers.
pub struct Agent {
    /// `pi_i`: observation `[6]` -> action logits `[5]`.
    pub actor: Mlp,
    /// `Q_i`: all observations and all one-hot actions `[33]` -> value `[1]`.
    pub critic: Mlp,
    /// `pi'_i`, the slowly updated copy (Eq. 19).
    pub target_actor: Mlp,
    /// `Q'_i`.
    pub target_critic: Mlp,
    /// Adam for the actor.
    pub actor_opt: Adam,
    /// Adam for the critic.
    pub critic_opt: Adam,
    /// This agent's random stream (Gumbel noise of its target actions and its actor update).
    pub rng: GameRng,
    /// Inference workspace for rollouts and target actions.
    pub ws_rollout: Workspace,
    /// The actor's activations at the extra term's own rows ([`ActorTerm::own_rows`]), when
    /// the term's maker has run them forward with the current weights
    /// ([`Agent::forward_for_term`]); the update's backward pass then starts from them.
    ws_term: Workspace,
    /// How many own rows `ws_term` holds the forward pass of (0: none, or stale).
    term_rows: usize,
    /// The batch size whose rows the blocks' `ws_actor` hold the actor's forward pass of,
    /// made by [`Agent::forward_for_term`] for the coming update (0: none, or stale).
    batch_rows: usize,
    /// Whether the update starts from the forward passes [`Agent::forward_for_term`] made
    /// (true; false only to check that doing so changes no bit).
    pub(crate) reuse_forward: bool,
    blocks: Vec<Block>,
    g_actor: Vec<f32>,
    g_critic: Vec<f32>,
    noise: Vec<f32>,
    target_obs: Vec<f32>,
    target_noise: Vec<f32>,
    target_action: Vec<f32>,
}

/// `[states | actions]` rows `rows` of the batch into `out`, `[rows.len(), state_dim + n * 5]`.
fn critic_input(
    out: &mut Vec<f32>,
    states: &[f32],
    actions: &[f32],
    size: usize,
    rows: std::ops::Range<usize>,
) {
    let (sd, ad) = (states.len() / size, actions.len() / size);
    out.clear();
    for r in rows {
        out.extend_from_slice(&states[r * sd..(r + 1) * sd]);
        out.extend_from_slice(&actions[r * ad..(r + 1) * ad]);
    }
}

/// Sums the blocks' gradients (in block order) into `total`.
fn sum_into(total: &mut [f32], parts: impl Iterator<Item = impl AsRef<[f32]>>) {
    total.fill(0.0);
    for part in parts {
        for (t, &g) in total.iter_mut().zip(part.as_ref()) {
            *t += g;
        }
    }
}

/// The rows of block `k` of a batch of `size`.
fn block_rows(k: usize, size: usize) -> std::ops::Range<usize> {
    k * size / CHUNKS..(k + 1) * size / CHUNKS
}

/// Agent `i`'s observations at `rows` of the batch into `blk.obs`, `[rows.len(), obs_dim]`.
fn block_obs(
    blk: &mut Block,
    batch: &Batch,
    rows: std::ops::Range<usize>,
    sd: usize,
    i: usize,
    obs_dim: usize,
) {
    blk.obs.clear();
    for r in rows {
        blk.obs.extend_from_slice(&batch.states[r * sd + i * obs_dim..r * sd + (i + 1) * obs_dim]);
    }
}

impl Agent {
    /// An agent with fresh networks (`obs_dim -> hidden -> hidden -> actions` actor, five
    /// logits in 2-D and seven in 3-D; `critic_in -> hidden -> hidden -> 1` critic); targets
    /// start as copies.
    pub fn new(
        obs_dim: usize,
        actions: usize,
        critic_in: usize,
        config: &Valid<TrainConfig>,
        init: &mut GameRng,
        rng: GameRng,
    ) -> Self {
        let h = config.hidden;
        let actor = Mlp::new(&[obs_dim, h, h, actions], init);
        let critic = Mlp::new(&[critic_in, h, h, 1], init);
        let blocks = (0..CHUNKS)
            .map(|_| Block {
                g_actor: vec![0.0; actor.n_params()],
                g_critic: vec![0.0; critic.n_params()],
                ..Block::default()
            })
            .collect();
        Self {
            target_actor: actor.clone(),
            target_critic: critic.clone(),
            actor_opt: Adam::new(actor.n_params(), config.lr_actor),
            critic_opt: Adam::new(critic.n_params(), config.lr_critic),
            g_actor: vec![0.0; actor.n_params()],
            g_critic: vec![0.0; critic.n_params()],
            actor,
            critic,
            rng,
            ws_rollout: Workspace::default(),
            ws_term: Workspace::default(),
            term_rows: 0,
            batch_rows: 0,
            reuse_forward: true,
            blocks,
            noise: Vec::new(),
            target_obs: Vec::new(),
            target_noise: Vec::new(),
            target_action: Vec::new(),
        }
    }

    /// The actor's logits at agent `i`'s observations of `batch` and at `own`, the rows an
    /// extra term will pass as its own ([`ActorTerm::own_rows`], `[rows, obs_dim]`), each
    /// passed through `map`: the batch's in order (`[size, ...]`), then the own rows'.
    ///
    /// For the term's maker, just before this agent's [`Agent::update`] on the same batch
    /// (the weights change only there). The forward passes are the update's own (the
    /// batch's, block by block, and the term's rows), so the update does not run them again:
    /// it starts from these activations. The blocks and the own rows are separate tasks, so
    /// three agents share two cores evenly.
    pub fn forward_for_term(
        &mut self,
        i: usize,
        batch: &Batch,
        obs_dim: usize,
        own: &[f32],
        rows: usize,
        map: impl Fn(&[f32]) -> Vec<f32> + Sync,
    ) -> (Vec<f32>, Vec<f32>) {
        let b = batch.size;
        let sd = batch.states.len() / b.max(1);
        if self.reuse_forward {
            (self.term_rows, self.batch_rows) = (rows, b);
        }
        let Agent { actor, blocks, ws_term, .. } = self;
        let actor = &*actor;
        let (parts, own) = rayon::join(
            || {
                blocks
                    .par_iter_mut()
                    .enumerate()
                    .map(|(k, blk)| {
                        let rows = block_rows(k, b);
                        let c = rows.len();
                        block_obs(blk, batch, rows, sd, i, obs_dim);
                        map(actor.forward(&blk.obs, c, &mut blk.ws_actor)) // [c, actions]
                    })
                    .collect::<Vec<_>>()
            },
            || map(actor.forward(own, rows, ws_term)), // [rows, actions]
        );
        (parts.concat(), own)
    }

    /// The target actor's one-hot actions `a'_i` (`[size, actions]`) at the next states of agent `i`
    /// (`next_states` is `[size, state_dim]`), sampled with Gumbel noise from the agent's own
    /// stream (so the agents can do this in parallel).
    pub fn target_actions(
        &mut self,
        i: usize,
        next_states: &[f32],
        size: usize,
        obs_dim: usize,
        tau: f32,
    ) -> &[f32] {
        let na = self.target_actor.outputs();
        self.target_noise.resize(size * na, 0.0);
        gumbel::gumbel_noise(&mut self.rng, &mut self.target_noise);
        let noise = &self.target_noise;
        let sd = next_states.len() / size;
        self.target_obs.clear();
        for r in 0..size {
            self.target_obs.extend_from_slice(&next_states[r * sd + i * obs_dim..r * sd + (i + 1) * obs_dim]); // [size, obs_dim]
        }
        let logits = self.target_actor.forward(&self.target_obs, size, &mut self.ws_rollout); // [size, actions]
        self.target_action.resize(size * na, 0.0);
        let mut soft = [0.0f32; MAX_ACTIONS];
        for r in 0..size {
            let s = r * na..(r + 1) * na;
            gumbel::forward(
                &logits[s.clone()],
                &noise[s.clone()],
                tau,
                &mut soft[..na],
                &mut self.target_action[s],
            );
        }
        &self.target_action
    }

    /// Whether every weight and optimiser moment is finite.
    pub fn is_finite(&self) -> bool {
        [&self.actor.params, &self.critic.params, &self.target_actor.params, &self.target_critic.params]
            .into_iter()
            .chain([&self.actor_opt.m, &self.actor_opt.v, &self.critic_opt.m, &self.critic_opt.v])
            .all(|p| p.iter().all(|v| v.is_finite()))
    }

    /// The MADDPG update of agent `i` (Algorithm 1, inner loop), with the Gumbel noise of its
    /// actor's action drawn from the agent's own stream, and `term` added to its actor's loss.
    pub fn update(
        &mut self,
        i: usize,
        batch: &Batch,
        term: Option<&dyn ActorTerm>,
        obs_dim: usize,
        config: &TrainConfig,
    ) -> UpdateStats {
        let mut noise = std::mem::take(&mut self.noise);
        noise.resize(batch.size * self.actor.outputs(), 0.0);
        gumbel::gumbel_noise(&mut self.rng, &mut noise);
        let stats = self.update_with_noise(i, batch, term, obs_dim, config, &noise);
        self.noise = noise;
        stats
    }

    /// The update of [`Agent::update`] with the Gumbel noise given (`[size, actions]`), in the
    /// paper's order.
    pub fn update_with_noise(
        &mut self,
        i: usize,
        batch: &Batch,
        term: Option<&dyn ActorTerm>,
        obs_dim: usize,
        config: &TrainConfig,
        noise: &[f32],
    ) -> UpdateStats {
        let b = batch.size;
        let na = self.actor.outputs(); // the game's moves: 5, or 7 in 3-D
        assert_eq!(noise.len(), b * na, "noise is [size, actions]");
        let n = batch.rewards.len() / b;
        let sd = batch.states.len() / b;
        let ci = self.critic.inputs(); // state_dim + actions n
        let bf = b as f32;
        let rows = |k: usize| block_rows(k, b);

        // 1-2. Target (Eq. 17) and critic (Eq. 18), per block of rows c:
        //      y = r_i + gamma (1 - done) Q'_i(s', a'_1, ..., a'_n), minimise mean (Q_i(s, a) - y)^2.
        let Agent { critic, target_critic, blocks, .. } = self;
        blocks.par_iter_mut().enumerate().for_each(|(k, blk)| {
            let rows = rows(k);
            let c = rows.len();
            critic_input(&mut blk.target_in, &batch.next_states, &batch.next_actions, b, rows.clone()); // [c, ci]
            let q_next = target_critic.forward(&blk.target_in, c, &mut blk.ws_target); // [c, 1]
            critic_input(&mut blk.critic_in, &batch.states, &batch.actions, b, rows.clone()); // [c, ci]
            let q = critic.forward(&blk.critic_in, c, &mut blk.ws_critic); // [c, 1]
            blk.dq.clear();
            blk.loss = 0.0;
            for (r, (&qv, &qn)) in rows.zip(q.iter().zip(q_next)) {
                let y = batch.rewards[r * n + i] + config.gamma * (1.0 - batch.done[r]) * qn;
                let e = qv - y;
                blk.loss += e * e / bf;
                blk.dq.push(2.0 * e / bf);
            }
            blk.g_critic.fill(0.0);
            critic.backward(&blk.dq, c, &mut blk.ws_critic, Some(&mut blk.g_critic), None);
        });
        let critic_loss = self.blocks.iter().map(|blk| blk.loss).sum();
        sum_into(&mut self.g_critic, self.blocks.iter().map(|blk| &blk.g_critic));
        clip_grad_norm(&mut self.g_critic, config.grad_clip);
        self.critic_opt.step(&mut self.critic.params, &self.g_critic);

        // 3. Actor (Eq. 16): ascend Q_i(s, a_1, ..., pi_i(o_i), ..., a_n), through the critic
        //    just updated and a straight-through Gumbel-softmax action, with a small penalty on
        //    the logits.
        let forwarded = self.batch_rows == b;
        let Agent { actor, critic, blocks, .. } = self;
        let (tau, reg) = (config.gumbel_tau, config.logit_reg);
        blocks.par_iter_mut().enumerate().for_each(|(k, blk)| {
            let rows = rows(k);
            let c = rows.len();
            // The term's maker ran these rows forward with these weights already
            // (Agent::forward_for_term): start from those activations.
            if !forwarded {
                block_obs(blk, batch, rows.clone(), sd, i, obs_dim);
                actor.forward(&blk.obs, c, &mut blk.ws_actor);
            }
            let logits = actor.output(c, &blk.ws_actor); // [c, actions]
            blk.logits.clear();
            blk.logits.extend_from_slice(logits);
            blk.soft.resize(c * na, 0.0);
            blk.hard.resize(c * na, 0.0);
            for (j, r) in rows.clone().enumerate() {
                let s = j * na..(j + 1) * na;
                let (soft, hard) = (&mut blk.soft[s.clone()], &mut blk.hard[s.clone()]);
                gumbel::forward(&blk.logits[s], &noise[r * na..(r + 1) * na], tau, soft, hard);
            }
            // blk.critic_in still holds [s | a] for these rows: put the actor's action in.
            for j in 0..c {
                let at = j * ci + sd + i * na;
                blk.critic_in[at..at + na].copy_from_slice(&blk.hard[j * na..(j + 1) * na]);
            }
            let qa = critic.forward(&blk.critic_in, c, &mut blk.ws_critic); // [c, 1]
            let l2: f32 = blk.logits.iter().map(|l| l * l).sum();
            blk.loss = -qa.iter().sum::<f32>() / bf + reg * l2 / (b * na) as f32;
            blk.term_loss = 0.0;
            blk.dq.clear();
            blk.dq.resize(c, -1.0 / bf);
            blk.d_action.resize(c * na, 0.0);
            let own = sd + i * na..sd + (i + 1) * na; // this agent's action columns of the critic input
            critic.backward(&blk.dq, c, &mut blk.ws_critic, None, Some((&mut blk.d_action, own))); // [c, actions]
            blk.d_logits.resize(c * na, 0.0);
            for j in 0..c {
                let s = j * na..(j + 1) * na;
                gumbel::backward(
                    &blk.soft[s.clone()],
                    &blk.d_action[s.clone()],
                    tau,
                    &mut blk.d_logits[s.clone()],
                );
                for (d, &l) in blk.d_logits[s.clone()].iter_mut().zip(&blk.logits[s.clone()]) {
                    *d += reg * 2.0 * l / (b * na) as f32;
                }
                // 3b. With an extra term (the exact solver teaching, crate::teacher): its
                //     gradient on this row.
                if let Some(t) = term {
                    let r = rows.start + j;
                    blk.term_loss += t.add_gradient(i, r, &blk.logits[s.clone()], b, &mut blk.d_logits[s])
                        * t.weight()
                        / bf;
                }
            }
            blk.g_actor.fill(0.0);
            actor.backward(&blk.d_logits, c, &mut blk.ws_actor, Some(&mut blk.g_actor), None);
        });
        let actor_loss: f32 = self.blocks.iter().map(|blk| blk.loss).sum();
        let mut term_loss = term.map(|_| self.blocks.iter().map(|blk| blk.term_loss).sum::<f32>());
        sum_into(&mut self.g_actor, self.blocks.iter().map(|blk| &blk.g_actor));
        // 3c. With an extra term on rows of its own too (the teacher's states of the whole
        //     game): the term alone on those (no critic), its gradient added to the actor's.
        if let Some(t) = term.filter(|t| !t.own_rows(i).is_empty()) {
            let own = t.own_rows(i);
            let m = own.len() / obs_dim;
            let blk = &mut self.blocks[0];
            // The maker of the term ran these rows forward with these weights already (the
            // actor has not changed since): the backward pass starts from those activations.
            if self.term_rows != m {
                self.actor.forward(own, m, &mut self.ws_term);
            }
            let logits = self.actor.output(m, &self.ws_term); // [m, actions]
            blk.d_logits.clear();
            blk.d_logits.resize(m * na, 0.0);
            let mut taught = 0.0;
            for r in 0..m {
                let s = r * na..(r + 1) * na;
                taught += t.add_gradient(i, b + r, &logits[s.clone()], m, &mut blk.d_logits[s]);
            }
            term_loss = term_loss.map(|l| l + taught * t.weight() / m as f32);
            blk.g_actor.fill(0.0);
            self.actor.backward(&blk.d_logits, m, &mut self.ws_term, Some(&mut blk.g_actor), None);
            for (g, &x) in self.g_actor.iter_mut().zip(&blk.g_actor) {
                *g += x;
            }
        }
        clip_grad_norm(&mut self.g_actor, config.grad_clip);
        self.actor_opt.step(&mut self.actor.params, &self.g_actor);
        // The weights changed: the activations kept for this update are stale.
        (self.term_rows, self.batch_rows) = (0, 0);

        // 4. Soft target updates (Eq. 19).
        soft_update(&mut self.target_actor.params, &self.actor.params, config.tau);
        soft_update(&mut self.target_critic.params, &self.critic.params, config.tau);
        UpdateStats { critic_loss, actor_loss, term_loss }
    }
}
