//! The figures the suite draws itself, as steps of the plan: each experiment's example games
//! (the paper's Figs. 16 and 17) into `NAME/examples/`, and Fig. 14 (the same starts under
//! shared and individual reward) into `fig14/`, the 3-D experiments' V+ beside their 2-D
//! counterparts' into `three-d/`. Each step draws into its folder and writes
//! the folder's marker last, which marks the step done.

use super::results::Results;
use super::stats::LazyComparison;
use anyhow::Context;
use pursuit_io::output::{MARKER, Marker};
use std::path::{Path, PathBuf};

/// The example games of an experiment: the first captured and the first escaped test game.
pub(crate) fn example_games(r: &Results) -> Vec<usize> {
    [true, false]
        .into_iter()
        .filter_map(|captured| r.games.games.iter().position(|g| g.outcome.captured == captured))
        .collect()
}

/// The PNG of example game `g` in experiment folder `dir`.
pub(crate) fn example_png(dir: &Path, g: usize) -> PathBuf {
    dir.join("examples").join(format!("game-{g}.png"))
}

/// The step's output that marks it done: its folder's marker.
pub(crate) fn done(folder: &Path) -> PathBuf {
    folder.join(MARKER)
}

/// Draws the example games of experiment `name` (folder `dir`).
pub(crate) fn draw_examples(name: &str, dir: &Path, r: &Results) -> anyhow::Result<()> {
    let folder = dir.join("examples");
    std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
    for g in example_games(r) {
        let record = &r.games.games[g];
        let title = format!("{name}, test game {g}: {}", record.outcome.describe(&r.game));
        let png = example_png(dir, g);
        pursuit_plot::render::render_game(&r.game, record, &title, &png, &png.with_extension("svg"))?;
    }
    mark(&folder)
}

/// The games Fig. 14 draws: up to two starts with a lazy pursuer under shared reward only.
pub(crate) fn fig14_games(shared: &Results, individual: &Results) -> Vec<usize> {
    LazyComparison::of(shared, individual).only_first(2)
}

/// The PNG of Fig. 14's game `g` under reward mode `tag` (`shared` or `individual`).
pub(crate) fn fig14_png(out: &Path, g: usize, tag: &str) -> PathBuf {
    out.join("fig14").join(format!("game-{g}-{tag}.png"))
}

/// Draws Fig. 14 into `out/fig14/`.
pub(crate) fn draw_fig14(out: &Path, shared: &Results, individual: &Results) -> anyhow::Result<()> {
    let folder = out.join("fig14");
    std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
    for g in fig14_games(shared, individual) {
        for (tag, r) in [("shared", shared), ("individual", individual)] {
            let record = &r.games.games[g];
            let title = format!("game {g}, {tag} reward: {}", record.outcome.describe(&r.game));
            let png = fig14_png(out, g, tag);
            pursuit_plot::render::render_game(&r.game, record, &title, &png, &png.with_extension("svg"))?;
        }
    }
    mark(&folder)
}

/// The figure of the V+ of the 3-D experiments' test starts beside their 2-D counterparts'.
pub(crate) fn v_upper_png(out: &Path) -> PathBuf {
    out.join(super::THREE_D).join("v-upper.png")
}

/// The sets of [`v_upper_png`]: each 3-D experiment's and its 2-D counterpart's V+ of the test
/// starts (from the exploitability step, which solves them), each experiment once, the 3-D one
/// first; experiments without it are left out.
pub(crate) fn v_upper_sets(exps: &[super::Experiment], results: &[Results]) -> Vec<(String, Vec<u32>)> {
    let mut sets: Vec<(String, Vec<u32>)> = Vec::new();
    for i in (0..exps.len()).filter(|&i| exps[i].game.dims() == 3) {
        for k in std::iter::once(i).chain(super::plane_counterpart(exps, i)) {
            let Some(p) = results[k].exploit_pursuers() else { continue };
            let (e, dims) = (&exps[k], exps[k].game.dims());
            let name = format!("{} ({dims}-D, {})", e.name, super::sections::describe(e.game.config()));
            if sets.iter().all(|(n, _)| *n != name) {
                sets.push((name, p.starts.iter().filter_map(|s| s.v_upper).map(u32::from).collect()));
            }
        }
    }
    sets
}

/// Draws the 3-D figures into `out/three-d/`.
pub(crate) fn draw_three_d(
    out: &Path,
    exps: &[super::Experiment],
    results: &[Results],
) -> anyhow::Result<()> {
    let folder = out.join(super::THREE_D);
    std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
    let sets = v_upper_sets(exps, results);
    if !sets.is_empty() {
        let png = v_upper_png(out);
        pursuit_plot::distribution::Distributions {
            title: "The exact capture time V+ of the test starts, 3-D beside 2-D",
            x_label: "V+ (rounds to capture under optimal play)",
            sets: &sets,
        }
        .save(&png, &png.with_extension("svg"))?;
    }
    mark(&folder)
}

/// Marks a folder of figures as reproduce's own (its marker lists what is in it), so that
/// replacing the suite later knows them; written last, it marks the step done.
fn mark(dir: &Path) -> anyhow::Result<()> {
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    files.sort();
    Marker::new(&super::SUITE_FIGURES, "reproduce", files)
        .write(dir)
        .with_context(|| format!("writing into {}", dir.display()))
}
