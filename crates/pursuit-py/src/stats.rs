//! Numbers over seeds with their uncertainty (`pursuit::uncertainty`), for Python.

use pursuit::uncertainty::{Aggregate, Bootstrap, Interval, Scores, probability_of_improvement};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn scores(name: &str, rows: &[Vec<f64>]) -> PyResult<Scores> {
    Scores::new(rows).map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

fn bootstrap(reps: usize, level: f64, seed: u64) -> PyResult<Bootstrap> {
    let b = Bootstrap { reps, level, seed };
    b.check().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(b)
}

fn triple(i: Interval) -> (f64, f64, f64) {
    (i.point, i.low, i.high)
}

/// `aggregate` (`mean`, `median`, `iqm`) of `scores` (`runs x tasks` rows) and its
/// stratified-bootstrap percentile interval: `(point, low, high)`.
#[pyfunction]
#[pyo3(signature = (scores, aggregate, reps=50_000, level=0.95, seed=0))]
pub fn interval(
    py: Python<'_>,
    scores: Vec<Vec<f64>>,
    aggregate: &str,
    reps: usize,
    level: f64,
    seed: u64,
) -> PyResult<(f64, f64, f64)> {
    let aggregate = match aggregate {
        "mean" => Aggregate::Mean,
        "median" => Aggregate::Median,
        "iqm" => Aggregate::Iqm,
        other => {
            return Err(PyValueError::new_err(format!(
                "aggregate must be 'mean', 'median' or 'iqm', got {other:?}"
            )));
        }
    };
    let s = self::scores("scores", &scores)?;
    let b = bootstrap(reps, level, seed)?;
    Ok(triple(py.detach(|| b.interval(&s, aggregate))))
}

/// The probability of improvement of `x` over `y` (`runs x tasks` rows each) and its
/// interval: `(point, low, high)`; with `reps=None`, the point alone (as a triple).
#[pyfunction]
#[pyo3(signature = (x, y, reps=50_000, level=0.95, seed=0))]
pub fn improvement(
    py: Python<'_>,
    x: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    reps: Option<usize>,
    level: f64,
    seed: u64,
) -> PyResult<(f64, f64, f64)> {
    let (x, y) = (scores("x", &x)?, scores("y", &y)?);
    let err = |e: pursuit::uncertainty::ScoresError| PyValueError::new_err(e.to_string());
    match reps {
        None => {
            let p = probability_of_improvement(&x, &y).map_err(err)?;
            Ok((p, p, p))
        }
        Some(reps) => {
            let b = bootstrap(reps, level, seed)?;
            Ok(triple(py.detach(|| b.improvement(&x, &y)).map_err(err)?))
        }
    }
}
