//! The exact solver as a teacher in league training (`train.league.teacher`): a term added to
//! each learner's actor loss that pulls its policy toward an optimal move of the exact solver
//! on the states of the replay, as AlphaStar's league agents are pulled toward their supervised
//! policy (a KL term) and as kickstarting distils a teacher into a reinforcement learner.
//!
//! The teacher's moves are sets: every move that keeps the optimum (see
//! [`crate::imitate::Dataset`]). For the pursuer team the term is `-log P(joint move optimal)`
//! with `P = sum over optimal joint moves J of prod_k p_k(J_k)`: pursuer `i`'s gradient with
//! respect to its logits is `p_i - q_i / P`, `q_i[m]` the mass of the optimal joint moves in
//! which it plays `m`, the other pursuers' probabilities taken from their actors before the
//! update. For the evader it is `-log P(its move optimal)`.
//!
//! The states of the replay include the league's games against the exact best responses: the
//! learners are taught hardest where they are exploited (DAgger's idea).

use crate::agent::{Agent, Batch};
use crate::replay::Replay;
use crate::set_loss::{Probs, set_loss, softmax};
use pursuit_env::seed::GameRng;
use pursuit_env::{Game, Pos, State};
use pursuit_solver::Solution;
use pursuit_solver::ordered::OrderedStates;
use pursuit_solver::players::{OptimalEvader, OptimalPursuers};
use rayon::prelude::*;
use std::sync::Arc;

/// No teacher for this state (a captured state, or no table).
pub const UNKNOWN: u32 = u32::MAX;

/// The optimal move sets of every state of a bounded game.
pub struct Teacher {
    /// The states and their codes ([`pursuit_solver::ordered`]).
    states: OrderedStates,
    /// `pursuers[code]`: the optimal joint pursuer moves (bit `j` for joint code `j`).
    pub pursuers: Vec<u128>,
    /// `evader[code]`: two sets of evader moves packed in 16 bits (see [`evader_sets`]): those
    /// that keep `V-` (the low byte, bit `m` for move `m`), and among them those that survive
    /// longest against the optimal pursuers (the high byte).
    pub evader: Vec<u16>,
}

/// The teacher's sets at `state`: the optimal joint pursuer moves, and the evader's two sets
/// packed as a [`Teacher::evader`] entry (the one packing [`crate::imitate::dataset`] uses too).
pub fn optimal_sets(
    pursuers: &OptimalPursuers,
    evader: &OptimalEvader,
    game: &Game,
    state: &State,
) -> (u128, u16) {
    let (broad, narrow) = evader.move_sets(game, state);
    (pursuers.optimal_joint_moves(game, state), pack_evader_sets(broad, narrow))
}

/// The evader's two sets (those that keep `V-`, and among them those that survive longest
/// against the optimal pursuers) packed in one [`Teacher::evader`] entry: the inverse of
/// [`evader_sets`].
pub fn pack_evader_sets(broad: u8, narrow: u8) -> u16 {
    u16::from(broad) | u16::from(narrow) << 8
}

/// The two evader sets packed in one [`Teacher::evader`] entry: `(keeps V-, and survives
/// longest against the optimal pursuers)`.
pub fn evader_sets(packed: u16) -> (u8, u8) {
    (packed as u8, (packed >> 8) as u8)
}

/// The bytes the teacher's tables take for `game`: a `u128` and a `u16` for every ordered state.
pub fn memory_bytes(game: &Game) -> u64 {
    (game.free_cells().len() as u64).saturating_pow(game.n_agents() as u32).saturating_mul(18)
}

impl Teacher {
    /// The sets of every ordered state of `game` (up to 3 pursuers), from its solution: those
    /// of [`optimal_sets`], computed a pursuer placement at a time over every evader cell
    /// ([`pursuit_solver::batched`]).
    pub fn new(game: &Game, solution: &Arc<Solution>) -> Self {
        Self::of_evader(game, &OptimalEvader::new(game, Arc::clone(solution)))
    }

    /// [`Teacher::new`] from the optimal evader (fixed ties) of the solution, which the league
    /// has built already: its tie-break is a best response to the optimal pursuers, a pass
    /// over every state.
    pub fn of_evader(game: &Game, evader_player: &OptimalEvader) -> Self {
        let states = OrderedStates::new(game).expect("a game the solver solved has countable states");
        let (n, f) = (game.n_agents(), states.n_cells());
        let mut pursuers = vec![0u128; states.states()];
        let mut evader = vec![0u16; states.states()];
        // The evader's cell is the lowest digit of a code: a chunk of `f` codes shares its
        // pursuers' positions.
        pursuers.par_chunks_mut(f).zip(evader.par_chunks_mut(f)).enumerate().for_each(
            |(c, (p_sets, e_sets))| {
                let mut positions = Vec::with_capacity(f * n);
                let mut asked = Vec::with_capacity(f);
                let mut s = Vec::with_capacity(n);
                for i in 0..f {
                    states.decode_into(c * f + i, &mut s);
                    let e = s[n - 1];
                    if !s[..n - 1].iter().any(|&p| game.within_capture(p, e)) {
                        positions.extend_from_slice(&s);
                        asked.push(i);
                    }
                }
                let sets = pursuit_solver::batched::optimal_sets_many(evader_player, game, &positions);
                for (&i, (p, (broad, narrow))) in asked.iter().zip(sets) {
                    p_sets[i] = p;
                    e_sets[i] = pack_evader_sets(broad, narrow);
                }
            },
        );
        Self { states, pursuers, evader }
    }

    /// The same tables computed state by state with the players' per-state functions
    /// ([`optimal_sets`]): the reference [`Teacher::new`] is checked against (`pursuit bench
    /// teacher --reference`, the tests).
    pub fn per_state(game: &Game, solution: &Arc<Solution>) -> Self {
        let states = OrderedStates::new(game).expect("a game the solver solved has countable states");
        let n = game.n_agents();
        let pursuers_player = OptimalPursuers::new(Arc::clone(solution));
        let evader_player = OptimalEvader::new(game, Arc::clone(solution));
        let sets: Vec<(u128, u16)> = (0..states.states())
            .into_par_iter()
            .map(|code| {
                let positions = states.decode(code);
                let e = positions[n - 1];
                if positions[..n - 1].iter().any(|&p| game.within_capture(p, e)) {
                    return (0, 0);
                }
                let state = State { positions, t: 0, status: pursuit_env::Status::Running };
                optimal_sets(&pursuers_player, &evader_player, game, &state)
            })
            .collect();
        Self {
            states,
            pursuers: sets.iter().map(|s| s.0).collect(),
            evader: sets.iter().map(|s| s.1).collect(),
        }
    }

    /// A state drawn uniformly among those with a teacher (not captured): its code and
    /// positions.
    pub fn draw<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> (u32, Vec<Pos>) {
        loop {
            let code = rng.random_range(0..self.pursuers.len());
            if self.pursuers[code] == 0 {
                continue;
            }
            return (code as u32, self.states.decode(code));
        }
    }

    /// The code of a state ([`pursuit_solver::ordered`]), or [`UNKNOWN`].
    pub fn code(&self, positions: &[Pos]) -> u32 {
        self.states.code(positions).and_then(|c| u32::try_from(c).ok()).unwrap_or(UNKNOWN)
    }

    /// The teacher's part of one update ([`TeacherBatch`]), reusing `out`'s buffers: the sets
    /// of the batch's replay rows `idx` (whose observations `batch` holds), `extra` states of
    /// the whole game drawn from `rng` besides them, and every agent's move probabilities on
    /// all of them before the update.
    #[allow(clippy::too_many_arguments)]
    pub fn batch(
        &self,
        game: &Game,
        weight: f32,
        replay: &Replay,
        idx: &[usize],
        batch: &Batch,
        extra: usize,
        rng: &mut GameRng,
        agents: &mut [Agent],
        out: &mut TeacherBatch,
    ) {
        let (n, od, b) = (game.n_agents(), game.obs_dim(), batch.size);
        let na = game.n_moves();
        out.weight = weight;
        out.n_pursuers = game.n_pursuers();
        out.actions = na;
        out.obs_dim = od;
        out.pursuers.clear();
        out.evader.clear();
        for &k in idx {
            let code = replay.codes[k];
            let known = code != UNKNOWN;
            out.pursuers.push(if known { self.pursuers[code as usize] } else { 0 });
            out.evader.push(if known { self.evader[code as usize] } else { 0 });
        }
        // States of the whole game besides the replay's.
        out.extra_obs = vec![Vec::with_capacity(extra * od); n];
        let mut one = vec![0.0; od];
        for _ in 0..extra {
            let (code, positions) = self.draw(rng);
            out.pursuers.push(self.pursuers[code as usize]);
            out.evader.push(self.evader[code as usize]);
            for (i, obs) in out.extra_obs.iter_mut().enumerate() {
                game.observe(&positions, i, &mut one);
                obs.extend_from_slice(&one); // [extra, obs_dim]
            }
        }
        let rows = b + extra;
        out.probs.resize(rows * n * na, 0.0);
        let extra_obs = &out.extra_obs;
        let softmaxes = |logits: &[f32]| -> Vec<f32> {
            logits.chunks_exact(na).flat_map(|l| softmax(l).into_iter().take(na)).collect()
        };
        let probs: Vec<Vec<f32>> = agents
            .par_iter_mut()
            .enumerate()
            .map(|(i, a)| {
                // [b, actions], then [extra, actions]
                let (mut p, own) = a.forward_for_term(i, batch, od, &extra_obs[i], extra, softmaxes);
                p.extend(own);
                p
            })
            .collect();
        for (i, p) in probs.iter().enumerate() {
            for r in 0..rows {
                out.probs[(r * n + i) * na..(r * n + i + 1) * na].copy_from_slice(&p[r * na..(r + 1) * na]);
            }
        }
    }
}

/// The teacher's part of one batch: the sets of its rows and every agent's move
/// probabilities before the update.
#[derive(Clone, Debug, Default)]
pub struct TeacherBatch {
    /// The weight of the term.
    pub weight: f32,
    /// `[size]`: the optimal joint pursuer moves of each row (0: no teacher).
    pub pursuers: Vec<u128>,
    /// `[size]`: the evader's two sets of each row, packed as [`Teacher::evader`] (0: no
    /// teacher).
    pub evader: Vec<u16>,
    /// `[size + extra, n_agents, actions]`: each agent's softmax at its observation.
    pub probs: Vec<f32>,
    /// Pursuers.
    pub n_pursuers: usize,
    /// The game's moves per agent: 5, or 7 in 3-D.
    pub actions: usize,
    /// The length of one agent's observation.
    pub obs_dim: usize,
    /// States of the whole game drawn uniformly besides the replay's rows (`sets` and `probs`
    /// hold them after the replay's): per agent, their observations `[extra, obs_dim]`.
    pub extra_obs: Vec<Vec<f32>>,
}

impl TeacherBatch {
    /// States drawn uniformly besides the replay's rows.
    pub fn extra(&self) -> usize {
        self.extra_obs.first().map_or(0, |o| o.len()) / self.obs_dim().max(1)
    }

    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
}

impl crate::agent::ActorTerm for TeacherBatch {
    fn weight(&self) -> f32 {
        self.weight
    }

    /// Adds agent `agent`'s teacher gradient for batch row `row` (its current logits
    /// `logits`) into `d_logits`, scaled by `weight / size`; returns the row's loss, `-log P`
    /// (0 for a row without a teacher), the set loss of [`crate::set_loss`]: for a pursuer the
    /// team's joint set with the other pursuers' probabilities before the update, for the
    /// evader both of its sets.
    fn add_gradient(
        &self,
        agent: usize,
        row: usize,
        logits: &[f32],
        size: usize,
        d_logits: &mut [f32],
    ) -> f32 {
        let (np, na) = (self.n_pursuers, self.actions);
        let n = np + 1;
        let mine = softmax(logits);
        let scale = self.weight / size as f32;
        if agent >= np {
            // Both sets: any move that keeps V-, and preferably one that also survives longest
            // against the optimal pursuers.
            let (broad, narrow) = evader_sets(self.evader[row]);
            let mut loss = 0.0f32;
            for set in [broad, narrow] {
                loss += set_loss::<f32>(&[mine], na, u128::from(set), scale, &mut [(0, d_logits)]) as f32;
            }
            return loss;
        }
        let team: Vec<Probs> = (0..np)
            .map(|k| {
                if k == agent {
                    mine
                } else {
                    let at = (row * n + k) * na;
                    let mut p = [0.0; crate::MAX_ACTIONS];
                    p[..na].copy_from_slice(&self.probs[at..at + na]);
                    p
                }
            })
            .collect();
        set_loss::<f64>(&team, na, self.pursuers[row], scale, &mut [(agent, d_logits)]) as f32
    }

    fn own_rows(&self, agent: usize) -> &[f32] {
        self.extra_obs.get(agent).map_or(&[], Vec::as_slice)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::ActorTerm;

    /// The update that starts from the teacher's forward passes gives the bits of the one that
    /// runs them again.
    #[test]
    fn the_update_starting_from_the_teachers_forward_passes_gives_the_same_bits() {
        use crate::config::{LeagueConfig, TrainConfig};
        use crate::trainer::Trainer;
        let game = pursuit_env::GameConfig { width: 5, height: 4, max_steps: 20, ..Default::default() }
            .validate()
            .unwrap();
        let config = TrainConfig {
            episodes: 1,
            n_envs: 16,
            hidden: 32,
            batch: 128,
            warmup: 512,
            update_every: 8,
            league: LeagueConfig {
                enabled: true,
                teacher: 10.0,
                teacher_states: 64,
                ..LeagueConfig::default()
            },
            ..TrainConfig::default()
        };
        let run = |reuse: bool| {
            let mut trainer = Trainer::new(game.clone(), config.clone(), 3).unwrap();
            for a in &mut trainer.agents {
                a.reuse_forward = reuse;
            }
            while trainer.updates < 12 {
                trainer.step().unwrap();
            }
            let weights: Vec<Vec<f32>> = trainer
                .agents
                .iter()
                .flat_map(|a| [a.actor.params.clone(), a.critic.params.clone()])
                .collect();
            weights
        };
        // The teacher's forward passes, kept, are the ones the update would have made.
        assert!(run(true) == run(false), "the reused forward passes changed the update");
    }

    /// The teacher's gradient against finite differences of its loss, for a pursuer (coupled
    /// with the other pursuer) and for the evader.
    #[test]
    fn the_gradient_matches_finite_differences() {
        let other = softmax(&[0.3, -0.2, 1.1, 0.0, -0.7]);
        let evader = softmax(&[0.0; 5]);
        let batch = |set_p: u128, set_e: u8| TeacherBatch {
            weight: 1.0,
            pursuers: vec![set_p],
            evader: vec![u16::from(set_e) | u16::from(set_e & 0b00110) << 8],
            probs: [&[0.0f32; 5][..], &other[..5], &evader[..5]].concat(),
            n_pursuers: 2,
            actions: 5,
            obs_dim: 6,
            extra_obs: Vec::new(),
        };
        // Optimal joint moves: (0, 2), (1, 2), (3, 0), (4, 4) as codes a0 + 5 a1.
        let set: u128 = [2 * 5, 1 + 2 * 5, 3, 4 + 4 * 5].iter().fold(0, |s, &j| s | 1 << j);
        let tb = batch(set, 0b10110);
        for (agent, z) in [(0usize, [0.5f32, -0.1, 0.2, 0.9, -0.4]), (2, [0.1, 0.4, -0.3, 0.2, 0.0])] {
            let mut d = [0.0f32; 5];
            let loss = tb.add_gradient(agent, 0, &z, 1, &mut d);
            for m in 0..5 {
                let h = 1e-3;
                let (mut up, mut down) = (z, z);
                up[m] += h;
                down[m] -= h;
                let mut scratch = [0.0f32; 5];
                let numeric = (tb.add_gradient(agent, 0, &up, 1, &mut scratch)
                    - tb.add_gradient(agent, 0, &down, 1, &mut scratch))
                    / (2.0 * h);
                assert!((numeric - d[m]).abs() < 2e-3, "agent {agent} logit {m}: {numeric} vs {}", d[m]);
            }
            assert!(loss > 0.0);
        }
        // No teacher: no gradient.
        let mut d = [0.0f32; 5];
        assert_eq!(batch(0, 0).add_gradient(0, 0, &[0.0; 5], 1, &mut d), 0.0);
        assert_eq!(d, [0.0; 5]);
    }

    #[test]
    fn the_tables_a_placement_at_a_time_equal_the_per_state_ones() {
        // Three pursuers (125 joint moves) and two with an obstacle and a fast evader.
        for config in [
            pursuit_env::GameConfig {
                width: 4,
                height: 4,
                n_pursuers: 3,
                max_steps: 12,
                ..Default::default()
            },
            pursuit_env::GameConfig {
                width: 6,
                height: 5,
                evader_speed: 2,
                obstacles: vec![pursuit_env::Rect { x: 1, y: 1, z: 0, width: 2, height: 1, depth: 1 }],
                max_steps: 20,
                ..Default::default()
            },
        ] {
            let game = config.validate().unwrap();
            let solution = Arc::new(pursuit_solver::solve(&game).unwrap());
            let (fast, slow) = (Teacher::new(&game, &solution), Teacher::per_state(&game, &solution));
            assert_eq!(fast.pursuers, slow.pursuers);
            assert_eq!(fast.evader, slow.evader);
            assert!(fast.pursuers.iter().any(|&p| p != 0), "some states have a teacher");
        }
    }
}
