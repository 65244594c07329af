//! The sweep model: one library module that every front end of a sweep uses, so that they
//! cannot disagree on what a sweep is.
//!
//! - [`file`]: the sweep file, read and checked once ([`Sweep`]);
//! - [`jobs`]: the jobs, their command lines and folders, "finished", and a sweep folder as
//!   the report reads it ([`SweepFolder`]);
//! - [`measure`]: what one finished job measured, every value with its job's seed.
//!
//! The Ray runner (`python -m pursuit.sweep`) asks the binding for the sweep and its jobs; it
//! only schedules them. `pursuit report` reads the folder and the measurements here, keyed by
//! seed, and summarises them with [`crate::uncertainty`].

pub mod file;
pub mod jobs;
pub mod measure;

pub use file::{MAX_JOBS, Point, Sweep};
pub use jobs::{Job, RECORDED, SweepFolder, finished};
pub use measure::{Measured, Quantity, measure};

use crate::scenario::{Scenario, Uses};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a sweep cannot be read or run.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The sweep file (or folder) could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The sweep file breaks a rule.
    #[error("{path}: {rule}")]
    File {
        /// The file.
        path: PathBuf,
        /// The rule it breaks.
        rule: String,
    },
    /// A folder given as a sweep folder is not one.
    #[error("{dir} holds no {RECORDED}: not a sweep folder of `python -m pursuit.sweep run FILE --out DIR`")]
    NotASweep {
        /// The folder.
        dir: PathBuf,
    },
}

/// The `reproduce` settings every job uses (each experiment file's tables).
const USES: Uses = Uses { command: "reproduce", game: true, analysis: true, train: true };

impl Sweep {
    /// Checks every experiment with every point's settings as its jobs' `reproduce` will check
    /// them, before any job starts: the scenario file exists in `configs`, and the settings are
    /// known paths with valid values. Each (experiment, point) is checked once.
    pub fn check(&self, configs: &Path) -> anyhow::Result<()> {
        for experiment in &self.experiments {
            let path = configs.join(format!("{experiment}.toml"));
            if !path.is_file() {
                anyhow::bail!("experiment {experiment:?}: no scenario file {}", path.display());
            }
            for point in &self.points {
                let mut sets = vec![format!("seed={}", self.seeds[0])];
                sets.extend(point.sets());
                sets.extend(self.shared_sets());
                Scenario::load(&path, &sets, USES)?;
            }
        }
        Ok(())
    }
}
