//! One MADDPG agent: its actor and centralised critic, their target copies and optimisers, and
//! the update of Eqs. 16-19 for a sampled batch.

use crate::adam::{Adam, clip_grad_norm, soft_update};
use crate::config::TrainConfig;
use crate::gumbel;
use crate::mlp::{Mlp, Workspace};
use pursuit_env::seed::GameRng;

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

/// Losses of one update of one agent.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Mean squared TD error of the critic (Eq. 18).
    pub critic_loss: f32,
    /// `-mean Q` plus the logit regulariser.
    pub actor_loss: f32,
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
    /// This agent's random stream (Gumbel noise of its actor update).
    pub rng: GameRng,
    ws_actor: Workspace,
    ws_critic: Workspace,
    ws_target: Workspace,
    /// Inference workspace for rollouts.
    pub ws_rollout: Workspace,
    g_actor: Vec<f32>,
    g_critic: Vec<f32>,
    g_discard: Vec<f32>,
    critic_in: Vec<f32>,
    d_critic_in: Vec<f32>,
    obs: Vec<f32>,
    soft: Vec<f32>,
    hard: Vec<f32>,
    noise: Vec<f32>,
    d_logits: Vec<f32>,
    y: Vec<f32>,
    dq: Vec<f32>,
}

impl Agent {
    /// An agent with fresh networks (`obs_dim -> hidden -> hidden -> 5` actor,
    /// `critic_in -> hidden -> hidden -> 1` critic); targets start as copies.
    pub fn new(
        obs_dim: usize,
        critic_in: usize,
        config: &TrainConfig,
        init: &mut GameRng,
        rng: GameRng,
    ) -> Self {
        let h = config.hidden;
        let actor = Mlp::new(&[obs_dim, h, h, 5], init);
        let critic = Mlp::new(&[critic_in, h, h, 1], init);
        Self {
            target_actor: actor.clone(),
            target_critic: critic.clone(),
            actor_opt: Adam::new(actor.n_params(), config.lr_actor),
            critic_opt: Adam::new(critic.n_params(), config.lr_critic),
            g_actor: vec![0.0; actor.n_params()],
            g_critic: vec![0.0; critic.n_params()],
            g_discard: vec![0.0; critic.n_params()],
            actor,
            critic,
            rng,
            ws_actor: Workspace::default(),
            ws_critic: Workspace::default(),
            ws_target: Workspace::default(),
            ws_rollout: Workspace::default(),
            critic_in: Vec::new(),
            d_critic_in: Vec::new(),
            obs: Vec::new(),
            soft: Vec::new(),
            hard: Vec::new(),
            noise: Vec::new(),
            d_logits: Vec::new(),
            y: Vec::new(),
            dq: Vec::new(),
        }
    }

    /// Whether every weight and optimiser moment is finite.
    pub fn is_finite(&self) -> bool {
        [&self.actor.params, &self.critic.params, &self.target_actor.params, &self.target_critic.params]
            .into_iter()
            .chain([&self.actor_opt.m, &self.actor_opt.v, &self.critic_opt.m, &self.critic_opt.v])
            .all(|p| p.iter().all(|v| v.is_finite()))
    }

    /// Writes `[states | actions]` rows into `self.critic_in`, `[size, state_dim + n * 5]`.
    fn critic_input(out: &mut Vec<f32>, states: &[f32], actions: &[f32], size: usize) {
        let (sd, ad) = (states.len() / size, actions.len() / size);
        out.clear();
        for b in 0..size {
            out.extend_from_slice(&states[b * sd..(b + 1) * sd]);
            out.extend_from_slice(&actions[b * ad..(b + 1) * ad]);
        }
    }

    /// The MADDPG update of agent `i` (Algorithm 1, inner loop), with the Gumbel noise of its
    /// actor's action drawn from the agent's own stream.
    pub fn update(&mut self, i: usize, batch: &Batch, obs_dim: usize, config: &TrainConfig) -> UpdateStats {
        let mut noise = std::mem::take(&mut self.noise);
        noise.resize(batch.size * 5, 0.0);
        gumbel::gumbel_noise(&mut self.rng, &mut noise);
        let stats = self.update_with_noise(i, batch, obs_dim, config, &noise);
        self.noise = noise;
        stats
    }

    /// The update of [`Agent::update`] with the Gumbel noise given (`[size, 5]`), in the
    /// paper's order.
    pub fn update_with_noise(
        &mut self,
        i: usize,
        batch: &Batch,
        obs_dim: usize,
        config: &TrainConfig,
        noise: &[f32],
    ) -> UpdateStats {
        let b = batch.size;
        assert_eq!(noise.len(), b * 5, "noise is [size, 5]");
        let n = batch.rewards.len() / b;
        let sd = batch.states.len() / b;
        let ci = self.critic.inputs(); // state_dim + 5 n
        let bf = b as f32;

        // 1. Target (Eq. 17): y = r_i + gamma (1 - done) Q'_i(s', a'_1, ..., a'_n).
        Self::critic_input(&mut self.critic_in, &batch.next_states, &batch.next_actions, b); // [b, ci]
        let q_next = self.target_critic.forward(&self.critic_in, b, &mut self.ws_target); // [b, 1]
        self.y.clear();
        self.y.extend(
            (0..b).map(|r| batch.rewards[r * n + i] + config.gamma * (1.0 - batch.done[r]) * q_next[r]),
        );

        // 2. Critic (Eq. 18): minimise mean (Q_i(s, a) - y)^2.
        Self::critic_input(&mut self.critic_in, &batch.states, &batch.actions, b);
        let q = self.critic.forward(&self.critic_in, b, &mut self.ws_critic); // [b, 1]
        self.dq.clear();
        let mut critic_loss = 0.0f32;
        for (&qv, &yv) in q.iter().zip(&self.y) {
            let e = qv - yv;
            critic_loss += e * e / bf;
            self.dq.push(2.0 * e / bf);
        }
        self.g_critic.fill(0.0);
        self.critic.backward(&self.dq, b, &mut self.ws_critic, &mut self.g_critic, None);
        clip_grad_norm(&mut self.g_critic, config.grad_clip);
        self.critic_opt.step(&mut self.critic.params, &self.g_critic);

        // 3. Actor (Eq. 16): ascend Q_i(s, a_1, ..., pi_i(o_i), ..., a_n) through a
        //    straight-through Gumbel-softmax action, with a small penalty on the logits.
        self.obs.clear();
        for r in 0..b {
            let row = &batch.states[r * sd + i * obs_dim..r * sd + (i + 1) * obs_dim];
            self.obs.extend_from_slice(row); // [b, obs_dim]
        }
        let logits = self.actor.forward(&self.obs, b, &mut self.ws_actor).to_vec(); // [b, 5]
        self.soft.resize(b * 5, 0.0);
        self.hard.resize(b * 5, 0.0);
        for r in 0..b {
            let s = r * 5..(r + 1) * 5;
            gumbel::forward(
                &logits[s.clone()],
                &noise[s.clone()],
                config.gumbel_tau,
                &mut self.soft[s.clone()],
                &mut self.hard[s],
            );
        }
        Self::critic_input(&mut self.critic_in, &batch.states, &batch.actions, b);
        for r in 0..b {
            let at = r * ci + sd + i * 5;
            self.critic_in[at..at + 5].copy_from_slice(&self.hard[r * 5..(r + 1) * 5]);
        }
        let qa = self.critic.forward(&self.critic_in, b, &mut self.ws_critic); // [b, 1]
        let reg: f32 = logits.iter().map(|l| l * l).sum::<f32>() / (b * 5) as f32;
        let actor_loss = -qa.iter().sum::<f32>() / bf + config.logit_reg * reg;
        self.dq.clear();
        self.dq.resize(b, -1.0 / bf);
        self.d_critic_in.resize(b * ci, 0.0);
        self.g_discard.fill(0.0);
        self.critic.backward(
            &self.dq,
            b,
            &mut self.ws_critic,
            &mut self.g_discard,
            Some(&mut self.d_critic_in),
        );
        self.d_logits.resize(b * 5, 0.0);
        for r in 0..b {
            let at = r * ci + sd + i * 5;
            let s = r * 5..(r + 1) * 5;
            gumbel::backward(
                &self.soft[s.clone()],
                &self.d_critic_in[at..at + 5],
                config.gumbel_tau,
                &mut self.d_logits[s.clone()],
            );
            for (d, &l) in self.d_logits[s.clone()].iter_mut().zip(&logits[s]) {
                *d += config.logit_reg * 2.0 * l / (b * 5) as f32;
            }
        }
        self.g_actor.fill(0.0);
        self.actor.backward(&self.d_logits, b, &mut self.ws_actor, &mut self.g_actor, None);
        clip_grad_norm(&mut self.g_actor, config.grad_clip);
        self.actor_opt.step(&mut self.actor.params, &self.g_actor);

        // 4. Soft target updates (Eq. 19).
        soft_update(&mut self.target_actor.params, &self.actor.params, config.tau);
        soft_update(&mut self.target_critic.params, &self.critic.params, config.tau);
        UpdateStats { critic_loss, actor_loss }
    }
}
