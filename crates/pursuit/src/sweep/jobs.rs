//! A sweep's jobs and their folders: the one layout every front end uses.
//!
//! A sweep folder `OUT` holds `sweep.toml` (the sweep file it runs, recorded when it started),
//! `jobs/` and `logs/`. Job `EXP/seed-S` (or `EXP/point-K/seed-S` when the sweep varies
//! settings) is the command line `pursuit reproduce --configs CONFIGS --only EXP --set seed=S
//! [--set PATH=VALUE ...] [ARGS] --out OUT/jobs/EXP/[point-K/]seed-S`, its log
//! `OUT/logs/EXP/[point-K/]seed-S.log`. A job is finished when its `report.md` exists
//! (`reproduce` writes it last).

use super::Sweep;
use super::SweepError;
use std::path::{Path, PathBuf};

/// The file a sweep folder records its sweep in.
pub const RECORDED: &str = "sweep.toml";

/// One job of a sweep: one resumable command line with its own folder.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Job {
    /// `EXP/seed-S` or `EXP/point-K/seed-S`.
    pub id: String,
    /// The experiment.
    pub experiment: String,
    /// The point's index, when the sweep varies settings.
    pub point: Option<usize>,
    /// The seed.
    pub seed: u64,
    /// The `--set` arguments: the seed, then the point's settings.
    pub sets: Vec<String>,
    /// The whole command line, the binary first.
    pub argv: Vec<String>,
    /// Its `reproduce` folder.
    pub out: PathBuf,
    /// Its log.
    pub log: PathBuf,
}

impl Job {
    /// Whether the job is finished: its `report.md` exists.
    pub fn finished(&self) -> bool {
        finished(&self.out)
    }

    /// The experiment's folder inside the job's `reproduce` folder.
    pub fn experiment_dir(&self) -> PathBuf {
        self.out.join(&self.experiment)
    }

    /// The point as `point-K`, when there is one.
    pub fn point_name(&self) -> Option<String> {
        self.point.map(|k| format!("point-{k}"))
    }
}

/// Whether the `reproduce` folder `out` of a job is finished.
pub fn finished(out: &Path) -> bool {
    out.join("report.md").is_file()
}

impl Sweep {
    /// Every job of the sweep run into `out` with `binary`, experiments x points x seeds, in
    /// that order. `configs` is the folder of scenario files (the sweep file's `configs`,
    /// resolved against the file's folder).
    pub fn jobs(&self, configs: &Path, out: &Path, binary: &str) -> Vec<Job> {
        let mut jobs = Vec::with_capacity(self.job_count());
        for experiment in &self.experiments {
            for (k, point) in self.points.iter().enumerate() {
                for &seed in &self.seeds {
                    let (id, point_index) = match self.has_points() {
                        true => (format!("{experiment}/point-{k}/seed-{seed}"), Some(k)),
                        false => (format!("{experiment}/seed-{seed}"), None),
                    };
                    let mut sets = vec![format!("seed={seed}")];
                    sets.extend(point.sets());
                    let job_out = out.join("jobs").join(&id);
                    let mut argv = vec![
                        binary.to_owned(),
                        "reproduce".into(),
                        "--configs".into(),
                        configs.display().to_string(),
                        "--only".into(),
                        experiment.clone(),
                    ];
                    for s in &sets {
                        argv.extend(["--set".to_owned(), s.clone()]);
                    }
                    argv.extend(self.args.iter().cloned());
                    argv.extend(["--out".to_owned(), job_out.display().to_string()]);
                    jobs.push(Job {
                        log: out.join("logs").join(format!("{id}.log")),
                        id,
                        experiment: experiment.clone(),
                        point: point_index,
                        seed,
                        sets,
                        argv,
                        out: job_out,
                    });
                }
            }
        }
        jobs
    }
}

/// A sweep folder as `pursuit report` reads it: its recorded sweep, the jobs that are finished
/// and those that are not, and any folder under `jobs/` that is no job of the sweep.
#[derive(Clone, Debug)]
pub struct SweepFolder {
    /// The recorded sweep.
    pub sweep: Sweep,
    /// Finished jobs, in the sweep's order.
    pub finished: Vec<Job>,
    /// Jobs not finished (or not started).
    pub unfinished: Vec<Job>,
    /// Folders under `jobs/` that are not a job of the sweep (a copy, a renamed seed).
    pub strangers: Vec<PathBuf>,
}

impl SweepFolder {
    /// Reads the sweep folder `dir`.
    pub fn read(dir: &Path) -> Result<SweepFolder, SweepError> {
        let recorded = dir.join(RECORDED);
        if !recorded.is_file() {
            return Err(SweepError::NotASweep { dir: dir.to_owned() });
        }
        let sweep = Sweep::read(&recorded)?;
        // The report never runs a job: the binary and the configs only fill the command lines.
        let jobs = sweep.jobs(&sweep.configs, dir, "pursuit");
        let (finished, unfinished): (Vec<Job>, Vec<Job>) = jobs.iter().cloned().partition(Job::finished);
        let mut strangers = Vec::new();
        let root = dir.join("jobs");
        let known = |p: &Path| jobs.iter().any(|j| j.out == p);
        let prefix = |p: &Path| jobs.iter().any(|j| j.out.starts_with(p));
        let mut stack = vec![root.clone()];
        while let Some(here) = stack.pop() {
            let Ok(entries) = std::fs::read_dir(&here) else { continue };
            let mut entries: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
            entries.sort();
            for p in entries {
                if known(&p) || p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')) {
                    continue;
                }
                if p.is_dir() && prefix(&p) {
                    stack.push(p);
                } else {
                    strangers.push(p);
                }
            }
        }
        Ok(SweepFolder { sweep, finished, unfinished, strangers })
    }
}
