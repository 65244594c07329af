//! Game records as folders: round trips, Parquet, determinism across thread counts, golden
//! files, and a reader that refuses truncated or inconsistent folders.

use pursuit_env::players::{GreedyEvader, GreedyPursuers, RandomPlayer};
use pursuit_env::records::{
    WriteOptions, read_folder, read_games_parquet, read_trajectories_parquet, write_folder,
};
use pursuit_env::{GameConfig, Policy, RecordError, RecordSet, Rect, RunInfo, Side, simulate};
use pursuit_io::output::OutputError;
use std::fs;
use std::path::{Path, PathBuf};

/// The tiny test game of `configs/tiny.toml`: 5 x 4, 20 rounds, one obstacle.
fn tiny_config() -> GameConfig {
    GameConfig {
        width: 5,
        height: 4,
        max_steps: 20,
        obstacles: vec![Rect::new(4, 0, 1, 1)],
        ..GameConfig::default()
    }
}

fn play_set(config: &GameConfig, pursuers: &str, evader: &str, games: usize, seed: u64) -> RecordSet {
    let game = config.clone().validate().unwrap();
    let scripted = |name: &str, side: Side| -> Box<dyn Policy> {
        match (name, side) {
            ("random", side) => Box::new(RandomPlayer::new(side)),
            ("greedy", Side::Pursuers) => Box::new(GreedyPursuers),
            ("greedy", Side::Evader) => Box::new(GreedyEvader),
            _ => panic!("not a scripted player: {name}"),
        }
    };
    let (p, e) = (scripted(pursuers, Side::Pursuers), scripted(evader, Side::Evader));
    RecordSet {
        run: RunInfo { pursuers: pursuers.into(), evader: evader.into(), seed, games },
        game: config.clone(),
        games: simulate(&game, p.as_ref(), e.as_ref(), games, seed, &|| {}),
    }
}

fn write(set: &RecordSet, dir: &Path) {
    write_folder(dir, set, WriteOptions::default()).unwrap();
}

fn folder_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.ends_with(pursuit_io::output::MARKER))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), fs::read(&p).unwrap()))
        .collect();
    files.sort();
    files
}

#[test]
fn a_folder_reads_back_equal() {
    let set = play_set(
        &GameConfig { obstacles: GameConfig::paper_obstacles(), ..GameConfig::default() },
        "greedy",
        "greedy",
        60,
        5,
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("games");
    let summary = write_folder(&out, &set, WriteOptions::default()).unwrap();
    assert_eq!(summary.games, 60);
    let back = read_folder(&out).unwrap();
    assert_eq!(back, set);
    // Nothing but the folder itself is left beside it.
    let names: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("games")]);
}

#[test]
fn parquet_tables_hold_the_csv_rows() {
    let set = play_set(&tiny_config(), "random", "greedy", 30, 9);
    let dir = tempfile::tempdir().unwrap();
    write(&set, dir.path().join("g").as_path());
    let d = dir.path().join("g");
    for (csv, rows) in [
        ("games.csv", read_games_parquet(&d.join("games.parquet")).unwrap()),
        ("trajectories.csv", read_trajectories_parquet(&d.join("trajectories.parquet")).unwrap()),
    ] {
        let text = fs::read_to_string(d.join(csv)).unwrap();
        let csv_rows: Vec<Vec<String>> =
            text.lines().skip(1).map(|l| l.split(',').map(str::to_owned).collect()).collect();
        assert_eq!(rows, csv_rows, "{csv}");
    }
}

#[test]
fn the_same_seed_gives_byte_identical_folders_with_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for threads in [1, 2, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let set = pool.install(|| play_set(&GameConfig::default(), "random", "random", 200, 77));
        let out = dir.path().join(format!("t{threads}-{}", outputs.len()));
        write(&set, &out);
        outputs.push(folder_bytes(&out));
    }
    assert_eq!(outputs[0], outputs[1]);
    assert_eq!(outputs[1], outputs[2]);
    let other = play_set(&GameConfig::default(), "random", "random", 200, 78);
    assert_ne!(other.games, play_set(&GameConfig::default(), "random", "random", 200, 77).games);
}

/// Golden files: small seeded games of the tiny game, checked byte for byte. Regenerate with
/// `UPDATE_GOLDEN=1 cargo test -p pursuit-env --test records` after a deliberate rule change
/// (and bump `RULES_VERSION`).
#[test]
fn golden_games_of_the_tiny_game() {
    let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for (pursuers, evader, seed) in
        [("greedy", "random", 1), ("greedy", "greedy", 2), ("random", "greedy", 3)]
    {
        let set = play_set(&tiny_config(), pursuers, evader, 4, seed);
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("g");
        write_folder(&out, &set, WriteOptions { parquet: false, ..WriteOptions::default() }).unwrap();
        let name = format!("tiny-{pursuers}-{evader}-{seed}");
        for file in ["trajectories.csv", "games.csv", "summary.json", "config.toml"] {
            let got = fs::read_to_string(out.join(file)).unwrap();
            let path = golden.join(&name).join(file);
            if std::env::var_os("UPDATE_GOLDEN").is_some() {
                fs::create_dir_all(path.parent().unwrap()).unwrap();
                fs::write(&path, &got).unwrap();
            }
            let want = fs::read_to_string(&path)
                .unwrap_or_else(|_| panic!("missing golden file {}", path.display()));
            assert_eq!(got, want, "{name}/{file} differs from the golden file");
        }
    }
}

#[test]
fn writing_over_an_existing_folder_needs_overwrite() {
    let set = play_set(&tiny_config(), "greedy", "random", 5, 1);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g");
    write(&set, &out);
    let again = write_folder(&out, &set, WriteOptions::default());
    assert!(matches!(again, Err(RecordError::Output(OutputError::AlreadyExists(_)))));
    let bigger = play_set(&tiny_config(), "greedy", "random", 7, 1);
    write_folder(&out, &bigger, WriteOptions { overwrite: true, ..WriteOptions::default() }).unwrap();
    assert_eq!(read_folder(&out).unwrap().games.len(), 7);
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary folder left");
}

/// A folder written from a fresh set, then damaged by `damage`; the reader's message must
/// contain `expect`.
fn refused(damage: impl FnOnce(&Path), expect: &[&str]) {
    let set = play_set(&tiny_config(), "greedy", "random", 12, 4);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g");
    write(&set, &out);
    damage(&out);
    let err = read_folder(&out).expect_err("the damaged folder must be refused").to_string();
    for e in expect {
        assert!(err.contains(e), "'{err}' should mention '{e}'");
    }
}

fn edit(path: &Path, f: impl FnOnce(String) -> String) {
    let text = fs::read_to_string(path).unwrap();
    fs::write(path, f(text)).unwrap();
}

#[test]
fn a_truncated_trajectory_table_is_refused() {
    refused(
        |d| {
            let p = d.join("trajectories.csv");
            let text = fs::read_to_string(&p).unwrap();
            fs::write(&p, &text[..text.len() * 2 / 3]).unwrap();
        },
        &["trajectories.csv", "line"],
    );
}

#[test]
fn a_truncated_games_table_is_refused() {
    refused(
        |d| edit(&d.join("games.csv"), |t| t.lines().take(5).collect::<Vec<_>>().join("\n") + "\n"),
        &["games.csv", "has 4 games, but config.toml says 12"],
    );
}

#[test]
fn a_moved_agent_is_refused() {
    refused(
        |d| {
            // Move pursuer_0 one cell at step 1 of game 0 (row 4 of the file, line 5).
            edit(&d.join("trajectories.csv"), |t| {
                let mut lines: Vec<String> = t.lines().map(str::to_owned).collect();
                let f: Vec<&str> = lines[4].split(',').collect();
                assert_eq!((f[0], f[1], f[2]), ("0", "1", "pursuer_0"));
                let x: i32 = f[4].parse().unwrap();
                let x = if x == 0 { 1 } else { x - 1 };
                lines[4] = format!("{},{},{},{},{},{},{}", f[0], f[1], f[2], f[3], x, f[5], f[6]);
                lines.join("\n") + "\n"
            })
        },
        &["trajectories.csv line 5", "game 0 step 1", "pursuer_0", "leads to"],
    );
}

#[test]
fn an_outcome_that_disagrees_with_its_trajectory_is_refused() {
    refused(
        |d| {
            edit(&d.join("games.csv"), |t| {
                let mut lines: Vec<String> = t.lines().map(str::to_owned).collect();
                let f: Vec<&str> = lines[1].split(',').collect();
                let other = if f[4] == "pursuer_0" { "pursuer_1" } else { "pursuer_0" };
                lines[1] = format!("{},{},{},{},{other},{}", f[0], f[1], f[2], f[3], f[5]);
                lines.join("\n") + "\n"
            })
        },
        &["games.csv line 2", "game 0", "outcome does not match"],
    );
}

#[test]
fn a_summary_that_disagrees_is_refused() {
    refused(
        |d| edit(&d.join("summary.json"), |t| t.replacen("\"games\": 12", "\"games\": 13", 1)),
        &["summary.json", "does not match"],
    );
}

#[test]
fn a_missing_file_is_named() {
    refused(|d| fs::remove_file(d.join("summary.json")).unwrap(), &["summary.json is missing"]);
    refused(|d| fs::remove_file(d.join("config.toml")).unwrap(), &["config.toml is missing"]);
    refused(|d| fs::remove_file(d.join("games.csv")).unwrap(), &["games.csv is missing"]);
}

#[test]
fn a_bad_config_is_refused() {
    refused(
        |d| edit(&d.join("config.toml"), |t| t.replace("width = 5", "width = 1")),
        &["config.toml", "game.width"],
    );
    refused(
        |d| edit(&d.join("config.toml"), |t| t.replace("width = 5", "widht = 5")),
        &["config.toml", "widht"],
    );
}

#[test]
fn a_bad_move_name_is_refused() {
    refused(
        |d| {
            edit(&d.join("trajectories.csv"), |t| {
                t.replacen(",up\n", ",north\n", 1).replacen(",down\n", ",north\n", 1)
            })
        },
        &["trajectories.csv line", "move 'north'"],
    );
}

#[test]
fn greedy_pursuers_beat_a_random_evader_and_random_pursuers_do_not() {
    let game = GameConfig::default().validate().unwrap();
    let rate = |p: &dyn pursuit_env::Policy, e: &dyn pursuit_env::Policy| {
        let games = simulate(&game, p, e, 300, 3, &|| {});
        games.iter().filter(|g| g.outcome.captured).count() as f64 / 300.0
    };
    let greedy = rate(&GreedyPursuers, &RandomPlayer::new(Side::Evader));
    let random = rate(&RandomPlayer::new(Side::Pursuers), &RandomPlayer::new(Side::Evader));
    assert!(greedy > 0.98, "greedy pursuers {greedy}");
    assert!(random < greedy - 0.2, "random pursuers {random} vs greedy {greedy}");
}
