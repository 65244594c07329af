//! The Python binding of pursuit (`import pursuit`): a thin layer over the library crates.
//!
//! The Python package (`python/pursuit`) holds the PettingZoo and Gymnasium classes; this
//! module, `pursuit._native`, holds what they call:
//!
//! - [`settings::Rules`]: a validated game from a scenario file and settings;
//! - [`env::Core`]: one game (for `pursuit.ParallelEnv`);
//! - [`vector::VecCore`]: many games stepped at once into numpy buffers (`pursuit.VectorEnv`);
//! - [`players::Player`]: the project's players acting on batches of observations;
//! - [`records::Games`], [`records::write_folder`], [`records::check_folder`]: folders of games;
//! - [`analysis::analyze`]: the behaviour analysis of a folder;
//! - [`stats::interval`], [`stats::improvement`]: numbers over seeds with their intervals;
//! - [`sweep::sweep_load`], [`sweep::sweep_jobs`], [`sweep::sweep_check`], [`sweep::job_finished`]:
//!   the sweep model, for the Ray runner.
//!
//! Every rule, check and error message is the library's; a refusal is a `ValueError` with the
//! command line's text.

mod analysis;
mod env;
mod moves;
mod players;
mod records;
mod render;
mod settings;
mod stats;
mod sweep;
mod vector;

use pyo3::prelude::*;

/// The seed of game `game` of a set with master seed `master` (`pursuit simulate --seed
/// MASTER` gives its game `g` this seed).
#[pyfunction]
fn game_seed(master: u64, game: u64) -> u64 {
    pursuit_env::seed::game_seed(master, game)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<settings::Rules>()?;
    m.add_class::<env::Core>()?;
    m.add_class::<vector::VecCore>()?;
    m.add_class::<players::Player>()?;
    m.add_class::<records::Games>()?;
    m.add_function(wrap_pyfunction!(records::write_folder, m)?)?;
    m.add_function(wrap_pyfunction!(records::check_folder, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::analyze, m)?)?;
    m.add_function(wrap_pyfunction!(game_seed, m)?)?;
    m.add_function(wrap_pyfunction!(settings::check_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(settings::set_argument, m)?)?;
    m.add_function(wrap_pyfunction!(stats::interval, m)?)?;
    m.add_function(wrap_pyfunction!(stats::improvement, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_load, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_check, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_jobs, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::job_finished, m)?)?;
    m.add("RULES_VERSION", pursuit_env::RULES_VERSION)?;
    m.add("MOVES", pursuit_env::Move::PLANE.iter().map(|m| m.name()).collect::<Vec<_>>())?;
    m.add("MOVES_3D", pursuit_env::Move::SPACE.iter().map(|m| m.name()).collect::<Vec<_>>())?;
    Ok(())
}
