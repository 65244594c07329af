//! Fuzzing the edges where user input enters the game crate: configuration text, `--set`
//! overrides and folders of games damaged at random. Whatever the input: no panic, and a
//! refusal is one line naming the field or the file. A valid configuration also plays.
//!
//! The number of cases is `PURSUIT_FUZZ_CASES` (default 5000 configurations and 1000 folders,
//! a few seconds; run with a large value for a long session), from a fixed seed so CI is
//! reproducible (`PURSUIT_FUZZ_SEED` picks another).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use pursuit_env::players::{GreedyEvader, GreedyPursuers, RandomPlayer};
use pursuit_env::records::{WriteOptions, read_folder, write_folder};
use pursuit_env::{GameConfig, RecordSet, RunInfo, Side, simulate};
use serde::Deserialize;
use std::path::{Path, PathBuf};

fn cases(default: u32) -> u32 {
    std::env::var("PURSUIT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn runner(cases: u32) -> TestRunner {
    let seed = std::env::var("PURSUIT_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(20_261_214);
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    })
}

const KEYS: [&str; 15] = [
    "width",
    "height",
    "n_pursuers",
    "pursuer_speed",
    "evader_speed",
    "boundary",
    "obstacles",
    "capture_radius",
    "max_steps",
    "reward_mode",
    "rho",
    "d_l",
    "start",
    "speed",
    "widht",
];

const VALUES: [&str; 34] = [
    "0",
    "1",
    "2",
    "3",
    "5",
    "10",
    "-1",
    "64",
    "65",
    "4096",
    "4097",
    "10000",
    "4294967295",
    "18446744073709551616",
    "1e400",
    "1e39",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "\"semi\"",
    "\"free\"",
    "\"bounded\"",
    "\"individual\"",
    "\"x\"",
    "true",
    "[]",
    "[1, 2]",
    "{ x = 1 }",
    "[{ x = 0, y = 0, width = 1, height = 1 }]",
    "[{ x = 2, y = 2, width = 3, height = 3 }, { x = 0, y = 0, width = 1, height = 9 }]",
    "[{ x = -5, y = 2, width = 99999, height = 0 }]",
    "{ pursuers = [[0, 0], [1, 1]], evader = [2, 2] }",
    "{ pursuers = [[0, 0]], evader = [99, 99] }",
];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[allow(dead_code)]
    name: Option<String>,
    #[allow(dead_code)]
    seed: Option<u64>,
    #[serde(default)]
    game: GameConfig,
}

fn one_line(text: &str) {
    assert!(!text.trim_end().contains('\n'), "a message of more than one line: {text}");
    assert!(text.len() < 600, "a message of {} bytes: {text}", text.len());
}

/// A valid game is played (when its games are short enough to play quickly): its rules hold
/// whatever the settings.
fn play_a_little(game: &pursuit_env::Game) {
    let c = game.config();
    let work =
        u64::from(c.max_steps) * u64::from(c.pursuer_speed.max(c.evader_speed)) * (game.n_agents() as u64);
    if work > 200_000 || c.width * c.height > 1 << 16 {
        return;
    }
    for g in simulate(game, &GreedyPursuers, &GreedyEvader, 2, 1, &|| {}).into_iter().chain(simulate(
        game,
        &RandomPlayer::new(Side::Pursuers),
        &RandomPlayer::new(Side::Evader),
        2,
        2,
        &|| {},
    )) {
        assert!(g.outcome.steps <= c.max_steps);
        assert!(g.positions.iter().all(|p| p.x.abs() < 1 << 30 && p.y.abs() < 1 << 30));
    }
}

#[test]
fn configuration_text_and_overrides_never_panic_and_refusals_name_the_field() {
    let entry = (0..KEYS.len(), 0..VALUES.len()).prop_map(|(k, v)| format!("{} = {}", KEYS[k], VALUES[v]));
    let set = (0..KEYS.len(), 0..VALUES.len(), any::<bool>()).prop_map(|(k, v, bare)| {
        format!("game.{}={}", KEYS[k], if bare { VALUES[v].trim_matches('"') } else { VALUES[v] })
    });
    let garbage = prop_oneof![Just(String::new()), "[a-z\\[\\]=\" .0-9]{0,12}"];
    let strategy = (proptest::collection::vec(entry, 0..7), proptest::collection::vec(set, 0..3), garbage);
    let n = cases(5000);
    runner(n)
        .run(&strategy, |(entries, sets, garbage)| {
            let text = format!("name = \"fuzz\"\nseed = 1\n[game]\n{}\n{garbage}\n", entries.join("\n"));
            match pursuit_env::load::parse::<File>(&text, Path::new("fuzz.toml"), &sets) {
                Err(e) => {
                    let m = e.to_string();
                    one_line(&m);
                    assert!(m.contains("fuzz.toml") || m.contains("--set"), "{m}");
                }
                Ok(file) => match file.game.validate() {
                    Err(e) => {
                        let m = e.to_string();
                        one_line(&m);
                        assert!(m.contains("game."), "the field is named: {m}");
                    }
                    Ok(game) => play_a_little(&game),
                },
            }
            Ok(())
        })
        .unwrap();
    eprintln!("fuzzed {n} configurations");
}

/// How a folder is damaged.
#[derive(Clone, Debug)]
enum Damage {
    Truncate(usize, f64),
    Flip(usize, f64, u8),
    DropLine(usize, f64),
    DuplicateLine(usize, f64),
    Field(usize, f64, usize, String),
    Remove(usize),
}

const FILES: [&str; 6] =
    ["trajectories.csv", "games.csv", "config.toml", "summary.json", "games.parquet", "trajectories.parquet"];

fn damage(dir: &Path, d: &Damage) {
    let path = |f: usize| dir.join(FILES[f % FILES.len()]);
    let f = match d {
        Damage::Truncate(f, _)
        | Damage::Flip(f, ..)
        | Damage::DropLine(f, _)
        | Damage::DuplicateLine(f, _)
        | Damage::Field(f, ..)
        | Damage::Remove(f) => *f,
    };
    if !path(f).exists() {
        return; // removed by an earlier damage
    }
    match d {
        Damage::Truncate(f, at) => {
            let bytes = std::fs::read(path(*f)).unwrap();
            std::fs::write(path(*f), &bytes[..(bytes.len() as f64 * at) as usize]).unwrap();
        }
        Damage::Flip(f, at, b) => {
            let mut bytes = std::fs::read(path(*f)).unwrap();
            if !bytes.is_empty() {
                let i = ((bytes.len() - 1) as f64 * at) as usize;
                bytes[i] = *b;
            }
            std::fs::write(path(*f), bytes).unwrap();
        }
        Damage::DropLine(f, at) | Damage::DuplicateLine(f, at) => {
            let text = String::from_utf8_lossy(&std::fs::read(path(*f)).unwrap()).into_owned();
            let mut lines: Vec<&str> = text.lines().collect();
            if !lines.is_empty() {
                let i = ((lines.len() - 1) as f64 * at) as usize;
                if matches!(d, Damage::DropLine(..)) {
                    lines.remove(i);
                } else {
                    lines.insert(i, lines[i]);
                }
            }
            std::fs::write(path(*f), lines.join("\n") + "\n").unwrap();
        }
        Damage::Field(f, at, field, value) => {
            let text = String::from_utf8_lossy(&std::fs::read(path(*f)).unwrap()).into_owned();
            let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
            if !lines.is_empty() {
                let i = ((lines.len() - 1) as f64 * at) as usize;
                let mut fields: Vec<String> = lines[i].split(',').map(str::to_owned).collect();
                let k = field % fields.len();
                fields[k] = value.clone();
                lines[i] = fields.join(",");
            }
            std::fs::write(path(*f), lines.join("\n") + "\n").unwrap();
        }
        Damage::Remove(f) => std::fs::remove_file(path(*f)).unwrap(),
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

#[test]
fn damaged_folders_of_games_never_panic_and_refusals_name_the_file() {
    let config = GameConfig {
        width: 5,
        height: 4,
        max_steps: 20,
        obstacles: vec![pursuit_env::Rect::new(4, 0, 1, 1)],
        ..GameConfig::default()
    };
    let game = config.clone().validate().unwrap();
    let set = RecordSet {
        run: RunInfo { pursuers: "greedy".into(), evader: "random".into(), seed: 3, games: 6 },
        game: config,
        games: simulate(&game, &GreedyPursuers, &RandomPlayer::new(Side::Evader), 6, 3, &|| {}),
    };
    let root = tempfile::tempdir().unwrap();
    let base = root.path().join("base");
    write_folder(&base, &set, WriteOptions::default()).unwrap();
    let value = prop_oneof![
        Just(String::new()),
        Just("-1".to_owned()),
        Just("4000000000".to_owned()),
        Just("99999999999999999999999".to_owned()),
        Just("true".to_owned()),
        Just("pursuer_7".to_owned()),
        Just("corner".to_owned()),
        Just("up".to_owned()),
        "[a-z_0-9\"]{1,8}",
    ];
    let f = 0..FILES.len();
    let at = 0.0..1.0f64;
    let strategy = prop_oneof![
        (f.clone(), at.clone()).prop_map(|(f, a)| Damage::Truncate(f, a)),
        (f.clone(), at.clone(), any::<u8>()).prop_map(|(f, a, b)| Damage::Flip(f, a, b)),
        (f.clone(), at.clone()).prop_map(|(f, a)| Damage::DropLine(f, a)),
        (f.clone(), at.clone()).prop_map(|(f, a)| Damage::DuplicateLine(f, a)),
        (f.clone(), at, 0..8usize, value).prop_map(|(f, a, k, v)| Damage::Field(f, a, k, v)),
        f.prop_map(Damage::Remove),
    ];
    let n = cases(1000);
    let refused = std::cell::Cell::new(0);
    let k = std::cell::Cell::new(0);
    runner(n)
        .run(&proptest::collection::vec(strategy, 1..3), |damages| {
            k.set(k.get() + 1);
            let dir: PathBuf = root.path().join(format!("case-{}", k.get()));
            copy_dir(&base, &dir);
            for d in &damages {
                damage(&dir, d);
            }
            match read_folder(&dir) {
                // What the reader accepts is what was written: every position, move and
                // outcome is checked by the rules and the summary (the seeds, the players'
                // names and the reward settings are labels no replay can verify).
                Ok(back) => {
                    let rules = |g: &GameConfig| GameConfig {
                        rho: 0.0,
                        d_l: 0.0,
                        reward_mode: Default::default(),
                        ..g.clone()
                    };
                    assert_eq!(rules(&back.game), rules(&set.game));
                    assert_eq!(back.games.len(), set.games.len());
                    for (a, b) in back.games.iter().zip(&set.games) {
                        assert_eq!((&a.positions, &a.moves, a.outcome), (&b.positions, &b.moves, b.outcome));
                    }
                }
                Err(e) => {
                    refused.set(refused.get() + 1);
                    let m = e.to_string();
                    one_line(&m);
                    assert!(m.contains(&dir.display().to_string()), "the file is named: {m}");
                }
            }
            std::fs::remove_dir_all(&dir).unwrap();
            Ok(())
        })
        .unwrap();
    eprintln!("fuzzed {n} damaged folders, {} refused", refused.get());
    assert!(refused.get() > 0);
}
