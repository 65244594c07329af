//! The third axis from the command line (SPEC section 10): 3-D games played, recorded with a
//! `z` column, read back whole, solved and exploited; and every 3-D setting or file that breaks
//! a rule refused in one line, exit 2, with nothing written.

mod common;

use common::{Absent, SMALL_TRAINING, ok, p, pursuit, refused};
use std::path::Path;

/// A 4 x 3 x 3 game with a box: small enough to solve in a blink, every axis a different side.
const CUBE: &str = "name = \"cube\"\nseed = 5\n[game]\nwidth = 4\nheight = 3\ndepth = 3\nmax_steps = 12\nobstacles = [{ x = 0, y = 0, z = 1, width = 1, height = 1, depth = 2 }]\n";

fn write_cube(dir: &Path) -> String {
    let path = dir.join("cube.toml");
    std::fs::write(&path, CUBE).unwrap();
    p(&path).to_owned()
}

#[test]
fn a_3d_game_is_recorded_with_z_read_back_whole_solved_and_exploited() {
    let dir = tempfile::tempdir().unwrap();
    let cube = write_cube(dir.path());
    let g = dir.path().join("g");
    let said = ok(&pursuit(&["simulate", "--config", &cube, "--games", "60", "--out", p(&g)]));
    assert!(said.contains("corner ") && said.contains("edge ") && said.contains("face "), "{said}");
    let traj = std::fs::read_to_string(g.join("trajectories.csv")).unwrap();
    assert!(traj.starts_with("game,step,agent,role,x,y,z,move\n"), "{}", &traj[..60]);
    assert!(
        traj.lines().skip(1).any(|l| l.split(',').nth(6).is_some_and(|z| z != "0")),
        "agents leave z = 0"
    );
    assert!(traj.contains(",ascend") || traj.contains(",descend"), "the random evader uses the third axis");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(g.join("summary.json")).unwrap()).unwrap();
    let loc = &summary["capture_locations"];
    let four: u64 = ["corner", "edge", "face", "interior"].iter().map(|k| loc[k].as_u64().unwrap()).sum();
    assert_eq!(four, summary["captured"].as_u64().unwrap(), "four classes count every capture: {loc}");
    assert_eq!(loc["boundary"], 0);
    // Read back whole (every row replayed under the 3-D rules): the exact best responses replay
    // the starts of this folder.
    let x = dir.path().join("x");
    let said = ok(&pursuit(&[
        "exploit",
        "--pursuers",
        "greedy",
        "--evader",
        "greedy",
        "--starts",
        p(&g),
        "--out",
        p(&x),
    ]));
    assert!(said.contains("greedy pursuers vs best response from 60 starts"), "{said}");
    let replay = std::fs::read_to_string(x.join("games/trajectories.csv")).unwrap();
    assert!(replay.starts_with("game,step,agent,role,x,y,z,move\n"));
    let s = dir.path().join("s");
    let said = ok(&pursuit(&["solve", "--config", &cube, "--out", p(&s)]));
    assert!(said.contains("solved 39304 states"), "{said}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.join("summary.json")).unwrap()).unwrap();
    assert_eq!((summary["depth"].as_i64(), summary["cells"].as_u64()), (Some(3), Some(34)));
    let csv = std::fs::read_to_string(s.join("values.csv")).unwrap();
    assert!(csv.starts_with("p1x,p1y,p1z,p2x,p2y,p2z,ex,ey,ez,v_upper,v_lower\n"));
    assert_eq!(csv.lines().count() - 1, 34 * 34 * 34);
    // The ASCII view draws every layer; the picture is the perspective view beside the three
    // projections (their drawing is checked in pursuit-plot's render test).
    let frames = ok(&pursuit(&["render", p(&g), "--ascii", "--game", "0", "--delay-ms", "0"]));
    assert!(frames.contains("z = 2\n") && frames.contains("z = 0\n"), "{frames}");
    let picture = dir.path().join("picture");
    ok(&pursuit(&["render", p(&g), "--game", "0", "--out", p(&picture)]));
    let svg = std::fs::read_to_string(picture.with_extension("svg")).unwrap();
    for panel in ["x-y, from above", "x-z, from the front", "y-z, from the side", "drop to floor"] {
        assert!(svg.contains(panel), "the picture lacks {panel}");
    }
    // The behaviour analysis in 3-D: four capture classes, the labels of SPEC 10, and the
    // strategies' table with edge and face shares.
    ok(&pursuit(&["analyze", p(&g)]));
    let a = g.join("analysis");
    let head: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("analysis.json")).unwrap()).unwrap();
    let classes: u64 = ["corner", "edge", "face", "interior"].iter().map(|k| head[k].as_u64().unwrap()).sum();
    assert_eq!(classes, head["captured"].as_u64().unwrap(), "{head}");
    let md = std::fs::read_to_string(a.join("analysis.md")).unwrap();
    assert!(
        md.contains("on a 4 x 3 x 3 grid") && md.contains(" on edges, ") && md.contains(" on faces, "),
        "{md}"
    );
    let table = std::fs::read_to_string(a.join("strategies.csv")).unwrap();
    assert!(
        table.starts_with("cluster,strategy,paper_name,games,success,corner,edge,face,boundary,"),
        "{table}"
    );
    let strategies = pursuit_analysis::tables::read_strategies(&a).unwrap();
    assert!(
        !strategies.is_empty()
            && strategies.iter().all(|s| s.traits.edge.is_some() && s.traits.face.is_some())
    );
    for s in &strategies {
        let t = &s.traits;
        let sum = t.corner + t.edge.unwrap() + t.face.unwrap() + t.interior;
        assert!((sum - t.success.min(1.0)).abs() < 2e-3 || (sum - 1.0).abs() < 2e-3, "{s:?}");
    }
}

#[test]
fn bad_3d_settings_and_files_are_refused_in_one_line_with_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let cube = write_cube(dir.path());
    let absent = Absent::new();
    refused(
        &pursuit(&["simulate", "--config", &cube, "--set", "game.depth=0", "--out", &absent.arg()]),
        &["game.depth must be 1 (a 2-D game) or 2 to 4096", "got 0"],
    );
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            &cube,
            "--set",
            "game.obstacles=[{ x = 0, y = 0, z = 2, width = 1, height = 1, depth = 2 }]",
            "--out",
            &absent.arg(),
        ]),
        &["game.obstacles[0] (x 0, y 0, z 2, 1 x 1 x 2) must lie inside the 4 x 3 x 3 grid"],
    );
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            &cube,
            "--set",
            "game.obstacles=[{ x = 0, y = 0, width = 4, height = 3, depth = 3 }]",
            "--out",
            &absent.arg(),
        ]),
        &["covers the evader's start cell"],
    );
    absent.check();
    let g = dir.path().join("g");
    ok(&pursuit(&["simulate", "--config", &cube, "--games", "10", "--out", p(&g)]));
    // A 3-D folder whose rows lack z.
    let traj = g.join("trajectories.csv");
    let text = std::fs::read_to_string(&traj).unwrap();
    let without_z: String = text
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(6);
            f.join(",") + "\n"
        })
        .collect();
    std::fs::write(&traj, without_z).unwrap();
    refused(
        &pursuit(&["exploit", "--pursuers", "greedy", "--starts", p(&g), "--out", &absent.arg()]),
        &[
            "trajectories.csv",
            "header must be 'game,step,agent,role,x,y,z,move', found 'game,step,agent,role,x,y,move'",
        ],
    );
    // A move 5 (ascend) in a depth-1 game's folder.
    let flat = dir.path().join("flat");
    ok(&pursuit(&["simulate", "--config", "configs/tiny.toml", "--games", "3", "--out", p(&flat)]));
    let traj = flat.join("trajectories.csv");
    let text = std::fs::read_to_string(&traj).unwrap();
    let first_move = text.lines().nth(1).unwrap().rsplit(',').next().unwrap().to_owned();
    let edited = text.replacen(&format!(",{first_move}\n"), ",ascend\n", 1);
    std::fs::write(&traj, edited).unwrap();
    refused(
        &pursuit(&["exploit", "--pursuers", "greedy", "--starts", p(&flat), "--out", &absent.arg()]),
        &["move 'ascend' is not one of stay, up, down, left, right (a 2-D game's moves)"],
    );
    absent.check();
}

#[test]
fn a_3d_game_trains_resumes_to_the_same_bytes_and_its_players_are_measured_in_3d_only() {
    let dir = tempfile::tempdir().unwrap();
    let cube = write_cube(dir.path());
    let train = |out: &Path, episodes: &str, resume: bool| {
        let args: Vec<&str> = if resume {
            vec!["train", "--resume", "--out", p(out), "--episodes", episodes]
        } else {
            [&["train", "--config", &cube, "--out", p(out), "--episodes", episodes][..], &SMALL_TRAINING]
                .concat()
        };
        ok(&pursuit(&args))
    };
    let (whole, half) = (dir.path().join("whole"), dir.path().join("half"));
    train(&whole, "300", false);
    train(&half, "150", false);
    train(&half, "300", true);
    for f in ["weights.safetensors", "checkpoint.safetensors", "metrics.csv", "losses.csv"] {
        let same = std::fs::read(whole.join(f)).unwrap() == std::fs::read(half.join(f)).unwrap();
        assert!(same, "{f}: a resumed 3-D run differs from the whole run");
    }
    // Each actor is 9 inputs (three coordinates of three agents) -> 32 -> 32 -> 7 logits.
    let header = std::fs::read(whole.join("weights.safetensors")).unwrap();
    let len = u64::from_le_bytes(header[..8].try_into().unwrap()) as usize;
    let meta: serde_json::Value = serde_json::from_slice(&header[8..8 + len]).unwrap();
    let params = |sizes: &[u64]| sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum::<u64>();
    assert_eq!(meta["actor.0"]["shape"], serde_json::json!([params(&[9, 32, 32, 7])]));
    let learned = format!("learned:{}", p(&whole));
    let g = dir.path().join("g");
    ok(&pursuit(&[
        "simulate",
        "--config",
        &cube,
        "--pursuers",
        &learned,
        "--evader",
        &learned,
        "--games",
        "30",
        "--out",
        p(&g),
    ]));
    let x = dir.path().join("x");
    let said = ok(&pursuit(&[
        "exploit",
        "--pursuers",
        &learned,
        "--evader",
        &learned,
        "--starts",
        p(&g),
        "--out",
        p(&x),
    ]));
    assert!(said.contains("pursuers vs best response from 30 starts"), "{said}");
    // A 3-D run's players in a 2-D game, and the reverse, are refused by name.
    let absent = Absent::new();
    refused(
        &pursuit(&[
            "simulate",
            "--config",
            "configs/tiny.toml",
            "--pursuers",
            &learned,
            "--out",
            &absent.arg(),
        ]),
        &["trained on a 3-D game and this one is 2-D: game.depth is 3 there and 1 here"],
    );
    let flat = dir.path().join("flat");
    train_flat(&flat);
    let learned_flat = format!("learned:{}", p(&flat));
    refused(
        &pursuit(&["simulate", "--config", &cube, "--pursuers", &learned_flat, "--out", &absent.arg()]),
        &["trained on a 2-D game and this one is 3-D: game.depth is 1 there and 3 here"],
    );
    absent.check();
}

fn train_flat(out: &Path) {
    ok(&pursuit(
        &[
            &["train", "--config", "configs/tiny.toml", "--episodes", "100", "--out", p(out)][..],
            &SMALL_TRAINING,
        ]
        .concat(),
    ));
}
