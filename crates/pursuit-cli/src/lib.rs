//! The `pursuit` command line: one module per subcommand, each a thin layer that parses its
//! arguments, calls the libraries and writes artefacts.
//!
//! Standard output is written only through [`say`], so that a closed pipe (`pursuit render G
//! --ascii | head -1`) ends the command quietly instead of panicking (see `main.rs`).
#![deny(clippy::print_stdout)]

pub mod commands;
pub mod doc;
pub mod progress;

use clap::{Parser, Subcommand};

/// Pursuit-evasion games on a grid: simulate, render, solve exactly, measure exploitability, benchmark.
#[derive(Debug, Parser)]
#[command(name = "pursuit", version, about, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Play a set of games between two players and write them as a folder of game records.
    Simulate(commands::simulate::Args),
    /// Train pursuers and evader together by MADDPG self-play.
    Train(commands::train::Args),
    /// Play test games with a training run's learned players.
    Eval(commands::eval::Args),
    /// Draw one game of a folder as PNG and SVG, or as ASCII frames in the terminal.
    Render(commands::render::Args),
    /// Label, describe and cluster a folder of games: the paper's behaviour analysis.
    Analyze(commands::analyze::Args),
    /// Solve a bounded game exactly: V+ and V- of every state.
    Solve(commands::solve::Args),
    /// Measure either side (or both) against its exact best response and the exact optimum.
    Exploit(commands::exploit::Args),
    /// The capacity check: actors that imitate the exact optimal players on every state.
    Imitate(commands::imitate::Args),
    /// Reproduce the paper: every experiment of configs/ trained, tested, analysed and solved,
    /// then report.html and report.md.
    Reproduce(commands::reproduce::Args),
    /// The headline of a sweep over seeds (`python -m pursuit.sweep`): every number with its
    /// 95% confidence interval beside the paper's, figures with error bars.
    Report(commands::report::Args),
    /// Measure a hot path.
    Bench(commands::bench::Args),
}

/// Writes `text` and a newline to standard output. A closed pipe gives an error whose root
/// cause is [`std::io::ErrorKind::BrokenPipe`], on which the binary exits quietly; any other
/// failure says it was standard output (the command's files are written by then).
pub fn say(text: impl std::fmt::Display) -> anyhow::Result<()> {
    use anyhow::Context as _;
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")
        .and_then(|()| out.flush())
        .map_err(anyhow::Error::from)
        .context("writing the summary to standard output")
}

/// A usage error of clap's (`rendered`, several lines) on one line, as every refusal is: its
/// first line, with the items clap lists under it (the missing arguments) joined onto it, and
/// without its usage and tip lines.
pub fn usage_line(rendered: &str) -> String {
    let mut lines = rendered.lines();
    let mut line = lines.next().unwrap_or("error: invalid arguments").trim_end().to_owned();
    let items: Vec<&str> = lines.take_while(|l| l.starts_with("  ")).map(str::trim).collect();
    if !items.is_empty() && !items[0].starts_with("tip:") {
        line = format!("{} {}", line.trim_end_matches(':'), items.join(", "));
        line = line.replacen("provided ", "provided: ", 1);
    }
    line
}

/// Whether `err` comes from writing to a closed standard output.
pub fn is_closed_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate(args) => commands::simulate::run(args),
        Command::Render(args) => commands::render::run(args),
        Command::Train(args) => commands::train::run(args),
        Command::Eval(args) => commands::eval::run(args),
        Command::Analyze(args) => commands::analyze::run(args),
        Command::Solve(args) => commands::solve::run(args),
        Command::Exploit(args) => commands::exploit::run(args),
        Command::Imitate(args) => commands::imitate::run(args),
        Command::Reproduce(args) => commands::reproduce::run(args),
        Command::Report(args) => commands::report::run(args),
        Command::Bench(args) => commands::bench::run(args),
    }
}
