//! Many games stepped at once: the core of `pursuit.VectorEnv`.
//!
//! The buffers are numpy arrays this core allocates once and writes in place on every step,
//! with the GIL released (PufferLib's and EnvPool's layout, so a learner reads them without a
//! copy):
//!
//! | buffer | shape | dtype |
//! |---|---|---|
//! | `observations` | `[num_envs, n_agents, obs_dim]` | float32 |
//! | `final_observations` | `[num_envs, n_agents, obs_dim]` | float32, valid where `terminations` |
//! | `rewards` | `[num_envs, n_agents]` | float32 |
//! | `terminations`, `truncations` | `[num_envs]` | bool |
//! | `rounds` | `[num_envs]` | int32, rounds played in each env's current game |
//!
//! A game that ends resets itself in the same step (Gymnasium's `SAME_STEP` autoreset): its
//! row of `observations` holds the new game's first observation, `final_observations` the
//! ended game's last, and `rewards` the ended game's last round. Env `i`'s `k`-th game has
//! seed `game_seed(seed, k * num_envs + i)`, so every env's games are fixed by the seed and the
//! results do not depend on the number of threads.

use crate::moves::to_move;
use crate::records::Games;
use crate::settings::Rules;
use numpy::{
    PyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadwriteArray,
    PyUntypedArrayMethods,
};
use pursuit_env::seed::{Stream, game_seed, stream_rng};
use pursuit_env::{Game, GameRecord, Move, Outcome, Pos, State};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

/// The most games one vector env steps (its buffers stay within a few hundred MB).
pub const MAX_ENVS: usize = 1 << 20;

/// A buffer of the env borrowed for writing; refused (not a panic) if the user made it
/// read-only.
fn writable<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    array: &Bound<'py, PyArray<T, D>>,
) -> PyResult<PyReadwriteArray<'py, T, D>> {
    array.try_readwrite().map_err(|e| {
        PyRuntimeError::new_err(format!(
            "the vector env's buffers must stay writable (one was made read-only: {e})"
        ))
    })
}

/// One env's game: its state, seed, games started, and the game so far when recording.
struct Slot {
    state: State,
    seed: u64,
    started: u64,
    positions: Vec<Pos>,
    moves: Vec<Move>,
    done: Option<GameRecord>,
}

/// What every env's step shares: the rules, the master seed, the number of envs, whether
/// games are recorded.
#[derive(Clone, Copy)]
struct Plan<'a> {
    game: &'a Game,
    master: u64,
    n_envs: usize,
    record: bool,
}

/// The buffers of one env, borrowed for one step.
struct Rows<'a> {
    obs: &'a mut [f32],
    last: &'a mut [f32],
    rewards: &'a mut [f32],
    term: &'a mut bool,
    round: &'a mut i32,
}

/// Many games and their buffers.
#[pyclass(module = "pursuit._native")]
pub struct VecCore {
    game: Game,
    n_envs: usize,
    master: u64,
    record: bool,
    slots: Vec<Slot>,
    pool: Option<rayon::ThreadPool>,
    finished: Vec<GameRecord>,
    observations: Py<PyArray3<f32>>,
    final_observations: Py<PyArray3<f32>>,
    rewards: Py<PyArray2<f32>>,
    terminations: Py<PyArray1<bool>>,
    truncations: Py<PyArray1<bool>>,
    rounds: Py<PyArray1<i32>>,
}

impl VecCore {
    fn start(plan: Plan<'_>, i: usize, slot: &mut Slot) {
        slot.seed = game_seed(plan.master, slot.started * plan.n_envs as u64 + i as u64);
        slot.started += 1;
        plan.game.reset_into(&mut stream_rng(slot.seed, Stream::Start), &mut slot.state);
        if plan.record {
            slot.positions.clear();
            slot.positions.extend_from_slice(&slot.state.positions);
            slot.moves.clear();
        }
    }

    /// One env's round: moves from `actions`, step, rewards, observations, and the reset of
    /// an ended game.
    #[inline]
    fn step_one(plan: Plan<'_>, i: usize, slot: &mut Slot, joint: &[Move], rows: Rows<'_>) {
        let (game, record) = (plan.game, plan.record);
        let status = game.step(&mut slot.state, joint);
        game.rewards_into(&slot.state, rows.rewards);
        if record {
            slot.moves.extend_from_slice(joint);
            slot.positions.extend_from_slice(&slot.state.positions);
        }
        *rows.term = status.is_done();
        if status.is_done() {
            game.observe_all(&slot.state.positions, rows.last);
            if record {
                slot.done = Some(GameRecord {
                    seed: slot.seed,
                    n_agents: game.n_agents(),
                    positions: std::mem::take(&mut slot.positions),
                    moves: std::mem::take(&mut slot.moves),
                    outcome: Outcome::of(game, &slot.state),
                });
            }
            Self::start(plan, i, slot);
        }
        *rows.round = slot.state.t as i32;
        game.observe_all(&slot.state.positions, rows.obs);
    }
}

#[pymethods]
impl VecCore {
    /// `num_envs` games of `rules` on `threads` threads (1: the calling thread only; default:
    /// every core); with `record`, finished games are kept for `take_games`.
    #[new]
    #[pyo3(signature = (rules, num_envs, threads=None, record=false))]
    fn new(
        py: Python<'_>,
        rules: &Rules,
        num_envs: usize,
        threads: Option<usize>,
        record: bool,
    ) -> PyResult<Self> {
        if !(1..=MAX_ENVS).contains(&num_envs) {
            return Err(PyValueError::new_err(format!("num_envs must be 1 to {MAX_ENVS}, got {num_envs}")));
        }
        if let Some(t) = threads {
            pursuit_io::limits::check_threads(t)
                .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
        }
        let game = rules.game.clone();
        let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?,
            )
        } else {
            None
        };
        let (n, d) = (game.n_agents(), game.obs_dim());
        let slots = (0..num_envs)
            .map(|_| Slot {
                state: State::default(),
                seed: 0,
                started: 0,
                positions: Vec::new(),
                moves: Vec::new(),
                done: None,
            })
            .collect();
        Ok(Self {
            observations: PyArray3::zeros(py, [num_envs, n, d], false).unbind(),
            final_observations: PyArray3::zeros(py, [num_envs, n, d], false).unbind(),
            rewards: PyArray2::zeros(py, [num_envs, n], false).unbind(),
            terminations: PyArray1::zeros(py, num_envs, false).unbind(),
            truncations: PyArray1::zeros(py, num_envs, false).unbind(),
            rounds: PyArray1::zeros(py, num_envs, false).unbind(),
            n_envs: num_envs,
            master: 0,
            record,
            slots,
            pool,
            finished: Vec::new(),
            game,
        })
    }

    /// Starts every env afresh from master seed `seed`: env `i`'s first game has seed
    /// `game_seed(seed, i)`. Games being played are dropped.
    fn reset(&mut self, py: Python<'_>, seed: u64) -> PyResult<()> {
        self.master = seed;
        let plan = Plan { game: &self.game, master: seed, n_envs: self.n_envs, record: self.record };
        let (game, sd) = (&self.game, self.game.state_dim());
        let mut obs = writable(self.observations.bind(py))?;
        let mut term = writable(self.terminations.bind(py))?;
        let mut rounds = writable(self.rounds.bind(py))?;
        let obs = obs.as_slice_mut().expect("contiguous");
        term.as_slice_mut().expect("contiguous").fill(false);
        rounds.as_slice_mut().expect("contiguous").fill(0);
        for (i, (slot, o)) in self.slots.iter_mut().zip(obs.chunks_exact_mut(sd)).enumerate() {
            slot.started = 0;
            Self::start(plan, i, slot);
            game.observe_all(&slot.state.positions, o);
        }
        Ok(())
    }

    /// Plays one round in every env with `actions` (`[num_envs, n_agents]` integers), writing
    /// the buffers in place.
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArray2<'_, i64>) -> PyResult<()> {
        let (n, d) = (self.game.n_agents(), self.game.obs_dim());
        if actions.shape() != [self.n_envs, n] {
            return Err(PyValueError::new_err(format!(
                "actions must have shape ({}, {n}) (num_envs, n_agents), got {:?}",
                self.n_envs,
                actions.shape()
            )));
        }
        if self.slots.first().is_some_and(|s| s.state.positions.is_empty()) {
            return Err(PyRuntimeError::new_err("step() before reset(): call reset() first"));
        }
        let actions =
            actions.as_slice().map_err(|_| PyValueError::new_err("actions must be a C-contiguous array"))?;
        // Moves first (a bad action refuses the whole step before any game moves).
        let mut joint = Vec::with_capacity(actions.len());
        for (k, &a) in actions.iter().enumerate() {
            joint.push(to_move(&self.game, k % n, a, || format!("actions[{}, {}]", k / n, k % n))?);
        }
        let (record, plan) = (
            self.record,
            Plan { game: &self.game, master: self.master, n_envs: self.n_envs, record: self.record },
        );
        let mut obs = writable(self.observations.bind(py))?;
        let mut last = writable(self.final_observations.bind(py))?;
        let mut rewards = writable(self.rewards.bind(py))?;
        let mut term = writable(self.terminations.bind(py))?;
        let mut rounds = writable(self.rounds.bind(py))?;
        let (obs, last, rewards) = (
            obs.as_slice_mut().expect("contiguous"),
            last.as_slice_mut().expect("contiguous"),
            rewards.as_slice_mut().expect("contiguous"),
        );
        let (term, rounds) =
            (term.as_slice_mut().expect("contiguous"), rounds.as_slice_mut().expect("contiguous"));
        let slots = &mut self.slots;
        let pool = &self.pool;
        let sd = n * d;
        py.detach(|| match pool {
            None => {
                for (i, (((((slot, j), o), l), r), (t, k))) in slots
                    .iter_mut()
                    .zip(joint.chunks_exact(n))
                    .zip(obs.chunks_exact_mut(sd))
                    .zip(last.chunks_exact_mut(sd))
                    .zip(rewards.chunks_exact_mut(n))
                    .zip(term.iter_mut().zip(rounds.iter_mut()))
                    .enumerate()
                {
                    let rows = Rows { obs: o, last: l, rewards: r, term: t, round: k };
                    Self::step_one(plan, i, slot, j, rows);
                }
            }
            Some(pool) => pool.install(|| {
                slots
                    .par_iter_mut()
                    .zip(joint.par_chunks_exact(n))
                    .zip(obs.par_chunks_exact_mut(sd))
                    .zip(last.par_chunks_exact_mut(sd))
                    .zip(rewards.par_chunks_exact_mut(n))
                    .zip(term.par_iter_mut().zip(rounds.par_iter_mut()))
                    .enumerate()
                    .with_min_len(256)
                    .for_each(|(i, (((((slot, j), o), l), r), (t, k)))| {
                        let rows = Rows { obs: o, last: l, rewards: r, term: t, round: k };
                        Self::step_one(plan, i, slot, j, rows);
                    });
            }),
        });
        if record {
            // In env order, whatever the threads did.
            self.finished.extend(self.slots.iter_mut().filter_map(|s| s.done.take()));
        }
        Ok(())
    }

    /// The observations buffer, `[num_envs, n_agents, obs_dim]`.
    #[getter]
    fn observations(&self, py: Python<'_>) -> Py<PyArray3<f32>> {
        self.observations.clone_ref(py)
    }

    /// The ended games' last observations, `[num_envs, n_agents, obs_dim]`.
    #[getter]
    fn final_observations(&self, py: Python<'_>) -> Py<PyArray3<f32>> {
        self.final_observations.clone_ref(py)
    }

    /// The rewards buffer, `[num_envs, n_agents]`.
    #[getter]
    fn rewards(&self, py: Python<'_>) -> Py<PyArray2<f32>> {
        self.rewards.clone_ref(py)
    }

    /// Whether each env's game ended this step (capture, or escape after `max_steps`).
    #[getter]
    fn terminations(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.terminations.clone_ref(py)
    }

    /// Always false: the game has no cut-off beyond its own end (see the module's docs).
    #[getter]
    fn truncations(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.truncations.clone_ref(py)
    }

    /// Rounds played in each env's current game.
    #[getter]
    fn rounds(&self, py: Python<'_>) -> Py<PyArray1<i32>> {
        self.rounds.clone_ref(py)
    }

    /// The seed of each env's current game.
    #[getter]
    fn seeds(&self) -> Vec<u64> {
        self.slots.iter().map(|s| s.seed).collect()
    }

    /// The global state of every env, `[num_envs, state_dim]` (a new array: the state is the
    /// observations, concatenated in agent order).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let state = PyArray2::<f32>::zeros(py, [self.n_envs, self.game.state_dim()], false);
        let obs = self.observations.bind(py).readonly();
        state
            .readwrite()
            .as_slice_mut()
            .expect("contiguous")
            .copy_from_slice(obs.as_slice().expect("contiguous"));
        Ok(state)
    }

    /// The games finished since the last call (with `record=True`), in the order they ended
    /// (env order within a step).
    fn take_games(&mut self) -> Games {
        Games::from_records(self.game.clone(), std::mem::take(&mut self.finished))
    }
}
