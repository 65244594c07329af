//! `pursuit solve`: the exact values of every state of a bounded game.

use super::ConfigArgs;
use anyhow::Context;
use pursuit::scenario::{Scenario, Uses};
use pursuit_solver::output::{self, SolveSummary};
use std::path::PathBuf;

/// Arguments of `pursuit solve`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    config: ConfigArgs,
    /// Output folder: values.csv (grids up to 8 x 8), values.bin, summary.json.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write only summary.json (the value tables of a 20 x 20 game take 128 MB).
    #[arg(long)]
    summary_only: bool,
    /// Replace an existing output folder.
    #[arg(long)]
    overwrite: bool,
}

/// Runs `pursuit solve`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (_, game) = Scenario::load(&args.config.config, &args.config.set, Uses::game("solve"))?;
    let claim = super::claim(
        &args.out,
        &output::SOLUTION,
        "solve",
        args.overwrite,
        std::slice::from_ref(&args.config.config),
    )?;
    let solution = pursuit_solver::solve(&game)?;
    let summary: SolveSummary = output::summarize(&game, &solution);
    claim
        .write(|tmp| -> anyhow::Result<()> {
            if !args.summary_only {
                if output::writes_csv(&game) {
                    output::write_values_csv(&tmp.join("values.csv"), &solution)
                        .context("writing values.csv")?;
                }
                output::write_values_bin(&tmp.join("values.bin"), &game, &solution)
                    .context("writing values.bin")?;
            }
            let mut text = serde_json::to_string_pretty(&summary)?;
            text.push('\n');
            std::fs::write(tmp.join("summary.json"), text).context("writing summary.json")?;
            Ok(())
        })
        .with_context(|| format!("writing {}", args.out.display()))?;
    crate::say(format!(
        "solved {} states ({} placements, {} tabulated over {} symmetries) in {:.2} s: max V+ {}, mean V+ {:.2}, capture guaranteed within {} rounds from {:.1}% of random starts -> {}",
        summary.states,
        summary.placements,
        summary.representatives.unwrap_or(summary.placements),
        summary.symmetries,
        solution.seconds,
        summary.max_v_upper,
        summary.mean_v_upper,
        game.config().max_steps,
        100.0 * summary.guaranteed_share,
        args.out.display()
    ))?;
    Ok(())
}
