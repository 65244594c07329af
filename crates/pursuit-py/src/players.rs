//! The project's players from Python: any player the command line names, acting on batches of
//! observations.

use crate::settings::{Rules, value_error};
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray3, PyUntypedArrayMethods};
use pursuit::players::PlayerSpec;
use pursuit_env::seed::{GameRng, stream_rng_id};
use pursuit_env::{Boundary, Game, Move, Policy, Pos, Side, State, Status};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// One side's player.
#[pyclass(module = "pursuit._native")]
pub struct Player {
    game: Game,
    policy: Box<dyn Policy>,
    side: Side,
    /// Whether the player's move depends on the round (the best responses plan to the end).
    needs_round: bool,
    rng: GameRng,
}

fn side_of(name: &str) -> PyResult<Side> {
    match name {
        "pursuers" => Ok(Side::Pursuers),
        "evader" => Ok(Side::Evader),
        _ => Err(PyValueError::new_err(format!("side must be \"pursuers\" or \"evader\", got \"{name}\""))),
    }
}

#[pymethods]
impl Player {
    /// The player `name` (as `pursuit simulate --pursuers/--evader` names them) for `side` of
    /// `rules`' game; `best-response` answers the fixed player `against` of the other side.
    /// The player's randomness (the `random` player's) is stream `seed`.
    #[new]
    #[pyo3(signature = (rules, name, side, against=None, seed=0))]
    fn new(
        py: Python<'_>,
        rules: &Rules,
        name: &str,
        side: &str,
        against: Option<&str>,
        seed: u64,
    ) -> PyResult<Self> {
        let side = side_of(side)?;
        let game = rules.game.clone();
        let spec: PlayerSpec = name
            .parse()
            .map_err(|e: pursuit::players::PlayerSpecError| PyValueError::new_err(e.to_string()))?;
        let policy = py.detach(|| pursuit::players::build_side(&game, side, name, against));
        let policy = policy.map_err(value_error)?;
        Ok(Self {
            needs_round: matches!(spec, PlayerSpec::BestResponse),
            rng: stream_rng_id(seed, 0x706c_6179),
            policy,
            side,
            game,
        })
    }

    /// The player's name.
    #[getter]
    fn name(&self) -> String {
        self.policy.name()
    }

    /// Number of agents the player moves.
    #[getter]
    fn n_moves(&self) -> usize {
        self.side.agents(&self.game).len()
    }

    /// The moves of the player's agents in each of a batch of games, from their observations
    /// (`[batch, n_agents, obs_dim]`, as the environments give them) and, for the players that
    /// plan to the end of the game, the rounds played (`[batch]`). Returns `[batch, n_moves]`.
    #[pyo3(signature = (observations, rounds=None))]
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        observations: PyReadonlyArray3<'py, f32>,
        rounds: Option<PyReadonlyArray1<'py, i64>>,
    ) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let g = &self.game;
        let (n, d) = (g.n_agents(), g.obs_dim());
        let shape = observations.shape();
        if shape[1..] != [n, d] {
            return Err(PyValueError::new_err(format!(
                "observations must have shape (batch, {n}, {d}) (batch, n_agents, obs_dim), got {shape:?}"
            )));
        }
        let batch = shape[0];
        let rounds = match &rounds {
            Some(r) if r.len() != batch => {
                return Err(PyValueError::new_err(format!(
                    "rounds has {} entries for a batch of {batch}",
                    r.len()
                )));
            }
            Some(r) => Some(r.as_slice().map_err(|_| PyValueError::new_err("rounds must be contiguous"))?),
            None if self.needs_round => {
                return Err(PyValueError::new_err(format!(
                    "{} plans to the end of the game: pass rounds (the env's rounds played)",
                    self.policy.name()
                )));
            }
            None => None,
        };
        let obs = observations
            .as_slice()
            .map_err(|_| PyValueError::new_err("observations must be C-contiguous"))?;
        let agents = self.side.agents(g);
        let k = agents.len();
        let out = PyArray2::<i64>::zeros(py, [batch, k], false);
        let mut out_rw = out.readwrite();
        let out_slice = out_rw.as_slice_mut().expect("contiguous");
        let mut state = State { positions: Vec::with_capacity(n), t: 0, status: Status::Running };
        let mut moves = vec![Move::Stay; k];
        let max_steps = g.config().max_steps;
        for b in 0..batch {
            // Agent 0's observation holds every position.
            g.positions_from_observation_checked(0, &obs[b * n * d..b * n * d + d], &mut state.positions)
                .map_err(|e| PyValueError::new_err(format!("observations[{b}] of {}: {e}", g.agent_id(0))))?;
            if let Some(bad) = state.positions.iter().position(|&p| !reachable(g, p)) {
                return Err(PyValueError::new_err(format!(
                    "observations[{b}]: {} would be on {}, not a cell of this game (observations of another game?)",
                    g.agent_id(bad),
                    state.positions[bad]
                )));
            }
            state.t = match rounds {
                Some(r) => u32::try_from(r[b]).ok().filter(|&t| t < max_steps).ok_or_else(|| {
                    PyValueError::new_err(format!("rounds[{b}] must be 0 to {}, got {}", max_steps - 1, r[b]))
                })?,
                None => 0,
            };
            self.policy.act(g, &state, &mut self.rng, &mut moves);
            for (o, m) in out_slice[b * k..(b + 1) * k].iter_mut().zip(&moves) {
                *o = m.index() as i64;
            }
        }
        drop(out_rw);
        Ok(out)
    }
}

/// Whether an agent can stand on `p`: a free cell of the grid, or beyond an open side.
fn reachable(game: &Game, p: Pos) -> bool {
    match game.config().boundary {
        Boundary::Bounded => game.in_grid(p) && game.is_free(p),
        Boundary::Semi => p.x >= 0 && p.y >= 0 && p.z >= 0 && (!game.in_grid(p) || game.is_free(p)),
        Boundary::Free => !game.in_grid(p) || game.is_free(p),
    }
}
