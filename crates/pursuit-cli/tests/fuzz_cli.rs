//! Fuzzing the binary as a user meets it: random command lines (commands, `--set` overrides
//! from a pool of hostile values, output targets that are new, a file, the user's folder, a
//! link to it, a pursuit folder of another command, one with a user's note in it, the command's
//! own input, the working folder or its parent, with and without `--overwrite`), each run in a
//! sandbox holding the user's files. Whatever the line: the exit status is 0 or 2, never a panic
//! or an abort; a refusal is one line; nothing changes outside the one folder the command may
//! write, and that folder is only ever one it may replace or a new one.
//!
//! `PURSUIT_FUZZ_CASES` command lines (default 400, a few seconds), from a fixed seed
//! (`PURSUIT_FUZZ_SEED` picks another).

mod common;

use common::{SMALL_TRAINING, root};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const SETS: [&str; 27] = [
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
    "train.league.enabled=true",
    "train.league.teacher=-1",
    "train.league.teacher=5",
    "analysis.k=0",
    "analysis.perplexity=nan",
    "paper.experiment=E9",
    "seed=-3",
    "nonsense",
];

/// Where `--out` points, relative to the sandbox's working folder `work`.
const OUTS: [&str; 11] =
    ["new", "nested/new", "user", "link", "games", "noted", "run", "file.txt", ".", "..", "games/analysis"];

fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let path = e.path();
            let meta = fs::symlink_metadata(&path).unwrap();
            if meta.file_type().is_symlink() {
                out.insert(path.clone(), fs::read_link(&path).unwrap().to_string_lossy().as_bytes().to_vec());
            } else if meta.is_dir() {
                out.insert(path.clone(), Vec::new());
                stack.push(path);
            } else {
                out.insert(path.clone(), fs::read(&path).unwrap_or_default());
            }
        }
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

fn pursuit(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pursuit")).args(args).current_dir(dir).output().unwrap()
}

#[test]
fn random_command_lines_end_in_success_or_one_line_and_harm_no_file() {
    let cases: u32 = std::env::var("PURSUIT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400);
    let seed = std::env::var("PURSUIT_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(20_261_214);
    let tiny = root().join("configs/tiny.toml").canonicalize().unwrap().display().to_string();
    let sandbox = tempfile::tempdir().unwrap();
    // A folder of games and a training run, made once and copied into every case.
    let base = sandbox.path().join("base");
    fs::create_dir(&base).unwrap();
    let made = pursuit(&["simulate", "--config", &tiny, "--games", "12", "--out", "games"], &base);
    assert!(made.status.success());
    let mut train = vec!["train", "--config", &tiny, "--episodes", "40", "--out", "run"];
    train.extend(SMALL_TRAINING);
    assert!(pursuit(&train, &base).status.success());
    let command = 0..10usize;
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
            copy_dir(&base, &work);
            fs::create_dir_all(work.join("user")).unwrap();
            fs::write(work.join("user/thesis.txt"), "mine").unwrap();
            fs::write(work.join("file.txt"), "a file").unwrap();
            fs::write(case.join("beside.txt"), "also mine").unwrap();
            #[cfg(unix)]
            std::os::unix::fs::symlink(work.join("user"), work.join("link")).unwrap();
            copy_dir(&work.join("games"), &work.join("noted"));
            fs::write(work.join("noted/notes.txt"), "my notes").unwrap();
            let before = snapshot(&case);
            let out_arg = OUTS[out];
            let out_path = work.join(out_arg);
            let games_s = games.to_string();
            let mut args: Vec<String> = match command {
                0 => vec!["simulate", "--config", &tiny, "--games", &games_s],
                1 => vec!["solve", "--config", &tiny, "--summary-only"],
                2 => vec!["analyze", "games"],
                3 => vec!["exploit", "--pursuers", "greedy", "--evader", "greedy", "--starts", "games"],
                4 => vec!["train", "--config", &tiny, "--episodes", &games_s],
                5 => vec!["render", "games", "--game", "1"],
                6 => vec!["eval", "--run", "run", "--games", &games_s],
                7 => vec!["train", "--resume", "--episodes", "60"],
                8 => vec!["imitate", "--config", &tiny, "--epochs", "1", "--starts", &games_s],
                _ => vec!["bench", "analyze", "--games", &games_s],
            }
            .into_iter()
            .map(str::to_owned)
            .collect();
            if command == 4 {
                args.extend(SMALL_TRAINING.iter().map(|s| (*s).to_owned()));
            }
            for s in &sets {
                args.extend(["--set".to_owned(), SETS[*s].to_owned()]);
            }
            args.extend(["--out".to_owned(), out_arg.to_owned()]);
            if overwrite && command != 7 {
                args.push("--overwrite".into());
            }
            let arg_refs: Vec<&str> = args.iter().map(String::as_str).collect();
            let run = pursuit(&arg_refs, &work);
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
            // The one place the command may write: a new folder, its own earlier output (games
            // is simulate's, run is train's), or for render the two files of its prefix.
            let existed = before.contains_key(&out_path);
            let own = match out_arg {
                "games" => command == 0 && overwrite,
                "run" => command == 7 || (command == 4 && overwrite),
                _ => false,
            };
            let writable: Option<PathBuf> = if command == 5 {
                None
            } else if !existed || own {
                Some(out_path.clone())
            } else {
                None
            };
            let may_change = |p: &Path| -> bool {
                if command == 5 {
                    // render --out PREFIX writes PREFIX.png and .svg, replacing them only with
                    // --overwrite.
                    let mine = p == out_path.with_extension("png") || p == out_path.with_extension("svg");
                    return mine && (overwrite || !before.contains_key(p));
                }
                writable.as_ref().is_some_and(|w| p.starts_with(w))
            };
            let after = snapshot(&case);
            for (path, bytes) in &before {
                if !may_change(path) {
                    assert_eq!(
                        after.get(path),
                        Some(bytes),
                        "pursuit {args:?} changed or removed {}",
                        path.display()
                    );
                }
            }
            for path in after.keys() {
                if !before.contains_key(path) {
                    let parent_of_out = out_path.starts_with(path); // `nested/` made for `nested/new`
                    assert!(
                        may_change(path) || parent_of_out,
                        "pursuit {args:?} wrote {} outside the folder it may write",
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
