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

/// The typed `exploit.json` of a folder.
fn exploit_file(out: &std::path::Path) -> pursuit_solver::exploit::ExploitFile {
    serde_json::from_slice(&fs::read(out.join("exploit.json")).unwrap()).unwrap()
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
    let printed: f64 = text
        .split("success ")
        .nth(1)
        .and_then(|t| t.split('%').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no success rate in '{text}'"));
    let report = exploit_file(&out).pursuers.expect("the pursuers' section");
    assert_eq!(report.pursuers, "greedy");
    assert!(
        (printed - 100.0 * report.success_rate).abs() < 0.051,
        "{printed} printed, {} written",
        report.success_rate
    );
    let games = pursuit_env::records::read_folder(&starts).unwrap();
    assert_eq!(report.starts.len(), 80);
    // From every start: the best response survives at least as long as the greedy evader did,
    // no team beats V+, and every capture has its ratio.
    let mut longer = 0;
    for (r, g) in report.starts.iter().zip(&games.games) {
        let greedy = g.outcome.captured.then_some(g.outcome.steps);
        match (r.capture_steps, greedy) {
            (Some(b), Some(gr)) => {
                assert!(
                    b >= gr,
                    "start {}: the best response is caught at {b}, the greedy evader at {gr}",
                    r.game
                );
                longer += usize::from(b > gr);
            }
            (Some(_), None) => {
                panic!("start {}: the greedy evader escaped but the best response was caught", r.game)
            }
            (None, _) => longer += 1,
        }
        let v = r.v_upper.expect("a bounded game has V+ from every start");
        if let Some(c) = r.capture_steps {
            assert!(c >= u32::from(v), "start {}: captured at {c} before V+ = {v}", r.game);
            let ratio = r.ratio.expect("a capture has its ratio");
            assert!((ratio - f64::from(c) / f64::from(v)).abs() < 1e-12 && ratio >= 1.0);
        }
    }
    assert!(longer > 0, "the best response should outlast the greedy evader somewhere");
    assert!(report.ratio_to_v_upper.expect("captures were made").worst >= 1.0);
    // The games against the best response are a folder of records with the same starts.
    let br = pursuit_env::records::read_folder(&out.join("games")).unwrap();
    assert_eq!(br.run.evader, "best-response");
    for (a, b) in br.games.iter().zip(&games.games) {
        assert_eq!(a.positions_at(0), b.positions_at(0));
    }
    for (a, r) in br.games.iter().zip(&report.starts) {
        assert_eq!(
            a.outcome.captured.then_some(a.outcome.steps),
            r.capture_steps,
            "the games are the report's"
        );
    }
    let csv = fs::read_to_string(out.join("exploit.csv")).unwrap();
    assert_eq!(csv.lines().count(), 81);
    assert!(fs::metadata(out.join("exploit.png")).unwrap().len() > 1000);
    assert!(fs::read_to_string(out.join("exploit.svg")).unwrap().contains("V+ from the start"));
}

#[test]
fn optimal_players_are_not_exploitable() {
    let dir = tempfile::tempdir().unwrap();
    let starts = dir.path().join("starts");
    ok(&pursuit(&["simulate", "--config", TINY, "--games", "40", "--out", p(&starts)]));
    let out = dir.path().join("exploit");
    ok(&pursuit(&[
        "exploit",
        "--pursuers",
        "optimal",
        "--evader",
        "optimal",
        "--starts",
        p(&starts),
        "--out",
        p(&out),
    ]));
    let file = exploit_file(&out);
    let pursuers = file.pursuers.expect("the pursuers' section");
    assert_eq!(pursuers.missed_guaranteed, 0);
    // Against their best-response evader the optimal pursuers capture in exactly V+ rounds,
    // from every start (V+ is what they guarantee, and the best response forces it).
    for r in &pursuers.starts {
        let v = r.v_upper.unwrap();
        assert_eq!(r.capture_steps, Some(u32::from(v)), "start {}", r.game);
        if v > 0 {
            assert_eq!(r.ratio, Some(1.0));
        }
    }
    // The optimal evader against its best-response pursuers is caught in exactly V- rounds,
    // and the optimal pursuers need between V- and V+.
    let evader = file.evader.expect("the evader's section");
    assert_eq!(evader.games, 40);
    for r in &evader.starts {
        let (vu, vl) = (u32::from(r.v_upper.unwrap()), u32::from(r.v_lower.unwrap()));
        assert_eq!(r.capture_steps, Some(vl), "start {}", r.game);
        let c = r.optimal_capture_steps.expect("the optimal pursuers capture");
        assert!(vl <= c && c <= vu, "start {}: {c} not within [{vl}, {vu}]", r.game);
    }
    assert_eq!(evader.ratio_to_v_lower.unwrap().worst, 1.0);
    assert!(out.join("games-evader/summary.json").is_file() && out.join("exploit-evader.csv").is_file());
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
    // Four teams on the same 30 starts (one seed).
    let play = |name: &str, pursuers: &str, evader: &str| {
        let out = dir.path().join(name);
        let text = ok(&pursuit(&[
            "simulate",
            "--config",
            TINY,
            "--pursuers",
            pursuers,
            "--evader",
            evader,
            "--games",
            "30",
            "--seed",
            "11",
            "--out",
            p(&out),
        ]));
        assert!(text.contains(&format!("{pursuers} vs {evader}")), "{text}");
        pursuit_env::records::read_folder(&out).unwrap()
    };
    let optimal = play("a", "optimal", "optimal");
    let greedy = play("g", "greedy", "greedy");
    let br_evader = play("b", "greedy", "best-response");
    let br_pursuers = play("c", "best-response", "greedy");
    let game = optimal.game.clone().validate().unwrap();
    let solution = pursuit_solver::solve(&game).unwrap();
    let lasts = |g: &pursuit_env::GameRecord| if g.outcome.captured { g.outcome.steps } else { u32::MAX };
    for i in 0..30 {
        let (o, g, be, bp) =
            (&optimal.games[i], &greedy.games[i], &br_evader.games[i], &br_pursuers.games[i]);
        let start = o.positions_at(0);
        for other in [g, be, bp] {
            assert_eq!(other.positions_at(0), start, "game {i}: one seed, one start");
        }
        let (vu, vl) = solution.value(start);
        let (vu, vl) = (u32::from(vu), u32::from(vl));
        // Optimal play meets both guarantees: caught no sooner than V-, no later than V+.
        assert!(
            o.outcome.captured && (vl..=vu).contains(&o.outcome.steps),
            "game {i}: {:?}, V- {vl}, V+ {vu}",
            o.outcome
        );
        // The best-response evader outlasts the greedy evader against the greedy pursuers, and
        // the best-response pursuers catch the greedy evader no later than the greedy pursuers
        // do, and within V+ (the optimal pursuers' guarantee bounds the best answer).
        assert!(lasts(be) >= lasts(g), "game {i}: best response {:?}, greedy {:?}", be.outcome, g.outcome);
        assert!(
            lasts(bp) <= lasts(g) && lasts(bp) <= vu,
            "game {i}: {:?} against greedy {:?}, V+ {vu}",
            bp.outcome,
            g.outcome
        );
    }
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            TINY,
            "--pursuers",
            "best-response",
            "--evader",
            "best-response",
            "--out",
            p(&dir.path().join("d")),
        ]),
        &["needs a fixed player"],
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
            p(&dir.path().join("e")),
        ]),
        &["deterministic"],
    );
}

#[test]
fn bench_solve_reports_a_time() {
    let text = ok(&pursuit(&["bench", "solve", "--config", TINY, "--repeats", "1"]));
    assert!(text.contains("solve 5 x 4 (2 pursuers, 190 placements x 19 cells"), "{text}");
    let seconds = common::figure(&text, " s (median of 1)");
    assert!(seconds < 60.0, "{text}");
}
