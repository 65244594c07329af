//! The behaviour analysis of a folder of games into an output folder: what `pursuit analyze`
//! and the Python binding's `pursuit.analyze` both run.

use anyhow::Context;
use pursuit_analysis::analysis::{AnalysisConfig, analyze};
use pursuit_analysis::outputs::{Headline, write_report};
use pursuit_env::records::read_folder;
use pursuit_io::output::OutputDir;
use std::path::Path;
use std::time::Instant;

/// What one analysis did: its headline and how long each part took.
#[derive(Clone, Debug)]
pub struct Analyzed {
    /// The headline numbers (`analysis.json`).
    pub headline: Headline,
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
    let headline = out
        .write(|tmp| -> anyhow::Result<_> {
            Ok(write_report(tmp, &game, &set.games, &analysis, config, &source)?)
        })
        .with_context(|| format!("writing {}", shown.display()))?;
    Ok(Analyzed { headline, read_s, analyze_s, total_s: t0.elapsed().as_secs_f64() })
}
