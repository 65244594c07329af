//! `pursuit analyze`: label, describe and cluster a folder of games.

use anyhow::Context;
use pursuit::scenario::Uses;
use pursuit_analysis::analysis::analyze;
use pursuit_analysis::outputs::write_report;
use pursuit_env::records::read_folder;
use std::path::PathBuf;
use std::time::Instant;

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
    let claim = super::claim(&out, "analyze", args.overwrite, &inputs)?;
    let t0 = Instant::now();
    let set = read_folder(&args.dir).context("reading the games")?;
    let game = set.game.clone().validate()?;
    pursuit_env::limits::check_memory(
        format!("the analysis of {} games", set.games.len()),
        scenario.analysis.memory_bytes(&game, set.games.len()),
        "analyse fewer games, or set analysis.features = \"histogram\"",
    )?;
    let t_read = t0.elapsed().as_secs_f64();
    let config = pursuit_env::Valid::new(scenario.analysis.clone())?;
    let analysis = analyze(&game, &set.games, &config);
    let t_analyze = t0.elapsed().as_secs_f64() - t_read;
    let source = format!("{} ({} vs {})", args.dir.display(), set.run.pursuers, set.run.evader);
    let head = claim
        .write(|tmp| -> anyhow::Result<_> {
            Ok(write_report(tmp, &game, &set.games, &analysis, &scenario.analysis, &source)?)
        })
        .with_context(|| format!("writing {}", out.display()))?;
    let t_total = t0.elapsed().as_secs_f64();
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
        "{} games, {} captured, {} with a lazy pursuer; {clusters}\nread {t_read:.2} s, analysed {t_analyze:.2} s, total {t_total:.2} s -> {}",
        head.games,
        head.captured,
        head.lazy_games,
        out.join("analysis.md").display()
    ))?;
    Ok(())
}
