//! `pursuit reproduce` end to end on a tiny suite: killed part way, started again, it finishes
//! without losing work and writes a report with every section and figure; the report's replay
//! runs in a headless browser without a script error.

mod common;

use common::{SMALL_TRAINING, ok, p, pursuit, refused, root};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Two experiments on the tiny grid: shared reward (E1) and individual reward (E2).
fn suite(dir: &Path) -> PathBuf {
    let configs = dir.join("configs");
    std::fs::create_dir_all(&configs).unwrap();
    let tiny = std::fs::read_to_string(root().join("configs/tiny.toml")).unwrap();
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

#[test]
fn a_killed_reproduction_resumes_and_reports_every_section_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let configs = suite(dir.path());
    let out = dir.path().join("out");
    let run = out.join("e1-tiny/run");
    // Start, and kill the process once the first training is past its first periodic
    // checkpoint (every 100 episodes), so that rows past it must be cut on resuming.
    let mut child = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(args(&configs, &out, "4000"))
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let rows = || std::fs::read_to_string(run.join("metrics.csv")).map_or(0, |t| t.lines().count());
    while rows() < 160 {
        assert!(t0.elapsed() < Duration::from_secs(60), "not 160 episodes after a minute");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!run.join("summary.json").exists(), "killed before the training finished");
    assert!(!out.join("report.html").exists());

    // Started again with other settings: refused, nothing touched.
    refused(&pursuit(&args(&configs, &out, "10")), &["was started with other settings"]);
    // Started again as before: resumes and finishes.
    let text = ok(&pursuit(&args(&configs, &out, "4000")));
    assert!(text.contains("reproduced 2 experiments"), "{text}");
    let metrics = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    let numbers: Vec<u64> =
        metrics.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert!(
        numbers.len() >= 4000 && numbers.iter().zip(1..).all(|(&n, k)| n == k),
        "episodes 1..N once each"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let resumed = summary["resumed_at"].as_u64().unwrap();
    assert!(resumed >= 100 && resumed.is_multiple_of(100), "resumed from a periodic checkpoint: {summary}");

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

    // A third start has nothing left to do and writes the same report.
    ok(&pursuit(&args(&configs, &out, "4000")));
    assert!(std::fs::read_to_string(out.join("report.md")).unwrap() == md, "the report is reproducible");
}

/// Chromium's name on Debian, or another common one, if installed.
fn browser() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|b| std::env::split_paths(&path).map(move |d| d.join(b)))
        .find(|c| c.is_file())
}

#[test]
fn the_report_replay_steps_in_a_headless_browser_without_script_errors() {
    let Some(chromium) = browser() else {
        // CI installs chromium and sets PURSUIT_REQUIRE_BROWSER, so there the test cannot skip.
        assert!(
            std::env::var_os("PURSUIT_REQUIRE_BROWSER").is_none(),
            "PURSUIT_REQUIRE_BROWSER is set but no chromium"
        );
        eprintln!("skipped: no chromium on PATH");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let configs = suite(dir.path());
    let out = dir.path().join("out");
    ok(&pursuit(&args(&configs, &out, "300")));
    let page = out.join("report.html").canonicalize().unwrap();
    let dom = Command::new(chromium)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=5000", "--dump-dom"])
        .arg(format!("file://{}#selftest", page.display()))
        .arg(format!("--user-data-dir={}", dir.path().join("profile").display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout);
    let body = dom
        .split("<body")
        .nth(1)
        .and_then(|b| b.split('>').next())
        .unwrap_or_else(|| panic!("no page: {dom}"));
    assert!(!body.contains("data-errors"), "script errors: {body}");
    assert!(body.contains("data-selftest=\"ok ("), "the replay self-test failed: {body}");
}
