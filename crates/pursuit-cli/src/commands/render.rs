//! `pursuit render`: one game of a folder as PNG and SVG, or as ASCII frames.

use anyhow::Context;
use pursuit_analysis::render::render_game;
use pursuit_env::records::read_folder;
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `pursuit render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A folder of games written by `pursuit simulate` (or `eval`).
    dir: PathBuf,
    /// Which game (the `game` column).
    #[arg(long, default_value_t = 0)]
    game: usize,
    /// Output path without extension (default: DIR/figures/game-N); writes .png and .svg.
    #[arg(long, value_name = "PREFIX")]
    out: Option<PathBuf>,
    /// Print the game as ASCII frames instead of drawing it.
    #[arg(long)]
    ascii: bool,
    /// With --ascii: pause between frames, in milliseconds (0 prints all frames at once).
    #[arg(long, default_value_t = 0)]
    delay_ms: u64,
}

/// Runs `pursuit render`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let set = read_folder(&args.dir).with_context(|| format!("reading games from {}", args.dir.display()))?;
    let record = set.games.get(args.game).with_context(|| {
        format!("--game {}: the folder has {} games (0..{})", args.game, set.games.len(), set.games.len())
    })?;
    let game = set.game.clone().validate()?;
    let outcome = record.outcome.describe(&game);
    let title = format!("game {}: {} vs {}, {outcome}", args.game, set.run.pursuers, set.run.evader);
    if args.ascii {
        for t in 0..=record.steps() {
            let moves = if t < record.steps() {
                let m: Vec<String> = record.moves_at(t).iter().map(|m| m.to_string()).collect();
                format!("  moves: {}", m.join(" "))
            } else {
                String::new()
            };
            println!("step {t}/{}{moves}\n{}", record.steps(), record.ascii_frame(&game, t));
            if args.delay_ms > 0 {
                std::thread::sleep(Duration::from_millis(args.delay_ms));
            }
        }
        println!("{title}");
        return Ok(());
    }
    let prefix = args.out.unwrap_or_else(|| args.dir.join("figures").join(format!("game-{}", args.game)));
    if let Some(parent) = prefix.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    }
    let (png, svg) = (prefix.with_extension("png"), prefix.with_extension("svg"));
    render_game(&game, record, &title, &png, &svg)?;
    println!("{}\n{}", png.display(), svg.display());
    Ok(())
}
