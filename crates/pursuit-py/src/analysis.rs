//! The paper's behaviour analysis of a folder of games, run in-process.

use crate::settings::value_error;
use pursuit::scenario::{Scenario, Uses};
use pursuit_io::output::OutputDir;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The settings the analysis uses: the `[analysis]` table only.
const USES: Uses = Uses { command: "python analyze", game: false, analysis: true, train: false };

/// Analyses the games of `folder` into `out` (as `pursuit analyze FOLDER --out OUT`), with the
/// `[analysis]` table of the scenario file `config` (or the defaults) and `settings` (its fields
/// by name: `{"k": 4}`). Returns the headline as JSON and the seconds it took.
#[pyfunction]
#[pyo3(signature = (folder, out, config=None, settings=None, overwrite=false))]
pub fn analyze(
    py: Python<'_>,
    folder: PathBuf,
    out: PathBuf,
    config: Option<PathBuf>,
    settings: Option<&Bound<'_, PyDict>>,
    overwrite: bool,
) -> PyResult<(String, f64)> {
    let overrides = match settings {
        Some(s) => crate::settings::overrides("analysis", s)?,
        None => Vec::new(),
    };
    let scenario = Scenario::read(config.as_deref(), &overrides, USES).map_err(value_error)?;
    let mut inputs = vec![folder.clone()];
    inputs.extend(config);
    let claim =
        OutputDir::create(&out, &pursuit_analysis::outputs::ANALYSIS, "python analyze", overwrite, &inputs)
            .map_err(crate::records::output_error)?;
    let done = py
        .detach(|| pursuit::analyze::analyze_folder(&folder, &scenario.analysis, claim))
        .map_err(value_error)?;
    Ok((serde_json::to_string(&done.headline).expect("a headline serialises"), done.total_s))
}
