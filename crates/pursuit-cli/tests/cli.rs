//! The `pursuit` command line, run as a user runs it.

use std::fs;
mod common;

use common::{pursuit, root};
use std::path::{Path, PathBuf};
use std::process::Output;

fn config(name: &str) -> String {
    root().join("configs").join(name).display().to_string()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A refused command: exit status 2, one line on standard error naming the problem, and no
/// output folder left behind.
fn assert_refused(out: &Output, words: &[&str], no_dir: &Path) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one-line reason, got: {stderr}");
    for w in words {
        assert!(stderr.contains(w), "'{stderr}' should mention '{w}'");
    }
    assert!(!no_dir.exists(), "{} was left behind", no_dir.display());
    let parent = no_dir.parent().unwrap();
    if parent.exists() {
        let leftovers: Vec<_> = fs::read_dir(parent).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(leftovers.is_empty(), "left behind: {leftovers:?}");
    }
}

#[test]
fn simulate_writes_a_complete_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let run = pursuit(&["simulate", "--config", &config("tiny.toml"), "--games", "40", "--out", path(&out)]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    for f in [
        "trajectories.csv",
        "games.csv",
        "trajectories.parquet",
        "games.parquet",
        "config.toml",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["games"], 40);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("40 games, greedy vs random"), "{stdout}");
    // The folder reads back.
    pursuit_env::records::read_folder(&out).unwrap();
}

#[test]
fn simulate_output_does_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut folders = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let run = pursuit(&[
            "simulate",
            "--config",
            &config("e3-obstacles.toml"),
            "--pursuers",
            "random",
            "--evader",
            "greedy",
            "--games",
            "300",
            "--seed",
            "9",
            "--threads",
            threads,
            "--out",
            path(&out),
        ]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let mut files: Vec<(PathBuf, Vec<u8>)> = fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| (p.file_name().unwrap().into(), fs::read(&p).unwrap()))
            .collect();
        files.sort();
        folders.push(files);
    }
    assert_eq!(folders[0].len(), 7, "six tables and files, and the marker");
    assert_eq!(folders[0], folders[1]);
}

#[test]
fn set_overrides_reach_the_game() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let run = pursuit(&[
        "simulate",
        "--config",
        &config("tiny.toml"),
        "--set",
        "game.width=7",
        "--set",
        "game.boundary=semi",
        "--games",
        "3",
        "--out",
        path(&out),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(text.contains("width = 7") && text.contains("boundary = \"semi\""), "{text}");
}

#[test]
fn a_missing_config_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o").join("sim");
    let run = pursuit(&["simulate", "--config", "no/such.toml", "--out", path(&out)]);
    assert_refused(&run, &["error:", "no/such.toml"], &out);
}

#[test]
fn a_malformed_config_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    fs::write(&bad, "[game\nwidth = 3\n").unwrap();
    let out = dir.path().join("o").join("sim");
    let run = pursuit(&["simulate", "--config", path(&bad), "--out", path(&out)]);
    assert_refused(&run, &["bad.toml", "not valid TOML"], &out);
}

#[test]
fn an_unknown_key_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    fs::write(&bad, "[game]\nspeed = 3\n").unwrap();
    let out = dir.path().join("o").join("sim");
    let run = pursuit(&["simulate", "--config", path(&bad), "--out", path(&out)]);
    assert_refused(&run, &["game.speed", "unknown field"], &out);
    let run = pursuit(&[
        "simulate",
        "--config",
        &config("tiny.toml"),
        "--set",
        "gmae.width=3",
        "--out",
        path(&out),
    ]);
    assert_refused(&run, &["gmae", "unknown field"], &out);
}

#[test]
fn an_invalid_value_is_refused_with_its_rule() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o").join("sim");
    let run = pursuit(&[
        "simulate",
        "--config",
        &config("tiny.toml"),
        "--set",
        "game.pursuer_speed=0",
        "--out",
        path(&out),
    ]);
    assert_refused(&run, &["game.pursuer_speed must be at least 1"], &out);
}

#[test]
fn an_unknown_player_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o").join("sim");
    let run =
        pursuit(&["simulate", "--config", &config("tiny.toml"), "--evader", "clever", "--out", path(&out)]);
    assert_refused(&run, &["--evader", "unknown player 'clever'", "random, greedy"], &out);
}

#[test]
fn an_existing_output_folder_is_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    fs::create_dir(&out).unwrap();
    fs::write(out.join("keep.txt"), "mine").unwrap();
    let run = pursuit(&["simulate", "--config", &config("tiny.toml"), "--games", "2", "--out", path(&out)]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("already exists"));
    assert_eq!(fs::read_to_string(out.join("keep.txt")).unwrap(), "mine");
}

#[test]
fn render_draws_png_and_svg_and_ascii_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let run = pursuit(&[
        "simulate",
        "--config",
        &config("tiny.toml"),
        "--games",
        "3",
        "--evader",
        "greedy",
        "--out",
        path(&out),
    ]);
    assert!(run.status.success());
    let run = pursuit(&["render", path(&out), "--game", "2"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let png = fs::read(out.join("figures/game-2.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = fs::read_to_string(out.join("figures/game-2.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("game 2"));
    let run = pursuit(&["render", path(&out), "--game", "1", "--ascii"]);
    let text = String::from_utf8_lossy(&run.stdout);
    let games = fs::read_to_string(out.join("games.csv")).unwrap();
    let steps: usize = games.lines().nth(2).unwrap().split(',').nth(2).unwrap().parse().unwrap();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("step ")).count(),
        steps + 1,
        "one frame per step:\n{text}"
    );
    // 5 x 4 grid: each frame has 4 rows of 5 cells, the obstacle drawn as '#'.
    let frame: Vec<&str> = text.lines().skip(1).take(4).collect();
    assert!(frame.iter().all(|l| l.len() == 5), "{frame:?}");
    assert!(frame[3].ends_with('#'), "the obstacle at (4, 0) is bottom right: {frame:?}");
    let run = pursuit(&["render", path(&out), "--game", "3"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("has 3 games"));
}

#[test]
fn render_refuses_a_folder_that_is_not_one() {
    let dir = tempfile::tempdir().unwrap();
    let run = pursuit(&["render", path(dir.path())]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("config.toml is missing"));
}

#[test]
fn bench_env_reports_a_rate() {
    let run = pursuit(&["bench", "env", "--rounds", "100000", "--repeats", "1"]);
    assert!(run.status.success());
    let text = String::from_utf8_lossy(&run.stdout);
    let rate = common::figure(&text, "M agent-steps/s");
    let per_round = common::figure(&text, "ns per round");
    // The two figures are one measurement: 3 agents per round.
    assert!((rate * per_round / 3e3 - 1.0).abs() < 0.02, "{rate} M/s and {per_round} ns: {text}");
}

#[test]
fn bench_writes_its_figures_as_json_and_never_replaces_a_file() {
    use pursuit_cli::commands::bench::BenchFile;
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("env.json");
    let run = pursuit(&["bench", "env", "--rounds", "100000", "--repeats", "1", "--json", path(&json)]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    let file: BenchFile = serde_json::from_str(&fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(file.bench, "env");
    let names: Vec<&str> = file.figures.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["agent_steps_per_s", "round_ns"]);
    // The file holds the printed figures.
    let printed = common::figure(&text, "M agent-steps/s");
    assert!((file.figures[0].value / 1e6 - printed).abs() < 0.051, "{} vs {printed}", file.figures[0].value);
    let solve = dir.path().join("solve.json");
    let run = pursuit(&[
        "bench",
        "solve",
        "--set",
        "game.width=5",
        "--set",
        "game.height=4",
        "--repeats",
        "1",
        "--json",
        path(&solve),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let file: BenchFile = serde_json::from_str(&fs::read_to_string(&solve).unwrap()).unwrap();
    assert_eq!((file.bench.as_str(), file.figures[0].unit.as_str()), ("solve", "s"));
    assert!(file.figures[0].value > 0.0);
    // An existing file is refused before any work, and left as it was.
    fs::write(&json, "mine").unwrap();
    let run = pursuit(&["bench", "env", "--rounds", "1000", "--repeats", "1", "--json", path(&json)]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("the file exists"));
    assert_eq!(fs::read_to_string(&json).unwrap(), "mine");
}

#[test]
fn analyze_writes_the_report_with_every_section_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let run = pursuit(&[
        "simulate",
        "--config",
        &config("e1-default.toml"),
        "--pursuers",
        "greedy",
        "--evader",
        "greedy",
        "--games",
        "120",
        "--out",
        path(&out),
    ]);
    assert!(run.status.success());
    let run = pursuit(&["analyze", path(&out), "--set", "analysis.restarts=3", "--set", "analysis.k=3"]);
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(text.contains("K = 3"), "{text}");
    let a = out.join("analysis");
    let md = fs::read_to_string(a.join("analysis.md")).unwrap();
    for section in [
        "## Single actions",
        "## Cooperative actions",
        "## Behaviours (Table 3)",
        "## Clustering",
        "## Strategies (Table 4",
    ] {
        assert!(md.contains(section), "analysis.md lacks {section}");
    }
    for f in [
        "labels.csv",
        "coop.csv",
        "coop_table.csv",
        "behaviours.csv",
        "strategies.csv",
        "elbow.csv",
        "clusters.csv",
        "features.csv",
        "analysis.json",
    ] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    // Each stage's time, in a file of its own: analysis.json holds no timing.
    let t = pursuit::analyze::TimingsFile::read(&a).unwrap();
    let s = t.stages;
    assert!(t.threads >= 1 && t.read >= 0.0 && t.report > 0.0, "{t:?}");
    let stages = s.labels + s.features + s.elbow + s.fit + s.mixture + s.scores;
    assert!(s.labels > 0.0 && s.elbow > 0.0 && s.tsne > 0.0 && stages <= s.total + 1e-6, "{t:?}");
    assert!(!std::fs::read_to_string(a.join("analysis.json")).unwrap().contains("elbow\""));
    for fig in ["coop_heatmap", "elbow", "tsne", "panels", "strategy-1", "strategy-2", "strategy-3"] {
        for ext in ["png", "svg"] {
            assert!(a.join(format!("figures/{fig}.{ext}")).is_file(), "{fig}.{ext} missing");
        }
    }
    // Every CSV is well formed: as many fields in each row as in the header, strategy names
    // with commas quoted.
    for f in ["strategies.csv", "behaviours.csv", "clusters.csv", "coop.csv", "elbow.csv"] {
        let mut reader = csv::Reader::from_path(a.join(f)).unwrap();
        let width = reader.headers().unwrap().len();
        for row in reader.records() {
            assert_eq!(row.unwrap().len(), width, "{f}: a row of another width");
        }
    }
    // labels.csv: one row per pursuer and step before the last.
    let games = pursuit_env::records::read_folder(&out).unwrap();
    let steps: usize = games.games.iter().map(|g| g.steps()).sum();
    let rows = fs::read_to_string(a.join("labels.csv")).unwrap().lines().count() - 1;
    assert_eq!(rows, 2 * steps);
    // A bad analysis key is refused.
    let run = pursuit(&["analyze", path(&out), "--set", "analysis.kk=3"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("analysis.kk"));
}

#[test]
fn bench_analyze_refuses_to_time_a_clustering_that_did_not_run() {
    // Five games are too few to cluster: the time would be of less than it claims.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let run = pursuit(&["bench", "analyze", "--games", "5", "--out", path(&out)]);
    assert_refused(&run, &["the clustering did not run", "at least", "--games"], &out);
    // Enough games: the figure is there and positive.
    let run = pursuit(&["bench", "analyze", "--games", "60"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    let analysis = common::figure(&text, "s, with the report");
    let total = common::figure(&text, "s\n");
    assert!(analysis <= total, "{text}");
    // Other players' games: greedy pursuers against a random evader play shorter games, and
    // the folder kept holds them; a player that does not exist is refused before the folder.
    let run = pursuit(&["bench", "analyze", "--games", "60", "--evader", "random", "--out", path(&out)]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stdout).contains("greedy vs random"));
    let steps = |dir: &std::path::Path| fs::read_to_string(dir.join("labels.csv")).unwrap().lines().count();
    let greedy = dir.path().join("greedy");
    assert!(pursuit(&["bench", "analyze", "--games", "60", "--out", path(&greedy)]).status.success());
    assert!(steps(&out) < steps(&greedy), "random evaders are caught sooner");
    let bad = dir.path().join("refused/bad");
    fs::create_dir(dir.path().join("refused")).unwrap();
    assert_refused(
        &pursuit(&["bench", "analyze", "--evader", "nobody", "--out", path(&bad)]),
        &["--evader"],
        &bad,
    );
}

#[test]
fn analyze_handles_three_pursuers_pair_by_pair() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim");
    let run = pursuit(&[
        "simulate",
        "--config",
        &config("e1-default.toml"),
        "--set",
        "game.n_pursuers=3",
        "--pursuers",
        "greedy",
        "--evader",
        "greedy",
        "--games",
        "60",
        "--out",
        path(&sim),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let run = pursuit(&["analyze", path(&sim)]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let a = sim.join("analysis");
    for pair in ["pursuer_0-pursuer_1", "pursuer_0-pursuer_2", "pursuer_1-pursuer_2"] {
        let table = fs::read_to_string(a.join(format!("coop_table-{pair}.csv"))).unwrap();
        // Six rows of counts, not all zero.
        let counts: u64 =
            table.lines().skip(1).flat_map(|l| l.split(',').skip(1).map(|v| v.parse::<u64>().unwrap())).sum();
        assert!(counts > 0, "{pair}: {table}");
        assert!(a.join(format!("figures/coop_heatmap-{pair}.png")).is_file());
    }
}
