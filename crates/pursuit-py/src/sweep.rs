//! The sweep model (`pursuit::sweep`) for the Ray runner, `python -m pursuit.sweep`: the
//! sweep file read and checked, its jobs and their command lines, and "finished", all the
//! library's, so that the runner and `pursuit report` cannot disagree on what a sweep is.
//! Results cross as JSON (the runner's dataclasses are built from it).

use pursuit::sweep::{Sweep, finished};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

fn read(path: &Path) -> PyResult<Sweep> {
    Sweep::read(path).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The folder of scenario files of the sweep file `path`: its `configs`, relative to the file.
fn configs(path: &Path, sweep: &Sweep) -> PathBuf {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    // Resolved as the runner always resolved it (Python's `Path.resolve()`), so that a job's
    // command line, and the suite it resumes, stay the same.
    let configs = sweep.configs_in(dir);
    configs.canonicalize().or_else(|_| std::path::absolute(&configs)).unwrap_or(configs)
}

/// The sweep file `path`, read and checked, as JSON: `name`, `configs` (resolved),
/// `experiments`, `seeds`, `args`, `objective`, `points` (each a list of `[path, value]`).
#[pyfunction]
pub fn sweep_load(path: PathBuf) -> PyResult<String> {
    let sweep = read(&path)?;
    let mut value = serde_json::to_value(&sweep).expect("a sweep serialises");
    value["configs"] = serde_json::Value::String(configs(&path, &sweep).display().to_string());
    value["jobs"] = serde_json::Value::from(sweep.job_count());
    Ok(value.to_string())
}

/// Every experiment of the sweep file `path` with every point's settings, checked as the jobs'
/// `reproduce` will check them (a `ValueError` naming the file and the setting).
#[pyfunction]
pub fn sweep_check(py: Python<'_>, path: PathBuf) -> PyResult<()> {
    let sweep = read(&path)?;
    let configs = configs(&path, &sweep);
    py.detach(|| sweep.check(&configs)).map_err(|e| PyValueError::new_err(pursuit::error_line(&e)))
}

/// The jobs of the sweep file `path` run into `out` with `binary`, as JSON: each with `id`,
/// `experiment`, `point` (its index, or null), `seed`, `sets`, `argv`, `out`, `log`.
#[pyfunction]
pub fn sweep_jobs(path: PathBuf, out: PathBuf, binary: &str) -> PyResult<String> {
    let sweep = read(&path)?;
    let jobs = sweep.jobs(&configs(&path, &sweep), &out, binary);
    Ok(serde_json::to_string(&jobs).expect("jobs serialise"))
}

/// Whether the job whose `reproduce` folder is `out` is finished.
#[pyfunction]
pub fn job_finished(out: PathBuf) -> bool {
    finished(&out)
}
