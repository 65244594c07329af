//! The game's settings from Python: a scenario file, a `GameConfig`-shaped dict and keyword
//! overrides become the command line's `--set` overrides, read by the same loader, so every
//! rule is checked once and every refusal has the command line's words.

use pursuit::scenario::{Scenario, Uses};
use pursuit_env::{Boundary, Game};
use pyo3::exceptions::{PyFileExistsError, PyFileNotFoundError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;

/// An error of the library as a Python exception, on one line as the binary prints it: a
/// missing file or folder anywhere in its causes is a `FileNotFoundError`, an existing output
/// folder a `FileExistsError`, any other refusal a `ValueError`.
pub fn value_error(e: anyhow::Error) -> PyErr {
    use pursuit_env::RecordError;
    use pursuit_io::output::OutputError;
    let text = pursuit::error_line(&e);
    for cause in e.chain() {
        if matches!(cause.downcast_ref::<RecordError>(), Some(RecordError::Missing(_))) {
            return PyFileNotFoundError::new_err(text);
        }
        if matches!(cause.downcast_ref::<OutputError>(), Some(OutputError::AlreadyExists(_))) {
            return PyFileExistsError::new_err(text);
        }
    }
    PyValueError::new_err(text)
}

/// The argument `name` as a `T`, or a `TypeError` saying what it must be (`form`): a bool
/// or a float where an integer is wanted is refused, not converted.
pub(crate) fn extract<'a, 'py, T: FromPyObjectOwned<'py>>(
    name: &str,
    form: &str,
    v: &'a Bound<'py, PyAny>,
) -> PyResult<T> {
    let shown = || v.repr().map(|r| pursuit_io::files::short(&r.to_string())).unwrap_or_default();
    if v.is_instance_of::<PyBool>() || v.is_instance_of::<PyFloat>() {
        return Err(PyTypeError::new_err(format!("{name} must be {form}, got {}", shown())));
    }
    v.extract::<T>().map_err(|_| PyTypeError::new_err(format!("{name} must be {form}, got {}", shown())))
}

/// A Python value as a TOML value, for a `--set` override.
pub(crate) fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    // `bool` before `int`: in Python a bool is an int.
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    // Python ints, and integers of other kinds (numpy's) through `__index__`.
    if v.is_instance_of::<PyInt>() || v.hasattr("__index__")? && !v.is_instance_of::<PyFloat>() {
        return match v.extract::<i64>() {
            Ok(i) => Ok(toml::Value::Integer(i)),
            Err(_) => Err(PyValueError::new_err(format!(
                "{key}: {} is outside -2**63 to 2**63 - 1, the integers a setting holds",
                v.str()?
            ))),
        };
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    // A numpy scalar (np.float32(0.5), np.bool_): its Python value.
    if v.hasattr("dtype")?
        && v.hasattr("item")?
        && v.getattr("ndim").and_then(|n| n.extract::<usize>()).is_ok_and(|n| n == 0)
    {
        return toml_value(key, &v.call_method0("item")?);
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, item) in d.iter() {
            let k: String =
                k.extract().map_err(|_| PyTypeError::new_err(format!("{key}: keys must be strings")))?;
            let sub = format!("{key}.{k}");
            table.insert(k, toml_value(&sub, &item)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("tolist")? {
        let items: Vec<Bound<'_, PyAny>> = if v.hasattr("tolist")? {
            v.call_method0("tolist")?.try_iter()?.collect::<PyResult<_>>()?
        } else {
            v.try_iter()?.collect::<PyResult<_>>()?
        };
        let values = items
            .iter()
            .enumerate()
            .map(|(i, x)| toml_value(&format!("{key}[{i}]"), x))
            .collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(values));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: a setting is a number, a string, a bool, a list or a dict (got {})",
        v.get_type().name()?
    )))
}

/// `path=value` as a `--set` argument, the value written as a TOML literal (what the sweep's
/// job command lines carry).
#[pyfunction]
pub fn set_argument(path: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(format!("{path}={}", toml_value(path, value)?))
}

/// `settings` (a dict of the fields of table `table`, and `seed`) as `--set` overrides.
pub(crate) fn overrides(table: &str, settings: &Bound<'_, PyDict>) -> PyResult<Vec<String>> {
    let mut out = Vec::new();
    for (k, v) in settings.iter() {
        let k: String = k.extract()?;
        let path = if k == "seed" { k.clone() } else { format!("{table}.{k}") };
        out.push(set_argument(&path, &v)?);
    }
    Ok(out)
}

/// A validated game: its rules, the scenario's seed, and what the Python classes need to
/// describe it (agents, observation bounds).
#[pyclass(frozen, module = "pursuit._native")]
pub struct Rules {
    pub(crate) game: Game,
    pub(crate) seed: u64,
    pub(crate) name: String,
}

#[pymethods]
impl Rules {
    /// The scenario file `path` (or the defaults) with `settings` applied (game fields by
    /// name, and `seed`), checked as `pursuit simulate --config PATH --set ...` checks them.
    #[new]
    #[pyo3(signature = (path=None, settings=None))]
    fn new(path: Option<PathBuf>, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        // A seed is any unsigned 64-bit integer, more than a TOML integer holds: it is set
        // after the file is read, not as an override.
        let settings = settings.map(|s| s.copy()).transpose()?;
        let seed = match settings.as_ref().map(|s| s.get_item("seed")).transpose()?.flatten() {
            Some(v) => {
                let bad = || {
                    PyValueError::new_err(format!(
                        "seed must be an integer from 0 to 2**64 - 1, got {}",
                        v.repr().map(|r| r.to_string()).unwrap_or_default()
                    ))
                };
                if v.is_instance_of::<PyBool>() || v.is_instance_of::<PyFloat>() {
                    return Err(bad());
                }
                let seed: u64 = v.extract().map_err(|_| bad())?;
                settings.as_ref().map(|s| s.del_item("seed")).transpose()?;
                Some(seed)
            }
            None => None,
        };
        let sets = match &settings {
            Some(s) => overrides("game", s)?,
            None => Vec::new(),
        };
        let mut scenario =
            Scenario::read(path.as_deref(), &sets, Uses::game("python")).map_err(value_error)?;
        if let Some(seed) = seed {
            scenario.seed = seed;
        }
        let origin =
            path.as_ref().map_or("(the defaults with --set)".to_owned(), |p| p.display().to_string());
        let game = scenario.game.clone().validate().map_err(|e| {
            value_error(anyhow::Error::new(e).context(format!("invalid configuration {origin}")))
        })?;
        Ok(Self { game, seed: scenario.seed, name: scenario.name })
    }

    /// The scenario's master seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The scenario's name (empty without a file).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The agents' ids in agent order: `pursuer_0`, ..., `evader`.
    #[getter]
    fn agents(&self) -> Vec<String> {
        (0..self.game.n_agents()).map(|i| self.game.agent_id(i)).collect()
    }

    /// Number of pursuers.
    #[getter]
    fn n_pursuers(&self) -> usize {
        self.game.n_pursuers()
    }

    /// The number of moves, each agent's number of actions: 5, or 7 in a 3-D game.
    #[getter]
    fn n_moves(&self) -> usize {
        self.game.n_moves()
    }

    /// The coordinates per agent: 2, or 3 in a 3-D game (`depth` above 1).
    #[getter]
    fn dims(&self) -> usize {
        self.game.dims()
    }

    /// Length of one agent's observation.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.game.obs_dim()
    }

    /// Length of the global state.
    #[getter]
    fn state_dim(&self) -> usize {
        self.game.state_dim()
    }

    /// Rounds before the evader escapes.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.game.config().max_steps
    }

    /// The resolved `[game]` table as JSON (every field, defaults filled in).
    fn config_json(&self) -> String {
        serde_json::to_string(self.game.config()).expect("a game configuration serialises")
    }

    /// The bounds of agent `agent`'s observation, `(low, high)`: coordinates scaled as the
    /// observation scales them, over every cell an agent can reach (the grid; beyond an open
    /// side, as far as `max_steps` moves at the fastest speed go).
    fn observation_bounds(&self, agent: usize) -> PyResult<(Vec<f32>, Vec<f32>)> {
        let g = &self.game;
        if agent >= g.n_agents() {
            return Err(PyValueError::new_err(format!(
                "agent {agent}: the game has {} agents",
                g.n_agents()
            )));
        }
        let reach = i64::from(g.config().max_steps)
            * i64::from(g.config().pursuer_speed.max(g.config().evader_speed));
        // Per axis (two, or three in 3-D): the last cell of the box, and beyond an open side as
        // far as the agents can go.
        let sides = [g.width(), g.height(), g.depth()];
        let (lo, open) = match g.config().boundary {
            Boundary::Bounded => (0, 0),
            Boundary::Semi => (0, reach),
            Boundary::Free => (-reach, reach),
        };
        let hi: Vec<i64> = sides[..g.dims()].iter().map(|&side| i64::from(side) - 1 + open).collect();
        // The same arithmetic as the observation's, so that every observation is inside.
        let s = 1.0 / (sides.iter().copied().max().unwrap_or(2) - 1) as f32;
        let c = |v: i64| v as i32 as f32 * s;
        let mut low: Vec<f32> = hi.iter().map(|_| c(lo)).collect();
        let mut high: Vec<f32> = hi.iter().map(|&h| c(h)).collect();
        for _ in 1..g.n_agents() {
            low.extend(hi.iter().map(|&h| c(lo - h)));
            high.extend(hi.iter().map(|&h| c(h - lo)));
        }
        Ok((low, high))
    }
}

/// Checks the scenario file `path` with the `--set` overrides `sets` as `pursuit reproduce`
/// would (every table, and the game); returns the experiment's name.
#[pyfunction]
pub fn check_scenario(path: PathBuf, sets: Vec<String>) -> PyResult<String> {
    let uses = Uses { command: "reproduce", game: true, analysis: true, train: true };
    let (scenario, _) = Scenario::load(&path, &sets, uses).map_err(value_error)?;
    Ok(scenario.name)
}
