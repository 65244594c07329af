//! One game stepped from Python: the core of `pursuit.ParallelEnv` (the Python class keeps the
//! PettingZoo bookkeeping; the rules, observations, rewards and records are here).

use crate::moves::to_move;
use crate::records::Games;
use crate::settings::Rules;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pursuit_env::seed::{Stream, stream_rng};
use pursuit_env::{Game, GameRecord, Move, Outcome, Pos, StartConfig, State};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// One game: its state, the game so far (for rendering and records), and the games finished
/// since the last `take_games` when recording.
#[pyclass(module = "pursuit._native")]
pub struct Core {
    game: Game,
    state: State,
    seed: u64,
    /// Positions of every step so far, flat `[(t + 1) * n_agents]`.
    positions: Vec<Pos>,
    /// Moves of every round so far, flat `[t * n_agents]`.
    moves: Vec<Move>,
    joint: Vec<Move>,
    rewards: Vec<f32>,
    obs: Vec<f32>,
    record: bool,
    finished: Vec<GameRecord>,
}

impl Core {
    fn observations<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        self.game.observe_all(&self.state.positions, &mut self.obs);
        let (n, d) = (self.game.n_agents(), self.game.obs_dim());
        let array = PyArray2::<f32>::zeros(py, [n, d], false);
        array.readwrite().as_slice_mut().expect("a new array is contiguous").copy_from_slice(&self.obs);
        array
    }

    /// A game has been started: the state, the records and the pictures exist only then.
    fn started(&self, what: &str) -> PyResult<()> {
        if self.positions.is_empty() {
            return Err(PyRuntimeError::new_err(format!("{what} before reset(): call reset() first")));
        }
        Ok(())
    }

    fn so_far(&self) -> GameRecord {
        GameRecord {
            seed: self.seed,
            n_agents: self.game.n_agents(),
            positions: self.positions.clone(),
            moves: self.moves.clone(),
            outcome: Outcome::of(&self.game, &self.state),
        }
    }
}

#[pymethods]
impl Core {
    /// A game of `rules`; with `record`, every finished game is kept for `take_games`.
    #[new]
    #[pyo3(signature = (rules, record=false))]
    fn new(rules: &Rules, record: bool) -> Self {
        let game = rules.game.clone();
        let n = game.n_agents();
        Self {
            state: State::default(),
            seed: 0,
            positions: Vec::new(),
            moves: Vec::new(),
            joint: vec![Move::Stay; n],
            rewards: vec![0.0; n],
            obs: vec![0.0; game.state_dim()],
            record,
            finished: Vec::new(),
            game,
        }
    }

    /// Starts the game with seed `seed`: the start `pursuit simulate` gives the game of that
    /// seed (the configured start, if any, else a random one from the seed's start stream),
    /// or `start` (`{"pursuers": [[x, y], ...], "evader": [x, y]}`), checked. Returns every
    /// agent's observation, `[n_agents, obs_dim]`.
    #[pyo3(signature = (seed, start=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
        start: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let state = match start {
            None => self.game.reset(&mut stream_rng(seed, Stream::Start)),
            Some(start) => {
                let value = crate::settings::toml_value("options[\"start\"]", start)?;
                let parsed: StartConfig = value.try_into().map_err(|e: toml::de::Error| {
                    PyValueError::new_err(format!(
                        "options[\"start\"] must be {{\"pursuers\": [[x, y], ...], \"evader\": [x, y]}}: {}",
                        e.message()
                    ))
                })?;
                self.game
                    .state_at(parsed.positions())
                    .map_err(|e| PyValueError::new_err(format!("options[\"start\"] {e}")))?
            }
        };
        self.state = state;
        self.seed = seed;
        self.positions.clear();
        self.positions.extend_from_slice(&self.state.positions);
        self.moves.clear();
        Ok(self.observations(py))
    }

    /// Plays one round with one action per agent (pursuers, then the evader). Returns the
    /// observations `[n_agents, obs_dim]`, the rewards and whether the game ended.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<i64>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Vec<f32>, bool)> {
        self.started("step()")?;
        if self.state.status.is_done() {
            return Err(PyRuntimeError::new_err(
                "step() after the game ended: call reset() to start a new game",
            ));
        }
        let n = self.game.n_agents();
        if actions.len() != n {
            return Err(PyValueError::new_err(format!(
                "{} actions given, the game has {n} agents",
                actions.len()
            )));
        }
        for (i, &a) in actions.iter().enumerate() {
            self.joint[i] = to_move(&self.game, i, a, || "step".to_owned())?;
        }
        let status = self.game.step(&mut self.state, &self.joint);
        self.game.rewards_into(&self.state, &mut self.rewards);
        self.moves.extend_from_slice(&self.joint);
        self.positions.extend_from_slice(&self.state.positions);
        let done = status.is_done();
        if done && self.record {
            let record = self.so_far();
            self.finished.push(record);
        }
        Ok((self.observations(py), self.rewards.clone(), done))
    }

    /// The global state: every observation concatenated in agent order, `[state_dim]`.
    fn state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        self.started("state()")?;
        self.game.observe_all(&self.state.positions, &mut self.obs);
        Ok(PyArray1::from_slice(py, &self.obs))
    }

    /// Rounds played in this game.
    #[getter]
    fn round(&self) -> u32 {
        self.state.t
    }

    /// The current positions, `[(x, y), ...]` in agent order (`(x, y, z)` in a 3-D game).
    #[getter]
    fn positions(&self, py: Python<'_>) -> PyResult<Vec<Py<PyTuple>>> {
        let d = self.game.dims();
        self.state.positions.iter().map(|p| Ok(PyTuple::new(py, &p.coords()[..d])?.unbind())).collect()
    }

    /// The seed of this game.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// How the game stands: `running`, or the outcome in words (`captured by pursuer_1 at
    /// step 9 (corner)`, `escaped after 50 steps`).
    fn outcome(&self) -> String {
        if self.state.status.is_done() {
            Outcome::of(&self.game, &self.state).describe(&self.game)
        } else {
            "running".to_owned()
        }
    }

    /// The current step as text (`pursuit render`'s frame: `.` free, `#` blocked, digits the
    /// pursuers, `E` the evader, `X` a capture), with a header line.
    fn ansi(&self) -> PyResult<String> {
        self.started("render()")?;
        let record = self.so_far();
        let t = record.steps();
        Ok(format!("step {t}: {}\n{}", self.outcome(), record.ascii_frame(&self.game, t)))
    }

    /// The game so far drawn as `pursuit render` draws a game (the grid, the paths, the
    /// agents, a legend), `[height, width, 3]` uint8.
    fn rgb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        self.started("render()")?;
        let record = self.so_far();
        let title = format!("step {}: {}", record.steps(), self.outcome());
        let ((h, w), pixels) =
            crate::render::rgb(&self.game, &record, &title).map_err(PyRuntimeError::new_err)?;
        let array = PyArray3::<u8>::zeros(py, [h, w, 3], false);
        array.readwrite().as_slice_mut().expect("a new array is contiguous").copy_from_slice(&pixels);
        Ok(array)
    }

    /// The games finished since the last call (with `record=True`), as a set to write.
    fn take_games(&mut self) -> Games {
        Games::from_records(self.game.clone(), std::mem::take(&mut self.finished))
    }
}
