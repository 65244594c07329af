//! The behaviour analysis of a folder of games into an output folder: what `pursuit analyze`
//! and the Python binding's `pursuit.analyze` both run.

use anyhow::Context;
use pursuit_analysis::analysis::{AnalysisConfig, Timings, analyze};
use pursuit_analysis::outputs::{Headline, write_report};
use pursuit_env::records::read_folder;
use pursuit_io::output::OutputDir;
use std::path::Path;
use std::time::Instant;

/// `timings.json` of an analysis folder: how long each part took, in seconds. Kept apart from
/// `analysis.json`, whose bytes depend only on the games and the settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimingsFile {
    /// Worker threads.
    pub threads: usize,
    /// Reading and checking the folder of games.
    pub read: f64,
    /// The analysis's stages ([`Timings`]; t-SNE runs beside the K-means stages).
    pub stages: Timings,
    /// Writing the tables, the figures and `analysis.md`.
    pub report: f64,
}

impl TimingsFile {
    /// The file's name in an analysis folder.
    pub const NAME: &'static str = "timings.json";

    /// Reads `timings.json` of analysis folder `dir`.
    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        Ok(pursuit_io::files::read_json(&dir.join(Self::NAME))?)
    }
}

/// What one analysis did: its headline and how long each part took.
#[derive(Clone, Debug)]
pub struct Analyzed {
    /// The headline numbers (`analysis.json`).
    pub headline: Headline,
    /// Each stage's seconds (also written to `timings.json`).
    pub timings: TimingsFile,
    /// Seconds reading and checking the folder of games.
    pub read_s: f64,
    /// Seconds in the analysis itself.
    pub analyze_s: f64,
    /// Seconds in all, writing included.
    pub total_s: f64,
}

/// Reads the games of `dir` (checked whole), analyses them with `config` and writes every
/// table, figure and `analysis.md` into `out`, a folder claimed before any work (so that a
/// refused output costs nothing and a failure leaves no half-written folder).
pub fn analyze_folder(dir: &Path, config: &AnalysisConfig, out: OutputDir) -> anyhow::Result<Analyzed> {
    let t0 = Instant::now();
    let set = read_folder(dir).context("reading the games")?;
    let game = set.game.clone().validate()?;
    pursuit_io::limits::check_memory(
        format!("the analysis of {} games", set.games.len()),
        config.memory_bytes(&game, set.games.len()),
        "analyse fewer games, or set analysis.features = \"histogram\"",
    )?;
    let read_s = t0.elapsed().as_secs_f64();
    let valid = pursuit_env::Valid::new(config.clone())?;
    let analysis = analyze(&game, &set.games, &valid);
    let analyze_s = t0.elapsed().as_secs_f64() - read_s;
    let source = format!("{} ({} vs {})", dir.display(), set.run.pursuers, set.run.evader);
    let shown = out.shown().to_owned();
    let mut timings = TimingsFile {
        threads: rayon::current_num_threads(),
        read: read_s,
        stages: analysis.timings,
        report: 0.0,
    };
    let headline = out
        .write(|tmp| -> anyhow::Result<_> {
            let t1 = Instant::now();
            let headline = write_report(tmp, &game, &set.games, &analysis, config, &source)?;
            timings.report = t1.elapsed().as_secs_f64();
            pursuit_io::files::write_file(
                &tmp.join(TimingsFile::NAME),
                serde_json::to_string_pretty(&timings)? + "\n",
            )?;
            Ok(headline)
        })
        .with_context(|| format!("writing {}", shown.display()))?;
    Ok(Analyzed { headline, timings, read_s, analyze_s, total_s: t0.elapsed().as_secs_f64() })
}
