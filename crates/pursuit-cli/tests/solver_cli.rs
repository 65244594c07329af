//! `pursuit solve`, `pursuit exploit` and the exact players on the command line.

use std::fs;
mod common;

use common::{ok, p, pursuit, refused};

const TINY: &str = "configs/tiny.toml";

#[test]
fn solve_writes_values_csv_bin_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("solve");
    let text = ok(&pursuit(&["solve", "--config", TINY, "--out", p(&out)]));
    assert!(text.contains("solved 6859 states"), "{text}");
    let csv = fs::read_to_string(out.join("values.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("p1x,p1y,p2x,p2y,ex,ey,v_upper,v_lower"));
    let rows: Vec<Vec<i32>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 19 * 19 * 19, "every state with agents on the 19 free cells");
    for r in &rows {
        let (vu, vl) = (r[6], r[7]);
        let l1 = |a: usize| (r[a] - r[4]).abs() + (r[a + 1] - r[5]).abs();
        let captured = l1(0) <= 1 || l1(2) <= 1;
        assert_eq!(vu == 0, captured, "{r:?}");
        assert!(vu == -1 || (vl != -1 && vl <= vu), "V- <= V+: {r:?}");
        assert!(!(r[4] == 4 && r[5] == 0), "the obstacle cell (4, 0) is never a state");
    }
    // values.bin holds the same numbers.
    let (up, low) = pursuit_solver::output::read_values_bin(&out.join("values.bin")).unwrap();
    let to = |v: u16| if v == u16::MAX { -1 } else { i32::from(v) };
    for (i, r) in rows.iter().enumerate() {
        assert_eq!((to(up[i]), to(low[i])), (r[6], r[7]));
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["states"], 6859);
    assert_eq!(summary["placements"], 190);
    assert!(summary["guaranteed_share"].as_f64().unwrap() > 0.99);
}

#[test]
fn solve_skips_the_csv_above_8x8_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    ok(&pursuit(&["solve", "--config", "configs/e3-obstacles.toml", "--out", p(&a)]));
    ok(&pursuit(&["solve", "--config", "configs/e3-obstacles.toml", "--out", p(&b)]));
    assert!(!a.join("values.csv").exists());
    for f in ["values.bin", "summary.json"] {
        assert_eq!(fs::read(a.join(f)).unwrap(), fs::read(b.join(f)).unwrap(), "{f}");
    }
}

#[test]
fn solve_refuses_an_unbounded_game() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("solve");
    refused(&pursuit(&["solve", "--config", "configs/e4-free-ratio1.toml", "--out", p(&out)]), &["bounded"]);
    assert!(!out.exists());
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0, "nothing left behind");
}

#[test]
fn exploit_measures_greedy_pursuers_against_their_best_response() {
    let dir = tempfile::tempdir().unwrap();
    let starts = dir.path().join("starts");
    ok(&pursuit(&[
        "simulate",
        "--config",
        TINY,
        "--pursuers",
        "greedy",
        "--evader",
        "greedy",
        "--games",
        "80",
        "--out",
        p(&starts),
    ]));
    let out = dir.path().join("exploit");
    let text = ok(&pursuit(&["exploit", "--pursuers", "greedy", "--starts", p(&starts), "--out", p(&out)]));
    assert!(text.contains("greedy pursuers vs best response from 80 starts"), "{text}");
    let report: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("exploit.json")).unwrap()).unwrap();
    let games = pursuit_env::records::read_folder(&starts).unwrap();
    let vs_greedy = games.games.iter().filter(|g| g.outcome.captured).count() as f64 / 80.0;
    let vs_best = report["success_rate"].as_f64().unwrap();
    assert!(vs_best <= vs_greedy, "the best response does at least as well as the greedy evader");
    if let Some(worst) = report["ratio_to_v_upper"]["worst"].as_f64() {
        assert!(worst >= 1.0, "no team beats the optimum");
    }
    assert_eq!(report["starts"].as_array().unwrap().len(), 80);
    // The games against the best response are a folder of records with the same starts.
    let br = pursuit_env::records::read_folder(&out.join("games")).unwrap();
    assert_eq!(br.run.evader, "best-response");
    for (a, b) in br.games.iter().zip(&games.games) {
        assert_eq!(a.positions_at(0), b.positions_at(0));
    }
    assert!(
        out.join("exploit.png").is_file()
            && out.join("exploit.svg").is_file()
            && out.join("exploit.csv").is_file()
    );
}

#[test]
fn optimal_pursuers_are_not_exploitable() {
    let dir = tempfile::tempdir().unwrap();
    let starts = dir.path().join("starts");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "40", "--out", p(&starts)]));
    let out = dir.path().join("exploit");
    ok(&pursuit(&["exploit", "--pursuers", "optimal", "--starts", p(&starts), "--out", p(&out)]));
    let report: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("exploit.json")).unwrap()).unwrap();
    assert_eq!(report["missed_guaranteed"], 0);
    assert_eq!(report["ratio_to_v_upper"]["worst"].as_f64(), Some(1.0));
}

#[test]
fn exploit_refuses_a_random_team() {
    let dir = tempfile::tempdir().unwrap();
    let starts = dir.path().join("starts");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "3", "--out", p(&starts)]));
    let out = dir.path().join("exploit");
    refused(
        &pursuit(&["exploit", "--pursuers", "random", "--starts", p(&starts), "--out", p(&out)]),
        &["deterministic"],
    );
    assert!(!out.exists());
}

#[test]
fn the_exact_players_play_in_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let text = ok(&pursuit(&[
        "simulate",
        "--config",
        TINY,
        "--pursuers",
        "optimal",
        "--evader",
        "optimal",
        "--games",
        "20",
        "--out",
        p(&out),
    ]));
    assert!(text.contains("optimal vs optimal"), "{text}");
    let out = dir.path().join("b");
    let text = ok(&pursuit(&[
        "simulate",
        "--config",
        TINY,
        "--pursuers",
        "greedy",
        "--evader",
        "best-response",
        "--games",
        "20",
        "--out",
        p(&out),
    ]));
    assert!(text.contains("greedy vs best-response"), "{text}");
    let out = dir.path().join("c");
    refused(
        &pursuit(&["simulate", "--config", TINY, "--pursuers", "best-response", "--out", p(&out)]),
        &["evader only"],
    );
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            TINY,
            "--pursuers",
            "random",
            "--evader",
            "best-response",
            "--out",
            p(&out),
        ]),
        &["deterministic"],
    );
}

#[test]
fn bench_solve_reports_a_time() {
    let text = ok(&pursuit(&["bench", "solve", "--config", TINY, "--repeats", "1"]));
    assert!(text.contains("solve 5 x 4") && text.contains(" s (median of 1)"), "{text}");
}
