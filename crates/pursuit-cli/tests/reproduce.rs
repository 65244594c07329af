//! `pursuit reproduce` end to end on a tiny suite: killed part way, started again, it finishes
//! without losing work and writes a report with every section and figure; the report's replay
//! holds the test games it names, and in a headless browser every control gives the frame it
//! should.

mod common;

use common::{SMALL_TRAINING, ok, p, pursuit, refused, root};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Two experiments on the tiny grid: shared reward (E1) and individual reward (E2).
fn suite(dir: &Path) -> PathBuf {
    let configs = dir.join("configs");
    std::fs::create_dir_all(&configs).unwrap();
    // tiny.toml is the tests' game, left out of suites (`suite = false`); these copies are in.
    let tiny = std::fs::read_to_string(root().join("configs/tiny.toml"))
        .unwrap()
        .replace("suite = false", "suite = true");
    // The [paper] tables name the experiment each file plays (E1, E2): the report takes the
    // role from there and from the game, never from the file name.
    let e1 = tiny.replace("name = \"tiny\"", "name = \"e1-tiny\"")
        + "\n[paper]\nexperiment = \"E1\"\nsuccess = 0.999\nk = 4\nlazy = \"present\"\n";
    std::fs::write(configs.join("e1-tiny.toml"), e1).unwrap();
    let e2 = tiny
        .replace("name = \"tiny\"", "name = \"e2-tiny\"")
        .replace("[game]", "[game]\nreward_mode = \"individual\"")
        + "\n[paper]\nexperiment = \"E2\"\nlazy = \"disappear\"\n";
    std::fs::write(configs.join("e2-tiny.toml"), e2).unwrap();
    configs
}

fn args<'a>(configs: &'a Path, out: &'a Path, episodes: &'a str) -> Vec<&'a str> {
    let mut args =
        vec!["reproduce", "--configs", p(configs), "--out", p(out), "--episodes", episodes, "--games", "60"];
    args.extend(SMALL_TRAINING);
    args
}

/// Every file under `dir` (hidden ones too) and its bytes, lock files aside (they name the
/// last process that held them).
fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut files = std::collections::BTreeMap::new();
    let mut todo = vec![dir.to_owned()];
    while let Some(d) = todo.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                todo.push(path);
            } else if !path.to_string_lossy().ends_with("pursuit-lock") {
                files.insert(path.strip_prefix(dir).unwrap().to_owned(), std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// The complete lines (those ending in a newline) of `file`, empty if it is missing.
fn complete_lines(file: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap_or_default();
    let end = text.rfind('\n').map_or(0, |i| i + 1);
    text[..end].lines().map(str::to_owned).collect()
}

/// Starts `pursuit ARGS` and kills it once `metrics` has `rows` lines; returns its complete
/// lines at that moment.
fn kill_at(args: &[&str], metrics: &Path, rows: usize) -> Vec<String> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let count = || std::fs::read_to_string(metrics).map_or(0, |t| t.lines().count());
    while count() < rows {
        assert!(t0.elapsed() < Duration::from_secs(120), "not {rows} episodes after two minutes");
        assert!(child.try_wait().unwrap().is_none(), "the suite ended before {rows} episodes");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    complete_lines(metrics)
}

/// The episode numbers of a `metrics.csv`, checked to be 1..N once each.
fn episodes_once_each(metrics: &Path) -> u64 {
    let lines = complete_lines(metrics);
    let numbers: Vec<u64> =
        lines.iter().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert!(numbers.iter().zip(1..).all(|(&n, k)| n == k), "{}: episodes 1..N once each", metrics.display());
    numbers.len() as u64
}

/// The `resumed_at` episode of a training run's `summary.json`.
fn resumed_at(run: &Path) -> u64 {
    let text = std::fs::read_to_string(run.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    summary["resumed_at"].as_u64().unwrap_or_else(|| panic!("no resumed_at in {text}"))
}

#[test]
fn a_killed_reproduction_resumes_and_reports_every_section_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let configs = suite(dir.path());
    let out = dir.path().join("out");
    let (e1, e2) = (out.join("e1-tiny/run"), out.join("e2-tiny/run"));
    // Start, and kill the process once the first training is past its first periodic
    // checkpoint (every 100 episodes), so that rows past it must be cut on resuming.
    let killed_e1 = kill_at(&args(&configs, &out, "4000"), &e1.join("metrics.csv"), 160);
    assert!(!e1.join("summary.json").exists(), "killed before the training finished");
    assert!(!out.join("report.md").exists());

    // Started again with other settings: refused, and not a byte changed.
    let before = snapshot(&out);
    refused(&pursuit(&args(&configs, &out, "10")), &["was started with other settings"]);
    assert!(snapshot(&out) == before, "a refused start changed the suite folder");

    // Started again as before, and killed at a random point of the second training (printed,
    // and fixed by PURSUIT_TEST_KILL_AT to replay a failure).
    let at: usize =
        std::env::var("PURSUIT_TEST_KILL_AT").ok().and_then(|v| v.parse().ok()).unwrap_or_else(|| {
            let nanos =
                std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().subsec_nanos();
            110 + nanos as usize % 3800
        });
    eprintln!("killing the second training at {at} rows (PURSUIT_TEST_KILL_AT={at} replays it)");
    let killed_e2 = kill_at(&args(&configs, &out, "4000"), &e2.join("metrics.csv"), at);
    assert!(e1.join("summary.json").is_file() && !e2.join("summary.json").exists());

    // Started a third time: resumes and finishes.
    ok(&pursuit(&args(&configs, &out, "4000")));
    for (run, killed) in [(&e1, &killed_e1), (&e2, &killed_e2)] {
        assert!(episodes_once_each(&run.join("metrics.csv")) >= 4000);
        // A checkpoint is written at the first round whose episodes reach a multiple of 100,
        // and a round ends at most one game in each of the n_envs environments.
        let config: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("config.json")).unwrap()).unwrap();
        let n_envs = config["train"]["n_envs"].as_u64().unwrap();
        let resumed = resumed_at(run);
        assert!(resumed >= 100 && resumed % 100 < n_envs, "resumed from a periodic checkpoint: {resumed}");
        // A resume is bit-identical: the rows the killed process wrote, past its checkpoint
        // too (cut on resuming, and played again), are the rows of the finished run.
        let finished = complete_lines(&run.join("metrics.csv"));
        assert!(killed.len() > resumed as usize, "killed past the checkpoint it resumed from");
        assert!(
            finished[..killed.len()] == killed[..],
            "{}: the resumed run differs from the killed one",
            run.display()
        );
    }
    // Every step ran once: the timings hold one entry per step of each experiment.
    let timings: std::collections::BTreeMap<String, f64> =
        serde_json::from_str(&std::fs::read_to_string(out.join("timings.json")).unwrap()).unwrap();
    for e in ["e1-tiny", "e2-tiny"] {
        for step in [
            "train",
            "test games",
            "vs greedy evader",
            "analysis",
            "exact solver",
            "exploitability",
            "learned exploitability",
        ] {
            let t = timings
                .get(&format!("{e}/{step}"))
                .unwrap_or_else(|| panic!("no timing of {e}/{step}: {timings:?}"));
            assert!(t.is_finite() && *t >= 0.0);
        }
    }
    // Optimal play once per game: E2's rules are E1's but for the reward, so E1's optimal
    // games stand for both.
    for step in ["optimal games", "optimal analysis", "optimal vs greedy games", "optimal vs greedy analysis"]
    {
        assert!(timings.contains_key(&format!("e1-tiny/{step}")), "no timing of e1-tiny/{step}");
        assert!(!timings.contains_key(&format!("e2-tiny/{step}")), "e2-tiny shares e1-tiny's optimal play");
    }
    assert!(!out.join("e2-tiny/optimal").exists());
    for dir in ["optimal", "optimal-greedy"] {
        let set = pursuit_env::records::read_folder(&out.join("e1-tiny").join(dir)).unwrap();
        assert_eq!(set.games.len(), 60, "{dir}: the suite's --games");
        let rules = set.game.clone().validate().unwrap();
        let solution = pursuit_solver::solve(&rules).unwrap();
        let mut distinct = std::collections::BTreeSet::new();
        for r in &set.games {
            let start = &r.positions[..rules.n_agents()];
            let (vu, vl) = solution.value(start);
            assert!(
                r.outcome.captured && r.outcome.steps <= u32::from(vu),
                "{dir}: optimal pursuers capture within V+"
            );
            if dir == "optimal" {
                assert!(r.outcome.steps >= u32::from(vl), "the optimal evader lasts V-");
            }
            distinct.insert(r.moves.clone());
        }
        assert!(distinct.len() > 50, "{dir}: random ties vary the games ({} distinct of 60)", distinct.len());
        assert!(out.join("e1-tiny").join(dir).join("analysis/analysis.json").is_file());
    }
    for e in ["e1-tiny/test", "e2-tiny/test-greedy"] {
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(e).join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["games"], 60, "{e}: the suite's --games");
    }

    // Every step's output and both reports.
    for e in ["e1-tiny", "e2-tiny"] {
        for f in [
            "run/summary.json",
            "test/summary.json",
            "test-greedy/summary.json",
            "test/analysis/analysis.json",
            "solve/summary.json",
            "exploit/exploit.json",
        ] {
            assert!(out.join(e).join(f).is_file(), "{e}/{f} missing");
        }
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for section in [
        "## Headline: the paper and ours",
        "## Shared against individual reward from identical starts (Fig. 14)",
        "## Replay of representative games",
        "## Experiment e1-tiny",
        "## Experiment e2-tiny",
        "## Robust agents: the exploitability of both sides",
        "## Optimal play",
        "| quantity | paper | e1-tiny (self-play) | e2-tiny (self-play) | optimal vs optimal | optimal vs greedy |",
        "E1 success vs the co-trained evader",
        "Lazy pursuers, individual reward (E2)",
        "Table 3",
        "Table 4",
        "start from identical positions",
    ] {
        assert!(md.contains(section), "report.md lacks '{section}'");
    }
    // Every figure the Markdown links exists, and the HTML carries each inline.
    let figures: Vec<&str> =
        md.split("](").skip(1).filter_map(|s| s.split(')').next()).filter(|l| l.ends_with(".png")).collect();
    for fig in &figures {
        assert!(out.join(fig).is_file(), "report.md links a missing {fig}");
    }
    for name in
        ["curves.png", "coop_heatmap.png", "elbow.png", "tsne.png", "panels.png", "exploit.png", "fig14/"]
    {
        assert!(figures.iter().any(|f| f.contains(name)), "no {name} in report.md");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("<img ").count(), figures.len(), "one inline image per figure");
    assert!(!html.contains("src=\"http") && !html.contains("src=\"file"), "self-contained");
    assert!(html.contains("id=\"replay-data\""));

    // A fourth start has nothing left to do: no step runs (the timings are unchanged) and the
    // report it writes again is the same, byte for byte, as is every other file.
    let before = snapshot(&out);
    ok(&pursuit(&args(&configs, &out, "4000")));
    let after = snapshot(&out);
    for (file, bytes) in &before {
        assert!(after.get(file) == Some(bytes), "{} changed on a start with nothing to do", file.display());
    }
    assert_eq!(before.len(), after.len(), "files appeared on a start with nothing to do");

    // A damaged output of a finished step is an error naming it, not a report with gaps; the
    // report already written stays.
    let summary = out.join("e1-tiny/test/summary.json");
    let kept = std::fs::read(&summary).unwrap();
    std::fs::write(&summary, "garbage").unwrap();
    refused(&pursuit(&args(&configs, &out, "4000")), &["e1-tiny/test/summary.json line 1"]);
    std::fs::write(&summary, &kept).unwrap();
    std::fs::remove_file(out.join("e2-tiny/test/analysis/strategies.csv")).unwrap();
    refused(&pursuit(&args(&configs, &out, "4000")), &["e2-tiny/test/analysis/strategies.csv"]);
    assert!(std::fs::read_to_string(out.join("report.md")).unwrap() == md);
}

/// Chromium's name on Debian, or another common one, if installed.
/// CI installs chromium and sets PURSUIT_REQUIRE_BROWSER, so there a browser test cannot skip;
/// elsewhere it skips, saying so.
fn browser() -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|b| std::env::split_paths(&path).map(move |d| d.join(b)))
        .find(|c| c.is_file());
    if found.is_none() {
        assert!(
            std::env::var_os("PURSUIT_REQUIRE_BROWSER").is_none(),
            "PURSUIT_REQUIRE_BROWSER is set but no chromium"
        );
        eprintln!("skipped the browser: no chromium on PATH");
    }
    found
}

#[test]
fn the_report_replay_shows_the_test_games_and_every_control_works_in_a_headless_browser() {
    let Some(chromium) = browser() else { return };
    let dir = tempfile::tempdir().unwrap();
    let configs = suite(dir.path());
    let out = dir.path().join("out");
    ok(&pursuit(&args(&configs, &out, "300")));
    let page = out.join("report.html").canonicalize().unwrap();
    // The replay's games are the test games they name, position for position.
    let html = std::fs::read_to_string(&page).unwrap();
    let replays = script_data(&html, "replay-data");
    assert!(replays.len() >= 4, "representative games of both experiments: {}", replays.len());
    for r in &replays {
        let title = r["title"].as_str().unwrap();
        let (name, rest) = title.split_once(": game ").unwrap_or_else(|| panic!("title '{title}'"));
        let index: usize = rest.split(' ').next().unwrap().parse().unwrap();
        let set = pursuit_env::records::read_folder(&out.join(name).join("test")).unwrap();
        let record = &set.games[index];
        assert_eq!((r["width"].as_u64(), r["height"].as_u64()), (Some(5), Some(4)), "{title}");
        let obstacles: Vec<[i64; 4]> = serde_json::from_value(r["obstacles"].clone()).unwrap();
        let want: Vec<[i64; 4]> = set
            .game
            .obstacles
            .iter()
            .map(|o| [i64::from(o.x), i64::from(o.y), i64::from(o.width), i64::from(o.height)])
            .collect();
        assert_eq!(obstacles, want, "{title}");
        let positions: Vec<Vec<[i32; 2]>> = serde_json::from_value(r["positions"].clone()).unwrap();
        assert_eq!(positions.len(), record.steps() + 1, "{title}: every step");
        for (t, step) in positions.iter().enumerate() {
            let recorded: Vec<[i32; 2]> = record.positions_at(t).iter().map(|p| [p.x, p.y]).collect();
            assert_eq!(step, &recorded, "{title}: step {t}");
        }
        assert_eq!(r["labels"].as_array().unwrap().len(), record.steps(), "{title}: a label row per move");
    }
    // In the browser the page drives every control and checks each frame against that data.
    let body = selftest(&chromium, &page, &dir.path().join("profile"));
    let result = attribute(&body, "data-selftest-2d");
    let want = format!("ok ({} games, ", replays.len());
    assert!(result.starts_with(&want), "the replay self-test: {result}");
    let discs: usize =
        result.split(" frames, ").nth(1).and_then(|d| d.split(' ').next()).unwrap().parse().unwrap();
    assert!(discs >= 2 * 12 * replays.len(), "every agent of every checked frame: {result}");
}

/// The page `page` opened as `#selftest` in headless chromium: the attributes of its body once
/// the replays' self-tests have run (script errors fail here).
fn selftest(chromium: &Path, page: &Path, profile: &Path) -> String {
    let dom = Command::new(chromium)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=10000", "--dump-dom"])
        .arg(format!("file://{}#selftest", page.display()))
        .arg(format!("--user-data-dir={}", profile.display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout);
    let body = dom
        .split("<body")
        .nth(1)
        .and_then(|b| b.split('>').next())
        .unwrap_or_else(|| panic!("no page: {dom}"))
        .to_owned();
    assert!(!body.contains("data-errors"), "script errors: {body}");
    body
}

/// The value of attribute `name` in the attributes `body`.
fn attribute(body: &str, name: &str) -> String {
    body.split(&format!("{name}=\""))
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap_or_else(|| panic!("the self-test did not finish ({name}): {body}"))
        .to_owned()
}

/// The JSON of `<script id="ID">` in `html`.
fn script_data(html: &str, id: &str) -> Vec<serde_json::Value> {
    let data = html
        .split(&format!("<script id=\"{id}\" type=\"application/json\">"))
        .nth(1)
        .and_then(|d| d.split("</script>").next())
        .unwrap_or_else(|| panic!("no {id}"));
    serde_json::from_str(data).unwrap()
}

/// A suite with a 3-D experiment (a 4 x 4 x 3 box of cells with one blocked cell, the tiny
/// game lifted) beside the tiny 2-D one: `reproduce` runs every step of both, the report's
/// "Three dimensions" section sets each quantity of the cube beside the square's, draws their
/// V+, and its rotatable replay holds the cube's test games, position for position, and passes
/// its self-test in a headless browser (every control, a drag that turns the view, reset view,
/// every agent drawn where the view puts its record), beside the 2-D replay's.
#[test]
fn a_3d_experiment_is_reproduced_reported_beside_its_2d_counterpart_and_replayed_in_3d() {
    let dir = tempfile::tempdir().unwrap();
    let configs = dir.path().join("configs");
    std::fs::create_dir_all(&configs).unwrap();
    let tiny = std::fs::read_to_string(root().join("configs/tiny.toml"))
        .unwrap()
        .replace("suite = false", "suite = true");
    std::fs::write(configs.join("e1-tiny.toml"), tiny.replace("name = \"tiny\"", "name = \"e1-tiny\""))
        .unwrap();
    let cube = tiny
        .replace("name = \"tiny\"", "name = \"cube-tiny\"")
        .replace("width = 5", "width = 4")
        .replace("height = 4", "height = 4\ndepth = 3")
        .replace("{ x = 4, y = 0,", "{ x = 3, y = 0, z = 2,");
    std::fs::write(configs.join("e6-cube-tiny.toml"), cube).unwrap();
    let out = dir.path().join("out");
    ok(&pursuit(&args(&configs, &out, "300")));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Three dimensions"), "no 3-D section");
    assert!(md.contains("### e6-cube-tiny beside e1-tiny"), "the cube beside its 2-D counterpart");
    // Each row of the section gives the square's and the cube's own outputs.
    let read = |name: &str, file: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(name).join(file)).unwrap()).unwrap()
    };
    let section = md.split("### e6-cube-tiny beside e1-tiny").nth(1).unwrap();
    let row = |what: &str| -> Vec<String> {
        let line = section
            .lines()
            .find(|l| l.starts_with(&format!("| {what} |")))
            .unwrap_or_else(|| panic!("no row {what}"));
        line.trim_matches('|').split(" | ").map(|c| c.trim().to_owned()).collect()
    };
    let locations = |name: &str| -> String {
        let s = read(name, "test/summary.json");
        let l: pursuit_env::records::LocationCounts =
            serde_json::from_value(s["capture_locations"].clone()).unwrap();
        l.describe()
    };
    let captures = row("captures of the co-trained evader");
    assert_eq!(captures[1..], [locations("e1-tiny"), locations("e6-cube-tiny")]);
    assert!(captures[1].contains("boundary") && captures[2].contains("face") && captures[2].contains("edge"));
    let success = row("success vs the best-response evader");
    for (cell, name) in success[1..].iter().zip(["e1-tiny", "e6-cube-tiny"]) {
        let rate = read(name, "exploit/exploit.json")["pursuers"]["success_rate"].as_f64().unwrap();
        assert_eq!(cell, &format!("{:.1}%", 100.0 * rate), "{name}");
    }
    let k = row("number of strategies K (knee)");
    let k3 = read("e6-cube-tiny", "test/analysis/analysis.json")["k"].clone();
    assert!(k[2].starts_with(&k3.to_string()), "{k:?} {k3}");
    assert!(md.contains("three-d/v-upper.png") && out.join("three-d/v-upper.png").is_file());
    // The V+ figure counts every test start of both experiments.
    let svg = std::fs::read_to_string(out.join("three-d/v-upper.svg")).unwrap();
    assert!(svg.contains("e6-cube-tiny (3-D") && svg.contains("e1-tiny (2-D"));

    // The 3-D replay holds the cube's test games with z; the 2-D one the square's only.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let flat = script_data(&html, "replay-data");
    assert!(flat.iter().all(|r| r["title"].as_str().unwrap().starts_with("e1-tiny")));
    let replays = script_data(&html, "replay3d-data");
    assert!(replays.len() >= 2, "captured and escaped games at least: {}", replays.len());
    let set = pursuit_env::records::read_folder(&out.join("e6-cube-tiny/test")).unwrap();
    for r in &replays {
        let title = r["title"].as_str().unwrap();
        let rest = title.strip_prefix("e6-cube-tiny: game ").unwrap_or_else(|| panic!("title '{title}'"));
        let index: usize = rest.split(' ').next().unwrap().parse().unwrap();
        let record = &set.games[index];
        assert_eq!(
            (r["width"].as_u64(), r["height"].as_u64(), r["depth"].as_u64()),
            (Some(4), Some(4), Some(3))
        );
        let obstacles: Vec<[i64; 6]> = serde_json::from_value(r["obstacles"].clone()).unwrap();
        assert_eq!(obstacles, vec![[3, 0, 2, 1, 1, 1]], "{title}");
        let positions: Vec<Vec<[i32; 3]>> = serde_json::from_value(r["positions"].clone()).unwrap();
        assert_eq!(positions.len(), record.steps() + 1, "{title}: every step");
        for (t, step) in positions.iter().enumerate() {
            let recorded: Vec<[i32; 3]> = record.positions_at(t).iter().map(|p| [p.x, p.y, p.z]).collect();
            assert_eq!(step, &recorded, "{title}: step {t}");
        }
    }
    let Some(chromium) = browser() else { return };
    let body =
        selftest(&chromium, &out.join("report.html").canonicalize().unwrap(), &dir.path().join("profile"));
    for (name, games) in [("data-selftest-3d", replays.len()), ("data-selftest-2d", flat.len())] {
        let result = attribute(&body, name);
        assert!(result.starts_with(&format!("ok ({games} games, ")), "{name}: {result}");
        let discs: usize =
            result.split(" frames, ").nth(1).and_then(|d| d.split(' ').next()).unwrap().parse().unwrap();
        assert!(discs >= 12 * games, "{name}: agents of every checked frame: {result}");
    }
}

/// A robust experiment (`r*.toml`: the league, the solver as teacher, exploitability measured
/// during training): the suite trains it against its league, runs its capacity check
/// (imitation of the exact optimum) and measures both sides of both pairs exactly, and the
/// report's robust section gives the figures of their `exploit.json`.
#[test]
fn a_robust_experiment_meets_its_league_and_is_measured_on_both_sides() {
    use pursuit_solver::exploit::ExploitFile;
    let dir = tempfile::tempdir().unwrap();
    let configs = dir.path().join("configs");
    std::fs::create_dir_all(&configs).unwrap();
    // tiny.toml itself is in the folder too, and left out of the suite (`suite = false`).
    let original = std::fs::read_to_string(root().join("configs/tiny.toml")).unwrap();
    std::fs::write(configs.join("tiny.toml"), &original).unwrap();
    let tiny = original.replace("suite = false", "suite = true");
    let r1 = tiny.replace("name = \"tiny\"", "name = \"r1-tiny\"")
        + "\n[train]\nexploit_every = 100\nexploit_starts = 50\n\n[train.league]\nenabled = true\n\
           snapshot_every = 100\nbest_response_every = 100\nteacher = 10.0\nteacher_states = 64\n";
    std::fs::write(configs.join("r1-tiny.toml"), r1).unwrap();
    // Its plain self-play counterpart: the same game, no league.
    let e1 = tiny.replace("name = \"tiny\"", "name = \"e1-tiny\"") + "\n[paper]\nexperiment = \"E1\"\n";
    std::fs::write(configs.join("e1-tiny.toml"), e1).unwrap();
    let out = dir.path().join("out");
    // The paper's actor width (the small training's 32 would make the capacity check one of a
    // smaller network).
    let mut line = args(&configs, &out, "400");
    let at = line.iter().position(|a| *a == "train.hidden=32").unwrap();
    line.drain(at - 1..=at);
    let text = ok(&pursuit(&line));
    assert!(text.contains("reproduced 2 experiments"), "{text}");
    let e = out.join("r1-tiny");

    // The league was met: games against the best responses of both sides, and the
    // exploitability measured every 100 episodes.
    let metrics = std::fs::read_to_string(e.join("run/metrics.csv")).unwrap();
    for kind in ["evader:best-response", "pursuers:best-response"] {
        assert!(metrics.lines().any(|l| l.ends_with(kind)), "no game against {kind}");
    }
    let curve = std::fs::read_to_string(e.join("run/exploitability.csv")).unwrap();
    assert_eq!(curve.lines().count(), 1 + 4, "{curve}");

    // Both sides of the learned pair and of the capacity check, measured exactly.
    let read = |f: &str| -> ExploitFile {
        serde_json::from_str(&std::fs::read_to_string(e.join(f)).unwrap())
            .unwrap_or_else(|err| panic!("{f}: {err}"))
    };
    let (learned, imitated) = (read("exploit/exploit.json"), read("exploit-imitate/exploit.json"));
    for (what, file) in [("learned", &learned), ("imitated", &imitated)] {
        let p = file.pursuers.as_ref().unwrap_or_else(|| panic!("{what}: no pursuers"));
        let v = file.evader.as_ref().unwrap_or_else(|| panic!("{what}: no evader"));
        assert_eq!((p.games, v.games), (60, 60), "{what}: every test start");
        // No team beats V+ against its best response, no evader outlasts V- against its own.
        for s in &p.starts {
            assert!(s.ratio.is_none_or(|r| r >= 1.0), "{what}: {s:?}");
        }
        for s in &v.starts {
            assert!(s.ratio_to_v_lower.is_none_or(|r| r <= 1.0), "{what}: {s:?}");
            assert!(s.ratio_to_v_upper.is_none_or(|r| r <= 1.0), "{what}: {s:?}");
        }
    }
    // The capacity check on this small game: actors near the exact optimum on both sides.
    let (p, v) = (imitated.pursuers.as_ref().unwrap(), imitated.evader.as_ref().unwrap());
    eprintln!(
        "capacity check: pursuers {} of {} guaranteed starts captured; evader {:?}",
        p.captured, p.guaranteed_starts, v.ratio_to_v_lower
    );
    assert!(p.success_rate >= 0.95, "imitated pursuers vs best response: {}", p.success_rate);
    let to_v_lower = v.ratio_to_v_lower.as_ref().map_or(0.0, |s| s.mean);
    assert!(to_v_lower >= 0.9, "imitated evader vs its best response: {to_v_lower}");

    // The report's robust section gives those figures, the learned pair's and the capacity
    // check's.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let row = |label: &str| -> Vec<String> {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| {label}")))
            .unwrap_or_else(|| panic!("no row '{label}' in report.md"));
        line.trim_matches('|').split('|').map(|c| c.trim().to_owned()).collect()
    };
    assert!(md.contains("## Robust agents: the exploitability of both sides"));
    let pct = |x: f64| format!("{:.1}%", 100.0 * x);
    for (label, file) in
        [("r1-tiny (league, solver as teacher", &learned), ("r1-tiny: capacity check", &imitated)]
    {
        let cells = row(label);
        let (p, v) = (file.pursuers.as_ref().unwrap(), file.evader.as_ref().unwrap());
        assert_eq!(cells[1], pct(p.success_rate), "{cells:?}");
        let mean = |s: &Option<pursuit_solver::exploit::Stats>| {
            s.as_ref().map_or("-".into(), |s| format!("{:.2}", s.mean))
        };
        assert_eq!(cells[3], mean(&p.ratio_to_v_upper), "{cells:?}");
        assert_eq!(cells[5], mean(&v.ratio_to_v_lower), "{cells:?}");
        assert_eq!(cells[7], mean(&v.ratio_to_v_upper), "{cells:?}");
    }
    // The learned best response's columns: the learned pair's, labelled a lower bound; none
    // for the capacity check.
    let lower: ExploitFile = serde_json::from_str(
        &std::fs::read_to_string(out.join("r1-tiny/exploit-learned/exploit.json")).unwrap(),
    )
    .unwrap();
    let (lp, le) = (lower.pursuers_learned.unwrap(), lower.evader_learned.unwrap());
    assert!(lp.bound.is_lower_bound() && le.bound.is_lower_bound() && lower.pursuers.is_none());
    let cells = row("r1-tiny (league, solver as teacher");
    assert_eq!(cells[2], pct(lp.success_rate), "{cells:?}");
    assert!(
        cells[6].starts_with(&format!("{:.2} (survives", le.ratio_to_v_lower.as_ref().unwrap().mean)),
        "{cells:?}"
    );
    assert_eq!(row("r1-tiny: capacity check")[2], "-");
    assert!(md.contains("### The learned best response calibrated against the exact one"));
    assert!(out.join("calibration.png").is_file() && md.contains("calibration.png"));
    // Beside its self-play counterpart, from the two experiments' own outputs.
    assert!(md.contains("## Strong play against self-play: what survives"));
    let cells = row("e1-tiny / r1-tiny: success vs the best-response evader");
    assert_eq!(cells[1], pct(read_from(&out, "e1-tiny").pursuers.unwrap().success_rate), "{cells:?}");
    assert_eq!(cells[2], pct(learned.pursuers.as_ref().unwrap().success_rate), "{cells:?}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(e.join("test-greedy/summary.json")).unwrap()).unwrap();
    let l: pursuit_env::records::LocationCounts =
        serde_json::from_value(summary["capture_locations"].clone()).unwrap();
    let cells = row("e1-tiny / r1-tiny: captures of the greedy evader");
    assert_eq!(cells[2], l.describe(), "{cells:?}");
    assert!(cells[2].contains(&format!("boundary {}", l.boundary)), "{cells:?}");
}

fn read_from(out: &Path, experiment: &str) -> pursuit_solver::exploit::ExploitFile {
    let f = out.join(experiment).join("exploit/exploit.json");
    serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap()
}
