//! `pursuit render`: one game of a folder as PNG and SVG, or as ASCII frames.

use anyhow::{Context, bail};
use pursuit_env::records::read_folder;
use pursuit_io::output::{Kind, Marker};
use pursuit_plot::render::render_game;
use std::path::PathBuf;
use std::time::Duration;

/// `DIR/figures`, the games render drew of a folder.
pub const FIGURES: Kind = Kind::whole("figures");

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
    /// Replace existing files at `--out` (the default DIR/figures/game-N files, which render
    /// wrote itself, are always replaced).
    #[arg(long)]
    overwrite: bool,
    /// Print the game as ASCII frames instead of drawing it.
    #[arg(long)]
    ascii: bool,
    /// With --ascii: pause between frames, in milliseconds (0 prints all frames at once; at
    /// most 10000).
    #[arg(long, default_value_t = 0)]
    delay_ms: u64,
}

/// Runs `pursuit render`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.delay_ms > 10_000 {
        bail!("--delay-ms {}: give 0 to 10000 milliseconds between frames", args.delay_ms);
    }
    let set = read_folder(&args.dir).context("reading the games")?;
    let record = set.games.get(args.game).with_context(|| {
        format!(
            "--game {}: the folder has {} games (0 to {})",
            args.game,
            set.games.len(),
            set.games.len().saturating_sub(1)
        )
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
            crate::say(format!("step {t}/{}{moves}\n{}", record.steps(), record.ascii_frame(&game, t)))?;
            if args.delay_ms > 0 {
                std::thread::sleep(Duration::from_millis(args.delay_ms));
            }
        }
        crate::say(&title)?;
        return Ok(());
    }
    let name = format!("game-{}", args.game);
    let (prefix, figures) = match &args.out {
        Some(prefix) => (prefix.clone(), None),
        None => (args.dir.join("figures").join(&name), Some(args.dir.join("figures"))),
    };
    let (png, svg) = figure_files(&prefix);
    match &figures {
        // DIR/figures is render's own folder: its marker lists what it drew there.
        Some(dir) => {
            let marker = Marker::read(dir).or_else(|| legacy_figures(dir));
            if dir.exists() && marker.as_ref().is_none_or(|m| m.kind() != FIGURES.name) {
                bail!(
                    "{} exists but pursuit render did not make it; give --out to draw elsewhere",
                    dir.display()
                );
            }
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            let mut files = marker.map(|m| m.files).unwrap_or_default();
            for f in [format!("{name}.png"), format!("{name}.svg")] {
                if !files.contains(&f) {
                    files.push(f);
                }
            }
            files.sort();
            Marker::new(&FIGURES, "render", files)
                .write(dir)
                .with_context(|| format!("writing into {}", dir.display()))?;
        }
        None => {
            if !matches!(prefix.components().next_back(), Some(std::path::Component::Normal(_))) {
                bail!("--out {}: give a path ending in a file name, e.g. figures/game-3", prefix.display());
            }
            for f in [&png, &svg] {
                if f.exists() && !args.overwrite {
                    bail!(
                        "--out: {} already exists (choose another prefix or pass --overwrite)",
                        f.display()
                    );
                }
                if f.is_dir() {
                    bail!("--out: {} is a folder", f.display());
                }
            }
            if let Some(parent) = prefix.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
            }
        }
    }
    render_game(&game, record, &title, &png, &svg)?;
    if figures.is_none() {
        list_in_marker(&png, &svg)?;
    }
    crate::say(format!("{}\n{}", png.display(), svg.display()))?;
    Ok(())
}

/// The PNG and SVG of `--out PREFIX`: `PREFIX.png` and `PREFIX.svg`, the prefix kept whole
/// (`fig.v2` gives `fig.v2.png`); a prefix that already ends in `.png` or `.svg` names the
/// files.
fn figure_files(prefix: &std::path::Path) -> (PathBuf, PathBuf) {
    let stem = match prefix.extension().and_then(|e| e.to_str()) {
        Some("png" | "svg") => prefix.with_extension(""),
        _ => prefix.to_owned(),
    };
    let with = |ext: &str| {
        let mut name = stem.as_os_str().to_owned();
        name.push(format!(".{ext}"));
        PathBuf::from(name)
    };
    (with("png"), with("svg"))
}

/// Figures drawn with `--out` into a folder that pursuit wrote (a folder of games, say) are
/// listed in that folder's marker, under its lock, so that replacing the folder later takes
/// them for its own.
fn list_in_marker(png: &std::path::Path, svg: &std::path::Path) -> anyhow::Result<()> {
    let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) else { return Ok(()) };
    let names: Vec<String> = [png, svg]
        .iter()
        .map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default())
        .collect();
    pursuit_io::output::add_to_marker(dir, &names, "render")
        .with_context(|| format!("listing the figures in {}'s marker", dir.display()))?;
    Ok(())
}

/// A `figures/` folder drawn by a version of render that wrote no marker: only `game-N.png`
/// and `game-N.svg` files in it. Its marker, as if it had one.
fn legacy_figures(dir: &std::path::Path) -> Option<Marker> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).ok()? {
        let name = entry.ok()?.file_name().to_string_lossy().into_owned();
        let stem = name.strip_suffix(".png").or_else(|| name.strip_suffix(".svg"))?;
        let n = stem.strip_prefix("game-")?;
        if n.is_empty() || !n.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        files.push(name);
    }
    Some(Marker::new(&FIGURES, "render", files))
}
