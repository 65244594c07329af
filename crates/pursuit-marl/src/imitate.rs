//! The capacity check: actors of the paper's shape trained by supervised learning to imitate
//! the exact solver's optimal players on every state of the game.
//!
//! A learned team can be exploited because training did not find a good policy, or because
//! the network cannot represent one. Imitation separates the two: the teacher is the optimal
//! pursuer team (greedy on `V+`) and the optimal evader (greedy on `V-`), the data every
//! state `(p_0, ..., p_{n-1}, e)` not yet captured, each agent's actor `obs_dim -> hidden ->
//! hidden -> 5` learns its own move from its own observation (the joint optimum is one
//! deterministic policy, so each pursuer learns its part of it), by cross-entropy with Adam.
//! The imitated actors are then measured exactly like learned ones (`pursuit exploit`): how
//! close to the optimum an actor of this size gets is what training could reach at best.

use crate::adam::Adam;
use crate::mlp::{Mlp, Workspace};
use crate::set_loss::{set_loss, softmax};
use crate::streams;
use pursuit_env::seed::stream_rng_id;
use pursuit_env::{Game, Pos};
use pursuit_solver::Solution;
use pursuit_solver::ordered::OrderedStates;
use pursuit_solver::players::OptimalEvader;
use rand::seq::SliceRandom;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The most pursuers the capacity check takes: the optimal joint moves of a state are a set
/// over the `5^n` joint moves, held in a `u128`.
pub const MAX_PURSUERS: usize = 3;

/// Why the capacity check cannot run on a game.
#[derive(Debug, thiserror::Error)]
pub enum ImitateError {
    /// More pursuers than the sets of optimal joint moves hold.
    #[error(
        "the capacity check takes at most {MAX_PURSUERS} pursuers in 2-D, 2 in 3-D (its sets of optimal joint moves hold at most 128: 5^3 = 125, 7^2 = 49); game.n_pursuers is {0}"
    )]
    TooManyPursuers(usize),
    /// The exact solver or its best responses cannot serve the game.
    #[error("the capacity check needs the exact solver and best responses of this game: {0}")]
    Solver(#[from] pursuit_solver::SolveError),
    /// It would not fit in memory.
    #[error(transparent)]
    Memory(#[from] pursuit_io::limits::MemoryError),
}

/// Checks, before anything is computed, that the capacity check can run on `game`: at most
/// [`MAX_PURSUERS`] pursuers, an exact solution and best responses, and everything it holds
/// at once within the memory budget (the solution, every state with its observations and
/// optimal moves, and with `config.boost` the two best responses' tables).
pub fn check(game: &Game, config: &ImitateConfig) -> Result<(), ImitateError> {
    if game.n_pursuers() > pursuit_solver::players::most_pursuers_in_a_joint_set(game.dims()) {
        return Err(ImitateError::TooManyPursuers(game.n_pursuers()));
    }
    pursuit_solver::best_response::BestResponseEvader::check_size(game)?;
    use pursuit_io::limits::Part;
    let n = game.n_agents() as u64;
    // Per state: its positions, its index, the sets (u128 + u16), each agent's observation.
    let per_state = 24 + 8 * n + 16 + n * game.obs_dim() as u64 * 4 + 18 + 4;
    let states = (game.free_cells().len() as u64).saturating_pow(n as u32);
    let mut parts = vec![
        Part::new("the exact solution", pursuit_solver::Space::estimate_bytes(game)),
        Part::new("every state with its optimal moves", states.saturating_mul(per_state)),
    ];
    if config.boost > 0 {
        use pursuit_solver::best_response::{BestResponseEvader, BestResponsePursuers};
        let brs = BestResponseEvader::estimate_bytes(game)
            .saturating_add(BestResponsePursuers::estimate_bytes(game));
        parts.push(Part::new("the best responses (--boost)", brs));
    }
    pursuit_io::limits::check_memory_parts("the capacity check", &parts, "use a smaller grid")?;
    Ok(())
}

/// Settings of the imitation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImitateConfig {
    /// Passes over every state. Default 30.
    pub epochs: usize,
    /// Minibatch size. Default 1024.
    pub batch: usize,
    /// Adam's learning rate. Default 3e-3, halved every `epochs / 4` passes.
    pub lr: f32,
    /// Hidden layer width. Default 128 (the paper's).
    pub hidden: usize,
    /// Hidden layers. Default 2 (the paper's).
    pub layers: usize,
    /// Seed of the initial weights and the order of the states.
    pub seed: u64,
    /// From the second pass on, the states the exact best responses to the current actors
    /// reach are added to each pass this many times more (0: every state once, plain
    /// imitation). As DAgger, this trains hardest where the actors are exploited.
    pub boost: usize,
}

impl Default for ImitateConfig {
    fn default() -> Self {
        Self { epochs: 30, batch: 1024, lr: 3e-3, hidden: 128, layers: 2, seed: 1, boost: 0 }
    }
}

/// The states and the teacher's optimal moves: every agent's observation, and for each state
/// the set of optimal joint pursuer moves and of optimal evader moves.
///
/// A state usually has several optimal moves (ties in `V+` or `V-`), and any of them keeps the
/// guarantee, so the actors are asked for *an* optimal move, not the solver's tie-break: the
/// pursuers minimise `-log P(their joint move is optimal)`, `P = sum over optimal joint moves J
/// of prod_k p_k(J_k)`, the evader `-log P(its move is optimal)`. The pursuers learn one joint
/// convention among the optima, together.
#[derive(Clone, Debug, Default)]
pub struct Dataset {
    /// States.
    pub len: usize,
    /// Per agent, observations `[len, obs_dim]`.
    pub obs: Vec<Vec<f32>>,
    /// Per state, the optimal joint pursuer moves (bit `j` for joint code `j`, base 5, pursuer 0
    /// in the lowest digit).
    pub pursuers: Vec<u128>,
    /// Per state, the evader's moves that keep `V-` and, among them, those that survive
    /// longest against the optimal pursuers, packed as [`crate::teacher::Teacher::evader`]
    /// (bit `m` for the game's move `m`). The evader learns both: any of the first, one of the
    /// second if it can.
    pub evader: Vec<u16>,
    /// The game's ordered states and their codes ([`pursuit_solver::ordered`]).
    codes: Option<OrderedStates>,
    /// `index[code]`: the state with that code, or `u32::MAX` for a captured state.
    index: Vec<u32>,
}

impl Dataset {
    /// The state with these positions (pursuers, then the evader), if it is one of the data's.
    pub fn find(&self, positions: &[Pos]) -> Option<usize> {
        let code = self.codes.as_ref()?.code(positions)?;
        self.index.get(code).copied().filter(|&i| i != u32::MAX).map(|i| i as usize)
    }
}

/// How well the actors imitate their teacher after each pass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochStats {
    /// The pass, from 1.
    pub epoch: usize,
    /// Mean set loss over the pass: the pursuer team's, then the evader's.
    pub loss: Vec<f64>,
    /// Per agent, the share of states where its argmax is an optimal move (for a pursuer:
    /// part of some optimal joint move).
    pub accuracy: Vec<f64>,
    /// Share of states where the pursuers' joint argmax is an optimal joint move.
    pub joint_accuracy: f64,
}

/// Every state of `game` not yet captured, in a fixed order (pursuer 0's cell slowest).
pub fn states(game: &Game) -> Vec<Vec<Pos>> {
    let cells = game.free_cells();
    let n = game.n_agents();
    let mut out = Vec::new();
    let mut idx = vec![0usize; n];
    loop {
        let positions: Vec<Pos> = idx.iter().map(|&i| cells[i]).collect();
        let e = positions[n - 1];
        if !positions[..n - 1].iter().any(|&p| game.within_capture(p, e)) {
            out.push(positions);
        }
        let mut k = n;
        loop {
            if k == 0 {
                return out;
            }
            k -= 1;
            idx[k] += 1;
            if idx[k] < cells.len() {
                break;
            }
            idx[k] = 0;
        }
    }
}

/// The teacher's data: every state with its optimal moves (see [`Dataset`]).
pub fn dataset(game: &Game, solution: &Arc<Solution>, states: &[Vec<Pos>]) -> Dataset {
    let n = game.n_agents();
    let od = game.obs_dim();
    let evader = OptimalEvader::new(game, Arc::clone(solution));
    // In chunks of consecutive states, which share their pursuers' positions in runs
    // (`pursuit_solver::batched`).
    let sets: Vec<(u128, u16)> = states
        .par_chunks(1024)
        .flat_map_iter(|chunk| {
            let flat: Vec<Pos> = chunk.iter().flatten().copied().collect();
            pursuit_solver::batched::optimal_sets_many(&evader, game, &flat)
                .into_iter()
                .map(|(p, (broad, narrow))| (p, crate::teacher::pack_evader_sets(broad, narrow)))
        })
        .collect();
    let obs = (0..n)
        .map(|agent| {
            let mut o = vec![0.0; states.len() * od];
            for (k, s) in states.iter().enumerate() {
                game.observe(s, agent, &mut o[k * od..(k + 1) * od]); // [len, obs_dim]
            }
            o
        })
        .collect();
    let codes = OrderedStates::new(game).expect("a game the solver solved has countable states");
    let mut index = vec![u32::MAX; codes.states()];
    for (i, s) in states.iter().enumerate() {
        index[codes.code(s).expect("a state of the game")] = i as u32;
    }
    Dataset {
        len: states.len(),
        obs,
        pursuers: sets.iter().map(|s| s.0).collect(),
        evader: sets.iter().map(|s| s.1).collect(),
        codes: Some(codes),
        index,
    }
}

/// Trains one actor per agent on `data` (see the [module docs](self)); `on_epoch` sees the
/// statistics after each pass; `hard` gives the states to boost from the second pass on, and
/// its error stops the training there. Deterministic for a seed, whatever the thread count.
pub fn imitate<E>(
    game: &Game,
    data: &Dataset,
    config: &ImitateConfig,
    mut hard: impl FnMut(&[Mlp]) -> Result<(Vec<usize>, Vec<usize>), E>,
    mut on_epoch: impl FnMut(&EpochStats),
) -> Result<(Vec<Mlp>, Vec<EpochStats>), E> {
    let od = game.obs_dim();
    let np = game.n_pursuers();
    let mut init = stream_rng_id(config.seed, streams::INIT);
    let mut sizes = vec![od];
    sizes.extend(std::iter::repeat_n(config.hidden, config.layers));
    sizes.push(game.n_moves());
    let mut actors: Vec<Mlp> = (0..game.n_agents()).map(|_| Mlp::new(&sizes, &mut init)).collect();
    let mut opts: Vec<Adam> = actors.iter().map(|a| Adam::new(a.n_params(), config.lr)).collect();
    let n = data.len;
    let mut shuffle = stream_rng_id(config.seed, streams::IMITATE_SHUFFLE);
    let mut history = Vec::new();
    let halve = (config.epochs / 4).max(1);
    let (mut hard_team, mut hard_evader): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
    for epoch in 1..=config.epochs {
        // Every state once, and the states the best responses reach `boost` times more.
        if config.boost > 0 && epoch > 1 {
            (hard_team, hard_evader) = hard(&actors)?;
        }
        let order_of = |hard: &[usize], rng: &mut pursuit_env::seed::GameRng| {
            let mut order: Vec<usize> = (0..n).collect();
            for _ in 0..config.boost {
                order.extend_from_slice(hard);
            }
            order.shuffle(rng);
            order
        };
        let order = order_of(&hard_team, &mut shuffle);
        let order_evader = order_of(&hard_evader, &mut shuffle);
        let lr = config.lr * 0.5f32.powi(((epoch - 1) / halve) as i32);
        for o in &mut opts {
            o.lr = lr;
        }
        let (team, evader) = actors.split_at_mut(np);
        let (team_opts, evader_opts) = opts.split_at_mut(np);
        // The pursuers learn together (their loss couples them); the evader alone, meanwhile.
        let (loss_team, loss_evader) = rayon::join(
            || pass(team, team_opts, data, &order, config.batch, od, 0, |k| vec![data.pursuers[k]]),
            || {
                pass(evader, evader_opts, data, &order_evader, config.batch, od, np, |k| {
                    let (broad, narrow) = crate::teacher::evader_sets(data.evader[k]);
                    vec![u128::from(broad), u128::from(narrow)]
                })
            },
        );
        let (accuracy, joint_accuracy) = accuracy(&actors, data, od, np);
        let stats = EpochStats { epoch, loss: vec![loss_team, loss_evader], accuracy, joint_accuracy };
        on_epoch(&stats);
        history.push(stats);
    }
    Ok((actors, history))
}

/// One pass of the set loss over `order` for the actors of agents `first..first + actors.len()`,
/// whose optimal joint moves at state `k` are each of the sets `sets(k)` (their losses added);
/// returns the mean loss.
#[allow(clippy::too_many_arguments)]
fn pass(
    actors: &mut [Mlp],
    opts: &mut [Adam],
    data: &Dataset,
    order: &[usize],
    batch: usize,
    od: usize,
    first: usize,
    sets: impl Fn(usize) -> Vec<u128>,
) -> f64 {
    let k = actors.len();
    let na = actors[0].outputs(); // the game's moves
    let mut ws: Vec<Workspace> = (0..k).map(|_| Workspace::default()).collect();
    let mut grads: Vec<Vec<f32>> = actors.iter().map(|a| vec![0.0; a.n_params()]).collect();
    let mut x = Vec::new();
    let mut logits: Vec<Vec<f32>> = vec![Vec::new(); k];
    let mut d: Vec<Vec<f32>> = vec![Vec::new(); k];
    let mut total = 0.0;
    for chunk in order.chunks(batch) {
        let b = chunk.len();
        for a in 0..k {
            x.clear();
            for &s in chunk {
                x.extend_from_slice(&data.obs[first + a][s * od..(s + 1) * od]); // [b, obs_dim]
            }
            logits[a].clear();
            logits[a].extend_from_slice(actors[a].forward(&x, b, &mut ws[a])); // [b, actions]
            d[a].resize(b * na, 0.0);
        }
        let mut probs = vec![[0.0f32; crate::MAX_ACTIONS]; k];
        for (r, &s) in chunk.iter().enumerate() {
            for a in 0..k {
                probs[a] = softmax(&logits[a][r * na..(r + 1) * na]);
            }
            let mut rows: Vec<(usize, &mut [f32])> =
                d.iter_mut().map(|g| &mut g[r * na..(r + 1) * na]).enumerate().collect();
            for (_, row) in rows.iter_mut() {
                row.fill(0.0);
            }
            for set in sets(s) {
                total += set_loss::<f64>(&probs, na, set, 1.0 / b as f32, &mut rows);
            }
        }
        // Each actor's forward pass is redone before its backward pass, so its workspace holds
        // its own activations (one workspace per actor keeps them).
        for a in 0..k {
            grads[a].fill(0.0);
            actors[a].backward(&d[a], b, &mut ws[a], Some(&mut grads[a]), None);
            opts[a].step(&mut actors[a].params, &grads[a]);
        }
    }
    total / order.len().max(1) as f64
}

/// Each agent's share of states where its argmax is one of its optimal moves (alone), and the
/// pursuers' share of states where their joint argmax is an optimal joint move.
pub fn accuracy(actors: &[Mlp], data: &Dataset, od: usize, np: usize) -> (Vec<f64>, f64) {
    let n = data.len;
    let na = actors.first().map_or(1, Mlp::outputs); // the game's moves
    let chosen: Vec<Vec<u8>> = actors
        .par_iter()
        .zip(&data.obs)
        .map(|(actor, obs)| {
            let mut ws = Workspace::default();
            let mut out = Vec::with_capacity(n);
            for start in (0..n).step_by(4096) {
                let end = (start + 4096).min(n);
                let logits = actor.forward(&obs[start * od..end * od], end - start, &mut ws);
                out.extend(logits.chunks_exact(na).map(|l| crate::gumbel::argmax(l) as u8));
            }
            out
        })
        .collect();
    let share = |c: usize| c as f64 / n.max(1) as f64;
    let joint_code = |s: usize| (0..np).rev().fold(0usize, |c, a| c * na + usize::from(chosen[a][s]));
    let joint = share((0..n).filter(|&s| data.pursuers[s] >> joint_code(s) & 1 == 1).count());
    // A pursuer alone is right when some optimal joint move has its choice.
    let alone = |a: usize, s: usize| {
        (0..na.pow(np as u32))
            .filter(|&j| data.pursuers[s] >> j & 1 == 1)
            .any(|j| (j / na.pow(a as u32)) % na == usize::from(chosen[a][s]))
    };
    let mut per_agent: Vec<f64> = (0..np).map(|a| share((0..n).filter(|&s| alone(a, s)).count())).collect();
    let broad = |s: usize| crate::teacher::evader_sets(data.evader[s]).0;
    per_agent.push(share((0..n).filter(|&s| broad(s) >> chosen[np][s] & 1 == 1).count()));
    (per_agent, joint)
}
