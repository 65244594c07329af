//! `pursuit analyze`: label, describe and cluster a folder of games.

use pursuit::scenario::Uses;
use std::path::PathBuf;

/// Arguments of `pursuit analyze`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A folder of games (from `simulate`, `eval` or `exploit`).
    dir: PathBuf,
    /// The scenario file whose `[analysis]` table sets the analysis (the game comes from the
    /// folder; `--set analysis.k=4` and the like change the analysis).
    #[command(flatten)]
    config: super::OptionalConfigArgs,
    /// Output folder (default: DIR/analysis; must not exist, unless `--overwrite`).
    #[arg(long, value_name = "OUT")]
    out: Option<PathBuf>,
    /// Replace an existing output folder (one that pursuit wrote).
    #[arg(long)]
    overwrite: bool,
}

/// The settings `pursuit analyze` uses: the `[analysis]` table only.
pub const USES: Uses = Uses { command: "analyze", game: false, analysis: true, train: false };

/// Runs `pursuit analyze`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = args.config.read(USES)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("analysis"));
    let mut inputs = vec![args.dir.clone()];
    inputs.extend(args.config.config.clone());
    let claim = super::claim(&out, &pursuit_analysis::outputs::ANALYSIS, "analyze", args.overwrite, &inputs)?;
    let done = pursuit::analyze::analyze_folder(&args.dir, &scenario.analysis, claim)?;
    let head = &done.headline;
    let clusters = match (head.k, &head.clustering_skipped) {
        (Some(k), _) => format!(
            "K = {k} (knee {}): {}",
            head.knee.map_or("-".into(), |k| k.to_string()),
            head.strategies.join("; ")
        ),
        (None, Some(why)) => format!("no clustering ({why})"),
        _ => String::new(),
    };
    crate::say(format!(
        "{} games, {} captured, {} with a lazy pursuer; {clusters}\nread {:.2} s, analysed {:.2} s, total {:.2} s -> {}\n  \
         stages: {}; report {:.2} s (in {})",
        head.games,
        head.captured,
        head.lazy_games,
        done.read_s,
        done.analyze_s,
        done.total_s,
        out.join("analysis.md").display(),
        done.timings.stages.line(),
        done.timings.report,
        out.join(pursuit::analyze::TimingsFile::NAME).display(),
    ))?;
    Ok(())
}
