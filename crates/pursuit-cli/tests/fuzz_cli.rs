//! Fuzzing the binary as a user meets it: random command lines (commands, `--set` overrides
//! from a pool of hostile values, output targets that are new, a file, the user's folder, a
//! pursuit folder, the working folder or its parent, with and without `--overwrite`), each run
//! in a sandbox holding the user's files. Whatever the line: the exit status is 0 or 2, never a
//! panic or an abort; a refusal is one line; nothing outside the output folder changes and
//! nothing the program did not write is deleted.
//!
//! `PURSUIT_FUZZ_CASES` command lines (default 400, a few seconds), from a fixed seed
//! (`PURSUIT_FUZZ_SEED` picks another).

mod common;

use common::root;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const SETS: [&str; 24] = [
    "game.width=7",
    "game.width=0",
    "game.width=100000",
    "game.height=3",
    "game.max_steps=4294967295",
    "game.max_steps=5",
    "game.evader_speed=1500000000",
    "game.pursuer_speed=2",
    "game.boundary=free",
    "game.boundary=diagonal",
    "game.rho=1e400",
    "game.rho=-1",
    "game.d_l=nan",
    "game.capture_radius=99",
    "game.n_pursuers=3",
    "game.obstacles=[{ x = 0, y = 0, width = 9, height = 9 }]",
    "train.hidden=0",
    "train.buffer=100000000000",
    "train.n_envs=1000000",
    "analysis.k=0",
    "analysis.perplexity=nan",
    "paper.experiment=E9",
    "seed=-3",
    "nonsense",
];

/// Where `--out` points, relative to the sandbox's working folder `work`.
const OUTS: [&str; 8] = ["new", "nested/new", "user", "games", "file.txt", ".", "..", "games/analysis"];

fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let path = e.path();
            if path.is_dir() {
                out.insert(path.clone(), Vec::new());
                stack.push(path);
            } else {
                out.insert(path.clone(), fs::read(&path).unwrap_or_default());
            }
        }
    }
    out
}

#[test]
fn random_command_lines_end_in_success_or_one_line_and_harm_no_file() {
    let cases: u32 = std::env::var("PURSUIT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400);
    let seed = std::env::var("PURSUIT_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(20_261_214);
    let tiny = root().join("configs/tiny.toml").canonicalize().unwrap();
    let sandbox = tempfile::tempdir().unwrap();
    // A folder of games to read, made once and copied into every case.
    let base_games = sandbox.path().join("base-games");
    let made = Command::new(env!("CARGO_BIN_EXE_pursuit"))
        .args(["simulate", "--config"])
        .arg(&tiny)
        .args(["--games", "12", "--out"])
        .arg(&base_games)
        .output()
        .unwrap();
    assert!(made.status.success());
    let command = 0..7usize;
    let sets = proptest::collection::vec(0..SETS.len(), 0..3);
    let strategy = (command, sets, 0..OUTS.len(), any::<bool>(), 1..40usize);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    });
    let k = std::cell::Cell::new(0);
    let ran = std::cell::Cell::new((0, 0));
    runner
        .run(&strategy, |(command, sets, out, overwrite, games)| {
            k.set(k.get() + 1);
            // The sandbox of one case: the user's files beside and around the working folder.
            let case = sandbox.path().join(format!("case-{}", k.get()));
            let work = case.join("work");
            fs::create_dir_all(work.join("user")).unwrap();
            fs::write(work.join("user/thesis.txt"), "mine").unwrap();
            fs::write(work.join("file.txt"), "a file").unwrap();
            fs::write(case.join("beside.txt"), "also mine").unwrap();
            fs::create_dir_all(work.join("games")).unwrap();
            for e in fs::read_dir(&base_games).unwrap() {
                let e = e.unwrap();
                fs::copy(e.path(), work.join("games").join(e.file_name())).unwrap();
            }
            let before = snapshot(&case);
            let out_arg = OUTS[out];
            let out_path = work.join(out_arg);
            let tiny = tiny.display().to_string();
            let games_s = games.to_string();
            let mut args: Vec<String> = match command {
                0 => vec!["simulate", "--config", &tiny, "--games", &games_s],
                1 => vec!["solve", "--config", &tiny, "--summary-only"],
                2 => vec!["analyze", "games"],
                3 => vec!["exploit", "--pursuers", "greedy", "--starts", "games"],
                4 => vec![
                    "train",
                    "--config",
                    &tiny,
                    "--episodes",
                    &games_s,
                    "--set",
                    "train.hidden=8",
                    "--set",
                    "train.batch=32",
                    "--set",
                    "train.warmup=64",
                    "--set",
                    "train.buffer=500",
                ],
                5 => vec!["render", "games", "--game", "1"],
                _ => vec!["bench", "analyze", "--games", &games_s],
            }
            .into_iter()
            .map(str::to_owned)
            .collect();
            for s in &sets {
                args.extend(["--set".to_owned(), SETS[*s].to_owned()]);
            }
            args.extend(["--out".to_owned(), out_arg.to_owned()]);
            if overwrite {
                args.push("--overwrite".into());
            }
            let run =
                Command::new(env!("CARGO_BIN_EXE_pursuit")).args(&args).current_dir(&work).output().unwrap();
            let stderr = String::from_utf8_lossy(&run.stderr);
            let code = run.status.code();
            assert!(
                code == Some(0) || code == Some(2),
                "pursuit {args:?}: status {:?}, {stderr}",
                run.status
            );
            assert!(!stderr.contains("panicked"), "pursuit {args:?}: {stderr}");
            if code == Some(2) {
                let lines: Vec<&str> = stderr.trim_end().lines().collect();
                assert!(lines.len() == 1 && lines[0].starts_with("error: "), "pursuit {args:?}: {stderr}");
                ran.set((ran.get().0, ran.get().1 + 1));
            } else {
                ran.set((ran.get().0 + 1, ran.get().1));
            }
            // Outside the output folder nothing changed; inside, the user's files are all there.
            // (render's --out is a prefix: it writes PREFIX.png and PREFIX.svg.)
            let after = snapshot(&case);
            let target = out_path.canonicalize().unwrap_or(out_path.clone());
            let written = |p: &Path| -> bool {
                if command == 5 {
                    return [out_path.with_extension("png"), out_path.with_extension("svg")]
                        .iter()
                        .any(|f| f == p);
                }
                let p = p.canonicalize().unwrap_or(p.to_owned());
                p.starts_with(&target)
            };
            let users = ["user", "file.txt", ".", ".."].contains(&out_arg);
            for (path, bytes) in &before {
                if written(path) && !users {
                    continue; // the command's own output folder (a pursuit folder, replaced)
                }
                assert_eq!(
                    after.get(path),
                    Some(bytes),
                    "pursuit {args:?} changed or removed {}",
                    path.display()
                );
            }
            for path in after.keys() {
                if !before.contains_key(path) {
                    let parent_of_out = out_path.starts_with(path); // `nested/` made for `nested/new`
                    assert!(
                        written(path) || parent_of_out,
                        "pursuit {args:?} wrote {} outside its output folder",
                        path.display()
                    );
                }
            }
            fs::remove_dir_all(&case).unwrap();
            Ok(())
        })
        .unwrap();
    let (done, refused) = ran.get();
    eprintln!("fuzzed {cases} command lines: {done} ran, {refused} refused");
    assert!(done > 0 && refused > 0, "both kinds of line are tried");
}
